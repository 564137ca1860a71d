/* gransim: run a scene and write sim.h5.
 *
 *   gransim [SCENE] [-o sim.h5] [--set section.key=value]... [--force] [--quiet]
 *
 * Exit codes: 0 done, 1 the run failed, 2 bad input (arguments or scene). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "h5store.h"
#include "progress.h"
#include "scene.h"
#include "sim.h"

#ifndef GS_SOURCE_ROOT
#define GS_SOURCE_ROOT "."
#endif
#ifndef GS_DATADIR
#define GS_DATADIR "/usr/local/share/gransim"
#endif

#define MAX_SETS 128

typedef struct opts {
    const char *scene;
    const char *out;
    const char *sets[MAX_SETS];
    int nset;
    int force, quiet;
} opts;

static void usage(FILE *f)
{
    fprintf(f,
            "usage: gransim [SCENE] [-o FILE] [--set section.key=value]... [--force] [--quiet]\n"
            "\n"
            "Event-driven simulation of a vertically shaken granular layer (inelastic,\n"
            "frictional hard spheres; exact event times, no time step). Writes the run in\n"
            "the H5MD layout (docs/FORMAT.md). With no SCENE, runs assets/scenes/default.ini.\n"
            "\n"
            "  -o FILE          output file (default: the scene's [output] file, sim.h5)\n"
            "  --set S.K=V      override one scene key, e.g. --set drive.gamma=6.5\n"
            "  --force          overwrite an existing output file\n"
            "  --quiet          no progress bar and no summary\n"
            "  --help           this text\n"
            "\n"
            "Units: grain diameter = mass = g = 1; time in sqrt(sigma/g).\n"
            "Scene keys (INI sections), with defaults:\n");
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
    fprintf(f, "\nExit codes: 0 done, 1 the run failed, 2 bad arguments or scene.\n");
}

static int parse_args(int argc, char **argv, opts *o)
{
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            exit(0);
        } else if (!strcmp(a, "-o") || !strcmp(a, "--output")) {
            if (++i == argc) {
                fprintf(stderr, "gransim: %s needs a file name\n", a);
                return 2;
            }
            o->out = argv[i];
        } else if (!strcmp(a, "--set")) {
            if (++i == argc) {
                fprintf(stderr, "gransim: --set needs section.key=value\n");
                return 2;
            }
            if (o->nset == MAX_SETS) {
                fprintf(stderr, "gransim: more than %d --set options\n", MAX_SETS);
                return 2;
            }
            o->sets[o->nset++] = argv[i];
        } else if (!strncmp(a, "--set=", 6)) {
            if (o->nset == MAX_SETS) {
                fprintf(stderr, "gransim: more than %d --set options\n", MAX_SETS);
                return 2;
            }
            o->sets[o->nset++] = a + 6;
        } else if (!strcmp(a, "--force")) {
            o->force = 1;
        } else if (!strcmp(a, "--quiet") || !strcmp(a, "-q")) {
            o->quiet = 1;
        } else if (a[0] == '-' && a[1]) {
            fprintf(stderr, "gransim: unknown option %s (gransim --help lists them)\n", a);
            return 2;
        } else if (o->scene) {
            fprintf(stderr, "gransim: one scene file only (got %s and %s)\n", o->scene, a);
            return 2;
        } else {
            o->scene = a;
        }
    }
    return 0;
}

static const char *default_scene(void)
{
    static const char *const cand[] = {"assets/scenes/default.ini",
                                       GS_SOURCE_ROOT "/assets/scenes/default.ini",
                                       GS_DATADIR "/scenes/default.ini"};
    for (size_t i = 0; i < sizeof cand / sizeof cand[0]; i++)
        if (access(cand[i], R_OK) == 0)
            return cand[i];
    return cand[0];
}

typedef struct runstate {
    h5s *store;
    progress *bar;
    double cycles;
    double wall0;
} runstate;

static double wall_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int on_frame(void *user, const sim_frame *fr, char *err, size_t errlen)
{
    runstate *rs = user;
    return h5s_write_frame(rs->store, fr, err, errlen);
}

static void on_progress(void *user, double done, double cycles, const sim_counters *c)
{
    runstate *rs = user;
    double el = wall_s() - rs->wall0;
    char extra[96];
    snprintf(extra, sizeof extra, "cycle %.1f/%g  %.2g collisions/s", cycles < 0 ? 0.0 : cycles,
             rs->cycles, el > 0 ? (double)(c->pair + c->plate + c->wall) / el : 0.0);
    progress_update(rs->bar, done, extra);
}

int main(int argc, char **argv)
{
    opts o = {0};
    int rc = parse_args(argc, argv, &o);
    if (rc)
        return rc;
    if (!o.scene)
        o.scene = default_scene();
    static scene sc; /* 64 kB of scene text: keep it off the stack */
    char err[1024];
    if (scene_load(&sc, o.scene, o.sets, o.nset, err, sizeof err)) {
        fprintf(stderr, "gransim: %s\n", err);
        return 2;
    }
    const char *out = o.out ? o.out : sc.file;
    if (!o.force && access(out, F_OK) == 0) {
        fprintf(stderr, "gransim: %s exists; choose another -o or pass --force to overwrite\n", out);
        return 2;
    }
    sim *s = sim_create(&sc, err, sizeof err);
    if (!s) {
        fprintf(stderr, "gransim: %s\n", err);
        return 2;
    }
    h5s_geom geo = {.n = sim_count(s), .frequency = scene_frequency(&sc),
                    .period = scene_period(&sc)};
    if (sc.geometry == SCENE_CYLINDER) {
        geo.edges[0] = geo.edges[1] = sc.diameter;
        geo.boundary[0] = geo.boundary[1] = geo.boundary[2] = "none";
    } else if (sc.geometry == SCENE_HARDSPHERE) {
        double L = cbrt((double)geo.n * 3.14159265358979323846 / 6.0 / sc.packing);
        geo.edges[0] = geo.edges[1] = geo.edges[2] = L;
        geo.boundary[0] = geo.boundary[1] = geo.boundary[2] = "periodic";
        geo.frequency = geo.period = 1.0;
    } else {
        geo.edges[0] = sc.lx;
        geo.edges[1] = sc.dimension == 3 ? sc.ly : 0.0;
        geo.boundary[0] = "periodic";
        geo.boundary[1] = sc.dimension == 3 ? "periodic" : "none";
        geo.boundary[2] = "none";
    }
    runstate rs = {.cycles = sc.cycles, .wall0 = wall_s()};
    rs.store = h5s_create(out, o.force, &sc, &geo, err, sizeof err);
    if (!rs.store) {
        fprintf(stderr, "gransim: %s\n", err);
        sim_destroy(s);
        return 1;
    }
    rs.bar = progress_create("gransim", o.quiet);
    clock_t c0 = clock();
    rc = sim_run(s, on_frame, &rs, on_progress, &rs, err, sizeof err);
    double cpu = (double)(clock() - c0) / CLOCKS_PER_SEC;
    progress_destroy(rs.bar);
    int64_t frames = h5s_frames(rs.store);
    if (rc) {
        fprintf(stderr, "gransim: %s (%s keeps %lld completed frames)\n", err, out, (long long)frames);
        h5s_close(rs.store, 0, NULL, 0);
        sim_destroy(s);
        return 1;
    }
    if (h5s_close(rs.store, 1, err, sizeof err)) {
        fprintf(stderr, "gransim: %s\n", err);
        sim_destroy(s);
        return 1;
    }
    const sim_counters *c = sim_get_counters(s);
    if (!o.quiet) {
        uint64_t col = c->pair + c->plate + c->wall;
        fprintf(stderr,
                "gransim: %s: %zu grains, %g cycles, %lld frames; %llu collisions "
                "(%.3g per grain per cycle), %.3g collisions per CPU-second, %.3g CPU-s per cycle; "
                "rest rule %llu, TC elastic %llu\n",
                out, sim_count(s), sc.cycles, (long long)frames, (unsigned long long)col,
                (double)col / (double)sim_count(s) / (sc.cycles + sc.settle_cycles),
                cpu > 0 ? (double)col / cpu : 0.0, cpu / (sc.cycles + sc.settle_cycles),
                (unsigned long long)c->rest, (unsigned long long)c->tc_elastic);
    }
    sim_destroy(s);
    return 0;
}
