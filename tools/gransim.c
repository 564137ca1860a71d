/* gransim: run a scene and write sim.h5, or render a movie while it runs.
 *
 *   gransim [SCENE] [-o sim.h5] [--set section.key=value]... [--force] [--quiet]
 *   gransim [SCENE] [--set section.key=value]... --check   (validate only)
 *   gransim [SCENE] --movie movie.mp4 [--view V | --layout V1,V2] [--size WxH]
 *           [--fps N] [--crf N] [--range LO:HI]...     (in-situ: no sim.h5 unless -o)
 *   gransim [SCENE] --save-bed BED.h5     ([run] common_bed = 2: settle, save, stop)
 *   gransim [SCENE] --bed BED.h5 [...]    (the drive from that bed, as from its own
 *                                          settling, bit for bit; engine/bed.h)
 *
 * The store holds what the scene's [output] store and views ask for: the
 * particle series of `store`, and for each view only its fields (computed
 * by engine/fields.c): a height grid, a slab of grains, a space-time strip.
 * The in-situ movie uses the render library (built with -Drender=true,
 * GS_HAVE_RENDER) on the frames the engine hands over, with no store at all.
 *
 * Exit codes: 0 done, 1 the run failed, 2 bad input (arguments or scene). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "bed.h"
#include "checkpoint.h"
#include "fields.h"
#include "geom.h"
#include "cli.h"
#include "h5store.h"
#include "outfile.h"
#include "progress.h"
#include "resume.h"
#include "runstore.h"
#include "scene.h"
#include "sim.h"
#include "wallclock.h"

#ifdef GS_HAVE_RENDER
#include <libavutil/log.h>

#include "insitu.h"
#endif

#ifndef GS_SOURCE_ROOT
#define GS_SOURCE_ROOT "."
#endif
#ifndef GS_DATADIR
#define GS_DATADIR "/usr/local/share/gransim"
#endif
#ifndef GS_DATADIR_REL
#define GS_DATADIR_REL "../share/gransim"
#endif
#ifndef GS_BUILD_DIR
#define GS_BUILD_DIR "."
#endif

#define MAX_SETS   128
#define MAX_PANELS 4

typedef struct opts {
    const char *scene;
    const char *out;
    const char *sets[MAX_SETS];
    int nset;
    int force, quiet, check;
    const char *resume;    /* --resume FILE: continue a cut-short run */
    const char *save_bed;  /* --save-bed BED: settle, save the bed, stop */
    const char *bed;       /* --bed BED: start the drive from a saved bed */
    int bed_keys;          /* --bed-keys: print the scene's bed keys */
    double progress_every; /* plain progress lines: at most one per this many s */
    /* in-situ movie */
    const char *movie;
    int views[MAX_PANELS], nview;
    int w, h, fps, crf;
    double lo[MAX_PANELS], hi[MAX_PANELS];
    int nrange;
    int no_axes;
} opts;

/* --help: one screen (at most 24 lines) of the most used options. */
static void usage(FILE *f)
{
    fputs("usage: gransim [SCENE] [-o FILE] [--set SECTION.KEY=VALUE]... [--force]\n"
          "       gransim [SCENE] --movie FILE.mp4 [--view V | --layout V1,V2] [options]\n"
          "\n"
          "Simulates a vertically shaken granular layer (event-driven, inelastic\n"
          "frictional hard spheres), writes the run in H5MD (docs/FORMAT.md). No SCENE:\n"
          "the default scene (share/gransim/scenes/, or assets/scenes/ in the source).\n"
          "\n"
          "  -o FILE             output (default: the scene's [output] file)\n"
          "  --set S.K=V         override a scene key, e.g. --set drive.gamma=6.5\n"
          "  --force             overwrite an existing output file or movie\n"
          "  --quiet             no progress and no summary\n"
          "  --progress-every S  no terminal: 5 % progress lines, one per S s at most (60)\n"
          "  --check             validate the scene and options, write nothing, exit 0\n"
          "  --resume FILE       continue the run killed while writing FILE (or FILE.part)\n"
          "  --save-bed B, --bed B  settle and save the bed B, or run from it (SWEEP.md)\n"
          "  --movie FILE.mp4    render a movie while the run simulates (no sim.h5 unless\n"
          "                      -o); --view, --layout, --size, --fps, --crf, --range,\n"
          "                      --no-axes as granrender's (docs/RENDER.md)\n"
          "  --keys | --version | --help   scene keys, defaults | version | this text\n"
          "\n"
          "Most used keys: [drive] gamma, fstar; [layer] lx, ly, depth, seed; [run]\n"
          "cycles; [output] views (top,height,side,...) and store (none, positions,...):\n"
          "what is stored. Every key: gransim --keys, and the README's \"Scene keys\".\n"

          "Exit codes: 0 done, 1 the run failed, 2 bad arguments or scene.\n",
          f);
}

