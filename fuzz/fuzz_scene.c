/* fuzz_scene.c -- the scene-file parser on arbitrary bytes (written to a
 * scratch file beside a small coefficient file the scene may name): it
 * loads a scene or fails with a message naming the file.  A scene that
 * loads is rendered in colour at 4x4 (its patches' placements as the
 * bytes made them): finite pixels with alpha in [0, 1], or a refusal
 * with a message (overlapping patches, a camera that cannot frame it). */
#include "splinecast_scene.h"

#include <math.h>

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char dir[64];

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
            o.transfer = &tf;
            o.sigma = 0.1;
            o.threads = 1;
            o.max_pieces = 2000;
            double rgba[4 * 16], err[16];
            sc_status cs = sc_scene_render_color(s, cam, &o, SC_RAY_SETUP_PLAIN, rgba, err);
            if (cs == SC_OK) {
                for (int p = 0; p < 16; p++)
                    if (!isfinite(rgba[4 * p]) || !isfinite(rgba[4 * p + 1]) ||
                        !isfinite(rgba[4 * p + 2]) || !(rgba[4 * p + 3] >= 0) ||
                        !(rgba[4 * p + 3] <= 1) || !(err[p] >= 0))
                        abort();
            } else {
                const char *msg = NULL;
                if (sc_context_error(ctx, &msg) == SC_OK || !msg || !*msg)
                    abort();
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
