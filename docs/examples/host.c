/* host.c -- a host application linking the installed splinecast: render
 * a small volume and print the optical depth of the centre pixel, then
 * the same through a weight store. */
#include <splinecast.h>
#include <splinecast_store.h>

#include <stdio.h>
#include <stdlib.h>

int main(void)
{
    enum { N = 16 };
    static double P[N * N * N];
    for (int x = 0; x < N * N * N; x++)
        P[x] = 1.0; /* constant field: tau = chord length */
    sc_context *ctx = sc_context_create(NULL);
    sc_volume_desc vd;
    sc_volume_desc_init(&vd);
    vd.dims[0] = vd.dims[1] = vd.dims[2] = N;
    vd.coeffs = P;
    vd.copy_coeffs = 0;
    sc_volume *vol;
    sc_camera *cam;
    sc_image *img;
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 33, 33);
    if (sc_volume_create(ctx, &vd, &vol) != SC_OK || sc_camera_create(ctx, &cd, vol, &cam) != SC_OK ||
        sc_image_create(ctx, 33, 33, &img) != SC_OK || sc_render(vol, cam, NULL, img) != SC_OK) {
        const char *msg;
        sc_context_error(ctx, &msg);
        fprintf(stderr, "host: %s\n", msg);
        return 1;
    }
    /* The centre ray runs along z through D = [3, 16]^3: chord 13. */
    double tau = sc_image_tau(img)[16 * 33 + 16];
    printf("centre tau = %.12f\n", tau);
    /* Preprocess the view into a store, render through it. */
    const char *path = "host-example.scs";
    sc_store *store = NULL;
    if (sc_preprocess(vol, cam, path, NULL) != SC_OK || sc_store_open(ctx, path, NULL, &store) != SC_OK ||
        sc_store_render(store, P, 0, img) != SC_OK) {
        const char *msg;
        sc_context_error(ctx, &msg);
        fprintf(stderr, "host: %s\n", msg);
        return 1;
    }
    double tau_store = sc_image_tau(img)[16 * 33 + 16];
    printf("centre tau from the store = %.6f\n", tau_store);
    sc_store_close(store);
    remove(path);
    if (!(tau_store > 13 - 0.05 && tau_store < 13 + 0.05))
        return 1;
    sc_image_destroy(img);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
    return (tau > 13 - 1e-9 && tau < 13 + 1e-9) ? 0 : 1;
}
