/* scene: the parameters of one run, read from an INI scene file.
 *
 * Every key has a documented default (scene_key_table(), printed by
 * `gransim --help` and listed in the README). scene_load() validates every
 * key (unknown section/key, type, range, contradictory geometry) and fills a
 * one-line message "FILE:LINE: [section] key = value: what is allowed".
 *
 * Units (DESIGN.md section 2): particle diameter sigma = 1, mass m = 1,
 * gravity g = 1; time in sqrt(sigma/g).
 */
#ifndef GS_SCENE_H
#define GS_SCENE_H

#include <stddef.h>
#include <stdint.h>

enum scene_geometry { SCENE_PERIODIC = 0, SCENE_CYLINDER = 1, SCENE_HARDSPHERE = 2 };

/* One segment of a Gamma(t) protocol, in drive cycles counted from the end
 * of settling. A step holds gamma0 until cycle `until`; a ramp goes linearly
 * from gamma0 to gamma1, ending at `until`. The last segment has until = inf. */
typedef struct scene_segment {
    int ramp;
    double gamma0, gamma1;
    double until;
} scene_segment;

#define SCENE_MAX_SEGMENTS 32
#define SCENE_STR          256
/* Limits a scene (and a file read back) must keep: grains in the layer,
 * cells of a view field's grid (round(lx/cell) x round(ly/cell); about 60
 * bytes of working memory each in engine/fields.c). */
#define SCENE_MAX_GRAINS      50000000
#define SCENE_MAX_KEYS        96
#define SCENE_MAX_FIELD_CELLS (1 << 22)

/* Bit flags for [output] store and views. */
enum {
    SCENE_STORE_POSITIONS = 1 << 0,
    SCENE_STORE_VELOCITIES = 1 << 1,
    SCENE_STORE_ANGULAR = 1 << 2,
};

/* Material of one collision partner kind (Walton operator, DESIGN.md s.3). */
typedef struct scene_material {
    double e0;    /* restitution above vc */
    double vc;    /* crossover speed, e(u) = 1 - B u^(3/4) below it */
    double mu;    /* sliding friction coefficient */
    double beta0; /* tangential restitution of rolling contacts */
} scene_material;

typedef struct scene {
    char path[SCENE_STR]; /* file it came from ("" for defaults) */

    /* [layer] */
    int dimension;   /* 2 or 3 */
    int geometry;    /* enum scene_geometry */
    double lx, ly;   /* periodic box edges (sigma) */
    double diameter; /* cylinder diameter (sigma) */
    double depth;    /* N = H/sigma */
    uint64_t seed;
    double packing;     /* hard-sphere mode: volume fraction */
    int64_t particles;  /* hard-sphere mode: count (0 = 4000) */
    double temperature; /* initial <v^2>/3 in hard-sphere mode; initial speed scale otherwise */

    /* [drive] */
    double gamma;             /* constant Gamma when no protocol */
    double fstar;             /* f* = f sqrt(H/g) */
    char protocol[SCENE_STR]; /* text, parsed into segments */
    int nseg;
    scene_segment seg[SCENE_MAX_SEGMENTS];

    /* [material] */
    scene_material grain, plate, wall;

    /* [numerics] */
    double rest_speed; /* rest rule threshold on the plate (sqrt(g sigma)) */
    int rider_friction; /* 1: plate riders feel Coulomb friction (col_ride_friction); 2: stacked ones too */
    int rest_stack;      /* rest rule also for grains landing slowly on riders */
    double tc;           /* TC model time (sqrt(sigma/g)); 0 = off */
    double root_tol;     /* gap accepted as contact by the root search (sigma) */
    int64_t check_every; /* run the invariant checker every so many events; 0 = never */

    /* [run] */
    double cycles;        /* drive cycles to run after settling */
    double settle_cycles; /* cycles on a still plate before driving */
    int common_bed;       /* bed independent of the drive (sim.c kink_drive, grid); 2: all state */

    /* [output] */
    char file[SCENE_STR];
    double frames_per_cycle;
    double phase;           /* plate phase (fraction of a cycle) of the frames */
    int store;              /* SCENE_STORE_* bits */
    int views;              /* FIELDS_VIEW_* bits (fields.h: the views' table) */
    int compress;           /* deflate level, 0 = none */
    int field_digits;       /* decimal digits kept in stored fields (scale-offset), -1 = all */
    double field_cell;      /* bin size of stored fields (sigma) */
    double slab_y;          /* side view: centre of the slab in y */
    double slab_width;      /* side view: slab thickness in y */
    double spacetime_y;     /* spacetime view: centre in y of the strip averaged */
    double spacetime_width; /* spacetime view: its width in y */
    char text[65536];       /* the scene file's text, stored in /parameters */
    unsigned char given[SCENE_MAX_KEYS]; /* 1: key i was set by the file or --set */
} scene;

