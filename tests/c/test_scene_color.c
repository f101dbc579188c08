/* test_scene_color.c -- scenes in colour: two touching slabs of constant
 * density and colour against the closed form of light crossing one then
 * the other (and the mirrored view, which must differ); a volume split
 * into two patches at a knot against the whole volume's render; a
 * one-patch scene bit for bit against sc_render_color; threads and ray
 * set-ups; overlapping slabs (q adds where they overlap) against their
 * closed form, axis-aligned and turned; two random patches on one mesh
 * against the volume of their sum; colour volumes refused. */
#include "splinecast_scene.h"
#include "test_util.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A patch of constant coefficients v (6^3, cubic: the valid domain is
 * [3, 6]^3, q = v there) placed with its domain at world x in [x0, x0 + 3],
 * y, z in [0, 3]. */
static void add_slab(sc_scene *s, double v, double x0)
{
    double P[6 * 6 * 6];
    for (int i = 0; i < 6 * 6 * 6; i++)
        P[i] = v;
    sc_volume_desc d;
    sc_volume_desc_init(&d);
    d.dims[0] = d.dims[1] = d.dims[2] = 6;
    d.coeffs = P;
    double pl[12] = {1, 0, 0, x0 - 3, 0, 1, 0, -3, 0, 0, 1, -3};
    memcpy(d.placement, pl, sizeof pl);
    CHECK_OK(sc_scene_add_patch(s, &d, NULL));
}

/* A 24 x 20 view of s along +x (side 0) or -x (side 1). */
static sc_camera *along_x(const sc_scene *s, int side)
{
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 24, 20);
    cd.dir[0] = side ? -1 : 1, cd.dir[1] = 0, cd.dir[2] = 0;
    sc_camera *cam = NULL;
    CHECK_OK(sc_scene_camera(s, &cd, &cam));
    return cam;
}

/* The closed forms' options: the map red (q = 0) to blue (q = 10),
 * tolerance 1e-10, a background of (0.25, 0.5, 0.125). */
static const double red_blue_q[2] = {0, 10}, red_blue_rgb[6] = {1, 0, 0, 0, 0, 1};
static const sc_transfer red_blue = {2, red_blue_q, red_blue_rgb, 1.0};

static sc_color_opts red_to_blue(double sigma)
{
    sc_color_opts o;
    sc_color_opts_init(&o);
    o.transfer = &red_blue;
    o.sigma = sigma;
    o.tol = 1e-10;
    o.background[0] = 0.25, o.background[1] = 0.5, o.background[2] = 0.125;
    return o;
}

/* Light through slab a (q = 2, red end of the map) then b (q = 8, blue
 * end), each 3 long: I = c_a (1 - E_a) + E_a c_b (1 - E_b) + B E_a E_b,
 * E = exp(-sigma q 3); seen from the other side, b first. */
