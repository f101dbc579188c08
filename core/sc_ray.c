/* sc_ray.c -- the single-ray entry points: weights, tau, iso hit. */
#include "sc_internal.h"

#include "sc_raycast.h"
#include "sc_segment.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static sc_status sc__ray_begin(const sc_volume *vol, const double origin[3],
                               const double dir[3], double smin, sc__ray *r, int *inside)
{
    if (!vol || !origin || !dir)
        return sc__fail(vol ? vol->ctx : NULL, SC_INVALID_ARGUMENT, "ray: NULL argument");
    for (int a = 0; a < 3; a++)
        if (!isfinite(origin[a]))
            return sc__fail(vol->ctx, SC_INVALID_ARGUMENT, "ray: origin is not finite");
    int k = sc__ray_setup(vol, origin, dir, smin, r);
    if (k < 0)
        return sc__fail(vol->ctx, SC_INVALID_ARGUMENT,
                        "ray: direction (%g, %g, %g) is zero or not finite, or smin is NaN",
                        dir[0], dir[1], dir[2]);
    *inside = k;
    return SC_OK;
}

static int sc__weight_cmp(const void *pa, const void *pb)
{
    const sc_weight *a = pa, *b = pb;
    return (a->index > b->index) - (a->index < b->index);
}

sc_status sc_ray_weights(const sc_volume *vol, const double origin[3], const double dir[3],
                         double smin, sc_weight *out, size_t cap, size_t *count)
{
    sc__ray r;
    int inside = 0;
    sc_status st = sc__ray_begin(vol, origin, dir, smin, &r, &inside);
    if (st != SC_OK)
        return st;
    if (!count)
        return sc__fail(vol->ctx, SC_INVALID_ARGUMENT, "ray weights: count is NULL");
    *count = 0;
    if (!inside)
        return SC_OK;
    sc_context *ctx = vol->ctx;
    /* Gather every (coefficient, segment) weight, then sort and merge: a
     * coefficient's support box meets the line in one interval, but its
     * segments interleave with those of its neighbours. */
    size_t n = 0, capw = 1024;
    sc_weight *all = sc__alloc(ctx, capw * sizeof *all);
    if (!all)
        return SC_OUT_OF_MEMORY;
    sc__walker w;
    sc__walker_init(&w, vol, &r);
    sc__segment seg = {0};
    const int *o = vol->o;
    const int per = o[0] * o[1] * o[2];
    while (sc__walker_next(&w, &seg)) {
        double fm[3], hd[3], half, ws[64];
        sc__seg_local(&r, &seg, fm, hd, &half);
        sc__seg_weights(o[0], o[1], o[2], vol->gauss_n, fm, hd, half, ws);
        if (n + per > capw) {
            sc_weight *g = sc__alloc(ctx, 2 * capw * sizeof *g);
            if (!g) {
                sc__free(ctx, all);
                return SC_OUT_OF_MEMORY;
            }
            memcpy(g, all, n * sizeof *g);
            sc__free(ctx, all);
            all = g;
            capw *= 2;
        }
        for (int a = 0; a < o[0]; a++)
            for (int b = 0; b < o[1]; b++)
                for (int c = 0; c < o[2]; c++) {
                    int64_t i = seg.cell[0] - o[0] + 1 + a, j = seg.cell[1] - o[1] + 1 + b,
                            k = seg.cell[2] - o[2] + 1 + c;
                    if (i < 0 || j < 0 || k < 0 || i >= vol->n[0] || j >= vol->n[1] ||
                        k >= vol->n[2])
                        continue; /* outside the mesh (full domain edge) */
                    all[n].index = (i * vol->n[1] + j) * vol->n[2] + k;
                    all[n].weight = ws[(a * o[1] + b) * o[2] + c];
                    n++;
                }
    }
    qsort(all, n, sizeof *all, sc__weight_cmp);
    size_t m = 0;
    for (size_t x = 0; x < n; x++) {
        if (m > 0 && all[m - 1].index == all[x].index)
            all[m - 1].weight += all[x].weight;
        else
            all[m++] = all[x];
    }
    size_t kept = 0; /* drop exact zeros: "positive weight" only */
    for (size_t x = 0; x < m; x++)
        if (all[x].weight > 0) {
            if (kept < cap && out)
                out[kept] = all[x];
            kept++;
        }
    sc__free(ctx, all);
    *count = kept;
    if (kept > cap) /* a size query (cap 0) is no error: nothing is left to read */
        return cap ? sc__fail(ctx, SC_RANGE, "ray weights: %zu entries do not fit in %zu", kept,
                              cap)
                   : SC_RANGE;
    return SC_OK;
}

sc_status sc_ray_tau(const sc_volume *vol, const double origin[3], const double dir[3],
                     double smin, double *tau, double *chord)
{
    sc__ray r;
    int inside = 0;
    sc_status st = sc__ray_begin(vol, origin, dir, smin, &r, &inside);
    if (st != SC_OK)
        return st;
    sc__trace_out t = {0};
    if (inside)
        sc__trace(vol, &r, NULL, 0, NULL, &t);
    if (tau)
        *tau = inside ? t.tau : 0;
    if (chord)
        *chord = inside ? r.sb - r.sa : 0;
    return SC_OK;
}

sc_status sc_ray_surface_hit(const sc_volume *vol, const double origin[3], const double dir[3],
                             double smin, const sc_surface *surface, int *hit, double *s,
                             double normal[3])
{
    sc__ray r;
    int inside = 0;
    sc_status st = sc__ray_begin(vol, origin, dir, smin, &r, &inside);
    if (st != SC_OK)
        return st;
    if (sc_surface_check(vol->ctx, "ray", surface) != SC_OK)
        return SC_INVALID_ARGUMENT;
    sc__hit_rule rule;
    sc__hit_rule_make(surface, &rule);
    sc__trace_out t = {0};
    if (inside)
        sc__trace(vol, &r, &rule, 0, NULL, &t);
    if (hit)
        *hit = inside && t.hit;
    if (s)
        *s = inside && t.hit ? t.s : INFINITY;
    if (normal)
        memcpy(normal, t.normal, sizeof t.normal);
    return SC_OK;
}

sc_status sc_ray_iso_hit(const sc_volume *vol, const double origin[3], const double dir[3],
                         double smin, double iso, int *hit, double *s, double normal[3])
{
    sc_surface surface;
    sc_surface_init(&surface);
    surface.iso = iso;
    return sc_ray_surface_hit(vol, origin, dir, smin, &surface, hit, s, normal);
}

sc_status sc_ray_extremum(const sc_volume *vol, const double origin[3], const double dir[3],
                          double smin, sc_extremum which, int *found, double *value, double *s)
{
    sc__ray r;
    int inside = 0;
    sc_status st = sc__ray_begin(vol, origin, dir, smin, &r, &inside);
    if (st != SC_OK)
        return st;
    if (which != SC_EXTREMUM_MAX && which != SC_EXTREMUM_MIN)
        return sc__fail(vol->ctx, SC_INVALID_ARGUMENT, "ray extremum: unknown kind %d", (int)which);
    sc__trace_out t = {0};
    if (inside)
        sc__trace(vol, &r, NULL, (int)which, NULL, &t);
    if (found)
        *found = inside;
    if (value)
        *value = inside ? t.ext : 0;
    if (s)
        *s = inside ? t.ext_s : INFINITY;
    return SC_OK;
}
