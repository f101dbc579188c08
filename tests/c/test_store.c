/* test_store.c -- the weight store: round trip against exact weights,
 * unbiased dither, thread-independent files, the cache budget, damaged
 * files, 64-bit offsets, injected I/O faults, store render vs direct. */
#include "sc_store_format.h"
#include "sc_store_internal.h"
#include "splinecast_store.h"
#include "test_list.h"
#include "test_util.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <dirent.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>

/* ---- helpers -------------------------------------------------------- */

static char tmpdir[256];

static void remove_tmpdir(void) { rmdir(tmpdir); }

static const char *tpath(const char *name)
{
    static char buf[8][512];
    static int k;
    if (!tmpdir[0]) {
        snprintf(tmpdir, sizeof tmpdir, "/tmp/splinecast-test-XXXXXX");
        if (!mkdtemp(tmpdir)) {
            perror("mkdtemp");
            exit(1);
        }
        atexit(remove_tmpdir); /* empty by then: each test removes its files */
    }
    k = (k + 1) % 8;
    snprintf(buf[k], sizeof buf[k], "%s/%s", tmpdir, name);
    return buf[k];
}

typedef struct view {
    sc_context *ctx;
    sc_volume *vol;
    sc_camera *cam;
} view;

/* A small oblique view of a random cubic mesh. */
static view make_view(int n0, int n1, int n2, int w, int h, double lo, unsigned long long seed)
{
    view v;
    v.ctx = sc_context_create(NULL);
    v.vol = test_volume(v.ctx, n0, n1, n2, 4, 4, 4, SC_DOMAIN_VALID, lo, 100, seed);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, w, h);
    cd.dir[0] = 1, cd.dir[1] = 2, cd.dir[2] = 3;
    v.cam = NULL;
    CHECK_OK(sc_camera_create(v.ctx, &cd, v.vol, &v.cam));
    return v;
}

static void free_view(view *v)
{
    sc_camera_destroy(v->cam);
    sc_volume_destroy(v->vol);
    sc_context_destroy(v->ctx);
}

static sc_preprocess_opts small_opts(void)
{
    sc_preprocess_opts o;
    sc_preprocess_opts_init(&o);
    o.footprints = SC_FOOTPRINTS_PAGES; /* a page store is what this tests */
    o.brick = 4;
    return o;
}

/* ---- tests ---------------------------------------------------------- */

void test_store_crc32c(void)
{
    CHECK(sc__crc32c(0, "123456789", 9) == 0xE3069283u);
    /* incremental = one shot, any split */
    const char *m = "The quick brown fox jumps over the lazy dog, twice over.";
    uint32_t one = sc__crc32c(0, m, strlen(m));
    for (size_t k = 0; k <= strlen(m); k++)
        CHECK(sc__crc32c(sc__crc32c(0, m, k), m + k, strlen(m) - k) == one);
}

/* Every stored footprint against the exact weights of every pixel ray:
 * the same pixels, and each weight within one quantization step. */
void test_store_round_trip(void)
{
    view v = make_view(11, 9, 10, 40, 36, 0, 21);
    sc_preprocess_opts o = small_opts();
    const char *path = tpath("rt.scs");
    CHECK_OK(sc_preprocess(v.vol, v.cam, path, &o));
    sc_store *s = NULL;
    CHECK_OK(sc_store_open(v.ctx, path, NULL, &s));
    if (!s) {
        free_view(&v);
        return;
    }
    sc_store_info in;
    sc_store_get_info(s, &in);
    CHECK(in.dims[0] == 11 && in.dims[1] == 9 && in.dims[2] == 10 && in.bits == 8);
    CHECK(in.pages[0] == 3 && in.pages[1] == 3 && in.pages[2] == 3 && in.page_count == 27);
    sc_camera_info a, b;
    sc_camera_get_info(v.cam, &a);
    sc_camera *c2 = NULL;
    CHECK_OK(sc_store_camera(s, &c2));
    sc_camera_get_info(c2, &b);
    CHECK(memcmp(a.dir, b.dir, sizeof a.dir) == 0 && a.pixel_size == b.pixel_size);
    /* exact weights of every pixel */
    const int W = 40, H = 36, N = 11 * 9 * 10;
    double *exact = calloc((size_t)W * H * N, sizeof *exact);
    sc_weight ws[4096];
    for (int r = 0; r < H; r++)
        for (int c = 0; c < W; c++) {
            double org[3], dir[3], smin;
            size_t cnt;
            sc_camera_pixel_ray(v.cam, c, r, org, dir, &smin);
            CHECK_OK(sc_ray_weights(v.vol, org, dir, smin, ws, 4096, &cnt));
            for (size_t e = 0; e < cnt; e++)
                exact[((size_t)r * W + c) * N + ws[e].index] = ws[e].weight;
        }
    sc_store_entry *ent = malloc(sizeof *ent * W * H);
    uint64_t total = 0;
    int bad_pixels = 0, bad_weights = 0;
    for (int i = 0; i < 11; i++)
        for (int j = 0; j < 9; j++)
            for (int k = 0; k < 10; k++) {
                size_t cnt = 0;
                CHECK_OK(sc_store_footprint(s, i, j, k, ent, (size_t)W * H, &cnt));
                int64_t idx = (i * 9 + j) * 10 + k;
                char *seen = calloc((size_t)W * H, 1);
                /* delta of this coefficient's page: the largest weight
                 * over the page is qmax * delta, so bound it by C */
                double delta = in.max_weight / 255 * (1 + 1e-12);
                for (size_t e = 0; e < cnt; e++) {
                    double w = exact[((size_t)ent[e].row * W + ent[e].col) * N + idx];
                    seen[ent[e].row * W + ent[e].col] = 1;
                    if (!(fabs(ent[e].weight - w) < delta + 1e-15))
                        bad_weights++;
                    if (w == 0 && ent[e].qv != 0)
                        bad_weights++;
                }
                for (int p = 0; p < W * H; p++)
                    if (exact[(size_t)p * N + idx] > 0 && !seen[p])
                        bad_pixels++;
                total += cnt;
                free(seen);
            }
    CHECK(bad_pixels == 0);
    CHECK(bad_weights == 0);
    CHECK(total == in.entries);
    size_t cnt;
    CHECK(sc_store_footprint(s, 11, 0, 0, ent, 10, &cnt) == SC_RANGE);
    CHECK(sc_store_footprint(s, 5, 5, 5, ent, 1, &cnt) == SC_RANGE && cnt > 1);
    sc_context_error(v.ctx, NULL);
    free(ent);
    free(exact);
    sc_camera_destroy(c2);
    sc_store_close(s);
    free_view(&v);
    unlink(path);
}

