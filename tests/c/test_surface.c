/* test_surface.c -- public calls the other tests never reach: a session's
 * per-view dirty rectangle (it must cover every pixel that changed), the
 * progress callback and SC_CANCELLED of long calls (a cancelled
 * preprocess leaves nothing behind), and the ambient/diffuse options of
 * the headlight against the documented formula. */
#include "sc_store_internal.h" /* sc__cache_largest_page */
#include "splinecast_session.h"
#include "test_list.h"
#include "test_util.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* Every pixel whose tau differs between a and b lies inside r. */
static int covers(const sc_rect *r, const double *a, const double *b, int w, int h, int *changed)
{
    int ok = 1;
    *changed = 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            if (a[(size_t)y * w + x] != b[(size_t)y * w + x]) {
                (*changed)++;
                if (x < r->x0 || x >= r->x1 || y < r->y0 || y >= r->y1)
                    ok = 0;
            }
    return ok;
}

void test_session_dirty_rectangles(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 14, 13, 12, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 21);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 48, 40);
    cd.dir[0] = 1, cd.dir[1] = 2, cd.dir[2] = 3;
    sc_camera *cam = NULL, *cam2 = NULL;
    CHECK_OK(sc_camera_create(ctx, &cd, vol, &cam));
    sc_camera_desc_axis(&cd, "-x");
    CHECK_OK(sc_camera_create(ctx, &cd, vol, &cam2));
    sc_session_opts so;
    sc_session_opts_init(&so);
    so.shading = 1;
    so.surface.iso = 50;
    sc_session *s = NULL;
    CHECK_OK(sc_session_create_storeless(ctx, vol, cam, &so, &s));
    CHECK_OK(sc_session_add_camera(s, cam2, NULL));
    sc_image *before[2], *after[2];
    for (int v = 0; v < 2; v++) {
        CHECK_OK(sc_image_create(ctx, 48, 40, &before[v]));
        CHECK_OK(sc_image_create(ctx, 48, 40, &after[v]));
    }
    unsigned long long rs = 5;
    int changed_total = 0;
    for (int it = 0; it < 20; it++) {
        for (int v = 0; v < 2; v++)
            CHECK_OK(sc_session_view_image(s, v, before[v]));
        sc_rect r0;
        if (it % 2) {
            sc_brush b = {SC_BRUSH_ADD, {3 + 8 * test_rand(&rs), 3 + 8 * test_rand(&rs),
                                         3 + 8 * test_rand(&rs)}, 2.5, 30 * test_rand(&rs) - 10};
            CHECK_OK(sc_session_brush(s, &b, &r0));
        } else {
            sc_edit e = {SC_EDIT_ADD, (int32_t)(14 * test_rand(&rs)), (int32_t)(13 * test_rand(&rs)),
                         (int32_t)(12 * test_rand(&rs)), 40 * test_rand(&rs) - 20};
            CHECK_OK(sc_session_edit(s, &e, 1, &r0));
        }
        for (int v = 0; v < 2; v++) {
            sc_rect r;
            CHECK_OK(sc_session_view_dirty(s, v, &r));
            if (v == 0)
                CHECK(memcmp(&r, &r0, sizeof r) == 0); /* the call's rectangle is view 0's */
            CHECK_OK(sc_session_view_image(s, v, after[v]));
            int changed = 0;
            CHECK(covers(&r, sc_image_tau(before[v]), sc_image_tau(after[v]), 48, 40, &changed));
            CHECK(covers(&r, sc_image_z(before[v]), sc_image_z(after[v]), 48, 40, &changed));
            CHECK(covers(&r, sc_image_shade(before[v]), sc_image_shade(after[v]), 48, 40,
                         &changed));
            changed_total += changed;
        }
    }
    CHECK(changed_total > 100); /* the edits changed pixels in both views */
    sc_rect none;
    CHECK(sc_session_view_dirty(s, 2, &none) != SC_OK); /* no such view */
    for (int v = 0; v < 2; v++) {
        sc_image_destroy(before[v]);
        sc_image_destroy(after[v]);
    }
    sc_session_destroy(s);
    sc_camera_destroy(cam2);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

