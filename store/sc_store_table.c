/* sc_store_table.c -- the table section of a table store
 * (docs/store-format.md, Table stores): its bytes, and the checks a reader
 * makes before it believes them. */
#include "sc_store_internal.h"

#include "sc_footprint.h"
#include "sc_fptable.h"

#include <math.h>
#include <string.h>

#define SC__TABLE_MAGIC 0x54464353u /* "SCFT" */
#define SC__TABLE_HEAD 64u

uint64_t sc__fptable_bytes(const sc__fptable *t)
{
    uint64_t nodes = t->kind == SC__FPT_GRID
                         ? (uint64_t)t->s * t->s * (uint64_t)t->NX * (uint64_t)t->NY
                         : 0;
    return SC__TABLE_HEAD + 8 * nodes + 4;
}

unsigned char *sc__fptable_encode(sc_context *ctx, const sc__fptable *t, uint64_t *bytes)
{
    uint64_t n = sc__fptable_bytes(t);
    unsigned char *b = sc__calloc(ctx, (size_t)n, 1);
    if (!b)
        return NULL;
    sc__put_u32(b, SC__TABLE_MAGIC);
    sc__put_u32(b + 4, (uint32_t)t->kind);
    sc__put_u32(b + 8, (uint32_t)t->s);
    sc__put_u32(b + 12, (uint32_t)t->taps);
    const int32_t ints[6] = {t->N[0], t->N[1], t->X0, t->Y0, t->NX, t->NY};
    for (int k = 0; k < 6; k++)
        sc__put_u32(b + 16 + 4 * k, (uint32_t)ints[k]);
    sc__put_f64(b + 40, t->fmax);
    sc__put_f64(b + 48, t->err_max);
    sc__put_f64(b + 56, t->err_rms);
    uint64_t nodes = (n - SC__TABLE_HEAD - 4) / 8;
    for (uint64_t k = 0; k < nodes; k++)
        sc__put_f64(b + SC__TABLE_HEAD + 8 * k, t->planes[k]);
    sc__put_u32(b + n - 4, sc__crc32c(0, b, (size_t)n - 4));
    *bytes = n;
    return b;
}

#define SC__BAD(...) sc__fail(ctx, SC_FORMAT, __VA_ARGS__)

/* The table at [off, off + n) of the store's file, checked against geom
 * (the table the store's own view has, without its nodes): the same kind,
 * node count and extent, finite non-negative nodes, finite measures, and
 * its checksum.  On success geom takes the nodes and measures. */
sc_status sc__fptable_load(sc_store *s, const char *path, uint64_t off, uint64_t n,
                           sc__fptable *geom)
{
    sc_context *ctx = s->ctx;
    if (n != sc__fptable_bytes(geom))
        return SC__BAD("store: '%s' has a footprint table of %llu bytes; its view's takes %llu",
                       path, (unsigned long long)n, (unsigned long long)sc__fptable_bytes(geom));
    unsigned char *b = sc__alloc(ctx, (size_t)n);
    if (!b)
        return SC_OUT_OF_MEMORY;
    int rc = s->io->read_at(s->file, b, (size_t)n, off);
    sc_status st = SC_OK;
    if (rc)
        st = sc__fail(ctx, SC_IO, "store '%s': reading the footprint table (%llu bytes at %llu): %s",
                      path, (unsigned long long)n, (unsigned long long)off, strerror(rc));
    else if (sc__get_u32(b + n - 4) != sc__crc32c(0, b, (size_t)n - 4))
        st = SC__BAD("store: '%s' footprint table checksum mismatch (corrupted)", path);
    else if (sc__get_u32(b) != SC__TABLE_MAGIC)
        st = SC__BAD("store: '%s' footprint table has the wrong magic", path);
    if (st != SC_OK) {
        sc__free(ctx, b);
        return st;
    }
    const int32_t want[6] = {geom->N[0], geom->N[1], geom->X0, geom->Y0, geom->NX, geom->NY};
    int same = sc__get_u32(b + 4) == (uint32_t)geom->kind &&
               sc__get_u32(b + 8) == (uint32_t)geom->s && sc__get_u32(b + 12) == (uint32_t)geom->taps;
    for (int k = 0; k < 6; k++)
        same &= (int32_t)sc__get_u32(b + 16 + 4 * k) == want[k];
    double fmax = sc__get_f64(b + 40), emax = sc__get_f64(b + 48), erms = sc__get_f64(b + 56);
    if (!same)
        st = SC__BAD("store: '%s' footprint table does not match the store's view (kind, nodes "
                     "or extent)",
                     path);
    else if (!(fmax > 0) || !isfinite(fmax) || !(emax >= 0) || !isfinite(emax) ||
             !(erms >= 0) || !isfinite(erms))
        st = SC__BAD("store: '%s' footprint table has a non-finite or negative measure", path);
    uint64_t nodes = (n - SC__TABLE_HEAD - 4) / 8;
    if (st == SC_OK && nodes && !(geom->planes = sc__fptable_planes_alloc(ctx, (size_t)nodes)))
        st = SC_OUT_OF_MEMORY;
    for (uint64_t k = 0; st == SC_OK && k < nodes; k++) {
        double v = sc__get_f64(b + SC__TABLE_HEAD + 8 * k);
        /* a node is the integral of a non-negative function, at most the
         * largest */
        if (!(v >= 0) || !(v <= fmax))
            st = SC__BAD("store: '%s' footprint table node %llu is %g (outside 0..%g)", path,
                         (unsigned long long)k, v, fmax);
        else
            geom->planes[k] = v;
    }
    if (st == SC_OK) {
        geom->fmax = fmax;
        geom->err_max = emax;
        geom->err_rms = erms;
    }
    sc__free(ctx, b);
    return st;
}

