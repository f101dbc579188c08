/* fuzz_mem_io.h -- a read-only in-memory file as an sc_io, for the store
 * harnesses: reads past the end fail as they would on a real file. */
#ifndef FUZZ_MEM_IO_H
#define FUZZ_MEM_IO_H

#include "splinecast_store.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

typedef struct fuzz_mem {
    unsigned char *buf;
    size_t len;
} fuzz_mem;
static fuzz_mem fuzz_file;

static int fuzz_m_open(void *u, const char *p, int mode, void **f)
{
    (void)u, (void)p;
    if (mode != SC_IO_READ)
        return EROFS;
    *f = &fuzz_file;
    return 0;
}
static int fuzz_m_read(void *f, void *b, size_t n, uint64_t off)
{
    fuzz_mem *m = f;
    if (off > m->len || m->len - off < n)
        return EIO;
    memcpy(b, m->buf + off, n);
    return 0;
}
static int fuzz_m_size(void *f, uint64_t *s)
{
    *s = ((fuzz_mem *)f)->len;
    return 0;
}
static int fuzz_m_close(void *f)
{
    (void)f;
    return 0;
}
static const sc_io FUZZ_MEM_IO = {SC_IO_VERSION,NULL,         fuzz_m_open,  fuzz_m_read, NULL, fuzz_m_size,
                                  NULL,         fuzz_m_close, NULL,        NULL};

/* Read every page of s once, through a full render with zero coefficients
 * (small stores only: fuzzing must not allocate gigabytes). */
static inline void fuzz_render_store(sc_context *ctx, sc_store *s)
{
    sc_store_info in;
    sc_store_get_info(s, &in);
    size_t n = (size_t)in.dims[0] * in.dims[1] * in.dims[2];
    size_t px = (size_t)in.camera.width * in.camera.height;
    if (n > 1u << 16 || px > 1u << 16)
        return;
    double *P = calloc(n, sizeof *P);
    sc_image *img = NULL;
    if (P && sc_image_create(ctx, in.camera.width, in.camera.height, &img) == SC_OK)
        sc_store_render(s, P, 1, img);
    sc_image_destroy(img);
    free(P);
}

#endif
