/* sc_camera.c -- orthographic and perspective cameras, docs/math.md, Cameras. */
#include "sc_internal.h"

#include <float.h>
#include <math.h>
#include <string.h>

#define SC__PI 3.14159265358979323846

void sc_camera_desc_init(sc_camera_desc *desc, int32_t width, int32_t height)
{
    memset(desc, 0, sizeof *desc);
    desc->projection = SC_ORTHOGRAPHIC;
    desc->width = width;
    desc->height = height;
    desc->dir[2] = 1;
    desc->fovy_deg = 40;
}

sc_status sc_camera_desc_axis(sc_camera_desc *desc, const char *axis)
{
    if (!axis || (axis[0] != '+' && axis[0] != '-') || axis[1] < 'x' || axis[1] > 'z' ||
        axis[2] != '\0')
        return SC_INVALID_ARGUMENT;
    desc->projection = SC_ORTHOGRAPHIC;
    memset(desc->dir, 0, sizeof desc->dir);
    desc->dir[axis[1] - 'x'] = axis[0] == '+' ? 1.0 : -1.0;
    return SC_OK;
}

static int sc__normalize(double v[3])
{
    double l = sqrt(sc__dot3(v, v));
    if (!(l > 0) || !isfinite(l))
        return 0;
    for (int a = 0; a < 3; a++)
        v[a] /= l;
    return 1;
}

static int sc__finite3(const double v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

/* right = normalize(d x up), upv = right x d, docs/math.md, Cameras. */
static sc_status sc__frame(sc_context *ctx, const sc_camera_desc *desc, sc_camera_info *ci)
{
    double up[3] = {0, 1, 0};
    if (desc->flags & SC_CAMERA_HAS_UP) {
        memcpy(up, desc->up, sizeof up);
        if (!sc__finite3(up) || !sc__normalize(up))
            return sc__fail(ctx, SC_INVALID_ARGUMENT, "camera: up vector is zero or not finite");
    }
    double r[3];
    sc__cross3(ci->dir, up, r);
    if (sqrt(sc__dot3(r, r)) < 1e-12) {
        if (desc->flags & SC_CAMERA_HAS_UP)
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "camera: up (%g, %g, %g) is parallel to the view direction",
                            desc->up[0], desc->up[1], desc->up[2]);
        double z[3] = {0, 0, 1};
        sc__cross3(ci->dir, z, r);
    }
    sc__normalize(r);
    memcpy(ci->right, r, sizeof r);
    sc__cross3(r, ci->dir, ci->upv);
    return SC_OK;
}

/* The placed corners and centre of the parametric box lo..hi. */
static void sc__box_corners(const sc_volume *vol, const double lo[3], const double hi[3],
                            double corners[8][3], double center[3])
{
    double pc[3];
    for (int a = 0; a < 3; a++)
        pc[a] = 0.5 * (lo[a] + hi[a]);
    sc__mat3_vec(vol->A, pc, center);
    for (int a = 0; a < 3; a++)
        center[a] += vol->b[a];
    for (int c = 0; c < 8; c++) {
        double p[3] = {(c & 1) ? hi[0] : lo[0], (c & 2) ? hi[1] : lo[1],
                       (c & 4) ? hi[2] : lo[2]};
        sc__mat3_vec(vol->A, p, corners[c]);
        for (int a = 0; a < 3; a++)
            corners[c][a] += vol->b[a];
    }
}

