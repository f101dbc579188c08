/* fuzz_api.c -- the API on random volumes, orders, domains, placements,
 * cameras, rays and edits.  Invariants: outputs finite; tau >= 0 where all
 * coefficients are >= 0; weights positive and their sum with P equal to
 * tau; a storeless session's incremental image equals a fresh render
 * after the edits. */
#include "fuzz_bytes.h"
#include "fuzz_view.h"
#include "splinecast_session.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>

#define MUST(c)      \
    do {             \
        if (!(c))    \
            abort(); \
    } while (0)

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    bytes b = {data, size};
    sc_context *ctx = sc_context_create(NULL);
    sc_volume_desc vd;
    sc_volume_desc_init(&vd);
    for (int a = 0; a < 3; a++) {
        vd.order[a] = 1 + (int)take(&b, 4);
        vd.dims[a] = vd.order[a] + (int)take(&b, 5);
    }
    vd.domain = take(&b, 2) ? SC_DOMAIN_FULL : SC_DOMAIN_VALID;
    int nonneg = take(&b, 2);
    if (take(&b, 2)) { /* a placement: scale, a little shear, an offset */
        double s = pow(10.0, takef(&b, -3, 3));
        for (int r = 0; r < 3; r++) {
            for (int c = 0; c < 3; c++)
                vd.placement[4 * r + c] = (r == c ? s : s * takef(&b, -0.3, 0.3));
            vd.placement[4 * r + 3] = takef(&b, -1e4, 1e4);
        }
    }
    size_t n = (size_t)vd.dims[0] * vd.dims[1] * vd.dims[2];
    double *P = malloc(n * sizeof *P);
    for (size_t i = 0; i < n; i++)
        P[i] = nonneg ? takef(&b, 0, 100) : takef(&b, -100, 100);
    vd.coeffs = P;
    vd.copy_coeffs = 0;
    sc_volume *vol = NULL;
    sc_camera *cam = NULL;
    sc_session *s = NULL;
    sc_image *img = NULL, *full = NULL;
    if (sc_volume_create(ctx, &vd, &vol) != SC_OK)
        goto out; /* a placement can be singular: refused, fine */
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 1 + (int)take(&b, 12), 1 + (int)take(&b, 12));
    take_view(&b, &cd, vd.placement, 3, 50, 1);
    if (sc_camera_create(ctx, &cd, vol, &cam) != SC_OK)
        goto out;
    if (sc_image_create(ctx, cd.width, cd.height, &img) != SC_OK ||
        sc_image_create(ctx, cd.width, cd.height, &full) != SC_OK)
        goto out;
    sc_render_opts ro;
    sc_render_opts_init(&ro);
    ro.shading = 1;
    ro.surface.iso = takef(&b, -50, 100);
    ro.threads = 1;
    MUST(sc_render(vol, cam, &ro, img) == SC_OK);
    size_t np = (size_t)cd.width * cd.height;
    const double *tau = sc_image_tau(img);
    double scale = 0;
    for (size_t p = 0; p < np; p++) {
        MUST(isfinite(tau[p]));
        scale = fabs(tau[p]) > scale ? fabs(tau[p]) : scale;
        if (nonneg)
            MUST(tau[p] >= -1e-9 * (1 + scale));
        double z = sc_image_z(img)[p];
        MUST(isfinite(z) || z == INFINITY);
    }
    /* weights of one ray add up to its tau */
    {
        double o[3], d[3], smin, t = 0, chord;
        sc_camera_pixel_ray(cam, (int32_t)take(&b, (unsigned)cd.width),
                            (int32_t)take(&b, (unsigned)cd.height), o, d, &smin);
        sc_weight w[4096];
        size_t cnt = 0;
        if (sc_ray_weights(vol, o, d, smin, w, 4096, &cnt) == SC_OK &&
            sc_ray_tau(vol, o, d, smin, &t, &chord) == SC_OK) {
            double sum = 0, mag = 0;
            for (size_t x = 0; x < cnt; x++) {
                MUST(w[x].weight > 0 && isfinite(w[x].weight));
                sum += P[w[x].index] * w[x].weight;
                mag += fabs(P[w[x].index]) * w[x].weight;
            }
            MUST(fabs(sum - t) <= 1e-9 * (1 + mag));
        }
        sc_context_error(ctx, NULL);
    }
    /* a storeless session: edits, then the image equals a fresh render */
    sc_session_opts so;
    sc_session_opts_init(&so);
    if (sc_session_create_storeless(ctx, vol, cam, &so, &s) != SC_OK)
        goto out;
    /* edits with undo and redo under a budget that may drop steps: each
     * undo or redo that succeeds returns to the recorded state's bits */
    const size_t nc = (size_t)vd.dims[0] * vd.dims[1] * vd.dims[2];
    enum { MAX_STATES = 16 };
    double *states[MAX_STATES] = {0}; /* coefficients then tau, after k steps */
    int nstates = 1, cursor = 0;
    MUST(sc_session_set_history(s, take(&b, 2) ? (size_t)1 << 20 : 64 * (1 + take(&b, 64))) ==
         SC_OK);
    for (int k = 0; k < MAX_STATES; k++)
        MUST((states[k] = malloc((nc + np) * sizeof(double))) != NULL);
