/* sc_samples_nifti.c -- NIfTI-1 and NIfTI-2 (.nii, .nii.gz, .hdr/.img)
 * through libnifti2: its header reader (both versions, byte order, the
 * qform quaternion), then the voxels streamed with its znzlib (gzip
 * included) straight into the caller's array, one volume of a 4-D file.
 * Geometry and scaling follow nibabel (splinecast_samples.h). */
#include "sc_samples_internal.h"

#include <nifti2_io.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef MSB_FIRST
#define MSB_FIRST 2 /* nim->byteorder of big-endian files (nifti2_io.h keeps
                       its definition to the library's own source) */
#endif

typedef struct sc__nifti {
    nifti_image *nim;
    int64_t frame_offset; /* bytes from the data start to the chosen volume */
} sc__nifti;

static size_t sc__znz_read(void *user, void *buf, size_t n)
{
    return znzread(buf, 1, n, (znzFile)user);
}

static sc_status sc__nifti_read(sc_samples *s, double *dst, const ptrdiff_t st[3])
{
    sc__nifti *nf = s->impl;
    nifti_image *nim = nf->nim;
    znzFile fp = znzopen(nim->iname, "rb", nifti_is_gzfile(nim->iname));
    if (znz_isnull(fp))
        return sc_context_fail(s->ctx, SC_IO, "%s: cannot open its data file %s", s->name,
                               nim->iname);
    enum { BUF = 1 << 20 };
    unsigned char *buf = malloc(BUF);
    sc_status r = SC_OK;
    if (!buf) {
        r = sc_context_fail(s->ctx, SC_OUT_OF_MEMORY, "%s: out of memory", s->name);
    } else if (znzseek(fp, (znz_off_t)(nim->iname_offset + nf->frame_offset), SEEK_SET) < 0 ||
               sc__read_array(sc__znz_read, fp, &s->type, s->info.dims, 1, dst, st, buf, BUF)) {
        r = sc_context_fail(s->ctx, SC_FORMAT, "%s: the voxel data is truncated or corrupt",
                            s->name);
    }
    free(buf);
    znzclose(fp);
    return r;
}

static void sc__nifti_close(sc_samples *s)
{
    sc__nifti *nf = s->impl;
    if (nf) {
        nifti_image_free(nf->nim);
        free(nf);
    }
}

/* The element type of a NIfTI datatype code, or 0 (complex, RGB, bits). */
static int sc__nifti_dtype(int code, sc__dtype *t)
{
    static const struct {
        int code;
        char kind;
        int size;
    } map[] = {{DT_INT8, 'i', 1},    {DT_UINT8, 'u', 1},   {DT_INT16, 'i', 2},
               {DT_UINT16, 'u', 2},  {DT_INT32, 'i', 4},   {DT_UINT32, 'u', 4},
               {DT_INT64, 'i', 8},   {DT_UINT64, 'u', 8},  {DT_FLOAT32, 'f', 4},
               {DT_FLOAT64, 'f', 8}};
    for (size_t k = 0; k < sizeof map / sizeof map[0]; k++)
        if (map[k].code == code) {
            t->kind = map[k].kind;
            t->size = map[k].size;
            return 1;
        }
    return 0;
}

