/* splinecast_image.h -- image files for splinecast: OpenEXR and PNG.
 *
 * A layer above the core, compiled only with the libraries it needs
 * (SPLINECAST_WITH_OPENEXR, SPLINECAST_WITH_PNG); a function whose library
 * is absent returns SC_UNSUPPORTED with a message saying so.  Files are
 * written under a temporary name and renamed into place when complete. */
#ifndef SPLINECAST_IMAGE_H
#define SPLINECAST_IMAGE_H

#include "splinecast.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sc_exr_channel {
    const char *name;  /* e.g. "tau", "N.X" */
    const float *data; /* width*height values, row 0 at the top */
} sc_exr_channel;

/* Scanline OpenEXR with FLOAT channels (ZIP compression). */
SC_API sc_status sc_exr_write(sc_context *ctx, const char *path, int32_t width, int32_t height,
                              const sc_exr_channel *channels, int count);

/* 8-bit PNG of values in [0, 1] (clamped): 1 channel (gray) or 3 (RGB). */
SC_API sc_status sc_png_write(sc_context *ctx, const char *path, int32_t width, int32_t height,
                              int channels, const float *values);

/* The image as the documented EXR (README): tau (sigma = 1), Y (the
 * display gray of sc_image_display), A; when the image has shading, Z,
 * N.X, N.Y, N.Z, R, G, B; when it has an extremum, MIP and MIP.Z (MINIP
 * and MINIP.Z for a minimum), and Z = MIP.Z when there is no surface.
 * display may be NULL (the defaults). */
SC_API sc_status sc_image_write_exr(sc_context *ctx, sc_image *img, const char *path,
                                    const sc_display *display);
/* The display image (RGB when shaded, else Y) as PNG. */
SC_API sc_status sc_image_write_png(sc_context *ctx, sc_image *img, const char *path,
                                    const sc_display *display);

#ifdef __cplusplus
}
#endif
#endif