/* Derived drive quantities (DESIGN.md s.2). */
double scene_frequency(const scene *s); /* f = f* / sqrt(N)  (g = sigma = 1) */
double scene_period(const scene *s);    /* T = 1/f */
/* The y range the layer spans: [0, ly] periodic, [-D/2, D/2] cylinder. */
void scene_y_range(const scene *s, double *lo, double *hi);
/* Number of particles the scene will create. */
int64_t scene_particle_count(const scene *s);

/* Fill every key with its default. */
void scene_defaults(scene *s);

/* Read `path` over the defaults, then apply `nset` overrides "section.key=value".
 * Returns 0, or 2 with a one-line message in err. */
int scene_load(scene *s, const char *path, const char *const *sets, int nset, char *err,
               size_t errlen);

/* The scene a run stored (/parameters scene): its text read as a scene
 * file named `name`, and the last `nsets` lines, "; --set S.K=V" lines
 * that scene_load appended, applied as overrides, so the scene and its text
 * come back as they were (-1 or more than there are: all the trailing
 * "; --set" lines; fewer when the file itself ended in such comments). 0,
 * or 2 with a one-line message in err. */
int scene_load_stored(scene *s, const char *name, const char *text, int nsets, char *err,
                      size_t errlen);
/* How many lines at the end of a stored text read "; --set ...". */
int scene_stored_sets(const char *text);

/* Set one key from text, validated. `where` prefixes the message. */
int scene_set(scene *s, const char *section, const char *key, const char *value, const char *where,
              char *err, size_t errlen);

/* Cross-key checks (geometry, protocol), run after all keys are set. */
int scene_validate(scene *s, const char *where, char *err, size_t errlen);

/* Gamma during drive cycle k (k counted from the end of settling). */
double scene_gamma_at_cycle(const scene *s, double k);
/* Largest Gamma the protocol ever reaches. */
double scene_gamma_max(const scene *s);

/* The key table, for --help, the README and /parameters. */
typedef struct scene_key {
    const char *section, *key, *type, *def, *help;
} scene_key;
int scene_key_count(void);

/* Is v allowed for the numeric key [section] key, by the key table's range
 * (and whole for integer keys)? 0, or 2 with "[section] key = v: must be ...". */
int scene_check_number(const char *section, const char *key, double v, char *err, size_t errlen);
/* The view-field grid of a box lx x ly (ly ignored for dimension 2) with
 * cells of `cell`: 0, or 2 with a message when it exceeds
 * SCENE_MAX_FIELD_CELLS. */
int scene_check_field_grid(int dimension, double lx, double ly, double cell, char *err,
                           size_t errlen);
void scene_key_get(int i, scene_key *out);
/* What a key's text stands for, so that /parameters stores it as a number
 * of the right type or as a string. */
typedef enum scene_value_kind {
    SCENE_VALUE_UNKNOWN = -1, /* no such key */
    SCENE_VALUE_REAL = 0,
    SCENE_VALUE_INTEGER = 1,
    SCENE_VALUE_TEXT = 2 /* strings, choices and flag lists */
} scene_value_kind;
/* Current value of a key as text (for /parameters), and its kind. */
scene_value_kind scene_get_text(const scene *s, const char *section, const char *key, char *out,
                                size_t outlen);

#endif
