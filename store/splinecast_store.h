/*
 * splinecast_store.h -- the paged on-disk weight store.
 *
 * For one view (a volume's mesh, orders, domain and placement, and a
 * camera), preprocessing stores every coefficient's footprint: the pixels
 * whose ray it weighs on, and the weight, quantized to b bits with error
 * dispersion (docs/store-format.md, Quantization).  The store is then read under a fixed RAM
 * budget through a page cache; a page holds one brick of coefficients, so
 * that a brush touches few pages.  docs/store-format.md is the byte layout.
 *
 * Sections:
 *   1. The I/O interface (positioned reads and writes; replaceable, e.g.
 *      to inject faults in tests)
 *   2. Preprocessing: building a store
 *   3. Opening a store, what it describes, its cache
 *   4. Reading footprints and rendering from a store
 *   5. Symmetric views: one store serving the views a symmetry of the
 *      cube maps its view to (docs/sessions.md, the symmetry rule)
 *
 * Errors are reported as in splinecast.h: an sc_status, and a message in
 * the context.  No function leaves a partly written store behind: a store
 * is written to a temporary file beside the target and renamed into place
 * only once complete and synced.
 */
#ifndef SPLINECAST_STORE_H
#define SPLINECAST_STORE_H

#include "splinecast.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ======================================================================
 * 1. The I/O interface
 * ====================================================================== */

/* Every store read and write goes through these methods (in the spirit of
 * SQLite's VFS).  Each returns 0 on success, or a positive errno-style
 * code; read_at must fill all n bytes or fail (a short read past the end
 * of the file is an error, EIO or similar).  read_at and write_at on one
 * open file may be called from several threads at once. */
enum { SC_IO_READ = 0, SC_IO_CREATE = 1 /* new file, fails if it exists */ };
#define SC_IO_VERSION 1 /* the sc_io layout of this header */
typedef struct sc_io {
    int version; /* SC_IO_VERSION; a later header may append members and
                    raise it, and the library reads only what version has */
    void *user;
    int (*open)(void *user, const char *path, int mode, void **file);
    int (*read_at)(void *file, void *buf, size_t n, uint64_t offset);
    int (*write_at)(void *file, const void *buf, size_t n, uint64_t offset);
    int (*size)(void *file, uint64_t *size);
    int (*sync)(void *file);
    int (*close)(void *file);
    int (*rename)(void *user, const char *from, const char *to);
    int (*remove)(void *user, const char *path);
} sc_io;

/* pread/pwrite on POSIX file descriptors; a static object. */
SC_API const sc_io *sc_io_posix(void);

/* ======================================================================
 * 2. Preprocessing
 * ====================================================================== */

typedef enum sc_bound_mode {
    SC_BOUND_TIGHT = 0, /* delta from the largest weight met in each page */
    SC_BOUND_PAPER = 1  /* delta from the a-priori supremum (paper 2.3) */
} sc_bound_mode;

/* How a store keeps its footprints (docs/store-format.md). */
typedef enum sc_footprints {
    SC_FOOTPRINTS_AUTO = 0,  /* a table for orthographic views, pages otherwise */
    SC_FOOTPRINTS_PAGES = 1, /* every coefficient's footprint, quantized, in pages */
    SC_FOOTPRINTS_TABLE = 2  /* the view's footprint table: orthographic views only */
} sc_footprints;

typedef struct sc_preprocess_opts {
    size_t size; /* set by sc_preprocess_opts_init (see SC_INLINE in splinecast.h) */
    int bits;            /* 4..16 bits per weight (default 8) */
    sc_bound_mode bound; /* default SC_BOUND_TIGHT */
    uint64_t seed;       /* dither seed (default 1) */
    int threads;         /* 0: one per online CPU; the file never depends
                            on it */
    int brick;           /* coefficients per page edge (default 8) */
    /* Editable region, half-open coefficient index ranges [lo, hi) per
     * axis.  Only these coefficients get footprints; the others' exact
     * contribution, with the volume's current coefficients, is baked into
     * a base tau image in the store.  has_editable = 0: all of them. */
    int has_editable;
    int32_t editable_lo[3], editable_hi[3];
    size_t mem_budget;   /* bytes of finished pages held for in-order
                            writing (default 64 MiB) */
    const sc_io *io;     /* NULL: sc_io_posix() */
    uint64_t page_base;  /* first page at this file offset (0: right after
                            the header); larger values leave a sparse
                            hole, to exercise offsets past 4 GiB */
    /* Fraction done (with an editable region, its base image is the first
     * tenth, the pages the rest); returning 0 cancels, and no file is
     * left behind.  May be NULL. */
    sc_progress_fn progress;
    void *progress_user;
    /* A table store holds one footprint for every interior coefficient
     * of an orthographic view, sampled exactly `table_nodes` times a
     * pixel (0: as many as put 960 nodes across a footprint) and
     * interpolated (docs/math.md, Footprint tables); the
     * boundary shell's footprints are integrated exactly when edited, and
     * a full render is a direct render.  bits, bound, seed, brick and
     * mem_budget then do not apply. */
    sc_footprints footprints;
    int table_nodes;
    /* Shards (docs/store-format.md, Parts): shard_count N > 0 writes, in
     * place of a store, part shard_index K (1..N): a contiguous range of
     * the pages, balanced over the N parts by their estimated entries
     * (geometry only), with the view's header.  sc_store_merge joins the
     * N parts into the store byte for byte; a manifest of them opens as
     * that store.  Page stores only; with an editable region part 1
     * carries the base image.  0 (default): the whole store. */
    int shard_index, shard_count;
} sc_preprocess_opts;

