/* render_color.h -- `splinecast render --colormap`: the emission-absorption
 * render (docs/math.md, Colour) and its EXR (R G B A, error) and PNG. */
#ifndef RENDER_COLOR_H
#define RENDER_COLOR_H

#include "cli_args.h"

typedef struct cli_color {
    const char *colormap;   /* a built-in name or a CSV file of q,r,g,b lines */
    const char *color_volume; /* or a .npy of RGB coefficients, shape mesh + (3,) */
    double range[2];        /* where a built-in map spreads (unset: lo >= hi) */
    double background[3];
    double tol;
    const char *flag;       /* the last colour flag given, for messages */
} cli_color;

void cli_color_init(cli_color *c);
/* If argv[*i] is a colour flag, consume it and its value: 1; 0 if it is
 * not one; -1 (after printing why) for a bad value. */
int cli_color_flag(cli_color *c, int argc, char **argv, int *i);
/* Help for the colour flags. */
extern const char CLI_COLOR_HELP[];
/* Render v's volume in colour and write v->out / v->png. */
int cli_render_color(cli_view *v, const cli_color *c);

#endif
