/* numerics: error against run time of the engine's numerical knobs, and the
 * stiff and extreme cases (issue 5). Writes REPORT.md and PNG plots.
 *
 *   numerics [--quick] [--out DIR] [--only bounce,gas,com,bed,stat,stiff]
 *
 * Knobs ([numerics] in the scene, README "The model"): root_tol (gap accepted
 * as contact by the guaranteed first-root search), rest_speed (rest rule on
 * the plate), rest_stack (the rest rule for stacks), tc (TC model).
 *
 * Experiments (each states its reference):
 *   bounce  one elastic frictionless grain on a still plate (analytic
 *           parabolas) and on a moving plate (contacts found here by dense
 *           sampling and bisection to rounding);
 *   gas     energy drift of an elastic frictionless gas over a still plate;
 *   com     the centre of mass (COM) of a shaken quasi-2D layer against a
 *           tightly converged reference run from the same settled state;
 *   stat    statistical error of cycle-averaged observables against the
 *           number of cycles, pattern wavelength, and sensitivity of the
 *           observables to rest_speed and tc a decade around the defaults;
 *   stiff   the stiff and extreme scenes of DESIGN.md s.4 with the invariant
 *           checker on: events and collisions per cycle, rule counters, CPU.
 *
 * Timing is CPU time of this process (clock()), never wall time: the machine
 * is shared. Exit 0 when the report was written (a misbehaving scene is
 * reported, not fatal), 2 for bad options, 1 for a failure to write. */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "drive.h"
#include "plot.h"
#include "scene.h"
#include "sim.h"

#define NX_ERR 1024
#define NX_PI 3.14159265358979323846

/* ---------- options, knobs and scenes ---------- */

typedef struct nx_opts {
    int quick;
    char out[512];
    char only[256];
} nx_opts;

/* The numerical knobs under study. */
typedef struct nx_knobs {
    double rest_speed, tc, root_tol;
    int rest_stack;
} nx_knobs;

static nx_knobs nx_defaults(void) { return (nx_knobs){0.05, 1e-3, 1e-10, 1}; }

static double nx_cpu(void) { return (double)clock() / CLOCKS_PER_SEC; }

static int nx_wants(const nx_opts *o, const char *what)
{
    return o->only[0] == 0 || strstr(o->only, what) != NULL;
}

/* Load the defaults, then `base` overrides, then the knobs. */
static int nx_scene(scene *sc, const char *const *base, int nbase, const nx_knobs *k, char *err,
                    size_t errlen)
{
    char b[4][64];
    const char *sets[64];
    int n = 0;
    for (int i = 0; i < nbase && n < 60; i++)
        sets[n++] = base[i];
    snprintf(b[0], sizeof b[0], "numerics.rest_speed=%.17g", k->rest_speed);
    snprintf(b[1], sizeof b[1], "numerics.tc=%.17g", k->tc);
    snprintf(b[2], sizeof b[2], "numerics.root_tol=%.17g", k->root_tol);
    snprintf(b[3], sizeof b[3], "numerics.rest_stack=%d", k->rest_stack);
    for (int i = 0; i < 4; i++)
        sets[n++] = b[i];
    return scene_load(sc, NULL, sets, n, err, errlen);
}

/* ---------- small plotting helpers (log-log through log10 of the data) ---------- */

static const double nx_col[6][3] = {{0.10, 0.30, 0.75}, {0.80, 0.20, 0.15}, {0.15, 0.60, 0.20},
                                    {0.55, 0.25, 0.65}, {0.90, 0.55, 0.05}, {0.2, 0.2, 0.2}};

static void nx_log10v(const double *x, double *y, size_t n)
{
    for (size_t i = 0; i < n; i++)
        y[i] = x[i] > 0 ? log10(x[i]) : NAN;
}

/* One series of a log-log panel: line plus markers. */
static void nx_loglog(plot *p, int panel, const double *x, const double *y, size_t n, int c,
                      const char *label)
{
    double *lx = malloc(n * sizeof *lx), *ly = malloc(n * sizeof *ly);
    if (!lx || !ly) {
        free(lx);
        free(ly);
        return;
    }
    nx_log10v(x, lx, n);
    nx_log10v(y, ly, n);
    plot_line(p, panel, lx, ly, n, plot_style_line(nx_col[c][0], nx_col[c][1], nx_col[c][2], 1.5,
                                                   PLOT_SOLID), label);
    plot_scatter(p, panel, lx, ly, n, plot_style_marker(nx_col[c][0], nx_col[c][1], nx_col[c][2], 3.5),
                 NULL);
    free(lx);
    free(ly);
}

static int nx_write(plot *p, const nx_opts *o, const char *name, FILE *md, const char *caption)
{
    char path[1024], err[NX_ERR];
    snprintf(path, sizeof path, "%s/%s", o->out, name);
    if (plot_write_png(p, path, err, sizeof err)) {
        fprintf(stderr, "numerics: %s\n", err);
        return 1;
    }
    fprintf(md, "\n![%s](%s)\n\n", caption, name);
    return 0;
}

/* ---------- statistics ---------- */

static double nx_mean(const double *x, size_t n)
{
    double s = 0;
    size_t m = 0;
    for (size_t i = 0; i < n; i++)
        if (isfinite(x[i])) {
            s += x[i];
            m++;
        }
    return m ? s / (double)m : NAN;
}

/* Standard deviation of the means of consecutive windows of w samples: the
 * statistical error of a run of w cycles, measured directly (no assumption
 * about correlations within a window). NAN with fewer than 3 windows. */
static double nx_window_sd(const double *x, size_t n, size_t w)
{
    size_t m = n / w;
    if (m < 3)
        return NAN;
    double s = 0, s2 = 0;
    for (size_t b = 0; b < m; b++) {
        double mu = nx_mean(x + b * w, w);
        s += mu;
        s2 += mu * mu;
    }
    double mean = s / (double)m;
    double var = (s2 - (double)m * mean * mean) / (double)(m - 1);
    return var > 0 ? sqrt(var) : 0.0;
}

/* Standard error of the mean of n samples by blocking (Flyvbjerg & Petersen
 * 1989): blocks of b samples are nearly independent once b exceeds the
 * correlation time; SE = sd(block means)/sqrt(#blocks). */
static double nx_block_se(const double *x, size_t n, size_t b)
{
    double sd = nx_window_sd(x, n, b);
    return isnan(sd) ? NAN : sd / sqrt((double)(n / b));
}

/* ---------- 1. single elastic bounce ---------- */

/* One grain (lx = ly = 5, depth 0.04: N lx ly = 1 grain). The plate frequency
 * is that of N = 6, f* = 0.9 (f = f* / sqrt(depth), so f*_eff = 0.9 sqrt(0.04/6)). */
typedef struct nx_bounce {
    double gamma, h; /* plate Gamma; drop height of the grain's bottom above the plate */
    double tend;
    int nsamp;
} nx_bounce;

static int nx_bounce_scene(scene *sc, const nx_bounce *b, double root_tol, char *err, size_t n)
{
    char g[64], f[64];
    snprintf(g, sizeof g, "drive.gamma=%.17g", b->gamma);
    snprintf(f, sizeof f, "drive.fstar=%.17g", 0.9 * sqrt(0.04 / 6.0));
    const char *base[] = {"layer.lx=5",         "layer.ly=5",          "layer.depth=0.04", g, f,
                          "run.settle_cycles=0", "run.cycles=1e6",      "material.e0=1",
                          "material.mu=0"};
    nx_knobs k = {0.0, 0.0, root_tol, 1}; /* no rest rule, no TC: a pure elastic bounce */
    return nx_scene(sc, base, 9, &k, err, n);
}

/* Reference trajectory: the ball flies a parabola; its next contact is the
 * first sign change of f(t) = z(t) - a - z_p(t) on a grid of 1e-4 (the ball
 * and the plate move < 1e-3 sigma per step at these speeds, so no contact
 * is skipped unless it grazes below 1e-7 sigma), refined by bisection to the
 * last bit. Elastic, smooth, infinite-mass plate: v' = 2 v_p - v. */
static void nx_bounce_reference(const nx_bounce *b, const drive *d, const double *ts, double *zs)
{
    double t0 = 0, z0 = 0.5 + b->h, v0 = 0;
    int j = 0;
    while (j < b->nsamp) {
        double dt = 1e-4, ta = t0 + 1e-9, tb;
        double fa = z0 + v0 * (ta - t0) - 0.5 * (ta - t0) * (ta - t0) - 0.5 - drive_z(d, ta);
        for (;;) {
            tb = ta + dt;
            double tau = tb - t0;
            double fb = z0 + v0 * tau - 0.5 * tau * tau - 0.5 - drive_z(d, tb);
            if (fb <= 0 && fa > 0)
                break;
            ta = tb;
            fa = fb;
        }
        for (int it = 0; it < 200 && tb - ta > 0; it++) {
            double tm = 0.5 * (ta + tb);
            if (tm <= ta || tm >= tb)
                break;
            double tau = tm - t0;
            if (z0 + v0 * tau - 0.5 * tau * tau - 0.5 - drive_z(d, tm) > 0)
                ta = tm;
            else
                tb = tm;
        }
        double tcol = tb;
        while (j < b->nsamp && ts[j] <= tcol) {
            double tau = ts[j] - t0;
            zs[j++] = z0 + v0 * tau - 0.5 * tau * tau;
        }
        double tau = tcol - t0;
        double vin = v0 - tau;
        z0 = 0.5 + drive_z(d, tcol);
        v0 = 2.0 * drive_v(d, tcol) - vin;
        t0 = tcol;
    }
}

/* Run the engine R times (for a measurable CPU time); error = max |z - z_ref|
 * over the samples. */
