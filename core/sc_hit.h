/* sc_hit.h -- the iso-surface hit on one segment and its normal, shared
 * by the ray walk and the cell-major sweep so that both find the same hit
 * bit for bit (internal; static inline, for the kernel copies). */
#ifndef SC_HIT_H
#define SC_HIT_H

#include "sc_iso.h"
#include "sc_segment.h"
#include "sc_shade.h"
#include "sc_traverse.h"

#include <math.h>

/* Below this, relative to the block's largest |coefficient|, the
 * parametric gradient is taken as rounding noise: a field that is flat
 * at the hit (a solid touching D's boundary, a constant region) has no
 * surface direction of its own. */
#define SC__FLAT_GRADIENT 1e-9 /* of the gradient scaled by that coefficient */

/* The normal of a flat hit: D's face where the ray enters it (the hit is
 * at the chord's start on that face), else the view direction. */
static inline void sc__flat_normal(const sc_volume *vol, const sc__ray *r, double s_hit, double g[3])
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
static inline void sc__orient(const sc__ray *r, const double g[3], double n[3])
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

static inline void sc__hit_normal(const sc_volume *vol, const sc__ray *r, const double *P,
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
static inline void sc__seg_span(const double fm[3], const double hd[3], double f0[3], double L[3])
{
    for (int a = 0; a < 3; a++) {
        f0[a] = fm[a] - hd[a];
        L[a] = 2.0 * hd[a];
    }
}

/* The segment's hit under rule, if any: 1 with out's hit fields set.
 * A hit at the very start of the chord's first segment is a cap. */
static inline int sc__seg_hit(const sc_volume *vol, const sc__ray *r, const sc__hit_rule *rule,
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

#endif
