/* test_symmetry.c -- one store, several views (docs/sessions.md, the symmetry rule): the six
 * axis views from one +z store, an oblique store's signed-permutation
 * views, the subgroup of a non-cube mesh, refusals. */
#include "splinecast_session.h"
#include "test_list.h"
#include "test_util.h"

#include <math.h>
#include <string.h>
#include <unistd.h>

/* Render through map, and directly with desc; check the difference
 * against the per-pixel bound sum |P| delta over the stored entries. */
static void check_view(sc_context *ctx, sc_store *s, const sc_view_map *m, sc_volume *vol,
                       const sc_camera_desc *desc, int *bad)
{
    sc_store_info in;
    sc_store_get_info(s, &in);
    int W = in.camera.width, H = in.camera.height;
    sc_image *a = NULL, *b = NULL;
    sc_camera *cam = NULL;
    CHECK_OK(sc_image_create(ctx, W, H, &a));
    CHECK_OK(sc_image_create(ctx, W, H, &b));
    CHECK_OK(sc_store_render_view(s, m, sc_volume_coeffs(vol), 1, a));
    CHECK_OK(sc_camera_create(ctx, desc, vol, &cam));
    CHECK_OK(sc_render(vol, cam, NULL, b));
    /* the served camera is the one asked for */
    sc_camera *served = NULL;
    CHECK_OK(sc_store_map_camera(s, m, &served));
    sc_camera_info x, y;
    sc_camera_get_info(served, &x);
    sc_camera_get_info(cam, &y);
    for (int k = 0; k < 3; k++) {
        CHECK_CLOSE(x.dir[k], y.dir[k], 0, 1e-12);
        CHECK_CLOSE(x.right[k], y.right[k], 0, 1e-12);
        CHECK_CLOSE(x.upv[k], y.upv[k], 0, 1e-12);
        CHECK_CLOSE(x.center[k], y.center[k], 0, 1e-9);
    }
    CHECK_CLOSE(x.pixel_size, y.pixel_size, 1e-12, 0);
    /* bound: the entries of g^-1(c) at the mirrored column */
    const double *P = sc_volume_coeffs(vol);
    int n = in.dims[0];
    double *bound = calloc((size_t)W * H, sizeof *bound);
    sc_store_entry *ent = malloc(sizeof *ent * W * H);
    char text[32];
    sc_view_map_format(m, text);
    int det = 1, inv = 0;
    for (int k = 0; k < 3; k++) {
        det *= m->sign[k];
        for (int l = k + 1; l < 3; l++)
            inv += m->perm[k] > m->perm[l];
    }
    int mirror = ((inv % 2 ? -det : det) < 0) != (m->reversed != 0);
    double step = in.max_weight / 255 * (1 + 1e-12);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            for (int k = 0; k < n; k++) {
                int c[3] = {i, j, k}, g[3];
                for (int a2 = 0; a2 < 3; a2++) {
                    int v = c[m->perm[a2]];
                    g[a2] = m->sign[a2] > 0 ? v : n - 1 - v;
                }
                size_t cnt = 0;
                CHECK_OK(sc_store_footprint(s, i, j, k, ent, (size_t)W * H, &cnt));
                double Pg = fabs(P[(g[0] * n + g[1]) * n + g[2]]);
                for (size_t e = 0; e < cnt; e++) {
                    int col = mirror ? W - 1 - ent[e].col : ent[e].col;
                    bound[ent[e].row * W + col] += Pg * step;
                }
            }
    int over = 0;
    for (int p = 0; p < W * H; p++) {
        double d = fabs(sc_image_tau(a)[p] - sc_image_tau(b)[p]);
        over += !(d <= bound[p] + 1e-9 * (1 + fabs(sc_image_tau(b)[p]))); /* NaN counts */
        over += sc_image_alpha(a)[p] != sc_image_alpha(b)[p];
    }
    if (over) {
        fprintf(stderr, "  view %s: %d pixels outside the bound\n", text, over);
        (*bad)++;
    }
    free(bound);
    free(ent);
    sc_camera_destroy(served);
    sc_camera_destroy(cam);
    sc_image_destroy(a);
    sc_image_destroy(b);
}

static sc_store *make_store(sc_context *ctx, sc_volume *vol, const sc_camera_desc *cd,
                            const char *path)
{
    sc_camera *cam = NULL;
    CHECK_OK(sc_camera_create(ctx, cd, vol, &cam));
    sc_preprocess_opts po;
    sc_preprocess_opts_init(&po);
    po.footprints = SC_FOOTPRINTS_PAGES; /* a page store is what this tests */
    po.brick = 4;
    CHECK_OK(sc_preprocess(vol, cam, path, &po));
    sc_camera_destroy(cam);
    sc_store *s = NULL;
    CHECK_OK(sc_store_open(ctx, path, NULL, &s));
    return s;
}

