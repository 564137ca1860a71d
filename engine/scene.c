/* scene: table-driven INI scene files, read with inih.
 *
 * One table row per key: where it lives in struct scene, its type, range,
 * default and help. scene_set() is the only place a key gets a value, so the
 * file, --set overrides and the defaults are validated by the same code. */
#include "scene.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <ini.h>

#include "fields.h"
#include "geom.h"
#include "grid.h"

enum kind { K_REAL, K_INT, K_I64, K_U64, K_CHOICE, K_STR, K_FLAGS };

typedef struct keydef {
    const char *section, *key;
    enum kind kind;
    size_t off;
    double lo, hi;       /* range for numbers */
    int lo_open;         /* 1: value must be > lo (not >=) */
    const char *def;     /* default, as text */
    const char *choices; /* K_CHOICE / K_FLAGS: "a|b|c" */
    const char *help;
} keydef;

#define OFF(f) offsetof(scene, f)
#define INF    HUGE_VAL

static const keydef KEYS[] = {
    {"layer", "dimension", K_INT, OFF(dimension), 2, 3, 0, "3", NULL,
     "2: centres in the x-z plane (rotation about y only); 3: 3D or quasi-2D"},
    {"layer", "geometry", K_CHOICE, OFF(geometry), 0, 0, 0, "periodic",
     "periodic|cylinder|hardsphere",
     "periodic: box periodic in x (and y); cylinder: side wall of diameter `diameter`; "
     "hardsphere: periodic cube, g = 0, no plate, elastic smooth spheres (e0 = 1, mu = 0, tc = 0 "
     "unless the scene sets them)"},
    {"layer", "lx", K_REAL, OFF(lx), 0, 1e6, 1, "40", NULL, "box length in x (sigma); periodic"},
    {"layer", "ly", K_REAL, OFF(ly), 0, 1e6, 1, "10", NULL,
     "box length in y (sigma); periodic; <= 10 is quasi-2D; ignored in 2D"},
    {"layer", "diameter", K_REAL, OFF(diameter), 0, 1e6, 0, "0", NULL,
     "cylinder diameter (sigma); required for geometry = cylinder"},
    {"layer", "depth", K_REAL, OFF(depth), 0, 1000, 1, "6", NULL,
     "N = H/sigma, layer depth in grain diameters; grains = N lx ly (N lx in 2D)"},
    {"layer", "seed", K_U64, OFF(seed), 0, 0, 0, "1", NULL,
     "random seed of placement and velocities"},
    {"layer", "packing", K_REAL, OFF(packing), 0, 0.545, 1, "0.3", NULL,
     "hardsphere: volume fraction (fcc start, up to 0.545)"},
    {"layer", "particles", K_I64, OFF(particles), 0, 1e8, 0, "4000", NULL,
     "hardsphere: number of grains"},
    {"layer", "temperature", K_REAL, OFF(temperature), 0, 1e6, 0, "1", NULL,
     "initial speed scale: hardsphere <v^2>/3; layer: velocities uniform in +-temperature/2"},

    {"drive", "gamma", K_REAL, OFF(gamma), 0, 100, 0, "7.2", NULL,
     "Gamma = A omega^2/g, peak plate acceleration over g"},
    {"drive", "fstar", K_REAL, OFF(fstar), 0, 100, 1, "0.9", NULL, "f* = f sqrt(H/g)"},
    {"drive", "protocol", K_STR, OFF(protocol), 0, 0, 0, "", NULL,
     "Gamma(t) in drive cycles, e.g. \"2.0 until 50, then 7.8\" or "
     "\"ramp 2 to 8 until 100, then 8\"; changes act at the plate's upward zero crossing; "
     "empty: constant gamma"},

    {"material", "e0", K_REAL, OFF(grain.e0), 0, 1, 0, "0.7", NULL, "restitution above vc"},
    {"material", "vc", K_REAL, OFF(grain.vc), 0, 1e3, 1, "1", NULL,
     "crossover speed (sqrt(g sigma)): e(u) = 1 - B u^(3/4) below it"},
    {"material", "mu", K_REAL, OFF(grain.mu), 0, 10, 0, "0.5", NULL, "sliding friction"},
    {"material", "beta0", K_REAL, OFF(grain.beta0), -1, 1, 0, "0.35", NULL,
     "tangential restitution of rolling contacts"},
    {"material", "plate_e0", K_REAL, OFF(plate.e0), 0, 1, 0, "grain", NULL,
     "plate e0 (default: e0)"},
    {"material", "plate_vc", K_REAL, OFF(plate.vc), 0, 1e3, 1, "grain", NULL,
     "plate vc (default: vc)"},
    {"material", "plate_mu", K_REAL, OFF(plate.mu), 0, 10, 0, "grain", NULL,
     "plate mu (default: mu)"},
    {"material", "plate_beta0", K_REAL, OFF(plate.beta0), -1, 1, 0, "grain", NULL,
     "plate beta0 (default: beta0)"},
    {"material", "wall_e0", K_REAL, OFF(wall.e0), 0, 1, 0, "grain", NULL,
     "side wall e0 (default: e0)"},
    {"material", "wall_vc", K_REAL, OFF(wall.vc), 0, 1e3, 1, "grain", NULL,
     "side wall vc (default: vc)"},
    {"material", "wall_mu", K_REAL, OFF(wall.mu), 0, 10, 0, "grain", NULL,
     "side wall mu (default: mu)"},
    {"material", "wall_beta0", K_REAL, OFF(wall.beta0), -1, 1, 0, "grain", NULL,
     "side wall beta0 (default: beta0)"},

    {"numerics", "rest_speed", K_REAL, OFF(rest_speed), 0, 1, 0, "0.05", NULL,
     "rest rule: a grain hitting the plate slower than this rides it until the plate's "
     "acceleration falls below -g; 0 = off"},
    {"numerics", "rest_stack", K_INT, OFF(rest_stack), 0, 1, 0, "1", NULL,
     "1: the rest rule also holds a grain that lands slower than rest_speed on a riding grain "
     "from above its centre: the compacted layer rides the plate until take-off"},
    {"numerics", "rider_friction", K_INT, OFF(rider_friction), 0, 2, 0, "0", NULL,
     "1: a grain riding the plate feels the plate's Coulomb friction (mu of the plate, normal "
     "force m (g + a_p)) as the chatter it replaces would: it rolls unless the ride is too short; "
     "2: so does a grain the rest rule holds on another rider (rest_stack), through the grains "
     "below it; 0: riders slide without friction and keep their spin"},
    {"numerics", "tc", K_REAL, OFF(tc), 0, 1, 0, "0.0001", NULL,
     "TC model: a collision is elastic when a partner collided less than tc ago; 0 = off"},
    {"numerics", "root_tol", K_REAL, OFF(root_tol), 0, 1e-3, 1, "1e-10", NULL,
     "gap (sigma) at which the guaranteed first-root search accepts a contact"},
    {"numerics", "check_every", K_I64, OFF(check_every), 0, 1e15, 0, "0", NULL,
     "run the invariant checker every so many events; 0 = never"},

    {"run", "cycles", K_REAL, OFF(cycles), 0, 1e9, 1, "20", NULL,
     "drive cycles to simulate after settling (hardsphere: time units)"},
    {"run", "settle_cycles", K_REAL, OFF(settle_cycles), 0, 1e6, 0, "1", NULL,
     "cycles on a still plate before driving starts (not stored)"},
    {"run", "common_bed", K_INT, OFF(common_bed), 0, 2, 0, "0", NULL,
     "1: the bed settled on the still plate is the same whatever drive follows (a Gamma scan "
     "starts every Gamma from one bed; docs/FIDELITY.md); 2: and so is the engine's whole state "
     "when the drive starts (every next event predicted then): a bed saved by gransim --save-bed "
     "starts any drive bit for bit as its own settling would (docs/SWEEP.md); 0: the settling "
     "sees the coming stroke through its cell grid and search bounds, as earlier runs"},

    {"output", "file", K_STR, OFF(file), 0, 0, 0, "sim.h5", NULL,
     "output file (gransim -o overrides)"},
    {"output", "frames_per_cycle", K_REAL, OFF(frames_per_cycle), 0, 1e4, 1, "4", NULL,
     "frames stored per drive cycle (0.5: one every other cycle)"},
    {"output", "phase", K_REAL, OFF(phase), 0, 1, 0, "0", NULL,
     "plate phase (fraction of a cycle) of the first frame of each cycle"},
    {"output", "store", K_FLAGS, OFF(store), 0, 0, 0, "positions,velocities,angular_velocities",
     "positions|velocities|angular_velocities|none", "particle data stored at every frame"},
    {"output", "views", K_FLAGS, OFF(views), 0, 0, 0, "none", FIELDS_VIEW_NAMES "|none",
     "views the run serves: their fields are stored (docs/FORMAT.md)"},
    {"output", "compress", K_INT, OFF(compress), 0, 9, 0, "0", NULL,
     "deflate level of datasets, 0 = none"},
    {"output", "field_digits", K_INT, OFF(field_digits), -1, 6, 0, "2", NULL,
     "decimal digits kept in stored fields and slab (HDF5 scale-offset filter: 2 = to 0.005 "
     "sigma); -1 = full float32"},
    {"output", "field_cell", K_REAL, OFF(field_cell), 0, 1e3, 1, "1", NULL,
     "bin size of stored fields (sigma)"},
    {"output", "slab_y", K_REAL, OFF(slab_y), -1e6, 1e6, 0, "0", NULL,
     "side view: slab centre in y"},
    {"output", "slab_width", K_REAL, OFF(slab_width), 0, 1e10, 1, "1e9", NULL,
     "side view: slab thickness in y (default: the whole layer)"},
    {"output", "spacetime_y", K_REAL, OFF(spacetime_y), -1e6, 1e6, 0, "0", NULL,
     "spacetime view: centre in y of the strip whose <p_x>(x) is stored (a cut through a bubble, "
     "as Fig. 11b)"},
    {"output", "spacetime_width", K_REAL, OFF(spacetime_width), 0, 1e10, 1, "1e9", NULL,
     "spacetime view: width in y of that strip (default: the whole layer)"},
};