typedef struct progress_log {
    int calls, cancel_at;
    double last;
    int monotone;
} progress_log;

static int on_progress(void *user, double f)
{
    progress_log *p = user;
    if (f < p->last || f < 0 || f > 1)
        p->monotone = 0;
    p->last = f;
    return ++p->calls != p->cancel_at;
}

void test_progress_and_cancel(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 24, 24, 24, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 22);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 96, 96);
    cd.dir[0] = 1, cd.dir[1] = 2, cd.dir[2] = 3;
    sc_camera *cam = NULL;
    CHECK_OK(sc_camera_create(ctx, &cd, vol, &cam));
    sc_image *img = NULL;
    CHECK_OK(sc_image_create(ctx, 96, 96, &img));
    /* render: progress rises to 1; cancelled on the 2nd report */
    sc_render_opts ro;
    sc_render_opts_init(&ro);
    ro.threads = 1;
    progress_log p = {0, -1, 0, 1};
    ro.progress = on_progress;
    ro.progress_user = &p;
    CHECK_OK(sc_render(vol, cam, &ro, img));
    CHECK(p.calls >= 2 && p.monotone && p.last == 1.0);
    p = (progress_log){0, 2, 0, 1};
    CHECK(sc_render(vol, cam, &ro, img) == SC_CANCELLED);
    const char *msg = NULL;
    CHECK(sc_context_error(ctx, &msg) == SC_CANCELLED && strstr(msg, "cancelled"));
    /* preprocess: cancelled, the old store stays and no temporary is left */
    char path[256];
    snprintf(path, sizeof path, "/tmp/splinecast-cancel-%d.scs", (int)getpid());
    sc_preprocess_opts po;
    sc_preprocess_opts_init(&po);
    po.footprints = SC_FOOTPRINTS_PAGES; /* a page store is what this tests */
    po.brick = 4;
    po.threads = 2;
    CHECK_OK(sc_preprocess(vol, cam, path, &po));
    size_t n0 = 0;
    unsigned char *old = test_slurp(path, &n0);
    po.progress = on_progress;
    po.progress_user = &p;
    po.seed = 7;
    p = (progress_log){0, 3, 0, 1};
    CHECK(sc_preprocess(vol, cam, path, &po) == SC_CANCELLED);
    sc_context_error(ctx, NULL);
    size_t n1 = 0;
    unsigned char *now = test_slurp(path, &n1);
    CHECK(now && n1 == n0 && memcmp(old, now, n0) == 0);
    char tmpl[300];
    snprintf(tmpl, sizeof tmpl, "splinecast-cancel-%d.scs.tmp-", (int)getpid());
    CHECK(test_dir_prefix_count("/tmp", tmpl) == 0);
    free(old);
    free(now);
    unlink(path);
    sc_image_destroy(img);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

/* shade = ambient + diffuse max(0, n . (-d)) at every hit, for options other
 * than the default headlight, in renders and in sessions. */
