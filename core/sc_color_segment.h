/* sc_color_segment.h -- the colour integrator's work on one cell segment
 * of a ray (not public): static functions, included by the colour kernel
 * sources (sc_color_ray.c walks rays, sc_color_cells.c sweeps a tile's
 * cells), each compiled once per instruction set (sc_cpu.h), so that the
 * segment polynomials and the quadrature's lanes get the widest vectors
 * and FMA the CPU has, and both drivers integrate a segment with the same
 * instructions (the same bits).
 *
 * Per cell segment: q as its exact polynomial in t in [0, 1], split where
 * it passes between > 0 and <= 0 (only the positive pieces absorb and
 * emit); on each positive piece tau(t) is the running depth plus h times
 * q's antiderivative, exact, and the emission integral is adaptive
 * Gauss-Kronrod (7-15).  A ray's segments are integrated front to back,
 * so the order along the ray is the model's: mirroring a view changes the
 * colours. */
#ifndef SC_COLOR_SEGMENT_H
#define SC_COLOR_SEGMENT_H

#include "sc_color.h"
#include "sc_internal.h"
#include "sc_iso.h"
#include "sc_segment.h"
#include "sc_segpoly.h"
#include "sc_traverse.h"

#include <float.h>
#include <math.h>
#include <string.h>

#define SC__MAX_DEPTH 40
#define SC__MAX_CHANGES (SC_MAX_DEGREE + 1)
#define SC__MAX_CUTS 512 /* sign changes and kinks in one segment */

static inline double sc__max(double a, double b) { return a > b ? a : b; }

/* Vectors of 8 doubles (GCC/Clang vector types: one register with
 * AVX-512, two with AVX2, four with SSE2), so that the quadrature's nodes,
 * their exp and weighted sums, and the Bernstein conversion are vector
 * operations whatever the copy's instruction set.  (-Wpsabi: they never
 * cross a call between copies.) */
#pragma GCC diagnostic ignored "-Wpsabi"
typedef double sc__v8 __attribute__((vector_size(64)));
typedef long long sc__v8i __attribute__((vector_size(64)));

/* The first control point with q[k] > v (strict) or q[k] >= v: n if none
 * (and for a NaN).  The points are sorted, so for the few of a usual map
 * that is a count, without a branch to mispredict (a segment asks up to
 * five times); a binary search for more. */
static int32_t sc__tf_after(const sc_transfer *tf, double v, int strict)
{
    if (tf->n <= 32 && v == v) {
        int32_t c = 0;
        if (strict)
            for (int32_t k = 0; k < tf->n; k++)
                c += tf->q[k] <= v;
        else
            for (int32_t k = 0; k < tf->n; k++)
                c += tf->q[k] < v;
        return c;
    }
    int32_t lo = 0, hi = tf->n;
    while (lo < hi) {
        int32_t mid = (lo + hi) / 2;
        if (strict ? tf->q[mid] > v : tf->q[mid] >= v)
            hi = mid;
        else
            lo = mid + 1;
    }
    return lo;
}

/* The colour at q, from the control interval q lies in (q[k] <= q <
 * q[k + 1]), and that interval (*iv); past the ends the end colours and
 * NULL (slope 0). */
static void sc__transfer_at(const sc__color_field *f, double q, double c[3],
                            const sc__tf_interval **iv)
{
    const sc_transfer *tf = &f->tf;
    const int32_t n = tf->n;
    int32_t k = sc__tf_after(tf, q, 1) - 1; /* q[k] <= q < q[k + 1] */
    if (k < 0 || k >= n - 1 || !(q == q)) {
        const double *e = tf->rgb + 3 * (k >= n - 1 ? n - 1 : 0);
        for (int j = 0; j < 3; j++)
            c[j] = e[j];
        *iv = NULL;
        return;
    }
    *iv = &f->tf_iv[k];
    double d = q - tf->q[k];
    for (int j = 0; j < 3; j++)
        c[j] = tf->rgb[3 * k + j] + d * (*iv)->slope[j];
}

static inline double sc__horner_loop(const double *c, int deg, double t)
{
    double v = c[deg];
    for (int k = deg - 1; k >= 0; k--)
        v = v * t + c[k];
    return v;
}

