/* sc_store_parts.c -- parts (shards) of a store, merged or listed in a
 * manifest (docs/store-format.md, Parts and manifests).
 *
 * A part is laid out as a store of its own pages: the view's header
 * (magic SPLCPART, the part's totals and page range), its pages from byte
 * 1024, its index, and for part 1 of an editable store the base image.
 * Because the whole store's pages are contiguous from byte 1024 in page
 * order, its bytes are: a header built from the parts' totals, each
 * part's page bytes in turn, the index with every offset moved by the
 * bytes of the parts before, and the base image.  sc__parts presents
 * exactly those bytes as one read-only file, so merging is copying it and
 * a manifest opens as the merged store through the same reader. */
#define _XOPEN_SOURCE 700 /* realpath */
#include "sc_store_parts.h"

#include "sc_file.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct sc__part {
    char *path;
    void *file;
    uint64_t size, first, count, bytes, index_off, base_off;
    uint32_t k, n, header_crc;
    unsigned char h[SC_STORE_HEADER_BYTES];
    uint64_t start; /* where its pages begin in the merged store */
} sc__part;

struct sc__parts {
    sc_io io; /* the merged store, read-only; user and file: this */
    const sc_io *base;
    sc_context *ctx;
    int n;
    sc__part *p; /* in page order */
    unsigned char header[SC_STORE_HEADER_BYTES];
    unsigned char *index; /* the merged index and its CRC */
    uint64_t pages_end, index_off, index_bytes, base_off, file_bytes;
    int base_part; /* the part holding the base image, or -1 */
};

/* ---------------------------------------------------------------------
 * The merged store as a file
 * --------------------------------------------------------------------- */

static int sc__pv_open(void *user, const char *path, int mode, void **file)
{
    (void)path;
    if (mode != SC_IO_READ)
        return EROFS;
    *file = user;
    return 0;
}

/* The part whose pages hold merged offset off (pages_end > off >= 1024). */
static const sc__part *sc__pv_part(const sc__parts *ps, uint64_t off)
{
    int lo = 0, hi = ps->n - 1;
    while (lo < hi) { /* the last part starting at or before off */
        int mid = (lo + hi + 1) / 2;
        if (ps->p[mid].start <= off)
            lo = mid;
        else
            hi = mid - 1;
    }
    return &ps->p[lo];
}

static int sc__pv_read(void *file, void *buf, size_t n, uint64_t off)
{
    sc__parts *ps = file;
    unsigned char *out = buf;
    if (off > ps->file_bytes || n > ps->file_bytes - off)
        return EIO;
    while (n > 0) {
        size_t take;
        int rc = 0;
        if (off < SC_STORE_HEADER_BYTES) {
            take = SC_STORE_HEADER_BYTES - off < n ? (size_t)(SC_STORE_HEADER_BYTES - off) : n;
            memcpy(out, ps->header + off, take);
        } else if (off < ps->pages_end) {
            const sc__part *pt = sc__pv_part(ps, off);
            uint64_t in = off - pt->start, left = pt->bytes - in;
            take = left < n ? (size_t)left : n;
            rc = ps->base->read_at(pt->file, out, take, SC_STORE_HEADER_BYTES + in);
        } else if (off < ps->index_off + ps->index_bytes) {
            uint64_t in = off - ps->index_off, left = ps->index_bytes - in;
            take = left < n ? (size_t)left : n;
            memcpy(out, ps->index + in, take);
        } else { /* the base image and its CRC, as part 1 holds them */
            const sc__part *pt = &ps->p[ps->base_part];
            uint64_t in = off - ps->base_off, left = ps->file_bytes - off;
            take = left < n ? (size_t)left : n;
            rc = ps->base->read_at(pt->file, out, take, pt->base_off + in);
        }
        if (rc)
            return rc;
        if (take == 0)
            return EIO; /* no part holds the byte (a layout the checks let through) */
        out += take;
        off += take;
        n -= take;
    }
    return 0;
}

static int sc__pv_write(void *file, const void *buf, size_t n, uint64_t off)
{
    (void)file, (void)buf, (void)n, (void)off;
    return EROFS;
}
static int sc__pv_size(void *file, uint64_t *size)
{
    *size = ((sc__parts *)file)->file_bytes;
    return 0;
}
static int sc__pv_sync(void *file)
{
    (void)file;
    return 0;
}
static int sc__pv_close(void *file)
{
    (void)file; /* the parts stay open until sc__parts_close */
    return 0;
}
static int sc__pv_rename(void *user, const char *from, const char *to)
{
    (void)user, (void)from, (void)to;
    return EROFS;
}
static int sc__pv_remove(void *user, const char *path)
{
    (void)user, (void)path;
    return EROFS;
}

