/* sc_scene_store.c -- one store over all patches of a scene.
 *
 * Footprints of different patches never mix (a weight belongs to one
 * coefficient of one patch), so a scene store is a small header with the
 * global coefficient numbering, followed by one ordinary store per patch,
 * all of the same camera (docs/store-format.md, "Scene stores").  Each
 * patch store is written and read through a window of the one file: the
 * single-patch writer, reader, checks and cache serve unchanged. */
#include "splinecast_scene.h"

#include "sc_internal.h"
#include "sc_parallel.h"
#include "sc_store_internal.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum {
    SS_MAGIC = 0, SS_VERSION = 8, SS_BOM = 12, SS_PATCHES = 16, SS_COEFFICIENTS = 24,
    SS_FILE_BYTES = 32, SS_TABLE = 64, /* 48 bytes a patch, then a CRC32C */
    SS_ENTRY = 48, SS_ALIGN = 4096
};
#define SC_SCENE_STORE_VERSION 1u
#define SC_SCENE_STORE_MAX_PATCHES 65536

/* ---------------------------------------------------------------------
 * A window [off, off + size) of one open file, as an sc_io whose single
 * "file" is the window itself: the patch store's writer and reader use it
 * as if it were a whole file.  Renames and removes are no-ops: the scene
 * file is renamed (or removed) as a whole.
 * --------------------------------------------------------------------- */

typedef struct sc__window {
    sc_io io;
    const sc_io *base;
    void *file;
    uint64_t off, size; /* size: readable bytes (reading) */
    uint64_t end;       /* bytes written so far (writing) */
} sc__window;

static int sc__win_open(void *user, const char *path, int mode, void **file)
{
    (void)path;
    (void)mode;
    *file = user;
    return 0;
}
static int sc__win_read(void *file, void *buf, size_t n, uint64_t offset)
{
    sc__window *w = file;
    if (offset > w->size || n > w->size - offset)
        return EIO; /* past the patch store: as past a file's end */
    return w->base->read_at(w->file, buf, n, w->off + offset);
}
static int sc__win_write(void *file, const void *buf, size_t n, uint64_t offset)
{
    sc__window *w = file;
    int rc = w->base->write_at(w->file, buf, n, w->off + offset);
    if (!rc && offset + n > w->end)
        w->end = offset + n;
    return rc;
}
static int sc__win_size(void *file, uint64_t *size)
{
    *size = ((sc__window *)file)->size;
    return 0;
}
static int sc__win_sync(void *file)
{
    sc__window *w = file;
    return w->base->sync(w->file);
}
static int sc__win_close(void *file)
{
    (void)file;
    return 0;
}
static int sc__win_rename(void *user, const char *from, const char *to)
{
    (void)user;
    (void)from;
    (void)to;
    return 0;
}
static int sc__win_remove(void *user, const char *path)
{
    (void)user;
    (void)path;
    return 0;
}

static void sc__window_init(sc__window *w, const sc_io *base, void *file, uint64_t off,
                            uint64_t size)
{
    memset(w, 0, sizeof *w);
    w->io = (sc_io){SC_IO_VERSION, w, sc__win_open, sc__win_read, sc__win_write, sc__win_size,
                    sc__win_sync, sc__win_close, sc__win_rename, sc__win_remove};
    w->base = base;
    w->file = file;
    w->off = off;
    w->size = size;
}

/* ---------------------------------------------------------------------
 * Writing
 * --------------------------------------------------------------------- */

typedef struct sc__scene_progress {
    sc_progress_fn fn;
    void *user;
    double done, share; /* fraction before this patch, this patch's */
} sc__scene_progress;

static int sc__patch_progress(void *user, double f)
{
    sc__scene_progress *p = user;
    return p->fn(p->user, p->done + p->share * f);
}

static uint64_t sc__coef_count(const sc_volume *vol)
{
    return (uint64_t)vol->n[0] * (uint64_t)vol->n[1] * (uint64_t)vol->n[2];
}