/* c at t.  The cubic case's degrees (9 and 10) by Estrin's scheme: pairs,
 * then pairs of pairs by t^2, t^4, t^8, so that the longest chain is 5
 * multiply-adds where Horner's is 10 (these evaluations wait on nothing
 * else, so their latency is their cost). */
#define SC__ESTRIN9(c, t, t2, t4, t8)                                                        \
    ((((c)[0] + (c)[1] * (t)) + ((c)[2] + (c)[3] * (t)) * (t2)) +                            \
     (((c)[4] + (c)[5] * (t)) + ((c)[6] + (c)[7] * (t)) * (t2)) * (t4) +                     \
     ((c)[8] + (c)[9] * (t)) * (t8))
#define SC__ESTRIN10(c, t, t2, t4, t8)                                                       \
    ((((c)[0] + (c)[1] * (t)) + ((c)[2] + (c)[3] * (t)) * (t2)) +                            \
     (((c)[4] + (c)[5] * (t)) + ((c)[6] + (c)[7] * (t)) * (t2)) * (t4) +                     \
     (((c)[8] + (c)[9] * (t)) + (c)[10] * (t2)) * (t8))

static inline double sc__horner_at(const double *c, int deg, double t)
{
    if (deg == 9 || deg == 10) {
        double t2 = t * t, t4 = t2 * t2, t8 = t4 * t4;
        return deg == 9 ? SC__ESTRIN9(c, t, t2, t4, t8) : SC__ESTRIN10(c, t, t2, t4, t8);
    }
    return sc__horner_loop(c, deg, t);
}

/* Monomial to Bernstein coefficients on [0, 1] for degree 9 (the cubic
 * case): B_k = sum_j C(k, j) / C(9, j) Q_j, the ratios tabulated by
 * column (the general conversion divides 45 times) and summed as vectors
 * over k: three of 4 lanes (sc_segpoly.h's sc__pv4), each one register
 * with AVX2.  (For 8-lane vectors of a table's rows times a scalar, GCC
 * 12 splats through the stack where AVX-512 is missing: store-forwarding
 * stalls, 11% of a coloured render on an AVX2 machine.) */
#define SC__B9(a, b, c, d, e, f, g, h, i, j) {a, b, c, d, e, f, g, h, i, j, 0, 0}
static const double SC__BERN9[10][12] = {
    SC__B9(1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0),
    SC__B9(0.0, 1.0 / 9, 2.0 / 9, 3.0 / 9, 4.0 / 9, 5.0 / 9, 6.0 / 9, 7.0 / 9, 8.0 / 9, 1.0),
    SC__B9(0, 0, 1.0 / 36, 3.0 / 36, 6.0 / 36, 10.0 / 36, 15.0 / 36, 21.0 / 36, 28.0 / 36, 1.0),
    SC__B9(0, 0, 0, 1.0 / 84, 4.0 / 84, 10.0 / 84, 20.0 / 84, 35.0 / 84, 56.0 / 84, 1.0),
    SC__B9(0, 0, 0, 0, 1.0 / 126, 5.0 / 126, 15.0 / 126, 35.0 / 126, 70.0 / 126, 1.0),
    SC__B9(0, 0, 0, 0, 0, 1.0 / 126, 6.0 / 126, 21.0 / 126, 56.0 / 126, 1.0),
    SC__B9(0, 0, 0, 0, 0, 0, 1.0 / 84, 7.0 / 84, 28.0 / 84, 1.0),
    SC__B9(0, 0, 0, 0, 0, 0, 0, 1.0 / 36, 8.0 / 36, 1.0),
    SC__B9(0, 0, 0, 0, 0, 0, 0, 0, 1.0 / 9, 1.0),
    SC__B9(0, 0, 0, 0, 0, 0, 0, 0, 0, 1.0)};

static void sc__bernstein(const double *Q, int deg, double *B)
{
    if (deg != 9) {
        sc__poly_bernstein(Q, deg, B);
        return;
    }
    sc__pv4 b0 = {0}, b1 = {0}, b2 = {0};
    for (int j = 0; j <= 9; j++) {
        sc__pv4 c0, c1, c2;
        memcpy(&c0, SC__BERN9[j], sizeof c0);
        memcpy(&c1, SC__BERN9[j] + 4, sizeof c1);
        memcpy(&c2, SC__BERN9[j] + 8, sizeof c2);
        const double q = Q[j];
        b0 += q * c0;
        b1 += q * c1;
        b2 += q * c2;
    }
    memcpy(B, &b0, sizeof b0);
    memcpy(B + 4, &b1, sizeof b1);
    B[8] = b2[0], B[9] = b2[1];
}

