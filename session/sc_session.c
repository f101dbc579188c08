/* sc_session.c -- sessions: the current coefficients and image, and the
 * Eq. 14 updater.
 *
 * An edit batch is checked whole, reduced to one change per coefficient,
 * and applied footprint by footprint: tau += dP * w on each pixel (or the
 * multiplicative T *= exp(-sigma dP w)).  The first time a batch touches a
 * pixel its old value goes into a journal; if reading a page fails
 * halfway, the journal puts every touched pixel back, and the
 * coefficients are only committed once all footprints are applied. */
#include "sc_session_internal.h"

#include "sc_parallel.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void sc_session_opts_init_sized(sc_session_opts *opts, size_t size)
{
    sc_session_opts d;
    memset(&d, 0, sizeof d);
    d.mode = SC_UPDATE_TAU;
    d.sigma = 1;
    sc_surface_init(&d.surface);
    sc__opts_init_sized(opts, size, &d, sizeof d);
}

static void sc__view_free(sc_context *ctx, sc__view *v)
{
    if (v->held)
        sc__cache_put(v->store->cache, v->held);
    sc_camera_destroy(v->cam);
    if (v->own_table)
        sc__fptable_destroy(v->table);
    if (v->own_fp_cam)
        sc_camera_destroy(v->fp_cam);
    double *planes[7] = {v->shared ? NULL : v->tau, v->shared ? NULL : v->T, v->alpha, v->z,
                         v->normal, v->shade, v->old_value};
    for (int p = 0; p < 7; p++)
        sc__free(ctx, planes[p]);
    sc__free(ctx, v->stamp);
    sc__free(ctx, v->touched);
    sc__free(ctx, v->undo);
    memset(v, 0, sizeof *v);
}

void sc_session_destroy(sc_session *s)
{
    if (!s)
        return;
    sc_context *ctx = s->ctx;
    sc__history_free(s);
    sc__color_free(s);
    for (int v = 0; v < s->nviews; v++)
        sc__view_free(ctx, &s->views[v]);
    sc_volume_destroy(s->vol);
    sc__free(ctx, s->changes);
    sc__free(ctx, s->edits);
    sc__builder_free(&s->bd);
    sc__free(ctx, s->wrow);
    sc__free(ctx, s);
}

static sc_status sc__session_check_opts(sc_context *ctx, const sc_session_opts *o)
{
    if (o->mode != SC_UPDATE_TAU && o->mode != SC_UPDATE_MULTIPLICATIVE)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "session: unknown update mode %d", (int)o->mode);
    if (!(o->sigma > 0) || !isfinite(o->sigma))
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "session: sigma %g must be positive", o->sigma);
    if (o->shading && sc_surface_check(ctx, "session", &o->surface) != SC_OK)
        return SC_INVALID_ARGUMENT;
    if (o->threads < 0)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "session: thread count %d is negative",
                        o->threads);
    if (o->table_nodes < -1 || o->table_nodes > 256)
        return sc__fail(ctx, SC_INVALID_ARGUMENT,
                        "session: %d table nodes a pixel (1..256, 0 the default, -1 no table)",
                        o->table_nodes);
    return SC_OK;
}

/* How a view's footprints are found: a table store's table (boundary
 * integrated in the store's view), a table of its own (an orthographic
 * storeless view), pages, or exact integration. */
static sc_status sc__view_footprints(sc_session *s, sc__view *v)
{
    sc_status st = SC_OK;
    if (v->store && v->store->table) {
        v->table = v->store->table;
        if ((st = sc_store_camera(v->store, &v->fp_cam)) == SC_OK)
            v->own_fp_cam = 1;
    } else if (!v->store) {
        v->fp_cam = v->cam;
        if (s->opts.table_nodes >= 0 && sc__fptable_applies(v->cam)) {
            int nodes = s->opts.table_nodes;
            st = sc__fptable_make(s->ctx, s->vol, v->cam, nodes, 4, s->opts.threads, &v->table);
            v->own_table = st == SC_OK;
        }
    }
    size_t need = v->table ? sc__fptable_scratch(v->table) : 0;
    if (st == SC_OK && need > s->wrow_cap) {
        double *w = sc__alloc(s->ctx, need * sizeof *w);
        if (!w)
            return SC_OUT_OF_MEMORY;
        sc__free(s->ctx, s->wrow);
        s->wrow = w;
        s->wrow_cap = need;
    }
    return st;
}

/* A view's planes and journal, and its initial image: tau from the store
 * (through its map) or a direct render, shading by ray casting. */
static sc_status sc__view_init(sc_session *s, sc__view *v)
{
    sc_context *ctx = s->ctx;
    size_t np = (size_t)v->w * v->h;
    v->alpha = sc__alloc(ctx, np * sizeof(double));
    double **value = s->opts.mode == SC_UPDATE_TAU ? &v->tau : &v->T;
    *value = sc__alloc(ctx, np * sizeof(double));
    if (s->opts.shading) {
        v->z = sc__alloc(ctx, np * sizeof(double));
        v->normal = sc__alloc(ctx, 3 * np * sizeof(double));
        v->shade = sc__alloc(ctx, np * sizeof(double));
    }
    if (!v->alpha || !*value ||
        (s->opts.shading && (!v->z || !v->normal || !v->shade)))
        return SC_OUT_OF_MEMORY;
    v->serial = 1;
    v->mirror = v->store ? sc__map_mirrors(&v->map) : 0;
    sc_status fst = sc__view_footprints(s, v);
    if (fst != SC_OK)
        return fst;
    sc_image *img = NULL, *st_img = NULL;
    sc_status st = sc_image_create(ctx, v->w, v->h, &img);
    const int direct = !v->store || s->opts.shading;
    /* the initial render's parts (a store render, a direct render, or
     * both) each report a share of [0, 1] */
    sc__progress_span ip = {s->opts.progress, s->opts.progress_user, 0.0,
                            v->store && direct ? 0.5 : 1.0};
    sc_progress_fn report = s->opts.progress ? sc__progress_span_report : NULL;
    if (st == SC_OK && v->store && (st = sc_image_create(ctx, v->w, v->h, &st_img)) == SC_OK)
        st = sc__store_render_view_progress(v->store, &v->map, s->vol->coeffs, s->opts.threads,
                                            report, &ip, st_img);
    sc_render_opts ro;
    sc_render_opts_init(&ro);
    ro.threads = s->opts.threads;
    ro.shading = s->opts.shading;
    ro.surface = s->opts.surface;
    ro.progress = report;
    ro.progress_user = &ip;
    ip.base = v->store ? 0.5 : 0.0;
    if (st == SC_OK && direct)
        st = sc_render(s->vol, v->cam, &ro, img);
    if (st == SC_OK) {
        const double *tau = v->store ? st_img->tau : img->tau;
        for (size_t p = 0; p < np; p++)
            (*value)[p] = s->opts.mode == SC_UPDATE_TAU ? tau[p] : exp(-s->opts.sigma * tau[p]);
        memcpy(v->alpha, v->store ? st_img->alpha : img->alpha, np * sizeof(double));
        if (s->opts.shading) {
            memcpy(v->z, img->z, np * sizeof(double));
            memcpy(v->normal, img->normal, 3 * np * sizeof(double));
            memcpy(v->shade, img->shade, np * sizeof(double));
        }
    }
    sc_image_destroy(st_img);
    sc_image_destroy(img);
    return st;
}

