/* Whole-engine physics validation: conservation laws, the invariant checker,
 * the stiff and extreme scenes, the plate drive, and reproducibility. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "drive.h"
#include "scene.h"
#include "sim.h"

static char err[1024];

static void load(scene *sc, const char *const *sets, int n)
{
    int rc = scene_load(sc, NULL, sets, n, err, sizeof err);
    if (rc)
        fail_msg("scene: %s", err);
}

static double total_energy(const sim *s)
{
    double k, r, u;
    sim_energy(s, &k, &r, &u);
    return k + r + u;
}

/* Elastic, frictionless grains over a still plate under gravity: kinetic plus
 * potential energy is conserved exactly by every event (elastic collisions
 * with a wall at rest, exact parabolas). Over 1e6 collisions rounding
 * accumulates as a random walk of ~1e-16 per event, ~1e-13 in all; 1e-9 is the
 * bound the issue sets and leaves that margin, while any dissipation left in
 * the operator (e.g. a restitution of 1 - 1e-12) would show as >= 1e-8. */
static void test_energy_elastic_gas_over_plate(void **state)
{
    (void)state;
    static scene sc;
    const char *sets[] = {"layer.lx=8",          "layer.ly=8",    "layer.depth=3",
                          "layer.temperature=3", "drive.gamma=0", "material.e0=1",
                          "material.mu=0",       "numerics.tc=0", "numerics.rest_speed=0",
                          "run.settle_cycles=0", "run.cycles=1e6"};
    load(&sc, sets, 11);
    sim *s = sim_create(&sc, err, sizeof err);
    assert_non_null(s);
    double E0 = total_energy(s);
    const sim_counters *c = sim_get_counters(s);
    double t = 0, maxrel = 0;
    while (c->pair + c->plate < 1000000) {
        t += 2.0;
        assert_int_equal(sim_advance(s, t, err, sizeof err), 0);
        double rel = fabs(total_energy(s) / E0 - 1.0);
        if (rel > maxrel)
            maxrel = rel;
    }
    assert_int_equal(sim_check(s, err, sizeof err), 0);
    print_message("elastic gas: %llu pair + %llu plate collisions, max |E/E0 - 1| = %.3g\n",
                  (unsigned long long)c->pair, (unsigned long long)c->plate, maxrel);
    assert_true(c->plate > 10000); /* the plate took part */
    assert_true(maxrel < 1e-9);
    sim_destroy(s);
}

/* Hard-sphere mode (no gravity, no plate, periodic cube): total momentum is
 * conserved by every pair collision to rounding, ~1e-16 per collision per
 * unit of momentum; starting from zero it stays below 1e-10 after 2e5
 * collisions of 2000 grains (random walk of sqrt(2e5) * 1e-16 * |v| ~ 1e-13). */
static void test_hardsphere_momentum(void **state)
{
    (void)state;
    static scene sc;
    const char *sets[] = {"layer.geometry=hardsphere",
                          "layer.particles=2000",
                          "layer.packing=0.3",
                          "material.e0=1",
                          "material.mu=0",
                          "numerics.tc=0",
                          "run.cycles=100"};
    load(&sc, sets, 7);
    sim *s = sim_create(&sc, err, sizeof err);
    assert_non_null(s);
    size_t n = sim_count(s);
    double *v = malloc(3 * n * sizeof *v);
    double E0 = total_energy(s);
    assert_int_equal(sim_advance(s, 25.0, err, sizeof err), 0);
    sim_state(s, NULL, v, NULL);
    double P[3] = {0, 0, 0};
    for (size_t i = 0; i < n; i++)
        for (int d = 0; d < 3; d++)
            P[d] += v[3 * i + d];
    const sim_counters *c = sim_get_counters(s);
    print_message("hard spheres: %llu collisions, |P| = %.3g, dE/E = %.3g\n",
                  (unsigned long long)c->pair, sqrt(P[0] * P[0] + P[1] * P[1] + P[2] * P[2]),
                  total_energy(s) / E0 - 1);
    assert_true(c->pair > 200000);
    for (int d = 0; d < 3; d++)
        assert_true(fabs(P[d]) < 1e-10);
    assert_true(fabs(total_energy(s) / E0 - 1) < 1e-10);
    assert_int_equal(sim_check(s, err, sizeof err), 0);
    free(v);
    sim_destroy(s);
}

