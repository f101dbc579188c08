#!/usr/bin/env bash
# Install the build into a scratch prefix, then build and run the example
# host program against the installed package (CMake config and pkg-config),
# not the build tree.
set -euo pipefail
trap 'echo "install test: failed at line $LINENO: $BASH_COMMAND" >&2' ERR
build=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$src/docs/examples" -B "$work/host" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/host" >/dev/null
LD_LIBRARY_PATH="$work/prefix/lib" "$work/host/host"
"$work/host/host_static"
# the threaded C++ host (splinecast.hpp), one context a thread on one store
(cd "$work" && LD_LIBRARY_PATH="$work/prefix/lib" "$work/host/host_threads")
# scenes and EXR output, shared and static, through CMake and pkg-config
LD_LIBRARY_PATH="$work/prefix/lib" "$work/host/host_scene" "$work/scene.exr"
test -s "$work/scene.exr"
"$work/host/host_scene_static" "$work/scene_static.exr"
PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" cc -std=c99 "$src/docs/examples/host_scene.c" \
  $(PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" pkg-config --cflags --libs splinecast) \
  -o "$work/host_scene_pc"
LD_LIBRARY_PATH="$work/prefix/lib" "$work/host_scene_pc" "$work/scene_pc.exr"
PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" cc -std=c99 "$src/docs/examples/host_scene.c" \
  $(PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" pkg-config --cflags --libs splinecast-static) \
  -o "$work/host_scene_pc_static"
"$work/host_scene_pc_static" "$work/scene_pc_static.exr"
# the Rust crate against the installed library, found by pkg-config
# (feature `system`): its tests pass, and the test binaries link the
# installed shared library, not one built from the checkout
if [ -n "${CARGO:-}" ]; then
  features="system${SC_RUST_FEATURES:+,${SC_RUST_FEATURES#--features }}"
  PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" LD_LIBRARY_PATH="$work/prefix/lib" \
    CARGO_TARGET_DIR="$src/bindings/rust/target-installed" \
    "$CARGO" test --release --quiet --features "$features" \
    --manifest-path "$src/bindings/rust/Cargo.toml" >/dev/null
  t=$(ls -t "$src/bindings/rust/target-installed/release/deps"/flows-* | grep -v '\.d$' | head -n 1)
  # (ldd's output taken whole first: grep -q stopping early would give
  # ldd a SIGPIPE, and pipefail a failure)
  libs=$(LD_LIBRARY_PATH="$work/prefix/lib" ldd "$t")
  grep -q "$work/prefix/lib/libsplinecast.so" <<<"$libs" || {
    echo "install test: the Rust tests did not link the installed libsplinecast.so" >&2
    exit 1
  }
  echo "install test: Rust crate passed against the installed copy (pkg-config)"
fi
PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" cc -std=c99 "$src/docs/examples/host.c" \
  $(PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" pkg-config --cflags --libs splinecast) -lm -lpthread \
  -o "$work/host_pc"
LD_LIBRARY_PATH="$work/prefix/lib" "$work/host_pc"
# pkg-config --static: the static package links no shared splinecast
PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" cc -std=c99 "$src/docs/examples/host.c" \
  $(PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" pkg-config --cflags --libs splinecast-static) \
  -o "$work/host_pc_static"
libs=$(ldd "$work/host_pc_static")
if grep -q libsplinecast <<<"$libs"; then
  echo "install test: splinecast-static linked the shared library" >&2
  exit 1
fi
"$work/host_pc_static"
# a multiarch libdir, installed under DESTDIR as a distribution package would
# be: the pkg-config files find their prefix from where they are
cmake -S "$src" -B "$work/multi" -G Ninja -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF \
  -DSPLINECAST_CLI=OFF -DSPLINECAST_SCENES=OFF -DCMAKE_INSTALL_PREFIX=/usr \
  -DCMAKE_INSTALL_LIBDIR=lib/x86_64-linux-gnu >/dev/null
cmake --build "$work/multi" --target splinecast splinecast_static >/dev/null
DESTDIR="$work/dest" cmake --install "$work/multi" >/dev/null
pc="$work/dest/usr/lib/x86_64-linux-gnu/pkgconfig"
test "$(PKG_CONFIG_PATH="$pc" pkg-config --variable=libdir splinecast)" -ef \
  "$work/dest/usr/lib/x86_64-linux-gnu"
cc -std=c99 "$src/docs/examples/host.c" $(PKG_CONFIG_PATH="$pc" pkg-config --cflags --libs \
  splinecast) -lm -lpthread -o "$work/host_multi"
LD_LIBRARY_PATH="$work/dest/usr/lib/x86_64-linux-gnu" "$work/host_multi"
echo "install test passed"