void test_headlight_options(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 12, 12, 12, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 23);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 40, 40);
    cd.dir[0] = 1, cd.dir[1] = 2, cd.dir[2] = 3;
    sc_camera *cam = NULL;
    CHECK_OK(sc_camera_create(ctx, &cd, vol, &cam));
    sc_camera_info ci;
    sc_camera_get_info(cam, &ci);
    sc_image *img = NULL;
    CHECK_OK(sc_image_create(ctx, 40, 40, &img));
    const double amb[3] = {0.0, 0.4, 0.05}, dif[3] = {1.0, 0.3, 2.0};
    for (int c = 0; c < 3; c++)
        for (int kind = 0; kind < 2; kind++) {
            if (kind == 0) {
                sc_render_opts ro;
                sc_render_opts_init(&ro);
                ro.shading = 1;
                ro.surface.iso = 50;
                ro.surface.headlight = 1;
                ro.surface.specular = 0;
                ro.surface.ambient = amb[c];
                ro.surface.diffuse = dif[c];
                CHECK_OK(sc_render(vol, cam, &ro, img));
            } else {
                sc_session_opts so;
                sc_session_opts_init(&so);
                so.shading = 1;
                so.surface.iso = 50;
                so.surface.headlight = 1;
                so.surface.specular = 0;
                so.surface.ambient = amb[c];
                so.surface.diffuse = dif[c];
                sc_session *s = NULL;
                CHECK_OK(sc_session_create_storeless(ctx, vol, cam, &so, &s));
                sc_edit e = {SC_EDIT_ADD, 6, 6, 6, 40};
                CHECK_OK(sc_session_edit(s, &e, 1, NULL)); /* reshaded */
                CHECK_OK(sc_session_image(s, img));
                sc_session_destroy(s);
            }
            int hits = 0;
            double worst = 0;
            for (int x = 0; x < 1600; x++) {
                const double *n = sc_image_normal(img) + 3 * x;
                double want = 0;
                if (isfinite(sc_image_z(img)[x]) && sc_image_z(img)[x] < INFINITY &&
                    (n[0] != 0 || n[1] != 0 || n[2] != 0)) {
                    double cs = -(n[0] * ci.dir[0] + n[1] * ci.dir[1] + n[2] * ci.dir[2]);
                    want = amb[c] + dif[c] * (cs > 0 ? cs : 0);
                    hits++;
                }
                worst = test_worst(worst, fabs(sc_image_shade(img)[x] - want));
            }
            CHECK(hits > 50);
            CHECK(worst <= 1e-12);
        }
    sc_image_destroy(img);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

/* Errors land in the context of the object the caller called: a session
 * sharing a store reports a page it cannot read in its own context, not
 * the store's; and a size query (cap 0) leaves no error behind. */
void test_errors_in_the_callers_context(void)
{
    sc_context *sctx = sc_context_create(NULL), *actx = sc_context_create(NULL),
               *bctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(sctx, 16, 16, 16, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 24);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 32, 32);
    cd.dir[0] = 1, cd.dir[1] = 2, cd.dir[2] = 3;
    sc_camera *cam = NULL;
    CHECK_OK(sc_camera_create(sctx, &cd, vol, &cam));
    char path[256];
    snprintf(path, sizeof path, "/tmp/splinecast-ctx-%d.scs", (int)getpid());
    sc_preprocess_opts po;
    sc_preprocess_opts_init(&po);
    po.footprints = SC_FOOTPRINTS_PAGES; /* a page store is what this tests */
    po.brick = 4;
    CHECK_OK(sc_preprocess(vol, cam, path, &po));
    sc_store *shared = NULL;
    CHECK_OK(sc_store_open(sctx, path, NULL, &shared));
    sc_session *a = NULL, *b = NULL;
    CHECK_OK(sc_session_create(actx, shared, sc_volume_coeffs(vol), NULL, &a));
    CHECK_OK(sc_session_create(bctx, shared, sc_volume_coeffs(vol), NULL, &b));
    /* damage every page in the open file: the next page read fails */
    size_t n = 0;
    unsigned char *bytes = test_slurp(path, &n);
    uint64_t index_off = 0;
    for (int k = 0; k < 8; k++)
        index_off |= (uint64_t)bytes[384 + k] << (8 * k); /* the header's index offset */
    for (uint64_t x = 1024 + 16; x + 64 < index_off; x += 64)
        bytes[x] ^= 0x5a;
    FILE *f = fopen(path, "r+b");
    CHECK(f && fwrite(bytes, 1, n, f) == n && fclose(f) == 0);
    free(bytes);
    sc_edit eb = {SC_EDIT_ADD, 12, 12, 12, 1};
    CHECK(sc_session_edit(b, &eb, 1, NULL) == SC_FORMAT);
    const char *msg = NULL;
    CHECK(sc_context_error(bctx, &msg) == SC_FORMAT && msg && strstr(msg, "corrupted"));
    CHECK(sc_context_error(sctx, NULL) == SC_OK); /* nothing in the store's context */
    CHECK(sc_context_error(actx, NULL) == SC_OK);
    /* size queries */
    double o[3] = {8, 8, -10}, dir[3] = {0, 0, 1};
    size_t cnt = 0;
    CHECK(sc_ray_weights(vol, o, dir, -INFINITY, NULL, 0, &cnt) == SC_RANGE && cnt > 0);
    CHECK(sc_context_error(sctx, NULL) == SC_OK);
    sc_session_destroy(a);
    sc_session_destroy(b);
    sc_store_close(shared);
    CHECK_OK(sc_preprocess(vol, cam, path, &po)); /* undamaged, for the footprint query */
    CHECK_OK(sc_store_open(sctx, path, NULL, &shared));
    CHECK(sc_store_footprint(shared, 8, 8, 8, NULL, 0, &cnt) == SC_RANGE && cnt > 0);
    CHECK(sc_context_error(sctx, NULL) == SC_OK);
    sc_store_close(shared);
    unlink(path);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(bctx);
    sc_context_destroy(actx);
    sc_context_destroy(sctx);
}

