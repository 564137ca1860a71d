/* granrender: pictures and movies of a sim.h5 run (docs/RENDER.md).
 *
 *   granrender sim.h5 -o movie.mp4 [--view V | --layout V1,V2] [options]
 *
 * Two passes over the file: the first fixes the colour ranges (and the side
 * view's height) over the whole movie so nothing flickers; the second draws
 * and encodes. Exit status: 0 done, 2 bad command line (including a view the
 * file cannot serve), 1 a failure (unreadable or damaged file, encoder).
 */
#include <errno.h>
#include <libavutil/log.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "layout.h"
#include "mp4.h"
#include "outfile.h"
#include "pngio.h"
#include "progress.h"
#include "simfile.h"
#include "view.h"
#include "xdmf.h"

#define MAX_VIEWS   4
#define SCAN_FRAMES 100 /* frames sampled by the range pass */

typedef struct args {
    const char *in, *out, *pngdir, *photo, *cmap, *preset, *xdmf;
    int views[MAX_VIEWS], nview;
    int w, h, fps, crf, quiet, force;
    double progress_every; /* plain progress lines: at most one per this many s */
    double range_lo[MAX_VIEWS], range_hi[MAX_VIEWS];
    int nrange;
    double still, strobe, photo_scale, win0, win1;
    int has_still, has_strobe, every;
    int no_axes;
    view_opts vo;
} args;

typedef struct job {
    args a;
    simfile *sf;
    glctx *gl;
    view *views[MAX_VIEWS];
    image *photo;
    layout *lay;
    mp4 *movie;
    size_t *sel, nsel; /* frames of the movie, in file order */
    progress *prog;
} job;

static const char usage[] =
    "usage: granrender SIM.h5 -o OUT.mp4 [options]\n"
    "       granrender SIM.h5 --xdmf SIM.xdmf [--force]\n"
    "  -o, --output FILE     movie (.mp4) or, with --still, a picture (.png)\n"
    "  --view V              top | height | side | momentum | spacetime\n"
    "                        (default: top when the file can serve it)\n"
    "  --layout V1,V2        up to 4 panels, in a row or a column\n"
    "  --size WxH            frame size (even; default from the views: panels in a\n"
    "                        row or a column, each at its own aspect; the size and\n"
    "                        arrangement are said on stderr)\n"
    "  --fps N               frames per second of the movie (25)\n"
    "  --crf N               x264 quality, 0-51, lower is better (20)\n"
    "  --preset P            x264 preset (fast)\n"
    "  --range LO:HI         fixed colour range; repeat once per panel\n"
    "  --cmap NAME           grey (default), coolwarm, heat\n"
    "  --png DIR             also write every frame as DIR/frame_NNNNNN.png\n"
    "  --still T             only the frame nearest T drive cycles (T within the\n"
    "                        file's cycles, to one frame interval)\n"
    "  --strobe PHASE        only frames at plate phase PHASE in [0,1) ...\n"
    "  --every K             ... one every K drive cycles (1)\n"
    "  --photo P.png         experiment photograph beside the frame ...\n"
    "  --photo-scale S       ... with S pixels per sigma (same physical scale)\n"
    "  --lights K            top view: LEDs in the ring (12)\n"
    "  --elevation DEG       top view: LED elevation (20)\n"
    "  --azimuth DEG         top view: azimuth of the first LED (0 = +x)\n"
    "  --window X0:X1        side view: x range shown\n"
    "  --no-axes             no axes (space-time view) and no scale bars\n"
    "  --raster R            side view: auto (default: GL on a hardware renderer,\n"
    "                        the CPU on a software one such as llvmpipe), gl, cpu\n"
    "  --quiet               no progress and no summary\n"
    "  --progress-every S    no terminal: a progress line every 5 % of the frames,\n"
    "                        at most one per S seconds (default 60)\n"
    "  --version             the version\n"
    "  --xdmf FILE.xdmf      also (or, without -o, only) write an XDMF sidecar that\n"
    "                        points into SIM.h5, for ParaView (docs/FORMAT.md)\n"
    "  --force               overwrite an existing OUT (movie, PNGs) or --xdmf file\n"
    "  --help                this text\n";

