/* sc_opts.c -- option structs that can grow (see SC_INLINE in
 * splinecast.h): each starts with its size as the caller's header has
 * it, and the library reads no byte past it. */
#include "sc_internal.h"

#include <string.h>

void sc__opts_init_sized(void *opts, size_t size, const void *defaults, size_t full)
{
    if (!opts || size < sizeof(size_t))
        return;
    memcpy(opts, defaults, size < full ? size : full);
    if (size > full)
        memset((char *)opts + full, 0, size - full);
    memcpy(opts, &size, sizeof size);
}

sc_status sc__opts_take(sc_context *ctx, const char *what, const void *src, void *dst,
                        size_t full)
{
    if (!src)
        return SC_OK;
    size_t size;
    memcpy(&size, src, sizeof size);
    if (size < sizeof(size_t))
        return sc_context_fail(ctx, SC_INVALID_ARGUMENT,
                               "%s: size field is %zu: set up the options with their "
                               "_init function first", what, size);
    if (size > full)
        return sc_context_fail(ctx, SC_UNSUPPORTED,
                               "%s: %zu bytes, from a newer splinecast header than this "
                               "library (%s, %zu bytes)", what, size, sc_version_string(), full);
    memcpy(dst, src, size);
    memcpy(dst, &full, sizeof full);
    return SC_OK;
}
