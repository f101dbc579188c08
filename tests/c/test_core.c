/* test_core.c -- unit tests of the core: basis, exact weights, traversal
 * on extreme rays, iso-surface, rendering, cameras, errors, .npy. */
#include "sc_basis.h"
#include "sc_iso.h"
#include "test_list.h"
#include "test_util.h"

#include <math.h>
#include <string.h>

/* ---- basis ---------------------------------------------------------- */

void test_basis_partition_of_unity(void)
{
    unsigned long long s = 1;
    for (int o = 1; o <= 4; o++)
        for (int it = 0; it < 1000; it++) {
            double t = test_rand(&s), sum = 0, b[4];
            sc__basis_eval(o, t, b);
            for (int r = 0; r < o; r++)
                sum += b[r];
            CHECK_CLOSE(sum, 1.0, 1e-15, 0);
            /* the tables against Cox-de Boor */
            double x = o * test_rand(&s);
            CHECK_CLOSE(sc__cardinal(o, x), ref_basis(0, o, x), 1e-14, 1e-15);
        }
}

void test_basis_integral_symmetry(void)
{
    unsigned long long s = 2;
    for (int o = 1; o <= 4; o++) {
        double integral = 0; /* exact: integrate the piece polynomials */
        for (int r = 0; r < o; r++)
            for (int n = 0; n < 4; n++)
                integral += SC_PIECE[o - 1][r][n] / (n + 1);
        CHECK_CLOSE(integral, 1.0, 1e-15, 0);
        for (int it = 0; it < 200; it++) {
            double x = o * test_rand(&s);
            CHECK_CLOSE(sc__cardinal(o, x), sc__cardinal(o, o - x), 1e-14, 1e-15);
        }
    }
    CHECK_CLOSE(sc__cardinal(4, 2.0), 2.0 / 3.0, 1e-15, 0);
}

/* Value and derivatives up to o-2 agree across every interior knot. */
void test_basis_continuity(void)
{
    for (int o = 2; o <= 4; o++)
        for (int m = 1; m < o; m++) {
            /* Piece on [m-1, m) is r = o-m, on [m, m+1) is r = o-1-m. */
            const double *left = SC_PIECE[o - 1][o - m], *right = SC_PIECE[o - 1][o - 1 - m];
            double l[4], r[4];
            memcpy(l, left, sizeof l);
            memcpy(r, right, sizeof r);
            for (int d = 0; d <= o - 2; d++) {
                double lv = l[0] + l[1] + l[2] + l[3]; /* at t = 1 */
                double rv = r[0];                      /* at t = 0 */
                CHECK_CLOSE(lv, rv, 1e-14, 1e-15);
                for (int k = 0; k < 3; k++) { /* differentiate */
                    l[k] = (k + 1) * l[k + 1];
                    r[k] = (k + 1) * r[k + 1];
                }
                l[3] = r[3] = 0;
            }
        }
}

/* ---- weights -------------------------------------------------------- */

static void random_ray(unsigned long long *s, const double lo[3], const double hi[3], double o[3],
                       double d[3])
{
    /* Through a random point of the box, random direction. */
    double p[3], l = 0;
    for (int a = 0; a < 3; a++) {
        p[a] = lo[a] + (hi[a] - lo[a]) * test_rand(s);
        d[a] = 2 * test_rand(s) - 1;
        l += d[a] * d[a];
    }
    l = sqrt(l);
    for (int a = 0; a < 3; a++) {
        d[a] /= l;
        o[a] = p[a] - 50 * d[a];
    }
}

static void check_ray_weights(sc_volume *vol, const double o[3], const double d[3], double smin,
                              int *checked)
{
    sc_volume_desc vd;
    sc_volume_get_desc(vol, &vd);
    int n[3] = {vd.dims[0], vd.dims[1], vd.dims[2]}, ord[3] = {vd.order[0], vd.order[1], vd.order[2]};
    double lo[3], hi[3];
    sc_volume_domain_box(vol, lo, hi, NULL, NULL);
    size_t total = (size_t)n[0] * n[1] * n[2];
    sc_weight *w = malloc(total * sizeof *w);
    size_t count = 0;
    CHECK_OK(sc_ray_weights(vol, o, d, smin, w, total, &count));
    double sa, sb;
    int in = ref_clip(lo, hi, o, d, smin, &sa, &sb);
    if (!in)
        CHECK(count == 0);
    /* Every coefficient: the listed ones match, the others are zero. */
    size_t next = 0;
    for (int i = 0; i < n[0]; i++)
        for (int j = 0; j < n[1]; j++)
            for (int k = 0; k < n[2]; k++) {
                int c[3] = {i, j, k};
                int64_t idx = ((int64_t)i * n[1] + j) * n[2] + k;
                double got = 0;
                if (next < count && w[next].index == idx)
                    got = w[next++].weight;
                double ref = in ? ref_integral(n, ord, NULL, c, o, d, sa, sb) : 0;
                CHECK_CLOSE(got, ref, 1e-12, 1e-14);
                (*checked)++;
            }
    CHECK(next == count);
    free(w);
}

