/* sc_session_color.c -- coloured sessions (sc_session_set_color).
 *
 * A pixel's colour is a function of the coefficients along its ray only,
 * computed front to back, so after an edit only the rays whose tau
 * changed (the journal's touched pixels) can change, and on each only
 * from the edit's box on.  Every ray keeps marks: its state at eight
 * points along it (sc__color_marks).  An edit integrates a touched ray
 * from the mark before the box to the mark after it; past that q is as
 * before and tau is shifted by a constant, so the rest of the light is
 * the old one times exp(-sigma shift).  The box is the changed cells'
 * (a bit a cell of the edit's box): a ray through a brush's box is
 * integrated from the mark before the first cell it meets whose q
 * changed, not from the box's face.  The result equals a full coloured
 * render within the tolerance.  Undo and redo integrate their rays whole,
 * so that they give back the bits the ray had (a full render's). */
#include "sc_session_internal.h"

#include "sc_color.h"
#include "sc_parallel.h"

#include <string.h>

struct sc__session_color {
    sc__color_field field;
    double *rgba[SC__MAX_VIEWS], *err[SC__MAX_VIEWS];
    sc__color_marks *marks[SC__MAX_VIEWS];
    int nviews;
    sc__color_edit edit; /* the cells whose q the last edit changed */
    uint64_t *bits;      /* edit.bits' words (NULL: none), bits_words of them */
    size_t bits_words;
};

typedef struct sc__color_task {
    const sc__session_color *c;
    const sc_camera *cam;
    int32_t w;
    double *rgba, *err;
    sc__color_marks *marks;
    const sc__color_edit *edit; /* NULL: whole rays */
    const char *pixels;    /* the first pixel's int64 index; NULL: all, in order */
    size_t stride;         /* bytes from one index to the next */
    size_t n;
} sc__color_task;

#define SC__COLOR_CHUNK 64

static sc_status sc__color_chunk(void *p, size_t task, int worker)
{
    (void)worker;
    const sc__color_task *t = p;
    size_t end = (task + 1) * SC__COLOR_CHUNK < t->n ? (task + 1) * SC__COLOR_CHUNK : t->n;
    for (size_t i = task * SC__COLOR_CHUNK; i < end; i++) {
        int64_t x = (int64_t)i;
        if (t->pixels)
            memcpy(&x, t->pixels + i * t->stride, sizeof x);
        sc__color_ray(&t->c->field, t->cam, (int32_t)(x % t->w), (int32_t)(x / t->w),
                      t->marks + x, t->edit, t->rgba + 4 * x, t->err + x);
    }
    return SC_OK;
}

/* Integrate the rays of n pixels of view k, whose int64 indices stand
 * stride bytes apart from pixels (NULL: every pixel); edit: only from
 * the last edit's box on (else whole). */
static void sc__color_rays(sc_session *s, int k, const void *pixels, size_t stride, size_t n,
                           int edit)
{
    sc__session_color *c = s->color;
    const sc__view *v = &s->views[k];
    sc__color_task t = {c,      v->cam, v->w,   c->rgba[k], c->err[k], c->marks[k],
                        edit ? &c->edit : NULL, pixels, stride, n};
    size_t chunks = (n + SC__COLOR_CHUNK - 1) / SC__COLOR_CHUNK;
    sc__parallel par = {chunks, c->field.o.threads, sc__color_chunk, &t, NULL, NULL, "color"};
    if (sc__parallel_for(s->ctx, &par) != SC_OK) /* no thread to be had: here, then */
        for (size_t i = 0; i < chunks; i++)
            sc__color_chunk(&t, i, 0);
}

static sc_status sc__color_view_planes(sc_session *s, int k)
{
    sc__session_color *c = s->color;
    size_t np = (size_t)s->views[k].w * s->views[k].h;
    c->rgba[k] = sc__alloc(s->ctx, 4 * np * sizeof(double));
    c->err[k] = sc__alloc(s->ctx, np * sizeof(double));
    c->marks[k] = sc__alloc(s->ctx, np * sizeof(sc__color_marks));
    if (!c->rgba[k] || !c->err[k] || !c->marks[k])
        return sc__fail(s->ctx, SC_OUT_OF_MEMORY,
                        "session color: no memory for a %dx%d view (%zu bytes a pixel)",
                        (int)s->views[k].w, (int)s->views[k].h,
                        5 * sizeof(double) + sizeof(sc__color_marks));
    c->nviews = k + 1;
    sc__color_rays(s, k, NULL, 0, np, 0);
    return SC_OK;
}

void sc__color_free(sc_session *s)
{
    sc__session_color *c = s->color;
    if (!c)
        return;
    for (int k = 0; k < SC__MAX_VIEWS; k++) {
        sc__free(s->ctx, c->rgba[k]);
        sc__free(s->ctx, c->err[k]);
        sc__free(s->ctx, c->marks[k]);
    }
    sc__color_field_free(&c->field);
    sc__free(s->ctx, c->bits);
    sc__free(s->ctx, c);
    s->color = NULL;
}

