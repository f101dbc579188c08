/* sc_fit.c -- interpolating coefficients by the B-spline's recursive
 * filter (see splinecast_fit.h).
 *
 * Along one axis a line s[0..n) becomes c by, with the pole z and the gain
 * (1 - z)(1 - 1/z):
 *   c+[0] = sum_k z^k s~[k]   (s~ the whole-sample mirror extension)
 *   c+[k] = gain s[k] + z c+[k-1]
 *   c[n-1] = z / (z^2 - 1) (c+[n-1] + z c+[n-2])
 *   c[k] = z (c[k+1] - c+[k])
 * Lines along the contiguous axis run one at a time; along the other two,
 * a whole row of lines runs at once (the recursion steps over rows, the
 * inner loop over the contiguous axis vectorises and streams). */
#include "splinecast_fit.h"

#include "sc_internal.h"

#include <float.h>
#include <math.h>
#include <pthread.h>
#include <string.h>

void sc_fit_opts_init_sized(sc_fit_opts *opts, size_t size)
{
    sc_fit_opts d;
    memset(&d, 0, sizeof d);
    d.order[0] = d.order[1] = d.order[2] = 4;
    sc__opts_init_sized(opts, size, &d, sizeof d);
}

/* The pole of the interpolating filter of order o (0: none, c = s). */
static double sc__pole(int o)
{
    return o == 4 ? sqrt(3.0) - 2.0 : o == 3 ? sqrt(8.0) - 3.0 : 0.0;
}

sc_status sc_fit_layout_make(sc_context *ctx, const int32_t samples[3], const int32_t order[3],
                             sc_fit_layout *out)
{
    memset(out, 0, sizeof *out);
    size_t total = 1;
    for (int a = 0; a < 3; a++) {
        int o = order[a];
        if (o < 1 || o > 4)
            return sc__fail(ctx, SC_INVALID_ARGUMENT, "fit: order %d on axis %d: orders are 1..4",
                            o, a);
        int need = o == 2 || o == 4 ? 2 : 1;
        if (samples[a] < need)
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "fit: %d sample%s on axis %d: order %d needs at least %d", samples[a],
                            samples[a] == 1 ? "" : "s", a, o, need);
        out->samples[a] = samples[a];
        out->order[a] = o;
        out->pad[a] = o >= 3 ? 1 : 0;
        out->shift[a] = out->pad[a] + 0.5 * o;
        if (samples[a] > INT32_MAX - 2)
            return sc__fail(ctx, SC_RANGE, "fit: %d samples on axis %d is too many", samples[a], a);
        out->dims[a] = samples[a] + 2 * out->pad[a];
        if (!sc__mul_size(total, (size_t)out->dims[a], &total) || total > SIZE_MAX / 8)
            return sc__fail(ctx, SC_RANGE, "fit: a %dx%dx%d mesh is too large", out->dims[0],
                            out->dims[1], out->dims[2]);
    }
    return SC_OK;
}

