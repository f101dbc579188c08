/*
 * splinecast_color.h -- coloured volumes: emission and absorption
 * (docs/math.md, Colour).
 *
 * Absorption is sigma q(x), as in the transparent render, with the density
 * clamped at 0 (q < 0, the ringing of an interpolating fit, absorbs and
 * emits nothing).  The emitted colour c(x) comes from a transfer function
 * of the value, c = TF(q), piecewise linear in q, or from a colour volume:
 * three B-spline volumes of R, G and B coefficients on the volume's mesh.
 * A pixel's colour is
 *
 *   I = integral over the ray in D of c(s) sigma q(s) exp(-sigma tau(s)) ds
 *       + B exp(-sigma tau(L)),
 *
 * tau(s) the running optical depth of the clamped density, exact (each
 * cell segment's polynomial is split at its sign changes and integrated
 * in closed form), B the background.  The outer integral has no closed
 * form: each positive piece of a segment (split also where q crosses a
 * transfer function's control values, its kinks) is integrated by the
 * 7-point Kronrod rule, and its halves by the 15-point one, each with its
 * embedded Gauss rule, bisected until the estimate |K - G| is within the
 * piece's share of the tolerance:
 * tol times the light the piece absorbs (exp(-sigma tau) at its ends, a
 * difference known exactly) times the largest colour it can emit.  The
 * estimates, summed, are each pixel's error estimate.
 */
#ifndef SPLINECAST_COLOR_H
#define SPLINECAST_COLOR_H

#include "splinecast.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A transfer function: n control points (1..4096) with increasing values
 * q[k] and colours rgb[3k..3k+2]; c(q) is linear between them and
 * constant past the ends.  opacity (> 0; 1 for none) scales sigma, e.g.
 * from a colour map file's "opacity". */
typedef struct sc_transfer {
    int32_t n;
    const double *q;
    const double *rgb;
    double opacity;
} sc_transfer;

typedef struct sc_color_opts {
    size_t size;          /* set by sc_color_opts_init (see SC_INLINE in splinecast.h) */
    int threads;          /* 0: one per online CPU; results never depend on it */
    double sigma;         /* absorption scale, default 1 */
    double tol;           /* relative tolerance of the emission, default 1e-6 */
    double background[3]; /* B, default black */
    /* The emission: a transfer function, or (when color[0] is set) a
     * colour volume, three volumes with the volume's dims, orders, domain
     * and placement. */
    const sc_transfer *transfer;
    const sc_volume *color[3];
    /* Subintervals of bisection a pixel may use (default 1e5): past it the
     * pieces left are taken as they are and their estimates reported. */
    int64_t max_pieces;
    sc_progress_fn progress; /* may be NULL */
    void *progress_user;
} sc_color_opts;

SC_API void sc_color_opts_init_sized(sc_color_opts *opts, size_t size);
SC_INLINE void sc_color_opts_init(sc_color_opts *opts)
{
    sc_color_opts_init_sized(opts, sizeof *opts);
}

/* Render the coloured image: rgba (4 doubles a pixel: R, G, B = I, A = 1 -
 * exp(-sigma tau(L))) and err (one a pixel: the emission's error estimate,
 * the largest over R, G, B; may be NULL), for camera cam's width x height
 * pixels, row-major.  Deterministic for any thread count. */
SC_API sc_status sc_render_color(const sc_volume *vol, const sc_camera *cam,
                                 const sc_color_opts *opts, double *rgba, double *err);

/* A built-in colour map as control points spread evenly over [lo, hi]:
 * "viridis" (17 points), "ct" (black, soft tissue's red, bone's ivory,
 * white: 5) or "gray" (2), into q[0..cap) and rgb[0..3 cap).  Returns
 * the count; 0 for an unknown name; minus the count needed if cap is too
 * small or lo < hi is not finite. */
SC_API int32_t sc_colormap(const char *name, double lo, double hi, double *q, double *rgb,
                           int32_t cap);

/* A transfer function's colour at q (rgb[3]). */
SC_API void sc_transfer_eval(const sc_transfer *tf, double q, double rgb[3]);

#ifdef __cplusplus
}
#endif

#endif