static int nx_bounce_engine(const nx_bounce *b, double root_tol, const double *ts,
                            const double *zref, int R, double *maxerr, double *cpu,
                            double *iters, char *err, size_t errlen)
{
    static scene sc;
    if (nx_bounce_scene(&sc, b, root_tol, err, errlen))
        return 1;
    double c0 = nx_cpu();
    *maxerr = 0;
    for (int r = 0; r < R; r++) {
        sim *s = sim_create(&sc, err, errlen);
        if (!s)
            return 1;
        if (sim_count(s) != 1) {
            snprintf(err, errlen, "bounce scene has %zu grains, want 1", sim_count(s));
            sim_destroy(s);
            return 1;
        }
        double pos[3] = {2.5, 2.5, 0.5 + b->h}, vel[3] = {0, 0, 0}, p[3];
        if (sim_set_state(s, pos, vel, NULL, err, errlen)) {
            sim_destroy(s);
            return 1;
        }
        for (int j = 0; j < b->nsamp; j++) {
            if (sim_advance(s, ts[j], err, errlen)) {
                sim_destroy(s);
                return 1;
            }
            if (r == 0) {
                sim_state(s, p, NULL, NULL);
                double e = fabs(p[2] - zref[j]);
                if (e > *maxerr)
                    *maxerr = e;
            }
        }
        if (r == 0)
            *iters = (double)sim_get_counters(s)->root_iters / (double)sim_get_counters(s)->plate;
        sim_destroy(s);
    }
    *cpu = (nx_cpu() - c0) / R;
    return 0;
}

static const double nx_tols[] = {1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 1e-14};
#define NX_NTOL 6

static int nx_exp_bounce(const nx_opts *o, FILE *md)
{
    char err[NX_ERR];
    nx_bounce cases[2] = {{0.0, 4.0, 0, 400}, {2.0, 3.0, 0, 400}};
    const char *names[2] = {"still plate (Gamma = 0), h = 4", "moving plate (Gamma = 2), h = 3"};
    double T = sqrt(6.0) / 0.9;
    cases[0].tend = 20 * 2 * sqrt(2 * 4.0); /* 20 bounce periods 2 sqrt(2h) */
    cases[1].tend = 4 * T;                   /* 4 drive cycles */
    int R = o->quick ? 10 : 40;
    fprintf(md, "## 1. A single elastic bounce\n\n"
                "One grain, e0 = 1, mu = 0, tc = 0, rest_speed = 0, dropped from rest at height h "
                "(bottom above the plate). Still plate: the analytic parabolas of period "
                "2 sqrt(2h). Moving plate (Gamma = 2, the frequency of N = 6, f* = 0.9, "
                "T = %.4f): contacts found by this program on a 1e-4 grid and bisected to "
                "rounding, v' = 2 v_p - v. Error = max |z - z_ref| over %d samples; CPU per run "
                "(mean of %d runs, sampling included).\n\n"
                "| case | root_tol | max abs z error | CPU s per run | root iterations per plate contact |\n"
                "|---|---|---|---|---|\n",
            T, cases[0].nsamp, R);
    plot *p;
    if (plot_create(900, 700, 2, &p, err, sizeof err)) {
        fprintf(stderr, "numerics: %s\n", err);
        return 1;
    }
    for (int c = 0; c < 2; c++) {
        nx_bounce *b = &cases[c];
        static scene sc;
        if (nx_bounce_scene(&sc, b, 1e-10, err, sizeof err)) {
            fprintf(stderr, "numerics: bounce: %s\n", err);
            plot_destroy(p);
            return 1;
        }
        drive *d = drive_create(&sc, err, sizeof err);
        double *ts = malloc(b->nsamp * sizeof *ts), *zr = malloc(b->nsamp * sizeof *zr);
        for (int j = 0; j < b->nsamp; j++)
            ts[j] = b->tend * (j + 1) / b->nsamp;
        if (c == 0) { /* analytic: z = a + h - tau^2/2, tau = ((t + tf) mod 2 tf) - tf */
            double tf = sqrt(2 * b->h);
            for (int j = 0; j < b->nsamp; j++) {
                double tau = fmod(ts[j] + tf, 2 * tf) - tf;
                zr[j] = 0.5 + b->h - 0.5 * tau * tau;
            }
        } else {
            nx_bounce_reference(b, d, ts, zr);
        }
        double e[NX_NTOL], cp[NX_NTOL];
        for (int k = 0; k < NX_NTOL; k++) {
            double it = 0;
            if (nx_bounce_engine(b, nx_tols[k], ts, zr, R, &e[k], &cp[k], &it, err, sizeof err)) {
                fprintf(md, "| %s | %g | failed: %s | | |\n", names[c], nx_tols[k], err);
                e[k] = cp[k] = NAN;
                continue;
            }
            fprintf(md, "| %s | %g | %.3g | %.3g | %.1f |\n", names[c], nx_tols[k], e[k], cp[k], it);
        }
        nx_loglog(p, c, cp, e, NX_NTOL, 0, "root_tol 1e-4 (left) ... 1e-14 (right)");
        char title[128];
        snprintf(title, sizeof title, "single elastic bounce, %s", names[c]);
        plot_labels(p, c, title, "log10 CPU s per run", "log10 max |z - z_ref| (sigma)");
        drive_destroy(d);
        free(ts);
        free(zr);
    }
    int rc = nx_write(p, o, "bounce.png", md, "bounce error against CPU");
    plot_destroy(p);
    return rc;
}

/* ---------- 2. energy drift of an elastic gas ---------- */

static int nx_exp_gas(const nx_opts *o, FILE *md)
{
    char err[NX_ERR];
    uint64_t ncol = o->quick ? 100000 : 400000;
    fprintf(md, "## 2. Energy drift of an elastic gas over a still plate\n\n"
                "8 x 8 x 3 (192 grains), temperature 3, e0 = 1, mu = 0, tc = 0, rest_speed = 0, "
                "Gamma = 0, %llu collisions; the energy is sampled every 2 time units. Only "
                "root_tol acts here (the other knobs must be off for an elastic gas).\n\n"
                "| root_tol | max abs(E/E0 - 1) | final E/E0 - 1 | CPU s | collisions per CPU s |\n"
                "|---|---|---|---|---|\n",
            (unsigned long long)ncol);
    double e[NX_NTOL], cp[NX_NTOL];
    for (int k = 0; k < NX_NTOL; k++) {
        static scene sc;
        const char *base[] = {"layer.lx=8", "layer.ly=8", "layer.depth=3", "layer.temperature=3",
                              "drive.gamma=0", "material.e0=1", "material.mu=0",
                              "run.settle_cycles=0", "run.cycles=1e6"};
        nx_knobs kn = {0.0, 0.0, nx_tols[k], 1};
        e[k] = cp[k] = NAN;
        if (nx_scene(&sc, base, 9, &kn, err, sizeof err))
            return fprintf(stderr, "numerics: gas: %s\n", err), 1;
        double c0 = nx_cpu();
        sim *s = sim_create(&sc, err, sizeof err);
        if (!s)
            return fprintf(stderr, "numerics: gas: %s\n", err), 1;
        double kin, rot, pot;
        sim_energy(s, &kin, &rot, &pot);
        double E0 = kin + rot + pot, t = 0, mx = 0, rel = 0;
        const sim_counters *c = sim_get_counters(s);
        int rc = 0;
        while (c->pair + c->plate < ncol && !(rc = sim_advance(s, t += 2.0, err, sizeof err))) {
            sim_energy(s, &kin, &rot, &pot);
            rel = (kin + rot + pot) / E0 - 1;
            if (fabs(rel) > mx)
                mx = fabs(rel);
        }
        double el = nx_cpu() - c0;
        if (rc || sim_check(s, err, sizeof err))
            fprintf(md, "| %g | failed: %s | | | |\n", nx_tols[k], err);
        else {
            e[k] = mx;
            cp[k] = el;
            fprintf(md, "| %g | %.3g | %.3g | %.3g | %.3g |\n", nx_tols[k], mx, rel, el,
                    (double)(c->pair + c->plate) / el);
        }
        sim_destroy(s);
    }
    plot *p;
    if (plot_create(900, 420, 1, &p, err, sizeof err))
        return fprintf(stderr, "numerics: %s\n", err), 1;
    nx_loglog(p, 0, cp, e, NX_NTOL, 1, "root_tol 1e-4 ... 1e-14");
    plot_labels(p, 0, "elastic gas over a still plate: energy drift", "log10 CPU s",
                "log10 max |E/E0 - 1|");
    int rc = nx_write(p, o, "gas.png", md, "energy drift against CPU");
    plot_destroy(p);
    return rc;
}

/* ---------- 3. the shaken layer: COM, landing, wavelength ---------- */

/* Samples of one layer run: COM height, plate force, and the top-surface
 * power spectrum per cycle. */
typedef struct nx_series {
    int cycles, spc;           /* cycles, samples per cycle */
    int nk;                    /* wavenumbers 1..nk of the top surface */
    double lx;
    double *zc;                /* [cycles*spc] COM height (absolute, sigma) */
    double *force;             /* [cycles*spc] plate force / (N g), averaged over the interval before the sample */
    double *psd;               /* [cycles][nk] top-surface power, averaged over the cycle's frames */
    double cpu;                /* CPU s of the driven cycles */
    sim_counters cnt;          /* at the end */
    size_t n;
    char fail[NX_ERR];         /* "" or the engine's message */
    double fail_cycle;
} nx_series;

static void nx_series_free(nx_series *r)
{
    free(r->zc);
    free(r->force);
    free(r->psd);
    memset(r, 0, sizeof *r);
}

/* Top surface of a quasi-2D layer: in each unit bin of x the highest grain
 * top above the plate; its DFT power |sum_b (h_b - <h>) e^{-2 pi i k b / nb}|^2
 * for k = 1..nk (direct DFT: nb <= 200, cheap beside the events). */
static void nx_top_psd(const double *pos, size_t n, double lx, double zp, int nk, double *acc,
                       double *top, int nb)
{
    for (int b = 0; b < nb; b++)
        top[b] = -HUGE_VAL;
    for (size_t i = 0; i < n; i++) {
        double x = pos[3 * i] - lx * floor(pos[3 * i] / lx);
        int b = (int)(x / lx * nb);
        if (b >= nb)
            b = nb - 1;
        double h = pos[3 * i + 2] + 0.5 - zp;
        if (h > top[b])
            top[b] = h;
    }
    double m = 0;
    int nm = 0;
    for (int b = 0; b < nb; b++)
        if (isfinite(top[b])) {
            m += top[b];
            nm++;
        }
    m = nm ? m / nm : 0;
    for (int b = 0; b < nb; b++)
        if (!isfinite(top[b]))
            top[b] = m; /* an empty column (a gap in flight) counts as the mean */
    for (int k = 1; k <= nk; k++) {
        double re = 0, im = 0;
        for (int b = 0; b < nb; b++) {
            double ph = 2 * NX_PI * k * b / nb;
            re += (top[b] - m) * cos(ph);
            im -= (top[b] - m) * sin(ph);
        }
        acc[k - 1] += (re * re + im * im) / ((double)nb * nb);
    }
}