sc_status sc_scene_preprocess(const sc_scene *scene, const sc_camera *cam, const char *path,
                              const sc_preprocess_opts *opts)
{
    if (!scene)
        return SC_INVALID_ARGUMENT;
    int np = sc_scene_patch_count(scene);
    if (np == 0)
        return SC_INVALID_ARGUMENT;
    sc_context *ctx = sc_scene_patch(scene, 0)->ctx;
    if (!cam || !path)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "scene preprocess: camera or path is NULL");
    if (np > SC_SCENE_STORE_MAX_PATCHES)
        return sc__fail(ctx, SC_RANGE, "scene preprocess: %d patches, at most %d", np,
                        SC_SCENE_STORE_MAX_PATCHES);
    sc_preprocess_opts defaults;
    sc_preprocess_opts_init(&defaults);
    sc_status opts_st = sc__opts_take(ctx, "scene preprocess options", opts, &defaults, sizeof defaults);
    if (opts_st != SC_OK)
        return opts_st;
    opts = &defaults;
    if ((opts_st = sc__io_check(ctx, opts->io, "scene preprocess")) != SC_OK)
        return opts_st;
    if (opts->has_editable)
        return sc__fail(ctx, SC_UNSUPPORTED,
                        "scene preprocess: an editable region is per patch; a scene store makes "
                        "every coefficient of every patch editable");
    const sc_io *io = opts->io ? opts->io : sc_io_posix();
    size_t hbytes = SS_TABLE + (size_t)np * SS_ENTRY + 4;
    size_t plen = strlen(path);
    char *tmp = sc__alloc(ctx, plen + 40);
    unsigned char *h = sc__calloc(ctx, 1, hbytes);
    if (!tmp || !h) {
        sc__free(ctx, tmp);
        sc__free(ctx, h);
        return SC_OUT_OF_MEMORY;
    }
    void *file = NULL;
    sc_status st = sc__create_temp(ctx, io, path, tmp, plen + 40, &file);
    if (st != SC_OK) {
        sc__free(ctx, tmp);
        sc__free(ctx, h);
        return st;
    }
    /* Total work, for progress: coefficients. */
    uint64_t total = 0, first = 0;
    for (int p = 0; p < np; p++)
        total += sc__coef_count(sc_scene_patch(scene, p));
    uint64_t off = (hbytes + SS_ALIGN - 1) / SS_ALIGN * SS_ALIGN;
    sc__scene_progress prog = {opts->progress, opts->progress_user, 0, 0};
    for (int p = 0; p < np && st == SC_OK; p++) {
        const sc_volume *vol = sc_scene_patch(scene, p);
        sc__window w;
        sc__window_init(&w, io, file, off, 0);
        sc_preprocess_opts po = *opts;
        po.io = &w.io;
        uint64_t count = sc__coef_count(vol);
        if (opts->progress) {
            prog.share = (double)count / (double)total;
            po.progress = sc__patch_progress;
            po.progress_user = &prog;
        }
        char name[64];
        snprintf(name, sizeof name, "patch %d", p);
        st = sc_preprocess(vol, cam, name, &po);
        if (st != SC_OK)
            break;
        unsigned char *e = h + SS_TABLE + (size_t)p * SS_ENTRY;
        sc__put_u64(e, first);
        sc__put_u64(e + 8, count);
        for (int a = 0; a < 3; a++)
            sc__put_u32(e + 16 + 4 * a, (uint32_t)vol->n[a]);
        sc__put_u64(e + 32, off);
        sc__put_u64(e + 40, w.end);
        first += count;
        off = (off + w.end + SS_ALIGN - 1) / SS_ALIGN * SS_ALIGN;
        prog.done += prog.share;
    }
    int rc = 0;
    if (st == SC_OK) {
        memcpy(h + SS_MAGIC, SC_SCENE_STORE_MAGIC, 8);
        sc__put_u32(h + SS_VERSION, SC_SCENE_STORE_VERSION);
        sc__put_u32(h + SS_BOM, SC_STORE_BOM);
        sc__put_u32(h + SS_PATCHES, (uint32_t)np);
        sc__put_u64(h + SS_COEFFICIENTS, first);
        uint64_t last_end = sc__get_u64(h + SS_TABLE + (size_t)(np - 1) * SS_ENTRY + 32) +
                            sc__get_u64(h + SS_TABLE + (size_t)(np - 1) * SS_ENTRY + 40);
        sc__put_u64(h + SS_FILE_BYTES, last_end);
        sc__put_u32(h + hbytes - 4, sc__crc32c(0, h, hbytes - 4));
        if ((rc = io->write_at(file, h, hbytes, 0)) != 0 || (rc = io->sync(file)) != 0)
            st = sc__fail(ctx, SC_IO, "scene preprocess: writing '%s': %s", tmp, strerror(rc));
    }
    rc = io->close(file);
    if (st == SC_OK && rc)
        st = sc__fail(ctx, SC_IO, "scene preprocess: closing '%s': %s", tmp, strerror(rc));
    if (st == SC_OK && (rc = io->rename(io->user, tmp, path)) != 0)
        st = sc__fail(ctx, SC_IO, "scene preprocess: renaming '%s' to '%s': %s", tmp, path,
                      strerror(rc));
    if (st != SC_OK)
        io->remove(io->user, tmp);
    sc__free(ctx, tmp);
    sc__free(ctx, h);
    return st;
}