/* Many sessions, each in a thread of its own, share one store whose budget
 * holds 4 pages: pins do not outlive calls and a get waits for room, so
 * no edit fails, and each session ends as the same edits made serially. */
typedef struct shared_job {
    sc_store *store;
    const double *coeffs;
    int seed, edits, failed;
    double *tau;
    int w, h;
} shared_job;

static void *shared_worker(void *arg)
{
    shared_job *j = arg;
    sc_context *ctx = sc_context_create(NULL);
    sc_session *s = NULL;
    if (sc_session_create(ctx, j->store, j->coeffs, NULL, &s) != SC_OK) {
        j->failed = j->edits;
        sc_context_destroy(ctx);
        return NULL;
    }
    unsigned long long rs = (unsigned long long)j->seed;
    for (int e = 0; e < j->edits; e++) {
        sc_edit ed = {SC_EDIT_ADD, (int32_t)(16 * test_rand(&rs)), (int32_t)(16 * test_rand(&rs)),
                      (int32_t)(16 * test_rand(&rs)), 10 * test_rand(&rs) - 5};
        j->failed += sc_session_edit(s, &ed, 1, NULL) != SC_OK;
    }
    sc_image *img = NULL;
    if (sc_image_create(ctx, j->w, j->h, &img) == SC_OK && sc_session_image(s, img) == SC_OK)
        memcpy(j->tau, sc_image_tau(img), sizeof(double) * (size_t)j->w * j->h);
    sc_image_destroy(img);
    sc_session_destroy(s);
    sc_context_destroy(ctx);
    return NULL;
}

void test_sessions_share_a_small_store(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 16, 16, 16, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 25);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 32, 32);
    cd.dir[0] = 1, cd.dir[1] = 2, cd.dir[2] = 3;
    sc_camera *cam = NULL;
    CHECK_OK(sc_camera_create(ctx, &cd, vol, &cam));
    char path[256];
    snprintf(path, sizeof path, "/tmp/splinecast-share-%d.scs", (int)getpid());
    sc_preprocess_opts po;
    sc_preprocess_opts_init(&po);
    po.footprints = SC_FOOTPRINTS_PAGES; /* a page store is what this tests */
    po.brick = 4;
    CHECK_OK(sc_preprocess(vol, cam, path, &po));
    /* the budget: 4 of the largest page */
    sc_store *probe = NULL;
    CHECK_OK(sc_store_open(ctx, path, NULL, &probe));
    size_t largest = sc__cache_largest_page(probe);
    sc_store_close(probe);
    CHECK(largest > 0);
    sc_store_open_opts oo;
    sc_store_open_opts_init(&oo);
    oo.mem_budget = 4 * largest;
    sc_store *shared = NULL;
    CHECK_OK(sc_store_open(ctx, path, &oo, &shared));
    enum { K = 8, EDITS = 1250 }; /* 10^4 edits */
    shared_job jobs[K];
    pthread_t tid[K];
    for (int k = 0; k < K; k++) {
        jobs[k] = (shared_job){shared, sc_volume_coeffs(vol), 100 + k, EDITS, 0,
                               malloc(sizeof(double) * 32 * 32), 32, 32};
        CHECK(pthread_create(&tid[k], NULL, shared_worker, &jobs[k]) == 0);
    }
    for (int k = 0; k < K; k++)
        pthread_join(tid[k], NULL);
    int failed = 0;
    for (int k = 0; k < K; k++)
        failed += jobs[k].failed;
    CHECK(failed == 0);
    /* each session against the same edits made alone */
    for (int k = 0; k < K; k++) {
        shared_job alone = jobs[k];
        alone.failed = 0;
        alone.tau = malloc(sizeof(double) * 32 * 32);
        shared_worker(&alone);
        CHECK(alone.failed == 0);
        CHECK(test_max_abs_diff(alone.tau, jobs[k].tau, 32 * 32) == 0);
        free(alone.tau);
        free(jobs[k].tau);
    }
    sc_cache_stats cs;
    sc_store_cache_stats(shared, &cs);
    CHECK(cs.peak_resident <= cs.budget);
    sc_store_close(shared);
    unlink(path);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

