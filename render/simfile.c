/* simfile: sim.h5 reader (see simfile.h and docs/FORMAT.md). */
#include "simfile.h"

#include "h5store.h"

#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* One per-frame float dataset value[T][...]: a buffer for one frame. */
typedef struct fds {
    hid_t id;
    size_t rows, cols; /* frame shape: rows x cols floats (cols = 1 for 1-D) */
    hsize_t len;       /* frames in the file */
    float *buf;
} fds;

/* One per-frame scalar dataset value[T] (double). */
typedef struct sds {
    hid_t id;
    hsize_t len;
} sds;

enum { P_POS, P_VEL, P_SLABPOS, P_SLABVEL, P_FIELD0, P_COUNT = P_FIELD0 + SIMFILE_NFIELDS };
enum { S_TIME, S_PLATE, S_PHASE, S_CYCLE, S_GAMMA, S_COUNT };

struct simfile {
    char path[1024];
    hid_t file;
    fds p[P_COUNT];
    sds s[S_COUNT];
    hid_t slab_count; /* int32[T] */
    hsize_t slab_count_len;
    simfile_info info;
};

static const char *const pds_path[P_COUNT] = {
    "/particles/grains/position/value", "/particles/grains/velocity/value",
    "/particles/grains/slab/position/value", "/particles/grains/slab/velocity/value",
    "/observables/surface_height/value", "/observables/mean_height/value",
    "/observables/momentum_h/value", "/observables/momentum_z/value",
    "/observables/spacetime_px/value"};
static const char *const pds_name[P_COUNT] = {
    "positions", "velocities", "slab", "slab velocities", "surface_height",
    "mean_height", "momentum_h", "momentum_z", "spacetime_px"};
static const int pds_bit[P_COUNT] = {
    SIMFILE_POSITION, SIMFILE_VELOCITY, SIMFILE_SLAB, SIMFILE_SLAB_VELOCITY,
    SIMFILE_SURFACE_HEIGHT, SIMFILE_MEAN_HEIGHT, SIMFILE_MOMENTUM_H, SIMFILE_MOMENTUM_Z,
    SIMFILE_SPACETIME_PX};
static const char *const sds_path[S_COUNT] = {
    NULL, "/observables/plate_position/value", "/observables/phase/value",
    "/observables/cycle/value", "/observables/gamma/value"};
static const int sds_bit[S_COUNT] = {0, SIMFILE_PLATE, SIMFILE_PHASE, SIMFILE_CYCLE,
                                     SIMFILE_GAMMA};

/* ---- HDF5 helpers. The library prints its error stack by default; the
 * reader reports its own messages, so printing is off during each call and
 * the caller's setting is restored afterwards. */

typedef struct quiet {
    H5E_auto2_t fn;
    void *data;
} quiet;

static quiet quiet_begin(void)
{
    quiet q = {NULL, NULL};
    H5Eget_auto2(H5E_DEFAULT, &q.fn, &q.data);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    return q;
}

static void quiet_end(quiet q) { H5Eset_auto2(H5E_DEFAULT, q.fn, q.data); }

/* H5Lexists on every component, since it fails on a missing parent. */
static int path_exists(hid_t loc, const char *path)
{
    char buf[512];
    snprintf(buf, sizeof buf, "%s", path);
    for (char *p = buf + 1;; p++) {
        if (*p == '/' || *p == '\0') {
            char c = *p;
            *p = '\0';
            if (H5Lexists(loc, buf, H5P_DEFAULT) <= 0)
                return 0;
            if (!c)
                return 1;
            *p = c;
        }
    }
}

static double attr_double(hid_t loc, const char *obj, const char *name, double def)
{
    if (!path_exists(loc, obj) || H5Aexists_by_name(loc, obj, name, H5P_DEFAULT) <= 0)
        return def;
    hid_t a = H5Aopen_by_name(loc, obj, name, H5P_DEFAULT, H5P_DEFAULT);
    double v = def;
    hid_t t = a >= 0 ? H5Aget_type(a) : -1;
    H5T_class_t cl = t >= 0 ? H5Tget_class(t) : H5T_NO_CLASS;
    if ((cl == H5T_FLOAT || cl == H5T_INTEGER) && H5Aread(a, H5T_NATIVE_DOUBLE, &v) < 0)
        v = def;
    if (t >= 0)
        H5Tclose(t);
    if (a >= 0)
        H5Aclose(a);
    return v;
}

