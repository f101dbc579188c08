/* test_oom.c -- the out-of-memory sweep (SQLite's test_malloc way): an
 * allocator that fails the N-th allocation, for N = 1, 2, ... until a run
 * needs no failure, over every entry point that allocates.  Each failure
 * must return SC_OUT_OF_MEMORY with a message, leave the objects it was
 * given usable (the same call succeeds once memory is back), leave no
 * file behind, and leak nothing: allocations equal frees after destroy. */
#include "test_list.h"
#include "test_util.h"

#include "splinecast_image.h"
#ifdef SPLINECAST_HAVE_SCENES
#include "splinecast_scene.h"
#endif
#include "splinecast_session.h"
#include "splinecast_store.h"

#include <pthread.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* Every file of the sweep goes here, so that other tests running at the
 * same time do not change what it counts. */
static char oom_dir[64];

typedef struct oom {
    pthread_mutex_t lock;
    long count, fail_at, live, failed; /* fail_at 0: never */
} oom;

static void *oom_alloc(void *user, size_t n)
{
    oom *o = user;
    pthread_mutex_lock(&o->lock);
    long k = ++o->count;
    int fail = o->fail_at && k == o->fail_at;
    if (fail)
        o->failed++;
    pthread_mutex_unlock(&o->lock);
    if (fail)
        return NULL;
    void *p = malloc(n);
    if (p) {
        pthread_mutex_lock(&o->lock);
        o->live++;
        pthread_mutex_unlock(&o->lock);
    }
    return p;
}

static void oom_free(void *user, void *p)
{
    oom *o = user;
    if (!p)
        return;
    pthread_mutex_lock(&o->lock);
    o->live--;
    pthread_mutex_unlock(&o->lock);
    free(p);
}

/* One scenario: objects made with the context; a step that may fail;
 * then, with memory back, the same step again (it must succeed). */
typedef struct oom_case oom_case;
struct oom_case {
    const char *name;
    sc_status (*setup)(oom_case *c, sc_context *ctx); /* never fails (memory is on) */
    sc_status (*step)(oom_case *c);                   /* fails under the sweep */
    sc_volume *vol;
    sc_camera *cam;
    sc_image *img;
    sc_store *store;
    sc_session *ses;
#ifdef SPLINECAST_HAVE_SCENES
    sc_scene *scene;
    sc_scene_store *sstore;
    sc_scene_session *sses;
#endif
    sc_context *ctx;
    char path[96], spath[96], exr[96], png[96], part[2][96];
};

static void oom_teardown(oom_case *c)
{
#ifdef SPLINECAST_HAVE_SCENES
    sc_scene_session_destroy(c->sses);
    sc_scene_store_close(c->sstore);
    sc_scene_destroy(c->scene);
    c->sses = NULL, c->sstore = NULL, c->scene = NULL;
#endif
    sc_session_destroy(c->ses);
    sc_store_close(c->store);
    sc_image_destroy(c->img);
    sc_camera_destroy(c->cam);
    sc_volume_destroy(c->vol);
    c->ses = NULL, c->store = NULL, c->img = NULL, c->cam = NULL, c->vol = NULL;
}

/* The volume, an oblique camera (an axis one with `axis`: its store then
 * serves the other axis views), an image and the file names. */
static sc_status view_setup(oom_case *c, sc_context *ctx, int axis)
{
    c->ctx = ctx;
    snprintf(c->exr, sizeof c->exr, "%s/image.exr", oom_dir);
    snprintf(c->png, sizeof c->png, "%s/image.png", oom_dir);
    c->vol = test_volume(ctx, 10, 10, 10, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 91);
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, 24, 24);
    if (!axis)
        cd.dir[0] = 1, cd.dir[1] = 2, cd.dir[2] = 3;
    sc_status st = sc_camera_create(ctx, &cd, c->vol, &c->cam);
    if (st == SC_OK)
        st = sc_image_create(ctx, 24, 24, &c->img);
    snprintf(c->path, sizeof c->path, "%s/%s.scs", oom_dir, c->name);
    snprintf(c->spath, sizeof c->spath, "%s/%s.sss", oom_dir, c->name);
    return st;
}

