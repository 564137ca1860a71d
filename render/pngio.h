/* pngio: PNG files through libpng (the reference PNG library; its simplified
 * png_image API checks every step and reports errors as text).
 * Prefix pngio_ because libpng owns png_. */
#ifndef RENDER_PNGIO_H
#define RENDER_PNGIO_H

#include <stddef.h>

#include "image.h"

/* Write im as an 8-bit RGB PNG. Returns 0, or -1 with a message. */
int pngio_write(const char *path, const image *im, char *err, size_t errlen);
/* Read any PNG (grey, palette, alpha composited on black) into an image. */
image *pngio_read(const char *path, char *err, size_t errlen);

#endif
