/* test_session.c -- sculpting sessions: incremental equals full render
 * after many edits, incremental shading equals a full shaded render, the
 * multiplicative form's underflow, brush semantics, atomic rejection and
 * rollback, storeless vs store-backed. */
#include "splinecast_session.h"
#include "test_list.h"
#include "test_util.h"

#include <errno.h>
#include <math.h>
#include <string.h>
#include <unistd.h>

typedef struct fixture {
    sc_context *ctx;
    sc_volume *vol;
    sc_camera *cam;
    sc_store *store;
    char path[256];
    int w, h;
} fixture;

static fixture setup(int n, int w, int h, double lo, unsigned long long seed, int editable,
                     const sc_io *io, size_t budget)
{
    fixture f;
    memset(&f, 0, sizeof f);
    f.ctx = sc_context_create(NULL);
    f.vol = test_volume(f.ctx, n, n + 1, n - 1, 4, 4, 4, SC_DOMAIN_VALID, lo, 100, seed);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, w, h);
    cd.dir[0] = 1, cd.dir[1] = 2, cd.dir[2] = 3;
    CHECK_OK(sc_camera_create(f.ctx, &cd, f.vol, &f.cam));
    snprintf(f.path, sizeof f.path, "/tmp/splinecast-session-%d-%llu.scs", (int)getpid(), seed);
    sc_preprocess_opts po;
    sc_preprocess_opts_init(&po);
    po.footprints = SC_FOOTPRINTS_PAGES; /* a page store is what this tests */
    po.brick = 4;
    if (editable) {
        po.has_editable = 1;
        for (int a = 0; a < 3; a++) {
            po.editable_lo[a] = 2;
            po.editable_hi[a] = n - 3;
        }
    }
    CHECK_OK(sc_preprocess(f.vol, f.cam, f.path, &po));
    sc_store_open_opts oo;
    sc_store_open_opts_init(&oo);
    oo.io = io;
    if (budget)
        oo.mem_budget = budget;
    CHECK_OK(sc_store_open(f.ctx, f.path, &oo, &f.store));
    f.w = w;
    f.h = h;
    return f;
}

static void teardown(fixture *f)
{
    sc_store_close(f->store);
    sc_camera_destroy(f->cam);
    sc_volume_destroy(f->vol);
    sc_context_destroy(f->ctx);
    unlink(f->path);
}

/* max over pixels of |a - b| / (scale), scale = max |b| over the image */
static sc_edit random_edit(unsigned long long *rs, const int n[3])
{
    sc_edit e;
    e.op = test_rand(rs) < 0.5 ? SC_EDIT_SET : SC_EDIT_ADD;
    e.i = (int32_t)(n[0] * test_rand(rs));
    e.j = (int32_t)(n[1] * test_rand(rs));
    e.k = (int32_t)(n[2] * test_rand(rs));
    e.value = e.op == SC_EDIT_SET ? 100 * test_rand(rs) : 40 * (test_rand(rs) - 0.5);
    return e;
}

/* 10^4 random edits (single, batches, brushes): the incremental tau
 * equals a fresh full render from the same store to 1e-9. */
