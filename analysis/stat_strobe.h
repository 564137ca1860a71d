/* stat_strobe: the frames of a run store taken at one plate phase, as a
 * stroboscope would take them, and the column heights at that phase.
 *
 * granstat's psd and wavelength average spectra over frames (all of them,
 * or one per cycle at a plate phase: strobe_pick); phase, bubbles and
 * period3 compare the column heights of consecutive cycles at one plate
 * phase (strobe_run). When no phase is given, strobe_run tries every stored
 * phase of one cycle and keeps the one where a strength function is
 * largest: strobe_stagger_strength for the 2T-periodic motion of f/2 and
 * f/4 patterns (phase, bubbles), strobe_period3_strength for the 3T one of
 * f/3 and f/6 domains (Moon et al. 2002, Sec. VI). strobe_landing_phase
 * finds the stored phase just before the layer lands (Fig. 8: "just before
 * the layer collided with the container").
 *
 * Invariants: frames before cycle `from` are never used; a strobe_run holds
 * m >= 3 strobed cycles, heights h[q * ncell + c] of cycle cycles[q], in
 * increasing cycle order (gaps possible: phase_field refuses across one).
 * Errors: 0, or 1 (failure) / 2 (the file cannot serve it) with one line.
 */
#ifndef GS_STAT_STROBE_H
#define GS_STAT_STROBE_H

#include <stddef.h>
#include <stdint.h>

#include "stat_cols.h"
#include "stat_file.h"

/* The frames at plate phase at_phase (one per cycle; NaN: every frame) of
 * the drive cycles from <= c < to (to = INFINITY: to the end), with their
 * cycles; returns how many. */
int64_t strobe_pick(sfile *f, double at_phase, double from, double to, int64_t *frames,
                    int64_t *cycles);

/* The stored plate phase before the sharpest rise of the mean fraction of
 * grains within `contact` of the plate (frames from cycle `from`); NaN
 * without positions or with fewer than 4 (or more than 256) frames a cycle. */
double strobe_landing_phase(sfile *f, double from, double contact);

/* How strongly strobed heights h[m][nc] of cycles cyc show a motion. */
typedef double (*strobe_strength_fn)(const double *h, int64_t m, size_t nc, const int64_t *cyc);
double strobe_stagger_strength(const double *h, int64_t m, size_t nc, const int64_t *cyc);
double strobe_period3_strength(const double *h, int64_t m, size_t nc, const int64_t *cyc);

/* What a strobe_run reads: grid (cols_source_init's two_d and cell), the
 * plate phase (NaN: the strongest by `strength`), the first cycle, and the
 * smoothing window in sigma (NaN: the law's wavelength, phys.h). */
typedef struct strobe_req {
    int two_d;
    double cell, at_phase, from, smooth;
} strobe_req;

/* Staggered, smoothed local phase field per analysed cycle. */
typedef struct strobe_run {
    cols_source s;
    int64_t m; /* strobed cycles */
    int64_t *frames, *cycles;
    double *h;     /* m x ncell */
    double phase;  /* plate phase used */
    double smooth; /* sigma */
} strobe_run;

int strobe_run_init(strobe_run *r, sfile *f, const strobe_req *q, strobe_strength_fn strength,
                    char *err, size_t errlen);
void strobe_run_free(strobe_run *r);

/* The smoothed staggered field of strobed cycle q (1 <= q <= m-2) into s:
 * 0, 1 when the cycles q-1, q, q+1 are not consecutive, -1 out of memory. */
int strobe_phase_field(const strobe_run *r, int64_t q, double *s);

#endif
