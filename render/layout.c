/* layout: panels in a row or a column, header, colour bars and axes (see layout.h). */
#include "layout.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "axes.h"
#include "overlay.h"

#define FRAME_BG      0x000000u
#define PHOTO_BG      0x101418u
#define GAP           4
#define TARGET_ASPECT 1.6 /* layout_default_size: the frame shape it aims at */

/* Where everything goes for one frame size and arrangement. */
typedef struct plan {
    int column;                     /* 1: stacked, 0: side by side */
    int header, footer;             /* band heights */
    double fs;                      /* axis label font size */
    int cell[LAYOUT_MAX_PANELS][4]; /* the rectangle each panel draws into */
    int foot[LAYOUT_MAX_PANELS][4]; /* its colour bars' band */
    double area;                    /* data pixels of all panels */
} plan;

struct layout {
    image *im;
    view *const *views;
    int nview, npanel;
    const image *photo;
    double photo_scale;
    int axes;
    plan pl;
};

static int band_of(int w, int h)
{
    int b = (int)lround(0.022 * (w > h ? w : h));
    return b < 22 ? 22 : b > 44 ? 44 : b;
}

static double font_of(int band)
{
    double f = 0.42 * band;
    return f < 10 ? 10 : f > 18 ? 18 : f;
}

/* The panels' aspects and the margins their axes need. */
typedef struct panels {
    int n;
    double a[LAYOUT_MAX_PANELS];
    int ml[LAYOUT_MAX_PANELS], mb[LAYOUT_MAX_PANELS], mr[LAYOUT_MAX_PANELS];
} panels;

static void panels_of(view *const *views, int nview, int photo, int axes, double fs, panels *p)
{
    p->n = nview + (photo ? 1 : 0);
    for (int k = 0; k < p->n; k++) {
        const view *v = views[k < nview ? k : 0];
        double a = view_aspect(v);
        p->a[k] = a > 0 && isfinite(a) ? a : 1.0;
        p->ml[k] = p->mb[k] = p->mr[k] = 0;
        if (axes && k < nview)
            axes_margins(view_kind(v), fs, &p->ml[k], &p->mb[k], &p->mr[k]);
    }
}

static double fitted_area(double a, const int c[4])
{
    double w = c[2], h = w / a;
    if (h > c[3]) {
        h = c[3];
        w = h * a;
    }
    return w * h;
}

/* Side by side: one data height for all, the widths from the aspects. */
static void plan_row(int w, int h, const panels *p, plan *pl)
{
    int mbmax = 0, sml = 0;
    double sa = 0.0;
    for (int k = 0; k < p->n; k++) {
        mbmax = p->mb[k] > mbmax ? p->mb[k] : mbmax;
        sml += p->ml[k] + p->mr[k];
        sa += p->a[k];
    }
    int avail = h - pl->header - pl->footer - mbmax;
    double hin = fmin(avail, (w - GAP * (p->n - 1) - sml) / sa);
    pl->column = 0;
    pl->area = -1.0;
    if (hin < 8.0)
        return;
    int wd[LAYOUT_MAX_PANELS], total;
    do { /* whole pixels: the widths rounded up, so each view fills its width */
        total = GAP * (p->n - 1);
        for (int k = 0; k < p->n; k++) {
            wd[k] = (int)ceil(p->a[k] * hin - 1e-6);
            total += wd[k] + p->ml[k] + p->mr[k];
        }
        hin -= 0.25;
    } while (total > w && hin >= 8.0);
    int x = (w - total) / 2;
    pl->area = 0.0;
    for (int k = 0; k < p->n; k++) {
        int *c = pl->cell[k], *f = pl->foot[k];
        c[0] = x + p->ml[k];
        c[1] = pl->header;
        c[2] = wd[k];
        c[3] = avail;
        f[0] = x;
        f[1] = pl->header + avail + mbmax;
        f[2] = wd[k] + p->ml[k] + p->mr[k];
        f[3] = pl->footer;
        x += wd[k] + p->ml[k] + p->mr[k] + GAP;
        pl->area += fitted_area(p->a[k], c);
    }
}

/* Stacked: one data width for all (x scales aligned), heights from the aspects. */
static void plan_column(int w, int h, const panels *p, plan *pl)
{
    int mlmax = 0, mrmax = 0, fixed = pl->header + GAP * (p->n - 1);
    double si = 0.0;
    for (int k = 0; k < p->n; k++) {
        mlmax = p->ml[k] > mlmax ? p->ml[k] : mlmax;
        mrmax = p->mr[k] > mrmax ? p->mr[k] : mrmax;
        fixed += p->mb[k] + pl->footer;
        si += 1.0 / p->a[k];
    }
    int avail = w - mlmax - mrmax;
    double win = floor(fmin(avail, (h - fixed) / si));
    for (;;) { /* whole pixels: the heights rounded up, so each view fills the width */
        int t = fixed;
        for (int k = 0; k < p->n; k++)
            t += (int)ceil(win / p->a[k] - 1e-6);
        if (t <= h || win < 8.0)
            break;
        win -= 1.0;
    }
    pl->column = 1;
    pl->area = -1.0;
    if (win < 8.0)
        return;
    int y = pl->header, x = mlmax + (avail - (int)win) / 2;
    pl->area = 0.0;
    for (int k = 0; k < p->n; k++) {
        int *c = pl->cell[k], *f = pl->foot[k];
        int hk = (int)ceil(win / p->a[k] - 1e-6);
        c[0] = x;
        c[1] = y;
        c[2] = (int)win;
        c[3] = hk < 1 ? 1 : hk;
        f[0] = x - mlmax;
        f[1] = y + c[3] + p->mb[k];
        f[2] = (int)win + mlmax + mrmax;
        f[3] = pl->footer;
        y = f[1] + pl->footer + GAP;
        pl->area += fitted_area(p->a[k], c);
    }
}

