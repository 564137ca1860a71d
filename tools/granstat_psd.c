/* granstat_psd: granstat's spectral commands, psd (Fig. 8) and wavelength
 * (one spectrum, or lambda(t) with --every), on analysis/stat_psd.c
 * (granstat_psd.h). */
#include "granstat_psd.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "granstat_fig.h"
#include "phys.h"
#include "stat_cols.h"
#include "stat_psd.h"
#include "stat_strobe.h"

/* --before-landing without --at-phase (psd, wavelength): o->at_phase becomes
 * the stored plate phase just before the layer lands. Returns 0, or 2 after
 * the message when there is no such phase. */
static int resolve_landing(sfile *f, gsa_opts *o)
{
    if (!o->before_landing || !isnan(o->at_phase))
        return 0;
    o->at_phase = strobe_landing_phase(f, o->from, o->contact);
    if (isnan(o->at_phase))
        return gsa_bad("%s: --before-landing needs positions and >= 4 frames per cycle",
                       sfile_path(f));
    gsa_summary("before landing: plate phase %.4f", o->at_phase);
    return 0;
}

/* The summary lines of a psd_surfaces result. */
static void psd_summary(sfile *f, const gsa_opts *o, const psd_result *r)
{
    const sfile_info *in = sfile_get_info(f);
    double lam = 2 * M_PI / r->k0, law = phys_wavelength_law(in->geom.fstar, in->geom.depth);
    gsa_summary("file: %s", sfile_path(f));
    gsa_summary("frames averaged: %d%s", r->frames, isnan(o->at_phase) ? " (all phases)" : "");
    gsa_summary("Lx: %g  bins: %d  dk: %.6g", in->geom.lx, r->nx, r->k[1]);
    gsa_summary("k0 (top peak): %.5f  lambda: %.4f sigma  lambda/H: %.4f", r->k0, lam,
                lam / in->geom.depth);
    gsa_summary("law lambda/H = 1 + 1.1 f*^-1.32 at f* = %g: %.4f  (measured/law %.3f)",
                in->geom.fstar, law / in->geom.depth, lam / law);
    if (r->iu > 0 && r->pu > 0 && r->pb0 > 0)
        gsa_summary("undulation peak (bottom, k < k0/3): k = %.5f (lambda %.1f sigma), "
                    "P = %.4g, P/P_bottom(k0) = %.3g",
                    r->ku, 2 * M_PI / r->ku, r->pu, r->pu / r->pb0);
    else if (!r->have_bot)
        gsa_summary("bottom surface: not available (fields only)");
}

static int psd_cmd(sfile *f, const gsa_opts *o_in, int wavelength_only)
{
    gsa_opts oo = *o_in, *o = &oo;
    int rc = resolve_landing(f, o);
    if (rc)
        return rc;
    const sfile_info *in = sfile_get_info(f);
    char err[ERRLEN];
    psd_result r;
    rc = psd_surfaces(f, o->at_phase, o->from, o->to, o->cell, &r, err, sizeof err);
    if (rc)
        return rc == 2 ? gsa_bad("%s", err) : gsa_failure(err);
    psd_summary(f, o, &r);
    if (!wavelength_only || o->out) {
        int cl;
        FILE *csv = gsa_open_csv(o, &cl);
        if (!csv) {
            psd_result_free(&r);
            return gsa_failure("cannot open CSV output");
        }
        fprintf(csv, "k,psd_top,psd_bottom\n");
        for (int i = 1; i < r.len; i++)
            fprintf(csv, "%.8g,%.8g,%.8g\n", r.k[i], r.top[i], r.have_bot ? r.bot[i] : NAN);
        rc = gsa_finish_csv(csv, cl, o->out);
    }
    if (!rc && o->plot) {
        char title[256];
        snprintf(title, sizeof title, "PSD of the %s, Gamma %.3g f* %.3g N %g, lambda %.2f",
                 r.have_bot ? "top and bottom" : "top", sfile_gamma(f)[r.last_frame],
                 in->geom.fstar, in->geom.depth, 2 * M_PI / r.k0);
        if (gsfig_spectra(o->plot, r.k, r.top, r.have_bot ? r.bot : NULL, r.len, r.k0,
                          r.iu > 0 ? r.ku : 0, title, err, sizeof err))
            rc = gsa_failure(err);
    }
    psd_result_free(&r);
    return rc;
}