void sc_fit_placement(const sc_fit_layout *L, const double affine[12], double placement[12])
{
    static const double id[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    const double *m = affine ? affine : id;
    for (int r = 0; r < 3; r++) {
        double b = m[4 * r + 3];
        for (int c = 0; c < 3; c++) {
            placement[4 * r + c] = m[4 * r + c];
            b -= m[4 * r + c] * L->shift[c];
        }
        placement[4 * r + 3] = b;
    }
}

/* Terms of the causal start sum: beyond them |z|^k is below half an ulp. */
static size_t sc__horizon(double z)
{
    return (size_t)ceil(log(DBL_EPSILON / 4) / log(fabs(z)));
}

/* ---- one axis ------------------------------------------------------- */

typedef struct sc__fit_job {
    double *c;             /* the mesh */
    const sc_fit_layout *L;
    ptrdiff_t stride[3];   /* of the mesh, in elements */
    int axis;
    double z, gain;
    size_t horizon;
    int64_t nunits;        /* units of work: planes (axes 0, 1) or lines (axis 2) */
    int64_t next;          /* next unit to take (under lock) */
    int64_t done;
    int cancel;
    pthread_mutex_t lock;
    double *scratch[64];   /* one row buffer per thread (axes 0, 1) */
} sc__fit_job;

/* Up to 8 lines along the contiguous axis, m of them, line l at p + l ls:
 * the same steps as sc__filter_line, interleaved, so that the 8
 * recursions (each a chain of dependent multiply-adds) overlap. */
#define SC__LINES 8
static void sc__filter_lines(double *p, ptrdiff_t ls, int m, size_t n, double z, double gain,
                             size_t horizon)
{
    double acc[SC__LINES];
    for (int l = 0; l < m; l++)
        acc[l] = 0;
    if (horizon < n) {
        double zk = 1;
        for (size_t k = 0; k < horizon; k++, zk *= z)
            for (int l = 0; l < m; l++)
                acc[l] += zk * p[l * ls + (ptrdiff_t)k];
    } else {
        size_t period = 2 * n - 2;
        double zk = 1;
        for (size_t k = 0; k < period; k++, zk *= z) {
            ptrdiff_t at = (ptrdiff_t)(k < n ? k : period - k);
            for (int l = 0; l < m; l++)
                acc[l] += zk * p[l * ls + at];
        }
        for (int l = 0; l < m; l++)
            acc[l] /= 1 - zk;
    }
    for (int l = 0; l < m; l++)
        p[l * ls] = acc[l] = gain * acc[l];
    for (size_t k = 1; k < n; k++)
        for (int l = 0; l < m; l++) {
            double *q = p + l * ls + (ptrdiff_t)k;
            *q = acc[l] = gain * *q + z * acc[l];
        }
    const double f = z / (z * z - 1);
    for (int l = 0; l < m; l++) {
        double *q = p + l * ls + (ptrdiff_t)(n - 1);
        *q = acc[l] = f * (*q + z * q[-1]);
    }
    for (size_t k = n - 1; k-- > 0;)
        for (int l = 0; l < m; l++) {
            double *q = p + l * ls + (ptrdiff_t)k;
            *q = acc[l] = z * (acc[l] - *q);
        }
}

/* A plane of lines along axis a (0 or 1): rows r = 0..n-1 at base + r *
 * rs, each row m contiguous values.  acc holds m doubles. */
static void sc__filter_rows(double *base, ptrdiff_t rs, size_t n, size_t m, double z,
                            double gain, size_t horizon, double *acc)
{
    memset(acc, 0, m * sizeof *acc);
    if (horizon < n) {
        double zk = 1;
        for (size_t k = 0; k < horizon; k++, zk *= z) {
            const double *row = base + (ptrdiff_t)k * rs;
            for (size_t x = 0; x < m; x++)
                acc[x] += zk * row[x];
        }
    } else {
        size_t period = 2 * n - 2;
        double zk = 1;
        for (size_t k = 0; k < period; k++, zk *= z) {
            const double *row = base + (ptrdiff_t)(k < n ? k : period - k) * rs;
            for (size_t x = 0; x < m; x++)
                acc[x] += zk * row[x];
        }
        double inv = 1 / (1 - zk);
        for (size_t x = 0; x < m; x++)
            acc[x] *= inv;
    }
    double *row0 = base;
    for (size_t x = 0; x < m; x++)
        row0[x] = gain * acc[x];
    for (size_t k = 1; k < n; k++) {
        double *row = base + (ptrdiff_t)k * rs;
        const double *up = row - rs;
        for (size_t x = 0; x < m; x++)
            row[x] = gain * row[x] + z * up[x];
    }
    double *last = base + (ptrdiff_t)(n - 1) * rs, *before = last - rs;
    const double f = z / (z * z - 1);
    for (size_t x = 0; x < m; x++)
        last[x] = f * (last[x] + z * before[x]);
    for (size_t k = n - 1; k-- > 0;) {
        double *row = base + (ptrdiff_t)k * rs;
        const double *down = row + rs;
        for (size_t x = 0; x < m; x++)
            row[x] = z * (down[x] - row[x]);
    }
}

/* One unit: for axes 0 and 1, the plane of lines at one index of the other
 * non-contiguous axis; for axis 2, one line. */
static void sc__fit_unit(sc__fit_job *J, int64_t u, double *acc)
{
    const sc_fit_layout *L = J->L;
    const int32_t *pad = L->pad, *n = L->samples;
    if (J->axis == 2) { /* unit u: up to 8 lines of row i */
        int64_t per = (n[1] + SC__LINES - 1) / SC__LINES;
        int64_t i = u / per, j = u % per * SC__LINES;
        int m = n[1] - j < SC__LINES ? (int)(n[1] - j) : SC__LINES;
        double *p = J->c + (i + pad[0]) * J->stride[0] + (j + pad[1]) * J->stride[1] + pad[2];
        sc__filter_lines(p, J->stride[1], m, (size_t)n[2], J->z, J->gain, J->horizon);
        return;
    }
    int other = J->axis == 0 ? 1 : 0;
    double *base = J->c + (u + pad[other]) * J->stride[other] + pad[J->axis] * J->stride[J->axis] +
                   pad[2];
    sc__filter_rows(base, J->stride[J->axis], (size_t)n[J->axis], (size_t)n[2], J->z, J->gain,
                    J->horizon, acc);
}

typedef struct sc__fit_worker {
    sc__fit_job *job;
    int id;
} sc__fit_worker;

static void *sc__fit_work(void *arg)
{
    sc__fit_worker *w = arg;
    sc__fit_job *J = w->job;
    for (;;) {
        pthread_mutex_lock(&J->lock);
        int64_t u = J->cancel ? J->nunits : J->next++;
        pthread_mutex_unlock(&J->lock);
        if (u >= J->nunits)
            break;
        sc__fit_unit(J, u, J->scratch[w->id]);
        pthread_mutex_lock(&J->lock);
        J->done++;
        pthread_mutex_unlock(&J->lock);
    }
    return NULL;
}

/* Mirror the coefficients into the pads of axis a (over the whole extent of
 * the other axes): c[-1] = c[1], c[n] = c[n-2] (c[0] for n = 1). */
static void sc__fill_pads(double *c, const sc_fit_layout *L, const ptrdiff_t st[3], int a)
{
    if (!L->pad[a])
        return;
    int b = a == 0 ? 1 : 0, d = a == 2 ? 1 : 2; /* the other two axes */
    int32_t n = L->samples[a], p = L->pad[a];
    int32_t lo_src = n > 1 ? p + 1 : p, hi_src = n > 1 ? p + n - 2 : p;
    for (int32_t x = 0; x < L->dims[b]; x++)
        for (int32_t y = 0; y < L->dims[d]; y++) {
            double *line = c + x * st[b] + y * st[d];
            line[(p - 1) * st[a]] = line[lo_src * st[a]];
            line[(p + n) * st[a]] = line[hi_src * st[a]];
        }
}

sc_status sc_fit_inplace(sc_context *ctx, double *coeffs, const sc_fit_layout *L,
                         const sc_fit_opts *opts)
{
    return sc__fit_inplace(ctx, coeffs, L, opts, 1);
}

sc_status sc__fit_inplace(sc_context *ctx, double *coeffs, const sc_fit_layout *L,
                          const sc_fit_opts *opts, int check_finite)
{
    if (!coeffs || !L)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "fit: NULL argument");
    sc_fit_opts defaults;
    sc_fit_opts_init(&defaults);
    sc_status opts_st = sc__opts_take(ctx, "fit options", opts, &defaults, sizeof defaults);
    if (opts_st != SC_OK)
        return opts_st;
    opts = &defaults;
    const ptrdiff_t st[3] = {(ptrdiff_t)L->dims[1] * L->dims[2], L->dims[2], 1};
    const int32_t *n = L->samples, *pad = L->pad;
    /* every sample finite: the filter would spread a NaN over its lines */
    for (int32_t i = 0; check_finite && i < n[0]; i++)
        for (int32_t j = 0; j < n[1]; j++) {
            const double *row = coeffs + (i + pad[0]) * st[0] + (j + pad[1]) * st[1] + pad[2];
            for (int32_t k = 0; k < n[2]; k++)
                if (!isfinite(row[k]))
                    return sc__fail(ctx, SC_INVALID_ARGUMENT,
                                    "fit: sample (%d, %d, %d) is %s", (int)i, (int)j, (int)k,
                                    isnan(row[k]) ? "NaN" : "infinite");
        }
    int nthreads = opts->threads > 0 ? opts->threads : sc__cpu_count();
    if (nthreads > 64)
        nthreads = 64;
    int axes = 0;
    for (int a = 0; a < 3; a++)
        axes += L->order[a] >= 3 && n[a] > 1;
    int axes_done = 0;
    sc_status status = SC_OK;
    for (int a = 0; a < 3 && status == SC_OK; a++) {
        if (L->order[a] < 3 || n[a] == 1)
            continue; /* orders 1 and 2 interpolate with c = s */
        sc__fit_job J;
        memset(&J, 0, sizeof J);
        J.c = coeffs;
        J.L = L;
        memcpy(J.stride, st, sizeof st);
        J.axis = a;
        J.z = sc__pole(L->order[a]);
        J.gain = (1 - J.z) * (1 - 1 / J.z);
        J.horizon = sc__horizon(J.z);
        J.nunits = a == 2 ? (int64_t)n[0] * ((n[1] + SC__LINES - 1) / SC__LINES)
                          : (int64_t)n[a == 0 ? 1 : 0];
        int nt = J.nunits < nthreads ? (int)J.nunits : nthreads;
        if (nt < 1)
            nt = 1;
        for (int t = 0; t < nt; t++)
            if (a != 2 && !(J.scratch[t] = sc__alloc(ctx, (size_t)n[2] * sizeof(double)))) {
                for (int u = 0; u < t; u++)
                    sc__free(ctx, J.scratch[u]);
                return SC_OUT_OF_MEMORY;
            }
        pthread_mutex_init(&J.lock, NULL);
        pthread_t tid[64];
        sc__fit_worker w[64];
        int started = 0;
        for (int t = 1; t < nt; t++) {
            w[t].job = &J;
            w[t].id = t;
            if (pthread_create(&tid[started], NULL, sc__fit_work, &w[t]) != 0)
                break;
            started++;
        }
        /* the calling thread works too, and alone reports progress */
        for (;;) {
            pthread_mutex_lock(&J.lock);
            int64_t u = J.cancel ? J.nunits : J.next++;
            pthread_mutex_unlock(&J.lock);
            if (u >= J.nunits)
                break;
            sc__fit_unit(&J, u, J.scratch[0]);
            pthread_mutex_lock(&J.lock);
            double f = (axes_done + (double)++J.done / (double)J.nunits) / axes;
            pthread_mutex_unlock(&J.lock);
            if (opts->progress && !opts->progress(opts->progress_user, f)) {
                pthread_mutex_lock(&J.lock);
                J.cancel = 1;
                pthread_mutex_unlock(&J.lock);
            }
        }
        for (int t = 0; t < started; t++)
            pthread_join(tid[t], NULL);
        pthread_mutex_destroy(&J.lock);
        for (int t = 0; t < nt; t++)
            sc__free(ctx, J.scratch[t]);
        if (J.cancel)
            status = sc__fail(ctx, SC_CANCELLED, "fit: cancelled by the progress callback");
        axes_done++;
    }
    if (status != SC_OK)
        return status;
    for (int a = 0; a < 3; a++)
        sc__fill_pads(coeffs, L, st, a);
    if (opts->progress)
        opts->progress(opts->progress_user, 1.0);
    return SC_OK;
}