/* The arrangement that gives the data more pixels (a row on a tie). */
static void plan_for(int w, int h, const panels *p, plan *pl)
{
    plan col = *pl;
    plan_row(w, h, p, pl);
    if (p->n < 2)
        return;
    plan_column(w, h, p, &col);
    if (col.area > pl->area * (1.0 + 1e-9))
        *pl = col;
}

void layout_default_size(view *const *views, int nview, int photo, int axes, int *w, int *h)
{
    int band = 30, W = 1024, H = 1024;
    for (int it = 0; it < 4; it++) {
        panels p;
        panels_of(views, nview, photo, axes, font_of(band), &p);
        int foot = 2 * band, mbmax = 0, mlmax = 0, mrmax = 0, wr = GAP * (p.n - 1);
        int hc = band + GAP * (p.n - 1);
        double sa = 0.0, si = 0.0;
        for (int k = 0; k < p.n; k++) {
            sa += p.a[k];
            si += 1.0 / p.a[k];
            mbmax = p.mb[k] > mbmax ? p.mb[k] : mbmax;
            mlmax = p.ml[k] > mlmax ? p.ml[k] : mlmax;
            mrmax = p.mr[k] > mrmax ? p.mr[k] : mrmax;
        }
        /* row: data 1024 wide for one panel, 768 a panel for more */
        double hin = (p.n == 1 ? 1024.0 : 768.0 * p.n) / sa;
        hin = hin > 1024.0 ? 1024.0 : hin;
        for (int k = 0; k < p.n; k++)
            wr += (int)ceil(p.a[k] * hin - 1e-6) + p.ml[k] + p.mr[k];
        int hr = band + (int)ceil(hin - 1e-6) + mbmax + foot;
        /* column: data 1024 wide, at most 1600 high together */
        double win = 1024.0 * si > 1600.0 ? 1600.0 / si : 1024.0;
        for (int k = 0; k < p.n; k++)
            hc += (int)ceil(win / p.a[k] - 1e-6) + p.mb[k] + foot;
        int wc = (int)win + mlmax + mrmax;
        int col = p.n > 1 && fabs(log((double)wc / hc / TARGET_ASPECT)) <
                                 fabs(log((double)wr / hr / TARGET_ASPECT)) - 1e-9;
        W = col ? wc : wr;
        H = col ? hc : hr;
        W = (W + 1) & ~1;
        H = (H + 1) & ~1;
        W = W < 32 ? 32 : W > 8192 ? 8192 : W;
        H = H < 32 ? 32 : H > 8192 ? 8192 : H;
        int nb = band_of(W, H);
        if (nb == band)
            break;
        band = nb;
    }
    *w = W;
    *h = H;
}