sc_status sc_session_set_color(sc_session *s, const sc_color_opts *opts)
{
    if (!s)
        return SC_INVALID_ARGUMENT;
    sc__color_free(s);
    if (!opts)
        return SC_OK;
    sc__session_color *c = sc__calloc(s->ctx, 1, sizeof *c);
    if (!c)
        return sc__fail(s->ctx, SC_OUT_OF_MEMORY, "session color: out of memory");
    sc_status st = sc__color_field_make(s->vol, opts, 1, &c->field);
    if (st != SC_OK) {
        sc__free(s->ctx, c);
        return st;
    }
    s->color = c;
    for (int k = 0; k < s->nviews && st == SC_OK; k++)
        st = sc__color_view_planes(s, k);
    if (st != SC_OK)
        sc__color_free(s);
    return st;
}

sc_status sc__color_add_view(sc_session *s, int k)
{
    return s->color ? sc__color_view_planes(s, k) : SC_OK;
}

/* edit.bits for the changes ch (edit's box set, cells of it): each
 * coefficient's o^3 cells.  Where that is more work than it can save (a
 * box of more than 2^24 cells, or more changes than cells) or the words
 * cannot be had, bits NULL: the whole box. */
static void sc__color_mark_cells(sc_session *s, const sc__change *ch, size_t nc, size_t cells)
{
    sc__session_color *c = s->color;
    const sc_volume *vol = s->vol;
    c->edit.bits = NULL;
    if (cells > ((size_t)1 << 24) || nc > cells)
        return;
    size_t words = (cells + 63) / 64;
    if (words > c->bits_words) {
        uint64_t *b = sc__alloc(s->ctx, words * sizeof *b);
        if (!b)
            return;
        sc__free(s->ctx, c->bits);
        c->bits = b;
        c->bits_words = words;
    }
    memset(c->bits, 0, words * sizeof *c->bits);
    const int64_t ny = (int64_t)c->edit.hi[1] - c->edit.lo[1] + 1,
                  nz = (int64_t)c->edit.hi[2] - c->edit.lo[2] + 1;
    for (size_t i = 0; i < nc; i++)
        for (int a = 0; a < vol->o[0]; a++)
            for (int b = 0; b < vol->o[1]; b++)
                for (int d = 0; d < vol->o[2]; d++) {
                    int64_t x = (((int64_t)ch[i].ijk[0] + a - c->edit.lo[0]) * ny +
                                 (ch[i].ijk[1] + b - c->edit.lo[1])) * nz +
                                (ch[i].ijk[2] + d - c->edit.lo[2]);
                    c->bits[x >> 6] |= (uint64_t)1 << (x & 63);
                }
    c->edit.bits = c->bits;
}

void sc__color_update(sc_session *s, const sc__change *ch, size_t nc, int from_journal)
{
    if (!s->color || !nc)
        return;
    int32_t lo[3], hi[3]; /* the box of the changed coefficients */
    memcpy(lo, ch[0].ijk, sizeof lo);
    memcpy(hi, ch[0].ijk, sizeof hi);
    for (size_t i = 1; i < nc; i++)
        for (int a = 0; a < 3; a++) {
            lo[a] = ch[i].ijk[a] < lo[a] ? ch[i].ijk[a] : lo[a];
            hi[a] = ch[i].ijk[a] > hi[a] ? ch[i].ijk[a] : hi[a];
        }
    sc__session_color *c = s->color;
    sc__color_field_refresh(&c->field, lo, hi);
    const sc_volume *vol = s->vol;
    size_t cells = 1; /* (at most 2^24 + 1 counts: no overflow) */
    for (int a = 0; a < 3; a++) { /* the cells whose blocks hold them */
        c->edit.lo[a] = lo[a];
        c->edit.hi[a] = hi[a] + vol->o[a] - 1;
        size_t n = (size_t)(c->edit.hi[a] - c->edit.lo[a] + 1);
        cells = cells > ((size_t)1 << 24) || n > ((size_t)1 << 24) ? ((size_t)1 << 24) + 1
                                                                   : cells * n;
    }
    sc__color_mark_cells(s, ch, nc, cells);
    if (from_journal)
        for (int k = 0; k < s->nviews; k++)
            sc__color_rays(s, k, s->views[k].touched, sizeof(int64_t), s->views[k].ntouched, 1);
}

void sc__color_update_pixels(sc_session *s, int k, const void *pixels, size_t stride, size_t n)
{
    if (s->color)
        sc__color_rays(s, k, pixels, stride, n, 0);
}

sc_status sc_session_view_color(const sc_session *s, int view, const sc_rect *rect, double *rgba,
                                double *err)
{
    if (!s)
        return SC_INVALID_ARGUMENT;
    if (!s->color)
        return sc__fail(s->ctx, SC_INVALID_ARGUMENT,
                        "session color: the session has no colour (sc_session_set_color)");
    if (view < 0 || view >= s->nviews)
        return sc__fail(s->ctx, SC_RANGE, "session color: view %d of %d", view, s->nviews);
    const sc__view *v = &s->views[view];
    sc_rect r;
    sc_status st = sc__rect_in(s->ctx, "session color", rect, v->w, v->h, &r);
    if (st != SC_OK)
        return st;
    sc__color_rect_copy(s->color->rgba[view], s->color->err[view], v->w, &r, rgba, err);
    return SC_OK;
}
