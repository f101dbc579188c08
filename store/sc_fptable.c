/* sc_fptable.c -- one footprint for every interior coefficient of an
 * orthographic view.
 *
 * All rays of an orthographic view are parallel, and a uniform basis
 * function is one function shifted to each coefficient: B_c(p) = B(p - c).
 * So the weight of coefficient c on pixel (col, row), the integral of B_c
 * along the pixel's ray, is F(col + 0.5 - x_c, row + 0.5 - y_c) where
 * (x_c, y_c) is where the centre of c's support projects and F(dx, dy) is
 * the line integral of B along the ray through (dx, dy) pixels from the
 * centre of its support -- for every coefficient whose support lies inside
 * D (the ray is never clipped there).  This holds for any affine
 * placement: the argument runs in parametric space.  F is a box spline:
 * smooth for an oblique direction, and for rays along one parametric axis
 * the product of the two other 1-D bases, in closed form.
 *
 * The grid kind samples F exactly at s nodes a pixel and interpolates
 * between them (tensor Lagrange, 2 or 4 points a side).  Within one
 * coefficient's footprint the fractional node position is the same for
 * every pixel (pixels are a whole number of nodes apart), so the taps'
 * weights are computed once a coefficient and each tap reads one row of
 * one phase plane: 16 multiply-adds a pixel for cubic interpolation. */
#include "sc_fptable.h"

#include "sc_basis.h"
#include "sc_cpu.h"
#include "sc_parallel.h"

#include <math.h>
#include <string.h>

double *sc__fptable_planes_alloc(sc_context *ctx, size_t count)
{
    double *p = sc__alloc(ctx, (count + SC__FPT_ROW_SLACK) * sizeof *p);
    if (p)
        for (size_t k = 0; k < SC__FPT_ROW_SLACK; k++)
            p[count + k] = 0;
    return p;
}

int sc__fptable_applies(const sc_camera *cam)
{
    return cam && cam->info.projection == SC_ORTHOGRAPHIC;
}

static int32_t sc__floordiv(int64_t a, int64_t b)
{
    int64_t q = a / b;
    return (int32_t)(q * b > a ? q - 1 : q);
}

/* The exact integral of B (support [0, o) per axis) along p + s dp,
 * piece by piece between knot-plane crossings, each piece a polynomial
 * integrated exactly by G-point Gauss-Legendre. */
static double sc__line_basis(const int o[3], int G, const double p[3], const double dp[3])
{
    double s0 = -INFINITY, s1 = INFINITY, br[3 * SC_MAX_ORDER + 2];
    int nb = 0;
    for (int a = 0; a < 3; a++) {
        if (dp[a] == 0) {
            if (!(p[a] >= 0 && p[a] < o[a]))
                return 0;
            continue;
        }
        double ta = -p[a] / dp[a], tb = (o[a] - p[a]) / dp[a];
        if (ta > tb) {
            double x = ta;
            ta = tb;
            tb = x;
        }
        s0 = ta > s0 ? ta : s0;
        s1 = tb < s1 ? tb : s1;
        for (int m = 1; m < o[a]; m++)
            br[nb++] = (m - p[a]) / dp[a];
    }
    if (!(s0 < s1))
        return 0;
    /* the crossings inside (s0, s1), sorted, between s0 and s1 */
    double cut[3 * SC_MAX_ORDER + 2];
    int nc = 0;
    cut[nc++] = s0;
    for (int k = 0; k < nb; k++)
        if (br[k] > s0 && br[k] < s1) {
            int at = nc;
            while (at > 1 && cut[at - 1] > br[k]) {
                cut[at] = cut[at - 1];
                at--;
            }
            cut[at] = br[k];
            nc++;
        }
    cut[nc++] = s1;
    const double *X = SC_GAUSS_X[G], *Wg = SC_GAUSS_W[G];
    double sum = 0;
    for (int k = 0; k + 1 < nc; k++) {
        double mid = 0.5 * (cut[k] + cut[k + 1]), half = 0.5 * (cut[k + 1] - cut[k]);
        if (!(half > 0))
            continue;
        double part = 0;
        for (int g = 0; g < G; g++) {
            double s = mid + half * X[g], f = Wg[g];
            for (int a = 0; a < 3; a++)
                f *= sc__cardinal(o[a], p[a] + s * dp[a]);
            part += f;
        }
        sum += half * part;
    }
    return sum;
}

