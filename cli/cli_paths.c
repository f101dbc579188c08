/* cli_paths.c -- see cli_paths.h. */
#include "cli_paths.h"

#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

typedef struct file_id {
    int exists;              /* 1: dev/ino of the file; 0: of its directory, + name */
    dev_t dev;
    ino_t ino;
    const char *name;        /* the last component, when !exists */
} file_id;

static int identify(const char *path, file_id *id)
{
    struct stat st;
    memset(id, 0, sizeof *id);
    if (stat(path, &st) == 0) {
        id->exists = 1;
        id->dev = st.st_dev;
        id->ino = st.st_ino;
        return 1;
    }
    char dir[4096];
    const char *slash = strrchr(path, '/');
    id->name = slash ? slash + 1 : path;
    if (!slash)
        strcpy(dir, ".");
    else if (slash == path)
        strcpy(dir, "/");
    else if ((size_t)(slash - path) < sizeof dir)
        snprintf(dir, sizeof dir, "%.*s", (int)(slash - path), path);
    else
        return 0;
    if (stat(dir, &st) != 0)
        return 0; /* no such directory: the write itself will say so */
    id->dev = st.st_dev;
    id->ino = st.st_ino;
    return 1;
}

static int same(const file_id *a, const file_id *b)
{
    return a->exists == b->exists && a->dev == b->dev && a->ino == b->ino &&
           (a->exists || strcmp(a->name, b->name) == 0);
}

int cli_outputs_ok(const char *cmd, const char *const *in, size_t nin, const char *const *out,
                   size_t nout)
{
    for (size_t o = 0; o < nout; o++) {
        file_id fo, f;
        if (!out[o] || !identify(out[o], &fo))
            continue;
        for (size_t i = 0; i < nin; i++)
            if (in[i] && identify(in[i], &f) && same(&fo, &f)) {
                fprintf(stderr,
                        "splinecast %s: the output %s is the same file as the input %s; "
                        "inputs are never written: choose another output\n",
                        cmd, out[o], in[i]);
                return 0;
            }
        for (size_t p = 0; p < o; p++)
            if (out[p] && identify(out[p], &f) && same(&fo, &f)) {
                fprintf(stderr, "splinecast %s: %s and %s are the same output file\n", cmd,
                        out[p], out[o]);
                return 0;
            }
    }
    return 1;
}
