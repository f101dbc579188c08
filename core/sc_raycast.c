/* sc_raycast.c -- see sc_raycast.h.  A kernel source: compiled once per
 * instruction set (sc_cpu.h), each copy exporting its table. */
#include "sc_raycast.h"

#include "sc_cpu.h"

#include "sc_iso.h"
#include "sc_segment.h"

#include <math.h>
#include <string.h>

/* Below this, relative to the block's largest |coefficient|, the
 * parametric gradient is taken as rounding noise: a field that is flat
 * at the hit (a solid touching D's boundary, a constant region) has no
 * surface direction of its own. */
#define SC__FLAT_GRADIENT 1e-9 /* of the gradient scaled by that coefficient */

/* The normal of a flat hit: D's face where the ray enters it (the hit is
 * at the chord's start on that face), else the view direction. */
static void sc__flat_normal(const sc_volume *vol, const sc__ray *r, double s_hit, double g[3])
{
    int face = -1;
    if (s_hit <= r->sa) { /* r->sa is D's entry here (see sc__trace_hit) */
        double best = 1e-9;
        for (int a = 0; a < 3; a++) {
            double p = r->p0[a] + r->sa * r->dp[a], ext = vol->hi[a] - vol->lo[a];
            double dl = fabs(p - vol->lo[a]) / ext, dh = fabs(p - vol->hi[a]) / ext;
            double d = dl < dh ? dl : dh;
            if (d <= best) {
                best = d;
                face = a;
            }
        }
    }
    if (face < 0) {
        for (int a = 0; a < 3; a++)
            g[a] = r->d[a];
        return;
    }
    for (int a = 0; a < 3; a++) /* A^-T e_face: the face's world normal */
        g[a] = vol->Ainv[3 * face + a];
}

/* n = g normalised and turned to face the viewer. */
static void sc__orient(const sc__ray *r, const double g[3], double n[3])
{
    double l = sqrt(sc__dot3(g, g));
    if (!(l > 0) || !isfinite(l)) {
        for (int a = 0; a < 3; a++)
            n[a] = -r->d[a];
        return;
    }
    for (int a = 0; a < 3; a++)
        n[a] = -g[a] / l;
    if (sc__dot3(n, r->d) > 0)
        for (int a = 0; a < 3; a++)
            n[a] = -n[a];
}

static void sc__hit_normal(const sc_volume *vol, const sc__ray *r, const double *P,
                           ptrdiff_t si, ptrdiff_t sj, const double f[3], double s_hit,
                           int cap, double n[3])
{
    double q, gp[3], g[3];
    if (cap) { /* a cut through the solid: the face's own normal */
        sc__flat_normal(vol, r, s_hit, g);
        sc__orient(r, g, n);
        return;
    }
    sc__block_eval(P, si, sj, vol->o, f, &q, gp);
    double scale = 0;
    for (int i = 0; i < vol->o[0]; i++)
        for (int j = 0; j < vol->o[1]; j++)
            for (int k = 0; k < vol->o[2]; k++) {
                double v = fabs(P[i * si + j * sj + k]);
                scale = v > scale ? v : scale;
            }
    if (scale > 0) /* unit scale: no overflow in the squares below */
        for (int a = 0; a < 3; a++)
            gp[a] /= scale;
    double lp = sqrt(sc__dot3(gp, gp));
    if (!(lp > SC__FLAT_GRADIENT) || !isfinite(lp)) {
        sc__flat_normal(vol, r, s_hit, g);
    } else {
        for (int a = 0; a < 3; a++)
            g[a] = vol->Ainv[a] * gp[0] + vol->Ainv[3 + a] * gp[1] + vol->Ainv[6 + a] * gp[2];
    }
    sc__orient(r, g, n);
}

/* The segment from its midpoint form (fm +- hd) to start-and-length form
 * (f0 + t L, t in [0, 1]), as the polynomial searches take it. */
static void sc__seg_span(const double fm[3], const double hd[3], double f0[3], double L[3])
{
    for (int a = 0; a < 3; a++) {
        f0[a] = fm[a] - hd[a];
        L[a] = 2.0 * hd[a];
    }
}

