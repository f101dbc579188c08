/* sc_kernels.c -- the core's kernel entry points: each calls the copy of
 * the kernel compiled for the instruction set this process uses. */
#include "sc_cellcast.h"
#include "sc_color.h"
#include "sc_cpu.h"
#include "sc_raycast.h"

SC__KERNEL_DECLARE(sc__raycast_kernels, sc__raycast);
SC__KERNEL_DECLARE(sc__cellcast_kernels, sc__cellcast);
SC__KERNEL_DECLARE(sc__color_kernels, sc__colorcast);
SC__KERNEL_DECLARE(sc__color_cells_kernels, sc__colorcells);

void sc__cellcast_tile(const sc__cellcast_view *v, sc__cellcast_scratch *s, int x0, int y0,
                       int x1, int y1, sc_image *img)
{
    SC__KERNEL_PICK(sc__cellcast)->tile(v, s, x0, y0, x1, y1, img);
}

int sc__cellcast_wide(void) { return SC__KERNEL_PICK(sc__cellcast)->wide; }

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

void sc__color_ray(const sc__color_field *f, const sc_camera *cam, int32_t col, int32_t row,
                   sc__color_marks *mk, const sc__color_edit *edit, double out[4], double *err)
{
    SC__KERNEL_PICK(sc__colorcast)->ray(f, cam, col, row, mk, edit, out, err);
}

int sc__color_chord(const sc__color_field *f, const double org[3], const double dir[3],
                    double smin, sc__color_state *st)
{
    return SC__KERNEL_PICK(sc__colorcast)->chord(f, org, dir, smin, st);
}

int sc__color_chords(const sc__color_field *const *f, int nf, sc__color_member *scratch,
                     const double org[3], const double dir[3], double smin, sc__color_state *st)
{
    return SC__KERNEL_PICK(sc__colorcast)->chords(f, nf, scratch, org, dir, smin, st);
}

void sc__color_tile(const sc__color_field *f, const sc__cellcast_view *v, sc__color_scratch *s,
                    int x0, int y0, int x1, int y1, double *rgba, double *err, int32_t width)
{
    SC__KERNEL_PICK(sc__colorcells)->tile(f, v, s, x0, y0, x1, y1, rgba, err, width);
}
