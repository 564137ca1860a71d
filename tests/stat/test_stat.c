/* Tests of granstat (tools/granstat.c, analysis/stat_*.c) on synthetic stores with
 * known answers. Each test writes a sim.h5 in the docs/FORMAT.md layout with
 * the HDF5 C API, runs the granstat given as argv[1] on it, and checks what it
 * prints or writes. Library-level checks call stat_spec / stat_phase directly.
 *
 *   test_stat path/to/granstat
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "stat_phase.h"
#include "stat_spec.h"
#include "testutil.h"

#include <hdf5.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define PI 3.14159265358979323846

static const char *granstat_path;
static char tmpdir[256];

/* ------------------------------------------------------------ a tiny writer */

typedef struct synth {
    int dimension;
    double lx, ly, depth, fstar, gamma, period;
    int64_t frames;
    double frames_per_cycle;
    int64_t n;           /* grains; 0: no particle group */
    const float *pos;    /* [frames][n][3] */
    int nx, ny;          /* mean_height field; 0: none */
    const float *field;  /* [frames][ny][nx] */
    const double *plate; /* [frames]; NULL: 0 */
} synth;

static void attr_double(hid_t loc, const char *name, double v)
{
    hid_t s = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(loc, name, H5T_NATIVE_DOUBLE, s, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_DOUBLE, &v);
    H5Aclose(a);
    H5Sclose(s);
}

static void attr_string(hid_t loc, const char *name, const char *v)
{
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, H5T_VARIABLE);
    hid_t s = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(loc, name, t, s, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, t, &v);
    H5Aclose(a);
    H5Sclose(s);
    H5Tclose(t);
}

