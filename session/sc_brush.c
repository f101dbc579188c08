/* sc_brush.c -- spherical brushes as batches of coefficient edits (the
 * semantics are documented in splinecast_session.h). */
#include "sc_session_internal.h"

#include <math.h>
#include <string.h>

sc_status sc__brush_edits(sc_session *s, const sc_brush *b, size_t *count)
{
    sc_context *ctx = s->ctx;
    *count = 0;
    if (!b)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "brush: NULL");
    if (b->op < SC_BRUSH_ADD || b->op > SC_BRUSH_SET)
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "brush: unknown operation %d", (int)b->op);
    for (int a = 0; a < 3; a++)
        if (!isfinite(b->center[a]))
            return sc__fail(ctx, SC_INVALID_ARGUMENT, "brush: centre is not finite");
    if (!(b->radius > 0) || !isfinite(b->radius))
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "brush: radius %g must be positive and finite",
                        b->radius);
    if (!isfinite(b->amount))
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "brush: amount is not finite");
    if (b->op == SC_BRUSH_SMOOTH && (b->amount < 0 || b->amount > 1))
        return sc__fail(ctx, SC_INVALID_ARGUMENT, "brush: smooth amount %g is outside [0, 1]",
                        b->amount);
    const sc_volume *vol = s->vol;
    const int *o = vol->o;
    /* Parametric bounds of the sphere: |p_a - c_a| <= r * |row a of A^-1|. */
    double pc[3], rel[3];
    for (int a = 0; a < 3; a++)
        rel[a] = b->center[a] - vol->b[a];
    sc__mat3_vec(vol->Ainv, rel, pc);
    int32_t lo[3], hi[3];
    for (int a = 0; a < 3; a++) {
        const double *row = vol->Ainv + 3 * a;
        double ext = b->radius * sqrt(sc__dot3(row, row));
        /* coefficient i sits at p = i + o/2 */
        double l = ceil(pc[a] - ext - 0.5 * o[a]), h = floor(pc[a] + ext - 0.5 * o[a]);
        l = l < 0 ? 0 : l;
        h = h > s->n[a] - 1 ? s->n[a] - 1 : h;
        if (l > h)
            return SC_OK; /* misses the mesh */
        lo[a] = (int32_t)l;
        hi[a] = (int32_t)h + 1;
        /* the store can change only its editable box */
        lo[a] = lo[a] < s->lo[a] ? s->lo[a] : lo[a];
        hi[a] = hi[a] > s->hi[a] ? s->hi[a] : hi[a];
        if (lo[a] >= hi[a])
            return SC_OK;
    }
    size_t cap = (size_t)(hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
    if (cap > s->edits_cap) {
        sc_edit *e = sc__alloc(ctx, cap * sizeof *e);
        if (!e)
            return SC_OUT_OF_MEMORY;
        sc__free(ctx, s->edits);
        s->edits = e;
        s->edits_cap = cap;
    }
    const double *P = vol->coeffs;
    const int32_t *n = s->n;
    size_t m = 0;
    double r2 = b->radius * b->radius;
    for (int32_t i = lo[0]; i < hi[0]; i++)
        for (int32_t j = lo[1]; j < hi[1]; j++)
            for (int32_t k = lo[2]; k < hi[2]; k++) {
                double p[3] = {i + 0.5 * o[0], j + 0.5 * o[1], k + 0.5 * o[2]}, x[3];
                sc__mat3_vec(vol->A, p, x);
                double d2 = 0;
                for (int a = 0; a < 3; a++) {
                    double dx = x[a] + vol->b[a] - b->center[a];
                    d2 += dx * dx;
                }
                if (!(d2 < r2))
                    continue;
                double q = 1 - d2 / r2, f = q * q;
                int64_t c = ((int64_t)i * n[1] + j) * n[2] + k;
                double v = P[c], nv;
                switch (b->op) {
                case SC_BRUSH_ADD:
                    nv = v + b->amount * f;
                    break;
                case SC_BRUSH_SUB:
                    nv = v - b->amount * f;
                    break;
                case SC_BRUSH_SET:
                    nv = v + f * (b->amount - v);
                    break;
                default: { /* SMOOTH: toward the mean of the face neighbours */
                    double sum = 0;
                    int cnt = 0;
                    int32_t ijk[3] = {i, j, k};
                    int64_t stride[3] = {(int64_t)n[1] * n[2], n[2], 1};
                    for (int a = 0; a < 3; a++) {
                        if (ijk[a] > 0)
                            sum += P[c - stride[a]], cnt++;
                        if (ijk[a] < n[a] - 1)
                            sum += P[c + stride[a]], cnt++;
                    }
                    nv = cnt ? v + b->amount * f * (sum / cnt - v) : v;
                }
                }
                s->edits[m].op = SC_EDIT_SET;
                s->edits[m].i = i;
                s->edits[m].j = j;
                s->edits[m].k = k;
                s->edits[m].value = nv;
                m++;
            }
    *count = m;
    return SC_OK;
}
