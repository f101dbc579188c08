/* sc_parallel.c -- see sc_parallel.h. */
#include "sc_parallel.h"

#include <errno.h>
#include <pthread.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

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

/* A context's threads, kept between its calls: a thread's start and join
 * cost 30-600 us on this kind of shared machine (85 us at the median),
 * where an interactive edit takes 2 ms.  One call at a time has them;
 * another call that overlaps it (from a second host thread, or a task's
 * own call) starts threads of its own, as every call did before.  After
 * SC__KEPT_IDLE_S seconds without a call they all leave, so that a host
 * with many contexts (the Python binding makes one an object) does not
 * keep threads for the ones it no longer uses. */
#define SC__KEPT_IDLE_S 1
typedef struct sc__kept_worker {
    struct sc__workers *w;
    int id;
    unsigned long seen; /* the last call it saw */
} sc__kept_worker;

typedef struct sc__workers {
    pthread_mutex_t m;
    pthread_cond_t wake, idle, gone;
    sc__kept_worker k[SC__MAX_WORKERS];
    int started;        /* threads running (detached), ids 1..started */
    int busy, quit;
    int retire;         /* idle too long: all are leaving */
    unsigned long gen;  /* the number of the call: a new one wakes them */
    sc__pool *pool;     /* its tasks */
    int wanted, active; /* ids 1..wanted take part; of them, still working */
    pid_t pid;          /* the process they run in (a fork's child has none) */
} sc__workers;

static void *sc__kept_main(void *arg)
{
    sc__kept_worker *k = arg;
    sc__workers *w = k->w;
    pthread_mutex_lock(&w->m);
    for (;;) {
        while (!w->quit && !w->retire && w->gen == k->seen) {
            struct timespec until;
            clock_gettime(CLOCK_REALTIME, &until);
            until.tv_sec += SC__KEPT_IDLE_S;
            if (pthread_cond_timedwait(&w->wake, &w->m, &until) == ETIMEDOUT && !w->busy &&
                w->gen == k->seen) {
                w->retire = 1;
                pthread_cond_broadcast(&w->wake);
            }
        }
        if (w->quit || w->retire)
            break;
        k->seen = w->gen;
        if (k->id > w->wanted)
            continue;
        sc__pool *pool = w->pool;
        pthread_mutex_unlock(&w->m);
        sc__pool_take(pool, k->id, (size_t)-1);
        pthread_mutex_lock(&w->m);
        if (--w->active == 0)
            pthread_cond_signal(&w->idle);
    }
    if (--w->started == 0) {
        w->retire = 0;
        pthread_cond_broadcast(&w->gone);
    }
    pthread_mutex_unlock(&w->m); /* (w is not touched after this) */
    return NULL;
}

/* The context's kept threads, made on first use; NULL if they cannot be
 * (then each call starts its own). */
static sc__workers *sc__workers_get(sc_context *ctx)
{
    pthread_mutex_lock(&ctx->lock);
    sc__workers *w = ctx->workers;
    if (w && w->pid != getpid())
        w = ctx->workers = NULL; /* a fork's child: its parent's, without threads (left) */
    /* (the allocator itself, not sc__alloc: a failure here is no error,
     * and sc__fail would take the lock held here) */
    if (!w && (w = ctx->alloc.alloc(ctx->alloc.user, sizeof *w)) != NULL) {
        memset(w, 0, sizeof *w);
        w->pid = getpid();
        int made = 0; /* of the lock and the three conditions */
        made += pthread_mutex_init(&w->m, NULL) == 0;
        made += made == 1 && pthread_cond_init(&w->wake, NULL) == 0;
        made += made == 2 && pthread_cond_init(&w->idle, NULL) == 0;
        made += made == 3 && pthread_cond_init(&w->gone, NULL) == 0;
        if (made < 4) {
            if (made > 2)
                pthread_cond_destroy(&w->idle);
            if (made > 1)
                pthread_cond_destroy(&w->wake);
            if (made > 0)
                pthread_mutex_destroy(&w->m);
            ctx->alloc.free(ctx->alloc.user, w);
            w = NULL;
        }
        ctx->workers = w;
    }
    pthread_mutex_unlock(&ctx->lock);
    return w;
}

/* Give pool's tasks to workers 1..n-1 of w; 0 if w is busy with another
 * call (nothing done).  The threads still missing are started (fewer if
 * the system refuses one: fewer workers, the same result). */
static int sc__workers_begin(sc__workers *w, sc__pool *pool, int n)
{
    pthread_mutex_lock(&w->m);
    for (;;) { /* (busy is looked at again after each wait) */
        if (w->busy) {
            pthread_mutex_unlock(&w->m);
            return 0;
        }
        if (!w->retire)
            break;
        pthread_cond_wait(&w->gone, &w->m); /* idle ones leaving: let them go, then anew */
    }
    w->busy = 1;
    w->gen++;
    pthread_attr_t attr;
    int detached = pthread_attr_init(&attr) == 0;
    if (detached && pthread_attr_setdetachstate(&attr, PTHREAD_CREATE_DETACHED) != 0) {
        pthread_attr_destroy(&attr);
        detached = 0;
    }
    while (detached && w->started < n - 1) {
        sc__kept_worker *k = &w->k[w->started];
        k->w = w;
        k->id = w->started + 1;
        k->seen = w->gen - 1; /* so that it takes part in this call */
        pthread_t t;
        if (pthread_create(&t, &attr, sc__kept_main, k) != 0)
            break;
        w->started++;
    }
    if (detached)
        pthread_attr_destroy(&attr);
    w->pool = pool;
    w->wanted = w->active = n - 1 < w->started ? n - 1 : w->started;
    pthread_cond_broadcast(&w->wake);
    pthread_mutex_unlock(&w->m);
    return 1;
}

/* Wait for the workers of the call that sc__workers_begin gave them, and
 * free them for the next call. */
static void sc__workers_end(sc__workers *w)
{
    pthread_mutex_lock(&w->m);
    while (w->active > 0)
        pthread_cond_wait(&w->idle, &w->m);
    w->pool = NULL;
    w->busy = 0;
    pthread_mutex_unlock(&w->m);
}

void sc__workers_stop(sc_context *ctx)
{
    sc__workers *w = ctx->workers;
    ctx->workers = NULL;
    if (!w || w->pid != getpid()) /* (a fork's child: no threads to stop) */
        return;
    pthread_mutex_lock(&w->m);
    w->quit = 1;
    pthread_cond_broadcast(&w->wake);
    while (w->started > 0)
        pthread_cond_wait(&w->gone, &w->m);
    pthread_mutex_unlock(&w->m);
    pthread_cond_destroy(&w->gone);
    pthread_cond_destroy(&w->idle);
    pthread_cond_destroy(&w->wake);
    pthread_mutex_destroy(&w->m);
    ctx->alloc.free(ctx->alloc.user, w);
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
    sc__workers *kept = n > 1 ? sc__workers_get(ctx) : NULL;
    if (kept && !sc__workers_begin(kept, &pool, n))
        kept = NULL;
    for (int t = 1; t < n && !kept; t++) {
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
    if (kept)
        sc__workers_end(kept);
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
