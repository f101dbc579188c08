/* sc_samples_flat.c -- the formats that are one array in a file: .npy
 * (its header says type, order and shape) and raw (the caller says). */
#include "sc_samples_internal.h"

#include "sc_file.h"
#include "sc_internal.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

typedef struct sc__flat {
    uint64_t offset; /* of the data */
    int fortran;
} sc__flat;

static size_t sc__fread(void *user, void *buf, size_t n) { return fread(buf, 1, n, user); }

static sc_status sc__flat_read(sc_samples *s, double *dst, const ptrdiff_t st[3])
{
    sc__flat *fl = s->impl;
    int err, fd = sc__open_regular(s->name, &err);
    FILE *f = fd >= 0 ? fdopen(fd, "rb") : NULL;
    if (!f) {
        if (fd >= 0)
            close(fd);
        return sc_context_fail(s->ctx, SC_IO, "%s: cannot open: %s", s->name, sc__file_error(err));
    }
    enum { BUF = 1 << 20 };
    unsigned char *buf = malloc(BUF);
    sc_status r = SC_OK;
    if (!buf)
        r = sc_context_fail(s->ctx, SC_OUT_OF_MEMORY, "%s: out of memory", s->name);
    else if (fseeko(f, (off_t)fl->offset, SEEK_SET) != 0 ||
             sc__read_array(sc__fread, f, &s->type, s->info.dims, fl->fortran, dst, st, buf, BUF))
        r = sc_context_fail(s->ctx, SC_IO, "%s: read error (truncated?)", s->name);
    free(buf);
    fclose(f);
    return r;
}

static void sc__flat_close(sc_samples *s) { free(s->impl); }

static sc_status sc__flat_setup(sc_samples *s, uint64_t offset, int fortran, const char *format)
{
    sc__flat *fl = calloc(1, sizeof *fl);
    if (!fl)
        return sc_context_fail(s->ctx, SC_OUT_OF_MEMORY, "%s: out of memory", s->name);
    fl->offset = offset;
    fl->fortran = fortran;
    s->impl = fl;
    s->read = sc__flat_read;
    s->close = sc__flat_close;
    s->info.format = format;
    s->info.dtype = sc__dtype_name(&s->type);
    sc__samples_diagonal(NULL, s->info.affine);
    s->info.affine_source = "identity";
    return SC_OK;
}

sc_status sc__samples_open_npy(sc_samples *s)
{
    sc__npy_info ni;
    sc_status st = sc__npy_inspect(s->ctx, s->name, &ni);
    if (st != SC_OK)
        return st;
    s->type = ni.type;
    memcpy(s->info.dims, ni.dims, sizeof ni.dims);
    return sc__flat_setup(s, ni.offset, ni.fortran, "npy");
}

sc_status sc__samples_open_raw(sc_samples *s)
{
    const sc_samples_opts *o = &s->opts;
    if (!o->dtype || !sc__dtype_from_name(o->dtype, o->big_endian, &s->type))
        return sc_context_fail(s->ctx, SC_INVALID_ARGUMENT,
                               "%s: raw data needs a dtype: int8..int64, uint8..uint64, "
                               "float16..float64 (got '%s')",
                               s->name, o->dtype ? o->dtype : "");
    uint64_t count = 1;
    for (int a = 0; a < 3; a++) {
        if (o->shape[a] < 1 || o->shape[a] > INT32_MAX)
            return sc_context_fail(s->ctx, SC_INVALID_ARGUMENT,
                                   "%s: raw data needs a shape of 3 positive sizes", s->name);
        count *= (uint64_t)o->shape[a];
        s->info.dims[a] = o->shape[a];
    }
    int err, fd = sc__open_regular(s->name, &err);
    if (fd < 0)
        return sc_context_fail(s->ctx, SC_IO, "%s: cannot open: %s", s->name, sc__file_error(err));
    struct stat sb;
    int ok = fstat(fd, &sb) == 0;
    close(fd);
    uint64_t want = count * (uint64_t)s->type.size;
    if (!ok || (uint64_t)sb.st_size != want)
        return sc_context_fail(s->ctx, SC_FORMAT,
                               "%s: %lld bytes, but a %lldx%lldx%lld array of %s is %llu bytes",
                               s->name, (long long)sb.st_size, (long long)o->shape[0],
                               (long long)o->shape[1], (long long)o->shape[2],
                               sc__dtype_name(&s->type), (unsigned long long)want);
    return sc__flat_setup(s, 0, o->fortran, "raw");
}
