/* cli_scene.c -- render, preprocess and sculpt on scenes of patches. */
#include "cli_scene.h"

#include "edit_script.h"
#include "render_color.h"
#include "cli_paths.h"
#include "sculpt.h"
#include "sculpt_outputs.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* The scene and a camera: the store's, or the view flags' framing the
 * scene (docs/math.md, Cameras, over the world box of all patches). */
static sc_status scene_and_camera(sc_context *ctx, const cli_view *v, const char *scene_path,
                                  const char *store_path, size_t mem, sc_scene **scene,
                                  sc_scene_store **store, sc_camera **cam)
{
    sc_status st = sc_scene_load(ctx, scene_path, scene);
    if (st != SC_OK || !store_path)
        return st == SC_OK ? sc_scene_camera(*scene, &v->cam, cam) : st;
    sc_store_open_opts oo;
    sc_store_open_opts_init(&oo);
    oo.mem_budget = mem;
    if ((st = sc_scene_store_open(ctx, store_path, &oo, store)) != SC_OK ||
        (st = sc_scene_store_check(*store, *scene)) != SC_OK)
        return st;
    return sc_scene_store_camera(*store, cam);
}

/* The files a scene command reads: the scene file, the store, and every
 * patch's coefficients file (malloc'd; *n entries, some may be NULL). */
static const char **scene_inputs(const sc_scene *scene, const char *scene_path,
                                 const char *store_path, size_t *n)
{
    int np = sc_scene_patch_count(scene);
    const char **in = malloc((size_t)(2 * np + 2) * sizeof *in);
    if (!in) {
        fprintf(stderr, "splinecast: out of memory\n");
        return NULL;
    }
    in[0] = scene_path;
    in[1] = store_path;
    for (int p = 0; p < np; p++) { /* (NULL where a patch has no colour volume) */
        in[2 + 2 * p] = sc_scene_patch_source(scene, p);
        in[3 + 2 * p] = sc_scene_patch_color_source(scene, p);
    }
    *n = 2 * (size_t)np + 2;
    return in;
}

/* No output of a scene command is one of its inputs. */
static int scene_outputs_ok(const char *cmd, const sc_scene *scene, const char *scene_path,
                            const char *store_path, const char *const *out, size_t nout)
{
    size_t nin;
    const char **in = scene_inputs(scene, scene_path, store_path, &nin);
    int ok = in && cli_outputs_ok(cmd, in, nin, out, nout);
    free(in);
    return ok;
}

/* Every patch's coefficients in one malloc'd array (*n of them). */
static double *scene_values(const sc_scene *scene, size_t *n)
{
    size_t total = 0;
    int np = sc_scene_patch_count(scene);
    for (int p = 0; p < np; p++) {
        sc_volume_desc d;
        sc_volume_get_desc(sc_scene_patch(scene, p), &d);
        total += (size_t)d.dims[0] * d.dims[1] * d.dims[2];
    }
    double *all = malloc(total * sizeof *all);
    if (!all)
        return NULL;
    size_t at = 0;
    for (int p = 0; p < np; p++) {
        sc_volume_desc d;
        sc_volume_get_desc(sc_scene_patch(scene, p), &d);
        size_t m = (size_t)d.dims[0] * d.dims[1] * d.dims[2];
        memcpy(all + at, d.coeffs, m * sizeof *all);
        at += m;
    }
    *n = total;
    return all;
}

int cli_scene_resolve(cli_view *v, const char *cmd, const sc_scene *scene, sc_context *ctx)
{
    if (v->frame_content) {
        fprintf(stderr, "splinecast %s: --frame content frames one volume; a scene's default "
                        "camera frames all its patches (use --center/--pixel-size or --zoom)\n",
                cmd);
        return 0;
    }
    if (!v->shading || !v->iso_auto)
        return 1;
    size_t n;
    double *all = scene_values(scene, &n);
    if (!all) {
        fprintf(stderr, "splinecast %s: out of memory\n", cmd);
        return 0;
    }
    int ok = cli_resolve_iso(ctx, cmd, v, all, n);
    free(all);
    return ok;
}

