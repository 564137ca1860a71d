/* granstat: analyses of a run store sim.h5 (docs/FORMAT.md, docs/GRANSTAT.md).
 *
 *   granstat sim.h5 psd|wavelength|com|landings|phase|bubbles [options]
 *            [-o out.csv] [--plot out.png]
 *
 * Moon et al., PRE 65, 011301 (2002): psd is Fig. 8, com Fig. 7(b), phase and
 * bubbles locate Gamma_pb (section IV), wavelength checks
 * lambda/H = 1 + 1.1 f*^-1.32 (Bizon et al. 1998). The CSV goes to -o (or
 * stdout); a summary of '# key: value' lines goes to stdout.
 *
 * Exit status: 0 done, 1 a failure (unreadable data, cannot write), 2 bad
 * arguments or input file (one line naming the file or option).
 */
#include "granstat_args.h"
#include "granstat_fig.h"
#include "granstat_psd.h"
#include "h5md_si.h"
#include "outfile.h"
#include "phys.h"
#include "stat_cols.h"
#include "stat_file.h"
#include "stat_land.h"
#include "stat_psd.h"
#include "stat_phase.h"
#include "stat_spec.h"
#include "stat_strobe.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------------- helpers */

/* ---------------------------------------------------------------- helpers:
 * gsa_open_csv, gsa_finish_csv and gsa_summary (granstat_args.c) */

/* ---------------------------------------------------------------- com */

static int cmd_com(sfile *f, const gsa_opts *o)
{
    const sfile_info *in = sfile_get_info(f);
    char err[ERRLEN];
    if (!in->has_positions)
        return gsa_bad("%s: com needs particle positions (scene [output] store = positions)",
                       sfile_path(f));
    double xs[MAX_X];
    int nw = o->nx_list;
    if (nw)
        memcpy(xs, o->xs, nw * sizeof *xs);
    else {
        /* Default: a quarter and three quarters across (cylinders start at -D/2). */
        double x0 = in->geom.cylinder ? -0.5 * in->geom.lx : 0;
        nw = 2;
        xs[0] = x0 + 0.25 * in->geom.lx;
        xs[1] = x0 + 0.75 * in->geom.lx;
    }
    int64_t T = in->nframes;
    double *t = malloc(T * sizeof *t), *zp = malloc(T * sizeof *zp);
    double *z = malloc((size_t)T * (nw + 1) * sizeof *z);
    int rc = 1;
    if (!t || !zp || !z) {
        rc = gsa_failure("out of memory");
        goto done;
    }
    int64_t m = land_com_series(f, xs, nw, o->width, o->from, t, zp, z, err, sizeof err);
    if (m < 0) {
        rc = gsa_failure(err);
        goto done;
    }
    while (m > 0 && t[m - 1] >= o->to) /* --to: the frames before cycle C (t in cycles) */
        m--;
    if (m == 0) {
        rc = gsa_bad("%s: com: no frame between cycle %g and %g", sfile_path(f), o->from, o->to);
        goto done;
    }
    int cl;
    FILE *csv = gsa_open_csv(o, &cl);
    if (!csv) {
        rc = gsa_failure("cannot open CSV output");
        goto done;
    }
    gsa_summary("file: %s  frames: %lld  windows: %d of width %g", sfile_path(f), (long long)m, nw,
                o->width);
    fprintf(csv, "t_over_T,plate");
    for (int w = 0; w < nw; w++)
        fprintf(csv, ",com_x%g", xs[w]);
    fprintf(csv, ",com_all\n");
    for (int64_t q = 0; q < m; q++) {
        fprintf(csv, "%.6f,%.6f", t[q], zp[q]);
        for (int w = 0; w <= nw; w++)
            fprintf(csv, ",%.6f", z[q * (nw + 1) + w]);
        fputc('\n', csv);
    }
    rc = gsa_finish_csv(csv, cl, o->out);
    if (!rc && o->plot) {
        char title[200];
        snprintf(title, sizeof title, "centre of mass, Gamma %.3g f* %.3g N %g",
                 sfile_gamma(f)[T - 1], in->geom.fstar, in->geom.depth);
        if (gsfig_com(o->plot, title, t, zp, z, m, nw, xs, err, sizeof err))
            rc = gsa_failure(err);
    }
done:
    free(t);
    free(zp);
    free(z);
    return rc;
}

/* ---------------------------------------------------------------- landings */

