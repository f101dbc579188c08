/* sc_store_write.c -- preprocessing: every coefficient's footprint and
 * quantized weights, brick by brick, written as pages in brick order.
 *
 * A brick of coefficients is processed on its own (sc_footprint.c traces
 * only the rays and cells that can see it).  Memory is one brick per
 * thread plus the pages
 * waiting for their turn to be written; nothing grows with the store.
 * Workers take bricks in order and the page of brick b is written only
 * after pages 0..b-1, so the file does not depend on the thread count. */
#include "sc_store_internal.h"

#include "sc_footprint.h"
#include "sc_fptable.h"
#include "sc_file.h"
#include "sc_parallel.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

void sc_preprocess_opts_init_sized(sc_preprocess_opts *opts, size_t size)
{
    sc_preprocess_opts d;
    memset(&d, 0, sizeof d);
    d.bits = 8;
    d.bound = SC_BOUND_TIGHT;
    d.seed = 1;
    d.brick = 8;
    d.mem_budget = (size_t)64 << 20;
    sc__opts_init_sized(opts, size, &d, sizeof d);
}

uint32_t sc__baked_crc(const int32_t dims[3], const int32_t lo[3], const int32_t hi[3],
                       const double *coeffs)
{
    uint32_t crc = 0;
    unsigned char buf[8 * 256];
    size_t nb = 0;
    for (int32_t i = 0; i < dims[0]; i++)
        for (int32_t j = 0; j < dims[1]; j++)
            for (int32_t k = 0; k < dims[2]; k++) {
                if (i >= lo[0] && i < hi[0] && j >= lo[1] && j < hi[1] && k >= lo[2] &&
                    k < hi[2])
                    continue;
                sc__put_f64(buf + nb, coeffs[((int64_t)i * dims[1] + j) * dims[2] + k]);
                nb += 8;
                if (nb == sizeof buf) {
                    crc = sc__crc32c(crc, buf, nb);
                    nb = 0;
                }
            }
    return sc__crc32c(crc, buf, nb);
}

/* Largest eigenvalue of a symmetric 3x3 matrix (trigonometric method). */
static double sc__sym3_max_eig(const double m[9])
{
    double p1 = m[1] * m[1] + m[2] * m[2] + m[5] * m[5];
    double q = (m[0] + m[4] + m[8]) / 3;
    if (p1 == 0) {
        double r = m[0] > m[4] ? m[0] : m[4];
        return r > m[8] ? r : m[8];
    }
    double p2 = (m[0] - q) * (m[0] - q) + (m[4] - q) * (m[4] - q) + (m[8] - q) * (m[8] - q) +
                2 * p1;
    double p = sqrt(p2 / 6);
    double b[9];
    for (int i = 0; i < 9; i++)
        b[i] = (m[i] - (i % 4 == 0 ? q : 0)) / p;
    double det = b[0] * (b[4] * b[8] - b[5] * b[7]) - b[1] * (b[3] * b[8] - b[5] * b[6]) +
                 b[2] * (b[3] * b[7] - b[4] * b[6]);
    double r = det / 2;
    r = r < -1 ? -1 : r > 1 ? 1 : r;
    return q + 2 * p * cos(acos(r) / 3);
}

/* The a-priori bound of docs/store-format.md (Quantization).  Along the axis the ray advances
 * fastest, |dp/ds| >= 1 / (sqrt(3) sigma_max(A)), so that basis
 * integrates to at most sqrt(3) sigma_max(A); the other two are at most
 * their maxima.  Equal cubic orders, identity placement: 4 sqrt(3) / 9. */
static double sc__paper_bound(const sc_volume *vol)
{
    static const double NMAX[5] = {0, 1, 1, 0.75, 2.0 / 3.0};
    double m[3] = {NMAX[vol->o[0]], NMAX[vol->o[1]], NMAX[vol->o[2]]};
    /* product of the two largest maxima */
    double lo = m[0] < m[1] ? (m[0] < m[2] ? m[0] : m[2]) : (m[1] < m[2] ? m[1] : m[2]);
    double prod = m[0] * m[1] * m[2] / lo;
    double ata[9];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            ata[r * 3 + c] = vol->A[r] * vol->A[c] + vol->A[3 + r] * vol->A[3 + c] +
                             vol->A[6 + r] * vol->A[6 + c];
    double smax = sqrt(sc__sym3_max_eig(ata));
    return sqrt(3.0) * smax * prod * (1 + 1e-12);
}

/* ---------------------------------------------------------------------
 * One brick: footprints with exact weights (sc_footprint_kernel.c), then
 * the encoded page (sc_encode.c).
 * --------------------------------------------------------------------- */


