/* sc_iso.c -- see sc_iso.h. */
#include "sc_iso.h"
#include "sc_segpoly.h"

#include "sc_basis.h"

#include <float.h>
#include <math.h>
#include <string.h>

static double sc__horner(const double *a, int deg, double t)
{
    double v = a[deg];
    for (int n = deg - 1; n >= 0; n--)
        v = v * t + a[n];
    return v;
}

static const double SC_BINOM[SC_MAX_DEGREE + 1][SC_MAX_DEGREE + 1] = {
    {1},
    {1, 1},
    {1, 2, 1},
    {1, 3, 3, 1},
    {1, 4, 6, 4, 1},
    {1, 5, 10, 10, 5, 1},
    {1, 6, 15, 20, 15, 6, 1},
    {1, 7, 21, 35, 35, 21, 7, 1},
    {1, 8, 28, 56, 70, 56, 28, 8, 1},
    {1, 9, 36, 84, 126, 126, 84, 36, 9, 1},
};

typedef struct sc__poly_root {
    const double *mono; /* q - iso, monomial in global t */
    int deg;
} sc__poly_root;

/* Bisection for the boundary between f < 0 at lo and f >= 0 at hi. */
static double sc__bisect(const sc__poly_root *pr, double lo, double hi)
{
    for (int it = 0; it < 200; it++) {
        double mid = 0.5 * (lo + hi);
        if (mid <= lo || mid >= hi)
            break;
        if (sc__horner(pr->mono, pr->deg, mid) >= 0)
            hi = mid;
        else
            lo = mid;
    }
    return hi;
}

/* de Casteljau split of Bernstein coefficients b (degree n) at the
 * midpoint: the coefficients of the left and right halves. */
static void sc__split_half(const double *b, int n, double *left, double *right)
{
    double w[SC_MAX_DEGREE + 1];
    memcpy(w, b, sizeof(double) * (n + 1));
    for (int r = 0; r <= n; r++) {
        left[r] = w[0];
        right[n - r] = w[n - r];
        for (int k = 0; k < n - r; k++)
            w[k] = 0.5 * (w[k] + w[k + 1]);
    }
}

/* b: Bernstein coefficients of f on [t0, t1].  First root, or 0. */
static int sc__first_root(const sc__poly_root *pr, const double *b, double t0,
                          double t1, int depth, double *out)
{
    int n = pr->deg;
    if (b[0] >= 0) {
        *out = t0;
        return 1;
    }
    int changes = 0, pos = 0;
    for (int k = 1; k <= n; k++) {
        int p = b[k] >= 0;
        pos |= p;
        if (p != (b[k - 1] >= 0))
            changes++;
    }
    if (!pos)
        return 0; /* every coefficient negative: f < 0 on [t0, t1] */
    if (changes == 1) {
        *out = sc__bisect(pr, t0, t1);
        return 1;
    }
    if (depth >= 52 || !(t1 - t0 > 1e-15)) {
        /* An unresolved tangency: decide by the value at the end. */
        if (sc__horner(pr->mono, n, t1) >= 0) {
            *out = t1;
            return 1;
        }
        return 0;
    }
    double left[SC_MAX_DEGREE + 1], right[SC_MAX_DEGREE + 1];
    sc__split_half(b, n, left, right);
    double tm = 0.5 * (t0 + t1);
    if (sc__first_root(pr, left, t0, tm, depth + 1, out))
        return 1;
    return sc__first_root(pr, right, tm, t1, depth + 1, out);
}

int sc__seg_poly(const double *P, ptrdiff_t si, ptrdiff_t sj, const int o[3],
                 const double f0[3], const double L[3], double Q[SC_MAX_DEGREE + 1])
{
    if (o[0] == 4 && o[1] == 4 && o[2] == 4)
        return sc__seg_poly_orders(P, si, sj, 4, 4, 4, f0, L, Q);
    return sc__seg_poly_orders(P, si, sj, o[0], o[1], o[2], f0, L, Q);
}

/* Monomial to Bernstein coefficients on [0, 1]. */
static void sc__to_bernstein(const double *Q, int deg, double *B)
{
    for (int k = 0; k <= deg; k++) {
        double s = 0;
        for (int j = 0; j <= k; j++)
            s += SC_BINOM[k][j] / SC_BINOM[deg][j] * Q[j];
        B[k] = s;
    }
}

