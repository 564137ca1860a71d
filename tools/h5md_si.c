/* h5md_si: a copy of a run's particles in SI-based units (h5md_si.h).
 *
 * Read with engine/h5read (which checks every frame it hands out), write
 * with the HDF5 C API under outfile's temporary name. The root attribute
 * status = "complete" is written last, after every frame.
 */
#include "h5md_si.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <hdf5.h>

#include "errmsg.h"
#include "h5attr.h"
#include "h5read.h"
#include "outfile.h"

#ifndef GS_VERSION
#define GS_VERSION "unknown"
#endif

/* The particle group. H5MD lets it have any name; MDAnalysis 2.4's
 * Universe("x.h5md") builds its minimal topology from /particles/trajectory
 * only (H5MDReader.parse_n_atoms), so the copy uses that name. */
#define SI_GROUP "/particles/trajectory"

typedef struct si_job {
    h5r *in;
    const h5r_info *info;
    const char *in_path, *out_path;
    double len_nm, time_s, vel_ms; /* one sigma, tau, sigma/tau in the SI units */
    hid_t file;
    char *err;
    size_t errlen;
} si_job;

/* The source box's boundary attribute: three strings, each "periodic" or
 * "none" (anything else is refused: nothing read is trusted). */
static int read_boundary(si_job *j, char bnd[3][16])
{
    int rc = 2;
    hid_t f = H5Fopen(j->in_path, H5F_ACC_RDONLY, H5P_DEFAULT), a = -1, t = -1, mt = -1;
    if (f >= 0)
        a = H5Aopen_by_name(f, "/particles/grains/box", "boundary", H5P_DEFAULT, H5P_DEFAULT);
    if (a >= 0)
        t = H5Aget_type(a);
    hid_t sp = a >= 0 ? H5Aget_space(a) : -1;
    if (t >= 0 && H5Tget_class(t) == H5T_STRING && !H5Tis_variable_str(t) && H5Tget_size(t) <= 16 &&
        H5Sget_simple_extent_npoints(sp) == 3) {
        mt = H5Tcopy(H5T_C_S1);
        H5Tset_size(mt, 16);
        memset(bnd, 0, 3 * 16);
        if (H5Aread(a, mt, bnd) >= 0) {
            rc = 0;
            for (int k = 0; k < 3; k++) {
                bnd[k][15] = 0;
                if (strcmp(bnd[k], "periodic") && strcmp(bnd[k], "none"))
                    rc = 2;
            }
        }
    }
    if (rc)
        errmsg(j->err, j->errlen,
               "%s: /particles/grains/box boundary: allowed three strings \"periodic\" or "
               "\"none\"",
               j->in_path);
    if (mt >= 0)
        H5Tclose(mt);
    if (sp >= 0)
        H5Sclose(sp);
    if (t >= 0)
        H5Tclose(t);
    if (a >= 0)
        H5Aclose(a);
    if (f >= 0)
        H5Fclose(f);
    return rc;
}

/* A dataset value[T][dims...] of `type` under loc, chunked one frame each. */
static hid_t make_series(hid_t loc, const char *name, hid_t type, int rank, const hsize_t *dims)
{
    hid_t sp = H5Screate_simple(rank, dims, NULL), pl = H5Pcreate(H5P_DATASET_CREATE);
    hsize_t chunk[3] = {1, rank > 1 ? dims[1] : 1, rank > 2 ? dims[2] : 1};
    if (rank == 1)
        chunk[0] = dims[0] > 0 ? dims[0] : 1;
    H5Pset_chunk(pl, rank, chunk);
    hid_t d = H5Dcreate2(loc, name, type, sp, H5P_DEFAULT, pl, H5P_DEFAULT);
    H5Pclose(pl);
    H5Sclose(sp);
    return d;
}

/* step[T] (the frame index) and time[T] in s under element group g. */
static int write_clock(si_job *j, hid_t g, const double *t_tau)
{
    size_t T = j->info->frames;
    hsize_t dT = T;
    int64_t *step = malloc(T * sizeof *step);
    double *ts = malloc(T * sizeof *ts);
    hid_t ds = make_series(g, "step", H5T_NATIVE_INT64, 1, &dT);
    hid_t dt = make_series(g, "time", H5T_NATIVE_DOUBLE, 1, &dT);
    int bad = !step || !ts || ds < 0 || dt < 0;
    for (size_t k = 0; !bad && k < T; k++) {
        step[k] = (int64_t)k;
        ts[k] = t_tau[k] * j->time_s;
    }
    bad = bad || H5Dwrite(ds, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, step) < 0 ||
          H5Dwrite(dt, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, ts) < 0 ||
          h5a_str_vl(dt, "unit", "s");
    free(step);
    free(ts);
    if (ds >= 0)
        H5Dclose(ds);
    if (dt >= 0)
        H5Dclose(dt);
    return bad;
}