void test_segment_exactness(void)
{
    sc_context *ctx = sc_context_create(NULL);
    unsigned long long s = 3;
    int checked = 0;
    for (int it = 0; it < 40; it++) {
        int o[3], n[3];
        for (int a = 0; a < 3; a++) {
            o[a] = 1 + (int)(4 * test_rand(&s));
            n[a] = o[a] + (int)(5 * test_rand(&s));
        }
        sc_domain dom = it % 2 ? SC_DOMAIN_FULL : SC_DOMAIN_VALID;
        sc_volume *vol = test_volume(ctx, n[0], n[1], n[2], o[0], o[1], o[2], dom, 0, 1, s);
        double lo[3], hi[3], org[3], d[3];
        sc_volume_domain_box(vol, lo, hi, NULL, NULL);
        for (int r = 0; r < 5; r++) {
            random_ray(&s, lo, hi, org, d);
            check_ray_weights(vol, org, d, -INFINITY, &checked);
            /* perspective: a ray starting inside */
            double e[3];
            for (int a = 0; a < 3; a++)
                e[a] = org[a] + 50 * d[a];
            check_ray_weights(vol, e, d, 0, &checked);
        }
        sc_volume_destroy(vol);
    }
    CHECK(checked > 10000);
    sc_context_destroy(ctx);
}

void test_weights_sum_and_tau(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 9, 8, 10, 4, 3, 4, SC_DOMAIN_VALID, -1, 2, 7);
    sc_volume_desc vd;
    sc_volume_get_desc(vol, &vd);
    unsigned long long s = 4;
    double lo[3], hi[3];
    sc_volume_domain_box(vol, lo, hi, NULL, NULL);
    sc_weight w[2000];
    for (int it = 0; it < 200; it++) {
        double o[3], d[3], tau, chord;
        random_ray(&s, lo, hi, o, d);
        size_t count;
        CHECK_OK(sc_ray_weights(vol, o, d, -INFINITY, w, 2000, &count));
        CHECK_OK(sc_ray_tau(vol, o, d, -INFINITY, &tau, &chord));
        double sum = 0, wsum = 0;
        for (size_t x = 0; x < count; x++) {
            sum += w[x].weight * vd.coeffs[w[x].index];
            wsum += w[x].weight;
            CHECK(w[x].weight > 0);
            CHECK(x == 0 || w[x].index > w[x - 1].index);
        }
        CHECK_CLOSE(sum, tau, 1e-12, 1e-13);
        CHECK_CLOSE(wsum, chord, 1e-12, 1e-13); /* partition of unity in D */
    }
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

static sc_volume *constant_volume(sc_context *ctx, int n, int o, double c)
{
    double *P = malloc(sizeof(double) * n * n * n);
    for (int x = 0; x < n * n * n; x++)
        P[x] = c;
    sc_volume_desc vd;
    sc_volume_desc_init(&vd);
    vd.dims[0] = vd.dims[1] = vd.dims[2] = n;
    vd.order[0] = vd.order[1] = vd.order[2] = o;
    vd.coeffs = P;
    sc_volume *vol;
    CHECK_OK(sc_volume_create(ctx, &vd, &vol));
    free(P);
    return vol;
}

/* Rays that stress the walk: on knot planes, edges, corners, grazing. */
static int extreme_ray(int kind, unsigned long long *s, double o[3], double d[3])
{
    for (int a = 0; a < 3; a++)
        o[a] = 3 + 5 * test_rand(s);
    switch (kind) {
    case 0: /* axis-parallel, on a knot plane */
        o[0] = 5, d[0] = 0, d[1] = 0, d[2] = 1;
        break;
    case 1: /* along a knot edge */
        o[0] = 5, o[1] = 6, d[0] = 0, d[1] = 0, d[2] = -1;
        break;
    case 2: /* through knot corners: the main diagonal */
        o[0] = o[1] = o[2] = 4, d[0] = d[1] = d[2] = 1;
        break;
    case 3: /* diagonal in a knot plane, through edges */
        o[0] = 5, o[1] = 4, o[2] = 4, d[0] = 0, d[1] = 1, d[2] = 1;
        break;
    case 4: /* grazing: tiny components 1e-15 .. 1e-3 */
    {
        double e = pow(10, -15 + 12 * test_rand(s));
        d[0] = e, d[1] = 1, d[2] = e * test_rand(s);
        break;
    }
    case 5: /* in the domain's face */
        o[0] = 3, d[0] = 0, d[1] = 1, d[2] = 2;
        break;
    case 6: /* through a corner of D only */
        o[0] = 3, o[1] = 3, o[2] = 3, d[0] = 1, d[1] = -1, d[2] = 1;
        break;
    default: /* random direction through a knot point */
        o[0] = 5, o[1] = 5, o[2] = 5;
        for (int a = 0; a < 3; a++)
            d[a] = 2 * test_rand(s) - 1;
        break;
    }
    return 1;
}

