/* test_executor.c -- a host's thread pool in place of the library's: a
 * runner that runs the tasks one after another on the calling thread, and
 * one that gives each its own thread, both give the internal pool's image
 * and store bytes; progress and cancel work through them; a runner that
 * skips its tasks is reported, not trusted.  And the library's own
 * threads, kept by the context between calls: calls of other thread
 * counts, two host threads' calls at once, a fork's child and a call
 * after they have left all give the one-thread image. */
#include "test_list.h"
#include "test_util.h"

#include "splinecast_store.h"

#include <dirent.h>
#include <pthread.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

typedef struct runner {
    int calls;
    size_t tasks;
} runner;

static void run_inline(void *user, size_t count, void (*task)(void *, size_t), void *arg)
{
    runner *r = user;
    r->calls++;
    r->tasks += count;
    for (size_t i = 0; i < count; i++)
        task(arg, i);
}

typedef struct spawn_arg {
    void (*task)(void *, size_t);
    void *arg;
    size_t index;
} spawn_arg;

static void *spawn_main(void *p)
{
    spawn_arg *a = p;
    a->task(a->arg, a->index);
    return NULL;
}

static void run_threads(void *user, size_t count, void (*task)(void *, size_t), void *arg)
{
    runner *r = user;
    r->calls++;
    r->tasks += count;
    pthread_t t[64];
    spawn_arg a[64];
    for (size_t i = 0; i < count && i < 64; i++) {
        a[i] = (spawn_arg){task, arg, i};
        pthread_create(&t[i], NULL, spawn_main, &a[i]);
    }
    for (size_t i = 0; i < count && i < 64; i++)
        pthread_join(t[i], NULL);
}

static void run_nothing(void *user, size_t count, void (*task)(void *, size_t), void *arg)
{
    (void)user, (void)count, (void)task, (void)arg;
}

static int stop_at_second(void *user, double f)
{
    int *calls = user;
    (void)f;
    return ++*calls != 2;
}

void test_host_executor(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 14, 14, 14, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 81);
    /* (150 pixels: several tiles of either render path) */
    sc_camera *cam = test_oblique_camera(ctx, vol, 150, 150);
    sc_image *ref = NULL, *img = NULL;
    CHECK_OK(sc_image_create(ctx, 150, 150, &ref));
    CHECK_OK(sc_image_create(ctx, 150, 150, &img));
    sc_render_opts ro;
    sc_render_opts_init(&ro);
    ro.threads = 3;
    ro.shading = 1;
    CHECK_OK(sc_render(vol, cam, &ro, ref));
    char pref[64], pex[64];
    snprintf(pref, sizeof pref, "executor-ref-%d.scs", (int)getpid());
    snprintf(pex, sizeof pex, "executor-ex-%d.scs", (int)getpid());
    sc_preprocess_opts po;
    sc_preprocess_opts_init(&po);
    po.footprints = SC_FOOTPRINTS_PAGES; /* a page store is what this tests */
    po.threads = 3;
    po.brick = 4;
    CHECK_OK(sc_preprocess(vol, cam, pref, &po));
    size_t nref = 0;
    unsigned char *bref = test_slurp(pref, &nref);

    void (*runs[2])(void *, size_t, void (*)(void *, size_t), void *) = {run_inline, run_threads};
    for (int k = 0; k < 2; k++) {
        runner r = {0, 0};
        sc_executor ex = {&r, runs[k]};
        sc_context_set_executor(ctx, &ex);
        CHECK_OK(sc_render(vol, cam, &ro, img));
        CHECK(test_max_abs_diff(sc_image_tau(img), sc_image_tau(ref), 150 * 150) == 0);
        CHECK(test_max_abs_diff(sc_image_shade(img), sc_image_shade(ref), 150 * 150) == 0);
        CHECK_OK(sc_preprocess(vol, cam, pex, &po));
        size_t n = 0;
        unsigned char *b = test_slurp(pex, &n);
        CHECK(b && n == nref && memcmp(b, bref, n) == 0);
        free(b);
        CHECK(r.calls == 2 && r.tasks == 6); /* 3 workers a call, through the host */
        /* progress and cancel through the host's threads */
        int calls = 0;
        ro.progress = stop_at_second;
        ro.progress_user = &calls;
        const char *msg = NULL;
        CHECK(sc_render(vol, cam, &ro, img) == SC_CANCELLED);
        CHECK(sc_context_error(ctx, &msg) == SC_CANCELLED && strstr(msg, "cancelled"));
        ro.progress = NULL;
        CHECK_OK(sc_render(vol, cam, &ro, img)); /* usable after the cancel */
    }
    /* a runner that runs nothing is caught */
    sc_executor bad = {NULL, run_nothing};
    sc_context_set_executor(ctx, &bad);
    const char *msg = NULL;
    CHECK(sc_render(vol, cam, &ro, img) != SC_OK);
    CHECK(sc_context_error(ctx, &msg) != SC_OK && strstr(msg, "executor"));
    /* back to the library's threads */
    sc_context_set_executor(ctx, NULL);
    CHECK_OK(sc_render(vol, cam, &ro, img));
    CHECK(test_max_abs_diff(sc_image_tau(img), sc_image_tau(ref), 150 * 150) == 0);
    remove(pref);
    remove(pex);
    free(bref);
    sc_image_destroy(ref);
    sc_image_destroy(img);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}