/* ---------------------------------------------------------------------
 * Reading
 * --------------------------------------------------------------------- */

struct sc_scene_store {
    sc_context *ctx;
    const sc_io *io;
    void *file;
    int n;
    uint64_t coefficients;
    uint64_t *first;     /* global number of each patch's coefficient 0 */
    sc__window *windows; /* n of them; the stores read through these */
    sc_store **stores;
};

#define SC__SBAD(...) sc__fail(ctx, SC_FORMAT, __VA_ARGS__)

void sc_scene_store_close(sc_scene_store *ss)
{
    if (!ss)
        return;
    for (int p = 0; p < ss->n && ss->stores; p++)
        sc_store_close(ss->stores[p]);
    if (ss->file)
        ss->io->close(ss->file);
    sc__free(ss->ctx, ss->stores);
    sc__free(ss->ctx, ss->windows);
    sc__free(ss->ctx, ss->first);
    sc__free(ss->ctx, ss);
}

/* Check the header and patch table (h, hbytes bytes) against the file. */
static sc_status sc__scene_table_check(sc_context *ctx, const char *path, const unsigned char *h,
                                       size_t hbytes, int n, uint64_t fsize)
{
    if (sc__get_u32(h + hbytes - 4) != sc__crc32c(0, h, hbytes - 4))
        return SC__SBAD("scene store '%s': header checksum mismatch (corrupted)", path);
    uint64_t first = 0, prev_end = hbytes;
    for (int p = 0; p < n; p++) {
        const unsigned char *e = h + SS_TABLE + (size_t)p * SS_ENTRY;
        uint64_t f = sc__get_u64(e), count = sc__get_u64(e + 8);
        uint64_t off = sc__get_u64(e + 32), bytes = sc__get_u64(e + 40);
        uint64_t dims = 1;
        for (int a = 0; a < 3; a++) {
            uint32_t d = sc__get_u32(e + 16 + 4 * a);
            dims = d && dims <= UINT64_MAX / d ? dims * d : 0;
        }
        if (f != first || count != dims || count == 0 || count > UINT64_MAX - first)
            return SC__SBAD("scene store '%s': patch %d: coefficients %llu.. (%llu) do not follow "
                            "the numbering",
                            path, p, (unsigned long long)f, (unsigned long long)count);
        if (off < prev_end || off > fsize || bytes > fsize - off ||
            bytes < SC_STORE_HEADER_BYTES)
            return SC__SBAD("scene store '%s': patch %d: its store at %llu (%llu bytes) is not "
                            "inside the %llu-byte file (truncated?)",
                            path, p, (unsigned long long)off, (unsigned long long)bytes,
                            (unsigned long long)fsize);
        first += count;
        prev_end = off + bytes;
    }
    if (sc__get_u64(h + SS_COEFFICIENTS) != first)
        return SC__SBAD("scene store '%s': %llu coefficients in the header, %llu in the patches",
                        path, (unsigned long long)sc__get_u64(h + SS_COEFFICIENTS),
                        (unsigned long long)first);
    if (sc__get_u64(h + SS_FILE_BYTES) != fsize)
        return SC__SBAD("scene store '%s': %llu bytes, the header says %llu (truncated?)", path,
                        (unsigned long long)fsize,
                        (unsigned long long)sc__get_u64(h + SS_FILE_BYTES));
    return SC_OK;
}

