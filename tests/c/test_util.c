/* test_util.c -- see test_util.h. */
#include "test_util.h"

#include <dirent.h>
#include <math.h>
#include <string.h>

int test_failures;

double test_rand(unsigned long long *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return (double)(*s >> 11) / 9007199254740992.0;
}

double test_worst(double m, double v)
{
    if (isnan(v) || isnan(m))
        return INFINITY;
    return v > m ? v : m;
}

double test_max_abs_diff(const double *a, const double *b, size_t n)
{
    double m = 0;
    for (size_t x = 0; x < n; x++)
        m = test_worst(m, a[x] == b[x] ? 0 : fabs(a[x] - b[x]));
    return m;
}

double test_rel_diff(const double *a, const double *b, size_t n)
{
    double s = 0;
    for (size_t x = 0; x < n; x++)
        s = test_worst(s, isinf(b[x]) ? 0 : fabs(b[x]));
    double m = test_max_abs_diff(a, b, n);
    return s > 0 ? m / s : m;
}

double ref_basis(int i, int o, double x)
{
    if (o == 1)
        return (x >= i && x < i + 1) ? 1.0 : 0.0;
    return (x - i) / (o - 1) * ref_basis(i, o - 1, x) +
           (i + o - x) / (o - 1) * ref_basis(i + 1, o - 1, x);
}

static const double GL16_X[8] = {
    0.0950125098376374401853193, 0.2816035507792589132304605, 0.4580167776572273863424194,
    0.6178762444026437484466718, 0.7554044083550030338951012, 0.8656312023878317438804679,
    0.9445750230732325760779884, 0.9894009349916499325961542};
static const double GL16_W[8] = {
    0.1894506104550684962853967, 0.1826034150449235888667637, 0.1691565193950025381893121,
    0.1495959888165767320815017, 0.1246289712555338720524763, 0.0951585116824927848099251,
    0.0622535239386478928628438, 0.0271524594117540948517806};

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double ref_q(const int n[3], const int o[3], const double *P, const int *c, const double p[3])
{
    if (c)
        return ref_basis(c[0], o[0], p[0]) * ref_basis(c[1], o[1], p[1]) *
               ref_basis(c[2], o[2], p[2]);
    double bu[64], bv[64], bw[64];
    int i0 = (int)floor(p[0]) - o[0] + 1, j0 = (int)floor(p[1]) - o[1] + 1,
        k0 = (int)floor(p[2]) - o[2] + 1;
    for (int a = 0; a < o[0]; a++)
        bu[a] = ref_basis(i0 + a, o[0], p[0]);
    for (int a = 0; a < o[1]; a++)
        bv[a] = ref_basis(j0 + a, o[1], p[1]);
    for (int a = 0; a < o[2]; a++)
        bw[a] = ref_basis(k0 + a, o[2], p[2]);
    double q = 0;
    for (int a = 0; a < o[0]; a++)
        for (int b = 0; b < o[1]; b++)
            for (int d = 0; d < o[2]; d++) {
                int i = i0 + a, j = j0 + b, k = k0 + d;
                if (i < 0 || j < 0 || k < 0 || i >= n[0] || j >= n[1] || k >= n[2])
                    continue;
                q += P[((size_t)i * n[1] + j) * n[2] + k] * bu[a] * bv[b] * bw[d];
            }
    return q;
}

double ref_integral(const int n[3], const int o[3], const double *P, const int *c,
                    const double p0[3], const double dp[3], double sa, double sb)
{
    /* Breakpoints: every integer crossing of every axis in (sa, sb). */
    size_t cap = 64, nb = 0;
    double *bp = malloc(cap * sizeof *bp);
    bp[nb++] = sa;
    bp[nb++] = sb;
    for (int a = 0; a < 3; a++) {
        if (dp[a] == 0)
            continue;
        double u0 = p0[a] + sa * dp[a], u1 = p0[a] + sb * dp[a];
        double lo = u0 < u1 ? u0 : u1, hi = u0 < u1 ? u1 : u0;
        for (double m = ceil(lo); m <= hi; m++) {
            double s = (m - p0[a]) / dp[a];
            if (s > sa && s < sb) {
                if (nb == cap)
                    bp = realloc(bp, (cap *= 2) * sizeof *bp);
                bp[nb++] = s;
            }
        }
    }
    qsort(bp, nb, sizeof *bp, cmp_d);
    double total = 0;
    for (size_t x = 0; x + 1 < nb; x++) {
        double a = bp[x], b = bp[x + 1];
        if (!(b > a))
            continue;
        double m = 0.5 * (a + b), h = 0.5 * (b - a), s = 0;
        for (int g = 0; g < 8; g++)
            for (int sign = -1; sign <= 1; sign += 2) {
                double t = m + sign * h * GL16_X[g], p[3];
                for (int k = 0; k < 3; k++)
                    p[k] = p0[k] + t * dp[k];
                s += GL16_W[g] * ref_q(n, o, P, c, p);
            }
        total += h * s;
    }
    free(bp);
    return total;
}

