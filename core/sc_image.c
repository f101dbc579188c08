/* sc_image.c -- image planes and the display values derived from them. */
#include "sc_internal.h"

#include <math.h>
#include <string.h>

sc_status sc_image_create(sc_context *ctx, int32_t width, int32_t height, sc_image **out)
{
    if (!out)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "image: out is NULL");
    *out = NULL;
    if (!ctx)
        return SC_INVALID_ARGUMENT;
    if (width < 1 || height < 1)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "image: size %dx%d is empty", (int)width,
                        (int)height);
    size_t n, bytes;
    if (!sc__mul_size((size_t)width, (size_t)height, &n) || !sc__mul_size(n, 9 * sizeof(double), &bytes))
        return sc__fail(ctx, SC_RANGE, "image: size %dx%d overflows", (int)width, (int)height);
    sc_image *img = sc__calloc(ctx, 1, sizeof *img);
    if (!img)
        return SC_OUT_OF_MEMORY;
    img->ctx = ctx;
    img->w = width;
    img->h = height;
    img->tau = sc__calloc(ctx, n, sizeof(double));
    img->alpha = sc__calloc(ctx, n, sizeof(double));
    img->z = sc__calloc(ctx, n, sizeof(double));
    img->normal = sc__calloc(ctx, n * 3, sizeof(double));
    img->shade = sc__calloc(ctx, n, sizeof(double));
    img->ext = sc__calloc(ctx, n, sizeof(double));
    img->ext_s = sc__calloc(ctx, n, sizeof(double));
    if (!img->tau || !img->alpha || !img->z || !img->normal || !img->shade || !img->ext ||
        !img->ext_s) {
        sc_image_destroy(img);
        return SC_OUT_OF_MEMORY;
    }
    for (size_t x = 0; x < n; x++)
        img->z[x] = img->ext_s[x] = INFINITY;
    *out = img;
    return SC_OK;
}

void sc_image_destroy(sc_image *img)
{
    if (!img)
        return;
    sc_context *ctx = img->ctx;
    sc__free(ctx, img->tau);
    sc__free(ctx, img->alpha);
    sc__free(ctx, img->z);
    sc__free(ctx, img->normal);
    sc__free(ctx, img->shade);
    sc__free(ctx, img->ext);
    sc__free(ctx, img->ext_s);
    sc__free(ctx, img);
}

void sc_image_size(const sc_image *img, int32_t *width, int32_t *height)
{
    if (width)
        *width = img->w;
    if (height)
        *height = img->h;
}

double *sc_image_tau(sc_image *img) { return img->tau; }
double *sc_image_alpha(sc_image *img) { return img->alpha; }
double *sc_image_z(sc_image *img) { return img->z; }
double *sc_image_normal(sc_image *img) { return img->normal; }
double *sc_image_shade(sc_image *img) { return img->shade; }
int sc_image_has_shading(const sc_image *img) { return img->has_shading; }
double *sc_image_extremum(sc_image *img) { return img->ext; }
double *sc_image_extremum_s(sc_image *img) { return img->ext_s; }
int sc_image_has_extremum(const sc_image *img) { return img->has_extremum; }

void sc_display_init(sc_display *d)
{
    memset(d, 0, sizeof *d);
    d->sigma = 1;
    d->blend = 0.7;
    d->color[0] = d->color[1] = d->color[2] = 1;
}

static double sc__clamp01(double v)
{
    return v > 0 ? (v < 1 ? v : 1) : 0; /* NaN goes to 0 */
}

/* One pixel's display inputs: the gray value y and t = exp(-sigma tau). */
typedef struct sc__gray_rule {
    double sigma, lo, scale;
    int ext, windowed;
} sc__gray_rule;

static void sc__gray_rule_make(const sc__display_planes *pl, const sc_display *display,
                               sc__gray_rule *g)
{
    g->sigma = display->sigma;
    g->ext = pl->ext != NULL;
    double lo = display->window[0], hi = display->window[1];
    g->windowed = lo < hi && isfinite(lo) && isfinite(hi);
    if (g->ext && !g->windowed) { /* the extremum over its range in the whole image */
        lo = pl->ext_lo;
        hi = pl->ext_hi;
    }
    g->lo = lo;
    g->scale = hi > lo ? 1.0 / (hi - lo) : 0.0;
}

