/* sc_page_cache.h -- the page cache (internal): pages pinned by get and
 * unpinned by put, under a hard budget of bytes, CLOCK replacement.  It
 * knows nothing of stores: it is created with a source that says what a
 * page costs and how to load one (as SQLite's pcache knows nothing of
 * the pager), and is tested alone (tests/c/test_cache.c). */
#ifndef SC_PAGE_CACHE_H
#define SC_PAGE_CACHE_H

#include "sc_internal.h"
#include "splinecast_store.h"

/* A parsed page: rec[c] .. rec[c+1] are the bytes of local coefficient c
 * (C order inside the brick). */
typedef struct sc__page {
    uint64_t id;
    int32_t c0[3], c1[3];
    uint32_t ncoef;
    double delta;
    const uint32_t *rec; /* ncoef + 1 offsets into data */
    const unsigned char *data;
    size_t bytes;        /* what the cache accounts */
} sc__page;

typedef struct sc__cache sc__cache;

typedef struct sc__cache_source {
    void *user;
    uint64_t pages; /* pages are 0 .. pages-1 */
    /* What page costs in the cache (the bytes load will hold and the
     * entry's own), known before it is loaded. */
    size_t (*bytes)(void *user, uint64_t page);
    /* Read page into *buf (grown if *cap is too small, from ctx) and
     * describe it in *pg; on failure the message goes to report. */
    sc_status (*load)(void *user, sc_context *report, uint64_t page, unsigned char **buf,
                      size_t *cap, sc__page *pg);
} sc__cache_source;

/* A cache of at most budget bytes over src (copied), allocating from
 * ctx.  Thread-safe. */
sc_status sc__cache_create(sc_context *ctx, const sc__cache_source *src, size_t budget,
                           sc__cache **out);
void sc__cache_destroy(sc__cache *c);
/* Pin page (loading it if needed) and return it; a get that cannot make
 * room waits a bounded time for other calls to put pages, then fails with
 * SC_RANGE.  Errors are recorded in report: the context of the object the
 * caller called (a session's own, for a store shared between sessions). */
sc_status sc__cache_get(sc__cache *c, sc_context *report, uint64_t page, const sc__page **out);
void sc__cache_put(sc__cache *c, const sc__page *page);
void sc__cache_stats(sc__cache *c, sc_cache_stats *st);
/* The bytes of a cache entry besides what the source accounts. */
size_t sc__cache_entry_bytes(void);

#endif
