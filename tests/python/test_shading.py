"""Seeing data (docs/shading.md) against independent references: the
lighting model on a sphere in closed form, concave against convex, caps
against flat faces, iso-below against iso on the negated field, the exact
MIP against dense sampling with SciPy (map_coordinates, refined with
scipy.optimize) and against a closed form, Otsu's threshold against
scikit-image, percentiles against numpy, and incremental shading against
a full render after random edits.

Cubic B-splines reproduce quadratics: with B_i(t) = N_4(t - i) centred at
i + 2, t = sum (i + 2) B_i(t) and t^2 = sum ((i + 2)^2 - 1/3) B_i(t), so
coefficients P_ijk = 100 - sum_a ((i_a + 2 - c_a)^2 - 1/3) make exactly
q(p) = 100 - |p - c|^2, whose level q0 is the sphere |p - c| = sqrt(100 - q0).
"""
import numpy as np
import pytest
from scipy import ndimage, optimize

import splinecast as sc

N = 24
C = np.array([13.2, 12.7, 13.5])  # the sphere's centre, parametric = world


def quadratic_coeffs(n=N, c=C):
    idx = [np.arange(n) + 2.0 - c[a] for a in range(3)]
    I, J, K = np.meshgrid(*idx, indexing="ij")
    return 100.0 - (I**2 - 1 / 3) - (J**2 - 1 / 3) - (K**2 - 1 / 3)


def key_light(d, l_cam=(-1.0, 1.0, 2.0), up=(0.0, 1.0, 0.0)):
    """The light in world space from the camera frame: x right, y up, z
    toward the viewer; right = normalise(d x up), up' = right x d."""
    right = np.cross(d, up)
    if np.linalg.norm(right) < 1e-12:  # looking along y: the up hint is +z
        right = np.cross(d, (0.0, 0.0, 1.0))
    right /= np.linalg.norm(right)
    upv = np.cross(right, d)
    l = l_cam[0] * right + l_cam[1] * upv - l_cam[2] * d
    return l / np.linalg.norm(l)


def blinn_phong(n, l, v, ambient=0.15, diffuse=0.7, specular=0.15, shininess=32.0):
    h = (l + v) / np.linalg.norm(l + v)
    nl = float(n @ l)
    if nl <= 0:
        return ambient
    return ambient + diffuse * nl + specular * max(0.0, float(n @ h)) ** shininess


def test_sphere_lighting_closed_form():
    """Hit point, normal, Lambert and specular terms of a sphere from a
    radial field, at every pixel that sees it, to 1e-9."""
    vol = sc.Volume(quadratic_coeffs())
    d = np.array([0.3, -0.5, 0.81])
    d /= np.linalg.norm(d)
    q0 = 64.0
    r = np.sqrt(100 - q0)
    for light, spec in ((None, None), ((2.0, 1.0, 0.5), (0.6, 12.0)), ("head", None)):
        cam = vol.camera(48, 48, dir=tuple(d), zoom=1.3)
        img = sc.render(vol, cam, iso=q0, light=light, specular=spec)
        l = -d if light == "head" else key_light(d, light or (-1.0, 1.0, 2.0))
        terms = dict(ambient=0.15, diffuse=0.85, specular=0.0) if light == "head" else \
            dict(specular=spec[0], shininess=spec[1]) if spec else {}
        seen = 0
        for row in range(0, 48, 2):
            for col in range(0, 48, 2):
                o, dd, _ = cam.ray(col, row)
                o, dd = np.array(o), np.array(dd)
                oc = o - C
                b = oc @ dd
                disc = b * b - (oc @ oc - r * r)
                if disc < 1e-6:  # misses or grazes: no closed-form hit to compare
                    continue
                s = -b - np.sqrt(disc)
                n = (o + s * dd - C) / r
                assert img.z[row, col] == pytest.approx(s, abs=1e-9)
                assert np.abs(img.normal[row, col] - n).max() <= 1e-9
                want = blinn_phong(n, l, -dd, **terms)
                assert abs(img.shade[row, col] - want) <= 1e-9, (light, row, col)
                seen += 1
        assert seen > 100


def height_field(sign):
    """A slab q = 50 + 10 (12 - p_z) with a bump (sign +1) or a dimple
    (sign -1) of the level surface: b(x, y) added to every k."""
    n = 24
    i = np.arange(n) + 2.0
    I, J, K = np.meshgrid(i, i, i, indexing="ij")
    bump = 30 * np.exp(-((I - 13) ** 2 + (J - 13) ** 2) / 8.0)
    return 50 + 10 * (12 - (K - 0.0)) + sign * bump


