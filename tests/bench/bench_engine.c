/* Engine benchmarks (run on demand: meson test --benchmark, or directly).
 *
 *   bench_engine hs N PHI COLLISIONS_PER_GRAIN
 *       hard-sphere mode: collisions per CPU-second after a warm-up of one
 *       collision per grain (the fcc start melts)
 *   bench_engine layer SCENE CYCLES [section.key=value ...]
 *       a shaken layer: CPU-seconds per drive cycle, collisions per second
 *
 * Each prints one line of key=value figures, and the resident memory per
 * grain (VmRSS after set-up, minus the process before it, over N). Timing is
 * CPU time of this process (clock()). No assertion: figures are reported. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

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

static int bench_hs(int argc, char **argv)
{
    if (argc < 5) {
        fprintf(stderr, "usage: bench_engine hs N PHI COLLISIONS_PER_GRAIN\n");
        return 2;
    }
    static scene sc;
    char err[512], n[64], phi[64];
    snprintf(n, sizeof n, "layer.particles=%s", argv[2]);
    snprintf(phi, sizeof phi, "layer.packing=%s", argv[3]);
    const char *sets[] = {"layer.geometry=hardsphere", n, phi, "material.e0=1", "material.mu=0",
                          "numerics.tc=0", "run.cycles=1e9"};
    if (scene_load(&sc, NULL, sets, 7, err, sizeof err)) {
        fprintf(stderr, "bench_engine: %s\n", err);
        return 2;
    }
    double per = atof(argv[4]);
    long kb0 = rss_kb();
    double c0 = cpu_s();
    sim *s = sim_create(&sc, err, sizeof err);
    if (!s) {
        fprintf(stderr, "bench_engine: %s\n", err);
        return 1;
    }
    double setup = cpu_s() - c0;
    long kb1 = rss_kb();
    const sim_counters *c = sim_get_counters(s);
    size_t N = sim_count(s);
    double t = 0, dt = 0.05;
    while ((double)c->pair < 1.0 * (double)N) { /* warm-up: melt the fcc start */
        t += dt;
        if (sim_advance(s, t, err, sizeof err))
            return 1;
    }
    uint64_t p0 = c->pair, e0 = c->events;
    double t0 = cpu_s();
    while ((double)(c->pair - p0) < per * (double)N) {
        t += dt;
        if (sim_advance(s, t, err, sizeof err))
            return 1;
    }
    double el = cpu_s() - t0;
    printf("hs N=%zu phi=%s collisions=%llu events=%llu cpu_s=%.3f collisions_per_cpu_s=%.4g "
           "setup_s=%.3f bytes_per_grain=%.0f stale_fraction=%.3f\n",
           N, argv[3], (unsigned long long)(c->pair - p0), (unsigned long long)(c->events - e0), el,
           (double)(c->pair - p0) / el, setup, 1024.0 * (double)(kb1 - kb0) / (double)N,
           (double)c->stale / (double)(c->events + c->stale));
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
    /* Settle first (not timed), then time the driven cycles. */
    if (sim_advance(s, sim_drive_start(s), err, sizeof err))
        return 1;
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
    printf("layer scene=%s N=%zu cycles=%g cpu_s=%.3f cpu_s_per_cycle=%.4g collisions=%llu "
           "collisions_per_cpu_s=%.4g collisions_per_grain_per_cycle=%.3g rest=%llu tc_elastic=%llu "
           "bytes_per_grain=%.0f root_iters_per_collision=%.3g stale_per_collision=%.3g cells_per_collision=%.3g\n",
           argv[2], N, sc.cycles, el, el / sc.cycles, (unsigned long long)col, (double)col / el,
           (double)col / (double)N / sc.cycles, (unsigned long long)(c->rest - before.rest),
           (unsigned long long)(c->tc_elastic - before.tc_elastic),
           1024.0 * (double)(kb1 - kb0) / (double)N,
           (double)(c->root_iters - before.root_iters) / (double)col,
           (double)(c->stale - before.stale) / (double)col,
           (double)(c->cell - before.cell) / (double)col);
    sim_destroy(s);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "hs"))
        return bench_hs(argc, argv);
    if (argc > 1 && !strcmp(argv[1], "layer"))
        return bench_layer(argc, argv);
    fprintf(stderr, "usage: bench_engine hs|layer ...\n");
    return 2;
}