#define SNAP(k)                                                                           \
    do {                                                                                  \
        memcpy(states[k], sc_session_coeffs(s), nc * sizeof(double));                    \
        MUST(sc_session_image(s, img) == SC_OK);                                          \
        memcpy(states[k] + nc, sc_image_tau(img), np * sizeof(double));                   \
    } while (0)
#define SAME(k)                                                                           \
    do {                                                                                  \
        MUST(!memcmp(states[k], sc_session_coeffs(s), nc * sizeof(double)));             \
        MUST(sc_session_image(s, img) == SC_OK);                                          \
        MUST(!memcmp(states[k] + nc, sc_image_tau(img), np * sizeof(double)));           \
    } while (0)
    SNAP(0);
    for (int e = 0; e < 10 && b.n; e++) {
        unsigned what = take(&b, 4);
        if (what == 2) {
            sc_status st = sc_session_undo(s, NULL);
            MUST(st == SC_OK || st == SC_RANGE);
            if (st == SC_OK) {
                MUST(cursor > 0);
                cursor--;
                SAME(cursor);
            }
            continue;
        }
        if (what == 3) {
            sc_status st = sc_session_redo(s, NULL);
            MUST(st == SC_OK || st == SC_RANGE);
            MUST((st == SC_OK) == (cursor + 1 < nstates));
            if (st == SC_OK) {
                cursor++;
                SAME(cursor);
            }
            continue;
        }
        sc_edit ed = {take(&b, 2) ? SC_EDIT_ADD : SC_EDIT_SET, (int32_t)take(&b, (unsigned)vd.dims[0]),
                      (int32_t)take(&b, (unsigned)vd.dims[1]), (int32_t)take(&b, (unsigned)vd.dims[2]),
                      takef(&b, -100, 100)};
        /* a batch that changes nothing is not recorded: neither a step */
        double was = sc_session_coeffs(s)[((size_t)ed.i * vd.dims[1] + ed.j) * vd.dims[2] + ed.k];
        int changes = (ed.op == SC_EDIT_ADD ? was + ed.value : ed.value) != was;
        MUST(sc_session_edit(s, &ed, 1, NULL) == SC_OK);
        if (changes && cursor + 1 < MAX_STATES) {
            cursor++;
            nstates = cursor + 1; /* the redo branch is gone */
            SNAP(cursor);
        } else if (changes) { /* no room to follow: stop checking undo */
            sc_session_set_history(s, 0);
            break;
        }
    }
#undef SNAP
#undef SAME
    for (int k = 0; k < MAX_STATES; k++)
        free(states[k]);
    MUST(sc_session_image(s, img) == SC_OK);
    sc_volume_desc v2 = vd;
    v2.coeffs = sc_session_coeffs(s);
    sc_volume *now = NULL;
    MUST(sc_volume_create(ctx, &v2, &now) == SC_OK);
    MUST(sc_render(now, cam, NULL, full) == SC_OK);
    double mag = 0;
    for (size_t p = 0; p < np; p++)
        mag = fabs(sc_image_tau(full)[p]) > mag ? fabs(sc_image_tau(full)[p]) : mag;
    /* interior footprints come from the view's table: its bound times
     * how far the coefficients moved */
    sc_table_info ti;
    MUST(sc_session_view_table(s, 0, &ti) == SC_OK);
    double moved = 0;
    for (size_t c = 0; c < (size_t)vd.dims[0] * vd.dims[1] * vd.dims[2]; c++)
        moved += fabs(sc_session_coeffs(s)[c] - vd.coeffs[c]);
    const double tol = 1e-9 * (1 + mag) * 1e3 + 2 * ti.max_error * moved;
    for (size_t p = 0; p < np; p++) {
        if (getenv("FUZZ_DEBUG") && !(fabs(sc_image_tau(img)[p] - sc_image_tau(full)[p]) <= tol))
            fprintf(stderr, "dims %d %d %d orders %d %d %d dom %d persp %d pixel %zu/%zu inc %.17g full %.17g A00 %g\n",
                    vd.dims[0], vd.dims[1], vd.dims[2], vd.order[0], vd.order[1], vd.order[2], (int)vd.domain,
                    cd.projection, p, np, sc_image_tau(img)[p], sc_image_tau(full)[p], vd.placement[0]);
        MUST(fabs(sc_image_tau(img)[p] - sc_image_tau(full)[p]) <= tol);
    }
    sc_volume_destroy(now);
out:
    sc_session_destroy(s);
    sc_image_destroy(img);
    sc_image_destroy(full);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    free(P);
    sc_context_error(ctx, NULL);
    sc_context_destroy(ctx);
    return 0;
}
