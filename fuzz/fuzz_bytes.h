/* fuzz_bytes.h -- reading a fuzzer's input as a stream of choices: each
 * take consumes a byte (0 once the input is spent), so that every input
 * is a valid, deterministic run. */
#ifndef FUZZ_BYTES_H
#define FUZZ_BYTES_H

#include <stddef.h>
#include <stdint.h>

typedef struct bytes {
    const uint8_t *p;
    size_t n;
} bytes;

/* The next byte, modulo mod (0: the byte itself). */
static inline unsigned take(bytes *b, unsigned mod)
{
    unsigned v = 0;
    if (b->n) {
        v = *b->p++;
        b->n--;
    }
    return mod ? v % mod : v;
}

/* A number in [lo, hi] from the next two bytes. */
static inline double takef(bytes *b, double lo, double hi)
{
    unsigned v = take(b, 0) | take(b, 0) << 8;
    return lo + (hi - lo) * (v / 65535.0);
}

#endif
