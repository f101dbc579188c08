#!/usr/bin/env bash
# Build the libFuzzer harnesses with clang (ASan + UBSan) and run each on
# its seed corpus for a fixed time (default 20 s each, FUZZ_SECONDS to
# change). New inputs go to a scratch copy, so the repository's corpora
# stay the seeds; a crash leaves crash-* in build-fuzz and fails.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=${FUZZ_SECONDS:-20}
if ! command -v clang >/dev/null; then
  SUDO=""; [ "$(id -u)" != 0 ] && SUDO=sudo
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq clang >/dev/null
fi
CC=clang cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DSPLINECAST_FUZZ=ON -DBUILD_TESTING=OFF -DSPLINECAST_CLI=OFF -DSPLINECAST_WITH_EMBREE=OFF -DSPLINECAST_NATIVE=OFF >/dev/null
cmake --build build-fuzz --target fuzz_npy fuzz_store fuzz_script fuzz_api fuzz_scene \
  fuzz_scene_store fuzz_manifest fuzz_color
for h in npy store script api scene scene_store manifest color; do
  work=build-fuzz/corpus-$h
  rm -rf "$work" && mkdir -p "$work" && cp fuzz/corpus/$h/* "$work"/
  echo "fuzz_$h: ${SECONDS_EACH} s"
  (cd build-fuzz && ASAN_OPTIONS=detect_leaks=1 ./fuzz/fuzz_$h -max_total_time="$SECONDS_EACH" \
     -print_final_stats=0 -rss_limit_mb=2048 "corpus-$h" 2>&1 | tail -2)
done
rm -rf /tmp/splinecast-fuzz-scene-*
echo "fuzzing: no crash"
