/* sc_store_internal.h -- the store object, its page grid and page cache,
 * shared by the writer, the reader and the renderer.  Not public. */
#ifndef SC_STORE_INTERNAL_H
#define SC_STORE_INTERNAL_H

#include "sc_internal.h"
#include "sc_store_format.h"
#include "splinecast_store.h"

/* The page grid: bricks of `brick` coefficients per axis tiling the
 * editable box [lo, hi), in C order of (pi, pj, pk). */
typedef struct sc__grid {
    int32_t lo[3], hi[3], brick[3], pages[3];
} sc__grid;

static inline void sc__grid_page_box(const sc__grid *g, uint64_t page, int32_t c0[3],
                                     int32_t c1[3])
{
    int64_t pk = (int64_t)(page % (uint64_t)g->pages[2]);
    int64_t pj = (int64_t)(page / (uint64_t)g->pages[2] % (uint64_t)g->pages[1]);
    int64_t pi = (int64_t)(page / ((uint64_t)g->pages[2] * (uint64_t)g->pages[1]));
    int64_t p[3] = {pi, pj, pk};
    for (int a = 0; a < 3; a++) {
        c0[a] = (int32_t)(g->lo[a] + p[a] * g->brick[a]);
        c1[a] = c0[a] + g->brick[a] < g->hi[a] ? c0[a] + g->brick[a] : g->hi[a];
    }
}

/* Page and local index of coefficient (i, j, k); 0 if it has no record. */
static inline int sc__grid_locate(const sc__grid *g, const int32_t ijk[3], uint64_t *page,
                                  uint32_t *local)
{
    int32_t p[3], l[3], bn[3]; /* 32-bit division: this runs once an edit */
    for (int a = 0; a < 3; a++) {
        if (ijk[a] < g->lo[a] || ijk[a] >= g->hi[a])
            return 0;
        int32_t r = ijk[a] - g->lo[a];
        p[a] = r / g->brick[a];
        l[a] = r - p[a] * g->brick[a];
        int32_t c0 = g->lo[a] + p[a] * g->brick[a];
        bn[a] = c0 + g->brick[a] < g->hi[a] ? g->brick[a] : g->hi[a] - c0;
    }
    *page = ((uint64_t)p[0] * (uint64_t)g->pages[1] + (uint64_t)p[1]) * (uint64_t)g->pages[2] +
            (uint64_t)p[2];
    *local = (uint32_t)((l[0] * bn[1] + l[1]) * bn[2] + l[2]);
    return 1;
}

#include "sc_page_cache.h"

struct sc_store {
    sc_context *ctx;
    char name[96];       /* the path (its tail if long), for messages */
    const sc_io *io;
    void *file;
    sc_store_info info;
    sc__grid grid;
    int wide;            /* 2 bytes per weight (bits > 8) */
    unsigned char *index; /* page_count * SC_STORE_INDEX_ENTRY bytes */
    double *base;        /* base tau, or NULL */
    uint32_t baked_crc;
    sc__cache *cache;
    /* a table store's footprint table (NULL: a page store), and its
     * view's geometry, in which boundary footprints are integrated */
    struct sc__fptable *table;
    sc_volume *geom;
    sc_camera *geom_cam;
    /* which rays meet D: geometry only, so computed by the first full
     * render and kept (one byte a pixel) */
    pthread_mutex_t alpha_lock;
    unsigned char *alpha;
    /* a manifest's parts, read as the merged store (io and file are
     * theirs), or NULL */
    struct sc__parts *parts;
};

/* Index entry fields of page p. */
static inline uint64_t sc__index_offset(const sc_store *s, uint64_t p)
{
    return sc__get_u64(s->index + p * SC_STORE_INDEX_ENTRY);
}
static inline uint32_t sc__index_size(const sc_store *s, uint64_t p)
{
    return sc__get_u32(s->index + p * SC_STORE_INDEX_ENTRY + 8);
}
static inline uint32_t sc__index_crc(const sc_store *s, uint64_t p)
{
    return sc__get_u32(s->index + p * SC_STORE_INDEX_ENTRY + 12);
}

