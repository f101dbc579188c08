/* test_cache.c -- the page cache alone, over a made-up source (no store):
 * loads happen once per residency, the budget is never exceeded, pinned
 * pages are never evicted, a page above the budget and a failing load are
 * refused cleanly (the message in the caller's context), and concurrent
 * gets of one page all see its bytes. */
#include "test_list.h"
#include "test_util.h"

#include "sc_page_cache.h"

#include <pthread.h>
#include <string.h>

typedef struct fake {
    sc_context *ctx; /* the cache's: page buffers come from it */
    int loads[16];
    int fail_page; /* -1: none */
    pthread_mutex_t lock;
} fake;

static size_t fake_bytes(void *user, uint64_t page)
{
    (void)user;
    return sc__cache_entry_bytes() + 100 + 10 * (size_t)page;
}

static sc_status fake_load(void *user, sc_context *report, uint64_t page, unsigned char **buf,
                           size_t *cap, sc__page *pg)
{
    fake *f = user;
    pthread_mutex_lock(&f->lock);
    f->loads[page]++;
    pthread_mutex_unlock(&f->lock);
    if ((int)page == f->fail_page)
        return sc_context_fail(report, SC_IO, "fake: page %d unreadable", (int)page);
    (void)cap;
    *buf = sc__alloc(f->ctx, 8);
    if (!*buf)
        return SC_OUT_OF_MEMORY;
    memset(*buf, (int)page, 8);
    memset(pg, 0, sizeof *pg);
    pg->id = page;
    pg->data = *buf;
    return SC_OK;
}

static void *get_put(void *arg)
{
    sc__cache *c = arg;
    sc_context *ctx = sc_context_create(NULL);
    for (int k = 0; k < 200; k++) {
        const sc__page *pg = NULL;
        if (sc__cache_get(c, ctx, 3, &pg) == SC_OK) {
            if (pg->data[0] != 3)
                abort();
            sc__cache_put(c, pg);
        }
    }
    sc_context_destroy(ctx);
    return NULL;
}

void test_page_cache_alone(void)
{
    sc_context *ctx = sc_context_create(NULL);
    fake f;
    memset(&f, 0, sizeof f);
    f.fail_page = -1;
    f.ctx = ctx;
    pthread_mutex_init(&f.lock, NULL);
    sc__cache_source src = {&f, 16, fake_bytes, fake_load};
    size_t E = sc__cache_entry_bytes();
    /* room for pages 0, 1, 2 (costs E+100, E+110, E+120), not a fourth */
    size_t budget = 3 * E + 330 + 50;
    sc__cache *c = NULL;
    CHECK_OK(sc__cache_create(ctx, &src, budget, &c));
    const sc__page *p0, *p1, *p2, *p3;
    CHECK_OK(sc__cache_get(c, ctx, 0, &p0));
    CHECK(p0->id == 0 && p0->data[5] == 0);
    CHECK_OK(sc__cache_get(c, ctx, 1, &p1));
    CHECK_OK(sc__cache_get(c, ctx, 2, &p2));
    sc_cache_stats st;
    sc__cache_stats(c, &st);
    CHECK(st.misses == 3 && st.hits == 0 && st.resident == 3 * E + 330);
    /* all three pinned: a fourth cannot be made room for (it waits up to
     * the bound for a put, then fails); the pinned ones stay */
    sc__cache_put(c, p1);
    sc__cache_put(c, p2);
    /* page 1 and 2 unpinned; 0 pinned.  Touch 1 again (a hit: referenced). */
    const sc__page *again;
    CHECK_OK(sc__cache_get(c, ctx, 1, &again));
    CHECK(again == p1);
    sc__cache_put(c, again);
    /* the reference bits of 1 and 2 are set (each was got); the sweep
     * clears them in its first turn and evicts the first unpinned one it
     * meets in the second: never page 0, which is pinned */
    CHECK_OK(sc__cache_get(c, ctx, 3, &p3));
    CHECK(p3->id == 3 && p3->data[0] == 3);
    sc__cache_stats(c, &st);
    CHECK(st.evictions >= 1 && st.resident <= budget && st.peak_resident <= budget);
    const sc__page *z;
    CHECK_OK(sc__cache_get(c, ctx, 0, &z)); /* still resident: a hit, no load */
    CHECK(f.loads[0] == 1);
    sc__cache_put(c, z);
    sc__cache_put(c, p0);
    sc__cache_put(c, p3);
    /* a page dearer than the whole budget is refused, naming the budget */
    sc__cache *tiny = NULL;
    CHECK_OK(sc__cache_create(ctx, &src, E + 105, &tiny));
    const sc__page *big;
    CHECK(sc__cache_get(tiny, ctx, 9, &big) == SC_RANGE);
    const char *msg = NULL;
    CHECK(sc_context_error(ctx, &msg) == SC_RANGE && strstr(msg, "budget"));
    sc__cache_destroy(tiny);
    /* a failing load: its error, no entry left behind, the next get retries */
    f.fail_page = 5;
    const sc__page *bad;
    CHECK(sc__cache_get(c, ctx, 5, &bad) == SC_IO);
    CHECK(sc_context_error(ctx, &msg) == SC_IO && strstr(msg, "page 5"));
    f.fail_page = -1;
    CHECK_OK(sc__cache_get(c, ctx, 5, &bad));
    CHECK(f.loads[5] == 2 && bad->data[0] == 5);
    sc__cache_put(c, bad);
    /* four threads getting page 3 (resident or not) see its bytes */
    pthread_t t[4];
    for (int k = 0; k < 4; k++)
        pthread_create(&t[k], NULL, get_put, c);
    for (int k = 0; k < 4; k++)
        pthread_join(t[k], NULL);
    sc__cache_stats(c, &st);
    CHECK(st.resident <= budget);
    sc__cache_destroy(c);
    pthread_mutex_destroy(&f.lock);
    sc_context_destroy(ctx);
}
