"""Weights and optical depth against independent references."""
import math

import zlib

import numpy as np
import pytest

import reference as ref
from splinecast_ctypes import Volume


def random_ray(rng, lo, hi):
    p = lo + (hi - lo) * rng.random(3)
    d = rng.normal(size=3)
    d /= np.linalg.norm(d)
    return p - 40 * d, d, p


def close(a, b, rel=1e-12):
    return abs(a - b) <= rel * max(1.0, abs(b))


@pytest.mark.parametrize("domain", ["valid", "full"])
@pytest.mark.parametrize("order", [(1, 1, 1), (2, 2, 2), (3, 3, 3), (4, 4, 4), (4, 2, 3), (1, 4, 2)])
@pytest.mark.parametrize("persp", [False, True])
def test_weights_against_adaptive_quad(domain, order, persp):
    """Every listed weight equals scipy.integrate.quad of B_i B_j B_k."""
    # a seed fixed by the case (hash() of strings differs in every process)
    rng = np.random.default_rng(zlib.crc32(repr((domain, order, persp)).encode()))
    n = tuple(o + 2 for o in order)
    vol = Volume(rng.random(n), order=order, domain=domain)
    lo, hi = ref.domain_box(n, order, domain)
    worst = 0.0
    for _ in range(3):
        org, d, inside = random_ray(rng, lo, hi)
        smin = -math.inf
        if persp:  # a perspective ray starts at an eye inside D
            org, smin = inside, 0.0
        got = vol.weights(org, d, smin)
        chord = ref.clip(lo, hi, org, d, smin)
        assert chord is not None
        for idx, w in got.items():
            c = np.unravel_index(idx, n)
            want = ref.weight_quad(c, order, org, d, *chord)
            worst = max(worst, abs(w - want) / max(1.0, abs(want)))
        # and every coefficient, listed or not: a dropped weight fails
        have = np.zeros(n)
        for idx, w in got.items():
            have.flat[idx] = w
        allw = ref.weights_gauss(n, order, org, d, *chord)
        worst = max(worst, float(np.max(np.abs(have - allw) / np.maximum(1.0, np.abs(allw)))))
        assert np.isfinite(worst) and allw.sum() > 0
    assert worst <= 1e-12
    vol.close()


def test_weights_many_rays_gauss_reference():
    """>= 10^4 random rays, orders 1..4, both domains, ortho and
    perspective: all weights (listed or not) against a 10-point
    Gauss-Legendre reference on SciPy's basis."""
    rng = np.random.default_rng(7)
    worst, rays = 0.0, 0
    for trial in range(40):
        order = tuple(int(x) for x in rng.integers(1, 5, size=3))
        n = tuple(o + int(rng.integers(0, 3)) for o in order)
        domain = ["valid", "full"][trial % 2]
        vol = Volume(rng.normal(size=n), order=order, domain=domain)
        lo, hi = ref.domain_box(n, order, domain)
        for _ in range(250):
            org, d, inside = random_ray(rng, lo, hi)
            smin = -math.inf
            if rays % 2:
                org, smin = inside, 0.0
            chord = ref.clip(lo, hi, org, d, smin)
            got = vol.weights(org, d, smin)
            want = ref.weights_gauss(n, order, org, d, *chord)
            have = np.zeros(n)
            for idx, w in got.items():
                have.flat[idx] = w
            err = np.abs(have - want) / np.maximum(1.0, np.abs(want))
            worst = max(worst, float(err.max()))
            # tau is the same sum with the coefficients
            tau, ch = vol.tau(org, d, smin)
            assert close(tau, float((want * vol.P).sum()))
            assert close(ch, chord[1] - chord[0])
            rays += 1
        vol.close()
    print(f"weights: worst relative error {worst:.3g} over {rays} rays")
    assert rays >= 10000
    assert worst <= 1e-12


def test_tau_perspective_camera_and_placement():
    """Perspective camera rays through a rotated, scaled, shifted patch:
    tau against quad of q in patch-local coordinates."""
    rng = np.random.default_rng(3)
    n, order = (6, 7, 5), (4, 3, 4)
    th = 0.7
    A = np.array([[math.cos(th), -math.sin(th), 0], [math.sin(th), math.cos(th), 0], [0, 0, 1]])
    A = A @ np.diag([2.0, 0.5, 1.5])
    b = np.array([10.0, -3.0, 1e3])
    vol = Volume(rng.random(n), order=order, placement=np.hstack([A, b[:, None]]))
    cam = vol.camera(width=7, height=5, eye=(25.0, 9.0, 1e3 + 20.0), fovy=35)
    lo, hi = ref.domain_box(n, order, "valid")
    Ainv = np.linalg.inv(A)
    checked = 0
    for r in range(5):
        for c in range(7):
            o, d, smin = vol.pixel_ray(cam, c, r)
            p0 = Ainv @ (np.array(o) - b)
            dp = Ainv @ np.array(d)
            chord = ref.clip(lo, hi, p0, dp, smin)
            tau, _ = vol.tau(o, d, smin)
            if chord is None:
                assert tau == 0
                continue
            want = sum(vol.P[c3] * ref.weights_gauss(n, order, p0, dp, *chord)[c3]
                       for c3 in np.ndindex(*n))
            assert close(tau, want)
            checked += 1
    assert checked > 5
    vol.close()


def test_iso_hit_against_scipy_root():
    """First crossing against a dense scan + brentq on scipy's spline."""
    from scipy.interpolate import BSpline
    from scipy.optimize import brentq
    rng = np.random.default_rng(11)
    n, order = (8, 8, 8), (4, 4, 4)
    P = 100 * rng.random(n)
    vol = Volume(P, order=order)
    lo, hi = ref.domain_box(n, order, "valid")

    def q(x):
        B = [ref.design(np.array([x[k]]), n[k], 4)[0] for k in range(3)]
        return float(np.einsum("i,j,k,ijk->", B[0], B[1], B[2], P))

    hits = 0
    for _ in range(30):
        org, d, _ = random_ray(rng, lo, hi)
        sa, sb = ref.clip(lo, hi, org, d)
        hit, s, _ = vol.iso_hit(org, d, 55.0)
        f = lambda t: q(org + t * d) - 55.0
        ts = np.linspace(sa + 1e-9, sb - 1e-9, 400)
        vals = [f(t) for t in ts]
        first = next((i for i, v in enumerate(vals) if v >= 0), None)
        if first is None:
            # no crossing on the scan: either none (then no hit), or a thin one
            # between two scan points, which the hit must then lie in
            if hit:
                k = np.searchsorted(ts, s)
                assert 0 < k < len(ts) and f(s) >= -1e-9 and max(vals[k - 1], vals[k]) < 0
            continue
        if first == 0:
            assert hit and abs(s - sa) <= 1e-9 * max(1, abs(sa))  # q >= iso where the ray enters
            continue
        want = brentq(f, ts[first - 1], ts[first], xtol=1e-14)
        assert hit and abs(s - want) <= 1e-9 * max(1, abs(want)), (s, want)
        hits += 1
    assert hits >= 5
    vol.close()
