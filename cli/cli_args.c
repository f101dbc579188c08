/* cli_args.c -- flag parsing, progress and the render-and-write step that
 * the subcommands share. */
#include "cli_args.h"
#include "cli_interrupt.h"

#include "splinecast_image.h"
#include "splinecast_store.h"
#ifdef SPLINECAST_HAVE_SCENES
#include "splinecast_scene.h"
#endif

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

/* The view flags, declared once: the parser knows a flag (and whether it
 * takes a value) from here, refuses it where its group does not belong,
 * and each command's --help lists the groups it accepts.  A help text's
 * lines after the first are continuation lines. */
typedef struct cli_flag_def {
    const char *name, *metavar; /* metavar NULL: a switch */
    unsigned group;             /* CLI_GROUP_* */
    int geometry;               /* shapes the volume or frames the camera */
    const char *help;
} cli_flag_def;

static const cli_flag_def CLI_FLAGS[] = {
    {"--coeffs", "FILE.npy", CLI_GROUP_VOLUME, 0,
     "coefficients, any numeric dtype, shape (nu, nv, nw)"},
    {"--volume", "FILE.json", CLI_GROUP_VOLUME, 0,
     "a volume file (from 'splinecast fit'): coefficients,\norders, domain and placement"},
    {"--order", "O | Ou,Ov,Ow", CLI_GROUP_VOLUME, 1,
     "B-spline order per axis, 1..4 (default 4 = cubic)"},
    {"--domain", "valid|full", CLI_GROUP_VOLUME, 1, "rendered domain D (default valid)"},
    {"--placement", "a11,..,b3", CLI_GROUP_VOLUME, 1,
     "affine placement x = A p + b, 12 numbers row-major [A|b]"},
    {"--axis", "+x|-x|+y|-y|+z|-z", CLI_GROUP_CAMERA, 1,
     "axis view (rays travel along that axis; default +z)"},
    {"--dir", "dx,dy,dz", CLI_GROUP_CAMERA, 1, "orthographic view direction"},
    {"--center", "x,y,z", CLI_GROUP_CAMERA, 1, "orthographic centre (default: centre of D)"},
    {"--pixel-size", "h", CLI_GROUP_CAMERA, 1,
     "world units per pixel (default: frame D, 5% margin)"},
    {"--eye", "x,y,z", CLI_GROUP_CAMERA, 1, "perspective eye"},
    {"--target", "x,y,z", CLI_GROUP_CAMERA, 1, "perspective target (default: centre of D)"},
    {"--fovy", "DEG", CLI_GROUP_CAMERA, 1, "perspective vertical field of view (default 40)"},
    {"--up", "x,y,z", CLI_GROUP_CAMERA, 1, "up hint (default +y, or +z when looking along y)"},
    {"--size", "WxH", CLI_GROUP_CAMERA, 1, "image size (default 512x512)"},
    {"--frame", "domain|content[=LEVEL]", CLI_GROUP_CAMERA, 1,
     "what the default camera frames: all of D (default) or\nthe cells where q may reach "
     "LEVEL (default: the iso\nlevel, else Otsu's threshold of the coefficients)"},
    {"--zoom", "Z", CLI_GROUP_CAMERA, 1, "scale the default frame by Z (default 1)"},
    {"--iso", "Q0|auto", CLI_GROUP_SURFACE, 0,
     "shade the first q >= Q0 (paper: 50); auto = Otsu's\nthreshold of the coefficients, "
     "printed"},
    {"--iso-below", "Q0|auto", CLI_GROUP_SURFACE, 0,
     "shade the first q <= Q0 instead (dark structures)"},
    {"--caps", "on|off", CLI_GROUP_SURFACE, 0,
     "a ray entering D inside the solid hits D's face,\nwith the face's normal (default on)"},
    {"--light", "dx,dy,dz|head", CLI_GROUP_SURFACE, 0,
     "key light toward (dx,dy,dz) in the camera frame (x right,\ny up, z toward the viewer; "
     "default -1,1,2), or a light at\nthe eye (head: ambient 0.15, diffuse 0.85, no "
     "specular)"},
    {"--specular", "K[,EXP]", CLI_GROUP_SURFACE, 0,
     "Blinn-Phong specular weight and exponent (default 0.15,32)"},
    {"--two-sided", NULL, CLI_GROUP_SURFACE, 0, "light surfaces from either side"},
    {"--color", "r,g,b", CLI_GROUP_SURFACE, 0, "surface colour in R,G,B (default 1,1,1)"},
    {"--mip", NULL, CLI_GROUP_PROJECTION, 0,
     "the exact maximum of q along each ray\n(EXR MIP and MIP.Z; Y shows it)"},
    {"--minip", NULL, CLI_GROUP_PROJECTION, 0,
     "the exact minimum (EXR MINIP and MINIP.Z)"},
    {"--blend", "B", CLI_GROUP_DISPLAY, 0, "shaded/transparent blend in R,G,B (default 0.7)"},
    {"--sigma", "S|auto", CLI_GROUP_DISPLAY, 0,
     "display density scale for Y = 1 - exp(-S tau);\nauto (default) = 1 / (3 * mean tau) "
     "over pixels that meet D"},
    {"--window", "LO,HI", CLI_GROUP_DISPLAY, 0,
     "Y = (v - LO) / (HI - LO), clamped, v = tau (or the MIP);\nwithout it a MIP spans its "
     "own range"},
    {"--out", "FILE.exr", CLI_GROUP_FILES, 0,
     "OpenEXR: tau, Y, A (+ Z, N.X, N.Y, N.Z, R, G, B; MIP)"},
    {"--png", "FILE.png", CLI_GROUP_FILES, 0, "8-bit preview of the display image"},
    {"--threads", "N", CLI_GROUP_THREADS, 0, "worker threads (default: one per CPU)"},
};
#define CLI_NFLAGS (sizeof CLI_FLAGS / sizeof CLI_FLAGS[0])

