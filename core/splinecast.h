/*
 * splinecast.h -- the public interface of the splinecast core.
 *
 * This header is the manual: every function says what its parameters are,
 * who owns what, whether it is thread-safe, and how to test its result.
 * Sections go from simple to advanced:
 *
 *   1. Status codes and the context (errors, allocator)
 *   2. Volumes: a trivariate uniform B-spline scalar function
 *   3. Cameras: orthographic, the six axis views, perspective
 *   4. Images and direct rendering (tau, iso-surface, shading)
 *   5. Single rays: exact weights, optical depth, point evaluation
 *   6. .npy files
 *
 * Conventions (docs/math.md states them all): coefficients are
 * P[i][j][k] in C order (k fastest), uniform integer knots, B_i(t) =
 * N_o(t - i) with N_o the cardinal B-spline of order o; a ray is
 * x(s) = o + s d with |d| = 1 in world space and s world arc length.
 *
 * Every fallible function returns an sc_status; SC_OK (0) is success.  On
 * failure the context that owns the object records a specific message
 * ("coefficient (3, 0, 7) is NaN"), read with sc_context_error().
 */
#ifndef SPLINECAST_H
#define SPLINECAST_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Exports: the library's own sources define SC_BUILDING_LIBRARY; a
 * program that links the shared library on Windows defines SC_SHARED (the
 * CMake target splinecast::splinecast does it).  Elsewhere the library is
 * built with hidden visibility and SC_API marks what it exports. */
#if defined(_WIN32)
#if defined(SC_BUILDING_LIBRARY)
#define SC_API __declspec(dllexport)
#elif defined(SC_SHARED)
#define SC_API __declspec(dllimport)
#else
#define SC_API
#endif
#elif defined(__GNUC__)
#define SC_API __attribute__((visibility("default")))
#else
#define SC_API
#endif

/* Option structs can grow: each starts with `size`, the struct's size as
 * the caller's header has it, which its init function sets.  The init
 * functions are inline here, so that they see the caller's sizeof; the
 * library reads only the bytes a caller's struct has, takes defaults for
 * newer fields, and refuses a struct larger than it knows (from a newer
 * header) with SC_UNSUPPORTED.  Fields are only ever appended, and a
 * struct embedded in an option struct (sc_surface) never changes.  A
 * binding that cannot call inline functions calls the *_init_sized
 * form with its own struct's size. */
#if defined(__cplusplus) || (defined(__STDC_VERSION__) && __STDC_VERSION__ >= 199901L)
#define SC_INLINE static inline
#elif defined(__GNUC__)
#define SC_INLINE static __inline__
#else
#define SC_INLINE static
#endif

/* The version of this header; the build reads it from here (the one
 * place it is written).  SC_VERSION_NUMBER is major*10000 + minor*100 +
 * patch; compare it with sc_version_number(), the library's, to tell a
 * program built against another header. */
#define SC_VERSION_MAJOR 0
#define SC_VERSION_MINOR 1
#define SC_VERSION_PATCH 0
#define SC_VERSION_NUMBER (SC_VERSION_MAJOR * 10000 + SC_VERSION_MINOR * 100 + SC_VERSION_PATCH)

/* ======================================================================
 * 1. Status codes and the context
 * ====================================================================== */

/* One list generates the enum and the strings.  Codes are stable: new
 * codes are appended, never renumbered. */
#define SC_STATUS_MAP(X)                                              \
    X(OK, 0, "success")                                               \
    X(INVALID_ARGUMENT, 1, "invalid argument")                        \
    X(OUT_OF_MEMORY, 2, "out of memory")                              \
    X(RANGE, 3, "value or size out of range")                         \
    X(IO, 4, "input/output error")                                    \
    X(FORMAT, 5, "malformed or unsupported file")                     \
    X(CANCELLED, 6, "cancelled by the progress callback")             \
    X(UNSUPPORTED, 7, "unsupported feature")

