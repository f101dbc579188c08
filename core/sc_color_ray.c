/* sc_color_ray.c -- emission and absorption along one ray (sc_color.h):
 * the walk through a ray's cell segments front to back, each integrated
 * by sc_color_segment.h, and a session's marks along it.  A kernel
 * source: compiled once per instruction set (sc_cpu.h), each copy
 * exporting its table. */
#include "sc_color.h"

#include "sc_color_segment.h"
#include "sc_cpu.h"
#include "sc_internal.h"
#include "sc_traverse.h"

#include <math.h>
#include <string.h>

/* Where marks may go, while a ray's first whole integration runs: the
 * start and the state before every stride-th non-empty segment, up to
 * SC__MARK_CANDS of them; when full, every other one is dropped and the
 * stride doubled, so that they stay evenly spread over the segments. */
#define SC__MARK_CANDS 64
typedef struct sc__mark_cands {
    double s[SC__MARK_CANDS];
    sc__color_state st[SC__MARK_CANDS];
    int n;
    int64_t seen, stride;
} sc__mark_cands;

static void sc__cands_add(sc__mark_cands *c, double s0, const sc__color_state *st)
{
    if (c->seen++ % c->stride)
        return;
    if (c->n == SC__MARK_CANDS) {
        for (int i = 0; 2 * i < SC__MARK_CANDS; i++) {
            c->s[i] = c->s[2 * i];
            c->st[i] = c->st[2 * i];
        }
        c->n = SC__MARK_CANDS / 2;
        c->stride *= 2;
        if ((c->seen - 1) % c->stride)
            return;
    }
    c->s[c->n] = s0;
    c->st[c->n++] = *st;
}

/* Marks 1.. from the candidates, evenly by index (each of the first ones
 * where there are fewer than marks), the rest at INFINITY with the state
 * at the end; nmarks: all of them, or those placed when the ray stopped
 * early (the later ones not passed). */
static void sc__marks_place(sc__color_marks *mk, const sc__mark_cands *c,
                            const sc__color_state *end, int stopped)
{
    const int n = c->n, K = SC__COLOR_MARKS - 1;
    int placed = 1;
    for (int m = 1; m < SC__COLOR_MARKS; m++) {
        int i = n >= K ? (m - 1) * n / K : m - 1;
        if (i < n) {
            mk->s[m] = c->s[i];
            mk->at[m] = c->st[i];
            placed = m + 1;
        } else {
            mk->s[m] = INFINITY;
            mk->at[m] = *end;
        }
    }
    mk->nmarks = stopped ? placed : SC__COLOR_MARKS;
}

/* (The offsets are >= 0: unsigned, so that / is a shift.) */
static size_t sc__box_index(const sc__color_field *f, const int cell[3])
{
    const sc_volume *v = f->vol;
    unsigned b[3];
    for (int a = 0; a < 3; a++)
        b[a] = (unsigned)(cell[a] - v->cell_lo[a]) / SC__COLOR_BOX;
    return ((size_t)b[0] * (size_t)f->M[1] + b[1]) * (size_t)f->M[2] + b[2];
}

/* Where r leaves the occupancy box of cell: the first of the box's exit
 * planes, each at the walk's own crossing time (m - p0) / dp, so that a
 * walk started there goes on with the segments of the walk through D. */
static double sc__box_exit(const sc__color_field *f, const sc__ray *r, const int cell[3])
{
    const sc_volume *v = f->vol;
    double s = r->sb;
    for (int a = 0; a < 3; a++) {
        if (r->dp[a] == 0)
            continue;
        int b0 = v->cell_lo[a] + (cell[a] - v->cell_lo[a]) / SC__COLOR_BOX * SC__COLOR_BOX;
        double face = r->dp[a] > 0 ? (double)(b0 + SC__COLOR_BOX) : (double)b0;
        double t = (face - r->p0[a]) * r->inv_dp[a];
        s = t < s ? t : s;
    }
    return s;
}

/* The state at a point past an edit's box, from its old value o there:
 * beyond the box q is as before and tau is shifted by d, so every later
 * piece's light and estimate scale by g = exp(-sigma d); base is the new
 * state, and at the old one, where the two integrations meet. */
static sc__color_state sc__color_rescale(const sc__color_state *base, const sc__color_state *at,
                                         const sc__color_state *o, double d, double g)
{
    sc__color_state r;
    for (int c = 0; c < 3; c++)
        r.I[c] = base->I[c] + g * (o->I[c] - at->I[c]);
    r.tau = o->tau + d;
    r.err = base->err + g * (o->err - at->err);
    return r;
}

/* A walk's place: the state, the next mark to record, and what is not
 * integrated (segments that start before from). */