/* --keys: every scene key (INI sections), with its default, meaning and type. */
static void keys(FILE *f)
{
    fprintf(f, "Scene keys (INI sections), with defaults:\n");
    int n = scene_key_count();
    const char *sec = "";
    for (int i = 0; i < n; i++) {
        scene_key k;
        scene_key_get(i, &k);
        if (strcmp(sec, k.section)) {
            fprintf(f, "  [%s]\n", k.section);
            sec = k.section;
        }
        fprintf(f, "    %-18s = %-12s %s (%s)\n", k.key, k.def[0] ? k.def : "\"\"", k.help, k.type);
    }
}

static int parse_views(opts *o, const char *opt, const char *list)
{
    char buf[256];
    snprintf(buf, sizeof buf, "%s", list);
    o->nview = 0;
    for (char *tok = strtok(buf, ","); tok; tok = strtok(NULL, ",")) {
        const fields_view *r = fields_view_named(tok);
        int v = r ? r->bit : 0;
        if (!v || o->nview == MAX_PANELS || (!strcmp(opt, "--view") && o->nview == 1)) {
            fprintf(stderr, "gransim: %s %s: %s (top, height, side, momentum, spacetime%s)\n", opt,
                    list, v ? "too many views" : "unknown view",
                    strcmp(opt, "--view") ? "; up to 4" : "");
            return 2;
        }
        o->views[o->nview++] = v;
    }
    if (!o->nview) {
        fprintf(stderr, "gransim: %s needs a view name\n", opt);
        return 2;
    }
    return 0;
}

static int parse_int_opt(const char *opt, const char *v, long lo, long hi, int *out)
{
    char *end;
    long x = strtol(v, &end, 10);
    if (end == v || *end || x < lo || x > hi) {
        fprintf(stderr, "gransim: %s %s: expected an integer in %ld..%ld\n", opt, v, lo, hi);
        return 2;
    }
    *out = (int)x;
    return 0;
}

/* One movie option (a: its long name) with its value; returns 0 or 2. */
static int movie_option(opts *o, const char *a, const char *v)
{
    if (!strcmp(a, "--movie")) {
        size_t l = strlen(v);
        if (l < 5 || strcmp(v + l - 4, ".mp4")) {
            fprintf(stderr, "gransim: --movie %s: the movie file must end in .mp4\n", v);
            return 2;
        }
        o->movie = v;
        return 0;
    }
    if (!strcmp(a, "--view") || !strcmp(a, "--layout"))
        return parse_views(o, a, v);
    if (!strcmp(a, "--size")) {
        char tail;
        if (sscanf(v, "%dx%d%c", &o->w, &o->h, &tail) != 2 || o->w < 32 || o->h < 32 ||
            o->w > 8192 || o->h > 8192 || (o->w | o->h) & 1) {
            fprintf(stderr, "gransim: --size %s: expected WxH, even, 32..8192\n", v);
            return 2;
        }
        return 0;
    }
    if (!strcmp(a, "--fps"))
        return parse_int_opt(a, v, 1, 240, &o->fps);
    if (!strcmp(a, "--crf"))
        return parse_int_opt(a, v, 0, 51, &o->crf);
    if (!strcmp(a, "--range")) {
        char *end;
        double lo = strtod(v, &end), hi = NAN;
        if (*end == ':')
            hi = strtod(end + 1, &end);
        if (o->nrange == MAX_PANELS || *end || !isfinite(lo) || !isfinite(hi) || !(hi > lo)) {
            fprintf(stderr, "gransim: --range %s: expected LO:HI with LO < HI, at most %d\n", v,
                    MAX_PANELS);
            return 2;
        }
        o->lo[o->nrange] = lo;
        o->hi[o->nrange++] = hi;
        return 0;
    }
    return 2;
}

static int check_movie_args(const opts *o)
{
    if (!o->movie && (o->nview || o->w || o->fps || o->crf >= 0 || o->nrange || o->no_axes)) {
        fprintf(stderr, "gransim: --view, --layout, --size, --fps, --crf, --range and --no-axes "
                        "go with --movie FILE.mp4\n");
        return 2;
    }
    if (o->nrange > 1 && o->nview && o->nrange != o->nview) {
        fprintf(stderr, "gransim: give one --range for every panel, or one for all\n");
        return 2;
    }
    return 0;
}

/* The options, one row each (a new option: a row here and a case in
 * take_option). The movie options are movie_option's, under their names. */
