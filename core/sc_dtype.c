/* sc_dtype.c -- see sc_dtype.h. */
#include "sc_dtype.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

int sc__dtype_from_numpy(const char *s, sc__dtype *t)
{
    char bo = s[0], kind = s[1], sz = s[2];
    if (bo != '<' && bo != '>' && bo != '=' && bo != '|')
        return 0;
    if (kind != 'f' && kind != 'i' && kind != 'u')
        return 0;
    int size = sz - '0';
    if (size != 1 && size != 2 && size != 4 && size != 8)
        return 0;
    if (kind == 'f' && size == 1)
        return 0;
    t->kind = kind;
    t->size = size;
    t->big = bo == '>' && size > 1;
    return 1;
}

int sc__dtype_from_name(const char *name, int big, sc__dtype *t)
{
    static const struct {
        const char *name;
        char kind;
        int size;
    } names[] = {{"int8", 'i', 1},    {"int16", 'i', 2},   {"int32", 'i', 4},
                 {"int64", 'i', 8},   {"uint8", 'u', 1},   {"uint16", 'u', 2},
                 {"uint32", 'u', 4},  {"uint64", 'u', 8},  {"float16", 'f', 2},
                 {"float32", 'f', 4}, {"float64", 'f', 8}};
    for (size_t k = 0; k < sizeof names / sizeof names[0]; k++)
        if (!strcmp(name, names[k].name)) {
            t->kind = names[k].kind;
            t->size = names[k].size;
            t->big = big && t->size > 1;
            return 1;
        }
    return 0;
}

const char *sc__dtype_name(const sc__dtype *t)
{
    static const char *const ints[9] = {0, "int8", "int16", 0, "int32", 0, 0, 0, "int64"};
    static const char *const uints[9] = {0, "uint8", "uint16", 0, "uint32", 0, 0, 0, "uint64"};
    static const char *const floats[9] = {0, 0, "float16", 0, "float32", 0, 0, 0, "float64"};
    const char *n = t->kind == 'i' ? ints[t->size] : t->kind == 'u' ? uints[t->size]
                                                                     : floats[t->size];
    return n ? n : "?";
}

/* IEEE binary16 to double, exactly (subnormals, infinities, NaN). */
static double sc__half(uint16_t h)
{
    int e = (h >> 10) & 31, m = h & 1023;
    double v = e == 0 ? ldexp(m, -24) : e == 31 ? (m ? NAN : INFINITY) : ldexp(m + 1024, e - 25);
    return h & 0x8000 ? -v : v;
}

/* The machine's byte order matches the file's: plain loads (the common
 * cases; a third of a fit's time went to the general path). */
static int sc__native(const sc__dtype *t)
{
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
    return t->big || t->size == 1;
#else
    return !t->big;
#endif
}

#define SC__NATIVE_LOOP(T)                                                    \
    for (size_t x = 0; x < n; x++, src += sizeof(T), out += stride) {         \
        T v_;                                                                 \
        memcpy(&v_, src, sizeof(T));                                          \
        *out = (double)v_;                                                    \
    }                                                                         \
    return

void sc__dtype_convert(const sc__dtype *t, const unsigned char *src, size_t n, double *out,
                       ptrdiff_t stride)
{
    if (sc__native(t)) {
        switch (t->kind == 'f' ? -t->size : t->kind == 'i' ? t->size : 10 + t->size) {
        case -4: SC__NATIVE_LOOP(float);
        case -8: SC__NATIVE_LOOP(double);
        case 1: SC__NATIVE_LOOP(int8_t);
        case 2: SC__NATIVE_LOOP(int16_t);
        case 4: SC__NATIVE_LOOP(int32_t);
        case 8: SC__NATIVE_LOOP(int64_t);
        case 11: SC__NATIVE_LOOP(uint8_t);
        case 12: SC__NATIVE_LOOP(uint16_t);
        case 14: SC__NATIVE_LOOP(uint32_t);
        case 18: SC__NATIVE_LOOP(uint64_t);
        default: break; /* float16: below */
        }
    }
    const int size = t->size;
    for (size_t x = 0; x < n; x++, src += size, out += stride) {
        uint64_t u = 0; /* the bits, little endian first */
        if (t->big)
            for (int k = 0; k < size; k++)
                u = u << 8 | src[k];
        else
            for (int k = size; k-- > 0;)
                u = u << 8 | src[k];
        double v;
        if (t->kind == 'f') {
            if (size == 2) {
                v = sc__half((uint16_t)u);
            } else if (size == 4) {
                uint32_t u32 = (uint32_t)u;
                float f;
                memcpy(&f, &u32, 4);
                v = f;
            } else {
                memcpy(&v, &u, 8);
            }
        } else if (t->kind == 'u') {
            v = (double)u;
        } else if (size < 8) { /* two's complement of size bytes */
            uint64_t sign = (uint64_t)1 << (8 * size - 1);
            v = u & sign ? -(double)((sign << 1) - u) : (double)u;
        } else {
            int64_t s;
            memcpy(&s, &u, 8);
            v = (double)s;
        }
        *out = v;
    }
}

int sc__read_array(sc__read_fn read, void *user, const sc__dtype *t, const int64_t dims[3],
                   int fortran, double *dst, const ptrdiff_t st[3], unsigned char *buf,
                   size_t bufsize)
{
    /* the file's fastest axis: runs along it are converted in one call */
    const int fast = fortran ? 0 : 2, mid = 1, slow = fortran ? 2 : 0;
    const int64_t n_fast = dims[fast], n_mid = dims[mid], n_slow = dims[slow];
    const size_t per = bufsize / (size_t)t->size;
    int64_t a = 0, b = 0, c = 0; /* slow, mid, fast index of the next element */
    while (a < n_slow) {
        size_t want = 0; /* elements for this buffer, up to what is left */
        {
            int64_t left = ((n_slow - a) * n_mid - b) * n_fast - c;
            want = (uint64_t)left < per ? (size_t)left : per;
        }
        if (read(user, buf, want * (size_t)t->size) != want * (size_t)t->size)
            return -1;
        const unsigned char *src = buf;
        size_t have = want;
        while (have > 0) {
            int64_t run = n_fast - c < (int64_t)have ? n_fast - c : (int64_t)have;
            int64_t idx[3];
            idx[slow] = a;
            idx[mid] = b;
            idx[fast] = c;
            sc__dtype_convert(t, src, (size_t)run,
                              dst + idx[0] * st[0] + idx[1] * st[1] + idx[2] * st[2], st[fast]);
            src += run * t->size;
            have -= (size_t)run;
            if ((c += run) == n_fast) {
                c = 0;
                if (++b == n_mid) {
                    b = 0;
                    a++;
                }
            }
        }
    }
    return 0;
}
