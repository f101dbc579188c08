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

#include <math.h>
#include <stdlib.h>
#include <string.h>

void sc_session_opts_init(sc_session_opts *opts)
{
    memset(opts, 0, sizeof *opts);
    opts->mode = SC_UPDATE_TAU;
    opts->sigma = 1;
    opts->iso = 50;
    opts->ambient = 0.15;
    opts->diffuse = 0.85;
}

void sc_session_destroy(sc_session *s)
{
    if (!s)
        return;
    sc_context *ctx = s->ctx;
    if (s->held)
        sc__cache_put(s->store->cache, s->held);
    sc_volume_destroy(s->vol);
    sc_camera_destroy(s->cam);
    double *planes[7] = {s->tau, s->T, s->alpha, s->z, s->normal, s->shade, s->old_value};
    for (int p = 0; p < 7; p++)
        sc__free(ctx, planes[p]);
    sc__free(ctx, s->stamp);
    sc__free(ctx, s->touched);
    sc__free(ctx, s->changes);
    sc__free(ctx, s->edits);
    sc__builder_free(&s->bd);
    sc__free(ctx, s);
}

static sc_status sc__session_check_opts(sc_context *ctx, const sc_session_opts *o)
{
    if (o->mode != SC_UPDATE_TAU && o->mode != SC_UPDATE_MULTIPLICATIVE)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "session: unknown update mode %d", (int)o->mode);
    if (!(o->sigma > 0) || !isfinite(o->sigma))
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "session: sigma %g must be positive", o->sigma);
    if (o->shading && !isfinite(o->iso))
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "session: iso level is not finite");
    if (o->threads < 0)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "session: thread count %d is negative",
                        o->threads);
    return SC_OK;
}

/* The parts common to both kinds: planes, journal, the initial image
 * (tau from `store_tau` if given, else direct), shading by ray casting. */
static sc_status sc__session_init(sc_session *s, const sc_image *store_tau)
{
    sc_context *ctx = s->ctx;
    size_t np = (size_t)s->w * s->h;
    s->alpha = sc__alloc(ctx, np * sizeof(double));
    s->stamp = sc__calloc(ctx, np, sizeof *s->stamp);
    s->touched = sc__alloc(ctx, np * sizeof *s->touched);
    s->old_value = sc__alloc(ctx, np * sizeof *s->old_value);
    double **value = s->opts.mode == SC_UPDATE_TAU ? &s->tau : &s->T;
    *value = sc__alloc(ctx, np * sizeof(double));
    if (s->opts.shading) {
        s->z = sc__alloc(ctx, np * sizeof(double));
        s->normal = sc__alloc(ctx, 3 * np * sizeof(double));
        s->shade = sc__alloc(ctx, np * sizeof(double));
    }
    if (!s->alpha || !s->stamp || !s->touched || !s->old_value || !*value ||
        (s->opts.shading && (!s->z || !s->normal || !s->shade)) ||
        !sc__builder_init(&s->bd, ctx, 8 * 8 * 8))
        return SC_OUT_OF_MEMORY;
    s->serial = 1;
    sc_image *img = NULL;
    sc_status st = sc_image_create(ctx, s->w, s->h, &img);
    if (st != SC_OK)
        return st;
    sc_render_opts ro;
    sc_render_opts_init(&ro);
    ro.threads = s->opts.threads;
    ro.shading = s->opts.shading;
    ro.iso = s->opts.iso;
    ro.ambient = s->opts.ambient;
    ro.diffuse = s->opts.diffuse;
    if (!store_tau || s->opts.shading)
        st = sc_render(s->vol, s->cam, &ro, img);
    if (st == SC_OK) {
        const double *tau = store_tau ? store_tau->tau : img->tau;
        for (size_t p = 0; p < np; p++)
            (*value)[p] = s->opts.mode == SC_UPDATE_TAU ? tau[p] : exp(-s->opts.sigma * tau[p]);
        memcpy(s->alpha, img->alpha, np * sizeof(double));
        if (s->opts.shading) {
            memcpy(s->z, img->z, np * sizeof(double));
            memcpy(s->normal, img->normal, 3 * np * sizeof(double));
            memcpy(s->shade, img->shade, np * sizeof(double));
        }
    }
    sc_image_destroy(img);
    return st;
}

