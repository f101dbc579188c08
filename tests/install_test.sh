#!/usr/bin/env bash
# Install the build into a scratch prefix, then build and run the example
# host program against the installed package (CMake config and pkg-config),
# not the build tree.
set -euo pipefail
build=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$src/docs/examples" -B "$work/host" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/host" >/dev/null
LD_LIBRARY_PATH="$work/prefix/lib" "$work/host/host"
"$work/host/host_static"
PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" cc -std=c99 "$src/docs/examples/host.c" \
  $(PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" pkg-config --cflags --libs splinecast) -lm -lpthread \
  -o "$work/host_pc"
LD_LIBRARY_PATH="$work/prefix/lib" "$work/host_pc"
echo "install test passed"