/* Dithered rounding is unbiased: over many entries the mean error is 0
 * within its predicted spread (error of one entry: -f with probability
 * 1 - f, 1 - f with probability f, f the fractional part of w / delta). */
void test_store_dither_unbiased(void)
{
    view v = make_view(10, 10, 10, 48, 48, 0, 5);
    sc_preprocess_opts o = small_opts();
    o.bits = 4; /* coarse steps make a bias easy to see */
    o.bound = SC_BOUND_PAPER;
    const char *path = tpath("dither.scs");
    CHECK_OK(sc_preprocess(v.vol, v.cam, path, &o));
    sc_store *s = NULL;
    CHECK_OK(sc_store_open(v.ctx, path, NULL, &s));
    sc_store_info in;
    sc_store_get_info(s, &in);
    double delta = in.paper_bound / 15;
    const int W = 48;
    sc_store_entry *ent = malloc(sizeof *ent * W * W);
    double sum = 0, var = 0, sum_trunc = 0;
    uint64_t n = 0;
    sc_weight ws[4096];
    for (int i = 0; i < 10; i += 3)
        for (int j = 0; j < 10; j += 2)
            for (int k = 0; k < 10; k++) {
                size_t cnt = 0;
                CHECK_OK(sc_store_footprint(s, i, j, k, ent, (size_t)W * W, &cnt));
                int64_t idx = (i * 10 + j) * 10 + k;
                for (size_t e = 0; e < cnt; e++) {
                    double org[3], dir[3], smin, w = 0;
                    size_t wc;
                    sc_camera_pixel_ray(v.cam, ent[e].col, ent[e].row, org, dir, &smin);
                    CHECK_OK(sc_ray_weights(v.vol, org, dir, smin, ws, 4096, &wc));
                    for (size_t x = 0; x < wc; x++)
                        if (ws[x].index == idx)
                            w = ws[x].weight;
                    double f = w / delta - floor(w / delta);
                    sum += ent[e].weight - w;
                    sum_trunc += floor(w / delta) * delta - w; /* plain truncation */
                    var += f * (1 - f) * delta * delta;
                    n++;
                }
            }
    double sd = sqrt(var) / n, mean = sum / n;
    fprintf(stderr, "  dither: %llu entries, mean error %.3g, predicted sd %.3g, "
            "truncation bias %.3g\n", (unsigned long long)n, mean, sd, sum_trunc / n);
    CHECK(n > 10000);
    CHECK(fabs(mean) < 5 * sd);
    CHECK(fabs(sum_trunc / n) > 50 * sd); /* without dither the bias is plain */
    free(ent);
    sc_store_close(s);
    free_view(&v);
    unlink(path);
}

void test_store_threads_identical(void)
{
    view v = make_view(13, 12, 11, 64, 50, 0, 7);
    unsigned char *first = NULL;
    size_t n0 = 0;
    for (int t = 1; t <= 3; t++) {
        sc_preprocess_opts o = small_opts();
        o.threads = t;
        o.mem_budget = t == 3 ? 1 : o.mem_budget; /* also: a budget forcing in-order waits */
        const char *path = tpath("thr.scs");
        CHECK_OK(sc_preprocess(v.vol, v.cam, path, &o));
        size_t n = 0;
        unsigned char *b = test_slurp(path, &n);
        if (!first) {
            first = b;
            n0 = n;
        } else {
            CHECK(n == n0 && memcmp(b, first, n) == 0);
            free(b);
        }
        unlink(path);
    }
    free(first);
    free_view(&v);
}


/* |tau_store - tau_direct| <= sum over the pixel's entries of |P_c| delta_c
 * (each dithered weight is within one step of the exact one); the same
 * image for any thread count. */
