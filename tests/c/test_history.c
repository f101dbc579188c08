/* test_history.c -- exact undo and redo of session batches: after undo
 * the image planes (tau or T, z, normal, shade) and the coefficients equal
 * the bits they had before the step, in every view; redo returns to the
 * bits after it; a new batch forgets redo; a budget too small for a step
 * forgets it; adding a view forgets the history. */
#include "splinecast_session.h"
#include "splinecast_store.h"
#include "test_list.h"
#include "test_util.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

/* The bits of every view's planes and the coefficients. */
typedef struct snapshot {
    int nviews;
    size_t np[4], ncoef;
    double *planes[4][5]; /* tau, z, normal, shade, alpha */
    double *coeffs;
} snapshot;

static void take(sc_context *ctx, const sc_session *s, size_t ncoef, snapshot *out)
{
    memset(out, 0, sizeof *out);
    out->nviews = sc_session_view_count(s);
    for (int v = 0; v < out->nviews; v++) {
        int32_t w, h;
        sc_session_view_size(s, v, &w, &h);
        sc_image *img = NULL;
        CHECK_OK(sc_image_create(ctx, w, h, &img));
        CHECK_OK(sc_session_view_image(s, v, img));
        size_t np = (size_t)w * h;
        out->np[v] = np;
        const double *src[5] = {sc_image_tau(img), sc_image_z(img), sc_image_normal(img),
                                sc_image_shade(img), sc_image_alpha(img)};
        size_t len[5] = {np, np, 3 * np, np, np};
        for (int p = 0; p < 5; p++) {
            out->planes[v][p] = malloc(len[p] * sizeof(double));
            memcpy(out->planes[v][p], src[p], len[p] * sizeof(double));
        }
        sc_image_destroy(img);
    }
    out->ncoef = ncoef;
    out->coeffs = malloc(ncoef * sizeof(double));
    memcpy(out->coeffs, sc_session_coeffs(s), ncoef * sizeof(double));
}

/* 1 if a and b hold the same bits everywhere. */
static int same(const snapshot *a, const snapshot *b, int shading)
{
    if (a->nviews != b->nviews || memcmp(a->coeffs, b->coeffs, a->ncoef * sizeof(double)))
        return 0;
    for (int v = 0; v < a->nviews; v++) {
        size_t len[5] = {a->np[v], a->np[v], 3 * a->np[v], a->np[v], a->np[v]};
        for (int p = 0; p < 5; p++)
            if ((shading || p == 0 || p == 4) &&
                memcmp(a->planes[v][p], b->planes[v][p], len[p] * sizeof(double)))
                return 0;
    }
    return 1;
}

static void drop(snapshot *a)
{
    for (int v = 0; v < a->nviews; v++)
        for (int p = 0; p < 5; p++)
            free(a->planes[v][p]);
    free(a->coeffs);
}

static sc_brush random_brush(unsigned long long *rs, int n)
{
    sc_brush b = {(sc_brush_op)(int)(4 * test_rand(rs)),
                  {2 + (n - 4) * test_rand(rs), 2 + (n - 4) * test_rand(rs),
                   2 + (n - 4) * test_rand(rs)},
                  1.5 + 2.5 * test_rand(rs), 0};
    b.amount = b.op == SC_BRUSH_SMOOTH ? test_rand(rs) : b.op == SC_BRUSH_SET
                                                            ? 100 * test_rand(rs)
                                                            : 60 * test_rand(rs);
    return b;
}

/* One session kind through a stroke, a single edit, undo, redo and a
 * branch; shading as given. */