/* The largest page the writer emits, in bytes: UINT32_MAX, as the
 * format's page sizes and record offsets are 32-bit.  The tests lower it
 * to reach the refusal without writing 4 GiB pages. */
extern uint64_t sc__store_page_limit;

/* Create a new file beside path, named path.tmp-<random> into tmp (cap
 * bytes, at least strlen(path) + 40), to be renamed over path once
 * complete. */
sc_status sc__create_temp(sc_context *ctx, const sc_io *io, const char *path, char *tmp,
                          size_t cap, void **file);

/* Symmetric views (sc_symmetry.c): whether map mirrors the image
 * columns; Q[c] = P[g(c)] (allocated from the store's context); g^-1(c)
 * on indices of a mesh of dims n. */
int sc__map_mirrors(const sc_view_map *m);
double *sc__map_gather(const sc_store *s, const sc_view_map *m, const double *P);
void sc__map_coef_inverse(const sc_view_map *m, const int32_t n[3], const int32_t c[3],
                          int32_t out[3]);

/* CRC32C of the coefficients outside the editable box, as LE doubles in C
 * order: what the base image was baked from. */
uint32_t sc__baked_crc(const int32_t dims[3], const int32_t lo[3], const int32_t hi[3],
                       const double *coeffs);

/* The store's side of its page cache (sc_store_read.c): the source the
 * cache loads from; the bytes the cache accounts for page p, and the
 * largest over every page (a budget below it fails an edit on that
 * page); the budget when the caller gives none: the smaller of what the
 * whole store takes in the cache (it then stays resident after first
 * use) and cap, but at least its largest page. */
size_t sc__cache_page_bytes(const sc_store *s, uint64_t page);
size_t sc__cache_largest_page(const sc_store *s);
size_t sc__cache_default_budget(const sc_store *s, uint64_t cap);
/* A quarter of the machine's physical memory (64 MiB where it does not
 * say): the default cap. */
uint64_t sc__phys_quarter(void);
/* sc_store_open, with cap in place of sc__phys_quarter() when the options
 * give no budget (a scene store shares the quarter among its patches). */
sc_status sc__store_open_capped(sc_context *ctx, const char *path,
                                const sc_store_open_opts *opts, uint64_t cap, sc_store **out);

/* Read page p from the file into *buf (grown if *cap is too small; the
 * caller frees it with the store's allocator), check its checksum and
 * every offset in it; fills *pg (pg->data points into *buf).  Errors are
 * recorded in report. */
sc_status sc__page_load(sc_store *s, sc_context *report, uint64_t p, unsigned char **buf,
                        size_t *cap, sc__page *pg);

/* One encoded page, before it is written. */
typedef struct sc__page_out {
    unsigned char *buf;
    size_t size;
    uint64_t entries, coefficients, weight_bytes, index_bytes;
    double delta, maxw;
    uint64_t hist[SC_STORE_HIST_BINS];
} sc__page_out;

/* Quantize and encode bd's lists (the brick at c0, bn coefficients a
 * side) as page `id`; paper_bound > 0: delta from it, else from the
 * largest weight.  A kernel (sc_encode.c): this dispatches. */
struct sc__builder;
sc_status sc__encode_page(const struct sc__builder *bd, const sc_volume *vol, int32_t W,
                          const sc_preprocess_opts *opts, double paper_bound, uint64_t id,
                          const int32_t c0[3], const int32_t bn[3], sc__page_out *out);
typedef struct sc__encode_kernels {
    sc_status (*encode_page)(const struct sc__builder *bd, const sc_volume *vol, int32_t W,
                             const sc_preprocess_opts *opts, double paper_bound, uint64_t id,
                             const int32_t c0[3], const int32_t bn[3], sc__page_out *out);
} sc__encode_kernels;

/* sc_store_render and sc_store_render_view with a progress callback
 * (fraction of the page groups summed; 0 cancels: SC_CANCELLED). */
sc_status sc__store_render_progress(sc_store *s, const double *coeffs, int threads,
                                    sc_progress_fn progress, void *progress_user,
                                    sc_image *img);
