/* granstat_args: granstat's options and usage (granstat_args.h). */
#include "granstat_args.h"

#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static void usage(FILE *f)
{
    fputs("usage: granstat SIM.h5 COMMAND [options] [-o out.csv] [--plot out.png]\n"
          "Analyses of a gransim run store (docs/FORMAT.md). Commands:\n"
          "  psd         power spectral density of the top and bottom surfaces of a\n"
          "              quasi-2D layer along x (Fig. 8 of Moon et al. 2002), averaged over\n"
          "              frames; dominant wavelength and the small-k undulation peak\n"
          "  wavelength  pattern wavelength: 1D spectrum of the top surface (quasi-2D, 2D)\n"
          "              or radially averaged 2D spectrum of <z>(x,y) (3D); compared with\n"
          "              lambda/H = 1 + 1.1 f*^-1.32\n"
          "  com         centre-of-mass height against time in windows at --x, and the plate\n"
          "              (Fig. 7b)\n"
          "  landings    per drive cycle: plate collisions per grain, grains touching the\n"
          "              plate, lowest gap of the centre of mass; which cycles the plate\n"
          "              pushes the layer and their parity (f/4: every other cycle)\n"
          "  phase       local phase (sign of the 2T-periodic part of the local centre-of-\n"
          "              mass height at a fixed plate phase) and kinks, per cycle\n"
          "  bubbles     phase bubbles tracked over cycles: area, lifetime; census\n"
          "  period3     f/3 flat and f/6 domains (Sec. VI, Figs. 12-13): per 6 cycles, the\n"
          "              share of the layer whose height at a fixed plate phase repeats\n"
          "              every 3 cycles, by landing class (cycle mod 3), and their kinks\n"
          "  table       (input is a CSV with a header line, e.g. from tools/sweep.sh) plot\n"
          "              columns --ycols A,B against --xcol X into --plot FILE\n"
          "  export-si   a copy of the particles in SI-based units into -o OUT.h5 (nm, s,\n"
          "              m s-1: MDAnalysis' H5MD reader opens it with its defaults)\n"
          "Options:\n"
          "  -o FILE            CSV output (default stdout)\n"
          "  --plot FILE        PNG plot\n"
          "  --at-phase P       plate phase in [0,1) of the frames used (psd: default all\n"
          "                     frames; phase/bubbles: default the stored phase with the\n"
          "                     largest 2T-periodic signal; period3: the largest 3T one)\n"
          "  --before-landing   psd, wavelength: use the stored plate phase just before the\n"
          "                     layer lands (Fig. 8: \"just before the layer collided with the\n"
          "                     container\"): the phase before the sharpest rise of the mean\n"
          "                     fraction of grains touching the plate (needs positions)\n"
          "  --from C           ignore frames before drive cycle C (default 0)\n"
          "  --to C             psd, wavelength, com: ignore frames from drive cycle C on\n"
          "  --sigma-m S        export-si: grain diameter in metres (default 165e-6, the\n"
          "                     paper's bronze grains)\n"
          "  --g G              export-si: gravity in m s^-2 (default 9.81)\n"
          "  --force            export-si: replace an existing -o file\n"
          "  --every W          wavelength: lambda(t), one spectrum per window of W cycles\n"
          "                     from --from on (CSV: a row per window; --plot: against the law)\n"
          "  --cell D           bin size in sigma (default 1 along x in 1D; 2 in 2D, or the\n"
          "                     stored field's cell)\n"
          "  --grid 1d|2d       analyse along x only, or on the (x, y) plane (default: 1d\n"
          "                     for dimension 2 or Ly <= 10, else 2d)\n"
          "  --x X1,X2,..       com: window centres (default Lx/4, 3Lx/4)\n"
          "  --width W          com: window width in sigma (default 10)\n"
          "  --smooth W         phase/bubbles/period3: smoothing window in sigma (default the\n"
          "                     pattern wavelength of the law, H (1 + 1.1 f*^-1.32))\n"
          "  --min-area A       bubbles: smallest bubble in sigma^2 (default W^2/2 in 2D,\n"
          "                     W Ly / 2 in 1D)\n"
          "  --contact D        landings: a grain with z - 1/2 - z_p < D touches the plate\n"
          "                     (default 0.1)\n"
          "  --map FILE         period3: PNG map of the landing classes of one window\n"
          "  --map-at C[,C2..]  period3: the last window ending at or before cycle C; with\n"
          "                     several cycles (whole numbers, up to 16) one map each, FILE's\n"
          "                     %d replaced by the cycle (--map m_c%d.png --map-at 24,48)\n"
          "                     (default the last window)\n"
          "  --xcol X --ycols A,B  table: column names; --title, --xlabel, --ylabel text\n"
          "  --law F            print the law's lambda/H = 1 + 1.1 F^-1.32 and exit (no file)\n"
          "  --version          the version\n"
          "  --help             this text\n"
          "Exit status: 0 done, 1 failure, 2 bad arguments or input.\n",
          f);
}

