/* test_scene.c -- scene stores and scene sessions: each patch's store in
 * a scene store is byte for byte the store sc_preprocess writes for it;
 * damage and write faults; a batch over two patches is atomic under read
 * faults (a failure in the second patch rolls back the first); errors
 * name the patch and the caller's element; the multiplicative form agrees
 * with tau.  A separate program: it links the scene layer. */
#include "splinecast_scene.h"
#include "test_util.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>


static char dir[256];

static const char *tpath(const char *name)
{
    static char buf[4][512];
    static int k;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", dir, name);
    return buf[k];
}

/* Two overlapping patches (the second rotated and scaled, orders 4,4,3)
 * and a camera that sees both. */
typedef struct fixture {
    sc_context *ctx;
    sc_scene *scene;
    sc_camera *cam;
} fixture;

static fixture setup(void)
{
    fixture f;
    f.ctx = sc_context_create(NULL);
    f.scene = NULL;
    f.cam = NULL;
    CHECK_OK(sc_scene_create(f.ctx, &f.scene));
    sc_volume *a = test_volume(f.ctx, 12, 11, 10, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 5);
    sc_volume *b = test_volume(f.ctx, 9, 7, 6, 4, 4, 3, SC_DOMAIN_VALID, 0, 100, 6);
    sc_volume_desc d;
    sc_volume_get_desc(a, &d);
    CHECK_OK(sc_scene_add_patch(f.scene, &d, NULL));
    sc_volume_get_desc(b, &d);
    const double c = cos(0.5), s = sin(0.5);
    double pl[12] = {1.5 * c, -2 * s, 0, 3, 1.5 * s, 2 * c, 0, 2, 0, 0, 1, 4};
    memcpy(d.placement, pl, sizeof pl);
    CHECK_OK(sc_scene_add_patch(f.scene, &d, NULL));
    sc_volume_destroy(a);
    sc_volume_destroy(b);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 40, 36);
    cd.dir[0] = 1, cd.dir[1] = 2, cd.dir[2] = 3;
    CHECK_OK(sc_scene_camera(f.scene, &cd, &f.cam));
    return f;
}

static void teardown(fixture *f)
{
    sc_camera_destroy(f->cam);
    sc_scene_destroy(f->scene);
    sc_context_destroy(f->ctx);
}

static uint64_t le64(const unsigned char *p)
{
    uint64_t v = 0;
    for (int i = 7; i >= 0; i--)
        v = v << 8 | p[i];
    return v;
}

static int message_has(sc_context *ctx, const char *what)
{
    const char *msg = NULL;
    sc_context_error(ctx, &msg);
    if (msg && strstr(msg, what))
        return 1;
    fprintf(stderr, "  expected '%s' in '%s'\n", what, msg ? msg : "(none)");
    return 0;
}

/* Each patch's store inside the scene store is exactly the file
 * sc_preprocess writes for that patch and camera. */
static void test_scene_store_embeds_patch_stores(void)
{
    fixture f = setup();
    CHECK_OK(sc_scene_preprocess(f.scene, f.cam, tpath("s.sss"), NULL));
    size_t n = 0;
    unsigned char *all = test_slurp(tpath("s.sss"), &n);
    CHECK(all && n > 64 && memcmp(all, "SPLCSCNS", 8) == 0);
    for (int p = 0; p < 2 && all; p++) {
        CHECK_OK(sc_preprocess(sc_scene_patch(f.scene, p), f.cam, tpath("one.scs"), NULL));
        size_t m = 0;
        unsigned char *one = test_slurp(tpath("one.scs"), &m);
        const unsigned char *e = all + 64 + 48 * p;
        CHECK(le64(e + 40) == m && le64(e + 32) + m <= n);
        CHECK(one && memcmp(all + le64(e + 32), one, m) == 0);
        free(one);
        unlink(tpath("one.scs"));
    }
    sc_scene_store *ss = NULL;
    CHECK_OK(sc_scene_store_open(f.ctx, tpath("s.sss"), NULL, &ss));
    if (ss) {
        CHECK(sc_scene_store_patch_count(ss) == 2);
        CHECK(sc_scene_store_first_coefficient(ss, 1) == 12 * 11 * 10);
        CHECK(sc_scene_store_first_coefficient(ss, 2) == 12 * 11 * 10 + 9 * 7 * 6);
        /* the scene store's render is the sum of its patches' */
        sc_image *img = NULL, *one = NULL;
        CHECK_OK(sc_image_create(f.ctx, 40, 36, &img));
        CHECK_OK(sc_image_create(f.ctx, 40, 36, &one));
        CHECK_OK(sc_scene_store_render(ss, f.scene, 1, img));
        double want[40 * 36] = {0};
        for (int p = 0; p < 2; p++) {
            sc_volume_desc vd;
            sc_volume_get_desc(sc_scene_patch(f.scene, p), &vd);
            CHECK_OK(sc_store_render(sc_scene_store_patch(ss, p), vd.coeffs, 1, one));
            for (int x = 0; x < 40 * 36; x++)
                want[x] += sc_image_tau(one)[x];
        }
        CHECK(memcmp(want, sc_image_tau(img), sizeof want) == 0);
        sc_image_destroy(img);
        sc_image_destroy(one);
        sc_scene_store_close(ss);
    }
    free(all);
    unlink(tpath("s.sss"));
    teardown(&f);
}

