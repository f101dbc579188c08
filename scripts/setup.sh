#!/usr/bin/env bash
# Install what splinecast needs on a fresh Debian machine (as root or with
# sudo), and build it into ./build.  Safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO=sudo; fi
need_apt=0
for p in cmake ninja-build gcc g++ libopenexr-dev libpng-dev pkg-config python3-pip libembree-dev libcjson-dev libnifti2-dev libtiff-dev; do
  dpkg -s "$p" >/dev/null 2>&1 || need_apt=1
done
if [ "$need_apt" = 1 ]; then
  $SUDO apt-get update -qq
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
    cmake ninja-build gcc g++ libopenexr-dev openexr libpng-dev pkg-config python3-pip \
    libembree-dev libcjson-dev libnifti2-dev libtiff-dev >/dev/null
fi
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build
