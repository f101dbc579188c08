/* sc_png.c -- 8-bit PNG previews through libpng's simplified API. */
#include "splinecast_image.h"

#include <errno.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

sc_status sc_png_write(sc_context *ctx, const char *path, int32_t width, int32_t height,
                       int channels, const float *values)
{
    if (!path || width < 1 || height < 1 || (channels != 1 && channels != 3) || !values)
        return sc_context_fail(ctx, SC_INVALID_ARGUMENT, "png: bad arguments");
    size_t n = (size_t)width * height * channels;
    unsigned char *px = malloc(n);
    size_t pl = strlen(path);
    char *tmp = malloc(pl + 16);
    if (!px || !tmp) {
        free(px);
        free(tmp);
        return sc_context_fail(ctx, SC_OUT_OF_MEMORY, "%s: out of memory", path);
    }
    for (size_t x = 0; x < n; x++) {
        float v = values[x];
        v = v > 0 ? (v < 1 ? v : 1) : 0; /* NaN -> 0 */
        px[x] = (unsigned char)(v * 255.0f + 0.5f);
    }
    memcpy(tmp, path, pl);
    memcpy(tmp + pl, ".tmp.png", 9);
    png_image im;
    memset(&im, 0, sizeof im);
    im.version = PNG_IMAGE_VERSION;
    im.width = (png_uint_32)width;
    im.height = (png_uint_32)height;
    im.format = channels == 3 ? PNG_FORMAT_RGB : PNG_FORMAT_GRAY;
    int ok = png_image_write_to_file(&im, tmp, 0, px, 0, NULL);
    sc_status st = SC_OK;
    if (!ok) {
        st = sc_context_fail(ctx, SC_IO, "%s: PNG write failed: %s", path, im.message);
        unlink(tmp);
    } else if (rename(tmp, path) != 0) {
        st = sc_context_fail(ctx, SC_IO, "%s: cannot rename into place: %s", path, strerror(errno));
        unlink(tmp);
    }
    png_image_free(&im);
    free(px);
    free(tmp);
    return st;
}