static const cli_flag_def *cli__flag(const char *name)
{
    for (size_t k = 0; k < CLI_NFLAGS; k++)
        if (!strcmp(name, CLI_FLAGS[k].name))
            return &CLI_FLAGS[k];
    return NULL;
}

void cli_view_help(FILE *out, unsigned accept)
{
    static const struct {
        unsigned groups;
        const char *title;
    } SECTIONS[] = {
        {CLI_GROUP_VOLUME, "Volume:"},
        {CLI_GROUP_CAMERA, "Camera (orthographic unless --eye is given):"},
        {CLI_GROUP_SURFACE, "Surface (docs/shading.md):"},
        {CLI_GROUP_PROJECTION, "Projection:"},
        {CLI_GROUP_DISPLAY | CLI_GROUP_FILES | CLI_GROUP_THREADS, "Output:"},
    };
    for (size_t t = 0; t < sizeof SECTIONS / sizeof SECTIONS[0]; t++) {
        if (!(SECTIONS[t].groups & accept))
            continue;
        fprintf(out, "%s\n", SECTIONS[t].title);
        for (size_t k = 0; k < CLI_NFLAGS; k++) {
            const cli_flag_def *f = &CLI_FLAGS[k];
            if (!(f->group & SECTIONS[t].groups & accept))
                continue;
            char label[64];
            snprintf(label, sizeof label, "%s%s%s", f->name, f->metavar ? " " : "",
                     f->metavar ? f->metavar : "");
            const char *h = f->help;
            if (strlen(label) > 24)
                fprintf(out, "  %s\n%27s", label, "");
            else
                fprintf(out, "  %-24s ", label);
            for (; *h; h++)
                if (*h == '\n')
                    fprintf(out, "\n%27s", "");
                else
                    fputc(*h, out);
            fputc('\n', out);
        }
    }
}

void cli_view_init(cli_view *v, const char *cmd, unsigned accept)
{
    memset(v, 0, sizeof *v);
    v->cmd = cmd;
    v->accept = accept;
    v->order[0] = v->order[1] = v->order[2] = 4;
    v->domain = SC_DOMAIN_VALID;
    for (int a = 0; a < 3; a++)
        v->placement[4 * a + a] = 1;
    sc_camera_desc_init(&v->cam, 512, 512);
    sc_surface_init(&v->surface);
    v->color[0] = v->color[1] = v->color[2] = 1;
    v->blend = 0.7;
    v->sigma = 0;
}

int cli_parse_list(const char *s, double *out, int n)
{
    const char *p = s;
    for (int k = 0; k < n; k++) {
        char *end;
        out[k] = strtod(p, &end);
        if (end == p || !isfinite(out[k]))
            return 0;
        p = end;
        if (k + 1 < n) {
            if (*p != ',')
                return 0;
            p++;
        }
    }
    return *p == '\0';
}

