/* sc_scene_file.c -- scene files (JSON, read with cJSON; docs/scenes.md).
 *
 *   {"patches": [{"coeffs": "a.npy", "order": 4, "domain": "valid",
 *                 "placement": [a11, a12, a13, b1, ..., b3],
 *                 "color": "rgb.npy"}
 *                 or "placement": {"scale": s | [sx, sy, sz],
 *                                  "rotate_deg": [rx, ry, rz],
 *                                  "translate": [x, y, z]}]}
 *
 * Coefficient paths are relative to the scene file.  "color" (scenes only)
 * is the patch's colour volume: R, G, B coefficients on its mesh, an array
 * of shape (nu, nv, nw, 3).  The placement form
 * maps p to R (S p) + t with R = Rz Ry Rx (degrees, right-handed). */
#include "splinecast_scene.h"

#include "sc_internal.h"

#include "sc_file.h"
#include "sc_scene_internal.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define SC__PI 3.14159265358979323846

#define BAD(...) (snprintf(why, sizeof why, __VA_ARGS__), 0)

static int get_vec(const cJSON *j, double *out, int n)
{
    if (!cJSON_IsArray(j) || cJSON_GetArraySize(j) != n)
        return 0;
    for (int k = 0; k < n; k++) {
        const cJSON *e = cJSON_GetArrayItem(j, k);
        if (!cJSON_IsNumber(e) || !isfinite(e->valuedouble))
            return 0;
        out[k] = e->valuedouble;
    }
    return 1;
}

