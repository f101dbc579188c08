/* sc_color.h -- the colour integrator's pieces that sessions share with
 * sc_render_color (not public). */
#ifndef SC_COLOR_H
#define SC_COLOR_H

#include "splinecast_color.h"

/* What every ray of a coloured render reads: the volume, the options
 * (with a copy of the transfer function, owned when the field is a
 * session's), sigma with the map's opacity, the largest colour, and
 * per-cell bounds of q, -q and each colour channel's |value| (cells of D
 * in C order). */
typedef struct sc__color_field {
    const sc_volume *vol;
    sc_color_opts o;
    sc_transfer tf;
    double *tf_q, *tf_rgb;
    double sigma, cmax;
    float *qmax, *qneg, *cabs[3];
    int C[3];
} sc__color_field;

/* Check opts and build the bounds (own: copy the transfer function). */
sc_status sc__color_field_make(const sc_volume *vol, const sc_color_opts *opts, int own,
                               sc__color_field *f);
void sc__color_field_free(sc__color_field *f);
/* The bounds of the cells whose blocks hold any coefficient of the box
 * clo..chi (inclusive), from the volume's coefficients now (after an
 * edit): each cell once, however many of its coefficients changed. */
void sc__color_field_refresh(sc__color_field *f, const int32_t clo[3], const int32_t chi[3]);
/* One pixel of cam: rgba[4] and its estimate (err may be NULL).  A
 * function of the coefficients along the ray only: the same bits from a
 * render or a session. */
void sc__color_pixel(const sc__color_field *f, const sc_camera *cam, int32_t col, int32_t row,
                     double out[4], double *err);

#endif
