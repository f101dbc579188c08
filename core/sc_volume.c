/* sc_volume.c -- the trivariate: validation, placement, point evaluation. */
#include "sc_internal.h"

#include "sc_iso.h"
#include "sc_segment.h"

#include <math.h>
#include <string.h>

void sc_volume_desc_init(sc_volume_desc *desc)
{
    memset(desc, 0, sizeof *desc);
    for (int a = 0; a < 3; a++) {
        desc->order[a] = 4;
        desc->placement[a * 4 + a] = 1.0;
    }
    desc->domain = SC_DOMAIN_VALID;
    desc->copy_coeffs = 1;
}

static const char *const sc__axis_name = "uvw";

int sc__mat3_inverse(const double m[9], double inv[9])
{
    double c[9] = {
        m[4] * m[8] - m[5] * m[7], m[2] * m[7] - m[1] * m[8], m[1] * m[5] - m[2] * m[4],
        m[5] * m[6] - m[3] * m[8], m[0] * m[8] - m[2] * m[6], m[2] * m[3] - m[0] * m[5],
        m[3] * m[7] - m[4] * m[6], m[1] * m[6] - m[0] * m[7], m[0] * m[4] - m[1] * m[3]};
    double det = m[0] * c[0] + m[1] * c[3] + m[2] * c[6];
    /* Relative test: det against the product of the row lengths, so that
     * uniform scales of 1e-6 or 1e6 are fine but flat maps are not. */
    double rn = 1;
    for (int r = 0; r < 3; r++)
        rn *= sqrt(m[3 * r] * m[3 * r] + m[3 * r + 1] * m[3 * r + 1] +
                   m[3 * r + 2] * m[3 * r + 2]);
    if (!isfinite(det) || !(fabs(det) > 1e-12 * rn) || !isfinite(rn))
        return 0;
    for (int k = 0; k < 9; k++)
        inv[k] = c[k] / det;
    return 1;
}

sc_status sc_volume_check_coeffs(const sc_volume *vol)
{
    const int32_t *n = vol->n;
    size_t total = (size_t)n[0] * n[1] * n[2];
    const double lim = vol->coeff_limit;
    for (size_t x = 0; x < total; x++) {
        double v = vol->coeffs[x];
        if (!(fabs(v) <= lim)) {
            size_t k = x % n[2], j = (x / n[2]) % n[1], i = x / ((size_t)n[1] * n[2]);
            if (!isfinite(v))
                return sc__fail(vol->ctx, SC_INVALID_ARGUMENT,
                                "coefficient (%zu, %zu, %zu) is %s", i, j, k,
                                isnan(v) ? "NaN" : "infinite");
            return sc__fail(vol->ctx, SC_RANGE,
                            "coefficient (%zu, %zu, %zu) = %g is too large: tau along a ray "
                            "would overflow; |P| must be at most %g for this domain and "
                            "placement (scale the coefficients down)",
                            i, j, k, v, lim);
        }
    }
    return SC_OK;
}

double sc_volume_coeff_limit(const sc_volume *vol) { return vol->coeff_limit; }

/* 1e300 over the longest chord through D: a chord is at most the sum of
 * the box's world edge lengths, and |q| <= max |P| (the basis is a
 * partition of unity on D, and at most 1 anywhere). */
static double sc__coeff_limit(const sc_volume *vol)
{
    double L = 0;
    for (int a = 0; a < 3; a++) {
        double col = sqrt(vol->A[a] * vol->A[a] + vol->A[3 + a] * vol->A[3 + a] +
                          vol->A[6 + a] * vol->A[6 + a]);
        L += col * (vol->hi[a] - vol->lo[a]);
    }
    return 1e300 / (L > 1 ? L : 1);
}

/* geometry_only: no coefficients (desc->coeffs may be NULL, and is not
 * kept or read). */
static sc_status sc__volume_make(sc_context *ctx, const sc_volume_desc *desc, int geometry_only,
                                 sc_volume **out);

