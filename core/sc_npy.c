/* sc_npy.c -- NumPy .npy files: 3-D arrays of any numeric type (either
 * byte order, C or Fortran order) in, float64 out.
 * Format: "\x93NUMPY", major, minor, header length (u16 for 1.x, u32 for
 * 2.x/3.x, little endian), a Python dict literal, then the raw data. */
#include "sc_dtype.h"
#include "sc_file.h"
#include "sc_internal.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define SC__NPY_MAX_HEADER 65536

/* Find the value after 'key': in the header dict; NULL if absent. */
static const char *sc__npy_key(const char *h, size_t n, const char *key)
{
    size_t kl = strlen(key);
    for (size_t i = 0; i + kl + 2 <= n; i++) {
        if ((h[i] == '\'' || h[i] == '"') && memcmp(h + i + 1, key, kl) == 0 &&
            h[i + 1 + kl] == h[i]) {
            size_t j = i + kl + 2;
            while (j < n && (h[j] == ' ' || h[j] == '\t'))
                j++;
            if (j >= n || h[j] != ':')
                return NULL;
            j++;
            while (j < n && (h[j] == ' ' || h[j] == '\t'))
                j++;
            return j < n ? h + j : NULL;
        }
    }
    return NULL;
}

/* What the header says: where the data starts, its type, the shape. */
typedef struct sc__npy_hdr {
    size_t offset, item, count;
    sc__dtype type;
    int fortran;
    int64_t dims[3];
    int channels; /* a 4-D array's last dimension; 0 for 3-D */
} sc__npy_hdr;

/* Parse the header from the first avail bytes of a file of size bytes
 * (avail <= size), checking the data length against size.  channels 0:
 * a 3-D array; else a 4-D one whose last dimension is channels. */
