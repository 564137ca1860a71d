/* Engine benchmarks (run on demand: meson test --benchmark, or directly).
 *
 *   bench_engine hs N PHI COLLISIONS_PER_GRAIN [START [WARMUP_PER_GRAIN]]
 *       hard-sphere mode: collisions per CPU-second after a warm-up of
 *       WARMUP_PER_GRAIN collisions per grain (default 1: an fcc start melts
 *       at packing 0.30-0.40). START is fcc (default) or sc: a simple cubic
 *       lattice, mechanically unstable, which melts at 0.49 where fcc does
 *       not in a short window. Also prints the lattice order after the
 *       warm-up (|sum exp(i k.r)|^2 / N^2 at the start lattice's Bragg
 *       vector: ~1 crystal, ~1/N fluid) and a hash of the final state (bit
 *       identity of two builds).
 *   bench_engine start N PHI START FILE
 *       write the START lattice of `hs` as a .sph text file (N; box edges;
 *       one "a x y z radius" line per grain), for another program to start
 *       from the same positions
 *   bench_engine layer SCENE CYCLES [section.key=value ...]
 *       a shaken layer: CPU-seconds per drive cycle, collisions per second;
 *       the settling before the drive starts is timed apart (settle_cpu_s)
 *
 * Each prints one line of key=value figures, and the resident memory per
 * grain (VmRSS after set-up, minus the process before it, over N). Timing is
 * CPU time of this process (clock()). No assertion: figures are reported. */
#include <stdio.h>
#include <stdlib.h>
#include <math.h>
#include <stdint.h>
#include <string.h>
#include <time.h>

#include "geom.h"
#include "scene.h"
#include "sim.h"

static long rss_kb(void)
{
    FILE *f = fopen("/proc/self/status", "r");
    if (!f)
        return -1;
    char line[256];
    long kb = -1;
    while (fgets(line, sizeof line, f))
        if (!strncmp(line, "VmRSS:", 6))
            kb = atol(line + 6);
    fclose(f);
    return kb;
}

static double cpu_s(void) { return (double)clock() / CLOCKS_PER_SEC; }

/* FNV-1a over the bytes of the state: equal hashes, equal bits. */
static uint64_t state_hash(const sim *s)
{
    size_t n = sim_count(s);
    double *buf = malloc(6 * n * sizeof *buf);
    if (!buf)
        return 0;
    sim_state(s, buf, buf + 3 * n, NULL);
    const unsigned char *b = (const unsigned char *)buf;
    uint64_t h = 1469598103934665603ull;
    for (size_t k = 0; k < 6 * n * sizeof *buf; k++)
        h = (h ^ b[k]) * 1099511628211ull;
    free(buf);
    return h;
}

/* Cells per edge of the start lattice: fcc puts 4 grains in a cell (as
 * sim.c's place_fcc), sc one; the last cells stay partly empty when N is
 * not 4 k^3 (k^3). */
static int lattice_cells(size_t n, int sc)
{
    return (int)ceil(cbrt((double)n / (sc ? 1.0 : 4.0)) - 1e-9);
}

/* Simple cubic sites at cell centres, filled in x, then y, then z. */
static void place_sc(size_t n, double L, double *pos)
{
    int k = lattice_cells(n, 1);
    double a = L / k;
    size_t m = 0;
    for (int iz = 0; iz < k && m < n; iz++)
        for (int iy = 0; iy < k && m < n; iy++)
            for (int ix = 0; ix < k && m < n; ix++, m++) {
                pos[3 * m] = (ix + 0.5) * a;
                pos[3 * m + 1] = (iy + 0.5) * a;
                pos[3 * m + 2] = (iz + 0.5) * a;
            }
}

/* The Bragg peak of the start lattice, averaged over the three axes: fcc's
 * (200) at 4 pi / b, sc's (100) at 2 pi / a. */
static double lattice_order(const sim *s, double L, int sc)
{
    size_t n = sim_count(s);
    double *pos = malloc(3 * n * sizeof *pos);
    if (!pos)
        return NAN;
    sim_state(s, pos, NULL, NULL);
    double k = (sc ? 2.0 : 4.0) * M_PI * lattice_cells(n, sc) / L, sum = 0.0;
    for (int d = 0; d < 3; d++) {
        double re = 0.0, im = 0.0;
        for (size_t i = 0; i < n; i++) {
            re += cos(k * pos[3 * i + d]);
            im += sin(k * pos[3 * i + d]);
        }
        sum += (re * re + im * im) / ((double)n * (double)n);
    }
    free(pos);
    return sum / 3.0;
}

