/*
 * splinecast_scene.h -- scenes of several placed patches.
 *
 * A scene is a list of patches, each a volume with its own coefficients,
 * orders, domain and affine placement; they may overlap.  A ray's optical
 * depth is the sum over the patches it crosses (the order of accumulation
 * does not matter, the paper's Observation 2), and its iso-surface hit is
 * the nearest over the patches, with that patch's normal.
 *
 * Finding which patches a ray crosses is the ray set-up: with Embree (when
 * built with it) one acceleration structure over the patches' placed
 * boxes lists every box along each ray; without it, every patch is tested.
 * Both give the same image (each listed patch's chord is then computed
 * exactly).  A single-patch scene never touches Embree.
 *
 * This layer sits above the core, the store and the session (and is the
 * only one that uses Embree): it renders scenes directly, preprocesses one
 * store over all patches, and sculpts scenes.
 *
 * Global coefficient numbering: the patches' coefficients follow each
 * other in patch order, each patch in C order; coefficient (i, j, k) of
 * patch p is number first(p) + (i n_v + j) n_w + k, first(0) = 0.
 */
#ifndef SPLINECAST_SCENE_H
#define SPLINECAST_SCENE_H

#include "splinecast.h"
#include "splinecast_color.h"
#include "splinecast_session.h"
#include "splinecast_store.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sc_scene sc_scene;

SC_API sc_status sc_scene_create(sc_context *ctx, sc_scene **out);
SC_API void sc_scene_destroy(sc_scene *scene);

/* Add a patch (its coefficients are copied); *index may be NULL. */
SC_API sc_status sc_scene_add_patch(sc_scene *scene, const sc_volume_desc *desc, int *index);
/* Give patch index a colour volume: its R, G, B coefficients on the
 * patch's mesh (each as many as its coefficients, in the same order),
 * copied; NULL takes it away.  A coloured render without a transfer
 * function emits each patch's colour volume (sc_scene_render_color). */
SC_API sc_status sc_scene_set_patch_color(sc_scene *scene, int index,
                                          const double *const rgb[3]);
SC_API int sc_scene_patch_has_color(const sc_scene *scene, int index);
/* Patch index's colour channel c (0..2) coefficients, as many as its
 * coefficients in the same order, owned by the scene and valid until its
 * colour volume is set again; NULL without one. */
SC_API const double *sc_scene_patch_color_coeffs(const sc_scene *scene, int index, int c);
/* The file patch index's colour volume was read from by sc_scene_load (a
 * patch's "color"), or NULL. */
SC_API const char *sc_scene_patch_color_source(const sc_scene *scene, int index);
SC_API int sc_scene_patch_count(const sc_scene *scene);
SC_API const sc_volume *sc_scene_patch(const sc_scene *scene, int index);
/* The file patch index's coefficients were read from by sc_scene_load
 * (resolved against the scene file's directory), or NULL (added with
 * sc_scene_add_patch, or no such patch). */
SC_API const char *sc_scene_patch_source(const sc_scene *scene, int index);

/* Read a scene file (JSON, docs/scenes.md).  Errors name the file, the key
 * and the problem.  A patch may be {"volume": "v.json"}: a volume file. */
SC_API sc_status sc_scene_load(sc_context *ctx, const char *path, sc_scene **out);

/* Volume files: one patch's object alone (coeffs, order, domain,
 * placement, and an informational "source"), as `splinecast fit` writes
 * them (docs/fitting.md).  load fills desc (borrowing *coeffs, which the
 * caller frees with sc_free; with coeffs NULL the coefficients are not
 * read and desc's dims are 0) and source (the coefficients file, resolved
 * against the volume file's directory; may be NULL). */
SC_API sc_status sc_volume_file_load(sc_context *ctx, const char *path, sc_volume_desc *desc,
                                     double **coeffs, char *source, size_t source_cap);
/* Write desc (orders, domain, placement) with coeffs_path (as written:
 * relative paths are to the volume file's directory) atomically. */
SC_API sc_status sc_volume_file_write(sc_context *ctx, const char *path, const char *coeffs_path,
                                      const sc_volume_desc *desc, const char *source);

/* A camera framing the whole scene (the world bounding box of all placed
 * domains) by the rules of docs/math.md, Cameras.  It is made in the scene's
 * context: destroy it before the scene's context. */