#define NKEYS (sizeof KEYS / sizeof KEYS[0])
_Static_assert(NKEYS <= SCENE_MAX_KEYS, "scene.given holds a flag per key");

int scene_key_count(void) { return (int)NKEYS; }

void scene_key_get(int i, scene_key *out)
{
    static const char *const types[] = {"real",   "integer", "integer", "integer",
                                        "choice", "text",    "list"};
    const keydef *k = &KEYS[i];
    out->section = k->section;
    out->key = k->key;
    out->type = k->choices ? k->choices : types[k->kind];
    out->def = k->def;
    out->help = k->help;
}

static const keydef *find_key(const char *section, const char *key)
{
    for (size_t i = 0; i < NKEYS; i++)
        if (!strcmp(KEYS[i].section, section) && !strcmp(KEYS[i].key, key))
            return &KEYS[i];
    return NULL;
}

static int section_known(const char *section)
{
    for (size_t i = 0; i < NKEYS; i++)
        if (!strcmp(KEYS[i].section, section))
            return 1;
    return 0;
}

static void fmt_range(const keydef *k, char *out, size_t n)
{
    if (k->hi >= 1e5 || (k->kind == K_REAL && k->hi >= 1e3 && k->lo <= 0))
        snprintf(out, n, "must be %s %g", k->lo_open ? ">" : ">=", k->lo);
    else
        snprintf(out, n, "must be %s %g and <= %g", k->lo_open ? ">" : ">=", k->lo, k->hi);
}