/* Which cycles does the plate push the layer? Measured in windows along x (a
 * layer with kinks holds regions of both parities, so a global count would see
 * a landing every cycle). The criterion is the impulse the plate gives the
 * window's grains in the cycle, per unit mass, in units of g T:
 *     J_c = [v_cm(t_{c+1}) - v_cm(t_c) + g (t_{c+1} - t_c)] / (g T),
 * from Newton's law for the window's centre of mass (gravity and the plate
 * are the only vertical forces; grain-grain impulses cancel in the sum, up to
 * the exchange with the neighbouring windows). Its mean over cycles is 1 in
 * any steady state (the plate carries the layer's weight): a layer landing
 * every cycle gets J ~ 1 each cycle (f/2; Period 2, n = 1 alternates, e.g.
 * 1.4, 0.6), one landing every other cycle gets J ~ 2, 0, 2, 0 (f/4,
 * Period n = 2). Cycle c runs from the take-off phase asin(1/Gamma)/(2 pi) of
 * c to that of c + 1 (DESIGN.md s.8), when the layer is leaving the plate, so
 * that one contact is not split between two cycles. A cycle is "pushed" when
 * J_c > 1/2. v_cm is the window's mean v_z (velocities stored) or the central
 * difference of its centre-of-mass height (positions only). Also reported:
 * the largest fraction of a monolayer of the window touching the plate
 * (z - 1/2 - z_p < contact) in the cycle, which counts grazing contacts too. */
/* The CSV rows of landings: per cycle and window J, pushed, touching share. */
static void landings_rows(FILE *csv, const land_result *a)
{
    fprintf(csv, "cycle");
    for (int w = 0; w < a->nw; w++)
        fprintf(csv, ",impulse_x%g,pushed_x%g,touch_x%g", a->xs[w], a->xs[w], a->xs[w]);
    fputc('\n', csv);
    for (int64_t c = 0; c < a->nc; c++) {
        fprintf(csv, "%lld", (long long)a->cnum[c]);
        for (int w = 0; w < a->nw; w++) {
            size_t k = (size_t)c * a->nw + w;
            fprintf(csv, ",%.4f,%d,%.3f", a->J[k], a->J[k] > 0.5, a->touch[k]);
        }
        fputc('\n', csv);
    }
}

/* A line per window (its pattern and period) and the verdict; 0 or 1. */
static int landings_verdicts(const land_result *a)
{
    int n_alt = 0, n_every = 0, n_third = 0;
    static const char *const parity[2] = {"every other cycle (even)", "every other cycle (odd)"};
    for (int w = 0; w < a->nw; w++) {
        land_verdict v;
        if (land_classify(a, w, &v))
            return gsa_failure("out of memory");
        char third[64];
        snprintf(third, sizeof third, "every third cycle (cycle = %d mod 3)", v.residue);
        const char *says = v.period == 1   ? "every cycle"
                           : v.period == 2 ? parity[v.residue]
                           : v.period == 3 ? third
                                           : "irregular";
        n_every += v.period == 1;
        n_alt += v.period == 2;
        n_third += v.period == 3;
        gsa_summary("x = %7.2f: %s  2nd half: <J> even %.2f odd %.2f, %s", a->xs[w], v.pattern,
                    v.j_even, v.j_odd, says);
    }
    gsa_summary(
        "verdict: %d of %d windows pushed every other cycle (f/2 flat or f/4, n = 2), %d every "
        "cycle (f/2 waves, n = 1), %d every third cycle (f/3 flat or f/6, n = 3)",
        n_alt, a->nw, n_every, n_third);
    return 0;
}