/* Fill desc from patch object p; 0 with why[] on error (key named). */
static int parse_patch(const cJSON *p, const char *dir, const char *at, sc_context *ctx,
                       int scene, sc_volume_desc *d, double **data, char path[4096],
                       char *why_out, size_t why_len)
{
    char why[512];
    int ok = 1;
    sc_volume_desc_init(d);
    if (data)
        *data = NULL;
    if (!cJSON_IsObject(p)) {
        ok = BAD("%s: expected an object", at[0] ? at : "the volume");
        goto out;
    }
    for (const cJSON *k = p->child; k; k = k->next)
        if (strcmp(k->string, "coeffs") && strcmp(k->string, "order") &&
            strcmp(k->string, "domain") && strcmp(k->string, "placement") &&
            strcmp(k->string, "source") && !(scene && !strcmp(k->string, "color"))) {
            ok = BAD("%s%s: unknown key (coeffs, order, domain, placement, source%s)", at,
                     k->string, scene ? ", color" : "");
            goto out;
        }
    const cJSON *c = cJSON_GetObjectItemCaseSensitive(p, "coeffs");
    if (!cJSON_IsString(c)) {
        ok = BAD("%scoeffs: expected the path of a .npy file", at);
        goto out;
    }
    if (c->valuestring[0] == '/')
        snprintf(path, 4096, "%s", c->valuestring);
    else
        snprintf(path, 4096, "%s%s", dir, c->valuestring);
    int64_t dims[3] = {0, 0, 0};
    if (data && sc_npy_read(ctx, path, data, dims) != SC_OK) {
        const char *m = NULL;
        sc_context_error(ctx, &m);
        ok = BAD("%scoeffs: %s", at, m ? m : "cannot read");
        goto out;
    }
    for (int a = 0; a < 3; a++) {
        if (dims[a] > INT32_MAX) {
            ok = BAD("%scoeffs: mesh too large", at);
            goto out;
        }
        d->dims[a] = (int32_t)dims[a];
    }
    const cJSON *o = cJSON_GetObjectItemCaseSensitive(p, "order");
    if (o) {
        double v[3];
        if (cJSON_IsNumber(o))
            v[0] = v[1] = v[2] = o->valuedouble;
        else if (!get_vec(o, v, 3)) {
            ok = BAD("%sorder: expected 1..4 or [ou, ov, ow]", at);
            goto out;
        }
        for (int a = 0; a < 3; a++) {
            if (v[a] != floor(v[a]) || v[a] < 1 || v[a] > 4) {
                ok = BAD("%sorder: orders are integers 1..4", at);
                goto out;
            }
            d->order[a] = (int32_t)v[a];
        }
    }
    const cJSON *dm = cJSON_GetObjectItemCaseSensitive(p, "domain");
    if (dm) {
        if (cJSON_IsString(dm) && !strcmp(dm->valuestring, "valid"))
            d->domain = SC_DOMAIN_VALID;
        else if (cJSON_IsString(dm) && !strcmp(dm->valuestring, "full"))
            d->domain = SC_DOMAIN_FULL;
        else {
            ok = BAD("%sdomain: expected \"valid\" or \"full\"", at);
            goto out;
        }
    }
    const cJSON *pl = cJSON_GetObjectItemCaseSensitive(p, "placement");
    if (cJSON_IsArray(pl)) {
        if (!get_vec(pl, d->placement, 12)) {
            ok = BAD("%splacement: expected 12 numbers, row-major [A|b]", at);
            goto out;
        }
    } else if (cJSON_IsObject(pl)) {
        double sc3[3] = {1, 1, 1}, rot[3] = {0, 0, 0}, tr[3] = {0, 0, 0};
        for (const cJSON *k = pl->child; k; k = k->next) {
            if (!strcmp(k->string, "scale")) {
                if (cJSON_IsNumber(k))
                    sc3[0] = sc3[1] = sc3[2] = k->valuedouble;
                else if (!get_vec(k, sc3, 3)) {
                    ok = BAD("%splacement.scale: expected s or [sx, sy, sz]", at);
                    goto out;
                }
            } else if (!strcmp(k->string, "rotate_deg")) {
                if (!get_vec(k, rot, 3)) {
                    ok = BAD("%splacement.rotate_deg: expected [rx, ry, rz]", at);
                    goto out;
                }
            } else if (!strcmp(k->string, "translate")) {
                if (!get_vec(k, tr, 3)) {
                    ok = BAD("%splacement.translate: expected [x, y, z]", at);
                    goto out;
                }
            } else {
                ok = BAD("%splacement.%s: unknown key (scale, rotate_deg, translate)",
                         at, k->string);
                goto out;
            }
        }
        double cx = cos(rot[0] * SC__PI / 180), sx = sin(rot[0] * SC__PI / 180);
        double cy = cos(rot[1] * SC__PI / 180), sy = sin(rot[1] * SC__PI / 180);
        double cz = cos(rot[2] * SC__PI / 180), sz = sin(rot[2] * SC__PI / 180);
        double R[9] = {cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx,
                       sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx,
                       -sy,     cy * sx,                cy * cx};
        for (int r = 0; r < 3; r++) {
            for (int k = 0; k < 3; k++)
                d->placement[4 * r + k] = R[3 * r + k] * sc3[k];
            d->placement[4 * r + 3] = tr[r];
        }
    } else if (pl) {
        ok = BAD("%splacement: expected 12 numbers or {scale, rotate_deg, translate}", at);
        goto out;
    }
out:
    if (!ok) {
        snprintf(why_out, why_len, "%s", why);
        if (data) {
            sc_free(ctx, *data);
            *data = NULL;
        }
    }
    return ok;
}

/* The first key that appears twice in an object anywhere under j, or
 * NULL.  JSON leaves duplicates undefined (readers take the first or the
 * last): a scene file with one is refused. */
static const cJSON *duplicate_key(const cJSON *j)
{
    for (const cJSON *k = j ? j->child : NULL; k; k = k->next) {
        if (cJSON_IsObject(j))
            for (const cJSON *e = j->child; e != k; e = e->next)
                if (!strcmp(e->string, k->string))
                    return k;
        const cJSON *d = duplicate_key(k);
        if (d)
            return d;
    }
    return NULL;
}

/* The byte offset of a \u0000 escape inside a string of text, or -1: it
 * would cut the decoded string short ("a.npy\u0000xyz" names a.npy). */
