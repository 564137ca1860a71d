/* checkpoint: the engine's state in /checkpoint of sim.h5 (see checkpoint.h
 * for what is stored and why a kill cannot leave it torn).
 *
 * Layout of each slot (docs/FORMAT.md): in slot order (the engine's own
 * labels, which reorder() permutes; /checkpoint/slotK/grain_int column 2
 * maps them to the stored grain labels)
 *   grain_real  f64 [n][12]  t, r[3], v[3], w[3], tcol, toff
 *   grain_int   i64 [n][7]   count, state, label, cell, next, prev, wev
 *   event_real  f64 [n]      calendar time
 *   event_int   i64 [n][5]   type, partner, partner count, face dim, dir
 *   cell_head   i64 [cells]  first slot of each cell list, -1 empty
 *   clock_real  f64 [3]      now, ev_win.t0, root_win.t0
 *   clock_int   i64 [8 + 11] frames, frame_index, next_reorder, ev_win.k0,
 *                            ev_win.len, root_win.k0, root_win.len,
 *                            checksum, the counters (sim_counter_names)
 * Doubles are stored as the float64 bits the engine holds (+-inf included),
 * so nothing is rounded. A rider's r[2] is its height above the plate. The
 * per-grain tally wev is indexed by label, not slot (as in sim.c).
 *
 * Reading trusts nothing: types, ranks and shapes first, then the checksum,
 * then every value's range and the cell lists' structure, each refusal one
 * line naming the file and the dataset.
 */
#include "checkpoint.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "h5attr.h"
#include "sim_impl.h"

#define CKPT_FORMAT 1
#define GREAL       12
#define GINT        7
#define EINT        5
#define CREAL       3
#define CHEAD       8
#define CINT        (CHEAD + SIM_NCOUNTERS)

enum { D_GREAL, D_GINT, D_EREAL, D_EINT, D_HEAD, D_CREAL, D_CINT, ND };
static const char *const dnames[ND] = {"grain_real", "grain_int",  "event_real", "event_int",
                                       "cell_head",  "clock_real", "clock_int"};

/* In-memory image of one slot, in the stored layout. */
typedef struct image {
    double *greal, *ereal, creal[CREAL];
    int64_t *gint, *eint, *head, cint[CINT];
} image;

struct ckpt {
    hid_t group;
    hid_t d[2][ND];
    size_t n, ncells;
    int nslot; /* 2, or 1 for a bed */
    int bed;   /* a bed (ckpt_create_bed): the state at the end of settling */
    image im;
};

static void dims_of(const ckpt *c, int k, int *rank, hsize_t d[2])
{
    static const int cols[ND] = {GREAL, GINT, 0, EINT, 0, 0, 0};
    d[0] = k == D_HEAD ? c->ncells : k == D_CREAL ? CREAL : k == D_CINT ? CINT : c->n;
    d[1] = (hsize_t)cols[k];
    *rank = cols[k] ? 2 : 1;
}

static int is_real(int k) { return k == D_GREAL || k == D_EREAL || k == D_CREAL; }

static void *buf_of(image *im, int k)
{
    void *b[ND] = {im->greal, im->gint, im->ereal, im->eint, im->head, im->creal, im->cint};
    return b[k];
}

static int image_alloc(image *im, size_t n, size_t ncells)
{
    im->greal = malloc(n * GREAL * sizeof(double));
    im->gint = malloc(n * GINT * sizeof(int64_t));
    im->ereal = malloc(n * sizeof(double));
    im->eint = malloc(n * EINT * sizeof(int64_t));
    im->head = malloc(ncells * sizeof(int64_t));
    return !im->greal || !im->gint || !im->ereal || !im->eint || !im->head;
}

static void image_free(image *im)
{
    free(im->greal);
    free(im->gint);
    free(im->ereal);
    free(im->eint);
    free(im->head);
}