/* The store's editable box, mapped into the mesh's numbering, narrows the
 * session's. */
static void sc__narrow_editable(sc_session *s, const sc__view *v)
{
    sc_store_info in;
    sc_store_get_info(v->store, &in);
    for (int a = 0; a < 3; a++) {
        int b = v->map.perm[a];
        int32_t lo = in.editable_lo[b], hi = in.editable_hi[b];
        if (v->map.sign[a] < 0) {
            int32_t t = s->n[a] - hi;
            hi = s->n[a] - lo;
            lo = t;
        }
        s->lo[a] = lo > s->lo[a] ? lo : s->lo[a];
        s->hi[a] = hi < s->hi[a] ? hi : s->hi[a];
    }
}

sc_status sc_session_add_view(sc_session *s, sc_store *store, const sc_view_map *map, int *index)
{
    if (!s)
        return SC_INVALID_ARGUMENT;
    sc_context *ctx = s->ctx;
    if (!store)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "session: add view: store is NULL");
    if (s->nviews == SC__MAX_VIEWS)
        return sc__fail(ctx, SC_RANGE, "session: at most %d views", SC__MAX_VIEWS);
    sc_store_info in;
    sc_store_get_info(store, &in);
    /* Refused now rather than at the first edit of the largest page. */
    sc_cache_stats cs;
    sc_store_cache_stats(store, &cs);
    size_t largest = sc__cache_largest_page(store);
    if (largest > cs.budget)
        return sc__fail(ctx, SC_RANGE,
                        "session: the page cache budget of %zu bytes cannot hold the store's "
                        "largest page (%zu bytes): open the store with a budget of at least that",
                        cs.budget, largest);
    sc_volume_desc vd;
    sc_volume_get_desc(s->vol, &vd);
    for (int a = 0; a < 3; a++)
        if (in.dims[a] != vd.dims[a] || in.orders[a] != vd.order[a])
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "session: add view: the store's mesh %dx%dx%d (orders %d,%d,%d) is not "
                            "the session's %dx%dx%d (orders %d,%d,%d)",
                            in.dims[0], in.dims[1], in.dims[2], in.orders[0], in.orders[1],
                            in.orders[2], vd.dims[0], vd.dims[1], vd.dims[2], vd.order[0],
                            vd.order[1], vd.order[2]);
    if (in.domain != vd.domain || memcmp(in.placement, vd.placement, sizeof vd.placement) != 0)
        return sc__fail(ctx, SC_INVALID_ARGUMENT,
                        "session: add view: the store's domain or placement differs from the "
                        "session's");
    sc__view *v = &s->views[s->nviews];
    memset(v, 0, sizeof *v);
    v->store = store;
    if (map)
        v->map = *map;
    else
        sc_view_map_identity(&v->map);
    v->w = in.camera.width;
    v->h = in.camera.height;
    sc_status st = sc_store_map_camera(store, &v->map, &v->cam);
    if (st == SC_OK)
        st = sc__view_init(s, v);
    if (st != SC_OK) {
        sc__view_free(ctx, v);
        return st;
    }
    int32_t lo[3], hi[3];
    memcpy(lo, s->lo, sizeof lo);
    memcpy(hi, s->hi, sizeof hi);
    sc__narrow_editable(s, v);
    for (int a = 0; a < 3; a++)
        if (s->lo[a] >= s->hi[a]) {
            memcpy(s->lo, lo, sizeof lo);
            memcpy(s->hi, hi, sizeof hi);
            sc__view_free(ctx, v);
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "session: add view: its store's editable region does not overlap the "
                            "session's");
        }
    if (index)
        *index = s->nviews;
    s->nviews++;
    sc__history_clear(s); /* its records do not cover the new view */
    if ((st = sc__color_add_view(s, s->nviews - 1)) != SC_OK) {
        sc__view_free(ctx, &s->views[--s->nviews]);
        return st;
    }
    return SC_OK;
}

sc_status sc_session_add_camera(sc_session *s, const sc_camera *cam, int *index)
{
    if (!s)
        return SC_INVALID_ARGUMENT;
    sc_context *ctx = s->ctx;
    if (!cam)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "session: add camera: camera is NULL");
    if (s->nviews == SC__MAX_VIEWS)
        return sc__fail(ctx, SC_RANGE, "session: at most %d views", SC__MAX_VIEWS);
    sc__view *v = &s->views[s->nviews];
    memset(v, 0, sizeof *v);
    sc_view_map_identity(&v->map);
    v->w = cam->info.width;
    v->h = cam->info.height;
    sc_status st = sc__camera_from_info(ctx, &cam->info, &v->cam);
    if (st == SC_OK)
        st = sc__view_init(s, v);
    if (st != SC_OK) {
        sc__view_free(ctx, v);
        return st;
    }
    if (index)
        *index = s->nviews;
    s->nviews++;
    sc__history_clear(s); /* its records do not cover the new view */
    if ((st = sc__color_add_view(s, s->nviews - 1)) != SC_OK) {
        sc__view_free(ctx, &s->views[--s->nviews]);
        return st;
    }
    return SC_OK;
}

