/* test_table_store.c -- table stores: sessions on them against full
 * direct renders after random edits (within the table's bound; exact for
 * the boundary shell), their symmetry-mapped views, the footprint query,
 * and corrupt or forged files refused like page stores. */
#include "sc_footprint.h"
#include "sc_store_format.h"
#include "splinecast_session.h"
#include "splinecast_store.h"
#include "test_list.h"
#include "test_util.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

static void table_path(char *buf, size_t cap, const char *tag)
{
    snprintf(buf, cap, "/tmp/splinecast-table-%s-%d.scs", tag, (int)getpid());
}

static sc_store *table_store(sc_context *ctx, const sc_volume *vol, const sc_camera *cam,
                             const char *path)
{
    sc_preprocess_opts po;
    sc_preprocess_opts_init(&po); /* orthographic: a table store by default */
    CHECK_OK(sc_preprocess(vol, cam, path, &po));
    sc_store *s = NULL;
    CHECK_OK(sc_store_open(ctx, path, NULL, &s));
    return s;
}

/* max |view image - direct render of coeffs in cam| and max |direct|. */
static double view_error(sc_context *ctx, const sc_session *s, int view, const sc_volume *vol,
                         const double *coeffs, const sc_camera *cam, double *tmax)
{
    sc_volume_desc vd;
    sc_volume_get_desc(vol, &vd);
    vd.coeffs = coeffs;
    vd.copy_coeffs = 0;
    sc_volume *v2 = NULL;
    CHECK_OK(sc_volume_create(ctx, &vd, &v2));
    sc_camera_info ci;
    sc_camera_get_info(cam, &ci);
    sc_image *a = NULL, *b = NULL;
    CHECK_OK(sc_image_create(ctx, ci.width, ci.height, &a));
    CHECK_OK(sc_image_create(ctx, ci.width, ci.height, &b));
    CHECK_OK(sc_session_view_image(s, view, a));
    CHECK_OK(sc_render(v2, cam, NULL, b));
    double worst = 0;
    *tmax = 0;
    for (size_t p = 0; p < (size_t)ci.width * ci.height; p++) {
        worst = test_worst(worst, fabs(sc_image_tau(a)[p] - sc_image_tau(b)[p]));
        *tmax = fabs(sc_image_tau(b)[p]) > *tmax ? fabs(sc_image_tau(b)[p]) : *tmax;
    }
    sc_image_destroy(a);
    sc_image_destroy(b);
    sc_volume_destroy(v2);
    return worst;
}

static double moved(const double *a, const double *b, size_t n)
{
    double m = 0;
    for (size_t x = 0; x < n; x++)
        m += fabs(a[x] - b[x]);
    return m;
}

/* Random edits and brushes on a table store's session, and on the
 * symmetry-mapped views it serves: every view within the table's bound
 * of the direct render of its camera; edits of the boundary shell alone
 * leave it exact. */
