#!/usr/bin/env bash
# Installs the Debian packages dao needs, only those missing. Safe to run repeatedly.
# Extra package names as arguments are installed too (scripts/count-instructions.sh: valgrind).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers vulkan-tools glslang-tools
  libglm-dev libglfw3-dev libosd-dev libtinygltf-dev libstb-dev nlohmann-json3-dev
  libembree-dev libgtest-dev libcli11-dev libimgui-dev libdraco-dev libmeshoptimizer-dev gltfpack
  xvfb xauth assimp-testmodels clang libclang-rt-14-dev
  "$@"
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