sc_status sc_session_create(sc_context *ctx, sc_store *store, const double *coeffs,
                            const sc_session_opts *opts, sc_session **out)
{
    if (!out)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "session: out is NULL");
    *out = NULL;
    if (!ctx || !store || !coeffs)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "session: context, store or coefficients is NULL");
    sc_session_opts defaults;
    if (!opts) {
        sc_session_opts_init(&defaults);
        opts = &defaults;
    }
    sc_status st = sc__session_check_opts(ctx, opts);
    if (st != SC_OK)
        return st;
    sc_session *s = sc__calloc(ctx, 1, sizeof *s);
    if (!s)
        return SC_OUT_OF_MEMORY;
    s->ctx = ctx;
    s->store = store;
    s->opts = *opts;
    sc_store_info in;
    sc_store_get_info(store, &in);
    s->w = in.camera.width;
    s->h = in.camera.height;
    for (int a = 0; a < 3; a++) {
        s->n[a] = in.dims[a];
        s->lo[a] = in.editable_lo[a];
        s->hi[a] = in.editable_hi[a];
    }
    sc_volume_desc vd;
    sc_store_volume_desc(store, &vd);
    vd.coeffs = coeffs;
    vd.copy_coeffs = 1;
    sc_image *img = NULL;
    st = sc_volume_create(ctx, &vd, &s->vol);
    if (st == SC_OK)
        st = sc_store_camera(store, &s->cam);
    if (st == SC_OK)
        st = sc_image_create(ctx, s->w, s->h, &img);
    if (st == SC_OK)
        st = sc_store_render(store, coeffs, opts->threads, img);
    if (st == SC_OK)
        st = sc__session_init(s, img);
    sc_image_destroy(img);
    if (st != SC_OK) {
        sc_session_destroy(s);
        return st;
    }
    *out = s;
    return SC_OK;
}

sc_status sc_session_create_storeless(sc_context *ctx, const sc_volume *vol, const sc_camera *cam,
                                      const sc_session_opts *opts, sc_session **out)
{
    if (!out)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "session: out is NULL");
    *out = NULL;
    if (!ctx || !vol || !cam)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "session: context, volume or camera is NULL");
    sc_session_opts defaults;
    if (!opts) {
        sc_session_opts_init(&defaults);
        opts = &defaults;
    }
    sc_status st = sc__session_check_opts(ctx, opts);
    if (st != SC_OK)
        return st;
    if ((st = sc_volume_check_coeffs(vol)) != SC_OK)
        return st;
    sc_session *s = sc__calloc(ctx, 1, sizeof *s);
    if (!s)
        return SC_OUT_OF_MEMORY;
    s->ctx = ctx;
    s->opts = *opts;
    s->w = cam->info.width;
    s->h = cam->info.height;
    for (int a = 0; a < 3; a++) {
        s->n[a] = vol->n[a];
        s->lo[a] = 0;
        s->hi[a] = vol->n[a];
    }
    sc_volume_desc vd;
    sc_volume_get_desc(vol, &vd);
    vd.copy_coeffs = 1;
    st = sc_volume_create(ctx, &vd, &s->vol);
    if (st == SC_OK)
        st = sc__camera_from_info(ctx, &cam->info, &s->cam);
    if (st == SC_OK)
        st = sc__session_init(s, NULL);
    if (st != SC_OK) {
        sc_session_destroy(s);
        return st;
    }
    *out = s;
    return SC_OK;
}

/* ---------------------------------------------------------------------
 * The journal and the per-pixel update
 * --------------------------------------------------------------------- */

static void sc__journal_begin(sc_session *s)
{
    if (++s->serial == 0) { /* wrapped: clear, serial 0 means untouched */
        memset(s->stamp, 0, (size_t)s->w * s->h * sizeof *s->stamp);
        s->serial = 1;
    }
    s->ntouched = 0;
    s->dirty.x0 = s->dirty.y0 = INT32_MAX;
    s->dirty.x1 = s->dirty.y1 = INT32_MIN;
}

