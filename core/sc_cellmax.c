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
    /* Plane by plane along x: each coefficient plane's z and y windows
     * into a ring of the last o[0] planes, each cell plane the max of its
     * window's ring planes, so that the working set is a few planes (in
     * cache) and the mesh is read once. */
    sc_context *ctx = vol->ctx;
    int C[3];
    for (int a = 0; a < 3; a++)
        C[a] = vol->cell_hi[a] - vol->cell_lo[a] + 1;
    const int n0 = vol->n[0], o0 = vol->o[0], c00 = vol->cell_lo[0];
    const size_t n1 = (size_t)vol->n[1], n2 = (size_t)vol->n[2];
    const size_t plane = (size_t)C[1] * C[2], total = (size_t)C[0] * plane;
    double *rows = sc__alloc(ctx, n1 * (size_t)C[2] * sizeof(double));
    double *ring = sc__alloc(ctx, (size_t)o0 * plane * sizeof(double));
    double *acc = sc__alloc(ctx, plane * sizeof(double));
    double *line = sc__alloc(ctx, ((size_t)C[2] + (size_t)vol->o[2]) * sizeof(double));
    float *out = sc__alloc(ctx, total * sizeof(float));
    if (!rows || !ring || !acc || !line || !out) {
        sc__free(ctx, rows);
        sc__free(ctx, ring);
        sc__free(ctx, acc);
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
        int first = 1;
        if (i0 < 0 || i0 + o0 > n0) { /* the window takes a padding 0 */
            memset(acc, 0, plane * sizeof *acc);
            first = 0;
        }
        for (int k = 0; k < o0; k++) {
            int i = i0 + k;
            if (i < 0 || i >= n0)
                continue;
            const double *s = ring + (size_t)(i % o0) * plane;
            if (first) {
                memcpy(acc, s, plane * sizeof *acc);
                first = 0;
                continue;
            }
            for (size_t x = 0; x < plane; x++)
                acc[x] = s[x] > acc[x] ? s[x] : acc[x];
        }
        float *o = out + (size_t)c * plane;
        for (size_t x = 0; x < plane; x++) {
            float f = (float)acc[x];
            if ((double)f < acc[x])
                f = nextafterf(f, INFINITY);
            o[x] = f;
        }
    }
    sc__free(ctx, rows);
    sc__free(ctx, ring);
    sc__free(ctx, acc);
    sc__free(ctx, line);
    return out;
}
