/* sc_kernels.c -- the core's kernel entry points: each calls the copy of
 * the kernel compiled for the instruction set this process uses. */
#include "sc_cpu.h"
#include "sc_raycast.h"

SC__KERNEL_DECLARE(sc__raycast_kernels, sc__raycast);

void sc__trace(const sc_volume *vol, const sc__ray *r, const sc__hit_rule *hit, int ext_sign,
               const sc__cell_bounds *bounds, sc__trace_out *out)
{
    SC__KERNEL_PICK(sc__raycast)->trace(vol, r, hit, ext_sign, bounds, out);
}

int sc__trace_hit(const sc_volume *vol, const sc__ray *r, const sc__hit_rule *rule,
                  double s_entry, double s_from, double s_stop, double *s, double normal[3])
{
    return SC__KERNEL_PICK(sc__raycast)->trace_hit(vol, r, rule, s_entry, s_from, s_stop, s,
                                                   normal);
}