/* String attribute, fixed or variable length; "" when absent. */
static void attr_string(hid_t loc, const char *obj, const char *name, char *out, size_t outlen)
{
    out[0] = '\0';
    if (!path_exists(loc, obj) || H5Aexists_by_name(loc, obj, name, H5P_DEFAULT) <= 0)
        return;
    hid_t a = H5Aopen_by_name(loc, obj, name, H5P_DEFAULT, H5P_DEFAULT);
    hid_t t = a >= 0 ? H5Aget_type(a) : -1;
    if (t >= 0 && H5Tget_class(t) == H5T_STRING) {
        hid_t mt = H5Tcopy(H5T_C_S1);
        if (H5Tis_variable_str(t) > 0) {
            char *s = NULL;
            H5Tset_size(mt, H5T_VARIABLE);
            if (H5Aread(a, mt, &s) >= 0 && s) {
                snprintf(out, outlen, "%s", s);
                H5free_memory(s);
            }
        } else {
            size_t n = H5Tget_size(t);
            char *s = calloc(n + 1, 1);
            H5Tset_size(mt, n + 1);
            if (s && H5Aread(a, mt, s) >= 0)
                snprintf(out, outlen, "%s", s);
            free(s);
        }
        H5Tclose(mt);
    }
    if (t >= 0)
        H5Tclose(t);
    if (a >= 0)
        H5Aclose(a);
}

/* ---- opening */

static int open_fds(simfile *f, int k, char *err, size_t errlen)
{
    fds *d = &f->p[k];
    d->id = -1;
    if (!path_exists(f->file, pds_path[k]))
        return 0;
    d->id = H5Dopen2(f->file, pds_path[k], H5P_DEFAULT);
    hid_t sp = d->id >= 0 ? H5Dget_space(d->id) : -1;
    int rank = sp >= 0 ? H5Sget_simple_extent_ndims(sp) : -1;
    hsize_t dims[4] = {0, 0, 0, 0};
    if (rank >= 2 && rank <= 4)
        H5Sget_simple_extent_dims(sp, dims, NULL);
    if (sp >= 0)
        H5Sclose(sp);
    if (d->id < 0 || rank < 2 || rank > 3) {
        snprintf(err, errlen, "%s: %s is not a [T][...] array (rank %d)", f->path, pds_path[k],
                 rank);
        return -1;
    }
    d->len = dims[0];
    d->rows = (size_t)dims[1];
    d->cols = rank == 3 ? (size_t)dims[2] : 1;
    if ((k < P_FIELD0 && d->cols != 3) || d->rows * d->cols == 0) {
        snprintf(err, errlen, "%s: %s has frame shape %zu x %zu, expected [n][3]", f->path,
                 pds_path[k], d->rows, d->cols);
        return -1;
    }
    d->buf = malloc(d->rows * d->cols * sizeof(float));
    if (!d->buf) {
        snprintf(err, errlen, "%s: out of memory for %s", f->path, pds_path[k]);
        return -1;
    }
    f->info.has |= pds_bit[k];
    return 0;
}

static hid_t open_1d(simfile *f, const char *path, hsize_t *len)
{
    *len = 0;
    if (!path_exists(f->file, path))
        return -1;
    hid_t id = H5Dopen2(f->file, path, H5P_DEFAULT);
    hid_t sp = id >= 0 ? H5Dget_space(id) : -1;
    if (sp >= 0 && H5Sget_simple_extent_ndims(sp) == 1)
        H5Sget_simple_extent_dims(sp, len, NULL);
    else if (id >= 0) {
        H5Dclose(id);
        id = -1;
    }
    if (sp >= 0)
        H5Sclose(sp);
    return id;
}