/* The settled bed all runs of one seed start from: settled one cycle on a
 * still plate with the default knobs, positions wrapped into the box. */
static double *nx_settled(const char *const *base, int nbase, size_t *n, char *err, size_t errlen)
{
    static scene sc;
    nx_knobs k = nx_defaults();
    const char *b2[32];
    int m = 0;
    for (int i = 0; i < nbase; i++)
        b2[m++] = base[i];
    b2[m++] = "run.settle_cycles=1";
    if (nx_scene(&sc, b2, m, &k, err, errlen))
        return NULL;
    sim *s = sim_create(&sc, err, errlen);
    if (!s)
        return NULL;
    if (sim_advance(s, sim_drive_start(s), err, errlen)) {
        sim_destroy(s);
        return NULL;
    }
    *n = sim_count(s);
    double *pos = malloc(3 * *n * sizeof *pos);
    sim_state(s, pos, NULL, NULL);
    for (size_t i = 0; i < *n; i++) {
        pos[3 * i] -= sc.lx * floor(pos[3 * i] / sc.lx);
        pos[3 * i + 1] -= sc.ly * floor(pos[3 * i + 1] / sc.ly);
    }
    sim_destroy(s);
    return pos;
}

/* Drive the layer from the settled state `pos0` (at rest) for `cycles`
 * cycles with knobs k. Plate force from momentum balance: pair collisions
 * conserve momentum, so the plate's impulse over an interval is
 * dP_z + N g dt (DESIGN.md units, m = g = 1). */
static int nx_layer(const char *const *base, int nbase, const nx_knobs *k, const double *pos0,
                    int cycles, int spc, int psd_per_cycle, double cpu_limit, nx_series *r)
{
    static scene sc;
    char err[NX_ERR];
    memset(r, 0, sizeof *r);
    const char *b2[32];
    int m = 0;
    for (int i = 0; i < nbase; i++)
        b2[m++] = base[i];
    if (pos0)
        b2[m++] = "run.settle_cycles=0"; /* else base says how to settle */
    /* run.cycles just covers the samples: the engine's drive_takeoff scans
     * the remaining cycles for one with Gamma > 1, so at Gamma <= 1 every
     * rest-rule event costs O(cycles left in the run) (docs/NUMERICS.md). */
    char cyc[64];
    snprintf(cyc, sizeof cyc, "run.cycles=%d", cycles + 1);
    b2[m++] = cyc;
    if (nx_scene(&sc, b2, m, k, err, sizeof err)) {
        snprintf(r->fail, sizeof r->fail, "%s", err);
        return 1;
    }
    sim *s = sim_create(&sc, err, sizeof err);
    if (!s) {
        snprintf(r->fail, sizeof r->fail, "%s", err);
        return 1;
    }
    size_t n = sim_count(s);
    double *zero = calloc(3 * n, sizeof *zero), *pos = malloc(3 * n * sizeof *pos),
           *vel = malloc(3 * n * sizeof *vel);
    int nb = (int)sc.lx;
    double *top = malloc((size_t)nb * sizeof *top);
    r->cycles = cycles;
    r->spc = spc;
    r->nk = nb / 2;
    r->lx = sc.lx;
    r->n = n;
    r->zc = calloc((size_t)cycles * spc, sizeof *r->zc);
    r->force = calloc((size_t)cycles * spc, sizeof *r->force);
    r->psd = calloc((size_t)cycles * r->nk, sizeof *r->psd);
    /* From pos0 at rest at t = 0 = start of driving, or from the engine's
     * own settling (not timed). */
    int rc = pos0 ? sim_set_state(s, pos0, zero, NULL, err, sizeof err)
                  : sim_advance(s, sim_drive_start(s), err, sizeof err);
    double t_start = sim_drive_start(s), pz_prev = 0.0;
    if (!rc) {
        sim_state(s, pos, vel, NULL);
        for (size_t i = 0; i < n; i++)
            pz_prev += vel[3 * i + 2];
    }
    drive *d = drive_create(&sc, err, sizeof err);
    double T = scene_period(&sc);
    double c0 = nx_cpu();
    int every = spc / psd_per_cycle;
    for (int j = 0; !rc && j < cycles * spc; j++) {
        double t = t_start + T * (j + 1) / spc;
        if ((rc = sim_advance(s, t, err, sizeof err))) {
            r->fail_cycle = (sim_time(s) - t_start) / T;
            break;
        }
        if (nx_cpu() - c0 > cpu_limit) { /* far too slow to be a usable setting */
            snprintf(err, sizeof err, "CPU budget of %.0f s exceeded", cpu_limit);
            r->fail_cycle = (sim_time(s) - t_start) / T;
            rc = 1;
            break;
        }
        sim_state(s, pos, vel, NULL);
        double z = 0, pz = 0;
        for (size_t i = 0; i < n; i++) {
            z += pos[3 * i + 2];
            pz += vel[3 * i + 2];
        }
        r->zc[j] = z / n;
        r->force[j] = ((pz - pz_prev) + n * (T / spc)) / (n * (T / spc));
        pz_prev = pz;
        if ((j + 1) % every == 0)
            nx_top_psd(pos, n, sc.lx, drive_z(d, t), r->nk, r->psd + (size_t)(j / spc) * r->nk, top,
                       nb);
    }
    r->cpu = nx_cpu() - c0;
    for (int c = 0; c < cycles * r->nk; c++)
        r->psd[c] /= psd_per_cycle;
    if (rc)
        snprintf(r->fail, sizeof r->fail, "%s", err);
    r->cnt = *sim_get_counters(s);
    drive_destroy(d);
    free(zero);
    free(pos);
    free(vel);
    free(top);
    sim_destroy(s);
    return rc;
}


/* nx_layer in a child process under RLIMIT_CPU: one sim_advance can spend
 * unbounded CPU inside a Zeno sequence that the engine's stall guard does not
 * catch (it needs 1e6 events within 1e-9 time units), and the budget check
 * between samples cannot interrupt it. The child sends the series back
 * through a pipe; a child killed by the limit is reported as such. */
static int nx_full_write(int fd, const void *buf, size_t n)
{
    const char *p = buf;
    while (n > 0) {
        ssize_t w = write(fd, p, n);
        if (w <= 0)
            return 1;
        p += w;
        n -= (size_t)w;
    }
    return 0;
}

static int nx_full_read(int fd, void *buf, size_t n)
{
    char *p = buf;
    while (n > 0) {
        ssize_t r = read(fd, p, n);
        if (r <= 0)
            return 1;
        p += r;
        n -= (size_t)r;
    }
    return 0;
}

static int nx_layer_guarded(const char *const *base, int nbase, const nx_knobs *k,
                            const double *pos0, int cycles, int spc, int psd_per_cycle,
                            double cpu_limit, nx_series *r)
{
    int fd[2];
    memset(r, 0, sizeof *r);
    fflush(NULL);
    if (pipe(fd))
        return nx_layer(base, nbase, k, pos0, cycles, spc, psd_per_cycle, cpu_limit, r);
    pid_t pid = fork();
    if (pid < 0) {
        close(fd[0]);
        close(fd[1]);
        return nx_layer(base, nbase, k, pos0, cycles, spc, psd_per_cycle, cpu_limit, r);
    }
    if (pid == 0) {
        close(fd[0]);
        struct rlimit rl = {(rlim_t)(cpu_limit + 2), (rlim_t)(cpu_limit + 3)};
        setrlimit(RLIMIT_CPU, &rl);
        int rc = nx_layer(base, nbase, k, pos0, cycles, spc, psd_per_cycle, cpu_limit, r);
        size_t nz = (size_t)r->cycles * r->spc, np = (size_t)r->cycles * r->nk;
        int bad = nx_full_write(fd[1], &rc, sizeof rc) || nx_full_write(fd[1], r, sizeof *r) ||
                  (nz && nx_full_write(fd[1], r->zc, nz * sizeof *r->zc)) ||
                  (nz && nx_full_write(fd[1], r->force, nz * sizeof *r->force)) ||
                  (np && nx_full_write(fd[1], r->psd, np * sizeof *r->psd));
        _exit(bad ? 3 : 0);
    }
    close(fd[1]);
    int rc = 1;
    nx_series h;
    if (nx_full_read(fd[0], &rc, sizeof rc) || nx_full_read(fd[0], &h, sizeof h)) {
        rc = 1;
        h.cycles = 0;
    } else {
        size_t nz = (size_t)h.cycles * h.spc, np = (size_t)h.cycles * h.nk;
        *r = h;
        r->zc = calloc(nz ? nz : 1, sizeof *r->zc);
        r->force = calloc(nz ? nz : 1, sizeof *r->force);
        r->psd = calloc(np ? np : 1, sizeof *r->psd);
        if ((nz && (nx_full_read(fd[0], r->zc, nz * sizeof *r->zc) ||
                    nx_full_read(fd[0], r->force, nz * sizeof *r->force))) ||
            (np && nx_full_read(fd[0], r->psd, np * sizeof *r->psd)))
            rc = 1;
    }
    close(fd[0]);
    int st = 0;
    waitpid(pid, &st, 0);
    if (WIFSIGNALED(st)) {
        struct rusage ru;
        getrusage(RUSAGE_CHILDREN, &ru);
        snprintf(r->fail, sizeof r->fail,
                 "killed by the CPU limit of %.0f s inside one sim_advance of T/%d (signal %d): the "
                 "engine's stall guard did not fire", cpu_limit + 2, spc, WTERMSIG(st));
        r->cpu = cpu_limit + 2;
        r->fail_cycle = NAN;
        rc = 1;
    }
    return rc;
}

/* Per-cycle observables: mean COM height over the cycle; landing phase =
 * phase of the largest plate force in the cycle, kept only when it exceeds
 * 3 N g (a landing is a short, strong impulse; the weight alone is N g);
 * contact fraction = fraction of the cycle with plate force > 0.05 N g. */