void test_constant_field_chord(void)
{
    sc_context *ctx = sc_context_create(NULL);
    unsigned long long s = 5;
    for (int o = 1; o <= 4; o++) {
        sc_volume *vol = constant_volume(ctx, 11, o, 2.5);
        double lo[3], hi[3];
        sc_volume_domain_box(vol, lo, hi, NULL, NULL);
        for (int it = 0; it < 400; it++) {
            double org[3], d[3], tau, chord, sa, sb;
            if (it < 80)
                extreme_ray(it % 8, &s, org, d);
            else
                random_ray(&s, lo, hi, org, d);
            if (it < 80) /* shift into this order's domain */
                for (int a = 0; a < 3; a++)
                    org[a] += o - 4;
            CHECK_OK(sc_ray_tau(vol, org, d, -INFINITY, &tau, &chord));
            double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), du[3];
            for (int a = 0; a < 3; a++)
                du[a] = d[a] / l;
            double ref = ref_clip(lo, hi, org, du, -INFINITY, &sa, &sb) ? sb - sa : 0;
            CHECK_CLOSE(chord, ref, 1e-12, 1e-12);
            CHECK_CLOSE(tau, 2.5 * chord, 1e-12, 1e-12);
        }
        sc_volume_destroy(vol);
    }
    sc_context_destroy(ctx);
}

void test_extreme_rays(void)
{
    sc_context *ctx = sc_context_create(NULL);
    unsigned long long s = 6;
    for (int o = 2; o <= 4; o++) {
        sc_volume *vol = test_volume(ctx, 10, 10, 10, o, o, o, SC_DOMAIN_VALID, 0, 1, 11 + o);
        int checked = 0;
        for (int it = 0; it < 16; it++) {
            double org[3], d[3];
            extreme_ray(it % 8, &s, org, d);
            for (int a = 0; a < 3; a++)
                org[a] += o - 4;
            double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            for (int a = 0; a < 3; a++)
                d[a] /= l;
            check_ray_weights(vol, org, d, -INFINITY, &checked);
        }
        /* a ray that misses D */
        double org[3] = {-5, -5, -5}, d[3] = {1, 0, 0}, tau = 1, chord = 1;
        size_t count = 7;
        CHECK_OK(sc_ray_tau(vol, org, d, -INFINITY, &tau, &chord));
        CHECK(tau == 0 && chord == 0);
        CHECK_OK(sc_ray_weights(vol, org, d, -INFINITY, NULL, 0, &count));
        CHECK(count == 0);
        sc_volume_destroy(vol);
    }
    sc_context_destroy(ctx);
}

/* ---- iso-surface ---------------------------------------------------- */

void test_linear_precision_iso(void)
{
    sc_context *ctx = sc_context_create(NULL);
    unsigned long long s = 8;
    for (int o = 2; o <= 4; o++) {
        int n = 12;
        double *P = malloc(sizeof(double) * n * n * n);
        for (int i = 0; i < n; i++)
            for (int x = 0; x < n * n; x++)
                P[i * n * n + x] = i + o / 2.0; /* Greville: q = u */
        sc_volume_desc vd;
        sc_volume_desc_init(&vd);
        vd.dims[0] = vd.dims[1] = vd.dims[2] = n;
        vd.order[0] = vd.order[1] = vd.order[2] = o;
        vd.coeffs = P;
        sc_volume *vol;
        CHECK_OK(sc_volume_create(ctx, &vd, &vol));
        for (int it = 0; it < 100; it++) {
            double x[3] = {o - 1 + (n - o + 1) * test_rand(&s), o - 1 + (n - o + 1) * test_rand(&s),
                           o - 1 + (n - o + 1) * test_rand(&s)};
            double q, g[3];
            CHECK_OK(sc_volume_eval(vol, x, &q, g));
            CHECK_CLOSE(q, x[0], 1e-13, 1e-13);
            CHECK_CLOSE(g[0], 1.0, 1e-12, 0);
            CHECK_CLOSE(g[1], 0.0, 0, 1e-12);
            /* A ray along +x (oblique in y, z) hits the plane u = q0. */
            double q0 = o - 1 + 0.5 + (n - o) * test_rand(&s);
            double d[3] = {1, 0.3 * (test_rand(&s) - 0.5), 0.3 * (test_rand(&s) - 0.5)};
            double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            for (int a = 0; a < 3; a++)
                d[a] /= l;
            double org[3] = {0, 0.5 * (o - 1 + n), 0.5 * (o - 1 + n)};
            int hit;
            double sh, nn[3];
            CHECK_OK(sc_ray_iso_hit(vol, org, d, -INFINITY, q0, &hit, &sh, nn));
            CHECK(hit);
            CHECK_CLOSE(sh, q0 / d[0], 1e-12, 1e-12);
            CHECK_CLOSE(nn[0], -1.0, 1e-12, 0);
            /* tau of q = u along the chord is the integral of u(s) */
            double tau, chord, sa, sb, lo[3], hi[3];
            sc_volume_domain_box(vol, lo, hi, NULL, NULL);
            CHECK_OK(sc_ray_tau(vol, org, d, -INFINITY, &tau, &chord));
            if (ref_clip(lo, hi, org, d, -INFINITY, &sa, &sb)) {
                double ref = d[0] * 0.5 * (sb * sb - sa * sa);
                CHECK_CLOSE(tau, ref, 1e-12, 1e-12);
            }
            /* Entering already above the level: hit at the entry. */
            CHECK_OK(sc_ray_iso_hit(vol, org, d, -INFINITY, o - 1.5, &hit, &sh, nn));
            CHECK(hit && fabs(sh - sa) < 1e-12);
        }
        sc_volume_destroy(vol);
        free(P);
    }
    sc_context_destroy(ctx);
}

