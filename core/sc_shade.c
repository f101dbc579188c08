/* sc_shade.c -- see sc_shade.h and docs/shading.md. */
#include "sc_shade.h"

#include "sc_internal.h"

#include <math.h>
#include <string.h>

void sc_surface_init(sc_surface *s)
{
    memset(s, 0, sizeof *s);
    s->iso = 50;
    s->caps = 1;
    s->light[0] = -1;
    s->light[1] = 1;
    s->light[2] = 2;
    s->ambient = 0.15;
    s->diffuse = 0.7;
    s->specular = 0.15;
    s->shininess = 32;
}

sc_status sc_surface_check(sc_context *ctx, const char *what, const sc_surface *s)
{
    if (!s)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "%s: surface is NULL", what);
    if (!isfinite(s->iso))
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "%s: iso level is not finite", what);
    const double k[4] = {s->ambient, s->diffuse, s->specular, s->shininess};
    const char *names[4] = {"ambient", "diffuse", "specular", "shininess"};
    for (int i = 0; i < 4; i++)
        if (!(k[i] >= 0) || !isfinite(k[i]))
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "%s: %s coefficient %g must be finite and not negative", what,
                            names[i], k[i]);
    if (!s->headlight) {
        double l2 = sc__dot3(s->light, s->light);
        if (!(l2 > 0) || !isfinite(l2))
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "%s: light direction (%g, %g, %g) is zero or not finite", what,
                            s->light[0], s->light[1], s->light[2]);
    }
    return SC_OK;
}

void sc__light_make(const sc_surface *s, const sc_camera *cam, sc__light *out)
{
    memset(out, 0, sizeof *out);
    out->head = s->headlight != 0;
    out->ambient = s->ambient;
    out->diffuse = s->diffuse;
    out->specular = s->specular;
    out->shininess = s->shininess;
    out->two_sided = s->two_sided != 0;
    if (out->head)
        return;
    const sc_camera_info *ci = &cam->info;
    /* camera frame: x right, y up, z back toward the viewer (-dir) */
    for (int a = 0; a < 3; a++)
        out->l[a] = s->light[0] * ci->right[a] + s->light[1] * ci->upv[a] - s->light[2] * ci->dir[a];
    double len = sqrt(sc__dot3(out->l, out->l));
    for (int a = 0; a < 3; a++)
        out->l[a] /= len;
}

double sc__light_shade(const sc__light *L, const double n[3], const double d[3])
{
    double l[3], v[3] = {-d[0], -d[1], -d[2]};
    if (L->head)
        memcpy(l, v, sizeof l);
    else
        memcpy(l, L->l, sizeof l);
    double nl = sc__dot3(n, l), sgn = 1;
    if (L->two_sided && nl < 0) { /* lit from behind: turn n toward l */
        nl = -nl;
        sgn = -1;
    }
    double shade = L->ambient;
    if (nl > 0) {
        shade += L->diffuse * nl;
        if (L->specular > 0) {
            double h[3] = {l[0] + v[0], l[1] + v[1], l[2] + v[2]};
            double hl = sqrt(sc__dot3(h, h));
            double nh = hl > 0 ? sgn * sc__dot3(n, h) / hl : 0;
            if (nh > 0)
                shade += L->specular * pow(nh, L->shininess);
        }
    }
    return shade;
}

void sc__hit_rule_make(const sc_surface *s, sc__hit_rule *out)
{
    out->iso = s->iso;
    out->sign = s->below ? -1.0 : 1.0;
    out->caps = s->caps != 0;
}