int cli_parse_size(const char *s, int32_t *w, int32_t *h)
{
    char *end;
    long a = strtol(s, &end, 10);
    if (end == s || (*end != 'x' && *end != 'X'))
        return 0;
    const char *q = end + 1;
    long b = strtol(q, &end, 10);
    if (end == q || *end != '\0' || a < 1 || b < 1 || a > 1 << 20 || b > 1 << 20)
        return 0;
    *w = (int32_t)a;
    *h = (int32_t)b;
    return 1;
}

int cli_parse_bytes(const char *s, size_t *out)
{
    char *end;
    double v = strtod(s, &end);
    if (end == s || !(v > 0))
        return 0;
    double mul = 1;
    if (*end == 'K' || *end == 'k')
        mul = 1024.0, end++;
    else if (*end == 'M' || *end == 'm')
        mul = 1024.0 * 1024, end++;
    else if (*end == 'G' || *end == 'g')
        mul = 1024.0 * 1024 * 1024, end++;
    if (*end == 'B' || *end == 'b')
        end++;
    if (*end != '\0' || v * mul > 1e18)
        return 0;
    *out = (size_t)(v * mul);
    return 1;
}

static int cli__bad(const char *flag, const char *value, const char *why)
{
    fprintf(stderr, "splinecast: %s %s: %s\n", flag, value ? value : "(missing)", why);
    return -1;
}

