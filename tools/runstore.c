/* runstore: sim.h5 of a gransim run, its view fields and its checkpoint
 * (runstore.h). */
#include "runstore.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "checkpoint.h"
#include "geom.h"

/* A slab that spans the whole box in y holds every grain: size it n rows
 * exactly, not fields' 1.5 x the first frame (room for grains drifting in). */
static int slab_is_all(const scene *sc)
{
    double lo, hi;
    scene_y_range(sc, &lo, &hi);
    return sc->dimension == 2 || sc->slab_width <= 0.0 ||
           (sc->slab_y - 0.5 * sc->slab_width < lo && sc->slab_y + 0.5 * sc->slab_width > hi);
}

static int declare_fields(h5s *store, viewstore *vs, char *err, size_t errlen)
{
    double cell[2], origin[2];
    fields_grid(vs->f, NULL, NULL, cell, origin);
    for (int w = 0; w < FIELDS_COUNT; w++) {
        size_t dims[3];
        vs->id[w] = -1;
        if (!fields_get(vs->f, w, dims))
            continue;
        int rank = dims[1] ? 2 : 1;
        const char *path = fields_group(w);
        int slab = w >= FIELDS_SLAB_POSITION;
        vs->id[w] = h5s_add_field(store, path, rank, dims, slab ? NULL : cell, slab ? NULL : origin,
                                  err, errlen);
        if (vs->id[w] < 0)
            return 1;
        if (h5s_set_unit(store, vs->id[w], fields_unit(w))) {
            snprintf(err, errlen, "%s: cannot write its unit", path);
            return 1;
        }
    }
    vs->count_id = -1;
    if (vs->id[FIELDS_SLAB_POSITION] >= 0) {
        vs->count_id = h5s_add_count(store, "/particles/grains/slab/count", err, errlen);
        if (vs->count_id < 0)
            return 1;
    }
    vs->declared = 1;
    return 0;
}

int runstore_fields(h5s *store, viewstore *vs, const sim_frame *fr, char *err, size_t errlen)
{
    if (fields_compute(vs->f, fr->n, fr->pos, fr->vel, fr->plate_z)) {
        snprintf(err, errlen, "frame %lld: %s", (long long)fr->index, fields_error(vs->f));
        return 1;
    }
    if (!vs->declared && declare_fields(store, vs, err, errlen))
        return 1;
    for (int w = 0; w < FIELDS_COUNT; w++)
        if (vs->id[w] >= 0)
            h5s_set_field(store, vs->id[w], fields_get(vs->f, w, NULL));
    if (vs->count_id >= 0)
        h5s_set_count(store, vs->count_id, (int32_t)fields_slab_count(vs->f));
    if (fields_slab_dropped(vs->f) > vs->dropped_max)
        vs->dropped_max = fields_slab_dropped(vs->f);
    return 0;
}

/* The box of /particles/grains/box (FORMAT.md): x and y the layer's edges
 * (1 for the plane of dimension 2), z the height of the engine's cell grid,
 * from the plate's lowest position -A up to A + 3 N + 10 (A the largest
 * plate amplitude of the run). z has no wall: a grain may fly above it. A
 * hardsphere scene's box is its periodic cube and its clock's unit 1. */
static void store_geometry(const scene *sc, size_t n, h5s_geom *geo)
{
    layer_geom g;
    geom_from_scene(sc, &g);
    *geo = (h5s_geom){.n = n, .frequency = scene_frequency(sc), .period = g.period};
    double w = 2.0 * M_PI * geo->frequency;
    geo->edges[2] = 2.0 * g.gamma_max / (w * w) + 3.0 * g.depth + 10.0;
    if (sc->geometry == SCENE_CYLINDER) {
        geo->edges[0] = g.lx;
        geo->edges[1] = g.ly;
        geo->boundary[0] = geo->boundary[1] = geo->boundary[2] = "none";
    } else if (sc->geometry == SCENE_HARDSPHERE) {
        double L = geom_hardsphere_edge((double)n, sc->packing);
        geo->edges[0] = geo->edges[1] = geo->edges[2] = L;
        geo->boundary[0] = geo->boundary[1] = geo->boundary[2] = "periodic";
        geo->frequency = 1.0;
    } else {
        geo->edges[0] = g.lx;
        geo->edges[1] = g.dimension == 3 ? g.ly : 1.0;
        geo->boundary[0] = "periodic";
        geo->boundary[1] = g.dimension == 3 ? "periodic" : "none";
        geo->boundary[2] = "none";
    }
}