enum {
    O_HELP = 'h',
    O_QUIET = 'q',
    O_OUT = 'o',
    O_KEYS = 256,
    O_VERSION,
    O_PROGRESS,
    O_SET,
    O_NOAXES,
    O_FORCE,
    O_CHECK,
    O_MOVIE,
    O_RESUME,
    O_SAVEBED,
    O_BED,
    O_BEDKEYS
};
static const struct option longopts[] = {
    {"help", no_argument, NULL, O_HELP},
    {"keys", no_argument, NULL, O_KEYS},
    {"version", no_argument, NULL, O_VERSION},
    {"progress-every", required_argument, NULL, O_PROGRESS},
    {"output", required_argument, NULL, O_OUT},
    {"set", required_argument, NULL, O_SET},
    {"no-axes", no_argument, NULL, O_NOAXES},
    {"force", no_argument, NULL, O_FORCE},
    {"check", no_argument, NULL, O_CHECK},
    {"quiet", no_argument, NULL, O_QUIET},
    {"movie", required_argument, NULL, O_MOVIE},
    {"view", required_argument, NULL, O_MOVIE},
    {"layout", required_argument, NULL, O_MOVIE},
    {"size", required_argument, NULL, O_MOVIE},
    {"fps", required_argument, NULL, O_MOVIE},
    {"crf", required_argument, NULL, O_MOVIE},
    {"range", required_argument, NULL, O_MOVIE},
    {"resume", required_argument, NULL, O_RESUME},
    {"save-bed", required_argument, NULL, O_SAVEBED},
    {"bed", required_argument, NULL, O_BED},
    {"bed-keys", no_argument, NULL, O_BEDKEYS},
    {NULL, 0, NULL, 0},
};

/* The message for option c given without its value (typed as given); 2. */
static int missing_value(int c, const char *typed)
{
    if (c == O_PROGRESS)
        fprintf(stderr, "gransim: --progress-every (missing): expected seconds >= 0\n");
    else if (c == O_OUT)
        fprintf(stderr, "gransim: %s needs a file name\n", typed);
    else if (c == O_SET)
        fprintf(stderr, "gransim: --set needs section.key=value\n");
    else if (c == O_RESUME)
        fprintf(stderr, "gransim: --resume needs the run's file (sim.h5 or sim.h5.PID-K.part)\n");
    else if (c == O_SAVEBED || c == O_BED)
        fprintf(stderr, "gransim: %s needs the bed's file (e.g. bed.h5)\n", typed);
    else
        fprintf(stderr, "gransim: %s needs a value\n", typed);
    return 2;
}

/* One option c (name: "--" and its long name) with its value v; returns 0,
 * 2 after the message, or exits for --help, --keys and --version. */
static int take_option(opts *o, int c, const char *name, const char *v)
{
    switch (c) {
    case O_HELP: usage(stdout); exit(0);
    case O_KEYS: keys(stdout); exit(0);
    case O_VERSION: printf("gransim %s\n", GS_VERSION); exit(0);
    case O_PROGRESS: {
        double x;
        if (cli_double(v, &x) || !(x >= 0.0) || x > 1e9) {
            fprintf(stderr, "gransim: --progress-every %s: expected seconds >= 0\n", v);
            return 2;
        }
        o->progress_every = x;
        return 0;
    }
    case O_OUT: o->out = v; return 0;
    case O_RESUME: o->resume = v; return 0;
    case O_SAVEBED: o->save_bed = v; return 0;
    case O_BED: o->bed = v; return 0;
    case O_BEDKEYS: o->bed_keys = 1; return 0;
    case O_SET:
        if (o->nset == MAX_SETS) {
            fprintf(stderr, "gransim: more than %d --set options\n", MAX_SETS);
            return 2;
        }
        o->sets[o->nset++] = v;
        return 0;
    case O_NOAXES: o->no_axes = 1; return 0;
    case O_FORCE: o->force = 1; return 0;
    case O_CHECK: o->check = 1; return 0;
    case O_QUIET: o->quiet = 1; return 0;
    default: return movie_option(o, name, v);
    }
}

static int parse_args(int argc, char **argv, opts *o)
{
    o->crf = -1;
    cli_seen seen;
    int c;
    while ((c = cli_getopt(argc, argv, ":hqo:", longopts, &seen)) != -1) {
        if (c == '?') {
            fprintf(stderr, "gransim: unknown option %s (gransim --help lists them)\n", seen.typed);
            return 2;
        }
        if (c == ':')
            return missing_value(optopt, seen.typed);
        int rc = take_option(o, c, seen.name, optarg);
        if (rc)
            return rc;
    }
    if (optind < argc)
        o->scene = argv[optind++];
    if (optind < argc) {
        fprintf(stderr, "gransim: one scene file only (got %s and %s)\n", o->scene, argv[optind]);
        return 2;
    }
    if (o->resume && (o->scene || o->out || o->nset || o->force || o->check || o->movie ||
                      o->save_bed || o->bed || o->bed_keys)) {
        fprintf(stderr, "gransim: --resume takes no SCENE, -o, --set, --force, --check, --movie, "
                        "--save-bed, --bed or --bed-keys (the run's scene, name and state are in "
                        "its file)\n");
        return 2;
    }
    if (o->save_bed && (o->out || o->movie || o->bed)) {
        fprintf(stderr, "gransim: --save-bed writes the bed alone: no -o, --movie or --bed (run "
                        "from the bed with --bed)\n");
        return 2;
    }
    return check_movie_args(o);
}