/* What both kinds of session start with: checked options, a copy of the
 * coefficients (described by vd), the whole mesh editable, no view yet. */
static sc_status sc__session_start(sc_context *ctx, const sc_session_opts *opts,
                                   const sc_volume_desc *vd, sc_session **out)
{
    sc_session_opts defaults;
    sc_session_opts_init(&defaults);
    sc_status opts_st = sc__opts_take(ctx, "session options", opts, &defaults, sizeof defaults);
    if (opts_st != SC_OK)
        return opts_st;
    opts = &defaults;
    sc_status st = sc__session_check_opts(ctx, opts);
    if (st != SC_OK)
        return st;
    sc_session *s = sc__calloc(ctx, 1, sizeof *s);
    if (!s)
        return SC_OUT_OF_MEMORY;
    s->ctx = ctx;
    s->opts = *opts;
    /* a batch's progress: the footprints [0, 1/2], the shading [1/2, 1]
     * (the footprints all of it without shading) */
    const double spans[4] = {0.0, opts->shading ? 0.5 : 1.0, 0.5, 0.5};
    memcpy(s->spans, spans, sizeof spans);
    sc_volume_desc d = *vd;
    d.copy_coeffs = 1;
    if (!sc__builder_init(&s->bd, ctx, 8 * 8 * 8))
        st = SC_OUT_OF_MEMORY;
    else if ((st = sc_volume_create(ctx, &d, &s->vol)) == SC_OK)
        st = sc_volume_check_coeffs(s->vol);
    if (st != SC_OK) {
        sc_session_destroy(s);
        return st;
    }
    for (int a = 0; a < 3; a++) {
        s->n[a] = s->vol->n[a];
        s->lo[a] = 0;
        s->hi[a] = s->vol->n[a];
    }
    *out = s;
    return SC_OK;
}

sc_status sc_session_create(sc_context *ctx, sc_store *store, const double *coeffs,
                            const sc_session_opts *opts, sc_session **out)
{
    if (!out)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "session: out is NULL");
    *out = NULL;
    if (!ctx || !store || !coeffs)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "session: context, store or coefficients is NULL");
    sc_volume_desc vd;
    sc_store_volume_desc(store, &vd);
    vd.coeffs = coeffs;
    sc_session *s = NULL;
    sc_status st = sc__session_start(ctx, opts, &vd, &s);
    if (st == SC_OK && (st = sc_session_add_view(s, store, NULL, NULL)) != SC_OK)
        sc_session_destroy(s);
    if (st == SC_OK)
        *out = s;
    return st;
}

sc_status sc_session_create_storeless(sc_context *ctx, const sc_volume *vol, const sc_camera *cam,
                                      const sc_session_opts *opts, sc_session **out)
{
    if (!out)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "session: out is NULL");
    *out = NULL;
    if (!ctx || !vol || !cam)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "session: context, volume or camera is NULL");
    sc_volume_desc vd;
    sc_volume_get_desc(vol, &vd);
    sc_session *s = NULL;
    sc_status st = sc__session_start(ctx, opts, &vd, &s);
    if (st == SC_OK && (st = sc_session_add_camera(s, cam, NULL)) != SC_OK)
        sc_session_destroy(s);
    if (st == SC_OK)
        *out = s;
    return st;
}

void sc__session_share_value(sc_session *s, double *buf)
{
    sc__view *v = &s->views[0];
    double **value = s->opts.mode == SC_UPDATE_TAU ? &v->tau : &v->T;
    if (!v->shared)
        sc__free(s->ctx, *value);
    *value = buf;
    v->shared = 1;
    sc__free(s->ctx, v->alpha); /* the caller keeps the combined one */
    v->alpha = NULL;
}

/* ---------------------------------------------------------------------
 * The journal and the per-pixel update
 * --------------------------------------------------------------------- */

static void sc__journal_begin(sc__view *v)
{
    if (++v->serial == 0) { /* wrapped: clear, serial 0 means untouched */
        memset(v->stamp, 0, (size_t)v->w * v->h * sizeof *v->stamp);
        v->serial = 1;
    }
    v->ntouched = 0;
    v->dirty.x0 = v->dirty.y0 = INT32_MAX;
    v->dirty.x1 = v->dirty.y1 = INT32_MIN;
}

static void sc__journal_rollback(sc_session *s, sc__view *v)
{
    double *val = s->opts.mode == SC_UPDATE_TAU ? v->tau : v->T;
    for (size_t t = 0; t < v->ntouched; t++)
        val[v->touched[t]] = v->old_value[t];
    v->ntouched = 0;
}

/* Pixels [col0, col0 + len) of row `row` are about to change.  A batch of
 * one coefficient in an unshaded one-view session from a store, without
 * progress, cannot fail once its page is in hand: it needs no journal. */
static inline void sc__journal_run(sc_session *s, sc__view *v, int32_t row, int32_t col0,
                                   int32_t len, int single)
{
    const double *val = s->opts.mode == SC_UPDATE_TAU ? v->tau : v->T;
    int64_t p0 = (int64_t)row * v->w + col0;
    for (int32_t x = 0; x < len && !single; x++) {
        int64_t p = p0 + x;
        if (v->stamp[p] != v->serial) {
            v->stamp[p] = v->serial;
            v->touched[v->ntouched] = p;
            v->old_value[v->ntouched] = val[p];
            v->ntouched++;
        }
    }
    if (len > 0) {
        v->dirty.y0 = row < v->dirty.y0 ? row : v->dirty.y0;
        v->dirty.y1 = row + 1 > v->dirty.y1 ? row + 1 : v->dirty.y1;
        v->dirty.x0 = col0 < v->dirty.x0 ? col0 : v->dirty.x0;
        v->dirty.x1 = col0 + len > v->dirty.x1 ? col0 + len : v->dirty.x1;
    }
}