/* The pages [*first, *first + *count) that shard K of N of (vol, cam)
 * with opts holds (as sc_preprocess with shard_index K, shard_count N). */
SC_API sc_status sc_preprocess_shard_pages(const sc_volume *vol, const sc_camera *cam,
                                           const sc_preprocess_opts *opts, int shard_index,
                                           int shard_count, uint64_t *first, uint64_t *count);

/* Defaults for the first `size` bytes of opts; opts->size = size. */
SC_API void sc_preprocess_opts_init_sized(sc_preprocess_opts *opts, size_t size);
SC_INLINE void sc_preprocess_opts_init(sc_preprocess_opts *opts)
{
    sc_preprocess_opts_init_sized(opts, sizeof *opts);
}

/* Build the store of (vol, cam) at path (replaced atomically if it
 * exists).  vol's coefficients are read only for the base image of an
 * editable region.  Memory use is bounded by the brick size and thread
 * count, not by the size of the store. */
SC_API sc_status sc_preprocess(const sc_volume *vol, const sc_camera *cam,
                               const char *path,
                               const sc_preprocess_opts *opts);

/* Merging parts (preprocess with shard_count N): the N part files into
 * one store at out, byte for byte the store sc_preprocess writes without
 * shards; or with manifest = 1 a manifest listing them (they stay where
 * they are; relative to out's directory where they lie under it), which
 * sc_store_open opens as that store.  Refused, naming the file and why: a
 * missing, duplicated, overlapping or foreign part (another view, mesh,
 * bit depth, seed, coefficients of the base image, shard count), a gap in
 * the page ranges, a corrupt or truncated part (every page's checksum is
 * checked while merging).  out is written under a temporary name and
 * renamed; it may not be one of the parts. */
typedef struct sc_store_merge_opts {
    size_t size;      /* set by sc_store_merge_opts_init */
    int manifest;     /* 1: write a manifest instead of the store */
    const sc_io *io;  /* NULL: sc_io_posix() */
} sc_store_merge_opts;

SC_API void sc_store_merge_opts_init_sized(sc_store_merge_opts *opts, size_t size);
SC_INLINE void sc_store_merge_opts_init(sc_store_merge_opts *opts)
{
    sc_store_merge_opts_init_sized(opts, sizeof *opts);
}
SC_API sc_status sc_store_merge(sc_context *ctx, const char *const *parts, int nparts,
                                const char *out, const sc_store_merge_opts *opts);

/* ======================================================================
 * 3. Opening a store
 * ====================================================================== */

typedef struct sc_store sc_store;

typedef struct sc_store_open_opts {
    size_t size; /* set by sc_store_open_opts_init (see SC_INLINE in splinecast.h) */
    size_t mem_budget; /* page cache bytes; the cache never holds more.
                          0 (default): the smaller of the store's size and
                          a quarter of physical memory.  A call pins the pages it reads
                          only while it runs: sessions sharing the store
                          need room for the pages their calls in progress
                          read, and a call that finds every resident page
                          pinned waits (up to 10 s) for one to be put
                          instead of failing */
    const sc_io *io;   /* NULL: sc_io_posix() */
} sc_store_open_opts;

/* Defaults for the first `size` bytes of opts; opts->size = size. */
SC_API void sc_store_open_opts_init_sized(sc_store_open_opts *opts, size_t size);
SC_INLINE void sc_store_open_opts_init(sc_store_open_opts *opts)
{
    sc_store_open_opts_init_sized(opts, sizeof *opts);
}

