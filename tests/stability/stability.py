#!/usr/bin/env python3
"""Numerical stability on stiff and extreme cases: each case, its
independent expected value (SciPy quadrature on SciPy's B-splines, or a
closed form), the measured value, the error and the threshold. Writes
docs/stability.md and exits non-zero if any case fails.

    SPLINECAST_LIB=build/lib/libsplinecast.so python3 tests/stability/stability.py [--out docs/stability.md]

Uses the ctypes test wrapper for single rays and the Python package
(bindings/python, `pip install ./bindings/python`) for stores and
sessions.
"""
import argparse
import math
import os
import platform
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "python"))
import reference as ref  # noqa: E402
from splinecast_ctypes import Volume as CVolume  # noqa: E402
from compare import max_err  # noqa: E402

rows = []


def case(group, name, expected, measured, threshold, kind="rel"):
    if kind == "rel":
        err = abs(measured - expected) / max(abs(expected), 1e-300)
    else:
        err = abs(measured - expected)
    ok = err <= threshold
    rows.append((group, name, expected, measured, err, kind, threshold, ok))


def ray_ref(P, o, dirp, origin, d, smin, placement=None, domain="valid"):
    """Reference tau of a world ray: parametric line p0 + s dp, s world."""
    n = P.shape
    if placement is None:
        A, b = np.eye(3), np.zeros(3)
    else:
        M = np.asarray(placement, float).reshape(3, 4)
        A, b = M[:, :3], M[:, 3]
    Ainv = np.linalg.inv(A)
    dn = np.asarray(d, float) / np.linalg.norm(d)
    p0, dp = Ainv @ (np.asarray(origin, float) - b), Ainv @ dn
    lo, hi = ref.domain_box(n, o, domain)
    ch = ref.clip(lo, hi, p0, dp, smin)
    if ch is None:
        return 0.0, 0.0
    W = ref.weights_gauss(n, o, p0, dp, *ch)
    return float(np.sum(W * P)), ch[1] - ch[0]


def rays():
    rng = np.random.default_rng(1)
    P = rng.uniform(0, 100, (8, 8, 8))
    v = CVolume(P)
    # grazing: direction components from 1e-15 to 1e-3
    for e in [1e-15, 1e-12, 1e-9, 1e-6, 1e-3]:
        o, d = (5.3, 4.1, 3.7), (1.0, e, -e)
        want, _ = ray_ref(P, (4, 4, 4), None, (0, 4.1, 3.7), d, -math.inf)
        got, _ = v.tau((0, 4.1, 3.7), d, -math.inf)
        case("rays", "grazing, components %g" % e, want, got, 1e-12)
    # exactly in knot planes, along edges, through corners
    for name, o, d in [("in the knot plane y = 5", (0, 5, 4.3), (1, 0, 0.2)),
                       ("along the edge y = z = 5", (0, 5, 5), (1, 0, 0)),
                       ("through corners (diagonal)", (3, 3, 3), (1, 1, 1)),
                       ("along D's face x = 3", (3, 0, 4.5), (0, 1, 0.3))]:
        want, _ = ray_ref(P, (4, 4, 4), None, o, d, -math.inf)
        got, _ = v.tau(o, d, -math.inf)
        case("rays", name, want, got, 1e-12)
    # tangent to D: touching the edge x = 3, y = 3 only
    got, chord = v.tau((3, 3, 0), (0, 0, 1), -math.inf)
    want, wchord = ray_ref(P, (4, 4, 4), None, (3, 3, 0), (0, 0, 1), -math.inf)
    case("rays", "tangent to D along its edge (chord %g)" % wchord, want, got, 1e-12)
    # perspective: eye on a knot plane, inside D
    for name, eye in [("perspective eye on knot planes (5, 5, 5)", (5, 5, 5)),
                      ("perspective eye inside D (4.5, 5.2, 6.1)", (4.5, 5.2, 6.1))]:
        for d in [(1, 0.3, -0.2), (-0.4, 1, 0.1)]:
            want, _ = ray_ref(P, (4, 4, 4), None, eye, d, 0.0)
            got, _ = v.tau(eye, d, 0.0)
            case("rays", name + " dir %s" % (d,), want, got, 1e-12)
    v.close()


