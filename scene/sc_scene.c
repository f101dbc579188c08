/* sc_scene.c -- scenes: patches, framing, ray set-up (plain or Embree) and
 * the threaded render. */
#include "splinecast_scene.h"

#include "sc_internal.h"
#include "sc_scene_internal.h"
#include "sc_parallel.h"
#include "sc_raycast.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifdef SPLINECAST_HAVE_EMBREE
#include <embree3/rtcore.h>
#endif

struct sc_scene {
    sc_context *ctx;
    sc_volume **patches;
    char **sources; /* the file each patch was read from, or NULL */
    sc_volume **colors; /* 3 a patch: its colour volume's channels, or NULLs */
    char **color_sources; /* the file each patch's colour volume was read from */
    int n, cap;
    double wlo[3], whi[3]; /* world bounding box of all domains */
#ifdef SPLINECAST_HAVE_EMBREE
    RTCDevice device;
    RTCScene rtc; /* built on first use, after the last add */
    int rtc_patches;
#endif
    pthread_mutex_t lock;
};

int sc_scene_have_embree(void)
{
#ifdef SPLINECAST_HAVE_EMBREE
    return 1;
#else
    return 0;
#endif
}

sc_status sc_scene_create(sc_context *ctx, sc_scene **out)
{
    if (!out)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "scene: out is NULL");
    *out = NULL;
    if (!ctx)
        return SC_INVALID_ARGUMENT;
    sc_scene *s = sc__calloc(ctx, 1, sizeof *s);
    if (!s)
        return SC_OUT_OF_MEMORY;
    s->ctx = ctx;
    for (int a = 0; a < 3; a++) {
        s->wlo[a] = INFINITY;
        s->whi[a] = -INFINITY;
    }
    if (pthread_mutex_init(&s->lock, NULL) != 0) {
        sc__free(ctx, s);
        return sc__fail(ctx, SC_OUT_OF_MEMORY, "scene: cannot create its lock");
    }
    *out = s;
    return SC_OK;
}

void sc_scene_destroy(sc_scene *s)
{
    if (!s)
        return;
    for (int p = 0; p < s->n; p++) {
        sc_volume_destroy(s->patches[p]);
        sc__free(s->ctx, s->sources[p]);
        sc__free(s->ctx, s->color_sources[p]);
        for (int c = 0; c < 3; c++)
            sc_volume_destroy(s->colors[3 * p + c]);
    }
    sc__free(s->ctx, s->patches);
    sc__free(s->ctx, s->sources);
    sc__free(s->ctx, s->colors);
    sc__free(s->ctx, s->color_sources);
#ifdef SPLINECAST_HAVE_EMBREE
    if (s->rtc)
        rtcReleaseScene(s->rtc);
    if (s->device)
        rtcReleaseDevice(s->device);
#endif
    pthread_mutex_destroy(&s->lock);
    sc__free(s->ctx, s);
}

static sc_status sc__scene_add(sc_scene *s, const sc_volume_desc *desc, int copy, int *index)
{
    if (!s || !desc)
        return sc__fail(s ? s->ctx : NULL, SC_INVALID_ARGUMENT, "scene: NULL argument");
    if (s->n == s->cap) {
        int nc = s->cap ? 2 * s->cap : 8;
        sc_volume **g = sc__alloc(s->ctx, (size_t)nc * sizeof *g);
        char **src = sc__calloc(s->ctx, (size_t)nc, sizeof *src);
        sc_volume **col = sc__calloc(s->ctx, 3 * (size_t)nc, sizeof *col);
        char **csrc = sc__calloc(s->ctx, (size_t)nc, sizeof *csrc);
        if (!g || !src || !col || !csrc) {
            sc__free(s->ctx, g);
            sc__free(s->ctx, src);
            sc__free(s->ctx, col);
            sc__free(s->ctx, csrc);
            return SC_OUT_OF_MEMORY;
        }
        if (s->n) {
            memcpy(g, s->patches, (size_t)s->n * sizeof *g);
            memcpy(src, s->sources, (size_t)s->n * sizeof *src);
            memcpy(col, s->colors, 3 * (size_t)s->n * sizeof *col);
            memcpy(csrc, s->color_sources, (size_t)s->n * sizeof *csrc);
        }
        sc__free(s->ctx, s->patches);
        sc__free(s->ctx, s->sources);
        sc__free(s->ctx, s->colors);
        sc__free(s->ctx, s->color_sources);
        s->patches = g;
        s->sources = src;
        s->colors = col;
        s->color_sources = csrc;
        s->cap = nc;
    }
    sc_volume_desc d = *desc;
    d.copy_coeffs = copy;
    sc_volume *v = NULL;
    sc_status st = sc_volume_create(s->ctx, &d, &v);
    if (st != SC_OK)
        return st;
    double lo[3], hi[3];
    sc_volume_domain_box(v, NULL, NULL, lo, hi);
    for (int a = 0; a < 3; a++) {
        s->wlo[a] = lo[a] < s->wlo[a] ? lo[a] : s->wlo[a];
        s->whi[a] = hi[a] > s->whi[a] ? hi[a] : s->whi[a];
    }
    if (index)
        *index = s->n;
    s->patches[s->n++] = v;
    return SC_OK;
}