/* The checker must be able to fail: plant an overlap and a grain below the plate. */
static void test_checker_catches_violations(void **state)
{
    (void)state;
    static scene sc;
    const char *sets[] = {"layer.lx=5", "layer.ly=5", "layer.depth=0.08", "drive.gamma=0",
                          "run.settle_cycles=0"};
    load(&sc, sets, 5);
    sim *s = sim_create(&sc, err, sizeof err);
    assert_non_null(s);
    assert_int_equal((int)sim_count(s), 2);
    double pos[6] = {1.0, 1.0, 2.0, 1.5, 1.0, 2.0}, vel[6] = {0};
    assert_int_equal(sim_set_state(s, pos, vel, NULL, err, sizeof err), 1);
    assert_non_null(strstr(err, "overlap"));
    double pos2[6] = {1.0, 1.0, 0.3, 3.0, 3.0, 2.0};
    assert_int_equal(sim_set_state(s, pos2, vel, NULL, err, sizeof err), 1);
    assert_non_null(strstr(err, "below the plate"));
    double pos3[6] = {1.0, 1.0, 2.0, 3.0, 3.0, 2.0};
    assert_int_equal(sim_set_state(s, pos3, vel, NULL, err, sizeof err), 0);
    sim_destroy(s);
}

/* Two grains in contact, one dropped on the other at rest on a still plate:
 * the run goes on (no stall), nothing overlaps, both end resting on the plate
 * (the upper one slides off: its contact is off-centre). Horizontal motion
 * may persist: the model has no rolling resistance. */
static void test_two_grains_in_contact(void **state)
{
    (void)state;
    static scene sc;
    const char *sets[] = {"layer.lx=5",    "layer.ly=5",          "layer.depth=0.08",
                          "drive.gamma=0", "run.settle_cycles=0", "numerics.check_every=1"};
    load(&sc, sets, 6);
    sim *s = sim_create(&sc, err, sizeof err);
    assert_non_null(s);
    double pos[6] = {2.0, 2.0, 0.5, 2.3, 2.0, 3.0}, vel[6] = {0};
    assert_int_equal(sim_set_state(s, pos, vel, NULL, err, sizeof err), 0);
    assert_int_equal(sim_advance(s, 60.0, err, sizeof err), 0);
    double p[6], v[6];
    sim_state(s, p, v, NULL);
    print_message("two grains: z = %.6g %.6g, v = (%.3g %.3g %.3g) (%.3g %.3g %.3g)\n", p[2], p[5],
                  v[0], v[1], v[2], v[3], v[4], v[5]);
    assert_true(fabs(v[2]) < 1e-12 && fabs(v[5]) < 1e-12);
    assert_true(fabs(p[2] - 0.5) < 1e-9 && fabs(p[5] - 0.5) < 1e-9);
    assert_true(sim_get_counters(s)->rest >= 2);
    sim_destroy(s);
}

/* A grain that lands slowly on a rider from above, sliding fast across it:
 * the stacking rule holds it (rest_stack), and with rider_friction = 2 it
 * gets the plate's Coulomb friction over its ride as a grain on the plate
 * does (engine/sim.c start_riding), which on a still plate (an unbounded
 * ride) brings its contact point to rest: it rolls, g_t = v - a w x z = 0,
 * keeping about 5/7 of v_x (col_ride_friction). The landing's own friction takes
 * at most mu |J_n| ~ 0.5 x 1.7 x 0.045 = 0.04 of the 0.5 (e(u) ~ 1 at
 * u = 0.045), so with rider_friction = 1 (the plate's riders only) the
 * stacked grain keeps sliding at more than 0.45 and its slip stays above
 * 0.4: the test fails on that rule. 1e-9: the rounding of a few operations. */
static void stacked_rider(int rider_friction, double v_out[3], double w_out[3], uint64_t *rest)
{
    static scene sc;
    char rf[64];
    snprintf(rf, sizeof rf, "numerics.rider_friction=%d", rider_friction);
    const char *sets[] = {"layer.lx=5",
                          "layer.ly=5",
                          "layer.depth=0.08",
                          "drive.gamma=0",
                          "run.settle_cycles=0",
                          "numerics.check_every=1",
                          rf};
    load(&sc, sets, 7);
    sim *s = sim_create(&sc, err, sizeof err);
    assert_non_null(s);
    /* B 1e-3 above A's top: it lands at sqrt(2 g 1e-3) = 0.045 < rest_speed. */
    double pos[6] = {2.5, 2.5, 0.5, 2.5, 2.5, 1.501}, vel[6] = {0, 0, 0, 0.5, 0, 0};
    if (sim_set_state(s, pos, vel, NULL, err, sizeof err) || sim_advance(s, 0.1, err, sizeof err))
        fail_msg("%s", err);
    double p[6], v[6], w[6];
    sim_state(s, p, v, w);
    memcpy(v_out, v + 3, 3 * sizeof *v_out);
    memcpy(w_out, w + 3, 3 * sizeof *w_out);
    *rest = sim_get_counters(s)->rest;
    sim_destroy(s);
}