static int cmd_landings(sfile *f, const gsa_opts *o)
{
    const sfile_info *in = sfile_get_info(f);
    char err[ERRLEN];
    if (!in->has_positions)
        return gsa_bad("%s: landings needs particle positions (scene [output] store = positions)",
                       sfile_path(f));
    double g0 = sfile_gamma(f)[in->nframes - 1];
    double xs[MAX_X];
    int nw = o->nx_list;
    if (nw) {
        memcpy(xs, o->xs, nw * sizeof *xs);
    } else {
        nw = 8; /* default: 8 windows evenly over the box */
        double x0 = in->geom.cylinder ? -0.5 * in->geom.lx : 0;
        for (int w = 0; w < nw; w++)
            xs[w] = x0 + (w + 0.5) * in->geom.lx / nw;
    }
    land_result a;
    int rc = land_measure(f, xs, nw, o->width, o->contact, o->from, &a, err, sizeof err);
    if (rc)
        return rc == 2 ? gsa_bad("%s", err) : gsa_failure(err);
    int64_t nc = a.nc;
    int cl;
    FILE *csv = gsa_open_csv(o, &cl);
    if (!csv) {
        land_result_free(&a);
        return gsa_failure("cannot open CSV output");
    }
    landings_rows(csv, &a);
    rc = gsa_finish_csv(csv, cl, o->out);
    gsa_summary("file: %s  cycles %lld..%lld  Gamma %.3g f* %.3g N %g  (%s)", sfile_path(f),
                (long long)a.cnum[0], (long long)a.cnum[nc - 1], g0, in->geom.fstar, in->geom.depth,
                in->has_velocities ? "v from velocities" : "v from positions");
    gsa_summary("cycle c runs from take-off phase %.4f of c to that of c + 1; window width %g",
                a.takeoff, o->width);
    gsa_summary("J = plate impulse per unit mass in the cycle / (g T); pushed (P) when J > 1/2");
    int r = landings_verdicts(&a);
    if (r) {
        land_result_free(&a);
        return r;
    }
    /* Plate collisions per grain per cycle (stored cumulative event count): the
     * cost driver of the event-driven run (DESIGN.md s.4), not a landing test. */
    const double *ev = sfile_plate_events(f);
    if (!isnan(ev[a.bound[0]]) && !isnan(ev[a.bound[nc]]))
        gsa_summary("plate collisions per grain per cycle (whole layer): %.3f",
                    (ev[a.bound[nc]] - ev[a.bound[0]]) / ((double)in->n * nc));
    if (!rc && o->plot && gsfig_landings(o->plot, &a, err, sizeof err))
        rc = gsa_failure(err);
    land_result_free(&a);
    return rc;
}

/* ---------------------------------------------------------------- phase, bubbles */

/* What the phase, bubbles and period3 commands read at one plate phase. */
static strobe_req strobe_of(sfile *f, const gsa_opts *o)
{
    return (strobe_req){cols_use_2d(sfile_get_info(f), o->grid), o->cell, o->at_phase, o->from,
                        o->smooth};
}

/* How the bubbles seen in >= SHRINK_MIN_ROWS cycles shrink (phase_shrink_fit,
 * Sec. V): a line per bubble (the first SHRINK_LIST), then the mean rate of
 * area and the D of v = D kappa it implies (dA/dt = -2 pi D for a circle). */
enum { SHRINK_MIN_ROWS = 5, SHRINK_LIST = 20 };
static int shrink_summary(const phase_tracker *tr)
{
    size_t nr;
    const phase_row *rows = phase_tracker_rows(tr, &nr);
    phase_shrink *sh = malloc((nr + 1) * sizeof *sh);
    if (!sh)
        return gsa_failure("out of memory");
    int k = phase_shrink_fit(rows, nr, SHRINK_MIN_ROWS, sh, nr + 1);
    if (k < 0) {
        free(sh);
        return gsa_failure("out of memory");
    }
    double mean = 0, ra = 0, rr = 0;
    for (int i = 0; i < k; i++) {
        if (i < SHRINK_LIST)
            gsa_summary(
                "bubble %d: cycles %lld-%lld, area %.4g -> %.4g sigma^2: dA/dc = %.3g sigma^2 "
                "per cycle (r^2 %.3f), d sqrt(A/pi)/dc = %.3g sigma per cycle (r^2 %.3f)",
                sh[i].id, (long long)sh[i].first, (long long)sh[i].last, sh[i].a_first,
                sh[i].a_last, sh[i].area_slope, sh[i].area_r2, sh[i].radius_slope, sh[i].radius_r2);
        mean += sh[i].area_slope / k;
        ra += sh[i].area_r2 / k;
        rr += sh[i].radius_r2 / k;
    }
    if (k > SHRINK_LIST)
        gsa_summary("(%d more bubbles fitted)", k - SHRINK_LIST);
    if (k)
        gsa_summary(
            "shrinking, %d bubbles seen in >= %d cycles: mean dA/dc = %.3g sigma^2 per cycle "
            "(mean r^2 %.3f; of sqrt(A/pi) %.3f); curvature-driven kinks (v = D kappa) give "
            "a constant dA/dt = -2 pi D: D = %.3g sigma^2 per cycle",
            k, SHRINK_MIN_ROWS, mean, ra, rr, -mean / (2 * M_PI));
    else
        gsa_summary("shrinking: no bubble seen in >= %d cycles", SHRINK_MIN_ROWS);
    free(sh);
    return 0;
}

/* The kinks of the 1D phase command for its plot: x against cycle. */
typedef struct kink_pts {
    size_t n, cap;
    double *x, *c;
} kink_pts;

