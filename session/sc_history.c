/* sc_history.c -- exact undo and redo of a session's batches.
 *
 * Adding a change to tau and then subtracting it is not exact in floating
 * point, and shading would have to be cast again: so a record keeps every
 * value a batch wrote, before and after (the coefficients, each touched
 * pixel's tau or T, each reshaded pixel's z, normal and shade).  Undo
 * writes the befores back, newest first; redo writes the afters, oldest
 * first: either way the session returns to the same bits.  The batch
 * journal and the shading undo of sc_session.c already hold the befores;
 * the afters are read from the planes once the batch has committed.
 *
 * Records form one list, oldest first, with a cursor after the last one
 * applied; a new batch drops the records after the cursor (the redo
 * branch).  Batches between sc_session_step_begin and _end share a step,
 * and undo and redo move whole steps.  Over the byte budget the oldest
 * steps are dropped; if the step in progress alone is too large, it and
 * everything before it go, and its later batches are not recorded (an
 * older step cannot be undone across one that cannot). */
#include "sc_session_internal.h"

#include <string.h>

typedef struct sc__hist_pix { /* p first: sc__rec_color reads it in place */
    int64_t p;
    double before, after;
} sc__hist_pix;

typedef struct sc__hist_shade {
    int64_t p;
    double before[5], after[5]; /* z, normal, shade */
} sc__hist_shade;

typedef struct sc__hist_view {
    size_t npix, nshade;
    sc__hist_pix *pix;
    sc__hist_shade *shade;
    sc_rect dirty;
} sc__hist_view;

typedef struct sc__hist_rec {
    struct sc__hist_rec *prev, *next;
    uint64_t step;
    size_t bytes, nc;
    sc__change *coefs;
    int nviews;
    sc__hist_view views[]; /* then the arrays, in the same allocation */
} sc__hist_rec;

struct sc__history {
    size_t max_bytes, bytes;
    sc__hist_rec *head, *tail; /* oldest, newest */
    sc__hist_rec *cur;         /* the last applied record (NULL: none) */
    uint64_t steps;            /* the last step number given out */
    int open;                  /* between step_begin and step_end */
    uint64_t lost;             /* a step too large to keep (0: none) */
};

static void sc__rec_unlink(sc__history *h, sc__hist_rec *r)
{
    if (r->prev)
        r->prev->next = r->next;
    else
        h->head = r->next;
    if (r->next)
        r->next->prev = r->prev;
    else
        h->tail = r->prev;
    if (h->cur == r)
        h->cur = r->prev;
    h->bytes -= r->bytes;
}

/* Drop the records after the cursor (what redo would have applied). */
static void sc__drop_redo(sc_context *ctx, sc__history *h)
{
    sc__hist_rec *r = h->cur ? h->cur->next : h->head;
    while (r) {
        sc__hist_rec *next = r->next;
        sc__rec_unlink(h, r);
        sc__free(ctx, r);
        r = next;
    }
}

/* Drop the oldest step whole. */
static void sc__drop_oldest(sc_context *ctx, sc__history *h)
{
    uint64_t step = h->head->step;
    while (h->head && h->head->step == step) {
        sc__hist_rec *r = h->head;
        sc__rec_unlink(h, r);
        sc__free(ctx, r);
    }
}

void sc__history_clear(sc_session *s)
{
    sc__history *h = s->history;
    if (!h)
        return;
    h->cur = h->tail;
    while (h->head)
        sc__drop_oldest(s->ctx, h);
    h->lost = h->open ? h->steps : 0;
}

void sc__history_free(sc_session *s)
{
    sc__history_clear(s);
    sc__free(s->ctx, s->history);
    s->history = NULL;
}

static size_t sc__align8(size_t n) { return (n + 7) & ~(size_t)7; }

