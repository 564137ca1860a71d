/* relief: ring-light reflectance with marched shadows (formula in relief.h). */
#include "relief.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEG (3.14159265358979323846 / 180.0)
#define MAX_LIGHTS 64

struct relief {
    relief_opts o;
    size_t nx, ny, w, h; /* input grid, shading grid */
    int ss;
    double dx, dy;       /* shading cell size */
    double lx[MAX_LIGHTS], ly[MAX_LIGHTS], lz, elev;
    float *gx, *gy;      /* [ny][nx] slopes of the smoothed height */
    float *tmp;          /* [ny][nx] smoothing scratch */
    float *gin;          /* [ny][nx] input with empty columns at h = 0, smoothed */
    float *shadow;       /* [K][ny][nx] S_k on the input grid */
};

relief *relief_create(size_t nx, size_t ny, double dx, double dy, int ss, const relief_opts *o,
                      char *err, size_t errlen)
{
    if (o->lights < 1 || o->lights > MAX_LIGHTS || !(o->elevation > 0 && o->elevation < 90)) {
        snprintf(err, errlen, "top view: lights %d (1..%d) or elevation %g (0..90 degrees)",
                 o->lights, MAX_LIGHTS, o->elevation);
        return NULL;
    }
    relief *r = calloc(1, sizeof *r);
    if (!r) {
        snprintf(err, errlen, "top view: out of memory");
        return NULL;
    }
    r->o = *o;
    r->nx = nx;
    r->ny = ny;
    r->ss = ss < 1 ? 1 : ss;
    r->w = nx * (size_t)r->ss;
    r->h = ny * (size_t)r->ss;
    r->dx = dx / r->ss;
    r->dy = dy / r->ss;
    double e = o->elevation * DEG;
    for (int k = 0; k < o->lights; k++) {
        double phi = o->azimuth * DEG + 2.0 * 3.14159265358979323846 * k / o->lights;
        r->lx[k] = cos(e) * cos(phi);
        r->ly[k] = cos(e) * sin(phi);
    }
    r->lz = sin(e);
    r->elev = e;
    r->gx = malloc(nx * ny * sizeof(float));
    r->gy = malloc(nx * ny * sizeof(float));
    r->tmp = malloc(nx * ny * sizeof(float));
    r->gin = malloc(nx * ny * sizeof(float));
    r->shadow = malloc((size_t)o->lights * nx * ny * sizeof(float));
    if (!r->gx || !r->gy || !r->tmp || !r->gin || !r->shadow) {
        relief_destroy(r);
        snprintf(err, errlen, "top view: out of memory for a %zu x %zu shading grid", r->w, r->h);
        return NULL;
    }
    return r;
}

void relief_destroy(relief *r)
{
    if (!r)
        return;
    free(r->gx);
    free(r->gy);
    free(r->tmp);
    free(r->gin);
    free(r->shadow);
    free(r);
}

void relief_size(const relief *r, size_t *w, size_t *h)
{
    *w = r->w;
    *h = r->h;
}

/* Index along one axis: wrapped (periodic) or clamped. */
static long axis(long i, long n, int periodic)
{
    if (periodic)
        return ((i % n) + n) % n;
    return i < 0 ? 0 : i >= n ? n - 1 : i;
}

/* One [1 2 1] x [1 2 1] pass: grain-scale bumps of the max-height field
 * would otherwise speckle the picture; the pattern (lambda ~ 10-30 sigma)
 * is left alone. */
static void smooth_pass(relief *r, float *g)
{
    long nx = (long)r->nx, ny = (long)r->ny;
    int p = r->o.periodic;
    for (long j = 0; j < ny; j++)
        for (long i = 0; i < nx; i++)
            r->tmp[j * nx + i] = 0.25f * (g[j * nx + axis(i - 1, nx, p)] +
                                          g[j * nx + axis(i + 1, nx, p)]) +
                                 0.5f * g[j * nx + i];
    for (long j = 0; j < ny; j++)
        for (long i = 0; i < nx; i++)
            g[j * nx + i] = 0.25f * (r->tmp[axis(j - 1, ny, p) * nx + i] +
                                     r->tmp[axis(j + 1, ny, p) * nx + i]) +
                            0.5f * r->tmp[j * nx + i];
}

/* Input-grid height (smoothed), wrapped or clamped. */
static float g_at(const relief *r, long i, long j)
{
    int p = r->o.periodic;
    return r->gin[axis(j, (long)r->ny, p) * (long)r->nx + axis(i, (long)r->nx, p)];
}

static double g_lerp(const relief *r, double u, double v)
{
    long i = (long)floor(u), j = (long)floor(v);
    double fu = u - i, fv = v - j;
    return (1 - fv) * ((1 - fu) * g_at(r, i, j) + fu * g_at(r, i + 1, j)) +
           fv * ((1 - fu) * g_at(r, i, j + 1) + fu * g_at(r, i + 1, j + 1));
}

/* Slopes h_x, h_y on the input grid (central differences). They are
 * interpolated to the shading points: interpolating h itself and
 * differencing it would give a faceted, cell-by-cell shading. */