static int choice_index(const char *choices, const char *v)
{
    int idx = 0;
    const char *p = choices;
    size_t lv = strlen(v);
    while (*p) {
        const char *e = strchr(p, '|');
        size_t l = e ? (size_t)(e - p) : strlen(p);
        if (l == lv && !strncasecmp(p, v, l))
            return idx;
        idx++;
        if (!e)
            break;
        p = e + 1;
    }
    return -1;
}

static void trim(char *s)
{
    size_t n = strlen(s);
    while (n && isspace((unsigned char)s[n - 1]))
        s[--n] = '\0';
    size_t i = 0;
    while (s[i] && isspace((unsigned char)s[i]))
        i++;
    memmove(s, s + i, n - i + 1);
}

static int parse_flags(const keydef *k, const char *v, int *out)
{
    char buf[SCENE_STR];
    snprintf(buf, sizeof buf, "%s", v);
    int flags = 0;
    for (char *tok = strtok(buf, ", "); tok; tok = strtok(NULL, ", ")) {
        int i = choice_index(k->choices, tok);
        if (i < 0)
            return -1;
        if (strcmp(tok, "none"))
            flags |= 1 << i;
    }
    *out = flags;
    return 0;
}

static int set_value(scene *s, const keydef *k, const char *section, const char *key,
                     const char *value, const char *where, char *err, size_t errlen);

int scene_set(scene *s, const char *section, const char *key, const char *value, const char *where,
              char *err, size_t errlen)
{
    if (!section_known(section)) {
        snprintf(err, errlen,
                 "%s: unknown section [%s]: allowed are [layer] [drive] [material] "
                 "[numerics] [run] [output]",
                 where, section);
        return 2;
    }
    const keydef *k = find_key(section, key);
    if (!k) {
        snprintf(err, errlen, "%s: [%s] %s: unknown key (gransim --keys lists the keys)", where,
                 section, key);
        return 2;
    }
    int rc = set_value(s, k, section, key, value, where, err, errlen);
    if (!rc)
        s->given[k - KEYS] = 1;
    return rc;
}

static int set_value(scene *s, const keydef *k, const char *section, const char *key,
                     const char *value, const char *where, char *err, size_t errlen)
{
    char v[SCENE_STR];
    if (strlen(value) >= sizeof v) {
        snprintf(err, errlen, "%s: [%s] %s: value longer than %d characters", where, section, key,
                 SCENE_STR - 1);
        return 2;
    }
    snprintf(v, sizeof v, "%s", value);
    trim(v);
    /* Quotes are allowed around text values. */
    size_t lv = strlen(v);
    if (lv >= 2 && v[0] == '"' && v[lv - 1] == '"') {
        memmove(v, v + 1, lv - 2);
        v[lv - 2] = '\0';
    }
    char *base = (char *)s;
    char *end = NULL;
    char range[96];
    switch (k->kind) {
    case K_REAL: {
        if (!strcmp(k->def, "grain") && !strcasecmp(v, "grain")) {
            *(double *)(base + k->off) = NAN;
            return 0;
        }
        errno = 0;
        double d = strtod(v, &end);
        if (end == v || *end || errno == ERANGE || !isfinite(d)) {
            snprintf(err, errlen, "%s: [%s] %s = %s: not a number", where, section, key, v);
            return 2;
        }
        if (d < k->lo || d > k->hi || (k->lo_open && d <= k->lo)) {
            fmt_range(k, range, sizeof range);
            snprintf(err, errlen, "%s: [%s] %s = %s: %s", where, section, key, v, range);
            return 2;
        }
        *(double *)(base + k->off) = d;
        return 0;
    }
    case K_INT:
    case K_I64:
    case K_U64: {
        errno = 0;
        long long d = strtoll(v, &end, 10);
        if (end == v || *end || errno == ERANGE || (k->kind == K_U64 && d < 0)) {
            snprintf(err, errlen, "%s: [%s] %s = %s: not a%s whole number", where, section, key, v,
                     k->kind == K_U64 ? " non-negative" : "");
            return 2;
        }
        if (k->kind != K_U64 && (d < k->lo || d > k->hi)) {
            fmt_range(k, range, sizeof range);
            snprintf(err, errlen, "%s: [%s] %s = %s: %s", where, section, key, v, range);
            return 2;
        }
        if (k->kind == K_INT)
            *(int *)(base + k->off) = (int)d;
        else if (k->kind == K_I64)
            *(int64_t *)(base + k->off) = d;
        else
            *(uint64_t *)(base + k->off) = (uint64_t)d;
        return 0;
    }
    case K_CHOICE: {
        int i = choice_index(k->choices, v);
        if (i < 0) {
            snprintf(err, errlen, "%s: [%s] %s = %s: must be one of %s", where, section, key, v,
                     k->choices);
            return 2;
        }
        *(int *)(base + k->off) = i;
        return 0;
    }
    case K_STR: snprintf(base + k->off, SCENE_STR, "%s", v); return 0;
    case K_FLAGS:
        if (parse_flags(k, v, (int *)(base + k->off))) {
            snprintf(err, errlen, "%s: [%s] %s = %s: must be a comma list of %s", where, section,
                     key, v, k->choices);
            return 2;
        }
        return 0;
    }
    return 2;
}

