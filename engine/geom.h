/* geom: the layer's geometry and its views, one type for every module.
 *
 * A layer_geom says what a run is: the layer (dimension, box or cylinder,
 * depth), where its views look (the field grid's cell, the side view's slab,
 * the space-time plot's strip) and the drive numbers a reader of the run
 * needs (Gamma, f*, the period and the protocol's largest Gamma). It is
 * filled in two places only: geom_from_scene() from a scene (gransim, the
 * in-situ movie, tests), and engine/h5read from a file's /parameters, which
 * holds the same keys; so a store read back gives the layer_geom of the scene
 * that wrote it (tests/store test_geom_roundtrip), gamma_max excepted (the
 * file does not hold it). The view fields (engine/fields), the renderer
 * (render/simfile, view, insitu) and granstat (analysis/stat_file) take it
 * from there.
 *
 * Units (engine/scene.h): lengths in grain diameters sigma, times in
 * tau = sqrt(sigma/g); Gamma = A omega^2 / g and f* = f sqrt(H/g) have none.
 *
 * Not here: the file's box (h5store's h5s_geom, /particles/grains/box), whose
 * z edge is the height of the engine's cell grid and which a hardsphere scene
 * (no layer, no plate: no layer_geom to speak of) makes a cube of edge
 * geom_hardsphere_edge(); and the grain count, which is the run's, not the
 * layer's (readers take it from the stored arrays).
 *
 *     layer_geom g;
 *     geom_from_scene(sc, &g);
 *     fields *f = fields_create(&g, 0, sc->views, err, sizeof err);
 */
#ifndef GS_GEOM_H
#define GS_GEOM_H

#include <stddef.h>

#include "scene.h"

typedef struct layer_geom {
    int dimension;          /* 2 (centres in the x-z plane) or 3 */
    int cylinder;           /* 1: a cylinder of diameter D = lx = ly centred on x = y = 0 */
    double lx, ly;          /* box edges (sigma); cylinder: D, D; ly unused in 2D */
    double depth;           /* N = H / sigma, the layer's depth at rest */
    double field_cell;      /* [output] field_cell: the view fields' cell (sigma), > 0 */
    double slab_y;          /* [output] side view: the slab's centre in y (sigma) */
    double slab_width;      /* its thickness (sigma); <= 0 takes every grain */
    double spacetime_y;     /* [output] space-time plot: the strip's centre in y (sigma) */
    double spacetime_width; /* its width (sigma); <= 0 takes every grain */
    double gamma;           /* [drive] gamma: the scene's constant Gamma */
    double fstar;           /* [drive] fstar: f* = f sqrt(H/g) */
    double period;          /* T = 1/f = sqrt(N) / f* (tau); 1 for a hardsphere scene */
    double gamma_max;       /* the protocol's largest Gamma (sets the movie's drive scales) */
} layer_geom;

/* What a reader takes when a file does not say (engine/h5read): dimension 3,
 * no cylinder, lx = ly = NaN (h5read then takes the box's edges), field_cell
 * 1, the slab and the strip centred on y = 0 and GEOM_ALL wide (every grain),
 * and NaN for depth, gamma, fstar, period and gamma_max. */
#define GEOM_ALL 1e9
void geom_defaults(layer_geom *g);

/* The one translation of a scene: the geometry keys as they are (a
 * cylinder's diameter as lx and ly), the period scene_period() (1 for a
 * hardsphere scene, as its store says) and gamma_max scene_gamma_max(). */
void geom_from_scene(const scene *sc, layer_geom *g);

/* The periodic cube of a hardsphere scene: edge (n pi / 6 / packing)^(1/3)
 * for n grains at volume fraction `packing` (sigma). */
double geom_hardsphere_edge(double n, double packing);

#endif