/* ---- command line */

static int bad(const char *fmt, const char *what)
{
    fprintf(stderr, "granrender: ");
    fprintf(stderr, fmt, what);
    fprintf(stderr, " (granrender --help)\n");
    return 2;
}

static int parse_int(const char *s, int lo, int hi, int *v)
{
    char *end;
    errno = 0;
    long x = strtol(s, &end, 10);
    if (errno || end == s || *end || x < lo || x > hi)
        return -1;
    *v = (int)x;
    return 0;
}

static int parse_pair(const char *s, char sep, double *a, double *b)
{
    char buf[128];
    snprintf(buf, sizeof buf, "%s", s);
    char *c = strchr(buf, sep);
    if (!c)
        return -1;
    *c = '\0';
    return cli_double(buf, a) || cli_double(c + 1, b) ? -1 : 0;
}

static int parse_views(args *a, const char *list)
{
    char buf[256];
    snprintf(buf, sizeof buf, "%s", list);
    a->nview = 0;
    for (char *tok = strtok(buf, ","); tok; tok = strtok(NULL, ",")) {
        int v = view_parse(tok);
        if (!v || a->nview == MAX_VIEWS)
            return -1;
        a->views[a->nview++] = v;
    }
    return a->nview ? 0 : -1;
}

enum {
    O_VIEW = 256,
    O_LAYOUT,
    O_SIZE,
    O_FPS,
    O_CRF,
    O_RANGE,
    O_PNG,
    O_STILL,
    O_STROBE,
    O_EVERY,
    O_PHOTO,
    O_PSCALE,
    O_LIGHTS,
    O_ELEV,
    O_AZIM,
    O_QUIET,
    O_CMAP,
    O_WINDOW,
    O_PRESET,
    O_HELP,
    O_RASTER,
    O_NOAXES,
    O_PROGRESS,
    O_VERSION,
    O_XDMF,
    O_FORCE
};

static const struct option longopts[] = {{"output", required_argument, 0, 'o'},
                                         {"view", required_argument, 0, O_VIEW},
                                         {"layout", required_argument, 0, O_LAYOUT},
                                         {"size", required_argument, 0, O_SIZE},
                                         {"fps", required_argument, 0, O_FPS},
                                         {"crf", required_argument, 0, O_CRF},
                                         {"range", required_argument, 0, O_RANGE},
                                         {"png", required_argument, 0, O_PNG},
                                         {"still", required_argument, 0, O_STILL},
                                         {"strobe", required_argument, 0, O_STROBE},
                                         {"every", required_argument, 0, O_EVERY},
                                         {"photo", required_argument, 0, O_PHOTO},
                                         {"photo-scale", required_argument, 0, O_PSCALE},
                                         {"lights", required_argument, 0, O_LIGHTS},
                                         {"elevation", required_argument, 0, O_ELEV},
                                         {"azimuth", required_argument, 0, O_AZIM},
                                         {"cmap", required_argument, 0, O_CMAP},
                                         {"window", required_argument, 0, O_WINDOW},
                                         {"preset", required_argument, 0, O_PRESET},
                                         {"quiet", no_argument, 0, O_QUIET},
                                         {"help", no_argument, 0, O_HELP},
                                         {"raster", required_argument, 0, O_RASTER},
                                         {"no-axes", no_argument, 0, O_NOAXES},
                                         {"progress-every", required_argument, 0, O_PROGRESS},
                                         {"version", no_argument, 0, O_VERSION},
                                         {"xdmf", required_argument, 0, O_XDMF},
                                         {"force", no_argument, 0, O_FORCE},
                                         {0, 0, 0, 0}};

