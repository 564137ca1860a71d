/* fields: the binned view fields of one frame (docs/FORMAT.md, "View fields").
 *
 * Pure computation from a frame's particle arrays; no HDF5, no GL. The store
 * (h5store) calls it to write /observables/<field> and the slab group; the
 * renderer calls it to build the same fields from full particle data, so a
 * picture looks the same whichever way the file was written.
 *
 * Grid (FORMAT.md): nx = round(Lx / cell), ny = round(Ly / cell); the cell
 * [j][i] has centre x = ox + (i + 0.5) Lx/nx, y = oy + (j + 0.5) Ly/ny, with
 * origin (ox, oy) = (0, 0) for a periodic box and (-D/2, -D/2) for a cylinder
 * of diameter D (cells whose centre lies outside the disc hold NaN).
 * Dimension 2 (centres in the x-z plane): ny = 1, the single row has centre
 * y = 0 and height `cell`.
 *
 * The geometry is the layer's (engine/geom.h): the box or cylinder, the
 * cell field_cell, the side view's slab (slab_y, slab_width) and the
 * space-time plot's strip (spacetime_y, spacetime_width); its drive numbers
 * are not used here.
 *
 * Usage:
 *     layer_geom g;
 *     geom_from_scene(sc, &g);                        // or h5read's info->geom
 *     fields *f = fields_create(&g, 0, FIELDS_VIEW_TOP | FIELDS_VIEW_SIDE, err, sizeof err);
 *     fields_compute(f, n, pos, vel, plate_z);        // every frame
 *     const float *h = fields_get(f, FIELDS_SURFACE_HEIGHT, dims); // dims = {ny, nx, 0}
 *     fields_destroy(f);
 */
#ifndef GS_FIELDS_H
#define GS_FIELDS_H

#include <stddef.h>

#include "geom.h"

/* The views. A view is one row of FIELDS_VIEWS (fields.c): its bit, its name
 * in [output] views and granrender --view, the fields the store writes for
 * it and what it needs from full particles instead. The renderer's half of
 * the row (how it draws, its colour range) is render/view.c's table. Adding
 * a view: a bit here, a row in fields.c (and its binning), a row in
 * render/view.c (docs/RENDER.md, "Adding a view"). The bits are also the
 * values of the scene's `views` (scene.h). */
enum {
    FIELDS_VIEW_TOP = 1 << 0,       /* surface_height */
    FIELDS_VIEW_HEIGHT = 1 << 1,    /* mean_height */
    FIELDS_VIEW_SIDE = 1 << 2,      /* slab position, velocity, count */
    FIELDS_VIEW_MOMENTUM = 1 << 3,  /* momentum_h, momentum_z */
    FIELDS_VIEW_SPACETIME = 1 << 4, /* spacetime_px */
    FIELDS_NVIEW = 5,
    FIELDS_VIEW_ALL = (1 << FIELDS_NVIEW) - 1,
};
/* The rows' names in bit order, for the scene key's choices (a string
 * constant there); tests/store test_fields checks it against the rows. */
#define FIELDS_VIEW_NAMES "top|height|side|momentum|spacetime"

/* What a view needs from full particles when its fields are not stored. */
enum { FIELDS_FROM_POSITIONS = 1, FIELDS_FROM_VELOCITIES = 2 };

typedef struct fields_view {
    int bit;           /* FIELDS_VIEW_* */
    const char *name;  /* "top", ... */
    unsigned fields;   /* the fields it stores: bits 1u << FIELDS_* (fields_get) */
    unsigned optional; /* of those, the ones it can do without */
    int from;          /* FIELDS_FROM_* bits needed from particles instead */
    int uses;          /* FIELDS_FROM_* bits it uses from particles when there */
    const char *needs; /* the above in words, for a message */
} fields_view;

/* The row of one view bit, or NULL when `bit` is not exactly one view. */
const fields_view *fields_view_of(int bit);
/* The row named `name`, or NULL. */
const fields_view *fields_view_named(const char *name);
/* Row k, 0 <= k < FIELDS_NVIEW, in bit order. */
const fields_view *fields_view_at(int k);
/* The view's name, "?" when `bit` is not one view. */
const char *fields_view_name(int bit);

/* Field identifiers for fields_get(). */
enum fields_which {
    FIELDS_SURFACE_HEIGHT = 0, /* [ny][nx] max(z + 1/2) - z_p, NaN where empty */
    FIELDS_MEAN_HEIGHT,        /* [ny][nx] mean z - z_p, NaN where empty */
    FIELDS_MOMENTUM_H,         /* [ny][nx] mean sqrt(vx^2 + vy^2), NaN where empty */
    FIELDS_MOMENTUM_Z,         /* [ny][nx] mean vz, NaN where empty */
    FIELDS_SPACETIME_PX,       /* [nx] mean vx of grains with x in the bin and
                                * |y - spacetime_y| < spacetime_width/2, NaN where empty */
    FIELDS_SLAB_POSITION,      /* [nslab][3] grains with |y - slab_y| < w/2, NaN padded */
    FIELDS_SLAB_VELOCITY,      /* [nslab][3] their velocities, NaN padded */
    FIELDS_COUNT
};

typedef struct fields fields;

/* `views` is an OR of FIELDS_VIEW_* bits; only those fields are computed.
 * slab_max: rows of the slab arrays; 0 = 1.5 x the first frame's count
 * (known after the first fields_compute: a store declaring its slab datasets
 * calls that first, or gives slab_max). Returns NULL with a message in err on
 * bad geometry (dimension 2 or 3; lx, and ly in 3D, >= field_cell > 0) or no
 * memory. */
fields *fields_create(const layer_geom *g, size_t slab_max, int views, char *err, size_t errlen);
void fields_destroy(fields *f);

/* Bin one frame. pos, vel: [n][3] (vel may be NULL when no requested view
 * uses velocities). plate_z: plate position z_p at the frame. Grains with a
 * non-finite coordinate are skipped. Returns 0, or -1 (see fields_error()). */
int fields_compute(fields *f, size_t n, const float *pos, const float *vel, double plate_z);

/* The last computed field, or NULL when `which` was not requested.
 * dims (may be NULL) receives the shape, unused trailing entries 0:
 * grids {ny, nx, 0}, spacetime {nx, 0, 0}, slab {nslab, 3, 0}. */
const float *fields_get(const fields *f, int which, size_t dims[3]);

/* Grid shape, cell size (x, y) and lower-left origin (x, y), as stored in the
 * `cell` and `origin` attributes of every field group. */
void fields_grid(const fields *f, size_t *nx, size_t *ny, double cell[2], double origin[2]);

/* Side view: grains written to the slab arrays at the last frame (<= nslab),
 * and how many more fell in the slab but did not fit (the arrays keep the
 * lowest particle indices). */
size_t fields_slab_count(const fields *f);
size_t fields_slab_dropped(const fields *f);

/* Message of the last failure ("" if none). */
const char *fields_error(const fields *f);

/* Field name as in /observables/<name> ("surface_height", ...), or the slab
 * dataset path relative to /particles/grains ("slab/position"). */
const char *fields_name(int which);
/* The H5MD element of its series in sim.h5 ("/observables/surface_height",
 * "/particles/grains/slab/position") and its value dataset (".../value"). */
const char *fields_group(int which);
const char *fields_value_path(int which);
/* Its H5MD unit string: "sigma" (heights, slab positions) or "sigma tau-1"
 * (velocities, momenta per grain mass), tau = sqrt(sigma/g). */
const char *fields_unit(int which);

#endif
