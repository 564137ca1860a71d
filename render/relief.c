/* relief: ring-light reflectance with marched shadows (formula in relief.h). */
#include "relief.h"

#include "grow.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEG        (M_PI / 180.0)
#define MAX_LIGHTS 64
#define SOFT_DEG   6.0 /* penumbra of an LED, degrees (see lit) */
#define PAD_MAX    256 /* longest march (cells) the padded copy serves */

/* One step of the march towards a light: the sample at cell (i, j) + s
 * (ux, uy) is the bilinear mean of the four cells from (i + di, j + dj) with
 * weights fu, fv (and gu = 1 - fu, gv = 1 - fv); for a start on the grid's
 * cells these are the same at every start, so they are worked out once. */
typedef struct march_at {
    long di, dj, off; /* off = dj * (row of the padded copy) + di, set per frame */
    double fu, gu, fv, gv;
} march_at;

struct relief {
    relief_opts o;
    size_t nx, ny, w, h; /* input grid, shading grid */
    int ss;
    double dx, dy; /* shading cell size */
    double lx[MAX_LIGHTS], ly[MAX_LIGHTS], lz, elev;
    double tlow, thigh; /* horizon slopes where a light starts and ends fading */
    double tlit;        /* below this horizon slope S = 1 for sure (no atan needed) */
    double mx[MAX_LIGHTS], my[MAX_LIGHTS], mstep; /* march step towards light k, cells */
    march_at *mat; /* [K][nt] where each step of the march towards k samples (see lit) */
    double *ms, *minv, *mnext; /* [nt] the step s, 1 / (s step), the next step's s step */
    int nt;                    /* steps of the longest march the padded copy serves */
    unsigned char *nin;        /* [ny][nx][K] clamped grid: steps that stay on it, <= nt = 54
                          * (NULL: periodic) */
    float *gx, *gy;            /* [ny][nx] slopes of the smoothed height */
    float *tmp;                /* [ny][nx] smoothing scratch */
    float *gin;                /* [ny][nx] input with empty columns at h = 0, smoothed */
    float *shadow;  /* [ny][nx][K] S_k on the input grid, the K lights of a cell together */
    double *mom;    /* [ny][nx][3] sum_k S_k, sum_k lx_k S_k, sum_k ly_k S_k (see shade_row) */
    double gentle2; /* |grad h|^2 below which every n . l_k > 0 */
    double *pad;    /* [ny + 2 W][nx + 2 W] gin with a border of W wrapped or clamped cells
                          * (double: the march reads it, no conversion per read) */
    size_t pad_cap;
    long pw;      /* W, enough for this frame's longest march (0: no padded copy) */
    long *col;    /* [w][2] input columns either side of each shading column */
    double *fcol; /* [w] weight of the second one */
};

/* The march's steps s = 1, 2, .., 16, 18, .. (ds = 1 + s/16 cells, see
 * lit) up to the padded copy's longest march, and where each samples
 * towards each light: s (ux, uy) splits into a whole cell and a fraction
 * that are the same from every cell, so the march's loop reads them
 * instead of flooring two coordinates per step. On a clamped grid the
 * march ends where it leaves the grid: how many steps stay on it is fixed
 * by the start and the light, so it is counted here, once. */
