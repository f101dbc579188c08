/* render_color.c -- see render_color.h. */
#include "render_color.h"

#include "cli_commands.h"
#include "splinecast_color.h"
#include "splinecast_image.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char CLI_COLOR_HELP[] =
    "Colour (emission and absorption, docs/math.md):\n"
    "  --colormap NAME|FILE.csv emit the colour of a transfer function of q: viridis,\n"
    "                           ct or gray (spread over --color-range), or a CSV file\n"
    "                           of q,r,g,b lines ('#' comments), increasing q\n"
    "  --color-volume RGB.npy   or emit a colour volume: R, G, B coefficients on the\n"
    "                           volume's mesh, an array of shape (nu, nv, nw, 3)\n"
    "  --color-range LO,HI      where a built-in map spreads (default: the\n"
    "                           coefficients' min..max)\n"
    "  --background r,g,b       seen through the volume (default 0,0,0)\n"
    "  --tol T                  relative tolerance of the emission (default 1e-6);\n"
    "                           EXR channels R G B A and error (the estimate a pixel)\n";

void cli_color_init(cli_color *c, const char *cmd)
{
    memset(c, 0, sizeof *c);
    c->tol = 1e-6;
    c->cmd = cmd;
}

int cli_color_flag(cli_color *c, int argc, char **argv, int *i)
{
    const char *f = argv[*i];
    if (strcmp(f, "--colormap") && strcmp(f, "--color-volume") && strcmp(f, "--color-range") &&
        strcmp(f, "--background") && strcmp(f, "--tol"))
        return 0;
    if (*i + 1 >= argc) {
        fprintf(stderr, "splinecast %s: %s needs a value\n", c->cmd, f);
        return -1;
    }
    const char *val = argv[++*i];
    c->flag = f;
    if (!strcmp(f, "--colormap")) {
        c->colormap = val;
    } else if (!strcmp(f, "--color-volume")) {
        c->color_volume = val;
    } else if (!strcmp(f, "--color-range")) {
        if (!cli_parse_list(val, c->range, 2) || !(c->range[0] < c->range[1])) {
            fprintf(stderr, "splinecast %s: --color-range %s: LO,HI with LO < HI\n", c->cmd,
                    val);
            return -1;
        }
    } else if (!strcmp(f, "--background")) {
        if (!cli_parse_list(val, c->background, 3)) {
            fprintf(stderr, "splinecast %s: --background %s: three numbers r,g,b\n", c->cmd,
                    val);
            return -1;
        }
    } else {
        char *end;
        errno = 0;
        c->tol = strtod(val, &end);
        if (*end || errno || !(c->tol > 0 && c->tol < 1)) {
            fprintf(stderr, "splinecast %s: --tol %s: a number in (0, 1)\n", c->cmd, val);
            return -1;
        }
    }
    return 1;
}

/* A CSV transfer function: lines q,r,g,b; '#' comments, blank lines. */
static int read_csv(const char *cmd, const char *path, double **q, double **rgb, int32_t *n)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        fprintf(stderr, "splinecast %s: --colormap %s: not a built-in map (viridis, ct, "
                        "gray) and cannot be read: %s\n", cmd, path, strerror(errno));
        return 0;
    }
    int32_t cap = 64, cnt = 0, line = 0;
    *q = malloc(cap * sizeof **q);
    *rgb = malloc(3 * cap * sizeof **rgb);
    char buf[512];
    int ok = *q && *rgb;
    while (ok && fgets(buf, sizeof buf, f)) {
        line++;
        char *s = buf;
        while (*s == ' ' || *s == '\t')
            s++;
        if (*s == '#' || *s == '\n' || *s == '\r' || !*s)
            continue;
        s[strcspn(s, "\r\n")] = 0;
        double x[4];
        if (!cli_parse_list(s, x, 4)) {
            fprintf(stderr, "splinecast %s: %s:%d: expected q,r,g,b\n", cmd, path, (int)line);
            ok = 0;
            break;
        }
        if (cnt == 4096) {
            fprintf(stderr, "splinecast %s: %s: more than 4096 points\n", cmd, path);
            ok = 0;
            break;
        }
        if (cnt == cap) {
            cap *= 2;
            double *nq = realloc(*q, cap * sizeof **q), *nr = realloc(*rgb, 3 * cap * sizeof **rgb);
            if (nq)
                *q = nq;
            if (nr)
                *rgb = nr;
            if (!nq || !nr) {
                fprintf(stderr, "splinecast %s: out of memory\n", cmd);
                ok = 0;
                break;
            }
        }
        (*q)[cnt] = x[0];
        memcpy(*rgb + 3 * cnt, x + 1, 3 * sizeof(double));
        cnt++;
    }
    fclose(f);
    if (ok && cnt == 0) {
        fprintf(stderr, "splinecast %s: %s: no control points\n", cmd, path);
        ok = 0;
    }
    *n = cnt;
    return ok;
}

