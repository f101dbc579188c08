/* bench_session.c -- update latency of sculpting sessions.
 *
 *   bench_session resident STORE COEFFS.npy      pages resident: single
 *       coefficient, 5^3 batch, 5^3 with shading, and storeless, p50/p99
 *       (shading on the built-in chair scene at the store's mesh size, so
 *       that the iso-surface lies inside the volume: the weights do not
 *       depend on the coefficients, any store of the mesh serves it)
 *   bench_session batch STORE COEFFS.npy         one batch of 10^4 random
 *       edits, median of 21 (the C side of the binding benchmark)
 *   bench_session stroke STORE COEFFS.npy MEM    out of core: the store's
 *       pages dropped from the OS cache, a stroke of brushes at 10 per
 *       second under a MEM-byte page cache; per-brush p50/p99 and peak RSS
 *
 * Prints one line per measurement. */
#define _GNU_SOURCE
#include "demo_scene.h"
#include "splinecast_session.h"

#include <fcntl.h>
#include "bench_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>



static void report(const char *what, double *us, size_t n, double per)
{
    qsort(us, n, sizeof *us, cmp);
    double p50 = us[n / 2], p99 = us[(size_t)(0.99 * (n - 1))];
    printf("%-44s n=%-6zu p50 %9.3f us  p99 %9.3f us", what, n, p50, p99);
    if (per > 1)
        printf("  (p50 %.3f us per coefficient)", p50 / per);
    printf("\n");
}

static unsigned long long rs = 12345;
static double rnd(void)
{
    rs ^= rs << 13;
    rs ^= rs >> 7;
    rs ^= rs << 17;
    return (rs >> 11) * (1.0 / 9007199254740992.0);
}

static void die(sc_context *ctx, const char *what)
{
    const char *m = NULL;
    sc_context_error(ctx, &m);
    fprintf(stderr, "bench_session: %s: %s\n", what, m ? m : "?");
    exit(1);
}

/* A 5^3 block of ADD edits at a random interior position. */
static void block_edits(sc_edit *e, const int32_t n[3], int32_t at[3])
{
    for (int a = 0; a < 3; a++)
        if (at[a] < 0)
            at[a] = 4 + (int32_t)((n[a] - 13) * rnd());
    int m = 0;
    for (int i = 0; i < 5; i++)
        for (int j = 0; j < 5; j++)
            for (int k = 0; k < 5; k++)
                e[m++] = (sc_edit){SC_EDIT_ADD, at[0] + i, at[1] + j, at[2] + k, 10 * (rnd() - 0.5)};
}

static void run_updates(sc_context *ctx, sc_session *s, const int32_t n[3], const char *label,
                        int singles, int blocks)
{
    double *us = malloc(sizeof(double) * (singles > blocks ? singles : blocks));
    char what[128];
    if (singles) {
        for (int it = 0; it < singles; it++) {
            sc_edit e = {SC_EDIT_ADD, 4 + (int32_t)((n[0] - 8) * rnd()),
                         4 + (int32_t)((n[1] - 8) * rnd()), 4 + (int32_t)((n[2] - 8) * rnd()),
                         10 * (rnd() - 0.5)};
            double t0 = now();
            if (sc_session_edit(s, &e, 1, NULL) != SC_OK)
                die(ctx, "edit");
            us[it] = (now() - t0) * 1e6;
        }
        snprintf(what, sizeof what, "%s single coefficient, random", label);
        report(what, us, (size_t)singles, 0);
        /* as a sculptor does: each edit next to the previous one */
        int32_t at[3] = {n[0] / 2, n[1] / 2, n[2] / 2};
        for (int it = 0; it < singles; it++) {
            int a = (int)(3 * rnd());
            at[a] += rnd() < 0.5 ? -1 : 1;
            at[a] = at[a] < 4 ? 4 : at[a] > n[a] - 5 ? n[a] - 5 : at[a];
            sc_edit e = {SC_EDIT_ADD, at[0], at[1], at[2], 10 * (rnd() - 0.5)};
            double t0 = now();
            if (sc_session_edit(s, &e, 1, NULL) != SC_OK)
                die(ctx, "edit");
            us[it] = (now() - t0) * 1e6;
        }
        snprintf(what, sizeof what, "%s single coefficient, neighbour walk", label);
        report(what, us, (size_t)singles, 0);
    }
    if (blocks) {
        sc_edit e[125];
        for (int it = 0; it < blocks; it++) {
            int32_t at[3] = {-1, -1, -1};
            block_edits(e, n, at);
            double t0 = now();
            if (sc_session_edit(s, e, 125, NULL) != SC_OK)
                die(ctx, "batch");
            us[it] = (now() - t0) * 1e6;
        }
        snprintf(what, sizeof what, "%s 5^3 brush (125 coefficients)", label);
        report(what, us, (size_t)blocks, 125);
    }
    free(us);
}

