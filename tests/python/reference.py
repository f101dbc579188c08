"""Independent references: SciPy's B-splines and adaptive quadrature, with
breakpoints at every knot crossing.  Nothing here uses splinecast code."""
import math

import numpy as np
from scipy import integrate
from scipy.interpolate import BSpline


def domain_box(n, o, domain):
    lo = np.array([oo - 1 if domain == "valid" else 0 for oo in o], float)
    hi = np.array([nn if domain == "valid" else nn + oo - 1 for nn, oo in zip(n, o)], float)
    return lo, hi


def clip(lo, hi, p0, d, smin=-math.inf):
    sa, sb = smin, math.inf
    for a in range(3):
        if d[a] == 0:
            if not lo[a] <= p0[a] <= hi[a]:
                return None
            continue
        t1, t2 = (lo[a] - p0[a]) / d[a], (hi[a] - p0[a]) / d[a]
        sa, sb = max(sa, min(t1, t2)), min(sb, max(t1, t2))
    return (sa, sb) if sb > sa else None


def breakpoints(p0, d, sa, sb):
    pts = {sa, sb}
    for a in range(3):
        if d[a] == 0:
            continue
        u0, u1 = sorted((p0[a] + sa * d[a], p0[a] + sb * d[a]))
        for m in range(math.ceil(u0), math.floor(u1) + 1):
            s = (m - p0[a]) / d[a]
            if sa < s < sb:
                pts.add(s)
    return sorted(pts)


def basis(i, o):
    """B_i of order o on integer knots, 0 outside its support."""
    b = BSpline.basis_element(np.arange(i, i + o + 1, dtype=float), extrapolate=False)
    return lambda x: np.nan_to_num(b(x))


def weight_quad(c, o, p0, d, sa, sb):
    """w_c by scipy.integrate.quad (adaptive), split at knot crossings."""
    bs = [basis(c[a], o[a]) for a in range(3)]
    f = lambda s: bs[0](p0[0] + s * d[0]) * bs[1](p0[1] + s * d[1]) * bs[2](p0[2] + s * d[2])
    pts = breakpoints(p0, d, sa, sb)
    total = 0.0
    for a, b in zip(pts[:-1], pts[1:]):
        v, _ = integrate.quad(f, a, b, epsabs=1e-16, epsrel=1e-14, limit=200)
        total += v
    return total


def design(x, n, o):
    """Basis values of all n coefficients of order o at points x (scipy)."""
    # Extra knots on both sides so that the base interval covers the full
    # domain [0, n+o-1]; the extra basis functions are dropped.
    t = np.arange(-(o - 1), n + 2 * o - 1, dtype=float)
    x = np.clip(x, 0.0, n + o - 1 - 1e-300)
    m = BSpline.design_matrix(x, t, o - 1).toarray()
    return m[:, o - 1:o - 1 + n]


_GX, _GW = np.polynomial.legendre.leggauss(10)  # exact to degree 19


def weights_gauss(n, o, p0, d, sa, sb):
    """All weights (array of shape n) by 10-point Gauss-Legendre per
    knot-crossing sub-interval: exact for the degree <= 9 integrands."""
    pts = np.array(breakpoints(p0, d, sa, sb))
    a, b = pts[:-1], pts[1:]
    keep = b > a
    a, b = a[keep], b[keep]
    s = (0.5 * (a + b))[:, None] + (0.5 * (b - a))[:, None] * _GX[None, :]
    w = (0.5 * (b - a))[:, None] * _GW[None, :]
    s, w = s.ravel(), w.ravel()
    B = [design(p0[k] + s * d[k], n[k], o[k]) for k in range(3)]
    return np.einsum("p,pi,pj,pk->ijk", w, B[0], B[1], B[2])