/* Open and check a store (or a manifest of its parts, as that store):
 * header and index checksums, version, sizes.
 * A foreign, truncated, corrupted or future-version file gets
 * SC_FORMAT with a message saying which; pages are checked as they are
 * read.  The store keeps using ctx for its errors. */
SC_API sc_status sc_store_open(sc_context *ctx, const char *path,
                               const sc_store_open_opts *opts,
                               sc_store **out);
SC_API void sc_store_close(sc_store *store);

#define SC_STORE_HIST_BINS 32
typedef struct sc_store_info {
    uint32_t version;
    int32_t dims[3], orders[3];
    sc_domain domain;
    double placement[12];
    sc_camera_info camera;
    int bits;
    sc_bound_mode bound;
    uint64_t seed;
    int32_t brick[3];
    int32_t editable_lo[3], editable_hi[3]; /* the whole mesh if none */
    int has_base;          /* a base tau image is stored */
    int32_t pages[3];      /* page grid */
    uint64_t page_count;
    uint64_t entries;      /* stored (coefficient, pixel) weights */
    uint64_t coefficients; /* coefficients with a record */
    uint64_t file_bytes;
    uint64_t weight_bytes; /* bytes of quantized weights */
    uint64_t index_bytes;  /* bytes of pixel indices (runs) and record
                              offsets */
    double paper_bound;    /* the a-priori bound C of docs/store-format.md, Quantization */
    double max_weight;     /* the largest exact weight met */
    /* footprint sizes: hist[0] counts empty footprints, hist[b] those of
     * 2^(b-1) .. 2^b - 1 pixels */
    uint64_t hist[SC_STORE_HIST_BINS];
} sc_store_info;

SC_API void sc_store_get_info(const sc_store *store, sc_store_info *info);

/* A footprint table: its kind (none for a page store; grid: nodes sampled
 * `nodes` times a pixel, interpolated with `taps` points a side; axis:
 * rays along one parametric axis, closed form and exact), the largest
 * weight it gives, its interpolation error measured against exact
 * weights (the largest and RMS at node-cell centres; every weight is
 * within twice max_error), the extent of one footprint in pixels, its
 * bytes, and how many coefficients it serves (interior) or leaves to
 * exact integration (boundary). */
typedef enum sc_table_kind { SC_TABLE_NONE = 0, SC_TABLE_GRID = 1, SC_TABLE_AXIS = 2 } sc_table_kind;
typedef struct sc_table_info {
    sc_table_kind kind;
    int nodes, taps;
    double max_weight, max_error, rms_error;
    double footprint[2];
    uint64_t bytes, interior, boundary;
} sc_table_info;
SC_API sc_status sc_store_table_info(const sc_store *store, sc_table_info *info);

/* The store's view: a camera with exactly the stored frame, and a volume
 * description (dims, orders, domain, placement; coefficients NULL). */
SC_API sc_status sc_store_camera(const sc_store *store, sc_camera **out);
SC_API void sc_store_volume_desc(const sc_store *store, sc_volume_desc *desc);

typedef struct sc_cache_stats {
    size_t budget;
    size_t resident;      /* bytes of pages held now */
    size_t peak_resident; /* most ever held */
    uint64_t hits, misses, evictions;
} sc_cache_stats;
SC_API void sc_store_cache_stats(const sc_store *store, sc_cache_stats *st);

/* ======================================================================
 * 4. Footprints and rendering
 * ====================================================================== */

typedef struct sc_store_entry {
    int32_t col, row;
    uint32_t qv;   /* the stored integer */
    double weight; /* qv * delta */
} sc_store_entry;

/* The stored footprint of coefficient (i, j, k), in raster order.  As in
 * sc_ray_weights: *count is the number of entries; SC_RANGE if cap is too
 * small (out holds the first cap; cap 0, a size query, records no error).  SC_RANGE also if the coefficient is
 * outside the mesh or the editable region.  Thread-safe. */
SC_API sc_status sc_store_footprint(sc_store *store, int32_t i, int32_t j,
                                    int32_t k, sc_store_entry *out,
                                    size_t cap, size_t *count);

/* tau of every pixel from the store: base + sum of P_c * weight over all
 * stored entries.  coeffs is the whole mesh (dims of the store, C order);
 * with an editable region the coefficients outside it must equal those
 * baked in (checked, SC_INVALID_ARGUMENT otherwise).  img gets tau and
 * alpha (pixels whose ray meets D); it must have the store's image size.
 * threads: 0 = one per CPU; the result never depends on it. */