void test_session_incremental_equals_full(void)
{
    fixture f = setup(12, 48, 40, 0, 41, 0, NULL, 0);
    sc_session *s = NULL;
    CHECK_OK(sc_session_create(f.ctx, f.store, sc_volume_coeffs(f.vol), NULL, &s));
    if (!s) {
        teardown(&f);
        return;
    }
    unsigned long long rs = 99;
    int n[3] = {12, 13, 11};
    int count = 0;
    while (count < 10000) {
        double u = test_rand(&rs);
        if (u < 0.8) {
            sc_edit e = random_edit(&rs, n);
            sc_rect r;
            CHECK_OK(sc_session_edit(s, &e, 1, &r));
            count++;
        } else if (u < 0.95) {
            sc_edit b[16];
            int m = 1 + (int)(15 * test_rand(&rs));
            for (int x = 0; x < m; x++)
                b[x] = random_edit(&rs, n);
            CHECK_OK(sc_session_edit(s, b, (size_t)m, NULL));
            count += m;
        } else {
            sc_brush br = {(sc_brush_op)(int)(4 * test_rand(&rs)),
                           {3 + 10 * test_rand(&rs), 3 + 10 * test_rand(&rs), 3 + 9 * test_rand(&rs)},
                           1 + 3 * test_rand(&rs), 0};
            br.amount = br.op == SC_BRUSH_SMOOTH ? test_rand(&rs) : 60 * test_rand(&rs);
            CHECK_OK(sc_session_brush(s, &br, NULL));
            count++;
        }
    }
    sc_image *inc = NULL, *full = NULL;
    CHECK_OK(sc_image_create(f.ctx, f.w, f.h, &inc));
    CHECK_OK(sc_image_create(f.ctx, f.w, f.h, &full));
    CHECK_OK(sc_session_image(s, inc));
    CHECK_OK(sc_store_render(f.store, sc_session_coeffs(s), 1, full));
    double d = test_rel_diff(sc_image_tau(inc), sc_image_tau(full), (size_t)f.w * f.h);
    fprintf(stderr, "  10^4 edits: max |tau_inc - tau_full| / max tau = %.3g\n", d);
    CHECK(d < 1e-9);
    sc_session_stats st;
    sc_session_get_stats(s, &st);
    fprintf(stderr, "  %llu calls changed something, %llu entries updated\n",
            (unsigned long long)st.edits, (unsigned long long)st.entries);
    CHECK(st.edits > 4000 && st.entries > 100000);
    sc_image_destroy(inc);
    sc_image_destroy(full);
    sc_session_destroy(s);
    teardown(&f);
}

/* With shading: after random brushes, z, normals and shade equal a full
 * shaded render of the edited coefficients. */
void test_session_shading_incremental(void)
{
    fixture f = setup(14, 56, 48, 0, 43, 0, NULL, 0);
    sc_session_opts so;
    sc_session_opts_init(&so);
    so.shading = 1;
    so.surface.iso = 55;
    sc_session *s = NULL;
    CHECK_OK(sc_session_create(f.ctx, f.store, sc_volume_coeffs(f.vol), &so, &s));
    unsigned long long rs = 5;
    sc_image *inc = NULL, *full = NULL;
    CHECK_OK(sc_image_create(f.ctx, f.w, f.h, &inc));
    CHECK_OK(sc_image_create(f.ctx, f.w, f.h, &full));
    size_t np = (size_t)f.w * f.h;
    int z_bad = 0, n_bad = 0, hits = 0;
    for (int it = 0; it < 60; it++) {
        sc_brush br = {(sc_brush_op)(int)(4 * test_rand(&rs)),
                       {3 + 10 * test_rand(&rs), 3 + 11 * test_rand(&rs), 3 + 9 * test_rand(&rs)},
                       1.5 + 3 * test_rand(&rs), 0};
        br.amount = br.op == SC_BRUSH_SMOOTH ? test_rand(&rs) : 80 * test_rand(&rs);
        if (br.op == SC_BRUSH_SET)
            br.amount = 100 * test_rand(&rs);
        CHECK_OK(sc_session_brush(s, &br, NULL));
        if (it % 20 != 19 && getenv("SC_DEBUG_EVERY") == NULL)
            continue;
        CHECK_OK(sc_session_image(s, inc));
        sc_volume_desc vd;
        sc_volume_get_desc(f.vol, &vd);
        vd.coeffs = sc_session_coeffs(s);
        vd.copy_coeffs = 0;
        sc_volume *v2 = NULL;
        CHECK_OK(sc_volume_create(f.ctx, &vd, &v2));
        sc_render_opts ro;
        sc_render_opts_init(&ro);
        ro.shading = 1;
        ro.surface.iso = 55;
        CHECK_OK(sc_render(v2, f.cam, &ro, full));
        for (size_t p = 0; p < np; p++) {
            double za = sc_image_z(inc)[p], zb = sc_image_z(full)[p];
            if (isinf(zb)) {
                z_bad += !isinf(za);
                continue;
            }
            hits++;
            if (!(fabs(za - zb) <= 1e-9 * (1 + fabs(zb)))) {
                if (z_bad < 5)
                    fprintf(stderr, "  pixel %zu: z %.17g vs full %.17g\n", p, za, zb);
                z_bad++;
            }
            int bad = 0;
            for (int a = 0; a < 3; a++)
                bad |= !(fabs(sc_image_normal(inc)[3 * p + a] - sc_image_normal(full)[3 * p + a]) <= 1e-9);
            bad |= !(fabs(sc_image_shade(inc)[p] - sc_image_shade(full)[p]) <= 1e-9);
            if (bad && n_bad < 3)
                fprintf(stderr, "  pixel %zu: normal (%g %g %g) shade %g vs (%g %g %g) %g\n", p,
                        sc_image_normal(inc)[3 * p], sc_image_normal(inc)[3 * p + 1],
                        sc_image_normal(inc)[3 * p + 2], sc_image_shade(inc)[p],
                        sc_image_normal(full)[3 * p], sc_image_normal(full)[3 * p + 1],
                        sc_image_normal(full)[3 * p + 2], sc_image_shade(full)[p]);
            n_bad += bad;
        }
        sc_volume_destroy(v2);
    }
    sc_session_stats st;
    sc_session_get_stats(s, &st);
    fprintf(stderr, "  shading: %d hit pixels compared, %llu rays recast\n", hits,
            (unsigned long long)st.recast);
    CHECK(hits > 1000 && st.recast > 0);
    CHECK(z_bad == 0);
    CHECK(n_bad == 0);
    sc_image_destroy(inc);
    sc_image_destroy(full);
    sc_session_destroy(s);
    teardown(&f);
}

