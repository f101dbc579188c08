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
 * This layer sits above the core (and is the only one that uses Embree);
 * it renders scenes directly.  Stores and sessions take single patches.
 */
#ifndef SPLINECAST_SCENE_H
#define SPLINECAST_SCENE_H

#include "splinecast.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sc_scene sc_scene;

sc_status sc_scene_create(sc_context *ctx, sc_scene **out);
void sc_scene_destroy(sc_scene *scene);

/* Add a patch (its coefficients are copied); *index may be NULL. */
sc_status sc_scene_add_patch(sc_scene *scene, const sc_volume_desc *desc, int *index);
int sc_scene_patch_count(const sc_scene *scene);
const sc_volume *sc_scene_patch(const sc_scene *scene, int index);

/* Read a scene file (JSON, docs/scenes.md).  Errors name the file, the key
 * and the problem. */
sc_status sc_scene_load(sc_context *ctx, const char *path, sc_scene **out);

/* A camera framing the whole scene (the world bounding box of all placed
 * domains) by the rules of SPEC section 3. */
sc_status sc_scene_camera(const sc_scene *scene, const sc_camera_desc *desc, sc_camera **out);

typedef enum sc_ray_setup {
    SC_RAY_SETUP_AUTO = 0,  /* Embree from 8 patches on, if built (measured:
                               below that, testing every patch is faster) */
    SC_RAY_SETUP_PLAIN = 1, /* test every patch */
    SC_RAY_SETUP_EMBREE = 2 /* SC_UNSUPPORTED if built without Embree */
} sc_ray_setup;

/* Render the scene: tau summed over patches, shading from the nearest hit.
 * Deterministic for any thread count and either ray set-up. */
sc_status sc_scene_render(const sc_scene *scene, const sc_camera *cam, const sc_render_opts *opts,
                          sc_ray_setup setup, sc_image *img);

/* Every patch interval along one ray (origin + s dir, s >= smin), sorted
 * by entry: what the ray set-up finds, each chord exact in its patch.
 * *count gets the number; SC_RANGE if cap is too small. */
typedef struct sc_scene_interval {
    int patch;
    double s0, s1;
} sc_scene_interval;
sc_status sc_scene_ray_intervals(const sc_scene *scene, const double origin[3], const double dir[3],
                                 double smin, sc_ray_setup setup, sc_scene_interval *out,
                                 size_t cap, size_t *count);

/* Whether this build has Embree. */
int sc_scene_have_embree(void);

#ifdef __cplusplus
}
#endif

#endif