int cli_view_flag(cli_view *v, int argc, char **argv, int *i)
{
    const char *f = argv[*i];
    const cli_flag_def *def = cli__flag(f);
    if (!def)
        return 0;
    if (!(def->group & v->accept)) {
        fprintf(stderr, "splinecast %s: %s belongs to render, not %s%s (see --help)\n",
                v->cmd, f, v->cmd,
                !strcmp(v->cmd, "preprocess") ? ": a store holds weights, not an image"
                : !strcmp(v->cmd, "sculpt") && def->group == CLI_GROUP_FILES
                    ? ": frames come from 'frame NAME' lines"
                    : "");
        return -1;
    }
    if (def->geometry)
        v->geometry_flag = def->name;
    if (!strcmp(f, "--two-sided")) {
        v->surface.two_sided = 1;
        return 1;
    }
    if (!strcmp(f, "--mip") || !strcmp(f, "--minip")) {
        sc_extremum e = f[3] == 'i' && f[4] == 'p' ? SC_EXTREMUM_MAX : SC_EXTREMUM_MIN;
        if (v->extremum && v->extremum != e)
            return cli__bad(f, "", "give --mip or --minip, not both");
        v->extremum = e;
        return 1;
    }
    /* The value is always the next word, even if it starts with '-'
     * (--axis -y, --dir -1,0,0). */
    if (*i + 1 >= argc)
        return cli__bad(f, NULL, "needs a value");
    const char *val = argv[++*i];
    double x[12];
    if (!strcmp(f, "--coeffs")) {
        v->coeffs = val;
    } else if (!strcmp(f, "--volume")) {
        v->volume = val;
    } else if (!strcmp(f, "--order")) {
        if (cli_parse_list(val, x, 1))
            x[1] = x[2] = x[0];
        else if (!cli_parse_list(val, x, 3))
            return cli__bad(f, val, "expected O or Ou,Ov,Ow");
        for (int a = 0; a < 3; a++) {
            if (x[a] != floor(x[a]) || x[a] < 1 || x[a] > 4)
                return cli__bad(f, val, "orders must be integers 1..4");
            v->order[a] = (int)x[a];
        }
        v->order_given = 1;
    } else if (!strcmp(f, "--domain")) {
        if (!strcmp(val, "valid"))
            v->domain = SC_DOMAIN_VALID;
        else if (!strcmp(val, "full"))
            v->domain = SC_DOMAIN_FULL;
        else
            return cli__bad(f, val, "expected valid or full");
        v->domain_given = 1;
    } else if (!strcmp(f, "--placement")) {
        if (!cli_parse_list(val, v->placement, 12))
            return cli__bad(f, val, "expected 12 comma-separated numbers (row-major [A|b])");
        v->placement_given = 1;
    } else if (!strcmp(f, "--axis")) {
        if (sc_camera_desc_axis(&v->cam, val) != SC_OK)
            return cli__bad(f, val, "expected one of +x -x +y -y +z -z");
        v->have_axis = 1;
    } else if (!strcmp(f, "--dir")) {
        if (!cli_parse_list(val, v->cam.dir, 3))
            return cli__bad(f, val, "expected dx,dy,dz");
        v->have_dir = 1;
    } else if (!strcmp(f, "--center")) {
        if (!cli_parse_list(val, v->cam.center, 3))
            return cli__bad(f, val, "expected x,y,z");
        v->cam.flags |= SC_CAMERA_HAS_CENTER;
    } else if (!strcmp(f, "--pixel-size")) {
        if (!cli_parse_list(val, &v->cam.pixel_size, 1) || !(v->cam.pixel_size > 0))
            return cli__bad(f, val, "expected a positive number");
        v->cam.flags |= SC_CAMERA_HAS_PIXEL_SIZE;
    } else if (!strcmp(f, "--eye")) {
        if (!cli_parse_list(val, v->cam.eye, 3))
            return cli__bad(f, val, "expected x,y,z");
        v->have_eye = 1;
    } else if (!strcmp(f, "--target")) {
        if (!cli_parse_list(val, v->cam.target, 3))
            return cli__bad(f, val, "expected x,y,z");
        v->cam.flags |= SC_CAMERA_HAS_TARGET;
    } else if (!strcmp(f, "--fovy")) {
        if (!cli_parse_list(val, &v->cam.fovy_deg, 1))
            return cli__bad(f, val, "expected degrees");
    } else if (!strcmp(f, "--up")) {
        if (!cli_parse_list(val, v->cam.up, 3))
            return cli__bad(f, val, "expected x,y,z");
        v->cam.flags |= SC_CAMERA_HAS_UP;
    } else if (!strcmp(f, "--size")) {
        if (!cli_parse_size(val, &v->cam.width, &v->cam.height))
            return cli__bad(f, val, "expected WxH, e.g. 512x512");
    } else if (!strcmp(f, "--iso") || !strcmp(f, "--iso-below")) {
        int below = f[5] == '-';
        if (v->shading && v->surface.below != below)
            return cli__bad(f, val, "give --iso or --iso-below, not both");
        v->iso_auto = !strcmp(val, "auto");
        if (!v->iso_auto && !cli_parse_list(val, &v->surface.iso, 1))
            return cli__bad(f, val, "expected a number or auto");
        v->surface.below = below;
        v->shading = 1;
    } else if (!strcmp(f, "--caps")) {
        if (strcmp(val, "on") && strcmp(val, "off"))
            return cli__bad(f, val, "expected on or off");
        v->surface.caps = !strcmp(val, "on");
    } else if (!strcmp(f, "--light")) {
        if (!strcmp(val, "head")) {
            v->surface.headlight = 1;
        } else {
            double l[3];
            if (!cli_parse_list(val, l, 3) || !(l[0] * l[0] + l[1] * l[1] + l[2] * l[2] > 0))
                return cli__bad(f, val, "expected head or a non-zero dx,dy,dz");
            v->surface.headlight = 0;
            memcpy(v->surface.light, l, sizeof l);
        }
    } else if (!strcmp(f, "--specular")) {
        if (cli_parse_list(val, x, 1))
            x[1] = v->surface.shininess;
        else if (!cli_parse_list(val, x, 2))
            return cli__bad(f, val, "expected K or K,EXP");
        if (!(x[0] >= 0) || !(x[1] >= 0))
            return cli__bad(f, val, "K and EXP must not be negative");
        v->surface.specular = x[0];
        v->surface.shininess = x[1];
        v->specular_given = 1;
    } else if (!strcmp(f, "--color")) {
        if (!cli_parse_list(val, v->color, 3) || v->color[0] < 0 || v->color[1] < 0 ||
            v->color[2] < 0)
            return cli__bad(f, val, "expected r,g,b (not negative; 1,1,1 is white)");
    } else if (!strcmp(f, "--window")) {
        if (!cli_parse_list(val, v->window, 2) || !(v->window[0] < v->window[1]))
            return cli__bad(f, val, "expected LO,HI with LO < HI");
    } else if (!strcmp(f, "--frame")) {
        if (!strcmp(val, "domain")) {
            v->frame_content = 0;
        } else if (!strcmp(val, "content")) {
            v->frame_content = 1;
            v->frame_level_given = 0;
        } else if (!strncmp(val, "content=", 8) && cli_parse_list(val + 8, &v->frame_level, 1)) {
            v->frame_content = 1;
            v->frame_level_given = 1;
        } else {
            return cli__bad(f, val, "expected domain, content or content=LEVEL");
        }
    } else if (!strcmp(f, "--zoom")) {
        if (!cli_parse_list(val, &v->cam.zoom, 1) || !(v->cam.zoom > 0))
            return cli__bad(f, val, "expected a positive number");
    } else if (!strcmp(f, "--blend")) {
        if (!cli_parse_list(val, &v->blend, 1) || v->blend < 0 || v->blend > 1)
            return cli__bad(f, val, "expected a number in [0, 1]");
    } else if (!strcmp(f, "--sigma")) {
        if (!strcmp(val, "auto"))
            v->sigma = 0;
        else if (!cli_parse_list(val, &v->sigma, 1) || !(v->sigma > 0))
            return cli__bad(f, val, "expected a positive number or auto");
    } else if (!strcmp(f, "--out")) {
        v->out = val;
    } else if (!strcmp(f, "--png")) {
        v->png = val;
    } else if (!strcmp(f, "--threads")) {
        if (!cli_parse_list(val, x, 1) || x[0] != floor(x[0]) || x[0] < 0 || x[0] > 256)
            return cli__bad(f, val, "expected an integer 0..256 (0 = one per CPU)");
        v->threads = (int)x[0];
    }
    return 1;
}

