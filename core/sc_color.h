/* sc_color.h -- the colour integrator's pieces that sessions share with
 * sc_render_color (not public). */
#ifndef SC_COLOR_H
#define SC_COLOR_H

#include "sc_cellcast.h"
#include "sc_internal.h"
#include "splinecast_color.h"

/* What every ray of a coloured render reads: the volume, the options
 * (with a copy of the transfer function, owned when the field is a
 * session's), sigma with the map's opacity, the largest colour, and
 * per-cell bounds of q, -q and each colour channel's |value| (cells of D
 * in C order). */
/* Control interval k of a map (q[k] <= q < q[k + 1]): each channel's
 * slope, the largest |slope|, and each slope over that, so that a piece
 * of a segment divides by nothing. */
typedef struct sc__tf_interval {
    double slope[3], bmax, ratio[3];
} sc__tf_interval;

typedef struct sc__color_field {
    const sc_volume *vol;
    sc_color_opts o;
    sc_transfer tf;
    double *tf_q, *tf_rgb;
    sc__tf_interval *tf_iv; /* the map's n - 1 intervals */
    double sigma, cmax;
    double tail; /* cmax + max |B|: what light a ray's rest can add, over T */
    float *qmax, *qneg, *cabs[3];
    int C[3];
    /* occupancy: 1 where a box of SC__COLOR_BOX^3 cells has a cell with
     * q > 0 somewhere (qmax > 0), so that a ray steps over the others at
     * once; M boxes per axis */
    unsigned char *occ;
    int M[3];
    /* a bit a cell, set where qmax > 0: the walk's test for an empty cell
     * reads this small array, not the cell's bound */
    uint64_t *pos;
} sc__color_field;
#define SC__COLOR_BOX 8

/* The index of a cell of D in the field's per-cell arrays. */
static inline size_t sc__color_cell(const sc__color_field *f, const int cell[3])
{
    const sc_volume *v = f->vol;
    return ((size_t)(cell[0] - v->cell_lo[0]) * f->C[1] + (size_t)(cell[1] - v->cell_lo[1])) *
               f->C[2] + (size_t)(cell[2] - v->cell_lo[2]);
}

/* Whether q > 0 may hold in cell number ci (sc__color_cell). */
static inline int sc__color_pos(const sc__color_field *f, size_t ci)
{
    return (int)((f->pos[ci >> 6] >> (ci & 63)) & 1);
}

/* Rectangle r (inside an image w wide) of a coloured image's planes
 * (all_rgba: 4 a pixel; all_err) into rgba and err (either may be NULL),
 * rows of r's width. */
void sc__color_rect_copy(const double *all_rgba, const double *all_err, int32_t w,
                         const sc_rect *r, double *rgba, double *err);
/* Check opts and build the bounds (own: copy the transfer function). */
sc_status sc__color_field_make(const sc_volume *vol, const sc_color_opts *opts, int own,
                               sc__color_field *f);
void sc__color_field_free(sc__color_field *f);
/* The bounds of the cells whose blocks hold any coefficient of the box
 * clo..chi (inclusive), from the volume's coefficients now (after an
 * edit): each cell once, however many of its coefficients changed; and
 * the occupancy of their boxes. */
void sc__color_field_refresh(sc__color_field *f, const int32_t clo[3], const int32_t chi[3]);
/* A ray's state between two segments: the light emitted so far, the
 * depth tau, and the error estimate (without an early stop's tail). */
typedef struct sc__color_state {
    double I[3], tau, err;
} sc__color_state;

/* A ray's output from its state at its end (or at an early stop:
 * stopped): rgba = I + B T and 1 - T, T = exp(-sigma tau); *err (NULL:
 * not wanted) the estimate, with an early stop's tail. */
void sc__color_out(const sc__color_field *f, const sc__color_state *st, int stopped,
                   double out[4], double *err);
/* The chord of the ray (org, dir, smin) through f's volume, integrated
 * front to back on from *st (the light before it: a scene's patches
 * nearer the eye), *st its state after; 1 if the ray may stop there (what
 * is left cannot matter), else 0 (also when the ray misses the volume,
 * *st as it was). */
int sc__color_chord(const sc__color_field *f, const double org[3], const double dir[3],
                    double smin, sc__color_state *st);
/* A session's marks on one ray: at[m] is the state after every segment
 * that starts before s[m], for the nmarks marks the integration passed;
 * end, the state at the end or at an early stop (stopped), reach the s
 * where it ended.  s[0] is the chord's start (at[0]: none); the others
 * are placed by each whole integration of the ray (the first, undo and
 * redo), evenly among the starts of its non-empty segments (INFINITY
 * where it had too few), and stay where they are through edits:
 * positions of the ray's geometry, so every later integration records
 * its marks at the same points. */
#define SC__COLOR_MARKS 8
typedef struct sc__color_marks {
    sc__color_state at[SC__COLOR_MARKS];
    double s[SC__COLOR_MARKS];
    sc__color_state end;
    double reach;
    int32_t nmarks, stopped;
} sc__color_marks;