/* Damage is SC_FORMAT with a message saying what; a single-volume store
 * is refused as a scene store and the reverse. */
static void test_scene_store_damage(void)
{
    fixture f = setup();
    CHECK_OK(sc_scene_preprocess(f.scene, f.cam, tpath("s.sss"), NULL));
    size_t n = 0;
    unsigned char *good = test_slurp(tpath("s.sss"), &n);
    unsigned char *bad = malloc(n);
    sc_scene_store *ss = NULL;
    struct {
        size_t at;       /* byte to flip, or the length to cut to */
        int cut;
        const char *why;
    } cases[] = {
        {8, 0, "format version"},
        {13, 0, "byte order mark"},
        {70, 0, "header checksum"},
        {0, 0, "not a scene store"},
        {0, 1, "not a scene store"},
        {200, 1, "truncated"},
        {0, 2, "truncated"}, /* the end of the last patch store */
        {0, 3, "(patch 1)"}, /* a page of patch 1 */
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        memcpy(bad, good, n);
        size_t len = n;
        if (cases[c].cut == 1)
            len = cases[c].at;
        else if (cases[c].cut == 2)
            len = n - 10;
        else if (cases[c].cut == 3)
            bad[le64(good + 64 + 48 + 32) + 1100] ^= 0x40; /* inside its first page */
        else
            bad[cases[c].at] ^= 0x5a;
        test_spit(tpath("bad.sss"), bad, len);
        sc_status st = sc_scene_store_open(f.ctx, tpath("bad.sss"), NULL, &ss);
        if (st == SC_OK && cases[c].cut == 3) {
            /* pages are checked when read: the render meets it */
            sc_image *img = NULL;
            CHECK_OK(sc_image_create(f.ctx, 40, 36, &img));
            st = sc_scene_store_render(ss, f.scene, 1, img);
            sc_image_destroy(img);
            sc_scene_store_close(ss);
        }
        ss = NULL;
        CHECK(st == SC_FORMAT);
        CHECK(message_has(f.ctx, cases[c].why));
    }
    CHECK_OK(sc_preprocess(sc_scene_patch(f.scene, 0), f.cam, tpath("one.scs"), NULL));
    CHECK(sc_scene_store_open(f.ctx, tpath("one.scs"), NULL, &ss) == SC_UNSUPPORTED);
    CHECK(message_has(f.ctx, "single volume"));
    sc_store *st1 = NULL;
    CHECK(sc_store_open(f.ctx, tpath("s.sss"), NULL, &st1) == SC_UNSUPPORTED);
    CHECK(message_has(f.ctx, "scene of patches"));
    /* a scene store over other patches */
    CHECK_OK(sc_scene_store_open(f.ctx, tpath("s.sss"), NULL, &ss));
    sc_scene *other = NULL;
    CHECK_OK(sc_scene_create(f.ctx, &other));
    sc_volume_desc vd;
    sc_volume_get_desc(sc_scene_patch(f.scene, 0), &vd);
    CHECK_OK(sc_scene_add_patch(other, &vd, NULL));
    CHECK(sc_scene_store_check(ss, other) == SC_INVALID_ARGUMENT);
    CHECK(message_has(f.ctx, "it has 2 patches, the scene 1"));
    sc_scene_session *s = NULL;
    CHECK(sc_scene_session_create(f.ctx, ss, other, NULL, &s) == SC_INVALID_ARGUMENT && !s);
    sc_scene_destroy(other);
    sc_scene_store_close(ss);
    free(good);
    free(bad);
    unlink(tpath("bad.sss"));
    unlink(tpath("one.scs"));
    unlink(tpath("s.sss"));
    teardown(&f);
}

/* I/O that fails at one call. */
static int calls, fail_at = -1, reads, fail_reads_after = -1;
static int f_open(void *u, const char *p, int m, void **f) { return sc_io_posix()->open(u, p, m, f); }
static int f_read(void *f, void *b, size_t n, uint64_t o)
{
    if (fail_reads_after >= 0 && ++reads > fail_reads_after)
        return EIO;
    return sc_io_posix()->read_at(f, b, n, o);
}
static int f_write(void *f, const void *b, size_t n, uint64_t o)
{
    return ++calls == fail_at ? ENOSPC : sc_io_posix()->write_at(f, b, n, o);
}
static int f_size(void *f, uint64_t *s) { return sc_io_posix()->size(f, s); }
static int f_sync(void *f) { return ++calls == fail_at ? EIO : sc_io_posix()->sync(f); }
static int f_close(void *f) { return sc_io_posix()->close(f); }
static int f_rename(void *u, const char *a, const char *b)
{
    return ++calls == fail_at ? EXDEV : sc_io_posix()->rename(u, a, b);
}
static int f_remove(void *u, const char *p) { return sc_io_posix()->remove(u, p); }
static const sc_io faulty = {SC_IO_VERSION,NULL, f_open, f_read, f_write, f_size, f_sync, f_close, f_rename,
                             f_remove};

