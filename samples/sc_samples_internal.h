/* sc_samples_internal.h -- one sampled volume: its header, and how its
 * format reads the values.  Shared by the files of this layer only. */
#ifndef SC_SAMPLES_INTERNAL_H
#define SC_SAMPLES_INTERNAL_H

#include "splinecast_samples.h"

#include "sc_dtype.h"

struct sc_samples {
    sc_context *ctx;
    char name[512];          /* the path, for messages */
    sc_samples_opts opts;
    sc_samples_info info;
    sc__dtype type;
    /* the format's reader: every value, scaled, into dst */
    sc_status (*read)(sc_samples *s, double *dst, const ptrdiff_t st[3]);
    void (*close)(sc_samples *s);
    void *impl;
};

/* The openers of each format (s has ctx, name, opts; they fill the rest). */
sc_status sc__samples_open_npy(sc_samples *s);
sc_status sc__samples_open_raw(sc_samples *s);
sc_status sc__samples_open_nifti(sc_samples *s);
sc_status sc__samples_open_tiff(sc_samples *s);

/* The affine of a diagonal spacing (or the identity for NULL). */
void sc__samples_diagonal(const double *spacing, double affine[12]);

#endif