static void sc__journal_rollback(sc_session *s)
{
    double *v = s->opts.mode == SC_UPDATE_TAU ? s->tau : s->T;
    for (size_t t = 0; t < s->ntouched; t++)
        v[s->touched[t]] = s->old_value[t];
    s->ntouched = 0;
}

/* Pixels [p0, p0 + len) of row `row` are about to change.  A batch of
 * one coefficient from a store cannot fail once its page is in hand, and
 * touches each pixel once: it needs no old values, and (for shading) no
 * stamps to list the pixels once. */
static inline void sc__journal_run(sc_session *s, int32_t row, int32_t col0, int32_t len,
                                   int single)
{
    const double *v = s->opts.mode == SC_UPDATE_TAU ? s->tau : s->T;
    int64_t p0 = (int64_t)row * s->w + col0;
    if (single && s->opts.shading) {
        for (int32_t x = 0; x < len; x++)
            s->touched[s->ntouched + x] = p0 + x;
        s->ntouched += (size_t)len;
    }
    for (int32_t x = 0; x < len && !single; x++) {
        int64_t p = p0 + x;
        if (s->stamp[p] != s->serial) {
            s->stamp[p] = s->serial;
            s->touched[s->ntouched] = p;
            s->old_value[s->ntouched] = v[p];
            s->ntouched++;
        }
    }
    if (len > 0) {
        s->dirty.y0 = row < s->dirty.y0 ? row : s->dirty.y0;
        s->dirty.y1 = row + 1 > s->dirty.y1 ? row + 1 : s->dirty.y1;
        s->dirty.x0 = col0 < s->dirty.x0 ? col0 : s->dirty.x0;
        s->dirty.x1 = col0 + len > s->dirty.x1 ? col0 + len : s->dirty.x1;
    }
}

/* Store footprints: f = dP * delta times each stored integer. */
static sc_status sc__apply_store(sc_session *s, const sc__change *ch, size_t nc)
{
    sc_store *st = s->store;
    const int wide = st->wide, W = s->w;
    const double sigma = s->opts.sigma;
    for (size_t c = 0; c < nc; c++) {
        uint64_t page;
        uint32_t local;
        if (!sc__grid_locate(&st->grid, ch[c].ijk, &page, &local))
            continue; /* checked before: cannot happen */
        if (!s->held || s->held->id != page) {
            if (s->held)
                sc__cache_put(st->cache, s->held);
            s->held = NULL;
            sc_status r = sc__cache_get(st->cache, page, &s->held);
            if (r != SC_OK)
                return r;
        }
        const sc__page *pg = s->held;
        double f = (ch[c].after - ch[c].before) * pg->delta;
        sc__rec_iter it;
        sc__row row;
        sc__rec_begin(&it, pg, local, wide);
        while (sc__rec_next(&it, &row)) {
            sc__journal_run(s, row.row, row.col0, row.len, nc == 1);
            int64_t p0 = (int64_t)row.row * W + row.col0;
            if (s->opts.mode == SC_UPDATE_TAU) {
                sc__add_run(s->tau + p0, row.w, row.len, f, wide);
            } else {
                for (int32_t x = 0; x < row.len; x++)
                    s->T[p0 + x] *= exp(-sigma * f * (double)sc__qv_at(row.w, x, wide));
            }
            s->stats.entries += (uint64_t)row.len;
        }
    }
    return SC_OK;
}

/* Apply the exact entries of one builder list (raster order: runs are
 * maximal stretches of consecutive columns in one row). */