void cli_scene_report_reach(const char *cmd, const cli_view *v, const sc_image *img,
                            const sc_scene *scene)
{
    size_t n;
    double *all = v->shading ? scene_values(scene, &n) : NULL;
    if (all)
        cli_report_reach(cmd, v, img, all, n);
    free(all);
}

int cli_scene_render(const cli_view *view, const char *scene_path, const char *store_path,
                     size_t mem, sc_ray_setup setup)
{
    cli_view vv = *view, *v = &vv;
    sc_context *ctx = sc_context_create(NULL);
    if (!ctx)
        return CLI_FAIL;
    int rc = CLI_USAGE;
    sc_scene *scene = NULL;
    sc_scene_store *store = NULL;
    sc_camera *cam = NULL;
    sc_image *img = NULL, *tmp = NULL;
    if (scene_and_camera(ctx, v, scene_path, store_path, mem, &scene, &store, &cam) != SC_OK)
        goto fail;
    const char *out[] = {v->out, v->png};
    if (!scene_outputs_ok("render", scene, scene_path, store_path, out, 2))
        goto done;
    sc_camera_info ci;
    sc_camera_get_info(cam, &ci);
    if (sc_image_create(ctx, ci.width, ci.height, &img) != SC_OK)
        goto fail;
    if (!cli_scene_resolve(v, "render", scene, ctx))
        goto done;
    rc = CLI_FAIL;
    sc_render_opts ro;
    cli_render_opts(v, &ro);
    double t0 = cli_now();
    sc_status st = SC_OK;
    if (!store || v->shading || v->extremum)
        st = sc_scene_render(scene, cam, &ro, setup, img);
    if (st == SC_OK && store) {
        /* tau from the store; the shading planes (if any) stay cast */
        if ((st = sc_image_create(ctx, ci.width, ci.height, &tmp)) == SC_OK &&
            (st = sc_scene_store_render(store, scene, v->threads, tmp)) == SC_OK) {
            size_t np = (size_t)ci.width * ci.height;
            memcpy(sc_image_tau(img), sc_image_tau(tmp), np * sizeof(double));
            memcpy(sc_image_alpha(img), sc_image_alpha(tmp), np * sizeof(double));
        }
    }
    double dt = cli_now() - t0;
    if (st != SC_OK) {
        rc = st == SC_UNSUPPORTED ? CLI_USAGE : CLI_FAIL;
        goto fail;
    }
    cli_scene_report_reach("render", v, img, scene);
    rc = cli_write_image(ctx, "render", v, img, v->out, v->png);
    if (rc == CLI_OK)
        fprintf(stderr, "render: %dx%d, %d patches%s%s, in %.3f s\n", (int)ci.width,
                (int)ci.height, sc_scene_patch_count(scene), store ? " from " : "",
                store ? store_path : "", dt);
    goto done;
fail:
    cli_report(ctx, "render");
done:
    sc_image_destroy(tmp);
    sc_image_destroy(img);
    sc_camera_destroy(cam);
    sc_scene_store_close(store);
    sc_scene_destroy(scene);
    sc_context_destroy(ctx);
    return rc;
}

/* A scene, its camera and ray set-up, for its transparent render. */
typedef struct scene_view {
    const sc_scene *scene;
    const sc_camera *cam;
    sc_ray_setup setup;
} scene_view;

static sc_status scene_tau(const void *job, const sc_render_opts *ro, sc_image *img)
{
    const scene_view *sv = job;
    return sc_scene_render(sv->scene, sv->cam, ro, sv->setup, img);
}

