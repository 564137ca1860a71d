/* view: the five views (see view.h). */
#include "view.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grow.h"
#include "relief.h"
#include "spheres.h"
#include "splat.h"

#define PANEL_BG   0x101418u /* around the data rectangle */
#define SIDE_BG    0x1c2a48u /* behind the grains: neither black nor white */
#define PLATE_RGB  0xa8a8a8u
#define SAMPLE_MAX 8192       /* values a frame adds to the range pass's pool */
#define POOL_MAX   (1u << 20) /* values the pool keeps (100 frames of SAMPLE_MAX) */
#define PCT_LO     0.005
#define PCT_HI     0.995

struct view {
    int kind, src;
    view_opts o;
    simfile_info info; /* copy; info.path is not used */
    fields *fl;        /* binning of particle data, NULL for stored fields */
    size_t nx, ny;     /* grid of the 2-D fields / bins of the strip */
    double cell[2], origin[2];
    unsigned char *outside; /* [ny][nx] cylinder mask, NULL for a box */
    relief *rel;            /* top */
    float *shade;           /* top: shaded grid */
    glctx *gl;              /* side, when drawn with GL */
    spheres *sph_gl;        /* side: GL impostors (VIEW_RASTER_GL), else NULL */
    splat *sph;             /* side: the CPU splatter, else NULL */
    float *vals;            /* side: |p_x| per grain */
    size_t nvals;
    float *pool[2]; /* range pass: values of every scanned frame, per colour bar */
    size_t npool[2], cappool[2];
    float *hist;      /* spacetime: [hist_h][nx] rows of <p_x> */
    unsigned *hist_n; /* spacetime: frames averaged into each row (0 = not reached) */
    int hist_h;
    int nsub; /* colour bars */
    int scanned;
    size_t nscan;  /* frames the range pass saw */
    char note[64]; /* where the range came from, for the legend */
    cmap map[2];
    char label[2][64];
    double zmin, zmax, ymin, ymax; /* side: extent seen in the scan */
    double pps;
    int rect[4];         /* data rectangle of the last view_draw (w = 0: none yet) */
    int bar_rect[4];     /* where a scale bar may go (momentum: the left map) */
    double st_t0, st_dt; /* spacetime: cycle of movie frame 0, cycles per frame (NaN: unknown) */
    double st_c1;        /* spacetime: cycle and movie index of the first frame added */
    size_t st_k1;
    int st_have; /* spacetime: frames added with a finite cycle (0, 1, 2 = enough) */
};

static int spacetime_alloc(view *v, char *err, size_t errlen);

void view_opts_default(view_opts *o)
{
    memset(o, 0, sizeof *o);
    o->lights = 12;
    o->elevation = 20.0;
    o->azimuth = 0.0;
    o->smooth = 1;
    o->cmap = NULL;
    o->frames = 1;
    o->x0 = o->x1 = NAN;
    o->z0 = o->z1 = NAN;
}

/* The rows (view.h view_traits). The look-ahead's
 * headroom is 1 for the top view's reflectance and the side view's |p_x|,
 * whose 99.5 % point is the impacts' spikes already (insitu.c). */
#define HEADROOM 1.5
static const view_traits VIEW_ROWS[] = {
    {FIELDS_VIEW_TOP, 1, {VIEW_RANGE_REFLECTANCE}, VIEW_AXES_BAR_BOTTOM, 1.0},
    {FIELDS_VIEW_HEIGHT, 1, {VIEW_RANGE_LAYER}, VIEW_AXES_BAR_BOTTOM, HEADROOM},
    {FIELDS_VIEW_SIDE, 1, {VIEW_RANGE_SPEED}, VIEW_AXES_BAR_TOP, 1.0},
    {FIELDS_VIEW_MOMENTUM,
     2,
     {VIEW_RANGE_SPEED, VIEW_RANGE_VELOCITY},
     VIEW_AXES_BAR_BOTTOM,
     HEADROOM},
    {FIELDS_VIEW_SPACETIME, 1, {VIEW_RANGE_STRIP}, VIEW_AXES_TICKS, HEADROOM},
};
#undef HEADROOM
_Static_assert(sizeof VIEW_ROWS / sizeof VIEW_ROWS[0] == FIELDS_NVIEW,
               "one renderer row per view of fields.h");

const view_traits *view_traits_of(int kind)
{
    for (int k = 0; k < FIELDS_NVIEW; k++)
        if (VIEW_ROWS[k].kind == kind)
            return &VIEW_ROWS[k];
    return NULL;
}

int view_parse(const char *name)
{
    const fields_view *r = fields_view_named(name);
    return r ? r->bit : 0;
}

const char *view_name(int kind) { return fields_view_name(kind); }

int view_kind(const view *v) { return v->kind; }
int view_source(const view *v) { return v->src; }
double view_pixels_per_sigma(const view *v) { return v->pps; }

/* ---- set-up */

/* From particles, bin them as the store would (FORMAT.md grid). */
static int make_binner(view *v, char *err, size_t errlen)
{
    const simfile_info *in = &v->info;
    v->fl = fields_create(&in->geom, in->n, v->kind, err, errlen);
    if (!v->fl)
        return -1;
    fields_grid(v->fl, &v->nx, &v->ny, v->cell, v->origin);
    return 0;
}