/* A write, sync or rename failing at any point leaves the old file as it
 * was and no temporary behind. */
static void test_scene_preprocess_faults(void)
{
    fixture f = setup();
    sc_preprocess_opts po;
    sc_preprocess_opts_init(&po);
    po.footprints = SC_FOOTPRINTS_PAGES; /* a page store is what this tests */
    po.io = &faulty;
    po.threads = 1;
    calls = 0;
    fail_at = -1;
    CHECK_OK(sc_scene_preprocess(f.scene, f.cam, tpath("s.sss"), &po));
    int total = calls;
    size_t n0 = 0;
    unsigned char *before = test_slurp(tpath("s.sss"), &n0);
    CHECK(total > 4);
    int failed = 0;
    for (int at = 1; at <= total; at++) {
        calls = 0;
        fail_at = at;
        sc_status st = sc_scene_preprocess(f.scene, f.cam, tpath("s.sss"), &po);
        failed += st != SC_OK;
        CHECK(st == SC_IO);
        size_t n1 = 0;
        unsigned char *after = test_slurp(tpath("s.sss"), &n1);
        CHECK(after && n1 == n0 && memcmp(before, after, n0) == 0);
        CHECK(test_dir_entries(dir) == 1);
        free(after);
    }
    fail_at = -1;
    CHECK(failed == total);
    fprintf(stderr, "  %d injected write faults, the old store intact each time\n", failed);
    free(before);
    unlink(tpath("s.sss"));
    teardown(&f);
}

/* A batch over both patches is refused whole (naming the patch and the
 * caller's element), and a read failure in the second patch's part puts
 * back the first's pixels. */
static void test_scene_session_atomic(void)
{
    fixture f = setup();
    sc_preprocess_opts po;
    sc_preprocess_opts_init(&po);
    po.footprints = SC_FOOTPRINTS_PAGES; /* a page store is what this tests */
    po.brick = 2; /* many small pages: a batch reads several */
    CHECK_OK(sc_scene_preprocess(f.scene, f.cam, tpath("s.sss"), &po));
    sc_store_open_opts oo;
    sc_store_open_opts_init(&oo);
    oo.io = &faulty;
    oo.mem_budget = 60000; /* a few pages per patch: batches must read */
    sc_scene_store *ss = NULL;
    sc_scene_session *s = NULL;
    CHECK_OK(sc_scene_store_open(f.ctx, tpath("s.sss"), &oo, &ss));
    if (ss)
        CHECK_OK(sc_scene_session_create(f.ctx, ss, f.scene, NULL, &s));
    if (!s) {
        sc_scene_store_close(ss);
        teardown(&f);
        return;
    }
    size_t np = 40 * 36, n0 = 0, n1 = 0;
    const double *c0 = sc_scene_session_coeffs(s, 0, &n0), *c1 = sc_scene_session_coeffs(s, 1, &n1);
    double *k0 = malloc(n0 * sizeof *k0), *k1 = malloc(n1 * sizeof *k1);
    memcpy(k0, c0, n0 * sizeof *k0);
    memcpy(k1, c1, n1 * sizeof *k1);
    sc_image *a = NULL, *b = NULL;
    CHECK_OK(sc_image_create(f.ctx, 40, 36, &a));
    CHECK_OK(sc_image_create(f.ctx, 40, 36, &b));
    CHECK_OK(sc_scene_session_image(s, a));
    sc_scene_edit bad[4] = {{SC_EDIT_SET, 0, 3, 3, 3, 10}, {SC_EDIT_ADD, 1, 2, 2, 2, 5},
                            {SC_EDIT_SET, 0, 4, 4, 4, 1}, {SC_EDIT_SET, 1, 9, 0, 0, 1}};
    CHECK(sc_scene_session_edit(s, bad, 4, NULL) == SC_RANGE);
    CHECK(message_has(f.ctx, "patch 1: edit 3: coefficient (9, 0, 0) is outside the 9x7x6"));
    bad[3].patch = 2;
    CHECK(sc_scene_session_edit(s, bad, 4, NULL) == SC_RANGE);
    CHECK(message_has(f.ctx, "edit 3: patch 2 of a scene of 2 patches"));
    /* patch 0 first, then patch 1's part across many pages */
    sc_scene_edit big[40];
    big[0] = (sc_scene_edit){SC_EDIT_ADD, 0, 5, 5, 5, 30};
    for (int x = 1; x < 40; x++)
        big[x] = (sc_scene_edit){SC_EDIT_ADD, 1, x % 9, (x / 3) % 7, (x * 5) % 6, 20};
    int rolled = 0, crossed = 0;
    for (int after = 0; after < 40; after++) {
        sc_session_stats st0, st1;
        sc_scene_session_get_stats(s, &st0);
        reads = 0;
        fail_reads_after = after;
        sc_status st = sc_scene_session_edit(s, big, 40, NULL);
        fail_reads_after = -1;
        if (st == SC_OK)
            break;
        CHECK(st == SC_IO);
        sc_scene_session_get_stats(s, &st1);
        crossed += st1.entries > st0.entries && message_has(f.ctx, "patch 1:");
        rolled++;
        CHECK(memcmp(k0, c0, n0 * sizeof *k0) == 0 && memcmp(k1, c1, n1 * sizeof *k1) == 0);
        CHECK_OK(sc_scene_session_image(s, b));
        CHECK(memcmp(sc_image_tau(a), sc_image_tau(b), np * sizeof(double)) == 0);
    }
    fprintf(stderr, "  %d failed batches rolled back, %d of them after patch 0's part\n", rolled,
            crossed);
    CHECK(rolled > 2 && crossed > 0);
    /* the batch went through at last: the image equals a full render of
     * the new coefficients from the same store */
    CHECK(c0[5 * 11 * 10 + 5 * 10 + 5] == k0[5 * 11 * 10 + 5 * 10 + 5] + 30);
    sc_scene *now = NULL;
    sc_image *full = NULL;
    CHECK_OK(sc_scene_create(f.ctx, &now));
    for (int p = 0; p < 2; p++) {
        sc_volume_desc vd;
        sc_volume_get_desc(sc_scene_patch(f.scene, p), &vd);
        vd.coeffs = sc_scene_session_coeffs(s, p, NULL);
        CHECK_OK(sc_scene_add_patch(now, &vd, NULL));
    }
    CHECK_OK(sc_image_create(f.ctx, 40, 36, &full));
    CHECK_OK(sc_scene_store_render(ss, now, 1, full));
    CHECK_OK(sc_scene_session_image(s, b));
    double mx = 0, err = 0;
    for (size_t x = 0; x < np; x++) {
        mx = test_worst(mx, sc_image_tau(full)[x]);
        err = test_worst(err, fabs(sc_image_tau(full)[x] - sc_image_tau(b)[x]));
    }
    CHECK(mx > 100 && err <= 1e-12 * mx);
    sc_image_destroy(full);
    sc_scene_destroy(now);
    sc_scene_session_destroy(s);
    sc_scene_store_close(ss);
    free(k0);
    free(k1);
    sc_image_destroy(a);
    sc_image_destroy(b);
    unlink(tpath("s.sss"));
    teardown(&f);
}

