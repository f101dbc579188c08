/* cmd_demo.c -- `splinecast demo`: the built-in scene end to end. */
#include "cli_args.h"
#include "cli_commands.h"
#include "demo_scene.h"
#include "sculpt.h"
#include "sculpt_outputs.h"

#include "sc_file.h"

#include "splinecast_store.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char HELP[] =
    "usage: splinecast demo [--out-dir DIR] [--size WxH] [--mesh N] [--threads N]\n"
    "\n"
    "Build the built-in scene in memory (a garden chair, the paper's Fig. 8, as\n"
    "N^3 cubic coefficients, default N = 100; 0 = empty, 100 = solid), render it\n"
    "transparent and shaded (iso 50), and write EXR and PNG files into DIR\n"
    "(default splinecast-demo).  Then sculpt it as the paper's Fig. 10 does a\n"
    "face: preprocess a store for the view (a footprint table) with an editable\n"
    "region over the backrest, and grow two horns on the posts with a scripted\n"
    "stroke of brushes (DIR/horns.txt), writing frames into DIR/frames.  Prints\n"
    "what it wrote and how long each step took.\n";

/* Two horns on the backrest posts: brush stamps rising from the top of each
 * post, leaning outwards and thinning.  Design units are the 100^3 mesh. */
static int write_horns(const char *path, double scale, int *brushes)
{
    sc_outfile out;
    if (sc__outfile_create(path, &out) != 0)
        return 0;
    int dfd = dup(out.fd);
    FILE *f = dfd >= 0 ? fdopen(dfd, "w") : NULL;
    if (!f) {
        if (dfd >= 0)
            close(dfd);
        sc__outfile_abort(&out);
        return 0;
    }
    fprintf(f, "# Two horns on the chair's backrest posts (splinecast demo).\n"
               "# brush add X Y Z RADIUS AMOUNT, world units; frames every 6 stamps.\n"
               "frame horns-00\n");
    int n = 0, frame = 1;
    for (int t = 0; t < 18; t++) {
        for (int side = 0; side < 2; side++) {
            double x = side ? 74 + 0.45 * t : 26 - 0.45 * t;
            double y = 86 + 0.8 * t, z = 25.5 - 0.25 * t, r = 4.6 - 0.17 * t;
            fprintf(f, "brush add %.3f %.3f %.3f %.3f %.1f\n", x * scale, y * scale, z * scale,
                    r * scale, 38.0);
            n++;
        }
        if (t % 6 == 5)
            fprintf(f, "frame horns-%02d\n", frame++);
    }
    fprintf(f, "brush smooth %.3f %.3f %.3f %.3f 0.5\n", 26 * scale, 92 * scale, 25 * scale,
            6 * scale);
    fprintf(f, "brush smooth %.3f %.3f %.3f %.3f 0.5\n", 74 * scale, 92 * scale, 25 * scale,
            6 * scale);
    fprintf(f, "frame horns-final\n");
    *brushes = n + 2;
    if (fclose(f) != 0) {
        sc__outfile_abort(&out);
        return 0;
    }
    return sc__outfile_commit(path, &out) == 0;
}

/* Preprocess the view with the backrest's top editable, then run the horn
 * script on a shaded session. */
