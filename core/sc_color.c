/* sc_color.c -- coloured rendering's options, transfer functions, colour
 * maps, the per-cell bounds a render or session reads, and the render
 * itself over rows (the integration along each ray: sc_color_ray.c). */
#include "sc_color.h"

#include "sc_internal.h"
#include "sc_parallel.h"
#include "sc_raycast.h"
#include "sc_segment.h"

#include <math.h>
#include <string.h>

void sc_color_opts_init_sized(sc_color_opts *opts, size_t size)
{
    sc_color_opts d;
    memset(&d, 0, sizeof d);
    d.sigma = 1;
    d.tol = 1e-6;
    d.max_pieces = 100000;
    sc__opts_init_sized(opts, size, &d, sizeof d);
}

void sc_transfer_eval(const sc_transfer *tf, double q, double rgb[3])
{
    const int32_t n = tf->n;
    int32_t k;
    if (!(q > tf->q[0])) { /* below the first point (and NaN) */
        k = 0;
    } else if (q >= tf->q[n - 1]) {
        k = n - 1;
    } else {
        int32_t lo = 0, hi = n - 1; /* q[lo] < q <= q[hi] */
        while (hi - lo > 1) {
            int32_t mid = (lo + hi) / 2;
            if (tf->q[mid] < q)
                lo = mid;
            else
                hi = mid;
        }
        double f = (q - tf->q[lo]) / (tf->q[hi] - tf->q[lo]);
        for (int c = 0; c < 3; c++)
            rgb[c] = tf->rgb[3 * lo + c] + f * (tf->rgb[3 * hi + c] - tf->rgb[3 * lo + c]);
        return;
    }
    memcpy(rgb, tf->rgb + 3 * k, 3 * sizeof(double));
}

/* Built-in colour maps on [0, 1], evenly spaced control points.
 * viridis: 17 points sampled from the viridis map (Smith and van der
 * Walt, 2015, public domain); ct: black, soft tissue's red, bone's ivory,
 * white; gray: black to white. */
static const double SC__VIRIDIS[17][3] = {
    {0.2670, 0.0049, 0.3294}, {0.2823, 0.0950, 0.4173}, {0.2788, 0.1755, 0.4834},
    {0.2590, 0.2515, 0.5247}, {0.2297, 0.3224, 0.5457}, {0.1994, 0.3876, 0.5546},
    {0.1727, 0.4488, 0.5579}, {0.1490, 0.5081, 0.5573}, {0.1276, 0.5669, 0.5506},
    {0.1206, 0.6258, 0.5335}, {0.1579, 0.6838, 0.5017}, {0.2461, 0.7389, 0.4520},
    {0.3692, 0.7889, 0.3829}, {0.5160, 0.8312, 0.2943}, {0.6785, 0.8637, 0.1895},
    {0.8456, 0.8873, 0.0997}, {0.9932, 0.9062, 0.1439}};
static const double SC__CT[5][3] = {
    {0, 0, 0}, {0.55, 0.22, 0.14}, {0.85, 0.55, 0.38}, {0.96, 0.92, 0.80}, {1, 1, 1}};
static const double SC__GRAY[2][3] = {{0, 0, 0}, {1, 1, 1}};

int32_t sc_colormap(const char *name, double lo, double hi, double *q, double *rgb, int32_t cap)
{
    const double(*m)[3];
    int32_t n;
    if (!name)
        return 0;
    if (!strcmp(name, "viridis"))
        m = SC__VIRIDIS, n = 17;
    else if (!strcmp(name, "ct"))
        m = SC__CT, n = 5;
    else if (!strcmp(name, "gray"))
        m = SC__GRAY, n = 2;
    else
        return 0;
    if (!(lo < hi) || !isfinite(lo) || !isfinite(hi) || cap < n)
        return -n;
    for (int32_t k = 0; k < n; k++) {
        q[k] = lo + (hi - lo) * k / (n - 1);
        memcpy(rgb + 3 * k, m[k], 3 * sizeof(double));
    }
    return n;
}

