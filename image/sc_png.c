/* sc_png.c -- 8-bit PNG previews through libpng's simplified API. */
#include "splinecast_image.h"

#include "sc_internal.h"

#include "sc_file.h"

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
    unsigned char *px = sc__alloc(ctx, n);
    if (!px)
        return sc_context_fail(ctx, SC_OUT_OF_MEMORY, "%s: out of memory", path);
    for (size_t x = 0; x < n; x++) {
        float v = values[x];
        v = v > 0 ? (v < 1 ? v : 1) : 0; /* NaN -> 0 */
        px[x] = (unsigned char)(v * 255.0f + 0.5f);
    }
    sc_outfile out;
    int err = sc__outfile_create(path, &out);
    if (err) {
        sc__free(ctx, px);
        return sc_context_fail(ctx, SC_IO, "%s: cannot create a temporary file beside it: %s",
                               path, strerror(err));
    }
    png_image im;
    memset(&im, 0, sizeof im);
    im.version = PNG_IMAGE_VERSION;
    im.width = (png_uint_32)width;
    im.height = (png_uint_32)height;
    im.format = channels == 3 ? PNG_FORMAT_RGB : PNG_FORMAT_GRAY;
    /* libpng writes through a stdio stream on a duplicate of the
     * temporary's descriptor; the original stays for the commit. */
    int dfd = dup(out.fd);
    FILE *fp = dfd >= 0 ? fdopen(dfd, "wb") : NULL;
    if (!fp && dfd >= 0)
        close(dfd);
    sc_status st = SC_OK;
    int ok = fp && png_image_write_to_stdio(&im, fp, 0, px, 0, NULL);
    if (fp && fclose(fp) != 0 && ok) {
        ok = 0;
        snprintf(im.message, sizeof im.message, "%s", strerror(errno));
    }
    if (!ok) {
        st = sc_context_fail(ctx, SC_IO, "%s: PNG write failed: %s", path,
                             fp ? im.message : strerror(errno));
        sc__outfile_abort(&out);
    } else if ((err = sc__outfile_commit(path, &out)) != 0) {
        st = sc_context_fail(ctx, SC_IO, "%s: cannot write into place: %s", path, strerror(err));
    }
    png_image_free(&im);
    sc__free(ctx, px);
    return st;
}