/* A stored run, mirrored: weight x lands on column W - 1 - (col0 + x). */
static void sc__add_run_mirrored(double *restrict t_end, const unsigned char *restrict w,
                                 int32_t len, double f, int wide)
{
    for (int32_t x = 0; x < len; x++)
        t_end[-x] += f * (double)(wide ? ((uint32_t)w[2 * x] | (uint32_t)w[2 * x + 1] << 8) : w[x]);
}

/* Store footprints: f = dP * delta times each stored integer, read for
 * g^-1(c) and mirrored where the view's map says so. */
static sc_status sc__apply_store(sc_session *s, sc__view *v, const sc__change *ch, size_t nc,
                                 int single)
{
    sc_store *st = v->store;
    const int wide = st->wide, W = v->w;
    const double sigma = s->opts.sigma;
    sc_status r = SC_OK;
    for (size_t c = 0; c < nc; c++) {
        if (!sc__batch_tick(s, 1)) {
            r = SC_CANCELLED;
            break;
        }
        uint64_t page;
        uint32_t local;
        int32_t old[3];
        sc__map_coef_inverse(&v->map, s->n, ch[c].ijk, old);
        if (!sc__grid_locate(&st->grid, old, &page, &local))
            continue; /* checked before: cannot happen */
        if (!v->held || v->held->id != page) {
            if (v->held)
                sc__cache_put(st->cache, v->held);
            v->held = NULL;
            r = sc__cache_get(st->cache, s->ctx, page, &v->held);
            if (r != SC_OK)
                return r;
        }
        const sc__page *pg = v->held;
        double f = (ch[c].after - ch[c].before) * pg->delta;
        sc__rec_iter it;
        sc__row row;
        sc__rec_begin(&it, pg, local, wide);
        while (sc__rec_next(&it, &row)) {
            int32_t col0 = v->mirror ? W - row.col0 - row.len : row.col0;
            sc__journal_run(s, v, row.row, col0, row.len, single);
            int64_t p0 = (int64_t)row.row * W + col0;
            if (s->opts.mode == SC_UPDATE_TAU) {
                if (v->mirror)
                    sc__add_run_mirrored(v->tau + p0 + row.len - 1, row.w, row.len, f, wide);
                else
                    sc__add_run(v->tau + p0, row.w, row.len, f, wide);
            } else {
                for (int32_t x = 0; x < row.len; x++) {
                    int64_t p = v->mirror ? p0 + row.len - 1 - x : p0 + x;
                    v->T[p] *= exp(-sigma * f * (double)sc__qv_at(row.w, x, wide));
                }
            }
            s->stats.entries += (uint64_t)row.len;
        }
    }
    /* No pin outlives the call: sessions sharing a store need only the
     * pages their calls in progress read. */
    if (v->held)
        sc__cache_put(st->cache, v->held);
    v->held = NULL;
    return r;
}

/* dP times the weights w[0 .. len) on pixels [col0, col0 + len) of row
 * `row` of the footprints' view, mirrored where the view's map says. */
static void sc__apply_weights(sc_session *s, sc__view *v, int32_t row, int32_t col0,
                              int32_t len, const double *restrict w, double dP, int single)
{
    const int32_t c0 = v->mirror ? v->w - col0 - len : col0;
    sc__journal_run(s, v, row, c0, len, single);
    const int64_t p0 = (int64_t)row * v->w + c0;
    if (s->opts.mode == SC_UPDATE_TAU) {
        double *restrict t = v->tau + p0;
        if (v->mirror)
            for (int32_t x = 0; x < len; x++)
                t[len - 1 - x] += dP * w[x];
        else
            for (int32_t x = 0; x < len; x++)
                t[x] += dP * w[x];
    } else {
        const double sigma = s->opts.sigma;
        for (int32_t x = 0; x < len; x++)
            v->T[v->mirror ? p0 + len - 1 - x : p0 + x] *= exp(-sigma * dP * w[x]);
    }
    s->stats.entries += (uint64_t)len;
}

/* An interior coefficient (c in the footprints' numbering): its
 * footprint from the table, row by row.  Cannot fail. */
static void sc__apply_table(sc_session *s, sc__view *v, const int32_t c[3], double dP,
                            int single)
{
    sc__fpt_coef fc;
    sc__fptable_coef(v->table, c, v->w, v->h, &fc);
    if (fc.col0 >= fc.col1 || fc.row0 >= fc.row1)
        return;
    sc__fptable_weights(v->table, &fc, s->wrow);
    const int32_t stride = sc__fptable_stride(&fc);
    for (int32_t row = fc.row0; row < fc.row1; row++)
        sc__apply_weights(s, v, row, fc.col0, fc.col1 - fc.col0,
                          s->wrow + (size_t)(row - fc.row0) * stride, dP, single);
}

/* Apply the exact entries of one builder list (raster order: runs are
 * maximal stretches of consecutive columns in one row). */
static void sc__apply_list(sc_session *s, sc__view *v, const sc__list *l, double dP)
{
    double w[256];
    for (size_t e = 0; e < l->n;) {
        size_t f = e;
        while (f + 1 < l->n && f + 1 - e < 256 && l->e[f + 1].row == l->e[e].row &&
               l->e[f + 1].col == l->e[f].col + 1)
            f++;
        int32_t len = (int32_t)(f - e + 1);
        for (int32_t x = 0; x < len; x++)
            w[x] = l->e[e + x].w;
        sc__apply_weights(s, v, l->e[e].row, l->e[e].col, len, w, dP, 0);
        e = f + 1;
    }
}