/* The default scene: the source tree's when this is the executable in the
 * build directory; installed, <exe>/../share/gransim/scenes (found from
 * /proc/self/exe, so a DESTDIR or moved tree works), else the configured
 * data directory. `buf` holds the path found (or the first candidate). */
static const char *default_scene(char *buf, size_t len)
{
    static const char rel[] = "/scenes/default.ini";
    char exe[4096], dir[4096 + 64];
    ssize_t k = readlink("/proc/self/exe", exe, sizeof exe - 1);
    exe[k > 0 ? k : 0] = '\0';
    char *slash = strrchr(exe, '/');
    if (slash)
        *slash = '\0';
    char *real = k > 0 ? realpath(exe, NULL) : NULL;
    char *build = realpath(GS_BUILD_DIR, NULL);
    int in_build = real && build && !strcmp(real, build);
    free(real);
    free(build);
    if (in_build)
        snprintf(dir, sizeof dir, "%s/assets", GS_SOURCE_ROOT);
    else if (k > 0 && GS_DATADIR_REL[0])
        snprintf(dir, sizeof dir, "%s/%s", exe, GS_DATADIR_REL);
    else
        snprintf(dir, sizeof dir, "%s", GS_DATADIR);
    snprintf(buf, len, "%s%s", dir, rel);
    if (!in_build && access(buf, R_OK) != 0) {
        char alt[4096 + 64];
        snprintf(alt, sizeof alt, "%s%s", GS_DATADIR, rel);
        if (access(alt, R_OK) == 0)
            snprintf(buf, len, "%s", alt);
    }
    return buf;
}

typedef struct runstate {
    h5s *store; /* NULL: no file (in-situ movie only) */
    viewstore vs;
#ifdef GS_HAVE_RENDER
    insitu *movie;
#endif
    double movie_wall; /* seconds spent drawing and encoding */
    double movie_cpu;  /* CPU seconds of those calls (all threads) */
    progress *bar;
    double cycles;
    double wall0;
    double settle; /* cycles settled by this process: 0 from a bed (--bed) */
    uint64_t col0; /* collisions before it started (a bed's settling) */
} runstate;

#ifdef GS_HAVE_RENDER
static int movie_frame(runstate *rs, const sim_frame *fr, char *err, size_t errlen)
{
    simfile_frame mf = {.index = (size_t)fr->index,
                        .time = fr->time,
                        .cycle = fr->cycle,
                        .phase = fr->phase,
                        .gamma = fr->gamma,
                        .plate_z = fr->plate_z,
                        .n = fr->n,
                        .pos = fr->pos,
                        .vel = fr->vel};
    double t0 = wallclock_s();
    clock_t c0 = clock();
    int rc = insitu_frame(rs->movie, &mf, err, errlen);
    rs->movie_cpu += (double)(clock() - c0) / CLOCKS_PER_SEC;
    rs->movie_wall += wallclock_s() - t0;
    return rc ? 1 : 0;
}
#endif

static int on_frame(void *user, const sim_frame *fr, char *err, size_t errlen)
{
    runstate *rs = user;
    if (rs->store && rs->vs.f && runstore_fields(rs->store, &rs->vs, fr, err, errlen))
        return 1;
    if (rs->store && h5s_write_frame(rs->store, fr, err, errlen))
        return 1;
#ifdef GS_HAVE_RENDER
    if (rs->movie && movie_frame(rs, fr, err, errlen))
        return 1;
#endif
    return 0;
}

static void on_progress(void *user, double done, double cycles, const sim_counters *c)
{
    runstate *rs = user;
    double el = wallclock_s() - rs->wall0;
    char extra[96];
    snprintf(extra, sizeof extra, "cycle %.1f/%g  %.2g collisions/s", cycles < 0 ? 0.0 : cycles,
             rs->cycles, el > 0 ? (double)(c->pair + c->plate + c->wall) / el : 0.0);
    progress_update(rs->bar, done, extra);
}

#ifdef GS_HAVE_RENDER
/* The movie's panels: --view / --layout, else the scene's views, else side
 * for a 2-D layer and top otherwise. */