/* Where q crosses a transfer function's control values (c(q) has a kink
 * there, which Gauss-Kronrod would neither resolve nor see in its
 * estimate): only the values inside q's bounds on the segment (from B,
 * its Bernstein coefficients) are searched.  Appends up to max points of
 * (0, 1); returns their count. */
static int sc__kinks(const sc_transfer *tf, const double *Q, const double *B, int deg, double *t,
                     int max)
{
    double lo, hi;
    lo = hi = B[0];
    for (int k = 1; k <= deg; k++) {
        lo = B[k] < lo ? B[k] : lo;
        hi = B[k] > hi ? B[k] : hi;
    }
    /* a value q passes by no more than Q's rounding is not a kink there:
     * c(q) is then off its linear branch by at most slope times that */
    double noise = 64 * DBL_EPSILON * sc__max(fabs(lo), fabs(hi));
    int n = 0;
    int32_t end = sc__tf_after(tf, hi, 0);
    for (int32_t k = sc__tf_after(tf, lo, 1); k < end && n < max; k++) {
        double v = tf->q[k], d = sc__max(noise, 64 * DBL_EPSILON * fabs(v));
        if (v - d > lo && v + d < hi)
            n += sc__poly_level_crossings(Q, B, deg, v, t + n, max - n);
    }
    return n;
}

static void sc__sort(double *a, int n)
{
    for (int i = 1; i < n; i++) { /* insertion: a handful of points */
        double v = a[i];
        int j = i - 1;
        for (; j >= 0 && a[j] > v; j--)
            a[j + 1] = a[j];
        a[j + 1] = v;
    }
}

/* One positive piece's integrand: q, tau = base + h A(t), the colour. */
typedef struct sc__emit {
    const double *Q, *A; /* q and its antiderivative (from t = 0), monomial */
    int deg;
    double base, h, sigma;
    /* where the piece absorbs little (sigma (tau_b - tau_a) <= 1/4):
     * exp(-sigma tau) as Ta exp(-sigma (tau - tau_a)), the second by its
     * series, rel = h A(ta) (0: not so) */
    int near;
    double Ta, rel;
    const double *CQ[3]; /* the colour volume's channels, or NULL */
    int cdeg[3];
    /* nc 1: between two control points, where the colour is linear in q,
     * only scale (q - qm) times the absorbed light's density is integrated
     * (docs/math.md); nc 3: the colour itself, channel by channel */
    int nc;
    double qm, scale;
} sc__emit;

/* The Kronrod rules in lanes: nodes on [-1, 1], the Kronrod weights and
 * the embedded Gauss rule's (0 off its nodes), padded with zero weights
 * at the centre.  K7 (with G3) is the first try on a piece: the integrand
 * is smooth between kinks, and one K7 is often within the tolerance; K15
 * (with G7) where it is not. */
#define SC__K7_X 0.960491268708020283423507092629080, 0.774596669241483377035853079956480, \
                 0.434243749346802558002071502844628
#define SC__K7_W 0.104656226026467265193823857192073, 0.268488089868333440728569280666710, \
                 0.401397414775962222905051818618432
static const double K7X[8] = {-0.960491268708020283423507092629080,
                              -0.774596669241483377035853079956480,
                              -0.434243749346802558002071502844628, SC__K7_X, 0, 0};
static const double K7W[8] = {SC__K7_W, SC__K7_W, 0.450916538658474142345110087045571, 0};
static const double K7G[8] = {0, 0.555555555555555555555555555555556, 0,
                              0, 0.555555555555555555555555555555556, 0,
                              0.888888888888888888888888888888889, 0};
/* K15 (with G7) from QUADPACK's halves: the negative nodes, the positive,
 * the centre, one zero-weight pad. */
static const double K15X[16] = {
    -0.991455371120812639206854697526329, -0.949107912342758524526189684047851,
    -0.864864423359769072789712788640926, -0.741531185599394439863864773280788,
    -0.586087235467691130294144845693013, -0.405845151377397166906606412076961,
    -0.207784955007898467600689403773245, 0.991455371120812639206854697526329,
    0.949107912342758524526189684047851, 0.864864423359769072789712788640926,
    0.741531185599394439863864773280788, 0.586087235467691130294144845693013,
    0.405845151377397166906606412076961, 0.207784955007898467600689403773245,
    0.0, 0.0};
