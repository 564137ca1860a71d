/* simfile: read a sim.h5 run store (docs/FORMAT.md) one frame at a time.
 *
 * Opening validates the file (exists, is HDF5, is H5MD 1.x, has frames) and
 * finds what it holds; reading a frame fills buffers allocated at open, so
 * memory does not grow with the number of frames. A run killed mid-frame
 * leaves datasets of different lengths: the frame count is the shortest.
 * Every message names the file and what is missing or wrong. Opening,
 * validation and reading are engine/h5read's (granstat's reader too); this
 * layer adds the renderer's side: a buffer per stored set, the field grid and
 * strip, and which views the file can serve.
 *
 * Views are named by the FIELDS_VIEW_* bits of fields.h.
 */
#ifndef RENDER_SIMFILE_H
#define RENDER_SIMFILE_H

#include <stddef.h>

#include "fields.h"

/* What the file holds (simfile_info.has). */
enum {
    SIMFILE_POSITION = 1 << 0,       /* /particles/grains/position */
    SIMFILE_VELOCITY = 1 << 1,       /* /particles/grains/velocity */
    SIMFILE_SLAB = 1 << 2,           /* /particles/grains/slab/{position,count} */
    SIMFILE_SLAB_VELOCITY = 1 << 3,  /* /particles/grains/slab/velocity */
    SIMFILE_SURFACE_HEIGHT = 1 << 4, /* /observables/<field>, in fields.h order */
    SIMFILE_MEAN_HEIGHT = 1 << 5,
    SIMFILE_MOMENTUM_H = 1 << 6,
    SIMFILE_MOMENTUM_Z = 1 << 7,
    SIMFILE_SPACETIME_PX = 1 << 8,
    SIMFILE_PLATE = 1 << 9,  /* /observables/plate_position */
    SIMFILE_PHASE = 1 << 10, /* /observables/phase */
    SIMFILE_CYCLE = 1 << 11, /* /observables/cycle */
    SIMFILE_GAMMA = 1 << 12, /* /observables/gamma */
};
/* The bit of stored field `which` (FIELDS_SURFACE_HEIGHT .. FIELDS_SPACETIME_PX). */
#define SIMFILE_FIELD(which) (SIMFILE_SURFACE_HEIGHT << (which))
#define SIMFILE_NFIELDS      (FIELDS_SPACETIME_PX + 1)

typedef struct simfile_info {
    const char *path;
    size_t frames; /* complete frames */
    int complete;  /* root attr status == "complete" */
    int has;       /* SIMFILE_* bits */
    size_t n;      /* grains per frame in position (0 when absent) */
    size_t nslab;  /* rows of the slab arrays (0 when absent) */
    /* The layer, its views' places and the drive (engine/geom.h): h5read's
     * (/parameters, else the box, NaN where the file does not say), with lx
     * and ly from the stored fields when neither says. */
    layer_geom geom;
    /* stored field grid (nx = 0 when no grid field is stored) */
    size_t nx, ny;
    double cell[2], origin[2];
    /* stored spacetime_px strip: bins, bin width, x of the first bin's edge */
    size_t st_nx;
    double st_cell, st_origin;
    size_t particles; /* /parameters/layer particles, else n */
} simfile_info;

typedef struct simfile_frame {
    size_t index;
    double time, cycle, phase, gamma, plate_z; /* NaN when not stored */
    size_t n;
    const float *pos, *vel;              /* [n][3], NULL when not read */
    size_t slab_n;                       /* valid rows of the slab arrays */
    const float *slab_pos, *slab_vel;    /* [slab_n][3] */
    const float *field[SIMFILE_NFIELDS]; /* stored fields read, or NULL */
} simfile_frame;

typedef struct simfile simfile;

simfile *simfile_open(const char *path, char *err, size_t errlen);
void simfile_close(simfile *f);
const simfile_info *simfile_get_info(const simfile *f);

/* Read frame t. `what` selects the data (SIMFILE_* bits; the scalars time,
 * cycle, phase, gamma, plate are always read). The arrays stay valid until
 * the next read. Returns 0, or -1 with a message (unreadable chunk, NaN). */
int simfile_read(simfile *f, size_t t, int what, simfile_frame *fr, char *err, size_t errlen);

/* The data a view needs from this file (SIMFILE_* bits), preferring stored
 * fields over particles: 0 and a message like
 * "view side needs particle positions; sim.h5 stores only mean_height
 * (scene [output] store / views)" when the file cannot serve it. */
int simfile_view_needs(const simfile *f, int view, char *err, size_t errlen);

/* Comma-separated list of what the file stores ("positions, velocities, mean_height"). */
void simfile_describe(const simfile *f, char *out, size_t outlen);

#endif
