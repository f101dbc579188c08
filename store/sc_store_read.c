/* sc_store_read.c -- opening a store: the header, index and base image
 * are read and checked up front; pages are read on demand through the
 * cache and checked (checksum, then every offset) before anyone sees
 * them, so that a bad file gives an error, never a crash or a wrong
 * image. */
#include "sc_store_internal.h"
#include "sc_store_parts.h"

#include "sc_fptable.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <string.h>
#include <unistd.h>

void sc_store_open_opts_init_sized(sc_store_open_opts *opts, size_t size)
{
    sc_store_open_opts d;
    memset(&d, 0, sizeof d);
    sc__opts_init_sized(opts, size, &d, sizeof d);
}

/* Errors go to report: the context of the object the caller called (a
 * session reading a shared store reports in its own). */
static sc_status sc__read_into(sc_store *s, sc_context *report, const char *what, void *buf,
                               size_t n, uint64_t off)
{
    int rc = s->io->read_at(s->file, buf, n, off);
    if (rc)
        return sc__fail(report, SC_IO, "store '%s': reading %s (%zu bytes at offset %llu): %s",
                        s->name, what,
                        n, (unsigned long long)off, strerror(rc));
    return SC_OK;
}

static sc_status sc__read(sc_store *s, const char *what, void *buf, size_t n, uint64_t off)
{
    return sc__read_into(s, s->ctx, what, buf, n, off);
}

#define SC__BAD(...) sc__fail(ctx, SC_FORMAT, __VA_ARGS__)
#define SC__BAD_AT(store, ...) sc__fail((store)->ctx, SC_FORMAT, __VA_ARGS__)

