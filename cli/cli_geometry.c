/* cli_geometry.c -- see cli_geometry.h. */
#include "cli_geometry.h"

#include <math.h>
#include <stdio.h>

/* A voxel axis further than this from its world axis is oblique. */
#define CLI_OBLIQUE_DEG 0.01

static double col_len(const double m[12], int c)
{
    return sqrt(m[c] * m[c] + m[4 + c] * m[4 + c] + m[8 + c] * m[8 + c]);
}

/* out[c] = the world axis of voxel axis c (greedy on the largest |cos|). */
static void assign(const double m[12], int out[3], int sign[3])
{
    int used_r[3] = {0, 0, 0}, used_c[3] = {0, 0, 0};
    for (int step = 0; step < 3; step++) {
        double best = -1;
        int br = 0, bc = 0;
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++) {
                double l = col_len(m, c);
                double v = l > 0 ? fabs(m[4 * r + c]) / l : 0;
                if (!used_r[r] && !used_c[c] && v > best) {
                    best = v;
                    br = r;
                    bc = c;
                }
            }
        used_r[br] = used_c[bc] = 1;
        out[bc] = br;
        sign[bc] = m[4 * br + bc] < 0 ? -1 : 1;
    }
}

void cli_axcodes(const double m[12], char codes[4])
{
    static const char pos[3] = {'R', 'A', 'S'}, neg[3] = {'L', 'P', 'I'};
    int ax[3], sg[3];
    assign(m, ax, sg);
    for (int c = 0; c < 3; c++)
        codes[c] = sg[c] > 0 ? pos[ax[c]] : neg[ax[c]];
    codes[3] = '\0';
}

double cli_obliquity_deg(const double m[12])
{
    int ax[3], sg[3];
    assign(m, ax, sg);
    double worst = 0;
    for (int c = 0; c < 3; c++) {
        double l = col_len(m, c), cs = l > 0 ? fabs(m[4 * ax[c] + c]) / l : 1;
        double deg = acos(cs > 1 ? 1 : cs) * 180 / 3.14159265358979323846;
        worst = deg > worst ? deg : worst;
    }
    return worst;
}

void cli_print_geometry(const char *ind, const int64_t n[3], const double m[12])
{
    printf("%ssamples      %lld x %lld x %lld\n", ind, (long long)n[0], (long long)n[1],
           (long long)n[2]);
    printf("%sspacing      %.6g, %.6g, %.6g (world units a voxel step)\n", ind, col_len(m, 0),
           col_len(m, 1), col_len(m, 2));
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int corner = 0; corner < 8; corner++) {
        double v[3] = {corner & 1 ? (double)(n[0] - 1) : 0, corner & 2 ? (double)(n[1] - 1) : 0,
                       corner & 4 ? (double)(n[2] - 1) : 0};
        for (int r = 0; r < 3; r++) {
            double x = m[4 * r] * v[0] + m[4 * r + 1] * v[1] + m[4 * r + 2] * v[2] + m[4 * r + 3];
            lo[r] = x < lo[r] ? x : lo[r];
            hi[r] = x > hi[r] ? x : hi[r];
        }
    }
    printf("%sworld box    x %.6g..%.6g, y %.6g..%.6g, z %.6g..%.6g (sample centres)\n", ind,
           lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]);
    char codes[4];
    cli_axcodes(m, codes);
    double ob = cli_obliquity_deg(m);
    printf("%sorientation  %s (voxel axes i, j, k point to world %c, %c, %c)%s\n", ind, codes,
           codes[0], codes[1], codes[2], "");
    if (ob > CLI_OBLIQUE_DEG)
        printf("%soblique      yes: the axes are up to %.3g degrees off the world axes\n", ind,
               ob);
    else
        printf("%soblique      no\n", ind);
}