/* Footprints found now: from the table for interior coefficients, the
 * others integrated exactly in fp_cam's view (for g^-1(c) on a store's
 * mapped view).  The exact ones are grouped by 8^3 tiles of the mesh; a
 * tile whose changes are dense in their bounding box is integrated as one
 * brick, otherwise each changed coefficient alone. */
static sc_status sc__apply_footprints(sc_session *s, sc__view *v, const sc__change *ch,
                                      size_t nc, int single)
{
    enum { T = 8 };
    if (nc == 0)
        return SC_OK;
    /* room for: the changes' footprint indices, which are done */
    /* (a one-coefficient batch on the stack: the common edit) */
    union {
        int32_t align[4];
        char bytes[16];
    } stack = {{0, 0, 0, 0}};
    char *one = stack.bytes;
    char *used = nc == 1 ? one : sc__calloc(s->ctx, nc * (1 + sizeof(int32_t[3])) + 4, 1);
    if (!used)
        return SC_OUT_OF_MEMORY;
    int32_t (*at)[3] = (int32_t (*)[3])(void *)(used + nc + (4 - nc % 4) % 4);
    size_t done = 0;
    for (size_t c = 0; c < nc; c++) {
        sc__map_coef_inverse(&v->map, s->n, ch[c].ijk, at[c]);
        if (v->table && sc__fptable_interior(v->table, at[c])) {
            sc__apply_table(s, v, at[c], ch[c].after - ch[c].before, single);
            used[c] = 1;
            if (!sc__batch_tick(s, 1)) {
                if (used != one)
                    sc__free(s->ctx, used);
                return SC_CANCELLED;
            }
        }
    }
    while (done < nc && used[done])
        done++;
    while (done < nc) {
        /* the changes in the tile of at[done] (they are not contiguous in
         * index order: scan the rest) */
        int32_t t0[3], c0[3], c1[3];
        for (int a = 0; a < 3; a++) {
            t0[a] = at[done][a] / T * T;
            c0[a] = INT32_MAX;
            c1[a] = INT32_MIN;
        }
        size_t count = 0;
        for (size_t c = done; c < nc; c++) {
            int in = !used[c];
            for (int a = 0; a < 3; a++)
                in &= at[c][a] >= t0[a] && at[c][a] < t0[a] + T;
            if (!in)
                continue;
            count++;
            for (int a = 0; a < 3; a++) {
                c0[a] = at[c][a] < c0[a] ? at[c][a] : c0[a];
                c1[a] = at[c][a] + 1 > c1[a] ? at[c][a] + 1 : c1[a];
            }
        }
        int32_t bn[3] = {c1[0] - c0[0], c1[1] - c0[1], c1[2] - c0[2]};
        int64_t box = (int64_t)bn[0] * bn[1] * bn[2];
        int brick = box <= 4 * (int64_t)count;
        sc_status r = SC_OK;
        if (brick)
            r = sc__brick_footprints(&s->bd, s->vol, v->fp_cam, c0, c1, bn);
        for (size_t c = done; c < nc && r == SC_OK; c++) {
            int in = !used[c];
            for (int a = 0; a < 3; a++)
                in &= at[c][a] >= t0[a] && at[c][a] < t0[a] + T;
            if (!in)
                continue;
            used[c] = 1;
            const sc__list *l;
            if (brick) {
                uint32_t local = (uint32_t)(((at[c][0] - c0[0]) * bn[1] + (at[c][1] - c0[1])) *
                                                bn[2] +
                                            (at[c][2] - c0[2]));
                l = &s->bd.lists[local];
            } else {
                int32_t one[3] = {1, 1, 1}, e1[3];
                for (int a = 0; a < 3; a++)
                    e1[a] = at[c][a] + 1;
                r = sc__brick_footprints(&s->bd, s->vol, v->fp_cam, at[c], e1, one);
                l = &s->bd.lists[0];
            }
            if (r == SC_OK)
                sc__apply_list(s, v, l, ch[c].after - ch[c].before);
            if (r == SC_OK && !sc__batch_tick(s, 1))
                r = SC_CANCELLED;
        }
        if (r != SC_OK) {
            if (used != one)
                sc__free(s->ctx, used);
            return r;
        }
        while (done < nc && used[done])
            done++;
    }
    if (used != one)
        sc__free(s->ctx, used);
    return SC_OK;
}

/* ---------------------------------------------------------------------
 * Batches
 * --------------------------------------------------------------------- */

static int sc__change_cmp(const void *a, const void *b)
{
    const sc__change *x = a, *y = b;
    return (x->index > y->index) - (x->index < y->index);
}

static sc__change *sc__find_change(sc__change *ch, size_t n, int64_t index)
{
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t mid = (lo + hi) / 2;
        if (ch[mid].index < index)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < n && ch[lo].index == index ? &ch[lo] : NULL;
}

