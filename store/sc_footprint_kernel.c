/* sc_footprint_kernel.c -- exact footprints of a brick (see sc_footprint.c
 * for the method).  A kernel source: compiled once per instruction set
 * (sc_cpu.h), each copy exporting its table. */
#include "sc_footprint.h"

#include "sc_cpu.h"
#include "sc_segment.h"

#include <math.h>
#include <string.h>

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

static sc_status sc__brick_footprints_k(sc__builder *bd, const sc_volume *vol,
                                        const sc_camera *cam, const int32_t c0[3],
                                        const int32_t c1[3], const int32_t bn[3])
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

const sc__footprint_kernels SC__KERNEL_TABLE(sc__footprint) = {sc__brick_footprints_k};