/* Storeless scene sessions: the literal Eq. 14 (T multiplied per patch
 * into one plane) agrees with the tau form, and both with a direct scene
 * render after edits and brushes on both patches. */
static void test_scene_session_modes(void)
{
    fixture f = setup();
    sc_session_opts o;
    sc_session_opts_init(&o);
    sc_scene_session *st = NULL, *mu = NULL, *tb = NULL;
    /* tb takes interior footprints from tables (the default); st and mu
     * integrate every footprint exactly */
    CHECK_OK(sc_scene_session_create_storeless(f.ctx, f.scene, f.cam, &o, &tb));
    o.table_nodes = -1;
    CHECK_OK(sc_scene_session_create_storeless(f.ctx, f.scene, f.cam, &o, &st));
    o.mode = SC_UPDATE_MULTIPLICATIVE;
    o.sigma = 0.01;
    CHECK_OK(sc_scene_session_create_storeless(f.ctx, f.scene, f.cam, &o, &mu));
    if (!st || !mu || !tb) {
        sc_scene_session_destroy(st);
        sc_scene_session_destroy(mu);
        sc_scene_session_destroy(tb);
        teardown(&f);
        return;
    }
    unsigned long long seed = 9;
    for (int e = 0; e < 30; e++) {
        sc_scene_edit ed = {e % 2 ? SC_EDIT_ADD : SC_EDIT_SET, e % 2, (int)(test_rand(&seed) * 6),
                            (int)(test_rand(&seed) * 6), (int)(test_rand(&seed) * 6),
                            test_rand(&seed) * 50};
        CHECK_OK(sc_scene_session_edit(st, &ed, 1, NULL));
        CHECK_OK(sc_scene_session_edit(mu, &ed, 1, NULL));
        CHECK_OK(sc_scene_session_edit(tb, &ed, 1, NULL));
        sc_brush br = {SC_BRUSH_ADD, {4 + test_rand(&seed) * 6, 4 + test_rand(&seed) * 6, 5}, 3,
                       20};
        CHECK_OK(sc_scene_session_brush(st, &br, NULL));
        CHECK_OK(sc_scene_session_brush(mu, &br, NULL));
        CHECK_OK(sc_scene_session_brush(tb, &br, NULL));
    }
    sc_image *a = NULL, *b = NULL, *d = NULL;
    CHECK_OK(sc_image_create(f.ctx, 40, 36, &a));
    CHECK_OK(sc_image_create(f.ctx, 40, 36, &b));
    CHECK_OK(sc_image_create(f.ctx, 40, 36, &d));
    CHECK_OK(sc_scene_session_image(st, a));
    CHECK_OK(sc_scene_session_image(mu, b));
    /* the edited scene, rendered directly */
    sc_scene *now = NULL;
    CHECK_OK(sc_scene_create(f.ctx, &now));
    for (int p = 0; p < 2; p++) {
        sc_volume_desc vd;
        sc_volume_get_desc(sc_scene_patch(f.scene, p), &vd);
        vd.coeffs = sc_scene_session_coeffs(st, p, NULL);
        CHECK_OK(sc_scene_add_patch(now, &vd, NULL));
    }
    CHECK_OK(sc_scene_render(now, f.cam, NULL, SC_RAY_SETUP_PLAIN, d));
    double mx = 0, e_tau = 0, e_mul = 0;
    for (int x = 0; x < 40 * 36; x++) {
        mx = test_worst(mx, sc_image_tau(d)[x]);
        e_tau = test_worst(e_tau, fabs(sc_image_tau(a)[x] - sc_image_tau(d)[x]));
        e_mul = test_worst(e_mul, fabs(sc_image_tau(b)[x] - sc_image_tau(d)[x]));
    }
    fprintf(stderr, "  after 60 edits: tau form %.2g, multiplicative %.2g of max tau %.4g\n",
            e_tau / mx, e_mul / mx, mx);
    CHECK(mx > 100 && e_tau <= 1e-12 * mx && e_mul <= 1e-9 * mx);
    {
        sc_image *t = NULL;
        CHECK_OK(sc_image_create(f.ctx, 40, 36, &t));
        CHECK_OK(sc_scene_session_image(tb, t));
        double e_tab = 0;
        for (int x = 0; x < 40 * 36; x++)
            e_tab = test_worst(e_tab, fabs(sc_image_tau(t)[x] - sc_image_tau(d)[x]));
        fprintf(stderr, "  with footprint tables: %.2g of max tau\n", e_tab / mx);
        CHECK(e_tab <= 1e-9 * mx && e_tab > 0);
        sc_image_destroy(t);
    }
    sc_scene_session_destroy(tb);
    sc_session_stats ss;
    sc_scene_session_get_stats(st, &ss);
    CHECK(ss.edits == 60 && ss.coefficients > 60);
    sc_scene_destroy(now);
    sc_image_destroy(a);
    sc_image_destroy(b);
    sc_image_destroy(d);
    sc_scene_session_destroy(st);
    sc_scene_session_destroy(mu);
    teardown(&f);
}