int ref_clip(const double lo[3], const double hi[3], const double p0[3], const double dp[3],
             double smin, double *sa, double *sb)
{
    double a = smin, b = INFINITY;
    for (int k = 0; k < 3; k++) {
        if (dp[k] == 0) {
            if (p0[k] < lo[k] || p0[k] > hi[k])
                return 0;
            continue;
        }
        double t1 = (lo[k] - p0[k]) / dp[k], t2 = (hi[k] - p0[k]) / dp[k];
        if (t1 > t2) {
            double t = t1;
            t1 = t2;
            t2 = t;
        }
        a = t1 > a ? t1 : a;
        b = t2 < b ? t2 : b;
    }
    *sa = a;
    *sb = b;
    return b > a;
}

sc_volume *test_volume(sc_context *ctx, int n0, int n1, int n2, int o0, int o1, int o2,
                       sc_domain dom, double lo, double hi, unsigned long long seed)
{
    size_t total = (size_t)n0 * n1 * n2;
    double *P = malloc(total * sizeof *P);
    for (size_t x = 0; x < total; x++)
        P[x] = lo + (hi - lo) * test_rand(&seed);
    sc_volume_desc vd;
    sc_volume_desc_init(&vd);
    vd.dims[0] = n0;
    vd.dims[1] = n1;
    vd.dims[2] = n2;
    vd.order[0] = o0;
    vd.order[1] = o1;
    vd.order[2] = o2;
    vd.domain = dom;
    vd.coeffs = P;
    sc_volume *vol = NULL;
    if (sc_volume_create(ctx, &vd, &vol) != SC_OK) {
        const char *m;
        sc_context_error(ctx, &m);
        fprintf(stderr, "test_volume: %s\n", m);
    }
    free(P);
    return vol;
}

unsigned char *test_slurp(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *b = malloc((size_t)len + 1);
    *n = b ? fread(b, 1, (size_t)len, f) : 0;
    fclose(f);
    return b;
}

void test_spit(const char *path, const unsigned char *b, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return;
    fwrite(b, 1, n, f);
    fclose(f);
}

int test_dir_entries(const char *dir)
{
    DIR *d = opendir(dir);
    int n = 0;
    for (struct dirent *e; d && (e = readdir(d));)
        n += e->d_name[0] != '.';
    if (d)
        closedir(d);
    return n;
}

int test_dir_prefix_count(const char *dir, const char *prefix)
{
    DIR *d = opendir(dir);
    int n = 0;
    for (struct dirent *e; d && (e = readdir(d));)
        n += strncmp(e->d_name, prefix, strlen(prefix)) == 0;
    if (d)
        closedir(d);
    return n;
}

sc_camera *test_oblique_camera(sc_context *ctx, const sc_volume *vol, int32_t w, int32_t h)
{
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, w, h);
    cd.dir[0] = 1, cd.dir[1] = 2, cd.dir[2] = 3;
    sc_camera *cam = NULL;
    CHECK_OK(sc_camera_create(ctx, &cd, vol, &cam));
    return cam;
}

#include "splinecast_store.h"

int sc_test_default_nodes(const sc_table_info *ti)
{
    double across = ti->footprint[0] < ti->footprint[1] ? ti->footprint[0] : ti->footprint[1];
    double want = ceil(960 / across);
    return ti->nodes == (want < 1 ? 1 : want > 256 ? 256 : (int)want);
}

sc_camera *test_camera(sc_context *ctx, const sc_volume *vol, int w, int h, const char *axis,
                       const double dir[3])
{
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, w, h);
    if (axis)
        CHECK_OK(sc_camera_desc_axis(&cd, axis));
    else
        memcpy(cd.dir, dir, sizeof cd.dir);
    sc_camera *cam = NULL;
    CHECK_OK(sc_camera_create(ctx, &cd, vol, &cam));
    return cam;
}
