/* sc_values.c -- where the content of a volume is, and summaries of
 * values that help choose a level: Otsu's threshold and percentiles.
 *
 * The histogram follows the usual definition (numpy.histogram with 256
 * equal bins over [min, max], edges i * step + min, the last edge max
 * itself, a value on an inner edge belonging to the bin above it); this
 * file is compiled without floating-point contraction so that the edges
 * are those products and sums, not fused. */
#include "sc_internal.h"

#include "sc_raycast.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define SC__OTSU_BINS 256

sc_status sc_volume_content_box(const sc_volume *vol, double level, int below, int *found,
                                double param_lo[3], double param_hi[3])
{
    if (!vol || !found || !param_lo || !param_hi)
        return sc__fail(vol ? vol->ctx : NULL, SC_INVALID_ARGUMENT,
                        "content box: NULL argument");
    if (!isfinite(level))
        return sc__fail(vol->ctx, SC_INVALID_ARGUMENT, "content box: level is not finite");
    const double sign = below ? -1.0 : 1.0;
    float *cm = sc__cellmax_build(vol, 0, sign);
    if (!cm)
        return SC_OUT_OF_MEMORY;
    int C[3], lo[3] = {INT32_MAX, INT32_MAX, INT32_MAX}, hi[3] = {-1, -1, -1};
    for (int a = 0; a < 3; a++)
        C[a] = vol->cell_hi[a] - vol->cell_lo[a] + 1;
    const double target = sign * level;
    size_t ci = 0;
    for (int i = 0; i < C[0]; i++)
        for (int j = 0; j < C[1]; j++)
            for (int k = 0; k < C[2]; k++, ci++) {
                if (!((double)cm[ci] >= target))
                    continue;
                int c[3] = {i, j, k};
                for (int a = 0; a < 3; a++) {
                    lo[a] = c[a] < lo[a] ? c[a] : lo[a];
                    hi[a] = c[a] > hi[a] ? c[a] : hi[a];
                }
            }
    sc__free(vol->ctx, cm);
    *found = hi[0] >= 0;
    for (int a = 0; a < 3; a++) {
        if (!*found) {
            param_lo[a] = vol->lo[a];
            param_hi[a] = vol->hi[a];
            continue;
        }
        double l = vol->cell_lo[a] + lo[a], h = vol->cell_lo[a] + hi[a] + 1.0;
        param_lo[a] = l > vol->lo[a] ? l : vol->lo[a];
        param_hi[a] = h < vol->hi[a] ? h : vol->hi[a];
    }
    return SC_OK;
}

static sc_status sc__values_check(sc_context *ctx, const char *what, const double *v, size_t n,
                                  double *lo, double *hi)
{
    if (!v || n == 0)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "%s: no values", what);
    double a = INFINITY, b = -INFINITY;
    for (size_t x = 0; x < n; x++) {
        if (!isfinite(v[x]))
            return sc__fail(ctx, SC_INVALID_ARGUMENT, "%s: value %zu is not finite", what, x);
        a = v[x] < a ? v[x] : a;
        b = v[x] > b ? v[x] : b;
    }
    *lo = a;
    *hi = b;
    return SC_OK;
}

