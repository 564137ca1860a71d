/* The store keeps only what a scene's views need, and gransim renders
 * in-situ: real gransim runs of a very small scene (20 x 4, N = 6: 480
 * grains, 2 cycles, 8 frames per cycle = 17 frames, a fraction of a second
 * each), read back with the HDF5 C API, granrender and libavformat.
 *
 * argv[1] = gransim, argv[2] = granrender. Files go to the working directory
 * (build/tests/render), so the pictures can be looked at. */
#include <hdf5.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <cmocka.h>

#include "avcheck.h"
#include "geom.h"
#include "h5read.h"
#include "h5store.h"
#include "scene.h"
#include "testutil.h"

static const char *gransim, *granrender;
static char out[8192]; /* stderr of the last run */

#define SCENE  "store_scene.ini"
#define NX     20
#define NY     4
#define NGRAIN 480 /* N lx ly = 6 x 20 x 4 */
#define NFRAME 17  /* frames_per_cycle * cycles + 1 */

static const char scene_text[] =
    "; tests/store: a very small quasi-2D layer, Moon et al. Fig. 7 drive\n"
    "[layer]\ndimension = 3\ngeometry = periodic\nlx = 20\nly = 4\ndepth = 6\nseed = 1\n"
    "[drive]\ngamma = 7.2\nfstar = 0.9\n"
    "[run]\ncycles = 2\nsettle_cycles = 0\n"
    "[output]\nframes_per_cycle = 8\n";

/* Run `prog args` in directory `dir` (NULL = here); returns the exit status
 * (-1 when it died of a signal), stderr in `out` (stdout to store_stdout.txt). */
