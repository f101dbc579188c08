/* sc_cellmax.c -- per-cell bounds of the coefficients (see sc_raycast.h):
 * three separable running-max passes over the mesh. */
#include "sc_raycast.h"

#include <math.h>
#include <string.h>

/* Running max along z, the contiguous axis: each of the rows lines of n
 * coefficients (signed, or their magnitude) becomes C cells from cell c0,
 * the o-wide block window of each.  Windows that leave [0, n) also take
 * 0: each line is first copied into a buffer padded with those zeros, so
 * that the windows read it without a test. */
static void sc__max_rows(const double *src, size_t rows, int n, int o, int c0, int C,
                         int use_abs, double sign, double *dst, double *line)
{
    const int lo0 = c0 - o + 1, span = C + o - 1; /* line[j]: coefficient j + lo0 */
    for (size_t r = 0; r < rows; r++) {
        const double *s = src + r * (size_t)n;
        for (int j = 0; j < span; j++) {
            int i = j + lo0;
            double v = (i < 0 || i >= n) ? 0.0 : sign * s[i];
            line[j] = use_abs ? fabs(v) : v;
        }
        double *d = dst + r * (size_t)C;
        for (int c = 0; c < C; c++) {
            double m = line[c];
            for (int k = 1; k < o; k++)
                m = line[c + k] > m ? line[c + k] : m;
            d[c] = m;
        }
    }
}

/* Running max along a strided axis: src is outer blocks of n planes of
 * inner contiguous values; dst outer blocks of C planes, plane c the max
 * of its window's planes (0 among them where the window leaves [0, n)).
 * The inner loop runs over contiguous values, so it vectorises. */
static void sc__max_planes(const double *src, size_t outer, int n, size_t inner, int o, int c0,
                           int C, double *dst)
{
    for (size_t b = 0; b < outer; b++)
        for (int c = 0; c < C; c++) {
            double *d = dst + (b * (size_t)C + (size_t)c) * inner;
            int i0 = c + c0 - o + 1, first = 1;
            if (i0 < 0 || i0 + o > n) { /* the window takes a padding 0 */
                memset(d, 0, inner * sizeof *d);
                first = 0;
            }
            for (int k = 0; k < o; k++) {
                int i = i0 + k;
                if (i < 0 || i >= n)
                    continue;
                const double *s = src + (b * (size_t)n + (size_t)i) * inner;
                if (first) {
                    memcpy(d, s, inner * sizeof *d);
                    first = 0;
                    continue;
                }
                for (size_t x = 0; x < inner; x++)
                    d[x] = s[x] > d[x] ? s[x] : d[x];
            }
        }
}

float *sc__cellmax_build(const sc_volume *vol, int use_abs, double sign)
{
    sc_context *ctx = vol->ctx;
    int C[3];
    for (int a = 0; a < 3; a++)
        C[a] = vol->cell_hi[a] - vol->cell_lo[a] + 1;
    const size_t n0 = (size_t)vol->n[0], n1 = (size_t)vol->n[1];
    const size_t c1 = (size_t)C[1], c2 = (size_t)C[2], total = (size_t)C[0] * c1 * c2;
    /* every element of each is written, so none is cleared */
    double *t1 = sc__alloc(ctx, n0 * n1 * c2 * sizeof(double));
    double *t2 = sc__alloc(ctx, n0 * c1 * c2 * sizeof(double));
    double *t3 = sc__alloc(ctx, total * sizeof(double));
    float *out = sc__alloc(ctx, total * sizeof(float));
    double *line = sc__alloc(ctx, ((size_t)C[2] + (size_t)vol->o[2]) * sizeof(double));
    if (!t1 || !t2 || !t3 || !out || !line) {
        sc__free(ctx, t1);
        sc__free(ctx, t2);
        sc__free(ctx, t3);
        sc__free(ctx, out);
        sc__free(ctx, line);
        return NULL;
    }
    sc__max_rows(vol->coeffs, n0 * n1, vol->n[2], vol->o[2], vol->cell_lo[2], C[2], use_abs,
                 use_abs ? 1.0 : sign, t1, line);
    sc__max_planes(t1, n0, vol->n[1], c2, vol->o[1], vol->cell_lo[1], C[1], t2);
    sc__max_planes(t2, 1, vol->n[0], c1 * c2, vol->o[0], vol->cell_lo[0], C[0], t3);
    for (size_t x = 0; x < total; x++) {
        float f = (float)t3[x];
        if ((double)f < t3[x])
            f = nextafterf(f, INFINITY);
        out[x] = f;
    }
    sc__free(ctx, t1);
    sc__free(ctx, t2);
    sc__free(ctx, t3);
    sc__free(ctx, line);
    return out;
}
