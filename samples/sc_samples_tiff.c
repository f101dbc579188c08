/* sc_samples_tiff.c -- TIFF stacks through libtiff: a multi-page file (one
 * page a slice), or a list of single-page files; gray pages of one size
 * and sample type, stripped or tiled, read a row (or a tile) at a time
 * into the caller's array as (page, row, column). */
#include "sc_samples_internal.h"

#include <tiffio.h>

#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

typedef struct sc__tiff {
    const char *const *paths; /* one a page, or NULL: the pages of s->name */
    size_t npaths;
} sc__tiff;

/* libtiff reports through process-wide handlers: the last error is kept
 * here for our message.  Two threads reading TIFFs at once may see each
 * other's text in a message (never more than this buffer). */
static char sc__tiff_msg[256];
static void sc__tiff_error(const char *module, const char *fmt, va_list ap)
{
    (void)module;
    vsnprintf(sc__tiff_msg, sizeof sc__tiff_msg, fmt, ap);
}
static void sc__tiff_quiet(const char *module, const char *fmt, va_list ap)
{
    (void)module, (void)fmt, (void)ap;
}

static void sc__tiff_handlers(void)
{
    TIFFSetErrorHandler(sc__tiff_error);
    TIFFSetWarningHandler(sc__tiff_quiet);
    sc__tiff_msg[0] = '\0';
}

/* The current page's size and type, checked: gray, one sample a pixel. */
static sc_status sc__tiff_page(sc_samples *s, TIFF *t, const char *name, uint32_t *w, uint32_t *h,
                               sc__dtype *type)
{
    uint16_t spp = 1, bps = 0, fmt = SAMPLEFORMAT_UINT;
    TIFFGetFieldDefaulted(t, TIFFTAG_SAMPLESPERPIXEL, &spp);
    TIFFGetFieldDefaulted(t, TIFFTAG_BITSPERSAMPLE, &bps);
    TIFFGetFieldDefaulted(t, TIFFTAG_SAMPLEFORMAT, &fmt);
    if (!TIFFGetField(t, TIFFTAG_IMAGEWIDTH, w) || !TIFFGetField(t, TIFFTAG_IMAGELENGTH, h))
        return sc_context_fail(s->ctx, SC_FORMAT, "%s: page without a size", name);
    if (spp != 1)
        return sc_context_fail(s->ctx, SC_FORMAT,
                               "%s: %u samples a pixel (colour?): gray pages only", name, spp);
    char kind = fmt == SAMPLEFORMAT_IEEEFP ? 'f' : fmt == SAMPLEFORMAT_INT ? 'i'
                : fmt == SAMPLEFORMAT_UINT ? 'u' : 0;
    if (!kind || (bps != 8 && bps != 16 && bps != 32 && bps != 64) || (kind == 'f' && bps == 8))
        return sc_context_fail(s->ctx, SC_FORMAT, "%s: %u-bit samples of format %u are not read",
                               name, bps, fmt);
    type->kind = kind;
    type->size = bps / 8;
    type->big = 0; /* libtiff hands out native order */
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
    type->big = type->size > 1;
#endif
    return SC_OK;
}

/* Read the current page into dst (row stride sr, column stride sc). */
static sc_status sc__tiff_read_page(sc_samples *s, TIFF *t, const char *name, double *dst,
                                    ptrdiff_t sr, ptrdiff_t sc)
{
    uint32_t w = (uint32_t)s->info.dims[2], h = (uint32_t)s->info.dims[1];
    if (TIFFIsTiled(t)) {
        uint32_t tw = 0, th = 0;
        TIFFGetField(t, TIFFTAG_TILEWIDTH, &tw);
        TIFFGetField(t, TIFFTAG_TILELENGTH, &th);
        tmsize_t ts = TIFFTileSize(t);
        unsigned char *buf = ts > 0 ? _TIFFmalloc(ts) : NULL;
        if (!buf || !tw || !th) {
            if (buf)
                _TIFFfree(buf);
            return sc_context_fail(s->ctx, SC_FORMAT, "%s: unreadable tiles", name);
        }
        for (uint32_t y = 0; y < h; y += th)
            for (uint32_t x = 0; x < w; x += tw) {
                if (TIFFReadTile(t, buf, x, y, 0, 0) < 0) {
                    _TIFFfree(buf);
                    return sc_context_fail(s->ctx, SC_FORMAT, "%s: tile (%u, %u): %s", name, x,
                                           y, sc__tiff_msg);
                }
                for (uint32_t r = 0; r < th && y + r < h; r++)
                    sc__dtype_convert(&s->type, buf + (size_t)r * tw * s->type.size,
                                      x + tw <= w ? tw : w - x, dst + (y + r) * sr + x * sc, sc);
            }
        _TIFFfree(buf);
        return SC_OK;
    }
    tmsize_t ls = TIFFScanlineSize(t);
    unsigned char *buf = ls > 0 ? _TIFFmalloc(ls) : NULL;
    if (!buf)
        return sc_context_fail(s->ctx, SC_FORMAT, "%s: unreadable rows", name);
    for (uint32_t y = 0; y < h; y++) {
        if (TIFFReadScanline(t, buf, y, 0) < 0) {
            _TIFFfree(buf);
            return sc_context_fail(s->ctx, SC_FORMAT, "%s: row %u: %s", name, y, sc__tiff_msg);
        }
        sc__dtype_convert(&s->type, buf, w, dst + y * sr, sc);
    }
    _TIFFfree(buf);
    return SC_OK;
}