/* 64-bit FNV-1a over whole words: a torn or foreign slot does not match. */
static uint64_t mix(uint64_t h, const void *p, size_t bytes)
{
    const unsigned char *b = p;
    for (size_t k = 0; k + 8 <= bytes; k += 8) {
        uint64_t w;
        memcpy(&w, b + k, 8);
        h = (h ^ w) * 0x100000001b3ULL;
    }
    return h;
}

static uint64_t image_sum(const ckpt *c, image *im)
{
    int64_t keep = im->cint[7];
    im->cint[7] = 0;
    uint64_t h = 0xcbf29ce484222325ULL;
    for (int k = 0; k < ND; k++) {
        int rank;
        hsize_t d[2];
        dims_of(c, k, &rank, d);
        size_t el = (size_t)d[0] * (rank == 2 ? (size_t)d[1] : 1);
        h = mix(h, buf_of(im, k), el * 8);
    }
    im->cint[7] = keep;
    return h;
}

uint64_t ckpt_scene_hash(const scene *sc)
{
    uint64_t h = 0xcbf29ce484222325ULL;
    for (int i = 0; i < scene_key_count(); i++) {
        scene_key k;
        scene_key_get(i, &k);
        char val[SCENE_STR + 64], line[2 * SCENE_STR + 128];
        scene_get_text(sc, k.section, k.key, val, sizeof val);
        int l = snprintf(line, sizeof line, "%s.%s=%s\n", k.section, k.key, val);
        for (int j = 0; j < l && j < (int)sizeof line; j++)
            h = (h ^ (unsigned char)line[j]) * 0x100000001b3ULL;
    }
    return h;
}

/* ---------- sim -> image -> file ---------- */

static void counters_to(const sim_counters *cn, int64_t *out)
{
    uint64_t v[SIM_NCOUNTERS];
    sim_counters_array(cn, v);
    for (int k = 0; k < SIM_NCOUNTERS; k++)
        out[k] = (int64_t)v[k];
}

static void counters_from(const int64_t *in, sim_counters *cn)
{
    uint64_t *f[SIM_NCOUNTERS] = {&cn->events, &cn->pair,       &cn->plate,    &cn->wall,
                                  &cn->cell,   &cn->rest,       &cn->takeoff,  &cn->tc_elastic,
                                  &cn->stale,  &cn->root_iters, &cn->wall_slow};
    for (int k = 0; k < SIM_NCOUNTERS; k++)
        *f[k] = (uint64_t)in[k];
}

static void fill_image(ckpt *c, const sim *s, int64_t frames)
{
    image *im = &c->im;
    for (size_t i = 0; i < s->n; i++) {
        const grain *q = &s->p[i];
        const grain_cold *w = &s->cold[i];
        double *r = im->greal + i * GREAL;
        r[0] = q->t;
        memcpy(r + 1, q->r, sizeof q->r);
        memcpy(r + 4, q->v, sizeof q->v);
        memcpy(r + 7, w->w, sizeof w->w);
        r[10] = w->tcol;
        r[11] = w->toff;
        int64_t *g = im->gint + i * GINT;
        g[0] = q->count;
        g[1] = q->state;
        g[2] = s->id[i];
        g[3] = s->gr->cell[i];
        g[4] = s->gr->next[i];
        g[5] = s->gr->prev[i];
        g[6] = s->wev[i];
        const event *e = &s->ev[i];
        im->ereal[i] = e->t;
        int64_t *ei = im->eint + i * EINT;
        ei[0] = e->type;
        ei[1] = e->partner;
        ei[2] = e->pcount;
        ei[3] = e->dim;
        ei[4] = e->dir;
    }
    for (size_t k = 0; k < s->gr->ncells; k++)
        im->head[k] = s->gr->head[k];
    im->creal[0] = s->now;
    im->creal[1] = s->ev_win.t0;
    im->creal[2] = s->root_win.t0;
    int64_t h[CHEAD] = {frames,
                        frames,
                        (int64_t)s->next_reorder,
                        (int64_t)s->ev_win.k0,
                        (int64_t)s->ev_win.len,
                        (int64_t)s->root_win.k0,
                        (int64_t)s->root_win.len,
                        0};
    memcpy(im->cint, h, sizeof h);
    counters_to(&s->cnt, im->cint + CHEAD);
    uint64_t sum = image_sum(c, im);
    memcpy(&im->cint[7], &sum, 8);
}