static void check_render_bound(view *v, sc_store *s, const double *coeffs)
{
    sc_store_info in;
    sc_store_get_info(s, &in);
    int W = in.camera.width, H = in.camera.height;
    size_t np = (size_t)W * H;
    sc_image *ds = NULL, *ss = NULL, *s3 = NULL;
    CHECK_OK(sc_image_create(v->ctx, W, H, &ds));
    CHECK_OK(sc_image_create(v->ctx, W, H, &ss));
    CHECK_OK(sc_image_create(v->ctx, W, H, &s3));
    CHECK_OK(sc_render(v->vol, v->cam, NULL, ds));
    CHECK_OK(sc_store_render(s, coeffs, 1, ss));
    CHECK_OK(sc_store_render(s, coeffs, 3, s3));
    CHECK(test_max_abs_diff(sc_image_tau(ss), sc_image_tau(s3), np) == 0);
    CHECK(test_max_abs_diff(sc_image_alpha(ss), sc_image_alpha(ds), np) == 0);
    /* the bound, from the stored entries */
    double *bound = calloc(np, sizeof *bound);
    sc_store_entry *ent = malloc(sizeof *ent * np);
    double step = (in.bound == SC_BOUND_PAPER ? in.paper_bound : in.max_weight) /
                  ((1 << in.bits) - 1) * (1 + 1e-12);
    for (int i = in.editable_lo[0]; i < in.editable_hi[0]; i++)
        for (int j = in.editable_lo[1]; j < in.editable_hi[1]; j++)
            for (int k = in.editable_lo[2]; k < in.editable_hi[2]; k++) {
                size_t cnt = 0;
                CHECK_OK(sc_store_footprint(s, i, j, k, ent, np, &cnt));
                double P = coeffs[((size_t)i * in.dims[1] + j) * in.dims[2] + k];
                for (size_t e = 0; e < cnt; e++)
                    bound[(size_t)ent[e].row * W + ent[e].col] += fabs(P) * step;
            }
    int over = 0;
    double worst = 0, tmax = 0;
    for (size_t x = 0; x < np; x++) {
        double err = fabs(sc_image_tau(ss)[x] - sc_image_tau(ds)[x]);
        if (!(err <= bound[x] + 1e-9 * (1 + fabs(sc_image_tau(ds)[x])))) /* NaN fails too */
            over++;
        worst = test_worst(worst, err);
        tmax = fabs(sc_image_tau(ds)[x]) > tmax ? fabs(sc_image_tau(ds)[x]) : tmax;
    }
    CHECK(over == 0);
    CHECK(worst < 0.05 * tmax); /* and far below the worst case in practice */
    free(ent);
    free(bound);
    sc_image_destroy(ds);
    sc_image_destroy(ss);
    sc_image_destroy(s3);
}

void test_store_render_vs_direct(void)
{
    for (int mode = 0; mode < 2; mode++) {
        view v = make_view(14, 12, 13, 56, 48, 0, 11 + mode);
        sc_preprocess_opts o = small_opts();
        o.bound = mode ? SC_BOUND_PAPER : SC_BOUND_TIGHT;
        const char *path = tpath("rvd.scs");
        CHECK_OK(sc_preprocess(v.vol, v.cam, path, &o));
        sc_store *s = NULL;
        CHECK_OK(sc_store_open(v.ctx, path, NULL, &s));
        if (s)
            check_render_bound(&v, s, sc_volume_coeffs(v.vol));
        sc_store_close(s);
        free_view(&v);
        unlink(path);
    }
}

/* An editable region: only its coefficients are stored, the rest baked
 * into the base image; edits inside match a direct render, edits outside
 * are refused. */
void test_store_editable(void)
{
    view v = make_view(14, 12, 13, 56, 48, 0, 31);
    sc_preprocess_opts o = small_opts();
    o.has_editable = 1;
    int32_t lo[3] = {3, 2, 4}, hi[3] = {9, 7, 10};
    memcpy(o.editable_lo, lo, sizeof lo);
    memcpy(o.editable_hi, hi, sizeof hi);
    const char *path = tpath("edit.scs");
    CHECK_OK(sc_preprocess(v.vol, v.cam, path, &o));
    sc_store *s = NULL;
    CHECK_OK(sc_store_open(v.ctx, path, NULL, &s));
    if (!s) {
        free_view(&v);
        return;
    }
    sc_store_info in;
    sc_store_get_info(s, &in);
    CHECK(in.has_base && in.pages[0] == 2 && in.pages[1] == 2 && in.pages[2] == 2);
    CHECK(in.coefficients <= 6 * 5 * 6);
    double *co = sc_volume_coeffs(v.vol);
    check_render_bound(&v, s, co);
    co[(5 * 12 + 4) * 13 + 6] += 40; /* inside: still matches */
    check_render_bound(&v, s, co);
    size_t cnt;
    CHECK(sc_store_footprint(s, 0, 0, 0, NULL, 0, &cnt) == SC_RANGE);
    co[0] += 1; /* outside: refused */
    sc_image *img = NULL;
    CHECK_OK(sc_image_create(v.ctx, 56, 48, &img));
    CHECK(sc_store_render(s, co, 1, img) == SC_INVALID_ARGUMENT);
    const char *msg = NULL;
    sc_context_error(v.ctx, &msg);
    CHECK(msg && strstr(msg, "editable"));
    sc_image_destroy(img);
    sc_store_close(s);
    /* a bad region is refused */
    o.editable_hi[1] = 13;
    CHECK(sc_preprocess(v.vol, v.cam, path, &o) == SC_RANGE);
    sc_context_error(v.ctx, NULL);
    free_view(&v);
    unlink(path);
}

/* The cache never holds more than its budget, evicts to stay under it,
 * and refuses a budget smaller than a page. */
