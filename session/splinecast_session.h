/*
 * splinecast_session.h -- interactive sculpting: edits of the coefficients
 * update the image incrementally (the paper's Eq. 14, docs/sessions.md).
 *
 * A session holds the current coefficients and the current image of one
 * view.  Changing P_c by dP changes tau by dP * w_c on every pixel of c's
 * footprint, and nothing else; the footprint and weights come from a
 * store (quantized, fast) or, in a storeless session, are integrated
 * exactly on the fly (no preprocessing, more work per edit).  With an iso
 * level, only the rays in the edited footprints are cast again, and on
 * each only the part that can change.
 *
 * Every edit call is atomic: a batch with any invalid element is refused
 * whole, naming the element, and an I/O error while reading pages
 * restores every pixel already touched; in both cases nothing changes.
 * A session is used by one thread at a time.  Its errors, those of the
 * stores it reads included, are recorded in the session's context, so
 * sessions of different threads sharing a store each read their own.  A
 * session keeps no store page pinned between calls: any number of
 * sessions can share one store whose budget holds a few pages (a call
 * waits for room that other calls are using, see sc_store_open_opts).
 */
#ifndef SPLINECAST_SESSION_H
#define SPLINECAST_SESSION_H

#include "splinecast.h"
#include "splinecast_color.h"
#include "splinecast_store.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sc_session sc_session;

typedef enum sc_update_mode {
    /* tau per pixel in double precision, T derived (docs/sessions.md). */
    SC_UPDATE_TAU = 0,
    /* The literal Eq. 14: T_new = T_old * exp(-sigma dP w), T kept per
     * pixel.  For the stability comparison: once T underflows to 0 it
     * cannot come back, whatever later edits do. */
    SC_UPDATE_MULTIPLICATIVE = 1
} sc_update_mode;

typedef struct sc_session_opts {
    size_t size; /* set by sc_session_opts_init (see SC_INLINE in splinecast.h) */
    sc_update_mode mode;
    double sigma;   /* density scale of T = exp(-sigma tau), default 1 */
    int shading;    /* keep the iso-surface, normals and shade current */
    sc_surface surface; /* the iso-surface and its lighting, as in sc_render */
    int threads;    /* for the initial render; 0 = one per CPU */
    /* The initial render's progress (session create, add view, add
     * camera): fraction in [0, 1] from the calling thread; returning 0
     * cancels it (SC_CANCELLED, nothing created or added).  May be NULL. */
    sc_progress_fn progress;
    void *progress_user;
    /* Footprint tables (orthographic views without a store, whose
     * footprints are otherwise integrated at every edit): nodes a pixel
     * of the view's table, which then gives every interior coefficient's
     * footprint (docs/math.md, Footprint tables); 0 = the default (as many
     * as put 960 nodes across a footprint: 63 on a 121^3 mesh at 512^2),
     * -1 = no table, every footprint integrated exactly.  A view on a
     * table store uses the store's table. */
    int table_nodes;
} sc_session_opts;

/* Defaults for the first `size` bytes of opts; opts->size = size. */
SC_API void sc_session_opts_init_sized(sc_session_opts *opts, size_t size);
SC_INLINE void sc_session_opts_init(sc_session_opts *opts)
{
    sc_session_opts_init_sized(opts, sizeof *opts);
}

/* A session on a store, starting from coeffs (the whole mesh, copied).
 * The store must stay open while the session lives; its camera is the
 * session's view.  The initial image is a full render from the store. */
SC_API sc_status sc_session_create(sc_context *ctx, sc_store *store, const double *coeffs,
                                   const sc_session_opts *opts, sc_session **out);

/* A storeless session: vol's coefficients are copied, footprints are
 * integrated exactly per edit.  The initial image is a direct render. */
SC_API sc_status sc_session_create_storeless(sc_context *ctx, const sc_volume *vol,
                                             const sc_camera *cam,
                                             const sc_session_opts *opts, sc_session **out);

SC_API void sc_session_destroy(sc_session *s);


typedef enum sc_edit_op { SC_EDIT_SET = 0, SC_EDIT_ADD = 1 } sc_edit_op;

typedef struct sc_edit {
    sc_edit_op op;
    int32_t i, j, k; /* coefficient, global index of the mesh */
    double value;    /* the new value (SET) or the change (ADD) */
} sc_edit;

/* Apply a batch in order (several edits of one coefficient compose).
 * *dirty (may be NULL) gets the rectangle of pixels that changed.
 * Refused whole (SC_INVALID_ARGUMENT or SC_RANGE, the message naming the
 * element) if any edit has an unknown op, an index outside the mesh (or
 * the store's editable region), or a value or result that is not finite. */
