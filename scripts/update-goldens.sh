#!/usr/bin/env bash
# Regenerates tests/golden/*.png on purpose (after a deliberate change to the rendering), on
# lavapipe with the release build. Review the new images (git diff shows which changed) and
# commit them with the change that explains them.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh release
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp/dao-runtime-$(id -u)}"
mkdir -p "$XDG_RUNTIME_DIR" && chmod 700 "$XDG_RUNTIME_DIR"
DAO_UPDATE_GOLDENS=1 build/release/bin/dao_tests --gtest_filter='Golden.*'
git status --short tests/golden