def placements():
    # constant field c: tau = c * chord, chord = scale * (hi - lo) along an axis
    P = np.full((6, 6, 6), 7.0)
    for scale in [1e-6, 1e-3, 1.0, 1e3, 1e6]:
        for off in [0.0, 1e4, 1e8]:
            pl = [scale, 0, 0, off, 0, scale, 0, -off, 0, 0, scale, off]
            v = CVolume(P, placement=pl)
            o = (off + scale * 4.5, -off + scale * 4.2, off - 10 * scale)
            got, chord = v.tau(o, (0, 0, 1), -math.inf)
            case("placements", "scale %g, offset %g: 7 x chord %g" % (scale, off, 3 * scale),
                 7 * 3 * scale, got, 1e-12 if off <= 1e4 * scale else 1e-12 + 1e-15 * off / scale)
            v.close()
    # a rotated, non-uniformly scaled placement against the reference
    rng = np.random.default_rng(2)
    P = rng.uniform(-50, 100, (7, 6, 8))
    c, s = math.cos(0.7), math.sin(0.7)
    pl = [2 * c, -0.5 * s, 0, 1e3, 2 * s, 0.5 * c, 0, -2e3, 0, 0, 3, 5e2]
    v = CVolume(P, placement=pl)
    M = np.asarray(pl).reshape(3, 4)
    centre = M[:, :3] @ np.array([5.0, 4.5, 5.5]) + M[:, 3]  # centre of D, world
    for d in [(0.1, 0.2, 1), (1, 0.1, 0.05), (-0.3, 1, 0.4)]:
        dn = np.asarray(d) / np.linalg.norm(d)
        o = tuple(centre - 50 * dn + np.array([0.3, -0.2, 0.1]))
        want, chord = ray_ref(P, (4, 4, 4), None, o, d, -math.inf, placement=pl)
        got, _ = v.tau(o, d, -math.inf)
        case("placements", "rotated, scaled 2/0.5/3, offset (1e3, -2e3, 5e2), chord %.3g" % chord,
             want, got, 1e-12)
    v.close()


def orders_and_signs():
    rng = np.random.default_rng(3)
    for o in [(1, 2, 3), (4, 1, 2), (3, 4, 1), (2, 2, 4)]:
        P = rng.uniform(-100, 100, tuple(k + 3 for k in o))
        v = CVolume(P, order=o)
        for dom in ["valid"]:
            want, _ = ray_ref(P, o, None, (0.3, 0.7, 0.2), (1, 0.9, 1.1), -math.inf)
            got, _ = v.tau((0.3, 0.7, 0.2), (1, 0.9, 1.1), -math.inf)
            case("orders", "orders %s, negative coefficients" % (o,), want, got, 1e-12)
        v.close()
    for o in [1, 2, 3, 4]:  # the smallest meshes, n = o
        P = rng.uniform(0, 100, (o, o, o))
        v = CVolume(P, order=(o, o, o), domain="full")
        want, _ = ray_ref(P, (o, o, o), None, (0.1, 0.2, -1), (0.2, 0.3, 1), -math.inf, domain="full")
        got, _ = v.tau((0.1, 0.2, -1), (0.2, 0.3, 1), -math.inf)
        case("orders", "smallest mesh n = o = %d, full domain" % o, want, got, 1e-12)
        v.close()


def binding():
    """The splinecast package this tree built (SPLINECAST_PYPKG, under
    CTest), never an earlier installed copy."""
    import splinecast as sc
    want = os.environ.get("SPLINECAST_PYPKG")
    if want and not os.path.realpath(sc.__file__).startswith(os.path.realpath(want)):
        raise ImportError(f"testing {sc.__file__}, not the package this tree built in {want}")
    return sc


