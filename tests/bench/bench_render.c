/* bench_render.c -- the foundation issue's render targets: a 121^3 cubic
 * mesh at 512x512, oblique orthographic view (--dir 1,2,3), transparent
 * shaded (the paper's headlight, and the default key light with specular
 * and caps), MIP and MinIP; prints medians over several runs, rays/s,
 * segments/s and the ratios the seeing-data targets are stated in.
 *   usage: bench_render [runs=7] [threads=0] [n=121] [size=512] [scene] [tau|all] [axis]
 * tau: only the transparent modes (cells, and rays for the before/after);
 * axis (+x .. -z): that axis view instead of --dir 1,2,3.
 * scene: blobs (default; 0 = empty space around soft spheres) or dense
 * (blobs + 1: no all-zero cell, so no empty-space skipping). */
#include <string.h>
#include "sc_cellcast.h"
#include "sc_traverse.h"
#include "bench_util.h"

#include <math.h>
#include "demo_scene.h"
#include "splinecast.h"

#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>




int main(int argc, char **argv)
{
    int runs = argc > 1 ? atoi(argv[1]) : 7, threads = argc > 2 ? atoi(argv[2]) : 0;
    int n = argc > 3 ? atoi(argv[3]) : 121, size = argc > 4 ? atoi(argv[4]) : 512;
    double *P = malloc(sizeof(double) * n * n * n);
    const char *scene = argc > 5 ? argv[5] : "blobs";
    demo_blobs(n, n, n, P);
    if (!strcmp(scene, "dense"))
        for (long x = 0; x < (long)n * n * n; x++)
            P[x] += 1.0;
    sc_context *ctx = sc_context_create(NULL);
    sc_volume_desc vd;
    sc_volume_desc_init(&vd);
    vd.dims[0] = vd.dims[1] = vd.dims[2] = n;
    vd.coeffs = P;
    vd.copy_coeffs = 0;
    sc_volume *vol;
    sc_camera *cam;
    sc_image *img;
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, size, size);
    cd.dir[0] = 1, cd.dir[1] = 2, cd.dir[2] = 3;
    if (argc > 7 && sc_camera_desc_axis(&cd, argv[7]) != 0)
        return 1;
    if (sc_volume_create(ctx, &vd, &vol) || sc_camera_create(ctx, &cd, vol, &cam) ||
        sc_image_create(ctx, size, size, &img))
        return 1;
    /* Count cell segments and rays that meet D, with the library's walk. */
    long segs = 0, rays = 0;
    for (int r = 0; r < size; r++)
        for (int c = 0; c < size; c++) {
            double o[3], d[3], smin;
            sc_camera_pixel_ray(cam, c, r, o, d, &smin);
            sc__ray ray;
            if (sc__ray_setup(vol, o, d, smin, &ray) != 1)
                continue;
            rays++;
            sc__walker w;
            sc__segment s;
            sc__walker_init(&w, vol, &ray);
            while (sc__walker_next(&w, &s))
                segs++;
        }
    FILE *cpu = fopen("/proc/cpuinfo", "r");
    char line[256], model[256] = "unknown";
    while (cpu && fgets(line, sizeof line, cpu))
        if (sscanf(line, "model name : %255[^\n]", model) == 1)
            break;
    if (cpu)
        fclose(cpu);
    printf("machine: %ld cores, %s\n", (long)sysconf(_SC_NPROCESSORS_ONLN), model);
    printf("scene: %d^3 cubic coefficients (%s), %dx%d, %s%s, threads=%d, %d runs\n", n, scene,
           size, size, argc > 7 ? "--axis " : "--dir 1,2,3", argc > 7 ? argv[7] : "", threads,
           runs);
    printf("rays meeting D: %ld, cell segments: %ld\n", rays, segs);
    sc__cellcast_view cv;
    if (sc__cellcast_view_make(vol, cam, NULL, &cv))
        printf("rays through a cell (its shadow in pixels): %.2f\n", cv.rays_per_cell);
    /* Every mode once a round, rounds interleaved, so that the machine's
     * drift falls on all of them alike; medians per mode. */
    enum { MODES = 6 };
    static const char *const names[MODES] = {"transparent", "shaded-head", "shaded-key",
                                             "mip", "minip", "transp-rays"};
    sc_image *rays_img = NULL;
    if (sc_image_create(ctx, size, size, &rays_img))
        return 1;
    double t[MODES][64], med[MODES];
    if (runs > 64)
        runs = 64;
    const int tau_only = argc > 6 && !strcmp(argv[6], "tau");
    for (int k = -1; k < runs; k++) /* round -1 warms up */
        for (int m = 0; m < MODES; m++) {
            if (tau_only && m != 0 && m != 5) {
                if (k >= 0)
                    t[m][k] = 0;
                continue;
            }
            sc_render_opts ro;
            sc_render_opts_init(&ro);
            ro.threads = threads;
            ro.shading = m == 1 || m == 2;
            ro.surface.iso = 50;
            if (m == 1) { /* the paper's headlight, no specular, no caps */
                ro.surface.headlight = 1;
                ro.surface.specular = 0;
                ro.surface.diffuse = 0.85;
                ro.surface.caps = 0;
            }
            ro.extremum = m == 3 ? SC_EXTREMUM_MAX : m == 4 ? SC_EXTREMUM_MIN : SC_EXTREMUM_NONE;
            double t0 = now();
            /* transparent: the default (cells for this orthographic view);
             * transp-rays: the ray path, forced, for the before/after */
            if (m == 5 ? sc__render_path(vol, cam, &ro, rays_img, SC__RENDER_RAYS) != SC_OK
                       : sc_render(vol, cam, &ro, img) != SC_OK)
                return 1;

            if (k >= 0)
                t[m][k] = now() - t0;
        }
    for (int m = 0; m < MODES; m++) {
        double lo = t[m][0], hi = t[m][0];
        for (int k = 1; k < runs; k++) {
            lo = t[m][k] < lo ? t[m][k] : lo;
            hi = t[m][k] > hi ? t[m][k] : hi;
        }
        med[m] = median(t[m], runs);
        printf("%-12s median %.3f s (min %.3f, max %.3f)  %.2f Mrays/s  %.1f Msegments/s\n",
               names[m], med[m], lo, hi, size * (double)size / med[m] / 1e6,
               segs / med[m] / 1e6);
    }
    printf("ratios: shaded-key / shaded-head %.3f, mip / transparent %.3f, minip / transparent "
           "%.3f, transparent cells / rays %.3f\n", med[2] / med[1], med[3] / med[0],
           med[4] / med[0], med[0] / med[5]);
    /* the two transparent paths, pixel by pixel, relative to the image's
     * largest tau */
    sc_render_opts ro;
    sc_render_opts_init(&ro);
    ro.threads = threads;
    if (sc__render_path(vol, cam, &ro, img, SC__RENDER_CELLS) != SC_OK ||
        sc__render_path(vol, cam, &ro, rays_img, SC__RENDER_RAYS) != SC_OK)
        return 1;
    double dmax = 0, tmax = 0;
    for (long x = 0; x < (long)size * size; x++) {
        double a = sc_image_tau(img)[x], b = sc_image_tau(rays_img)[x];
        dmax = fabs(a - b) > dmax ? fabs(a - b) : dmax;
        tmax = fabs(b) > tmax ? fabs(b) : tmax;
    }
    printf("cells vs rays: max |difference| %.3g of max tau %.6g (%.2e relative)\n", dmax, tmax,
           tmax > 0 ? dmax / tmax : 0.0);
    sc_image_destroy(rays_img);
    printf("paper (180 MHz R10000, 121^3 face): 491 s transparent, 65 s shaded\n");
    sc_image_destroy(img);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
    free(P);
    return 0;
}
