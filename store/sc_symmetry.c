/* sc_symmetry.c -- one store, several views: the symmetries of the domain
 * box (docs/sessions.md, the symmetry rule).
 *
 * A signed permutation G about the box's centre maps the basis onto
 * itself when it only exchanges axes of equal size and order: reflecting
 * axis a maps coefficient i to n - 1 - i (N_o is symmetric), and G keeps
 * arc length when the placement is a uniform scale.  The weight of
 * coefficient g(c) on the mapped ray g(r) is then the weight of c on r.
 * Orthographic rays are whole lines, so reversing them changes nothing
 * but the handedness of the image frame. */
#include "sc_store_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

int sc_view_map_equal(const sc_view_map *a, const sc_view_map *b)
{
    for (int k = 0; k < 3; k++)
        if (a->perm[k] != b->perm[k] || a->sign[k] != b->sign[k])
            return 0;
    return (a->reversed != 0) == (b->reversed != 0);
}

void sc_view_map_identity(sc_view_map *m)
{
    memset(m, 0, sizeof *m);
    for (int a = 0; a < 3; a++) {
        m->perm[a] = (int8_t)a;
        m->sign[a] = 1;
    }
    m->reversed = 0;
}

static int sc__map_valid(const sc_view_map *m)
{
    int seen = 0;
    for (int a = 0; a < 3; a++) {
        if (m->perm[a] < 0 || m->perm[a] > 2 || (m->sign[a] != 1 && m->sign[a] != -1))
            return 0;
        seen |= 1 << m->perm[a];
    }
    return seen == 7;
}

sc_status sc_view_map_parse(sc_context *ctx, const char *text, sc_view_map *m)
{
    sc_view_map_identity(m);
    if (!text)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "view map: NULL");
    if (!strcmp(text, "identity"))
        return SC_OK;
    const char *p = text;
    for (int a = 0; a < 3; a++) {
        int sign = 1;
        if (*p == '-' || *p == '+')
            sign = *p++ == '-' ? -1 : 1;
        if (*p < 'x' || *p > 'z')
            goto bad;
        m->perm[a] = (int8_t)(*p++ - 'x');
        m->sign[a] = (int8_t)sign;
        if (a < 2 && *p++ != ',')
            goto bad;
    }
    if (!strcmp(p, ":reversed"))
        m->reversed = 1;
    else if (*p)
        goto bad;
    if (!sc__map_valid(m))
        goto bad;
    return SC_OK;
bad:
    return sc__fail(ctx, SC_INVALID_ARGUMENT,
                    "view map '%s': expected a signed permutation of x,y,z such as '-y,x,z', "
                    "optionally followed by ':reversed'",
                    text);
}

void sc_view_map_format(const sc_view_map *m, char buf[32])
{
    snprintf(buf, 32, "%s%c,%s%c,%s%c%s", m->sign[0] < 0 ? "-" : "", 'x' + m->perm[0],
             m->sign[1] < 0 ? "-" : "", 'x' + m->perm[1], m->sign[2] < 0 ? "-" : "",
             'x' + m->perm[2], m->reversed ? ":reversed" : "");
}

/* det G = parity of perm times the product of the signs. */
static int sc__map_det(const sc_view_map *m)
{
    int inv = 0;
    for (int a = 0; a < 3; a++)
        for (int b = a + 1; b < 3; b++)
            inv += m->perm[a] > m->perm[b];
    int d = inv % 2 ? -1 : 1;
    for (int a = 0; a < 3; a++)
        d *= m->sign[a];
    return d;
}

int sc__map_mirrors(const sc_view_map *m) { return (sc__map_det(m) < 0) != (m->reversed != 0); }

static void sc__map_vec(const sc_view_map *m, const double v[3], double out[3])
{
    double r[3];
    for (int a = 0; a < 3; a++)
        r[a] = m->sign[a] * v[m->perm[a]];
    memcpy(out, r, sizeof r);
}

