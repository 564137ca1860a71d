/* cmap: colour tables (see cmap.h). */
#include "cmap.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "image.h"

typedef struct stop {
    double t;
    double r, g, b;
} stop;

static const stop grey_stops[] = {{0, 0, 0, 0}, {1, 1, 1, 1}};
/* Moreland's cool-warm endpoints with a white middle. */
static const stop coolwarm_stops[] = {
    {0, 0.230, 0.299, 0.754}, {0.5, 0.865, 0.865, 0.865}, {1, 0.706, 0.016, 0.150}};
static const stop heat_stops[] = {
    {0, 0, 0, 0}, {0.4, 0.8, 0.1, 0}, {0.75, 1, 0.8, 0}, {1, 1, 1, 1}};

static void fill(uint32_t *lut, const stop *s, size_t ns)
{
    for (int k = 0; k < CMAP_N; k++) {
        double t = k / (double)(CMAP_N - 1);
        size_t i = 0;
        while (i + 2 < ns && t > s[i + 1].t)
            i++;
        double u = (t - s[i].t) / (s[i + 1].t - s[i].t);
        double r = s[i].r + u * (s[i + 1].r - s[i].r);
        double g = s[i].g + u * (s[i + 1].g - s[i].g);
        double b = s[i].b + u * (s[i + 1].b - s[i].b);
        lut[k] = IMAGE_RGB(lround(255 * r), lround(255 * g), lround(255 * b));
    }
}

int cmap_init(cmap *m, const char *name, double lo, double hi, char *err, size_t errlen)
{
    if (!name || !strcmp(name, "grey") || !strcmp(name, "gray"))
        fill(m->lut, grey_stops, 2);
    else if (!strcmp(name, "coolwarm"))
        fill(m->lut, coolwarm_stops, 3);
    else if (!strcmp(name, "heat"))
        fill(m->lut, heat_stops, 4);
    else {
        snprintf(err, errlen, "colour map '%s' unknown (grey, coolwarm, heat)", name);
        return -1;
    }
    if (!isfinite(lo) || !isfinite(hi) || !(hi > lo)) {
        snprintf(err, errlen, "colour range %g:%g is empty or not finite", lo, hi);
        return -1;
    }
    m->lo = lo;
    m->hi = hi;
    return 0;
}