/* Decode and check the header fields into s->info and s->grid. */
static sc_status sc__header_decode(sc_store *s, const unsigned char *h, uint64_t fsize,
                                   const char *path)
{
    sc_context *ctx = s->ctx;
    sc_store_info *in = &s->info;
    if (memcmp(h + SH_MAGIC, SC_STORE_MAGIC, 8) != 0)
        return SC__BAD("store: '%s' is not a splinecast store (wrong magic)", path);
    if (sc__get_u32(h + SH_BOM) != SC_STORE_BOM)
        return SC__BAD("store: '%s' has an unknown byte order mark", path);
    in->version = sc__get_u32(h + SH_VERSION);
    if (in->version > SC_STORE_VERSION)
        return SC__BAD("store: '%s' is format version %u, newer than this library's %u", path,
                       in->version, SC_STORE_VERSION);
    if (in->version < 1)
        return SC__BAD("store: '%s' has format version 0", path);
    if (sc__get_u32(h + SH_HEADER_BYTES) != SC_STORE_HEADER_BYTES)
        return SC__BAD("store: '%s' has a header of %u bytes, expected %u", path,
                       sc__get_u32(h + SH_HEADER_BYTES), SC_STORE_HEADER_BYTES);
    if (sc__get_u32(h + SH_CRC) != sc__crc32c(0, h, SH_CRC))
        return SC__BAD("store: '%s' header checksum mismatch (corrupted)", path);
    uint32_t flags = sc__get_u32(h + SH_FLAGS);
    const int table = (flags & SC_STORE_FLAG_TABLE) != 0;
    if (table != (in->version >= SC_STORE_VERSION_TABLE) ||
        (table && (flags & SC_STORE_FLAG_BASE)) ||
        (flags & ~(uint32_t)(SC_STORE_FLAG_BASE | SC_STORE_FLAG_TABLE)))
        return SC__BAD("store: '%s' has flags 0x%x, which its version %u does not allow", path,
                       flags, in->version);
    for (int a = 0; a < 3; a++) {
        in->dims[a] = (int32_t)sc__get_u32(h + SH_DIMS + 4 * a);
        in->orders[a] = (int32_t)sc__get_u32(h + SH_ORDERS + 4 * a);
        in->brick[a] = (int32_t)sc__get_u32(h + SH_BRICK + 4 * a);
        in->editable_lo[a] = (int32_t)sc__get_u32(h + SH_EDIT_LO + 4 * a);
        in->editable_hi[a] = (int32_t)sc__get_u32(h + SH_EDIT_HI + 4 * a);
        in->pages[a] = (int32_t)sc__get_u32(h + SH_PAGES + 4 * a);
        /* 64-bit arithmetic: every field may be hostile */
        if (in->orders[a] < 1 || in->orders[a] > 4 || in->dims[a] < in->orders[a] ||
            in->brick[a] < 1 || in->brick[a] > 64 || in->editable_lo[a] < 0 ||
            in->editable_hi[a] > in->dims[a] || in->editable_lo[a] >= in->editable_hi[a] ||
            (int64_t)in->pages[a] != (table ? 0
                                            : ((int64_t)in->editable_hi[a] - in->editable_lo[a] +
                                               in->brick[a] - 1) / in->brick[a]))
            return SC__BAD("store: '%s' has inconsistent mesh, order or page grid on axis %c",
                           path, "ijk"[a]);
        s->grid.lo[a] = in->editable_lo[a];
        s->grid.hi[a] = in->editable_hi[a];
        s->grid.brick[a] = in->brick[a];
        s->grid.pages[a] = in->pages[a];
    }
    in->domain = (sc_domain)sc__get_u32(h + SH_DOMAIN);
    in->bits = (int)sc__get_u32(h + SH_BITS);
    in->bound = (sc_bound_mode)sc__get_u32(h + SH_BOUND);
    in->seed = sc__get_u64(h + SH_SEED);
    if (in->bits < 4 || in->bits > 16 || (in->bound != SC_BOUND_TIGHT && in->bound != SC_BOUND_PAPER)
        || (in->domain != SC_DOMAIN_VALID && in->domain != SC_DOMAIN_FULL))
        return SC__BAD("store: '%s' has unknown bits, bound or domain", path);
    for (int i = 0; i < 12; i++)
        in->placement[i] = sc__get_f64(h + SH_PLACEMENT + 8 * i);
    sc_camera_info *ci = &in->camera;
    memset(ci, 0, sizeof *ci);
    ci->projection = (sc_projection)sc__get_u32(h + SH_PROJECTION);
    ci->width = (int32_t)sc__get_u32(h + SH_WIDTH);
    ci->height = (int32_t)sc__get_u32(h + SH_HEIGHT);
    double *cam[5] = {ci->dir, ci->right, ci->upv, ci->center, ci->eye};
    for (int v = 0; v < 5; v++)
        for (int a = 0; a < 3; a++)
            cam[v][a] = sc__get_f64(h + SH_CAMERA + 8 * (3 * v + a));
    ci->pixel_size = sc__get_f64(h + SH_CAMERA + 8 * 15);
    ci->half_diagonal = sc__get_f64(h + SH_CAMERA + 8 * 16);
    ci->fovy_deg = sc__get_f64(h + SH_CAMERA + 8 * 17);
    /* Every field may be forged under a recomputed checksum: the frame
     * as strictly as the camera constructor, the placement as the volume
     * constructor, the bounds finite. */
    char what[160];
    snprintf(what, sizeof what, "store: '%s' has an invalid camera", path);
    sc_status cst = sc__camera_info_check(ctx, what, ci);
    if (cst != SC_OK)
        return cst;
    double Ainv[9], A[9];
    for (int r = 0; r < 3; r++)
        for (int k = 0; k < 3; k++)
            A[3 * r + k] = in->placement[4 * r + k];
    if (!sc__mat3_inverse(A, Ainv) || !isfinite(in->placement[3]) ||
        !isfinite(in->placement[7]) || !isfinite(in->placement[11]))
        return SC__BAD("store: '%s' has a singular or non-finite placement", path);
    in->page_count = sc__get_u64(h + SH_PAGE_COUNT);
    if (in->page_count != (uint64_t)in->pages[0] * in->pages[1] * in->pages[2])
        return SC__BAD("store: '%s' page count does not match its grid", path);
    uint64_t index_off = sc__get_u64(h + SH_INDEX_OFFSET);
    uint64_t base_off = sc__get_u64(h + SH_BASE_OFFSET);
    in->file_bytes = sc__get_u64(h + SH_FILE_BYTES);
    if (in->file_bytes != fsize)
        return SC__BAD("store: '%s' is %llu bytes but its header says %llu (truncated or "
                       "extended)",
                       path, (unsigned long long)fsize, (unsigned long long)in->file_bytes);
    in->has_base = (flags & SC_STORE_FLAG_BASE) != 0;
    uint64_t ib = in->page_count * SC_STORE_INDEX_ENTRY + 4;
    if (table) {
        uint64_t toff = sc__get_u64(h + SH_TABLE_OFFSET), tb = sc__get_u64(h + SH_TABLE_BYTES);
        if (toff < SC_STORE_HEADER_BYTES || toff > fsize || fsize - toff < tb ||
            toff + tb > index_off)
            return SC__BAD("store: '%s' footprint table lies outside the file", path);
        if (ci->projection != SC_ORTHOGRAPHIC)
            return SC__BAD("store: '%s' is a table store of a perspective view", path);
    }
    uint64_t bb = (uint64_t)ci->width * (uint64_t)ci->height * 8 + 4;
    if (index_off < SC_STORE_HEADER_BYTES || index_off > fsize || fsize - index_off < ib ||
        (in->has_base && (base_off < index_off + ib || base_off > fsize || fsize - base_off < bb)))
        return SC__BAD("store: '%s' index or base image lies outside the file", path);
    in->entries = sc__get_u64(h + SH_ENTRIES);
    in->coefficients = sc__get_u64(h + SH_COEFFICIENTS);
    in->paper_bound = sc__get_f64(h + SH_PAPER_BOUND);
    in->max_weight = sc__get_f64(h + SH_MAX_WEIGHT);
    if (!(in->paper_bound >= 0) || !isfinite(in->paper_bound) || !(in->max_weight >= 0) ||
        !isfinite(in->max_weight))
        return SC__BAD("store: '%s' has a negative or non-finite weight bound", path);
    s->baked_crc = sc__get_u32(h + SH_BAKED_CRC);
    for (int b = 0; b < SC_STORE_HIST_BINS; b++)
        in->hist[b] = sc__get_u64(h + SH_HIST + 8 * b);
    in->weight_bytes = sc__get_u64(h + SH_WEIGHT_BYTES);
    in->index_bytes = sc__get_u64(h + SH_INDEX_BYTES);
    s->wide = in->bits > 8;
    return SC_OK;
}