static int write_attrs(hid_t g, const ckpt *c, uint64_t hash)
{
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, strlen(GS_VERSION) + 1);
    int bad = h5a_num(g, "version", t, GS_VERSION, 1);
    H5Tclose(t);
    int fmt = CKPT_FORMAT;
    int64_t n = (int64_t)c->n, nc = (int64_t)c->ncells;
    bad |= h5a_num(g, "format", H5T_NATIVE_INT, &fmt, 1);
    bad |= h5a_num(g, "grains", H5T_NATIVE_INT64, &n, 1);
    bad |= h5a_num(g, "cells", H5T_NATIVE_INT64, &nc, 1);
    bad |= h5a_num(g, "scene_hash", H5T_NATIVE_UINT64, &hash, 1);
    return bad;
}

/* A run's checkpoint holds driven states, in the run's grid (common_bed =
 * 2: gr_run until the drive starts); a bed the sim as it stands. */
static ckpt *ckpt_new(const sim *s, int bed)
{
    ckpt *c = calloc(1, sizeof *c);
    if (!c)
        return NULL;
    c->group = -1;
    for (int k = 0; k < 2 * ND; k++)
        c->d[k / ND][k % ND] = -1;
    c->n = s->n;
    c->bed = bed;
    c->nslot = bed ? 1 : 2;
    c->ncells = (!bed && s->gr_run ? s->gr_run : s->gr)->ncells;
    if (image_alloc(&c->im, c->n, c->ncells)) {
        ckpt_close(c);
        return NULL;
    }
    return c;
}

