/* sc_footprint.h -- exact footprints of a brick of coefficients (see
 * sc_footprint.c).  Internal. */
#ifndef SC_FOOTPRINT_H
#define SC_FOOTPRINT_H

#include "sc_internal.h"

typedef struct sc__entry {
    int32_t row, col; /* kept apart: encoding would otherwise divide */
    double w;
} sc__entry;

typedef struct sc__list {
    sc__entry *e;
    size_t n, cap;
} sc__list;

typedef struct sc__builder { /* tagged: sc_store_internal.h names it */
    sc_context *ctx;
    sc__list *lists;  /* per local coefficient */
    double *acc;      /* per local coefficient, this ray */
    uint32_t *stamp;  /* ray serial that last touched it */
    uint32_t *touched;
    uint32_t cap;     /* local coefficients allocated */
    uint32_t serial;
} sc__builder;

int sc__builder_init(sc__builder *b, sc_context *ctx, uint32_t cap);
/* Room for one more entry in l (doubling); 0 when memory runs out (ctx
 * has why). */
int sc__list_grow(sc_context *ctx, sc__list *l);
/* Append (row, col, w) to l; 0 when memory runs out.  Inline: the
 * footprint kernel's innermost call. */
static inline int sc__list_push(sc_context *ctx, sc__list *l, int32_t row, int32_t col,
                                double w)
{
    if (l->n == l->cap && !sc__list_grow(ctx, l))
        return 0;
    l->e[l->n].row = row;
    l->e[l->n].col = col;
    l->e[l->n].w = w;
    l->n++;
    return 1;
}
void sc__builder_free(sc__builder *b);

/* Pixel rectangle [px0, px1] x [py0, py1] that can see the parametric box
 * [lo, hi] (its corners projected, one pixel of margin); 0 if empty. */
int sc__box_pixels(const sc_volume *vol, const sc_camera *cam, const double lo[3],
                   const double hi[3], int32_t px[2], int32_t py[2]);

/* Footprints of the coefficients [c0, c1) (bn = c1 - c0 per axis, at most
 * bd->cap of them): bd->lists[local] gets the pixels in raster order with
 * their exact positive weights; local = (di * bn[1] + dj) * bn[2] + dk. */
sc_status sc__brick_footprints(sc__builder *bd, const sc_volume *vol, const sc_camera *cam,
                               const int32_t c0[3], const int32_t c1[3], const int32_t bn[3]);

typedef struct sc__footprint_kernels {
    sc_status (*brick_footprints)(sc__builder *bd, const sc_volume *vol, const sc_camera *cam,
                                  const int32_t c0[3], const int32_t c1[3],
                                  const int32_t bn[3]);
} sc__footprint_kernels;

#endif