const sc_io *sc__parts_io(sc__parts *p) { return &p->io; }
void *sc__parts_file(sc__parts *p) { return p; }

void sc__parts_close(sc__parts *ps)
{
    if (!ps)
        return;
    for (int i = 0; i < ps->n; i++) {
        if (ps->p[i].file)
            ps->base->close(ps->p[i].file);
        sc__free(ps->ctx, ps->p[i].path);
    }
    sc__free(ps->ctx, ps->p);
    sc__free(ps->ctx, ps->index);
    sc__free(ps->ctx, ps);
}

/* ---------------------------------------------------------------------
 * Checking the parts
 * --------------------------------------------------------------------- */

/* The header fields every part of one store shares, and what they are. */
static const struct {
    int off, len;
    const char *what;
} SC__VIEW_FIELDS[] = {
    {SH_VERSION, 12, "format version"},
    {SH_DIMS, 24, "mesh or orders"},
    {SH_DOMAIN, 4, "domain"},
    {SH_BITS, 4, "bits per weight"},
    {SH_BOUND, 4, "bound mode"},
    {SH_BRICK, 12, "brick"},
    {SH_SEED, 8, "dither seed"},
    {SH_PLACEMENT, 96, "placement"},
    {SH_PROJECTION, 160, "camera or image"},
    {SH_EDIT_LO, 24, "editable region"},
    {SH_PAGES, 24, "page grid"},
    {SH_PAPER_BOUND, 8, "paper bound"},
    {SH_BAKED_CRC, 4, "base image (the coefficients outside the editable region)"},
    {SH_PART_COUNT, 4, "shard count"},
};

static sc_status sc__part_read(sc__parts *ps, sc__part *pt, const char *who)
{
    sc_context *ctx = ps->ctx;
    const char *path = pt->path;
    int rc = ps->base->open(ps->base->user, path, SC_IO_READ, &pt->file);
    if (rc) {
        pt->file = NULL;
        return sc__fail(ctx, SC_IO, "%s: cannot open part '%s': %s", who, path, strerror(rc));
    }
    unsigned char *h = pt->h;
    if ((rc = ps->base->size(pt->file, &pt->size)) != 0)
        return sc__fail(ctx, SC_IO, "%s: cannot stat part '%s': %s", who, path, strerror(rc));
    if (pt->size < SC_STORE_HEADER_BYTES ||
        (rc = ps->base->read_at(pt->file, h, SC_STORE_HEADER_BYTES, 0)) != 0) {
        if (pt->size >= 8 && ps->base->read_at(pt->file, h, 8, 0) == 0 &&
            !memcmp(h, SC_PART_MAGIC, 8))
            return sc__fail(ctx, SC_FORMAT, "%s: part '%s' is truncated (%llu bytes)", who, path,
                            (unsigned long long)pt->size);
        return sc__fail(ctx, SC_FORMAT, "%s: '%s' is not a store part", who, path);
    }
    if (!memcmp(h, SC_STORE_MAGIC, 8))
        return sc__fail(ctx, SC_FORMAT,
                        "%s: '%s' is a whole store, not a part (preprocess --shard K/N writes "
                        "parts)", who, path);
    if (memcmp(h, SC_PART_MAGIC, 8))
        return sc__fail(ctx, SC_FORMAT, "%s: '%s' is not a store part (bad magic)", who, path);
    if (sc__get_u32(h + SH_CRC) != sc__crc32c(0, h, SH_CRC))
        return sc__fail(ctx, SC_FORMAT, "%s: part '%s' is corrupt: header checksum mismatch",
                        who, path);
    if (sc__get_u32(h + SH_BOM) != SC_STORE_BOM ||
        sc__get_u32(h + SH_HEADER_BYTES) != SC_STORE_HEADER_BYTES ||
        sc__get_u32(h + SH_VERSION) != SC_STORE_VERSION_PAGES)
        return sc__fail(ctx, SC_FORMAT,
                        "%s: part '%s': unsupported byte order, header size or version", who,
                        path);
    if (sc__get_u64(h + SH_FILE_BYTES) != pt->size)
        return sc__fail(ctx, SC_FORMAT, "%s: part '%s' is %s: %llu bytes, its header says %llu",
                        who, path, pt->size < sc__get_u64(h + SH_FILE_BYTES) ? "truncated" : "too long",
                        (unsigned long long)pt->size,
                        (unsigned long long)sc__get_u64(h + SH_FILE_BYTES));
    pt->k = sc__get_u32(h + SH_PART_INDEX);
    pt->n = sc__get_u32(h + SH_PART_COUNT);
    pt->first = sc__get_u64(h + SH_PART_FIRST);
    pt->count = sc__get_u64(h + SH_PART_PAGES);
    pt->bytes = sc__get_u64(h + SH_PART_BYTES);
    pt->index_off = sc__get_u64(h + SH_INDEX_OFFSET);
    pt->base_off = sc__get_u64(h + SH_BASE_OFFSET);
    pt->header_crc = sc__get_u32(h + SH_CRC);
    uint64_t total = sc__get_u64(h + SH_PAGE_COUNT);
    if (pt->k < 1 || pt->k > pt->n || pt->first > total || pt->count > total - pt->first ||
        pt->index_off != SC_STORE_HEADER_BYTES + pt->bytes || pt->index_off > pt->size ||
        pt->count > (pt->size - pt->index_off) / SC_STORE_INDEX_ENTRY)
        return sc__fail(ctx, SC_FORMAT, "%s: part '%s' is corrupt: inconsistent page range",
                        who, path);
    /* then the index and its CRC, and only for a base image its W*H
     * doubles and CRC: nothing else */
    uint64_t end = pt->index_off + pt->count * SC_STORE_INDEX_ENTRY + 4;
    uint64_t img = (uint64_t)sc__get_u32(h + SH_WIDTH) * sc__get_u32(h + SH_HEIGHT) * 8 + 4;
    int base = (sc__get_u32(h + SH_FLAGS) & SC_STORE_FLAG_BASE) != 0;
    if (base ? pt->base_off != end || pt->size - end != img : pt->size != end || pt->base_off)
        return sc__fail(ctx, SC_FORMAT, "%s: part '%s' is corrupt: its sections do not fill it",
                        who, path);
    return SC_OK;
}

