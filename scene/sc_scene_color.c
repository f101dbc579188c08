/* sc_scene_color.c -- scenes in colour (sc_scene_render_color): each
 * ray's chords in the patches it crosses, integrated front to back, each
 * from the light the nearer ones left (emission and absorption depend on
 * the order along the ray, unlike tau).  Where the domains of patches
 * share a volume, their q add there (as their tau does), and the chords
 * of such patches that share a span of the ray are integrated as one
 * (sc__color_chords): the scene's q is the sum, its colour the map of the
 * sum.  Scene sessions keep one sc__scene_color and integrate again the
 * rays an edit touched. */
#include "splinecast_scene.h"

#include "sc_color.h"
#include "sc_internal.h"
#include "sc_parallel.h"
#include "sc_scene_internal.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

/* The 8 corners of v's placed domain. */
static void sc__domain_corners(const sc_volume *v, double c[8][3])
{
    for (int k = 0; k < 8; k++) {
        double p[3] = {k & 1 ? v->hi[0] : v->lo[0], k & 2 ? v->hi[1] : v->lo[1],
                       k & 4 ? v->hi[2] : v->lo[2]};
        for (int r = 0; r < 3; r++)
            c[k][r] = v->A[3 * r] * p[0] + v->A[3 * r + 1] * p[1] + v->A[3 * r + 2] * p[2] +
                      v->b[r];
    }
}

static void sc__cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* Whether the placed domains of a and b share a volume (touching faces,
 * edges or corners do not): two parallelepipeds are apart exactly when
 * one of their faces' normals or one cross product of an edge of each
 * separates their corners (the separating axis theorem), here with a
 * margin of 1e-9 of their extent along it for rounding. */
static int sc__domains_overlap(const sc_volume *a, const sc_volume *b)
{
    double ca[8][3], cb[8][3], ea[3][3], eb[3][3], axes[15][3];
    sc__domain_corners(a, ca);
    sc__domain_corners(b, cb);
    for (int e = 0; e < 3; e++)
        for (int r = 0; r < 3; r++) { /* edge e: corner 0 to corner 1 << e */
            ea[e][r] = ca[1 << e][r] - ca[0][r];
            eb[e][r] = cb[1 << e][r] - cb[0][r];
        }
    int n = 0;
    for (int e = 0; e < 3; e++) {
        sc__cross(ea[(e + 1) % 3], ea[(e + 2) % 3], axes[n++]);
        sc__cross(eb[(e + 1) % 3], eb[(e + 2) % 3], axes[n++]);
    }
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            sc__cross(ea[i], eb[j], axes[n++]);
    for (int k = 0; k < n; k++) {
        const double *x = axes[k];
        double len = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        if (!(len > 0))
            continue; /* parallel edges: no axis */
        double alo = INFINITY, ahi = -INFINITY, blo = INFINITY, bhi = -INFINITY;
        for (int c = 0; c < 8; c++) {
            double pa = (ca[c][0] * x[0] + ca[c][1] * x[1] + ca[c][2] * x[2]) / len;
            double pb = (cb[c][0] * x[0] + cb[c][1] * x[1] + cb[c][2] * x[2]) / len;
            alo = pa < alo ? pa : alo, ahi = pa > ahi ? pa : ahi;
            blo = pb < blo ? pb : blo, bhi = pb > bhi ? pb : bhi;
        }
        double lo = alo < blo ? alo : blo, hi = ahi > bhi ? ahi : bhi;
        double margin = 1e-9 * (hi - lo);
        if (ahi <= blo + margin || bhi <= alo + margin)
            return 0;
    }
    return 1;
}

struct sc__scene_color {
    const sc_scene *s;
    sc_context *ctx;
    sc__color_field *fields; /* one a patch */
    int n, embree, workers, threads;
    sc_progress_fn progress;
    void *progress_user;
    int *lists;                /* a candidate per patch, per worker */
    sc_scene_interval *chords; /* a chord per patch, per worker */
    /* patches whose domains overlap: npairs pairs; patch p's partners are
     * partner[partner_off[p] .. partner_off[p + 1]) */
    size_t npairs;
    size_t *partner_off;
    int *partner;
    int group_cap; /* the most patches one group of chords can hold */
    const sc__color_field **group; /* group_cap a worker */
    sc__color_member *members;     /* group_cap a worker */
};