static sc_status sc__index_load(sc_store *s, const char *path, uint64_t index_off)
{
    sc_context *ctx = s->ctx;
    uint64_t np = s->info.page_count;
    size_t ib = (size_t)np * SC_STORE_INDEX_ENTRY;
    s->index = sc__alloc(ctx, ib + 4);
    if (!s->index)
        return SC_OUT_OF_MEMORY;
    sc_status st = sc__read(s, "the page index", s->index, ib + 4, index_off);
    if (st != SC_OK)
        return st;
    if (sc__get_u32(s->index + ib) != sc__crc32c(0, s->index, ib))
        return SC__BAD("store: '%s' page index checksum mismatch (corrupted)", path);
    for (uint64_t p = 0; p < np; p++) {
        uint64_t off = sc__index_offset(s, p), size = sc__index_size(s, p);
        if (off < SC_STORE_HEADER_BYTES || off > index_off || index_off - off < size ||
            size < SC_STORE_PAGE_HEAD)
            return SC__BAD("store: '%s' page %llu lies outside the page area", path,
                           (unsigned long long)p);
    }
    return SC_OK;
}

static sc_status sc__base_load(sc_store *s, const char *path, uint64_t base_off)
{
    sc_context *ctx = s->ctx;
    size_t np = (size_t)s->info.camera.width * s->info.camera.height;
    unsigned char *bb = sc__alloc(ctx, np * 8 + 4);
    s->base = sc__alloc(ctx, np * sizeof *s->base);
    if (!bb || !s->base) {
        sc__free(ctx, bb);
        return SC_OUT_OF_MEMORY;
    }
    sc_status st = sc__read(s, "the base image", bb, np * 8 + 4, base_off);
    if (st == SC_OK && sc__get_u32(bb + np * 8) != sc__crc32c(0, bb, np * 8))
        st = SC__BAD("store: '%s' base image checksum mismatch (corrupted)", path);
    for (size_t p = 0; st == SC_OK && p < np; p++) {
        s->base[p] = sc__get_f64(bb + 8 * p);
        if (!isfinite(s->base[p]))
            st = SC__BAD("store: '%s' base image is not finite at pixel %zu", path, p);
    }
    sc__free(ctx, bb);
    return st;
}

