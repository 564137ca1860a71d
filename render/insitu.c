/* insitu: movies from in-memory frames (see insitu.h). */
#include "insitu.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "layout.h"

#define LOOKAHEAD_CYCLES 2.0          /* automatic ranges: from the first two drive cycles */
#define LOOKAHEAD_BYTES  (256u << 20) /* ... or fewer frames, at most this much copied */
#define LOOKAHEAD_FRAMES 400

/* A frame of the look-ahead, with its own copy of the particle data. */
typedef struct held {
    simfile_frame fr;
    float *data; /* pos then vel, [2][n][3] */
} held;

struct insitu {
    simfile_info info; /* the geometry, as a file's /parameters would give it */
    glctx *gl;         /* side view only */
    view *views[INSITU_MAX_VIEWS];
    int nview;
    layout *lay;
    mp4 *movie;
    const char *path;
    int w, h;
    int64_t frames; /* encoded so far */
    int fixed;      /* colour ranges fixed: frames are drawn as they come */
    held *held;     /* the look-ahead's frames, drawn once the ranges are fixed */
    size_t nheld, maxheld;
};

void insitu_opts_default(insitu_opts *o)
{
    memset(o, 0, sizeof *o);
    o->mp4.fps = 25;
    o->mp4.crf = 20;
    view_opts_default(&o->vo);
}

/* Drive scales (g = 1): omega = 2 pi / T, A = Gamma g / omega^2. */
static void drive_scales(const layer_geom *g, double *amp, double *vel)
{
    double w = g->period > 0 ? 2.0 * M_PI / g->period : NAN;
    double gm = g->gamma_max > 0 ? g->gamma_max : 1.0;
    *amp = isfinite(w) ? gm / (w * w) : 1.0;
    *vel = isfinite(w) ? gm / w : 1.0;
}

/* The drive's scale of colour bar s of view `kind` (view.h VIEW_RANGE_*). */
static void drive_range(const layer_geom *g, int kind, int s, double *lo, double *hi)
{
    double a, aw, n = g->depth > 0 ? g->depth : 1.0;
    drive_scales(g, &a, &aw);
    const view_traits *t = view_traits_of(kind);
    *lo = 0.0;
    switch (t ? t->range[s] : VIEW_RANGE_SPEED) {
    case VIEW_RANGE_REFLECTANCE: *hi = 1.3; break;
    case VIEW_RANGE_LAYER: *hi = n + 3.0 * a; break;
    case VIEW_RANGE_VELOCITY:
        *lo = -aw;
        *hi = aw;
        break;
    case VIEW_RANGE_STRIP:
        *lo = -0.5 * aw;
        *hi = 0.5 * aw;
        break;
    default: *hi = aw; break; /* side |p_x|, momentum |p_h| */
    }
}

void insitu_auto_range(const layer_geom *g, int kind, double *lo, double *hi)
{
    drive_range(g, kind, 0, lo, hi);
}

void insitu_auto_zrange(const layer_geom *g, double *z0, double *z1)
{
    double a, aw, n = g->depth > 0 ? g->depth : 1.0;
    drive_scales(g, &a, &aw);
    *z0 = -a - 1.5; /* the plate bar (1 sigma) below the lowest plate, and a margin */
    *z1 = 3.0 * n + a;
}

/* What granrender would have read from a file's /parameters. */
static void make_info(insitu *m, const layer_geom *g, size_t n)
{
    simfile_info *in = &m->info;
    memset(in, 0, sizeof *in);
    in->path = m->path;
    in->frames = 0;
    in->complete = 0;
    in->has = SIMFILE_POSITION | SIMFILE_VELOCITY | SIMFILE_PLATE | SIMFILE_PHASE | SIMFILE_CYCLE |
              SIMFILE_GAMMA;
    in->n = n;
    in->geom = *g;
    in->geom.field_cell = g->field_cell > 0 ? g->field_cell : 1.0;
    in->particles = n;
}

