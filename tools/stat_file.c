/* stat_file: read-only access to sim.h5 for granstat (see stat_file.h). */
#include "stat_file.h"

#include "h5store.h"

#include <hdf5.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct sfile {
    char path[1024];
    hid_t file;
    hid_t pos, vel;          /* value datasets, or -1 */
    sfile_info info;
    double *time, *cycle, *phase, *plate, *gamma, *plate_events;
};

static void fail(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    if (err && errlen) vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}

static int exists(hid_t loc, const char *path)
{
    /* H5Lexists on "a/b/c" fails when "a/b" is missing: walk the components. */
    char buf[512];
    snprintf(buf, sizeof buf, "%s", path);
    for (char *p = buf + 1; ; p++) {
        if (*p == '/' || *p == 0) {
            char c = *p;
            *p = 0;
            if (H5Lexists(loc, buf, H5P_DEFAULT) <= 0) return 0;
            if (c == 0) return 1;
            *p = c;
        }
    }
}

/* Number of rows (axis 0) of a dataset, -1 if absent. */
static int64_t rows(hid_t file, const char *path)
{
    if (!exists(file, path)) return -1;
    hid_t d = H5Dopen2(file, path, H5P_DEFAULT);
    if (d < 0) return -1;
    hid_t s = H5Dget_space(d);
    hsize_t dims[4] = {0};
    int nd = H5Sget_simple_extent_dims(s, dims, NULL);
    H5Sclose(s);
    H5Dclose(d);
    return nd >= 1 ? (int64_t)dims[0] : -1;
}

/* First `count` values of a 1-D dataset as double; 0 or -1. */
static int read_1d(hid_t file, const char *path, double *out, int64_t count)
{
    hid_t d = H5Dopen2(file, path, H5P_DEFAULT);
    if (d < 0) return -1;
    hid_t fs = H5Dget_space(d);
    hsize_t start = 0, cnt = (hsize_t)count;
    H5Sselect_hyperslab(fs, H5S_SELECT_SET, &start, NULL, &cnt, NULL);
    hid_t ms = H5Screate_simple(1, &cnt, NULL);
    herr_t r = H5Dread(d, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, out);
    H5Sclose(ms);
    H5Sclose(fs);
    H5Dclose(d);
    return r < 0 ? -1 : 0;
}

static int attr_double(hid_t file, const char *group, const char *name, double *out)
{
    if (!exists(file, group) || H5Aexists_by_name(file, group, name, H5P_DEFAULT) <= 0)
        return -1;
    hid_t a = H5Aopen_by_name(file, group, name, H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0) return -1;
    hid_t t = H5Aget_type(a);
    int ok = H5Tget_class(t) == H5T_FLOAT || H5Tget_class(t) == H5T_INTEGER;
    herr_t r = ok ? H5Aread(a, H5T_NATIVE_DOUBLE, out) : -1;
    H5Tclose(t);
    H5Aclose(a);
    return r < 0 ? -1 : 0;
}

static int attr_string(hid_t file, const char *group, const char *name, char *out,
                       size_t outlen)
{
    out[0] = 0;
    if (!exists(file, group) || H5Aexists_by_name(file, group, name, H5P_DEFAULT) <= 0)
        return -1;
    hid_t a = H5Aopen_by_name(file, group, name, H5P_DEFAULT, H5P_DEFAULT);
    hid_t t = H5Aget_type(a);
    int r = -1;
    if (H5Tget_class(t) == H5T_STRING) {
        if (H5Tis_variable_str(t) > 0) {
            char *s = NULL;
            hid_t mt = H5Tcopy(H5T_C_S1);
            H5Tset_size(mt, H5T_VARIABLE);
            if (H5Aread(a, mt, &s) >= 0 && s) {
                snprintf(out, outlen, "%s", s);
                H5free_memory(s);
                r = 0;
            }
            H5Tclose(mt);
        } else {
            size_t sz = H5Tget_size(t);
            char *s = calloc(sz + 1, 1);
            if (s && H5Aread(a, t, s) >= 0) {
                snprintf(out, outlen, "%s", s);
                r = 0;
            }
            free(s);
        }
    }
    H5Tclose(t);
    H5Aclose(a);
    return r;
}