typedef struct sc__writer {
    const sc_volume *vol;
    const sc_camera *cam;
    const sc_preprocess_opts *opts;
    sc__grid grid;
    uint64_t npages;      /* pages this file holds: first .. first + npages - 1 */
    uint64_t first, total; /* of the view's total pages (a part: its range) */
    int part_k, part_n;   /* a part: shard part_k of part_n; 0: a whole store */
    double paper_bound;
    const sc_io *io;
    void *file;
    uint64_t next_offset; /* where the next page goes */
    unsigned char *index;
    /* shared state, under lock */
    pthread_mutex_t lock;
    pthread_cond_t cond;
    uint64_t next_brick, next_write;
    sc__page_out *slots; /* ring, indexed by brick % nslots */
    int *slot_full;
    uint64_t nslots;
    size_t held_bytes;
    int failed, cancel;
    sc_status fail_code;
    char fail_msg[256];
    /* totals, added in page order */
    uint64_t entries, coefficients, weight_bytes, index_bytes;
    double maxw;
    uint64_t hist[SC_STORE_HIST_BINS];
} sc__writer;

/* ---------------------------------------------------------------------
 * Workers and in-order writing
 * --------------------------------------------------------------------- */

static void sc__writer_fail(sc__writer *wr, sc_status code, const char *fmt, ...)
{
    if (!wr->failed) {
        wr->failed = 1;
        wr->fail_code = code;
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(wr->fail_msg, sizeof wr->fail_msg, fmt, ap);
        va_end(ap);
    }
    pthread_cond_broadcast(&wr->cond);
}

/* Write every consecutive finished page from next_write on (under lock). */
static void sc__write_ready(sc__writer *wr)
{
    while (!wr->failed && wr->next_write < wr->npages &&
           wr->slot_full[wr->next_write % wr->nslots]) {
        uint64_t b = wr->next_write;
        sc__page_out *po = &wr->slots[b % wr->nslots];
        int rc = wr->io->write_at(wr->file, po->buf, po->size, wr->next_offset);
        if (rc) {
            sc__writer_fail(wr, SC_IO, "preprocess: writing page %llu: %s",
                            (unsigned long long)(wr->first + b), strerror(rc));
            return;
        }
        unsigned char *ix = wr->index + b * SC_STORE_INDEX_ENTRY;
        sc__put_u64(ix, wr->next_offset);
        sc__put_u32(ix + 8, (uint32_t)po->size);
        sc__put_u32(ix + 12, sc__crc32c(0, po->buf, po->size));
        sc__put_u64(ix + 16, po->entries);
        sc__put_f64(ix + 24, po->delta);
        wr->next_offset += po->size;
        wr->entries += po->entries;
        wr->coefficients += po->coefficients;
        wr->weight_bytes += po->weight_bytes;
        wr->index_bytes += po->index_bytes;
        wr->maxw = po->maxw > wr->maxw ? po->maxw : wr->maxw;
        for (int h = 0; h < SC_STORE_HIST_BINS; h++)
            wr->hist[h] += po->hist[h];
        wr->held_bytes -= po->size;
        sc__free(wr->vol->ctx, po->buf);
        po->buf = NULL;
        wr->slot_full[b % wr->nslots] = 0;
        wr->next_write++;
    }
    pthread_cond_broadcast(&wr->cond);
}

/* Task b of the pool: build brick b and hand its page over.  The pool
 * takes tasks in order, so the lowest brick not yet written is always
 * being built and never waits: bricks above it wait while the ring is
 * full or the finished pages exceed the memory budget. */
typedef struct sc__writer_job {
    sc__writer *wr;
    sc__builder *bd; /* one per worker */
    sc_progress_fn progress;
    void *progress_user;
    double base; /* the share of the whole the base image took first */
} sc__writer_job;

static sc_status sc__writer_task(void *p, size_t task, int worker)
{
    sc__writer_job *job = p;
    sc__writer *wr = job->wr;
    sc__builder *bd = &job->bd[worker];
    uint64_t b = task;
    pthread_mutex_lock(&wr->lock);
    while (!wr->failed && !wr->cancel &&
           (b >= wr->next_write + wr->nslots ||
            (wr->held_bytes > wr->opts->mem_budget && b > wr->next_write)))
        pthread_cond_wait(&wr->cond, &wr->lock);
    sc_status stop = wr->failed ? wr->fail_code : wr->cancel ? SC_CANCELLED : SC_OK;
    pthread_mutex_unlock(&wr->lock);
    if (stop != SC_OK)
        return stop;

    int32_t c0[3], c1[3], bn[3];
    b += wr->first; /* the page's number in the view (a part holds a range) */
    sc__grid_page_box(&wr->grid, b, c0, c1);
    for (int a = 0; a < 3; a++)
        bn[a] = c1[a] - c0[a];
    sc__page_out po = {0};
    sc_status st = sc__brick_footprints(bd, wr->vol, wr->cam, c0, c1, bn);
    if (st == SC_OK)
        st = sc__encode_page(bd, wr->vol, wr->cam->info.width, wr->opts,
                             wr->opts->bound == SC_BOUND_PAPER ? wr->paper_bound : 0, b, c0,
                             bn, &po);

    pthread_mutex_lock(&wr->lock);
    if (st == SC_RANGE) {
        sc__writer_fail(wr, st,
                        "preprocess: page %llu would be %zu bytes, beyond the store format's "
                        "%llu bytes a page (32-bit sizes and offsets): use a smaller brick",
                        (unsigned long long)b, po.size, (unsigned long long)sc__store_page_limit);
    } else if (st != SC_OK) {
        sc__writer_fail(wr, st, "preprocess: out of memory building page %llu",
                        (unsigned long long)b);
    } else {
        b -= wr->first;
        wr->slots[b % wr->nslots] = po;
        wr->slot_full[b % wr->nslots] = 1;
        wr->held_bytes += po.size;
        sc__write_ready(wr);
        if (wr->failed)
            st = wr->fail_code;
    }
    pthread_mutex_unlock(&wr->lock);
    return st;
}

