/* fields_: the binned view fields of docs/FORMAT.md on hand-placed grains. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <cmocka.h>
#include <string.h>

#include "fields.h"

#define ALL FIELDS_VIEW_ALL

static fields *box(double lx, double ly, double cell, int views)
{
    char err[256];
    layer_geom g = {
        .dimension = 3, .lx = lx, .ly = ly, .field_cell = cell, .slab_y = 2.0, .slab_width = 1.0};
    fields *f = fields_create(&g, 0, views, err, sizeof err);
    assert_non_null(f);
    return f;
}

/* Grid shape and cell centres follow nx = round(Lx / cell). */
static void test_grid(void **st)
{
    (void)st;
    fields *f = box(10.0, 4.0, 1.1, ALL);
    size_t nx, ny;
    double cell[2], org[2];
    fields_grid(f, &nx, &ny, cell, org);
    assert_int_equal(nx, 9);
    assert_int_equal(ny, 4);
    assert_float_equal(cell[0], 10.0 / 9, 1e-12);
    assert_float_equal(cell[1], 1.0, 1e-12);
    assert_float_equal(org[0], 0.0, 0);
    fields_destroy(f);
}

/* Two grains in one column, one in another; z_p shifts every height. */
static void test_heights(void **st)
{
    (void)st;
    fields *f = box(4.0, 2.0, 1.0, ALL);
    float pos[] = {0.5f, 0.5f, 1.0f, 0.6f, 0.4f, 3.0f, 2.5f, 1.5f, 2.0f};
    float vel[] = {3.0f, 4.0f, 1.0f, 0.0f, 0.0f, -3.0f, -2.0f, 0.0f, 0.5f};
    assert_int_equal(fields_compute(f, 3, pos, vel, 0.25), 0);
    size_t d[3];
    const float *sh = fields_get(f, FIELDS_SURFACE_HEIGHT, d);
    assert_int_equal(d[0], 2);
    assert_int_equal(d[1], 4);
    assert_float_equal(sh[0], 3.0 + 0.5 - 0.25, 1e-6); /* max z + 1/2 - z_p */
    assert_float_equal(sh[1 * 4 + 2], 2.0 + 0.5 - 0.25, 1e-6);
    assert_true(isnan(sh[1])); /* empty column */
    const float *mh = fields_get(f, FIELDS_MEAN_HEIGHT, NULL);
    assert_float_equal(mh[0], 2.0 - 0.25, 1e-6);
    const float *ph = fields_get(f, FIELDS_MOMENTUM_H, NULL);
    assert_float_equal(ph[0], (5.0 + 0.0) / 2, 1e-6); /* mean of sqrt(vx^2+vy^2) */
    const float *pz = fields_get(f, FIELDS_MOMENTUM_Z, NULL);
    assert_float_equal(pz[0], (1.0 - 3.0) / 2, 1e-6);
    assert_float_equal(pz[6], 0.5, 1e-6);
    const float *px = fields_get(f, FIELDS_SPACETIME_PX, d);
    assert_int_equal(d[0], 4);
    assert_float_equal(px[0], 1.5, 1e-6); /* over y and z */
    assert_float_equal(px[2], -2.0, 1e-6);
    assert_true(isnan(px[3]));
    fields_destroy(f);
}

/* Slab: |y - slab_y| < w/2, NaN padded to 1.5 x the first count. */
static void test_slab(void **st)
{
    (void)st;
    fields *f = box(4.0, 4.0, 1.0, FIELDS_VIEW_SIDE);
    float pos[] = {1, 2.2f, 1, 2, 1.0f, 1, 3, 1.8f, 2, 1, 2.45f, 3};
    float vel[12] = {7, 0, 0, 0, 0, 0, 8, 0, 0, 9, 0, 0};
    assert_int_equal(fields_compute(f, 4, pos, vel, 0.0), 0);
    size_t d[3];
    const float *sp = fields_get(f, FIELDS_SLAB_POSITION, d);
    const float *sv = fields_get(f, FIELDS_SLAB_VELOCITY, NULL);
    assert_int_equal(fields_slab_count(f), 3);
    assert_int_equal(d[0], 5); /* 3 + ceil(3/2) */
    assert_int_equal(d[1], 3);
    assert_float_equal(sp[3], 3.0, 0);
    assert_float_equal(sv[6], 9.0, 0);
    assert_true(isnan(sp[9]) && isnan(sv[14]));
    /* more grains than rows: the first ones are kept, the rest counted */
    float many[3 * 8];
    for (int k = 0; k < 8; k++) {
        many[3 * k] = (float)(0.5 * k);
        many[3 * k + 1] = 2.0f;
        many[3 * k + 2] = 1.0f;
    }
    assert_int_equal(fields_compute(f, 8, many, NULL, 0.0), 0);
    assert_int_equal(fields_slab_count(f), 5);
    assert_int_equal(fields_slab_dropped(f), 3);
    fields_destroy(f);
}

/* Space-time strip: only grains with |y - spacetime_y| < w/2 enter <p_x>(x)
 * (Fig. 11b's cut through a bubble); width 0 (unset) takes them all. */
