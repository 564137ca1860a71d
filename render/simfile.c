/* simfile: sim.h5 for the renderer (see simfile.h), over engine/h5read. */
#include "simfile.h"

#include "h5read.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The SIMFILE_* bits are h5read's: a set's bit selects it, unchanged. */
_Static_assert(SIMFILE_POSITION == H5R_HAS_SET(H5R_POSITION) &&
                   SIMFILE_VELOCITY == H5R_HAS_SET(H5R_VELOCITY) &&
                   SIMFILE_SLAB == H5R_HAS_SET(H5R_SLAB_POSITION) &&
                   SIMFILE_SLAB_VELOCITY == H5R_HAS_SET(H5R_SLAB_VELOCITY) &&
                   SIMFILE_FIELD(0) == H5R_HAS_SET(H5R_FIELD0) &&
                   H5R_NSETS == H5R_FIELD0 + SIMFILE_NFIELDS,
               "simfile set bits follow h5read's sets");
_Static_assert(SIMFILE_PLATE == H5R_HAS_SCALAR(H5R_PLATE) &&
                   SIMFILE_PHASE == H5R_HAS_SCALAR(H5R_PHASE) &&
                   SIMFILE_CYCLE == H5R_HAS_SCALAR(H5R_CYCLE) &&
                   SIMFILE_GAMMA == H5R_HAS_SCALAR(H5R_GAMMA),
               "simfile scalar bits follow h5read's scalars");
#define SIMFILE_ALL_BITS ((SIMFILE_GAMMA << 1) - 1)

struct simfile {
    h5r *r;
    float *buf[H5R_NSETS]; /* one frame of each stored set */
    simfile_info info;
};

/* ---- opening */

/* The first stored grid field gives the grid; cell defaults to field_cell. */
static void read_grid(simfile *f)
{
    simfile_info *in = &f->info;
    for (int w = 0; w < FIELDS_SPACETIME_PX; w++) {
        const h5r_shape *sh = h5r_get_shape(f->r, H5R_FIELD0 + w);
        if (!sh)
            continue;
        in->ny = sh->cols == 1 ? 1 : sh->rows;
        in->nx = sh->cols == 1 ? sh->rows : sh->cols;
        int cell = isfinite(sh->cell[0]), org = isfinite(sh->origin[0]);
        in->cell[0] = cell ? sh->cell[0] : in->geom.field_cell;
        in->cell[1] = cell ? sh->cell[1] : in->geom.field_cell;
        in->origin[0] = org ? sh->origin[0] : 0.0;
        in->origin[1] = org ? sh->origin[1] : 0.0;
        return;
    }
}

static void read_strip(simfile *f)
{
    const h5r_shape *sh = h5r_get_shape(f->r, H5R_FIELD0 + FIELDS_SPACETIME_PX);
    if (!sh)
        return;
    f->info.st_nx = sh->rows * sh->cols;
    f->info.st_cell = sh->cell[0];
    f->info.st_origin = sh->origin[0];
}

/* Fill lx, ly from the field grid when neither parameters nor box say. */
static void fill_geometry(simfile *f)
{
    simfile_info *in = &f->info;
    layer_geom *g = &in->geom;
    if (in->nx > 0 && !(g->lx > 0))
        g->lx = in->cell[0] * (double)in->nx;
    if (in->nx > 0 && !(g->ly > 0))
        g->ly = in->cell[1] * (double)in->ny;
    if (in->st_nx > 0 && !(g->lx > 0) && in->st_cell > 0)
        g->lx = in->st_cell * (double)in->st_nx;
    if (in->st_nx > 0 && !(in->st_cell > 0))
        in->st_cell = g->lx / (double)in->st_nx;
    if (in->st_nx > 0 && !isfinite(in->st_origin))
        in->st_origin = g->cylinder ? -0.5 * g->lx : 0.0;
}

static void copy_info(simfile *f)
{
    const h5r_info *r = h5r_get_info(f->r);
    f->info = (simfile_info){.path = r->path,
                             .frames = r->frames,
                             .complete = r->complete,
                             .has = r->has & SIMFILE_ALL_BITS,
                             .n = r->n,
                             .nslab = r->nslab,
                             .geom = r->geom,
                             .particles = r->particles};
}

static int open_all(simfile *f, const char *path, char *err, size_t errlen)
{
    f->r = h5r_open(path, err, errlen);
    if (!f->r)
        return -1;
    /* h5read takes a /h5md group alone (granstat's test stores); the
     * renderer asks for the version attribute H5MD requires. */
    if (h5r_get_info(f->r)->h5md_version[0] == 0) {
        snprintf(err, errlen, "%s: not an H5MD file (no /h5md group with a version attribute)",
                 path);
        return -1;
    }
    copy_info(f);
    read_grid(f);
    read_strip(f);
    fill_geometry(f);
    for (int k = 0; k < H5R_NSETS; k++) {
        const h5r_shape *sh = h5r_get_shape(f->r, k);
        if (sh && !(f->buf[k] = malloc(sh->rows * sh->cols * sizeof(float)))) {
            snprintf(err, errlen, "%s: out of memory for %s", path, h5r_set_path(k));
            return -1;
        }
    }
    return 0;
}

simfile *simfile_open(const char *path, char *err, size_t errlen)
{
    simfile *f = calloc(1, sizeof *f);
    if (!f) {
        snprintf(err, errlen, "%s: out of memory", path);
        return NULL;
    }
    if (open_all(f, path, err, errlen)) {
        simfile_close(f);
        return NULL;
    }
    return f;
}

