/* cmd_sculpt.c -- `splinecast sculpt`: apply an edit script to a session
 * (on a store, or storeless) and write frames. */
#include "cli_args.h"
#include "cli_commands.h"
#include "cli_interrupt.h"
#include "edit_script.h"
#include "sculpt.h"
#include "sculpt_outputs.h"
#include "render_color.h"
#ifdef SPLINECAST_HAVE_SCENES
#include "cli_scene.h"
#endif

#include "splinecast_image.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static const char HELP[] =
    "usage: splinecast sculpt --store STORE --coeffs C.npy --edits SCRIPT [FLAGS]\n"
    "       splinecast sculpt --coeffs C.npy [VIEW FLAGS] --edits SCRIPT [FLAGS]  (storeless)\n"
    "       splinecast sculpt --scene S.json [--store STORE | VIEW FLAGS] --edits SCRIPT [FLAGS]\n"
    "\n"
    "Open a session on the store's view (or, without --store, on the view given\n"
    "by the view flags, integrating each edited footprint exactly on the fly),\n"
    "apply the edit script and write its frames.  Edit script, one operation a\n"
    "line ('#' starts a comment):\n"
    "  set i j k VALUE          coefficient (i, j, k) = VALUE\n"
    "  add i j k DELTA          coefficient (i, j, k) += DELTA\n"
    "  brush add|sub|smooth|set X Y Z RADIUS AMOUNT\n"
    "                           spherical brush in world space; coefficient c at\n"
    "                           distance d < RADIUS from (X, Y, Z) gets the falloff\n"
    "                           f = (1 - (d/RADIUS)^2)^2: add P += AMOUNT f, sub\n"
    "                           P -= AMOUNT f, set P += f (AMOUNT - P), smooth\n"
    "                           P += AMOUNT f (mean of 6 neighbours - P), AMOUNT in\n"
    "                           [0, 1]; c sits at the world image of its support's\n"
    "                           centre, (i + 2, j + 2, k + 2) for cubic identity\n"
    "  frame NAME               write the current image as FRAMES/NAME.exr\n"
    "  patch P                  (scenes) later set and add lines name coefficients\n"
    "                           of patch P (patch 0 until then); brushes reach\n"
    "                           every patch\n"
    "The whole script is checked first; an error names the line and column and\n"
    "nothing is applied.  Output targets are checked before the first edit, and\n"
    "frames and --out-coeffs are moved into place only when the whole script\n"
    "has run: a script that fails on any line writes nothing.\n"
    "\n"
    "Session:\n"
    "  --store STORE            the weight store (its view, mesh and orders)\n"
    "  --edits SCRIPT           the edit script (required)\n"
    "  --frames DIR             where frames go (default: the current directory;\n"
    "                           created if missing)\n"
    "  --out-coeffs OUT.npy     write the final coefficients (atomically); for a\n"
    "                           scene, one 1-D array in the global numbering (the\n"
    "                           patches' C-order arrays one after another)\n"
    "  --scene S.json           sculpt a scene of patches (docs/scenes.md); with\n"
    "                           --store, a store made by 'preprocess --scene'\n"
    "  --patch-colors           with --scene: in colour, each patch emitting its own\n"
    "                           colour volume (its \"color\" in the scene file;\n"
    "                           edits change the density, not the colour)\n"
    "  --mode tau|multiplicative  keep tau (default) or the literal Eq. 14 T\n"
    "  --mem SIZE               page cache budget (default: the smaller of\n"
    "                           the store's size and a quarter of RAM)\n"
    "  --stats                  print 'edits=N p50_us=X p99_us=Y' last\n"
    "  --png                    also write FRAMES/NAME.png\n"
    "  --as-axis +x|-x|+y|-y|+z|-z\n"
    "                           also keep that axis view current, through the\n"
    "                           store's symmetry (repeatable); its frames are\n"
    "                           NAME_AXIS.exr, e.g. f1_-x.exr\n"
    "(with --iso or --iso-below the shaded iso-surface is kept current)\n"
    "\n"
    "With --colormap (or --color-volume; for a scene --patch-colors) the session keeps the\n"
    "emission-absorption image current as well, and frames are in colour: EXR\n"
    "channels R G B A and error, PNG R G B (the colour flags below; sigma auto\n"
    "as the gray display's, from the first image).\n"
    "\n";