layout *layout_create(int w, int h, view *const *views, int nview, const image *photo,
                      double photo_scale, int axes, char *err, size_t errlen)
{
    if (nview < 1 || nview > LAYOUT_MAX_PANELS - 1) {
        snprintf(err, errlen, "layout: 1 to %d views", LAYOUT_MAX_PANELS - 1);
        return NULL;
    }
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
    l->axes = axes;
    l->pl.header = band_of(w, h);
    l->pl.footer = 2 * l->pl.header;
    l->pl.fs = font_of(l->pl.header);
    panels p;
    panels_of(views, nview, photo != NULL, axes, l->pl.fs, &p);
    plan_for(w, h, &p, &l->pl);
    int small = l->pl.area < 0.0;
    for (int k = 0; !small && k < l->npanel; k++)
        small = l->pl.cell[k][2] < 16 || l->pl.cell[k][3] < 8;
    if (small) {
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

void layout_panel(const layout *l, int p, int cell[4], int foot[4])
{
    memcpy(cell, l->pl.cell[p], 4 * sizeof(int));
    memcpy(foot, l->pl.foot[p], 4 * sizeof(int));
}

int layout_header(const layout *l) { return l->pl.header; }

void layout_describe(const layout *l, char *s, size_t n)
{
    int len = snprintf(s, n, "frame %dx%d, %s:", image_width(l->im), image_height(l->im),
                       l->npanel == 1 ? "one panel"
                       : l->pl.column ? "panels in a column"
                                      : "panels in a row");
    for (int k = 0; k < l->npanel && len >= 0 && (size_t)len < n; k++) {
        int r[4];
        const int *c = l->pl.cell[k];
        view_fit(l->views[k < l->nview ? k : 0], c[0], c[1], c[2], c[3], r);
        len += snprintf(s + len, n - (size_t)len, "%s %s %dx%d", k ? "," : "",
                        k < l->nview ? view_name(view_kind(l->views[k])) : "photo", r[2], r[3]);
    }
}

static void header_text(const layout *l, overlay *o, const simfile_info *in,
                        const simfile_frame *fr)
{
    char s[256], part[64];
    double g = isfinite(fr->gamma) ? fr->gamma : in->geom.gamma;
    if (isfinite(fr->cycle))
        snprintf(s, sizeof s, "t = %.2f cycles", fr->cycle);
    else /* no cycle and no period in the file: the time in sqrt(sigma/g) */
        snprintf(s, sizeof s, "t = %.2f", fr->time);
    /* UTF-8: Gamma, sigma */
    if (isfinite(g)) {
        snprintf(part, sizeof part, "   \xce\x93 = %.2f", g);
        strncat(s, part, sizeof s - strlen(s) - 1);
    }
    if (isfinite(in->geom.fstar)) {
        snprintf(part, sizeof part, "   f* = %.3g", in->geom.fstar);
        strncat(s, part, sizeof s - strlen(s) - 1);
    }
    if (isfinite(in->geom.depth)) {
        snprintf(part, sizeof part, "   N = %.3g", in->geom.depth);
        strncat(s, part, sizeof s - strlen(s) - 1);
    }
    if (in->particles) {
        snprintf(part, sizeof part, "   %zu grains", in->particles);
        strncat(s, part, sizeof s - strlen(s) - 1);
    }
    double fs = 0.6 * l->pl.header;
    overlay_text(o, 8, 0.75 * l->pl.header, fs, 0xffffff, s);
}

/* Under panel p: one bar, or two side by side (momentum), each with its
 * label and, under the label, where its range came from. */
static void footer_bars(const layout *l, overlay *o, int p)
{
    const cmap *m;
    const char *label;
    const int *f = l->pl.foot[p];
    int nb = view_legend(l->views[p], 0, &m, &label);
    int y = f[1] + f[3] / 6;
    int bw = f[2] / nb, bh = f[3] / 4;
    double fs = bh * 1.1 < 10 ? 10 : bh * 1.1;
    const char *note = view_range_note(l->views[p]);
    for (int b = 0; b < nb; b++) {
        view_legend(l->views[p], b, &m, &label);
        double lw = fmax(overlay_text_width(o, fs, label), overlay_text_width(o, 0.8 * fs, note));
        double bx = f[0] + b * bw + lw + 16, bwid = bw - lw - 40;
        if (bwid < 40)
            bwid = 40;
        overlay_colourbar(o, bx, y, bwid, bh, m, label);
        double nw = overlay_text_width(o, 0.8 * fs, note);
        overlay_text(o, bx - nw - 8, y + bh + 1.0 * fs, 0.8 * fs, 0xaaaaaa, note);
    }
}

static void photo_panel(const layout *l, overlay *o)
{
    const int *f = l->pl.foot[l->nview];
    double pps = view_pixels_per_sigma(l->views[0]);
    char s[96];
    snprintf(s, sizeof s, "experiment (%.3g px/\xcf\x83 shown at %.3g)", l->photo_scale, pps);
    overlay_text(o, f[0] + 8, f[1] + 0.6 * f[3], 0.3 * f[3], 0xdddddd, s);
    if (l->axes)
        axes_scalebar(o, l->pl.cell[l->nview], pps, AXES_SIGMA_MM, "mm", 0, l->pl.fs);
}

int layout_draw(layout *l, const simfile_info *info, const simfile_frame *fr, size_t k, char *err,
                size_t errlen)
{
    image_fill(l->im, 0, 0, image_width(l->im), image_height(l->im), FRAME_BG);
    for (int p = 0; p < l->nview; p++) {
        const int *c = l->pl.cell[p];
        if (view_draw(l->views[p], fr, k, l->im, c[0], c[1], c[2], c[3], err, errlen))
            return -1;
    }
    if (l->photo) {
        const int *c = l->pl.cell[l->nview];
        double pps = view_pixels_per_sigma(l->views[0]);
        image_fill(l->im, c[0], c[1], c[2], c[3], PHOTO_BG);
        image_blit_scaled(l->im, l->photo, pps / l->photo_scale, c[0], c[1], c[2], c[3]);
    }
    overlay *o = overlay_create(l->im, err, errlen);
    if (!o)
        return -1;
    header_text(l, o, info, fr);
    for (int p = 0; p < l->nview; p++) {
        footer_bars(l, o, p);
        view_geom g;
        if (l->axes && view_geometry(l->views[p], &g) == 0)
            axes_draw(o, &g, l->pl.fs);
    }
    if (l->photo)
        photo_panel(l, o);
    overlay_destroy(o);
    return 0;
}
