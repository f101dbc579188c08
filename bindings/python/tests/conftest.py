"""The binding under test must be the one this tree built: under CTest,
SPLINECAST_PYPKG names the package built beside the C library, and an
import of any other copy (an earlier pip install) is an error, not a pass."""
import os
import sys

import splinecast

# the independent references and comparison helpers shared with tests/python
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..",
                                "tests", "python"))

_want = os.environ.get("SPLINECAST_PYPKG")
if _want and not os.path.realpath(splinecast.__file__).startswith(os.path.realpath(_want)):
    raise ImportError(f"testing {splinecast.__file__}, not the package this tree built in {_want}")


import pytest  # noqa: E402


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """On CI (SPLINECAST_NO_SKIPS=1, set by .ci/run) a skip is a failure."""
    outcome = yield
    rep = outcome.get_result()
    if rep.skipped and os.environ.get("SPLINECAST_NO_SKIPS") == "1":
        rep.outcome = "failed"
        rep.longrepr = f"{item.nodeid}: skipped on CI, where nothing should be missing"
