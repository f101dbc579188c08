"""Running the splinecast command and reading its EXR files (with the
OpenEXR package), for the CLI suites."""
import os
import subprocess

import numpy as np
import OpenEXR

CLI = os.environ.get("SPLINECAST_CLI", "splinecast")


def run(*args, cwd=None, timeout=300):
    """The command's CompletedProcess (text output captured)."""
    return subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, cwd=cwd,
                          timeout=timeout)


def run_ok(*args, **kw):
    """run, asserting success (the message is its stderr)."""
    r = run(*args, **kw)
    assert r.returncode == 0, r.stderr
    return r


def channels(path):
    """Every channel of an EXR as float64 arrays."""
    with OpenEXR.File(str(path), separate_channels=True) as f:
        return {k: np.array(v.pixels, dtype=np.float64) for k, v in f.channels().items()}


def tau_of(path):
    return channels(path)["tau"]