/* The frame time comes from the first group that has one. */
static const char *time_path(simfile *f)
{
    static const char *const cand[] = {
        "/particles/grains/position/time", "/observables/plate_position/time",
        "/particles/grains/slab/position/time", "/observables/surface_height/time",
        "/observables/mean_height/time", "/observables/momentum_h/time",
        "/observables/spacetime_px/time"};
    for (size_t k = 0; k < sizeof cand / sizeof cand[0]; k++)
        if (path_exists(f->file, cand[k]))
            return cand[k];
    return NULL;
}

static int open_scalars(simfile *f)
{
    for (int k = 0; k < S_COUNT; k++) {
        const char *p = k == S_TIME ? time_path(f) : sds_path[k];
        f->s[k].id = p ? open_1d(f, p, &f->s[k].len) : -1;
        if (f->s[k].id >= 0)
            f->info.has |= sds_bit[k];
    }
    f->slab_count = open_1d(f, "/particles/grains/slab/count/value", &f->slab_count_len);
    return 0;
}

static int check_h5md(simfile *f, char *err, size_t errlen)
{
    int ver[2] = {0, 0};
    if (!path_exists(f->file, "/h5md") ||
        H5Aexists_by_name(f->file, "/h5md", "version", H5P_DEFAULT) <= 0) {
        snprintf(err, errlen, "%s: not an H5MD file (no /h5md group with a version attribute)",
                 f->path);
        return -1;
    }
    hid_t a = H5Aopen_by_name(f->file, "/h5md", "version", H5P_DEFAULT, H5P_DEFAULT);
    herr_t rc = a >= 0 ? H5Aread(a, H5T_NATIVE_INT, ver) : -1;
    if (a >= 0)
        H5Aclose(a);
    if (rc < 0 || ver[0] != 1) {
        snprintf(err, errlen, "%s: H5MD version %d.%d, this reader knows 1.x", f->path, ver[0],
                 ver[1]);
        return -1;
    }
    return 0;
}

/* Frame count = the shortest per-frame dataset (a killed run may have
 * extended one dataset of its last, incomplete frame). */
static size_t count_frames(const simfile *f)
{
    hsize_t t = (hsize_t)-1;
    for (int k = 0; k < P_COUNT; k++)
        if (f->p[k].id >= 0 && f->p[k].len < t)
            t = f->p[k].len;
    for (int k = 0; k < S_COUNT; k++)
        if (f->s[k].id >= 0 && f->s[k].len < t)
            t = f->s[k].len;
    if (f->slab_count >= 0 && f->slab_count_len < t)
        t = f->slab_count_len;
    return t == (hsize_t)-1 ? 0 : (size_t)t;
}

static void read_grid(simfile *f)
{
    simfile_info *in = &f->info;
    for (int w = 0; w < FIELDS_SPACETIME_PX; w++) {
        const fds *d = &f->p[P_FIELD0 + w];
        if (d->id < 0)
            continue;
        char grp[64];
        snprintf(grp, sizeof grp, "/observables/%s", fields_name(w));
        in->ny = d->cols == 1 ? 1 : d->rows;
        in->nx = d->cols == 1 ? d->rows : d->cols;
        double cell[2] = {in->field_cell, in->field_cell}, org[2] = {0, 0};
        hid_t g = H5Oopen(f->file, grp, H5P_DEFAULT);
        if (g >= 0) {
            if (H5Aexists(g, "cell") > 0) {
                hid_t a = H5Aopen(g, "cell", H5P_DEFAULT);
                H5Aread(a, H5T_NATIVE_DOUBLE, cell);
                H5Aclose(a);
            }
            if (H5Aexists(g, "origin") > 0) {
                hid_t a = H5Aopen(g, "origin", H5P_DEFAULT);
                H5Aread(a, H5T_NATIVE_DOUBLE, org);
                H5Aclose(a);
            }
            H5Oclose(g);
        }
        memcpy(in->cell, cell, sizeof cell);
        memcpy(in->origin, org, sizeof org);
        return;
    }
}

