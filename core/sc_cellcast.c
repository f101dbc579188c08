/* sc_cellcast.c -- see sc_cellcast.h.  A kernel source: compiled once per
 * instruction set (sc_cpu.h), each copy exporting its table.  The lane
 * loops are plain C over SC__LANES rays; the compiler turns them into
 * vectors of the copy's width. */
#include "sc_cellcast.h"

#include "sc_basis.h"
#include "sc_cpu.h"
#include "sc_hit.h"
#include "sc_segment.h"
#include "sc_traverse.h"

#include <math.h>
#include <string.h>

#define SC__LANES 8

/* A cell's block in power form about its centre: C[i][j][k] multiplies
 * x^i y^j z^k, (x, y, z) the offset from the centre. */
typedef struct sc__power_block {
    double c[4][4][4];
} sc__power_block;

static inline void sc__power_block_make(const sc__cellcast_view *v, const double *P,
                                        ptrdiff_t si, ptrdiff_t sj, int ou, int ov, int ow,
                                        sc__power_block *out)
{
    const double(*mu)[4] = v->conv[0], (*mv)[4] = v->conv[1], (*mw)[4] = v->conv[2];
    double t1[4][4][4], t2[4][4][4];
    for (int a = 0; a < ou; a++) /* along w */
        for (int b = 0; b < ov; b++) {
            const double *row = P + a * si + b * sj;
            for (int k = 0; k < ow; k++) {
                double s = 0;
                for (int c = 0; c < ow; c++)
                    s += row[c] * mw[c][k];
                t1[a][b][k] = s;
            }
        }
    for (int a = 0; a < ou; a++) /* along v */
        for (int j = 0; j < ov; j++)
            for (int k = 0; k < ow; k++) {
                double s = 0;
                for (int b = 0; b < ov; b++)
                    s += t1[a][b][k] * mv[b][j];
                t2[a][j][k] = s;
            }
    for (int i = 0; i < ou; i++) /* along u */
        for (int j = 0; j < ov; j++)
            for (int k = 0; k < ow; k++) {
                double s = 0;
                for (int a = 0; a < ou; a++)
                    s += t2[a][j][k] * mu[a][i];
                out->c[i][j][k] = s;
            }
}

/* Segments gathered in one cell, a lane each: the offset of the segment's
 * midpoint from the cell centre, its half-extent per axis, its half
 * length in s, and its pixel. */
typedef struct sc__lanes {
    double f[3][SC__LANES], h[3][SC__LANES], half[SC__LANES];
    int pixel[SC__LANES];
    int n;
} sc__lanes;

/* tau of the lanes' segments: G-node Gauss of q in power form, nested
 * Horner (inline: constant orders specialise it). */
static inline void sc__lanes_tau(const sc__power_block *B, int ou, int ov, int ow, int G,
                                 const sc__lanes *L, double out[SC__LANES])
{
    const double *X = SC_GAUSS_X[G], *W = SC_GAUSS_W[G];
    double acc[SC__LANES] = {0};
    for (int g = 0; g < G; g++) {
        double u[SC__LANES], v[SC__LANES], w[SC__LANES], q[SC__LANES];
        for (int l = 0; l < SC__LANES; l++) {
            u[l] = L->f[0][l] + L->h[0][l] * X[g];
            v[l] = L->f[1][l] + L->h[1][l] * X[g];
            w[l] = L->f[2][l] + L->h[2][l] * X[g];
            q[l] = 0;
        }
        for (int i = ou - 1; i >= 0; i--) {
            double qv[SC__LANES] = {0};
            for (int j = ov - 1; j >= 0; j--) {
                const double *cc = B->c[i][j];
                double hw[SC__LANES];
                for (int l = 0; l < SC__LANES; l++)
                    hw[l] = cc[ow - 1];
                for (int k = ow - 2; k >= 0; k--)
                    for (int l = 0; l < SC__LANES; l++)
                        hw[l] = hw[l] * w[l] + cc[k];
                for (int l = 0; l < SC__LANES; l++)
                    qv[l] = qv[l] * v[l] + hw[l];
            }
            for (int l = 0; l < SC__LANES; l++)
                q[l] = q[l] * u[l] + qv[l];
        }
        for (int l = 0; l < SC__LANES; l++)
            acc[l] += W[g] * q[l];
    }
    for (int l = 0; l < SC__LANES; l++)
        out[l] = L->half[l] * acc[l];
}