static double sc__gray(const sc__display_planes *pl, const sc__gray_rule *g, size_t x,
                       double *tp)
{
    double tau = pl->tau ? pl->tau[x]
                 : pl->T[x] > 0 ? -log(pl->T[x]) / pl->tau_sigma : INFINITY;
    double alpha = pl->alpha ? pl->alpha[x] : 1.0;
    double e = g->sigma * tau;
    if (isnan(e)) /* 0 * inf: no density (sigma 0) is transparent */
        e = g->sigma == 0 ? 0 : INFINITY;
    double t = exp(-e), y;
    if (g->ext)
        y = alpha > 0 ? (pl->ext[x] - g->lo) * g->scale : 0.0;
    else if (g->windowed)
        y = (tau - g->lo) * g->scale;
    else
        y = 1.0 - t;
    *tp = t;
    return sc__clamp01(y);
}

void sc__display_rect(const sc__display_planes *pl, const sc_display *display,
                      const sc_rect *r, const sc__display_out *out)
{
    sc_display defaults;
    if (!display) {
        sc_display_init(&defaults);
        display = &defaults;
    }
    const double blend = display->blend;
    sc__gray_rule g;
    sc__gray_rule_make(pl, display, &g);
    const int32_t rw = r->x1 - r->x0;
    for (int32_t row = r->y0; row < r->y1; row++)
        for (int32_t col = r->x0; col < r->x1; col++) {
            size_t x = (size_t)row * (size_t)pl->w + (size_t)col;
            size_t o = (size_t)(row - r->y0) * (size_t)rw + (size_t)(col - r->x0);
            double t, y = sc__gray(pl, &g, x, &t);
            int lit = pl->shade && isfinite(pl->z[x]);
            if (out->T)
                out->T[o] = (float)t;
            if (out->Y)
                out->Y[o] = (float)y;
            if (out->Yd)
                out->Yd[o] = y;
            if (out->S)
                out->S[o] = lit ? pl->shade[x] : NAN;
            if (out->rgb)
                for (int c = 0; c < 3; c++) {
                    double v = lit ? blend * display->color[c] * pl->shade[x] + (1.0 - blend) * y
                                   : pl->shade ? (1.0 - blend) * y : y;
                    out->rgb[3 * o + c] = (float)sc__clamp01(v);
                }
        }
}

sc_status sc__rect_in(sc_context *ctx, const char *what, const sc_rect *rect, int32_t w,
                      int32_t h, sc_rect *out)
{
    *out = (sc_rect){0, 0, w, h};
    if (!rect)
        return SC_OK;
    if (rect->x0 < 0 || rect->y0 < 0 || rect->x1 > w || rect->y1 > h || rect->x0 > rect->x1 ||
        rect->y0 > rect->y1)
        return sc__fail(ctx, SC_RANGE, "%s: rectangle [%d, %d) x [%d, %d) is not inside the %dx%d "
                        "image", what, (int)rect->x0, (int)rect->x1, (int)rect->y0,
                        (int)rect->y1, (int)w, (int)h);
    *out = *rect;
    return SC_OK;
}

/* The display planes of a whole image (the extremum's range over it). */
static void sc__image_planes(const sc_image *img, sc__display_planes *pl)
{
    size_t n = (size_t)img->w * img->h;
    *pl = (sc__display_planes){img->w, img->tau, NULL, 1.0, img->alpha,
                               img->has_shading ? img->z : NULL,
                               img->has_shading ? img->shade : NULL,
                               img->has_extremum ? img->ext : NULL, INFINITY, -INFINITY};
    if (pl->ext)
        for (size_t x = 0; x < n; x++)
            if (img->alpha[x] > 0) {
                pl->ext_lo = img->ext[x] < pl->ext_lo ? img->ext[x] : pl->ext_lo;
                pl->ext_hi = img->ext[x] > pl->ext_hi ? img->ext[x] : pl->ext_hi;
            }
}

void sc_image_display(const sc_image *img, const sc_display *display, float *T, float *Y,
                      float *rgb)
{
    sc__display_planes pl;
    sc__image_planes(img, &pl);
    sc_rect all = {0, 0, img->w, img->h};
    sc__display_rect(&pl, display, &all, &(sc__display_out){T, Y, rgb, NULL, NULL});
}

sc_status sc_image_display_planes(const sc_image *img, const sc_display *display,
                                  const sc_rect *rect, double *Y, double *S)
{
    if (!img)
        return SC_INVALID_ARGUMENT;
    sc_rect r;
    sc_status st = sc__rect_in(img->ctx, "image display", rect, img->w, img->h, &r);
    if (st != SC_OK)
        return st;
    sc__display_planes pl;
    sc__image_planes(img, &pl);
    sc__display_rect(&pl, display, &r, &(sc__display_out){NULL, NULL, NULL, Y, S});
    return SC_OK;
}

void sc_image_derive(const sc_image *img, double sigma, double blend, float *T, float *Y,
                     float *rgb)
{
    sc_display d;
    sc_display_init(&d);
    d.sigma = sigma;
    d.blend = blend;
    sc_image_display(img, &d, T, Y, rgb);
}
