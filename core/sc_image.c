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
    if (!sc__mul_size((size_t)width, (size_t)height, &n) || !sc__mul_size(n, 7 * sizeof(double), &bytes))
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
    if (!img->tau || !img->alpha || !img->z || !img->normal || !img->shade) {
        sc_image_destroy(img);
        return SC_OUT_OF_MEMORY;
    }
    for (size_t x = 0; x < n; x++)
        img->z[x] = INFINITY;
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

void sc_image_derive(const sc_image *img, double sigma, double blend, float *T, float *Y,
                     float *rgb)
{
    size_t n = (size_t)img->w * img->h;
    for (size_t x = 0; x < n; x++) {
        double e = sigma * img->tau[x];
        if (isnan(e)) /* 0 * inf: no density (sigma 0) is transparent */
            e = sigma == 0 ? 0 : INFINITY;
        double t = exp(-e);
        double y = 1.0 - t;
        if (T)
            T[x] = (float)t;
        if (Y)
            Y[x] = (float)y;
        if (rgb) {
            double v = img->has_shading ? blend * img->shade[x] + (1.0 - blend) * y : y;
            rgb[3 * x] = rgb[3 * x + 1] = rgb[3 * x + 2] = (float)v;
        }
    }
}
