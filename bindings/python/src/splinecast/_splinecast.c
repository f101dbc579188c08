/* _splinecast.c -- the CPython extension under the `splinecast` package.
 *
 * Thin: each type owns one C handle and its own sc_context (errors are
 * read from the context of the object that failed and raised as
 * splinecast.Error with the library's message).  Buffers cross without
 * copies through the buffer protocol: coefficient arrays are borrowed
 * (the object keeps a reference to them), image planes and the session's
 * coefficients are exported as buffers of the C memory.  Long calls run
 * without the GIL.  The Python layer (__init__.py) gives the friendly
 * API on top.
 *
 * Threads: an object whose C counterpart is used by one thread at a time
 * (sessions) takes a lock of its own around every call, so that calls
 * from several threads run one after another.  Objects that may be read
 * concurrently (stores, scenes) count their calls in flight, and what
 * would change them under a reader (close, adding a patch) is refused
 * with an error while any runs.
 *
 * Lifetimes: a buffer over a session's coefficients keeps them alive:
 * close() then only marks the session closed, and the C session (with
 * the stores it reads) is freed when the last such buffer goes. */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include "splinecast.h"
#include "splinecast_color.h"
#include "splinecast_fit.h"
#include "splinecast_samples.h"
#include "splinecast_image.h"
#include "splinecast_session.h"
#include "splinecast_store.h"
#ifdef SPLINECAST_HAVE_SCENES
#include "splinecast_scene.h"
#endif

#include <string.h>

static PyObject *Error;

static PyObject *raise_ctx(sc_context *ctx, sc_status st)
{
    const char *msg = NULL;
    sc_status code = sc_context_error(ctx, &msg);
    if (code == SC_OK)
        code = st;
    PyObject *exc = PyObject_CallFunction(Error, "s", msg ? msg : sc_status_string(st));
    if (exc) {
        PyObject *c = PyLong_FromLong((long)code);
        if (c)
            PyObject_SetAttrString(exc, "status", c);
        Py_XDECREF(c);
        PyErr_SetObject(Error, exc);
        Py_DECREF(exc);
    }
    return NULL;
}

/* ---- progress: a Python callable behind sc_progress_fn ------------ */

/* fn(fraction) is called with the GIL taken again (the library calls
 * back from the thread that released it); it returns False to cancel,
 * anything else to go on.  An exception it raises cancels the call and is
 * raised in place of the library's "cancelled" error; so does Ctrl-C. */
typedef struct py_progress {
    PyObject *fn; /* borrowed for a call, owned by a session */
    PyObject *type, *value, *tb; /* the callback's exception, if any */
} py_progress;

static int py_progress_call(void *user, double fraction)
{
    py_progress *p = user;
    PyGILState_STATE gs = PyGILState_Ensure();
    int go = 0;
    if (!p->type) {
        PyObject *r = PyErr_CheckSignals() ? NULL : PyObject_CallFunction(p->fn, "d", fraction);
        if (!r)
            PyErr_Fetch(&p->type, &p->value, &p->tb);
        else
            go = r != Py_False;
        Py_XDECREF(r);
    }
    PyGILState_Release(gs);
    return go;
}

/* Check a progress argument (None or callable) into p; 0 on error. */
static int py_progress_parse(PyObject *fn, py_progress *p)
{
    memset(p, 0, sizeof *p);
    if (fn == NULL || fn == Py_None)
        return 1;
    if (!PyCallable_Check(fn)) {
        PyErr_SetString(PyExc_TypeError, "progress must be callable or None");
        return 0;
    }
    p->fn = fn;
    return 1;
}

static sc_progress_fn py_progress_fn(const py_progress *p)
{
    return p->fn ? py_progress_call : NULL;
}

/* An object's kept callback replaced by fn (None or callable): 0 on error
 * (the old one stays). */
static int py_progress_replace(py_progress *slot, PyObject *fn)
{
    py_progress p;
    if (!py_progress_parse(fn, &p))
        return 0;
    Py_XINCREF(p.fn);
    Py_XDECREF(slot->fn);
    *slot = p;
    return 1;
}

/* After the call: the callback's exception, raised (1), or 0. */
static int py_progress_raise(py_progress *p)
{
    if (!p->type)
        return 0;
    PyErr_Restore(p->type, p->value, p->tb);
    p->type = p->value = p->tb = NULL;
    return 1;
}

/* raise_ctx, unless the progress callback raised first. */
static PyObject *raise_call(sc_context *ctx, sc_status st, py_progress *p)
{
    if (py_progress_raise(p)) {
        sc_context_error(ctx, NULL); /* the cancel it caused */
        return NULL;
    }
    return raise_ctx(ctx, st);
}

/* ---- guards: one thread at a time in an object -------------------- */

typedef struct guard {
    PyThread_type_lock lock;
    unsigned long owner; /* the thread inside, 0 if none */
} guard;

static int guard_init(guard *g)
{
    g->owner = 0;
    if (!(g->lock = PyThread_allocate_lock())) {
        PyErr_NoMemory();
        return 0;
    }
    return 1;
}

static void guard_free(guard *g)
{
    if (g->lock)
        PyThread_free_lock(g->lock);
    g->lock = NULL;
}

/* Enter: at once if free, else waiting without the GIL (so that the
 * thread inside can take it back and finish).  A call from the thread
 * already inside (a callback) would wait forever: it raises instead. */
static int guard_enter(guard *g)
{
    unsigned long me = PyThread_get_thread_ident();
    if (!g->lock) {
        PyErr_SetString(Error, "the object was not initialised");
        return 0;
    }
    if (g->owner == me) {
        PyErr_SetString(Error, "re-entrant call into an object from the thread using it");
        return 0;
    }
    if (!PyThread_acquire_lock(g->lock, NOWAIT_LOCK)) {
        Py_BEGIN_ALLOW_THREADS
        PyThread_acquire_lock(g->lock, WAIT_LOCK);
        Py_END_ALLOW_THREADS
    }
    g->owner = me;
    return 1;
}

static void guard_leave(guard *g)
{
    g->owner = 0;
    PyThread_release_lock(g->lock);
}

/* A native float64 format: "d", or "d" with a native byte order mark
 * (numpy's memory maps of .npy files say "<d"). */
static int native_double(const char *f)
{
    const uint16_t one = 1;
    int little = *(const unsigned char *)&one == 1;
    if (f && (f[0] == '@' || f[0] == '=' || f[0] == (little ? '<' : '>')))
        f++;
    return f && !strcmp(f, "d");
}

/* A C-contiguous float64 buffer of 3 dims (the caller releases it). */
static int get_coeffs(PyObject *obj, Py_buffer *view, int writable)
{
    if (PyObject_GetBuffer(obj, view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | PyBUF_ND |
                                          (writable ? PyBUF_WRITABLE : 0)) != 0)
        return 0;
    if (view->ndim != 3 || view->itemsize != 8 || !native_double(view->format)) {
        PyBuffer_Release(view);
        PyErr_SetString(PyExc_TypeError,
                        "coefficients must be a C-contiguous float64 array of shape (nu, nv, nw)");
        return 0;
    }
    return 1;
}

/* ---- Plane: a buffer over C memory owned by another object -------- */

typedef struct {
    PyObject_HEAD
    PyObject *owner;
    void *data;
    Py_ssize_t shape[3], strides[3];
    int ndim, readonly;
    void (*released)(PyObject *owner); /* told when the buffer goes, or NULL */
} Plane;

static void Plane_dealloc(Plane *p)
{
    if (p->released && p->owner)
        p->released(p->owner);
    Py_XDECREF(p->owner);
    Py_TYPE(p)->tp_free((PyObject *)p);
}

static int Plane_getbuffer(Plane *p, Py_buffer *view, int flags)
{
    if ((flags & PyBUF_WRITABLE) && p->readonly) {
        PyErr_SetString(PyExc_BufferError, "this plane is read-only");
        view->obj = NULL;
        return -1;
    }
    Py_ssize_t n = 1;
    for (int d = 0; d < p->ndim; d++)
        n *= p->shape[d];
    view->buf = p->data;
    view->obj = (PyObject *)p;
    Py_INCREF(p);
    view->len = n * 8;
    view->readonly = p->readonly;
    view->itemsize = 8;
    view->format = (flags & PyBUF_FORMAT) ? "d" : NULL;
    view->ndim = p->ndim;
    view->shape = (flags & PyBUF_ND) ? p->shape : NULL;
    view->strides = (flags & PyBUF_STRIDES) ? p->strides : NULL;
    view->suboffsets = NULL;
    view->internal = NULL;
    return 0;
}

static PyBufferProcs Plane_as_buffer = {(getbufferproc)Plane_getbuffer, NULL};

static PyTypeObject PlaneType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "splinecast._splinecast.Plane",
    .tp_basicsize = sizeof(Plane),
    .tp_dealloc = (destructor)Plane_dealloc,
    .tp_as_buffer = &Plane_as_buffer,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "A buffer over library memory (numpy.asarray gives a view, no copy).",
};

static PyObject *make_plane(PyObject *owner, void *data, int h, int w, int depth, int readonly)
{
    Plane *p = PyObject_New(Plane, &PlaneType);
    if (!p)
        return NULL;
    Py_INCREF(owner);
    p->owner = owner;
    p->data = data;
    p->readonly = readonly;
    p->released = NULL;
    p->ndim = depth > 1 ? 3 : 2;
    p->shape[0] = h;
    p->shape[1] = w;
    p->shape[2] = depth;
    p->strides[2] = 8;
    p->strides[1] = 8 * (Py_ssize_t)depth;
    p->strides[0] = p->strides[1] * w;
    if (p->ndim == 2) {
        p->strides[1] = 8;
        p->strides[0] = 8 * (Py_ssize_t)w;
    }
    return (PyObject *)p;
}

/* ---- Image ------------------------------------------------------- */

typedef struct {
    PyObject_HEAD
    sc_context *ctx;
    sc_image *img;
    int w, h;
} Image;

static void Image_dealloc(Image *o)
{
    sc_image_destroy(o->img);
    sc_context_destroy(o->ctx);
    Py_TYPE(o)->tp_free((PyObject *)o);
}

static PyTypeObject ImageType;

static Image *image_new(int w, int h)
{
    Image *o = PyObject_New(Image, &ImageType);
    if (!o)
        return NULL;
    o->ctx = sc_context_create(NULL);
    o->img = NULL;
    o->w = w;
    o->h = h;
    if (!o->ctx) {
        Py_DECREF(o);
        return (Image *)PyErr_NoMemory();
    }
    sc_status st = sc_image_create(o->ctx, w, h, &o->img);
    if (st != SC_OK) {
        raise_ctx(o->ctx, st);
        Py_DECREF(o);
        return NULL;
    }
    return o;
}

static PyObject *Image_plane(Image *o, PyObject *arg)
{
    const char *name = PyUnicode_AsUTF8(arg);
    if (!name)
        return NULL;
    if (!strcmp(name, "tau"))
        return make_plane((PyObject *)o, sc_image_tau(o->img), o->h, o->w, 1, 0);
    if (!strcmp(name, "alpha"))
        return make_plane((PyObject *)o, sc_image_alpha(o->img), o->h, o->w, 1, 0);
    if (!strcmp(name, "z"))
        return make_plane((PyObject *)o, sc_image_z(o->img), o->h, o->w, 1, 0);
    if (!strcmp(name, "normal"))
        return make_plane((PyObject *)o, sc_image_normal(o->img), o->h, o->w, 3, 0);
    if (!strcmp(name, "shade"))
        return make_plane((PyObject *)o, sc_image_shade(o->img), o->h, o->w, 1, 0);
    if (!strcmp(name, "extremum"))
        return make_plane((PyObject *)o, sc_image_extremum(o->img), o->h, o->w, 1, 0);
    if (!strcmp(name, "extremum_s"))
        return make_plane((PyObject *)o, sc_image_extremum_s(o->img), o->h, o->w, 1, 0);
    PyErr_Format(PyExc_KeyError,
                 "no image plane '%s' (tau, alpha, z, normal, shade, extremum, extremum_s)", name);
    return NULL;
}

/* A surface from Python: (iso, below, caps, headlight, (lx, ly, lz),
 * ambient, diffuse, specular, shininess, two_sided); the checks are the
 * library's own. */
static int parse_surface(PyObject *obj, sc_surface *sf)
{
    sc_surface_init(sf);
    int below, caps, head, two;
    if (!PyArg_ParseTuple(obj, "dppp(ddd)ddddp;surface: (iso, below, caps, headlight, light, "
                               "ambient, diffuse, specular, shininess, two_sided)",
                          &sf->iso, &below, &caps, &head, &sf->light[0], &sf->light[1],
                          &sf->light[2], &sf->ambient, &sf->diffuse, &sf->specular,
                          &sf->shininess, &two))
        return 0;
    sf->below = below;
    sf->caps = caps;
    sf->headlight = head;
    sf->two_sided = two;
    return 1;
}

/* A display from Python: (sigma, blend, (lo, hi), (r, g, b)). */
static int parse_display(PyObject *args, int skip, sc_display *d, const char **kind,
                         const char **path)
{
    sc_display_init(d);
    if (skip)
        return PyArg_ParseTuple(args, "ssdd(dd)(ddd)", kind, path, &d->sigma, &d->blend,
                                &d->window[0], &d->window[1], &d->color[0], &d->color[1],
                                &d->color[2]);
    return PyArg_ParseTuple(args, "dd(dd)(ddd)", &d->sigma, &d->blend, &d->window[0],
                            &d->window[1], &d->color[0], &d->color[1], &d->color[2]);
}

/* A rectangle's pixel count (0 when empty). */
static size_t rect_pixels(const sc_rect *r)
{
    return r->x1 > r->x0 && r->y1 > r->y0 ? (size_t)(r->x1 - r->x0) * (size_t)(r->y1 - r->y0)
                                          : 0;
}

/* Two new bytes objects of na and nb bytes; 0 (neither kept) on failure. */
static int new_bytes_pair(size_t na, size_t nb, PyObject **a, PyObject **b)
{
    *a = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)na);
    *b = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)nb);
    if (*a && *b)
        return 1;
    Py_XDECREF(*a);
    Py_XDECREF(*b);
    return 0;
}

static PyObject *Image_derive(Image *o, PyObject *args)
{
    sc_display d;
    if (!parse_display(args, 0, &d, NULL, NULL))
        return NULL;
    size_t n = (size_t)o->w * o->h;
    PyObject *T = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)(n * 4));
    PyObject *Y = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)(n * 4));
    PyObject *rgb = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)(n * 12));
    if (!T || !Y || !rgb) {
        Py_XDECREF(T);
        Py_XDECREF(Y);
        Py_XDECREF(rgb);
        return NULL;
    }
    sc_image_display(o->img, &d, (float *)PyBytes_AS_STRING(T), (float *)PyBytes_AS_STRING(Y),
                     (float *)PyBytes_AS_STRING(rgb));
    return Py_BuildValue("(NNN)", T, Y, rgb);
}

/* display_planes((x0, y0, x1, y1), sigma, (lo, hi)) -> (Y, S) float64
 * bytes of the rectangle (sc_image_display_planes). */
static PyObject *Image_display_planes(Image *o, PyObject *args)
{
    sc_rect r;
    sc_display d;
    sc_display_init(&d);
    if (!PyArg_ParseTuple(args, "(iiii)d(dd)", &r.x0, &r.y0, &r.x1, &r.y1, &d.sigma,
                          &d.window[0], &d.window[1]))
        return NULL;
    size_t n = rect_pixels(&r);
    PyObject *Y, *S;
    if (!new_bytes_pair(n * 8, n * 8, &Y, &S))
        return NULL;
    sc_status st = sc_image_display_planes(o->img, &d, &r, (double *)PyBytes_AS_STRING(Y),
                                           (double *)PyBytes_AS_STRING(S));
    if (st != SC_OK) {
        Py_DECREF(Y);
        Py_DECREF(S);
        return raise_ctx(o->ctx, st);
    }
    return Py_BuildValue("(NN)", Y, S);
}

static PyObject *Image_write(Image *o, PyObject *args)
{
    const char *kind, *path;
    sc_display d;
    if (!parse_display(args, 1, &d, &kind, &path))
        return NULL;
    sc_status st;
    Py_BEGIN_ALLOW_THREADS
    st = !strcmp(kind, "exr") ? sc_image_write_exr(o->ctx, o->img, path, &d)
                              : sc_image_write_png(o->ctx, o->img, path, &d);
    Py_END_ALLOW_THREADS
    if (st != SC_OK)
        return raise_ctx(o->ctx, st);
    Py_RETURN_NONE;
}

static PyObject *Image_has_extremum(Image *o, PyObject *unused)
{
    (void)unused;
    return PyLong_FromLong(sc_image_has_extremum(o->img));
}

static PyObject *Image_has_shading(Image *o, PyObject *unused)
{
    (void)unused;
    return PyBool_FromLong(sc_image_has_shading(o->img));
}

