/* sc_scene_session.c -- sculpting a scene: one session per patch, all
 * adding into one image.
 *
 * tau (or T) is additive over patches (Observation 2), so every patch
 * session's view accumulates into one shared plane: an edit of patch p
 * adds dP * w there and nothing else has to be summed again.  A batch is
 * split by patch, every part is checked before anything changes, the
 * parts are applied in patch order with their journals, and a failure in
 * part q rolls back q - 1 .. 0 in reverse order (each journal restores
 * what it saw first, so the nested undo is exact).  Shading is kept per
 * patch (each session re-casts its own touched rays) and merged, per
 * pixel of the dirty rectangle, into the nearest hit. */
#include "splinecast_scene.h"

#include "sc_internal.h"
#include "sc_parallel.h"
#include "sc_scene_internal.h"
#include "sc_session_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

struct sc_scene_session {
    sc_context *ctx;
    sc_session_opts opts;
    int n;
    sc_session **patch;
    sc_rect *seen;     /* per patch: the pixels whose ray meets its domain
                          (bounding box); outside it the patch has no hit */
    int *near;         /* scratch: the patches whose box meets a rectangle */
    sc__view_planes *near_planes; /* and their view planes */
    int32_t w, h;
    double *value;                /* tau or T, shared by the patch sessions */
    double *alpha;
    double *z, *normal, *shade;   /* nearest hit, with shading */
    /* batch scratch: the edits grouped by patch, their numbers in the
     * caller's batch, and per patch where its group starts and its count
     * of changes */
    sc_edit *grouped;
    size_t *order, cap;
    size_t *start, *nchanges;
    uint64_t edits;
    sc_progress_fn progress; /* of edits (sc_scene_session_set_progress) */
    void *progress_user;
    sc__scene_session_color *color; /* sc_scene_session_set_color; NULL: off */
    double **colors; /* the scene's colour volumes, copied: 3 a patch (NULLs: none);
                        NULL when no patch has one */
};

void sc_scene_session_destroy(sc_scene_session *ss)
{
    if (!ss)
        return;
    sc_context *ctx = ss->ctx;
    sc__scene_session_color_free(ss->color);
    for (int k = 0; ss->colors && k < 3 * ss->n; k++)
        sc__free(ctx, ss->colors[k]);
    sc__free(ctx, ss->colors);
    for (int p = 0; p < ss->n && ss->patch; p++)
        sc_session_destroy(ss->patch[p]);
    double *planes[] = {ss->value, ss->alpha, ss->z, ss->normal, ss->shade};
    for (int p = 0; p < 5; p++)
        sc__free(ctx, planes[p]);
    sc__free(ctx, ss->patch);
    sc__free(ctx, ss->seen);
    sc__free(ctx, ss->near);
    sc__free(ctx, ss->near_planes);
    sc__free(ctx, ss->grouped);
    sc__free(ctx, ss->order);
    sc__free(ctx, ss->start);
    sc__free(ctx, ss->nchanges);
    sc__free(ctx, ss);
}

/* The nearest hit over patches, on [x0, x1) x [y0, y1); ties go to the
 * lower patch, as in sc_scene_render.  Only the patches whose rays meet
 * the rectangle are looked at (a scene of many small patches). */
static void sc__merge_shading(sc_scene_session *ss, int32_t x0, int32_t y0, int32_t x1, int32_t y1)
{
    int m = 0;
    for (int p = 0; p < ss->n; p++) {
        const sc_rect *r = &ss->seen[p];
        if (r->x0 < x1 && x0 < r->x1 && r->y0 < y1 && y0 < r->y1)
            ss->near[m++] = p; /* in patch order: ties still go to the lower */
    }
    for (int k = 0; k < m; k++)
        sc__session_view_planes(ss->patch[ss->near[k]], 0, &ss->near_planes[k]);
    for (int32_t y = y0; y < y1; y++)
        for (int32_t x = x0; x < x1; x++) {
            size_t px = (size_t)y * ss->w + x;
            const sc__view_planes *best = NULL;
            for (int k = 0; k < m; k++) {
                const sc__view_planes *v = &ss->near_planes[k];
                if (v->z[px] < INFINITY && (!best || v->z[px] < best->z[px]))
                    best = v;
            }
            ss->z[px] = best ? best->z[px] : INFINITY;
            ss->shade[px] = best ? best->shade[px] : 0.0;
            for (int c = 0; c < 3; c++)
                ss->normal[3 * px + c] = best ? best->normal[3 * px + c] : 0.0;
        }
}