int cli_scene_render_color(const cli_view *view, const char *scene_path,
                           const cli_color *c, sc_ray_setup setup)
{
    cli_view vv = *view, *v = &vv;
    sc_context *ctx = sc_context_create(NULL);
    if (!ctx)
        return CLI_FAIL;
    int rc = CLI_USAGE;
    sc_scene *scene = NULL;
    sc_camera *cam = NULL;
    double *all = NULL, *rgba = NULL, *err = NULL;
    cli_transfer t;
    memset(&t, 0, sizeof t);
    if (scene_and_camera(ctx, v, scene_path, NULL, 0, &scene, NULL, &cam) != SC_OK)
        goto fail;
    const char *out[] = {v->out, v->png};
    if (!scene_outputs_ok("render", scene, scene_path, NULL, out, 2) ||
        !cli_scene_resolve(v, "render", scene, ctx))
        goto done;
    size_t n;
    if (!c->patch_colors) {
        if (!(all = scene_values(scene, &n))) {
            fprintf(stderr, "splinecast render: out of memory\n");
            rc = CLI_FAIL;
            goto done;
        }
        if (!cli_transfer_make(c, all, n, &t))
            goto done;
    }
    sc_camera_info ci;
    sc_camera_get_info(cam, &ci);
    sc_color_opts co;
    double t0 = cli_now();
    scene_view sv = {scene, cam, setup};
    if (!cli_color_setup(ctx, v, c, ci.width, ci.height, scene_tau, &sv, &rgba, &err, &co, &rc))
        goto done;
    co.transfer = c->patch_colors ? NULL : &t.tf; /* (else each patch's colour volume) */
    sc_status st = sc_scene_render_color(scene, cam, &co, setup, rgba, err);
    double dt = cli_now() - t0;
    if (st != SC_OK) {
        rc = st == SC_UNSUPPORTED || st == SC_INVALID_ARGUMENT ? CLI_USAGE : CLI_FAIL;
        goto fail;
    }
    rc = cli_color_write(ctx, v, ci.width, ci.height, rgba, err, c->tol);
    if (rc == CLI_OK)
        fprintf(stderr, "render: %dx%d, %d patches, in colour, in %.3f s\n", (int)ci.width,
                (int)ci.height, sc_scene_patch_count(scene), dt);
    goto done;
fail:
    cli_report(ctx, "render");
done:
    cli_transfer_free(&t);
    free(all), free(rgba), free(err);
    sc_camera_destroy(cam);
    sc_scene_destroy(scene);
    sc_context_destroy(ctx);
    return rc;
}

int cli_scene_preprocess(const cli_view *v, const char *scene_path, const char *store_path,
                         sc_preprocess_opts *po)
{
    sc_context *ctx = sc_context_create(NULL);
    if (!ctx)
        return CLI_FAIL;
    int rc = CLI_USAGE;
    sc_scene *scene = NULL;
    sc_scene_store *store = NULL;
    sc_camera *cam = NULL;
    if (scene_and_camera(ctx, v, scene_path, NULL, 0, &scene, &store, &cam) != SC_OK)
        goto fail;
    if (!scene_outputs_ok("preprocess", scene, scene_path, NULL, &store_path, 1))
        goto done;
    cli_progress prog;
    cli_progress_init(&prog, "preprocess");
    po->progress = cli_progress_cb;
    po->progress_user = &prog;
    double t0 = cli_now();
    sc_status st = sc_scene_preprocess(scene, cam, store_path, po);
    double dt = cli_now() - t0;
    cli_progress_done(&prog);
    if (st != SC_OK) {
        rc = st == SC_INVALID_ARGUMENT || st == SC_RANGE || st == SC_UNSUPPORTED ? CLI_USAGE
                                                                                 : CLI_FAIL;
        goto fail;
    }
    rc = CLI_FAIL;
    if (sc_scene_store_open(ctx, store_path, NULL, &store) != SC_OK)
        goto fail;
    uint64_t entries = 0, bytes = 0;
    for (int p = 0; p < sc_scene_store_patch_count(store); p++) {
        sc_store_info in;
        sc_store_get_info(sc_scene_store_patch(store, p), &in);
        entries += in.entries;
        bytes += in.file_bytes;
    }
    struct stat sb;
    if (stat(store_path, &sb) == 0)
        bytes = (uint64_t)sb.st_size;
    printf("wrote %s: %d patches, %llu coefficients, %llu entries, %.1f MB, %.3f bytes per "
           "weight, %.2f s\n",
           store_path, sc_scene_store_patch_count(store),
           (unsigned long long)sc_scene_store_first_coefficient(
               store, sc_scene_store_patch_count(store)),
           (unsigned long long)entries, bytes / 1e6, entries ? (double)bytes / entries : 0.0, dt);
    rc = CLI_OK;
    goto done;
fail:
    cli_report(ctx, "preprocess");
done:
    sc_camera_destroy(cam);
    sc_scene_store_close(store);
    sc_scene_destroy(scene);
    sc_context_destroy(ctx);
    return rc;
}