/* The store's geometry as a volume without coefficients (framing only). */
static void sc__store_geometry(const sc_store *s, sc_volume *g)
{
    memset(g, 0, sizeof *g);
    g->ctx = s->ctx;
    const sc_store_info *in = &s->info;
    for (int a = 0; a < 3; a++) {
        g->n[a] = in->dims[a];
        g->o[a] = in->orders[a];
        g->lo[a] = in->domain == SC_DOMAIN_VALID ? in->orders[a] - 1 : 0;
        g->hi[a] = in->domain == SC_DOMAIN_VALID ? in->dims[a] : in->dims[a] + in->orders[a] - 1;
        for (int c = 0; c < 3; c++)
            g->A[3 * a + c] = in->placement[4 * a + c];
        g->b[a] = in->placement[4 * a + 3];
    }
    g->domain = in->domain;
}

/* World centre of the domain box. */
static void sc__store_center(const sc_store *s, double cw[3])
{
    sc_volume g;
    sc__store_geometry(s, &g);
    double pc[3];
    for (int a = 0; a < 3; a++)
        pc[a] = 0.5 * (g.lo[a] + g.hi[a]);
    sc__mat3_vec(g.A, pc, cw);
    for (int a = 0; a < 3; a++)
        cw[a] += g.b[a];
}

/* Why the store cannot serve the (valid) map m, written into why; 0 if
 * it can.  One rule for checking a map and for listing the views. */
static int sc__map_refused(const sc_store *s, const sc_view_map *m, char *why, size_t len)
{
    const sc_store_info *in = &s->info;
    for (int a = 0; a < 3; a++) {
        int b = m->perm[a];
        if (in->dims[a] != in->dims[b] || in->orders[a] != in->orders[b]) {
            snprintf(why, len,
                     "view map: it exchanges axes %c and %c, but the mesh is %dx%dx%d with "
                     "orders %d,%d,%d: no symmetry maps it onto itself that way",
                     'x' + a, 'x' + b, in->dims[0], in->dims[1], in->dims[2], in->orders[0],
                     in->orders[1], in->orders[2]);
            return 1;
        }
    }
    const double *P = in->placement;
    int uniform = P[0] > 0 && P[0] == P[5] && P[0] == P[10];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            if (r != c && P[4 * r + c] != 0)
                uniform = 0;
    int identity = !m->reversed;
    for (int a = 0; a < 3; a++)
        identity &= m->perm[a] == a && m->sign[a] == 1;
    if (!uniform && !identity) {
        snprintf(why, len, "view map: the store's placement is not a uniform scale, so a "
                           "symmetry of the parameter box would change arc lengths");
        return 1;
    }
    if (m->reversed && in->camera.projection != SC_ORTHOGRAPHIC) {
        snprintf(why, len, "view map: perspective rays start at the eye and cannot be reversed");
        return 1;
    }
    return 0;
}

sc_status sc_store_check_map(const sc_store *s, const sc_view_map *m)
{
    if (!m || !sc__map_valid(m))
        return sc__fail(s->ctx, SC_INVALID_ARGUMENT, "view map: not a signed permutation");
    char why[256];
    if (sc__map_refused(s, m, why, sizeof why))
        return sc__fail(s->ctx, SC_UNSUPPORTED, "%s", why);
    return SC_OK;
}

/* The mapped view's camera frame. */
static void sc__map_info(const sc_store *s, const sc_view_map *m, sc_camera_info *out)
{
    const sc_camera_info *ci = &s->info.camera;
    double cw[3];
    sc__store_center(s, cw);
    *out = *ci;
    sc__map_vec(m, ci->dir, out->dir);
    if (m->reversed)
        for (int a = 0; a < 3; a++)
            out->dir[a] = -out->dir[a];
    sc__map_vec(m, ci->upv, out->upv);
    sc__cross3(out->dir, out->upv, out->right);
    double rel[3];
    for (int a = 0; a < 3; a++)
        rel[a] = ci->center[a] - cw[a];
    sc__map_vec(m, rel, out->center);
    for (int a = 0; a < 3; a++) {
        out->center[a] += cw[a];
        rel[a] = ci->eye[a] - cw[a];
    }
    sc__map_vec(m, rel, out->eye);
    for (int a = 0; a < 3; a++)
        out->eye[a] += cw[a];
}

