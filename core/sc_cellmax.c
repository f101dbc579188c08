/* sc_cellmax.c -- per-cell bounds of the coefficients (see sc_raycast.h):
 * separable running-max passes, plane by plane along x.
 *
 * Rounding up to float is monotone, so it commutes with max: each
 * coefficient is rounded up as it is read, and every pass after that is
 * on floats (half the bytes and twice the lanes of doubles), with the
 * bits that rounding the double maxima up would give. */
#include "sc_raycast.h"

#include "sc_basis.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

/* The least float >= v (v not NaN), without a call, so that the loop
 * around it vectorises: one step up from the nearest float where that
 * fell below v. */
static inline float sc__float_up(double v)
{
    float f = (float)v;
    uint32_t b;
    memcpy(&b, &f, sizeof b);
    uint32_t up = f > 0 ? b + 1 : f < 0 ? b - 1 : 1; /* (1: the least subnormal) */
    b = (double)f < v ? up : b;
    memcpy(&f, &b, sizeof f);
    return f;
}

/* Running max along z, the contiguous axis: each of the rows lines of n
 * coefficients (signed, or their magnitude) becomes C cells from cell c0,
 * the o-wide block window of each.  Windows that leave [0, n) also take
 * 0: each line is first copied, rounded up, into a buffer padded with
 * those zeros, so that the windows read it without a test. */
static void sc__max_rows(const double *src, size_t rows, int n, int o, int c0, int C,
                         int use_abs, double sign, float *dst, float *line)
{
    const int lo0 = c0 - o + 1, span = C + o - 1; /* line[j]: coefficient j + lo0 */
    const int j0 = lo0 < 0 ? -lo0 : 0, j1 = n - lo0 < span ? n - lo0 : span;
    for (int j = 0; j < j0; j++)
        line[j] = 0;
    for (int j = j1 > j0 ? j1 : j0; j < span; j++)
        line[j] = 0;
    for (size_t r = 0; r < rows; r++) {
        const double *s = src + r * (size_t)n;
        if (use_abs)
            for (int j = j0; j < j1; j++)
                line[j] = sc__float_up(fabs(s[j + lo0]));
        else
            for (int j = j0; j < j1; j++)
                line[j] = sc__float_up(sign * s[j + lo0]);
        float *d = dst + r * (size_t)C;
        memcpy(d, line, (size_t)C * sizeof *d);
        for (int k = 1; k < o; k++) /* c innermost: it vectorises */
            for (int c = 0; c < C; c++)
                d[c] = line[c + k] > d[c] ? line[c + k] : d[c];
    }
}

/* d = the max over the planes of a window (nw of them, each inner values)
 * and, where the window leaves the mesh (pad), 0. */
static void sc__max_window(float *d, size_t inner, const float *const *win, int nw, int pad)
{
    if (pad || nw == 0)
        memset(d, 0, inner * sizeof *d);
    else
        memcpy(d, win[0], inner * sizeof *d);
    for (int k = pad ? 0 : 1; k < nw; k++) {
        const float *s = win[k];
        for (size_t x = 0; x < inner; x++) /* contiguous: it vectorises */
            d[x] = s[x] > d[x] ? s[x] : d[x];
    }
}

/* Running max along a strided axis: src is outer blocks of n planes of
 * inner contiguous values; dst outer blocks of C planes, plane c the max
 * of its window's planes (0 among them where the window leaves [0, n)). */
static void sc__max_planes(const float *src, size_t outer, int n, size_t inner, int o, int c0,
                           int C, float *dst)
{
    for (size_t b = 0; b < outer; b++)
        for (int c = 0; c < C; c++) {
            const float *win[SC_MAX_ORDER];
            int i0 = c + c0 - o + 1, nw = 0;
            for (int i = i0 < 0 ? 0 : i0; i < i0 + o && i < n; i++)
                win[nw++] = src + (b * (size_t)n + (size_t)i) * inner;
            sc__max_window(dst + (b * (size_t)C + (size_t)c) * inner, inner, win, nw,
                           i0 < 0 || i0 + o > n);
        }
}

float *sc__cellmax_build(const sc_volume *vol, int use_abs, double sign)
{
    /* Plane by plane along x: each coefficient plane's z and y windows
     * into a ring of the last o[0] planes, each cell plane the max of its
     * window's ring planes (written to the output directly), so that the
     * working set is a few planes (in cache) and the mesh is read once. */
    sc_context *ctx = vol->ctx;
    int C[3];
    for (int a = 0; a < 3; a++)
        C[a] = vol->cell_hi[a] - vol->cell_lo[a] + 1;
    const int n0 = vol->n[0], o0 = vol->o[0], c00 = vol->cell_lo[0];
    const size_t n1 = (size_t)vol->n[1], n2 = (size_t)vol->n[2];
    const size_t plane = (size_t)C[1] * C[2], total = (size_t)C[0] * plane;
    float *rows = sc__alloc(ctx, n1 * (size_t)C[2] * sizeof(float));
    float *ring = sc__alloc(ctx, (size_t)o0 * plane * sizeof(float));
    float *line = sc__alloc(ctx, ((size_t)C[2] + (size_t)vol->o[2]) * sizeof(float));
    float *out = sc__alloc(ctx, total * sizeof(float));
    if (!rows || !ring || !line || !out) {
        sc__free(ctx, rows);
        sc__free(ctx, ring);
        sc__free(ctx, line);
        sc__free(ctx, out);
        return NULL;
    }
    int next = 0; /* the next coefficient plane to put in the ring */
    for (int c = 0; c < C[0]; c++) {
        const int i0 = c + c00 - o0 + 1; /* the window: planes i0 .. i0 + o0 - 1 */
        for (; next < n0 && next <= i0 + o0 - 1; next++) {
            sc__max_rows(vol->coeffs + (size_t)next * n1 * n2, n1, vol->n[2], vol->o[2],
                         vol->cell_lo[2], C[2], use_abs, use_abs ? 1.0 : sign, rows, line);
            sc__max_planes(rows, 1, vol->n[1], (size_t)C[2], vol->o[1], vol->cell_lo[1], C[1],
                           ring + (size_t)(next % o0) * plane);
        }
        const float *win[SC_MAX_ORDER];
        int nw = 0;
        for (int i = i0 < 0 ? 0 : i0; i < i0 + o0 && i < n0; i++)
            win[nw++] = ring + (size_t)(i % o0) * plane;
        sc__max_window(out + (size_t)c * plane, plane, win, nw, i0 < 0 || i0 + o0 > n0);
    }
    sc__free(ctx, rows);
    sc__free(ctx, ring);
    sc__free(ctx, line);
    return out;
}