static void test_strip(void **st)
{
    (void)st;
    char err[256];
    float pos[] = {0.5f, 1.0f, 1.0f, 0.5f, 3.0f, 1.0f, 0.6f, 1.4f, 2.0f, 2.5f, 3.2f, 1.0f};
    float vel[] = {2.0f, 0, 0, 10.0f, 0, 0, 4.0f, 0, 0, -1.0f, 0, 0};
    layer_geom g = {.dimension = 3,
                    .lx = 4,
                    .ly = 4,
                    .field_cell = 1,
                    .spacetime_y = 1.0,
                    .spacetime_width = 1.0};
    fields *f = fields_create(&g, 0, FIELDS_VIEW_SPACETIME, err, sizeof err);
    assert_non_null(f);
    assert_int_equal(fields_compute(f, 4, pos, vel, 0.0), 0);
    const float *px = fields_get(f, FIELDS_SPACETIME_PX, NULL);
    assert_float_equal(px[0], (2.0 + 4.0) / 2, 1e-6); /* y = 1.0 and 1.4 in, 3.0 out */
    assert_true(isnan(px[2]));                        /* its only grain is at y = 3.2 */
    fields_destroy(f);
    g.spacetime_width = 0.0;
    f = fields_create(&g, 0, FIELDS_VIEW_SPACETIME, err, sizeof err);
    assert_non_null(f);
    assert_int_equal(fields_compute(f, 4, pos, vel, 0.0), 0);
    px = fields_get(f, FIELDS_SPACETIME_PX, NULL);
    assert_float_equal(px[0], (2.0 + 10.0 + 4.0) / 3, 1e-6);
    assert_float_equal(px[2], -1.0, 1e-6);
    fields_destroy(f);
}

/* Cylinder: origin -D/2, cells outside the disc NaN even when filled. */
static void test_cylinder(void **st)
{
    (void)st;
    char err[256];
    layer_geom g = {.dimension = 3, .cylinder = 1, .lx = 10, .ly = 10, .field_cell = 1};
    fields *f = fields_create(&g, 0, FIELDS_VIEW_HEIGHT, err, sizeof err);
    assert_non_null(f);
    double org[2];
    fields_grid(f, NULL, NULL, NULL, org);
    assert_float_equal(org[0], -5.0, 0);
    float pos[] = {-4.8f, -4.8f, 1.0f, 0.2f, 0.3f, 2.0f};
    assert_int_equal(fields_compute(f, 2, pos, NULL, 0.0), 0);
    const float *mh = fields_get(f, FIELDS_MEAN_HEIGHT, NULL);
    assert_true(isnan(mh[0])); /* corner cell lies outside the disc */
    assert_float_equal(mh[5 * 10 + 5], 2.0, 1e-6);
    assert_null(fields_get(f, FIELDS_MOMENTUM_H, NULL)); /* not requested */
    fields_destroy(f);
}

/* Dimension 2: one row, y ignored; NaN grains skipped; bad input refused. */
static void test_2d_and_errors(void **st)
{
    (void)st;
    char err[256];
    layer_geom g = {.dimension = 2, .lx = 8, .field_cell = 2};
    fields *f = fields_create(&g, 0, FIELDS_VIEW_HEIGHT | FIELDS_VIEW_SPACETIME, err, sizeof err);
    assert_non_null(f);
    size_t nx, ny;
    fields_grid(f, &nx, &ny, NULL, NULL);
    assert_int_equal(nx, 4);
    assert_int_equal(ny, 1);
    float pos[] = {7.99f, 0, 1.0f, NAN, 0, 1.0f, 8.0f, 0, 3.0f};
    float vel[] = {1, 0, 0, 5, 0, 0, 3, 0, 0};
    assert_int_equal(fields_compute(f, 3, pos, vel, 0.0), 0);
    const float *mh = fields_get(f, FIELDS_MEAN_HEIGHT, NULL);
    assert_float_equal(mh[3], 2.0, 1e-6); /* x = Lx lands in the last bin */
    assert_float_equal(fields_get(f, FIELDS_SPACETIME_PX, NULL)[3], 2.0, 1e-6);
    assert_int_equal(fields_compute(f, 3, pos, NULL, 0.0), -1);
    assert_non_null(strstr(fields_error(f), "velocities"));
    fields_destroy(f);
    layer_geom bad = {.dimension = 3, .lx = 8, .ly = 8, .field_cell = 0};
    assert_null(fields_create(&bad, 0, FIELDS_VIEW_TOP, err, sizeof err));
    assert_non_null(strstr(err, "cell"));
}

/* The views' table: one row per bit in bit order, the names of
 * FIELDS_VIEW_NAMES (the scene key's choices) in that order, lookups by bit
 * and name agree, and every stored field belongs to exactly one view. */
static void test_view_table(void **st)
{
    (void)st;
    char names[128] = "";
    unsigned seen = 0;
    for (int k = 0; k < FIELDS_NVIEW; k++) {
        const fields_view *r = fields_view_at(k);
        assert_non_null(r);
        assert_int_equal(r->bit, 1 << k);
        assert_ptr_equal(fields_view_of(r->bit), r);
        assert_ptr_equal(fields_view_named(r->name), r);
        assert_string_equal(fields_view_name(r->bit), r->name);
        assert_int_equal(r->optional & ~r->fields, 0);
        assert_true(r->from & FIELDS_FROM_POSITIONS);
        assert_int_equal(r->from & ~r->uses, 0);
        assert_int_equal(r->fields & seen, 0);
        seen |= r->fields;
        size_t l = strlen(names);
        snprintf(names + l, sizeof names - l, "%s%s", k ? "|" : "", r->name);
    }
    assert_string_equal(names, FIELDS_VIEW_NAMES);
    assert_int_equal(seen, (1u << FIELDS_COUNT) - 1);
    assert_null(fields_view_at(FIELDS_NVIEW));
    assert_null(fields_view_of(FIELDS_VIEW_TOP | FIELDS_VIEW_SIDE));
    assert_null(fields_view_named("photo"));
    assert_string_equal(fields_view_name(0), "?");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_grid),          cmocka_unit_test(test_heights),
        cmocka_unit_test(test_slab),          cmocka_unit_test(test_cylinder),
        cmocka_unit_test(test_2d_and_errors), cmocka_unit_test(test_strip),
        cmocka_unit_test(test_view_table),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