static int kink_add(kink_pts *k, double x, double c)
{
    if (k->n == k->cap) {
        double *a = realloc(k->x, 2 * k->cap * sizeof *a);
        if (a)
            k->x = a;
        double *b = realloc(k->c, 2 * k->cap * sizeof *b);
        if (b)
            k->c = b;
        if (!a || !b)
            return -1;
        k->cap *= 2;
    }
    k->x[k->n] = x;
    k->c[k->n++] = c;
    return 0;
}

/* The CSV rows of strobed cycle q with its smoothed field s: the kinks (1D),
 * the kink length (2D), or the tracker's new bubble rows; 0 or -1. */
static int phase_rows(FILE *csv, int bubbles, const strobe_run *r, int64_t q, const double *s,
                      double *kx, const phase_tracker *tr, size_t *rows_done, kink_pts *kp)
{
    const cols_grid *g = &r->s.g;
    size_t nc = (size_t)g->nx * g->ny;
    if (bubbles) {
        size_t nr;
        const phase_row *rows = phase_tracker_rows(tr, &nr);
        for (; *rows_done < nr; (*rows_done)++) {
            const phase_row *w = &rows[*rows_done];
            fprintf(csv, "%lld,%d,%.3f,%.3f,%.3f\n", (long long)w->cycle, w->id, w->area,
                    w->cx + g->x0, w->cy + g->y0);
        }
    } else if (g->ny == 1) {
        int n = phase_kinks_1d(s, g->nx, g->dx, kx, (int)nc);
        fprintf(csv, "%lld,%d,", (long long)r->cycles[q], n);
        for (int i = 0; i < n && i < (int)nc; i++) {
            fprintf(csv, "%s%.3f", i ? " " : "", kx[i] + g->x0);
            if (kink_add(kp, kx[i] + g->x0, (double)r->cycles[q]))
                return -1;
        }
        fputc('\n', csv);
    } else {
        fprintf(csv, "%lld,%.3f,%d\n", (long long)r->cycles[q],
                phase_kink_length(s, g->nx, g->ny, g->dx, g->dy, g->periodic),
                phase_tracker_background(tr));
    }
    return 0;
}

static int cmd_phase(sfile *f, const gsa_opts *o, int bubbles)
{
    const sfile_info *in = sfile_get_info(f);
    char err[ERRLEN];
    strobe_run r;
    strobe_req rq = strobe_of(f, o);
    int rc = strobe_run_init(&r, f, &rq, strobe_stagger_strength, err, sizeof err);
    if (rc) {
        strobe_run_free(&r);
        return rc == 2 ? gsa_bad("%s", err) : gsa_failure(err);
    }
    const cols_grid *g = &r.s.g;
    size_t nc = (size_t)g->nx * g->ny;
    double *s = malloc(nc * sizeof *s);
    double *kx = malloc(nc * sizeof *kx);
    phase_tracker *tr = NULL;
    double min_area = !isnan(o->min_area) ? o->min_area
                      : g->ny > 1         ? 0.5 * r.smooth * r.smooth
                                          : 0.5 * r.smooth * g->dy;
    kink_pts kp = {0, 1024, malloc(1024 * sizeof(double)), malloc(1024 * sizeof(double))};
    int cl = 0;
    FILE *csv = NULL;
    rc = 1;
    if (!s || !kx || !kp.x || !kp.c) {
        rc = gsa_failure("out of memory");
        goto done;
    }
    if (phase_tracker_create(g->nx, g->ny, g->dx, g->dy, g->periodic, min_area, &tr, err,
                             sizeof err)) {
        rc = gsa_failure(err);
        goto done;
    }
    csv = gsa_open_csv(o, &cl);
    if (!csv) {
        rc = gsa_failure("cannot open CSV output");
        goto done;
    }
    if (!bubbles)
        fprintf(csv, g->ny == 1 ? "cycle,kinks,kink_x\n" : "cycle,kink_length,background\n");
    else
        fprintf(csv, "cycle,id,area,cx,cy\n");
    size_t rows_done = 0;
    int64_t used = 0;
    for (int64_t q = 1; q + 1 < r.m; q++) {
        int e = strobe_phase_field(&r, q, s);
        if (e < 0) {
            rc = gsa_failure("out of memory");
            goto done;
        }
        if (e > 0)
            continue;
        if (phase_tracker_add(tr, r.cycles[q], s)) {
            rc = gsa_failure("out of memory");
            goto done;
        }
        used++;
        if (phase_rows(csv, bubbles, &r, q, s, kx, tr, &rows_done, &kp)) {
            rc = gsa_failure("out of memory");
            goto done;
        }
    }
    phase_census cen;
    phase_tracker_census(tr, &cen);
    gsa_summary("file: %s  Gamma %.3g f* %.3g N %g", sfile_path(f), sfile_gamma(f)[in->nframes - 1],
                in->geom.fstar, in->geom.depth);
    gsa_summary("local phase: sign of (-1)^c [h_c - (h_{c-1} + h_{c+1})/2], h = column centre-of-"
                "mass height - z_p at plate phase %.4f, smoothed over %.3g sigma",
                r.phase, r.smooth);
    gsa_summary("grid: %d x %d cells of %.3g x %.3g sigma (%s); cycles analysed: %lld", g->nx,
                g->ny, g->dx, g->dy, r.s.from_field ? "mean_height field" : "binned positions",
                (long long)used);
    gsa_summary("mean kink length per cycle: %.3f sigma (%s)", cen.mean_kink_length,
                g->ny == 1 ? "= kinks x Ly" : "2D");
    gsa_summary("background phase flips: %d", cen.flips);
    if (bubbles) {
        gsa_summary(
            "bubbles (min area %.3g sigma^2): %d seen, %d at start, %d nucleated, %d splits",
            min_area, cen.bubbles, cen.at_start, cen.nucleations, cen.splits);
        gsa_summary("nucleation rate: %.4g per cycle per sigma^2 (box area %.6g)", cen.rate,
                    cen.box_area);
        gsa_summary("completed lifetimes: %d, mean %.3g cycles; mean largest area %.4g sigma^2",
                    cen.completed, cen.mean_life, cen.mean_max_area);
        if ((rc = shrink_summary(tr)))
            goto done;
    }
    rc = gsa_finish_csv(csv, cl, o->out);
    csv = NULL;
    if (!rc && o->plot && gsfig_phase(o->plot, bubbles, g, kp.x, kp.c, kp.n, tr, err, sizeof err))
        rc = gsa_failure(err);
done:
    if (csv)
        gsa_finish_csv(csv, cl, o->out);
    phase_tracker_destroy(tr);
    strobe_run_free(&r);
    free(s);
    free(kx);
    free(kp.x);
    free(kp.c);
    return rc;
}

