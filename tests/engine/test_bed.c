/* [run] common_bed = 2 and bed files (engine/bed.h): the engine's state at
 * the end of settling is the same, bit for bit and counters included,
 * whatever drive follows; a bed saved under one drive and read back under
 * another runs exactly as that drive's own settling would (every frame and
 * every counter); the refusals of a bed made for other bed keys, of an
 * existing file, of a damaged one. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>
#include <hdf5.h>

#include "bed.h"
#include "scene.h"
#include "sim.h"

static char err[1024];

/* A small quasi-2D bed: 16 x 6, N = 4 (384 grains), one settling cycle. */
static void load(scene *sc, const char *const *extra, int nextra)
{
    const char *sets[16] = {"layer.lx=16",     "layer.ly=6",          "layer.depth=4",
                            "drive.fstar=0.9", "run.settle_cycles=1", "run.cycles=2",
                            "run.common_bed=2"};
    int n = 7;
    for (int k = 0; k < nextra && n < 16; k++)
        sets[n++] = extra[k];
    if (scene_load(sc, NULL, sets, n, err, sizeof err))
        fail_msg("scene: %s", err);
}

typedef struct state {
    double *p, *v, *w;
    sim_counters c;
    double t;
} state;

static void settled(const char *a, const char *b, state *st)
{
    static scene sc;
    const char *extra[] = {a, b};
    load(&sc, extra, 2);
    sim *s = sim_create(&sc, err, sizeof err);
    assert_non_null(s);
    assert_int_equal(sim_settle(s, NULL, NULL, err, sizeof err), 0);
    size_t sz = 3 * sim_count(s) * sizeof(double);
    st->p = malloc(sz);
    st->v = malloc(sz);
    st->w = malloc(sz);
    sim_state(s, st->p, st->v, st->w);
    st->c = *sim_get_counters(s);
    st->t = sim_time(s);
    sim_destroy(s);
}

static void same_state(const state *a, const state *b, size_t n, int same)
{
    size_t sz = 3 * n * sizeof(double);
    int eq = !memcmp(a->p, b->p, sz) && !memcmp(a->v, b->v, sz) && !memcmp(a->w, b->w, sz) &&
             !memcmp(&a->c, &b->c, sizeof a->c) && a->t == b->t;
    assert_int_equal(eq, same);
}

static void drop(state *st)
{
    free(st->p);
    free(st->v);
    free(st->w);
}

/* Settled under Gamma 3.0, 7.2 (a longer run) and a protocol: the same
 * grains, spins, clock and every counter (the root-search steps too, which
 * common_bed = 1 leaves drive-dependent); another seed differs. */
static void test_state_independent_of_drive(void **unused)
{
    (void)unused;
    state st[4];
    settled("drive.gamma=3.0", "layer.seed=3", &st[0]);
    settled("drive.gamma=7.2", "run.cycles=50", &st[1]);
    settled("drive.protocol=2.0 until 1, then 7.8", "layer.seed=3", &st[2]);
    settled("drive.gamma=3.0", "layer.seed=4", &st[3]);
    size_t n = 16 * 6 * 4;
    same_state(&st[0], &st[2], n, 1);
    same_state(&st[0], &st[3], n, 0);
    /* st[1] has seed 1 (the default): compare it with its own seed */
    state one;
    settled("drive.protocol=2.0 until 1, then 7.8", "layer.seed=1", &one);
    same_state(&st[1], &one, n, 1);
    for (int k = 0; k < 4; k++)
        drop(&st[k]);
    drop(&one);
}

/* Every frame of a run, folded into one hash, with its counters. */
typedef struct trace {
    uint64_t h;
    int64_t frames;
    sim_counters last;
} trace;

static int on_frame(void *user, const sim_frame *fr, char *e, size_t elen)
{
    (void)e;
    (void)elen;
    trace *t = user;
    const void *parts[3] = {fr->pos, fr->vel, fr->angvel};
    for (int k = 0; k < 3; k++) {
        const unsigned char *b = parts[k];
        for (size_t j = 0; j < 3 * fr->n * sizeof(float); j++)
            t->h = (t->h ^ b[j]) * 0x100000001b3ULL;
    }
    const unsigned char *c = (const unsigned char *)&fr->counters;
    for (size_t j = 0; j < sizeof fr->counters; j++)
        t->h = (t->h ^ c[j]) * 0x100000001b3ULL;
    t->frames++;
    t->last = fr->counters;
    return 0;
}

/* mode 0: settles itself; 1: sim_settle, then sim_run; 2: from the bed. */
static trace run_scene(const char *a, const char *b, int mode, const char *bedpath)
{
    static scene sc;
    const char *extra[] = {a, b};
    load(&sc, extra, 2);
    sim *s = sim_create(&sc, err, sizeof err);
    assert_non_null(s);
    if (mode == 1)
        assert_int_equal(sim_settle(s, NULL, NULL, err, sizeof err), 0);
    if (mode == 2 && bed_load(bedpath, s, &sc, err, sizeof err))
        fail_msg("bed_load: %s", err);
    trace t = {0xcbf29ce484222325ULL, 0, {0}};
    if (sim_run(s, on_frame, &t, NULL, NULL, err, sizeof err))
        fail_msg("sim_run: %s", err);
    assert_int_equal(sim_check(s, err, sizeof err), 0);
    sim_destroy(s);
    return t;
}

static void save_bed(const char *path, const char *a, const char *b, int force)
{
    static scene sc;
    const char *extra[] = {a, b};
    load(&sc, extra, 2);
    sim *s = sim_create(&sc, err, sizeof err);
    assert_non_null(s);
    assert_int_equal(sim_settle(s, NULL, NULL, err, sizeof err), 0);
    if (bed_save(path, force, s, &sc, err, sizeof err))
        fail_msg("bed_save: %s", err);
    sim_destroy(s);
}

