#!/usr/bin/env bash
# The main job: installs what is missing, builds, and renders the built-in animated sample to PNG
# frames (and a contact sheet) in out/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh release
rm -rf out/builtin
build/release/bin/dao-render --frames 24 --fps 6 --subdiv 2 --size 640x480 --out out/builtin
echo "demo: frames in $(pwd)/out/builtin/frame_*.png, all of them tiled in $(pwd)/out/builtin/contact_sheet.png"
