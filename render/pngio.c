/* pngio: PNG read/write with libpng's simplified API. */
#include "pngio.h"

#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int pngio_write(const char *path, const image *im, char *err, size_t errlen)
{
    int w = image_width(im), h = image_height(im);
    unsigned char *rgb = malloc((size_t)w * (size_t)h * 3);
    if (!rgb) {
        snprintf(err, errlen, "%s: out of memory", path);
        return -1;
    }
    const uint32_t *px = image_cpixels(im);
    ptrdiff_t st = image_stride(im);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            uint32_t p = px[y * st + x];
            unsigned char *o = rgb + ((size_t)y * w + x) * 3;
            o[0] = (unsigned char)IMAGE_R(p);
            o[1] = (unsigned char)IMAGE_G(p);
            o[2] = (unsigned char)IMAGE_B(p);
        }
    png_image pi;
    memset(&pi, 0, sizeof pi);
    pi.version = PNG_IMAGE_VERSION;
    pi.width = (png_uint_32)w;
    pi.height = (png_uint_32)h;
    pi.format = PNG_FORMAT_RGB;
    int ok = png_image_write_to_file(&pi, path, 0, rgb, w * 3, NULL);
    if (!ok)
        snprintf(err, errlen, "%s: cannot write PNG: %s", path, pi.message);
    png_image_free(&pi);
    free(rgb);
    return ok ? 0 : -1;
}

image *pngio_read(const char *path, char *err, size_t errlen)
{
    png_image pi;
    memset(&pi, 0, sizeof pi);
    pi.version = PNG_IMAGE_VERSION;
    unsigned char *rgb = NULL;
    image *im = NULL;
    if (!png_image_begin_read_from_file(&pi, path)) {
        snprintf(err, errlen, "%s: not a readable PNG: %s", path, pi.message);
        goto done;
    }
    pi.format = PNG_FORMAT_RGB;
    rgb = malloc(PNG_IMAGE_SIZE(pi));
    if (!rgb) {
        snprintf(err, errlen, "%s: out of memory", path);
        goto done;
    }
    png_color black = {0, 0, 0};
    if (!png_image_finish_read(&pi, &black, rgb, 0, NULL)) {
        snprintf(err, errlen, "%s: cannot decode PNG: %s", path, pi.message);
        goto done;
    }
    im = image_create((int)pi.width, (int)pi.height, err, errlen);
    if (!im)
        goto done;
    uint32_t *px = image_pixels(im);
    for (size_t k = 0; k < (size_t)pi.width * pi.height; k++)
        px[k] = IMAGE_RGB(rgb[3 * k], rgb[3 * k + 1], rgb[3 * k + 2]);
done:
    png_image_free(&pi);
    free(rgb);
    return im;
}
