/* test_util.h -- assertions and an independent reference for the tests.
 * The reference does not use the library's basis tables or quadrature:
 * Cox-de Boor recursion for the basis, and composite 16-point
 * Gauss-Legendre on sub-intervals split at every knot crossing. */
#ifndef TEST_UTIL_H
#define TEST_UTIL_H

#include "splinecast.h"

#include <stdio.h>
#include <stdlib.h>

extern int test_failures;

#define CHECK(cond)                                                            \
    do {                                                                       \
        if (!(cond)) {                                                         \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
            test_failures++;                                                   \
        }                                                                      \
    } while (0)

#define CHECK_CLOSE(a, b, rel, abs_)                                           \
    do {                                                                       \
        double ca_ = (a), cb_ = (b);                                           \
        double tol_ = (abs_) + (rel) * (fabs(ca_) > fabs(cb_) ? fabs(ca_) : fabs(cb_)); \
        if (!(fabs(ca_ - cb_) <= tol_)) {                                      \
            fprintf(stderr, "%s:%d: %s = %.17g vs %s = %.17g (diff %.3g > %.3g)\n", \
                    __FILE__, __LINE__, #a, ca_, #b, cb_, fabs(ca_ - cb_), tol_); \
            test_failures++;                                                   \
        }                                                                      \
    } while (0)

#define CHECK_OK(expr)                                                         \
    do {                                                                       \
        sc_status st_ = (expr);                                                \
        if (st_ != SC_OK) {                                                    \
            fprintf(stderr, "%s:%d: %s returned %s\n", __FILE__, __LINE__, #expr, \
                    sc_status_string(st_));                                    \
            test_failures++;                                                   \
        }                                                                      \
    } while (0)

/* Deterministic xorshift random numbers in [0, 1). */
double test_rand(unsigned long long *state);

/* Comparisons that cannot pass on a NaN: the largest |a - b| over n values
 * (equal values, infinities included, differ by 0; a NaN anywhere gives
 * +inf), the same relative to max |b|, and a running maximum that turns a
 * NaN into +inf.  Compare the results as !(d <= tol) fails. */
double test_max_abs_diff(const double *a, const double *b, size_t n);
double test_rel_diff(const double *a, const double *b, size_t n);
double test_worst(double so_far, double value);

/* Cox-de Boor: B-spline of order o on integer knots i..i+o at x. */
double ref_basis(int i, int o, double x);

/* Reference line integral of B_i B_j B_k (coefficient c) or of q (c NULL,
 * with coefficients P) over the chord of the parametric ray p0 + s dp,
 * s in [sa, sb]. */
double ref_integral(const int n[3], const int o[3], const double *P, const int *c,
                    const double p0[3], const double dp[3], double sa, double sb);

/* Clip a parametric ray to the box lo..hi: 1 if the chord is non-empty. */
int ref_clip(const double lo[3], const double hi[3], const double p0[3], const double dp[3],
             double smin, double *sa, double *sb);

/* A volume of random coefficients in [lo, hi). */
sc_volume *test_volume(sc_context *ctx, int n0, int n1, int n2, int o0, int o1, int o2,
                       sc_domain dom, double lo, double hi, unsigned long long seed);

/* The tests' usual oblique orthographic view (direction 1, 2, 3, default
 * framing) of vol at w x h; NULL (a CHECK failed) if it cannot be made. */
sc_camera *test_oblique_camera(sc_context *ctx, const sc_volume *vol, int32_t w, int32_t h);

/* Files: the whole of path (malloc'd; NULL if unreadable), *n its size;
 * write n bytes to path; the entries of dir other than . and .. */
unsigned char *test_slurp(const char *path, size_t *n);
void test_spit(const char *path, const unsigned char *b, size_t n);
int test_dir_entries(const char *dir);
/* How many entries of dir start with prefix. */
int test_dir_prefix_count(const char *dir, const char *prefix);

/* A camera of w x h framing vol: an axis view ("+x" .. "-z"), or
 * orthographic along dir when axis is NULL. */
sc_camera *test_camera(sc_context *ctx, const sc_volume *vol, int w, int h, const char *axis,
                       const double dir[3]);

/* A table's node count is the default: the least that puts 960 nodes
 * across the narrower side of a footprint (1..256). */
struct sc_table_info;
int sc_test_default_nodes(const struct sc_table_info *ti);

#endif
