/* sculpt.c -- running an edit script on a session or a scene session
 * (see sculpt.h): used by `splinecast sculpt` (cmd_sculpt.c) and by the
 * scene sculpting (cli_scene.c), which therefore do not depend on each
 * other. */
#include "sculpt.h"

#include "cli_interrupt.h"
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

sculpt_target sculpt_session_target(sc_session *s)
{
    return (sculpt_target){s, session_apply, session_views, session_image};
}

int sculpt_run(sc_context *ctx, const char *cmd, const sculpt_target *t, const script *sc,
               const char *frames, int png, cli_view *v, const char *const *suffix,
               double *lat_us, size_t *nlat)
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
    sc_image_destroy(img);
    return rc;
}