typedef struct sc__walk {
    sc__color_state st;
    double T, from;
    int32_t next;
} sc__walk;

/* The marks from old's mark m on and its end, moved onto the new state
 * at mark m (x->st); 1 if that ends the ray as old had ended, 0 if old had
 * stopped early and now may not (the walk goes on from old's stop). */
static int sc__color_resume(const sc__color_field *f, sc__walk *x, sc__color_marks *mk,
                            const sc__color_marks *old, int32_t m)
{
    const sc__color_state *at = &old->at[m], base = x->st;
    double d = base.tau - at->tau, g = exp(-f->sigma * d);
    for (int32_t k = m; k < old->nmarks; k++)
        mk->at[k] = sc__color_rescale(&base, at, &old->at[k], d, g);
    x->st = sc__color_rescale(&base, at, &old->end, d, g);
    x->T = exp(-f->sigma * x->st.tau);
    x->next = old->nmarks;
    if (!old->stopped || sc__color_done(f, &x->st, x->T)) {
        mk->end = x->st;
        mk->nmarks = old->nmarks;
        mk->reach = old->reach;
        mk->stopped = old->stopped;
        return 1;
    }
    x->from = old->reach;
    return 0;
}

/* Integrate r's segments that start at or after x->from (the state
 * before them x->st, marks from x->next on), into mk.  The walk starts at
 * from, one of the walk's own crossing times (a mark's position), so its
 * segments are the whole walk's.  Segments with nothing to integrate cost
 * one look-up: a box of cells with q <= 0 throughout is stepped over at
 * once, the walk started again at the box's exit (the same segments after
 * it).  place: a whole integration for a session, which places the
 * marks (mk->s); mk->nmarks 0 and not place: a render's, without marks.
 * With old (the marks before an edit), from old's mark resume_m
 * on (past the edit's box) the marks and the end are old's, rescaled. */
static void sc__color_walk(const sc__color_field *f, const sc__ray *r, sc__walk x,
                           sc__color_marks *mk, const sc__color_marks *old, int32_t resume_m,
                           int place)
{
    sc__walker w;
    sc__walker_start(&w, f->vol->lo, f->vol->hi, r, x.from > r->sa ? x.from : r->sa);
    sc__segment seg = {0, 0, {0, 0, 0}}; /* (set by each step) */
    sc__color_cellinfo cell;
    int64_t budget = f->o.max_pieces;
    sc__mark_cands cands;
    cands.n = 0, cands.seen = 0, cands.stride = 1;
    if (place) {
        mk->s[0] = r->sa;
        mk->at[0] = x.st;
    }
    if (place || !mk->nmarks) /* placed at the end, or none wanted */
        x.next = SC__COLOR_MARKS;
    double mark_s = x.next < SC__COLOR_MARKS ? mk->s[x.next] : INFINITY;
    double resume_s = old ? old->s[resume_m] : INFINITY;
    while (sc__walker_next(&w, &seg)) {
        /* the box's occupancy first: one byte in a small array, then the
         * cell's bit, where the cell's bound would be a cache miss */
        int occupied = f->occ[sc__box_index(f, seg.cell)], before = seg.s0 < x.from;
        if (occupied && !before) {
            if (!sc__color_pos(f, sc__color_cell(f, seg.cell)))
                continue; /* q <= 0 in this cell */
        } else {
            /* nothing to integrate in the rest of the box either (q <= 0
             * throughout, or it ends before from): step over it */
            double e = sc__box_exit(f, r, seg.cell);
            if (occupied && e > x.from)
                continue;
            if (!(e < r->sb))
                break; /* the chord ends in this box */
            if (e > seg.s1) /* the walk from the box's exit on */
                sc__walker_start(&w, f->vol->lo, f->vol->hi, r, e);
            continue;
        }
        if (seg.s0 >= resume_s) {
            /* the marks between the box and resume_m, passed over empty
             * cells: the state now (no light has changed it since) */
            while (x.next < resume_m)
                mk->at[x.next++] = x.st;
            if (sc__color_resume(f, &x, mk, old, resume_m))
                return;
            old = NULL, resume_s = INFINITY;
            mark_s = x.next < SC__COLOR_MARKS ? mk->s[x.next] : INFINITY;
            if (seg.s0 < x.from)
                continue;
        }
        if (place)
            sc__cands_add(&cands, seg.s0, &x.st);
        while (seg.s0 >= mark_s) { /* the marks this segment passed */
            mk->at[x.next++] = x.st;
            mark_s = x.next < SC__COLOR_MARKS ? mk->s[x.next] : INFINITY;
        }
        if (sc__color_cell_make(f, seg.cell, &cell))
            sc__color_segment(f, &cell, r, &seg, &x.st.tau, &x.T, x.st.I, &x.st.err, &budget);
        if (sc__color_done(f, &x.st, x.T)) {
            mk->end = x.st, mk->reach = seg.s1, mk->stopped = 1;
            if (place)
                sc__marks_place(mk, &cands, &x.st, 1);
            else
                mk->nmarks = x.next;
            return;
        }
    }
    if (old) {
        while (x.next < resume_m)
            mk->at[x.next++] = x.st;
        if (sc__color_resume(f, &x, mk, old, resume_m))
            return; /* (old ended as the ray: no stop after its mark) */
    }
    if (place)
        sc__marks_place(mk, &cands, &x.st, 0);
    while (x.next < SC__COLOR_MARKS)
        mk->at[x.next++] = x.st;
    mk->end = x.st, mk->nmarks = SC__COLOR_MARKS, mk->reach = r->sb, mk->stopped = 0;
}

