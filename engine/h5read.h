/* h5read: the one reader of a run store sim.h5 (docs/FORMAT.md), shared by
 * granrender (render/simfile.c) and granstat (analysis/stat_file.c).
 *
 * Opening validates the file (exists, is HDF5, has /h5md of version 1.x,
 * holds a complete frame) and finds what it holds; frames are then read one
 * at a time into the caller's buffers, so memory does not grow with the
 * number of frames. A run killed mid-frame leaves datasets of different
 * lengths: the frame count is the shortest per-frame dataset. Every message
 * is one line naming the file and the dataset or value at fault.
 *
 *   h5r *f = h5r_open("sim.h5", err, sizeof err);
 *   const h5r_info *in = h5r_get_info(f);
 *   float *xyz = malloc(in->n * 3 * sizeof *xyz);
 *   h5r_read_frame(f, H5R_POSITION, t, xyz, err, sizeof err);
 *   h5r_close(f);
 *
 * HDF5's own error printing is off inside every call (this reader reports
 * its own messages) and the caller's setting is restored afterwards.
 */
#ifndef GS_H5READ_H
#define GS_H5READ_H

#include <stddef.h>

#include "geom.h"

/* Per-frame float arrays value[T][rows][cols] ("sets"). Fields come in the
 * order of engine/fields.h (FIELDS_SURFACE_HEIGHT .. FIELDS_SPACETIME_PX). */
enum {
    H5R_POSITION,      /* /particles/grains/position, [n][3] */
    H5R_VELOCITY,      /* /particles/grains/velocity, [n][3] */
    H5R_SLAB_POSITION, /* /particles/grains/slab/position, [nslab][3] */
    H5R_SLAB_VELOCITY, /* /particles/grains/slab/velocity, [nslab][3] */
    H5R_FIELD0,        /* /observables/<field>: [ny][nx], spacetime_px [nx] */
    H5R_NSETS = H5R_FIELD0 + 5
};

/* Per-frame double scalars value[T]. The frame time comes from the first
 * of the particle and field groups that has one. The plate events (a
 * cumulative count) do not count towards `frames`: a shorter series fails
 * to read instead. */
enum { H5R_PLATE, H5R_PHASE, H5R_CYCLE, H5R_GAMMA, H5R_PLATE_EVENTS, H5R_TIME, H5R_NSCALARS };

/* Bits of h5r_info.has: sets first, then scalars. */
#define H5R_HAS_SET(set)  (1 << (set))
#define H5R_HAS_SCALAR(k) (1 << (H5R_NSETS + (k)))

/* Frames a file may hold (a run of 1e6 cycles at 100 frames per cycle). */
#define H5R_MAX_FRAMES 100000000

typedef struct h5r_info {
    const char *path;
    size_t frames;       /* complete frames (>= 1) */
    int complete;        /* root attr status == "complete" */
    int has;             /* H5R_HAS_* bits */
    int h5md_version[2]; /* /h5md version, {0, 0} when the attribute is absent */
    size_t n;            /* grains per frame in position (0 when absent) */
    size_t nslab;        /* rows of the slab arrays (0 when absent) */
    double edges[3];     /* /particles/grains/box/edges, NaN when absent */
    /* The layer (engine/geom.h) from /parameters, with geom_defaults where
     * the file does not say; dimension: /parameters/layer, else the box's
     * attribute, else 3; cylinder: geometry = cylinder (no geometry: a
     * (D, D, 0) box); lx, ly: /parameters/layer (cylinder: the diameter),
     * else the box edges, lx NaN when neither says; gamma_max NaN (the file
     * does not hold it). */
    layer_geom geom;
    size_t particles; /* n, else particles_actual (see read_params) */
} h5r_info;

/* Frame shape of a set: rows x cols floats (cols = 1 for rank 2); the
 * group's cell and origin attributes, NaN when absent; the dataset's length. */
typedef struct h5r_shape {
    int rank; /* of value[T][...]: 2 or 3 */
    size_t rows, cols;
    double cell[2], origin[2];
    size_t len; /* rows of value along axis 0 in the file (>= frames) */
} h5r_shape;

typedef struct h5r h5r;

h5r *h5r_open(const char *path, char *err, size_t errlen);
/* h5r_open of the bytes on disk, even while this process still has the
 * file open for writing (a store whose last flush or close failed: HDF5
 * would otherwise hand back its own cached view of it), and without file
 * locks. For the writer's check of what it leaves behind. */
h5r *h5r_open_independent(const char *path, char *err, size_t errlen);
void h5r_close(h5r *f);
const h5r_info *h5r_get_info(const h5r *f);

/* The shape of a stored set, NULL when the file does not hold it. */
const h5r_shape *h5r_get_shape(const h5r *f, int set);
/* The value dataset's path ("/particles/grains/position/value"), and a
 * short name for messages ("positions", "mean_height"). */
const char *h5r_set_path(int set);
const char *h5r_set_name(int set);
/* The field set stored as /observables/<name>, or -1. */
int h5r_field_set(const char *name);

/* Frame t of `set` into buf[rows * cols]. Empty cells of fields written
 * with [output] field_digits (the fill value H5FILL_EMPTY) come back as NaN;
 * particle arrays must be finite (the slab in its first `count` rows).
 * Returns 0, or -1 with a message (out of range, unreadable chunk, NaN). */
int h5r_read_frame(h5r *f, int set, size_t t, float *buf, char *err, size_t errlen);

/* Valid rows of the slab arrays at frame t (nslab when no count is stored). */
int h5r_slab_count(h5r *f, size_t t, size_t *count, char *err, size_t errlen);

/* Scalar k at frame t; NaN when not stored, except the cycle, which is
 * time / period then (period known). Stored values must be finite. */
int h5r_read_scalar(h5r *f, int k, size_t t, double *v, char *err, size_t errlen);

/* Scalar k at every frame into out[frames], with the same rules. */
int h5r_read_series(h5r *f, int k, double *out, char *err, size_t errlen);

#endif
