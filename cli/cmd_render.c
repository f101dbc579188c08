/* cmd_render.c -- `splinecast render`: direct render, no store. */
#include "cli_args.h"
#include "cli_commands.h"

#include <stdio.h>
#include <string.h>

static const char HELP[] =
    "usage: splinecast render --coeffs FILE.npy [FLAGS]\n"
    "\n"
    "Integrate the volume exactly along one ray per pixel and write the\n"
    "optical depth (and, with --iso, the shaded iso-surface).\n"
    "\n";

int cli_cmd_render(int argc, char **argv)
{
    cli_view v;
    cli_view_init(&v);
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            printf("%s%s", HELP, CLI_VIEW_HELP);
            return CLI_OK;
        }
        int k = cli_view_flag(&v, argc, argv, &i);
        if (k < 0)
            return CLI_USAGE;
        if (k == 0) {
            fprintf(stderr, "splinecast render: unknown flag '%s' (see --help)\n", argv[i]);
            return CLI_USAGE;
        }
    }
    if (!cli_view_finish(&v, "render"))
        return CLI_USAGE;
    if (!v.coeffs) {
        fprintf(stderr, "splinecast render: --coeffs FILE.npy is required\n");
        return CLI_USAGE;
    }
    if (!v.out && !v.png) {
        fprintf(stderr, "splinecast render: give --out FILE.exr and/or --png FILE.png\n");
        return CLI_USAGE;
    }
    sc_context *ctx = sc_context_create(NULL);
    if (!ctx) {
        fprintf(stderr, "splinecast render: out of memory\n");
        return CLI_FAIL;
    }
    sc_volume *vol = NULL;
    int rc;
    if (cli_load_volume(ctx, &v, &vol) != SC_OK) {
        cli_report(ctx, "render");
        rc = CLI_USAGE;
    } else {
        double dt;
        rc = cli_render_and_write(ctx, "render", &v, vol, "render", v.out, v.png, &dt);
        if (rc == CLI_OK)
            fprintf(stderr, "render: %dx%d in %.3f s\n", (int)v.cam.width, (int)v.cam.height, dt);
    }
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
    return rc;
}
