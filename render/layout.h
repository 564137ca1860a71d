/* layout: a frame made of panels side by side, with a header line (time in
 * cycles, Gamma, f*, N, grain count) and under each panel its colour bar(s).
 *
 *   +------------------------------------------------------+
 *   | t = 12.25 cycles   Gamma = 7.2   f* = 0.85   N = 8    |  header
 *   +-----------------+-----------------+------------------+
 *   |  view 1         |  view 2         |  photograph      |  panels
 *   +-----------------+-----------------+------------------+
 *   |  label [bar]    |  label [bar]    |  experiment      |  footer
 *   +-----------------+-----------------+------------------+
 *
 * An experiment photograph (--photo) takes one more panel and is scaled to
 * the first view's pixels per sigma: photo_scale is the photograph's own
 * pixels per sigma, so both show the same physical size.
 */
#ifndef RENDER_LAYOUT_H
#define RENDER_LAYOUT_H

#include <stddef.h>

#include "image.h"
#include "simfile.h"
#include "view.h"

typedef struct layout layout;

/* Frame size w x h (even; the caller picks it, see layout_default_size).
 * views: npanel views drawn left to right (the layout does not own them).
 * photo may be NULL; photo_scale > 0 when given. */
layout *layout_create(int w, int h, view *const *views, int nview, const image *photo,
                      double photo_scale, char *err, size_t errlen);
void layout_destroy(layout *l);

/* A size that fits the views' aspects: panel width 1024 for one panel, 768
 * otherwise, made even. */
void layout_default_size(view *const *views, int nview, int photo, int *w, int *h);

/* Draw movie frame k of frame fr; info gives f*, N and the fallback Gamma. */
int layout_draw(layout *l, const simfile_info *info, const simfile_frame *fr, size_t k,
                char *err, size_t errlen);

const image *layout_image(const layout *l);

#endif
