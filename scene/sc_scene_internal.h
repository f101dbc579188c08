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

#endif
