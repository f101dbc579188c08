/* sc_basis.h -- the cardinal B-spline pieces and Gauss-Legendre rules.
 *
 * Inside knot cell [c, c+1) with local coordinate t = u - c, the o basis
 * functions that are non-zero are B_{c-o+1+r}(u) = N_o(t + o-1-r),
 * r = 0..o-1.  SC_PIECE[o-1][r] holds that piece as a polynomial in t
 * (monomial coefficients, constant first). */
#ifndef SC_BASIS_H
#define SC_BASIS_H

#define SC_MAX_ORDER 4
#define SC_MAX_GAUSS 5 /* ceil((3*3+1)/2): exact for three cubic factors */
#define SC_LANES 8     /* Gauss nodes padded to one AVX-512 vector */

extern const double SC_PIECE[SC_MAX_ORDER][SC_MAX_ORDER][SC_MAX_ORDER];
extern const double SC_DPIECE[SC_MAX_ORDER][SC_MAX_ORDER][SC_MAX_ORDER];

/* Gauss-Legendre nodes and weights on [-1, 1] for n = 1..5 nodes, padded
 * with (0, 0) to SC_LANES so that kernels can run full vectors. */
extern const double SC_GAUSS_X[SC_MAX_GAUSS + 1][SC_LANES];
extern const double SC_GAUSS_W[SC_MAX_GAUSS + 1][SC_LANES];

/* Values of the o pieces at local coordinate t: out[r]. */
static inline void sc__basis_eval(int o, double t, double out[SC_MAX_ORDER])
{
    for (int r = 0; r < o; r++) {
        const double *c = SC_PIECE[o - 1][r];
        out[r] = ((c[3] * t + c[2]) * t + c[1]) * t + c[0];
    }
}
static inline void sc__basis_deriv(int o, double t, double out[SC_MAX_ORDER])
{
    for (int r = 0; r < o; r++) {
        const double *c = SC_DPIECE[o - 1][r];
        out[r] = ((c[3] * t + c[2]) * t + c[1]) * t + c[0];
    }
}

/* Cardinal B-spline N_o(x) (0 outside [0, o)), for tests and references. */
double sc__cardinal(int o, double x);

#endif