/* The shared planes, before the patch sessions (ss->w, ss->h set). */
static sc_status sc__scene_session_planes(sc_scene_session *ss)
{
    sc_context *ctx = ss->ctx;
    size_t np = (size_t)ss->w * ss->h;
    ss->value = sc__alloc(ctx, np * sizeof(double));
    ss->alpha = sc__calloc(ctx, np, sizeof(double));
    ss->start = sc__calloc(ctx, (size_t)ss->n + 1, sizeof *ss->start);
    ss->nchanges = sc__calloc(ctx, (size_t)ss->n, sizeof *ss->nchanges);
    ss->seen = sc__calloc(ctx, (size_t)ss->n, sizeof *ss->seen);
    ss->near = sc__calloc(ctx, (size_t)ss->n, sizeof *ss->near);
    ss->near_planes = sc__calloc(ctx, (size_t)ss->n, sizeof *ss->near_planes);
    if (ss->opts.shading) {
        ss->z = sc__alloc(ctx, np * sizeof(double));
        ss->normal = sc__alloc(ctx, 3 * np * sizeof(double));
        ss->shade = sc__alloc(ctx, np * sizeof(double));
    }
    if (!ss->value || !ss->alpha || !ss->start || !ss->nchanges || !ss->seen || !ss->near ||
        !ss->near_planes ||
        (ss->opts.shading && (!ss->z || !ss->normal || !ss->shade)))
        return SC_OUT_OF_MEMORY;
    for (size_t x = 0; x < np; x++)
        ss->value[x] = ss->opts.mode == SC_UPDATE_TAU ? 0.0 : 1.0;
    return SC_OK;
}

/* Patch p's session has its initial image: add it into the shared planes
 * and let the session add into them from now on (its own planes go, so
 * that a scene of many patches holds one image, not one a patch). */
static void sc__scene_session_take(sc_scene_session *ss, int p)
{
    size_t np = (size_t)ss->w * ss->h;
    sc__view_planes planes;
    sc__session_view_planes(ss->patch[p], 0, &planes);
    const sc__view_planes *v = &planes;
    sc_rect r = {INT32_MAX, INT32_MAX, INT32_MIN, INT32_MIN};
    for (size_t x = 0; x < np; x++) {
        ss->value[x] = ss->opts.mode == SC_UPDATE_TAU ? ss->value[x] + v->tau[x]
                                                      : ss->value[x] * v->T[x];
        ss->alpha[x] = v->alpha[x] > ss->alpha[x] ? v->alpha[x] : ss->alpha[x];
        if (v->alpha[x] > 0) {
            int32_t col = (int32_t)(x % (size_t)ss->w), row = (int32_t)(x / (size_t)ss->w);
            r.x0 = col < r.x0 ? col : r.x0;
            r.x1 = col + 1 > r.x1 ? col + 1 : r.x1;
            r.y0 = row < r.y0 ? row : r.y0;
            r.y1 = row + 1 > r.y1 ? row + 1 : r.y1;
        }
    }
    ss->seen[p] = r; /* empty (x0 > x1) if no ray meets the patch */
    sc__session_share_value(ss->patch[p], ss->value);
}

static sc_status sc__scene_session_new(sc_context *ctx, const sc_scene *scene,
                                       const sc_session_opts *opts, sc_scene_session **out)
{
    *out = NULL;
    if (!ctx || !scene)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "scene session: context or scene is NULL");
    int n = sc_scene_patch_count(scene);
    if (n == 0)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "scene session: the scene is empty");
    sc_scene_session *ss = sc__calloc(ctx, 1, sizeof *ss);
    if (!ss)
        return SC_OUT_OF_MEMORY;
    ss->ctx = ctx;
    ss->n = n;
    sc_session_opts_init(&ss->opts);
    sc_status opts_st = sc__opts_take(ctx, "scene session options", opts, &ss->opts,
                                      sizeof ss->opts);
    if (opts_st != SC_OK) {
        sc__free(ctx, ss);
        return opts_st;
    }
    if (!(ss->patch = sc__calloc(ctx, (size_t)n, sizeof *ss->patch))) {
        sc__free(ctx, ss);
        return SC_OUT_OF_MEMORY;
    }
    *out = ss;
    return SC_OK;
}

