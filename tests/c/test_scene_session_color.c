/* test_scene_session_color.c -- coloured scene sessions: after brushes
 * that reach one patch or both, edits of one coefficient and batches over
 * both patches, the session's colour equals sc_scene_render_color of a
 * scene made from its current coefficients, bit for bit (its touched rays
 * are integrated whole); the image does change; what is refused leaves
 * the colour the session had; rays that stop in the nearer patch; patches
 * that overlap. */
#include "splinecast_scene.h"
#include "test_util.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define W 40
#define H 36

/* Two random 9 x 8 x 8 cubic patches whose valid domains ([3, 9] x [3,
 * 8]^2 locally) touch along x: the second placed 6 further, and mostly
 * negative (q < 0 in all of its cells: nothing to integrate until a
 * brush lifts them).  shift moves it back by that much more (an overlap
 * when > 0). */
static sc_scene *two_patches(sc_context *ctx, double shift)
{
    sc_scene *s = NULL;
    CHECK_OK(sc_scene_create(ctx, &s));
    for (int p = 0; p < 2; p++) {
        sc_volume *v = test_volume(ctx, 9, 8, 8, 4, 4, 4, SC_DOMAIN_VALID, p ? -60 : -10, p ? -1 : 60,
                                   31 + p);
        sc_volume_desc d;
        sc_volume_get_desc(v, &d);
        d.placement[3] += p * (6 - shift);
        CHECK_OK(sc_scene_add_patch(s, &d, NULL));
        sc_volume_destroy(v);
    }
    return s;
}

/* The session's colour against a render of its coefficients now, the
 * patches of the reference given the colour volumes rgb (3 a patch; NULL:
 * none), as the session's scene had them when it was created. */
static void check_colored(sc_context *ctx, const sc_scene_session *ss, const sc_scene *shape,
                          const sc_camera *cam, const sc_color_opts *o,
                          const double *const *rgb, double *got);

/* n brushes (x, y, z, radius, amount), brush sub the one that subtracts,
 * each checked against the render (check_colored) after it. */
static void brushes_checked(sc_context *ctx, sc_scene_session *ss, const sc_scene *shape,
                            const sc_camera *cam, const sc_color_opts *o,
                            const double *const *rgb, const double (*at)[5], int n, int sub,
                            double *got)
{
    for (int b = 0; b < n; b++) {
        sc_brush br = {b == sub ? SC_BRUSH_SUB : SC_BRUSH_ADD, {at[b][0], at[b][1], at[b][2]},
                       at[b][3], at[b][4]};
        CHECK_OK(sc_scene_session_brush(ss, &br, NULL));
        check_colored(ctx, ss, shape, cam, o, rgb, got);
    }
}

/* How many of two coloured images' W x H x 4 values differ. */
static size_t values_changed(const double *a, const double *b)
{
    size_t n = 0;
    for (size_t i = 0; i < W * H * 4; i++)
        n += a[i] != b[i];
    return n;
}

/* A W x H view of s along (1, 2, 3) (its description in cd). */
static sc_camera *view_of(const sc_scene *s, sc_camera_desc *cd)
{
    sc_camera_desc_init(cd, W, H);
    cd->dir[0] = 1, cd->dir[1] = 2, cd->dir[2] = 3;
    sc_camera *cam = NULL;
    CHECK_OK(sc_scene_camera(s, cd, &cam));
    return cam;
}

static sc_session_opts two_threads(void)
{
    sc_session_opts so;
    sc_session_opts_init(&so);
    so.threads = 2;
    return so;
}

/* The session's colour against a render of its coefficients now. */
static void check_against_render(sc_context *ctx, const sc_scene_session *ss,
                                 const sc_scene *shape, const sc_camera *cam,
                                 const sc_color_opts *o, double *got)
{
    check_colored(ctx, ss, shape, cam, o, NULL, got);
}

