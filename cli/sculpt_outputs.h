/* sculpt_outputs.h -- what a sculpt run writes (frames, --out-coeffs) is
 * held back until its script has run in full: frames go into a staging
 * directory inside FRAMES and are moved into place only on success, so a
 * script that fails on any line (an overflow, a read error, a signal)
 * writes nothing.  Output targets are checked before the first edit. */
#ifndef SCULPT_OUTPUTS_H
#define SCULPT_OUTPUTS_H

#include "edit_script.h"

#include <stddef.h>

typedef struct sculpt_outputs {
    const char *frames;  /* FRAMES, or NULL when the script has no frame */
    char stage[4096];    /* FRAMES/.sculpt-XXXXXX while staging, else "" */
    int made_frames;     /* FRAMES did not exist: removed again on failure */
    const char *out_coeffs;
} sculpt_outputs;

/* Check every target before any edit: FRAMES is a directory (or can be
 * made), each frame file and --out-coeffs is no input (in[], nin) and can
 * be created; then make the staging directory.  suffix[view] names the
 * extra views' frames (NAME_SUFFIX) and png says whether .png files go
 * along.  CLI_OK, or after printing why CLI_USAGE (a target that is an
 * input, FRAMES not a directory) or CLI_FAIL (cannot be created). */
int sculpt_outputs_begin(sculpt_outputs *o, const char *cmd, const script *sc,
                         const char *frames, const char *out_coeffs, int views,
                         const char *const *suffix, int png, const char *const *in, size_t nin);
/* Where frames are written meanwhile (the staging directory). */
const char *sculpt_outputs_frame_dir(const sculpt_outputs *o);
/* The script succeeded: move the frames into FRAMES (printing each) and
 * remove the staging directory.  0 after printing why. */
int sculpt_outputs_commit(sculpt_outputs *o, const char *cmd);
/* The script failed: remove every staged frame, the staging directory and
 * FRAMES if this run made it. */
void sculpt_outputs_abort(sculpt_outputs *o);

#endif