sc_status sc_camera_create(sc_context *ctx, const sc_camera_desc *desc,
                           const sc_volume *framing, sc_camera **out)
{
    if (!out)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "camera: out is NULL");
    *out = NULL;
    if (!ctx || !desc)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "camera: context or description is NULL");
    if (desc->width < 1 || desc->height < 1)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "camera: image size %dx%d is empty",
                        (int)desc->width, (int)desc->height);
    if ((int64_t)desc->width * desc->height > ((int64_t)1 << 40))
        return sc__fail(ctx, SC_RANGE, "camera: image size %dx%d is too large",
                        (int)desc->width, (int)desc->height);
    sc_camera_info ci;
    memset(&ci, 0, sizeof ci);
    ci.projection = desc->projection;
    ci.width = desc->width;
    ci.height = desc->height;
    /* D's corners bound the rays (R); the framed box's (D, or the
     * content box) give the default centre, pixel size and target. */
    double corners[8][3], fcorners[8][3], dcenter[3] = {0, 0, 0};
    const double zoom = desc->zoom == 0 ? 1.0 : desc->zoom;
    if (!(zoom > 0) || !isfinite(zoom))
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "camera: zoom %g must be positive and finite",
                        desc->zoom);
    if ((desc->flags & SC_CAMERA_HAS_FRAME) && !framing)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "camera: a frame box needs its volume");
    if (framing) {
        sc__box_corners(framing, framing->lo, framing->hi, corners, dcenter);
        memcpy(fcorners, corners, sizeof corners);
        if (desc->flags & SC_CAMERA_HAS_FRAME) {
            for (int a = 0; a < 3; a++)
                if (!(desc->frame_lo[a] <= desc->frame_hi[a]) || !isfinite(desc->frame_lo[a]) ||
                    !isfinite(desc->frame_hi[a]))
                    return sc__fail(ctx, SC_INVALID_ARGUMENT,
                                    "camera: frame box axis %d [%g, %g] is empty or not finite",
                                    a, desc->frame_lo[a], desc->frame_hi[a]);
            sc__box_corners(framing, desc->frame_lo, desc->frame_hi, fcorners, dcenter);
        }
    }
    double tan_half = 0;

    if (desc->projection == SC_ORTHOGRAPHIC) {
        if (!framing && (!(desc->flags & SC_CAMERA_HAS_CENTER) ||
                         !(desc->flags & SC_CAMERA_HAS_PIXEL_SIZE)))
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "camera: orthographic defaults need a volume to frame");
        memcpy(ci.dir, desc->dir, sizeof ci.dir);
        if (!sc__finite3(ci.dir) || !sc__normalize(ci.dir))
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "camera: view direction (%g, %g, %g) is zero or not finite",
                            desc->dir[0], desc->dir[1], desc->dir[2]);
        sc_status st = sc__frame(ctx, desc, &ci);
        if (st != SC_OK)
            return st;
        if (desc->flags & SC_CAMERA_HAS_CENTER) {
            memcpy(ci.center, desc->center, sizeof ci.center);
            if (!sc__finite3(ci.center))
                return sc__fail(ctx, SC_INVALID_ARGUMENT, "camera: centre is not finite");
        } else {
            memcpy(ci.center, dcenter, sizeof ci.center);
        }
        double R = 0;
        if (framing) {
            /* Half the longest diagonal of D: the farthest point of a
             * parallelepiped from its centre is a corner. */
            for (int c = 0; c < 4; c++) {
                double dd[3];
                for (int a = 0; a < 3; a++)
                    dd[a] = corners[c][a] - corners[7 - c][a];
                double l = 0.5 * sqrt(sc__dot3(dd, dd));
                if (l > R)
                    R = l;
            }
        }
        ci.half_diagonal = R;
        if (desc->flags & SC_CAMERA_HAS_PIXEL_SIZE) {
            if (!(desc->pixel_size > 0) || !isfinite(desc->pixel_size))
                return sc__fail(ctx, SC_INVALID_ARGUMENT,
                                "camera: pixel size %g must be positive and finite",
                                desc->pixel_size);
            ci.pixel_size = desc->pixel_size;
        } else {
            double ex0 = INFINITY, ex1 = -INFINITY, ey0 = INFINITY, ey1 = -INFINITY;
            for (int c = 0; c < 8; c++) {
                double x = sc__dot3(fcorners[c], ci.right), y = sc__dot3(fcorners[c], ci.upv);
                ex0 = x < ex0 ? x : ex0;
                ex1 = x > ex1 ? x : ex1;
                ey0 = y < ey0 ? y : ey0;
                ey1 = y > ey1 ? y : ey1;
            }
            double hx = (ex1 - ex0) / desc->width, hy = (ey1 - ey0) / desc->height;
            ci.pixel_size = 1.05 * (hx > hy ? hx : hy) / zoom;
            if (!(ci.pixel_size > 0) || !isfinite(ci.pixel_size))
                return sc__fail(ctx, SC_INVALID_ARGUMENT, "camera: default framing is degenerate");
        }
    } else if (desc->projection == SC_PERSPECTIVE) {
        if (!sc__finite3(desc->eye))
            return sc__fail(ctx, SC_INVALID_ARGUMENT, "camera: eye is not finite");
        memcpy(ci.eye, desc->eye, sizeof ci.eye);
        if (desc->flags & SC_CAMERA_HAS_TARGET) {
            if (!sc__finite3(desc->target))
                return sc__fail(ctx, SC_INVALID_ARGUMENT, "camera: target is not finite");
            memcpy(ci.center, desc->target, sizeof ci.center);
        } else if (framing) {
            memcpy(ci.center, dcenter, sizeof ci.center);
        } else {
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "camera: a perspective camera without target needs a volume");
        }
        for (int a = 0; a < 3; a++)
            ci.dir[a] = ci.center[a] - ci.eye[a];
        if (!sc__normalize(ci.dir))
            return sc__fail(ctx, SC_INVALID_ARGUMENT, "camera: eye and target coincide");
        if (!(desc->fovy_deg > 0 && desc->fovy_deg < 180))
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "camera: field of view %g degrees is outside (0, 180)", desc->fovy_deg);
        ci.fovy_deg = desc->fovy_deg;
        if (zoom != 1) /* the narrower field, as a stored view rebuilds it */
            ci.fovy_deg = 2.0 * atan(tan(0.5 * desc->fovy_deg * SC__PI / 180.0) / zoom) *
                          180.0 / SC__PI;
        tan_half = tan(0.5 * ci.fovy_deg * SC__PI / 180.0);
        sc_status st = sc__frame(ctx, desc, &ci);
        if (st != SC_OK)
            return st;
    } else {
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "camera: unknown projection %d",
                        (int)desc->projection);
    }

    sc_camera *cam = sc__calloc(ctx, 1, sizeof *cam);
    if (!cam)
        return SC_OUT_OF_MEMORY;
    cam->ctx = ctx;
    cam->info = ci;
    cam->tan_half = tan_half;
    for (int a = 0; a < 3; a++)
        cam->origin0[a] = ci.center[a] - ci.half_diagonal * ci.dir[a];
    *out = cam;
    return SC_OK;
}