static void gradients(relief *r)
{
    double cx = r->dx * r->ss, cy = r->dy * r->ss;
    for (long j = 0; j < (long)r->ny; j++)
        for (long i = 0; i < (long)r->nx; i++) {
            size_t c = (size_t)j * r->nx + (size_t)i;
            r->gx[c] = (float)((g_at(r, i + 1, j) - g_at(r, i - 1, j)) / (2 * cx));
            r->gy[c] = (float)((g_at(r, i, j + 1) - g_at(r, i, j - 1)) / (2 * cy));
        }
}

/* S_k at input cell (i, j): march towards light k and find the terrain's
 * horizon angle a = max_s atan((h(s) - h0) / s). An LED is not a point: the
 * light fades from S = 1 to S = 0 while the horizon crosses e -/+ SOFT/2 (a
 * penumbra, not hard-edged shadows). Only terrain above the ray at
 * e - SOFT/2 matters, so the march stops where that ray passes hmax. Steps
 * are one cell near the point and longer far away (ds = 1 + s/16 cells),
 * where a cell moves the horizon angle little. Shadows are smooth at the
 * cell scale, so they are computed on the input grid and interpolated. */
#define SOFT (6.0 * DEG)
static float lit(const relief *r, long i, long j, int k, double hmax)
{
    double cx = r->dx * r->ss, cy = r->dy * r->ss; /* input cell size */
    double sx = r->lx[k], sy = r->ly[k], norm = sqrt(sx * sx + sy * sy);
    double step = cx < cy ? cx : cy;
    double ux = sx / norm * step / cx, uy = sy / norm * step / cy;
    double tlow = tan(r->elev - 0.5 * SOFT), thor = -INFINITY, h0 = g_at(r, i, j);
    if (!(tlow > 0.0))
        tlow = 1e-3;
    double smax = (hmax - h0) / (tlow * step);
    for (double s = 1; s <= smax; s += 1.0 + floor(s / 16.0)) {
        double u = i + s * ux, v = j + s * uy;
        if (!r->o.periodic && (u < 0 || v < 0 || u > r->nx - 1.0 || v > r->ny - 1.0))
            break;
        double t = (g_lerp(r, u, v) - h0) / (s * step);
        thor = t > thor ? t : thor;
    }
    if (thor == -INFINITY)
        return 1.0f;
    double f = (r->elev - atan(thor)) / SOFT + 0.5;
    return (float)(f < 0.0 ? 0.0 : f > 1.0 ? 1.0 : f);
}

static void shadow_maps(relief *r)
{
    double hmax = -INFINITY;
    size_t n = r->nx * r->ny;
    for (size_t c = 0; c < n; c++)
        hmax = r->gin[c] > hmax ? r->gin[c] : hmax;
    for (int k = 0; k < r->o.lights; k++)
        for (size_t j = 0; j < r->ny; j++)
            for (size_t i = 0; i < r->nx; i++)
                r->shadow[k * n + j * r->nx + i] = lit(r, (long)i, (long)j, k, hmax);
}

/* Bilinear value of input-grid map m at shading point (i, j). */
static double at_point(const relief *r, const float *m, long i, long j)
{
    double u = (i + 0.5) / r->ss - 0.5, v = (j + 0.5) / r->ss - 0.5;
    long a = (long)floor(u), b = (long)floor(v);
    double fu = u - a, fv = v - b;
    int p = r->o.periodic;
    long nx = (long)r->nx, ny = (long)r->ny;
    long a0 = axis(a, nx, p), a1 = axis(a + 1, nx, p), b0 = axis(b, ny, p) * nx,
         b1 = axis(b + 1, ny, p) * nx;
    return (1 - fv) * ((1 - fu) * m[b0 + a0] + fu * m[b0 + a1]) +
           fv * ((1 - fu) * m[b1 + a0] + fu * m[b1 + a1]);
}

/* I = sum_k max(n . l_k, 0) S_k / (K sin e), n = (-h_x, -h_y, 1) / |.|. */
static float shade_point(const relief *r, long i, long j)
{
    double hx = at_point(r, r->gx, i, j), hy = at_point(r, r->gy, i, j);
    double nn = sqrt(hx * hx + hy * hy + 1.0), sum = 0.0;
    size_t n = r->nx * r->ny;
    for (int k = 0; k < r->o.lights; k++) {
        double ndl = (-hx * r->lx[k] - hy * r->ly[k] + r->lz) / nn;
        if (ndl > 0.0)
            sum += ndl * at_point(r, r->shadow + (size_t)k * n, i, j);
    }
    return (float)(sum / (r->o.lights * r->lz));
}

void relief_shade(relief *r, const float *h, const unsigned char *outside, float *out)
{
    size_t n = r->nx * r->ny;
    for (size_t k = 0; k < n; k++)
        r->gin[k] = isfinite(h[k]) && !(outside && outside[k]) ? h[k] : 0.0f;
    for (int p = 0; p < r->o.smooth; p++)
        smooth_pass(r, r->gin);
    gradients(r);
    shadow_maps(r);
    for (size_t j = 0; j < r->h; j++)
        for (size_t i = 0; i < r->w; i++) {
            size_t src = (j / (size_t)r->ss) * r->nx + i / (size_t)r->ss;
            out[j * r->w + i] = outside && outside[src] ? NAN : shade_point(r, (long)i, (long)j);
        }
}
