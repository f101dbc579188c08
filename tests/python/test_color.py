"""Emission-absorption colour (docs/math.md, Colour) against closed forms
and mpmath: a constant slab, a linear ramp, a smooth random volume with a
piecewise-linear transfer function at sampled pixels (mpmath quadrature
split at every knot crossing and every crossing of a control value), a
colour volume of three equal channels against the transfer function of
those values, clamped negative density, and order dependence."""
import math

import mpmath as mp
import numpy as np
import pytest

import reference as ref
import splinecast as sc


def chord(vol_shape, cam, col, row, order=(4, 4, 4), domain="valid"):
    o, d, smin = cam.ray(col, row)
    lo, hi = ref.domain_box(vol_shape, order, domain)
    return o, d, ref.clip(lo, hi, o, d, smin)


def slab_closed_form(shape, cam, q0, sigma, c, B):
    """The constant slab's pixels, row by row: (row, col, rgba wanted),
    I = c (1 - exp(-sigma q0 L)) + B exp(-sigma q0 L) over the chord
    length L (0 for a ray that misses)."""
    for row in range(cam.info["height"]):
        for col in range(cam.info["width"]):
            o, d, ch = chord(shape, cam, col, row)
            L = ch[1] - ch[0] if ch else 0.0
            T = math.exp(-sigma * q0 * L)
            yield row, col, L, [ci * (1 - T) + bi * T for ci, bi in zip(c, B)] + [1 - T]


@pytest.mark.parametrize("view", [dict(axis="+z"), dict(dir=(1, 2, 3)),
                                  dict(eye=(40, -30, 25))])
def test_constant_slab_closed_form(view):
    """q = q0 in D (partition of unity), colour c: the closed form."""
    q0, sigma, c, B = 2.5, 0.07, (0.3, 0.6, 0.9), (0.1, 0.2, 0.05)
    vol = sc.Volume(np.full((9, 10, 11), q0))
    cam = vol.camera(24, 20, **view)
    rgba, err = sc.render_color(vol, cam, colormap=[[0, *c], [5, *c]], sigma=sigma,
                                background=B, tol=1e-10)
    worst, hit = 0.0, 0
    for row, col, L, want in slab_closed_form(vol.coeffs.shape, cam, q0, sigma, c, B):
        worst = max(worst, float(np.abs(rgba[row, col] - want).max()))
        hit += L > 0
    assert hit > 10 and worst < 1e-12, worst
    assert err.max() < 1e-12


def test_early_stop_estimate_covers_the_background():
    """A dense slab stops its rays early: the light left past the stop
    (colour c, at most c_max) and the background's share that the stop
    freezes (B T_stop where the chord's end has B T_end) are both in the
    estimate, against the closed form, with a background far from the
    colour (negative in one channel, larger than c_max in another)."""
    q0, sigma, c, B = 3.0, 0.6, (0.2, 0.1, 0.25), (-0.9, 0.8, 0.05)
    vol = sc.Volume(np.full((9, 10, 11), q0))
    cam = vol.camera(24, 20, dir=(1, 2, 3))
    rgba, err = sc.render_color(vol, cam, colormap=[[0, *c], [5, *c]], sigma=sigma,
                                background=B, tol=1e-2)
    stopped, covered, hit = 0, 0, 0
    for row, col, L, want in slab_closed_form(vol.coeffs.shape, cam, q0, sigma, c, B):
        e = float(np.abs(rgba[row, col, :3] - want[:3]).max())
        hit += L > 0
        stopped += e > 1e-13  # only an early stop leaves more than rounding
        covered += L > 0 and e <= err[row, col] + 1e-15
    assert stopped > 10, stopped
    assert covered == hit, (covered, hit)