static long nul_escape(const char *text, size_t len)
{
    int in = 0;
    for (size_t i = 0; i < len; i++) {
        if (text[i] == '"')
            in = !in;
        else if (in && text[i] == '\\' && i + 1 < len) {
            if (text[i + 1] == 'u' && i + 5 < len && !strncmp(text + i + 2, "0000", 4))
                return (long)i;
            i++; /* the escaped character */
        }
    }
    return -1;
}

/* Read and parse a JSON file strictly: a regular file, no NUL byte, no
 * \u0000 escape, nothing after the document, no key twice in an object.
 * NULL with ctx set on failure. */
static cJSON *sc__json_load(sc_context *ctx, const char *path, const char *what)
{
    int err, fd = sc__open_regular(path, &err);
    FILE *f = fd >= 0 ? fdopen(fd, "rb") : NULL;
    if (!f) {
        if (fd >= 0)
            close(fd);
        sc_context_fail(ctx, SC_IO, "%s: cannot open the %s: %s", path, what,
                        sc__file_error(fd >= 0 ? errno : err));
        return NULL;
    }
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    if (len < 0 || len > (1 << 26)) {
        fclose(f);
        sc_context_fail(ctx, SC_FORMAT, "%s: not a %s (size)", path, what);
        return NULL;
    }
    char *text = sc__alloc(ctx, (size_t)len + 1);
    size_t got = text ? fread(text, 1, (size_t)len, f) : 0;
    fclose(f);
    if (!text) {
        sc_context_fail(ctx, SC_OUT_OF_MEMORY, "%s: out of memory", path);
        return NULL;
    }
    text[got] = '\0';
    if (strlen(text) != got) {
        long at = (long)strlen(text);
        sc__free(ctx, text);
        sc_context_fail(ctx, SC_FORMAT, "%s: NUL byte at byte %ld (not a text file)", path, at);
        return NULL;
    }
    long nul = nul_escape(text, got);
    if (nul >= 0) {
        sc__free(ctx, text);
        sc_context_fail(ctx, SC_FORMAT, "%s: \\u0000 at byte %ld: strings may not contain NUL",
                        path, nul);
        return NULL;
    }
    const char *end = NULL;
    cJSON *root = cJSON_ParseWithLengthOpts(text, got + 1, &end, 1); /* nothing after it */
    if (!root) {
        const char *at = cJSON_GetErrorPtr();
        long off = at && at >= text && at <= text + got ? (long)(at - text) : -1;
        sc__free(ctx, text);
        sc_context_fail(ctx, SC_FORMAT, "%s: invalid JSON (or text after it) near byte %ld", path,
                        off);
        return NULL;
    }
    sc__free(ctx, text);
    const cJSON *dup = duplicate_key(root);
    if (dup) {
        sc_context_fail(ctx, SC_FORMAT, "%s: key \"%s\" appears twice in one object", path,
                        dup->string);
        cJSON_Delete(root);
        return NULL;
    }
    return root;
}

/* The directory of path, with its slash ("" for none), for relative paths. */
static void sc__dir_of(const char *path, char dir[4096])
{
    dir[0] = '\0';
    const char *slash = strrchr(path, '/');
    if (slash && (size_t)(slash - path) + 2 < 4096) {
        memcpy(dir, path, (size_t)(slash - path) + 1);
        dir[slash - path + 1] = '\0';
    }
}

sc_status sc_volume_file_load(sc_context *ctx, const char *path, sc_volume_desc *desc,
                              double **coeffs, char *source, size_t source_cap)
{
    if (!desc)
        return sc_context_fail(ctx, SC_INVALID_ARGUMENT, "volume file: NULL output");
    if (coeffs)
        *coeffs = NULL;
    cJSON *root = sc__json_load(ctx, path, "volume file");
    if (!root)
        return SC_FORMAT;
    char dir[4096], npy[4096], why[600];
    sc__dir_of(path, dir);
    sc_status st = SC_OK;
    if (!parse_patch(root, dir, "", ctx, 0, desc, coeffs, npy, why, sizeof why))
        st = sc_context_fail(ctx, SC_FORMAT, "%s: %s", path, why);
    else if (source)
        snprintf(source, source_cap, "%s", npy);
    desc->coeffs = coeffs ? *coeffs : NULL;
    desc->copy_coeffs = 0;
    cJSON_Delete(root);
    return st;
}

