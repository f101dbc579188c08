/* bench_color_cells.c -- the coloured render's two paths on the chair
 * (the colour benchmark's scene: N^3, default 121, seen along
 * (0.55, -0.45, -1), orthographic, the ct map over 0..100 at tol 1e-6,
 * sigma 0.00118, what the transparent display's auto gives there) at
 * several image sizes: the rays through a cell, the median times of the
 * ray walk and the cell sweep (the same image, bit for bit), their ratio,
 * and the transparent render's time, rounds interleaved; then the
 * fastest run of each, the least disturbed by other load on a shared
 * machine.  It is what sets the default path's threshold (sc_color.c).
 *   usage: bench_color_cells [runs=5] [threads=0] [n=121] */
#include "bench_util.h"
#include "demo_scene.h"
#include "sc_cellcast.h"
#include "sc_color.h"
#include "splinecast.h"
#include "splinecast_color.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int main(int argc, char **argv)
{
    int runs = argc > 1 ? atoi(argv[1]) : 5, threads = argc > 2 ? atoi(argv[2]) : 0;
    int n = argc > 3 ? atoi(argv[3]) : 121;
    runs = runs < 1 ? 1 : runs > 64 ? 64 : runs;
    double *P = malloc(sizeof(double) * n * n * n);
    demo_chair(n, P);
    sc_context *ctx = sc_context_create(NULL);
    sc_volume_desc vd;
    sc_volume_desc_init(&vd);
    vd.dims[0] = vd.dims[1] = vd.dims[2] = n;
    vd.coeffs = P;
    sc_volume *vol = NULL;
    if (sc_volume_create(ctx, &vd, &vol) != SC_OK)
        return 1;
    double tq[8], trgb[24];
    int32_t nt = sc_colormap("ct", 0, 100, tq, trgb, 8);
    sc_transfer tf = {nt, tq, trgb, 1.0};
    sc_color_opts o;
    sc_color_opts_init(&o);
    o.transfer = &tf;
    o.sigma = 0.00118;
    o.tol = 1e-6;
    o.threads = threads;
    printf("machine: %ld cores; chair %d^3, ct map, tol 1e-6, threads=%d, medians of %d\n",
           sysconf(_SC_NPROCESSORS_ONLN), n, threads, runs);
    printf("%6s %10s %8s %8s %11s %11s %13s | fastest: %8s %8s %11s %13s\n", "size",
           "rays/cell", "rays s", "cells s", "cells/rays", "transp. s", "cells/transp.",
           "cells s", "transp.", "cells/rays", "cells/transp.");
    static const int sizes[] = {48, 96, 128, 192, 256, 512};
    for (size_t si = 0; si < sizeof sizes / sizeof *sizes; si++) {
        int size = sizes[si];
        sc_camera_desc cd;
        sc_camera_desc_init(&cd, size, size);
        cd.dir[0] = 0.55, cd.dir[1] = -0.45, cd.dir[2] = -1;
        sc_camera *cam = NULL;
        sc_image *img = NULL;
        if (sc_camera_create(ctx, &cd, vol, &cam) != SC_OK ||
            sc_image_create(ctx, size, size, &img) != SC_OK)
            return 1;
        sc__cellcast_view v;
        if (!sc__cellcast_view_make(vol, cam, NULL, &v))
            return 1;
        size_t np = (size_t)size * size;
        double *a = malloc(4 * np * sizeof *a), *b = malloc(4 * np * sizeof *b);
        double t[3][64];
        sc_render_opts ro;
        sc_render_opts_init(&ro);
        ro.threads = threads;
        for (int k = -1; k < runs; k++) { /* round -1 warms up */
            double t0 = now();
            if (sc__render_color_path(vol, cam, &o, a, NULL, SC__RENDER_RAYS) != SC_OK)
                return 1;
            double t1 = now();
            if (sc__render_color_path(vol, cam, &o, b, NULL, SC__RENDER_CELLS) != SC_OK)
                return 1;
            double t2 = now();
            if (sc_render(vol, cam, &ro, img) != SC_OK)
                return 1;
            double t3 = now();
            if (k >= 0)
                t[0][k] = t1 - t0, t[1][k] = t2 - t1, t[2][k] = t3 - t2;
        }
        if (memcmp(a, b, 4 * np * sizeof *a) != 0) {
            fprintf(stderr, "size %d: the two paths differ\n", size);
            return 1;
        }
        double mr = median(t[0], runs), mc = median(t[1], runs), mt = median(t[2], runs);
        /* (median sorts: the fastest is the first) */
        printf("%6d %10.2f %8.4f %8.4f %11.2f %11.4f %13.2f | fastest: %8.4f %8.4f %11.2f "
               "%13.2f\n", size, v.rays_per_cell, mr, mc, mc / mr, mt, mc / mt, t[1][0], t[2][0],
               t[1][0] / t[0][0], t[1][0] / t[2][0]);
        free(a);
        free(b);
        sc_image_destroy(img);
        sc_camera_destroy(cam);
    }
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
    free(P);
    return 0;
}