void test_table_store_sessions(void)
{
    sc_context *ctx = sc_context_create(NULL);
    const int n = 12;
    sc_volume *vol = test_volume(ctx, n, n, n, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 81);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 52, 46);
    cd.dir[0] = 1, cd.dir[1] = 2, cd.dir[2] = 3;
    sc_camera *cam = NULL;
    CHECK_OK(sc_camera_create(ctx, &cd, vol, &cam));
    char path[128];
    table_path(path, sizeof path, "sess");
    sc_store *st = table_store(ctx, vol, cam, path);
    sc_store_info in;
    sc_store_get_info(st, &in);
    sc_table_info ti;
    CHECK_OK(sc_store_table_info(st, &ti));
    CHECK(in.version == 2 && in.page_count == 0);
    CHECK(ti.kind == SC_TABLE_GRID && sc_test_default_nodes(&ti) && ti.taps == 4);
    /* valid cubic on 12^3: interior coefficients 3..8 per axis */
    CHECK(ti.interior == 6 * 6 * 6 && ti.boundary == (uint64_t)n * n * n - 216);
    CHECK(ti.max_error > 0 && ti.max_error < 1e-6 * ti.max_weight);

    /* the store's render is the direct render */
    sc_image *img = NULL, *ref = NULL;
    CHECK_OK(sc_image_create(ctx, 52, 46, &img));
    CHECK_OK(sc_image_create(ctx, 52, 46, &ref));
    CHECK_OK(sc_store_render(st, sc_volume_coeffs(vol), 0, img));
    CHECK_OK(sc_render(vol, cam, NULL, ref));
    CHECK(test_rel_diff(sc_image_tau(img), sc_image_tau(ref), 52 * 46) < 1e-14);

    const size_t total = (size_t)n * n * n;
    sc_session *s = NULL;
    CHECK_OK(sc_session_create(ctx, st, sc_volume_coeffs(vol), NULL, &s));
    /* two mapped views: a mirror and a permutation of the axes */
    sc_view_map all[96];
    size_t nmaps;
    sc_store_views(st, all, &nmaps);
    CHECK(nmaps == 96);
    const size_t picks[2] = {17, 58};
    sc_camera *mcam[2] = {NULL, NULL};
    int others = 0; /* neither is the identity */
    for (int k = 0; k < 2; k++) {
        CHECK_OK(sc_session_add_view(s, st, &all[picks[k]], NULL));
        CHECK_OK(sc_store_map_camera(st, &all[picks[k]], &mcam[k]));
        others += sc_view_map_equal(&all[picks[k]], &all[0]) == 0;
    }
    CHECK(others == 2);
    /* boundary edits alone: exact */
    unsigned long long rs = 83;
    for (int it = 0; it < 40; it++) {
        sc_edit e = {SC_EDIT_ADD, (int32_t)(test_rand(&rs) * 3), (int32_t)(test_rand(&rs) * n),
                     (int32_t)(test_rand(&rs) * n), 50 * (test_rand(&rs) - 0.5)};
        CHECK_OK(sc_session_edit(s, &e, 1, NULL));
    }
    double tmax, worst = view_error(ctx, s, 0, vol, sc_session_coeffs(s), cam, &tmax);
    CHECK(worst <= 1e-12 * tmax);
    /* then interior edits and brushes */
    for (int it = 0; it < 120; it++) {
        if (it % 6 == 0) {
            sc_brush br = {SC_BRUSH_ADD,
                           {2 + 8 * test_rand(&rs), 2 + 8 * test_rand(&rs), 2 + 8 * test_rand(&rs)},
                           2.0, 20};
            CHECK_OK(sc_session_brush(s, &br, NULL));
        } else {
            sc_edit e = {it % 2 ? SC_EDIT_ADD : SC_EDIT_SET, (int32_t)(test_rand(&rs) * n),
                         (int32_t)(test_rand(&rs) * n), (int32_t)(test_rand(&rs) * n),
                         100 * test_rand(&rs)};
            CHECK_OK(sc_session_edit(s, &e, 1, NULL));
        }
    }
    double bound = 2 * ti.max_error * moved(sc_session_coeffs(s), sc_volume_coeffs(vol), total);
    const sc_camera *cams[3] = {cam, mcam[0], mcam[1]};
    for (int v = 0; v < 3; v++) {
        worst = view_error(ctx, s, v, vol, sc_session_coeffs(s), cams[v], &tmax);
        fprintf(stderr, "  table store view %d vs direct: %.3g (bound %.3g, max tau %.3g)\n", v,
                worst, bound, tmax);
        CHECK(worst <= bound + 1e-12 * tmax);
        CHECK(worst > 1e-15 * tmax); /* interpolated: not bit-exact */
    }
    sc_session_destroy(s);

    /* incremental shading on a table store: the touched rays recast, the
     * same hits as a full shaded render; and an editable region limits
     * the edits of a table store's sessions */
    {
        sc_session_opts so;
        sc_session_opts_init(&so);
        so.shading = 1;
        so.surface.iso = 50;
        sc_session *sh = NULL;
        CHECK_OK(sc_session_create(ctx, st, sc_volume_coeffs(vol), &so, &sh));
        sc_brush br = {SC_BRUSH_ADD, {6, 6, 6}, 2.5, 40};
        CHECK_OK(sc_session_brush(sh, &br, NULL));
        sc_volume_desc vd;
        sc_volume_get_desc(vol, &vd);
        vd.coeffs = sc_session_coeffs(sh);
        vd.copy_coeffs = 0;
        sc_volume *v2 = NULL;
        CHECK_OK(sc_volume_create(ctx, &vd, &v2));
        sc_render_opts ro;
        sc_render_opts_init(&ro);
        ro.shading = 1;
        ro.surface = so.surface;
        sc_image *a = NULL, *b = NULL;
        CHECK_OK(sc_image_create(ctx, 52, 46, &a));
        CHECK_OK(sc_image_create(ctx, 52, 46, &b));
        CHECK_OK(sc_session_image(sh, a));
        CHECK_OK(sc_render(v2, cam, &ro, b));
        int hits = 0, same = 1;
        for (size_t p = 0; p < 52 * 46; p++) {
            double za = sc_image_z(a)[p], zb = sc_image_z(b)[p];
            hits += isfinite(zb);
            same &= za == zb || fabs(za - zb) < 1e-9;
        }
        CHECK(hits > 100 && same);
        sc_image_destroy(a);
        sc_image_destroy(b);
        sc_volume_destroy(v2);
        sc_session_destroy(sh);

        char epath[140];
        snprintf(epath, sizeof epath, "%s.editable", path);
        sc_preprocess_opts po;
        sc_preprocess_opts_init(&po);
        po.has_editable = 1;
        for (int a2 = 0; a2 < 3; a2++)
            po.editable_lo[a2] = 2, po.editable_hi[a2] = 9;
        CHECK_OK(sc_preprocess(vol, cam, epath, &po));
        sc_store *es = NULL;
        CHECK_OK(sc_store_open(ctx, epath, NULL, &es));
        sc_store_info ei;
        sc_store_get_info(es, &ei);
        CHECK(ei.version == 2 && !ei.has_base && ei.editable_lo[0] == 2 && ei.editable_hi[2] == 9);
        sc_session *e = NULL;
        CHECK_OK(sc_session_create(ctx, es, sc_volume_coeffs(vol), NULL, &e));
        sc_edit in_region = {SC_EDIT_ADD, 4, 5, 6, 10}, outside = {SC_EDIT_ADD, 10, 5, 6, 10};
        CHECK_OK(sc_session_edit(e, &in_region, 1, NULL));
        CHECK(sc_session_edit(e, &outside, 1, NULL) == SC_RANGE);
        sc_context_error(ctx, NULL);
        sc_session_destroy(e);
        sc_store_close(es);
        unlink(epath);
    }

    /* the footprint query: interior from the table, boundary exact */
    sc__builder bd;
    CHECK(sc__builder_init(&bd, ctx, 1));
    const int32_t cs[3][3] = {{5, 6, 4}, {0, 3, 11}, {2, 2, 2}};
    sc_store_entry ent[4096];
    for (int k = 0; k < 3; k++) {
        size_t cnt = 0;
        CHECK_OK(sc_store_footprint(st, cs[k][0], cs[k][1], cs[k][2], ent, 4096, &cnt));
        int32_t c1[3] = {cs[k][0] + 1, cs[k][1] + 1, cs[k][2] + 1}, one[3] = {1, 1, 1};
        CHECK_OK(sc__brick_footprints(&bd, vol, cam, cs[k], c1, one));
        /* every exact entry is given, within the bound (exactly on the
         * boundary); what else is given is within the bound of 0 */
        int interior = k == 0;
        double tol = interior ? 2 * ti.max_error : 1e-15, worst = 0;
        size_t found = 0;
        for (size_t e = 0; e < cnt; e++) {
            double want = 0;
            for (size_t x = 0; x < bd.lists[0].n; x++)
                if (bd.lists[0].e[x].row == ent[e].row && bd.lists[0].e[x].col == ent[e].col) {
                    want = bd.lists[0].e[x].w;
                    found++;
                }
            worst = test_worst(worst, fabs(ent[e].weight - want));
        }
        if (getenv("TABLE_VERBOSE"))
            fprintf(stderr, "  footprint %d: %zu entries, exact %zu, found %zu, worst %.3g\n", k,
                    cnt, bd.lists[0].n, found, worst);
        CHECK(found == bd.lists[0].n);
        CHECK(interior || cnt == bd.lists[0].n);
        CHECK(worst <= tol);
    }
    sc__builder_free(&bd);

    /* a storeless session on a perspective view has no table */
    sc_camera_desc pd;
    sc_camera_desc_init(&pd, 30, 30);
    pd.eye[0] = -20, pd.eye[1] = 5, pd.eye[2] = 6;
    pd.projection = SC_PERSPECTIVE;
    sc_camera *pc = NULL;
    CHECK_OK(sc_camera_create(ctx, &pd, vol, &pc));
    sc_session *ps = NULL;
    CHECK_OK(sc_session_create_storeless(ctx, vol, pc, NULL, &ps));
    CHECK_OK(sc_session_view_table(ps, 0, &ti));
    CHECK(ti.kind == SC_TABLE_NONE);
    sc_preprocess_opts po;
    sc_preprocess_opts_init(&po);
    po.footprints = SC_FOOTPRINTS_TABLE;
    CHECK(sc_preprocess(vol, pc, path, &po) == SC_INVALID_ARGUMENT);
    const char *msg = NULL;
    CHECK(sc_context_error(ctx, &msg) == SC_INVALID_ARGUMENT && strstr(msg, "orthographic"));
    sc_session_destroy(ps);
    sc_camera_destroy(pc);

    for (int k = 0; k < 2; k++)
        sc_camera_destroy(mcam[k]);
    sc_image_destroy(img);
    sc_image_destroy(ref);
    sc_store_close(st);
    unlink(path);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

