/* sc_scene_internal.h -- what the scene layer's files share beyond the
 * public header. */
#ifndef SC_SCENE_INTERNAL_H
#define SC_SCENE_INTERNAL_H

#include "splinecast_scene.h"

/* Record the file patch index was read from (copied). */
sc_status sc__scene_set_source(sc_scene *scene, int index, const char *path);

/* The scene's context (its patches' too). */
sc_context *sc__scene_context(const sc_scene *scene);
/* Whether rays of the scene are set up with Embree (*embree), its
 * structure built if so; SC_UNSUPPORTED (naming what) where asked for and
 * not built. */
sc_status sc__scene_ray_setup(const sc_scene *scene, sc_ray_setup setup, const char *what,
                              int *embree);
/* The chords of the ray (o, d, smin) in the patches it crosses, by entry
 * (equal entries in patch order), the first cap into out; their count.
 * list: room for a candidate per patch. */
size_t sc__scene_chords(const sc_scene *scene, int embree, const double o[3], const double d[3],
                        double smin, int *list, sc_scene_interval *out, size_t cap);

/* Add a patch that borrows desc->coeffs (the caller keeps them alive; a
 * scene session's view of its patch sessions' coefficients). */
sc_status sc__scene_add_borrowed(sc_scene *scene, const sc_volume_desc *desc);

/* Patch index's colour volume borrowing rgb (the caller keeps them alive;
 * a scene session's copies of its scene's colour volumes). */
sc_status sc__scene_set_patch_color_borrowed(sc_scene *scene, int index,
                                             const double *const rgb[3]);

/* Record the file patch index's colour volume was read from (copied). */
sc_status sc__scene_set_color_source(sc_scene *scene, int index, const char *path);
/* Patch index's colour channels (NULLs: none). */
void sc__scene_patch_color(const sc_scene *scene, int index, const sc_volume *rgb[3]);

/* Colour over a scene (sc_scene_color.c): its options checked (a transfer
 * function; patches that do not overlap), one colour field a patch (own:
 * its transfer function copied, for a session that outlives opts). */
typedef struct sc__scene_color sc__scene_color;
sc_status sc__scene_color_make(const sc_scene *scene, const sc_color_opts *opts,
                               sc_ray_setup setup, int own, sc__scene_color **out);
void sc__scene_color_free(sc__scene_color *c);
/* Patch's bounds again for the coefficients lo..hi (inclusive), after
 * they changed. */
void sc__scene_color_refresh(sc__scene_color *c, int patch, const int32_t lo[3],
                             const int32_t hi[3]);
/* The whole rays of n pixels of cam (their indices; NULL: every pixel)
 * into rgba (4 a pixel) and err (may be NULL), indexed by pixel.  report:
 * with the options' progress and cancel; else it cannot fail (without a
 * thread to be had, on the caller's). */
sc_status sc__scene_color_pixels(const sc__scene_color *c, const sc_camera *cam,
                                 const int64_t *pixels, size_t n, int report, double *rgba,
                                 double *err);

/* A scene session's coloured image (sc_scene_session_color.c): made from
 * its patch sessions (the first one's view) and the colour volumes it
 * keeps (colors: 3 a patch, NULLs where none) with opts, the whole image
 * integrated; after a committed batch (nchanges[p] changes in patch p,
 * their journals in hand), the rays it touched again; a rectangle of it
 * read. */
typedef struct sc__scene_session_color sc__scene_session_color;
sc_status sc__scene_session_color_make(sc_context *ctx, sc_session *const *patch, int n,
                                       double *const *colors, const sc_color_opts *opts,
                                       sc__scene_session_color **out);
void sc__scene_session_color_free(sc__scene_session_color *sc);
void sc__scene_session_color_update(sc__scene_session_color *sc, sc_session *const *patch, int n,
                                    const size_t *nchanges);
sc_status sc__scene_session_color_read(const sc__scene_session_color *sc, const sc_rect *rect,
                                       double *rgba, double *err);

#endif
