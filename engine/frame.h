/* frame: what the engine hands out at every output time, below both the
 * engine (sim) and the store (h5store): the event counters and the frame.
 *
 * A frame's arrays belong to whoever made it and stay valid until the
 * callback it was given to returns; the counters are cumulative from the
 * start of the run (settling included), in the struct order that
 * sim_counter_names lists. */
#ifndef GS_FRAME_H
#define GS_FRAME_H

#include <stddef.h>
#include <stdint.h>

/* How often each kind of event and each numerical rule fired. Stored with
 * the run (/observables/events/...). */
typedef struct sim_counters {
    uint64_t events;     /* all events executed (stale ones excluded) */
    uint64_t pair;       /* grain-grain collisions */
    uint64_t plate;      /* grain-plate collisions */
    uint64_t wall;       /* grain-side wall collisions */
    uint64_t cell;       /* cell crossings */
    uint64_t rest;       /* rest rule: a grain started riding the plate */
    uint64_t takeoff;    /* a riding grain left the plate */
    uint64_t tc_elastic; /* TC model made a collision elastic */
    uint64_t stale;      /* invalidated calendar entries skipped */
    uint64_t root_iters; /* iterations of the guaranteed first-root search */
    uint64_t wall_slow;  /* side-wall contacts slower than rest_speed, made elastic */
} sim_counters;

#define SIM_NCOUNTERS 11
/* Names of the counters in struct order (for storage and reports). */
extern const char *const sim_counter_names[SIM_NCOUNTERS];
void sim_counters_array(const sim_counters *c, uint64_t out[SIM_NCOUNTERS]);

typedef struct sim_frame {
    int64_t index; /* frame number, 0.. */
    int64_t step;  /* events executed so far (H5MD "step") */
    double time;   /* since the start of driving, sqrt(sigma/g) */
    double cycle;  /* time / T */
    double phase;  /* plate phase in [0,1): z_p = A sin(2 pi phase) */
    double plate_z, plate_v, gamma;
    size_t n;
    const float *pos;    /* [n][3], periodic coordinates wrapped into the box */
    const float *vel;    /* [n][3] */
    const float *angvel; /* [n][3] */
    sim_counters counters;
} sim_frame;

#endif
