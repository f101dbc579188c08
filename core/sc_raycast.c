/* sc_raycast.c -- see sc_raycast.h.  A kernel source: compiled once per
 * instruction set (sc_cpu.h), each copy exporting its table. */
#include "sc_raycast.h"

#include "sc_cpu.h"

#include "sc_hit.h"
#include "sc_iso.h"
#include "sc_segment.h"

#include <math.h>
#include <string.h>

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