void sc_camera_destroy(sc_camera *cam)
{
    if (cam)
        sc__free(cam->ctx, cam);
}

void sc_camera_get_info(const sc_camera *cam, sc_camera_info *info) { *info = cam->info; }

void sc_camera_pixel_ray(const sc_camera *cam, int32_t col, int32_t row,
                         double origin[3], double dir[3], double *smin)
{
    const sc_camera_info *ci = &cam->info;
    double px = (col + 0.5), py = (row + 0.5);
    if (ci->projection == SC_ORTHOGRAPHIC) {
        double x = (px - 0.5 * ci->width) * ci->pixel_size;
        double y = (py - 0.5 * ci->height) * ci->pixel_size;
        for (int a = 0; a < 3; a++) {
            origin[a] = cam->origin0[a] + x * ci->right[a] - y * ci->upv[a];
            dir[a] = ci->dir[a];
        }
        if (smin)
            *smin = -INFINITY;
    } else {
        double a = 2.0 * px / ci->width - 1.0, b = 2.0 * py / ci->height - 1.0;
        double sx = a * cam->tan_half * ((double)ci->width / ci->height);
        double sy = b * cam->tan_half;
        for (int k = 0; k < 3; k++) {
            origin[k] = ci->eye[k];
            dir[k] = ci->dir[k] + sx * ci->right[k] - sy * ci->upv[k];
        }
        double l = sqrt(sc__dot3(dir, dir));
        for (int k = 0; k < 3; k++)
            dir[k] /= l;
        if (smin)
            *smin = 0;
    }
}

