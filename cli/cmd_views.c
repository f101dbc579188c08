/* cmd_views.c -- `splinecast views STORE`: the views a store serves. */
#include "cli_args.h"
#include "cli_commands.h"

#include "splinecast_store.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const char HELP[] =
    "usage: splinecast views STORE\n"
    "\n"
    "List the views the store serves through the symmetry rule (docs/sessions.md):\n"
    "each signed permutation of the axes that maps the mesh onto itself, with and\n"
    "without reversed rays, its view direction, whether the image is mirrored,\n"
    "and the axis view it is, if any.  Use a MAP with 'render --store STORE --as\n"
    "MAP', an axis with '--as-axis'.\n";

int cli_cmd_views(int argc, char **argv)
{
    const char *path = NULL;
    int rc = cli_store_argument(argc, argv, "views", HELP, &path);
    if (rc >= 0)
        return rc;
    sc_context *ctx = sc_context_create(NULL);
    sc_store *s = NULL;
    if (!ctx || sc_store_open(ctx, path, NULL, &s) != SC_OK) {
        cli_report(ctx, "views");
        sc_context_destroy(ctx);
        return CLI_USAGE;
    }
    sc_view_map maps[96];
    size_t n;
    sc_store_views(s, maps, &n);
    /* which map serves each axis view */
    static const char *const AXES[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};
    sc_view_map axis_map[6];
    int has_axis[6];
    for (int a = 0; a < 6; a++) {
        has_axis[a] = sc_store_map_axis(s, AXES[a], &axis_map[a]) == SC_OK;
        sc_context_error(ctx, NULL);
    }
    printf("%zu views (%s):\n", n,
           n == 96 ? "the whole symmetry group of the cube, with and without reversal"
                   : "the symmetries that map this mesh onto itself");
    printf("  %-22s %-30s %-8s %s\n", "MAP", "direction", "image", "axis view");
    for (size_t v = 0; v < n; v++) {
        sc_camera *cam = NULL;
        if (sc_store_map_camera(s, &maps[v], &cam) != SC_OK)
            continue;
        sc_camera_info ci;
        sc_camera_get_info(cam, &ci);
        sc_camera_destroy(cam);
        char name[32], dir[64];
        sc_view_map_format(&maps[v], name);
        snprintf(dir, sizeof dir, "(%.4g, %.4g, %.4g)", ci.dir[0] + 0.0, ci.dir[1] + 0.0,
                 ci.dir[2] + 0.0);
        /* mirrored: the served frame's right is -(G right) */
        const char *axis = "";
        for (int a = 0; a < 6; a++)
            if (has_axis[a] && sc_view_map_equal(&axis_map[a], &maps[v]))
                axis = AXES[a];
        int det = 1, inv = 0;
        for (int a = 0; a < 3; a++) {
            det *= maps[v].sign[a];
            for (int b = a + 1; b < 3; b++)
                inv += maps[v].perm[a] > maps[v].perm[b];
        }
        det *= inv % 2 ? -1 : 1;
        int mirrored = (det < 0) != (maps[v].reversed != 0);
        printf("  %-22s %-30s %-8s %s\n", name, dir, mirrored ? "mirrored" : "as is", axis);
    }
    sc_store_close(s);
    sc_context_destroy(ctx);
    return CLI_OK;
}