static void same_trace(const trace *a, const trace *b)
{
    assert_true(a->frames >= 9);
    assert_int_equal(a->frames, b->frames);
    assert_true(a->h == b->h);
    assert_memory_equal(&a->last, &b->last, sizeof a->last);
}

/* A bed saved under Gamma 3.0 runs Gamma 7.2 (with the invariant checker
 * every 2000 events, riders and TC) and a protocol exactly as their own
 * settling does; so does a sim settled by sim_settle before sim_run. */
static void test_bed_runs_as_its_own_settling(void **unused)
{
    (void)unused;
    unlink("test_bed_a.h5");
    save_bed("test_bed_a.h5", "drive.gamma=3.0", "output.frames_per_cycle=8", 0);
    const char *drives[][2] = {{"drive.gamma=7.2", "numerics.check_every=2000"},
                               {"drive.protocol=2.0 until 1, then 7.8", "run.cycles=3"}};
    for (int k = 0; k < 2; k++) {
        trace self = run_scene(drives[k][0], drives[k][1], 0, NULL);
        trace settle = run_scene(drives[k][0], drives[k][1], 1, NULL);
        trace bed = run_scene(drives[k][0], drives[k][1], 2, "test_bed_a.h5");
        same_trace(&self, &settle);
        same_trace(&self, &bed);
    }
    unlink("test_bed_a.h5");
}

/* Damage a double of dataset `name` at element k (a bed's checksum then
 * fails). */
static void poke(const char *path, const char *name, size_t k, double v)
{
    hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
    assert_true(f >= 0);
    hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
    assert_true(d >= 0);
    hid_t sp = H5Dget_space(d);
    hssize_t n = H5Sget_simple_extent_npoints(sp);
    double *buf = malloc((size_t)n * sizeof *buf);
    assert_true(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0);
    buf[k] = v;
    assert_true(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0);
    free(buf);
    H5Sclose(sp);
    H5Dclose(d);
    H5Fclose(f);
}

static int load_rc(const char *path, const char *a, const char *b)
{
    static scene sc;
    const char *extra[] = {a, b};
    load(&sc, extra, 2);
    sim *s = sim_create(&sc, err, sizeof err);
    assert_non_null(s);
    err[0] = '\0';
    int rc = bed_load(path, s, &sc, err, sizeof err);
    sim_destroy(s);
    return rc;
}

static void test_bed_refusals(void **unused)
{
    (void)unused;
    unlink("test_bed_b.h5");
    save_bed("test_bed_b.h5", "layer.seed=5", "drive.gamma=3.0", 0);
    /* the bed keys: the message names the file, the key and both values */
    assert_int_equal(load_rc("test_bed_b.h5", "layer.seed=6", "drive.gamma=3.0"), 2);
    assert_non_null(strstr(err, "test_bed_b.h5: [layer] seed: the bed's is 5, the scene's 6"));
    assert_int_equal(load_rc("test_bed_b.h5", "layer.seed=5", "material.mu=0.4"), 2);
    assert_non_null(strstr(err, "[material] mu: the bed's is 0.5, the scene's 0.4"));
    assert_int_equal(load_rc("test_bed_b.h5", "layer.seed=5", "run.settle_cycles=2"), 2);
    assert_non_null(strstr(err, "[run] settle_cycles"));
    /* the drive, the run's length and the output are no bed keys */
    assert_int_equal(load_rc("test_bed_b.h5", "layer.seed=5", "drive.gamma=7.7"), 0);
    assert_int_equal(load_rc("test_bed_b.h5", "layer.seed=5", "output.views=top"), 0);
    assert_int_equal(bed_key("drive", "fstar"), 1);
    assert_int_equal(bed_key("drive", "gamma"), 0);
    /* common_bed other than 2, hard spheres: no bed */
    static scene sc;
    const char *cb[] = {"run.common_bed=1"};
    load(&sc, cb, 1);
    assert_int_equal(bed_allowed(&sc, "--save-bed", err, sizeof err), 2);
    assert_non_null(strstr(err, "[run] common_bed = 1"));
    /* an existing file is kept without force */
    save_bed("test_bed_b.h5", "layer.seed=5", "drive.gamma=3.0", 1);
    {
        const char *extra[] = {"layer.seed=5"};
        load(&sc, extra, 1);
        sim *s = sim_create(&sc, err, sizeof err);
        assert_int_equal(sim_settle(s, NULL, NULL, err, sizeof err), 0);
        assert_int_equal(bed_save("test_bed_b.h5", 0, s, &sc, err, sizeof err), 2);
        sim_destroy(s);
    }
    /* no such file, a file that is not a bed */
    assert_int_equal(load_rc("no_such_bed.h5", "layer.seed=5", "drive.gamma=3.0"), 2);
    FILE *f = fopen("test_bed_c.h5", "w");
    fputs("not HDF5\n", f);
    fclose(f);
    assert_int_equal(load_rc("test_bed_c.h5", "layer.seed=5", "drive.gamma=3.0"), 2);
    unlink("test_bed_c.h5");
    /* a damaged state: NaN in a position, caught by the checksum */
    poke("test_bed_b.h5", "/checkpoint/slot0/grain_real", 1, NAN);
    assert_int_equal(load_rc("test_bed_b.h5", "layer.seed=5", "drive.gamma=3.0"), 2);
    assert_non_null(strstr(err, "checksum"));
    unlink("test_bed_b.h5");
}

int main(void)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_state_independent_of_drive),
        cmocka_unit_test(test_bed_runs_as_its_own_settling),
        cmocka_unit_test(test_bed_refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
