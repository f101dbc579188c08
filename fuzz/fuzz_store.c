/* fuzz_store.c -- the store reader (header, index, pages) on arbitrary
 * bytes, through an in-memory sc_io.  The first input byte chooses whether
 * the checksums are recomputed first, so that mutations also reach the
 * structural checks behind them.  Open, info, footprints and a full render
 * must either work or fail with a message, never crash. */
#include "fuzz_mem_io.h"
#include "sc_store_format.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* Recompute the CRCs where the layout is readable enough. */
static void fix_crcs(unsigned char *b, size_t len)
{
    if (len < SC_STORE_HEADER_BYTES)
        return;
    uint64_t np = sc__get_u64(b + SH_PAGE_COUNT), ix = sc__get_u64(b + SH_INDEX_OFFSET);
    if (np < 1u << 20 && ix <= len && (len - ix) / SC_STORE_INDEX_ENTRY >= np + 1) {
        for (uint64_t p = 0; p < np; p++) {
            unsigned char *e = b + ix + p * SC_STORE_INDEX_ENTRY;
            uint64_t off = sc__get_u64(e);
            uint32_t sz = sc__get_u32(e + 8);
            if (off <= len && len - off >= sz)
                sc__put_u32(e + 12, sc__crc32c(0, b + off, sz));
        }
        sc__put_u32(b + ix + np * SC_STORE_INDEX_ENTRY,
                    sc__crc32c(0, b + ix, np * SC_STORE_INDEX_ENTRY));
    }
    sc__put_u64(b + SH_FILE_BYTES, len);
    sc__put_u32(b + SH_CRC, sc__crc32c(0, b, SH_CRC));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    fuzz_file.len = size - 1;
    fuzz_file.buf = malloc(fuzz_file.len ? fuzz_file.len : 1);
    memcpy(fuzz_file.buf, data + 1, fuzz_file.len);
    if (data[0] & 1)
        fix_crcs(fuzz_file.buf, fuzz_file.len);
    sc_context *ctx = sc_context_create(NULL);
    sc_store_open_opts oo;
    sc_store_open_opts_init(&oo);
    oo.io = &FUZZ_MEM_IO;
    oo.mem_budget = 1 << 20;
    sc_store *s = NULL;
    sc_status st = sc_store_open(ctx, "fuzz.scs", &oo, &s);
    if (st == SC_OK) {
        sc_store_info in;
        sc_store_get_info(s, &in);
        size_t n = (size_t)in.dims[0] * in.dims[1] * in.dims[2];
        size_t np = (size_t)in.camera.width * in.camera.height;
        if (n <= 1u << 16 && np <= 1u << 16) {
            sc_store_entry ent[256];
            size_t cnt;
            for (int32_t i = in.editable_lo[0]; i < in.editable_hi[0] && i < in.editable_lo[0] + 4; i++)
                sc_store_footprint(s, i, in.editable_lo[1], in.editable_lo[2], ent, 256, &cnt);
        }
        fuzz_render_store(ctx, s);
        sc_store_close(s);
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
