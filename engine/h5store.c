#include "h5store.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <hdf5.h>

#include "h5read.h"
#include "outfile.h"
#include "errmsg.h"
#include "h5attr.h"

#define MAX_SERIES 64
#define MAX_RANK   3

/* One H5MD time series: a group with step, time and value[T][...]. Series
 * that share a clock hard-link step and time to the first one's. */
typedef struct series {
    hid_t value;
    hid_t step, time; /* -1 when linked to another series' clock */
    int rank;         /* per-frame rank */
    hsize_t dims[MAX_RANK];
    hid_t memtype;
    const void *data; /* set per frame */
    size_t elsize, nel;
    int kind;       /* SER_* (what h5s_usage_get counts it as) */
    int filtered;   /* values pass a filter: count HDF5's storage, not the data */
    uint64_t bytes; /* data bytes of the values written so far */
    float *fbuf;    /* field_digits: a frame with NaN replaced by H5FILL_EMPTY */
    int32_t ival;   /* value of an int32 count series for the next frame */
} series;

/* What a series is, for h5s_usage_get: particle arrays, view fields (and the
 * slab), or the per-frame scalars every run stores. */
enum { SER_OTHER = 0, SER_PARTICLES, SER_FIELD };

struct h5s {
    hid_t file;
    outfile *out; /* the file at PATH (a temporary name until its first frame) */
    const char *path;
    series s[MAX_SERIES];
    int ns;
    int pos_id, vel_id, ang_id;
    int pz_id, pv_id, gam_id, ph_id, cy_id;
    int ev_id;         /* /observables/events: value[T][SIM_NCOUNTERS] */
    int box_id;        /* /particles/grains/box/edges: value[T][3][3] */
    double box[9];     /* the box matrix written at every frame */
    int nfield_first;  /* series ids from here on are fields */
    int64_t T;         /* frames written */
    int64_t committed; /* frames whose commit (frames_complete) flush returned */
    int failed;        /* a write failed: the file is not touched again */
    int refused;       /* the path was taken meanwhile (outfile_commit said 2) */
    hid_t done;        /* root attribute frames_complete, the commit record */
    h5s_usage use;
    int compress;
    int digits;    /* [output] field_digits */
    int reopen;    /* h5s_reopen: series are opened, not created; no attribute written */
    int64_t T0;    /* frames in the file when it was opened */
    char why[400]; /* h5s_reopen: why a series does not fit the scene */
    h5s_writer wr; /* the caller's group (h5s_set_writer), written before each frame's flush */
};

static void h5_quiet(void) { H5Eset_auto2(H5E_DEFAULT, NULL, NULL); }

static int fail(char *err, size_t errlen, const char *path, const char *what)
{
    errmsg(err, errlen, "%s: cannot write %s (HDF5 error; disk full or permissions?)", path, what);
    return 1;
}

/* set_unit, but a reopened file has its units already. */
static int h_unit(const h5s *h, hid_t d, const char *unit)
{
    return h->reopen ? 0 : h5a_unit(d, unit);
}