/* The part's index: its CRC, and pages contiguous from the header on. */
static sc_status sc__part_index(sc__parts *ps, const sc__part *pt, unsigned char *dst,
                                const char *who)
{
    size_t ib = (size_t)pt->count * SC_STORE_INDEX_ENTRY;
    unsigned char crc[4];
    int rc = ps->base->read_at(pt->file, dst, ib, pt->index_off);
    if (!rc)
        rc = ps->base->read_at(pt->file, crc, 4, pt->index_off + ib);
    if (rc)
        return sc__fail(ps->ctx, SC_IO, "%s: reading the index of part '%s': %s", who, pt->path,
                        strerror(rc));
    if (sc__get_u32(crc) != sc__crc32c(0, dst, ib))
        return sc__fail(ps->ctx, SC_FORMAT, "%s: part '%s' is corrupt: index checksum mismatch",
                        who, pt->path);
    uint64_t at = SC_STORE_HEADER_BYTES;
    for (uint64_t e = 0; e < pt->count; e++) {
        unsigned char *ix = dst + e * SC_STORE_INDEX_ENTRY;
        if (sc__get_u64(ix) != at)
            return sc__fail(ps->ctx, SC_FORMAT,
                            "%s: part '%s' is corrupt: page %llu is not where the one before "
                            "ends", who, pt->path, (unsigned long long)(pt->first + e));
        at += sc__get_u32(ix + 8);
        sc__put_u64(ix, sc__get_u64(ix) - SC_STORE_HEADER_BYTES + pt->start);
    }
    if (at != pt->index_off)
        return sc__fail(ps->ctx, SC_FORMAT, "%s: part '%s' is corrupt: its pages' sizes do not "
                                            "add up to its page bytes", who, pt->path);
    return SC_OK;
}

static int sc__part_cmp(const void *a, const void *b)
{
    const sc__part *x = a, *y = b;
    return x->first < y->first ? -1 : x->first > y->first ? 1 : (x->k > y->k) - (x->k < y->k);
}

