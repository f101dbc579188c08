/* test_fptable.c -- footprint tables against exact footprints: every
 * interior coefficient of small views (oblique, axis, sheared placement,
 * mixed orders, both domains) within the table's stated bound, the
 * closed-form axis kind exact, and the error estimate shrinking as the
 * nodes get denser at the rate of the interpolation. */
#include "sc_fptable.h"
#include "sc_footprint.h"
#include "test_util.h"
#include "test_list.h"

#include <math.h>
#include <string.h>

static sc_volume *fpt_volume(sc_context *ctx, int n, const int o[3], sc_domain dom, int sheared)
{
    sc_volume_desc vd;
    sc_volume_desc_init(&vd);
    vd.dims[0] = vd.dims[1] = vd.dims[2] = n;
    memcpy(vd.order, o, sizeof vd.order);
    vd.domain = dom;
    size_t total = (size_t)n * n * n;
    double *P = calloc(total, sizeof *P);
    vd.coeffs = P;
    if (sheared == 1) {
        const double pl[12] = {1.3, 0.4, -0.2, 2.0, -0.3, 0.9, 0.5, -1.0, 0.1, -0.2, 1.6, 0.5};
        memcpy(vd.placement, pl, sizeof pl);
    } else if (sheared == 2) { /* unequal scales: an axis view stays one */
        const double pl[12] = {1.5, 0, 0, 1.0, 0, 0.7, 0, -2.0, 0, 0, 2.5, 0.5};
        memcpy(vd.placement, pl, sizeof pl);
    }
    sc_volume *vol = NULL;
    vd.copy_coeffs = 1;
    CHECK_OK(sc_volume_create(ctx, &vd, &vol));
    free(P);
    return vol;
}

/* The largest |table - exact| over every interior coefficient's pixels,
 * relative to the table's largest weight; *covered 0 if an exact entry
 * fell outside the table's rectangle. */
static double fpt_worst(sc_context *ctx, const sc_volume *vol, const sc_camera *cam,
                        const sc__fptable *t, int *covered, size_t *checked)
{
    const int32_t W = cam->info.width, H = cam->info.height;
    const int32_t *n = vol->n;
    int32_t c0[3] = {0, 0, 0}, c1[3] = {n[0], n[1], n[2]}, bn[3] = {n[0], n[1], n[2]};
    sc__builder bd;
    CHECK(sc__builder_init(&bd, ctx, (uint32_t)(n[0] * n[1] * n[2])));
    CHECK_OK(sc__brick_footprints(&bd, vol, cam, c0, c1, bn));
    double *tab = malloc((size_t)W * H * sizeof *tab), *w = malloc(sc__fptable_scratch(t) * sizeof *w);
    double worst = 0;
    *covered = 1;
    *checked = 0;
    for (int32_t i = t->ilo[0]; i < t->ihi[0]; i++)
        for (int32_t j = t->ilo[1]; j < t->ihi[1]; j++)
            for (int32_t k = t->ilo[2]; k < t->ihi[2]; k++) {
                int32_t c[3] = {i, j, k};
                CHECK(sc__fptable_interior(t, c));
                sc__fpt_coef fc;
                sc__fptable_coef(t, c, W, H, &fc);
                memset(tab, 0, (size_t)W * H * sizeof *tab);
                sc__fptable_weights(t, &fc, w);
                for (int32_t r = fc.row0; r < fc.row1; r++)
                    memcpy(tab + (size_t)r * W + fc.col0,
                           w + (size_t)(r - fc.row0) * sc__fptable_stride(&fc),
                           (size_t)(fc.col1 - fc.col0) * sizeof *w);
                const sc__list *l = &bd.lists[(i * n[1] + j) * n[2] + k];
                /* exact entries: inside the rectangle, and matched */
                for (size_t e = 0; e < l->n; e++) {
                    int32_t r = l->e[e].row, col = l->e[e].col;
                    if (r < fc.row0 || r >= fc.row1 || col < fc.col0 || col >= fc.col1)
                        *covered = 0;
                    size_t p = (size_t)r * W + col;
                    worst = test_worst(worst, fabs(tab[p] - l->e[e].w));
                    tab[p] = 0;
                    (*checked)++;
                }
                /* what is left: pixels without an exact weight, ~0 */
                for (size_t p = 0; p < (size_t)W * H; p++)
                    worst = test_worst(worst, fabs(tab[p]));
            }
    free(tab);
    free(w);
    sc__builder_free(&bd);
    return worst / t->fmax;
}