void test_scene_color_closed_form(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_scene *s = NULL;
    CHECK_OK(sc_scene_create(ctx, &s));
    add_slab(s, 2, 0);
    add_slab(s, 8, 3);
    const double sigma = 0.1;
    sc_color_opts o = red_to_blue(sigma);
    const double ca[3] = {0.8, 0, 0.2}, cb[3] = {0.2, 0, 0.8}; /* the map at 2 and 8 */
    const double Ea = exp(-sigma * 2 * 3), Eb = exp(-sigma * 8 * 3);
    int inside = 0, outside = 0;
    for (int side = 0; side < 2; side++) {
        sc_camera *cam = along_x(s, side);
        double rgba[24 * 20 * 4], err[24 * 20];
        CHECK_OK(sc_scene_render_color(s, cam, &o, SC_RAY_SETUP_PLAIN, rgba, err));
        const double *c1 = side ? cb : ca, *c2 = side ? ca : cb;
        const double E1 = side ? Eb : Ea, E2 = side ? Ea : Eb;
        for (int row = 0; row < 20; row++)
            for (int col = 0; col < 24; col++) {
                double org[3], dir[3], smin;
                sc_camera_pixel_ray(cam, col, row, org, dir, &smin);
                const double *px = rgba + 4 * (row * 24 + col);
                double y = org[1], z = org[2];
                if (y > 0.01 && y < 2.99 && z > 0.01 && z < 2.99) {
                    inside++;
                    for (int c = 0; c < 3; c++) {
                        double want = c1[c] * (1 - E1) + E1 * c2[c] * (1 - E2) +
                                      o.background[c] * E1 * E2;
                        CHECK_CLOSE(px[c], want, 0, 1e-12);
                    }
                    CHECK_CLOSE(px[3], 1 - E1 * E2, 0, 1e-13);
                } else if (y < -0.01 || y > 3.01 || z < -0.01 || z > 3.01) {
                    outside++; /* the background alone */
                    for (int c = 0; c < 3; c++)
                        CHECK(px[c] == o.background[c]);
                    CHECK(px[3] == 0 && err[row * 24 + col] == 0);
                }
            }
        sc_camera_destroy(cam);
    }
    CHECK(inside > 100 && outside > 0);
    /* the order matters: red in front is redder than blue in front */
    CHECK(ca[0] * (1 - Ea) + Ea * cb[0] * (1 - Eb) > cb[0] * (1 - Eb) + Eb * ca[0] * (1 - Ea));
    sc_scene_destroy(s);
    sc_context_destroy(ctx);
}

/* One random volume, whole and as two patches split at the knot x = 7
 * (the second with its own coefficients from i = 4, placed 4 along): the
 * same q everywhere, so the same colours within the estimates. */
void test_scene_color_split_volume(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *whole = test_volume(ctx, 12, 9, 8, 4, 4, 4, SC_DOMAIN_VALID, -20, 100, 11);
    sc_volume_desc d;
    sc_volume_get_desc(whole, &d);
    sc_scene *s = NULL;
    CHECK_OK(sc_scene_create(ctx, &s));
    const int m = 7, n0 = 12, n12 = 9 * 8;
    double *P = malloc(sizeof *P * (size_t)n0 * n12);
    sc_volume_desc part = d;
    part.coeffs = P;
    part.dims[0] = m; /* i in [0, 7): domain x in [3, 7] */
    memcpy(P, d.coeffs, sizeof *P * (size_t)m * n12);
    CHECK_OK(sc_scene_add_patch(s, &part, NULL));
    part.dims[0] = n0 - (m - 3); /* i in [4, 12): local [3, 8], placed at [7, 12] */
    memcpy(P, d.coeffs + (size_t)(m - 3) * n12, sizeof *P * (size_t)part.dims[0] * n12);
    part.placement[3] += m - 3;
    CHECK_OK(sc_scene_add_patch(s, &part, NULL));
    free(P);
    double vq[32], vrgb[96];
    int32_t nt = sc_colormap("viridis", 0, 100, vq, vrgb, 32);
    CHECK(nt > 2);
    sc_transfer tf = {nt, vq, vrgb, 1.0};
    sc_color_opts o;
    sc_color_opts_init(&o);
    o.transfer = &tf;
    o.sigma = 0.02;
    o.tol = 1e-8;
    o.background[2] = 0.5;
    const int W = 36, H = 30;
    for (int view = 0; view < 2; view++) {
        sc_camera_desc cd;
        sc_camera_desc_init(&cd, W, H);
        cd.dir[0] = view ? -1 : 1, cd.dir[1] = view ? 0.3 : 2, cd.dir[2] = view ? 0.2 : 3;
        cd.projection = view ? SC_PERSPECTIVE : SC_ORTHOGRAPHIC;
        sc_camera *cam = NULL;
        CHECK_OK(sc_camera_create(ctx, &cd, whole, &cam));
        double *a = malloc(sizeof *a * 4 * W * H), *b = malloc(sizeof *b * 4 * W * H);
        double *ea = malloc(sizeof *ea * W * H), *eb = malloc(sizeof *eb * W * H);
        CHECK_OK(sc_render_color(whole, cam, &o, a, ea));
        CHECK_OK(sc_scene_render_color(s, cam, &o, SC_RAY_SETUP_AUTO, b, eb));
        double worst = 0, lit = 0;
        for (int p = 0; p < W * H; p++)
            for (int c = 0; c < 4; c++) {
                double diff = fabs(a[4 * p + c] - b[4 * p + c]);
                double allow = (c < 3 ? ea[p] + eb[p] : 0) + 1e-12;
                CHECK(diff <= allow);
                worst = diff > worst ? diff : worst;
                lit = a[4 * p + 3] > lit ? a[4 * p + 3] : lit;
            }
        CHECK(lit > 0.2); /* the view sees the volume */
        /* the same bits for any thread count and either ray set-up */
        o.threads = 1;
        CHECK_OK(sc_scene_render_color(s, cam, &o, SC_RAY_SETUP_PLAIN, a, ea));
        o.threads = 2;
        CHECK(memcmp(a, b, sizeof *a * 4 * W * H) == 0 && memcmp(ea, eb, sizeof *ea * W * H) == 0);
        if (sc_scene_have_embree()) {
            CHECK_OK(sc_scene_render_color(s, cam, &o, SC_RAY_SETUP_EMBREE, a, ea));
            CHECK(memcmp(a, b, sizeof *a * 4 * W * H) == 0);
        }
        o.threads = 0;
        free(a), free(b), free(ea), free(eb);
        sc_camera_destroy(cam);
    }
    sc_scene_destroy(s);
    sc_volume_destroy(whole);
    sc_context_destroy(ctx);
}

