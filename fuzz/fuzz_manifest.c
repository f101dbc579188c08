/* fuzz_manifest.c -- manifests and store parts on arbitrary bytes, through
 * an in-memory sc_io of several files.  The input is a flags byte, then
 * files framed as (u32 little-endian length, bytes): the first is the
 * manifest "m.scm", the others the parts "p1", "p2", ...  Flag bit 0
 * recomputes the checksums first (the manifest's own, each part's header
 * and index, the part header CRCs the manifest records), so that
 * mutations also reach the checks behind them.  Opening the manifest as a
 * store (and rendering it) and merging the parts into an in-memory store
 * must each work or fail with a message, never crash. */
#include "fuzz_mem_io.h"
#include "sc_store_format.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_FILES 6

static fuzz_mem files[MAX_FILES]; /* [0]: the manifest */
static int nfiles;
static fuzz_mem written;         /* the merge's output (its temporary) */

static int mf_open(void *u, const char *p, int mode, void **f)
{
    (void)u;
    if (mode != SC_IO_READ) {
        free(written.buf);
        written.buf = NULL;
        written.len = 0;
        *f = &written;
        return 0;
    }
    const char *name = strrchr(p, '/') ? strrchr(p, '/') + 1 : p;
    if (!strcmp(name, "m.scm")) {
        *f = &files[0];
        return 0;
    }
    if (name[0] == 'p' && name[1] >= '1' && name[1] <= '9' && !name[2] &&
        name[1] - '0' < nfiles) {
        *f = &files[name[1] - '0'];
        return 0;
    }
    return ENOENT;
}
static int mf_write(void *f, const void *b, size_t n, uint64_t off)
{
    fuzz_mem *m = f;
    if (m != &written || off > (64u << 20) || n > (64u << 20))
        return EFBIG;
    if (off + n > m->len) {
        unsigned char *nb = realloc(m->buf, (size_t)(off + n));
        if (!nb)
            return ENOMEM;
        memset(nb + m->len, 0, (size_t)(off + n) - m->len);
        m->buf = nb;
        m->len = (size_t)(off + n);
    }
    memcpy(m->buf + off, b, n);
    return 0;
}
static int mf_sync(void *f)
{
    (void)f;
    return 0;
}
static int mf_rename(void *u, const char *a, const char *b)
{
    (void)u, (void)a, (void)b;
    return 0;
}
static int mf_remove(void *u, const char *p)
{
    (void)u, (void)p;
    return 0;
}
static const sc_io MF_IO = {SC_IO_VERSION, NULL,    mf_open,   fuzz_m_read, mf_write,
                            fuzz_m_size,   mf_sync, fuzz_m_close, mf_rename, mf_remove};

/* A part's header and index CRCs, where its layout is readable enough. */
static void fix_part(fuzz_mem *m)
{
    unsigned char *b = m->buf;
    if (m->len < SC_STORE_HEADER_BYTES)
        return;
    uint64_t np = sc__get_u64(b + SH_PART_PAGES), ix = sc__get_u64(b + SH_INDEX_OFFSET);
    if (np < 1u << 16 && ix <= m->len && (m->len - ix) / SC_STORE_INDEX_ENTRY >= np + 1) {
        for (uint64_t p = 0; p < np; p++) {
            unsigned char *e = b + ix + p * SC_STORE_INDEX_ENTRY;
            uint64_t off = sc__get_u64(e);
            uint32_t sz = sc__get_u32(e + 8);
            if (off <= m->len && m->len - off >= sz)
                sc__put_u32(e + 12, sc__crc32c(0, b + off, sz));
        }
        sc__put_u32(b + ix + np * SC_STORE_INDEX_ENTRY,
                    sc__crc32c(0, b + ix, np * SC_STORE_INDEX_ENTRY));
    }
    sc__put_u64(b + SH_FILE_BYTES, m->len);
    sc__put_u32(b + SH_CRC, sc__crc32c(0, b, SH_CRC));
}

/* The manifest's record of each part's header CRC, and its own CRC. */
static void fix_manifest(fuzz_mem *m)
{
    unsigned char *b = m->buf;
    if (m->len < 36)
        return;
    uint32_t n = sc__get_u32(b + 16);
    size_t at = 32;
    for (uint32_t i = 0; i < n && at + 8 <= m->len - 4; i++) {
        uint32_t L = sc__get_u32(b + at + 4);
        if (L > m->len - 4 - at - 8)
            break;
        const unsigned char *name = b + at + 8;
        if (L == 2 && name[0] == 'p' && name[1] >= '1' && name[1] - '0' < nfiles &&
            files[name[1] - '0'].len >= SC_STORE_HEADER_BYTES)
            sc__put_u32(b + at, sc__get_u32(files[name[1] - '0'].buf + SH_CRC));
        at += 8 + L;
    }
    sc__put_u32(b + m->len - 4, sc__crc32c(0, b, m->len - 4));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    size_t at = 1;
    nfiles = 0;
    while (nfiles < MAX_FILES && at + 4 <= size) {
        uint32_t len = sc__get_u32(data + at);
        at += 4;
        if (len > size - at)
            len = (uint32_t)(size - at);
        files[nfiles].len = len;
        files[nfiles].buf = malloc(len ? len : 1);
        memcpy(files[nfiles].buf, data + at, len);
        at += len;
        nfiles++;
    }
    if (nfiles == 0)
        return 0;
    if (data[0] & 1) {
        for (int i = 1; i < nfiles; i++)
            fix_part(&files[i]);
        fix_manifest(&files[0]);
    }
    sc_context *ctx = sc_context_create(NULL);
    sc_store_open_opts oo;
    sc_store_open_opts_init(&oo);
    oo.io = &MF_IO;
    oo.mem_budget = 1 << 20;
    sc_store *s = NULL;
    sc_status st = sc_store_open(ctx, "m.scm", &oo, &s);
    const char *msg = NULL;
    if (st == SC_OK) {
        fuzz_render_store(ctx, s);
        sc_store_close(s);
    } else if (sc_context_error(ctx, &msg) == SC_OK || !msg) {
        abort();
    }
    const char *parts[MAX_FILES] = {"p1", "p2", "p3", "p4", "p5"};
    sc_store_merge_opts mo;
    sc_store_merge_opts_init(&mo);
    mo.io = &MF_IO;
    mo.manifest = (data[0] & 2) != 0;
    st = sc_store_merge(ctx, parts, nfiles - 1, "out.scs", &mo);
    if (st != SC_OK && (sc_context_error(ctx, &msg) == SC_OK || !msg))
        abort();
    sc_context_error(ctx, NULL);
    sc_context_destroy(ctx);
    for (int i = 0; i < nfiles; i++)
        free(files[i].buf);
    free(written.buf);
    written.buf = NULL;
    written.len = 0;
    return 0;
}