int scene_check_number(const char *section, const char *key, double v, char *err, size_t errlen)
{
    const keydef *k = find_key(section, key);
    if (!k || (k->kind != K_REAL && k->kind != K_INT && k->kind != K_I64 && k->kind != K_U64)) {
        snprintf(err, errlen, "[%s] %s: not a numeric key", section, key);
        return 2;
    }
    if (!isfinite(v)) {
        snprintf(err, errlen, "[%s] %s = %g: not a number", section, key, v);
        return 2;
    }
    if (k->kind != K_REAL && (v != floor(v) || fabs(v) > 9e15)) {
        snprintf(err, errlen, "[%s] %s = %g: not a whole number", section, key, v);
        return 2;
    }
    int bounded = k->kind != K_U64; /* U64 (the seed) has no range */
    if (k->kind == K_U64 && v < 0) {
        snprintf(err, errlen, "[%s] %s = %g: not a non-negative whole number", section, key, v);
        return 2;
    }
    if (bounded && (v < k->lo || v > k->hi || (k->lo_open && v <= k->lo))) {
        char range[96];
        fmt_range(k, range, sizeof range);
        snprintf(err, errlen, "[%s] %s = %g: %s", section, key, v, range);
        return 2;
    }
    return 0;
}

int scene_check_field_grid(int dimension, double lx, double ly, double cell, char *err,
                           size_t errlen)
{
    double nx = round(lx / cell), ny = dimension == 2 ? 1.0 : round(ly / cell);
    if (nx * ny <= (double)SCENE_MAX_FIELD_CELLS)
        return 0;
    snprintf(err, errlen,
             "[output] field_cell = %g: a grid of %.3g x %.3g cells over the %g x %g "
             "box; at most %d cells (a larger field_cell)",
             cell, nx, ny, lx, dimension == 2 ? cell : ly, SCENE_MAX_FIELD_CELLS);
    return 2;
}

void scene_defaults(scene *s)
{
    memset(s, 0, sizeof *s);
    char err[256];
    for (size_t i = 0; i < NKEYS; i++)
        if (scene_set(s, KEYS[i].section, KEYS[i].key, KEYS[i].def, "default", err, sizeof err)) {
            fprintf(stderr, "internal error: %s\n", err); /* a default outside its own range */
            abort();
        }
    memset(s->given, 0, sizeof s->given); /* defaults are not given */
}

/* ---- protocol: "2.0 until 50, then 7.8", "ramp 2 to 8 until 100, 8" ---- */