/* A scene of one patch is that volume: its colour render's bits, on
 * either path of sc_render_color. */
void test_scene_color_one_patch(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *v = test_volume(ctx, 10, 11, 9, 4, 4, 3, SC_DOMAIN_VALID, -10, 100, 12);
    sc_volume_desc d;
    sc_volume_get_desc(v, &d);
    const double c = cos(0.4), sn = sin(0.4);
    double pl[12] = {1.5 * c, -2 * sn, 0, 3, 1.5 * sn, 2 * c, 0, 2, 0, 0, 1, 4};
    memcpy(d.placement, pl, sizeof pl);
    sc_volume *placed = NULL;
    CHECK_OK(sc_volume_create(ctx, &d, &placed));
    sc_scene *s = NULL;
    CHECK_OK(sc_scene_create(ctx, &s));
    CHECK_OK(sc_scene_add_patch(s, &d, NULL));
    double tq[8], trgb[24];
    int32_t nt = sc_colormap("ct", 0, 100, tq, trgb, 8);
    sc_transfer tf = {nt, tq, trgb, 1.0};
    sc_color_opts o;
    sc_color_opts_init(&o);
    o.transfer = &tf;
    o.sigma = 0.03;
    sc_camera *cam = test_oblique_camera(ctx, placed, 32, 28);
    double a[32 * 28 * 4], b[32 * 28 * 4], ea[32 * 28], eb[32 * 28];
    CHECK_OK(sc_render_color(placed, cam, &o, a, ea));
    CHECK_OK(sc_scene_render_color(s, cam, &o, SC_RAY_SETUP_PLAIN, b, eb));
    CHECK(memcmp(a, b, sizeof a) == 0 && memcmp(ea, eb, sizeof ea) == 0);
    sc_camera_destroy(cam);
    sc_scene_destroy(s);
    sc_volume_destroy(placed);
    sc_volume_destroy(v);
    sc_context_destroy(ctx);
}

static int cancel_at(void *user, double f)
{
    int *calls = user; /* calls[0]: made; calls[1]: the one that cancels */
    (void)f;
    return ++calls[0] != calls[1];
}