/* x264's presets (x264.h, x264_preset_names). */
static int check_preset(const char *v)
{
    static const char *const names[] = {"ultrafast", "superfast", "veryfast", "faster",
                                        "fast",      "medium",    "slow",     "slower",
                                        "veryslow",  "placebo"};
    for (size_t k = 0; k < sizeof names / sizeof names[0]; k++)
        if (!strcmp(v, names[k]))
            return 0;
    return -1;
}

/* One option; returns 0, 2 (bad), -1 (--help) or -3 (--version). */
static int take_option(args *a, int c, const char *v)
{
    double x, y;
    switch (c) {
    case 'o': a->out = v; return 0;
    case O_VIEW:
        a->nview = 1;
        return (a->views[0] = view_parse(v)) ? 0 : bad("unknown view '%s'", v);
    case O_LAYOUT: return parse_views(a, v) ? bad("bad --layout '%s'", v) : 0;
    case O_SIZE: {
        char tail;
        if (sscanf(v, "%dx%d%c", &a->w, &a->h, &tail) != 2 || a->w < 32 || a->h < 32 ||
            a->w > 8192 || a->h > 8192 || (a->w | a->h) & 1)
            return bad("bad --size '%s' (even WxH, 32..8192)", v);
        return 0;
    }
    case O_FPS: return parse_int(v, 1, 240, &a->fps) ? bad("bad --fps '%s' (1..240)", v) : 0;
    case O_CRF: return parse_int(v, 0, 51, &a->crf) ? bad("bad --crf '%s' (0..51)", v) : 0;
    case O_RANGE:
        if (a->nrange == MAX_VIEWS || parse_pair(v, ':', &x, &y) || !(y > x))
            return bad("bad --range '%s' (LO:HI with LO < HI)", v);
        a->range_lo[a->nrange] = x;
        a->range_hi[a->nrange++] = y;
        return 0;
    case O_PNG: a->pngdir = v; return 0;
    case O_STILL:
        a->has_still = 1;
        return cli_double(v, &a->still) ? bad("bad --still '%s'", v) : 0;
    case O_STROBE:
        a->has_strobe = 1;
        return cli_double(v, &a->strobe) || a->strobe < 0 || a->strobe >= 1
                   ? bad("bad --strobe '%s' (phase in [0,1))", v)
                   : 0;
    case O_EVERY: return parse_int(v, 1, 1000000, &a->every) ? bad("bad --every '%s'", v) : 0;
    case O_PHOTO: a->photo = v; return 0;
    case O_PSCALE:
        return cli_double(v, &a->photo_scale) || !(a->photo_scale > 0)
                   ? bad("bad --photo-scale '%s' (pixels per sigma > 0)", v)
                   : 0;
    case O_LIGHTS:
        return parse_int(v, 1, 64, &a->vo.lights) ? bad("bad --lights '%s' (1..64)", v) : 0;
    case O_ELEV:
        return cli_double(v, &a->vo.elevation) || !(a->vo.elevation > 0 && a->vo.elevation < 90)
                   ? bad("bad --elevation '%s' (0..90 degrees)", v)
                   : 0;
    case O_AZIM: return cli_double(v, &a->vo.azimuth) ? bad("bad --azimuth '%s'", v) : 0;
    case O_CMAP: {
        cmap probe;
        char e[128];
        a->cmap = v;
        return cmap_init(&probe, v, 0.0, 1.0, e, sizeof e)
                   ? bad("unknown --cmap '%s' (grey, coolwarm, heat)", v)
                   : 0;
    }
    case O_RASTER: {
        static const char *const names[] = {"auto", "gl", "cpu"};
        static const int kinds[] = {VIEW_RASTER_AUTO, VIEW_RASTER_GL, VIEW_RASTER_CPU};
        for (int k = 0; k < 3; k++)
            if (!strcmp(v, names[k])) {
                a->vo.raster = kinds[k];
                return 0;
            }
        return bad("unknown --raster '%s' (auto, gl, cpu)", v);
    }
    case O_WINDOW:
        return parse_pair(v, ':', &a->win0, &a->win1) || !(a->win1 > a->win0)
                   ? bad("bad --window '%s' (X0:X1)", v)
                   : 0;
    case O_PRESET:
        return check_preset(v) ? bad("unknown --preset '%s' (ultrafast, superfast, "
                                     "veryfast, faster, fast, medium, slow, slower, "
                                     "veryslow, placebo)",
                                     v)
                               : (a->preset = v, 0);
    case O_FORCE: a->force = 1; return 0;
    case O_QUIET: a->quiet = 1; return 0;
    case O_NOAXES: a->no_axes = 1; return 0;
    case O_PROGRESS:
        return cli_double(v, &a->progress_every) || a->progress_every < 0 || a->progress_every > 1e9
                   ? bad("bad --progress-every '%s' (seconds >= 0)", v)
                   : 0;
    case O_XDMF: a->xdmf = v; return 0;
    case O_HELP: return -1;
    case O_VERSION: return -3;
    default: return 2;
    }
}