/* The merged header, index and layout from the checked parts. */
static sc_status sc__parts_assemble(sc__parts *ps, const char *who)
{
    sc_context *ctx = ps->ctx;
    const sc__part *p0 = &ps->p[0];
    for (int i = 1; i < ps->n; i++)
        for (size_t f = 0; f < sizeof SC__VIEW_FIELDS / sizeof *SC__VIEW_FIELDS; f++)
            if (memcmp(ps->p[i].h + SC__VIEW_FIELDS[f].off, p0->h + SC__VIEW_FIELDS[f].off,
                       (size_t)SC__VIEW_FIELDS[f].len))
                return sc__fail(ctx, SC_INVALID_ARGUMENT,
                                "%s: '%s' is a part of another store than '%s' (a different %s)",
                                who, ps->p[i].path, p0->path, SC__VIEW_FIELDS[f].what);
    uint32_t N = p0->n;
    uint64_t total = sc__get_u64(p0->h + SH_PAGE_COUNT);
    for (int i = 0; i < ps->n; i++)
        for (int j = i + 1; j < ps->n; j++)
            if (ps->p[i].k == ps->p[j].k)
                return sc__fail(ctx, SC_INVALID_ARGUMENT, "%s: '%s' and '%s' are both shard %u of %u",
                                who, ps->p[i].path, ps->p[j].path, ps->p[i].k, N);
    qsort(ps->p, (size_t)ps->n, sizeof *ps->p, sc__part_cmp);
    uint64_t next = 0;
    for (int i = 0; i < ps->n; i++) {
        const sc__part *pt = &ps->p[i];
        if (pt->first > next)
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "%s: pages %llu..%llu are missing: no part holds them (%d of %u "
                            "shards given)", who, (unsigned long long)next,
                            (unsigned long long)(pt->first - 1), ps->n, N);
        if (pt->first < next)
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "%s: '%s' (pages %llu..) and '%s' (up to page %llu) overlap", who,
                            pt->path, (unsigned long long)pt->first, ps->p[i - 1].path,
                            (unsigned long long)(next - 1));
        next = pt->first + pt->count;
    }
    if (next != total)
        return sc__fail(ctx, SC_INVALID_ARGUMENT,
                        "%s: pages %llu..%llu are missing: no part holds them (%d of %u shards "
                        "given)", who, (unsigned long long)next,
                        (unsigned long long)(total ? total - 1 : 0), ps->n, N);
    if ((uint32_t)ps->n != N) /* the pages are all there: an empty shard is missing */
        return sc__fail(ctx, SC_INVALID_ARGUMENT,
                        "%s: %d of %u shards given (the missing ones hold no pages, but a store "
                        "is all N of its parts)", who, ps->n, N);
    /* layout, index, base image */
    uint64_t at = SC_STORE_HEADER_BYTES;
    ps->base_part = -1;
    for (int i = 0; i < ps->n; i++) {
        ps->p[i].start = at;
        at += ps->p[i].bytes;
        if (sc__get_u32(ps->p[i].h + SH_FLAGS) & SC_STORE_FLAG_BASE)
            ps->base_part = i;
    }
    ps->pages_end = at;
    ps->index_off = at;
    ps->index_bytes = total * SC_STORE_INDEX_ENTRY + 4;
    ps->index = sc__alloc(ctx, (size_t)ps->index_bytes);
    if (!ps->index)
        return SC_OUT_OF_MEMORY;
    unsigned char *ix = ps->index;
    for (int i = 0; i < ps->n; i++) {
        sc_status st = sc__part_index(ps, &ps->p[i], ix, who);
        if (st != SC_OK)
            return st;
        ix += ps->p[i].count * SC_STORE_INDEX_ENTRY;
    }
    sc__put_u32(ix, sc__crc32c(0, ps->index, (size_t)(total * SC_STORE_INDEX_ENTRY)));
    int editable = 0;
    for (int a = 0; a < 3; a++)
        editable |= sc__get_u32(p0->h + SH_EDIT_LO + 4 * a) != 0 ||
                    sc__get_u32(p0->h + SH_EDIT_HI + 4 * a) != sc__get_u32(p0->h + SH_DIMS + 4 * a);
    ps->file_bytes = ps->index_off + ps->index_bytes;
    ps->base_off = 0;
    if (ps->base_part >= 0) {
        const sc__part *bp = &ps->p[ps->base_part];
        uint64_t bytes = bp->size - bp->base_off;
        ps->base_off = ps->file_bytes;
        ps->file_bytes += bytes;
    } else if (editable && sc__get_u32(p0->h + SH_BAKED_CRC)) {
        return sc__fail(ctx, SC_FORMAT, "%s: no part carries the base image of the editable "
                                        "region (part 1 does)", who);
    }
    /* the header: the view's, with the totals of every part */
    unsigned char *h = ps->header;
    memcpy(h, p0->h, SC_STORE_HEADER_BYTES);
    memcpy(h + SH_MAGIC, SC_STORE_MAGIC, 8);
    sc__put_u32(h + SH_FLAGS, ps->base_part >= 0 ? SC_STORE_FLAG_BASE : 0);
    sc__put_u64(h + SH_INDEX_OFFSET, ps->index_off);
    sc__put_u64(h + SH_BASE_OFFSET, ps->base_off);
    sc__put_u64(h + SH_FILE_BYTES, ps->file_bytes);
    uint64_t sums[4] = {0, 0, 0, 0}, hist[SC_STORE_HIST_BINS];
    const int sum_at[4] = {SH_ENTRIES, SH_COEFFICIENTS, SH_WEIGHT_BYTES, SH_INDEX_BYTES};
    double maxw = 0;
    memset(hist, 0, sizeof hist);
    for (int i = 0; i < ps->n; i++) {
        const unsigned char *q = ps->p[i].h;
        for (int s = 0; s < 4; s++)
            sums[s] += sc__get_u64(q + sum_at[s]);
        for (int b = 0; b < SC_STORE_HIST_BINS; b++)
            hist[b] += sc__get_u64(q + SH_HIST + 8 * b);
        double w = sc__get_f64(q + SH_MAX_WEIGHT);
        maxw = w > maxw ? w : maxw;
    }
    for (int s = 0; s < 4; s++)
        sc__put_u64(h + sum_at[s], sums[s]);
    for (int b = 0; b < SC_STORE_HIST_BINS; b++)
        sc__put_u64(h + SH_HIST + 8 * b, hist[b]);
    sc__put_f64(h + SH_MAX_WEIGHT, maxw);
    memset(h + SH_END, 0, SH_CRC - SH_END);
    sc__put_u32(h + SH_CRC, sc__crc32c(0, h, SH_CRC));
    ps->io = (sc_io){SC_IO_VERSION, ps,           sc__pv_open,  sc__pv_read,  sc__pv_write,
                     sc__pv_size,   sc__pv_sync,  sc__pv_close, sc__pv_rename, sc__pv_remove};
    return SC_OK;
}