/* A table store's view geometry (a volume without coefficients:
 * footprints depend on geometry alone) and camera, and its table,
 * checked against the table that view has. */
static sc_status sc__table_open(sc_store *s, const char *path, uint64_t off, uint64_t n)
{
    sc_volume_desc d;
    sc_store_volume_desc(s, &d);
    sc_status st = sc__volume_geometry(s->ctx, &d, &s->geom);
    if (st == SC_OK)
        st = sc_store_camera(s, &s->geom_cam);
    /* the node count is the file's (0 for the axis kind: then the view
     * must be an axis view, which the load checks) */
    unsigned char head[16];
    int rc = n >= 16 ? s->io->read_at(s->file, head, 16, off) : EIO;
    uint32_t nodes = rc ? 0 : sc__get_u32(head + 8);
    if (st == SC_OK && (rc || nodes > 256))
        st = SC__BAD_AT(s, "store: '%s' footprint table has %u nodes a pixel (0..256)", path,
                        nodes);
    sc__fptable *t = NULL;
    if (st == SC_OK)
        st = sc__fptable_geometry(s->ctx, s->geom, s->geom_cam, (int)nodes, 4, &t);
    if (st == SC_INVALID_ARGUMENT) { /* the header's view cannot have a table */
        const char *why = NULL;
        sc_context_error(s->ctx, &why);
        char msg[SC__MSG_MAX];
        snprintf(msg, sizeof msg, "%s", why ? why : "");
        st = SC__BAD_AT(s, "store: '%s': %s", path, msg);
    }
    if (st == SC_OK)
        st = sc__fptable_load(s, path, off, n, t);
    if (st != SC_OK) {
        sc__fptable_destroy(t);
        return st;
    }
    s->table = t;
    return SC_OK;
}

/* ---------------------------------------------------------------------
 * The store as its page cache's source
 * --------------------------------------------------------------------- */

/* What a page holds in the cache: its bytes and its decoded offsets. */
size_t sc__cache_page_bytes(const sc_store *s, uint64_t page)
{
    int32_t c0[3], c1[3];
    sc__grid_page_box(&s->grid, page, c0, c1);
    size_t ncoef = (size_t)(c1[0] - c0[0]) * (size_t)(c1[1] - c0[1]) * (size_t)(c1[2] - c0[2]);
    return sc__cache_entry_bytes() + sc__index_size(s, page) + 4 * (ncoef + 1);
}

size_t sc__cache_largest_page(const sc_store *s)
{
    size_t most = 0;
    for (uint64_t p = 0; p < s->info.page_count; p++) {
        size_t b = sc__cache_page_bytes(s, p);
        most = b > most ? b : most;
    }
    return most;
}

size_t sc__cache_default_budget(const sc_store *s, uint64_t cap)
{
    uint64_t total = 0;
    size_t most = 0;
    for (uint64_t p = 0; p < s->info.page_count; p++) {
        size_t b = sc__cache_page_bytes(s, p);
        total += b;
        most = b > most ? b : most;
    }
    uint64_t budget = total < cap ? total : cap;
    if (budget < most)
        budget = most;
    return budget > (uint64_t)SIZE_MAX ? SIZE_MAX : (size_t)budget;
}


uint64_t sc__phys_quarter(void)
{
#if defined(_SC_PHYS_PAGES) && defined(_SC_PAGESIZE)
    long pages = sysconf(_SC_PHYS_PAGES), psize = sysconf(_SC_PAGESIZE);
    if (pages > 0 && psize > 0)
        return (uint64_t)pages * (uint64_t)psize / 4;
#endif
    return (uint64_t)64 << 20; /* where the machine does not say */
}

static size_t sc__source_bytes(void *user, uint64_t page)
{
    return sc__cache_page_bytes(user, page);
}

static sc_status sc__source_load(void *user, sc_context *report, uint64_t page,
                                 unsigned char **buf, size_t *cap, sc__page *pg)
{
    return sc__page_load(user, report, page, buf, cap, pg);
}

sc_status sc_store_open(sc_context *ctx, const char *path, const sc_store_open_opts *opts,
                        sc_store **out)
{
    return sc__store_open_capped(ctx, path, opts, sc__phys_quarter(), out);
}