sc_status sc__session_prepare(sc_session *s, const sc_edit *edits, size_t n, const size_t *order,
                              size_t *ncp)
{
#define SC__NAME(e) (order ? order[e] : (e)) /* the element's number for the caller */
    sc_context *ctx = s->ctx;
    *ncp = 0;
    if (n && !edits)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "edit: edits is NULL");
    /* 1. every element valid, or nothing happens */
    for (size_t e = 0; e < n; e++) {
        const sc_edit *ed = &edits[e];
        if (ed->op != SC_EDIT_SET && ed->op != SC_EDIT_ADD)
            return sc__fail(ctx, SC_INVALID_ARGUMENT, "edit %zu: unknown operation %d", SC__NAME(e),
                            (int)ed->op);
        int32_t ijk[3] = {ed->i, ed->j, ed->k};
        for (int a = 0; a < 3; a++) {
            if (ijk[a] < 0 || ijk[a] >= s->n[a])
                return sc__fail(ctx, SC_RANGE,
                                "edit %zu: coefficient (%d, %d, %d) is outside the %dx%dx%d mesh",
                                SC__NAME(e), (int)ed->i, (int)ed->j, (int)ed->k, (int)s->n[0],
                                (int)s->n[1], (int)s->n[2]);
            if (ijk[a] < s->lo[a] || ijk[a] >= s->hi[a])
                return sc__fail(ctx, SC_RANGE,
                                "edit %zu: coefficient (%d, %d, %d) is outside the store's "
                                "editable region %d:%d,%d:%d,%d:%d",
                                SC__NAME(e), (int)ed->i, (int)ed->j, (int)ed->k, (int)s->lo[0],
                                (int)s->hi[0], (int)s->lo[1], (int)s->hi[1], (int)s->lo[2],
                                (int)s->hi[2]);
        }
        if (!isfinite(ed->value))
            return sc__fail(ctx, SC_INVALID_ARGUMENT, "edit %zu: value %g is not finite", SC__NAME(e),
                            ed->value);
    }
    /* 2. one change per coefficient, edits composed in order */
    if (n > s->changes_cap) {
        sc__change *c = sc__alloc(ctx, n * sizeof *c);
        if (!c)
            return SC_OUT_OF_MEMORY;
        sc__free(ctx, s->changes);
        s->changes = c;
        s->changes_cap = n;
    }
    sc__change *ch = s->changes;
    const double *P = s->vol->coeffs;
    for (size_t e = 0; e < n; e++) {
        ch[e].ijk[0] = edits[e].i;
        ch[e].ijk[1] = edits[e].j;
        ch[e].ijk[2] = edits[e].k;
        ch[e].index = ((int64_t)edits[e].i * s->n[1] + edits[e].j) * s->n[2] + edits[e].k;
    }
    if (n > 1)
        qsort(ch, n, sizeof *ch, sc__change_cmp);
    size_t nc = 0;
    for (size_t e = 0; e < n; e++)
        if (nc == 0 || ch[nc - 1].index != ch[e].index) {
            ch[nc] = ch[e];
            ch[nc].before = ch[nc].after = P[ch[e].index];
            nc++;
        }
    for (size_t e = 0; e < n; e++) {
        int64_t index = ((int64_t)edits[e].i * s->n[1] + edits[e].j) * s->n[2] + edits[e].k;
        sc__change *c = nc == 1 ? ch : sc__find_change(ch, nc, index);
        c->after = edits[e].op == SC_EDIT_SET ? edits[e].value : c->after + edits[e].value;
        if (!isfinite(c->after))
            return sc__fail(ctx, SC_RANGE, "edit %zu: the new value of (%d, %d, %d) overflows",
                            SC__NAME(e), (int)edits[e].i, (int)edits[e].j, (int)edits[e].k);
        if (fabs(c->after) > s->vol->coeff_limit)
            return sc__fail(ctx, SC_RANGE,
                            "edit %zu: the new value %g of (%d, %d, %d) is beyond %g, where "
                            "tau along a ray could overflow",
                            SC__NAME(e), c->after, (int)edits[e].i, (int)edits[e].j,
                            (int)edits[e].k, s->vol->coeff_limit);
    }
    size_t keep = 0; /* drop changes that change nothing */
    for (size_t c = 0; c < nc; c++)
        if (ch[c].after != ch[c].before)
            ch[keep++] = ch[c];
    *ncp = keep;
    return SC_OK;
#undef SC__NAME
}

/* The journal's planes, made on a view's first edit (a scene keeps a
 * session per patch, most of which may never be edited). */
static sc_status sc__journal_alloc(sc_session *s, sc__view *v)
{
    if (v->stamp)
        return SC_OK;
    size_t np = (size_t)v->w * v->h;
    v->touched = sc__alloc(s->ctx, np * sizeof *v->touched);
    v->old_value = sc__alloc(s->ctx, np * sizeof *v->old_value);
    v->stamp = v->touched && v->old_value ? sc__calloc(s->ctx, np, sizeof *v->stamp) : NULL;
    if (v->stamp)
        return SC_OK;
    sc__free(s->ctx, v->touched);
    sc__free(s->ctx, v->old_value);
    v->touched = NULL;
    v->old_value = NULL;
    return sc__fail(s->ctx, SC_OUT_OF_MEMORY, "edit: no memory for the journal of a %dx%d view",
                    (int)v->w, (int)v->h);
}

sc_status sc__session_apply(sc_session *s, size_t nc, int alone)
{
    for (int v = 0; v < s->nviews; v++) {
        sc_status st = sc__journal_alloc(s, &s->views[v]);
        if (st != SC_OK)
            return st; /* nothing touched yet */
    }
    /* 3. footprints in every view, journalled (a batch that may yet be
     * cancelled, or fail for room to shade, keeps its journal however
     * small) */
    int single = alone && nc == 1 && s->nviews == 1 && (s->views[0].store || s->views[0].table) &&
                 !s->progress && !s->opts.shading && !s->history && !s->color;
    sc__batch_phase(s, s->spans[0], s->spans[1], (double)nc * s->nviews);
    sc_status st = SC_OK;
    int v = 0;
    for (; v < s->nviews && st == SC_OK; v++) {
        sc__view *vw = &s->views[v];
        sc__journal_begin(vw);
        st = vw->store && !vw->table ? sc__apply_store(s, vw, s->changes, nc, single)
                                     : sc__apply_footprints(s, vw, s->changes, nc, single);
    }
    if (st != SC_OK)
        for (int u = 0; u < v; u++)
            sc__journal_rollback(s, &s->views[u]);
    if (st == SC_CANCELLED)
        st = sc__fail(s->ctx, SC_CANCELLED,
                      "edit: cancelled by the progress callback; nothing changed");
    return st;
}

void sc__session_rollback(sc_session *s)
{
    for (int v = s->nviews - 1; v >= 0; v--)
        sc__journal_rollback(s, &s->views[v]);
}

static void sc__commit_undo(sc_session *s, size_t nc);