static int said(sc_context *ctx, const char *what)
{
    const char *msg = NULL;
    sc_context_error(ctx, &msg);
    if (msg && strstr(msg, what))
        return 1;
    fprintf(stderr, "  expected '%s' in '%s'\n", what, msg ? msg : "(none)");
    return 0;
}

/* Slabs touching along a face, overlapping, touching along an edge, and
 * overlapping by a sliver all render; what a coloured scene refuses, with
 * its reason: colour volumes, no map; and its progress, which cancels. */
void test_scene_color_refusals(void)
{
    sc_context *ctx = sc_context_create(NULL);
    const double tq[2] = {0, 10}, trgb[6] = {1, 0, 0, 0, 0, 1};
    sc_transfer tf = {2, tq, trgb, 1.0};
    sc_color_opts o;
    sc_color_opts_init(&o);
    o.transfer = &tf;
    double rgba[8 * 8 * 4];
    static const double at[][2] = {{3, 0}, {2.5, 0}, {3, 3}, {2.999, 0}};
    for (int k = 0; k < 4; k++) { /* touching a face, overlapping, an edge, a sliver */
        sc_scene *s = NULL;
        CHECK_OK(sc_scene_create(ctx, &s));
        add_slab(s, 2, 0);
        double P[6 * 6 * 6];
        for (int i = 0; i < 6 * 6 * 6; i++)
            P[i] = 8;
        sc_volume_desc d;
        sc_volume_desc_init(&d);
        d.dims[0] = d.dims[1] = d.dims[2] = 6;
        d.coeffs = P;
        double pl[12] = {1, 0, 0, at[k][0] - 3, 0, 1, 0, at[k][1] - 3, 0, 0, 1, -3};
        memcpy(d.placement, pl, sizeof pl);
        CHECK_OK(sc_scene_add_patch(s, &d, NULL));
        sc_camera_desc cd;
        sc_camera_desc_init(&cd, 8, 8);
        sc_camera *cam = NULL;
        CHECK_OK(sc_scene_camera(s, &cd, &cam));
        CHECK_OK(sc_scene_render_color(s, cam, &o, SC_RAY_SETUP_PLAIN, rgba, NULL));
        if (k == 0) {
            /* progress through the pool: reported, and a 0 cancels */
            int calls[2] = {0, -1};
            sc_color_opts watched = o;
            watched.progress = cancel_at;
            watched.progress_user = calls;
            CHECK_OK(sc_scene_render_color(s, cam, &watched, SC_RAY_SETUP_PLAIN, rgba, NULL));
            CHECK(calls[0] >= 1);
            calls[0] = 0, calls[1] = 1;
            CHECK(sc_scene_render_color(s, cam, &watched, SC_RAY_SETUP_PLAIN, rgba, NULL) ==
                  SC_CANCELLED && said(ctx, "cancel"));
            sc_color_opts none = o;
            none.transfer = NULL;
            CHECK(sc_scene_render_color(s, cam, &none, SC_RAY_SETUP_PLAIN, rgba, NULL) ==
                  SC_INVALID_ARGUMENT && said(ctx, "patch 0 has no colour volume"));
            sc_color_opts vol = none;
            vol.color[0] = vol.color[1] = vol.color[2] = sc_scene_patch(s, 0);
            CHECK(sc_scene_render_color(s, cam, &vol, SC_RAY_SETUP_PLAIN, rgba, NULL) ==
                  SC_UNSUPPORTED && said(ctx, "one volume's mesh"));
            CHECK(sc_scene_render_color(s, cam, &o, SC_RAY_SETUP_PLAIN, NULL, NULL) ==
                  SC_INVALID_ARGUMENT && said(ctx, "NULL"));
        }
        sc_camera_destroy(cam);
        sc_scene_destroy(s);
    }
    sc_context_destroy(ctx);
}