int gsa_bad(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("granstat: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    return 2;
}

int gsa_failure(const char *msg)
{
    fprintf(stderr, "granstat: %s\n", msg);
    return 1;
}

/* The numeric options in one table: the field of o each sets and the range
 * its value d (text v) must lie in, so that all are checked and reported
 * alike. Returns 0, or 2 after the message for a value out of range or an
 * option a that is not one of them. */
static int set_number(gsa_opts *o, const char *a, const char *v, double d)
{
    enum { POSITIVE, NONNEG, PHASE };
    const struct {
        const char *name;
        double *field;
        int range;
    } num[] = {
        {"--at-phase", &o->at_phase, PHASE},  {"--cell", &o->cell, POSITIVE},
        {"--from", &o->from, NONNEG},         {"--width", &o->width, POSITIVE},
        {"--smooth", &o->smooth, NONNEG},     {"--min-area", &o->min_area, NONNEG},
        {"--contact", &o->contact, POSITIVE}, {"--to", &o->to, POSITIVE},
        {"--every", &o->every, POSITIVE},     {"--sigma-m", &o->sigma_m, POSITIVE},
        {"--g", &o->g_si, POSITIVE},
    };
    for (size_t k = 0; k < sizeof num / sizeof num[0]; k++) {
        if (strcmp(a, num[k].name))
            continue;
        if (num[k].range == PHASE && (d < 0 || d >= 1))
            return gsa_bad("%s %s: allowed 0 <= P < 1", a, v);
        if (num[k].range == POSITIVE && !(d > 0))
            return gsa_bad("%s %s: must be > 0", a, v);
        if (num[k].range == NONNEG && d < 0)
            return gsa_bad("%s %s: must be >= 0", a, v);
        *num[k].field = d;
        return 0;
    }
    return gsa_bad("unknown option %s (see --help)", a);
}

/* Up to max numbers separated by commas into out; returns how many, or -1
 * when one is not a number or there are more than max. */
static int parse_list(const char *v, double *out, int max)
{
    char buf[512], *save = NULL;
    snprintf(buf, sizeof buf, "%s", v);
    int n = 0;
    for (char *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save))
        if (n == max || cli_double(t, &out[n++]))
            return -1;
    return n;
}

/* --map-at C or C1,C2,...: the cycles whose windows period3 maps. Several
 * cycles are whole numbers, each written to the --map name with its "%d"
 * replaced by the cycle (checked in check_map_name). */
static int parse_map_at(gsa_opts *o, const char *v)
{
    o->nmap_at = parse_list(v, o->map_at, MAX_MAPS);
    if (o->nmap_at < 0)
        return gsa_bad("--map-at %s: allowed up to %d cycles separated by commas", v, MAX_MAPS);
    if (!o->nmap_at)
        return gsa_bad("--map-at %s: no cycle given", v);
    for (int k = 0; k < o->nmap_at; k++)
        if (o->map_at[k] < 0)
            return gsa_bad("--map-at %s: cycles must be >= 0", v);
    if (o->nmap_at > 1)
        for (int k = 0; k < o->nmap_at; k++)
            if (o->map_at[k] != floor(o->map_at[k]) || o->map_at[k] > INT_MAX)
                return gsa_bad("--map-at %s: with several cycles each must be a whole number "
                               "(at most %d)",
                               v, INT_MAX);
    return 0;
}