static int sc__camera_info_equal(const sc_camera_info *a, const sc_camera_info *b)
{
    if (a->projection != b->projection || a->width != b->width || a->height != b->height)
        return 0;
    const double *x[] = {a->dir, a->right, a->upv, a->center, a->eye};
    const double *y[] = {b->dir, b->right, b->upv, b->center, b->eye};
    for (int v = 0; v < 5; v++)
        if (memcmp(x[v], y[v], 3 * sizeof(double)) != 0)
            return 0;
    return a->pixel_size == b->pixel_size && a->half_diagonal == b->half_diagonal &&
           a->fovy_deg == b->fovy_deg;
}

sc_status sc_scene_store_open(sc_context *ctx, const char *path, const sc_store_open_opts *opts,
                              sc_scene_store **out)
{
    if (!out)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "scene store: out is NULL");
    *out = NULL;
    if (!ctx || !path)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "scene store: context or path is NULL");
    sc_store_open_opts defaults;
    sc_store_open_opts_init(&defaults);
    sc_status opts_st = sc__opts_take(ctx, "scene store open options", opts, &defaults, sizeof defaults);
    if (opts_st != SC_OK)
        return opts_st;
    opts = &defaults;
    if ((opts_st = sc__io_check(ctx, opts->io, "scene store")) != SC_OK)
        return opts_st;
    sc_scene_store *ss = sc__calloc(ctx, 1, sizeof *ss);
    if (!ss)
        return SC_OUT_OF_MEMORY;
    ss->ctx = ctx;
    ss->io = opts->io ? opts->io : sc_io_posix();
    int rc = ss->io->open(ss->io->user, path, SC_IO_READ, &ss->file);
    if (rc) {
        ss->file = NULL;
        sc_scene_store_close(ss);
        return sc__fail(ctx, SC_IO, "scene store: cannot open '%s': %s", path, strerror(rc));
    }
    uint64_t fsize = 0;
    unsigned char fixed[SS_TABLE];
    unsigned char *h = NULL;
    sc_status st = SC_OK;
    if ((rc = ss->io->size(ss->file, &fsize)) != 0)
        st = sc__fail(ctx, SC_IO, "scene store: cannot stat '%s': %s", path, strerror(rc));
    else if (fsize < SS_TABLE || ss->io->read_at(ss->file, fixed, SS_TABLE, 0) != 0)
        st = SC__SBAD("scene store: '%s' is not a scene store (%llu bytes)", path,
                      (unsigned long long)fsize);
    else if (memcmp(fixed, SC_SCENE_STORE_MAGIC, 8) != 0)
        st = memcmp(fixed, SC_STORE_MAGIC, 8) == 0
                 ? sc__fail(ctx, SC_UNSUPPORTED,
                            "scene store: '%s' is the store of a single volume, not of a scene",
                            path)
                 : SC__SBAD("scene store: '%s' is not a scene store", path);
    else if (sc__get_u32(fixed + SS_BOM) != SC_STORE_BOM)
        st = SC__SBAD("scene store '%s': byte order mark 0x%08x (corrupted or foreign)", path,
                      sc__get_u32(fixed + SS_BOM));
    else if (sc__get_u32(fixed + SS_VERSION) != SC_SCENE_STORE_VERSION)
        st = SC__SBAD("scene store '%s': format version %u; this library reads version %u", path,
                      sc__get_u32(fixed + SS_VERSION), SC_SCENE_STORE_VERSION);
    uint32_t n = st == SC_OK ? sc__get_u32(fixed + SS_PATCHES) : 0;
    if (st == SC_OK && (n == 0 || n > SC_SCENE_STORE_MAX_PATCHES))
        st = SC__SBAD("scene store '%s': %u patches (1..%d; corrupted?)", path, n,
                      SC_SCENE_STORE_MAX_PATCHES);
    size_t hbytes = SS_TABLE + (size_t)n * SS_ENTRY + 4;
    if (st == SC_OK && hbytes > fsize)
        st = SC__SBAD("scene store '%s': truncated inside its patch table", path);
    if (st == SC_OK) {
        h = sc__alloc(ctx, hbytes);
        ss->first = sc__alloc(ctx, n * sizeof *ss->first);
        ss->windows = sc__calloc(ctx, n, sizeof *ss->windows);
        ss->stores = sc__calloc(ctx, n, sizeof *ss->stores);
        if (!h || !ss->first || !ss->windows || !ss->stores)
            st = SC_OUT_OF_MEMORY;
        else if ((rc = ss->io->read_at(ss->file, h, hbytes, 0)) != 0)
            st = sc__fail(ctx, SC_IO, "scene store '%s': reading the header: %s", path,
                          strerror(rc));
        else
            st = sc__scene_table_check(ctx, path, h, hbytes, (int)n, fsize);
    }
    /* The cache budget is shared by size: each patch's store gets its
     * share of the file's bytes. */
    uint64_t stores_bytes = 0;
    for (uint32_t p = 0; p < n && st == SC_OK; p++)
        stores_bytes += sc__get_u64(h + SS_TABLE + (size_t)p * SS_ENTRY + 40);
    for (uint32_t p = 0; p < n && st == SC_OK; p++) {
        const unsigned char *e = h + SS_TABLE + (size_t)p * SS_ENTRY;
        uint64_t bytes = sc__get_u64(e + 40);
        ss->first[p] = sc__get_u64(e);
        sc__window_init(&ss->windows[p], ss->io, ss->file, sc__get_u64(e + 32), bytes);
        ss->n = (int)p + 1;
        sc_store_open_opts po = *opts;
        po.io = &ss->windows[p].io;
        /* a given budget is shared in proportion to the patch stores'
         * sizes; by default each patch keeps its whole store resident, up
         * to its share of a quarter of RAM */
        double share = (double)bytes / (double)stores_bytes;
        po.mem_budget = (size_t)((double)opts->mem_budget * share);
        if (opts->mem_budget && po.mem_budget == 0)
            po.mem_budget = 1; /* 0 would mean the default; the cache's floor applies */
        uint64_t cap = (uint64_t)((double)sc__phys_quarter() * share);
        char name[64];
        size_t plen = strlen(path);
        snprintf(name, sizeof name, "%s%s (patch %u)", plen > 40 ? "..." : "",
                 plen > 40 ? path + plen - 40 : path, p);
        if ((st = sc__store_open_capped(ctx, name, &po, cap, &ss->stores[p])) != SC_OK)
            break;
        sc_store_info a, b;
        sc_store_get_info(ss->stores[p], &a);
        sc_store_get_info(ss->stores[0], &b);
        for (int x = 0; x < 3 && st == SC_OK; x++)
            if ((uint32_t)a.dims[x] != sc__get_u32(e + 16 + 4 * x))
                st = SC__SBAD("scene store '%s': patch %u: its store's mesh is not the table's",
                              path, p);
        if (st == SC_OK && !sc__camera_info_equal(&a.camera, &b.camera))
            st = SC__SBAD("scene store '%s': patch %u was preprocessed for another view than "
                          "patch 0",
                          path, p);
    }
    ss->coefficients = st == SC_OK ? sc__get_u64(h + SS_COEFFICIENTS) : 0;
    sc__free(ctx, h);
    if (st != SC_OK) {
        sc_scene_store_close(ss);
        return st;
    }
    *out = ss;
    return SC_OK;
}

