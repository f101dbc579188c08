#!/usr/bin/env python3
"""The benchmark report: the paper's Tables 1 and 2 beside ours, error
against run time (exact integration vs SciPy ray marching; quantization
bits x bound), storeless vs store-backed updates, scaling with mesh and
image size with fitted exponents, and footprint tables against page
stores. Rewrites the blocks between the report markers in
docs/performance.md and the plots in docs/images/.

    pip install ./bindings/python matplotlib
    python3 tests/bench/report.py [--runs 3] [--only footprints] [--bench build/tests]

The paper's tables and the sections after them use page stores (what the
paper measured); the footprint-tables section compares both kinds.

Outside the test suite: it takes several minutes.
"""
import argparse
import math
import os
import re
import statistics
import subprocess
import tempfile
import time

import numpy as np
from scipy import ndimage

import splinecast as sc

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..", "..")
DOCS = os.path.join(ROOT, "docs")

PAPER = {  # Tables 1 and 2 (SGI Onyx, 180 MHz R10000)
    "slide": dict(dims=(68, 74, 107), pre="4 h", size="250 MB", t=118, ts=29, u=3.5e-5, us=1.55e-4),
    "chair": dict(dims=(91, 90, 80), pre="7 h", size="400 MB", t=182, ts=42, u=4.5e-5, us=1.85e-4),
    "face": dict(dims=(121, 121, 121), pre="20 h", size="1 GB", t=491, ts=65, u=4.6e-5, us=2.36e-4),
}


def machine():
    model = "unknown CPU"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return "%d cores, %s" % (os.cpu_count(), model)


def scene(dims, seed):
    """Smooth solids in [0, 100] (iso 50 on their surfaces): a few balls
    and slabs, like the demo scenes; deterministic."""
    rng = np.random.default_rng(seed)
    g = [np.arange(n) + 2.0 for n in dims]  # coefficient positions
    X, Y, Z = np.meshgrid(*g, indexing="ij")
    d = np.full(dims, 1e9)
    for _ in range(5):
        c = [rng.uniform(0.3, 0.7) * n for n in dims]
        r = rng.uniform(0.12, 0.25) * min(dims)
        d = np.minimum(d, np.sqrt((X - c[0]) ** 2 + (Y - c[1]) ** 2 + (Z - c[2]) ** 2) - r)
    lo = [0.2 * n for n in dims]
    hi = [0.8 * n for n in dims]
    slab = np.maximum.reduce([lo[0] - X, X - hi[0], 0.45 * dims[1] - Y, Y - 0.55 * dims[1],
                              lo[2] - Z, Z - hi[2]])
    d = np.minimum(d, slab)
    t = np.clip(0.5 - 0.5 * d / 3.0, 0, 1)
    return 100 * t * t * (3 - 2 * t)


def timed(f, runs):
    ts = []
    out = None
    for _ in range(runs):
        t0 = time.perf_counter()
        out = f()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), out


def cli(args):
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode:
        raise SystemExit("failed: %s\n%s" % (" ".join(map(str, args)), r.stderr))
    return r.stdout + r.stderr