static int march_tables(relief *r)
{
    int K = r->o.lights, nt = 0;
    for (long si = 1; si <= PAD_MAX + 1; si += 1 + si / 16)
        nt++;
    r->nt = nt;
    r->mat = malloc((size_t)K * (size_t)nt * sizeof *r->mat);
    r->ms = malloc(3 * (size_t)nt * sizeof(double));
    if (!r->mat || !r->ms)
        return -1;
    r->minv = r->ms + nt;
    r->mnext = r->ms + 2 * nt;
    long si = 1;
    for (int n = 0; n < nt; n++, si += 1 + si / 16) {
        r->ms[n] = (double)si;
        r->minv[n] = 1.0 / ((double)si * r->mstep);
        r->mnext[n] = (double)(si + 1 + si / 16) * r->mstep;
        for (int k = 0; k < K; k++) {
            march_at *a = &r->mat[k * nt + n];
            double u = r->ms[n] * r->mx[k], v = r->ms[n] * r->my[k];
            a->di = (long)floor(u);
            a->dj = (long)floor(v);
            a->fu = u - (double)a->di;
            a->fv = v - (double)a->dj;
            a->gu = 1 - a->fu;
            a->gv = 1 - a->fv;
            a->off = 0;
        }
    }
    if (r->o.periodic)
        return 0;
    size_t nx = r->nx, ny = r->ny;
    r->nin = malloc(nx * ny * (size_t)K);
    if (!r->nin)
        return -1;
    for (size_t j = 0; j < ny; j++)
        for (size_t i = 0; i < nx; i++)
            for (int k = 0; k < K; k++) {
                /* the first step off the grid (u, v run straight: once off, off for good) */
                int lo = 0, hi = nt;
                while (lo < hi) {
                    int m = (lo + hi) / 2;
                    double u = i + r->ms[m] * r->mx[k], v = j + r->ms[m] * r->my[k];
                    if (u < 0 || v < 0 || u > nx - 1.0 || v > ny - 1.0)
                        hi = m;
                    else
                        lo = m + 1;
                }
                r->nin[(j * nx + i) * (size_t)K + (size_t)k] = (unsigned char)lo;
            }
    return 0;
}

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
        double phi = o->azimuth * DEG + 2.0 * M_PI * k / o->lights;
        r->lx[k] = cos(e) * cos(phi);
        r->ly[k] = cos(e) * sin(phi);
    }
    r->lz = sin(e);
    r->elev = e;
    /* once per view, not per march (tan was a third of the march's time):
     * the ray at e - SOFT/2 is the lowest that can still shade; a horizon
     * above e + SOFT/2 hides the light wholly (S = 0) */
    r->tlow = tan(e - 0.5 * SOFT_DEG * DEG);
    r->tlow = r->tlow > 0.0 ? r->tlow : 1e-3;
    r->thigh = tan(e + 0.5 * SOFT_DEG * DEG) * (1.0 + 1e-9);
    r->tlit = e > 0.5 * SOFT_DEG * DEG ? tan(e - 0.5 * SOFT_DEG * DEG) * (1.0 - 1e-9) : -INFINITY;
    /* the march's step: one input cell along the smaller side, towards k */
    double cx = r->dx * r->ss, cy = r->dy * r->ss; /* input cell, as the grid has it */
    r->mstep = cx < cy ? cx : cy;
    for (int k = 0; k < o->lights; k++) {
        double norm = sqrt(r->lx[k] * r->lx[k] + r->ly[k] * r->ly[k]);
        r->mx[k] = r->lx[k] / norm * r->mstep / cx;
        r->my[k] = r->ly[k] / norm * r->mstep / cy;
    }
    if (march_tables(r)) {
        snprintf(err, errlen, "top view: out of memory for a %zu x %zu shading grid", r->w, r->h);
        relief_destroy(r);
        return NULL;
    }
    r->gx = malloc(nx * ny * sizeof(float));
    r->gy = malloc(nx * ny * sizeof(float));
    r->tmp = malloc(nx * ny * sizeof(float));
    r->gin = malloc(nx * ny * sizeof(float));
    r->shadow = malloc((size_t)o->lights * nx * ny * sizeof(float));
    r->mom = malloc(3 * nx * ny * sizeof(double));
    /* n . l_k = (sin e - h_x lx_k - h_y ly_k) / |.| > 0 for every k when
     * |grad h| cos e < sin e; a margin keeps rounding out of the test */
    r->gentle2 = 0.998 * (tan(e) * tan(e));
    r->col = malloc(r->w * 2 * sizeof(long));
    r->fcol = malloc(r->w * sizeof(double));
    if (!r->gx || !r->gy || !r->tmp || !r->gin || !r->shadow || !r->mom || !r->col || !r->fcol) {
        snprintf(err, errlen, "top view: out of memory for a %zu x %zu shading grid", r->w, r->h);
        relief_destroy(r); /* after the message, which reads r */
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
    free(r->mom);
    free(r->col);
    free(r->fcol);
    free(r->pad);
    free(r->mat);
    free(r->ms);
    free(r->nin);
    free(r);
}

void relief_size(const relief *r, size_t *w, size_t *h)
{
    *w = r->w;
    *h = r->h;
}

/* Index along one axis: wrapped (periodic) or clamped. The march and the
 * shading call this millions of times a frame, mostly one cell off the
 * grid at most: a compare before the two divisions. */