/* Prefix the context's message with the patch it is about. */
static sc_status sc__patch_fail(sc_context *ctx, int patch, sc_status st)
{
    const char *msg = NULL;
    sc_context_error(ctx, &msg);
    char copy[512];
    snprintf(copy, sizeof copy, "%s", msg ? msg : sc_status_string(st));
    return sc__fail(ctx, st, "patch %d: %s", patch, copy);
}

/* Copies of the scene's colour volumes (for colour without a transfer
 * function; edits change the density, not them). */
static sc_status sc__scene_session_colors(sc_scene_session *ss, const sc_scene *scene)
{
    int any = 0;
    for (int p = 0; p < ss->n; p++)
        any |= sc_scene_patch_has_color(scene, p);
    if (!any)
        return SC_OK;
    if (!(ss->colors = sc__calloc(ss->ctx, 3 * (size_t)ss->n, sizeof *ss->colors)))
        return sc__fail(ss->ctx, SC_OUT_OF_MEMORY, "scene session: out of memory");
    for (int p = 0; p < ss->n; p++) {
        const sc_volume *rgb[3];
        sc__scene_patch_color(scene, p, rgb);
        for (int c = 0; c < 3 && rgb[0]; c++) {
            sc_volume_desc d;
            sc_volume_get_desc(rgb[c], &d);
            size_t m = (size_t)d.dims[0] * d.dims[1] * d.dims[2];
            if (!(ss->colors[3 * p + c] = sc__alloc(ss->ctx, m * sizeof(double))))
                return sc__fail(ss->ctx, SC_OUT_OF_MEMORY,
                                "scene session: out of memory for patch %d's colour volume", p);
            memcpy(ss->colors[3 * p + c], d.coeffs, m * sizeof(double));
        }
    }
    return SC_OK;
}

/* Both kinds: on store (its patch stores, its camera), or storeless for
 * cam.  Each patch session hands its planes over as soon as it is made. */
static sc_status sc__scene_session_open(sc_context *ctx, const sc_scene *scene,
                                        const sc_session_opts *opts, sc_scene_store *store,
                                        const sc_camera *cam, sc_scene_session **out)
{
    sc_scene_session *ss;
    sc_status st = sc__scene_session_new(ctx, scene, opts, &ss);
    if (st == SC_OK && store && (st = sc_scene_store_check(store, scene)) == SC_OK) {
        sc_store_info in;
        sc_store_get_info(sc_scene_store_patch(store, 0), &in);
        ss->w = in.camera.width;
        ss->h = in.camera.height;
    } else if (st == SC_OK) {
        ss->w = cam->info.width;
        ss->h = cam->info.height;
    }
    if (st == SC_OK)
        st = sc__scene_session_planes(ss);
    if (st == SC_OK)
        st = sc__scene_session_colors(ss, scene);
    /* each patch's initial render reports its share of the whole */
    sc__progress_span pr = {NULL, NULL, 0.0, 1.0};
    sc_session_opts po;
    memset(&po, 0, sizeof po);
    if (ss) { /* NULL when creating it failed */
        po = ss->opts;
        if (ss->opts.progress) {
            pr = (sc__progress_span){ss->opts.progress, ss->opts.progress_user, 0.0,
                                     1.0 / ss->n};
            po.progress = sc__progress_span_report;
            po.progress_user = &pr;
        }
    }
    for (int p = 0; p < (ss ? ss->n : 0) && st == SC_OK; p++) {
        const sc_volume *vol = sc_scene_patch(scene, p);
        pr.base = (double)p / ss->n;
        if (store) {
            sc_volume_desc vd;
            sc_volume_get_desc(vol, &vd);
            st = sc_session_create(ctx, sc_scene_store_patch(store, p), vd.coeffs, &po,
                                   &ss->patch[p]);
        } else {
            st = sc_session_create_storeless(ctx, vol, cam, &po, &ss->patch[p]);
        }
        if (st != SC_OK)
            st = sc__patch_fail(ctx, p, st);
        else
            sc__scene_session_take(ss, p);
    }
    if (st == SC_OK && ss->opts.shading)
        sc__merge_shading(ss, 0, 0, ss->w, ss->h);
    if (st != SC_OK) {
        sc_scene_session_destroy(ss);
        return st;
    }
    *out = ss;
    return SC_OK;
}