sc_status sc__store_open_capped(sc_context *ctx, const char *path,
                                const sc_store_open_opts *opts, uint64_t cap, sc_store **out)
{
    if (!out)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "store: out is NULL");
    *out = NULL;
    if (!ctx || !path)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "store: context or path is NULL");
    sc_store_open_opts defaults;
    sc_store_open_opts_init(&defaults);
    sc_status opts_st = sc__opts_take(ctx, "store open options", opts, &defaults, sizeof defaults);
    if (opts_st != SC_OK)
        return opts_st;
    opts = &defaults;
    if ((opts_st = sc__io_check(ctx, opts->io, "store")) != SC_OK)
        return opts_st;
    sc_store *s = sc__calloc(ctx, 1, sizeof *s);
    if (!s)
        return SC_OUT_OF_MEMORY;
    s->ctx = ctx;
    if (pthread_mutex_init(&s->alpha_lock, NULL) != 0) {
        sc__free(ctx, s);
        return sc__fail(ctx, SC_OUT_OF_MEMORY, "store: cannot create its lock");
    }
    size_t plen = strlen(path);
    snprintf(s->name, sizeof s->name, "%s%s", plen >= sizeof s->name ? "..." : "",
             plen >= sizeof s->name ? path + plen - (sizeof s->name - 4) : path);
    s->io = opts->io ? opts->io : sc_io_posix();
    int rc = s->io->open(s->io->user, path, SC_IO_READ, &s->file);
    if (rc) {
        sc__free(ctx, s);
        return sc__fail(ctx, SC_IO, "store: cannot open '%s': %s", path, strerror(rc));
    }
    uint64_t fsize = 0;
    unsigned char h[SC_STORE_HEADER_BYTES];
    sc_status st = SC_OK;
    /* a manifest: its parts, read as the one file they merge into */
    if (s->io->size(s->file, &fsize) == 0 && fsize >= 8) {
        if ((rc = s->io->read_at(s->file, h, 8, 0)) != 0) {
            sc_store_close(s);
            return sc__fail(ctx, SC_IO, "store: reading '%s': %s", path, strerror(rc));
        }
    }
    if (fsize >= 8 && !memcmp(h, SC_MANIFEST_MAGIC, 8)) {
        s->io->close(s->file);
        s->file = NULL;
        st = sc__manifest_open(ctx, s->io, path, &s->parts);
        if (st != SC_OK) {
            sc_store_close(s);
            return st;
        }
        s->io = sc__parts_io(s->parts);
        s->file = sc__parts_file(s->parts);
    }
    if ((rc = s->io->size(s->file, &fsize)) != 0)
        st = sc__fail(ctx, SC_IO, "store: cannot stat '%s': %s", path, strerror(rc));
    else if (fsize < SC_STORE_HEADER_BYTES)
        st = (fsize >= 8 && s->io->read_at(s->file, h, 8, 0) == 0 &&
              memcmp(h, SC_STORE_MAGIC, 8) == 0)
                 ? SC__BAD("store: '%s' is truncated (%llu bytes, shorter than its header)", path,
                           (unsigned long long)fsize)
                 : SC__BAD("store: '%s' is not a splinecast store (%llu bytes)", path,
                           (unsigned long long)fsize);
    else if ((st = sc__read(s, "the header", h, sizeof h, 0)) != SC_OK)
        ;
    else if (memcmp(h, SC_PART_MAGIC, 8) == 0)
        st = sc__fail(ctx, SC_UNSUPPORTED,
                      "store: '%s' is part %u of %u of a store: merge the parts (splinecast "
                      "merge, sc_store_merge) or open a manifest of them",
                      path, sc__get_u32(h + SH_PART_INDEX), sc__get_u32(h + SH_PART_COUNT));
    else if (memcmp(h, SC_SCENE_STORE_MAGIC, 8) == 0)
        st = sc__fail(ctx, SC_UNSUPPORTED,
                      "store: '%s' is the store of a scene of patches; open it as a scene store "
                      "(sc_scene_store_open, or the CLI with --scene)",
                      path);
    else
        st = sc__header_decode(s, h, fsize, path);
    if (st == SC_OK)
        st = sc__index_load(s, path, sc__get_u64(h + SH_INDEX_OFFSET));
    if (st == SC_OK && s->info.has_base)
        st = sc__base_load(s, path, sc__get_u64(h + SH_BASE_OFFSET));
    if (st == SC_OK && (sc__get_u32(h + SH_FLAGS) & SC_STORE_FLAG_TABLE))
        st = sc__table_open(s, path, sc__get_u64(h + SH_TABLE_OFFSET),
                            sc__get_u64(h + SH_TABLE_BYTES));
    if (st == SC_OK) {
        sc__cache_source src = {s, s->info.page_count, sc__source_bytes, sc__source_load};
        st = sc__cache_create(ctx, &src,
                              opts->mem_budget ? opts->mem_budget
                                               : sc__cache_default_budget(s, cap),
                              &s->cache);
    }
    if (st != SC_OK) {
        sc_store_close(s);
        return st;
    }
    *out = s;
    return SC_OK;
}

