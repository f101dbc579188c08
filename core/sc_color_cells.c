/* sc_color_cells.c -- the coloured render cell by cell, for orthographic
 * views (sc_color.h).  A kernel source: compiled once per instruction set
 * (sc_cpu.h), each copy exporting its table.
 *
 * The rays of a tile share each cell they cross (sc_cellcast.h).  The
 * tile sweeps its cells once, in an order that is a linear extension of
 * every ray's own cell order, so each pixel's segments arrive front to
 * back, exactly the walk's (the same s0, s1 and cell), and each is
 * integrated by the same code (sc_color_segment.h) from the same state:
 * the image is the ray path's, bit for bit, early stops included.  What
 * the sweep saves is the walk: a cell with q <= 0 costs one test for the
 * whole tile, where every ray through it tested it, and the few cells a
 * row of rays shares are read from cache. */
#include "sc_cellcast.h"
#include "sc_color.h"
#include "sc_color_segment.h"
#include "sc_cpu.h"
#include "sc_traverse.h"

#include <math.h>
#include <string.h>

static void sc__color_tile_k(const sc__color_field *f, const sc__cellcast_view *v,
                             sc__color_scratch *s, int x0, int y0, int x1, int y1, double *rgba,
                             double *err, int32_t width)
{
    const sc_volume *vol = f->vol;
    const int tw = x1 - x0, n = tw * (y1 - y0);
    /* 1. the tile's rays, as the walk sets them up */
    int any = 0, live = 0; /* rays still integrating */
    double dp[3] = {0, 0, 0}, inv_dp[3] = {0, 0, 0}; /* the same for every ray of the view */
    double ext_lo[3] = {INFINITY, INFINITY, INFINITY}, ext_hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int p = 0; p < n; p++) {
        double d[3];
        sc__ray r;
        int inside = sc__tile_ray(vol, v->cam, x0 + p % tw, y0 + p / tw, &r, d, ext_lo, ext_hi);
        memset(&s->st[p], 0, sizeof s->st[p]);
        s->T[p] = 1;
        s->budget[p] = f->o.max_pieces;
        s->live[p] = (unsigned char)inside;
        s->stopped[p] = 0;
        if (!inside)
            continue;
        for (int a = 0; a < 3; a++)
            s->p0[a][p] = r.p0[a];
        s->sa[p] = r.sa;
        s->sb[p] = r.sb;
        if (!any) {
            memcpy(dp, r.dp, sizeof dp);
            memcpy(inv_dp, r.inv_dp, sizeof inv_dp);
        }
        any = 1;
        live++;
    }
    /* 2. the sweep: each cell with q > 0 somewhere, its rays in turn */
    if (any) {
        const int parallel_axis = dp[0] == 0 || dp[1] == 0 || dp[2] == 0;
        sc__sweep sw;
        sc__sweep_make(v, x0, y0, x1, y1, ext_lo, ext_hi, dp, &sw);
        const int A0 = sw.axis[0], A1 = sw.axis[1], A2 = sw.axis[2];
        sc__ray r;
        sc__color_cellinfo cell; /* what every ray through the cell shares */
        memcpy(r.dp, dp, sizeof r.dp);
        memcpy(r.inv_dp, inv_dp, sizeof r.inv_dp);
        for (int i = sw.from[0]; i != sw.to[0] && live > 0; i += sw.step[0]) {
            int f1, t1, f2, t2;
            if (!sc__sweep_slab(&sw, dp, inv_dp, i, &f1, &t1, &f2, &t2))
                continue;
            for (int j = f1; j != t1; j += sw.step[1])
                for (int k = f2; k != t2; k += sw.step[2]) {
                    sc__segment seg;
                    seg.cell[A0] = i;
                    seg.cell[A1] = j;
                    seg.cell[A2] = k;
                    if (!sc__color_pos(f, sc__color_cell(f, seg.cell)) ||
                        !sc__color_cell_make(f, seg.cell, &cell))
                        continue; /* q <= 0 in the cell: the walk skips it too */
                    int px0, px1, py0, py1;
                    sc__sweep_pixels(v, &sw, seg.cell, &px0, &px1, &py0, &py1);
                    sc__cell_planes pl;
                    sc__cell_planes_make(vol, dp, seg.cell, &pl);
                    for (int y = py0; y <= py1; y++)
                        for (int x = px0; x <= px1; x++) {
                            int p = y * tw + x;
                            if (!s->live[p])
                                continue;
                            double a0 = s->sa[p], a1 = s->sb[p];
                            for (int a = 0; a < 3; a++)
                                r.p0[a] = s->p0[a][p];
                            if (parallel_axis) {
                                if (!sc__cell_segment(vol, r.p0, dp, inv_dp, a0, a1, seg.cell,
                                                      &a0, &a1))
                                    continue;
                            } else {
                                for (int a = 0; a < 3; a++)
                                    sc__cell_clip_axis(&pl, a, r.p0[a], inv_dp[a], &a0, &a1);
                                if (!(a1 > a0))
                                    continue;
                            }
                            seg.s0 = a0;
                            seg.s1 = a1;
                            sc__color_state *st = &s->st[p];
                            sc__color_segment(f, &cell, &r, &seg, &st->tau, &s->T[p], st->I,
                                              &st->err, &s->budget[p]);
                            if (sc__color_done(f, st, s->T[p])) { /* the walk's early stop */
                                s->live[p] = 0;
                                s->stopped[p] = 1;
                                live--;
                            }
                        }
                }
        }
    }
    /* 3. the pixels, as the ray path writes them */
    for (int p = 0; p < n; p++) {
        size_t px = (size_t)(y0 + p / tw) * (size_t)width + (size_t)(x0 + p % tw);
        sc__color_out(f, &s->st[p], s->stopped[p], rgba + 4 * px, err ? err + px : NULL);
    }
}

const sc__color_cells_kernels SC__KERNEL_TABLE(sc__colorcells) = {sc__color_tile_k};