static sc_status base_setup(oom_case *c, sc_context *ctx) { return view_setup(c, ctx, 0); }

/* Page stores, or table stores with a coarse table (4 nodes a pixel:
 * the paths are the same as the default's, the sweep stays fast). */
static sc_preprocess_opts oom_store_opts(int table)
{
    sc_preprocess_opts po;
    sc_preprocess_opts_init(&po);
    po.footprints = table ? SC_FOOTPRINTS_TABLE : SC_FOOTPRINTS_PAGES;
    po.table_nodes = 4;
    return po;
}

static sc_status store_setup_kind(oom_case *c, sc_context *ctx, int axis, int table)
{
    sc_status st = view_setup(c, ctx, axis);
    sc_preprocess_opts po = oom_store_opts(table);
    if (st == SC_OK)
        st = sc_preprocess(c->vol, c->cam, c->path, &po);
    return st;
}

static sc_status store_setup_view(oom_case *c, sc_context *ctx, int axis)
{
    return store_setup_kind(c, ctx, axis, 0);
}

static sc_status table_session_setup(oom_case *c, sc_context *ctx)
{
    sc_status st = store_setup_kind(c, ctx, 0, 1);
    if (st == SC_OK)
        st = sc_store_open(ctx, c->path, NULL, &c->store);
    if (st == SC_OK)
        st = sc_session_create(ctx, c->store, sc_volume_coeffs(c->vol), NULL, &c->ses);
    return st;
}

static sc_status store_setup(oom_case *c, sc_context *ctx) { return store_setup_view(c, ctx, 0); }
static sc_status store_setup_table(oom_case *c, sc_context *ctx)
{
    return store_setup_kind(c, ctx, 0, 1);
}

static sc_status session_setup_view(oom_case *c, sc_context *ctx, int axis)
{
    sc_status st = store_setup_view(c, ctx, axis);
    if (st == SC_OK)
        st = sc_store_open(ctx, c->path, NULL, &c->store);
    sc_volume_desc vd;
    sc_volume_get_desc(c->vol, &vd);
    if (st == SC_OK)
        st = sc_session_create(ctx, c->store, vd.coeffs, NULL, &c->ses);
    return st;
}

static sc_status session_setup(oom_case *c, sc_context *ctx)
{
    return session_setup_view(c, ctx, 0);
}

static sc_status storeless_setup(oom_case *c, sc_context *ctx)
{
    sc_status st = base_setup(c, ctx);
    sc_session_opts so;
    sc_session_opts_init(&so);
    so.shading = 1;
    so.table_nodes = 4; /* a coarse footprint table: interior and boundary paths */
    if (st == SC_OK)
        st = sc_session_create_storeless(ctx, c->vol, c->cam, &so, &c->ses);
    return st;
}

#ifdef SPLINECAST_HAVE_SCENES
static sc_status scene_setup(oom_case *c, sc_context *ctx)
{
    sc_status st = base_setup(c, ctx);
    if (st == SC_OK)
        st = sc_scene_create(ctx, &c->scene);
    for (int p = 0; p < 2 && st == SC_OK; p++) {
        sc_volume_desc vd;
        sc_volume_get_desc(c->vol, &vd);
        vd.placement[3] = 4.0 * p;
        st = sc_scene_add_patch(c->scene, &vd, NULL);
    }
    if (st == SC_OK) {
        sc_camera_destroy(c->cam);
        c->cam = NULL;
        sc_camera_desc cd;
        sc_camera_desc_init(&cd, 24, 24);
        cd.dir[0] = 1, cd.dir[1] = 2, cd.dir[2] = 3;
        st = sc_scene_camera(c->scene, &cd, &c->cam);
    }
    return st;
}

