/* drive: the plate z_p(t) = A_k sin(omega t) with one amplitude per cycle.
 *
 * Cycle k spans [kT, (k+1)T). Its amplitude is A_k = Gamma_k g / omega^2,
 * Gamma_k from the scene's protocol (DESIGN.md s.2). Changes act at the upward
 * zero crossing t = kT, where z_p = 0, so the plate position is continuous;
 * its velocity jumps (the plate has infinite mass). The first settle_cycles
 * cycles have Gamma = 0 (a still plate). */
#ifndef GS_DRIVE_H
#define GS_DRIVE_H
#include "scene.h"

typedef struct drive drive;

drive *drive_create(const scene *s, char *err, size_t errlen);
/* The drive of settling alone ([run] common_bed = 2): the scene's period,
 * start and end, and a still plate in every cycle, so that nothing that
 * uses it depends on the Gamma or protocol that follows. */
drive *drive_create_still(const scene *s, char *err, size_t errlen);
void drive_destroy(drive *d);

double drive_omega(const drive *d);
double drive_period(const drive *d);
double drive_start(const drive *d); /* engine time at which driving starts */
double drive_end(const drive *d);   /* engine time at which the run ends */
double drive_gamma(const drive *d, double t);
double drive_amp(const drive *d, double t);
double drive_z(const drive *d, double t);
double drive_v(const drive *d, double t);
/* Both at once (one sincos: the gap functions of the root search need f and
 * f', and the trigonometry is most of their cost). */
void drive_zv(const drive *d, double t, double *z, double *v);
double drive_a(const drive *d, double t);
/* Bound on |plate acceleration| over the whole run: g * Gamma_max. */
double drive_amax(const drive *d);
/* The same bound over the cycles that [t0, t1] touches: g * max Gamma_k
 * (0 over a still plate). Searches over a short window use it, so that the
 * settling cycles and the low part of a ramp are not searched with the
 * run's largest acceleration. */
double drive_amax_between(const drive *d, double t0, double t1);
/* Lowest plate position over the run: -A_max. */
double drive_zmin(const drive *d);
/* Next cycle boundary strictly after t at which A changes; HUGE_VAL if none. */
double drive_next_change(const drive *d, double t);
/* First time >= t at which the plate acceleration is <= -g (a resting grain
 * leaves the plate); HUGE_VAL if it never is before the end of the run. */
double drive_takeoff(const drive *d, double t);
/* End of the window that starts at a take-off time t: the first time after t
 * at which the plate acceleration rises back above -g. */
double drive_window_end(const drive *d, double t);
/* Plate phase in [0,1) at t. */
double drive_phase(const drive *d, double t);

#endif