void simfile_close(simfile *f)
{
    if (!f)
        return;
    for (int k = 0; k < H5R_NSETS; k++)
        free(f->buf[k]);
    h5r_close(f->r);
    free(f);
}

const simfile_info *simfile_get_info(const simfile *f) { return &f->info; }

/* ---- reading */

static int read_scalars(simfile *f, size_t t, simfile_frame *fr, char *err, size_t errlen)
{
    /* in this order, so that a broken file reports what it always did */
    static const int which[] = {H5R_TIME, H5R_PLATE, H5R_PHASE, H5R_CYCLE, H5R_GAMMA};
    double v[H5R_NSCALARS];
    for (size_t i = 0; i < sizeof which / sizeof which[0]; i++)
        if (h5r_read_scalar(f->r, which[i], t, &v[which[i]], err, errlen))
            return -1;
    fr->time = v[H5R_TIME];
    fr->plate_z = f->info.has & SIMFILE_PLATE ? v[H5R_PLATE] : 0.0;
    fr->phase = v[H5R_PHASE];
    fr->gamma = v[H5R_GAMMA];
    fr->cycle = v[H5R_CYCLE];
    return 0;
}

static int read_arrays(simfile *f, size_t t, int what, simfile_frame *fr, char *err, size_t errlen)
{
    if ((what & SIMFILE_SLAB) && (f->info.has & SIMFILE_SLAB) &&
        h5r_slab_count(f->r, t, &fr->slab_n, err, errlen))
        return -1;
    for (int k = 0; k < H5R_NSETS; k++)
        if ((what & f->info.has & H5R_HAS_SET(k)) &&
            h5r_read_frame(f->r, k, t, f->buf[k], err, errlen))
            return -1;
    return 0;
}

int simfile_read(simfile *f, size_t t, int what, simfile_frame *fr, char *err, size_t errlen)
{
    memset(fr, 0, sizeof *fr);
    fr->index = t;
    if (read_scalars(f, t, fr, err, errlen) || read_arrays(f, t, what, fr, err, errlen))
        return -1;
    int got = what & f->info.has;
    fr->n = got & SIMFILE_POSITION ? f->info.n : 0;
    fr->pos = got & SIMFILE_POSITION ? f->buf[H5R_POSITION] : NULL;
    fr->vel = got & SIMFILE_VELOCITY ? f->buf[H5R_VELOCITY] : NULL;
    if (fr->vel && !fr->pos)
        fr->n = f->info.n;
    fr->slab_pos = got & SIMFILE_SLAB ? f->buf[H5R_SLAB_POSITION] : NULL;
    fr->slab_vel = got & SIMFILE_SLAB_VELOCITY ? f->buf[H5R_SLAB_VELOCITY] : NULL;
    for (int w = 0; w < SIMFILE_NFIELDS; w++)
        fr->field[w] = got & SIMFILE_FIELD(w) ? f->buf[H5R_FIELD0 + w] : NULL;
    return 0;
}

/* ---- what a view needs */

void simfile_describe(const simfile *f, char *out, size_t outlen)
{
    size_t len = 0;
    out[0] = '\0';
    for (int k = 0; k < H5R_NSETS; k++)
        if (f->info.has & H5R_HAS_SET(k) && len < outlen)
            len +=
                (size_t)snprintf(out + len, outlen - len, "%s%s", len ? ", " : "", h5r_set_name(k));
    if (!out[0])
        snprintf(out, outlen, "no particles and no view fields");
}

/* The SIMFILE_* bit of stored field w (fields.h FIELDS_*). */
static int stored_bit(int w)
{
    if (w <= FIELDS_SPACETIME_PX)
        return SIMFILE_FIELD(w);
    return w == FIELDS_SLAB_POSITION ? SIMFILE_SLAB : SIMFILE_SLAB_VELOCITY;
}

/* The stored fields of row r as SIMFILE_* bits: all of them, or the required ones. */
static int stored_bits(const fields_view *r, int required_only)
{
    int b = 0;
    for (int w = 0; w < FIELDS_COUNT; w++)
        if ((r->fields & (1u << w)) && !(required_only && (r->optional & (1u << w))))
            b |= stored_bit(w);
    return b;
}

int simfile_view_needs(const simfile *f, int view, char *err, size_t errlen)
{
    const fields_view *r = fields_view_of(view);
    if (!r) {
        snprintf(err, errlen, "unknown view %d", view);
        return 0;
    }
    int h = f->info.has;
    /* its own stored fields first (the small way), else full particles */
    int req = stored_bits(r, 1);
    if ((h & req) == req)
        return h & stored_bits(r, 0);
    int preq = SIMFILE_POSITION | (r->from & FIELDS_FROM_VELOCITIES ? SIMFILE_VELOCITY : 0);
    if ((h & preq) == preq)
        return h & (SIMFILE_POSITION | (r->uses & FIELDS_FROM_VELOCITIES ? SIMFILE_VELOCITY : 0));
    const char *need = r->needs;
    /* Name the scene keys that would have stored it: the view's own fields
     * are the small way, full particles the big one. */
    int vel = r->uses & FIELDS_FROM_VELOCITIES;
    char have[256];
    simfile_describe(f, have, sizeof have);
    snprintf(err, errlen,
             "view %s needs %s; %s stores only %s (run the scene with [output] views = %s, "
             "or store = positions%s)",
             r->name, need, f->info.path, have, r->name, vel ? ",velocities" : "");
    return 0;
}