int sc__seg_first_hit(const double *P, ptrdiff_t si, ptrdiff_t sj,
                      const int o[3], const double f0[3], const double L[3],
                      double iso, double sign, double *t)
{
    double Q[SC_MAX_DEGREE + 1];
    int deg = sc__seg_poly(P, si, sj, o, f0, L, Q);
    /* sign (q - iso) >= 0 is the crossing; partition of unity lets the
     * iso shift go into the constant term. */
    for (int k = 0; k <= deg; k++)
        Q[k] *= sign;
    Q[0] -= sign * iso;
    double B[SC_MAX_DEGREE + 1];
    sc__to_bernstein(Q, deg, B);
    sc__poly_root pr = {Q, deg};
    return sc__first_root(&pr, B, 0.0, 1.0, 0, t);
}

/* The root in [lo, hi] of the derivative dq (monomial, degree deg),
 * positive at lo and negative at hi: the one interior maximum there.
 * Newton's method on dq, kept inside the bracket (a step that would leave
 * it, or not halve it, bisects instead), to 1e-13 in t: q is flat there,
 * so its value is then exact to rounding. */
static double sc__max_point(const double *dq, int deg, double lo, double hi)
{
    double ddq[SC_MAX_DEGREE];
    for (int k = 1; k <= deg; k++)
        ddq[k - 1] = k * dq[k];
    double x = 0.5 * (lo + hi), width = hi - lo;
    for (int it = 0; it < 100 && hi - lo > 1e-13; it++) {
        double f = sc__horner(dq, deg, x);
        if (f > 0)
            lo = x;
        else if (f < 0)
            hi = x;
        else
            return x;
        double fp = deg > 0 ? sc__horner(ddq, deg - 1, x) : 0;
        double nx = fp < 0 ? x - f / fp : 0.5 * (lo + hi);
        if (!(nx > lo && nx < hi) || fabs(nx - x) > 0.5 * width)
            nx = 0.5 * (lo + hi);
        width = fabs(nx - x);
        if (width < 1e-15)
            return nx;
        x = nx;
    }
    return x;
}

typedef struct sc__max_search {
    const double *q;  /* monomial, global t */
    double dq[SC_MAX_DEGREE];
    int deg;
    double best, tbest;
    int improved;
} sc__max_search;


static void sc__take(sc__max_search *m, double v, double t)
{
    if (v > m->best) {
        m->best = v;
        m->tbest = t;
        m->improved = 1;
    }
}

/* Branch and bound on Bernstein coefficients b of q on [t0, t1]: the
 * largest coefficient bounds q there (convex hull); the end values are
 * attained; the differences b[k+1] - b[k] are the derivative's Bernstein
 * coefficients (scaled), so one sign change + to - isolates the single
 * interior maximum, refined by bisection on q'.  Ends are read from the
 * monomial so that the value is q's own at that t. */
static void sc__max_rec(sc__max_search *m, const double *b, double t0, double t1, int depth)
{
    int n = m->deg;
    double ub = b[0];
    for (int k = 1; k <= n; k++)
        ub = b[k] > ub ? b[k] : ub;
    if (ub <= m->best)
        return; /* nothing here beats what we have */
    int changes = 0, prev = 0, first_pos = 0;
    for (int k = 0; k < n; k++) {
        double d = b[k + 1] - b[k];
        int sg = d > 0 ? 1 : d < 0 ? -1 : 0;
        if (!sg)
            continue;
        if (!prev)
            first_pos = sg > 0;
        else if (sg != prev)
            changes++;
        prev = sg;
    }
    if (changes == 0)
        return; /* monotone: the maximum is at an end, already taken */
    if (changes == 1 && first_pos) {
        double t = sc__max_point(m->dq, n - 1, t0, t1);
        sc__take(m, sc__horner(m->q, n, t), t);
        return;
    }
    if (depth >= 60 || !(t1 - t0 > 1e-15))
        return; /* a flat top resolved to rounding: the ends stand */
    double left[SC_MAX_DEGREE + 1], right[SC_MAX_DEGREE + 1];
    sc__split_half(b, n, left, right);
    double tm = 0.5 * (t0 + t1);
    sc__take(m, sc__horner(m->q, n, tm), tm);
    sc__max_rec(m, left, t0, tm, depth + 1);
    sc__max_rec(m, right, tm, t1, depth + 1);
}

