/* sc_scene_internal.h -- what the scene layer's files share beyond the
 * public header. */
#ifndef SC_SCENE_INTERNAL_H
#define SC_SCENE_INTERNAL_H

#include "splinecast_scene.h"

/* Record the file patch index was read from (copied). */
sc_status sc__scene_set_source(sc_scene *scene, int index, const char *path);

#endif