static void sc__apply_list(sc_session *s, const sc__list *l, double dP)
{
    const double sigma = s->opts.sigma;
    for (size_t e = 0; e < l->n;) {
        size_t f = e;
        while (f + 1 < l->n && l->e[f + 1].row == l->e[e].row &&
               l->e[f + 1].col == l->e[f].col + 1)
            f++;
        int32_t row = l->e[e].row, col0 = l->e[e].col, len = (int32_t)(f - e + 1);
        sc__journal_run(s, row, col0, len, 0);
        int64_t p0 = (int64_t)row * s->w + col0;
        for (int32_t x = 0; x < len; x++) {
            if (s->opts.mode == SC_UPDATE_TAU)
                s->tau[p0 + x] += dP * l->e[e + x].w;
            else
                s->T[p0 + x] *= exp(-sigma * dP * l->e[e + x].w);
        }
        s->stats.entries += (uint64_t)len;
        e = f + 1;
    }
}

/* Storeless: exact footprints, integrated now.  Changes (sorted by index)
 * are grouped by 8^3 tiles of the mesh; a tile whose changes are dense in
 * their bounding box is integrated as one brick, otherwise each changed
 * coefficient alone. */
static sc_status sc__apply_storeless(sc_session *s, const sc__change *ch, size_t nc)
{
    enum { T = 8 };
    size_t done = 0;
    char *used = NULL;
    while (done < nc) {
        /* the changes in the tile of ch[done] (they are not contiguous in
         * index order: scan the rest) */
        int32_t t0[3], c0[3], c1[3];
        for (int a = 0; a < 3; a++)
            t0[a] = ch[done].ijk[a] / T * T;
        size_t count = 0;
        for (int a = 0; a < 3; a++) {
            c0[a] = INT32_MAX;
            c1[a] = INT32_MIN;
        }
        if (!used && !(used = sc__calloc(s->ctx, nc, 1)))
            return SC_OUT_OF_MEMORY;
        for (size_t c = done; c < nc; c++) {
            if (used[c])
                continue;
            int in = 1;
            for (int a = 0; a < 3; a++)
                in &= ch[c].ijk[a] >= t0[a] && ch[c].ijk[a] < t0[a] + T;
            if (!in)
                continue;
            count++;
            for (int a = 0; a < 3; a++) {
                c0[a] = ch[c].ijk[a] < c0[a] ? ch[c].ijk[a] : c0[a];
                c1[a] = ch[c].ijk[a] + 1 > c1[a] ? ch[c].ijk[a] + 1 : c1[a];
            }
        }
        int32_t bn[3] = {c1[0] - c0[0], c1[1] - c0[1], c1[2] - c0[2]};
        int64_t box = (int64_t)bn[0] * bn[1] * bn[2];
        int brick = box <= 4 * (int64_t)count;
        if (brick) {
            sc_status r = sc__brick_footprints(&s->bd, s->vol, s->cam, c0, c1, bn);
            if (r != SC_OK) {
                sc__free(s->ctx, used);
                return r;
            }
        }
        for (size_t c = done; c < nc; c++) {
            if (used[c])
                continue;
            int in = 1;
            for (int a = 0; a < 3; a++)
                in &= ch[c].ijk[a] >= t0[a] && ch[c].ijk[a] < t0[a] + T;
            if (!in)
                continue;
            used[c] = 1;
            const sc__list *l;
            if (brick) {
                uint32_t local = (uint32_t)(((ch[c].ijk[0] - c0[0]) * bn[1] +
                                             (ch[c].ijk[1] - c0[1])) * bn[2] +
                                            (ch[c].ijk[2] - c0[2]));
                l = &s->bd.lists[local];
            } else {
                int32_t one[3] = {1, 1, 1}, e1[3];
                for (int a = 0; a < 3; a++)
                    e1[a] = ch[c].ijk[a] + 1;
                sc_status r = sc__brick_footprints(&s->bd, s->vol, s->cam, ch[c].ijk, e1, one);
                if (r != SC_OK) {
                    sc__free(s->ctx, used);
                    return r;
                }
                l = &s->bd.lists[0];
            }
            sc__apply_list(s, l, ch[c].after - ch[c].before);
        }
        while (done < nc && used[done])
            done++;
    }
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

sc_status sc_session_edit(sc_session *s, const sc_edit *edits, size_t n, sc_rect *dirty)
{
    if (!s)
        return SC_INVALID_ARGUMENT;
    sc_context *ctx = s->ctx;
    if (dirty)
        dirty->x0 = dirty->y0 = dirty->x1 = dirty->y1 = 0;
    if (n && !edits)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "edit: edits is NULL");
    /* 1. every element valid, or nothing happens */
    for (size_t e = 0; e < n; e++) {
        const sc_edit *ed = &edits[e];
        if (ed->op != SC_EDIT_SET && ed->op != SC_EDIT_ADD)
            return sc__fail(ctx, SC_INVALID_ARGUMENT, "edit %zu: unknown operation %d", e,
                            (int)ed->op);
        int32_t ijk[3] = {ed->i, ed->j, ed->k};
        for (int a = 0; a < 3; a++) {
            if (ijk[a] < 0 || ijk[a] >= s->n[a])
                return sc__fail(ctx, SC_RANGE,
                                "edit %zu: coefficient (%d, %d, %d) is outside the %dx%dx%d mesh",
                                e, (int)ed->i, (int)ed->j, (int)ed->k, (int)s->n[0],
                                (int)s->n[1], (int)s->n[2]);
            if (ijk[a] < s->lo[a] || ijk[a] >= s->hi[a])
                return sc__fail(ctx, SC_RANGE,
                                "edit %zu: coefficient (%d, %d, %d) is outside the store's "
                                "editable region %d:%d,%d:%d,%d:%d",
                                e, (int)ed->i, (int)ed->j, (int)ed->k, (int)s->lo[0],
                                (int)s->hi[0], (int)s->lo[1], (int)s->hi[1], (int)s->lo[2],
                                (int)s->hi[2]);
        }
        if (!isfinite(ed->value))
            return sc__fail(ctx, SC_INVALID_ARGUMENT, "edit %zu: value %g is not finite", e,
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
    double *P = sc_volume_coeffs(s->vol);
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
                            e, (int)edits[e].i, (int)edits[e].j, (int)edits[e].k);
    }
    size_t keep = 0; /* drop changes that change nothing */
    for (size_t c = 0; c < nc; c++)
        if (ch[c].after != ch[c].before)
            ch[keep++] = ch[c];
    nc = keep;
    if (nc == 0)
        return SC_OK;
    /* 3. footprints, journalled */
    sc__journal_begin(s);
    sc_status st = s->store ? sc__apply_store(s, ch, nc) : sc__apply_storeless(s, ch, nc);
    if (st != SC_OK) {
        sc__journal_rollback(s);
        return st;
    }
    /* 4. commit, then shading from the new coefficients (cannot fail) */
    for (size_t c = 0; c < nc; c++)
        P[ch[c].index] = ch[c].after;
    if (s->opts.shading)
        sc__reshade(s, ch, nc);
    s->stats.edits++;
    s->stats.coefficients += nc;
    if (dirty && s->ntouched)
        *dirty = s->dirty;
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

sc_status sc_session_image(const sc_session *s, sc_image *img)
{
    if (!s || !img)
        return SC_INVALID_ARGUMENT;
    if (img->w != s->w || img->h != s->h)
        return sc__fail(s->ctx, SC_INVALID_ARGUMENT, "session image: image is %dx%d, the view %dx%d",
                        (int)img->w, (int)img->h, (int)s->w, (int)s->h);
    size_t np = (size_t)s->w * s->h;
    if (s->opts.mode == SC_UPDATE_TAU)
        memcpy(img->tau, s->tau, np * sizeof(double));
    else
        for (size_t p = 0; p < np; p++)
            img->tau[p] = s->T[p] > 0 ? -log(s->T[p]) / s->opts.sigma : INFINITY;
    memcpy(img->alpha, s->alpha, np * sizeof(double));
    img->has_shading = s->opts.shading;
    if (s->opts.shading) {
        memcpy(img->z, s->z, np * sizeof(double));
        memcpy(img->normal, s->normal, 3 * np * sizeof(double));
        memcpy(img->shade, s->shade, np * sizeof(double));
    }
    return SC_OK;
}

const double *sc_session_coeffs(const sc_session *s) { return s->vol->coeffs; }

void sc_session_get_stats(const sc_session *s, sc_session_stats *st) { *st = s->stats; }