def test_concave_and_convex_differ_under_the_key_light_only():
    """Under a headlight a bump and a dimple shade alike (the shade sees
    only the normal's angle with the eye); under the default key light
    they do not: the point of the key light."""
    imgs = {}
    for sign in (1, -1):
        vol = sc.Volume(height_field(sign))
        cam = vol.camera(40, 40, axis="-z")  # from above the slab's top
        imgs[sign, "head"] = sc.render(vol, cam, iso=50, light="head").shade.copy()
        imgs[sign, "key"] = sc.render(vol, cam, iso=50).shade.copy()
    assert np.abs(imgs[1, "head"] - imgs[-1, "head"]).max() <= 1e-9
    diff = np.abs(imgs[1, "key"] - imgs[-1, "key"])
    assert diff.max() > 0.2 and (diff > 0.05).sum() > 20


@pytest.mark.parametrize("axis", ["+x", "-x", "+y", "-y", "+z", "-z", (1.0, 2.0, 3.0)])
def test_caps_are_flat_faces(axis):
    """A textured field above the level everywhere fills D: with caps each
    ray hits where it enters D, with the entry face's outward normal, and
    the shade of a flat face; without caps the normal follows the texture."""
    n = 16
    g = np.arange(n)
    I, J, K = np.meshgrid(g, g, g, indexing="ij")
    P = 100 + 20 * np.sin(0.9 * I) * np.cos(0.7 * J + 0.3 * K)
    vol = sc.Volume(P)
    kw = {"axis": axis} if isinstance(axis, str) else {"dir": axis}
    cam = vol.camera(32, 32, **kw)
    img = sc.render(vol, cam, iso=50)
    lo, hi = 3.0, float(n)  # the valid domain [o - 1, n] on every axis
    hits = 0
    for row in range(32):
        for col in range(32):
            o, d, _ = cam.ray(col, row)
            o, d = np.array(o), np.array(d)
            if img.alpha[row, col] == 0:
                continue
            # slab entry: the face crossed last on the way in
            t_in, face = -np.inf, None
            for a in range(3):
                if d[a] == 0:
                    continue
                t0, t1 = (lo - o[a]) / d[a], (hi - o[a]) / d[a]
                t_near = min(t0, t1)
                if t_near > t_in:
                    t_in, face = t_near, a
            corner = (np.sort(np.abs(o + t_in * d - (lo + hi) / 2))[-2] > (hi - lo) / 2 - 1e-6)
            if corner:  # an edge or corner of D: two faces are the entry
                continue
            nf = np.zeros(3)
            nf[face] = -np.sign(d[face])
            assert img.z[row, col] == pytest.approx(t_in, abs=1e-9)
            assert np.abs(img.normal[row, col] - nf).max() <= 1e-12
            assert img.shade[row, col] == pytest.approx(blinn_phong(nf, key_light(d), -d),
                                                        abs=1e-12)
            hits += 1
    assert hits > 500
    off = sc.render(vol, cam, iso=50, caps=False)
    assert np.array_equal(off.z, img.z)  # the same hit, another normal
    assert np.abs(off.normal - img.normal).max() > 0.1


def test_iso_below_is_iso_on_the_negated_field():
    P = np.random.default_rng(5).uniform(0, 100, (14, 15, 16))
    a, b = sc.Volume(P), sc.Volume(-P)
    for kw in ({"dir": (1, 2, 3)}, {"eye": (-20, 30, 40)}):
        img_a = sc.render(a, a.camera(40, 36, **kw), iso=55)
        img_b = sc.render(b, b.camera(40, 36, **kw), iso_below=-55)
        assert np.isfinite(img_a.z).sum() > 200
        assert np.array_equal(img_a.z, img_b.z)
        assert np.abs(img_a.normal - img_b.normal).max() <= 1e-12
        assert np.abs(img_a.shade - img_b.shade).max() <= 1e-12


def spline_on_ray(P, o, d):
    """q(o + s d) for cubic coefficients P by SciPy: B_i is centred at
    i + 2, scipy's cubic B-spline of index i at i, so q(p) = spline(p - 2)."""
    def q(s):
        s = np.atleast_1d(s)
        pts = (o[:, None] + d[:, None] * s[None, :]) - 2.0
        return ndimage.map_coordinates(P, pts, order=3, prefilter=False, mode="nearest")
    return q