static void test_stacked_rider_friction(void **state)
{
    (void)state;
    double v[3], w[3];
    uint64_t rest;
    stacked_rider(2, v, w, &rest);
    double slip = hypot(v[0] - 0.5 * w[1], v[1] + 0.5 * w[0]);
    print_message("rider_friction = 2: v = (%.6g %.6g %.6g), slip %.3g, rest events %llu\n", v[0],
                  v[1], v[2], slip, (unsigned long long)rest);
    assert_true(rest >= 2); /* A on the plate, B on A */
    assert_true(slip < 1e-9);
    /* Rolling took 2/7 of a slip of more than 0.45: v_x <= 0.5 - (2/7) 0.45. */
    assert_true(v[0] > 0.3 && v[0] < 0.5 - 2.0 / 7.0 * 0.45);
    stacked_rider(1, v, w, &rest);
    slip = hypot(v[0] - 0.5 * w[1], v[1] + 0.5 * w[0]);
    print_message("rider_friction = 1: v_x = %.6g, slip %.3g\n", v[0], slip);
    assert_true(rest >= 2);
    assert_true(slip > 0.4);
}

/* A grain rolling along a still plate straight at another grain at rest:
 * a grazing plate contact (it rides the plate), then a head-on pair contact. */
static void test_grazing_plate_contact(void **state)
{
    (void)state;
    static scene sc;
    const char *sets[] = {"layer.lx=10",   "layer.ly=5",          "layer.depth=0.04",
                          "drive.gamma=0", "run.settle_cycles=0", "numerics.check_every=1"};
    load(&sc, sets, 6);
    sim *s = sim_create(&sc, err, sizeof err);
    assert_non_null(s);
    /* z = 0.5 + 1e-13: a gap below root_tol; tangential velocity only. */
    double pos[6] = {2.0, 2.0, 0.5 + 1e-13, 6.0, 2.0, 0.5 + 1e-12},
           vel[6] = {1.0, 0, -1e-9, 0, 0, 0};
    assert_int_equal(sim_set_state(s, pos, vel, NULL, err, sizeof err), 0);
    assert_int_equal(sim_advance(s, 10.0, err, sizeof err), 0);
    assert_true(sim_get_counters(s)->pair >= 1);
    sim_destroy(s);
}

typedef struct stiff {
    const char *name;
    const char *sets[8];
    int nsets;
    int want_rest; /* the rest rule must fire */
} stiff;

/* Stiff and extreme scenes (DESIGN.md section 4) run with the invariant
 * checker every 2000 events and must finish with bounded collisions per
 * grain per cycle. The bound is T/t_c (2580 at N = 6, f* = 0.9, t_c = 1e-3):
 * the ceiling of TC-limited chatter on a single contact per grain for a
 * whole cycle. A run that needs the rules and lacks them (Zeno chatter,
 * inelastic collapse) exceeds it by orders of magnitude or stalls. */
static void test_stiff_scenes(void **state)
{
    (void)state;
    static const stiff cases[] = {
        {"static bed (Gamma = 0)", {"drive.gamma=0"}, 1, 1},
        {"Gamma = 0.8", {"drive.gamma=0.8"}, 1, 1},
        {"Gamma = 14", {"drive.gamma=14"}, 1, 0},
        {"Gamma = 20", {"drive.gamma=20"}, 1, 0},
        {"e0 = 0.1", {"material.e0=0.1", "drive.gamma=3"}, 2, 0},
        {"mu = 0", {"material.mu=0", "drive.gamma=4"}, 2, 0},
        {"mu = 1", {"material.mu=1", "drive.gamma=4"}, 2, 0},
        {"N = 30", {"layer.depth=30", "layer.lx=4", "layer.ly=4", "drive.gamma=7.2"}, 4, 0},
        {"jump 2 -> 10", {"drive.protocol=2 until 2, 10"}, 1, 1},
        /* a new amplitude every cycle under grains that ride the plate while
         * Gamma < 1: the riders' searches cross many amplitude changes */
        {"ramp 0.5 -> 4", {"drive.protocol=ramp 0.5 to 4 until 3, then 4"}, 1, 1},
        {"cylinder wall", {"layer.geometry=cylinder", "layer.diameter=8", "drive.gamma=4"}, 3, 0},
        {"2D layer",
         {"layer.dimension=2", "layer.lx=40", "drive.gamma=6.5", "drive.fstar=0.8"},
         4,
         0},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        static scene sc;
        const char *sets[16] = {"layer.lx=8",          "layer.ly=8",   "layer.depth=6",
                                "run.settle_cycles=1", "run.cycles=4", "numerics.check_every=2000"};
        int n = 6;
        for (int j = 0; j < cases[k].nsets; j++)
            sets[n++] = cases[k].sets[j];
        load(&sc, sets, n);
        sim *s = sim_create(&sc, err, sizeof err);
        assert_non_null(s);
        int rc = sim_run(s, NULL, NULL, NULL, NULL, err, sizeof err);
        if (rc)
            fail_msg("%s: %s", cases[k].name, err);
        const sim_counters *c = sim_get_counters(s);
        double cycles = sc.cycles + sc.settle_cycles;
        double per = (double)(c->pair + c->plate + c->wall) / (double)sim_count(s) / cycles;
        double bound = scene_period(&sc) / sc.tc;
        print_message("%-24s %6zu grains  %8.1f collisions/grain/cycle (bound %.0f)  rest %llu  "
                      "TC %llu\n",
                      cases[k].name, sim_count(s), per, bound, (unsigned long long)c->rest,
                      (unsigned long long)c->tc_elastic);
        assert_int_equal(sim_check(s, err, sizeof err), 0);
        assert_true(per < bound);
        if (cases[k].want_rest)
            assert_true(c->rest > 0);
        if (sc.geometry == SCENE_CYLINDER)
            assert_true(c->wall > 0);
        sim_destroy(s);
    }
}