static sc_status sc__npy_header_of(sc_context *ctx, const char *name, const unsigned char *b,
                                   size_t avail, size_t size, int channels, sc__npy_hdr *hd)
{
    if (avail < 10 || size < 10 || memcmp(b, "\x93NUMPY", 6) != 0)
        return sc__fail(ctx, SC_FORMAT, "%s: not a .npy file (bad magic)", name);
    int major = b[6];
    size_t hl, off;
    if (major == 1) {
        hl = b[8] | (size_t)b[9] << 8;
        off = 10;
    } else if (major == 2 || major == 3) {
        if (avail < 12 || size < 12)
            return sc__fail(ctx, SC_FORMAT, "%s: truncated header", name);
        hl = b[8] | (size_t)b[9] << 8 | (size_t)b[10] << 16 | (size_t)b[11] << 24;
        off = 12;
    } else {
        return sc__fail(ctx, SC_FORMAT, "%s: unsupported .npy format version %d.%d", name, major,
                        b[7]);
    }
    if (hl > SC__NPY_MAX_HEADER || hl > size - off || hl > avail - off)
        return sc__fail(ctx, SC_FORMAT, "%s: header length %zu exceeds the file", name, hl);
    const char *h = (const char *)b + off;
    if (memchr(h, '\0', hl))
        return sc__fail(ctx, SC_FORMAT, "%s: NUL byte in the header at byte %zu", name,
                        off + (size_t)((const char *)memchr(h, '\0', hl) - h));
    /* A key given twice: NumPy's literal_eval keeps the last, this reader
     * the first; refuse rather than guess. */
    static const char *const keys[3] = {"descr", "fortran_order", "shape"};
    for (int k = 0; k < 3; k++) {
        const char *first = sc__npy_key(h, hl, keys[k]);
        if (first && sc__npy_key(first, hl - (size_t)(first - h), keys[k]))
            return sc__fail(ctx, SC_FORMAT, "%s: header gives '%s' twice", name, keys[k]);
    }
    const char *v = sc__npy_key(h, hl, "descr");
    if (!v || (v[0] != '\'' && v[0] != '"') || (size_t)(v - h) + 5 > hl || v[4] != v[0])
        return sc__fail(ctx, SC_FORMAT, "%s: header has no readable 'descr'", name);
    sc__dtype type;
    if (!sc__dtype_from_numpy(v + 1, &type))
        return sc__fail(ctx, SC_FORMAT,
                        "%s: dtype '%c%c%c' is not a number type (int8..int64, uint8..uint64, "
                        "float16..float64)",
                        name, v[1], v[2], v[3]);
    size_t item = (size_t)type.size;
    v = sc__npy_key(h, hl, "fortran_order");
    if (!v)
        return sc__fail(ctx, SC_FORMAT, "%s: header has no 'fortran_order'", name);
    int fortran;
    if ((size_t)(v - h) + 4 <= hl && memcmp(v, "True", 4) == 0)
        fortran = 1;
    else if ((size_t)(v - h) + 5 <= hl && memcmp(v, "False", 5) == 0)
        fortran = 0;
    else
        return sc__fail(ctx, SC_FORMAT, "%s: unreadable 'fortran_order'", name);
    v = sc__npy_key(h, hl, "shape");
    if (!v || *v != '(')
        return sc__fail(ctx, SC_FORMAT, "%s: header has no readable 'shape'", name);
    const char *end = h + hl;
    const char *p = v + 1;
    int nd = 0;
    int64_t shape[8];
    for (;;) {
        while (p < end && (*p == ' ' || *p == ','))
            p++;
        if (p >= end)
            return sc__fail(ctx, SC_FORMAT, "%s: unterminated 'shape'", name);
        if (*p == ')')
            break;
        if (*p < '0' || *p > '9')
            return sc__fail(ctx, SC_FORMAT, "%s: bad character in 'shape'", name);
        int64_t x = 0;
        while (p < end && *p >= '0' && *p <= '9') {
            if (x > (INT64_MAX - 9) / 10)
                return sc__fail(ctx, SC_FORMAT, "%s: dimension too large in 'shape'", name);
            x = x * 10 + (*p - '0');
            p++;
        }
        if (nd >= 8)
            return sc__fail(ctx, SC_FORMAT, "%s: too many dimensions", name);
        shape[nd++] = x;
    }
    if (nd != (channels ? 4 : 3) || (channels && shape[3] != channels)) {
        char buf[160];
        int w = snprintf(buf, sizeof buf, "(");
        for (int i = 0; i < nd && w < 120; i++)
            w += snprintf(buf + w, sizeof buf - w, i ? ", %lld" : "%lld", (long long)shape[i]);
        snprintf(buf + w, sizeof buf - w, nd == 1 ? ",)" : ")");
        if (channels)
            return sc__fail(ctx, SC_FORMAT, "%s: shape %s is not 4-D with a last dimension of %d",
                            name, buf, channels);
        return sc__fail(ctx, SC_FORMAT, "%s: shape %s is not 3-D", name, buf);
    }
    size_t count = channels ? (size_t)channels : 1;
    for (int i = 0; i < 3; i++) {
        if (shape[i] <= 0)
            return sc__fail(ctx, SC_FORMAT, "%s: shape has an empty dimension", name);
        if (shape[i] > INT32_MAX || !sc__mul_size(count, (size_t)shape[i], &count))
            return sc__fail(ctx, SC_RANGE, "%s: shape is too large", name);
        hd->dims[i] = shape[i];
    }
    size_t nbytes;
    if (!sc__mul_size(count, item, &nbytes) || count > SIZE_MAX / sizeof(double))
        return sc__fail(ctx, SC_RANGE, "%s: array is too large", name);
    size_t have = size - off - hl;
    if (have < nbytes)
        return sc__fail(ctx, SC_FORMAT, "%s: truncated: %zu data bytes, %zu expected", name, have,
                        nbytes);
    if (have > nbytes)
        return sc__fail(ctx, SC_FORMAT, "%s: %zu trailing bytes after the data", name,
                        have - nbytes);
    hd->offset = off + hl;
    hd->item = item;
    hd->type = type;
    hd->fortran = fortran;
    hd->count = count;
    hd->channels = channels;
    return SC_OK;
}