static char *sc__strdup(sc_context *ctx, const char *s, size_t n)
{
    char *d = sc__alloc(ctx, n + 1);
    if (d) {
        memcpy(d, s, n);
        d[n] = 0;
    }
    return d;
}

sc_status sc__parts_open(sc_context *ctx, const sc_io *io, const char *const *paths, int n,
                         const char *who, sc__parts **out)
{
    *out = NULL;
    if (n < 1 || !paths)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "%s: no parts given", who);
    sc__parts *ps = sc__calloc(ctx, 1, sizeof *ps);
    if (!ps || !(ps->p = sc__calloc(ctx, (size_t)n, sizeof *ps->p))) {
        sc__free(ctx, ps);
        return SC_OUT_OF_MEMORY;
    }
    ps->ctx = ctx;
    ps->base = io;
    ps->n = n;
    sc_status st = SC_OK;
    for (int i = 0; i < n && st == SC_OK; i++) {
        if (!paths[i] || !(ps->p[i].path = sc__strdup(ctx, paths[i], strlen(paths[i]))))
            st = paths[i] ? SC_OUT_OF_MEMORY
                          : sc__fail(ctx, SC_INVALID_ARGUMENT, "%s: part path is NULL", who);
        else
            st = sc__part_read(ps, &ps->p[i], who);
    }
    if (st == SC_OK)
        st = sc__parts_assemble(ps, who);
    if (st != SC_OK) {
        sc__parts_close(ps);
        return st;
    }
    *out = ps;
    return SC_OK;
}

/* ---------------------------------------------------------------------
 * Manifests
 *
 * 0 magic SPLCMANI, 8 u32 version 1, 12 u32 byte order mark, 16 u32 parts
 * n, 20 u32 CRC32C of the merged header, 24 u64 pages, from 32 n entries
 * (u32 CRC32C of the part's header, u32 path bytes L, L bytes of path,
 * relative to the manifest's directory unless absolute), then the CRC32C
 * of everything before it.
 * --------------------------------------------------------------------- */

#define SC__MANIFEST_MAX (64u << 20)

/* path's directory with a slash ("" for none). */
static size_t sc__dir_len(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? (size_t)(s - path) + 1 : 0;
}