/* ---------------------------------------------------------------- period3 */

/* period3's rows (one per 6-cycle window holding the layer) for the summary
 * and the plot, and the windows kept for the maps. */
typedef struct p3_rows {
    size_t cap, n;
    double *xc, *y3, *yr;      /* cycle, period-3 share, class shares (yr + k cap) */
    int64_t first, last, cmax; /* share >= 1/2 from first to last; largest at cmax */
    double fmax;
} p3_rows;
typedef struct p3_maps {
    int n;
    double *fr;            /* [n][ncell] period-3 shares of the kept windows */
    int *rs;               /* [n][ncell] their classes */
    int64_t cyc[MAX_MAPS]; /* their last cycles (-1: none yet) */
} p3_maps;

/* A --map-at before the first window is refused before any output is
 * written: 0, or 2 after the message. */
static int period3_check_maps(sfile *f, const gsa_opts *o, const strobe_run *r)
{
    int64_t first_end = -1;
    for (int64_t q = 5; q < r->m && first_end < 0; q++)
        if (r->cycles[q] - r->cycles[q - 5] == 5)
            first_end = r->cycles[q];
    for (int k = 0; o->map && k < o->nmap_at; k++)
        if (first_end < 0 || (double)first_end > o->map_at[k])
            return gsa_bad(
                "%s: --map-at %g: no 6-cycle window ends by then (the first ends at cycle "
                "%lld)",
                sfile_path(f), o->map_at[k], (long long)first_end);
    return 0;
}

/* The window of the 6 strobed cycles ending at q: its shares (fr, rs), its
 * CSV row and its row of the series, and the maps that want it. */