sc_status sc_fit(sc_context *ctx, const double *samples, const int32_t n[3],
                 const sc_fit_opts *opts, double **coeffs, sc_fit_layout *layout)
{
    if (!samples || !n || !coeffs || !layout)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "fit: NULL argument");
    *coeffs = NULL;
    sc_fit_opts defaults;
    sc_fit_opts_init(&defaults);
    sc_status opts_st = sc__opts_take(ctx, "fit options", opts, &defaults, sizeof defaults);
    if (opts_st != SC_OK)
        return opts_st;
    opts = &defaults;
    sc_status st = sc_fit_layout_make(ctx, n, opts->order, layout);
    if (st != SC_OK)
        return st;
    const int32_t *d = layout->dims, *p = layout->pad;
    double *c = sc__calloc(ctx, (size_t)d[0] * d[1] * d[2], sizeof *c);
    if (!c)
        return SC_OUT_OF_MEMORY;
    for (int32_t i = 0; i < n[0]; i++)
        for (int32_t j = 0; j < n[1]; j++)
            memcpy(c + ((size_t)(i + p[0]) * d[1] + (size_t)(j + p[1])) * d[2] + p[2],
                   samples + ((size_t)i * n[1] + j) * n[2], (size_t)n[2] * sizeof *c);
    if ((st = sc_fit_inplace(ctx, c, layout, opts)) != SC_OK) {
        sc__free(ctx, c);
        return st;
    }
    *coeffs = c;
    return SC_OK;
}