double sc__fptable_exact(const sc__fptable *t, double dx, double dy)
{
    double p[3];
    for (int a = 0; a < 3; a++)
        p[a] = 0.5 * t->o[a] + dx * t->ex[a] + dy * t->ey[a];
    if (t->kind == SC__FPT_AXIS) {
        double f = t->inv_len;
        for (int a = 0; a < 3; a++)
            if (a != t->axis)
                f *= sc__cardinal(t->o[a], p[a]);
        return f;
    }
    return sc__line_basis(t->o, t->gauss_n, p, t->dp);
}

/* Lagrange weights at t in [0, 1) for nodes -taps/2 + 1 .. taps/2. */
static void sc__lagrange(int taps, double t, double L[SC__FPT_TAPS_MAX])
{
    if (taps == 2) {
        L[0] = 1 - t;
        L[1] = t;
        return;
    }
    L[0] = -t * (t - 1) * (t - 2) / 6;
    L[1] = (t + 1) * (t - 1) * (t - 2) / 2;
    L[2] = -(t + 1) * t * (t - 2) / 2;
    L[3] = (t + 1) * t * (t - 1) / 6;
}

/* Node (n, m) is kept by the table (inside its planes). */
static int sc__node_kept(const sc__fptable *t, int64_t n, int64_t m)
{
    int32_t X = sc__floordiv(n, t->s), Y = sc__floordiv(m, t->s);
    return X >= t->X0 && X < t->X0 + t->NX && Y >= t->Y0 && Y < t->Y0 + t->NY;
}

static double *sc__node_at(const sc__fptable *t, int64_t n, int64_t m)
{
    int32_t X = sc__floordiv(n, t->s), Y = sc__floordiv(m, t->s);
    int32_t px = (int32_t)(n - (int64_t)X * t->s), py = (int32_t)(m - (int64_t)Y * t->s);
    return t->planes + ((size_t)py * t->s + px) * (size_t)t->NX * t->NY +
           (size_t)(Y - t->Y0) * t->NX + (size_t)(X - t->X0);
}

static double sc__node(const sc__fptable *t, int64_t n, int64_t m)
{
    return sc__node_kept(t, n, m) ? *sc__node_at(t, n, m) : 0;
}

double sc__fptable_eval(const sc__fptable *t, double dx, double dy)
{
    if (t->kind == SC__FPT_AXIS)
        return sc__fptable_exact(t, dx, dy);
    double u = dx * t->s, v = dy * t->s;
    double fu = floor(u), fv = floor(v), lx[SC__FPT_TAPS_MAX], ly[SC__FPT_TAPS_MAX];
    sc__lagrange(t->taps, u - fu, lx);
    sc__lagrange(t->taps, v - fv, ly);
    int64_t n0 = (int64_t)fu - (t->taps / 2 - 1), m0 = (int64_t)fv - (t->taps / 2 - 1);
    double sum = 0;
    for (int b = 0; b < t->taps; b++)
        for (int a = 0; a < t->taps; a++)
            sum += ly[b] * lx[a] * sc__node(t, n0 + a, m0 + b);
    return sum;
}