/* The fraction of pages written; a cancel also wakes the bricks waiting
 * for room. */
static int sc__writer_progress(void *p, double fraction)
{
    sc__writer_job *job = p;
    sc__writer *wr = job->wr;
    if (fraction >= 1.0)
        return 1; /* the pool's last report: 1.0 comes once the file is renamed */
    pthread_mutex_lock(&wr->lock);
    double f = (double)wr->next_write / (double)wr->npages;
    pthread_mutex_unlock(&wr->lock);
    f = job->base + (1.0 - job->base) * f;
    if (job->progress(job->progress_user, f))
        return 1;
    pthread_mutex_lock(&wr->lock);
    wr->cancel = 1;
    pthread_cond_broadcast(&wr->cond);
    pthread_mutex_unlock(&wr->lock);
    return 0;
}

/* ---------------------------------------------------------------------
 * The file: header, index, base image; temporary name and rename.
 * --------------------------------------------------------------------- */

static void sc__header_encode(const sc__writer *wr, unsigned char *h, uint64_t index_off,
                              uint64_t base_off, uint64_t file_bytes, uint32_t baked_crc)
{
    const sc_volume *vol = wr->vol;
    const sc_camera_info *ci = &wr->cam->info;
    memset(h, 0, SC_STORE_HEADER_BYTES);
    memcpy(h + SH_MAGIC, SC_STORE_MAGIC, 8);
    sc__put_u32(h + SH_VERSION, SC_STORE_VERSION_PAGES);
    sc__put_u32(h + SH_BOM, SC_STORE_BOM);
    sc__put_u32(h + SH_HEADER_BYTES, SC_STORE_HEADER_BYTES);
    sc__put_u32(h + SH_FLAGS, base_off ? SC_STORE_FLAG_BASE : 0);
    for (int a = 0; a < 3; a++) {
        sc__put_u32(h + SH_DIMS + 4 * a, (uint32_t)vol->n[a]);
        sc__put_u32(h + SH_ORDERS + 4 * a, (uint32_t)vol->o[a]);
        sc__put_u32(h + SH_BRICK + 4 * a, (uint32_t)wr->grid.brick[a]);
        sc__put_u32(h + SH_EDIT_LO + 4 * a, (uint32_t)wr->grid.lo[a]);
        sc__put_u32(h + SH_EDIT_HI + 4 * a, (uint32_t)wr->grid.hi[a]);
        sc__put_u32(h + SH_PAGES + 4 * a, (uint32_t)wr->grid.pages[a]);
    }
    sc__put_u32(h + SH_DOMAIN, (uint32_t)vol->domain);
    sc__put_u32(h + SH_BITS, (uint32_t)wr->opts->bits);
    sc__put_u32(h + SH_BOUND, (uint32_t)wr->opts->bound);
    sc__put_u64(h + SH_SEED, wr->opts->seed);
    for (int r = 0; r < 3; r++) {
        for (int c = 0; c < 3; c++)
            sc__put_f64(h + SH_PLACEMENT + 8 * (4 * r + c), vol->A[3 * r + c]);
        sc__put_f64(h + SH_PLACEMENT + 8 * (4 * r + 3), vol->b[r]);
    }
    sc__put_u32(h + SH_PROJECTION, (uint32_t)ci->projection);
    sc__put_u32(h + SH_WIDTH, (uint32_t)ci->width);
    sc__put_u32(h + SH_HEIGHT, (uint32_t)ci->height);
    const double *cam[6] = {ci->dir, ci->right, ci->upv, ci->center, ci->eye, NULL};
    for (int v = 0; v < 5; v++)
        for (int a = 0; a < 3; a++)
            sc__put_f64(h + SH_CAMERA + 8 * (3 * v + a), cam[v][a]);
    sc__put_f64(h + SH_CAMERA + 8 * 15, ci->pixel_size);
    sc__put_f64(h + SH_CAMERA + 8 * 16, ci->half_diagonal);
    sc__put_f64(h + SH_CAMERA + 8 * 17, ci->fovy_deg);
    sc__put_u64(h + SH_PAGE_COUNT, wr->total);
    sc__put_u64(h + SH_INDEX_OFFSET, index_off);
    sc__put_u64(h + SH_BASE_OFFSET, base_off);
    sc__put_u64(h + SH_FILE_BYTES, file_bytes);
    sc__put_u64(h + SH_ENTRIES, wr->entries);
    sc__put_u64(h + SH_COEFFICIENTS, wr->coefficients);
    sc__put_f64(h + SH_PAPER_BOUND, wr->paper_bound);
    sc__put_f64(h + SH_MAX_WEIGHT, wr->maxw);
    sc__put_u32(h + SH_BAKED_CRC, baked_crc);
    for (int b = 0; b < SC_STORE_HIST_BINS; b++)
        sc__put_u64(h + SH_HIST + 8 * b, wr->hist[b]);
    sc__put_u64(h + SH_WEIGHT_BYTES, wr->weight_bytes);
    sc__put_u64(h + SH_INDEX_BYTES, wr->index_bytes);
    sc__put_u32(h + SH_CRC, sc__crc32c(0, h, SH_CRC));
}