sc_status sc_volume_file_write(sc_context *ctx, const char *path, const char *coeffs_path,
                               const sc_volume_desc *d, const char *source)
{
    cJSON *root = cJSON_CreateObject();
    int ok = root != NULL;
    ok = ok && cJSON_AddStringToObject(root, "coeffs", coeffs_path);
    if (ok) {
        int orders[3] = {d->order[0], d->order[1], d->order[2]};
        ok = cJSON_AddItemToObject(root, "order", cJSON_CreateIntArray(orders, 3));
    }
    ok = ok && cJSON_AddStringToObject(root, "domain",
                                       d->domain == SC_DOMAIN_FULL ? "full" : "valid");
    if (ok)
        ok = cJSON_AddItemToObject(root, "placement", cJSON_CreateDoubleArray(d->placement, 12));
    if (ok && source)
        ok = cJSON_AddStringToObject(root, "source", source) != NULL;
    char *text = ok ? cJSON_Print(root) : NULL;
    cJSON_Delete(root);
    if (!text)
        return sc_context_fail(ctx, SC_OUT_OF_MEMORY, "%s: out of memory", path);
    sc_outfile out;
    int err = sc__outfile_create(path, &out);
    size_t n = strlen(text);
    if (!err) {
        const char *p = text;
        size_t left = n;
        while (left > 0 && !err) {
            ssize_t w = write(out.fd, p, left);
            if (w < 0 && errno == EINTR)
                continue;
            if (w <= 0)
                err = errno ? errno : EIO;
            else
                p += w, left -= (size_t)w;
        }
        if (!err && write(out.fd, "\n", 1) != 1)
            err = errno ? errno : EIO;
        if (err)
            sc__outfile_abort(&out);
        else
            err = sc__outfile_commit(path, &out);
    }
    cJSON_free(text);
    return err ? sc_context_fail(ctx, SC_IO, "%s: cannot write: %s", path, strerror(err)) : SC_OK;
}

/* Patch idx's "color": the .npy of its colour volume, shape its mesh
 * and 3, read and set, its path recorded. */
static sc_status patch_color(sc_context *ctx, sc_scene *scene, int idx, const cJSON *col,
                             const char *dir, const char *path, const char *at)
{
    if (!cJSON_IsString(col))
        return sc_context_fail(ctx, SC_FORMAT,
                               "%s: %scolor: expected the path of a .npy file of shape "
                               "(nu, nv, nw, 3)", path, at);
    char cpath[8192];
    snprintf(cpath, sizeof cpath, "%s%s", col->valuestring[0] == '/' ? "" : dir,
             col->valuestring);
    double *planes = NULL;
    int64_t dims[3];
    sc_status st = sc_npy_read_channels(ctx, cpath, 3, &planes, dims);
    if (st != SC_OK) {
        const char *m = NULL;
        sc_context_error(ctx, &m);
        return sc_context_fail(ctx, st == SC_OUT_OF_MEMORY ? st : SC_FORMAT, "%s: %scolor: %s",
                               path, at, m ? m : "cannot read");
    }
    sc_volume_desc d;
    sc_volume_get_desc(sc_scene_patch(scene, idx), &d);
    if (dims[0] != d.dims[0] || dims[1] != d.dims[1] || dims[2] != d.dims[2]) {
        sc_free(ctx, planes);
        return sc_context_fail(ctx, SC_FORMAT,
                               "%s: %scolor: shape (%lld, %lld, %lld, 3), but the patch's mesh "
                               "is (%d, %d, %d)", path, at, (long long)dims[0],
                               (long long)dims[1], (long long)dims[2], (int)d.dims[0],
                               (int)d.dims[1], (int)d.dims[2]);
    }
    size_t n = (size_t)dims[0] * dims[1] * dims[2];
    const double *rgb[3] = {planes, planes + n, planes + 2 * n};
    st = sc_scene_set_patch_color(scene, idx, rgb);
    sc_free(ctx, planes);
    if (st == SC_OK)
        st = sc__scene_set_color_source(scene, idx, cpath);
    if (st != SC_OK) {
        const char *m = NULL;
        sc_context_error(ctx, &m);
        return sc_context_fail(ctx, st, "%s: %scolor: %s", path, at, m ? m : "invalid");
    }
    return SC_OK;
}

