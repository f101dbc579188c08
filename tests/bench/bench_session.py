#!/usr/bin/env python3
"""Session benchmark: builds the stores it needs, then runs
build/tests/bench_session for
  - 121^3 at 512x512, --dir 1,2,3, every page resident: single-coefficient
    updates (random and neighbour walk), 5^3 brushes, with shading (chair
    scene), storeless;
  - out of core: 121^3 at 640x640 (a 587 MB store, 9x the budget) under a
    64 MB page cache, the file dropped from the OS cache first: strokes of
    5^3 brushes at 10 per second.

    python3 tests/bench/bench_session.py [--build build] [--dir /tmp/bench] [--mem 64M]
"""
import argparse
import os
import subprocess
import sys
import tempfile

import numpy as np


def sh(cmd):
    print("$", " ".join(map(str, cmd)), flush=True)
    r = subprocess.run(list(map(str, cmd)), text=True)
    if r.returncode:
        sys.exit(r.returncode)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.path.join(here, "..", "..", "build"))
    ap.add_argument("--dir", default=None)
    ap.add_argument("--mem", default="64M")
    a = ap.parse_args()
    d = a.dir or tempfile.mkdtemp(prefix="splinecast-bench-")
    os.makedirs(d, exist_ok=True)
    cli = os.path.join(a.build, "cli", "splinecast")
    bench = os.path.join(a.build, "tests", "bench_session")
    coeffs = os.path.join(d, "c121.npy")
    if not os.path.exists(coeffs):
        np.save(coeffs, np.random.default_rng(1).uniform(0, 100, (121, 121, 121)))
    stores = {}
    for size in ["512x512", "640x640"]:
        stores[size] = os.path.join(d, "s121-%s.scs" % size)
        if not os.path.exists(stores[size]):
            sh([cli, "preprocess", "--coeffs", coeffs, "--dir", "1,2,3", "--size", size, "-o",
                stores[size]])
    mult = {"K": 1 << 10, "M": 1 << 20, "G": 1 << 30}
    mem = int(float(a.mem[:-1]) * mult[a.mem[-1]]) if a.mem[-1] in mult else int(a.mem)
    sh([bench, "resident", stores["512x512"], coeffs])
    sh([bench, "stroke", stores["640x640"], coeffs, mem])


if __name__ == "__main__":
    main()