static int open_values(sfile *f, const char *path, hid_t *out, int64_t *n)
{
    *out = -1;
    if (!exists(f->file, path)) return 0;
    hid_t d = H5Dopen2(f->file, path, H5P_DEFAULT);
    if (d < 0) return -1;
    hid_t s = H5Dget_space(d);
    hsize_t dims[3] = {0};
    int nd = H5Sget_simple_extent_dims(s, dims, NULL);
    H5Sclose(s);
    if (nd != 3 || dims[2] != 3) {
        H5Dclose(d);
        return -1;
    }
    *n = (int64_t)dims[1];
    *out = d;
    return 1;
}

static int load_observables(sfile *f, char *err, size_t errlen)
{
    int64_t T = f->info.nframes;
    double **dst[] = {&f->time, &f->cycle, &f->phase, &f->plate, &f->gamma, &f->plate_events};
    for (size_t i = 0; i < sizeof dst / sizeof dst[0]; i++) {
        *dst[i] = calloc((size_t)(T > 0 ? T : 1), sizeof(double));
        if (!*dst[i]) {
            fail(err, errlen, "%s: out of memory", f->path);
            return -1;
        }
    }
    const char *tpath = f->pos >= 0 ? "/particles/grains/position/time"
                                    : "/observables/plate_position/time";
    if (read_1d(f->file, tpath, f->time, T) ||
        read_1d(f->file, "/observables/plate_position/value", f->plate, T)) {
        fail(err, errlen, "%s: cannot read %s or /observables/plate_position", f->path, tpath);
        return -1;
    }
    double P = f->info.period;
    if (read_1d(f->file, "/observables/cycle/value", f->cycle, T))
        for (int64_t i = 0; i < T; i++) f->cycle[i] = f->time[i] / P;
    if (read_1d(f->file, "/observables/phase/value", f->phase, T))
        for (int64_t i = 0; i < T; i++) f->phase[i] = f->cycle[i] - floor(f->cycle[i]);
    if (read_1d(f->file, "/observables/gamma/value", f->gamma, T))
        for (int64_t i = 0; i < T; i++) f->gamma[i] = f->info.gamma;
    if (rows(f->file, "/observables/events/plate/value") < T ||
        read_1d(f->file, "/observables/events/plate/value", f->plate_events, T))
        for (int64_t i = 0; i < T; i++) f->plate_events[i] = NAN;
    return 0;
}

static int read_params(sfile *f, char *err, size_t errlen)
{
    sfile_info *in = &f->info;
    double dim = 3, edges[3] = {0};
    char geom[64];
    if (attr_double(f->file, "/parameters/drive", "period", &in->period) ||
        attr_double(f->file, "/parameters/layer", "depth", &in->depth)) {
        fail(err, errlen, "%s: /parameters/drive period or /parameters/layer depth missing "
             "(not a gransim store?)", f->path);
        return -1;
    }
    attr_double(f->file, "/parameters/layer", "dimension", &dim);
    in->dimension = (int)dim;
    if (attr_double(f->file, "/parameters/drive", "fstar", &in->fstar)) in->fstar = NAN;
    if (attr_double(f->file, "/parameters/drive", "gamma", &in->gamma)) in->gamma = NAN;
    if (attr_double(f->file, "/parameters/output", "field_cell", &in->field_cell))
        in->field_cell = 1;
    attr_string(f->file, "/parameters/layer", "geometry", geom, sizeof geom);
    in->cylinder = strcmp(geom, "cylinder") == 0;
    if (!exists(f->file, "/particles/grains/box/edges") ||
        read_1d(f->file, "/particles/grains/box/edges", edges, 3)) {
        fail(err, errlen, "%s: /particles/grains/box/edges missing", f->path);
        return -1;
    }
    in->lx = edges[0];
    in->ly = edges[1];
    if (!(in->lx > 0) || !(in->period > 0) || !(in->depth > 0)) {
        fail(err, errlen, "%s: box edges, period or depth not positive", f->path);
        return -1;
    }
    return 0;
}