/* A session's initial render reports progress (store render and direct
 * render each a share, rising to 1) and can be cancelled: no session, no
 * leak, the store still usable. */
void test_session_create_progress(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 16, 16, 16, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 23);
    sc_camera *cam = test_oblique_camera(ctx, vol, 64, 64);
    char path[256];
    snprintf(path, sizeof path, "/tmp/splinecast-sprogress-%d.scs", (int)getpid());
    CHECK_OK(sc_preprocess(vol, cam, path, NULL));
    sc_store *st = NULL;
    CHECK_OK(sc_store_open(ctx, path, NULL, &st));
    sc_volume_desc vd;
    sc_volume_get_desc(vol, &vd);
    sc_session_opts so;
    sc_session_opts_init(&so);
    so.shading = 1; /* a store render and a direct render */
    so.threads = 2;
    progress_log p = {0, -1, 0, 1};
    so.progress = on_progress;
    so.progress_user = &p;
    sc_session *s = NULL;
    CHECK_OK(sc_session_create(ctx, st, vd.coeffs, &so, &s));
    CHECK(s && p.calls >= 4 && p.monotone && p.last == 1.0);
    sc_session_destroy(s);
    s = NULL;
    p = (progress_log){0, 2, 0, 1};
    CHECK(sc_session_create(ctx, st, vd.coeffs, &so, &s) == SC_CANCELLED && !s);
    const char *msg = NULL;
    CHECK(sc_context_error(ctx, &msg) == SC_CANCELLED && strstr(msg, "cancelled"));
    /* storeless: the direct render alone */
    p = (progress_log){0, -1, 0, 1};
    CHECK_OK(sc_session_create_storeless(ctx, vol, cam, &so, &s));
    CHECK(s && p.calls >= 2 && p.monotone && p.last == 1.0);
    sc_session_destroy(s);
    sc_store_close(st);
    unlink(path);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

/* Dirty-rectangle frames: the union of the batches' rectangles since the
 * last take, and the display of a rectangle straight from the session's
 * planes, equal to the whole image's display at those pixels. */