static PyMethodDef Image_methods[] = {
    {"plane", (PyCFunction)Image_plane, METH_O, "plane(name) -> buffer over that plane"},
    {"derive", (PyCFunction)Image_derive, METH_VARARGS, "derive(sigma, blend) -> (T, Y, rgb) bytes"},
    {"write", (PyCFunction)Image_write, METH_VARARGS, "write(kind, path, sigma, blend)"},
    {"display_planes", (PyCFunction)Image_display_planes, METH_VARARGS,
     "display_planes(rect, sigma, window) -> (Y, S) float64 bytes of the rectangle"},
    {"has_shading", (PyCFunction)Image_has_shading, METH_NOARGS, "whether z/normal/shade are set"},
    {"has_extremum", (PyCFunction)Image_has_extremum, METH_NOARGS,
     "1 (maximum), -1 (minimum) or 0: what the extremum planes hold"},
    {NULL, NULL, 0, NULL}};

static PyTypeObject ImageType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "splinecast._splinecast.Image",
    .tp_basicsize = sizeof(Image),
    .tp_dealloc = (destructor)Image_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_methods = Image_methods,
};

/* ---- Volume ------------------------------------------------------ */

typedef struct {
    PyObject_HEAD
    sc_context *ctx;
    sc_volume *vol;
    Py_buffer buf; /* the borrowed coefficients */
    int has_buf;
} Volume;

static void Volume_dealloc(Volume *o)
{
    sc_volume_destroy(o->vol);
    if (o->has_buf)
        PyBuffer_Release(&o->buf);
    sc_context_destroy(o->ctx);
    Py_TYPE(o)->tp_free((PyObject *)o);
}

static int Volume_init(Volume *o, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"coeffs", "order", "domain", "placement", NULL};
    PyObject *coeffs, *placement = Py_None;
    int o0, o1, o2, domain;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O(iii)i|O", kwlist, &coeffs, &o0, &o1, &o2,
                                     &domain, &placement))
        return -1;
    if (o->ctx) { /* a second __init__ would free what other threads use */
        PyErr_SetString(Error, "a Volume is initialised once");
        return -1;
    }
    if (!(o->ctx = sc_context_create(NULL))) {
        PyErr_NoMemory();
        return -1;
    }
    if (!get_coeffs(coeffs, &o->buf, 0))
        return -1;
    o->has_buf = 1;
    sc_volume_desc d;
    sc_volume_desc_init(&d);
    for (int a = 0; a < 3; a++)
        d.dims[a] = (int32_t)o->buf.shape[a];
    d.order[0] = o0, d.order[1] = o1, d.order[2] = o2;
    d.domain = (sc_domain)domain;
    if (placement != Py_None) {
        PyObject *seq = PySequence_Fast(placement, "placement must be 12 numbers");
        if (!seq)
            return -1;
        if (PySequence_Fast_GET_SIZE(seq) != 12) {
            Py_DECREF(seq);
            PyErr_SetString(PyExc_ValueError, "placement must be 12 numbers (row-major [A|b])");
            return -1;
        }
        for (int k = 0; k < 12; k++)
            d.placement[k] = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(seq, k));
        Py_DECREF(seq);
        if (PyErr_Occurred())
            return -1;
    }
    d.coeffs = o->buf.buf;
    d.copy_coeffs = 0;
    sc_status st = sc_volume_create(o->ctx, &d, &o->vol);
    if (st != SC_OK) {
        raise_ctx(o->ctx, st);
        return -1;
    }
    return 0;
}

static PyObject *Volume_eval(Volume *o, PyObject *args)
{
    double p[3];
    if (!PyArg_ParseTuple(args, "(ddd)", &p[0], &p[1], &p[2]))
        return NULL;
    double q, g[3];
    sc_status st = sc_volume_eval(o->vol, p, &q, g);
    if (st != SC_OK)
        return raise_ctx(o->ctx, st);
    return Py_BuildValue("d(ddd)", q, g[0], g[1], g[2]);
}

static PyObject *Volume_content_box(Volume *o, PyObject *args)
{
    double level;
    int below, found;
    if (!PyArg_ParseTuple(args, "dp", &level, &below))
        return NULL;
    double lo[3], hi[3];
    sc_status st = sc_volume_content_box(o->vol, level, below, &found, lo, hi);
    if (st != SC_OK)
        return raise_ctx(o->ctx, st);
    if (!found)
        Py_RETURN_NONE;
    return Py_BuildValue("((ddd)(ddd))", lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
}

/* ray_extremum(origin, dir, smin, which) -> (value, s) or None */
static PyObject *Volume_ray_extremum(Volume *o, PyObject *args)
{
    double org[3], dir[3], smin;
    int which, found;
    if (!PyArg_ParseTuple(args, "(ddd)(ddd)di", &org[0], &org[1], &org[2], &dir[0], &dir[1],
                          &dir[2], &smin, &which))
        return NULL;
    double v, s;
    sc_status st = sc_ray_extremum(o->vol, org, dir, smin, (sc_extremum)which, &found, &v, &s);
    if (st != SC_OK)
        return raise_ctx(o->ctx, st);
    if (!found)
        Py_RETURN_NONE;
    return Py_BuildValue("(dd)", v, s);
}

static PyMethodDef Volume_methods[] = {
    {"eval", (PyCFunction)Volume_eval, METH_VARARGS, "eval((u, v, w)) -> (q, gradient)"},
    {"content_box", (PyCFunction)Volume_content_box, METH_VARARGS,
     "content_box(level, below) -> ((lo), (hi)) parametric, or None"},
    {"ray_extremum", (PyCFunction)Volume_ray_extremum, METH_VARARGS,
     "ray_extremum(origin, dir, smin, which) -> (value, s) or None"},
    {NULL, NULL, 0, NULL}};

static PyTypeObject VolumeType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "splinecast._splinecast.Volume",
    .tp_basicsize = sizeof(Volume),
    .tp_dealloc = (destructor)Volume_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_init = (initproc)Volume_init,
    .tp_new = PyType_GenericNew,
    .tp_methods = Volume_methods,
};

/* ---- Camera ------------------------------------------------------ */

typedef struct {
    PyObject_HEAD
    sc_context *ctx; /* own, or NULL when the camera lives in a store's */
    sc_camera *cam;
    PyObject *keep;  /* the Python store whose context the camera uses */
} Camera;

static void Camera_dealloc(Camera *o)
{
    sc_camera_destroy(o->cam);
    sc_context_destroy(o->ctx);
    Py_XDECREF(o->keep);
    Py_TYPE(o)->tp_free((PyObject *)o);
}

static int opt3(PyObject *obj, double out[3], int *flag)
{
    if (obj == Py_None)
        return 1;
    if (!PyArg_ParseTuple(obj, "ddd", &out[0], &out[1], &out[2])) {
        PyErr_Clear();
        PyErr_SetString(PyExc_TypeError, "expected a tuple of 3 numbers");
        return 0;
    }
    if (flag)
        *flag = 1;
    return 1;
}

static PyTypeObject CameraType;

static PyObject *camera_wrap(sc_context *ctx, sc_camera *cam)
{
    Camera *o = PyObject_New(Camera, &CameraType);
    if (!o) {
        sc_camera_destroy(cam);
        sc_context_destroy(ctx);
        return NULL;
    }
    o->ctx = ctx;
    o->cam = cam;
    o->keep = NULL;
    return (PyObject *)o;
}

/* A camera made in owner's context: the Camera keeps owner alive. */
static PyObject *camera_kept(sc_camera *cam, PyObject *owner)
{
    Camera *c = PyObject_New(Camera, &CameraType);
    if (!c) {
        sc_camera_destroy(cam);
        return NULL;
    }
    c->ctx = NULL;
    c->cam = cam;
    Py_INCREF(owner);
    c->keep = owner;
    return (PyObject *)c;
}

/* A camera description from the view arguments shared by make_camera and
 * Scene.camera; 0 with an exception set if one is bad. */
static int camera_desc_build(int w, int h, const char *axis, PyObject *dir, PyObject *up,
                             PyObject *center, PyObject *pix, PyObject *eye, PyObject *target,
                             double fovy, double zoom, PyObject *frame, sc_camera_desc *d)
{
    sc_camera_desc_init(d, w, h);
    int f = 0;
    if (axis && sc_camera_desc_axis(d, axis) != SC_OK) {
        PyErr_Format(PyExc_ValueError, "axis '%s': expected one of +x -x +y -y +z -z", axis);
        return 0;
    }
    if (!opt3(dir, d->dir, NULL) || !opt3(up, d->up, &f))
        return 0;
    if (f)
        d->flags |= SC_CAMERA_HAS_UP;
    f = 0;
    if (!opt3(center, d->center, &f))
        return 0;
    if (f)
        d->flags |= SC_CAMERA_HAS_CENTER;
    if (pix != Py_None) {
        d->pixel_size = PyFloat_AsDouble(pix);
        if (PyErr_Occurred())
            return 0;
        d->flags |= SC_CAMERA_HAS_PIXEL_SIZE;
    }
    if (eye != Py_None) {
        if (!opt3(eye, d->eye, NULL))
            return 0;
        d->projection = SC_PERSPECTIVE;
    }
    f = 0;
    if (!opt3(target, d->target, &f))
        return 0;
    if (f)
        d->flags |= SC_CAMERA_HAS_TARGET;
    d->fovy_deg = fovy;
    d->zoom = zoom;
    if (frame && frame != Py_None) {
        if (!PyArg_ParseTuple(frame, "(ddd)(ddd);frame: ((lo), (hi)) parametric", &d->frame_lo[0],
                              &d->frame_lo[1], &d->frame_lo[2], &d->frame_hi[0], &d->frame_hi[1],
                              &d->frame_hi[2]))
            return 0;
        d->flags |= SC_CAMERA_HAS_FRAME;
    }
    return 1;
}

/* make_camera(volume, width, height, axis, dir, up, center, pixel_size,
 * eye, target, fovy) */
static PyObject *py_make_camera(PyObject *self, PyObject *args)
{
    (void)self;
    Volume *vol;
    int w, h;
    const char *axis;
    PyObject *dir, *up, *center, *pix, *eye, *target, *frame;
    double fovy, zoom;
    if (!PyArg_ParseTuple(args, "O!iizOOOOOOddO", &VolumeType, &vol, &w, &h, &axis, &dir, &up,
                          &center, &pix, &eye, &target, &fovy, &zoom, &frame))
        return NULL;
    sc_camera_desc d;
    if (!camera_desc_build(w, h, axis, dir, up, center, pix, eye, target, fovy, zoom, frame, &d))
        return NULL;
    sc_context *ctx = sc_context_create(NULL);
    if (!ctx)
        return PyErr_NoMemory();
    sc_camera *cam = NULL;
    sc_status st = sc_camera_create(ctx, &d, vol->vol, &cam);
    if (st != SC_OK) {
        raise_ctx(ctx, st);
        sc_context_destroy(ctx);
        return NULL;
    }
    return camera_wrap(ctx, cam);
}

static PyObject *Camera_info(Camera *o, PyObject *unused)
{
    (void)unused;
    sc_camera_info ci;
    sc_camera_get_info(o->cam, &ci);
    return Py_BuildValue("{s:s,s:i,s:i,s:(ddd),s:(ddd),s:(ddd),s:(ddd),s:(ddd),s:d,s:d}",
                         "projection",
                         ci.projection == SC_ORTHOGRAPHIC ? "orthographic" : "perspective",
                         "width", ci.width, "height", ci.height, "dir", ci.dir[0], ci.dir[1],
                         ci.dir[2], "right", ci.right[0], ci.right[1], ci.right[2], "up",
                         ci.upv[0], ci.upv[1], ci.upv[2], "center", ci.center[0], ci.center[1],
                         ci.center[2], "eye", ci.eye[0], ci.eye[1], ci.eye[2], "pixel_size",
                         ci.pixel_size, "fovy", ci.fovy_deg);
}

static PyObject *Camera_ray(Camera *o, PyObject *args)
{
    int col, row;
    if (!PyArg_ParseTuple(args, "ii", &col, &row))
        return NULL;
    double org[3], dir[3], smin;
    sc_camera_pixel_ray(o->cam, col, row, org, dir, &smin);
    return Py_BuildValue("(ddd)(ddd)d", org[0], org[1], org[2], dir[0], dir[1], dir[2], smin);
}

static PyMethodDef Camera_methods[] = {
    {"info", (PyCFunction)Camera_info, METH_NOARGS, "the resolved frame"},
    {"ray", (PyCFunction)Camera_ray, METH_VARARGS, "ray(col, row) -> (origin, dir, smin)"},
    {NULL, NULL, 0, NULL}};

static PyTypeObject CameraType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "splinecast._splinecast.Camera",
    .tp_basicsize = sizeof(Camera),
    .tp_dealloc = (destructor)Camera_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_methods = Camera_methods,
};

/* ---- value summaries ------------------------------------------------ */

/* A read-only C-contiguous float64 buffer of obj, for value summaries. */
static int values_buffer(PyObject *obj, Py_buffer *view)
{
    if (PyObject_GetBuffer(obj, view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) != 0)
        return 0;
    if (!view->format || strcmp(view->format, "d") || view->itemsize != 8) {
        PyBuffer_Release(view);
        PyErr_SetString(PyExc_TypeError, "values: expected a contiguous float64 array");
        return 0;
    }
    return 1;
}

static PyObject *py_otsu(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *obj;
    Py_buffer view;
    if (!PyArg_ParseTuple(args, "O", &obj) || !values_buffer(obj, &view))
        return NULL;
    sc_context *ctx = sc_context_create(NULL);
    if (!ctx) {
        PyBuffer_Release(&view);
        return PyErr_NoMemory();
    }
    double t = 0;
    sc_status st;
    Py_BEGIN_ALLOW_THREADS
    st = sc_otsu_threshold(ctx, view.buf, (size_t)(view.len / 8), &t);
    Py_END_ALLOW_THREADS
    PyBuffer_Release(&view);
    PyObject *r = st == SC_OK ? PyFloat_FromDouble(t) : raise_ctx(ctx, st);
    sc_context_destroy(ctx);
    return r;
}

static PyObject *py_percentiles(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *obj, *plist;
    Py_buffer view;
    if (!PyArg_ParseTuple(args, "OO", &obj, &plist))
        return NULL;
    PyObject *seq = PySequence_Fast(plist, "percentiles: expected a sequence of numbers");
    if (!seq)
        return NULL;
    Py_ssize_t np = PySequence_Fast_GET_SIZE(seq);
    double *p = PyMem_Malloc(sizeof(double) * (size_t)(np ? np : 1) * 2);
    if (!p) {
        Py_DECREF(seq);
        return PyErr_NoMemory();
    }
    for (Py_ssize_t i = 0; i < np; i++)
        p[i] = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(seq, i));
    Py_DECREF(seq);
    if (PyErr_Occurred() || !values_buffer(obj, &view)) {
        PyMem_Free(p);
        return NULL;
    }
    sc_context *ctx = sc_context_create(NULL);
    PyObject *r = NULL;
    if (!ctx) {
        r = PyErr_NoMemory();
    } else {
        sc_status st;
        Py_BEGIN_ALLOW_THREADS
        st = sc_percentiles(ctx, view.buf, (size_t)(view.len / 8), p, (int)np, p + np);
        Py_END_ALLOW_THREADS
        if (st != SC_OK) {
            raise_ctx(ctx, st);
        } else if ((r = PyList_New(np))) {
            for (Py_ssize_t i = 0; i < np; i++)
                PyList_SET_ITEM(r, i, PyFloat_FromDouble(p[np + i]));
        }
        sc_context_destroy(ctx);
    }
    PyBuffer_Release(&view);
    PyMem_Free(p);
    return r;
}

/* ---- render and preprocess ---------------------------------------- */

static PyObject *py_render(PyObject *self, PyObject *args)
{
    (void)self;
    Volume *vol;
    Camera *cam;
    int shading, threads, extremum;
    PyObject *surface, *progress = Py_None;
    py_progress pp;
    if (!PyArg_ParseTuple(args, "O!O!pO!ii|O", &VolumeType, &vol, &CameraType, &cam, &shading,
                          &PyTuple_Type, &surface, &extremum, &threads, &progress) ||
        !py_progress_parse(progress, &pp))
        return NULL;
    sc_render_opts ro;
    sc_render_opts_init(&ro);
    if (!parse_surface(surface, &ro.surface))
        return NULL;
    ro.progress = py_progress_fn(&pp);
    ro.progress_user = &pp;
    sc_camera_info ci;
    sc_camera_get_info(cam->cam, &ci);
    Image *img = image_new(ci.width, ci.height);
    if (!img)
        return NULL;
    ro.shading = shading;
    ro.extremum = (sc_extremum)extremum;
    ro.threads = threads;
    sc_status st;
    Py_BEGIN_ALLOW_THREADS
    st = sc_render(vol->vol, cam->cam, &ro, img->img);
    Py_END_ALLOW_THREADS
    if (st != SC_OK) {
        Py_DECREF(img);
        return raise_call(vol->ctx, st, &pp);
    }
    return (PyObject *)img;
}