SC_API sc_status sc_session_edit(sc_session *s, const sc_edit *edits, size_t n, sc_rect *dirty);

/* Brushes: spherical, centre and radius in world space.  Coefficient c
 * sits at the world image of the centre of its support, x_c = A (i + ou/2,
 * j + ov/2, k + ow/2) + b; at distance d < radius it gets the falloff
 * f = (1 - (d / radius)^2)^2 (1 at the centre, 0 with zero slope at the
 * rim), and:
 *   ADD     P += amount * f
 *   SUB     P -= amount * f
 *   SET     P += f * (amount - P)         (toward the level `amount`)
 *   SMOOTH  P += amount * f * (mean of its 6 face neighbours - P),
 *           amount in [0, 1], neighbours taken before the stroke.
 * A brush is one batch of edits. */
typedef enum sc_brush_op {
    SC_BRUSH_ADD = 0, SC_BRUSH_SUB = 1, SC_BRUSH_SMOOTH = 2, SC_BRUSH_SET = 3
} sc_brush_op;

typedef struct sc_brush {
    sc_brush_op op;
    double center[3];
    double radius;
    double amount;
} sc_brush;

SC_API sc_status sc_session_brush(sc_session *s, const sc_brush *brush, sc_rect *dirty);

/* The current image: tau, alpha and (with shading) z, normal, shade, into
 * img (the view's size); T, Y and the blend then come from
 * sc_image_derive.  In multiplicative mode tau is -log(T) / sigma
 * (+infinity where T has underflowed). */
SC_API sc_status sc_session_image(const sc_session *s, sc_image *img);

/* The current coefficients (C order, the whole mesh), owned by the
 * session, valid until the next edit or destroy. */
SC_API const double *sc_session_coeffs(const sc_session *s);

/* Several views (the paper's future work: "update several images from
 * several viewpoints"): every edit updates all of them, shading included.
 * add_view attaches a store (of the same mesh, orders, domain and
 * placement) through a symmetry map (NULL: its own view); the session's
 * editable region becomes the intersection of the views'.  add_camera
 * attaches a storeless view.  View 0 is the one the session was created
 * with; *index (may be NULL) gets the new view's number. */
SC_API sc_status sc_session_add_view(sc_session *s, sc_store *store, const sc_view_map *map,
                                     int *index);
SC_API sc_status sc_session_add_camera(sc_session *s, const sc_camera *cam, int *index);
SC_API int sc_session_view_count(const sc_session *s);
/* View `view`'s image size (0 x 0 if there is no such view). */
SC_API void sc_session_view_size(const sc_session *s, int view, int32_t *width, int32_t *height);
/* View `view`'s current image (sc_session_image is view 0). */
SC_API sc_status sc_session_view_image(const sc_session *s, int view, sc_image *img);
/* The pixels of view `view` that the last edit changed. */
SC_API sc_status sc_session_view_dirty(const sc_session *s, int view, sc_rect *dirty);

/* Progress and cancel of the session's later calls that can take long:
 * edits and brushes (footprints, then the shading), add_view and
 * add_camera (their initial render, in place of opts.progress); NULL for
 * none (edits report nothing until this is called).  user must stay
 * valid until it is replaced or the session destroyed.
 * Called from the calling thread with the fraction done; returning 0
 * cancels the call (SC_CANCELLED): nothing changes, the session stays
 * usable.  A batch of one coefficient on a store is fast enough to need
 * none, but with a callback it keeps the journal that makes it
 * cancellable, which costs it a little. */
SC_API void sc_session_set_progress(sc_session *s, sc_progress_fn progress, void *user);

/* Statistics of the session so far. */
typedef struct sc_session_stats {
    uint64_t edits;        /* calls that changed something */
    uint64_t coefficients; /* coefficients changed, summed over calls */
    uint64_t entries;      /* (coefficient, pixel) updates */
    uint64_t recast;       /* rays cast again for shading */
} sc_session_stats;
SC_API void sc_session_get_stats(const sc_session *s, sc_session_stats *st);

/* The footprint table view `view` takes interior footprints from (its
 * store's, or its own; kind SC_TABLE_NONE if it has none). */
SC_API sc_status sc_session_view_table(const sc_session *s, int view, sc_table_info *info);

/* Frames of the dirty part only, for an interactive host: *out gets the
 * union of the rectangles view `view`'s batches changed since the last
 * call (empty if none), and the record starts again. */