/* The literal Eq. 14 cannot come back from an underflow: once T is 0, a
 * later opposite edit leaves it 0, while the tau form recovers exactly
 * what a full render gives.  This is why tau is the default. */
void test_session_multiplicative_underflow(void)
{
    fixture f = setup(10, 32, 32, 0, 47, 0, NULL, 0);
    sc_session_opts so;
    sc_session_opts_init(&so);
    so.mode = SC_UPDATE_MULTIPLICATIVE;
    sc_session *m = NULL, *t = NULL;
    CHECK_OK(sc_session_create(f.ctx, f.store, sc_volume_coeffs(f.vol), &so, &m));
    CHECK_OK(sc_session_create(f.ctx, f.store, sc_volume_coeffs(f.vol), NULL, &t));
    sc_edit up = {SC_EDIT_ADD, 5, 5, 5, 1e6}, down = {SC_EDIT_ADD, 5, 5, 5, -1e6};
    sc_image *a = NULL, *b = NULL, *full = NULL;
    CHECK_OK(sc_image_create(f.ctx, 32, 32, &a));
    CHECK_OK(sc_image_create(f.ctx, 32, 32, &b));
    CHECK_OK(sc_image_create(f.ctx, 32, 32, &full));
    /* small edits: the two forms agree */
    sc_edit small = {SC_EDIT_ADD, 4, 6, 5, 3};
    CHECK_OK(sc_session_edit(m, &small, 1, NULL));
    CHECK_OK(sc_session_edit(t, &small, 1, NULL));
    CHECK_OK(sc_session_image(m, a));
    CHECK_OK(sc_session_image(t, b));
    CHECK(test_rel_diff(sc_image_tau(a), sc_image_tau(b), 1024) < 1e-12);
    /* up and back down */
    CHECK_OK(sc_session_edit(m, &up, 1, NULL));
    CHECK_OK(sc_session_edit(m, &down, 1, NULL));
    CHECK_OK(sc_session_edit(t, &up, 1, NULL));
    CHECK_OK(sc_session_edit(t, &down, 1, NULL));
    CHECK_OK(sc_session_image(m, a));
    CHECK_OK(sc_session_image(t, b));
    CHECK_OK(sc_store_render(f.store, sc_session_coeffs(t), 1, full));
    int lost = 0;
    for (int p = 0; p < 1024; p++)
        lost += isinf(sc_image_tau(a)[p]); /* T == 0: tau = +inf, for good */
    fprintf(stderr, "  multiplicative: %d of 1024 pixels stuck at T = 0 after +1e6 and -1e6\n",
            lost);
    CHECK(lost > 10);
    CHECK(test_rel_diff(sc_image_tau(b), sc_image_tau(full), 1024) < 1e-9);
    sc_image_destroy(a);
    sc_image_destroy(b);
    sc_image_destroy(full);
    sc_session_destroy(m);
    sc_session_destroy(t);
    teardown(&f);
}

