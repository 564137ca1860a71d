/* stat_file: sim.h5 for granstat (see stat_file.h), over engine/h5read. */
#include "stat_file.h"

#include "errmsg.h"
#include "h5read.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

struct sfile {
    h5r *r;
    sfile_info info;
    double *time, *cycle, *phase, *plate, *gamma, *plate_events;
};

/* What granstat needs beyond h5read's checks: the drive period, the depth
 * and the box (geom.lx, geom.ly become the box edges: stat_file.h). */
static int check_params(sfile *f, char *err, size_t errlen)
{
    const h5r_info *r = h5r_get_info(f->r);
    sfile_info *in = &f->info;
    if (isnan(r->geom.period) || isnan(r->geom.depth)) {
        errmsg(err, errlen,
               "%s: /parameters/drive period or /parameters/layer depth missing "
               "(not a gransim store?)",
               r->path);
        return -1;
    }
    if (isnan(r->edges[0])) {
        errmsg(err, errlen, "%s: /particles/grains/box/edges missing", r->path);
        return -1;
    }
    *in = (sfile_info){.geom = r->geom, .nframes = (int64_t)r->frames};
    in->geom.lx = r->edges[0];
    in->geom.ly = r->edges[1];
    if (!(in->geom.lx > 0) || !(in->geom.period > 0) || !(in->geom.depth > 0)) {
        errmsg(err, errlen, "%s: box edges, period or depth not positive", r->path);
        return -1;
    }
    const h5r_shape *pos = h5r_get_shape(f->r, H5R_POSITION);
    const h5r_shape *vel = h5r_get_shape(f->r, H5R_VELOCITY);
    in->n = pos ? (int64_t)pos->rows : 0;
    in->has_positions = pos != NULL;
    in->has_velocities = vel && pos && vel->rows == pos->rows;
    if (!(r->has & H5R_HAS_SCALAR(H5R_PLATE))) {
        errmsg(err, errlen, "%s: /observables/plate_position missing", r->path);
        return -1;
    }
    return 0;
}

/* The per-frame observables, whole: granstat selects frames by them. */
static int load_observables(sfile *f, char *err, size_t errlen)
{
    int64_t T = f->info.nframes;
    double **dst[] = {&f->time, &f->cycle, &f->phase, &f->plate, &f->gamma, &f->plate_events};
    for (size_t i = 0; i < sizeof dst / sizeof dst[0]; i++) {
        *dst[i] = calloc((size_t)T, sizeof(double));
        if (!*dst[i]) {
            errmsg(err, errlen, "%s: out of memory", sfile_path(f));
            return -1;
        }
    }
    if (!(h5r_get_info(f->r)->has & H5R_HAS_SCALAR(H5R_TIME))) {
        errmsg(err, errlen,
               "%s: no frame time (/particles/grains/position/time or "
               "/observables/plate_position/time)",
               sfile_path(f));
        return -1;
    }
    if (h5r_read_series(f->r, H5R_TIME, f->time, err, errlen) ||
        h5r_read_series(f->r, H5R_PLATE, f->plate, err, errlen) ||
        h5r_read_series(f->r, H5R_CYCLE, f->cycle, err, errlen) ||
        h5r_read_series(f->r, H5R_PHASE, f->phase, err, errlen) ||
        h5r_read_series(f->r, H5R_GAMMA, f->gamma, err, errlen))
        return -1;
    /* Files without phase or Gamma series: the phase of the cycle, the
     * scene's constant Gamma. */
    int has = h5r_get_info(f->r)->has;
    for (int64_t i = 0; i < T; i++) {
        if (!(has & H5R_HAS_SCALAR(H5R_PHASE)))
            f->phase[i] = f->cycle[i] - floor(f->cycle[i]);
        if (!(has & H5R_HAS_SCALAR(H5R_GAMMA)))
            f->gamma[i] = f->info.geom.gamma;
    }
    /* The event counters are not frame data: a short series is no series. */
    char ignored[256];
    if (!(has & H5R_HAS_SCALAR(H5R_PLATE_EVENTS)) ||
        h5r_read_series(f->r, H5R_PLATE_EVENTS, f->plate_events, ignored, sizeof ignored))
        for (int64_t i = 0; i < T; i++)
            f->plate_events[i] = NAN;
    return 0;
}

int sfile_open(const char *path, sfile **out, char *err, size_t errlen)
{
    *out = NULL;
    sfile *f = calloc(1, sizeof *f);
    if (!f) {
        errmsg(err, errlen, "%s: out of memory", path);
        return -1;
    }
    f->r = h5r_open(path, err, errlen);
    if (!f->r || check_params(f, err, errlen) || load_observables(f, err, errlen)) {
        sfile_close(f);
        return -1;
    }
    *out = f;
    return 0;
}