static void read_strip(simfile *f)
{
    simfile_info *in = &f->info;
    const fds *d = &f->p[P_FIELD0 + FIELDS_SPACETIME_PX];
    if (d->id < 0)
        return;
    in->st_nx = d->rows * d->cols;
    double cell[2] = {NAN, NAN}, org[2] = {NAN, NAN};
    hid_t g = H5Oopen(f->file, "/observables/spacetime_px", H5P_DEFAULT);
    if (g >= 0) {
        if (H5Aexists(g, "cell") > 0) {
            hid_t a = H5Aopen(g, "cell", H5P_DEFAULT);
            H5Aread(a, H5T_NATIVE_DOUBLE, cell);
            H5Aclose(a);
        }
        if (H5Aexists(g, "origin") > 0) {
            hid_t a = H5Aopen(g, "origin", H5P_DEFAULT);
            H5Aread(a, H5T_NATIVE_DOUBLE, org);
            H5Aclose(a);
        }
        H5Oclose(g);
    }
    in->st_cell = cell[0];
    in->st_origin = org[0];
}

/* Geometry and drive from /parameters, the box, or the field grid. */
static void read_params(simfile *f)
{
    simfile_info *in = &f->info;
    hid_t h = f->file;
    double edges[3] = {NAN, NAN, NAN};
    if (path_exists(h, "/particles/grains/box/edges")) {
        hid_t d = H5Dopen2(h, "/particles/grains/box/edges", H5P_DEFAULT);
        if (d < 0 || H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, edges) < 0)
            edges[0] = edges[1] = edges[2] = NAN;
        if (d >= 0)
            H5Dclose(d);
    }
    char geom[64];
    attr_string(h, "/parameters/layer", "geometry", geom, sizeof geom);
    in->cylinder = !strcmp(geom, "cylinder") ||
                   (!geom[0] && edges[2] == 0.0 && edges[0] == edges[1]);
    in->dimension = (int)attr_double(h, "/parameters/layer", "dimension",
                                     attr_double(h, "/particles/grains/box", "dimension", 3));
    double d = attr_double(h, "/parameters/layer", "diameter", NAN);
    in->lx = in->cylinder && d > 0 ? d : attr_double(h, "/parameters/layer", "lx", edges[0]);
    in->ly = in->cylinder && d > 0 ? d : attr_double(h, "/parameters/layer", "ly", edges[1]);
    in->field_cell = attr_double(h, "/parameters/output", "field_cell", 1.0);
    in->slab_y = attr_double(h, "/parameters/output", "slab_y", 0.0);
    in->slab_width = attr_double(h, "/parameters/output", "slab_width", 1e9);
    in->gamma = attr_double(h, "/parameters/drive", "gamma", NAN);
    in->fstar = attr_double(h, "/parameters/drive", "fstar", NAN);
    in->period = attr_double(h, "/parameters/drive", "period", NAN);
    in->depth = attr_double(h, "/parameters/layer", "depth", NAN);
    /* Grain count: the arrays' own length when the file has them (it is what
     * is drawn), else particles_actual, the count gransim created. The
     * `particles` attribute is the scene key, a count only in hardsphere
     * scenes (elsewhere it holds its default, 4000), so it is the last resort
     * there alone. */
    double na = attr_double(h, "/parameters/layer", "particles_actual", NAN);
    double np = !strcmp(geom, "hardsphere")
                    ? attr_double(h, "/parameters/layer", "particles", NAN) : NAN;
    in->particles = in->n > 0 ? in->n : na > 0 ? (size_t)na : np > 0 ? (size_t)np : 0;
    char st[32];
    attr_string(h, "/", "status", st, sizeof st);
    in->complete = !strcmp(st, "complete");
}

/* Fill lx, ly from the field grid when neither parameters nor box say. */
static void fill_geometry(simfile *f)
{
    simfile_info *in = &f->info;
    if (in->nx > 0 && !(in->lx > 0))
        in->lx = in->cell[0] * (double)in->nx;
    if (in->nx > 0 && !(in->ly > 0))
        in->ly = in->cell[1] * (double)in->ny;
    if (in->dimension != 2 && in->dimension != 3)
        in->dimension = 3;
    if (in->st_nx > 0 && !(in->lx > 0) && in->st_cell > 0)
        in->lx = in->st_cell * (double)in->st_nx;
    if (in->st_nx > 0 && !(in->st_cell > 0))
        in->st_cell = in->lx / (double)in->st_nx;
    if (in->st_nx > 0 && !isfinite(in->st_origin))
        in->st_origin = in->cylinder ? -0.5 * in->lx : 0.0;
}

