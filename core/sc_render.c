/* sc_render.c -- direct full render, threaded over tiles.
 *
 * Two paths: ray by ray (sc_raycast.h: any camera, shading, extrema), and
 * cell by cell for the tau of orthographic views (sc_cellcast.h), where
 * the rays of a tile share each cell.  Each pixel is computed by the same
 * code whatever thread runs it, and no value is reduced across pixels, so
 * the image is identical for every thread count.  Threads take tiles
 * (16x16 rays, 32x32 cells) from a shared counter. */
#include "sc_internal.h"

#include "sc_cellcast.h"
#include "sc_parallel.h"
#include "sc_raycast.h"
#include "sc_shade.h"

#include <math.h>
#include <string.h>

#define SC__TILE 16

void sc_render_opts_init_sized(sc_render_opts *opts, size_t size)
{
    sc_render_opts d;
    memset(&d, 0, sizeof d);
    sc_surface_init(&d.surface);
    sc__opts_init_sized(opts, size, &d, sizeof d);
}

typedef struct sc__render_job {
    const sc_volume *vol;
    const sc_camera *cam;
    const sc_render_opts *opts;
    sc_image *img;
    sc__cell_bounds bounds;
    sc__hit_rule rule;
    sc__light light;
    int tiles_x, tiles;
    /* the cell path: its view and a scratch per worker */
    const sc__cellcast_view *cells;
    sc__cellcast_scratch *scratch;
} sc__render_job;

static void sc__render_tile(sc__render_job *job, int tile)
{
    const sc_volume *vol = job->vol;
    sc_image *img = job->img;
    const sc_render_opts *opts = job->opts;
    int tx = tile % job->tiles_x, ty = tile / job->tiles_x;
    int x0 = tx * SC__TILE, y0 = ty * SC__TILE;
    int x1 = x0 + SC__TILE < img->w ? x0 + SC__TILE : img->w;
    int y1 = y0 + SC__TILE < img->h ? y0 + SC__TILE : img->h;
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++) {
            size_t px = (size_t)y * img->w + x;
            double o[3], d[3], smin;
            sc_camera_pixel_ray(job->cam, x, y, o, d, &smin);
            sc__ray r;
            sc__trace_out t = {0};
            t.s = INFINITY;
            int inside = sc__ray_setup(vol, o, d, smin, &r) == 1;
            if (inside)
                sc__trace(vol, &r, opts->shading ? &job->rule : NULL, (int)opts->extremum,
                          &job->bounds, &t);
            img->tau[px] = inside ? t.tau : 0.0;
            img->alpha[px] = inside ? 1.0 : 0.0;
            if (opts->shading) {
                img->z[px] = t.hit ? t.s : INFINITY;
                memcpy(img->normal + 3 * px, t.normal, sizeof t.normal);
                img->shade[px] = t.hit ? sc__light_shade(&job->light, t.normal, d) : 0.0;
            }
            if (opts->extremum) {
                img->ext[px] = inside ? t.ext : 0.0;
                img->ext_s[px] = inside ? t.ext_s : INFINITY;
            }
        }
}

static sc_status sc__render_task(void *job, size_t tile, int worker)
{
    (void)worker;
    sc__render_tile(job, (int)tile);
    return SC_OK;
}

static sc_status sc__render_cells_task(void *p, size_t tile, int worker)
{
    sc__render_job *job = p;
    const sc_image *img = job->img;
    int x0, y0, x1, y1;
    sc__cell_tile_rect(tile, job->tiles_x, img->w, img->h, &x0, &y0, &x1, &y1);
    sc__cellcast_tile(job->cells, &job->scratch[worker], x0, y0, x1, y1, job->img);
    return SC_OK;
}

/* Below this many rays through a cell the per-cell work (the power form,
 * the sweep) costs more than it saves: measured on the dense 121^3 mesh,
 * cells / rays = 1.60 at 0.74 rays a cell (128x128), 1.22 at 1.66, 0.90 at
 * 2.96, 0.64 at 6.66 and 0.54 at 11.8 (512x512); docs/performance.md.
 * Without 256-bit vectors and FMA (the generic kernels) the cell path is
 * slower than the rays even there (1.22x), so it is not taken. */
#define SC__CELLS_MIN_RAYS 2.5

int sc__render_path_default(const sc__cellcast_view *v, const sc_render_opts *opts)
{
    return v && !opts->extremum && v->rays_per_cell >= SC__CELLS_MIN_RAYS &&
                   sc__cellcast_wide()
               ? SC__RENDER_CELLS
               : SC__RENDER_RAYS;
}

sc_status sc_render(const sc_volume *vol, const sc_camera *cam, const sc_render_opts *opts,
                    sc_image *img)
{
    return sc__render_path(vol, cam, opts, img, SC__RENDER_AUTO);
}