def test_linear_ramp_closed_form():
    """Coefficients a + b (i + 2) make q = a + b u exactly (cubic splines
    reproduce linear functions); along +x, tau = a L + b (u1^2 - u0^2) / 2
    and a constant colour gives I = c (1 - exp(-sigma tau))."""
    a, b, sigma, c = 1.0, 0.5, 0.05, (0.8, 0.4, 0.2)
    i = np.arange(12)[:, None, None]
    P = np.broadcast_to(a + b * (i + 2.0), (12, 8, 8)).copy()
    vol = sc.Volume(P)
    cam = vol.camera(10, 10, axis="+x")
    rgba, _ = sc.render_color(vol, cam, colormap=[[0, *c], [100, *c]], sigma=sigma, tol=1e-10)
    u0, u1 = 3.0, 12.0  # the valid domain along u
    tau = a * (u1 - u0) + b * (u1 ** 2 - u0 ** 2) / 2
    T = math.exp(-sigma * tau)
    assert np.abs(rgba[5, 5, :3] - np.array(c) * (1 - T)).max() < 1e-13
    assert abs(rgba[5, 5, 3] - (1 - T)) < 1e-13


@pytest.mark.parametrize("sigma, tol", [(0.002, 1e-10), (0.08, 1e-12)])
def test_linear_ramp_through_kinks_against_mpmath(sigma, tol):
    """q = a + b u along +x (the ramp above, steeper) through a map with a
    sharp turn of its slope at q = 50 and its end at q = 100: each cell
    holding one control value has a kink inside, which the integrator must
    split at. Against mpmath's quadrature of the exact integrand split at
    the kinks, with light absorbed slowly and strongly (the second makes
    one 7-point rule too coarse on a cell): the error within the tolerance
    and within the estimate."""
    a, b = 1.0, 10.0
    i = np.arange(14)[:, None, None]
    P = np.broadcast_to(a + b * (i + 2.0), (14, 8, 8)).copy()
    vol = sc.Volume(P)
    cam = vol.camera(10, 10, axis="+x")
    tf_q, tf_rgb = [0, 50, 100], [[0, 0, 0], [1, 0.2, 0], [0.1, 0.9, 0.3]]
    rgba, err = sc.render_color(vol, cam, colormap=[[q, *c] for q, c in zip(tf_q, tf_rgb)],
                                sigma=sigma, tol=tol)
    mp.mp.dps = 30
    u0, u1 = mp.mpf(3), mp.mpf(14)  # the valid domain along u
    q = lambda u: a + b * u
    tau = lambda u: a * (u - u0) + b * (u ** 2 - u0 ** 2) / 2

    def c(u, j):
        v = q(u)
        if v >= 100:
            return mp.mpf(tf_rgb[2][j])
        k = 0 if v < 50 else 1
        f = (v - tf_q[k]) / (tf_q[k + 1] - tf_q[k])
        return tf_rgb[k][j] + f * (tf_rgb[k + 1][j] - tf_rgb[k][j])

    cuts = [u0, (mp.mpf(50) - a) / b, (mp.mpf(100) - a) / b, u1]
    want = [sum(mp.quad(lambda u: c(u, j) * sigma * q(u) * mp.exp(-sigma * tau(u)), [x0, x1])
                for x0, x1 in zip(cuts[:-1], cuts[1:])) for j in range(3)]
    got = rgba[5, 5, :3]
    e = max(abs(float(g - w)) for g, w in zip(got, want))
    assert e <= tol * max(abs(float(w)) for w in want), (e, err[5, 5])
    assert e <= err[5, 5] + 1e-16, (e, err[5, 5])