static hid_t make_group(hid_t file, const char *path)
{
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    hid_t g = H5Gcreate2(file, path, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    H5Pclose(lcpl);
    return g;
}

/* An extendable dataset of per-frame shape dims[rank], chunked `chunk_t`
 * frames per chunk; digits >= 0 adds the scale-offset filter (float D-scale:
 * values kept to 10^-digits) with H5FILL_EMPTY as fill value, compress > 0
 * shuffle and deflate after it. */
static hid_t make_ext(hid_t loc, const char *name, hid_t ftype, int rank, const hsize_t *dims,
                      hsize_t chunk_t, int compress, int digits)
{
    hsize_t cur[MAX_RANK + 1] = {0}, max[MAX_RANK + 1], chunk[MAX_RANK + 1];
    max[0] = H5S_UNLIMITED;
    chunk[0] = chunk_t;
    for (int k = 0; k < rank; k++) {
        cur[k + 1] = max[k + 1] = chunk[k + 1] = dims[k];
    }
    hid_t sp = H5Screate_simple(rank + 1, cur, max);
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(dcpl, rank + 1, chunk);
    if (digits >= 0) {
        const float empty = H5FILL_EMPTY;
        H5Pset_fill_value(dcpl, H5T_NATIVE_FLOAT, &empty);
        H5Pset_scaleoffset(dcpl, H5Z_SO_FLOAT_DSCALE, digits);
    }
    if (compress > 0) {
        H5Pset_shuffle(dcpl);
        H5Pset_deflate(dcpl, (unsigned)compress);
    }
    hid_t d = H5Dcreate2(loc, name, ftype, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    H5Pclose(dcpl);
    H5Sclose(sp);
    return d;
}

/* h5s_reopen: an existing group, or -1 with h->why. */
static hid_t open_group(h5s *h, const char *gpath)
{
    hid_t g = H5Lexists(h->file, gpath, H5P_DEFAULT) > 0 &&
                      H5Oexists_by_name(h->file, gpath, H5P_DEFAULT) > 0
                  ? H5Gopen2(h->file, gpath, H5P_DEFAULT)
                  : -1;
    if (g < 0)
        snprintf(h->why, sizeof h->why, "%s: missing (the scene stores it)", gpath);
    return g;
}

/* Open dataset `name` of g and check its per-frame shape dims[rank] and
 * that it holds at least T rows. Nothing is written: a refused file stays
 * as it was. A row past T (a kill inside a frame's flush) is overwritten by
 * the next frame's append, which sets the extent to T + 1. -1 with h->why. */
static hid_t reopen_ext(h5s *h, hid_t g, const char *gpath, const char *name, int rank,
                        const hsize_t *dims)
{
    hid_t d = H5Lexists(g, name, H5P_DEFAULT) > 0 ? H5Dopen2(g, name, H5P_DEFAULT) : -1;
    hsize_t cur[MAX_RANK + 1] = {0};
    int ok = d >= 0;
    if (ok) {
        hid_t sp = H5Dget_space(d);
        ok = H5Sget_simple_extent_ndims(sp) == rank + 1 &&
             H5Sget_simple_extent_dims(sp, cur, NULL) == rank + 1 && cur[0] >= (hsize_t)h->T;
        for (int k = 0; k < rank && ok; k++)
            ok = cur[k + 1] == dims[k];
        H5Sclose(sp);
    }
    if (!ok) {
        snprintf(h->why, sizeof h->why,
                 "%s/%s: missing, of another shape than the scene's, or "
                 "shorter than frames_complete = %lld",
                 gpath, name, (long long)h->T);
        if (d >= 0)
            H5Dclose(d);
        return -1;
    }
    return d;
}

static int reopen_series(h5s *h, hid_t g, const char *gpath, series *s, int own_clock)
{
    s->value = reopen_ext(h, g, gpath, "value", s->rank, s->dims);
    if (s->value < 0 || !own_clock)
        return s->value >= 0;
    s->step = reopen_ext(h, g, gpath, "step", 0, NULL);
    s->time = s->step >= 0 ? reopen_ext(h, g, gpath, "time", 0, NULL) : -1;
    return s->time >= 0;
}

/* Declare a series in group `gpath`. clock_of >= 0 links step/time to that
 * series' clock (h5s_reopen: opens the group's datasets, cut to the frames
 * complete). Returns the id or -1. */
static int add_series(h5s *h, const char *gpath, hid_t ftype, hid_t memtype, size_t elsize,
                      int rank, const hsize_t *dims, int clock_of, int compress, int digits)
{
    if (h->ns == MAX_SERIES)
        return -1;
    hid_t g = h->reopen ? open_group(h, gpath) : make_group(h->file, gpath);
    if (g < 0)
        return -1;
    series *s = &h->s[h->ns];
    memset(s, 0, sizeof *s);
    s->rank = rank;
    s->nel = 1;
    for (int k = 0; k < rank; k++) {
        s->dims[k] = dims[k];
        s->nel *= dims[k];
    }
    s->memtype = memtype;
    s->elsize = elsize;
    /* Frames of 4 kB or more get a chunk each; smaller ones share chunks of
     * about 8 kB (at most 256 frames): a chunk is allocated whole at its
     * first frame, so a 256-frame chunk of a 320-byte height field would
     * cost 80 kB in a short run, and one-frame chunks of scalars would
     * cost more in chunk index than in data. */
    size_t fb = s->nel * elsize;
    hsize_t ct = fb >= 4096 ? 1 : 8192 / fb > 256 ? 256 : 8192 / fb;
    /* Filters only on one-frame chunks. A filtered chunk that is rewritten
     * changes size, so HDF5 moves it and may reuse its old space within the
     * same flush; a run killed in that flush would leave the on-disk index
     * of earlier, committed frames pointing at overwritten bytes. An
     * unfiltered shared chunk is rewritten in place with the same bytes for
     * its earlier frames, and a one-frame chunk is written once. */
    if (digits >= 0)
        ct = 1; /* fields: the filter's 2.4x is worth a chunk index entry per frame */
    int zip = ct == 1 ? compress : 0;
    s->filtered = zip > 0 || digits >= 0;
    if (digits >= 0 && !(s->fbuf = malloc(s->nel * sizeof *s->fbuf))) {
        H5Gclose(g);
        return -1;
    }
    s->step = s->time = -1;
    if (h->reopen) {
        int ok = reopen_series(h, g, gpath, s, clock_of < 0);
        H5Gclose(g);
        return ok ? h->ns++ : -1;
    }
    s->value = make_ext(g, "value", ftype, rank, dims, ct, zip, digits);
    int ok = s->value >= 0;
    if (ok && clock_of < 0) {
        s->step = make_ext(g, "step", H5T_STD_I64LE, 0, NULL, 256, 0, -1);
        s->time = make_ext(g, "time", H5T_IEEE_F64LE, 0, NULL, 256, 0, -1);
        ok = s->step >= 0 && s->time >= 0;
    } else if (ok) {
        /* H5MD: step and time may be hard links to another element's. */
        char src[512];
        ssize_t l = H5Iget_name(h->s[clock_of].step, src, sizeof src);
        ok = l > 0 && (size_t)l < sizeof src;
        if (ok) {
            char *slash = strrchr(src, '/');
            *slash = '\0';
            char a[600], b[600];
            snprintf(a, sizeof a, "%s/step", src);
            snprintf(b, sizeof b, "%s/time", src);
            ok = H5Lcreate_hard(h->file, a, g, "step", H5P_DEFAULT, H5P_DEFAULT) >= 0 &&
                 H5Lcreate_hard(h->file, b, g, "time", H5P_DEFAULT, H5P_DEFAULT) >= 0;
        }
    }
    H5Gclose(g);
    if (!ok)
        return -1;
    return h->ns++;
}

static int write_parameters(h5s *h, const scene *sc, const h5s_geom *geo)
{
    hid_t p = make_group(h->file, "/parameters");
    if (p < 0)
        return 1;
    int bad = h5a_str(p, "scene", sc->text[0] ? sc->text : "; defaults\n");
    int nk = scene_key_count();
    for (int i = 0; i < nk && !bad; i++) {
        scene_key k;
        scene_key_get(i, &k);
        char path[64];
        snprintf(path, sizeof path, "/parameters/%s", k.section);
        hid_t g = H5Lexists(h->file, path, H5P_DEFAULT) > 0 ? H5Gopen2(h->file, path, H5P_DEFAULT)
                                                            : make_group(h->file, path);
        if (g < 0)
            return 1;
        char val[SCENE_STR];
        scene_value_kind kind = scene_get_text(sc, k.section, k.key, val, sizeof val);
        if (kind == SCENE_VALUE_REAL) {
            double d = strtod(val, NULL);
            bad |= h5a_num(g, k.key, H5T_NATIVE_DOUBLE, &d, 1);
        } else if (kind == SCENE_VALUE_INTEGER) {
            long long v = strtoll(val, NULL, 10);
            int64_t v64 = v;
            bad |= h5a_num(g, k.key, H5T_NATIVE_INT64, &v64, 1);
        } else {
            bad |= h5a_str(g, k.key, val);
        }
        H5Gclose(g);
    }
    hid_t gl = H5Gopen2(h->file, "/parameters/layer", H5P_DEFAULT);
    hid_t gd = H5Gopen2(h->file, "/parameters/drive", H5P_DEFAULT);
    int64_t n = (int64_t)geo->n;
    if (gl >= 0)
        bad |= h5a_num(gl, "particles_actual", H5T_NATIVE_INT64, &n, 1);
    if (gd >= 0) {
        bad |= h5a_num(gd, "frequency", H5T_NATIVE_DOUBLE, &geo->frequency, 1);
        bad |= h5a_num(gd, "period", H5T_NATIVE_DOUBLE, &geo->period, 1);
    }
    if (gl >= 0)
        H5Gclose(gl);
    if (gd >= 0)
        H5Gclose(gd);
    H5Gclose(p);
    return bad;
}

static int write_header(h5s *h, const scene *sc, const h5s_geom *geo)
{
    /* sized for "complete": the end of the run rewrites it in place, so
     * that on a full disk that last flush needs no new space */
    int bad = h5a_str_sized(h->file, "status", "running", sizeof "complete");
    /* frames_complete: how many frames are wholly on disk. It is written
     * after a frame's flush has returned and flushed alone, so a run killed
     * inside a frame's flush (when HDF5 may have put some datasets' new
     * extents on disk and not others) still says which frames are whole. */
    int64_t zero = 0;
    hid_t scalar = H5Screate(H5S_SCALAR);
    h->done =
        H5Acreate2(h->file, "frames_complete", H5T_STD_I64LE, scalar, H5P_DEFAULT, H5P_DEFAULT);
    H5Sclose(scalar);
    bad |= h->done < 0 || H5Awrite(h->done, H5T_NATIVE_INT64, &zero) < 0;
    hid_t g = make_group(h->file, "/h5md");
    if (g < 0)
        return 1;
    int ver[2] = {1, 1};
    bad |= h5a_num(g, "version", H5T_NATIVE_INT, ver, 2);
    hid_t a = make_group(h->file, "/h5md/author");
    hid_t c = make_group(h->file, "/h5md/creator");
    if (a < 0 || c < 0)
        return 1;
    const char *user = getenv("USER");
    bad |= h5a_str(a, "name", user && user[0] ? user : "gransim user");
    bad |= h5a_str(c, "name", "gransim");
    bad |= h5a_str(c, "version", GS_VERSION);
    H5Gclose(a);
    H5Gclose(c);
    H5Gclose(g);
    /* H5MD 1.1 units module: the `unit` strings are in the layer's own units */
    hid_t u = make_group(h->file, "/h5md/modules/units");
    if (u < 0)
        return 1;
    int uver[2] = {1, 0};
    bad |= h5a_num(u, "version", H5T_NATIVE_INT, uver, 2);
    bad |= h5a_str(u, "system", H5S_UNIT_SYSTEM);
    H5Gclose(u);
    hid_t box = make_group(h->file, "/particles/grains/box");
    if (box < 0)
        return 1;
    int dim = 3;
    bad |= h5a_num(box, "dimension", H5T_NATIVE_INT, &dim, 1);
    bad |= h5a_strs(box, "boundary", geo->boundary, 3);
    H5Gclose(box);
    return bad | write_parameters(h, sc, geo);
}

/* File access with a metadata cache that never evicts. HDF5 writes dirty
 * metadata when it evicts it; between two flushes that can put a chunk index
 * or an extent on disk that points past the end of the space the superblock
 * records, and a run killed then leaves frames h5py cannot read ("addr
 * overflow"). Without evictions the file on disk changes its metadata only in
 * H5Fflush, once per frame, so a kill between flushes leaves the last flushed
 * state plus raw data beyond it. */
static hid_t crash_safe_fapl(void)
{
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    if (fapl < 0)
        return H5P_DEFAULT;
    H5AC_cache_config_t cfg;
    cfg.version = H5AC__CURR_CACHE_CONFIG_VERSION;
    if (H5Pget_mdc_config(fapl, &cfg) >= 0) {
        cfg.set_initial_size = 1;
        cfg.initial_size = 16 * 1024 * 1024;
        cfg.max_size = 64 * 1024 * 1024;
        cfg.min_size = 16 * 1024 * 1024;
        cfg.incr_mode = H5C_incr__off;
        cfg.flash_incr_mode = H5C_flash_incr__off;
        cfg.decr_mode = H5C_decr__off;
        cfg.evictions_enabled = 0;
        if (H5Pset_mdc_config(fapl, &cfg) < 0) {
            H5Pclose(fapl);
            return H5P_DEFAULT;
        }
    }
    return fapl;
}

/* A store with no file yet. */
static h5s *h5s_new(const scene *sc)
{
    /* A file whose close failed (a full disk) stays open inside HDF5, and
     * the library's exit handler would crash closing it again: the stores
     * close their files themselves, and the process's end frees the rest.
     * Effective only before HDF5's first call in the process. */
    H5dont_atexit();
    h5_quiet();
    h5s *h = calloc(1, sizeof *h);
    if (!h)
        return NULL;
    h->compress = sc->compress;
    h->digits = sc->field_digits;
    h->pos_id = h->vel_id = h->ang_id = -1;
    h->ev_id = h->box_id = -1;
    h->done = -1;
    h->file = -1;
    return h;
}

/* The series every run stores (h5s_create's list): created, or opened by
 * h5s_reopen. 0, or 1 with err. */
static int declare(h5s *h, const scene *sc, const h5s_geom *geo, char *err, size_t errlen)
{
    const char *path = h->path;
    hsize_t pd[2] = {geo->n, 3};
    int clock = -1;
    const struct {
        int flag;
        const char *g;
        int *id;
    } ps[3] = {
        {SCENE_STORE_POSITIONS, "/particles/grains/position", &h->pos_id},
        {SCENE_STORE_VELOCITIES, "/particles/grains/velocity", &h->vel_id},
        {SCENE_STORE_ANGULAR, "/particles/grains/angular_velocity", &h->ang_id},
    };
    for (int k = 0; k < 3; k++) {
        if (!(sc->store & ps[k].flag))
            continue;
        *ps[k].id = add_series(h, ps[k].g, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, sizeof(float), 2, pd,
                               clock, h->compress, -1);
        if (*ps[k].id < 0)
            return fail(err, errlen, path, ps[k].g);
        h->s[*ps[k].id].kind = SER_PARTICLES;
        if (clock < 0)
            clock = *ps[k].id;
    }
    /* Units (FORMAT.md): every dimensionful dataset but the particle
     * group's position and velocity values, their clock's time and the box
     * edges, which MDAnalysis 2.4 reads and refuses with a unit it does not
     * know (any but Angstrom, nm, ps, ...); those are sigma, sigma tau-1,
     * tau and sigma, as FORMAT.md says. */
    const struct {
        const char *g;
        int *id;
        const char *unit;
    } obs[5] = {
        {"/observables/plate_position", &h->pz_id, "sigma"},
        {"/observables/plate_velocity", &h->pv_id, "sigma tau-1"},
        {"/observables/gamma", &h->gam_id, NULL},
        {"/observables/phase", &h->ph_id, NULL},
        {"/observables/cycle", &h->cy_id, NULL},
    };
    int oclock = -1;
    for (int k = 0; k < 5; k++) {
        *obs[k].id = add_series(h, obs[k].g, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, sizeof(double), 0,
                                NULL, oclock, 0, -1);
        if (*obs[k].id < 0 || h_unit(h, h->s[*obs[k].id].value, obs[k].unit) ||
            (oclock < 0 && h_unit(h, h->s[*obs[k].id].time, "tau")))
            return fail(err, errlen, path, obs[k].g);
        if (oclock < 0)
            oclock = *obs[k].id;
    }
    /* The event counters: one element, a column per counter named by the
     * group's attribute `names` (sim_counter_names order). */
    hsize_t nev = SIM_NCOUNTERS;
    h->ev_id = add_series(h, "/observables/events", H5T_STD_I64LE, H5T_NATIVE_UINT64,
                          sizeof(uint64_t), 1, &nev, oclock, 0, -1);
    hid_t evg =
        h->ev_id >= 0 && !h->reopen ? H5Gopen2(h->file, "/observables/events", H5P_DEFAULT) : -1;
    int evbad =
        h->ev_id < 0 ||
        (!h->reopen && (evg < 0 || h5a_strs(evg, "names", sim_counter_names, SIM_NCOUNTERS)));
    if (evg >= 0)
        H5Gclose(evg);
    if (evbad)
        return fail(err, errlen, path, "/observables/events");
    /* The box: a time-dependent element (H5MD allows the edges as a D x D
     * matrix of box vectors; MDAnalysis reads it so), on the particles'
     * clock, or the observables' when no particles are stored. */
    hsize_t bd[2] = {3, 3};
    for (int k = 0; k < 9; k++)
        h->box[k] = k % 4 ? 0.0 : geo->edges[k / 4];
    h->box_id = add_series(h, "/particles/grains/box/edges", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                           sizeof(double), 2, bd, clock >= 0 ? clock : oclock, 0, -1);
    if (h->box_id < 0)
        return fail(err, errlen, path, "/particles/grains/box/edges");
    const char *const pu[3] = {NULL, NULL, "tau-1"}; /* position, velocity: see above */
    const int pid[3] = {h->pos_id, h->vel_id, h->ang_id};
    for (int k = 0; k < 3; k++)
        if (pid[k] >= 0 && h_unit(h, h->s[pid[k]].value, pu[k]))
            return fail(err, errlen, path, "a particle series' unit");
    h->nfield_first = h->ns;
    return 0;
}

h5s *h5s_create(const char *path, int force, const scene *sc, const h5s_geom *geo, int *rc,
                char *err, size_t errlen)
{
    int dummy;
    if (!rc)
        rc = &dummy;
    *rc = 1;
    h5s *h = h5s_new(sc);
    if (!h) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    /* The file is built under a temporary name of its own (outfile.h) and
     * moved to PATH once it holds a complete frame (h5s_write_frame): a run
     * killed before that leaves no PATH at all (kill -9 may leave the
     * temporary PATH.<pid>-<k>.part), never a PATH that HDF5 cannot open or
     * that holds no frame. */
    int orc = outfile_begin(&h->out, path, force, err, errlen);
    if (orc) {
        *rc = orc;
        free(h);
        return NULL;
    }
    h->path = outfile_path(h->out);
    hid_t fapl = crash_safe_fapl();
    h->file = H5Fcreate(outfile_tmp(h->out), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    if (fapl != H5P_DEFAULT)
        H5Pclose(fapl);
    if (h->file < 0) {
        snprintf(err, errlen, "%s: cannot create the file: %s", path,
                 errno ? strerror(errno) : "HDF5 refused it");
        h5s_close(h, 0, NULL, 0);
        return NULL;
    }
    if (write_header(h, sc, geo)) {
        fail(err, errlen, path, "the header");
        h5s_close(h, 0, NULL, 0);
        return NULL;
    }
    if (declare(h, sc, geo, err, errlen)) {
        h5s_close(h, 0, NULL, 0);
        return NULL;
    }
    if (H5Fflush(h->file, H5F_SCOPE_GLOBAL) < 0) {
        fail(err, errlen, path, "the header");
        h5s_close(h, 0, NULL, 0);
        return NULL;
    }
    *rc = 0;
    return h;
}

h5s *h5s_reopen(const char *file, const char *path, const scene *sc, const h5s_geom *geo, int *rc,
                char *err, size_t errlen)
{
    *rc = 1;
    h5s *h = h5s_new(sc);
    if (!h) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    h->reopen = 1;
    int orc = outfile_adopt(&h->out, file, path, err, errlen);
    if (orc) {
        *rc = orc;
        free(h);
        return NULL;
    }
    h->path = outfile_path(h->out);
    hid_t fapl = crash_safe_fapl();
    h->file = H5Fopen(file, H5F_ACC_RDWR, fapl);
    if (fapl != H5P_DEFAULT)
        H5Pclose(fapl);
    int64_t T = -1;
    h->done = h->file >= 0 ? H5Aopen(h->file, "frames_complete", H5P_DEFAULT) : -1;
    if (h->done < 0 || H5Aread(h->done, H5T_NATIVE_INT64, &T) < 0 || T < 1) {
        snprintf(err, errlen,
                 "%s: HDF5 cannot open it for writing, or its frames_complete is "
                 "not a count >= 1",
                 file);
        *rc = 2;
        h5s_close(h, 0, NULL, 0);
        return NULL;
    }
    h->T = h->T0 = h->committed = T;
    if (declare(h, sc, geo, err, errlen)) {
        if (h->why[0]) {
            snprintf(err, errlen, "%s: %s", file, h->why);
            *rc = 2;
        }
        h5s_close(h, 0, NULL, 0);
        return NULL;
    }
    *rc = 0;
    return h;
}

_Static_assert(sizeof(hid_t) == sizeof(int64_t), "h5s_file returns an hid_t as int64_t");

int64_t h5s_file(const h5s *h) { return h->file; }
const char *h5s_file_name(const h5s *h) { return outfile_tmp(h->out); }

int h5s_set_writer(h5s *h, const h5s_writer *w, char *err, size_t errlen)
{
    /* A reopened file is changed from here on. A run killed inside a flush
     * may have written metadata past the end of space its superblock
     * records (EOA): new space is taken from past the file's whole length,
     * so nothing it left is overwritten. */
    if (h->reopen && H5Fincrement_filesize(h->file, 0) < 0) {
        snprintf(err, errlen, "%s: cannot extend its address space (HDF5 error)", h->path);
        if (w->close)
            w->close(w->user);
        return 1;
    }
    h->wr = *w;
    return 0;
}

int64_t h5s_stored_rows(const h5s *h, const char *dataset)
{
    hid_t d =
        H5Lexists(h->file, dataset, H5P_DEFAULT) > 0 ? H5Dopen2(h->file, dataset, H5P_DEFAULT) : -1;
    if (d < 0)
        return -1;
    hid_t sp = H5Dget_space(d);
    hsize_t dims[MAX_RANK + 1];
    int rank = H5Sget_simple_extent_ndims(sp);
    int64_t rows =
        rank >= 2 && rank <= MAX_RANK + 1 && H5Sget_simple_extent_dims(sp, dims, NULL) == rank
            ? (int64_t)dims[1]
            : -1;
    H5Sclose(sp);
    H5Dclose(d);
    return rows;
}

/* Group name of a field: /observables/<name>, or `name` itself when it
 * starts with '/'. */
static void field_group(const char *name, char *g, size_t glen)
{
    if (name[0] == '/')
        snprintf(g, glen, "%s", name);
    else
        snprintf(g, glen, "/observables/%s", name);
}

static int set_grid_attrs(h5s *h, const char *g, const double cell[2], const double origin[2],
                          char *err, size_t errlen)
{
    hid_t grp = H5Gopen2(h->file, g, H5P_DEFAULT);
    int bad = grp < 0;
    if (!bad && cell)
        bad |= h5a_num(grp, "cell", H5T_NATIVE_DOUBLE, cell, 2);
    if (!bad && origin)
        bad |= h5a_num(grp, "origin", H5T_NATIVE_DOUBLE, origin, 2);
    if (grp >= 0)
        H5Gclose(grp);
    return bad ? fail(err, errlen, h->path, g) : 0;
}

int h5s_add_field(h5s *h, const char *name, int rank, const size_t *dims, const double cell[2],
                  const double origin[2], char *err, size_t errlen)
{
    char g[256];
    field_group(name, g, sizeof g);
    if (h->T > h->T0 || rank < 0 || rank > MAX_RANK) {
        snprintf(err, errlen, "%s: field %s declared after the first frame or of rank %d", h->path,
                 g, rank);
        return -1;
    }
    hsize_t hd[MAX_RANK];
    for (int k = 0; k < rank; k++)
        hd[k] = dims[k];
    /* Fields share the observables' clock (hard links to plate_position's). */
    int id = add_series(h, g, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, sizeof(float), rank, hd, h->pz_id,
                        h->compress, h->digits);
    if (id < 0) {
        fail(err, errlen, h->path, g);
        return -1;
    }
    h->s[id].kind = SER_FIELD;
    if (!h->reopen && set_grid_attrs(h, g, cell, origin, err, errlen))
        return -1;
    return id;
}

int h5s_add_count(h5s *h, const char *name, char *err, size_t errlen)
{
    char g[256];
    field_group(name, g, sizeof g);
    if (h->T > h->T0) {
        snprintf(err, errlen, "%s: count %s declared after the first frame", h->path, g);
        return -1;
    }
    int id = add_series(h, g, H5T_STD_I32LE, H5T_NATIVE_INT32, sizeof(int32_t), 0, NULL, h->pz_id,
                        0, -1);
    if (id < 0) {
        fail(err, errlen, h->path, g);
        return -1;
    }
    h->s[id].kind = SER_FIELD;
    return id;
}

int h5s_set_unit(h5s *h, int id, const char *unit)
{
    if (id < h->nfield_first || id >= h->ns)
        return 1;
    return h_unit(h, h->s[id].value, unit);
}

int h5s_set_field(h5s *h, int id, const float *data)
{
    if (id < h->nfield_first || id >= h->ns || h->s[id].memtype != H5T_NATIVE_FLOAT || !data)
        return 1;
    h->s[id].data = data;
    return 0;
}

int h5s_set_count(h5s *h, int id, int32_t value)
{
    if (id < h->nfield_first || id >= h->ns || h->s[id].memtype != H5T_NATIVE_INT32)
        return 1;
    h->s[id].ival = value;
    h->s[id].data = &h->s[id].ival;
    return 0;
}

static int append(h5s *h, hid_t d, int rank, const hsize_t *dims, hid_t memtype, const void *buf)
{
    hsize_t size[MAX_RANK + 1], start[MAX_RANK + 1] = {0}, count[MAX_RANK + 1];
    size[0] = (hsize_t)h->T + 1;
    start[0] = (hsize_t)h->T;
    count[0] = 1;
    for (int k = 0; k < rank; k++) {
        size[k + 1] = count[k + 1] = dims[k];
    }
    if (H5Dset_extent(d, size) < 0)
        return 1;
    hid_t fs = H5Dget_space(d);
    H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, NULL, count, NULL);
    hid_t ms = H5Screate_simple(rank + 1, count, NULL);
    herr_t rc = H5Dwrite(d, memtype, ms, fs, H5P_DEFAULT, buf);
    H5Sclose(ms);
    H5Sclose(fs);
    return rc < 0;
}

static int write_frame(h5s *h, const sim_frame *fr, char *err, size_t errlen);

/* The particle series' data of frame fr. */
static void bind_particles(h5s *h, const sim_frame *fr)
{
    if (h->pos_id >= 0)
        h->s[h->pos_id].data = fr->pos;
    if (h->vel_id >= 0)
        h->s[h->vel_id].data = fr->vel;
    if (h->ang_id >= 0)
        h->s[h->ang_id].data = fr->angvel;
}

/* Series whose data write_frame() fills itself (the plate, the counters, the box). */
static int filled_by_writer(const h5s *h, int k)
{
    return k == h->pz_id || k == h->pv_id || k == h->gam_id || k == h->ph_id || k == h->cy_id ||
           k == h->ev_id || k == h->box_id;
}

int h5s_write_frame(h5s *h, const sim_frame *fr, char *err, size_t errlen)
{
    if (h->failed) {
        snprintf(err, errlen, "%s: an earlier write failed; no more frames", h->path);
        return 1;
    }
    /* every series needs its data: checked before anything is written, so
     * a missing field is the caller's error and the file stays whole */
    bind_particles(h, fr);
    for (int k = 0; k < h->ns; k++)
        if (!h->s[k].data && !filled_by_writer(h, k)) {
            snprintf(err, errlen, "%s: no data for series %d at frame %lld", h->path, k,
                     (long long)fr->index);
            return 1;
        }
    if (write_frame(h, fr, err, errlen)) {
        h->failed = 1;
        return 1;
    }
    /* the file gets its name once it holds a complete frame: a run killed
     * or failed before leaves nothing at the path (outfile.h) */
    if (!outfile_committed(h->out)) {
        int rc = outfile_commit(h->out, err, errlen);
        if (rc) {
            h->refused = rc == 2;
            h->failed = 1;
            return 1;
        }
    }
    return 0;
}

int h5s_refused(const h5s *h) { return h->refused; }

static int write_frame(h5s *h, const sim_frame *fr, char *err, size_t errlen)
{
    bind_particles(h, fr);
    double obs[5] = {fr->plate_z, fr->plate_v, fr->gamma, fr->phase, fr->cycle};
    const int oid[5] = {h->pz_id, h->pv_id, h->gam_id, h->ph_id, h->cy_id};
    for (int k = 0; k < 5; k++)
        h->s[oid[k]].data = &obs[k];
    uint64_t cnt[SIM_NCOUNTERS];
    sim_counters_array(&fr->counters, cnt);
    h->s[h->ev_id].data = cnt;
    h->s[h->box_id].data = h->box;
    for (int k = 0; k < h->ns; k++) {
        series *s = &h->s[k];
        if (!s->data) {
            snprintf(err, errlen, "%s: no data for series %d at frame %lld", h->path, k,
                     (long long)fr->index);
            return 1;
        }
        uint64_t b = s->nel * s->elsize;
        if (s->step >= 0) {
            int64_t step = fr->step;
            if (append(h, s->step, 0, NULL, H5T_NATIVE_INT64, &step) ||
                append(h, s->time, 0, NULL, H5T_NATIVE_DOUBLE, &fr->time))
                return fail(err, errlen, h->path, "a frame's clock");
            b += sizeof(int64_t) + sizeof(double);
        }
        const void *data = s->data;
        if (s->fbuf) { /* the filter keeps H5FILL_EMPTY exactly, not NaN */
            const float *v = s->data;
            for (size_t i = 0; i < s->nel; i++)
                s->fbuf[i] = isnan(v[i]) ? H5FILL_EMPTY : v[i];
            data = s->fbuf;
        }
        if (append(h, s->value, s->rank, s->dims, s->memtype, data))
            return fail(err, errlen, h->path, "a frame");
        s->bytes += s->nel * s->elsize;
        h->use.total += b;
        if (s->kind == SER_PARTICLES)
            h->use.particles += b;
        else if (s->kind == SER_FIELD)
            h->use.fields += b;
        else
            h->use.other += b;
        s->data = NULL;
    }
    h->T++;
    /* The caller's group (the engine's state at this frame in the
     * checkpoint slot that frames_complete = T will name), before the flush. */
    if (h->wr.frame && h->wr.frame(h->wr.user, h->T, err, errlen)) {
        size_t l = strlen(err);
        snprintf(err + l, errlen - l, " in %s", h->path);
        return 1;
    }
    /* Flush every frame, then commit it: a run killed now keeps every
     * completed frame, and frames_complete never counts a frame whose flush
     * did not return. */
    if (H5Fflush(h->file, H5F_SCOPE_GLOBAL) < 0)
        return fail(err, errlen, h->path, "(flush) a frame");
    if (H5Awrite(h->done, H5T_NATIVE_INT64, &h->T) < 0 || H5Fflush(h->file, H5F_SCOPE_GLOBAL) < 0)
        return fail(err, errlen, h->path, "(commit) a frame");
    h->committed = h->T;
    return 0;
}

int64_t h5s_frames(const h5s *h) { return h->committed; }
uint64_t h5s_bytes(const h5s *h)
{
    h5s_usage u;
    h5s_usage_get(h, &u);
    return u.total;
}

/* Filtered series count what HDF5 allocated for them (chunks as stored,
 * after the filters) in place of their data bytes. */
void h5s_usage_get(const h5s *h, h5s_usage *u)
{
    *u = h->use;
    for (int k = 0; k < h->ns; k++) {
        const series *s = &h->s[k];
        if (!s->filtered || s->value < 0)
            continue;
        uint64_t stored = (uint64_t)H5Dget_storage_size(s->value);
        uint64_t *part = s->kind == SER_PARTICLES ? &u->particles
                         : s->kind == SER_FIELD   ? &u->fields
                                                  : &u->other;
        *part = *part - s->bytes + stored;
        u->total = u->total - s->bytes + stored;
    }
}

/* What a cut-short or failed store leaves at its path, read back from the
 * disk: its complete frames, or 0 when it holds none or cannot be read (a
 * flush that failed half-way), and then it is removed. */
static int64_t check_left(h5s *h)
{
    if (!outfile_committed(h->out))
        return 0;
    char e[512];
    h5r *r = h5r_open_independent(h->path, e, sizeof e);
    int64_t n = r ? (int64_t)h5r_get_info(r)->frames : 0;
    h5r_close(r);
    /* a resumed run's file was the user's before it started: never removed */
    if (n == 0 && !h->reopen)
        outfile_remove(h->out);
    return n;
}

int h5s_close(h5s *h, int complete, char *err, size_t errlen)
{
    return h5s_finish(h, complete, NULL, err, errlen);
}

int h5s_finish(h5s *h, int complete, int64_t *kept, char *err, size_t errlen)
{
    if (kept)
        *kept = 0;
    if (!h)
        return 0;
    int bad = 0;
    if (complete && h->failed)
        bad = 1;
    /* a resumed .part that needed no more frames gets its name now */
    if (complete && !bad && !outfile_committed(h->out)) {
        int rc = outfile_commit(h->out, err, errlen);
        if (rc) {
            h->refused = rc == 2;
            complete = 0;
            bad = 1;
            err = NULL; /* outfile's message stands */
        }
    }
    if (complete && !bad && h->file >= 0) {
        hid_t a = H5Aopen(h->file, "status", H5P_DEFAULT);
        hid_t t = H5Tcopy(H5T_C_S1);
        H5Tset_size(t, sizeof "complete");
        if (a < 0 || H5Awrite(a, t, "complete") < 0)
            bad = 1;
        H5Tclose(t);
        if (a >= 0)
            H5Aclose(a);
    }
    if (h->wr.close)
        h->wr.close(h->wr.user);
    h->wr = (h5s_writer){0};
    if (h->done >= 0)
        H5Aclose(h->done);
    for (int k = 0; k < h->ns; k++) {
        free(h->s[k].fbuf);
        if (h->s[k].value >= 0)
            H5Dclose(h->s[k].value);
        if (h->s[k].step >= 0)
            H5Dclose(h->s[k].step);
        if (h->s[k].time >= 0)
            H5Dclose(h->s[k].time);
    }
    if (h->file >= 0 && H5Fclose(h->file) < 0)
        bad = 1;
    if (bad && err)
        fail(err, errlen, h->path, "the end of the run");
    int64_t left = complete && !bad ? h->committed : check_left(h);
    if (kept)
        *kept = left;
    outfile_end(h->out); /* removes the file if it failed before its header was complete */
    free(h);
    return bad;
}
