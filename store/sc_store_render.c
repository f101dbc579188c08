/* sc_store_render.c -- the full render from a store: tau = base + sum over
 * every stored entry of P_c * qv * delta.
 *
 * Threads split the image into interleaved bands of rows, and each walks
 * all pages in order, adding only the runs in its rows: every pixel sums
 * the same terms in the same order whatever the thread count, so the
 * image is bit-identical for any number of threads.  Pages stream through
 * the cache; a coefficient that is 0 is skipped without touching its
 * weights. */
#include "sc_store_internal.h"

#include "sc_traverse.h"

#include <math.h>
#include <string.h>

#define SC__BAND 8 /* rows per band */

typedef struct sc__srender {
    sc_store *s;
    const double *coeffs;
    double *tau;
    int nthreads;
    pthread_mutex_t lock;
    sc_status st;
} sc__srender;

typedef struct sc__srender_arg {
    sc__srender *job;
    int t;
} sc__srender_arg;

static void sc__add_run(double *t, const unsigned char *w, int32_t len, double f, int wide)
{
    if (wide)
        for (int32_t x = 0; x < len; x++)
            t[x] += f * (double)((uint32_t)w[2 * x] | (uint32_t)w[2 * x + 1] << 8);
    else
        for (int32_t x = 0; x < len; x++)
            t[x] += f * (double)w[x];
}

static void *sc__srender_worker(void *p)
{
    sc__srender_arg *arg = p;
    sc__srender *job = arg->job;
    sc_store *s = job->s;
    const int32_t W = s->info.camera.width;
    const int32_t *n = s->info.dims;
    const int T = job->nthreads, me = arg->t;
    for (uint64_t page = 0; page < s->info.page_count; page++) {
        const sc__page *pg;
        sc_status st = sc__cache_get(s->cache, page, &pg);
        if (st != SC_OK) {
            pthread_mutex_lock(&job->lock);
            if (job->st == SC_OK)
                job->st = st;
            pthread_mutex_unlock(&job->lock);
            return NULL;
        }
        uint32_t c = 0;
        for (int32_t i = pg->c0[0]; i < pg->c1[0]; i++)
            for (int32_t j = pg->c0[1]; j < pg->c1[1]; j++) {
                const double *P = job->coeffs + ((int64_t)i * n[1] + j) * n[2];
                for (int32_t k = pg->c0[2]; k < pg->c1[2]; k++, c++) {
                    double f = P[k] * pg->delta;
                    if (f == 0)
                        continue;
                    sc__rec_iter it;
                    sc__row row;
                    sc__rec_begin(&it, pg, c, s->wide);
                    while (sc__rec_next(&it, &row))
                        if ((row.row / SC__BAND) % T == me)
                            sc__add_run(job->tau + (int64_t)row.row * W + row.col0, row.w,
                                        row.len, f, s->wide);
                }
            }
        sc__cache_put(s->cache, pg);
        pthread_mutex_lock(&job->lock);
        int stop = job->st != SC_OK;
        pthread_mutex_unlock(&job->lock);
        if (stop)
            return NULL;
    }
    return NULL;
}

sc_status sc_store_render(sc_store *s, const double *coeffs, int threads, sc_image *img)
{
    if (!s)
        return SC_INVALID_ARGUMENT;
    sc_context *ctx = s->ctx;
    if (!coeffs || !img)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "store render: coefficients or image is NULL");
    const sc_camera_info *ci = &s->info.camera;
    if (img->w != ci->width || img->h != ci->height)
        return sc__fail(ctx, SC_INVALID_ARGUMENT,
                        "store render: image is %dx%d but the store's view is %dx%d", (int)img->w,
                        (int)img->h, (int)ci->width, (int)ci->height);
    if (threads < 0)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "store render: thread count %d is negative",
                        threads);
    const int32_t *n = s->info.dims;
    size_t count = (size_t)n[0] * n[1] * n[2];
    for (size_t c = 0; c < count; c++)
        if (!isfinite(coeffs[c]))
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "store render: coefficient (%zu, %zu, %zu) is not finite",
                            c / ((size_t)n[1] * n[2]), c / n[2] % n[1], c % n[2]);
    if (s->info.has_base && sc__baked_crc(n, s->grid.lo, s->grid.hi, coeffs) != s->baked_crc)
        return sc__fail(ctx, SC_INVALID_ARGUMENT,
                        "store render: the coefficients outside the editable region differ from "
                        "those baked into the store's base image");

    /* alpha: which rays meet D (geometry only). */
    sc_volume_desc d;
    sc_store_volume_desc(s, &d);
    d.coeffs = coeffs;
    sc_volume *vol = NULL;
    sc_camera *cam = NULL;
    sc_status st = sc_volume_create(ctx, &d, &vol);
    if (st == SC_OK)
        st = sc_store_camera(s, &cam);
    if (st != SC_OK) {
        sc_volume_destroy(vol);
        return st;
    }
    size_t np = (size_t)ci->width * ci->height;
    double *tau = sc__alloc(ctx, np * sizeof *tau);
    if (!tau) {
        sc_camera_destroy(cam);
        sc_volume_destroy(vol);
        return SC_OUT_OF_MEMORY;
    }
    if (s->base)
        memcpy(tau, s->base, np * sizeof *tau);
    else
        memset(tau, 0, np * sizeof *tau);

    sc__srender job;
    memset(&job, 0, sizeof job);
    job.s = s;
    job.coeffs = coeffs;
    job.tau = tau;
    int T = threads ? threads : sc__cpu_count();
    int bands = (ci->height + SC__BAND - 1) / SC__BAND;
    T = T > bands ? bands : T;
    T = T > 64 ? 64 : T;
    job.nthreads = T;
    pthread_mutex_init(&job.lock, NULL);
    pthread_t workers[64];
    sc__srender_arg args[64];
    int started = 0;
    for (int t = 1; t < T; t++) {
        args[t].job = &job;
        args[t].t = t;
        if (pthread_create(&workers[started], NULL, sc__srender_worker, &args[t]) != 0)
            break;
        started++;
    }
    if (started != T - 1) {
        /* Bands are fixed by T: a missing thread's rows would be lost. */
        job.st = sc__fail(ctx, SC_OUT_OF_MEMORY, "store render: cannot start %d threads", T);
    } else {
        args[0].job = &job;
        args[0].t = 0;
        sc__srender_worker(&args[0]);
    }
    for (int t = 0; t < started; t++)
        pthread_join(workers[t], NULL);
    pthread_mutex_destroy(&job.lock);
    st = job.st;
    if (st == SC_OK) {
        memcpy(img->tau, tau, np * sizeof *tau);
        for (int32_t r = 0; r < ci->height; r++)
            for (int32_t c = 0; c < ci->width; c++) {
                double org[3], dir[3], smin;
                sc__ray ray;
                sc_camera_pixel_ray(cam, c, r, org, dir, &smin);
                img->alpha[(size_t)r * ci->width + c] =
                    sc__ray_setup(vol, org, dir, smin, &ray) == 1 ? 1.0 : 0.0;
            }
        img->has_shading = 0;
    }
    sc__free(ctx, tau);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    return st;
}
