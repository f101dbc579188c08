/* sculpt.h -- running an edit script on a session (sculpt and demo). */
#ifndef SCULPT_H
#define SCULPT_H

#include "cli_args.h"
#include "edit_script.h"
#include "splinecast_color.h"

/* What a script runs on: a session, or a scene session. */
typedef struct sculpt_target {
    void *session;
    sc_status (*apply)(void *session, const script_op *op); /* an edit or brush */
    int (*view_count)(void *session);
    sc_status (*image)(void *session, int view, sc_image *img);
    /* colour on (sc_session_set_color), and view's coloured image */
    sc_status (*set_color)(void *session, const sc_color_opts *opts);
    sc_status (*color)(void *session, int view, double *rgba, double *err);
} sculpt_target;

/* The target of a session. */
sculpt_target sculpt_session_target(sc_session *s);

/* Apply every operation of sc in order; frames go to FRAMES/NAME.exr
 * (and .png) for view 0, FRAMES/NAME_SUFFIX.exr for view k (suffix[k]).
 * lat_us gets one latency per edit or brush (*nlat of them; room for
 * sc->n).  v gives the display settings; an auto sigma is fixed from the
 * first image so that frames compare.  color (NULL: none): the session
 * keeps a coloured image with these options (their sigma v's, once
 * fixed), and frames are its R G B A and error (PNG: R G B); the edits'
 * latencies include the colour's update. */
int sculpt_run(sc_context *ctx, const char *cmd, const sculpt_target *t, const script *sc,
               const char *frames, int png, cli_view *v, const char *const *suffix,
               const sc_color_opts *color, double *lat_us, size_t *nlat);

/* The q-quantile (0..1) of v[0..n) (sorts v). */
double sculpt_percentile(double *v, size_t n, double q);

#endif