void sc__fptable_info(const sc__fptable *t, const int32_t dims[3], sc_table_info *ti)
{
    memset(ti, 0, sizeof *ti);
    if (!t)
        return;
    ti->kind = t->kind == SC__FPT_AXIS ? SC_TABLE_AXIS : SC_TABLE_GRID;
    ti->nodes = t->s;
    ti->taps = t->taps;
    ti->max_weight = t->fmax;
    ti->max_error = t->err_max;
    ti->rms_error = t->err_rms;
    ti->footprint[0] = 2 * t->rx;
    ti->footprint[1] = 2 * t->ry;
    ti->bytes = sc__fptable_bytes(t);
    uint64_t interior = 1, all = 1;
    for (int a = 0; a < 3; a++) {
        int32_t lo = t->ilo[a] > 0 ? t->ilo[a] : 0, hi = t->ihi[a] < dims[a] ? t->ihi[a] : dims[a];
        interior *= hi > lo ? (uint64_t)(hi - lo) : 0;
        all *= (uint64_t)dims[a];
    }
    ti->interior = interior;
    ti->boundary = all - interior;
}

sc_status sc_store_table_info(const sc_store *s, sc_table_info *ti)
{
    if (!s || !ti)
        return SC_INVALID_ARGUMENT;
    sc__fptable_info(s->table, s->info.dims, ti);
    return SC_OK;
}

/* sc_store_footprint of a table store: the table's weights for an
 * interior coefficient, exact ones for the boundary shell (qv 0: nothing
 * is quantized). */
sc_status sc__table_footprint(sc_store *s, const int32_t c[3], sc_store_entry *out, size_t cap,
                              size_t *count)
{
    const int32_t W = s->info.camera.width, H = s->info.camera.height;
    size_t n = 0;
    if (sc__fptable_interior(s->table, c)) {
        sc__fpt_coef fc;
        sc__fptable_coef(s->table, c, W, H, &fc);
        double *all = sc__alloc(s->ctx, sc__fptable_scratch(s->table) * sizeof *all);
        if (!all)
            return SC_OUT_OF_MEMORY;
        sc__fptable_weights(s->table, &fc, all);
        for (int32_t r = fc.row0; r < fc.row1 && fc.col1 > fc.col0; r++) {
            const double *w = all + (size_t)(r - fc.row0) * sc__fptable_stride(&fc);
            for (int32_t x = 0; x < fc.col1 - fc.col0; x++) {
                if (w[x] == 0)
                    continue; /* (interpolated: within the table's error of exact, so
                                 a pixel at the rim may be slightly negative) */
                if (n < cap && out) {
                    out[n].col = fc.col0 + x;
                    out[n].row = r;
                    out[n].qv = 0;
                    out[n].weight = w[x];
                }
                n++;
            }
        }
        sc__free(s->ctx, all);
    } else {
        sc__builder bd;
        if (!sc__builder_init(&bd, s->ctx, 1))
            return SC_OUT_OF_MEMORY;
        int32_t c1[3] = {c[0] + 1, c[1] + 1, c[2] + 1}, one[3] = {1, 1, 1};
        sc_status st = sc__brick_footprints(&bd, s->geom, s->geom_cam, c, c1, one);
        if (st != SC_OK) {
            sc__builder_free(&bd);
            return st;
        }
        for (size_t e = 0; e < bd.lists[0].n; e++, n++)
            if (n < cap && out) {
                out[n].col = bd.lists[0].e[e].col;
                out[n].row = bd.lists[0].e[e].row;
                out[n].qv = 0;
                out[n].weight = bd.lists[0].e[e].w;
            }
        sc__builder_free(&bd);
    }
    *count = n;
    if (n > cap)
        return cap ? sc__fail(s->ctx, SC_RANGE, "footprint: %zu entries do not fit in %zu", n,
                              cap)
                   : SC_RANGE;
    return SC_OK;
}