sc_status sc_store_map_camera(const sc_store *s, const sc_view_map *m, sc_camera **out)
{
    *out = NULL;
    sc_status st = sc_store_check_map(s, m);
    if (st != SC_OK)
        return st;
    sc_camera_info info;
    sc__map_info(s, m, &info);
    return sc__camera_from_info(s->ctx, &info, out);
}

void sc_store_views(const sc_store *s, sc_view_map out[96], size_t *count)
{
    static const int8_t PERMS[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                       {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    size_t n = 0;
    char why[256]; /* refusals are not errors here: the store's record stays clear */
    for (int rev = 0; rev < 2; rev++)
        for (int p = 0; p < 6; p++)
            for (int sg = 0; sg < 8; sg++) {
                sc_view_map m;
                memset(&m, 0, sizeof m);
                for (int a = 0; a < 3; a++) {
                    m.perm[a] = PERMS[p][a];
                    m.sign[a] = (int8_t)(sg & (1 << a) ? -1 : 1);
                }
                m.reversed = rev;
                if (!sc__map_refused(s, &m, why, sizeof why))
                    out[n++] = m;
            }
    *count = n;
}

static int sc__close3(const double a[3], const double b[3], double tol)
{
    for (int k = 0; k < 3; k++)
        if (!(fabs(a[k] - b[k]) <= tol))
            return 0;
    return 1;
}

sc_status sc_store_map_axis(const sc_store *s, const char *axis, sc_view_map *m)
{
    sc_context *ctx = s->ctx;
    const sc_camera_info *ci = &s->info.camera;
    sc_camera_desc cd;
    sc_camera_desc_init(&cd, ci->width, ci->height);
    if (!axis || sc_camera_desc_axis(&cd, axis) != SC_OK)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "view map: '%s' is not an axis view (+x ... -z)",
                        axis ? axis : "(null)");
    sc_volume g;
    sc__store_geometry(s, &g);
    sc_camera *want = NULL;
    sc_status st = sc_camera_create(ctx, &cd, &g, &want);
    if (st != SC_OK)
        return st;
    sc_camera_info w = want->info;
    sc_camera_destroy(want);
    if (ci->projection != SC_ORTHOGRAPHIC)
        return sc__fail(ctx, SC_UNSUPPORTED,
                        "view map: the store's view is perspective, not an axis view's image");
    sc_view_map views[96];
    size_t n;
    sc_store_views(s, views, &n);
    double scale = fabs(w.center[0]) + fabs(w.center[1]) + fabs(w.center[2]) + w.pixel_size;
    for (size_t v = 0; v < n; v++) {
        sc_camera_info got;
        sc__map_info(s, &views[v], &got);
        if (sc__close3(got.dir, w.dir, 1e-12) && sc__close3(got.upv, w.upv, 1e-12) &&
            sc__close3(got.center, w.center, 1e-12 * scale) &&
            fabs(got.pixel_size - w.pixel_size) <= 1e-12 * w.pixel_size) {
            *m = views[v];
            return SC_OK;
        }
    }
    return sc__fail(ctx, SC_UNSUPPORTED,
                    "view map: no symmetry of this store's view (direction %g,%g,%g, %dx%dx%d "
                    "mesh) gives the default %s view; a store built for an axis view with "
                    "default framing serves all six on a cube mesh",
                    ci->dir[0], ci->dir[1], ci->dir[2], s->info.dims[0], s->info.dims[1],
                    s->info.dims[2], axis);
}

/* The store-numbered coefficients Q[c] = P[g(c)] of a mapped view. */
double *sc__map_gather(const sc_store *s, const sc_view_map *m, const double *P)
{
    const int32_t *n = s->info.dims;
    size_t count = (size_t)n[0] * n[1] * n[2];
    double *Q = sc__alloc(s->ctx, count * sizeof *Q);
    if (!Q)
        return NULL;
    int64_t stride[3] = {(int64_t)n[1] * n[2], n[2], 1};
    for (int32_t i = 0; i < n[0]; i++)
        for (int32_t j = 0; j < n[1]; j++)
            for (int32_t k = 0; k < n[2]; k++) {
                int32_t c[3] = {i, j, k};
                int64_t to = 0;
                for (int a = 0; a < 3; a++) {
                    int32_t v = c[m->perm[a]];
                    to += (m->sign[a] > 0 ? v : n[a] - 1 - v) * stride[a];
                }
                Q[((int64_t)i * n[1] + j) * n[2] + k] = P[to];
            }
    return Q;
}

void sc__map_coef_inverse(const sc_view_map *m, const int32_t n[3], const int32_t c[3],
                          int32_t out[3])
{
    for (int a = 0; a < 3; a++)
        out[m->perm[a]] = m->sign[a] > 0 ? c[a] : n[a] - 1 - c[a];
}

sc_status sc_store_render_view(sc_store *s, const sc_view_map *m, const double *coeffs,
                               int threads, sc_image *img)
{
    return sc__store_render_view_progress(s, m, coeffs, threads, NULL, NULL, img);
}

void sc_store_render_opts_init_sized(sc_store_render_opts *opts, size_t size)
{
    sc_store_render_opts d;
    memset(&d, 0, sizeof d);
    sc__opts_init_sized(opts, size, &d, sizeof d);
}

sc_status sc_store_render_with(sc_store *s, const double *coeffs,
                               const sc_store_render_opts *opts, sc_image *img)
{
    if (!s)
        return SC_INVALID_ARGUMENT;
    sc_store_render_opts o;
    sc_store_render_opts_init(&o);
    sc_status st = sc__opts_take(s->ctx, "store render options", opts, &o, sizeof o);
    if (st != SC_OK)
        return st;
    if (!o.map)
        return sc__store_render_progress(s, coeffs, o.threads, o.progress, o.progress_user, img);
    return sc__store_render_view_progress(s, o.map, coeffs, o.threads, o.progress,
                                          o.progress_user, img);
}

sc_status sc__store_render_view_progress(sc_store *s, const sc_view_map *m,
                                         const double *coeffs, int threads,
                                         sc_progress_fn progress, void *progress_user,
                                         sc_image *img)
{
    if (!s || !m)
        return SC_INVALID_ARGUMENT;
    sc_status st = sc_store_check_map(s, m);
    if (st != SC_OK)
        return st;
    if (!coeffs || !img)
        return sc__fail(s->ctx, SC_INVALID_ARGUMENT, "store render: coefficients or image is NULL");
    double *Q = sc__map_gather(s, m, coeffs);
    if (!Q)
        return SC_OUT_OF_MEMORY;
    st = sc__store_render_progress(s, Q, threads, progress, progress_user, img);
    sc__free(s->ctx, Q);
    if (st != SC_OK || !sc__map_mirrors(m))
        return st;
    for (int32_t r = 0; r < img->h; r++) {
        double *t = img->tau + (size_t)r * img->w, *al = img->alpha + (size_t)r * img->w;
        for (int32_t x = 0; x < img->w / 2; x++) {
            double v = t[x];
            t[x] = t[img->w - 1 - x];
            t[img->w - 1 - x] = v;
            v = al[x];
            al[x] = al[img->w - 1 - x];
            al[img->w - 1 - x] = v;
        }
    }
    return SC_OK;
}
