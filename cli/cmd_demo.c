/* cmd_demo.c -- `splinecast demo`: the built-in scene end to end. */
#include "cli_args.h"
#include "cli_commands.h"
#include "demo_scene.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static const char HELP[] =
    "usage: splinecast demo [--out-dir DIR] [--size WxH] [--mesh N] [--threads N]\n"
    "\n"
    "Build the built-in scene in memory (a garden chair, the paper's Fig. 8, as\n"
    "N^3 cubic coefficients, default N = 100; 0 = empty, 100 = solid), render it\n"
    "transparent and shaded (iso 50), and write EXR and PNG files into DIR\n"
    "(default splinecast-demo).  Prints what it wrote and how long each step took.\n";

int cli_cmd_demo(int argc, char **argv)
{
    const char *dir = "splinecast-demo";
    cli_view v;
    cli_view_init(&v);
    int n = 100;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(HELP, stdout);
            return CLI_OK;
        }
        if (!strcmp(argv[i], "--out-dir") && i + 1 < argc) {
            dir = argv[++i];
        } else if (!strcmp(argv[i], "--mesh") && i + 1 < argc) {
            double x;
            if (!cli_parse_list(argv[++i], &x, 1) || x < 4 || x > 1024 || x != (int)x) {
                fprintf(stderr, "splinecast demo: --mesh %s: expected an integer 4..1024\n", argv[i]);
                return CLI_USAGE;
            }
            n = (int)x;
        } else if (!strcmp(argv[i], "--size") || !strcmp(argv[i], "--threads")) {
            if (cli_view_flag(&v, argc, argv, &i) < 0)
                return CLI_USAGE;
        } else {
            fprintf(stderr, "splinecast demo: unknown flag '%s' (see --help)\n", argv[i]);
            return CLI_USAGE;
        }
    }
    if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "splinecast demo: cannot create %s: %s\n", dir, strerror(errno));
        return CLI_FAIL;
    }
    sc_context *ctx = sc_context_create(NULL);
    double *P = malloc(sizeof(double) * (size_t)n * n * n);
    if (!ctx || !P) {
        fprintf(stderr, "splinecast demo: out of memory\n");
        free(P);
        sc_context_destroy(ctx);
        return CLI_FAIL;
    }
    double t0 = cli_now();
    demo_chair(n, P);
    printf("scene: chair, %d^3 cubic coefficients, built in %.3f s\n", n, cli_now() - t0);
    sc_volume_desc vd;
    sc_volume_desc_init(&vd);
    vd.dims[0] = vd.dims[1] = vd.dims[2] = n;
    vd.coeffs = P;
    vd.copy_coeffs = 0; /* P outlives the volume */
    sc_volume *vol = NULL;
    int rc = CLI_FAIL;
    if (sc_volume_create(ctx, &vd, &vol) != SC_OK) {
        cli_report(ctx, "demo");
        goto done;
    }
    /* From the front, a little to the left and above. */
    v.cam.dir[0] = 0.55;
    v.cam.dir[1] = -0.45;
    v.cam.dir[2] = -1.0;
    char out[4096], png[4096];
    const char *names[2] = {"transparent", "shaded"};
    for (int pass = 0; pass < 2; pass++) {
        v.shading = pass;
        snprintf(out, sizeof out, "%s/%s.exr", dir, names[pass]);
        snprintf(png, sizeof png, "%s/%s.png", dir, names[pass]);
        double dt;
        rc = cli_render_and_write(ctx, "demo", &v, vol, names[pass], out, png, &dt);
        if (rc != CLI_OK)
            goto done;
        printf("%s render: %dx%d in %.3f s\n", names[pass], (int)v.cam.width,
               (int)v.cam.height, dt);
    }
    rc = CLI_OK;
done:
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
    free(P);
    return rc;
}