static int open_all(simfile *f, char *err, size_t errlen)
{
    struct stat sb;
    if (stat(f->path, &sb) != 0) {
        snprintf(err, errlen, "%s: no such file", f->path);
        return -1;
    }
#if H5_VERSION_GE(1, 12, 0)
    htri_t is = H5Fis_accessible(f->path, H5P_DEFAULT);
#else
    htri_t is = H5Fis_hdf5(f->path);
#endif
    if (is <= 0) {
        snprintf(err, errlen, "%s: not an HDF5 file", f->path);
        return -1;
    }
    f->file = H5Fopen(f->path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f->file < 0) {
        snprintf(err, errlen, "%s: cannot open as HDF5 (truncated or damaged file)", f->path);
        return -1;
    }
    if (check_h5md(f, err, errlen))
        return -1;
    for (int k = 0; k < P_COUNT; k++)
        if (open_fds(f, k, err, errlen))
            return -1;
    open_scalars(f);
    f->info.n = f->p[P_POS].id >= 0 ? f->p[P_POS].rows : 0;
    f->info.nslab = f->p[P_SLABPOS].id >= 0 ? f->p[P_SLABPOS].rows : 0;
    read_params(f);
    read_grid(f);
    read_strip(f);
    fill_geometry(f);
    f->info.frames = count_frames(f);
    if (f->info.frames == 0) {
        snprintf(err, errlen, "%s: holds no complete frame", f->path);
        return -1;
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
    snprintf(f->path, sizeof f->path, "%s", path);
    f->info.path = f->path;
    f->file = f->slab_count = -1;
    for (int k = 0; k < P_COUNT; k++)
        f->p[k].id = -1;
    for (int k = 0; k < S_COUNT; k++)
        f->s[k].id = -1;
    quiet q = quiet_begin();
    int rc = open_all(f, err, errlen);
    quiet_end(q);
    if (rc) {
        simfile_close(f);
        return NULL;
    }
    return f;
}

void simfile_close(simfile *f)
{
    if (!f)
        return;
    quiet q = quiet_begin();
    for (int k = 0; k < P_COUNT; k++) {
        if (f->p[k].id >= 0)
            H5Dclose(f->p[k].id);
        free(f->p[k].buf);
    }
    for (int k = 0; k < S_COUNT; k++)
        if (f->s[k].id >= 0)
            H5Dclose(f->s[k].id);
    if (f->slab_count >= 0)
        H5Dclose(f->slab_count);
    if (f->file >= 0)
        H5Fclose(f->file);
    quiet_end(q);
    free(f);
}

const simfile_info *simfile_get_info(const simfile *f) { return &f->info; }

/* ---- reading */

/* Element t of a 1-D dataset, converted to `mtype`. */
static herr_t read_elem(hid_t id, size_t t, hid_t mtype, void *out)
{
    hid_t fs = H5Dget_space(id);
    hsize_t start = t, count = 1;
    hid_t ms = H5Screate_simple(1, &count, NULL);
    herr_t rc = H5Sselect_hyperslab(fs, H5S_SELECT_SET, &start, NULL, &count, NULL);
    if (rc >= 0)
        rc = H5Dread(id, mtype, ms, fs, H5P_DEFAULT, out);
    H5Sclose(ms);
    H5Sclose(fs);
    return rc;
}

/* Frame t of a [T][rows][cols] float dataset into its buffer. */
static herr_t read_frame(fds *d, size_t t)
{
    hid_t fs = H5Dget_space(d->id);
    /* count has 3 entries; HDF5 reads only the dataset's rank of them */
    hsize_t start[3] = {t, 0, 0}, count[3] = {1, d->rows, d->cols};
    hsize_t mcount = (hsize_t)(d->rows * d->cols);
    hid_t ms = H5Screate_simple(1, &mcount, NULL);
    herr_t rc = H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, count, NULL);
    if (rc >= 0)
        rc = H5Dread(d->id, H5T_NATIVE_FLOAT, ms, fs, H5P_DEFAULT, d->buf);
    if (rc >= 0) /* empty cells of fields stored with [output] field_digits */
        h5s_empty_to_nan(d->buf, (size_t)mcount);
    H5Sclose(ms);
    H5Sclose(fs);
    return rc;
}