/* The emission of a coloured render from Python: a transfer function
 * (tf_q, tf_rgb float64 buffers, opacity) or, with tf_q None, a 3-tuple
 * of colour Volumes; into co (tf and the buffers held until
 * emission_release).  0 with an exception set on failure. */
typedef struct emission {
    sc_transfer tf;
    Py_buffer q, rgb;
} emission;

static int emission_parse(PyObject *tfq, PyObject *tfrgb, double opacity, PyObject *cvols,
                          sc_color_opts *co, emission *e)
{
    memset(e, 0, sizeof *e);
    if (tfq != Py_None) {
        if (PyObject_GetBuffer(tfq, &e->q, PyBUF_C_CONTIGUOUS) != 0)
            return 0;
        if (PyObject_GetBuffer(tfrgb, &e->rgb, PyBUF_C_CONTIGUOUS) != 0) {
            PyBuffer_Release(&e->q);
            return 0;
        }
        if (e->rgb.len != 3 * e->q.len) {
            PyBuffer_Release(&e->q);
            PyBuffer_Release(&e->rgb);
            PyErr_SetString(PyExc_ValueError, "transfer function: three colours a point");
            return 0;
        }
        e->tf = (sc_transfer){(int32_t)(e->q.len / 8), e->q.buf, e->rgb.buf, opacity};
        co->transfer = &e->tf;
        return 1;
    }
    if (!PyTuple_Check(cvols) || PyTuple_Size(cvols) != 3) {
        PyErr_SetString(PyExc_ValueError, "colour volume: three Volume channels");
        return 0;
    }
    for (int c = 0; c < 3; c++) {
        PyObject *v = PyTuple_GET_ITEM(cvols, c);
        if (!PyObject_TypeCheck(v, &VolumeType)) {
            PyErr_SetString(PyExc_TypeError, "colour volume: three Volume channels");
            return 0;
        }
        co->color[c] = ((Volume *)v)->vol;
    }
    return 1;
}

static void emission_release(emission *e)
{
    if (e->q.obj)
        PyBuffer_Release(&e->q);
    if (e->rgb.obj)
        PyBuffer_Release(&e->rgb);
}

/* set_color(sigma, tol, background, tf_q, tf_rgb, opacity, colour
 * volumes, threads, max_pieces) into co, the buffers it borrows in em;
 * a scene's has no colour volumes argument (tf_q None: each patch's). */
static int set_color_parse(PyObject *args, int scene, sc_color_opts *co, emission *em)
{
    sc_color_opts_init(co);
    PyObject *tfq, *tfrgb, *cvols = Py_None;
    double opacity;
    long long pieces;
    int ok = scene ? PyArg_ParseTuple(args, "dd(ddd)OOdiL", &co->sigma, &co->tol,
                                      &co->background[0], &co->background[1],
                                      &co->background[2], &tfq, &tfrgb, &opacity, &co->threads,
                                      &pieces)
                   : PyArg_ParseTuple(args, "dd(ddd)OOdOiL", &co->sigma, &co->tol,
                                      &co->background[0], &co->background[1],
                                      &co->background[2], &tfq, &tfrgb, &opacity, &cvols,
                                      &co->threads, &pieces);
    if (!ok)
        return 0;
    co->max_pieces = pieces;
    if (scene && tfq == Py_None) { /* each patch's colour volume */
        memset(em, 0, sizeof *em);
        return 1;
    }
    return emission_parse(tfq, tfrgb, opacity, cvols, co, em);
}

/* A coloured image's rectangle read by fn into new (rgba, err) bytes. */
typedef sc_status (*color_read_fn)(const void *what, int view, const sc_rect *r, double *rgba,
                                   double *err);

static PyObject *color_rect(sc_context *ctx, color_read_fn fn, const void *what, int view,
                            const sc_rect *r)
{
    size_t n = rect_pixels(r);
    PyObject *rgba, *err;
    if (!new_bytes_pair(n * 32, n * 8, &rgba, &err))
        return NULL;
    sc_status st = fn(what, view, r, (double *)PyBytes_AS_STRING(rgba),
                      (double *)PyBytes_AS_STRING(err));
    if (st != SC_OK) {
        Py_DECREF(rgba);
        Py_DECREF(err);
        return raise_ctx(ctx, st);
    }
    return Py_BuildValue("(NN)", rgba, err);
}

/* A coloured render of what (a volume or a scene, through fn) into new
 * (rgba bytes, err bytes), the GIL released; em released.  busy (may be
 * NULL) counts the call in flight on its object. */
typedef sc_status (*color_fn)(const void *what, const sc_camera *cam, const sc_color_opts *co,
                              int setup, double *rgba, double *err);

static PyObject *color_images(sc_context *ctx, color_fn fn, const void *what, int setup,
                              Camera *cam, sc_color_opts *co, emission *em, py_progress *pp,
                              int *busy)
{
    co->progress = py_progress_fn(pp);
    co->progress_user = pp;
    sc_camera_info ci;
    sc_camera_get_info(cam->cam, &ci);
    size_t n = (size_t)ci.width * ci.height;
    PyObject *rgba, *err;
    if (!new_bytes_pair(n * 32, n * 8, &rgba, &err)) {
        emission_release(em);
        return NULL;
    }
    sc_status st;
    if (busy)
        ++*busy;
    Py_BEGIN_ALLOW_THREADS
    st = fn(what, cam->cam, co, setup, (double *)PyBytes_AS_STRING(rgba),
            (double *)PyBytes_AS_STRING(err));
    Py_END_ALLOW_THREADS
    if (busy)
        --*busy;
    emission_release(em);
    if (st != SC_OK) {
        Py_DECREF(rgba);
        Py_DECREF(err);
        return raise_call(ctx, st, pp);
    }
    return Py_BuildValue("(NN)", rgba, err);
}

static sc_status volume_color(const void *vol, const sc_camera *cam, const sc_color_opts *co,
                              int setup, double *rgba, double *err)
{
    (void)setup;
    return sc_render_color(vol, cam, co, rgba, err);
}

/* render_color(vol, cam, sigma, tol, (br, bg, bb), tf_q, tf_rgb, opacity,
 * colour volumes (3-tuple or None), threads, max_pieces[, progress]) ->
 * (rgba bytes, err bytes); tf_q / tf_rgb float64 buffers, or None with
 * colour volumes. */
static PyObject *py_render_color(PyObject *self, PyObject *args)
{
    (void)self;
    Volume *vol;
    Camera *cam;
    sc_color_opts co;
    sc_color_opts_init(&co);
    PyObject *tfq, *tfrgb, *cvols, *progress = Py_None;
    double opacity;
    long long pieces;
    py_progress pp;
    if (!PyArg_ParseTuple(args, "O!O!dd(ddd)OOdOiL|O", &VolumeType, &vol, &CameraType, &cam,
                          &co.sigma, &co.tol, &co.background[0], &co.background[1],
                          &co.background[2], &tfq, &tfrgb, &opacity, &cvols, &co.threads,
                          &pieces, &progress) ||
        !py_progress_parse(progress, &pp))
        return NULL;
    co.max_pieces = pieces;
    emission em;
    if (!emission_parse(tfq, tfrgb, opacity, cvols, &co, &em))
        return NULL;
    return color_images(vol->ctx, volume_color, vol->vol, 0, cam, &co, &em, &pp, NULL);
}

/* colormap(name, lo, hi) -> (q bytes, rgb bytes) or None if unknown. */
static PyObject *py_colormap(PyObject *self, PyObject *args)
{
    (void)self;
    const char *name;
    double lo, hi;
    if (!PyArg_ParseTuple(args, "sdd", &name, &lo, &hi))
        return NULL;
    double q[64], rgb[192];
    int32_t n = sc_colormap(name, lo, hi, q, rgb, 64);
    if (n == 0)
        Py_RETURN_NONE;
    if (n < 0) {
        PyErr_Format(PyExc_ValueError, "colormap %s: give a finite range lo < hi", name);
        return NULL;
    }
    return Py_BuildValue("(y#y#)", (const char *)q, (Py_ssize_t)(8 * n), (const char *)rgb,
                         (Py_ssize_t)(24 * n));
}

static PyObject *py_preprocess(PyObject *self, PyObject *args)
{
    (void)self;
    Volume *vol;
    Camera *cam;
    const char *path;
    sc_preprocess_opts po;
    sc_preprocess_opts_init(&po);
    unsigned long long seed;
    PyObject *editable, *progress = Py_None;
    Py_ssize_t mem;
    int bound, footprints;
    py_progress pp;
    if (!PyArg_ParseTuple(args, "O!O!siiKiiOniiii|O", &VolumeType, &vol, &CameraType, &cam, &path,
                          &po.bits, &bound, &seed, &po.threads, &po.brick, &editable, &mem,
                          &footprints, &po.table_nodes, &po.shard_index, &po.shard_count,
                          &progress) ||
        !py_progress_parse(progress, &pp))
        return NULL;
    po.footprints = (sc_footprints)footprints;
    po.progress = py_progress_fn(&pp);
    po.progress_user = &pp;
    po.bound = (sc_bound_mode)bound;
    po.seed = seed;
    if (mem > 0)
        po.mem_budget = (size_t)mem;
    if (editable != Py_None) {
        if (!PyArg_ParseTuple(editable, "(ii)(ii)(ii)", &po.editable_lo[0], &po.editable_hi[0],
                              &po.editable_lo[1], &po.editable_hi[1], &po.editable_lo[2],
                              &po.editable_hi[2]))
            return NULL;
        po.has_editable = 1;
    }
    sc_status st;
    Py_BEGIN_ALLOW_THREADS
    st = sc_preprocess(vol->vol, cam->cam, path, &po);
    Py_END_ALLOW_THREADS
    if (st != SC_OK)
        return raise_call(vol->ctx, st, &pp);
    Py_RETURN_NONE;
}

/* ---- Store ------------------------------------------------------- */

typedef struct {
    PyObject_HEAD
    sc_context *ctx;
    sc_store *store;
    int users;  /* open sessions reading it: it cannot close under them */
    int holds;  /* C sessions reading it, closed ones kept by a buffer too */
    int busy;   /* calls running without the GIL */
    int closed; /* close() was called; freed when holds reaches 0 */
} Store;

/* A C session stops reading the store: a closed store is freed with the
 * last of them. */
static void store_unhold(Store *o)
{
    if (--o->holds == 0 && o->closed && o->store) {
        sc_store_close(o->store);
        o->store = NULL;
    }
}

static void Store_dealloc(Store *o)
{
    sc_store_close(o->store);
    sc_context_destroy(o->ctx);
    Py_TYPE(o)->tp_free((PyObject *)o);
}

static int Store_init(Store *o, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"path", "mem", NULL};
    const char *path;
    Py_ssize_t mem = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "s|n", kwlist, &path, &mem))
        return -1;
    if (o->ctx) {
        PyErr_SetString(Error, "a Store is initialised once");
        return -1;
    }
    if (!(o->ctx = sc_context_create(NULL))) {
        PyErr_NoMemory();
        return -1;
    }
    sc_store_open_opts oo;
    sc_store_open_opts_init(&oo);
    if (mem > 0)
        oo.mem_budget = (size_t)mem;
    sc_status st;
    Py_BEGIN_ALLOW_THREADS
    st = sc_store_open(o->ctx, path, &oo, &o->store);
    Py_END_ALLOW_THREADS
    if (st != SC_OK) {
        raise_ctx(o->ctx, st);
        return -1;
    }
    return 0;
}

static int store_open(Store *o)
{
    if (!o->store || o->closed) {
        PyErr_SetString(Error, "the store is closed");
        return 0;
    }
    return 1;
}

static PyObject *Store_close(Store *o, PyObject *unused)
{
    (void)unused;
    if (o->users > 0) {
        PyErr_Format(Error, "the store is used by %d open session%s: close them first", o->users,
                     o->users > 1 ? "s" : "");
        return NULL;
    }
    if (o->busy > 0) {
        PyErr_SetString(Error, "the store is in use by another thread: close it when that call "
                               "has returned");
        return NULL;
    }
    o->closed = 1;
    if (o->holds == 0 && o->store) { /* else: when the last closed session goes */
        sc_store_close(o->store);
        o->store = NULL;
    }
    Py_RETURN_NONE;
}

/* A footprint table as a dict, or None. */
static PyObject *table_dict(const sc_table_info *t)
{
    if (t->kind == SC_TABLE_NONE)
        Py_RETURN_NONE;
    return Py_BuildValue("{s:s,s:i,s:i,s:d,s:d,s:d,s:(dd),s:K,s:K,s:K}", "kind",
                         t->kind == SC_TABLE_AXIS ? "axis" : "grid", "nodes", t->nodes, "taps",
                         t->taps, "max_weight", t->max_weight, "max_error", t->max_error,
                         "rms_error", t->rms_error, "footprint", t->footprint[0], t->footprint[1],
                         "bytes", (unsigned long long)t->bytes, "interior",
                         (unsigned long long)t->interior, "boundary",
                         (unsigned long long)t->boundary);
}

static PyObject *Store_info(Store *o, PyObject *unused)
{
    (void)unused;
    if (!store_open(o))
        return NULL;
    sc_store_info in;
    sc_store_get_info(o->store, &in);
    sc_table_info ti;
    sc_store_table_info(o->store, &ti);
    PyObject *hist = PyList_New(SC_STORE_HIST_BINS), *table = table_dict(&ti);
    for (int b = 0; hist && b < SC_STORE_HIST_BINS; b++)
        PyList_SET_ITEM(hist, b, PyLong_FromUnsignedLongLong(in.hist[b]));
    if (!hist || !table) {
        Py_XDECREF(hist);
        Py_XDECREF(table);
        return NULL;
    }
    return Py_BuildValue(
        "{s:I,s:(iii),s:(iii),s:s,s:i,s:s,s:K,s:(iii),s:((ii)(ii)(ii)),s:O,s:K,s:K,s:K,s:K,"
        "s:K,s:K,s:d,s:d,s:(ii),s:N,s:s,s:N}",
        "version", in.version, "dims", in.dims[0], in.dims[1], in.dims[2], "orders",
        in.orders[0], in.orders[1], in.orders[2], "domain",
        in.domain == SC_DOMAIN_FULL ? "full" : "valid", "bits", in.bits, "bound",
        in.bound == SC_BOUND_PAPER ? "paper" : "tight", "seed", (unsigned long long)in.seed,
        "brick", in.brick[0], in.brick[1], in.brick[2], "editable", in.editable_lo[0],
        in.editable_hi[0], in.editable_lo[1], in.editable_hi[1], in.editable_lo[2],
        in.editable_hi[2], "has_base", in.has_base ? Py_True : Py_False, "pages",
        (unsigned long long)in.page_count, "entries", (unsigned long long)in.entries,
        "coefficients", (unsigned long long)in.coefficients, "file_bytes",
        (unsigned long long)in.file_bytes, "weight_bytes", (unsigned long long)in.weight_bytes,
        "index_bytes", (unsigned long long)in.index_bytes, "paper_bound", in.paper_bound,
        "max_weight", in.max_weight, "size", in.camera.width, in.camera.height, "histogram",
        hist, "footprints", ti.kind == SC_TABLE_NONE ? "pages" : "table", "table", table);
}

static int parse_map(Store *o, PyObject *map, sc_view_map *m)
{
    sc_view_map_identity(m);
    if (map == Py_None)
        return 1;
    const char *text = PyUnicode_AsUTF8(map);
    if (!text)
        return 0;
    sc_status st = text[0] && text[2] == '\0' && (text[0] == '+' || text[0] == '-')
                       ? sc_store_map_axis(o->store, text, m)
                       : sc_view_map_parse(o->ctx, text, m);
    if (st == SC_OK)
        st = sc_store_check_map(o->store, m);
    if (st != SC_OK) {
        raise_ctx(o->ctx, st);
        return 0;
    }
    return 1;
}

static PyObject *Store_camera(Store *o, PyObject *args)
{
    PyObject *map = Py_None;
    if (!PyArg_ParseTuple(args, "|O", &map) || !store_open(o))
        return NULL;
    sc_view_map m;
    if (!parse_map(o, map, &m))
        return NULL;
    sc_camera *cam = NULL;
    sc_status st = sc_store_map_camera(o->store, &m, &cam); /* exact frame */
    if (st != SC_OK)
        return raise_ctx(o->ctx, st);
    return camera_kept(cam, (PyObject *)o);
}

/* coeffs as a buffer of the store's mesh (released by the caller), and
 * the store's info; 0 with the error set. */
static int store_coeffs(Store *o, PyObject *coeffs, Py_buffer *b, sc_store_info *in)
{
    if (!get_coeffs(coeffs, b, 0))
        return 0;
    sc_store_get_info(o->store, in);
    if (b->shape[0] != in->dims[0] || b->shape[1] != in->dims[1] || b->shape[2] != in->dims[2]) {
        PyErr_Format(PyExc_ValueError, "coefficients of shape (%zd, %zd, %zd); the store's mesh is %dx%dx%d",
                     b->shape[0], b->shape[1], b->shape[2], in->dims[0], in->dims[1], in->dims[2]);
        PyBuffer_Release(b);
        return 0;
    }
    return 1;
}