/* One particle element (set H5R_POSITION or H5R_VELOCITY), every frame
 * scaled by `scale`, as element NAME of the copy. */
static int write_particles(si_job *j, int set, const char *name, double scale, const char *unit,
                           const double *t_tau)
{
    size_t n = j->info->n, T = j->info->frames;
    hid_t g = H5Gcreate2(j->file, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    hsize_t dims[3] = {T, n, 3}, one[3] = {1, n, 3}, start[3] = {0, 0, 0};
    hid_t d = g >= 0 ? make_series(g, "value", H5T_NATIVE_FLOAT, 3, dims) : -1;
    float *buf = malloc(3 * n * sizeof *buf);
    int rc = g < 0 || d < 0 || !buf || h5a_str_vl(d, "unit", unit) || write_clock(j, g, t_tau);
    hid_t fs = d >= 0 ? H5Dget_space(d) : -1, ms = H5Screate_simple(3, one, NULL);
    for (size_t k = 0; !rc && k < T; k++) {
        if (h5r_read_frame(j->in, set, k, buf, j->err, j->errlen)) {
            free(buf);
            H5Sclose(ms);
            H5Sclose(fs);
            H5Dclose(d);
            H5Gclose(g);
            return 2; /* the source's message */
        }
        for (size_t i = 0; i < 3 * n; i++)
            buf[i] = (float)(buf[i] * scale);
        start[0] = k;
        rc = H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, one, NULL) < 0 ||
             H5Dwrite(d, H5T_NATIVE_FLOAT, ms, fs, H5P_DEFAULT, buf) < 0;
    }
    free(buf);
    H5Sclose(ms);
    if (fs >= 0)
        H5Sclose(fs);
    if (d >= 0)
        H5Dclose(d);
    if (g >= 0)
        H5Gclose(g);
    if (rc)
        errmsg(j->err, j->errlen, "%s: cannot write %s", j->out_path, name);
    return rc;
}

/* The copy's box: dimension 3, the source's boundaries, and the
 * edges as a time-dependent element value[T][3][3] (diagonal, nm). */
static int write_box(si_job *j, const double *t_tau)
{
    char bnd[3][16];
    int rc = read_boundary(j, bnd);
    if (rc)
        return rc;
    size_t T = j->info->frames;
    hid_t b = H5Gcreate2(j->file, SI_GROUP "/box", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    hid_t e = b >= 0 ? H5Gcreate2(b, "edges", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT) : -1;
    int dim = 3;
    const char *bv[3] = {bnd[0], bnd[1], bnd[2]};
    hsize_t dims[3] = {T, 3, 3};
    hid_t d = e >= 0 ? make_series(e, "value", H5T_NATIVE_DOUBLE, 3, dims) : -1;
    double *v = calloc(9 * T, sizeof *v);
    rc = b < 0 || e < 0 || d < 0 || !v || h5a_num(b, "dimension", H5T_NATIVE_INT, &dim, 1) ||
         h5a_strs(b, "boundary", bv, 3) || h5a_str_vl(d, "unit", "nm") || write_clock(j, e, t_tau);
    for (size_t k = 0; !rc && k < T; k++)
        for (int a = 0; a < 3; a++)
            v[9 * k + 4 * a] = j->info->edges[a] * j->len_nm;
    rc = rc || H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) < 0;
    free(v);
    if (d >= 0)
        H5Dclose(d);
    if (e >= 0)
        H5Gclose(e);
    if (b >= 0)
        H5Gclose(b);
    if (rc)
        errmsg(j->err, j->errlen, "%s: cannot write the box", j->out_path);
    return rc;
}

/* /h5md (version 1.1, author and creator) and /parameters/export (the
 * factors, so that the reduced values can be had back). */