void test_iso_first_crossing(void)
{
    sc_context *ctx = sc_context_create(NULL);
    unsigned long long s = 9;
    int n[3] = {9, 9, 9}, o[3] = {4, 4, 4};
    sc_volume *vol = test_volume(ctx, 9, 9, 9, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 21);
    sc_volume_desc vd;
    sc_volume_get_desc(vol, &vd);
    double lo[3], hi[3];
    sc_volume_domain_box(vol, lo, hi, NULL, NULL);
    int hits = 0;
    for (int it = 0; it < 300; it++) {
        double org[3], d[3], sa, sb;
        random_ray(&s, lo, hi, org, d);
        if (!ref_clip(lo, hi, org, d, -INFINITY, &sa, &sb))
            continue;
        int hit;
        double sh;
        CHECK_OK(sc_ray_iso_hit(vol, org, d, -INFINITY, 55.0, &hit, &sh, NULL));
        /* Dense independent samples: none may reach the level before the
         * reported hit, and the hit itself must be on the level. */
        double end = hit ? sh : sb;
        for (double t = sa + 1e-9; t < end - 1e-9; t += 1e-3) {
            double p[3] = {org[0] + t * d[0], org[1] + t * d[1], org[2] + t * d[2]};
            double v;
            CHECK_OK(sc_volume_eval(vol, p, &v, NULL));
            if (v >= 55.0) {
                fprintf(stderr, "missed crossing at s=%g (reported %g)\n", t, end);
                test_failures++;
                break;
            }
        }
        if (hit) {
            hits++;
            double se = sh > sa + 1e-9 ? sh : sa + 1e-9; /* stay inside D */
            double p[3] = {org[0] + se * d[0], org[1] + se * d[1], org[2] + se * d[2]};
            double v;
            CHECK_OK(sc_volume_eval(vol, p, &v, NULL));
            if (sh > sa + 1e-12)
                CHECK_CLOSE(v, 55.0, 1e-10, 1e-9);
            else
                CHECK(v >= 55.0 - 1e-9);
        }
    }
    CHECK(hits > 50);
    /* A thin feature: one coefficient, level just below its peak; a
     * fixed-step search would step over it. */
    double *P = calloc(9 * 9 * 9, sizeof *P);
    P[(4 * 9 + 4) * 9 + 4] = 100;
    sc_volume_desc td;
    sc_volume_desc_init(&td);
    td.dims[0] = td.dims[1] = td.dims[2] = 9;
    td.coeffs = P;
    sc_volume *thin;
    CHECK_OK(sc_volume_create(ctx, &td, &thin));
    double peak = 100 * 8.0 / 27.0; /* (2/3)^3 at the centre (6, 6, 6) */
    double org[3] = {0, 6, 6}, d[3] = {1, 0, 0};
    int hit;
    double sh;
    CHECK_OK(sc_ray_iso_hit(thin, org, d, -INFINITY, peak - 1e-7, &hit, &sh, NULL));
    CHECK(hit && fabs(sh - 6.0) < 1e-3);
    CHECK_OK(sc_ray_iso_hit(thin, org, d, -INFINITY, peak + 1e-7, &hit, &sh, NULL));
    CHECK(!hit);
    (void)n, (void)o;
    free(P);
    sc_volume_destroy(thin);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

/* ---- rendering and cameras ------------------------------------------ */

static void render_with(sc_volume *vol, sc_camera *cam, int threads, sc_image *img)
{
    sc_render_opts ro;
    sc_render_opts_init(&ro);
    ro.threads = threads;
    ro.shading = 1;
    ro.surface.iso = 50;
    CHECK_OK(sc_render(vol, cam, &ro, img));
}

void test_render_threads_identical(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 14, 12, 13, 4, 4, 4, SC_DOMAIN_FULL, 0, 100, 31);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 67, 45);
    cd.dir[0] = 1, cd.dir[1] = 2, cd.dir[2] = 3;
    sc_camera *cam;
    CHECK_OK(sc_camera_create(ctx, &cd, vol, &cam));
    sc_image *a, *b;
    CHECK_OK(sc_image_create(ctx, 67, 45, &a));
    CHECK_OK(sc_image_create(ctx, 67, 45, &b));
    render_with(vol, cam, 1, a);
    size_t n = 67 * 45;
    int any_hit = 0;
    for (size_t x = 0; x < n; x++)
        any_hit |= isfinite(sc_image_z(a)[x]);
    CHECK(any_hit);
    for (int t = 2; t <= 5; t++) {
        render_with(vol, cam, t, b);
        CHECK(memcmp(sc_image_tau(a), sc_image_tau(b), n * sizeof(double)) == 0);
        CHECK(memcmp(sc_image_z(a), sc_image_z(b), n * sizeof(double)) == 0);
        CHECK(memcmp(sc_image_normal(a), sc_image_normal(b), 3 * n * sizeof(double)) == 0);
    }
    sc_image_destroy(a);
    sc_image_destroy(b);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