static int parse_protocol(scene *s, const char *where, char *err, size_t errlen)
{
    s->nseg = 0;
    char buf[SCENE_STR];
    snprintf(buf, sizeof buf, "%s", s->protocol);
    trim(buf);
    if (!buf[0]) {
        s->seg[0] = (scene_segment){0, s->gamma, s->gamma, INF};
        s->nseg = 1;
        return 0;
    }
    double prev_until = 0.0;
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        trim(tok);
        if (!strncasecmp(tok, "then ", 5))
            memmove(tok, tok + 5, strlen(tok + 5) + 1);
        trim(tok);
        if (s->nseg == SCENE_MAX_SEGMENTS) {
            snprintf(err, errlen, "%s: [drive] protocol: more than %d segments", where,
                     SCENE_MAX_SEGMENTS);
            return 2;
        }
        scene_segment g = {0, 0, 0, INF};
        char until_txt[64] = "";
        int n = -1; /* set by %n only when the whole pattern matched: then tok[n] must end it */
        if (!strncasecmp(tok, "ramp", 4)) {
            g.ramp = 1;
            if (sscanf(tok, "ramp %lf to %lf until %63s %n", &g.gamma0, &g.gamma1, until_txt, &n) <
                    3 ||
                n < 0 || tok[n]) {
                snprintf(err, errlen,
                         "%s: [drive] protocol segment \"%s\": a ramp is "
                         "\"ramp G0 to G1 until CYCLE\"",
                         where, tok);
                return 2;
            }
        } else {
            int got = sscanf(tok, "%lf until %63s %n", &g.gamma0, until_txt, &n);
            if (got != 2 || n < 0 || tok[n]) {
                until_txt[0] = '\0';
                n = -1;
                got = sscanf(tok, "%lf %n", &g.gamma0, &n) == 1 && n >= 0 && !tok[n];
            }
            if (!got) {
                snprintf(err, errlen,
                         "%s: [drive] protocol segment \"%s\": expected \"GAMMA\", "
                         "\"GAMMA until CYCLE\" or \"ramp G0 to G1 until CYCLE\"",
                         where, tok);
                return 2;
            }
            g.gamma1 = g.gamma0;
        }
        if (until_txt[0]) {
            char *e;
            g.until = strtod(until_txt, &e);
            if (*e || !isfinite(g.until)) {
                snprintf(err, errlen,
                         "%s: [drive] protocol segment \"%s\": until takes a cycle number", where,
                         tok);
                return 2;
            }
            if (g.until <= prev_until) {
                snprintf(err, errlen,
                         "%s: [drive] protocol segment \"%s\": cycle %g must be after %g", where,
                         tok, g.until, prev_until);
                return 2;
            }
            prev_until = g.until;
        } else if (g.ramp) {
            snprintf(err, errlen,
                     "%s: [drive] protocol segment \"%s\": a ramp needs \"until CYCLE\"", where,
                     tok);
            return 2;
        }
        if (!(g.gamma0 >= 0 && g.gamma0 <= 100 && g.gamma1 >= 0 && g.gamma1 <= 100)) {
            snprintf(err, errlen,
                     "%s: [drive] protocol segment \"%s\": Gamma must be >= 0 and <= 100", where,
                     tok);
            return 2;
        }
        if (s->nseg && isinf(s->seg[s->nseg - 1].until)) {
            snprintf(err, errlen,
                     "%s: [drive] protocol: segment \"%s\" follows one without \"until\"", where,
                     tok);
            return 2;
        }
        s->seg[s->nseg++] = g;
    }
    /* Hold the last value after the last "until". */
    if (!isinf(s->seg[s->nseg - 1].until)) {
        if (s->nseg == SCENE_MAX_SEGMENTS) {
            snprintf(err, errlen, "%s: [drive] protocol: more than %d segments", where,
                     SCENE_MAX_SEGMENTS);
            return 2;
        }
        double last = s->seg[s->nseg - 1].gamma1;
        s->seg[s->nseg++] = (scene_segment){0, last, last, INF};
    }
    return 0;
}

double scene_gamma_at_cycle(const scene *s, double k)
{
    double start = 0.0;
    for (int i = 0; i < s->nseg; i++) {
        const scene_segment *g = &s->seg[i];
        if (k < g->until || i == s->nseg - 1) {
            if (!g->ramp)
                return g->gamma0;
            double u = (k - start) / (g->until - start);
            if (u < 0)
                u = 0;
            if (u > 1)
                u = 1;
            return g->gamma0 + u * (g->gamma1 - g->gamma0);
        }
        start = g->until;
    }
    return s->gamma;
}

double scene_gamma_max(const scene *s)
{
    double m = 0.0;
    for (int i = 0; i < s->nseg; i++)
        m = fmax(m, fmax(s->seg[i].gamma0, s->seg[i].gamma1));
    return m;
}

double scene_frequency(const scene *s) { return s->fstar / sqrt(s->depth); }
double scene_period(const scene *s) { return 1.0 / scene_frequency(s); }

int64_t scene_particle_count(const scene *s)
{
    if (s->geometry == SCENE_HARDSPHERE)
        return s->particles;
    if (s->dimension == 2)
        return (int64_t)llround(s->depth * s->lx);
    if (s->geometry == SCENE_CYLINDER)
        return (int64_t)llround(s->depth * M_PI * 0.25 * s->diameter * s->diameter);
    return (int64_t)llround(s->depth * s->lx * s->ly);
}

static void inherit(scene_material *m, const scene_material *g)
{
    if (isnan(m->e0))
        m->e0 = g->e0;
    if (isnan(m->vc))
        m->vc = g->vc;
    if (isnan(m->mu))
        m->mu = g->mu;
    if (isnan(m->beta0))
        m->beta0 = g->beta0;
}

void scene_y_range(const scene *s, double *lo, double *hi)
{
    int cyl = s->geometry == SCENE_CYLINDER;
    *lo = cyl ? -0.5 * s->diameter : 0.0;
    *hi = *lo + (cyl ? s->diameter : s->ly);
}

/* A side-view slab or space-time strip [c - w/2, c + w/2] in y that misses
 * the layer would give an empty picture, not an error: refuse it. */