static void grid_from_file(view *v)
{
    const simfile_info *in = &v->info;
    if (v->kind == FIELDS_VIEW_SPACETIME) {
        v->nx = in->st_nx;
        v->ny = 1;
        v->cell[0] = in->st_cell;
        v->origin[0] = in->st_origin;
        return;
    }
    v->nx = in->nx;
    v->ny = in->ny;
    memcpy(v->cell, in->cell, sizeof v->cell);
    memcpy(v->origin, in->origin, sizeof v->origin);
}

static int make_mask(view *v, char *err, size_t errlen)
{
    if (!v->info.geom.cylinder || v->kind == FIELDS_VIEW_SPACETIME || v->kind == FIELDS_VIEW_SIDE)
        return 0;
    v->outside = malloc(v->nx * v->ny);
    if (!v->outside) {
        snprintf(err, errlen, "view: out of memory");
        return -1;
    }
    double r = 0.5 * v->info.geom.lx;
    for (size_t j = 0; j < v->ny; j++)
        for (size_t i = 0; i < v->nx; i++) {
            double x = v->origin[0] + (i + 0.5) * v->cell[0];
            double y = v->origin[1] + (j + 0.5) * v->cell[1];
            v->outside[j * v->nx + i] = x * x + y * y > r * r;
        }
    return 0;
}

/* Shade on a grid up to 4x finer than the field, at most ~300k points. */
static int make_relief(view *v, char *err, size_t errlen)
{
    int ss = 1;
    while (ss < 4 && (v->nx * v->ny) * (size_t)((ss + 1) * (ss + 1)) <= 300000)
        ss++;
    relief_opts ro = {.lights = v->o.lights,
                      .elevation = v->o.elevation,
                      .azimuth = v->o.azimuth,
                      .periodic = !v->info.geom.cylinder,
                      .smooth = v->o.smooth};
    v->rel = relief_create(v->nx, v->ny, v->cell[0], v->cell[1], ss, &ro, err, errlen);
    if (!v->rel)
        return -1;
    size_t w, h;
    relief_size(v->rel, &w, &h);
    v->shade = malloc(w * h * sizeof(float));
    if (!v->shade) {
        snprintf(err, errlen, "view: out of memory");
        return -1;
    }
    return 0;
}

static void set_labels(view *v)
{
    v->nsub = view_traits_of(v->kind)->nsub;
    switch (v->kind) {
    case FIELDS_VIEW_TOP:
        snprintf(v->label[0], sizeof v->label[0], "reflectance (%d lights at %g\xc2\xb0)",
                 v->o.lights, v->o.elevation);
        break;
    case FIELDS_VIEW_HEIGHT: snprintf(v->label[0], sizeof v->label[0], "<z> - z_p"); break;
    case FIELDS_VIEW_SIDE:
        snprintf(v->label[0], sizeof v->label[0], "%s",
                 v->src & (SIMFILE_VELOCITY | SIMFILE_SLAB_VELOCITY) ? "|p_x|" : "grains");
        break;
    case FIELDS_VIEW_MOMENTUM:
        snprintf(v->label[0], sizeof v->label[0], "<|p_h|>");
        snprintf(v->label[1], sizeof v->label[1], "<p_z>");
        break;
    default: snprintf(v->label[0], sizeof v->label[0], "<p_x>(x,t)"); break;
    }
}

static int check_geometry(const view *v, char *err, size_t errlen)
{
    if (!(v->info.geom.lx > 0) ||
        ((v->kind & (FIELDS_VIEW_TOP | FIELDS_VIEW_HEIGHT | FIELDS_VIEW_MOMENTUM)) && v->nx == 0)) {
        snprintf(err, errlen, "view %s: the file gives no box size or field grid",
                 view_name(v->kind));
        return -1;
    }
    return 0;
}

static int setup(view *v, char *err, size_t errlen)
{
    int from_particles = !(v->src & (SIMFILE_SLAB | SIMFILE_SURFACE_HEIGHT | SIMFILE_MEAN_HEIGHT |
                                     SIMFILE_MOMENTUM_H | SIMFILE_SPACETIME_PX));
    if (from_particles && !(v->src & SIMFILE_POSITION)) {
        snprintf(err, errlen, "view %s: no data source", view_name(v->kind));
        return -1;
    }
    if (from_particles && make_binner(v, err, errlen))
        return -1;
    if (!from_particles)
        grid_from_file(v);
    if (check_geometry(v, err, errlen) || make_mask(v, err, errlen))
        return -1;
    if (v->kind == FIELDS_VIEW_TOP && make_relief(v, err, errlen))
        return -1;
    if (v->kind == FIELDS_VIEW_SPACETIME && spacetime_alloc(v, err, errlen))
        return -1;
    v->st_t0 = v->st_dt = NAN;
    if (v->kind == FIELDS_VIEW_SIDE) {
        int gl = v->o.raster == VIEW_RASTER_GL ||
                 (v->o.raster == VIEW_RASTER_AUTO && v->gl && !glctx_is_software(v->gl));
        if (gl && !v->gl) {
            snprintf(err, errlen, "view side: drawing with GL needs a GL context");
            return -1;
        }
        if (gl)
            v->sph_gl = spheres_create(err, errlen);
        else
            v->sph = splat_create(err, errlen);
        if (!v->sph_gl && !v->sph)
            return -1;
    }
    set_labels(v);
    return 0;
}