static sc_status sc__npy_header(sc_context *ctx, const char *name, const unsigned char *b,
                                size_t avail, size_t size, sc__npy_hdr *hd)
{
    return sc__npy_header_of(ctx, name, b, avail, size, 0, hd);
}

/* Reading from memory (sc_npy_parse) or a stream, for sc__read_array. */
typedef struct sc__mem_reader {
    const unsigned char *p;
    size_t left;
} sc__mem_reader;

static size_t sc__mem_read(void *user, void *buf, size_t n)
{
    sc__mem_reader *m = user;
    n = n < m->left ? n : m->left;
    memcpy(buf, m->p, n);
    m->p += n;
    m->left -= n;
    return n;
}

static size_t sc__file_read(void *user, void *buf, size_t n) { return fread(buf, 1, n, user); }

/* The array in C order: element (i, j, k) at (i n1 + j) n2 + k. */
static void sc__npy_strides(const sc__npy_hdr *hd, ptrdiff_t st[3])
{
    st[2] = 1;
    st[1] = (ptrdiff_t)hd->dims[2];
    st[0] = (ptrdiff_t)(hd->dims[1] * hd->dims[2]);
}

sc_status sc_npy_parse(sc_context *ctx, const char *name, const void *bytes, size_t size,
                       double **data, int64_t dims[3])
{
    if (!data || !dims)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "%s: NULL output", name);
    *data = NULL;
    sc__npy_hdr hd;
    sc_status st = sc__npy_header(ctx, name, bytes, size, size, &hd);
    if (st != SC_OK)
        return st;
    double *out = sc__alloc(ctx, hd.count * sizeof(double));
    unsigned char buf[4096];
    if (!out)
        return SC_OUT_OF_MEMORY;
    sc__mem_reader m = {(const unsigned char *)bytes + hd.offset, size - hd.offset};
    ptrdiff_t st3[3];
    sc__npy_strides(&hd, st3);
    sc__read_array(sc__mem_read, &m, &hd.type, hd.dims, hd.fortran, out, st3, buf, sizeof buf);
    memcpy(dims, hd.dims, sizeof hd.dims);
    *data = out;
    return SC_OK;
}

sc_status sc__npy_inspect(sc_context *ctx, const char *path, sc__npy_info *out)
{
    int err, fd = sc__open_regular(path, &err);
    if (fd < 0)
        return sc__fail(ctx, SC_IO, "%s: cannot open: %s", path, sc__file_error(err));
    struct stat sb;
    unsigned char *buf = NULL;
    sc_status st = SC_OK;
    if (fstat(fd, &sb) != 0) {
        st = sc__fail(ctx, SC_IO, "%s: cannot stat: %s", path, strerror(errno));
    } else {
        size_t size = (size_t)sb.st_size;
        size_t first = size < 12 + SC__NPY_MAX_HEADER ? size : 12 + SC__NPY_MAX_HEADER;
        buf = sc__alloc(ctx, first ? first : 1);
        sc__npy_hdr hd;
        memset(&hd, 0, sizeof hd);
        if (!buf)
            st = SC_OUT_OF_MEMORY;
        else if (pread(fd, buf, first, 0) != (ssize_t)first)
            st = sc__fail(ctx, SC_IO, "%s: read error", path);
        else if ((st = sc__npy_header(ctx, path, buf, first, size, &hd)) == SC_OK) {
            out->type = hd.type;
            out->fortran = hd.fortran;
            memcpy(out->dims, hd.dims, sizeof hd.dims);
            out->offset = hd.offset;
        }
    }
    sc__free(ctx, buf);
    close(fd);
    return st;
}