/* Gamma changes act at the plate's upward zero crossing: position continuous,
 * the new amplitude in force after it; take-off where a_p = -g. */
static void test_drive_protocol(void **state)
{
    (void)state;
    static scene sc;
    const char *sets[] = {"drive.protocol=2.0 until 3, then 7.8", "run.settle_cycles=1",
                          "run.cycles=10"};
    load(&sc, sets, 3);
    drive *d = drive_create(&sc, err, sizeof err);
    assert_non_null(d);
    double T = drive_period(d), w = drive_omega(d);
    assert_true(fabs(T - sqrt(6.0) / 0.9) < 1e-12); /* T = sqrt(N)/f* */
    assert_true(drive_gamma(d, 0.5 * T) == 0.0);    /* settling: still plate */
    assert_true(fabs(drive_gamma(d, 1.5 * T) - 2.0) < 1e-15);
    assert_true(fabs(drive_gamma(d, 3.9 * T) - 2.0) < 1e-15);
    assert_true(fabs(drive_gamma(d, 4.1 * T) - 7.8) < 1e-15);
    double tc = 4 * T, eps = 1e-9;
    assert_true(fabs(drive_z(d, tc - eps) - drive_z(d, tc + eps)) < 1e-7);
    /* Amplitude A = Gamma g / omega^2 after the change. */
    assert_true(fabs(drive_amp(d, tc + eps) - 7.8 / (w * w)) < 1e-15);
    double toff = drive_takeoff(d, tc);
    assert_true(fabs(drive_a(d, toff) + 1.0) < 1e-9);
    assert_true(toff > tc && toff < tc + 0.25 * T);
    /* The acceleration bound of a search window covers the cycles it
     * touches, no more: the still settling cycle, the Gamma = 2 stretch, a
     * window across the change, and a long window (the run's maximum). */
    assert_true(drive_amax_between(d, 0.1 * T, 0.9 * T) == 0.0);
    assert_true(fabs(drive_amax_between(d, 0.5 * T, 3.5 * T) - 2.0) < 1e-15);
    assert_true(fabs(drive_amax_between(d, 3.9 * T, 4.1 * T) - 7.8) < 1e-15);
    assert_true(fabs(drive_amax_between(d, 0.0, HUGE_VAL) - drive_amax(d)) < 1e-15);
    assert_true(fabs(drive_amax(d) - 7.8) < 1e-15);
    /* Ramp: linear in cycles. */
    scene sr;
    const char *rs[] = {"drive.protocol=ramp 2 to 8 until 6, then 8", "run.settle_cycles=0"};
    load(&sr, rs, 2);
    assert_true(fabs(scene_gamma_at_cycle(&sr, 3.0) - 5.0) < 1e-12);
    assert_true(fabs(scene_gamma_at_cycle(&sr, 7.0) - 8.0) < 1e-12);
    drive_destroy(d);
}

