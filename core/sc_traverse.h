/* sc_traverse.h -- clipping a ray to D and walking its knot-cell segments.
 *
 * The walk does not step a DDA incrementally.  Each axis' knot-plane
 * crossings are computed directly as s = (m - p0) / dp, the three sorted
 * sequences are merged, and every maximal interval between consecutive
 * distinct breakpoints is one segment.  Per axis the cell starts as the one
 * just before the first plane crossed and steps by one at each crossing,
 * so cells and breakpoints agree by construction (no rounding can leave a
 * cell off by one).  Only the planes strictly inside D (or inside the
 * walk's box) are crossings: D's faces are met at sa and sb alone, whose
 * quotients the faces' products could round below or above and so leave a
 * sliver of a duplicate cell.  Segments are disjoint and cover the
 * chord exactly (no cell counted twice, none skipped), coincident
 * crossings (edges, corners) give no empty segment, and a ray running in a
 * knot plane takes the cell on the plane's upper side (the half-open
 * convention [c, c+1) of the basis; at D's upper face the cell below). */
#ifndef SC_TRAVERSE_H
#define SC_TRAVERSE_H

#include "sc_internal.h"

#include <math.h>

typedef struct sc__ray {
    double p0[3]; /* parametric point at s = 0 */
    double dp[3]; /* parametric change per unit of world arc length */
    double sa, sb; /* the chord through D: s in [sa, sb], sb > sa */
    double d[3];  /* unit world direction */
    double inv_dp[3]; /* 1 / dp (0 where dp is 0) */
} sc__ray;

/* Set up r for the world ray origin + s dir, s >= smin.  dir need not be
 * unit.  Returns 1 if the ray meets D in a chord of positive length, 0 if
 * it misses, -1 if dir is zero or not finite. */
int sc__ray_setup(const sc_volume *vol, const double origin[3],
                  const double dir[3], double smin, sc__ray *r);

typedef struct sc__walker {
    const sc__ray *ray;
    double cur;      /* start of the next segment */
    double next_t[3]; /* next crossing per axis (+inf if none) */
    double m[3];     /* index of the next knot plane per axis */
    double step[3];  /* +1 / -1 / 0 */
    double m_end[3]; /* the box's face ahead: not a crossing */
    int cell[3];     /* cell of the segment that starts at cur, unclamped */
    int cell_lo[3], cell_hi[3];
} sc__walker;

typedef struct sc__segment {
    double s0, s1;
    int cell[3];
} sc__segment;

void sc__walker_init(sc__walker *w, const sc_volume *vol, const sc__ray *r);
/* The same walk restricted to a box of whole knot cells inside D (lo, hi
 * integral): r must already be clipped to it (sc__ray_clip_box).  Cells
 * and crossings inside the box are those of the walk through D. */
void sc__walker_init_box(sc__walker *w, const double lo[3], const double hi[3],
                         const sc__ray *r);
/* sc__walker_init_box from s (in the chord, and one of the walk's own
 * crossing times or sa: a walk started again there goes on with the
 * whole walk's segments).  Inline, so that a kernel copy restarting its
 * walks gets floor and ceil as instructions. */
static inline double sc__plane_time(const sc__ray *r, int a, double m)
{
    return (m - r->p0[a]) * r->inv_dp[a];
}

static inline void sc__walker_start(sc__walker *w, const double lo[3], const double hi[3],
                                    const sc__ray *r, double sa)
{
    w->ray = r;
    w->cur = sa;
    for (int a = 0; a < 3; a++) {
        w->cell_lo[a] = (int)lo[a];
        w->cell_hi[a] = (int)hi[a] - 1;
        if (r->dp[a] == 0) {
            w->step[a] = 0;
            w->m[a] = 0;
            w->m_end[a] = 1;
            w->next_t[a] = INFINITY;
            w->cell[a] = (int)floor(r->p0[a]); /* in a knot plane: the upper cell */
            continue;
        }
        double pa = r->p0[a] + sa * r->dp[a];
        double st = r->dp[a] > 0 ? 1.0 : -1.0;
        double m = st > 0 ? floor(pa) + 1 : ceil(pa) - 1;
        /* Rounding in pa may leave the first plane at or behind sa. */
        while (sc__plane_time(r, a, m) <= sa)
            m += st;
        /* ... or put one plane ahead of a skipped one. */
        while (sc__plane_time(r, a, m - st) > sa)
            m -= st;
        /* D's own faces are crossed only at sa and sb. */
        if (st > 0 && m < lo[a] + 1)
            m = lo[a] + 1;
        if (st < 0 && m > hi[a] - 1)
            m = hi[a] - 1;
        w->step[a] = st;
        w->m[a] = m;
        w->m_end[a] = st > 0 ? hi[a] : lo[a];
        /* past the last interior plane already: none is crossed */
        int beyond = st > 0 ? m >= hi[a] : m <= lo[a];
        w->next_t[a] = beyond ? INFINITY : sc__plane_time(r, a, m);
        /* The cell before plane m, so that the cell and the crossings
         * agree by construction, whatever the rounding near sa. */
        w->cell[a] = st > 0 ? (int)m - 1 : (int)m;
    }
}

/* Clip a set-up ray's chord to the box [lo, hi]; 1 and *out if a chord of
 * positive length is left, else 0. */
int sc__ray_clip_box(const sc__ray *r, const double lo[3], const double hi[3],
                     sc__ray *out);
/* Next segment in order of increasing s; returns 0 when the chord is done.
 * Inline: it runs once per cell segment, in the innermost loop. */
static inline int sc__walker_next(sc__walker *w, sc__segment *seg)
{
    const sc__ray *r = w->ray;
    for (;;) {
        if (!(w->cur < r->sb))
            return 0;
        double nxt = r->sb;
        for (int a = 0; a < 3; a++)
            if (w->next_t[a] < nxt)
                nxt = w->next_t[a];
        double s0 = w->cur;
        int emit = nxt > s0;
        if (emit) {
            seg->s0 = s0;
            seg->s1 = nxt;
            for (int a = 0; a < 3; a++) {
                int c = w->cell[a];
                seg->cell[a] = c < w->cell_lo[a] ? w->cell_lo[a]
                             : c > w->cell_hi[a] ? w->cell_hi[a] : c;
            }
        }
        /* Consume every crossing at nxt (several at an edge or corner);
         * each moves the cell one step along its axis. */
        for (int a = 0; a < 3; a++) {
            while (w->next_t[a] <= nxt) {
                w->m[a] += w->step[a];
                w->cell[a] += (int)w->step[a];
                w->next_t[a] = w->m[a] == w->m_end[a] ? INFINITY
                                                      : (w->m[a] - r->p0[a]) * r->inv_dp[a];
            }
        }
        w->cur = nxt;
        if (emit)
            return 1;
    }
}

#endif