sc_status sc_otsu_threshold(sc_context *ctx, const double *v, size_t n, double *threshold)
{
    double lo = 0, hi = 0;
    if (!threshold)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "otsu: threshold is NULL");
    sc_status st = sc__values_check(ctx, "otsu", v, n, &lo, &hi);
    if (st != SC_OK)
        return st;
    if (lo == hi) {
        *threshold = lo;
        return SC_OK;
    }
    enum { NB = SC__OTSU_BINS };
    double edge[NB + 1], center[NB], count[NB] = {0};
    const double step = (hi - lo) / NB;
    for (int i = 0; i < NB; i++) {
        double t = (double)i * step;
        edge[i] = t + lo;
    }
    edge[NB] = hi;
    for (int i = 0; i < NB; i++)
        center[i] = (edge[i] + edge[i + 1]) / 2.0;
    const double norm = (hi - lo);
    for (size_t x = 0; x < n; x++) {
        double f = (v[x] - lo) / norm * NB;
        int b = (int)f;
        b = b >= NB ? NB - 1 : b < 0 ? 0 : b;
        if (v[x] < edge[b] && b > 0) /* settle the bin on the edges themselves */
            b--;
        else if (b < NB - 1 && v[x] >= edge[b + 1])
            b++;
        count[b] += 1;
    }
    /* Between-class variance w1 w2 (m1 - m2)^2 for the split after bin i,
     * with running sums in bin order (and reverse for the upper class). */
    double w1[NB], s1[NB], w2[NB], s2[NB];
    double aw = 0, as = 0;
    for (int i = 0; i < NB; i++) {
        aw += count[i];
        as += count[i] * center[i];
        w1[i] = aw;
        s1[i] = as;
    }
    aw = as = 0;
    for (int i = NB - 1; i >= 0; i--) {
        aw += count[i];
        as += count[i] * center[i];
        w2[i] = aw;
        s2[i] = as;
    }
    int best = 0;
    double bestv = -INFINITY;
    for (int i = 0; i < NB - 1; i++) {
        double m1 = s1[i] / w1[i], m2 = s2[i + 1] / w2[i + 1];
        double var = w1[i] * w2[i + 1] * ((m1 - m2) * (m1 - m2));
        if (var > bestv) {
            bestv = var;
            best = i;
        }
    }
    *threshold = center[best];
    return SC_OK;
}

/* Place the k-th smallest of a[0..n) at a[k], smaller ones before it,
 * larger after (Hoare partition around a median of three). */
static void sc__select(double *a, size_t n, size_t k)
{
    size_t l = 0, r = n - 1;
    while (r > l) {
        size_t m = l + (r - l) / 2;
        double x = a[l], y = a[m], z = a[r];
        double p = x < y ? (y < z ? y : (x < z ? z : x)) : (x < z ? x : (y < z ? z : y));
        size_t i = l, j = r;
        while (i <= j) {
            while (a[i] < p)
                i++;
            while (a[j] > p)
                j--;
            if (i <= j) {
                double t = a[i];
                a[i] = a[j];
                a[j] = t;
                i++;
                if (j == 0)
                    break;
                j--;
            }
        }
        if (k <= j)
            r = j;
        else if (k >= i)
            l = i;
        else
            return;
    }
}

static double sc__min_of(const double *a, size_t n)
{
    double m = a[0];
    for (size_t x = 1; x < n; x++)
        m = a[x] < m ? a[x] : m;
    return m;
}

sc_status sc_percentiles(sc_context *ctx, const double *v, size_t n, const double *p, int count,
                         double *out)
{
    double lo = 0, hi = 0;
    sc_status st = sc__values_check(ctx, "percentiles", v, n, &lo, &hi);
    if (st != SC_OK)
        return st;
    if (!p || !out || count < 0)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "percentiles: NULL or negative count");
    for (int q = 0; q < count; q++)
        if (!(p[q] >= 0 && p[q] <= 100))
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "percentiles: %g is outside [0, 100]", p[q]);
    size_t bytes;
    if (!sc__mul_size(n, sizeof(double), &bytes))
        return sc__fail(ctx, SC_RANGE, "percentiles: %zu values overflow", n);
    double *a = sc__alloc(ctx, bytes);
    if (!a)
        return SC_OUT_OF_MEMORY;
    for (int q = 0; q < count; q++) {
        memcpy(a, v, bytes); /* selection reorders: start each from the values */
        double rank = p[q] / 100.0 * (double)(n - 1);
        size_t k = (size_t)floor(rank);
        if (k >= n - 1) {
            out[q] = hi;
            continue;
        }
        double t = rank - (double)k;
        sc__select(a, n, k);
        double x0 = a[k], x1 = sc__min_of(a + k + 1, n - k - 1);
        double diff = x1 - x0; /* numpy's lerp, exact at both ends */
        out[q] = t >= 0.5 ? x1 - diff * (1 - t) : x0 + diff * t;
    }
    sc__free(ctx, a);
    return SC_OK;
}