static PyObject *Store_render_pages(Store *o, PyObject *args)
{
    PyObject *coeffs;
    unsigned long long first, count;
    int threads = 0, with_base = 0;
    if (!PyArg_ParseTuple(args, "OKK|pi", &coeffs, &first, &count, &with_base, &threads) ||
        !store_open(o))
        return NULL;
    Py_buffer b;
    sc_store_info in;
    if (!store_coeffs(o, coeffs, &b, &in))
        return NULL;
    size_t np = (size_t)in.camera.width * in.camera.height;
    PyObject *out = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)(np * sizeof(double)));
    PyObject *al = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)(np * sizeof(double)));
    if (!out || !al) {
        Py_XDECREF(out);
        Py_XDECREF(al);
        PyBuffer_Release(&b);
        return NULL;
    }
    double *tau = (double *)PyBytes_AS_STRING(out), *alpha = (double *)PyBytes_AS_STRING(al);
    sc_status st;
    o->busy++;
    Py_BEGIN_ALLOW_THREADS
    st = sc_store_render_pages(o->store, b.buf, first, count, with_base, threads, tau, alpha);
    Py_END_ALLOW_THREADS
    o->busy--;
    PyBuffer_Release(&b);
    if (st != SC_OK) {
        Py_DECREF(out);
        Py_DECREF(al);
        return raise_ctx(o->ctx, st);
    }
    return Py_BuildValue("NN", out, al);
}

static PyObject *Store_render(Store *o, PyObject *args)
{
    PyObject *coeffs, *map = Py_None, *progress = Py_None;
    int threads = 0;
    py_progress pp;
    if (!PyArg_ParseTuple(args, "O|iOO", &coeffs, &threads, &map, &progress) ||
        !py_progress_parse(progress, &pp) || !store_open(o))
        return NULL;
    sc_view_map m;
    if (!parse_map(o, map, &m))
        return NULL;
    sc_store_render_opts ro;
    sc_store_render_opts_init(&ro);
    ro.threads = threads;
    ro.map = &m;
    ro.progress = py_progress_fn(&pp);
    ro.progress_user = &pp;
    Py_buffer b;
    sc_store_info in;
    if (!store_coeffs(o, coeffs, &b, &in))
        return NULL;
    Image *img = image_new(in.camera.width, in.camera.height);
    if (!img) {
        PyBuffer_Release(&b);
        return NULL;
    }
    sc_status st;
    o->busy++;
    Py_BEGIN_ALLOW_THREADS
    st = sc_store_render_with(o->store, b.buf, &ro, img->img);
    Py_END_ALLOW_THREADS
    o->busy--;
    PyBuffer_Release(&b);
    if (st != SC_OK) {
        Py_DECREF(img);
        return raise_call(o->ctx, st, &pp);
    }
    return (PyObject *)img;
}

static PyObject *Store_footprint(Store *o, PyObject *args)
{
    int i, j, k;
    if (!PyArg_ParseTuple(args, "iii", &i, &j, &k) || !store_open(o))
        return NULL;
    size_t n = 0;
    sc_status st = sc_store_footprint(o->store, i, j, k, NULL, 0, &n);
    if (st != SC_OK && st != SC_RANGE)
        return raise_ctx(o->ctx, st);
    if (st == SC_RANGE && n == 0)
        return raise_ctx(o->ctx, st);
    sc_context_error(o->ctx, NULL);
    sc_store_entry *e = PyMem_Malloc((n ? n : 1) * sizeof *e);
    if (!e)
        return PyErr_NoMemory();
    st = sc_store_footprint(o->store, i, j, k, e, n, &n);
    if (st != SC_OK) {
        PyMem_Free(e);
        return raise_ctx(o->ctx, st);
    }
    PyObject *rows = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)(4 * n));
    PyObject *cols = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)(4 * n));
    PyObject *qv = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)(4 * n));
    PyObject *w = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)(8 * n));
    if (!rows || !cols || !qv || !w) {
        Py_XDECREF(rows);
        Py_XDECREF(cols);
        Py_XDECREF(qv);
        Py_XDECREF(w);
        PyMem_Free(e);
        return NULL;
    }
    for (size_t x = 0; x < n; x++) {
        memcpy(PyBytes_AS_STRING(rows) + 4 * x, &e[x].row, 4);
        memcpy(PyBytes_AS_STRING(cols) + 4 * x, &e[x].col, 4);
        memcpy(PyBytes_AS_STRING(qv) + 4 * x, &e[x].qv, 4);
        memcpy(PyBytes_AS_STRING(w) + 8 * x, &e[x].weight, 8);
    }
    PyMem_Free(e);
    return Py_BuildValue("(NNNN)", rows, cols, qv, w);
}

static PyObject *Store_views(Store *o, PyObject *unused)
{
    (void)unused;
    if (!store_open(o))
        return NULL;
    sc_view_map maps[96];
    size_t n;
    sc_store_views(o->store, maps, &n);
    PyObject *out = PyList_New((Py_ssize_t)n);
    for (size_t v = 0; out && v < n; v++) {
        char buf[32];
        sc_view_map_format(&maps[v], buf);
        PyList_SET_ITEM(out, (Py_ssize_t)v, PyUnicode_FromString(buf));
    }
    return out;
}

static PyObject *Store_map_axis(Store *o, PyObject *arg)
{
    const char *axis = PyUnicode_AsUTF8(arg);
    if (!axis || !store_open(o))
        return NULL;
    sc_view_map m;
    sc_status st = sc_store_map_axis(o->store, axis, &m);
    if (st != SC_OK)
        return raise_ctx(o->ctx, st);
    char buf[32];
    sc_view_map_format(&m, buf);
    return PyUnicode_FromString(buf);
}

static PyObject *Store_cache(Store *o, PyObject *unused)
{
    (void)unused;
    if (!store_open(o))
        return NULL;
    sc_cache_stats cs;
    sc_store_cache_stats(o->store, &cs);
    return Py_BuildValue("{s:n,s:n,s:n,s:K,s:K,s:K}", "budget", (Py_ssize_t)cs.budget, "resident",
                         (Py_ssize_t)cs.resident, "peak_resident", (Py_ssize_t)cs.peak_resident,
                         "hits", (unsigned long long)cs.hits, "misses",
                         (unsigned long long)cs.misses, "evictions",
                         (unsigned long long)cs.evictions);
}

static PyMethodDef Store_methods[] = {
    {"close", (PyCFunction)Store_close, METH_NOARGS, "close the store"},
    {"info", (PyCFunction)Store_info, METH_NOARGS, "what the header says"},
    {"camera", (PyCFunction)Store_camera, METH_VARARGS, "camera([map]) -> Camera"},
    {"render", (PyCFunction)Store_render, METH_VARARGS, "render(coeffs, threads, map) -> Image"},
    {"render_pages", (PyCFunction)Store_render_pages, METH_VARARGS,
     "render_pages(coeffs, first, count, with_base, threads) -> (tau, alpha) bytes"},
    {"footprint", (PyCFunction)Store_footprint, METH_VARARGS, "footprint(i, j, k) -> bytes"},
    {"views", (PyCFunction)Store_views, METH_NOARGS, "the maps the store serves"},
    {"map_axis", (PyCFunction)Store_map_axis, METH_O, "map_axis(axis) -> map"},
    {"cache", (PyCFunction)Store_cache, METH_NOARGS, "page cache statistics"},
    {NULL, NULL, 0, NULL}};

static PyTypeObject StoreType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "splinecast._splinecast.Store",
    .tp_basicsize = sizeof(Store),
    .tp_dealloc = (destructor)Store_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_init = (initproc)Store_init,
    .tp_new = PyType_GenericNew,
    .tp_methods = Store_methods,
};

/* ---- Session ----------------------------------------------------- */

typedef struct {
    PyObject_HEAD
    sc_context *ctx;
    sc_session *s;
    PyObject *stores; /* list: keeps every attached store open */
    sc_edit *scratch;
    size_t scratch_cap;
    int dims[3];
    guard g;
    int closed;  /* close() was called */
    int exports; /* live buffers over the coefficients */
    py_progress progress; /* of create and later long calls; owns fn */
} Session;

/* Free the C session; it no longer reads its stores. */
static void session_free_c(Session *o)
{
    if (!o->s)
        return;
    sc_session_destroy(o->s);
    o->s = NULL;
    for (Py_ssize_t k = 0; o->stores && k < PyList_GET_SIZE(o->stores); k++)
        store_unhold((Store *)PyList_GET_ITEM(o->stores, k));
}

/* close(): the session is closed at once (its stores may close); its
 * memory goes with the last buffer over its coefficients. */
static void session_close(Session *o)
{
    if (!o->closed && o->s && o->stores)
        for (Py_ssize_t k = 0; k < PyList_GET_SIZE(o->stores); k++)
            ((Store *)PyList_GET_ITEM(o->stores, k))->users--;
    o->closed = 1;
    if (o->exports == 0)
        session_free_c(o);
}

static void session_plane_released(PyObject *owner)
{
    Session *o = (Session *)owner;
    if (--o->exports == 0 && o->closed)
        session_free_c(o);
}

static void Session_dealloc(Session *o)
{
    session_close(o);
    session_free_c(o); /* no buffer is left: each holds a reference */
    Py_XDECREF(o->stores);
    PyMem_Free(o->scratch);
    Py_XDECREF(o->progress.fn);
    sc_context_destroy(o->ctx);
    guard_free(&o->g);
    Py_TYPE(o)->tp_free((PyObject *)o);
}

/* Session(store, coeffs, mode, sigma, shading, iso, threads) or
 * Session(None, volume, camera, mode, ...) for storeless. */
static int Session_init(Session *o, PyObject *args, PyObject *kw)
{
    (void)kw;
    PyObject *store, *coeffs, *camera;
    sc_session_opts so;
    sc_session_opts_init(&so);
    int mode, shading;
    PyObject *surface, *progress = Py_None;
    if (!PyArg_ParseTuple(args, "OOOidpO!i|Oi", &store, &coeffs, &camera, &mode, &so.sigma,
                          &shading, &PyTuple_Type, &surface, &so.threads, &progress,
                          &so.table_nodes) ||
        !parse_surface(surface, &so.surface))
        return -1;
    so.mode = (sc_update_mode)mode;
    so.shading = shading;
    if (o->ctx || o->g.lock) {
        PyErr_SetString(Error, "a Session is initialised once");
        return -1;
    }
    if (!py_progress_replace(&o->progress, progress))
        return -1;
    so.progress = py_progress_fn(&o->progress);
    so.progress_user = &o->progress;
    if (!guard_init(&o->g))
        return -1;
    if (!(o->ctx = sc_context_create(NULL)) || !(o->stores = PyList_New(0))) {
        PyErr_NoMemory();
        return -1;
    }
    sc_status st;
    if (store != Py_None) {
        if (!PyObject_TypeCheck(store, &StoreType) || !store_open((Store *)store)) {
            if (!PyErr_Occurred())
                PyErr_SetString(PyExc_TypeError, "store must be a Store");
            return -1;
        }
        Py_buffer b;
        if (!get_coeffs(coeffs, &b, 0))
            return -1;
        sc_store_info in;
        sc_store_get_info(((Store *)store)->store, &in);
        if (b.shape[0] != in.dims[0] || b.shape[1] != in.dims[1] || b.shape[2] != in.dims[2]) {
            PyBuffer_Release(&b);
            PyErr_Format(PyExc_ValueError,
                         "coefficients of shape (%zd, %zd, %zd); the store's mesh is %dx%dx%d",
                         b.shape[0], b.shape[1], b.shape[2], in.dims[0], in.dims[1], in.dims[2]);
            return -1;
        }
        for (int a = 0; a < 3; a++)
            o->dims[a] = in.dims[a];
        ((Store *)store)->busy++;
        Py_BEGIN_ALLOW_THREADS
        st = sc_session_create(o->ctx, ((Store *)store)->store, b.buf, &so, &o->s);
        Py_END_ALLOW_THREADS
        ((Store *)store)->busy--;
        PyBuffer_Release(&b);
        if (st == SC_OK) {
            PyList_Append(o->stores, store);
            ((Store *)store)->users++;
            ((Store *)store)->holds++;
        }
    } else {
        if (!PyObject_TypeCheck(coeffs, &VolumeType) || !PyObject_TypeCheck(camera, &CameraType)) {
            PyErr_SetString(PyExc_TypeError, "a storeless session takes a Volume and a Camera");
            return -1;
        }
        sc_volume_desc vd;
        sc_volume_get_desc(((Volume *)coeffs)->vol, &vd);
        for (int a = 0; a < 3; a++)
            o->dims[a] = vd.dims[a];
        Py_BEGIN_ALLOW_THREADS
        st = sc_session_create_storeless(o->ctx, ((Volume *)coeffs)->vol,
                                         ((Camera *)camera)->cam, &so, &o->s);
        Py_END_ALLOW_THREADS
    }
    if (st != SC_OK) {
        raise_call(o->ctx, st, &o->progress);
        return -1;
    }
    sc_session_set_progress(o->s, so.progress, so.progress_user);
    return 0;
}

static int session_open(Session *o)
{
    if (!o->s || o->closed) {
        PyErr_SetString(Error, "the session is closed");
        return 0;
    }
    return 1;
}

/* A read-only buffer over coefficients of C order (nu, nv, nw), owned by
 * owner. */
static PyObject *coeffs_plane(PyObject *owner, const double *data, const int dims[3])
{
    Plane *p = (Plane *)make_plane(owner, (void *)data, dims[0], dims[1], dims[2], 1);
    if (p) {
        p->ndim = 3;
        p->shape[2] = dims[2];
        p->strides[2] = 8;
        p->strides[1] = 8 * (Py_ssize_t)dims[2];
        p->strides[0] = p->strides[1] * dims[1];
    }
    return (PyObject *)p;
}

static PyObject *rect(const sc_rect *r)
{
    return Py_BuildValue("(iiii)", r->x0, r->y0, r->x1, r->y1);
}

/* edit1(op, i, j, k, value): one coefficient, the fast path. */
static PyObject *session_edit1_locked(Session *o, PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 5) {
        PyErr_SetString(PyExc_TypeError, "edit1(op, i, j, k, value)");
        return NULL;
    }
    if (!session_open(o))
        return NULL;
    sc_edit e;
    e.op = (sc_edit_op)PyLong_AsLong(args[0]);
    e.i = (int32_t)PyLong_AsLong(args[1]);
    e.j = (int32_t)PyLong_AsLong(args[2]);
    e.k = (int32_t)PyLong_AsLong(args[3]);
    e.value = PyFloat_AsDouble(args[4]);
    if (PyErr_Occurred())
        return NULL;
    sc_rect r;
    sc_status st = sc_session_edit(o->s, &e, 1, &r);
    if (st != SC_OK)
        return raise_call(o->ctx, st, &o->progress);
    return rect(&r);
}

/* edit(ops int32[n], ijk int32[n*3], values float64[n]): a batch. */
static PyObject *session_edit_locked(Session *o, PyObject *args)
{
    PyObject *ops, *ijk, *values;
    if (!PyArg_ParseTuple(args, "OOO", &ops, &ijk, &values) || !session_open(o))
        return NULL;
    Py_buffer bo, bi, bv;
    if (PyObject_GetBuffer(ops, &bo, PyBUF_C_CONTIGUOUS) != 0)
        return NULL;
    if (PyObject_GetBuffer(ijk, &bi, PyBUF_C_CONTIGUOUS) != 0) {
        PyBuffer_Release(&bo);
        return NULL;
    }
    if (PyObject_GetBuffer(values, &bv, PyBUF_C_CONTIGUOUS) != 0) {
        PyBuffer_Release(&bo);
        PyBuffer_Release(&bi);
        return NULL;
    }
    size_t n = (size_t)(bv.len / 8);
    PyObject *result = NULL;
    if ((size_t)bo.len != 4 * n || (size_t)bi.len != 12 * n) {
        PyErr_SetString(PyExc_ValueError, "ops (int32, n), ijk (int32, n x 3), values (float64, n)");
        goto out;
    }
    if (n > o->scratch_cap) {
        sc_edit *e = PyMem_Realloc(o->scratch, n * sizeof *e);
        if (!e) {
            PyErr_NoMemory();
            goto out;
        }
        o->scratch = e;
        o->scratch_cap = n;
    }
    const int32_t *op = bo.buf, *ix = bi.buf;
    const double *v = bv.buf;
    for (size_t x = 0; x < n; x++) {
        o->scratch[x].op = (sc_edit_op)op[x];
        o->scratch[x].i = ix[3 * x];
        o->scratch[x].j = ix[3 * x + 1];
        o->scratch[x].k = ix[3 * x + 2];
        o->scratch[x].value = v[x];
    }
    sc_rect r;
    sc_status st;
    Py_BEGIN_ALLOW_THREADS
    st = sc_session_edit(o->s, o->scratch, n, &r);
    Py_END_ALLOW_THREADS
    result = st == SC_OK ? rect(&r) : raise_call(o->ctx, st, &o->progress);
out:
    PyBuffer_Release(&bo);
    PyBuffer_Release(&bi);
    PyBuffer_Release(&bv);
    return result;
}