/* The scene session as a sculpt target. */
static sc_status scene_apply(void *s, const script_op *op)
{
    if (op->kind == SCRIPT_BRUSH)
        return sc_scene_session_brush(s, &op->brush, NULL);
    sc_scene_edit e = {op->edit.op, op->patch, op->edit.i, op->edit.j, op->edit.k,
                       op->edit.value};
    return sc_scene_session_edit(s, &e, 1, NULL);
}
static int scene_views(void *s)
{
    (void)s;
    return 1;
}
static sc_status scene_image(void *s, int view, sc_image *img)
{
    (void)view;
    return sc_scene_session_image(s, img);
}

static sc_status scene_set_color(void *s, const sc_color_opts *opts)
{
    return sc_scene_session_set_color(s, opts);
}

static sc_status scene_color(void *s, int view, double *rgba, double *err)
{
    (void)view; /* (one view) */
    return sc_scene_session_color(s, NULL, rgba, err);
}

int cli_scene_sculpt(cli_view *v, const char *scene_path, const cli_sculpt_args *a)
{
    sc_context *ctx = sc_context_create(NULL);
    if (!ctx)
        return CLI_FAIL;
    int rc = CLI_USAGE;
    sc_scene *scene = NULL;
    sc_scene_store *store = NULL;
    sc_camera *cam = NULL;
    sc_scene_session *s = NULL;
    script_mesh *meshes = NULL;
    script sc = {0};
    sculpt_outputs outs = {0};
    const char **in = NULL;
    size_t nin = 0;
    double *lat = NULL, *all = NULL;
    cli_transfer tf;
    memset(&tf, 0, sizeof tf);
    if (scene_and_camera(ctx, v, scene_path, a->store, a->mem, &scene, &store, &cam) != SC_OK)
        goto report;
    int np = sc_scene_patch_count(scene);
    if (!(meshes = calloc((size_t)np, sizeof *meshes)))
        goto done;
    for (int p = 0; p < np; p++) {
        sc_volume_desc vd;
        sc_volume_get_desc(sc_scene_patch(scene, p), &vd);
        for (int x = 0; x < 3; x++)
            meshes[p].dims[x] = meshes[p].hi[x] = vd.dims[x];
    }
    char err[1024];
    if (!script_load(a->edits, meshes, np, &sc, err, sizeof err)) {
        fprintf(stderr, "splinecast sculpt: %s\n", err);
        goto done;
    }
    if (!(in = scene_inputs(scene, scene_path, a->store, &nin))) {
        rc = CLI_FAIL;
        goto done;
    }
    /* the script and a colormap's CSV file are inputs too */
    const char **more = realloc(in, (nin + 2) * sizeof *in);
    if (!more) {
        fprintf(stderr, "splinecast sculpt: out of memory\n");
        rc = CLI_FAIL;
        goto done;
    }
    in = more;
    in[nin++] = a->edits;
    in[nin++] = a->color ? a->color->colormap : NULL;
    if ((rc = sculpt_outputs_begin(&outs, "sculpt", &sc, a->frames, a->out_coeffs, 1, NULL,
                                   a->png, in, nin)) != CLI_OK)
        goto done;
    if (!cli_scene_resolve(v, "sculpt", scene, ctx))
        goto done;
    rc = CLI_FAIL;
    sc_session_opts so = a->opts;
    so.surface = v->surface;
    double t0 = cli_now();
    sc_status st = store ? sc_scene_session_create(ctx, store, scene, &so, &s)
                         : sc_scene_session_create_storeless(ctx, scene, cam, &so, &s);
    if (st != SC_OK)
        goto report;
    sc_scene_session_size(s, &v->cam.width, &v->cam.height);
    fprintf(stderr, "sculpt: scene session ready in %.3f s (%s, %d patches)\n", cli_now() - t0,
            store ? "store" : "storeless", np);
    if (!(lat = malloc((sc.n + 1) * sizeof *lat)))
        goto done;
    size_t nlat = 0;
    static const char *const no_suffix[1] = {""};
    sculpt_target t = {s, scene_apply, scene_views, scene_image, scene_set_color, scene_color};
    sc_color_opts co;
    if (a->color && !a->color->patch_colors) { /* a transfer function over all patches' values */
        size_t n;
        if (!(all = scene_values(scene, &n))) {
            fprintf(stderr, "splinecast sculpt: out of memory\n");
            goto done;
        }
        if (!cli_transfer_make(a->color, all, n, &tf)) {
            rc = CLI_USAGE;
            goto done;
        }
        free(all);
        all = NULL;
    }
    if (a->color) { /* (--patch-colors: no transfer function, each patch's colour volume) */
        sc_color_opts_init(&co);
        co.transfer = a->color->patch_colors ? NULL : &tf.tf;
        co.tol = a->color->tol;
        co.threads = v->threads;
        memcpy(co.background, a->color->background, sizeof co.background);
    }
    rc = sculpt_run(ctx, "sculpt", &t, &sc, sculpt_outputs_frame_dir(&outs), a->png, v, no_suffix,
                    a->color ? &co : NULL, lat, &nlat);
    if (rc == CLI_OK && a->out_coeffs) {
        /* one array in the global numbering: the patches one after another */
        size_t total = 0, count = 0;
        for (int p = 0; p < np; p++) {
            sc_scene_session_coeffs(s, p, &count);
            total += count;
        }
        if (!(all = malloc(total * sizeof *all))) {
            rc = CLI_FAIL;
            goto done;
        }
        size_t at = 0;
        for (int p = 0; p < np; p++) {
            const double *c = sc_scene_session_coeffs(s, p, &count);
            memcpy(all + at, c, count * sizeof *all);
            at += count;
        }
        int64_t nd[1] = {(int64_t)total};
        if (sc_npy_write(ctx, a->out_coeffs, all, 1, nd) != SC_OK)
            goto report;
        printf("wrote %s (%zu coefficients in the global numbering)\n", a->out_coeffs, total);
    }
    if (rc == CLI_OK && !sculpt_outputs_commit(&outs, "sculpt"))
        rc = CLI_FAIL;
    if (rc == CLI_OK && a->stats) {
        double p50 = sculpt_percentile(lat, nlat, 0.5), p99 = sculpt_percentile(lat, nlat, 0.99);
        printf("edits=%zu p50_us=%.3f p99_us=%.3f\n", nlat, p50, p99);
    }
    goto done;
report:
    rc = rc == CLI_OK ? CLI_FAIL : rc;
    cli_report(ctx, "sculpt");
done:
    if (rc != CLI_OK)
        sculpt_outputs_abort(&outs);
    cli_transfer_free(&tf);
    free(in);
    free(all);
    free(lat);
    free(meshes);
    script_free(&sc);
    sc_scene_session_destroy(s);
    sc_camera_destroy(cam);
    sc_scene_store_close(store);
    sc_scene_destroy(scene);
    sc_context_destroy(ctx);
    return rc;
}
