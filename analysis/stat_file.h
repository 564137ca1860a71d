/* stat_file: read-only access to a run store sim.h5 (docs/FORMAT.md) for granstat.
 *
 * At open it reads the box, the scene parameters granstat needs and the
 * per-frame observables (time, cycle, plate phase, plate position, Gamma,
 * cumulative plate-collision count); particle frames and view fields are read
 * one frame at a time on demand. A file still being written ("running") is
 * read up to its last complete frame: the frame count is the smallest length
 * of its per-frame datasets. Opening, validation and frame reads are
 * engine/h5read's (the reader granrender uses too); this layer adds what
 * granstat needs (period, depth, box, plate position) and its defaults.
 * The layer is h5read's layer_geom (engine/geom.h), measured in the box.
 *
 *   sfile *f;
 *   if (sfile_open("sim.h5", &f, err, sizeof err)) ...
 *   const sfile_info *in = sfile_get_info(f);
 *   sfile_read_positions(f, frame, xyz, err, sizeof err);
 *   sfile_close(f);
 *
 * Errors: 0, or -1 with one line naming the file and the dataset at fault
 * (h5read's messages: "no such file", "not an HDF5 file", NaN data, ...).
 */
#ifndef GS_STAT_FILE_H
#define GS_STAT_FILE_H

#include <stddef.h>
#include <stdint.h>

#include "geom.h"

typedef struct sfile sfile;

typedef struct sfile_info {
    /* The layer and the drive (engine/geom.h) as h5read reads them, but for
     * lx, ly: the stored box's x and y edges, the box granstat measures in
     * (a layer's lx and ly, or D; for dimension 2 the plane's y edge, not
     * the scene's ly; a hardsphere store's cube). Opening checks that
     * period, depth and lx are > 0. */
    layer_geom geom;
    int64_t nframes; /* complete frames */
    int64_t n;       /* grains (0 when no particle data) */
    int has_positions, has_velocities;
} sfile_info;

int sfile_open(const char *path, sfile **out, char *err, size_t errlen);
void sfile_close(sfile *f);
const sfile_info *sfile_get_info(const sfile *f);
const char *sfile_path(const sfile *f);

/* Per-frame arrays of length nframes (never NULL; plate_events may hold NaN
 * when the file has no /observables/events/plate). */
const double *sfile_time(const sfile *f);
const double *sfile_cycle(const sfile *f);
const double *sfile_phase(const sfile *f);
const double *sfile_plate(const sfile *f);
const double *sfile_gamma(const sfile *f);
const double *sfile_plate_events(const sfile *f);

/* xyz[n][3] of frame `frame` (lab frame, plate not subtracted). */
int sfile_read_positions(sfile *f, int64_t frame, float *xyz, char *err, size_t errlen);
int sfile_read_velocities(sfile *f, int64_t frame, float *v, char *err, size_t errlen);

/* A 2D view field /observables/<name>/value[T][ny][nx]: 1 if present (fills
 * nx, ny, cell, origin), 0 if not. */
int sfile_field_shape(const sfile *f, const char *name, int *nx, int *ny, double cell[2],
                      double origin[2]);
int sfile_read_field(sfile *f, const char *name, int64_t frame, float *buf, char *err,
                     size_t errlen);

/* Stroboscopic selection: the frame nearest plate phase `phase` (in [0,1)) in
 * each drive cycle, kept when within half a frame spacing of it. Writes up to
 * `cap` frame indices and their integer cycle numbers c = round(cycle - phase);
 * returns the count. */
int64_t sfile_strobe(const sfile *f, double phase, int64_t *frames, int64_t *cycles, int64_t cap);

#endif