static PyObject *session_brush_locked(Session *o, PyObject *args)
{
    sc_brush b;
    int op;
    if (!PyArg_ParseTuple(args, "i(ddd)dd", &op, &b.center[0], &b.center[1], &b.center[2],
                          &b.radius, &b.amount) ||
        !session_open(o))
        return NULL;
    b.op = (sc_brush_op)op;
    sc_rect r;
    sc_status st;
    Py_BEGIN_ALLOW_THREADS
    st = sc_session_brush(o->s, &b, &r);
    Py_END_ALLOW_THREADS
    if (st != SC_OK)
        return raise_call(o->ctx, st, &o->progress);
    return rect(&r);
}

static PyObject *session_image_locked(Session *o, PyObject *args)
{
    int view = 0;
    if (!PyArg_ParseTuple(args, "|i", &view) || !session_open(o))
        return NULL;
    if (view < 0 || view >= sc_session_view_count(o->s)) {
        PyErr_Format(PyExc_IndexError, "view %d of %d", view, sc_session_view_count(o->s));
        return NULL;
    }
    int32_t w = 0, h = 0;
    sc_session_view_size(o->s, view, &w, &h);
    Image *img = image_new(w, h);
    if (!img)
        return NULL;
    sc_status st = sc_session_view_image(o->s, view, img->img);
    if (st != SC_OK) {
        Py_DECREF(img);
        return raise_ctx(o->ctx, st);
    }
    return (PyObject *)img;
}

/* Read-only view of the current coefficients: it keeps them alive, also
 * past close(). */
static PyObject *session_coeffs_locked(Session *o, PyObject *unused)
{
    (void)unused;
    if (!session_open(o))
        return NULL;
    Plane *p = (Plane *)coeffs_plane((PyObject *)o, sc_session_coeffs(o->s), o->dims);
    if (p) {
        p->released = session_plane_released;
        o->exports++;
    }
    return (PyObject *)p;
}

static PyObject *session_add_view_locked(Session *o, PyObject *args)
{
    PyObject *store, *map = Py_None;
    if (!PyArg_ParseTuple(args, "O!|O", &StoreType, &store, &map) || !session_open(o) ||
        !store_open((Store *)store))
        return NULL;
    sc_view_map m;
    if (!parse_map((Store *)store, map, &m))
        return NULL;
    int index = -1;
    sc_status st;
    ((Store *)store)->busy++;
    Py_BEGIN_ALLOW_THREADS
    st = sc_session_add_view(o->s, ((Store *)store)->store, &m, &index);
    Py_END_ALLOW_THREADS
    ((Store *)store)->busy--;
    if (st != SC_OK)
        return raise_call(o->ctx, st, &o->progress);
    if (PyList_Append(o->stores, store) != 0)
        return NULL;
    ((Store *)store)->users++;
    ((Store *)store)->holds++;
    return PyLong_FromLong(index);
}

static PyObject *session_add_camera_locked(Session *o, PyObject *args)
{
    Camera *cam;
    if (!PyArg_ParseTuple(args, "O!", &CameraType, &cam) || !session_open(o))
        return NULL;
    int index = -1;
    sc_status st;
    Py_BEGIN_ALLOW_THREADS
    st = sc_session_add_camera(o->s, cam->cam, &index);
    Py_END_ALLOW_THREADS
    if (st != SC_OK)
        return raise_call(o->ctx, st, &o->progress);
    return PyLong_FromLong(index);
}

static PyObject *session_stats_locked(Session *o, PyObject *unused)
{
    (void)unused;
    if (!session_open(o))
        return NULL;
    sc_session_stats st;
    sc_session_get_stats(o->s, &st);
    return Py_BuildValue("{s:K,s:K,s:K,s:K,s:i}", "edits", (unsigned long long)st.edits,
                         "coefficients", (unsigned long long)st.coefficients, "entries",
                         (unsigned long long)st.entries, "recast", (unsigned long long)st.recast,
                         "views", sc_session_view_count(o->s));
}

static PyObject *session_table_locked(Session *o, PyObject *args)
{
    int view = 0;
    if (!PyArg_ParseTuple(args, "|i", &view) || !session_open(o))
        return NULL;
    sc_table_info t;
    sc_status st = sc_session_view_table(o->s, view, &t);
    if (st != SC_OK)
        return raise_ctx(o->ctx, st);
    return table_dict(&t);
}

static PyObject *session_take_dirty_locked(Session *o, PyObject *args)
{
    int view = 0;
    if (!PyArg_ParseTuple(args, "|i", &view) || !session_open(o))
        return NULL;
    sc_rect r;
    sc_session_take_dirty(o->s, view, &r);
    return Py_BuildValue("(iiii)", (int)r.x0, (int)r.y0, (int)r.x1, (int)r.y1);
}

/* display(view, (x0, y0, x1, y1), sigma, blend, (lo, hi), (r, g, b)) ->
 * (Y bytes, RGB bytes) of the rectangle. */
static PyObject *session_display_locked(Session *o, PyObject *args)
{
    int view;
    sc_rect r;
    sc_display d;
    sc_display_init(&d);
    if (!PyArg_ParseTuple(args, "i(iiii)dd(dd)(ddd)", &view, &r.x0, &r.y0, &r.x1, &r.y1,
                          &d.sigma, &d.blend, &d.window[0], &d.window[1], &d.color[0],
                          &d.color[1], &d.color[2]) ||
        !session_open(o))
        return NULL;
    size_t n = rect_pixels(&r);
    PyObject *Y, *rgb;
    if (!new_bytes_pair(n * 4, n * 12, &Y, &rgb))
        return NULL;
    sc_status st;
    Py_BEGIN_ALLOW_THREADS
    st = sc_session_view_display(o->s, view, &r, &d, NULL, (float *)PyBytes_AS_STRING(Y),
                                 (float *)PyBytes_AS_STRING(rgb));
    Py_END_ALLOW_THREADS
    if (st != SC_OK) {
        Py_DECREF(Y);
        Py_DECREF(rgb);
        return raise_ctx(o->ctx, st);
    }
    return Py_BuildValue("(NN)", Y, rgb);
}

/* display_planes(view, (x0, y0, x1, y1), sigma, (lo, hi)) -> (Y, S)
 * float64 bytes of the rectangle (sc_session_view_display_planes). */
static PyObject *session_display_planes_locked(Session *o, PyObject *args)
{
    int view;
    sc_rect r;
    sc_display d;
    sc_display_init(&d);
    if (!PyArg_ParseTuple(args, "i(iiii)d(dd)", &view, &r.x0, &r.y0, &r.x1, &r.y1, &d.sigma,
                          &d.window[0], &d.window[1]) ||
        !session_open(o))
        return NULL;
    size_t n = rect_pixels(&r);
    PyObject *Y, *S;
    if (!new_bytes_pair(n * 8, n * 8, &Y, &S))
        return NULL;
    sc_status st;
    Py_BEGIN_ALLOW_THREADS
    st = sc_session_view_display_planes(o->s, view, &r, &d, (double *)PyBytes_AS_STRING(Y),
                                        (double *)PyBytes_AS_STRING(S));
    Py_END_ALLOW_THREADS
    if (st != SC_OK) {
        Py_DECREF(Y);
        Py_DECREF(S);
        return raise_ctx(o->ctx, st);
    }
    return Py_BuildValue("(NN)", Y, S);
}

/* set_color(None) or set_color(sigma, tol, background, tf_q, tf_rgb,
 * opacity, colour volumes, threads, max_pieces). */
static PyObject *session_set_color_locked(Session *o, PyObject *args)
{
    if (!session_open(o))
        return NULL;
    if (PyTuple_Size(args) == 1 && PyTuple_GET_ITEM(args, 0) == Py_None) {
        sc_status st = sc_session_set_color(o->s, NULL);
        if (st != SC_OK)
            return raise_ctx(o->ctx, st);
        Py_RETURN_NONE;
    }
    sc_color_opts co;
    emission em;
    if (!set_color_parse(args, 0, &co, &em))
        return NULL;
    sc_status st;
    Py_BEGIN_ALLOW_THREADS
    st = sc_session_set_color(o->s, &co);
    Py_END_ALLOW_THREADS
    emission_release(&em);
    if (st != SC_OK)
        return raise_ctx(o->ctx, st);
    Py_RETURN_NONE;
}

static sc_status session_color_read(const void *s, int view, const sc_rect *r, double *rgba,
                                    double *err)
{
    return sc_session_view_color(s, view, r, rgba, err);
}

/* color(view, (x0, y0, x1, y1)) -> (rgba, err) bytes of the rectangle. */
static PyObject *session_color_locked(Session *o, PyObject *args)
{
    int view;
    sc_rect r;
    if (!PyArg_ParseTuple(args, "i(iiii)", &view, &r.x0, &r.y0, &r.x1, &r.y1) ||
        !session_open(o))
        return NULL;
    return color_rect(o->ctx, session_color_read, o->s, view, &r);
}

static PyObject *session_set_history_locked(Session *o, PyObject *args)
{
    unsigned long long bytes;
    if (!PyArg_ParseTuple(args, "K", &bytes) || !session_open(o))
        return NULL;
    sc_status st = sc_session_set_history(o->s, (size_t)bytes);
    if (st != SC_OK)
        return raise_ctx(o->ctx, st);
    Py_RETURN_NONE;
}

/* step(1) begins a step, step(0) ends it. */
static PyObject *session_step_locked(Session *o, PyObject *args)
{
    int begin;
    if (!PyArg_ParseTuple(args, "p", &begin) || !session_open(o))
        return NULL;
    if (begin)
        sc_session_step_begin(o->s);
    else
        sc_session_step_end(o->s);
    Py_RETURN_NONE;
}

/* undo_redo(1) undoes a step, undo_redo(0) redoes one -> dirty. */
static PyObject *session_undo_redo_locked(Session *o, PyObject *args)
{
    int undo;
    if (!PyArg_ParseTuple(args, "p", &undo) || !session_open(o))
        return NULL;
    sc_rect r;
    sc_status st = undo ? sc_session_undo(o->s, &r) : sc_session_redo(o->s, &r);
    if (st != SC_OK)
        return raise_ctx(o->ctx, st);
    return Py_BuildValue("(iiii)", (int)r.x0, (int)r.y0, (int)r.x1, (int)r.y1);
}

static PyObject *session_history_locked(Session *o, PyObject *unused)
{
    (void)unused;
    if (!session_open(o))
        return NULL;
    sc_history_info h;
    sc_session_get_history(o->s, &h);
    return Py_BuildValue("{s:L,s:L,s:K,s:K}", "undo", (long long)h.undo_steps, "redo",
                         (long long)h.redo_steps, "bytes", (unsigned long long)h.bytes,
                         "max_bytes", (unsigned long long)h.max_bytes);
}

/* set_progress(callable or None): of the later long calls. */
static PyObject *session_set_progress_locked(Session *o, PyObject *fn)
{
    if (!session_open(o) || !py_progress_replace(&o->progress, fn))
        return NULL;
    sc_session_set_progress(o->s, py_progress_fn(&o->progress), &o->progress);
    Py_RETURN_NONE;
}

static PyObject *session_close_locked(Session *o, PyObject *unused)
{
    (void)unused;
    session_close(o);
    Py_RETURN_NONE;
}

/* Every Session method runs inside the session's guard. */
#define SESSION_LOCKED(name, arg_t)                                         \
    static PyObject *Session_##name(Session *o, arg_t arg)                  \
    {                                                                        \
        if (!guard_enter(&o->g))                                             \
            return NULL;                                                     \
        PyObject *r = session_##name##_locked(o, arg);                       \
        guard_leave(&o->g);                                                  \
        return r;                                                            \
    }
SESSION_LOCKED(edit, PyObject *)
SESSION_LOCKED(brush, PyObject *)
SESSION_LOCKED(image, PyObject *)
SESSION_LOCKED(coeffs, PyObject *)
SESSION_LOCKED(add_view, PyObject *)
SESSION_LOCKED(add_camera, PyObject *)
SESSION_LOCKED(stats, PyObject *)
SESSION_LOCKED(take_dirty, PyObject *)
SESSION_LOCKED(table, PyObject *)
SESSION_LOCKED(display, PyObject *)
SESSION_LOCKED(display_planes, PyObject *)
SESSION_LOCKED(set_history, PyObject *)
SESSION_LOCKED(step, PyObject *)
SESSION_LOCKED(undo_redo, PyObject *)
SESSION_LOCKED(history, PyObject *)
SESSION_LOCKED(set_color, PyObject *)
SESSION_LOCKED(color, PyObject *)
SESSION_LOCKED(close, PyObject *)
SESSION_LOCKED(set_progress, PyObject *)
#undef SESSION_LOCKED

static PyObject *Session_edit1(Session *o, PyObject *const *args, Py_ssize_t nargs)
{
    if (!guard_enter(&o->g))
        return NULL;
    PyObject *r = session_edit1_locked(o, args, nargs);
    guard_leave(&o->g);
    return r;
}

static PyMethodDef Session_methods[] = {
    {"edit1", (PyCFunction)(void (*)(void))Session_edit1, METH_FASTCALL,
     "edit1(op, i, j, k, value) -> dirty"},
    {"edit", (PyCFunction)Session_edit, METH_VARARGS, "edit(ops, ijk, values) -> dirty"},
    {"brush", (PyCFunction)Session_brush, METH_VARARGS, "brush(op, centre, radius, amount)"},
    {"image", (PyCFunction)Session_image, METH_VARARGS, "image([view]) -> Image"},
    {"coeffs_plane", (PyCFunction)Session_coeffs, METH_NOARGS, "buffer over the coefficients"},
    {"add_view", (PyCFunction)Session_add_view, METH_VARARGS, "add_view(store, [map]) -> index"},
    {"add_camera", (PyCFunction)Session_add_camera, METH_VARARGS, "add_camera(camera) -> index"},
    {"stats", (PyCFunction)Session_stats, METH_NOARGS, "counters"},
    {"table", (PyCFunction)Session_table, METH_VARARGS,
     "table([view]) -> the view's footprint table (dict) or None"},
    {"take_dirty", (PyCFunction)Session_take_dirty, METH_VARARGS,
     "take_dirty([view]) -> (x0, y0, x1, y1) since the last take"},
    {"display", (PyCFunction)Session_display, METH_VARARGS,
     "display(view, rect, sigma, blend, window, color) -> (Y, RGB) bytes of the rectangle"},
    {"display_planes", (PyCFunction)Session_display_planes, METH_VARARGS,
     "display_planes(view, rect, sigma, window) -> (Y, S) float64 bytes of the rectangle"},
    {"set_history", (PyCFunction)Session_set_history, METH_VARARGS,
     "set_history(bytes): undo budget (0: none)"},
    {"step", (PyCFunction)Session_step, METH_VARARGS, "step(begin): begin or end an undo step"},
    {"undo_redo", (PyCFunction)Session_undo_redo, METH_VARARGS,
     "undo_redo(undo) -> dirty: undo (True) or redo (False) one step"},
    {"history", (PyCFunction)Session_history, METH_NOARGS, "undo and redo steps, bytes"},
    {"set_color", (PyCFunction)Session_set_color, METH_VARARGS,
     "set_color(None) or set_color(sigma, tol, background, tf_q, tf_rgb, opacity, colour, "
     "threads, max_pieces)"},
    {"color", (PyCFunction)Session_color, METH_VARARGS,
     "color(view, rect) -> (rgba, err) bytes of the rectangle"},
    {"close", (PyCFunction)Session_close, METH_NOARGS, "release the session"},
    {"set_progress", (PyCFunction)Session_set_progress, METH_O,
     "set_progress(callable or None): progress and cancel of later edits and views"},
    {NULL, NULL, 0, NULL}};

static PyTypeObject SessionType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "splinecast._splinecast.Session",
    .tp_basicsize = sizeof(Session),
    .tp_dealloc = (destructor)Session_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_BASETYPE,
    .tp_init = (initproc)Session_init,
    .tp_new = PyType_GenericNew,
    .tp_methods = Session_methods,
};


#ifdef SPLINECAST_HAVE_SCENES
/* ---- Scenes (built when the library has its scene layer) ---------- */

typedef struct {
    PyObject_HEAD
    sc_context *ctx;
    sc_scene *scene;
    int busy; /* calls reading it without the GIL: no patch is added then */
} Scene;

static void Scene_dealloc(Scene *o)
{
    sc_scene_destroy(o->scene);
    sc_context_destroy(o->ctx);
    Py_TYPE(o)->tp_free((PyObject *)o);
}

