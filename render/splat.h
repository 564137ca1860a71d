/* splat: the side view's grains drawn on the CPU, straight into the frame.
 *
 * Each grain is a sphere seen along +y by an orthographic camera: a disc
 * of its colour with a thin grey rim, and at every pixel the nearest
 * sphere surface wins (exact ray-sphere depth, y_c - sqrt(r^2 - d^2), in a
 * float depth buffer). This is the picture the GL impostors of spheres.c
 * drew (same pixel centres, disc test, rim and colour look-up), without
 * llvmpipe: there, the shader's gl_FragDepth turned the early depth test
 * off, so every fragment of every drawn grain was shaded, and the point
 * set-up, the binning and the read-back cost more than the pixels.
 *
 * Grains are visited front to back (a counting sort on y, bins of r/2); a
 * grain is skipped without touching its pixels when every tile of 8 x 8
 * pixels its disc overlaps already holds only surfaces nearer than its
 * nearest point, y_c - r (each tile keeps its farthest depth, taken again
 * lazily after writes): deep layers hide most of their grains, and those
 * cost a few compares each. This replaces occlude.c's culling grid, which
 * only decided what GL would draw.
 *
 * tests/render (test_splat_matches_gl) draws a heap of overlapping grains
 * both ways and compares the pixels: rim pixels may differ by one level
 * (GL's float rounding of the rim mix), nothing else.
 *
 * The camera looks along +y (the side view): x across, z up.
 */
#ifndef RENDER_SPLAT_H
#define RENDER_SPLAT_H

#include <stddef.h>
#include <stdint.h>

#include "cmap.h"

typedef struct splat splat;

/* Orthographic box: x in [x0, x1] across, z in [z0, z1] up (y: depth). */
typedef struct splat_cam {
    double x0, x1, z0, z1;
} splat_cam;

splat *splat_create(char *err, size_t errlen);
void splat_destroy(splat *s);

/* Into the w x h pixels at px (row stride `stride` pixels, top row first):
 * clear to `bg`, fill the band z in [bar_z0, bar_z1] with `bar` (the plate;
 * skipped when bar_z1 <= bar_z0), then draw n spheres of radius r centred
 * at pos[i] ([n][3]) coloured by m(val[i]) (val NULL: the map's middle
 * grey). Non-finite positions are skipped. Returns 0, or -1 with a message
 * when out of memory. */
int splat_draw(splat *s, const splat_cam *cam, uint32_t *px, ptrdiff_t stride, int w, int h,
               size_t n, const float *pos, const float *val, double r, const cmap *m, uint32_t bg,
               uint32_t bar, double bar_z0, double bar_z1, char *err, size_t errlen);

#endif