sc_status sc__manifest_open(sc_context *ctx, const sc_io *io, const char *path,
                            sc__parts **out)
{
    *out = NULL;
    void *f = NULL;
    uint64_t size = 0;
    int rc = io->open(io->user, path, SC_IO_READ, &f);
    if (rc)
        return sc__fail(ctx, SC_IO, "store: cannot open '%s': %s", path, strerror(rc));
    unsigned char *b = NULL;
    sc_status st = SC_OK;
    if ((rc = io->size(f, &size)) != 0)
        st = sc__fail(ctx, SC_IO, "store: cannot stat '%s': %s", path, strerror(rc));
    else if (size < 36 || size > SC__MANIFEST_MAX)
        st = sc__fail(ctx, SC_FORMAT, "store: manifest '%s' is %s (%llu bytes)", path,
                      size < 36 ? "truncated" : "too large", (unsigned long long)size);
    else if (!(b = sc__alloc(ctx, (size_t)size)))
        st = SC_OUT_OF_MEMORY;
    else if ((rc = io->read_at(f, b, (size_t)size, 0)) != 0)
        st = sc__fail(ctx, SC_IO, "store: reading '%s': %s", path, strerror(rc));
    io->close(f);
    if (st == SC_OK && (memcmp(b, SC_MANIFEST_MAGIC, 8) || sc__get_u32(b + 8) != 1 ||
                        sc__get_u32(b + 12) != SC_STORE_BOM))
        st = sc__fail(ctx, SC_FORMAT, "store: '%s' is not a manifest of version 1", path);
    if (st == SC_OK && sc__get_u32(b + size - 4) != sc__crc32c(0, b, (size_t)size - 4))
        st = sc__fail(ctx, SC_FORMAT, "store: manifest '%s' is corrupt: checksum mismatch", path);
    uint32_t n = st == SC_OK ? sc__get_u32(b + 16) : 0;
    if (st == SC_OK && (n < 1 || n > 65536))
        st = sc__fail(ctx, SC_FORMAT, "store: manifest '%s' lists %u parts", path, n);
    char **paths = st == SC_OK ? sc__calloc(ctx, n, sizeof *paths) : NULL;
    uint32_t *crcs = st == SC_OK ? sc__calloc(ctx, n, sizeof *crcs) : NULL;
    if (st == SC_OK && (!paths || !crcs))
        st = SC_OUT_OF_MEMORY;
    size_t at = 32, dl = sc__dir_len(path);
    for (uint32_t i = 0; i < n && st == SC_OK; i++) {
        if (at + 8 > size - 4) {
            st = sc__fail(ctx, SC_FORMAT, "store: manifest '%s' is corrupt: entry %u", path, i);
            break;
        }
        crcs[i] = sc__get_u32(b + at);
        uint32_t L = sc__get_u32(b + at + 4);
        at += 8;
        if (L == 0 || L > 4096 || at + L > size - 4 || memchr(b + at, 0, L)) {
            st = sc__fail(ctx, SC_FORMAT, "store: manifest '%s' is corrupt: entry %u", path, i);
            break;
        }
        int rel = b[at] != '/';
        if (!(paths[i] = sc__alloc(ctx, (rel ? dl : 0) + L + 1))) {
            st = SC_OUT_OF_MEMORY;
            break;
        }
        if (rel)
            memcpy(paths[i], path, dl);
        memcpy(paths[i] + (rel ? dl : 0), b + at, L);
        paths[i][(rel ? dl : 0) + L] = 0;
        at += L;
    }
    if (st == SC_OK && at != size - 4)
        st = sc__fail(ctx, SC_FORMAT, "store: manifest '%s' is corrupt: trailing bytes", path);
    sc__parts *ps = NULL;
    if (st == SC_OK)
        st = sc__parts_open(ctx, io, (const char *const *)paths, (int)n, "store", &ps);
    for (uint32_t i = 0; i < n && st == SC_OK; i++) {
        const sc__part *pt = NULL; /* parts are in page order now: find by path */
        for (int j = 0; j < ps->n; j++)
            if (!strcmp(ps->p[j].path, paths[i]))
                pt = &ps->p[j];
        if (pt && pt->header_crc != crcs[i])
            st = sc__fail(ctx, SC_FORMAT,
                          "store: part '%s' is not the one manifest '%s' was written with (it "
                          "changed since)", paths[i], path);
    }
    if (st == SC_OK && sc__get_u32(ps->header + SH_CRC) != sc__get_u32(b + 20))
        st = sc__fail(ctx, SC_FORMAT, "store: manifest '%s' does not match its parts", path);
    for (uint32_t i = 0; paths && i < n; i++)
        sc__free(ctx, paths[i]);
    sc__free(ctx, paths);
    sc__free(ctx, crcs);
    sc__free(ctx, b);
    if (st != SC_OK) {
        sc__parts_close(ps);
        return st;
    }
    *out = ps;
    return SC_OK;
}

