/* sc_image_files.c -- an sc_image as the documented EXR channels (README) and a PNG
 * preview; each format is compiled only with its library. */
#include "splinecast_image.h"

#include "sc_internal.h"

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

/* The surface is coloured when any of R, G, B differ. */
static int sc__colored(const sc_display *d)
{
    return d && (d->color[0] != d->color[1] || d->color[1] != d->color[2]);
}

sc_status sc_image_write_exr(sc_context *ctx, sc_image *img, const char *path,
                             const sc_display *display)
{
    int32_t w, h;
    sc_image_size(img, &w, &h);
    size_t n = (size_t)w * h;
    int shaded = sc_image_has_shading(img), ext = sc_image_has_extremum(img);
    /* tau Y A | Z N.X N.Y N.Z R G B (rgb interleaved: 3 more) | ext ext_s (Z) */
    size_t planes = 3 + (shaded ? 10 : 0) + (ext ? 3 : 0);
    float *buf = sc__alloc(ctx, sizeof(float) * n * planes);
    if (!buf)
        return sc_context_fail(ctx, SC_OUT_OF_MEMORY, "%s: out of memory", path);
    float *tau = buf, *Y = buf + n, *A = buf + 2 * n, *next = buf + 3 * n;
    const double *t = sc_image_tau(img), *al = sc_image_alpha(img);
    for (size_t x = 0; x < n; x++) {
        /* FLOAT channels: a finite tau beyond FLT_MAX would be stored as
         * infinity, which no reader could tell from a real one. */
        if (isfinite(t[x]) && fabs(t[x]) > FLT_MAX) {
            sc__free(ctx, buf);
            return sc_context_fail(ctx, SC_RANGE,
                                   "%s: tau = %g at pixel (%zu, %zu) is beyond the range of the "
                                   "EXR's 32-bit float channels (%g): scale the coefficients down",
                                   path, t[x], x % (size_t)w, x / (size_t)w, (double)FLT_MAX);
        }
        tau[x] = (float)t[x];
        A[x] = (float)al[x];
    }
    sc_image_display(img, display, NULL, Y, NULL);
    sc_exr_channel ch[16] = {{"tau", tau}, {"Y", Y}, {"A", A}};
    int count = 3;
    if (shaded) {
        float *Z = next, *N[3] = {next + n, next + 2 * n, next + 3 * n};
        float *C[3] = {next + 4 * n, next + 5 * n, next + 6 * n};
        float *rgb = next + 7 * n; /* 3n interleaved, split into C */
        next += 10 * n;
        const double *z = sc_image_z(img), *nn = sc_image_normal(img);
        for (size_t x = 0; x < n; x++) {
            Z[x] = (float)z[x];
            for (int a = 0; a < 3; a++)
                N[a][x] = (float)nn[3 * x + a];
        }
        sc_image_display(img, display, NULL, NULL, rgb);
        for (size_t x = 0; x < n; x++)
            for (int c = 0; c < 3; c++)
                C[c][x] = rgb[3 * x + c];
        int gray = !sc__colored(display); /* R = G = B: one plane serves all */
        sc_exr_channel more[7] = {{"Z", Z},  {"N.X", N[0]}, {"N.Y", N[1]},
                                  {"N.Z", N[2]}, {"R", C[0]}, {"G", gray ? C[0] : C[1]},
                                  {"B", gray ? C[0] : C[2]}};
        for (int c = 0; c < 7; c++)
            ch[count++] = more[c];
    }
    if (ext) {
        /* MIP (or MINIP) and where it is reached; without a surface that
         * is also Z, the depth of what the pixel shows. */
        float *E = next, *ES = next + n;
        const double *e = sc_image_extremum(img), *es = sc_image_extremum_s(img);
        for (size_t x = 0; x < n; x++) {
            E[x] = (float)e[x];
            ES[x] = (float)es[x];
        }
        ch[count].name = ext > 0 ? "MIP" : "MINIP";
        ch[count++].data = E;
        ch[count].name = ext > 0 ? "MIP.Z" : "MINIP.Z";
        ch[count++].data = ES;
        if (!shaded) {
            ch[count].name = "Z";
            ch[count++].data = ES;
        }
    }
    sc_status st = sc_exr_write(ctx, path, w, h, ch, count);
    sc__free(ctx, buf);
    return st;
}

sc_status sc_image_write_png(sc_context *ctx, sc_image *img, const char *path,
                             const sc_display *display)
{
    int32_t w, h;
    sc_image_size(img, &w, &h);
    size_t n = (size_t)w * h;
    int shaded = sc_image_has_shading(img);
    float *buf = sc__alloc(ctx, sizeof(float) * n * (shaded ? 3 : 1));
    if (!buf)
        return sc_context_fail(ctx, SC_OUT_OF_MEMORY, "%s: out of memory", path);
    if (shaded)
        sc_image_display(img, display, NULL, NULL, buf);
    else
        sc_image_display(img, display, NULL, buf, NULL);
    sc_status st = sc_png_write(ctx, path, w, h, shaded ? 3 : 1, buf);
    sc__free(ctx, buf);
    return st;
}