void test_session_dirty_frames(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 16, 16, 16, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 24);
    sc_camera *cam = test_oblique_camera(ctx, vol, 60, 50);
    sc_session_opts so;
    sc_session_opts_init(&so);
    so.shading = 1;
    so.surface.iso = 50;
    sc_session *s = NULL;
    CHECK_OK(sc_session_create_storeless(ctx, vol, cam, &so, &s));
    sc_rect d, a, b;
    sc_session_take_dirty(s, 0, &d);
    CHECK(d.x0 >= d.x1); /* nothing yet */
    sc_edit e1 = {SC_EDIT_ADD, 4, 4, 4, 30.0}, e2 = {SC_EDIT_ADD, 11, 10, 9, -25.0};
    CHECK_OK(sc_session_edit(s, &e1, 1, &a));
    CHECK_OK(sc_session_edit(s, &e2, 1, &b));
    sc_session_take_dirty(s, 0, &d);
    CHECK(a.x0 < a.x1 && b.x0 < b.x1);
    CHECK(d.x0 == (a.x0 < b.x0 ? a.x0 : b.x0) && d.y0 == (a.y0 < b.y0 ? a.y0 : b.y0) &&
          d.x1 == (a.x1 > b.x1 ? a.x1 : b.x1) && d.y1 == (a.y1 > b.y1 ? a.y1 : b.y1));
    sc_rect again;
    sc_session_take_dirty(s, 0, &again);
    CHECK(again.x0 >= again.x1); /* taken */
    /* the rectangle's display against the whole image's */
    sc_image *img = NULL;
    CHECK_OK(sc_image_create(ctx, 60, 50, &img));
    CHECK_OK(sc_session_image(s, img));
    sc_display disp;
    sc_display_init(&disp);
    disp.sigma = 0.05;
    disp.color[1] = 0.5;
    float *Yall = malloc(sizeof(float) * 3000), *RGBall = malloc(sizeof(float) * 9000);
    sc_image_display(img, &disp, NULL, Yall, RGBall);
    int32_t rw = d.x1 - d.x0, rh = d.y1 - d.y0;
    float *Y = malloc(sizeof(float) * (size_t)rw * rh), *RGB = malloc(sizeof(float) * 3 * (size_t)rw * rh);
    CHECK_OK(sc_session_view_display(s, 0, &d, &disp, NULL, Y, RGB));
    double worst = 0;
    for (int32_t r = 0; r < rh; r++)
        for (int32_t c = 0; c < rw; c++) {
            size_t o = (size_t)r * rw + c, x = (size_t)(d.y0 + r) * 60 + (size_t)(d.x0 + c);
            worst = test_worst(worst, fabs(Y[o] - Yall[x]));
            for (int k = 0; k < 3; k++)
                worst = test_worst(worst, fabs(RGB[3 * o + k] - RGBall[3 * x + k]));
        }
    CHECK(worst == 0);
    sc_rect outside = {50, 40, 61, 50};
    const char *msg = NULL;
    CHECK(sc_session_view_display(s, 0, &outside, &disp, NULL, Y, NULL) == SC_RANGE);
    CHECK(sc_context_error(ctx, &msg) == SC_RANGE && strstr(msg, "not inside"));
    free(Yall), free(RGBall), free(Y), free(RGB);
    sc_image_destroy(img);
    sc_session_destroy(s);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

/* A progress callback that cancels at the first fraction >= at. */
typedef struct cancel_from {
    double at, last;
    int calls, monotone, cancelled;
} cancel_from;

static int on_cancel_from(void *user, double f)
{
    cancel_from *c = user;
    c->calls++;
    if (f < c->last || f < 0 || f > 1)
        c->monotone = 0;
    c->last = f;
    if (f >= c->at && !c->cancelled) {
        c->cancelled = 1;
        return 0;
    }
    return 1;
}

/* Every plane, the coefficients and the statistics of view 0, bit-equal. */
static int session_same(const sc_session *s, const sc_image *ref, const double *coeffs,
                        size_t count)
{
    sc_context *ctx = sc_context_create(NULL);
    int32_t w, h;
    sc_session_view_size(s, 0, &w, &h);
    sc_image *img = NULL;
    CHECK_OK(sc_image_create(ctx, w, h, &img));
    CHECK_OK(sc_session_image(s, img));
    size_t np = (size_t)w * h;
    int same = memcmp(img->tau, ref->tau, np * sizeof(double)) == 0 &&
               memcmp(img->z, ref->z, np * sizeof(double)) == 0 &&
               memcmp(img->normal, ref->normal, 3 * np * sizeof(double)) == 0 &&
               memcmp(img->shade, ref->shade, np * sizeof(double)) == 0 &&
               memcmp(sc_session_coeffs(s), coeffs, count * sizeof(double)) == 0;
    sc_image_destroy(img);
    sc_context_destroy(ctx);
    return same;
}

/* Edits and brushes report progress and cancel: while footprints are
 * added (storeless and from a store) and while the surface is shaded
 * again; a cancelled batch changes nothing (every plane, the coefficients
 * and the dirty record bit-equal), and the session goes on. */