/* Exact tau of the coefficients outside the editable box: a direct
 * render, reporting into progress (may be NULL) and cancelled by it. */
static sc_status sc__base_image(const sc__writer *wr, sc__progress_span *progress, double **out,
                                uint32_t *baked_crc)
{
    const sc_volume *vol = wr->vol;
    sc_context *ctx = vol->ctx;
    const int32_t *n = vol->n;
    size_t count = (size_t)n[0] * n[1] * n[2];
    double *co = sc__alloc(ctx, count * sizeof *co);
    if (!co)
        return SC_OUT_OF_MEMORY;
    memcpy(co, vol->coeffs, count * sizeof *co);
    const int32_t *lo = wr->grid.lo, *hi = wr->grid.hi;
    for (int32_t i = lo[0]; i < hi[0]; i++)
        for (int32_t j = lo[1]; j < hi[1]; j++)
            for (int32_t k = lo[2]; k < hi[2]; k++)
                co[((int64_t)i * n[1] + j) * n[2] + k] = 0;
    *baked_crc = sc__baked_crc(n, lo, hi, vol->coeffs);
    sc_volume_desc d;
    sc_volume_get_desc(vol, &d);
    d.coeffs = co;
    d.copy_coeffs = 0;
    sc_volume *v2 = NULL;
    sc_image *img = NULL;
    sc_status st = sc_volume_create(ctx, &d, &v2);
    if (st == SC_OK)
        st = sc_image_create(ctx, wr->cam->info.width, wr->cam->info.height, &img);
    if (st == SC_OK) {
        sc_render_opts ro;
        sc_render_opts_init(&ro);
        ro.threads = wr->opts->threads;
        if (progress) {
            ro.progress = sc__progress_span_report;
            ro.progress_user = progress;
        }
        st = sc_render(v2, wr->cam, &ro, img);
        if (st == SC_CANCELLED && sc_context_error(ctx, NULL) == SC_CANCELLED)
            st = sc__fail(ctx, SC_CANCELLED, "preprocess: cancelled by the progress callback "
                                             "(rendering the base image)");
    }
    double *base = NULL;
    if (st == SC_OK) {
        size_t np = (size_t)wr->cam->info.width * wr->cam->info.height;
        base = sc__alloc(ctx, np * sizeof *base);
        if (!base)
            st = SC_OUT_OF_MEMORY;
        else
            memcpy(base, img->tau, np * sizeof *base);
    }
    sc_image_destroy(img);
    sc_volume_destroy(v2);
    sc__free(ctx, co);
    *out = base;
    return st;
}

static sc_status sc__write_tail(sc__writer *wr, const double *base, uint32_t baked_crc)
{
    sc_context *ctx = wr->vol->ctx;
    uint64_t index_off = wr->next_offset;
    size_t ib = (size_t)wr->npages * SC_STORE_INDEX_ENTRY;
    unsigned char crc[4];
    sc__put_u32(crc, sc__crc32c(0, wr->index, ib));
    int rc = wr->io->write_at(wr->file, wr->index, ib, index_off);
    if (!rc)
        rc = wr->io->write_at(wr->file, crc, 4, index_off + ib);
    uint64_t end = index_off + ib + 4, base_off = 0;
    if (!rc && base) {
        base_off = end;
        size_t np = (size_t)wr->cam->info.width * wr->cam->info.height;
        unsigned char *bb = sc__alloc(ctx, np * 8);
        if (!bb)
            return SC_OUT_OF_MEMORY;
        for (size_t p = 0; p < np; p++)
            sc__put_f64(bb + 8 * p, base[p]);
        sc__put_u32(crc, sc__crc32c(0, bb, np * 8));
        rc = wr->io->write_at(wr->file, bb, np * 8, base_off);
        if (!rc)
            rc = wr->io->write_at(wr->file, crc, 4, base_off + np * 8);
        sc__free(ctx, bb);
        end = base_off + np * 8 + 4;
    }
    if (!rc) {
        unsigned char h[SC_STORE_HEADER_BYTES];
        sc__header_encode(wr, h, index_off, base_off, end, baked_crc);
        if (wr->part_n) { /* a part: its own magic, and which pages it holds */
            memcpy(h + SH_MAGIC, SC_PART_MAGIC, 8);
            sc__put_u32(h + SH_PART_INDEX, (uint32_t)wr->part_k);
            sc__put_u32(h + SH_PART_COUNT, (uint32_t)wr->part_n);
            sc__put_u64(h + SH_PART_FIRST, wr->first);
            sc__put_u64(h + SH_PART_PAGES, wr->npages);
            sc__put_u64(h + SH_PART_BYTES, index_off - SC_STORE_HEADER_BYTES);
            sc__put_u32(h + SH_CRC, sc__crc32c(0, h, SH_CRC));
        }
        rc = wr->io->write_at(wr->file, h, sizeof h, 0);
    }
    if (!rc)
        rc = wr->io->sync(wr->file);
    if (rc)
        return sc__fail(ctx, SC_IO, "preprocess: writing the store's index and header: %s",
                        strerror(rc));
    return SC_OK;
}

