/* layout: panels, header and colour bars (see layout.h). */
#include "layout.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "overlay.h"

#define FRAME_BG 0x000000u
#define GAP 4

struct layout {
    image *im;
    view *const *views;
    int nview, npanel;
    const image *photo;
    double photo_scale;
    int header, footer; /* band heights */
    int pw, ph;         /* one panel */
};

static int band(int h) { int b = (int)lround(0.035 * h); return b < 22 ? 22 : b > 44 ? 44 : b; }

void layout_default_size(view *const *views, int nview, int photo, int *w, int *h)
{
    int n = nview + (photo ? 1 : 0);
    int pw = n == 1 ? 1024 : 768;
    double ph = 0.0;
    for (int k = 0; k < nview; k++) {
        double a = view_aspect(views[k]);
        double hk = pw / (a > 0 ? a : 1.0);
        ph = hk > ph ? hk : ph;
    }
    if (photo && ph < pw)
        ph = pw;
    ph = ph < 160 ? 160 : ph > 1024 ? 1024 : ph;
    int H = (int)ph + 3 * band((int)ph) + 8;
    int W = n * pw + (n - 1) * GAP;
    *w = (W + 1) & ~1;
    *h = (H + 1) & ~1;
}

layout *layout_create(int w, int h, view *const *views, int nview, const image *photo,
                      double photo_scale, char *err, size_t errlen)
{
    layout *l = calloc(1, sizeof *l);
    if (!l) {
        snprintf(err, errlen, "layout: out of memory");
        return NULL;
    }
    l->views = views;
    l->nview = nview;
    l->photo = photo;
    l->photo_scale = photo_scale;
    l->npanel = nview + (photo ? 1 : 0);
    l->header = band(h);
    l->footer = 2 * band(h);
    l->pw = (w - (l->npanel - 1) * GAP) / l->npanel;
    l->ph = h - l->header - l->footer;
    if (l->pw < 16 || l->ph < 16) {
        snprintf(err, errlen, "frame %dx%d too small for %d panels", w, h, l->npanel);
        free(l);
        return NULL;
    }
    l->im = image_create(w, h, err, errlen);
    if (!l->im) {
        free(l);
        return NULL;
    }
    return l;
}

void layout_destroy(layout *l)
{
    if (!l)
        return;
    image_destroy(l->im);
    free(l);
}

const image *layout_image(const layout *l) { return l->im; }

static void header_text(const layout *l, overlay *o, const simfile_info *in,
                        const simfile_frame *fr)
{
    char s[256], part[64];
    double g = isfinite(fr->gamma) ? fr->gamma : in->gamma;
    if (isfinite(fr->cycle))
        snprintf(s, sizeof s, "t = %.2f cycles", fr->cycle);
    else /* no cycle and no period in the file: the time in sqrt(sigma/g) */
        snprintf(s, sizeof s, "t = %.2f", fr->time);
    /* UTF-8: Gamma, sigma */
    if (isfinite(g)) {
        snprintf(part, sizeof part, "   \xce\x93 = %.2f", g);
        strncat(s, part, sizeof s - strlen(s) - 1);
    }
    if (isfinite(in->fstar)) {
        snprintf(part, sizeof part, "   f* = %.3g", in->fstar);
        strncat(s, part, sizeof s - strlen(s) - 1);
    }
    if (isfinite(in->depth)) {
        snprintf(part, sizeof part, "   N = %.3g", in->depth);
        strncat(s, part, sizeof s - strlen(s) - 1);
    }
    if (in->particles) {
        snprintf(part, sizeof part, "   %zu grains", in->particles);
        strncat(s, part, sizeof s - strlen(s) - 1);
    }
    double fs = 0.6 * l->header;
    overlay_text(o, 8, 0.75 * l->header, fs, 0xffffff, s);
}

/* Under panel p: one bar, or two side by side (momentum). */
static void footer_bars(const layout *l, overlay *o, int p)
{
    const cmap *m;
    const char *label;
    int nb = view_legend(l->views[p], 0, &m, &label);
    int x0 = p * (l->pw + GAP), y = l->header + l->ph + l->footer / 6;
    int bw = l->pw / nb, bh = l->footer / 4;
    for (int b = 0; b < nb; b++) {
        view_legend(l->views[p], b, &m, &label);
        double lw = overlay_text_width(o, bh * 1.1 < 10 ? 10 : bh * 1.1, label) + 16;
        double bx = x0 + b * bw + lw, bwid = bw - lw - 24;
        if (bwid < 40)
            bwid = 40;
        overlay_colourbar(o, bx, y, bwid, bh, m, label);
    }
}

static void photo_panel(const layout *l, overlay *o)
{
    int x0 = l->nview * (l->pw + GAP);
    double pps = l->nview ? view_pixels_per_sigma(l->views[0]) : 1.0;
    char s[96];
    snprintf(s, sizeof s, "experiment (%.3g px/\xcf\x83 shown at %.3g)", l->photo_scale, pps);
    overlay_text(o, x0 + 8, l->header + l->ph + 0.6 * l->footer, 0.3 * l->footer, 0xdddddd, s);
}

int layout_draw(layout *l, const simfile_info *info, const simfile_frame *fr, size_t k,
                char *err, size_t errlen)
{
    /* the frame's background only where no panel draws: header and footer
     * bands, gaps between panels (each panel fills all of its own rectangle) */
    int W = image_width(l->im), H = image_height(l->im);
    image_fill(l->im, 0, 0, W, l->header, FRAME_BG);
    image_fill(l->im, 0, l->header + l->ph, W, H - (l->header + l->ph), FRAME_BG);
    for (int p = 0; p < l->npanel; p++) {
        int x1 = p * (l->pw + GAP) + l->pw, x2 = p + 1 < l->npanel ? x1 + GAP : W;
        image_fill(l->im, x1, l->header, x2 - x1, l->ph, FRAME_BG);
    }
    for (int p = 0; p < l->nview; p++)
        if (view_draw(l->views[p], fr, k, l->im, p * (l->pw + GAP), l->header, l->pw, l->ph, err,
                      errlen))
            return -1;
    if (l->photo) {
        double pps = l->nview ? view_pixels_per_sigma(l->views[0]) : 1.0;
        int x0 = l->nview * (l->pw + GAP);
        image_fill(l->im, x0, l->header, l->pw, l->ph, 0x101418);
        image_blit_scaled(l->im, l->photo, pps / l->photo_scale, x0, l->header, l->pw, l->ph);
    }
    overlay *o = overlay_create(l->im, err, errlen);
    if (!o)
        return -1;
    header_text(l, o, info, fr);
    for (int p = 0; p < l->nview; p++)
        footer_bars(l, o, p);
    if (l->photo)
        photo_panel(l, o);
    overlay_destroy(o);
    return 0;
}
