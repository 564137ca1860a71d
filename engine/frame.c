/* frame: the counters' names and their array form (frame.h). */
#include "frame.h"

#include <string.h>

const char *const sim_counter_names[SIM_NCOUNTERS] = {
    "events",  "pair",       "plate", "wall",       "cell",     "rest",
    "takeoff", "tc_elastic", "stale", "root_iters", "wall_slow"};

void sim_counters_array(const sim_counters *c, uint64_t out[SIM_NCOUNTERS])
{
    const uint64_t v[SIM_NCOUNTERS] = {c->events, c->pair,       c->plate,    c->wall,
                                       c->cell,   c->rest,       c->takeoff,  c->tc_elastic,
                                       c->stale,  c->root_iters, c->wall_slow};
    memcpy(out, v, sizeof v);
}
