/* h5store: writes a run to sim.h5 in the H5MD 1.1 layout (docs/FORMAT.md).
 *
 * Every per-frame dataset is chunked and extendable along time; the file is
 * flushed after each frame, so a run killed at any moment leaves a file that
 * HDF5 readers open, holding every completed frame. The root attribute
 * `status` says "running" until h5s_close(..., complete = 1) writes
 * "complete", so a cut-short file never passes for a finished one. */
#ifndef GS_H5STORE_H
#define GS_H5STORE_H

#include <stddef.h>
#include <stdint.h>

#include "frame.h"
#include "h5fill.h"
#include "scene.h"

typedef struct h5s h5s;

/* The file's box and clock, not the layer: /particles/grains/box (its z
 * edge the height of the engine's cell grid, a hardsphere scene's cube) and
 * /parameters/drive frequency and period (1 for a hardsphere scene). The
 * layer and its views are engine/geom.h's layer_geom, which /parameters
 * holds as the scene's keys; gransim makes this box from it
 * (store_geometry). */
typedef struct h5s_geom {
    size_t n;                /* grains */
    double edges[3];         /* box edges, finite (docs/FORMAT.md: z is the cell grid's height) */
    const char *boundary[3]; /* "periodic" or "none" */
    double frequency, period;
} h5s_geom;

/* Create `path` (refused if it exists, unless force, or if another run is
 * writing it; engine/outfile.h). *rc (may be NULL) is 0 on success, 2 when
 * the path is refused, 1 for a failure. Writes /h5md,
 * /parameters and the box, and declares the particle series the scene's
 * [output] store asks for (none for store = none). The fields of the
 * scene's [output] views are the caller's to declare (h5s_add_field,
 * h5s_add_count) from engine/fields.c, before the first frame: gransim
 * does it at that frame, when the slab's size is known. */
h5s *h5s_create(const char *path, int force, const scene *sc, const h5s_geom *g, int *rc, char *err,
                size_t errlen);

/* `gransim --resume`: open FILE, a cut-short run's store for PATH (PATH
 * itself or a PATH.<pid>-<k>.part; outfile_adopt takes its lock), for the
 * scene it was written with. Every series the scene stores is opened and
 * checked against the scene's shapes and frames_complete; nothing is
 * written until the next frame, which goes to row frames_complete. Fields are declared again by the
 * caller as for a new store (h5s_add_field opens them). *rc: 0, 2 when the
 * file does not fit (one line naming FILE and the dataset), 1 a failure.
 * A FILE that is not PATH is moved there at its next frame, or at
 * h5s_finish when no frame is left, as h5s_create's. */
h5s *h5s_reopen(const char *file, const char *path, const scene *sc, const h5s_geom *g, int *rc,
                char *err, size_t errlen);
/* A group of the caller's own in the store, written with every frame:
 * gransim's /checkpoint (engine/checkpoint.h), which the store knows
 * nothing of. h5s_file is the store's HDF5 file (an hid_t; the store
 * flushes and closes it) and h5s_file_name its name on disk now (the
 * temporary PATH.<pid>-<k>.part until the first frame, engine/outfile.h),
 * for the caller's messages. */
int64_t h5s_file(const h5s *h);
const char *h5s_file_name(const h5s *h);
/* The writer of that group. frame is called at every frame after the
 * frame's data and before the flush that commits it, with the count that
 * frames_complete will then hold: what it writes is on disk before the
 * count moves on. close is called before the file is closed (the group's
 * handles closed by then) and when setting the writer fails. A store made
 * by h5s_reopen writes nothing before this call, so the caller reads and
 * checks its group first and a refusal leaves the file byte for byte; the
 * call then readies the file for writing. 0, or 1 with err. */
typedef struct h5s_writer {
    int (*frame)(void *user, int64_t frames, char *err, size_t errlen);
    void (*close)(void *user);
    void *user;
} h5s_writer;
int h5s_set_writer(h5s *h, const h5s_writer *w, char *err, size_t errlen);
/* Rows (the second extent) of a stored per-frame dataset, e.g. the slab's
 * /particles/grains/slab/position/value; -1 when it has none. */