static int check_args(const args *a)
{
    if (!a->in)
        return bad("%s", "no input file given");
    if (!a->out && !a->pngdir && !a->xdmf)
        return bad("%s", "give -o OUT.mp4, --png DIR or --xdmf FILE.xdmf");
    size_t lx = a->xdmf ? strlen(a->xdmf) : 0;
    if (a->xdmf && !(lx > 5 && !strcmp(a->xdmf + lx - 5, ".xdmf")) &&
        !(lx > 4 && !strcmp(a->xdmf + lx - 4, ".xmf")))
        return bad("--xdmf %s: the sidecar must end in .xdmf or .xmf", a->xdmf);
    size_t lo = a->out ? strlen(a->out) : 0;
    int png_out = lo > 4 && !strcmp(a->out + lo - 4, ".png");
    if (png_out && !a->has_still)
        return bad("-o %s: a .png output needs --still T", a->out);
    if (a->out && !png_out && !(lo > 4 && !strcmp(a->out + lo - 4, ".mp4")))
        return bad("-o %s: the output must end in .mp4 (or .png with --still)", a->out);
    if (a->out && outfile_same_file(a->in, a->out))
        return bad("-o %s: that is the input file; choose another name", a->out);
    char e[1024];
    if (a->out && outfile_check(a->out, a->force, e, sizeof e))
        return bad("%s", e);
    if ((a->photo != NULL) != (a->photo_scale > 0))
        return bad("%s", "--photo and --photo-scale go together");
    if (a->every > 1 && !a->has_strobe)
        return bad("%s", "--every needs --strobe PHASE");
    if (a->has_still && a->has_strobe)
        return bad("%s", "--still and --strobe exclude each other");
    if (a->nrange > 1 && a->nrange != a->nview)
        return bad("%s", "give one --range for every panel, or one for all");
    return 0;
}

static int parse_args(args *a, int argc, char **argv)
{
    memset(a, 0, sizeof *a);
    view_opts_default(&a->vo);
    a->fps = 25;
    a->crf = 20;
    a->every = 1;
    a->win0 = a->win1 = NAN;
    a->progress_every = PROGRESS_PLAIN_EVERY;
    int c, rc;
    cli_seen seen;
    while ((c = cli_getopt(argc, argv, ":o:", longopts, &seen)) != -1) {
        if (c == '?')
            return bad("unknown option '%s'", seen.typed);
        if (c == ':')
            return bad("option '%s' needs a value", seen.typed);
        if ((rc = take_option(a, c, optarg)) != 0)
            return rc;
    }
    if (optind < argc)
        a->in = argv[optind++];
    if (optind < argc)
        return bad("unexpected argument '%s'", argv[optind]);
    return check_args(a);
}

/* ---- frame selection */

static int push_frame(job *j, size_t t, size_t *cap)
{
    if (j->nsel == *cap) {
        size_t nc = *cap ? 2 * *cap : 256;
        size_t *p = realloc(j->sel, nc * sizeof *p);
        if (!p)
            return -1;
        j->sel = p;
        *cap = nc;
    }
    j->sel[j->nsel++] = t;
    return 0;
}

