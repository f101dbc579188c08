#!/usr/bin/env bash
# Package the crates as they would be published, and prove that the
# packages build on their own: the workspace is copied to a scratch
# directory, the C sources this checkout holds (the library's directories,
# as git tracks them) go into the copy's splinecast-sys/csrc/, and
# `cargo package` builds each packaged crate from its .crate file alone.
# The checkout is never written to (a csrc/ in it would shadow the live
# sources in development builds).
#     bindings/rust/package.sh [OUT_DIR]    (default: a temporary directory)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
cargo=${CARGO:-cargo}
if [ $# -ge 1 ]; then
  work=$1
  mkdir -p "$work"
else
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
fi
rm -rf "$work/rust"
mkdir -p "$work/rust"
cp -r "$here/Cargo.toml" "$here/splinecast-sys" "$here/splinecast" "$work/rust/"
csrc="$work/rust/splinecast-sys/csrc"
mkdir -p "$csrc"
(cd "$root" && git ls-files -z CMakeLists.txt cmake core store session image scene lib cpp samples |
  xargs -0 cp --parents -t "$csrc")
CARGO_TARGET_DIR="$work/target" "$cargo" package --quiet \
  --manifest-path "$work/rust/Cargo.toml" --workspace
ls "$work/target/package/"*.crate
