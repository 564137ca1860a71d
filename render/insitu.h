/* insitu: a movie drawn from in-memory frames while a run simulates.
 *
 * The same views, layout and encoder as granrender, fed from the frames the
 * engine hands to its callback instead of from sim.h5: no particle store,
 * no file but the movie. The geometry that a file would give in /parameters
 * comes from the caller (a layer_geom, engine/geom.h: geom_from_scene; its
 * gamma_max sets the drive scales below), and each frame is a simfile_frame
 * whose pos / vel point at the engine's arrays (the views bin them with
 * engine/fields.c exactly as the store would).
 *
 * Colour ranges must not change during the movie, and in-situ there is no
 * first pass over a file: with no --range, the first LOOKAHEAD_CYCLES = 2
 * drive cycles of frames are held back (copied; at most 256 MB, 400 frames)
 * and scanned as granrender scans a file (pooled 0.5 % - 99.5 % points);
 * the range they span is widened 1.5 x (but for the top and side views: the
 * layer's motion is still growing in its first cycles) and kept between an eighth of
 * insitu_auto_range()'s drive scale and all of it; then those frames are
 * drawn and the rest as they come.
 *
 *     layer_geom g;  geom_from_scene(sc, &g);
 *     insitu_opts o;  insitu_opts_default(&o);
 *     o.path = "movie.mp4"; o.views[0] = FIELDS_VIEW_TOP; o.nview = 1; o.frames = T;
 *     insitu *m = insitu_create(&g, n, &o, err, sizeof err);   // n grains a frame
 *     for each frame: insitu_frame(m, &fr, err, sizeof err);
 *     insitu_close(m, err, sizeof err);       // trailer; then
 *     insitu_destroy(m);
 */
#ifndef RENDER_INSITU_H
#define RENDER_INSITU_H

#include <stddef.h>

#include "mp4.h"
#include "simfile.h"
#include "view.h"

#define INSITU_MAX_VIEWS 4

typedef struct insitu_opts {
    const char *path;            /* the .mp4 (kept, not copied: valid until insitu_destroy) */
    int views[INSITU_MAX_VIEWS]; /* FIELDS_VIEW_* bits, drawn left to right */
    int nview;
    int w, h; /* frame size, even; 0 = layout_default_size */
    mp4_opts mp4;
    int nrange; /* 0 = automatic, 1 = for all panels, or nview */
    double lo[INSITU_MAX_VIEWS], hi[INSITU_MAX_VIEWS];
    size_t frames; /* frames the movie will hold (spacetime time axis) */
    view_opts vo;  /* lights, elevation, cmap, ... (range fields ignored) */
    int no_axes;   /* 1: no axes or scale bars (--no-axes) */
} insitu_opts;

void insitu_opts_default(insitu_opts *o);

/* The drive's scale of the colour range of `view` (the look-ahead's range is
 * kept between an eighth of it and all of it), from the drive
 * velocity A omega = Gamma_max g / omega (omega = 2 pi / T), the drive
 * amplitude A = Gamma_max g / omega^2 and the depth N, the scales the layer's
 * motion follows (A / N = Gamma / (4 pi^2 f*^2)):
 *   top       reflectance 0 .. 1.3 (a flat lit surface is 1; the scan of a
 *             stored run gives 1.25 x its 99.5% point, about the same)
 *   height    <z> - z_p from 0 to N + 3 A (a layer at rest has its mean near
 *             N / 2 / packing ~ N; its flight lifts it by a few A)
 *   side      |p_x| 0 .. A omega
 *   momentum  <|p_h|> 0 .. A omega, <p_z> -A omega .. A omega
 *   spacetime <p_x> -A omega / 2 .. A omega / 2
 * (measured on assets/scenes/default.ini, Gamma = 7.2, f* = 0.9, N = 6: the
 * scan's 0.5%-99.5% ranges were 1.29, 9.6 (N + 3A = 10.1), |p_x| 3.2
 * (A omega = 3.1), 2.3 / 3.5, 1.45.) */
void insitu_auto_range(const layer_geom *g, int view, double *lo, double *hi);
/* Side view z range: the lowest plate, -A - 1.5, to 3 N + A. */
void insitu_auto_zrange(const layer_geom *g, double *z0, double *z1);

typedef struct insitu insitu;

/* Opens the movie of a run of n grains a frame and builds the views (GL
 * only for the side view). The header line shows the frame's Gamma, g->gamma
 * when the frame has none. Returns NULL with a message naming the file or
 * the view at fault. */
insitu *insitu_create(const layer_geom *g, size_t n, const insitu_opts *o, char *err,
                      size_t errlen);

/* Draw and encode one frame (during the look-ahead: scan and hold it, to be
 * drawn when the ranges are fixed). fr->index is the movie frame number (0..);
 * fr->pos, fr->vel: [fr->n][3]. Returns 0 or -1 with a message. */
int insitu_frame(insitu *m, const simfile_frame *fr, char *err, size_t errlen);

/* Flush the encoder and write the trailer. Returns 0 or -1 with a message. */
int insitu_close(insitu *m, char *err, size_t errlen);
/* Release everything (also without insitu_close: the movie is then cut short). */
void insitu_destroy(insitu *m);

int64_t insitu_frames(const insitu *m);
/* The k-th panel's view (its ranges: view_legend, view_range_note). */
const view *insitu_view(const insitu *m, int k);
void insitu_size(const insitu *m, int *w, int *h);

#endif
