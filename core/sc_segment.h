/* sc_segment.h -- exact integration over one cell segment.
 *
 * Along a segment inside one knot cell every basis function is a
 * polynomial of degree o-1 in s, so B_i B_j B_k has degree at most
 * (ou-1)+(ov-1)+(ow-1) and Gauss-Legendre with ceil((deg+1)/2) nodes
 * integrates it exactly (up to rounding).  The kernels evaluate all nodes
 * at once, one node per vector lane (SC_LANES, padded with zero weights),
 * so that a compiler vectorises them; they are inline so that the cubic
 * case is specialised with constant orders.
 *
 * A block is the o_u x o_v x o_w set of coefficients that are non-zero in
 * a cell: coefficient (a, b, c) of the block is P + a*si + b*sj + c. */
#ifndef SC_SEGMENT_H
#define SC_SEGMENT_H

#include "sc_basis.h"
#include "sc_internal.h"
#include "sc_traverse.h"

#include <stddef.h>

/* Block of a cell: a pointer into the coefficients, or (at the edge of a
 * full domain, where some coefficients do not exist) a copy in local[]
 * with zeros in their place.  Strides are returned in *si, *sj. */
static inline const double *sc__block(const sc_volume *vol, const int cell[3],
                                      double local[64], ptrdiff_t *si,
                                      ptrdiff_t *sj)
{
    int i0 = cell[0] - vol->o[0] + 1, j0 = cell[1] - vol->o[1] + 1,
        k0 = cell[2] - vol->o[2] + 1;
    const int *n = vol->n, *o = vol->o;
    if (vol->blocks_inside || (i0 >= 0 && j0 >= 0 && k0 >= 0 && i0 + o[0] <= n[0] &&
        j0 + o[1] <= n[1] && k0 + o[2] <= n[2])) {
        *sj = n[2];
        *si = (ptrdiff_t)n[1] * n[2];
        return vol->coeffs + ((ptrdiff_t)i0 * n[1] + j0) * n[2] + k0;
    }
    for (int a = 0; a < o[0]; a++)
        for (int b = 0; b < o[1]; b++)
            for (int c = 0; c < o[2]; c++) {
                int i = i0 + a, j = j0 + b, k = k0 + c;
                int in = i >= 0 && j >= 0 && k >= 0 && i < n[0] && j < n[1] &&
                         k < n[2];
                local[a * 16 + b * 4 + c] =
                    in ? vol->coeffs[((ptrdiff_t)i * n[1] + j) * n[2] + k] : 0.0;
            }
    *si = 16;
    *sj = 4;
    return local;
}

/* Basis values at the G Gauss nodes of a segment: local coordinate
 * fm + hd * x_g for node x_g in [-1, 1]. */
static inline void sc__seg_basis(int o, int G, double fm, double hd,
                                 double b[SC_MAX_ORDER][SC_LANES])
{
    const double *X = SC_GAUSS_X[G];
    for (int r = 0; r < o; r++) {
        const double *c = SC_PIECE[o - 1][r];
        for (int g = 0; g < SC_LANES; g++) {
            double t = fm + hd * X[g];
            b[r][g] = ((c[3] * t + c[2]) * t + c[1]) * t + c[0];
        }
    }
}

/* Local coordinates of a segment: midpoint fm (relative to the cell) and
 * half-length hd per axis, in parametric units; *half in world s. */
static inline void sc__seg_local(const sc__ray *r, const sc__segment *seg,
                                 double fm[3], double hd[3], double *half)
{
    double mid = 0.5 * (seg->s0 + seg->s1);
    *half = 0.5 * (seg->s1 - seg->s0);
    for (int a = 0; a < 3; a++) {
        fm[a] = (r->p0[a] - seg->cell[a]) + mid * r->dp[a];
        hd[a] = *half * r->dp[a];
    }
}