static void nx_cycle_obs(const nx_series *r, double *hbar, double *land, double *contact)
{
    for (int c = 0; c < r->cycles; c++) {
        const double *z = r->zc + (size_t)c * r->spc, *f = r->force + (size_t)c * r->spc;
        double s = 0, fm = -1;
        int jm = 0, nc = 0;
        for (int j = 0; j < r->spc; j++) {
            s += z[j];
            if (f[j] > fm) {
                fm = f[j];
                jm = j;
            }
            nc += f[j] > 0.05;
        }
        hbar[c] = s / r->spc;
        land[c] = fm > 3.0 ? (jm + 0.5) / r->spc : NAN;
        contact[c] = (double)nc / r->spc;
    }
}

/* Wavelength from the top-surface spectrum averaged over cycles [c0, c1):
 * the power-weighted wavenumber of the peak and its two neighbours,
 * lambda = lx / k. */
static double nx_wavelength(const nx_series *r, int c0, int c1, double *kpk_out)
{
    int nk = r->nk;
    double *P = calloc((size_t)nk, sizeof *P);
    for (int c = c0; c < c1; c++)
        for (int k = 0; k < nk; k++)
            P[k] += r->psd[(size_t)c * nk + k];
    int km = 0;
    for (int k = 1; k < nk; k++)
        if (P[k] > P[km])
            km = k;
    double sw = 0, sk = 0;
    for (int k = km - 1; k <= km + 1; k++)
        if (k >= 0 && k < nk) {
            sw += P[k];
            sk += P[k] * (k + 1);
        }
    free(P);
    if (kpk_out)
        *kpk_out = km + 1;
    return sw > 0 ? r->lx / (sk / sw) : NAN;
}

static double nx_circ_mean(const double *ph, size_t n)
{
    double c = 0, s = 0;
    size_t m = 0;
    for (size_t i = 0; i < n; i++)
        if (isfinite(ph[i])) {
            c += cos(2 * NX_PI * ph[i]);
            s += sin(2 * NX_PI * ph[i]);
            m++;
        }
    if (!m)
        return NAN;
    double a = atan2(s, c) / (2 * NX_PI);
    return a < 0 ? a + 1 : a;
}

static double nx_rms_diff(const double *a, const double *b, size_t n)
{
    double s = 0;
    for (size_t i = 0; i < n; i++)
        s += (a[i] - b[i]) * (a[i] - b[i]);
    return sqrt(s / n);
}

/* One scanned knob setting, over the seeds. */
typedef struct nx_point {
    nx_knobs k;
    double cpu;      /* CPU s per cycle, mean over seeds */
    double rms1;     /* RMS COM difference over the first cycle, mean over seeds */
    double dh;       /* |<h>_run - <h>_ref| over all cycles, mean over seeds */
    double dland;    /* |landing phase - reference|, circular, cycles */
    double colls;    /* collisions per grain per cycle */
    double rest, tcel; /* rule firings per grain per cycle */
    int ok;
    char fail[NX_ERR];
} nx_point;

static double nx_phase_dist(double a, double b)
{
    double d = fabs(a - b);
    d -= floor(d);
    return d > 0.5 ? 1 - d : d;
}

static void nx_point_eval(nx_point *pt, const nx_series *run, const nx_series *ref, int nseeds)
{
    int C = run->cycles;
    double *h = malloc(C * sizeof *h), *l = malloc(C * sizeof *l), *cf = malloc(C * sizeof *cf);
    double *hr = malloc(C * sizeof *hr), *lr = malloc(C * sizeof *lr), *cr = malloc(C * sizeof *cr);
    nx_cycle_obs(run, h, l, cf);
    nx_cycle_obs(ref, hr, lr, cr);
    pt->rms1 += nx_rms_diff(run->zc, ref->zc, (size_t)run->spc) / nseeds;
    pt->dh += fabs(nx_mean(h, C) - nx_mean(hr, C)) / nseeds;
    double dl = nx_phase_dist(nx_circ_mean(l, C), nx_circ_mean(lr, C));
    pt->dland += (isfinite(dl) ? dl : 0) / nseeds;
    pt->cpu += run->cpu / C / nseeds;
    pt->colls += (double)(run->cnt.pair + run->cnt.plate + run->cnt.wall) / run->n / C / nseeds;
    pt->rest += (double)run->cnt.rest / run->n / C / nseeds;
    pt->tcel += (double)run->cnt.tc_elastic / run->n / C / nseeds;
    free(h);
    free(l);
    free(cf);
    free(hr);
    free(lr);
    free(cr);
}

#define NX_SPC 128 /* samples per cycle: phase resolution 1/128 */