view *view_create(int kind, const simfile_info *info, int src, const view_opts *o, glctx *gl,
                  char *err, size_t errlen)
{
    if (!view_traits_of(kind)) {
        snprintf(err, errlen, "unknown view %d", kind);
        return NULL;
    }
    view *v = calloc(1, sizeof *v);
    if (!v) {
        snprintf(err, errlen, "view: out of memory");
        return NULL;
    }
    v->kind = kind;
    v->src = src;
    v->o = *o;
    v->info = *info;
    v->info.path = NULL;
    v->gl = gl;
    v->zmin = v->ymin = INFINITY;
    v->zmax = v->ymax = -INFINITY;
    if (setup(v, err, errlen)) {
        view_destroy(v);
        return NULL;
    }
    return v;
}

void view_destroy(view *v)
{
    if (!v)
        return;
    fields_destroy(v->fl);
    free(v->outside);
    relief_destroy(v->rel);
    free(v->shade);
    splat_destroy(v->sph);
    spheres_destroy(v->sph_gl);
    free(v->vals);
    free(v->pool[0]);
    free(v->pool[1]);
    free(v->hist);
    free(v->hist_n);
    free(v);
}

/* ---- per-frame data */

/* Bin the frame's particles when the view works from particle data. */
static int prepare(view *v, const simfile_frame *fr, char *err, size_t errlen)
{
    if (!v->fl)
        return 0;
    if (!fr->pos) {
        snprintf(err, errlen, "view %s: frame %zu has no particle positions", view_name(v->kind),
                 fr->index);
        return -1;
    }
    if (fields_compute(v->fl, fr->n, fr->pos, fr->vel, fr->plate_z)) {
        snprintf(err, errlen, "view %s: %s", view_name(v->kind), fields_error(v->fl));
        return -1;
    }
    return 0;
}

static const float *field_of(const view *v, const simfile_frame *fr, int which)
{
    if (v->fl)
        return fields_get(v->fl, which, NULL);
    return fr->field[which];
}

/* Slab grains of the frame: stored slab, or the binner's slab selection. */
static size_t slab_of(const view *v, const simfile_frame *fr, const float **pos, const float **vel)
{
    if (!v->fl) {
        *pos = fr->slab_pos;
        *vel = fr->slab_vel;
        return fr->slab_n;
    }
    *pos = fields_get(v->fl, FIELDS_SLAB_POSITION, NULL);
    *vel = fr->vel ? fields_get(v->fl, FIELDS_SLAB_VELOCITY, NULL) : NULL;
    return fields_slab_count(v->fl);
}

static int side_values(view *v, size_t n, const float *vel, char *err, size_t errlen)
{
    if (grow((void **)&v->vals, &v->nvals, n, sizeof(float))) {
        snprintf(err, errlen, "view side: out of memory");
        return -1;
    }
    for (size_t i = 0; vel && i < n; i++)
        v->vals[i] = fabsf(vel[3 * i]); /* |p_x| = m |v_x|, m = 1 */
    return 0;
}

/* ---- range pass */