/* Brush falloff and operations, against the documented formulas. */
void test_session_brush_semantics(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 12, 12, 12, 4, 4, 4, SC_DOMAIN_VALID, 10, 20, 3);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 24, 24);
    sc_camera *cam = NULL;
    CHECK_OK(sc_camera_create(ctx, &cd, vol, &cam));
    sc_session *s = NULL;
    CHECK_OK(sc_session_create_storeless(ctx, vol, cam, NULL, &s));
    const double *P0 = sc_volume_coeffs(vol);
    double before[12 * 12 * 12];
    memcpy(before, sc_session_coeffs(s), sizeof before);
    CHECK(memcmp(before, P0, sizeof before) == 0);
    /* coefficient (5, 6, 7) sits at (7, 8, 9) */
    sc_brush add = {SC_BRUSH_ADD, {7, 8, 9}, 2.5, 10};
    CHECK_OK(sc_session_brush(s, &add, NULL));
    const double *P = sc_session_coeffs(s);
    int changed = 0, inside = 0;
    for (int i = 0; i < 12; i++)
        for (int j = 0; j < 12; j++)
            for (int k = 0; k < 12; k++) {
                int c = (i * 12 + j) * 12 + k;
                double dx = i + 2 - 7.0, dy = j + 2 - 8.0, dz = k + 2 - 9.0;
                double d2 = dx * dx + dy * dy + dz * dz;
                double fall = d2 < 6.25 ? (1 - d2 / 6.25) * (1 - d2 / 6.25) : 0;
                CHECK_CLOSE(P[c] - before[c], 10 * fall, 1e-12, 1e-12);
                changed += P[c] != before[c];
                inside += fall > 0;
            }
    CHECK(changed == inside && inside > 40); /* exactly the ball, of some 60 coefficients */
    CHECK_CLOSE(P[(5 * 12 + 6) * 12 + 7] - before[(5 * 12 + 6) * 12 + 7], 10, 1e-12, 0);
    /* sub undoes add */
    sc_brush sub = {SC_BRUSH_SUB, {7, 8, 9}, 2.5, 10};
    CHECK_OK(sc_session_brush(s, &sub, NULL));
    for (int c = 0; c < 12 * 12 * 12; c++)
        CHECK_CLOSE(P[c], before[c], 1e-12, 1e-12);
    /* set: the centre reaches the level, the rim does not move */
    sc_brush set = {SC_BRUSH_SET, {7, 8, 9}, 2.5, 77};
    CHECK_OK(sc_session_brush(s, &set, NULL));
    CHECK_CLOSE(P[(5 * 12 + 6) * 12 + 7], 77, 1e-12, 0);
    double f1 = (1 - 1 / 6.25) * (1 - 1 / 6.25); /* (6, 6, 7): distance 1 */
    CHECK_CLOSE(P[(6 * 12 + 6) * 12 + 7],
                before[(6 * 12 + 6) * 12 + 7] + f1 * (77 - before[(6 * 12 + 6) * 12 + 7]),
                1e-12, 0);
    /* smooth: a constant neighbourhood stays; amount outside [0, 1] refused */
    sc_edit flat[27];
    int m = 0;
    for (int i = 1; i <= 3; i++)
        for (int j = 1; j <= 3; j++)
            for (int k = 1; k <= 3; k++)
                flat[m++] = (sc_edit){SC_EDIT_SET, i, j, k, 42};
    CHECK_OK(sc_session_edit(s, flat, 27, NULL));
    sc_brush sm = {SC_BRUSH_SMOOTH, {4, 4, 4}, 0.9, 1};
    CHECK_OK(sc_session_brush(s, &sm, NULL));
    CHECK(P[(2 * 12 + 2) * 12 + 2] == 42);
    sm.amount = 1.5;
    CHECK(sc_session_brush(s, &sm, NULL) == SC_INVALID_ARGUMENT);
    sc_brush bad = {(sc_brush_op)9, {4, 4, 4}, 1, 1};
    CHECK(sc_session_brush(s, &bad, NULL) == SC_INVALID_ARGUMENT);
    bad.op = SC_BRUSH_ADD;
    bad.radius = -1;
    CHECK(sc_session_brush(s, &bad, NULL) == SC_INVALID_ARGUMENT);
    sc_context_error(ctx, NULL);
    /* a brush far outside the mesh changes nothing */
    sc_brush far = {SC_BRUSH_ADD, {500, 0, 0}, 3, 10};
    sc_rect r;
    CHECK_OK(sc_session_brush(s, &far, &r));
    CHECK(r.x0 >= r.x1);
    sc_session_destroy(s);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