/* Where b (r clipped to the edit's box) meets the edit's changed cells:
 * [*e, *x] from the first one's start to the last one's end; 0 if none
 * (q is as it was all along the ray). */
static int sc__edit_span(const sc__color_edit *edit, const double lo[3], const double hi[3],
                         const sc__ray *b, double *e, double *x)
{
    if (!edit->bits) {
        *e = b->sa, *x = b->sb;
        return 1;
    }
    const int64_t ny = (int64_t)edit->hi[1] - edit->lo[1] + 1,
                  nz = (int64_t)edit->hi[2] - edit->lo[2] + 1;
    sc__walker w;
    sc__walker_init_box(&w, lo, hi, b);
    sc__segment seg;
    int found = 0;
    while (sc__walker_next(&w, &seg)) {
        int64_t i = (((int64_t)seg.cell[0] - edit->lo[0]) * ny + (seg.cell[1] - edit->lo[1])) * nz +
                    (seg.cell[2] - edit->lo[2]);
        if (!((edit->bits[i >> 6] >> (i & 63)) & 1))
            continue;
        if (!found)
            *e = seg.s0;
        *x = seg.s1;
        found = 1;
    }
    return found;
}

static void sc__color_ray_k(const sc__color_field *f, const sc_camera *cam, int32_t col,
                            int32_t row, sc__color_marks *mk, const sc__color_edit *edit,
                            double out[4], double *err_out)
{
    double org[3], dir[3], smin;
    sc__color_marks local;
    sc__walk start = {{{0, 0, 0}, 0, 0}, 1, -INFINITY, 0};
    sc_camera_pixel_ray(cam, col, row, org, dir, &smin);
    sc__ray r;
    if (sc__ray_setup(f->vol, org, dir, smin, &r) != 1) {
        mk = mk ? mk : &local;
        memset(mk, 0, sizeof *mk);
    } else if (!mk || !edit) { /* the whole ray, front to back */
        local.nmarks = 0; /* a render's ray: no marks */
        sc__color_walk(f, &r, start, mk ? mk : &local, NULL, 0, mk != NULL);
        mk = mk ? mk : &local;
    } else {
        /* An edit whose changed cells the ray meets on [e, x]: every
         * segment before e is as it was, and so is q from x on.  Integrate
         * from the last mark at or before e (one the ray reached) to the
         * first at or after x, and take the rest from the old marks. */
        double lo[3], hi[3], e, x_end;
        for (int a = 0; a < 3; a++) { /* the box's cells inside D */
            lo[a] = edit->lo[a] > f->vol->lo[a] ? edit->lo[a] : f->vol->lo[a];
            hi[a] = edit->hi[a] + 1.0 < f->vol->hi[a] ? edit->hi[a] + 1.0 : f->vol->hi[a];
        }
        sc__ray b;
        if (sc__ray_clip_box(&r, lo, hi, &b) && sc__edit_span(edit, lo, hi, &b, &e, &x_end) &&
            !(mk->stopped && e >= mk->reach)) {
            int32_t m0 = 0, mj = 0;
            while (m0 + 1 < mk->nmarks && mk->s[m0 + 1] <= e)
                m0++;
            while (mj < SC__COLOR_MARKS && mk->s[mj] < x_end)
                mj++;
            sc__color_marks old = *mk;
            sc__walk x = {old.at[m0], exp(-f->sigma * old.at[m0].tau), old.s[m0], m0};
            int resume = mj < old.nmarks;
            sc__color_walk(f, &r, x, mk, resume ? &old : NULL, resume ? mj : 0, 0);
        }
    }
    sc__color_out(f, &mk->end, mk->stopped, out, err_out);
}

