/* sc_raycast.h -- one ray through the volume: optical depth and first
 * iso-surface hit in a single walk. */
#ifndef SC_RAYCAST_H
#define SC_RAYCAST_H

#include "sc_traverse.h"

typedef struct sc__trace_out {
    double tau;       /* integral of q over the chord */
    int hit;          /* iso-surface found */
    double s;         /* hit s along the ray */
    double normal[3]; /* world unit normal facing the ray origin */
} sc__trace_out;

/* Per-cell bounds that let a ray skip work, both optional (NULL). */
typedef struct sc__cell_bounds {
    const float *max;   /* upper bound of q: skip cells that cannot reach iso */
    const float *absmax; /* 0 where the block is all zero: q = 0, skip it */
} sc__cell_bounds;

/* Trace r (set up by sc__ray_setup).  With want_hit, also find the first
 * point with q >= iso. */
void sc__trace(const sc_volume *vol, const sc__ray *r, int want_hit, double iso,
               const sc__cell_bounds *bounds, sc__trace_out *out);

/* The first iso hit on r's chord among the segments that end after
 * s_from and start before s_stop, found exactly as sc__trace finds it
 * (the same walk, segments and root isolation; earlier segments are only
 * stepped over), without tau: 1 and *s, normal if found. */
int sc__trace_hit(const sc_volume *vol, const sc__ray *r, double iso, double s_from,
                  double s_stop, double *s, double normal[3]);

/* Per-cell largest coefficient of the cell's block (of |P| with use_abs),
 * 0 included where coefficients are missing, rounded up to float.  Cells
 * are those of D in C order.  NULL on allocation failure (ctx has why). */
float *sc__cellmax_build(const sc_volume *vol, int use_abs);

#endif