/* The cubic case by hand, in 4-wide vectors (GCC/Clang vector types:
 * one ymm register with AVX2 or AVX-512, two xmm with SSE2), the two
 * halves of the lanes interleaved: 5 nodes x (16 + 4 + 1) Horner chains,
 * the coefficients broadcast. */
#if defined(__GNUC__)
/* (vectors passed by value between static functions: no ABI is crossed,
 * so GCC's note that SSE2 passes them differently from AVX is moot) */
#pragma GCC diagnostic ignored "-Wpsabi"
typedef double sc__v4 __attribute__((vector_size(32)));
#define SC__CUBIC_VECTOR 1

static inline sc__v4 sc__v4_load(const double *p)
{
    sc__v4 v;
    memcpy(&v, p, sizeof v);
    return v;
}

/* q at one node for one vector of lanes: Estrin's scheme on each axis
 * (powers formed once), so that the 21 polynomials are independent and
 * the work is bound by FMA throughput, not latency.  One body for both
 * vector widths (VT: the vector type). */
#define SC__Q444_BODY(VT)                                                       \
    VT u2 = u * u, v2 = v * v, w2 = w * w, hv[4];                               \
    _Pragma("GCC unroll 4") for (int i = 0; i < 4; i++) {                       \
        VT hw[4];                                                               \
        _Pragma("GCC unroll 4") for (int j = 0; j < 4; j++) {                   \
            const double *c = B->c[i][j];                                       \
            hw[j] = (c[0] + c[1] * w) + (c[2] + c[3] * w) * w2;                 \
        }                                                                       \
        hv[i] = (hw[0] + hw[1] * v) + (hw[2] + hw[3] * v) * v2;                 \
    }                                                                           \
    return (hv[0] + hv[1] * u) + (hv[2] + hv[3] * u) * u2;

static inline sc__v4 sc__q444(const sc__power_block *B, sc__v4 u, sc__v4 v, sc__v4 w)
{
    SC__Q444_BODY(sc__v4)
}

#if defined(__AVX512F__)
/* AVX-512: all 8 lanes in one register (about 4% faster here). */
typedef double sc__v8 __attribute__((vector_size(64)));
static inline sc__v8 sc__v8_load(const double *p)
{
    sc__v8 v;
    memcpy(&v, p, sizeof v);
    return v;
}
static inline sc__v8 sc__q444_8(const sc__power_block *B, sc__v8 u, sc__v8 v, sc__v8 w)
{
    SC__Q444_BODY(sc__v8)
}
#endif

/* tau of the first 4 nq lanes (nq = 1 or 2). */
static inline void sc__lanes_tau444(const sc__power_block *B, const sc__lanes *L, int nq,
                                    const double dp[3], double out[SC__LANES])
{
    const double *X = SC_GAUSS_X[5], *W = SC_GAUSS_W[5];
#if defined(__AVX512F__)
    if (nq == 2) {
        sc__v8 half = sc__v8_load(L->half);
        sc__v8 fu = sc__v8_load(L->f[0]), hu = half * dp[0];
        sc__v8 fv = sc__v8_load(L->f[1]), hv = half * dp[1];
        sc__v8 fw = sc__v8_load(L->f[2]), hw = half * dp[2];
        sc__v8 acc = {0, 0, 0, 0, 0, 0, 0, 0};
#pragma GCC unroll 5
        for (int g = 0; g < 5; g++)
            acc += W[g] * sc__q444_8(B, fu + hu * X[g], fv + hv * X[g], fw + hw * X[g]);
        sc__v8 r = sc__v8_load(L->half) * acc;
        memcpy(out, &r, sizeof r);
        return;
    }
#endif
    for (int k = 0; k < nq; k++) {
        sc__v4 half = sc__v4_load(L->half + 4 * k);
        sc__v4 fu = sc__v4_load(L->f[0] + 4 * k), hu = half * dp[0];
        sc__v4 fv = sc__v4_load(L->f[1] + 4 * k), hv = half * dp[1];
        sc__v4 fw = sc__v4_load(L->f[2] + 4 * k), hw = half * dp[2];
        sc__v4 acc = {0, 0, 0, 0};
#pragma GCC unroll 5
        for (int g = 0; g < 5; g++)
            acc += W[g] * sc__q444(B, fu + hu * X[g], fv + hv * X[g], fw + hw * X[g]);
        sc__v4 r = sc__v4_load(L->half + 4 * k) * acc;
        memcpy(out + 4 * k, &r, sizeof r);
    }
}

