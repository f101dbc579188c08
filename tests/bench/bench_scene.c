/* bench_scene.c -- scenes of patches.
 *
 *   bench_scene [RUNS]          the cost of the ray set-up: per ray, plain
 *       (test every patch) and Embree, and its share of a direct render,
 *       for a 2-patch scene (a 100^3 body and a 60x20x10 caption on it)
 *       and 100 patches of 10^3, at 512x512; medians of RUNS (default 5)
 *   bench_scene stores DIR [RUNS]
 *       the 2-patch scene against its body alone, same camera, in one
 *       run: preprocessing, store size, full render from the store, and
 *       session updates (pages resident), each with the ratio scene/body;
 *       stores are written in DIR
 *   bench_scene color [RUNS]
 *       the chair at 121^3 in colour (ct map, tol 1e-6, 512x512, 2
 *       threads) as one volume (its default path, the cell sweep, and
 *       its ray path, which a scene's rays take) and as a scene of two
 *       patches split at a knot (touching at x = 60): times, ratios, and
 *       the largest difference against the two estimates; then the body
 *       at 100^3 alone and with the caption placed on it (overlapping) */
#include "demo_scene.h"
#include "sc_cellcast.h"
#include "sc_color.h"
#include "splinecast_scene.h"

#include <unistd.h>

#include "bench_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>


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

static void die(sc_context *ctx, const char *what)
{
    const char *m = NULL;
    sc_context_error(ctx, &m);
    fprintf(stderr, "bench_scene: %s: %s\n", what, m ? m : "?");
    exit(1);
}

static unsigned long long rs = 12345;
static double rnd(void)
{
    rs ^= rs << 13;
    rs ^= rs >> 7;
    rs ^= rs << 17;
    return (rs >> 11) * (1.0 / 9007199254740992.0);
}

/* Body and caption; solid = 1: the chair and soft blobs (solids with an
 * iso-surface, for shading), else random values. */
