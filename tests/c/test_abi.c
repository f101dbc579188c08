/* test_abi.c -- option structs from older and newer headers, and I/O
 * interfaces of another version: an older (smaller) struct is read only
 * up to its size, with defaults for the rest; a newer (larger) one and an
 * unset size are refused; so is an sc_io of an unknown version. */
#include "test_list.h"
#include "test_util.h"

#include "splinecast_store.h"

#include <stddef.h>
#include <stdint.h>
#include <string.h>

void test_option_structs_grow(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 8, 8, 8, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 71);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 12, 12);
    sc_camera *cam = NULL;
    sc_image *img = NULL, *ref = NULL;
    CHECK_OK(sc_camera_create(ctx, &cd, vol, &cam));
    CHECK_OK(sc_image_create(ctx, 12, 12, &img));
    CHECK_OK(sc_image_create(ctx, 12, 12, &ref));
    CHECK_OK(sc_render(vol, cam, NULL, ref));

    /* an "older header": a struct that ends before `shading`, whose bytes
     * past its size are garbage the library must not read */
    union {
        sc_render_opts o;
        unsigned char bytes[sizeof(sc_render_opts) + 64];
    } u;
    memset(u.bytes, 0xA5, sizeof u.bytes);
    size_t old_size = offsetof(sc_render_opts, shading);
    sc_render_opts_init_sized(&u.o, old_size);
    CHECK(u.o.size == old_size);
    CHECK(u.bytes[old_size] == 0xA5); /* init wrote nothing past it either */
    u.o.threads = 1;
    CHECK_OK(sc_render(vol, cam, &u.o, img));
    CHECK(!sc_image_has_shading(img)); /* shading took its default (off) */
    CHECK(test_max_abs_diff(sc_image_tau(img), sc_image_tau(ref), 144) == 0);

    /* a "newer header": larger than this library knows */
    sc_render_opts_init_sized(&u.o, sizeof(sc_render_opts) + 16);
    CHECK(u.bytes[sizeof(sc_render_opts)] == 0); /* the unknown tail zeroed */
    const char *msg = NULL;
    CHECK(sc_render(vol, cam, &u.o, img) == SC_UNSUPPORTED);
    CHECK(sc_context_error(ctx, &msg) == SC_UNSUPPORTED && strstr(msg, "newer"));
    /* never initialised */
    sc_render_opts zero;
    memset(&zero, 0, sizeof zero);
    CHECK(sc_render(vol, cam, &zero, img) == SC_INVALID_ARGUMENT);
    CHECK(sc_context_error(ctx, &msg) == SC_INVALID_ARGUMENT && strstr(msg, "_init"));
    /* the same rule for the other option structs */
    sc_preprocess_opts po;
    sc_preprocess_opts_init(&po);
    CHECK(po.size == sizeof po && po.bits == 8);
    po.size = sizeof po + 8;
    CHECK(sc_preprocess(vol, cam, "abi-never.scs", &po) == SC_UNSUPPORTED);
    sc_context_error(ctx, NULL);
    sc_store_open_opts oo;
    sc_store_open_opts_init(&oo);
    CHECK(oo.size == sizeof oo && oo.mem_budget == 0);
    oo.size = 0;
    sc_store *st = NULL;
    CHECK(sc_store_open(ctx, "abi-never.scs", &oo, &st) == SC_INVALID_ARGUMENT && !st);
    sc_context_error(ctx, NULL);
    /* an I/O interface of a version this library does not know */
    sc_io io = *sc_io_posix();
    io.version = SC_IO_VERSION + 1;
    sc_store_open_opts_init(&oo);
    oo.io = &io;
    CHECK(sc_store_open(ctx, "abi-never.scs", &oo, &st) == SC_UNSUPPORTED && !st);
    CHECK(sc_context_error(ctx, &msg) == SC_UNSUPPORTED && strstr(msg, "version"));
    sc_image_destroy(img);
    sc_image_destroy(ref);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}