static sc_status scene_store_setup(oom_case *c, sc_context *ctx)
{
    sc_status st = scene_setup(c, ctx);
    sc_preprocess_opts po = oom_store_opts(0);
    if (st == SC_OK)
        st = sc_scene_preprocess(c->scene, c->cam, c->spath, &po);
    return st;
}

static sc_status scene_session_setup(oom_case *c, sc_context *ctx)
{
    sc_status st = scene_store_setup(c, ctx);
    if (st == SC_OK)
        st = sc_scene_store_open(ctx, c->spath, NULL, &c->sstore);
    if (st == SC_OK)
        st = sc_scene_session_create(ctx, c->sstore, c->scene, NULL, &c->sses);
    return st;
}

#endif

static sc_status step_render(oom_case *c)
{
    sc_render_opts ro;
    sc_render_opts_init(&ro);
    ro.threads = 2;
    ro.shading = 1;
    ro.extremum = SC_EXTREMUM_MAX;
    return sc_render(c->vol, c->cam, &ro, c->img);
}
static sc_status step_preprocess(oom_case *c)
{
    sc_preprocess_opts po;
    sc_preprocess_opts_init(&po);
    po.footprints = SC_FOOTPRINTS_PAGES; /* a page store is what this tests */
    po.threads = 2;
    return sc_preprocess(c->vol, c->cam, c->path, &po);
}
static sc_status step_table_preprocess(oom_case *c)
{
    sc_preprocess_opts po = oom_store_opts(1);
    return sc_preprocess(c->vol, c->cam, c->path, &po);
}
static sc_status step_store_open_render(oom_case *c)
{
    sc_volume_desc vd;
    sc_volume_get_desc(c->vol, &vd);
    sc_store *s = NULL;
    sc_status st = sc_store_open(c->ctx, c->path, NULL, &s);
    if (st == SC_OK)
        st = sc_store_render(s, vd.coeffs, 2, c->img);
    sc_store_close(s);
    return st;
}
/* Two parts of the page store (shards 1/2 and 2/2); with manifest, a
 * manifest of them at path. */
static sc_status parts_setup_kind(oom_case *c, sc_context *ctx, int manifest)
{
    sc_status st = view_setup(c, ctx, 0);
    sc_preprocess_opts po = oom_store_opts(0);
    po.shard_count = 2;
    for (int k = 0; k < 2 && st == SC_OK; k++) {
        snprintf(c->part[k], sizeof c->part[k], "%s/%s.part%d", oom_dir, c->name, k + 1);
        po.shard_index = k + 1;
        st = sc_preprocess(c->vol, c->cam, c->part[k], &po);
    }
    if (st == SC_OK && manifest) {
        const char *parts[2] = {c->part[0], c->part[1]};
        sc_store_merge_opts mo;
        sc_store_merge_opts_init(&mo);
        mo.manifest = 1;
        st = sc_store_merge(ctx, parts, 2, c->path, &mo);
    }
    return st;
}
static sc_status parts_setup(oom_case *c, sc_context *ctx) { return parts_setup_kind(c, ctx, 0); }
static sc_status manifest_setup(oom_case *c, sc_context *ctx)
{
    return parts_setup_kind(c, ctx, 1);
}
static sc_status step_merge(oom_case *c)
{
    const char *parts[2] = {c->part[0], c->part[1]};
    return sc_store_merge(c->ctx, parts, 2, c->path, NULL);
}

