/* stat_psd: frame-averaged surface and column-height spectra (stat_psd.h
 * states the peaks' rules). */
#include "stat_psd.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "errmsg.h"
#include "stat_spec.h"
#include "stat_strobe.h"

void psd_result_free(psd_result *r)
{
    free(r->k);
    free(r->top);
    free(r->bot);
    r->k = r->top = r->bot = NULL;
}

/* The top surface along x of a stored surface_height field: the maximum over
 * the y rows of each column; 0, or 1 when gaps cannot be filled. */
static int field_top(const float *buf, int fnx, int fny, double *top)
{
    for (int i = 0; i < fnx; i++) {
        top[i] = NAN;
        for (int j = 0; j < fny; j++) {
            double v = buf[(size_t)j * fnx + i];
            if (!isnan(v) && (isnan(top[i]) || v > top[i]))
                top[i] = v;
        }
    }
    return spec_fill_gaps(top, fnx) ? 1 : 0;
}

/* The pattern and undulation peaks of a finished result. */
static void surface_peaks(psd_result *r)
{
    r->ku = r->pu = 0;
    r->pb0 = NAN;
    r->i0 = spec_peak(r->k, r->top, r->len, 2, r->len - 1, &r->k0, &r->p0);
    r->iu = -1;
    if (r->have_bot && r->i0 > 3) {
        r->iu = spec_peak(r->k, r->bot, r->len, 1, r->i0 / 3, &r->ku, &r->pu);
        r->pb0 = r->bot[r->i0];
    }
}

/* Accumulate the frames' surfaces into st (top) and sb (bottom). */
static int surfaces_add(sfile *f, const int64_t *frames, int64_t m, int nx, int fnx, int fny,
                        spec_acc *st, spec_acc *sb, char *err, size_t errlen)
{
    const sfile_info *in = sfile_get_info(f);
    double *top = malloc(nx * sizeof *top), *bot = malloc(nx * sizeof *bot);
    float *buf = malloc((in->has_positions ? (size_t)in->n * 3 : (size_t)fnx * fny) * sizeof *buf);
    int rc = -1;
    if (!top || !bot || !buf) {
        errmsg(err, errlen, "out of memory");
        goto done;
    }
    for (int64_t q = 0; q < m; q++) {
        int64_t fr = frames[q];
        if (in->has_positions) {
            if (sfile_read_positions(f, fr, buf, err, errlen))
                goto done;
            if (spec_surfaces(buf, (long)in->n, in->geom.lx, nx, sfile_plate(f)[fr], top, bot) < 0)
                continue;
            spec_acc_add(st, top);
            spec_acc_add(sb, bot);
        } else {
            if (sfile_read_field(f, "surface_height", fr, buf, err, errlen))
                goto done;
            if (field_top(buf, fnx, fny, top))
                continue;
            spec_acc_add(st, top);
        }
    }
    rc = 0;
done:
    free(top);
    free(bot);
    free(buf);
    return rc;
}

/* The averaged spectra of st (and sb) into r; 0, 1 (memory) or 2 (no frame). */
static int surfaces_result(sfile *f, spec_acc *st, spec_acc *sb, psd_result *r, char *err,
                           size_t errlen)
{
    r->len = spec_acc_len(st);
    r->k = malloc(r->len * sizeof *r->k);
    r->top = malloc(r->len * sizeof *r->top);
    r->bot = malloc(r->len * sizeof *r->bot);
    if (!r->k || !r->top || !r->bot) {
        errmsg(err, errlen, "out of memory");
        return 1;
    }
    if (spec_acc_result(st, r->k, r->top)) {
        errmsg(err, errlen, "%s: no usable frame (empty layer?)", sfile_path(f));
        return 2;
    }
    r->have_bot = sfile_get_info(f)->has_positions && !spec_acc_result(sb, r->k, r->bot);
    r->frames = spec_acc_count(st);
    surface_peaks(r);
    return 0;
}