static long axis(long i, long n, int periodic)
{
    if (i >= 0 && i < n)
        return i;
    if (periodic)
        return i >= n && i < 2 * n ? i - n : i < 0 && i >= -n ? i + n : ((i % n) + n) % n;
    return i < 0 ? 0 : n - 1;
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
            r->tmp[j * nx + i] =
                0.25f * (g[j * nx + axis(i - 1, nx, p)] + g[j * nx + axis(i + 1, nx, p)]) +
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

/* floor() for the march's coordinates: the library call (no SSE4.1 in the
 * baseline x86-64 target) was a visible share of the top view's time. */
static long ifloor(double u)
{
    long i = (long)u;
    return u < (double)i ? i - 1 : i;
}

static double g_lerp(const relief *r, double u, double v)
{
    long i = ifloor(u), j = ifloor(v);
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

/* g_lerp on the padded copy: the same arithmetic on the same values
 * without the wrapping of each of the four reads (the march's cost). The
 * caller keeps |u - i|, |v - j| within the border W - 2. */
static double p_lerp(const relief *r, double u, double v)
{
    long i = ifloor(u), j = ifloor(v), pn = (long)r->nx + 2 * r->pw;
    double fu = u - i, fv = v - j;
    const double *a = r->pad + (j + r->pw) * pn + (i + r->pw), *b = a + pn;
    return (1 - fv) * ((1 - fu) * a[0] + fu * a[1]) + fv * ((1 - fu) * b[0] + fu * b[1]);
}

/* S_k at input cell (i, j): march towards light k and find the terrain's
 * horizon angle a = max_s atan((h(s) - h0) / s). An LED is not a point: the
 * light fades from S = 1 to S = 0 while the horizon crosses e -/+ SOFT/2 (a
 * penumbra, not hard-edged shadows). Only terrain above the ray at
 * e - SOFT/2 matters, so the march stops where that ray passes hmax. Steps
 * are one cell near the point and longer far away (ds = 1 + s/16 cells),
 * where a cell moves the horizon angle little. Shadows are smooth at the
 * cell scale, so they are computed on the input grid and interpolated. */
#define SOFT (SOFT_DEG * DEG)

/* The padded copy of gin for this frame's marches, border W = the longest
 * march + 2 cells (capped: longer marches use the wrapping reads). */
static void make_pad(relief *r, double hmax)
{
    double hmin = INFINITY, step = fmin(r->dx, r->dy) * r->ss;
    size_t n = r->nx * r->ny;
    for (size_t c = 0; c < n; c++)
        hmin = r->gin[c] < hmin ? r->gin[c] : hmin;
    double smax = (hmax - hmin) / (r->tlow * step);
    long W = (long)ceil(smax > PAD_MAX ? PAD_MAX : smax) + 3;
    long pn = (long)r->nx + 2 * W, pm = (long)r->ny + 2 * W;
    r->pw = 0;
    if (grow((void **)&r->pad, &r->pad_cap, (size_t)(pn * pm), sizeof(double)))
        return; /* the march still works, with the wrapping reads */
    for (long j = 0; j < pm; j++)
        for (long i = 0; i < pn; i++)
            r->pad[j * pn + i] = g_at(r, i - W, j - W);
    r->pw = W;
    for (int q = 0; q < r->o.lights * r->nt; q++)
        r->mat[q].off = r->mat[q].dj * pn + r->mat[q].di;
}

/* S from the horizon slope: 1 below e - SOFT/2, 0 above e + SOFT/2. */
static float shade_of(const relief *r, double thor)
{
    if (thor == -INFINITY || thor < r->tlit)
        return 1.0f;
    double f = (r->elev - atan(thor)) / SOFT + 0.5;
    return (float)(f < 0.0 ? 0.0 : f > 1.0 ? 1.0 : f);
}

/* The march, as written first: reads wrapped or clamped (g_lerp) past the
 * padded copy, and the edge of a clamped grid ends it. Only marches longer
 * than the padded copy serves (or all, if it could not be allocated) come
 * here; lit is the same march, faster. */
static float lit_general(const relief *r, long i, long j, int k, double hmax)
{
    double step = r->mstep, ux = r->mx[k], uy = r->my[k];
    double tlow = r->tlow, thigh = r->thigh, thor = -INFINITY, h0 = g_at(r, i, j);
    double smax = (hmax - h0) / (tlow * step), sfast = r->pw - 2.0;
    /* integer steps: the same positions as a double s += 1 + floor(s / 16),
     * without two conversions in the loop's dependency chain */
    for (long si = 1; (double)si <= smax; si += 1 + si / 16) {
        double s = (double)si, u = i + s * ux, v = j + s * uy;
        if (!r->o.periodic && (u < 0 || v < 0 || u > r->nx - 1.0 || v > r->ny - 1.0))
            break;
        /* t > thor without the division (s step > 0): only a new horizon
         * pays for one */
        double rise = (s <= sfast ? p_lerp(r, u, v) : g_lerp(r, u, v)) - h0, run = s * step;
        if (rise > thor * run) {
            thor = rise / run;
            if (thor >= thigh)
                return 0.0f;
            /* nothing beyond hmax's distance on the new horizon ray can
             * raise it: the march ends there (same result, fewer steps) */
            if (thor > tlow) { /* not fmin: a library call in the loop */
                double sm = (hmax - h0) / (thor * step);
                smax = sm < smax ? sm : smax;
            }
        }
    }
    return shade_of(r, thor);
}

/* The march inside the padded copy (the top view's usual case, ~1e6 steps
 * a frame at 1e5 grains), periodic or clamped: the same steps and ends as
 * lit_general. Where each step samples comes from march_tables (the same
 * cells and weights as p_lerp's, to rounding of the fractions: ~1e-16),
 * and on a clamped grid the march ends after the nin steps that stay on
 * it, as lit_general's does where it leaves the grid. The horizon is the
 * running maximum of the samples' slopes t = rise / run, each a product
 * with the tabled 1 / run (an ulp from the quotient at most): the loop
 * carries only that max from step to step. Keeping the horizon as a rise
 * and a run compared crosswise (no division, as before) chained a multiply,
 * a compare and two selects, ~10 cycles a step. h0 and smax = (hmax - h0) /
 * (tlow step) are the cell's, the same for its K marches. Measured
 * (1e5 grains, 112^2 cells, 12 lights): the march 8.9 -> 3.7 ms a frame,
 * pictures byte-identical. */
static float lit(const relief *r, long i, long j, int k, double hmax, double h0, double smax)
{
    if (!(smax <= r->pw - 2.0))
        return lit_general(r, i, j, k, hmax);
    const march_at *at = r->mat + (size_t)k * (size_t)r->nt;
    const double *ms = r->ms, *minv = r->minv, *mnext = r->mnext;
    long pn = (long)r->nx + 2 * r->pw;
    int nend =
        r->nin ? r->nin[((size_t)j * r->nx + (size_t)i) * (size_t)r->o.lights + (size_t)k] : r->nt;
    const double *p0 = r->pad + (j + r->pw) * pn + (i + r->pw);
    double tlow = r->tlow, thigh = r->thigh, hd = hmax - h0, thor = -INFINITY;
    for (int n = 0; n < nend && ms[n] <= smax; n++) {
        const double *a = p0 + at[n].off, *b = a + pn;
        double fu = at[n].fu, gu = at[n].gu;
        double rise =
            (at[n].gv * (gu * a[0] + fu * a[1]) + at[n].fv * (gu * b[0] + fu * b[1])) - h0;
        double t = rise * minv[n]; /* the slope of this sample */
        thor = t > thor ? t : thor;
        if (thor >= thigh) /* S = 0 */
            return 0.0f;
        /* past where the horizon ray clears hmax: nothing can raise it */
        if (thor > tlow && mnext[n] * thor > hd)
            break;
    }
    return shade_of(r, thor);
}

/* S_k of every input cell and light, and the three sums shade_row
 * interpolates where every light faces the slope. Cell by cell, its K
 * lights together: the march's start, its length bound and the sums are
 * the cell's. */
static void shadow_maps(relief *r)
{
    double hmax = -INFINITY;
    size_t n = r->nx * r->ny, K = (size_t)r->o.lights;
    for (size_t c = 0; c < n; c++)
        hmax = r->gin[c] > hmax ? r->gin[c] : hmax;
    make_pad(r, hmax);
    double step = r->mstep;
    for (size_t j = 0; j < r->ny; j++)
        for (size_t i = 0; i < r->nx; i++) {
            size_t c = j * r->nx + i;
            double h0 = r->gin[c], smax = (hmax - h0) / (r->tlow * step);
            float *sk = r->shadow + c * K;
            double a = 0.0, bx = 0.0, by = 0.0;
            for (size_t k = 0; k < K; k++) {
                sk[k] = lit(r, (long)i, (long)j, (int)k, hmax, h0, smax);
                a += sk[k];
                bx += r->lx[k] * sk[k];
                by += r->ly[k] * sk[k];
            }
            r->mom[3 * c] = a;
            r->mom[3 * c + 1] = bx;
            r->mom[3 * c + 2] = by;
        }
}

/* Input cells either side of shading index i along an axis of n input
 * cells, and the weight of the second (bilinear, as the grid is drawn). */
static void interp_axis(const relief *r, long i, long n, long *c0, long *c1, double *f)
{
    double u = (i + 0.5) / r->ss - 0.5;
    long a = (long)floor(u);
    *f = u - a;
    *c0 = axis(a, n, r->o.periodic);
    *c1 = axis(a + 1, n, r->o.periodic);
}

/* I = sum_k max(n . l_k, 0) S_k / (K sin e), n = (-h_x, -h_y, 1) / |.|, for
 * one row of shading points. The slopes and the K shadow maps are all
 * interpolated with one set of bilinear weights per point, computed once
 * (per column in advance), and a cell's K shadows sit together. */
static void shade_row(const relief *r, long j, const unsigned char *outside, float *out)
{
    long nx = (long)r->nx, b0, b1, K = r->o.lights;
    double fv;
    interp_axis(r, j, (long)r->ny, &b0, &b1, &fv);
    b0 *= nx;
    b1 *= nx;
    const float *gx = r->gx, *gy = r->gy;
    for (size_t i = 0; i < r->w; i++) {
        size_t src = (size_t)(j / r->ss) * r->nx + i / (size_t)r->ss;
        if (outside && outside[src]) {
            out[i] = NAN;
            continue;
        }
        long a0 = r->col[2 * i], a1 = r->col[2 * i + 1];
        double fu = r->fcol[i];
        long c00 = b0 + a0, c01 = b0 + a1, c10 = b1 + a0, c11 = b1 + a1;
        double hx = (1 - fv) * ((1 - fu) * gx[c00] + fu * gx[c01]) +
                    fv * ((1 - fu) * gx[c10] + fu * gx[c11]);
        double hy = (1 - fv) * ((1 - fu) * gy[c00] + fu * gy[c01]) +
                    fv * ((1 - fu) * gy[c10] + fu * gy[c11]);
        double g2 = hx * hx + hy * hy, nn = sqrt(g2 + 1.0);
        double w00 = (1 - fv) * (1 - fu), w01 = (1 - fv) * fu, w10 = fv * (1 - fu), w11 = fv * fu;
        /* sum_k max(n . l_k, 0) S_k is linear in the S_k where every
         * n . l_k > 0: lz sum S_k - h_x sum lx_k S_k - h_y sum ly_k S_k, the
         * three sums taken per cell (shadow_maps) and interpolated once, not
         * the K shadows one by one. Where the slope turns lights away
         * (n . l_k < 0), their terms, which the linear sum counts negative,
         * are taken back out one by one. Equal to the term-by-term sum up to
         * rounding (the pictures came out byte-identical). */
        const double *m00 = r->mom + 3 * c00, *m01 = r->mom + 3 * c01, *m10 = r->mom + 3 * c10,
                     *m11 = r->mom + 3 * c11;
        double m[3];
        for (int q = 0; q < 3; q++)
            m[q] = w00 * m00[q] + w01 * m01[q] + w10 * m10[q] + w11 * m11[q];
        double sum = r->lz * m[0] - hx * m[1] - hy * m[2];
        if (!(g2 < r->gentle2)) {
            const float *s00 = r->shadow + c00 * K, *s01 = r->shadow + c01 * K,
                        *s10 = r->shadow + c10 * K, *s11 = r->shadow + c11 * K;
            /* every light's term, 0 for those facing the slope, in a loop
             * without a branch (the compiler vectorizes it), then taken out
             * in k order: the same sum as testing each light, whose branch
             * on n . l_k < 0 went either way (~3 of 12 lights turn away at
             * a steep point; the misses cost ~1 ms of the ~4 ms shading of
             * 448^2 points at 1e5 grains) */
            double t[MAX_LIGHTS];
            const double *lx = r->lx, *ly = r->ly, lz = r->lz;
            for (long k = 0; k < K; k++) {
                double ndl = -hx * lx[k] - hy * ly[k] + lz;
                double neg = ndl < 0.0 ? ndl : 0.0;
                t[k] = neg * (w00 * s00[k] + w01 * s01[k] + w10 * s10[k] + w11 * s11[k]);
            }
            for (long k = 0; k < K; k++)
                sum -= t[k];
        }
        out[i] = (float)(sum / (nn * r->o.lights * r->lz));
    }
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
    for (size_t i = 0; i < r->w; i++)
        interp_axis(r, (long)i, (long)r->nx, &r->col[2 * i], &r->col[2 * i + 1], &r->fcol[i]);
    for (size_t j = 0; j < r->h; j++)
        shade_row(r, (long)j, outside, out + j * r->w);
}