def stiff_and_drift(tmp):
    sc = binding()
    # tau up to 1e6: T underflows to exactly 0, never NaN
    P = np.full((8, 8, 8), 2e5)
    vol = sc.Volume(P)
    cam = vol.camera(16, 16, axis="+z")
    img = sc.render(vol, cam)
    T, Y, _ = img.display(sigma=1.0)
    case("stiff", "tau = 2e5 x 5 = 1e6 at the centre (closed form)", 1e6,
         float(img.tau[8, 8]), 1e-12)
    case("stiff", "T = exp(-1e6) is 0, not NaN (count of non-finite T)", 0,
         int(np.sum(~np.isfinite(T))), 0, kind="abs")
    # and T, Y are their formulas everywhere, the underflowed pixels included
    case("stiff", "max abs(T - exp(-tau)) and abs(Y - (1 - exp(-tau))) over the image (float32)",
         0.0, float(max(max_err(T, np.exp(-img.tau)),
                        max_err(Y, (1 - np.exp(-img.tau))))), 6e-8, kind="abs")
    # 10^6 edits: tau accumulation drift against a fresh render; and the
    # multiplicative Eq. 14 against it
    for kind in ("pages", "table"):  # (a table store's full render is the direct render)
        rng = np.random.default_rng(4)
        P = rng.uniform(0, 100, (24, 24, 24))
        vol = sc.Volume(P)
        cam = vol.camera(64, 64, dir=(1, 2, 3))
        store = os.path.join(tmp, "drift-%s.scs" % kind)
        sc.preprocess(vol, cam, store, footprints=kind)
        with sc.Store(store, mem="1G") as st, sc.Session(st, P) as s_tau, \
                sc.Session(st, P, mode="multiplicative", sigma=0.01) as s_mul:
            for _ in range(1000):
                ijk = rng.integers(0, 24, (1000, 3))
                dv = rng.uniform(-1, 1, 1000)
                s_tau.add(ijk, dv)
                s_mul.add(ijk, dv)
            Q = s_tau.coeffs.copy()
            full = st.render(Q).tau
            scale = np.abs(full).max()
            inc = s_tau.image().tau
            case("stiff", "10^6 edits on a %s store, tau form: max abs(inc - full) / max tau" % kind,
                 0.0, float(max_err(inc, full) / scale), 1e-9, kind="abs")
            Tm = np.exp(-0.01 * s_mul.image().tau)
            Tf = np.exp(-0.01 * full)
            m = Tf > 1e-300
            case("stiff", "10^6 edits on a %s store, multiplicative form: max relative T drift"
                 % kind, 0.0, float(max_err(Tm[m], Tf[m]) / Tf[m].max()), 1e-6, kind="abs")
    # after underflow the multiplicative form cannot recover; tau does
    P = rng.uniform(0, 100, (10, 10, 10))
    vol = sc.Volume(P)
    cam = vol.camera(24, 24, dir=(1, 2, 3))
    store = os.path.join(tmp, "under.scs")
    sc.preprocess(vol, cam, store, footprints="pages")
    with sc.Store(store) as st, sc.Session(st, P) as a, \
            sc.Session(st, P, mode="multiplicative") as b:
        for s in (a, b):
            s.add1(5, 5, 5, 1e6)
        # the pixels whose T = exp(-tau) underflows to 0 at the peak (the tau
        # form's peak image, sigma 1): exactly those stay stuck
        want_stuck = int(np.sum(np.exp(-a.image().tau) == 0))
        for s in (a, b):
            s.add1(5, 5, 5, -1e6)
        full = st.render(a.coeffs.copy()).tau
        case("stiff", "+1e6 then -1e6, tau form: max abs(inc - full) / max tau", 0.0,
             float(max_err(a.image().tau, full) / np.abs(full).max()), 1e-9, kind="abs")
        stuck = int(np.sum(~np.isfinite(b.image().tau)))
        case("stiff", "+1e6 then -1e6, multiplicative: pixels stuck at T = 0 (documented, "
             "cannot recover) against those whose T underflowed at the peak", want_stuck, stuck,
             0, kind="abs")


