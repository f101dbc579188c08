/* sculpt_outputs.c -- see sculpt_outputs.h. */
#define _DEFAULT_SOURCE 1 /* mkdtemp, d_name under -std=c99 */
#include "sculpt_outputs.h"

#include "cli_args.h"
#include "cli_paths.h"
#include "sc_file.h"

#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* Can a file be created at path?  (A temporary beside it, removed.) */
static int creatable(const char *cmd, const char *path)
{
    struct stat st;
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) {
        fprintf(stderr, "splinecast %s: %s is a directory, not a file to write\n", cmd, path);
        return 0;
    }
    sc_outfile f;
    int err = sc__outfile_create(path, &f);
    if (err) {
        fprintf(stderr, "splinecast %s: cannot write %s: %s\n", cmd, path, strerror(err));
        return 0;
    }
    sc__outfile_abort(&f);
    return 1;
}

int sculpt_outputs_begin(sculpt_outputs *o, const char *cmd, const script *sc,
                         const char *frames, const char *out_coeffs, int views,
                         const char *const *suffix, int png, const char *const *in, size_t nin)
{
    memset(o, 0, sizeof *o);
    o->out_coeffs = out_coeffs;
    if (out_coeffs && !cli_outputs_ok(cmd, in, nin, &out_coeffs, 1))
        return CLI_USAGE;
    if (!sc->frames)
        return !out_coeffs || creatable(cmd, out_coeffs) ? CLI_OK : CLI_FAIL;
    o->frames = frames;
    /* every frame file: not an input, not --out-coeffs */
    for (size_t k = 0; k < sc->n; k++) {
        if (sc->ops[k].kind != SCRIPT_FRAME)
            continue;
        for (int view = 0; view < views; view++)
            for (int kind = 0; kind < 1 + !!png; kind++) {
                char path[4400];
                snprintf(path, sizeof path, "%s/%s%s%s.%s", frames, sc->ops[k].name,
                         view ? "_" : "", view ? suffix[view] : "", kind ? "png" : "exr");
                const char *out[2] = {out_coeffs, path};
                if (!cli_outputs_ok(cmd, in, nin, out, 2))
                    return CLI_USAGE;
            }
    }
    struct stat st;
    if (stat(frames, &st) == 0) {
        if (!S_ISDIR(st.st_mode)) {
            fprintf(stderr, "splinecast %s: --frames %s is not a directory\n", cmd, frames);
            return CLI_USAGE;
        }
    } else if (mkdir(frames, 0777) == 0) {
        o->made_frames = 1;
    } else {
        fprintf(stderr, "splinecast %s: cannot create the frames directory %s: %s\n", cmd,
                frames, strerror(errno));
        return CLI_FAIL;
    }
    snprintf(o->stage, sizeof o->stage, "%s/.sculpt-XXXXXX", frames);
    if (strlen(frames) + 16 >= sizeof o->stage || !mkdtemp(o->stage)) {
        fprintf(stderr, "splinecast %s: cannot write into %s: %s\n", cmd, frames,
                strerror(errno));
        o->stage[0] = '\0';
        sculpt_outputs_abort(o);
        return CLI_FAIL;
    }
    /* after FRAMES exists: --out-coeffs may live in it */
    if (out_coeffs && !creatable(cmd, out_coeffs)) {
        sculpt_outputs_abort(o);
        return CLI_FAIL;
    }
    return CLI_OK;
}

const char *sculpt_outputs_frame_dir(const sculpt_outputs *o)
{
    return o->stage[0] ? o->stage : ".";
}

static int by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Each file of the staging directory, in name order: moved into FRAMES
 * (move = 1) or removed.  0 after printing why on a failed move. */
static int drain(sculpt_outputs *o, const char *cmd, int move)
{
    DIR *d = opendir(o->stage);
    if (!d)
        return !move;
    char **names = NULL;
    size_t n = 0, cap = 0;
    int ok = 1;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
            continue;
        char *c = malloc(strlen(e->d_name) + 1);
        if (n == cap) {
            char **g = realloc(names, (cap = cap ? 2 * cap : 64) * sizeof *g);
            if (!g) {
                free(c);
                c = NULL;
            } else {
                names = g;
            }
        }
        if (!c) {
            ok = 0;
            break;
        }
        strcpy(c, e->d_name);
        names[n++] = c;
    }
    closedir(d);
    if (!ok && move)
        fprintf(stderr, "splinecast %s: out of memory\n", cmd);
    if (n > 1)
        qsort(names, n, sizeof *names, by_name);
    for (size_t k = 0; k < n; k++) {
        char from[4400], to[4400];
        snprintf(from, sizeof from, "%s/%s", o->stage, names[k]);
        snprintf(to, sizeof to, "%s/%s", o->frames, names[k]);
        if (!move || !ok) {
            unlink(from);
        } else if (rename(from, to) != 0) {
            fprintf(stderr, "splinecast %s: cannot move %s into place: %s\n", cmd, to,
                    strerror(errno));
            unlink(from);
            ok = 0;
        } else {
            printf("wrote %s\n", to);
        }
        free(names[k]);
    }
    free(names);
    return ok;
}

int sculpt_outputs_commit(sculpt_outputs *o, const char *cmd)
{
    if (!o->stage[0])
        return 1;
    int ok = drain(o, cmd, 1);
    rmdir(o->stage);
    o->stage[0] = '\0';
    return ok;
}

void sculpt_outputs_abort(sculpt_outputs *o)
{
    if (o->stage[0]) {
        drain(o, NULL, 0);
        rmdir(o->stage);
        o->stage[0] = '\0';
    }
    if (o->made_frames)
        rmdir(o->frames); /* only if still empty */
    o->made_frames = 0;
}
