/* sc_image_files.c -- an sc_image as the documented EXR channels (README) and a PNG
 * preview; each format is compiled only with its library. */
#include "splinecast_image.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>

#ifndef SPLINECAST_HAVE_OPENEXR
sc_status sc_exr_write(sc_context *ctx, const char *path, int32_t width, int32_t height,
                       const sc_exr_channel *channels, int count)
{
    (void)width, (void)height, (void)channels, (void)count;
    return sc_context_fail(ctx, SC_UNSUPPORTED,
                           "%s: this build has no OpenEXR support (SPLINECAST_WITH_OPENEXR=OFF)", path);
}
#endif
#ifndef SPLINECAST_HAVE_PNG
sc_status sc_png_write(sc_context *ctx, const char *path, int32_t width, int32_t height,
                       int channels, const float *values)
{
    (void)width, (void)height, (void)channels, (void)values;
    return sc_context_fail(ctx, SC_UNSUPPORTED,
                           "%s: this build has no PNG support (SPLINECAST_WITH_PNG=OFF)", path);
}
#endif

sc_status sc_image_write_exr(sc_context *ctx, sc_image *img, const char *path, double sigma,
                             double blend)
{
    int32_t w, h;
    sc_image_size(img, &w, &h);
    size_t n = (size_t)w * h;
    int shaded = sc_image_has_shading(img);
    float *buf = malloc(sizeof(float) * n * (shaded ? 11 : 3));
    if (!buf)
        return sc_context_fail(ctx, SC_OUT_OF_MEMORY, "%s: out of memory", path);
    float *tau = buf, *Y = buf + n, *A = buf + 2 * n;
    const double *t = sc_image_tau(img), *al = sc_image_alpha(img);
    for (size_t x = 0; x < n; x++) {
        /* FLOAT channels: a finite tau beyond FLT_MAX would be stored as
         * infinity, which no reader could tell from a real one. */
        if (isfinite(t[x]) && fabs(t[x]) > FLT_MAX) {
            free(buf);
            return sc_context_fail(ctx, SC_RANGE,
                                   "%s: tau = %g at pixel (%zu, %zu) is beyond the range of the "
                                   "EXR's 32-bit float channels (%g): scale the coefficients down",
                                   path, t[x], x % (size_t)w, x / (size_t)w, (double)FLT_MAX);
        }
        tau[x] = (float)t[x];
        A[x] = (float)al[x];
    }
    sc_image_derive(img, sigma, blend, NULL, Y, NULL);
    sc_exr_channel ch[11] = {{"tau", tau}, {"Y", Y}, {"A", A}};
    int count = 3;
    if (shaded) {
        float *Z = buf + 3 * n, *N[3] = {buf + 4 * n, buf + 5 * n, buf + 6 * n};
        float *rgb = buf + 8 * n; /* 3n interleaved, then split below */
        const double *z = sc_image_z(img), *nn = sc_image_normal(img);
        for (size_t x = 0; x < n; x++) {
            Z[x] = (float)z[x];
            for (int a = 0; a < 3; a++)
                N[a][x] = (float)nn[3 * x + a];
        }
        sc_image_derive(img, sigma, blend, NULL, NULL, rgb);
        /* R = G = B (a gray surface): one plane serves all three. */
        float *R = buf + 7 * n;
        for (size_t x = 0; x < n; x++)
            R[x] = rgb[3 * x];
        sc_exr_channel more[7] = {{"Z", Z}, {"N.X", N[0]}, {"N.Y", N[1]}, {"N.Z", N[2]},
                                  {"R", R}, {"G", R}, {"B", R}};
        for (int c = 0; c < 7; c++)
            ch[count++] = more[c];
    }
    sc_status st = sc_exr_write(ctx, path, w, h, ch, count);
    free(buf);
    return st;
}

sc_status sc_image_write_png(sc_context *ctx, sc_image *img, const char *path, double sigma,
                             double blend)
{
    int32_t w, h;
    sc_image_size(img, &w, &h);
    size_t n = (size_t)w * h;
    int shaded = sc_image_has_shading(img);
    float *buf = malloc(sizeof(float) * n * (shaded ? 3 : 1));
    if (!buf)
        return sc_context_fail(ctx, SC_OUT_OF_MEMORY, "%s: out of memory", path);
    if (shaded)
        sc_image_derive(img, sigma, blend, NULL, NULL, buf);
    else
        sc_image_derive(img, sigma, blend, NULL, buf, NULL);
    sc_status st = sc_png_write(ctx, path, w, h, shaded ? 3 : 1, buf);
    free(buf);
    return st;
}