static int make_view(insitu *m, const layer_geom *g, const insitu_opts *o, int k, char *err,
                     size_t errlen)
{
    int kind = o->views[k];
    if (kind == FIELDS_VIEW_SIDE && !m->gl) {
        m->gl = glctx_create(64, 64, err, errlen);
        if (!m->gl)
            return -1;
    }
    view_opts vo = o->vo;
    vo.frames = o->frames ? o->frames : 1;
    vo.has_range = o->nrange > 0;
    if (o->nrange) {
        int r = o->nrange == 1 ? 0 : k;
        vo.lo = o->lo[r];
        vo.hi = o->hi[r];
    }
    if (kind == FIELDS_VIEW_SIDE && !(isfinite(vo.z0) && isfinite(vo.z1)))
        insitu_auto_zrange(g, &vo.z0, &vo.z1);
    int src = SIMFILE_POSITION | SIMFILE_VELOCITY;
    m->views[k] = view_create(kind, &m->info, src, &vo, m->gl, err, errlen);
    if (!m->views[k])
        return -1;
    /* --range: fixed now; else from the look-ahead (fix_ranges) */
    return vo.has_range ? view_fix_range(m->views[k], err, errlen) : 0;
}

/* The look-ahead's range of colour bar s of view k, given its row's headroom
 * (the layer's motion grows after its first cycles from rest: the pattern
 * is still forming) but for the top view's reflectance and the side view's
 * |p_x| (whose 99.5 % point is the impacts' spikes already), and kept between an
 * eighth of the drive's range (insitu_auto_range) and all of it: a layer
 * still at rest in its first cycles does not make the rest of the movie
 * white, one wild cycle does not grey it out. Magnitudes keep lo = 0,
 * signed quantities their symmetric range; the height keeps its low end and
 * is capped at the drive's width. */
static int clamp_range(insitu *m, int k, int s, char *err, size_t errlen)
{
    view *v = m->views[k];
    const cmap *c;
    const char *label;
    view_legend(v, s, &c, &label);
    int kind = view_kind(v);
    double room = view_traits_of(kind)->headroom;
    double lo = c->lo, hi = c->hi, dlo, dhi;
    drive_range(&m->info.geom, kind, s, &dlo, &dhi);
    double nlo = lo, nhi, want;
    if (lo == 0.0 || lo == -hi) { /* magnitude, or symmetric */
        want = room * hi;
        nhi = fmin(fmax(want, 0.125 * dhi), dhi);
        nlo = lo == 0.0 ? 0.0 : -nhi;
    } else {
        want = lo + room * (hi - lo);
        nhi = fmin(want, lo + (dhi - dlo));
    }
    char note[64];
    snprintf(note, sizeof note, "auto: first %g cycles%s", LOOKAHEAD_CYCLES,
             nhi != want ? ", drive-capped" : "");
    return view_set_range(v, s, nlo, nhi, note, err, errlen);
}

static int draw_encode(insitu *m, const simfile_frame *fr, char *err, size_t errlen)
{
    if (layout_draw(m->lay, &m->info, fr, fr->index, err, errlen))
        return -1;
    const image *im = layout_image(m->lay);
    if (mp4_write(m->movie, image_cpixels(im), image_stride(im), err, errlen))
        return -1;
    m->frames++;
    return 0;
}

/* End of the look-ahead: fix the ranges from it, draw its frames. */
static int fix_ranges(insitu *m, char *err, size_t errlen)
{
    m->fixed = 1;
    for (int k = 0; k < m->nview; k++) {
        if (view_fix_range(m->views[k], err, errlen))
            return -1;
        const cmap *c;
        const char *label;
        int nb = view_legend(m->views[k], 0, &c, &label);
        for (int s = 0; s < nb; s++)
            if (clamp_range(m, k, s, err, errlen))
                return -1;
    }
    int rc = 0;
    for (size_t i = 0; i < m->nheld && !rc; i++)
        rc = draw_encode(m, &m->held[i].fr, err, errlen);
    for (size_t i = 0; i < m->nheld; i++)
        free(m->held[i].data);
    m->nheld = 0;
    return rc;
}