/* Faulty reads for the rollback test. */
static int fail_reads_after = -1, reads;
static int r_open(void *u, const char *p, int m, void **f) { return sc_io_posix()->open(u, p, m, f); }
static int r_read(void *f, void *b, size_t n, uint64_t o)
{
    if (fail_reads_after >= 0 && ++reads > fail_reads_after)
        return EIO;
    return sc_io_posix()->read_at(f, b, n, o);
}
static int r_size(void *f, uint64_t *s) { return sc_io_posix()->size(f, s); }
static int r_close(void *f) { return sc_io_posix()->close(f); }

/* Invalid batches are refused whole; a read failure halfway through a
 * batch puts every pixel back. */
void test_session_atomic(void)
{
    static const sc_io io = {SC_IO_VERSION,NULL, r_open, r_read, NULL, r_size, NULL, r_close, NULL, NULL};
    fixture f = setup(12, 40, 40, 0, 53, 1, &io, 40000);
    sc_session *s = NULL;
    CHECK_OK(sc_session_create(f.ctx, f.store, sc_volume_coeffs(f.vol), NULL, &s));
    if (!s) {
        teardown(&f);
        return;
    }
    size_t np = 1600, nco = 12 * 13 * 11;
    sc_image *a = NULL, *b = NULL;
    CHECK_OK(sc_image_create(f.ctx, 40, 40, &a));
    CHECK_OK(sc_image_create(f.ctx, 40, 40, &b));
    CHECK_OK(sc_session_image(s, a));
    double *coeffs = malloc(nco * sizeof *coeffs);
    memcpy(coeffs, sc_session_coeffs(s), nco * sizeof *coeffs);
    struct {
        sc_edit bad;
        sc_status st;
        const char *why;
    } cases[] = {
        {{SC_EDIT_SET, 4, 4, 4, NAN}, SC_INVALID_ARGUMENT, "edit 2: value"},
        {{SC_EDIT_ADD, 4, 4, 4, INFINITY}, SC_INVALID_ARGUMENT, "not finite"},
        {{SC_EDIT_SET, 12, 0, 0, 1}, SC_RANGE, "outside the 12x13x11 mesh"},
        {{SC_EDIT_SET, 0, 5, 5, 1}, SC_RANGE, "editable region"},
        {{(sc_edit_op)7, 4, 4, 4, 1}, SC_INVALID_ARGUMENT, "unknown operation"},
        /* finite, but tau could overflow (sc_volume_coeff_limit) */
        {{SC_EDIT_ADD, 5, 5, 5, 1.7e308}, SC_RANGE, "edit 2: the new value 1.7e+308"},
        {{SC_EDIT_SET, 5, 5, 5, -1e299}, SC_RANGE, "where tau along a ray could overflow"},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        sc_edit batch[4] = {{SC_EDIT_SET, 3, 3, 3, 10}, {SC_EDIT_ADD, 5, 5, 5, 1e200},
                            cases[c].bad, {SC_EDIT_SET, 6, 6, 6, 1}};
        CHECK(sc_session_edit(s, batch, 4, NULL) == cases[c].st);
        const char *msg = NULL;
        sc_context_error(f.ctx, &msg);
        if (!msg || !strstr(msg, cases[c].why)) {
            fprintf(stderr, "  case %zu: expected '%s' in '%s'\n", c, cases[c].why, msg ? msg : "");
            test_failures++;
        }
        CHECK(memcmp(coeffs, sc_session_coeffs(s), nco * sizeof *coeffs) == 0);
        CHECK_OK(sc_session_image(s, b));
        CHECK(memcmp(sc_image_tau(a), sc_image_tau(b), np * sizeof(double)) == 0);
    }
    /* reads fail partway through a batch over many pages (the cache is
     * small, so they are read now): everything is put back */
    sc_edit big[64];
    for (int x = 0; x < 64; x++)
        big[x] = (sc_edit){SC_EDIT_ADD, 2 + x % 7, 2 + (x / 7) % 7, 2 + (x * 3) % 6, 25};
    int rolled = 0;
    for (int after = 0; after < 12; after++) {
        reads = 0;
        fail_reads_after = after;
        sc_status st = sc_session_edit(s, big, 64, NULL);
        fail_reads_after = -1;
        sc_context_error(f.ctx, NULL);
        if (st == SC_OK)
            break; /* everything was resident or read in time */
        CHECK(st == SC_IO);
        fprintf(stderr, "  read failure after %d reads: rolled back\n", after);
        rolled++;
        CHECK(memcmp(coeffs, sc_session_coeffs(s), nco * sizeof *coeffs) == 0);
        CHECK_OK(sc_session_image(s, b));
        CHECK(memcmp(sc_image_tau(a), sc_image_tau(b), np * sizeof(double)) == 0);
    }
    CHECK(rolled >= 2); /* pages read before a failure stay cached */
    free(coeffs);
    sc_image_destroy(a);
    sc_image_destroy(b);
    sc_session_destroy(s);
    teardown(&f);
}

