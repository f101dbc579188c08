/* test_cells.c -- the cell-major direct render against the ray walk: the
 * same segments (bit for bit, in the same order), tau within its stated
 * bound on signed, dense and sparse data of every order and both domains
 * with sheared placements and axis views, images identical for any thread
 * count, the fallbacks, and both against the independent reference. */
#include "sc_cellcast.h"
#include "sc_color.h"
#include "sc_raycast.h"
#include "sc_cpu.h"
#include "sc_traverse.h"
#include "test_util.h"
#include "test_list.h"

#include <math.h>
#include <string.h>

/* A volume of n^3 coefficients with the given orders, domain, data kind
 * (0 dense in [1, 100), 1 signed in [-100, 100), 2 sparse: dense values in
 * a few blobs of cells, zero elsewhere) and placement (0 identity, 1 a
 * shear with a rotation and unequal scales). */
static sc_volume *cells_volume(sc_context *ctx, int n, const int o[3], sc_domain dom, int kind,
                               int sheared, unsigned long long seed)
{
    size_t total = (size_t)n * n * n;
    double *P = malloc(total * sizeof *P);
    for (size_t x = 0; x < total; x++) {
        double r = test_rand(&seed);
        P[x] = kind == 1 ? -100 + 200 * r : 1 + 99 * r;
        if (kind == 2) {
            int i = (int)(x / ((size_t)n * n)), j = (int)(x / n % n), k = (int)(x % n);
            int in = (i % 7 < 2 && j % 5 < 3) || (k % 6 == 1 && i > n / 2);
            P[x] = in ? P[x] : 0;
        }
    }
    sc_volume_desc vd;
    sc_volume_desc_init(&vd);
    vd.dims[0] = vd.dims[1] = vd.dims[2] = n;
    memcpy(vd.order, o, sizeof vd.order);
    vd.domain = dom;
    vd.coeffs = P;
    if (sheared) {
        const double pl[12] = {1.3, 0.4, -0.2, 2.0, -0.3, 0.9, 0.5, -1.0, 0.1, -0.2, 1.6, 0.5};
        memcpy(vd.placement, pl, sizeof pl);
    }
    sc_volume *vol = NULL;
    CHECK_OK(sc_volume_create(ctx, &vd, &vol));
    free(P);
    return vol;
}

/* The walk's segments of pixel (col, row), as the ray path makes them. */
static size_t walk_segments(const sc_volume *vol, const sc_camera *cam, int col, int row,
                            double *s0, double *s1, int (*cell)[3], size_t cap)
{
    double o[3], d[3], smin;
    sc_camera_pixel_ray(cam, col, row, o, d, &smin);
    sc__ray r;
    if (sc__ray_setup(vol, o, d, smin, &r) != 1)
        return 0;
    sc__walker w;
    sc__segment seg = {0};
    sc__walker_init(&w, vol, &r);
    size_t n = 0;
    while (sc__walker_next(&w, &seg)) {
        if (n < cap) {
            s0[n] = seg.s0;
            s1[n] = seg.s1;
            memcpy(cell[n], seg.cell, sizeof seg.cell);
        }
        n++;
    }
    return n;
}

static const int ORDERS[][3] = {{4, 4, 4}, {2, 3, 4}, {1, 2, 1}, {3, 3, 3}, {4, 1, 2}};
#define NORDERS (int)(sizeof ORDERS / sizeof ORDERS[0])
static const double DIR[3] = {1, 2, 3};
static const char *const AXES[] = {NULL, "+x", "-y", "+z"};

/* Every pixel's segment list is the walk's, in the walk's order: the
 * walk's interior-plane rule (no duplicate sliver cell) and the sweep's
 * order, bit for bit. */