sc_status sc__scene_color_make(const sc_scene *s, const sc_color_opts *opts, sc_ray_setup setup,
                               int own, sc__scene_color **out)
{
    *out = NULL;
    sc_context *ctx = sc__scene_context(s);
    const int n = sc_scene_patch_count(s);
    if (!n)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "scene color: the scene is empty");
    sc_color_opts o;
    sc_color_opts_init(&o);
    sc_status st = sc__opts_take(ctx, "scene color options", opts, &o, sizeof o);
    if (st != SC_OK)
        return st;
    if (o.color[0] || o.color[1] || o.color[2])
        return sc__fail(ctx, SC_UNSUPPORTED,
                        "scene color: a colour volume is one volume's mesh: give each patch its "
                        "own (sc_scene_set_patch_color) and no transfer function");
    for (int p = 0; p < n && !o.transfer; p++)
        if (!sc_scene_patch_has_color(s, p))
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "scene color: no transfer function, and patch %d has no colour "
                            "volume (sc_scene_set_patch_color)", p);
    /* the pairs whose domains overlap, the world boxes first: most pairs
     * of a large scene are apart there */
    double *box = sc__alloc(ctx, (size_t)n * 6 * sizeof *box);
    if (!box)
        return sc__fail(ctx, SC_OUT_OF_MEMORY, "scene color: out of memory for %d patches", n);
    for (int a = 0; a < n; a++)
        sc_volume_domain_box(sc_scene_patch(s, a), NULL, NULL, box + 6 * a, box + 6 * a + 3);
    int *pairs = NULL; /* (a, b), a < b */
    size_t npairs = 0, cap = 0;
    for (int a = 0; a < n && st == SC_OK; a++) {
        st = sc_volume_check_coeffs(sc_scene_patch(s, a));
        for (int b = a + 1; b < n && st == SC_OK; b++) {
            const double *p = box + 6 * a, *q = box + 6 * b;
            int apart = 0;
            for (int k = 0; k < 3; k++)
                apart |= p[3 + k] <= q[k] || q[3 + k] <= p[k];
            if (apart || !sc__domains_overlap(sc_scene_patch(s, a), sc_scene_patch(s, b)))
                continue;
            if (npairs == cap) {
                cap = cap ? 2 * cap : 16;
                int *g = sc__alloc(ctx, 2 * cap * sizeof *g);
                if (!g) {
                    st = sc__fail(ctx, SC_OUT_OF_MEMORY,
                                  "scene color: out of memory for the overlapping pairs");
                    break;
                }
                if (npairs)
                    memcpy(g, pairs, 2 * npairs * sizeof *g);
                sc__free(ctx, pairs);
                pairs = g;
            }
            pairs[2 * npairs] = a, pairs[2 * npairs + 1] = b;
            npairs++;
        }
    }
    sc__free(ctx, box);
    if (st == SC_OK && npairs && !o.transfer)
        st = sc__fail(ctx, SC_UNSUPPORTED,
                      "scene color: patches %d and %d overlap (their placed domains share a "
                      "volume); with colour volumes patches may touch but not overlap (a "
                      "transfer function takes the map of their summed q)", pairs[0], pairs[1]);
    if (st != SC_OK) {
        sc__free(ctx, pairs);
        return st;
    }
    int embree = 0;
    if ((st = sc__scene_ray_setup(s, setup, "scene color", &embree)) != SC_OK) {
        sc__free(ctx, pairs);
        return st;
    }
    sc__scene_color *c = sc__calloc(ctx, 1, sizeof *c);
    if (!c) {
        sc__free(ctx, pairs);
        return sc__fail(ctx, SC_OUT_OF_MEMORY, "scene color: out of memory");
    }
    c->s = s, c->ctx = ctx, c->n = n, c->embree = embree, c->threads = o.threads;
    c->npairs = npairs;
    c->progress = o.progress, c->progress_user = o.progress_user;
    /* as many workers as any call can have (a host's executor's included) */
    c->workers = sc__parallel_workers(o.threads, SIZE_MAX);
    c->fields = sc__calloc(ctx, (size_t)n, sizeof *c->fields);
    c->lists = sc__alloc(ctx, (size_t)c->workers * (size_t)n * sizeof *c->lists);
    c->chords = sc__alloc(ctx, (size_t)c->workers * (size_t)n * sizeof *c->chords);
    if (npairs) {
        /* each patch's partners; a group of overlapping chords holds at most
         * npairs + 1 patches (each joins through a pair) */
        c->group_cap = npairs + 1 < (size_t)n ? (int)npairs + 1 : n;
        c->partner_off = sc__calloc(ctx, (size_t)n + 1, sizeof *c->partner_off);
        c->partner = sc__alloc(ctx, 2 * npairs * sizeof *c->partner);
        c->group = sc__alloc(ctx, (size_t)c->workers * c->group_cap * sizeof *c->group);
        c->members = sc__alloc(ctx, (size_t)c->workers * c->group_cap * sizeof *c->members);
        if (c->partner_off && c->partner) {
            for (size_t k = 0; k < 2 * npairs; k++)
                c->partner_off[pairs[k] + 1]++;
            for (int p = 0; p < n; p++)
                c->partner_off[p + 1] += c->partner_off[p];
            size_t *fill = sc__alloc(ctx, (size_t)n * sizeof *fill);
            if (fill) {
                memcpy(fill, c->partner_off, (size_t)n * sizeof *fill);
                for (size_t k = 0; k < npairs; k++) {
                    int a = pairs[2 * k], b = pairs[2 * k + 1];
                    c->partner[fill[a]++] = b;
                    c->partner[fill[b]++] = a;
                }
                sc__free(ctx, fill);
            } else {
                sc__free(ctx, c->partner);
                c->partner = NULL;
            }
        }
    }
    sc__free(ctx, pairs);
    if (!c->fields || !c->lists || !c->chords ||
        (npairs && (!c->partner_off || !c->partner || !c->group || !c->members)))
        st = sc__fail(ctx, SC_OUT_OF_MEMORY, "scene color: out of memory for %d patches", n);
    for (int p = 0; p < n && st == SC_OK; p++) {
        sc_color_opts po = o; /* (no transfer function: the patch's colour volume) */
        if (!o.transfer)
            sc__scene_patch_color(s, p, po.color);
        st = sc__color_field_make(sc_scene_patch(s, p), &po, own, &c->fields[p]);
    }
    /* a ray may stop once what is left cannot matter: what any patch
     * farther on can emit bounds it (one map: every field's already) */
    double cmax = 0;
    for (int p = 0; p < n && st == SC_OK; p++)
        cmax = c->fields[p].cmax > cmax ? c->fields[p].cmax : cmax;
    for (int p = 0; p < n && st == SC_OK; p++)
        c->fields[p].tail += cmax - c->fields[p].cmax;
    if (st != SC_OK) {
        sc__scene_color_free(c);
        return st;
    }
    *out = c;
    return SC_OK;
}

