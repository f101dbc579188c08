/* fuzz_scene_store.c -- the scene store reader (header, patch table, the
 * patch stores behind it) on arbitrary bytes, through an in-memory sc_io.
 * The first input byte chooses whether the table checksum is recomputed
 * first, so that mutations also reach the checks behind it.  Open, the
 * numbering, and each patch's info and full render must either work or
 * fail with a message, never crash. */
#include "fuzz_mem_io.h"
#include "sc_store_format.h"
#include "splinecast_scene.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    fuzz_file.len = size - 1;
    fuzz_file.buf = malloc(fuzz_file.len ? fuzz_file.len : 1);
    memcpy(fuzz_file.buf, data + 1, fuzz_file.len);
    if ((data[0] & 1) && fuzz_file.len >= 64) {
        uint32_t n = sc__get_u32(fuzz_file.buf + 16);
        size_t hb = 64 + (size_t)n * 48 + 4;
        if (n < 4096 && hb <= fuzz_file.len)
            sc__put_u32(fuzz_file.buf + hb - 4, sc__crc32c(0, fuzz_file.buf, hb - 4));
    }
    sc_context *ctx = sc_context_create(NULL);
    sc_store_open_opts oo;
    sc_store_open_opts_init(&oo);
    oo.io = &FUZZ_MEM_IO;
    oo.mem_budget = 1 << 20;
    sc_scene_store *ss = NULL;
    sc_status st = sc_scene_store_open(ctx, "fuzz.sss", &oo, &ss);
    if (st == SC_OK) {
        int np = sc_scene_store_patch_count(ss);
        uint64_t total = sc_scene_store_first_coefficient(ss, np);
        for (int p = 0; p < np; p++) {
            sc_store *s = sc_scene_store_patch(ss, p);
            sc_store_info in;
            sc_store_get_info(s, &in);
            size_t n = (size_t)in.dims[0] * in.dims[1] * in.dims[2];
            if (sc_scene_store_first_coefficient(ss, p) + n > total)
                abort(); /* the numbering must cover every patch */
            fuzz_render_store(ctx, s);
        }
        sc_scene_store_close(ss);
    } else {
        const char *msg = NULL;
        if (sc_context_error(ctx, &msg) == SC_OK || !msg)
            abort();
    }
    sc_context_error(ctx, NULL);
    sc_context_destroy(ctx);
    free(fuzz_file.buf);
    return 0;
}