/* The data after the header: a 3-D array in C order; a 4-D one as
 * channel planes (channel c's (i, j, k) at c N + (i n1 + j) n2 + k).  In
 * C order a 4-D array is the 3-D one (n0 n1, n2, channels) with strides
 * (n2, 1, N); in Fortran order each channel is a 3-D Fortran array after
 * the one before.  0, or -1 on a short read. */
static int sc__npy_data(sc__read_fn read, void *user, const sc__npy_hdr *hd, double *out,
                        unsigned char *buf, size_t bufsize)
{
    ptrdiff_t st3[3];
    sc__npy_strides(hd, st3);
    if (!hd->channels)
        return sc__read_array(read, user, &hd->type, hd->dims, hd->fortran, out, st3, buf,
                              bufsize);
    size_t N = (size_t)(hd->dims[0] * hd->dims[1] * hd->dims[2]);
    if (hd->fortran) {
        for (int c = 0; c < hd->channels; c++)
            if (sc__read_array(read, user, &hd->type, hd->dims, 1, out + c * N, st3, buf,
                               bufsize) != 0)
                return -1;
        return 0;
    }
    int64_t d[3] = {hd->dims[0] * hd->dims[1], hd->dims[2], hd->channels};
    ptrdiff_t st[3] = {(ptrdiff_t)hd->dims[2], 1, (ptrdiff_t)N};
    return sc__read_array(read, user, &hd->type, d, 0, out, st, buf, bufsize);
}

/* Reads the header, then the data in chunks straight into the result: the
 * peak is the array plus one chunk, not twice the file. */
static sc_status sc__npy_load(sc_context *ctx, const char *path, int channels, double **data,
                              int64_t dims[3])
{
    if (!path)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "npy: path is NULL");
    if (!data || !dims)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "%s: NULL output", path);
    *data = NULL;
    int err, fd = sc__open_regular(path, &err);
    if (fd < 0)
        return sc__fail(ctx, SC_IO, "%s: cannot open: %s", path,
                        sc__file_error(err));
    FILE *f = fdopen(fd, "rb");
    struct stat sb;
    if (!f || fstat(fd, &sb) != 0) {
        int e = errno;
        if (f)
            fclose(f);
        else
            close(fd);
        return sc__fail(ctx, SC_IO, "%s: cannot open: %s", path, strerror(e));
    }
    size_t size = (size_t)sb.st_size;
    enum { CHUNK = 1 << 20 };
    size_t first = size < 12 + SC__NPY_MAX_HEADER ? size : 12 + SC__NPY_MAX_HEADER;
    unsigned char *buf = sc__alloc(ctx, first > CHUNK ? first : CHUNK);
    if (!buf) {
        fclose(f);
        return SC_OUT_OF_MEMORY;
    }
    sc_status st = SC_OK;
    double *out = NULL;
    sc__npy_hdr hd;
    memset(&hd, 0, sizeof hd);
    if (fread(buf, 1, first, f) != first)
        st = sc__fail(ctx, SC_IO, "%s: read error", path);
    else if ((st = sc__npy_header_of(ctx, path, buf, first, size, channels, &hd)) == SC_OK &&
             !(out = sc__alloc(ctx, hd.count * sizeof(double))))
        st = SC_OUT_OF_MEMORY;
    if (st == SC_OK && fseek(f, (long)hd.offset, SEEK_SET) != 0)
        st = sc__fail(ctx, SC_IO, "%s: seek error", path);
    if (st == SC_OK && sc__npy_data(sc__file_read, f, &hd, out, buf, CHUNK) != 0)
        st = sc__fail(ctx, SC_IO, "%s: read error", path);
    fclose(f);
    sc__free(ctx, buf);
    if (st != SC_OK) {
        sc__free(ctx, out);
        return st;
    }
    memcpy(dims, hd.dims, sizeof hd.dims);
    *data = out;
    return SC_OK;
}

sc_status sc_npy_read(sc_context *ctx, const char *path, double **data, int64_t dims[3])
{
    return sc__npy_load(ctx, path, 0, data, dims);
}