/* The cubic block in power form, in vectors along k (192 FMAs). */
static void sc__power_block_444(const sc__cellcast_view *v, const double *P, ptrdiff_t si,
                                ptrdiff_t sj, sc__power_block *out)
{
    sc__v4 mw[4], t1[4][4], t2[4][4];
    for (int c = 0; c < 4; c++)
        mw[c] = sc__v4_load(v->conv[2][c]);
    for (int a = 0; a < 4; a++)
        for (int b = 0; b < 4; b++) {
            const double *row = P + a * si + b * sj;
            t1[a][b] = row[0] * mw[0] + row[1] * mw[1] + row[2] * mw[2] + row[3] * mw[3];
        }
    for (int a = 0; a < 4; a++)
        for (int j = 0; j < 4; j++)
            t2[a][j] = v->conv[1][0][j] * t1[a][0] + v->conv[1][1][j] * t1[a][1] +
                       v->conv[1][2][j] * t1[a][2] + v->conv[1][3][j] * t1[a][3];
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            sc__v4 r = v->conv[0][0][i] * t2[0][j] + v->conv[0][1][i] * t2[1][j] +
                       v->conv[0][2][i] * t2[2][j] + v->conv[0][3][i] * t2[3][j];
            memcpy(out->c[i][j], &r, sizeof r);
        }
}
#endif

/* The lanes' tau added to their pixels.  Lanes past L->n hold earlier
 * segments' finite values (the buffer starts zeroed): computed, not
 * used. */
/* Rays along one parametric axis A (the other two components of dp zero,
 * as in an axis view of an unplaced volume): on each segment q is a
 * polynomial in the coordinate x along A alone, its transverse offsets
 * (y, z) fixed, so its integral is exact in closed form from the moments
 * M_i = int x^i dx over the segment's extent [xa, xb] along A:
 *   tau = (1 / dp_A) sum_ijk C_ijk M_i y^j z^k
 * (about 90 operations a lane instead of the 5 Gauss nodes' 345). */
static inline void sc__lanes_tau_along(const sc__power_block *B, int oa, int ob, int oc, int A,
                                       const double dp[3], const sc__lanes *L,
                                       double out[SC__LANES])
{
    const int Bx = A == 0 ? 1 : 0, Cx = A == 2 ? 1 : 2; /* the transverse axes, in order */
    static const int stride[3] = {16, 4, 1};
    const int sa = stride[A], sb = stride[Bx], sc = stride[Cx];
    const double *C = &B->c[0][0][0];
    double M[4][SC__LANES], y[SC__LANES], z[SC__LANES], acc[SC__LANES];
    for (int l = 0; l < SC__LANES; l++) {
        double h = L->half[l] * dp[A], xa = L->f[A][l] - h, xb = L->f[A][l] + h;
        double d = xb - xa, m = xa + xb, q2 = xa * xa + xb * xb;
        M[0][l] = d;
        M[1][l] = 0.5 * d * m;
        M[2][l] = d * (q2 + xa * xb) * (1.0 / 3.0);
        M[3][l] = 0.25 * d * m * q2;
        y[l] = L->f[Bx][l];
        z[l] = L->f[Cx][l];
        acc[l] = 0;
    }
    for (int j = ob - 1; j >= 0; j--) {
        double hz[SC__LANES];
        for (int l = 0; l < SC__LANES; l++)
            hz[l] = 0;
        for (int k = oc - 1; k >= 0; k--) {
            double e[SC__LANES];
            for (int l = 0; l < SC__LANES; l++)
                e[l] = 0;
            for (int i = 0; i < oa; i++) {
                double cijk = C[i * sa + j * sb + k * sc];
                for (int l = 0; l < SC__LANES; l++)
                    e[l] += cijk * M[i][l];
            }
            for (int l = 0; l < SC__LANES; l++)
                hz[l] = hz[l] * z[l] + e[l];
        }
        for (int l = 0; l < SC__LANES; l++)
            acc[l] = acc[l] * y[l] + hz[l];
    }
    for (int l = 0; l < SC__LANES; l++)
        out[l] = acc[l] / dp[A];
}