@pytest.mark.parametrize("which", ["max", "min"])
def test_mip_against_dense_sampling(which):
    """Never above the exact maximum beyond rounding at 64 samples a cell;
    the best sample refined by Brent's method agrees to 1e-6."""
    rng = np.random.default_rng(9)
    P = rng.uniform(-50, 100, (12, 13, 14))
    vol = sc.Volume(P)
    cam = vol.camera(20, 18, dir=(1.0, 1.7, 2.3))
    img = sc.render(vol, cam, mip=which == "max", minip=which == "min")
    sign = 1 if which == "max" else -1
    assert img.has_extremum == sign
    worst_above, worst_refined, rays = 0.0, 0.0, 0
    lo, hi = np.array([3.0, 3.0, 3.0]), np.array([12.0, 13.0, 14.0])
    for row in range(0, 18, 2):
        for col in range(20):
            o, d, _ = cam.ray(col, row)
            o, d = np.array(o), np.array(d)
            t0, t1 = (lo - o) / d, (hi - o) / d
            sa, sb = np.minimum(t0, t1).max(), np.maximum(t0, t1).min()
            if not sb > sa:
                assert img.alpha[row, col] == 0
                continue
            q = spline_on_ray(P, o, d)
            cells = (sb - sa) * np.abs(d).sum()  # at most this many cell crossings
            s = np.linspace(sa, sb, int(64 * max(cells, 1)) + 1)
            v = sign * q(s)
            exact = sign * img.extremum[row, col]
            worst_above = max(worst_above, v.max() - exact)
            k = int(np.argmax(v))
            res = optimize.minimize_scalar(lambda t: -sign * q(t)[0], method="bounded",
                                           bounds=(s[max(k - 1, 0)], s[min(k + 1, len(s) - 1)]),
                                           options={"xatol": 1e-12})
            refined = max(-res.fun, v[k])
            worst_refined = max(worst_refined, abs(refined - exact))
            assert sign * q(img.extremum_s[row, col])[0] == pytest.approx(exact, abs=1e-9)
            rays += 1
    assert rays > 80
    assert worst_above <= 1e-10 * np.abs(P).max()
    assert worst_refined <= 1e-6 * np.abs(P).max()


def test_mip_closed_form_quadratic():
    """q = 100 - |p - c|^2 is largest on a ray at the point nearest c
    (or at the chord's end nearest it)."""
    vol = sc.Volume(quadratic_coeffs())
    cam = vol.camera(30, 30, dir=(0.4, -1.0, 0.7))
    img = sc.render(vol, cam, mip=True)
    lo, hi = np.full(3, 3.0), np.full(3, float(N))
    for row in range(0, 30, 2):
        for col in range(0, 30, 2):
            o, d, _ = cam.ray(col, row)
            o, d = np.array(o), np.array(d)
            t0, t1 = (lo - o) / d, (hi - o) / d
            sa, sb = np.minimum(t0, t1).max(), np.maximum(t0, t1).min()
            if not sb > sa:
                continue
            s = np.clip((C - o) @ d, sa, sb)
            want = 100 - np.sum((o + s * d - C) ** 2)
            assert img.extremum[row, col] == pytest.approx(want, abs=1e-9)
            assert img.extremum_s[row, col] == pytest.approx(s, abs=1e-6)


def test_otsu_matches_scikit_image():
    skf = pytest.importorskip("skimage.filters")
    rng = np.random.default_rng(3)
    for values in (np.concatenate([rng.normal(20, 5, 4000), rng.normal(80, 10, 6000)]),
                   rng.uniform(-3, 7, 10001), np.round(rng.normal(0, 1, 5000), 1),
                   quadratic_coeffs().ravel()):
        want = skf.threshold_otsu(values)
        got = sc.otsu(values)
        width = (values.max() - values.min()) / 256
        assert abs(got - want) <= 1e-9 * width, (got, want)
    assert sc.otsu(np.full(10, 4.5)) == 4.5


def test_percentiles_match_numpy():
    rng = np.random.default_rng(4)
    v = rng.normal(0, 1, 9999)
    p = [0, 1, 5, 25, 50, 75, 95, 99, 100, 33.3]
    assert np.allclose(sc.percentiles(v, p), np.percentile(v, p), rtol=0, atol=1e-15)
    with pytest.raises(sc.Error, match="outside"):
        sc.percentiles(v, [101])


def test_content_box_and_frame():
    """The box holds every cell whose coefficients reach the level and no
    other; framing it gives a smaller pixel size than framing D."""
    P = np.zeros((20, 20, 20))
    P[8:11, 5:7, 12:15] = 100
    vol = sc.Volume(P)
    lo, hi = vol.content_box(50)
    # coefficient i reaches the cells i .. i + 3 (cubic), clipped to D = [3, 20]
    assert lo == (8.0, 5.0, 12.0) and hi == (14.0, 10.0, 18.0)
    assert vol.content_box(150) is None
    full = vol.camera(64, 64, dir=(1, 1, 1)).info["pixel_size"]
    framed = vol.camera(64, 64, dir=(1, 1, 1), frame="content", frame_level=50)
    assert framed.info["pixel_size"] < 0.5 * full
    centre = np.mean([lo, hi], axis=0)
    assert np.allclose(framed.info["center"], centre)
    zoomed = vol.camera(64, 64, dir=(1, 1, 1), zoom=2).info["pixel_size"]
    assert zoomed == pytest.approx(full / 2, rel=1e-15)