SC_API sc_status sc_scene_camera(const sc_scene *scene, const sc_camera_desc *desc, sc_camera **out);

typedef enum sc_ray_setup {
    SC_RAY_SETUP_AUTO = 0,  /* Embree from 8 patches on, if built (measured:
                               below that, testing every patch is faster) */
    SC_RAY_SETUP_PLAIN = 1, /* test every patch */
    SC_RAY_SETUP_EMBREE = 2 /* SC_UNSUPPORTED if built without Embree */
} sc_ray_setup;

/* Render the scene: tau summed over patches, shading from the nearest hit.
 * Deterministic for any thread count and either ray set-up. */
SC_API sc_status sc_scene_render(const sc_scene *scene, const sc_camera *cam, const sc_render_opts *opts,
                                 sc_ray_setup setup, sc_image *img);

/* Render the scene in colour (splinecast_color.h's model and outputs): a
 * ray's chords in the patches it crosses are integrated front to back,
 * each from the light the nearer ones left, with opts' sigma, tolerance
 * and background for every patch, and its transfer function; without one,
 * each patch's colour volume (sc_scene_set_patch_color: every patch needs
 * one; opts' own colour channels are one volume's, SC_UNSUPPORTED here).
 * Where placed domains overlap, their q add, and the chords that share a
 * span of a ray are integrated as one, the map taken of the sum (with
 * colour volumes, overlapping patches are SC_UNSUPPORTED, naming two).
 * Deterministic for any thread count and either ray set-up. */
SC_API sc_status sc_scene_render_color(const sc_scene *scene, const sc_camera *cam,
                                       const sc_color_opts *opts, sc_ray_setup setup,
                                       double *rgba, double *err);

/* Every patch interval along one ray (origin + s dir, s >= smin), sorted
 * by entry: what the ray set-up finds, each chord exact in its patch.
 * *count gets the number; SC_RANGE if cap is too small. */
typedef struct sc_scene_interval {
    int patch;
    double s0, s1;
} sc_scene_interval;
SC_API sc_status sc_scene_ray_intervals(const sc_scene *scene, const double origin[3], const double dir[3],
                                        double smin, sc_ray_setup setup, sc_scene_interval *out,
                                        size_t cap, size_t *count);

/* Whether this build has Embree. */
SC_API int sc_scene_have_embree(void);

/* ----------------------------------------------------------------------
 * Scene stores: one file over all patches, for one camera.  Weights of
 * different patches never mix, so it holds one ordinary store per patch
 * (each with its own page grid and checks) behind a header recording the
 * global numbering (docs/store-format.md, "Scene stores").
 * ---------------------------------------------------------------------- */

typedef struct sc_scene_store sc_scene_store;

/* Preprocess every patch for cam into one store at path (replaced
 * atomically; nothing is left behind on failure).  opts as for
 * sc_preprocess, except that an editable region is refused (it would be
 * per patch); progress runs once from 0 to 1 over the whole scene. */
SC_API sc_status sc_scene_preprocess(const sc_scene *scene, const sc_camera *cam, const char *path,
                                     const sc_preprocess_opts *opts);

/* Open a scene store; opts->mem_budget is shared among the patches' page
 * caches in proportion to their stores' sizes. */
SC_API sc_status sc_scene_store_open(sc_context *ctx, const char *path, const sc_store_open_opts *opts,
                                     sc_scene_store **out);
SC_API void sc_scene_store_close(sc_scene_store *store);
SC_API int sc_scene_store_patch_count(const sc_scene_store *store);
/* Patch p's store (owned by the scene store), NULL if there is no such
 * patch. */
SC_API sc_store *sc_scene_store_patch(const sc_scene_store *store, int patch);
/* The global number of patch p's coefficient (0, 0, 0); for p = the patch
 * count, the total number of coefficients. */
SC_API uint64_t sc_scene_store_first_coefficient(const sc_scene_store *store, int patch);
/* SC_OK if scene has the store's patches (meshes, orders, domains,
 * placements), else SC_INVALID_ARGUMENT naming the first that differs. */
SC_API sc_status sc_scene_store_check(const sc_scene_store *store, const sc_scene *scene);
/* The store's camera, made in the store's context. */
SC_API sc_status sc_scene_store_camera(const sc_scene_store *store, sc_camera **out);
/* tau and alpha of the store's view, the coefficients taken from scene. */
SC_API sc_status sc_scene_store_render(sc_scene_store *store, const sc_scene *scene, int threads,
                                       sc_image *img);