static void movie_views(const opts *o, const scene *sc, insitu_opts *io)
{
    io->nview = 0;
    for (int k = 0; k < o->nview; k++)
        io->views[io->nview++] = o->views[k];
    for (int k = 0; k < 5 && !io->nview; k++)
        if (sc->views & (1 << k))
            io->views[io->nview++] = 1 << k;
    if (!io->nview)
        io->views[io->nview++] = sc->dimension == 2 ? FIELDS_VIEW_SIDE : FIELDS_VIEW_TOP;
}

static int open_movie(runstate *rs, const opts *o, const scene *sc, size_t n, char *err,
                      size_t errlen)
{
    if (sc->geometry == SCENE_HARDSPHERE) {
        snprintf(err, errlen, "--movie: a hardsphere scene has no plate and no layer to view");
        return 2;
    }
    layer_geom g;
    geom_from_scene(sc, &g);
    insitu_opts io;
    insitu_opts_default(&io);
    io.path = o->movie;
    movie_views(o, sc, &io);
    if (o->nrange > 1 && o->nrange != io.nview) {
        snprintf(err, errlen,
                 "--range given %d times for %d panels: give one for every panel, "
                 "or one for all",
                 o->nrange, io.nview);
        return 2;
    }
    io.w = o->w;
    io.h = o->h;
    if (o->fps)
        io.mp4.fps = o->fps;
    if (o->crf >= 0)
        io.mp4.crf = o->crf;
    io.mp4.no_clobber = !o->force;
    io.nrange = o->nrange;
    io.no_axes = o->no_axes;
    memcpy(io.lo, o->lo, sizeof io.lo);
    memcpy(io.hi, o->hi, sizeof io.hi);
    /* frames the engine will emit (sim_run: t = phase T + k T / fpc up to the end) */
    io.frames = (size_t)floor((sc->cycles - sc->phase) * sc->frames_per_cycle + 1e-9) + 1;
    av_log_set_level(AV_LOG_ERROR); /* keep x264's banner out of the terminal */
    rs->movie = insitu_create(&g, n, &io, err, errlen);
    /* a --size too small for the panels, an existing movie: bad input */
    if (!rs->movie && (strstr(err, "too small") || strstr(err, "exists")))
        return 2;
    return rs->movie ? 0 : 1;
}
#endif

/* What the store holds, for the summary: "views side", "views top,height and
 * positions", "positions,velocities,angular_velocities", "the per-frame
 * scalars only". */
static void stored_what(const scene *sc, char *out, size_t outlen)
{
    static const char *const store_names[] = {"positions", "velocities", "angular_velocities"};
    size_t len = 0;
    out[0] = '\0';
    for (int k = 0, first = 1; k < FIELDS_NVIEW; k++)
        if (sc->views & fields_view_at(k)->bit) {
            len += (size_t)snprintf(out + len, outlen - len, "%s%s", first ? "views " : ",",
                                    fields_view_at(k)->name);
            first = 0;
        }
    for (int k = 0, first = 1; k < 3 && len < outlen; k++)
        if (sc->store & (1 << k)) {
            len += (size_t)snprintf(out + len, outlen - len, "%s%s",
                                    first ? (len ? " and " : "") : ",", store_names[k]);
            first = 0;
        }
    if (!out[0])
        snprintf(out, outlen, "the per-frame scalars only");
}

/* "stored X MB for WHAT; all particles would be Y MB (Z x as much)": all
 * particles = positions, velocities and angular velocities of every grain at
 * every frame (float32 [n][3] each, one clock), beside the same per-frame
 * scalars. Z = Y / X reads at every size: 24 x as much, 1 x as much (the store
 * is all particles), 0.8 x as much (particles and a slab of them too). */
static void bytes_summary(const h5s *h, const scene *sc, size_t n, char *out, size_t outlen)
{
    h5s_usage u;
    h5s_usage_get(h, &u);
    double T = (double)h5s_frames(h);
    double all = (double)u.other +
                 T * ((double)n * 3.0 * 3.0 * sizeof(float) + sizeof(int64_t) + sizeof(double));
    char what[160];
    stored_what(sc, what, sizeof what);
    snprintf(out, outlen, "stored %.4g MB for %s; all particles would be %.4g MB (%.3g x as much)",
             1e-6 * (double)u.total, what, 1e-6 * all, u.total ? all / (double)u.total : 0.0);
}