def mp_pixel(P, o, d, ch, sigma, tf_q, tf_rgb, dps=30, parts=None):
    """The pixel by mpmath: q per knot segment as its exact polynomial
    (degree 9, through 10 Chebyshev points of SciPy's q), tau exact from
    it, the emission by mpmath.quad split at every crossing of a control
    value. Colour R, G, B (no background). parts: [(P, o), ...], cubic
    patches on valid domains whose q add (each o the ray's origin in its
    own coordinates), in place of the one (P, o); ch spans them all."""
    mp.mp.dps = dps
    parts = parts or [(P, o)]
    pts = sorted(set().union(*(ref.breakpoints(po, d, ch[0], ch[1]) for _, po in parts)))
    tau = mp.mpf(0)
    out = [mp.mpf(0)] * 3
    nodes = np.cos(np.pi * (np.arange(10) + 0.5) / 10)

    def tf(q):
        k = int(np.searchsorted(tf_q, float(q)))
        if k <= 0:
            return [mp.mpf(x) for x in tf_rgb[0]]
        if k >= len(tf_q):
            return [mp.mpf(x) for x in tf_rgb[-1]]
        f = (q - tf_q[k - 1]) / (tf_q[k] - tf_q[k - 1])
        return [tf_rgb[k - 1][j] + f * (tf_rgb[k][j] - tf_rgb[k - 1][j]) for j in range(3)]

    for s0, s1 in zip(pts[:-1], pts[1:]):
        if not s1 > s0:
            continue
        s = 0.5 * (s0 + s1) + 0.5 * (s1 - s0) * nodes
        qs = np.zeros_like(s)
        for Pp, po in parts:  # (a piece is inside or outside each domain)
            lo, hi = ref.domain_box(Pp.shape, (4, 4, 4), "valid")
            mid = np.array(po) + 0.5 * (s0 + s1) * np.array(d)
            if np.all((lo <= mid) & (mid <= hi)):
                B = [ref.design(po[k] + s * d[k], Pp.shape[k], 4) for k in range(3)]
                qs = qs + np.einsum("ijk,pi,pj,pk->p", Pp, B[0], B[1], B[2])
        if not np.any(qs):  # zero at 10 points: q is 0 on the segment
            continue
        # the degree-9 polynomial in x in [-1, 1] through them, in mpmath
        V = mp.matrix([[mp.mpf(x) ** k for k in range(10)] for x in nodes])
        coef = mp.lu_solve(V, mp.matrix([mp.mpf(v) for v in qs]))
        h = mp.mpf(s1 - s0) / 2
        q = lambda x: mp.polyval(list(reversed(list(coef))), x)
        anti = [mp.mpf(0)] + [coef[k] / (k + 1) for k in range(10)]
        A = lambda x: mp.polyval(list(reversed(anti)), x)
        base = tau - h * A(-1)
        cuts = {mp.mpf(-1), mp.mpf(1)}
        # |q(x) - coef[0]| <= sum |coef[k]| on [-1, 1]: a control value
        # past that bound is not crossed (and needs no roots)
        reach = sum(abs(coef[k]) for k in range(1, 10))
        for qk in tf_q:  # where c(q) has its kinks
            if abs(qk - coef[0]) > reach:
                continue
            poly = list(reversed(list(coef)))
            poly[-1] -= qk
            for r in mp.polyroots(poly, maxsteps=200, extraprec=60, error=False):
                if abs(mp.im(r)) < 1e-20 and -1 < mp.re(r) < 1:
                    cuts.add(mp.re(r))
        cuts = sorted(cuts)
        seen = {}  # the three channels' quadratures share their nodes

        def emitted(x):
            if x not in seen:
                qx = q(x)
                w = sigma * qx * mp.exp(-sigma * (base + h * A(x))) * h
                seen[x] = [c * w for c in tf(qx)]
            return seen[x]
        for j in range(3):
            f = lambda x, j=j: emitted(x)[j]
            out[j] += sum(mp.quad(f, [x0, x1]) for x0, x1 in zip(cuts[:-1], cuts[1:]))
        tau = base + h * A(1)
    return [float(v) for v in out], float(tau)


def test_against_mpmath_with_a_transfer_function():
    """A smooth random volume (positive, so no clamping) with viridis over
    its range: sampled pixels against mpmath within the requested
    tolerance, and the error estimate there."""
    rng = np.random.default_rng(5)
    P = 20 + 60 * rng.uniform(size=(9, 9, 9))
    vol = sc.Volume(P)
    cam = vol.camera(20, 18, dir=(1, -2, 1.5))
    sigma = 0.01
    q, rgb, _ = sc.transfer("viridis", P)
    for tol in (1e-4, 1e-8):
        img, err = sc.render_color(vol, cam, colormap="viridis", sigma=sigma, tol=tol)
        for col, row in ((10, 9), (6, 7), (13, 11)):
            o, d, ch = chord(P.shape, cam, col, row)
            assert ch is not None
            want, tau = mp_pixel(P, o, d, ch, sigma, q, rgb)
            got = img[row, col, :3]
            scale = max(want)
            assert abs(img[row, col, 3] - (1 - math.exp(-sigma * tau))) < 1e-13
            assert np.abs(got - want).max() <= tol * scale * 2 + 1e-15, (tol, got, want)
            assert np.abs(got - want).max() <= 10 * err[row, col] + 1e-15


