"""Coloured rendering against the usual alternatives, error against time:
the built-in chair at MESH^3 (default 121) at SIZE^2 (default 512), `ct`
over 0..100, sigma the transparent display's auto, background black.

- splinecast: `render_color` at tolerances 1e-2 .. 1e-10;
- ray marching (SciPy): front-to-back compositing of samples of the same
  spline q (`scipy.ndimage.map_coordinates`, order 3, no prefilter: the
  spline with these coefficients), at 1 .. 16 samples a cell, midpoint of
  each step, alpha = 1 - exp(-sigma q dt), colour TF(q);
- pre-integrated transfer function (Engel, Kraus and Ertl 2001): q sampled
  at steps of 1/k cell, each step's colour and opacity from a 256^2
  table over (q front, q back), built for q linear over the step by
  64-point Gauss-Legendre; the last, partial step by its midpoint.

Errors are against render_color at tol 1e-13 over every pixel (max and
mean of the largest channel's error), and that reference against mpmath
(30 digits, `tests/python/test_color.py`'s mp_pixel) at PIXELS sampled
pixels.  Times are medians of RUNS runs (the SciPy methods once: they are
slow).  Run:
  python3 tests/bench/bench_color_methods.py [MESH] [SIZE] [RUNS] [PIXELS]
(with PYTHONPATH=build/python and SPLINECAST_CLI=build/cli/splinecast)."""
import os
import sys
import time

import numpy as np
from scipy import ndimage

import splinecast as sc

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "python"))
import reference as ref  # noqa: E402
from bench_color import chair_scene  # noqa: E402
from test_color import mp_pixel  # noqa: E402


