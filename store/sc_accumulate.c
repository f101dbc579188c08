/* sc_accumulate.c -- tau += P_c * weight over a page's entries, the inner
 * loop of every render from a store.  A kernel source: compiled once per
 * instruction set (sc_cpu.h), each copy exporting its table. */
#include "sc_store_internal.h"

#include "sc_cpu.h"

/* Add page pg's entries, weighted by the coefficients, into tau. */
static void sc__page_accumulate_k(const sc_store *s, const sc__page *pg,
                                  const double *coeffs, double *tau)
{
    const int32_t W = s->info.camera.width;
    const int32_t *n = s->info.dims;
    uint32_t c = 0;
    for (int32_t i = pg->c0[0]; i < pg->c1[0]; i++)
        for (int32_t j = pg->c0[1]; j < pg->c1[1]; j++) {
            const double *P = coeffs + ((int64_t)i * n[1] + j) * n[2];
            for (int32_t k = pg->c0[2]; k < pg->c1[2]; k++, c++) {
                double f = P[k] * pg->delta;
                if (f == 0)
                    continue;
                sc__rec_iter it;
                sc__row row;
                sc__rec_begin(&it, pg, c, s->wide);
                while (sc__rec_next(&it, &row))
                    sc__add_run(tau + (int64_t)row.row * W + row.col0, row.w, row.len, f,
                                s->wide);
            }
        }
}

const sc__accumulate_kernels SC__KERNEL_TABLE(sc__accumulate) = {sc__page_accumulate_k};