def quantization(tmp):
    sc = binding()
    rng = np.random.default_rng(5)
    P = rng.uniform(0, 100, (10, 10, 10))
    vol = sc.Volume(P)
    cam = vol.camera(40, 40, dir=(1, 2, 3))
    lo, hi = ref.domain_box(P.shape, (4, 4, 4), "valid")
    for bits in [4, 16]:
        for bound in ["tight", "paper"]:
            path = os.path.join(tmp, "q%d%s.scs" % (bits, bound))
            sc.preprocess(vol, cam, path, bits=bits, bound=bound, footprints="pages")
            with sc.Store(path) as st:
                info = st.info
                C = info["paper_bound"] if bound == "paper" else info["max_weight"]
                delta = C / ((1 << bits) - 1)
                worst, near, errs = 0.0, 0, []
                for (i, j, k) in [(3, 4, 5), (5, 5, 5), (7, 2, 6), (4, 6, 3)]:
                    rows_, cols, qv, w = st.footprint(i, j, k)
                    for r, c, qq, ww in list(zip(rows_, cols, qv, w))[::3]:
                        o, d, smin = cam.ray(int(c), int(r))
                        ch = ref.clip(lo, hi, o, d, smin)
                        exact = ref.weights_gauss(P.shape, (4, 4, 4), o, d, *ch)[i, j, k]
                        worst = max(worst, abs(ww - exact) / delta)
                        errs.append((ww - exact) / delta)
                        near += exact > 0.9 * C
                case("quantization", "%d bits, %s bound: max abs(qv delta - w) / delta (%d entries, "
                     "%d near the bound)" % (bits, bound, len(errs), near), 0.0, worst, 1.0,
                     kind="abs")
                case("quantization", "%d bits, %s bound: mean error / delta" % (bits, bound), 0.0,
                     float(abs(np.mean(errs))), 5 * 0.5 / math.sqrt(len(errs)), kind="abs")


def tables(tmp):
    """Table stores: interpolated weights of interior coefficients against
    SciPy within the stated bound (twice the table's measured error), the
    boundary shell's exact, and nodes a pixel against error."""
    sc = binding()
    rng = np.random.default_rng(6)
    P = rng.uniform(0, 100, (12, 12, 12))
    vol = sc.Volume(P)
    lo, hi = ref.domain_box(P.shape, (4, 4, 4), "valid")
    for direction in [(1, 2, 3), (-1, 0.5, 2)]:
        cam = vol.camera(48, 40, dir=direction)
        for nodes in [8, 0]:
            path = os.path.join(tmp, "t%d.scs" % nodes)
            sc.preprocess(vol, cam, path, table_nodes=nodes)
            with sc.Store(path) as st:
                t = st.info["table"]
                worst, shell = 0.0, 0.0
                for (i, j, k) in [(3, 4, 5), (5, 5, 5), (7, 6, 8), (0, 4, 11), (2, 2, 2)]:
                    rows_, cols, qv, w = st.footprint(i, j, k)
                    for r, c, ww in list(zip(rows_, cols, w))[::2]:
                        o, d, smin = cam.ray(int(c), int(r))
                        ch = ref.clip(lo, hi, o, d, smin)
                        exact = ref.weights_gauss(P.shape, (4, 4, 4), o, d, *ch)[i, j, k] if ch else 0
                        err = abs(ww - exact) / t["max_weight"]
                        if min(i, j, k) >= 3 and max(i, j, k) <= 8:
                            worst = max(worst, err)
                        else:
                            shell = max(shell, err)
                label = "dir %s, %d nodes a pixel%s" % (
                    ",".join("%g" % x for x in direction), t["nodes"], " (default)" if not nodes else "")
                case("tables", label + ": interior weights, max abs(w - exact) / max w", 0.0,
                     worst, 2 * t["max_error"] / t["max_weight"] + 1e-13, kind="abs")
                case("tables", label + ": boundary shell (exact), max abs(w - exact) / max w", 0.0,
                     shell, 1e-12, kind="abs")