static void two_patches(sc_scene *s, int solid)
{
    double id[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    double cap[12] = {0.9, 0, 0, 20, 0, 0.8, 0.6, 50, 0, -0.6, 0.8, 40};
    if (!solid) {
        add(s, 100, 100, 100, id, 1);
        add(s, 60, 20, 10, cap, 2);
        return;
    }
    double *P = malloc(sizeof(double) * 100 * 100 * 100);
    sc_volume_desc d;
    sc_volume_desc_init(&d);
    d.dims[0] = d.dims[1] = d.dims[2] = 100;
    d.coeffs = P;
    demo_chair(100, P);
    if (sc_scene_add_patch(s, &d, NULL) != SC_OK)
        exit(1);
    d.dims[0] = 60, d.dims[1] = 20, d.dims[2] = 10;
    memcpy(d.placement, cap, sizeof cap);
    demo_blobs(60, 20, 10, P);
    if (sc_scene_add_patch(s, &d, NULL) != SC_OK)
        exit(1);
    free(P);
}

static void line(const char *what, double body, double scene, const char *unit)
{
    printf("  %-46s body %10.3f %-3s scene %10.3f %-3s ratio %.3f\n", what, body, unit, scene,
           unit, scene / body);
}

/* The sessions compared: the body alone, the caption alone, the scene. */
typedef struct trio {
    sc_session *body, *caption;
    sc_scene_session *scene;
} trio;

/* One kind of update, n times, on each session of t, the same sequence
 * twice each: the first pass reads the pages, the second is measured.
 * kind 0: a coefficient next to the last; 1: a random coefficient; 2: a
 * 5^3 block (all in the body); 3: a brush where the caption lies on the
 * body, reaching both patches in the scene: it is compared with the body
 * alone plus the caption alone, which is the work the scene has to do. */
static void updates(sc_context *ctx, const trio *t, int kind, int n, const char *what)
{
    double *u[3], per[3] = {0}, rays[3] = {0};
    for (int on = 0; on < 3; on++) {
        u[on] = calloc((size_t)n, sizeof(double));
        if (on == 1 && kind != 3)
            continue; /* the caption alone only for the brush */
        for (int pass = 0; pass < 2; pass++) {
            int32_t at[3] = {50, 50, 50};
            rs = 777;
            sc_session_stats before, after;
            if (on == 2)
                sc_scene_session_get_stats(t->scene, &before);
            else
                sc_session_get_stats(on ? t->caption : t->body, &before);
            for (int it = 0; it < n; it++) {
                sc_edit e[125];
                int ne = 1;
                if (kind == 0) {
                    int a = (int)(3 * rnd());
                    at[a] += rnd() < 0.5 ? -1 : 1;
                    at[a] = at[a] < 4 ? 4 : at[a] > 95 ? 95 : at[a];
                    e[0] = (sc_edit){SC_EDIT_ADD, at[0], at[1], at[2], 10 * (rnd() - 0.5)};
                } else if (kind == 1) {
                    e[0] = (sc_edit){SC_EDIT_ADD, 4 + (int)(92 * rnd()), 4 + (int)(92 * rnd()),
                                     4 + (int)(92 * rnd()), 10 * (rnd() - 0.5)};
                } else if (kind == 2) {
                    int b[3] = {4 + (int)(87 * rnd()), 4 + (int)(87 * rnd()),
                                4 + (int)(87 * rnd())};
                    ne = 0;
                    for (int i = 0; i < 5; i++)
                        for (int j = 0; j < 5; j++)
                            for (int k = 0; k < 5; k++)
                                e[ne++] = (sc_edit){SC_EDIT_ADD, b[0] + i, b[1] + j, b[2] + k,
                                                    10 * (rnd() - 0.5)};
                }
                /* around the caption's centre, in world space */
                sc_brush br = {SC_BRUSH_ADD,
                               {38 + 18 * rnd(), 59 + 4 * rnd(), 36 + 4 * rnd()}, 2.5,
                               5 * (rnd() - 0.5)};
                sc_scene_edit se[125];
                for (int x = 0; x < ne; x++)
                    se[x] = (sc_scene_edit){e[x].op, 0, e[x].i, e[x].j, e[x].k, e[x].value};
                double t0 = now();
                sc_status st;
                if (on == 2)
                    st = kind == 3 ? sc_scene_session_brush(t->scene, &br, NULL)
                                   : sc_scene_session_edit(t->scene, se, ne, NULL);
                else if (kind == 3)
                    st = sc_session_brush(on ? t->caption : t->body, &br, NULL);
                else
                    st = sc_session_edit(t->body, e, ne, NULL);
                u[on][it] = (now() - t0) * 1e6;
                if (st != SC_OK)
                    die(ctx, "edit");
            }
            if (on == 2)
                sc_scene_session_get_stats(t->scene, &after);
            else
                sc_session_get_stats(on ? t->caption : t->body, &after);
            per[on] = (double)(after.coefficients - before.coefficients) / n;
            rays[on] = (double)(after.recast - before.recast) / n;
        }
    }
    double p50[3], p99[3];
    for (int on = 0; on < 3; on++) {
        qsort(u[on], n, sizeof(double), cmp);
        p50[on] = u[on][n / 2];
        p99[on] = u[on][(int)(0.99 * (n - 1))];
    }
    char w[128];
    if (kind != 3) {
        snprintf(w, sizeof w, "%s, p50", what);
        line(w, p50[0], p50[2], "us");
        snprintf(w, sizeof w, "%s, p99", what);
        line(w, p99[0], p99[2], "us");
    } else {
        printf("  %s: body alone, caption alone, their sum, the scene\n", what);
        printf("    %-44s %9.1f %9.1f %9.1f %9.1f\n", "coefficients changed a brush", per[0],
               per[1], per[0] + per[1], per[2]);
        if (rays[2] > 0)
            printf("    %-44s %9.1f %9.1f %9.1f %9.1f\n", "rays cast again a brush", rays[0],
                   rays[1], rays[0] + rays[1], rays[2]);
        printf("    %-44s %9.1f %9.1f %9.1f %9.1f us, ratio %.3f\n", "p50 of a brush", p50[0],
               p50[1], p50[0] + p50[1], p50[2], p50[2] / (p50[0] + p50[1]));
        printf("    %-44s %9.1f %9.1f %9.1f %9.1f us, ratio %.3f\n", "p99 of a brush", p99[0],
               p99[1], p99[0] + p99[1], p99[2], p99[2] / (p99[0] + p99[1]));
    }
    for (int on = 0; on < 3; on++)
        free(u[on]);
}

static int stores(const char *dir, int runs)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_scene *scene = NULL, *body = NULL;
    sc_scene_create(ctx, &scene);
    sc_scene_create(ctx, &body);
    two_patches(scene, 1);
    sc_volume_desc bd;
    sc_volume_get_desc(sc_scene_patch(scene, 0), &bd);
    sc_scene_add_patch(body, &bd, NULL);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 512, 512);
    cd.dir[0] = 1, cd.dir[1] = 2, cd.dir[2] = 3;
    sc_camera *cam = NULL;
    if (sc_scene_camera(scene, &cd, &cam) != SC_OK)
        die(ctx, "camera");
    char p1[1024], p2[1024];
    snprintf(p1, sizeof p1, "%s/body.scs", dir);
    snprintf(p2, sizeof p2, "%s/scene.sss", dir);
    printf("body 100^3 (the chair) alone vs body + caption 60x20x10 (soft blobs), 512x512, "
           "--dir 1,2,3 framing the scene, 2 threads where threaded, medians of %d\n", runs);
    double t1[64], t2[64];
    sc_preprocess_opts po;
    sc_preprocess_opts_init(&po);
    po.threads = 2;
    for (int r = 0; r < runs && r < 64; r++) {
        double t0 = now();
        if (sc_preprocess(sc_scene_patch(scene, 0), cam, p1, &po) != SC_OK)
            die(ctx, "preprocess");
        t1[r] = now() - t0;
        t0 = now();
        if (sc_scene_preprocess(scene, cam, p2, &po) != SC_OK)
            die(ctx, "scene preprocess");
        t2[r] = now() - t0;
    }
    sc_store_open_opts oo;
    sc_store_open_opts_init(&oo);
    oo.mem_budget = (size_t)4 << 30;
    sc_store *st1 = NULL;
    sc_scene_store *st2 = NULL;
    if (sc_store_open(ctx, p1, &oo, &st1) != SC_OK ||
        sc_scene_store_open(ctx, p2, &oo, &st2) != SC_OK)
        die(ctx, "open");
    sc_store_info i1, ia, ib;
    sc_store_get_info(st1, &i1);
    sc_store_get_info(sc_scene_store_patch(st2, 0), &ia);
    sc_store_get_info(sc_scene_store_patch(st2, 1), &ib);
    double e1 = (double)i1.entries, e2 = (double)(ia.entries + ib.entries);
    double b2 = 0;
    FILE *fp = fopen(p2, "rb");
    if (fp) {
        fseek(fp, 0, SEEK_END);
        b2 = (double)ftell(fp);
        fclose(fp);
    }
    double m1 = median(t1, runs), m2 = median(t2, runs);
    printf("  weights: body %.0f M, scene %.0f M (caption %.2f M)\n", e1 / 1e6, e2 / 1e6,
           ib.entries / 1e6);
    line("preprocess, total", m1, m2, "s");
    line("preprocess, per weight", m1 / e1 * 1e9, m2 / e2 * 1e9, "ns");
    line("store size", i1.file_bytes / 1e6, b2 / 1e6, "MB");
    line("bytes per weight", i1.file_bytes / e1, b2 / e2, "B");
    /* full render from the store, pages resident after the first */
    sc_image *img = NULL;
    sc_image_create(ctx, 512, 512, &img);
    for (int r = 0; r <= runs && r < 64; r++) {
        double t0 = now();
        if (sc_store_render(st1, bd.coeffs, 2, img) != SC_OK)
            die(ctx, "render");
        double d1 = now() - t0;
        t0 = now();
        if (sc_scene_store_render(st2, scene, 2, img) != SC_OK)
            die(ctx, "scene render");
        if (r) {
            t1[r - 1] = d1;
            t2[r - 1] = now() - t0;
        }
    }
    m1 = median(t1, runs), m2 = median(t2, runs);
    line("full render from the store", m1, m2, "s");
    line("full render, per weight", m1 / e1 * 1e9, m2 / e2 * 1e9, "ns");
    /* sessions, pages resident (each measured pass follows a pass that
     * reads them); the caption alone for the brushes that reach it */
    char p3[1024];
    snprintf(p3, sizeof p3, "%s/caption.scs", dir);
    sc_volume_desc cdsc;
    sc_volume_get_desc(sc_scene_patch(scene, 1), &cdsc);
    sc_store *st3 = NULL;
    if (sc_preprocess(sc_scene_patch(scene, 1), cam, p3, &po) != SC_OK ||
        sc_store_open(ctx, p3, &oo, &st3) != SC_OK)
        die(ctx, "caption store");
    for (int shaded = 0; shaded < 2; shaded++) {
        sc_session_opts so;
        sc_session_opts_init(&so);
        so.shading = shaded; /* the chair and the caption's blobs at iso 50 */
        trio t = {NULL, NULL, NULL};
        if (sc_session_create(ctx, st1, bd.coeffs, &so, &t.body) != SC_OK ||
            sc_session_create(ctx, st3, cdsc.coeffs, &so, &t.caption) != SC_OK ||
            sc_scene_session_create(ctx, st2, scene, &so, &t.scene) != SC_OK)
            die(ctx, "session");
        if (!shaded) {
            updates(ctx, &t, 0, 20000, "single coefficient, neighbour walk");
            updates(ctx, &t, 1, 20000, "single coefficient, random");
            updates(ctx, &t, 2, 400, "5^3 block (125 coefficients)");
            updates(ctx, &t, 3, 400, "brush r 2.5 on the caption");
        } else {
            updates(ctx, &t, 0, 4000, "shaded: single coefficient, neighbour walk");
            updates(ctx, &t, 2, 200, "shaded: 5^3 block");
            updates(ctx, &t, 3, 200, "shaded: brush r 2.5 on the caption");
        }
        sc_session_destroy(t.body);
        sc_session_destroy(t.caption);
        sc_scene_session_destroy(t.scene);
    }
    sc_store_close(st3);
    unlink(p3);
    sc_image_destroy(img);
    sc_store_close(st1);
    sc_scene_store_close(st2);
    unlink(p1);
    unlink(p2);
    sc_camera_destroy(cam);
    sc_scene_destroy(scene);
    sc_scene_destroy(body);
    sc_context_destroy(ctx);
    return 0;
}