static ckpt *create(hid_t file, const sim *s, int bed, uint64_t hash, char *err, size_t errlen)
{
    ckpt *c = ckpt_new(s, bed);
    if (!c) {
        snprintf(err, errlen, "out of memory for the checkpoint of %zu grains", s->n);
        return NULL;
    }
    c->group = H5Gcreate2(file, "/checkpoint", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    int bad = c->group < 0 || write_attrs(c->group, c, hash);
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_layout(dcpl, H5D_CONTIGUOUS);
    H5Pset_alloc_time(dcpl, H5D_ALLOC_TIME_EARLY); /* overwritten in place: no allocation later */
    for (int slot = 0; slot < c->nslot && !bad; slot++) {
        char name[16];
        snprintf(name, sizeof name, "slot%d", slot);
        hid_t g = H5Gcreate2(c->group, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        bad |= g < 0;
        for (int k = 0; k < ND && !bad; k++) {
            int rank;
            hsize_t d[2];
            dims_of(c, k, &rank, d);
            hid_t sp = H5Screate_simple(rank, d, NULL);
            c->d[slot][k] = H5Dcreate2(g, dnames[k], is_real(k) ? H5T_IEEE_F64LE : H5T_STD_I64LE,
                                       sp, H5P_DEFAULT, dcpl, H5P_DEFAULT);
            H5Sclose(sp);
            bad |= c->d[slot][k] < 0;
        }
        if (g >= 0)
            H5Gclose(g);
    }
    H5Pclose(dcpl);
    if (bad) {
        snprintf(err, errlen, "cannot create /checkpoint (HDF5 error; disk full or permissions?)");
        ckpt_close(c);
        return NULL;
    }
    return c;
}

int ckpt_write(ckpt *c, const sim *s, int64_t frames, char *err, size_t errlen)
{
    fill_image(c, s, frames);
    int slot = (int)(frames % 2);
    for (int k = 0; k < ND; k++)
        if (H5Dwrite(c->d[slot][k], is_real(k) ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT64, H5S_ALL,
                     H5S_ALL, H5P_DEFAULT, buf_of(&c->im, k)) < 0) {
            snprintf(err, errlen, "cannot write /checkpoint/slot%d/%s (HDF5 error; disk full?)",
                     slot, dnames[k]);
            return 1;
        }
    return 0;
}

ckpt *ckpt_create(hid_t file, const sim *s, char *err, size_t errlen)
{
    return create(file, s, 0, ckpt_scene_hash(&s->sc), err, errlen);
}

ckpt *ckpt_create_bed(hid_t file, const sim *s, uint64_t hash, char *err, size_t errlen)
{
    return create(file, s, 1, hash, err, errlen);
}

void ckpt_close(ckpt *c)
{
    if (!c)
        return;
    for (int k = 0; k < 2 * ND; k++)
        if (c->d[k / ND][k % ND] >= 0)
            H5Dclose(c->d[k / ND][k % ND]);
    if (c->group >= 0)
        H5Gclose(c->group);
    image_free(&c->im);
    free(c);
}

/* ---------- file -> image -> sim ---------- */

static int bad_input(int *rc, char *err, size_t errlen, const char *path, const char *what)
{
    *rc = 2;
    snprintf(err, errlen, "%s: /checkpoint: %s", path, what);
    return 1;
}

/* A scalar attribute of class cls (H5T_INTEGER, H5T_STRING) read as type. */
static int attr_read(hid_t obj, const char *name, H5T_class_t cls, hid_t type, void *v)
{
    hid_t a = H5Aexists(obj, name) > 0 ? H5Aopen(obj, name, H5P_DEFAULT) : -1;
    if (a < 0)
        return 1;
    hid_t t = H5Aget_type(a), sp = H5Aget_space(a);
    int ok = H5Tget_class(t) == cls && H5Sget_simple_extent_npoints(sp) == 1 &&
             (cls != H5T_STRING || (H5Tis_variable_str(t) == 0 && H5Tget_size(t) < 64));
    if (ok && cls == H5T_STRING) {
        hid_t mt = H5Tcopy(t);
        char *s = v;
        memset(s, 0, 64);
        ok = H5Aread(a, mt, s) >= 0;
        s[63] = '\0';
        H5Tclose(mt);
    } else if (ok) {
        ok = H5Aread(a, type, v) >= 0;
    }
    H5Tclose(t);
    H5Sclose(sp);
    H5Aclose(a);
    return !ok;
}

static int check_attrs(const ckpt *c, const char *path, uint64_t hash, int *rc, char *err,
                       size_t errlen)
{
    char ver[64], msg[256];
    int fmt;
    int64_t n, nc;
    uint64_t h;
    if (attr_read(c->group, "version", H5T_STRING, 0, ver) ||
        attr_read(c->group, "format", H5T_INTEGER, H5T_NATIVE_INT, &fmt) ||
        attr_read(c->group, "grains", H5T_INTEGER, H5T_NATIVE_INT64, &n) ||
        attr_read(c->group, "cells", H5T_INTEGER, H5T_NATIVE_INT64, &nc) ||
        attr_read(c->group, "scene_hash", H5T_INTEGER, H5T_NATIVE_UINT64, &h))
        return bad_input(rc, err, errlen, path,
                         "attributes version, format, grains, cells and "
                         "scene_hash must be scalars of their types");
    if (strcmp(ver, GS_VERSION) || fmt != CKPT_FORMAT) {
        snprintf(msg, sizeof msg,
                 "written by gransim %.20s (format %d); this is %s (format %d), "
                 "whose engine may not continue it bit for bit",
                 ver, fmt, GS_VERSION, CKPT_FORMAT);
        return bad_input(rc, err, errlen, path, msg);
    }
    if (h != hash)
        return bad_input(rc, err, errlen, path,
                         c->bed ? "scene_hash does not match the scene's bed keys (a bed of "
                                  "another scene)"
                                : "scene_hash does not match the scene in /parameters (a "
                                  "different scene)");
    if (n != (int64_t)c->n || nc != (int64_t)c->ncells) {
        snprintf(msg, sizeof msg, "grains = %lld, cells = %lld; the stored scene makes %zu and %zu",
                 (long long)n, (long long)nc, c->n, c->ncells);
        return bad_input(rc, err, errlen, path, msg);
    }
    return 0;
}

static int open_slots(ckpt *c, const char *path, int *rc, char *err, size_t errlen)
{
    for (int slot = 0; slot < c->nslot; slot++)
        for (int k = 0; k < ND; k++) {
            char name[64], msg[160];
            snprintf(name, sizeof name, "slot%d/%s", slot, dnames[k]);
            hid_t d = H5Lexists(c->group, name, H5P_DEFAULT) > 0 &&
                              H5Oexists_by_name(c->group, name, H5P_DEFAULT) > 0
                          ? H5Dopen2(c->group, name, H5P_DEFAULT)
                          : -1;
            c->d[slot][k] = d;
            int rank;
            hsize_t want[2], got[2] = {0, 0};
            dims_of(c, k, &rank, want);
            int ok = d >= 0;
            if (ok) {
                hid_t t = H5Dget_type(d), sp = H5Dget_space(d);
                ok = H5Tget_class(t) == (is_real(k) ? H5T_FLOAT : H5T_INTEGER) &&
                     H5Tget_size(t) == 8 && H5Sget_simple_extent_ndims(sp) == rank &&
                     H5Sget_simple_extent_dims(sp, got, NULL) == rank && got[0] == want[0] &&
                     (rank == 1 || got[1] == want[1]);
                H5Tclose(t);
                H5Sclose(sp);
            }
            if (!ok) {
                snprintf(msg, sizeof msg, "%s: missing, or not %s [%llu%s%s]", name,
                         is_real(k) ? "float64" : "int64", (unsigned long long)want[0],
                         rank == 2 ? "][" : "",
                         rank == 2 ? (k == D_GREAL  ? "12"
                                      : k == D_GINT ? "7"
                                                    : "5")
                                   : "");
                return bad_input(rc, err, errlen, path, msg);
            }
        }
    return 0;
}

static ckpt *open_ckpt(hid_t file, const char *path, const sim *s, int bed, uint64_t hash, int *rc,
                       char *err, size_t errlen)
{
    *rc = 1;
    ckpt *c = ckpt_new(s, bed);
    if (!c) {
        snprintf(err, errlen, "out of memory for the checkpoint of %zu grains", s->n);
        return NULL;
    }
    c->group = H5Lexists(file, "/checkpoint", H5P_DEFAULT) > 0 &&
                       H5Oexists_by_name(file, "/checkpoint", H5P_DEFAULT) > 0
                   ? H5Gopen2(file, "/checkpoint", H5P_DEFAULT)
                   : -1;
    if (c->group < 0) {
        *rc = 2;
        snprintf(err, errlen, "%s: holds no /checkpoint group (%s)", path,
                 bed ? "not a bed gransim --save-bed wrote"
                     : "not written by a gransim that can resume");
        ckpt_close(c);
        return NULL;
    }
    if (check_attrs(c, path, hash, rc, err, errlen) || open_slots(c, path, rc, err, errlen)) {
        ckpt_close(c);
        return NULL;
    }
    *rc = 0;
    return c;
}

ckpt *ckpt_open(hid_t file, const char *path, const sim *s, int *rc, char *err, size_t errlen)
{
    return open_ckpt(file, path, s, 0, ckpt_scene_hash(&s->sc), rc, err, errlen);
}

ckpt *ckpt_open_bed(hid_t file, const char *path, const sim *s, uint64_t hash, int *rc, char *err,
                    size_t errlen)
{
    return open_ckpt(file, path, s, 1, hash, rc, err, errlen);
}

/* Every cell list well formed, each slot in exactly the list of its cell. */
static const char *check_lists(const ckpt *c)
{
    const image *im = &c->im;
    size_t n = c->n, seen = 0;
    for (size_t k = 0; k < c->ncells; k++) {
        int64_t j = im->head[k], prev = -1;
        if (j < -1 || j >= (int64_t)n)
            return "cell_head: a slot out of range";
        while (j >= 0) {
            const int64_t *g = im->gint + (size_t)j * GINT;
            if (g[3] != (int64_t)k || g[5] != prev || ++seen > n)
                return "grain_int: the cell lists (cell, next, prev) do not agree with cell_head";
            prev = j;
            j = g[4];
            if (j < -1 || j >= (int64_t)n)
                return "grain_int: a next slot out of range";
        }
    }
    return seen == n ? NULL : "grain_int: a slot in no cell list";
}

static const char *check_grains(const ckpt *c, double now)
{
    const image *im = &c->im;
    char *label = calloc(c->n, 1);
    if (!label)
        return "out of memory";
    const char *why = NULL;
    for (size_t i = 0; i < c->n && !why; i++) {
        const double *r = im->greal + i * GREAL;
        const int64_t *g = im->gint + i * GINT;
        for (int k = 0; k < 10; k++)
            if (!isfinite(r[k]))
                why = "grain_real: a non-finite time, position, velocity or spin";
        if (!why && !(r[0] <= now))
            why = "grain_real: a grain's own time after the clock";
        else if (!why && (isnan(r[10]) || r[10] == HUGE_VAL || isnan(r[11]) || r[11] == -HUGE_VAL))
            why = "grain_real: tcol must be finite or -inf, toff finite or +inf";
        else if (!why && (g[0] < 0 || g[0] > UINT32_MAX || g[6] < 0 || g[6] > UINT32_MAX))
            why = "grain_int: count and wev must be 0..2^32-1";
        else if (!why && g[1] != ST_FREE && g[1] != ST_RIDE)
            why = "grain_int: state must be 0 (free) or 1 (riding)";
        else if (!why && (g[2] < 0 || g[2] >= (int64_t)c->n || label[g[2]]++))
            why = "grain_int: the labels are not a permutation of 0..n-1";
        else if (!why && (g[3] < 0 || g[3] >= (int64_t)c->ncells))
            why = "grain_int: a cell out of range";
    }
    free(label);
    return why;
}

static const char *check_events(const ckpt *c, double now)
{
    const image *im = &c->im;
    for (size_t i = 0; i < c->n; i++) {
        const int64_t *e = im->eint + i * EINT;
        if (!(im->ereal[i] >= now))
            return "event_real: an event before the clock, or NaN";
        if (e[0] < EV_NONE || e[0] > EV_TAKEOFF)
            return "event_int: type must be 0..5";
        if (e[1] < -1 || e[1] >= (int64_t)c->n || e[1] == (int64_t)i ||
            (e[0] == EV_PAIR && e[1] < 0))
            return "event_int: a partner out of range";
        if (e[2] < 0 || e[2] > UINT32_MAX || e[3] < 0 || e[3] > 2 || e[4] < -1 || e[4] > 1)
            return "event_int: partner count, face dimension or direction out of range";
    }
    return NULL;
}

static const char *check_clock(const image *im, int64_t frames, double t_start)
{
    const int64_t *h = im->cint;
    if (h[0] != frames || h[1] != frames)
        return "clock_int: its frame count is not the file's frames_complete (a torn slot)";
    for (int k = 0; k < CINT; k++)
        if (k != 7 && h[k] < 0)
            return "clock_int: a negative count";
    if (!isfinite(im->creal[0]) || im->creal[0] < t_start || !isfinite(im->creal[1]) ||
        !isfinite(im->creal[2]) || im->creal[1] > im->creal[0] || im->creal[2] > im->creal[0])
        return "clock_real: the clock before the drive's start, or a window after it";
    if (h[4] <= 0 || h[6] <= 0 || h[3] > h[CHEAD] + h[CHEAD + 8] || h[5] > h[CHEAD + 9])
        return "clock_int: the stall windows do not fit the counters";
    return NULL;
}

static void restore(const ckpt *c, sim *s)
{
    const image *im = &c->im;
    if (!c->bed) /* a driven state: in the run's drive and grid (common_bed = 2) */
        sim_take_run_drive(s);
    double *times = (double *)s->scratch; /* >= n doubles (sim.c's scratch_offset) */
    for (size_t i = 0; i < s->n; i++) {
        const double *r = im->greal + i * GREAL;
        const int64_t *g = im->gint + i * GINT, *e = im->eint + i * EINT;
        grain *q = &s->p[i];
        q->t = r[0];
        memcpy(q->r, r + 1, sizeof q->r);
        memcpy(q->v, r + 4, sizeof q->v);
        memcpy(s->cold[i].w, r + 7, sizeof s->cold[i].w);
        s->cold[i].tcol = r[10];
        s->cold[i].toff = r[11];
        q->count = (uint32_t)g[0];
        q->state = (int)g[1];
        s->id[i] = (int)g[2];
        s->gr->cell[i] = (int)g[3];
        s->gr->next[i] = (int)g[4];
        s->gr->prev[i] = (int)g[5];
        s->wev[i] = (uint32_t)g[6];
        s->ev[i] =
            (event){im->ereal[i], (int)e[0], (int)e[1], (uint32_t)e[2], (int)e[3], (int)e[4]};
        times[i] = im->ereal[i];
    }
    for (size_t k = 0; k < s->gr->ncells; k++)
        s->gr->head[k] = (int)im->head[k];
    s->now = im->creal[0];
    s->ev_win = (stall_win){(uint64_t)im->cint[3], (uint64_t)im->cint[4], im->creal[1]};
    s->root_win = (stall_win){(uint64_t)im->cint[5], (uint64_t)im->cint[6], im->creal[2]};
    s->next_reorder = (uint64_t)im->cint[2];
    s->frame_index = im->cint[1];
    counters_from(im->cint + CHEAD, &s->cnt);
    cal_rebuild(s->cal, times); /* (time, slot) is a total order: the same pops */
}

int ckpt_read(ckpt *c, const char *path, sim *s, int64_t frames, char *err, size_t errlen)
{
    int slot = (int)(frames % 2), rc = 2;
    char msg[200];
    for (int k = 0; k < ND; k++)
        if (H5Dread(c->d[slot][k], is_real(k) ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT64, H5S_ALL,
                    H5S_ALL, H5P_DEFAULT, buf_of(&c->im, k)) < 0) {
            snprintf(err, errlen, "%s: /checkpoint/slot%d/%s: cannot read it (damaged?)", path,
                     slot, dnames[k]);
            return 2;
        }
    uint64_t sum;
    memcpy(&sum, &c->im.cint[7], 8);
    const char *why = sum != image_sum(c, &c->im)
                          ? "clock_int: checksum mismatch (a torn or edited slot)"
                          : check_clock(&c->im, frames, drive_start(s->dr));
    if (!why && c->bed && (c->im.creal[0] != drive_start(s->dr) || c->im.cint[1] != 0))
        why = "clock_real: a bed's clock must be the end of settling, with no frame";
    if (!why)
        why = check_grains(c, c->im.creal[0]);
    if (!why)
        why = check_events(c, c->im.creal[0]);
    if (!why)
        why = check_lists(c);
    if (why) {
        snprintf(msg, sizeof msg, "slot%d/%s", slot, why);
        bad_input(&rc, err, errlen, path, msg);
        return rc;
    }
    restore(c, s);
    return 0;
}
