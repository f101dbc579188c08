/* sc_scene_file.c -- scene files (JSON, read with cJSON; docs/scenes.md).
 *
 *   {"patches": [{"coeffs": "a.npy", "order": 4, "domain": "valid",
 *                 "placement": [a11, a12, a13, b1, ..., b3]}
 *                 or "placement": {"scale": s | [sx, sy, sz],
 *                                  "rotate_deg": [rx, ry, rz],
 *                                  "translate": [x, y, z]}]}
 *
 * Coefficient paths are relative to the scene file.  The placement form
 * maps p to R (S p) + t with R = Rz Ry Rx (degrees, right-handed). */
#include "splinecast_scene.h"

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
static int parse_patch(const cJSON *p, const char *dir, int idx, sc_context *ctx,
                       sc_volume_desc *d, double **data, char path[4096], char *why_out,
                       size_t why_len)
{
    char why[512];
    int ok = 1;
    sc_volume_desc_init(d);
    *data = NULL;
    if (!cJSON_IsObject(p)) {
        ok = BAD("patches[%d]: expected an object", idx);
        goto out;
    }
    for (const cJSON *k = p->child; k; k = k->next)
        if (strcmp(k->string, "coeffs") && strcmp(k->string, "order") &&
            strcmp(k->string, "domain") && strcmp(k->string, "placement")) {
            ok = BAD("patches[%d].%s: unknown key (coeffs, order, domain, placement)", idx,
                     k->string);
            goto out;
        }
    const cJSON *c = cJSON_GetObjectItemCaseSensitive(p, "coeffs");
    if (!cJSON_IsString(c)) {
        ok = BAD("patches[%d].coeffs: expected the path of a .npy file", idx);
        goto out;
    }
    if (c->valuestring[0] == '/')
        snprintf(path, 4096, "%s", c->valuestring);
    else
        snprintf(path, 4096, "%s%s", dir, c->valuestring);
    int64_t dims[3];
    if (sc_npy_read(ctx, path, data, dims) != SC_OK) {
        const char *m = NULL;
        sc_context_error(ctx, &m);
        ok = BAD("patches[%d].coeffs: %s", idx, m ? m : "cannot read");
        goto out;
    }
    for (int a = 0; a < 3; a++) {
        if (dims[a] > INT32_MAX) {
            ok = BAD("patches[%d].coeffs: mesh too large", idx);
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
            ok = BAD("patches[%d].order: expected 1..4 or [ou, ov, ow]", idx);
            goto out;
        }
        for (int a = 0; a < 3; a++) {
            if (v[a] != floor(v[a]) || v[a] < 1 || v[a] > 4) {
                ok = BAD("patches[%d].order: orders are integers 1..4", idx);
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
            ok = BAD("patches[%d].domain: expected \"valid\" or \"full\"", idx);
            goto out;
        }
    }
    const cJSON *pl = cJSON_GetObjectItemCaseSensitive(p, "placement");
    if (cJSON_IsArray(pl)) {
        if (!get_vec(pl, d->placement, 12)) {
            ok = BAD("patches[%d].placement: expected 12 numbers, row-major [A|b]", idx);
            goto out;
        }
    } else if (cJSON_IsObject(pl)) {
        double sc3[3] = {1, 1, 1}, rot[3] = {0, 0, 0}, tr[3] = {0, 0, 0};
        for (const cJSON *k = pl->child; k; k = k->next) {
            if (!strcmp(k->string, "scale")) {
                if (cJSON_IsNumber(k))
                    sc3[0] = sc3[1] = sc3[2] = k->valuedouble;
                else if (!get_vec(k, sc3, 3)) {
                    ok = BAD("patches[%d].placement.scale: expected s or [sx, sy, sz]", idx);
                    goto out;
                }
            } else if (!strcmp(k->string, "rotate_deg")) {
                if (!get_vec(k, rot, 3)) {
                    ok = BAD("patches[%d].placement.rotate_deg: expected [rx, ry, rz]", idx);
                    goto out;
                }
            } else if (!strcmp(k->string, "translate")) {
                if (!get_vec(k, tr, 3)) {
                    ok = BAD("patches[%d].placement.translate: expected [x, y, z]", idx);
                    goto out;
                }
            } else {
                ok = BAD("patches[%d].placement.%s: unknown key (scale, rotate_deg, translate)",
                         idx, k->string);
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
        ok = BAD("patches[%d].placement: expected 12 numbers or {scale, rotate_deg, translate}", idx);
        goto out;
    }
out:
    if (!ok) {
        snprintf(why_out, why_len, "%s", why);
        sc_free(ctx, *data);
        *data = NULL;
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

sc_status sc_scene_load(sc_context *ctx, const char *path, sc_scene **out)
{
    if (!out)
        return sc_context_fail(ctx, SC_INVALID_ARGUMENT, "scene: out is NULL");
    *out = NULL;
    int err, fd = sc__open_regular(path, &err);
    FILE *f = fd >= 0 ? fdopen(fd, "rb") : NULL;
    if (!f) {
        if (fd >= 0)
            close(fd);
        return sc_context_fail(ctx, SC_IO, "%s: cannot open the scene file: %s", path,
                               sc__file_error(fd >= 0 ? errno : err));
    }
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    if (len < 0 || len > (1 << 26)) {
        fclose(f);
        return sc_context_fail(ctx, SC_FORMAT, "%s: not a scene file (size)", path);
    }
    char *text = malloc((size_t)len + 1);
    size_t got = text ? fread(text, 1, (size_t)len, f) : 0;
    fclose(f);
    if (!text)
        return SC_OUT_OF_MEMORY;
    text[got] = '\0';
    if (strlen(text) != got) {
        long at = (long)strlen(text);
        free(text);
        return sc_context_fail(ctx, SC_FORMAT, "%s: NUL byte at byte %ld (not a text file)",
                               path, at);
    }
    long nul = nul_escape(text, got);
    if (nul >= 0) {
        free(text);
        return sc_context_fail(ctx, SC_FORMAT,
                               "%s: \\u0000 at byte %ld: strings may not contain NUL", path, nul);
    }
    const char *end = NULL;
    cJSON *root = cJSON_ParseWithLengthOpts(text, got + 1, &end, 1); /* nothing after it */
    if (!root) {
        const char *at = cJSON_GetErrorPtr();
        long off = at && at >= text && at <= text + got ? (long)(at - text) : -1;
        free(text);
        return sc_context_fail(ctx, SC_FORMAT, "%s: invalid JSON (or text after it) near byte %ld",
                               path, off);
    }
    free(text);
    const cJSON *dup = duplicate_key(root);
    if (dup) {
        sc_status e = sc_context_fail(ctx, SC_FORMAT, "%s: key \"%s\" appears twice in one object",
                                      path, dup->string);
        cJSON_Delete(root);
        return e;
    }
    /* the directory of the scene file, for relative coefficient paths */
    char dir[4096] = "";
    const char *slash = strrchr(path, '/');
    if (slash && (size_t)(slash - path) + 2 < sizeof dir) {
        memcpy(dir, path, (size_t)(slash - path) + 1);
        dir[slash - path + 1] = '\0';
    }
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
        char why[600], source[4096];
        if (!parse_patch(p, dir, idx, ctx, &d, &data, source, why, sizeof why)) {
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
    }
    if (st != SC_OK)
        sc_scene_destroy(scene);
    else
        *out = scene;
done:
    cJSON_Delete(root);
    return st;
}