static sc_status sc__preprocess_check(const sc_volume *vol, const sc_camera *cam,
                                      const char *path, const sc_preprocess_opts *o,
                                      sc__grid *g)
{
    sc_context *ctx = vol->ctx;
    if (!cam || !path || !*path)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "preprocess: camera or path is missing");
    if (o->bits < 4 || o->bits > 16)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "preprocess: %d bits per weight is outside 4..16",
                        o->bits);
    if (o->bound != SC_BOUND_TIGHT && o->bound != SC_BOUND_PAPER)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "preprocess: unknown bound mode %d",
                        (int)o->bound);
    if (o->threads < 0)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "preprocess: thread count %d is negative",
                        o->threads);
    if (o->footprints != SC_FOOTPRINTS_AUTO && o->footprints != SC_FOOTPRINTS_PAGES &&
        o->footprints != SC_FOOTPRINTS_TABLE)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "preprocess: unknown footprints kind %d",
                        (int)o->footprints);
    if (o->table_nodes < 0 || o->table_nodes > 256)
        return sc__fail(ctx, SC_INVALID_ARGUMENT,
                        "preprocess: %d table nodes a pixel is outside 1..256 (0: the default)",
                        o->table_nodes);
    if (o->brick < 1 || o->brick > 64)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "preprocess: brick edge %d is outside 1..64",
                        o->brick);
    if (cam->info.width > 65535 * 64 || cam->info.height > 65535 * 64)
        return sc__fail(ctx, SC_RANGE, "preprocess: image %dx%d is too large for a store",
                        (int)cam->info.width, (int)cam->info.height);
    for (int a = 0; a < 3; a++) {
        g->lo[a] = 0;
        g->hi[a] = vol->n[a];
        if (o->has_editable) {
            if (o->editable_lo[a] < 0 || o->editable_hi[a] > vol->n[a] ||
                o->editable_lo[a] >= o->editable_hi[a])
                return sc__fail(ctx, SC_RANGE,
                                "preprocess: editable range %d:%d on axis %c is empty or outside "
                                "0:%d",
                                (int)o->editable_lo[a], (int)o->editable_hi[a], "ijk"[a],
                                (int)vol->n[a]);
            g->lo[a] = o->editable_lo[a];
            g->hi[a] = o->editable_hi[a];
        }
        g->brick[a] = o->brick;
        g->pages[a] = (g->hi[a] - g->lo[a] + o->brick - 1) / o->brick;
    }
    if (o->has_editable) {
        sc_status st = sc_volume_check_coeffs(vol);
        if (st != SC_OK)
            return st;
    }
    return SC_OK;
}

uint64_t sc__store_page_limit = UINT32_MAX;

sc_status sc__create_temp(sc_context *ctx, const sc_io *io, const char *path, char *tmp,
                          size_t cap, void **file)
{
    if (io == sc_io_posix())
        sc__sweep_temps(path); /* a killed writer's temporaries of path */
    int rc = EEXIST;
    for (unsigned attempt = 0; attempt < 100 && rc == EEXIST; attempt++) {
        sc__temp_name(path, attempt, tmp, cap);
        rc = io->open(io->user, tmp, SC_IO_CREATE, file);
    }
    if (rc)
        return sc__fail(ctx, SC_IO, "preprocess: cannot create '%s': %s", tmp, strerror(rc));
    return SC_OK;
}

/* A table store: the header, the view's footprint table, an empty page
 * index; written beside path and renamed over it. */