void test_cell_segments_equal_walk(void)
{
    sc_context *ctx = sc_context_create(NULL);
    enum { CAP = 256 };
    static double a0[CAP], a1[CAP], b0[CAP], b1[CAP];
    static int ac[CAP][3], bc[CAP][3];
    long rays = 0, segments = 0, dup = 0;
    for (int oi = 0; oi < NORDERS; oi++)
        for (int dom = 0; dom < 2; dom++)
            for (int ax = 0; ax < 4; ax++) {
                sc_volume *vol = cells_volume(ctx, 9, ORDERS[oi], dom ? SC_DOMAIN_FULL
                                                                      : SC_DOMAIN_VALID,
                                              0, (oi + ax) % 2, 40 + oi);
                sc_camera *cam = test_camera(ctx, vol, 37, 29, AXES[ax], DIR);
                sc__cellcast_view v;
                CHECK(sc__cellcast_view_make(vol, cam, NULL, &v));
                for (int row = 0; row < 29; row++)
                    for (int col = 0; col < 37; col++) {
                        size_t n = sc__cellcast_segments(&v, col, row, a0, a1, ac, CAP);
                        size_t m = walk_segments(vol, cam, col, row, b0, b1, bc, CAP);
                        CHECK(n == m && n <= CAP);
                        int same = n == m;
                        for (size_t k = 0; k < n && k < CAP && same; k++)
                            same = a0[k] == b0[k] && a1[k] == b1[k] &&
                                   memcmp(ac[k], bc[k], sizeof ac[k]) == 0;
                        CHECK(same);
                        for (size_t k = 1; k < m && k < CAP; k++) /* no cell twice */
                            dup += memcmp(bc[k], bc[k - 1], sizeof bc[k]) == 0;
                        rays += m > 0;
                        segments += (long)m;
                    }
                sc_camera_destroy(cam);
                sc_volume_destroy(vol);
            }
    fprintf(stderr, "  %ld rays, %ld segments equal; %ld cells counted twice\n", rays, segments,
            dup);
    CHECK(rays > 10000 && dup == 0);
    sc_context_destroy(ctx);
}

/* tau by cells against tau by rays: |difference| <= 1e-14 L max|P| per
 * pixel, L the chord's length (|tau| <= L max|P|, q being a convex
 * combination of the block's coefficients); and both against the
 * independent reference on a few pixels. */
void test_cell_render_matches_rays(void)
{
    sc_context *ctx = sc_context_create(NULL);
    double worst = 0;
    for (int oi = 0; oi < NORDERS; oi++)
        for (int kind = 0; kind < 3; kind++)
            for (int dom = 0; dom < 2; dom++)
                for (int ax = 0; ax < 4; ax += 3 - kind) {
                    int n = 12;
                    sc_volume *vol = cells_volume(ctx, n, ORDERS[oi],
                                                  dom ? SC_DOMAIN_FULL : SC_DOMAIN_VALID, kind,
                                                  (oi + kind) % 2, 70 + 3 * oi + kind);
                    sc_camera *cam = test_camera(ctx, vol, 70, 60, AXES[ax], DIR);
                    sc_image *a = NULL, *b = NULL;
                    CHECK_OK(sc_image_create(ctx, 70, 60, &a));
                    CHECK_OK(sc_image_create(ctx, 70, 60, &b));
                    sc_render_opts ro;
                    sc_render_opts_init(&ro);
                    ro.threads = 2;
                    CHECK_OK(sc__render_path(vol, cam, &ro, a, SC__RENDER_CELLS));
                    CHECK_OK(sc__render_path(vol, cam, &ro, b, SC__RENDER_RAYS));
                    const double *P = sc_volume_coeffs(vol);
                    double pmax = 0;
                    for (int x = 0; x < n * n * n; x++)
                        pmax = fabs(P[x]) > pmax ? fabs(P[x]) : pmax;
                    for (int row = 0; row < 60; row++)
                        for (int col = 0; col < 70; col++) {
                            size_t px = (size_t)row * 70 + col;
                            CHECK(sc_image_alpha(a)[px] == sc_image_alpha(b)[px]);
                            double o[3], d[3], smin;
                            sc_camera_pixel_ray(cam, col, row, o, d, &smin);
                            sc__ray r;
                            if (sc__ray_setup(vol, o, d, smin, &r) != 1) {
                                CHECK(sc_image_tau(a)[px] == 0);
                                continue;
                            }
                            double e = fabs(sc_image_tau(a)[px] - sc_image_tau(b)[px]) /
                                       ((r.sb - r.sa) * pmax);
                            worst = test_worst(worst, e);
                            if ((row * 70 + col) % 397 == 0) { /* the reference */
                                int dims[3] = {n, n, n}, o3[3];
                                memcpy(o3, ORDERS[oi], sizeof o3);
                                double want = ref_integral(dims, o3, P, NULL, r.p0, r.dp, r.sa,
                                                           r.sb);
                                double scale = (r.sb - r.sa) * pmax;
                                CHECK(fabs(sc_image_tau(a)[px] - want) <= 1e-12 * scale);
                            }
                        }
                    sc_image_destroy(a);
                    sc_image_destroy(b);
                    sc_camera_destroy(cam);
                    sc_volume_destroy(vol);
                }
    fprintf(stderr, "  cells vs rays: worst %.2e of L max|P| (bound 1e-14)\n", worst);
    CHECK(worst <= 1e-14);
    sc_context_destroy(ctx);
}

