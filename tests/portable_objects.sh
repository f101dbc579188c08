#!/usr/bin/env bash
# A portable build uses vector registers wider than SSE (ymm, zmm) only in
# the kernel copies for AVX2 and AVX-512, which run only when the CPU has
# them: every other object of the library, the CLI and the Python
# extension is baseline x86-64.  And those copies do use them (else the
# dispatch would gain nothing).
set -euo pipefail
build=$1
cd "$build"
bad=0
# (not the Rust test's deliberately native build, rust-native-target)
mapfile -t objs < <(find . -path ./tests/rust-native-target -prune -o \
  -path '*CMakeFiles/*.dir/*' -name '*.o' \( -path '*splinecast_*' -o -path '*test_core*' \) \
  -print | sort)
test "${#objs[@]}" -gt 20
wide() { objdump -d --no-show-raw-insn "$1" | grep -cE '%[yz]mm' || true; }
for o in "${objs[@]}"; do
  n=$(wide "$o")
  case "$o" in
    *_kernels_avx2.dir/*|*_kernels_avx512.dir/*)
      if [ "$n" = 0 ]; then
        echo "portable: $o: the kernel copy has no AVX instructions" >&2; bad=1
      fi ;;
    *)
      if [ "$n" != 0 ]; then
        echo "portable: $o uses ymm/zmm registers outside the dispatched kernels" >&2; bad=1
      fi ;;
  esac
done
test $bad = 0
echo "portable: ${#objs[@]} objects checked"