/* sigma q L's transmittance */
static double trans(double sigma, double q, double len)
{
    return exp(-sigma * q * len);
}

/* Light through zones of constant q (q[z] over len[z], in order) and the
 * background, for the map red (q = 0) to blue (q = 10): channel c. */
static double zones(const double *q, const double *len, int n, double sigma, const double B[3],
                    int c)
{
    double I = 0, T = 1;
    for (int z = 0; z < n; z++) {
        double col[3] = {1 - q[z] / 10, 0, q[z] / 10}, E = trans(sigma, q[z], len[z]);
        I += T * col[c] * (1 - E);
        T *= E;
    }
    return I + T * B[c];
}

/* Slab a (q = 2, x in [0, 3]) and b (q = 8, x in [1.5, 4.5]) overlap on
 * [1.5, 3], where q = 10: three zones along x, against their closed form
 * from both sides (integrated one after the other, as touching patches
 * are, the light would differ).  Then two slabs of q = 4 turned 45 degrees
 * about z, 2.9 apart along their own x (an overlap of 0.1 with q = 8)
 * and 3 apart (touching), seen along that axis. */
void test_scene_color_overlap_closed_form(void)
{
    sc_context *ctx = sc_context_create(NULL);
    const double sigma = 0.1;
    sc_color_opts o = red_to_blue(sigma);
    sc_scene *s = NULL;
    CHECK_OK(sc_scene_create(ctx, &s));
    add_slab(s, 2, 0);
    add_slab(s, 8, 1.5);
    int inside = 0;
    for (int side = 0; side < 2; side++) {
        sc_camera *cam = along_x(s, side);
        double rgba[24 * 20 * 4], err[24 * 20];
        CHECK_OK(sc_scene_render_color(s, cam, &o, SC_RAY_SETUP_PLAIN, rgba, err));
        const double qa[3] = {2, 10, 8}, qb[3] = {8, 10, 2}, len[3] = {1.5, 1.5, 1.5};
        for (int row = 0; row < 20; row++)
            for (int col = 0; col < 24; col++) {
                double org[3], dir[3], smin;
                sc_camera_pixel_ray(cam, col, row, org, dir, &smin);
                double y = org[1], z = org[2];
                if (!(y > 0.01 && y < 2.99 && z > 0.01 && z < 2.99))
                    continue;
                inside++;
                const double *px = rgba + 4 * (row * 24 + col);
                for (int c = 0; c < 3; c++)
                    CHECK_CLOSE(px[c], zones(side ? qb : qa, len, 3, sigma, o.background, c), 0,
                                1e-12);
                CHECK_CLOSE(px[3], 1 - trans(sigma, 2 + 10 + 8, 1.5), 0, 1e-13);
                CHECK(err[row * 24 + col] < 1e-9);
            }
        sc_camera_destroy(cam);
    }
    CHECK(inside > 100);
    sc_scene_destroy(s);
    /* turned: world = R (x - 3 + p step, y - 3) in x and y, z - 3 */
    const double c = sqrt(0.5);
    for (int k = 0; k < 2; k++) {
        CHECK_OK(sc_scene_create(ctx, &s));
        const double step = k ? 2.9 : 3.0;
        double P[6 * 6 * 6];
        for (int i = 0; i < 6 * 6 * 6; i++)
            P[i] = 4;
        for (int p = 0; p < 2; p++) {
            sc_volume_desc d;
            sc_volume_desc_init(&d);
            d.dims[0] = d.dims[1] = d.dims[2] = 6;
            d.coeffs = P;
            double x0 = p * step - 3, y0 = -3;
            double pl[12] = {c, -c, 0, c * x0 - c * y0, c, c, 0, c * x0 + c * y0, 0, 0, 1, -3};
            memcpy(d.placement, pl, sizeof pl);
            CHECK_OK(sc_scene_add_patch(s, &d, NULL));
        }
        sc_camera_desc cd;
        sc_camera_desc_init(&cd, 16, 16);
        cd.dir[0] = c, cd.dir[1] = c, cd.dir[2] = 0; /* along u */
        sc_camera *cam = NULL;
        CHECK_OK(sc_scene_camera(s, &cd, &cam));
        double rgba[16 * 16 * 4];
        CHECK_OK(sc_scene_render_color(s, cam, &o, SC_RAY_SETUP_PLAIN, rgba, NULL));
        const double q3[3] = {4, 8, 4}, l3[3] = {2.9, 0.1, 2.9}, q2[2] = {4, 4}, l2[2] = {3, 3};
        int seen = 0;
        for (int row = 0; row < 16; row++)
            for (int col = 0; col < 16; col++) {
                double org[3], dir[3], smin;
                sc_camera_pixel_ray(cam, col, row, org, dir, &smin);
                double v = c * (org[1] - org[0]), w = org[2]; /* the patches' y - 3, z - 3 */
                if (!(v > 0.01 && v < 2.99 && w > 0.01 && w < 2.99))
                    continue;
                seen++;
                for (int ch = 0; ch < 3; ch++)
                    CHECK_CLOSE(rgba[4 * (row * 16 + col) + ch],
                                k ? zones(q3, l3, 3, sigma, o.background, ch)
                                  : zones(q2, l2, 2, sigma, o.background, ch),
                                0, 1e-12);
            }
        CHECK(seen > 20);
        sc_camera_destroy(cam);
        sc_scene_destroy(s);
    }
    sc_context_destroy(ctx);
}