static int nx_exp_com(const nx_opts *o, FILE *md)
{
    char err[NX_ERR];
    int nseeds = o->quick ? 2 : 3, C = o->quick ? 4 : 6;
    const char *base_fixed[] = {"layer.lx=40", "layer.ly=4", "layer.depth=6", "drive.gamma=7.2",
                                "drive.fstar=0.9"};
    /* Reference: the tightest knobs that still run. The ladder goes from
     * everything off (tc = 0, rest_speed = 0: pure Walton with Zeno chatter)
     * upwards; the first rung that finishes all seeds without a stall is the
     * reference. Each failure is reported. */
    nx_knobs ladder[] = {{0.0, 0.0, 1e-13, 1}, {1e-4, 0.0, 1e-13, 1}, {1e-3, 0.0, 1e-13, 1},
                         {1e-3, 1e-6, 1e-13, 1}, {5e-3, 1e-5, 1e-13, 1}};
    int nl = (int)(sizeof ladder / sizeof ladder[0]);
    fprintf(md, "## 3. Centre of mass of a shaken layer against a converged reference\n\n"
                "Quasi-2D 40 x 4, N = 6 (960 grains), Gamma = 7.2, f* = 0.9 (T = %.4f), %d drive "
                "cycles, %d seeds. Every run of one seed starts from the same bed (settled one "
                "cycle on a still plate with the default knobs, then put in with sim_set_state at "
                "rest at plate phase 0), so knob runs differ only by the knob. COM height is "
                "sampled %d times per cycle; the plate force follows from momentum balance, "
                "F = dP_z/dt + N g.\n\n",
            sqrt(6.0) / 0.9, C, nseeds, NX_SPC);
    nx_series *ref = calloc((size_t)nseeds, sizeof *ref);
    double **pos0 = calloc((size_t)nseeds, sizeof *pos0);
    size_t n0 = 0;
    for (int sd = 0; sd < nseeds; sd++) {
        char seed[32];
        snprintf(seed, sizeof seed, "layer.seed=%d", sd + 1);
        const char *base[] = {base_fixed[0], base_fixed[1], base_fixed[2], base_fixed[3],
                              base_fixed[4], seed};
        pos0[sd] = nx_settled(base, 6, &n0, err, sizeof err);
        if (!pos0[sd])
            return fprintf(stderr, "numerics: settle: %s\n", err), 1;
    }
    fprintf(md, "Reference ladder (first rung that runs every seed is the reference):\n\n"
                "| rest_speed | tc | root_tol | result | CPU s per cycle |\n|---|---|---|---|---|\n");
    int refk = -1;
    for (int l = 0; l < nl && refk < 0; l++) {
        int ok = 1;
        double cpu = 0;
        for (int sd = 0; sd < nseeds && ok; sd++) {
            char seed[32];
            snprintf(seed, sizeof seed, "layer.seed=%d", sd + 1);
            const char *base[] = {base_fixed[0], base_fixed[1], base_fixed[2], base_fixed[3],
                                  base_fixed[4], seed};
            nx_series_free(&ref[sd]);
            /* a rung that runs far slower than 50x the defaults is abandoned:
             * probing one cycle first bounds the cost of a failing rung */
            if (nx_layer_guarded(base, 6, &ladder[l], pos0[sd], C, NX_SPC, 4, 3.0 * C, &ref[sd])) {
                fprintf(md, "| %g | %g | %g | seed %d: %s (after %.3f cycles, %.1f CPU s) | |\n",
                        ladder[l].rest_speed, ladder[l].tc, ladder[l].root_tol, sd + 1, ref[sd].fail,
                        ref[sd].fail_cycle, ref[sd].cpu);
                ok = 0;
            }
            cpu += ref[sd].cpu / C / nseeds;
        }
        if (ok) {
            refk = l;
            fprintf(md, "| %g | %g | %g | runs: the reference | %.3g |\n", ladder[l].rest_speed,
                    ladder[l].tc, ladder[l].root_tol, cpu);
        }
    }
    if (refk < 0) {
        fprintf(md, "\nNo rung ran: no reference, no COM comparison.\n\n");
        return 0;
    }
    /* Perturbed reference: root_tol 1e-13 -> 1e-12 changes contact times by
     * ~1e-12; what remains after the first cycle is the chaos floor, below
     * which no knob error can be resolved by trajectory comparison. */
    nx_knobs kpert = ladder[refk];
    kpert.root_tol = 1e-12;
    /* The scan: one knob at a time from the defaults. */
    nx_knobs d = nx_defaults();
    nx_knobs scan[32];
    const char *knob_of[32];
    int ns = 0;
    const double rs[] = {0.5, 0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 0.001};
    const double tcs[] = {1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 1e-5, 0};
    const double rts[] = {1e-6, 1e-8, 1e-10, 1e-12};
    for (int i = 0; i < 8; i++, ns++) {
        scan[ns] = d;
        scan[ns].rest_speed = rs[i];
        knob_of[ns] = "rest_speed";
    }
    for (int i = 0; i < 7; i++, ns++) {
        scan[ns] = d;
        scan[ns].tc = tcs[i];
        knob_of[ns] = "tc";
    }
    for (int i = 0; i < 4; i++, ns++) {
        scan[ns] = d;
        scan[ns].root_tol = rts[i];
        knob_of[ns] = "root_tol";
    }
    scan[ns] = d;
    scan[ns].rest_stack = 0;
    knob_of[ns++] = "rest_stack";
    scan[ns] = kpert;
    knob_of[ns++] = "perturbed reference";
    nx_point *pt = calloc((size_t)ns, sizeof *pt);
    for (int i = 0; i < ns; i++) {
        pt[i].k = scan[i];
        pt[i].ok = 1;
        for (int sd = 0; sd < nseeds && pt[i].ok; sd++) {
            char seed[32];
            snprintf(seed, sizeof seed, "layer.seed=%d", sd + 1);
            const char *base[] = {base_fixed[0], base_fixed[1], base_fixed[2], base_fixed[3],
                                  base_fixed[4], seed};
            nx_series r;
            if (nx_layer_guarded(base, 6, &scan[i], pos0[sd], C, NX_SPC, 4, 3.0 * C, &r)) {
                pt[i].ok = 0;
                snprintf(pt[i].fail, sizeof pt[i].fail, "seed %d: %.900s (cycle %.3f)", sd + 1, r.fail,
                         r.fail_cycle);
            } else {
                nx_point_eval(&pt[i], &r, &ref[sd], nseeds);
            }
            nx_series_free(&r);
        }
    }
    nx_point refpt = {0};
    for (int sd = 0; sd < nseeds; sd++)
        nx_point_eval(&refpt, &ref[sd], &ref[sd], nseeds);
    double floor1 = pt[ns - 1].rms1, floordh = pt[ns - 1].dh;
    fprintf(md, "\nReference: rest_speed = %g, tc = %g, root_tol = %g, %.3g CPU s per cycle, "
                "%.1f collisions per grain per cycle. Chaos floor (the reference with root_tol "
                "1e-12 instead of 1e-13): first-cycle RMS %.3g sigma, |d<h>| %.3g sigma.\n\n"
                "Observables: **RMS1** = RMS difference of the COM height from the reference over "
                "the first cycle (%d samples; trajectories are still comparable there); "
                "**d<h>** = difference of the COM height averaged over all %d cycles; "
                "**d(land)** = difference of the circular-mean landing phase (phase of peak plate "
                "force, cycles where it exceeds 3 N g). Means over seeds.\n\n"
                "| knob | rest_speed | tc | root_tol | rest_stack | CPU s/cycle | collisions/grain/cycle "
                "| rest/grain/cycle | TC/grain/cycle | RMS1 | d<h> | d(land) |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|---|\n",
            ladder[refk].rest_speed, ladder[refk].tc, ladder[refk].root_tol, refpt.cpu, refpt.colls,
            floor1, floordh, NX_SPC, C);
    for (int i = 0; i < ns; i++) {
        if (!pt[i].ok) {
            fprintf(md, "| %s | %g | %g | %g | %d | failed: %s | | | | | | |\n", knob_of[i],
                    pt[i].k.rest_speed, pt[i].k.tc, pt[i].k.root_tol, pt[i].k.rest_stack, pt[i].fail);
            continue;
        }
        fprintf(md, "| %s | %g | %g | %g | %d | %.3g | %.1f | %.3g | %.3g | %.3g | %.3g | %.3g |\n",
                knob_of[i], pt[i].k.rest_speed, pt[i].k.tc, pt[i].k.root_tol, pt[i].k.rest_stack,
                pt[i].cpu, pt[i].colls, pt[i].rest, pt[i].tcel, pt[i].rms1, pt[i].dh, pt[i].dland);
    }
    /* The knee, computed: per knob, the cheapest setting whose 6-cycle
     * average is within 2x the chaos floor (no better can be resolved by
     * trajectory comparison), and its cost relative to the defaults. */
    double cpu_def = NAN;
    for (int i = 0; i < ns; i++)
        if (pt[i].ok && !strcmp(knob_of[i], "tc") && pt[i].k.tc == d.tc)
            cpu_def = pt[i].cpu;
    fprintf(md, "\nKnee (computed): the cheapest setting of each knob, the others at their "
                "defaults, whose d<h> is within 2x the chaos floor (%.3g sigma):\n\n", 2 * floordh);
    const char *kn3[3] = {"rest_speed", "tc", "root_tol"};
    for (int q = 0; q < 3; q++) {
        int best = -1;
        for (int i = 0; i < ns; i++)
            if (pt[i].ok && !strcmp(knob_of[i], kn3[q]) && pt[i].dh <= 2 * floordh &&
                (best < 0 || pt[i].cpu < pt[best].cpu))
                best = i;
        if (best < 0)
            fprintf(md, "- %s: none (with the other knobs at their defaults the error stays above "
                        "it whatever this knob)\n", kn3[q]);
        else
            fprintf(md, "- %s: rest_speed = %g, tc = %g, root_tol = %g: d<h> %.3g sigma, RMS1 %.3g "
                        "sigma, %.3g CPU s/cycle = %.2fx the defaults\n", kn3[q],
                    pt[best].k.rest_speed, pt[best].k.tc, pt[best].k.root_tol, pt[best].dh,
                    pt[best].rms1, pt[best].cpu, pt[best].cpu / cpu_def);
    }
    fprintf(md, "\nRecommended defaults and the reasons: docs/NUMERICS.md.\n\n");
    /* Plots: error against CPU per cycle, one curve per knob. */
    plot *p;
    if (plot_create(900, 1050, 3, &p, err, sizeof err))
        return fprintf(stderr, "numerics: %s\n", err), 1;
    const char *knobs[3] = {"rest_speed", "tc", "root_tol"};
    for (int q = 0; q < 3; q++) {
        double x[16], y1[16], y2[16], y3[16];
        size_t m = 0;
        for (int i = 0; i < ns; i++)
            if (pt[i].ok && !strcmp(knob_of[i], knobs[q])) {
                x[m] = pt[i].cpu;
                y1[m] = pt[i].rms1;
                y2[m] = pt[i].dh;
                y3[m] = pt[i].dland > 0 ? pt[i].dland : 1.0 / (2 * NX_SPC); /* resolution */
                m++;
            }
        char lab[64];
        snprintf(lab, sizeof lab, "%s", knobs[q]);
        nx_loglog(p, 0, x, y1, m, q, lab);
        nx_loglog(p, 1, x, y2, m, q, lab);
        nx_loglog(p, 2, x, y3, m, q, lab);
    }
    plot_hline(p, 0, log10(floor1), plot_style_line(0.4, 0.4, 0.4, 1, PLOT_DASHED), "chaos floor");
    plot_hline(p, 1, log10(floordh), plot_style_line(0.4, 0.4, 0.4, 1, PLOT_DASHED), "chaos floor");
    plot_hline(p, 2, log10(1.0 / NX_SPC), plot_style_line(0.4, 0.4, 0.4, 1, PLOT_DASHED),
               "sampling 1/128");
    plot_labels(p, 0, "COM height, first cycle: RMS difference from the reference",
                "log10 CPU s per cycle", "log10 RMS (sigma)");
    plot_labels(p, 1, "COM height averaged over the cycles: difference from the reference",
                "log10 CPU s per cycle", "log10 |d<h>| (sigma)");
    plot_labels(p, 2, "landing phase (peak plate force): difference from the reference",
                "log10 CPU s per cycle", "log10 |d phase| (cycles)");
    for (int q = 0; q < 3; q++)
        plot_legend(p, q, PLOT_TOP_RIGHT);
    int rc = nx_write(p, o, "com_error.png", md, "COM error against CPU per cycle");
    plot_destroy(p);
    /* The trajectories themselves for seed 1: reference, defaults, loosest rest_speed. */
    if (!rc) {
        nx_series rd, rl;
        const char *base[] = {base_fixed[0], base_fixed[1], base_fixed[2], base_fixed[3],
                              base_fixed[4], "layer.seed=1"};
        nx_knobs loose = d;
        loose.rest_speed = 0.5;
        if (!nx_layer_guarded(base, 6, &d, pos0[0], C, NX_SPC, 4, 3.0 * C, &rd) &&
            !nx_layer_guarded(base, 6, &loose, pos0[0], C, NX_SPC, 4, 3.0 * C, &rl) &&
            !plot_create(900, 450, 1, &p, err, sizeof err)) {
            size_t m = (size_t)C * NX_SPC;
            double *x = malloc(m * sizeof *x);
            for (size_t j = 0; j < m; j++)
                x[j] = (j + 1.0) / NX_SPC;
            plot_line(p, 0, x, ref[0].zc, m, plot_style_line(0, 0, 0, 2.5, PLOT_SOLID), "reference");
            plot_line(p, 0, x, rd.zc, m, plot_style_line(0.1, 0.3, 0.75, 1.3, PLOT_SOLID),
                      "defaults");
            plot_line(p, 0, x, rl.zc, m, plot_style_line(0.8, 0.2, 0.15, 1.3, PLOT_DASHED),
                      "rest_speed = 0.5");
            plot_labels(p, 0, "COM height of the 40 x 4 layer, seed 1", "t / T", "z_COM (sigma)");
            rc = nx_write(p, o, "com_trajectory.png", md, "COM trajectories");
            plot_destroy(p);
            free(x);
        }
        nx_series_free(&rd);
        nx_series_free(&rl);
    }
    for (int sd = 0; sd < nseeds; sd++) {
        nx_series_free(&ref[sd]);
        free(pos0[sd]);
    }
    free(ref);
    free(pos0);
    free(pt);
    return rc;
}

/* ---------- 3b. where the knobs cost: a bed that never leaves the plate ---------- */

/* Gamma = 0.8 < 1: the layer stays on the plate, compacted; Zeno chatter on
 * the plate and in the stack is all there is, so this is where rest_speed
 * and tc buy speed. Error: the mean COM height over the last cycle against
 * the pure-Walton run (tc = 0, rest_speed = 0) when that one finishes. */