int cli_color_volume(sc_context *ctx, const char *cmd, const char *path,
                     const sc_volume_desc *desc, const sc_volume *chan[3], double **data)
{
    int64_t dims[3];
    if (sc_npy_read_channels(ctx, path, 3, data, dims) != SC_OK) {
        cli_report(ctx, cmd);
        return 0;
    }
    sc_volume_desc vd = *desc;
    for (int a = 0; a < 3; a++)
        if (dims[a] != vd.dims[a]) {
            fprintf(stderr, "splinecast %s %s: shape (%lld, %lld, %lld, 3), "
                            "but the volume's mesh is (%d, %d, %d)\n", cmd, path,
                    (long long)dims[0], (long long)dims[1], (long long)dims[2], (int)vd.dims[0],
                    (int)vd.dims[1], (int)vd.dims[2]);
            return 0;
        }
    size_t N = (size_t)dims[0] * dims[1] * dims[2];
    vd.copy_coeffs = 0;
    for (int k = 0; k < 3; k++) {
        sc_volume *cv = NULL;
        vd.coeffs = *data + k * N;
        if (sc_volume_create(ctx, &vd, &cv) != SC_OK) {
            cli_report(ctx, cmd);
            return 0;
        }
        chan[k] = cv;
    }
    return 1;
}

int cli_transfer_make(const cli_color *c, const double *values, size_t n, cli_transfer *t)
{
    memset(t, 0, sizeof *t);
    t->tf.opacity = 1.0;
    double lo = c->range[0], hi = c->range[1];
    if (!(lo < hi)) { /* the coefficients' range */
        lo = INFINITY, hi = -INFINITY;
        for (size_t x = 0; x < n; x++) {
            lo = values[x] < lo ? values[x] : lo;
            hi = values[x] > hi ? values[x] : hi;
        }
    }
    int32_t nb = sc_colormap(c->colormap, lo, hi, t->qb, t->rb, 64), nc = 0;
    if (nb < 0) {
        fprintf(stderr, "splinecast %s: --colormap %s: the value range %g..%g is empty; "
                        "give --color-range LO,HI\n", c->cmd, c->colormap, lo, hi);
        return 0;
    }
    if (nb == 0 && !read_csv(c->cmd, c->colormap, &t->q, &t->rgb, &nc)) {
        cli_transfer_free(t);
        return 0;
    }
    t->tf.n = nb ? nb : nc;
    t->tf.q = nb ? t->qb : t->q;
    t->tf.rgb = nb ? t->rb : t->rgb;
    return 1;
}

void cli_transfer_free(cli_transfer *t)
{
    free(t->q);
    free(t->rgb);
    t->q = t->rgb = NULL;
}

int cli_color_write_files(sc_context *ctx, const char *cmd, int32_t w, int32_t h,
                          const double *rgba, const double *err, const char *exr,
                          const char *png, int print, double *worst)
{
    size_t np = (size_t)w * h;
    float *planes = malloc(5 * np * sizeof *planes);
    if (!planes) {
        fprintf(stderr, "splinecast %s: out of memory for a %dx%d colour image\n", cmd, (int)w,
                (int)h);
        return CLI_FAIL;
    }
    double most = 0;
    for (size_t x = 0; x < np; x++) {
        for (int k = 0; k < 4; k++)
            planes[k * np + x] = (float)rgba[4 * x + k];
        planes[4 * np + x] = (float)err[x];
        most = err[x] > most ? err[x] : most;
    }
    if (worst)
        *worst = most;
    int rc = CLI_FAIL;
    if (exr) {
        sc_exr_channel ch[5] = {{"R", planes}, {"G", planes + np}, {"B", planes + 2 * np},
                                {"A", planes + 3 * np}, {"error", planes + 4 * np}};
        if (sc_exr_write(ctx, exr, w, h, ch, 5) != SC_OK) {
            cli_report(ctx, cmd);
            goto done;
        }
        if (print)
            printf("wrote %s\n", exr);
    }
    if (png) {
        /* (the EXR's planes are done with: the PNG's pixels go over them) */
        for (size_t x = 0; x < np; x++)
            for (int k = 0; k < 3; k++)
                planes[3 * x + k] = (float)rgba[4 * x + k];
        if (sc_png_write(ctx, png, w, h, 3, planes) != SC_OK) {
            cli_report(ctx, cmd);
            goto done;
        }
        if (print)
            printf("wrote %s\n", png);
    }
    rc = CLI_OK;
done:
    free(planes);
    return rc;
}

