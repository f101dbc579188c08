#!/usr/bin/env python3
"""Binding overhead: a Python call beyond the C call.

    python3 bindings/python/bench_binding.py [--build build]

- single-coefficient call that changes nothing (value 0: the C side only
  checks it and returns) gives the crossing cost alone; a real update next
  to the previous one gives the total;
- a batch of 10^4 random edits from Python (s.add with arrays) against the
  same batch size from C (build/tests/bench_session batch), one run each,
  medians of 21, on the same store.
"""
import argparse
import atexit
import os
import re
import shutil
import subprocess
import tempfile
import time

import numpy as np

import splinecast as sc


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.path.join(here, "..", "..", "build"))
    a = ap.parse_args()
    d = tempfile.mkdtemp(prefix="splinecast-binding-")
    atexit.register(shutil.rmtree, d, True)  # leave nothing behind
    P = np.random.default_rng(1).uniform(0, 100, (64, 64, 64))
    np.save(os.path.join(d, "c.npy"), P)
    vol = sc.Volume(P)
    cam = vol.camera(256, 256, dir=(1, 2, 3))
    store = os.path.join(d, "s.scs")
    sc.preprocess(vol, cam, store)
    with sc.Store(store, mem="4G") as st, sc.Session(st, P) as s:
        N = 200000
        raw = s._raw
        t0 = time.perf_counter()
        for _ in range(N):
            raw.edit1(1, 30, 30, 30, 0.0)
        noop = (time.perf_counter() - t0) / N * 1e6
        t0 = time.perf_counter()
        for _ in range(N):
            s.add1(30, 30, 30, 0.0)
        noop_wrapped = (time.perf_counter() - t0) / N * 1e6
        print("no-op single edit: %.3f us through _splinecast, %.3f us through Session.add1"
              % (noop, noop_wrapped))
        at = [32, 32, 32]
        rng = np.random.default_rng(2)
        times = []
        for it in range(20000):
            ax = rng.integers(3)
            at[ax] = int(np.clip(at[ax] + rng.choice((-1, 1)), 4, 59))
            t1 = time.perf_counter()
            s.add1(at[0], at[1], at[2], 0.5)
            times.append(time.perf_counter() - t1)
        print("single edit, neighbour walk, from Python: p50 %.3f us" % (np.median(times) * 1e6))
        runs = []
        for r in range(22):
            ijk = np.stack([rng.integers(0, 64, 10000) for _ in range(3)], axis=1)
            dv = rng.random(10000) - 0.5
            t1 = time.perf_counter()
            s.add(ijk, dv)
            if r:
                runs.append(time.perf_counter() - t1)
        py = np.median(runs) * 1e6
        print("Python: batch of 10^4 random edits   n=21     p50 %9.3f us" % py)
    bench = os.path.join(a.build, "tests", "bench_session")
    out = subprocess.run([bench, "batch", store, os.path.join(d, "c.npy")],
                         capture_output=True, text=True).stdout
    print(out.strip())
    c = float(re.search(r"p50\s+([0-9.]+) us", out).group(1))
    print("batch: Python / C = %.3f" % (py / c))


if __name__ == "__main__":
    main()