static sc_status step_session_create(oom_case *c)
{
    sc_volume_desc vd;
    sc_volume_get_desc(c->vol, &vd);
    sc_session *s = NULL;
    sc_session_opts so;
    sc_session_opts_init(&so);
    so.shading = 1;
    sc_status st = sc_session_create(c->ctx, c->store, vd.coeffs, &so, &s);
    sc_session_destroy(s);
    return st;
}
static sc_status step_session_edit(oom_case *c)
{
    sc_edit e[2] = {{SC_EDIT_ADD, 5, 5, 5, 3.0}, {SC_EDIT_SET, 4, 6, 5, 7.0}};
    sc_rect dirty;
    return sc_session_edit(c->ses, e, 2, &dirty);
}
static sc_status step_session_brush(oom_case *c)
{
    sc_brush b = {SC_BRUSH_SMOOTH, {6, 6, 6}, 2.5, 0.5};
    sc_rect dirty;
    sc_status st = sc_session_brush(c->ses, &b, &dirty);
    if (st == SC_OK)
        st = sc_session_image(c->ses, c->img);
    return st;
}
/* A brush recorded for undo, then undone: the image as before. */
static sc_status history_setup(oom_case *c, sc_context *ctx)
{
    sc_status st = storeless_setup(c, ctx);
    if (st == SC_OK)
        st = sc_session_set_history(c->ses, (size_t)1 << 20);
    return st;
}
static sc_status step_brush_undo(oom_case *c)
{
    sc_brush b = {SC_BRUSH_ADD, {6, 6, 6}, 2.5, 20};
    sc_status st = sc_session_brush(c->ses, &b, NULL);
    if (st == SC_OK)
        st = sc_session_undo(c->ses, NULL); /* recorded whenever the brush held */
    return st;
}
/* An axis view's store serves the other five through the symmetry rule. */
static sc_status axis_session_setup(oom_case *c, sc_context *ctx)
{
    return session_setup_view(c, ctx, 1);
}

static sc_status step_add_view(oom_case *c)
{
    sc_view_map m;
    sc_status st = sc_store_map_axis(c->store, "-x", &m);
    int index;
    if (st == SC_OK)
        st = sc_session_add_view(c->ses, c->store, &m, &index);
    if (st == SC_OK)
        st = sc_session_add_camera(c->ses, c->cam, &index);
    sc_edit e = {SC_EDIT_ADD, 5, 5, 5, 3.0};
    sc_rect dirty;
    if (st == SC_OK)
        st = sc_session_edit(c->ses, &e, 1, &dirty);
    return st;
}
#ifdef SPLINECAST_HAVE_SCENES
static sc_status step_scene_render(oom_case *c)
{
    sc_render_opts ro;
    sc_render_opts_init(&ro);
    ro.threads = 2;
    ro.shading = 1;
    return sc_scene_render(c->scene, c->cam, &ro, SC_RAY_SETUP_AUTO, c->img);
}
static sc_status step_scene_preprocess(oom_case *c)
{
    sc_preprocess_opts po = oom_store_opts(1);
    return sc_scene_preprocess(c->scene, c->cam, c->spath, &po);
}
static sc_status step_scene_session_create(oom_case *c)
{
    sc_scene_session *s = NULL;
    sc_status st = sc_scene_session_create(c->ctx, c->sstore, c->scene, NULL,
                                           &s);
    sc_scene_session_destroy(s);
    return st;
}
/* In colour: the two patches overlap (domains [3, 10] and [7, 14] in
 * x), so the grouped path allocates too. */
static const double oom_tq[2] = {0, 100}, oom_trgb[6] = {1, 0, 0, 0, 0, 1};
static const sc_transfer oom_tf = {2, oom_tq, oom_trgb, 1.0};

static sc_color_opts oom_color_opts(void)
{
    sc_color_opts o;
    sc_color_opts_init(&o);
    o.transfer = &oom_tf;
    o.sigma = 0.01;
    o.threads = 2;
    return o;
}

static sc_status step_scene_color_render(oom_case *c)
{
    sc_color_opts o = oom_color_opts();
    double rgba[24 * 24 * 4], err[24 * 24];
    return sc_scene_render_color(c->scene, c->cam, &o, SC_RAY_SETUP_AUTO, rgba, err);
}
static sc_status step_scene_session_color(oom_case *c)
{
    sc_color_opts o = oom_color_opts();
    sc_status st = sc_scene_session_set_color(c->sses, &o);
    sc_brush b = {SC_BRUSH_ADD, {8, 6, 6}, 3.0, 2.0};
    if (st == SC_OK)
        st = sc_scene_session_brush(c->sses, &b, NULL);
    double rgba[24 * 24 * 4];
    if (st == SC_OK)
        st = sc_scene_session_color(c->sses, NULL, rgba, NULL);
    return st;
}
/* A scene of one patch emitting its colour volume (the volume's own
 * coefficients as each channel), a storeless session that copies it, set
 * in colour without a transfer function, a brush, a read. */
