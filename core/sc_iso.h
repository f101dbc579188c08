/* sc_iso.h -- the first iso-surface crossing inside one cell segment.
 *
 * Inside a cell, q restricted to a segment is a polynomial in the segment
 * parameter t in [0, 1] of degree <= (ou-1)+(ov-1)+(ow-1).  We build it
 * exactly (compose each axis' pieces with the linear map of the segment,
 * contract with the block), convert q - q0 to Bernstein form on [0, 1] and
 * isolate the first root by de Casteljau subdivision: all coefficients
 * negative means no crossing (convex hull), a single sign change means
 * exactly one root, which bisection then pins to the last bit.  No
 * fixed-step sampling, so thin features are never stepped over. */
#ifndef SC_ISO_H
#define SC_ISO_H

#include <stddef.h>

#define SC_MAX_DEGREE 9

/* q on the segment whose local coordinates are f0 + t L (f0 at the
 * segment start, relative to the cell) as a polynomial in t, monomial
 * coefficients Q[0..deg]; returns deg. */
int sc__seg_poly(const double *P, ptrdiff_t si, ptrdiff_t sj, const int o[3],
                 const double f0[3], const double L[3], double Q[SC_MAX_DEGREE + 1]);

/* First t in [0, 1] where sign (q - iso) >= 0 on that segment (sign +1:
 * q >= iso, -1: q <= iso).  Returns 1 and *t on a hit, 0 otherwise. */
int sc__seg_first_hit(const double *P, ptrdiff_t si, ptrdiff_t sj,
                      const int o[3], const double f0[3], const double L[3],
                      double iso, double sign, double *t);

/* The maximum of sign q on the segment, if it exceeds *best: then 1,
 * *best = it and *t where it is reached.  A tie with *best is no
 * improvement (the earlier segment keeps it). */
int sc__seg_max(const double *P, ptrdiff_t si, ptrdiff_t sj, const int o[3],
                const double f0[3], const double L[3], double sign, double *best, double *t);

/* The points of (0, 1) where the monomial Q (degree deg) passes between
 * q > 0 and q <= 0, increasing, into t[0..max); returns their count (a
 * tangency is none).  Isolated on Bernstein coefficients, as the first
 * hit, and pinned by bisection. */
int sc__poly_sign_changes(const double *Q, int deg, double *t, int max);

/* Q's Bernstein coefficients on [0, 1]; and the crossings of level
 * (q - level as sc__poly_sign_changes), from those coefficients. */
void sc__poly_bernstein(const double *Q, int deg, double *B);
int sc__poly_level_crossings(const double *Q, const double *B, int deg, double level, double *t,
                             int max);

/* Q at t (Horner). */
double sc__poly_eval(const double *Q, int deg, double t);

/* q and its parametric gradient at local point f of a block. */
void sc__block_eval(const double *P, ptrdiff_t si, ptrdiff_t sj,
                    const int o[3], const double f[3], double *q,
                    double grad[3]);

#endif