sc_status sc__fptable_geometry(sc_context *ctx, const sc_volume *vol, const sc_camera *cam,
                               int s, int taps, sc__fptable **out)
{
    *out = NULL;
    if (!sc__fptable_applies(cam))
        return sc__fail(ctx, SC_INVALID_ARGUMENT,
                        "footprint table: the view is perspective (tables need parallel rays)");
    if (s < 0 || s > 256 || (taps != 2 && taps != 4))
        return sc__fail(ctx, SC_INVALID_ARGUMENT,
                        "footprint table: %d nodes a pixel and %d taps (1..256 nodes, 2 or 4 "
                        "taps)",
                        s, taps);
    sc__fptable *t = sc__calloc(ctx, 1, sizeof *t);
    if (!t)
        return SC_OUT_OF_MEMORY;
    t->ctx = ctx;
    t->s = s;
    t->taps = taps;
    t->gauss_n = vol->gauss_n;
    const sc_camera_info *ci = &cam->info;
    const double ps = ci->pixel_size;
    double right[3], down[3], rel[3];
    for (int a = 0; a < 3; a++) {
        t->o[a] = vol->o[a];
        right[a] = ci->right[a] * ps;
        down[a] = -ci->upv[a] * ps;
        rel[a] = vol->b[a] - ci->center[a];
    }
    sc__mat3_vec(vol->Ainv, right, t->ex);
    sc__mat3_vec(vol->Ainv, down, t->ey);
    sc__mat3_vec(vol->Ainv, ci->dir, t->dp);
    int moving = 0;
    for (int a = 0; a < 3; a++) {
        /* gx = A^T right / ps, gy = -A^T upv / ps */
        t->gx[a] = (vol->A[a] * ci->right[0] + vol->A[3 + a] * ci->right[1] +
                    vol->A[6 + a] * ci->right[2]) / ps;
        t->gy[a] = -(vol->A[a] * ci->upv[0] + vol->A[3 + a] * ci->upv[1] +
                     vol->A[6 + a] * ci->upv[2]) / ps;
        t->rx += 0.5 * t->o[a] * fabs(t->gx[a]);
        t->ry += 0.5 * t->o[a] * fabs(t->gy[a]);
        if (t->dp[a] != 0) {
            moving++;
            t->axis = a;
        }
        t->ilo[a] = (int32_t)ceil(vol->lo[a]);
        t->ihi[a] = (int32_t)floor(vol->hi[a]) - t->o[a] + 1;
        if (t->ihi[a] < t->ilo[a])
            t->ihi[a] = t->ilo[a];
    }
    if (!(t->rx * (s ? s : 256) < 1e8) || !(t->ry * (s ? s : 256) < 1e8)) {
        /* (and not finite: a forged placement or frame) */
        double rx = t->rx, ry = t->ry;
        sc__free(ctx, t);
        return sc__fail(ctx, SC_INVALID_ARGUMENT,
                        "footprint table: one footprint spans %g x %g pixels, too many for a "
                        "table",
                        2 * rx, 2 * ry);
    }
    t->gx0 = sc__dot3(rel, ci->right) / ps + 0.5 * ci->width;
    t->gy0 = -sc__dot3(rel, ci->upv) / ps + 0.5 * ci->height;
    if (moving == 1) {
        t->kind = SC__FPT_AXIS;
        t->inv_len = 1 / fabs(t->dp[t->axis]);
        t->s = 0;
        t->taps = 0;
    } else {
        t->kind = SC__FPT_GRID;
        if (s == 0) {
            double across = t->rx < t->ry ? 2 * t->rx : 2 * t->ry;
            double want = ceil(SC__TABLE_NODES_ACROSS / across);
            s = !(want >= 1) ? 1 : want > 256 ? 256 : (int)want;
            t->s = s;
        }
        /* nodes reach every tap of a pixel within rx + 2/s of the centre */
        t->N[0] = (int32_t)ceil(t->rx * s) + 6;
        t->N[1] = (int32_t)ceil(t->ry * s) + 6;
        t->X0 = sc__floordiv(-t->N[0], s);
        t->NX = sc__floordiv(t->N[0], s) - t->X0 + 1;
        t->Y0 = sc__floordiv(-t->N[1], s);
        t->NY = sc__floordiv(t->N[1], s) - t->Y0 + 1;
    }
    *out = t;
    return SC_OK;
}

void sc__fptable_destroy(sc__fptable *t)
{
    if (!t)
        return;
    sc__free(t->ctx, t->planes);
    sc__free(t->ctx, t);
}

/* Plane `task` (py * s + px) of the grid, node by node.  F vanishes past
 * rx, ry, and F(-d) = F(d) (the support box and B are symmetric about
 * its centre): a node whose mirror the table keeps in the upper half is
 * left to the task of its mirror, which writes both.  Each node has one
 * writer, so tasks never race. */
static sc_status sc__fptable_plane(void *job, size_t task, int worker)
{
    (void)worker;
    sc__fptable *t = job;
    int32_t py = (int32_t)(task / (size_t)t->s), px = (int32_t)(task % (size_t)t->s);
    double *pl = t->planes + task * (size_t)t->NX * t->NY;
    for (int32_t Y = 0; Y < t->NY; Y++)
        for (int32_t X = 0; X < t->NX; X++) {
            int64_t n = (int64_t)(X + t->X0) * t->s + px, m = (int64_t)(Y + t->Y0) * t->s + py;
            int lower = m < 0 || (m == 0 && n < 0);
            if (lower && sc__node_kept(t, -n, -m))
                continue;
            double dx = (double)n / t->s, dy = (double)m / t->s, f = 0;
            if (fabs(dx) <= t->rx && fabs(dy) <= t->ry)
                f = sc__fptable_exact(t, dx, dy);
            /* F >= 0: a negative node is rounding (a piece's Gauss sum) */
            f = f > 0 ? f : 0;
            pl[(size_t)Y * t->NX + X] = f;
            if (!lower && (n || m) && sc__node_kept(t, -n, -m))
                *sc__node_at(t, -n, -m) = f;
        }
    return SC_OK;
}

