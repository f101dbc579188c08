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
#include "sc_traverse.h"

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

/* Pixel (col, row)'s ray as the walk sets it up (*r; d: the camera's
 * direction, unnormalised), and its chord's parametric extent added to
 * [ext_lo, ext_hi]; 0 if it misses D (nothing added). */
static inline int sc__tile_ray(const sc_volume *vol, const sc_camera *cam, int col, int row,
                               sc__ray *r, double d[3], double ext_lo[3], double ext_hi[3])
{
    double o[3], smin;
    sc_camera_pixel_ray(cam, col, row, o, d, &smin);
    if (sc__ray_setup(vol, o, d, smin, r) != 1)
        return 0;
    for (int a = 0; a < 3; a++) {
        double e0 = r->p0[a] + r->sa * r->dp[a], e1 = r->p0[a] + r->sb * r->dp[a];
        double l = e0 < e1 ? e0 : e1, h = e0 < e1 ? e1 : e0;
        ext_lo[a] = l < ext_lo[a] ? l : ext_lo[a];
        ext_hi[a] = h > ext_hi[a] ? h : ext_hi[a];
    }
    return 1;
}

/* A tile's sweep: its cells per axis (clo..chi, from the extent of its
 * rays' chords, a margin for rounding), the sweep's order (axis[k]
 * outermost first, each from[k] to to[k] by step[k], the direction the
 * rays travel), and what bounds the pixels a cell's rays can come from:
 * the lines of the tile's corner pixels and the spread of pixel
 * coordinates over a cell. */
typedef struct sc__sweep {
    int clo[3], chi[3];
    int step[3], from[3], to[3], axis[3];
    double spread_lo[2], spread_hi[2];
    double corner[4][3];
    int x0, y0, tw, th;
} sc__sweep;

static inline int sc__floor_i(double x) { return (int)floor(x); }

static inline void sc__sweep_make(const sc__cellcast_view *v, int x0, int y0, int x1, int y1,
                                  const double ext_lo[3], const double ext_hi[3],
                                  const double dp[3], sc__sweep *sw)
{
    const sc_volume *vol = v->vol;
    for (int a = 0; a < 3; a++) {
        int lo = sc__floor_i(ext_lo[a] - 1e-9), hi = sc__floor_i(ext_hi[a] + 1e-9);
        sw->clo[a] = lo < vol->cell_lo[a] ? vol->cell_lo[a] : lo;
        sw->chi[a] = hi > vol->cell_hi[a] ? vol->cell_hi[a] : hi;
    }
    for (int k = 0; k < 3; k++) {
        int a = v->axis[k];
        sw->axis[k] = a;
        sw->step[k] = dp[a] < 0 ? -1 : 1;
        sw->from[k] = sw->step[k] > 0 ? sw->clo[a] : sw->chi[a];
        sw->to[k] = sw->step[k] > 0 ? sw->chi[a] + 1 : sw->clo[a] - 1;
    }
    for (int r = 0; r < 2; r++) {
        sw->spread_lo[r] = sw->spread_hi[r] = 0;
        for (int a = 0; a < 3; a++) {
            double m = v->pix[r][a];
            sw->spread_lo[r] += m < 0 ? m : 0;
            sw->spread_hi[r] += m > 0 ? m : 0;
        }
    }
    const int cx[4] = {x0, x1 - 1, x0, x1 - 1}, cy[4] = {y0, y0, y1 - 1, y1 - 1};
    for (int q = 0; q < 4; q++)
        sc__pixel_p0(vol, v->cam, cx[q], cy[q], sw->corner[q]);
    sw->x0 = x0;
    sw->y0 = y0;
    sw->tw = x1 - x0;
    sw->th = y1 - y0;
}

/* Slab i of the sweep's outermost axis: its cells on the other two axes,
 * from the corner lines at the slab's two planes, in sweep order (j from
 * *f1 to *t1, k from *f2 to *t2, by step[1] and step[2]); 0 if none. */