def update_times(st, P, iso, n=3000):
    """Median single-coefficient update (neighbour walk) through Python."""
    kw = {} if iso is None else {"iso": iso}
    with sc.Session(st, P, **kw) as s:
        dims = P.shape
        at = [d // 2 for d in dims]
        rng = np.random.default_rng(3)
        ts = []
        for _ in range(n):
            a = int(rng.integers(3))
            at[a] = int(np.clip(at[a] + rng.choice((-1, 1)), 4, dims[a] - 5))
            t0 = time.perf_counter()
            s.add1(at[0], at[1], at[2], 1.0)
            ts.append(time.perf_counter() - t0)
        return float(np.median(ts))


def brush_times(st, P, n=200):
    """Median 5^3 batch at random places, pages resident (a first pass over
    the same places reads them)."""
    rng = np.random.default_rng(4)
    blocks = []
    for _ in range(n):
        base = [int(rng.integers(4, d - 9)) for d in P.shape]
        blocks.append(np.array([[base[0] + i, base[1] + j, base[2] + k] for i in range(5)
                                for j in range(5) for k in range(5)]))
    one = np.full(125, 1.0)
    with sc.Session(st, P) as s:
        for ijk in blocks:
            s.add(ijk, one)
        ts = []
        for ijk in blocks:
            t0 = time.perf_counter()
            s.add(ijk, one)
            ts.append(time.perf_counter() - t0)
        return float(np.median(ts))


def tables(tmp, runs, out):
    out.append("### The paper's Tables 1 and 2, and ours")
    out.append("")
    out.append("Synthetic scenes of the paper's mesh sizes (smooth solids, 0 = empty to 100 = "
               "solid, iso 50), cubic, 512x512, `--dir 1,2,3`; ours on %s, medians of %d runs "
               "(updates: median of 3000, through the Python binding, about 0.2 us of it the "
               "binding). Paper: SGI Onyx, 180 MHz R10000." % (machine(), runs))
    out.append("")
    out.append("| scene | mesh | preprocessing (paper) | store (paper) | full render, transparent "
               "(paper) | full render, shaded (paper) | store render | one coefficient, "
               "transparent (paper) | one coefficient, shaded (paper) |")
    out.append("|---|---|---|---|---|---|---|---|---|")
    for seed, (name, p) in enumerate(PAPER.items()):
        P = scene(p["dims"], seed)
        npy = os.path.join(tmp, name + ".npy")
        np.save(npy, P)
        vol = sc.Volume(P)
        cam = vol.camera(512, 512, dir=(1, 2, 3))
        store = os.path.join(tmp, name + ".scs")
        t_pre, _ = timed(lambda: sc.preprocess(vol, cam, store, footprints="pages"), runs)
        size = os.path.getsize(store)
        t_tr, _ = timed(lambda: sc.render(vol, cam), runs)
        t_sh, _ = timed(lambda: sc.render(vol, cam, iso=50), runs)
        with sc.Store(store) as st:
            t_st, _ = timed(lambda: st.render(P), runs)
            u = update_times(st, P, None)
            us = update_times(st, P, 50)
        out.append("| %s | %dx%dx%d | %.2f s (%s) | %.0f MB (%s) | %.3f s (%d s) | %.3f s (%d s) | "
                   "%.3f s | %.2f us (%.0f us) | %.1f us (%.0f us) |" % (
                       name, *p["dims"], t_pre, p["pre"], size / 1e6, p["size"], t_tr, p["t"], t_sh,
                       p["ts"], t_st, u * 1e6, p["u"] * 1e6, us * 1e6, p["us"] * 1e6))
        print(out[-1], flush=True)
    out.append("")
    return os.path.join(tmp, "face.npy"), os.path.join(tmp, "face.scs")


def march_tau(P, cam, W, H, k):
    """Ray marching with SciPy: midpoint samples, k per cell of chord,
    q evaluated by map_coordinates(order=3, prefilter=False), which is this
    cubic B-spline up to the index shift of 2."""
    n = np.array(P.shape, float)
    lo, hi = np.full(3, 3.0), n
    taus = np.zeros((H, W))
    pts_all, w_all, pix = [], [], []
    for r in range(H):
        for c in range(W):
            o, d, smin = cam.ray(c, r)
            o, d = np.array(o), np.array(d)
            t1, t2 = (lo - o) / np.where(d == 0, 1e-300, d), (hi - o) / np.where(d == 0, 1e-300, d)
            sa, sb = np.max(np.minimum(t1, t2)), np.min(np.maximum(t1, t2))
            if not sb > sa:
                continue
            m = max(1, int(math.ceil((sb - sa) * k)))
            ds = (sb - sa) / m
            s = sa + (np.arange(m) + 0.5) * ds
            pts_all.append(o[None, :] + s[:, None] * d[None, :] - 2.0)
            w_all.append(np.full(m, ds))
            pix.append(np.full(m, r * W + c))
    pts = np.concatenate(pts_all).T
    q = ndimage.map_coordinates(P, pts, order=3, prefilter=False, mode="nearest")
    np.add.at(taus.reshape(-1), np.concatenate(pix), q * np.concatenate(w_all))
    return taus


def error_vs_time(face_npy, face_store, tmp, runs, out, plt):
    P = np.load(face_npy)
    vol = sc.Volume(P)
    W = H = 128
    cam = vol.camera(W, H, dir=(1, 2, 3))
    t_exact, img = timed(lambda: sc.render(vol, cam, threads=1), runs)
    exact = img.tau.copy()
    a = img.alpha > 0
    scale = np.abs(exact[a]).max()
    out.append("### Exact integration against ray marching (SciPy)")
    out.append("")
    out.append("121^3 face scene at %dx%d, `--dir 1,2,3`, one thread each; marching samples q at "
               "the midpoints of k steps per unit of chord (one knot cell is one unit) with "
               "`scipy.ndimage.map_coordinates(order=3, prefilter=False)` and sums q ds. Errors "
               "of tau over the pixels whose ray meets D, relative to the largest tau." % (W, H))
    out.append("")
    out.append("| method | time | ratio to exact | max error | RMS error |")
    out.append("|---|---|---|---|---|")
    out.append("| splinecast exact (Gauss-Legendre per segment) | %.3f s | 1 | rounding: not "
               "measured here, see `docs/stability.md` | |" % t_exact)
    pts = []
    for k in [1, 2, 4, 8]:
        t_m, tau_m = timed(lambda: march_tau(P, cam, W, H, k), 1)
        err = np.abs(tau_m - exact)[a] / scale
        out.append("| marching, %d samples per cell | %.2f s | %.0f | %.2e | %.2e |" % (
            k, t_m, t_m / t_exact, err.max(), math.sqrt(np.mean(err ** 2))))
        pts.append((t_m, err.max(), math.sqrt(np.mean(err ** 2))))
        print(out[-1], flush=True)
    out.append("")
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", label="marching, max error")
    ax.loglog([p[0] for p in pts], [p[2] for p in pts], "s--", label="marching, RMS error")
    ax.axvline(t_exact, color="g", ls=":", label="splinecast exact: run time (error at rounding)")
    for p, k in zip(pts, [1, 2, 4, 8]):
        ax.annotate("%d/cell" % k, (p[0], p[1]), textcoords="offset points", xytext=(4, 4))
    ax.set_xlabel("run time (s), %dx%d, one thread" % (W, H))
    ax.set_ylabel("error of tau / max tau")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(DOCS, "images", "bench-marching.png"), dpi=110)
    out.append("![error against run time](images/bench-marching.png)")
    out.append("")


