#!/usr/bin/env bash
# Fuzzes the glTF import path with libFuzzer for SECONDS (default 60): clang build in build/fuzz,
# seed corpus from the shared sample models, Debian's assimp glTF corpus, earlier findings
# (tests/data/fuzz) and the fuzzer's own corpus (build/fuzz/corpus, kept between runs). Crashes
# land in build/fuzz/crashes/ and the script exits non-zero; turn each into a regression test.
# Usage: scripts/fuzz.sh [SECONDS]        explore for SECONDS, keeping the corpus
#        scripts/fuzz.sh --ci [RUNS]        reproducible bounded run for CI: fixed seed, RUNS inputs
#                                           (default 3000), fresh corpus
set -euo pipefail
cd "$(dirname "$0")/.."
ci=0
if [ "${1:-}" = "--ci" ]; then ci=1; shift; fi
seconds="${1:-60}"
scripts/install-deps.sh
cmake -S . -B build/fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_COMPILER=clang++ -DDAO_FUZZ=ON -DDAO_BUILD_TESTS=OFF -DDAO_BUILD_TOOLS=OFF >/dev/null
cmake --build build/fuzz --target dao_fuzz_gltf -j "$(nproc)"
mkdir -p build/fuzz/corpus build/fuzz/seeds build/fuzz/crashes
models="${DAO_MODELS_DIR:-../shared/models}"
find "$models" /usr/share/assimp/models/glTF2 \( -name '*.glb' -o -name '*.gltf' \) -size -2M 2>/dev/null |
  while read -r f; do cp "$f" "build/fuzz/seeds/$(echo "$f" | md5sum | cut -c1-12)$(basename "$f" | sed 's/.*\(\.gl.*\)/\1/')"; done
cp tests/data/fuzz/* build/fuzz/seeds/  # earlier findings, so their neighbourhood is explored again
corpus=build/fuzz/corpus
limit=(-max_total_time="$seconds")
if [ "$ci" = 1 ]; then
  corpus=$(mktemp -d)
  limit=(-runs="${1:-3000}" -seed=1)
  echo "fuzz: $(ls build/fuzz/seeds | wc -l) seeds, ${1:-3000} runs, seed 1"
else
  echo "fuzz: $(ls build/fuzz/seeds | wc -l) seeds, ${seconds} s"
fi
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  build/fuzz/bin/dao_fuzz_gltf "$corpus" build/fuzz/seeds "${limit[@]}" -max_len=2097152 \
  -rss_limit_mb=4096 -timeout=30 -artifact_prefix=build/fuzz/crashes/ -print_final_stats=1