static sc_status sc__preprocess_table(sc__writer *wr, const char *path)
{
    const sc_preprocess_opts *opts = wr->opts;
    sc_context *ctx = wr->vol->ctx;
    if (opts->progress && !opts->progress(opts->progress_user, 0.0))
        return sc__fail(ctx, SC_CANCELLED, "preprocess: cancelled by the progress callback");
    sc__fptable *t = NULL;
    sc_status st = sc__fptable_make(ctx, wr->vol, wr->cam,
                                    opts->table_nodes, 4,
                                    opts->threads, &t);
    if (st != SC_OK)
        return st;
    uint64_t tb = 0;
    unsigned char *tbuf = sc__fptable_encode(ctx, t, &tb);
    size_t plen = strlen(path);
    char *tmp = sc__alloc(ctx, plen + 40);
    if (!tbuf || !tmp) {
        st = SC_OUT_OF_MEMORY;
        goto out;
    }
    if (opts->progress && !opts->progress(opts->progress_user, 0.9)) {
        st = sc__fail(ctx, SC_CANCELLED, "preprocess: cancelled by the progress callback");
        goto out;
    }
    if ((st = sc__create_temp(ctx, wr->io, path, tmp, plen + 40, &wr->file)) != SC_OK)
        goto out;
    wr->maxw = t->fmax;
    uint64_t index_off = SC_STORE_HEADER_BYTES + tb;
    unsigned char h[SC_STORE_HEADER_BYTES], crc[4];
    sc__header_encode(wr, h, index_off, 0, index_off + 4, 0);
    sc__put_u32(h + SH_VERSION, SC_STORE_VERSION_TABLE);
    sc__put_u32(h + SH_FLAGS, SC_STORE_FLAG_TABLE);
    sc__put_u64(h + SH_TABLE_OFFSET, SC_STORE_HEADER_BYTES);
    sc__put_u64(h + SH_TABLE_BYTES, tb);
    sc__put_u32(h + SH_CRC, sc__crc32c(0, h, SH_CRC));
    sc__put_u32(crc, sc__crc32c(0, NULL, 0)); /* the empty page index */
    int rc = wr->io->write_at(wr->file, tbuf, (size_t)tb, SC_STORE_HEADER_BYTES);
    if (!rc)
        rc = wr->io->write_at(wr->file, crc, 4, index_off);
    if (!rc)
        rc = wr->io->write_at(wr->file, h, sizeof h, 0);
    if (!rc)
        rc = wr->io->sync(wr->file);
    int crc_close = wr->io->close(wr->file);
    rc = rc ? rc : crc_close;
    if (rc)
        st = sc__fail(ctx, SC_IO, "preprocess: writing '%s': %s", tmp, strerror(rc));
    else if ((rc = wr->io->rename(wr->io->user, tmp, path)) != 0)
        st = sc__fail(ctx, SC_IO, "preprocess: renaming '%s' to '%s': %s", tmp, path,
                      strerror(rc));
    if (st != SC_OK)
        wr->io->remove(wr->io->user, tmp);
    if (st == SC_OK && opts->progress)
        opts->progress(opts->progress_user, 1.0);
out:
    sc__free(ctx, tmp);
    sc__free(ctx, tbuf);
    sc__fptable_destroy(t);
    return st;
}

/* A page's work, estimated from geometry: its coefficients times the
 * pixels that can see its middle coefficient's support (clipped to D),
 * plus one for the page itself. */
static double sc__page_estimate(const sc_volume *vol, const sc_camera *cam, const sc__grid *g,
                                uint64_t page)
{
    int32_t c0[3], c1[3], px[2], py[2];
    sc__grid_page_box(g, page, c0, c1);
    double lo[3], hi[3], ncoef = 1;
    for (int a = 0; a < 3; a++) {
        int32_t m = (c0[a] + c1[a] - 1) / 2;
        double dlo = vol->domain == SC_DOMAIN_VALID ? vol->o[a] - 1 : 0;
        double dhi = vol->domain == SC_DOMAIN_VALID ? vol->n[a] : vol->n[a] + vol->o[a] - 1;
        lo[a] = m > dlo ? m : dlo;
        hi[a] = m + vol->o[a] < dhi ? m + vol->o[a] : dhi;
        if (!(hi[a] > lo[a]))
            return 1;
        ncoef *= c1[a] - c0[a];
    }
    if (!sc__box_pixels(vol, cam, lo, hi, px, py))
        return 1;
    return 1 + ncoef * (double)(px[1] - px[0] + 1) * (double)(py[1] - py[0] + 1);
}

/* Shard k of n: the pages whose estimated work, summed in page order
 * before them, is in [(k - 1) / n, k / n) of the whole. */
static sc_status sc__shard_range(const sc_volume *vol, const sc_camera *cam, const sc__grid *g,
                                 uint64_t npages, int k, int n, uint64_t *first, uint64_t *count)
{
    double *cum = sc__alloc(vol->ctx, (size_t)(npages + 1) * sizeof *cum);
    if (!cum)
        return SC_OUT_OF_MEMORY;
    cum[0] = 0;
    for (uint64_t p = 0; p < npages; p++)
        cum[p + 1] = cum[p] + sc__page_estimate(vol, cam, g, p);
    uint64_t at[2];
    for (int e = 0; e < 2; e++) {
        int kk = k - 1 + e;
        if (kk == 0 || kk == n) {
            at[e] = kk == 0 ? 0 : npages;
            continue;
        }
        double goal = cum[npages] * kk / n;
        uint64_t lo = 0, hi = npages; /* the first p with cum[p] >= goal */
        while (lo < hi) {
            uint64_t mid = lo + (hi - lo) / 2;
            if (cum[mid] >= goal)
                hi = mid;
            else
                lo = mid + 1;
        }
        at[e] = lo;
    }
    sc__free(vol->ctx, cum);
    *first = at[0];
    *count = at[1] - at[0];
    return SC_OK;
}