sc_status sc__samples_open_nifti(sc_samples *s)
{
    nifti_set_debug_level(0); /* its messages go to stderr: ours say it */
    nifti_image *nim = nifti_image_read(s->name, 0);
    if (!nim)
        return sc_context_fail(s->ctx, SC_FORMAT,
                               "%s: not a readable NIfTI-1 or NIfTI-2 file (bad header, or a "
                               "corrupt or truncated .gz)",
                               s->name);
    sc__nifti *nf = calloc(1, sizeof *nf);
    if (!nf) {
        nifti_image_free(nim);
        return sc_context_fail(s->ctx, SC_OUT_OF_MEMORY, "%s: out of memory", s->name);
    }
    nf->nim = nim;
    s->impl = nf;
    s->close = sc__nifti_close;
    s->read = sc__nifti_read;
    /* the version from sizeof_hdr (348 or 540, either byte order) */
    s->info.format = "nifti-1";
    znzFile hp = znzopen(s->name, "rb", nifti_is_gzfile(s->name));
    unsigned char h4[4];
    if (!znz_isnull(hp)) {
        if (znzread(h4, 1, 4, hp) == 4) {
            unsigned le = h4[0] | h4[1] << 8 | (unsigned)h4[2] << 16 | (unsigned)h4[3] << 24;
            unsigned be = h4[3] | h4[2] << 8 | (unsigned)h4[1] << 16 | (unsigned)h4[0] << 24;
            if (le == 540 || be == 540)
                s->info.format = "nifti-2";
        }
        znzclose(hp);
    }
    if (!sc__nifti_dtype(nim->datatype, &s->type))
        return sc_context_fail(s->ctx, SC_FORMAT,
                               "%s: voxel type %s is not a real number type (complex, RGB and "
                               "bit data cannot be fitted)",
                               s->name, nifti_datatype_string(nim->datatype));
    s->type.big = nim->byteorder == MSB_FIRST && s->type.size > 1;
    s->info.dtype = sc__dtype_name(&s->type);
    if (nim->ndim < 3 || nim->nz < 2)
        return sc_context_fail(s->ctx, SC_FORMAT,
                               "%s: %lld-D data (%lld x %lld x %lld): a volume needs 3 dimensions",
                               s->name, (long long)nim->ndim, (long long)nim->nx,
                               (long long)nim->ny, (long long)nim->nz);
    for (int d = 5; d <= 7; d++)
        if (nim->dim[0] >= d && nim->dim[d] > 1)
            return sc_context_fail(s->ctx, SC_FORMAT,
                                   "%s: %lld-D data: only 3-D and 4-D files are read", s->name,
                                   (long long)nim->dim[0]);
    s->info.frames = nim->dim[0] >= 4 && nim->nt > 1 ? nim->nt : 1;
    if (s->opts.frame < 0 || s->opts.frame >= s->info.frames)
        return sc_context_fail(s->ctx, SC_INVALID_ARGUMENT,
                               "%s: frame %d: the file has %lld volume%s (0..%lld)", s->name,
                               s->opts.frame, (long long)s->info.frames,
                               s->info.frames > 1 ? "s" : "", (long long)s->info.frames - 1);
    s->info.dims[0] = nim->nx;
    s->info.dims[1] = nim->ny;
    s->info.dims[2] = nim->nz;
    nf->frame_offset = (int64_t)s->opts.frame * nim->nx * nim->ny * nim->nz * nim->nbyper;
    /* scaling, as nibabel: a slope of 0 or not finite means none */
    if (nim->scl_slope != 0 && isfinite(nim->scl_slope)) {
        s->info.scale = nim->scl_slope;
        s->info.offset = isfinite(nim->scl_inter) ? nim->scl_inter : 0;
    }
    /* geometry, as nibabel's get_best_affine */
    const nifti_dmat44 *m = NULL;
    if (nim->sform_code > 0) {
        m = &nim->sto_xyz;
        s->info.affine_source = "sform";
    } else if (nim->qform_code > 0) {
        m = &nim->qto_xyz;
        s->info.affine_source = "qform";
    }
    if (m) {
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 4; c++)
                s->info.affine[4 * r + c] = m->m[r][c];
    } else {
        /* no codes: pixdim on the diagonal, x flipped, centred on the array */
        double z[3] = {-fabs(nim->dx), fabs(nim->dy), fabs(nim->dz)};
        int64_t n[3] = {nim->nx, nim->ny, nim->nz};
        memset(s->info.affine, 0, sizeof s->info.affine);
        for (int r = 0; r < 3; r++) {
            double zz = z[r] != 0 ? z[r] : (r ? 1 : -1);
            s->info.affine[4 * r + r] = zz;
            s->info.affine[4 * r + 3] = -zz * (double)(n[r] - 1) / 2;
        }
        s->info.affine_source = "pixdim";
    }
    return SC_OK;
}
