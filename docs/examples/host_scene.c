/* host_scene.c -- a host application using the installed scene and image
 * layers: two unit-field patches side by side, rendered as one scene and
 * written as OpenEXR. */
#include <splinecast.h>
#include <splinecast_image.h>
#include <splinecast_scene.h>

#include <stdio.h>

static int fail(sc_context *ctx)
{
    const char *msg;
    sc_context_error(ctx, &msg);
    fprintf(stderr, "host_scene: %s\n", msg);
    return 1;
}

int main(int argc, char **argv)
{
    if (sc_version_number() != SC_VERSION_NUMBER) {
        fprintf(stderr, "host_scene: built against %d, running %d\n", SC_VERSION_NUMBER,
                sc_version_number());
        return 1;
    }
    enum { N = 8 };
    static double P[N * N * N];
    for (int x = 0; x < N * N * N; x++)
        P[x] = 1.0;
    sc_context *ctx = sc_context_create(NULL);
    sc_scene *scene = NULL;
    if (sc_scene_create(ctx, &scene) != SC_OK)
        return fail(ctx);
    for (int p = 0; p < 2; p++) {
        sc_volume_desc vd;
        sc_volume_desc_init(&vd);
        vd.dims[0] = vd.dims[1] = vd.dims[2] = N;
        vd.coeffs = P;
        vd.placement[3] = p * 5.0; /* D = [3, 8]^3, the second shifted by 5 in x */
        if (sc_scene_add_patch(scene, &vd, NULL) != SC_OK)
            return fail(ctx);
    }
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 40, 20); /* along +z, framing both patches */
    sc_camera *cam = NULL;
    sc_image *img = NULL;
    if (sc_scene_camera(scene, &cd, &cam) != SC_OK || sc_image_create(ctx, 40, 20, &img) != SC_OK ||
        sc_scene_render(scene, cam, NULL, SC_RAY_SETUP_AUTO, img) != SC_OK)
        return fail(ctx);
    /* a ray through either patch along z crosses a chord of 5 */
    double tau = sc_image_tau(img)[10 * 40 + 10];
    const char *out = argc > 1 ? argv[1] : "host-scene.exr";
    if (sc_image_write_exr(ctx, img, out, NULL) != SC_OK)
        return fail(ctx);
    printf("scene tau = %.12f, wrote %s (kernels: %s)\n", tau, out, sc_cpu_path());
    sc_image_destroy(img);
    sc_camera_destroy(cam);
    sc_scene_destroy(scene);
    sc_context_destroy(ctx);
    return (tau > 5 - 1e-9 && tau < 5 + 1e-9) ? 0 : 1;
}