void test_store_cache_budget(void)
{
    view v = make_view(20, 20, 20, 64, 64, 0, 3);
    sc_preprocess_opts o = small_opts();
    const char *path = tpath("budget.scs");
    CHECK_OK(sc_preprocess(v.vol, v.cam, path, &o));
    sc_store_open_opts oo;
    sc_store_open_opts_init(&oo);
    oo.mem_budget = 64 * 1024;
    sc_store *s = NULL;
    CHECK_OK(sc_store_open(v.ctx, path, &oo, &s));
    sc_store_info in;
    sc_store_get_info(s, &in);
    CHECK(in.file_bytes > 8 * oo.mem_budget); /* a store well beyond the budget */
    unsigned long long rs = 9;
    sc_store_entry ent[8192];
    for (int it = 0; it < 3000; it++) {
        size_t cnt;
        int i = (int)(20 * test_rand(&rs)), j = (int)(20 * test_rand(&rs)),
            k = (int)(20 * test_rand(&rs));
        CHECK_OK(sc_store_footprint(s, i, j, k, ent, 8192, &cnt));
        sc_cache_stats st;
        sc_store_cache_stats(s, &st);
        if (st.resident > oo.mem_budget) {
            CHECK(st.resident <= oo.mem_budget);
            break;
        }
    }
    sc_cache_stats st;
    sc_store_cache_stats(s, &st);
    CHECK(st.peak_resident <= oo.mem_budget && st.peak_resident > oo.mem_budget / 2);
    CHECK(st.evictions > 0 && st.hits > 0 && st.misses > st.evictions);
    fprintf(stderr, "  cache: budget %zu, peak %zu, hits %llu, misses %llu, evictions %llu\n",
            st.budget, st.peak_resident, (unsigned long long)st.hits,
            (unsigned long long)st.misses, (unsigned long long)st.evictions);
    sc_store_close(s);
    oo.mem_budget = 1000; /* smaller than any page */
    CHECK_OK(sc_store_open(v.ctx, path, &oo, &s));
    size_t cnt;
    CHECK(sc_store_footprint(s, 10, 10, 10, ent, 8192, &cnt) == SC_RANGE);
    const char *msg = NULL;
    sc_context_error(v.ctx, &msg);
    CHECK(msg && strstr(msg, "budget"));
    sc_store_close(s);
    free_view(&v);
    unlink(path);
}

static sc_status open_status(sc_context *ctx, const char *path, const char *expect)
{
    sc_store *s = NULL;
    sc_status st = sc_store_open(ctx, path, NULL, &s);
    const char *msg = NULL;
    sc_context_error(ctx, &msg);
    if (expect && (!msg || !strstr(msg, expect))) {
        fprintf(stderr, "  expected '%s' in: %s\n", expect, msg ? msg : "(none)");
        test_failures++;
    }
    sc_store_close(s);
    return st;
}

/* Damaged files: every kind is an SC_FORMAT (or SC_IO) error with a
 * message, never a crash or an image. */
void test_store_damage(void)
{
    view v = make_view(10, 10, 10, 32, 32, 0, 4);
    sc_preprocess_opts o = small_opts();
    const char *good = tpath("good.scs"), *bad = tpath("bad.scs");
    CHECK_OK(sc_preprocess(v.vol, v.cam, good, &o));
    size_t n = 0;
    unsigned char *b = test_slurp(good, &n);
    unsigned char *c = malloc(n);
    CHECK(open_status(v.ctx, good, NULL) == SC_OK);
    CHECK(open_status(v.ctx, tpath("missing.scs"), "cannot open") == SC_IO);
    /* wrong magic */
    memcpy(c, b, n);
    memcpy(c, "NOTSTORE", 8);
    test_spit(bad, c, n);
    CHECK(open_status(v.ctx, bad, "not a splinecast store") == SC_FORMAT);
    /* a future version (with a valid checksum) */
    memcpy(c, b, n);
    sc__put_u32(c + SH_VERSION, 99);
    sc__put_u32(c + SH_CRC, sc__crc32c(0, c, SH_CRC));
    test_spit(bad, c, n);
    CHECK(open_status(v.ctx, bad, "newer") == SC_FORMAT);
    /* header bytes flipped */
    memcpy(c, b, n);
    c[SH_DIMS] ^= 1;
    test_spit(bad, c, n);
    CHECK(open_status(v.ctx, bad, "header checksum") == SC_FORMAT);
    /* truncated anywhere */
    size_t cuts[4] = {3, 500, n / 2, n - 1};
    for (int k = 0; k < 4; k++) {
        test_spit(bad, b, cuts[k]);
        CHECK(open_status(v.ctx, bad, NULL) == SC_FORMAT);
    }
    /* the index */
    uint64_t ix = sc__get_u64(b + SH_INDEX_OFFSET);
    memcpy(c, b, n);
    c[ix + 5] ^= 0x10;
    test_spit(bad, c, n);
    CHECK(open_status(v.ctx, bad, "index checksum") == SC_FORMAT);
    /* a page: found when the page is read */
    unsigned long long rs = 77;
    sc_image *img = NULL;
    CHECK_OK(sc_image_create(v.ctx, 32, 32, &img));
    for (int it = 0; it < 20; it++) {
        memcpy(c, b, n);
        size_t at = SC_STORE_HEADER_BYTES + (size_t)((ix - SC_STORE_HEADER_BYTES) * test_rand(&rs));
        c[at] ^= (unsigned char)(1 + 254 * test_rand(&rs));
        test_spit(bad, c, n);
        sc_store *s = NULL;
        CHECK_OK(sc_store_open(v.ctx, bad, NULL, &s));
        if (!s)
            continue;
        CHECK(sc_store_render(s, sc_volume_coeffs(v.vol), 2, img) == SC_FORMAT);
        const char *msg = NULL;
        sc_context_error(v.ctx, &msg);
        CHECK(msg && strstr(msg, "corrupted"));
        sc_store_close(s);
    }
    sc_image_destroy(img);
    free(b);
    free(c);
    free_view(&v);
    unlink(good);
    unlink(bad);
}

