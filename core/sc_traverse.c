/* sc_traverse.c -- see sc_traverse.h for the method and its guarantees. */
#include "sc_traverse.h"

#include <math.h>

int sc__ray_setup(const sc_volume *vol, const double origin[3],
                  const double dir[3], double smin, sc__ray *r)
{
    double len = sqrt(sc__dot3(dir, dir));
    if (!(len > 0) || !isfinite(len))
        return -1;
    double rel[3];
    for (int a = 0; a < 3; a++) {
        r->d[a] = dir[a] / len;
        rel[a] = origin[a] - vol->b[a];
    }
    /* Work in patch-local parametric coordinates from here on. */
    sc__mat3_vec(vol->Ainv, rel, r->p0);
    sc__mat3_vec(vol->Ainv, r->d, r->dp);
    for (int a = 0; a < 3; a++)
        r->inv_dp[a] = r->dp[a] != 0 ? 1.0 / r->dp[a] : 0.0;
    double sa = smin, sb = INFINITY;
    if (isnan(sa))
        return -1;
    for (int a = 0; a < 3; a++) {
        double lo = vol->lo[a], hi = vol->hi[a];
        if (r->dp[a] == 0) {
            /* Parallel to the slab: inside iff within the closed interval. */
            if (r->p0[a] < lo || r->p0[a] > hi)
                return 0;
            continue;
        }
        double t1 = (lo - r->p0[a]) / r->dp[a];
        double t2 = (hi - r->p0[a]) / r->dp[a];
        if (t1 > t2) {
            double t = t1;
            t1 = t2;
            t2 = t;
        }
        if (t1 > sa)
            sa = t1;
        if (t2 < sb)
            sb = t2;
    }
    if (!(sb > sa) || !isfinite(sa) || !isfinite(sb))
        return 0;
    r->sa = sa;
    r->sb = sb;
    return 1;
}

void sc__walker_init(sc__walker *w, const sc_volume *vol, const sc__ray *r)
{
    sc__walker_init_box(w, vol->lo, vol->hi, r);
}

int sc__ray_clip_box(const sc__ray *r, const double lo[3], const double hi[3],
                     sc__ray *out)
{
    double sa = r->sa, sb = r->sb;
    for (int a = 0; a < 3; a++) {
        if (r->dp[a] == 0) {
            if (r->p0[a] < lo[a] || r->p0[a] > hi[a])
                return 0;
            continue;
        }
        double t1 = (lo[a] - r->p0[a]) * r->inv_dp[a];
        double t2 = (hi[a] - r->p0[a]) * r->inv_dp[a];
        if (t1 > t2) {
            double t = t1;
            t1 = t2;
            t2 = t;
        }
        if (t1 > sa)
            sa = t1;
        if (t2 < sb)
            sb = t2;
    }
    if (!(sb > sa))
        return 0;
    *out = *r;
    out->sa = sa;
    out->sb = sb;
    return 1;
}

void sc__walker_init_box(sc__walker *w, const double lo[3], const double hi[3],
                         const sc__ray *r)
{
    sc__walker_start(w, lo, hi, r, r->sa);
}