static int read_scalars(simfile *f, size_t t, simfile_frame *fr, char *err, size_t errlen)
{
    double v[S_COUNT];
    for (int k = 0; k < S_COUNT; k++) {
        v[k] = NAN;
        if (f->s[k].id < 0)
            continue;
        if (read_elem(f->s[k].id, t, H5T_NATIVE_DOUBLE, &v[k]) < 0) {
            snprintf(err, errlen, "%s: frame %zu: cannot read %s (file truncated?)", f->path, t,
                     k == S_TIME ? "the frame time" : sds_path[k]);
            return -1;
        }
        if (!isfinite(v[k])) {
            snprintf(err, errlen, "%s: frame %zu: %s is %g", f->path, t,
                     k == S_TIME ? "the frame time" : sds_path[k], v[k]);
            return -1;
        }
    }
    fr->time = v[S_TIME];
    fr->plate_z = f->s[S_PLATE].id >= 0 ? v[S_PLATE] : 0.0;
    fr->phase = v[S_PHASE];
    fr->gamma = v[S_GAMMA];
    fr->cycle = v[S_CYCLE];
    if (isnan(fr->cycle) && f->info.period > 0 && isfinite(fr->time))
        fr->cycle = fr->time / f->info.period;
    return 0;
}

/* Particle arrays must be finite in their first `rows` rows (slab: the count). */
static int check_finite(const simfile *f, size_t t, int k, size_t rows, char *err,
                        size_t errlen)
{
    const float *b = f->p[k].buf;
    for (size_t i = 0; i < 3 * rows; i++)
        if (!isfinite(b[i])) {
            snprintf(err, errlen, "%s: frame %zu: %s holds %s (grain %zu)", f->path, t,
                     pds_path[k], isnan(b[i]) ? "NaN" : "inf", i / 3);
            return -1;
        }
    return 0;
}

static int read_slab_count(simfile *f, size_t t, size_t *n, char *err, size_t errlen)
{
    int c = (int)f->info.nslab;
    if (f->slab_count >= 0 && read_elem(f->slab_count, t, H5T_NATIVE_INT, &c) < 0) {
        snprintf(err, errlen, "%s: frame %zu: cannot read the slab count", f->path, t);
        return -1;
    }
    if (c < 0 || (size_t)c > f->info.nslab) {
        snprintf(err, errlen, "%s: frame %zu: slab count %d outside 0..%zu", f->path, t, c,
                 f->info.nslab);
        return -1;
    }
    *n = (size_t)c;
    return 0;
}

static int read_arrays(simfile *f, size_t t, int what, simfile_frame *fr, char *err,
                       size_t errlen)
{
    if ((what & SIMFILE_SLAB) && f->p[P_SLABPOS].id >= 0 &&
        read_slab_count(f, t, &fr->slab_n, err, errlen))
        return -1;
    for (int k = 0; k < P_COUNT; k++) {
        if (f->p[k].id < 0 || !(what & pds_bit[k]))
            continue;
        if (read_frame(&f->p[k], t) < 0) {
            snprintf(err, errlen, "%s: frame %zu: cannot read %s (file truncated?)", f->path, t,
                     pds_path[k]);
            return -1;
        }
        size_t rows = k == P_POS || k == P_VEL ? f->p[k].rows : fr->slab_n;
        if (k < P_FIELD0 && check_finite(f, t, k, rows, err, errlen))
            return -1;
    }
    return 0;
}