void sc__color_pixel(const sc__color_field *job, const sc_camera *cam, int32_t col, int32_t row,
                     double out[4], double *err_out)
{
    sc__color_ray(job, cam, col, row, NULL, NULL, out, err_out);
}

typedef struct sc__color_job {
    const sc__color_field *f;
    const sc_camera *cam;
    double *rgba, *err;
    int32_t w;
} sc__color_job;

static sc_status sc__color_row(void *p, size_t task, int worker)
{
    (void)worker;
    const sc__color_job *job = p;
    int32_t row = (int32_t)task;
    for (int32_t col = 0; col < job->w; col++) {
        size_t x = (size_t)row * job->w + col;
        sc__color_pixel(job->f, job->cam, col, row, job->rgba + 4 * x,
                        job->err ? job->err + x : NULL);
    }
    return SC_OK;
}

/* The options checked: a transfer function of increasing finite values
 * and finite colours, or a colour volume on the volume's mesh. */
static sc_status sc__color_check(const sc_volume *vol, const sc_color_opts *o, double *cmax)
{
    sc_context *ctx = vol->ctx;
    if (!(o->sigma >= 0 && isfinite(o->sigma)))
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "color render: sigma %g: a finite number >= 0",
                        o->sigma);
    if (!(o->tol > 0 && o->tol < 1))
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "color render: tol %g: in (0, 1)", o->tol);
    for (int c = 0; c < 3; c++)
        if (!isfinite(o->background[c]))
            return sc__fail(ctx, SC_INVALID_ARGUMENT, "color render: background is not finite");
    if (o->max_pieces < 1)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "color render: max_pieces must be >= 1");
    *cmax = 0;
    const sc_transfer *tf = o->transfer;
    if (tf) {
        if (o->color[0])
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "color render: give a transfer function or a colour volume, not both");
        if (tf->n < 1 || tf->n > 4096 || !tf->q || !tf->rgb)
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "color render: a transfer function has 1..4096 control points");
        if (!(tf->opacity > 0 && isfinite(tf->opacity)))
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "color render: transfer opacity %g: a finite number > 0 (1: sigma "
                            "as given)", tf->opacity);
        for (int32_t k = 0; k < tf->n; k++) {
            if (!isfinite(tf->q[k]) || (k && !(tf->q[k] > tf->q[k - 1])))
                return sc__fail(ctx, SC_INVALID_ARGUMENT,
                                "color render: transfer point %d: values must be finite and "
                                "increasing", (int)k);
            for (int c = 0; c < 3; c++) {
                double v = tf->rgb[3 * k + c];
                if (!isfinite(v))
                    return sc__fail(ctx, SC_INVALID_ARGUMENT,
                                    "color render: transfer point %d: colour is not finite",
                                    (int)k);
                *cmax = fabs(v) > *cmax ? fabs(v) : *cmax;
            }
        }
        return SC_OK;
    }
    for (int c = 0; c < 3; c++) {
        const sc_volume *cv = o->color[c];
        if (!cv)
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "color render: no emission: give a transfer function or a colour "
                            "volume of three channels");
        int same = cv->domain == vol->domain;
        for (int a = 0; a < 3; a++)
            same &= cv->n[a] == vol->n[a] && cv->o[a] == vol->o[a];
        for (int k = 0; k < 9; k++)
            same &= cv->A[k] == vol->A[k];
        for (int k = 0; k < 3; k++)
            same &= cv->b[k] == vol->b[k];
        if (!same)
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "color render: colour channel %d is not on the volume's mesh (dims, "
                            "orders, domain and placement must match)", c);
        size_t n = (size_t)vol->n[0] * vol->n[1] * vol->n[2];
        for (size_t x = 0; x < n; x++) {
            double v = fabs(cv->coeffs[x]);
            if (!isfinite(v))
                return sc__fail(ctx, SC_INVALID_ARGUMENT,
                                "color render: colour channel %d has a coefficient that is not "
                                "finite", c);
            *cmax = v > *cmax ? v : *cmax;
        }
    }
    return SC_OK;
}