int sc_scene_store_patch_count(const sc_scene_store *ss) { return ss->n; }

sc_store *sc_scene_store_patch(const sc_scene_store *ss, int patch)
{
    return patch >= 0 && patch < ss->n ? ss->stores[patch] : NULL;
}

uint64_t sc_scene_store_first_coefficient(const sc_scene_store *ss, int patch)
{
    return patch >= 0 && patch < ss->n ? ss->first[patch] : ss->coefficients;
}

sc_status sc_scene_store_check(const sc_scene_store *ss, const sc_scene *scene)
{
    sc_context *ctx = ss->ctx;
    int np = sc_scene_patch_count(scene);
    if (np != ss->n)
        return sc__fail(ctx, SC_INVALID_ARGUMENT,
                        "scene store: it has %d patches, the scene %d", ss->n, np);
    for (int p = 0; p < np; p++) {
        sc_store_info in;
        sc_volume_desc vd;
        sc_store_get_info(ss->stores[p], &in);
        sc_volume_get_desc(sc_scene_patch(scene, p), &vd);
        for (int a = 0; a < 3; a++)
            if (in.dims[a] != vd.dims[a] || in.orders[a] != vd.order[a])
                return sc__fail(ctx, SC_INVALID_ARGUMENT,
                                "scene store: patch %d: the store's mesh %dx%dx%d (orders "
                                "%d,%d,%d) is not the scene's %dx%dx%d (orders %d,%d,%d)",
                                p, in.dims[0], in.dims[1], in.dims[2], in.orders[0],
                                in.orders[1], in.orders[2], vd.dims[0], vd.dims[1], vd.dims[2],
                                vd.order[0], vd.order[1], vd.order[2]);
        if (in.domain != vd.domain ||
            memcmp(in.placement, vd.placement, sizeof vd.placement) != 0)
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "scene store: patch %d: the store's domain or placement differs "
                            "from the scene's",
                            p);
    }
    return SC_OK;
}