sc_status sc__session_commit(sc_session *s, size_t nc)
{
    /* 4. commit, then shading from the new coefficients; every reshaded
     * pixel's old shading is kept, room made first */
    for (int v = 0; v < s->nviews && s->opts.shading; v++) {
        sc__view *vw = &s->views[v];
        vw->nundo = 0;
        if (vw->ntouched > vw->undo_cap) {
            sc__shade_undo *u = sc__alloc(s->ctx, vw->ntouched * sizeof *u);
            if (!u)
                return sc__fail(s->ctx, SC_OUT_OF_MEMORY,
                                "edit: no memory to shade %zu pixels again; nothing changed",
                                vw->ntouched);
            sc__free(s->ctx, vw->undo);
            vw->undo = u;
            vw->undo_cap = vw->ntouched;
        }
    }
    double *P = sc_volume_coeffs(s->vol);
    const sc__change *ch = s->changes;
    for (size_t c = 0; c < nc; c++)
        P[ch[c].index] = ch[c].after;
    if (s->opts.shading) {
        double rays = 0;
        for (int v = 0; v < s->nviews; v++)
            rays += (double)s->views[v].ntouched;
        sc__batch_phase(s, s->spans[2], s->spans[3], rays);
        for (int v = 0; v < s->nviews; v++)
            if (sc__reshade(s, &s->views[v], ch, nc) != SC_OK) {
                sc__commit_undo(s, nc);
                return sc__fail(s->ctx, SC_CANCELLED,
                                "edit: cancelled by the progress callback; nothing changed");
            }
    }
    for (int k = 0; k < s->nviews; k++) {
        sc__view *v = &s->views[k];
        v->pending_before = v->pending;
        if (v->dirty.x0 >= v->dirty.x1)
            continue;
        sc_rect *p = &v->pending;
        if (p->x0 >= p->x1) {
            *p = v->dirty;
        } else {
            p->x0 = v->dirty.x0 < p->x0 ? v->dirty.x0 : p->x0;
            p->y0 = v->dirty.y0 < p->y0 ? v->dirty.y0 : p->y0;
            p->x1 = v->dirty.x1 > p->x1 ? v->dirty.x1 : p->x1;
            p->y1 = v->dirty.y1 > p->y1 ? v->dirty.y1 : p->y1;
        }
    }
    s->stats.edits++;
    s->stats.coefficients += nc;
    return SC_OK;
}

/* Shading and coefficients back as before the commit. */
static void sc__commit_undo(sc_session *s, size_t nc)
{
    for (int k = s->nviews - 1; k >= 0; k--) {
        sc__view *v = &s->views[k];
        for (size_t t = v->nundo; t-- > 0;) {
            const sc__shade_undo *u = &v->undo[t];
            v->z[u->p] = u->z;
            memcpy(v->normal + 3 * u->p, u->normal, sizeof u->normal);
            v->shade[u->p] = u->shade;
        }
        v->nundo = 0;
    }
    double *P = sc_volume_coeffs(s->vol);
    const sc__change *ch = s->changes;
    for (size_t c = 0; c < nc; c++)
        P[ch[c].index] = ch[c].before;
}

void sc__session_uncommit(sc_session *s, size_t nc)
{
    sc__commit_undo(s, nc);
    for (int k = 0; k < s->nviews; k++)
        s->views[k].pending = s->views[k].pending_before;
    s->stats.edits--;
    s->stats.coefficients -= nc;
}

void sc__batch_phase(sc_session *s, double base, double share, double total)
{
    s->bp.base = base;
    s->bp.share = share;
    s->bp.total = total;
    s->bp.done = 0;
    s->bp.next = total / 64;
    s->bp.cancelled = 0;
}

int sc__batch_report(sc_session *s)
{
    sc__batch_progress *b = &s->bp;
    if (b->cancelled)
        return 0;
    b->next = b->done + b->total / 64;
    double f = b->total > 0 && b->done < b->total ? b->done / b->total : 1.0;
    if (!s->progress(s->progress_user, b->base + b->share * f))
        b->cancelled = 1;
    return !b->cancelled;
}

void sc__session_batch_spans(sc_session *s, sc_progress_fn progress, void *user, double a0,
                             double as, double s0, double ss)
{
    s->progress = progress;
    s->progress_user = user;
    s->spans[0] = a0;
    s->spans[1] = as;
    s->spans[2] = s0;
    s->spans[3] = ss;
}

void sc_session_set_progress(sc_session *s, sc_progress_fn progress, void *user)
{
    if (!s)
        return;
    s->progress = progress;
    s->progress_user = user;
    s->opts.progress = progress; /* and of views added from now on */
    s->opts.progress_user = user;
}

sc_status sc_session_edit(sc_session *s, const sc_edit *edits, size_t n, sc_rect *dirty)
{
    if (!s)
        return SC_INVALID_ARGUMENT;
    if (dirty)
        dirty->x0 = dirty->y0 = dirty->x1 = dirty->y1 = 0;
    size_t nc = 0;
    sc_status st = sc__session_prepare(s, edits, n, NULL, &nc);
    if (st != SC_OK || nc == 0)
        return st;
    if ((st = sc__session_apply(s, nc, 1)) != SC_OK)
        return st;
    if ((st = sc__session_commit(s, nc)) != SC_OK) {
        sc__session_rollback(s);
        return st;
    }
    if ((st = sc__history_record(s, nc)) != SC_OK) {
        sc__session_uncommit(s, nc);
        sc__session_rollback(s);
        return st;
    }
    sc__color_update(s, s->changes, nc, 1);
    if (s->progress)
        s->progress(s->progress_user, 1.0); /* done: too late to cancel */
    /* (a one-coefficient batch keeps no journal, but its rectangle) */
    if (dirty && s->views[0].dirty.x0 < s->views[0].dirty.x1)
        *dirty = s->views[0].dirty;
    return SC_OK;
}

sc_status sc_session_brush(sc_session *s, const sc_brush *b, sc_rect *dirty)
{
    if (!s)
        return SC_INVALID_ARGUMENT;
    size_t n = 0;
    sc_status st = sc__brush_edits(s, b, &n);
    if (st != SC_OK)
        return st;
    return sc_session_edit(s, s->edits, n, dirty);
}