/* --volume: the file's coefficients path, orders, domain and placement
 * take the place of --coeffs, --order, --domain and --placement. */
static int cli__volume_file(cli_view *v, const char *cmd)
{
#ifdef SPLINECAST_HAVE_SCENES
    if (v->coeffs || v->order_given || v->domain_given || v->placement_given) {
        fprintf(stderr, "splinecast %s: --volume gives the coefficients, orders, domain and "
                        "placement: drop --coeffs, --order, --domain and --placement\n", cmd);
        return 0;
    }
    sc_context *ctx = sc_context_create(NULL);
    sc_volume_desc d;
    sc_status st = ctx ? sc_volume_file_load(ctx, v->volume, &d, NULL, v->volume_coeffs,
                                             sizeof v->volume_coeffs)
                       : SC_OUT_OF_MEMORY;
    if (st != SC_OK) {
        if (ctx)
            cli_report(ctx, cmd);
        sc_context_destroy(ctx);
        return 0;
    }
    sc_context_destroy(ctx);
    v->coeffs = v->volume_coeffs;
    memcpy(v->order, d.order, sizeof v->order);
    v->domain = d.domain;
    memcpy(v->placement, d.placement, sizeof v->placement);
    return 1;
#else
    fprintf(stderr, "splinecast %s: --volume needs the scene layer (JSON): built without it\n",
            cmd);
    return 0;
#endif
}

int cli_view_finish(cli_view *v, const char *cmd)
{
    if (v->volume && !cli__volume_file(v, cmd))
        return 0;
    if (v->have_eye && (v->have_axis || v->have_dir)) {
        fprintf(stderr, "splinecast %s: --eye (perspective) cannot be combined with --axis or --dir\n", cmd);
        return 0;
    }
    if (v->have_axis && v->have_dir) {
        fprintf(stderr, "splinecast %s: give --axis or --dir, not both\n", cmd);
        return 0;
    }
    if (v->have_eye)
        v->cam.projection = SC_PERSPECTIVE;
    if (v->surface.headlight && !v->specular_given) { /* the paper's headlight */
        v->surface.ambient = 0.15;
        v->surface.diffuse = 0.85;
        v->surface.specular = 0;
    }
    return 1;
}

int cli_resolve_iso(sc_context *ctx, const char *cmd, cli_view *v, const double *coeffs,
                    size_t n)
{
    if (!v->shading || !v->iso_auto)
        return 1;
    if (sc_otsu_threshold(ctx, coeffs, n, &v->surface.iso) != SC_OK) {
        cli_report(ctx, cmd);
        return 0;
    }
    v->iso_auto = 0;
    fprintf(stderr, "%s: iso%s auto = %.9g (Otsu's threshold of the %zu coefficients)\n", cmd,
            v->surface.below ? "-below" : "", v->surface.iso, n);
    return 1;
}

