/* edit_script.h -- the edit scripts of `splinecast sculpt`.
 *
 * One operation a line; '#' starts a comment; blank lines are ignored:
 *   set i j k VALUE                       coefficient (i, j, k) = VALUE
 *   add i j k DELTA                       coefficient (i, j, k) += DELTA
 *   brush add|sub|smooth|set X Y Z RADIUS AMOUNT
 *                                         a spherical brush in world space
 *   frame NAME                            write the current image as NAME.exr
 *   patch P                               set and add lines after it name
 *                                         coefficients of patch P (scenes;
 *                                         patch 0 until the first such line)
 * The whole script is parsed and checked before anything is applied; an
 * error names the line and the column. */
#ifndef EDIT_SCRIPT_H
#define EDIT_SCRIPT_H

#include "splinecast_session.h"

#include <stddef.h>
#include <stdio.h>

typedef enum { SCRIPT_EDIT, SCRIPT_BRUSH, SCRIPT_FRAME } script_kind;

typedef struct script_op {
    script_kind kind;
    int line;
    sc_edit edit;
    int patch;       /* of a set or add */
    sc_brush brush;
    char name[128];
} script_op;

typedef struct script {
    script_op *ops;
    size_t n;
    size_t frames;
} script;

/* What indices are checked against, per patch (one for a single volume):
 * the mesh dims and [lo, hi), the mesh or the store's editable region. */
typedef struct script_mesh {
    int32_t dims[3], lo[3], hi[3];
} script_mesh;

/* Parse path.  On error returns 0 and writes "PATH:LINE:COL: why" into
 * err. */
int script_load(const char *path, const script_mesh *meshes, int nmeshes, script *out, char *err,
                size_t errlen);
/* The same from an open stream (path names it in messages). */
int script_read(FILE *f, const char *path, const script_mesh *meshes, int nmeshes, script *out,
                char *err, size_t errlen);
void script_free(script *s);

#endif