void test_symmetry_six_axis_views(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 9, 9, 9, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 71);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 28, 28);
    sc_camera_desc_axis(&cd, "+z");
    char path[128];
    snprintf(path, sizeof path, "/tmp/splinecast-sym-%d.scs", (int)getpid());
    sc_store *s = make_store(ctx, vol, &cd, path);
    static const char *const AXES[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};
    int bad = 0;
    for (int a = 0; a < 6; a++) {
        sc_view_map m;
        CHECK_OK(sc_store_map_axis(s, AXES[a], &m));
        sc_camera_desc want;
        sc_camera_desc_init(&want, 28, 28);
        sc_camera_desc_axis(&want, AXES[a]);
        check_view(ctx, s, &m, vol, &want, &bad);
    }
    CHECK(bad == 0);
    size_t n;
    sc_view_map all[96];
    sc_store_views(s, all, &n);
    CHECK(n == 96);
    sc_store_close(s);
    unlink(path);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

/* An oblique store: every signed permutation of its direction, with and
 * without reversal, against the direct render of that camera. */
void test_symmetry_oblique_group(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 8, 8, 8, 3, 3, 3, SC_DOMAIN_FULL, -20, 100, 73);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 26, 22);
    cd.dir[0] = 1, cd.dir[1] = 2, cd.dir[2] = 3;
    char path[128];
    snprintf(path, sizeof path, "/tmp/splinecast-symo-%d.scs", (int)getpid());
    sc_store *s = make_store(ctx, vol, &cd, path);
    sc_view_map all[96];
    size_t n;
    sc_store_views(s, all, &n);
    CHECK(n == 96);
    sc_store_info in;
    sc_store_get_info(s, &in);
    int bad = 0;
    for (size_t v = 0; v < n; v += 5) { /* a spread of 20 elements */
        sc_camera_desc want;
        sc_camera_desc_init(&want, 26, 22);
        for (int a = 0; a < 3; a++) {
            want.dir[a] = all[v].sign[a] * in.camera.dir[all[v].perm[a]];
            want.up[a] = all[v].sign[a] * in.camera.upv[all[v].perm[a]];
            if (all[v].reversed)
                want.dir[a] = -want.dir[a];
        }
        want.flags |= SC_CAMERA_HAS_UP;
        check_view(ctx, s, &all[v], vol, &want, &bad);
    }
    CHECK(bad == 0);
    /* an oblique store is not an axis view */
    sc_view_map m;
    CHECK(sc_store_map_axis(s, "+x", &m) == SC_UNSUPPORTED);
    sc_context_error(ctx, NULL);
    sc_store_close(s);
    unlink(path);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

/* A 10x10x12 mesh allows only the symmetries that keep z: 2 x 8, each
 * with and without reversal; the others are refused with the reason. */