/* A 5^3 brush alone, and with its dirty-rectangle frame taken and
 * displayed (Y and RGB of the rectangle only, into caller memory), in
 * alternation; medians and their ratio. */
static void run_frames(sc_context *ctx, sc_session *s, const int32_t n[3], const char *label,
                       int blocks)
{
    int32_t w = 0, h = 0;
    sc_session_view_size(s, 0, &w, &h);
    float *Y = malloc(sizeof(float) * (size_t)w * h), *RGB = malloc(sizeof(float) * 3 * (size_t)w * h);
    double *alone = malloc(sizeof(double) * blocks), *framed = malloc(sizeof(double) * blocks);
    sc_display d;
    sc_display_init(&d);
    d.sigma = 0.01;
    sc_edit e[125];
    double area = 0;
    for (int it = 0; it < 2 * blocks; it++) {
        int32_t at[3] = {-1, -1, -1};
        block_edits(e, n, at);
        sc_rect r;
        sc_session_take_dirty(s, 0, &r);
        double t0 = now();
        if (sc_session_edit(s, e, 125, NULL) != SC_OK)
            die(ctx, "batch");
        if (it % 2) {
            sc_session_take_dirty(s, 0, &r);
            if (sc_session_view_display(s, 0, &r, &d, NULL, Y, RGB) != SC_OK)
                die(ctx, "display");
            framed[it / 2] = (now() - t0) * 1e6;
            area += (double)(r.x1 - r.x0) * (r.y1 - r.y0);
        } else {
            alone[it / 2] = (now() - t0) * 1e6;
        }
    }
    char what[128];
    snprintf(what, sizeof what, "%s 5^3 brush alone", label);
    report(what, alone, (size_t)blocks, 0);
    snprintf(what, sizeof what, "%s 5^3 brush + dirty frame (Y, RGB)", label);
    report(what, framed, (size_t)blocks, 0);
    printf("  mean dirty rectangle %.0f pixels of %d\n", area / blocks, (int)(w * h));
    free(Y), free(RGB), free(alone), free(framed);
}

/* The coefficients of a .npy, and their mesh. */
static double *load_coeffs(sc_context *ctx, const char *path, int32_t n[3])
{
    double *P;
    int64_t dims[3];
    if (sc_npy_read(ctx, path, &P, dims) != SC_OK)
        die(ctx, "coefficients");
    for (int a = 0; a < 3; a++)
        n[a] = (int32_t)dims[a];
    return P;
}

