/* fuzz_npy.c -- the .npy reader on arbitrary bytes: it either parses (and
 * the values it returns are readable) or fails with a message. */
#include "splinecast.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    sc_context *ctx = sc_context_create(NULL);
    double *out = NULL;
    int64_t dims[3];
    sc_status st = sc_npy_parse(ctx, "fuzz.npy", data, size, &out, dims);
    if (st == SC_OK) {
        size_t n = (size_t)(dims[0] * dims[1] * dims[2]);
        volatile double sum = 0;
        for (size_t i = 0; i < n; i++)
            sum += out[i];
        (void)sum;
        sc_free(ctx, out);
    } else {
        const char *msg = NULL;
        if (sc_context_error(ctx, &msg) == SC_OK || !msg || !strstr(msg, "fuzz.npy"))
            abort(); /* an error must say which file and why */
    }
    sc_context_destroy(ctx);
    return 0;
}