static int check_cut(const scene *s, const char *where, const char *kc, double c, const char *kw,
                     double w, char *err, size_t errlen)
{
    if (s->dimension == 2 || s->geometry == SCENE_HARDSPHERE)
        return 0;
    double lo, hi;
    scene_y_range(s, &lo, &hi);
    if (c + 0.5 * w > lo && c - 0.5 * w < hi)
        return 0;
    snprintf(err, errlen,
             "%s: [output] %s = %g, %s = %g: the cut misses the layer, which spans "
             "y = %g to %g (sigma)",
             where, kc, c, kw, w, lo, hi);
    return 2;
}

/* Key i of the table by name (for scene.given). */
static int given(const scene *s, const char *section, const char *key)
{
    const keydef *k = find_key(section, key);
    return k && s->given[k - KEYS];
}

int scene_validate(scene *s, const char *where, char *err, size_t errlen)
{
    /* hard spheres are elastic and smooth, with no TC model, unless the
     * scene says otherwise */
    if (s->geometry == SCENE_HARDSPHERE) {
        if (!given(s, "material", "e0"))
            s->grain.e0 = 1.0;
        if (!given(s, "material", "mu"))
            s->grain.mu = 0.0;
        if (!given(s, "numerics", "tc"))
            s->tc = 0.0;
    }
    inherit(&s->plate, &s->grain);
    inherit(&s->wall, &s->grain);
    if (parse_protocol(s, where, err, errlen))
        return 2;
    if (s->geometry == SCENE_CYLINDER) {
        if (s->dimension == 2) {
            snprintf(err, errlen, "%s: [layer] geometry = cylinder needs dimension = 3", where);
            return 2;
        }
        if (s->diameter < 3.0) {
            snprintf(err, errlen,
                     "%s: [layer] diameter = %g: geometry = cylinder needs a diameter "
                     ">= 3 (sigma)",
                     where, s->diameter);
            return 2;
        }
    } else if (s->geometry == SCENE_PERIODIC) {
        /* The collision grid needs 3 cells across each periodic edge: the
         * engine's bound (grid.h), enforced here with the key's name. */
        /* (rounded up to a millionth, a bound that reads as it is applied) */
        double cell = s->common_bed ? GRID_CELL_EXACT : GRID_CELL_MIN; /* sim.c grid_create */
        double emin = ceil(grid_min_periodic_edge(cell) * 1e6) / 1e6;
        if (s->lx < emin) {
            snprintf(err, errlen,
                     "%s: [layer] lx = %g: a periodic box needs lx >= %.7g (sigma): "
                     "3 cells of the collision grid",
                     where, s->lx, emin);
            return 2;
        }
        if (s->dimension == 3 && s->ly < emin) {
            snprintf(err, errlen,
                     "%s: [layer] ly = %g: a periodic 3D box needs ly >= %.7g "
                     "(sigma); use dimension = 2 for a vertical plane",
                     where, s->ly, emin);
            return 2;
        }
    } else {
        if (s->dimension == 2) {
            snprintf(err, errlen, "%s: [layer] geometry = hardsphere needs dimension = 3", where);
            return 2;
        }
        if (s->particles < 4) {
            snprintf(err, errlen,
                     "%s: [layer] particles = %lld: hardsphere needs at least 4 grains", where,
                     (long long)s->particles);
            return 2;
        }
        /* the periodic cube the engine makes */
        double L = geom_hardsphere_edge((double)s->particles, s->packing);
        double cell = s->common_bed ? GRID_CELL_EXACT : GRID_CELL_MIN; /* sim.c grid_create */
        double emin = ceil(grid_min_periodic_edge(cell) * 1e6) / 1e6;
        if (L < emin) {
            snprintf(err, errlen,
                     "%s: [layer] particles = %lld, packing = %g: a cube of edge %g; "
                     "the collision grid needs >= %.7g (more particles or a lower packing)",
                     where, (long long)s->particles, s->packing, L, emin);
            return 2;
        }
    }
    /* the first frame is at cycle `phase`: it must fall within the run */
    if (s->phase > s->cycles) {
        snprintf(err, errlen,
                 "%s: [output] phase = %g: the first frame (cycle %g) comes after the "
                 "end of the run ([run] cycles = %g)",
                 where, s->phase, s->phase, s->cycles);
        return 2;
    }
    int64_t n = scene_particle_count(s);
    if (n < 1) {
        snprintf(err, errlen, "%s: [layer] depth = %g: the layer holds no grain (depth * area < 1)",
                 where, s->depth);
        return 2;
    }
    if (n > SCENE_MAX_GRAINS) {
        snprintf(err, errlen, "%s: [layer] %lld grains: more than %d are not supported", where,
                 (long long)n, SCENE_MAX_GRAINS);
        return 2;
    }
    if (s->geometry != SCENE_HARDSPHERE) {
        double gx = s->geometry == SCENE_CYLINDER ? s->diameter : s->lx;
        double gy = s->geometry == SCENE_CYLINDER ? s->diameter : s->ly;
        char e[256];
        if (scene_check_field_grid(s->dimension, gx, gy, s->field_cell, e, sizeof e)) {
            snprintf(err, errlen, "%s: %s", where, e);
            return 2;
        }
    }
    if (check_cut(s, where, "slab_y", s->slab_y, "slab_width", s->slab_width, err, errlen) ||
        check_cut(s, where, "spacetime_y", s->spacetime_y, "spacetime_width", s->spacetime_width,
                  err, errlen))
        return 2;
    if (s->tc > 0 && s->geometry != SCENE_HARDSPHERE && s->tc > 0.1 * scene_period(s)) {
        snprintf(err, errlen,
                 "%s: [numerics] tc = %g: must be below a tenth of the drive period %g", where,
                 s->tc, scene_period(s));
        return 2;
    }
    return 0;
}