/* Pages placed past 4 GiB (a sparse hole before them) read back exactly
 * like the same store without the hole. */
void test_store_offsets_64bit(void)
{
    view v = make_view(10, 9, 8, 32, 30, 0, 8);
    sc_preprocess_opts o = small_opts();
    const char *near_ = tpath("near.scs"), *far_ = tpath("far.scs");
    CHECK_OK(sc_preprocess(v.vol, v.cam, near_, &o));
    o.page_base = (uint64_t)5 << 30;
    sc_status st = sc_preprocess(v.vol, v.cam, far_, &o);
    if (st != SC_OK) { /* a file system without sparse files or large files */
        const char *msg = NULL;
        sc_context_error(v.ctx, &msg);
        fprintf(stderr, "  64-bit offsets not tested: %s\n", msg ? msg : "?");
        /* a skip only where the machine is said to lack them, never silently */
        CHECK(getenv("SPLINECAST_NO_SPARSE_FILES") != NULL);
        free_view(&v);
        unlink(near_);
        return;
    }
    sc_store *a = NULL, *b = NULL;
    CHECK_OK(sc_store_open(v.ctx, near_, NULL, &a));
    CHECK_OK(sc_store_open(v.ctx, far_, NULL, &b));
    sc_store_info ia, ib;
    sc_store_get_info(a, &ia);
    sc_store_get_info(b, &ib);
    CHECK(ib.file_bytes > ((uint64_t)5 << 30) && ib.entries == ia.entries);
    sc_image *x = NULL, *y = NULL;
    CHECK_OK(sc_image_create(v.ctx, 32, 30, &x));
    CHECK_OK(sc_image_create(v.ctx, 32, 30, &y));
    CHECK_OK(sc_store_render(a, sc_volume_coeffs(v.vol), 1, x));
    CHECK_OK(sc_store_render(b, sc_volume_coeffs(v.vol), 1, y));
    CHECK(test_max_abs_diff(sc_image_tau(x), sc_image_tau(y), 32 * 30) == 0);
    sc_image_destroy(x);
    sc_image_destroy(y);
    sc_store_close(a);
    sc_store_close(b);
    free_view(&v);
    unlink(near_);
    unlink(far_);
}

/* I/O methods that fail after a number of calls, to show that a failed
 * write leaves nothing behind and a failed read is an error. */
typedef struct faulty {
    int calls, fail_at;
} faulty;
static faulty fault;
static int f_open(void *u, const char *p, int m, void **f)
{
    return sc_io_posix()->open(u, p, m, f);
}
static int f_read(void *f, void *b, size_t n, uint64_t o)
{
    if (++fault.calls == fault.fail_at)
        return EIO;
    return sc_io_posix()->read_at(f, b, n, o);
}
static int f_write(void *f, const void *b, size_t n, uint64_t o)
{
    if (++fault.calls == fault.fail_at)
        return ENOSPC;
    return sc_io_posix()->write_at(f, b, n, o);
}
static int f_size(void *f, uint64_t *s) { return sc_io_posix()->size(f, s); }
static int f_sync(void *f) { return sc_io_posix()->sync(f); }
static int f_close(void *f) { return sc_io_posix()->close(f); }
static int f_rename(void *u, const char *a, const char *b)
{
    if (++fault.calls == fault.fail_at)
        return EXDEV;
    return sc_io_posix()->rename(u, a, b);
}
static int f_remove(void *u, const char *p) { return sc_io_posix()->remove(u, p); }

void test_store_io_faults(void)
{
    static const sc_io io = {SC_IO_VERSION,NULL, f_open, f_read, f_write, f_size, f_sync, f_close, f_rename,
                             f_remove};
    view v = make_view(10, 10, 10, 32, 32, 0, 6);
    sc_preprocess_opts o = small_opts();
    o.io = &io;
    char path[512];
    snprintf(path, sizeof path, "%s", tpath("faulty.scs"));
    /* a good store at path, that a failed rewrite must leave intact */
    fault.fail_at = -1;
    CHECK_OK(sc_preprocess(v.vol, v.cam, path, &o));
    size_t n0 = 0;
    unsigned char *orig = test_slurp(path, &n0);
    int files = test_dir_entries(tmpdir);
    int total = fault.calls;
    CHECK(total > 10);
    for (int at = 1; at <= total; at += (at < 5 ? 1 : 7)) {
        fault.calls = 0;
        fault.fail_at = at;
        sc_status st = sc_preprocess(v.vol, v.cam, path, &o);
        CHECK(st == SC_IO);
        const char *msg = NULL;
        sc_context_error(v.ctx, &msg);
        CHECK(msg && strlen(msg) > 10);
        CHECK(test_dir_entries(tmpdir) == files); /* no temporary left behind */
        size_t n = 0;
        unsigned char *now = test_slurp(path, &n);
        if (!(now && n == n0 && memcmp(now, orig, n) == 0)) {
            fprintf(stderr, "  fault at call %d of %d changed the store (%zu vs %zu bytes): %s\n",
                    at, total, n, n0, msg ? msg : "?");
            for (size_t q = 0; now && q < n && q < n0; q++)
                if (now[q] != orig[q]) {
                    fprintf(stderr, "  first difference at byte %zu\n", q);
                    break;
                }
            test_failures++;
        }
        free(now);
    }
    /* reads */
    sc_store_open_opts oo;
    sc_store_open_opts_init(&oo);
    oo.io = &io;
    sc_image *img = NULL;
    CHECK_OK(sc_image_create(v.ctx, 32, 32, &img));
    for (int at = 1; at <= 6; at++) {
        fault.calls = 0;
        fault.fail_at = at;
        sc_store *s = NULL;
        sc_status st = sc_store_open(v.ctx, path, &oo, &s);
        if (st == SC_OK)
            st = sc_store_render(s, sc_volume_coeffs(v.vol), 1, img);
        CHECK(st == SC_IO);
        sc_context_error(v.ctx, NULL);
        sc_store_close(s);
    }
    sc_image_destroy(img);
    free(orig);
    free_view(&v);
    unlink(path);
}

