#!/usr/bin/env bash
# Installs the Debian packages Anima needs, only those missing (quiet when nothing is missing),
# then configures and builds into build/. Sourced by play.sh and test.sh.
set -euo pipefail

ANIMA_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
ANIMA_BUILD="${ANIMA_BUILD:-$ANIMA_ROOT/build}"

anima_packages=(
  g++ cmake ninja-build pkg-config git
  libeigen3-dev libglm-dev libglfw3-dev libx11-dev libxext-dev libvulkan-dev mesa-vulkan-drivers
  vulkan-tools
  glslang-tools glslang-dev libtinygltf-dev nlohmann-json3-dev doctest-dev liblbfgspp-dev
  libnanoflann-dev libcli11-dev libstb-dev libimgui-dev liblapack-dev libopenblas-dev vulkan-validationlayers
  xvfb xauth
)

anima_install_missing() {
  local missing=()
  for p in "${anima_packages[@]}" "$@"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "anima: installing ${missing[*]}"
  local sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

anima_build() {
  local jobs
  jobs="$(nproc 2>/dev/null || echo 2)"
  if [ ! -f "$ANIMA_BUILD/build.ninja" ]; then
    cmake -S "$ANIMA_ROOT" -B "$ANIMA_BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
  fi
  cmake --build "$ANIMA_BUILD" --parallel "$jobs"
}