/* ---- reading a file ---- */

typedef struct reader {
    FILE *fp;
    int line;
    scene *s;
    const char *path;
    char *err;
    size_t errlen;
    int failed;
    char seen[NKEYS];
    size_t textlen;
} reader;

static char *count_lines(char *str, int num, void *stream)
{
    reader *r = stream;
    if (r->failed)
        return NULL;
    char *got = fgets(str, num, r->fp);
    if (got) {
        r->line++;
        /* inih's buffer holds num - 1 characters: a longer line would be
         * split, its tail read as a line of its own (which could set a key) */
        size_t len = strlen(got);
        if (len == (size_t)num - 1 && got[len - 1] != '\n' && !feof(r->fp)) {
            snprintf(r->err, r->errlen,
                     "%s:%d: line longer than %d characters (the scene "
                     "reader's limit); shorten it or split the comment",
                     r->path, r->line, num - 2);
            r->failed = 1;
            return NULL;
        }
        size_t l = strlen(got);
        if (r->textlen + l + 1 < sizeof r->s->text) {
            memcpy(r->s->text + r->textlen, got, l + 1);
            r->textlen += l;
        }
    }
    return got;
}

static int on_key(void *user, const char *section, const char *name, const char *value)
{
    reader *r = user;
    if (r->failed)
        return 1;
    char where[SCENE_STR + 32];
    snprintf(where, sizeof where, "%s:%d", r->path, r->line);
    if (!section[0]) {
        snprintf(r->err, r->errlen, "%s: %s = %s: key outside any [section]", where, name, value);
        r->failed = 1;
        return 1;
    }
    const keydef *k = find_key(section, name);
    if (k && r->seen[k - KEYS]) {
        snprintf(r->err, r->errlen, "%s: [%s] %s given twice", where, section, name);
        r->failed = 1;
        return 1;
    }
    if (scene_set(r->s, section, name, value, where, r->err, r->errlen)) {
        r->failed = 1;
        return 1;
    }
    r->seen[k - KEYS] = 1;
    return 1;
}

/* Read an INI stream over s (its lines appended to s->text). 0 or 2. */
static int read_stream(scene *s, FILE *fp, const char *path, char *err, size_t errlen)
{
    reader r = {
        .s = s, .path = path, .err = err, .errlen = errlen, .fp = fp, .textlen = strlen(s->text)};
    int rc = ini_parse_stream(count_lines, &r, on_key, &r);
    if (r.failed)
        return 2;
    if (rc > 0) {
        snprintf(err, errlen, "%s:%d: not an INI line (expected [section] or key = value)", path,
                 rc);
        return 2;
    }
    if (rc < 0) {
        snprintf(err, errlen, "%s: cannot read scene file", path);
        return 2;
    }
    return 0;
}

/* Apply "section.key=value" overrides, each recorded in s->text. 0 or 2. */
static int apply_sets(scene *s, const char *const *sets, int nset, char *err, size_t errlen)
{
    for (int i = 0; i < nset; i++) {
        if (strpbrk(sets[i], "\n\r")) { /* it would break the message and the stored text */
            snprintf(err, errlen, "--set %.*s...: a line break in the value (one line per key)",
                     (int)strcspn(sets[i], "\n\r"), sets[i]);
            return 2;
        }
        char buf[SCENE_STR * 2];
        snprintf(buf, sizeof buf, "%s", sets[i]);
        char *dot = strchr(buf, '.');
        char *eq = strchr(buf, '=');
        if (!dot || !eq || dot > eq) {
            snprintf(err, errlen, "--set %s: expected section.key=value", sets[i]);
            return 2;
        }
        *dot = '\0';
        *eq = '\0';
        char w[SCENE_STR * 2 + 8];
        snprintf(w, sizeof w, "--set %s", sets[i]);
        if (scene_set(s, buf, dot + 1, eq + 1, w, err, errlen))
            return 2;
        size_t tl = strlen(s->text);
        snprintf(s->text + tl, sizeof s->text - tl, "; --set %s\n", sets[i]);
    }
    return 0;
}

int scene_load(scene *s, const char *path, const char *const *sets, int nset, char *err,
               size_t errlen)
{
    scene_defaults(s);
    const char *where = "defaults";
    if (path) {
        snprintf(s->path, sizeof s->path, "%s", path);
        where = path;
        FILE *fp = fopen(path, "r");
        if (!fp) {
            snprintf(err, errlen, "%s: cannot open scene file: %s", path, strerror(errno));
            return 2;
        }
        int rc = read_stream(s, fp, path, err, errlen);
        fclose(fp);
        if (rc)
            return rc;
    }
    if (apply_sets(s, sets, nset, err, errlen))
        return 2;
    return scene_validate(s, where, err, errlen);
}

