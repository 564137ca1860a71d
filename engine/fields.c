/* fields: binned view fields of one frame, exactly as docs/FORMAT.md defines them. */
#include "fields.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define GRAIN_RADIUS 0.5 /* a = sigma / 2 */

struct fields {
    layer_geom g;
    size_t slab_max;
    int views;
    size_t nx, ny, ncell;
    double cx, cy, ox, oy; /* cell size, origin */
    unsigned char *inside; /* [ncell] 1 when the cell centre is in the domain */
    /* per-frame accumulators (double: sums of up to 1e6 floats) */
    double *cnt, *sumz, *maxz, *sumph, *sumpz; /* [ncell] */
    double *xcnt, *xsum;                       /* [nx] */
    float *out[FIELDS_COUNT];
    size_t nslab, slab_count, slab_dropped;
    char err[256];
};

/* Each field's name and where sim.h5 keeps its series (docs/FORMAT.md):
 * grids and the strip under /observables, the slab under /particles/grains.
 * The one list of these paths: gransim's store and h5read take them here. */
typedef struct field_store {
    const char *name, *group, *value;
} field_store;
#define OBS(n)                                           \
    {                                                    \
        n, "/observables/" n, "/observables/" n "/value" \
    }
#define SLAB(n)                                                                      \
    {                                                                                \
        "slab/" n, "/particles/grains/slab/" n, "/particles/grains/slab/" n "/value" \
    }
static const field_store field_stores[FIELDS_COUNT] = {
    OBS("surface_height"), OBS("mean_height"), OBS("momentum_h"), OBS("momentum_z"),
    OBS("spacetime_px"),   SLAB("position"),   SLAB("velocity"),
};
#undef OBS
#undef SLAB

const char *fields_name(int which)
{
    return which >= 0 && which < FIELDS_COUNT ? field_stores[which].name : "?";
}

const char *fields_group(int which)
{
    return which >= 0 && which < FIELDS_COUNT ? field_stores[which].group : "?";
}

const char *fields_value_path(int which)
{
    return which >= 0 && which < FIELDS_COUNT ? field_stores[which].value : "?";
}

/* H5MD units (docs/FORMAT.md): sigma = grain diameter, tau = sqrt(sigma/g);
 * the momentum fields are per unit grain mass (m = 1), a velocity. */
static const char *const field_units[FIELDS_COUNT] = {
    "sigma", "sigma", "sigma tau-1", "sigma tau-1", "sigma tau-1", "sigma", "sigma tau-1",
};

const char *fields_unit(int which)
{
    return which >= 0 && which < FIELDS_COUNT ? field_units[which] : "";
}

#define F(w) (1u << (w))
#define P    FIELDS_FROM_POSITIONS
#define PV   (FIELDS_FROM_POSITIONS | FIELDS_FROM_VELOCITIES)
static const fields_view FIELDS_VIEWS[FIELDS_NVIEW] = {
    {FIELDS_VIEW_TOP, "top", F(FIELDS_SURFACE_HEIGHT), 0, P, P,
     "particle positions or the surface_height field"},
    {FIELDS_VIEW_HEIGHT, "height", F(FIELDS_MEAN_HEIGHT), 0, P, P,
     "particle positions or the mean_height field"},
    {FIELDS_VIEW_SIDE, "side", F(FIELDS_SLAB_POSITION) | F(FIELDS_SLAB_VELOCITY),
     F(FIELDS_SLAB_VELOCITY), P, PV, "particle positions"},
    {FIELDS_VIEW_MOMENTUM, "momentum", F(FIELDS_MOMENTUM_H) | F(FIELDS_MOMENTUM_Z), 0, PV, PV,
     "particle positions and velocities, or the momentum_h and momentum_z fields"},
    {FIELDS_VIEW_SPACETIME, "spacetime", F(FIELDS_SPACETIME_PX), 0, PV, PV,
     "particle positions and velocities, or the spacetime_px field"},
};
#undef F
#undef P
#undef PV

const fields_view *fields_view_at(int k)
{
    return k >= 0 && k < FIELDS_NVIEW ? &FIELDS_VIEWS[k] : NULL;
}

const fields_view *fields_view_of(int bit)
{
    for (int k = 0; k < FIELDS_NVIEW; k++)
        if (FIELDS_VIEWS[k].bit == bit)
            return &FIELDS_VIEWS[k];
    return NULL;
}