void test_session_edit_progress(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 16, 16, 16, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 25);
    sc_camera *cam = test_oblique_camera(ctx, vol, 64, 56);
    char path[256];
    snprintf(path, sizeof path, "/tmp/splinecast-eprogress-%d.scs", (int)getpid());
    CHECK_OK(sc_preprocess(vol, cam, path, NULL));
    sc_store *st = NULL;
    CHECK_OK(sc_store_open(ctx, path, NULL, &st));
    sc_volume_desc vd;
    sc_volume_get_desc(vol, &vd);
    size_t count = 16 * 16 * 16;
    sc_session_opts so;
    sc_session_opts_init(&so);
    so.shading = 1;
    so.surface.iso = 50;
    const sc_brush brush = {SC_BRUSH_ADD, {8.0, 7.0, 8.5}, 4.0, 40.0};
    for (int kind = 0; kind < 2; kind++) {
        sc_session *s = NULL, *twin = NULL;
        if (kind == 0) {
            CHECK_OK(sc_session_create_storeless(ctx, vol, cam, &so, &s));
            CHECK_OK(sc_session_create_storeless(ctx, vol, cam, &so, &twin));
        } else {
            CHECK_OK(sc_session_create(ctx, st, vd.coeffs, &so, &s));
            CHECK_OK(sc_session_create(ctx, st, vd.coeffs, &so, &twin));
        }
        sc_image *before = NULL;
        CHECK_OK(sc_image_create(ctx, 64, 56, &before));
        double *coeffs = malloc(count * sizeof(double));
        /* a first brush, then its dirty record taken: a cancel must not
         * add to the record either */
        CHECK_OK(sc_session_brush(s, &brush, NULL));
        CHECK_OK(sc_session_brush(twin, &brush, NULL));
        sc_rect none;
        sc_session_take_dirty(s, 0, &none);
        const double cancel_at[2] = {0.2, 0.75}; /* footprints; shading */
        for (int c = 0; c < 2; c++) {
            CHECK_OK(sc_session_image(s, before));
            memcpy(coeffs, sc_session_coeffs(s), count * sizeof(double));
            sc_session_stats st0, st1;
            sc_session_get_stats(s, &st0);
            cancel_from cf = {cancel_at[c], 0, 0, 1, 0};
            sc_session_set_progress(s, on_cancel_from, &cf);
            sc_brush b2 = brush;
            b2.center[0] = 7.0;
            sc_rect dirty = {1, 1, 2, 2};
            CHECK(sc_session_brush(s, &b2, &dirty) == SC_CANCELLED);
            const char *msg = NULL;
            CHECK(sc_context_error(ctx, &msg) == SC_CANCELLED && strstr(msg, "nothing changed"));
            CHECK(cf.cancelled && cf.monotone && cf.calls >= 2);
            CHECK(session_same(s, before, coeffs, count));
            sc_session_get_stats(s, &st1);
            CHECK(st1.edits == st0.edits && st1.coefficients == st0.coefficients);
            sc_rect d;
            sc_session_take_dirty(s, 0, &d);
            CHECK(d.x0 >= d.x1);
        }
        /* uncancelled: rises to 1, and the result is the twin's, edited
         * without any callback */
        cancel_from cf = {2.0, 0, 0, 1, 0};
        sc_session_set_progress(s, on_cancel_from, &cf);
        sc_brush b2 = brush;
        b2.center[0] = 7.0;
        CHECK_OK(sc_session_brush(s, &b2, NULL));
        CHECK(cf.calls >= 4 && cf.monotone && cf.last == 1.0);
        CHECK_OK(sc_session_brush(twin, &b2, NULL));
        CHECK_OK(sc_session_image(twin, before));
        CHECK(session_same(s, before, sc_session_coeffs(twin), count));
        /* a single coefficient with a callback: cancellable too */
        sc_edit one = {SC_EDIT_ADD, 8, 8, 8, 25.0};
        cf = (cancel_from){0.0, 0, 0, 1, 0};
        memcpy(coeffs, sc_session_coeffs(s), count * sizeof(double));
        CHECK(sc_session_edit(s, &one, 1, NULL) == SC_CANCELLED);
        sc_context_error(ctx, NULL);
        CHECK(session_same(s, before, coeffs, count));
        sc_session_set_progress(s, NULL, NULL);
        CHECK_OK(sc_session_edit(s, &one, 1, NULL));
        CHECK_OK(sc_session_edit(twin, &one, 1, NULL));
        CHECK_OK(sc_session_image(twin, before));
        CHECK(session_same(s, before, sc_session_coeffs(twin), count));
        free(coeffs);
        sc_image_destroy(before);
        sc_session_destroy(twin);
        sc_session_destroy(s);
    }
    sc_store_close(st);
    unlink(path);
    /* preprocessing an editable region: its base image reports into the
     * first tenth and can be cancelled there, leaving no file */
    sc_preprocess_opts po;
    sc_preprocess_opts_init(&po);
    po.footprints = SC_FOOTPRINTS_PAGES; /* a page store is what this tests */
    po.has_editable = 1;
    for (int a = 0; a < 3; a++) {
        po.editable_lo[a] = 4;
        po.editable_hi[a] = 12;
    }
    cancel_from cf = {2.0, 0, 0, 1, 0};
    po.progress = on_cancel_from;
    po.progress_user = &cf;
    CHECK_OK(sc_preprocess(vol, cam, path, &po));
    CHECK(cf.calls >= 3 && cf.monotone && cf.last == 1.0);
    unlink(path);
    cf = (cancel_from){0.0, 0, 0, 1, 0};
    CHECK(sc_preprocess(vol, cam, path, &po) == SC_CANCELLED);
    const char *msg = NULL;
    CHECK(sc_context_error(ctx, &msg) == SC_CANCELLED && strstr(msg, "base image"));
    CHECK(cf.last <= 0.1 && access(path, F_OK) != 0);
    char tmpl[300];
    snprintf(tmpl, sizeof tmpl, "splinecast-eprogress-%d.scs.tmp-", (int)getpid());
    CHECK(test_dir_prefix_count("/tmp", tmpl) == 0);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

