/* granstat_args: granstat's command line: the options, their ranges and
 * the usage text (docs/GRANSTAT.md), and the two ways granstat reports.
 *
 *   gsa_opts o;
 *   int rc = gsa_parse(argc, argv, &o);   (exits 0 after --help, --version)
 *
 * Invariants: a parsed gsa_opts has a file and a known command (or --law);
 * every numeric option is in its range; --map with several --map-at cycles
 * holds exactly one %d. Messages are one line on stderr, "granstat: ...".
 */
#ifndef GS_GRANSTAT_ARGS_H
#define GS_GRANSTAT_ARGS_H

#include <stdio.h>

#define ERRLEN   1024
#define MAX_X    16
#define MAX_MAPS 16

typedef struct gsa_opts {
    const char *file, *cmd, *out, *plot;
    double at_phase; /* NaN: all frames (psd) or automatic (phase, bubbles) */
    double cell;     /* bin size (sigma); 0: default */
    double from;     /* first drive cycle analysed */
    double to;       /* psd, wavelength, com: frames before this cycle (INFINITY: all) */
    double every;    /* wavelength: window length in cycles for lambda(t); 0: one spectrum */
    double xs[MAX_X];
    int nx_list;
    double width;       /* com: window width */
    double smooth;      /* phase: smoothing window (sigma); NaN: the law's lambda */
    double min_area;    /* bubbles: smallest region (sigma^2); NaN: default */
    double contact;     /* landings: gap (sigma) counted as touching the plate */
    int grid;           /* 0 auto, 1 1D, 2 2D */
    int before_landing; /* psd/wavelength: frames just before the layer lands */
    const char *xcol, *ycols, *title, *xlabel, *ylabel; /* table */
    const char *map;         /* period3: PNG map of the landing classes */
    double map_at[MAX_MAPS]; /* period3: windows (last cycles) of the maps */
    int nmap_at;             /* 0: one map of the last window */
    double law_fstar;        /* --law: print the law's lambda/H at this f* (NaN: not asked) */
    double sigma_m, g_si;    /* export-si: grain diameter (m) and g (m s^-2) */
    int force;               /* export-si: replace an existing -o file */
} gsa_opts;

/* Parse argv into o: 0, or 2 after the message (bad arguments). */
int gsa_parse(int argc, char **argv, gsa_opts *o);

/* "granstat: " and the message on stderr; returns 2 (bad input). */
int gsa_bad(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* "granstat: msg" on stderr; returns 1 (a failure). */
int gsa_failure(const char *msg);

/* The CSV: -o's file (or stdout; *close_it says which), then closed and
 * checked: 0, or 1 after "granstat: PATH: write failed". */
FILE *gsa_open_csv(const gsa_opts *o, int *close_it);
int gsa_finish_csv(FILE *f, int close_it, const char *path);

/* A summary line "# ..." on stdout (before the CSV when that goes there too). */
void gsa_summary(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

#endif
