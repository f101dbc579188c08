/* cmd_fit.c -- `splinecast fit`: sampled data (.npy, raw, NIfTI, TIFF) to
 * the coefficients of its interpolating spline and a volume file. */
#define _DEFAULT_SOURCE 1 /* realpath */
#include "cli_args.h"
#include "cli_commands.h"
#include "cli_geometry.h"
#include "cli_paths.h"

#include "splinecast_samples.h"
#include "splinecast_scene.h"

#include <libgen.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char HELP[] =
    "usage: splinecast fit IN [IN ...] -o OUT.json [FLAGS]\n"
    "\n"
    "Fit sampled data to the coefficients of the B-spline that passes through\n"
    "every sample (mirrored at the borders, as SciPy's spline_filter with\n"
    "mode=\"mirror\"), placed so that each sample sits where the input's geometry\n"
    "puts it (docs/fitting.md).  Writes the coefficients (OUT.npy) and a volume\n"
    "file OUT.json (coefficients, orders, domain, placement) that render,\n"
    "preprocess and sculpt take as --volume OUT.json, and scenes as\n"
    "{\"volume\": \"OUT.json\"}.  Prints the samples, spacing, world box and axis\n"
    "orientation.\n"
    "\n"
    "Inputs (by content):\n"
    "  .npy                     any numeric dtype, either byte order, C or Fortran order\n"
    "  NIfTI-1/2 .nii, .nii.gz  scl_slope/scl_inter applied, the sform (else qform)\n"
    "                           affine, as nibabel; world = RAS+ millimetres\n"
    "  TIFF                     a multi-page file, or several single-page files in\n"
    "                           order (a sorted glob), as (page, row, column)\n"
    "  raw                      with --shape and --dtype\n"
    "\n"
    "Flags:\n"
    "  -o OUT.json              the volume file (required)\n"
    "  --coeffs-out OUT.npy     where the coefficients go (default: OUT.npy beside it)\n"
    "  --order O|Ou,Ov,Ow       B-spline order per axis, 1..4 (default 4 = cubic)\n"
    "  --spacing sx,sy,sz       voxel size: a diagonal geometry replacing the file's\n"
    "  --frame T                the volume of a 4-D NIfTI (0-based, default 0)\n"
    "  --shape N0,N1,N2         raw: the array's shape\n"
    "  --dtype T                raw: int8..int64, uint8..uint64, float16, float32, float64\n"
    "  --endian little|big      raw: byte order (default little)\n"
    "  --order C|F              raw: memory order (default C: the last index fastest)\n"
    "  --nan-as V               replace NaN and infinite samples by V (else refused)\n"
    "  --threads N              worker threads (default: one per CPU; same bits for any)\n"
    "  --progress               a progress bar also when stderr is not a terminal\n";

static int parse_int3(const char *s, int64_t out[3])
{
    double x[3];
    if (!cli_parse_list(s, x, 3))
        return 0;
    for (int a = 0; a < 3; a++) {
        if (x[a] != floor(x[a]) || x[a] < 1 || x[a] > 2147483647.0)
            return 0;
        out[a] = (int64_t)x[a];
    }
    return 1;
}