void test_render_matches_single_rays(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 10, 11, 12, 3, 4, 2, SC_DOMAIN_VALID, 0, 100, 41);
    /* Zero a slab so that the render's empty-space skipping is exercised:
     * skipped cells must leave tau and the hit bit-identical. */
    double *P = sc_volume_coeffs(vol);
    for (int x = 0; x < 4 * 11 * 12; x++)
        P[x] = 0;
    for (int persp = 0; persp < 2; persp++) {
        sc_camera_desc cd;
        sc_camera_desc_init(&cd, 31, 23);
        if (persp) {
            cd.projection = SC_PERSPECTIVE;
            cd.eye[0] = 20, cd.eye[1] = 14, cd.eye[2] = -9;
            cd.fovy_deg = 50;
        } else {
            cd.dir[0] = -1, cd.dir[1] = 0.5, cd.dir[2] = 0.25;
        }
        sc_camera *cam;
        sc_image *img;
        CHECK_OK(sc_camera_create(ctx, &cd, vol, &cam));
        CHECK_OK(sc_image_create(ctx, 31, 23, &img));
        render_with(vol, cam, 2, img);
        for (int r = 0; r < 23; r += 3)
            for (int c = 0; c < 31; c += 2) {
                double o[3], d[3], smin, tau, chord, sh, nn[3];
                int hit;
                sc_camera_pixel_ray(cam, c, r, o, d, &smin);
                CHECK(smin == (persp ? 0 : -INFINITY));
                CHECK_OK(sc_ray_tau(vol, o, d, smin, &tau, &chord));
                CHECK_OK(sc_ray_iso_hit(vol, o, d, smin, 50, &hit, &sh, nn));
                size_t px = (size_t)r * 31 + c;
                /* a perspective render walks the rays: the same bits; an
                 * orthographic one sums the same segments cell by cell,
                 * q in power form (sc_cellcast.h): within 1e-14 L max|P| */
                if (persp)
                    CHECK(tau == sc_image_tau(img)[px]);
                else
                    CHECK(fabs(tau - sc_image_tau(img)[px]) <= 1e-14 * chord * 100);
                CHECK((chord > 0) == (sc_image_alpha(img)[px] == 1));
                CHECK(sh == sc_image_z(img)[px]);
                CHECK(!hit || nn[0] == sc_image_normal(img)[3 * px]);
            }
        sc_image_destroy(img);
        sc_camera_destroy(cam);
    }
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

void test_camera_framing(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = constant_volume(ctx, 10, 4, 1); /* D = [3, 10]^3 */
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 200, 100);
    CHECK_OK(sc_camera_desc_axis(&cd, "+z"));
    sc_camera *cam;
    CHECK_OK(sc_camera_create(ctx, &cd, vol, &cam));
    sc_camera_info ci;
    sc_camera_get_info(cam, &ci);
    CHECK_CLOSE(ci.pixel_size, 1.05 * 7.0 / 100, 1e-15, 0); /* max(7/200, 7/100) */
    CHECK_CLOSE(ci.half_diagonal, 3.5 * sqrt(3.0), 1e-15, 0);
    CHECK(ci.right[0] == -1 && ci.upv[1] == 1); /* (0,0,1) x (0,1,0) = (-1,0,0) */
    double o[3], d[3], smin;
    sc_camera_pixel_ray(cam, 0, 0, o, d, &smin);
    double h = ci.pixel_size, R = ci.half_diagonal;
    CHECK_CLOSE(o[0], 6.5 + (0.5 - 100) * h * -1, 1e-14, 1e-14);
    CHECK_CLOSE(o[1], 6.5 - (0.5 - 50) * h, 1e-14, 1e-14);
    CHECK_CLOSE(o[2], 6.5 - R, 1e-14, 1e-14);
    CHECK(d[2] == 1);
    sc_camera_destroy(cam);
    /* Looking along y: the default up becomes +z. */
    CHECK_OK(sc_camera_desc_axis(&cd, "-y"));
    CHECK_OK(sc_camera_create(ctx, &cd, vol, &cam));
    sc_camera_get_info(cam, &ci);
    CHECK(fabs(ci.upv[2]) > 0.999);
    sc_camera_destroy(cam);
    CHECK(sc_camera_desc_axis(&cd, "+w") == SC_INVALID_ARGUMENT);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

void test_perspective_eye_inside(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 10, 10, 10, 4, 4, 4, SC_DOMAIN_VALID, 0, 1, 51);
    sc_volume_desc vd;
    sc_volume_get_desc(vol, &vd);
    int n[3] = {10, 10, 10}, o[3] = {4, 4, 4};
    double lo[3], hi[3];
    sc_volume_domain_box(vol, lo, hi, NULL, NULL);
    /* eye inside D, and eye on a knot plane */
    const double eyes[2][3] = {{6.3, 5.1, 7.7}, {6.0, 5.0, 4.2}};
    for (int e = 0; e < 2; e++) {
        sc_camera_desc cd;
        sc_camera_desc_init(&cd, 9, 7);
        cd.projection = SC_PERSPECTIVE;
        memcpy(cd.eye, eyes[e], sizeof cd.eye);
        cd.target[0] = 9, cd.target[1] = 9, cd.target[2] = 3.5;
        cd.flags |= SC_CAMERA_HAS_TARGET;
        cd.fovy_deg = 70;
        sc_camera *cam;
        CHECK_OK(sc_camera_create(ctx, &cd, vol, &cam));
        for (int p = 0; p < 9 * 7; p++) {
            double org[3], d[3], smin, tau, sa, sb;
            sc_camera_pixel_ray(cam, p % 9, p / 9, org, d, &smin);
            CHECK_OK(sc_ray_tau(vol, org, d, smin, &tau, NULL));
            CHECK(ref_clip(lo, hi, org, d, 0, &sa, &sb) && sa == 0);
            CHECK_CLOSE(tau, ref_integral(n, o, vd.coeffs, NULL, org, d, sa, sb), 1e-12, 1e-13);
        }
        sc_camera_destroy(cam);
    }
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