void test_store_bad_options(void)
{
    view v = make_view(8, 8, 8, 16, 16, 0, 2);
    sc_preprocess_opts o = small_opts();
    const char *path = tpath("opts.scs");
    o.bits = 3;
    CHECK(sc_preprocess(v.vol, v.cam, path, &o) == SC_INVALID_ARGUMENT);
    sc_context_error(v.ctx, NULL);
    o.bits = 17;
    CHECK(sc_preprocess(v.vol, v.cam, path, &o) == SC_INVALID_ARGUMENT);
    sc_context_error(v.ctx, NULL);
    o = small_opts();
    o.brick = 0;
    CHECK(sc_preprocess(v.vol, v.cam, path, &o) == SC_INVALID_ARGUMENT);
    sc_context_error(v.ctx, NULL);
    o = small_opts();
    CHECK(sc_preprocess(v.vol, v.cam, "/nonexistent-dir/x.scs", &o) == SC_IO);
    const char *msg = NULL;
    sc_context_error(v.ctx, &msg);
    CHECK(msg && strstr(msg, "nonexistent-dir"));
    /* 16 bits round trip: weights within a 16-bit step */
    o.bits = 16;
    CHECK_OK(sc_preprocess(v.vol, v.cam, path, &o));
    sc_store *s = NULL;
    CHECK_OK(sc_store_open(v.ctx, path, NULL, &s));
    sc_image *x = NULL, *d = NULL;
    CHECK_OK(sc_image_create(v.ctx, 16, 16, &x));
    CHECK_OK(sc_image_create(v.ctx, 16, 16, &d));
    CHECK_OK(sc_store_render(s, sc_volume_coeffs(v.vol), 0, x));
    CHECK_OK(sc_render(v.vol, v.cam, NULL, d));
    /* within the per-pixel bound sum |P| delta (about 1e-5 of tau at 16
     * bits), not a global 1e-3 */
    check_render_bound(&v, s, sc_volume_coeffs(v.vol));
    double tmax = 0;
    for (int p = 0; p < 256; p++)
        tmax = test_worst(tmax, fabs(sc_image_tau(d)[p]));
    CHECK(test_max_abs_diff(sc_image_tau(x), sc_image_tau(d), 256) <= 1e-4 * tmax);
    sc_image_destroy(x);
    sc_image_destroy(d);
    sc_store_close(s);
    free_view(&v);
    unlink(path);
}

/* Rays running exactly in knot planes (an axis view with pixels on the
 * integer grid), orders 1 and 4: every ray belongs to one brick, the cell
 * on the plane's upper side, so stored weights equal the rays' own.  (The
 * API fuzzer found order 1 counted twice here.) */
void test_store_knot_plane_rays(void)
{
    for (int o = 1; o <= 4; o += 3) {
        sc_context *ctx = sc_context_create(NULL);
        sc_volume *vol = test_volume(ctx, 6, 6, 6, o, o, o, SC_DOMAIN_FULL, 0, 100, 90 + o);
        sc_camera_desc cd;
        sc_camera_desc_init(&cd, 9, 9);
        cd.flags = SC_CAMERA_HAS_CENTER | SC_CAMERA_HAS_PIXEL_SIZE;
        cd.center[0] = cd.center[1] = cd.center[2] = 4.5; /* pixels at x, y = 0.5 + p - 4 .. */
        cd.center[0] = cd.center[1] = 4;                  /* .. integers 0..8 */
        cd.pixel_size = 1;
        sc_camera *cam = NULL;
        CHECK_OK(sc_camera_create(ctx, &cd, vol, &cam));
        const char *path = tpath("knot.scs");
        sc_preprocess_opts po;
        sc_preprocess_opts_init(&po);
        po.footprints = SC_FOOTPRINTS_PAGES; /* a page store is what this tests */
        po.brick = 2;
        CHECK_OK(sc_preprocess(vol, cam, path, &po));
        sc_store *s = NULL;
        CHECK_OK(sc_store_open(ctx, path, NULL, &s));
        if (!s)
            break;
        sc_store_info in;
        sc_store_get_info(s, &in);
        double step = in.max_weight / 255 * (1 + 1e-12);
        int bad = 0;
        sc_store_entry ent[128];
        sc_weight ws[512];
        for (int i = 0; i < 6; i++)
            for (int j = 0; j < 6; j++)
                for (int k = 0; k < 6; k++) {
                    size_t cnt = 0;
                    CHECK_OK(sc_store_footprint(s, i, j, k, ent, 128, &cnt));
                    for (size_t e = 0; e < cnt; e++) {
                        double org[3], dir[3], smin, w = 0;
                        size_t wc;
                        sc_camera_pixel_ray(cam, ent[e].col, ent[e].row, org, dir, &smin);
                        CHECK_OK(sc_ray_weights(vol, org, dir, smin, ws, 512, &wc));
                        for (size_t x = 0; x < wc; x++)
                            if (ws[x].index == (i * 6 + j) * 6 + k)
                                w = ws[x].weight;
                        bad += !(fabs(ent[e].weight - w) < step + 1e-15);
                    }
                }
        CHECK(bad == 0);
        sc_store_close(s);
        unlink(path);
        sc_camera_destroy(cam);
        sc_volume_destroy(vol);
        sc_context_destroy(ctx);
    }
}