int cli_cmd_fit(int argc, char **argv)
{
    const char *out = NULL, *npy = NULL;
    const char *inputs[4096];
    size_t nin = 0;
    sc_samples_opts so;
    sc_samples_opts_init(&so);
    sc_fit_opts fo;
    sc_fit_opts_init(&fo);
    int force_progress = 0;
    for (int i = 1; i < argc; i++) {
        const char *f = argv[i];
        if (!strcmp(f, "--help") || !strcmp(f, "-h")) {
            fputs(HELP, stdout);
            return CLI_OK;
        }
        if (!strcmp(f, "--progress")) {
            force_progress = 1;
            continue;
        }
        if (f[0] != '-' || !f[1]) {
            if (nin == sizeof inputs / sizeof inputs[0]) {
                fprintf(stderr, "splinecast fit: at most %zu inputs\n", nin);
                return CLI_USAGE;
            }
            inputs[nin++] = f;
            continue;
        }
        const char *val = i + 1 < argc ? argv[i + 1] : NULL;
        if (!val) {
            fprintf(stderr, "splinecast fit: %s needs a value (or is unknown; see --help)\n", f);
            return CLI_USAGE;
        }
        double x[3];
        if (!strcmp(f, "-o")) {
            out = val;
        } else if (!strcmp(f, "--coeffs-out")) {
            npy = val;
        } else if (!strcmp(f, "--order")) {
            if (!strcmp(val, "C") || !strcmp(val, "F")) {
                so.fortran = val[0] == 'F';
            } else {
                if (cli_parse_list(val, x, 1))
                    x[1] = x[2] = x[0];
                else if (!cli_parse_list(val, x, 3))
                    x[0] = 0;
                for (int a = 0; a < 3; a++) {
                    if (x[a] != floor(x[a]) || x[a] < 1 || x[a] > 4) {
                        fprintf(stderr, "splinecast fit: --order %s: expected 1..4, Ou,Ov,Ow, "
                                        "or C|F (raw memory order)\n", val);
                        return CLI_USAGE;
                    }
                    fo.order[a] = (int32_t)x[a];
                }
            }
        } else if (!strcmp(f, "--spacing")) {
            if (!cli_parse_list(val, so.spacing, 3) || !(so.spacing[0] > 0) ||
                !(so.spacing[1] > 0) || !(so.spacing[2] > 0)) {
                fprintf(stderr, "splinecast fit: --spacing %s: expected 3 positive numbers\n", val);
                return CLI_USAGE;
            }
            so.has_spacing = 1;
        } else if (!strcmp(f, "--frame")) {
            if (!cli_parse_list(val, x, 1) || x[0] != floor(x[0]) || x[0] < 0 || x[0] > 1e9) {
                fprintf(stderr, "splinecast fit: --frame %s: expected an index 0, 1, ...\n", val);
                return CLI_USAGE;
            }
            so.frame = (int)x[0];
        } else if (!strcmp(f, "--shape")) {
            if (!parse_int3(val, so.shape)) {
                fprintf(stderr, "splinecast fit: --shape %s: expected N0,N1,N2\n", val);
                return CLI_USAGE;
            }
        } else if (!strcmp(f, "--dtype")) {
            so.dtype = val;
        } else if (!strcmp(f, "--endian")) {
            if (strcmp(val, "little") && strcmp(val, "big")) {
                fprintf(stderr, "splinecast fit: --endian %s: expected little or big\n", val);
                return CLI_USAGE;
            }
            so.big_endian = !strcmp(val, "big");
        } else if (!strcmp(f, "--nan-as")) {
            if (!cli_parse_list(val, &so.nan_as, 1)) {
                fprintf(stderr, "splinecast fit: --nan-as %s: expected a finite number\n", val);
                return CLI_USAGE;
            }
            so.has_nan_as = 1;
        } else if (!strcmp(f, "--threads")) {
            if (!cli_parse_list(val, x, 1) || x[0] != floor(x[0]) || x[0] < 0 || x[0] > 256) {
                fprintf(stderr, "splinecast fit: --threads %s: expected 0..256\n", val);
                return CLI_USAGE;
            }
            fo.threads = (int)x[0];
        } else {
            fprintf(stderr, "splinecast fit: unknown flag '%s' (see --help)\n", f);
            return CLI_USAGE;
        }
        i++;
    }
    if (!nin || !out) {
        fprintf(stderr, "splinecast fit: give the input(s) and -o OUT.json (see --help)\n");
        return CLI_USAGE;
    }
    if ((so.dtype != NULL) != (so.shape[0] != 0)) {
        fprintf(stderr, "splinecast fit: raw input needs both --shape and --dtype\n");
        return CLI_USAGE;
    }
    char npy_default[4200];
    if (!npy) {
        size_t l = strlen(out);
        if (l > 5 && !strcmp(out + l - 5, ".json"))
            snprintf(npy_default, sizeof npy_default, "%.*s.npy", (int)(l - 5), out);
        else
            snprintf(npy_default, sizeof npy_default, "%s.npy", out);
        npy = npy_default;
    }
    const char *outs[2] = {out, npy};
    if (!cli_outputs_ok("fit", inputs, nin, outs, 2))
        return CLI_USAGE;
    if (nin > 1)
        so.slices = inputs, so.nslices = nin;
    sc_context *ctx = sc_context_create(NULL);
    if (!ctx)
        return CLI_FAIL;
    int rc = CLI_USAGE;
    sc_samples *s = NULL;
    if (sc_samples_open(ctx, inputs[0], &so, &s) != SC_OK) {
        cli_report(ctx, "fit");
        goto done;
    }
    sc_samples_info si;
    sc_samples_get_info(s, &si);
    cli_progress prog;
    cli_progress_init(&prog, "fit");
    prog.tty = prog.tty || force_progress;
    fo.progress = cli_progress_cb;
    fo.progress_user = &prog;
    double t0 = cli_now();
    sc_fit_layout L;
    sc_status st = sc_samples_fit_npy(s, &fo, npy, &L);
    cli_progress_done(&prog);
    if (st != SC_OK) {
        rc = st == SC_IO || st == SC_OUT_OF_MEMORY || st == SC_CANCELLED ? CLI_FAIL : CLI_USAGE;
        cli_report(ctx, "fit");
        goto done;
    }
    double dt = cli_now() - t0;
    sc_volume_desc vd;
    sc_volume_desc_init(&vd);
    for (int a = 0; a < 3; a++) {
        vd.dims[a] = L.dims[a];
        vd.order[a] = L.order[a];
    }
    sc_fit_placement(&L, si.affine, vd.placement);
    /* the coefficients' path as the volume file will resolve it */
    char od[4200], nd[4200], ref[4200];
    snprintf(od, sizeof od, "%s", out);
    snprintf(nd, sizeof nd, "%s", npy);
    const char *odir = dirname(od), *ndir = dirname(nd);
    char nb[4200];
    snprintf(nb, sizeof nb, "%s", npy);
    if (!strcmp(odir, ndir))
        snprintf(ref, sizeof ref, "%s", basename(nb));
    else if (!realpath(npy, ref))
        snprintf(ref, sizeof ref, "%s", npy);
    char src[4200];
    snprintf(src, sizeof src, "%s%s", inputs[0], nin > 1 ? " (and the slices after it)" : "");
    if (sc_volume_file_write(ctx, out, ref, &vd, src) != SC_OK) {
        cli_report(ctx, "fit");
        rc = CLI_FAIL;
        goto done;
    }
    printf("wrote %s: %d x %d x %d coefficients, orders %d,%d,%d, in %.3f s\n", npy, L.dims[0],
           L.dims[1], L.dims[2], L.order[0], L.order[1], L.order[2], dt);
    printf("wrote %s\n", out);
    printf("input        %s (%s, %s", inputs[0], si.format, si.dtype);
    if (si.scale != 1 || si.offset != 0)
        printf(", scaled %g x + %g", si.scale, si.offset);
    if (si.frames > 1)
        printf(", volume %d of %lld", so.frame, (long long)si.frames);
    printf(")\ngeometry     from the %s\n", si.affine_source);
    cli_print_geometry("", si.dims, si.affine);
    /* of the coefficients written (a level for --iso, --window) */
    if (!cli_print_values_file(ctx, "values", npy)) {
        cli_report(ctx, "fit");
        rc = CLI_FAIL;
        goto done;
    }
    rc = CLI_OK;
done:
    sc_samples_close(s);
    sc_context_destroy(ctx);
    return rc;
}