/* ---------------------------------------------------------------------
 * sc_store_merge
 * --------------------------------------------------------------------- */

void sc_store_merge_opts_init_sized(sc_store_merge_opts *opts, size_t size)
{
    sc_store_merge_opts d;
    memset(&d, 0, sizeof d);
    sc__opts_init_sized(opts, size, &d, sizeof d);
}

/* The manifest's name for part path: relative to out's directory when
 * both resolve (POSIX) and the part lies under it, else as given made
 * absolute where it can be. */
static char *sc__manifest_name(sc_context *ctx, const sc_io *io, const char *out, const char *part)
{
    if (io != sc_io_posix())
        return sc__strdup(ctx, part, strlen(part));
    char *rp = realpath(part, NULL), *dir = NULL, *res = NULL;
    size_t dl = sc__dir_len(out);
    char *od = sc__strdup(ctx, dl ? out : ".", dl ? dl : 1);
    if (od)
        dir = realpath(od, NULL);
    if (rp && dir) {
        size_t n = strlen(dir);
        if (!strncmp(rp, dir, n) && rp[n] == '/')
            res = sc__strdup(ctx, rp + n + 1, strlen(rp + n + 1));
        else
            res = sc__strdup(ctx, rp, strlen(rp));
    } else {
        res = sc__strdup(ctx, part, strlen(part));
    }
    free(rp);
    free(dir);
    sc__free(ctx, od);
    return res;
}

static sc_status sc__write_manifest(sc__parts *ps, const sc_io *io, const char *const *paths,
                                    int n, void *file, const char *out)
{
    sc_context *ctx = ps->ctx;
    size_t cap = 32 + 4, at = 32;
    char **names = sc__calloc(ctx, (size_t)n, sizeof *names);
    sc_status st = names ? SC_OK : SC_OUT_OF_MEMORY;
    for (int i = 0; i < n && st == SC_OK; i++) {
        if (!(names[i] = sc__manifest_name(ctx, io, out, paths[i])))
            st = SC_OUT_OF_MEMORY;
        else if (strlen(names[i]) > 4096)
            st = sc__fail(ctx, SC_INVALID_ARGUMENT, "merge: part path '%s' is too long", paths[i]);
        else
            cap += 8 + strlen(names[i]);
    }
    unsigned char *b = st == SC_OK ? sc__calloc(ctx, 1, cap) : NULL;
    if (st == SC_OK && !b)
        st = SC_OUT_OF_MEMORY;
    if (st == SC_OK) {
        memcpy(b, SC_MANIFEST_MAGIC, 8);
        sc__put_u32(b + 8, 1);
        sc__put_u32(b + 12, SC_STORE_BOM);
        sc__put_u32(b + 16, (uint32_t)n);
        sc__put_u32(b + 20, sc__get_u32(ps->header + SH_CRC));
        sc__put_u64(b + 24, sc__get_u64(ps->header + SH_PAGE_COUNT));
        for (int i = 0; i < n; i++) {
            const sc__part *pt = NULL;
            for (int j = 0; j < ps->n; j++)
                if (!strcmp(ps->p[j].path, paths[i]))
                    pt = &ps->p[j];
            size_t L = strlen(names[i]);
            sc__put_u32(b + at, pt ? pt->header_crc : 0);
            sc__put_u32(b + at + 4, (uint32_t)L);
            memcpy(b + at + 8, names[i], L);
            at += 8 + L;
        }
        sc__put_u32(b + at, sc__crc32c(0, b, at));
        int rc = io->write_at(file, b, at + 4, 0);
        if (rc)
            st = sc__fail(ctx, SC_IO, "merge: writing the manifest: %s", strerror(rc));
    }
    for (int i = 0; names && i < n; i++)
        sc__free(ctx, names[i]);
    sc__free(ctx, names);
    sc__free(ctx, b);
    return st;
}