void test_fptable_weights_match_exact(void)
{
    sc_context *ctx = sc_context_create(NULL);
    static const struct {
        int o[3];
        sc_domain dom;
        int sheared;
        const char *axis;
        double dir[3];
    } cases[] = {
        {{4, 4, 4}, SC_DOMAIN_VALID, 0, NULL, {1, 2, 3}},
        {{4, 4, 4}, SC_DOMAIN_FULL, 0, NULL, {-0.3, 1, 0.7}},
        {{4, 4, 4}, SC_DOMAIN_VALID, 1, NULL, {1, 2, 3}},
        {{2, 3, 4}, SC_DOMAIN_VALID, 0, NULL, {0.5, -1, 2}},
        {{3, 2, 1}, SC_DOMAIN_FULL, 1, NULL, {2, 1, -1}},
        {{4, 4, 4}, SC_DOMAIN_VALID, 0, "+z", {0, 0, 0}},
        {{2, 4, 3}, SC_DOMAIN_FULL, 0, "-x", {0, 0, 0}},
        {{1, 1, 1}, SC_DOMAIN_VALID, 0, "+y", {0, 0, 0}},
        {{4, 3, 4}, SC_DOMAIN_VALID, 2, "-z", {0, 0, 0}},
        {{3, 4, 2}, SC_DOMAIN_FULL, 2, "+x", {0, 0, 0}},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        sc_volume *vol = fpt_volume(ctx, 11, cases[k].o, cases[k].dom, cases[k].sheared);
        sc_camera *cam = test_camera(ctx, vol, 56, 48, cases[k].axis, cases[k].dir);
        sc__fptable *t = NULL;
        CHECK_OK(sc__fptable_make(ctx, vol, cam, 16, 4, 2, &t));
        if (!t)
            continue;
        int covered;
        size_t checked;
        double worst = fpt_worst(ctx, vol, cam, t, &covered, &checked);
        double est = t->err_max / t->fmax;
        /* the stated bound: twice the estimate, and rounding */
        double bound = t->kind == SC__FPT_AXIS ? 1e-13 : 2 * est + 1e-13;
        if (getenv("FPT_VERBOSE") || !(worst <= bound))
            fprintf(stderr, "case %zu: worst %.3g, estimate %.3g (%zu entries)\n", k, worst,
                    est, checked);
        CHECK(worst <= bound);
        CHECK(covered);
        CHECK(checked > 1000);
        CHECK(t->kind == (cases[k].axis && cases[k].sheared != 1 ? SC__FPT_AXIS : SC__FPT_GRID));
        sc__fptable_destroy(t);
        sc_camera_destroy(cam);
        sc_volume_destroy(vol);
    }
    sc_context_destroy(ctx);
}

/* The estimate falls as the nodes get denser: about 16x per doubling for
 * cubic interpolation, 4x for linear, on the smooth F of an oblique view. */
void test_fptable_error_converges(void)
{
    sc_context *ctx = sc_context_create(NULL);
    const int o[3] = {4, 4, 4};
    sc_volume *vol = fpt_volume(ctx, 12, o, SC_DOMAIN_VALID, 0);
    const double dir[3] = {1, 2, 3};
    sc_camera *cam = test_camera(ctx, vol, 64, 64, NULL, dir);
    for (int taps = 2; taps <= 4; taps += 2) {
        double prev = 0;
        for (int s = 4; s <= 16; s *= 2) {
            sc__fptable *t = NULL;
            CHECK_OK(sc__fptable_make(ctx, vol, cam, s, taps, 0, &t));
            double e = t->err_max / t->fmax;
            if (prev > 0) {
                double rate = prev / e;
                if (getenv("FPT_VERBOSE") || !(rate > (taps == 4 ? 8 : 3)))
                    fprintf(stderr, "taps %d s %d: error %.3g after %.3g\n", taps, s, e, prev);
                CHECK(rate > (taps == 4 ? 8 : 3));
            }
            prev = e;
            sc__fptable_destroy(t);
        }
    }
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}
