/* sc_page_cache.c -- the page cache: CLOCK (second chance) over the
 * resident pages, under a hard budget of bytes.
 *
 * A direct table maps a page number to its resident entry.  get pins a
 * page (loading it if needed, outside the lock, while other readers of
 * the same page wait); put unpins it.  To make room, the clock hand
 * sweeps the resident pages: a page referenced since the last sweep gets
 * a second chance, an unpinned one without is evicted.  Why CLOCK: a hit
 * costs one flag store under the lock, where LRU would relink a list, and
 * on sculpting traces it misses as often as LRU from 32 pages up (a few
 * MB; the default budget holds hundreds), more only at 8 pages
 * (tests/bench/cache_policy.py, docs/performance.md). */
#include "sc_page_cache.h"

#include <pthread.h>

#include <time.h>

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct sc__centry {
    sc__page pg;
    unsigned char *buf;
    uint64_t page;
    size_t bytes;
    int pins, ref, loading;
    size_t ring_pos;
} sc__centry;

/* How long a get waits for other calls to unpin a page before it fails. */
#define SC__PIN_WAIT_SECONDS 10
#define SC__PIN_WAIT_TEXT "10 s"

struct sc__cache {
    sc_context *ctx;
    sc__cache_source src;
    pthread_mutex_t lock;
    pthread_cond_t cond;
    sc__centry **table; /* page -> entry or NULL */
    sc__centry **ring;  /* resident entries */
    size_t nring, hand;
    size_t budget, resident, peak;
    uint64_t hits, misses, evictions;
    int waiters; /* threads waiting for a page being loaded, or for room */
};

size_t sc__cache_entry_bytes(void) { return sizeof(sc__centry); }

sc_status sc__cache_create(sc_context *ctx, const sc__cache_source *src, size_t budget,
                           sc__cache **out)
{
    *out = NULL;
    sc__cache *c = sc__calloc(ctx, 1, sizeof *c);
    if (!c)
        return SC_OUT_OF_MEMORY;
    uint64_t np = src->pages;
    c->ctx = ctx;
    c->src = *src;
    c->budget = budget;
    c->table = sc__calloc(ctx, (size_t)np, sizeof *c->table);
    c->ring = sc__calloc(ctx, (size_t)np, sizeof *c->ring);
    int locks = 0; /* 1: the mutex, 2: and the condition */
    if (c->table && c->ring && pthread_mutex_init(&c->lock, NULL) == 0 && ++locks &&
        pthread_cond_init(&c->cond, NULL) == 0)
        locks++;
    if (locks < 2) {
        int had_memory = c->table && c->ring; /* else the allocator said why */
        if (locks == 1)
            pthread_mutex_destroy(&c->lock);
        sc__free(ctx, c->table);
        sc__free(ctx, c->ring);
        sc__free(ctx, c);
        return had_memory ? sc__fail(ctx, SC_OUT_OF_MEMORY, "store cache: cannot create its lock")
                          : SC_OUT_OF_MEMORY;
    }
    *out = c;
    return SC_OK;
}

static void sc__centry_drop(sc__cache *c, sc__centry *e)
{
    size_t pos = e->ring_pos;
    c->ring[pos] = c->ring[--c->nring];
    c->ring[pos]->ring_pos = pos;
    if (c->hand >= c->nring)
        c->hand = 0;
    c->table[e->page] = NULL;
    c->resident -= e->bytes;
    sc__free(c->ctx, e->buf);
    sc__free(c->ctx, e);
}

void sc__cache_destroy(sc__cache *c)
{
    if (!c)
        return;
    while (c->nring)
        sc__centry_drop(c, c->ring[0]);
    pthread_cond_destroy(&c->cond);
    pthread_mutex_destroy(&c->lock);
    sc_context *ctx = c->ctx;
    sc__free(ctx, c->table);
    sc__free(ctx, c->ring);
    sc__free(ctx, c);
}

/* Evict until `need` more bytes fit; 0 if the pinned pages leave no
 * room.  Under lock. */
