/* bench_table.c -- footprint tables against exact weights and against
 * page stores, on one orthographic view.
 *
 *   bench_table [n W dx,dy,dz nodes,nodes,...]     (nodes 0: the default)
 *
 * Defaults: 121^3 cubic (the built-in chair's mesh), 512x512, direction
 * 1,2,3, nodes 4,8,16,32,64.  For each node count and each interpolation
 * (linear, cubic): the build time (median of 3), the table's size, its
 * error estimate, and the true weight error over every pixel of 400
 * interior coefficients spread over the mesh (largest and RMS, relative to
 * the largest weight); then, with the cubic table, the update latency of
 * a storeless session (one coefficient, and a 5^3 brush; p50 over 2000
 * and 200) beside the same session integrating every footprint exactly.
 * Prints one line per measurement. */
#define _GNU_SOURCE
#include "demo_scene.h"
#include "sc_footprint.h"
#include "sc_fptable.h"
#include "splinecast_session.h"

#include "bench_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>




static unsigned long long rs = 777;
static double rnd(void)
{
    rs ^= rs << 13;
    rs ^= rs >> 7;
    rs ^= rs << 17;
    return (rs >> 11) * (1.0 / 9007199254740992.0);
}

static void die(sc_context *ctx, const char *what)
{
    const char *msg = NULL;
    sc_context_error(ctx, &msg);
    fprintf(stderr, "bench_table: %s: %s\n", what, msg ? msg : "failed");
    exit(1);
}

/* Largest and RMS |table - exact| over the pixels of `count` interior
 * coefficients, relative to the table's largest weight. */
static void true_error(sc_context *ctx, const sc_volume *vol, const sc_camera *cam,
                       const sc__fptable *t, int count, double *emax, double *erms)
{
    const int32_t W = cam->info.width, H = cam->info.height;
    sc__builder bd;
    if (!sc__builder_init(&bd, ctx, 1))
        die(ctx, "builder");
    double *w = malloc(sc__fptable_scratch(t) * sizeof *w), *img = calloc((size_t)W * H, sizeof *img);
    double m = 0, s2 = 0;
    size_t n = 0;
    unsigned long long save = rs;
    rs = 4242;
    for (int k = 0; k < count; k++) {
        int32_t c[3], c1[3], one[3] = {1, 1, 1};
        for (int a = 0; a < 3; a++) {
            c[a] = t->ilo[a] + (int32_t)(rnd() * (t->ihi[a] - t->ilo[a]));
            c1[a] = c[a] + 1;
        }
        if (sc__brick_footprints(&bd, vol, cam, c, c1, one) != SC_OK)
            die(ctx, "exact footprint");
        sc__fpt_coef fc;
        sc__fptable_coef(t, c, W, H, &fc);
        sc__fptable_weights(t, &fc, w);
        for (int32_t r = fc.row0; r < fc.row1; r++)
            memcpy(img + (size_t)r * W + fc.col0, w + (size_t)(r - fc.row0) * sc__fptable_stride(&fc),
                   (size_t)(fc.col1 - fc.col0) * sizeof *w);
        for (size_t e = 0; e < bd.lists[0].n; e++)
            img[(size_t)bd.lists[0].e[e].row * W + bd.lists[0].e[e].col] -= bd.lists[0].e[e].w;
        for (int32_t r = fc.row0; r < fc.row1; r++)
            for (int32_t x = fc.col0; x < fc.col1; x++) {
                double d = fabs(img[(size_t)r * W + x]);
                m = d > m ? d : m;
                s2 += d * d;
                n++;
                img[(size_t)r * W + x] = 0;
            }
    }
    rs = save;
    *emax = m / t->fmax;
    *erms = sqrt(s2 / (double)(n ? n : 1)) / t->fmax;
    free(w);
    free(img);
    sc__builder_free(&bd);
}

