/* render_color.h -- `splinecast render --colormap`: the emission-absorption
 * render (docs/math.md, Colour) and its EXR (R G B A, error) and PNG. */
#ifndef RENDER_COLOR_H
#define RENDER_COLOR_H

#include "cli_args.h"
#include "splinecast_color.h"

typedef struct cli_color {
    const char *colormap;   /* a built-in name or a CSV file of q,r,g,b lines */
    const char *color_volume; /* or a .npy of RGB coefficients, shape mesh + (3,) */
    double range[2];        /* where a built-in map spreads (unset: lo >= hi) */
    double background[3];
    double tol;
    int patch_colors;       /* --patch-colors: a scene's patches' own colour volumes */
    const char *flag;       /* the last colour flag given, for messages */
    const char *cmd;        /* the command, for messages ("render") */
} cli_color;

/* Defaults, for command cmd ("render", "sculpt"). */
void cli_color_init(cli_color *c, const char *cmd);
/* If argv[*i] is a colour flag, consume it and its value: 1; 0 if it is
 * not one; -1 (after printing why) for a bad value. */
int cli_color_flag(cli_color *c, int argc, char **argv, int *i);
/* Help for the colour flags. */
extern const char CLI_COLOR_HELP[];
/* A transfer function from c's --colormap: a built-in map over c's
 * --color-range, else over values[0..n)'s min..max; or a CSV file.  tf
 * may point into t: release with cli_transfer_free.  0 after printing
 * why. */
typedef struct cli_transfer {
    sc_transfer tf;
    double qb[64], rb[192]; /* a built-in map's points */
    double *q, *rgb;        /* a CSV file's (malloc'd) */
} cli_transfer;
int cli_transfer_make(const cli_color *c, const double *values, size_t n, cli_transfer *t);
void cli_transfer_free(cli_transfer *t);
/* A transparent render of job (a volume's or a scene's) into img. */
typedef sc_status (*cli_tau_render)(const void *job, const sc_render_opts *ro, sc_image *img);
/* The colour image's buffers for w x h pixels (malloc'd: *rgba 4 a pixel,
 * *err one) and the options of c with v's threads and sigma; sigma auto
 * (v's unset) as the gray display's, from tau(job)'s render.  0 after
 * printing why, *rc the CLI status. */
int cli_color_setup(sc_context *ctx, const cli_view *v, const cli_color *c, int32_t w,
                    int32_t h, cli_tau_render tau, const void *job, double **rgba,
                    double **err, sc_color_opts *co, int *rc);
/* The colour image (rgba 4 a pixel, err one) into v->out (EXR: R G B A
 * error) and v->png; the largest estimate reported.  A CLI status. */
int cli_color_write(sc_context *ctx, const cli_view *v, int32_t w, int32_t h,
                    const double *rgba, const double *err, double tol);
/* The same into exr and png (either may be NULL), printing "wrote" lines
 * if print; *worst (may be NULL) gets the largest estimate.  A CLI
 * status, after printing why (as cmd). */
int cli_color_write_files(sc_context *ctx, const char *cmd, int32_t w, int32_t h,
                          const double *rgba, const double *err, const char *exr,
                          const char *png, int print, double *worst);
/* The colour volume at path: three volumes on the mesh of desc (its dims,
 * orders, domain and placement), borrowing the channel planes *data
 * (release with sc_free after them).  0 (after printing why, as cmd) on
 * failure. */
int cli_color_volume(sc_context *ctx, const char *cmd, const char *path,
                     const sc_volume_desc *desc, const sc_volume *chan[3], double **data);
/* Render v's volume in colour and write v->out / v->png. */
int cli_render_color(cli_view *v, const cli_color *c);

#endif