static int nx_exp_bed(const nx_opts *o, FILE *md)
{
    char err[NX_ERR];
    int C = o->quick ? 2 : 3;
    const char *base[] = {"layer.lx=8", "layer.ly=8", "layer.depth=6", "drive.gamma=0.8",
                          "drive.fstar=0.9", "layer.seed=1", "run.settle_cycles=1"};
    size_t n0;
    double *pos0 = nx_settled(base, 6, &n0, err, sizeof err);
    if (!pos0)
        return fprintf(stderr, "numerics: settle: %s\n", err), 1;
    nx_knobs d = nx_defaults();
    nx_knobs scan[24];
    int ns = 0;
    scan[ns++] = (nx_knobs){0.0, 0.0, 1e-13, 1};
    scan[ns++] = (nx_knobs){1e-3, 1e-5, 1e-13, 1}; /* fallback reference */
    const double rs[] = {0.5, 0.2, 0.05, 0.01, 1e-3, 0};
    const double tcs[] = {1e-2, 3e-3, 1e-4, 1e-5, 0};
    for (int i = 0; i < 6; i++) {
        scan[ns] = d;
        scan[ns++].rest_speed = rs[i];
    }
    for (int i = 0; i < 5; i++) {
        scan[ns] = d;
        scan[ns++].tc = tcs[i];
    }
    scan[ns] = d;
    scan[ns++].rest_stack = 0;
    scan[ns] = d;
    scan[ns + 1] = d;
    scan[ns + 1].rest_speed = 1e-3;
    fprintf(md, "## 3b. Where the knobs cost: a bed at Gamma = 0.8 (it never leaves the plate)\n\n"
                "8 x 8, N = 6 (384 grains), f* = 0.9, %d cycles after one settling cycle that each "
                "run does with its own knobs (not timed); CPU budget 3 s per cycle. The last two "
                "rows start instead from the bed settled with the defaults, put in at rest with "
                "sim_set_state (the start of section 3). dz = mean COM height over the last cycle "
                "minus that of the first reference row that finished (pure Walton: tc = 0, "
                "rest_speed = 0; else rest_speed = 1e-3, tc = 1e-5).\n\n"
                "| rest_speed | tc | rest_stack | result | CPU s/cycle | collisions/grain/cycle | "
                "rest/grain/cycle | TC/grain/cycle | mean z_COM, last cycle | dz |\n"
                "|---|---|---|---|---|---|---|---|---|---|\n", C);
    double zref = NAN;
    double x[2][8], y[2][8];
    int m[2] = {0, 0};
    for (int i = 0; i < ns + 2; i++) {
        nx_series r;
        /* rows < ns: each knob settles the bed itself (as gransim runs it);
         * the last two rows start from the bed settled with the defaults and
         * put in at rest with sim_set_state, as section 3 does */
        int rc = i < ns ? nx_layer_guarded(base, 7, &scan[i], NULL, C, NX_SPC, 1, 3.0 * C, &r)
                        : nx_layer_guarded(base, 6, &scan[i], pos0, C, NX_SPC, 1, 3.0 * C, &r);
        if (rc) {
            fprintf(md, "| %g | %g | %d | %s**failed** at cycle %.4f after %.1f CPU s: %s | | | | | | |\n",
                    scan[i].rest_speed, scan[i].tc, scan[i].rest_stack,
                    i < ns ? "" : "set_state start: ", r.fail_cycle, r.cpu, r.fail);
            nx_series_free(&r);
            continue;
        }
        double z = nx_mean(r.zc + (size_t)(C - 1) * r.spc, (size_t)r.spc);
        if (i <= 1 && !isfinite(zref)) /* the first reference rung that finished */
            zref = z;
        double cpu = r.cpu / C;
        fprintf(md, "| %g | %g | %d | %s | %.3g | %.1f | %.3g | %.3g | %.5f | %.2g |\n",
                scan[i].rest_speed, scan[i].tc, scan[i].rest_stack,
                i < ns ? "ok" : "ok (set_state start)", cpu,
                (double)(r.cnt.pair + r.cnt.plate + r.cnt.wall) / r.n / C,
                (double)r.cnt.rest / r.n / C, (double)r.cnt.tc_elastic / r.n / C, z, z - zref);
        int q = (i >= 2 && i <= 7) ? 0 : (i >= 8 && i <= 12) ? 1 : -1;
        if (q >= 0 && isfinite(zref) && m[q] < 8) {
            x[q][m[q]] = cpu;
            y[q][m[q]++] = fabs(z - zref) > 1e-6 ? fabs(z - zref) : 1e-6;
        }
        nx_series_free(&r);
    }
    free(pos0);
    if (!isfinite(zref))
        return 0;
    plot *p;
    if (plot_create(900, 420, 1, &p, err, sizeof err))
        return fprintf(stderr, "numerics: %s\n", err), 1;
    nx_loglog(p, 0, x[0], y[0], m[0], 0, "rest_speed (tc = 1e-3)");
    nx_loglog(p, 0, x[1], y[1], m[1], 1, "tc (rest_speed = 0.05)");
    plot_labels(p, 0, "bed at Gamma = 0.8: COM height error against CPU (floor 1e-6)",
                "log10 CPU s per cycle", "log10 |dz| (sigma)");
    int rc = nx_write(p, o, "bed_error.png", md, "bed error against CPU");
    plot_destroy(p);
    return rc;
}

/* ---------- 4. statistical error, wavelength, sensitivity ---------- */

typedef struct nx_summary {
    double h, h_se, land, land_se, contact, contact_se, lambda, lambda_se, cpu, colls, rest, tcel;
    int kpk;
} nx_summary;

/* Means over cycles [c0, C) and their standard errors by blocks of 4 cycles
 * (the f/4 state repeats every 2 cycles; 4-cycle blocks cover two periods).
 * The wavelength's error is the spread of per-block wavelengths / sqrt(#blocks). */
static void nx_summarize(const nx_series *r, int c0, nx_summary *s)
{
    int C = r->cycles, n = C - c0;
    double *h = malloc(C * sizeof *h), *l = malloc(C * sizeof *l), *cf = malloc(C * sizeof *cf);
    nx_cycle_obs(r, h, l, cf);
    s->h = nx_mean(h + c0, n);
    s->h_se = nx_block_se(h + c0, n, 4);
    s->land = nx_circ_mean(l + c0, n);
    /* landing phases stay well inside (0, 1) here; unwrap about the mean */
    for (int c = c0; c < C; c++)
        if (isfinite(l[c]))
            l[c] = s->land + (l[c] - s->land - round(l[c] - s->land));
    s->land_se = nx_block_se(l + c0, n, 4);
    s->contact = nx_mean(cf + c0, n);
    s->contact_se = nx_block_se(cf + c0, n, 4);
    double kpk;
    s->lambda = nx_wavelength(r, c0, C, &kpk);
    s->kpk = (int)kpk;
    int nbk = n / 8;
    double *lb = malloc((size_t)(nbk > 0 ? nbk : 1) * sizeof *lb);
    for (int b = 0; b < nbk; b++)
        lb[b] = nx_wavelength(r, c0 + 8 * b, c0 + 8 * b + 8, NULL);
    s->lambda_se = nbk >= 3 ? nx_window_sd(lb, nbk, 1) / sqrt(nbk) : NAN;
    s->cpu = r->cpu / C;
    s->colls = (double)(r->cnt.pair + r->cnt.plate + r->cnt.wall) / r->n / C;
    s->rest = (double)r->cnt.rest / r->n / C;
    s->tcel = (double)r->cnt.tc_elastic / r->n / C;
    free(h);
    free(l);
    free(cf);
    free(lb);
}

