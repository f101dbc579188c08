/* demo_scene.c -- procedural scenes from signed distances: value
 * 100 * smoothstep of the distance over a band of a few cells, so that
 * the iso level 50 sits on the surface. */
#include "demo_scene.h"

#include <math.h>

static double sd_box(double x, double y, double z, const double lo[3], const double hi[3])
{
    double c[3] = {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
    double q[3] = {fabs(x - c[0]) - 0.5 * (hi[0] - lo[0]), fabs(y - c[1]) - 0.5 * (hi[1] - lo[1]),
                   fabs(z - c[2]) - 0.5 * (hi[2] - lo[2])};
    double out = 0, in = q[0];
    for (int a = 0; a < 3; a++) {
        double m = q[a] > 0 ? q[a] : 0;
        out += m * m;
        if (q[a] > in)
            in = q[a];
    }
    return sqrt(out) + (in < 0 ? in : 0);
}

static double sd_cyl_y(double x, double y, double z, double cx, double cz, double r, double y0,
                       double y1)
{
    double dr = sqrt((x - cx) * (x - cx) + (z - cz) * (z - cz)) - r;
    double dy = fabs(y - 0.5 * (y0 + y1)) - 0.5 * (y1 - y0);
    double ox = dr > 0 ? dr : 0, oy = dy > 0 ? dy : 0;
    double in = dr > dy ? dr : dy;
    return sqrt(ox * ox + oy * oy) + (in < 0 ? in : 0);
}

/* 100 at distance <= -band, 0 at >= band, 50 on the surface. */
static double density(double d, double band)
{
    double t = 0.5 - 0.5 * d / band;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return 100.0 * t * t * (3 - 2 * t);
}

void demo_chair(int n, double *P)
{
    double s = n / 100.0; /* the design below is on a 100^3 mesh */
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            for (int k = 0; k < n; k++) {
                double x = i / s, y = j / s, z = k / s;
                const double seat_lo[3] = {22, 40, 24}, seat_hi[3] = {78, 47, 78};
                const double back_lo[3] = {22, 47, 22}, back_hi[3] = {78, 88, 29};
                double d = sd_box(x, y, z, seat_lo, seat_hi);
                /* The backrest has three slats. */
                for (int sl = 0; sl < 3; sl++) {
                    double lo[3] = {22, 55 + sl * 11, 22}, hi[3] = {78, 61 + sl * 11, 29};
                    double e = sd_box(x, y, z, lo, hi);
                    d = e < d ? e : d;
                }
                for (int post = 0; post < 2; post++) {
                    double lo[3] = {post ? 70 : 22, back_lo[1], back_lo[2]};
                    double hi[3] = {post ? 78 : 30, back_hi[1], back_hi[2]};
                    double e = sd_box(x, y, z, lo, hi);
                    d = e < d ? e : d;
                }
                const double legs[4][2] = {{27, 29}, {73, 29}, {27, 73}, {73, 73}};
                for (int l = 0; l < 4; l++) {
                    double e = sd_cyl_y(x, y, z, legs[l][0], legs[l][1], 3.5, 8, 42);
                    d = e < d ? e : d;
                }
                P[((long)i * n + j) * n + k] = density(d * s, 1.5);
            }
}

void demo_blobs(int nu, int nv, int nw, double *P)
{
    const double c[5][4] = {{0.5, 0.5, 0.5, 0.32}, {0.3, 0.35, 0.6, 0.18}, {0.7, 0.6, 0.35, 0.2},
                            {0.45, 0.75, 0.7, 0.15}, {0.62, 0.28, 0.3, 0.14}};
    double m = nu < nv ? (nu < nw ? nu : nw) : (nv < nw ? nv : nw);
    for (int i = 0; i < nu; i++)
        for (int j = 0; j < nv; j++)
            for (int k = 0; k < nw; k++) {
                double x = (i + 0.5) / nu, y = (j + 0.5) / nv, z = (k + 0.5) / nw;
                double d = 1e9;
                for (int b = 0; b < 5; b++) {
                    double dx = x - c[b][0], dy = y - c[b][1], dz = z - c[b][2];
                    double e = sqrt(dx * dx + dy * dy + dz * dz) - c[b][3];
                    d = e < d ? e : d;
                }
                P[((long)i * nv + j) * nw + k] = density(d * m, 2.0);
            }
}