static void check_colored(sc_context *ctx, const sc_scene_session *ss, const sc_scene *shape,
                          const sc_camera *cam, const sc_color_opts *o,
                          const double *const *rgb, double *got)
{
    sc_scene *now = NULL;
    CHECK_OK(sc_scene_create(ctx, &now));
    for (int p = 0; p < sc_scene_patch_count(shape); p++) {
        sc_volume_desc d;
        sc_volume_get_desc(sc_scene_patch(shape, p), &d);
        size_t n = 0;
        d.coeffs = sc_scene_session_coeffs(ss, p, &n);
        CHECK(n == (size_t)d.dims[0] * d.dims[1] * d.dims[2]);
        CHECK_OK(sc_scene_add_patch(now, &d, NULL));
        if (rgb)
            CHECK_OK(sc_scene_set_patch_color(now, p, rgb + 3 * p));
    }
    static double want[W * H * 4], we[W * H], ge[W * H];
    CHECK_OK(sc_scene_render_color(now, cam, o, SC_RAY_SETUP_PLAIN, want, we));
    CHECK_OK(sc_scene_session_color(ss, NULL, got, ge));
    size_t off = 0;
    for (size_t i = 0; i < W * H * 4; i++)
        off += got[i] != want[i];
    for (size_t i = 0; i < W * H; i++)
        off += ge[i] != we[i];
    CHECK(off == 0);
    sc_scene_destroy(now);
}

/* Without a transfer function each patch emits the colour volume its
 * scene had when the session was made (copied: the scene's may change or
 * go after): brushes across the seam against renders of the current
 * coefficients with those colour volumes, bit for bit; a patch without
 * one, and overlapping patches, are refused and keep the colour. */
static void test_scene_session_color_volumes(sc_context *ctx)
{
    sc_context_error(ctx, NULL); /* (an error read: the next one is kept) */
    sc_scene *s = two_patches(ctx, 0);
    sc_volume *ch[6];
    const double *rgb[6];
    for (int k = 0; k < 6; k++) {
        ch[k] = test_volume(ctx, 9, 8, 8, 4, 4, 4, SC_DOMAIN_VALID, 0.1 * (k % 3), 1, 70 + k);
        rgb[k] = sc_volume_coeffs(ch[k]);
    }
    sc_camera_desc cd;
    sc_camera *cam = view_of(s, &cd);
    sc_session_opts so = two_threads();
    sc_color_opts o;
    sc_color_opts_init(&o);
    o.sigma = 0.02;
    o.tol = 1e-8;
    o.threads = 2;
    o.background[1] = 0.25;
    sc_scene_session *ss = NULL;
    /* patch 1 has none yet: refused, naming it */
    CHECK_OK(sc_scene_set_patch_color(s, 0, rgb));
    CHECK_OK(sc_scene_session_create_storeless(ctx, s, cam, &so, &ss));
    const char *msg = NULL;
    CHECK(sc_scene_session_set_color(ss, &o) == SC_INVALID_ARGUMENT);
    CHECK(sc_context_error(ctx, &msg) == SC_INVALID_ARGUMENT && strstr(msg, "patch 1"));
    sc_scene_session_destroy(ss);
    CHECK_OK(sc_scene_set_patch_color(s, 1, rgb + 3));
    CHECK_OK(sc_scene_session_create_storeless(ctx, s, cam, &so, &ss));
    CHECK_OK(sc_scene_set_patch_color(s, 0, NULL)); /* the session's copy stays */
    CHECK_OK(sc_scene_session_set_color(ss, &o));
    static double before[W * H * 4], got[W * H * 4];
    check_colored(ctx, ss, s, cam, &o, rgb, before);
    static const double at[][5] = {{9, 5.5, 5.5, 1.8, 15}, {12, 6, 5, 1.6, 120},
                                   {5, 5, 6, 1.5, 15}};
    brushes_checked(ctx, ss, s, cam, &o, rgb, at, 3, 2, got);
    CHECK(values_changed(got, before) > 50);
    sc_scene_session_destroy(ss);
    sc_scene_destroy(s);
    /* overlapping patches with colour volumes: refused */
    s = two_patches(ctx, 1.5);
    CHECK_OK(sc_scene_set_patch_color(s, 0, rgb));
    CHECK_OK(sc_scene_set_patch_color(s, 1, rgb + 3));
    CHECK_OK(sc_scene_session_create_storeless(ctx, s, cam, &so, &ss));
    CHECK(sc_scene_session_set_color(ss, &o) == SC_UNSUPPORTED);
    CHECK(sc_context_error(ctx, &msg) == SC_UNSUPPORTED && strstr(msg, "overlap"));
    CHECK(sc_scene_session_color(ss, NULL, got, NULL) == SC_INVALID_ARGUMENT);
    sc_scene_session_destroy(ss);
    sc_scene_destroy(s);
    sc_camera_destroy(cam);
    for (int k = 0; k < 6; k++)
        sc_volume_destroy(ch[k]);
}