sc_status sc_scene_add_patch(sc_scene *s, const sc_volume_desc *desc, int *index)
{
    return sc__scene_add(s, desc, 1, index);
}

sc_status sc__scene_add_borrowed(sc_scene *s, const sc_volume_desc *desc)
{
    return sc__scene_add(s, desc, 0, NULL);
}

/* Patch index's colour channels from rgb (NULL: none), copied or
 * borrowed. */
static sc_status sc__scene_patch_color_set(sc_scene *s, int index, const double *const rgb[3],
                                           int copy)
{
    if (!s)
        return SC_INVALID_ARGUMENT;
    if (index < 0 || index >= s->n)
        return sc__fail(s->ctx, SC_RANGE, "scene: patch %d of %d", index, s->n);
    sc_volume *made[3] = {NULL, NULL, NULL};
    if (rgb) {
        sc_volume_desc d;
        sc_volume_get_desc(s->patches[index], &d);
        d.copy_coeffs = copy;
        for (int c = 0; c < 3; c++) {
            if (!rgb[c]) {
                for (int k = 0; k < c; k++)
                    sc_volume_destroy(made[k]);
                return sc__fail(s->ctx, SC_INVALID_ARGUMENT,
                                "scene: patch %d: colour channel %d is NULL", index, c);
            }
            d.coeffs = rgb[c];
            sc_status st = sc_volume_create(s->ctx, &d, &made[c]);
            if (st != SC_OK) {
                for (int k = 0; k < c; k++)
                    sc_volume_destroy(made[k]);
                return st;
            }
        }
    }
    for (int c = 0; c < 3; c++) {
        sc_volume_destroy(s->colors[3 * index + c]);
        s->colors[3 * index + c] = made[c];
    }
    return SC_OK;
}

sc_status sc_scene_set_patch_color(sc_scene *s, int index, const double *const rgb[3])
{
    return sc__scene_patch_color_set(s, index, rgb, 1);
}

sc_status sc__scene_set_patch_color_borrowed(sc_scene *s, int index, const double *const rgb[3])
{
    return sc__scene_patch_color_set(s, index, rgb, 0);
}

const double *sc_scene_patch_color_coeffs(const sc_scene *s, int index, int c)
{
    if (!s || index < 0 || index >= s->n || c < 0 || c > 2 || !s->colors[3 * index + c])
        return NULL;
    return sc_volume_coeffs(s->colors[3 * index + c]);
}

const char *sc_scene_patch_color_source(const sc_scene *s, int index)
{
    return index >= 0 && index < s->n ? s->color_sources[index] : NULL;
}

/* *slot = a copy of path (the one before freed). */
static sc_status sc__set_path(sc_scene *s, char **slot, const char *path)
{
    size_t n = strlen(path) + 1;
    char *copy = sc__alloc(s->ctx, n);
    if (!copy)
        return sc__fail(s->ctx, SC_OUT_OF_MEMORY, "scene: out of memory");
    memcpy(copy, path, n);
    sc__free(s->ctx, *slot);
    *slot = copy;
    return SC_OK;
}

