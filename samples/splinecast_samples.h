/*
 * splinecast_samples.h -- sampled volumes in: .npy, raw, NIfTI-1/2 and TIFF
 * stacks, read with their geometry and fitted into coefficients
 * (docs/fitting.md).
 *
 * A layer above the core (like image files): NIfTI needs libnifti2, TIFF
 * needs libtiff, each optional at build time (sc_samples_have says which a
 * build has).  A sampled volume is an array of n0 x n1 x n2 values indexed
 * (i, j, k), with a voxel-to-world affine x = M (i, j, k) + t:
 *   .npy, raw  the array as numpy reads it; the affine from spacing
 *              (diagonal), else the identity;
 *   NIfTI      the array as nibabel's get_fdata() returns it, (x, y, z),
 *              with scl_slope and scl_inter applied, and the affine nibabel
 *              takes: the sform if its code is set, else the qform, else
 *              the pixdim diagonal centred on the array with x flipped;
 *              the world is NIfTI's RAS+ (x to the right, y anterior, z
 *              superior), in the file's units (mm);
 *   TIFF       the array as tifffile reads a stack, (page, row, column);
 *              the affine from spacing, else the identity.
 * Reading streams: the values go straight into the caller's array.
 */
#ifndef SPLINECAST_SAMPLES_H
#define SPLINECAST_SAMPLES_H

#include "splinecast.h"
#include "splinecast_fit.h"

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum sc_samples_format {
    SC_SAMPLES_AUTO = 0, /* by content, then by name */
    SC_SAMPLES_NPY,
    SC_SAMPLES_RAW,      /* needs shape and dtype */
    SC_SAMPLES_NIFTI,
    SC_SAMPLES_TIFF
} sc_samples_format;

typedef struct sc_samples_opts {
    sc_samples_format format;
    /* raw files */
    int64_t shape[3];   /* the array's shape */
    const char *dtype;  /* int8..int64, uint8..uint64, float16..float64 */
    int big_endian;     /* default little */
    int fortran;        /* first index fastest (default C order) */
    /* every format */
    int has_spacing;    /* a diagonal affine from spacing, replacing the file's */
    double spacing[3];
    int frame;          /* 4-D NIfTI: which volume (0-based) */
    int has_nan_as;     /* NaN and infinite samples become nan_as, else refused */
    double nan_as;
    /* TIFF slices: several single-page files, in this order, one a page;
     * path is then only used in messages */
    const char *const *slices;
    size_t nslices;
} sc_samples_opts;

SC_API void sc_samples_opts_init(sc_samples_opts *opts);

typedef struct sc_samples_info {
    int64_t dims[3];
    double affine[12];         /* voxel index -> world, row-major [M | t] */
    const char *format;        /* "npy", "raw", "nifti-1", "nifti-2", "tiff" */
    const char *dtype;         /* as stored: "int16", "float32", ... */
    const char *affine_source; /* "sform", "qform", "pixdim", "spacing", "identity" */
    double scale, offset;      /* value = scale * stored + offset */
    int64_t frames;            /* volumes in the file (4-D NIfTI), else 1 */
} sc_samples_info;

typedef struct sc_samples sc_samples;

/* Open path (format by content unless opts say) and read its header:
 * errors name the file and what is wrong (SC_FORMAT, SC_IO,
 * SC_UNSUPPORTED for a format this build lacks). */
SC_API sc_status sc_samples_open(sc_context *ctx, const char *path, const sc_samples_opts *opts,
                                 sc_samples **out);
SC_API void sc_samples_get_info(const sc_samples *s, sc_samples_info *info);
/* Read every value (as a double) into dst[i st[0] + j st[1] + k st[2]].
 * Non-finite values are refused naming the first (SC_FORMAT) unless
 * has_nan_as. */
SC_API sc_status sc_samples_read(sc_samples *s, double *dst, const ptrdiff_t st[3]);
SC_API void sc_samples_close(sc_samples *s);
/* Whether this build reads the format. */
SC_API int sc_samples_have(sc_samples_format format);

/* Fit s into a new .npy of coefficients at path (float64, the layout's
 * mesh), written through a memory map of its temporary and renamed into
 * place: memory is the mesh plus a read buffer.  *layout gets the layout. */
SC_API sc_status sc_samples_fit_npy(sc_samples *s, const sc_fit_opts *opts, const char *path,
                                    sc_fit_layout *layout);

#ifdef __cplusplus
}
#endif
#endif
