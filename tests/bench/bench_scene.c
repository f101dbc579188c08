/* bench_scene.c -- the cost of the ray set-up for scenes: per ray, plain
 * (test every patch) and Embree, and its share of a direct render, for a
 * 2-patch scene (a 100^3 body and a 60x20x10 caption on it) and 100
 * patches of 10^3, at 512x512.
 *
 *   bench_scene [RUNS]      medians of RUNS (default 5) */
#include "splinecast_scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}
static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}
static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp);
    return v[n / 2];
}

static void add(sc_scene *s, int nu, int nv, int nw, const double pl[12], unsigned seed)
{
    size_t n = (size_t)nu * nv * nw;
    double *P = malloc(n * sizeof *P);
    for (size_t i = 0; i < n; i++) {
        seed = seed * 1103515245u + 12345u;
        P[i] = (seed >> 8) % 10000 / 100.0;
    }
    sc_volume_desc d;
    sc_volume_desc_init(&d);
    d.dims[0] = nu, d.dims[1] = nv, d.dims[2] = nw;
    memcpy(d.placement, pl, sizeof d.placement);
    d.coeffs = P;
    if (sc_scene_add_patch(s, &d, NULL) != SC_OK)
        exit(1);
    free(P);
}

int main(int argc, char **argv)
{
    int runs = argc > 1 ? atoi(argv[1]) : 5;
    sc_context *ctx = sc_context_create(NULL);
    for (int kind = 0; kind < 2; kind++) {
        sc_scene *s = NULL;
        sc_scene_create(ctx, &s);
        if (kind == 0) {
            double id[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
            add(s, 100, 100, 100, id, 1);
            double cap[12] = {0.9, 0, 0, 20, 0, 0.8, 0.6, 50, 0, -0.6, 0.8, 40};
            add(s, 60, 20, 10, cap, 2);
        } else {
            for (int p = 0; p < 100; p++) {
                double a = p * 0.37;
                double pl[12] = {cos(a), -sin(a), 0, (p % 10) * 9.0, sin(a), cos(a), 0,
                                 (p / 10) * 9.0, 0, 0, 1, (p % 7) * 3.0};
                add(s, 10, 10, 10, pl, 3 + p);
            }
        }
        sc_camera_desc cd;
        sc_camera_desc_init(&cd, 512, 512);
        cd.dir[0] = 1, cd.dir[1] = 2, cd.dir[2] = 3;
        sc_camera *cam = NULL;
        sc_image *img = NULL;
        sc_scene_camera(s, &cd, &cam);
        sc_image_create(ctx, 512, 512, &img);
        printf("%s: %d patches, 512x512, --dir 1,2,3, medians of %d\n",
               kind ? "100 patches of 10^3" : "body 100^3 + caption 60x20x10",
               sc_scene_patch_count(s), runs);
        for (int setup = SC_RAY_SETUP_PLAIN; setup <= SC_RAY_SETUP_EMBREE; setup++) {
            if (setup == SC_RAY_SETUP_EMBREE && !sc_scene_have_embree())
                continue;
            double t_set[64], t_ren[64];
            sc_scene_interval iv[128];
            size_t cnt, total = 0;
            for (int r = 0; r < runs && r < 64; r++) {
                double t0 = now();
                total = 0;
                for (int y = 0; y < 512; y++)
                    for (int x = 0; x < 512; x++) {
                        double o[3], d[3], smin;
                        sc_camera_pixel_ray(cam, x, y, o, d, &smin);
                        sc_scene_ray_intervals(s, o, d, smin, (sc_ray_setup)setup, iv, 128, &cnt);
                        total += cnt;
                    }
                t_set[r] = now() - t0;
                sc_render_opts ro;
                sc_render_opts_init(&ro);
                ro.threads = 1;
                t0 = now();
                sc_scene_render(s, cam, &ro, (sc_ray_setup)setup, img);
                t_ren[r] = now() - t0;
            }
            double ts = median(t_set, runs), tr = median(t_ren, runs);
            printf("  %-7s set-up %.3f us a ray (%.2f intervals a ray), render %.3f s one thread, "
                   "set-up share %.1f%%\n",
                   setup == SC_RAY_SETUP_PLAIN ? "plain" : "embree", ts / (512.0 * 512) * 1e6,
                   (double)total / (512.0 * 512), tr, 100 * ts / tr);
        }
        sc_image_destroy(img);
        sc_camera_destroy(cam);
        sc_scene_destroy(s);
    }
    sc_context_destroy(ctx);
    return 0;
}