/* The segment's hit under rule, if any: 1 with out's hit fields set.
 * A hit at the very start of the chord's first segment is a cap. */
static int sc__seg_hit(const sc_volume *vol, const sc__ray *r, const sc__hit_rule *rule,
                       double s_entry, const sc__segment *seg, const double *P, ptrdiff_t si,
                       ptrdiff_t sj, const double fm[3], const double hd[3], double *s,
                       double normal[3])
{
    double f0[3], L[3], t;
    sc__seg_span(fm, hd, f0, L);
    if (!sc__seg_first_hit(P, si, sj, vol->o, f0, L, rule->iso, rule->sign, &t))
        return 0;
    double f[3];
    for (int a = 0; a < 3; a++)
        f[a] = f0[a] + t * L[a];
    *s = seg->s0 + t * (seg->s1 - seg->s0);
    int cap = rule->caps && t == 0 && seg->s0 <= s_entry;
    sc__ray re = *r; /* flat normals look for the face at D's entry */
    re.sa = s_entry;
    sc__hit_normal(vol, &re, P, si, sj, f, *s, cap, normal);
    return 1;
}

/* Upper bound of sign q in a block read directly (no table). */
static double sc__block_bound(const double *P, const double *local, ptrdiff_t si, ptrdiff_t sj,
                              const int o[3], double sign)
{
    double m = -INFINITY;
    for (int a = 0; a < o[0]; a++)
        for (int b = 0; b < o[1]; b++)
            for (int c = 0; c < o[2]; c++) {
                double v = sign * P[a * si + b * sj + c];
                m = v > m ? v : m;
            }
    if (P == local && m < 0)
        m = 0; /* missing coefficients count as 0 */
    return m;
}

/* The extremum's branch and bound over a ray's segments: the walk buffers
 * each segment whose cell bound could beat the best so far; a flush then
 * solves the one with the largest bound first (its exact maximum is
 * usually the ray's, or close) and then, in walk order, only those whose
 * bound still beats the best.  Bounds are exact upper bounds, so the
 * result is the exact maximum whatever the order. */
#define SC__EXT_BUF 256

typedef struct sc__ext_cand {
    sc__segment seg;
    double f0[3], L[3]; /* the segment's local span */
    double bound;
} sc__ext_cand;

typedef struct sc__ext_search {
    double sign, best, best_s;
    int n;
    sc__ext_cand c[SC__EXT_BUF];
} sc__ext_search;

static void sc__ext_solve(const sc_volume *vol, sc__ext_search *x, const sc__ext_cand *c)
{
    ptrdiff_t si, sj;
    double local[64], t;
    const double *P = sc__block(vol, c->seg.cell, local, &si, &sj);
    if (sc__seg_max(P, si, sj, vol->o, c->f0, c->L, x->sign, &x->best, &t))
        x->best_s = c->seg.s0 + t * (c->seg.s1 - c->seg.s0);
}

static void sc__ext_flush(const sc_volume *vol, sc__ext_search *x)
{
    if (!x->n)
        return;
    int top = 0;
    for (int k = 1; k < x->n; k++)
        if (x->c[k].bound > x->c[top].bound)
            top = k;
    if (x->c[top].bound > x->best)
        sc__ext_solve(vol, x, &x->c[top]);
    for (int k = 0; k < x->n; k++)
        if (k != top && x->c[k].bound > x->best)
            sc__ext_solve(vol, x, &x->c[k]);
    x->n = 0;
}