/* Integral of q over the segment. */
static inline double sc__seg_tau(const double *P, ptrdiff_t si, ptrdiff_t sj,
                                 int ou, int ov, int ow, int G,
                                 const double fm[3], const double hd[3],
                                 double half)
{
    double bu[SC_MAX_ORDER][SC_LANES], bv[SC_MAX_ORDER][SC_LANES],
        bw[SC_MAX_ORDER][SC_LANES];
    sc__seg_basis(ou, G, fm[0], hd[0], bu);
    sc__seg_basis(ov, G, fm[1], hd[1], bv);
    sc__seg_basis(ow, G, fm[2], hd[2], bw);
    double acc[SC_LANES] = {0};
    for (int a = 0; a < ou; a++) {
        for (int b = 0; b < ov; b++) {
            const double *row = P + a * si + b * sj;
            double t[SC_LANES] = {0};
            for (int c = 0; c < ow; c++)
                for (int g = 0; g < SC_LANES; g++)
                    t[g] += row[c] * bw[c][g];
            for (int g = 0; g < SC_LANES; g++)
                acc[g] += bu[a][g] * bv[b][g] * t[g];
        }
    }
    const double *W = SC_GAUSS_W[G];
    double sum = 0;
    for (int g = 0; g < SC_LANES; g++)
        sum += W[g] * acc[g];
    return half * sum;
}

/* The cubic case of sc__seg_tau.  With AVX2+FMA it is arranged by hand
 * for 4-wide vectors: lanes run over the 4 coefficients of a block row
 * (k), the 5 Gauss nodes are unrolled into 5 accumulators, and the u/v
 * basis products (Gauss weights folded in) are formed once per segment:
 * about 190 vector operations a segment instead of 260.  Elsewhere it is
 * the generic kernel with constant orders.  Same value up to rounding. */
