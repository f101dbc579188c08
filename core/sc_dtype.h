/* sc_dtype.h -- numeric element types of sample and coefficient files
 * (.npy, raw, NIfTI, TIFF) and their conversion to double.  Internal. */
#ifndef SC_DTYPE_H
#define SC_DTYPE_H

#include <stddef.h>
#include <stdint.h>

typedef struct sc__dtype {
    char kind; /* 'f' float, 'i' signed, 'u' unsigned integer */
    int size;  /* bytes: 1, 2, 4, 8 (floats 2, 4, 8) */
    int big;   /* stored big-endian */
} sc__dtype;

/* From a NumPy type string such as "<i2", "|u1", ">f4" (3 characters
 * read); 0 if not a supported numeric type. */
int sc__dtype_from_numpy(const char *s, sc__dtype *t);
/* From a name: int8..int64, uint8..uint64, float16, float32, float64 and
 * the endianness; 0 if unknown. */
int sc__dtype_from_name(const char *name, int big, sc__dtype *t);
/* "int16", "float32", ... */
const char *sc__dtype_name(const sc__dtype *t);
/* n elements of t at src into out[0], out[stride], ... (doubles; 64-bit
 * integers beyond 2^53 round to the nearest double). */
void sc__dtype_convert(const sc__dtype *t, const unsigned char *src, size_t n, double *out,
                       ptrdiff_t stride);

/* Reads up to n bytes into buf; returns how many it read. */
typedef size_t (*sc__read_fn)(void *user, void *buf, size_t n);

/* Read a dims[0] x dims[1] x dims[2] array of t, stored in C order (or
 * Fortran order: the first index fastest), element (i, j, k) into
 * dst[i st[0] + j st[1] + k st[2]], through buf (bufsize bytes, at least
 * one element).  0, or -1 on a short read. */
int sc__read_array(sc__read_fn read, void *user, const sc__dtype *t, const int64_t dims[3],
                   int fortran, double *dst, const ptrdiff_t st[3], unsigned char *buf,
                   size_t bufsize);

#endif