static const double K15W[16] = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.022935322010529224963732008058970,
    0.063092092629978553290700663189204, 0.104790010322250183839876322541518,
    0.140653259715525918745189590510238, 0.169004726639267902826583426598550,
    0.190350578064785409913256402421014, 0.204432940075298892414161999234649,
    0.209482141084727828012999174891714, 0.0};
static const double K15G[16] = {
    0.0, 0.129484966168869693270611432679082,
    0.0, 0.279705391489276667901467771423780,
    0.0, 0.381830050505118944950369775488975,
    0.0, 0.0,
    0.129484966168869693270611432679082, 0.0,
    0.279705391489276667901467771423780, 0.0,
    0.381830050505118944950369775488975, 0.0,
    0.417959183673469387755102040816327, 0.0};


/* exp(x) for x <= 0 in every lane, in plain arithmetic (libm's exp is one
 * call a node): x = k ln 2 + r with |r| <= ln 2 / 2 (Cody and Waite's
 * two-part ln 2), exp(r) by its Taylor series to r^13 (truncation below
 * 1e-17), 2^k put into the exponent bits.  Within 2 ulp of exp; 0 below
 * -708, where 2^k would be subnormal (light below 1e-307 of the ray's). */
static inline __attribute__((always_inline)) sc__v8 sc__exp_neg(sc__v8 x)
{
    const double shift = 0x1.8p52; /* adding it rounds x / ln 2 to an integer */
    sc__v8 kf = x * 1.44269504088896338700 + shift, k = kf - shift;
    sc__v8 r = (x - k * 6.93147180369123816490e-01) - k * 1.90821492927058770002e-10;
    /* 1 + r + r^2 T(r), T by Estrin's scheme (chains of 6, not 13) */
    sc__v8 r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
    sc__v8 b0 = (r * (1.0 / 6) + 0.5) + (r * (1.0 / 120) + 1.0 / 24) * r2;
    sc__v8 b1 = (r * (1.0 / 5040) + 1.0 / 720) + (r * (1.0 / 362880) + 1.0 / 40320) * r2;
    sc__v8 b2 = (r * (1.0 / 39916800) + 1.0 / 3628800) +
                (r * (1.0 / 6227020800.0) + 1.0 / 479001600) * r2;
    sc__v8 p = (r + r2 * ((b0 + b1 * r4) + b2 * r8)) + 1.0;
    /* k in kf's low bits, two's complement: 2^k's exponent field */
    sc__v8i bits = ((sc__v8i)kf + 1023) << 52;
    sc__v8 v = p * (sc__v8)bits;
    return (sc__v8)((sc__v8i)v & (sc__v8i)(x >= -708.0));
}

/* exp(-d) for 0 <= d <= 1/4 (and a little below 0, from rounding) by
 * its Taylor series to d^12 (truncation below 4e-18 relative), by
 * Estrin's scheme: no range reduction, half the operations of
 * sc__exp_neg, for pieces that absorb little of the light. */
static inline __attribute__((always_inline)) sc__v8 sc__exp_near(sc__v8 d)
{
    sc__v8 d2 = d * d, d4 = d2 * d2, d8 = d4 * d4;
    sc__v8 p0 = (1.0 - d) + (0.5 - d * (1.0 / 6)) * d2;
    sc__v8 p1 = (1.0 / 24 - d * (1.0 / 120)) + (1.0 / 720 - d * (1.0 / 5040)) * d2;
    sc__v8 p2 = (1.0 / 40320 - d * (1.0 / 362880)) + (1.0 / 3628800 - d * (1.0 / 39916800)) * d2;
    return (p0 + p1 * d4) + (p2 + d4 * (1.0 / 479001600)) * d8;
}

/* c (monomial, degree deg) at the 8 lanes of t; the cubic case's degrees
 * (9 and 10) with constant bounds, unrolled. */
static inline __attribute__((always_inline)) sc__v8 sc__horner_deg(const double *c, int deg,
                                                                    sc__v8 t)
{
    sc__v8 v = t * 0 + c[deg];
    for (int k = deg - 1; k >= 0; k--)
        v = v * t + c[k];
    return v;
}