def test_color_volume_of_equal_channels_is_the_transfer_function():
    """Three channels equal to a linear map of q's coefficients give the
    colour a*q + b everywhere, which the transfer function [(lo, a lo +
    b), (hi, a hi + b)] gives over [lo, hi]: the two renders agree."""
    rng = np.random.default_rng(2)
    P = 10 + 50 * rng.uniform(size=(8, 9, 10))
    vol = sc.Volume(P)
    cam = vol.camera(16, 14, dir=(2, 1, -1))
    k = 1.0 / 60
    cv = np.stack([k * P, 0.5 * k * P, 0.25 * k * P], axis=-1)
    a, _ = sc.render_color(vol, cam, color_volume=cv, sigma=0.02, tol=1e-10)
    lo, hi = 0.0, 100.0
    tf = [[lo, k * lo, 0.5 * k * lo, 0.25 * k * lo], [hi, k * hi, 0.5 * k * hi, 0.25 * k * hi]]
    b, _ = sc.render_color(vol, cam, colormap=tf, sigma=0.02, tol=1e-10)
    assert np.abs(a - b).max() < 1e-9 * np.abs(b).max()


def test_negative_density_clamped_and_order_dependent():
    """A ringing volume (negative values) renders finite, and the clamped
    density is what absorbs: all-negative coefficients emit nothing and
    let the background through.  Mirroring the view direction changes the
    colour image (emission is ordered), not the alpha."""
    rng = np.random.default_rng(8)
    P = rng.uniform(-40, 60, (9, 9, 9))
    vol = sc.Volume(P)
    q, rgb = [-50, 0, 60], [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    tf = [[a, *c] for a, c in zip(q, rgb)]
    fwd, _ = sc.render_color(vol, vol.camera(16, 16, axis="+z"), colormap=tf, sigma=0.05)
    back, _ = sc.render_color(vol, vol.camera(16, 16, axis="-z"), colormap=tf, sigma=0.05)
    assert np.isfinite(fwd).all() and np.isfinite(back).all()
    # the -z view sees the same rays from the other end: columns mirrored
    assert np.abs(fwd[..., 3] - back[:, ::-1, 3]).max() < 1e-12
    assert np.abs(fwd[..., :3] - back[:, ::-1, :3]).max() > 1e-3
    neg = sc.Volume(-np.abs(P) - 1)
    img, _ = sc.render_color(neg, neg.camera(8, 8, axis="+x"), colormap=tf,
                             background=(0.2, 0.3, 0.4))
    assert np.abs(img[..., :3] - [0.2, 0.3, 0.4]).max() == 0 and np.abs(img[..., 3]).max() == 0


def test_refusals():
    vol = sc.Volume(np.ones((6, 6, 6)))
    cam = vol.camera(4, 4)
    with pytest.raises(sc.Error, match="increasing"):
        sc.render_color(vol, cam, colormap=[[1, 0, 0, 0], [1, 1, 1, 1]])
    with pytest.raises(sc.Error, match="tol"):
        sc.render_color(vol, cam, colormap="gray", value_range=(0, 1), tol=0)
    with pytest.raises(sc.Error, match="range"):
        sc.render_color(vol, cam, colormap="gray")  # a constant volume has no range
    with pytest.raises(ValueError, match="color_volume"):
        sc.render_color(vol, cam, color_volume=np.ones((6, 6, 5, 3)))
    with pytest.raises(sc.Error, match="neither a built-in"):
        sc.render_color(vol, cam, colormap="nosuchmap")


def test_cli_colormap_exr_png(tmp_path):
    """splinecast render --colormap FILE.csv on a constant slab: EXR R G B A
    and error against the closed form; PNG its 8-bit preview; bad maps and
    combinations refused, naming why."""
    from PIL import Image  # noqa: PLC0415

    from cli import channels, run, run_ok  # noqa: PLC0415
    q0, sigma, c, B = 3.0, 0.05, (0.2, 0.5, 0.8), (0.1, 0.1, 0.2)
    np.save(tmp_path / "c.npy", np.full((8, 9, 10), q0))
    (tmp_path / "map.csv").write_text("# q,r,g,b\n0,%g,%g,%g\n10,%g,%g,%g\n" % (c + c))
    flags = ["render", "--coeffs", tmp_path / "c.npy", "--axis", "+y", "--size", "20x16",
             "--colormap", tmp_path / "map.csv", "--sigma", sigma, "--background",
             ",".join(map(str, B)), "--tol", "1e-9"]
    run_ok(*flags, "--out", tmp_path / "c.exr", "--png", tmp_path / "c.png")
    ch = channels(tmp_path / "c.exr")
    assert {"R", "G", "B", "A", "error"} <= set(ch)
    L = 9 - 3  # the valid domain along v
    T = math.exp(-sigma * q0 * L)
    for name, want in zip("RGB", [ci * (1 - T) + bi * T for ci, bi in zip(c, B)]):
        assert np.abs(ch[name][8, 10] - want) < 1e-6  # EXR stores float32
    assert abs(ch["A"][8, 10] - (1 - T)) < 1e-6 and ch["error"].max() < 1e-9
    png = np.array(Image.open(tmp_path / "c.png").convert("RGB"))
    assert np.abs(png[8, 10] / 255.0 - [ch[n][8, 10] for n in "RGB"]).max() <= 0.5 / 255 + 1e-6
    (tmp_path / "bad.csv").write_text("0,1,1,1\n1,2\n")
    r = run(*flags[:-6], "--colormap", tmp_path / "bad.csv", "--png", tmp_path / "b.png")
    assert r.returncode == 2 and "bad.csv:2" in r.stderr
    r = run(*flags, "--iso", "1", "--png", tmp_path / "b.png")
    assert r.returncode == 2 and "--colormap" in r.stderr
    r = run(*flags[:-2], "--tol", "0", "--png", tmp_path / "b.png")
    assert r.returncode == 2 and "--tol" in r.stderr
    r = run(*flags[:-8], "--colormap", "nosuch", "--png", tmp_path / "b.png")
    assert r.returncode == 2 and "not a built-in map" in r.stderr
    assert not (tmp_path / "b.png").exists()


def test_cli_color_volume(tmp_path):
    """splinecast render --color-volume RGB.npy: a constant-density slab
    with a colour volume of constant channels against the closed form, in
    C and Fortran order and as float32; a random colour volume as
    render_color gives it; wrong shapes and flag mixes refused."""
    from cli import channels, run, run_ok  # noqa: PLC0415
    q0, sigma, c = 3.0, 0.05, (0.2, 0.5, 0.8)
    np.save(tmp_path / "c.npy", np.full((8, 9, 10), q0))
    cv = np.empty((8, 9, 10, 3))
    cv[...] = c
    np.save(tmp_path / "rgb.npy", cv)
    np.save(tmp_path / "rgbf.npy", np.asfortranarray(cv.astype(np.float32)))
    flags = ["render", "--coeffs", tmp_path / "c.npy", "--axis", "+y", "--size", "20x16",
             "--sigma", sigma, "--tol", "1e-9"]
    T = math.exp(-sigma * q0 * (9 - 3))
    for f in ("rgb.npy", "rgbf.npy"):
        run_ok(*flags, "--color-volume", tmp_path / f, "--out", tmp_path / "c.exr")
        ch = channels(tmp_path / "c.exr")
        for name, want in zip("RGB", c):
            assert abs(ch[name][8, 10] - want * (1 - T)) < 1e-6
        assert abs(ch["A"][8, 10] - (1 - T)) < 1e-6
    rng = np.random.default_rng(5)
    P = rng.uniform(0, 4, (8, 9, 10))
    rgb = rng.uniform(0, 1, (8, 9, 10, 3))
    np.save(tmp_path / "p.npy", P)
    np.save(tmp_path / "rand.npy", rgb)
    run_ok("render", "--coeffs", tmp_path / "p.npy", "--size", "24x20", "--sigma", "0.2",
           "--color-volume", tmp_path / "rand.npy", "--out", tmp_path / "r.exr")
    vol = sc.Volume(P)
    want, _ = sc.render_color(vol, vol.camera(24, 20), color_volume=rgb, sigma=0.2)
    ch = channels(tmp_path / "r.exr")
    for k, name in enumerate("RGBA"):  # float32 in the EXR (the CLI may be another build)
        assert np.abs(ch[name] - want[..., k]).max() < 1e-6
    np.save(tmp_path / "short.npy", rgb[:, :, :9])
    for extra, msg in ((["--color-volume", tmp_path / "c.npy"], "not 4-D"),
                       (["--color-volume", tmp_path / "short.npy"], "mesh is (8, 9, 10)"),
                       (["--color-volume", tmp_path / "rgb.npy", "--colormap", "ct"],
                        "not both"),
                       (["--color-volume", tmp_path / "rgb.npy", "--iso", "1"], "--color-volume"),
                       (["--background", "0,0,0"], "one of --colormap and --color-volume")):
        r = run(*flags, *extra, "--png", tmp_path / "b.png")
        assert r.returncode == 2 and msg in r.stderr, (extra, r.stderr)
    assert not (tmp_path / "b.png").exists()


def test_colored_session_equals_full_renders():
    """A coloured session after random brushes (and undo, redo, a side
    view) equals render_color for its current coefficients: an edit
    integrates each touched ray from the mark before its box to the mark
    after it and rescales the rest, which agrees to rounding (far inside
    the tolerance); undo integrates its rays whole and gives back the
    bits the pixels had."""
    rng = np.random.default_rng(12)
    P = 10 + 70 * rng.uniform(size=(14, 15, 13))
    vol = sc.Volume(P)
    cam = vol.camera(40, 36, dir=(1, 2, -3))
    side = vol.camera(30, 30, axis="+x")
    kw = dict(colormap="ct", value_range=(0, 150), sigma=0.015, background=(0.1, 0, 0.2))

    def full(c, camera):
        return sc.render_color(sc.Volume(np.array(c)), camera, **kw)

    def close(got, want):  # far below tol 1e-6 of colours <= 1: rounding only
        return np.abs(got[0] - want[0]).max() < 1e-13 and np.abs(got[1] - want[1]).max() < 1e-13

    with sc.Session.storeless(vol, cam, iso=60) as s:
        s.set_history("64M")
        s.set_color(**kw)
        s.add_camera(side)
        a, e = s.color_image()
        assert np.array_equal(a, full(s.coeffs, cam)[0])
        s.brush("add", (7, 7, 6), 2.5, 40)
        assert not np.array_equal(s.color_image()[0], a)
        s.undo()  # whole rays again: the same bits as before the brush
        assert np.array_equal(s.color_image()[0], a) and np.array_equal(s.color_image()[1], e)
        moved = 0
        for k in range(12):
            op = ("add", "sub", "smooth", "set")[k % 4]
            amt = 0.5 if op == "smooth" else 40
            before = s.color_image(0)[0]
            s.brush(op, tuple(rng.uniform(3, 11, 3)), rng.uniform(1.5, 3.5), amt)
            moved += np.abs(s.color_image(0)[0] - before).max() > 1e-3
            assert close(s.color_image(0), full(s.coeffs, cam)), k
        assert moved >= 8  # the brushes changed colours far beyond the bound
        for view, camera in ((0, cam), (1, side)):
            assert close(s.color_image(view), full(s.coeffs, camera)), view
        s.undo()
        s.undo()
        assert close(s.color_image(1), full(s.coeffs, side))
        s.redo()
        assert close(s.color_image(0), full(s.coeffs, cam))
        sub = s.color_image(0, (5, 6, 20, 30))[0]
        assert np.array_equal(sub, s.color_image(0)[0][6:30, 5:20])
        s.set_color(None)
        with pytest.raises(sc.Error, match="no colour"):
            s.color_image()


def test_session_marks_on_long_rays():
    """Rays through 147 non-empty cells, more than the marks' candidates
    hold (every other one dropped twice as they fill): brushes at the
    front, the middle and the back, one emptying a stretch and one
    filling a stretch it had emptied, each leave the session equal to a
    full render to rounding."""
    rng = np.random.default_rng(5)
    P = 10 + 70 * rng.uniform(size=(8, 9, 150))
    vol = sc.Volume(P)
    cam = vol.camera(16, 18, axis="+z")
    kw = dict(colormap="ct", value_range=(0, 150), sigma=0.0005, background=(0.2, 0.1, 0))
    with sc.Session.storeless(vol, cam) as s:
        s.set_color(**kw)
        for op, z, amt in (("add", 8, 40), ("sub", 75, 30), ("set", 140, 0), ("set", 60, 0),
                           ("add", 60, 90), ("smooth", 30, 0.5)):
            before = s.color_image()[0]
            s.brush(op, (4, 4.5, z), 3.0, amt)
            got, gerr = s.color_image()
            want, werr = sc.render_color(sc.Volume(np.array(s.coeffs)), cam, **kw)
            assert np.abs(got - before).max() > 1e-4, (op, z)
            assert np.abs(got - want).max() < 1e-13 and np.abs(gerr - werr).max() < 1e-13, (op, z)


def test_sparse_volume_steps_over_empty_boxes():
    """Two blobs in a volume that is zero elsewhere: the walk steps over
    boxes of cells with q <= 0 at once and starts again at their exits.
    Pixels whose rays cross empty boxes and both blobs against mpmath; a
    coloured session that brushes material into an empty box and the
    material out of a blob against render_color."""
    rng = np.random.default_rng(21)
    P = np.zeros((36, 30, 28))
    P[3:10, 4:11, 4:11] = 30 + 40 * rng.uniform(size=(7, 7, 7))
    P[24:31, 19:26, 17:24] = 20 + 50 * rng.uniform(size=(7, 7, 7))
    vol = sc.Volume(P)
    cam = vol.camera(22, 20, dir=(20.0, 15.0, 13.0))
    sigma = 0.02
    q, rgb, _ = sc.transfer("viridis", P)
    img, _ = sc.render_color(vol, cam, colormap="viridis", sigma=sigma, tol=1e-9)
    tau = sc.render(vol, cam).tau
    picks = np.argsort(tau.ravel())[::-1][:2]
    for p in picks:
        row, col = divmod(int(p), 22)
        o, d, ch = chord(P.shape, cam, col, row)
        want, t = mp_pixel(P, o, d, ch, sigma, q, rgb)
        assert abs(img[row, col, 3] - (1 - math.exp(-sigma * t))) < 1e-13
        assert np.abs(img[row, col, :3] - want).max() <= 2e-9 * max(want) + 1e-15
    kw = dict(colormap="viridis", value_range=(0, 80), sigma=sigma)
    with sc.Session.storeless(vol, cam) as s:
        s.set_color(**kw)
        # material into an empty box; a blob emptied whole (the marks
        # inside it then lie on empty cells); the blob behind it edited
        # (its rays start from those marks); material where the first was
        for op, at, amount in (("add", (17, 14, 14), 50), ("set", (6, 7, 7), 0),
                               ("set", (6, 7, 7), 0), ("add", (27, 22, 20), 40),
                               ("sub", (27, 22, 20), 25), ("add", (6, 7, 7), 60),
                               ("add", (30, 8, 5), 30)):
            before = s.color_image()[0]
            s.brush(op, at, 4.5 if op == "set" else 3.0, amount)
            got = s.color_image()[0]
            want, _ = sc.render_color(sc.Volume(np.array(s.coeffs)), cam, **kw)
            assert np.abs(got - want).max() < 1e-13, (op, at)