sc_status sc__scene_set_color_source(sc_scene *s, int index, const char *path)
{
    return sc__set_path(s, &s->color_sources[index], path);
}

int sc_scene_patch_has_color(const sc_scene *s, int index)
{
    return index >= 0 && index < s->n && s->colors[3 * index] != NULL;
}

void sc__scene_patch_color(const sc_scene *s, int index, const sc_volume *rgb[3])
{
    for (int c = 0; c < 3; c++)
        rgb[c] = s->colors[3 * index + c];
}

int sc_scene_patch_count(const sc_scene *s) { return s->n; }

const sc_volume *sc_scene_patch(const sc_scene *s, int index)
{
    return index >= 0 && index < s->n ? s->patches[index] : NULL;
}

const char *sc_scene_patch_source(const sc_scene *s, int index)
{
    return index >= 0 && index < s->n ? s->sources[index] : NULL;
}

sc_status sc__scene_set_source(sc_scene *s, int index, const char *path)
{
    return sc__set_path(s, &s->sources[index], path);
}

sc_status sc_scene_camera(const sc_scene *s, const sc_camera_desc *desc, sc_camera **out)
{
    if (!s || !s->n)
        return sc__fail(s ? s->ctx : NULL, SC_INVALID_ARGUMENT, "scene camera: the scene is empty");
    /* Frame the world box: a one-cell order-1 volume placed onto it. */
    static const double one = 0;
    sc_volume_desc d;
    sc_volume_desc_init(&d);
    d.dims[0] = d.dims[1] = d.dims[2] = 1;
    d.order[0] = d.order[1] = d.order[2] = 1;
    memset(d.placement, 0, sizeof d.placement);
    for (int a = 0; a < 3; a++) {
        double ext = s->whi[a] - s->wlo[a];
        d.placement[4 * a + a] = ext > 0 ? ext : 1;
        d.placement[4 * a + 3] = s->wlo[a];
    }
    d.coeffs = &one;
    d.copy_coeffs = 0;
    sc_volume *frame = NULL;
    sc_status st = sc_volume_create(s->ctx, &d, &frame);
    if (st == SC_OK)
        st = sc_camera_create(s->ctx, desc, frame, out);
    sc_volume_destroy(frame);
    return st;
}

/* ---------------------------------------------------------------------
 * Ray set-up: the patches a ray may cross, in index order.
 * --------------------------------------------------------------------- */

#ifdef SPLINECAST_HAVE_EMBREE
typedef struct sc__hits {
    struct RTCIntersectContext ctx; /* first: Embree hands this back */
    int *list;
    int n, cap;
} sc__hits;

static void sc__rtc_bounds(const struct RTCBoundsFunctionArguments *args)
{
    const sc_scene *s = args->geometryUserPtr;
    double lo[3], hi[3];
    sc_volume_domain_box(s->patches[args->primID], NULL, NULL, lo, hi);
    struct RTCBounds *b = args->bounds_o;
    /* float boxes, rounded outwards */
    b->lower_x = nextafterf((float)lo[0], -INFINITY);
    b->lower_y = nextafterf((float)lo[1], -INFINITY);
    b->lower_z = nextafterf((float)lo[2], -INFINITY);
    b->upper_x = nextafterf((float)hi[0], INFINITY);
    b->upper_y = nextafterf((float)hi[1], INFINITY);
    b->upper_z = nextafterf((float)hi[2], INFINITY);
}

/* Record the box and report no hit, so that traversal visits them all. */
static void sc__rtc_intersect(const struct RTCIntersectFunctionNArguments *args)
{
    if (!args->valid[0])
        return;
    sc__hits *h = (sc__hits *)args->context;
    if (h->n < h->cap)
        h->list[h->n++] = (int)args->primID;
}

static void sc__rtc_occluded(const struct RTCOccludedFunctionNArguments *args) { (void)args; }