static void exercise(sc_context *ctx, sc_session *s, int n, int shading, const char *what)
{
    size_t ncoef = (size_t)n * n * n;
    sc_rect r;
    /* without a history: refused, nothing changes */
    CHECK(sc_session_undo(s, &r) == SC_INVALID_ARGUMENT);
    CHECK_OK(sc_session_set_history(s, (size_t)64 << 20));
    CHECK(sc_session_undo(s, &r) == SC_RANGE);
    CHECK(sc_session_redo(s, NULL) == SC_RANGE);
    snapshot s0, s1, s2, t;
    take(ctx, s, ncoef, &s0);
    unsigned long long rs = 77;
    sc_session_step_begin(s); /* a stroke: one step */
    for (int k = 0; k < 6; k++) {
        sc_brush b = random_brush(&rs, n);
        CHECK_OK(sc_session_brush(s, &b, NULL));
    }
    sc_session_step_end(s);
    take(ctx, s, ncoef, &s1);
    sc_edit e = {SC_EDIT_ADD, n / 2, n / 2, n / 2, 25.0}; /* a step of its own */
    CHECK_OK(sc_session_edit(s, &e, 1, NULL));
    take(ctx, s, ncoef, &s2);
    CHECK(!same(&s0, &s1, shading) && !same(&s1, &s2, shading));
    sc_history_info hi;
    sc_session_get_history(s, &hi);
    CHECK(hi.undo_steps == 2 && hi.redo_steps == 0 && hi.bytes > 0);

    CHECK_OK(sc_session_undo(s, &r));
    CHECK(r.x0 < r.x1);
    take(ctx, s, ncoef, &t);
    if (!same(&t, &s1, shading))
        fprintf(stderr, "%s: undo of the edit is not exact\n", what), test_failures++;
    drop(&t);
    CHECK_OK(sc_session_undo(s, &r));
    take(ctx, s, ncoef, &t);
    if (!same(&t, &s0, shading))
        fprintf(stderr, "%s: undo of the stroke is not exact\n", what), test_failures++;
    drop(&t);
    sc_session_get_history(s, &hi);
    CHECK(hi.undo_steps == 0 && hi.redo_steps == 2);
    CHECK(sc_session_undo(s, NULL) == SC_RANGE);

    CHECK_OK(sc_session_redo(s, NULL));
    CHECK_OK(sc_session_redo(s, NULL));
    take(ctx, s, ncoef, &t);
    if (!same(&t, &s2, shading))
        fprintf(stderr, "%s: redo is not exact\n", what), test_failures++;
    drop(&t);
    CHECK(sc_session_redo(s, NULL) == SC_RANGE);

    /* a new batch after undo forgets the redo branch */
    CHECK_OK(sc_session_undo(s, NULL));
    e.value = -10;
    CHECK_OK(sc_session_edit(s, &e, 1, NULL));
    CHECK(sc_session_redo(s, NULL) == SC_RANGE);
    CHECK_OK(sc_session_undo(s, NULL));
    take(ctx, s, ncoef, &t);
    CHECK(same(&t, &s1, shading));
    drop(&t);

    /* a budget smaller than one step: it cannot be undone, nor anything
     * before it */
    CHECK_OK(sc_session_set_history(s, 256));
    sc_session_get_history(s, &hi);
    CHECK(hi.undo_steps == 0 && hi.bytes <= 256);
    sc_brush b = random_brush(&rs, n);
    b.op = SC_BRUSH_ADD;
    b.amount = 30;
    b.radius = 3;
    CHECK_OK(sc_session_brush(s, &b, NULL));
    CHECK(sc_session_undo(s, NULL) == SC_RANGE);
    CHECK_OK(sc_session_set_history(s, 0));
    drop(&s0);
    drop(&s1);
    drop(&s2);
}

void test_session_history(void)
{
    const int n = 18;
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, n, n, n, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 9);
    sc_camera *cam = test_oblique_camera(ctx, vol, 40, 36);
    for (int shading = 0; shading < 2; shading++) {
        /* storeless: footprint table for interior coefficients */
        sc_session_opts so;
        sc_session_opts_init(&so);
        so.shading = shading;
        so.surface.iso = 55;
        sc_session *s = NULL;
        CHECK_OK(sc_session_create_storeless(ctx, vol, cam, &so, &s));
        exercise(ctx, s, n, shading, shading ? "storeless shaded" : "storeless");
        sc_session_destroy(s);
        /* a page store with a second view, the literal Eq. 14 update */
        char path[128];
        snprintf(path, sizeof path, "/tmp/splinecast-history-%d.scs", (int)getpid());
        sc_preprocess_opts po;
        sc_preprocess_opts_init(&po);
        po.footprints = SC_FOOTPRINTS_PAGES;
        CHECK_OK(sc_preprocess(vol, cam, path, &po));
        sc_store *st = NULL;
        CHECK_OK(sc_store_open(ctx, path, NULL, &st));
        so.mode = shading ? SC_UPDATE_TAU : SC_UPDATE_MULTIPLICATIVE;
        CHECK_OK(sc_session_create(ctx, st, sc_volume_coeffs(vol), &so, &s));
        sc_camera *side = NULL;
        sc_camera_desc cd;
        sc_camera_desc_init(&cd, 30, 30);
        CHECK_OK(sc_camera_desc_axis(&cd, "+x"));
        CHECK_OK(sc_camera_create(ctx, &cd, vol, &side));
        CHECK_OK(sc_session_add_camera(s, side, NULL));
        exercise(ctx, s, n, shading, shading ? "store shaded, 2 views" : "store T, 2 views");
        /* a one-coefficient batch, the path that keeps no journal */
        CHECK_OK(sc_session_set_history(s, 1 << 20));
        snapshot a, b;
        take(ctx, s, (size_t)n * n * n, &a);
        CHECK_OK(sc_session_edit(s, &(sc_edit){SC_EDIT_SET, 7, 8, 9, 3.0}, 1, NULL));
        CHECK_OK(sc_session_undo(s, NULL));
        take(ctx, s, (size_t)n * n * n, &b);
        CHECK(same(&a, &b, shading));
        drop(&a);
        drop(&b);
        /* a view added forgets what came before it */
        CHECK_OK(sc_session_edit(s, &(sc_edit){SC_EDIT_ADD, 7, 8, 9, 3.0}, 1, NULL));
        CHECK_OK(sc_session_add_camera(s, side, NULL));
        CHECK(sc_session_undo(s, NULL) == SC_RANGE);
        sc_session_destroy(s);
        sc_camera_destroy(side);
        sc_store_close(st);
        unlink(path);
    }
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

