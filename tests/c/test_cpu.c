/* test_cpu.c -- the kernels' copies for every instruction set give the
 * same values: each table is called directly on the same rays and bricks
 * (those this CPU can run), and compared with the generic copy.
 * Bounds: tau to 1e-13 relative per pixel (a positive volume) or of the
 * image's largest |tau| (a signed one); footprint weights to 1e-13 of the
 * coefficient's largest weight, on the same pixels. */
#include "test_list.h"
#include "test_util.h"

#include "sc_color.h"
#include "sc_cpu.h"
#include "sc_footprint.h"
#include "sc_raycast.h"

#include <math.h>
#include <string.h>

#define SC_CPU_TOL 1e-13

SC__KERNEL_DECLARE(sc__raycast_kernels, sc__raycast);
SC__KERNEL_DECLARE(sc__footprint_kernels, sc__footprint);
SC__KERNEL_DECLARE(sc__color_kernels, sc__colorcast);

/* The copies this build has and this CPU runs, generic first. */
static int cpu_tables(const sc__raycast_kernels *rk[SC__CPU_COUNT],
                      const sc__footprint_kernels *fk[SC__CPU_COUNT], const char *names[])
{
    int n = 0;
    rk[n] = &sc__raycast_generic;
    fk[n] = &sc__footprint_generic;
    names[n++] = "generic";
#if defined(SC_KERNELS_MULTI) && defined(__GNUC__)
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
        __builtin_cpu_supports("bmi2")) {
        rk[n] = &sc__raycast_avx2;
        fk[n] = &sc__footprint_avx2;
        names[n++] = "avx2";
    }
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
        __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") &&
        __builtin_cpu_supports("avx512cd")) {
        rk[n] = &sc__raycast_avx512;
        fk[n] = &sc__footprint_avx512;
        names[n++] = "avx512";
    }
#endif
    return n;
}

static void cpu_compare_tau(sc_context *ctx, sc_volume *vol, const sc_camera_desc *cd,
                            int per_pixel, const sc__raycast_kernels *const *rk, int nk,
                            const char *const *names)
{
    sc_camera *cam = NULL;
    CHECK_OK(sc_camera_create(ctx, cd, vol, &cam));
    if (!cam)
        return;
    int32_t W = cd->width, H = cd->height;
    double *tau = calloc((size_t)W * H * nk, sizeof *tau);
    double *hit = calloc((size_t)W * H * nk, sizeof *hit);
    sc__hit_rule rule;
    memset(&rule, 0, sizeof rule);
    rule.iso = 0.3;
    rule.sign = 1;
    double big = 0;
    int rays = 0;
    for (int32_t row = 0; row < H; row++)
        for (int32_t col = 0; col < W; col++) {
            double o[3], d[3], smin;
            sc_camera_pixel_ray(cam, col, row, o, d, &smin);
            sc__ray r;
            if (sc__ray_setup(vol, o, d, smin, &r) != 1)
                continue;
            rays++;
            for (int k = 0; k < nk; k++) {
                sc__trace_out out;
                rk[k]->trace(vol, &r, &rule, 1, NULL, &out);
                tau[((size_t)row * W + col) * nk + k] = out.tau;
                hit[((size_t)row * W + col) * nk + k] = out.hit ? out.s : -1;
            }
            double t0 = fabs(tau[((size_t)row * W + col) * nk]);
            big = t0 > big ? t0 : big;
        }
    CHECK(rays > W * H / 4);
    for (int k = 1; k < nk; k++) {
        double worst = 0, worst_hit = 0;
        for (size_t p = 0; p < (size_t)W * H; p++) {
            double a = tau[p * nk], b = tau[p * nk + k];
            double scale = per_pixel ? fabs(a) : big;
            if (scale > 0)
                worst = test_worst(worst, fabs(a - b) / scale);
            double ha = hit[p * nk], hb = hit[p * nk + k];
            if ((ha < 0) != (hb < 0))
                worst_hit = INFINITY;
            else if (ha >= 0)
                worst_hit = test_worst(worst_hit, fabs(ha - hb));
        }
        if (!(worst <= SC_CPU_TOL) || !(worst_hit <= 1e-9))
            fprintf(stderr, "cpu paths: %s vs generic: tau %.3g, hit %.3g\n", names[k], worst,
                    worst_hit);
        CHECK(worst <= SC_CPU_TOL);
        CHECK(worst_hit <= 1e-9);
    }
    free(tau);
    free(hit);
    sc_camera_destroy(cam);
}

