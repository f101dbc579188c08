/* cmd_merge.c -- `splinecast merge`: a store's parts into the store, or
 * into a manifest that opens as it. */
#include "cli_args.h"
#include "cli_commands.h"
#include "cli_paths.h"

#include "splinecast_store.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char HELP[] =
    "usage: splinecast merge -o STORE PART...\n"
    "       splinecast merge --manifest -o SET PART...\n"
    "\n"
    "Join the N parts that 'splinecast preprocess --shard K/N' wrote (K = 1..N,\n"
    "in any order) into one store, byte for byte the store preprocess writes\n"
    "without --shard for the same flags; every page's checksum is checked on the\n"
    "way.  With --manifest, write a small manifest listing the parts instead (they\n"
    "stay where they are): every command that reads a store reads a manifest.\n"
    "Missing, duplicated, overlapping, foreign (another view, mesh, bit depth,\n"
    "seed or shard count) and corrupt parts are refused, naming the file.\n"
    "\n"
    "  -o, --output FILE   the store (or manifest), written atomically\n"
    "  --manifest          write a manifest of the parts\n"
    "\n";

int cli_cmd_merge(int argc, char **argv)
{
    const char *out = NULL;
    int manifest = 0, nparts = 0;
    const char **parts = calloc((size_t)argc + 1, sizeof *parts);
    if (!parts) {
        fprintf(stderr, "splinecast merge: out of memory\n");
        return CLI_FAIL;
    }
    for (int i = 1; i < argc; i++) {
        const char *f = argv[i];
        if (!strcmp(f, "--help") || !strcmp(f, "-h")) {
            fputs(HELP, stdout);
            free(parts);
            return CLI_OK;
        }
        if (!strcmp(f, "-o") || !strcmp(f, "--output")) {
            if (i + 1 >= argc) {
                fprintf(stderr, "splinecast merge: %s needs a value\n", f);
                free(parts);
                return CLI_USAGE;
            }
            out = argv[++i];
        } else if (!strcmp(f, "--manifest")) {
            manifest = 1;
        } else if (f[0] == '-' && f[1]) {
            fprintf(stderr, "splinecast merge: unknown flag '%s' (see --help)\n", f);
            free(parts);
            return CLI_USAGE;
        } else {
            parts[nparts++] = f;
        }
    }
    if (!out || nparts == 0) {
        fprintf(stderr, "splinecast merge: -o FILE and at least one PART are required\n");
        free(parts);
        return CLI_USAGE;
    }
    if (!cli_outputs_ok("merge", parts, (size_t)nparts, &out, 1)) {
        free(parts);
        return CLI_USAGE;
    }
    sc_context *ctx = sc_context_create(NULL);
    if (!ctx) {
        free(parts);
        return CLI_FAIL;
    }
    sc_store_merge_opts mo;
    sc_store_merge_opts_init(&mo);
    mo.manifest = manifest;
    double t0 = cli_now();
    sc_status st = sc_store_merge(ctx, parts, nparts, out, &mo);
    double dt = cli_now() - t0;
    int rc = CLI_OK;
    if (st != SC_OK) {
        cli_report(ctx, "merge");
        rc = st == SC_IO || st == SC_OUT_OF_MEMORY ? CLI_FAIL : CLI_USAGE;
    } else {
        sc_store *s = NULL;
        if (sc_store_open(ctx, out, NULL, &s) != SC_OK) {
            cli_report(ctx, "merge");
            rc = CLI_FAIL;
        } else {
            sc_store_info in;
            sc_store_get_info(s, &in);
            sc_store_close(s);
            if (manifest)
                printf("wrote %s: a manifest of %d parts, %llu pages, %.1f MB as a store\n",
                       out, nparts, (unsigned long long)in.page_count, in.file_bytes / 1e6);
            else
                printf("wrote %s: the store of %d parts, %llu pages, %.1f MB, %.2f s (%.0f "
                       "MB/s)\n", out, nparts, (unsigned long long)in.page_count,
                       in.file_bytes / 1e6, dt, dt > 0 ? in.file_bytes / 1e6 / dt : 0.0);
        }
    }
    sc_context_destroy(ctx);
    free(parts);
    return rc;
}