static inline __attribute__((always_inline)) sc__v8 sc__horner8(const double *c, int deg, sc__v8 t)
{
    if (deg == 9 || deg == 10) {
        sc__v8 t2 = t * t, t4 = t2 * t2, t8 = t4 * t4;
        return deg == 9 ? SC__ESTRIN9(c, t, t2, t4, t8) : SC__ESTRIN10(c, t, t2, t4, t8);
    }
    return sc__horner_deg(c, deg, t);
}

/* The sums of a's lanes and of b's, both at once (three shuffles and
 * adds, not three each), each as ((0 + 4) + (2 + 6)) + ((1 + 5) + (3 + 7)). */
static inline __attribute__((always_inline)) void sc__hsum8x2(sc__v8 a, sc__v8 b, double *sa,
                                                              double *sb)
{
    sc__v8 t = __builtin_shufflevector(a, b, 0, 1, 2, 3, 8, 9, 10, 11) +
               __builtin_shufflevector(a, b, 4, 5, 6, 7, 12, 13, 14, 15);
    sc__v8 u = t + __builtin_shufflevector(t, t, 2, 3, 0, 1, 6, 7, 4, 5);
    sc__v8 v = u + __builtin_shufflevector(u, u, 1, 0, 3, 2, 5, 4, 7, 6);
    *sa = v[0];
    *sb = v[4];
}

/* The emission density at 8 nodes t (w: sigma q exp(-sigma tau) h, the
 * absorbed light's; f: what the channels integrate). */
static inline __attribute__((always_inline)) void sc__emit8(const sc__emit *e, int nc, sc__v8 t,
                                                            sc__v8 f[3])
{
    const double sigma = e->sigma, h = e->h;
    sc__v8 q = sc__horner8(e->Q, e->deg, t), A = sc__horner8(e->A, e->deg + 1, t);
    sc__v8 x = e->near ? e->Ta * sc__exp_near((A * h - e->rel) * sigma)
                       : sc__exp_neg((A * h + e->base) * -sigma);
    /* q <= 0 only at a piece's end, rounded past its root */
    sc__v8 w = (sc__v8)((sc__v8i)(q * x * (sigma * h)) & (sc__v8i)(q > 0));
    if (nc == 1) {
        f[0] = (q - e->qm) * w * e->scale;
        return;
    }
    for (int c = 0; c < 3; c++)
        f[c] = sc__horner8(e->CQ[c], e->cdeg[c], t) * w;
}

/* A Kronrod rule in V vectors of lanes (X, WK, WG: nodes, weights,
 * embedded Gauss weights, 8 V each) on [a, b] for nc channels (constant
 * where inlined, so the sums stay in registers): K into res, the largest
 * |K - G| over the channels returned. */
static inline __attribute__((always_inline)) double
sc__kronrod_nc(const sc__emit *e, int nc, double a, double b, int V, const double *X,
               const double *WK, const double *WG_, double res[3])
{
    double mid = 0.5 * (a + b), half = 0.5 * (b - a);
    sc__v8 k[3] = {{0}, {0}, {0}}, g[3] = {{0}, {0}, {0}};
    for (int v = 0; v < V; v++) {
        sc__v8 x, wk, wg, f[3];
        memcpy(&x, X + 8 * v, sizeof x);
        memcpy(&wk, WK + 8 * v, sizeof wk);
        memcpy(&wg, WG_ + 8 * v, sizeof wg);
        sc__emit8(e, nc, x * half + mid, f);
        for (int c = 0; c < nc; c++) {
            k[c] += wk * f[c];
            g[c] += wg * f[c];
        }
    }
    double err = 0;
    for (int c = 0; c < nc; c++) {
        double kc, gc;
        sc__hsum8x2(k[c], g[c], &kc, &gc);
        res[c] = half * kc;
        double d = fabs(half * (kc - gc));
        err = d > err ? d : err;
    }
    return err;
}

static double sc__kronrod(const sc__emit *e, double a, double b, int V, const double *X,
                          const double *WK, const double *WG_, double res[3])
{
    if (e->nc == 1)
        return V == 1 ? sc__kronrod_nc(e, 1, a, b, 1, X, WK, WG_, res)
                      : sc__kronrod_nc(e, 1, a, b, 2, X, WK, WG_, res);
    return sc__kronrod_nc(e, 3, a, b, V, X, WK, WG_, res);
}