def undo(tmp):
    """Undo and redo write back recorded bits: after 300 strokes of random
    brushes and undo of every one, the image and the coefficients are the
    first ones bit for bit (0 is the expected difference, and the
    threshold); putting the coefficients back by edits instead leaves
    rounding in tau, shown beside it."""
    sc = binding()
    rng = np.random.default_rng(9)
    P = rng.uniform(0, 100, (20, 20, 20))
    vol = sc.Volume(P)
    cam = vol.camera(64, 56, dir=(1, 2, 3))
    path = os.path.join(tmp, "undo.scs")
    sc.preprocess(vol, cam, path, footprints="pages")
    ops = ("add", "sub", "smooth", "set")
    with sc.Store(path) as st:
        for label, make in (("storeless, shaded", lambda: sc.Session.storeless(vol, cam, iso=55)),
                            ("page store, shaded", lambda: sc.Session(st, P, iso=55))):
            with make() as s:
                s.set_history("1G")
                first = s.image()
                planes0 = [np.array(getattr(first, n)) for n in ("tau", "z", "normal", "shade")]
                for _ in range(300):
                    with s.step():
                        for _ in range(5):
                            op = ops[rng.integers(4)]
                            amount = rng.uniform(0, 1) if op == "smooth" else rng.uniform(0, 60)
                            s.brush(op, tuple(rng.uniform(3, 17, 3)), rng.uniform(1.5, 3.5),
                                    amount)
                moved = float(np.abs(np.array(s.coeffs) - P).max())
                while s.history["undo"]:
                    s.undo()
                img = s.image()
                bits = sum(int((np.array(getattr(img, n)).view(np.uint64) !=
                                p0.view(np.uint64)).sum())
                           for n, p0 in zip(("tau", "z", "normal", "shade"), planes0))
                bits += int((np.array(s.coeffs).view(np.uint64) != P.view(np.uint64)).sum())
                case("undo", f"{label}: 1500 brushes in 300 strokes (coefficients moved up to "
                     f"{moved:.0f}), all undone: values differing from the first bits",
                     0.0, float(bits), 0.0, kind="abs")
    with sc.Session.storeless(vol, cam) as s:  # the same, by edits of the opposite sign
        tau0 = np.array(s.image().tau)
        idx = np.argwhere(np.ones(P.shape, bool))
        for _ in range(300):
            s.brush("add", tuple(rng.uniform(3, 17, 3)), rng.uniform(1.5, 3.5), 40)
        s.set(idx, P.ravel())
        drift = float(np.abs(np.array(s.image().tau) - tau0).max() / np.abs(tau0).max())
        case("undo", "storeless, 300 brushes put back by setting the coefficients (not undo): "
             "max abs(tau - first tau) / max tau", 0.0, drift, 1e-12, kind="abs")


def color_sessions():
    """A coloured session after many brushes equals render_color of its
    coefficients (the marks rescale the light past each brush's box), at a
    density where rays run through and at one where they stop early."""
    sc = binding()
    rng = np.random.default_rng(14)
    P = rng.uniform(0, 100, (20, 20, 20))
    vol = sc.Volume(P)
    cam = vol.camera(48, 40, dir=(1, -2, 3))
    for sigma in (0.003, 0.3):
        kw = dict(colormap="viridis", value_range=(0, 150), sigma=sigma,
                  background=(0.1, 0.0, 0.2))
        with sc.Session.storeless(vol, cam) as s:
            s.set_color(**kw)
            ops = ("add", "sub", "smooth", "set")
            for k in range(200):
                op = ops[k % 4]
                s.brush(op, tuple(rng.uniform(3, 17, 3)), rng.uniform(1.5, 3.5),
                        rng.uniform(0, 1) if op == "smooth" else rng.uniform(0, 60))
            got = s.color_image()[0]
            want, _ = sc.render_color(sc.Volume(np.array(s.coeffs)), cam, **kw)
            case("color", f"sigma {sigma} (alpha {want[..., 3].mean():.2f} on average), 200 "
                 "brushes: max abs(session - render_color)", 0.0,
                 float(np.abs(got - want).max()), 1e-12, kind="abs")