/* The process's threads (Linux: /proc/self/task); -1 where not known. */
static int thread_count(void)
{
#if defined(__linux__)
    DIR *d = opendir("/proc/self/task");
    if (!d)
        return -1;
    int n = 0;
    for (struct dirent *e; (e = readdir(d)) != NULL;)
        n += e->d_name[0] != '.';
    closedir(d);
    return n;
#else
    return -1;
#endif
}

typedef struct host_call {
    sc_context *ctx;
    const sc_volume *vol;
    const sc_camera *cam;
    const double *ref;
    int threads, rounds, bad;
} host_call;

static void *host_renders(void *p)
{
    host_call *h = p;
    sc_image *img = NULL;
    if (sc_image_create(h->ctx, 90, 90, &img) != SC_OK)
        return (h->bad = 1, NULL);
    sc_render_opts ro;
    sc_render_opts_init(&ro);
    ro.threads = h->threads;
    for (int k = 0; k < h->rounds; k++)
        if (sc_render(h->vol, h->cam, &ro, img) != SC_OK ||
            test_max_abs_diff(sc_image_tau(img), h->ref, 90 * 90) != 0)
            h->bad = 1;
    sc_image_destroy(img);
    return NULL;
}

void test_kept_threads(void)
{
    sc_context *ctx = sc_context_create(NULL);
    sc_volume *vol = test_volume(ctx, 12, 12, 12, 4, 4, 4, SC_DOMAIN_VALID, 0, 100, 7);
    sc_camera *cam = test_oblique_camera(ctx, vol, 90, 90);
    sc_image *ref = NULL;
    CHECK_OK(sc_image_create(ctx, 90, 90, &ref));
    sc_render_opts ro;
    sc_render_opts_init(&ro);
    ro.threads = 1;
    CHECK_OK(sc_render(vol, cam, &ro, ref));
    const double *tau = sc_image_tau(ref);
    /* one after another, with more and fewer threads than the last call */
    int counts[] = {3, 2, 4, 2, 1, 3};
    for (int k = 0; k < 6; k++) {
        host_call h = {ctx, vol, cam, tau, counts[k], 2, 0};
        host_renders(&h);
        CHECK(!h.bad);
    }
    /* two host threads at once: one has the kept threads, the other starts
     * its own, or they take turns */
    host_call a = {ctx, vol, cam, tau, 2, 25, 0}, b = {ctx, vol, cam, tau, 3, 25, 0};
    pthread_t ta, tb;
    CHECK(pthread_create(&ta, NULL, host_renders, &a) == 0);
    CHECK(pthread_create(&tb, NULL, host_renders, &b) == 0);
    pthread_join(ta, NULL);
    pthread_join(tb, NULL);
    CHECK(!a.bad && !b.bad);
#if !defined(__SANITIZE_THREAD__) /* (ThreadSanitizer refuses threads after a fork) */
    /* a fork's child has none of its parent's threads: it starts its own
     * (a hang would be the child's alarm) */
    pid_t pid = fork();
    if (pid == 0) {
        alarm(60);
        host_call h = {ctx, vol, cam, tau, 2, 3, 0};
        host_renders(&h);
        _exit(h.bad ? 1 : 0);
    }
    int status = 0;
    CHECK(pid > 0 && waitpid(pid, &status, 0) == pid);
    CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0);
#endif
    /* and the parent's serve it again (new ones, if those had left while
     * the child ran); a call with 4 threads keeps 3, and a second after
     * it they leave (looked for every 0.1 s, for up to 20 s on a loaded
     * machine; the count also has this thread, any of a sanitizer's own,
     * and those of earlier tests' contexts, which can only leave too),
     * and the next call starts them again */
    host_call h = {ctx, vol, cam, tau, 4, 1, 0};
    host_renders(&h);
    CHECK(!h.bad);
    int kept = thread_count(), left = kept;
    for (int k = 0; k < 200 && kept != -1 && left > kept - 3; k++) {
        struct timespec pause = {0, 100000000};
        nanosleep(&pause, NULL);
        left = thread_count();
    }
    CHECK(kept == -1 || (kept >= 4 && left <= kept - 3));
    host_renders(&h);
    CHECK(!h.bad);
    sc_image_destroy(ref);
    sc_camera_destroy(cam);
    sc_volume_destroy(vol);
    sc_context_destroy(ctx);
}
