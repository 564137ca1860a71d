/* stat_cols: column heights on a grid from positions or a stored field
 * (stat_cols.h states the grid's conventions). */
#include "stat_cols.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int cols_use_2d(const sfile_info *in, int grid_opt)
{
    if (grid_opt)
        return grid_opt == 2;
    return !(in->geom.dimension == 2 || (!in->geom.cylinder && in->geom.ly <= 10));
}

void cols_grid_make(const sfile_info *in, int two_d, double cell, cols_grid *g)
{
    g->lx = in->geom.lx;
    g->ly = in->geom.dimension == 2 ? 1 : in->geom.ly;
    g->periodic = !in->geom.cylinder;
    /* Cylinder coordinates run from -D/2 (FORMAT.md). */
    g->x0 = in->geom.cylinder ? -0.5 * in->geom.lx : 0;
    g->y0 = in->geom.cylinder ? -0.5 * in->geom.ly : 0;
    g->nx = (int)fmax(2, floor(g->lx / cell + 0.5));
    g->dx = g->lx / g->nx;
    g->ny = two_d ? (int)fmax(2, floor(g->ly / cell + 0.5)) : 1;
    g->dy = g->ly / g->ny;
}

void cols_from_positions(const float *xyz, long n, const cols_grid *g, double zp, double *h,
                         double *cnt)
{
    size_t nc = (size_t)g->nx * g->ny;
    for (size_t c = 0; c < nc; c++)
        h[c] = cnt[c] = 0;
    for (long p = 0; p < n; p++) {
        double x = xyz[3 * p], y = xyz[3 * p + 1], z = xyz[3 * p + 2];
        if (isnan(z))
            continue;
        double u = (x - g->x0) / g->lx, v = (y - g->y0) / g->ly;
        if (g->periodic) {
            u -= floor(u);
            v -= floor(v);
        }
        if (u < 0 || u >= 1 || v < 0 || v >= 1)
            continue;
        int i = (int)(u * g->nx), j = g->ny > 1 ? (int)(v * g->ny) : 0;
        if (i >= g->nx)
            i = g->nx - 1;
        if (j >= g->ny)
            j = g->ny - 1;
        size_t c = (size_t)j * g->nx + i;
        h[c] += z - zp;
        cnt[c] += 1;
    }
    for (size_t c = 0; c < nc; c++)
        h[c] = cnt[c] > 0 ? h[c] / cnt[c] : NAN;
}

int cols_source_init(cols_source *s, sfile *f, int two_d, double cell, char *err, size_t errlen)
{
    memset(s, 0, sizeof *s);
    s->f = f;
    s->in = sfile_get_info(f);
    double fcell[2], forg[2];
    int has_field = sfile_field_shape(f, "mean_height", &s->fnx, &s->fny, fcell, forg);
    if (s->in->has_positions) {
        cols_grid_make(s->in, two_d, cell > 0 ? cell : (two_d ? 2 : 1), &s->g);
        s->buf = malloc((size_t)s->in->n * 3 * sizeof(float));
    } else if (has_field) {
        s->from_field = 1;
        /* The stored grid as it is (2D) or its rows averaged (1D). */
        s->g.nx = s->fnx;
        s->g.ny = two_d ? s->fny : 1;
        s->g.lx = s->fnx * fcell[0];
        s->g.ly = s->fny * fcell[1];
        s->g.dx = fcell[0];
        s->g.dy = two_d ? fcell[1] : s->g.ly;
        s->g.x0 = forg[0];
        s->g.y0 = forg[1];
        s->g.periodic = !s->in->geom.cylinder;
        s->buf = malloc((size_t)s->fnx * s->fny * sizeof(float));
    } else {
        snprintf(err, errlen,
                 "%s: needs particle positions or /observables/mean_height "
                 "(scene [output] store = positions or views = height)",
                 sfile_path(f));
        return 2;
    }
    s->cnt = malloc((size_t)s->g.nx * s->g.ny * sizeof(double));
    if (!s->buf || !s->cnt) {
        snprintf(err, errlen, "out of memory");
        return 1;
    }
    return 0;
}

void cols_source_free(cols_source *s)
{
    free(s->buf);
    free(s->cnt);
}

int cols_source_heights(cols_source *s, int64_t frame, double *h, char *err, size_t errlen)
{
    double zp = sfile_plate(s->f)[frame];
    if (!s->from_field) {
        if (sfile_read_positions(s->f, frame, s->buf, err, errlen))
            return -1;
        cols_from_positions(s->buf, (long)s->in->n, &s->g, zp, h, s->cnt);
        return 0;
    }
    if (sfile_read_field(s->f, "mean_height", frame, s->buf, err, errlen))
        return -1;
    if (s->g.ny == s->fny) {
        for (size_t c = 0; c < (size_t)s->fnx * s->fny; c++)
            h[c] = s->buf[c];
        return 0;
    }
    for (int i = 0; i < s->fnx; i++) {
        double sum = 0;
        int m = 0;
        for (int j = 0; j < s->fny; j++) {
            float v = s->buf[(size_t)j * s->fnx + i];
            if (!isnan(v)) {
                sum += v;
                m++;
            }
        }
        h[i] = m ? sum / m : NAN;
    }
    return 0;
}