/* ---- errors --------------------------------------------------------- */

static void expect_error(sc_context *ctx, sc_status got, sc_status want, const char *needle)
{
    const char *msg;
    sc_status code = sc_context_error(ctx, &msg);
    CHECK(got == want);
    CHECK(code == want);
    if (!strstr(msg, needle)) {
        fprintf(stderr, "message '%s' lacks '%s'\n", msg, needle);
        test_failures++;
    }
}

void test_error_paths(void)
{
    sc_context *ctx = sc_context_create(NULL);
    double P[5 * 5 * 5] = {0};
    sc_volume_desc vd;
    sc_volume_desc_init(&vd);
    vd.dims[0] = vd.dims[1] = vd.dims[2] = 5;
    vd.coeffs = P;
    sc_volume *vol = NULL;
    vd.order[1] = 5;
    expect_error(ctx, sc_volume_create(ctx, &vd, &vol), SC_INVALID_ARGUMENT, "order along v is 5");
    CHECK(vol == NULL);
    vd.order[1] = 0;
    expect_error(ctx, sc_volume_create(ctx, &vd, &vol), SC_INVALID_ARGUMENT, "orders must be 1..4");
    vd.order[1] = 4;
    vd.dims[2] = 3;
    expect_error(ctx, sc_volume_create(ctx, &vd, &vol), SC_INVALID_ARGUMENT, "fewer than the order");
    vd.dims[2] = 5;
    P[(1 * 5 + 2) * 5 + 3] = NAN;
    expect_error(ctx, sc_volume_create(ctx, &vd, &vol), SC_INVALID_ARGUMENT, "(1, 2, 3) is NaN");
    P[(1 * 5 + 2) * 5 + 3] = INFINITY;
    expect_error(ctx, sc_volume_create(ctx, &vd, &vol), SC_INVALID_ARGUMENT, "infinite");
    P[(1 * 5 + 2) * 5 + 3] = 0;
    vd.placement[5] = 0; /* second row of A zero: singular */
    expect_error(ctx, sc_volume_create(ctx, &vd, &vol), SC_INVALID_ARGUMENT, "singular");
    vd.placement[5] = 1;
    vd.dims[0] = vd.dims[1] = vd.dims[2] = 2000000000;
    expect_error(ctx, sc_volume_create(ctx, &vd, &vol), SC_RANGE, "overflow");
    vd.dims[0] = vd.dims[1] = vd.dims[2] = 5;
    CHECK_OK(sc_volume_create(ctx, &vd, &vol));

    sc_camera_desc cd;
    sc_camera *cam = NULL;
    sc_camera_desc_init(&cd, 0, 10);
    expect_error(ctx, sc_camera_create(ctx, &cd, vol, &cam), SC_INVALID_ARGUMENT, "empty");
    sc_camera_desc_init(&cd, 10, 10);
    cd.dir[2] = 0;
    expect_error(ctx, sc_camera_create(ctx, &cd, vol, &cam), SC_INVALID_ARGUMENT, "zero or not finite");
    cd.dir[2] = 1;
    cd.up[2] = 2;
    cd.flags = SC_CAMERA_HAS_UP;
    expect_error(ctx, sc_camera_create(ctx, &cd, vol, &cam), SC_INVALID_ARGUMENT, "parallel");
    sc_camera_desc_init(&cd, 10, 10);
    cd.projection = SC_PERSPECTIVE;
    cd.eye[0] = cd.eye[1] = cd.eye[2] = 4.0; /* the centre of D = [3, 5]^3 */
    expect_error(ctx, sc_camera_create(ctx, &cd, vol, &cam), SC_INVALID_ARGUMENT, "coincide");
    cd.eye[0] = 100;
    cd.fovy_deg = 180;
    expect_error(ctx, sc_camera_create(ctx, &cd, vol, &cam), SC_INVALID_ARGUMENT, "field of view");
    cd.fovy_deg = 40;
    CHECK_OK(sc_camera_create(ctx, &cd, vol, &cam));
    sc_image *img = NULL;
    expect_error(ctx, sc_image_create(ctx, 0, 0, &img), SC_INVALID_ARGUMENT, "empty");
    CHECK_OK(sc_image_create(ctx, 11, 10, &img));
    expect_error(ctx, sc_render(vol, cam, NULL, img), SC_INVALID_ARGUMENT, "is 11x10 but the camera is 10x10");
    double o[3] = {0, 0, 0}, d0[3] = {0, 0, 0}, tau;
    expect_error(ctx, sc_ray_tau(vol, o, d0, 0, &tau, NULL), SC_INVALID_ARGUMENT, "zero or not finite");
    double d[3] = {1, 1, 1};
    sc_weight w[4];
    size_t count = 0;
    expect_error(ctx, sc_ray_weights(vol, o, d, -INFINITY, w, 4, &count), SC_RANGE, "do not fit");
    CHECK(count > 4);
    double x[3] = {-1, 0, 0}, q;
    expect_error(ctx, sc_volume_eval(vol, x, &q, NULL), SC_RANGE, "outside the domain");
    CHECK(sc_context_error(ctx, NULL) == SC_OK); /* cleared after reading */
    CHECK(strcmp(sc_status_string(SC_RANGE), "value or size out of range") == 0);
    CHECK(strcmp(sc_status_string((sc_status)999), "unknown status") == 0);
    sc_image_destroy(img);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_volume_destroy(NULL);
    sc_camera_destroy(NULL);
    sc_image_destroy(NULL);
    sc_context_destroy(ctx);
    sc_context_destroy(NULL);
}