sc_status sc__history_record(sc_session *s, size_t nc)
{
    sc__history *h = s->history;
    if (!h)
        return SC_OK;
    uint64_t step = h->open ? h->steps : ++h->steps;
    if (step == h->lost) {
        sc__drop_redo(s->ctx, h);
        return SC_OK;
    }
    size_t bytes = sc__align8(sizeof(sc__hist_rec) + (size_t)s->nviews * sizeof(sc__hist_view)) +
                   nc * sizeof(sc__change);
    for (int k = 0; k < s->nviews; k++) {
        const sc__view *v = &s->views[k];
        bytes += v->ntouched * sizeof(sc__hist_pix);
        if (s->opts.shading)
            bytes += v->nundo * sizeof(sc__hist_shade);
    }
    if (bytes > h->max_bytes) { /* too large to keep: this step cannot be undone */
        sc__drop_redo(s->ctx, h);
        sc__history_clear(s);
        h->lost = step;
        return SC_OK;
    }
    sc__hist_rec *r = sc__alloc(s->ctx, bytes);
    if (!r) { /* the caller undoes the batch: the history stays as it was */
        if (!h->open)
            h->steps--;
        return sc__fail(s->ctx, SC_OUT_OF_MEMORY,
                        "edit: no memory for its undo record (%zu bytes); nothing changed",
                        bytes);
    }
    sc__drop_redo(s->ctx, h); /* a new batch: what redo would have applied goes */
    r->step = step;
    r->bytes = bytes;
    r->nc = nc;
    r->nviews = s->nviews;
    char *at = (char *)r + sc__align8(sizeof(sc__hist_rec) +
                                      (size_t)s->nviews * sizeof(sc__hist_view));
    r->coefs = (sc__change *)at;
    memcpy(r->coefs, s->changes, nc * sizeof(sc__change));
    at += nc * sizeof(sc__change);
    for (int k = 0; k < s->nviews; k++) {
        const sc__view *v = &s->views[k];
        sc__hist_view *hv = &r->views[k];
        const double *val = s->opts.mode == SC_UPDATE_TAU ? v->tau : v->T;
        hv->dirty = v->dirty;
        hv->npix = v->ntouched;
        hv->pix = (sc__hist_pix *)at;
        at += hv->npix * sizeof(sc__hist_pix);
        for (size_t t = 0; t < hv->npix; t++) {
            int64_t p = v->touched[t];
            hv->pix[t] = (sc__hist_pix){p, v->old_value[t], val[p]};
        }
        hv->nshade = s->opts.shading ? v->nundo : 0;
        hv->shade = (sc__hist_shade *)at;
        at += hv->nshade * sizeof(sc__hist_shade);
        for (size_t t = 0; t < hv->nshade; t++) {
            const sc__shade_undo *u = &v->undo[t];
            sc__hist_shade *e = &hv->shade[t];
            e->p = u->p;
            e->before[0] = u->z;
            memcpy(e->before + 1, u->normal, sizeof u->normal);
            e->before[4] = u->shade;
            e->after[0] = v->z[u->p];
            memcpy(e->after + 1, v->normal + 3 * u->p, 3 * sizeof(double));
            e->after[4] = v->shade[u->p];
        }
    }
    r->prev = h->tail;
    r->next = NULL;
    if (h->tail)
        h->tail->next = r;
    else
        h->head = r;
    h->tail = h->cur = r;
    h->bytes += bytes;
    while (h->bytes > h->max_bytes) {
        int current = h->head->step == step;
        sc__drop_oldest(s->ctx, h);
        if (current) { /* the step in progress went: record no more of it */
            h->lost = step;
            break;
        }
    }
    return SC_OK;
}

static void sc__rect_union(sc_rect *a, const sc_rect *b)
{
    if (b->x0 >= b->x1)
        return;
    if (a->x0 >= a->x1) {
        *a = *b;
        return;
    }
    a->x0 = b->x0 < a->x0 ? b->x0 : a->x0;
    a->y0 = b->y0 < a->y0 ? b->y0 : a->y0;
    a->x1 = b->x1 > a->x1 ? b->x1 : a->x1;
    a->y1 = b->y1 > a->y1 ? b->y1 : a->y1;
}

/* Write one record's values back (undo: the befores, in reverse) or
 * forward (redo: the afters, in order). */
static void sc__rec_write(sc_session *s, const sc__hist_rec *r, int undo, sc_rect *rects)
{
    double *P = sc_volume_coeffs(s->vol);
    for (size_t i = 0; i < r->nc; i++) {
        const sc__change *c = &r->coefs[undo ? r->nc - 1 - i : i];
        P[c->index] = undo ? c->before : c->after;
    }
    for (int k = 0; k < r->nviews; k++) {
        sc__view *v = &s->views[k];
        const sc__hist_view *hv = &r->views[k];
        double *val = s->opts.mode == SC_UPDATE_TAU ? v->tau : v->T;
        for (size_t t = 0; t < hv->npix; t++) {
            const sc__hist_pix *e = &hv->pix[undo ? hv->npix - 1 - t : t];
            val[e->p] = undo ? e->before : e->after;
        }
        for (size_t t = 0; t < hv->nshade; t++) {
            const sc__hist_shade *e = &hv->shade[undo ? hv->nshade - 1 - t : t];
            const double *x = undo ? e->before : e->after;
            v->z[e->p] = x[0];
            memcpy(v->normal + 3 * e->p, x + 1, 3 * sizeof(double));
            v->shade[e->p] = x[4];
        }
        sc__rect_union(&rects[k], &hv->dirty);
    }
}