static void dataset(hid_t loc, const char *name, hid_t type, int rank, const hsize_t *dims,
                    const void *data)
{
    hid_t s = H5Screate_simple(rank, dims, NULL);
    hid_t d = H5Dcreate2(loc, name, type, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    assert_true(d >= 0);
    H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
    H5Dclose(d);
    H5Sclose(s);
}

/* An H5MD time series group {step, time, value} with double values. */
static void series(hid_t file, const char *path, const synth *y, const double *value)
{
    hid_t g = H5Gcreate2(file, path, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    hsize_t T = (hsize_t)y->frames;
    int64_t *step = malloc(T * sizeof *step);
    double *time = malloc(T * sizeof *time);
    for (hsize_t i = 0; i < T; i++) {
        step[i] = (int64_t)i;
        time[i] = i * y->period / y->frames_per_cycle;
    }
    dataset(g, "step", H5T_NATIVE_INT64, 1, &T, step);
    dataset(g, "time", H5T_NATIVE_DOUBLE, 1, &T, time);
    dataset(g, "value", H5T_NATIVE_DOUBLE, 1, &T, value);
    H5Gclose(g);
    free(step);
    free(time);
}

static void write_store(const char *path, const synth *y)
{
    hid_t f = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    assert_true(f >= 0);
    hid_t g = H5Gcreate2(f, "/h5md", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Gclose(g);
    g = H5Gcreate2(f, "/parameters", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Gclose(g);
    g = H5Gcreate2(f, "/parameters/layer", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    attr_double(g, "dimension", y->dimension);
    attr_double(g, "depth", y->depth);
    attr_double(g, "lx", y->lx);
    attr_double(g, "ly", y->ly);
    attr_string(g, "geometry", "periodic");
    H5Gclose(g);
    g = H5Gcreate2(f, "/parameters/drive", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    attr_double(g, "fstar", y->fstar);
    attr_double(g, "gamma", y->gamma);
    attr_double(g, "period", y->period);
    attr_double(g, "frequency", 1 / y->period);
    H5Gclose(g);
    g = H5Gcreate2(f, "/parameters/output", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    attr_double(g, "field_cell", 1.0);
    attr_double(g, "frames_per_cycle", y->frames_per_cycle);
    H5Gclose(g);
    H5Gclose(H5Gcreate2(f, "/particles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    H5Gclose(H5Gcreate2(f, "/particles/grains", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    g = H5Gcreate2(f, "/particles/grains/box", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    double edges[3] = {y->lx, y->ly, 0};
    hsize_t three = 3;
    dataset(g, "edges", H5T_NATIVE_DOUBLE, 1, &three, edges);
    H5Gclose(g);
    H5Gclose(H5Gcreate2(f, "/observables", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    hsize_t T = (hsize_t)y->frames;
    double *v = calloc(T, sizeof *v);
    if (y->plate)
        memcpy(v, y->plate, T * sizeof *v);
    series(f, "/observables/plate_position", y, v);
    for (hsize_t i = 0; i < T; i++)
        v[i] = i / y->frames_per_cycle;
    series(f, "/observables/cycle", y, v);
    for (hsize_t i = 0; i < T; i++)
        v[i] = v[i] - floor(v[i]);
    series(f, "/observables/phase", y, v);
    for (hsize_t i = 0; i < T; i++)
        v[i] = y->gamma;
    series(f, "/observables/gamma", y, v);
    free(v);
    if (y->n) {
        series(f, "/particles/grains/position", y, (double[1024]){0}); /* replaced below */
        H5Ldelete(f, "/particles/grains/position/value", H5P_DEFAULT);
        hsize_t dims[3] = {T, (hsize_t)y->n, 3};
        hid_t pg = H5Gopen2(f, "/particles/grains/position", H5P_DEFAULT);
        dataset(pg, "value", H5T_NATIVE_FLOAT, 3, dims, y->pos);
        H5Gclose(pg);
    }
    if (y->nx) {
        series(f, "/observables/mean_height", y, (double[1024]){0});
        H5Ldelete(f, "/observables/mean_height/value", H5P_DEFAULT);
        hid_t mg = H5Gopen2(f, "/observables/mean_height", H5P_DEFAULT);
        hsize_t dims[3] = {T, (hsize_t)y->ny, (hsize_t)y->nx};
        dataset(mg, "value", H5T_NATIVE_FLOAT, 3, dims, y->field);
        double cell[2] = {y->lx / y->nx, y->ly / y->ny}, origin[2] = {0, 0};
        hsize_t two = 2;
        hid_t s = H5Screate_simple(1, &two, NULL);
        hid_t a = H5Acreate2(mg, "cell", H5T_NATIVE_DOUBLE, s, H5P_DEFAULT, H5P_DEFAULT);
        H5Awrite(a, H5T_NATIVE_DOUBLE, cell);
        H5Aclose(a);
        a = H5Acreate2(mg, "origin", H5T_NATIVE_DOUBLE, s, H5P_DEFAULT, H5P_DEFAULT);
        H5Awrite(a, H5T_NATIVE_DOUBLE, origin);
        H5Aclose(a);
        H5Sclose(s);
        H5Gclose(mg);
    }
    H5Fclose(f);
}

/* Run granstat with arguments; capture stdout and stderr into out. Returns exit status. */
static int run(char *out, size_t outlen, const char *fmt, ...)
{
    char args[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    return tu_run(out, outlen, "'%s' %s 2>&1", granstat_path, args);
}

static void tmp_path(char *buf, size_t len, const char *name)
{
    snprintf(buf, len, "%s/%s", tmpdir, name);
}

/* A 3D periodic layer stored as a mean_height field only, nx x ny cells of 1
 * sigma, one frame per cycle (N = 6, f* = 0.9, Gamma = 7.2). */
static void field_store(const char *path, int nx, int ny, int frames, const float *field)
{
    synth y = {.dimension = 3,
               .lx = nx,
               .ly = ny,
               .depth = 6,
               .fstar = 0.9,
               .gamma = 7.2,
               .period = 2.72,
               .frames = frames,
               .frames_per_cycle = 1,
               .nx = nx,
               .ny = ny,
               .field = field};
    write_store(path, &y);
}

/* Store field (frames of nx x ny cells; freed here) as NAME.h5, run
 * "granstat NAME.h5 ARGS -o NAME.csv" (exit 0 asserted; its stdout in out),
 * and return the CSV opened past its header line; the store's path in path. */
static FILE *field_run_csv(const char *name, int nx, int ny, int frames, float *field,
                           const char *args, char *path, size_t plen, char *out, size_t outlen)
{
    char file[128], csv[512], header[512];
    snprintf(file, sizeof file, "%s.h5", name);
    tmp_path(path, plen, file);
    snprintf(file, sizeof file, "%s.csv", name);
    tmp_path(csv, sizeof csv, file);
    field_store(path, nx, ny, frames, field);
    free(field);
    assert_int_equal(run(out, outlen, "'%s' %s -o '%s'", path, args, csv), 0);
    FILE *f = fopen(csv, "r");
    assert_non_null(f);
    assert_non_null(fgets(header, sizeof header, f));
    return f;
}

/* ------------------------------------------------------------ tests */

/* Quasi-2D layer Lx = 200, Ly = 1 whose top surface is 6 + 1.5 sin(2 pi x / lambda):
 * one column of grains per unit cell in x, stacked from the plate, the top grain
 * placed so that its top (z + 1/2) is the surface exactly. */
static void sine_store_two(const char *path, double lambda, double lambda2, int switch_frame,
                           int frames);

static void sine_store(const char *path, double lambda, int frames)
{
    sine_store_two(path, lambda, lambda, frames, frames);
}

/* The same layer with wavelength lambda before frame switch_frame and lambda2
 * from it on (4 frames per cycle: frame f is in cycle f / 4). */
static void sine_store_two(const char *path, double lambda, double lambda2, int switch_frame,
                           int frames)
{
    const double lx = 200;
    const int nx = 200, per = 8;
    int64_t n = (int64_t)nx * per;
    float *pos = malloc((size_t)frames * n * 3 * sizeof *pos);
    for (int fr = 0; fr < frames; fr++)
        for (int i = 0; i < nx; i++) {
            double x = i + 0.5;
            double lam = fr < switch_frame ? lambda : lambda2;
            double top = 6 + 1.5 * sin(2 * PI * x / lam + 0.3 * fr);
            for (int k = 0; k < per; k++) {
                float *p = pos + ((size_t)fr * n + (size_t)i * per + k) * 3;
                /* Grains evenly between the bottom (z = 1/2) and the top grain. */
                double z = 0.5 + (top - 1.0) * k / (per - 1);
                p[0] = (float)x;
                p[1] = 0.5f;
                p[2] = (float)z;
            }
        }
    synth y = {.dimension = 3,
               .lx = lx,
               .ly = 1,
               .depth = 6,
               .fstar = 0.9,
               .gamma = 6.6,
               .period = 2.72,
               .frames = frames,
               .frames_per_cycle = 4,
               .n = n,
               .pos = pos};
    write_store(path, &y);
    free(pos);
}

static void test_psd_sine_commensurate(void **state)
{
    (void)state;
    char path[512], out[16384];
    tmp_path(path, sizeof path, "sine_a.h5");
    /* lambda = 200/14: exactly 14 periods in the box. */
    sine_store(path, 200.0 / 14, 4);
    assert_int_equal(run(out, sizeof out, "'%s' psd", path), 0);
    double lam = tu_value_after(out, "lambda: ");
    /* A mode that fits the box lands in one bin exactly (no leakage): only the
     * float storage of positions (~1e-7 relative) separates it from 14.2857. */
    assert_true(fabs(lam - 200.0 / 14) < 1e-3);
}

static void test_psd_sine_between_bins(void **state)
{
    (void)state;
    char path[512], out[16384];
    tmp_path(path, sizeof path, "sine_b.h5");
    /* lambda = 13: 15.38 periods, between the bins m = 15 and 16. */
    sine_store(path, 13.0, 4);
    assert_int_equal(run(out, sizeof out, "'%s' psd", path), 0);
    double lam = tu_value_after(out, "lambda: ");
    /* The parabola through log P refines the peak within its bin; with the
     * leakage of an unwindowed transform it is good to a half bin, dk/2 =
     * pi/Lx, i.e. dlambda = lambda^2 (dk/2) / (2 pi) = lambda^2/(2 Lx) = 0.42. */
    assert_true(fabs(lam - 13.0) < 13.0 * 13.0 / (2 * 200.0));
}

/* wavelength --every: one spectrum per window. The layer's wavelength is
 * 200/14 for cycles 0-4 and 200/10 for cycles 4-8 (both fit the box: each
 * lands in one bin, see test_psd_sine_commensurate), so windows of 4 cycles
 * must give each exactly and --to 4 the first; windows of 8 would mix them;
 * com --to keeps the frames before its cycle.
 * Options where they do not act, and a window longer than the run, exit 2. */
static void test_wavelength_every(void **state)
{
    (void)state;
    char path[512], csv[512], out[16384], line[512];
    tmp_path(path, sizeof path, "sine_two.h5");
    tmp_path(csv, sizeof csv, "sine_two.csv");
    sine_store_two(path, 200.0 / 14, 200.0 / 10, 16, 32);
    assert_int_equal(run(out, sizeof out, "'%s' wavelength --every 4 -o '%s'", path, csv), 0);
    assert_non_null(strstr(out, "windows: 2 of 4 cycles from cycle 0"));
    FILE *f = fopen(csv, "r");
    assert_non_null(f);
    assert_non_null(fgets(line, sizeof line, f));
    assert_non_null(strstr(line, "cycle_from,cycle_to,frames,k0,lambda,"));
    double want[2] = {200.0 / 14, 200.0 / 10};
    for (int w = 0; w < 2; w++) {
        double c0, c1, k0, lam;
        int fr;
        assert_non_null(fgets(line, sizeof line, f));
        assert_int_equal(sscanf(line, "%lf,%lf,%d,%lf,%lf", &c0, &c1, &fr, &k0, &lam), 5);
        assert_true(c0 == 4 * w && c1 == 4 * w + 4);
        assert_int_equal(fr, 16); /* 4 frames per cycle, every phase */
        assert_true(fabs(lam - want[w]) < 1e-3);
    }
    assert_null(fgets(line, sizeof line, f));
    fclose(f);
    assert_int_equal(run(out, sizeof out, "'%s' wavelength --to 4", path), 0);
    assert_true(fabs(tu_value_after(out, "lambda: ") - want[0]) < 1e-3);
    assert_int_equal(run(out, sizeof out, "'%s' com --every 4", path), 2);
    assert_non_null(strstr(out, "--every: only for wavelength"));
    assert_int_equal(run(out, sizeof out, "'%s' wavelength --every 9", path), 2);
    assert_non_null(strstr(out, "no whole window"));
    assert_int_equal(run(out, sizeof out, "'%s' wavelength --from 5 --to 3", path), 2);
    /* com --from 2 --to 5: the frames of cycles 2 <= c < 5, 4 per cycle (t/T
     * 2.00 .. 4.75), a CSV row each after the header. */
    assert_int_equal(run(out, sizeof out, "'%s' com --from 2 --to 5 -o '%s'", path, csv), 0);
    f = fopen(csv, "r");
    assert_non_null(f);
    int rows = -1;
    double t, tmin = 1e9, tmax = -1e9;
    while (fgets(line, sizeof line, f))
        if (rows++ >= 0 && sscanf(line, "%lf", &t) == 1) {
            tmin = fmin(tmin, t);
            tmax = fmax(tmax, t);
        }
    fclose(f);
    assert_int_equal(rows, 12);
    assert_true(fabs(tmin - 2.0) < 1e-9 && fabs(tmax - 4.75) < 1e-9);
}

/* The library's surfaces: top = max z + 1/2, bottom = min z - 1/2, gaps filled. */
static void test_surfaces_and_gaps(void **state)
{
    (void)state;
    float xyz[] = {0.5f, 0, 1.0f, 0.5f, 0, 3.0f, 2.5f, 0, 2.0f};
    double top[4], bot[4];
    int empty = spec_surfaces(xyz, 3, 4.0, 4, 0.25, top, bot);
    assert_int_equal(empty, 2);
    assert_true(fabs(top[0] - 3.25) < 1e-12); /* 3 + 1/2 - z_p */
    assert_true(fabs(bot[0] - 0.25) < 1e-12); /* 1 - 1/2 - z_p */
    assert_true(fabs(top[2] - 2.25) < 1e-12);
    /* Bin 1 lies between bins 0 and 2, bin 3 between 2 and 0 (periodic). */
    assert_true(fabs(top[1] - 2.75) < 1e-12);
    assert_true(fabs(top[3] - 2.75) < 1e-12);
}

/* The PSD's normalisation (stat_spec.h): sum over the two-sided spectrum of
 * P dk / (2 pi) is the variance of h. Exact up to rounding (1e-12 relative). */
static void test_psd_parseval(void **state)
{
    (void)state;
    enum { n = 64 };
    const double L = 40;
    double h[n], mean = 0, var = 0;
    for (int i = 0; i < n; i++) {
        h[i] = sin(0.37 * i * i) + 0.5 * cos(1.3 * i); /* deterministic, broadband */
        mean += h[i] / n;
    }
    for (int i = 0; i < n; i++)
        var += (h[i] - mean) * (h[i] - mean) / n;
    spec_acc *sp;
    char err[256];
    assert_int_equal(spec_acc_create(n, 1, L, 1, &sp, err, sizeof err), 0);
    spec_acc_add(sp, h);
    int len = spec_acc_len(sp);
    assert_int_equal(len, n / 2 + 1);
    double k[n / 2 + 1], p[n / 2 + 1];
    assert_int_equal(spec_acc_result(sp, k, p), 0);
    double sum = p[0] + p[n / 2];
    for (int m = 1; m < n / 2; m++)
        sum += 2 * p[m]; /* m and -m */
    double dk = 2 * PI / L;
    assert_true(fabs(sum * dk / (2 * PI) - var) < 1e-12 * var);
    spec_acc_destroy(sp);
}

/* A 3D layer stored as mean_height fields only (64 x 64 cells, one frame per cycle
 * at phase 0) with a planted phase bubble: h = 3 + (-1)^c A s(x, y, c), s = -1
 * inside a disc of radius R(c) = R0 - v c about (32, 32), +1 outside. The staggered
 * signal (-1)^c [h_c - (h_{c-1} + h_{c+1})/2] = A [s_c + (s_{c-1} + s_{c+1})/2]
 * has the sign of s_c everywhere for a shrinking disc, so the bubble granstat
 * finds in cycle c is exactly the cells inside R(c). */
static void test_bubble_shrinking(void **state)
{
    (void)state;
    const int nx = 64, ny = 64, C = 22;
    const double R0 = 20, v = 1.25, A = 0.4;
    float *field = malloc((size_t)C * nx * ny * sizeof *field);
    for (int c = 0; c < C; c++) {
        double R = R0 - v * c;
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++) {
                double dx = i + 0.5 - 32, dy = j + 0.5 - 32;
                double s = (R > 0 && dx * dx + dy * dy < R * R) ? -1 : 1;
                field[((size_t)c * ny + j) * nx + i] = (float)(3 + (c % 2 ? -1 : 1) * A * s);
            }
    }
    char path[512], out[16384];
    FILE *f = field_run_csv("bubble", nx, ny, C, field, "bubbles --smooth 0 --min-area 2", path,
                            sizeof path, out, sizeof out);
    assert_non_null(strstr(out, "0 nucleated"));
    double sc = 0, sr = 0, scc = 0, scr = 0;
    int m = 0, last = -1;
    long long cyc;
    int id;
    double area, cx, cy;
    while (fscanf(f, "%lld,%d,%lf,%lf,%lf", &cyc, &id, &area, &cx, &cy) == 5) {
        double R = R0 - v * cyc;
        assert_int_equal(id, 1); /* one bubble, tracked under one id */
        /* Cells are counted by their centres: only those within half a cell
         * diagonal (sqrt(2)/2) of the circle can be misjudged, an annulus of
         * area 2 pi R sqrt(2)/2; the true error is far smaller on average. */
        assert_true(fabs(area - PI * R * R) <= sqrt(2) * PI * R + 2);
        assert_true(fabs(cx - 32) < 0.5 && fabs(cy - 32) < 0.5);
        if (R >= 3) { /* the fit uses radii that span several cells */
            double r = sqrt(area / PI);
            sc += cyc;
            sr += r;
            scc += (double)cyc * cyc;
            scr += cyc * r;
            m++;
        }
        last = (int)cyc;
    }
    fclose(f);
    /* Shrink rate: slope of the equivalent radius sqrt(area/pi) against cycle.
     * Each radius is good to ~0.1 cell (the Gauss-circle error of the area
     * divided by 2 pi R); over ~14 cycles the slope is good to ~0.02/cycle. */
    double slope = (m * scr - sc * sr) / (m * scc - sc * sc);
    assert_true(m >= 10);
    assert_true(fabs(slope + v) < 0.05);
    /* granstat's own fit (all its cycles, the smallest radii too): the
     * radius falls at a constant rate here, so the radius line fits better
     * than the area line. Same ~0.05 tolerance: the last radii, 1-3 cells,
     * carry the largest relative error but weigh little in 16 points. */
    double rs = tu_value_after(out, "d sqrt(A/pi)/dc = ");
    double r2a = tu_value_after(out, "per cycle (r^2 "),
           r2r = tu_value_after(out, "sigma per cycle (r^2 ");
    assert_true(fabs(rs + v) < 0.05);
    assert_true(r2r > r2a);
    /* Gone when R < ~1: the last cycle with >= 2 cells is 15 (R = 1.25 holds the
     * 4 cells about the centre); the stagger needs cycle c + 1, so the last
     * analysed cycle is C - 2 = 20. */
    assert_int_equal(last, 15);
}

/* Quasi-2D layer Lx = 100, Ly = 2 with two domains: phase + on x < 20 and
 * x >= 70, - between, i.e. straight kinks at x = 20 and x = 70. Each column's
 * grains sit at centre-of-mass height h = 3 + (-1)^c A p(x) + a cos(k x)
 * cos(pi c / 2), the last term an f/4 pattern of wavelength 12.5 (period 4T),
 * which the smoothing over one wavelength has to remove. */
static void test_two_domains_kinks(void **state)
{
    (void)state;
    const int nx = 100, C = 12, per = 2;
    const double A = 0.5, a = 0.25, lam = 12.5;
    int64_t n = (int64_t)nx * per;
    float *pos = malloc((size_t)C * n * 3 * sizeof *pos);
    for (int c = 0; c < C; c++)
        for (int i = 0; i < nx; i++) {
            double x = i + 0.5;
            double p = (x < 20 || x >= 70) ? 1 : -1;
            double h = 3 + (c % 2 ? -1 : 1) * A * p + a * cos(2 * PI * x / lam) * cos(PI * c / 2);
            for (int k = 0; k < per; k++) {
                float *q = pos + ((size_t)c * n + (size_t)i * per + k) * 3;
                q[0] = (float)x;
                q[1] = (float)(k + 0.5);
                q[2] = (float)h;
            }
        }
    char path[512], csv[512], out[16384];
    tmp_path(path, sizeof path, "kink.h5");
    tmp_path(csv, sizeof csv, "kink.csv");
    synth y = {.dimension = 3,
               .lx = nx,
               .ly = 2,
               .depth = 6,
               .fstar = 0.9,
               .gamma = 7.2,
               .period = 2.72,
               .frames = C,
               .frames_per_cycle = 1,
               .n = n,
               .pos = pos};
    write_store(path, &y);
    free(pos);
    assert_int_equal(run(out, sizeof out, "'%s' phase --smooth 12.5 -o '%s'", path, csv), 0);
    FILE *f = fopen(csv, "r");
    assert_non_null(f);
    char line[512];
    assert_non_null(fgets(line, sizeof line, f));
    int rows = 0;
    while (fgets(line, sizeof line, f)) {
        long long cyc;
        int nk;
        double k1, k2;
        assert_int_equal(sscanf(line, "%lld,%d,%lf %lf", &cyc, &nk, &k1, &k2), 4);
        assert_int_equal(nk, 2);
        /* The box mean of a step is symmetric about it, so the zero crossing is
         * at the kink; the pattern's residue after a 13-cell box over a 12.5
         * wavelength is < 0.04 a, which moves it by < 0.04 a / (2A/13) = 0.13. */
        assert_true(fabs(k1 - 20) < 0.5);
        assert_true(fabs(k2 - 70) < 0.5);
        rows++;
    }
    fclose(f);
    assert_int_equal(rows, C - 2);
}

/* A bubble across the periodic seam keeps one centroid near the seam. */
static void test_tracker_periodic_centroid(void **state)
{
    (void)state;
    phase_tracker *t;
    char err[256];
    assert_int_equal(phase_tracker_create(20, 1, 1.0, 10.0, 1, 5.0, &t, err, sizeof err), 0);
    double s[20];
    for (int i = 0; i < 20; i++)
        s[i] = (i < 2 || i >= 18) ? -1 : 1;
    assert_int_equal(phase_tracker_add(t, 0, s), 0);
    size_t n;
    const phase_row *r = phase_tracker_rows(t, &n);
    assert_int_equal(n, 1);
    assert_true(fabs(r[0].area - 40.0) < 1e-9); /* 4 cells of 1 x 10 */
    assert_true(fabs(r[0].cx - 20.0) < 1e-6 || fabs(r[0].cx) < 1e-6);
    phase_tracker_destroy(t);
}

/* Census: a bubble that appears at cycle 5 and is gone at cycle 13 is one
 * nucleation with lifetime 8 cycles; counts are exact (no tolerance). */
static void test_tracker_census(void **state)
{
    (void)state;
    phase_tracker *t;
    char err[256];
    const int nx = 100;
    assert_int_equal(phase_tracker_create(nx, 1, 1.0, 10.0, 1, 20.0, &t, err, sizeof err), 0);
    double s[100];
    for (int c = 0; c < 20; c++) {
        for (int i = 0; i < nx; i++)
            s[i] = 1;
        if (c >= 5 && c < 13)
            for (int i = 40; i < 40 + 2 * (13 - c); i++)
                s[i] = -1; /* shrinking */
        s[90] = -1;        /* one-cell noise (area 10 < min_area 20): never a bubble */
        assert_int_equal(phase_tracker_add(t, c, s), 0);
    }
    phase_census cen;
    phase_tracker_census(t, &cen);
    assert_int_equal(cen.bubbles, 1);
    assert_int_equal(cen.nucleations, 1);
    assert_int_equal(cen.at_start, 0);
    assert_int_equal(cen.completed, 1);
    assert_true(fabs(cen.mean_life - 8) < 1e-12);
    assert_true(fabs(cen.mean_max_area - 160) < 1e-12); /* 16 cells of 1 x 10 at birth */
    assert_true(fabs(cen.rate - 1.0 / 19 / 1000) < 1e-15);
    phase_tracker_destroy(t);
}

/* Shrink fits on exact rows: a bubble whose area falls at 40 sigma^2 per
 * cycle (curvature-driven), one whose radius falls at 0.5 sigma per cycle
 * (constant kink speed), one of constant area, and one seen in too few
 * cycles. The lines are exact, so the slopes are to rounding (1e-9). */
static void test_shrink_fit(void **state)
{
    (void)state;
    phase_row rows[128];
    size_t n = 0;
    for (int c = 10; c <= 30; c++) {
        rows[n++] = (phase_row){c, 1, 1000.0 - 40.0 * (c - 10), 5, 5};
        if (c <= 25) {
            double R = 15.0 - 0.5 * (c - 10);
            rows[n++] = (phase_row){c, 2, PI * R * R, 40, 40};
        }
        rows[n++] = (phase_row){c, 3, 300.0, 60, 5};
        if (c < 14)
            rows[n++] = (phase_row){c, 4, 200.0 - c, 20, 60};
    }
    phase_shrink sh[8];
    int k = phase_shrink_fit(rows, n, 5, sh, 8);
    assert_int_equal(k, 3);
    assert_int_equal(sh[0].id, 1);
    assert_int_equal(sh[0].n, 21);
    assert_true(sh[0].first == 10 && sh[0].last == 30);
    assert_true(fabs(sh[0].area_slope + 40.0) < 1e-9);
    assert_true(fabs(sh[0].area_r2 - 1.0) < 1e-12);
    assert_true(sh[0].radius_r2 < sh[0].area_r2);
    assert_int_equal(sh[1].id, 2);
    assert_true(fabs(sh[1].radius_slope + 0.5) < 1e-9);
    assert_true(fabs(sh[1].radius_r2 - 1.0) < 1e-12);
    assert_true(sh[1].area_r2 < sh[1].radius_r2);
    assert_true(fabs(sh[1].a_first - PI * 225.0) < 1e-9);
    assert_int_equal(sh[2].id, 3);
    assert_true(fabs(sh[2].area_slope) < 1e-12);
    assert_true(sh[2].area_r2 == 0.0);
    /* cap: only the first fitted bubble */
    assert_int_equal(phase_shrink_fit(rows, n, 5, sh, 1), 1);
    assert_int_equal(sh[0].id, 1);
}

/* Landing period from a string of pushed cycles ('P') and free ones ('.'):
 * every cycle, every other, every third, with one transition miss allowed,
 * and irregular. */
static int period_of(const char *pat, int64_t cycle0, int *r)
{
    unsigned char p[256];
    int n = (int)strlen(pat);
    for (int k = 0; k < n; k++)
        p[k] = pat[k] == 'P';
    return phase_landing_period(p, cycle0, n, 3, r);
}

/* Period-3 share and landing class on planted motions: a region lowest on
 * cycles = 0 mod 3, one lowest on 2 mod 3 (with a period-1 drift and noise-free
 * period-6 pattern on top, which other DFT bins take), an f/4-like period-2
 * region, a motionless one, and a NaN cell. */
static void test_period3(void **state)
{
    (void)state;
    enum { N = 5 };
    double h[6][N];
    const double *w[6];
    int64_t c0 = 7; /* the window's first cycle: 7 = 1 mod 3 */
    for (int j = 0; j < 6; j++) {
        int64_t c = c0 + j;
        double p3a = -cos(2 * PI * (double)(c % 3) / 3.0);       /* lowest at c = 0 mod 3 */
        double p3b = -cos(2 * PI * (double)((c - 2) % 3) / 3.0); /* lowest at c = 2 mod 3 */
        h[j][0] = 3.0 + p3a;
        h[j][1] = 3.0 + 0.8 * p3b + 0.3 * cos(2 * PI * (double)c / 6.0);
        h[j][2] = 3.0 + ((c % 2) ? 1.0 : -1.0);
        h[j][3] = 3.0;
        h[j][4] = j == 4 ? NAN : 3.0;
        w[j] = h[j];
    }
    double fr[N];
    int rs[N];
    phase_period3(w, c0, N, fr, rs);
    assert_true(fabs(fr[0] - 1.0) < 1e-12);
    assert_int_equal(rs[0], 0);
    /* share = 0.8^2 / (0.8^2 + 0.3^2) exactly: the bins are orthogonal */
    assert_true(fabs(fr[1] - 0.64 / 0.73) < 1e-12);
    assert_int_equal(rs[1], 2);
    assert_true(fr[2] < 1e-12);
    assert_true(fr[3] == 0.0);
    assert_true(isnan(fr[4]));
    assert_int_equal(rs[4], -1);
}

/* granstat period3 on a planted mean-height field (60 x 20, periodic): an
 * f/4-like period-2 motion for cycles 0-5, then two f/3 domains, x < 30
 * lowest on cycles = 0 mod 3 and x >= 30 on 1 mod 3 (one frame per cycle).
 * Windows wholly before cycle 6 must show no period-3 share, windows wholly
 * after it all of the layer, half in each class, and two straight kinks
 * across the box (x = 0 and x = 30: 2 x Ly = 40 sigma). */
static void test_period3_cli(void **state)
{
    (void)state;
    enum { NX = 60, NY = 20, C = 18 };
    float *fld = malloc((size_t)C * NX * NY * sizeof *fld);
    for (int c = 0; c < C; c++)
        for (int j = 0; j < NY; j++)
            for (int i = 0; i < NX; i++) {
                double h;
                if (c < 6)
                    h = 3 + 0.5 * ((c % 2) ? 1 : -1);
                else
                    h = 3 - 0.7 * cos(2 * PI * (double)((c - (i < 30 ? 0 : 1)) % 3) / 3.0);
                fld[((size_t)c * NY + j) * NX + i] = (float)h;
            }
    char path[512], out[16384], line[512];
    FILE *f = field_run_csv("p3", NX, NY, C, fld, "period3 --smooth 5", path, sizeof path, out,
                            sizeof out);
    int early = 0, late = 0;
    while (fgets(line, sizeof line, f)) {
        long long cyc;
        double area, p3, c0, c1, c2, kink;
        assert_int_equal(
            sscanf(line, "%lld,%lf,%lf,%lf,%lf,%lf,%lf", &cyc, &area, &p3, &c0, &c1, &c2, &kink),
            7);
        assert_true(fabs(area - NX * NY) < 1e-9);
        if (cyc <= 5) { /* window cycles cyc-5 .. cyc, all period 2 */
            assert_true(p3 < 1e-6);
            early++;
        } else if (cyc >= 11) {
            assert_true(fabs(p3 - 1.0) < 1e-6);
            assert_true(fabs(c0 - 0.5) < 0.05 && fabs(c1 - 0.5) < 0.05 && c2 < 1e-6);
            assert_true(fabs(kink - 2.0 * NY) < 1e-9);
            late++;
        }
    }
    fclose(f);
    assert_int_equal(early, 1);
    assert_int_equal(late, C - 11);
    assert_non_null(strstr(out, "largest period-3 share 1.000"));
    /* The class map of one window is a PNG; a window that does not exist is
     * refused with one line naming the option. */
    char png[512];
    tmp_path(png, sizeof png, "p3map.png");
    assert_int_equal(run(out, sizeof out,
                         "'%s' period3 --smooth 5 -o /dev/null --map '%s' "
                         "--map-at 12",
                         path, png),
                     0);
    FILE *pf = fopen(png, "rb");
    assert_non_null(pf);
    unsigned char sig[8];
    assert_int_equal(fread(sig, 1, 8, pf), 8);
    fclose(pf);
    assert_memory_equal(sig, "\x89PNG\r\n\x1a\n", 8);
    assert_int_equal(
        run(out, sizeof out, "'%s' period3 -o /dev/null --map '%s' --map-at 3", path, png), 2);
    assert_non_null(strstr(out, "--map-at 3"));
    /* Several windows in one read: one map per cycle, named by the %d; the
     * map of cycle 12 is the same picture as the single map above. */
    char pat[512], m12[512], m20[512];
    tmp_path(pat, sizeof pat, "p3m_c%d.png");
    snprintf(m12, sizeof m12, pat, 12);
    snprintf(m20, sizeof m20, pat, 20);
    remove(m12);
    remove(m20);
    assert_int_equal(run(out, sizeof out,
                         "'%s' period3 --smooth 5 -o /dev/null --map '%s' "
                         "--map-at 12,20",
                         path, pat),
                     0);
    assert_true(tu_same_file(png, m12));
    FILE *p20 = fopen(m20, "rb");
    assert_non_null(p20);
    fclose(p20);
    /* Several cycles need a %d in the name; a %d needs several cycles; a
     * fractional cycle in a list is refused; each with exit 2 and the value. */
    assert_int_equal(
        run(out, sizeof out, "'%s' period3 -o /dev/null --map '%s' --map-at 12,20", path, png), 2);
    assert_non_null(strstr(out, "%d"));
    assert_int_equal(
        run(out, sizeof out, "'%s' period3 -o /dev/null --map '%s' --map-at 12", path, pat), 2);
    assert_non_null(strstr(out, "--map"));
    assert_int_equal(
        run(out, sizeof out, "'%s' period3 -o /dev/null --map '%s' --map-at 12,7.5", path, pat), 2);
    assert_non_null(strstr(out, "12,7.5"));
    assert_int_equal(run(out, sizeof out, "'%s' period3 -o /dev/null --map-at 12", path), 2);
    assert_non_null(strstr(out, "--map-at needs --map"));
}

static void test_landing_period(void **state)
{
    (void)state;
    int r;
    assert_int_equal(period_of("PPPPPPPPPPPP", 0, &r), 1);
    assert_int_equal(period_of("PPPPP.PPPPPP", 0, &r), 1); /* one miss */
    assert_int_equal(period_of("P.P.P.P.P.P.", 0, &r), 2);
    assert_int_equal(r, 0);
    assert_int_equal(period_of("P.P.P.P.P.P.", 7, &r), 2); /* pushed on odd cycles */
    assert_int_equal(r, 1);
    assert_int_equal(period_of("P.P.PPP.P.P.", 0, &r), 2); /* one stray push */
    assert_int_equal(period_of("P..P..P..P..P..", 0, &r), 3);
    assert_int_equal(r, 0);
    assert_int_equal(period_of(".P..P..P..P..P.", 10, &r), 3);
    assert_int_equal(r, 2);                                      /* cycles 11, 14, ...: 11 mod 3 */
    assert_int_equal(period_of("P..P..P..P.PP.PP.P", 0, &r), 0); /* 3 -> mixed: irregular */
    assert_int_equal(period_of("P.PP.PP..P.P..PP.", 0, &r), 0);
    assert_int_equal(period_of("P..", 0, &r), 0); /* too short to judge p = 3 */
}

static void test_bad_input(void **state)
{
    (void)state;
    char out[4096], path[512];
    tmp_path(path, sizeof path, "missing.h5");
    assert_int_equal(run(out, sizeof out, "'%s' psd", path), 2);
    assert_non_null(strstr(out, "missing.h5"));
    assert_non_null(strchr(out, '\n'));
    assert_int_equal(strchr(out, '\n')[1], 0); /* one line */
    tmp_path(path, sizeof path, "sine_a.h5");
    sine_store(path, 10, 2);
    assert_int_equal(run(out, sizeof out, "'%s' psd --at-phase 1.5", path), 2);
    assert_non_null(strstr(out, "--at-phase"));
    assert_int_equal(run(out, sizeof out, "'%s' frobnicate", path), 2);
    assert_non_null(strstr(out, "frobnicate"));
    assert_int_equal(run(out, sizeof out, "--help"), 0);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: test_stat path/to/granstat\n");
        return 2;
    }
    granstat_path = argv[1];
    snprintf(tmpdir, sizeof tmpdir, "/tmp/test_stat_XXXXXX");
    if (!mkdtemp(tmpdir))
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_surfaces_and_gaps),
        cmocka_unit_test(test_psd_parseval),
        cmocka_unit_test(test_psd_sine_commensurate),
        cmocka_unit_test(test_psd_sine_between_bins),
        cmocka_unit_test(test_wavelength_every),
        cmocka_unit_test(test_bubble_shrinking),
        cmocka_unit_test(test_two_domains_kinks),
        cmocka_unit_test(test_tracker_periodic_centroid),
        cmocka_unit_test(test_tracker_census),
        cmocka_unit_test(test_shrink_fit),
        cmocka_unit_test(test_landing_period),
        cmocka_unit_test(test_period3),
        cmocka_unit_test(test_period3_cli),
        cmocka_unit_test(test_bad_input),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    if (getenv("TEST_STAT_KEEP"))
        fprintf(stderr, "kept %s\n", tmpdir); /* for debugging */
    else if (system(cmd)) {
    }
    return rc;
}
