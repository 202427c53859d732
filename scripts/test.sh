#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite (ctest) on lavapipe with Vulkan
# validation on.
# Usage: scripts/test.sh [release|debug|asan|asan-cpu] [ctest arguments...]
#   release   the default
#   asan      every test under AddressSanitizer + UndefinedBehaviorSanitizer, and LeakSanitizer
#             on every CPU-side test process (what CI runs besides release)
#   asan-cpu  only the CPU-side tests, under the same sanitizers
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-release}"
shift || true
case "$preset" in
    release | debug | asan) build="$preset" ;;
    asan-cpu) build=asan ;;
    *) echo "error: unknown preset '$preset' (release, debug, asan, asan-cpu)" >&2; exit 2 ;;
esac
scripts/install-deps.sh
scripts/build.sh "$build"
# Offscreen tests need no display; lavapipe needs a runtime dir only to silence a warning.
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp/dao-runtime-$(id -u)}"
mkdir -p "$XDG_RUNTIME_DIR" && chmod 700 "$XDG_RUNTIME_DIR"
ctest --preset "$preset" -j 2 "$@"
