/* sc_cellmax.c -- per-cell bounds of the coefficients (see sc_raycast.h):
 * three separable running-max passes over the mesh. */
#include "sc_raycast.h"

#include <math.h>

/* Running max over the o-wide block window along one axis.  src has
 * extents ext[3]; along `axis` it has n coefficients and becomes C cells
 * starting at cell c0.  Windows that leave [0, n) also take 0.  Each line
 * is first copied (signed, or its magnitude) into a buffer padded with
 * those zeros, so that the windows read it without a test. */
static void sc__max_pass(const double *src, const int ext[3], int axis, int n, int o,
                         int c0, int C, int use_abs, double sign, double *dst, double *line)
{
    int e[3] = {ext[0], ext[1], ext[2]};
    e[axis] = C;
    ptrdiff_t sstride = axis == 2 ? 1 : axis == 1 ? ext[2] : (ptrdiff_t)ext[1] * ext[2];
    ptrdiff_t dstride = axis == 2 ? 1 : axis == 1 ? e[2] : (ptrdiff_t)e[1] * e[2];
    int oth[2], on = 0;
    for (int a = 0; a < 3; a++)
        if (a != axis)
            oth[on++] = a;
    /* line[j] holds coefficient j + lo0, for j in [0, span): the window of
     * every cell, zeros outside [0, n) */
    const int lo0 = c0 - o + 1, span = C + o - 1;
    for (int x = 0; x < ext[oth[0]]; x++)
        for (int y = 0; y < ext[oth[1]]; y++) {
            int idx[3];
            idx[oth[0]] = x;
            idx[oth[1]] = y;
            idx[axis] = 0;
            ptrdiff_t sb = ((ptrdiff_t)idx[0] * ext[1] + idx[1]) * ext[2] + idx[2];
            ptrdiff_t db = ((ptrdiff_t)idx[0] * e[1] + idx[1]) * e[2] + idx[2];
            for (int j = 0; j < span; j++) {
                int i = j + lo0;
                double v = (i < 0 || i >= n) ? 0.0 : sign * src[sb + i * sstride];
                line[j] = use_abs ? fabs(v) : v;
            }
            for (int c = 0; c < C; c++) {
                double m = line[c];
                for (int k = 1; k < o; k++)
                    m = line[c + k] > m ? line[c + k] : m;
                dst[db + c * dstride] = m;
            }
        }
}

float *sc__cellmax_build(const sc_volume *vol, int use_abs, double sign)
{
    sc_context *ctx = vol->ctx;
    int C[3];
    for (int a = 0; a < 3; a++)
        C[a] = vol->cell_hi[a] - vol->cell_lo[a] + 1;
    int e0[3] = {vol->n[0], vol->n[1], vol->n[2]};
    int e1[3] = {vol->n[0], vol->n[1], C[2]};
    int e2[3] = {vol->n[0], C[1], C[2]};
    double *t1 = sc__calloc(ctx, (size_t)e1[0] * e1[1] * e1[2], sizeof(double));
    double *t2 = sc__calloc(ctx, (size_t)e2[0] * e2[1] * e2[2], sizeof(double));
    double *t3 = sc__calloc(ctx, (size_t)C[0] * C[1] * C[2], sizeof(double));
    float *out = sc__calloc(ctx, (size_t)C[0] * C[1] * C[2], sizeof(float));
    int longest = 0;
    for (int a = 0; a < 3; a++)
        longest = C[a] + vol->o[a] - 1 > longest ? C[a] + vol->o[a] - 1 : longest;
    double *line = sc__calloc(ctx, (size_t)longest, sizeof(double));
    if (!t1 || !t2 || !t3 || !out || !line) {
        sc__free(ctx, t1);
        sc__free(ctx, t2);
        sc__free(ctx, t3);
        sc__free(ctx, out);
        sc__free(ctx, line);
        return NULL;
    }
    sc__max_pass(vol->coeffs, e0, 2, vol->n[2], vol->o[2], vol->cell_lo[2], C[2], use_abs,
                 use_abs ? 1.0 : sign, t1, line);
    sc__max_pass(t1, e1, 1, vol->n[1], vol->o[1], vol->cell_lo[1], C[1], 0, 1.0, t2, line);
    sc__max_pass(t2, e2, 0, vol->n[0], vol->o[0], vol->cell_lo[0], C[0], 0, 1.0, t3, line);
    size_t total = (size_t)C[0] * C[1] * C[2];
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
