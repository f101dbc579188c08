/* sc_exr.c -- OpenEXR through the pure-C OpenEXRCore library. */
#include "splinecast_image.h"

#include "sc_file.h"

#include <openexr.h>
#include <stdlib.h>
#include <errno.h>
#include <string.h>
#include <unistd.h>

static sc_status sc__exr_fail(sc_context *ctx, const char *path, const char *what, exr_result_t rv)
{
    return sc_context_fail(ctx, SC_IO, "%s: OpenEXR %s failed: %s", path, what,
                           exr_get_error_code_as_string(rv));
}

/* OpenEXRCore writes through this into our exclusively created temporary
 * (its own EXR_INTERMEDIATE_TEMP_FILE uses a fixed name). */
static int64_t sc__exr_pwrite(exr_const_context_t f, void *user, const void *buf, uint64_t sz,
                              uint64_t off, exr_stream_error_func_ptr_t error_cb)
{
    int fd = *(int *)user;
    const char *p = buf;
    uint64_t left = sz;
    while (left > 0) {
        ssize_t k = pwrite(fd, p, (size_t)left, (off_t)off);
        if (k < 0 && errno == EINTR)
            continue;
        if (k <= 0) {
            if (error_cb)
                error_cb(f, EXR_ERR_WRITE_IO, "%s", strerror(errno));
            return -1;
        }
        p += k;
        left -= (uint64_t)k;
        off += (uint64_t)k;
    }
    return (int64_t)sz;
}

sc_status sc_exr_write(sc_context *ctx, const char *path, int32_t width, int32_t height,
                       const sc_exr_channel *channels, int count)
{
    if (!path || width < 1 || height < 1 || count < 1 || count > 64 || !channels)
        return sc_context_fail(ctx, SC_INVALID_ARGUMENT, "exr: bad arguments");
    sc_outfile out;
    int err = sc__outfile_create(path, &out);
    if (err)
        return sc_context_fail(ctx, SC_IO, "%s: cannot create a temporary file beside it: %s",
                               path, strerror(err));
    exr_context_t f;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = NULL;
    init.user_data = &out.fd;
    init.write_fn = sc__exr_pwrite;
    exr_result_t rv = exr_start_write(&f, path, EXR_WRITE_FILE_DIRECTLY, &init);
    if (rv != EXR_ERR_SUCCESS) {
        sc__outfile_abort(&out);
        return sc__exr_fail(ctx, path, "open", rv);
    }
    int part;
    const char *step = "header";
    rv = exr_add_part(f, "image", EXR_STORAGE_SCANLINE, &part);
    if (!rv)
        rv = exr_initialize_required_attr_simple(f, part, width, height, EXR_COMPRESSION_ZIP);
    for (int c = 0; c < count && !rv; c++)
        rv = exr_add_channel(f, part, channels[c].name, EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LINEAR, 1, 1);
    if (!rv)
        rv = exr_write_header(f);
    int32_t lines = 1;
    if (!rv)
        rv = exr_get_scanlines_per_chunk(f, part, &lines);
    exr_encode_pipeline_t enc;
    memset(&enc, 0, sizeof enc);
    int have_enc = 0;
    for (int32_t y = 0; y < height && !rv; y += lines) {
        step = "chunk";
        exr_chunk_info_t ci;
        rv = exr_write_scanline_chunk_info(f, part, y, &ci);
        if (rv)
            break;
        rv = have_enc ? exr_encoding_update(f, part, &ci, &enc)
                      : exr_encoding_initialize(f, part, &ci, &enc);
        if (rv)
            break;
        for (int k = 0; k < enc.channel_count; k++) {
            /* Channels come back sorted by name: match them by name. */
            const float *src = NULL;
            for (int c = 0; c < count; c++)
                if (strcmp(enc.channels[k].channel_name, channels[c].name) == 0)
                    src = channels[c].data;
            enc.channels[k].encode_from_ptr = (const uint8_t *)(src + (size_t)y * width);
            enc.channels[k].user_pixel_stride = sizeof(float);
            enc.channels[k].user_line_stride = (int32_t)(sizeof(float) * width);
            enc.channels[k].user_bytes_per_element = sizeof(float);
            enc.channels[k].user_data_type = EXR_PIXEL_FLOAT;
        }
        if (!have_enc) {
            rv = exr_encoding_choose_default_routines(f, part, &enc);
            have_enc = 1;
        }
        if (!rv)
            rv = exr_encoding_run(f, part, &enc);
    }
    if (have_enc)
        exr_encoding_destroy(f, &enc);
    if (!rv) {
        step = "finish";
        rv = exr_finish(&f); /* writes the offset tables */
    } else {
        exr_finish(&f);
    }
    if (rv) {
        sc__outfile_abort(&out);
        return sc__exr_fail(ctx, path, step, rv);
    }
    if ((err = sc__outfile_commit(path, &out)) != 0)
        return sc_context_fail(ctx, SC_IO, "%s: cannot write into place: %s", path, strerror(err));
    return SC_OK;
}
