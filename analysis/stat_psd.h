/* stat_psd: the surface spectra of a run store, averaged over frames
 * (granstat psd and wavelength; Moon et al. 2002, Fig. 8).
 *
 * psd_surfaces: the power spectral densities along x of the top and the
 * bottom surface of a quasi-2D layer (spec_surfaces on the positions), or
 * of the top surface alone from the stored /observables/surface_height
 * field (the highest cell of each column), averaged over the frames picked
 * by strobe_pick. The pattern peak k0 is the top PSD's largest peak at
 * m >= 2 (m = 1 is the box mode, dominated by tilt and drift); the
 * undulation is the bottom PSD's largest peak at k < k0/3, so that the
 * subharmonic k0/2 of an f/4 pattern is not taken for it.
 *
 * psd_columns: the radially averaged 2D spectrum of the column heights
 * <z>(x, y) (stat_cols) of a 3D layer, its peak k0 at m >= 2.
 *
 *   psd_result r;
 *   if (psd_surfaces(f, at_phase, from, to, cell, &r, err, sizeof err)) ...
 *
 * Frames of cycles from <= c < to (to = INFINITY: to the end of the run).
 *   for (int i = 1; i < r.len; i++) ... r.k[i], r.top[i], r.bot[i]
 *   psd_result_free(&r);
 *
 * Invariants: k[i] = i dk, k[0] = 0 (the mean, never a peak); bot is NaN
 * where have_bot is 0; iu < 0 when no undulation peak was looked for.
 * Errors: 0, or 1 (failure) / 2 (the file cannot serve it: no data, no
 * frame at the phase, an empty layer) with one line in err.
 */
#ifndef GS_STAT_PSD_H
#define GS_STAT_PSD_H

#include <stddef.h>
#include <stdint.h>

#include "stat_cols.h"
#include "stat_file.h"

typedef struct psd_result {
    int len;               /* wavenumbers k[0..len) */
    int frames;            /* frames averaged */
    int nx;                /* bins along x (psd_surfaces) */
    int have_bot;          /* bot holds the bottom surface's PSD */
    int64_t last_frame;    /* the last frame used */
    double *k, *top, *bot; /* bot: NULL for psd_columns */
    int i0;                /* pattern peak: bin, k, PSD */
    double k0, p0;
    int iu; /* undulation peak (bottom): bin or -1, k, PSD, bot[i0] */
    double ku, pu, pb0;
    cols_grid g;    /* psd_columns: the grid */
    int from_field; /* psd_columns: 1 from /observables/mean_height */
} psd_result;

/* cell: bin size along x (0: 1 sigma); at_phase NaN: every frame. */
int psd_surfaces(sfile *f, double at_phase, double from, double to, double cell, psd_result *r,
                 char *err, size_t errlen);
/* cell: as cols_source_init (0: default); the (x, y) grid. */
int psd_columns(sfile *f, double at_phase, double from, double to, double cell, psd_result *r,
                char *err, size_t errlen);
void psd_result_free(psd_result *r);

#endif