static int write_header(si_job *j, double sigma_m, double g)
{
    int ver[2] = {1, 1}, rc = 0;
    hid_t h = H5Gcreate2(j->file, "/h5md", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    hid_t au = h >= 0 ? H5Gcreate2(h, "author", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT) : -1;
    hid_t cr = h >= 0 ? H5Gcreate2(h, "creator", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT) : -1;
    rc = rc || h < 0 || au < 0 || cr < 0 || h5a_num(h, "version", H5T_NATIVE_INT, ver, 2) ||
         h5a_str(au, "name", "granstat export-si") || h5a_str(cr, "name", "granstat") ||
         h5a_str(cr, "version", GS_VERSION);
    hid_t p = H5Gcreate2(j->file, "/parameters", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    hid_t x = p >= 0 ? H5Gcreate2(p, "export", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT) : -1;
    rc = rc || p < 0 || x < 0 || h5a_str(x, "source", j->in_path) ||
         h5a_num(x, "sigma_m", H5T_NATIVE_DOUBLE, &sigma_m, 1) ||
         h5a_num(x, "g_m_s2", H5T_NATIVE_DOUBLE, &g, 1) ||
         h5a_num(x, "sigma_nm", H5T_NATIVE_DOUBLE, &j->len_nm, 1) ||
         h5a_num(x, "tau_s", H5T_NATIVE_DOUBLE, &j->time_s, 1) ||
         h5a_num(x, "sigma_per_tau_m_s", H5T_NATIVE_DOUBLE, &j->vel_ms, 1) ||
         H5Gclose(H5Gcreate2(j->file, "/particles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)) < 0 ||
         H5Gclose(H5Gcreate2(j->file, SI_GROUP, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)) < 0;
    hid_t ids[5] = {x, p, cr, au, h};
    for (int k = 0; k < 5; k++)
        if (ids[k] >= 0)
            H5Gclose(ids[k]);
    if (rc)
        errmsg(j->err, j->errlen, "%s: cannot write the header", j->out_path);
    return rc;
}

/* Everything into j->file; 0, 2 (the source's fault) or 1. */
static int write_all(si_job *j, double sigma_m, double g)
{
    double *t = malloc(j->info->frames * sizeof *t);
    if (!t)
        return errmsg(j->err, j->errlen, "out of memory"), 1;
    int rc = h5r_read_series(j->in, H5R_TIME, t, j->err, j->errlen) ? 2 : 0;
    rc = rc ? rc : write_header(j, sigma_m, g);
    rc = rc ? rc : write_box(j, t);
    rc = rc ? rc : write_particles(j, H5R_POSITION, SI_GROUP "/position", j->len_nm, "nm", t);
    if (!rc && h5r_get_shape(j->in, H5R_VELOCITY))
        rc = write_particles(j, H5R_VELOCITY, SI_GROUP "/velocity", j->vel_ms, "m s-1", t);
    free(t);
    if (!rc && h5a_str(j->file, "status", "complete")) {
        errmsg(j->err, j->errlen, "%s: cannot write the status", j->out_path);
        rc = 1;
    }
    return rc;
}

int si_export(const char *in, const char *out, int force, double sigma_m, double g, char *err,
              size_t errlen)
{
    if (!(isfinite(sigma_m) && sigma_m > 0 && sigma_m < 1))
        return errmsg(err, errlen, "--sigma-m %g: allowed a grain diameter in metres, 0 < S < 1",
                      sigma_m),
               2;
    if (!(isfinite(g) && g > 0 && g < 1e3))
        return errmsg(err, errlen, "--g %g: allowed an acceleration in m s^-2, 0 < G < 1000", g), 2;
    si_job j = {.in_path = in, .out_path = out, .err = err, .errlen = errlen, .file = -1};
    j.len_nm = sigma_m * 1e9;
    j.time_s = sqrt(sigma_m / g);
    j.vel_ms = sqrt(g * sigma_m);
    j.in = h5r_open(in, err, errlen);
    if (!j.in)
        return 2;
    j.info = h5r_get_info(j.in);
    if (!h5r_get_shape(j.in, H5R_POSITION)) {
        h5r_close(j.in);
        return errmsg(err, errlen,
                      "%s: export-si needs particle positions (scene [output] store = positions)",
                      in),
               2;
    }
    outfile *o = NULL;
    int rc = outfile_begin(&o, out, force, err, errlen);
    if (!rc) {
        H5E_auto2_t fn;
        void *data;
        H5Eget_auto2(H5E_DEFAULT, &fn, &data);
        H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
        j.file = H5Fcreate(outfile_tmp(o), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
        rc = j.file < 0 ? (errmsg(err, errlen, "%s: cannot create", out), 1)
                        : write_all(&j, sigma_m, g);
        if (j.file >= 0 && H5Fclose(j.file) < 0 && !rc) {
            errmsg(err, errlen, "%s: cannot close", out);
            rc = 1;
        }
        H5Eset_auto2(H5E_DEFAULT, fn, data);
        if (!rc && outfile_commit(o, err, errlen))
            rc = 1;
    }
    outfile_end(o);
    h5r_close(j.in);
    return rc;
}
