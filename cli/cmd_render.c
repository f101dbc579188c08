/* cmd_render.c -- `splinecast render`: direct render, no store. */
#include "cli_args.h"
#include "cli_commands.h"
#include "cli_paths.h"
#include "render_color.h"

#ifdef SPLINECAST_HAVE_SCENES
#include "cli_scene.h"
#else
typedef enum { SC_RAY_SETUP_AUTO, SC_RAY_SETUP_PLAIN, SC_RAY_SETUP_EMBREE } sc_ray_setup;
#endif
#include "splinecast_store.h"

#include <stdio.h>
#include <string.h>

static const char HELP[] =
    "usage: splinecast render --coeffs FILE.npy [FLAGS]\n"
    "       splinecast render --store STORE --coeffs FILE.npy [--mem SIZE] [OUTPUT FLAGS]\n"
    "\n"
    "Integrate the volume exactly along one ray per pixel and write the\n"
    "optical depth (and, with --iso, the shaded iso-surface; with --mip, the\n"
    "exact maximum along the ray).  With --store, tau is summed from the\n"
    "store's quantized weights instead (the view, mesh shape and orders come\n"
    "from the store); --iso and --mip are then cast directly on the same view.\n"
    "\n"
    "Scene (several placed patches, docs/scenes.md):\n"
    "  --scene FILE.json        render a scene instead of --coeffs; with --store,\n"
    "                           a scene store made by 'preprocess --scene'; with\n"
    "                           --colormap, in colour (where patches overlap, q adds)\n"
    "  --patch-colors           with --scene: in colour, each patch emitting its own\n"
    "                           colour volume (its \"color\" in the scene file; the\n"
    "                           patches may touch, not overlap)\n"
    "  --ray-setup auto|plain|embree\n"
    "                           how rays find their patches (auto: Embree from 8\n"
    "                           patches on, when built with it)\n"
    "\n"
    "Store:\n"
    "  --store STORE            render through this store\n"
    "  --mem SIZE               page cache budget (default: the smaller of\n"
    "                           the store's size and a quarter of RAM)\n"
    "  --as-axis +x|-x|+y|-y|+z|-z\n"
    "                           render that axis view through the store's symmetry\n"
    "                           (a store built for an axis view of a cube mesh serves\n"
    "                           all six; see 'splinecast views STORE')\n"
    "  --as MAP                 render the view a symmetry MAP makes of the store's:\n"
    "                           a signed permutation such as -y,x,z (new axis <- old),\n"
    "                           optionally with :reversed (rays the other way)\n"
    "\n";

/* render --scene [--store] [--colormap]: cli_scene.c, when built with
 * scenes. */
static int render_scene(const cli_view *v, const char *path, const char *store, size_t mem,
                        sc_ray_setup setup, const cli_color *color)
{
#ifndef SPLINECAST_HAVE_SCENES
    (void)v, (void)path, (void)store, (void)mem, (void)setup, (void)color;
    fprintf(stderr, "splinecast render: built without scenes (-DSPLINECAST_SCENES=OFF)\n");
    return CLI_USAGE;
#else
    if (color)
        return cli_scene_render_color(v, path, color, setup);
    return cli_scene_render(v, path, store, mem, setup);
#endif
}

/* render --store: tau from the store, shading (if asked) cast directly. */
static int render_from_store(cli_view *v, const char *path, size_t mem,
                             const char *as_axis, const char *as_map)
{
    sc_context *ctx = sc_context_create(NULL);
    if (!ctx)
        return CLI_FAIL;
    int rc = CLI_USAGE;
    sc_store *s = NULL;
    sc_volume *vol = NULL;
    sc_camera *cam = NULL;
    sc_image *img = NULL;
    double *data = NULL;
    if (cli_open_store(ctx, path, mem, v->coeffs, &s, &data) != SC_OK)
        goto fail;
    sc_store_info in;
    sc_store_get_info(s, &in);
    sc_view_map map;
    sc_view_map_identity(&map);
    if ((as_axis && sc_store_map_axis(s, as_axis, &map) != SC_OK) ||
        (as_map && (sc_view_map_parse(ctx, as_map, &map) != SC_OK ||
                    sc_store_check_map(s, &map) != SC_OK)))
        goto fail;
    sc_volume_desc vd;
    sc_store_volume_desc(s, &vd);
    vd.coeffs = data;
    vd.copy_coeffs = 0;
    if (sc_volume_create(ctx, &vd, &vol) != SC_OK || sc_store_map_camera(s, &map, &cam) != SC_OK ||
        sc_image_create(ctx, in.camera.width, in.camera.height, &img) != SC_OK)
        goto fail;
    if (!cli_view_resolve(ctx, "render", v, vol)) {
        rc = CLI_USAGE;
        goto done;
    }
    rc = CLI_FAIL;
    double t0 = cli_now();
    if (v->shading || v->extremum) {
        /* shading and the extremum are cast directly on the store's view */
        sc_render_opts ro;
        cli_render_opts(v, &ro);
        if (sc_render(vol, cam, &ro, img) != SC_OK)
            goto fail;
        /* keep the shading planes, take tau from the store */
        sc_image *tmp = NULL;
        if (sc_image_create(ctx, in.camera.width, in.camera.height, &tmp) != SC_OK)
            goto fail;
        sc_status st = sc_store_render_view(s, &map, data, v->threads, tmp);
        if (st == SC_OK)
            memcpy(sc_image_tau(img), sc_image_tau(tmp),
                   sizeof(double) * in.camera.width * in.camera.height);
        sc_image_destroy(tmp);
        if (st != SC_OK)
            goto fail;
    } else if (sc_store_render_view(s, &map, data, v->threads, img) != SC_OK) {
        goto fail;
    }
    double dt = cli_now() - t0;
    cli_report_reach("render", v, img, data, (size_t)in.dims[0] * in.dims[1] * in.dims[2]);
    rc = cli_write_image(ctx, "render", v, img, v->out, v->png);
    if (rc == CLI_OK)
        fprintf(stderr, "render: %dx%d from %s in %.3f s\n", in.camera.width, in.camera.height,
                path, dt);
    goto done;
fail:
    cli_report(ctx, "render");
done:
    sc_image_destroy(img);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_free(ctx, data);
    sc_store_close(s);
    sc_context_destroy(ctx);
    return rc;
}

