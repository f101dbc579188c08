/* cmd_info.c -- `splinecast info STORE`: what a store holds. */
#include "cli_args.h"
#include "cli_commands.h"
#include "cli_geometry.h"

#include "splinecast_store.h"
#ifdef SPLINECAST_HAVE_SCENES
#include "splinecast_fit.h"
#include "splinecast_scene.h"
#endif

#include <stdio.h>
#include <string.h>

static const char HELP[] =
    "usage: splinecast info STORE | VOLUME.json\n"
    "\n"
    "Print a store's view (mesh, orders, domain, placement, camera), its\n"
    "quantization, size, bytes per stored weight, number of entries and the\n"
    "histogram of footprint sizes.  The header and index are checked.  For a\n"
    "scene store (preprocess --scene), the global coefficient numbering and the\n"
    "same for each patch's store.  For a volume file (splinecast fit), its\n"
    "coefficients, orders and the geometry of the samples it interpolates:\n"
    "spacing, world box, axis orientation codes (as nibabel's aff2axcodes) and\n"
    "whether the axes are oblique, and a percentile summary of the coefficients\n"
    "with Otsu's threshold (levels to choose --iso or --window from).\n";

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
    sc_table_info t;
    sc_store_table_info(s, &t);
    printf("editable     %d:%d,%d:%d,%d:%d%s\n", in.editable_lo[0], in.editable_hi[0],
           in.editable_lo[1], in.editable_hi[1], in.editable_lo[2], in.editable_hi[2],
           in.has_base ? " (the rest baked into a base image)" : " (the whole mesh)");
    printf("size         %llu bytes (%.1f MB)\n", (unsigned long long)in.file_bytes,
           in.file_bytes / 1e6);
    if (t.kind != SC_TABLE_NONE) {
        /* a table store: the table, and what is left to exact integration */
        printf("footprints   table\n");
        if (t.kind == SC_TABLE_AXIS)
            printf("table        axis view: closed form, exact; %llu bytes\n",
                   (unsigned long long)t.bytes);
        else
            printf("table        %d nodes a pixel, %s interpolation, one footprint of %.1f x "
                   "%.1f pixels; %llu bytes (%.1f MB) of %llu\n",
                   t.nodes, t.taps == 4 ? "cubic" : "linear", t.footprint[0], t.footprint[1],
                   (unsigned long long)t.bytes, t.bytes / 1e6, (unsigned long long)in.file_bytes);
        printf("table error  largest %.3g, rms %.3g of the largest weight %.6g (every weight "
               "within %.3g)\n",
               t.max_error / t.max_weight, t.rms_error / t.max_weight, t.max_weight,
               2 * t.max_error / t.max_weight);
        printf("coefficients %llu interior (from the table), %llu on the boundary shell "
               "(integrated exactly when edited)\n",
               (unsigned long long)t.interior, (unsigned long long)t.boundary);
        return;
    }
    printf("footprints   pages\n");
    printf("quantization %d bits, bound %s, seed %llu, paper bound %.6g, largest weight %.6g\n",
           in.bits, in.bound == SC_BOUND_PAPER ? "paper" : "tight", (unsigned long long)in.seed,
           in.paper_bound, in.max_weight);
    printf("pages        %llu (%d x %d x %d bricks of %d^3)\n", (unsigned long long)in.page_count,
           in.pages[0], in.pages[1], in.pages[2], in.brick[0]);
    printf("entries      %llu over %llu coefficients\n", (unsigned long long)in.entries,
           (unsigned long long)in.coefficients);
    if (in.entries)
        printf("bytes/weight %.3f total (%.3f weights, %.3f pixel indices and offsets)\n",
               (double)in.file_bytes / in.entries, (double)in.weight_bytes / in.entries,
               (double)in.index_bytes / in.entries);
    printf("histogram    footprint pixels: coefficients\n");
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

#ifdef SPLINECAST_HAVE_SCENES
/* A volume file: its coefficients and the samples they interpolate. */
static int print_volume(sc_context *ctx, const char *path)
{
    sc_volume_desc d;
    char npy[4096];
    int64_t dims[3];
    if (sc_volume_file_load(ctx, path, &d, NULL, npy, sizeof npy) != SC_OK ||
        sc_npy_shape(ctx, npy, dims) != SC_OK) {
        cli_report(ctx, "info");
        return CLI_USAGE;
    }
    /* the fit's layout for these orders: its pads and the samples' shift */
    sc_fit_layout L;
    int32_t two[3] = {2, 2, 2};
    if (sc_fit_layout_make(ctx, two, d.order, &L) != SC_OK) {
        cli_report(ctx, "info");
        return CLI_USAGE;
    }
    int64_t n[3];
    double aff[12];
    for (int a = 0; a < 3; a++)
        n[a] = dims[a] - 2 * L.pad[a];
    for (int r = 0; r < 3; r++) {
        double t = d.placement[4 * r + 3];
        for (int c = 0; c < 3; c++) {
            aff[4 * r + c] = d.placement[4 * r + c];
            t += d.placement[4 * r + c] * L.shift[c];
        }
        aff[4 * r + 3] = t;
    }
    printf("volume       %s\n", path);
    printf("coefficients %s: %lld x %lld x %lld, orders %d,%d,%d, domain %s\n", npy,
           (long long)dims[0], (long long)dims[1], (long long)dims[2], d.order[0], d.order[1],
           d.order[2], d.domain == SC_DOMAIN_FULL ? "full" : "valid");
    cli_print_geometry("", n, aff);
    if (!cli_print_values_file(ctx, "values", npy)) {
        cli_report(ctx, "info");
        return CLI_USAGE;
    }
    return CLI_OK;
}
#endif

int cli_cmd_info(int argc, char **argv)
{
    const char *path = NULL;
    int rc = cli_store_argument(argc, argv, "info", HELP, &path);
    if (rc >= 0)
        return rc;
    sc_context *ctx = sc_context_create(NULL);
    if (!ctx)
        return CLI_FAIL;
#ifdef SPLINECAST_HAVE_SCENES
    size_t pl = strlen(path);
    if (pl > 5 && !strcmp(path + pl - 5, ".json")) {
        rc = print_volume(ctx, path);
        sc_context_destroy(ctx);
        return rc;
    }
#endif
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