def color_scenes():
    """Light through a row of touching patches (constant slabs, each 3
    long, their colours alternating) against the closed form of front-to-
    back compositing in mpmath: I = sum_k T_(k-1) c_k (1 - E_k) + B T_n,
    thin (every ray runs through) and dense (rays stop early, the rest
    within the estimate), from both ends."""
    sc = binding()
    import mpmath as mp  # noqa: PLC0415
    if not sc.have_scenes:
        return
    tq = [[0, 1, 0, 0], [100, 0, 0, 1]]  # red at 0 to blue at 100
    for n, sigma in ((40, 0.002), (40, 0.5)):
        values = [10.0 + 80.0 * (k % 2) for k in range(n)]
        vols = [sc.Volume(np.full((6, 6, 6), v), 4, "valid",
                          [1, 0, 0, 3 * k - 3, 0, 1, 0, -3, 0, 0, 1, -3])
                for k, v in enumerate(values)]
        scene = sc.Scene(vols)
        bg = (0.2, 0.1, 0.05)
        for side in (1, -1):
            cam = scene.camera(8, 8, dir=(side, 0, 0))
            img, err = scene.render_color(cam, colormap=tq, sigma=sigma, tol=1e-10,
                                          background=bg, ray_setup="plain")
            mp.mp.dps = 40
            order = values if side == 1 else values[::-1]
            want, T = [mp.mpf(0)] * 3, mp.mpf(1)
            for v in order:
                E = mp.exp(-mp.mpf(sigma) * v * 3)
                c = [mp.mpf(1) - mp.mpf(v) / 100, mp.mpf(0), mp.mpf(v) / 100]
                want = [w + T * ci * (1 - E) for w, ci in zip(want, c)]
                T *= E
            want = [float(w + T * b) for w, b in zip(want, bg)]
            got = img[4, 4, :3]  # the centre ray runs along the row
            label = "through" if sigma < 0.01 else "stopping early"
            case("color scenes", f"{n} touching slabs, sigma {sigma} ({label}), from the "
                 f"{'front' if side == 1 else 'back'}: max abs(I - closed form)", 0.0,
                 float(np.abs(got - want).max()), 1e-12, kind="abs")
            if sigma > 0.01:
                case("color scenes", f"{n} slabs, sigma {sigma}, from the "
                     f"{'front' if side == 1 else 'back'}: error past the estimate (I's rounding)", 0.0,
                     max(0.0, float(np.abs(got - want).max() - err[4, 4])), 1e-15, kind="abs")


def color_overlaps():
    """A row of overlapping slabs (each 3 long, one every 1.5, so every
    point past the first half-slab is in two of them, their q adding):
    the chords form one group of 40 along the centre ray, against the
    closed form over the zones in mpmath, thin and dense, from both ends."""
    sc = binding()
    import mpmath as mp  # noqa: PLC0415
    if not sc.have_scenes:
        return
    tq = [[0, 1, 0, 0], [100, 0, 0, 1]]  # red at 0 to blue at 100
    n = 40
    values = [10.0 + 80.0 * (k % 2) for k in range(n)]
    vols = [sc.Volume(np.full((6, 6, 6), v), 4, "valid",
                      [1, 0, 0, 1.5 * k - 3, 0, 1, 0, -3, 0, 0, 1, -3])
            for k, v in enumerate(values)]
    scene = sc.Scene(vols)
    zones = [values[0]] + [values[k - 1] + values[k] for k in range(1, n)] + [values[-1]]
    bg = (0.2, 0.1, 0.05)
    for sigma in (0.002, 0.5):
        for side in (1, -1):
            cam = scene.camera(8, 8, dir=(side, 0, 0))
            img, err = scene.render_color(cam, colormap=tq, sigma=sigma, tol=1e-10,
                                          background=bg, ray_setup="plain")
            mp.mp.dps = 40
            want, T = [mp.mpf(0)] * 3, mp.mpf(1)
            for v in (zones if side == 1 else zones[::-1]):
                E = mp.exp(-mp.mpf(sigma) * v * mp.mpf(1.5))
                c = [mp.mpf(1) - mp.mpf(v) / 100, mp.mpf(0), mp.mpf(v) / 100]
                want = [w + T * ci * (1 - E) for w, ci in zip(want, c)]
                T *= E
            want = [float(w + T * b) for w, b in zip(want, bg)]
            got = img[4, 4, :3]
            label = "through" if sigma < 0.01 else "stopping early"
            case("color scenes", f"{n} overlapping slabs (q adds), sigma {sigma} ({label}), from "
                 f"the {'front' if side == 1 else 'back'}: max abs(I - closed form)", 0.0,
                 float(np.abs(got - want).max()), 1e-12, kind="abs")


