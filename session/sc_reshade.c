/* sc_reshade.c -- incremental shading: after an edit, only the rays in
 * the edited footprints can see a different iso-surface, and on each of
 * them only from where the ray enters the edited region E (the box of the
 * changed coefficients' supports): before E the function is unchanged.
 *
 * With the old first hit s_old:
 *   s_old before E          -> unchanged;
 *   a hit inside E          -> that is the new first hit;
 *   none inside E, s_old after E (or none at all) -> unchanged;
 *   none inside E, s_old was inside E -> search on from E's far side.
 * Each search is sc__trace_hit from E's entry, which is a breakpoint of
 * the full render's walk: the same segments and root finding, so the
 * result equals a full shaded render of the edited coefficients. */
#include "sc_session_internal.h"

#include "sc_raycast.h"

#include <math.h>
#include <string.h>

sc_status sc__reshade(sc_session *s, sc__view *v, const sc__change *ch, size_t nc)
{
    const sc_volume *vol = s->vol;
    double blo[3], bhi[3];
    for (int a = 0; a < 3; a++) {
        blo[a] = INFINITY;
        bhi[a] = -INFINITY;
    }
    for (size_t c = 0; c < nc; c++)
        for (int a = 0; a < 3; a++) {
            double l = ch[c].ijk[a], h = ch[c].ijk[a] + vol->o[a];
            blo[a] = l < blo[a] ? l : blo[a];
            bhi[a] = h > bhi[a] ? h : bhi[a];
        }
    for (int a = 0; a < 3; a++) {
        blo[a] = blo[a] > vol->lo[a] ? blo[a] : vol->lo[a];
        bhi[a] = bhi[a] < vol->hi[a] ? bhi[a] : vol->hi[a];
        if (!(blo[a] < bhi[a]))
            return SC_OK; /* the changes do not reach D */
    }
    sc__hit_rule rule;
    sc__light light;
    sc__hit_rule_make(&s->opts.surface, &rule);
    sc__light_make(&s->opts.surface, v->cam, &light);
    for (size_t t = 0; t < v->ntouched; t++) {
        if (!sc__batch_tick(s, 1))
            return SC_CANCELLED;
        int64_t p = v->touched[t];
        int32_t row = (int32_t)(p / v->w), col = (int32_t)(p % v->w);
        double o[3], d[3], smin;
        sc_camera_pixel_ray(v->cam, col, row, o, d, &smin);
        sc__ray r, e;
        if (sc__ray_setup(vol, o, d, smin, &r) != 1 || !sc__ray_clip_box(&r, blo, bhi, &e))
            continue;
        /* Start the search at E's entry, a breakpoint of the full walk
         * computed by the same formula ((m - p0) / dp as a product), so the
         * segments from there on are the full render's.  When E starts at
         * D's entry the two are computed differently (quotient vs product)
         * and may differ by an ulp: then start at D's entry itself. */
        sc__ray start = r;
        if (e.sa - r.sa > 1e-9 * (1 + fabs(e.sa)))
            start.sa = e.sa;
        double s_old = v->z[p];
        if (s_old < start.sa)
            continue; /* the old hit lies before E: unchanged */
        s->stats.recast++;
        double hs, n[3];
        /* An old hit beyond E stays unless E now holds one; an old hit
         * inside E may move anywhere after E's entry. */
        int hit = sc__trace_hit(vol, &start, &rule, r.sa, start.sa,
                                s_old > e.sb ? e.sb : INFINITY, &hs, n);
        if (!hit && s_old > e.sb)
            continue;
        sc__shade_undo *u = &v->undo[v->nundo++];
        u->p = p;
        u->z = v->z[p];
        memcpy(u->normal, v->normal + 3 * p, sizeof u->normal);
        u->shade = v->shade[p];
        if (hit) {
            v->z[p] = hs;
            memcpy(v->normal + 3 * p, n, sizeof n);
            v->shade[p] = sc__light_shade(&light, n, d);
        } else {
            v->z[p] = INFINITY;
            memset(v->normal + 3 * p, 0, 3 * sizeof(double));
            v->shade[p] = 0;
        }
    }
    return SC_OK;
}