void test_symmetry_subgroup_and_refusals(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 10, 10, 12, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 75);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 20, 20);
    sc_camera_desc_axis(&cd, "+z");
    char path[128];
    snprintf(path, sizeof path, "/tmp/splinecast-symn-%d.scs", (int)getpid());
    sc_store *s = make_store(ctx, vol, &cd, path);
    sc_view_map all[96];
    size_t n;
    sc_store_views(s, all, &n);
    CHECK(n == 32);
    for (size_t v = 0; v < n; v++)
        CHECK(all[v].perm[2] == 2);
    sc_view_map m;
    CHECK_OK(sc_view_map_parse(ctx, "z,y,x", &m));
    CHECK(sc_store_check_map(s, &m) == SC_UNSUPPORTED);
    const char *msg = NULL;
    sc_context_error(ctx, &msg);
    CHECK(msg && strstr(msg, "exchanges axes x and z"));
    CHECK(sc_store_map_axis(s, "+x", &m) == SC_UNSUPPORTED); /* would need z <-> x */
    sc_context_error(ctx, NULL);
    CHECK_OK(sc_store_map_axis(s, "-z", &m)); /* reversal is always allowed */
    int bad = 0;
    sc_camera_desc want;
    sc_camera_desc_init(&want, 20, 20);
    sc_camera_desc_axis(&want, "-z");
    check_view(ctx, s, &m, vol, &want, &bad);
    CHECK(bad == 0);
    /* parse and format */
    const char *good[] = {"x,y,z", "-y,x,z", "z,-x,-y:reversed", "identity"};
    for (int k = 0; k < 4; k++) {
        char buf[32];
        CHECK_OK(sc_view_map_parse(ctx, good[k], &m));
        sc_view_map_format(&m, buf);
        CHECK(k == 3 ? !strcmp(buf, "x,y,z") : !strcmp(buf, good[k]));
    }
    const char *badt[] = {"x,x,z", "x,y", "x,y,z:rev", "a,b,c", "x;y;z", ""};
    for (int k = 0; k < 6; k++) {
        CHECK(sc_view_map_parse(ctx, badt[k], &m) == SC_INVALID_ARGUMENT);
        sc_context_error(ctx, NULL);
    }
    sc_store_close(s);
    unlink(path);
    /* a perspective store cannot reverse; a sheared placement serves only itself */
    sc_camera_desc pd;
    sc_camera_desc_init(&pd, 16, 16);
    pd.projection = SC_PERSPECTIVE;
    pd.eye[0] = 40, pd.eye[1] = 30, pd.eye[2] = -20;
    s = make_store(ctx, vol, &pd, path);
    CHECK_OK(sc_view_map_parse(ctx, "x,y,z:reversed", &m));
    CHECK(sc_store_check_map(s, &m) == SC_UNSUPPORTED);
    sc_context_error(ctx, &msg);
    CHECK(msg && strstr(msg, "perspective"));
    CHECK_OK(sc_view_map_parse(ctx, "-x,y,z", &m));
    bad = 0;
    sc_camera_desc pw = pd;
    sc_store_info in;
    sc_store_get_info(s, &in);
    double cx = 0.5 * (3 + 10); /* domain centre along x */
    pw.eye[0] = 2 * cx - pd.eye[0];
    pw.flags |= SC_CAMERA_HAS_UP | SC_CAMERA_HAS_TARGET;
    for (int a = 0; a < 3; a++) {
        pw.up[a] = (a == 0 ? -1 : 1) * in.camera.upv[a];
        pw.target[a] = in.camera.center[a];
    }
    pw.target[0] = 2 * cx - in.camera.center[0];
    check_view(ctx, s, &m, vol, &pw, &bad);
    CHECK(bad == 0);
    sc_store_close(s);
    unlink(path);
    sc_volume_desc vd;
    sc_volume_get_desc(vol, &vd);
    vd.placement[1] = 0.3; /* shear */
    sc_volume *sheared = NULL;
    CHECK_OK(sc_volume_create(ctx, &vd, &sheared));
    s = make_store(ctx, sheared, &cd, path);
    sc_store_views(s, all, &n);
    CHECK(n == 1);
    CHECK_OK(sc_view_map_parse(ctx, "-x,y,z", &m));
    CHECK(sc_store_check_map(s, &m) == SC_UNSUPPORTED);
    sc_context_error(ctx, &msg);
    CHECK(msg && strstr(msg, "uniform scale"));
    sc_store_close(s);
    unlink(path);
    sc_volume_destroy(sheared);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

/* A session with four views of one coefficient set: the +z store's own,
 * two mapped axis views of it, and a storeless perspective camera.  After
 * random edits and brushes each view equals its own full render: tau from
 * the store through the map (or directly), z and normals by ray casting. */