sc_status sc_scene_session_create(sc_context *ctx, sc_scene_store *store, const sc_scene *scene,
                                  const sc_session_opts *opts, sc_scene_session **out)
{
    if (!out)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "scene session: out is NULL");
    *out = NULL;
    if (!store)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "scene session: store is NULL");
    return sc__scene_session_open(ctx, scene, opts, store, NULL, out);
}

sc_status sc_scene_session_create_storeless(sc_context *ctx, const sc_scene *scene,
                                            const sc_camera *cam, const sc_session_opts *opts,
                                            sc_scene_session **out)
{
    if (!out)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "scene session: out is NULL");
    *out = NULL;
    if (!cam)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "scene session: camera is NULL");
    return sc__scene_session_open(ctx, scene, opts, NULL, cam, out);
}

/* Per-patch views of one batch: patch p's edits, their numbers in the
 * caller's batch (NULL: their own), their count.  On the stack for
 * scenes of up to 64 patches. */
typedef struct sc__parts {
    const sc_edit **edits;
    const size_t **order;
    size_t *n;
    const sc_edit *edits_s[64];
    const size_t *order_s[64];
    size_t n_s[64];
    void *heap;
} sc__parts;

static sc_status sc__parts_init(sc_context *ctx, sc__parts *pt, int n)
{
    pt->heap = NULL;
    pt->edits = pt->edits_s;
    pt->order = pt->order_s;
    pt->n = pt->n_s;
    if (n > 64) {
        if (!(pt->heap = sc__alloc(ctx, (size_t)n * (2 * sizeof(void *) + sizeof(size_t)))))
            return SC_OUT_OF_MEMORY;
        pt->edits = pt->heap;
        pt->order = (const size_t **)(pt->edits + n);
        pt->n = (size_t *)(pt->order + n);
    }
    for (int p = 0; p < n; p++) {
        pt->edits[p] = NULL;
        pt->order[p] = NULL;
        pt->n[p] = 0;
    }
    return SC_OK;
}

/* Apply the per-patch batches of pt as one atomic batch. */
static sc_status sc__scene_batch(sc_scene_session *ss, const sc__parts *pt, sc_rect *dirty)
{
    sc_context *ctx = ss->ctx;
    int parts = 0;
    for (int p = 0; p < ss->n; p++) {
        ss->nchanges[p] = 0;
        if (!pt->n[p])
            continue;
        sc_status st = sc__session_prepare(ss->patch[p], pt->edits[p], pt->n[p], pt->order[p],
                                           &ss->nchanges[p]);
        if (st != SC_OK)
            return sc__patch_fail(ctx, p, st);
        parts += ss->nchanges[p] > 0;
    }
    if (parts == 0)
        return SC_OK;
    /* one progress for the batch: every patch's footprints, by their
     * changes, then (with shading) every patch's shading */
    size_t all = 0, sofar = 0;
    for (int p = 0; p < ss->n; p++)
        all += ss->nchanges[p];
    const double A = ss->opts.shading ? 0.5 : 1.0;
    for (int p = 0; p < ss->n; p++) {
        if (!ss->nchanges[p])
            continue;
        double f0 = (double)sofar / (double)all, f = (double)ss->nchanges[p] / (double)all;
        sc__session_batch_spans(ss->patch[p], ss->progress, ss->progress_user, A * f0, A * f,
                                A + (1 - A) * f0, (1 - A) * f);
        sofar += ss->nchanges[p];
    }
    for (int p = 0; p < ss->n; p++) {
        if (!ss->nchanges[p])
            continue;
        /* (colour reads every touched ray from the journal: kept even for
         * one coefficient) */
        sc_status st = sc__session_apply(ss->patch[p], ss->nchanges[p], parts == 1 && !ss->color);
        if (st != SC_OK) {
            for (int q = p - 1; q >= 0; q--)
                if (ss->nchanges[q])
                    sc__session_rollback(ss->patch[q]);
            return sc__patch_fail(ctx, p, st);
        }
    }
    for (int p = 0; p < ss->n; p++) {
        if (!ss->nchanges[p])
            continue;
        sc_status st = sc__session_commit(ss->patch[p], ss->nchanges[p]);
        if (st != SC_OK) { /* patch p has undone its commit: undo the earlier
                              ones', then every applied patch's pixels */
            for (int q = p - 1; q >= 0; q--)
                if (ss->nchanges[q])
                    sc__session_uncommit(ss->patch[q], ss->nchanges[q]);
            for (int q = ss->n - 1; q >= 0; q--)
                if (ss->nchanges[q])
                    sc__session_rollback(ss->patch[q]);
            return sc__patch_fail(ctx, p, st);
        }
    }
    sc_rect d = {INT32_MAX, INT32_MAX, INT32_MIN, INT32_MIN};
    for (int p = 0; p < ss->n; p++) {
        if (!ss->nchanges[p])
            continue;
        sc__view_planes planes;
        sc__session_view_planes(ss->patch[p], 0, &planes);
        const sc_rect *r = &planes.dirty;
        if (r->x0 < r->x1) {
            d.x0 = r->x0 < d.x0 ? r->x0 : d.x0;
            d.y0 = r->y0 < d.y0 ? r->y0 : d.y0;
            d.x1 = r->x1 > d.x1 ? r->x1 : d.x1;
            d.y1 = r->y1 > d.y1 ? r->y1 : d.y1;
        }
    }
    ss->edits++;
    if (ss->color)
        sc__scene_session_color_update(ss->color, ss->patch, ss->n, ss->nchanges);
    if (d.x0 < d.x1) {
        if (ss->opts.shading)
            sc__merge_shading(ss, d.x0, d.y0, d.x1, d.y1);
        if (dirty)
            *dirty = d;
    }
    if (ss->progress)
        ss->progress(ss->progress_user, 1.0); /* done: too late to cancel */
    return SC_OK;
}