/* Open sim.h5 and the binning of the scene's views. Returns 0, 1 or 2. */
int runstore_open(h5s **store, viewstore *vs, const scene *sc, const char *out, int force, size_t n,
                  char *err, size_t errlen)
{
    if (sc->views && sc->geometry == SCENE_HARDSPHERE) {
        snprintf(err, errlen,
                 "%s: [output] views: a hardsphere scene has no plate and no layer "
                 "to view; set views = none",
                 sc->path[0] ? sc->path : "scene");
        return 2;
    }
    vs->f = NULL;
    if (sc->views) {
        layer_geom g;
        geom_from_scene(sc, &g);
        vs->f = fields_create(&g, slab_is_all(sc) ? n : 0, sc->views, err, errlen);
        if (!vs->f)
            return 2;
    }
    h5s_geom geo;
    store_geometry(sc, n, &geo);
    int rc = 1;
    *store = h5s_create(out, force, sc, &geo, &rc, err, errlen);
    return *store ? 0 : rc;
}

/* --resume: reopen the cut-short store FILE (for PATH) and its view
 * fields, with the slab as many rows as the file's. Returns 0, 1 or 2. */
int runstore_reopen(h5s **store, viewstore *vs, const scene *sc, const char *file, const char *path,
                    size_t n, char *err, size_t errlen)
{
    h5s_geom geo;
    store_geometry(sc, n, &geo);
    int rc = 1;
    *store = h5s_reopen(file, path, sc, &geo, &rc, err, errlen);
    if (!*store || !sc->views)
        return *store ? 0 : rc;
    size_t slab_max = 0;
    if (slab_is_all(sc)) {
        slab_max = n;
    } else if (sc->views & FIELDS_VIEW_SIDE) {
        int64_t rows = h5s_stored_rows(*store, "/particles/grains/slab/position/value");
        if (rows < 1 || rows > (int64_t)n) {
            snprintf(err, errlen,
                     "%s: /particles/grains/slab/position/value: missing, or not "
                     "1..%zu rows",
                     file, n);
            return 2;
        }
        slab_max = (size_t)rows;
    }
    layer_geom g;
    geom_from_scene(sc, &g);
    vs->f = fields_create(&g, slab_max, sc->views, err, errlen);
    return vs->f ? 0 : 2;
}

/* The checkpoint as the store's writer (h5s_set_writer). */
typedef struct ckwriter {
    ckpt *ck;
    const sim *s;
} ckwriter;

static int ck_frame(void *user, int64_t frames, char *err, size_t errlen)
{
    ckwriter *w = user;
    return ckpt_write(w->ck, w->s, frames, err, errlen);
}

static void ck_close(void *user)
{
    ckwriter *w = user;
    ckpt_close(w->ck);
    free(w);
}

int runstore_checkpoint(h5s *store, sim *s, int reopened, const char *path, char *err,
                        size_t errlen)
{
    ckwriter *w = calloc(1, sizeof *w);
    if (!w) {
        snprintf(err, errlen, "out of memory");
        return 1;
    }
    w->s = s;
    hid_t file = (hid_t)h5s_file(store);
    const char *name = h5s_file_name(store);
    int rc = 1;
    if (reopened) {
        w->ck = ckpt_open(file, name, s, &rc, err, errlen);
        if (w->ck && (rc = ckpt_read(w->ck, name, s, h5s_frames(store), err, errlen))) {
            ckpt_close(w->ck);
            w->ck = NULL;
        }
    } else {
        w->ck = ckpt_create(file, s, err, errlen);
        if (!w->ck) {
            size_t l = strlen(err);
            snprintf(err + l, errlen - l, " in %s", path);
        }
    }
    if (!w->ck) {
        free(w);
        return rc;
    }
    h5s_writer wr = {ck_frame, ck_close, w};
    return h5s_set_writer(store, &wr, err, errlen);
}
