"""The package's version is the C header's, and the kernel path is
reported; a refused SPLINECAST_CPU fails the import with the reason."""
import os
import re
import subprocess
import sys

import splinecast as sc

ROOT = os.path.join(os.path.dirname(__file__), "..", "..", "..")


def test_version_is_the_headers():
    h = open(os.path.join(ROOT, "core", "splinecast.h")).read()
    v = ".".join(re.search(r"#define SC_VERSION_%s (\d+)" % p, h).group(1)
                 for p in ("MAJOR", "MINOR", "PATCH"))
    assert sc.__version__ == v
    cargo = open(os.path.join(ROOT, "bindings", "rust", "splinecast-sys", "Cargo.toml")).read()
    assert re.search(r'^version = "([^"]+)"', cargo, re.M).group(1) == v


def test_cpu_path_and_refusal():
    assert sc.cpu_path in ("generic", "avx2", "avx512", "native")
    env = dict(os.environ, SPLINECAST_CPU="pentium")
    r = subprocess.run([sys.executable, "-c", "import splinecast"], env=env,
                       capture_output=True, text=True)
    assert r.returncode != 0
    assert "SPLINECAST_CPU=pentium: unknown" in r.stderr
    env["SPLINECAST_CPU"] = "generic"
    r = subprocess.run([sys.executable, "-c", "import splinecast as s; print(s.cpu_path)"],
                       env=env, capture_output=True, text=True)
    if sc.cpu_path == "native":  # one set of kernels: any forcing is refused
        assert r.returncode != 0 and "SPLINECAST_NATIVE" in r.stderr
    else:
        assert r.returncode == 0 and r.stdout.strip() == "generic", r.stderr