typedef enum sc_status {
#define SC__STATUS_ENUM(name, code, text) SC_##name = code,
    SC_STATUS_MAP(SC__STATUS_ENUM)
#undef SC__STATUS_ENUM
    SC_STATUS_COUNT__
} sc_status;

/* Short constant description of a status code; never NULL. */
SC_API const char *sc_status_string(sc_status status);

/* The running library's version: SC_VERSION_NUMBER and "0.1.0" as it was
 * built (they differ from the header's when a program runs against
 * another copy). */
SC_API int sc_version_number(void);
SC_API const char *sc_version_string(void);

/* The instruction set the hot kernels run with: "generic" (baseline
 * x86-64, or any other processor), "avx2" (x86-64-v3) or "avx512"
 * (x86-64-v4), chosen once a process from the CPU, or "native" in a build
 * tuned for its machine.  The environment variable SPLINECAST_CPU =
 * generic | avx2 | avx512 forces a choice; all paths give the same values
 * to rounding (docs/performance.md states the bound). */
SC_API const char *sc_cpu_path(void);
/* SC_OK, or SC_INVALID_ARGUMENT when SPLINECAST_CPU names a set that is
 * unknown or that this CPU (or build) lacks: the generic kernels then run,
 * and *message (if not NULL; never NULL itself) says why. */
SC_API sc_status sc_cpu_status(const char **message);

/* Caller-supplied heap.  alloc(user, size) returns NULL on failure;
 * free(user, NULL) must be harmless.  Both must be thread-safe when the
 * library runs threads (render with threads != 1). */
typedef struct sc_allocator {
    void *(*alloc)(void *user, size_t size);
    void (*free)(void *user, void *ptr);
    void *user;
} sc_allocator;

/* The root object: it owns the allocator and the error record of every
 * object created from it.  There is no global state; two contexts are
 * independent. */
typedef struct sc_context sc_context;

/* Create a context.  allocator may be NULL (malloc/free); it is copied.
 * Returns NULL only when memory for the context itself is not available. */
SC_API sc_context *sc_context_create(const sc_allocator *allocator);
/* Destroy a context.  Accepts NULL.  Destroy every object created from it
 * first. */
SC_API void sc_context_destroy(sc_context *ctx);

/* The first error recorded since the last call, and clear it.  Returns its
 * code (SC_OK if none); *message (if not NULL) receives a pointer to the
 * message, valid until the next call on this context.  The record is
 * protected by a lock, so calls from several threads are safe, but which
 * thread's error is "first" is then a race: use a context per thread when
 * the message matters. */
SC_API sc_status sc_context_error(sc_context *ctx, const char **message);

/* A host's thread pool, used instead of the library's own threads by every
 * parallel call on objects of this context (renders, preprocessing, store
 * renders, scene renders).  run(user, count, task, arg) must call
 * task(arg, i) once for each i in [0, count), on any threads (the calling
 * one included), and return when all have returned; the tasks wait on each
 * other only through the library's own locks, so the runner may run them
 * one after another.  With an executor, progress callbacks are called
 * from the runner's threads, one call at a time.  Results never depend on
 * the runner. */
typedef struct sc_executor {
    void *user;
    void (*run)(void *user, size_t count, void (*task)(void *arg, size_t index), void *arg);
} sc_executor;

/* Use ex (copied) for ctx's parallel calls; NULL, or run == NULL, goes back
 * to the library's own threads.  Not while a call on the context runs. */
SC_API void sc_context_set_executor(sc_context *ctx, const sc_executor *ex);

/* Record an error on ctx (kept only if no unread error is pending) and
 * return code.  For layers built on the core (image files, stores, the
 * CLI) so that their messages reach the same record. */