/* Bounds of a cell's block: the largest value of P and of -P (0 where
 * coefficients are missing), rounded up to float as sc__cellmax_build's. */
static float sc__round_up(double v)
{
    float f = (float)v;
    return (double)f < v ? nextafterf(f, INFINITY) : f;
}

/* The occupancy of the boxes blo..bhi (inclusive), and their cells'
 * bits, from the cells' bounds: row by row along z (contiguous), each
 * row's bits and the boxes it crosses set from its run of bounds. */
static void sc__color_occupancy(sc__color_field *f, const int blo[3], const int bhi[3])
{
    int lo[3], hi[3];
    for (int a = 0; a < 3; a++) { /* the boxes' cells, offsets from cell_lo */
        lo[a] = blo[a] * SC__COLOR_BOX;
        hi[a] = (bhi[a] + 1) * SC__COLOR_BOX - 1 < f->C[a] - 1 ? (bhi[a] + 1) * SC__COLOR_BOX - 1
                                                               : f->C[a] - 1;
    }
    for (int b0 = blo[0]; b0 <= bhi[0]; b0++)
        for (int b1 = blo[1]; b1 <= bhi[1]; b1++)
            memset(f->occ + ((size_t)b0 * f->M[1] + b1) * f->M[2] + blo[2], 0,
                   (size_t)(bhi[2] - blo[2] + 1));
    for (int x = lo[0]; x <= hi[0]; x++)
        for (int y = lo[1]; y <= hi[1]; y++) {
            size_t row = ((size_t)x * f->C[1] + y) * f->C[2];
            unsigned char *occ = f->occ + ((size_t)(x / SC__COLOR_BOX) * f->M[1] +
                                           (size_t)(y / SC__COLOR_BOX)) * f->M[2];
            for (int z0 = lo[2]; z0 <= hi[2]; z0 += SC__COLOR_BOX) {
                int z1 = z0 + SC__COLOR_BOX - 1 < hi[2] ? z0 + SC__COLOR_BOX - 1 : hi[2];
                int any = 0;
                for (int z = z0; z <= z1; z++) {
                    size_t ci = row + (size_t)z;
                    uint64_t bit = (uint64_t)1 << (ci & 63);
                    int p = f->qmax[ci] > 0;
                    f->pos[ci >> 6] = p ? f->pos[ci >> 6] | bit : f->pos[ci >> 6] & ~bit;
                    any |= p;
                }
                occ[z0 / SC__COLOR_BOX] |= (unsigned char)any;
            }
        }
}

void sc__color_field_refresh(sc__color_field *f, const int32_t clo[3], const int32_t chi[3])
{
    const sc_volume *vol = f->vol;
    int lo[3], hi[3];
    for (int a = 0; a < 3; a++) { /* the cells whose blocks hold any of them */
        lo[a] = clo[a] > vol->cell_lo[a] ? clo[a] : vol->cell_lo[a];
        hi[a] = chi[a] + vol->o[a] - 1 < vol->cell_hi[a] ? chi[a] + vol->o[a] - 1 : vol->cell_hi[a];
    }
    int cell[3];
    for (cell[0] = lo[0]; cell[0] <= hi[0]; cell[0]++)
        for (cell[1] = lo[1]; cell[1] <= hi[1]; cell[1]++)
            for (cell[2] = lo[2]; cell[2] <= hi[2]; cell[2]++) {
                double local[64], M = -INFINITY, N = -INFINITY;
                ptrdiff_t si, sj;
                const double *P = sc__block(vol, cell, local, &si, &sj);
                for (int a = 0; a < vol->o[0]; a++)
                    for (int b = 0; b < vol->o[1]; b++)
                        for (int c = 0; c < vol->o[2]; c++) {
                            double v = P[a * si + b * sj + c];
                            M = v > M ? v : M;
                            N = -v > N ? -v : N;
                        }
                if (P == local) {
                    M = M > 0 ? M : 0;
                    N = N > 0 ? N : 0;
                }
                size_t x = sc__color_cell(f, cell);
                f->qmax[x] = sc__round_up(M);
                f->qneg[x] = sc__round_up(N);
            }
    int blo[3], bhi[3];
    for (int a = 0; a < 3; a++) {
        blo[a] = (lo[a] - vol->cell_lo[a]) / SC__COLOR_BOX;
        bhi[a] = (hi[a] - vol->cell_lo[a]) / SC__COLOR_BOX;
    }
    sc__color_occupancy(f, blo, bhi);
}