static void summary(const runstate *rs, const scene *sc, const char *out, size_t n,
                    const sim_counters *c, double cpu, int64_t frames)
{
    uint64_t col = c->pair + c->plate + c->wall - rs->col0; /* this process's */
    double cyc = sc->cycles + rs->settle;
    char bytes[320] = "", movie[160] = "";
    if (rs->store)
        bytes_summary(rs->store, sc, n, bytes, sizeof bytes);
    else
        snprintf(bytes, sizeof bytes, "nothing stored (give -o FILE to store the run too)");
#ifdef GS_HAVE_RENDER
    if (rs->movie) {
        int w, h;
        insitu_size(rs->movie, &w, &h);
        int64_t mf = insitu_frames(rs->movie);
        snprintf(movie, sizeof movie, "; movie %dx%d, %lld frames, %.3g frames/s drawn+encoded", w,
                 h, (long long)mf, rs->movie_wall > 0 ? (double)mf / rs->movie_wall : 0.0);
    }
#endif
    fprintf(stderr,
            "gransim: %s: %zu grains, %g cycles, %lld frames; %llu collisions "
            "(%.3g per grain per cycle), %.3g collisions per CPU-second, %.3g CPU-s per cycle; "
            "rest rule %llu, TC elastic %llu%s\n",
            out, n, sc->cycles, (long long)frames, (unsigned long long)col,
            (double)col / (double)n / cyc, cpu > 0 ? (double)col / cpu : 0.0, cpu / cyc,
            (unsigned long long)c->rest, (unsigned long long)c->tc_elastic, movie);
    fprintf(stderr, "gransim: %s: %s\n", out, bytes);
    if (rs->vs.dropped_max)
        fprintf(stderr,
                "gransim: %s: the side-view slab overflowed: up to %zu grains of the slab "
                "left out of a frame (slab rows are 1.5 x the first frame's count)\n",
                out, rs->vs.dropped_max);
}

/* Release everything the run opened (h5s_finish marks an unfinished file
 * and says how many frames the file at the path keeps: *kept). */
static int finish(runstate *rs, int ok, int64_t *kept, char *err, size_t errlen)
{
    int bad = 0;
#ifdef GS_HAVE_RENDER
    if (rs->movie && ok && insitu_close(rs->movie, err, errlen))
        bad = 1;
    insitu_destroy(rs->movie);
    rs->movie = NULL;
#endif
    if (rs->store && h5s_finish(rs->store, ok && !bad, kept, bad ? NULL : err, errlen))
        bad = 1;
    rs->store = NULL;
    fields_destroy(rs->vs.f);
    rs->vs.f = NULL;
    return bad;
}

/* What a failed run leaves, appended to its message: the store keeps the
 * frames read back from it (h5s_finish), and one without any is removed. */
static void kept_note(const char *store, int64_t frames, const char *movie, char *err,
                      size_t errlen)
{
    size_t l = strlen(err);
    if (store && frames == 0)
        snprintf(err + l, errlen - l, " (%s not kept: no complete frame readable%s%s)", store,
                 movie ? ", nor the movie " : "", movie ? movie : "");
    else if (store)
        snprintf(err + l, errlen - l, " (%s keeps %lld completed frames%s%s%s)", store,
                 (long long)frames, movie ? "; the movie " : "", movie ? movie : "",
                 movie ? " is not kept" : "");
    else if (movie)
        snprintf(err + l, errlen - l, " (the movie %s is not kept)", movie);
}

/* Run the opened run to its end and close it: 0, 1 (failed) or 2. */
static int run(runstate *rs, sim *s, const scene *sc, const opts *o, const char *out)
{
    char err[1024];
    int rc;
    rs->bar = progress_create("gransim", o->quiet, o->progress_every);
    clock_t c0 = clock();
    rc = sim_run(s, on_frame, rs, on_progress, rs, err, sizeof err);
    /* the simulation's own CPU time: without the movie's drawing and encoding
     * (x264's lookahead threads run on after each call: approximate) */
    double cpu = (double)(clock() - c0) / CLOCKS_PER_SEC - rs->movie_cpu;
    progress_destroy(rs->bar);
    int64_t frames = rs->store ? h5s_frames(rs->store) : 0;
#ifdef GS_HAVE_RENDER
    if (!rs->store && rs->movie)
        frames = insitu_frames(rs->movie);
#endif
    const char *name = out ? out : o->movie;
    if (rc) {
        int store = rs->store != NULL;
        /* another run took the path meanwhile: refused, as at the start */
        int refused = store && h5s_refused(rs->store);
        int64_t kept = frames;
        finish(rs, 0, store ? &kept : NULL, NULL, 0);
        if (!refused)
            kept_note(store ? out : NULL, kept, o->movie, err, sizeof err);
        fprintf(stderr, "gransim: %s\n", err);
        return refused ? 2 : 1;
    }
    if (!o->quiet)
        summary(rs, sc, name, sim_count(s), sim_get_counters(s), cpu, frames);
    int64_t kept = frames;
    if (finish(rs, 1, &kept, err, sizeof err)) {
        if (out)
            kept_note(out, kept, NULL, err, sizeof err);
        fprintf(stderr, "gransim: %s\n", err);
        return 1;
    }
    return 0;
}

