/* sc_parallel.h -- the one thread pool: tasks 0..count-1 over worker
 * threads and the calling thread (internal).  Every multi-threaded call
 * (render, scene render, store render) runs through it, so that they
 * share its rules: the caller works too and alone reports progress and
 * sees cancellation; the first failing task stops the rest; a thread
 * that cannot be started means fewer workers, never a different result;
 * and results never depend on how many workers ran (each task writes
 * only its own outputs). */
#ifndef SC_PARALLEL_H
#define SC_PARALLEL_H

#include "sc_internal.h"

#define SC__MAX_WORKERS 256

typedef struct sc__parallel {
    size_t count; /* tasks */
    int threads;  /* requested: 0 = one per online CPU */
    /* Task `task` on worker `worker` (0 = the caller, else 1..); SC_OK, or
     * a failure (its message already recorded) that stops the others. */
    sc_status (*run)(void *job, size_t task, int worker);
    void *job;
    sc_progress_fn progress; /* may be NULL; fraction of tasks done */
    void *progress_user;
    const char *what; /* names the call in messages: "render" */
} sc__parallel;

/* A part of a longer call reporting into a span of its caller's progress:
 * fraction f of the part is base + share * f of the whole. */
typedef struct sc__progress_span {
    sc_progress_fn fn;
    void *user;
    double base, share;
} sc__progress_span;
int sc__progress_span_report(void *span, double f);

/* The most workers sc__parallel_for can use for these (caller included):
 * size per-worker scratch with it. */
int sc__parallel_workers(int threads, size_t count);

/* Run every task; SC_OK, the first failure, SC_CANCELLED (with a message)
 * when the progress callback returned 0, or SC_OUT_OF_MEMORY when the
 * pool's lock cannot be made. */
sc_status sc__parallel_for(sc_context *ctx, const sc__parallel *p);

#endif