/* One of the field's per-cell bounds (tasks 0, 1: q and -q; 2..4: the
 * colour channels' |value|), built side by side: each is a pass over the
 * whole mesh. */
static sc_status sc__color_bounds_task(void *p, size_t task, int worker)
{
    (void)worker;
    sc__color_field *f = p;
    const sc_volume *v = task < 2 ? f->vol : f->o.color[task - 2];
    float *b = sc__cellmax_build(v, task >= 2, task == 1 ? -1.0 : 1.0);
    if (!b)
        return sc__fail(f->vol->ctx, SC_OUT_OF_MEMORY, "color: out of memory for cell bounds");
    if (task == 0)
        f->qmax = b;
    else if (task == 1)
        f->qneg = b;
    else
        f->cabs[task - 2] = b;
    return SC_OK;
}

sc_status sc__color_field_make(const sc_volume *vol, const sc_color_opts *opts, int own,
                               sc__color_field *f)
{
    memset(f, 0, sizeof *f);
    if (!vol || !opts)
        return sc__fail(vol ? vol->ctx : NULL, SC_INVALID_ARGUMENT,
                        "color: volume or options is NULL");
    f->vol = vol;
    sc_color_opts_init(&f->o);
    sc_status st = sc__opts_take(vol->ctx, "color options", opts, &f->o, sizeof f->o);
    if (st != SC_OK)
        return st;
    if ((st = sc__color_check(vol, &f->o, &f->cmax)) != SC_OK)
        return st;
    const double *B = f->o.background;
    double bmax = fabs(B[0]) > fabs(B[1]) ? fabs(B[0]) : fabs(B[1]);
    f->tail = f->cmax + (fabs(B[2]) > bmax ? fabs(B[2]) : bmax);
    f->sigma = f->o.sigma;
    if (f->o.transfer) {
        f->tf = *f->o.transfer;
        f->sigma *= f->tf.opacity;
        if (own) { /* a session outlives the caller's arrays */
            f->tf_q = sc__alloc(vol->ctx, (size_t)f->tf.n * sizeof(double));
            f->tf_rgb = sc__alloc(vol->ctx, 3 * (size_t)f->tf.n * sizeof(double));
            if (!f->tf_q || !f->tf_rgb) {
                sc__color_field_free(f);
                return sc__fail(vol->ctx, SC_OUT_OF_MEMORY, "color: out of memory");
            }
            memcpy(f->tf_q, f->tf.q, (size_t)f->tf.n * sizeof(double));
            memcpy(f->tf_rgb, f->tf.rgb, 3 * (size_t)f->tf.n * sizeof(double));
            f->tf.q = f->tf_q;
            f->tf.rgb = f->tf_rgb;
        }
        f->o.transfer = &f->tf;
        if (f->tf.n > 1 &&
            !(f->tf_iv = sc__alloc(vol->ctx, (size_t)(f->tf.n - 1) * sizeof *f->tf_iv))) {
            sc__color_field_free(f);
            return sc__fail(vol->ctx, SC_OUT_OF_MEMORY, "color: out of memory");
        }
        for (int32_t k = 0; k + 1 < f->tf.n; k++) {
            sc__tf_interval *iv = &f->tf_iv[k];
            double dq = f->tf.q[k + 1] - f->tf.q[k];
            iv->bmax = 0;
            for (int c = 0; c < 3; c++) {
                /* (an interval between equal points holds no q: never read) */
                iv->slope[c] =
                    dq > 0 ? (f->tf.rgb[3 * k + 3 + c] - f->tf.rgb[3 * k + c]) / dq : 0;
                iv->bmax = fabs(iv->slope[c]) > iv->bmax ? fabs(iv->slope[c]) : iv->bmax;
            }
            for (int c = 0; c < 3; c++)
                iv->ratio[c] = iv->bmax > 0 ? iv->slope[c] / iv->bmax : 0;
        }
    }
    for (int a = 0; a < 3; a++)
        f->C[a] = vol->cell_hi[a] - vol->cell_lo[a] + 1;
    sc__parallel par = {f->o.transfer ? 2 : 5, f->o.threads, sc__color_bounds_task, f, NULL,
                        NULL, "color"};
    if ((st = sc__parallel_for(vol->ctx, &par)) != SC_OK) {
        sc__color_field_free(f);
        return st;
    }
    size_t boxes = 1;
    for (int a = 0; a < 3; a++) {
        f->M[a] = (f->C[a] + SC__COLOR_BOX - 1) / SC__COLOR_BOX;
        boxes *= (size_t)f->M[a];
    }
    size_t cells = (size_t)f->C[0] * f->C[1] * f->C[2];
    f->occ = sc__alloc(vol->ctx, boxes);
    f->pos = sc__calloc(vol->ctx, (cells + 63) / 64, sizeof(uint64_t));
    if (!f->occ || !f->pos) {
        sc__color_field_free(f);
        return sc__fail(vol->ctx, SC_OUT_OF_MEMORY, "color: out of memory for cell bounds");
    }
    int blo[3] = {0, 0, 0}, bhi[3] = {f->M[0] - 1, f->M[1] - 1, f->M[2] - 1};
    sc__color_occupancy(f, blo, bhi);
    return SC_OK;
}