static inline void sc__lanes_flush(const sc__power_block *B, const int o[3], int G, int along,
                                   const double dp[3], sc__lanes *L, double *tau)
{
    double t[SC__LANES];
    if (along >= 0) {
        const int Bx = along == 0 ? 1 : 0, Cx = along == 2 ? 1 : 2;
        if (o[0] == 4 && o[1] == 4 && o[2] == 4)
            sc__lanes_tau_along(B, 4, 4, 4, along, dp, L, t);
        else
            sc__lanes_tau_along(B, o[along], o[Bx], o[Cx], along, dp, L, t);
    } else
#ifdef SC__CUBIC_VECTOR
    if (o[0] == 4 && o[1] == 4 && o[2] == 4) {
        sc__lanes_tau444(B, L, (L->n + 3) / 4, dp, t);
    } else
#endif
    {
        for (int a = 0; a < 3; a++) /* the half-extents: the walk's half * dp */
            for (int l = 0; l < SC__LANES; l++)
                L->h[a][l] = L->half[l] * dp[a];
        sc__lanes_tau(B, o[0], o[1], o[2], G, L, t);
    }
    for (int l = 0; l < L->n; l++)
        tau[L->pixel[l]] += t[l];
    L->n = 0;
}

/* The B-spline block of the cell being swept, fetched at its first hit
 * search (the power form is for tau only). */
typedef struct sc__hit_block {
    int made;
    const double *P;
    ptrdiff_t si, sj;
    double local[64];
} sc__hit_block;

/* Search pixel p's segment [a0, a1] in cell c for the iso-surface,
 * exactly as the walk does (sc__seg_hit on the segment the walk makes). */
static void sc__cell_hit(const sc__cellcast_view *v, sc__cellcast_scratch *s, const int c[3],
                         int p, double a0, double a1, sc__hit_block *hb)
{
    const sc_volume *vol = v->vol;
    if (!hb->made) {
        hb->P = sc__block(vol, c, hb->local, &hb->si, &hb->sj);
        hb->made = 1;
    }
    sc__ray r;
    for (int a = 0; a < 3; a++) {
        r.p0[a] = s->p0[a][p];
        r.dp[a] = s->dp[a];
        r.inv_dp[a] = s->inv_dp[a];
        r.d[a] = s->d[a];
    }
    r.sa = s->sa[p];
    r.sb = s->sb[p];
    sc__segment seg;
    seg.s0 = a0;
    seg.s1 = a1;
    memcpy(seg.cell, c, sizeof seg.cell);
    double fm[3], hd[3], half, hs, n[3];
    sc__seg_local(&r, &seg, fm, hd, &half);
    if (sc__seg_hit(vol, &r, v->rule, r.sa, &seg, hb->P, hb->si, hb->sj, fm, hd, &hs, n)) {
        s->searching[p] = 0;
        s->z[p] = hs;
        for (int a = 0; a < 3; a++)
            s->normal[a][p] = n[a];
    }
}

/* The power form of cell c's block into *B; returns 1. */
static int sc__cell_block(const sc__cellcast_view *v, const int c[3], int cubic,
                          double local[64], sc__power_block *B)
{
    const sc_volume *vol = v->vol;
    ptrdiff_t si, sj;
    const double *P = sc__block(vol, c, local, &si, &sj);
#ifdef SC__CUBIC_VECTOR
    if (cubic) {
        sc__power_block_444(v, P, si, sj, B);
        return 1;
    }
#endif
    (void)cubic;
    sc__power_block_make(v, P, si, sj, vol->o[0], vol->o[1], vol->o[2], B);
    return 1;
}