int simfile_read(simfile *f, size_t t, int what, simfile_frame *fr, char *err, size_t errlen)
{
    memset(fr, 0, sizeof *fr);
    if (t >= f->info.frames) {
        snprintf(err, errlen, "%s: frame %zu out of range (%zu frames)", f->path, t,
                 f->info.frames);
        return -1;
    }
    fr->index = t;
    quiet q = quiet_begin();
    int rc = read_scalars(f, t, fr, err, errlen);
    if (!rc)
        rc = read_arrays(f, t, what, fr, err, errlen);
    quiet_end(q);
    if (rc)
        return -1;
    int got = what & f->info.has;
    fr->n = got & SIMFILE_POSITION ? f->info.n : 0;
    fr->pos = got & SIMFILE_POSITION ? f->p[P_POS].buf : NULL;
    fr->vel = got & SIMFILE_VELOCITY ? f->p[P_VEL].buf : NULL;
    if (fr->vel && !fr->pos)
        fr->n = f->info.n;
    fr->slab_pos = got & SIMFILE_SLAB ? f->p[P_SLABPOS].buf : NULL;
    fr->slab_vel = got & SIMFILE_SLAB_VELOCITY ? f->p[P_SLABVEL].buf : NULL;
    for (int w = 0; w < SIMFILE_NFIELDS; w++)
        fr->field[w] = got & SIMFILE_FIELD(w) ? f->p[P_FIELD0 + w].buf : NULL;
    return 0;
}

/* ---- what a view needs */

void simfile_describe(const simfile *f, char *out, size_t outlen)
{
    size_t len = 0;
    out[0] = '\0';
    for (int k = 0; k < P_COUNT; k++)
        if (f->info.has & pds_bit[k] && len < outlen)
            len += (size_t)snprintf(out + len, outlen - len, "%s%s", len ? ", " : "",
                                    pds_name[k]);
    if (!out[0])
        snprintf(out, outlen, "no particles and no view fields");
}

static const char *view_name(int view)
{
    switch (view) {
    case FIELDS_VIEW_TOP: return "top";
    case FIELDS_VIEW_HEIGHT: return "height";
    case FIELDS_VIEW_SIDE: return "side";
    case FIELDS_VIEW_MOMENTUM: return "momentum";
    case FIELDS_VIEW_SPACETIME: return "spacetime";
    default: return "?";
    }
}

int simfile_view_needs(const simfile *f, int view, char *err, size_t errlen)
{
    int h = f->info.has, pv = SIMFILE_POSITION | SIMFILE_VELOCITY;
    const char *need = "";
    switch (view) {
    case FIELDS_VIEW_TOP:
        if (h & SIMFILE_SURFACE_HEIGHT)
            return SIMFILE_SURFACE_HEIGHT;
        need = "particle positions or the surface_height field";
        if (h & SIMFILE_POSITION)
            return SIMFILE_POSITION;
        break;
    case FIELDS_VIEW_HEIGHT:
        if (h & SIMFILE_MEAN_HEIGHT)
            return SIMFILE_MEAN_HEIGHT;
        need = "particle positions or the mean_height field";
        if (h & SIMFILE_POSITION)
            return SIMFILE_POSITION;
        break;
    case FIELDS_VIEW_SIDE:
        if (h & SIMFILE_SLAB)
            return h & (SIMFILE_SLAB | SIMFILE_SLAB_VELOCITY);
        need = "particle positions";
        if (h & SIMFILE_POSITION)
            return h & pv;
        break;
    case FIELDS_VIEW_MOMENTUM:
        if ((h & SIMFILE_MOMENTUM_H) && (h & SIMFILE_MOMENTUM_Z))
            return SIMFILE_MOMENTUM_H | SIMFILE_MOMENTUM_Z;
        need = "particle positions and velocities, or the momentum_h and momentum_z fields";
        if ((h & pv) == pv)
            return pv;
        break;
    case FIELDS_VIEW_SPACETIME:
        if (h & SIMFILE_SPACETIME_PX)
            return SIMFILE_SPACETIME_PX;
        need = "particle positions and velocities, or the spacetime_px field";
        if ((h & pv) == pv)
            return pv;
        break;
    default:
        snprintf(err, errlen, "unknown view %d", view);
        return 0;
    }
    /* Name the scene keys that would have stored it: the view's own fields
     * are the small way, full particles the big one. */
    int vel = view != FIELDS_VIEW_TOP && view != FIELDS_VIEW_HEIGHT;
    char have[256];
    simfile_describe(f, have, sizeof have);
    snprintf(err, errlen,
             "view %s needs %s; %s stores only %s (run the scene with [output] views = %s, "
             "or store = positions%s)",
             view_name(view), need, f->path, have, view_name(view), vel ? ",velocities" : "");
    return 0;
}