static int sc__color_chord_k(const sc__color_field *f, const double org[3], const double dir[3],
                             double smin, sc__color_state *st)
{
    sc__ray r;
    if (sc__ray_setup(f->vol, org, dir, smin, &r) != 1)
        return 0;
    sc__color_marks mk;
    mk.nmarks = 0; /* a render's ray: no marks */
    sc__walk x = {*st, exp(-f->sigma * st->tau), -INFINITY, 0};
    sc__color_walk(f, &r, x, &mk, NULL, 0, 0);
    *st = mk.end;
    return mk.stopped;
}

/* The piece [pos, pos + h] of m's current segment: its polynomial into Q
 * (added), its bounds into *qhi, *qlo. */
static int sc__member_poly(sc__color_member *m, double pos, double h, double *Q, double *qhi,
                           double *qlo)
{
    const sc_volume *vol = m->f->vol;
    if (m->fresh) {
        size_t ci = sc__color_cell(m->f, m->seg.cell);
        m->qhi = m->f->qmax[ci];
        m->qlo = -(double)m->f->qneg[ci];
        m->P = sc__block(vol, m->seg.cell, m->local, &m->si, &m->sj);
        m->fresh = 0;
    }
    double f0[3], L[3], q[SC_MAX_DEGREE + 1];
    for (int a = 0; a < 3; a++) {
        f0[a] = (m->r.p0[a] - m->seg.cell[a]) + pos * m->r.dp[a];
        L[a] = h * m->r.dp[a];
    }
    int deg = sc__color_seg_poly(m->P, m->si, m->sj, vol->o, f0, L, q);
    for (int k = 0; k <= deg; k++)
        Q[k] += q[k];
    *qhi += m->qhi;
    *qlo += m->qlo;
    return deg;
}

static int sc__color_chords_k(const sc__color_field *const *f, int nf, sc__color_member *mb,
                              const double org[3], const double dir[3], double smin,
                              sc__color_state *st)
{
    const sc__color_field *job = f[0];
    const sc_transfer *tf = job->o.transfer;
    int n = 0;
    for (int i = 0; i < nf; i++) {
        sc__color_member *m = &mb[n];
        if (sc__ray_setup(f[i]->vol, org, dir, smin, &m->r) != 1)
            continue;
        m->f = f[i];
        sc__walker_init(&m->w, f[i]->vol, &m->r);
        m->have = sc__walker_next(&m->w, &m->seg);
        m->fresh = 1;
        n += m->have;
    }
    double pos = INFINITY, T = exp(-job->sigma * st->tau);
    for (int i = 0; i < n; i++)
        pos = mb[i].seg.s0 < pos ? mb[i].seg.s0 : pos;
    int64_t budget = job->o.max_pieces;
    for (;;) {
        /* the piece from pos to the next knot or chord end of any field */
        double next = INFINITY;
        int active = 0;
        for (int i = 0; i < n; i++) {
            sc__color_member *m = &mb[i];
            while (m->have && m->seg.s1 <= pos) {
                m->have = sc__walker_next(&m->w, &m->seg);
                m->fresh = 1;
            }
            if (!m->have)
                continue;
            double e = m->seg.s0 > pos ? m->seg.s0 : m->seg.s1;
            next = e < next ? e : next;
            active += m->seg.s0 <= pos;
        }
        if (next == INFINITY)
            return 0;
        double h = next - pos;
        if (active && h > 0) {
            double Q[SC_MAX_DEGREE + 1] = {0}, qhi = 0, qlo = 0;
            int deg = 0;
            for (int i = 0; i < n; i++)
                if (mb[i].have && mb[i].seg.s0 <= pos) {
                    int d = sc__member_poly(&mb[i], pos, h, Q, &qhi, &qlo);
                    deg = d > deg ? d : deg;
                }
            if (qhi > 0) {
                /* as sc__color_cell_make, for the sum's bounds */
                double flat_c[3] = {0, 0, 0}, c1[3];
                int inner = sc__tf_after(tf, qhi, 0) > sc__tf_after(tf, qlo, 1), flat = 0;
                if (!inner) {
                    sc_transfer_eval(tf, qlo, flat_c);
                    sc_transfer_eval(tf, qhi, c1);
                    flat = flat_c[0] == c1[0] && flat_c[1] == c1[1] && flat_c[2] == c1[2];
                }
                sc__color_piece pc = {Q, deg, qlo, h, inner, flat, flat_c, job->cmax,
                                      {NULL, NULL, NULL}, {0, 0, 0}};
                sc__color_poly(job, &pc, &st->tau, &T, st->I, &st->err, &budget);
                if (sc__color_done(job, st, T))
                    return 1;
            }
        }
        pos = next;
    }
}

const sc__color_kernels SC__KERNEL_TABLE(sc__colorcast) = {sc__color_ray_k, sc__color_chord_k,
                                                           sc__color_chords_k};