/* Whether a rule's result r with estimate est on [a, b] stands: within
 * tol, or at what rounding lets an estimate show (bisection cannot improve
 * it), or the depth, the budget or the interval's width is spent. */
static inline int sc__settled(const sc__emit *e, const double r[3], double est, double tol,
                              int depth, int64_t budget, double a, double b)
{
    double mag = e->nc == 1 ? fabs(r[0]) : sc__max(fabs(r[0]), sc__max(fabs(r[1]), fabs(r[2])));
    return est <= tol || est <= 64 * DBL_EPSILON * mag || depth >= SC__MAX_DEPTH || budget <= 0 ||
           !(b - a > 1e-15);
}

/* Adaptive: [a, b] to within tol (absolute); adds into sum and *err,
 * counting rules applied against *budget.  A piece gets K7 first; where
 * its estimate (against G3, loose) is over, K15 on the whole piece, and
 * only where that is over too, halves with K15. */
static void sc__adapt(const sc__emit *e, double a, double b, double tol, int depth,
                      int64_t *budget, double sum[3], double *err)
{
    double r[3], est;
    if (depth == 0) {
        est = sc__kronrod(e, a, b, 1, K7X, K7W, K7G, r);
        (*budget)--;
        if (!sc__settled(e, r, est, tol, depth, *budget, a, b)) {
            est = sc__kronrod(e, a, b, 2, K15X, K15W, K15G, r);
            (*budget)--;
        }
    } else {
        est = sc__kronrod(e, a, b, 2, K15X, K15W, K15G, r);
        (*budget)--;
    }
    if (sc__settled(e, r, est, tol, depth, *budget, a, b)) {
        for (int c = 0; c < e->nc; c++)
            sum[c] += r[c];
        *err += est;
        return;
    }
    double m = 0.5 * (a + b);
    sc__adapt(e, a, m, 0.5 * tol, depth + 1, budget, sum, err);
    sc__adapt(e, m, b, 0.5 * tol, depth + 1, budget, sum, err);
}

/* sc__seg_poly in this copy's instruction set: the cubic case in vectors
 * where AVX2 makes them one register, else with constant orders. */
static int sc__color_seg_poly(const double *P, ptrdiff_t si, ptrdiff_t sj, const int o[3],
                              const double f0[3], const double L[3], double Q[SC_MAX_DEGREE + 1])
{
#if defined(__GNUC__) && defined(__AVX512F__)
    if (o[0] == 4 && o[1] == 4 && o[2] == 4)
        return sc__seg_poly_444w(P, si, sj, f0, L, Q);
#elif defined(__GNUC__) && defined(__AVX2__)
    if (o[0] == 4 && o[1] == 4 && o[2] == 4)
        return sc__seg_poly_444v(P, si, sj, f0, L, Q);
#endif
    if (o[0] == 4 && o[1] == 4 && o[2] == 4)
        return sc__seg_poly_orders(P, si, sj, 4, 4, 4, f0, L, Q);
    return sc__seg_poly_orders(P, si, sj, o[0], o[1], o[2], f0, L, Q);
}

/* What a segment's integration needs of its cell, the same for every
 * ray through it (a tile's sweep makes it once a cell): the bounds of q
 * (the convex hull's), whether a control value of the map lies strictly
 * inside them (a kink may be crossed), else whether the map is one colour
 * over them (and which), the largest colour it can emit, and the blocks
 * of q and of a colour volume's channels. */
typedef struct sc__color_cellinfo {
    int cell[3];
    double qhi, qlo;
    int inner, flat;
    double flat_c[3], cm;
    const double *P, *Pc[3];
    ptrdiff_t si, sj, pi[3], pj[3];
    double local[64], lc[3][64]; /* padded blocks */
} sc__color_cellinfo;

