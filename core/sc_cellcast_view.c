/* sc_cellcast_view.c -- what the tiles of a cell-major render share, and
 * a pixel's segment list for the tests (see sc_cellcast.h). */
#include "sc_cellcast.h"

#include "sc_basis.h"
#include "sc_traverse.h"

#include <math.h>
#include <string.h>

/* Basis r of order o about the cell centre: b_r(1/2 + x) = sum_i m[r][i] x^i
 * (the binomial expansion of SC_PIECE's polynomial in t = 1/2 + x). */
static void sc__power_conv(int o, double m[4][4])
{
    memset(m, 0, 16 * sizeof(double));
    static const double binom[4][4] = {{1, 0, 0, 0}, {1, 1, 0, 0}, {1, 2, 1, 0}, {1, 3, 3, 1}};
    for (int r = 0; r < o; r++) {
        const double *c = SC_PIECE[o - 1][r];
        for (int k = 0; k < 4; k++) /* c_k (1/2 + x)^k */
            for (int i = 0; i <= k; i++)
                m[r][i] += c[k] * binom[k][i] * pow(0.5, k - i);
    }
}

void sc__pixel_p0(const sc_volume *vol, const sc_camera *cam, int col, int row, double p0[3])
{
    double o[3], d[3], smin, rel[3];
    sc_camera_pixel_ray(cam, col, row, o, d, &smin);
    for (int a = 0; a < 3; a++)
        rel[a] = o[a] - vol->b[a];
    sc__mat3_vec(vol->Ainv, rel, p0);
}

int sc__cellcast_view_make(const sc_volume *vol, const sc_camera *cam, const float *absmax,
                           sc__cellcast_view *v)
{
    if (cam->info.projection != SC_ORTHOGRAPHIC)
        return 0;
    memset(v, 0, sizeof *v);
    v->vol = vol;
    v->cam = cam;
    v->absmax = absmax;
    for (int a = 0; a < 3; a++)
        sc__power_conv(vol->o[a], v->conv[a]);
    /* The rays' direction and the pixel steps, in parametric space. */
    double o[3], d[3], smin, dp[3], p10[3], p01[3];
    sc_camera_pixel_ray(cam, 0, 0, o, d, &smin);
    double len = sqrt(sc__dot3(d, d));
    for (int a = 0; a < 3; a++)
        d[a] /= len;
    sc__mat3_vec(vol->Ainv, d, dp);
    sc__pixel_p0(vol, cam, 0, 0, v->P00);
    sc__pixel_p0(vol, cam, 1, 0, p10);
    sc__pixel_p0(vol, cam, 0, 1, p01);
    double E[3][3]; /* columns: one column step, one row step, dp */
    for (int a = 0; a < 3; a++) {
        E[a][0] = p10[a] - v->P00[a];
        E[a][1] = p01[a] - v->P00[a];
        E[a][2] = dp[a];
    }
    double det = E[0][0] * (E[1][1] * E[2][2] - E[1][2] * E[2][1]) -
                 E[0][1] * (E[1][0] * E[2][2] - E[1][2] * E[2][0]) +
                 E[0][2] * (E[1][0] * E[2][1] - E[1][1] * E[2][0]);
    if (!(fabs(det) > 0) || !isfinite(det))
        return 0;
    /* rows 0 and 1 of E^-1 (the cofactors over det) */
    v->pix[0][0] = (E[1][1] * E[2][2] - E[1][2] * E[2][1]) / det;
    v->pix[0][1] = (E[0][2] * E[2][1] - E[0][1] * E[2][2]) / det;
    v->pix[0][2] = (E[0][1] * E[1][2] - E[0][2] * E[1][1]) / det;
    v->pix[1][0] = (E[1][2] * E[2][0] - E[1][0] * E[2][2]) / det;
    v->pix[1][1] = (E[0][0] * E[2][2] - E[0][2] * E[2][0]) / det;
    v->pix[1][2] = (E[0][2] * E[1][0] - E[0][0] * E[1][2]) / det;
    /* A unit cell's shadow along the rays, in pixels: the three face
     * pairs' projected areas. */
    v->rays_per_cell = 0;
    for (int i = 0; i < 3; i++) {
        int j = (i + 1) % 3;
        v->rays_per_cell += fabs(v->pix[0][i] * v->pix[1][j] - v->pix[0][j] * v->pix[1][i]);
    }
    /* The sweep: the axis the rays advance fastest along outermost. */
    int major = 0;
    for (int a = 1; a < 3; a++)
        if (fabs(dp[a]) > fabs(dp[major]))
            major = a;
    v->axis[0] = major;
    v->axis[1] = (major + 1) % 3;
    v->axis[2] = (major + 2) % 3;
    return 1;
}

size_t sc__cellcast_segments(const sc__cellcast_view *v, int col, int row, double *s0,
                             double *s1, int (*cell)[3], size_t cap)
{
    const sc_volume *vol = v->vol;
    double o[3], d[3], smin;
    sc_camera_pixel_ray(v->cam, col, row, o, d, &smin);
    sc__ray r;
    if (sc__ray_setup(vol, o, d, smin, &r) != 1)
        return 0;
    size_t n = 0;
    int c[3], lo[3], hi[3], step[3];
    for (int k = 0; k < 3; k++) {
        int a = v->axis[k];
        step[k] = r.dp[a] < 0 ? -1 : 1;
        lo[k] = step[k] > 0 ? vol->cell_lo[a] : vol->cell_hi[a];
        hi[k] = step[k] > 0 ? vol->cell_hi[a] + 1 : vol->cell_lo[a] - 1;
    }
    for (int i = lo[0]; i != hi[0]; i += step[0])
        for (int j = lo[1]; j != hi[1]; j += step[1])
            for (int k = lo[2]; k != hi[2]; k += step[2]) {
                c[v->axis[0]] = i;
                c[v->axis[1]] = j;
                c[v->axis[2]] = k;
                double a0, a1;
                if (!sc__cell_segment(vol, r.p0, r.dp, r.inv_dp, r.sa, r.sb, c, &a0, &a1))
                    continue;
                if (n < cap) {
                    s0[n] = a0;
                    s1[n] = a1;
                    memcpy(cell[n], c, sizeof c);
                }
                n++;
            }
    return n;
}
