/* sc_cellcast.h -- the direct render cell by cell, for orthographic views.
 *
 * Rays of an orthographic view are parallel, so the rays of a screen tile
 * share each cell they cross: a tile sweeps its cells once, converts each
 * cell's block to power form about the cell's centre once, and integrates
 * the segments of all its rays there together, vector lanes over rays
 * (docs/performance.md, "Cell-major render").
 *
 * The same segments as the ray walk: a ray's segment in cell c is
 * [max(sa, entry planes), min(sb, exit planes)] over the axes, each plane
 * time the walk's own product (m - p0) / dp, and only planes strictly
 * inside D count (sc_traverse.h): cell by cell, that is exactly the list
 * the walk makes.  The sweep visits cells in lexicographic order with the
 * view's major axis outermost and every axis in the direction the rays
 * travel: a linear extension of every ray's own cell order, so each
 * pixel's tau is summed segment by segment in ray order, as the walk sums
 * it.  The segment integral is the same Gauss rule (exact for the
 * segment's polynomial); only the evaluation of q differs (power form
 * instead of the B-spline sum), within a few ulps of the block's size. */
#ifndef SC_CELLCAST_H
#define SC_CELLCAST_H

#include "sc_internal.h"
#include "sc_shade.h"

#include <math.h>

/* The tile edge: fixed, so that no result depends on the thread count. */
#define SC__CELL_TILE 64

/* What every tile of one render shares. */
typedef struct sc__cellcast_view {
    const sc_volume *vol;
    const sc_camera *cam;
    const float *absmax; /* 0 where the cell's block is all zero (skipped) */
    /* shading (NULL rule: none): the hit rule, each cell's bound of
     * sign q (sc__cellmax_build) and the light */
    const sc__hit_rule *rule;
    const float *hitmax;
    const sc__light *light;
    /* Power-form conversion per axis: basis r of order o at the cell
     * centre + x is sum_i conv[a][r][i] x^i. */
    double conv[3][4][4];
    /* Pixel coordinates of a parametric point along the rays:
     * (col, row) = pix[0..1] . (X - P00), P00 the parametric origin of
     * pixel (0, 0)'s ray. */
    double pix[2][3], P00[3];
    int axis[3]; /* the sweep's axes, outermost first */
    /* rays through a cell: the area of its shadow in pixels, which decides
     * whether the cell path pays (sc__render_path_default) */
    double rays_per_cell;
} sc__cellcast_view;

/* Cell c's entry and exit plane on each axis for rays of direction dp;
 * a plane on D's face is no crossing (the walk's rule, sc_traverse.h). */
typedef struct sc__cell_planes {
    double in[3], out[3];
    int has_in[3], has_out[3];
} sc__cell_planes;

static inline void sc__cell_planes_make(const sc_volume *vol, const double dp[3], const int c[3],
                                        sc__cell_planes *pl)
{
    for (int a = 0; a < 3; a++) {
        pl->in[a] = dp[a] > 0 ? c[a] : c[a] + 1.0;
        pl->out[a] = dp[a] > 0 ? c[a] + 1.0 : c[a];
        pl->has_in[a] = pl->in[a] > vol->lo[a] && pl->in[a] < vol->hi[a];
        pl->has_out[a] = pl->out[a] > vol->lo[a] && pl->out[a] < vol->hi[a];
    }
}

/* Axis a's planes narrow [*a0, *a1], their times the walk's products. */
static inline void sc__cell_clip_axis(const sc__cell_planes *pl, int a, double p0a,
                                      double inv_dpa, double *a0, double *a1)
{
    double ti = (pl->in[a] - p0a) * inv_dpa, to = (pl->out[a] - p0a) * inv_dpa;
    *a0 = pl->has_in[a] && ti > *a0 ? ti : *a0;
    *a1 = pl->has_out[a] && to < *a1 ? to : *a1;
}

/* The segment of the ray (p0, dp, inv_dp, [sa, sb]) in cell c, by the
 * walk's rule: 1 and [*s0, *s1] if it has positive length.  An axis the
 * ray runs parallel to holds it in the cell floor(p0), clamped into D. */
