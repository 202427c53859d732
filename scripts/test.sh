#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite (ctest) on lavapipe with Vulkan
# validation on. Usage: scripts/test.sh [release|debug|asan]
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-release}"
scripts/install-deps.sh
scripts/build.sh "$preset"
# Offscreen tests need no display; lavapipe needs a runtime dir only to silence a warning.
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp/dao-runtime-$(id -u)}"
mkdir -p "$XDG_RUNTIME_DIR" && chmod 700 "$XDG_RUNTIME_DIR"
ctest --preset "$preset" -j 2