/* A crash in the middle of writing a store: the write fails and the
 * cleanup never happens (the process "died"), so the temporary file stays;
 * the store at the path is the old one, and the leftover is not taken for
 * a store. */
static int crash_calls, crash_at;
static int c_write(void *f, const void *b, size_t n, uint64_t o)
{
    if (++crash_calls == crash_at)
        return EIO;
    return sc_io_posix()->write_at(f, b, n, o);
}
static int c_remove(void *u, const char *p)
{
    (void)u, (void)p;
    return EIO; /* dead: nothing is cleaned up */
}

void test_store_crash_mid_write(void)
{
    static const sc_io io = {SC_IO_VERSION,NULL, f_open, f_read, c_write, f_size, f_sync, f_close, f_rename,
                             c_remove};
    view v = make_view(9, 9, 9, 24, 24, 0, 12);
    sc_preprocess_opts o = small_opts();
    char path[512];
    snprintf(path, sizeof path, "%s", tpath("crash.scs"));
    CHECK_OK(sc_preprocess(v.vol, v.cam, path, &o));
    size_t n0 = 0;
    unsigned char *orig = test_slurp(path, &n0);
    int before = test_dir_entries(tmpdir);
    o.io = &io;
    fault.fail_at = -1;
    crash_calls = 0;
    crash_at = 4;
    CHECK(sc_preprocess(v.vol, v.cam, path, &o) == SC_IO);
    sc_context_error(v.ctx, NULL);
    size_t n = 0;
    unsigned char *now = test_slurp(path, &n);
    CHECK(now && n == n0 && memcmp(now, orig, n) == 0);
    CHECK(test_dir_entries(tmpdir) == before + 1); /* the leftover temporary */
    DIR *d = opendir(tmpdir);
    struct dirent *e;
    while ((e = readdir(d)))
        if (strstr(e->d_name, ".tmp-")) {
            char p2[600];
            snprintf(p2, sizeof p2, "%s/%s", tmpdir, e->d_name);
            sc_store *s = NULL;
            CHECK(sc_store_open(v.ctx, p2, NULL, &s) == SC_FORMAT);
            sc_context_error(v.ctx, NULL);
            unlink(p2);
        }
    closedir(d);
    free(orig);
    free(now);
    free_view(&v);
    unlink(path);
}

/* Saving coefficients when the disk fills up (a file size limit makes
 * the writes fail): a clean error, the old file intact, nothing left. */
void test_npy_write_fails_cleanly(void)
{
    char path[512];
    snprintf(path, sizeof path, "%s", tpath("coeffs.npy"));
    sc_context *ctx = sc_context_create(NULL);
    double small[8] = {1, 2, 3, 4, 5, 6, 7, 8};
    int64_t d2[3] = {2, 2, 2};
    CHECK_OK(sc_npy_write(ctx, path, small, 3, d2));
    size_t n0 = 0;
    unsigned char *orig = test_slurp(path, &n0);
    int before = test_dir_entries(tmpdir);
    pid_t pid = fork();
    if (pid == 0) {
        signal(SIGXFSZ, SIG_IGN);
        struct rlimit rl = {4096, 4096};
        setrlimit(RLIMIT_FSIZE, &rl);
        size_t big = 64 * 64 * 64;
        double *P = calloc(big, sizeof *P);
        int64_t d[3] = {64, 64, 64};
        sc_status st = sc_npy_write(ctx, path, P, 3, d);
        const char *msg = NULL;
        sc_context_error(ctx, &msg);
        _exit(st != SC_OK && msg && strstr(msg, "coeffs.npy") ? 0 : 1);
    }
    int status = 1;
    waitpid(pid, &status, 0);
    CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    size_t n = 0;
    unsigned char *now = test_slurp(path, &n);
    CHECK(now && n == n0 && memcmp(now, orig, n) == 0);
    CHECK(test_dir_entries(tmpdir) == before);
    free(orig);
    free(now);
    unlink(path);
    sc_context_destroy(ctx);
}

/* Sizes whose products overflow are refused cleanly. */
void test_resource_limits(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_image *img = NULL;
    CHECK(sc_image_create(ctx, INT32_MAX, INT32_MAX, &img) == SC_RANGE && !img);
    sc_context_error(ctx, NULL);
    static double dummy[1];
    sc_volume_desc vd;
    sc_volume_desc_init(&vd);
    vd.dims[0] = vd.dims[1] = vd.dims[2] = INT32_MAX;
    vd.coeffs = dummy;
    vd.copy_coeffs = 0;
    sc_volume *vol = NULL;
    CHECK(sc_volume_create(ctx, &vd, &vol) == SC_RANGE && !vol);
    const char *msg = NULL;
    sc_context_error(ctx, &msg);
    CHECK(msg && strstr(msg, "overflow"));
    sc_volume *small = test_volume(ctx, 5, 5, 5, 4, 4, 4, SC_DOMAIN_VALID, 0, 1, 1);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 1 << 21, 1 << 21);
    sc_camera *cam = NULL;
    CHECK(sc_camera_create(ctx, &cd, small, &cam) == SC_RANGE && !cam);
    sc_context_error(ctx, NULL);
    sc_camera_desc_init(&cd, 70000 * 64, 2);
    CHECK_OK(sc_camera_create(ctx, &cd, small, &cam));
    CHECK(sc_preprocess(small, cam, tpath("huge.scs"), NULL) == SC_RANGE);
    sc_context_error(ctx, NULL);
    sc_camera_destroy(cam);
    sc_volume_destroy(small);
    sc_context_destroy(ctx);
}