sc_status sc_scene_load(sc_context *ctx, const char *path, sc_scene **out)
{
    if (!out)
        return sc_context_fail(ctx, SC_INVALID_ARGUMENT, "scene: out is NULL");
    *out = NULL;
    cJSON *root = sc__json_load(ctx, path, "scene file");
    if (!root)
        return SC_FORMAT;
    char dir[4096]; /* of the scene file: coefficient paths are relative to it */
    sc__dir_of(path, dir);
    sc_status st = SC_OK;
    const cJSON *patches = cJSON_GetObjectItemCaseSensitive(root, "patches");
    if (!cJSON_IsObject(root) || !cJSON_IsArray(patches) || cJSON_GetArraySize(patches) == 0) {
        st = sc_context_fail(ctx, SC_FORMAT, "%s: patches: expected a non-empty array", path);
        goto done;
    }
    for (const cJSON *k = root->child; k; k = k->next)
        if (strcmp(k->string, "patches")) {
            st = sc_context_fail(ctx, SC_FORMAT, "%s: %s: unknown key (patches)", path, k->string);
            goto done;
        }
    sc_scene *scene = NULL;
    if ((st = sc_scene_create(ctx, &scene)) != SC_OK)
        goto done;
    int idx = 0;
    for (const cJSON *p = patches->child; p; p = p->next, idx++) {
        sc_volume_desc d;
        double *data = NULL;
        char why[600], source[4096], at[32];
        snprintf(at, sizeof at, "patches[%d].", idx);
        const cJSON *vref = cJSON_GetObjectItemCaseSensitive(p, "volume");
        if (vref) { /* {"volume": "v.json"}: a volume file (from fit) as the patch */
            int keys = cJSON_GetArraySize(p);
            if (!cJSON_IsString(vref) ||
                keys != 1 + (cJSON_GetObjectItemCaseSensitive(p, "color") != NULL)) {
                st = sc_context_fail(ctx, SC_FORMAT,
                                     "%s: %svolume: expected the path of a volume file, alone "
                                     "(or with a color)", path, at);
                break;
            }
            char vpath[8192];
            snprintf(vpath, sizeof vpath, "%s%s", vref->valuestring[0] == '/' ? "" : dir,
                     vref->valuestring);
            if ((st = sc_volume_file_load(ctx, vpath, &d, &data, source, sizeof source)) !=
                SC_OK) {
                const char *m = NULL;
                sc_context_error(ctx, &m);
                st = sc_context_fail(ctx, st, "%s: %svolume: %s", path, at, m ? m : "invalid");
                break;
            }
        } else if (!parse_patch(p, dir, at, ctx, 1, &d, &data, source, why, sizeof why)) {
            st = sc_context_fail(ctx, SC_FORMAT, "%s: %s", path, why);
            break;
        }
        d.coeffs = data;
        st = sc_scene_add_patch(scene, &d, NULL);
        sc_free(ctx, data);
        if (st == SC_OK)
            st = sc__scene_set_source(scene, idx, source);
        if (st != SC_OK) {
            const char *m = NULL;
            sc_context_error(ctx, &m);
            st = sc_context_fail(ctx, st, "%s: patches[%d]: %s", path, idx, m ? m : "invalid");
            break;
        }
        const cJSON *col = cJSON_GetObjectItemCaseSensitive(p, "color");
        if (col && (st = patch_color(ctx, scene, idx, col, dir, path, at)) != SC_OK)
            break;
    }
    if (st != SC_OK)
        sc_scene_destroy(scene);
    else
        *out = scene;
done:
    cJSON_Delete(root);
    return st;
}