sc_status sc__fptable_make(sc_context *ctx, const sc_volume *vol, const sc_camera *cam, int s,
                           int taps, int threads, sc__fptable **out)
{
    sc__fptable *t;
    sc_status st = sc__fptable_geometry(ctx, vol, cam, s, taps, &t);
    if (st != SC_OK)
        return st;
    if (t->kind == SC__FPT_GRID) {
        size_t count;
        s = t->s; /* the default's, when s was 0 */
        if (!sc__mul_size((size_t)s * s, (size_t)t->NX, &count) ||
            !sc__mul_size(count, (size_t)t->NY, &count) ||
            count > ((size_t)1 << 31)) {
            sc__fptable_destroy(t);
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "footprint table: %d nodes a pixel over a footprint of %.0f x %.0f "
                            "pixels would take more than 2^31 nodes",
                            s, 2 * t->rx, 2 * t->ry);
        }
        if (!(t->planes = sc__fptable_planes_alloc(ctx, count))) {
            sc__fptable_destroy(t);
            return SC_OUT_OF_MEMORY;
        }
        sc__parallel par = {(size_t)s * s, threads, sc__fptable_plane, t, NULL, NULL,
                            "footprint table"};
        st = sc__parallel_for(ctx, &par);
        if (st != SC_OK) {
            sc__fptable_destroy(t);
            return st;
        }
    }
    sc__fptable_measure(t);
    *out = t;
    return SC_OK;
}

void sc__fptable_measure(sc__fptable *t)
{
    t->fmax = t->err_max = t->err_rms = 0;
    if (t->kind == SC__FPT_AXIS) {
        /* closed form: exact; its largest value is at the centre */
        t->fmax = sc__fptable_exact(t, 0, 0);
        return;
    }
    size_t count = (size_t)t->s * t->s * (size_t)t->NX * t->NY;
    for (size_t k = 0; k < count; k++)
        t->fmax = t->planes[k] > t->fmax ? t->planes[k] : t->fmax;
    /* The interpolation error is largest half-way between nodes: probe
     * the centres of node cells over the support, on a lattice of at most
     * about 160 x 160 of them. */
    int64_t n0 = -(int64_t)ceil(t->rx * t->s) - 1, m0 = -(int64_t)ceil(t->ry * t->s) - 1;
    int64_t sx = (-2 * n0) / 160 + 1, sy = (-2 * m0) / 160 + 1;
    double sum = 0;
    size_t probes = 0;
    for (int64_t m = m0; m <= -m0; m += sy)
        for (int64_t n = n0; n <= -n0; n += sx) {
            double dx = (n + 0.5) / t->s, dy = (m + 0.5) / t->s;
            double e = fabs(sc__fptable_eval(t, dx, dy) - sc__fptable_exact(t, dx, dy));
            t->err_max = e > t->err_max ? e : t->err_max;
            sum += e * e;
            probes++;
        }
    t->err_rms = probes ? sqrt(sum / probes) : 0;
}

