import os
import sys

sys.path.insert(0, os.path.dirname(__file__))

import pytest  # noqa: E402


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """On CI (SPLINECAST_NO_SKIPS=1, set by .ci/run) a skip is a failure: the
    CI machine has every optional part, so a skip there would hide a test."""
    outcome = yield
    rep = outcome.get_result()
    if rep.skipped and os.environ.get("SPLINECAST_NO_SKIPS") == "1":
        rep.outcome = "failed"
        rep.longrepr = f"{item.nodeid}: skipped on CI, where nothing should be missing"