/* ---- .npy ----------------------------------------------------------- */

void test_npy_round_trip(void)
{
    sc_context *ctx = sc_context_create(NULL);
    double v[2 * 3 * 4];
    for (int x = 0; x < 24; x++)
        v[x] = x * 1.25 - 3;
    int64_t dims[3] = {2, 3, 4}, got[3];
    const char *path = "test_npy_round_trip.npy";
    CHECK_OK(sc_npy_write(ctx, path, v, 3, dims));
    double *back = NULL;
    CHECK_OK(sc_npy_read(ctx, path, &back, got));
    CHECK(got[0] == 2 && got[1] == 3 && got[2] == 4);
    CHECK(back && memcmp(back, v, sizeof v) == 0);
    sc_free(ctx, back);
    remove(path);
    /* Big-endian float32, format 2.0, by hand. */
    unsigned char buf[128 + 8];
    const char *hdr = "{'descr': '>f4', 'fortran_order': False, 'shape': (1, 1, 2), }";
    size_t hl = 128 - 12;
    memset(buf, ' ', sizeof buf);
    memcpy(buf, "\x93NUMPY\x02\x00", 8);
    buf[8] = (unsigned char)hl, buf[9] = buf[10] = buf[11] = 0;
    memcpy(buf + 12, hdr, strlen(hdr));
    buf[127] = '\n';
    const unsigned char be[8] = {0x3f, 0xc0, 0, 0, 0xc0, 0x20, 0, 0}; /* 1.5, -2.5 */
    memcpy(buf + 128, be, 8);
    CHECK_OK(sc_npy_parse(ctx, "be.npy", buf, sizeof buf, &back, got));
    CHECK(back && back[0] == 1.5 && back[1] == -2.5);
    sc_free(ctx, back);
    sc_context_destroy(ctx);
}

static void npy_bad(sc_context *ctx, const char *header, size_t data_bytes, const char *needle)
{
    unsigned char buf[512];
    size_t hl = strlen(header);
    memcpy(buf, "\x93NUMPY\x01\x00", 8);
    buf[8] = (unsigned char)hl, buf[9] = 0;
    memcpy(buf + 10, header, hl);
    memset(buf + 10 + hl, 0, data_bytes);
    double *d = NULL;
    int64_t dims[3];
    sc_status st = sc_npy_parse(ctx, "bad.npy", buf, 10 + hl + data_bytes, &d, dims);
    expect_error(ctx, st, st == SC_RANGE ? SC_RANGE : SC_FORMAT, needle);
    CHECK(st != SC_OK && d == NULL);
}

void test_npy_errors(void)
{
    sc_context *ctx = sc_context_create(NULL);
    npy_bad(ctx, "{'descr': '<f8', 'fortran_order': False, 'shape': (12, 3), }", 288, "bad.npy: shape (12, 3) is not 3-D");
    npy_bad(ctx, "{'descr': '<c8', 'fortran_order': False, 'shape': (1, 1, 1), }", 8, "not a number type");
    npy_bad(ctx, "{'descr': '|b1', 'fortran_order': False, 'shape': (1, 1, 1), }", 1, "not a number type");
    npy_bad(ctx, "{'descr': '<f8', 'fortran_order': Maybe, 'shape': (1, 1, 1), }", 8, "fortran_order");
    npy_bad(ctx, "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2, 2), }", 8, "truncated");
    npy_bad(ctx, "{'descr': '<f8', 'fortran_order': False, 'shape': (1, 1, 1), }", 16, "trailing");
    npy_bad(ctx, "{'descr': '<f8', 'fortran_order': False, 'shape': (1, 0, 1), }", 0, "empty dimension");
    npy_bad(ctx, "{'fortran_order': False, 'shape': (1, 1, 1), }", 8, "'descr'");
    npy_bad(ctx, "{'descr': '<f8', 'fortran_order': False, 'shape': (1, 1, 1 }", 8, "shape");
    const unsigned char junk[16] = "not a npy file!";
    double *d;
    int64_t dims[3];
    expect_error(ctx, sc_npy_parse(ctx, "junk.npy", junk, 16, &d, dims), SC_FORMAT, "junk.npy: not a .npy file");
    unsigned char v4[16] = {0x93, 'N', 'U', 'M', 'P', 'Y', 4, 0};
    expect_error(ctx, sc_npy_parse(ctx, "v4.npy", v4, 16, &d, dims), SC_FORMAT, "version 4.0");
    expect_error(ctx, sc_npy_read(ctx, "/nonexistent/x.npy", &d, dims), SC_IO, "/nonexistent/x.npy: cannot open");
    int64_t one[1] = {3};
    double v[3] = {1, 2, 3};
    expect_error(ctx, sc_npy_write(ctx, "/nonexistent/dir/x.npy", v, 1, one), SC_IO, "x.npy");
    sc_context_destroy(ctx);
}

