/* runstore: the store of a gransim run: sim.h5 (engine/h5store) with the
 * fields of the scene's [output] views (engine/fields) and the engine's
 * checkpoint (engine/checkpoint), which the store itself knows nothing of.
 *
 * The view series are declared at the first frame: the slab's row count is
 * fixed by that frame's slab population (docs/FORMAT.md). The checkpoint is
 * the store's writer (h5s_set_writer): its slot is written at every frame
 * before the flush that commits the frame. */
#ifndef GS_RUNSTORE_H
#define GS_RUNSTORE_H

#include <stddef.h>
#include <stdint.h>

#include "fields.h"
#include "h5store.h"
#include "scene.h"
#include "sim.h"

/* The view fields of the scene's [output] views, written beside (or instead
 * of) the particle series. */
typedef struct viewstore {
    fields *f;
    int id[FIELDS_COUNT]; /* h5s series of each computed field, -1 none */
    int count_id;         /* /particles/grains/slab/count */
    int declared;
    size_t dropped_max; /* most slab grains left out at one frame */
} viewstore;

/* Open sim.h5 at out (*store) and the binning of the scene's views (vs)
 * for a run of n grains. Returns 0, 1 or 2 with err. */
int runstore_open(h5s **store, viewstore *vs, const scene *sc, const char *out, int force, size_t n,
                  char *err, size_t errlen);
/* --resume: reopen the cut-short store FILE (for PATH) and its view
 * fields, with the slab as many rows as the file's. Returns 0, 1 or 2. */
int runstore_reopen(h5s **store, viewstore *vs, const scene *sc, const char *file, const char *path,
                    size_t n, char *err, size_t errlen);
/* The view fields of frame fr into the store (declared at the first). */
int runstore_fields(h5s *store, viewstore *vs, const sim_frame *fr, char *err, size_t errlen);

/* Keep s's state in the store's /checkpoint (engine/checkpoint.h), written
 * at every frame before it is counted in frames_complete. reopened = 0 (a
 * store of runstore_open): creates /checkpoint. reopened = 1: reads the
 * slot frames_complete names into s (made by sim_create from the same
 * scene), validated, before the store writes anything. path: the run's
 * file, for messages. 0, 2 (the file does not fit) or 1, with err. The
 * store closes the checkpoint with itself. */
int runstore_checkpoint(h5s *store, sim *s, int reopened, const char *path, char *err,
                        size_t errlen);

#endif