void sc_store_close(sc_store *s)
{
    if (!s)
        return;
    sc__cache_destroy(s->cache);
    if (s->file)
        s->io->close(s->file);
    sc__free(s->ctx, s->index);
    sc__free(s->ctx, s->base);
    sc__free(s->ctx, s->alpha);
    sc__fptable_destroy(s->table);
    sc_camera_destroy(s->geom_cam);
    sc_volume_destroy(s->geom);
    sc__parts_close(s->parts);
    pthread_mutex_destroy(&s->alpha_lock);
    sc__free(s->ctx, s);
}

void sc_store_get_info(const sc_store *s, sc_store_info *info) { *info = s->info; }

sc_status sc_store_camera(const sc_store *s, sc_camera **out)
{
    return sc__camera_from_info(s->ctx, &s->info.camera, out);
}

void sc_store_volume_desc(const sc_store *s, sc_volume_desc *d)
{
    sc_volume_desc_init(d);
    for (int a = 0; a < 3; a++) {
        d->dims[a] = s->info.dims[a];
        d->order[a] = s->info.orders[a];
    }
    d->domain = s->info.domain;
    memcpy(d->placement, s->info.placement, sizeof d->placement);
}

void sc_store_cache_stats(const sc_store *s, sc_cache_stats *st) { sc__cache_stats(s->cache, st); }