/* Scene() empty, or Scene(path) from a scene file. */
static int Scene_init(Scene *o, PyObject *args, PyObject *kw)
{
    (void)kw;
    const char *path = NULL;
    if (!PyArg_ParseTuple(args, "|z", &path))
        return -1;
    if (o->ctx) {
        PyErr_SetString(Error, "a Scene is initialised once");
        return -1;
    }
    if (!(o->ctx = sc_context_create(NULL))) {
        PyErr_NoMemory();
        return -1;
    }
    sc_status st = path ? sc_scene_load(o->ctx, path, &o->scene) : sc_scene_create(o->ctx, &o->scene);
    if (st != SC_OK) {
        raise_ctx(o->ctx, st);
        return -1;
    }
    return 0;
}

static PyObject *Scene_add(Scene *o, PyObject *args)
{
    Volume *vol;
    if (!PyArg_ParseTuple(args, "O!", &VolumeType, &vol))
        return NULL;
    if (o->busy) {
        PyErr_SetString(Error, "the scene is being read by another thread (a render, a "
                               "preprocess or a session being made): add patches after it");
        return NULL;
    }
    sc_volume_desc d;
    sc_volume_get_desc(vol->vol, &d);
    d.copy_coeffs = 1;
    int index = -1;
    sc_status st = sc_scene_add_patch(o->scene, &d, &index);
    if (st != SC_OK)
        return raise_ctx(o->ctx, st);
    return PyLong_FromLong(index);
}

/* set_color(p, rgb planes (3 x the patch's count, float64) or None) */
static PyObject *Scene_set_color(Scene *o, PyObject *args)
{
    int p;
    PyObject *planes;
    if (!PyArg_ParseTuple(args, "iO", &p, &planes))
        return NULL;
    if (o->busy) {
        PyErr_SetString(Error, "the scene is being read by another thread: colour it after");
        return NULL;
    }
    if (p < 0 || p >= sc_scene_patch_count(o->scene)) {
        PyErr_Format(PyExc_IndexError, "patch %d of %d", p, sc_scene_patch_count(o->scene));
        return NULL;
    }
    sc_status st;
    if (planes == Py_None) {
        st = sc_scene_set_patch_color(o->scene, p, NULL);
    } else {
        Py_buffer b;
        if (PyObject_GetBuffer(planes, &b, PyBUF_C_CONTIGUOUS) != 0)
            return NULL;
        sc_volume_desc d;
        sc_volume_get_desc(sc_scene_patch(o->scene, p), &d);
        size_t n = (size_t)d.dims[0] * d.dims[1] * d.dims[2];
        if ((size_t)b.len != 3 * n * sizeof(double)) {
            PyBuffer_Release(&b);
            PyErr_SetString(PyExc_ValueError, "colour: three float64 planes of the patch's mesh");
            return NULL;
        }
        const double *c = b.buf, *rgb[3] = {c, c + n, c + 2 * n};
        st = sc_scene_set_patch_color(o->scene, p, rgb);
        PyBuffer_Release(&b);
    }
    if (st != SC_OK)
        return raise_ctx(o->ctx, st);
    Py_RETURN_NONE;
}

static PyObject *Scene_has_color(Scene *o, PyObject *args)
{
    int p;
    if (!PyArg_ParseTuple(args, "i", &p))
        return NULL;
    return PyBool_FromLong(sc_scene_patch_has_color(o->scene, p));
}

static PyObject *Scene_count(Scene *o, PyObject *unused)
{
    (void)unused;
    return PyLong_FromLong(sc_scene_patch_count(o->scene));
}

static int scene_patch_index(Scene *o, int p)
{
    if (p < 0 || p >= sc_scene_patch_count(o->scene)) {
        PyErr_Format(PyExc_IndexError, "patch %d of %d", p, sc_scene_patch_count(o->scene));
        return 0;
    }
    return 1;
}

/* patch(p) -> (coefficients buffer (read-only), orders, domain, placement) */
static PyObject *Scene_patch(Scene *o, PyObject *args)
{
    int p;
    if (!PyArg_ParseTuple(args, "i", &p) || !scene_patch_index(o, p))
        return NULL;
    sc_volume_desc d;
    sc_volume_get_desc(sc_scene_patch(o->scene, p), &d);
    int dims[3] = {d.dims[0], d.dims[1], d.dims[2]};
    PyObject *buf = coeffs_plane((PyObject *)o, d.coeffs, dims);
    if (!buf)
        return NULL;
    PyObject *pl = PyTuple_New(12);
    for (int k = 0; pl && k < 12; k++)
        PyTuple_SET_ITEM(pl, k, PyFloat_FromDouble(d.placement[k]));
    return Py_BuildValue("(N(iii)iN)", buf, d.order[0], d.order[1], d.order[2], (int)d.domain, pl);
}

/* patch_color(p) -> bytes of its colour volume, R G B a coefficient in the
 * patch's C order (a copy: the scene's own go when it is set again), or
 * None. */
static PyObject *Scene_patch_color(Scene *o, PyObject *args)
{
    int p;
    if (!PyArg_ParseTuple(args, "i", &p) || !scene_patch_index(o, p))
        return NULL;
    if (!sc_scene_patch_has_color(o->scene, p))
        Py_RETURN_NONE;
    sc_volume_desc d;
    sc_volume_get_desc(sc_scene_patch(o->scene, p), &d);
    size_t m = (size_t)d.dims[0] * d.dims[1] * d.dims[2];
    PyObject *out = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)(3 * m * sizeof(double)));
    if (!out)
        return NULL;
    double *rgb = (double *)PyBytes_AS_STRING(out);
    for (int c = 0; c < 3; c++) {
        const double *ch = sc_scene_patch_color_coeffs(o->scene, p, c);
        for (size_t i = 0; i < m; i++)
            rgb[3 * i + c] = ch[i];
    }
    return out;
}

/* camera(width, height, axis, dir, up, center, pixel_size, eye, target,
 * fovy): framing the whole scene. */
static PyObject *Scene_camera(Scene *o, PyObject *args)
{
    int w, h;
    const char *axis;
    PyObject *dir, *up, *center, *pix, *eye, *target;
    double fovy, zoom;
    if (!PyArg_ParseTuple(args, "iizOOOOOOdd", &w, &h, &axis, &dir, &up, &center, &pix, &eye,
                          &target, &fovy, &zoom))
        return NULL;
    sc_camera_desc d;
    if (!camera_desc_build(w, h, axis, dir, up, center, pix, eye, target, fovy, zoom, NULL, &d))
        return NULL;
    sc_camera *cam = NULL;
    sc_status st = sc_scene_camera(o->scene, &d, &cam); /* in the scene's context */
    if (st != SC_OK)
        return raise_ctx(o->ctx, st);
    return camera_kept(cam, (PyObject *)o);
}

/* render(camera, shading, iso, threads, setup) -> Image */
static PyObject *Scene_render(Scene *o, PyObject *args)
{
    Camera *cam;
    int shading, threads, setup, extremum;
    PyObject *surface, *progress = Py_None;
    py_progress pp;
    if (!PyArg_ParseTuple(args, "O!pO!iii|O", &CameraType, &cam, &shading, &PyTuple_Type,
                          &surface, &extremum, &threads, &setup, &progress) ||
        !py_progress_parse(progress, &pp))
        return NULL;
    sc_render_opts ro;
    sc_render_opts_init(&ro);
    if (!parse_surface(surface, &ro.surface))
        return NULL;
    ro.progress = py_progress_fn(&pp);
    ro.progress_user = &pp;
    sc_camera_info ci;
    sc_camera_get_info(cam->cam, &ci);
    Image *img = image_new(ci.width, ci.height);
    if (!img)
        return NULL;
    ro.shading = shading;
    ro.extremum = (sc_extremum)extremum;
    ro.threads = threads;
    sc_status st;
    o->busy++;
    Py_BEGIN_ALLOW_THREADS
    st = sc_scene_render(o->scene, cam->cam, &ro, (sc_ray_setup)setup, img->img);
    Py_END_ALLOW_THREADS
    o->busy--;
    if (st != SC_OK) {
        Py_DECREF(img);
        return raise_call(o->ctx, st, &pp);
    }
    return (PyObject *)img;
}

static sc_status scene_color(const void *scene, const sc_camera *cam, const sc_color_opts *co,
                             int setup, double *rgba, double *err)
{
    return sc_scene_render_color(scene, cam, co, (sc_ray_setup)setup, rgba, err);
}

/* render_color(cam, sigma, tol, (br, bg, bb), tf_q, tf_rgb, opacity,
 * threads, max_pieces, setup[, progress]) -> (rgba bytes, err bytes). */
static PyObject *Scene_render_color(Scene *o, PyObject *args)
{
    Camera *cam;
    sc_color_opts co;
    sc_color_opts_init(&co);
    PyObject *tfq, *tfrgb, *progress = Py_None;
    double opacity;
    long long pieces;
    int setup;
    py_progress pp;
    if (!PyArg_ParseTuple(args, "O!dd(ddd)OOdiLi|O", &CameraType, &cam, &co.sigma, &co.tol,
                          &co.background[0], &co.background[1], &co.background[2], &tfq,
                          &tfrgb, &opacity, &co.threads, &pieces, &setup, &progress) ||
        !py_progress_parse(progress, &pp))
        return NULL;
    co.max_pieces = pieces;
    emission em;
    memset(&em, 0, sizeof em); /* tf_q None: each patch's colour volume */
    if (tfq != Py_None && !emission_parse(tfq, tfrgb, opacity, Py_None, &co, &em))
        return NULL;
    return color_images(o->ctx, scene_color, o->scene, setup, cam, &co, &em, &pp, &o->busy);
}

/* preprocess(camera, path, bits, bound, seed, threads, brick, mem) */
static PyObject *Scene_preprocess(Scene *o, PyObject *args)
{
    Camera *cam;
    const char *path;
    sc_preprocess_opts po;
    sc_preprocess_opts_init(&po);
    unsigned long long seed;
    Py_ssize_t mem;
    int bound;
    PyObject *progress = Py_None;
    py_progress pp;
    if (!PyArg_ParseTuple(args, "O!siiKiin|O", &CameraType, &cam, &path, &po.bits, &bound,
                          &seed, &po.threads, &po.brick, &mem, &progress) ||
        !py_progress_parse(progress, &pp))
        return NULL;
    po.progress = py_progress_fn(&pp);
    po.progress_user = &pp;
    po.bound = (sc_bound_mode)bound;
    po.seed = seed;
    if (mem > 0)
        po.mem_budget = (size_t)mem;
    sc_status st;
    o->busy++;
    Py_BEGIN_ALLOW_THREADS
    st = sc_scene_preprocess(o->scene, cam->cam, path, &po);
    Py_END_ALLOW_THREADS
    o->busy--;
    if (st != SC_OK)
        return raise_call(o->ctx, st, &pp); /* the patches report into the scene's context */
    Py_RETURN_NONE;
}

static PyMethodDef Scene_methods[] = {
    {"add", (PyCFunction)Scene_add, METH_VARARGS, "add(volume) -> patch index (copied)"},
    {"set_color", (PyCFunction)Scene_set_color, METH_VARARGS,
     "set_color(p, planes or None): patch p's colour volume (copied)"},
    {"has_color", (PyCFunction)Scene_has_color, METH_VARARGS, "has_color(p)"},
    {"patch_color", (PyCFunction)Scene_patch_color, METH_VARARGS,
     "patch_color(p) -> bytes (R G B a coefficient) or None"},
    {"count", (PyCFunction)Scene_count, METH_NOARGS, "the number of patches"},
    {"patch", (PyCFunction)Scene_patch, METH_VARARGS, "patch(p) -> (coeffs, orders, domain, placement)"},
    {"camera", (PyCFunction)Scene_camera, METH_VARARGS, "a camera framing the scene"},
    {"render_color", (PyCFunction)Scene_render_color, METH_VARARGS,
     "render_color(cam, sigma, tol, background, tf_q, tf_rgb, opacity, threads, max_pieces, "
     "setup[, progress]) -> (rgba, err)"},
    {"render", (PyCFunction)Scene_render, METH_VARARGS,
     "render(camera, shading, surface, extremum, threads, setup)"},
    {"preprocess", (PyCFunction)Scene_preprocess, METH_VARARGS, "one store over all patches"},
    {NULL, NULL, 0, NULL}};

static PyTypeObject SceneType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "splinecast._splinecast.Scene",
    .tp_basicsize = sizeof(Scene),
    .tp_dealloc = (destructor)Scene_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_init = (initproc)Scene_init,
    .tp_new = PyType_GenericNew,
    .tp_methods = Scene_methods,
};

typedef struct {
    PyObject_HEAD
    sc_context *ctx;
    sc_scene_store *store;
    int users;  /* open scene sessions reading it */
    int holds;  /* C scene sessions reading it, closed ones kept by a buffer too */
    int busy;   /* calls running without the GIL */
    int closed; /* close() was called; freed when holds reaches 0 */
} SceneStore;

static void scene_store_unhold(SceneStore *o)
{
    if (--o->holds == 0 && o->closed && o->store) {
        sc_scene_store_close(o->store);
        o->store = NULL;
    }
}

static void SceneStore_dealloc(SceneStore *o)
{
    sc_scene_store_close(o->store);
    sc_context_destroy(o->ctx);
    Py_TYPE(o)->tp_free((PyObject *)o);
}

static int SceneStore_init(SceneStore *o, PyObject *args, PyObject *kw)
{
    (void)kw;
    const char *path;
    Py_ssize_t mem;
    if (!PyArg_ParseTuple(args, "sn", &path, &mem))
        return -1;
    if (o->ctx) {
        PyErr_SetString(Error, "a SceneStore is initialised once");
        return -1;
    }
    if (!(o->ctx = sc_context_create(NULL))) {
        PyErr_NoMemory();
        return -1;
    }
    sc_store_open_opts oo;
    sc_store_open_opts_init(&oo);
    if (mem > 0)
        oo.mem_budget = (size_t)mem;
    sc_status st;
    Py_BEGIN_ALLOW_THREADS
    st = sc_scene_store_open(o->ctx, path, &oo, &o->store);
    Py_END_ALLOW_THREADS
    if (st != SC_OK) {
        raise_ctx(o->ctx, st);
        return -1;
    }
    return 0;
}

static int scene_store_open(SceneStore *o)
{
    if (!o->store || o->closed) {
        PyErr_SetString(Error, "the scene store is closed");
        return 0;
    }
    return 1;
}

static PyObject *SceneStore_close(SceneStore *o, PyObject *unused)
{
    (void)unused;
    if (o->users) {
        PyErr_SetString(Error, "the scene store is in use by a session: close the session first");
        return NULL;
    }
    if (o->busy) {
        PyErr_SetString(Error, "the scene store is in use by another thread: close it when that "
                               "call has returned");
        return NULL;
    }
    o->closed = 1;
    if (o->holds == 0 && o->store) {
        sc_scene_store_close(o->store);
        o->store = NULL;
    }
    Py_RETURN_NONE;
}

/* numbering() -> [first coefficient of each patch..., total] */
static PyObject *SceneStore_numbering(SceneStore *o, PyObject *unused)
{
    (void)unused;
    if (!scene_store_open(o))
        return NULL;
    int n = sc_scene_store_patch_count(o->store);
    PyObject *l = PyList_New(n + 1);
    for (int p = 0; l && p <= n; p++)
        PyList_SET_ITEM(l, p,
                        PyLong_FromUnsignedLongLong(sc_scene_store_first_coefficient(o->store, p)));
    return l;
}

static PyObject *SceneStore_camera(SceneStore *o, PyObject *unused)
{
    (void)unused;
    if (!scene_store_open(o))
        return NULL;
    sc_camera *cam = NULL;
    sc_status st = sc_scene_store_camera(o->store, &cam); /* in the store's context */
    if (st != SC_OK)
        return raise_ctx(o->ctx, st);
    return camera_kept(cam, (PyObject *)o);
}

static PyObject *SceneStore_render(SceneStore *o, PyObject *args)
{
    Scene *scene;
    int threads;
    PyObject *progress = Py_None;
    py_progress pp;
    if (!PyArg_ParseTuple(args, "O!i|O", &SceneType, &scene, &threads, &progress) ||
        !py_progress_parse(progress, &pp) || !scene_store_open(o))
        return NULL;
    sc_store_render_opts ro;
    sc_store_render_opts_init(&ro);
    ro.threads = threads;
    ro.progress = py_progress_fn(&pp);
    ro.progress_user = &pp;
    sc_store_info in;
    sc_store_get_info(sc_scene_store_patch(o->store, 0), &in);
    Image *img = image_new(in.camera.width, in.camera.height);
    if (!img)
        return NULL;
    sc_status st;
    o->busy++;
    scene->busy++;
    Py_BEGIN_ALLOW_THREADS
    st = sc_scene_store_render_with(o->store, scene->scene, &ro, img->img);
    Py_END_ALLOW_THREADS
    o->busy--;
    scene->busy--;
    if (st != SC_OK) {
        Py_DECREF(img);
        return raise_call(o->ctx, st, &pp);
    }
    return (PyObject *)img;
}

