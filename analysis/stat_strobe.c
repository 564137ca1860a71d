/* stat_strobe: frames at one plate phase and the column heights there
 * (stat_strobe.h states the conventions). */
#include "stat_strobe.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "phys.h"
#include "stat_phase.h"

/* The stored plate phase just before the layer lands: over the frames after
 * --from, the mean fraction of grains within `contact` of the plate per stored
 * phase of the cycle; the landing is the sharpest rise of that fraction from
 * one stored phase to the next, and the phase before it is returned (NaN if
 * the file has no positions or fewer than 4 frames per cycle). */
double strobe_landing_phase(sfile *f, double from, double contact)
{
    const sfile_info *in = sfile_get_info(f);
    const double *cy = sfile_cycle(f), *zp = sfile_plate(f);
    double dc = in->nframes > 1 ? cy[1] - cy[0] : 1;
    int per = dc > 0 ? (int)floor(1.0 / dc + 0.5) : 0;
    if (!in->has_positions || per < 4 || per > 256)
        return NAN;
    double sum[256] = {0}, cnt[256] = {0};
    float *buf = malloc((size_t)in->n * 3 * sizeof *buf);
    char err[1024];
    if (!buf)
        return NAN;
    for (int64_t fr = 0; fr < in->nframes; fr++) {
        if (cy[fr] < from || sfile_read_positions(f, fr, buf, err, sizeof err))
            continue;
        double ph = cy[fr] - floor(cy[fr]);
        int k = (int)floor(ph * per + 0.5) % per;
        long near = 0;
        for (int64_t p = 0; p < in->n; p++)
            near += buf[3 * p + 2] - 0.5 - zp[fr] < contact;
        sum[k] += (double)near / in->n;
        cnt[k] += 1;
    }
    free(buf);
    int best = -1;
    double rise = -1;
    for (int k = 0; k < per; k++) {
        int km = (k + per - 1) % per;
        if (!cnt[k] || !cnt[km])
            continue;
        double d = sum[k] / cnt[k] - sum[km] / cnt[km];
        if (d > rise) {
            rise = d;
            best = km;
        }
    }
    if (best < 0)
        return NAN;
    double ph = cy[0] + (double)best / per;
    return ph - floor(ph);
}

/* Frames used by psd/wavelength: at a fixed phase when asked, else all. */
int64_t strobe_pick(sfile *f, double at_phase, double from, double to, int64_t *frames,
                    int64_t *cycles)
{
    const sfile_info *in = sfile_get_info(f);
    const double *cy = sfile_cycle(f);
    int64_t m = 0;
    if (!isnan(at_phase)) {
        int64_t k = sfile_strobe(f, at_phase, frames, cycles, in->nframes);
        for (int64_t i = 0; i < k; i++)
            if (cy[frames[i]] >= from && cy[frames[i]] < to) {
                frames[m] = frames[i];
                cycles[m] = cycles[i];
                m++;
            }
        return m;
    }
    for (int64_t i = 0; i < in->nframes; i++)
        if (cy[i] >= from && cy[i] < to) {
            frames[m] = i;
            cycles[m] = (int64_t)floor(cy[i]);
            m++;
        }
    return m;
}

void strobe_run_free(strobe_run *r)
{
    cols_source_free(&r->s);
    free(r->frames);
    free(r->cycles);
    free(r->h);
}

/* Mean |s| (unsmoothed stagger) over the grid and the strobed cycles h[m][nc]:
 * how strongly the layer shows a 2T-periodic motion at the strobe phase the
 * heights were sampled at (used to pick that phase automatically). */
double strobe_stagger_strength(const double *h, int64_t m, size_t nc, const int64_t *cyc)
{
    double sum = 0;
    long cnt = 0;
    for (int64_t q = 1; q + 1 < m; q++) {
        if (cyc[q + 1] - cyc[q - 1] != 2)
            continue;
        for (size_t c = 0; c < nc; c++) {
            double v = h[q * nc + c] - 0.5 * (h[(q - 1) * nc + c] + h[(q + 1) * nc + c]);
            if (!isnan(v)) {
                sum += fabs(v);
                cnt++;
            }
        }
    }
    return cnt ? sum / cnt : 0;
}

static int load_strobe(strobe_run *r, sfile *f, double from, double ph, char *err, size_t errlen)
{
    const sfile_info *in = sfile_get_info(f);
    size_t nc = (size_t)r->s.g.nx * r->s.g.ny;
    int64_t k = sfile_strobe(f, ph, r->frames, r->cycles, in->nframes);
    r->m = 0;
    for (int64_t q = 0; q < k; q++) {
        if (sfile_cycle(f)[r->frames[q]] < from)
            continue;
        r->frames[r->m] = r->frames[q];
        r->cycles[r->m] = r->cycles[q];
        if (cols_source_heights(&r->s, r->frames[r->m], r->h + r->m * nc, err, errlen))
            return -1;
        r->m++;
    }
    return 0;
}

