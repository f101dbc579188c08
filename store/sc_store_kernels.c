/* sc_store_kernels.c -- the store's kernel entry points: each calls the
 * copy of the kernel compiled for the instruction set this process uses. */
#include "sc_footprint.h"
#include "sc_store_internal.h"

#include "sc_cpu.h"

SC__KERNEL_DECLARE(sc__footprint_kernels, sc__footprint);
SC__KERNEL_DECLARE(sc__accumulate_kernels, sc__accumulate);
SC__KERNEL_DECLARE(sc__encode_kernels, sc__encode);

sc_status sc__brick_footprints(sc__builder *bd, const sc_volume *vol, const sc_camera *cam,
                               const int32_t c0[3], const int32_t c1[3], const int32_t bn[3])
{
    return SC__KERNEL_PICK(sc__footprint)->brick_footprints(bd, vol, cam, c0, c1, bn);
}

void sc__page_accumulate(const sc_store *s, const sc__page *pg, const double *coeffs,
                         double *tau)
{
    SC__KERNEL_PICK(sc__accumulate)->page_accumulate(s, pg, coeffs, tau);
}

sc_status sc__encode_page(const sc__builder *bd, const sc_volume *vol, int32_t W,
                          const sc_preprocess_opts *opts, double paper_bound, uint64_t id,
                          const int32_t c0[3], const int32_t bn[3], sc__page_out *out)
{
    return SC__KERNEL_PICK(sc__encode)->encode_page(bd, vol, W, opts, paper_bound, id, c0, bn,
                                                    out);
}
