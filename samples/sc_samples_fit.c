/* sc_samples_fit.c -- a sampled volume fitted straight into a .npy of
 * coefficients: the file's temporary is sized and memory-mapped, the
 * samples are read into the mesh in it and filtered in place, then it is
 * renamed into place.  The process holds the mesh (the mapped pages) and a
 * read buffer, never a second copy of the data. */
#define _DEFAULT_SOURCE 1 /* MAP_SHARED etc. under -std=c99 */
#include "sc_samples_internal.h"

#include "sc_file.h"
#include "sc_internal.h"

#include <errno.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

sc_status sc_samples_fit_npy(sc_samples *s, const sc_fit_opts *opts, const char *path,
                             sc_fit_layout *L)
{
    sc_context *ctx = s->ctx;
    sc_fit_opts defaults;
    if (!opts) {
        sc_fit_opts_init(&defaults);
        opts = &defaults;
    }
    int32_t n[3];
    for (int a = 0; a < 3; a++) {
        if (s->info.dims[a] > INT32_MAX - 2)
            return sc_context_fail(ctx, SC_RANGE, "%s: %lld samples on axis %d is too many",
                                   s->name, (long long)s->info.dims[a], a);
        n[a] = (int32_t)s->info.dims[a];
    }
    sc_status st = sc_fit_layout_make(ctx, n, opts->order, L);
    if (st != SC_OK)
        return st;
    int64_t dims[3] = {L->dims[0], L->dims[1], L->dims[2]};
    unsigned char head[256];
    int big = 0;
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
    big = 1; /* the mapped doubles are the machine's */
#endif
    size_t hlen = sc__npy_header_make(head, sizeof head, 3, dims, big);
    size_t count = (size_t)dims[0] * (size_t)dims[1] * (size_t)dims[2];
    size_t total = hlen + 8 * count;
    sc_outfile out;
    int err = sc__outfile_create(path, &out);
    if (err)
        return sc_context_fail(ctx, SC_IO, "%s: cannot create a temporary file beside it: %s",
                               path, strerror(err));
    void *map = MAP_FAILED;
    if (ftruncate(out.fd, (off_t)total) != 0 || pwrite(out.fd, head, hlen, 0) != (ssize_t)hlen) {
        st = sc_context_fail(ctx, SC_IO, "%s: cannot size the output (%zu bytes): %s", path,
                             total, strerror(errno));
    } else if ((map = mmap(NULL, total, PROT_READ | PROT_WRITE, MAP_SHARED, out.fd, 0)) ==
               MAP_FAILED) {
        st = sc_context_fail(ctx, SC_IO, "%s: cannot map the output: %s", path, strerror(errno));
    } else {
        double *mesh = (double *)((unsigned char *)map + hlen);
        const ptrdiff_t stride[3] = {(ptrdiff_t)dims[1] * dims[2], (ptrdiff_t)dims[2], 1};
        double *first = mesh + L->pad[0] * stride[0] + L->pad[1] * stride[1] + L->pad[2];
        if ((st = sc_samples_read(s, first, stride)) == SC_OK)
            st = sc_fit_inplace(ctx, mesh, L, opts);
    }
    if (map != MAP_FAILED && munmap(map, total) != 0 && st == SC_OK)
        st = sc_context_fail(ctx, SC_IO, "%s: %s", path, strerror(errno));
    if (st != SC_OK) {
        sc__outfile_abort(&out);
        return st;
    }
    if ((err = sc__outfile_commit(path, &out)) != 0)
        return sc_context_fail(ctx, SC_IO, "%s: cannot write into place: %s", path, strerror(err));
    return SC_OK;
}