static PyMethodDef SceneStore_methods[] = {
    {"close", (PyCFunction)SceneStore_close, METH_NOARGS, "close the store"},
    {"numbering", (PyCFunction)SceneStore_numbering, METH_NOARGS,
     "global number of each patch's first coefficient, then the total"},
    {"camera", (PyCFunction)SceneStore_camera, METH_NOARGS, "the store's camera"},
    {"render", (PyCFunction)SceneStore_render, METH_VARARGS, "render(scene, threads) -> Image"},
    {NULL, NULL, 0, NULL}};

static PyTypeObject SceneStoreType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "splinecast._splinecast.SceneStore",
    .tp_basicsize = sizeof(SceneStore),
    .tp_dealloc = (destructor)SceneStore_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_init = (initproc)SceneStore_init,
    .tp_new = PyType_GenericNew,
    .tp_methods = SceneStore_methods,
};

typedef struct {
    PyObject_HEAD
    sc_context *ctx;
    sc_scene_session *s;
    PyObject *store; /* the SceneStore it reads, or NULL */
    sc_scene_edit *scratch;
    size_t scratch_cap;
    guard g;
    int closed;  /* close() was called */
    int exports; /* live buffers over coefficients */
    py_progress progress; /* of create and later edits; owns fn */
} SceneSession;

/* As for Session: the C scene session goes with the last buffer. */
static void scene_session_free_c(SceneSession *o)
{
    if (!o->s)
        return;
    sc_scene_session_destroy(o->s);
    o->s = NULL;
    if (o->store)
        scene_store_unhold((SceneStore *)o->store);
}

static void scene_session_close(SceneSession *o)
{
    if (!o->closed && o->s && o->store)
        ((SceneStore *)o->store)->users--;
    o->closed = 1;
    if (o->exports == 0)
        scene_session_free_c(o);
}

static void scene_session_plane_released(PyObject *owner)
{
    SceneSession *o = (SceneSession *)owner;
    if (--o->exports == 0 && o->closed)
        scene_session_free_c(o);
}

static void SceneSession_dealloc(SceneSession *o)
{
    scene_session_close(o);
    scene_session_free_c(o);
    Py_XDECREF(o->store);
    PyMem_Free(o->scratch);
    Py_XDECREF(o->progress.fn);
    sc_context_destroy(o->ctx);
    guard_free(&o->g);
    Py_TYPE(o)->tp_free((PyObject *)o);
}

/* SceneSession(store or None, scene, camera or None, mode, sigma,
 * shading, iso, threads) */
static int SceneSession_init(SceneSession *o, PyObject *args, PyObject *kw)
{
    (void)kw;
    PyObject *store, *camera;
    Scene *scene;
    sc_session_opts so;
    sc_session_opts_init(&so);
    int mode, shading;
    PyObject *surface, *progress = Py_None;
    if (!PyArg_ParseTuple(args, "OO!OidpO!i|Oi", &store, &SceneType, &scene, &camera, &mode,
                          &so.sigma, &shading, &PyTuple_Type, &surface, &so.threads,
                          &progress, &so.table_nodes) ||
        !parse_surface(surface, &so.surface))
        return -1;
    if (o->ctx || o->g.lock) {
        PyErr_SetString(Error, "a SceneSession is initialised once");
        return -1;
    }
    py_progress *pp = &o->progress;
    if (!py_progress_replace(pp, progress))
        return -1;
    so.progress = py_progress_fn(pp);
    so.progress_user = pp;
    so.mode = (sc_update_mode)mode;
    so.shading = shading;
    if (!guard_init(&o->g))
        return -1;
    if (!(o->ctx = sc_context_create(NULL))) {
        PyErr_NoMemory();
        return -1;
    }
    sc_status st;
    if (store != Py_None) {
        if (!PyObject_TypeCheck(store, &SceneStoreType) || !scene_store_open((SceneStore *)store)) {
            if (!PyErr_Occurred())
                PyErr_SetString(PyExc_TypeError, "store must be a SceneStore");
            return -1;
        }
        ((SceneStore *)store)->busy++;
        scene->busy++;
        Py_BEGIN_ALLOW_THREADS
        st = sc_scene_session_create(o->ctx, ((SceneStore *)store)->store, scene->scene, &so,
                                     &o->s);
        Py_END_ALLOW_THREADS
        ((SceneStore *)store)->busy--;
        scene->busy--;
        if (st == SC_OK) {
            Py_INCREF(store);
            o->store = store;
            ((SceneStore *)store)->users++;
            ((SceneStore *)store)->holds++;
        }
    } else {
        if (!PyObject_TypeCheck(camera, &CameraType)) {
            PyErr_SetString(PyExc_TypeError, "a storeless scene session takes a Camera");
            return -1;
        }
        scene->busy++;
        Py_BEGIN_ALLOW_THREADS
        st = sc_scene_session_create_storeless(o->ctx, scene->scene, ((Camera *)camera)->cam,
                                               &so, &o->s);
        Py_END_ALLOW_THREADS
        scene->busy--;
    }
    if (st != SC_OK) {
        raise_call(o->ctx, st, pp);
        return -1;
    }
    sc_scene_session_set_progress(o->s, so.progress, so.progress_user);
    return 0;
}

static int scene_session_open(SceneSession *o)
{
    if (!o->s || o->closed) {
        PyErr_SetString(Error, "the scene session is closed");
        return 0;
    }
    return 1;
}

/* edit(ops int32[n], patches int32[n], ijk int32[n*3], values float64[n]) */
static PyObject *scene_session_edit_locked(SceneSession *o, PyObject *args)
{
    PyObject *obj[4];
    if (!PyArg_ParseTuple(args, "OOOO", &obj[0], &obj[1], &obj[2], &obj[3]) ||
        !scene_session_open(o))
        return NULL;
    Py_buffer b[4];
    int got = 0;
    PyObject *result = NULL;
    for (; got < 4; got++)
        if (PyObject_GetBuffer(obj[got], &b[got], PyBUF_C_CONTIGUOUS) != 0)
            goto out;
    size_t n = (size_t)(b[3].len / 8);
    if ((size_t)b[0].len != 4 * n || (size_t)b[1].len != 4 * n || (size_t)b[2].len != 12 * n) {
        PyErr_SetString(PyExc_ValueError, "ops, patches (int32, n), ijk (int32, n x 3), values "
                                          "(float64, n)");
        goto out;
    }
    if (n > o->scratch_cap) {
        sc_scene_edit *e = PyMem_Realloc(o->scratch, n * sizeof *e);
        if (!e) {
            PyErr_NoMemory();
            goto out;
        }
        o->scratch = e;
        o->scratch_cap = n;
    }
    const int32_t *op = b[0].buf, *pa = b[1].buf, *ix = b[2].buf;
    const double *v = b[3].buf;
    for (size_t x = 0; x < n; x++)
        o->scratch[x] = (sc_scene_edit){(sc_edit_op)op[x], pa[x], ix[3 * x], ix[3 * x + 1],
                                        ix[3 * x + 2], v[x]};
    sc_rect r;
    sc_status st;
    Py_BEGIN_ALLOW_THREADS
    st = sc_scene_session_edit(o->s, o->scratch, n, &r);
    Py_END_ALLOW_THREADS
    result = st == SC_OK ? rect(&r) : raise_call(o->ctx, st, &o->progress);
out:
    for (int k = 0; k < got; k++)
        PyBuffer_Release(&b[k]);
    return result;
}

static PyObject *scene_session_brush_locked(SceneSession *o, PyObject *args)
{
    sc_brush b;
    int op;
    if (!PyArg_ParseTuple(args, "i(ddd)dd", &op, &b.center[0], &b.center[1], &b.center[2],
                          &b.radius, &b.amount) ||
        !scene_session_open(o))
        return NULL;
    b.op = (sc_brush_op)op;
    sc_rect r;
    sc_status st;
    Py_BEGIN_ALLOW_THREADS
    st = sc_scene_session_brush(o->s, &b, &r);
    Py_END_ALLOW_THREADS
    if (st != SC_OK)
        return raise_call(o->ctx, st, &o->progress);
    return rect(&r);
}

static PyObject *scene_session_image_locked(SceneSession *o, PyObject *unused)
{
    (void)unused;
    if (!scene_session_open(o))
        return NULL;
    int32_t w, h;
    sc_scene_session_size(o->s, &w, &h);
    Image *img = image_new(w, h);
    if (!img)
        return NULL;
    sc_status st = sc_scene_session_image(o->s, img->img);
    if (st != SC_OK) {
        Py_DECREF(img);
        return raise_ctx(o->ctx, st);
    }
    return (PyObject *)img;
}

/* coeffs_plane(p): read-only buffer over patch p's current coefficients */
static PyObject *scene_session_coeffs_locked(SceneSession *o, PyObject *args)
{
    int p;
    if (!PyArg_ParseTuple(args, "i", &p) || !scene_session_open(o))
        return NULL;
    const double *c = sc_scene_session_coeffs(o->s, p, NULL);
    if (!c) {
        PyErr_Format(PyExc_IndexError, "patch %d of %d", p, sc_scene_session_patch_count(o->s));
        return NULL;
    }
    /* the patch's mesh: from the count alone it is ambiguous, so the
     * Python layer reshapes; here a flat (n, 1, 1) buffer */
    size_t count = 0;
    sc_scene_session_coeffs(o->s, p, &count);
    int dims[3] = {(int)count, 1, 1};
    Plane *pl = (Plane *)coeffs_plane((PyObject *)o, c, dims);
    if (pl) {
        pl->released = scene_session_plane_released;
        o->exports++;
    }
    return (PyObject *)pl;
}

static PyObject *scene_session_stats_locked(SceneSession *o, PyObject *unused)
{
    (void)unused;
    if (!scene_session_open(o))
        return NULL;
    sc_session_stats st;
    sc_scene_session_get_stats(o->s, &st);
    return Py_BuildValue("{s:K,s:K,s:K,s:K,s:i}", "edits", (unsigned long long)st.edits,
                         "coefficients", (unsigned long long)st.coefficients, "entries",
                         (unsigned long long)st.entries, "recast", (unsigned long long)st.recast,
                         "patches", sc_scene_session_patch_count(o->s));
}

/* set_color(None) or set_color(sigma, tol, background, tf_q, tf_rgb,
 * opacity, threads, max_pieces). */
static PyObject *scene_session_set_color_locked(SceneSession *o, PyObject *args)
{
    if (!scene_session_open(o))
        return NULL;
    if (PyTuple_Size(args) == 1 && PyTuple_GET_ITEM(args, 0) == Py_None) {
        sc_status st = sc_scene_session_set_color(o->s, NULL);
        if (st != SC_OK)
            return raise_ctx(o->ctx, st);
        Py_RETURN_NONE;
    }
    sc_color_opts co;
    emission em;
    if (!set_color_parse(args, 1, &co, &em))
        return NULL;
    sc_status st;
    Py_BEGIN_ALLOW_THREADS
    st = sc_scene_session_set_color(o->s, &co);
    Py_END_ALLOW_THREADS
    emission_release(&em);
    if (st != SC_OK)
        return raise_ctx(o->ctx, st);
    Py_RETURN_NONE;
}

static sc_status scene_session_color_read(const void *s, int view, const sc_rect *r,
                                          double *rgba, double *err)
{
    (void)view;
    return sc_scene_session_color(s, r, rgba, err);
}

/* color((x0, y0, x1, y1)) -> (rgba, err) bytes of the rectangle. */
static PyObject *scene_session_color_locked(SceneSession *o, PyObject *args)
{
    sc_rect r;
    if (!PyArg_ParseTuple(args, "(iiii)", &r.x0, &r.y0, &r.x1, &r.y1) || !scene_session_open(o))
        return NULL;
    return color_rect(o->ctx, scene_session_color_read, o->s, 0, &r);
}

static PyObject *scene_session_set_progress_locked(SceneSession *o, PyObject *fn)
{
    if (!scene_session_open(o) || !py_progress_replace(&o->progress, fn))
        return NULL;
    sc_scene_session_set_progress(o->s, py_progress_fn(&o->progress), &o->progress);
    Py_RETURN_NONE;
}

static PyObject *scene_session_close_locked(SceneSession *o, PyObject *unused)
{
    (void)unused;
    scene_session_close(o);
    Py_RETURN_NONE;
}

/* Every SceneSession method runs inside the session's guard. */
#define SCENE_SESSION_LOCKED(name)                                          \
    static PyObject *SceneSession_##name(SceneSession *o, PyObject *arg)    \
    {                                                                        \
        if (!guard_enter(&o->g))                                             \
            return NULL;                                                     \
        PyObject *r = scene_session_##name##_locked(o, arg);                 \
        guard_leave(&o->g);                                                  \
        return r;                                                            \
    }
SCENE_SESSION_LOCKED(edit)
SCENE_SESSION_LOCKED(brush)
SCENE_SESSION_LOCKED(image)
SCENE_SESSION_LOCKED(coeffs)
SCENE_SESSION_LOCKED(stats)
SCENE_SESSION_LOCKED(close)
SCENE_SESSION_LOCKED(set_progress)
SCENE_SESSION_LOCKED(set_color)
SCENE_SESSION_LOCKED(color)
#undef SCENE_SESSION_LOCKED

static PyMethodDef SceneSession_methods[] = {
    {"edit", (PyCFunction)SceneSession_edit, METH_VARARGS,
     "edit(ops, patches, ijk, values) -> dirty"},
    {"brush", (PyCFunction)SceneSession_brush, METH_VARARGS, "brush(op, centre, radius, amount)"},
    {"image", (PyCFunction)SceneSession_image, METH_NOARGS, "image() -> Image"},
    {"coeffs_plane", (PyCFunction)SceneSession_coeffs, METH_VARARGS,
     "buffer over patch p's coefficients"},
    {"stats", (PyCFunction)SceneSession_stats, METH_NOARGS, "counters"},
    {"close", (PyCFunction)SceneSession_close, METH_NOARGS, "release the session"},
    {"set_progress", (PyCFunction)SceneSession_set_progress, METH_O,
     "set_progress(callable or None): progress and cancel of later edits"},
    {"set_color", (PyCFunction)SceneSession_set_color, METH_VARARGS,
     "set_color(None) or set_color(sigma, tol, background, tf_q, tf_rgb, opacity, threads, "
     "max_pieces)"},
    {"color", (PyCFunction)SceneSession_color, METH_VARARGS,
     "color(rect) -> (rgba, err) bytes of the rectangle"},
    {NULL, NULL, 0, NULL}};

static PyTypeObject SceneSessionType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "splinecast._splinecast.SceneSession",
    .tp_basicsize = sizeof(SceneSession),
    .tp_dealloc = (destructor)SceneSession_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_init = (initproc)SceneSession_init,
    .tp_new = PyType_GenericNew,
    .tp_methods = SceneSession_methods,
};
#endif

/* ---- fitting samples ---------------------------------------------- */

static int fit_layout_args(PyObject *args, sc_context *ctx, sc_fit_layout *L, PyObject **rest)
{
    int32_t n[3], o[3];
    if (!PyArg_ParseTuple(args, "(iii)(iii)|O", &n[0], &n[1], &n[2], &o[0], &o[1], &o[2], rest))
        return 0;
    sc_status st = sc_fit_layout_make(ctx, n, o, L);
    if (st != SC_OK) {
        raise_ctx(ctx, st);
        return 0;
    }
    return 1;
}

/* fit_layout(samples, orders) -> {pad, dims, shift} */
static PyObject *py_fit_layout(PyObject *self, PyObject *args)
{
    (void)self;
    sc_context *ctx = sc_context_create(NULL);
    if (!ctx)
        return PyErr_NoMemory();
    sc_fit_layout L;
    PyObject *rest = NULL, *r = NULL;
    if (fit_layout_args(args, ctx, &L, &rest))
        r = Py_BuildValue("{s:(iii),s:(iii),s:(ddd)}", "pad", L.pad[0], L.pad[1], L.pad[2], "dims",
                          L.dims[0], L.dims[1], L.dims[2], "shift", L.shift[0], L.shift[1],
                          L.shift[2]);
    sc_context_destroy(ctx);
    return r;
}

/* fit_inplace(samples, orders, mesh (writable float64, the layout's dims,
 * samples in place), threads) */
static PyObject *py_fit_inplace(PyObject *self, PyObject *args)
{
    (void)self;
    int32_t n[3], o[3];
    PyObject *mesh;
    int threads;
    if (!PyArg_ParseTuple(args, "(iii)(iii)Oi", &n[0], &n[1], &n[2], &o[0], &o[1], &o[2], &mesh,
                          &threads))
        return NULL;
    sc_context *ctx = sc_context_create(NULL);
    if (!ctx)
        return PyErr_NoMemory();
    sc_fit_layout L;
    sc_status st = sc_fit_layout_make(ctx, n, o, &L);
    PyObject *r = NULL;
    Py_buffer b;
    if (st != SC_OK) {
        raise_ctx(ctx, st);
    } else if (get_coeffs(mesh, &b, 1)) {
        if (b.shape[0] != L.dims[0] || b.shape[1] != L.dims[1] || b.shape[2] != L.dims[2]) {
            PyErr_Format(PyExc_ValueError, "the mesh must have shape (%d, %d, %d)", L.dims[0],
                         L.dims[1], L.dims[2]);
        } else {
            sc_fit_opts fo;
            sc_fit_opts_init(&fo);
            memcpy(fo.order, o, sizeof o);
            fo.threads = threads;
            Py_BEGIN_ALLOW_THREADS
            st = sc_fit_inplace(ctx, b.buf, &L, &fo);
            Py_END_ALLOW_THREADS
            if (st != SC_OK)
                raise_ctx(ctx, st);
            else
                r = Py_NewRef(Py_None);
        }
        PyBuffer_Release(&b);
    }
    sc_context_destroy(ctx);
    return r;
}