/* sc_store_render_with: the plain store render's bytes, its own view and
 * a mapped one, progress rising to 1, a cancel that leaves the store
 * usable, and its options struct under the growable-struct rule. */
void test_store_render_progress(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 12, 12, 12, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 26);
    sc_camera *cam = test_oblique_camera(ctx, vol, 48, 40);
    char path[256];
    snprintf(path, sizeof path, "/tmp/splinecast-rprogress-%d.scs", (int)getpid());
    CHECK_OK(sc_preprocess(vol, cam, path, NULL));
    sc_store *st = NULL;
    CHECK_OK(sc_store_open(ctx, path, NULL, &st));
    const double *P = sc_volume_coeffs(vol);
    sc_view_map maps[2];
    sc_view_map_identity(&maps[0]);
    CHECK_OK(sc_view_map_parse(ctx, "-y,x,z", &maps[1]));
    sc_image *ref = NULL, *img = NULL;
    CHECK_OK(sc_image_create(ctx, 48, 40, &ref));
    CHECK_OK(sc_image_create(ctx, 48, 40, &img));
    for (int m = 0; m < 2; m++) {
        CHECK_OK(sc_store_render_view(st, &maps[m], P, 2, ref));
        sc_store_render_opts ro;
        sc_store_render_opts_init(&ro);
        ro.threads = 1;
        ro.map = m ? &maps[1] : NULL;
        cancel_from cf = {2.0, 0, 0, 1, 0};
        ro.progress = on_cancel_from;
        ro.progress_user = &cf;
        CHECK_OK(sc_store_render_with(st, P, &ro, img));
        CHECK(cf.calls >= 2 && cf.monotone && cf.last == 1.0);
        CHECK(memcmp(img->tau, ref->tau, 48 * 40 * sizeof(double)) == 0);
        cf = (cancel_from){0.0, 0, 0, 1, 0};
        CHECK(sc_store_render_with(st, P, &ro, img) == SC_CANCELLED);
        const char *msg = NULL;
        CHECK(sc_context_error(ctx, &msg) == SC_CANCELLED && strstr(msg, "cancelled"));
        CHECK_OK(sc_store_render_with(st, P, m ? &ro : NULL, img)); /* usable */
        CHECK(m || memcmp(img->tau, ref->tau, 48 * 40 * sizeof(double)) == 0);
    }
    sc_store_render_opts big;
    sc_store_render_opts_init(&big);
    big.size = sizeof big + 8;
    CHECK(sc_store_render_with(st, P, &big, img) == SC_UNSUPPORTED);
    sc_context_error(ctx, NULL);
    sc_image_destroy(img);
    sc_image_destroy(ref);
    sc_store_close(st);
    unlink(path);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}
