/* sim: the event-driven simulation of one scene.
 *
 * Owns particles, cell grid, event calendar and the plate drive. The run is
 * driven by sim_run(), which hands a sim_frame to a callback at every output
 * time, so a store (h5store) or a renderer can consume frames in-process.
 *
 * Exact event times, no time step (DESIGN.md sections 3-5).
 */
#ifndef GS_SIM_H
#define GS_SIM_H

#include <stddef.h>
#include <stdint.h>

#include "frame.h"
#include "scene.h"

/* Return 0 to go on, non-zero to stop the run with err filled. */
typedef int (*sim_frame_fn)(void *user, const sim_frame *fr, char *err, size_t errlen);

/* Progress: called about every 0.2 s of work with the fraction done. */
typedef void (*sim_progress_fn)(void *user, double done, double cycles_done, const sim_counters *c);

typedef struct sim sim;

/* Build particles (placed without overlap, velocities from the seed). */
sim *sim_create(const scene *sc, char *err, size_t errlen);
void sim_destroy(sim *s);

/* Settle, then drive for sc->cycles, calling `frame` at every output time.
 * A settled sim (sim_settle, or a bed read back: engine/bed.h) is not
 * settled again. Returns 0, or 1 with err filled. */
int sim_run(sim *s, sim_frame_fn frame, void *fuser, sim_progress_fn prog, void *puser, char *err,
            size_t errlen);

/* Settle only: run to the end of settling (the drive's start, engine time
 * sim_drive_start) and stop there; sim_run carries on from that state. With
 * [run] common_bed = 2 the state then depends on nothing of the drive (not
 * its Gamma, protocol or length): gransim --save-bed keeps it, and any
 * drive starts from it bit for bit as from its own settling. prog as for
 * sim_run (the fraction of the settling). 0, or 1 with err. */
int sim_settle(sim *s, sim_progress_fn prog, void *puser, char *err, size_t errlen);

/* Advance to absolute engine time t (events up to t are executed). */
int sim_advance(sim *s, double t, char *err, size_t errlen);

/* Invariant checker: no pair overlap beyond 1e-9 sigma, every grain inside
 * the domain and above the plate, in its cell, calendar consistent.
 * Returns 0 or 1 with the first violation in err. */
int sim_check(sim *s, char *err, size_t errlen);

/* The margins sim_check tests, as numbers (engine/audit.c): the deepest
 * pair overlap (sigma - distance; negative when no pair touches) and the
 * farthest excursion out of the domain (below the plate, beyond the side
 * wall, outside the periodic box; negative inside), now. */
void sim_audit(const sim *s, double *overlap, double *outside);

/* Read access for tests and tools. */
size_t sim_count(const sim *s);
double sim_time(const sim *s);        /* engine time, from t = 0 */
double sim_drive_start(const sim *s); /* engine time when driving starts */
const sim_counters *sim_get_counters(const sim *s);
/* Positions/velocities of all grains at the current time, [n][3]. */
void sim_state(const sim *s, double *pos, double *vel, double *angvel);
/* Kinetic (translational + rotational) and potential energy, m = g = 1. */
void sim_energy(const sim *s, double *kin, double *rot, double *pot);
/* Replace the state (for tests): positions, velocities, angular velocities. */
int sim_set_state(sim *s, const double *pos, const double *vel, const double *angvel, char *err,
                  size_t errlen);

#endif
