/* sc_fptable_kernel.c -- a footprint from the table's phase planes (see
 * sc_fptable.c): each of the taps x taps interpolation taps adds one
 * weighted window of one plane.  Rows are padded to whole vectors (the
 * planes have the columns for it), so that every inner loop runs full
 * vectors.  (Summing a row over all taps in registers before storing it
 * measured twice as slow: the window's loads dominate, not the stores.)
 * A kernel source: compiled once per instruction set. */
#include "sc_fptable.h"

#include "sc_cpu.h"

static void sc__grid_weights_k(const sc__fptable *t, const sc__fpt_coef *fc, double *w)
{
    const int32_t rows = fc->row1 - fc->row0, stride = sc__fptable_stride(fc);
    const size_t plane = (size_t)t->NX * t->NY;
    int first = 1;
    for (int b = 0; b < t->taps; b++)
        for (int a = 0; a < t->taps; a++) {
            const double f = fc->ly[b] * fc->lx[a];
            const double *src = t->planes + ((size_t)fc->py[b] * t->s + fc->px[a]) * plane +
                                (size_t)(fc->row0 + fc->oy[b] - t->Y0) * t->NX +
                                (fc->col0 + fc->ox[a] - t->X0);
            for (int32_t r = 0; r < rows; r++) {
                const double *restrict sr = src + (size_t)r * t->NX;
                double *restrict wr = w + (size_t)r * stride;
                if (first)
                    for (int32_t x = 0; x < stride; x++)
                        wr[x] = f * sr[x];
                else
                    for (int32_t x = 0; x < stride; x++)
                        wr[x] += f * sr[x];
            }
            first = 0;
        }
}

const sc__fptable_kernels SC__KERNEL_TABLE(sc__fptable) = {sc__grid_weights_k};
