/* sc_context.c -- the root object: allocator, error record, status text. */
#include "sc_internal.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char *const sc__status_text[] = {
#define SC__STATUS_TEXT(name, code, text) [code] = text,
    SC_STATUS_MAP(SC__STATUS_TEXT)
#undef SC__STATUS_TEXT
};

int sc_version_number(void) { return SC_VERSION_NUMBER; }

#define SC__STR_(x) #x
#define SC__STR(x) SC__STR_(x)
const char *sc_version_string(void)
{
    return SC__STR(SC_VERSION_MAJOR) "." SC__STR(SC_VERSION_MINOR) "." SC__STR(SC_VERSION_PATCH);
}

const char *sc_status_string(sc_status status)
{
    if ((int)status < 0 || status >= SC_STATUS_COUNT__)
        return "unknown status";
    return sc__status_text[status];
}

static void *sc__default_alloc(void *user, size_t size)
{
    (void)user;
    return malloc(size);
}
static void sc__default_free(void *user, void *ptr)
{
    (void)user;
    free(ptr);
}

sc_context *sc_context_create(const sc_allocator *allocator)
{
    sc_allocator a = {sc__default_alloc, sc__default_free, NULL};
    if (allocator && allocator->alloc && allocator->free)
        a = *allocator;
    sc_context *ctx = a.alloc(a.user, sizeof *ctx);
    if (!ctx)
        return NULL;
    memset(ctx, 0, sizeof *ctx);
    ctx->alloc = a;
    if (pthread_mutex_init(&ctx->lock, NULL) != 0) {
        a.free(a.user, ctx);
        return NULL;
    }
    return ctx;
}

void sc_context_destroy(sc_context *ctx)
{
    if (!ctx)
        return;
    sc__workers_stop(ctx);
    pthread_mutex_destroy(&ctx->lock);
    sc_allocator a = ctx->alloc;
    a.free(a.user, ctx);
}

void sc_context_set_executor(sc_context *ctx, const sc_executor *ex)
{
    if (!ctx)
        return;
    if (ex && ex->run)
        ctx->executor = *ex;
    else
        memset(&ctx->executor, 0, sizeof ctx->executor);
}

sc_status sc_context_error(sc_context *ctx, const char **message)
{
    if (!ctx) {
        if (message)
            *message = "no context";
        return SC_INVALID_ARGUMENT;
    }
    pthread_mutex_lock(&ctx->lock);
    sc_status code = ctx->err_code;
    memcpy(ctx->out_msg, ctx->err_msg, sizeof ctx->out_msg);
    ctx->err_code = SC_OK;
    ctx->err_msg[0] = '\0';
    pthread_mutex_unlock(&ctx->lock);
    if (message)
        *message = ctx->out_msg;
    return code;
}

sc_status sc__fail(sc_context *ctx, sc_status code, const char *fmt, ...)
{
    if (!ctx)
        return code;
    pthread_mutex_lock(&ctx->lock);
    if (ctx->err_code == SC_OK) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(ctx->err_msg, sizeof ctx->err_msg, fmt, ap);
        va_end(ap);
        ctx->err_code = code;
    }
    pthread_mutex_unlock(&ctx->lock);
    return code;
}

sc_status sc_context_fail(sc_context *ctx, sc_status code, const char *fmt, ...)
{
    if (!ctx)
        return code;
    char buf[SC__MSG_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    return sc__fail(ctx, code, "%s", buf);
}

void *sc__alloc(sc_context *ctx, size_t size)
{
    void *p = ctx->alloc.alloc(ctx->alloc.user, size ? size : 1);
    if (!p)
        sc__fail(ctx, SC_OUT_OF_MEMORY, "out of memory allocating %zu bytes", size);
    return p;
}

void *sc__calloc(sc_context *ctx, size_t count, size_t size)
{
    size_t total;
    if (!sc__mul_size(count, size, &total)) {
        sc__fail(ctx, SC_OUT_OF_MEMORY, "out of memory: %zu x %zu bytes overflow the address space",
                 count, size);
        return NULL;
    }
    void *p = sc__alloc(ctx, total);
    if (p)
        memset(p, 0, total);
    return p;
}

void sc__free(sc_context *ctx, void *ptr)
{
    if (ptr)
        ctx->alloc.free(ctx->alloc.user, ptr);
}

void sc_free(sc_context *ctx, void *ptr)
{
    if (ctx)
        sc__free(ctx, ptr);
}

int sc__mul_size(size_t a, size_t b, size_t *out)
{
    if (a != 0 && b > SIZE_MAX / a)
        return 0;
    *out = a * b;
    return 1;
}

int sc__cpu_count(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : (int)n;
}