static void period3_window(const gsa_opts *o, const strobe_run *r, int64_t q, double *fr, int *rs,
                           FILE *csv, p3_rows *rows, p3_maps *maps)
{
    const cols_grid *g = &r->s.g;
    size_t nc = (size_t)g->nx * g->ny;
    const double *w[6];
    for (int j = 0; j < 6; j++)
        w[j] = r->h + (q - 5 + j) * nc;
    phase_period3(w, r->cycles[q - 5], nc, fr, rs);
    phase_p3_count pc;
    phase_period3_count(fr, rs, g->nx, g->ny, g->dx, g->dy, g->periodic, &pc);
    size_t layer = pc.layer;
    if (!layer)
        return;
    for (int k = 0; k < maps->n; k++)
        if (!o->nmap_at || (double)r->cycles[q] <= o->map_at[k]) {
            memcpy(maps->fr + k * nc, fr, nc * sizeof *fr);
            memcpy(maps->rs + k * nc, rs, nc * sizeof *rs);
            maps->cyc[k] = r->cycles[q];
        }
    double tot = (double)(pc.cls[0] + pc.cls[1] + pc.cls[2]) / (double)layer;
    fprintf(csv, "%lld,%.6g,%.4f,%.4f,%.4f,%.4f,%.3f\n", (long long)r->cycles[q],
            (double)layer * g->dx * g->dy, tot, (double)pc.cls[0] / (double)layer,
            (double)pc.cls[1] / (double)layer, (double)pc.cls[2] / (double)layer, pc.kink);
    size_t n = rows->n++;
    rows->xc[n] = (double)r->cycles[q];
    rows->y3[n] = tot;
    for (int k = 0; k < 3; k++)
        rows->yr[k * rows->cap + n] = (double)pc.cls[k] / (double)layer;
    if (tot >= 0.5) {
        if (rows->first < 0)
            rows->first = r->cycles[q];
        rows->last = r->cycles[q];
    }
    if (tot > rows->fmax) {
        rows->fmax = tot;
        rows->cmax = r->cycles[q];
    }
}

static void period3_summary(sfile *f, const strobe_run *r, const p3_rows *rows)
{
    const sfile_info *in = sfile_get_info(f);
    const cols_grid *g = &r->s.g;
    gsa_summary("file: %s  Gamma %.3g f* %.3g N %g", sfile_path(f), sfile_gamma(f)[in->nframes - 1],
                in->geom.fstar, in->geom.depth);
    gsa_summary(
        "period-3 share: (|H_2|^2 + |H_4|^2) / sum_k |H_k|^2 of the 6-cycle DFT of the "
        "local height at plate phase %.4f, smoothed over %.3g sigma; a cell is f/3 (or f/6) "
        "at >= 1/2; class = cycle mod 3 it is lowest on",
        r->phase, r->smooth);
    gsa_summary("grid: %d x %d cells of %.3g x %.3g sigma (%s); windows analysed: %zu", g->nx,
                g->ny, g->dx, g->dy, r->s.from_field ? "mean_height field" : "binned positions",
                rows->n);
    if (rows->n)
        gsa_summary(
            "largest period-3 share %.3f at cycle %lld; share >= 1/2 from cycle %lld to %lld; "
            "last window (cycle %lld) %.3f",
            rows->fmax, (long long)rows->cmax, (long long)rows->first, (long long)rows->last,
            (long long)rows->xc[rows->n - 1], rows->y3[rows->n - 1]);
}

/* The maps of the kept windows, one file each; 0 or 1. */
static int period3_draw_maps(const gsa_opts *o, const strobe_run *r, const p3_maps *maps)
{
    const cols_grid *g = &r->s.g;
    size_t nc = (size_t)g->nx * g->ny;
    char err[ERRLEN];
    for (int k = 0; k < maps->n; k++) {
        if (maps->cyc[k] < 0) /* only a layer-less file gets here: the check above passed */
            return gsa_failure("period3: no window holds the layer, no map drawn");
        char path[4096];
        if (o->nmap_at > 1) /* check_map_name: one %d and no other '%' */
            snprintf(path, sizeof path, o->map, (int)o->map_at[k]);
        else
            snprintf(path, sizeof path, "%s", o->map);
        if (gsfig_period3_map(path, g, maps->fr + k * nc, maps->rs + k * nc, maps->cyc[k],
                              r->smooth, err, sizeof err))
            return gsa_failure(err);
    }
    return 0;
}

/* Smooth every field over about one wavelength: the f/6 pattern and the
 * grain-scale noise average out, the flat motion of a domain stays. */
static int period3_smooth(strobe_run *r)
{
    const cols_grid *g = &r->s.g;
    size_t nc = (size_t)g->nx * g->ny;
    int rx = (int)floor(0.5 * r->smooth / g->dx),
        ry = g->ny > 1 ? (int)floor(0.5 * r->smooth / g->dy) : 0;
    for (int64_t q = 0; q < r->m; q++)
        if (phase_smooth(r->h + q * nc, g->nx, g->ny, rx, ry, g->periodic))
            return -1;
    return 0;
}

/* f/3 flat and f/6 domains (Sec. VI, Figs. 12-13): per 6-cycle window, the
 * share of the layer whose local height at a fixed plate phase repeats every
 * 3 cycles (phase_period3 >= 1/2), split by the landing class (cycle mod 3),
 * and the length of the kinks between classes. */