/* fit_placement(samples, orders, affine 12 numbers or None) -> 12-tuple */
static PyObject *py_fit_placement(PyObject *self, PyObject *args)
{
    (void)self;
    sc_context *ctx = sc_context_create(NULL);
    if (!ctx)
        return PyErr_NoMemory();
    sc_fit_layout L;
    PyObject *aff = Py_None, *r = NULL;
    if (fit_layout_args(args, ctx, &L, &aff)) {
        double m[12], pl[12];
        int ok = 1;
        if (aff && aff != Py_None) {
            PyObject *seq = PySequence_Fast(aff, "affine must be 12 numbers");
            ok = seq && PySequence_Fast_GET_SIZE(seq) == 12;
            for (int k = 0; ok && k < 12; k++)
                m[k] = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(seq, k));
            Py_XDECREF(seq);
            if (ok && PyErr_Occurred())
                ok = 0;
            else if (!ok && !PyErr_Occurred())
                PyErr_SetString(PyExc_ValueError, "affine must be 12 numbers (row-major [M|t])");
        }
        if (ok) {
            sc_fit_placement(&L, aff && aff != Py_None ? m : NULL, pl);
            r = PyTuple_New(12);
            for (int k = 0; r && k < 12; k++)
                PyTuple_SET_ITEM(r, k, PyFloat_FromDouble(pl[k]));
        }
    }
    sc_context_destroy(ctx);
    return r;
}

/* ---- sampled volumes in (the samples layer) ------------------------ */

typedef struct {
    PyObject_HEAD
    sc_context *ctx;
    sc_samples *s;
    PyObject *slices; /* keeps the slice paths alive (bytes list) */
    const char **paths;
    guard g;
} SamplesFile;

static void SamplesFile_dealloc(SamplesFile *o)
{
    sc_samples_close(o->s);
    PyMem_Free(o->paths);
    Py_XDECREF(o->slices);
    sc_context_destroy(o->ctx);
    guard_free(&o->g);
    Py_TYPE(o)->tp_free((PyObject *)o);
}

/* SamplesFile(path, format, shape or None, dtype or None, big, fortran,
 * spacing or None, frame, nan_as or None, slices or None) */
static int SamplesFile_init(SamplesFile *o, PyObject *args, PyObject *kw)
{
    (void)kw;
    PyObject *path, *shape, *spacing, *nan_as, *slices;
    const char *dtype;
    int format, big, fortran, frame;
    if (!PyArg_ParseTuple(args, "O&iOzppOiOO", PyUnicode_FSConverter, &path, &format, &shape,
                          &dtype, &big, &fortran, &spacing, &frame, &nan_as, &slices))
        return -1;
    int r = -1;
    if (o->ctx) {
        PyErr_SetString(Error, "a SamplesFile is initialised once");
        goto out;
    }
    if (!guard_init(&o->g))
        goto out;
    if (!(o->ctx = sc_context_create(NULL))) {
        PyErr_NoMemory();
        goto out;
    }
    sc_samples_opts so;
    sc_samples_opts_init(&so);
    so.format = (sc_samples_format)format;
    so.dtype = dtype;
    so.big_endian = big;
    so.fortran = fortran;
    so.frame = frame;
    if (shape != Py_None && !PyArg_ParseTuple(shape, "LLL", &so.shape[0], &so.shape[1],
                                              &so.shape[2]))
        goto out;
    if (spacing != Py_None) {
        if (!PyArg_ParseTuple(spacing, "ddd", &so.spacing[0], &so.spacing[1], &so.spacing[2]))
            goto out;
        so.has_spacing = 1;
    }
    if (nan_as != Py_None) {
        so.nan_as = PyFloat_AsDouble(nan_as);
        if (PyErr_Occurred())
            goto out;
        so.has_nan_as = 1;
    }
    if (slices != Py_None) {
        if (!(o->slices = PyList_New(0)))
            goto out;
        PyObject *seq = PySequence_Fast(slices, "slices must be a list of paths");
        if (!seq)
            goto out;
        Py_ssize_t n = PySequence_Fast_GET_SIZE(seq);
        o->paths = PyMem_Calloc((size_t)n + 1, sizeof *o->paths);
        for (Py_ssize_t k = 0; o->paths && k < n; k++) {
            PyObject *b = NULL;
            if (!PyUnicode_FSConverter(PySequence_Fast_GET_ITEM(seq, k), &b) ||
                PyList_Append(o->slices, b) != 0) {
                Py_XDECREF(b);
                Py_DECREF(seq);
                goto out;
            }
            o->paths[k] = PyBytes_AS_STRING(b);
            Py_DECREF(b);
        }
        Py_DECREF(seq);
        if (!o->paths) {
            PyErr_NoMemory();
            goto out;
        }
        so.slices = o->paths;
        so.nslices = (size_t)n;
    }
    sc_status st;
    const char *p = PyBytes_AS_STRING(path);
    Py_BEGIN_ALLOW_THREADS
    st = sc_samples_open(o->ctx, p, &so, &o->s);
    Py_END_ALLOW_THREADS
    if (st != SC_OK) {
        raise_ctx(o->ctx, st);
        goto out;
    }
    r = 0;
out:
    Py_DECREF(path);
    return r;
}

static PyObject *SamplesFile_info(SamplesFile *o, PyObject *unused)
{
    (void)unused;
    sc_samples_info in;
    sc_samples_get_info(o->s, &in);
    PyObject *aff = PyTuple_New(12);
    for (int k = 0; aff && k < 12; k++)
        PyTuple_SET_ITEM(aff, k, PyFloat_FromDouble(in.affine[k]));
    return Py_BuildValue("{s:(LLL),s:N,s:s,s:s,s:s,s:d,s:d,s:L}", "shape", (long long)in.dims[0],
                         (long long)in.dims[1], (long long)in.dims[2], "affine", aff, "format",
                         in.format, "dtype", in.dtype, "affine_source", in.affine_source, "scale",
                         in.scale, "offset", in.offset, "frames", (long long)in.frames);
}

/* read_into(array (writable float64 3-D), (i0, j0, k0)): the samples into
 * array[i0:, j0:, k0:] (any strides) */
static PyObject *samples_read_into_locked(SamplesFile *o, PyObject *args)
{
    PyObject *arr;
    Py_ssize_t at[3];
    if (!PyArg_ParseTuple(args, "O(nnn)", &arr, &at[0], &at[1], &at[2]))
        return NULL;
    Py_buffer b;
    if (PyObject_GetBuffer(arr, &b, PyBUF_STRIDES | PyBUF_FORMAT | PyBUF_WRITABLE) != 0)
        return NULL;
    PyObject *r = NULL;
    sc_samples_info in;
    sc_samples_get_info(o->s, &in);
    int ok = b.ndim == 3 && b.itemsize == 8 && b.format && !strcmp(b.format, "d");
    for (int a = 0; ok && a < 3; a++)
        ok = at[a] >= 0 && at[a] + in.dims[a] <= b.shape[a] && b.strides[a] % 8 == 0;
    if (!ok) {
        PyErr_SetString(PyExc_ValueError, "read_into: a float64 3-D array holding the samples at "
                                          "the offset");
    } else {
        ptrdiff_t st3[3];
        double *dst = b.buf;
        for (int a = 0; a < 3; a++) {
            st3[a] = b.strides[a] / 8;
            dst += at[a] * st3[a];
        }
        sc_status st;
        Py_BEGIN_ALLOW_THREADS
        st = sc_samples_read(o->s, dst, st3);
        Py_END_ALLOW_THREADS
        r = st == SC_OK ? Py_NewRef(Py_None) : raise_ctx(o->ctx, st);
    }
    PyBuffer_Release(&b);
    return r;
}

static PyObject *SamplesFile_read_into(SamplesFile *o, PyObject *args)
{
    if (!guard_enter(&o->g))
        return NULL;
    PyObject *r = samples_read_into_locked(o, args);
    guard_leave(&o->g);
    return r;
}

static PyMethodDef SamplesFile_methods[] = {
    {"info", (PyCFunction)SamplesFile_info, METH_NOARGS, "what the header says"},
    {"read_into", (PyCFunction)SamplesFile_read_into, METH_VARARGS,
     "read_into(array, offset): the samples into array[offset...]"},
    {NULL, NULL, 0, NULL}};

static PyTypeObject SamplesFileType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "splinecast._splinecast.SamplesFile",
    .tp_basicsize = sizeof(SamplesFile),
    .tp_dealloc = (destructor)SamplesFile_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_init = (initproc)SamplesFile_init,
    .tp_new = PyType_GenericNew,
    .tp_methods = SamplesFile_methods,
};

/* ---- module ------------------------------------------------------ */

/* An Image from tau and alpha planes (h*w doubles each): a transparent
 * image assembled elsewhere (partial images summed), to display and write
 * as a render's. */
static PyObject *py_image_from(PyObject *self, PyObject *args)
{
    (void)self;
    int w, h;
    Py_buffer t, a;
    if (!PyArg_ParseTuple(args, "iiy*y*", &w, &h, &t, &a))
        return NULL;
    PyObject *r = NULL;
    size_t np = (size_t)w * (size_t)h;
    if (w < 1 || h < 1 || (size_t)t.len != np * sizeof(double) ||
        (size_t)a.len != np * sizeof(double)) {
        PyErr_SetString(PyExc_ValueError, "image_from: tau and alpha of h*w doubles each");
    } else {
        Image *img = image_new(w, h);
        if (img) {
            memcpy(sc_image_tau(img->img), t.buf, np * sizeof(double));
            memcpy(sc_image_alpha(img->img), a.buf, np * sizeof(double));
            r = (PyObject *)img;
        }
    }
    PyBuffer_Release(&t);
    PyBuffer_Release(&a);
    return r;
}

static PyObject *py_merge(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *seq;
    const char *out;
    int manifest;
    if (!PyArg_ParseTuple(args, "Osp", &seq, &out, &manifest))
        return NULL;
    PyObject *fast = PySequence_Fast(seq, "parts: a sequence of paths");
    if (!fast)
        return NULL;
    Py_ssize_t n = PySequence_Fast_GET_SIZE(fast);
    const char **paths = PyMem_Calloc((size_t)n + 1, sizeof *paths);
    if (!paths) {
        Py_DECREF(fast);
        return PyErr_NoMemory();
    }
    for (Py_ssize_t i = 0; i < n; i++)
        if (!(paths[i] = PyUnicode_AsUTF8(PySequence_Fast_GET_ITEM(fast, i)))) {
            PyMem_Free(paths);
            Py_DECREF(fast);
            return NULL;
        }
    sc_context *ctx = sc_context_create(NULL);
    if (!ctx) {
        PyMem_Free(paths);
        Py_DECREF(fast);
        return PyErr_NoMemory();
    }
    sc_store_merge_opts mo;
    sc_store_merge_opts_init(&mo);
    mo.manifest = manifest;
    sc_status st;
    Py_BEGIN_ALLOW_THREADS
    st = sc_store_merge(ctx, paths, (int)n, out, &mo);
    Py_END_ALLOW_THREADS
    PyObject *r = st == SC_OK ? (Py_INCREF(Py_None), Py_None) : raise_ctx(ctx, st);
    sc_context_destroy(ctx);
    PyMem_Free(paths);
    Py_DECREF(fast);
    return r;
}

static PyObject *py_shard_pages(PyObject *self, PyObject *args)
{
    (void)self;
    Volume *vol;
    Camera *cam;
    int brick, k, n, has_ed;
    sc_preprocess_opts po;
    sc_preprocess_opts_init(&po);
    PyObject *editable;
    if (!PyArg_ParseTuple(args, "O!O!iOii", &VolumeType, &vol, &CameraType, &cam, &brick,
                          &editable, &k, &n))
        return NULL;
    po.brick = brick;
    has_ed = editable != Py_None;
    if (has_ed && !PyArg_ParseTuple(editable, "(ii)(ii)(ii)", &po.editable_lo[0],
                                    &po.editable_hi[0], &po.editable_lo[1], &po.editable_hi[1],
                                    &po.editable_lo[2], &po.editable_hi[2]))
        return NULL;
    po.has_editable = has_ed;
    uint64_t first = 0, count = 0;
    sc_status st = sc_preprocess_shard_pages(vol->vol, cam->cam, &po, k, n, &first, &count);
    if (st != SC_OK)
        return raise_ctx(vol->ctx, st);
    return Py_BuildValue("KK", (unsigned long long)first, (unsigned long long)count);
}

static PyMethodDef module_methods[] = {
    {"merge", py_merge, METH_VARARGS, "merge(parts, out, manifest)"},
    {"image_from", py_image_from, METH_VARARGS, "image_from(w, h, tau, alpha) -> Image"},
    {"shard_pages", py_shard_pages, METH_VARARGS,
     "shard_pages(volume, camera, brick, editable, k, n) -> (first, count)"},
    {"make_camera", py_make_camera, METH_VARARGS, "the camera of docs/math.md, Cameras"},
    {"colormap", py_colormap, METH_VARARGS, "colormap(name, lo, hi) -> (q, rgb) bytes or None"},
    {"render_color", py_render_color, METH_VARARGS,
     "render_color(vol, cam, sigma, tol, background, tf_q, tf_rgb, opacity, colour, threads, "
     "max_pieces[, progress]) -> (rgba, err) bytes"},
    {"render", py_render, METH_VARARGS,
     "render(volume, camera, shading, surface, extremum, threads)"},
    {"otsu", py_otsu, METH_VARARGS, "otsu(float64 buffer) -> Otsu's threshold"},
    {"percentiles", py_percentiles, METH_VARARGS, "percentiles(float64 buffer, [p...]) -> list"},
    {"preprocess", py_preprocess, METH_VARARGS, "build a store"},
    {"fit_layout", py_fit_layout, METH_VARARGS, "fit_layout(samples, orders) -> layout"},
    {"fit_inplace", py_fit_inplace, METH_VARARGS, "fit_inplace(samples, orders, mesh, threads)"},
    {"fit_placement", py_fit_placement, METH_VARARGS,
     "fit_placement(samples, orders, affine) -> placement"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef moduledef = {PyModuleDef_HEAD_INIT, "_splinecast",
                                       "splinecast C extension (see the splinecast package)",
                                       -1, module_methods, NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit__splinecast(void)
{
    PyTypeObject *types[] = {&PlaneType, &ImageType, &VolumeType, &CameraType, &StoreType,
                             &SessionType, &SamplesFileType,
#ifdef SPLINECAST_HAVE_SCENES
                             &SceneType, &SceneStoreType, &SceneSessionType
#endif
    };
    const char *names[] = {"Plane", "Image", "Volume", "Camera", "Store", "Session", "SamplesFile",
#ifdef SPLINECAST_HAVE_SCENES
                           "Scene", "SceneStore", "SceneSession"
#endif
    };
    const char *cpu_why;
    if (sc_cpu_status(&cpu_why) != SC_OK) { /* as the CLI refuses it */
        PyErr_SetString(PyExc_ImportError, cpu_why);
        return NULL;
    }
    for (size_t t = 0; t < sizeof types / sizeof types[0]; t++)
        if (PyType_Ready(types[t]) < 0)
            return NULL;
    PyObject *m = PyModule_Create(&moduledef);
    if (!m)
        return NULL;
    Error = PyErr_NewExceptionWithDoc("splinecast.Error",
                                      "A library error: str() is the library's message, .status its sc_status code.",
                                      PyExc_RuntimeError, NULL);
    PyModule_AddObject(m, "Error", Error);
    for (size_t t = 0; t < sizeof types / sizeof types[0]; t++) {
        Py_INCREF(types[t]);
        PyModule_AddObject(m, names[t], (PyObject *)types[t]);
    }
    PyModule_AddStringConstant(m, "version", sc_version_string());
    PyModule_AddStringConstant(m, "cpu_path", sc_cpu_path());
#ifdef SPLINECAST_HAVE_SCENES
    PyModule_AddIntConstant(m, "have_scenes", 1);
    PyModule_AddIntConstant(m, "have_embree", sc_scene_have_embree());
#else
    PyModule_AddIntConstant(m, "have_scenes", 0);
    PyModule_AddIntConstant(m, "have_embree", 0);
#endif
    PyModule_AddIntConstant(m, "have_nifti", sc_samples_have(SC_SAMPLES_NIFTI));
    PyModule_AddIntConstant(m, "have_tiff", sc_samples_have(SC_SAMPLES_TIFF));
    return m;
}