static sc_status step_scene_session_patch_colors(oom_case *c)
{
    sc_scene *s = NULL;
    sc_scene_session *ss = NULL;
    sc_volume_desc vd;
    sc_volume_get_desc(c->vol, &vd);
    const double *rgb[3] = {vd.coeffs, vd.coeffs, vd.coeffs};
    sc_status st = sc_scene_create(c->ctx, &s);
    if (st == SC_OK)
        st = sc_scene_add_patch(s, &vd, NULL);
    if (st == SC_OK)
        st = sc_scene_set_patch_color(s, 0, rgb);
    if (st == SC_OK)
        st = sc_scene_session_create_storeless(c->ctx, s, c->cam, NULL, &ss);
    sc_color_opts o = oom_color_opts();
    o.transfer = NULL;
    if (st == SC_OK)
        st = sc_scene_session_set_color(ss, &o);
    sc_brush b = {SC_BRUSH_ADD, {8, 6, 6}, 3.0, 2.0};
    if (st == SC_OK)
        st = sc_scene_session_brush(ss, &b, NULL);
    double rgba[24 * 24 * 4];
    if (st == SC_OK)
        st = sc_scene_session_color(ss, NULL, rgba, NULL);
    sc_scene_session_destroy(ss);
    sc_scene_destroy(s);
    return st;
}
static sc_status step_scene_session_brush(oom_case *c)
{
    sc_brush b = {SC_BRUSH_ADD, {7, 6, 6}, 3.0, 2.0};
    sc_rect dirty;
    sc_scene_edit e = {SC_EDIT_ADD, 1, 5, 5, 5, 1.0};
    sc_status st = sc_scene_session_brush(c->sses, &b, &dirty);
    if (st == SC_OK)
        st = sc_scene_session_edit(c->sses, &e, 1, &dirty);
    return st;
}
#endif
static sc_status step_image_files(oom_case *c)
{
    sc_status st = step_render(c);
    if (st == SC_OK)
        st = sc_image_write_exr(c->ctx, c->img, c->exr, NULL);
    if (st == SC_OK)
        st = sc_image_write_png(c->ctx, c->img, c->png, NULL);
    return st;
}

