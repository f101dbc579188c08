/* sc_scene_session_color.c -- a scene session's coloured image
 * (sc_scene_session_set_color).
 *
 * A pixel's colour is a function of the coefficients along its ray only,
 * so after a batch only the rays whose tau changed in some patch (the
 * patch sessions' journals) can change colour.  Those are integrated
 * again, whole, through every patch they cross (sc__scene_color_pixels):
 * each equals what sc_scene_render_color gives the current coefficients,
 * to the bit.  (A volume session keeps marks along each ray and starts
 * from the edit's box; a scene's ray may cross several patches, and it is
 * integrated whole here.)  The patches' domains are a scene that borrows
 * the patch sessions' coefficients, so the colour fields read the
 * coefficients as the sessions edit them; without a transfer function it
 * borrows the colour volumes the session copied from its scene, which
 * edits do not change. */
#include "splinecast_scene.h"

#include "sc_color.h"
#include "sc_internal.h"
#include "sc_scene_internal.h"
#include "sc_session_internal.h"

#include <string.h>

struct sc__scene_session_color {
    sc_context *ctx;
    sc_scene *geom;     /* the patches, borrowing the sessions' coefficients */
    sc__scene_color *c; /* its colour fields */
    const sc_camera *cam;
    int32_t w, h;
    double *rgba, *err;
    /* the batch's rays, each once: stamp[x] == serial once pixel x is in
     * pix */
    uint32_t *stamp;
    uint32_t serial;
    int64_t *pix;
    size_t pix_cap;
};

void sc__scene_session_color_free(sc__scene_session_color *sc)
{
    if (!sc)
        return;
    sc_context *ctx = sc->ctx;
    sc__scene_color_free(sc->c);
    sc_scene_destroy(sc->geom);
    sc__free(ctx, sc->rgba);
    sc__free(ctx, sc->err);
    sc__free(ctx, sc->stamp);
    sc__free(ctx, sc->pix);
    sc__free(ctx, sc);
}

sc_status sc__scene_session_color_make(sc_context *ctx, sc_session *const *patch, int n,
                                       double *const *colors, const sc_color_opts *opts,
                                       sc__scene_session_color **out)
{
    *out = NULL;
    sc__scene_session_color *sc = sc__calloc(ctx, 1, sizeof *sc);
    if (!sc)
        return sc__fail(ctx, SC_OUT_OF_MEMORY, "scene session color: out of memory");
    sc->ctx = ctx;
    const sc__view *v0 = &patch[0]->views[0];
    sc->cam = v0->cam;
    sc->w = v0->w;
    sc->h = v0->h;
    sc_status st = sc_scene_create(ctx, &sc->geom);
    for (int p = 0; p < n && st == SC_OK; p++) {
        sc_volume_desc d;
        sc_volume_get_desc(patch[p]->vol, &d);
        st = sc__scene_add_borrowed(sc->geom, &d);
        /* without a transfer function each patch emits its colour volume
         * (sc__scene_color_make names a patch without one) */
        if (st == SC_OK && !opts->transfer && colors && colors[3 * p])
            st = sc__scene_set_patch_color_borrowed(sc->geom, p,
                                                    (const double *const *)colors + 3 * p);
    }
    if (st == SC_OK)
        st = sc__scene_color_make(sc->geom, opts, SC_RAY_SETUP_AUTO, 1, &sc->c);
    size_t np = (size_t)sc->w * sc->h;
    if (st == SC_OK) {
        sc->rgba = sc__alloc(ctx, 4 * np * sizeof *sc->rgba);
        sc->err = sc__alloc(ctx, np * sizeof *sc->err);
        sc->stamp = sc__calloc(ctx, np, sizeof *sc->stamp);
        if (!sc->rgba || !sc->err || !sc->stamp)
            st = sc__fail(ctx, SC_OUT_OF_MEMORY,
                          "scene session color: no memory for a %dx%d view (%zu bytes a pixel)",
                          (int)sc->w, (int)sc->h, 5 * sizeof(double) + sizeof(uint32_t));
    }
    if (st == SC_OK)
        st = sc__scene_color_pixels(sc->c, sc->cam, NULL, 0, 1, sc->rgba, sc->err);
    if (st != SC_OK) {
        sc__scene_session_color_free(sc);
        return st;
    }
    *out = sc;
    return SC_OK;
}

void sc__scene_session_color_update(sc__scene_session_color *sc, sc_session *const *patch, int n,
                                    const size_t *nchanges)
{
    size_t all = 0;
    for (int p = 0; p < n; p++) {
        if (!nchanges[p])
            continue;
        const sc__change *ch = patch[p]->changes;
        int32_t lo[3], hi[3]; /* the box of patch p's changed coefficients */
        memcpy(lo, ch[0].ijk, sizeof lo);
        memcpy(hi, ch[0].ijk, sizeof hi);
        for (size_t i = 1; i < nchanges[p]; i++)
            for (int a = 0; a < 3; a++) {
                lo[a] = ch[i].ijk[a] < lo[a] ? ch[i].ijk[a] : lo[a];
                hi[a] = ch[i].ijk[a] > hi[a] ? ch[i].ijk[a] : hi[a];
            }
        sc__scene_color_refresh(sc->c, p, lo, hi);
        all += patch[p]->views[0].ntouched;
    }
    if (all > sc->pix_cap) {
        int64_t *g = sc__alloc(sc->ctx, all * sizeof *g);
        if (g) {
            sc__free(sc->ctx, sc->pix);
            sc->pix = g;
            sc->pix_cap = all;
        }
    }
    if (++sc->serial == 0) { /* (wrapped: no pixel may look stamped) */
        memset(sc->stamp, 0, (size_t)sc->w * sc->h * sizeof *sc->stamp);
        sc->serial = 1;
    }
    size_t m = 0;
    int whole = all > sc->pix_cap; /* no room for the list: every ray */
    for (int p = 0; p < n && !whole; p++) {
        if (!nchanges[p])
            continue;
        const sc__view *v = &patch[p]->views[0];
        for (size_t i = 0; i < v->ntouched; i++) {
            int64_t x = v->touched[i];
            if (sc->stamp[x] != sc->serial) {
                sc->stamp[x] = sc->serial;
                sc->pix[m++] = x;
            }
        }
    }
    sc__scene_color_pixels(sc->c, sc->cam, whole ? NULL : sc->pix, m, 0, sc->rgba, sc->err);
}

sc_status sc__scene_session_color_read(const sc__scene_session_color *sc, const sc_rect *rect,
                                       double *rgba, double *err)
{
    sc_rect r;
    sc_status st = sc__rect_in(sc->ctx, "scene session color", rect, sc->w, sc->h, &r);
    if (st != SC_OK)
        return st;
    sc__color_rect_copy(sc->rgba, sc->err, sc->w, &r, rgba, err);
    return SC_OK;
}