/* The run's scene from its stored text. Its last "; --set" lines are the
 * overrides it ran with, unless the scene file itself ended in such
 * comments: the count whose scene has the checkpoint's hash is taken. */
static int stored_scene(scene *sc, const char *file, const resume_info *ri, char *err,
                        size_t errlen)
{
    int rc = 2;
    for (int k = scene_stored_sets(ri->scene); k >= 0; k--) {
        rc = scene_load_stored(sc, file, ri->scene, k, err, errlen);
        if (!ri->has_hash || (!rc && ckpt_scene_hash(sc) == ri->hash))
            return rc;
    }
    return rc; /* no count fits: ckpt_open says the scene does not match */
}

/* Open the run --resume continues: the cut-short store reopened with the
 * engine's state read back from its checkpoint, or, for a .part killed
 * before its first frame (nothing to continue), a new store for the same
 * scene, the old .part held (*old) until the new one's header is written,
 * then removed. */
static int resume_open(runstate *rs, sim *s, const scene *sc, const char *file, const char *path,
                       int64_t frames, outfile **old, char *err, size_t errlen)
{
    int rc;
    if (frames == 0) {
        rc = outfile_adopt(old, file, path, err, errlen);
        if (!rc)
            rc = runstore_open(&rs->store, &rs->vs, sc, path, 0, sim_count(s), err, errlen);
        /* the new .part holds the same scene (its header is on disk): one
         * file to resume from at any moment, not two */
        if (!rc)
            outfile_unlink(*old);
    } else {
        rc = runstore_reopen(&rs->store, &rs->vs, sc, file, path, sim_count(s), err, errlen);
    }
    return rc ? rc : runstore_checkpoint(rs->store, s, frames > 0, path, err, errlen);
}

/* gransim --resume ARG (resume.h): carry the run on to its scene's end. */
static int resume(const opts *o)
{
    char *file, *path, err[1024];
    int rc = resume_find(o->resume, &file, &path, err, sizeof err);
    resume_info ri = {0};
    /* a live run's file is refused before HDF5 reads it half-written */
    if (!rc)
        rc = outfile_check(file, 1, err, sizeof err);
    /* a .part finishes under NAME, which nothing may hold (the no-replace
     * move at its next frame would refuse it then, after the work) */
    if (!rc && strcmp(file, path) && access(path, F_OK) == 0) {
        snprintf(err, sizeof err,
                 "%s: %s exists, so the run cannot finish under that name; "
                 "move one of the two away",
                 file, path);
        rc = 2;
    }
    if (!rc)
        rc = resume_probe(file, &ri, err, sizeof err);
    if (!rc && ri.complete) {
        snprintf(err, sizeof err,
                 "%s: the run is complete (status \"complete\"); nothing to resume", file);
        rc = 2;
    }
    static scene sc; /* 64 kB of scene text: keep it off the stack */
    if (!rc)
        rc = stored_scene(&sc, file, &ri, err, sizeof err);
    sim *s = rc ? NULL : sim_create(&sc, err, sizeof err);
    if (!rc && !s)
        rc = 2;
    runstate rs = {.cycles = sc.cycles, .wall0 = wallclock_s(), .settle = sc.settle_cycles};
    outfile *old = NULL;
    if (!rc && (rc = resume_open(&rs, s, &sc, file, path, ri.frames, &old, err, sizeof err)))
        finish(&rs, 0, NULL, NULL, 0);
    if (rc)
        fprintf(stderr, "gransim: %s\n", err);
    else
        rc = run(&rs, s, &sc, o, path);
    outfile_end(old);
    sim_destroy(s);
    resume_info_free(&ri);
    free(file);
    free(path);
    return rc;
}

static void on_settle(void *user, double done, double cycles, const sim_counters *c)
{
    (void)cycles;
    (void)c;
    progress_update(user, done, "settling the bed");
}