int sfile_open(const char *path, sfile **out, char *err, size_t errlen)
{
    *out = NULL;
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL); /* errors are reported as one line here */
    if (H5Fis_hdf5(path) <= 0) {
        fail(err, errlen, "%s: not found or not an HDF5 file", path);
        return -1;
    }
    sfile *f = calloc(1, sizeof *f);
    if (!f) {
        fail(err, errlen, "%s: out of memory", path);
        return -1;
    }
    snprintf(f->path, sizeof f->path, "%s", path);
    f->pos = f->vel = -1;
    f->file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f->file < 0) {
        /* HDF5 >= 1.10 locks a file open for writing: a run still going. */
        fail(err, errlen, "%s: cannot open (still being written? HDF5_USE_FILE_LOCKING=FALSE "
             "reads it anyway)", path);
        goto bad;
    }
    if (!exists(f->file, "/h5md")) {
        fail(err, errlen, "%s: not an H5MD store (no /h5md)", path);
        goto bad;
    }
    if (read_params(f, err, errlen)) goto bad;
    int64_t n = 0, nv = 0;
    if (open_values(f, "/particles/grains/position/value", &f->pos, &n) < 0 ||
        open_values(f, "/particles/grains/velocity/value", &f->vel, &nv) < 0) {
        fail(err, errlen, "%s: particle value datasets are not [T][n][3]", path);
        goto bad;
    }
    f->info.n = f->pos >= 0 ? n : 0;
    f->info.has_positions = f->pos >= 0;
    f->info.has_velocities = f->vel >= 0 && nv == n;
    int64_t T = rows(f->file, "/observables/plate_position/value");
    if (T < 0) {
        fail(err, errlen, "%s: /observables/plate_position missing", path);
        goto bad;
    }
    if (f->pos >= 0) {
        int64_t tp = rows(f->file, "/particles/grains/position/value");
        if (tp < T) T = tp;
        if (rows(f->file, "/particles/grains/position/time") < T) T = rows(f->file,
            "/particles/grains/position/time");
    } else if (rows(f->file, "/observables/plate_position/time") < T) {
        T = rows(f->file, "/observables/plate_position/time");
    }
    if (T <= 0) {
        fail(err, errlen, "%s: no complete frame", path);
        goto bad;
    }
    f->info.nframes = T;
    if (load_observables(f, err, errlen)) goto bad;
    *out = f;
    return 0;
bad:
    sfile_close(f);
    return -1;
}

void sfile_close(sfile *f)
{
    if (!f) return;
    if (f->pos >= 0) H5Dclose(f->pos);
    if (f->vel >= 0) H5Dclose(f->vel);
    if (f->file >= 0) H5Fclose(f->file);
    free(f->time); free(f->cycle); free(f->phase);
    free(f->plate); free(f->gamma); free(f->plate_events);
    free(f);
}

const sfile_info *sfile_get_info(const sfile *f) { return &f->info; }
const char *sfile_path(const sfile *f) { return f->path; }
const double *sfile_time(const sfile *f) { return f->time; }
const double *sfile_cycle(const sfile *f) { return f->cycle; }
const double *sfile_phase(const sfile *f) { return f->phase; }
const double *sfile_plate(const sfile *f) { return f->plate; }
const double *sfile_gamma(const sfile *f) { return f->gamma; }
const double *sfile_plate_events(const sfile *f) { return f->plate_events; }

/* One frame [1][n][3] of a particle dataset. */
static int read_frame3(sfile *f, hid_t d, int64_t frame, float *buf, const char *what,
                       char *err, size_t errlen)
{
    if (d < 0 || frame < 0 || frame >= f->info.nframes) {
        fail(err, errlen, "%s: no %s at frame %lld", f->path, what, (long long)frame);
        return -1;
    }
    hsize_t start[3] = {(hsize_t)frame, 0, 0}, cnt[3] = {1, (hsize_t)f->info.n, 3};
    hid_t fs = H5Dget_space(d);
    H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, cnt, NULL);
    hid_t ms = H5Screate_simple(3, cnt, NULL);
    herr_t r = H5Dread(d, H5T_NATIVE_FLOAT, ms, fs, H5P_DEFAULT, buf);
    H5Sclose(ms);
    H5Sclose(fs);
    if (r < 0) {
        fail(err, errlen, "%s: cannot read %s of frame %lld", f->path, what, (long long)frame);
        return -1;
    }
    return 0;
}

int sfile_read_positions(sfile *f, int64_t frame, float *xyz, char *err, size_t errlen)
{
    return read_frame3(f, f->pos, frame, xyz, "/particles/grains/position", err, errlen);
}

