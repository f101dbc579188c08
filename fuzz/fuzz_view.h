/* fuzz_view.h -- a camera chosen by a fuzzer's input: perspective one
 * time in persp_mod (an eye within +-eye_range of the origin, in units of
 * the placement's scale, plus its offset with `offset`), else orthographic
 * in any direction, one time in four exactly along an axis. */
#ifndef FUZZ_VIEW_H
#define FUZZ_VIEW_H

#include "fuzz_bytes.h"
#include "splinecast.h"

#include <string.h>

static inline void take_view(bytes *b, sc_camera_desc *cd, const double placement[12],
                             unsigned persp_mod, double eye_range, int offset)
{
    if (take(b, persp_mod) == 0) {
        cd->projection = SC_PERSPECTIVE;
        for (int a = 0; a < 3; a++)
            cd->eye[a] = takef(b, -eye_range, eye_range) * placement[0] +
                         (offset ? placement[3] : 0.0);
        cd->fovy_deg = takef(b, 5, 120);
    } else {
        for (int a = 0; a < 3; a++)
            cd->dir[a] = takef(b, -1, 1);
        if (take(b, 4) == 0) { /* along an axis, exactly */
            memset(cd->dir, 0, sizeof cd->dir);
            cd->dir[take(b, 3)] = take(b, 2) ? 1 : -1;
        }
    }
}

#endif
