/* main.c -- the splinecast command: subcommand dispatch and help. */
#include "cli_args.h"
#include "cli_commands.h"
#include "cli_interrupt.h"
#ifdef SPLINECAST_HAVE_SCENES
#include "splinecast_samples.h"
#endif

#include <stdio.h>
#include <string.h>

static const char USAGE[] =
    "usage: splinecast COMMAND [FLAGS]\n"
    "\n"
    "Exact direct rendering of trivariate B-spline volumes (Raviv & Elber).\n"
    "\n"
    "Commands:\n"
    "  fit         fit sampled data (NIfTI, TIFF, .npy, raw) to coefficients and a\n"
    "              volume file\n"
    "  render      render a volume (or a scene of patches) to OpenEXR / PNG, directly\n"
    "              or through a store\n"
    "  preprocess  build a weight store for one view (or one shard of it)\n"
    "  merge       join a store's shards into the store, or into a manifest\n"
    "  info        describe a store\n"
    "  views       list the views a store serves through the symmetry rule\n"
    "  sculpt      apply an edit script through a store (or storeless), write frames\n"
    "  demo        build the built-in chair scene, render it transparent and shaded\n"
    "\n"
    "Run 'splinecast COMMAND --help' for the flags of a command.\n"
    "Exit status: 0 success, 1 failure while working, 2 bad usage or input file.\n";

static int run(int argc, char **argv)
{
    if (argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") ||
        !strcmp(argv[1], "help")) {
        fputs(USAGE, argc < 2 ? stderr : stdout);
        return argc < 2 ? CLI_USAGE : CLI_OK;
    }
    const char *cpu_why;
    if (sc_cpu_status(&cpu_why) != SC_OK) {
        fprintf(stderr, "splinecast: %s\n", cpu_why);
        return CLI_USAGE;
    }
    if (!strcmp(argv[1], "--version")) {
        printf("splinecast %s\n", sc_version_string());
        printf("kernels: %s\n", sc_cpu_path());
#ifdef SPLINECAST_HAVE_SCENES
        printf("samples in: npy raw%s%s\n", sc_samples_have(SC_SAMPLES_NIFTI) ? " nifti" : "",
               sc_samples_have(SC_SAMPLES_TIFF) ? " tiff" : "");
#else
        printf("samples in: none (built without scenes: no fit)\n");
#endif
        return CLI_OK;
    }
    if (!strcmp(argv[1], "fit")) {
#ifdef SPLINECAST_HAVE_SCENES
        return cli_cmd_fit(argc - 1, argv + 1);
#else
        fprintf(stderr, "splinecast fit: built without scenes (volume files are JSON: "
                        "-DSPLINECAST_SCENES=ON)\n");
        return CLI_USAGE;
#endif
    }
    if (!strcmp(argv[1], "render"))
        return cli_cmd_render(argc - 1, argv + 1);
    if (!strcmp(argv[1], "preprocess"))
        return cli_cmd_preprocess(argc - 1, argv + 1);
    if (!strcmp(argv[1], "merge"))
        return cli_cmd_merge(argc - 1, argv + 1);
    if (!strcmp(argv[1], "sculpt"))
        return cli_cmd_sculpt(argc - 1, argv + 1);
    if (!strcmp(argv[1], "views"))
        return cli_cmd_views(argc - 1, argv + 1);
    if (!strcmp(argv[1], "info"))
        return cli_cmd_info(argc - 1, argv + 1);
    if (!strcmp(argv[1], "demo"))
        return cli_cmd_demo(argc - 1, argv + 1);
    fprintf(stderr, "splinecast: unknown command '%s'\n\n%s", argv[1], USAGE);
    return CLI_USAGE;
}

int main(int argc, char **argv)
{
    cli_interrupt_install();
    int rc = run(argc, argv);
    fflush(stdout);
    cli_interrupt_finish(); /* interrupted: die of that signal, after cleaning up */
    return rc;
}