/* Colour after a record was written: the bounds around its changes, then
 * the rays of its pixels, from the coefficients now. */
static void sc__rec_color(sc_session *s, const sc__hist_rec *r)
{
    if (!s->color)
        return;
    sc__color_update(s, r->coefs, r->nc, 0);
    for (int k = 0; k < r->nviews; k++) /* one call a view, over the records' p */
        sc__color_update_pixels(s, k, r->views[k].pix, sizeof(sc__hist_pix), r->views[k].npix);
}

static sc_status sc__history_move(sc_session *s, int undo, sc_rect *dirty)
{
    const char *what = undo ? "undo" : "redo";
    if (dirty)
        dirty->x0 = dirty->y0 = dirty->x1 = dirty->y1 = 0;
    sc__history *h = s->history;
    if (!h)
        return sc__fail(s->ctx, SC_INVALID_ARGUMENT,
                        "%s: the session keeps no history (sc_session_set_history)", what);
    h->open = 0;
    sc__hist_rec *r = undo ? h->cur : h->cur ? h->cur->next : h->head;
    if (!r)
        return sc__fail(s->ctx, SC_RANGE, "%s: nothing to %s", what, what);
    sc_rect rects[SC__MAX_VIEWS];
    memset(rects, 0, sizeof rects);
    uint64_t step = r->step;
    while (r && r->step == step) {
        sc__rec_write(s, r, undo, rects);
        sc__rec_color(s, r);
        h->cur = undo ? r->prev : r;
        r = undo ? r->prev : r->next;
    }
    for (int k = 0; k < s->nviews; k++) {
        s->views[k].dirty = rects[k];
        sc__rect_union(&s->views[k].pending, &rects[k]);
    }
    if (dirty && rects[0].x0 < rects[0].x1)
        *dirty = rects[0];
    return SC_OK;
}

sc_status sc_session_set_history(sc_session *s, size_t max_bytes)
{
    if (!s)
        return SC_INVALID_ARGUMENT;
    if (max_bytes == 0) {
        sc__history_free(s);
        return SC_OK;
    }
    if (!s->history) {
        s->history = sc__calloc(s->ctx, 1, sizeof *s->history);
        if (!s->history)
            return sc__fail(s->ctx, SC_OUT_OF_MEMORY, "history: out of memory");
    }
    sc__history *h = s->history;
    h->max_bytes = max_bytes;
    while (h->head && h->bytes > h->max_bytes)
        sc__drop_oldest(s->ctx, h);
    return SC_OK;
}

void sc_session_step_begin(sc_session *s)
{
    if (s && s->history) {
        s->history->open = 1;
        s->history->steps++;
    }
}

void sc_session_step_end(sc_session *s)
{
    if (s && s->history)
        s->history->open = 0;
}

sc_status sc_session_undo(sc_session *s, sc_rect *dirty)
{
    return s ? sc__history_move(s, 1, dirty) : SC_INVALID_ARGUMENT;
}

sc_status sc_session_redo(sc_session *s, sc_rect *dirty)
{
    return s ? sc__history_move(s, 0, dirty) : SC_INVALID_ARGUMENT;
}

void sc_session_get_history(const sc_session *s, sc_history_info *info)
{
    memset(info, 0, sizeof *info);
    const sc__history *h = s ? s->history : NULL;
    if (!h)
        return;
    info->max_bytes = h->max_bytes;
    info->bytes = h->bytes;
    uint64_t last = 0;
    int after = h->cur == NULL;
    for (const sc__hist_rec *r = h->head; r; r = r->next) {
        if (r->step != last || r == h->head) {
            if (after)
                info->redo_steps++;
            else
                info->undo_steps++;
        }
        last = r->step;
        if (r == h->cur)
            after = 1;
    }
}