/* The display's double planes, blended as their documentation writes it
 * and rounded to float, give sc_session_view_display's RGB bit for bit:
 * what a client colouring on its own relies on. */
void test_session_display_planes(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 14, 14, 14, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 4);
    sc_camera *cam = test_oblique_camera(ctx, vol, 48, 40);
    for (int shading = 0; shading < 2; shading++) {
        sc_session_opts so;
        sc_session_opts_init(&so);
        so.shading = shading;
        so.surface.iso = 52;
        so.surface.specular = 0.4; /* shade above 1: the clamp is used */
        sc_session *s = NULL;
        CHECK_OK(sc_session_create_storeless(ctx, vol, cam, &so, &s));
        sc_display d;
        sc_display_init(&d);
        d.sigma = 0.37;
        d.blend = 0.55;
        d.color[0] = 1, d.color[1] = 0.8, d.color[2] = 0.3;
        sc_rect r = {5, 3, 41, 37};
        size_t n = (size_t)(r.x1 - r.x0) * (r.y1 - r.y0);
        float *rgb = malloc(3 * n * sizeof(float)), *Yf = malloc(n * sizeof(float));
        double *Y = malloc(n * sizeof(double)), *S = malloc(n * sizeof(double));
        CHECK_OK(sc_session_view_display(s, 0, &r, &d, NULL, Yf, rgb));
        CHECK_OK(sc_session_view_display_planes(s, 0, &r, &d, Y, S));
        int bad = 0, lit = 0;
        for (size_t o = 0; o < n; o++) {
            bad += (float)Y[o] != Yf[o];
            lit += !isnan(S[o]);
            for (int c = 0; c < 3; c++) {
                double v = !shading       ? Y[o]
                           : isnan(S[o]) ? (1.0 - d.blend) * Y[o]
                                         : d.blend * d.color[c] * S[o] + (1.0 - d.blend) * Y[o];
                v = v > 0 ? (v < 1 ? v : 1) : 0;
                bad += (float)v != rgb[3 * o + c];
            }
        }
        CHECK(bad == 0);
        CHECK(shading ? lit > 20 && lit < (int)n : lit == 0);
        /* an image's planes are the session's (the same rule, copied) */
        sc_image *img = NULL;
        CHECK_OK(sc_image_create(ctx, 48, 40, &img));
        CHECK_OK(sc_session_image(s, img));
        double *Y2 = malloc(n * sizeof(double)), *S2 = malloc(n * sizeof(double));
        CHECK_OK(sc_image_display_planes(img, &d, &r, Y2, S2));
        CHECK(!memcmp(Y, Y2, n * sizeof(double)) && !memcmp(S, S2, n * sizeof(double)));
        sc_rect out = {0, 0, 49, 40};
        CHECK(sc_image_display_planes(img, &d, &out, Y2, S2) == SC_RANGE);
        free(Y2), free(S2);
        sc_image_destroy(img);
        d.sigma = -1;
        CHECK(sc_session_view_display_planes(s, 0, &r, &d, Y, S) == SC_INVALID_ARGUMENT);
        r.x1 = 49;
        d.sigma = 1;
        CHECK(sc_session_view_display_planes(s, 0, &r, &d, Y, S) == SC_RANGE);
        free(rgb), free(Yf), free(Y), free(S);
        sc_session_destroy(s);
    }
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

