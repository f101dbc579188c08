/* fuzz_script.c -- the sculpt edit-script parser on arbitrary text: it
 * accepts (and every operation it returns is in range and finite) or
 * refuses with "NAME:LINE:COL: why". */
#include "edit_script.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    FILE *f = fmemopen((void *)data, size, "r");
    if (!f)
        return 0;
    /* two patches: 20^3 with an editable region, and 5x6x7 */
    const script_mesh meshes[2] = {{{20, 20, 20}, {2, 0, 0}, {18, 20, 20}},
                                   {{5, 6, 7}, {0, 0, 0}, {5, 6, 7}}};
    script sc;
    char err[512];
    if (script_read(f, "fuzz.txt", meshes, 2, &sc, err, sizeof err)) {
        for (size_t o = 0; o < sc.n; o++) {
            const script_op *op = &sc.ops[o];
            if (op->kind == SCRIPT_EDIT && (op->patch < 0 || op->patch > 1))
                abort();
            const script_mesh *m = &meshes[op->kind == SCRIPT_EDIT ? op->patch : 0];
            if (op->kind == SCRIPT_EDIT &&
                (op->edit.i < m->lo[0] || op->edit.i >= m->hi[0] || op->edit.j < m->lo[1] ||
                 op->edit.j >= m->hi[1] || op->edit.k < m->lo[2] || op->edit.k >= m->hi[2] ||
                 !isfinite(op->edit.value)))
                abort();
            if (op->kind == SCRIPT_BRUSH && !(op->brush.radius > 0 && isfinite(op->brush.amount)))
                abort();
            if (op->kind == SCRIPT_FRAME && (!op->name[0] || strchr(op->name, '/')))
                abort();
        }
        script_free(&sc);
    } else if (strncmp(err, "fuzz.txt:", 9) != 0) {
        abort();
    }
    fclose(f);
    return 0;
}