static int cmd_period3(sfile *f, const gsa_opts *o)
{
    char err[ERRLEN];
    strobe_run r;
    strobe_req rq = strobe_of(f, o);
    int rc = strobe_run_init(&r, f, &rq, strobe_period3_strength, err, sizeof err);
    if (rc) {
        strobe_run_free(&r);
        return rc == 2 ? gsa_bad("%s", err) : gsa_failure(err);
    }
    if (r.m < 6) {
        strobe_run_free(&r);
        return gsa_bad(
            "%s: period3 needs frames at one plate phase in at least 6 consecutive cycles "
            "(found %lld)",
            sfile_path(f), (long long)r.m);
    }
    if ((rc = period3_check_maps(f, o, &r))) {
        strobe_run_free(&r);
        return rc;
    }
    size_t nc = (size_t)r.s.g.nx * r.s.g.ny;
    double *fr = malloc(nc * sizeof *fr);
    int *rs = malloc(nc * sizeof *rs);
    size_t cap = (size_t)r.m;
    p3_rows rows = {cap,
                    0,
                    malloc(cap * sizeof(double)),
                    malloc(cap * sizeof(double)),
                    malloc(3 * cap * sizeof(double)),
                    -1,
                    -1,
                    -1,
                    -1};
    /* One map for the last window when no --map-at is given; the windows of
     * the maps are kept while the windows are walked in order. */
    p3_maps maps = {o->map ? (o->nmap_at ? o->nmap_at : 1) : 0, NULL, NULL, {0}};
    size_t nm = maps.n ? (size_t)maps.n : 1;
    maps.fr = malloc(nm * nc * sizeof *maps.fr);
    maps.rs = malloc(nm * nc * sizeof *maps.rs);
    for (int k = 0; k < MAX_MAPS; k++)
        maps.cyc[k] = -1;
    int cl = 0;
    FILE *csv = NULL;
    rc = 1;
    if (!fr || !rs || !rows.xc || !rows.y3 || !rows.yr || !maps.fr || !maps.rs) {
        rc = gsa_failure("out of memory");
        goto done;
    }
    if (period3_smooth(&r)) {
        rc = gsa_failure("out of memory");
        goto done;
    }
    csv = gsa_open_csv(o, &cl);
    if (!csv) {
        rc = gsa_failure("cannot open CSV output");
        goto done;
    }
    fprintf(csv, "cycle,layer_area,period3_fraction,class0,class1,class2,kink_length\n");
    for (int64_t q = 5; q < r.m; q++)
        if (r.cycles[q] - r.cycles[q - 5] == 5)
            period3_window(o, &r, q, fr, rs, csv, &rows, &maps);
    period3_summary(f, &r, &rows);
    rc = gsa_finish_csv(csv, cl, o->out);
    csv = NULL;
    if (!rc && o->plot &&
        gsfig_period3(o->plot, rows.xc, rows.y3, rows.yr, cap, rows.n, err, sizeof err))
        rc = gsa_failure(err);
    if (!rc)
        rc = period3_draw_maps(o, &r, &maps);
done:
    if (csv)
        gsa_finish_csv(csv, cl, o->out);
    strobe_run_free(&r);
    free(fr);
    free(rs);
    free(rows.xc);
    free(rows.y3);
    free(rows.yr);
    free(maps.fr);
    free(maps.rs);
    return rc;
}

/* ---------------------------------------------------------------- table */

#define TABLE_COLS 32
#define TABLE_ROWS 100000

static int split_csv(char *line, char **f, int cap)
{
    int n = 0;
    for (char *p = line; n < cap;) {
        f[n++] = p;
        char *c = strchr(p, ',');
        if (!c)
            break;
        *c = 0;
        p = c + 1;
    }
    char *e = f[n - 1] + strcspn(f[n - 1], "\r\n");
    *e = 0;
    return n;
}