static int demo_sculpt(sc_context *ctx, const char *dir, cli_view *v, sc_volume *vol, int n,
                       const double *P)
{
    double scale = n / 100.0;
    char store[4096], script_path[4096], frames[4096], npy[4096];
    snprintf(store, sizeof store, "%s/chair.scs", dir);
    snprintf(script_path, sizeof script_path, "%s/horns.txt", dir);
    snprintf(frames, sizeof frames, "%s/frames", dir);
    snprintf(npy, sizeof npy, "%s/chair.npy", dir);
    int brushes = 0;
    int64_t dims[3] = {n, n, n};
    if (!write_horns(script_path, scale, &brushes) || sc_npy_write(ctx, npy, P, 3, dims) != SC_OK) {
        fprintf(stderr, "splinecast demo: cannot write %s or %s\n", script_path, npy);
        return CLI_FAIL;
    }
    sc_camera *cam = NULL;
    if (sc_camera_create(ctx, &v->cam, vol, &cam) != SC_OK) {
        cli_report(ctx, "demo");
        return CLI_FAIL;
    }
    sc_preprocess_opts po;
    sc_preprocess_opts_init(&po);
    po.threads = v->threads;
    po.has_editable = 1;
    /* coefficient i sits at i + 2: the posts' tops and some room above */
    const double lo[3] = {12, 78, 12}, hi[3] = {88, 100, 40};
    for (int a = 0; a < 3; a++) {
        po.editable_lo[a] = (int32_t)(lo[a] * scale);
        po.editable_hi[a] = (int32_t)(hi[a] * scale) < n ? (int32_t)(hi[a] * scale) : n;
    }
    double t0 = cli_now();
    sc_status st = sc_preprocess(vol, cam, store, &po);
    double t_pre = cli_now() - t0;
    sc_camera_destroy(cam);
    sc_store *s = NULL;
    if (st != SC_OK || sc_store_open(ctx, store, NULL, &s) != SC_OK) {
        cli_report(ctx, "demo");
        return CLI_FAIL;
    }
    sc_store_info in;
    sc_store_get_info(s, &in);
    sc_table_info ti;
    sc_store_table_info(s, &ti);
    char kind[96];
    if (ti.kind != SC_TABLE_NONE)
        snprintf(kind, sizeof kind, "a footprint table (weights within %.1g of the largest)",
                 2 * ti.max_error / ti.max_weight);
    else
        snprintf(kind, sizeof kind, "%llu weights", (unsigned long long)in.entries);
    printf("store: %s, editable %d:%d,%d:%d,%d:%d, %s, %.1f MB, built in %.3f s\n", store,
           in.editable_lo[0], in.editable_hi[0], in.editable_lo[1], in.editable_hi[1],
           in.editable_lo[2], in.editable_hi[2], kind, in.file_bytes / 1e6, t_pre);
    script_mesh mesh = {{n, n, n}, {0, 0, 0}, {0, 0, 0}};
    memcpy(mesh.lo, in.editable_lo, sizeof mesh.lo);
    memcpy(mesh.hi, in.editable_hi, sizeof mesh.hi);
    script sc;
    char err[1024];
    int rc = CLI_FAIL;
    sc_session *ses = NULL;
    double *lat = NULL;
    if (!script_load(script_path, &mesh, 1, &sc, err, sizeof err)) {
        fprintf(stderr, "splinecast demo: %s\n", err);
        sc_store_close(s);
        return CLI_FAIL;
    }
    sc_session_opts so;
    sc_session_opts_init(&so);
    so.shading = 1;
    so.surface = v->surface; /* iso 50 and the default key light */
    so.threads = v->threads;
    t0 = cli_now();
    if (sc_session_create(ctx, s, P, &so, &ses) != SC_OK) {
        cli_report(ctx, "demo");
        goto out;
    }
    printf("sculpt session (shaded) ready in %.3f s\n", cli_now() - t0);
    sculpt_outputs outs;
    if (sculpt_outputs_begin(&outs, "demo", &sc, frames, NULL, 1, NULL, 1, NULL, 0) != CLI_OK)
        goto out;
    lat = malloc((sc.n + 1) * sizeof *lat);
    size_t nlat = 0;
    if (!lat)
        goto out;
    v->shading = 1;
    t0 = cli_now();
    static const char *const no_suffix[1] = {""};
    sculpt_target t = sculpt_session_target(ses);
    rc = sculpt_run(ctx, "demo", &t, &sc, sculpt_outputs_frame_dir(&outs), 1, v, no_suffix, NULL,
                    lat, &nlat);
    double t_all = cli_now() - t0;
    if (rc == CLI_OK && !sculpt_outputs_commit(&outs, "demo"))
        rc = CLI_FAIL;
    if (rc != CLI_OK)
        sculpt_outputs_abort(&outs);
    if (rc == CLI_OK) {
        double sum = 0;
        for (size_t x = 0; x < nlat; x++)
            sum += lat[x];
        double p50 = sculpt_percentile(lat, nlat, 0.5), p99 = sculpt_percentile(lat, nlat, 0.99);
        printf("sculpt: %zu brushes (shaded), %.2f ms each on average, p50 %.2f ms, p99 %.2f ms; "
               "%.2f s with %zu frames written\n",
               nlat, sum / nlat / 1e3, p50 / 1e3, p99 / 1e3, t_all, sc.frames);
        printf("re-run it: splinecast sculpt --store %s --coeffs %s --edits %s --frames %s "
               "--iso 50 --png\n", store, npy, script_path, frames);
    }
out:
    free(lat);
    script_free(&sc);
    sc_session_destroy(ses);
    sc_store_close(s);
    return rc;
}

int cli_cmd_demo(int argc, char **argv)
{
    const char *dir = "splinecast-demo";
    cli_view v;
    cli_view_init(&v, "demo", CLI_GROUP_CAMERA | CLI_GROUP_THREADS);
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
    v.shading = 0;
    rc = demo_sculpt(ctx, dir, &v, vol, n, P);
done:
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
    free(P);
    return rc;
}
