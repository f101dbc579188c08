/* cli_paths.h -- an output never replaces an input: every command checks
 * its output paths against its input files (and against each other)
 * before it does any work. */
#ifndef CLI_PATHS_H
#define CLI_PATHS_H

#include <stddef.h>

/* A file is named by its device and inode, not by its spelling: for an
 * output that does not exist yet, by its directory's and its own name.
 * in[] and out[] may hold NULL entries (absent flags), which are
 * skipped.  1 if no output is an input or another output; else prints
 * "splinecast CMD: OUT is the same file as the input IN" and returns 0. */
int cli_outputs_ok(const char *cmd, const char *const *in, size_t nin, const char *const *out,
                   size_t nout);

#endif