static inline int sc__sweep_slab(const sc__sweep *sw, const double dp[3], const double inv_dp[3],
                                 int i, int *f1, int *t1, int *f2, int *t2)
{
    const int A0 = sw->axis[0], A1 = sw->axis[1], A2 = sw->axis[2];
    int lo1 = INT32_MAX, hi1 = INT32_MIN, lo2 = INT32_MAX, hi2 = INT32_MIN;
    for (int q = 0; q < 4; q++)
        for (int e = 0; e < 2; e++) {
            const double *cq = sw->corner[q];
            double t = (i + e - cq[A0]) * inv_dp[A0], m = 1e-9 * (1 + fabs(t));
            int c1 = sc__floor_i(cq[A1] + t * dp[A1] - m), d1 = sc__floor_i(cq[A1] + t * dp[A1] + m);
            int c2 = sc__floor_i(cq[A2] + t * dp[A2] - m), d2 = sc__floor_i(cq[A2] + t * dp[A2] + m);
            lo1 = c1 < lo1 ? c1 : lo1;
            hi1 = d1 > hi1 ? d1 : hi1;
            lo2 = c2 < lo2 ? c2 : lo2;
            hi2 = d2 > hi2 ? d2 : hi2;
        }
    lo1 = lo1 < sw->clo[A1] ? sw->clo[A1] : lo1;
    hi1 = hi1 > sw->chi[A1] ? sw->chi[A1] : hi1;
    lo2 = lo2 < sw->clo[A2] ? sw->clo[A2] : lo2;
    hi2 = hi2 > sw->chi[A2] ? sw->chi[A2] : hi2;
    if (lo1 > hi1 || lo2 > hi2)
        return 0;
    *f1 = sw->step[1] > 0 ? lo1 : hi1;
    *t1 = sw->step[1] > 0 ? hi1 + 1 : lo1 - 1;
    *f2 = sw->step[2] > 0 ? lo2 : hi2;
    *t2 = sw->step[2] > 0 ? hi2 + 1 : lo2 - 1;
    return 1;
}

/* The tile's pixels (relative to its corner, inclusive) whose rays can
 * cross cell c: the cell's shadow, a margin for rounding, clipped. */
static inline void sc__sweep_pixels(const sc__cellcast_view *v, const sc__sweep *sw,
                                    const int c[3], int *px0, int *px1, int *py0, int *py1)
{
    double rel[3];
    for (int a = 0; a < 3; a++)
        rel[a] = c[a] - v->P00[a];
    double pc = sc__dot3(v->pix[0], rel), pr = sc__dot3(v->pix[1], rel);
    int x0 = (int)ceil(pc + sw->spread_lo[0] - 1e-6) - sw->x0;
    int x1 = (int)floor(pc + sw->spread_hi[0] + 1e-6) - sw->x0;
    int y0 = (int)ceil(pr + sw->spread_lo[1] - 1e-6) - sw->y0;
    int y1 = (int)floor(pr + sw->spread_hi[1] + 1e-6) - sw->y0;
    *px0 = x0 < 0 ? 0 : x0;
    *py0 = y0 < 0 ? 0 : y0;
    *px1 = x1 > sw->tw - 1 ? sw->tw - 1 : x1;
    *py1 = y1 > sw->th - 1 ? sw->th - 1 : y1;
}


/* Set up v (without shading: set rule, hitmax and light for it); 0 if the
 * view is not one the cell path serves (perspective, a degenerate
 * direction). */
int sc__cellcast_view_make(const sc_volume *vol, const sc_camera *cam, const float *absmax,
                           sc__cellcast_view *v);

/* Tile number tile of a w x h image cut into SC__CELL_TILE squares,
 * tiles_x a row: its pixels [*x0, *x1) x [*y0, *y1). */
static inline void sc__cell_tile_rect(size_t tile, int tiles_x, int w, int h, int *x0, int *y0,
                                      int *x1, int *y1)
{
    *x0 = (int)(tile % (size_t)tiles_x) * SC__CELL_TILE;
    *y0 = (int)(tile / (size_t)tiles_x) * SC__CELL_TILE;
    *x1 = *x0 + SC__CELL_TILE < w ? *x0 + SC__CELL_TILE : w;
    *y1 = *y0 + SC__CELL_TILE < h ? *y0 + SC__CELL_TILE : h;
}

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