/* With several --map-at cycles the --map name must hold exactly one "%d"
 * (and no other '%'), the place of the cycle number in each file's name. */
static int check_map_name(const gsa_opts *o)
{
    if (!o->map) {
        if (o->nmap_at)
            return gsa_bad("--map-at needs --map FILE");
        return 0;
    }
    const char *p = strchr(o->map, '%');
    if (o->nmap_at <= 1) {
        if (p)
            return gsa_bad("--map %s: '%%' is allowed only with several --map-at cycles", o->map);
        return 0;
    }
    if (!p || p[1] != 'd' || strchr(p + 1, '%'))
        return gsa_bad(
            "--map %s: with several --map-at cycles the name needs one %%d for the cycle "
            "(e.g. map_c%%d.png)",
            o->map);
    return 0;
}

/* The options: one row each; the numeric ones (O_NUMBER) are ranged by
 * set_number under their long name. */
enum {
    O_OUT = 'o',
    O_HELP = 'h',
    O_VERSION = 256,
    O_BEFORE,
    O_FORCE,
    O_PLOT,
    O_MAP,
    O_MAP_AT,
    O_GRID,
    O_X,
    O_XCOL,
    O_YCOLS,
    O_TITLE,
    O_XLABEL,
    O_YLABEL,
    O_LAW,
    O_NUMBER
};
static const struct option longopts[] = {
    {"output", required_argument, NULL, O_OUT},
    {"help", no_argument, NULL, O_HELP},
    {"version", no_argument, NULL, O_VERSION},
    {"before-landing", no_argument, NULL, O_BEFORE},
    {"plot", required_argument, NULL, O_PLOT},
    {"map", required_argument, NULL, O_MAP},
    {"map-at", required_argument, NULL, O_MAP_AT},
    {"grid", required_argument, NULL, O_GRID},
    {"x", required_argument, NULL, O_X},
    {"xcol", required_argument, NULL, O_XCOL},
    {"ycols", required_argument, NULL, O_YCOLS},
    {"title", required_argument, NULL, O_TITLE},
    {"xlabel", required_argument, NULL, O_XLABEL},
    {"ylabel", required_argument, NULL, O_YLABEL},
    {"law", required_argument, NULL, O_LAW},
    {"at-phase", required_argument, NULL, O_NUMBER},
    {"cell", required_argument, NULL, O_NUMBER},
    {"from", required_argument, NULL, O_NUMBER},
    {"width", required_argument, NULL, O_NUMBER},
    {"smooth", required_argument, NULL, O_NUMBER},
    {"min-area", required_argument, NULL, O_NUMBER},
    {"contact", required_argument, NULL, O_NUMBER},
    {"to", required_argument, NULL, O_NUMBER},
    {"every", required_argument, NULL, O_NUMBER},
    {"sigma-m", required_argument, NULL, O_NUMBER},
    {"g", required_argument, NULL, O_NUMBER},
    {"force", no_argument, NULL, O_FORCE},
    {NULL, 0, NULL, 0},
};

/* One option c with its value v (name: "--" and its long name); returns 0,
 * 2 after the message, or -1 when the program is done (--help, --version). */
static int take_option(gsa_opts *o, int c, const char *name, const char *v)
{
    switch (c) {
    case O_HELP: usage(stdout); return -1;
    case O_VERSION: printf("granstat %s\n", GS_VERSION); return -1;
    case O_BEFORE: o->before_landing = 1; return 0;
    case O_FORCE: o->force = 1; return 0;
    case O_OUT: o->out = v; return 0;
    case O_PLOT: o->plot = v; return 0;
    case O_MAP: o->map = v; return 0;
    case O_XCOL: o->xcol = v; return 0;
    case O_YCOLS: o->ycols = v; return 0;
    case O_TITLE: o->title = v; return 0;
    case O_XLABEL: o->xlabel = v; return 0;
    case O_YLABEL: o->ylabel = v; return 0;
    case O_MAP_AT: return parse_map_at(o, v);
    case O_GRID:
        if (!strcmp(v, "1d"))
            o->grid = 1;
        else if (!strcmp(v, "2d"))
            o->grid = 2;
        else
            return gsa_bad("--grid %s: allowed 1d or 2d", v);
        return 0;
    case O_X:
        o->nx_list = parse_list(v, o->xs, MAX_X);
        if (o->nx_list < 0)
            return gsa_bad("--x %s: allowed up to %d numbers separated by commas", v, MAX_X);
        if (!o->nx_list)
            return gsa_bad("--x %s: no position given", v);
        return 0;
    case O_LAW:
        if (cli_double(v, &o->law_fstar) || !(o->law_fstar > 0))
            return gsa_bad("--law %s: allowed a number f* > 0", v);
        return 0;
    default: {
        double d;
        if (cli_double(v, &d))
            return gsa_bad("%s %s: not a number", name, v);
        return set_number(o, name, v, d);
    }
    }
}