/* Scan frame fr and keep a copy for drawing after the look-ahead. */
static int hold(insitu *m, const simfile_frame *fr, char *err, size_t errlen)
{
    for (int k = 0; k < m->nview; k++)
        if (view_scan(m->views[k], fr, err, errlen))
            return -1;
    held *h = &m->held[m->nheld];
    h->fr = *fr;
    size_t n3 = 3 * fr->n;
    h->data = malloc((2 * n3 + 1) * sizeof(float));
    if (!h->data) {
        snprintf(err, errlen, "%s: out of memory for the colour-range look-ahead", m->path);
        return -1;
    }
    if (fr->pos)
        memcpy(h->data, fr->pos, n3 * sizeof(float));
    if (fr->vel)
        memcpy(h->data + n3, fr->vel, n3 * sizeof(float));
    h->fr.pos = fr->pos ? h->data : NULL;
    h->fr.vel = fr->vel ? h->data + n3 : NULL;
    m->nheld++;
    return 0;
}

insitu *insitu_create(const layer_geom *g, size_t n, const insitu_opts *o, char *err, size_t errlen)
{
    if (!o->path || o->nview < 1 || o->nview > INSITU_MAX_VIEWS ||
        (o->nrange > 1 && o->nrange != o->nview)) {
        snprintf(err, errlen, "in-situ movie: %s",
                 !o->path ? "no output file"
                 : o->nview < 1 || o->nview > INSITU_MAX_VIEWS
                     ? "1 to 4 views"
                     : "one --range for every panel, or one for all");
        return NULL;
    }
    insitu *m = calloc(1, sizeof *m);
    if (!m) {
        snprintf(err, errlen, "%s: out of memory", o->path);
        return NULL;
    }
    m->path = o->path; /* the caller's, kept for the run */
    make_info(m, g, n);
    m->nview = o->nview;
    for (int k = 0; k < o->nview; k++)
        if (make_view(m, g, o, k, err, errlen)) {
            insitu_destroy(m);
            return NULL;
        }
    m->fixed = o->nrange > 0;
    size_t per = (n ? n : 1) * 6 * sizeof(float);
    m->maxheld = LOOKAHEAD_BYTES / per;
    m->maxheld = m->maxheld < 1 ? 1 : m->maxheld > LOOKAHEAD_FRAMES ? LOOKAHEAD_FRAMES : m->maxheld;
    m->held = m->fixed ? NULL : calloc(m->maxheld, sizeof *m->held);
    if (!m->fixed && !m->held) {
        snprintf(err, errlen, "%s: out of memory", o->path);
        insitu_destroy(m);
        return NULL;
    }
    m->w = o->w;
    m->h = o->h;
    if (!m->w || !m->h)
        layout_default_size(m->views, m->nview, 0, !o->no_axes, &m->w, &m->h);
    m->lay = layout_create(m->w, m->h, m->views, m->nview, NULL, 0.0, !o->no_axes, err, errlen);
    if (m->lay)
        m->movie = mp4_open(m->path, m->w, m->h, &o->mp4, err, errlen);
    if (!m->lay || !m->movie) {
        insitu_destroy(m);
        return NULL;
    }
    return m;
}

int insitu_frame(insitu *m, const simfile_frame *fr, char *err, size_t errlen)
{
    if (m->fixed)
        return draw_encode(m, fr, err, errlen);
    if (hold(m, fr, err, errlen))
        return -1;
    const simfile_frame *f0 = &m->held[0].fr;
    int enough = m->nheld == m->maxheld || (isfinite(fr->cycle) && isfinite(f0->cycle) &&
                                            fr->cycle - f0->cycle >= LOOKAHEAD_CYCLES - 1e-9);
    return enough ? fix_ranges(m, err, errlen) : 0;
}

int insitu_close(insitu *m, char *err, size_t errlen)
{
    if (!m->fixed && fix_ranges(m, err, errlen))
        return -1;
    int rc = mp4_close(m->movie, err, errlen);
    m->movie = NULL;
    return rc;
}

void insitu_destroy(insitu *m)
{
    if (!m)
        return;
    mp4_close(m->movie, NULL, 0);
    for (size_t i = 0; i < m->nheld; i++)
        free(m->held[i].data);
    free(m->held);
    layout_destroy(m->lay);
    for (int k = 0; k < INSITU_MAX_VIEWS; k++)
        view_destroy(m->views[k]);
    glctx_destroy(m->gl);
    free(m);
}

int64_t insitu_frames(const insitu *m) { return m->frames; }
const view *insitu_view(const insitu *m, int k)
{
    return k >= 0 && k < m->nview ? m->views[k] : NULL;
}

void insitu_size(const insitu *m, int *w, int *h)
{
    *w = m->w;
    *h = m->h;
}
