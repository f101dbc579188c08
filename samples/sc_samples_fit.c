/* sc_samples_fit.c -- a sampled volume fitted straight into a .npy of
 * coefficients.  The mesh is one anonymous mapping (transparent huge pages
 * where the kernel has them: faulting in and zeroing 4 KB file pages one
 * at a time cost a third of a 256^3 fit), the samples are read into it and
 * filtered in place, then it is written to the file's temporary and the
 * temporary renamed into place.  The process holds the mesh and a read
 * buffer, never a second copy of the data. */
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
    sc_fit_opts_init(&defaults);
    sc_status opts_st = sc__opts_take(ctx, "fit options", opts, &defaults, sizeof defaults);
    if (opts_st != SC_OK)
        return opts_st;
    opts = &defaults;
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
    sc_outfile out;
    int err = sc__outfile_create(path, &out);
    if (err)
        return sc_context_fail(ctx, SC_IO, "%s: cannot create a temporary file beside it: %s",
                               path, strerror(err));
    void *map = mmap(NULL, 8 * count, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1,
                     0);
    if (map == MAP_FAILED) {
        st = sc_context_fail(ctx, SC_OUT_OF_MEMORY, "%s: no memory for a %dx%dx%d mesh (%zu MB)",
                             path, L->dims[0], L->dims[1], L->dims[2], 8 * count >> 20);
    } else {
#ifdef MADV_HUGEPAGE
        madvise(map, 8 * count, MADV_HUGEPAGE);
#endif
        double *mesh = map;
        const ptrdiff_t stride[3] = {(ptrdiff_t)dims[1] * dims[2], (ptrdiff_t)dims[2], 1};
        double *first = mesh + L->pad[0] * stride[0] + L->pad[1] * stride[1] + L->pad[2];
        if ((st = sc_samples_read(s, first, stride)) == SC_OK)
            st = sc__fit_inplace(ctx, mesh, L, opts, 0); /* read checked every sample */
        /* the file: the header, then the mesh, written in large pieces */
        const unsigned char *p = map;
        size_t left = 8 * count;
        uint64_t off = 0;
        if (st == SC_OK && pwrite(out.fd, head, hlen, 0) != (ssize_t)hlen)
            st = sc_context_fail(ctx, SC_IO, "%s: write failed: %s", path, strerror(errno));
        off = hlen;
        while (st == SC_OK && left > 0) {
            size_t n = left < ((size_t)1 << 26) ? left : (size_t)1 << 26;
            ssize_t w = pwrite(out.fd, p, n, (off_t)off);
            if (w < 0 && errno == EINTR)
                continue;
            if (w <= 0) {
                st = sc_context_fail(ctx, SC_IO, "%s: write failed: %s", path,
                                     w < 0 ? strerror(errno) : "no space");
                break;
            }
            p += w;
            off += (uint64_t)w;
            left -= (size_t)w;
        }
        munmap(map, 8 * count);
    }
    if (st != SC_OK) {
        sc__outfile_abort(&out);
        return st;
    }
    if ((err = sc__outfile_commit(path, &out)) != 0)
        return sc_context_fail(ctx, SC_IO, "%s: cannot write into place: %s", path, strerror(err));
    return SC_OK;
}