SC_API sc_status sc_store_render(sc_store *store, const double *coeffs,
                                 int threads, sc_image *img);
/* The optical depth of pages [first, first + count) alone, plus the base
 * image with with_base: W*H doubles into tau.  Partial images of any
 * partition of the pages, one with the base, add up to the full render's
 * tau (to rounding), so that parts of a store can be rendered on
 * different machines.  alpha (may be NULL): 1 where a pixel's ray meets
 * D, as sc_store_render's.  Page stores only. */
SC_API sc_status sc_store_render_pages(sc_store *store, const double *coeffs, uint64_t first,
                                       uint64_t count, int with_base, int threads, double *tau,
                                       double *alpha);

/* ======================================================================
 * 5. Symmetric views
 * ====================================================================== */

/* A symmetry g of the domain box about its centre C, as a signed
 * permutation of the parametric axes: (G v)[a] = sign[a] * v[perm[a]],
 * g(x) = C + G (x - C); optionally with the rays reversed (orthographic
 * only).  The view it makes of a store's view has direction
 * (reversed ? -1 : 1) G d, up hint G upv, centre g(c), eye g(e), the same
 * pixel size and field of view: the right-handed camera of docs/math.md, Cameras.
 * Coefficient g(i, j, k) of that view reads the entries the store holds
 * for (i, j, k), at the mirrored column W - 1 - col when g reverses
 * orientation (det G = -1) or the rays are reversed, but not both.
 * Nothing is copied or rewritten. */
typedef struct sc_view_map {
    int8_t perm[3];
    int8_t sign[3];
    int reversed;
} sc_view_map;

SC_API void sc_view_map_identity(sc_view_map *map);
/* Text form: the signed old axis for each new axis, e.g. "-y,x,z", with
 * ":reversed" appended for reversed rays; "identity" is "x,y,z". */
SC_API sc_status sc_view_map_parse(sc_context *ctx, const char *text, sc_view_map *map);
SC_API void sc_view_map_format(const sc_view_map *map, char buf[32]);
/* 1 if a and b are the same map (compare with this, not memcmp). */
SC_API int sc_view_map_equal(const sc_view_map *a, const sc_view_map *b);

/* SC_OK if the store can serve map; else SC_UNSUPPORTED, the message
 * saying why (axes of different size or order, a placement that is not a
 * uniform scale, reversed perspective rays).  Never approximated. */
SC_API sc_status sc_store_check_map(const sc_store *store, const sc_view_map *map);
/* The map that serves the axis view ("+x", ..., "-z") exactly as docs/math.md
 * section 3 defines it (direction, frame, default centre and pixel size),
 * or SC_UNSUPPORTED with why. */
SC_API sc_status sc_store_map_axis(const sc_store *store, const char *axis, sc_view_map *map);
/* The camera of the mapped view. */
SC_API sc_status sc_store_map_camera(const sc_store *store, const sc_view_map *map,
                                     sc_camera **out);
/* Every map the store can serve (at most 96: 48 signed permutations,
 * each with and without reversal), identity first; *count of them. */
SC_API void sc_store_views(const sc_store *store, sc_view_map out[96], size_t *count);
/* sc_store_render through a map: coeffs in the mesh's own numbering, img
 * in the mapped view. */
SC_API sc_status sc_store_render_view(sc_store *store, const sc_view_map *map,
                                      const double *coeffs, int threads, sc_image *img);

/* A store render with every option: through a map (NULL: the store's own
 * view), with progress and cancel (SC_CANCELLED: img's contents are
 * unspecified, the store stays usable). */
typedef struct sc_store_render_opts {
    size_t size; /* set by sc_store_render_opts_init (see SC_INLINE) */
    int threads; /* 0 = one per CPU; the result never depends on it */
    const sc_view_map *map; /* NULL: the store's view */
    sc_progress_fn progress; /* fraction done; returning 0 cancels; may be NULL */
    void *progress_user;
} sc_store_render_opts;

/* Defaults for the first `size` bytes of opts; opts->size = size. */
SC_API void sc_store_render_opts_init_sized(sc_store_render_opts *opts, size_t size);
SC_INLINE void sc_store_render_opts_init(sc_store_render_opts *opts)
{
    sc_store_render_opts_init_sized(opts, sizeof *opts);
}
/* opts may be NULL (the defaults: sc_store_render). */
SC_API sc_status sc_store_render_with(sc_store *store, const double *coeffs,
                                      const sc_store_render_opts *opts, sc_image *img);

#ifdef __cplusplus
}
#endif

#endif
