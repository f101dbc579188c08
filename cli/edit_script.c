/* edit_script.c -- parsing and checking edit scripts (see edit_script.h). */
#include "edit_script.h"

#include "sc_file.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct cursor {
    const char *line; /* start of the line, for columns */
    const char *p;
    const char *tok;  /* last token */
    size_t len;
} cursor;

/* Next whitespace-separated token; 0 at the end of the line. */
static int next_token(cursor *c)
{
    while (*c->p == ' ' || *c->p == '\t' || *c->p == '\r')
        c->p++;
    if (!*c->p || *c->p == '\n' || *c->p == '#')
        return 0;
    c->tok = c->p;
    while (*c->p && !isspace((unsigned char)*c->p) && *c->p != '#')
        c->p++;
    c->len = (size_t)(c->p - c->tok);
    return 1;
}

static int col_of(const cursor *c, const char *at) { return (int)(at - c->line) + 1; }

#define FAIL_AT(at, ...)                                                                     \
    do {                                                                                       \
        int n_ = snprintf(err, errlen, "%s:%d:%d: ", path, lineno, col_of(&c, at));            \
        if (n_ >= 0 && (size_t)n_ < errlen)                                                    \
            snprintf(err + n_, errlen - (size_t)n_, __VA_ARGS__);                              \
        goto fail;                                                                             \
    } while (0)

static int tok_is(const cursor *c, const char *w)
{
    return c->len == strlen(w) && strncmp(c->tok, w, c->len) == 0;
}

static int tok_number(const cursor *c, double *v)
{
    char buf[64];
    if (c->len >= sizeof buf)
        return 0;
    memcpy(buf, c->tok, c->len);
    buf[c->len] = '\0';
    char *end;
    *v = strtod(buf, &end);
    return end != buf && *end == '\0' && isfinite(*v);
}

static int tok_index(const cursor *c, int32_t *v)
{
    double x;
    if (!tok_number(c, &x) || x != floor(x) || fabs(x) > 2e9)
        return 0;
    *v = (int32_t)x;
    return 1;
}

int script_load(const char *path, const script_mesh *meshes, int nmeshes, script *out, char *err,
                size_t errlen)
{
    memset(out, 0, sizeof *out);
    int e, fd = sc__open_regular(path, &e); /* a FIFO would block */
    FILE *f = fd >= 0 ? fdopen(fd, "r") : NULL;
    if (!f) {
        if (fd >= 0)
            close(fd);
        snprintf(err, errlen, "%s: cannot open the edit script: %s", path, sc__file_error(e));
        return 0;
    }
    int ok = script_read(f, path, meshes, nmeshes, out, err, errlen);
    fclose(f);
    return ok;
}

/* One line into buf (with its '\n', if any, and a terminating NUL): its
 * length, 0 at the end of the file, -1 if longer than cap - 2 and
 * -2 - column if it holds a NUL byte (which fgets would hide). */
static long read_line(FILE *f, char *buf, size_t cap)
{
    size_t n = 0;
    long nul = -1;
    int ch;
    while ((ch = getc(f)) != EOF) {
        if (n + 2 > cap)
            return -1;
        if (ch == '\0' && nul < 0)
            nul = (long)n;
        buf[n++] = (char)ch;
        if (ch == '\n')
            break;
    }
    buf[n] = '\0';
    return nul >= 0 ? -2 - nul : (long)n;
}