/* ---- allocator ------------------------------------------------------ */

typedef struct {
    long allocs, frees;
} counter;
static void *count_alloc(void *u, size_t n)
{
    ((counter *)u)->allocs++;
    return malloc(n);
}
static void count_free(void *u, void *p)
{
    if (p)
        ((counter *)u)->frees++;
    free(p);
}

void test_custom_allocator(void)
{
    counter c = {0, 0};
    sc_allocator a = {count_alloc, count_free, &c};
    sc_context *ctx = sc_context_create(&a);
    sc_volume *vol = test_volume(ctx, 8, 8, 8, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 61);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 16, 16);
    sc_camera *cam;
    sc_image *img;
    CHECK_OK(sc_camera_create(ctx, &cd, vol, &cam));
    CHECK_OK(sc_image_create(ctx, 16, 16, &img));
    render_with(vol, cam, 2, img);
    sc_image_destroy(img);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
    CHECK(c.allocs > 5 && c.allocs == c.frees);
}

/* The cut points of the colour integrator: sign changes and level
 * crossings of monomial polynomials on (0, 1) against their closed-form
 * roots, steep and flat ones (a ninth power, a near-double root) among
 * them, to 1e-13. */
void test_poly_roots_pinned(void)
{
    /* (t - a)(t - b)(t - c) (1 + t^2) as monomial coefficients */
    const double r[3] = {0.13, 0.5, 0.871};
    double Q[SC_MAX_DEGREE + 1] = {1}, t[16];
    int deg = 0;
    const double f[5][2] = {{-r[0], 1}, {-r[1], 1}, {-r[2], 1}, {1, 0}, {0, 0}};
    for (int k = 0; k < 3; k++) { /* multiply by (t - r_k) */
        for (int j = deg + 1; j >= 0; j--)
            Q[j] = (j <= deg ? Q[j] * f[k][0] : 0) + (j > 0 ? Q[j - 1] * f[k][1] : 0);
        deg++;
    }
    for (int j = deg + 2; j >= 0; j--) /* times 1 + t^2 */
        Q[j] = (j <= deg ? Q[j] : 0) + (j >= 2 ? Q[j - 2] : 0);
    deg += 2;
    int n = sc__poly_sign_changes(Q, deg, t, 16);
    CHECK(n == 3);
    for (int k = 0; k < n && k < 3; k++)
        CHECK(fabs(t[k] - r[k]) < 1e-13);
    /* t^9 crosses each level L at L^(1/9); (t - 0.37)^9 + 0 at 0.37 */
    double P9[SC_MAX_DEGREE + 1] = {0}, B[SC_MAX_DEGREE + 1];
    P9[9] = 1;
    sc__poly_bernstein(P9, 9, B);
    const double levels[3] = {1e-6, 0.2, 0.999};
    for (int k = 0; k < 3; k++) {
        CHECK(sc__poly_level_crossings(P9, B, 9, levels[k], t, 16) == 1);
        CHECK(fabs(t[0] - pow(levels[k], 1.0 / 9)) < 1e-13);
    }
    double S9[SC_MAX_DEGREE + 1];
    for (int j = 0; j <= 9; j++) /* (t - 0.37)^9 by the binomial theorem */
        S9[j] = pow(-0.37, 9 - j) * (j == 0 || j == 9 ? 1 : j == 1 || j == 8 ? 9
                                      : j == 2 || j == 7 ? 36 : j == 3 || j == 6 ? 84 : 126);
    n = sc__poly_sign_changes(S9, 9, t, 16);
    CHECK(n == 1 && fabs(t[0] - 0.37) < 2e-2); /* flat to 1e-17 within 1.3e-2 of it */
    /* a near-double root: (t - 0.4)(t - 0.4 - 1e-6): two changes, in
     * order, each where the rounded coefficients put it (the quadratic
     * formula in long double) to the band where |q| is within its rounding
     * and the sign says no more (4 eps sum |Q_k| t^k / |q'|: 3e-10 here) */
    double D[3] = {0.4 * (0.4 + 1e-6), -(0.8 + 1e-6), 1};
    long double disc = sqrtl((long double)D[1] * D[1] - 4.0L * D[0] * D[2]);
    long double x0 = (-(long double)D[1] - disc) / 2, x1 = (-(long double)D[1] + disc) / 2;
    n = sc__poly_sign_changes(D, 2, t, 16);
    CHECK(n == 2 && t[0] < t[1]);
    CHECK(fabsl(t[0] - x0) < 1e-9L && fabsl(t[1] - x1) < 1e-9L);
}