int sfile_read_velocities(sfile *f, int64_t frame, float *v, char *err, size_t errlen)
{
    return read_frame3(f, f->vel, frame, v, "/particles/grains/velocity", err, errlen);
}

int sfile_field_shape(const sfile *f, const char *name, int *nx, int *ny, double cell[2],
                      double origin[2])
{
    char path[300], grp[256];
    snprintf(grp, sizeof grp, "/observables/%s", name);
    snprintf(path, sizeof path, "%s/value", grp);
    if (!exists(f->file, path)) return 0;
    hid_t d = H5Dopen2(f->file, path, H5P_DEFAULT);
    hid_t s = H5Dget_space(d);
    hsize_t dims[3] = {0};
    int nd = H5Sget_simple_extent_dims(s, dims, NULL);
    H5Sclose(s);
    H5Dclose(d);
    if (nd != 3 || (int64_t)dims[0] < f->info.nframes) return 0;
    *nx = (int)dims[2];
    *ny = (int)dims[1];
    double c[2] = {f->info.lx / dims[2], f->info.ly / dims[1]}, o[2] = {0, 0};
    hid_t g = H5Gopen2(f->file, grp, H5P_DEFAULT);
    if (g >= 0) {
        if (H5Aexists(g, "cell") > 0) {
            hid_t a = H5Aopen(g, "cell", H5P_DEFAULT);
            H5Aread(a, H5T_NATIVE_DOUBLE, c);
            H5Aclose(a);
        }
        if (H5Aexists(g, "origin") > 0) {
            hid_t a = H5Aopen(g, "origin", H5P_DEFAULT);
            H5Aread(a, H5T_NATIVE_DOUBLE, o);
            H5Aclose(a);
        }
        H5Gclose(g);
    }
    if (cell) { cell[0] = c[0]; cell[1] = c[1]; }
    if (origin) { origin[0] = o[0]; origin[1] = o[1]; }
    return 1;
}

int sfile_read_field(sfile *f, const char *name, int64_t frame, float *buf, char *err,
                     size_t errlen)
{
    int nx, ny;
    if (!sfile_field_shape(f, name, &nx, &ny, NULL, NULL) || frame < 0 ||
        frame >= f->info.nframes) {
        fail(err, errlen, "%s: no /observables/%s at frame %lld", f->path, name,
             (long long)frame);
        return -1;
    }
    char path[256];
    snprintf(path, sizeof path, "/observables/%s/value", name);
    hid_t d = H5Dopen2(f->file, path, H5P_DEFAULT);
    hsize_t start[3] = {(hsize_t)frame, 0, 0}, cnt[3] = {1, (hsize_t)ny, (hsize_t)nx};
    hid_t fs = H5Dget_space(d);
    H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, cnt, NULL);
    hid_t ms = H5Screate_simple(3, cnt, NULL);
    herr_t r = H5Dread(d, H5T_NATIVE_FLOAT, ms, fs, H5P_DEFAULT, buf);
    if (r >= 0) /* empty cells of fields stored with [output] field_digits */
        h5s_empty_to_nan(buf, (size_t)nx * (size_t)ny);
    H5Sclose(ms);
    H5Sclose(fs);
    H5Dclose(d);
    if (r < 0) {
        fail(err, errlen, "%s: cannot read %s frame %lld", f->path, path, (long long)frame);
        return -1;
    }
    return 0;
}

int64_t sfile_strobe(const sfile *f, double phase, int64_t *frames, int64_t *cycles,
                     int64_t cap)
{
    int64_t T = f->info.nframes, m = 0;
    /* Frame spacing in cycles, from the first two frames (uniform by construction). */
    double dc = T > 1 ? f->cycle[1] - f->cycle[0] : 1.0;
    if (!(dc > 0)) dc = 1.0;
    for (int64_t i = 0; i < T; i++) {
        double d = f->cycle[i] - phase;
        double c = floor(d + 0.5);
        double off = fabs(d - c);
        if (off > 0.5 * dc + 1e-9) continue;
        if (m > 0 && cycles[m - 1] == (int64_t)c) {
            /* Same cycle: keep the closer frame. */
            double prev = fabs(f->cycle[frames[m - 1]] - phase - c);
            if (off < prev) frames[m - 1] = i;
            continue;
        }
        if (m >= cap) break;
        frames[m] = i;
        cycles[m] = (int64_t)c;
        m++;
    }
    return m;
}