/* The same with options: threads, progress and cancel (each patch a share
 * by its coefficients); opts->map must be NULL.  opts may be NULL. */
SC_API sc_status sc_scene_store_render_with(sc_scene_store *store, const sc_scene *scene,
                                            const sc_store_render_opts *opts, sc_image *img);

/* ----------------------------------------------------------------------
 * Scene sessions: sculpting a scene.  One image of one view; tau is the
 * sum over patches, shading the nearest hit over patches with that
 * patch's normal (as sc_scene_render).  Edits name (patch, i, j, k);
 * brushes act in world space on every patch they reach; every call is
 * atomic over all patches, as sc_session_edit is over one.
 * ---------------------------------------------------------------------- */

typedef struct sc_scene_session sc_scene_session;

typedef struct sc_scene_edit {
    sc_edit_op op;
    int patch;
    int32_t i, j, k;
    double value;
} sc_scene_edit;

/* On a scene store, starting from the scene's coefficients (copied; the
 * scene may be destroyed afterwards, the store must outlive the
 * session). */
SC_API sc_status sc_scene_session_create(sc_context *ctx, sc_scene_store *store, const sc_scene *scene,
                                         const sc_session_opts *opts, sc_scene_session **out);
/* Storeless: exact footprints integrated per edit, for cam. */
SC_API sc_status sc_scene_session_create_storeless(sc_context *ctx, const sc_scene *scene,
                                                   const sc_camera *cam, const sc_session_opts *opts,
                                                   sc_scene_session **out);
SC_API void sc_scene_session_destroy(sc_scene_session *ss);

SC_API sc_status sc_scene_session_edit(sc_scene_session *ss, const sc_scene_edit *edits, size_t n,
                                       sc_rect *dirty);
SC_API sc_status sc_scene_session_brush(sc_scene_session *ss, const sc_brush *brush, sc_rect *dirty);
/* Progress and cancel of later edits and brushes, as sc_session_set_progress:
 * every patch's footprints, then their shading; a cancelled batch changes
 * no patch.  NULL for none. */
SC_API void sc_scene_session_set_progress(sc_scene_session *ss, sc_progress_fn progress,
                                          void *user);
/* The current image (the view's size): tau, alpha and, with shading, z,
 * normal and shade. */
SC_API sc_status sc_scene_session_image(const sc_scene_session *ss, sc_image *img);
SC_API void sc_scene_session_size(const sc_scene_session *ss, int32_t *width, int32_t *height);
SC_API int sc_scene_session_patch_count(const sc_scene_session *ss);
/* Patch p's current coefficients (C order, owned by the session, valid
 * until the next edit), NULL if there is no such patch; *count (may be
 * NULL) gets their number. */
SC_API const double *sc_scene_session_coeffs(const sc_scene_session *ss, int patch, size_t *count);
/* Colour (splinecast_color.h's model, as sc_scene_render_color): with
 * options, the session keeps a coloured image of its view, integrated in
 * full now and, after every edit or brush, again on the rays whose tau it
 * changed (each whole, through every patch it crosses), so each pixel
 * equals what sc_scene_render_color gives the current coefficients.  A
 * transfer function (overlapping patches: the map of their summed q) or,
 * without one, each patch's colour volume as the scene had it when the
 * session was created (copied then; edits change the density, not the
 * colour): every patch needs one, and patches may touch but not overlap.
 * A single colour volume in opts is SC_UNSUPPORTED.  opts' progress
 * reports this first integration only.  NULL turns colour off.  On
 * failure the colour the session had stays. */
SC_API sc_status sc_scene_session_set_color(sc_scene_session *ss, const sc_color_opts *opts);
/* The coloured image's pixels in rect (NULL: all): rgba (4 a pixel, R G
 * B A) and err (the error estimates), either may be NULL; rows of the
 * rectangle's width.  SC_INVALID_ARGUMENT without colour. */
SC_API sc_status sc_scene_session_color(const sc_scene_session *ss, const sc_rect *rect,
                                        double *rgba, double *err);
/* Statistics summed over patches (edits: calls that changed something). */
SC_API void sc_scene_session_get_stats(const sc_scene_session *ss, sc_session_stats *st);

#ifdef __cplusplus
}
#endif

#endif
