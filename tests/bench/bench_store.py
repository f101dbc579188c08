#!/usr/bin/env python3
"""Store benchmark: preprocessing time and peak RSS, store size and bytes
per weight, full render from the store, and its error against the direct
render, for the issue's cases.

    python3 tests/bench/bench_store.py [--cli build/cli/splinecast] [--runs 3]
                                       [--large] [--dir /tmp/bench]

Prints medians over --runs runs of each timed step (one process per run;
RSS from wait4 of that process)."""
import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile

import numpy as np


def run(cmd):
    """Run cmd; return (stdout+stderr, seconds wall, peak RSS in MB)."""
    import time
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    out = p.stdout.read()
    _, status, ru = os.wait4(p.pid, 0)
    p.returncode = os.waitstatus_to_exitcode(status)
    dt = time.perf_counter() - t0
    if p.returncode != 0:
        sys.exit("failed: %s\n%s" % (" ".join(map(str, cmd)), out))
    return out, dt, ru.ru_maxrss / 1024.0


def tau_of(path):
    import OpenEXR
    with OpenEXR.File(str(path), separate_channels=True) as f:
        ch = f.channels()
        return np.array(ch["tau"].pixels, np.float64), np.array(ch["A"].pixels) > 0


def case(cli, d, n, size, runs, errors):
    print("== %d^3 cubic mesh, %s, --dir 1,2,3" % (n, size))
    rng = np.random.default_rng(1)
    coeffs = os.path.join(d, "c%d.npy" % n)
    np.save(coeffs, rng.uniform(0, 100, (n, n, n)))
    store = os.path.join(d, "s%d.scs" % n)
    view = ["--coeffs", coeffs, "--dir", "1,2,3", "--size", size]
    pre_t, pre_rss = [], []
    for _ in range(runs):
        out, _, rss = run([cli, "preprocess", *view, "-o", store])
        pre_t.append(float(re.search(r"([0-9.]+) s$", out.strip()).group(1)))
        pre_rss.append(rss)
    info, _, _ = run([cli, "info", store])
    size_b = int(re.search(r"size\s+(\d+) bytes", info).group(1))
    entries = int(re.search(r"entries\s+(\d+)", info).group(1))
    bpw = re.search(r"bytes/weight (.*)", info).group(1)
    print("preprocess   median %.2f s (runs: %s), peak RSS median %.0f MB (max %.0f)" %
          (statistics.median(pre_t), ", ".join("%.2f" % t for t in pre_t),
           statistics.median(pre_rss), max(pre_rss)))
    print("store        %.1f MB, %d entries, bytes/weight %s" % (size_b / 1e6, entries, bpw))
    ren_t, ren_rss = [], []
    for _ in range(max(runs, 5)):
        out, _, rss = run([cli, "render", "--store", store, "--coeffs", coeffs, "--out",
                           os.path.join(d, "s.exr")])
        ren_t.append(float(re.search(r"in ([0-9.]+) s", out).group(1)))
        ren_rss.append(rss)
    print("store render median %.3f s (runs: %s), peak RSS %.0f MB (page cache 64 MB)" %
          (statistics.median(ren_t), ", ".join("%.3f" % t for t in ren_t), max(ren_rss)))
    if not errors:
        os.remove(store)
        return
    out, _, _ = run([cli, "render", *view, "--out", os.path.join(d, "d.exr")])
    direct_t = float(re.search(r"in ([0-9.]+) s", out).group(1))
    td, a = tau_of(os.path.join(d, "d.exr"))
    print("direct render %.3f s" % direct_t)
    for bound in ["tight", "paper"]:
        run([cli, "preprocess", *view, "-o", store, "--bound", bound])
        run([cli, "render", "--store", store, "--coeffs", coeffs, "--out",
             os.path.join(d, "s.exr")])
        ts, _ = tau_of(os.path.join(d, "s.exr"))
        err = np.abs(ts - td)[a]
        rel = err / np.maximum(np.abs(td[a]), 1e-300)
        print("error 8 bits %-5s: max |dtau| %.4g (%.2e of max tau %.4g), RMS %.4g, "
              "median relative %.2e, 99th pct relative %.2e" %
              (bound, err.max(), err.max() / np.abs(td).max(), np.abs(td).max(),
               np.sqrt(np.mean(err ** 2)), np.median(rel), np.percentile(rel, 99)))
    os.remove(store)


def main():
    ap = argparse.ArgumentParser()
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--cli", default=os.path.join(here, "..", "..", "build", "cli", "splinecast"))
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--large", action="store_true", help="also 256^3 at 1024x1024")
    ap.add_argument("--dir", default=None, help="scratch directory (default: a temp dir)")
    args = ap.parse_args()
    d = args.dir or tempfile.mkdtemp(prefix="splinecast-bench-")
    os.makedirs(d, exist_ok=True)
    print("cpus %d, scratch %s" % (os.cpu_count(), d))
    case(args.cli, d, 121, "512x512", args.runs, errors=True)
    if args.large:
        case(args.cli, d, 256, "1024x1024", 1, errors=False)


if __name__ == "__main__":
    main()