void test_cpu_paths_agree(void)
{
    const sc__raycast_kernels *rk[SC__CPU_COUNT];
    const sc__footprint_kernels *fk[SC__CPU_COUNT];
    const char *names[SC__CPU_COUNT];
    int nk = cpu_tables(rk, fk, names);
    sc_context *ctx = sc_context_create(NULL);
    /* the cubic fast kernel on a positive volume, per pixel */
    sc_volume *pos = test_volume(ctx, 14, 13, 12, 4, 4, 4, SC_DOMAIN_VALID, 0.0, 1.0, 11);
    /* the generic kernel: mixed orders on the full domain, signed */
    sc_volume *mix = test_volume(ctx, 9, 10, 11, 1, 2, 3, SC_DOMAIN_FULL, -1.0, 1.0, 12);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 48, 40);
    cd.dir[0] = 1;
    cd.dir[1] = 2;
    cd.dir[2] = 3;
    cpu_compare_tau(ctx, pos, &cd, 1, rk, nk, names);
    cpu_compare_tau(ctx, mix, &cd, 0, rk, nk, names);
    cd.projection = SC_PERSPECTIVE;
    cpu_compare_tau(ctx, pos, &cd, 1, rk, nk, names);

    /* footprints of one interior brick, every copy on the same pixels */
    cd.projection = SC_ORTHOGRAPHIC;
    sc_camera *cam = NULL;
    CHECK_OK(sc_camera_create(ctx, &cd, pos, &cam));
    const int32_t c0[3] = {3, 4, 2}, c1[3] = {7, 8, 6}, bn[3] = {4, 4, 4};
    sc__builder bd[SC__CPU_COUNT];
    for (int k = 0; k < nk; k++) {
        CHECK(sc__builder_init(&bd[k], ctx, 64));
        CHECK_OK(fk[k]->brick_footprints(&bd[k], pos, cam, c0, c1, bn));
    }
    for (int k = 1; k < nk; k++) {
        double worst = 0;
        size_t entries = 0;
        for (int c = 0; c < 64; c++) {
            const sc__list *a = &bd[0].lists[c], *b = &bd[k].lists[c];
            double wmax = 0;
            for (size_t e = 0; e < a->n; e++)
                wmax = a->e[e].w > wmax ? a->e[e].w : wmax;
            CHECK(a->n == b->n);
            for (size_t e = 0; e < a->n && e < b->n; e++) {
                CHECK(a->e[e].row == b->e[e].row && a->e[e].col == b->e[e].col);
                worst = test_worst(worst, fabs(a->e[e].w - b->e[e].w) / wmax);
            }
            entries += a->n;
        }
        CHECK(entries > 1000);
        if (!(worst <= SC_CPU_TOL))
            fprintf(stderr, "cpu paths: %s vs generic footprints: %.3g\n", names[k], worst);
        CHECK(worst <= SC_CPU_TOL);
    }
    for (int k = 0; k < nk; k++)
        sc__builder_free(&bd[k]);
    sc_camera_destroy(cam);
    sc_volume_destroy(pos);
    sc_volume_destroy(mix);
    sc_context_destroy(ctx);
}

/* The coloured integration along each ray, every copy on the same
 * pixels (a transfer function with kinks inside the volume's range, and
 * a density that stops some rays early): within 1e-13 of the colours'
 * scale. */
void test_cpu_color_paths_agree(void)
{
    const sc__color_kernels *ck[SC__CPU_COUNT] = {&sc__colorcast_generic};
    const sc__raycast_kernels *rk[SC__CPU_COUNT];
    const sc__footprint_kernels *fk[SC__CPU_COUNT];
    const char *names[SC__CPU_COUNT];
    int nk = cpu_tables(rk, fk, names);
    for (int k = 1; k < nk; k++)
#if defined(SC_KERNELS_MULTI)
        ck[k] = !strcmp(names[k], "avx2") ? &sc__colorcast_avx2 : &sc__colorcast_avx512;
#else
        ck[k] = &sc__colorcast_generic;
#endif
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 14, 13, 12, 4, 4, 4, SC_DOMAIN_VALID, -0.2, 1.0, 13);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 40, 36);
    cd.dir[0] = 1;
    cd.dir[1] = -2;
    cd.dir[2] = 3;
    sc_camera *cam = NULL;
    CHECK_OK(sc_camera_create(ctx, &cd, vol, &cam));
    const double tq[4] = {0, 0.3, 0.6, 1.0};
    const double trgb[12] = {0, 0, 0, 0.9, 0.2, 0.1, 0.2, 0.8, 0.3, 1, 1, 1};
    sc_transfer tf = {4, tq, trgb, 1.0};
    sc_color_opts o;
    sc_color_opts_init(&o);
    o.transfer = &tf;
    o.sigma = 0.8;
    o.tol = 1e-9;
    sc__color_field f;
    CHECK_OK(sc__color_field_make(vol, &o, 0, &f));
    double worst = 0, lit = 0;
    for (int32_t row = 0; row < cd.height; row++)
        for (int32_t col = 0; col < cd.width; col++) {
            double ref[4], got[4];
            ck[0]->ray(&f, cam, col, row, NULL, NULL, ref, NULL);
            lit += ref[3] > 0.5;
            for (int k = 1; k < nk; k++) {
                ck[k]->ray(&f, cam, col, row, NULL, NULL, got, NULL);
                for (int c = 0; c < 4; c++)
                    worst = test_worst(worst, fabs(got[c] - ref[c]));
            }
        }
    CHECK(lit > 100);
    if (!(worst <= SC_CPU_TOL))
        fprintf(stderr, "cpu paths: colour %.3g\n", worst);
    CHECK(worst <= SC_CPU_TOL);
    sc__color_field_free(&f);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

/* The process's choice and its refusals are reported, never a crash. */
void test_cpu_path_reported(void)
{
    const char *why = NULL, *path = sc_cpu_path();
    sc_status st = sc_cpu_status(&why);
    CHECK(why != NULL);
    CHECK(!strcmp(path, "generic") || !strcmp(path, "avx2") || !strcmp(path, "avx512") ||
          !strcmp(path, "native"));
    const char *want = getenv("SPLINECAST_CPU");
    if (want && *want && st == SC_OK) /* forced and accepted: that path runs */
        CHECK(!strcmp(path, want));
    if (st != SC_OK) /* refused: the generic kernels, and a reason */
        CHECK(!strcmp(path, "generic") && strstr(why, "SPLINECAST_CPU") != NULL);
    CHECK(sc_version_number() == SC_VERSION_NUMBER);
    char v[32];
    snprintf(v, sizeof v, "%d.%d.%d", SC_VERSION_MAJOR, SC_VERSION_MINOR, SC_VERSION_PATCH);
    CHECK(!strcmp(sc_version_string(), v));
}
