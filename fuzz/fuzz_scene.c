/* fuzz_scene.c -- the scene-file parser on arbitrary bytes (written to a
 * scratch file beside a small coefficient file the scene may name): it
 * loads a scene or fails with a message naming the file.  A scene that
 * loads is rendered in colour at 4x4 (its patches' placements as the
 * bytes made them): finite pixels with alpha in [0, 1], or a refusal
 * with a message (a camera that cannot frame it).
 * One it renders is also a storeless scene session in colour: after a
 * brush placed by the bytes, its colour is sc_scene_render_color of its
 * coefficients, to the bit.  Then without a transfer function: the
 * patches' colour volumes (a scene may name c.npy, p.npy's colours) render
 * the same way, or are refused with a message; one that renders is a
 * session in colour with them too, held to the render the same way. */
#include "splinecast_scene.h"

#include <math.h>

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char dir[64];
/* c.npy's channels (the only colour volume a scene that loads can name:
 * any other file's shape is refused) */
static double cchan[3][4 * 4 * 4];

#define MUST(c)                                                        \
    do {                                                               \
        if (!(c)) {                                                    \
            if (getenv("FUZZ_DEBUG"))                                  \
                fprintf(stderr, "fuzz_scene.c:%d: %s\n", __LINE__, #c); \
            abort();                                                   \
        }                                                              \
    } while (0)

/* A 4x4 coloured image's pixels: finite, alpha in [0, 1], the estimate
 * >= 0. */
static void check_pixels(const double *rgba, const double *err)
{
    for (int p = 0; p < 16; p++)
        MUST(isfinite(rgba[4 * p]) && isfinite(rgba[4 * p + 1]) && isfinite(rgba[4 * p + 2]) &&
             rgba[4 * p + 3] >= 0 && rgba[4 * p + 3] <= 1 && err[p] >= 0);
}

/* A brush somewhere in the scene's world (from the bytes), in a coloured
 * scene session, against a render of the coefficients it leaves (without
 * a transfer function, with c.npy as each patch's colour volume). */
static void colored_session(sc_context *ctx, const sc_scene *s, const sc_camera *cam,
                            const sc_color_opts *o, const uint8_t *data, size_t size)
{
    sc_session_opts so;
    sc_session_opts_init(&so);
    so.threads = 1;
    so.table_nodes = -1; /* footprints integrated exactly: no table to build each run */
    sc_scene_session *ss = NULL;
    if (sc_scene_session_create_storeless(ctx, s, cam, &so, &ss) != SC_OK) {
        const char *msg = NULL;
        MUST(sc_context_error(ctx, &msg) != SC_OK && msg && *msg);
        return;
    }
    MUST(sc_scene_session_set_color(ss, o) == SC_OK);
    uint32_t h = 2166136261u; /* FNV-1a of the bytes: where the brush goes */
    for (size_t i = 0; i < size; i++)
        h = (h ^ data[i]) * 16777619u;
    double lo[3], hi[3]; /* in a patch's world box */
    sc_volume_domain_box(sc_scene_patch(s, (int)(h >> 24) % sc_scene_patch_count(s)), NULL, NULL,
                         lo, hi);
    sc_brush b = {SC_BRUSH_ADD, {0, 0, 0}, 1.5, 3.0};
    for (int a = 0; a < 3; a++)
        b.center[a] = lo[a] + (hi[a] - lo[a]) * ((h >> (8 * a)) & 255) / 255.0;
    sc_rect r;
    if (sc_scene_session_brush(ss, &b, &r) != SC_OK) {
        const char *msg = NULL;
        MUST(sc_context_error(ctx, &msg) != SC_OK && msg && *msg);
    }
    sc_scene *now = NULL;
    MUST(sc_scene_create(ctx, &now) == SC_OK);
    for (int p = 0; p < sc_scene_patch_count(s); p++) {
        sc_volume_desc d;
        sc_volume_get_desc(sc_scene_patch(s, p), &d);
        d.coeffs = sc_scene_session_coeffs(ss, p, NULL);
        MUST(sc_scene_add_patch(now, &d, NULL) == SC_OK);
        if (!o->transfer) {
            const double *rgb[3] = {cchan[0], cchan[1], cchan[2]};
            MUST(sc_scene_set_patch_color(now, p, rgb) == SC_OK);
        }
    }
    double want[4 * 16], we[16], got[4 * 16], ge[16];
    MUST(sc_scene_render_color(now, cam, o, SC_RAY_SETUP_PLAIN, want, we) == SC_OK);
    MUST(sc_scene_session_color(ss, NULL, got, ge) == SC_OK);
    MUST(!memcmp(want, got, sizeof want) && !memcmp(we, ge, sizeof we));
    sc_scene_destroy(now);
    sc_scene_session_destroy(ss);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    sc_context *ctx = sc_context_create(NULL);
    if (!dir[0]) {
        snprintf(dir, sizeof dir, "/tmp/splinecast-fuzz-scene-%d", (int)getpid());
        char cmd[160];
        snprintf(cmd, sizeof cmd, "mkdir -p %s", dir);
        if (system(cmd) != 0)
            abort();
        double P[4 * 4 * 4];
        for (int i = 0; i < 4 * 4 * 4; i++)
            P[i] = (i * 37 % 11) - 2.0; /* some negative: clamped density */
        int64_t dims[3] = {4, 4, 4};
        char npy[128];
        snprintf(npy, sizeof npy, "%s/p.npy", dir);
        sc_npy_write(ctx, npy, P, 3, dims);
        /* c.npy: a colour volume for p.npy's mesh, shape (4, 4, 4, 3) */
        snprintf(npy, sizeof npy, "%s/c.npy", dir);
        FILE *cf = fopen(npy, "wb");
        if (!cf)
            abort();
        char head[118];
        int len = snprintf(head, sizeof head,
                           "{'descr': '<f8', 'fortran_order': False, 'shape': (4, 4, 4, 3), }");
        memset(head + len, ' ', sizeof head - 1 - len);
        head[sizeof head - 1] = '\n';
        unsigned char pre[10] = {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0, sizeof head, 0};
        fwrite(pre, 1, sizeof pre, cf);
        fwrite(head, 1, sizeof head, cf);
        for (int i = 0; i < 4 * 4 * 4 * 3; i++) {
            double v = (i * 13 % 7) / 6.0;
            cchan[i % 3][i / 3] = v;
            fwrite(&v, sizeof v, 1, cf);
        }
        fclose(cf);
    }
    char path[128];
    snprintf(path, sizeof path, "%s/scene.json", dir);
    FILE *f = fopen(path, "wb");
    if (!f)
        abort();
    fwrite(data, 1, size, f);
    fclose(f);
    sc_scene *s = NULL;
    sc_status st = sc_scene_load(ctx, path, &s);
    if (st == SC_OK) {
        if (sc_scene_patch_count(s) < 1)
            abort();
        sc_camera_desc cd;
        sc_camera_desc_init(&cd, 4, 4);
        cd.dir[0] = 1, cd.dir[1] = 0.5, cd.dir[2] = 0.25;
        sc_camera *cam = NULL;
        if (sc_scene_camera(s, &cd, &cam) == SC_OK) {
            const double tq[2] = {0, 8}, trgb[6] = {1, 0, 0, 0, 0, 1};
            sc_transfer tf = {2, tq, trgb, 1.0};
            sc_color_opts o;
            sc_color_opts_init(&o);
            o.sigma = 0.1;
            o.threads = 1;
            o.max_pieces = 2000;
            /* the transfer function, then the patches' own colour volumes
             * (where every patch has one) */
            for (int pass = 0; pass < 2; pass++) {
                o.transfer = pass ? NULL : &tf;
                double rgba[4 * 16], err[16];
                if (sc_scene_render_color(s, cam, &o, SC_RAY_SETUP_PLAIN, rgba, err) == SC_OK) {
                    check_pixels(rgba, err);
                    colored_session(ctx, s, cam, &o, data, size);
                } else {
                    const char *msg = NULL;
                    if (sc_context_error(ctx, &msg) == SC_OK || !msg || !*msg)
                        abort();
                }
            }
            sc_camera_destroy(cam);
        } else {
            sc_context_error(ctx, NULL);
        }
        sc_scene_destroy(s);
    } else {
        const char *msg = NULL;
        if (sc_context_error(ctx, &msg) == SC_OK || !msg || !strstr(msg, "scene.json"))
            abort();
    }
    sc_context_destroy(ctx);
    return 0;
}