sc_status sc__page_load(sc_store *s, sc_context *report, uint64_t p, unsigned char **bufp,
                        size_t *capp, sc__page *pg)
{
    sc_context *ctx = report; /* where errors go; memory comes from the store's */
    uint64_t off = sc__index_offset(s, p);
    size_t size = sc__index_size(s, p);
    int32_t c0[3], c1[3];
    sc__grid_page_box(&s->grid, p, c0, c1);
    uint32_t ncoef = (uint32_t)((c1[0] - c0[0]) * (c1[1] - c0[1]) * (c1[2] - c0[2]));
    /* The decoded offsets sit after the page's bytes, 4-aligned. */
    size_t at = (size + 3) & ~(size_t)3, need = at + 4 * ((size_t)ncoef + 1);
    if (*capp < need) {
        sc__free(s->ctx, *bufp);
        *capp = 0;
        if (!(*bufp = sc__alloc(s->ctx, need)))
            return sc__fail(report, SC_OUT_OF_MEMORY, "store '%s': no memory for page %llu",
                            s->name, (unsigned long long)p);
        *capp = need;
    }
    unsigned char *buf = *bufp;
    char what[64];
    snprintf(what, sizeof what, "page %llu", (unsigned long long)p);
    sc_status st = sc__read_into(s, report, what, buf, size, off);
    if (st != SC_OK)
        return st;
#define SC__PAGE_BAD(why)                                                                     \
    do {                                                                                       \
        return sc__fail(ctx, SC_FORMAT, "store '%s': page %llu (offset %llu) is corrupted: %s", \
                        s->name, (unsigned long long)p, (unsigned long long)off, why);         \
    } while (0)
    if (sc__get_u32(buf) != SC_STORE_PAGE_MAGIC || sc__crc32c(0, buf, size) != sc__index_crc(s, p))
        SC__PAGE_BAD("checksum mismatch");
    uint64_t id = sc__get_u32(buf + 4) | (uint64_t)sc__get_u32(buf + 12) << 32;
    if (id != p || sc__get_u32(buf + 8) != ncoef)
        SC__PAGE_BAD("it holds another page");
    double delta = sc__get_f64(buf + 16);
    if (!(delta >= 0) || !isfinite(delta))
        SC__PAGE_BAD("quantization step is not finite");
    size_t head = SC_STORE_PAGE_HEAD + 4 * ((size_t)ncoef + 1);
    if (size < head)
        SC__PAGE_BAD("too short for its offsets");
    uint32_t *rec = (uint32_t *)(buf + at);
    const unsigned char *data = buf + head;
    size_t dbytes = size - head;
    const int64_t W = s->info.camera.width, H = s->info.camera.height;
    for (uint32_t c = 0; c <= ncoef; c++) {
        rec[c] = sc__get_u32(buf + SC_STORE_PAGE_HEAD + 4 * c);
        if ((c > 0 && rec[c] < rec[c - 1]) || rec[c] > dbytes || (c == ncoef && rec[c] != dbytes))
            SC__PAGE_BAD("record offsets out of order");
    }
    /* Walk every record once: rows inside the image, lengths adding up. */
    for (uint32_t c = 0; c < ncoef; c++) {
        const unsigned char *q = data + rec[c], *end = data + rec[c + 1];
        if (q == end)
            continue;
        uint64_t r0, nrows, nent, sum = 0;
        if (!sc__get_varint(&q, end, &r0) || !sc__get_varint(&q, end, &nrows) ||
            !sc__get_varint(&q, end, &nent) || r0 + nrows > (uint64_t)H ||
            (uint64_t)(end - q) < (nent << s->wide))
            SC__PAGE_BAD("bad record header");
        q += nent << s->wide;
        int64_t col = 0;
        for (uint64_t r = 0; r < nrows; r++) {
            uint64_t dc, len;
            if (!sc__get_varint(&q, end, &dc) || !sc__get_varint(&q, end, &len))
                SC__PAGE_BAD("record rows run past its end");
            col += sc__unzigzag(dc);
            if (len && (col < 0 || col + (int64_t)len > W))
                SC__PAGE_BAD("a run leaves the image");
            sum += len;
        }
        if (sum != nent || q != end)
            SC__PAGE_BAD("record lengths do not add up");
    }
#undef SC__PAGE_BAD
    pg->id = p;
    memcpy(pg->c0, c0, sizeof c0);
    memcpy(pg->c1, c1, sizeof c1);
    pg->ncoef = ncoef;
    pg->delta = delta;
    pg->rec = rec;
    pg->data = data;
    pg->bytes = size;
    return SC_OK;
}

sc_status sc_store_footprint(sc_store *s, int32_t i, int32_t j, int32_t k, sc_store_entry *out,
                             size_t cap, size_t *count)
{
    if (!s || !count)
        return sc__fail(s ? s->ctx : NULL, SC_INVALID_ARGUMENT, "footprint: NULL argument");
    *count = 0;
    int32_t ijk[3] = {i, j, k};
    uint64_t page;
    uint32_t local;
    if (!sc__grid_locate(&s->grid, ijk, &page, &local))
        return sc__fail(s->ctx, SC_RANGE,
                        "footprint: coefficient (%d, %d, %d) is outside the store's editable "
                        "region",
                        (int)i, (int)j, (int)k);
    if (s->table)
        return sc__table_footprint(s, ijk, out, cap, count);
    const sc__page *pg;
    sc_status st = sc__cache_get(s->cache, s->ctx, page, &pg);
    if (st != SC_OK)
        return st;
    sc__rec_iter it;
    sc__row row;
    size_t n = 0;
    sc__rec_begin(&it, pg, local, s->wide);
    while (sc__rec_next(&it, &row))
        for (int32_t t = 0; t < row.len; t++, n++)
            if (n < cap && out) {
                out[n].col = row.col0 + t;
                out[n].row = row.row;
                out[n].qv = sc__qv_at(row.w, t, s->wide);
                out[n].weight = out[n].qv * pg->delta;
            }
    sc__cache_put(s->cache, pg);
    *count = n;
    if (n > cap) /* a size query (cap 0) is no error: nothing is left to read */
        return cap ? sc__fail(s->ctx, SC_RANGE, "footprint: %zu entries do not fit in %zu", n,
                              cap)
                   : SC_RANGE;
    return SC_OK;
}