static inline int sc__cell_segment(const sc_volume *vol, const double p0[3], const double dp[3],
                                   const double inv_dp[3], double sa, double sb,
                                   const int c[3], double *s0, double *s1)
{
    sc__cell_planes pl;
    sc__cell_planes_make(vol, dp, c, &pl);
    double a0 = sa, a1 = sb;
    for (int a = 0; a < 3; a++) {
        if (dp[a] == 0) {
            int k = (int)floor(p0[a]);
            k = k < vol->cell_lo[a] ? vol->cell_lo[a] : k > vol->cell_hi[a] ? vol->cell_hi[a] : k;
            if (k != c[a])
                return 0;
            continue;
        }
        sc__cell_clip_axis(&pl, a, p0[a], inv_dp[a], &a0, &a1);
    }
    *s0 = a0;
    *s1 = a1;
    return a1 > a0;
}

/* Parametric origin (s = 0) of pixel (col, row)'s ray, as sc__ray_setup
 * computes it (whether or not the ray meets D). */
void sc__pixel_p0(const sc_volume *vol, const sc_camera *cam, int col, int row, double p0[3]);

/* Set up v (without shading: set rule, hitmax and light for it); 0 if the
 * view is not one the cell path serves (perspective, a degenerate
 * direction). */
int sc__cellcast_view_make(const sc_volume *vol, const sc_camera *cam, const float *absmax,
                           sc__cellcast_view *v);

/* Per-worker scratch for one tile. */
typedef struct sc__cellcast_scratch {
    double p0[3][SC__CELL_TILE * SC__CELL_TILE];
    double sa[SC__CELL_TILE * SC__CELL_TILE], sb[SC__CELL_TILE * SC__CELL_TILE];
    double tau[SC__CELL_TILE * SC__CELL_TILE];
    unsigned char inside[SC__CELL_TILE * SC__CELL_TILE];
    /* shading: still searching, and the first hit (s, normal) */
    unsigned char searching[SC__CELL_TILE * SC__CELL_TILE];
    double z[SC__CELL_TILE * SC__CELL_TILE], normal[3][SC__CELL_TILE * SC__CELL_TILE];
    int cellt[2][SC__CELL_TILE * SC__CELL_TILE]; /* rays along one axis: the other two's cells */
    double dp[3], inv_dp[3], d[3], cam_d[3];
} sc__cellcast_scratch;

/* tau and alpha (and with v->rule z, normal and shade) of pixels
 * [x0, x1) x [y0, y1) (at most a tile) into img.  The hits are the ray
 * walk's: the same segments searched by the same code (sc_hit.h), each
 * pixel's in ray order, its search stopping at the first. */
void sc__cellcast_tile(const sc__cellcast_view *v, sc__cellcast_scratch *s, int x0, int y0,
                       int x1, int y1, sc_image *img);

/* For tests: every segment of pixel (col, row) that the cell path makes,
 * in the order it sums them: n of them into s0/s1/cell (room for cap),
 * the count returned (more than cap: the rest were not stored). */
size_t sc__cellcast_segments(const sc__cellcast_view *v, int col, int row, double *s0,
                             double *s1, int (*cell)[3], size_t cap);

/* sc_render with its path chosen: the default (AUTO: cells for the tau of
 * orthographic views with enough rays through a cell, rays otherwise), or
 * forced, for the tests and benchmarks (CELLS falls back to rays where it
 * does not serve: extrema, perspective). */
enum { SC__RENDER_AUTO = 0, SC__RENDER_RAYS = 1, SC__RENDER_CELLS = 2 };
sc_status sc__render_path(const sc_volume *vol, const sc_camera *cam, const sc_render_opts *opts,
                          sc_image *img, int path);
/* The path AUTO takes for view v (NULL: the cell path cannot serve it). */
int sc__render_path_default(const sc__cellcast_view *v, const sc_render_opts *opts);

/* The kernel above, one per instruction set (sc_cpu.h). */
typedef struct sc__cellcast_kernels {
    void (*tile)(const sc__cellcast_view *v, sc__cellcast_scratch *s, int x0, int y0, int x1,
                 int y1, sc_image *img);
    int wide; /* built with 256-bit vectors and FMA: where the cell path pays */
} sc__cellcast_kernels;
/* The table in use has wide vectors (the cell path is slower without). */
int sc__cellcast_wide(void);

#endif