static int nx_exp_stat(const nx_opts *o, FILE *md)
{
    char err[NX_ERR];
    int Clong = o->quick ? 60 : 160, Cs = o->quick ? 30 : 70, c0 = 10;
    const char *base[] = {"layer.lx=80", "layer.ly=4", "layer.depth=6", "drive.gamma=7.2",
                          "drive.fstar=0.9", "layer.seed=1"};
    size_t n0;
    double *pos0 = nx_settled(base, 6, &n0, err, sizeof err);
    if (!pos0)
        return fprintf(stderr, "numerics: settle: %s\n", err), 1;
    double lam_th = 6.0 * (1.0 + 1.1 * pow(0.9, -1.32));
    fprintf(md, "## 4. Statistical error, pattern wavelength, sensitivity\n\n"
                "Quasi-2D 80 x 4, N = 6 (1920 grains), Gamma = 7.2, f* = 0.9, from a settled bed; "
                "the first %d cycles (pattern onset) are discarded. Per cycle: the mean COM height "
                "<h>, the landing phase (peak plate force, when above 3 N g), the contact "
                "fraction (plate force > 0.05 N g), and the power spectrum of the top surface "
                "(highest grain top above the plate in each unit bin of x, direct DFT, 4 frames "
                "per cycle). Wavelength = 80 / k, k the power-weighted wavenumber of the peak and "
                "its neighbours (resolution: k is an integer multiple of 2 pi / 80, so a single "
                "k = 6 means lambda = 13.3); the paper's fit lambda/H = 1 + 1.1 f*^-1.32 gives "
                "%.2f sigma here.\n\n",
            c0, lam_th);
    nx_series lr;
    nx_knobs d = nx_defaults();
    if (nx_layer_guarded(base, 6, &d, pos0, Clong, NX_SPC, 4, 10.0 * Clong, &lr)) {
        fprintf(md, "The long run failed: %s (cycle %.3f)\n\n", lr.fail, lr.fail_cycle);
        nx_series_free(&lr);
        free(pos0);
        return 0;
    }
    int C = Clong, n = C - c0;
    double *h = malloc(C * sizeof *h), *l = malloc(C * sizeof *l), *cf = malloc(C * sizeof *cf);
    nx_cycle_obs(&lr, h, l, cf);
    nx_summary S;
    nx_summarize(&lr, c0, &S);
    for (int c = c0; c < C; c++)
        if (isfinite(l[c]))
            l[c] = S.land + (l[c] - S.land - round(l[c] - S.land));
    int landed = 0;
    for (int c = c0; c < C; c++)
        landed += isfinite(l[c]);
    /* Statistical error of a run of w cycles: spread of w-cycle window means. */
    fprintf(md, "### Statistical error against the number of cycles (defaults, %d cycles after "
                "onset, %.3g CPU s per cycle)\n\n"
                "Means: <h> = %.4f +- %.4f sigma, landing phase = %.4f +- %.4f (landed in %d of %d "
                "cycles), contact fraction = %.4f +- %.4f, lambda = %.2f +- %.2f sigma (peak k = %d); "
                "+- is the standard error by 4-cycle blocks (lambda: 8-cycle blocks).\n\n"
                "| cycles w | sd of w-cycle means: <h> | landing phase | contact fraction | lambda |\n"
                "|---|---|---|---|---|\n",
            n, S.cpu, S.h, S.h_se, S.land, S.land_se, landed, n, S.contact, S.contact_se, S.lambda,
            S.lambda_se, S.kpk);
    double ws[8], sh[8], sl[8], sc[8], sla[8];
    int nw = 0;
    for (int w = 2; w <= n / 3 && nw < 8; w *= 2, nw++) {
        ws[nw] = w;
        sh[nw] = nx_window_sd(h + c0, n, w);
        sl[nw] = nx_window_sd(l + c0, n, w);
        sc[nw] = nx_window_sd(cf + c0, n, w);
        int m = n / w;
        double *lw = malloc((size_t)m * sizeof *lw);
        for (int b = 0; b < m; b++)
            lw[b] = nx_wavelength(&lr, c0 + b * w, c0 + b * w + w, NULL);
        sla[nw] = nx_window_sd(lw, m, 1);
        free(lw);
        fprintf(md, "| %d | %.3g | %.3g | %.3g | %.3g |\n", w, sh[nw], sl[nw], sc[nw], sla[nw]);
    }
    plot *p;
    if (plot_create(900, 900, 2, &p, err, sizeof err))
        return fprintf(stderr, "numerics: %s\n", err), 1;
    nx_loglog(p, 0, ws, sh, nw, 0, "<h> (sigma)");
    nx_loglog(p, 0, ws, sl, nw, 1, "landing phase (cycles)");
    nx_loglog(p, 0, ws, sc, nw, 2, "contact fraction");
    nx_loglog(p, 0, ws, sla, nw, 3, "lambda (sigma)");
    if (nw > 0) { /* w^-1/2 guide through the first <h> point */
        double gx[2] = {log10(ws[0]), log10(ws[nw - 1])};
        double gy[2] = {log10(sh[0]), log10(sh[0]) - 0.5 * (gx[1] - gx[0])};
        plot_line(p, 0, gx, gy, 2, plot_style_line(0.4, 0.4, 0.4, 1, PLOT_DASHED), "w^-1/2");
    }
    plot_labels(p, 0, "statistical error of a run of w cycles (sd of w-cycle means)",
                "log10 w (cycles)", "log10 sd");
    plot_legend(p, 0, PLOT_BOTTOM_LEFT);
    /* the averaged top-surface spectrum */
    double *kx = malloc(lr.nk * sizeof *kx), *P = calloc(lr.nk, sizeof *P);
    for (int k = 0; k < lr.nk; k++) {
        kx[k] = lr.lx / (k + 1.0);
        for (int c = c0; c < C; c++)
            P[k] += lr.psd[(size_t)c * lr.nk + k] / n;
    }
    double *lk = malloc(lr.nk * sizeof *lk), *lP = malloc(lr.nk * sizeof *lP);
    nx_log10v(kx, lk, lr.nk);
    nx_log10v(P, lP, lr.nk);
    plot_line(p, 1, lk, lP, lr.nk, plot_style_line(0.1, 0.3, 0.75, 1.5, PLOT_SOLID), "defaults");
    plot_vline(p, 1, log10(lam_th), plot_style_line(0.8, 0.2, 0.15, 1, PLOT_DASHED),
               "1 + 1.1 f*^-1.32");
    plot_labels(p, 1, "top-surface power spectrum, 80 x 4, cycles after onset",
                "log10 wavelength 80/k (sigma)", "log10 power (sigma^2)");
    int rc = nx_write(p, o, "statistics.png", md, "statistical error and spectrum");
    plot_destroy(p);
    free(kx);
    free(P);
    free(lk);
    free(lP);
    /* Sensitivity: rest_speed and tc a decade either side of the defaults. */
    fprintf(md, "\n### Sensitivity to rest_speed and tc (a decade around the defaults)\n\n"
                "Same bed, %d cycles, cycles >= %d averaged (the defaults row uses the first %d "
                "cycles of the long run, so all rows average the same number of cycles). "
                "+- = standard error by 4-cycle blocks (lambda: 8-cycle blocks); the last row is "
                "the pure-Walton reference of section 3.\n\n"
                "| rest_speed | tc | <h> | landing phase | contact fraction | lambda (peak k) | "
                "CPU s/cycle | collisions/grain/cycle | rest/grain/cycle | TC/grain/cycle |\n"
                "|---|---|---|---|---|---|---|---|---|---|\n",
            Cs, c0, Cs);
    nx_knobs sens[7] = {d, d, d, d, d, d, {0.0, 0.0, 1e-13, 1}};
    sens[1].rest_speed = 0.005;
    sens[2].rest_speed = 0.5;
    sens[3].tc = 1e-4;
    sens[4].tc = 1e-2;
    sens[5].tc = 1e-5; /* and the last row: the reference of section 3 (pure Walton) */
    nx_summary s0;
    for (int i = 0; i < 7; i++) {
        nx_summary s;
        nx_series r;
        if (i == 0) {
            nx_series cut = lr;
            cut.cycles = Cs; /* first Cs cycles of the long run; counters scaled below */
            nx_summarize(&cut, c0, &s);
            s.cpu = S.cpu;
            s.colls = S.colls;
            s.rest = S.rest;
            s.tcel = S.tcel;
            s0 = s;
        } else {
            if (nx_layer_guarded(base, 6, &sens[i], pos0, Cs, NX_SPC, 4, 3.0 * Cs, &r)) {
                fprintf(md, "| %g | %g | failed: %s (cycle %.3f) | | | | | | | |\n",
                        sens[i].rest_speed, sens[i].tc, r.fail, r.fail_cycle);
                nx_series_free(&r);
                continue;
            }
            nx_summarize(&r, c0, &s);
            nx_series_free(&r);
        }
        char flag[4][8] = {"", "", "", ""};
        if (i > 0) {
            /* "*": beyond 2 block SEs; "**": also beyond 2 sqrt(2) times the
             * conservative error (sd of the longest window means), which holds
             * even with the slow pattern correlations the block SE misses. */
            double dv[4] = {fabs(s.h - s0.h), nx_phase_dist(s.land, s0.land),
                            fabs(s.contact - s0.contact), fabs(s.lambda - s0.lambda)};
            double se[4] = {hypot(s.h_se, s0.h_se), hypot(s.land_se, s0.land_se),
                            hypot(s.contact_se, s0.contact_se), hypot(s.lambda_se, s0.lambda_se)};
            double cons[4] = {sh[nw - 1], sl[nw - 1], sc[nw - 1], sla[nw - 1]};
            for (int q = 0; q < 4; q++) {
                if (dv[q] > 2 * se[q])
                    strcpy(flag[q], " *");
                if (dv[q] > 2 * se[q] && dv[q] > 2 * sqrt(2.0) * cons[q])
                    strcpy(flag[q], " **");
            }
        }
        fprintf(md, "| %g | %g | %.4f +- %.4f%s | %.4f +- %.4f%s | %.4f +- %.4f%s | %.2f +- %.2f (%d)%s | "
                    "%.3g | %.1f | %.3g | %.3g |\n",
                sens[i].rest_speed, sens[i].tc, s.h, s.h_se, flag[0], s.land, s.land_se, flag[1],
                s.contact, s.contact_se, flag[2], s.lambda, s.lambda_se, s.kpk, flag[3], s.cpu,
                s.colls, s.rest, s.tcel);
    }
    fprintf(md, "\n`*` marks a difference from the defaults row larger than twice the combined "
                "block standard error; `**` one that is also larger than 2 sqrt(2) times the "
                "conservative error of a run (the sd of %d-cycle window means of the long run: "
                "<h> %.3g, landing phase %.3g, contact fraction %.3g, lambda %.3g). Only `**` "
                "differences are resolved: the table above shows the sd of window means falling "
                "much slower than w^-1/2, so the 4-cycle block SE understates the error.\n\n",
            nw > 0 ? (int)ws[nw - 1] : 0, sh[nw - 1], sl[nw - 1], sc[nw - 1], sla[nw - 1]);
    nx_series_free(&lr);
    free(h);
    free(l);
    free(cf);
    free(pos0);
    return rc;
}

/* ---------- 5. stiff and extreme scenes ---------- */

typedef struct nx_stiff {
    const char *name;
    const char *sets[12];
    int nsets;
    int place; /* 0: the scene's own placement; 1: grazing plate; 2: grazing wall, riding; 3: in flight */
} nx_stiff;

/* Grazing placements: a grain a gap of 1e-13 (below root_tol) from the plate
 * moving tangentially, or a grain 1e-13 inside the cylinder wall moving
 * along its tangent (a straight tangent leaves the circle at once: the
 * engine must bounce it, not lose it or spin on one instant). */
static int nx_stiff_place(sim *s, int place, const scene *sc, char *err, size_t errlen)
{
    size_t n = sim_count(s);
    double *p = malloc(3 * n * sizeof *p), *v = calloc(3 * n, sizeof *v);
    sim_state(s, p, NULL, NULL);
    if (place == 1) {
        p[2] = 0.5 + 1e-13;
        v[0] = 1.0;
        v[2] = -1e-9;
    } else if (place == 2 || place == 3) {
        double R = 0.5 * sc->diameter - 0.5 - 1e-13;
        p[0] = R;
        p[1] = 0.0;
        p[2] = place == 2 ? 0.5 + 1e-13 : 0.8;
        v[0] = 0.0;
        v[1] = 1.0;
    }
    int rc = sim_set_state(s, p, v, NULL, err, errlen);
    free(p);
    free(v);
    return rc;
}

/* The outcome of one stiff scene (fixed size: it crosses a pipe). */
typedef struct nx_stiff_res {
    int rc;
    size_t n0, n;
    double cycles, cpu, T, tc;
    sim_counters cnt;
    char err[NX_ERR];
} nx_stiff_res;

static void nx_stiff_one(const nx_stiff *cs, const char *cyc, nx_stiff_res *res)
{
    static scene sc;
    memset(res, 0, sizeof *res);
    const char *sets[24] = {"layer.lx=8", "layer.ly=8", "layer.depth=6", "run.settle_cycles=1",
                            cyc, "numerics.check_every=1000"};
    int n = 6;
    for (int j = 0; j < cs->nsets; j++)
        sets[n++] = cs->sets[j];
    if ((res->rc = scene_load(&sc, NULL, sets, n, res->err, sizeof res->err)))
        return;
    double c0 = nx_cpu();
    sim *s = sim_create(&sc, res->err, sizeof res->err);
    if (!s) {
        res->rc = 1;
        return;
    }
    res->n0 = sim_count(s);
    int rc = cs->place ? nx_stiff_place(s, cs->place, &sc, res->err, sizeof res->err) : 0;
    if (!rc)
        rc = sim_run(s, NULL, NULL, NULL, NULL, res->err, sizeof res->err);
    if (!rc)
        rc = sim_check(s, res->err, sizeof res->err);
    res->n = sim_count(s);
    if (!rc && res->n != res->n0) {
        snprintf(res->err, sizeof res->err, "grain count %zu -> %zu", res->n0, res->n);
        rc = 1;
    }
    res->rc = rc;
    res->cpu = nx_cpu() - c0;
    res->T = scene_period(&sc);
    res->tc = sc.tc;
    res->cycles = sim_time(s) / res->T;
    res->cnt = *sim_get_counters(s);
    sim_destroy(s);
}

