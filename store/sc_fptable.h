/* sc_fptable.h -- the footprint table of an orthographic view (see
 * sc_fptable.c).  Internal. */
#ifndef SC_FPTABLE_H
#define SC_FPTABLE_H

#include "sc_internal.h"

/* How the table gives F between its nodes. */
enum {
    SC__FPT_GRID = 0, /* F sampled s nodes a pixel, interpolated */
    SC__FPT_AXIS = 1  /* rays along one parametric axis: F in closed form */
};

#define SC__FPT_TAPS_MAX 4
/* Nodes across the narrower side of one footprint when the caller gives
 * no count: the count a pixel (1..256) is the least that reaches it.  Interpolation error depends on nodes per footprint, not per
 * pixel: this keeps weights within about 1e-9 of the largest (64 nodes
 * a pixel on the built-in chair at 512^2, docs/performance.md) and a
 * table of a few MB whatever the view. */
#define SC__TABLE_NODES_ACROSS 960

typedef struct sc__fptable {
    sc_context *ctx;
    int kind;
    int s;     /* nodes per pixel (grid) */
    int taps;  /* interpolation points per axis: 2 linear, 4 cubic */
    int o[3];
    int gauss_n;
    /* Geometry, in parametric units: ex, ey the step of one pixel across
     * and down the image, dp the step of one world unit along the rays.
     * A parametric point p projects to continuous pixel coordinates
     * (gx . p + gx0, gy . p + gy0) (pixel col's centre is col + 0.5). */
    double ex[3], ey[3], dp[3];
    double gx[3], gy[3], gx0, gy0;
    double rx, ry;          /* half extents of F's support, pixels */
    int32_t ilo[3], ihi[3]; /* interior coefficients: [ilo, ihi) per axis */
    /* Grid: node (n, m) holds F(n / s, m / s) for |n| <= N[0], |m| <= N[1],
     * kept phase-major: plane (n mod s, m mod s) holds the nodes of one
     * phase as an NX x NY raster of whole pixels from (X0, Y0), so that
     * one interpolation tap over a row of pixels reads consecutive
     * doubles. */
    int32_t N[2], X0, Y0, NX, NY;
    double *planes; /* s * s planes of NX * NY, plane (py * s + px),
                       then SC__FPT_ROW_SLACK zeros: rows are read in
                       whole vectors, past their end into the next row
                       (into the slack after the last), and what is read
                       past a footprint's width is never used */
    /* Axis: the parametric axis of the rays, and 1 / |dp[axis]|. */
    int axis;
    double inv_len;
    /* The interpolation's error, measured against exact F at the centres
     * of node cells (sc__fptable_measure): largest and RMS, and the
     * largest F, so that err_max / fmax is the table's relative error. */
    double fmax, err_max, err_rms;
} sc__fptable;

#define SC__FPT_ROW_SLACK 8
/* Room for count nodes and the slack (zeroed); from ctx's allocator. */
double *sc__fptable_planes_alloc(sc_context *ctx, size_t count);

/* Whether a table can serve this view: orthographic cameras only. */
int sc__fptable_applies(const sc_camera *cam);

/* The table of vol's geometry (coefficients not read) seen by cam:
 * kind AXIS when the rays run along one parametric axis, else GRID with
 * s nodes a pixel (0: from SC__TABLE_NODES_ACROSS) and `taps` points of interpolation per axis.  Nodes are
 * exact (piecewise Gauss-Legendre of one basis function along the ray),
 * computed on `threads` threads (0: one per CPU). */
sc_status sc__fptable_make(sc_context *ctx, const sc_volume *vol, const sc_camera *cam, int s,
                           int taps, int threads, sc__fptable **out);
/* The geometry alone (no nodes; planes NULL): what a store reader checks
 * a stored table against. */
sc_status sc__fptable_geometry(sc_context *ctx, const sc_volume *vol, const sc_camera *cam,
                               int s, int taps, sc__fptable **out);
void sc__fptable_destroy(sc__fptable *t);

/* The measured interpolation error, filling fmax, err_max, err_rms. */
void sc__fptable_measure(sc__fptable *t);

/* Coefficient c's support lies inside D, so that the table gives its
 * footprint (the others are the boundary shell: exact integration). */
static inline int sc__fptable_interior(const sc__fptable *t, const int32_t c[3])
{
    return c[0] >= t->ilo[0] && c[0] < t->ihi[0] && c[1] >= t->ilo[1] && c[1] < t->ihi[1] &&
           c[2] >= t->ilo[2] && c[2] < t->ihi[2];
}

/* F(dx, dy): exact, and as the table gives it. */
double sc__fptable_exact(const sc__fptable *t, double dx, double dy);
double sc__fptable_eval(const sc__fptable *t, double dx, double dy);

/* One interior coefficient's footprint: the pixel rectangle [col0, col1)
 * x [row0, row1) (clipped to the image; empty when col0 >= col1 or row0
 * >= row1) and what its rows need. */
typedef struct sc__fpt_coef {
    int32_t col0, col1, row0, row1;
    double dx0, dy0; /* F's argument at pixel (0, 0) */
    double lx[SC__FPT_TAPS_MAX], ly[SC__FPT_TAPS_MAX];
    int32_t ox[SC__FPT_TAPS_MAX], oy[SC__FPT_TAPS_MAX]; /* whole pixels */
    int32_t px[SC__FPT_TAPS_MAX], py[SC__FPT_TAPS_MAX]; /* phases */
} sc__fpt_coef;
void sc__fptable_coef(const sc__fptable *t, const int32_t c[3], int32_t W, int32_t H,
                      sc__fpt_coef *fc);
/* The whole rectangle: row r (from row0) into w + r * stride, stride =
 * sc__fptable_stride(fc) (the width rounded up to whole vectors; the
 * pad holds garbage); w has room for sc__fptable_scratch(t) doubles. */
static inline int32_t sc__fptable_stride(const sc__fpt_coef *fc)
{
    return (fc->col1 - fc->col0 + 7) & ~7;
}
size_t sc__fptable_scratch(const sc__fptable *t);
void sc__fptable_weights(const sc__fptable *t, const sc__fpt_coef *fc, double *w);
/* The grid kind's sc__fptable_weights: a kernel (sc_fptable_kernel.c). */
typedef struct sc__fptable_kernels {
    void (*grid_weights)(const sc__fptable *t, const sc__fpt_coef *fc, double *w);
} sc__fptable_kernels;

/* The table section of a store (sc_store_table.c): its size, its bytes
 * (allocated from ctx), and the public description. */
uint64_t sc__fptable_bytes(const sc__fptable *t);
unsigned char *sc__fptable_encode(sc_context *ctx, const sc__fptable *t, uint64_t *bytes);
struct sc_table_info;
void sc__fptable_info(const sc__fptable *t, const int32_t dims[3], struct sc_table_info *ti);

#endif