void sc__fptable_coef(const sc__fptable *t, const int32_t c[3], int32_t W, int32_t H,
                      sc__fpt_coef *fc)
{
    double xc = t->gx0, yc = t->gy0;
    for (int a = 0; a < 3; a++) {
        double p = c[a] + 0.5 * t->o[a];
        xc += t->gx[a] * p;
        yc += t->gy[a] * p;
    }
    fc->dx0 = 0.5 - xc;
    fc->dy0 = 0.5 - yc;
    /* pixels with |col + 0.5 - xc| <= rx (+ the interpolation's reach) */
    double mx = t->rx, my = t->ry;
    if (t->kind == SC__FPT_GRID) {
        mx += 2.0 / t->s;
        my += 2.0 / t->s;
    }
    double c0 = ceil(xc - 0.5 - mx), c1 = floor(xc - 0.5 + mx) + 1;
    double r0 = ceil(yc - 0.5 - my), r1 = floor(yc - 0.5 + my) + 1;
    fc->col0 = c0 < 0 ? 0 : c0 > W ? W : (int32_t)c0;
    fc->col1 = c1 < 0 ? 0 : c1 > W ? W : (int32_t)c1;
    fc->row0 = r0 < 0 ? 0 : r0 > H ? H : (int32_t)r0;
    fc->row1 = r1 < 0 ? 0 : r1 > H ? H : (int32_t)r1;
    if (t->kind != SC__FPT_GRID)
        return;
    /* Pixel col sits at node col * s + q (q = dx0 * s): the fraction of q
     * and so the taps' weights are the same for every pixel. */
    double q[2] = {fc->dx0 * t->s, fc->dy0 * t->s};
    for (int ax = 0; ax < 2; ax++) {
        double fq = floor(q[ax]);
        double *L = ax ? fc->ly : fc->lx;
        int32_t *o = ax ? fc->oy : fc->ox, *ph = ax ? fc->py : fc->px;
        sc__lagrange(t->taps, q[ax] - fq, L);
        int64_t i0 = (int64_t)fq - (t->taps / 2 - 1);
        for (int a = 0; a < t->taps; a++) {
            o[a] = sc__floordiv(i0 + a, t->s);
            ph[a] = (int32_t)(i0 + a - (int64_t)o[a] * t->s);
        }
    }
}

size_t sc__fptable_scratch(const sc__fptable *t)
{
    double mx = t->rx, my = t->ry;
    if (t->kind == SC__FPT_GRID) {
        mx += 2.0 / t->s;
        my += 2.0 / t->s;
    }
    size_t rows = (size_t)ceil(2 * my) + 2, cols = ((size_t)ceil(2 * mx) + 2 + 7) & ~(size_t)7;
    return rows * cols;
}

SC__KERNEL_DECLARE(sc__fptable_kernels, sc__fptable);

/* The axis kind: F is inv_len times one 1-D basis per other axis; a
 * factor whose argument moves along rows only (or columns only) is
 * evaluated once a column (a row), else at every pixel. */
static void sc__axis_weights(const sc__fptable *t, const sc__fpt_coef *fc, double *w)
{
    const int32_t len = fc->col1 - fc->col0, stride = sc__fptable_stride(fc);
    int ax[2], k = 0;
    for (int a = 0; a < 3; a++)
        if (a != t->axis)
            ax[k++] = a;
    double colf[2][1024];
    int by_col[2];
    for (k = 0; k < 2; k++) {
        int a = ax[k];
        by_col[k] = t->ey[a] == 0 && len <= 1024;
        for (int32_t x = 0; by_col[k] && x < len; x++)
            colf[k][x] = sc__cardinal(t->o[a], 0.5 * t->o[a] + (fc->col0 + x + fc->dx0) * t->ex[a]);
    }
    for (int32_t r = fc->row0; r < fc->row1; r++) {
        double *wr = w + (size_t)(r - fc->row0) * stride, dy = r + fc->dy0;
        for (int32_t x = 0; x < len; x++)
            wr[x] = t->inv_len;
        for (k = 0; k < 2; k++) {
            int a = ax[k];
            if (by_col[k]) {
                for (int32_t x = 0; x < len; x++)
                    wr[x] *= colf[k][x];
            } else if (t->ex[a] == 0) {
                double f = sc__cardinal(t->o[a], 0.5 * t->o[a] + dy * t->ey[a]);
                for (int32_t x = 0; x < len; x++)
                    wr[x] *= f;
            } else {
                for (int32_t x = 0; x < len; x++)
                    wr[x] *= sc__cardinal(t->o[a], 0.5 * t->o[a] + (fc->col0 + x + fc->dx0) *
                                                                     t->ex[a] + dy * t->ey[a]);
            }
        }
    }
}

void sc__fptable_weights(const sc__fptable *t, const sc__fpt_coef *fc, double *w)
{
    if (fc->col0 >= fc->col1 || fc->row0 >= fc->row1)
        return;
    if (t->kind == SC__FPT_AXIS)
        sc__axis_weights(t, fc, w);
    else
        SC__KERNEL_PICK(sc__fptable)->grid_weights(t, fc, w);
}
