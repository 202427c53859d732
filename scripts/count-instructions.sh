#!/usr/bin/env bash
# Counts the CPU instructions one dao-bench frame costs on lavapipe, exactly and repeatably.
#
#   scripts/count-instructions.sh [--bin DIR] [--frames N] [--model FILE] [DAO-BENCH OPTIONS...]
#
# On a shared 2-core VM a frame's time moves by +-50 % from one minute to the next, so an A/B of a
# shader change by timing needs many alternating rounds and still misreads a 10 % step. The
# number of instructions does not move: this runs dao-bench under valgrind's cachegrind (every
# instruction of lavapipe's JIT-compiled shaders counted, threads serialised) twice, with 2 and
# 2 + N frames, and prints the difference over N: the instructions of one frame, with the load,
# the hierarchy build and the shader compilation (the shader cache is off) cancelled out.
# The same settings give the same count to the last digit; instructions are not time (divisions
# and cache misses cost more than one), so a change that the count favours is still timed before
# it lands (docs/PERFORMANCE.md, "Method").
#
# The frames step through the clip as dao-bench's timed frames do. A whole frame counts: skin,
# refine, disks, refit, occlusion, carry and the shade pass; `--threshold 0.0001 --near-field 0`
# leaves almost nothing to the walk and measures the rest.
#
# Options: --bin DIR: the folder of the dao-bench to run (default build/release/bin); --frames N:
# frames counted (default 4); --model FILE: the model (default CesiumMan from ../shared/models when
# present and no --scene is given, else dao-bench's built-in scene). Everything else goes to dao-bench (--subdiv 1 unless
# given). About a minute at CesiumMan subdiv 1. Installs valgrind when it is missing.
set -euo pipefail
cd "$(dirname "$0")/.."

bin=build/release/bin
frames=4
model=""
[ -f ../shared/models/CesiumMan/CesiumMan.glb ] && model=../shared/models/CesiumMan/CesiumMan.glb
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --bin) bin="$2"; shift 2 ;;
    --frames) frames="$2"; shift 2 ;;
    --model) model="$2"; shift 2 ;;
    -h|--help) sed -n '2,24p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) args+=("$1"); shift ;;
  esac
done
case " ${args[*]-} " in *" --subdiv "*) ;; *) args+=(--subdiv 1) ;; esac
case " ${args[*]} " in *" --scene "*) model="" ;; esac  # a built-in scene instead of the model
if ! [[ "$frames" =~ ^[1-9][0-9]*$ ]]; then echo "error: --frames must be a positive integer" >&2; exit 1; fi
if [ ! -x "$bin/dao-bench" ]; then echo "error: no dao-bench in $bin (scripts/build.sh release builds it)" >&2; exit 1; fi
command -v valgrind >/dev/null || scripts/install-deps.sh valgrind

export MESA_SHADER_CACHE_DISABLE=true
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
  export XDG_RUNTIME_DIR
  XDG_RUNTIME_DIR=$(mktemp -d)
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

count() {  # frames -> instructions of the whole run
  local log="$work/run$1.log"
  if ! valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file=/dev/null \
      "$bin/dao-bench" ${model:+"$model"} "${args[@]}" --frames "$1" --warmup 0 >"$work/out$1.txt" 2>"$log"; then
    grep -m1 "^error:" "$log" >&2 || echo "error: dao-bench failed under valgrind (see $log)" >&2
    exit 1
  fi
  sed -n 's/^==[0-9]*== I *refs: *//p' "$log" | tr -d ,
}
base=$(count 2) || exit 1  # (an error inside $(...) ends only the subshell)
more=$(count $((2 + frames))) || exit 1
if [ -z "$base" ] || [ -z "$more" ]; then echo "error: valgrind printed no instruction count" >&2; exit 1; fi
per=$(( (more - base) / frames ))
awk -v n="$per" -v last=$((2 + frames)) -v what="${model:-(built-in scene)} ${args[*]}" \
  'BEGIN { printf "instructions per frame: %d (%.3f G), frames 3-%d of dao-bench %s\n", n, n / 1e9, last, what }'