int64_t h5s_stored_rows(const h5s *h, const char *dataset);

/* Declare a float field series /observables/<name> (or a path relative to the
 * root when name starts with '/') of per-frame shape dims[rank]; cell and
 * origin (may be NULL) become attributes. Returns its id (>= 0) or -1. Call
 * before the first frame. With the scene's [output] field_digits = D >= 0 the
 * series is stored through HDF5's scale-offset filter (values rounded to
 * 10^-D, packed into the fewest bits per chunk; readers get float32 back),
 * and NaN (an empty cell) is stored as the dataset's fill value H5FILL_EMPTY:
 * the filter keeps the fill value exactly but cannot carry NaN. Readers turn
 * it back with h5fill_to_nan. */
int h5s_add_field(h5s *h, const char *name, int rank, const size_t *dims, const double cell[2],
                  const double origin[2], char *err, size_t errlen);
/* Declare an int32 scalar series /observables/<name> (or a root path), e.g.
 * the slab's grain count. Returns its id (>= 0) or -1. Call before the first
 * frame. */
int h5s_add_count(h5s *h, const char *name, char *err, size_t errlen);
/* Data of field `id` (count `id`) for the frame about to be written by
 * h5s_write_frame; the field's data must stay valid until then. Every
 * declared field needs its data for every frame. Returns 0, or 1 for an id
 * that is not a field (count) of this store. */
int h5s_set_field(h5s *h, int id, const float *data);
/* The H5MD `unit` attribute of field or count `id`'s values (fields_unit).
 * Returns 0, or 1 for an id that is not a field or a failed write. */
int h5s_set_unit(h5s *h, int id, const char *unit);
int h5s_set_count(h5s *h, int id, int32_t value);

/* Append one frame: particle series, plate, Gamma, phase, counters, fields.
 * The file is built under a temporary name and gets its path after the
 * first complete frame (engine/outfile.h); h5s_refused then says whether a
 * failure was the path being taken by another run meanwhile (exit 2). */
int h5s_write_frame(h5s *h, const sim_frame *fr, char *err, size_t errlen);
int h5s_refused(const h5s *h);

/* /h5md/modules/units attribute `system`: the symbols of the unit strings. */
#define H5S_UNIT_SYSTEM "sigma = grain diameter, tau = sqrt(sigma/g) (grain mass = 1)"

int64_t h5s_frames(const h5s *h);
/* Bytes of data written so far: every value and every clock (step, time)
 * appended, as the data type stores them; a filtered dataset (compress > 0,
 * field_digits >= 0) counts the bytes HDF5 allocated for it instead (HDF5's
 * own metadata, the header and /parameters are not counted). */
uint64_t h5s_bytes(const h5s *h);

/* The same bytes by kind: particle series (/particles/grains/position,
 * velocity, angular_velocity), view fields (h5s_add_field / h5s_add_count,
 * e.g. the slab), and the per-frame scalars every run stores (plate, Gamma,
 * phase, cycle, event counters, box edges). total = particles + fields + other. */
typedef struct h5s_usage {
    uint64_t total, particles, fields, other;
} h5s_usage;
void h5s_usage_get(const h5s *h, h5s_usage *u);

/* Close; complete = 1 marks the run finished. Returns 0 or 1 with err. */
int h5s_close(h5s *h, int complete, char *err, size_t errlen);
/* h5s_close, and *kept (may be NULL) = the complete frames the file at the
 * path holds. A store cut short (complete = 0) or whose last writes failed
 * is read back from the disk: one holding no complete frame, or that HDF5
 * cannot open (a flush that failed half-way on a full disk), is removed and
 * *kept is 0. */
int h5s_finish(h5s *h, int complete, int64_t *kept, char *err, size_t errlen);

#endif
