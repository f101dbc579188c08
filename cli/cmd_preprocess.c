/* cmd_preprocess.c -- `splinecast preprocess`: build a weight store. */
#include "cli_args.h"
#include "cli_commands.h"
#include "cli_paths.h"
#ifdef SPLINECAST_HAVE_SCENES
#include "cli_scene.h"
#endif

#include "splinecast_store.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char HELP[] =
    "usage: splinecast preprocess --coeffs FILE.npy [VIEW FLAGS] -o STORE [FLAGS]\n"
    "       splinecast preprocess --scene FILE.json [VIEW FLAGS] -o STORE [FLAGS]\n"
    "\n"
    "Store, for the view, every coefficient's footprint (the pixels its weight\n"
    "reaches).  An orthographic view gets a table store by default: one footprint\n"
    "table serves every interior coefficient (its weights within about 1e-9 of\n"
    "exact), the boundary shell is integrated exactly when edited, and a render\n"
    "through it is exact.  A perspective view (or --footprints pages) gets pages:\n"
    "every footprint with its weights quantized to --bits bits with error\n"
    "dispersion.  The mesh comes from --coeffs; its values matter only with\n"
    "--editable (pages) and --frame content: without them only the .npy's header\n"
    "is read (the values are never loaded).\n"
    "With --scene, one store over all the scene's patches (docs/scenes.md), the\n"
    "view framing the whole scene; --editable is then refused.\n"
    "\n"
    "Store:\n"
    "  -o, --output STORE       the store file (written atomically)\n"
    "  --footprints table|pages the kind of store (default: table for orthographic\n"
    "                           views, pages for perspective ones)\n"
    "  --table-nodes N          nodes a pixel of the footprint table, 1..256 (default:\n"
    "                           as many as put 960 nodes across a footprint)\n"
    "Pages:\n"
    "  --bits B                 bits per weight, 4..16 (default 8)\n"
    "  --bound tight|paper      quantization bound: the largest weight in each page\n"
    "                           (tight, default) or the a-priori bound of the paper\n"
    "  --seed S                 dither seed (default 1)\n"
    "  --brick N                coefficients per page edge (default 8)\n"
    "  --mem SIZE               memory for finished pages awaiting writing (default 64M)\n"
    "  --editable i0:i1,j0:j1,k0:k1\n"
    "                           store only these coefficients (half-open ranges); the\n"
    "                           others are baked into a base image from --coeffs\n"
    "  --shard K/N              write part K of N (1 <= K <= N) in place of the store:\n"
    "                           a contiguous range of the pages, balanced by their\n"
    "                           estimated entries; 'splinecast merge' joins the N parts\n"
    "                           into the store byte for byte (page stores only)\n"
    "\n";

/* "i0:i1,j0:j1,k0:k1" */
static int parse_editable(const char *s, int32_t lo[3], int32_t hi[3])
{
    const char *p = s;
    for (int a = 0; a < 3; a++) {
        char *end;
        long x = strtol(p, &end, 10);
        if (end == p || *end != ':')
            return 0;
        p = end + 1;
        long y = strtol(p, &end, 10);
        if (end == p || (a < 2 && *end != ',') || (a == 2 && *end != '\0') || x < 0 ||
            y <= x || y > 1 << 30)
            return 0;
        lo[a] = (int32_t)x;
        hi[a] = (int32_t)y;
        p = end + 1;
    }
    return 1;
}

