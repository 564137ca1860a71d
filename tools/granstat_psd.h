/* granstat_psd: the psd and wavelength commands of granstat (docs/GRANSTAT.md).
 *
 * psd: the top and bottom surface spectra of a quasi-2D layer (Fig. 8);
 * wavelength: the pattern's wavelength against the law (a 1D spectrum of the
 * top surface, or the radially averaged spectrum of <z>(x, y) in 3D), and
 * with --every W one spectrum per window of W cycles. Both print the summary
 * lines and write the CSV and plot granstat's options ask for; they return
 * granstat's exit status (0, 1 a failure, 2 bad input after its one line).
 */
#ifndef GS_GRANSTAT_PSD_H
#define GS_GRANSTAT_PSD_H

#include "granstat_args.h"
#include "stat_file.h"

int gsp_psd(sfile *f, const gsa_opts *o);
int gsp_wavelength(sfile *f, const gsa_opts *o);

#endif