int sc__seg_max(const double *P, ptrdiff_t si, ptrdiff_t sj, const int o[3],
                const double f0[3], const double L[3], double sign, double *best, double *t)
{
    double Q[SC_MAX_DEGREE + 1], B[SC_MAX_DEGREE + 1];
    int deg = sc__seg_poly(P, si, sj, o, f0, L, Q);
    for (int k = 0; k <= deg; k++)
        Q[k] *= sign;
    sc__max_search m;
    m.q = Q;
    m.deg = deg;
    m.best = *best;
    m.tbest = INFINITY;
    m.improved = 0;
    for (int k = 1; k <= deg; k++)
        m.dq[k - 1] = k * Q[k];
    sc__take(&m, Q[0], 0.0);
    if (deg > 0) {
        sc__take(&m, sc__horner(Q, deg, 1.0), 1.0);
        sc__to_bernstein(Q, deg, B);
        sc__max_rec(&m, B, 0.0, 1.0, 0);
    }
    if (!m.improved)
        return 0;
    *best = m.best;
    *t = m.tbest;
    return 1;
}

void sc__block_eval(const double *P, ptrdiff_t si, ptrdiff_t sj,
                    const int o[3], const double f[3], double *q,
                    double grad[3])
{
    double bu[4], bv[4], bw[4], du[4], dv[4], dw[4];
    sc__basis_eval(o[0], f[0], bu);
    sc__basis_eval(o[1], f[1], bv);
    sc__basis_eval(o[2], f[2], bw);
    sc__basis_deriv(o[0], f[0], du);
    sc__basis_deriv(o[1], f[1], dv);
    sc__basis_deriv(o[2], f[2], dw);
    double v = 0, gu = 0, gv = 0, gw = 0;
    for (int a = 0; a < o[0]; a++)
        for (int b = 0; b < o[1]; b++) {
            const double *row = P + a * si + b * sj;
            double r0 = 0, r1 = 0;
            for (int c = 0; c < o[2]; c++) {
                r0 += row[c] * bw[c];
                r1 += row[c] * dw[c];
            }
            v += bu[a] * bv[b] * r0;
            gu += du[a] * bv[b] * r0;
            gv += bu[a] * dv[b] * r0;
            gw += bu[a] * bv[b] * r1;
        }
    *q = v;
    if (grad) {
        grad[0] = gu;
        grad[1] = gv;
        grad[2] = gw;
    }
}

double sc__poly_eval(const double *Q, int deg, double t) { return sc__horner(Q, deg, t); }

typedef struct sc__sign_search {
    const double *Q;
    int deg, max, n;
    double *t;
} sc__sign_search;

/* The point between q > 0 at one end and q <= 0 at the other (pos_lo
 * says which is at lo): Newton's method from x (inside the bracket) kept
 * inside it (Numerical Recipes' rtsafe), bisecting where a step would
 * leave it or not halve the step before; the bracket is kept by the sign
 * test.  It
 * stops at 1e-14 in t, or where |q| is within q's rounding (4 eps of
 * sum |Q_k| t^k), where the sign says nothing more: at a tangency or a
 * multiple root (q flat at a map's end value) that is soon, where
 * bisection would go on for 50 steps.  A cut anywhere in that band moves
 * a piece's integral by far less than rounding. */
#define SC__PAIRS4(c, x, x2) (((c)[0] + (c)[1] * (x)) + ((c)[2] + (c)[3] * (x)) * (x2))

/* q, q' and the bound sum |Q_k| |x|^k at x: for the cubic case's degree
 * 9 by Estrin's scheme on Q, its derivative's coefficients D and |Q| A
 * (three chains of 4 multiply-adds: each Newton step waits on them),
 * else by Horner's. */
static void sc__eval_newton(const double *Q, const double *D, const double *A, int deg, double x,
                            double *f, double *df, double *ab)
{
    double ax = fabs(x);
    if (deg == 9) {
        double x2 = x * x, x4 = x2 * x2, x8 = x4 * x4;
        *f = SC__PAIRS4(Q, x, x2) + SC__PAIRS4(Q + 4, x, x2) * x4 + (Q[8] + Q[9] * x) * x8;
        *df = SC__PAIRS4(D, x, x2) + SC__PAIRS4(D + 4, x, x2) * x4 + D[8] * x8;
        *ab = SC__PAIRS4(A, ax, x2) + SC__PAIRS4(A + 4, ax, x2) * x4 + (A[8] + A[9] * ax) * x8;
        return;
    }
    double v = Q[deg], d = 0, b = A[deg];
    for (int n = deg - 1; n >= 0; n--) {
        d = d * x + v;
        v = v * x + Q[n];
        b = b * ax + A[n];
    }
    *f = v, *df = d, *ab = b;
}