/* A shaded scene session's dirty rectangles cover every pixel that changed
 * (tau, z, shade), for edits of either patch and brushes reaching both. */
static void test_scene_session_dirty(void)
{
    fixture f = setup();
    sc_session_opts o;
    sc_session_opts_init(&o);
    o.shading = 1;
    o.surface.iso = 50;
    sc_scene_session *s = NULL;
    CHECK_OK(sc_scene_session_create_storeless(f.ctx, f.scene, f.cam, &o, &s));
    sc_image *a = NULL, *b = NULL;
    CHECK_OK(sc_image_create(f.ctx, 40, 36, &a));
    CHECK_OK(sc_image_create(f.ctx, 40, 36, &b));
    unsigned long long seed = 12;
    int changed = 0, outside = 0;
    for (int e = 0; s && e < 24; e++) {
        CHECK_OK(sc_scene_session_image(s, a));
        sc_rect r;
        if (e % 3 == 2) {
            sc_brush br = {SC_BRUSH_ADD, {4 + test_rand(&seed) * 6, 4 + test_rand(&seed) * 6, 5},
                           3, 25};
            CHECK_OK(sc_scene_session_brush(s, &br, &r));
        } else {
            sc_scene_edit ed = {SC_EDIT_ADD, e % 2, (int)(test_rand(&seed) * 6),
                                (int)(test_rand(&seed) * 6), (int)(test_rand(&seed) * 6),
                                60 * test_rand(&seed) - 20};
            CHECK_OK(sc_scene_session_edit(s, &ed, 1, &r));
        }
        CHECK_OK(sc_scene_session_image(s, b));
        const double *pa[3] = {sc_image_tau(a), sc_image_z(a), sc_image_shade(a)};
        const double *pb[3] = {sc_image_tau(b), sc_image_z(b), sc_image_shade(b)};
        for (int y = 0; y < 36; y++)
            for (int x = 0; x < 40; x++)
                for (int k = 0; k < 3; k++)
                    if (pa[k][y * 40 + x] != pb[k][y * 40 + x]) {
                        changed++;
                        outside += x < r.x0 || x >= r.x1 || y < r.y0 || y >= r.y1;
                    }
    }
    CHECK(changed > 100 && outside == 0);
    sc_image_destroy(a);
    sc_image_destroy(b);
    sc_scene_session_destroy(s);
    teardown(&f);
}

