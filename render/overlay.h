/* overlay: text and colour bars drawn with cairo onto an image.
 *
 * cairo gives anti-aliased, hinted text through FreeType/fontconfig with the
 * DejaVu Sans face, and draws straight into the image's pixels (same RGB24
 * layout), so no copy is made. Create the overlay after the views have drawn
 * their pixels and destroy it before the image is encoded (that flushes).
 */
#ifndef RENDER_OVERLAY_H
#define RENDER_OVERLAY_H

#include <stddef.h>
#include <stdint.h>

#include "cmap.h"
#include "image.h"

typedef struct overlay overlay;

overlay *overlay_create(image *im, char *err, size_t errlen);
void overlay_destroy(overlay *o);

/* Text with its baseline starting at (x, y), font size in pixels. */
void overlay_text(overlay *o, double x, double y, double size, uint32_t rgb, const char *text);
double overlay_text_width(overlay *o, double size, const char *text);

/* A horizontal colour bar in the rectangle (x, y, w, h) with the range's
 * end values (and 0 when the range spans it) written below, and `label` to
 * its left, right-aligned. */
void overlay_colourbar(overlay *o, double x, double y, double w, double h, const cmap *m,
                       const char *label);

#endif