def quantization(face_npy, tmp, runs, out, plt):
    P = np.load(face_npy)
    vol = sc.Volume(P)
    cam = vol.camera(512, 512, dir=(1, 2, 3))
    exact = sc.render(vol, cam)
    tau_e = exact.tau.copy()
    a = exact.alpha > 0
    sigma = a.sum() / (3 * np.abs(tau_e[a]).sum())
    T_e = np.exp(-sigma * tau_e)
    scale = np.abs(tau_e[a]).max()
    out.append("### Quantization: bits and bound")
    out.append("")
    out.append("121^3 face scene, 512x512; tau errors relative to the largest tau, T = exp(-sigma "
               "tau) with the display sigma %.3g; update = one coefficient, neighbour walk." % sigma)
    out.append("")
    out.append("| bits | bound | store | preprocessing | update | RMS tau | max tau | RMS T | max T |")
    out.append("|---|---|---|---|---|---|---|---|---|")
    res = {}
    for bits in [4, 6, 8, 12, 16]:
        for bound in ["tight", "paper"]:
            path = os.path.join(tmp, "q.scs")
            t_pre, _ = timed(lambda: sc.preprocess(vol, cam, path, bits=bits, bound=bound,
                                                   footprints="pages"), 1)
            size = os.path.getsize(path)
            with sc.Store(path) as st:
                tau = st.render(P).tau
                u = update_times(st, P, None, n=2000)
            et = np.abs(tau - tau_e)[a] / scale
            eT = np.abs(np.exp(-sigma * tau) - T_e)[a]
            res[bits, bound] = (math.sqrt(np.mean(et ** 2)), et.max())
            out.append("| %d | %s | %.0f MB | %.2f s | %.2f us | %.2e | %.2e | %.2e | %.2e |" % (
                bits, bound, size / 1e6, t_pre, u * 1e6, math.sqrt(np.mean(et ** 2)), et.max(),
                math.sqrt(np.mean(eT ** 2)), eT.max()))
            print(out[-1], flush=True)
    out.append("")
    out.append("Stores of 9 to 16 bits take two bytes a weight; 4 and 6 bits take one (no nibble "
               "packing).")
    out.append("")
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for bound, mk in [("tight", "o-"), ("paper", "s--")]:
        ax.semilogy([4, 6, 8, 12, 16], [res[b, bound][0] for b in [4, 6, 8, 12, 16]], mk,
                    label="RMS, %s" % bound)
        ax.semilogy([4, 6, 8, 12, 16], [res[b, bound][1] for b in [4, 6, 8, 12, 16]], mk,
                    alpha=0.5, label="max, %s" % bound)
    ax.set_xlabel("bits per weight")
    ax.set_ylabel("error of tau / max tau")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(DOCS, "images", "bench-quantization.png"), dpi=110)
    out.append("![quantization](images/bench-quantization.png)")
    out.append("")