void test_scene_session_color(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_scene *s = two_patches(ctx, 0);
    sc_camera_desc cd;
    sc_camera *cam = view_of(s, &cd);
    sc_session_opts so = two_threads();
    sc_scene_session *ss = NULL;
    CHECK_OK(sc_scene_session_create_storeless(ctx, s, cam, &so, &ss));
    static double before[W * H * 4], got[W * H * 4];
    CHECK(sc_scene_session_color(ss, NULL, got, NULL) == SC_INVALID_ARGUMENT);
    double vq[32], vrgb[96];
    int32_t nt = sc_colormap("viridis", -10, 60, vq, vrgb, 32);
    CHECK(nt > 2);
    sc_transfer tf = {nt, vq, vrgb, 1.0};
    sc_color_opts o;
    sc_color_opts_init(&o);
    o.transfer = &tf;
    o.sigma = 0.02;
    o.tol = 1e-8;
    o.threads = 2;
    o.background[2] = 0.5;
    CHECK_OK(sc_scene_session_set_color(ss, &o));
    check_against_render(ctx, ss, s, cam, &o, before);
    /* brushes at the seam (both patches), inside each, one that misses */
    static const double at[][5] = {{9, 5.5, 5.5, 1.8, 15}, {5, 5, 6, 1.5, 15},
                                   {12, 6, 5, 1.6, 120}, {9, 4, 7, 2.5, 15},
                                   {40, 40, 40, 1, 15}};
    for (int b = 0; b < 5; b++) {
        sc_brush br = {b % 2 ? SC_BRUSH_SUB : SC_BRUSH_ADD, {at[b][0], at[b][1], at[b][2]},
                       at[b][3], at[b][4]};
        sc_rect dirty;
        CHECK_OK(sc_scene_session_brush(ss, &br, &dirty));
        check_against_render(ctx, ss, s, cam, &o, got);
        if (b == 0) {
            CHECK(values_changed(got, before) > 50 && dirty.x0 < dirty.x1);
        }
    }
    /* one coefficient (a batch that keeps no journal without colour),
     * then a batch over both patches */
    sc_scene_edit one = {SC_EDIT_ADD, 1, 4, 4, 4, 30};
    CHECK_OK(sc_scene_session_edit(ss, &one, 1, NULL));
    check_against_render(ctx, ss, s, cam, &o, got);
    sc_scene_edit both[] = {{SC_EDIT_SET, 0, 6, 3, 4, 80}, {SC_EDIT_ADD, 1, 2, 5, 5, -40},
                            {SC_EDIT_SET, 0, 7, 5, 2, -5}};
    CHECK_OK(sc_scene_session_edit(ss, both, 3, NULL));
    check_against_render(ctx, ss, s, cam, &o, got);
    /* a rectangle of it */
    sc_rect r = {5, 7, 25, 19};
    static double part[20 * 12 * 4];
    CHECK_OK(sc_scene_session_color(ss, &r, part, NULL));
    CHECK(memcmp(part + 4 * (3 * 20 + 2), got + 4 * (10 * W + 7), 4 * sizeof(double)) == 0);
    sc_rect bad = {0, 0, W + 1, 4};
    CHECK(sc_scene_session_color(ss, &bad, part, NULL) == SC_RANGE ||
          sc_scene_session_color(ss, &bad, part, NULL) == SC_INVALID_ARGUMENT);
    /* refused options leave the colour there was */
    sc_color_opts vol = o;
    vol.color[0] = vol.color[1] = vol.color[2] = sc_scene_patch(s, 0);
    CHECK(sc_scene_session_set_color(ss, &vol) == SC_UNSUPPORTED);
    static double still[W * H * 4];
    CHECK_OK(sc_scene_session_color(ss, NULL, still, NULL));
    CHECK(memcmp(still, got, sizeof still) == 0);
    /* off, and on again after more edits: a fresh integration */
    CHECK_OK(sc_scene_session_set_color(ss, NULL));
    CHECK(sc_scene_session_color(ss, NULL, got, NULL) == SC_INVALID_ARGUMENT);
    sc_brush br = {SC_BRUSH_ADD, {8, 6, 6}, 2, 20};
    CHECK_OK(sc_scene_session_brush(ss, &br, NULL));
    CHECK_OK(sc_scene_session_set_color(ss, &o));
    check_against_render(ctx, ss, s, cam, &o, got);
    sc_scene_session_destroy(ss);
    sc_camera_destroy(cam);
    /* nearly along x and opaque: rays stop in patch 0 before patch 1, and
     * brushes behind the stop change nothing; then one in front */
    cd.dir[0] = 1, cd.dir[1] = 0.3, cd.dir[2] = 0.2;
    CHECK_OK(sc_scene_camera(s, &cd, &cam));
    CHECK_OK(sc_scene_session_create_storeless(ctx, s, cam, &so, &ss));
    sc_color_opts opaque = o;
    opaque.sigma = 1.5;
    opaque.tol = 1e-6;
    CHECK_OK(sc_scene_session_set_color(ss, &opaque));
    check_against_render(ctx, ss, s, cam, &opaque, before);
    sc_brush lift = {SC_BRUSH_ADD, {14, 5.5, 5.5}, 1.5, 120}; /* (patch 1 only) */
    CHECK_OK(sc_scene_session_brush(ss, &lift, NULL));
    check_against_render(ctx, ss, s, cam, &opaque, got);
    sc_brush front = {SC_BRUSH_SUB, {6, 5.5, 5.5}, 2, 60};
    CHECK_OK(sc_scene_session_brush(ss, &front, NULL));
    CHECK_OK(sc_scene_session_brush(ss, &lift, NULL));
    check_against_render(ctx, ss, s, cam, &opaque, got);
    sc_scene_session_destroy(ss);
    sc_camera_destroy(cam);
    sc_scene_destroy(s);
    /* patches that overlap by 1.5 (their q adds there): brushes in the
     * overlap and beside it */
    s = two_patches(ctx, 1.5);
    CHECK_OK(sc_scene_camera(s, &cd, &cam));
    CHECK_OK(sc_scene_session_create_storeless(ctx, s, cam, &so, &ss));
    CHECK_OK(sc_scene_session_set_color(ss, &o));
    check_against_render(ctx, ss, s, cam, &o, before);
    static const double over[][5] = {{8.2, 5.5, 5.5, 1.5, 90}, {6, 5, 6, 1.5, 20},
                                     {11, 5.5, 5, 2, 60}};
    brushes_checked(ctx, ss, s, cam, &o, NULL, over, 3, 1, got);
    CHECK(values_changed(got, before) > 50);
    sc_scene_session_destroy(ss);
    sc_camera_destroy(cam);
    sc_scene_destroy(s);
    test_scene_session_color_volumes(ctx);
    sc_context_destroy(ctx);
}