int cli_cmd_sculpt(int argc, char **argv)
{
    cli_view v;
    cli_view_init(&v, "sculpt", CLI_GROUP_VOLUME | CLI_GROUP_CAMERA | CLI_GROUP_SURFACE | CLI_GROUP_DISPLAY |
                        CLI_GROUP_THREADS);
    const char *store_path = NULL, *edits = NULL, *frames = ".", *out_coeffs = NULL,
               *scene = NULL;
    size_t mem = 0; /* the library default: min(store size, RAM / 4) */
    int stats = 0, png = 0, naxes = 0;
    const char *axes[8] = {""};
    sc_session_opts so;
    sc_session_opts_init(&so);
    cli_color color;
    cli_color_init(&color, "sculpt");
    for (int i = 1; i < argc; i++) {
        const char *f = argv[i];
        if (!strcmp(f, "--help") || !strcmp(f, "-h")) {
            fputs(HELP, stdout);
            cli_view_help(stdout, v.accept);
            fputs(CLI_COLOR_HELP, stdout);
            return CLI_OK;
        }
        if (!strcmp(f, "--stats")) {
            stats = 1;
            continue;
        }
        if (!strcmp(f, "--png")) {
            png = 1; /* a switch here: each frame gets NAME.png */
            continue;
        }
        if (!strcmp(f, "--patch-colors")) {
            color.patch_colors = 1;
            color.flag = f;
            continue;
        }
        int k = cli_view_flag(&v, argc, argv, &i);
        if (k == 0)
            k = cli_color_flag(&color, argc, argv, &i);
        if (k < 0)
            return CLI_USAGE;
        if (k > 0)
            continue;
        const char *val = i + 1 < argc ? argv[i + 1] : NULL;
        if (!val) {
            fprintf(stderr, "splinecast sculpt: %s needs a value (or is unknown; see --help)\n", f);
            return CLI_USAGE;
        }
        if (!strcmp(f, "--as-axis")) {
            if (naxes == 7) {
                fprintf(stderr, "splinecast sculpt: at most 7 --as-axis views\n");
                return CLI_USAGE;
            }
            axes[1 + naxes++] = val;
        } else if (!strcmp(f, "--store"))
            store_path = val;
        else if (!strcmp(f, "--scene"))
            scene = val;
        else if (!strcmp(f, "--edits"))
            edits = val;
        else if (!strcmp(f, "--frames"))
            frames = val;
        else if (!strcmp(f, "--out-coeffs"))
            out_coeffs = val;
        else if (!strcmp(f, "--mem")) {
            if (!cli_parse_bytes(val, &mem)) {
                fprintf(stderr, "splinecast sculpt: --mem %s: expected a size like 64M\n", val);
                return CLI_USAGE;
            }
        } else if (!strcmp(f, "--mode")) {
            if (!strcmp(val, "tau"))
                so.mode = SC_UPDATE_TAU;
            else if (!strcmp(val, "multiplicative"))
                so.mode = SC_UPDATE_MULTIPLICATIVE;
            else {
                fprintf(stderr, "splinecast sculpt: --mode %s: expected tau or multiplicative\n",
                        val);
                return CLI_USAGE;
            }
        } else {
            fprintf(stderr, "splinecast sculpt: unknown flag '%s' (see --help)\n", f);
            return CLI_USAGE;
        }
        i++;
    }
    if (!cli_view_finish(&v, "sculpt"))
        return CLI_USAGE;
    if (scene && (v.coeffs || naxes)) {
        fprintf(stderr, "splinecast sculpt: --scene replaces --coeffs, and takes no --as-axis\n");
        return CLI_USAGE;
    }
    if (v.extremum) {
        fprintf(stderr, "splinecast sculpt: sessions keep tau and the iso-surface current; "
                        "--mip and --minip belong to render\n");
        return CLI_USAGE;
    }
    if (color.flag) {
        if (!!color.colormap + !!color.color_volume + color.patch_colors != 1) {
            fprintf(stderr, "splinecast sculpt: %s: give one of --colormap, --color-volume and "
                            "--patch-colors\n", color.flag);
            return CLI_USAGE;
        }
        if (scene && color.color_volume) {
            fprintf(stderr, "splinecast sculpt: --color-volume: a scene in colour takes "
                            "--colormap or --patch-colors (a colour volume is one volume's "
                            "mesh: each patch's is its \"color\" in the scene file)\n");
            return CLI_USAGE;
        }
        if (!scene && color.patch_colors) {
            fprintf(stderr, "splinecast sculpt: --patch-colors takes --scene (a volume's colour "
                            "volume: --color-volume)\n");
            return CLI_USAGE;
        }
    }
    if (scene && edits && !v.out && !(store_path && v.geometry_flag)) {
        so.shading = v.shading;
        so.surface = v.surface; /* --iso auto is resolved on the scene */
        so.threads = v.threads;
#ifdef SPLINECAST_HAVE_SCENES
        cli_sculpt_args a = {store_path, edits, frames, out_coeffs, mem, stats, png, so,
                             color.flag ? &color : NULL};
        return cli_scene_sculpt(&v, scene, &a);
#else
        fprintf(stderr, "splinecast sculpt: built without scenes (-DSPLINECAST_SCENES=OFF)\n");
        return CLI_USAGE;
#endif
    }
    if ((!v.coeffs && !scene) || !edits) {
        fprintf(stderr, "splinecast sculpt: --coeffs FILE.npy and --edits SCRIPT are required\n");
        return CLI_USAGE;
    }
    if (v.out) {
        fprintf(stderr, "splinecast sculpt: frames come from 'frame NAME' lines; --out belongs "
                        "to render\n");
        return CLI_USAGE;
    }
    if (store_path && v.geometry_flag) {
        fprintf(stderr, "splinecast sculpt: %s cannot be used with --store (the store fixes the "
                        "view and the mesh)\n", v.geometry_flag);
        return CLI_USAGE;
    }
    so.shading = v.shading;
    so.threads = v.threads;
    sc_context *ctx = sc_context_create(NULL);
    if (!ctx)
        return CLI_FAIL;
    int rc = CLI_USAGE;
    sc_store *store = NULL;
    sc_volume *vol = NULL;
    sc_camera *cam = NULL;
    sc_session *s = NULL;
    double *data = NULL, *lat = NULL, *cdata = NULL;
    const sc_volume *chan[3] = {NULL, NULL, NULL};
    cli_transfer tf;
    memset(&tf, 0, sizeof tf);
    script sc = {0};
    sculpt_outputs outs = {0};
    script_mesh mesh; /* what the script's indices are checked against */
    if (store_path) {
        if (cli_open_store(ctx, store_path, mem, v.coeffs, &store, &data) != SC_OK)
            goto report;
        sc_store_info in;
        sc_store_get_info(store, &in);
        for (int a = 0; a < 3; a++) {
            mesh.dims[a] = in.dims[a];
            mesh.lo[a] = in.editable_lo[a];
            mesh.hi[a] = in.editable_hi[a];
        }
        v.cam.width = in.camera.width;
        v.cam.height = in.camera.height;
        if (!cli_resolve_iso(ctx, "sculpt", &v, data,
                             (size_t)in.dims[0] * in.dims[1] * in.dims[2]))
            goto done;
    } else {
        if (cli_load_volume(ctx, &v, &vol, &data) != SC_OK)
            goto report;
        if (!cli_view_resolve(ctx, "sculpt", &v, vol))
            goto done;
        if (sc_camera_create(ctx, &v.cam, vol, &cam) != SC_OK)
            goto report;
        sc_volume_desc vd;
        sc_volume_get_desc(vol, &vd);
        for (int a = 0; a < 3; a++) {
            mesh.dims[a] = mesh.hi[a] = vd.dims[a];
            mesh.lo[a] = 0;
        }
    }
    char err[1024];
    if (!script_load(edits, &mesh, 1, &sc, err, sizeof err)) {
        fprintf(stderr, "splinecast sculpt: %s\n", err);
        goto done;
    }
    if (naxes && !store) {
        fprintf(stderr, "splinecast sculpt: --as-axis needs --store\n");
        goto done;
    }
    /* (a colormap that names a CSV file is an input too) */
    const char *in[] = {v.coeffs, store_path, edits, v.volume, color.color_volume,
                        color.colormap};
    if ((rc = sculpt_outputs_begin(&outs, "sculpt", &sc, frames, out_coeffs, 1 + naxes, axes,
                                   png, in, 6)) != CLI_OK)
        goto done;
    sc_color_opts co;
    if (color.flag) {
        sc_color_opts_init(&co);
        co.tol = color.tol;
        co.threads = v.threads;
        memcpy(co.background, color.background, sizeof co.background);
        if (color.color_volume) {
            /* on the session's mesh: the store's or the volume's */
            sc_volume_desc vd;
            sc_volume_desc_init(&vd);
            if (store) {
                sc_store_info si;
                sc_store_get_info(store, &si);
                memcpy(vd.dims, si.dims, sizeof vd.dims);
                memcpy(vd.order, si.orders, sizeof vd.order);
                vd.domain = si.domain;
                memcpy(vd.placement, si.placement, sizeof vd.placement);
            } else {
                sc_volume_get_desc(vol, &vd);
            }
            if (!cli_color_volume(ctx, "sculpt --color-volume", color.color_volume, &vd, chan,
                                  &cdata)) {
                rc = CLI_USAGE;
                goto done;
            }
            memcpy(co.color, chan, sizeof chan);
        } else {
            if (!cli_transfer_make(&color, data,
                                   (size_t)mesh.dims[0] * mesh.dims[1] * mesh.dims[2], &tf)) {
                rc = CLI_USAGE;
                goto done;
            }
            co.transfer = &tf.tf;
        }
    }
    rc = CLI_FAIL;
    so.surface = v.surface;
    double t0 = cli_now();
    sc_status st = store ? sc_session_create(ctx, store, data, &so, &s)
                         : sc_session_create_storeless(ctx, vol, cam, &so, &s);
    if (st != SC_OK)
        goto report;
    for (int a = 1; a <= naxes; a++) {
        sc_view_map map;
        if (sc_store_map_axis(store, axes[a], &map) != SC_OK ||
            sc_session_add_view(s, store, &map, NULL) != SC_OK) {
            rc = CLI_USAGE;
            goto report;
        }
    }
    fprintf(stderr, "sculpt: session ready in %.3f s (%s, %d view%s)\n", cli_now() - t0,
            store ? "store" : "storeless", 1 + naxes, naxes ? "s" : "");
    lat = malloc((sc.n + 1) * sizeof *lat);
    size_t nlat = 0;
    if (!lat)
        goto done;
    sculpt_target t = sculpt_session_target(s);
    rc = sculpt_run(ctx, "sculpt", &t, &sc, sculpt_outputs_frame_dir(&outs), png, &v, axes,
                    color.flag ? &co : NULL, lat, &nlat);
    if (rc == CLI_OK && out_coeffs) {
        int64_t nd[3] = {mesh.dims[0], mesh.dims[1], mesh.dims[2]};
        if (sc_npy_write(ctx, out_coeffs, sc_session_coeffs(s), 3, nd) != SC_OK) {
            cli_report(ctx, "sculpt");
            rc = CLI_FAIL;
        } else {
            printf("wrote %s\n", out_coeffs);
        }
    }
    if (rc == CLI_OK && !sculpt_outputs_commit(&outs, "sculpt"))
        rc = CLI_FAIL;
    if (rc == CLI_OK && stats) {
        double p50 = sculpt_percentile(lat, nlat, 0.5), p99 = sculpt_percentile(lat, nlat, 0.99);
        printf("edits=%zu p50_us=%.3f p99_us=%.3f\n", nlat, p50, p99);
    }
    goto done;
report:
    cli_report(ctx, "sculpt");
done:
    if (rc != CLI_OK)
        sculpt_outputs_abort(&outs);
    script_free(&sc);
    free(lat);
    sc_session_destroy(s);
    cli_transfer_free(&tf);
    for (int k = 0; k < 3; k++)
        sc_volume_destroy((sc_volume *)chan[k]);
    sc_free(ctx, cdata);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_store_close(store);
    sc_free(ctx, data);
    sc_context_destroy(ctx);
    return rc;
}
