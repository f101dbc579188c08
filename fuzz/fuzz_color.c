/* fuzz_color.c -- the coloured render and coloured sessions on random
 * volumes (sparse ones too, so that boxes of empty cells are stepped
 * over and refilled), orders, domains, transfer functions, colour volumes
 * and cameras.  Invariants: options refused with a message or accepted;
 * outputs finite, alpha in [0, 1], the estimate >= 0, the light within
 * what the map can emit; a storeless coloured session after random edits
 * (some emptying or filling a whole block) equals sc_render_color of its
 * coefficients (within the two error estimates where an adaptive choice
 * falls the other way), and undoing a first edit gives back its bits;
 * and the render's two paths, the tile sweep and the ray walk, give the
 * same bytes (the sweep serves orthographic views; forced onto a
 * perspective one it is the walk). */
#include "fuzz_bytes.h"
#include "fuzz_view.h"
#include "sc_color.h"
#include "splinecast_color.h"
#include "splinecast_session.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MUST(c)                                                        \
    do {                                                               \
        if (!(c)) {                                                    \
            if (getenv("FUZZ_DEBUG"))                                  \
                fprintf(stderr, "fuzz_color.c:%d: %s\n", __LINE__, #c); \
            abort();                                                   \
        }                                                              \
    } while (0)

/* rgba and err of the whole view, from a render or a session */
static void check_image(const double *rgba, const double *err, size_t np, double cmax,
                        const double B[3])
{
    for (size_t p = 0; p < np; p++) {
        const double *px = rgba + 4 * p;
        double alpha = px[3];
        MUST(isfinite(alpha) && alpha >= 0 && alpha <= 1);
        MUST(isfinite(err[p]) && err[p] >= 0);
        for (int c = 0; c < 3; c++) {
            MUST(isfinite(px[c]));
            /* I = emitted + B T, the emitted at most c_max (1 - T) */
            double emitted = px[c] - B[c] * (1 - alpha);
            MUST(fabs(emitted) <= cmax * alpha * (1 + 1e-9) + err[p] + 1e-12 * (1 + cmax));
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    bytes b = {data, size};
    sc_context *ctx = sc_context_create(NULL);
    sc_volume_desc vd;
    sc_volume_desc_init(&vd);
    for (int a = 0; a < 3; a++) {
        vd.order[a] = 1 + (int)take(&b, 4);
        vd.dims[a] = vd.order[a] + (int)take(&b, 22); /* past one box of 8^3 cells */
    }
    vd.domain = take(&b, 2) ? SC_DOMAIN_FULL : SC_DOMAIN_VALID;
    if (take(&b, 3) == 0) { /* a placement: scale, a little shear */
        double s = pow(10.0, takef(&b, -2, 2));
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                vd.placement[4 * r + c] = (r == c ? s : s * takef(&b, -0.3, 0.3));
    }
    size_t n = (size_t)vd.dims[0] * vd.dims[1] * vd.dims[2];
    double *P = calloc(n, sizeof *P), *rgb[3] = {NULL, NULL, NULL};
    /* dense, signed (clamped density), or zero but for a few blobs */
    unsigned kind = take(&b, 3);
    int blob[4][4];
    for (int k = 0; k < 4; k++)
        for (int a = 0; a < 4; a++)
            blob[k][a] = (int)take(&b, 0);
    for (size_t x = 0; x < n; x++) {
        int i = (int)(x / ((size_t)vd.dims[1] * vd.dims[2])), j = (int)(x / vd.dims[2] % vd.dims[1]),
            k = (int)(x % vd.dims[2]);
        double v = kind == 1 ? takef(&b, -40, 100) : takef(&b, 0, 100);
        if (kind == 2) {
            int in = 0;
            for (int q = 0; q < 4; q++)
                in |= abs(i - blob[q][0] % vd.dims[0]) + abs(j - blob[q][1] % vd.dims[1]) +
                          abs(k - blob[q][2] % vd.dims[2]) <= 1 + blob[q][3] % 4;
            v = in ? v : 0;
        }
        P[x] = v;
    }
    vd.coeffs = P;
    vd.copy_coeffs = 0;
    sc_volume *vol = NULL, *chan[3] = {NULL, NULL, NULL}, *now = NULL;
    sc_camera *cam = NULL;
    sc_session *s = NULL;
    double *rgba = NULL, *err = NULL, *want = NULL, *werr = NULL, *before = NULL;
    if (sc_volume_create(ctx, &vd, &vol) != SC_OK)
        goto out; /* a singular placement: refused, fine */
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 1 + (int)take(&b, 10), 1 + (int)take(&b, 10));
    take_view(&b, &cd, vd.placement, 4, 60, 0);
    if (sc_camera_create(ctx, &cd, vol, &cam) != SC_OK)
        goto out;
    /* the emission: a transfer function (increasing, or now and then
     * not: refused) or a colour volume on the mesh */
    sc_color_opts o;
    sc_color_opts_init(&o);
    o.sigma = pow(10.0, takef(&b, -4, 0));
    o.tol = pow(10.0, takef(&b, -10, -2));
    o.threads = 1 + (int)take(&b, 2);
    for (int c = 0; c < 3; c++)
        o.background[c] = takef(&b, -1, 1);
    double tq[6], trgb[18], cmax = 0;
    sc_transfer tf = {1 + (int32_t)take(&b, 6), tq, trgb, takef(&b, 0.1, 3)};
    int use_volume = take(&b, 4) == 0, increasing = 1;
    if (use_volume) {
        for (int c = 0; c < 3; c++) {
            MUST((rgb[c] = malloc(n * sizeof(double))) != NULL);
            for (size_t x = 0; x < n; x++) {
                rgb[c][x] = takef(&b, -0.5, 1.5);
                cmax = fabs(rgb[c][x]) > cmax ? fabs(rgb[c][x]) : cmax;
            }
            sc_volume_desc cv = vd;
            cv.coeffs = rgb[c];
            MUST(sc_volume_create(ctx, &cv, &chan[c]) == SC_OK);
            o.color[c] = chan[c];
        }
    } else {
        double q = takef(&b, -50, 100);
        for (int32_t k = 0; k < tf.n; k++) {
            double step = take(&b, 8) == 0 ? -1 : takef(&b, 0.01, 60);
            increasing &= k == 0 || step > 0;
            q += k ? step : 0;
            tq[k] = q;
            for (int c = 0; c < 3; c++) {
                trgb[3 * k + c] = takef(&b, -0.2, 1.2);
                cmax = fabs(trgb[3 * k + c]) > cmax ? fabs(trgb[3 * k + c]) : cmax;
            }
        }
        o.transfer = &tf;
    }
    size_t np = (size_t)cd.width * cd.height;
    rgba = malloc(4 * np * sizeof *rgba);
    err = malloc(np * sizeof *err);
    want = malloc(4 * np * sizeof *want);
    werr = malloc(np * sizeof *werr);
    before = malloc(4 * np * sizeof *before);
    MUST(rgba && err && want && werr && before);
    sc_status st = sc_render_color(vol, cam, &o, rgba, err);
    if (!increasing) { /* refused, with a message */
        const char *why = NULL;
        MUST(st == SC_INVALID_ARGUMENT && sc_context_error(ctx, &why) && why && *why);
        goto out;
    }
    MUST(st == SC_OK);
    check_image(rgba, err, np, cmax, o.background);
    MUST(sc__render_color_path(vol, cam, &o, want, werr, SC__RENDER_CELLS) == SC_OK);
    MUST(!memcmp(want, rgba, 4 * np * sizeof *want) && !memcmp(werr, err, np * sizeof *err));
    MUST(sc__render_color_path(vol, cam, &o, want, werr, SC__RENDER_RAYS) == SC_OK);
    MUST(!memcmp(want, rgba, 4 * np * sizeof *want) && !memcmp(werr, err, np * sizeof *err));
    /* a coloured session: edits (single coefficients, and whole blocks
     * set to zero or to a value, emptying boxes or filling empty ones),
     * then it equals render_color of its coefficients */
    sc_session_opts so;
    sc_session_opts_init(&so);
    if (sc_session_create_storeless(ctx, vol, cam, &so, &s) != SC_OK)
        goto out;
    MUST(sc_session_set_history(s, (size_t)8 << 20) == SC_OK);
    MUST(sc_session_set_color(s, &o) == SC_OK);
    const sc_rect all = {0, 0, cd.width, cd.height};
    sc_edit eds[512];
    int edited = 0; /* an edit since the last whole integration */
    for (int e = 0; e < 6 && b.n; e++) {
        MUST(sc_session_view_color(s, 0, &all, before, werr) == SC_OK);
        size_t ne = 0;
        int c0[3], w[3];
        for (int a = 0; a < 3; a++) {
            c0[a] = (int)take(&b, (unsigned)vd.dims[a]);
            w[a] = 1 + (int)take(&b, 8);
        }
        int block = take(&b, 2);
        double v = take(&b, 2) ? 0.0 : takef(&b, -30, 100);
        for (int i = c0[0]; i < c0[0] + (block ? w[0] : 1) && i < vd.dims[0]; i++)
            for (int j = c0[1]; j < c0[1] + (block ? w[1] : 1) && j < vd.dims[1]; j++)
                for (int k = c0[2]; k < c0[2] + (block ? w[2] : 1) && k < vd.dims[2]; k++)
                    eds[ne++] = (sc_edit){block ? SC_EDIT_SET : SC_EDIT_ADD, i, j, k,
                                          block ? v : takef(&b, -60, 60)};
        /* a batch that changes nothing is not recorded: undo would go
         * back further */
        int changes = 0;
        const double *cur = sc_session_coeffs(s);
        for (size_t x = 0; x < ne; x++) {
            double was = cur[((size_t)eds[x].i * vd.dims[1] + eds[x].j) * vd.dims[2] + eds[x].k];
            changes |= (eds[x].op == SC_EDIT_SET ? eds[x].value : was + eds[x].value) != was;
        }
        MUST(sc_session_edit(s, eds, ne, NULL) == SC_OK);
        if (changes && take(&b, 4) == 0) {
            /* undo integrates its rays whole: the colours they had, to
             * the bit while no edit before had rescaled them (the first
             * edit), else as the final check below */
            sc_status u = sc_session_undo(s, NULL);
            MUST(u == SC_OK || u == SC_RANGE);
            MUST(sc_session_view_color(s, 0, &all, rgba, err) == SC_OK);
            if (u == SC_OK && !edited)
                MUST(!memcmp(rgba, before, 4 * np * sizeof *rgba));
            for (size_t x = 0; u == SC_OK && x < 4 * np; x++)
                MUST(fabs(rgba[x] - before[x]) <= 1e-9 * (1 + cmax) + err[x / 4] + werr[x / 4]);
            edited |= u != SC_OK; /* undone: back to the state before */
        } else {
            edited |= changes;
        }
    }
    MUST(sc_session_view_color(s, 0, &all, rgba, err) == SC_OK);
    check_image(rgba, err, np, cmax, o.background);
    sc_volume_desc v2 = vd;
    v2.coeffs = sc_session_coeffs(s);
    v2.copy_coeffs = 1;
    MUST(sc_volume_create(ctx, &v2, &now) == SC_OK);
    MUST(sc_render_color(now, cam, &o, want, werr) == SC_OK);
    double mag = cmax;
    for (int c = 0; c < 3; c++)
        mag += fabs(o.background[c]);
    /* the marks rescale the light past each edit's box, exact but for
     * rounding, unless an adaptive choice (a piece's bisection at its
     * share, an early stop) falls the other way in one of the two: then
     * within the two error estimates */
    for (size_t x = 0; x < 4 * np; x++) {
        double bound = 1e-9 * (1 + mag) + err[x / 4] + werr[x / 4];
        if (getenv("FUZZ_DEBUG") && !(fabs(rgba[x] - want[x]) <= bound))
            fprintf(stderr, "dims %d %d %d orders %d %d %d dom %d persp %d px %zu/%zu c %zu "
                    "session %.17g render %.17g err %g %g sigma %g tol %g volume %d kind %u\n",
                    vd.dims[0], vd.dims[1], vd.dims[2], vd.order[0], vd.order[1], vd.order[2],
                    (int)vd.domain, (int)cd.projection, x / 4, np, x % 4, rgba[x], want[x],
                    err[x / 4], werr[x / 4], o.sigma, o.tol, use_volume, kind);
        MUST(fabs(rgba[x] - want[x]) <= bound);
    }
out:
    sc_session_destroy(s);
    sc_camera_destroy(cam);
    sc_volume_destroy(now);
    sc_volume_destroy(vol);
    for (int c = 0; c < 3; c++) {
        sc_volume_destroy(chan[c]);
        free(rgb[c]);
    }
    free(P);
    free(rgba);
    free(err);
    free(want);
    free(werr);
    free(before);
    sc_context_error(ctx, NULL);
    sc_context_destroy(ctx);
    return 0;
}
