/* sc_footprint.c -- exact footprints of a brick of coefficients: the
 * pixels whose ray each coefficient weighs on, with the weights.
 *
 * The pixels that can see the brick's support box (clipped to D) are
 * traced, each ray only through that box, and only the brick's
 * coefficients are integrated.  The box's faces are knot planes, so its
 * cells and segments are those of the whole ray's walk, and every
 * coefficient's support lies inside the box, so each weight is complete.
 * Used by preprocessing (one brick a page) and by storeless sessions (the
 * box of the coefficients an edit changes). */
#include "sc_footprint.h"

#include "sc_segment.h"

#include <math.h>
#include <string.h>

static int sc__list_push(sc_context *ctx, sc__list *l, int32_t row, int32_t col, double w)
{
    if (l->n == l->cap) {
        size_t nc = l->cap ? 2 * l->cap : 64;
        sc__entry *e = sc__alloc(ctx, nc * sizeof *e);
        if (!e)
            return 0;
        if (l->n)
            memcpy(e, l->e, l->n * sizeof *e);
        sc__free(ctx, l->e);
        l->e = e;
        l->cap = nc;
    }
    l->e[l->n].row = row;
    l->e[l->n].col = col;
    l->e[l->n].w = w;
    l->n++;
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

/* Weights on one segment of the block coefficients that lie in the brick
 * [c0, c1), added into acc by the brick's local numbering.  Inline with
 * constant orders and node count for the cubic case, so that the loops
 * unroll and run over the G real nodes only (the padding lanes have
 * weight 0, so the sums are the same). */
static inline void sc__segment_into_brick_o(sc__builder *bd, const sc__ray *r,
                                            const sc__segment *seg, const int32_t c0[3],
                                            const int32_t c1[3], const int32_t bn[3],
                                            const int o[3], const int G)
{
    int base[3], lo[3], hi[3];
    for (int a = 0; a < 3; a++) {
        base[a] = seg->cell[a] - o[a] + 1; /* first coefficient of the block */
        lo[a] = c0[a] - base[a] > 0 ? c0[a] - base[a] : 0;
        hi[a] = c1[a] - base[a] < o[a] ? c1[a] - base[a] : o[a];
        if (lo[a] >= hi[a])
            return;
    }
    double fm[3], hd[3], half;
    sc__seg_local(r, seg, fm, hd, &half);
    double bu[SC_MAX_ORDER][SC_LANES], bv[SC_MAX_ORDER][SC_LANES], bw[SC_MAX_ORDER][SC_LANES];
    sc__seg_basis(o[0], G, fm[0], hd[0], bu);
    sc__seg_basis(o[1], G, fm[1], hd[1], bv);
    sc__seg_basis(o[2], G, fm[2], hd[2], bw);
    const double *W = SC_GAUSS_W[G];
    for (int a = lo[0]; a < hi[0]; a++)
        for (int b = lo[1]; b < hi[1]; b++) {
            double uv[SC_LANES];
            for (int g = 0; g < G; g++)
                uv[g] = W[g] * bu[a][g] * bv[b][g];
            uint32_t row = ((uint32_t)(base[0] + a - c0[0]) * (uint32_t)bn[1] +
                            (uint32_t)(base[1] + b - c0[1])) * (uint32_t)bn[2];
            for (int c = lo[2]; c < hi[2]; c++) {
                double s = 0;
                for (int g = 0; g < G; g++)
                    s += uv[g] * bw[c][g];
                uint32_t l = row + (uint32_t)(base[2] + c - c0[2]);
                if (bd->stamp[l] != bd->serial) {
                    bd->stamp[l] = bd->serial;
                    bd->acc[l] = 0;
                    bd->touched[0]++;
                    bd->touched[bd->touched[0]] = l;
                }
                bd->acc[l] += half * s;
            }
        }
}

static void sc__segment_into_brick(sc__builder *bd, const sc_volume *vol, const sc__ray *r,
                                   const sc__segment *seg, const int32_t c0[3],
                                   const int32_t c1[3], const int32_t bn[3])
{
    static const int CUBIC[3] = {4, 4, 4};
    if (vol->o[0] == 4 && vol->o[1] == 4 && vol->o[2] == 4 && vol->gauss_n == 5)
        sc__segment_into_brick_o(bd, r, seg, c0, c1, bn, CUBIC, 5);
    else
        sc__segment_into_brick_o(bd, r, seg, c0, c1, bn, vol->o, vol->gauss_n);
}

sc_status sc__brick_footprints(sc__builder *bd, const sc_volume *vol, const sc_camera *cam,
                               const int32_t c0[3], const int32_t c1[3], const int32_t bn[3])
{
    uint32_t ncoef = (uint32_t)bn[0] * (uint32_t)bn[1] * (uint32_t)bn[2];
    for (uint32_t c = 0; c < ncoef; c++)
        bd->lists[c].n = 0;
    double lo[3], hi[3];
    for (int a = 0; a < 3; a++) {
        lo[a] = c0[a] > vol->lo[a] ? c0[a] : vol->lo[a];
        hi[a] = c1[a] - 1 + vol->o[a] < vol->hi[a] ? c1[a] - 1 + vol->o[a] : vol->hi[a];
        if (!(lo[a] < hi[a]))
            return SC_OK;
    }
    int32_t px[2], py[2];
    if (!sc__box_pixels(vol, cam, lo, hi, px, py))
        return SC_OK;
    for (int32_t row = py[0]; row <= py[1]; row++)
        for (int32_t col = px[0]; col <= px[1]; col++) {
            double org[3], dir[3], smin;
            sc_camera_pixel_ray(cam, col, row, org, dir, &smin);
            sc__ray rd, rb;
            if (sc__ray_setup(vol, org, dir, smin, &rd) != 1)
                continue;
            if (!sc__ray_clip_box(&rd, lo, hi, &rb))
                continue;
            /* A ray running in a knot plane belongs to the cell on the
             * plane's upper side (the whole walk's convention, clamped into
             * D): it is this box's only if that cell is.  Otherwise two
             * bricks would both take it, and for order 1 (where the basis
             * jumps at the plane) the lower one would be wrong. */
            int mine = 1;
            for (int a = 0; a < 3; a++)
                if (rb.dp[a] == 0) {
                    double c = floor(rb.p0[a]);
                    c = c < vol->cell_lo[a] ? vol->cell_lo[a] : c > vol->cell_hi[a] ? vol->cell_hi[a] : c;
                    mine &= c >= lo[a] && c < hi[a];
                }
            if (!mine)
                continue;
            /* serial 0 is never used, so a zeroed stamp means untouched */
            if (++bd->serial == 0) {
                memset(bd->stamp, 0, bd->cap * sizeof *bd->stamp);
                bd->serial = 1;
            }
            bd->touched[0] = 0;
            sc__walker w;
            sc__walker_init_box(&w, lo, hi, &rb);
            sc__segment seg = {0, 0, {0, 0, 0}};
            while (sc__walker_next(&w, &seg))
                sc__segment_into_brick(bd, vol, &rb, &seg, c0, c1, bn);
            for (uint32_t t = 1; t <= bd->touched[0]; t++) {
                uint32_t l = bd->touched[t];
                if (bd->acc[l] > 0 && !sc__list_push(bd->ctx, &bd->lists[l], row, col, bd->acc[l]))
                    return SC_OUT_OF_MEMORY;
            }
        }
    return SC_OK;
}

