/* sc_internal.h -- object layouts and helpers shared inside the core.
 * Nothing here is part of the public interface. */
#ifndef SC_INTERNAL_H
#define SC_INTERNAL_H

#include "splinecast.h"

#include "sc_dtype.h"

#include <pthread.h>
#include <stdarg.h>

#define SC__MSG_MAX 512

struct sc_context {
    sc_allocator alloc;
    pthread_mutex_t lock; /* guards the error record */
    sc_status err_code;   /* first unread error, SC_OK if none */
    char err_msg[SC__MSG_MAX];
    char out_msg[SC__MSG_MAX]; /* message handed out by sc_context_error */
    sc_executor executor;      /* run == NULL: the library's own threads */
    struct sc__workers *workers; /* those threads, kept between calls (sc_parallel.c) */
};

/* Stop and join the context's kept threads (sc_context_destroy). */
void sc__workers_stop(sc_context *ctx);

/* Record an error (only the first one until read) and return code, so
 * that callers can write `return sc__fail(ctx, SC_RANGE, "...", ...)`. */
sc_status sc__fail(sc_context *ctx, sc_status code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

void *sc__alloc(sc_context *ctx, size_t size);
void *sc__calloc(sc_context *ctx, size_t count, size_t size);
void sc__free(sc_context *ctx, void *ptr);

/* Option structs that carry their size first (see SC_INLINE in
 * splinecast.h).  init_sized: defaults (a full struct of `full` bytes)
 * into the first `size` bytes of opts, zeros past them, opts->size =
 * size.  take: the caller's src (NULL: keep dst) over dst, which holds the
 * defaults: only src's own bytes, so an older caller's struct is never
 * read past its end; a size below the size field, or above what this
 * library knows, is refused with a message naming `what`. */
void sc__opts_init_sized(void *opts, size_t size, const void *defaults, size_t full);
sc_status sc__opts_take(sc_context *ctx, const char *what, const void *src, void *dst,
                        size_t full);
/* a*b*c without overflow into *out; 0 on overflow. */
int sc__mul_size(size_t a, size_t b, size_t *out);

struct sc_volume {
    sc_context *ctx;
    int32_t n[3], o[3];
    sc_domain domain;
    double A[9], b[3];  /* world = A p + b */
    double Ainv[9];     /* p = Ainv (x - b) */
    double lo[3], hi[3]; /* parametric domain box */
    int cell_lo[3], cell_hi[3]; /* inclusive range of knot cells in D */
    const double *coeffs;
    double *owned;      /* == coeffs when copied, else NULL */
    int gauss_n;        /* Gauss-Legendre nodes per segment */
    int blocks_inside;  /* every cell's block exists (valid domain) */
    double coeff_limit; /* largest |P| keeping tau finite (sc_volume_coeff_limit) */
};

struct sc_camera {
    sc_context *ctx;
    sc_camera_info info;
    double origin0[3]; /* ortho: origin of the ray through image point (0,0) */
    double tan_half;   /* perspective */
};

struct sc_image {
    sc_context *ctx;
    int32_t w, h;
    int has_shading;
    int has_extremum; /* 1 maximum, -1 minimum, 0 none */
    double *tau, *alpha, *z, *normal, *shade;
    double *ext, *ext_s;
};

/* A .npy file's header: what sc_npy_read checks, without the data. */
typedef struct sc__npy_info {
    sc__dtype type;
    int fortran;
    int64_t dims[3];
    uint64_t offset; /* of the data */
} sc__npy_info;
sc_status sc__npy_inspect(sc_context *ctx, const char *path, sc__npy_info *out);
/* A version 1.0 .npy header for float64 data of dims (little endian, or
 * big), padded so that the data starts 64-byte aligned: its length (0 if
 * cap is too small). */
size_t sc__npy_header_make(unsigned char *out, size_t cap, int ndim, const int64_t *dims,
                           int big);

/* sc_fit_inplace without its check of every sample (check_finite 0),
 * for callers that have checked while reading. */
struct sc_fit_layout;
struct sc_fit_opts;
sc_status sc__fit_inplace(sc_context *ctx, double *coeffs, const struct sc_fit_layout *L,
                          const struct sc_fit_opts *opts, int check_finite);

/* A volume of desc's geometry (mesh, orders, domain, placement) with no
 * coefficients (vol->coeffs NULL): for what depends on geometry alone,
 * such as footprints. */
sc_status sc__volume_geometry(sc_context *ctx, const sc_volume_desc *desc, sc_volume **out);

/* Inverse of a 3x3 matrix (row-major); 0 if singular (relative to its
 * row lengths), nearly so, or not finite. */
int sc__mat3_inverse(const double m[9], double inv[9]);

/* Check a resolved frame read from outside (a store header) as strictly
 * as sc_camera_create checks what it is given: a known projection, a
 * size of at most 2^40 pixels, an orthonormal finite frame, a finite
 * centre and eye, a pixel size (orthographic) that is positive, finite
 * and resolvable at the centre's magnitude, a finite half diagonal, a
 * field of view (perspective) in (0, 180).  SC_FORMAT naming the field,
 * with what (e.g. the file) first in the message. */
sc_status sc__camera_info_check(sc_context *ctx, const char *what, const sc_camera_info *info);

/* A camera with exactly the frame of info (no defaults, no checks): how
 * a stored view is brought back bit for bit. */
sc_status sc__camera_from_info(sc_context *ctx, const sc_camera_info *info,
                               sc_camera **out);

/* The splitmix64 finaliser: a well-mixed 64-bit hash of x (the store's
 * dither, temporary file names). */
static inline uint64_t sc__mix64(uint64_t x)
{
    x ^= x >> 30;
    x *= 0xbf58476d1ce4e5b9ull;
    x ^= x >> 27;
    x *= 0x94d049bb133111ebull;
    x ^= x >> 31;
    return x;
}

/* Small vector helpers. */
static inline double sc__dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static inline void sc__cross3(const double a[3], const double b[3], double r[3])
{
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}
static inline void sc__mat3_vec(const double m[9], const double v[3], double r[3])
{
    r[0] = m[0] * v[0] + m[1] * v[1] + m[2] * v[2];
    r[1] = m[3] * v[0] + m[4] * v[1] + m[5] * v[2];
    r[2] = m[6] * v[0] + m[7] * v[1] + m[8] * v[2];
}

/* Number of online CPUs (at least 1). */
/* The display of a rectangle of planes (sc_image_display's rules), into
 * rectangle-sized outputs (row-major, width r->x1 - r->x0): from tau, or
 * from T (tau = -log T / tau_sigma) when tau is NULL; alpha NULL means 1;
 * z and shade NULL without shading; ext NULL without an extremum (whose
 * range over the whole image is ext_lo..ext_hi). */
typedef struct sc__display_planes {
    int32_t w;
    const double *tau, *T;
    double tau_sigma;
    const double *alpha, *z, *shade, *ext;
    double ext_lo, ext_hi;
} sc__display_planes;
/* Its outputs, each NULL or rectangle-sized: T, Y and RGB (interleaved)
 * as floats; and the two doubles every RGB value is blended from
 * (sc_session_view_display_planes): Yd the gray value before rounding, S
 * the shade where a surface was hit (NaN elsewhere, and everywhere
 * without shading). */
typedef struct sc__display_out {
    float *T, *Y, *rgb;
    double *Yd, *S;
} sc__display_out;
void sc__display_rect(const sc__display_planes *pl, const sc_display *display,
                      const sc_rect *r, const sc__display_out *out);
/* *out = rect (NULL: all of w x h), or SC_RANGE naming `what` if rect is
 * not inside w x h. */
sc_status sc__rect_in(sc_context *ctx, const char *what, const sc_rect *rect, int32_t w,
                      int32_t h, sc_rect *out);

int sc__cpu_count(void);

#endif