static int parse_start(const char *a, int *sc)
{
    if (!strcmp(a, "fcc") || !strcmp(a, "sc")) {
        *sc = !strcmp(a, "sc");
        return 0;
    }
    fprintf(stderr, "bench_engine: start lattice %s: want fcc or sc\n", a);
    return 1;
}

/* The hard-sphere scene of N grains at packing PHI, built; with an sc start
 * its positions replace the fcc ones (velocities kept). */
static sim *hs_create(const char *nstr, const char *phistr, int sc, scene *scn, double *L)
{
    char err[512], n[64], phi[64];
    snprintf(n, sizeof n, "layer.particles=%s", nstr);
    snprintf(phi, sizeof phi, "layer.packing=%s", phistr);
    const char *sets[] = {"layer.geometry=hardsphere",
                          n,
                          phi,
                          "material.e0=1",
                          "material.mu=0",
                          "numerics.tc=0",
                          "run.cycles=1e9"};
    if (scene_load(scn, NULL, sets, 7, err, sizeof err)) {
        fprintf(stderr, "bench_engine: %s\n", err);
        return NULL;
    }
    sim *s = sim_create(scn, err, sizeof err);
    if (!s) {
        fprintf(stderr, "bench_engine: %s\n", err);
        return NULL;
    }
    size_t N = sim_count(s);
    *L = geom_hardsphere_edge((double)N, scn->packing); /* as sim_create's box */
    if (!sc)
        return s;
    if (*L / lattice_cells(N, 1) <= 1.0) {
        fprintf(stderr,
                "bench_engine: packing %s is too dense for an sc start of %zu grains "
                "(a whole cube k^3 fits up to pi/6)\n",
                phistr, N);
        sim_destroy(s);
        return NULL;
    }
    double *pos = malloc(6 * N * sizeof *pos);
    if (!pos) {
        sim_destroy(s);
        return NULL;
    }
    sim_state(s, NULL, pos + 3 * N, NULL);
    place_sc(N, *L, pos);
    if (sim_set_state(s, pos, pos + 3 * N, NULL, err, sizeof err)) {
        fprintf(stderr, "bench_engine: sc start: %s\n", err);
        sim_destroy(s);
        s = NULL;
    }
    free(pos);
    return s;
}