void sc_scene_session_set_progress(sc_scene_session *ss, sc_progress_fn progress, void *user)
{
    if (!ss)
        return;
    ss->progress = progress;
    ss->progress_user = user;
}

sc_status sc_scene_session_edit(sc_scene_session *ss, const sc_scene_edit *edits, size_t n,
                                sc_rect *dirty)
{
    if (!ss)
        return SC_INVALID_ARGUMENT;
    sc_context *ctx = ss->ctx;
    if (dirty)
        dirty->x0 = dirty->y0 = dirty->x1 = dirty->y1 = 0;
    if (n && !edits)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "edit: edits is NULL");
    int same = 1; /* every edit in one patch: no grouping, numbers as given */
    for (size_t e = 0; e < n; e++) {
        if (edits[e].patch < 0 || edits[e].patch >= ss->n)
            return sc__fail(ctx, SC_RANGE, "edit %zu: patch %d of a scene of %d patches", e,
                            edits[e].patch, ss->n);
        same &= edits[e].patch == edits[0].patch;
    }
    if (n > ss->cap) {
        sc_edit *g = sc__alloc(ctx, n * sizeof *g);
        size_t *o = sc__alloc(ctx, n * sizeof *o);
        if (!g || !o) {
            sc__free(ctx, g);
            sc__free(ctx, o);
            return SC_OUT_OF_MEMORY;
        }
        sc__free(ctx, ss->grouped);
        sc__free(ctx, ss->order);
        ss->grouped = g;
        ss->order = o;
        ss->cap = n;
    }
    sc__parts pt;
    if (sc__parts_init(ctx, &pt, ss->n) != SC_OK)
        return SC_OUT_OF_MEMORY;
    if (same) {
        for (size_t e = 0; e < n; e++)
            ss->grouped[e] = (sc_edit){edits[e].op, edits[e].i, edits[e].j, edits[e].k,
                                       edits[e].value};
        if (n) {
            pt.edits[edits[0].patch] = ss->grouped;
            pt.n[edits[0].patch] = n;
        }
    } else {
        /* a stable counting sort by patch: edits of one coefficient keep
         * their order */
        size_t *start = ss->start;
        memset(start, 0, ((size_t)ss->n + 1) * sizeof *start);
        for (size_t e = 0; e < n; e++)
            start[edits[e].patch + 1]++;
        for (int p = 0; p < ss->n; p++)
            start[p + 1] += start[p];
        for (size_t e = 0; e < n; e++) {
            size_t at = start[edits[e].patch]++;
            ss->grouped[at] = (sc_edit){edits[e].op, edits[e].i, edits[e].j, edits[e].k,
                                        edits[e].value};
            ss->order[at] = e;
        }
        /* start[p] is now where patch p + 1 begins */
        for (int p = 0; p < ss->n; p++) {
            size_t b = p ? start[p - 1] : 0;
            pt.edits[p] = ss->grouped + b;
            pt.order[p] = ss->order + b;
            pt.n[p] = start[p] - b;
        }
    }
    sc_status st = sc__scene_batch(ss, &pt, dirty);
    sc__free(ctx, pt.heap);
    return st;
}

