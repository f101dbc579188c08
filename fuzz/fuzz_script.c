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
    const int32_t dims[3] = {20, 20, 20}, lo[3] = {2, 0, 0}, hi[3] = {18, 20, 20};
    script sc;
    char err[512];
    if (script_read(f, "fuzz.txt", dims, lo, hi, &sc, err, sizeof err)) {
        for (size_t o = 0; o < sc.n; o++) {
            const script_op *op = &sc.ops[o];
            if (op->kind == SCRIPT_EDIT &&
                (op->edit.i < lo[0] || op->edit.i >= hi[0] || op->edit.j < 0 || op->edit.j >= 20 ||
                 op->edit.k < 0 || op->edit.k >= 20 || !isfinite(op->edit.value)))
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