sc_status sc__render_path(const sc_volume *vol, const sc_camera *cam, const sc_render_opts *opts,
                          sc_image *img, int path)
{
    if (!vol || !cam || !img)
        return sc__fail(vol ? vol->ctx : cam ? cam->ctx : img ? img->ctx : NULL,
                        SC_INVALID_ARGUMENT, "render: volume, camera or image is NULL");
    sc_context *ctx = vol->ctx;
    sc_render_opts defaults;
    sc_render_opts_init(&defaults);
    sc_status opts_st = sc__opts_take(ctx, "render options", opts, &defaults, sizeof defaults);
    if (opts_st != SC_OK)
        return opts_st;
    opts = &defaults;
    if (img->w != cam->info.width || img->h != cam->info.height)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "render: image is %dx%d but the camera is %dx%d",
                        (int)img->w, (int)img->h, (int)cam->info.width, (int)cam->info.height);
    if (opts->threads < 0)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "render: thread count %d is negative",
                        opts->threads);
    if (opts->shading && sc_surface_check(ctx, "render", &opts->surface) != SC_OK)
        return SC_INVALID_ARGUMENT;
    if (opts->extremum != SC_EXTREMUM_NONE && opts->extremum != SC_EXTREMUM_MAX &&
        opts->extremum != SC_EXTREMUM_MIN)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "render: unknown extremum %d",
                        (int)opts->extremum);
    sc_status st = sc_volume_check_coeffs(vol); /* borrowed arrays may change */
    if (st != SC_OK)
        return st;

    sc__render_job job;
    memset(&job, 0, sizeof job);
    job.vol = vol;
    job.cam = cam;
    job.opts = opts;
    job.img = img;
    job.tiles_x = (img->w + SC__TILE - 1) / SC__TILE;
    job.tiles = job.tiles_x * ((img->h + SC__TILE - 1) / SC__TILE);
    if (opts->shading) {
        sc__hit_rule_make(&opts->surface, &job.rule);
        sc__light_make(&opts->surface, cam, &job.light);
    }
    /* Empty-space skipping: cells whose block is all zero contribute
     * nothing; for shading, cells whose block stays on the near side of
     * iso cannot hold the crossing; for an extremum, cells whose bound
     * does not beat the best so far cannot hold it.  The bounds are
     * exact, so the image is unchanged. */
    const double esign = opts->extremum == SC_EXTREMUM_MIN ? -1.0 : 1.0;
    float *absmax = sc__cellmax_build(vol, 1, 1.0), *cellmax = NULL, *extmax = NULL;
    int oom = !absmax;
    if (!oom && opts->shading)
        oom = !(cellmax = sc__cellmax_build(vol, 0, job.rule.sign));
    if (!oom && opts->extremum) {
        if (opts->shading && job.rule.sign == esign)
            extmax = cellmax;
        else
            oom = !(extmax = sc__cellmax_build(vol, 0, esign));
    }
    job.bounds.absmax = absmax;
    job.bounds.hit_max = cellmax;
    job.bounds.ext_max = extmax;
    if (oom) {
        sc__free(ctx, absmax);
        if (extmax != cellmax)
            sc__free(ctx, extmax);
        sc__free(ctx, cellmax);
        return SC_OUT_OF_MEMORY;
    }
    sc__cellcast_view cells;
    int have_cells = !opts->extremum && sc__cellcast_view_make(vol, cam, absmax, &cells);
    if (have_cells && opts->shading) {
        cells.rule = &job.rule;
        cells.hitmax = cellmax;
        cells.light = &job.light;
    }
    if (path == SC__RENDER_AUTO)
        path = sc__render_path_default(have_cells ? &cells : NULL, opts);
    if (!have_cells)
        path = SC__RENDER_RAYS; /* what the cell path does not serve */
    sc__parallel par = {(size_t)job.tiles, opts->threads, sc__render_task, &job,
                        opts->progress, opts->progress_user, "render"};
    if (path == SC__RENDER_CELLS) {
        job.cells = &cells;
        job.tiles_x = (img->w + SC__CELL_TILE - 1) / SC__CELL_TILE;
        job.tiles = job.tiles_x * ((img->h + SC__CELL_TILE - 1) / SC__CELL_TILE);
        int nw = sc__parallel_workers(opts->threads, (size_t)job.tiles);
        job.scratch = sc__alloc(ctx, (size_t)nw * sizeof *job.scratch);
        if (!job.scratch)
            st = SC_OUT_OF_MEMORY;
        else {
            par.count = (size_t)job.tiles;
            par.run = sc__render_cells_task;
        }
    }
    if (st == SC_OK)
        st = sc__parallel_for(ctx, &par);
    sc__free(ctx, job.scratch);
    sc__free(ctx, absmax);
    if (extmax != cellmax)
        sc__free(ctx, extmax);
    sc__free(ctx, cellmax);
    if (st != SC_OK)
        return st;
    img->has_shading = opts->shading != 0;
    img->has_extremum = (int)opts->extremum;
    return SC_OK;
}