#define STORED_SET      "; --set "
#define STORED_MAX_SETS 128 /* gransim's MAX_SETS */

/* Start of the last `k` lines of text (k <= its lines). */
static const char *last_lines(const char *text, int k)
{
    const char *p = text + strlen(text);
    if (p > text && p[-1] == '\n')
        p--;
    for (; k > 0 && p > text; p--)
        if (p[-1] == '\n' && --k == 0)
            return p;
    return k <= 1 ? text : NULL;
}

int scene_stored_sets(const char *text)
{
    int m = 0;
    for (const char *p;
         (p = last_lines(text, m + 1)) && !strncmp(p, STORED_SET, strlen(STORED_SET));)
        m++;
    return m;
}

int scene_load_stored(scene *s, const char *name, const char *text, int nsets, char *err,
                      size_t errlen)
{
    scene_defaults(s);
    snprintf(s->path, sizeof s->path, "%s", name);
    /* scene_load appends the --set overrides as comment lines at the end */
    int m = scene_stored_sets(text);
    if (nsets < 0 || nsets > m)
        nsets = m;
    size_t body = nsets ? (size_t)(last_lines(text, nsets) - text) : strlen(text);
    FILE *fp = body ? fmemopen((void *)text, body, "r") : NULL;
    if (body && !fp) {
        snprintf(err, errlen, "%s: cannot read the stored scene text", name);
        return 2;
    }
    int rc = fp ? read_stream(s, fp, name, err, errlen) : 0;
    if (fp)
        fclose(fp);
    if (rc)
        return rc;
    char(*lines)[SCENE_STR * 2] = malloc(STORED_MAX_SETS * sizeof *lines);
    const char **sets = malloc(STORED_MAX_SETS * sizeof *sets);
    int nset = 0;
    rc = !lines || !sets;
    if (rc)
        snprintf(err, errlen, "%s: out of memory", name);
    for (const char *p = text + body; !rc && *p;) {
        size_t l = strcspn(p, "\n");
        if (nset == STORED_MAX_SETS || l <= strlen(STORED_SET) ||
            strncmp(p, STORED_SET, strlen(STORED_SET)) ||
            l - strlen(STORED_SET) >= sizeof lines[0]) {
            snprintf(err, errlen,
                     "%s: the stored scene text has a line after its --set lines "
                     "that is not one, or more than %d of them",
                     name, STORED_MAX_SETS);
            rc = 2;
            break;
        }
        snprintf(lines[nset], sizeof lines[0], "%.*s", (int)(l - strlen(STORED_SET)),
                 p + strlen(STORED_SET));
        sets[nset] = lines[nset];
        nset++;
        p += l + (p[l] == '\n');
    }
    if (!rc)
        rc = apply_sets(s, sets, nset, err, errlen);
    free(lines);
    free(sets);
    if (rc)
        return 2;
    return scene_validate(s, name, err, errlen);
}

scene_value_kind scene_get_text(const scene *s, const char *section, const char *key, char *out,
                                size_t outlen)
{
    const keydef *k = find_key(section, key);
    if (!k)
        return SCENE_VALUE_UNKNOWN;
    const char *base = (const char *)s;
    switch (k->kind) {
    case K_REAL: snprintf(out, outlen, "%.17g", *(const double *)(base + k->off)); break;
    case K_INT: snprintf(out, outlen, "%d", *(const int *)(base + k->off)); break;
    case K_I64: snprintf(out, outlen, "%lld", (long long)*(const int64_t *)(base + k->off)); break;
    case K_U64:
        snprintf(out, outlen, "%llu", (unsigned long long)*(const uint64_t *)(base + k->off));
        break;
    case K_CHOICE: {
        int idx = *(const int *)(base + k->off);
        const char *p = k->choices;
        for (int i = 0; i < idx && p; i++) {
            p = strchr(p, '|');
            if (p)
                p++;
        }
        size_t l = p ? strcspn(p, "|") : 0;
        snprintf(out, outlen, "%.*s", (int)l, p ? p : "");
        break;
    }
    case K_STR: snprintf(out, outlen, "%s", base + k->off); break;
    case K_FLAGS: {
        int f = *(const int *)(base + k->off);
        out[0] = '\0';
        const char *p = k->choices;
        for (int i = 0; p && *p; i++) {
            size_t l = strcspn(p, "|");
            if (f & (1 << i)) {
                size_t ol = strlen(out);
                snprintf(out + ol, outlen - ol, "%s%.*s", ol ? "," : "", (int)l, p);
            }
            p = p[l] ? p + l + 1 : NULL;
        }
        if (!out[0])
            snprintf(out, outlen, "none");
        break;
    }
    }
    if (k->kind == K_REAL)
        return SCENE_VALUE_REAL;
    if (k->kind == K_STR || k->kind == K_CHOICE || k->kind == K_FLAGS)
        return SCENE_VALUE_TEXT;
    return SCENE_VALUE_INTEGER;
}