/* A perspective view of the tests' 20^3 volume at 150x130, which the cell
 * path does not serve. */
static sc_camera *perspective_camera(sc_context *ctx, const sc_volume *vol)
{
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 150, 130);
    cd.projection = SC_PERSPECTIVE;
    cd.eye[0] = 40, cd.eye[1] = 35, cd.eye[2] = -30;
    cd.flags |= SC_CAMERA_HAS_TARGET;
    cd.target[0] = cd.target[1] = cd.target[2] = 10;
    sc_camera *persp = NULL;
    CHECK_OK(sc_camera_create(ctx, &cd, vol, &persp));
    return persp;
}

/* The cell path's image is the same bytes for any thread count and a
 * host's executor; forced onto what it does not serve (perspective,
 * shading) it is the ray path itself; and the default picks cells only
 * with enough rays through a cell. */
static void inline_run(void *user, size_t count, void (*task)(void *, size_t), void *task_user)
{
    (void)user;
    for (size_t t = 0; t < count; t++)
        task(task_user, t);
}

void test_cell_render_threads_and_fallbacks(void)
{
    sc_context *ctx = sc_context_create(NULL);
    const int o[3] = {4, 4, 4};
    sc_volume *vol = cells_volume(ctx, 20, o, SC_DOMAIN_VALID, 1, 1, 91);
    sc_camera *cam = test_camera(ctx, vol, 150, 130, NULL, DIR);
    sc_image *ref = NULL, *img = NULL;
    CHECK_OK(sc_image_create(ctx, 150, 130, &ref));
    CHECK_OK(sc_image_create(ctx, 150, 130, &img));
    sc_render_opts ro;
    sc_render_opts_init(&ro);
    ro.threads = 1;
    CHECK_OK(sc__render_path(vol, cam, &ro, ref, SC__RENDER_CELLS));
    size_t bytes = sizeof(double) * 150 * 130;
    for (int t = 2; t <= 4; t++) {
        ro.threads = t;
        CHECK_OK(sc__render_path(vol, cam, &ro, img, SC__RENDER_CELLS));
        CHECK(memcmp(sc_image_tau(ref), sc_image_tau(img), bytes) == 0);
    }
    sc_executor ex = {NULL, inline_run};
    sc_context_set_executor(ctx, &ex);
    CHECK_OK(sc__render_path(vol, cam, &ro, img, SC__RENDER_CELLS));
    CHECK(memcmp(sc_image_tau(ref), sc_image_tau(img), bytes) == 0);
    sc_context_set_executor(ctx, NULL);
    /* the default takes cells here (about 40 rays a cell) with wide
     * vectors, the rays with the generic kernels */
    CHECK_OK(sc_render(vol, cam, NULL, img));
    sc__cellcast_view v;
    CHECK(sc__cellcast_view_make(vol, cam, NULL, &v) && v.rays_per_cell > 2.5);
    int wide = sc__cellcast_wide();
    if (strcmp(sc_cpu_path(), "native") != 0)
        CHECK(wide == (sc__cpu_path() != SC__CPU_GENERIC));
    CHECK(sc__render_path_default(&v, &ro) == (wide ? SC__RENDER_CELLS : SC__RENDER_RAYS));
    if (wide)
        CHECK(memcmp(sc_image_tau(ref), sc_image_tau(img), bytes) == 0);
    /* a small image: under 2.5 rays a cell, the default is the ray path */
    sc_camera *small = test_camera(ctx, vol, 24, 20, NULL, DIR);
    CHECK(sc__cellcast_view_make(vol, small, NULL, &v) && v.rays_per_cell < 2.5);
    CHECK(sc__render_path_default(&v, &ro) == SC__RENDER_RAYS);
    /* extrema and perspective: forced cells are the ray path, bit for bit */
    sc_render_opts so;
    sc_render_opts_init(&so);
    so.extremum = SC_EXTREMUM_MAX;
    sc_image *s1 = NULL, *s2 = NULL;
    CHECK_OK(sc_image_create(ctx, 150, 130, &s1));
    CHECK_OK(sc_image_create(ctx, 150, 130, &s2));
    CHECK_OK(sc__render_path(vol, cam, &so, s1, SC__RENDER_CELLS));
    CHECK_OK(sc__render_path(vol, cam, &so, s2, SC__RENDER_RAYS));
    CHECK(memcmp(sc_image_tau(s1), sc_image_tau(s2), bytes) == 0);
    CHECK(memcmp(sc_image_extremum(s1), sc_image_extremum(s2), bytes) == 0);
    sc_camera *persp = perspective_camera(ctx, vol);
    CHECK(!sc__cellcast_view_make(vol, persp, NULL, &v));
    CHECK_OK(sc__render_path(vol, persp, &ro, s1, SC__RENDER_CELLS));
    CHECK_OK(sc__render_path(vol, persp, &ro, s2, SC__RENDER_RAYS));
    CHECK(memcmp(sc_image_tau(s1), sc_image_tau(s2), bytes) == 0);
    sc_camera_destroy(persp);
    sc_image_destroy(s1);
    sc_image_destroy(s2);
    sc_camera_destroy(small);
    sc_image_destroy(img);
    sc_image_destroy(ref);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

/* Shading in the sweep: the first hit, its normal and its shade are the
 * ray walk's bit for bit (the same segments searched by the same code, in
 * ray order), over orders, domains, both rules, caps on and off, lights,
 * placements, data with zero cells where 0 meets the level, and threads. */
void test_cell_shading_equals_rays(void)
{
    sc_context *ctx = sc_context_create(NULL);
    long hits = 0, pixels = 0;
    for (int oi = 0; oi < NORDERS; oi++)
        for (int kind = 0; kind < 3; kind++)
            for (int variant = 0; variant < 2; variant++) {
                int n = 12;
                sc_domain dom = (oi + variant) % 2 ? SC_DOMAIN_FULL : SC_DOMAIN_VALID;
                sc_volume *vol = cells_volume(ctx, n, ORDERS[oi], dom, kind, (oi + kind) % 2,
                                              110 + 5 * oi + kind);
                sc_camera *cam = test_camera(ctx, vol, 80, 70, variant ? "-z" : NULL, DIR);
                sc_render_opts ro;
                sc_render_opts_init(&ro);
                ro.shading = 1;
                ro.threads = 1 + variant;
                ro.surface.iso = kind == 1 ? (variant ? -5 : 20) : kind == 2 ? 0.0 : 50;
                ro.surface.below = kind == 2 ? 1 : variant; /* sparse: 0 meets "q <= 0" */
                ro.surface.caps = !variant;
                ro.surface.headlight = variant;
                sc_image *a = NULL, *b = NULL;
                CHECK_OK(sc_image_create(ctx, 80, 70, &a));
                CHECK_OK(sc_image_create(ctx, 80, 70, &b));
                CHECK_OK(sc__render_path(vol, cam, &ro, a, SC__RENDER_CELLS));
                CHECK_OK(sc__render_path(vol, cam, &ro, b, SC__RENDER_RAYS));
                size_t np = 80 * 70;
                CHECK(memcmp(sc_image_z(a), sc_image_z(b), np * sizeof(double)) == 0);
                CHECK(memcmp(sc_image_normal(a), sc_image_normal(b), 3 * np * sizeof(double)) == 0);
                CHECK(memcmp(sc_image_shade(a), sc_image_shade(b), np * sizeof(double)) == 0);
                for (size_t x = 0; x < np; x++) {
                    hits += isfinite(sc_image_z(a)[x]);
                    pixels++;
                }
                sc_image_destroy(a);
                sc_image_destroy(b);
                sc_camera_destroy(cam);
                sc_volume_destroy(vol);
            }
    fprintf(stderr, "  %ld of %ld pixels hit, every hit the walk's\n", hits, pixels);
    CHECK(hits > pixels / 10 && hits < pixels);
    sc_context_destroy(ctx);
}

/* The per-cell coefficient bounds (signed, negated, magnitude) against
 * the max over each cell's block by brute force, zeros standing for
 * coefficients past the mesh (the full domain's edge cells), rounded up
 * to float: every order, both domains, uneven extents. */
void test_cell_bounds_brute_force(void)
{
    sc_context *ctx = sc_context_create(NULL);
    unsigned long long s = 41;
    long cells = 0;
    for (int it = 0; it < 24; it++) {
        int n[3], o[3];
        for (int a = 0; a < 3; a++) {
            o[a] = 1 + (int)(4 * test_rand(&s));
            n[a] = o[a] + (int)(7 * test_rand(&s));
        }
        sc_domain dom = it % 2 ? SC_DOMAIN_FULL : SC_DOMAIN_VALID;
        sc_volume *vol = test_volume(ctx, n[0], n[1], n[2], o[0], o[1], o[2], dom, -3, 2, 7 + it);
        if (!vol)
            break;
        for (int kind = 0; kind < 3; kind++) {
            double sign = kind == 1 ? -1.0 : 1.0;
            float *b = sc__cellmax_build(vol, kind == 2, sign);
            CHECK(b != NULL);
            if (!b)
                break;
            size_t x = 0;
            int c[3];
            for (c[0] = vol->cell_lo[0]; c[0] <= vol->cell_hi[0]; c[0]++)
                for (c[1] = vol->cell_lo[1]; c[1] <= vol->cell_hi[1]; c[1]++)
                    for (c[2] = vol->cell_lo[2]; c[2] <= vol->cell_hi[2]; c[2]++, x++) {
                        double m = -INFINITY;
                        int k[3];
                        for (k[0] = 0; k[0] < o[0]; k[0]++)
                            for (k[1] = 0; k[1] < o[1]; k[1]++)
                                for (k[2] = 0; k[2] < o[2]; k[2]++) {
                                    int i[3], in = 1;
                                    for (int a = 0; a < 3; a++) {
                                        i[a] = c[a] - o[a] + 1 + k[a];
                                        in = in && i[a] >= 0 && i[a] < n[a];
                                    }
                                    double v = in ? vol->coeffs[((size_t)i[0] * n[1] + i[1]) *
                                                                    n[2] + i[2]] : 0.0;
                                    v = kind == 2 ? fabs(v) : sign * v;
                                    m = v > m ? v : m;
                                }
                        float f = (float)m;
                        if ((double)f < m)
                            f = nextafterf(f, INFINITY);
                        CHECK(b[x] == f);
                        cells++;
                    }
            sc__free(ctx, b);
        }
        sc_volume_destroy(vol);
    }
    fprintf(stderr, "  %ld cell bounds checked\n", cells);
    CHECK(cells > 1000);
    sc_context_destroy(ctx);
}

/* The coloured render cell by cell is the ray path's, bit for bit (the
 * same segments, in ray order, integrated by the same code from the same
 * state): colour and estimate over orders, domains, data with negative and
 * empty cells, placements, axis and oblique views, an opacity at which
 * rays stop early, a background, a colour volume, and any thread count;
 * forced onto a perspective view, it is the ray path. */
static void color_both_paths(const sc_volume *vol, const sc_camera *cam, const sc_color_opts *o,
                             int w, int h, int *stopped)
{
    size_t np = (size_t)w * h;
    double *ca = malloc(4 * np * sizeof *ca), *cb = malloc(4 * np * sizeof *cb);
    double *ea = malloc(np * sizeof *ea), *eb = malloc(np * sizeof *eb);
    CHECK_OK(sc__render_color_path(vol, cam, o, ca, ea, SC__RENDER_CELLS));
    CHECK_OK(sc__render_color_path(vol, cam, o, cb, eb, SC__RENDER_RAYS));
    CHECK(memcmp(ca, cb, 4 * np * sizeof *ca) == 0);
    CHECK(memcmp(ea, eb, np * sizeof *ea) == 0);
    double lit = 0;
    for (size_t x = 0; x < np; x++) {
        lit += ca[4 * x + 3] > 0.05;
        /* an early stop leaves a tail estimate of T (c_max + |B|) */
        *stopped += ca[4 * x + 3] > 1 - 1e-6;
    }
    CHECK(lit > np / 20.0);
    free(ca);
    free(cb);
    free(ea);
    free(eb);
}

void test_cell_color_equals_rays(void)
{
    sc_context *ctx = sc_context_create(NULL);
    const double tq[4] = {0, 30, 60, 100};
    const double trgb[12] = {0, 0, 0, 0.9, 0.2, 0.1, 0.2, 0.8, 0.3, 1, 1, 1};
    sc_transfer tf = {4, tq, trgb, 1.0};
    int stopped = 0, cases = 0;
    for (int oi = 0; oi < 2; oi++)
        for (int kind = 0; kind < 3; kind++)
            for (int ax = 0; ax < 4; ax++) {
                int n = 14, dom = (oi + ax) % 2, sheared = (kind + ax) % 2;
                sc_volume *vol = cells_volume(ctx, n, ORDERS[oi],
                                              dom ? SC_DOMAIN_FULL : SC_DOMAIN_VALID, kind,
                                              sheared, 300 + 7 * oi + 3 * kind + ax);
                sc_camera *cam = test_camera(ctx, vol, 90, 70, AXES[ax], DIR);
                sc_color_opts o;
                sc_color_opts_init(&o);
                o.transfer = &tf;
                o.tol = ax == 1 ? 1e-9 : 1e-6;
                o.sigma = kind == 2 ? 0.5 : 0.004; /* dense sparse blobs stop rays */
                o.background[0] = 0.1, o.background[2] = -0.2;
                o.threads = 1 + (ax % 2);
                color_both_paths(vol, cam, &o, 90, 70, &stopped);
                cases++;
                if (oi == 0 && kind == 0 && (ax == 0 || ax == 3)) { /* a colour volume */
                    sc_volume *ch[3];
                    for (int c = 0; c < 3; c++)
                        ch[c] = cells_volume(ctx, n, ORDERS[oi],
                                             dom ? SC_DOMAIN_FULL : SC_DOMAIN_VALID, c == 1,
                                             sheared, 400 + c);
                    o.transfer = NULL;
                    for (int c = 0; c < 3; c++)
                        o.color[c] = ch[c];
                    o.sigma = 0.01;
                    color_both_paths(vol, cam, &o, 90, 70, &stopped);
                    for (int c = 0; c < 3; c++)
                        sc_volume_destroy(ch[c]);
                }
                sc_camera_destroy(cam);
                sc_volume_destroy(vol);
            }
    fprintf(stderr, "  colour cells vs rays: %d views bit for bit, %d pixels stopped early\n",
            cases, stopped);
    CHECK(stopped > 1000);
    /* any thread count: the same bytes */
    const int o3[3] = {4, 4, 4};
    sc_volume *vol = cells_volume(ctx, 20, o3, SC_DOMAIN_VALID, 0, 1, 91);
    sc_camera *cam = test_camera(ctx, vol, 150, 130, NULL, DIR);
    size_t np = 150 * 130;
    double *ref = malloc(4 * np * sizeof *ref), *got = malloc(4 * np * sizeof *got);
    sc_color_opts o;
    sc_color_opts_init(&o);
    o.transfer = &tf;
    o.sigma = 0.002;
    o.threads = 1;
    CHECK_OK(sc__render_color_path(vol, cam, &o, ref, NULL, SC__RENDER_CELLS));
    for (int t = 2; t <= 3; t++) {
        o.threads = t;
        CHECK_OK(sc_render_color(vol, cam, &o, got, NULL));
        CHECK(memcmp(ref, got, 4 * np * sizeof *ref) == 0);
    }
    /* the default: cells with enough rays through a cell, else rays */
    sc__cellcast_view v;
    CHECK(sc__cellcast_view_make(vol, cam, NULL, &v) && v.rays_per_cell > 10);
    CHECK(sc__color_path_default(&v) == SC__RENDER_CELLS);
    sc_camera *small = test_camera(ctx, vol, 24, 20, NULL, DIR);
    CHECK(sc__cellcast_view_make(vol, small, NULL, &v) && v.rays_per_cell < 1);
    CHECK(sc__color_path_default(&v) == SC__RENDER_RAYS);
    CHECK(sc__color_path_default(NULL) == SC__RENDER_RAYS);
    sc_camera_destroy(small);
    /* perspective: forced cells are the rays */
    sc_camera *persp = perspective_camera(ctx, vol);
    CHECK_OK(sc__render_color_path(vol, persp, &o, ref, NULL, SC__RENDER_CELLS));
    CHECK_OK(sc__render_color_path(vol, persp, &o, got, NULL, SC__RENDER_RAYS));
    CHECK(memcmp(ref, got, 4 * np * sizeof *ref) == 0);
    sc_camera_destroy(persp);
    free(ref);
    free(got);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}