int cli_view_resolve(sc_context *ctx, const char *cmd, cli_view *v, const sc_volume *vol)
{
    sc_volume_desc d;
    sc_volume_get_desc(vol, &d);
    size_t n = (size_t)d.dims[0] * d.dims[1] * d.dims[2];
    if (!cli_resolve_iso(ctx, cmd, v, d.coeffs, n))
        return 0;
    if (v->frame_content) {
        double level = v->frame_level;
        int below = 0;
        if (!v->frame_level_given && v->shading) {
            level = v->surface.iso;
            below = v->surface.below;
        } else if (!v->frame_level_given &&
                   sc_otsu_threshold(ctx, d.coeffs, n, &level) != SC_OK) {
            cli_report(ctx, cmd);
            return 0;
        }
        int found;
        if (sc_volume_content_box(vol, level, below, &found, v->cam.frame_lo, v->cam.frame_hi) !=
            SC_OK) {
            cli_report(ctx, cmd);
            return 0;
        }
        if (!found)
            fprintf(stderr, "%s: --frame content: no cell reaches %s %.9g; framing all of D\n",
                    cmd, below ? "down to" : "up to", level);
        else
            v->cam.flags |= SC_CAMERA_HAS_FRAME;
    }
    return 1;
}

void cli_render_opts(const cli_view *v, sc_render_opts *ro)
{
    sc_render_opts_init(ro);
    ro->threads = v->threads;
    ro->shading = v->shading;
    ro->surface = v->surface;
    ro->extremum = v->extremum;
}

void cli_report_reach(const char *cmd, const cli_view *v, const sc_image *img,
                      const double *coeffs, size_t n)
{
    if (!v->shading)
        return;
    int32_t w, h;
    sc_image_size(img, &w, &h);
    const double *z = sc_image_z((sc_image *)img);
    for (size_t x = 0; x < (size_t)w * h; x++)
        if (isfinite(z[x]))
            return;
    double lo = INFINITY, hi = -INFINITY;
    for (size_t x = 0; x < n; x++) {
        lo = coeffs[x] < lo ? coeffs[x] : lo;
        hi = coeffs[x] > hi ? coeffs[x] : hi;
    }
    fprintf(stderr,
            "splinecast %s: warning: iso%s %.9g: no ray reaches this level; values lie in "
            "[%.9g, %.9g] (the coefficients' range, which bounds q)\n",
            cmd, v->surface.below ? "-below" : "", v->surface.iso, lo, hi);
}

void cli_report(sc_context *ctx, const char *cmd)
{
    const char *msg;
    sc_status st = sc_context_error(ctx, &msg);
    if (st == SC_CANCELLED && cli_interrupted()) {
        fprintf(stderr, "splinecast %s: interrupted by signal %d; nothing written\n", cmd,
                cli_interrupted());
        return;
    }
    fprintf(stderr, "splinecast %s: %s\n", cmd, st != SC_OK && msg[0] ? msg : sc_status_string(st));
}

double cli_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

void cli_progress_init(cli_progress *p, const char *label)
{
    p->label = label;
    p->start = cli_now();
    p->tty = isatty(2);
    p->last = -1;
}

int cli_progress_cb(void *user, double fraction)
{
    cli_progress *p = user;
    if (cli_interrupted())
        return 0; /* cancel: the library removes what it was writing */
    if (!p->tty)
        return 1;
    int pct = (int)(fraction * 100);
    if (pct == p->last)
        return 1;
    p->last = pct;
    double el = cli_now() - p->start;
    double eta = fraction > 0.01 ? el * (1 - fraction) / fraction : 0;
    char bar[31];
    int fill = (int)(fraction * 30);
    for (int k = 0; k < 30; k++)
        bar[k] = k < fill ? '#' : '.';
    bar[30] = '\0';
    fprintf(stderr, "\r%-12s [%s] %3d%%  %.1fs  eta %.1fs ", p->label, bar, pct, el, eta);
    return 1;
}

void cli_progress_done(cli_progress *p)
{
    if (p->tty && p->last >= 0)
        fprintf(stderr, "\r%80s\r", "");
}