sc_status sc_npy_read_channels(sc_context *ctx, const char *path, int channels, double **data,
                               int64_t dims[3])
{
    if (channels < 1 || channels > 64)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "%s: channels %d: 1..64", path ? path : "npy",
                        channels);
    return sc__npy_load(ctx, path, channels, data, dims);
}

static int sc__write_all(int fd, const void *p, size_t n)
{
    const char *c = p;
    while (n > 0) {
        ssize_t w = write(fd, c, n);
        if (w < 0) {
            if (errno == EINTR)
                continue;
            return -1;
        }
        c += w;
        n -= (size_t)w;
    }
    return 0;
}

size_t sc__npy_header_make(unsigned char *out, size_t cap, int ndim, const int64_t *dims,
                           int big)
{
    char shape[128];
    int w = 0;
    for (int i = 0; i < ndim; i++)
        w += snprintf(shape + w, sizeof shape - w, i ? ", %lld" : "%lld", (long long)dims[i]);
    if (ndim == 1)
        snprintf(shape + w, sizeof shape - w, ",");
    char header[256];
    int hl = snprintf(header, sizeof header,
                      "{'descr': '%cf8', 'fortran_order': False, 'shape': (%s), }",
                      big ? '>' : '<', shape);
    int total = 10 + hl + 1;
    int pad = (64 - total % 64) % 64; /* the data 64-byte aligned */
    memset(header + hl, ' ', (size_t)pad);
    header[hl + pad] = '\n';
    hl += pad + 1;
    if ((size_t)hl + 10 > cap)
        return 0;
    unsigned char pre[10] = {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0, (unsigned char)(hl & 0xff),
                             (unsigned char)(hl >> 8)};
    memcpy(out, pre, 10);
    memcpy(out + 10, header, (size_t)hl);
    return (size_t)hl + 10;
}

sc_status sc_npy_write(sc_context *ctx, const char *path, const double *data, int ndim,
                       const int64_t *dims)
{
    if (!path || !data || !dims || ndim < 1 || ndim > 3)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "npy write: bad arguments");
    size_t count = 1;
    for (int i = 0; i < ndim; i++)
        if (dims[i] < 0 || !sc__mul_size(count, (size_t)dims[i], &count))
            return sc__fail(ctx, SC_RANGE, "npy write: bad shape");
    unsigned char head[256];
    size_t hlen = sc__npy_header_make(head, sizeof head, ndim, dims, 0);
    sc_outfile out;
    int err = sc__outfile_create(path, &out);
    if (err)
        return sc__fail(ctx, SC_IO, "%s: cannot create a temporary file beside it: %s", path,
                        strerror(err));
    int fd = out.fd;
    int bad = !hlen || sc__write_all(fd, head, hlen);
    /* Values go out little endian whatever the host. */
    unsigned char chunk[8192];
    size_t x = 0;
    while (!bad && x < count) {
        size_t k = 0;
        for (; k < sizeof chunk / 8 && x < count; k++, x++) {
            uint64_t u;
            memcpy(&u, &data[x], 8);
            for (int byte = 0; byte < 8; byte++)
                chunk[8 * k + byte] = (unsigned char)(u >> (8 * byte));
        }
        bad = sc__write_all(fd, chunk, 8 * k);
    }
    if (bad) {
        err = errno ? errno : EIO;
        sc__outfile_abort(&out);
    } else {
        err = sc__outfile_commit(path, &out);
    }
    if (err)
        return sc__fail(ctx, SC_IO, "%s: write failed: %s", path, strerror(err));
    return SC_OK;
}

sc_status sc_npy_shape(sc_context *ctx, const char *path, int64_t dims[3])
{
    sc__npy_info ni;
    sc_status st = sc__npy_inspect(ctx, path, &ni);
    if (st == SC_OK)
        memcpy(dims, ni.dims, sizeof ni.dims);
    return st;
}