int main(int argc, char **argv)
{
    if (argc >= 4 && !strcmp(argv[1], "batch")) {
        /* 10^4 random ADD edits in one batch, median of 20, pages resident */
        sc_context *ctx = sc_context_create(NULL);
        int32_t n[3];
        double *P = load_coeffs(ctx, argv[3], n);
        sc_store_open_opts oo;
        sc_store_open_opts_init(&oo);
        oo.mem_budget = (size_t)4 << 30;
        sc_store *store = NULL;
        sc_session *s = NULL;
        if (sc_store_open(ctx, argv[2], &oo, &store) != SC_OK ||
            sc_session_create(ctx, store, P, NULL, &s) != SC_OK)
            die(ctx, "open");
        enum { NE = 10000, RUNS = 21 };
        sc_edit *e = malloc(sizeof *e * NE);
        double us[RUNS];
        for (int r = 0; r < RUNS + 1; r++) {
            for (int x = 0; x < NE; x++)
                e[x] = (sc_edit){SC_EDIT_ADD, (int32_t)(n[0] * rnd()), (int32_t)(n[1] * rnd()),
                                 (int32_t)(n[2] * rnd()), rnd() - 0.5};
            double t0 = now();
            if (sc_session_edit(s, e, NE, NULL) != SC_OK)
                die(ctx, "batch");
            if (r > 0) /* the first run reads the pages */
                us[r - 1] = (now() - t0) * 1e6;
        }
        report("C: batch of 10^4 random edits", us, RUNS, 0);
        free(e);
        sc_session_destroy(s);
        sc_store_close(store);
        sc_free(ctx, P);
        sc_context_destroy(ctx);
        return 0;
    }
    if (argc >= 4 && !strcmp(argv[1], "default")) {
        /* what a user gets without choosing: the default page-cache budget
         * (the smaller of the store and a quarter of RAM), no warm-up */
        sc_context *ctx = sc_context_create(NULL);
        int32_t n[3];
        double *P = load_coeffs(ctx, argv[3], n);
        sc_store *store = NULL;
        if (sc_store_open(ctx, argv[2], NULL, &store) != SC_OK)
            die(ctx, "open");
        sc_cache_stats cs;
        sc_store_cache_stats(store, &cs);
        printf("default page-cache budget: %.1f MB\n", cs.budget / 1e6);
        sc_session *s = NULL;
        if (sc_session_create(ctx, store, P, NULL, &s) != SC_OK)
            die(ctx, "session");
        run_updates(ctx, s, n, "store, default budget, cold", 20000, 2000);
        run_frames(ctx, s, n, "store, default budget", 2000);
        sc_session_destroy(s);
        sc_store_close(store);
        free(P);
        sc_context_destroy(ctx);
        return 0;
    }
    if (argc < 4 || (strcmp(argv[1], "resident") && strcmp(argv[1], "stroke")) ||
        (!strcmp(argv[1], "stroke") && argc < 5)) {
        fprintf(stderr, "usage: bench_session resident STORE COEFFS.npy\n"
                        "       bench_session default STORE COEFFS.npy\n"
                        "       bench_session stroke STORE COEFFS.npy MEM_BYTES\n");
        return 2;
    }
    sc_context *ctx = sc_context_create(NULL);
    int32_t n[3];
    double *P = load_coeffs(ctx, argv[3], n);
    sc_store_open_opts oo;
    sc_store_open_opts_init(&oo);
    int stroke = !strcmp(argv[1], "stroke");
    oo.mem_budget = stroke ? (size_t)atof(argv[4]) : (size_t)4 << 30;
    if (stroke) { /* out of core for real: drop the file from the OS cache */
        int fd = open(argv[2], O_RDONLY);
        if (fd >= 0) {
            posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
            close(fd);
        }
    }
    sc_store *store = NULL;
    if (sc_store_open(ctx, argv[2], &oo, &store) != SC_OK)
        die(ctx, "open");
    sc_store_info in;
    sc_store_get_info(store, &in);
    printf("store %s: %dx%dx%d at %dx%d, %.1f MB, cache budget %.1f MB\n", argv[2], n[0], n[1],
           n[2], in.camera.width, in.camera.height, in.file_bytes / 1e6, oo.mem_budget / 1e6);
    sc_session *s = NULL;
    double t0 = now();
    if (sc_session_create(ctx, store, P, NULL, &s) != SC_OK)
        die(ctx, "session");
    printf("session created (full render from the store) in %.3f s\n", now() - t0);

    if (!stroke) {
        /* make every page resident */
        sc_store_entry *ent = malloc(sizeof *ent * 1000000);
        size_t cnt;
        t0 = now();
        for (int32_t i = 0; i < n[0]; i += in.brick[0])
            for (int32_t j = 0; j < n[1]; j += in.brick[1])
                for (int32_t k = 0; k < n[2]; k += in.brick[2])
                    sc_store_footprint(store, i, j, k, ent, 1000000, &cnt);
        free(ent);
        sc_cache_stats cs;
        sc_store_cache_stats(store, &cs);
        printf("pages resident: %.1f MB in %.2f s\n", cs.resident / 1e6, now() - t0);
        run_updates(ctx, s, n, "store", 20000, 2000);
        sc_session_destroy(s);
        /* shading */
        sc_session_opts so;
        sc_session_opts_init(&so);
        so.shading = 1;
        double *chair = malloc(sizeof(double) * (size_t)n[0] * n[1] * n[2]);
        if (n[0] != n[1] || n[1] != n[2])
            die(ctx, "the chair needs a cube mesh");
        demo_chair(n[0], chair);
        t0 = now();
        if (sc_session_create(ctx, store, chair, &so, &s) != SC_OK)
            die(ctx, "shaded session");
        printf("shaded session created in %.3f s\n", now() - t0);
        run_updates(ctx, s, n, "store+shading (chair)", 2000, 500);
        sc_session_stats st;
        sc_session_get_stats(s, &st);
        printf("  rays recast per edit call: %.1f\n", (double)st.recast / st.edits);
        sc_session_destroy(s);
        free(chair);
        /* k views of one store (signed permutations of its direction) */
        {
            sc_view_map all[96];
            size_t nmaps;
            t0 = now();
            sc_store_views(store, all, &nmaps);
            sc_camera *mc = NULL;
            if (sc_store_map_camera(store, &all[7], &mc) != SC_OK)
                die(ctx, "map camera");
            sc_camera_destroy(mc);
            printf("mapped view opened (map + camera, no preprocessing) in %.1f us; %zu views\n",
                   (now() - t0) * 1e6, nmaps);
            double base = 0;
            for (int k = 1; k <= 6; k++) {
                if (k == 4 || k == 5)
                    continue;
                if (sc_session_create(ctx, store, P, NULL, &s) != SC_OK)
                    die(ctx, "session");
                t0 = now();
                for (int v = 1; v < k; v++)
                    if (sc_session_add_view(s, store, &all[8 * v + 1], NULL) != SC_OK)
                        die(ctx, "add view");
                double t_add = now() - t0;
                enum { NB = 400 };
                double us[NB];
                sc_edit e[125];
                for (int it = 0; it < NB; it++) {
                    int32_t at[3] = {-1, -1, -1};
                    block_edits(e, n, at);
                    double t1 = now();
                    if (sc_session_edit(s, e, 125, NULL) != SC_OK)
                        die(ctx, "batch");
                    us[it] = (now() - t1) * 1e6;
                }
                qsort(us, NB, sizeof *us, cmp);
                if (k == 1)
                    base = us[NB / 2];
                printf("%d view%s: 5^3 brush p50 %8.1f us = %.2f x one view (k x = %d); "
                       "adding %d views took %.2f s (their initial renders)\n",
                       k, k > 1 ? "s" : " ", us[NB / 2], us[NB / 2] / base, k, k - 1, t_add);
                sc_session_destroy(s);
            }
        }
        /* storeless */
        sc_volume_desc vd;
        sc_store_volume_desc(store, &vd);
        vd.coeffs = P;
        vd.copy_coeffs = 0;
        sc_volume *vol = NULL;
        sc_camera *cam = NULL;
        if (sc_volume_create(ctx, &vd, &vol) != SC_OK || sc_store_camera(store, &cam) != SC_OK)
            die(ctx, "volume");
        t0 = now();
        if (sc_session_create_storeless(ctx, vol, cam, NULL, &s) != SC_OK)
            die(ctx, "storeless session");
        printf("storeless session created (direct render) in %.3f s\n", now() - t0);
        run_updates(ctx, s, n, "storeless", 2000, 200);
        sc_session_destroy(s);
        sc_camera_destroy(cam);
        sc_volume_destroy(vol);
    } else {
        /* Two strokes of 200 brushes at 10 per second: one sweeping (two
         * coefficients a step, turning at random, bouncing off the mesh's
         * edges), one jumping to a random place each time (every brush on
         * cold pages: the worst case for the cache). */
        enum { BRUSHES = 200 };
        double us[BRUSHES];
        sc_edit e[125];
        for (int kind = 0; kind < 2; kind++) {
            int32_t at[3] = {n[0] / 2, n[1] / 2, n[2] / 2}, dir[3] = {2, 0, 0};
            double start = now();
            for (int it = 0; it < BRUSHES; it++) {
                if (kind == 0) {
                    if (rnd() < 0.2) { /* turn */
                        memset(dir, 0, sizeof dir);
                        dir[(int)(3 * rnd())] = rnd() < 0.5 ? -2 : 2;
                    }
                    for (int a = 0; a < 3; a++) {
                        at[a] += dir[a];
                        if (at[a] < 4 || at[a] > n[a] - 9) {
                            dir[a] = -dir[a];
                            at[a] += 2 * dir[a];
                        }
                    }
                }
                int32_t pos[3] = {at[0], at[1], at[2]};
                if (kind == 1)
                    pos[0] = pos[1] = pos[2] = -1;
                block_edits(e, n, pos);
                double t1 = now();
                if (sc_session_edit(s, e, 125, NULL) != SC_OK)
                    die(ctx, "stroke");
                us[it] = (now() - t1) * 1e6;
                double next = start + 0.1 * (it + 1);
                while (now() < next)
                    usleep(1000);
            }
            report(kind ? "stroke, random jumps, 10/s, out of core"
                        : "stroke, sweeping, 10/s, out of core", us, BRUSHES, 0);
        }
        sc_cache_stats cs;
        sc_store_cache_stats(store, &cs);
        struct rusage ru;
        getrusage(RUSAGE_SELF, &ru);
        printf("cache: peak %.1f MB of %.1f MB, %llu misses, %llu evictions; peak RSS %.1f MB "
               "(budget + %.1f MB)\n",
               cs.peak_resident / 1e6, cs.budget / 1e6, (unsigned long long)cs.misses,
               (unsigned long long)cs.evictions, ru.ru_maxrss / 1024.0,
               ru.ru_maxrss / 1024.0 - cs.budget / 1048576.0);
        sc_session_destroy(s);
    }
    sc_store_close(store);
    sc_free(ctx, P);
    sc_context_destroy(ctx);
    return 0;
}