void sc__color_field_free(sc__color_field *f)
{
    if (!f->vol)
        return;
    sc_context *ctx = f->vol->ctx;
    sc__free(ctx, f->qmax);
    sc__free(ctx, f->qneg);
    sc__free(ctx, f->occ);
    sc__free(ctx, f->pos);
    for (int c = 0; c < 3; c++)
        sc__free(ctx, f->cabs[c]);
    sc__free(ctx, f->tf_q);
    sc__free(ctx, f->tf_rgb);
    sc__free(ctx, f->tf_iv);
    memset(f, 0, sizeof *f);
}

/* The light so far and what it implies: T = exp(-sigma tau); the output. */
void sc__color_out(const sc__color_field *f, const sc__color_state *st, int stopped,
                          double out[4], double *err_out)
{
    const double *B = f->o.background;
    double T = exp(-f->sigma * st->tau);
    for (int c = 0; c < 3; c++)
        out[c] = st->I[c] + B[c] * T;
    out[3] = 1 - T;
    /* an early stop's tail: at most T c_max more light, and the
     * background's share frozen at B T where the chord's end has B T_end */
    if (err_out)
        *err_out = st->err + (stopped ? T * f->tail : 0);
}

/* A tile of the cell path (sc_color_cells.c). */
typedef struct sc__color_tiles {
    const sc__color_field *f;
    const sc__cellcast_view *v;
    sc__color_scratch *scratch; /* one a worker */
    double *rgba, *err;
    int32_t w, h;
    int tiles_x;
} sc__color_tiles;

static sc_status sc__color_tile_task(void *p, size_t tile, int worker)
{
    const sc__color_tiles *t = p;
    int x0, y0, x1, y1;
    sc__cell_tile_rect(tile, t->tiles_x, t->w, t->h, &x0, &y0, &x1, &y1);
    sc__color_tile(t->f, t->v, &t->scratch[worker], x0, y0, x1, y1, t->rgba, t->err, t->w);
    return SC_OK;
}

