/* cmap: colour maps from a value range to RGB.
 *
 * The paper's pictures are grey: black low, white high (Figs. 3, 4, 9-11).
 * "grey" is the default; "coolwarm" (diverging blue-white-red) and "heat"
 * (black-red-yellow-white) are there for talks. A map is a 256-entry table,
 * built on demand into storage the caller owns (no global mutable state).
 */
#ifndef RENDER_CMAP_H
#define RENDER_CMAP_H

#include <stddef.h>
#include <stdint.h>

#define CMAP_N 256
/* Colour of NaN cells (outside the cylinder, empty columns): a dark blue
 * that no grey map produces, so "no data" never reads as "low". */
#define CMAP_NODATA 0x182038u

typedef struct cmap {
    uint32_t lut[CMAP_N]; /* 0x00RRGGBB */
    double lo, hi;        /* value range mapped onto the table */
} cmap;

/* Fill m for `name` ("grey", "coolwarm", "heat") and range [lo, hi].
 * Returns 0, or -1 with a message for an unknown name or an empty range. */
int cmap_init(cmap *m, const char *name, double lo, double hi, char *err, size_t errlen);

/* Position of v in the range, clamped to [0, 1]; NaN stays NaN. Inline:
 * the grid views call these once per pixel, a million times a frame. */
static inline double cmap_unit(const cmap *m, double v)
{
    if (v != v) /* NaN */
        return v;
    double t = (v - m->lo) / (m->hi - m->lo);
    return t < 0.0 ? 0.0 : t > 1.0 ? 1.0 : t;
}

/* Colour of v: clamped into the range, CMAP_NODATA for NaN. */
static inline uint32_t cmap_rgb(const cmap *m, double v)
{
    double t = cmap_unit(m, v);
    if (t != t)
        return CMAP_NODATA;
    /* t >= 0: adding a half and truncating rounds as lround, without the call */
    return m->lut[(int)(t * (CMAP_N - 1) + 0.5)];
}

#endif