SC_API sc_status sc_context_fail(sc_context *ctx, sc_status code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* ======================================================================
 * 2. Volumes
 * ====================================================================== */

typedef enum sc_domain {
    /* [o-1, n] per axis: the basis is a partition of unity there. */
    SC_DOMAIN_VALID = 0,
    /* [0, n+o-1] per axis: the union of all supports. */
    SC_DOMAIN_FULL = 1
} sc_domain;

typedef struct sc_volume_desc {
    int32_t dims[3];       /* nu, nv, nw; each >= its order */
    int32_t order[3];      /* 1..4 each; 4 (cubic) by default */
    sc_domain domain;      /* SC_DOMAIN_VALID by default */
    /* Affine placement x = A p + b, row-major [A | b] (3 rows of 4).
     * Identity by default.  A must be invertible. */
    double placement[12];
    /* nu*nv*nw values, C order.  Must not be NULL. */
    const double *coeffs;
    /* 1 (default): the volume copies coeffs and owns the copy.
     * 0: the volume borrows coeffs; the caller keeps the array alive and
     *    unchanged while the volume is used (sc_volume_coeffs then returns
     *    NULL). */
    int copy_coeffs;
} sc_volume_desc;

typedef struct sc_volume sc_volume;

/* Fill desc with the defaults above (dims 0, coeffs NULL). */
SC_API void sc_volume_desc_init(sc_volume_desc *desc);

/* Create a volume.  Checks orders (1..4), dims (n >= o, product fits in
 * memory), every coefficient finite and within sc_volume_coeff_limit, A
 * invertible and finite.  On success
 * *out is the new volume; on failure *out is NULL and ctx has the reason.
 * Thread-safe on distinct contexts. */
SC_API sc_status sc_volume_create(sc_context *ctx, const sc_volume_desc *desc,
                                  sc_volume **out);
/* Destroy a volume (accepts NULL). */
SC_API void sc_volume_destroy(sc_volume *vol);

/* The volume's description (coeffs points at the array in use). */
SC_API void sc_volume_get_desc(const sc_volume *vol, sc_volume_desc *desc);

/* Owned coefficients, writable: NULL for a borrowed volume.  After
 * writing, call sc_volume_check_coeffs if the values come from outside. */
SC_API double *sc_volume_coeffs(sc_volume *vol);

/* Check that every coefficient is finite and at most
 * sc_volume_coeff_limit in magnitude; names the first bad one. */
SC_API sc_status sc_volume_check_coeffs(const sc_volume *vol);

/* The largest |coefficient| for which every result stays finite: 1e300
 * divided by the longest chord a ray can have through D (at least 1), so
 * that tau, |q| and the gradient are at most 1e300 and display values are
 * defined.  Larger coefficients are refused (SC_RANGE) by sc_volume_create
 * and by session edits. */
SC_API double sc_volume_coeff_limit(const sc_volume *vol);

/* The domain D as a parametric box lo[3]..hi[3] and its world-space axis
 * aligned bounding box (of the 8 placed corners). Either may be NULL. */
SC_API void sc_volume_domain_box(const sc_volume *vol, double param_lo[3],
                                 double param_hi[3], double world_lo[3],
                                 double world_hi[3]);

/* ======================================================================
 * 3. Cameras
 * ====================================================================== */

typedef enum sc_projection {
    SC_ORTHOGRAPHIC = 0,
    SC_PERSPECTIVE = 1
} sc_projection;

/* Which optional fields of sc_camera_desc are set (bit flags). */
enum {
    SC_CAMERA_HAS_UP = 1,         /* up[] given, else +y (+z if d || y) */
    SC_CAMERA_HAS_CENTER = 2,     /* ortho centre given, else centre of D */
    SC_CAMERA_HAS_PIXEL_SIZE = 4, /* pixel_size given, else framing rule */
    SC_CAMERA_HAS_TARGET = 8,     /* perspective target, else centre of D */
    SC_CAMERA_HAS_FRAME = 16      /* frame_lo..frame_hi framed instead of D */
};

typedef struct sc_camera_desc {
    sc_projection projection;
    int32_t width, height; /* pixels, >= 1 each */
    unsigned flags;        /* SC_CAMERA_HAS_* */
    double dir[3];         /* orthographic view direction (any length > 0) */
    double up[3];
    double center[3];      /* orthographic */
    double pixel_size;     /* orthographic, world units, > 0 */
    double eye[3];         /* perspective */
    double target[3];      /* perspective */
    double fovy_deg;       /* perspective vertical field of view, (0, 180) */
    /* A parametric box (inside D) that the default centre, pixel size
     * and target frame instead of D, e.g. from sc_volume_content_box. */
    double frame_lo[3], frame_hi[3];
    /* Scales the default frame: the default pixel size (orthographic) or
     * the tangent of half the field of view (perspective) is divided by
     * zoom.  0 means 1. */
    double zoom;
} sc_camera_desc;

typedef struct sc_camera sc_camera;

/* Fill desc with an orthographic +z view of width x height, no options. */
SC_API void sc_camera_desc_init(sc_camera_desc *desc, int32_t width,
                                int32_t height);

/* Set desc's direction to an axis view: "+x" "-x" "+y" "-y" "+z" "-z"
 * (rays travel along that axis).  SC_INVALID_ARGUMENT for anything else
 * (no context: the caller reports it). */
SC_API sc_status sc_camera_desc_axis(sc_camera_desc *desc, const char *axis);

/* Create a camera.  framing supplies D for the defaults (centre, pixel
 * size, target, R); it may be NULL only when every default is overridden
 * (orthographic: center and pixel_size; perspective: target).  Fails on a
 * zero or non-finite direction, up parallel to the direction, eye equal to
 * target, fovy outside (0, 180), zero-size image. */
SC_API sc_status sc_camera_create(sc_context *ctx, const sc_camera_desc *desc,
                                  const sc_volume *framing, sc_camera **out);
SC_API void sc_camera_destroy(sc_camera *cam);

/* The resolved camera: frame, pixel size, ray origin offset. */
typedef struct sc_camera_info {
    sc_projection projection;
    int32_t width, height;
    double dir[3], right[3], upv[3]; /* orthonormal, right-handed frame */
    double center[3];                /* ortho centre / perspective target */
    double eye[3];                   /* perspective */
    double pixel_size;               /* ortho */
    double half_diagonal;            /* ortho R: origins are c - R d + ... */
    double fovy_deg;
} sc_camera_info;
SC_API void sc_camera_get_info(const sc_camera *cam, sc_camera_info *info);

/* The ray through the centre of pixel (col, row), row 0 at the top.
 * *smin is where the ray starts: -infinity for orthographic rays (whole
 * lines), 0 for perspective rays (they start at the eye).  Thread-safe. */
SC_API void sc_camera_pixel_ray(const sc_camera *cam, int32_t col, int32_t row,
                                double origin[3], double dir[3], double *smin);

/* ======================================================================
 * 4. Images and direct rendering
 * ====================================================================== */

/* Planes of an image, each width*height, row-major, row 0 at the top. */
typedef struct sc_image sc_image;

SC_API sc_status sc_image_create(sc_context *ctx, int32_t width,
                                 int32_t height, sc_image **out);
SC_API void sc_image_destroy(sc_image *img);
SC_API void sc_image_size(const sc_image *img, int32_t *width,
                          int32_t *height);

/* Plane pointers, owned by the image, valid until it is destroyed.
 * tau: optical depth (sigma = 1).  alpha: 1 where the ray meets D.
 * z: hit s (+inf where none).  normal: 3 per pixel (world, unit, facing
 * the viewer; 0 where none).  shade: the lit surface intensity (0 where
 * none).  extremum: the exact maximum (or minimum) of q along the ray in
 * D (0 where the ray misses D); extremum_s: the s where it is reached
 * (the first such s; +inf where none).  sc_image_has_shading says whether
 * the last render filled z, normal and shade, sc_image_has_extremum
 * whether it filled the extremum planes (1 maximum, -1 minimum, 0 not). */
SC_API double *sc_image_tau(sc_image *img);
SC_API double *sc_image_alpha(sc_image *img);
SC_API double *sc_image_z(sc_image *img);
SC_API double *sc_image_normal(sc_image *img);
SC_API double *sc_image_shade(sc_image *img);
SC_API double *sc_image_extremum(sc_image *img);
SC_API double *sc_image_extremum_s(sc_image *img);
SC_API int sc_image_has_shading(const sc_image *img);
SC_API int sc_image_has_extremum(const sc_image *img);

/* How display values are made from an image's planes (docs/shading.md). */
typedef struct sc_display {
    double sigma;     /* density scale: T = exp(-sigma tau), default 1 */
    double blend;     /* weight of the lit surface in R,G,B, default 0.7 */
    /* Window/level: when window[0] < window[1], the gray value is
     * (v - window[0]) / (window[1] - window[0]) clamped to [0, 1], with v
     * tau, or the extremum when the image has one; otherwise Y = 1 - T
     * (tau) or the extremum over its range in the image. */
    double window[2];
    double color[3];  /* surface colour, default (1, 1, 1) */
} sc_display;

SC_API void sc_display_init(sc_display *display);

/* Display values for n = width*height pixels; any output may be NULL.
 * T = exp(-sigma tau); Y: the gray value above; rgb (3 per pixel) =
 * blend * color * shade + (1 - blend) * Y where a surface was hit, else
 * Y.  Y and rgb are clamped to [0, 1] (a ringing fit can make tau
 * slightly negative; shade can exceed 1 with specular light).  display
 * may be NULL (the defaults).  Thread-safe for distinct outputs. */
SC_API void sc_image_display(const sc_image *img, const sc_display *display, float *T,
                             float *Y, float *rgb);

/* sc_image_display with the defaults but sigma and blend. */
SC_API void sc_image_derive(const sc_image *img, double sigma, double blend,
                            float *T, float *Y, float *rgb);

/* Pixel rectangle [x0, x1) x [y0, y1); empty when x0 >= x1. */
typedef struct sc_rect {
    int32_t x0, y0, x1, y1;
} sc_rect;

/* What sc_image_display blends, in doubles, for a host that colours on
 * its own, over rect (NULL: the whole image) into rect-sized outputs: Y
 * the gray value before its rounding to float, S the shade where a
 * surface was hit and NaN elsewhere (everywhere without shading); either
 * may be NULL.  The blend is sc_session_view_display_planes' (the
 * session header).  SC_RANGE for a rectangle outside the image. */
SC_API sc_status sc_image_display_planes(const sc_image *img, const sc_display *display,
                                         const sc_rect *rect, double *Y, double *S);

/* Progress callback: fraction done in [0, 1]; return 0 to cancel.  Called
 * from the calling thread only. */
typedef int (*sc_progress_fn)(void *user, double fraction);

/* The iso-surface and how it is lit (docs/shading.md).  The light is
 * directional and given in the camera frame: x to the right of the
 * image, y up, z back toward the viewer; the default (-1, 1, 2) sits
 * above and to the left of the eye, so that concave and convex shapes
 * are lit differently.  With headlight the light travels with each ray
 * (l = -ray direction), as a lamp on the eye.  A hit with unit normal n
 * (facing the viewer), unit light l and view v = -ray direction has
 *   shade = ambient + diffuse max(0, n.l) + specular max(0, n.h)^shininess
 * with h = (l + v) / |l + v| and the specular term only where n.l > 0;
 * two_sided lights a surface from either side (n is turned toward l). */
typedef struct sc_surface {
    double iso;       /* level q0, default 50 */
    int below;        /* 0 (default): first q >= iso; 1: first q <= iso */
    /* 1 (default): a ray that enters D already inside the solid (q >= iso,
     * or q <= iso with below, at the exact entry point) hits there, with
     * the outward normal of the face it enters through.  0: the normal
     * comes from q's gradient there, as anywhere else. */
    int caps;
    int headlight;    /* 0 (default): the key light `light`; 1: at the eye */
    double light[3];  /* toward the light, camera frame; default (-1, 1, 2) */
    double ambient;   /* default 0.15 */
    double diffuse;   /* default 0.7 */
    double specular;  /* default 0.15 (ambient + diffuse + specular = 1) */
    double shininess; /* Blinn-Phong exponent, default 32 */
    int two_sided;    /* default 0 */
} sc_surface;

SC_API void sc_surface_init(sc_surface *surface);

/* What sc_render finds besides tau, per ray. */
typedef enum sc_extremum {
    SC_EXTREMUM_NONE = 0,
    SC_EXTREMUM_MAX = 1, /* maximum-intensity projection */
    SC_EXTREMUM_MIN = -1 /* minimum-intensity projection */
} sc_extremum;

typedef struct sc_render_opts {
    size_t size;           /* set by sc_render_opts_init (see SC_INLINE) */
    int threads;           /* 0: one per online CPU; results never depend
                              on the thread count */
    int shading;           /* 1: find the iso-surface, fill z/normal/shade */
    sc_surface surface;    /* the iso-surface and its lighting */
    sc_extremum extremum;  /* fill the extremum planes (exact MIP/MinIP) */
    sc_progress_fn progress; /* may be NULL */
    void *progress_user;
} sc_render_opts;

/* Defaults for the first `size` bytes of opts; opts->size = size. */
SC_API void sc_render_opts_init_sized(sc_render_opts *opts, size_t size);
SC_INLINE void sc_render_opts_init(sc_render_opts *opts)
{
    sc_render_opts_init_sized(opts, sizeof *opts);
}

/* Direct full render (no store): tau and alpha for every pixel, plus the
 * iso-surface outputs when opts->shading and the extremum planes when
 * opts->extremum.  The image must have the camera's size.  Exact
 * integration (Gauss-Legendre per cell segment with the node count exact
 * for the orders); the iso crossing and the extremum are found on each
 * segment's exact polynomial in Bernstein form (bound, subdivide, refine),
 * never by sampling.  Deterministic for any thread count.  The volume,
 * camera and image must not be modified during the call; several renders
 * into distinct images may run concurrently. */
SC_API sc_status sc_render(const sc_volume *vol, const sc_camera *cam,
                           const sc_render_opts *opts, sc_image *img);

/* Check a surface description: finite iso, light and coefficients (not
 * negative), a light direction that is not zero.  ctx records the field
 * at fault, prefixed by what ("render"). */
SC_API sc_status sc_surface_check(sc_context *ctx, const char *what, const sc_surface *surface);

/* ======================================================================
 * 5. Single rays
 * ====================================================================== */

/* One coefficient's weight on a ray: index = (i*nv + j)*nw + k. */
typedef struct sc_weight {
    int64_t index;
    double weight;
} sc_weight;

/* Every coefficient with positive weight on the ray x(s) = origin + s dir,
 * s >= smin (dir need not be unit: it is normalised, s is world arc
 * length), sorted by index, each once.  Writes at most cap entries; *count
 * receives the number there are.  SC_RANGE (with *count set) when cap is
 * too small; a size query (cap 0) records no error.  Thread-safe. */
SC_API sc_status sc_ray_weights(const sc_volume *vol, const double origin[3],
                                const double dir[3], double smin,
                                sc_weight *out, size_t cap, size_t *count);

/* Optical depth tau (sigma = 1) and chord length through D of one ray
 * (chord may be NULL).  Thread-safe. */
SC_API sc_status sc_ray_tau(const sc_volume *vol, const double origin[3],
                            const double dir[3], double smin, double *tau,
                            double *chord);

/* First iso-surface hit on a ray under surface's rule (iso, below,
 * caps): *hit = 1 and *s, normal[3] (world unit normal facing the ray
 * origin) when found, else *hit = 0.  normal may be NULL.  Thread-safe. */
SC_API sc_status sc_ray_surface_hit(const sc_volume *vol, const double origin[3],
                                    const double dir[3], double smin,
                                    const sc_surface *surface, int *hit, double *s,
                                    double normal[3]);

/* sc_ray_surface_hit with the default surface at level iso (first
 * q >= iso, caps on). */
SC_API sc_status sc_ray_iso_hit(const sc_volume *vol, const double origin[3],
                                const double dir[3], double smin, double iso,
                                int *hit, double *s, double normal[3]);

/* The exact extremum of q along one ray's chord through D: the maximum
 * (which = SC_EXTREMUM_MAX) or minimum (SC_EXTREMUM_MIN), and the first s
 * where it is reached (s may be NULL).  *found = 0 when the ray misses D.
 * Thread-safe. */
SC_API sc_status sc_ray_extremum(const sc_volume *vol, const double origin[3],
                                 const double dir[3], double smin, sc_extremum which,
                                 int *found, double *value, double *s);

/* q and its world-space gradient at a world point (grad may be NULL).
 * Points outside D get SC_RANGE. */
SC_API sc_status sc_volume_eval(const sc_volume *vol, const double x[3],
                                double *q, double grad[3]);

/* ======================================================================
 * 5b. Values: where the content is, levels to choose from
 * ====================================================================== */

/* The parametric box of the cells where q may reach level (q >= level,
 * or q <= level with below): by the convex-hull property a cell whose
 * coefficients all lie below the level (above it, with below) cannot, so
 * the box holds every point where q reaches it.  *found = 0 when no
 * cell can (the box is then D's). */
SC_API sc_status sc_volume_content_box(const sc_volume *vol, double level, int below,
                                       int *found, double param_lo[3], double param_hi[3]);

/* Otsu's threshold of n values: a histogram of 256 equal bins over
 * [min, max], the bin centre that maximises the between-class variance
 * (the first if several do); min itself when all values are equal.
 * SC_INVALID_ARGUMENT for n = 0 or a value that is not finite. */
SC_API sc_status sc_otsu_threshold(sc_context *ctx, const double *values, size_t n,
                                   double *threshold);

/* Percentiles p[0..count) (each in [0, 100]) of n values, linearly
 * interpolated between order statistics (numpy's default): rank
 * p/100 (n - 1).  Works on a copy; the values are not changed. */
SC_API sc_status sc_percentiles(sc_context *ctx, const double *values, size_t n,
                                const double *p, int count, double *out);

/* ======================================================================
 * 6. .npy files
 * ====================================================================== */

/* Read a 3-D .npy of any numeric type (int8..int64, uint8..uint64,
 * float16..float64; format 1.0-3.0, either byte order, C or Fortran order)
 * into a new array of doubles allocated from ctx's allocator
 * (release with sc_free).  dims receives the shape.  SC_IO for a file that
 * cannot be read, SC_FORMAT for one that is not such an array; the
 * message names the file and the problem. */
SC_API sc_status sc_npy_read(sc_context *ctx, const char *path,
                             double **data, int64_t dims[3]);
/* Read a 4-D .npy of shape dims + (channels,) (types, versions and orders
 * as sc_npy_read) into channel planes: channel c's element (i, j, k) at
 * data[c N + (i dims[1] + j) dims[2] + k], N = dims[0] dims[1] dims[2].
 * Colour volumes are such arrays, channels 3. */
SC_API sc_status sc_npy_read_channels(sc_context *ctx, const char *path, int channels,
                                      double **data, int64_t dims[3]);
/* The shape of a .npy (its header checked as sc_npy_read checks it, the
 * data not read). */
SC_API sc_status sc_npy_shape(sc_context *ctx, const char *path, int64_t dims[3]);
/* Same, from memory; name is used in messages. */
SC_API sc_status sc_npy_parse(sc_context *ctx, const char *name,
                              const void *bytes, size_t size, double **data,
                              int64_t dims[3]);
/* Write a float64 little-endian C-order .npy of ndim (1..3) dims.  The
 * file is written under a temporary name and renamed into place only when
 * complete, so a failure never leaves a partial file at path. */
SC_API sc_status sc_npy_write(sc_context *ctx, const char *path,
                              const double *data, int ndim,
                              const int64_t *dims);
/* Release memory that the library handed out from ctx's allocator. */
SC_API void sc_free(sc_context *ctx, void *ptr);

#ifdef __cplusplus
}
#endif
#endif /* SPLINECAST_H */
