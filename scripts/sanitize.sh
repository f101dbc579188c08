#!/usr/bin/env bash
# The test suite under AddressSanitizer and UndefinedBehaviorSanitizer:
# the C unit tests (core and scene), the fuzz regressions, and the Python
# tests of the CLI and of the library (through ctypes, with the sanitizer
# runtimes preloaded into Python).  Run by .ci/run after scripts/test.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DSPLINECAST_SANITIZE=ON \
  -DSPLINECAST_NATIVE=OFF >/dev/null
cmake --build build-asan
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
# the C suite under each kernel path with a sampled out-of-memory sweep,
# and the full sweep once
(cd build-asan && SC_OOM_STEP=101 ctest --output-on-failure -R "^core_cpu_|^scene$|fuzz_regress" &&
  ctest --output-on-failure -R "^core\.out_of_memory_sweep$")
# Python cannot be instrumented; the library and the CLI are.  Leak
# reports would be Python's own, so leaks are checked by the C tests.
# The browser viewer's tests are left out: a browser does not start with
# the sanitizer runtimes preloaded; so are the Dask tests, whose cluster
# of worker processes would start under them too (both run in
# scripts/test.sh).
ASAN_RT=$(gcc -print-file-name=libasan.so)
UBSAN_RT=$(gcc -print-file-name=libubsan.so)
SPLINECAST_LIB="$PWD/build-asan/lib/libsplinecast.so" \
SPLINECAST_CLI="$PWD/build-asan/cli/splinecast" \
LD_PRELOAD="$ASAN_RT $UBSAN_RT" ASAN_OPTIONS=detect_leaks=0 \
  python3 -m pytest -q tests/python --ignore=tests/python/test_viewer.py \
    --ignore=tests/python/test_dask.py
# ThreadSanitizer: the tests whose threads share objects (the pool and its
# kept threads, the host's executor, sessions of many threads on one store with a budget of
# four pages, concurrent renders and preprocessing), each kernel path's
# default once.  TSan reports make a test fail (halt_on_error).
cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSPLINECAST_TSAN=ON \
  -DSPLINECAST_NATIVE=OFF >/dev/null
cmake --build build-tsan --target test_core
TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 build-tsan/tests/test_core \
  sessions_share_a_small_store host_executor render_threads_identical store_threads_identical \
  errors_in_the_callers_context session_create_progress progress_and_cancel kept_threads
echo "sanitizers: clean"
