/* sc_footprint.c -- the footprint builder's lists and the pixel box of a
 * brick; the footprints themselves are sc_footprint_kernel.c's.  About
 * footprints: the pixels whose ray each coefficient weighs on, with the
 * weights.
 *
 * The pixels that can see the brick's support box (clipped to D) are
 * traced, each ray only through that box, and only the brick's
 * coefficients are integrated.  The box's faces are knot planes, so its
 * cells and segments are those of the whole ray's walk, and every
 * coefficient's support lies inside the box, so each weight is complete.
 * Used by preprocessing (one brick a page) and by storeless sessions (the
 * box of the coefficients an edit changes). */
#include "sc_footprint.h"

#include <math.h>
#include <string.h>

int sc__list_grow(sc_context *ctx, sc__list *l)
{
    size_t nc = l->cap ? 2 * l->cap : 64;
    sc__entry *e = sc__calloc(ctx, nc, sizeof *e);
    if (!e)
        return 0;
    if (l->n)
        memcpy(e, l->e, l->n * sizeof *e);
    sc__free(ctx, l->e);
    l->e = e;
    l->cap = nc;
    return 1;
}

void sc__builder_free(sc__builder *b)
{
    if (b->lists)
        for (uint32_t c = 0; c < b->cap; c++)
            sc__free(b->ctx, b->lists[c].e);
    sc__free(b->ctx, b->lists);
    sc__free(b->ctx, b->acc);
    sc__free(b->ctx, b->stamp);
    sc__free(b->ctx, b->touched);
    memset(b, 0, sizeof *b);
}

int sc__builder_init(sc__builder *b, sc_context *ctx, uint32_t cap)
{
    memset(b, 0, sizeof *b);
    b->ctx = ctx;
    b->cap = cap;
    b->lists = sc__calloc(ctx, cap, sizeof *b->lists);
    b->acc = sc__calloc(ctx, cap, sizeof *b->acc);
    b->stamp = sc__calloc(ctx, cap, sizeof *b->stamp);
    b->touched = sc__calloc(ctx, (size_t)cap + 1, sizeof *b->touched); /* [0]: count */
    if (!b->lists || !b->acc || !b->stamp || !b->touched) {
        sc__builder_free(b);
        return 0;
    }
    return 1;
}

/* Pixel rectangle that can see the parametric box [lo, hi]: the 8 corners
 * projected, one pixel of margin; 0 if it is empty. */
int sc__box_pixels(const sc_volume *vol, const sc_camera *cam, const double lo[3],
                          const double hi[3], int32_t px[2], int32_t py[2])
{
    const sc_camera_info *ci = &cam->info;
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    int whole = 0;
    for (int c = 0; c < 8 && !whole; c++) {
        double p[3] = {(c & 1) ? hi[0] : lo[0], (c & 2) ? hi[1] : lo[1], (c & 4) ? hi[2] : lo[2]};
        double x[3];
        sc__mat3_vec(vol->A, p, x);
        double X, Y;
        if (ci->projection == SC_ORTHOGRAPHIC) {
            double rel[3] = {x[0] + vol->b[0] - ci->center[0], x[1] + vol->b[1] - ci->center[1],
                             x[2] + vol->b[2] - ci->center[2]};
            X = sc__dot3(rel, ci->right) / ci->pixel_size + 0.5 * ci->width;
            Y = -sc__dot3(rel, ci->upv) / ci->pixel_size + 0.5 * ci->height;
        } else {
            double rel[3] = {x[0] + vol->b[0] - ci->eye[0], x[1] + vol->b[1] - ci->eye[1],
                             x[2] + vol->b[2] - ci->eye[2]};
            double z = sc__dot3(rel, ci->dir);
            if (!(z > 1e-9 * sqrt(sc__dot3(rel, rel)))) {
                whole = 1; /* the box reaches behind the eye */
                break;
            }
            double aspect = (double)ci->width / ci->height;
            double a = sc__dot3(rel, ci->right) / (z * cam->tan_half * aspect);
            double bb = -sc__dot3(rel, ci->upv) / (z * cam->tan_half);
            X = (a + 1) * 0.5 * ci->width;
            Y = (bb + 1) * 0.5 * ci->height;
        }
        x0 = X < x0 ? X : x0;
        x1 = X > x1 ? X : x1;
        y0 = Y < y0 ? Y : y0;
        y1 = Y > y1 ? Y : y1;
    }
    if (whole) {
        px[0] = 0, px[1] = ci->width - 1, py[0] = 0, py[1] = ci->height - 1;
        return 1;
    }
    /* pixel p's centre is p + 0.5 */
    double c0 = floor(x0 - 0.5) - 1, c1 = ceil(x1 - 0.5) + 1;
    double r0 = floor(y0 - 0.5) - 1, r1 = ceil(y1 - 0.5) + 1;
    if (!(c1 >= 0 && r1 >= 0 && c0 <= ci->width - 1 && r0 <= ci->height - 1))
        return 0;
    px[0] = c0 < 0 ? 0 : (int32_t)c0;
    px[1] = c1 > ci->width - 1 ? ci->width - 1 : (int32_t)c1;
    py[0] = r0 < 0 ? 0 : (int32_t)r0;
    py[1] = r1 > ci->height - 1 ? ci->height - 1 : (int32_t)r1;
    return 1;
}