const fields_view *fields_view_named(const char *name)
{
    for (int k = 0; name && k < FIELDS_NVIEW; k++)
        if (!strcmp(FIELDS_VIEWS[k].name, name))
            return &FIELDS_VIEWS[k];
    return NULL;
}

const char *fields_view_name(int bit)
{
    const fields_view *r = fields_view_of(bit);
    return r ? r->name : "?";
}

const char *fields_error(const fields *f) { return f ? f->err : "no fields object"; }

static int check_geom(const layer_geom *g, int views, char *err, size_t errlen)
{
    if (g->dimension != 2 && g->dimension != 3) {
        snprintf(err, errlen, "fields: dimension %d, expected 2 or 3", g->dimension);
        return -1;
    }
    if (!(g->field_cell > 0.0) || !(g->lx >= g->field_cell) ||
        (g->dimension == 3 && !(g->ly >= g->field_cell))) {
        snprintf(err, errlen, "fields: box %g x %g with cell %g gives no grid", g->lx, g->ly,
                 g->field_cell);
        return -1;
    }
    if (views & ~FIELDS_VIEW_ALL) {
        snprintf(err, errlen, "fields: unknown view bits 0x%x", views);
        return -1;
    }
    return 0;
}

/* FORMAT.md: nx = round(Lx / cell), ny = round(Ly / cell); dimension 2 has one row at y = 0. */
static void set_grid(fields *f)
{
    const layer_geom *g = &f->g;
    f->nx = (size_t)lround(g->lx / g->field_cell);
    f->cx = g->lx / (double)f->nx;
    if (g->dimension == 2) {
        f->ny = 1;
        f->cy = g->field_cell;
        f->oy = -0.5 * g->field_cell;
    } else {
        f->ny = (size_t)lround(g->ly / g->field_cell);
        f->cy = g->ly / (double)f->ny;
        f->oy = g->cylinder ? -0.5 * g->ly : 0.0;
    }
    f->ox = g->cylinder ? -0.5 * g->lx : 0.0;
    f->ncell = f->nx * f->ny;
}

static void mark_inside(fields *f)
{
    double r = 0.5 * f->g.lx;
    for (size_t j = 0; j < f->ny; j++)
        for (size_t i = 0; i < f->nx; i++) {
            double x = f->ox + ((double)i + 0.5) * f->cx, y = f->oy + ((double)j + 0.5) * f->cy;
            f->inside[j * f->nx + i] = !f->g.cylinder || x * x + y * y <= r * r;
        }
}

/* Does one of the views in `views` store field w? (their rows say) */
static int fields_wanted(int views, int w)
{
    for (int k = 0; k < FIELDS_NVIEW; k++)
        if ((views & FIELDS_VIEWS[k].bit) && (FIELDS_VIEWS[k].fields & (1u << w)))
            return 1;
    return 0;
}

static int alloc_all(fields *f)
{
    size_t nc = f->ncell, nx = f->nx;
    f->inside = malloc(nc);
    f->cnt = calloc(nc, sizeof(double));
    f->sumz = calloc(nc, sizeof(double));
    f->maxz = calloc(nc, sizeof(double));
    f->sumph = calloc(nc, sizeof(double));
    f->sumpz = calloc(nc, sizeof(double));
    f->xcnt = calloc(nx, sizeof(double));
    f->xsum = calloc(nx, sizeof(double));
    if (!f->inside || !f->cnt || !f->sumz || !f->maxz || !f->sumph || !f->sumpz || !f->xcnt ||
        !f->xsum)
        return -1;
    for (int w = 0; w <= FIELDS_SPACETIME_PX; w++) {
        if (!fields_wanted(f->views, w))
            continue;
        f->out[w] = malloc((w == FIELDS_SPACETIME_PX ? nx : nc) * sizeof(float));
        if (!f->out[w])
            return -1;
    }
    return 0;
}

fields *fields_create(const layer_geom *g, size_t slab_max, int views, char *err, size_t errlen)
{
    if (!g || check_geom(g, views, err, errlen))
        return NULL;
    fields *f = calloc(1, sizeof *f);
    if (!f) {
        snprintf(err, errlen, "fields: out of memory");
        return NULL;
    }
    f->g = *g;
    f->slab_max = slab_max;
    f->views = views;
    set_grid(f);
    if (alloc_all(f)) {
        fields_destroy(f);
        snprintf(err, errlen, "fields: out of memory for a %zu x %zu grid", f->nx, f->ny);
        return NULL;
    }
    mark_inside(f);
    return f;
}