/* Same scene and seed: the same run, bit for bit; another seed: another run. */
static void run_state(uint64_t seed, double *pos, double *vel)
{
    static scene sc;
    char sd[64];
    snprintf(sd, sizeof sd, "layer.seed=%llu", (unsigned long long)seed);
    const char *sets[] = {"layer.lx=12", "layer.ly=6", "layer.depth=4", "run.cycles=3", sd};
    load(&sc, sets, 5);
    sim *s = sim_create(&sc, err, sizeof err);
    assert_non_null(s);
    assert_int_equal(sim_run(s, NULL, NULL, NULL, NULL, err, sizeof err), 0);
    sim_state(s, pos, vel, NULL);
    sim_destroy(s);
}

static void test_reproducible(void **state)
{
    (void)state;
    size_t n = 12 * 6 * 4;
    double *p1 = malloc(3 * n * sizeof(double)), *v1 = malloc(3 * n * sizeof(double));
    double *p2 = malloc(3 * n * sizeof(double)), *v2 = malloc(3 * n * sizeof(double));
    run_state(5, p1, v1);
    run_state(5, p2, v2);
    assert_memory_equal(p1, p2, 3 * n * sizeof(double));
    assert_memory_equal(v1, v2, 3 * n * sizeof(double));
    run_state(6, p2, v2);
    assert_true(memcmp(p1, p2, 3 * n * sizeof(double)) != 0);
    free(p1);
    free(v1);
    free(p2);
    free(v2);
}

/* The bed settled on the still plate does not depend on the drive that
 * follows (docs/FIDELITY.md: a Gamma scan starts every Gamma from the same
 * bed): the state just before driving starts is the same, bit for bit, for
 * Gamma = 3.0, 7.2 and a protocol from 2.0 to 7.8, and differs for another
 * seed (so the comparison can fail). */
static void settled_state(const char *common, const char *drive_set, const char *seed, double *pos,
                          double *vel, double *w)
{
    static scene sc;
    const char *sets[] = {"layer.lx=16",
                          "layer.ly=6",
                          "layer.depth=4",
                          "run.settle_cycles=1",
                          "run.cycles=2",
                          "drive.fstar=0.9",
                          seed,
                          drive_set,
                          common};
    load(&sc, sets, 9);
    sim *s = sim_create(&sc, err, sizeof err);
    assert_non_null(s);
    /* Just before the drive starts: the plate is at rest there, exactly. */
    assert_int_equal(sim_advance(s, scene_period(&sc) * (1.0 - 1e-6), err, sizeof err), 0);
    sim_state(s, pos, vel, w);
    sim_destroy(s);
}

static void test_settled_bed_independent_of_drive(void **state)
{
    (void)state;
    size_t n = 16 * 6 * 4, sz = 3 * n * sizeof(double);
    double *p[4], *v[4], *w[4];
    for (int k = 0; k < 4; k++) {
        p[k] = malloc(sz);
        v[k] = malloc(sz);
        w[k] = malloc(sz);
    }
    const char *on = "run.common_bed=1";
    settled_state(on, "drive.gamma=3.0", "layer.seed=3", p[0], v[0], w[0]);
    settled_state(on, "drive.gamma=7.2", "layer.seed=3", p[1], v[1], w[1]);
    settled_state(on, "drive.protocol=2.0 until 1, then 7.8", "layer.seed=3", p[2], v[2], w[2]);
    for (int k = 1; k < 3; k++) {
        assert_memory_equal(p[0], p[k], sz);
        assert_memory_equal(v[0], v[k], sz);
        assert_memory_equal(w[0], w[k], sz);
    }
    settled_state(on, "drive.gamma=3.0", "layer.seed=4", p[3], v[3], w[3]);
    assert_true(memcmp(p[0], p[3], sz) != 0);
    /* Without common_bed the settling sees the stroke: the two beds differ
     * (in the last bits; that is what the key is for). */
    settled_state("run.common_bed=0", "drive.gamma=3.0", "layer.seed=3", p[1], v[1], w[1]);
    settled_state("run.common_bed=0", "drive.gamma=7.2", "layer.seed=3", p[2], v[2], w[2]);
    assert_true(memcmp(p[1], p[2], sz) != 0 || memcmp(v[1], v[2], sz) != 0);
    for (int k = 0; k < 4; k++) {
        free(p[k]);
        free(v[k]);
        free(w[k]);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_energy_elastic_gas_over_plate),
        cmocka_unit_test(test_hardsphere_momentum),
        cmocka_unit_test(test_checker_catches_violations),
        cmocka_unit_test(test_two_grains_in_contact),
        cmocka_unit_test(test_grazing_plate_contact),
        cmocka_unit_test(test_stacked_rider_friction),
        cmocka_unit_test(test_stiff_scenes),
        cmocka_unit_test(test_drive_protocol),
        cmocka_unit_test(test_reproducible),
        cmocka_unit_test(test_settled_bed_independent_of_drive),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