/* Colour in C (so that the sanitizer runs cover it): a constant slab
 * against its closed form, and a coloured session after brushes and an
 * undo equal to sc_render_color for its coefficients (to rounding: an edit
 * rescales the light past its box from the rays' marks). */
void test_color_render_and_session(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *slab = test_volume(ctx, 9, 9, 9, 4, 4, 4, SC_DOMAIN_VALID, 2.0, 2.0, 1);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 8, 8);
    CHECK_OK(sc_camera_desc_axis(&cd, "+z"));
    sc_camera *axis = NULL;
    CHECK_OK(sc_camera_create(ctx, &cd, slab, &axis));
    double q[2] = {0, 10}, rgb[6] = {0.3, 0.6, 0.9, 0.3, 0.6, 0.9}, out[4 * 64], err[64];
    sc_transfer tf = {2, q, rgb, 1.0};
    sc_color_opts co;
    sc_color_opts_init(&co);
    co.sigma = 0.1;
    co.transfer = &tf;
    co.background[2] = 0.5;
    CHECK_OK(sc_render_color(slab, axis, &co, out, err));
    double T = exp(-0.1 * 2.0 * 6.0); /* q = 2 over the valid depth 6 */
    double *px = out + 4 * (4 * 8 + 4);
    CHECK_CLOSE(px[0], 0.3 * (1 - T), 1e-12, 0);
    CHECK_CLOSE(px[2], 0.9 * (1 - T) + 0.5 * T, 1e-12, 0);
    CHECK_CLOSE(px[3], 1 - T, 1e-12, 0);
    tf.q = (double[2]){1, 1}; /* not increasing */
    CHECK(sc_render_color(slab, axis, &co, out, err) == SC_INVALID_ARGUMENT);

    sc_volume *vol = test_volume(ctx, 12, 12, 12, 4, 4, 4, SC_DOMAIN_VALID, 5, 90, 3);
    sc_camera *cam = test_oblique_camera(ctx, vol, 24, 20);
    double q3[3] = {0, 50, 100}, rgb3[9] = {0, 0, 0.5, 1, 0.4, 0, 1, 1, 1};
    sc_transfer tf3 = {3, q3, rgb3, 1.0};
    co.transfer = &tf3;
    co.sigma = 0.02;
    sc_session_opts so;
    sc_session_opts_init(&so);
    sc_session *s = NULL;
    CHECK_OK(sc_session_create_storeless(ctx, vol, cam, &so, &s));
    CHECK_OK(sc_session_set_history(s, 1 << 22));
    CHECK_OK(sc_session_set_color(s, &co));
    unsigned long long rs = 4;
    for (int k = 0; k < 5; k++) {
        sc_brush b = random_brush(&rs, 12);
        CHECK_OK(sc_session_brush(s, &b, NULL));
    }
    CHECK_OK(sc_session_undo(s, NULL));
    size_t np = 24 * 20;
    double *a = malloc(4 * np * sizeof(double)), *b = malloc(4 * np * sizeof(double));
    CHECK_OK(sc_session_view_color(s, 0, NULL, a, NULL));
    sc_volume_desc vd;
    sc_volume_get_desc(vol, &vd);
    vd.coeffs = sc_session_coeffs(s);
    vd.copy_coeffs = 0;
    sc_volume *now = NULL;
    CHECK_OK(sc_volume_create(ctx, &vd, &now));
    CHECK_OK(sc_render_color(now, cam, &co, b, NULL));
    double worst = 0; /* marks and rescaling: rounding only */
    for (size_t x = 0; x < 4 * np; x++)
        worst = fabs(a[x] - b[x]) > worst ? fabs(a[x] - b[x]) : worst;
    CHECK(worst < 1e-13);
    CHECK_OK(sc_session_set_color(s, NULL));
    CHECK(sc_session_view_color(s, 0, NULL, a, NULL) == SC_INVALID_ARGUMENT);
    free(a), free(b);
    sc_volume_destroy(now);
    sc_session_destroy(s);
    sc_camera_destroy(cam);
    sc_camera_destroy(axis);
    sc_volume_destroy(vol);
    sc_volume_destroy(slab);
    sc_context_destroy(ctx);
}