static double phase_dist(double a, double b)
{
    double d = fabs(a - b);
    d -= floor(d);
    return d > 0.5 ? 1.0 - d : d;
}

/* Strobe: in each drive cycle c = round(cycle - PHASE), the frame nearest
 * PHASE, kept when it is within half a frame spacing and (c - c0) % K == 0,
 * as a camera triggered once per K cycles at that phase would record. */
static int select_strobe(job *j, char *err, size_t errlen)
{
    const simfile_info *in = simfile_get_info(j->sf);
    if (!(in->has & SIMFILE_CYCLE) && !(in->geom.period > 0)) {
        snprintf(err, errlen, "%s: --strobe needs /observables/cycle (and phase)", in->path);
        return 2;
    }
    size_t cap = 0, best = 0;
    double bestd = INFINITY, first = NAN, last = NAN;
    long cur = 0, c0 = 0;
    int have = 0;
    for (size_t t = 0; t <= in->frames; t++) {
        simfile_frame fr;
        long c = 0;
        double d = INFINITY;
        if (t < in->frames) {
            if (simfile_read(j->sf, t, 0, &fr, err, errlen))
                return 1;
            double ph = isfinite(fr.phase) ? fr.phase : fr.cycle - floor(fr.cycle);
            c = lround(fr.cycle - j->a.strobe);
            d = phase_dist(ph, j->a.strobe);
            first = t == 0 ? fr.cycle : first;
            last = fr.cycle;
        }
        if (have && (t == in->frames || c != cur)) {
            size_t span = t < in->frames ? t : in->frames - 1; /* frames from first to last */
            double spacing = span > 0 ? (last - first) / (double)span : 1.0;
            if (bestd <= 0.5 * spacing + 1e-9 && (cur - c0) % j->a.every == 0 &&
                push_frame(j, best, &cap))
                goto nomem;
            have = 0;
        }
        if (t == in->frames)
            break;
        if (!have) {
            if (j->nsel == 0)
                c0 = c;
            cur = c;
            bestd = INFINITY;
            have = 1;
        }
        if (d < bestd) {
            bestd = d;
            best = t;
        }
    }
    return 0;
nomem:
    snprintf(err, errlen, "out of memory");
    return 1;
}

/* The frame nearest T. A T beyond the stored frames by more than one frame
 * interval is refused (2): the nearest frame would be the last one, a
 * picture of another time under the asked-for name. */
static int select_still(job *j, char *err, size_t errlen)
{
    const simfile_info *in = simfile_get_info(j->sf);
    size_t best = 0, cap = 0;
    double bestd = INFINITY, c0 = 0.0, c1 = 0.0;
    for (size_t t = 0; t < in->frames; t++) {
        simfile_frame fr;
        if (simfile_read(j->sf, t, 0, &fr, err, errlen))
            return 1;
        double c = isfinite(fr.cycle) ? fr.cycle : fr.time;
        if (t == 0)
            c0 = c;
        c1 = c;
        if (fabs(c - j->a.still) < bestd) {
            bestd = fabs(c - j->a.still);
            best = t;
        }
    }
    double gap = in->frames > 1 ? (c1 - c0) / (double)(in->frames - 1) : 0.0;
    if (in->frames == 0 || bestd > gap + 1e-9) {
        snprintf(err, errlen,
                 "%s: --still %g: the file holds cycles %g to %g (allowed: a time in that range)",
                 in->path, j->a.still, c0, c1);
        return 2;
    }
    return push_frame(j, best, &cap) ? 1 : 0;
}