static void oom_run(oom_case *c)
{
    oom o;
    memset(&o, 0, sizeof o);
    pthread_mutex_init(&o.lock, NULL);
    sc_allocator a = {oom_alloc, oom_free, &o};
    int entries = test_dir_entries(oom_dir);
    long n;
    int done = 0;
    /* SC_OOM_STEP=k fails every k-th allocation number only (a quicker
     * sweep, for the sanitizer's runs of the suite under each kernel path;
     * the full sweep runs once there too) */
    const char *step_env = getenv("SC_OOM_STEP");
    long step = step_env && atol(step_env) > 0 ? atol(step_env) : 1;
    for (n = 1; !done && n < 100000; n += step) {
        o.count = 0, o.fail_at = 0, o.failed = 0;
        sc_context *ctx = sc_context_create(&a);
        CHECK(ctx != NULL);
        if (!ctx)
            break;
        if (c->setup(c, ctx) != SC_OK) {
            fprintf(stderr, "oom %s: setup failed with memory on\n", c->name);
            CHECK(0);
            oom_teardown(c);
            sc_context_destroy(ctx);
            break;
        }
        const char *msg;
        sc_context_error(ctx, &msg); /* a clean record for the step */
        o.count = 0;
        o.fail_at = n;
        sc_status st = c->step(c);
        o.fail_at = 0;
        if (!o.failed) {
            CHECK_OK(st);
            done = 1;
        } else if (st == SC_OK) {
            /* a failure the call recovered from (a retry, a smaller
             * buffer): fine, as long as the result stands */
        } else {
            sc_status got = sc_context_error(ctx, &msg);
            if (st != SC_OUT_OF_MEMORY || got != SC_OUT_OF_MEMORY || !msg || !*msg) {
                fprintf(stderr, "oom %s: allocation %ld failed: returned %s, context %s '%s'\n",
                        c->name, n, sc_status_string(st), sc_status_string(got), msg ? msg : "");
                CHECK(0);
            }
            /* the objects stay usable: the same step succeeds now */
            sc_status again = c->step(c);
            if (again != SC_OK) {
                sc_context_error(ctx, &msg);
                fprintf(stderr, "oom %s: after allocation %ld failed, the retry got %s: %s\n",
                        c->name, n, sc_status_string(again), msg);
                CHECK(0);
            }
        }
        oom_teardown(c);
        sc_context_destroy(ctx);
        if (o.live != 0) {
            fprintf(stderr, "oom %s: allocation %ld failed: %ld allocations leaked\n", c->name,
                    n, o.live);
            CHECK(0);
            o.live = 0;
        }
    }
    CHECK(done);
    remove(c->path);
    remove(c->spath);
    remove(c->exr);
    remove(c->png);
    for (int k = 0; k < 2; k++)
        if (c->part[k][0])
            remove(c->part[k]);
    /* no temporary file left by any failed write */
    CHECK(test_dir_entries(oom_dir) == entries);
    if (getenv("SC_OOM_VERBOSE"))
        printf("oom %s: %ld allocations swept\n", c->name, n - step);
    pthread_mutex_destroy(&o.lock);
}

void test_out_of_memory_sweep(void)
{
    static const struct {
        const char *name;
        sc_status (*setup)(oom_case *c, sc_context *ctx);
        sc_status (*step)(oom_case *c);
    } cases[] = {
        {"render", base_setup, step_render},
        {"image_files", base_setup, step_image_files},
        {"preprocess", base_setup, step_preprocess},
        {"table_preprocess", base_setup, step_table_preprocess},
        {"table_store_open_render", store_setup_table, step_store_open_render},
        {"table_session_edit", table_session_setup, step_session_edit},
        {"table_session_brush", table_session_setup, step_session_brush},
        {"store_open_render", store_setup, step_store_open_render},
        {"merge", parts_setup, step_merge},
        {"manifest_open_render", manifest_setup, step_store_open_render},
        {"session_create", session_setup, step_session_create},
        {"session_edit", session_setup, step_session_edit},
        {"session_brush", session_setup, step_session_brush},
        {"storeless_brush", storeless_setup, step_session_brush},
        {"history_brush_undo", history_setup, step_brush_undo},
        {"multi_view", axis_session_setup, step_add_view},
#ifdef SPLINECAST_HAVE_SCENES
        {"scene_render", scene_setup, step_scene_render},
        {"scene_preprocess", scene_setup, step_scene_preprocess},
        {"scene_session_create", scene_session_setup, step_scene_session_create},
        {"scene_session_brush", scene_session_setup, step_scene_session_brush},
        {"scene_color_render", scene_setup, step_scene_color_render},
        {"scene_session_color", scene_session_setup, step_scene_session_color},
        {"scene_session_patch_colors", scene_setup, step_scene_session_patch_colors},
#endif
    };
    snprintf(oom_dir, sizeof oom_dir, "oom-sweep-%ld", (long)getpid());
    CHECK(mkdir(oom_dir, 0700) == 0);
    const char *only = getenv("SC_OOM_ONLY");
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        if (!only || !strcmp(only, cases[i].name)) {
            oom_case c;
            memset(&c, 0, sizeof c);
            c.name = cases[i].name;
            c.setup = cases[i].setup;
            c.step = cases[i].step;
            oom_run(&c);
        }
    CHECK(rmdir(oom_dir) == 0);
}
