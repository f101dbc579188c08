/* fuzz_scene.c -- the scene-file parser on arbitrary bytes (written to a
 * scratch file beside a small coefficient file the scene may name): it
 * loads a scene or fails with a message naming the file. */
#include "splinecast_scene.h"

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
        double P[4 * 4 * 4] = {0};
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
        sc_scene_destroy(s);
    } else {
        const char *msg = NULL;
        if (sc_context_error(ctx, &msg) == SC_OK || !msg || !strstr(msg, "scene.json"))
            abort();
    }
    sc_context_destroy(ctx);
    return 0;
}