static void session_latency(sc_context *ctx, const sc_volume *vol, const sc_camera *cam,
                            int nodes, const char *what)
{
    sc_session_opts so;
    sc_session_opts_init(&so);
    so.table_nodes = nodes;
    sc_session *s = NULL;
    double t0 = now();
    if (sc_session_create_storeless(ctx, vol, cam, &so, &s) != SC_OK)
        die(ctx, "session");
    double ready = now() - t0;
    const int32_t *n = vol->n;
    /* BENCH_TABLE_EDITS: more one-coefficient edits (for a profiler) */
    enum { NB = 200 };
    int N1 = getenv("BENCH_TABLE_EDITS") && nodes >= 0 ? atoi(getenv("BENCH_TABLE_EDITS")) : 2000;
    N1 = N1 < NB ? NB : N1;
    double *us = malloc((size_t)N1 * sizeof *us);
    for (int it = 0; it < N1; it++) {
        sc_edit e = {SC_EDIT_ADD, 3 + (int32_t)(rnd() * (n[0] - 6)),
                     3 + (int32_t)(rnd() * (n[1] - 6)), 3 + (int32_t)(rnd() * (n[2] - 6)),
                     rnd() - 0.5};
        double a = now();
        if (sc_session_edit(s, &e, 1, NULL) != SC_OK)
            die(ctx, "edit");
        us[it] = 1e6 * (now() - a);
    }
    double p1 = median(us, N1);
    for (int it = 0; it < NB; it++) {
        sc_brush br = {SC_BRUSH_ADD,
                       {6 + rnd() * (n[0] - 12), 6 + rnd() * (n[1] - 12), 6 + rnd() * (n[2] - 12)},
                       2.5, 0.5};
        double a = now();
        if (sc_session_brush(s, &br, NULL) != SC_OK)
            die(ctx, "brush");
        us[it] = 1e6 * (now() - a);
    }
    double pb = median(us, NB);
    printf("storeless %-14s ready %7.3f s  one coefficient p50 %8.3f us  5^3 brush p50 %9.1f us\n",
           what, ready, p1, pb);
    sc_session_destroy(s);
    free(us);
}

int main(int argc, char **argv)
{
    int n = argc > 1 ? atoi(argv[1]) : 121, W = argc > 2 ? atoi(argv[2]) : 512;
    double dir[3] = {1, 2, 3};
    if (argc > 3 && sscanf(argv[3], "%lf,%lf,%lf", &dir[0], &dir[1], &dir[2]) != 3)
        return fprintf(stderr, "bench_table: direction %s: expected dx,dy,dz\n", argv[3]), 2;
    int nodes[16] = {4, 8, 16, 32, 64}, nn = 5;
    if (argc > 4) {
        nn = 0;
        for (char *p = argv[4]; *p && nn < 16; p++) {
            nodes[nn++] = (int)strtol(p, &p, 10);
            if (*p != ',')
                break;
        }
    }
    sc_context *ctx = sc_context_create(NULL);
    size_t total = (size_t)n * n * n;
    double *P = malloc(total * sizeof *P);
    demo_chair(n, P);
    sc_volume_desc vd;
    sc_volume_desc_init(&vd);
    vd.dims[0] = vd.dims[1] = vd.dims[2] = n;
    vd.coeffs = P;
    sc_volume *vol = NULL;
    if (sc_volume_create(ctx, &vd, &vol) != SC_OK)
        die(ctx, "volume");
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, W, W);
    memcpy(cd.dir, dir, sizeof dir);
    sc_camera *cam = NULL;
    if (sc_camera_create(ctx, &cd, vol, &cam) != SC_OK)
        die(ctx, "camera");
    printf("# %d^3 cubic at %dx%d, direction %g,%g,%g, %d threads\n", n, W, W, dir[0], dir[1],
           dir[2], sc__cpu_count());
    for (int k = 0; k < nn; k++)
        for (int taps = 2; taps <= 4; taps += 2) {
            double tb[3];
            sc__fptable *t = NULL;
            for (int r = 0; r < 3; r++) {
                sc__fptable_destroy(t);
                double a = now();
                if (sc__fptable_make(ctx, vol, cam, nodes[k], taps, 0, &t) != SC_OK)
                    die(ctx, "table");
                tb[r] = now() - a;
            }
            double emax, erms;
            true_error(ctx, vol, cam, t, 400, &emax, &erms);
            printf("table nodes %-3d %-6s build %7.4f s  %9.3f MB  estimate %.3g  weights: max "
                   "%.3g rms %.3g (of the largest)%s\n",
                   t->s, taps == 2 ? "linear" : "cubic", median(tb, 3),
                   sc__fptable_bytes(t) / 1e6, t->err_max / t->fmax, emax, erms,
                   nodes[k] ? "" : " (the default)");
            sc__fptable_destroy(t);
        }
    for (int k = 0; k < nn; k++) {
        char what[32];
        snprintf(what, sizeof what, "table %d", nodes[k]);
        session_latency(ctx, vol, cam, nodes[k], what);
    }
    session_latency(ctx, vol, cam, -1, "exact");
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    free(P);
    sc_context_destroy(ctx);
    return 0;
}