void test_symmetry_multiview_session(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 10, 10, 10, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 77);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 30, 30);
    sc_camera_desc_axis(&cd, "+z");
    char path[128];
    snprintf(path, sizeof path, "/tmp/splinecast-symv-%d.scs", (int)getpid());
    sc_store *s = make_store(ctx, vol, &cd, path);
    sc_session_opts so;
    sc_session_opts_init(&so);
    so.shading = 1;
    so.surface.iso = 60;
    sc_session *ses = NULL;
    CHECK_OK(sc_session_create(ctx, s, sc_volume_coeffs(vol), &so, &ses));
    static const char *const AX[2] = {"-x", "+y"};
    sc_view_map maps[3];
    sc_view_map_identity(&maps[0]);
    for (int a = 0; a < 2; a++) {
        CHECK_OK(sc_store_map_axis(s, AX[a], &maps[1 + a]));
        int idx = -1;
        CHECK_OK(sc_session_add_view(ses, s, &maps[1 + a], &idx));
        CHECK(idx == 1 + a);
    }
    sc_camera_desc pd;
    sc_camera_desc_init(&pd, 24, 20);
    pd.projection = SC_PERSPECTIVE;
    pd.eye[0] = 30, pd.eye[1] = 25, pd.eye[2] = -15;
    sc_camera *pcam = NULL;
    CHECK_OK(sc_camera_create(ctx, &pd, vol, &pcam));
    CHECK_OK(sc_session_add_camera(ses, pcam, NULL));
    CHECK(sc_session_view_count(ses) == 4);
    unsigned long long rs = 79;
    for (int it = 0; it < 40; it++) {
        if (it % 3 == 0) {
            sc_brush br = {(sc_brush_op)(int)(4 * test_rand(&rs)),
                           {4 + 7 * test_rand(&rs), 4 + 7 * test_rand(&rs), 4 + 7 * test_rand(&rs)},
                           1.5 + 2 * test_rand(&rs), 0};
            br.amount = br.op == SC_BRUSH_SMOOTH ? test_rand(&rs) : 70 * test_rand(&rs);
            CHECK_OK(sc_session_brush(ses, &br, NULL));
        } else {
            sc_edit e = {SC_EDIT_ADD, (int32_t)(10 * test_rand(&rs)), (int32_t)(10 * test_rand(&rs)),
                         (int32_t)(10 * test_rand(&rs)), 60 * (test_rand(&rs) - 0.5)};
            CHECK_OK(sc_session_edit(ses, &e, 1, NULL));
        }
    }
    sc_volume_desc vd;
    sc_volume_get_desc(vol, &vd);
    vd.coeffs = sc_session_coeffs(ses);
    vd.copy_coeffs = 0;
    sc_volume *now = NULL;
    CHECK_OK(sc_volume_create(ctx, &vd, &now));
    int bad = 0;
    for (int v = 0; v < 4; v++) {
        sc_camera *cam = NULL;
        if (v < 3)
            CHECK_OK(sc_store_map_camera(s, &maps[v], &cam));
        else
            cam = pcam;
        sc_camera_info ci;
        sc_camera_get_info(cam, &ci);
        sc_image *inc = NULL, *tau_full = NULL, *shade_full = NULL;
        CHECK_OK(sc_image_create(ctx, ci.width, ci.height, &inc));
        CHECK_OK(sc_image_create(ctx, ci.width, ci.height, &tau_full));
        CHECK_OK(sc_image_create(ctx, ci.width, ci.height, &shade_full));
        CHECK_OK(sc_session_view_image(ses, v, inc));
        sc_render_opts ro;
        sc_render_opts_init(&ro);
        ro.shading = 1;
        ro.surface.iso = 60;
        CHECK_OK(sc_render(now, cam, &ro, shade_full));
        if (v < 3)
            CHECK_OK(sc_store_render_view(s, &maps[v], sc_session_coeffs(ses), 1, tau_full));
        const double *ref = v < 3 ? sc_image_tau(tau_full) : sc_image_tau(shade_full);
        size_t np = (size_t)ci.width * ci.height;
        double scale = 0;
        for (size_t p = 0; p < np; p++)
            scale = fabs(ref[p]) > scale ? fabs(ref[p]) : scale;
        for (size_t p = 0; p < np; p++) {
            if (!(fabs(sc_image_tau(inc)[p] - ref[p]) <= 1e-9 * scale))
                bad++;
            double za = sc_image_z(inc)[p], zb = sc_image_z(shade_full)[p];
            if (!(za == zb || fabs(za - zb) <= 1e-9 * (1 + fabs(zb))))
                bad++;
            for (int k = 0; k < 3; k++)
                if (!(fabs(sc_image_normal(inc)[3 * p + k] - sc_image_normal(shade_full)[3 * p + k]) <= 1e-9))
                    bad++;
        }
        if (bad)
            fprintf(stderr, "  view %d: %d mismatches\n", v, bad);
        sc_image_destroy(inc);
        sc_image_destroy(tau_full);
        sc_image_destroy(shade_full);
        if (v < 3)
            sc_camera_destroy(cam);
    }
    CHECK(bad == 0);
    /* a store of another mesh is refused */
    sc_volume *other = test_volume(ctx, 9, 10, 10, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 78);
    char path2[160];
    snprintf(path2, sizeof path2, "%s.other", path);
    sc_store *s2 = make_store(ctx, other, &cd, path2);
    CHECK(sc_session_add_view(ses, s2, NULL, NULL) == SC_INVALID_ARGUMENT);
    sc_context_error(ctx, NULL);
    sc_store_close(s2);
    unlink(path2);
    sc_volume_destroy(other);
    sc_volume_destroy(now);
    sc_camera_destroy(pcam);
    sc_session_destroy(ses);
    sc_store_close(s);
    unlink(path);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}