/* The power-weighted mean k of the top spectrum over 0.6 k0 <= k <= 1.6 k0:
 * between two modes of the box when the pattern sits between them. */
static double band_centroid(const psd_result *r)
{
    double sw = 0, swk = 0;
    for (int i = 1; i < r->len; i++)
        if (r->k[i] >= 0.6 * r->k0 && r->k[i] <= 1.6 * r->k0 && r->top[i] > 0) {
            sw += r->top[i];
            swk += r->top[i] * r->k[i];
        }
    return sw > 0 ? swk / sw : NAN;
}

/* wavelength --every W: lambda(t), one spectrum per window of W cycles from
 * --from on (only whole windows before --to or the end of the run), as CSV
 * rows; the plot draws lambda/H per window against the law's. A window
 * without frames is an error: the windows must tile the run. */
static int wavelength_windows(sfile *f, const gsa_opts *o)
{
    const sfile_info *in = sfile_get_info(f);
    const layer_geom *g = &in->geom;
    const double *cy = sfile_cycle(f);
    double cmin = INFINITY, cmax = -INFINITY;
    for (int64_t i = 0; i < in->nframes; i++) {
        cmin = fmin(cmin, cy[i]);
        cmax = fmax(cmax, cy[i]);
    }
    /* The last frame stands for the time up to the next one. */
    double dc = in->nframes > 1 ? (cmax - cmin) / (double)(in->nframes - 1) : 0;
    double end = fmin(o->to, cmax + dc + 1e-9), law = phys_wavelength_law(g->fstar, g->depth);
    int nwin = (int)floor((end - o->from) / o->every + 1e-9);
    if (nwin < 1)
        return gsa_bad("%s: --every %g: no whole window between cycle %g and %g", sfile_path(f),
                       o->every, o->from, end);
    double *xc = malloc(2 * (size_t)nwin * sizeof *xc);
    if (!xc)
        return gsa_failure("out of memory");
    int cl, rc = 0, twod = cols_use_2d(in, o->grid);
    FILE *csv = gsa_open_csv(o, &cl);
    if (!csv) {
        free(xc);
        return gsa_failure("cannot open CSV output");
    }
    fprintf(csv, "cycle_from,cycle_to,frames,k0,lambda,lambda_over_H,lambda_centroid_over_H,"
                 "law_over_H,ratio\n");
    double lo = INFINITY, hi = -INFINITY;
    for (int w = 0; w < nwin && !rc; w++) {
        double c0 = o->from + w * o->every, c1 = c0 + o->every;
        char err[ERRLEN];
        psd_result r;
        int e = twod ? psd_columns(f, o->at_phase, c0, c1, o->cell, &r, err, sizeof err)
                     : psd_surfaces(f, o->at_phase, c0, c1, o->cell, &r, err, sizeof err);
        if (e) {
            rc = e == 2 ? gsa_bad("%s (window %g-%g)", err, c0, c1) : gsa_failure(err);
            break;
        }
        double lam = 2 * M_PI / r.k0, lamc = 2 * M_PI / band_centroid(&r);
        fprintf(csv, "%g,%g,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", c0, c1, r.frames, r.k0, lam,
                lam / g->depth, lamc / g->depth, law / g->depth, lam / law);
        xc[w] = 0.5 * (c0 + c1);
        xc[nwin + w] = lam / g->depth;
        lo = fmin(lo, lam / g->depth);
        hi = fmax(hi, lam / g->depth);
        psd_result_free(&r);
    }
    int rc2 = gsa_finish_csv(csv, cl, o->out);
    rc = rc ? rc : rc2;
    if (!rc) {
        gsa_summary("file: %s", sfile_path(f));
        gsa_summary("windows: %d of %g cycles from cycle %g", nwin, o->every, o->from);
        gsa_summary("lambda/H first window: %.4f  last window: %.4f", xc[nwin], xc[2 * nwin - 1]);
        gsa_summary("lambda/H range over windows: %.4f .. %.4f", lo, hi);
        gsa_summary("law lambda/H = 1 + 1.1 f*^-1.32 at f* = %g: %.4f", g->fstar, law / g->depth);
    }
    if (!rc && o->plot) {
        /* y: the measured lambda/H per window, then the law's, columns of nwin. */
        char err[ERRLEN], title[256];
        double *y = malloc(2 * (size_t)nwin * sizeof *y);
        if (!y) {
            free(xc);
            return gsa_failure("out of memory");
        }
        for (int w = 0; w < nwin; w++) {
            y[w] = xc[nwin + w];
            y[nwin + w] = law / g->depth;
        }
        const char *labels[2] = {"measured (peak)", "law 1 + 1.1 f*^-1.32"};
        snprintf(title, sizeof title, "lambda(t), f* %.3g, N %g, windows of %g cycles", g->fstar,
                 g->depth, o->every);
        if (gsfig_table(o->plot, title, "drive cycle (window centre)", "lambda / H", xc, y,
                        (size_t)nwin, (size_t)nwin, 2, labels, err, sizeof err))
            rc = gsa_failure(err);
        free(y);
    }
    free(xc);
    return rc;
}