sc_status sc_session_view_image(const sc_session *s, int view, sc_image *img)
{
    if (!s || !img)
        return SC_INVALID_ARGUMENT;
    if (view < 0 || view >= s->nviews)
        return sc__fail(s->ctx, SC_RANGE, "session image: view %d of %d", view, s->nviews);
    const sc__view *v = &s->views[view];
    if (img->w != v->w || img->h != v->h)
        return sc__fail(s->ctx, SC_INVALID_ARGUMENT, "session image: image is %dx%d, the view %dx%d",
                        (int)img->w, (int)img->h, (int)v->w, (int)v->h);
    size_t np = (size_t)v->w * v->h;
    if (s->opts.mode == SC_UPDATE_TAU)
        memcpy(img->tau, v->tau, np * sizeof(double));
    else
        for (size_t p = 0; p < np; p++)
            img->tau[p] = v->T[p] > 0 ? -log(v->T[p]) / s->opts.sigma : INFINITY;
    if (v->alpha)
        memcpy(img->alpha, v->alpha, np * sizeof(double));
    img->has_shading = s->opts.shading;
    if (s->opts.shading) {
        memcpy(img->z, v->z, np * sizeof(double));
        memcpy(img->normal, v->normal, 3 * np * sizeof(double));
        memcpy(img->shade, v->shade, np * sizeof(double));
    }
    return SC_OK;
}

sc_status sc_session_image(const sc_session *s, sc_image *img)
{
    return sc_session_view_image(s, 0, img);
}

int sc_session_view_count(const sc_session *s) { return s->nviews; }

void sc_session_view_size(const sc_session *s, int view, int32_t *w, int32_t *h)
{
    int ok = view >= 0 && view < s->nviews;
    *w = ok ? s->views[view].w : 0;
    *h = ok ? s->views[view].h : 0;
}

sc_status sc_session_view_dirty(const sc_session *s, int view, sc_rect *dirty)
{
    if (view < 0 || view >= s->nviews)
        return sc__fail(s->ctx, SC_RANGE, "session: view %d of %d", view, s->nviews);
    const sc__view *v = &s->views[view];
    if (v->dirty.x0 < v->dirty.x1)
        *dirty = v->dirty;
    else
        dirty->x0 = dirty->y0 = dirty->x1 = dirty->y1 = 0;
    return SC_OK;
}

const double *sc_session_coeffs(const sc_session *s) { return s->vol->coeffs; }

void sc_session_get_stats(const sc_session *s, sc_session_stats *st) { *st = s->stats; }

sc_status sc_session_view_table(const sc_session *s, int view, sc_table_info *info)
{
    if (!s || !info)
        return SC_INVALID_ARGUMENT;
    if (view < 0 || view >= s->nviews)
        return sc__fail(s->ctx, SC_RANGE, "session: view %d of %d", view, s->nviews);
    sc__fptable_info(s->views[view].table, s->n, info);
    return SC_OK;
}

const sc_edit *sc__session_edits(const sc_session *s) { return s->edits; }

void sc__session_view_planes(const sc_session *s, int view, sc__view_planes *out)
{
    const sc__view *v = &s->views[view];
    out->tau = v->tau;
    out->T = v->T;
    out->alpha = v->alpha;
    out->z = v->z;
    out->normal = v->normal;
    out->shade = v->shade;
    out->dirty = v->dirty;
}

void sc_session_take_dirty(sc_session *s, int view, sc_rect *out)
{
    sc_rect none = {0, 0, 0, 0};
    if (!s || view < 0 || view >= s->nviews) {
        if (out)
            *out = none;
        return;
    }
    sc__view *v = &s->views[view];
    if (out)
        *out = v->pending.x0 < v->pending.x1 ? v->pending : none;
    v->pending = none;
}

/* The view, rectangle and planes of a display call, checked. */
static sc_status sc__display_args(const sc_session *s, int view, const sc_rect *rect,
                                  const sc_display *display, sc_rect *r,
                                  sc__display_planes *pl)
{
    if (view < 0 || view >= s->nviews)
        return sc__fail(s->ctx, SC_RANGE, "session display: view %d of %d", view, s->nviews);
    const sc__view *v = &s->views[view];
    sc_status st = sc__rect_in(s->ctx, "session display", rect, v->w, v->h, r);
    if (st != SC_OK)
        return st;
    if (display && !(display->sigma >= 0 && isfinite(display->sigma)))
        return sc__fail(s->ctx, SC_INVALID_ARGUMENT,
                        "session display: sigma %g: a rectangle has no image-wide automatic "
                        "sigma; give a finite sigma >= 0", display->sigma);
    *pl = (sc__display_planes){v->w, s->opts.mode == SC_UPDATE_TAU ? v->tau : NULL,
                               s->opts.mode == SC_UPDATE_TAU ? NULL : v->T, s->opts.sigma,
                               v->alpha, s->opts.shading ? v->z : NULL,
                               s->opts.shading ? v->shade : NULL, NULL, 0, 0};
    return SC_OK;
}

static sc_status sc__session_display(const sc_session *s, int view, const sc_rect *rect,
                                     const sc_display *display, const sc__display_out *out)
{
    if (!s)
        return SC_INVALID_ARGUMENT;
    sc_rect r;
    sc__display_planes pl;
    sc_status st = sc__display_args(s, view, rect, display, &r, &pl);
    if (st == SC_OK)
        sc__display_rect(&pl, display, &r, out);
    return st;
}

sc_status sc_session_view_display(const sc_session *s, int view, const sc_rect *rect,
                                  const sc_display *display, float *T, float *Y, float *rgb)
{
    return sc__session_display(s, view, rect, display, &(sc__display_out){T, Y, rgb, NULL, NULL});
}

sc_status sc_session_view_display_planes(const sc_session *s, int view, const sc_rect *rect,
                                         const sc_display *display, double *Y, double *S)
{
    return sc__session_display(s, view, rect, display, &(sc__display_out){NULL, NULL, NULL, Y, S});
}