/* c for cell; 0 if q <= 0 in the whole cell (nothing to integrate). */
static inline int sc__color_cell_make(const sc__color_field *job, const int cell[3],
                                      sc__color_cellinfo *c)
{
    const sc_volume *vol = job->vol;
    const sc_color_opts *o = &job->o;
    size_t ci = sc__color_cell(job, cell);
    c->qhi = job->qmax[ci];
    c->qlo = -(double)job->qneg[ci];
    if (c->qhi <= 0)
        return 0;
    memcpy(c->cell, cell, sizeof c->cell);
    /* every coefficient of a block with qlo == qhi is qhi (a padded block
     * would have a 0 among them): q is that constant, the basis summing
     * to 1, and its block is not read */
    c->P = c->qlo == c->qhi ? NULL : sc__block(vol, cell, c->local, &c->si, &c->sj);
    const sc_transfer *tf = o->transfer;
    /* a colour that is one constant over q's range in the cell (past the
     * map's ends, or between equal points) emits c (T_a - T_b) exactly */
    c->flat = 0;
    c->inner = tf && sc__tf_after(tf, c->qhi, 0) > sc__tf_after(tf, c->qlo, 1);
    c->flat_c[0] = c->flat_c[1] = c->flat_c[2] = 0;
    if (tf && !c->inner) {
        /* no control value strictly inside (qlo, qhi): no kink either */
        double c1[3];
        sc_transfer_eval(tf, c->qlo, c->flat_c);
        sc_transfer_eval(tf, c->qhi, c1);
        c->flat = c->flat_c[0] == c1[0] && c->flat_c[1] == c1[1] && c->flat_c[2] == c1[2];
    }
    c->cm = job->cmax;
    if (!tf) {
        c->cm = 0;
        for (int k = 0; k < 3; k++) {
            c->Pc[k] = sc__block(o->color[k], cell, c->lc[k], &c->pi[k], &c->pj[k]);
            double m = job->cabs[k][ci]; /* the convex hull bounds each channel */
            c->cm = m > c->cm ? m : c->cm;
        }
    }
    return 1;
}

/* A piece of a ray on which q is the polynomial Q (degree deg, in t in
 * [0, 1] over its length h), with qlo <= q: its positive pieces absorbed
 * exactly and their emission added into I, the estimate into *err; *tau
 * and *T (= exp(-sigma tau)) carried along the ray.  inner: a control
 * value of the map may lie inside q's range (kinks to find); flat: the
 * colour is flat_c over that range; cm the largest colour it can emit; CQ
 * and cdeg the colour volume's channels (no transfer function). */
typedef struct sc__color_piece {
    const double *Q;
    int deg;
    double qlo, h;
    int inner, flat;
    const double *flat_c;
    double cm;
    const double *CQ[3];
    int cdeg[3];
} sc__color_piece;

