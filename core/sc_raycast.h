/* sc_raycast.h -- one ray through the volume: optical depth and first
 * iso-surface hit in a single walk. */
#ifndef SC_RAYCAST_H
#define SC_RAYCAST_H

#include "sc_traverse.h"

#include "sc_shade.h"

typedef struct sc__trace_out {
    double tau;       /* integral of q over the chord */
    int hit;          /* iso-surface found */
    double s;         /* hit s along the ray */
    double normal[3]; /* world unit normal facing the ray origin */
    int ext_found;    /* the ray met D and the extremum was searched */
    double ext;       /* max of sign q over the chord (times sign: q's own value) */
    double ext_s;     /* where */
} sc__trace_out;

/* Per-cell bounds that let a ray skip work, all optional (NULL). */
typedef struct sc__cell_bounds {
    const float *hit_max; /* upper bound of sign q (the hit rule's sign) */
    const float *ext_max; /* upper bound of sign q (the extremum's sign) */
    const float *absmax;  /* 0 where the block is all zero: q = 0, skip it */
} sc__cell_bounds;

/* Trace r (set up by sc__ray_setup): tau; with hit (not NULL), the first
 * point where the rule holds (caps at D's entry r->sa); with ext_sign
 * (+1 max, -1 min, 0 none), the exact extremum of q. */
void sc__trace(const sc_volume *vol, const sc__ray *r, const sc__hit_rule *hit, int ext_sign,
               const sc__cell_bounds *bounds, sc__trace_out *out);

/* The first hit on r's chord among the segments that end after s_from
 * and start before s_stop, found exactly as sc__trace finds it (the same
 * walk, segments and root isolation; earlier segments are only stepped
 * over), without tau: 1 and *s, normal if found.  s_entry is where the
 * ray enters D (for caps), which r->sa need not be. */
int sc__trace_hit(const sc_volume *vol, const sc__ray *r, const sc__hit_rule *rule,
                  double s_entry, double s_from, double s_stop, double *s, double normal[3]);

/* The kernels above, one table per instruction set (sc_cpu.h); the two
 * functions dispatch to the process's table. */
typedef struct sc__raycast_kernels {
    void (*trace)(const sc_volume *vol, const sc__ray *r, const sc__hit_rule *hit,
                  int ext_sign, const sc__cell_bounds *bounds, sc__trace_out *out);
    int (*trace_hit)(const sc_volume *vol, const sc__ray *r, const sc__hit_rule *rule,
                     double s_entry, double s_from, double s_stop, double *s,
                     double normal[3]);
} sc__raycast_kernels;

/* Per-cell largest value of sign P (or of |P| with use_abs) over the
 * cell's block, 0 included where coefficients are missing, rounded up to
 * float: an upper bound of sign q in the cell.  Cells are those of D in C
 * order.  NULL on allocation failure (ctx has why). */
float *sc__cellmax_build(const sc_volume *vol, int use_abs, double sign);

#endif