def storeless(face_npy, face_store, out, plt):
    import resource
    P = np.load(face_npy)
    vol = sc.Volume(P)
    cam = vol.camera(512, 512, dir=(1, 2, 3))
    out.append("### Storeless against store-backed updates")
    out.append("")
    out.append("121^3 face scene, 512x512, medians (single: 3000 neighbour-walk updates; 5^3: 200 "
               "batches of 125 at random places, pages read by a first pass; storeless: 300 and "
               "40).")
    out.append("")
    out.append("| session | memory beyond the session's images | one coefficient | 5^3 brush |")
    out.append("|---|---|---|---|")
    with sc.Store(face_store, mem="4G") as st:
        u = update_times(st, P, None)
        b = brush_times(st, P)
        out.append("| store (%.0f MB on disk, pages resident) | %.0f MB of cached pages | %.2f us | "
                   "%.0f us |" % (os.path.getsize(face_store) / 1e6, st.cache["peak_resident"] / 1e6,
                                  u * 1e6, b * 1e6))
    with sc.Session.storeless(vol, cam) as s:
        at = [60, 60, 60]
        ts = []
        for i in range(300):
            at[i % 3] += 1 if (i // 3) % 2 == 0 else -1
            t0 = time.perf_counter()
            s.add1(*at, 1.0)
            ts.append(time.perf_counter() - t0)
        rng = np.random.default_rng(5)
        tb = []
        for _ in range(40):
            base = [int(rng.integers(4, 110)) for _ in range(3)]
            ijk = np.array([[base[0] + i, base[1] + j, base[2] + k] for i in range(5)
                            for j in range(5) for k in range(5)])
            t0 = time.perf_counter()
            s.add(ijk, np.full(125, 1.0))
            tb.append(time.perf_counter() - t0)
        out.append("| storeless (no store) | a brick's footprints, under 10 MB | %.0f us | %.2f ms |"
                   % (np.median(ts) * 1e6, np.median(tb) * 1e3))
    out.append("")
    fig, ax = plt.subplots(figsize=(5.5, 3.2))
    labels = ["one coefficient", "5^3 brush"]
    xs = np.arange(2)
    ax.bar(xs - 0.2, [u * 1e6, b * 1e6], 0.4, label="store (%.0f MB on disk)"
           % (os.path.getsize(face_store) / 1e6))
    ax.bar(xs + 0.2, [np.median(ts) * 1e6, np.median(tb) * 1e6], 0.4, label="storeless (no store)")
    ax.set_xticks(xs, labels)
    ax.set_yscale("log")
    ax.set_ylabel("update time (us, median)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(DOCS, "images", "bench-storeless.png"), dpi=110)
    out.append("![storeless](images/bench-storeless.png)")
    out.append("")


def scaling(tmp, runs, out, plt):
    out.append("### Scaling")
    out.append("")
    out.append("Smooth-solid scenes, `--dir 1,2,3`; preprocessing medians of %d runs, updates "
               "medians of 1500; exponents are least-squares slopes of log(value) on log(size)."
               % runs)
    out.append("")
    rows = []
    for kind, cases in [("mesh n^3, 512x512", [(n, 512) for n in (32, 64, 128, 192, 256)]),
                        ("image W^2, mesh 48^3", [(48, w) for w in (256, 512, 1024, 2048)])]:
        out.append("| %s | preprocessing | store | update |" % kind)
        out.append("|---|---|---|---|")
        xs, pre, size, upd = [], [], [], []
        for n, w in cases:
            P = scene((n, n, n), 7)
            vol = sc.Volume(P)
            cam = vol.camera(w, w, dir=(1, 2, 3))
            path = os.path.join(tmp, "scale.scs")
            t, _ = timed(lambda: sc.preprocess(vol, cam, path, footprints="pages"), runs)
            sz = os.path.getsize(path)
            with sc.Store(path, mem="4G") as st:
                u = update_times(st, P, None, n=1500)
            x = n if kind.startswith("mesh") else w
            xs.append(x)
            pre.append(t)
            size.append(sz)
            upd.append(u)
            out.append("| %d | %.2f s | %.1f MB | %.2f us |" % (x, t, sz / 1e6, u * 1e6))
            print(out[-1], flush=True)
            os.remove(path)
        lx = np.log(xs)
        fit = lambda v: np.polyfit(lx, np.log(v), 1)[0]
        out.append("| exponent | %.2f | %.2f | %.2f |" % (fit(pre), fit(size), fit(upd)))
        out.append("")
        rows.append((kind, xs, pre, size, upd))
    fig, axs = plt.subplots(1, 2, figsize=(9, 3.8))
    for ax, (kind, xs, pre, size, upd) in zip(axs, rows):
        ax.loglog(xs, pre, "o-", label="preprocessing (s)")
        ax.loglog(xs, np.array(size) / 1e9, "s-", label="store (GB)")
        ax.loglog(xs, np.array(upd) * 1e6, "^-", label="update (us)")
        ax.set_xlabel(kind.split(",")[0])
        ax.set_title(kind, fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(DOCS, "images", "bench-scaling.png"), dpi=110)
    out.append("![scaling](images/bench-scaling.png)")
    out.append("")


def footprint_tables(face_npy, tmp, runs, out, bench):
    """Table stores for s = 4..64 nodes a pixel (and the default) beside
    8- and 16-bit page stores and exact integration at each edit, on the
    121^3 face scene at 512x512, direction 1,2,3: preprocessing, size,
    weight error, tau error after edits, update latency."""
    P = np.load(face_npy)
    vol = sc.Volume(P)
    cam = vol.camera(512, 512, dir=(1, 2, 3))
    # True weight errors from the C benchmark (every pixel of 400 interior
    # coefficients against exact integration), when it is built.
    true = {}
    exe = os.path.join(bench, "bench_table") if bench else None
    if exe and os.path.exists(exe):
        r = subprocess.run([exe, "121", "512", "1,2,3", "4,8,16,32,64,0"], capture_output=True,
                           text=True, check=True)
        for line in r.stdout.splitlines():
            m = re.match(r"table nodes (\d+)\s+cubic .*weights: max (\S+) rms (\S+)", line)
            if m:
                true[int(m.group(1))] = (float(m.group(2)), float(m.group(3)))
    # the edits every kind gets: 200 brushes at random places
    rng = np.random.default_rng(8)
    brushes = [(tuple(rng.uniform(10, 110, 3)), float(rng.uniform(2, 4)), float(rng.uniform(-30, 30)))
               for _ in range(200)]

    def edited_error(s):
        for c, r, a in brushes:
            s.brush("add", c, r, a)
        q = s.coeffs.copy()
        ref_tau = sc.render(sc.Volume(q), cam).tau
        return float(np.abs(s.image().tau - ref_tau).max() / np.abs(ref_tau).max())

    out.append("<!-- footprints:begin (generated by tests/bench/report.py; do not edit) -->")
    out.append("")
    out.append("### Footprint tables against page stores")
    out.append("")
    out.append("121^3 face scene, 512x512, direction 1,2,3; machine: %s. Weight errors relative "
               "to the largest weight (tables: measured on every pixel of 400 interior "
               "coefficients against exact integration by `tests/bench/bench_table`, and the "
               "table's own estimate; pages: the quantization bound delta); tau error: after "
               "200 random brushes, the session's image against a direct render of its "
               "coefficients, relative to the largest tau; updates through Python (one "
               "coefficient, neighbour walk; a 5^3 batch)." % machine())
    out.append("")
    out.append("| footprints | preprocessing | store | max weight error | RMS weight error | "
               "estimate | tau error after edits | one coefficient | 5^3 batch |")
    out.append("|---|---|---|---|---|---|---|---|---|")
    path = os.path.join(tmp, "fp.scs")
    for nodes in [4, 8, 16, 32, 64, 0]:
        t_pre, _ = timed(lambda: sc.preprocess(vol, cam, path, footprints="table",
                                               table_nodes=nodes), runs)
        size = os.path.getsize(path)
        with sc.Store(path) as st:
            t = st.info["table"]
            u, b = update_times(st, P, None, n=2000), brush_times(st, P, n=100)
            with sc.Session(st, P) as s:
                e_tau = edited_error(s)
        tm, tr = true.get(t["nodes"], (float("nan"), float("nan")))
        out.append("| table, %d nodes a pixel%s | %.3f s | %.2f MB | %.2e | %.2e | %.2e | %.2e | "
                   "%.2f us | %.0f us |" % (
                       t["nodes"], " (default)" if not nodes else "", t_pre, size / 1e6, tm, tr,
                       t["max_error"] / t["max_weight"], e_tau, u * 1e6, b * 1e6))
        print(out[-1], flush=True)
    for bits in [8, 16]:
        t_pre, _ = timed(lambda: sc.preprocess(vol, cam, path, bits=bits, footprints="pages"), 1)
        size = os.path.getsize(path)
        with sc.Store(path) as st:
            u, b = update_times(st, P, None, n=2000), brush_times(st, P, n=100)
            with sc.Session(st, P) as s:
                e_tau = edited_error(s)
        out.append("| pages, %d bits | %.2f s | %.0f MB | %.1e (bound) | | | %.2e | %.2f us | "
                   "%.0f us |" % (bits, t_pre, size / 1e6, 1 / ((1 << bits) - 1), e_tau, u * 1e6,
                                  b * 1e6))
        print(out[-1], flush=True)
    with sc.Session.storeless(vol, cam, table_nodes=-1) as s:
        t0 = time.perf_counter()
        for _ in range(200):
            s.add1(60, 60, 60, 1.0)
        u = (time.perf_counter() - t0) / 200
        s.add1(60, 60, 60, -200.0)
        e_tau = edited_error(s)
    out.append("| exact at each edit (storeless, no table) | none | none | 0 | 0 | 0 | %.2e | "
               "%.2f us | |" % (e_tau, u * 1e6))
    print(out[-1], flush=True)
    out.append("")
    out.append("<!-- footprints:end -->")


def splice(text, block, tag):
    """Replace the block between tag's markers in text (or append it)."""
    pat = r"<!-- %s:begin.*?<!-- %s:end -->" % (tag, tag)
    if re.search(pat, text, flags=re.S):
        return re.sub(pat, lambda m: block, text, flags=re.S)
    return text.rstrip("\n") + "\n\n" + block + "\n"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--only", choices=["footprints"], help="one section alone")
    ap.add_argument("--bench", default=os.path.join(ROOT, "build", "tests"),
                    help="where bench_table is built")
    a = ap.parse_args()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    tmp = tempfile.mkdtemp(prefix="splinecast-report-")
    path = os.path.join(DOCS, "performance.md")
    text = open(path).read()
    if a.only != "footprints":
        out = ["<!-- report:begin (generated by tests/bench/report.py; do not edit) -->", "",
               "## The report", "", "Machine: %s." % machine(), ""]
        face_npy, face_store = tables(tmp, a.runs, out)
        error_vs_time(face_npy, face_store, tmp, a.runs, out, plt)
        quantization(face_npy, tmp, a.runs, out, plt)
        storeless(face_npy, face_store, out, plt)
        scaling(tmp, a.runs, out, plt)
        out.append("<!-- report:end -->")
        text = splice(text, "\n".join(out), "report")
    else:
        face_npy = os.path.join(tmp, "face.npy")
        np.save(face_npy, scene((121, 121, 121), 2))  # the face scene of tables()
    fp = []
    footprint_tables(face_npy, tmp, a.runs, fp, a.bench)
    text = splice(text, "\n".join(fp), "footprints")
    open(path, "w").write(text)
    print("wrote the report into", path)


if __name__ == "__main__":
    main()