sc_status sc_scene_session_brush(sc_scene_session *ss, const sc_brush *brush, sc_rect *dirty)
{
    if (!ss)
        return SC_INVALID_ARGUMENT;
    sc_context *ctx = ss->ctx;
    if (dirty)
        dirty->x0 = dirty->y0 = dirty->x1 = dirty->y1 = 0;
    sc__parts pt;
    if (sc__parts_init(ctx, &pt, ss->n) != SC_OK)
        return SC_OUT_OF_MEMORY;
    sc_status st = SC_OK;
    /* each patch turns the world-space brush into edits of its own
     * coefficients (the first refuses a bad brush, naming why) */
    for (int p = 0; p < ss->n && st == SC_OK; p++) {
        st = sc__brush_edits(ss->patch[p], brush, &pt.n[p]);
        pt.edits[p] = sc__session_edits(ss->patch[p]);
    }
    if (st == SC_OK)
        st = sc__scene_batch(ss, &pt, dirty);
    sc__free(ctx, pt.heap);
    return st;
}

sc_status sc_scene_session_image(const sc_scene_session *ss, sc_image *img)
{
    if (!ss || !img)
        return SC_INVALID_ARGUMENT;
    if (img->w != ss->w || img->h != ss->h)
        return sc__fail(ss->ctx, SC_INVALID_ARGUMENT,
                        "scene session image: image is %dx%d, the view %dx%d", (int)img->w,
                        (int)img->h, (int)ss->w, (int)ss->h);
    size_t np = (size_t)ss->w * ss->h;
    if (ss->opts.mode == SC_UPDATE_TAU)
        memcpy(img->tau, ss->value, np * sizeof(double));
    else
        for (size_t p = 0; p < np; p++)
            img->tau[p] = ss->value[p] > 0 ? -log(ss->value[p]) / ss->opts.sigma : INFINITY;
    memcpy(img->alpha, ss->alpha, np * sizeof(double));
    img->has_shading = ss->opts.shading;
    if (ss->opts.shading) {
        memcpy(img->z, ss->z, np * sizeof(double));
        memcpy(img->normal, ss->normal, 3 * np * sizeof(double));
        memcpy(img->shade, ss->shade, np * sizeof(double));
    }
    return SC_OK;
}

void sc_scene_session_size(const sc_scene_session *ss, int32_t *width, int32_t *height)
{
    *width = ss->w;
    *height = ss->h;
}

int sc_scene_session_patch_count(const sc_scene_session *ss) { return ss->n; }

const double *sc_scene_session_coeffs(const sc_scene_session *ss, int patch, size_t *count)
{
    if (patch < 0 || patch >= ss->n) {
        if (count)
            *count = 0;
        return NULL;
    }
    const sc_session *s = ss->patch[patch];
    if (count)
        *count = (size_t)s->n[0] * s->n[1] * s->n[2];
    return sc_session_coeffs(s);
}

sc_status sc_scene_session_set_color(sc_scene_session *ss, const sc_color_opts *opts)
{
    if (!ss)
        return SC_INVALID_ARGUMENT;
    sc__scene_session_color *c = NULL;
    if (opts) {
        sc_status st = sc__scene_session_color_make(ss->ctx, ss->patch, ss->n, ss->colors, opts, &c);
        if (st != SC_OK)
            return st;
    }
    sc__scene_session_color_free(ss->color);
    ss->color = c;
    return SC_OK;
}

sc_status sc_scene_session_color(const sc_scene_session *ss, const sc_rect *rect, double *rgba,
                                 double *err)
{
    if (!ss)
        return SC_INVALID_ARGUMENT;
    if (!ss->color)
        return sc__fail(ss->ctx, SC_INVALID_ARGUMENT,
                        "scene session color: the session has no colour "
                        "(sc_scene_session_set_color)");
    return sc__scene_session_color_read(ss->color, rect, rgba, err);
}

void sc_scene_session_get_stats(const sc_scene_session *ss, sc_session_stats *st)
{
    memset(st, 0, sizeof *st);
    for (int p = 0; p < ss->n; p++) {
        sc_session_stats one;
        sc_session_get_stats(ss->patch[p], &one);
        st->coefficients += one.coefficients;
        st->entries += one.entries;
        st->recast += one.recast;
    }
    st->edits = ss->edits;
}