/* 3D: radially averaged spectrum of <z>(x, y). */
int gsp_wavelength(sfile *f, const gsa_opts *o_in)
{
    const sfile_info *in = sfile_get_info(f);
    if (o_in->every > 0) {
        gsa_opts oo = *o_in;
        int rc = resolve_landing(f, &oo);
        return rc ? rc : wavelength_windows(f, &oo);
    }
    if (!cols_use_2d(in, o_in->grid))
        return psd_cmd(f, o_in, 1);
    gsa_opts oo = *o_in, *o = &oo;
    int rc = resolve_landing(f, o);
    if (rc)
        return rc;
    char err[ERRLEN];
    psd_result r;
    rc = psd_columns(f, o->at_phase, o->from, o->to, o->cell, &r, err, sizeof err);
    if (rc)
        return rc == 2 ? gsa_bad("%s", err) : gsa_failure(err);
    double lam = 2 * M_PI / r.k0, law = phys_wavelength_law(in->geom.fstar, in->geom.depth);
    gsa_summary("file: %s", sfile_path(f));
    gsa_summary("grid: %d x %d cells of %.3g x %.3g (%s), frames averaged: %d", r.g.nx, r.g.ny,
                r.g.dx, r.g.dy, r.from_field ? "mean_height field" : "binned positions", r.frames);
    gsa_summary("k0 (radial peak): %.5f  lambda: %.4f sigma  lambda/H: %.4f", r.k0, lam,
                lam / in->geom.depth);
    gsa_summary("law lambda/H = 1 + 1.1 f*^-1.32 at f* = %g: %.4f  (measured/law %.3f)",
                in->geom.fstar, law / in->geom.depth, lam / law);
    int cl;
    FILE *csv = gsa_open_csv(o, &cl);
    if (!csv) {
        psd_result_free(&r);
        return gsa_failure("cannot open CSV output");
    }
    fprintf(csv, "k,psd_radial\n");
    for (int i = 1; i < r.len; i++)
        fprintf(csv, "%.8g,%.8g\n", r.k[i], r.top[i]);
    rc = gsa_finish_csv(csv, cl, o->out);
    if (!rc && o->plot) {
        char title[256];
        snprintf(title, sizeof title, "radial PSD of <z>(x,y), f* %.3g N %g, lambda %.2f",
                 in->geom.fstar, in->geom.depth, lam);
        if (gsfig_spectra(o->plot, r.k, r.top, NULL, r.len, r.k0, 0, title, err, sizeof err))
            rc = gsa_failure(err);
    }
    psd_result_free(&r);
    return rc;
}

int gsp_psd(sfile *f, const gsa_opts *o) { return psd_cmd(f, o, 0); }
