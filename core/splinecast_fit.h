/*
 * splinecast_fit.h -- from samples to coefficients: the interpolating
 * B-spline of a sampled volume (docs/fitting.md).
 *
 * Samples s[i][j][k] (C order, n0 x n1 x n2) sit at voxel indices
 * (i, j, k).  The fit gives coefficients whose spline passes exactly
 * through every sample, with the samples extended beyond the array by
 * whole-sample mirroring (s[-m] = s[m], s[n-1+m] = s[n-1-m]), the
 * boundary of SciPy's spline_filter(mode="mirror").  It is the exact
 * recursive filter of the B-spline's pole (Unser, Aldroubi and Eden, 1993):
 * a causal and an anti-causal pass per line along each axis, the causal
 * pass started with the mirrored sum truncated where the pole's powers
 * fall below double precision.
 *
 * Along an axis of order o the mesh gets `pad` coefficients on each side
 * and sample index v sits at parametric coordinate u = v + shift:
 *
 *   order 1 (constant)   pad 0, shift 1/2: D covers the voxel cells [-1/2, n-1/2]
 *   order 2 (linear)     pad 0, shift 1:   D covers the sample centres [0, n-1]
 *   order 3 (quadratic)  pad 1, shift 5/2: D covers [-1/2, n-1/2]
 *   order 4 (cubic)      pad 1, shift 3:   D covers the sample centres [0, n-1]
 *
 * (D the valid domain; odd orders cannot put D's knot-aligned faces on
 * sample centres, so they take the voxel cells.)  The padded coefficients
 * are the mirror images the boundary implies (c[-1] = c[1], c[n] = c[n-2]).
 * A voxel-to-world affine x = M v + t becomes the placement x = M u + b
 * with b = t - M shift.
 */
#ifndef SPLINECAST_FIT_H
#define SPLINECAST_FIT_H

#include "splinecast.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sc_fit_opts {
    size_t size; /* set by sc_fit_opts_init (see SC_INLINE in splinecast.h) */
    int32_t order[3];        /* 1..4 per axis (default 4: cubic) */
    int threads;             /* 0: one per online CPU; the result never
                                depends on it */
    sc_progress_fn progress; /* fraction done; returning 0 cancels */
    void *progress_user;
} sc_fit_opts;

/* Defaults for the first `size` bytes of opts; opts->size = size. */
SC_API void sc_fit_opts_init_sized(sc_fit_opts *opts, size_t size);
SC_INLINE void sc_fit_opts_init(sc_fit_opts *opts)
{
    sc_fit_opts_init_sized(opts, sizeof *opts);
}

/* Where samples go in the coefficient mesh. */
typedef struct sc_fit_layout {
    int32_t samples[3]; /* n per axis */
    int32_t order[3];
    int32_t pad[3];     /* coefficients added before (and after) the samples */
    int32_t dims[3];    /* the mesh: samples + 2 pad */
    double shift[3];    /* parametric coordinate of sample index 0 */
} sc_fit_layout;

/* The layout for samples[3] at order[3]: SC_INVALID_ARGUMENT if an order
 * is outside 1..4 or an axis has too few samples for its order (1 for
 * orders 1 and 3, 2 for orders 2 and 4), SC_RANGE if the mesh is too
 * large. */
SC_API sc_status sc_fit_layout_make(sc_context *ctx, const int32_t samples[3],
                                    const int32_t order[3], sc_fit_layout *out);

/* Fit in place: coeffs is the whole mesh (layout->dims, C order) with the
 * samples at [pad, pad + n) per axis; on return it holds the coefficients,
 * pads filled.  Samples must be finite (SC_INVALID_ARGUMENT naming the
 * first that is not).  The orders are the layout's; opts gives threads
 * and progress and may be NULL. */
SC_API sc_status sc_fit_inplace(sc_context *ctx, double *coeffs, const sc_fit_layout *layout,
                                const sc_fit_opts *opts);

/* Convenience: fit samples (n[3], C order) into a new mesh (*coeffs,
 * freed with sc_free(ctx, .)); *layout gets the layout. */
SC_API sc_status sc_fit(sc_context *ctx, const double *samples, const int32_t n[3],
                        const sc_fit_opts *opts, double **coeffs, sc_fit_layout *layout);

/* The volume placement (row-major [A | b]) of the fitted mesh for a
 * voxel-to-world affine (row-major [M | t], NULL: the identity). */
SC_API void sc_fit_placement(const sc_fit_layout *layout, const double affine[12],
                             double placement[12]);

#ifdef __cplusplus
}
#endif
#endif
