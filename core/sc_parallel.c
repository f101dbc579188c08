/* sc_parallel.c -- see sc_parallel.h. */
#include "sc_parallel.h"

#include <pthread.h>
#include <string.h>

typedef struct sc__pool {
    const sc__parallel *p;
    pthread_mutex_t lock;
    size_t next, done;
    sc_status stop; /* SC_OK while running */
    /* With a host's executor: progress from the workers, one at a time. */
    pthread_mutex_t progress_lock;
    int cancelled;
} sc__pool;

typedef struct sc__pool_worker {
    sc__pool *pool;
    int id;
} sc__pool_worker;

/* Take and run tasks, at most max of them; the number run. */
static size_t sc__pool_take(sc__pool *pool, int id, size_t max)
{
    size_t did = 0;
    while (did < max) {
        pthread_mutex_lock(&pool->lock);
        size_t task = pool->stop == SC_OK ? pool->next++ : pool->p->count;
        pthread_mutex_unlock(&pool->lock);
        if (task >= pool->p->count)
            break;
        sc_status st = pool->p->run(pool->p->job, task, id);
        pthread_mutex_lock(&pool->lock);
        pool->done++;
        if (st != SC_OK && pool->stop == SC_OK)
            pool->stop = st;
        pthread_mutex_unlock(&pool->lock);
        did++;
    }
    return did;
}

static void *sc__pool_main(void *arg)
{
    sc__pool_worker *w = arg;
    sc__pool_take(w->pool, w->id, (size_t)-1);
    return NULL;
}

/* A worker of the host's executor: tasks until none are left, reporting
 * progress after each (serialised: the caller is blocked in the runner). */
static void sc__pool_executor_task(void *arg, size_t worker)
{
    sc__pool *pool = arg;
    const sc__parallel *p = pool->p;
    while (sc__pool_take(pool, (int)worker, 1)) {
        if (!p->progress)
            continue;
        pthread_mutex_lock(&pool->progress_lock);
        pthread_mutex_lock(&pool->lock);
        double frac = p->count ? (double)pool->done / (double)p->count : 1.0;
        int running = pool->stop == SC_OK;
        pthread_mutex_unlock(&pool->lock);
        if (running && !p->progress(p->progress_user, frac)) {
            pthread_mutex_lock(&pool->lock);
            if (pool->stop == SC_OK)
                pool->stop = SC_CANCELLED;
            pthread_mutex_unlock(&pool->lock);
            pool->cancelled = 1;
        }
        pthread_mutex_unlock(&pool->progress_lock);
    }
}

static sc_status sc__parallel_executor(sc_context *ctx, sc__pool *pool, int n)
{
    const sc__parallel *p = pool->p;
    if (pthread_mutex_init(&pool->progress_lock, NULL) != 0)
        return sc__fail(ctx, SC_OUT_OF_MEMORY, "%s: cannot create a lock for its threads",
                        p->what);
    ctx->executor.run(ctx->executor.user, (size_t)n, sc__pool_executor_task, pool);
    pthread_mutex_destroy(&pool->progress_lock);
    /* a runner that skipped tasks leaves work undone: say so */
    if (pool->stop == SC_OK && pool->done < p->count)
        return sc__fail(ctx, SC_INVALID_ARGUMENT,
                        "%s: the executor ran %zu of the %zu tasks it was given", p->what,
                        pool->done, p->count);
    return pool->cancelled ? SC_CANCELLED : SC_OK;
}

int sc__progress_span_report(void *p, double f)
{
    const sc__progress_span *sp = p;
    return sp->fn(sp->user, sp->base + sp->share * f);
}

int sc__parallel_workers(int threads, size_t count)
{
    int n = threads > 0 ? threads : sc__cpu_count();
    if ((size_t)n > count)
        n = count ? (int)count : 1;
    return n > SC__MAX_WORKERS ? SC__MAX_WORKERS : n < 1 ? 1 : n;
}

sc_status sc__parallel_for(sc_context *ctx, const sc__parallel *p)
{
    sc__pool pool;
    memset(&pool, 0, sizeof pool);
    pool.p = p;
    if (pthread_mutex_init(&pool.lock, NULL) != 0)
        return sc__fail(ctx, SC_OUT_OF_MEMORY, "%s: cannot create a lock for its threads",
                        p->what);
    int n = sc__parallel_workers(p->threads, p->count);
    if (ctx->executor.run) {
        sc_status st = sc__parallel_executor(ctx, &pool, n);
        pthread_mutex_destroy(&pool.lock);
        if (st == SC_CANCELLED)
            return sc__fail(ctx, SC_CANCELLED, "%s: cancelled by the progress callback", p->what);
        if (st != SC_OK)
            return st;
        if (pool.stop != SC_OK)
            return pool.stop;
        if (p->progress)
            p->progress(p->progress_user, 1.0);
        return SC_OK;
    }
    pthread_t threads[SC__MAX_WORKERS];
    sc__pool_worker workers[SC__MAX_WORKERS];
    int started = 0;
    for (int t = 1; t < n; t++) {
        workers[started].pool = &pool;
        workers[started].id = t;
        if (pthread_create(&threads[started], NULL, sc__pool_main, &workers[started]) != 0)
            break; /* fewer workers: the same result, later */
        started++;
    }
    /* The caller works too, one task at a time, and reports progress. */
    int cancelled = 0;
    for (;;) {
        size_t did = sc__pool_take(&pool, 0, 1);
        if (p->progress) {
            pthread_mutex_lock(&pool.lock);
            double frac = p->count ? (double)pool.done / (double)p->count : 1.0;
            pthread_mutex_unlock(&pool.lock);
            if (!p->progress(p->progress_user, frac)) {
                pthread_mutex_lock(&pool.lock);
                if (pool.stop == SC_OK)
                    pool.stop = SC_CANCELLED;
                pthread_mutex_unlock(&pool.lock);
                cancelled = 1;
                break;
            }
        }
        if (!did)
            break;
    }
    for (int t = 0; t < started; t++)
        pthread_join(threads[t], NULL);
    pthread_mutex_destroy(&pool.lock);
    if (pool.stop == SC_CANCELLED && cancelled)
        return sc__fail(ctx, SC_CANCELLED, "%s: cancelled by the progress callback", p->what);
    if (pool.stop != SC_OK)
        return pool.stop;
    if (p->progress)
        p->progress(p->progress_user, 1.0);
    return SC_OK;
}