/* --to and --every: only where they act, and a window that is not empty.
 * Returns 0, or 2 after the message. */
static int check_windows(const gsa_opts *o)
{
    int windowed =
        !strcmp(o->cmd, "psd") || !strcmp(o->cmd, "wavelength") || !strcmp(o->cmd, "com");
    if (isfinite(o->to) && !windowed)
        return gsa_bad("--to: only for psd, wavelength and com, not %s", o->cmd);
    if (o->every > 0 && strcmp(o->cmd, "wavelength"))
        return gsa_bad("--every: only for wavelength, not %s", o->cmd);
    if (!(o->to > o->from))
        return gsa_bad("--to %g: must be above --from %g", o->to, o->from);
    return 0;
}

int gsa_parse(int argc, char **argv, gsa_opts *o)
{
    memset(o, 0, sizeof *o);
    o->at_phase = o->smooth = o->min_area = o->law_fstar = NAN;
    o->to = INFINITY;
    o->sigma_m = 165e-6; /* the paper's bronze grains (Moon et al. 2002, Sec. II.B) */
    o->g_si = 9.81;
    o->width = 10;
    o->contact = 0.1;
    cli_seen seen;
    int c;
    while ((c = cli_getopt(argc, argv, ":ho:", longopts, &seen)) != -1) {
        if (c == '?')
            return gsa_bad("unknown option %s (see --help)", seen.typed);
        if (c == ':')
            return gsa_bad("option %s needs a value", seen.typed);
        int r = take_option(o, c, seen.name, optarg);
        if (r < 0)
            exit(0);
        if (r)
            return r;
    }
    for (int pos = 0; optind < argc; optind++, pos++) {
        if (pos == 0)
            o->file = argv[optind];
        else if (pos == 1)
            o->cmd = argv[optind];
        else
            return gsa_bad("unexpected argument '%s' (see --help)", argv[optind]);
    }
    if (!isnan(o->law_fstar))
        return 0;
    if (!o->file)
        return gsa_bad("no input file (usage: granstat SIM.h5 COMMAND, see --help)");
    if (!o->cmd)
        return gsa_bad("%s: no command (psd, wavelength, com, landings, phase, bubbles, "
                       "period3)",
                       o->file);
    const char *cmds[] = {"psd",     "wavelength", "com",   "landings", "phase",
                          "bubbles", "period3",    "table", "export-si"};
    for (size_t k = 0; k < sizeof cmds / sizeof cmds[0]; k++)
        if (!strcmp(o->cmd, cmds[k]))
            return check_windows(o) ? 2 : check_map_name(o);
    return gsa_bad("unknown command '%s' (psd, wavelength, com, landings, phase, bubbles, period3, "
                   "table, export-si)",
                   o->cmd);
}

FILE *gsa_open_csv(const gsa_opts *o, int *close_it)
{
    *close_it = 0;
    if (!o->out)
        return stdout;
    FILE *f = fopen(o->out, "w");
    if (f)
        *close_it = 1;
    return f;
}

int gsa_finish_csv(FILE *f, int close_it, const char *path)
{
    int bad_write = ferror(f);
    if (close_it && fclose(f))
        bad_write = 1;
    if (bad_write) {
        fprintf(stderr, "granstat: %s: write failed\n", path ? path : "stdout");
        return 1;
    }
    return 0;
}

/* Summary lines go to stdout; when the CSV also goes to stdout they lead it. */
void gsa_summary(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("# ", stdout);
    vfprintf(stdout, fmt, ap);
    fputc('\n', stdout);
    va_end(ap);
}
