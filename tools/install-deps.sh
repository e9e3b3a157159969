#!/usr/bin/env bash
# Installs what storey needs on Debian 12 (as root): compilers, libraries, Mesa's EGL and
# llvmpipe for rendering without a display, Node.js for the Khronos glTF-Validator. Installs only what is missing; safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ccache pkg-config clang clang-format libclang-rt-14-dev
  libeigen3-dev libassimp-dev libtinygltf-dev libstb-dev libglm-dev libglu1-mesa-dev libegl-dev
  libcli11-dev libspdlog-dev libfmt-dev libyaml-cpp-dev nlohmann-json3-dev libgtest-dev
  libopengl-dev libegl-mesa0 libgl1-mesa-dri libopencv-dev libembree-dev zlib1g-dev
  libceres-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
command -v node >/dev/null 2>&1 || missing+=(nodejs)
command -v npm >/dev/null 2>&1 || missing+=(npm)
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The glTF validator (npm), pinned in tools/validator/package-lock.json.
if [ ! -d tools/validator/node_modules/gltf-validator ]; then
  (cd tools/validator && npm ci --no-audit --no-fund --loglevel=error)
fi