static void sc__trace_k(const sc_volume *vol, const sc__ray *r, const sc__hit_rule *hit,
                        int ext_sign, const sc__cell_bounds *bounds, sc__trace_out *out)
{
    const int cubic = vol->o[0] == 4 && vol->o[1] == 4 && vol->o[2] == 4;
    const int ou = vol->o[0], ov = vol->o[1], ow = vol->o[2], G = vol->gauss_n;
    const int C1 = vol->cell_hi[1] - vol->cell_lo[1] + 1;
    const int C2 = vol->cell_hi[2] - vol->cell_lo[2] + 1;
    double tau = 0;
    int need_hit = hit != NULL;
    const double hs = hit ? hit->sign : 1, hlevel = hit ? hit->sign * hit->iso : 0;
    const double es = ext_sign < 0 ? -1.0 : 1.0;
    sc__ext_search xs_store, *xs = ext_sign ? &xs_store : NULL;
    if (xs) {
        xs->sign = es;
        xs->best = -INFINITY;
        xs->best_s = INFINITY;
        xs->n = 0;
    }
    out->hit = 0;
    out->s = INFINITY;
    memset(out->normal, 0, sizeof out->normal);
    sc__walker w;
    sc__walker_init(&w, vol, r);
    sc__segment seg = {0};
    double local[64];
    const float *hitmax = bounds ? bounds->hit_max : NULL;
    const float *extmax = bounds ? bounds->ext_max : NULL;
    const float *absmax = bounds ? bounds->absmax : NULL;
    while (sc__walker_next(&w, &seg)) {
        size_t ci = ((size_t)(seg.cell[0] - vol->cell_lo[0]) * C1 +
                     (size_t)(seg.cell[1] - vol->cell_lo[1])) * C2 +
                    (size_t)(seg.cell[2] - vol->cell_lo[2]);
        if (absmax && absmax[ci] == 0) {
            /* q = 0 in this cell: no tau; the extremum there is 0 itself;
             * a crossing only if 0 meets the level */
            if (xs && 0 > xs->best) {
                xs->best = 0;
                xs->best_s = seg.s0;
            }
            if (!(need_hit && hlevel <= 0))
                continue;
        }
        ptrdiff_t si, sj;
        const double *P = sc__block(vol, seg.cell, local, &si, &sj);
        double fm[3], hd[3], half;
        sc__seg_local(r, &seg, fm, hd, &half);
        if (cubic) /* constant orders: the compiler specialises the kernel */
            tau += sc__seg_tau444(P, si, sj, fm, hd, half);
        else
            tau += sc__seg_tau(P, si, sj, ou, ov, ow, G, fm, hd, half);
        if (xs) {
            double bound = extmax ? extmax[ci] : sc__block_bound(P, local, si, sj, vol->o, es);
            if (bound > xs->best) {
                if (xs->n == SC__EXT_BUF)
                    sc__ext_flush(vol, xs);
                sc__ext_cand *c = &xs->c[xs->n++];
                c->seg = seg;
                sc__seg_span(fm, hd, c->f0, c->L);
                c->bound = bound;
            }
        }
        if (!need_hit)
            continue;
        double bound = hitmax ? hitmax[ci] : sc__block_bound(P, local, si, sj, vol->o, hs);
        if (bound < hlevel)
            continue;
        if (sc__seg_hit(vol, r, hit, r->sa, &seg, P, si, sj, fm, hd, &out->s, out->normal)) {
            out->hit = 1;
            need_hit = 0;
        }
    }
    out->tau = tau;
    out->ext_found = ext_sign != 0;
    if (xs)
        sc__ext_flush(vol, xs);
    out->ext = xs ? es * xs->best : 0;
    out->ext_s = xs ? xs->best_s : INFINITY;
}

static int sc__trace_hit_k(const sc_volume *vol, const sc__ray *r, const sc__hit_rule *rule,
                           double s_entry, double s_from, double s_stop, double *s,
                           double normal[3])
{
    sc__walker w;
    sc__walker_init(&w, vol, r);
    sc__segment seg = {0};
    double local[64];
    const double level = rule->sign * rule->iso;
    while (sc__walker_next(&w, &seg)) {
        if (seg.s1 <= s_from)
            continue; /* the same walk as the full render, so the same segments */
        if (seg.s0 >= s_stop)
            return 0;
        ptrdiff_t si, sj;
        const double *P = sc__block(vol, seg.cell, local, &si, &sj);
        if (sc__block_bound(P, local, si, sj, vol->o, rule->sign) < level)
            continue;
        double fm[3], hd[3], half;
        sc__seg_local(r, &seg, fm, hd, &half);
        if (sc__seg_hit(vol, r, rule, s_entry, &seg, P, si, sj, fm, hd, s, normal))
            return 1;
    }
    return 0;
}

const sc__raycast_kernels SC__KERNEL_TABLE(sc__raycast) = {sc__trace_k, sc__trace_hit_k};
