/* stat_land: plate impulses per cycle and window (stat_land.h states the
 * criterion and why). */
#include "stat_land.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "errmsg.h"
#include "phys.h"
#include "stat_phase.h"

/* The per-frame window series: centre-of-mass height zc, mean v_z and the
 * touching monolayer fraction, [frame][window]. */
typedef struct land_win {
    int nw;
    const double *xs;
    double *zc, *vz, *touch;
} land_win;

static int land_pass(sfile *f, double width, double contact, land_win *a, char *err, size_t errlen)
{
    const sfile_info *in = sfile_get_info(f);
    int64_t T = in->nframes;
    float *buf = malloc((size_t)in->n * 3 * sizeof *buf);
    float *vel = in->has_velocities ? malloc((size_t)in->n * 3 * sizeof *vel) : NULL;
    if (!buf || (in->has_velocities && !vel)) {
        free(buf);
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    double mono = (in->geom.dimension == 2 ? 1.0 : in->geom.ly) * width;
    for (int64_t fr = 0; fr < T; fr++) {
        if (sfile_read_positions(f, fr, buf, err, errlen) ||
            (vel && sfile_read_velocities(f, fr, vel, err, errlen))) {
            free(buf);
            free(vel);
            return -1;
        }
        double zp = sfile_plate(f)[fr];
        double sz[LAND_MAX_WIN] = {0}, sv[LAND_MAX_WIN] = {0}, cnt[LAND_MAX_WIN] = {0},
               near[LAND_MAX_WIN] = {0};
        for (int64_t p = 0; p < in->n; p++) {
            double x = buf[3 * p], z = buf[3 * p + 2];
            if (isnan(z))
                continue;
            for (int w = 0; w < a->nw; w++) {
                double d = x - a->xs[w];
                if (!in->geom.cylinder)
                    d -= in->geom.lx * floor(d / in->geom.lx + 0.5); /* periodic distance */
                if (fabs(d) > 0.5 * width)
                    continue;
                sz[w] += z;
                if (vel)
                    sv[w] += vel[3 * p + 2];
                cnt[w] += 1;
                near[w] += z - 0.5 - zp < contact;
            }
        }
        for (int w = 0; w < a->nw; w++) {
            size_t k = (size_t)fr * a->nw + w;
            a->zc[k] = cnt[w] ? sz[w] / cnt[w] : NAN;
            a->vz[k] = cnt[w] && vel ? sv[w] / cnt[w] : NAN;
            a->touch[k] = near[w] / mono;
        }
    }
    free(buf);
    free(vel);
    if (!in->has_velocities) {
        /* v = dz/dt by central differences: exact on a free-flight parabola. */
        const double *t = sfile_time(f);
        for (int64_t fr = 0; fr < T; fr++)
            for (int w = 0; w < a->nw; w++) {
                int64_t lo = fr > 0 ? fr - 1 : fr, hi = fr + 1 < T ? fr + 1 : fr;
                a->vz[(size_t)fr * a->nw + w] =
                    hi > lo ? (a->zc[(size_t)hi * a->nw + w] - a->zc[(size_t)lo * a->nw + w]) /
                                  (t[hi] - t[lo])
                            : NAN;
            }
    }
    return 0;
}

/* Boundary frames: the first frame at or after each take-off phase from
 * cycle `from` on; returns how many (nc + 1 for nc whole cycles). */
static int64_t land_bounds(sfile *f, double to, double from, int64_t *bound, int64_t *cnum)
{
    const double *cy = sfile_cycle(f);
    int64_t nb = 0;
    for (int64_t fr = 0; fr < sfile_get_info(f)->nframes; fr++) {
        double c = floor(cy[fr] - to + 1e-9);
        if (c + 1e-9 < from)
            continue;
        if (nb == 0 || (int64_t)c != cnum[nb - 1]) {
            bound[nb] = fr;
            cnum[nb] = (int64_t)c;
            nb++;
        }
    }
    return nb;
}

/* J and the largest touching fraction of each whole cycle and window. */
static void land_impulses(sfile *f, const land_win *a, land_result *r)
{
    const double *t = sfile_time(f);
    double P = sfile_get_info(f)->geom.period;
    for (int64_t c = 0; c < r->nc; c++)
        for (int w = 0; w < a->nw; w++) {
            int64_t f0 = r->bound[c], f1 = r->bound[c + 1];
            size_t k = (size_t)c * a->nw + w;
            r->J[k] =
                (a->vz[(size_t)f1 * a->nw + w] - a->vz[(size_t)f0 * a->nw + w] + (t[f1] - t[f0])) /
                P;
            for (int64_t fr = f0; fr < f1; fr++)
                if (a->touch[(size_t)fr * a->nw + w] > r->touch[k])
                    r->touch[k] = a->touch[(size_t)fr * a->nw + w];
        }
}

void land_result_free(land_result *r)
{
    free(r->cnum);
    free(r->bound);
    free(r->J);
    free(r->touch);
    memset(r, 0, sizeof *r);
}

int land_measure(sfile *f, const double *xs, int nw, double width, double contact, double from,
                 land_result *r, char *err, size_t errlen)
{
    memset(r, 0, sizeof *r);
    const sfile_info *in = sfile_get_info(f);
    int64_t T = in->nframes;
    double g0 = sfile_gamma(f)[T - 1];
    r->nw = nw < LAND_MAX_WIN ? nw : LAND_MAX_WIN;
    memcpy(r->xs, xs, r->nw * sizeof *r->xs);
    r->takeoff = g0 > 1 ? phys_takeoff_angle(g0) / (2 * M_PI) : 0;
    size_t nfw = (size_t)T * r->nw;
    land_win a = {r->nw, r->xs, malloc(nfw * sizeof(double)), malloc(nfw * sizeof(double)),
                  malloc(nfw * sizeof(double))};
    r->bound = malloc((T + 2) * sizeof *r->bound);
    r->cnum = malloc((T + 2) * sizeof *r->cnum);
    int rc = 1;
    if (!a.zc || !a.vz || !a.touch || !r->bound || !r->cnum) {
        errmsg(err, errlen, "out of memory");
        goto done;
    }
    if (land_pass(f, width, contact, &a, err, errlen))
        goto done;
    r->nc = land_bounds(f, r->takeoff, from, r->bound, r->cnum) - 1;
    if (r->nc < 2) {
        errmsg(err, errlen, "%s: fewer than two whole drive cycles after --from", sfile_path(f));
        rc = 2;
        goto done;
    }
    r->J = malloc((size_t)r->nc * r->nw * sizeof *r->J);
    r->touch = calloc((size_t)r->nc * r->nw, sizeof *r->touch);
    if (!r->J || !r->touch) {
        errmsg(err, errlen, "out of memory");
        goto done;
    }
    land_impulses(f, &a, r);
    rc = 0;
done:
    free(a.zc);
    free(a.vz);
    free(a.touch);
    if (rc)
        land_result_free(r);
    return rc;
}

int64_t land_com_series(sfile *f, const double *xs, int nw, double width, double from, double *t,
                        double *zp, double *z, char *err, size_t errlen)
{
    const sfile_info *in = sfile_get_info(f);
    float *buf = malloc((size_t)in->n * 3 * sizeof *buf);
    if (!buf)
        return errmsg(err, errlen, "out of memory");
    if (nw > LAND_MAX_WIN)
        nw = LAND_MAX_WIN;
    int64_t m = 0;
    for (int64_t fr = 0; fr < in->nframes; fr++) {
        if (sfile_cycle(f)[fr] < from)
            continue;
        if (sfile_read_positions(f, fr, buf, err, errlen)) {
            free(buf);
            return -1;
        }
        double sum[LAND_MAX_WIN + 1] = {0}, cnt[LAND_MAX_WIN + 1] = {0};
        for (int64_t p = 0; p < in->n; p++) {
            double x = buf[3 * p], zz = buf[3 * p + 2];
            if (isnan(zz))
                continue;
            sum[nw] += zz;
            cnt[nw] += 1;
            for (int w = 0; w < nw; w++) {
                double d = x - xs[w];
                if (!in->geom.cylinder)
                    d -= in->geom.lx * floor(d / in->geom.lx + 0.5); /* periodic distance */
                if (fabs(d) <= 0.5 * width) {
                    sum[w] += zz;
                    cnt[w] += 1;
                }
            }
        }
        t[m] = sfile_cycle(f)[fr];
        zp[m] = sfile_plate(f)[fr];
        for (int w = 0; w <= nw; w++)
            z[m * (nw + 1) + w] = cnt[w] ? sum[w] / cnt[w] : NAN;
        m++;
    }
    free(buf);
    return m;
}

int land_classify(const land_result *a, int w, land_verdict *v)
{
    int64_t nc = a->nc, half = nc / 2; /* second half only: the start is a transient */
    unsigned char *hit = malloc((size_t)nc);
    if (!hit)
        return -1;
    int pl = 0;
    double js[2] = {0, 0};
    int ns[2] = {0, 0};
    for (int64_t c = 0; c < nc; c++) {
        size_t k = (size_t)c * a->nw + w;
        if (pl < (int)sizeof v->pattern - 1)
            v->pattern[pl++] = a->J[k] > 0.5 ? 'P' : '.';
        hit[c] = a->J[k] > 0.5;
        if (c < half)
            continue;
        int par = (int)(((a->cnum[c] % 2) + 2) % 2);
        js[par] += a->J[k];
        ns[par]++;
    }
    v->pattern[pl] = 0;
    v->j_even = ns[0] ? js[0] / ns[0] : NAN;
    v->j_odd = ns[1] ? js[1] / ns[1] : NAN;
    v->period = phase_landing_period(hit + half, a->cnum[half], (int)(nc - half), 3, &v->residue);
    free(hit);
    return 0;
}