void fields_destroy(fields *f)
{
    if (!f)
        return;
    free(f->inside);
    free(f->cnt);
    free(f->sumz);
    free(f->maxz);
    free(f->sumph);
    free(f->sumpz);
    free(f->xcnt);
    free(f->xsum);
    for (int w = 0; w < FIELDS_COUNT; w++)
        free(f->out[w]);
    free(f);
}

static size_t bin_of(double v, double o, double c, size_t n)
{
    double k = floor((v - o) / c);
    if (k < 0.0)
        return 0; /* wrapped coordinates may sit on the edge by rounding */
    return k >= (double)n ? n - 1 : (size_t)k;
}

static void clear_acc(fields *f)
{
    memset(f->cnt, 0, f->ncell * sizeof(double));
    memset(f->sumz, 0, f->ncell * sizeof(double));
    memset(f->sumph, 0, f->ncell * sizeof(double));
    memset(f->sumpz, 0, f->ncell * sizeof(double));
    memset(f->xcnt, 0, f->nx * sizeof(double));
    memset(f->xsum, 0, f->nx * sizeof(double));
    for (size_t c = 0; c < f->ncell; c++)
        f->maxz[c] = -INFINITY;
}

static int finite3(const float *p) { return isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]); }

/* A grain in the band |y - c| < w/2 (every grain when w <= 0 or in 2D). */
static int in_band(const fields *f, const float *p, double c, double w)
{
    return w <= 0.0 || f->g.dimension == 2 || fabs((double)p[1] - c) < 0.5 * w;
}

/* The strip of the space-time plot: the paper's Fig. 11(b) is a cut along a
 * bubble's diameter, not an average over the whole box. */
static int in_strip(const fields *f, const float *p)
{
    return in_band(f, p, f->g.spacetime_y, f->g.spacetime_width);
}

/* One pass over the grains: column sums and maxima, x-bin sums. The
 * velocity sums (a sqrt per grain) only when a momentum or spacetime field
 * is asked for: the top and height views need the positions alone. */
static void accumulate(fields *f, size_t n, const float *pos, const float *vel)
{
    int is3 = f->g.dimension == 3;
    int sums_v =
        f->out[FIELDS_MOMENTUM_H] || f->out[FIELDS_MOMENTUM_Z] || f->out[FIELDS_SPACETIME_PX];
    for (size_t k = 0; k < n; k++) {
        const float *p = pos + 3 * k, *v = vel ? vel + 3 * k : NULL;
        if (!finite3(p) || (v && !finite3(v)))
            continue;
        size_t i = bin_of(p[0], f->ox, f->cx, f->nx);
        size_t j = is3 ? bin_of(p[1], f->oy, f->cy, f->ny) : 0;
        size_t c = j * f->nx + i;
        f->cnt[c] += 1.0;
        f->sumz[c] += p[2];
        if (p[2] + GRAIN_RADIUS > f->maxz[c])
            f->maxz[c] = p[2] + GRAIN_RADIUS;
        if (v && sums_v) {
            f->sumph[c] += sqrt((double)v[0] * v[0] + (double)v[1] * v[1]);
            f->sumpz[c] += v[2];
            if (in_strip(f, p)) {
                f->xcnt[i] += 1.0;
                f->xsum[i] += v[0];
            }
        }
    }
}

/* Column means relative to the plate (m = 1, so momentum = velocity). */
static void finish_grids(fields *f, double plate_z)
{
    for (size_t c = 0; c < f->ncell; c++) {
        double m = f->cnt[c];
        int ok = f->inside[c] && m > 0.0;
        if (f->out[FIELDS_SURFACE_HEIGHT])
            f->out[FIELDS_SURFACE_HEIGHT][c] = ok ? (float)(f->maxz[c] - plate_z) : NAN;
        if (f->out[FIELDS_MEAN_HEIGHT])
            f->out[FIELDS_MEAN_HEIGHT][c] = ok ? (float)(f->sumz[c] / m - plate_z) : NAN;
        if (f->out[FIELDS_MOMENTUM_H])
            f->out[FIELDS_MOMENTUM_H][c] = ok ? (float)(f->sumph[c] / m) : NAN;
        if (f->out[FIELDS_MOMENTUM_Z])
            f->out[FIELDS_MOMENTUM_Z][c] = ok ? (float)(f->sumpz[c] / m) : NAN;
    }
    if (f->out[FIELDS_SPACETIME_PX])
        for (size_t i = 0; i < f->nx; i++)
            f->out[FIELDS_SPACETIME_PX][i] =
                f->xcnt[i] > 0.0 ? (float)(f->xsum[i] / f->xcnt[i]) : NAN;
}

