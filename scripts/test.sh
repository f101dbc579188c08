#!/usr/bin/env bash
# Set up, build, and run the whole test suite: the C unit tests, the Python
# tests against independent references (SciPy, the OpenEXR package), the
# install test of the example host program, and the Python binding's tests
# (on the package this tree builds, in build/python); all under CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
PY=python3
PIP="$PY -m pip install -q --disable-pip-version-check"
# The independent references: SciPy, the OpenEXR package, nibabel (NIfTI),
# tifffile (TIFF), dask (chunked arrays; dask.distributed's LocalCluster for
# splinecast.dask), mpmath (colour references), scikit-image (Otsu's threshold).
# The viewer's server (aiohttp) and its browser tests: Playwright for Python
# driving Debian's chromium (Playwright's own browser downloads are not used).
PYDEPS="numpy scipy pytest OpenEXR scikit-build-core nibabel tifffile dask distributed zarr pillow scikit-image aiohttp playwright mpmath"
if ! $PY -c "import numpy, scipy, pytest, OpenEXR, scikit_build_core, nibabel, tifffile, dask, dask.distributed, zarr, PIL, skimage, aiohttp, playwright, mpmath" 2>/dev/null; then
  $PIP $PYDEPS || $PIP --break-system-packages $PYDEPS
fi
# The Python package as users install it (scikit-build-core, this checkout);
# the tests themselves import the copy CMake builds in build/python.
$PIP --no-build-isolation ./bindings/python || $PIP --break-system-packages --no-build-isolation ./bindings/python
if ! command -v chromium >/dev/null; then
  SUDO=""; [ "$(id -u)" != 0 ] && SUDO=sudo
  $SUDO apt-get update -qq
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
fi
# The Rust binding's tests need cargo (rustup's, or Debian's).
export PATH="$HOME/.cargo/bin:$PATH"
if ! command -v cargo >/dev/null; then
  SUDO=""; [ "$(id -u)" != 0 ] && SUDO=sudo
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq cargo >/dev/null || true
fi
cmake -S . -B build -DPython3_EXECUTABLE="$(command -v $PY)" -DPython_EXECUTABLE="$(command -v $PY)" >/dev/null
cmake --build build
cd build && ctest --output-on-failure