int script_read(FILE *f, const char *path, const script_mesh *meshes, int nmeshes, script *out,
                char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    int patch = 0; /* set by 'patch P' lines */
    size_t cap = 0;
    char linebuf[4096];
    int lineno = 0;
    cursor c = {linebuf, linebuf, linebuf, 0};
    long got;
    while ((got = read_line(f, linebuf, sizeof linebuf)) != 0) {
        lineno++;
        c.line = c.p = c.tok = linebuf;
        c.len = 0;
        if (got == -1)
            FAIL_AT(linebuf, "line longer than %zu characters", sizeof linebuf - 2);
        if (got < -1)
            FAIL_AT(linebuf + (-2 - got), "NUL byte (an edit script is text)");
        if (!next_token(&c))
            continue; /* blank or comment */
        script_op op;
        memset(&op, 0, sizeof op);
        op.line = lineno;
        const char *cmd = c.tok;
        const int32_t *dims = meshes[patch].dims, *lo = meshes[patch].lo, *hi = meshes[patch].hi;
        if (tok_is(&c, "patch")) {
            int32_t p;
            if (!next_token(&c))
                FAIL_AT(c.p, "patch needs a patch number");
            if (!tok_index(&c, &p))
                FAIL_AT(c.tok, "'%.*s' is not an integer patch number", (int)c.len, c.tok);
            if (p < 0 || p >= nmeshes)
                FAIL_AT(c.tok, "patch %d: the %s has %d patch%s (0..%d)", (int)p,
                        nmeshes > 1 ? "scene" : "volume", nmeshes, nmeshes > 1 ? "es" : "",
                        nmeshes - 1);
            if (next_token(&c))
                FAIL_AT(c.tok, "unexpected '%.*s' after the operation", (int)c.len, c.tok);
            patch = (int)p;
            continue;
        }
        if (tok_is(&c, "set") || tok_is(&c, "add")) {
            op.kind = SCRIPT_EDIT;
            op.edit.op = tok_is(&c, "set") ? SC_EDIT_SET : SC_EDIT_ADD;
            int32_t ijk[3];
            for (int a = 0; a < 3; a++) {
                if (!next_token(&c))
                    FAIL_AT(c.p, "%s needs i j k and a value", op.edit.op == SC_EDIT_SET ? "set" : "add");
                if (!tok_index(&c, &ijk[a]))
                    FAIL_AT(c.tok, "'%.*s' is not an integer index", (int)c.len, c.tok);
                if (ijk[a] < 0 || ijk[a] >= dims[a])
                    FAIL_AT(c.tok, "index %c = %d is outside the mesh%s (0..%d)", "ijk"[a],
                            (int)ijk[a], nmeshes > 1 ? " of the current patch" : "",
                            (int)dims[a] - 1);
                if (ijk[a] < lo[a] || ijk[a] >= hi[a])
                    FAIL_AT(c.tok, "index %c = %d is outside the store's editable range %d:%d",
                            "ijk"[a], (int)ijk[a], (int)lo[a], (int)hi[a]);
            }
            op.edit.i = ijk[0], op.edit.j = ijk[1], op.edit.k = ijk[2];
            op.patch = patch;
            if (!next_token(&c))
                FAIL_AT(c.p, "missing the value");
            if (!tok_number(&c, &op.edit.value))
                FAIL_AT(c.tok, "'%.*s' is not a finite number", (int)c.len, c.tok);
        } else if (tok_is(&c, "brush")) {
            op.kind = SCRIPT_BRUSH;
            if (!next_token(&c))
                FAIL_AT(c.p, "brush needs add|sub|smooth|set X Y Z RADIUS AMOUNT");
            if (tok_is(&c, "add"))
                op.brush.op = SC_BRUSH_ADD;
            else if (tok_is(&c, "sub"))
                op.brush.op = SC_BRUSH_SUB;
            else if (tok_is(&c, "smooth"))
                op.brush.op = SC_BRUSH_SMOOTH;
            else if (tok_is(&c, "set"))
                op.brush.op = SC_BRUSH_SET;
            else
                FAIL_AT(c.tok, "unknown brush '%.*s' (add, sub, smooth or set)", (int)c.len, c.tok);
            double v[5];
            static const char *const what[5] = {"X", "Y", "Z", "RADIUS", "AMOUNT"};
            for (int x = 0; x < 5; x++) {
                if (!next_token(&c))
                    FAIL_AT(c.p, "missing %s", what[x]);
                if (!tok_number(&c, &v[x]))
                    FAIL_AT(c.tok, "%s '%.*s' is not a finite number", what[x], (int)c.len, c.tok);
                if (x == 3 && !(v[x] > 0))
                    FAIL_AT(c.tok, "RADIUS must be positive");
                if (x == 4 && op.brush.op == SC_BRUSH_SMOOTH && (v[x] < 0 || v[x] > 1))
                    FAIL_AT(c.tok, "smooth AMOUNT must be in [0, 1]");
            }
            memcpy(op.brush.center, v, sizeof op.brush.center);
            op.brush.radius = v[3];
            op.brush.amount = v[4];
        } else if (tok_is(&c, "frame")) {
            op.kind = SCRIPT_FRAME;
            if (!next_token(&c))
                FAIL_AT(c.p, "frame needs a NAME");
            if (c.len >= sizeof op.name)
                FAIL_AT(c.tok, "frame name is longer than %zu characters", sizeof op.name - 1);
            for (size_t x = 0; x < c.len; x++)
                if (!isalnum((unsigned char)c.tok[x]) && !strchr("._-", c.tok[x]))
                    FAIL_AT(c.tok + x, "frame names take letters, digits, '.', '_' and '-'");
            memcpy(op.name, c.tok, c.len);
            out->frames++;
        } else {
            FAIL_AT(cmd, "unknown operation '%.*s' (set, add, brush, frame, patch)", (int)c.len, c.tok);
        }
        if (next_token(&c))
            FAIL_AT(c.tok, "unexpected '%.*s' after the operation", (int)c.len, c.tok);
        if (out->n == cap) {
            size_t nc = cap ? 2 * cap : 64;
            script_op *g = realloc(out->ops, nc * sizeof *g);
            if (!g) {
                snprintf(err, errlen, "%s: out of memory", path);
                goto fail;
            }
            out->ops = g;
            cap = nc;
        }
        out->ops[out->n++] = op;
    }
    if (ferror(f)) {
        snprintf(err, errlen, "%s: read error", path);
        goto fail;
    }
    return 1;
fail:
    script_free(out);
    return 0;
}

void script_free(script *s)
{
    free(s->ops);
    memset(s, 0, sizeof *s);
}