/* Below this many rays through a cell the sweep's work per cell (the
 * tile's frustum is swept whole) costs more than the walks it replaces:
 * on the chair at 121^3 (tests/bench/bench_color_cells.c, 2 threads, an
 * idle machine) cells / rays took 1.10 at 0.85 and at 1.92 rays a cell,
 * 0.85 at 3.41 and 0.70 at 13.6 (512x512); docs/performance.md. */
#define SC__COLOR_CELLS_MIN_RAYS 2.5

int sc__color_path_default(const sc__cellcast_view *v)
{
    return v && v->rays_per_cell >= SC__COLOR_CELLS_MIN_RAYS ? SC__RENDER_CELLS
                                                             : SC__RENDER_RAYS;
}

sc_status sc_render_color(const sc_volume *vol, const sc_camera *cam, const sc_color_opts *opts,
                          double *rgba, double *err)
{
    return sc__render_color_path(vol, cam, opts, rgba, err, SC__RENDER_AUTO);
}

sc_status sc__render_color_path(const sc_volume *vol, const sc_camera *cam,
                                const sc_color_opts *opts, double *rgba, double *err, int path)
{
    if (!vol || !cam || !opts || !rgba)
        return sc__fail(vol ? vol->ctx : NULL, SC_INVALID_ARGUMENT,
                        "color render: volume, camera, options or output is NULL");
    sc__color_field f;
    sc_status st = sc__color_field_make(vol, opts, 0, &f);
    if (st != SC_OK)
        return st;
    sc_camera_info ci;
    sc_camera_get_info(cam, &ci);
    sc__cellcast_view v;
    int have_cells = sc__cellcast_view_make(vol, cam, NULL, &v);
    if (path == SC__RENDER_AUTO)
        path = sc__color_path_default(have_cells ? &v : NULL);
    if (!have_cells)
        path = SC__RENDER_RAYS; /* perspective: what the cell path does not serve */
    sc__color_job job = {&f, cam, rgba, err, ci.width};
    sc__parallel par = {(size_t)ci.height, f.o.threads, sc__color_row, &job, f.o.progress,
                        f.o.progress_user, "color render"};
    sc__color_tiles tiles = {&f, &v, NULL, rgba, err, ci.width, ci.height,
                             (ci.width + SC__CELL_TILE - 1) / SC__CELL_TILE};
    if (path == SC__RENDER_CELLS) {
        size_t count = (size_t)tiles.tiles_x * ((ci.height + SC__CELL_TILE - 1) / SC__CELL_TILE);
        int nw = sc__parallel_workers(f.o.threads, count);
        tiles.scratch = sc__alloc(vol->ctx, (size_t)nw * sizeof *tiles.scratch);
        if (!tiles.scratch) {
            sc__color_field_free(&f);
            return sc__fail(vol->ctx, SC_OUT_OF_MEMORY,
                            "color render: no memory for %d tiles' scratch (%zu bytes each)", nw,
                            sizeof *tiles.scratch);
        }
        par.count = count;
        par.run = sc__color_tile_task;
        par.job = &tiles;
    }
    st = sc__parallel_for(vol->ctx, &par);
    sc__free(vol->ctx, tiles.scratch);
    sc__color_field_free(&f);
    return st;
}

void sc__color_rect_copy(const double *all_rgba, const double *all_err, int32_t w,
                         const sc_rect *r, double *rgba, double *err)
{
    int32_t rw = r->x1 - r->x0;
    for (int32_t row = r->y0; row < r->y1; row++) {
        size_t from = (size_t)row * w + r->x0, to = (size_t)(row - r->y0) * rw;
        if (rgba)
            memcpy(rgba + 4 * to, all_rgba + 4 * from, 4 * (size_t)rw * sizeof(double));
        if (err)
            memcpy(err + to, all_err + from, (size_t)rw * sizeof(double));
    }
}
