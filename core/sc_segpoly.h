/* sc_segpoly.h -- q along a segment as its exact polynomial in t, inline
 * so that a kernel source gets its own copy for its instruction set (the
 * colour integrator) and sc__seg_poly (sc_iso.h) the baseline's. */
#ifndef SC_SEGPOLY_H
#define SC_SEGPOLY_H

#include "sc_basis.h"
#include "sc_iso.h"

#include <stddef.h>
#include <string.h>

/* p(t) of a piece c (in the local coordinate f) along f = f0 + L t. */
static inline void sc__compose(const double c[4], int deg, double f0, double L,
                        double out[4])
{
    double r[4] = {c[deg], 0, 0, 0};
    for (int n = deg - 1; n >= 0; n--) {
        /* r = r * (f0 + L t) + c[n] */
        for (int k = deg - n; k >= 1; k--)
            r[k] = r[k] * f0 + r[k - 1] * L;
        r[0] = r[0] * f0 + c[n];
    }
    memcpy(out, r, sizeof r);
}

/* The body of sc__seg_poly for orders ou, ov, ow; inlined with constant
 * orders (the cubic case) the compiler unrolls and vectorises it.  The
 * block is contracted along w, then v, then u: 4 + 7 + 10 coefficients. */
static inline __attribute__((always_inline)) int
sc__seg_poly_orders(const double *P, ptrdiff_t si, ptrdiff_t sj, int ou, int ov, int ow,
                    const double f0[3], const double L[3], double Q[SC_MAX_DEGREE + 1])
{
    double U[SC_MAX_ORDER][4], V[SC_MAX_ORDER][4], Wp[SC_MAX_ORDER][4];
    for (int r = 0; r < ou; r++)
        sc__compose(SC_PIECE[ou - 1][r], ou - 1, f0[0], L[0], U[r]);
    for (int r = 0; r < ov; r++)
        sc__compose(SC_PIECE[ov - 1][r], ov - 1, f0[1], L[1], V[r]);
    for (int r = 0; r < ow; r++)
        sc__compose(SC_PIECE[ow - 1][r], ow - 1, f0[2], L[2], Wp[r]);
    const int du = ou - 1, dv = ov - 1, dw = ow - 1;
    const int deg = du + dv + dw;
    for (int k = 0; k <= SC_MAX_DEGREE; k++)
        Q[k] = 0;
    for (int a = 0; a < ou; a++) {
        double G[7] = {0, 0, 0, 0, 0, 0, 0}; /* degree dv + dw <= 6 */
        for (int b = 0; b < ov; b++) {
            const double *row = P + a * si + b * sj;
            double F[4] = {0, 0, 0, 0};
            for (int c = 0; c < ow; c++)
                for (int m = 0; m <= dw; m++)
                    F[m] += row[c] * Wp[c][m];
            for (int m = 0; m <= dw; m++)
                for (int l = 0; l <= dv; l++)
                    G[m + l] += F[m] * V[b][l];
        }
        for (int m = 0; m <= dv + dw; m++)
            for (int l = 0; l <= du; l++)
                Q[m + l] += G[m] * U[a][l];
    }
    return deg;
}

#if defined(__GNUC__)
/* The cubic case in 4-wide vectors over the powers of t (GCC/Clang vector
 * types: one register with AVX2, for the kernel copies that have it).
 * Each row of the block along w is a cubic F (4 vector FMAs); the
 * products with the v and u pieces are sums of shifted vectors, G_a =
 * sum_l t^l (sum_b V_b[l] F_ab), then Q = sum_l t^l (sum_a U_a[l] G_a),
 * so every multiplication is a vector one and only the shifts are
 * scalar adds. */
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"
typedef double sc__pv4 __attribute__((vector_size(32)));

/* Each cubic piece along x = f + L t as a vector over the powers of t:
 * its Taylor coefficients at f, sum_k A_k f^k (A_k[l] = C(k + l, l)
 * p_{k+l} for the piece's coefficients p, SC_PIECE[3]), times L^l. */
#define SC__TAYLOR(p0, p1, p2, p3) \
    {{p0, p1, p2, p3}, {p1, 2 * (p2), 3 * (p3), 0}, {p2, 3 * (p3), 0, 0}, {p3, 0, 0, 0}}
static const double SC__TAYLOR_444[4][4][4] = {
    SC__TAYLOR(1.0 / 6, -0.5, 0.5, -1.0 / 6), SC__TAYLOR(4.0 / 6, 0, -1, 0.5),
    SC__TAYLOR(1.0 / 6, 0.5, 0.5, -0.5), SC__TAYLOR(0, 0, 0, 1.0 / 6)};

static inline void sc__pieces_444v(double f, double L, void *out)
{
    const sc__pv4 Lp = {1, L, L * L, L * L * L};
    const double f2 = f * f, f3 = f2 * f;
    sc__pv4 r[4];
    for (int c = 0; c < 4; c++) {
        sc__pv4 A[4];
        memcpy(A, SC__TAYLOR_444[c], sizeof A);
        r[c] = (A[0] + A[1] * f + A[2] * f2 + A[3] * f3) * Lp;
    }
    memcpy(out, r, sizeof r);
}

/* Row a of the block: H_l = sum_b V_b[l] F_ab, F_ab = sum_c P_abc W_c
 * (the cubic along w of each row, then its products with the v pieces,
 * power l of t apart). */