static int run_in(const char *dir, const char *prog, const char *fmt, ...)
{
    char args[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    char here[1024];
    if (!getcwd(here, sizeof here))
        return -1;
    return tu_run(out, sizeof out, "cd %s && %s %s 2>&1 >%s/store_stdout.txt", dir ? dir : ".",
                  prog, args, here);
}

/* gransim on the test scene with extra --set options, writing `file`. */
static void simulate(const char *file, const char *sets)
{
    int rc = run_in(NULL, gransim, "%s %s -o %s --force", SCENE, sets, file);
    if (rc != 0)
        fail_msg("gransim %s -o %s: exit %d: %s", sets, file, rc, out);
}

static int exists(hid_t f, const char *path)
{
    char buf[256];
    snprintf(buf, sizeof buf, "%s", path);
    for (char *p = buf + 1;; p++)
        if (*p == '/' || !*p) {
            char c = *p;
            *p = '\0';
            if (H5Lexists(f, buf, H5P_DEFAULT) <= 0)
                return 0;
            if (!c)
                return 1;
            *p = c;
        }
}

/* Shape of a dataset; returns its rank. */
static int shape(hid_t f, const char *path, hsize_t dims[4])
{
    hid_t d = H5Dopen2(f, path, H5P_DEFAULT);
    assert_true(d >= 0);
    hid_t sp = H5Dget_space(d);
    int r = H5Sget_simple_extent_ndims(sp);
    H5Sget_simple_extent_dims(sp, dims, NULL);
    H5Sclose(sp);
    H5Dclose(d);
    return r;
}

/* A whole dataset; float data as our readers see it (h5fill_to_nan: the
 * fill value of fields stored with field_digits is an empty cell). */
static void *read_all(hid_t f, const char *path, hid_t mtype, size_t elsize, size_t *count)
{
    hid_t d = H5Dopen2(f, path, H5P_DEFAULT);
    assert_true(d >= 0);
    hid_t sp = H5Dget_space(d);
    size_t n = (size_t)H5Sget_simple_extent_npoints(sp);
    void *buf = malloc(n * elsize);
    assert_non_null(buf);
    assert_true(H5Dread(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0);
    if (mtype == H5T_NATIVE_FLOAT)
        h5fill_to_nan(buf, n);
    H5Sclose(sp);
    H5Dclose(d);
    *count = n;
    return buf;
}

static int64_t attr_i64(hid_t f, const char *obj, const char *name)
{
    int64_t v = -1;
    hid_t a = H5Aopen_by_name(f, obj, name, H5P_DEFAULT, H5P_DEFAULT);
    assert_true(a >= 0);
    assert_true(H5Aread(a, H5T_NATIVE_INT64, &v) >= 0);
    H5Aclose(a);
    return v;
}

#if H5_VERSION_GE(1, 12, 0)
typedef H5O_info2_t oinfo;
#else
typedef H5O_info_t oinfo;
#endif

static herr_t add_bytes(hid_t obj, const char *name, const oinfo *info, void *user)
{
    /* /checkpoint is the engine's state for --resume, a fixed size per
     * grain and cell, not stored frames: the summary leaves it out too
     * (docs/FORMAT.md) */
    if (info->type != H5O_TYPE_DATASET || !strncmp(name, "checkpoint/", 11))
        return 0;
    hid_t d = H5Oopen(obj, name, H5P_DEFAULT);
    hid_t sp = H5Dget_space(d), t = H5Dget_type(d), dcpl = H5Dget_create_plist(d);
    if (H5Pget_nfilters(dcpl) > 0) /* scale-offset or deflate: what HDF5 stored */
        *(uint64_t *)user += (uint64_t)H5Dget_storage_size(d);
    else
        *(uint64_t *)user += (uint64_t)H5Sget_simple_extent_npoints(sp) * H5Tget_size(t);
    H5Pclose(dcpl);
    H5Tclose(t);
    H5Sclose(sp);
    H5Oclose(d);
    return 0;
}

/* Bytes of data a file holds: every dataset once (hard links are one
 * object) times its element size, or for a filtered dataset the bytes HDF5
 * stored; HDF5 metadata, attributes and /checkpoint not counted. */
static uint64_t data_bytes(const char *path)
{
    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    uint64_t b = 0;
#if H5_VERSION_GE(1, 12, 0)
    H5Ovisit3(f, H5_INDEX_NAME, H5_ITER_NATIVE, add_bytes, &b, H5O_INFO_BASIC);
#elif H5_VERSION_GE(1, 10, 3)
    H5Ovisit2(f, H5_INDEX_NAME, H5_ITER_NATIVE, add_bytes, &b, H5O_INFO_BASIC);
#else
    H5Ovisit(f, H5_INDEX_NAME, H5_ITER_NATIVE, add_bytes, &b);
#endif
    H5Fclose(f);
    return b;
}

static int setup(void **st)
{
    (void)st;
    FILE *f = fopen(SCENE, "w");
    if (!f)
        return -1;
    fputs(scene_text, f);
    fclose(f);
    return 0;
}

/* views = top,height, store = none: the two grids and no particle group;
 * granrender draws both from them. */
static void test_top_height_fields(void **st)
{
    (void)st;
    simulate("store_top.h5", "--set output.views=top,height --set output.store=none");
    hid_t f = H5Fopen("store_top.h5", H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    assert_true(exists(f, "/observables/surface_height/value"));
    assert_true(exists(f, "/observables/mean_height/value"));
    assert_false(exists(f, "/particles/grains/position"));
    assert_false(exists(f, "/particles/grains/velocity"));
    assert_false(exists(f, "/particles/grains/slab"));
    assert_false(exists(f, "/observables/momentum_h"));
    hsize_t d[4];
    assert_int_equal(shape(f, "/observables/surface_height/value", d), 3);
    assert_int_equal(d[0], NFRAME);
    assert_int_equal(d[1], NY);
    assert_int_equal(d[2], NX);
    /* the actual grain count, beside the scene key `particles` */
    assert_int_equal(attr_i64(f, "/parameters/layer", "particles_actual"), NGRAIN);
    /* surface (max z + 1/2) above the mean z, both above the plate */
    size_t ns, nm;
    float *sh = read_all(f, "/observables/surface_height/value", H5T_NATIVE_FLOAT, 4, &ns);
    float *mh = read_all(f, "/observables/mean_height/value", H5T_NATIVE_FLOAT, 4, &nm);
    assert_int_equal(ns, nm);
    size_t finite = 0;
    for (size_t i = 0; i < ns; i++)
        if (isfinite(sh[i])) {
            finite++;
            /* each stored to 10^-2 (field_digits = 2): both may be off by 0.005 */
            assert_true(mh[i] > 0.0f && sh[i] >= mh[i] + 0.5f - 1e-4f - 1e-2f);
        }
    assert_true(finite > ns * 9 / 10); /* N = 6 layer: almost every 1-sigma column holds grains */
    free(sh);
    free(mh);
    H5Fclose(f);
    int rc = run_in(NULL, granrender,
                    "store_top.h5 --layout top,height -o store_top.mp4 --force --quiet");
    if (rc)
        fail_msg("granrender on a fields-only file: exit %d: %s", rc, out);
    avcheck_info ai;
    assert_int_equal(avcheck_read("store_top.mp4", &ai), 0);
    assert_int_equal(ai.frames, NFRAME);
    rc = run_in(NULL, granrender,
                "store_top.h5 --view top --still 1 -o store_top.png --force --quiet");
    assert_int_equal(rc, 0);
}

/* views = side: the slab of grains with |y - slab_y| < w/2, NaN padded, and
 * its int32 count; granrender draws it. */
static void test_side_slab(void **st)
{
    (void)st;
    simulate("store_side.h5", "--set output.views=side --set output.store=none "
                              "--set output.slab_y=2 --set output.slab_width=1");
    hid_t f = H5Fopen("store_side.h5", H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    assert_false(exists(f, "/particles/grains/position"));
    assert_false(exists(f, "/observables/surface_height"));
    hsize_t d[4];
    assert_int_equal(shape(f, "/particles/grains/slab/position/value", d), 3);
    assert_int_equal(d[0], NFRAME);
    size_t nslab = (size_t)d[1];
    assert_true(nslab > 0 && nslab < NGRAIN);
    hid_t cd = H5Dopen2(f, "/particles/grains/slab/count/value", H5P_DEFAULT);
    hid_t ct = H5Dget_type(cd);
    assert_true(H5Tequal(ct, H5T_STD_I32LE) > 0); /* FORMAT.md: int32 */
    H5Tclose(ct);
    H5Dclose(cd);
    size_t nc, np;
    int32_t *cnt = read_all(f, "/particles/grains/slab/count/value", H5T_NATIVE_INT32, 4, &nc);
    float *p = read_all(f, "/particles/grains/slab/position/value", H5T_NATIVE_FLOAT, 4, &np);
    assert_int_equal(nc, NFRAME);
    for (size_t t = 0; t < nc; t++) {
        /* about a quarter of the grains sit in a 1-wide slab of a 4-wide box */
        assert_true(cnt[t] > NGRAIN / 8 && (size_t)cnt[t] <= nslab);
        const float *fp = p + t * nslab * 3;
        for (size_t i = 0; i < nslab; i++) {
            if (i < (size_t)cnt[t]) /* stored to 10^-2 (field_digits = 2): 0.005 of slack */
                assert_true(fabsf(fp[3 * i + 1] - 2.0f) < 0.5f + 0.005f);
            else
                assert_true(isnan(fp[3 * i]));
        }
    }
    free(cnt);
    free(p);
    H5Fclose(f);
    int rc = run_in(NULL, granrender,
                    "store_side.h5 --view side --still 1 -o store_side.png --force --quiet");
    if (rc)
        fail_msg("granrender side from the slab: exit %d: %s", rc, out);
}

/* A view the file cannot serve: one line, exit 2, naming the scene key. */
static void test_unservable_view(void **st)
{
    (void)st;
    int rc = run_in(NULL, granrender, "store_side.h5 --view top -o store_x.mp4 --quiet");
    if (rc != 2 || tu_lines(out) != 1 || !strstr(out, "[output] views = top"))
        fail_msg("granrender --view top of a slab-only file: exit %d, '%s'", rc, out);
    rc = run_in(NULL, granrender, "store_top.h5 --view side -o store_x.mp4 --quiet");
    if (rc != 2 || tu_lines(out) != 1 || !strstr(out, "[output] views = side"))
        fail_msg("granrender --view side of a fields-only file: exit %d, '%s'", rc, out);
}

/* momentum and spacetime fields: stored with their shapes and drawn. */
static void test_momentum_spacetime(void **st)
{
    (void)st;
    simulate("store_ms.h5", "--set output.views=momentum,spacetime --set output.store=none");
    hid_t f = H5Fopen("store_ms.h5", H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    hsize_t d[4];
    assert_int_equal(shape(f, "/observables/momentum_h/value", d), 3);
    assert_int_equal(shape(f, "/observables/momentum_z/value", d), 3);
    assert_int_equal(shape(f, "/observables/spacetime_px/value", d), 2);
    assert_int_equal(d[1], NX);
    assert_false(exists(f, "/particles/grains/position"));
    H5Fclose(f);
    int rc =
        run_in(NULL, granrender,
               "store_ms.h5 --layout momentum,spacetime --still 2 -o store_ms.png --force --quiet");
    if (rc)
        fail_msg("granrender momentum,spacetime: exit %d: %s", rc, out);
}

/* Parse "stored X MB for WHAT; all particles would be Y MB (Z x as much)". */
static double summary_ratio(double *x, double *y)
{
    const char *s = strstr(out, "stored "), *a = strstr(out, "; all particles would be ");
    double z = 0;
    if (!s || !a || sscanf(s, "stored %lf MB for ", x) != 1 ||
        sscanf(a, "; all particles would be %lf MB (%lf x as much)", y, &z) != 2)
        fail_msg("no byte summary in '%s'", out);
    return z;
}

/* Bytes: a top-only store against all particles (positions, velocities,
 * angular velocities, the default store). Per frame all particles are
 * 36 n = 36 N lx ly bytes = 17280 here; the top view is 4 nx ny = 320 bytes
 * of surface_height plus about 136 bytes of scalars every run stores
 * (plate, Gamma, phase, cycle, 10 event counters, one clock): ~38x. So > 20x
 * holds with room for a few more per-frame scalars, and fails as soon as any
 * particle series leaks into a top-only store (that alone makes it < 2x). */
static void test_bytes_saved(void **st)
{
    (void)st;
    simulate("store_t1.h5", "--set output.views=top --set output.store=none");
    double xt, yt, zt = summary_ratio(&xt, &yt);
    simulate("store_all.h5", "--set output.views=none");
    double xa, ya, za = summary_ratio(&xa, &ya);
    assert_true(zt > 20.0);
    assert_true(fabs(za - 1.0) < 0.01); /* all particles stored: nothing saved */
    assert_true(fabs(ya - yt) < 1e-3 * ya);
    /* the files themselves: data bytes, counted by HDF5, agree */
    uint64_t bt = data_bytes("store_t1.h5"), ba = data_bytes("store_all.h5");
    double ratio = (double)ba / (double)bt;
    if (!(ratio > 20.0))
        fail_msg("all-particles file holds %llu data bytes, top-only %llu: only %.1fx",
                 (unsigned long long)ba, (unsigned long long)bt, ratio);
    /* h5s_bytes counts what was written (the summary), the file holds it */
    assert_true(fabs(1e6 * xt - (double)bt) < 0.01 * (double)bt + 100.0);
}

/* gransim --movie: an MP4 of frames_per_cycle * cycles + 1 frames at the
 * asked size, and no sim.h5 (a fresh directory stays empty but for it). */
static void test_insitu_movie(void **st)
{
    (void)st;
    mkdir("store_insitu", 0777);
    unlink("store_insitu/sim.h5");
    unlink("store_insitu/movie.mp4");
    char here[1024], prog[1200], scene_path[1200];
    assert_non_null(getcwd(here, sizeof here));
    snprintf(prog, sizeof prog, "%s", gransim);
    snprintf(scene_path, sizeof scene_path, "%s/" SCENE, here);
    int rc = run_in("store_insitu", prog, "%s --movie movie.mp4 --layout top,side --size 640x240",
                    scene_path);
    if (rc)
        fail_msg("gransim --movie: exit %d: %s", rc, out);
    assert_non_null(strstr(out, "nothing stored"));
    struct stat sb;
    assert_int_not_equal(stat("store_insitu/sim.h5", &sb), 0);
    avcheck_info ai;
    assert_int_equal(avcheck_read("store_insitu/movie.mp4", &ai), 0);
    assert_int_equal(ai.frames, NFRAME);
    assert_int_equal(ai.width, 640);
    assert_int_equal(ai.height, 240);
    assert_int_equal(ai.decode_errors, 0);
    /* with -o as well: the movie and the store (and --no-axes taken) */
    rc = run_in("store_insitu", prog,
                "%s --movie movie.mp4 --view height -o both.h5 --force "
                "--no-axes --set output.views=height --set output.store=none",
                scene_path);
    if (rc)
        fail_msg("gransim --movie -o --no-axes: exit %d: %s", rc, out);
    assert_int_equal(stat("store_insitu/both.h5", &sb), 0);
    assert_int_equal(avcheck_read("store_insitu/movie.mp4", &ai), 0);
    assert_int_equal(ai.frames, NFRAME);
}

static void test_movie_bad_options(void **st)
{
    (void)st;
    static const struct {
        const char *args, *what;
    } bad[] = {
        {"--movie m.mp4 --view bogus", "unknown view"},
        {"--movie m.avi", "must end in .mp4"},
        {"--movie m.mp4 --size 321x240", "--size"},
        {"--movie m.mp4 --range 2:1", "--range"},
        {"--view top", "go with --movie"},
        {"--no-axes", "go with --movie"},
        {"--movie", "needs a value"},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        int rc = run_in(NULL, gransim, "%s %s", SCENE, bad[k].args);
        if (rc != 2 || tu_lines(out) != 1 || !strstr(out, bad[k].what))
            fail_msg("gransim %s: exit %d, '%s' (wanted 2 and '%s')", bad[k].args, rc, out,
                     bad[k].what);
    }
}

/* h5store directly: an int32 count series and a float field beside no
 * particle series; the byte counts add up and match the file. */
static void test_h5store_api(void **st)
{
    (void)st;
    static scene sc;
    scene_defaults(&sc);
    sc.store = 0;
    sc.field_digits = -1; /* unfiltered: the byte counts are exact data bytes */
    h5s_geom g = {.n = 10,
                  .edges = {4, 2, 0},
                  .boundary = {"periodic", "periodic", "none"},
                  .frequency = 0.5,
                  .period = 2.0};
    char err[256];
    h5s *h = h5s_create("store_api.h5", 1, &sc, &g, NULL, err, sizeof err);
    assert_non_null(h);
    size_t dims[2] = {2, 4};
    double cell[2] = {1, 1}, org[2] = {0, 0};
    int fid = h5s_add_field(h, "surface_height", 2, dims, cell, org, err, sizeof err);
    int cid = h5s_add_count(h, "/particles/grains/slab/count", err, sizeof err);
    assert_true(fid >= 0 && cid >= 0);
    assert_int_equal(h5s_set_field(h, cid, (const float[8]){0}), 1); /* a count is no field */
    assert_int_equal(h5s_set_count(h, fid, 3), 1);
    float grid[8] = {1, 2, 3, 4, 5, 6, 7, NAN};
    sim_frame fr = {.n = 10, .plate_z = 0.1, .gamma = 7.0};
    for (int t = 0; t < 3; t++) {
        fr.index = t;
        fr.time = t;
        assert_int_equal(h5s_set_field(h, fid, grid), 0);
        assert_int_equal(h5s_set_count(h, cid, 5 + t), 0);
        assert_int_equal(h5s_write_frame(h, &fr, err, sizeof err), 0);
    }
    /* every declared field needs data at every frame */
    assert_int_not_equal(h5s_write_frame(h, &fr, err, sizeof err), 0);
    assert_non_null(strstr(err, "no data"));
    h5s_usage u;
    h5s_usage_get(h, &u);
    assert_int_equal(u.particles, 0);
    assert_int_equal(u.fields, 3 * (8 * 4 + 4));
    assert_int_equal(u.total, u.particles + u.fields + u.other);
    assert_int_equal(u.total, h5s_bytes(h));
    /* too late for another field */
    assert_int_equal(h5s_add_field(h, "mean_height", 2, dims, cell, org, err, sizeof err), -1);
    assert_int_equal(h5s_close(h, 1, err, sizeof err), 0);
    hid_t f = H5Fopen("store_api.h5", H5F_ACC_RDONLY, H5P_DEFAULT);
    assert_true(f >= 0);
    assert_false(exists(f, "/particles/grains/position"));
    size_t n;
    int32_t *c = read_all(f, "/particles/grains/slab/count/value", H5T_NATIVE_INT32, 4, &n);
    assert_int_equal(n, 3);
    assert_int_equal(c[2], 7);
    free(c);
    H5Fclose(f);
    /* the data the file holds: the counted bytes (the box edges are a per-frame
     * element, [T][3][3], counted with the other per-frame scalars) */
    assert_int_equal(data_bytes("store_api.h5"), u.total);
}

/* [output] field_digits (default 2): fields pass HDF5's scale-offset filter.
 * Asserted on a 32 x 32 field of 100 frames, values in [0, 16) with one
 * empty (NaN) cell per frame:
 *  - read back, every value is within 0.5e-2 of what was written (D-scale
 *    rounds to 10^-2; 4e-6 of slack, two float32 ulps at 16);
 *  - the empty cell reads as the fill value H5FILL_EMPTY, and h5fill_to_nan
 *    makes it NaN again; no other cell becomes NaN;
 *  - it is stored in under 0.45 of the raw 4 bytes a value: 1600 levels
 *    need 11 bits (0.34), plus the filter's per-chunk parameters;
 *  - the usage counts what HDF5 stored, and the file agrees;
 *  - with field_digits = -1 the same data read back bit for bit, NaN too. */
static void test_field_digits(void **st)
{
    (void)st;
    enum { GX = 32, GY = 32, GT = 100 };
    static float grid[GT][GY * GX], back[GT][GY * GX];
    for (int t = 0; t < GT; t++)
        for (int c = 0; c < GY * GX; c++)
            grid[t][c] = (float)(8.0 + 7.9 * sin(0.37 * c + 0.11 * t) * cos(0.05 * c));
    for (int t = 0; t < GT; t++)
        grid[t][(7 * t) % (GY * GX)] = NAN;
    for (int digits = 2; digits >= -1; digits -= 3) {
        static scene sc;
        scene_defaults(&sc);
        sc.store = 0;
        sc.field_digits = digits;
        h5s_geom g = {.n = 10,
                      .edges = {GX, GY, 0},
                      .boundary = {"periodic", "periodic", "none"},
                      .frequency = 0.5,
                      .period = 2.0};
        char err[256];
        h5s *h = h5s_create("store_digits.h5", 1, &sc, &g, NULL, err, sizeof err);
        assert_non_null(h);
        size_t dims[2] = {GY, GX};
        double cell[2] = {1, 1}, org[2] = {0, 0};
        int fid = h5s_add_field(h, "surface_height", 2, dims, cell, org, err, sizeof err);
        assert_true(fid >= 0);
        sim_frame fr = {.n = 10};
        for (int t = 0; t < GT; t++) {
            fr.index = t;
            fr.time = t;
            assert_int_equal(h5s_set_field(h, fid, grid[t]), 0);
            assert_int_equal(h5s_write_frame(h, &fr, err, sizeof err), 0);
        }
        h5s_usage u;
        h5s_usage_get(h, &u);
        assert_int_equal(h5s_close(h, 1, err, sizeof err), 0);
        hid_t f = H5Fopen("store_digits.h5", H5F_ACC_RDONLY, H5P_DEFAULT);
        assert_true(f >= 0);
        hid_t d = H5Dopen2(f, "/observables/surface_height/value", H5P_DEFAULT);
        assert_true(H5Dread(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, back) >= 0);
        uint64_t stored = (uint64_t)H5Dget_storage_size(d);
        H5Dclose(d);
        H5Fclose(f);
        double maxerr = 0;
        int empty = 0, nan_else = 0;
        for (int t = 0; t < GT; t++)
            for (int c = 0; c < GY * GX; c++) {
                if (isnan(grid[t][c])) {
                    empty += digits >= 0 ? back[t][c] == H5FILL_EMPTY : isnan(back[t][c]);
                    continue;
                }
                nan_else += isnan(back[t][c]);
                maxerr = fmax(maxerr, fabs(back[t][c] - grid[t][c]));
            }
        double raw = (double)GT * GY * GX * sizeof(float);
        print_message("field_digits %d: max error %.3g, stored %.3f of raw\n", digits, maxerr,
                      (double)stored / raw);
        assert_int_equal(empty, GT);
        assert_int_equal(nan_else, 0);
        if (digits >= 0) {
            assert_true(maxerr <= 0.5e-2 + 4e-6);
            assert_true((double)stored < 0.45 * raw);
            assert_int_equal(u.fields, stored);
            h5fill_to_nan(back[0], (size_t)GT * GY * GX);
            for (int t = 0; t < GT; t++)
                assert_true(isnan(back[t][(7 * t) % (GY * GX)]));
        } else {
            assert_true(maxerr == 0.0);
            assert_int_equal(u.fields, raw);
        }
    }
}

/* A store read back gives the layer_geom of the scene that wrote it
 * (engine/geom.h), every member but gamma_max (not in the file: NaN), for a
 * 3D box with its views' places moved, a 2D layer, a cylinder and a
 * hardsphere cube (period 1 in both). */
static void test_geom_roundtrip(void **st)
{
    (void)st;
    static const char *const sets[][8] = {
        {"output.views=top,side,spacetime", "output.field_cell=2", "output.slab_y=1.5",
         "output.slab_width=2", "output.spacetime_y=1", "output.spacetime_width=3",
         "drive.protocol=ramp 5 to 7 until 1, then 7"},
        {"layer.dimension=2", "layer.lx=30", "output.views=side"},
        {"layer.geometry=cylinder", "layer.diameter=9", "layer.depth=3", "drive.fstar=0.7",
         "output.views=top"},
        {"layer.geometry=hardsphere", "layer.particles=200", "output.views=none"},
    };
    for (size_t k = 0; k < sizeof sets / sizeof sets[0]; k++) {
        char args[1024] = "", err[256];
        int nset = 0;
        for (; nset < 8 && sets[k][nset]; nset++)
            snprintf(args + strlen(args), sizeof args - strlen(args), " --set '%s'", sets[k][nset]);
        simulate("store_geom.h5", args);
        static scene sc;
        scene_defaults(&sc);
        assert_int_equal(scene_load(&sc, SCENE, sets[k], nset, err, sizeof err), 0);
        layer_geom w;
        geom_from_scene(&sc, &w);
        h5r *r = h5r_open("store_geom.h5", err, sizeof err);
        if (!r)
            fail_msg("%s", err);
        const layer_geom *g = &h5r_get_info(r)->geom;
        print_message("scene %zu: %d-D%s %g x %g, N %g, cell %g, T %g\n", k, g->dimension,
                      g->cylinder ? " cylinder" : "", g->lx, g->ly, g->depth, g->field_cell,
                      g->period);
        assert_int_equal(g->dimension, w.dimension);
        assert_int_equal(g->cylinder, w.cylinder);
        const double got[] = {g->lx,     g->ly,         g->depth,       g->field_cell,
                              g->slab_y, g->slab_width, g->spacetime_y, g->spacetime_width,
                              g->gamma,  g->fstar,      g->period};
        const double want[] = {w.lx,     w.ly,         w.depth,       w.field_cell,
                               w.slab_y, w.slab_width, w.spacetime_y, w.spacetime_width,
                               w.gamma,  w.fstar,      w.period};
        for (size_t i = 0; i < sizeof got / sizeof got[0]; i++)
            if (!(got[i] == want[i]))
                fail_msg("scene %zu: member %zu reads %.17g, the scene says %.17g", k, i, got[i],
                         want[i]);
        assert_true(isnan(g->gamma_max));
        h5r_close(r);
    }
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: test_store GRANSIM GRANRENDER\n");
        return 2;
    }
    gransim = argv[1];
    granrender = argv[2];
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_top_height_fields), cmocka_unit_test(test_side_slab),
        cmocka_unit_test(test_unservable_view),   cmocka_unit_test(test_momentum_spacetime),
        cmocka_unit_test(test_bytes_saved),       cmocka_unit_test(test_insitu_movie),
        cmocka_unit_test(test_movie_bad_options), cmocka_unit_test(test_h5store_api),
        cmocka_unit_test(test_field_digits),      cmocka_unit_test(test_geom_roundtrip),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