static int select_frames(job *j, char *err, size_t errlen)
{
    const simfile_info *in = simfile_get_info(j->sf);
    size_t cap = 0;
    int rc = 0;
    if (j->a.has_strobe)
        rc = select_strobe(j, err, errlen);
    else if (j->a.has_still)
        rc = select_still(j, err, errlen);
    else
        for (size_t t = 0; t < in->frames && !rc; t++)
            rc = push_frame(j, t, &cap) ? 1 : 0;
    if (!rc && j->nsel == 0) {
        snprintf(err, errlen, "%s: no frame at phase %g", in->path, j->a.strobe);
        rc = 2;
    }
    return rc;
}

/* ---- views */

/* Default: the first of top, height, side, momentum, spacetime the file
 * serves; a 2-D layer (centres in the x-z plane) is seen from the side. */
static int default_view(const simfile *sf)
{
    char e[8];
    if (simfile_get_info(sf)->geom.dimension == 2 &&
        simfile_view_needs(sf, FIELDS_VIEW_SIDE, e, sizeof e))
        return FIELDS_VIEW_SIDE;
    for (int k = 0; k < 5; k++)
        if (simfile_view_needs(sf, 1 << k, e, sizeof e))
            return 1 << k;
    return FIELDS_VIEW_TOP;
}

static int make_views(job *j, char *err, size_t errlen)
{
    args *a = &j->a;
    if (a->nview == 0) {
        a->views[0] = default_view(j->sf);
        a->nview = 1;
    }
    for (int k = 0; k < a->nview; k++) {
        int src = simfile_view_needs(j->sf, a->views[k], err, errlen);
        if (!src)
            return 2;
        if (a->views[k] == FIELDS_VIEW_SIDE && a->vo.raster != VIEW_RASTER_CPU && !j->gl) {
            j->gl = glctx_create(64, 64, err, errlen);
            if (!j->gl)
                return 1;
        }
        view_opts o = a->vo;
        o.cmap = a->cmap;
        /* a still's time axis (spacetime) runs from the first frame to it */
        o.frames = a->has_still ? j->sel[0] + 1 : j->nsel;
        o.x0 = a->win0;
        o.x1 = a->win1;
        if (a->nrange) {
            int r = a->nrange == 1 ? 0 : k;
            o.has_range = 1;
            o.lo = a->range_lo[r];
            o.hi = a->range_hi[r];
        }
        j->views[k] =
            view_create(a->views[k], simfile_get_info(j->sf), src, &o, j->gl, err, errlen);
        if (!j->views[k])
            return 1;
    }
    return 0;
}

static int frame_source(const job *j)
{
    int what = 0;
    for (int k = 0; k < j->a.nview; k++)
        what |= view_source(j->views[k]);
    return what;
}

/* Range pass over up to SCAN_FRAMES of the selected frames, evenly spaced.
 * A still's space-time panel shows the frames from the first to the still:
 * its range is taken over those (also up to SCAN_FRAMES, evenly spaced). */
static int scan(job *j, char *err, size_t errlen)
{
    size_t n_st = j->a.has_still ? j->sel[0] + 1 : 0;
    size_t m = j->nsel < SCAN_FRAMES ? j->nsel : SCAN_FRAMES;
    size_t m_st = n_st < SCAN_FRAMES ? n_st : SCAN_FRAMES;
    int what = frame_source(j), what_st = 0;
    for (int k = 0; k < j->a.nview && n_st; k++)
        if (view_kind(j->views[k]) == FIELDS_VIEW_SPACETIME)
            what_st |= view_source(j->views[k]);
    progress *p = progress_create("granrender scan  ", j->a.quiet, j->a.progress_every);
    int rc = 0;
    for (size_t s = 0; s < m && !rc; s++) {
        size_t t = j->sel[m > 1 ? s * (j->nsel - 1) / (m - 1) : 0];
        simfile_frame fr;
        rc = simfile_read(j->sf, t, what, &fr, err, errlen);
        for (int k = 0; k < j->a.nview && !rc; k++)
            if (!what_st || view_kind(j->views[k]) != FIELDS_VIEW_SPACETIME)
                rc = view_scan(j->views[k], &fr, err, errlen);
        progress_update(p, (s + 1.0) / m, NULL);
    }
    for (size_t s = 0; what_st && s < m_st && !rc; s++) {
        size_t t = m_st > 1 ? s * (n_st - 1) / (m_st - 1) : 0;
        simfile_frame fr;
        rc = simfile_read(j->sf, t, what_st, &fr, err, errlen);
        for (int k = 0; k < j->a.nview && !rc; k++)
            if (view_kind(j->views[k]) == FIELDS_VIEW_SPACETIME)
                rc = view_scan(j->views[k], &fr, err, errlen);
    }
    progress_destroy(p);
    for (int k = 0; k < j->a.nview && !rc; k++)
        rc = view_fix_range(j->views[k], err, errlen);
    return rc ? 1 : 0;
}