/* Two random patches on one mesh and placement: their q adds everywhere,
 * so the scene is the volume of the summed coefficients, within the two
 * estimates (the same knots: the sum's pieces are the volume's
 * segments). */
void test_scene_color_overlap_sum(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *a = test_volume(ctx, 10, 9, 8, 4, 4, 4, SC_DOMAIN_VALID, -30, 60, 41);
    sc_volume *b = test_volume(ctx, 10, 9, 8, 4, 4, 4, SC_DOMAIN_VALID, -70, 30, 42); /* (q < 0 in places) */
    sc_volume_desc da, db;
    sc_volume_get_desc(a, &da);
    sc_volume_get_desc(b, &db);
    const size_t n = 10 * 9 * 8;
    double *P = malloc(sizeof *P * n);
    for (size_t i = 0; i < n; i++)
        P[i] = da.coeffs[i] + db.coeffs[i];
    sc_volume_desc ds = da;
    ds.coeffs = P;
    sc_volume *sum = NULL;
    CHECK_OK(sc_volume_create(ctx, &ds, &sum));
    sc_scene *s = NULL;
    CHECK_OK(sc_scene_create(ctx, &s));
    CHECK_OK(sc_scene_add_patch(s, &da, NULL));
    CHECK_OK(sc_scene_add_patch(s, &db, NULL));
    double vq[32], vrgb[96];
    int32_t nt = sc_colormap("viridis", 10, 100, vq, vrgb, 32); /* (q = 0 no kink) */
    sc_transfer tf = {nt, vq, vrgb, 1.0};
    sc_color_opts o;
    sc_color_opts_init(&o);
    o.transfer = &tf;
    o.sigma = 0.03;
    o.tol = 1e-9;
    enum { W = 30, H = 26 };
    static double ra[W * H * 4], rb[W * H * 4], ea[W * H], eb[W * H];
    sc_camera *cam = test_oblique_camera(ctx, sum, W, H);
    CHECK_OK(sc_render_color(sum, cam, &o, ra, ea));
    CHECK_OK(sc_scene_render_color(s, cam, &o, SC_RAY_SETUP_PLAIN, rb, eb));
    double lit = 0;
    for (int p = 0; p < W * H; p++) {
        for (int c = 0; c < 3; c++)
            CHECK(fabs(ra[4 * p + c] - rb[4 * p + c]) <= ea[p] + eb[p] + 1e-12);
        CHECK(fabs(ra[4 * p + 3] - rb[4 * p + 3]) <= 1e-12);
        lit = ra[4 * p + 3] > lit ? ra[4 * p + 3] : lit;
    }
    CHECK(lit > 0.2);
    sc_camera_destroy(cam);
    free(P);
    sc_scene_destroy(s);
    sc_volume_destroy(sum);
    sc_volume_destroy(b);
    sc_volume_destroy(a);
    sc_context_destroy(ctx);
}