/* strength: how strongly the strobed heights show the motion the command
 * looks for (picks the plate phase when --at-phase is not given). */
int strobe_run_init(strobe_run *r, sfile *f, const strobe_req *rq, strobe_strength_fn strength,
                    char *err, size_t errlen)
{
    memset(r, 0, sizeof *r);
    const sfile_info *in = sfile_get_info(f);
    int rc = cols_source_init(&r->s, f, rq->two_d, rq->cell, err, errlen);
    if (rc)
        return rc;
    size_t nc = (size_t)r->s.g.nx * r->s.g.ny;
    r->frames = malloc(in->nframes * sizeof *r->frames);
    r->cycles = malloc(in->nframes * sizeof *r->cycles);
    int64_t maxc = (int64_t)ceil(sfile_cycle(f)[in->nframes - 1]) + 2;
    r->h = malloc((size_t)maxc * nc * sizeof *r->h);
    if (!r->frames || !r->cycles || !r->h) {
        snprintf(err, errlen, "out of memory");
        return 1;
    }
    r->smooth =
        isnan(rq->smooth) ? phys_wavelength_law(in->geom.fstar, in->geom.depth) : rq->smooth;
    if (!isnan(rq->at_phase)) {
        r->phase = rq->at_phase;
        if (load_strobe(r, f, rq->from, r->phase, err, errlen))
            return 1;
    } else {
        /* Try each stored phase of one cycle; keep the one with the largest
         * signal (phase: the 2T-periodic one, where even and odd cycles
         * differ most; period3: the 3T-periodic share). */
        const double *cy = sfile_cycle(f);
        double dc = in->nframes > 1 ? cy[1] - cy[0] : 1;
        int per = dc > 0 && dc < 1 ? (int)floor(1.0 / dc + 0.5) : 1;
        if (per > 32)
            per = 32;
        double best = -1, bestph = 0;
        for (int k = 0; k < per; k++) {
            double ph = cy[0] + k * dc;
            ph -= floor(ph);
            if (load_strobe(r, f, rq->from, ph, err, errlen))
                return 1;
            double sgt = strength(r->h, r->m, nc, r->cycles);
            if (sgt > best) {
                best = sgt;
                bestph = ph;
            }
        }
        r->phase = bestph;
        if (load_strobe(r, f, rq->from, r->phase, err, errlen))
            return 1;
    }
    if (r->m < 3) {
        snprintf(err, errlen,
                 "%s: phase needs frames at one plate phase in at least 3 "
                 "consecutive cycles (found %lld)",
                 sfile_path(f), (long long)r->m);
        return 2;
    }
    return 0;
}

/* Smoothed staggered field of strobed cycle q (1 <= q <= m-2), into s. */
int strobe_phase_field(const strobe_run *r, int64_t q, double *s)
{
    const cols_grid *g = &r->s.g;
    size_t nc = (size_t)g->nx * g->ny;
    if (r->cycles[q + 1] - r->cycles[q - 1] != 2)
        return 1; /* a gap in the cycles */
    phase_stagger(r->h + (q - 1) * nc, r->h + q * nc, r->h + (q + 1) * nc, nc, r->cycles[q], s);
    /* Box half-width: the window W spans 2 r + 1 cells ~ W. */
    int rx = (int)floor(0.5 * r->smooth / g->dx),
        ry = g->ny > 1 ? (int)floor(0.5 * r->smooth / g->dy) : 0;
    return phase_smooth(s, g->nx, g->ny, rx, ry, g->periodic) ? -1 : 0;
}

/* Mean period-3 share (phase_period3) over the cells of every 6-cycle window
 * of the strobed heights h[m][nc] (picks the plate phase for period3). */
double strobe_period3_strength(const double *h, int64_t m, size_t nc, const int64_t *cyc)
{
    double *fr = malloc(nc * sizeof *fr);
    int *rs = malloc(nc * sizeof *rs);
    double sum = 0;
    long cnt = 0;
    /* at most ~16 windows spread over the run: the choice needs no more */
    int64_t step = m > 96 ? m / 16 : 1;
    for (int64_t q = 5; fr && rs && q < m; q += step) {
        if (cyc[q] - cyc[q - 5] != 5)
            continue;
        const double *w[6];
        for (int j = 0; j < 6; j++)
            w[j] = h + (q - 5 + j) * nc;
        phase_period3(w, cyc[q - 5], nc, fr, rs);
        for (size_t c = 0; c < nc; c++)
            if (!isnan(fr[c])) {
                sum += fr[c];
                cnt++;
            }
    }
    free(fr);
    free(rs);
    return cnt ? sum / cnt : 0;
}