#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
static inline double sc__seg_tau444(const double *P, ptrdiff_t si, ptrdiff_t sj,
                                    const double fm[3], const double hd[3],
                                    double half)
{
    const double *X = SC_GAUSS_X[5], *W = SC_GAUSS_W[5];
    const double (*C)[4] = SC_PIECE[3];
    /* u and v basis, lanes over nodes 0..3 plus node 4 as a scalar. */
    double bu4[4], bv4[4];
    __m256d bu[4], bv[4];
    {
        __m256d xg = _mm256_loadu_pd(X), wg = _mm256_loadu_pd(W);
        __m256d tu = _mm256_fmadd_pd(_mm256_set1_pd(hd[0]), xg, _mm256_set1_pd(fm[0]));
        __m256d tv = _mm256_fmadd_pd(_mm256_set1_pd(hd[1]), xg, _mm256_set1_pd(fm[1]));
        double su = fm[0] + hd[0] * X[4], sv = fm[1] + hd[1] * X[4];
        for (int r = 0; r < 4; r++) {
            __m256d c3 = _mm256_set1_pd(C[r][3]), c2 = _mm256_set1_pd(C[r][2]),
                    c1 = _mm256_set1_pd(C[r][1]), c0 = _mm256_set1_pd(C[r][0]);
            __m256d u = _mm256_fmadd_pd(_mm256_fmadd_pd(_mm256_fmadd_pd(c3, tu, c2), tu, c1), tu, c0);
            bu[r] = _mm256_mul_pd(u, wg);
            bv[r] = _mm256_fmadd_pd(_mm256_fmadd_pd(_mm256_fmadd_pd(c3, tv, c2), tv, c1), tv, c0);
            bu4[r] = (((C[r][3] * su + C[r][2]) * su + C[r][1]) * su + C[r][0]) * W[4];
            bv4[r] = ((C[r][3] * sv + C[r][2]) * sv + C[r][1]) * sv + C[r][0];
        }
    }
    double uv[16][8];
    for (int a = 0; a < 4; a++)
        for (int b = 0; b < 4; b++) {
            _mm256_storeu_pd(uv[a * 4 + b], _mm256_mul_pd(bu[a], bv[b]));
            uv[a * 4 + b][4] = bu4[a] * bv4[b];
        }
    __m256d acc0 = _mm256_setzero_pd(), acc1 = acc0, acc2 = acc0, acc3 = acc0, acc4 = acc0;
    for (int a = 0; a < 4; a++)
        for (int b = 0; b < 4; b++) {
            const double *w = uv[a * 4 + b];
            __m256d row = _mm256_loadu_pd(P + a * si + b * sj);
            acc0 = _mm256_fmadd_pd(_mm256_broadcast_sd(w + 0), row, acc0);
            acc1 = _mm256_fmadd_pd(_mm256_broadcast_sd(w + 1), row, acc1);
            acc2 = _mm256_fmadd_pd(_mm256_broadcast_sd(w + 2), row, acc2);
            acc3 = _mm256_fmadd_pd(_mm256_broadcast_sd(w + 3), row, acc3);
            acc4 = _mm256_fmadd_pd(_mm256_broadcast_sd(w + 4), row, acc4);
        }
    /* w basis with lanes over the 4 pieces. */
    const __m256d c3 = _mm256_set_pd(C[3][3], C[2][3], C[1][3], C[0][3]);
    const __m256d c2 = _mm256_set_pd(C[3][2], C[2][2], C[1][2], C[0][2]);
    const __m256d c1 = _mm256_set_pd(C[3][1], C[2][1], C[1][1], C[0][1]);
    const __m256d c0 = _mm256_set_pd(C[3][0], C[2][0], C[1][0], C[0][0]);
    __m256d accs[5] = {acc0, acc1, acc2, acc3, acc4};
    __m256d tot = _mm256_setzero_pd();
    for (int g = 0; g < 5; g++) {
        __m256d t = _mm256_set1_pd(fm[2] + hd[2] * X[g]);
        __m256d bw = _mm256_fmadd_pd(_mm256_fmadd_pd(_mm256_fmadd_pd(c3, t, c2), t, c1), t, c0);
        tot = _mm256_fmadd_pd(accs[g], bw, tot);
    }
    __m128d lo = _mm256_castpd256_pd128(tot), hi = _mm256_extractf128_pd(tot, 1);
    lo = _mm_add_pd(lo, hi);
    return half * (_mm_cvtsd_f64(lo) + _mm_cvtsd_f64(_mm_unpackhi_pd(lo, lo)));
}
#else
static inline double sc__seg_tau444(const double *P, ptrdiff_t si, ptrdiff_t sj,
                                    const double fm[3], const double hd[3],
                                    double half)
{
    return sc__seg_tau(P, si, sj, 4, 4, 4, 5, fm, hd, half);
}
#endif

/* The weights of the block's coefficients on the segment:
 * out[(a*ov + b)*ow + c]. */
static inline void sc__seg_weights(int ou, int ov, int ow, int G,
                                   const double fm[3], const double hd[3],
                                   double half, double *out)
{
    double bu[SC_MAX_ORDER][SC_LANES], bv[SC_MAX_ORDER][SC_LANES],
        bw[SC_MAX_ORDER][SC_LANES];
    sc__seg_basis(ou, G, fm[0], hd[0], bu);
    sc__seg_basis(ov, G, fm[1], hd[1], bv);
    sc__seg_basis(ow, G, fm[2], hd[2], bw);
    const double *W = SC_GAUSS_W[G];
    for (int a = 0; a < ou; a++)
        for (int b = 0; b < ov; b++) {
            double uv[SC_LANES];
            for (int g = 0; g < SC_LANES; g++)
                uv[g] = W[g] * bu[a][g] * bv[b][g];
            for (int c = 0; c < ow; c++) {
                double s = 0;
                for (int g = 0; g < SC_LANES; g++)
                    s += uv[g] * bw[c][g];
                out[(a * ov + b) * ow + c] = half * s;
            }
        }
}

#endif