static double sc__bisect_pos(const double *Q, int deg, double lo, double hi, int pos_lo,
                             double x)
{
    double dx_old = hi - lo, dx = dx_old;
    double D[SC_MAX_DEGREE + 1], A[SC_MAX_DEGREE + 1];
    for (int k = 0; k <= deg; k++) {
        D[k] = k < deg ? (k + 1) * Q[k + 1] : 0;
        A[k] = fabs(Q[k]);
    }
    for (int it = 0; it < 100; it++) {
        double f, df, ab;
        sc__eval_newton(Q, D, A, deg, x, &f, &df, &ab);
        if (fabs(f) <= 4 * DBL_EPSILON * ab)
            return x;
        if ((f > 0) == pos_lo)
            lo = x;
        else
            hi = x;
        double nx = df != 0 ? x - f / df : x;
        if (!(nx > lo && nx < hi) || fabs(2 * f) > fabs(dx_old * df)) {
            dx_old = dx; /* out of the bracket, or too slow: bisect */
            dx = 0.5 * (hi - lo);
            nx = lo + dx;
        } else {
            dx_old = dx;
            dx = nx - x;
        }
        if (fabs(dx) < 1e-14 || hi - lo < 1e-14 || nx == x)
            return nx;
        x = nx;
    }
    return x;
}

/* b: Bernstein coefficients of Q on [t0, t1]; appends the points where
 * q > 0 begins or ends. */
static void sc__sign_rec(sc__sign_search *x, const double *b, double t0, double t1, int depth)
{
    int n = x->deg, changes = 0, at = 0;
    for (int k = 1; k <= n; k++)
        if ((b[k] > 0) != (b[k - 1] > 0))
            changes++, at = k;
    if (!changes || x->n >= x->max)
        return; /* all > 0 or all <= 0 (convex hull): no change inside */
    int p0 = sc__horner(x->Q, n, t0) > 0, p1 = sc__horner(x->Q, n, t1) > 0;
    if (changes == 1 && p0 != p1) {
        /* Newton from where the control polygon crosses 0: for the
         * nearly linear q of one cell, close to the root already (the
         * midpoint costs two or three more steps) */
        double u = (at - 1 + b[at - 1] / (b[at - 1] - b[at])) / n;
        double x0 = t0 + u * (t1 - t0);
        if (!(x0 > t0 && x0 < t1))
            x0 = 0.5 * (t0 + t1);
        x->t[x->n++] = sc__bisect_pos(x->Q, n, t0, t1, p0, x0);
        return;
    }
    if (depth >= 52 || !(t1 - t0 > 1e-15)) { /* resolved to rounding */
        if (p0 != p1)
            x->t[x->n++] = 0.5 * (t0 + t1);
        return;
    }
    double left[SC_MAX_DEGREE + 1], right[SC_MAX_DEGREE + 1];
    sc__split_half(b, n, left, right);
    double tm = 0.5 * (t0 + t1);
    sc__sign_rec(x, left, t0, tm, depth + 1);
    sc__sign_rec(x, right, tm, t1, depth + 1);
}

int sc__poly_sign_changes(const double *Q, int deg, double *t, int max)
{
    if (deg == 0)
        return 0;
    double B[SC_MAX_DEGREE + 1];
    sc__to_bernstein(Q, deg, B);
    sc__sign_search x = {Q, deg, max, 0, t};
    sc__sign_rec(&x, B, 0.0, 1.0, 0);
    return x.n;
}

void sc__poly_bernstein(const double *Q, int deg, double *B) { sc__to_bernstein(Q, deg, B); }

int sc__poly_level_crossings(const double *Q, const double *B, int deg, double level, double *t,
                             int max)
{
    if (deg == 0)
        return 0;
    /* Q - level: by the partition of unity, the Bernstein coefficients
     * shift by level too */
    double R[SC_MAX_DEGREE + 1], S[SC_MAX_DEGREE + 1];
    int above = 0, below = 0;
    for (int k = 0; k <= deg; k++) {
        S[k] = B[k] - level;
        above |= S[k] > 0;
        below |= S[k] <= 0;
    }
    if (!above || !below)
        return 0; /* all on one side (convex hull): no crossing */
    memcpy(R, Q, (deg + 1) * sizeof *R);
    R[0] -= level;
    sc__sign_search x = {R, deg, max, 0, t};
    sc__sign_rec(&x, S, 0.0, 1.0, 0);
    return x.n;
}