void sfile_close(sfile *f)
{
    if (!f)
        return;
    h5r_close(f->r);
    free(f->time);
    free(f->cycle);
    free(f->phase);
    free(f->plate);
    free(f->gamma);
    free(f->plate_events);
    free(f);
}

const sfile_info *sfile_get_info(const sfile *f) { return &f->info; }
const char *sfile_path(const sfile *f) { return h5r_get_info(f->r)->path; }
const double *sfile_time(const sfile *f) { return f->time; }
const double *sfile_cycle(const sfile *f) { return f->cycle; }
const double *sfile_phase(const sfile *f) { return f->phase; }
const double *sfile_plate(const sfile *f) { return f->plate; }
const double *sfile_gamma(const sfile *f) { return f->gamma; }
const double *sfile_plate_events(const sfile *f) { return f->plate_events; }

/* One frame [n][3] of a particle set. */
static int read_particles(sfile *f, int set, int has, const char *what, int64_t frame, float *buf,
                          char *err, size_t errlen)
{
    if (!has || frame < 0 || frame >= f->info.nframes) {
        errmsg(err, errlen, "%s: no %s at frame %lld", sfile_path(f), what, (long long)frame);
        return -1;
    }
    return h5r_read_frame(f->r, set, (size_t)frame, buf, err, errlen);
}

int sfile_read_positions(sfile *f, int64_t frame, float *xyz, char *err, size_t errlen)
{
    return read_particles(f, H5R_POSITION, f->info.has_positions, "/particles/grains/position",
                          frame, xyz, err, errlen);
}

int sfile_read_velocities(sfile *f, int64_t frame, float *v, char *err, size_t errlen)
{
    return read_particles(f, H5R_VELOCITY, f->info.has_velocities, "/particles/grains/velocity",
                          frame, v, err, errlen);
}

/* A [ny][nx] field: rank 3 (spacetime_px, rank 2, is not one). */
static const h5r_shape *grid_field(const sfile *f, const char *name)
{
    const h5r_shape *sh = h5r_get_shape(f->r, h5r_field_set(name));
    return sh && sh->rank == 3 ? sh : NULL;
}

int sfile_field_shape(const sfile *f, const char *name, int *nx, int *ny, double cell[2],
                      double origin[2])
{
    const h5r_shape *sh = grid_field(f, name);
    if (!sh)
        return 0;
    *nx = (int)sh->cols;
    *ny = (int)sh->rows;
    /* without the group's attributes: the grid spans the box from 0 */
    int c = isfinite(sh->cell[0]), o = isfinite(sh->origin[0]);
    if (cell) {
        cell[0] = c ? sh->cell[0] : f->info.geom.lx / (double)sh->cols;
        cell[1] = c ? sh->cell[1] : f->info.geom.ly / (double)sh->rows;
    }
    if (origin) {
        origin[0] = o ? sh->origin[0] : 0.0;
        origin[1] = o ? sh->origin[1] : 0.0;
    }
    return 1;
}

int sfile_read_field(sfile *f, const char *name, int64_t frame, float *buf, char *err,
                     size_t errlen)
{
    if (!grid_field(f, name) || frame < 0 || frame >= f->info.nframes) {
        errmsg(err, errlen, "%s: no /observables/%s at frame %lld", sfile_path(f), name,
               (long long)frame);
        return -1;
    }
    return h5r_read_frame(f->r, h5r_field_set(name), (size_t)frame, buf, err, errlen);
}

int64_t sfile_strobe(const sfile *f, double phase, int64_t *frames, int64_t *cycles, int64_t cap)
{
    int64_t T = f->info.nframes, m = 0;
    /* Frame spacing in cycles, from the first two frames (uniform by construction). */
    double dc = T > 1 ? f->cycle[1] - f->cycle[0] : 1.0;
    if (!(dc > 0))
        dc = 1.0;
    for (int64_t i = 0; i < T; i++) {
        double d = f->cycle[i] - phase;
        double c = floor(d + 0.5);
        double off = fabs(d - c);
        if (off > 0.5 * dc + 1e-9)
            continue;
        if (m > 0 && cycles[m - 1] == (int64_t)c) {
            /* Same cycle: keep the closer frame. */
            double prev = fabs(f->cycle[frames[m - 1]] - phase - c);
            if (off < prev)
                frames[m - 1] = i;
            continue;
        }
        if (m >= cap)
            break;
        frames[m] = i;
        cycles[m] = (int64_t)c;
        m++;
    }
    return m;
}