/* The cells an edit changed: a box of cells (inclusive) holding every
 * cell whose q changed, and a bit a cell of the box (C order over the
 * box, bit i of word i / 64) set where it did; bits NULL: any cell of the
 * box may have.  (A spherical brush changes about half its box's cells,
 * the box's corners not, and a ray is integrated again only from the
 * mark before its first changed cell to the mark after its last.) */
typedef struct sc__color_edit {
    int32_t lo[3], hi[3];
    const uint64_t *bits;
} sc__color_edit;

/* One pixel of cam into out[4] and *err (NULL: not wanted).  mk NULL:
 * the whole ray.  mk without an edit: the whole ray, recording its marks.
 * mk and an edit (the cells whose q changed since mk was recorded): only
 * from the mark before the ray's first changed cell to the mark after
 * its last, the rest rescaled from mk (equal to the whole ray's within
 * the tolerance, not to the bit), and mk brought up to date. */
void sc__color_ray(const sc__color_field *f, const sc_camera *cam, int32_t col, int32_t row,
                   sc__color_marks *mk, const sc__color_edit *edit, double out[4], double *err);
/* Where the chords of nf fields (a scene's patches whose domains
 * overlap) share a ray, their volumes' q add: the ray through all of them
 * integrated as one, front to back from *st, with q the sum of the fields
 * that hold each point, on pieces cut at every field's knots (sigma, the
 * transfer function, the tolerance and max_pieces, for all of them
 * together, from f[0]; a transfer function only).  scratch: nf members.
 * As sc__color_chord: 1 if the ray may stop there, *st its state after. */
typedef struct sc__color_member {
    const sc__color_field *f;
    sc__ray r;
    sc__walker w;
    sc__segment seg;
    int have;  /* seg is the field's segment at or after the piece */
    int fresh; /* seg's cell is not in P yet */
    const double *P;
    ptrdiff_t si, sj;
    double qhi, qlo;
    double local[64];
} sc__color_member;
int sc__color_chords(const sc__color_field *const *f, int nf, sc__color_member *scratch,
                     const double org[3], const double dir[3], double smin, sc__color_state *st);
/* sc__color_ray, one copy per instruction set (sc_cpu.h); sc__color_ray
 * dispatches to the process's table. */
typedef struct sc__color_kernels {
    void (*ray)(const sc__color_field *f, const sc_camera *cam, int32_t col, int32_t row,
                sc__color_marks *mk, const sc__color_edit *edit, double out[4], double *err);
    int (*chord)(const sc__color_field *f, const double org[3], const double dir[3],
                 double smin, sc__color_state *st);
    int (*chords)(const sc__color_field *const *f, int nf, sc__color_member *scratch,
                  const double org[3], const double dir[3], double smin, sc__color_state *st);
} sc__color_kernels;

/* One pixel of cam: rgba[4] and its estimate (err may be NULL).  A
 * function of the coefficients along the ray only: the same bits from a
 * render or a session. */
void sc__color_pixel(const sc__color_field *f, const sc_camera *cam, int32_t col, int32_t row,
                     double out[4], double *err);

/* The coloured render cell by cell (sc_color_cells.c), for orthographic
 * views: a tile's pixels [x0, x1) x [y0, y1) of a width-wide image into
 * rgba (4 a pixel) and err (may be NULL), the ray path's bits.  Per-worker
 * scratch: */
typedef struct sc__color_scratch {
    double p0[3][SC__CELL_TILE * SC__CELL_TILE];
    double sa[SC__CELL_TILE * SC__CELL_TILE], sb[SC__CELL_TILE * SC__CELL_TILE];
    sc__color_state st[SC__CELL_TILE * SC__CELL_TILE];
    double T[SC__CELL_TILE * SC__CELL_TILE];
    int64_t budget[SC__CELL_TILE * SC__CELL_TILE];
    unsigned char live[SC__CELL_TILE * SC__CELL_TILE], stopped[SC__CELL_TILE * SC__CELL_TILE];
} sc__color_scratch;
void sc__color_tile(const sc__color_field *f, const sc__cellcast_view *v, sc__color_scratch *s,
                    int x0, int y0, int x1, int y1, double *rgba, double *err, int32_t width);
typedef struct sc__color_cells_kernels {
    void (*tile)(const sc__color_field *f, const sc__cellcast_view *v, sc__color_scratch *s,
                 int x0, int y0, int x1, int y1, double *rgba, double *err, int32_t width);
} sc__color_cells_kernels;

/* sc_render_color with its path chosen (SC__RENDER_AUTO, _RAYS or _CELLS
 * of sc_cellcast.h; CELLS falls back to rays where it does not serve:
 * perspective), for the tests and benchmarks. */
/* The path SC__RENDER_AUTO takes for view v (NULL: the cell path cannot
 * serve it). */
int sc__color_path_default(const sc__cellcast_view *v);
sc_status sc__render_color_path(const sc_volume *vol, const sc_camera *cam,
                                const sc_color_opts *opts, double *rgba, double *err, int path);

#endif