sc_status sc__store_render_view_progress(sc_store *s, const sc_view_map *m,
                                         const double *coeffs, int threads,
                                         sc_progress_fn progress, void *progress_user,
                                         sc_image *img);

/* The table section at [off, off + n) of s's file, checked against
 * geom (the table of the store's view, without nodes), into geom
 * (sc_store_table.c). */
struct sc__fptable;
sc_status sc__fptable_load(sc_store *s, const char *path, uint64_t off, uint64_t n,
                           struct sc__fptable *geom);

/* sc_store_footprint of a table store, for coefficient c of its region. */
sc_status sc__table_footprint(sc_store *s, const int32_t c[3], sc_store_entry *out, size_t cap,
                              size_t *count);

/* SC_OK unless io (NULL: the POSIX one) has a version this library does
 * not know; the message names what. */
sc_status sc__io_check(sc_context *ctx, const sc_io *io, const char *what);

/* tau += P_c * weight over the entries of page pg (coeffs: the whole
 * mesh).  A kernel (sc_accumulate.c): this dispatches to the copy for the
 * process's instruction set. */
void sc__page_accumulate(const sc_store *s, const sc__page *pg, const double *coeffs,
                         double *tau);
typedef struct sc__accumulate_kernels {
    void (*page_accumulate)(const sc_store *s, const sc__page *pg, const double *coeffs,
                            double *tau);
} sc__accumulate_kernels;

/* Decoding one coefficient record, row by row; weights are bytes or LE
 * u16 (wide).  The page was checked when loaded, so this does not check
 * again. */

typedef struct sc__row {
    int32_t row, col0, len;
    const unsigned char *w;
} sc__row;
/* Iterate: *p starts at the record; fills r and returns 1 per row. */
typedef struct sc__rec_iter {
    const unsigned char *p, *end, *w;
    uint64_t rows_left;
    int64_t row, col;
    int wide;
} sc__rec_iter;
static inline void sc__rec_begin(sc__rec_iter *it, const sc__page *pg, uint32_t c, int wide)
{
    const unsigned char *p = pg->data + pg->rec[c], *end = pg->data + pg->rec[c + 1];
    uint64_t r0 = 0, nrows = 0, nent = 0;
    it->rows_left = 0;
    it->wide = wide;
    it->p = it->end = it->w = p;
    it->row = it->col = 0;
    if (p == end)
        return;
    /* r0, rows, entries; the entries' weights; then 2 varints a row. */
    sc__get_varint(&p, end, &r0);
    sc__get_varint(&p, end, &nrows);
    sc__get_varint(&p, end, &nent);
    it->row = (int64_t)r0 - 1;
    it->col = 0;
    it->rows_left = nrows;
    it->w = p;
    it->p = p + (nent << wide);
    it->end = end;
}
static inline int sc__rec_next(sc__rec_iter *it, sc__row *row)
{
    if (!it->rows_left)
        return 0;
    uint64_t dc = 0, len = 0;
    sc__get_varint(&it->p, it->end, &dc);
    sc__get_varint(&it->p, it->end, &len);
    it->rows_left--;
    it->row++;
    it->col += sc__unzigzag(dc);
    row->row = (int32_t)it->row;
    row->col0 = (int32_t)it->col;
    row->len = (int32_t)len;
    row->w = it->w;
    it->w += len << it->wide;
    return 1;
}
/* t[x] += f * qv[x] over a run.  restrict: the weights are bytes, which
 * may alias anything, and would otherwise keep the compiler from
 * vectorising. */
static inline void sc__add_run(double *restrict t, const unsigned char *restrict w, int32_t len,
                               double f, int wide)
{
    if (wide)
        for (int32_t x = 0; x < len; x++)
            t[x] += f * (double)((uint32_t)w[2 * x] | (uint32_t)w[2 * x + 1] << 8);
    else
        for (int32_t x = 0; x < len; x++)
            t[x] += f * (double)w[x];
}

static inline uint32_t sc__qv_at(const unsigned char *w, int32_t t, int wide)
{
    return wide ? (uint32_t)w[2 * t] | (uint32_t)w[2 * t + 1] << 8 : w[t];
}

#endif
