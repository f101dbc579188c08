#!/usr/bin/env bash
# Set up, build, and run the whole test suite: the C unit tests, the Python
# tests against independent references (SciPy, the OpenEXR package), and
# the install test of the example host program; all under CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
PY=python3
if ! $PY -c "import numpy, scipy, pytest, OpenEXR" 2>/dev/null; then
  $PY -m pip install -q --disable-pip-version-check numpy scipy pytest OpenEXR \
    || $PY -m pip install -q --break-system-packages numpy scipy pytest OpenEXR
fi
cmake -S . -B build -DPython3_EXECUTABLE="$(command -v $PY)" >/dev/null
cmake --build build
cd build && ctest --output-on-failure