def test_display_is_clamped_and_windowed():
    """Ringing coefficients give slightly negative tau: the display never
    leaves [0, 1]; a window maps tau (or the MIP) linearly."""
    P = np.random.default_rng(2).uniform(-100, 40, (12, 12, 12))
    vol = sc.Volume(P)
    cam = vol.camera(24, 24, dir=(1, 2, 3))
    img = sc.render(vol, cam, iso=60)
    assert (img.tau[img.alpha > 0] < 0).any()
    T, Y, rgb = img.display(sigma=0.01)
    assert Y.min() >= 0 and Y.max() <= 1 and rgb.min() >= 0 and rgb.max() <= 1
    lo, hi = np.percentile(img.tau[img.alpha > 0], [10, 90])
    _, Yw, _ = img.display(window=(lo, hi))
    assert np.allclose(Yw, np.clip((img.tau - lo) / (hi - lo), 0, 1), atol=1e-6)
    mip = sc.render(vol, cam, mip=True)
    _, Ym, _ = mip.display()
    e = mip.extremum[mip.alpha > 0]
    want = np.where(mip.alpha > 0, (mip.extremum - e.min()) / (e.max() - e.min()), 0)
    assert np.allclose(Ym, want, atol=1e-6)


def test_incremental_shading_with_key_light_caps_and_below():
    """After random edits a session's shading (key light, specular, caps,
    iso-below, two-sided) equals a full render of its coefficients."""
    rng = np.random.default_rng(21)
    P = 100 + 20 * rng.standard_normal((16, 16, 16))
    vol = sc.Volume(P)
    cam = vol.camera(40, 40, dir=(1.0, -0.6, 0.8))
    kw = dict(iso_below=90, light=(1.0, 2.0, 0.5), specular=(0.4, 20), two_sided=True)
    with sc.Session.storeless(vol, cam, **kw) as s:
        for _ in range(25):
            c = rng.uniform(3, 16, 3)
            s.brush("sub" if rng.random() < 0.5 else "add", tuple(c), rng.uniform(1.5, 4),
                    rng.uniform(5, 40))
        edited = s.coeffs.copy()
        got = s.image()
        full = sc.render(sc.Volume(edited), cam, **kw)
        both = np.isfinite(full.z)
        assert both.sum() > 300 and np.array_equal(np.isfinite(got.z), both)
        assert np.abs(got.z[both] - full.z[both]).max() <= 1e-9
        assert np.abs(got.normal - full.normal).max() <= 1e-9
        assert np.abs(got.shade - full.shade).max() <= 1e-9
        caps = (got.z == full.z) & both
        assert caps.sum() > 0


def test_a_crossing_on_a_knot_plane_is_not_a_cap():
    """q = 50 + 10 (p_z - 8) crosses its level exactly on the knot plane
    p_z = 8, where one segment ends and the next starts: whichever of the
    two finds it (rounding decides), the hit is inside D, not at its entry,
    so the normal is the plane's, not a face's or the view's. Rays that
    enter D above the plane (already inside the solid z >= 8) are caps."""
    n = 16
    K = np.arange(n) + 2.0
    P = np.broadcast_to(50 + 10 * (K - 8), (n, n, n)).copy()
    vol = sc.Volume(P)
    d = np.array([1.0, 2.0, 3.0]) / np.sqrt(14)
    cam = vol.camera(48, 48, dir=tuple(d))
    img = sc.render(vol, cam, iso=50)
    lo, hi = 3.0, float(n)
    inner = caps = 0
    for row in range(48):
        for col in range(48):
            if not np.isfinite(img.z[row, col]):
                continue
            o, dd, _ = cam.ray(col, row)
            o, dd = np.array(o), np.array(dd)
            s_in = np.minimum((lo - o) / dd, (hi - o) / dd).max()
            s_plane = (8 - o[2]) / dd[2]
            if s_plane > s_in + 1e-9:
                assert img.z[row, col] == pytest.approx(s_plane, abs=1e-9)
                assert np.abs(img.normal[row, col] - [0.0, 0.0, -1.0]).max() <= 1e-12
                inner += 1
            else:
                assert img.z[row, col] == pytest.approx(s_in, abs=1e-9)
                caps += 1
    assert inner > 500 and caps > 50
