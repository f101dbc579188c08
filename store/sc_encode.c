/* sc_encode.c -- a brick's footprints quantized and encoded as a page
 * (layout in docs/store-format.md): the weights to bits with the dither,
 * the rows as varints.  A kernel source: compiled once per instruction
 * set (sc_cpu.h), each copy exporting its table; without contraction
 * (CMakeLists.txt), so that every copy rounds w / delta + dither alike and
 * writes the same bytes from the same weights. */
#include "sc_footprint.h"
#include "sc_store_internal.h"

#include "sc_cpu.h"

#include <math.h>
#include <string.h>

static int sc__hist_bin(uint64_t n)
{
    int b = 0;
    while (n && b < SC_STORE_HIST_BINS - 1) {
        n >>= 1;
        b++;
    }
    return b;
}

/* Slots a record stores: each row spans its first to last pixel. */
static uint64_t sc__record_slots(const sc__list *l)
{
    uint64_t nent = 0;
    for (size_t e = 0; e < l->n;) {
        size_t f = e;
        while (f + 1 < l->n && l->e[f + 1].row == l->e[e].row)
            f++;
        nent += (uint64_t)(l->e[f].col - l->e[e].col + 1);
        e = f + 1;
    }
    return nent;
}

/* Quantize and encode the brick's lists as page `id` (layout in
 * docs/store-format.md). */
static sc_status sc__encode_page_k(const sc__builder *bd, const sc_volume *vol, int32_t W,
                                   const sc_preprocess_opts *opts, double paper_bound,
                                   uint64_t id, const int32_t c0[3], const int32_t bn[3],
                                   sc__page_out *out)
{
    memset(out, 0, sizeof *out);
    const int bits = opts->bits, wide = bits > 8;
    const uint32_t qmax = (1u << bits) - 1;
    uint32_t ncoef = (uint32_t)bn[0] * (uint32_t)bn[1] * (uint32_t)bn[2];
    double maxw = 0;
    size_t bound = SC_STORE_PAGE_HEAD + 4 * ((size_t)ncoef + 1);
    for (uint32_t c = 0; c < ncoef; c++) {
        const sc__list *l = &bd->lists[c];
        for (size_t e = 0; e < l->n; e++)
            maxw = l->e[e].w > maxw ? l->e[e].w : maxw;
        /* 3 varints, 2 varints a row, and the slots (gaps within a row
         * are filled with zeros) */
        bound += 15;
        if (l->n)
            bound += 10 * (size_t)(l->e[l->n - 1].row - l->e[0].row + 1) +
                     ((size_t)sc__record_slots(l) << wide);
    }
    double C = paper_bound > 0 ? paper_bound : maxw;
    double delta = C > 0 ? C / qmax : 0;
    double inv = delta > 0 ? 1.0 / delta : 0;
    unsigned char *buf = sc__alloc(vol->ctx, bound);
    if (!buf)
        return SC_OUT_OF_MEMORY;
    sc__put_u32(buf, SC_STORE_PAGE_MAGIC);
    sc__put_u32(buf + 4, (uint32_t)id);
    sc__put_u32(buf + 8, ncoef);
    sc__put_u32(buf + 12, (uint32_t)(id >> 32));
    sc__put_f64(buf + 16, delta);
    unsigned char *offs = buf + SC_STORE_PAGE_HEAD;
    unsigned char *recs = offs + 4 * ((size_t)ncoef + 1), *p = recs;
    unsigned char rowbuf[16];
    for (uint32_t c = 0; c < ncoef; c++) {
        sc__put_u32(offs + 4 * c, (uint32_t)(p - recs));
        const sc__list *l = &bd->lists[c];
        out->hist[sc__hist_bin(l->n)]++;
        if (!l->n)
            continue;
        out->coefficients++;
        int32_t li = (int32_t)(c / ((uint32_t)bn[1] * bn[2]));
        int32_t lj = (int32_t)(c / (uint32_t)bn[2] % (uint32_t)bn[1]);
        int32_t lk = (int32_t)(c % (uint32_t)bn[2]);
        uint64_t coef = ((uint64_t)(c0[0] + li) * vol->n[1] + (uint64_t)(c0[1] + lj)) * vol->n[2] +
                        (uint64_t)(c0[2] + lk);
        int64_t r0 = l->e[0].row, r1 = l->e[l->n - 1].row;
        uint64_t nent = sc__record_slots(l);
        p = sc__put_varint(p, (uint64_t)r0);
        p = sc__put_varint(p, (uint64_t)(r1 - r0 + 1));
        p = sc__put_varint(p, nent);
        unsigned char *wp = p;
        unsigned char *rp = p + (nent << wide);
        int64_t prev_col = 0, cur_row = r0;
        for (size_t e = 0; e < l->n;) {
            int64_t r = l->e[e].row;
            for (; cur_row < r; cur_row++) { /* an empty row: no run */
                rp = sc__put_varint(rp, sc__zigzag(0));
                rp = sc__put_varint(rp, 0);
            }
            size_t f = e;
            while (f + 1 < l->n && l->e[f + 1].row == r)
                f++;
            int64_t col0 = l->e[e].col, col1 = l->e[f].col;
            unsigned char *q = sc__put_varint(rowbuf, sc__zigzag(col0 - prev_col));
            q = sc__put_varint(q, (uint64_t)(col1 - col0 + 1));
            memcpy(rp, rowbuf, (size_t)(q - rowbuf));
            rp += q - rowbuf;
            prev_col = col0;
            size_t x = e;
            for (int64_t col = col0; col <= col1; col++) {
                uint32_t qv = 0;
                if (x <= f && l->e[x].col == col) {
                    uint64_t pixel = (uint64_t)r * (uint64_t)W + (uint64_t)col;
                    double v = floor(l->e[x].w * inv + sc__dither(opts->seed, coef, pixel));
                    qv = v >= qmax ? qmax : (uint32_t)v;
                    x++;
                }
                if (wide) {
                    wp[0] = (unsigned char)qv;
                    wp[1] = (unsigned char)(qv >> 8);
                    wp += 2;
                } else {
                    *wp++ = (unsigned char)qv;
                }
            }
            cur_row = r + 1;
            e = f + 1;
        }
        out->entries += nent;
        out->weight_bytes += nent << wide;
        p = rp;
    }
    /* A page's size and its record offsets are 32-bit in the format. */
    if ((uint64_t)(p - buf) > sc__store_page_limit) {
        sc__free(vol->ctx, buf);
        out->size = (size_t)(p - buf);
        return SC_RANGE;
    }
    sc__put_u32(offs + 4 * ncoef, (uint32_t)(p - recs));
    out->buf = buf;
    out->size = (size_t)(p - buf);
    out->index_bytes = out->size - out->weight_bytes;
    out->delta = delta;
    out->maxw = maxw;
    return SC_OK;
}

const sc__encode_kernels SC__KERNEL_TABLE(sc__encode) = {sc__encode_page_k};
