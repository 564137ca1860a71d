/* spheres: grains drawn with GL as screen-aligned impostors.
 *
 * The side view draws with this on a hardware GL renderer (or with
 * granrender --raster gl). On a software one (llvmpipe) it splats its grains
 * on the CPU instead (splat.h), which draws the same picture in 40-50% of
 * the CPU time llvmpipe took (tests/bench/RESULTS-render.md); tests/render
 * compares the two pixel by pixel.
 *
 * Each sphere is one point sprite of the disc's diameter (a vertex per
 * grain), or, when that is larger than the GL's largest point, one
 * non-instanced quad (6 vertices, the sphere index is gl_VertexID / 6); the
 * data comes from a buffer texture; the fragment shader discards outside
 * the disc and writes the exact ray-sphere depth of an orthographic ray, so
 * nearer grains hide farther ones pixel by pixel. On llvmpipe this beats
 * instanced meshes 10-30x (DESIGN.md section 7), and points beat quads when
 * grains are a few pixels across (no triangle set-up).
 *
 * Grains that no pixel can show (behind nearer ones, or outside the
 * window) are dropped on the CPU first (occlude.h): with gl_FragDepth
 * written, llvmpipe shades every fragment of every grain drawn.
 *
 * The camera looks along +y (the side view): x across, z up.
 */
#ifndef RENDER_SPHERES_H
#define RENDER_SPHERES_H

#include <stddef.h>
#include <stdint.h>

#include "cmap.h"

typedef struct spheres spheres;

/* Orthographic box: x in [x0, x1] across, z in [z0, z1] up, depth y0 (near) .. y1. */
typedef struct spheres_cam {
    double x0, x1, z0, z1, y0, y1;
} spheres_cam;

/* Needs a current GL context (glctx). */
spheres *spheres_create(char *err, size_t errlen);
void spheres_destroy(spheres *s);

/* Clear to `bg`, fill the band z in [bar_z0, bar_z1] with `bar` (the plate;
 * skipped when bar_z1 <= bar_z0), then draw n spheres of radius r centred at
 * pos[i] ([n][3]) coloured by m(val[i]) (val NULL: the map's middle grey).
 * Non-finite positions are skipped. The current framebuffer is used. */
int spheres_draw(spheres *s, const spheres_cam *cam, int w, int h, size_t n, const float *pos,
                 const float *val, double r, const cmap *m, uint32_t bg, uint32_t bar,
                 double bar_z0, double bar_z1, char *err, size_t errlen);

#endif
