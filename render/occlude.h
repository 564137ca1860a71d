/* occlude: CPU culling of spheres hidden behind nearer ones (side view).
 *
 * Used by spheres.c only (the side view on a hardware GL renderer, see
 * spheres.h); splat.c does its own, per-pixel version of this test.
 *
 * A layer seen from the side has tens of grains behind each pixel, and the
 * impostor shader writes gl_FragDepth, which turns llvmpipe's early depth
 * test off: every hidden grain costs as much as a visible one. This drops,
 * before any GL work, the spheres that cannot show in any pixel, so the
 * picture is the same as drawing them all.
 *
 * The test is conservative on a grid of square cells (a fraction of the
 * radius) over the camera window. A visible sphere of centre depth y marks
 * the cells that lie wholly inside its disc with an upper bound of its
 * surface depth there, y - sqrt(r^2 - d_far^2) (d_far: the cell's farthest
 * corner from the centre). A sphere is hidden when every cell its disc
 * touches holds a bound strictly nearer than its own nearest point, y - r:
 * then at every pixel of its disc some drawn sphere is in front. Spheres
 * are visited roughly front to back (a counting sort on y), so most hidden
 * ones are rejected before they would mark anything; only visible spheres
 * mark, so every rejection is backed by a sphere that is drawn.
 */
#ifndef RENDER_OCCLUDE_H
#define RENDER_OCCLUDE_H

#include <stddef.h>

typedef struct occlude occlude;

occlude *occlude_create(char *err, size_t errlen);
void occlude_destroy(occlude *o);

/* d: [n][4] spheres (x, y, z, anything), radius r, seen along +y in the
 * window x in [x0, x1], z in [z0, z1]. Moves the spheres that may be
 * visible to the front of d (their order changes) and returns how many;
 * spheres wholly outside the window are dropped too. -1: out of memory. */
long occlude_cull(occlude *o, float *d, size_t n, double r, double x0, double x1, double z0,
                  double z1, char *err, size_t errlen);

#endif