/* A volume of v's mesh, order, domain and placement over data (dims, borrowed). */
static sc_status cli__volume_over(sc_context *ctx, const cli_view *v, const int64_t dims[3],
                                  double *data, sc_volume **vol)
{
    sc_volume_desc vd;
    sc_volume_desc_init(&vd);
    for (int a = 0; a < 3; a++) {
        vd.dims[a] = (int32_t)dims[a];
        vd.order[a] = v->order[a];
    }
    vd.domain = v->domain;
    memcpy(vd.placement, v->placement, sizeof vd.placement);
    vd.coeffs = data;
    vd.copy_coeffs = 0; /* borrowed: one copy of a large mesh, not two */
    return sc_volume_create(ctx, &vd, vol);
}

sc_status cli_load_volume(sc_context *ctx, const cli_view *v, sc_volume **vol, double **data_out)
{
    double *data;
    *data_out = NULL;
    int64_t dims[3];
    sc_status st = sc_npy_read(ctx, v->coeffs, &data, dims);
    if (st != SC_OK)
        return st;
    st = cli__volume_over(ctx, v, dims, data, vol);
    if (st != SC_OK)
        sc_free(ctx, data);
    else
        *data_out = data;
    return st;
}

sc_status cli_load_geometry(sc_context *ctx, const cli_view *v, sc_volume **vol, double **zeros)
{
    *zeros = NULL;
    int64_t dims[3];
    sc_status st = sc_npy_shape(ctx, v->coeffs, dims);
    if (st != SC_OK)
        return st;
    size_t n = (size_t)dims[0] * (size_t)dims[1] * (size_t)dims[2];
    /* calloc's large blocks are fresh zero pages: untouched, they cost no
     * memory, and reading them maps the shared zero page */
    double *z = calloc(n, sizeof *z);
    if (!z)
        return SC_OUT_OF_MEMORY;
    st = cli__volume_over(ctx, v, dims, z, vol);
    if (st != SC_OK)
        free(z);
    else
        *zeros = z;
    return st;
}

/* auto sigma: 1 / (3 mean tau) over the pixels whose ray meets D, so that
 * thin parts stay visible and dense ones do not all saturate. */
double cli_display_sigma(const cli_view *v, sc_image *img)
{
    if (v->sigma > 0)
        return v->sigma;
    int32_t w, h;
    sc_image_size(img, &w, &h);
    const double *tau = sc_image_tau(img), *a = sc_image_alpha(img);
    double sum = 0;
    size_t n = 0;
    for (size_t x = 0; x < (size_t)w * h; x++)
        if (a[x] > 0 && isfinite(tau[x])) {
            sum += fabs(tau[x]);
            n++;
        }
    return n && sum > 0 && isfinite(sum) ? n / (3.0 * sum) : 1.0;
}

static int cli__write_image(sc_context *ctx, const char *cmd, const cli_view *v, sc_image *img,
                            const char *out, const char *png, int print);

int cli_write_image(sc_context *ctx, const char *cmd, const cli_view *v, sc_image *img,
                    const char *out, const char *png)
{
    return cli__write_image(ctx, cmd, v, img, out, png, 1);
}

int cli_write_image_quiet(sc_context *ctx, const char *cmd, const cli_view *v, sc_image *img,
                          const char *out, const char *png)
{
    return cli__write_image(ctx, cmd, v, img, out, png, 0);
}

static int cli__write_image(sc_context *ctx, const char *cmd, const cli_view *v, sc_image *img,
                            const char *out, const char *png, int print)
{
    sc_display disp;
    sc_display_init(&disp);
    disp.sigma = cli_display_sigma(v, img);
    disp.blend = v->blend;
    memcpy(disp.window, v->window, sizeof disp.window);
    memcpy(disp.color, v->color, sizeof disp.color);
    if (out) {
        if (sc_image_write_exr(ctx, img, out, &disp) != SC_OK) {
            cli_report(ctx, cmd);
            return CLI_FAIL;
        }
        if (print)
            printf("wrote %s\n", out);
    }
    if (png) {
        if (sc_image_write_png(ctx, img, png, &disp) != SC_OK) {
            cli_report(ctx, cmd);
            return CLI_FAIL;
        }
        if (print)
            printf("wrote %s\n", png);
    }
    return CLI_OK;
}