def rays(cam, P):
    """Every pixel's ray clipped to the valid domain: origins, directions,
    chords (NaN where the ray misses)."""
    info = cam.info
    h, w = info["height"], info["width"]
    lo, hi = ref.domain_box(P.shape, (4, 4, 4), "valid")
    O = np.empty((h * w, 3))
    D = np.empty((h * w, 3))
    S = np.full((h * w, 2), np.nan)
    for x in range(h * w):
        o, d, smin = cam.ray(x % w, x // w)
        O[x], D[x] = o, d
        ch = ref.clip(lo, hi, o, d, smin)
        if ch is not None:
            S[x] = ch
    return O, D, S


def sample(P, pts):
    """q at parametric points: our B_i(u) is SciPy's centred cubic B-spline
    at u - 2."""
    return ndimage.map_coordinates(P, (pts - 2.0).T, order=3, prefilter=False)


def tf_eval(q, tq, trgb):
    return np.stack([np.interp(q, tq, trgb[:, c]) for c in range(3)], axis=-1)


def march(P, O, D, S, sigma, tq, trgb, k):
    """Front-to-back compositing at k samples a cell (midpoints)."""
    hit = np.isfinite(S[:, 0])
    o, d, sa, sb = O[hit], D[hit], S[hit, 0], S[hit, 1]
    n = np.ceil((sb - sa) * k).astype(int)
    dt = (sb - sa) / n
    I = np.zeros((len(o), 3))
    T = np.ones(len(o))
    for j in range(n.max()):
        live = j < n
        s = sa[live] + (j + 0.5) * dt[live]
        q = np.maximum(sample(P, o[live] + s[:, None] * d[live]), 0)
        a = 1 - np.exp(-sigma * q * dt[live])
        I[live] += (T[live] * a)[:, None] * tf_eval(q, tq, trgb)
        T[live] *= 1 - a
    out = np.zeros((len(O), 3))
    out[hit] = I
    return out


def preintegrated_table(sigma, dt, tq, trgb, qmax, N=256, nodes=64):
    """Colour and optical depth of a step of length dt over which q goes
    linearly from q_f to q_b: C = int c(q) sigma q exp(-sigma tau) ds."""
    g = np.linspace(0, qmax, N)
    x, wq = np.polynomial.legendre.leggauss(nodes)
    t = 0.5 * (x + 1)
    qf, qb = g[:, None, None], g[None, :, None]
    q = qf + (qb - qf) * t
    tau = sigma * dt * (qf * t + 0.5 * (qb - qf) * t * t)
    wgt = sigma * dt * q * np.exp(-tau) * (0.5 * wq)
    C = np.einsum("ijt,ijtc->ijc", wgt, tf_eval(q, tq, trgb))
    depth = sigma * dt * 0.5 * (g[:, None] + g[None, :])
    return g, C, depth


def lookup(g, table, qf, qb):
    """Bilinear lookup in a table over (q_f, q_b)."""
    N = len(g)
    x = np.clip(qf / g[-1] * (N - 1), 0, N - 1 - 1e-9)
    y = np.clip(qb / g[-1] * (N - 1), 0, N - 1 - 1e-9)
    i, j = x.astype(int), y.astype(int)
    fx, fy = x - i, y - j
    if table.ndim == 3:
        fx, fy = fx[:, None], fy[:, None]
    return ((1 - fx) * (1 - fy) * table[i, j] + fx * (1 - fy) * table[i + 1, j]
            + (1 - fx) * fy * table[i, j + 1] + fx * fy * table[i + 1, j + 1])


def preintegrated(P, O, D, S, sigma, tq, trgb, k, tables):
    hit = np.isfinite(S[:, 0])
    o, d, sa, sb = O[hit], D[hit], S[hit, 0], S[hit, 1]
    dt = 1.0 / k
    g, C, depth = tables
    n = np.floor((sb - sa) / dt).astype(int)  # whole steps
    I = np.zeros((len(o), 3))
    T = np.ones(len(o))
    qf = np.maximum(sample(P, o + sa[:, None] * d), 0)
    for j in range(n.max()):
        live = j < n
        qb = np.maximum(sample(P, o[live] + (sa[live] + (j + 1) * dt)[:, None] * d[live]), 0)
        f = qf[live]
        I[live] += T[live][:, None] * lookup(g, C, f, qb)
        T[live] *= np.exp(-lookup(g, depth, f, qb))
        qf[live] = qb
    r = sb - (sa + n * dt)  # the partial last step: its midpoint
    q = np.maximum(sample(P, o + (sb - 0.5 * r)[:, None] * d), 0)
    a = 1 - np.exp(-sigma * q * r)
    I += (T * a)[:, None] * tf_eval(q, tq, trgb)
    out = np.zeros((len(O), 3))
    out[hit] = I
    return out


def main():
    mesh = int(sys.argv[1]) if len(sys.argv) > 1 else 121
    size = int(sys.argv[2]) if len(sys.argv) > 2 else 512
    runs = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    npix = int(sys.argv[4]) if len(sys.argv) > 4 else 8
    P, vol, cam, sigma = chair_scene(mesh, size)
    tq, trgb, _ = sc.transfer("ct", P, 0, 100)
    trgb = np.asarray(trgb)
    kw = dict(colormap="ct", value_range=(0, 100), sigma=sigma)
    refimg, _ = sc.render_color(vol, cam, tol=1e-13, **kw)
    refrgb = refimg[..., :3].reshape(-1, 3)
    print(f"colour methods: chair {mesh}^3 at {size}x{size}, ct map, sigma {sigma:.4g}")

    # the reference against mpmath at sampled pixels
    rng = np.random.default_rng(7)
    lit = np.flatnonzero(refimg[..., 3].ravel() > 0.05)
    worst = 0.0
    for x in rng.choice(lit, size=min(npix, len(lit)), replace=False):
        col, row = int(x % size), int(x // size)
        o, dd, smin = cam.ray(col, row)
        lo, hi = ref.domain_box(P.shape, (4, 4, 4), "valid")
        ch = ref.clip(lo, hi, o, dd, smin)
        want, _ = mp_pixel(P, o, dd, ch, sigma, tq, trgb, dps=30)
        worst = max(worst, float(np.abs(refrgb[x] - want).max()))
    print(f"reference (tol 1e-13) against mpmath at {npix} pixels: max error {worst:.2e}")

    def errors(rgb):
        e = np.abs(rgb - refrgb).max(axis=1)
        return e.max(), e.mean()

    rows = []
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        sc.render(vol, cam)
        times.append(time.perf_counter() - t0)
    tr = float(np.median(times))
    rows.append(("transparent render (gray, no colour)", tr, float("nan"), float("nan")))
    for tol in (1e-2, 1e-4, 1e-6, 1e-8, 1e-10):
        times = []
        for _ in range(runs):
            t0 = time.perf_counter()
            out, _ = sc.render_color(vol, cam, tol=tol, **kw)
            times.append(time.perf_counter() - t0)
        rows.append((f"splinecast, tol {tol:.0e}", float(np.median(times)),
                     *errors(out[..., :3].reshape(-1, 3))))
    O, D, S = rays(cam, P)
    for k in (1, 2, 4, 8, 16):
        t0 = time.perf_counter()
        out = march(P, O, D, S, sigma, tq, trgb, k)
        rows.append((f"ray marching (SciPy), {k} samples/cell", time.perf_counter() - t0,
                     *errors(out)))
    for k in (1, 2, 4):
        t0 = time.perf_counter()
        tables = preintegrated_table(sigma, 1.0 / k, tq, trgb, float(P.max()))
        tt = time.perf_counter() - t0
        out = preintegrated(P, O, D, S, sigma, tq, trgb, k, tables)
        rows.append((f"pre-integrated TF, {k} samples/cell (table {tt:.2f} s)",
                     time.perf_counter() - t0, *errors(out)))
    print(f"{'method':52} {'time s':>8} {'x transp.':>9} {'max error':>10} {'mean error':>11}")
    for name, t, emax, emean in rows:
        print(f"{name:52} {t:8.3f} {t / tr:9.1f} {emax:10.2e} {emean:11.2e}")


if __name__ == "__main__":
    main()