/* Plot CSV columns (a sweep's table): ycols against xcol, markers and lines. */
static int cmd_table(const gsa_opts *o)
{
    if (!o->xcol || !o->ycols || !o->plot)
        return gsa_bad("table: needs --xcol NAME, --ycols NAME[,NAME] and --plot FILE");
    FILE *f = fopen(o->file, "r");
    if (!f)
        return gsa_bad("%s: cannot open", o->file);
    char line[4096], *fld[TABLE_COLS];
    if (!fgets(line, sizeof line, f)) {
        fclose(f);
        return gsa_bad("%s: empty", o->file);
    }
    int nf = split_csv(line, fld, TABLE_COLS);
    char names[TABLE_COLS][64];
    for (int i = 0; i < nf; i++)
        snprintf(names[i], sizeof names[i], "%s", fld[i]);
    int xi = -1, yi[8], ny = 0;
    for (int i = 0; i < nf; i++)
        if (!strcmp(names[i], o->xcol))
            xi = i;
    char ybuf[512], *save = NULL;
    snprintf(ybuf, sizeof ybuf, "%s", o->ycols);
    for (char *t = strtok_r(ybuf, ",", &save); t && ny < 8; t = strtok_r(NULL, ",", &save)) {
        int k = -1;
        for (int i = 0; i < nf; i++)
            if (!strcmp(names[i], t))
                k = i;
        if (k < 0) {
            fclose(f);
            return gsa_bad("%s: no column '%s'", o->file, t);
        }
        yi[ny++] = k;
    }
    if (xi < 0) {
        fclose(f);
        return gsa_bad("%s: no column '%s'", o->file, o->xcol);
    }
    double *x = malloc(TABLE_ROWS * sizeof *x), *y = malloc((size_t)TABLE_ROWS * ny * sizeof *y);
    size_t n = 0;
    if (!x || !y) {
        fclose(f);
        free(x);
        free(y);
        return gsa_failure("out of memory");
    }
    while (n < TABLE_ROWS && fgets(line, sizeof line, f)) {
        if (line[0] == '#' || line[0] == '\n')
            continue;
        int m = split_csv(line, fld, TABLE_COLS);
        if (m <= xi)
            continue;
        x[n] = strtod(fld[xi], NULL);
        for (int k = 0; k < ny; k++)
            y[k * TABLE_ROWS + n] = yi[k] < m ? strtod(fld[yi[k]], NULL) : NAN;
        n++;
    }
    fclose(f);
    char err[ERRLEN];
    const char *labels[8];
    for (int k = 0; k < ny; k++)
        labels[k] = names[yi[k]];
    int rc = 0;
    if (gsfig_table(o->plot, o->title ? o->title : o->file, o->xlabel ? o->xlabel : o->xcol,
                    o->ylabel ? o->ylabel : o->ycols, x, y, TABLE_ROWS, n, ny, labels, err,
                    sizeof err))
        rc = gsa_failure(err);
    free(x);
    free(y);
    return rc;
}

int main(int argc, char **argv)
{
    gsa_opts o;
    int rc = gsa_parse(argc, argv, &o);
    if (rc)
        return rc;
    if (!isnan(o.law_fstar)) { /* the one copy of the law, for scripts (tools/sweep.sh) */
        printf("%.6g\n", phys_wavelength_law(o.law_fstar, 1.0));
        return 0;
    }
    /* an output that is the input would replace the run (or the table) */
    const char *outs[] = {o.out, o.plot, o.map};
    for (size_t k = 0; k < sizeof outs / sizeof outs[0]; k++)
        if (outs[k] && !outs[k][0])
            return gsa_bad("%s", "an empty output file name (-o, --plot, --map)");
        else if (outs[k] && outfile_same_file(o.file, outs[k]))
            return gsa_bad("%s: that is the input file; choose another output name", outs[k]);
    if (!strcmp(o.cmd, "table"))
        return cmd_table(&o);
    char err[ERRLEN];
    if (!strcmp(o.cmd, "export-si")) {
        if (!o.out)
            return gsa_bad("%s: export-si needs -o OUT.h5", o.file);
        rc = si_export(o.file, o.out, o.force, o.sigma_m, o.g_si, err, sizeof err);
        if (rc == 2)
            return gsa_bad("%s", err);
        if (rc)
            return gsa_failure(err);
        gsa_summary("wrote: %s (lengths in nm, 1 sigma = %.6g nm; time in s; velocities in m s-1)",
                    o.out, o.sigma_m * 1e9);
        return 0;
    }
    sfile *f;
    if (sfile_open(o.file, &f, err, sizeof err))
        return gsa_bad("%s", err);
    if (!strcmp(o.cmd, "psd"))
        rc = gsp_psd(f, &o);
    else if (!strcmp(o.cmd, "wavelength"))
        rc = gsp_wavelength(f, &o);
    else if (!strcmp(o.cmd, "com"))
        rc = cmd_com(f, &o);
    else if (!strcmp(o.cmd, "landings"))
        rc = cmd_landings(f, &o);
    else if (!strcmp(o.cmd, "phase"))
        rc = cmd_phase(f, &o, 0);
    else if (!strcmp(o.cmd, "period3"))
        rc = cmd_period3(f, &o);
    else
        rc = cmd_phase(f, &o, 1);
    sfile_close(f);
    return rc;
}