/* Run one scene in a child under RLIMIT_CPU (see nx_layer_guarded). */
static void nx_stiff_guarded(const nx_stiff *cs, const char *cyc, double cpu_limit,
                             nx_stiff_res *res)
{
    int fd[2];
    fflush(NULL);
    if (pipe(fd)) {
        nx_stiff_one(cs, cyc, res);
        return;
    }
    pid_t pid = fork();
    if (pid == 0) {
        close(fd[0]);
        struct rlimit rl = {(rlim_t)cpu_limit, (rlim_t)cpu_limit + 1};
        setrlimit(RLIMIT_CPU, &rl);
        nx_stiff_one(cs, cyc, res);
        _exit(nx_full_write(fd[1], res, sizeof *res) ? 3 : 0);
    }
    close(fd[1]);
    memset(res, 0, sizeof *res);
    if (pid < 0 || nx_full_read(fd[0], res, sizeof *res)) {
        res->rc = 1;
        snprintf(res->err, sizeof res->err, "no result (killed by the CPU limit of %.0f s?)",
                 cpu_limit);
        res->cpu = cpu_limit;
    }
    close(fd[0]);
    int st = 0;
    if (pid > 0)
        waitpid(pid, &st, 0);
    if (pid > 0 && WIFSIGNALED(st))
        snprintf(res->err, sizeof res->err,
                 "killed by the CPU limit of %.0f s (signal %d); the stall guard did not fire",
                 cpu_limit, WTERMSIG(st));
}

static int nx_exp_stiff(const nx_opts *o, FILE *md)
{
    const char *cyc = o->quick ? "run.cycles=3" : "run.cycles=8";
    double limit = o->quick ? 10 : 30;
    static const nx_stiff cases[] = {
        {"static bed (Gamma = 0)", {"drive.gamma=0"}, 1, 0},
        {"Gamma = 0.8", {"drive.gamma=0.8"}, 1, 0},
        {"Gamma = 0.8, rest_stack = 0", {"drive.gamma=0.8", "numerics.rest_stack=0"}, 2, 0},
        {"Gamma = 14", {"drive.gamma=14"}, 1, 0},
        {"Gamma = 20", {"drive.gamma=20"}, 1, 0},
        {"Gamma = 20, N = 20", {"drive.gamma=20", "layer.depth=20", "layer.lx=5", "layer.ly=5"}, 4, 0},
        {"e0 = 0.1", {"material.e0=0.1", "drive.gamma=3"}, 2, 0},
        {"e0 = 0.1, Gamma = 7.2", {"material.e0=0.1", "drive.gamma=7.2"}, 2, 0},
        {"N = 30", {"layer.depth=30", "layer.lx=4", "layer.ly=4", "drive.gamma=7.2"}, 4, 0},
        {"mu = 0, N = 20", {"material.mu=0", "layer.depth=20", "layer.lx=5", "layer.ly=5",
                            "drive.gamma=7.2"}, 5, 0},
        {"mu = 1, N = 20", {"material.mu=1", "layer.depth=20", "layer.lx=5", "layer.ly=5",
                            "drive.gamma=7.2"}, 5, 0},
        {"jump Gamma 2 -> 10", {"drive.protocol=2 until 2, 10"}, 1, 0},
        /* one-grain scenes: f* scaled by sqrt(depth/6) so that T is that of N = 6 */
        {"grazing plate contact (1 grain)", {"layer.depth=0.0156", "drive.gamma=0",
                                             "drive.fstar=0.0459"}, 3, 1},
        {"grazing wall contact riding the plate (1 grain, D = 8)",
         {"layer.geometry=cylinder", "layer.diameter=8", "layer.depth=0.02", "drive.gamma=0",
          "drive.fstar=0.052"}, 5, 2},
        {"grazing wall contact riding the plate, mu = 0",
         {"layer.geometry=cylinder", "layer.diameter=8", "layer.depth=0.02", "drive.gamma=0",
          "drive.fstar=0.052", "material.mu=0"}, 6, 2},
        {"grazing wall contact in flight (1 grain, D = 8, z = 0.8)",
         {"layer.geometry=cylinder", "layer.diameter=8", "layer.depth=0.02", "drive.gamma=0",
          "drive.fstar=0.052"}, 5, 3},
        {"dense layer in a cylinder (D = 10, N = 12, Gamma = 2)",
         {"layer.geometry=cylinder", "layer.diameter=10", "layer.depth=12", "drive.gamma=2"}, 4, 0},
        {"dense layer in a cylinder (D = 10, N = 12, Gamma = 7.2)",
         {"layer.geometry=cylinder", "layer.diameter=10", "layer.depth=12", "drive.gamma=7.2"}, 4, 0},
    };
    int nc = (int)(sizeof cases / sizeof cases[0]);
    fprintf(md, "## 5. Stiff and extreme scenes\n\n"
                "Default knobs, 8 x 8 box and N = 6 unless stated, f* = 0.9, one settling cycle "
                "then %s, invariant checker every 1000 events ([numerics] check_every) and once "
                "at the end, grain count checked. Each scene runs in a child process under a CPU "
                "limit of %.0f s. Per-cycle counts include the settling cycle. Bound: collisions "
                "per grain per cycle < T/t_c (the TC-limited chatter ceiling, as in "
                "tests/engine/test_sim.c).\n\n"
                "| scene | grains | result | events/cycle | collisions/grain/cycle | bound T/tc | "
                "rest | tc_elastic | wall | CPU s | CPU s/cycle |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|\n",
            cyc + 4, limit);
    for (int k = 0; k < nc; k++) {
        nx_stiff_res r;
        nx_stiff_guarded(&cases[k], cyc, limit, &r);
        double cycles = r.cycles > 0 ? r.cycles : NAN;
        double per = (double)(r.cnt.pair + r.cnt.plate + r.cnt.wall) / (double)r.n0 / cycles;
        double bound = r.T / r.tc;
        char res[NX_ERR + 64];
        if (r.rc && r.n0 == 0) { /* killed: nothing was measured */
            fprintf(md, "| %s | - | **FAILED**: %s | - | - | - | - | - | - | > %.0f | - |\n",
                    cases[k].name, r.err, limit);
            continue;
        }
        if (r.rc)
            snprintf(res, sizeof res, "**FAILED** at cycle %.4f: %s", cycles, r.err);
        else
            snprintf(res, sizeof res, "%s", per < bound ? "ok" : "**over the bound**");
        fprintf(md, "| %s | %zu | %s | %.4g | %.1f | %.0f | %llu | %llu | %llu | %.3g | %.3g |\n",
                cases[k].name, r.n0, res, (double)r.cnt.events / cycles, per, bound,
                (unsigned long long)r.cnt.rest, (unsigned long long)r.cnt.tc_elastic,
                (unsigned long long)r.cnt.wall, r.cpu, r.cpu / cycles);
        fflush(md);
    }
    fprintf(md, "\n");
    return 0;
}

/* ---------- main ---------- */

static int nx_usage(void)
{
    fprintf(stderr, "usage: numerics [--quick] [--out DIR] [--only bounce,gas,com,bed,stat,stiff]\n");
    return 2;
}

int main(int argc, char **argv)
{
    nx_opts o = {0};
    snprintf(o.out, sizeof o.out, "tests/bench/numerics");
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--quick"))
            o.quick = 1;
        else if (!strcmp(argv[i], "--out") && i + 1 < argc)
            snprintf(o.out, sizeof o.out, "%s", argv[++i]);
        else if (!strcmp(argv[i], "--only") && i + 1 < argc)
            snprintf(o.only, sizeof o.only, "%s", argv[++i]);
        else if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            nx_usage();
            return 0;
        } else {
            fprintf(stderr, "numerics: %s: unknown option\n", argv[i]);
            return nx_usage();
        }
    }
    char path[1024];
    snprintf(path, sizeof path, "%s/REPORT.md", o.out);
    FILE *md = fopen(path, "w");
    if (!md) {
        fprintf(stderr, "numerics: %s: cannot write\n", path);
        return 1;
    }
    time_t now = time(NULL);
    char stamp[64];
    strftime(stamp, sizeof stamp, "%Y-%m-%d %H:%M UTC", gmtime(&now));
    fprintf(md, "# Numerics: error against run time, and the stiff and extreme cases\n\n"
                "Generated by `tools/numerics_report.sh%s` (tools/numerics.c) on %s. CPU times "
                "are clock() of one process on a shared 2-core machine; treat them as +-20%%. "
                "Interpretation and recommended defaults: docs/NUMERICS.md.\n\n",
            o.quick ? " --quick" : "", stamp);
    double c0 = nx_cpu();
    int rc = 0;
    struct {
        const char *name;
        int (*fn)(const nx_opts *, FILE *);
    } exps[] = {{"bounce", nx_exp_bounce}, {"gas", nx_exp_gas}, {"com", nx_exp_com},
                {"bed", nx_exp_bed},       {"stat", nx_exp_stat},
                {"stiff", nx_exp_stiff}};
    for (int e = 0; e < 6 && !rc; e++)
        if (nx_wants(&o, exps[e].name)) {
            double t0 = nx_cpu();
            rc = exps[e].fn(&o, md);
            fprintf(stderr, "numerics: %s done, %.1f CPU s\n", exps[e].name, nx_cpu() - t0);
            fflush(md);
        }
    struct rusage ru;
    getrusage(RUSAGE_CHILDREN, &ru);
    double child = (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
                   (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
    fprintf(md, "\nTotal CPU of this report: %.1f s (this process) + %.1f s (runs in child "
                "processes).\n", nx_cpu() - c0, child);
    if (fclose(md) || rc) {
        fprintf(stderr, "numerics: the report is incomplete\n");
        return 1;
    }
    return 0;
}