/* ---- output */

static int open_outputs(job *j, char *err, size_t errlen)
{
    args *a = &j->a;
    if (a->photo) {
        j->photo = pngio_read(a->photo, err, errlen);
        if (!j->photo)
            return 2;
    }
    int w = a->w, h = a->h;
    if (!w)
        layout_default_size(j->views, a->nview, j->photo != NULL, !a->no_axes, &w, &h);
    j->lay =
        layout_create(w, h, j->views, a->nview, j->photo, a->photo_scale, !a->no_axes, err, errlen);
    if (!j->lay && !strstr(err, "out of memory")) { /* a frame too small for its panels */
        char e[512];
        snprintf(e, sizeof e, "%s", err);
        snprintf(err, errlen, "--size %dx%d: %s", w, h, e);
        return 2;
    }
    if (!j->lay)
        return 1;
    if (!a->quiet) {
        char s[256];
        layout_describe(j->lay, s, sizeof s);
        fprintf(stderr, "granrender: %s\n", s);
    }
    if (a->pngdir && mkdir(a->pngdir, 0777) && errno != EEXIST) {
        snprintf(err, errlen, "%s: cannot create directory: %s", a->pngdir, strerror(errno));
        return 1;
    }
    size_t lo = a->out ? strlen(a->out) : 0;
    if (a->out && !strcmp(a->out + lo - 4, ".mp4")) {
        mp4_opts mo = {.fps = a->fps,
                       .crf = a->crf,
                       .preset = a->preset,
                       .codec = NULL,
                       .no_clobber = !a->force};
        j->movie = mp4_open(a->out, w, h, &mo, err, errlen);
        if (!j->movie)
            return 1;
    }
    return 0;
}

/* The still, under a temporary name moved to -o when whole (outfile.h). */
static int write_still(job *j, const image *im, char *err, size_t errlen)
{
    outfile *o;
    if (outfile_begin(&o, j->a.out, j->a.force, err, errlen))
        return -1;
    int rc = pngio_write(outfile_tmp(o), im, err, errlen) || outfile_commit(o, err, errlen);
    outfile_end(o);
    return rc ? -1 : 0;
}

static int emit(job *j, size_t k, char *err, size_t errlen)
{
    const image *im = layout_image(j->lay);
    if (j->movie && mp4_write(j->movie, image_cpixels(im), image_stride(im), err, errlen))
        return -1;
    size_t lo = j->a.out ? strlen(j->a.out) : 0;
    if (j->a.out && !strcmp(j->a.out + lo - 4, ".png") && write_still(j, im, err, errlen))
        return -1;
    if (j->a.pngdir) {
        size_t len = strlen(j->a.pngdir) + 32;
        char *path = malloc(len);
        if (!path) {
            snprintf(err, errlen, "out of memory");
            return -1;
        }
        snprintf(path, len, "%s/frame_%06zu.png", j->a.pngdir, k);
        int rc = pngio_write(path, im, err, errlen);
        free(path);
        if (rc)
            return -1;
    }
    return 0;
}