int cli_cmd_render(int argc, char **argv)
{
    cli_view v;
    cli_view_init(&v, "render", CLI_GROUPS_ALL);
    cli_color color;
    cli_color_init(&color, "render");
    const char *store = NULL, *as_axis = NULL, *as_map = NULL, *scene = NULL;
    sc_ray_setup setup = SC_RAY_SETUP_AUTO;
    size_t mem = 0; /* the library default: min(store size, RAM / 4) */
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(HELP, stdout);
            fputs(CLI_COLOR_HELP, stdout);
            fputs("\n", stdout);
            cli_view_help(stdout, v.accept);
            return CLI_OK;
        }
        int k = cli_view_flag(&v, argc, argv, &i);
        if (k < 0)
            return CLI_USAGE;
        if (k == 0 && !strcmp(argv[i], "--patch-colors")) {
            color.patch_colors = 1;
            color.flag = argv[i];
            continue;
        }
        if (k == 0 && (k = cli_color_flag(&color, argc, argv, &i)) != 0) {
            if (k < 0)
                return CLI_USAGE;
            continue;
        }
        if (k == 0 && (!strcmp(argv[i], "--scene") || !strcmp(argv[i], "--ray-setup"))) {
            if (i + 1 >= argc) {
                fprintf(stderr, "splinecast render: %s needs a value\n", argv[i]);
                return CLI_USAGE;
            }
            if (!strcmp(argv[i], "--scene")) {
                scene = argv[++i];
            } else {
                const char *val = argv[++i];
                if (!strcmp(val, "auto"))
                    setup = SC_RAY_SETUP_AUTO;
                else if (!strcmp(val, "plain"))
                    setup = SC_RAY_SETUP_PLAIN;
                else if (!strcmp(val, "embree"))
                    setup = SC_RAY_SETUP_EMBREE;
                else {
                    fprintf(stderr, "splinecast render: --ray-setup %s: expected auto, plain or "
                                    "embree\n", val);
                    return CLI_USAGE;
                }
            }
            continue;
        }
        if (k == 0 && (!strcmp(argv[i], "--as-axis") || !strcmp(argv[i], "--as"))) {
            if (i + 1 >= argc) {
                fprintf(stderr, "splinecast render: %s needs a value\n", argv[i]);
                return CLI_USAGE;
            }
            if (!strcmp(argv[i], "--as"))
                as_map = argv[++i];
            else
                as_axis = argv[++i];
            continue;
        }
        if (k == 0 && (!strcmp(argv[i], "--store") || !strcmp(argv[i], "--mem"))) {
            if (i + 1 >= argc) {
                fprintf(stderr, "splinecast render: %s needs a value\n", argv[i]);
                return CLI_USAGE;
            }
            if (!strcmp(argv[i], "--store")) {
                store = argv[++i];
            } else if (!cli_parse_bytes(argv[++i], &mem)) {
                fprintf(stderr, "splinecast render: --mem %s: expected a size like 64M\n",
                        argv[i]);
                return CLI_USAGE;
            }
            continue;
        }
        if (k == 0) {
            fprintf(stderr, "splinecast render: unknown flag '%s' (see --help)\n", argv[i]);
            return CLI_USAGE;
        }
    }
    if (!cli_view_finish(&v, "render"))
        return CLI_USAGE;
    /* (a colormap that names a CSV file is an input too) */
    const char *in[] = {v.coeffs, store, scene, v.volume, color.color_volume, color.colormap},
               *out[] = {v.out, v.png};
    if (!cli_outputs_ok("render", in, 6, out, 2))
        return CLI_USAGE;
    if (scene) {
        if (v.coeffs) {
            fprintf(stderr, "splinecast render: --scene replaces --coeffs\n");
            return CLI_USAGE;
        }
        if (store && v.geometry_flag) {
            fprintf(stderr,
                    "splinecast render: %s cannot be used with --store (the store fixes the "
                    "view)\n",
                    v.geometry_flag);
            return CLI_USAGE;
        }
        if (color.flag && (!color.colormap == !color.patch_colors || color.color_volume)) {
            fprintf(stderr, "splinecast render: %s: a scene in colour takes --colormap or "
                            "--patch-colors (a colour volume is one volume's mesh: each "
                            "patch's is its \"color\" in the scene file)\n", color.flag);
            return CLI_USAGE;
        }
        if (color.flag && (store || v.shading || v.extremum || v.window[0] < v.window[1])) {
            fprintf(stderr, "splinecast render: --colormap renders emission and absorption "
                            "directly: not with --store, --iso, --mip/--minip or --window\n");
            return CLI_USAGE;
        }
        if (as_axis || as_map) {
            fprintf(stderr, "splinecast render: --as-axis and --as take single-volume stores, "
                            "not scenes\n");
            return CLI_USAGE;
        }
        if (!v.out && !v.png) {
            fprintf(stderr, "splinecast render: give --out FILE.exr and/or --png FILE.png\n");
            return CLI_USAGE;
        }
        return render_scene(&v, scene, store, mem, setup, color.flag ? &color : NULL);
    }
    if (!v.coeffs) {
        fprintf(stderr, "splinecast render: --coeffs FILE.npy (or --scene FILE.json) is required\n");
        return CLI_USAGE;
    }
    if (!v.out && !v.png) {
        fprintf(stderr, "splinecast render: give --out FILE.exr and/or --png FILE.png\n");
        return CLI_USAGE;
    }
    if (color.patch_colors) {
        fprintf(stderr, "splinecast render: --patch-colors takes --scene (a volume's colour "
                        "volume is --color-volume)\n");
        return CLI_USAGE;
    }
    if (color.flag) { /* emission and absorption */
        if (color.colormap && color.color_volume) {
            fprintf(stderr, "splinecast render: give --colormap or --color-volume, not both\n");
            return CLI_USAGE;
        }
        if (!color.colormap && !color.color_volume) {
            fprintf(stderr, "splinecast render: %s needs one of --colormap and --color-volume\n",
                    color.flag);
            return CLI_USAGE;
        }
        if (store || v.shading || v.extremum || v.window[0] < v.window[1]) {
            fprintf(stderr, "splinecast render: %s renders emission and absorption directly: "
                            "not with --store, --iso, --mip/--minip or --window\n",
                    color.colormap ? "--colormap" : "--color-volume");
            return CLI_USAGE;
        }
        return cli_render_color(&v, &color);
    }
    if (store) {
        if (v.geometry_flag) {
            fprintf(stderr,
                    "splinecast render: %s cannot be used with --store (the store fixes the "
                    "view and the mesh)\n",
                    v.geometry_flag);
            return CLI_USAGE;
        }
        if (as_axis && as_map) {
            fprintf(stderr, "splinecast render: give --as-axis or --as, not both\n");
            return CLI_USAGE;
        }
        return render_from_store(&v, store, mem, as_axis, as_map);
    }
    if (as_axis || as_map) {
        fprintf(stderr, "splinecast render: --as-axis and --as need --store\n");
        return CLI_USAGE;
    }
    sc_context *ctx = sc_context_create(NULL);
    if (!ctx) {
        fprintf(stderr, "splinecast render: out of memory\n");
        return CLI_FAIL;
    }
    sc_volume *vol = NULL;
    double *data = NULL;
    int rc;
    if (cli_load_volume(ctx, &v, &vol, &data) != SC_OK) {
        cli_report(ctx, "render");
        rc = CLI_USAGE;
    } else if (!cli_view_resolve(ctx, "render", &v, vol)) {
        rc = CLI_USAGE;
    } else {
        double dt;
        rc = cli_render_and_write(ctx, "render", &v, vol, "render", v.out, v.png, &dt);
        if (rc == CLI_OK)
            fprintf(stderr, "render: %dx%d in %.3f s\n", (int)v.cam.width, (int)v.cam.height, dt);
    }
    sc_volume_destroy(vol);
    sc_free(ctx, data);
    sc_context_destroy(ctx);
    return rc;
}