/* The u, v and w pieces along the segment (f0 + L t). */
static inline void sc__pieces3_444v(const double f0[3], const double L[3], double U[4][4],
                                    double V[4][4], sc__pv4 Wv[4])
{
    sc__pieces_444v(f0[0], L[0], U);
    sc__pieces_444v(f0[1], L[1], V);
    sc__pieces_444v(f0[2], L[2], Wv);
}

static inline void sc__rows_444v(const double *P, ptrdiff_t si, ptrdiff_t sj, int a,
                                 const double V[4][4], const sc__pv4 Wv[4], sc__pv4 H[4])
{
    for (int l = 0; l < 4; l++)
        H[l] = (sc__pv4){0, 0, 0, 0};
    for (int b = 0; b < 4; b++) {
        const double *row = P + a * si + b * sj;
        sc__pv4 F = row[0] * Wv[0] + row[1] * Wv[1] + row[2] * Wv[2] + row[3] * Wv[3];
        for (int l = 0; l < 4; l++)
            H[l] += V[b][l] * F;
    }
}

static inline int sc__seg_poly_444v(const double *P, ptrdiff_t si, ptrdiff_t sj,
                                    const double f0[3], const double L[3],
                                    double Q[SC_MAX_DEGREE + 1])
{
    double U[4][4], V[4][4];
    sc__pv4 Wv[4];
    sc__pieces3_444v(f0, L, U, V, Wv);
    double G[4][8];
    for (int a = 0; a < 4; a++) {
        sc__pv4 H[4];
        sc__rows_444v(P, si, sj, a, (const double(*)[4])V, Wv, H);
        double h[4][4];
        memcpy(h, H, sizeof h);
        for (int k = 0; k < 8; k++)
            G[a][k] = 0;
        for (int l = 0; l < 4; l++)
            for (int m = 0; m < 4; m++)
                G[a][m + l] += h[l][m];
    }
    double k[4][8];
    for (int l = 0; l < 4; l++) {
        sc__pv4 lo = {0, 0, 0, 0}, hi = {0, 0, 0, 0};
        for (int a = 0; a < 4; a++) {
            sc__pv4 g0, g1;
            memcpy(&g0, G[a], sizeof g0);
            memcpy(&g1, G[a] + 4, sizeof g1);
            lo += U[a][l] * g0;
            hi += U[a][l] * g1;
        }
        memcpy(k[l], &lo, sizeof lo);
        memcpy(k[l] + 4, &hi, sizeof hi);
    }
    for (int j = 0; j <= SC_MAX_DEGREE; j++)
        Q[j] = 0;
    for (int l = 0; l < 4; l++)
        for (int m = 0; m < 7; m++) /* G has degree 6: k[l][7] is 0 */
            Q[m + l] += k[l][m];
    return 9;
}

#if defined(__AVX512F__)
/* The same with AVX-512: each G_a (degree 6) is one 8-wide vector, the
 * products' shifts by l powers are lane shuffles (zeros shifted in), and
 * Q's first 8 powers one vector: no scalar adds of the 4-wide version's
 * partial sums, which were most of its instructions. */
typedef double sc__pv8 __attribute__((vector_size(64)));

static inline int sc__seg_poly_444w(const double *P, ptrdiff_t si, ptrdiff_t sj,
                                    const double f0[3], const double L[3],
                                    double Q[SC_MAX_DEGREE + 1])
{
    double U[4][4], V[4][4];
    sc__pv4 Wv[4];
    sc__pieces3_444v(f0, L, U, V, Wv);
    const sc__pv4 z4 = {0, 0, 0, 0};
    const sc__pv8 z8 = {0, 0, 0, 0, 0, 0, 0, 0};
    sc__pv8 K[4] = {z8, z8, z8, z8}; /* K_l = sum_a U_a[l] G_a */
    for (int a = 0; a < 4; a++) {
        sc__pv4 H[4];
        sc__rows_444v(P, si, sj, a, (const double(*)[4])V, Wv, H);
        /* G_a = sum_l t^l H_l: H_l in powers l .. l + 3 */
        sc__pv8 G = __builtin_shufflevector(H[0], z4, 0, 1, 2, 3, 4, 4, 4, 4) +
                    __builtin_shufflevector(H[1], z4, 4, 0, 1, 2, 3, 4, 4, 4) +
                    __builtin_shufflevector(H[2], z4, 4, 4, 0, 1, 2, 3, 4, 4) +
                    __builtin_shufflevector(H[3], z4, 4, 4, 4, 0, 1, 2, 3, 4);
        for (int l = 0; l < 4; l++)
            K[l] += U[a][l] * G;
    }
    /* Q = sum_l t^l K_l; K_l's powers 0..6 (lane 7 is 0) go to l .. l + 6 */
    sc__pv8 lo = K[0] + __builtin_shufflevector(K[1], z8, 8, 0, 1, 2, 3, 4, 5, 6) +
                 __builtin_shufflevector(K[2], z8, 8, 8, 0, 1, 2, 3, 4, 5) +
                 __builtin_shufflevector(K[3], z8, 8, 8, 8, 0, 1, 2, 3, 4);
    memcpy(Q, &lo, sizeof lo);
    Q[8] = K[2][6] + K[3][5];
    Q[9] = K[3][6]; /* (SC_MAX_DEGREE is 9) */
    return 9;
}
#endif
#pragma GCC diagnostic pop
#endif

#endif