static int sc__cache_make_room(sc__cache *c, size_t need)
{
    /* Two full turns: the first may only clear reference bits. */
    size_t budget_steps = 2 * c->nring + 2;
    while (c->resident + need > c->budget) {
        if (c->nring == 0 || budget_steps-- == 0)
            return 0;
        sc__centry *e = c->ring[c->hand];
        if (e->pins || e->loading) {
            c->hand = (c->hand + 1) % c->nring;
        } else if (e->ref) {
            e->ref = 0;
            c->hand = (c->hand + 1) % c->nring;
        } else {
            sc__centry_drop(c, e); /* the hand now points at the next */
            c->evictions++;
            budget_steps = 2 * c->nring + 2;
        }
    }
    return 1;
}

sc_status sc__cache_get(sc__cache *c, sc_context *report, uint64_t page, const sc__page **out)
{
    sc_context *ctx = report; /* errors: the caller's context */
    int waited = 0; /* seconds waited for an unpinned page */
    pthread_mutex_lock(&c->lock);
again:
    for (;;) {
        sc__centry *e = c->table[page];
        if (!e)
            break;
        if (e->loading) {
            c->waiters++;
            pthread_cond_wait(&c->cond, &c->lock);
            c->waiters--;
            continue;
        }
        e->pins++;
        e->ref = 1;
        c->hits++;
        pthread_mutex_unlock(&c->lock);
        *out = &e->pg;
        return SC_OK;
    }
    size_t bytes = c->src.bytes(c->src.user, page);
    if (bytes > c->budget || !sc__cache_make_room(c, bytes)) {
        /* Every resident page is pinned by a call in progress (pins do not
         * outlive calls): wait for one to be put, a bounded time, then look
         * again (another thread may have loaded this page meanwhile). */
        if (bytes <= c->budget && waited < SC__PIN_WAIT_SECONDS) {
            struct timespec ts;
            clock_gettime(CLOCK_REALTIME, &ts);
            ts.tv_sec += 1;
            c->waiters++;
            if (pthread_cond_timedwait(&c->cond, &c->lock, &ts) != 0)
                waited++;
            c->waiters--;
            goto again;
        }
        size_t resident = c->resident;
        pthread_mutex_unlock(&c->lock);
        return sc__fail(ctx, SC_RANGE,
                        "store: page cache budget of %zu bytes cannot hold page %llu (%zu bytes) "
                        "besides the %zu bytes of pages in use%s",
                        c->budget, (unsigned long long)page, bytes, resident,
                        bytes <= c->budget ? " by other calls, for " SC__PIN_WAIT_TEXT : "");
    }
    c->misses++;
    sc__centry *e = sc__calloc(c->ctx, 1, sizeof *e);
    if (!e) {
        pthread_mutex_unlock(&c->lock);
        return sc__fail(report, SC_OUT_OF_MEMORY, "store: no memory for a cache entry");
    }
    e->page = page;
    e->bytes = bytes;
    e->pins = 1;
    e->loading = 1;
    e->ring_pos = c->nring;
    c->ring[c->nring++] = e;
    c->table[page] = e;
    c->resident += bytes;
    if (c->resident > c->peak)
        c->peak = c->resident;
    pthread_mutex_unlock(&c->lock);

    size_t cap = 0;
    sc_status st = c->src.load(c->src.user, report, page, &e->buf, &cap, &e->pg);

    pthread_mutex_lock(&c->lock);
    e->loading = 0;
    if (st != SC_OK) {
        sc__centry_drop(c, e);
        e = NULL;
    }
    if (c->waiters)
        pthread_cond_broadcast(&c->cond);
    pthread_mutex_unlock(&c->lock);
    if (st != SC_OK)
        return st;
    *out = &e->pg;
    return SC_OK;
}

void sc__cache_put(sc__cache *c, const sc__page *pg)
{
    pthread_mutex_lock(&c->lock);
    sc__centry *e = c->table[pg->id];
    if (e && e->pins > 0 && --e->pins == 0 && c->waiters)
        pthread_cond_broadcast(&c->cond); /* room for a waiting get */
    pthread_mutex_unlock(&c->lock);
}

void sc__cache_stats(sc__cache *c, sc_cache_stats *st)
{
    pthread_mutex_lock(&c->lock);
    st->budget = c->budget;
    st->resident = c->resident;
    st->peak_resident = c->peak;
    st->hits = c->hits;
    st->misses = c->misses;
    st->evictions = c->evictions;
    pthread_mutex_unlock(&c->lock);
}
