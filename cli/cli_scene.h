/* cli_scene.h -- the --scene forms of render, preprocess and sculpt
 * (built only with scenes: -DSPLINECAST_SCENES=ON). */
#ifndef CLI_SCENE_H
#define CLI_SCENE_H

#include "cli_args.h"
#include "splinecast_scene.h"

/* render --scene F: directly (setup), or with --store S: tau from the
 * scene store, shading cast directly. */
int cli_scene_render(const cli_view *v, const char *scene, const char *store, size_t mem,
                     sc_ray_setup setup);

/* render --scene F --colormap M: emission and absorption through the
 * patches (a transfer function; where patches overlap, their q adds). */
struct cli_color;
int cli_scene_render_color(const cli_view *v, const char *scene, const struct cli_color *c,
                           sc_ray_setup setup);

/* --iso auto over every patch's coefficients (printed); --frame content
 * is refused for scenes.  0 after printing why. */
int cli_scene_resolve(cli_view *v, const char *cmd, const sc_scene *scene, sc_context *ctx);
/* cli_report_reach over every patch's coefficients. */
void cli_scene_report_reach(const char *cmd, const cli_view *v, const sc_image *img,
                            const sc_scene *scene);

/* preprocess --scene F -o S. */
int cli_scene_preprocess(const cli_view *v, const char *scene, const char *store,
                         sc_preprocess_opts *po);

/* sculpt --scene F [--store S]: the script's set and add lines name
 * (patch, i, j, k); --out-coeffs writes one 1-D array in the global
 * coefficient numbering. */
typedef struct cli_sculpt_args {
    const char *store, *edits, *frames, *out_coeffs;
    size_t mem;
    int stats, png;
    sc_session_opts opts;
    const struct cli_color *color; /* --colormap (NULL: none) */
} cli_sculpt_args;
int cli_scene_sculpt(cli_view *v, const char *scene, const cli_sculpt_args *a);

#endif