def partitions():
    """tau is additive over any partition of D into cells: the chunks'
    sub-volumes (with the order - 1 coefficients before each), placed where
    they lie and rendered on the whole's camera, add up to the whole's
    render (splinecast.dask's chunk task, run here without a cluster)."""
    sc = binding()
    import splinecast.dask as sd  # noqa: PLC0415
    rng = np.random.default_rng(15)
    P = rng.uniform(0, 100, (33, 29, 31))
    vol = sc.Volume(P)
    for view in (dict(dir=(1, 2, 3)), dict(eye=(80, -60, 50))):
        cam = vol.camera(64, 56, **view)
        whole = np.array(sc.render(vol, cam).tau)
        for cut in ((11, 29, 31), (3, 5, 7), (33, 29, 4)):
            tau = np.zeros_like(whole)
            meta = dict(dims=P.shape, order=(4, 4, 4), placement=None, size=(64, 56),
                        view=view, iso=None, threads=1)
            for i0 in range(0, 33, cut[0]):
                for j0 in range(0, 29, cut[1]):
                    for k0 in range(0, 31, cut[2]):
                        lo = [max(0, x - 3) for x in (i0, j0, k0)]
                        hi = [min(n, x + c) for n, x, c in zip(P.shape, (i0, j0, k0), cut)]
                        if any(h <= 3 for h in hi):
                            continue  # before D's first cell
                        block = P[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]]
                        tau += sd._chunk_task(block, tuple(lo), block.shape, meta)["tau"]
            label = "perspective" if "eye" in view else "oblique"
            case("partitions", f"{label}, chunks of {cut[0]}x{cut[1]}x{cut[2]} coefficients: "
                 "max abs(sum of chunks - whole) / max tau", 0.0,
                 float(np.abs(tau - whole).max() / whole.max()), 1e-12, kind="abs")


def write(out):
    lines = ["# Numerical stability", "",
             "Generated by `tests/stability/stability.py` (do not edit by hand). Each case: the",
             "independent expected value (SciPy's B-splines and Gauss-Legendre on every knot",
             "segment, `tests/python/reference.py`, or a closed form), what splinecast gives, the",
             "error (relative unless marked abs) and the threshold.",
             "", "Machine: %s, %s, Python %s." % (platform.machine(), platform.processor() or "cpu",
                                                 platform.python_version()), ""]
    group = None
    for g, name, want, got, err, kind, thr, ok in rows:
        if g != group:
            lines += ["", "## " + g, "", "| case | expected | measured | error | threshold | |",
                      "|---|---|---|---|---|---|"]
            group = g
        f = lambda x: "" if isinstance(x, float) and math.isnan(x) else ("%.10g" % x)
        lines.append("| %s | %s | %s | %s%s | %s | %s |" % (
            name, f(want), f(got), f(err), " (abs)" if kind == "abs" else "", f(thr),
            "ok" if ok else "**FAIL**"))
    open(out, "w").write("\n".join(lines) + "\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=os.path.join(HERE, "..", "..", "docs", "stability.md"))
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="splinecast-stability-")
    rays()
    placements()
    orders_and_signs()
    stiff_and_drift(tmp)
    quantization(tmp)
    tables(tmp)
    undo(tmp)
    color_sessions()
    color_scenes()
    color_overlaps()
    partitions()
    write(a.out)
    bad = [r for r in rows if not r[7]]
    print("%d cases, %d failed; wrote %s" % (len(rows), len(bad), a.out))
    for r in bad:
        print("FAIL:", r)
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