static int color(int runs)
{
    const int n = 121, m = 60, plane = n * n;
    sc_context *ctx = sc_context_create(NULL);
    double *P = malloc(sizeof *P * (size_t)n * plane);
    demo_chair(n, P);
    sc_volume_desc d;
    sc_volume_desc_init(&d);
    d.dims[0] = d.dims[1] = d.dims[2] = n;
    d.coeffs = P;
    sc_volume *whole = NULL;
    if (sc_volume_create(ctx, &d, &whole) != SC_OK)
        die(ctx, "volume");
    sc_scene *s = NULL;
    sc_scene_create(ctx, &s);
    sc_volume_desc part = d; /* i < m: x in [3, m]; i >= m - 3: placed at [m, n] */
    part.dims[0] = m;
    if (sc_scene_add_patch(s, &part, NULL) != SC_OK)
        die(ctx, "patch 0");
    part.dims[0] = n - (m - 3);
    part.coeffs = P + (size_t)(m - 3) * plane;
    part.placement[3] += m - 3;
    if (sc_scene_add_patch(s, &part, NULL) != SC_OK)
        die(ctx, "patch 1");
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 512, 512);
    cd.dir[0] = 0.55, cd.dir[1] = -0.45, cd.dir[2] = -1;
    sc_camera *cam = NULL;
    if (sc_camera_create(ctx, &cd, whole, &cam) != SC_OK)
        die(ctx, "camera");
    double tq[8], trgb[24];
    int32_t nt = sc_colormap("ct", 0, 100, tq, trgb, 8);
    sc_transfer tf = {nt, tq, trgb, 1.0};
    sc_color_opts o;
    sc_color_opts_init(&o);
    o.transfer = &tf;
    o.sigma = 0.00118;
    o.threads = 2;
    size_t np = 512 * 512;
    double *a = malloc(sizeof *a * 4 * np), *b = malloc(sizeof *b * 4 * np);
    double *ea = malloc(sizeof *ea * np), *eb = malloc(sizeof *eb * np);
    double *tv = malloc(sizeof *tv * runs), *ts = malloc(sizeof *ts * runs);
    double *tr = malloc(sizeof *tr * runs);
    for (int r = 0; r < runs; r++) { /* alternated, so that all see the same machine */
        double t0 = now();
        if (sc__render_color_path(whole, cam, &o, a, ea, SC__RENDER_RAYS) != SC_OK)
            die(ctx, "volume colour, rays");
        tr[r] = now() - t0;
        t0 = now();
        if (sc_render_color(whole, cam, &o, a, ea) != SC_OK)
            die(ctx, "volume colour");
        tv[r] = now() - t0;
        t0 = now();
        if (sc_scene_render_color(s, cam, &o, SC_RAY_SETUP_AUTO, b, eb) != SC_OK)
            die(ctx, "scene colour");
        ts[r] = now() - t0;
    }
    double worst = 0, over = 0;
    for (size_t p = 0; p < np; p++)
        for (int c = 0; c < 3; c++) {
            double diff = fabs(a[4 * p + c] - b[4 * p + c]);
            worst = diff > worst ? diff : worst;
            double r = diff / (ea[p] + eb[p] + 1e-300);
            over = r > over ? r : over;
        }
    double mv = median(tv, runs), ms = median(ts, runs), mr = median(tr, runs);
    printf("colour, chair 121^3, 512x512, 2 threads, medians of %d\n", runs);
    printf("  one volume, default (cells) %8.3f s\n", mv);
    printf("  one volume, rays            %8.3f s\n", mr);
    printf("  two patches (scene, rays)   %8.3f s   %.2f x rays, %.2f x default\n", ms,
           ms / mr, ms / mv);
    printf("  largest difference %.3g; at most %.3g of the two estimates' sum\n", worst, over);
    /* overlapping: the body and the caption placed on it (the caption's q
     * adds to the body's where they overlap) against the body alone */
    sc_scene *both = NULL, *alone = NULL;
    sc_scene_create(ctx, &both);
    sc_scene_create(ctx, &alone);
    two_patches(both, 1);
    sc_volume_desc bd;
    sc_volume_get_desc(sc_scene_patch(both, 0), &bd);
    if (sc_scene_add_patch(alone, &bd, NULL) != SC_OK)
        die(ctx, "body");
    sc_camera *cam2 = NULL;
    if (sc_scene_camera(both, &cd, &cam2) != SC_OK)
        die(ctx, "camera");
    double *tb = malloc(sizeof *tb * runs), *tc = malloc(sizeof *tc * runs);
    for (int r = 0; r < runs; r++) {
        double t0 = now();
        if (sc_scene_render_color(alone, cam2, &o, SC_RAY_SETUP_AUTO, a, ea) != SC_OK)
            die(ctx, "body colour");
        tb[r] = now() - t0;
        t0 = now();
        if (sc_scene_render_color(both, cam2, &o, SC_RAY_SETUP_AUTO, b, eb) != SC_OK)
            die(ctx, "body + caption colour");
        tc[r] = now() - t0;
    }
    size_t differ = 0;
    for (size_t p = 0; p < np; p++)
        differ += fabs(a[4 * p + 3] - b[4 * p + 3]) > 1e-12;
    double mb = median(tb, runs), mc = median(tc, runs);
    printf("overlapping: body 100^3 + caption 60x20x10 placed on it, same map and camera\n");
    printf("  body alone (scene)          %8.3f s\n", mb);
    printf("  body + caption (overlap)    %8.3f s   %.2f x the body's; %zu pixels see the caption\n",
           mc, mc / mb, differ);
    free(tb), free(tc);
    sc_camera_destroy(cam2);
    sc_scene_destroy(both);
    sc_scene_destroy(alone);
    free(a), free(b), free(ea), free(eb), free(tv), free(ts), free(tr), free(P);
    sc_camera_destroy(cam);
    sc_scene_destroy(s);
    sc_volume_destroy(whole);
    sc_context_destroy(ctx);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc >= 2 && !strcmp(argv[1], "color"))
        return color(argc > 2 ? atoi(argv[2]) : 5);
    if (argc >= 3 && !strcmp(argv[1], "stores"))
        return stores(argv[2], argc > 3 ? atoi(argv[3]) : 3);
    int runs = argc > 1 ? atoi(argv[1]) : 5;
    sc_context *ctx = sc_context_create(NULL);
    for (int kind = 0; kind < 2; kind++) {
        sc_scene *s = NULL;
        sc_scene_create(ctx, &s);
        if (kind == 0) {
            two_patches(s, 0);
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
