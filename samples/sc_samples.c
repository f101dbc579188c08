/* sc_samples.c -- opening a sampled volume by its content, the checks
 * every format shares (finite values, or nan_as), and the geometry
 * defaults (see splinecast_samples.h). */
#include "sc_samples_internal.h"

#include "sc_file.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

void sc_samples_opts_init(sc_samples_opts *opts)
{
    memset(opts, 0, sizeof *opts);
}

void sc__samples_diagonal(const double *sp, double a[12])
{
    memset(a, 0, 12 * sizeof *a);
    for (int r = 0; r < 3; r++)
        a[4 * r + r] = sp ? sp[r] : 1.0;
}

int sc_samples_have(sc_samples_format f)
{
    switch (f) {
    case SC_SAMPLES_NIFTI:
#ifdef SPLINECAST_HAVE_NIFTI
        return 1;
#else
        return 0;
#endif
    case SC_SAMPLES_TIFF:
#ifdef SPLINECAST_HAVE_TIFF
        return 1;
#else
        return 0;
#endif
    default:
        return 1;
    }
}

/* The format of path from its first bytes, then its name. */
static sc_samples_format sc__sniff(const char *path)
{
    unsigned char b[352] = {0};
    int err, fd = sc__open_regular(path, &err);
    ssize_t n = 0;
    if (fd >= 0) {
        n = read(fd, b, sizeof b);
        close(fd);
    }
    size_t pl = strlen(path);
#define ENDS(s) (pl >= strlen(s) && !strcmp(path + pl - strlen(s), s))
    if (n >= 6 && !memcmp(b, "\x93NUMPY", 6))
        return SC_SAMPLES_NPY;
    if (n >= 4 && (!memcmp(b, "II*\0", 4) || !memcmp(b, "MM\0*", 4) || !memcmp(b, "II+\0", 4) ||
                   !memcmp(b, "MM\0+", 4)))
        return SC_SAMPLES_TIFF;
    if ((n >= 348 && (!memcmp(b + 344, "n+1", 4) || !memcmp(b + 344, "ni1", 4))) ||
        (n >= 8 && (!memcmp(b + 4, "n+2\0", 4) || !memcmp(b + 4, "ni2\0", 4))) ||
        ENDS(".nii") || ENDS(".nii.gz") || ENDS(".hdr") || ENDS(".img") ||
        (n >= 2 && b[0] == 0x1f && b[1] == 0x8b)) /* gzip: a .nii.gz by another name */
        return SC_SAMPLES_NIFTI;
    if (ENDS(".tif") || ENDS(".tiff"))
        return SC_SAMPLES_TIFF;
    if (ENDS(".npy"))
        return SC_SAMPLES_NPY;
#undef ENDS
    return SC_SAMPLES_AUTO;
}

sc_status sc_samples_open(sc_context *ctx, const char *path, const sc_samples_opts *opts,
                          sc_samples **out)
{
    if (!out || !path)
        return sc_context_fail(ctx, SC_INVALID_ARGUMENT, "samples: NULL argument");
    *out = NULL;
    sc_samples_opts defaults;
    if (!opts) {
        sc_samples_opts_init(&defaults);
        opts = &defaults;
    }
    if (opts->has_spacing)
        for (int a = 0; a < 3; a++)
            if (!(opts->spacing[a] > 0) || !isfinite(opts->spacing[a]))
                return sc_context_fail(ctx, SC_INVALID_ARGUMENT,
                                       "%s: spacing %g on axis %d must be positive and finite",
                                       path, opts->spacing[a], a);
    if (opts->has_nan_as && !isfinite(opts->nan_as))
        return sc_context_fail(ctx, SC_INVALID_ARGUMENT, "%s: the value for NaN must be finite",
                               path);
    sc_samples *s = calloc(1, sizeof *s);
    if (!s)
        return sc_context_fail(ctx, SC_OUT_OF_MEMORY, "%s: out of memory", path);
    s->ctx = ctx;
    s->opts = *opts;
    snprintf(s->name, sizeof s->name, "%s", path);
    s->info.scale = 1;
    s->info.frames = 1;
    sc_samples_format f = opts->format;
    if (f == SC_SAMPLES_AUTO)
        f = opts->nslices ? SC_SAMPLES_TIFF : opts->dtype ? SC_SAMPLES_RAW : sc__sniff(path);
    sc_status st;
    switch (f) {
    case SC_SAMPLES_NPY:
        st = sc__samples_open_npy(s);
        break;
    case SC_SAMPLES_RAW:
        st = sc__samples_open_raw(s);
        break;
    case SC_SAMPLES_NIFTI:
        st = sc_samples_have(f) ? sc__samples_open_nifti(s)
                                : sc_context_fail(ctx, SC_UNSUPPORTED,
                                                  "%s: this build reads no NIfTI (libnifti2)", path);
        break;
    case SC_SAMPLES_TIFF:
        st = sc_samples_have(f) ? sc__samples_open_tiff(s)
                                : sc_context_fail(ctx, SC_UNSUPPORTED,
                                                  "%s: this build reads no TIFF (libtiff)", path);
        break;
    default:
        st = sc_context_fail(ctx, SC_FORMAT,
                             "%s: not a sampled volume this reads (.npy, NIfTI .nii/.nii.gz, TIFF; "
                             "raw data needs --shape and --dtype)",
                             path);
    }
    if (st == SC_OK) {
        for (int a = 0; a < 3; a++)
            if (s->info.dims[a] < 1)
                st = sc_context_fail(ctx, SC_FORMAT, "%s: dimension %d is empty", path, a);
    }
    if (st == SC_OK && opts->has_spacing) {
        sc__samples_diagonal(opts->spacing, s->info.affine);
        s->info.affine_source = "spacing";
    }
    if (st != SC_OK) {
        sc_samples_close(s);
        return st;
    }
    *out = s;
    return SC_OK;
}

void sc_samples_get_info(const sc_samples *s, sc_samples_info *info) { *info = s->info; }

sc_status sc_samples_read(sc_samples *s, double *dst, const ptrdiff_t st[3])
{
    sc_status r = s->read(s, dst, st);
    if (r != SC_OK)
        return r;
    const int64_t *n = s->info.dims;
    const double scale = s->info.scale, offset = s->info.offset;
    for (int64_t i = 0; i < n[0]; i++)
        for (int64_t j = 0; j < n[1]; j++) {
            double *row = dst + i * st[0] + j * st[1];
            for (int64_t k = 0; k < n[2]; k++) {
                double *v = row + k * st[2];
                if (scale != 1 || offset != 0)
                    *v = scale * *v + offset;
                if (!isfinite(*v)) {
                    if (!s->opts.has_nan_as)
                        return sc_context_fail(s->ctx, SC_FORMAT,
                                               "%s: sample (%lld, %lld, %lld) is %s (give a value "
                                               "for it: --nan-as V)",
                                               s->name, (long long)i, (long long)j, (long long)k,
                                               isnan(*v) ? "NaN" : "infinite");
                    *v = s->opts.nan_as;
                }
            }
        }
    return SC_OK;
}

void sc_samples_close(sc_samples *s)
{
    if (!s)
        return;
    if (s->close)
        s->close(s);
    free(s);
}