static sc_status sc__tiff_read(sc_samples *s, double *dst, const ptrdiff_t st[3])
{
    sc__tiff *tf = s->impl;
    sc__tiff_handlers();
    if (!tf->paths) {
        TIFF *t = TIFFOpen(s->name, "r");
        if (!t)
            return sc_context_fail(s->ctx, SC_IO, "%s: cannot open: %s", s->name, sc__tiff_msg);
        sc_status r = SC_OK;
        for (int64_t p = 0; p < s->info.dims[0] && r == SC_OK; p++) {
            if (!TIFFSetDirectory(t, (tdir_t)p))
                r = sc_context_fail(s->ctx, SC_FORMAT, "%s: page %lld: %s", s->name,
                                    (long long)p, sc__tiff_msg);
            else
                r = sc__tiff_read_page(s, t, s->name, dst + p * st[0], st[1], st[2]);
        }
        TIFFClose(t);
        return r;
    }
    for (size_t p = 0; p < tf->npaths; p++) {
        TIFF *t = TIFFOpen(tf->paths[p], "r");
        if (!t)
            return sc_context_fail(s->ctx, SC_IO, "%s: cannot open: %s", tf->paths[p],
                                   sc__tiff_msg);
        sc_status r = sc__tiff_read_page(s, t, tf->paths[p], dst + (ptrdiff_t)p * st[0], st[1],
                                         st[2]);
        TIFFClose(t);
        if (r != SC_OK)
            return r;
    }
    return SC_OK;
}

static void sc__tiff_close(sc_samples *s) { free(s->impl); }

/* Every page (of one file, or the first of each slice) has the size and
 * type of the first. */
static sc_status sc__tiff_check(sc_samples *s, TIFF *t, const char *name, int first)
{
    uint32_t w, h;
    sc__dtype type;
    sc_status r = sc__tiff_page(s, t, name, &w, &h, &type);
    if (r != SC_OK)
        return r;
    if (first) {
        s->info.dims[1] = h;
        s->info.dims[2] = w;
        s->type = type;
    } else if (w != (uint32_t)s->info.dims[2] || h != (uint32_t)s->info.dims[1] ||
               type.kind != s->type.kind || type.size != s->type.size) {
        return sc_context_fail(s->ctx, SC_FORMAT,
                               "%s: a %ux%u page of %s, but the first is %lldx%lld of %s: all "
                               "slices must match",
                               name, w, h, sc__dtype_name(&type), (long long)s->info.dims[2],
                               (long long)s->info.dims[1], sc__dtype_name(&s->type));
    }
    return SC_OK;
}

sc_status sc__samples_open_tiff(sc_samples *s)
{
    sc__tiff *tf = calloc(1, sizeof *tf);
    if (!tf)
        return sc_context_fail(s->ctx, SC_OUT_OF_MEMORY, "%s: out of memory", s->name);
    s->impl = tf;
    s->close = sc__tiff_close;
    s->read = sc__tiff_read;
    s->info.format = "tiff";
    sc__samples_diagonal(NULL, s->info.affine);
    s->info.affine_source = "identity";
    sc__tiff_handlers();
    sc_status r = SC_OK;
    if (s->opts.nslices) {
        tf->paths = s->opts.slices;
        tf->npaths = s->opts.nslices;
        for (size_t p = 0; p < tf->npaths && r == SC_OK; p++) {
            TIFF *t = TIFFOpen(tf->paths[p], "r");
            if (!t)
                return sc_context_fail(s->ctx, SC_FORMAT, "%s: not a readable TIFF: %s",
                                       tf->paths[p], sc__tiff_msg);
            r = sc__tiff_check(s, t, tf->paths[p], p == 0);
            TIFFClose(t);
        }
        s->info.dims[0] = (int64_t)tf->npaths;
    } else {
        TIFF *t = TIFFOpen(s->name, "r");
        if (!t)
            return sc_context_fail(s->ctx, SC_FORMAT, "%s: not a readable TIFF: %s", s->name,
                                   sc__tiff_msg);
        int64_t pages = 0;
        do
            r = sc__tiff_check(s, t, s->name, pages++ == 0);
        while (r == SC_OK && TIFFReadDirectory(t));
        TIFFClose(t);
        s->info.dims[0] = pages;
    }
    if (r == SC_OK)
        s->info.dtype = sc__dtype_name(&s->type);
    return r;
}
