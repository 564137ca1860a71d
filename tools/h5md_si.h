/* h5md_si: a copy of a run's particles in SI-based units, for readers that
 * know only physical units (MDAnalysis' H5MD reader with its default
 * convert_units = True accepts lengths in nm, A, pm or fm, times in s, ps,
 * fs or ns and velocities in m s-1, nm ps-1, ...; it refuses sigma).
 *
 * The run store keeps reduced units (sigma, tau = sqrt(sigma/g); docs/FORMAT.md).
 * Given the grain diameter sigma_m in metres and g in m s^-2, the copy holds
 * positions and box edges in nm (x 1e9 sigma_m), times in s (x sqrt(sigma_m/g))
 * and velocities in m s-1 (x sqrt(g sigma_m)), as H5MD 1.1 elements with
 * their `unit` attributes, and the factors in /parameters/export. Positions
 * stay float32 (a relative rounding of 6e-8, as in the store).
 *
 *   rc = si_export("sim.h5", "sim_si.h5", force, 165e-6, 9.81, err, sizeof err);
 *
 * Returns 0, 2 (bad input: the store cannot serve it, OUT exists without
 * force, a factor not finite and > 0) or 1 (a failure), with one line in
 * err. OUT is written under a temporary name and appears only complete
 * (engine/outfile).
 */
#ifndef GS_H5MD_SI_H
#define GS_H5MD_SI_H

#include <stddef.h>

int si_export(const char *in, const char *out, int force, double sigma_m, double g, char *err,
              size_t errlen);

#endif
