/* sc_shade.h -- the lighting model of docs/shading.md, resolved once per
 * camera and evaluated per hit by every renderer (direct, store, scene,
 * sessions), so that incremental shading equals a full render. */
#ifndef SC_SHADE_H
#define SC_SHADE_H

#include "splinecast.h"

typedef struct sc__light {
    int head;        /* light along each ray: l = -d */
    double l[3];     /* world, unit (when not head) */
    double ambient, diffuse, specular, shininess;
    int two_sided;
} sc__light;

/* The surface's light in world space for cam's frame. */
void sc__light_make(const sc_surface *surface, const sc_camera *cam, sc__light *out);

/* shade of a hit with unit normal n (facing the viewer) on a ray of unit
 * direction d. */
double sc__light_shade(const sc__light *light, const double n[3], const double d[3]);

/* The hit rule of a surface: first point where sign (q - iso) >= 0. */
typedef struct sc__hit_rule {
    double iso;
    double sign; /* +1: q >= iso; -1: q <= iso */
    int caps;
} sc__hit_rule;

void sc__hit_rule_make(const sc_surface *surface, sc__hit_rule *out);

#endif