static int in_slab(const fields *f, const float *p)
{
    return in_band(f, p, f->g.slab_y, f->g.slab_width);
}

/* The slab arrays are sized at the first frame (FORMAT.md: 1.5 x its count). */
static int size_slab(fields *f, size_t n, const float *pos)
{
    size_t m = f->slab_max;
    if (m == 0) {
        size_t c = 0;
        for (size_t k = 0; k < n; k++)
            c += finite3(pos + 3 * k) && in_slab(f, pos + 3 * k);
        m = c + (c + 1) / 2;
        if (m == 0)
            m = 1;
    }
    f->out[FIELDS_SLAB_POSITION] = malloc(m * 3 * sizeof(float));
    f->out[FIELDS_SLAB_VELOCITY] = malloc(m * 3 * sizeof(float));
    if (!f->out[FIELDS_SLAB_POSITION] || !f->out[FIELDS_SLAB_VELOCITY]) {
        snprintf(f->err, sizeof f->err, "fields: out of memory for a slab of %zu grains", m);
        return -1;
    }
    f->nslab = m;
    return 0;
}

static int fill_slab(fields *f, size_t n, const float *pos, const float *vel)
{
    if (!f->nslab && size_slab(f, n, pos))
        return -1;
    float *sp = f->out[FIELDS_SLAB_POSITION], *sv = f->out[FIELDS_SLAB_VELOCITY];
    size_t c = 0, drop = 0;
    for (size_t k = 0; k < n; k++) {
        const float *p = pos + 3 * k;
        if (!finite3(p) || !in_slab(f, p))
            continue;
        if (c == f->nslab) {
            drop++;
            continue;
        }
        memcpy(sp + 3 * c, p, 3 * sizeof(float));
        for (int d = 0; d < 3; d++)
            sv[3 * c + d] = vel ? vel[3 * k + d] : NAN;
        c++;
    }
    for (size_t k = 3 * c; k < 3 * f->nslab; k++)
        sp[k] = sv[k] = NAN;
    f->slab_count = c;
    f->slab_dropped = drop;
    return 0;
}

int fields_compute(fields *f, size_t n, const float *pos, const float *vel, double plate_z)
{
    if (!f)
        return -1;
    f->err[0] = '\0';
    if (n > 0 && !pos) {
        snprintf(f->err, sizeof f->err, "fields: no positions given for %zu grains", n);
        return -1;
    }
    for (int k = 0; !vel && n > 0 && k < FIELDS_NVIEW; k++)
        if ((f->views & FIELDS_VIEWS[k].bit) && (FIELDS_VIEWS[k].from & FIELDS_FROM_VELOCITIES)) {
            snprintf(f->err, sizeof f->err, "fields: the %s view needs velocities",
                     FIELDS_VIEWS[k].name);
            return -1;
        }
    /* the column grids and x bins serve every view but side: a side-only
     * request skips their pass (a third of a 1e5-grain side frame's CPU) */
    if (f->views & ~FIELDS_VIEW_SIDE) {
        clear_acc(f);
        accumulate(f, n, pos, vel);
        finish_grids(f, plate_z);
    }
    if (f->views & FIELDS_VIEW_SIDE)
        return fill_slab(f, n, pos, vel);
    return 0;
}

const float *fields_get(const fields *f, int which, size_t dims[3])
{
    if (dims)
        dims[0] = dims[1] = dims[2] = 0;
    if (!f || which < 0 || which >= FIELDS_COUNT || !f->out[which])
        return NULL;
    if (dims) {
        if (which == FIELDS_SPACETIME_PX) {
            dims[0] = f->nx;
        } else if (which >= FIELDS_SLAB_POSITION) {
            dims[0] = f->nslab;
            dims[1] = 3;
        } else {
            dims[0] = f->ny;
            dims[1] = f->nx;
        }
    }
    return f->out[which];
}

void fields_grid(const fields *f, size_t *nx, size_t *ny, double cell[2], double origin[2])
{
    if (nx)
        *nx = f->nx;
    if (ny)
        *ny = f->ny;
    if (cell) {
        cell[0] = f->cx;
        cell[1] = f->cy;
    }
    if (origin) {
        origin[0] = f->ox;
        origin[1] = f->oy;
    }
}

size_t fields_slab_count(const fields *f) { return f ? f->slab_count : 0; }
size_t fields_slab_dropped(const fields *f) { return f ? f->slab_dropped : 0; }
