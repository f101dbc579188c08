/* sc_store_render.c -- the full render from a store: tau = base + sum over
 * every stored entry of P_c * qv * delta.
 *
 * Pages are split into a fixed number of groups, each summed into its own
 * image, and the images are added in group order: every pixel sums the
 * same terms in the same order whatever the thread count, so the image is
 * bit-identical for any number of threads.  Each page is read once, into
 * a buffer the thread reuses (not through the cache); a coefficient that
 * is 0 is skipped without touching its weights. */
#include "sc_store_internal.h"

#include "sc_parallel.h"
#include "sc_traverse.h"

#include <math.h>
#include <string.h>

/* Pages are split into a fixed number of groups (contiguous page ranges),
 * each summed into its own image by whichever thread takes it, and the
 * images are added in group order: the same terms in the same order
 * whatever the thread count. */
#define SC__GROUPS 4

typedef struct sc__srender {
    sc_store *s;
    const double *coeffs;
    uint64_t first, count; /* the pages summed */
    double *acc[SC__GROUPS];
    unsigned char **buf; /* a reused page buffer per worker */
    size_t *cap;
} sc__srender;

/* A full render reads every page once, so it streams them through one
 * reused buffer per worker rather than through the cache.  Task g sums
 * group g's pages, in page order, into acc[g]. */
static sc_status sc__srender_group(void *p, size_t g, int worker)
{
    sc__srender *job = p;
    sc_store *s = job->s;
    const uint64_t np = job->count;
    for (uint64_t page = job->first + np * g / SC__GROUPS;
         page < job->first + np * (g + 1) / SC__GROUPS; page++) {
        sc__page pg;
        sc_status st = sc__page_load(s, s->ctx, page, &job->buf[worker], &job->cap[worker], &pg);
        if (st != SC_OK)
            return st;
        sc__page_accumulate(s, &pg, job->coeffs, job->acc[g]);
    }
    return SC_OK;
}

/* s->alpha, computed on first use: 1 where the pixel's ray meets D.
 * coeffs only complete the volume description (alpha does not depend on
 * them). */
static sc_status sc__store_alpha(sc_store *s, const double *coeffs)
{
    pthread_mutex_lock(&s->alpha_lock);
    sc_status st = SC_OK;
    if (!s->alpha) {
        sc_volume_desc d;
        sc_store_volume_desc(s, &d);
        d.coeffs = coeffs;
        d.copy_coeffs = 0;
        sc_volume *vol = NULL;
        sc_camera *cam = NULL;
        const sc_camera_info *ci = &s->info.camera;
        unsigned char *a = sc__alloc(s->ctx, (size_t)ci->width * ci->height);
        if (!a)
            st = SC_OUT_OF_MEMORY;
        if (st == SC_OK)
            st = sc_volume_create(s->ctx, &d, &vol);
        if (st == SC_OK)
            st = sc_store_camera(s, &cam);
        for (int32_t r = 0; st == SC_OK && r < ci->height; r++)
            for (int32_t c = 0; c < ci->width; c++) {
                double org[3], dir[3], smin;
                sc__ray ray;
                sc_camera_pixel_ray(cam, c, r, org, dir, &smin);
                a[(size_t)r * ci->width + c] = sc__ray_setup(vol, org, dir, smin, &ray) == 1;
            }
        if (st == SC_OK)
            s->alpha = a;
        else
            sc__free(s->ctx, a);
        sc_camera_destroy(cam);
        sc_volume_destroy(vol);
    }
    pthread_mutex_unlock(&s->alpha_lock);
    return st;
}

/* A table store's full render is the exact direct render of its view:
 * as fast as summing pages, and exact where a table interpolates. */
static sc_status sc__table_store_render(sc_store *s, const double *coeffs, int threads,
                                        sc_progress_fn progress, void *progress_user,
                                        sc_image *img)
{
    sc_volume_desc d;
    sc_store_volume_desc(s, &d);
    d.coeffs = coeffs;
    d.copy_coeffs = 0;
    sc_volume *vol = NULL;
    sc_status st = sc_volume_create(s->ctx, &d, &vol);
    if (st != SC_OK)
        return st;
    sc_render_opts ro;
    sc_render_opts_init(&ro);
    ro.threads = threads;
    ro.progress = progress;
    ro.progress_user = progress_user;
    st = sc_render(vol, s->geom_cam, &ro, img);
    sc_volume_destroy(vol);
    return st;
}

static sc_status sc__pages_sum(sc_store *s, const double *coeffs, uint64_t first, uint64_t count,
                               int threads, sc_progress_fn progress, void *progress_user,
                               double *acc);

sc_status sc_store_render(sc_store *s, const double *coeffs, int threads, sc_image *img)
{
    return sc__store_render_progress(s, coeffs, threads, NULL, NULL, img);
}