int cli_render_and_write(sc_context *ctx, const char *cmd, const cli_view *v,
                         const sc_volume *vol, const char *label, const char *out,
                         const char *png, double *seconds)
{
    sc_camera *cam = NULL;
    sc_image *img = NULL;
    int rc = CLI_FAIL;
    if (sc_camera_create(ctx, &v->cam, vol, &cam) != SC_OK ||
        sc_image_create(ctx, v->cam.width, v->cam.height, &img) != SC_OK) {
        cli_report(ctx, cmd);
        rc = CLI_USAGE;
        goto done;
    }
    sc_render_opts ro;
    cli_render_opts(v, &ro);
    cli_progress prog;
    cli_progress_init(&prog, label);
    ro.progress = cli_progress_cb;
    ro.progress_user = &prog;
    double t0 = cli_now();
    sc_status st = sc_render(vol, cam, &ro, img);
    double dt = cli_now() - t0;
    cli_progress_done(&prog);
    if (seconds)
        *seconds = dt;
    if (st != SC_OK) {
        cli_report(ctx, cmd);
        goto done;
    }
    sc_volume_desc vd;
    sc_volume_get_desc(vol, &vd);
    cli_report_reach(cmd, v, img, vd.coeffs, (size_t)vd.dims[0] * vd.dims[1] * vd.dims[2]);
    if (cli_write_image(ctx, cmd, v, img, out, png) != CLI_OK)
        goto done;
    rc = CLI_OK;
done:
    sc_image_destroy(img);
    sc_camera_destroy(cam);
    return rc;
}

sc_status cli_open_store(sc_context *ctx, const char *path, size_t mem, const char *coeffs,
                         sc_store **store, double **data)
{
    *store = NULL;
    *data = NULL;
    sc_store_open_opts oo;
    sc_store_open_opts_init(&oo);
    oo.mem_budget = mem;
    sc_status st = sc_store_open(ctx, path, &oo, store);
    if (st != SC_OK)
        return st;
    sc_store_info in;
    sc_store_get_info(*store, &in);
    int64_t dims[3];
    if ((st = sc_npy_read(ctx, coeffs, data, dims)) != SC_OK)
        return st;
    if (dims[0] != in.dims[0] || dims[1] != in.dims[1] || dims[2] != in.dims[2])
        return sc_context_fail(ctx, SC_INVALID_ARGUMENT,
                               "%s has shape (%lld, %lld, %lld) but the store's mesh is %dx%dx%d",
                               coeffs, (long long)dims[0], (long long)dims[1], (long long)dims[2],
                               in.dims[0], in.dims[1], in.dims[2]);
    return SC_OK;
}

int cli_store_argument(int argc, char **argv, const char *cmd, const char *help,
                       const char **path)
{
    *path = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(help, stdout);
            return CLI_OK;
        }
        if (argv[i][0] == '-' || *path) {
            fprintf(stderr, "splinecast %s: unexpected argument '%s' (see --help)\n", cmd,
                    argv[i]);
            return CLI_USAGE;
        }
        *path = argv[i];
    }
    if (!*path) {
        fprintf(stderr, "splinecast %s: give a STORE (see --help)\n", cmd);
        return CLI_USAGE;
    }
    return -1;
}

int cli_print_values(sc_context *ctx, const char *label, const double *v, size_t n)
{
    static const double p[9] = {0, 1, 5, 25, 50, 75, 95, 99, 100};
    double q[9], otsu;
    if (sc_percentiles(ctx, v, n, p, 9, q) != SC_OK || sc_otsu_threshold(ctx, v, n, &otsu) != SC_OK)
        return 0;
    printf("%-12s min %.6g  p1 %.6g  p5 %.6g  p25 %.6g  median %.6g  p75 %.6g  p95 %.6g  "
           "p99 %.6g  max %.6g\n", label, q[0], q[1], q[2], q[3], q[4], q[5], q[6], q[7], q[8]);
    printf("%-12s Otsu's threshold %.6g (what --iso auto takes)\n", "", otsu);
    return 1;
}

int cli_print_values_file(sc_context *ctx, const char *label, const char *npy)
{
    double *v = NULL;
    int64_t dims[3];
    if (sc_npy_read(ctx, npy, &v, dims) != SC_OK)
        return 0;
    int ok = cli_print_values(ctx, label, v, (size_t)(dims[0] * dims[1] * dims[2]));
    sc_free(ctx, v);
    return ok;
}