static sc_status sc__shard_check(sc_context *ctx, int k, int n)
{
    if (n < 0 || n > 65536 || (n > 0 && (k < 1 || k > n)) || (n == 0 && k != 0))
        return sc__fail(ctx, SC_INVALID_ARGUMENT,
                        "preprocess: shard %d of %d: K/N with 1 <= K <= N <= 65536", k, n);
    return SC_OK;
}

sc_status sc_preprocess_shard_pages(const sc_volume *vol, const sc_camera *cam,
                                    const sc_preprocess_opts *opts, int shard_index,
                                    int shard_count, uint64_t *first, uint64_t *count)
{
    if (!vol || !first || !count)
        return sc__fail(vol ? vol->ctx : NULL, SC_INVALID_ARGUMENT,
                        "preprocess shard pages: volume or output is NULL");
    sc_context *ctx = vol->ctx;
    sc_preprocess_opts o;
    sc_preprocess_opts_init(&o);
    sc_status st = sc__opts_take(ctx, "preprocess options", opts, &o, sizeof o);
    if (st != SC_OK)
        return st;
    if ((st = sc__shard_check(ctx, shard_index, shard_count)) != SC_OK)
        return st;
    if (shard_count < 1)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "preprocess shard pages: no shard given");
    sc__grid g;
    if ((st = sc__preprocess_check(vol, cam, "shard", &o, &g)) != SC_OK)
        return st;
    uint64_t np = (uint64_t)g.pages[0] * g.pages[1] * g.pages[2];
    return sc__shard_range(vol, cam, &g, np, shard_index, shard_count, first, count);
}