/* gransim SCENE --save-bed BED: settle, write the bed (engine/bed.h), stop. */
static int save_bed(const opts *o, const scene *sc)
{
    char err[1024];
    int rc = bed_allowed(sc, "--save-bed", err, sizeof err);
    if (!rc && !o->check && !o->force && access(o->save_bed, F_OK) == 0) {
        snprintf(err, sizeof err, "%s exists; choose another --save-bed or pass --force",
                 o->save_bed);
        rc = 2;
    }
    if (!rc && !o->check)
        rc = outfile_check(o->save_bed, o->force, err, sizeof err);
    sim *s = rc ? NULL : sim_create(sc, err, sizeof err);
    if (!rc && !s)
        rc = 2;
    if (rc || o->check) {
        if (rc)
            fprintf(stderr, "gransim: %s\n", err);
        sim_destroy(s);
        return rc;
    }
    progress *bar = progress_create("gransim", o->quiet, o->progress_every);
    clock_t c0 = clock();
    rc = sim_settle(s, on_settle, bar, err, sizeof err);
    double cpu = (double)(clock() - c0) / CLOCKS_PER_SEC;
    progress_destroy(bar);
    if (!rc)
        rc = bed_save(o->save_bed, o->force, s, sc, err, sizeof err);
    if (rc) {
        fprintf(stderr, "gransim: %s\n", err);
    } else if (!o->quiet) {
        const sim_counters *c = sim_get_counters(s);
        fprintf(stderr,
                "gransim: %s: a bed of %zu grains, settled over %g cycles in %.3g CPU-s (%llu "
                "collisions); run from it with --bed %s\n",
                o->save_bed, sim_count(s), sc->settle_cycles, cpu,
                (unsigned long long)(c->pair + c->plate + c->wall), o->save_bed);
    }
    sim_destroy(s);
    return rc;
}

/* gransim SCENE --bed-keys: the keys a bed is made for, with their values
 * (gransweep --reuse-bed names its beds by them). */
static int print_bed_keys(const scene *sc)
{
    char err[1024];
    if (bed_allowed(sc, "--bed-keys", err, sizeof err)) {
        fprintf(stderr, "gransim: %s\n", err);
        return 2;
    }
    static char text[SCENE_MAX_KEYS * (2 * SCENE_STR + 64)];
    bed_keys_text(sc, text, sizeof text);
    fputs(text, stdout);
    return 0;
}

int main(int argc, char **argv)
{
    opts o = {.progress_every = PROGRESS_PLAIN_EVERY};
    int rc = parse_args(argc, argv, &o);
    if (rc)
        return rc;
#ifndef GS_HAVE_RENDER
    if (o.movie) {
        fprintf(stderr, "gransim: --movie: this gransim was built without render "
                        "(meson -Drender=true builds it with)\n");
        return 2;
    }
#endif
    if (o.resume)
        return resume(&o);
    char defscene[8192];
    if (!o.scene)
        o.scene = default_scene(defscene, sizeof defscene);
    static scene sc; /* 64 kB of scene text: keep it off the stack */
    char err[1024];
    if (scene_load(&sc, o.scene, o.sets, o.nset, err, sizeof err)) {
        fprintf(stderr, "gransim: %s\n", err);
        return 2;
    }
    if (o.bed_keys)
        return print_bed_keys(&sc);
    if (o.save_bed)
        return save_bed(&o, &sc);
    /* In-situ: a movie needs no store; sim.h5 is written only when asked (-o). */
    const char *out = o.out ? o.out : o.movie ? NULL : sc.file;
    if (!o.check && ((out && outfile_check(out, o.force, err, sizeof err)) ||
                     (o.movie && outfile_check(o.movie, o.force, err, sizeof err)))) {
        fprintf(stderr, "gransim: %s\n", err);
        return 2;
    }
    sim *s = sim_create(&sc, err, sizeof err);
    if (!s) {
        fprintf(stderr, "gransim: %s\n", err);
        return 2;
    }
    /* --bed: the settled state, read back and checked (engine/bed.h) */
    if (o.bed && (rc = bed_load(o.bed, s, &sc, err, sizeof err))) {
        fprintf(stderr, "gransim: %s\n", err);
        sim_destroy(s);
        return rc;
    }
    if (o.check) { /* gransweep validates every point this way before running any */
        sim_destroy(s);
        return 0;
    }
    const sim_counters *c0 = sim_get_counters(s);
    runstate rs = {.cycles = sc.cycles,
                   .wall0 = wallclock_s(),
                   .settle = o.bed ? 0.0 : sc.settle_cycles,
                   .col0 = c0->pair + c0->plate + c0->wall};
    rc = out ? runstore_open(&rs.store, &rs.vs, &sc, out, o.force, sim_count(s), err, sizeof err)
             : 0;
    if (!rc && rs.store)
        rc = runstore_checkpoint(rs.store, s, 0, out, err, sizeof err);
#ifdef GS_HAVE_RENDER
    if (!rc && o.movie)
        rc = open_movie(&rs, &o, &sc, sim_count(s), err, sizeof err);
#endif
    if (rc) {
        fprintf(stderr, "gransim: %s\n", err);
        finish(&rs, 0, NULL, NULL, 0);
        sim_destroy(s);
        return rc;
    }
    rc = run(&rs, s, &sc, &o, out);
    sim_destroy(s);
    return rc;
}
