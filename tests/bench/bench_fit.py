#!/usr/bin/env python3
"""Fitting benchmark: `splinecast fit` (the whole command, file to file)
against scipy.ndimage.spline_filter on the same data in memory, and the
peak memory of a large fit.

    python3 tests/bench/bench_fit.py [--cli build/cli/splinecast] [--large]

- 256^3 float32 samples, cubic on every axis: the median of 5 runs of
  SciPy, then of 5 runs of the command on a memory file system (/dev/shm)
  and on the disk, and the ratios (SciPy / splinecast);
- with --large, 512^3 float32 (512 MB in, 1.09 GB of coefficients out):
  the time and the command's peak RSS against the output size.
"""
import argparse
import os
import resource
import shutil
import statistics
import subprocess
import tempfile
import time

import numpy as np
from scipy import ndimage


def peak_rss_of(cmd):
    """Run cmd; its wall time and peak RSS in bytes (RUSAGE_CHILDREN of a
    fresh child: the maximum over the children waited for so far, so the
    large run goes first in its own process)."""
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    dt = time.perf_counter() - t0
    return dt, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", default=os.path.join(here, "..", "..", "build", "cli", "splinecast"))
    ap.add_argument("--large", action="store_true")
    ap.add_argument("--runs", type=int, default=5)
    a = ap.parse_args()
    d = tempfile.mkdtemp(prefix="splinecast-fit-")
    try:
        run(a, d)
    finally:
        shutil.rmtree(d, ignore_errors=True)


def run(a, d):
    rng = np.random.default_rng(1)
    if a.large:
        n = 512
        path = os.path.join(d, "big.npy")
        m = np.lib.format.open_memmap(path, mode="w+", dtype=np.float32, shape=(n, n, n))
        for i in range(0, n, 32):
            m[i:i + 32] = rng.uniform(0, 100, (min(32, n - i), n, n)).astype(np.float32)
        del m
        dt, rss = peak_rss_of([a.cli, "fit", path, "-o", os.path.join(d, "bigfit.json")])
        out = os.path.getsize(os.path.join(d, "bigfit.npy"))
        print(f"fit 512^3 float32: {dt:.2f} s, peak RSS {rss / 2**20:.0f} MB, output "
              f"{out / 2**20:.0f} MB, RSS - output = {(rss - out) / 2**20:.0f} MB")
        return
    n = 256
    s = rng.uniform(0, 100, (n, n, n)).astype(np.float32)
    sp_t = []
    for _ in range(a.runs):
        t0 = time.perf_counter()
        ndimage.spline_filter(s, order=3, mode="mirror", output=np.float64)
        sp_t.append(time.perf_counter() - t0)
    p = statistics.median(sp_t)
    print(f"scipy.ndimage.spline_filter 256^3 float32 in memory: median {p:.3f} s "
          f"({a.runs} runs, {os.cpu_count()} CPUs)")
    # file to file on a memory file system (the computation) and on the disk
    # (with the fsync that every splinecast output gets before its rename)
    places = [("tmpfs", "/dev/shm")] if os.path.isdir("/dev/shm") else []
    places.append(("disk", d))
    for label, where in places:
        w = tempfile.mkdtemp(prefix="splinecast-fit-", dir=where)
        try:
            time_fit(a, w, s, label, where, p)
        finally:
            shutil.rmtree(w, ignore_errors=True)


def time_fit(a, w, s, label, where, p):
    """The median of a.runs fits of s, file to file in w, against SciPy's p."""
    path = os.path.join(w, "s.npy")
    np.save(path, s)
    cli_t = []
    for k in range(a.runs):
        # a new output each run: replacing the last one would add the file
        # system's unlink of 135 MB to the fit
        t0 = time.perf_counter()
        subprocess.run([a.cli, "fit", path, "-o", os.path.join(w, f"fitted{k}.json")],
                       check=True, stdout=subprocess.DEVNULL)
        cli_t.append(time.perf_counter() - t0)
        os.remove(os.path.join(w, f"fitted{k}.npy"))
    c = statistics.median(cli_t)
    print(f"splinecast fit 256^3 float32, cubic, file to file on {label} ({where}): median "
          f"{c:.3f} s, scipy / splinecast = {p / c:.2f}")

if __name__ == "__main__":
    main()