sc_status sc_volume_create(sc_context *ctx, const sc_volume_desc *desc,
                           sc_volume **out)
{
    return sc__volume_make(ctx, desc, 0, out);
}

sc_status sc__volume_geometry(sc_context *ctx, const sc_volume_desc *desc, sc_volume **out)
{
    return sc__volume_make(ctx, desc, 1, out);
}

static sc_status sc__volume_make(sc_context *ctx, const sc_volume_desc *desc, int geometry_only,
                                 sc_volume **out)
{
    if (!out)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "volume: out is NULL");
    *out = NULL;
    if (!ctx || !desc)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "volume: context or description is NULL");
    for (int a = 0; a < 3; a++) {
        if (desc->order[a] < 1 || desc->order[a] > SC_MAX_ORDER)
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "volume: order along %c is %d; orders must be 1..4",
                            sc__axis_name[a], (int)desc->order[a]);
        if (desc->dims[a] < desc->order[a])
            return sc__fail(ctx, SC_INVALID_ARGUMENT,
                            "volume: %d coefficients along %c is fewer than the order %d",
                            (int)desc->dims[a], sc__axis_name[a], (int)desc->order[a]);
    }
    if (desc->domain != SC_DOMAIN_VALID && desc->domain != SC_DOMAIN_FULL)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "volume: unknown domain %d", (int)desc->domain);
    if (!desc->coeffs && !geometry_only)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "volume: coeffs is NULL");
    size_t total, bytes;
    if (!sc__mul_size((size_t)desc->dims[0], (size_t)desc->dims[1], &total) ||
        !sc__mul_size(total, (size_t)desc->dims[2], &total) ||
        !sc__mul_size(total, sizeof(double), &bytes) || total > (size_t)INT64_MAX / 8)
        return sc__fail(ctx, SC_RANGE, "volume: %d x %d x %d coefficients overflow the address space",
                        (int)desc->dims[0], (int)desc->dims[1], (int)desc->dims[2]);
    double A[9], b[3], Ainv[9];
    for (int r = 0; r < 3; r++) {
        for (int c = 0; c < 3; c++)
            A[3 * r + c] = desc->placement[4 * r + c];
        b[r] = desc->placement[4 * r + 3];
        if (!isfinite(b[r]))
            return sc__fail(ctx, SC_INVALID_ARGUMENT, "volume: placement offset is not finite");
    }
    if (!sc__mat3_inverse(A, Ainv))
        return sc__fail(ctx, SC_INVALID_ARGUMENT,
                        "volume: placement matrix is singular, nearly singular or not finite");

    sc_volume *vol = sc__calloc(ctx, 1, sizeof *vol);
    if (!vol)
        return SC_OUT_OF_MEMORY;
    vol->ctx = ctx;
    vol->domain = desc->domain;
    memcpy(vol->A, A, sizeof A);
    memcpy(vol->b, b, sizeof b);
    memcpy(vol->Ainv, Ainv, sizeof Ainv);
    int deg = 0;
    for (int a = 0; a < 3; a++) {
        vol->n[a] = desc->dims[a];
        vol->o[a] = desc->order[a];
        deg += vol->o[a] - 1;
        if (vol->domain == SC_DOMAIN_VALID) {
            vol->lo[a] = vol->o[a] - 1;
            vol->hi[a] = vol->n[a];
            vol->cell_lo[a] = vol->o[a] - 1;
            vol->cell_hi[a] = vol->n[a] - 1;
        } else {
            vol->lo[a] = 0;
            vol->hi[a] = vol->n[a] + vol->o[a] - 1;
            vol->cell_lo[a] = 0;
            vol->cell_hi[a] = vol->n[a] + vol->o[a] - 2;
        }
    }
    vol->gauss_n = (deg + 2) / 2;
    vol->blocks_inside = vol->domain == SC_DOMAIN_VALID;
    vol->coeff_limit = sc__coeff_limit(vol);
    if (geometry_only) {
        vol->coeffs = NULL;
        *out = vol;
        return SC_OK;
    }
    if (desc->copy_coeffs) {
        vol->owned = sc__alloc(ctx, bytes);
        if (!vol->owned) {
            sc__free(ctx, vol);
            return SC_OUT_OF_MEMORY;
        }
        memcpy(vol->owned, desc->coeffs, bytes);
        vol->coeffs = vol->owned;
    } else {
        vol->coeffs = desc->coeffs;
    }
    sc_status st = sc_volume_check_coeffs(vol);
    if (st != SC_OK) {
        sc_volume_destroy(vol);
        return st;
    }
    *out = vol;
    return SC_OK;
}

