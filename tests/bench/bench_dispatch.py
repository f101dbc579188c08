#!/usr/bin/env python3
"""Run-time dispatch against a -march=native build: the dense 121^3 render
at 512^2 (bench_render) and the 121^3 preprocessing at 512^2 (the CLI),
for each kernel path of this build (SPLINECAST_CPU) and for a reference
build configured with -DSPLINECAST_NATIVE=ON.  Runs are interleaved
(reference, then each path, repeated) so that the machine's drift hits
all alike; prints medians and the ratios to the reference.

    python3 tests/bench/bench_dispatch.py --ref REF_BUILD [--build build]
                                          [--rounds 5] [--paths avx512,avx2,generic]
"""
import argparse
import os
import re
import statistics
import subprocess
import tempfile
import time

import numpy as np


def render_time(build, env):
    out = subprocess.run([os.path.join(build, "tests", "bench_render"), "3", "0", "121", "512",
                          "dense"], capture_output=True, text=True, env=env, check=True).stdout
    return float(re.search(r"^transparent\s+median ([0-9.]+) s", out, re.M).group(1))


def preprocess_time(build, env, coeffs, store):
    cmd = [os.path.join(build, "cli", "splinecast"), "preprocess", "--coeffs", coeffs,
           "--dir", "1,2,3", "--size", "512x512", "-o", store]
    t0 = time.perf_counter()
    subprocess.run(cmd, capture_output=True, env=env, check=True)
    return time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ref", required=True, help="a build with -DSPLINECAST_NATIVE=ON")
    ap.add_argument("--build", default="build")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--paths", default="avx512,avx2,generic")
    a = ap.parse_args()
    paths = a.paths.split(",")
    runs = {"native": (a.ref, {})}
    for p in paths:
        runs[p] = (a.build, {"SPLINECAST_CPU": p})
    with tempfile.TemporaryDirectory() as d:
        coeffs = os.path.join(d, "c121.npy")
        np.save(coeffs, np.random.default_rng(1).uniform(0, 100, (121, 121, 121)))
        rt = {k: [] for k in runs}
        pt = {k: [] for k in runs}
        for _ in range(a.rounds):
            for k, (b, extra) in runs.items():
                env = dict(os.environ, **extra)
                env.pop("SPLINECAST_CPU", None) if k == "native" else None
                rt[k].append(render_time(b, env))
                pt[k].append(preprocess_time(b, env, coeffs, os.path.join(d, "s.scs")))
    base_r, base_p = statistics.median(rt["native"]), statistics.median(pt["native"])
    print("%-8s %22s %8s %22s %8s" % ("kernels", "render 121^3 dense", "ratio",
                                      "preprocess 121^3", "ratio"))
    for k in runs:
        mr, mp = statistics.median(rt[k]), statistics.median(pt[k])
        print("%-8s %20.3f s %8.3f %20.2f s %8.3f" % (k, mr, mr / base_r, mp, mp / base_p))
    print("(medians of %d interleaved rounds; render: bench_render's median of 3, 2 threads)"
          % a.rounds)


if __name__ == "__main__":
    main()
