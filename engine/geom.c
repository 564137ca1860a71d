/* geom: the layer's geometry (see geom.h). */
#include "geom.h"

#include <math.h>

void geom_defaults(layer_geom *g)
{
    *g = (layer_geom){.dimension = 3,
                      .cylinder = 0,
                      .lx = NAN,
                      .ly = NAN,
                      .depth = NAN,
                      .field_cell = 1.0,
                      .slab_y = 0.0,
                      .slab_width = GEOM_ALL,
                      .spacetime_y = 0.0,
                      .spacetime_width = GEOM_ALL,
                      .gamma = NAN,
                      .fstar = NAN,
                      .period = NAN,
                      .gamma_max = NAN};
}

void geom_from_scene(const scene *sc, layer_geom *g)
{
    int cyl = sc->geometry == SCENE_CYLINDER;
    *g = (layer_geom){.dimension = sc->dimension,
                      .cylinder = cyl,
                      .lx = cyl ? sc->diameter : sc->lx,
                      .ly = cyl ? sc->diameter : sc->ly,
                      .depth = sc->depth,
                      .field_cell = sc->field_cell,
                      .slab_y = sc->slab_y,
                      .slab_width = sc->slab_width,
                      .spacetime_y = sc->spacetime_y,
                      .spacetime_width = sc->spacetime_width,
                      .gamma = sc->gamma,
                      .fstar = sc->fstar,
                      .period = sc->geometry == SCENE_HARDSPHERE ? 1.0 : scene_period(sc),
                      .gamma_max = scene_gamma_max(sc)};
}

double geom_hardsphere_edge(double n, double packing) { return cbrt(n * M_PI / 6.0 / packing); }