void sc__scene_color_free(sc__scene_color *c)
{
    if (!c)
        return;
    for (int p = 0; c->fields && p < c->n; p++)
        sc__color_field_free(&c->fields[p]);
    sc__free(c->ctx, c->fields);
    sc__free(c->ctx, c->lists);
    sc__free(c->ctx, c->chords);
    sc__free(c->ctx, c->partner_off);
    sc__free(c->ctx, c->partner);
    sc__free(c->ctx, c->group);
    sc__free(c->ctx, c->members);
    sc__free(c->ctx, c);
}

void sc__scene_color_refresh(sc__scene_color *c, int patch, const int32_t lo[3],
                             const int32_t hi[3])
{
    sc__color_field_refresh(&c->fields[patch], lo, hi);
}

/* Whether chord j's patch overlaps the patch of one of chords k..j-1. */
static int sc__joins(const sc__scene_color *c, const sc_scene_interval *chords, size_t k,
                     size_t j)
{
    int pj = chords[j].patch;
    for (size_t i = k; i < j; i++)
        for (size_t x = c->partner_off[pj]; x < c->partner_off[pj + 1]; x++)
            if (c->partner[x] == chords[i].patch)
                return 1;
    return 0;
}

/* One pixel: every chord of its ray, by entry, from the nearer ones'
 * light. */