sc_status sc__store_render_progress(sc_store *s, const double *coeffs, int threads,
                                    sc_progress_fn progress, void *progress_user,
                                    sc_image *img)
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

    if (s->table)
        return sc__table_store_render(s, coeffs, threads, progress, progress_user, img);
    sc_status st = sc__store_alpha(s, coeffs);
    if (st != SC_OK)
        return st;
    size_t np = (size_t)ci->width * ci->height;
    double *tau = sc__alloc(ctx, np * sizeof *tau);
    if (!tau)
        return SC_OUT_OF_MEMORY;
    if (s->base)
        memcpy(tau, s->base, np * sizeof *tau);
    else
        memset(tau, 0, np * sizeof *tau);

    st = sc__pages_sum(s, coeffs, 0, s->info.page_count, threads, progress, progress_user, tau);
    if (st == SC_OK) {
        memcpy(img->tau, tau, np * sizeof *tau);
        for (size_t x = 0; x < np; x++)
            img->alpha[x] = s->alpha[x];
        img->has_shading = 0;
    }
    sc__free(ctx, tau);
    return st;
}

/* The pages' sums added into acc (np pixels), grouped as a full render
 * groups them, the groups added in order. */
static sc_status sc__pages_sum(sc_store *s, const double *coeffs, uint64_t first, uint64_t count,
                               int threads, sc_progress_fn progress, void *progress_user,
                               double *acc)
{
    sc_context *ctx = s->ctx;
    size_t np = (size_t)s->info.camera.width * s->info.camera.height;
    sc__srender job;
    memset(&job, 0, sizeof job);
    job.s = s;
    job.coeffs = coeffs;
    job.first = first;
    job.count = count;
    sc_status st = SC_OK;
    int workers = sc__parallel_workers(threads, SC__GROUPS);
    for (int g = 0; g < SC__GROUPS; g++)
        if (!(job.acc[g] = sc__calloc(ctx, np, sizeof(double))))
            st = SC_OUT_OF_MEMORY;
    if (!(job.buf = sc__calloc(ctx, (size_t)workers, sizeof *job.buf)) ||
        !(job.cap = sc__calloc(ctx, (size_t)workers, sizeof *job.cap)))
        st = SC_OUT_OF_MEMORY;
    if (st == SC_OK) {
        sc__parallel par = {SC__GROUPS, threads, sc__srender_group, &job, progress,
                            progress_user, "store render"};
        st = sc__parallel_for(ctx, &par);
    }
    for (int w = 0; job.buf && w < workers; w++)
        sc__free(ctx, job.buf[w]);
    sc__free(ctx, job.buf);
    sc__free(ctx, job.cap);
    for (int g = 0; g < SC__GROUPS && st == SC_OK; g++)
        for (size_t x = 0; x < np; x++)
            acc[x] += job.acc[g][x];
    for (int g = 0; g < SC__GROUPS; g++)
        sc__free(ctx, job.acc[g]);
    return st;
}

sc_status sc_store_render_pages(sc_store *s, const double *coeffs, uint64_t first,
                                uint64_t count, int with_base, int threads, double *tau,
                                double *alpha)
{
    if (!s)
        return SC_INVALID_ARGUMENT;
    sc_context *ctx = s->ctx;
    if (!coeffs || !tau)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "store render pages: coefficients or output is "
                                                  "NULL");
    if (s->table)
        return sc__fail(ctx, SC_INVALID_ARGUMENT,
                        "store render pages: a table store has no pages (render it whole, or "
                        "directly)");
    if (first > s->info.page_count || count > s->info.page_count - first)
        return sc__fail(ctx, SC_RANGE, "store render pages: pages %llu..+%llu of %llu",
                        (unsigned long long)first, (unsigned long long)count,
                        (unsigned long long)s->info.page_count);
    if (threads < 0)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "store render pages: thread count %d is "
                                                  "negative", threads);
    size_t np = (size_t)s->info.camera.width * s->info.camera.height;
    if (alpha) {
        sc_status st = sc__store_alpha(s, coeffs);
        if (st != SC_OK)
            return st;
        for (size_t x = 0; x < np; x++)
            alpha[x] = s->alpha[x];
    }
    if (with_base && s->base) {
        const int32_t *n = s->info.dims;
        if (sc__baked_crc(n, s->grid.lo, s->grid.hi, coeffs) != s->baked_crc)
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "store render pages: the coefficients outside the editable region "
                            "differ from those baked into the store's base image");
        memcpy(tau, s->base, np * sizeof *tau);
    } else {
        memset(tau, 0, np * sizeof *tau);
    }
    return sc__pages_sum(s, coeffs, first, count, threads, NULL, NULL, tau);
}