int psd_surfaces(sfile *f, double at_phase, double from, double to, double cell, psd_result *r,
                 char *err, size_t errlen)
{
    memset(r, 0, sizeof *r);
    const sfile_info *in = sfile_get_info(f);
    int fnx = 0, fny = 0;
    double fcell[2], forg[2];
    int top_field = sfile_field_shape(f, "surface_height", &fnx, &fny, fcell, forg);
    if (!in->has_positions && !top_field) {
        errmsg(err, errlen,
               "%s: psd needs particle positions or /observables/surface_height "
               "(scene [output] store = positions or views = top)",
               sfile_path(f));
        return 2;
    }
    double dx = cell > 0 ? cell : 1.0;
    r->nx = in->has_positions ? (int)fmax(4, floor(in->geom.lx / dx + 0.5)) : fnx;
    int64_t *frames = malloc(in->nframes * sizeof *frames);
    int64_t *cycles = malloc(in->nframes * sizeof *cycles);
    spec_acc *st = NULL, *sb = NULL;
    int rc = 1;
    if (!frames || !cycles) {
        errmsg(err, errlen, "out of memory");
        goto done;
    }
    int64_t m = strobe_pick(f, at_phase, from, to, frames, cycles);
    if (m == 0) {
        errmsg(err, errlen, "%s: no frame at the requested phase/cycles", sfile_path(f));
        rc = 2;
        goto done;
    }
    r->last_frame = frames[m - 1];
    if (spec_acc_create(r->nx, 1, in->geom.lx, 1, &st, err, errlen) ||
        spec_acc_create(r->nx, 1, in->geom.lx, 1, &sb, err, errlen) ||
        surfaces_add(f, frames, m, r->nx, fnx, fny, st, sb, err, errlen))
        goto done;
    rc = surfaces_result(f, st, sb, r, err, errlen);
done:
    spec_acc_destroy(st);
    spec_acc_destroy(sb);
    free(frames);
    free(cycles);
    if (rc)
        psd_result_free(r);
    return rc;
}

int psd_columns(sfile *f, double at_phase, double from, double to, double cell, psd_result *r,
                char *err, size_t errlen)
{
    memset(r, 0, sizeof *r);
    const sfile_info *in = sfile_get_info(f);
    cols_source s;
    int rc = cols_source_init(&s, f, 1, cell, err, errlen);
    if (rc) {
        cols_source_free(&s);
        return rc;
    }
    r->g = s.g;
    r->from_field = s.from_field;
    size_t nc = (size_t)s.g.nx * s.g.ny;
    double *h = malloc(nc * sizeof *h);
    int64_t *frames = malloc(in->nframes * sizeof *frames),
            *cycles = malloc(in->nframes * sizeof *cycles);
    spec_acc *sp = NULL;
    rc = 1;
    if (!h || !frames || !cycles) {
        errmsg(err, errlen, "out of memory");
        goto done;
    }
    if (spec_acc_create(s.g.nx, s.g.ny, s.g.lx, s.g.ly, &sp, err, errlen))
        goto done;
    int64_t m = strobe_pick(f, at_phase, from, to, frames, cycles);
    for (int64_t q = 0; q < m; q++) {
        if (cols_source_heights(&s, frames[q], h, err, errlen))
            goto done;
        spec_acc_add(sp, h);
    }
    r->len = spec_acc_len(sp);
    r->k = malloc(r->len * sizeof *r->k);
    r->top = malloc(r->len * sizeof *r->top);
    if (!r->k || !r->top) {
        errmsg(err, errlen, "out of memory");
        goto done;
    }
    if (spec_acc_result(sp, r->k, r->top)) {
        errmsg(err, errlen, "%s: no frame to analyse", sfile_path(f));
        rc = 2;
        goto done;
    }
    r->frames = spec_acc_count(sp);
    r->i0 = spec_peak(r->k, r->top, r->len, 2, r->len - 1, &r->k0, &r->p0);
    r->iu = -1;
    rc = 0;
done:
    spec_acc_destroy(sp);
    cols_source_free(&s);
    free(h);
    free(frames);
    free(cycles);
    if (rc)
        psd_result_free(r);
    return rc;
}