/* A still with a spacetime panel: the frames before it fill the strip. */
static int still_history(job *j, char *err, size_t errlen)
{
    int what = 0;
    for (int k = 0; k < j->a.nview; k++)
        if (view_kind(j->views[k]) == FIELDS_VIEW_SPACETIME)
            what |= view_source(j->views[k]);
    for (size_t t = 0; what && t < j->sel[0]; t++) {
        simfile_frame fr;
        if (simfile_read(j->sf, t, what, &fr, err, errlen))
            return 1;
        for (int k = 0; k < j->a.nview; k++)
            if (view_accumulate(j->views[k], &fr, t, err, errlen))
                return 1;
        progress_update(j->prog, (t + 1.0) / (j->sel[0] + 1.0), "history");
    }
    return 0;
}

static int render_all(job *j, char *err, size_t errlen)
{
    int what = frame_source(j);
    const simfile_info *in = simfile_get_info(j->sf);
    j->prog = progress_create("granrender render", j->a.quiet, j->a.progress_every);
    if (j->a.has_still && still_history(j, err, errlen))
        return 1;
    for (size_t k = 0; k < j->nsel; k++) {
        simfile_frame fr;
        size_t tk = j->a.has_still ? j->sel[0] : k; /* position on the time axis */
        if (simfile_read(j->sf, j->sel[k], what, &fr, err, errlen) ||
            layout_draw(j->lay, in, &fr, tk, err, errlen) || emit(j, k, err, errlen))
            return 1;
        char extra[64];
        snprintf(extra, sizeof extra, "frame %zu/%zu", k + 1, j->nsel);
        progress_update(j->prog, (k + 1.0) / j->nsel, extra);
    }
    if (j->movie) {
        int rc = mp4_close(j->movie, err, errlen);
        j->movie = NULL;
        if (rc)
            return 1;
    }
    return 0;
}

static int run(job *j, char *err, size_t errlen)
{
    if (j->a.xdmf) {
        int rc = xdmf_write(j->a.in, j->a.xdmf, j->a.force, err, errlen);
        if (rc || (!j->a.out && !j->a.pngdir))
            return rc;
    }
    j->sf = simfile_open(j->a.in, err, errlen);
    if (!j->sf)
        return strstr(err, "no such file") ? 2 : 1;
    int rc = select_frames(j, err, errlen);
    if (!rc)
        rc = make_views(j, err, errlen);
    if (!rc)
        rc = scan(j, err, errlen);
    if (!rc)
        rc = open_outputs(j, err, errlen);
    if (!rc)
        rc = render_all(j, err, errlen);
    return rc;
}

/* Every resource of the job is released here, whatever failed. */
static void job_free(job *j)
{
    progress_destroy(j->prog);
    mp4_close(j->movie, NULL, 0);
    layout_destroy(j->lay);
    for (int k = 0; k < MAX_VIEWS; k++)
        view_destroy(j->views[k]);
    image_destroy(j->photo);
    glctx_destroy(j->gl);
    simfile_close(j->sf);
    free(j->sel);
}

int main(int argc, char **argv)
{
    job j;
    memset(&j, 0, sizeof j);
    int rc = parse_args(&j.a, argc, argv);
    if (rc == -3) {
        printf("granrender %s\n", GS_VERSION);
        return 0;
    }
    if (rc < 0) {
        fputs(usage, stdout);
        return 0;
    }
    if (rc)
        return rc;
    av_log_set_level(AV_LOG_ERROR); /* keep x264's banner out of the terminal */
    char err[1024] = "";
    rc = run(&j, err, sizeof err);
    if (rc)
        fprintf(stderr, "granrender: %s\n", err[0] ? err : "failed");
    else if (!j.a.quiet && (j.a.out || j.a.pngdir))
        fprintf(stderr, "granrender: %zu frame%s -> %s\n", j.nsel, j.nsel == 1 ? "" : "s",
                j.a.out ? j.a.out : j.a.pngdir);
    else if (!j.a.quiet)
        fprintf(stderr, "granrender: %s -> %s\n", j.a.in, j.a.xdmf);
    job_free(&j);
    return rc;
}