/* The chord of world ray o + s d (s >= smin) through patch vol's domain,
 * by slab clipping in its parametric space (the test's own). */
static int chord_of(const sc_volume *vol, const double o[3], const double d[3], double smin,
                    double *s0, double *s1)
{
    sc_volume_desc vd;
    sc_volume_get_desc(vol, &vd);
    /* p = A^-1 (x - b) by Cramer's rule */
    const double *m = vd.placement;
    double A[9] = {m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]};
    double det = A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) +
                 A[2] * (A[3] * A[7] - A[4] * A[6]);
    double inv[9] = {(A[4] * A[8] - A[5] * A[7]) / det, (A[2] * A[7] - A[1] * A[8]) / det,
                     (A[1] * A[5] - A[2] * A[4]) / det, (A[5] * A[6] - A[3] * A[8]) / det,
                     (A[0] * A[8] - A[2] * A[6]) / det, (A[2] * A[3] - A[0] * A[5]) / det,
                     (A[3] * A[7] - A[4] * A[6]) / det, (A[1] * A[6] - A[0] * A[7]) / det,
                     (A[0] * A[4] - A[1] * A[3]) / det};
    double rel[3] = {o[0] - m[3], o[1] - m[7], o[2] - m[11]}, p0[3], dp[3];
    for (int r = 0; r < 3; r++) {
        p0[r] = inv[3 * r] * rel[0] + inv[3 * r + 1] * rel[1] + inv[3 * r + 2] * rel[2];
        dp[r] = inv[3 * r] * d[0] + inv[3 * r + 1] * d[1] + inv[3 * r + 2] * d[2];
    }
    double a = smin, b = INFINITY;
    for (int k = 0; k < 3; k++) {
        double plo = vd.order[k] - 1, phi = vd.dims[k]; /* the valid domain */
        if (dp[k] == 0) {
            if (p0[k] < plo || p0[k] > phi)
                return 0;
            continue;
        }
        double t1 = (plo - p0[k]) / dp[k], t2 = (phi - p0[k]) / dp[k];
        a = fmax(a, fmin(t1, t2));
        b = fmin(b, fmax(t1, t2));
    }
    *s0 = a;
    *s1 = b;
    return b > a;
}

/* sc_scene_ray_intervals: every patch a ray crosses, its exact chord,
 * sorted by entry, the same for both ray set-ups; SC_RANGE when the
 * output is too small. */
static void test_scene_ray_intervals(void)
{
    fixture f = setup();
    unsigned long long rs = 9;
    int crossed = 0;
    for (int it = 0; it < 200; it++) {
        double o[3] = {5 + 5 * test_rand(&rs), 9.8 + 0.8 * test_rand(&rs), -30}; /* A and B overlap */
        double d[3] = {0.04 * (test_rand(&rs) - 0.5), 0.04 * (test_rand(&rs) - 0.5), 1};
        double dl = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        for (int a = 0; a < 3; a++) /* s is world arc length: a unit direction */
            d[a] /= dl;
        double smin = it % 2 ? -INFINITY : 20 + 20 * test_rand(&rs);
        for (int setup = 0; setup < 2; setup++) {
            sc_ray_setup rsu = setup ? SC_RAY_SETUP_EMBREE : SC_RAY_SETUP_PLAIN;
            sc_scene_interval iv[4];
            size_t n = 0;
            sc_status st = sc_scene_ray_intervals(f.scene, o, d, smin, rsu, iv, 4, &n);
            if (st == SC_UNSUPPORTED && setup == 1) { /* built without Embree */
                sc_context_error(f.ctx, NULL);
                continue;
            }
            CHECK_OK(st);
            size_t want = 0;
            for (int p = 0; p < 2; p++) {
                double s0, s1;
                if (!chord_of(sc_scene_patch(f.scene, p), o, d, smin, &s0, &s1))
                    continue;
                want++;
                int found = 0;
                for (size_t k = 0; k < n; k++)
                    if (iv[k].patch == p) {
                        found = 1;
                        CHECK_CLOSE(iv[k].s0, s0, 1e-9, 1e-9);
                        CHECK_CLOSE(iv[k].s1, s1, 1e-9, 1e-9);
                    }
                CHECK(found);
            }
            CHECK(n == want);
            for (size_t k = 1; k < n; k++)
                CHECK(iv[k - 1].s0 <= iv[k].s0);
            crossed += n == 2;
            if (n == 2) {
                size_t m = 0;
                CHECK(sc_scene_ray_intervals(f.scene, o, d, smin, rsu, iv, 1, &m) == SC_RANGE);
                CHECK(m == 2);
                sc_context_error(f.ctx, NULL);
            }
        }
    }
    fprintf(stderr, "  ray intervals: %d of 400 rays crossed both patches\n", crossed);
    CHECK(crossed > 10); /* rays through both patches were tried */
    teardown(&f);
}