sc_status sc_scene_store_camera(const sc_scene_store *ss, sc_camera **out)
{
    return sc_store_camera(ss->stores[0], out);
}

sc_status sc_scene_store_render(sc_scene_store *ss, const sc_scene *scene, int threads,
                                sc_image *img)
{
    sc_store_render_opts o;
    sc_store_render_opts_init(&o);
    o.threads = threads;
    return sc_scene_store_render_with(ss, scene, &o, img);
}

sc_status sc_scene_store_render_with(sc_scene_store *ss, const sc_scene *scene,
                                     const sc_store_render_opts *opts, sc_image *img)
{
    if (!ss || !scene || !img)
        return SC_INVALID_ARGUMENT;
    sc_store_render_opts o;
    sc_store_render_opts_init(&o);
    sc_status st = sc__opts_take(ss->ctx, "scene store render options", opts, &o, sizeof o);
    if (st != SC_OK)
        return st;
    if (o.map)
        return sc__fail(ss->ctx, SC_UNSUPPORTED,
                        "scene store render: a scene store serves its own view only (map given)");
    if ((st = sc_scene_store_check(ss, scene)) != SC_OK)
        return st;
    sc_image *part = NULL;
    if ((st = sc_image_create(ss->ctx, img->w, img->h, &part)) != SC_OK)
        return st;
    size_t np = (size_t)img->w * img->h;
    /* each patch a share of the progress, by its coefficients */
    uint64_t total = 0, done = 0;
    for (int p = 0; p < ss->n; p++) {
        sc_volume_desc vd;
        sc_volume_get_desc(sc_scene_patch(scene, p), &vd);
        total += (uint64_t)vd.dims[0] * vd.dims[1] * vd.dims[2];
    }
    for (int p = 0; p < ss->n && st == SC_OK; p++) {
        sc_volume_desc vd;
        sc_volume_get_desc(sc_scene_patch(scene, p), &vd);
        uint64_t count = (uint64_t)vd.dims[0] * vd.dims[1] * vd.dims[2];
        sc__progress_span span = {o.progress, o.progress_user, (double)done / (double)total,
                                  (double)count / (double)total};
        sc_store_render_opts po = o;
        if (o.progress) {
            po.progress = sc__progress_span_report;
            po.progress_user = &span;
        }
        st = sc_store_render_with(ss->stores[p], vd.coeffs, &po, p ? part : img);
        for (size_t x = 0; x < np && p && st == SC_OK; x++) {
            img->tau[x] += part->tau[x];
            img->alpha[x] = img->alpha[x] > part->alpha[x] ? img->alpha[x] : part->alpha[x];
        }
        done += count;
    }
    sc_image_destroy(part);
    return st;
}