int cli_color_write(sc_context *ctx, const cli_view *v, int32_t w, int32_t h,
                    const double *rgba, const double *err, double tol)
{
    double worst;
    int rc = cli_color_write_files(ctx, "render", w, h, rgba, err, v->out, v->png, 1, &worst);
    if (rc == CLI_OK)
        fprintf(stderr, "render: colour, tolerance %g, largest error estimate %.3g\n", tol,
                worst);
    return rc;
}

int cli_color_setup(sc_context *ctx, const cli_view *v, const cli_color *c, int32_t w,
                    int32_t h, cli_tau_render tau, const void *job, double **rgba,
                    double **err, sc_color_opts *co, int *rc)
{
    size_t np = (size_t)w * h;
    *rgba = malloc(4 * np * sizeof **rgba);
    *err = malloc(np * sizeof **err);
    if (!*rgba || !*err) {
        fprintf(stderr, "splinecast render: out of memory for a %dx%d colour image\n", (int)w,
                (int)h);
        *rc = CLI_FAIL;
        return 0;
    }
    sc_color_opts_init(co);
    co->threads = v->threads;
    co->sigma = v->sigma;
    co->tol = c->tol;
    memcpy(co->background, c->background, sizeof co->background);
    if (co->sigma > 0)
        return 1;
    /* auto, as the gray display's: from the transparent render */
    sc_image *img = NULL;
    sc_render_opts ro;
    sc_render_opts_init(&ro);
    ro.threads = v->threads;
    sc_status st = sc_image_create(ctx, w, h, &img);
    if (st == SC_OK)
        st = tau(job, &ro, img);
    if (st != SC_OK) {
        sc_image_destroy(img);
        cli_report(ctx, "render");
        *rc = st == SC_UNSUPPORTED || st == SC_INVALID_ARGUMENT ? CLI_USAGE : CLI_FAIL;
        return 0;
    }
    co->sigma = cli_display_sigma(v, img);
    sc_image_destroy(img);
    fprintf(stderr, "render: sigma auto = %.6g\n", co->sigma);
    return 1;
}

/* A volume and its camera, for its transparent render. */
typedef struct volume_view {
    const sc_volume *vol;
    const sc_camera *cam;
} volume_view;

static sc_status volume_tau(const void *job, const sc_render_opts *ro, sc_image *img)
{
    const volume_view *vv = job;
    return sc_render(vv->vol, vv->cam, ro, img);
}

int cli_render_color(cli_view *v, const cli_color *c)
{
    sc_context *ctx = sc_context_create(NULL);
    if (!ctx) {
        fprintf(stderr, "splinecast render: out of memory\n");
        return CLI_FAIL;
    }
    sc_volume *vol = NULL;
    sc_camera *cam = NULL;
    const sc_volume *chan[3] = {NULL, NULL, NULL};
    double *cdata = NULL;
    double *data = NULL, *rgba = NULL, *err = NULL;
    cli_transfer t;
    memset(&t, 0, sizeof t);
    int rc = CLI_USAGE;
    if (cli_load_volume(ctx, v, &vol, &data) != SC_OK) {
        cli_report(ctx, "render");
        goto done;
    }
    if (!cli_view_resolve(ctx, "render", v, vol))
        goto done;
    sc_volume_desc vd;
    sc_volume_get_desc(vol, &vd);
    if (c->color_volume) {
        if (!cli_color_volume(ctx, "render --color-volume", c->color_volume, &vd, chan, &cdata))
            goto done;
    } else {
        if (!cli_transfer_make(c, vd.coeffs, (size_t)vd.dims[0] * vd.dims[1] * vd.dims[2], &t))
            goto done;
    }
    if (sc_camera_create(ctx, &v->cam, vol, &cam) != SC_OK) {
        cli_report(ctx, "render");
        goto done;
    }
    sc_color_opts co;
    if (!cli_color_setup(ctx, v, c, v->cam.width, v->cam.height, volume_tau,
                         &(volume_view){vol, cam}, &rgba, &err, &co, &rc))
        goto done;
    if (c->color_volume)
        memcpy(co.color, chan, sizeof chan);
    else
        co.transfer = &t.tf;
    if (sc_render_color(vol, cam, &co, rgba, err) != SC_OK) {
        cli_report(ctx, "render");
        goto done;
    }
    rc = cli_color_write(ctx, v, v->cam.width, v->cam.height, rgba, err, c->tol);
done:
    cli_transfer_free(&t);
    free(rgba), free(err);
    sc_camera_destroy(cam);
    for (int k = 0; k < 3; k++)
        sc_volume_destroy((sc_volume *)chan[k]);
    sc_free(ctx, cdata);
    sc_volume_destroy(vol);
    sc_free(ctx, data);
    sc_context_destroy(ctx);
    return rc;
}