static int scene_progress(void *user, double f)
{
    double *last = user; /* last[0]: the fraction; last[1]: calls; last[2]: cancel at */
    if (f < last[0])
        last[0] = 2; /* not monotone: never 1 again */
    else
        last[0] = f;
    last[1] += 1;
    return last[1] != last[2];
}

/* Scene renders report progress (rising to 1) and stop when asked, like
 * direct renders: the same pool runs them. */
static void test_scene_render_progress_and_cancel(void)
{
    fixture f = setup();
    sc_camera_info ci;
    sc_camera_get_info(f.cam, &ci);
    sc_image *img = NULL;
    CHECK_OK(sc_image_create(f.ctx, ci.width, ci.height, &img));
    sc_render_opts ro;
    sc_render_opts_init(&ro);
    ro.threads = 2;
    double log[3] = {0, 0, -1};
    ro.progress = scene_progress;
    ro.progress_user = log;
    CHECK_OK(sc_scene_render(f.scene, f.cam, &ro, SC_RAY_SETUP_PLAIN, img));
    CHECK(log[0] == 1.0 && log[1] >= 2);
    /* cancel at the first report: the caller reports after its first turn
     * whichever thread took the rows (at a later one, a loaded machine may
     * have let a worker finish them all: the render would end first) */
    double cancel[3] = {0, 0, 1};
    ro.progress_user = cancel;
    CHECK(sc_scene_render(f.scene, f.cam, &ro, SC_RAY_SETUP_PLAIN, img) == SC_CANCELLED);
    const char *msg = NULL;
    CHECK(sc_context_error(f.ctx, &msg) == SC_CANCELLED && strstr(msg, "scene render"));
    /* a scene store render: the plain one's bytes, progress to 1, cancel */
    CHECK_OK(sc_scene_preprocess(f.scene, f.cam, tpath("p.sss"), NULL));
    sc_scene_store *ss = NULL;
    CHECK_OK(sc_scene_store_open(f.ctx, tpath("p.sss"), NULL, &ss));
    sc_image *ref = NULL;
    CHECK_OK(sc_image_create(f.ctx, ci.width, ci.height, &ref));
    CHECK_OK(sc_scene_store_render(ss, f.scene, 2, ref));
    sc_store_render_opts so;
    sc_store_render_opts_init(&so);
    so.progress = scene_progress;
    double slog[3] = {0, 0, -1};
    so.progress_user = slog;
    CHECK_OK(sc_scene_store_render_with(ss, f.scene, &so, img));
    CHECK(slog[0] == 1.0 && slog[1] >= 2);
    CHECK(memcmp(sc_image_tau(img), sc_image_tau(ref), sizeof(double) * (size_t)ci.width * ci.height) == 0);
    double scancel[3] = {0, 0, 1};
    so.progress_user = scancel;
    CHECK(sc_scene_store_render_with(ss, f.scene, &so, img) == SC_CANCELLED);
    sc_context_error(f.ctx, NULL);
    sc_view_map m;
    sc_view_map_identity(&m);
    so.map = &m;
    CHECK(sc_scene_store_render_with(ss, f.scene, &so, img) == SC_UNSUPPORTED);
    sc_context_error(f.ctx, NULL);
    sc_scene_store_close(ss);
    sc_image_destroy(ref);
    sc_image_destroy(img);
    teardown(&f);
}

/* Scene session edits report through one progress over every patch and
 * cancel at any point (a patch's footprints, or its shading after an
 * earlier patch is already shaded), changing no patch. */
static int scene_cancel_from(void *user, double f)
{
    double *c = user; /* c[0]: cancel at; c[1]: last; c[2]: 0 until cancelled; c[3]: monotone */
    if (f < c[1])
        c[3] = 0;
    c[1] = f;
    if (f >= c[0] && c[2] == 0) {
        c[2] = 1;
        return 0;
    }
    return 1;
}