static inline void sc__color_poly(const sc__color_field *job, const sc__color_piece *pc,
                                  double *tau, double *T, double I[3], double *err,
                                  int64_t *budget)
{
    const sc_color_opts *o = &job->o;
    const double *Q = pc->Q, qlo = pc->qlo, h = pc->h;
    const int deg = pc->deg;
    double A[SC_MAX_DEGREE + 2];
    static const double inv[SC_MAX_DEGREE + 1] = {1.0, 1.0 / 2, 1.0 / 3, 1.0 / 4, 1.0 / 5,
                                                   1.0 / 6, 1.0 / 7, 1.0 / 8, 1.0 / 9, 1.0 / 10};
    A[0] = 0;
    for (int k = 0; k <= deg; k++)
        A[k + 1] = Q[k] * inv[k];
    const sc_transfer *tf = o->transfer;
    const int flat = pc->flat;
    const double *flat_c = pc->flat_c;
    double cuts[SC__MAX_CUTS + 2], B[SC_MAX_DEGREE + 1] = {Q[0]};
    if (qlo < 0 || pc->inner) /* both searches start from q's Bernstein form */
        sc__bernstein(Q, deg, B);
    /* with q >= 0 in the cell the clamped density is q itself: no cuts */
    int nc = qlo >= 0 ? 0 : sc__poly_level_crossings(Q, B, deg, 0, cuts + 1, SC__MAX_CHANGES);
    if (pc->inner)
        nc += sc__kinks(tf, Q, B, deg, cuts + 1 + nc, SC__MAX_CUTS - nc);
    cuts[0] = 0;
    cuts[nc + 1] = 1;
    sc__sort(cuts + 1, nc);
    sc__emit e = {Q, A, deg, 0, h, job->sigma, 0, 0, 0, {NULL, NULL, NULL}, {0, 0, 0}, 3, 0, 0};
    double cm = pc->cm;
    if (!tf)
        for (int k = 0; k < 3; k++) {
            e.cdeg[k] = pc->cdeg[k];
            e.CQ[k] = pc->CQ[k];
        }
    for (int p = 0; p <= nc; p++) {
        double ta = cuts[p], tb = cuts[p + 1];
        double qm = sc__horner_at(Q, deg, 0.5 * (ta + tb)); /* the piece's middle */
        if (!(tb > ta) || (qlo < 0 && !(qm > 0)))
            continue; /* q <= 0: no density */
        e.rel = ta == 0 ? 0 : h * sc__horner_at(A, deg + 1, ta);
        e.base = *tau - e.rel;
        double tau_b = e.base + h * sc__horner_at(A, deg + 1, tb);
        tau_b = tau_b > *tau ? tau_b : *tau;
        double Ta = *T, Tb = exp(-job->sigma * tau_b);
        e.near = job->sigma * (tau_b - *tau) <= 0.25;
        e.Ta = Ta;
        if (flat) {
            for (int c = 0; c < 3; c++)
                I[c] += flat_c[c] * (Ta - Tb);
        } else if (Ta > 0 && cm > 0) {
            /* this piece's part of the tolerance: the light it absorbs (at
             * least T's rounding), times the largest colour it can emit */
            double share = o->tol * sc__max(Ta - Tb, 4 * DBL_EPSILON * Ta) * cm;
            if (tf) {
                /* between kinks c = c(qm) + beta (q - qm): c(qm) (Ta - Tb)
                 * exactly, and beta times one integral of (q - qm) */
                double cq[3];
                const sc__tf_interval *iv;
                sc__transfer_at(job, qm, cq, &iv);
                for (int c = 0; c < 3; c++)
                    I[c] += cq[c] * (Ta - Tb);
                if (iv && iv->bmax > 0 && deg > 0) { /* (q constant: q - qm = 0) */
                    double J[3] = {0, 0, 0}; /* one channel used */
                    e.nc = 1, e.qm = qm, e.scale = iv->bmax;
                    sc__adapt(&e, ta, tb, share, 0, budget, J, err);
                    for (int c = 0; c < 3; c++)
                        I[c] += iv->ratio[c] * J[0];
                }
            } else {
                sc__adapt(&e, ta, tb, share, 0, budget, I, err);
            }
        }
        *tau = tau_b;
        *T = Tb;
    }
}

/* One cell segment of a ray in cell cl (sc__color_cell_make): its positive
 * pieces absorbed exactly and their emission added into I, the estimate
 * into *err; *tau and *T (= exp(-sigma tau)) carried along the ray. */
static void sc__color_segment(const sc__color_field *job, const sc__color_cellinfo *cl,
                              const sc__ray *r, const sc__segment *seg, double *tau, double *T,
                              double I[3], double *err, int64_t *budget)
{
    const sc_volume *vol = job->vol;
    double f0[3], L[3], Q[SC_MAX_DEGREE + 1], CQ[3][SC_MAX_DEGREE + 1];
    double h = seg->s1 - seg->s0;
    for (int a = 0; a < 3; a++) {
        f0[a] = (r->p0[a] - seg->cell[a]) + seg->s0 * r->dp[a];
        L[a] = h * r->dp[a];
    }
    int deg = 0;
    if (!cl->P)
        Q[0] = cl->qhi; /* a constant block */
    else
        deg = sc__color_seg_poly(cl->P, cl->si, cl->sj, vol->o, f0, L, Q);
    sc__color_piece pc = {Q, deg, cl->qlo, h, cl->inner, cl->flat, cl->flat_c, cl->cm,
                          {NULL, NULL, NULL}, {0, 0, 0}};
    if (!job->o.transfer)
        for (int k = 0; k < 3; k++) {
            pc.cdeg[k] = sc__color_seg_poly(cl->Pc[k], cl->pi[k], cl->pj[k], vol->o, f0, L, CQ[k]);
            pc.CQ[k] = CQ[k];
        }
    sc__color_poly(job, &pc, tau, T, I, err, budget);
}

/* Whether a ray may stop with this state: what is left can add at most
 * T (c_max + |B|); stop once that is a hundredth of the tolerance of the
 * light so far. */
static int sc__color_done(const sc__color_field *f, const sc__color_state *st, double T)
{
    double big = sc__max(fabs(st->I[0]), sc__max(fabs(st->I[1]), fabs(st->I[2])));
    return T == 0 || T * f->tail <= 0.01 * f->o.tol * big;
}

#endif