/* Headers forged with a recomputed checksum: every camera, placement and
 * bound field is checked as strictly as the constructors check theirs. */
void test_store_forged_headers(void)
{
    view v = make_view(10, 10, 10, 24, 24, 0, 4);
    sc_preprocess_opts o = small_opts();
    const char *good = tpath("forge.scs"), *bad = tpath("forged.scs");
    CHECK_OK(sc_preprocess(v.vol, v.cam, good, &o));
    size_t n = 0;
    unsigned char *b = test_slurp(good, &n);
    unsigned char *c = malloc(n);
    struct {
        size_t off;
        double value;
        const char *why;
    } cases[] = {
        {SH_CAMERA + 8 * 0, NAN, "view direction"},       /* dir.x */
        {SH_CAMERA + 8 * 2, 0.5, "view direction"},       /* not unit */
        {SH_CAMERA + 8 * 3, 1e9, "right vector"},
        {SH_CAMERA + 8 * 9, INFINITY, "centre or eye"},
        {SH_CAMERA + 8 * 15, 0, "pixel size"},
        {SH_CAMERA + 8 * 15, -1, "pixel size"},
        {SH_CAMERA + 8 * 15, INFINITY, "pixel size"},
        {SH_CAMERA + 8 * 15, 1e-300, "pixel size"},
        {SH_CAMERA + 8 * 15, NAN, "pixel size"},
        {SH_CAMERA + 8 * 16, -3, "half diagonal"},
        {SH_PLACEMENT + 8 * 0, 0, "singular"},          /* A = diag(0, 1, 1) */
        {SH_PLACEMENT + 8 * 3, NAN, "placement"},
        {SH_PAPER_BOUND, NAN, "weight bound"},
        {SH_PAPER_BOUND + 8, -1, "weight bound"},        /* the largest weight */
    };
    /* an all-zero direction too */
    for (size_t k = 0; k < sizeof cases / sizeof cases[0] + 1; k++) {
        memcpy(c, b, n);
        if (k < sizeof cases / sizeof cases[0]) {
            sc__put_f64(c + cases[k].off, cases[k].value);
        } else {
            for (int a = 0; a < 3; a++)
                sc__put_f64(c + SH_CAMERA + 8 * a, 0);
        }
        sc__put_u32(c + SH_CRC, sc__crc32c(0, c, SH_CRC));
        test_spit(bad, c, n);
        const char *why = k < sizeof cases / sizeof cases[0] ? cases[k].why : "view direction";
        CHECK(open_status(v.ctx, bad, why) == SC_FORMAT);
    }
    /* the untouched file still opens: the checks accept what the writer writes */
    CHECK(open_status(v.ctx, good, NULL) == SC_OK);
    free(b);
    free(c);
    free_view(&v);
    unlink(good);
    unlink(bad);
}

/* A page beyond the format's 32-bit sizes is refused, not written as a
 * corrupt store: the limit is lowered so that ordinary pages reach it. */
void test_store_page_limit(void)
{
    view v = make_view(10, 10, 10, 24, 24, 0, 4);
    sc_preprocess_opts o = small_opts();
    const char *path = tpath("limit.scs");
    CHECK_OK(sc_preprocess(v.vol, v.cam, path, &o));
    size_t n0 = 0;
    unsigned char *before = test_slurp(path, &n0);
    uint64_t saved = sc__store_page_limit;
    sc__store_page_limit = 2000;
    o.seed = 99; /* a different file, were it written */
    CHECK(sc_preprocess(v.vol, v.cam, path, &o) == SC_RANGE);
    const char *msg = NULL;
    sc_context_error(v.ctx, &msg);
    CHECK(msg && strstr(msg, "beyond the store format's 2000 bytes a page"));
    sc__store_page_limit = saved;
    size_t n1 = 0;
    unsigned char *after = test_slurp(path, &n1);
    CHECK(n0 == n1 && memcmp(before, after, n0) == 0); /* the old store is intact */
    DIR *d = opendir(tmpdir);
    struct dirent *e;
    while (d && (e = readdir(d)) != NULL)
        CHECK(!strstr(e->d_name, "limit.scs.tmp-"));
    if (d)
        closedir(d);
    free(before);
    free(after);
    free_view(&v);
    unlink(path);
}

/* The POSIX I/O creates only new files: an existing name and a symlink
 * (even to nowhere) are refused, and the symlink's target is untouched. */
void test_store_io_create_exclusive(void)
{
    const sc_io *io = sc_io_posix();
    const char *existing = tpath("exists"), *link = tpath("link"), *target = tpath("target");
    FILE *f = fopen(existing, "w");
    CHECK(f && fputs("mine", f) >= 0 && fclose(f) == 0);
    CHECK(symlink(target, link) == 0);
    void *file = NULL;
    CHECK(io->open(io->user, existing, SC_IO_CREATE, &file) == EEXIST);
    CHECK(io->open(io->user, link, SC_IO_CREATE, &file) == EEXIST);
    CHECK(access(target, F_OK) != 0); /* the dangling link was not followed */
    size_t n = 0;
    unsigned char *b = test_slurp(existing, &n);
    CHECK(b && n == 4 && memcmp(b, "mine", 4) == 0);
    free(b);
    unlink(existing);
    unlink(link);
}
