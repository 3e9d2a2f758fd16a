#!/usr/bin/env bash
# Installs the Debian 12 packages headmotion needs (skips those already installed) and builds
# Release into build/. Idempotent: a second run installs nothing and rebuilds only what changed.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libsndfile1-dev libsamplerate0-dev zlib1g-dev
  libgtest-dev libgmock-dev
  sptk espeak-ng sox bc
  clang libclang-rt-14-dev
  nlohmann-json3-dev libstb-dev
  libcairo2-dev fonts-dejavu-core poppler-utils
  python3-numpy python3-scipy python3-pandas
  libtinygltf-dev libglm-dev libosmesa6-dev libegl-dev libegl-mesa0 libmeshoptimizer-dev
  libavcodec-dev libavformat-dev libswscale-dev libavutil-dev ffmpeg
  libglfw3-dev libimgui-dev xvfb xauth
  portaudio19-dev
  jackd2 libjack-jackd2-dev libasound2-plugins
  chromium chromium-driver
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo_cmd apt-get update -qq
  $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The MUSHRA page test drives Debian's chromium with playwright-core (tests/mushra, locked by
# package-lock.json). Node.js and npm: the machine's own if present, else Debian's.
if ! command -v npm >/dev/null 2>&1; then
  sudo_cmd=""
  [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends nodejs npm
fi
if [ ! -d "$here/tests/mushra/node_modules/playwright-core" ]; then
  echo "setup: npm ci in tests/mushra"
  npm ci --prefix "$here/tests/mushra" --no-audit --no-fund --loglevel=error
fi

build_type=${HEADMOTION_BUILD_TYPE:-Release}
build_dir=${HEADMOTION_BUILD_DIR:-$here/build}
cmake -S "$here" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="$build_type" ${HEADMOTION_CMAKE_ARGS:-} >/dev/null
cmake --build "$build_dir" -j "$(nproc)"
