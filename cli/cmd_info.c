/* cmd_info.c -- `splinecast info STORE`: what a store holds. */
#include "cli_args.h"
#include "cli_commands.h"

#include "splinecast_store.h"
#ifdef SPLINECAST_HAVE_SCENES
#include "splinecast_scene.h"
#endif

#include <stdio.h>
#include <string.h>

static const char HELP[] =
    "usage: splinecast info STORE\n"
    "\n"
    "Print a store's view (mesh, orders, domain, placement, camera), its\n"
    "quantization, size, bytes per stored weight, number of entries and the\n"
    "histogram of footprint sizes.  The header and index are checked.  For a\n"
    "scene store (preprocess --scene), the global coefficient numbering and the\n"
    "same for each patch's store.\n";

/* Everything the header and index say about one store. */
static void print_store(const char *name, const sc_store *s)
{
    sc_store_info in;
    sc_store_get_info(s, &in);
    const sc_camera_info *c = &in.camera;
    printf("store        %s (format version %u)\n", name, in.version);
    printf("mesh         %d x %d x %d, orders %d,%d,%d, domain %s\n", in.dims[0], in.dims[1],
           in.dims[2], in.orders[0], in.orders[1], in.orders[2],
           in.domain == SC_DOMAIN_FULL ? "full" : "valid");
    printf("placement    [%g %g %g | %g; %g %g %g | %g; %g %g %g | %g]\n", in.placement[0],
           in.placement[1], in.placement[2], in.placement[3], in.placement[4], in.placement[5],
           in.placement[6], in.placement[7], in.placement[8], in.placement[9], in.placement[10],
           in.placement[11]);
    if (c->projection == SC_ORTHOGRAPHIC)
        printf("camera       orthographic %dx%d, dir (%.6g, %.6g, %.6g), centre (%.6g, %.6g, "
               "%.6g), pixel %.6g\n",
               c->width, c->height, c->dir[0], c->dir[1], c->dir[2], c->center[0], c->center[1],
               c->center[2], c->pixel_size);
    else
        printf("camera       perspective %dx%d, eye (%.6g, %.6g, %.6g), dir (%.6g, %.6g, %.6g), "
               "fovy %.6g\n",
               c->width, c->height, c->eye[0], c->eye[1], c->eye[2], c->dir[0], c->dir[1],
               c->dir[2], c->fovy_deg);
    printf("quantization %d bits, bound %s, seed %llu, paper bound %.6g, largest weight %.6g\n",
           in.bits, in.bound == SC_BOUND_PAPER ? "paper" : "tight", (unsigned long long)in.seed,
           in.paper_bound, in.max_weight);
    printf("editable     %d:%d,%d:%d,%d:%d%s\n", in.editable_lo[0], in.editable_hi[0],
           in.editable_lo[1], in.editable_hi[1], in.editable_lo[2], in.editable_hi[2],
           in.has_base ? " (the rest baked into a base image)" : " (the whole mesh)");
    printf("pages        %llu (%d x %d x %d bricks of %d^3)\n", (unsigned long long)in.page_count,
           in.pages[0], in.pages[1], in.pages[2], in.brick[0]);
    printf("size         %llu bytes (%.1f MB)\n", (unsigned long long)in.file_bytes,
           in.file_bytes / 1e6);
    printf("entries      %llu over %llu coefficients\n", (unsigned long long)in.entries,
           (unsigned long long)in.coefficients);
    if (in.entries)
        printf("bytes/weight %.3f total (%.3f weights, %.3f pixel indices and offsets)\n",
               (double)in.file_bytes / in.entries, (double)in.weight_bytes / in.entries,
               (double)in.index_bytes / in.entries);
    printf("footprints   (pixels: coefficients)\n");
    for (int b = 0; b < SC_STORE_HIST_BINS; b++) {
        if (!in.hist[b])
            continue;
        if (b == 0)
            printf("  %20s: %llu\n", "0", (unsigned long long)in.hist[b]);
        else {
            char range[48];
            snprintf(range, sizeof range, "%llu..%llu", 1ull << (b - 1), (1ull << b) - 1);
            printf("  %20s: %llu\n", range, (unsigned long long)in.hist[b]);
        }
    }
}

int cli_cmd_info(int argc, char **argv)
{
    const char *path = NULL;
    int rc = cli_store_argument(argc, argv, "info", HELP, &path);
    if (rc >= 0)
        return rc;
    sc_context *ctx = sc_context_create(NULL);
    if (!ctx)
        return CLI_FAIL;
    sc_store *s = NULL;
    sc_status st = sc_store_open(ctx, path, NULL, &s);
#ifdef SPLINECAST_HAVE_SCENES
    if (st == SC_UNSUPPORTED) { /* perhaps a scene store: each patch's store */
        sc_scene_store *ss = NULL;
        if ((st = sc_scene_store_open(ctx, path, NULL, &ss)) == SC_OK) {
            int n = sc_scene_store_patch_count(ss);
            printf("scene store  %s: %d patches, %llu coefficients in the global numbering\n",
                   path, n, (unsigned long long)sc_scene_store_first_coefficient(ss, n));
            for (int p = 0; p < n; p++) {
                char name[64];
                snprintf(name, sizeof name, "patch %d", p);
                printf("\n%s: global coefficients %llu..%llu\n", name,
                       (unsigned long long)sc_scene_store_first_coefficient(ss, p),
                       (unsigned long long)sc_scene_store_first_coefficient(ss, p + 1) - 1);
                print_store(name, sc_scene_store_patch(ss, p));
            }
            sc_scene_store_close(ss);
            sc_context_destroy(ctx);
            return CLI_OK;
        }
    }
#endif
    if (st != SC_OK) {
        cli_report(ctx, "info");
        sc_context_destroy(ctx);
        return CLI_USAGE;
    }
    print_store(path, s);
    sc_store_close(s);
    sc_context_destroy(ctx);
    return CLI_OK;
}