/* Patch p of s coloured a constant (r, g, b). */
static void paint(sc_scene *s, int p, double r, double g, double b)
{
    size_t n = 6 * 6 * 6;
    double *c = malloc(sizeof *c * 3 * n);
    for (size_t i = 0; i < n; i++)
        c[i] = r, c[n + i] = g, c[2 * n + i] = b;
    const double *rgb[3] = {c, c + n, c + 2 * n};
    CHECK_OK(sc_scene_set_patch_color(s, p, rgb));
    free(c);
}

/* Colour volumes, one a patch, without a transfer function: two touching
 * slabs of constant colour against the closed form from both sides; a dim
 * dense slab before a bright one (the early stop must count what the
 * farther patch can emit, not the nearer one's colours); a one-patch
 * scene bit for bit against sc_render_color with that colour volume; and
 * what is refused: a patch without colour, overlapping patches. */
void test_scene_color_patch_colors(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_scene *s = NULL;
    CHECK_OK(sc_scene_create(ctx, &s));
    add_slab(s, 2, 0);
    add_slab(s, 8, 3);
    const double ca[3] = {0.9, 0.3, 0.1}, cb[3] = {0.1, 0.5, 0.8}, sigma = 0.1;
    paint(s, 0, ca[0], ca[1], ca[2]);
    paint(s, 1, cb[0], cb[1], cb[2]);
    CHECK(sc_scene_patch_has_color(s, 1) && !sc_scene_patch_has_color(s, 2));
    sc_color_opts o = red_to_blue(sigma);
    o.transfer = NULL;
    const double Ea = exp(-sigma * 2 * 3), Eb = exp(-sigma * 8 * 3);
    double rgba[24 * 20 * 4], err[24 * 20];
    for (int side = 0; side < 2; side++) {
        sc_camera *cam = along_x(s, side);
        CHECK_OK(sc_scene_render_color(s, cam, &o, SC_RAY_SETUP_PLAIN, rgba, err));
        const double *c1 = side ? cb : ca, *c2 = side ? ca : cb;
        const double E1 = side ? Eb : Ea, E2 = side ? Ea : Eb;
        const double *px = rgba + 4 * (10 * 24 + 12); /* the centre: through both */
        for (int c = 0; c < 3; c++)
            CHECK_CLOSE(px[c], c1[c] * (1 - E1) + E1 * c2[c] * (1 - E2) +
                                   o.background[c] * E1 * E2, 0, 1e-12);
        CHECK_CLOSE(px[3], 1 - E1 * E2, 0, 1e-13);
        sc_camera_destroy(cam);
    }
    /* dim and dense, then bright: exp(-sigma 2 3) = 1e-4 */
    paint(s, 0, 0.01, 0.01, 0.01);
    paint(s, 1, 1e4, 1e4, 1e4);
    o.sigma = log(1e4) / 6;
    o.tol = 0.1;
    o.background[0] = o.background[1] = o.background[2] = 0;
    sc_camera *cam = along_x(s, 0);
    CHECK_OK(sc_scene_render_color(s, cam, &o, SC_RAY_SETUP_PLAIN, rgba, err));
    double want = 0.01 * (1 - 1e-4) + 1e-4 * 1e4 * (1 - exp(-o.sigma * 8 * 3));
    CHECK_CLOSE(rgba[4 * (10 * 24 + 12)], want, 1e-3, 0);
    /* a patch without colour; overlapping patches */
    add_slab(s, 4, 1.5);
    CHECK(sc_scene_render_color(s, cam, &o, SC_RAY_SETUP_PLAIN, rgba, err) ==
          SC_INVALID_ARGUMENT && said(ctx, "patch 2 has no colour volume"));
    paint(s, 2, 1, 1, 1);
    CHECK(sc_scene_render_color(s, cam, &o, SC_RAY_SETUP_PLAIN, rgba, err) == SC_UNSUPPORTED &&
          said(ctx, "overlap"));
    CHECK(sc_scene_set_patch_color(s, 3, NULL) == SC_RANGE && said(ctx, "patch 3 of 3"));
    CHECK_OK(sc_scene_set_patch_color(s, 2, NULL));
    CHECK(!sc_scene_patch_has_color(s, 2));
    /* a transfer function still serves (the colour volumes set aside) */
    o = red_to_blue(0.1);
    CHECK_OK(sc_scene_render_color(s, cam, &o, SC_RAY_SETUP_PLAIN, rgba, err));
    /* a scene session without a transfer function takes the patches'
     * colour volumes (tests/c/test_scene_session_color.c): patch 2 has
     * none now */
    sc_session_opts so;
    sc_session_opts_init(&so);
    sc_scene_session *ss = NULL;
    CHECK_OK(sc_scene_session_create_storeless(ctx, s, cam, &so, &ss));
    sc_color_opts cv = o;
    cv.transfer = NULL;
    CHECK(sc_scene_session_set_color(ss, &cv) == SC_INVALID_ARGUMENT &&
          said(ctx, "patch 2 has no colour volume"));
    sc_scene_session_destroy(ss);
    sc_camera_destroy(cam);
    sc_scene_destroy(s);
    /* one patch: the volume's render with its colour volume, bit for bit */
    sc_volume *v = test_volume(ctx, 9, 10, 8, 4, 4, 4, SC_DOMAIN_VALID, -10, 90, 51);
    sc_volume *ch[3];
    const double *planes[3];
    sc_volume_desc d;
    sc_volume_get_desc(v, &d);
    for (int c = 0; c < 3; c++) {
        ch[c] = test_volume(ctx, 9, 10, 8, 4, 4, 4, SC_DOMAIN_VALID, 0, 1, 52 + c);
        sc_volume_desc dc;
        sc_volume_get_desc(ch[c], &dc);
        planes[c] = dc.coeffs;
    }
    CHECK_OK(sc_scene_create(ctx, &s));
    CHECK_OK(sc_scene_add_patch(s, &d, NULL));
    CHECK_OK(sc_scene_set_patch_color(s, 0, planes));
    cam = test_oblique_camera(ctx, v, 24, 20);
    sc_color_opts vo;
    sc_color_opts_init(&vo);
    vo.sigma = 0.03;
    memcpy(vo.color, ch, sizeof ch);
    static double a[24 * 20 * 4], b[24 * 20 * 4], ea[24 * 20], eb[24 * 20];
    CHECK_OK(sc_render_color(v, cam, &vo, a, ea));
    vo.color[0] = vo.color[1] = vo.color[2] = NULL;
    CHECK_OK(sc_scene_render_color(s, cam, &vo, SC_RAY_SETUP_PLAIN, b, eb));
    CHECK(memcmp(a, b, sizeof a) == 0 && memcmp(ea, eb, sizeof ea) == 0);
    double lit = 0;
    for (int p = 0; p < 24 * 20; p++)
        lit = a[4 * p + 3] > lit ? a[4 * p + 3] : lit;
    CHECK(lit > 0.2);
    sc_camera_destroy(cam);
    sc_scene_destroy(s);
    for (int c = 0; c < 3; c++)
        sc_volume_destroy(ch[c]);
    sc_volume_destroy(v);
    sc_context_destroy(ctx);
}
