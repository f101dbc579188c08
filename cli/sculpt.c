/* sculpt.c -- running an edit script on a session or a scene session
 * (see sculpt.h): used by `splinecast sculpt` (cmd_sculpt.c) and by the
 * scene sculpting (cli_scene.c), which therefore do not depend on each
 * other. */
#include "sculpt.h"

#include "cli_interrupt.h"
#include "render_color.h"
#include "sculpt_outputs.h"

#include "splinecast_image.h"
#include "splinecast_session.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

double sculpt_percentile(double *v, size_t n, double q)
{
    if (!n)
        return 0;
    qsort(v, n, sizeof *v, cmp_double);
    size_t k = (size_t)ceil(q * (double)n) - 1;
    return v[k >= n ? n - 1 : k];
}

static sc_status session_apply(void *s, const script_op *op)
{
    return op->kind == SCRIPT_EDIT ? sc_session_edit(s, &op->edit, 1, NULL)
                                   : sc_session_brush(s, &op->brush, NULL);
}
static int session_views(void *s) { return sc_session_view_count(s); }
static sc_status session_image(void *s, int view, sc_image *img)
{
    return sc_session_view_image(s, view, img);
}

static sc_status session_set_color(void *s, const sc_color_opts *opts)
{
    return sc_session_set_color(s, opts);
}

static sc_status session_color(void *s, int view, double *rgba, double *err)
{
    return sc_session_view_color(s, view, NULL, rgba, err);
}

sculpt_target sculpt_session_target(sc_session *s)
{
    return (sculpt_target){s, session_apply, session_views, session_image, session_set_color,
                           session_color};
}

int sculpt_run(sc_context *ctx, const char *cmd, const sculpt_target *t, const script *sc,
               const char *frames, int png, cli_view *v, const char *const *suffix,
               const sc_color_opts *color, double *lat_us, size_t *nlat)
{
    int32_t w = v->cam.width, h = v->cam.height;
    sc_image *img = NULL;
    if (sc_image_create(ctx, w, h, &img) != SC_OK || t->image(t->session, 0, img) != SC_OK) {
        cli_report(ctx, cmd);
        sc_image_destroy(img);
        return CLI_FAIL;
    }
    /* One display sigma for every frame, from the first image. */
    if (v->sigma <= 0) {
        const double *tau = sc_image_tau(img), *a = sc_image_alpha(img);
        double sum = 0;
        size_t cnt = 0;
        for (size_t p = 0; p < (size_t)w * h; p++)
            if (a[p] > 0 && isfinite(tau[p])) {
                sum += fabs(tau[p]);
                cnt++;
            }
        v->sigma = cnt && sum > 0 && isfinite(sum) ? cnt / (3.0 * sum) : 1.0;
    }
    *nlat = 0;
    int rc = CLI_OK;
    double *rgba = NULL, *err = NULL, worst = 0;
    if (color) {
        sc_color_opts co = *color;
        co.sigma = v->sigma;
        rgba = malloc(4 * (size_t)w * h * sizeof *rgba);
        err = malloc((size_t)w * h * sizeof *err);
        if (!rgba || !err) {
            fprintf(stderr, "splinecast %s: out of memory for a %dx%d colour image\n", cmd,
                    (int)w, (int)h);
            rc = CLI_FAIL;
        } else if (t->set_color(t->session, &co) != SC_OK) {
            cli_report(ctx, cmd);
            rc = CLI_USAGE;
        }
    }
    for (size_t o = 0; o < sc->n && rc == CLI_OK; o++) {
        const script_op *op = &sc->ops[o];
        if (cli_interrupted()) {
            fprintf(stderr, "splinecast %s: interrupted by signal %d at line %d; nothing "
                            "written\n", cmd, cli_interrupted(), op->line);
            rc = CLI_FAIL;
            break;
        }
        if (op->kind == SCRIPT_FRAME) {
            /* view 0 as NAME, the others as NAME_SUFFIX */
            for (int view = 0; view < t->view_count(t->session) && rc == CLI_OK; view++) {
                char exr[4096], pngp[4096], name[256];
                snprintf(name, sizeof name, "%s%s%s", op->name, view ? "_" : "",
                         view ? suffix[view] : "");
                snprintf(exr, sizeof exr, "%s/%s.exr", frames, name);
                snprintf(pngp, sizeof pngp, "%s/%s.png", frames, name);
                if (color) {
                    double most = 0;
                    if (t->color(t->session, view, rgba, err) != SC_OK) {
                        cli_report(ctx, cmd);
                        rc = CLI_FAIL;
                        break;
                    }
                    rc = cli_color_write_files(ctx, cmd, w, h, rgba, err, exr,
                                               png ? pngp : NULL, 0, &most);
                    worst = most > worst ? most : worst;
                    continue;
                }
                if (t->image(t->session, view, img) != SC_OK) {
                    cli_report(ctx, cmd);
                    rc = CLI_FAIL;
                    break;
                }
                rc = cli_write_image_quiet(ctx, cmd, v, img, exr, png ? pngp : NULL);
            }
            continue;
        }
        double t0 = cli_now();
        sc_status st = t->apply(t->session, op);
        lat_us[(*nlat)++] = (cli_now() - t0) * 1e6;
        if (st != SC_OK) {
            const char *msg = NULL;
            sc_context_error(ctx, &msg);
            fprintf(stderr, "splinecast %s: line %d: %s\n", cmd, op->line, msg ? msg : "failed");
            rc = CLI_FAIL;
        }
    }
    if (color && rc == CLI_OK)
        fprintf(stderr, "%s: colour, sigma %.6g, tolerance %g, largest error estimate in the "
                        "frames %.3g\n", cmd, v->sigma, color->tol, worst);
    free(rgba), free(err);
    sc_image_destroy(img);
    return rc;
}