static sc_status sc__rtc_build(sc_scene *s)
{
    pthread_mutex_lock(&s->lock);
    sc_status st = SC_OK;
    if (s->rtc && s->rtc_patches == s->n)
        goto done;
    if (s->rtc)
        rtcReleaseScene(s->rtc);
    s->rtc = NULL;
    if (!s->device && !(s->device = rtcNewDevice(NULL))) {
        st = sc__fail(s->ctx, SC_UNSUPPORTED, "scene: Embree device creation failed");
        goto done;
    }
    s->rtc = rtcNewScene(s->device);
    RTCGeometry g = rtcNewGeometry(s->device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(g, (unsigned)s->n);
    rtcSetGeometryUserData(g, s);
    rtcSetGeometryBoundsFunction(g, sc__rtc_bounds, NULL);
    rtcSetGeometryIntersectFunction(g, sc__rtc_intersect);
    rtcSetGeometryOccludedFunction(g, sc__rtc_occluded);
    rtcCommitGeometry(g);
    rtcAttachGeometry(s->rtc, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(s->rtc);
    s->rtc_patches = s->n;
done:
    pthread_mutex_unlock(&s->lock);
    return st;
}
#endif

#ifdef SPLINECAST_HAVE_EMBREE
static int sc__int_cmp(const void *a, const void *b)
{
    return *(const int *)a - *(const int *)b;
}
#endif

/* Candidate patches of a ray into list (room for s->n), sorted, unique. */
static int sc__candidates(const sc_scene *s, int embree, const double o[3], const double d[3],
                          int *list)
{
    if (!embree) {
        for (int p = 0; p < s->n; p++)
            list[p] = p;
        return s->n;
    }
#ifdef SPLINECAST_HAVE_EMBREE
    sc__hits h;
    rtcInitIntersectContext(&h.ctx);
    h.list = list;
    h.n = 0;
    h.cap = s->n;
    /* Start well outside the scene: only the boxes matter here, the exact
     * chords are computed per patch afterwards. */
    double diag = 0;
    for (int a = 0; a < 3; a++)
        diag += (s->whi[a] - s->wlo[a]) * (s->whi[a] - s->wlo[a]);
    diag = sqrt(diag) + 1;
    double t0 = 0;
    for (int a = 0; a < 3; a++) {
        double c = 0.5 * (s->wlo[a] + s->whi[a]);
        t0 += (c - o[a]) * d[a];
    }
    struct RTCRayHit rh;
    memset(&rh, 0, sizeof rh);
    rh.ray.org_x = (float)(o[0] + (t0 - diag) * d[0]);
    rh.ray.org_y = (float)(o[1] + (t0 - diag) * d[1]);
    rh.ray.org_z = (float)(o[2] + (t0 - diag) * d[2]);
    rh.ray.dir_x = (float)d[0];
    rh.ray.dir_y = (float)d[1];
    rh.ray.dir_z = (float)d[2];
    rh.ray.tnear = 0;
    rh.ray.tfar = INFINITY;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(s->rtc, &h.ctx, &rh);
    qsort(list, (size_t)h.n, sizeof *list, sc__int_cmp);
    int m = 0;
    for (int x = 0; x < h.n; x++)
        if (!m || list[m - 1] != list[x])
            list[m++] = list[x];
    return m;
#else
    (void)o, (void)d;
    return 0;
#endif
}

/* Measured (tests/bench/bench_scene.c): for 2 patches testing each costs
 * 0.06 us a ray against Embree's 0.10; for 100, 2.0 us against 0.10. */
#define SC__EMBREE_FROM 8

static int sc__use_embree(const sc_scene *s, sc_ray_setup setup)
{
    return setup == SC_RAY_SETUP_EMBREE ||
           (setup == SC_RAY_SETUP_AUTO && s->n >= SC__EMBREE_FROM && sc_scene_have_embree());
}

sc_context *sc__scene_context(const sc_scene *s) { return s->ctx; }

sc_status sc__scene_ray_setup(const sc_scene *s, sc_ray_setup setup, const char *what,
                              int *embree)
{
    *embree = sc__use_embree(s, setup);
    if (setup == SC_RAY_SETUP_EMBREE && !sc_scene_have_embree())
        return sc__fail(s->ctx, SC_UNSUPPORTED,
                        "%s: built without Embree (-DSPLINECAST_WITH_EMBREE=OFF); use the plain "
                        "ray set-up", what);
#ifdef SPLINECAST_HAVE_EMBREE
    if (*embree)
        return sc__rtc_build((sc_scene *)s);
#endif
    return SC_OK;
}

size_t sc__scene_chords(const sc_scene *s, int embree, const double o[3], const double d[3],
                        double smin, int *list, sc_scene_interval *out, size_t cap)
{
    double dn = sqrt(sc__dot3(d, d));
    double du[3] = {d[0] / dn, d[1] / dn, d[2] / dn};
    int m = sc__candidates(s, embree, o, du, list);
    size_t n = 0;
    for (int c = 0; c < m; c++) {
        sc__ray r;
        if (sc__ray_setup(s->patches[list[c]], o, d, smin, &r) != 1)
            continue;
        if (n < cap && out) {
            out[n].patch = list[c];
            out[n].s0 = r.sa;
            out[n].s1 = r.sb;
        }
        n++;
    }
    if (out) /* (stable for equal entries: the candidates are in index order) */
        for (size_t i = 1; i < (n < cap ? n : cap); i++) {
            sc_scene_interval v = out[i];
            size_t j = i;
            for (; j > 0 && out[j - 1].s0 > v.s0; j--)
                out[j] = out[j - 1];
            out[j] = v;
        }
    return n;
}

sc_status sc_scene_ray_intervals(const sc_scene *s, const double o[3], const double d[3], double smin,
                                 sc_ray_setup setup, sc_scene_interval *out, size_t cap,
                                 size_t *count)
{
    if (!s || !o || !d || !count)
        return sc__fail(s ? s->ctx : NULL, SC_INVALID_ARGUMENT, "scene intervals: NULL argument");
    *count = 0;
    int embree;
    sc_status st = sc__scene_ray_setup(s, setup, "scene intervals", &embree);
    if (st != SC_OK)
        return st;
    /* one call a ray: no allocation unless the scene is large */
    int small[256], *list = small;
    if (s->n > 256 && !(list = sc__alloc(s->ctx, sizeof *list * (size_t)s->n)))
        return SC_OUT_OF_MEMORY;
    size_t n = sc__scene_chords(s, embree, o, d, smin, list, out, cap);
    if (list != small)
        sc__free(s->ctx, list);
    *count = n;
    if (n > cap)
        return sc__fail(s->ctx, SC_RANGE, "scene intervals: %zu do not fit in %zu", n, cap);
    return SC_OK;
}

/* ---------------------------------------------------------------------
 * Render
 * --------------------------------------------------------------------- */

typedef struct sc__scene_job {
    const sc_scene *s;
    const sc_camera *cam;
    const sc_render_opts *opts;
    sc_image *img;
    int embree;
    sc__hit_rule rule;
    sc__light light;
    int *lists; /* a candidate list of s->n patches per worker */
} sc__scene_job;

/* Whether an extremum has been taken for this pixel yet. */
static int sc__ext_taken(double ext_s)
{
    return ext_s < INFINITY;
}

/* One row of pixels; list is the worker's own candidate buffer. */
static sc_status sc__scene_row(void *p, size_t task, int worker)
{
    sc__scene_job *job = p;
    const sc_scene *s = job->s;
    sc_image *img = job->img;
    const sc_render_opts *opts = job->opts;
    int *list = job->lists + (size_t)worker * (size_t)s->n;
    int row = (int)task;
    for (int col = 0; col < img->w; col++) {
        size_t px = (size_t)row * img->w + col;
        double o[3], d[3], smin;
        sc_camera_pixel_ray(job->cam, col, row, o, d, &smin);
        int m = sc__candidates(s, job->embree, o, d, list);
        double tau = 0, best = INFINITY, normal[3] = {0, 0, 0};
        double ext = 0, ext_s = INFINITY;
        int inside = 0, hit = 0;
        const double es = opts->extremum == SC_EXTREMUM_MIN ? -1.0 : 1.0;
        for (int c = 0; c < m; c++) {
            const sc_volume *vol = s->patches[list[c]];
            sc__ray r;
            if (sc__ray_setup(vol, o, d, smin, &r) != 1)
                continue;
            inside = 1;
            sc__trace_out t = {0};
            sc__trace(vol, &r, opts->shading ? &job->rule : NULL, (int)opts->extremum, NULL,
                      &t);
            tau += t.tau;
            /* the extremum over the patches the ray meets, each
             * patch's own q (as the iso-surface is each patch's) */
            if (opts->extremum &&
                (!sc__ext_taken(ext_s) || es * t.ext > es * ext ||
                 (t.ext == ext && t.ext_s < ext_s))) {
                ext = t.ext;
                ext_s = t.ext_s;
            }
            if (t.hit && t.s < best) {
                best = t.s;
                memcpy(normal, t.normal, sizeof normal);
                hit = 1;
            }
        }
        img->tau[px] = tau;
        img->alpha[px] = inside ? 1.0 : 0.0;
        if (opts->shading) {
            img->z[px] = hit ? best : INFINITY;
            memcpy(img->normal + 3 * px, normal, sizeof normal);
            img->shade[px] = hit ? sc__light_shade(&job->light, normal, d) : 0.0;
        }
        if (opts->extremum) {
            img->ext[px] = ext;
            img->ext_s[px] = ext_s;
        }
    }
    return SC_OK;
}

sc_status sc_scene_render(const sc_scene *s, const sc_camera *cam, const sc_render_opts *opts,
                          sc_ray_setup setup, sc_image *img)
{
    if (!s || !cam || !img)
        return sc__fail(s ? s->ctx : NULL, SC_INVALID_ARGUMENT, "scene render: NULL argument");
    sc_context *ctx = s->ctx;
    sc_render_opts defaults;
    sc_render_opts_init(&defaults);
    sc_status opts_st = sc__opts_take(ctx, "scene render options", opts, &defaults, sizeof defaults);
    if (opts_st != SC_OK)
        return opts_st;
    opts = &defaults;
    if (img->w != cam->info.width || img->h != cam->info.height)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "scene render: image is %dx%d, camera %dx%d",
                        (int)img->w, (int)img->h, (int)cam->info.width, (int)cam->info.height);
    if (!s->n)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "scene render: the scene is empty");
    for (int p = 0; p < s->n; p++) {
        sc_status st = sc_volume_check_coeffs(s->patches[p]);
        if (st != SC_OK)
            return st;
    }
    int embree;
    sc_status setup_st = sc__scene_ray_setup(s, setup, "scene render", &embree);
    if (setup_st != SC_OK)
        return setup_st;
    sc__scene_job job;
    memset(&job, 0, sizeof job);
    job.s = s;
    job.cam = cam;
    job.opts = opts;
    job.img = img;
    job.embree = embree;
    if (opts->extremum != SC_EXTREMUM_NONE && opts->extremum != SC_EXTREMUM_MAX &&
        opts->extremum != SC_EXTREMUM_MIN)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "scene render: unknown extremum %d",
                        (int)opts->extremum);
    if (opts->shading) {
        if (sc_surface_check(ctx, "scene render", &opts->surface) != SC_OK)
            return SC_INVALID_ARGUMENT;
        sc__hit_rule_make(&opts->surface, &job.rule);
        sc__light_make(&opts->surface, cam, &job.light);
    }
    sc__parallel par = {(size_t)img->h, opts->threads, sc__scene_row, &job, opts->progress,
                        opts->progress_user, "scene render"};
    int workers = sc__parallel_workers(opts->threads, (size_t)img->h);
    if (!(job.lists = sc__calloc(ctx, (size_t)workers * (size_t)s->n, sizeof *job.lists)))
        return SC_OUT_OF_MEMORY;
    sc_status st = sc__parallel_for(ctx, &par);
    sc__free(ctx, job.lists);
    if (st != SC_OK)
        return st;
    img->has_shading = opts->shading != 0;
    img->has_extremum = (int)opts->extremum;
    return SC_OK;
}