static void test_scene_session_edit_progress(void)
{
    fixture f = setup();
    sc_session_opts so;
    sc_session_opts_init(&so);
    so.shading = 1;
    so.surface.iso = 50;
    sc_scene_session *s = NULL, *twin = NULL;
    CHECK_OK(sc_scene_session_create_storeless(f.ctx, f.scene, f.cam, &so, &s));
    CHECK_OK(sc_scene_session_create_storeless(f.ctx, f.scene, f.cam, &so, &twin));
    sc_image *ref = NULL, *now = NULL;
    CHECK_OK(sc_image_create(f.ctx, 40, 36, &ref));
    CHECK_OK(sc_image_create(f.ctx, 40, 36, &now));
    CHECK_OK(sc_scene_session_image(s, ref));
    size_t np = 40 * 36, n0 = 0, n1 = 0;
    const double *c0 = sc_scene_session_coeffs(s, 0, &n0), *c1 = sc_scene_session_coeffs(s, 1, &n1);
    double *k0 = malloc(n0 * sizeof *k0), *k1 = malloc(n1 * sizeof *k1);
    memcpy(k0, c0, n0 * sizeof *k0);
    memcpy(k1, c1, n1 * sizeof *k1);
    sc_scene_edit ed[30];
    for (int x = 0; x < 30; x++)
        ed[x] = (sc_scene_edit){SC_EDIT_ADD, x % 2, 2 + x % 5, 2 + (x / 5) % 5, 2 + x % 3, 35};
    const double at[4] = {0.1, 0.4, 0.6, 0.9}; /* footprints of 0, of 1; shading of 0, of 1 */
    for (int c = 0; c < 4; c++) {
        double cf[4] = {at[c], 0, 0, 1};
        sc_scene_session_set_progress(s, scene_cancel_from, cf);
        CHECK(sc_scene_session_edit(s, ed, 30, NULL) == SC_CANCELLED);
        CHECK(cf[2] == 1 && cf[3] == 1);
        CHECK(message_has(f.ctx, "cancelled"));
        CHECK(memcmp(k0, c0, n0 * sizeof *k0) == 0 && memcmp(k1, c1, n1 * sizeof *k1) == 0);
        CHECK_OK(sc_scene_session_image(s, now));
        CHECK(memcmp(sc_image_tau(ref), sc_image_tau(now), np * sizeof(double)) == 0);
        CHECK(memcmp(sc_image_z(ref), sc_image_z(now), np * sizeof(double)) == 0);
        CHECK(memcmp(sc_image_shade(ref), sc_image_shade(now), np * sizeof(double)) == 0);
    }
    double cf[4] = {2.0, 0, 0, 1};
    sc_scene_session_set_progress(s, scene_cancel_from, cf);
    CHECK_OK(sc_scene_session_edit(s, ed, 30, NULL));
    CHECK(cf[1] == 1.0 && cf[3] == 1);
    CHECK_OK(sc_scene_session_edit(twin, ed, 30, NULL));
    CHECK_OK(sc_scene_session_image(s, now));
    CHECK_OK(sc_scene_session_image(twin, ref));
    CHECK(memcmp(sc_image_tau(ref), sc_image_tau(now), np * sizeof(double)) == 0);
    CHECK(memcmp(sc_image_shade(ref), sc_image_shade(now), np * sizeof(double)) == 0);
    free(k0);
    free(k1);
    sc_image_destroy(ref);
    sc_image_destroy(now);
    sc_scene_session_destroy(twin);
    sc_scene_session_destroy(s);
    teardown(&f);
}

/* test_scene_color.c */
void test_scene_color_closed_form(void);
void test_scene_color_split_volume(void);
void test_scene_color_one_patch(void);
void test_scene_color_refusals(void);
void test_scene_color_overlap_closed_form(void);
void test_scene_color_overlap_sum(void);
void test_scene_color_patch_colors(void);
/* test_scene_session_color.c */
void test_scene_session_color(void);

int main(void)
{
    snprintf(dir, sizeof dir, "/tmp/splinecast-scene-XXXXXX");
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 1;
    }
    struct {
        const char *name;
        void (*fn)(void);
    } tests[] = {
        {"scene_store_embeds_patch_stores", test_scene_store_embeds_patch_stores},
        {"scene_store_damage", test_scene_store_damage},
        {"scene_session_edit_progress", test_scene_session_edit_progress},
        {"scene_preprocess_faults", test_scene_preprocess_faults},
        {"scene_session_atomic", test_scene_session_atomic},
        {"scene_session_modes", test_scene_session_modes},
        {"scene_ray_intervals", test_scene_ray_intervals},
        {"scene_render_progress_and_cancel", test_scene_render_progress_and_cancel},
        {"scene_session_dirty", test_scene_session_dirty},
        {"scene_color_closed_form", test_scene_color_closed_form},
        {"scene_color_split_volume", test_scene_color_split_volume},
        {"scene_color_one_patch", test_scene_color_one_patch},
        {"scene_color_refusals", test_scene_color_refusals},
        {"scene_color_overlap_closed_form", test_scene_color_overlap_closed_form},
        {"scene_color_overlap_sum", test_scene_color_overlap_sum},
        {"scene_color_patch_colors", test_scene_color_patch_colors},
        {"scene_session_color", test_scene_session_color},
    };
    int failed = 0;
    for (size_t t = 0; t < sizeof tests / sizeof tests[0]; t++) {
        int before = test_failures;
        tests[t].fn();
        int ok = test_failures == before;
        printf("%s %s\n", ok ? "ok  " : "FAIL", tests[t].name);
        failed += !ok;
    }
    rmdir(dir);
    printf("%d failed\n", failed);
    return failed ? 1 : 0;
}