SC_API void sc_session_take_dirty(sc_session *s, int view, sc_rect *out);
/* The display (sc_image_display's rules: T, Y, RGB, each may be NULL) of
 * rect (NULL: the whole view) of view `view`, straight from the session's
 * planes into caller memory of rect's size (row-major, width x1 - x0;
 * RGB interleaved).  display may be NULL (the defaults: sigma 1); its
 * sigma must be given (>= 0): a rectangle has no image-wide automatic
 * sigma.  SC_RANGE for a rectangle outside the view.  The same values as
 * sc_session_view_image + sc_image_display at those pixels. */
SC_API sc_status sc_session_view_display(const sc_session *s, int view, const sc_rect *rect,
                                         const sc_display *display, float *T, float *Y,
                                         float *rgb);

/* What sc_session_view_display blends, in double precision, for a host
 * that colours on its own (a viewer blending on the client): Y the gray
 * value before its rounding to float, S the shade where the ray met the
 * surface and NaN elsewhere (everywhere without shading); each may be
 * NULL.  RGB is then, per channel, clamp01(blend * color * S + (1 - blend)
 * * Y) where S is a number, clamp01((1 - blend) * Y) where it is NaN in a
 * shaded view, and Y without shading: the expression evaluated as
 * written, in doubles (the library does not contract it), gives the bits
 * sc_session_view_display rounds to float. */
SC_API sc_status sc_session_view_display_planes(const sc_session *s, int view,
                                                const sc_rect *rect, const sc_display *display,
                                                double *Y, double *S);

/* Undo and redo.  With a history budget (bytes, 0 = none, the default),
 * every successful sc_session_edit or sc_session_brush is recorded: the
 * values it wrote, before and after, in the coefficients and in every
 * view's planes.  sc_session_undo writes the befores of the last step
 * back and sc_session_redo the afters again, so the session returns to
 * the same bits (the same image, shading included, and coefficients),
 * not to a recomputation.  A step is one batch, or every batch between
 * sc_session_step_begin and sc_session_step_end (a stroke of stamps;
 * undo and redo end an open step).  A new batch forgets what redo could
 * have applied; a batch that changes nothing is no step.  Over the budget
 * the oldest steps are forgotten; a step larger than the budget forgets
 * all and cannot be undone itself.  A batch whose record finds no memory
 * fails whole (SC_OUT_OF_MEMORY, nothing changed).
 * Adding a view forgets the history (its records do not cover that
 * view).  Undo or redo with nothing to do: SC_RANGE; without a history:
 * SC_INVALID_ARGUMENT.  *dirty (may be NULL) gets view 0's changed
 * rectangle, and every view's pending rectangle grows as after an edit. */
SC_API sc_status sc_session_set_history(sc_session *s, size_t max_bytes);
SC_API void sc_session_step_begin(sc_session *s);
SC_API void sc_session_step_end(sc_session *s);
SC_API sc_status sc_session_undo(sc_session *s, sc_rect *dirty);
SC_API sc_status sc_session_redo(sc_session *s, sc_rect *dirty);
typedef struct sc_history_info {
    int64_t undo_steps, redo_steps; /* steps undo and redo can take now */
    size_t bytes, max_bytes;        /* held, and the budget */
} sc_history_info;
SC_API void sc_session_get_history(const sc_session *s, sc_history_info *info);

/* Colour (emission and absorption, splinecast_color.h): with options,
 * the session keeps every view's coloured image as well (R, G, B, A and
 * an error estimate a pixel), rendered now; after each edit, undo or
 * redo it integrates again the rays whose tau changed (an edit from the
 * mark before its box, rescaling the light past it; undo and redo whole
 * rays), so each pixel equals what sc_render_color gives the current
 * coefficients to rounding, or within the two error estimates where an
 * adaptive choice falls the other way (docs/sessions.md).  The
 * options are copied (the transfer function too); a colour volume's
 * channels are borrowed, and must outlive the session's colour (until
 * NULL here, or the session's destruction).  NULL turns colour off.
 * Scene sessions do not colour. */
SC_API sc_status sc_session_set_color(sc_session *s, const sc_color_opts *opts);
/* rect (NULL: all) of view's coloured image: rgba 4 doubles a pixel, err
 * 1 (either may be NULL), row-major, rect-sized. */
SC_API sc_status sc_session_view_color(const sc_session *s, int view, const sc_rect *rect,
                                       double *rgba, double *err);

#ifdef __cplusplus
}
#endif

#endif