static int bench_start(int argc, char **argv)
{
    if (argc < 6) {
        fprintf(stderr, "usage: bench_engine start N PHI fcc|sc FILE\n");
        return 2;
    }
    static scene scn;
    int sc;
    double L;
    if (parse_start(argv[4], &sc))
        return 2;
    sim *s = hs_create(argv[2], argv[3], sc, &scn, &L);
    if (!s)
        return 1;
    size_t N = sim_count(s);
    double *pos = malloc(3 * N * sizeof *pos);
    FILE *f = fopen(argv[5], "w");
    if (!pos || !f) {
        fprintf(stderr, "bench_engine: cannot write %s\n", argv[5]);
        return 1;
    }
    sim_state(s, pos, NULL, NULL);
    fprintf(f, "%zu\n%.17g %.17g %.17g\n", N, L, L, L);
    for (size_t i = 0; i < N; i++)
        fprintf(f, "a %.17g %.17g %.17g 0.5\n", pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
    free(pos);
    sim_destroy(s);
    return fclose(f) != 0;
}

static int bench_hs(int argc, char **argv)
{
    if (argc < 5) {
        fprintf(stderr,
                "usage: bench_engine hs N PHI COLLISIONS_PER_GRAIN [fcc|sc [WARMUP_PER_GRAIN]]\n");
        return 2;
    }
    static scene sc;
    char err[512];
    int lat_sc = 0;
    if (argc > 5 && parse_start(argv[5], &lat_sc))
        return 2;
    double per = atof(argv[4]), warm = argc > 6 ? atof(argv[6]) : 1.0;
    long kb0 = rss_kb();
    double c0 = cpu_s(), L;
    sim *s = hs_create(argv[2], argv[3], lat_sc, &sc, &L);
    if (!s)
        return 1;
    double setup = cpu_s() - c0;
    long kb1 = rss_kb();
    const sim_counters *c = sim_get_counters(s);
    size_t N = sim_count(s);
    double t = 0, dt = 0.05;
    while ((double)c->pair < warm * (double)N) { /* warm-up: melt the start lattice */
        t += dt;
        if (sim_advance(s, t, err, sizeof err))
            return 1;
    }
    double order = lattice_order(s, L, lat_sc);
    uint64_t p0 = c->pair, e0 = c->events;
    double t0 = cpu_s();
    while ((double)(c->pair - p0) < per * (double)N) {
        t += dt;
        if (sim_advance(s, t, err, sizeof err))
            return 1;
    }
    double el = cpu_s() - t0;
    printf("hs N=%zu phi=%s collisions=%llu events=%llu cpu_s=%.3f collisions_per_cpu_s=%.4g "
           "setup_s=%.3f bytes_per_grain=%.0f stale_fraction=%.3f start=%s order=%.3g "
           "state=%016llx\n",
           N, argv[3], (unsigned long long)(c->pair - p0), (unsigned long long)(c->events - e0), el,
           (double)(c->pair - p0) / el, setup, 1024.0 * (double)(kb1 - kb0) / (double)N,
           (double)c->stale / (double)(c->events + c->stale), lat_sc ? "sc" : "fcc", order,
           (unsigned long long)state_hash(s));
    sim_destroy(s);
    return 0;
}

static int bench_layer(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: bench_engine layer SCENE CYCLES [section.key=value ...]\n");
        return 2;
    }
    static scene sc;
    char err[512], cyc[64];
    snprintf(cyc, sizeof cyc, "run.cycles=%s", argv[3]);
    const char *sets[64];
    int ns = 0;
    sets[ns++] = cyc;
    for (int i = 4; i < argc && ns < 64; i++)
        sets[ns++] = argv[i];
    if (scene_load(&sc, argv[2], sets, ns, err, sizeof err)) {
        fprintf(stderr, "bench_engine: %s\n", err);
        return 2;
    }
    long kb0 = rss_kb();
    sim *s = sim_create(&sc, err, sizeof err);
    if (!s) {
        fprintf(stderr, "bench_engine: %s\n", err);
        return 1;
    }
    long kb1 = rss_kb();
    /* Settle first (timed apart), then time the driven cycles. */
    double ts = cpu_s();
    if (sim_advance(s, sim_drive_start(s), err, sizeof err))
        return 1;
    double settle = cpu_s() - ts;
    uint64_t settle_col =
        sim_get_counters(s)->pair + sim_get_counters(s)->plate + sim_get_counters(s)->wall;
    sim_counters before = *sim_get_counters(s);
    double t0 = cpu_s();
    if (sim_run(s, NULL, NULL, NULL, NULL, err, sizeof err)) {
        fprintf(stderr, "bench_engine: %s\n", err);
        return 1;
    }
    double el = cpu_s() - t0;
    const sim_counters *c = sim_get_counters(s);
    uint64_t col = (c->pair + c->plate + c->wall) - (before.pair + before.plate + before.wall);
    size_t N = sim_count(s);
    printf(
        "layer scene=%s N=%zu cycles=%g cpu_s=%.3f cpu_s_per_cycle=%.4g collisions=%llu "
        "collisions_per_cpu_s=%.4g collisions_per_grain_per_cycle=%.3g rest=%llu tc_elastic=%llu "
        "bytes_per_grain=%.0f root_iters_per_collision=%.3g stale_per_collision=%.3g "
        "cells_per_collision=%.3g "
        "settle_cpu_s=%.3f settle_collisions=%llu state=%016llx\n",
        argv[2], N, sc.cycles, el, el / sc.cycles, (unsigned long long)col, (double)col / el,
        (double)col / (double)N / sc.cycles, (unsigned long long)(c->rest - before.rest),
        (unsigned long long)(c->tc_elastic - before.tc_elastic),
        1024.0 * (double)(kb1 - kb0) / (double)N,
        (double)(c->root_iters - before.root_iters) / (double)col,
        (double)(c->stale - before.stale) / (double)col,
        (double)(c->cell - before.cell) / (double)col, settle, (unsigned long long)settle_col,
        (unsigned long long)state_hash(s));
    sim_destroy(s);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "hs"))
        return bench_hs(argc, argv);
    if (argc > 1 && !strcmp(argv[1], "layer"))
        return bench_layer(argc, argv);
    if (argc > 1 && !strcmp(argv[1], "start"))
        return bench_start(argc, argv);
    fprintf(stderr, "usage: bench_engine hs|layer|start ...\n");
    return 2;
}