static void sc__cellcast_tile_k(const sc__cellcast_view *v, sc__cellcast_scratch *s, int x0,
                                int y0, int x1, int y1, sc_image *img)
{
    const sc_volume *vol = v->vol;
    const int tw = x1 - x0, n = tw * (y1 - y0);
    const int cubic = vol->o[0] == 4 && vol->o[1] == 4 && vol->o[2] == 4;
    const int shading = v->rule != NULL;
    const double hlevel = shading ? v->rule->sign * v->rule->iso : 0;
    (void)cubic;
    /* 1. the tile's rays */
    int any = 0;
    double ext_lo[3] = {INFINITY, INFINITY, INFINITY}, ext_hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int p = 0; p < n; p++) {
        double d[3];
        sc__ray r;
        s->inside[p] = sc__tile_ray(vol, v->cam, x0 + p % tw, y0 + p / tw, &r, d, ext_lo, ext_hi);
        s->tau[p] = 0;
        s->searching[p] = s->inside[p] && shading;
        s->z[p] = INFINITY;
        if (!s->inside[p]) { /* an empty chord: no cell's segment has length */
            s->sa[p] = INFINITY;
            s->sb[p] = -INFINITY;
            for (int a = 0; a < 3; a++)
                s->p0[a][p] = 0;
            continue;
        }
        for (int a = 0; a < 3; a++)
            s->p0[a][p] = r.p0[a];
        s->sa[p] = r.sa;
        s->sb[p] = r.sb;
        /* the cells of the axes the ray runs parallel to (as the walk
         * takes them: floor, clamped into D), for rays along one axis */
        for (int a = 0, t = 0; a < 3 && t < 2; a++)
            if (r.dp[a] == 0) {
                int k = (int)floor(r.p0[a]);
                s->cellt[t++][p] = k < vol->cell_lo[a] ? vol->cell_lo[a]
                                   : k > vol->cell_hi[a] ? vol->cell_hi[a] : k;
            }
        if (!any) { /* the same for every ray of the view */
            memcpy(s->dp, r.dp, sizeof s->dp);
            memcpy(s->inv_dp, r.inv_dp, sizeof s->inv_dp);
            memcpy(s->d, r.d, sizeof s->d);
            memcpy(s->cam_d, d, sizeof s->cam_d); /* (the shade takes it unnormalised) */
        }
        any = 1;
    }
    if (any) {
        const double *dp = s->dp, *inv_dp = s->inv_dp;
        const int parallel_axis = dp[0] == 0 || dp[1] == 0 || dp[2] == 0;
        /* rays along one axis: the closed-form kernel */
        const int along = (dp[1] == 0 && dp[2] == 0) ? 0 : (dp[0] == 0 && dp[2] == 0) ? 1
                          : (dp[0] == 0 && dp[1] == 0) ? 2 : -1;
        const int C1 = vol->cell_hi[1] - vol->cell_lo[1] + 1;
        const int C2 = vol->cell_hi[2] - vol->cell_lo[2] + 1;
        sc__sweep sw;
        sc__sweep_make(v, x0, y0, x1, y1, ext_lo, ext_hi, dp, &sw);
        const int A0 = sw.axis[0], A1 = sw.axis[1], A2 = sw.axis[2];
        sc__lanes L;
        memset(&L, 0, sizeof L);
        sc__power_block B;
        double local[64];
        for (int i = sw.from[0]; i != sw.to[0]; i += sw.step[0]) {
            int f1, t1, f2, t2;
            if (!sc__sweep_slab(&sw, dp, inv_dp, i, &f1, &t1, &f2, &t2))
                continue;
            for (int j = f1; j != t1; j += sw.step[1])
                for (int k = f2; k != t2; k += sw.step[2]) {
                    int c[3];
                    c[A0] = i;
                    c[A1] = j;
                    c[A2] = k;
                    size_t ci = ((size_t)(c[0] - vol->cell_lo[0]) * C1 +
                                 (size_t)(c[1] - vol->cell_lo[1])) * C2 +
                                (size_t)(c[2] - vol->cell_lo[2]);
                    /* q = 0: no tau, as the walk skips it; a hit only if
                     * 0 meets the level */
                    int zero = v->absmax && v->absmax[ci] == 0;
                    int search = shading && (v->hitmax ? v->hitmax[ci] >= hlevel : 1);
                    if (zero && !(search && hlevel <= 0))
                        continue;
                    /* the pixels whose rays can cross the cell */
                    int px0, px1, py0, py1;
                    sc__sweep_pixels(v, &sw, c, &px0, &px1, &py0, &py1);
                    int made = 0;
                    sc__hit_block hb;
                    hb.made = 0;
                    /* the cell's planes: entry and exit per axis, a face
                     * of D replaced by the chord's end (sc__cell_segment) */
                    sc__cell_planes pl;
                    sc__cell_planes_make(vol, dp, c, &pl);
                    for (int y = py0; y <= py1; y++) {
                        /* a row of candidates at once (vector lanes over x) */
                        double r0[SC__CELL_TILE], r1[SC__CELL_TILE];
                        const int base = y * tw + px0, nx = px1 - px0 + 1;
                        if (along >= 0) {
                            /* the ray's transverse cells, found once a
                             * tile; along A, the walk's plane times */
                            const int Bx = along == 0 ? 1 : 0, Cx = along == 2 ? 1 : 2;
                            for (int x = 0; x < nx; x++) {
                                int p = base + x;
                                double a0 = s->sa[p], a1 = s->sb[p];
                                sc__cell_clip_axis(&pl, along, s->p0[along][p], inv_dp[along],
                                                   &a0, &a1);
                                int same = s->cellt[0][p] == c[Bx] && s->cellt[1][p] == c[Cx];
                                r0[x] = a0;
                                r1[x] = same ? a1 : a0;
                            }
                        } else if (parallel_axis) {
                            for (int x = 0; x < nx; x++) {
                                int p = base + x;
                                double p0[3] = {s->p0[0][p], s->p0[1][p], s->p0[2][p]};
                                if (!sc__cell_segment(vol, p0, dp, inv_dp, s->sa[p], s->sb[p], c,
                                                      &r0[x], &r1[x]))
                                    r0[x] = r1[x] = 0;
                            }
                        } else {
                            for (int x = 0; x < nx; x++) {
                                int p = base + x;
                                double a0 = s->sa[p], a1 = s->sb[p];
                                for (int a = 0; a < 3; a++)
                                    sc__cell_clip_axis(&pl, a, s->p0[a][p], inv_dp[a], &a0, &a1);
                                r0[x] = a0;
                                r1[x] = a1;
                            }
                        }
                        /* every candidate written, kept when its segment
                         * has length: no branch to mispredict */
                        if (search)
                            for (int x = 0; x < nx; x++)
                                if (r1[x] > r0[x] && s->searching[base + x])
                                    sc__cell_hit(v, s, c, base + x, r0[x], r1[x], &hb);
                        if (zero)
                            continue;
                        for (int x = 0; x < nx; x++) {
                            double a0 = r0[x], a1 = r1[x];
                            int p = base + x, l = L.n;
                            double mid = 0.5 * (a0 + a1);
                            for (int a = 0; a < 3; a++)
                                L.f[a][l] = (s->p0[a][p] - c[a]) + mid * dp[a] - 0.5;
                            L.half[l] = 0.5 * (a1 - a0);
                            L.pixel[l] = p;
                            L.n += a1 > a0;
                            if (L.n == SC__LANES) {
                                if (!made)
                                    made = sc__cell_block(v, c, cubic, local, &B);
                                sc__lanes_flush(&B, vol->o, vol->gauss_n, along, dp, &L, s->tau);
                            }
                        }
                    }
                    if (L.n) {
                        if (!made)
                            made = sc__cell_block(v, c, cubic, local, &B);
                        sc__lanes_flush(&B, vol->o, vol->gauss_n, along, dp, &L, s->tau);
                    }
                }
        }
    }
    for (int p = 0; p < n; p++) {
        size_t px = (size_t)(y0 + p / tw) * img->w + (x0 + p % tw);
        img->tau[px] = s->inside[p] ? s->tau[p] : 0.0;
        img->alpha[px] = s->inside[p] ? 1.0 : 0.0;
        if (!shading)
            continue;
        int hit = s->inside[p] && !s->searching[p];
        double nrm[3] = {0, 0, 0};
        if (hit)
            for (int a = 0; a < 3; a++)
                nrm[a] = s->normal[a][p];
        img->z[px] = hit ? s->z[p] : INFINITY;
        memcpy(img->normal + 3 * px, nrm, sizeof nrm);
        img->shade[px] = hit ? sc__light_shade(v->light, nrm, s->cam_d) : 0.0;
    }
}

#if defined(__AVX2__) && defined(__FMA__)
#define SC__CELLS_WIDE 1
#else
#define SC__CELLS_WIDE 0
#endif
const sc__cellcast_kernels SC__KERNEL_TABLE(sc__cellcast) = {sc__cellcast_tile_k, SC__CELLS_WIDE};