/* The merged store's bytes into file, checking each page's checksum. */
static sc_status sc__write_merged(sc__parts *ps, const sc_io *io, void *file)
{
    sc_context *ctx = ps->ctx;
    enum { CHUNK = 8 << 20 };
    unsigned char *buf = sc__alloc(ctx, CHUNK);
    if (!buf)
        return SC_OUT_OF_MEMORY;
    sc_status st = SC_OK;
    int rc = io->write_at(file, ps->header, SC_STORE_HEADER_BYTES, 0);
    for (int i = 0; i < ps->n && !rc && st == SC_OK; i++) {
        const sc__part *pt = &ps->p[i];
        /* whole pages a chunk (a page larger than the chunk goes alone) */
        uint64_t e = 0, in = 0;
        while (e < pt->count && !rc && st == SC_OK) {
            uint64_t e1 = e, bytes = 0;
            while (e1 < pt->count) {
                uint32_t sz = sc__get_u32(ps->index + (pt->first + e1) * SC_STORE_INDEX_ENTRY + 8);
                if (e1 > e && bytes + sz > CHUNK)
                    break;
                bytes += sz;
                e1++;
            }
            unsigned char *b = bytes <= CHUNK ? buf : sc__alloc(ctx, (size_t)bytes);
            if (!b) {
                st = SC_OUT_OF_MEMORY;
                break;
            }
            rc = ps->base->read_at(pt->file, b, (size_t)bytes, SC_STORE_HEADER_BYTES + in);
            uint64_t off = 0;
            for (uint64_t q = e; q < e1 && !rc; q++) {
                const unsigned char *ix = ps->index + (pt->first + q) * SC_STORE_INDEX_ENTRY;
                uint32_t sz = sc__get_u32(ix + 8);
                if (sc__crc32c(0, b + off, sz) != sc__get_u32(ix + 12)) {
                    st = sc__fail(ctx, SC_FORMAT,
                                  "merge: part '%s' is corrupt: page %llu checksum mismatch",
                                  pt->path, (unsigned long long)(pt->first + q));
                    break;
                }
                off += sz;
            }
            if (!rc && st == SC_OK)
                rc = io->write_at(file, b, (size_t)bytes, pt->start + in);
            if (b != buf)
                sc__free(ctx, b);
            in += bytes;
            e = e1;
        }
    }
    if (!rc && st == SC_OK)
        rc = io->write_at(file, ps->index, (size_t)ps->index_bytes, ps->index_off);
    if (!rc && st == SC_OK && ps->base_part >= 0) {
        const sc__part *bp = &ps->p[ps->base_part];
        uint64_t left = ps->file_bytes - ps->base_off, in = 0;
        while (left && !rc) {
            size_t take = left < CHUNK ? (size_t)left : CHUNK;
            rc = ps->base->read_at(bp->file, buf, take, bp->base_off + in);
            if (!rc)
                rc = io->write_at(file, buf, take, ps->base_off + in);
            in += take;
            left -= take;
        }
    }
    sc__free(ctx, buf);
    if (rc && st == SC_OK)
        st = sc__fail(ctx, SC_IO, "merge: copying the parts: %s", strerror(rc));
    return st;
}

sc_status sc_store_merge(sc_context *ctx, const char *const *parts, int nparts, const char *out,
                         const sc_store_merge_opts *opts)
{
    if (!ctx || !out || !*out)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "merge: context or output path is missing");
    sc_store_merge_opts o;
    sc_store_merge_opts_init(&o);
    sc_status st = sc__opts_take(ctx, "merge options", opts, &o, sizeof o);
    if (st != SC_OK)
        return st;
    if ((st = sc__io_check(ctx, o.io, "merge")) != SC_OK)
        return st;
    const sc_io *io = o.io ? o.io : sc_io_posix();
    for (int i = 0; i < nparts; i++)
        if (parts && parts[i] && !strcmp(parts[i], out))
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "merge: the output '%s' is one of the parts", out);
    sc__parts *ps = NULL;
    if ((st = sc__parts_open(ctx, io, parts, nparts, "merge", &ps)) != SC_OK)
        return st;
    size_t plen = strlen(out);
    char *tmp = sc__alloc(ctx, plen + 40);
    void *file = NULL;
    if (!tmp)
        st = SC_OUT_OF_MEMORY;
    else
        st = sc__create_temp(ctx, io, out, tmp, plen + 40, &file);
    if (st == SC_OK) {
        st = o.manifest ? sc__write_manifest(ps, io, parts, nparts, file, out)
                        : sc__write_merged(ps, io, file);
        int rc = st == SC_OK ? io->sync(file) : 0;
        int rc2 = io->close(file);
        rc = rc ? rc : rc2;
        if (st == SC_OK && rc)
            st = sc__fail(ctx, SC_IO, "merge: writing '%s': %s", tmp, strerror(rc));
        if (st == SC_OK && (rc = io->rename(io->user, tmp, out)) != 0)
            st = sc__fail(ctx, SC_IO, "merge: renaming '%s' to '%s': %s", tmp, out, strerror(rc));
        if (st != SC_OK)
            io->remove(io->user, tmp);
    }
    sc__free(ctx, tmp);
    sc__parts_close(ps);
    return st;
}