/* The same edits in a storeless session and a store-backed one: the
 * storeless image is the exact direct render, the store's is within the
 * quantization error of it; the dirty rectangle holds every changed pixel. */
void test_session_storeless_vs_store(void)
{
    fixture f = setup(12, 48, 44, 0, 59, 0, NULL, 0);
    sc_session *a = NULL, *b = NULL, *c = NULL;
    CHECK_OK(sc_session_create(f.ctx, f.store, sc_volume_coeffs(f.vol), NULL, &a));
    /* b integrates every footprint exactly; c takes the interior ones
     * from the view's footprint table */
    sc_session_opts exact_opts;
    sc_session_opts_init(&exact_opts);
    exact_opts.table_nodes = -1;
    CHECK_OK(sc_session_create_storeless(f.ctx, f.vol, f.cam, &exact_opts, &b));
    CHECK_OK(sc_session_create_storeless(f.ctx, f.vol, f.cam, NULL, &c));
    size_t np = (size_t)f.w * f.h;
    sc_image *ia = NULL, *ib = NULL, *full = NULL, *prev = NULL;
    CHECK_OK(sc_image_create(f.ctx, f.w, f.h, &ia));
    CHECK_OK(sc_image_create(f.ctx, f.w, f.h, &ib));
    CHECK_OK(sc_image_create(f.ctx, f.w, f.h, &full));
    CHECK_OK(sc_image_create(f.ctx, f.w, f.h, &prev));
    unsigned long long rs = 61;
    int n[3] = {12, 13, 11}, outside = 0;
    for (int it = 0; it < 200; it++) {
        CHECK_OK(sc_session_image(b, prev));
        sc_rect ra, rb;
        if (it % 4 == 0) {
            sc_brush br = {SC_BRUSH_ADD, {4 + 8 * test_rand(&rs), 4 + 8 * test_rand(&rs),
                                          4 + 7 * test_rand(&rs)}, 2.5, 30};
            CHECK_OK(sc_session_brush(a, &br, &ra));
            CHECK_OK(sc_session_brush(b, &br, &rb));
            CHECK_OK(sc_session_brush(c, &br, NULL));
        } else {
            sc_edit e = random_edit(&rs, n);
            CHECK_OK(sc_session_edit(a, &e, 1, &ra));
            CHECK_OK(sc_session_edit(b, &e, 1, &rb));
            CHECK_OK(sc_session_edit(c, &e, 1, NULL));
        }
        CHECK_OK(sc_session_image(b, ib));
        for (int y = 0; y < f.h; y++)
            for (int x = 0; x < f.w; x++)
                if (sc_image_tau(ib)[y * f.w + x] != sc_image_tau(prev)[y * f.w + x] &&
                    !(x >= rb.x0 && x < rb.x1 && y >= rb.y0 && y < rb.y1))
                    outside++;
    }
    CHECK(outside == 0);
    /* the store session's one-coefficient path (no journal) reports its
     * rectangle too, and it covers the change */
    {
        CHECK_OK(sc_session_image(a, prev));
        double was = sc_session_coeffs(a)[(6 * 13 + 6) * 11 + 5];
        sc_edit e = {SC_EDIT_ADD, 6, 6, 5, 25};
        sc_rect r = {0, 0, 0, 0};
        CHECK_OK(sc_session_edit(a, &e, 1, &r));
        CHECK(r.x0 < r.x1 && r.y0 < r.y1);
        CHECK_OK(sc_session_image(a, ia));
        int out2 = 0, changed = 0;
        for (int y = 0; y < f.h; y++)
            for (int x = 0; x < f.w; x++)
                if (sc_image_tau(ia)[y * f.w + x] != sc_image_tau(prev)[y * f.w + x]) {
                    changed++;
                    out2 += !(x >= r.x0 && x < r.x1 && y >= r.y0 && y < r.y1);
                }
        CHECK(changed > 0 && out2 == 0);
        sc_edit back = {SC_EDIT_SET, 6, 6, 5, was};
        CHECK_OK(sc_session_edit(a, &back, 1, NULL));
    }
    CHECK(memcmp(sc_session_coeffs(a), sc_session_coeffs(b), 12 * 13 * 11 * sizeof(double)) == 0);
    CHECK_OK(sc_session_image(a, ia));
    CHECK_OK(sc_session_image(b, ib));
    sc_volume_desc vd;
    sc_volume_get_desc(f.vol, &vd);
    vd.coeffs = sc_session_coeffs(b);
    vd.copy_coeffs = 0;
    sc_volume *v2 = NULL;
    CHECK_OK(sc_volume_create(f.ctx, &vd, &v2));
    CHECK_OK(sc_render(v2, f.cam, NULL, full));
    double exact = test_rel_diff(sc_image_tau(ib), sc_image_tau(full), np);
    double quant = test_rel_diff(sc_image_tau(ia), sc_image_tau(full), np);
    fprintf(stderr, "  storeless vs direct %.3g, store vs direct %.3g (of max tau)\n", exact, quant);
    CHECK(exact < 1e-9);
    CHECK(quant < 5e-3 && quant > 1e-7);
    /* The table's error is linear in the change: per pixel at most
     * sum_c |P_c - P0_c| times its weights' bound (twice the measured
     * estimate, tests/c/test_fptable.c). */
    {
        sc_image *ic = NULL;
        CHECK_OK(sc_image_create(f.ctx, f.w, f.h, &ic));
        CHECK_OK(sc_session_image(c, ic));
        sc_table_info ti;
        CHECK_OK(sc_session_view_table(c, 0, &ti));
        CHECK(ti.kind == SC_TABLE_GRID && sc_test_default_nodes(&ti));
        double moved = 0, tmax = 0, worst = 0;
        for (size_t x = 0; x < (size_t)12 * 13 * 11; x++)
            moved += fabs(sc_session_coeffs(c)[x] - sc_volume_coeffs(f.vol)[x]);
        for (size_t p = 0; p < np; p++) {
            tmax = fabs(sc_image_tau(full)[p]) > tmax ? fabs(sc_image_tau(full)[p]) : tmax;
            worst = test_worst(worst, fabs(sc_image_tau(ic)[p] - sc_image_tau(full)[p]));
        }
        double bound = 2 * ti.max_error * moved + 1e-12 * tmax;
        fprintf(stderr, "  table session vs direct %.3g (bound %.3g, weights within %.3g of %.3g)\n",
                worst, bound, ti.max_error, ti.max_weight);
        CHECK(worst <= bound);
        CHECK(worst > 0); /* the table was used: it is not exact */
        sc_image_destroy(ic);
    }
    sc_session_destroy(c);
    sc_volume_destroy(v2);
    sc_image_destroy(ia);
    sc_image_destroy(ib);
    sc_image_destroy(full);
    sc_image_destroy(prev);
    sc_session_destroy(a);
    sc_session_destroy(b);
    teardown(&f);
}