int cli_cmd_preprocess(int argc, char **argv)
{
    cli_view v;
    cli_view_init(&v, "preprocess", CLI_GROUP_VOLUME | CLI_GROUP_CAMERA | CLI_GROUP_THREADS);
    sc_preprocess_opts po;
    sc_preprocess_opts_init(&po);
    const char *store = NULL, *scene = NULL;
    for (int i = 1; i < argc; i++) {
        const char *f = argv[i];
        if (!strcmp(f, "--help") || !strcmp(f, "-h")) {
            fputs(HELP, stdout);
            cli_view_help(stdout, v.accept);
            return CLI_OK;
        }
        int k = cli_view_flag(&v, argc, argv, &i);
        if (k < 0)
            return CLI_USAGE;
        if (k > 0)
            continue;
        const char *val = i + 1 < argc ? argv[i + 1] : NULL;
        double x;
        if (!strcmp(f, "-o") || !strcmp(f, "--output")) {
            if (!val)
                goto missing;
            store = val;
        } else if (!strcmp(f, "--scene")) {
            if (!val)
                goto missing;
            scene = val;
        } else if (!strcmp(f, "--footprints")) {
            if (val && !strcmp(val, "table"))
                po.footprints = SC_FOOTPRINTS_TABLE;
            else if (val && !strcmp(val, "pages"))
                po.footprints = SC_FOOTPRINTS_PAGES;
            else {
                fprintf(stderr, "splinecast preprocess: --footprints %s: expected table or pages\n",
                        val ? val : "(missing)");
                return CLI_USAGE;
            }
        } else if (!strcmp(f, "--table-nodes")) {
            if (!val || !cli_parse_list(val, &x, 1) || x != floor(x) || x < 1 || x > 256) {
                fprintf(stderr,
                        "splinecast preprocess: --table-nodes %s: expected an integer 1..256\n",
                        val ? val : "(missing)");
                return CLI_USAGE;
            }
            po.table_nodes = (int)x;
        } else if (!strcmp(f, "--bits")) {
            if (!val || !cli_parse_list(val, &x, 1) || x != floor(x) || x < 4 || x > 16) {
                fprintf(stderr, "splinecast preprocess: --bits %s: expected an integer 4..16\n",
                        val ? val : "(missing)");
                return CLI_USAGE;
            }
            po.bits = (int)x;
        } else if (!strcmp(f, "--bound")) {
            if (val && !strcmp(val, "tight"))
                po.bound = SC_BOUND_TIGHT;
            else if (val && !strcmp(val, "paper"))
                po.bound = SC_BOUND_PAPER;
            else {
                fprintf(stderr, "splinecast preprocess: --bound %s: expected tight or paper\n",
                        val ? val : "(missing)");
                return CLI_USAGE;
            }
        } else if (!strcmp(f, "--seed")) {
            char *end;
            if (!val)
                goto missing;
            /* strtoull accepts "-1" (wrapping it) and saturates on
             * overflow: refuse both. */
            errno = 0;
            po.seed = strtoull(val, &end, 0);
            if (end == val || *end || errno == ERANGE || strchr(val, '-') || isspace((unsigned char)*val)) {
                fprintf(stderr,
                        "splinecast preprocess: --seed %s: expected an integer 0..%llu\n", val,
                        (unsigned long long)UINT64_MAX);
                return CLI_USAGE;
            }
        } else if (!strcmp(f, "--brick")) {
            if (!val || !cli_parse_list(val, &x, 1) || x != floor(x) || x < 1 || x > 64) {
                fprintf(stderr, "splinecast preprocess: --brick %s: expected an integer 1..64\n",
                        val ? val : "(missing)");
                return CLI_USAGE;
            }
            po.brick = (int)x;
        } else if (!strcmp(f, "--mem")) {
            if (!val || !cli_parse_bytes(val, &po.mem_budget)) {
                fprintf(stderr, "splinecast preprocess: --mem %s: expected a size like 64M\n",
                        val ? val : "(missing)");
                return CLI_USAGE;
            }
        } else if (!strcmp(f, "--shard")) {
            int k = 0, n = 0, used = 0;
            if (!val || sscanf(val, "%d/%d%n", &k, &n, &used) != 2 || val[used] || n < 1 ||
                n > 65536 || k < 1 || k > n) {
                fprintf(stderr, "splinecast preprocess: --shard %s: expected K/N with 1 <= K <= "
                                "N <= 65536\n", val ? val : "(missing)");
                return CLI_USAGE;
            }
            po.shard_index = k;
            po.shard_count = n;
            if (po.footprints == SC_FOOTPRINTS_AUTO)
                po.footprints = SC_FOOTPRINTS_PAGES; /* parts are of page stores */
        } else if (!strcmp(f, "--editable")) {
            if (!val || !parse_editable(val, po.editable_lo, po.editable_hi)) {
                fprintf(stderr,
                        "splinecast preprocess: --editable %s: expected i0:i1,j0:j1,k0:k1 with "
                        "i0 < i1 etc.\n",
                        val ? val : "(missing)");
                return CLI_USAGE;
            }
            po.has_editable = 1;
        } else {
            fprintf(stderr, "splinecast preprocess: unknown flag '%s' (see --help)\n", f);
            return CLI_USAGE;
        }
        i++;
        continue;
    missing:
        fprintf(stderr, "splinecast preprocess: %s needs a value\n", f);
        return CLI_USAGE;
    }
    if (!cli_view_finish(&v, "preprocess"))
        return CLI_USAGE;
    if (!!v.coeffs == !!scene || !store) {
        fprintf(stderr, "splinecast preprocess: --coeffs FILE.npy (or --scene FILE.json) and -o "
                        "STORE are required\n");
        return CLI_USAGE;
    }
    if (v.shading || v.extremum || v.out || v.png) {
        fprintf(stderr, "splinecast preprocess: --iso, --iso-below, --mip, --minip, --out and "
                        "--png belong to render (a store holds weights, not an image)\n");
        return CLI_USAGE;
    }
    const char *inputs[] = {v.coeffs, scene, v.volume};
    if (!cli_outputs_ok("preprocess", inputs, 3, &store, 1))
        return CLI_USAGE;
    po.threads = v.threads;
    if (scene && po.shard_count) {
        fprintf(stderr, "splinecast preprocess: --shard is for a volume's store, not a scene's\n");
        return CLI_USAGE;
    }
    if (scene) {
#ifdef SPLINECAST_HAVE_SCENES
        return cli_scene_preprocess(&v, scene, store, &po);
#else
        fprintf(stderr, "splinecast preprocess: built without scenes (-DSPLINECAST_SCENES=OFF)\n");
        return CLI_USAGE;
#endif
    }
    sc_context *ctx = sc_context_create(NULL);
    if (!ctx)
        return CLI_FAIL;
    sc_volume *vol = NULL;
    sc_camera *cam = NULL;
    double *data = NULL, *zeros = NULL;
    int rc = CLI_FAIL;
    /* The values matter only for the base image of an editable region and
     * for framing the content: else the mesh is read from the header alone
     * (a mesh larger than memory preprocesses in the memory of its pages) */
    sc_status lst = po.has_editable || v.frame_content
                        ? cli_load_volume(ctx, &v, &vol, &data)
                        : cli_load_geometry(ctx, &v, &vol, &zeros);
    if (lst == SC_OK && !cli_view_resolve(ctx, "preprocess", &v, vol)) {
        rc = CLI_USAGE;
        goto done;
    }
    if (!vol || sc_camera_create(ctx, &v.cam, vol, &cam) != SC_OK) {
        cli_report(ctx, "preprocess");
        rc = CLI_USAGE;
        goto done;
    }
    cli_progress prog;
    cli_progress_init(&prog, "preprocess");
    po.progress = cli_progress_cb;
    po.progress_user = &prog;
    double t0 = cli_now();
    sc_status st = sc_preprocess(vol, cam, store, &po);
    double dt = cli_now() - t0;
    cli_progress_done(&prog);
    if (st != SC_OK) {
        cli_report(ctx, "preprocess");
        rc = st == SC_INVALID_ARGUMENT || st == SC_RANGE ? CLI_USAGE : CLI_FAIL;
        goto done;
    }
    if (po.shard_count) {
        uint64_t first = 0, count = 0;
        sc_preprocess_shard_pages(vol, cam, &po, po.shard_index, po.shard_count, &first, &count);
        if (count)
            printf("wrote %s: part %d of %d, pages %llu..%llu (%llu pages), %.2f s\n", store,
                   po.shard_index, po.shard_count, (unsigned long long)first,
                   (unsigned long long)(first + count - 1), (unsigned long long)count, dt);
        else
            printf("wrote %s: part %d of %d, no pages (the split left this shard empty), "
                   "%.2f s\n", store, po.shard_index, po.shard_count, dt);
        rc = CLI_OK;
        goto done;
    }
    sc_store *s = NULL;
    if (sc_store_open(ctx, store, NULL, &s) != SC_OK) {
        cli_report(ctx, "preprocess");
        goto done;
    }
    sc_store_info in;
    sc_store_get_info(s, &in);
    sc_table_info t;
    sc_store_table_info(s, &t);
    sc_store_close(s);
    if (t.kind != SC_TABLE_NONE)
        printf("wrote %s: table store (%s), weights within %.3g of the largest, %.1f MB, "
               "%.2f s\n",
               store, t.kind == SC_TABLE_AXIS ? "axis view, closed form" : "interpolated",
               2 * t.max_error / t.max_weight, in.file_bytes / 1e6, dt);
    else
        printf("wrote %s: %llu entries, %.1f MB, %.3f bytes per weight, %.2f s\n", store,
               (unsigned long long)in.entries, in.file_bytes / 1e6,
               in.entries ? (double)in.file_bytes / in.entries : 0.0, dt);
    rc = CLI_OK;
done:
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_free(ctx, data);
    free(zeros);
    sc_context_destroy(ctx);
    return rc;
}