void sc_volume_destroy(sc_volume *vol)
{
    if (!vol)
        return;
    sc_context *ctx = vol->ctx;
    sc__free(ctx, vol->owned);
    sc__free(ctx, vol);
}

void sc_volume_get_desc(const sc_volume *vol, sc_volume_desc *desc)
{
    memset(desc, 0, sizeof *desc);
    for (int a = 0; a < 3; a++) {
        desc->dims[a] = vol->n[a];
        desc->order[a] = vol->o[a];
        for (int c = 0; c < 3; c++)
            desc->placement[4 * a + c] = vol->A[3 * a + c];
        desc->placement[4 * a + 3] = vol->b[a];
    }
    desc->domain = vol->domain;
    desc->coeffs = vol->coeffs;
    desc->copy_coeffs = vol->owned != NULL;
}

double *sc_volume_coeffs(sc_volume *vol) { return vol->owned; }

void sc_volume_domain_box(const sc_volume *vol, double param_lo[3],
                          double param_hi[3], double world_lo[3],
                          double world_hi[3])
{
    for (int a = 0; a < 3; a++) {
        if (param_lo)
            param_lo[a] = vol->lo[a];
        if (param_hi)
            param_hi[a] = vol->hi[a];
    }
    if (!world_lo && !world_hi)
        return;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int c = 0; c < 8; c++) {
        double p[3] = {(c & 1) ? vol->hi[0] : vol->lo[0], (c & 2) ? vol->hi[1] : vol->lo[1],
                       (c & 4) ? vol->hi[2] : vol->lo[2]};
        double x[3];
        sc__mat3_vec(vol->A, p, x);
        for (int a = 0; a < 3; a++) {
            x[a] += vol->b[a];
            if (x[a] < lo[a])
                lo[a] = x[a];
            if (x[a] > hi[a])
                hi[a] = x[a];
        }
    }
    for (int a = 0; a < 3; a++) {
        if (world_lo)
            world_lo[a] = lo[a];
        if (world_hi)
            world_hi[a] = hi[a];
    }
}

sc_status sc_volume_eval(const sc_volume *vol, const double x[3], double *q,
                         double grad[3])
{
    double rel[3] = {x[0] - vol->b[0], x[1] - vol->b[1], x[2] - vol->b[2]}, p[3];
    sc__mat3_vec(vol->Ainv, rel, p);
    int cell[3];
    double f[3];
    for (int a = 0; a < 3; a++) {
        if (!(p[a] >= vol->lo[a] && p[a] <= vol->hi[a]))
            return sc__fail(vol->ctx, SC_RANGE,
                            "eval: point (%g, %g, %g) is outside the domain", x[0], x[1], x[2]);
        double c = floor(p[a]);
        if (c > vol->cell_hi[a])
            c = vol->cell_hi[a];
        cell[a] = (int)c;
        f[a] = p[a] - c;
    }
    double local[64];
    ptrdiff_t si, sj;
    const double *P = sc__block(vol, cell, local, &si, &sj);
    double gp[3];
    sc__block_eval(P, si, sj, vol->o, f, q, gp);
    if (grad) /* grad_world = A^-T grad_param */
        for (int a = 0; a < 3; a++)
            grad[a] = vol->Ainv[a] * gp[0] + vol->Ainv[3 + a] * gp[1] + vol->Ainv[6 + a] * gp[2];
    return SC_OK;
}