sc_status sc_preprocess(const sc_volume *vol, const sc_camera *cam, const char *path,
                        const sc_preprocess_opts *opts)
{
    if (!vol)
        return SC_INVALID_ARGUMENT;
    sc_context *ctx = vol->ctx;
    sc_preprocess_opts defaults;
    sc_preprocess_opts_init(&defaults);
    sc_status opts_st = sc__opts_take(ctx, "preprocess options", opts, &defaults, sizeof defaults);
    if (opts_st != SC_OK)
        return opts_st;
    opts = &defaults;
    if ((opts_st = sc__io_check(ctx, opts->io, "preprocess")) != SC_OK)
        return opts_st;
    sc__writer wr;
    memset(&wr, 0, sizeof wr);
    sc_status st = sc__preprocess_check(vol, cam, path, opts, &wr.grid);
    if (st != SC_OK)
        return st;
    wr.vol = vol;
    wr.cam = cam;
    wr.opts = opts;
    wr.io = opts->io ? opts->io : sc_io_posix();
    const int ortho = sc__fptable_applies(cam);
    if ((st = sc__shard_check(ctx, opts->shard_index, opts->shard_count)) != SC_OK)
        return st;
    if (opts->shard_count && (opts->footprints == SC_FOOTPRINTS_TABLE ||
                              (opts->footprints == SC_FOOTPRINTS_AUTO && ortho)))
        return sc__fail(ctx, SC_INVALID_ARGUMENT,
                        "preprocess: a table store is one footprint table, with no pages to "
                        "shard; shards need page footprints (--footprints pages)");
    if (opts->shard_count && opts->page_base > SC_STORE_HEADER_BYTES)
        return sc__fail(ctx, SC_INVALID_ARGUMENT,
                        "preprocess: a part's pages start right after its header (no page_base)");
    if (opts->footprints == SC_FOOTPRINTS_TABLE && !ortho)
        return sc__fail(ctx, SC_INVALID_ARGUMENT,
                        "preprocess: a footprint table needs an orthographic view (all rays "
                        "parallel); a perspective view keeps pages");
    if (opts->footprints == SC_FOOTPRINTS_TABLE ||
        (opts->footprints == SC_FOOTPRINTS_AUTO && ortho)) {
        wr.paper_bound = sc__paper_bound(vol);
        for (int a = 0; a < 3; a++)
            wr.grid.pages[a] = 0;
        return sc__preprocess_table(&wr, path);
    }
    wr.total = wr.npages = (uint64_t)wr.grid.pages[0] * wr.grid.pages[1] * wr.grid.pages[2];
    if (opts->shard_count) {
        wr.part_k = opts->shard_index;
        wr.part_n = opts->shard_count;
        if ((st = sc__shard_range(vol, cam, &wr.grid, wr.total, wr.part_k, wr.part_n, &wr.first,
                                  &wr.npages)) != SC_OK)
            return st;
    }
    wr.paper_bound = sc__paper_bound(vol);
    wr.next_offset = opts->page_base > SC_STORE_HEADER_BYTES ? opts->page_base
                                                             : SC_STORE_HEADER_BYTES;
    int nthreads = sc__parallel_workers(opts->threads, (size_t)(wr.npages ? wr.npages : 1));
    wr.nslots = 2 * (uint64_t)nthreads;

    /* The base image is a direct render: about a tenth of the pages' work
     * (docs/performance.md), so it reports into the first tenth. */
    double *base = NULL;
    uint32_t baked_crc = 0;
    /* A part: only the first carries the base image; every part records
     * the coefficients it was baked from, so that parts of other values
     * do not merge. */
    int with_base = opts->has_editable && wr.part_k <= 1;
    double base_share = with_base ? 0.1 : 0.0;
    sc__progress_span base_span = {opts->progress, opts->progress_user, 0.0, base_share};
    if (with_base &&
        (st = sc__base_image(&wr, opts->progress ? &base_span : NULL, &base, &baked_crc)) !=
            SC_OK)
        return st;
    if (opts->has_editable && !with_base)
        baked_crc = sc__baked_crc(vol->n, wr.grid.lo, wr.grid.hi, vol->coeffs);

    /* A temporary name beside the target, so that rename is atomic. */
    size_t plen = strlen(path);
    char *tmp = sc__alloc(ctx, plen + 40);
    wr.index = sc__calloc(ctx, wr.npages ? wr.npages : 1, SC_STORE_INDEX_ENTRY);
    wr.slots = sc__calloc(ctx, wr.nslots, sizeof *wr.slots);
    wr.slot_full = sc__calloc(ctx, wr.nslots, sizeof *wr.slot_full);
    sc__builder *bds = sc__calloc(ctx, (size_t)nthreads, sizeof *bds);
    if (!tmp || !wr.index || !wr.slots || !wr.slot_full || !bds) {
        st = SC_OUT_OF_MEMORY;
        goto out_free;
    }
    int rc = 0;
    if ((st = sc__create_temp(ctx, wr.io, path, tmp, plen + 40, &wr.file)) != SC_OK)
        goto out_free;
    uint32_t cap = (uint32_t)(opts->brick * opts->brick * opts->brick);
    int nb = 0;
    for (; nb < nthreads; nb++)
        if (!sc__builder_init(&bds[nb], ctx, cap))
            break;
    int locks = 0; /* 1: the mutex, 2: and the condition */
    if (nb == nthreads && pthread_mutex_init(&wr.lock, NULL) == 0 && ++locks &&
        pthread_cond_init(&wr.cond, NULL) == 0)
        locks++;
    if (locks < 2) {
        int had_memory = nb == nthreads;
        if (locks == 1)
            pthread_mutex_destroy(&wr.lock);
        for (int t = 0; t < nb; t++)
            sc__builder_free(&bds[t]);
        wr.io->close(wr.file);
        wr.io->remove(wr.io->user, tmp);
        st = had_memory ? sc__fail(ctx, SC_OUT_OF_MEMORY, "preprocess: cannot create a lock")
                        : SC_OUT_OF_MEMORY;
        goto out_free;
    }
    /* The pool's caller reports progress: the fraction written. */
    sc__writer_job job = {&wr, bds, opts->progress, opts->progress_user, base_share};
    sc__parallel par = {(size_t)wr.npages, nthreads, sc__writer_task, &job,
                        opts->progress ? sc__writer_progress : NULL, &job, "preprocess"};
    sc_status pool_st = sc__parallel_for(ctx, &par);
    if (pool_st == SC_CANCELLED)
        sc_context_error(ctx, NULL); /* reported below, as before */
    if (wr.failed)
        st = sc__fail(ctx, wr.fail_code, "%s", wr.fail_msg);
    else if (wr.cancel || pool_st == SC_CANCELLED)
        st = sc__fail(ctx, SC_CANCELLED, "preprocess: cancelled by the progress callback");
    else if (pool_st != SC_OK)
        st = pool_st;
    else if (wr.next_write != wr.npages)
        st = sc__fail(ctx, SC_IO, "preprocess: %llu of %llu pages written",
                      (unsigned long long)wr.next_write, (unsigned long long)wr.npages);
    else
        st = sc__write_tail(&wr, base, baked_crc);
    for (uint64_t s = 0; s < wr.nslots; s++)
        sc__free(ctx, wr.slots[s].buf);
    for (int t = 0; t < nthreads; t++)
        sc__builder_free(&bds[t]);
    pthread_cond_destroy(&wr.cond);
    pthread_mutex_destroy(&wr.lock);
    rc = wr.io->close(wr.file);
    if (st == SC_OK && rc)
        st = sc__fail(ctx, SC_IO, "preprocess: closing '%s': %s", tmp, strerror(rc));
    if (st == SC_OK && (rc = wr.io->rename(wr.io->user, tmp, path)) != 0)
        st = sc__fail(ctx, SC_IO, "preprocess: renaming '%s' to '%s': %s", tmp, path,
                      strerror(rc));
    if (st != SC_OK)
        wr.io->remove(wr.io->user, tmp);
    if (st == SC_OK && opts->progress)
        opts->progress(opts->progress_user, 1.0);
out_free:
    sc__free(ctx, bds);
    sc__free(ctx, wr.slot_full);
    sc__free(ctx, wr.slots);
    sc__free(ctx, wr.index);
    sc__free(ctx, tmp);
    sc__free(ctx, base);
    return st;
}