static void sc__scene_color_one(const sc__scene_color *c, const sc_camera *cam, int worker,
                                int32_t col, int32_t row, double out[4], double *err)
{
    int *list = c->lists + (size_t)worker * (size_t)c->n;
    sc_scene_interval *chords = c->chords + (size_t)worker * (size_t)c->n;
    double o[3], d[3], smin;
    sc_camera_pixel_ray(cam, col, row, o, d, &smin);
    size_t m = sc__scene_chords(c->s, c->embree, o, d, smin, list, chords, (size_t)c->n);
    sc__color_state st = {{0, 0, 0}, 0, 0};
    int stopped = 0;
    /* by entry: a chord that meets the one before it only where their
     * domains touch (rounding, or a ray in a shared face) follows it; one
     * that shares a span with a chord before it in a patch its domain
     * overlaps joins their group, integrated as one */
    for (size_t k = 0; k < m && !stopped;) {
        size_t j = k + 1;
        double end = chords[k].s1;
        while (c->npairs && j < m &&
               chords[j].s0 < end - 1e-9 * (fabs(end) + (end - chords[k].s0)) &&
               sc__joins(c, chords, k, j)) {
            end = chords[j].s1 > end ? chords[j].s1 : end;
            j++;
        }
        if (j == k + 1) {
            stopped = sc__color_chord(&c->fields[chords[k].patch], o, d, smin, &st);
        } else {
            const sc__color_field **g = c->group + (size_t)worker * c->group_cap;
            int ng = 0;
            for (size_t i = k; i < j && ng < c->group_cap; i++)
                g[ng++] = &c->fields[chords[i].patch];
            stopped = sc__color_chords(g, ng, c->members + (size_t)worker * c->group_cap, o, d,
                                       smin, &st);
        }
        k = j;
    }
    /* (sigma, the map and the background are every field's) */
    sc__color_out(&c->fields[0], &st, stopped, out, err);
}

typedef struct sc__scene_color_job {
    const sc__scene_color *c;
    const sc_camera *cam;
    double *rgba, *err;
    int32_t w;
    const int64_t *pixels; /* NULL: every row */
    size_t n;
} sc__scene_color_job;

#define SC__SCENE_COLOR_CHUNK 64

static sc_status sc__scene_color_task(void *p, size_t task, int worker)
{
    const sc__scene_color_job *job = p;
    if (!job->pixels) { /* task: a row */
        for (int32_t col = 0; col < job->w; col++) {
            size_t px = task * (size_t)job->w + (size_t)col;
            sc__scene_color_one(job->c, job->cam, worker, col, (int32_t)task, job->rgba + 4 * px,
                                job->err ? job->err + px : NULL);
        }
        return SC_OK;
    }
    size_t end = (task + 1) * SC__SCENE_COLOR_CHUNK;
    end = end < job->n ? end : job->n;
    for (size_t i = task * SC__SCENE_COLOR_CHUNK; i < end; i++) {
        int64_t x = job->pixels[i];
        sc__scene_color_one(job->c, job->cam, worker, (int32_t)(x % job->w),
                            (int32_t)(x / job->w), job->rgba + 4 * x, job->err ? job->err + x : NULL);
    }
    return SC_OK;
}

sc_status sc__scene_color_pixels(const sc__scene_color *c, const sc_camera *cam,
                                 const int64_t *pixels, size_t n, int report, double *rgba,
                                 double *err)
{
    sc_camera_info ci;
    sc_camera_get_info(cam, &ci);
    sc__scene_color_job job = {c, cam, rgba, err, ci.width, pixels, n};
    size_t tasks = pixels ? (n + SC__SCENE_COLOR_CHUNK - 1) / SC__SCENE_COLOR_CHUNK
                          : (size_t)ci.height;
    sc__parallel par = {tasks, c->threads, sc__scene_color_task, &job,
                        report ? c->progress : NULL, report ? c->progress_user : NULL,
                        "scene color"};
    sc_status st = sc__parallel_for(c->ctx, &par);
    if (st != SC_OK && !report) { /* no thread to be had: here, then */
        for (size_t t = 0; t < tasks; t++)
            sc__scene_color_task(&job, t, 0);
        st = SC_OK;
    }
    return st;
}

sc_status sc_scene_render_color(const sc_scene *s, const sc_camera *cam,
                                const sc_color_opts *opts, sc_ray_setup setup, double *rgba,
                                double *err)
{
    if (!s || !cam || !opts || !rgba)
        return sc__fail(s ? sc__scene_context(s) : NULL, SC_INVALID_ARGUMENT,
                        "scene color: scene, camera, options or output is NULL");
    sc__scene_color *c;
    sc_status st = sc__scene_color_make(s, opts, setup, 0, &c);
    if (st != SC_OK)
        return st;
    st = sc__scene_color_pixels(c, cam, NULL, 0, 1, rgba, err);
    sc__scene_color_free(c);
    return st;
}