static int cmp_float(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

/* Add to the pool of sub-bar `s` up to SAMPLE_MAX finite values of a
 * (evenly strided), so that view_fix_range can take the percentiles of the
 * values of all scanned frames together: one flying grain, or one frame of
 * a transient, cannot wash out the whole movie. Returns -1 when out of
 * memory. */
static int widen(view *v, int s, const float *a, size_t n)
{
    size_t step = n / SAMPLE_MAX + 1;
    if (v->npool[s] + SAMPLE_MAX > v->cappool[s]) {
        if (v->cappool[s] >= POOL_MAX) /* full: later frames are left out */
            return 0;
        size_t nc = v->cappool[s] ? 2 * v->cappool[s] : 4 * SAMPLE_MAX;
        float *p = realloc(v->pool[s], nc * sizeof(float));
        if (!p)
            return -1;
        v->pool[s] = p;
        v->cappool[s] = nc;
    }
    for (size_t i = 0, m = 0; i < n && m < SAMPLE_MAX; i += step, m++)
        if (isfinite(a[i]))
            v->pool[s][v->npool[s]++] = a[i];
    return 0;
}

/* The PCT_LO and PCT_HI points of the pool of sub-bar s (lo > hi: empty). */
static void pool_range(view *v, int s, double *lo, double *hi)
{
    size_t m = v->npool[s];
    *lo = INFINITY;
    *hi = -INFINITY;
    if (m == 0)
        return;
    qsort(v->pool[s], m, sizeof(float), cmp_float);
    *lo = v->pool[s][(size_t)(PCT_LO * (m - 1))];
    *hi = v->pool[s][(size_t)(PCT_HI * (m - 1))];
}

static int oom(char *err, size_t errlen)
{
    snprintf(err, errlen, "view: out of memory for the range pass");
    return -1;
}

static int scan_side(view *v, const simfile_frame *fr, char *err, size_t errlen)
{
    const float *pos, *vel;
    size_t n = slab_of(v, fr, &pos, &vel);
    for (size_t i = 0; i < n; i++) {
        const float *p = pos + 3 * i;
        if (!isfinite(p[2]))
            continue;
        v->zmax = p[2] + 0.5 > v->zmax ? p[2] + 0.5 : v->zmax;
        v->ymin = p[1] < v->ymin ? p[1] : v->ymin; /* the GL camera's depth range */
        v->ymax = p[1] > v->ymax ? p[1] : v->ymax;
    }
    double pz = isfinite(fr->plate_z) ? fr->plate_z : 0.0;
    v->zmin = pz < v->zmin ? pz : v->zmin;
    if (!vel)
        return 0;
    if (side_values(v, n, vel, err, errlen))
        return -1;
    return widen(v, 0, v->vals, n) ? oom(err, errlen) : 0;
}

int view_scan(view *v, const simfile_frame *fr, char *err, size_t errlen)
{
    if (prepare(v, fr, err, errlen))
        return -1;
    v->nscan++;
    size_t ng = v->nx * v->ny;
    int rc = 0;
    switch (v->kind) {
    case FIELDS_VIEW_TOP: {
        relief_shade(v->rel, field_of(v, fr, FIELDS_SURFACE_HEIGHT), v->outside, v->shade);
        size_t w, h;
        relief_size(v->rel, &w, &h);
        rc = widen(v, 0, v->shade, w * h);
        break;
    }
    case FIELDS_VIEW_HEIGHT: rc = widen(v, 0, field_of(v, fr, FIELDS_MEAN_HEIGHT), ng); break;
    case FIELDS_VIEW_MOMENTUM:
        rc = widen(v, 0, field_of(v, fr, FIELDS_MOMENTUM_H), ng) ||
             widen(v, 1, field_of(v, fr, FIELDS_MOMENTUM_Z), ng);
        break;
    case FIELDS_VIEW_SPACETIME:
        rc = widen(v, 0, field_of(v, fr, FIELDS_SPACETIME_PX), v->nx);
        break;
    case FIELDS_VIEW_SIDE: return scan_side(v, fr, err, errlen);
    }
    if (rc)
        return oom(err, errlen);
    v->scanned = 1;
    return 0;
}

/* Signed quantities get a range symmetric about 0 (black = most negative,
 * white = most positive, mid grey = 0, as the paper's Figs. 9b and 11);
 * magnitudes start at 0. */
static void shape_range(const view *v, int s, double *lo, double *hi)
{
    int range = view_traits_of(v->kind)->range[s];
    int signed_q = range == VIEW_RANGE_VELOCITY || range == VIEW_RANGE_STRIP;
    int magnitude = range == VIEW_RANGE_REFLECTANCE || range == VIEW_RANGE_SPEED;
    if (!isfinite(*lo) || !isfinite(*hi)) {
        *lo = signed_q ? -1.0 : 0.0;
        *hi = 1.0;
    }
    if (signed_q) {
        double m = fmax(fabs(*lo), fabs(*hi));
        *lo = -m;
        *hi = m;
    } else if (magnitude) {
        *lo = 0.0;
    }
    /* Reflectance: a flat lit surface (I = 1) shows light grey, not white,
     * so slopes turned to the LEDs can still come out brighter. */
    if (range == VIEW_RANGE_REFLECTANCE)
        *hi *= 1.25;
    if (!(*hi > *lo)) {
        double c = 0.5 * (*lo + *hi), d = fmax(fabs(c) * 0.05, 0.5);
        *lo = magnitude ? 0.0 : c - d;
        *hi = c + d;
    }
}

int view_fix_range(view *v, char *err, size_t errlen)
{
    for (int s = 0; s < v->nsub; s++) {
        double lo, hi;
        pool_range(v, s, &lo, &hi);
        free(v->pool[s]); /* the range is fixed: the pool is not needed again */
        v->pool[s] = NULL;
        v->npool[s] = v->cappool[s] = 0;
        if (v->o.has_range && s == 0) {
            lo = v->o.lo;
            hi = v->o.hi;
        } else if (v->o.has_range) { /* <p_z> beside <|p_h|>: same scale, signed */
            hi = fmax(fabs(v->o.lo), fabs(v->o.hi));
            lo = -hi;
        } else {
            shape_range(v, s, &lo, &hi);
        }
        if (cmap_init(&v->map[s], v->o.cmap, lo, hi, err, errlen))
            return -1;
    }
    if (v->o.has_range)
        snprintf(v->note, sizeof v->note, "fixed (--range)");
    else
        snprintf(v->note, sizeof v->note, "auto: 0.5-99.5 %% of %zu frame%s", v->nscan,
                 v->nscan == 1 ? "" : "s");
    if (!isfinite(v->zmin))
        v->zmin = 0.0;
    if (!isfinite(v->zmax) || v->zmax < v->zmin + 2.0)
        v->zmax = v->zmin + (isfinite(v->info.geom.depth) ? 3.0 * v->info.geom.depth : 10.0);
    return 0;
}

int view_legend(const view *v, int k, const cmap **m, const char **label)
{
    if (k < 0 || k >= v->nsub)
        return v->nsub;
    *m = &v->map[k];
    *label = v->label[k];
    return v->nsub;
}

/* ---- geometry of the picture */

static void side_window(const view *v, double *x0, double *x1)
{
    double ox = v->info.geom.cylinder ? -0.5 * v->info.geom.lx : 0.0;
    *x0 = isfinite(v->o.x0) ? v->o.x0 : ox;
    *x1 = isfinite(v->o.x1) ? v->o.x1 : ox + v->info.geom.lx;
}

/* Side view z range: from below the lowest plate to above the highest grain. */
static void side_zrange(const view *v, double *z0, double *z1)
{
    if (isfinite(v->o.z0) && isfinite(v->o.z1) && v->o.z1 > v->o.z0) {
        *z0 = v->o.z0;
        *z1 = v->o.z1;
        return;
    }
    *z0 = v->zmin - 1.5;
    *z1 = v->zmax + 0.5;
}

static double grid_aspect(const view *v)
{
    double a = (v->nx * v->cell[0]) / (v->ny * v->cell[1]);
    return a > 8.0 ? 8.0 : a; /* a 2-D layer's one-row grid still gets some height */
}

double view_aspect(const view *v)
{
    double x0, x1, z0, z1;
    switch (v->kind) {
    case FIELDS_VIEW_SIDE:
        side_window(v, &x0, &x1);
        side_zrange(v, &z0, &z1);
        return (x1 - x0) / (z1 - z0);
    case FIELDS_VIEW_MOMENTUM: return 2.0 * grid_aspect(v) * 1.02;
    case FIELDS_VIEW_SPACETIME: return 1.0;
    default: return grid_aspect(v);
    }
}

/* Largest rectangle of aspect a centred in (x, y, w, h). */
static void fit(double a, int x, int y, int w, int h, int r[4])
{
    int fw = w, fh = (int)lround(w / a);
    if (fh > h) {
        fh = h;
        fw = (int)lround(h * a);
    }
    r[0] = x + (w - fw) / 2;
    r[1] = y + (h - fh) / 2;
    r[2] = fw < 1 ? 1 : fw;
    r[3] = fh < 1 ? 1 : fh;
}

void view_fit(const view *v, int x, int y, int w, int h, int r[4])
{
    fit(view_aspect(v), x, y, w, h, r);
}

/* Width of each of the two momentum maps in a rectangle rw wide (1% gap). */
static int momentum_half(int rw) { return (rw - (rw / 100 + 2)) / 2; }

/* Scale of a data rectangle rw pixels wide (momentum: two maps side by side). */
static double pixels_per_sigma(const view *v, int rw)
{
    double x0, x1;
    if (v->kind == FIELDS_VIEW_SIDE) {
        side_window(v, &x0, &x1);
        return rw / (x1 - x0);
    }
    if (v->kind == FIELDS_VIEW_MOMENTUM)
        return momentum_half(rw) / (v->nx * v->cell[0]);
    return rw / (v->nx * v->cell[0]);
}

/* ---- drawing */

/* Cells either side of continuous cell coordinate u on an axis of n cells
 * (clamped at the ends) and the weight of the second. */
typedef struct tap {
    long c0, c1;
    double f;
} tap;

static tap tap_at(double u, size_t n)
{
    u -= 0.5;
    long i = (long)floor(u), last = (long)n - 1;
    tap t = {i < 0 ? 0 : i, i + 1 > last ? last : i + 1, u - i};
    t.c0 = t.c0 > last ? last : t.c0;
    return t;
}

/* Bilinear value of grid g between taps a (x) and b (y). Where some of the
 * four cells are empty (NaN: outside the cylinder, an empty column) the
 * weights of the others are renormalised: the value does not smear into
 * the empty cells, and the picture's edge follows the pixels (clipped by
 * draw_grid's circle) rather than a staircase of whole cells. NaN when all
 * four are empty. */
static double grid_sample(const float *g, size_t nx, size_t ny, tap a, tap b)
{
    const float *r0 = g + b.c0 * (long)nx, *r1 = g + b.c1 * (long)nx;
    double p = r0[a.c0], q = r0[a.c1], c = r1[a.c0], d = r1[a.c1];
    double fu = a.f, fv = b.f;
    if (isnan(p) || isnan(q) || isnan(c) || isnan(d)) {
        double w[4] = {(1 - fv) * (1 - fu), (1 - fv) * fu, fv * (1 - fu), fv * fu};
        double v4[4] = {p, q, c, d}, sw = 0, sv = 0;
        for (int k = 0; k < 4; k++)
            if (!isnan(v4[k])) {
                sw += w[k];
                sv += w[k] * v4[k];
            }
        if (sw > 0.0)
            return sv / sw;
        /* All four empty: a pixel inside the wall but beyond the outermost
         * cell centres. The nearest filled cell of the ring around them
         * (rim pixels only), so that the wall, not the cell staircase, is
         * the picture's edge. */
        double best = HUGE_VAL, val = NAN, u = a.c0 + fu, t = b.c0 + fv;
        for (long j = b.c0 - 1; j <= b.c0 + 2; j++)
            for (long i = a.c0 - 1; i <= a.c0 + 2; i++) {
                if (i < 0 || j < 0 || i >= (long)nx || j >= (long)ny)
                    continue;
                double x = g[j * (long)nx + i], d2 = (i - u) * (i - u) + (j - t) * (j - t);
                if (!isnan(x) && d2 < best) {
                    best = d2;
                    val = x;
                }
            }
        return val;
    }
    return (1 - fv) * ((1 - fu) * p + fu * q) + fv * ((1 - fu) * c + fu * d);
}

/* The cylinder's wall in panel pixels (an ellipse when the panel is not
 * square): pixels outside it are background whatever the cells there hold.
 * rx <= 0: no wall (a periodic box). */
typedef struct wall_clip {
    double cx, cy, rx, ry;
} wall_clip;

static wall_clip wall_of(const view *v, const int r[4])
{
    wall_clip w = {0, 0, 0, 0};
    if (!v->info.geom.cylinder)
        return w;
    double ex = v->nx * v->cell[0], ey = v->ny * v->cell[1], R = 0.5 * v->info.geom.lx;
    w.cx = r[0] + (0.0 - v->origin[0]) / ex * r[2];
    w.cy = r[1] + r[3] - (0.0 - v->origin[1]) / ey * r[3]; /* +y up */
    w.rx = R / ex * r[2];
    w.ry = R / ey * r[3];
    return w;
}

/* The pixels [*xl, *xr) of row y whose centres lie inside the wall (all of
 * [x0, x1) without one); *xl >= *xr when none. One sqrt a row. */
static void wall_span(const wall_clip *w, int y, int x0, int x1, int *xl, int *xr)
{
    *xl = x0;
    *xr = x1;
    if (!w || w->rx <= 0.0)
        return;
    double t = (y + 0.5 - w->cy) / w->ry;
    if (t * t >= 1.0) {
        *xl = *xr = x0;
        return;
    }
    double hw = w->rx * sqrt(1.0 - t * t);
    /* x + 0.5 in [cx - hw, cx + hw] */
    double a = ceil(w->cx - hw - 0.5), b = floor(w->cx + hw - 0.5) + 1.0;
    *xl = a > x0 ? (a < x1 ? (int)a : x1) : x0;
    *xr = b < x1 ? (b > x0 ? (int)b : x0) : x1;
}

/* Grid g ([ny][nx], row 0 at the lowest y) into rectangle r, +y up. The
 * column taps are the same on every row: worked out once per call (a
 * 1024-pixel panel is a million samples a frame). */
static void draw_grid(image *dst, const int r[4], const float *g, size_t nx, size_t ny,
                      const cmap *m, const wall_clip *wall)
{
    uint32_t *px = image_pixels(dst);
    ptrdiff_t st = image_stride(dst);
    int W = image_width(dst), H = image_height(dst);
    int x0 = r[0] < 0 ? 0 : r[0], x1 = r[0] + r[2] > W ? W : r[0] + r[2];
    if (x1 <= x0)
        return;
    tap *cols = g ? malloc((size_t)(x1 - x0) * sizeof(tap)) : NULL;
    int nan_cells = 0;
    for (size_t c = 0; g && c < nx * ny && !nan_cells; c++)
        nan_cells = isnan(g[c]);
    for (int x = x0; cols && x < x1; x++)
        cols[x - x0] = tap_at((x + 0.5 - r[0]) / r[2] * (double)nx, nx);
    for (int y = r[1]; y < r[1] + r[3]; y++) {
        if (y < 0 || y >= H)
            continue;
        uint32_t *row = px + y * st;
        if (!g) {
            for (int x = x0; x < x1; x++)
                row[x] = CMAP_NODATA;
            continue;
        }
        tap b = tap_at((r[1] + r[3] - (y + 0.5)) / r[3] * (double)ny, ny);
        if (cols && !nan_cells && !(wall && wall->rx > 0.0)) {
            /* grid_sample without its four NaN tests a pixel, which no
             * cell of this grid needs: the same arithmetic */
            const float *r0 = g + b.c0 * (long)nx, *r1 = g + b.c1 * (long)nx;
            double fv = b.f;
            for (int x = x0; x < x1; x++) {
                tap a = cols[x - x0];
                double p = r0[a.c0], q = r0[a.c1], c = r1[a.c0], d = r1[a.c1], fu = a.f;
                double val = (1 - fv) * ((1 - fu) * p + fu * q) + fv * ((1 - fu) * c + fu * d);
                row[x] = cmap_rgb(m, val);
            }
            continue;
        }
        int xl, xr;
        wall_span(wall, y, x0, x1, &xl, &xr);
        for (int x = x0; x < x1; x++)
            row[x] =
                x < xl || x >= xr ? CMAP_NODATA
                : cols
                    ? cmap_rgb(m, grid_sample(g, nx, ny, cols[x - x0], b))
                    : cmap_rgb(m, grid_sample(g, nx, ny,
                                              tap_at((x + 0.5 - r[0]) / r[2] * (double)nx, nx), b));
    }
    free(cols);
}

static void draw_top(view *v, const simfile_frame *fr, image *dst, const int r[4])
{
    relief_shade(v->rel, field_of(v, fr, FIELDS_SURFACE_HEIGHT), v->outside, v->shade);
    size_t w, h;
    relief_size(v->rel, &w, &h);
    wall_clip wall = wall_of(v, r);
    draw_grid(dst, r, v->shade, w, h, &v->map[0], &wall);
}

static void draw_momentum(view *v, const simfile_frame *fr, image *dst, const int r[4])
{
    int hw = momentum_half(r[2]);
    int a[4] = {r[0], r[1], hw, r[3]}, b[4] = {r[0] + r[2] - hw, r[1], hw, r[3]};
    image_fill(dst, r[0] + hw, r[1], b[0] - (r[0] + hw), r[3], PANEL_BG); /* the gap */
    wall_clip wa = wall_of(v, a), wb = wall_of(v, b);
    draw_grid(dst, a, field_of(v, fr, FIELDS_MOMENTUM_H), v->nx, v->ny, &v->map[0], &wa);
    draw_grid(dst, b, field_of(v, fr, FIELDS_MOMENTUM_Z), v->nx, v->ny, &v->map[1], &wb);
}

/* The strip's rows: one per movie frame, at most HIST_MAX (then a row
 * averages the frames that fall in it); drawn stretched to the panel. */
#define HIST_MAX 4096
static int spacetime_alloc(view *v, char *err, size_t errlen)
{
    size_t T = v->o.frames ? v->o.frames : 1;
    v->hist_h = (int)(T < HIST_MAX ? T : HIST_MAX);
    v->hist = calloc((size_t)v->hist_h * v->nx, sizeof(float));
    v->hist_n = calloc((size_t)v->hist_h, sizeof(unsigned));
    if (!v->hist || !v->hist_n) {
        snprintf(err, errlen, "view spacetime: out of memory");
        return -1;
    }
    return 0;
}

/* Movie frame k of T goes to row k H / T, as a running mean of its frames.
 * The first two frames with a cycle fix the time axis: the cycle of movie
 * frame 0 and the cycles per frame (frames are evenly spaced in time). */
static void spacetime_add(view *v, const float *px_row, size_t k, double cycle)
{
    size_t T = v->o.frames ? v->o.frames : 1, H = (size_t)v->hist_h;
    size_t row = k * H / T < H ? k * H / T : H - 1;
    unsigned n = ++v->hist_n[row];
    float *dst = v->hist + row * v->nx;
    for (size_t i = 0; i < v->nx; i++) {
        float x = px_row ? px_row[i] : NAN;
        dst[i] = n == 1 || isnan(dst[i]) ? x : isnan(x) ? dst[i] : dst[i] + (x - dst[i]) / n;
    }
    if (!isfinite(cycle) || v->st_have == 2)
        return;
    if (v->st_have == 0) {
        v->st_c1 = cycle;
        v->st_k1 = k;
        v->st_have = 1;
    } else if (k != v->st_k1) {
        v->st_dt = (cycle - v->st_c1) / ((double)k - (double)v->st_k1);
        v->st_t0 = v->st_c1 - (double)v->st_k1 * v->st_dt;
        v->st_have = isfinite(v->st_dt) && v->st_dt != 0.0 ? 2 : 1;
    }
}

int view_accumulate(view *v, const simfile_frame *fr, size_t k, char *err, size_t errlen)
{
    if (v->kind != FIELDS_VIEW_SPACETIME)
        return 0;
    if (prepare(v, fr, err, errlen))
        return -1;
    spacetime_add(v, field_of(v, fr, FIELDS_SPACETIME_PX), k, fr->cycle);
    return 0;
}

/* Smoothstep weight 3f^2 - 2f^3 of the second of two samples at fraction
 * f between them. The strip is drawn bilinearly with these weights: C1
 * (no kink where a pixel passes a bin centre, unlike plain bilinear), the
 * bin's own value at its centre, no blocks; a neighbouring pixel differs by
 * at most 1.5 x the linear step (tests/render: test_spacetime_smooth). */
static double smooth_weight(double f) { return f * f * (3.0 - 2.0 * f); }

/* The strip interpolated to the panel's pixels: x across (bins), time down
 * (rows). Rows not reached yet stay background; next to them the nearest
 * reached row is used alone. */
static int draw_spacetime(view *v, const simfile_frame *fr, size_t k, image *dst, const int r[4],
                          char *err, size_t errlen)
{
    spacetime_add(v, field_of(v, fr, FIELDS_SPACETIME_PX), k, fr->cycle);
    tap *cols = malloc((size_t)r[2] * sizeof(tap));
    double *row = malloc(v->nx * sizeof(double));
    if (!cols || !row) {
        free(cols);
        free(row);
        snprintf(err, errlen, "view spacetime: out of memory");
        return -1;
    }
    for (int x = 0; x < r[2]; x++) {
        cols[x] = tap_at((x + 0.5) / r[2] * (double)v->nx, v->nx);
        cols[x].f = smooth_weight(cols[x].f);
    }
    uint32_t *px = image_pixels(dst);
    ptrdiff_t st = image_stride(dst);
    size_t H = (size_t)v->hist_h;
    for (int y = 0; y < r[3]; y++) {
        uint32_t *out = px + (r[1] + y) * st + r[0];
        size_t near = (size_t)y * H / (size_t)r[3];
        if (!v->hist_n[near]) {
            for (int x = 0; x < r[2]; x++)
                out[x] = PANEL_BG;
            continue;
        }
        tap b = tap_at((y + 0.5) / r[3] * (double)H, H);
        b.f = smooth_weight(b.f);
        if (!v->hist_n[b.c0])
            b.c0 = b.c1;
        if (!v->hist_n[b.c1])
            b.c1 = b.c0;
        /* the two strip rows blended once, then each pixel between two bins:
         * the same bilinear sum as grid_sample, which serves rows with NaN */
        const float *h0 = v->hist + b.c0 * v->nx, *h1 = v->hist + b.c1 * v->nx;
        int nan = 0;
        for (size_t i = 0; i < v->nx; i++) {
            row[i] = (1 - b.f) * h0[i] + b.f * h1[i];
            nan |= isnan(row[i]);
        }
        for (int x = 0; x < r[2]; x++) {
            tap a = cols[x];
            double val = nan ? grid_sample(v->hist, v->nx, H, a, b)
                             : (1 - a.f) * row[a.c0] + a.f * row[a.c1];
            out[x] = cmap_rgb(&v->map[0], val);
        }
    }
    free(cols);
    free(row);
    return 0;
}

static int draw_side(view *v, const simfile_frame *fr, image *dst, const int r[4], char *err,
                     size_t errlen)
{
    const float *pos, *vel;
    size_t n = slab_of(v, fr, &pos, &vel);
    if (vel && side_values(v, n, vel, err, errlen))
        return -1;
    double pz = isfinite(fr->plate_z) ? fr->plate_z : 0.0;
    uint32_t *px = image_pixels(dst) + r[1] * image_stride(dst) + r[0];
    if (v->sph_gl) {
        spheres_cam gc;
        side_window(v, &gc.x0, &gc.x1);
        side_zrange(v, &gc.z0, &gc.z1);
        gc.y0 = (isfinite(v->ymin) ? v->ymin : 0.0) - 1.0;
        gc.y1 = (isfinite(v->ymax) ? v->ymax : v->info.geom.ly) + 1.0;
        if (glctx_resize(v->gl, r[2], r[3], err, errlen) ||
            spheres_draw(v->sph_gl, &gc, r[2], r[3], n, pos, vel ? v->vals : NULL, 0.5, &v->map[0],
                         SIDE_BG, PLATE_RGB, pz - 1.0, pz, err, errlen))
            return -1;
        return glctx_read(v->gl, px, image_stride(dst), err, errlen);
    }
    splat_cam cam;
    side_window(v, &cam.x0, &cam.x1);
    side_zrange(v, &cam.z0, &cam.z1);
    return splat_draw(v->sph, &cam, px, image_stride(dst), r[2], r[3], n, pos, vel ? v->vals : NULL,
                      0.5, &v->map[0], SIDE_BG, PLATE_RGB, pz - 1.0, pz, err, errlen);
}

int view_draw(view *v, const simfile_frame *fr, size_t k, image *dst, int x, int y, int w, int h,
              char *err, size_t errlen)
{
    int r[4];
    if (prepare(v, fr, err, errlen))
        return -1;
    view_fit(v, x, y, w, h, r);
    if (r[0] < 0 || r[1] < 0 || r[0] + r[2] > image_width(dst) || r[1] + r[3] > image_height(dst)) {
        snprintf(err, errlen, "view %s: panel outside the frame", view_name(v->kind));
        return -1;
    }
    /* the panel around the data rectangle only: every view fills all of r
     * (a million pixels less to write per 1024-px frame) */
    image_fill(dst, x, y, w, r[1] - y, PANEL_BG);
    image_fill(dst, x, r[1] + r[3], w, y + h - (r[1] + r[3]), PANEL_BG);
    image_fill(dst, x, r[1], r[0] - x, r[3], PANEL_BG);
    image_fill(dst, r[0] + r[2], r[1], x + w - (r[0] + r[2]), r[3], PANEL_BG);
    v->pps = pixels_per_sigma(v, r[2]);
    memcpy(v->rect, r, sizeof v->rect);
    memcpy(v->bar_rect, r, sizeof v->bar_rect);
    if (v->kind == FIELDS_VIEW_MOMENTUM)
        v->bar_rect[2] = momentum_half(r[2]);
    switch (v->kind) {
    case FIELDS_VIEW_TOP: draw_top(v, fr, dst, r); return 0;
    case FIELDS_VIEW_HEIGHT: {
        wall_clip wall = wall_of(v, r);
        draw_grid(dst, r, field_of(v, fr, FIELDS_MEAN_HEIGHT), v->nx, v->ny, &v->map[0], &wall);
        return 0;
    }
    case FIELDS_VIEW_MOMENTUM: draw_momentum(v, fr, dst, r); return 0;
    case FIELDS_VIEW_SPACETIME: return draw_spacetime(v, fr, k, dst, r, err, errlen);
    default: return draw_side(v, fr, dst, r, err, errlen);
    }
}

int view_geometry(const view *v, view_geom *g)
{
    memset(g, 0, sizeof *g);
    if (v->rect[2] <= 0)
        return -1;
    memcpy(g->rect, v->rect, sizeof g->rect);
    memcpy(g->bar_rect, v->bar_rect, sizeof g->bar_rect);
    g->kind = v->kind;
    g->pps = v->pps;
    if (v->kind == FIELDS_VIEW_SIDE) {
        side_window(v, &g->x0, &g->x1);
    } else {
        g->x0 = v->origin[0];
        g->x1 = v->origin[0] + v->nx * v->cell[0];
    }
    g->t_top = g->t_bottom = NAN;
    if (v->kind == FIELDS_VIEW_SPACETIME && v->st_have == 2) {
        double T = (double)(v->o.frames ? v->o.frames : 1);
        g->t_top = v->st_t0 - 0.5 * v->st_dt;
        g->t_bottom = v->st_t0 + (T - 0.5) * v->st_dt;
    }
    return 0;
}

const char *view_range_note(const view *v) { return v->note; }

int view_set_range(view *v, int s, double lo, double hi, const char *note, char *err, size_t errlen)
{
    if (note)
        snprintf(v->note, sizeof v->note, "%s", note);
    if (s < 0 || s >= v->nsub) {
        snprintf(err, errlen, "view %s: no colour bar %d", view_name(v->kind), s);
        return -1;
    }
    return cmap_init(&v->map[s], v->o.cmap, lo, hi, err, errlen);
}
