/* cli_args.h -- shared flag parsing for the splinecast subcommands. */
#ifndef CLI_ARGS_H
#define CLI_ARGS_H

#include "splinecast.h"

#include <stdio.h>

/* Exit statuses: 0 success, 1 failure while working, 2 bad usage or bad
 * input file. */
enum { CLI_OK = 0, CLI_FAIL = 1, CLI_USAGE = 2 };

/* Groups of view flags (cli_args.c declares each flag once, with its
 * group); a command accepts some of them. */
enum {
    CLI_GROUP_VOLUME = 1,     /* --coeffs, --volume, --order, --domain, --placement */
    CLI_GROUP_CAMERA = 2,     /* --axis ... --size, --frame, --zoom */
    CLI_GROUP_SURFACE = 4,    /* --iso ... --color */
    CLI_GROUP_PROJECTION = 8, /* --mip, --minip */
    CLI_GROUP_DISPLAY = 16,   /* --blend, --sigma, --window */
    CLI_GROUP_FILES = 32,     /* --out, --png */
    CLI_GROUP_THREADS = 64,   /* --threads */
    CLI_GROUPS_ALL = 127
};

/* Volume and camera flags common to render, preprocess and sculpt. */
typedef struct cli_view {
    const char *cmd; /* the command, for messages */
    unsigned accept; /* CLI_GROUP_* the command takes */
    const char *coeffs;
    const char *volume;         /* --volume F.json: coeffs, orders, domain, placement */
    char volume_coeffs[4096];   /* the coefficients file it names */
    int order[3];
    sc_domain domain;
    double placement[12];
    sc_camera_desc cam;
    int have_dir, have_axis, have_eye;
    int order_given, domain_given, placement_given;
    int threads;
    int shading;
    sc_surface surface;         /* --iso/--iso-below, --caps, --light, --specular, ... */
    int iso_auto;               /* --iso auto: Otsu's threshold, resolved on load */
    int specular_given;
    sc_extremum extremum;       /* --mip / --minip */
    int frame_content;          /* --frame content[=LEVEL] */
    int frame_level_given;
    double frame_level;
    double window[2];           /* --window LO,HI (unset: lo >= hi) */
    double color[3];            /* --color r,g,b */
    double sigma; /* display sigma; <= 0 means auto */
    double blend;
    const char *out, *png;
    const char *geometry_flag; /* last volume-shape or camera flag given */
} cli_view;

/* Defaults, for command cmd, which accepts the groups `accept`. */
void cli_view_init(cli_view *v, const char *cmd, unsigned accept);
/* If argv[*i] is a view flag, consume it (and its value) and return 1;
 * return 0 if it is not one, -1 (after printing why) if its value is bad
 * or the command does not accept it. */
int cli_view_flag(cli_view *v, int argc, char **argv, int *i);
/* Check the combination of flags; print why and return 0 if wrong. */
int cli_view_finish(cli_view *v, const char *cmd);
/* Help for the view flags of the groups in accept. */
void cli_view_help(FILE *out, unsigned accept);

/* What needs the volume: --iso auto (Otsu's threshold of the
 * coefficients, printed) and --frame content (the camera frames the
 * content box).  0 after printing why on failure. */
int cli_view_resolve(sc_context *ctx, const char *cmd, cli_view *v, const sc_volume *vol);
/* --iso auto alone, over n coefficients. */
int cli_resolve_iso(sc_context *ctx, const char *cmd, cli_view *v, const double *coeffs,
                    size_t n);
/* A percentile summary (min, p1, p5, p25, median, p75, p95, p99, max)
 * and Otsu's threshold of n values on stdout, so that a level can be
 * chosen; of a .npy file's values.  0 with ctx's error on failure. */
int cli_print_values(sc_context *ctx, const char *label, const double *v, size_t n);
int cli_print_values_file(sc_context *ctx, const char *label, const char *npy);
/* The render options the flags ask for. */
void cli_render_opts(const cli_view *v, sc_render_opts *ro);
/* With shading, say on stderr when no ray of img reached the level
 * (and where the coefficients lie, which bound q). */
void cli_report_reach(const char *cmd, const cli_view *v, const sc_image *img,
                      const double *coeffs, size_t n);

/* Parse "a,b,c" (exactly n numbers) / "WxH"; 1 on success. */
int cli_parse_list(const char *s, double *out, int n);
int cli_parse_size(const char *s, int32_t *w, int32_t *h);

/* Print the context's pending error as "splinecast CMD: message". */
void cli_report(sc_context *ctx, const char *cmd);

/* Monotonic seconds. */
double cli_now(void);

/* Terminal progress bar on stderr (quiet when stderr is not a terminal):
 * pass as sc_render_opts.progress with a cli_progress as user data. */
typedef struct cli_progress {
    const char *label;
    double start;
    int tty;
    int last;
} cli_progress;
void cli_progress_init(cli_progress *p, const char *label);
int cli_progress_cb(void *user, double fraction);
void cli_progress_done(cli_progress *p);

/* Load the coefficients named by v->coeffs and create the volume, which
 * borrows them: sc_free(ctx, *data) after destroying the volume. */
sc_status cli_load_volume(sc_context *ctx, const cli_view *v, sc_volume **vol, double **data);
/* The same mesh, placement and orders with zero coefficients, from the
 * .npy's header alone (its values are not read): for work on geometry
 * only.  Release *zeros with free() after the volume. */
sc_status cli_load_geometry(sc_context *ctx, const cli_view *v, sc_volume **vol, double **zeros);
/* Write img to out (EXR) and/or png (either may be NULL) with v's display
 * settings; prints what it wrote. */
int cli_write_image(sc_context *ctx, const char *cmd, const cli_view *v, sc_image *img,
                    const char *out, const char *png);
/* The same without the "wrote" lines (files that are moved into place
 * later, and reported then). */
int cli_write_image_quiet(sc_context *ctx, const char *cmd, const cli_view *v, sc_image *img,
                          const char *out, const char *png);
/* Open the store at path under a page cache of mem bytes and read the
 * coefficients file, which must have the store's mesh shape.  On failure
 * *store and *data may still be set: the caller closes and frees them. */
struct sc_store;
sc_status cli_open_store(sc_context *ctx, const char *path, size_t mem, const char *coeffs,
                         struct sc_store **store, double **data);
/* The arguments of a command taking one STORE (info, views): -1 with
 * *path set to go on, else the exit status (help printed, or bad usage). */
int cli_store_argument(int argc, char **argv, const char *cmd, const char *help,
                       const char **path);
/* The display sigma: --sigma, or auto, 1 / (3 mean tau) over the pixels
 * of img whose ray meets D. */
double cli_display_sigma(const cli_view *v, sc_image *img);
/* Parse a byte count: 1048576, 64K, 64M, 2G. */
int cli_parse_bytes(const char *s, size_t *out);
/* Render, write --out/--png; prints what it wrote. */
int cli_render_and_write(sc_context *ctx, const char *cmd, const cli_view *v,
                         const sc_volume *vol, const char *label, const char *out,
                         const char *png, double *seconds);

#endif