static void copy_file(const char *from, const char *to, unsigned char **bytes, size_t *n)
{
    FILE *f = fopen(from, "rb");
    fseek(f, 0, SEEK_END);
    *n = (size_t)ftell(f);
    fseek(f, 0, SEEK_SET);
    *bytes = malloc(*n);
    CHECK(fread(*bytes, 1, *n, f) == *n);
    fclose(f);
    f = fopen(to, "wb");
    fwrite(*bytes, 1, *n, f);
    fclose(f);
}

static void write_file(const char *path, const unsigned char *b, size_t n)
{
    FILE *f = fopen(path, "wb");
    fwrite(b, 1, n, f);
    fclose(f);
}

static void expect_refused(sc_context *ctx, const char *path, const char *why)
{
    sc_store *s = NULL;
    sc_status st = sc_store_open(ctx, path, NULL, &s);
    const char *msg = NULL;
    sc_context_error(ctx, &msg);
    if (st != SC_FORMAT || !msg || !strstr(msg, why))
        fprintf(stderr, "  expected SC_FORMAT with '%s', got %s: %s\n", why, sc_status_string(st),
                msg ? msg : "(none)");
    CHECK(st == SC_FORMAT && !s && msg && strstr(msg, why));
    sc_store_close(s);
}

/* Damaged and forged table stores: every one refused with the reason. */
void test_table_store_damage(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 9, 9, 9, 3, 3, 3, SC_DOMAIN_FULL, -5, 10, 85);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 24, 20);
    cd.dir[0] = -1, cd.dir[1] = 0.5, cd.dir[2] = 2;
    sc_camera *cam = NULL;
    CHECK_OK(sc_camera_create(ctx, &cd, vol, &cam));
    char path[128], bad[140];
    table_path(path, sizeof path, "dmg");
    snprintf(bad, sizeof bad, "%s.bad", path);
    sc_store *st = table_store(ctx, vol, cam, path);
    sc_store_close(st);
    unsigned char *b;
    size_t n;
    copy_file(path, bad, &b, &n);
    uint64_t toff = sc__get_u64(b + SH_TABLE_OFFSET), tb = sc__get_u64(b + SH_TABLE_BYTES);
    CHECK(toff == 1024 && tb > 64 && toff + tb + 4 == n);
    unsigned char *c = malloc(n);
    /* a flipped node */
    memcpy(c, b, n);
    c[toff + 64 + 8 * 100 + 3] ^= 0x10;
    write_file(bad, c, n);
    expect_refused(ctx, bad, "footprint table checksum");
    /* a negative node under a recomputed checksum */
    memcpy(c, b, n);
    sc__put_f64(c + toff + 64 + 8 * 7, -1e-3);
    sc__put_u32(c + toff + tb - 4, sc__crc32c(0, c + toff, (size_t)tb - 4));
    write_file(bad, c, n);
    expect_refused(ctx, bad, "node 7");
    /* another node count under a recomputed checksum */
    memcpy(c, b, n);
    sc__put_u32(c + toff + 8, 8);
    sc__put_u32(c + toff + tb - 4, sc__crc32c(0, c + toff, (size_t)tb - 4));
    write_file(bad, c, n);
    expect_refused(ctx, bad, "footprint table of");
    /* the table's extent forged */
    memcpy(c, b, n);
    sc__put_u32(c + toff + 16, sc__get_u32(c + toff + 16) + 1);
    sc__put_u32(c + toff + tb - 4, sc__crc32c(0, c + toff, (size_t)tb - 4));
    write_file(bad, c, n);
    expect_refused(ctx, bad, "does not match the store's view");
    /* the table flag on a version 1 header */
    memcpy(c, b, n);
    sc__put_u32(c + SH_VERSION, 1);
    sc__put_u32(c + SH_CRC, sc__crc32c(0, c, SH_CRC));
    write_file(bad, c, n);
    expect_refused(ctx, bad, "flags");
    /* a placement (forged under a recomputed checksum) whose footprint
     * no table can hold */
    memcpy(c, b, n);
    for (int r = 0; r < 3; r++)
        sc__put_f64(c + SH_PLACEMENT + 8 * (4 * r + r), 1e12);
    sc__put_u32(c + SH_CRC, sc__crc32c(0, c, SH_CRC));
    write_file(bad, c, n);
    expect_refused(ctx, bad, "too many for a table");
    /* the table past the end of the file */
    memcpy(c, b, n);
    sc__put_u64(c + SH_TABLE_BYTES, tb + 100);
    sc__put_u32(c + SH_CRC, sc__crc32c(0, c, SH_CRC));
    write_file(bad, c, n);
    expect_refused(ctx, bad, "outside the file");
    /* truncated */
    write_file(bad, b, n - 9);
    expect_refused(ctx, bad, "truncated");
    /* and the untouched copy opens */
    write_file(bad, b, n);
    CHECK_OK(sc_store_open(ctx, bad, NULL, &st));
    sc_store_close(st);
    free(b);
    free(c);
    unlink(bad);
    unlink(path);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}