sc_status sc__camera_info_check(sc_context *ctx, const char *what, const sc_camera_info *ci)
{
#define SC__BADCAM(...) sc__fail(ctx, SC_FORMAT, __VA_ARGS__)
    if (ci->projection != SC_ORTHOGRAPHIC && ci->projection != SC_PERSPECTIVE)
        return SC__BADCAM("%s: unknown projection %d", what, (int)ci->projection);
    if (ci->width < 1 || ci->height < 1 || (int64_t)ci->width * ci->height > ((int64_t)1 << 40))
        return SC__BADCAM("%s: image size %dx%d is empty or too large", what, (int)ci->width,
                          (int)ci->height);
    const double *frame[3] = {ci->dir, ci->right, ci->upv};
    static const char *const names[3] = {"view direction", "right vector", "up vector"};
    for (int v = 0; v < 3; v++) {
        if (!sc__finite3(frame[v]) || !(fabs(sqrt(sc__dot3(frame[v], frame[v])) - 1) < 1e-9))
            return SC__BADCAM("%s: camera %s (%g, %g, %g) is not a finite unit vector", what,
                              names[v], frame[v][0], frame[v][1], frame[v][2]);
        for (int u = 0; u < v; u++)
            if (!(fabs(sc__dot3(frame[u], frame[v])) < 1e-9))
                return SC__BADCAM("%s: camera %s and %s are not perpendicular", what, names[u],
                                  names[v]);
    }
    if (!sc__finite3(ci->center) || !sc__finite3(ci->eye))
        return SC__BADCAM("%s: camera centre or eye is not finite", what);
    if (!(ci->half_diagonal >= 0) || !isfinite(ci->half_diagonal))
        return SC__BADCAM("%s: camera half diagonal %g is negative or not finite", what,
                          ci->half_diagonal);
    if (ci->projection == SC_ORTHOGRAPHIC) {
        /* Below the spacing of doubles at the centre, neighbouring pixels
         * would get the same ray. */
        double mag = ci->half_diagonal;
        for (int a = 0; a < 3; a++)
            mag = fabs(ci->center[a]) > mag ? fabs(ci->center[a]) : mag;
        if (!(ci->pixel_size > 0) || !isfinite(ci->pixel_size) ||
            !(ci->pixel_size > 64 * DBL_EPSILON * mag))
            return SC__BADCAM("%s: pixel size %g is not positive, finite and resolvable at "
                              "coordinates of magnitude %g",
                              what, ci->pixel_size, mag);
    } else if (!(ci->fovy_deg > 0 && ci->fovy_deg < 180)) {
        return SC__BADCAM("%s: field of view %g degrees is outside (0, 180)", what, ci->fovy_deg);
    }
    return SC_OK;
#undef SC__BADCAM
}

sc_status sc__camera_from_info(sc_context *ctx, const sc_camera_info *info, sc_camera **out)
{
    *out = NULL;
    sc_camera *cam = sc__calloc(ctx, 1, sizeof *cam);
    if (!cam)
        return SC_OUT_OF_MEMORY;
    cam->ctx = ctx;
    cam->info = *info;
    cam->tan_half = info->projection == SC_PERSPECTIVE
                        ? tan(0.5 * info->fovy_deg * SC__PI / 180.0) : 0;
    for (int a = 0; a < 3; a++)
        cam->origin0[a] = info->center[a] - info->half_diagonal * info->dir[a];
    *out = cam;
    return SC_OK;
}
