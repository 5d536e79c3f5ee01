#!/usr/bin/env bash
# Installs what the module needs from Debian 12's archive (when missing), then configures and builds it.
# Usage: bash Utilities/setup.sh [BUILD_DIR]   (default: build)   Extra CMake options: SMSM_CMAKE_OPTIONS="..."
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${1:-build}

packages=(cmake ninja-build g++ pkg-config libinsighttoolkit5-dev libvtk9-dev libcgal-dev libeigen3-dev
  libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev clang-format xvfb xauth snakemake
  mricron-data elastix python3-numpy python3-nibabel python3-dev pybind11-dev python3-pytest)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "Installing: ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# shellcheck disable=SC2086
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release ${SMSM_CMAKE_OPTIONS:-} 2>&1 |
  grep -v -E "^(CMake Warning|  The imported target|  \"/usr/bin/gdcm|but this file does not exist|\* The |   \"/usr/lib/x86_64-linux-gnu/gdcm|but not all the files|Call Stack|  /usr/lib|  CMakeLists|  CMake/|This warning is for project developers|^$)" || true
cmake --build "$build_dir" -j "$(nproc)"
