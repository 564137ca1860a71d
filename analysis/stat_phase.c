/* stat_phase: local phase, kinks, bubbles and their tracking (see stat_phase.h). */
#include "stat_phase.h"

#include "grow.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct record { /* one bubble over its life */
    int id;
    int64_t first, last;
    double max_area;
    int at_start, split;
} record;

struct phase_tracker {
    int nx, ny, periodic;
    double dx, dy, min_area;
    int64_t ncycles, first_cycle, last_cycle;
    int background, flips;
    double kink_sum;
    size_t valid; /* cells holding the layer (not NaN) in the first cycle */
    int *label;   /* component per cell (0: none) */
    int *stack;
    int *cur_idx, *prev_idx; /* per cell: 1-based index into cur/prev bubble lists */
    int *prev_rec;           /* record index per prev bubble */
    int nprev;
    record *rec;
    size_t nrec, caprec;
    phase_row *rows;
    size_t nrows, caprows;
};

void phase_stagger(const double *hp, const double *h, const double *hn, size_t n, int64_t c,
                   double *s)
{
    double sg = (c % 2 == 0) ? 1.0 : -1.0;
    for (size_t i = 0; i < n; i++)
        s[i] = sg * (h[i] - 0.5 * (hp[i] + hn[i])); /* NaN propagates */
}

/* Separable box mean; a NaN cell stays NaN and does not contribute. */
int phase_smooth(double *s, int nx, int ny, int rx, int ry, int periodic)
{
    size_t n = (size_t)nx * ny;
    double *tmp = malloc(n * sizeof *tmp);
    if (!tmp)
        return -1;
    for (int pass = 0; pass < 2; pass++) {
        int r = pass == 0 ? rx : ry;
        if (r <= 0)
            continue;
        memcpy(tmp, s, n * sizeof *tmp);
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++) {
                size_t c = (size_t)j * nx + i;
                if (isnan(tmp[c]))
                    continue;
                double sum = 0;
                int cnt = 0;
                for (int d = -r; d <= r; d++) {
                    int ii = i, jj = j;
                    if (pass == 0)
                        ii += d;
                    else
                        jj += d;
                    int len = pass == 0 ? nx : ny;
                    int *q = pass == 0 ? &ii : &jj;
                    if (*q < 0 || *q >= len) {
                        if (!periodic)
                            continue;
                        *q = (*q % len + len) % len;
                    }
                    double v = tmp[(size_t)jj * nx + ii];
                    if (!isnan(v)) {
                        sum += v;
                        cnt++;
                    }
                }
                s[c] = sum / cnt;
            }
    }
    free(tmp);
    return 0;
}

int phase_kinks_1d(const double *s, int nx, double dx, double *xk, int cap)
{
    int m = 0;
    for (int i = 0; i < nx; i++) {
        double a = s[i], b = s[(i + 1) % nx];
        if (isnan(a) || isnan(b) || (a > 0) == (b > 0))
            continue;
        /* Linear zero between the centres (i+1/2) dx and (i+3/2) dx. */
        double f = a / (a - b);
        double x = (i + 0.5 + f) * dx;
        if (x >= nx * dx)
            x -= nx * dx;
        if (m < cap)
            xk[m] = x;
        m++;
    }
    return m;
}

static int sgn(double v) { return isnan(v) ? 0 : (v > 0 ? 1 : -1); }

double phase_kink_length(const double *s, int nx, int ny, double dx, double dy, int periodic)
{
    double len = 0;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            int a = sgn(s[(size_t)j * nx + i]);
            if (!a)
                continue;
            if (i + 1 < nx || periodic) {
                int b = sgn(s[(size_t)j * nx + (i + 1) % nx]);
                if (b && b != a)
                    len += dy;
            }
            if (ny > 1 && (j + 1 < ny || periodic)) {
                int b = sgn(s[(size_t)((j + 1) % ny) * nx + i]);
                if (b && b != a)
                    len += dx;
            }
        }
    return len;
}

int phase_tracker_create(int nx, int ny, double dx, double dy, int periodic, double min_area,
                         phase_tracker **out, char *err, size_t errlen)
{
    *out = NULL;
    if (nx < 2 || ny < 1 || !(dx > 0) || !(dy > 0)) {
        snprintf(err, errlen, "phase: grid %d x %d of %g x %g invalid", nx, ny, dx, dy);
        return -1;
    }
    phase_tracker *t = calloc(1, sizeof *t);
    size_t n = (size_t)nx * ny;
    if (t) {
        t->label = calloc(n, sizeof(int));
        t->stack = malloc(n * sizeof(int));
        t->cur_idx = calloc(n, sizeof(int));
        t->prev_idx = calloc(n, sizeof(int));
        t->prev_rec = malloc((n + 1) * sizeof(int));
    }
    if (!t || !t->label || !t->stack || !t->cur_idx || !t->prev_idx || !t->prev_rec) {
        snprintf(err, errlen, "phase: out of memory (%d x %d)", nx, ny);
        phase_tracker_destroy(t);
        return -1;
    }
    t->nx = nx;
    t->ny = ny;
    t->dx = dx;
    t->dy = dy;
    t->periodic = periodic;
    t->min_area = min_area;
    *out = t;
    return 0;
}

void phase_tracker_destroy(phase_tracker *t)
{
    if (!t)
        return;
    free(t->label);
    free(t->stack);
    free(t->cur_idx);
    free(t->prev_idx);
    free(t->prev_rec);
    free(t->rec);
    free(t->rows);
    free(t);
}

typedef struct comp {
    int sign;
    int cells;
    double sx, cx, sy, cy; /* sums of cos/sin of the angle for periodic centroids */
    double si, sj;         /* sums of cell indices for non-periodic centroids */
} comp;

/* 4-connected components of equal sign; returns count, fills t->label and comps. */
static int label_components(phase_tracker *t, const double *s, comp **out)
{
    int nx = t->nx, ny = t->ny;
    size_t n = (size_t)nx * ny;
    memset(t->label, 0, n * sizeof(int));
    int ncomp = 0;
    size_t cap = 0;
    comp *cs = NULL;
    if (grow_append((void **)&cs, &cap, 0, 16, sizeof *cs))
        return -1;
    for (size_t c0 = 0; c0 < n; c0++) {
        int sg = sgn(s[c0]);
        if (!sg || t->label[c0])
            continue;
        if (grow_append((void **)&cs, &cap, (size_t)ncomp, 16, sizeof *cs)) {
            free(cs);
            return -1;
        }
        comp *k = &cs[ncomp++];
        memset(k, 0, sizeof *k);
        k->sign = sg;
        int top = 0;
        t->stack[top++] = (int)c0;
        t->label[c0] = ncomp;
        while (top) {
            int c = t->stack[--top];
            int i = c % nx, j = c / nx;
            k->cells++;
            double ax = 2 * M_PI * (i + 0.5) / nx, ay = 2 * M_PI * (j + 0.5) / ny;
            k->cx += cos(ax);
            k->sx += sin(ax);
            k->cy += cos(ay);
            k->sy += sin(ay);
            k->si += i + 0.5;
            k->sj += j + 0.5;
            int nb[4][2] = {{i - 1, j}, {i + 1, j}, {i, j - 1}, {i, j + 1}};
            for (int q = 0; q < 4; q++) {
                int ii = nb[q][0], jj = nb[q][1];
                if (ii < 0 || ii >= nx || jj < 0 || jj >= ny) {
                    if (!t->periodic)
                        continue;
                    ii = (ii + nx) % nx;
                    jj = (jj + ny) % ny;
                }
                size_t d = (size_t)jj * nx + ii;
                if (t->label[d] || sgn(s[d]) != sg)
                    continue;
                t->label[d] = ncomp;
                t->stack[top++] = (int)d;
            }
        }
    }
    *out = cs;
    return ncomp;
}

/* Centroid along one axis: circular mean on a periodic axis (a bubble across
 * the seam has its centroid near the seam, not mid-box), plain mean otherwise. */
static double axis_mean(const phase_tracker *t, double c, double s, double sum, int cells,
                        double len, double step)
{
    if (!t->periodic)
        return sum / cells * step;
    double a = atan2(s, c);
    if (a < 0)
        a += 2 * M_PI;
    return a / (2 * M_PI) * len; /* angle 2 pi (i + 1/2)/n is cell i's centre */
}

static int push_record(phase_tracker *t, int64_t cycle, int at_start, int split)
{
    if (grow_append((void **)&t->rec, &t->caprec, t->nrec, 64, sizeof *t->rec))
        return -1;
    record *r = &t->rec[t->nrec];
    r->id = (int)t->nrec + 1;
    r->first = r->last = cycle;
    r->max_area = 0;
    r->at_start = at_start;
    r->split = split;
    return (int)t->nrec++;
}

static int push_row(phase_tracker *t, phase_row row)
{
    if (grow_append((void **)&t->rows, &t->caprows, t->nrows, 256, sizeof *t->rows))
        return -1;
    t->rows[t->nrows++] = row;
    return 0;
}

int phase_tracker_add(phase_tracker *t, int64_t cycle, const double *s)
{
    comp *cs = NULL;
    int nc = label_components(t, s, &cs);
    if (nc < 0)
        return -1;
    size_t n = (size_t)t->nx * t->ny;
    double cell = t->dx * t->dy;
    /* Background: the sign of the largest region. */
    int big = -1;
    for (int k = 0; k < nc; k++)
        if (big < 0 || cs[k].cells > cs[big].cells)
            big = k;
    int bg = big >= 0 ? cs[big].sign : 1;
    if (t->ncycles > 0 && bg != t->background)
        t->flips++;
    t->background = bg;
    /* Bubbles of this cycle: index per component (1-based), 0 for none. */
    int *bidx = calloc((size_t)nc + 1, sizeof(int));
    int *brec = calloc((size_t)nc + 1, sizeof(int));
    int *ov = calloc((size_t)t->nprev + 1, sizeof(int));
    int *taken = calloc((size_t)t->nprev + 1, sizeof(int));
    int rc = -1;
    if (!bidx || !brec || !ov || !taken)
        goto done;
    int nb = 0;
    for (int k = 0; k < nc; k++)
        if (cs[k].sign != bg && cs[k].cells * cell >= t->min_area)
            bidx[k + 1] = ++nb;
    for (size_t c = 0; c < n; c++)
        t->cur_idx[c] = t->label[c] ? bidx[t->label[c]] : 0;
    /* Match each bubble to the earlier bubble it overlaps most (Jaccard-free: the
     * cells move by less than a bubble's size per cycle, so overlap is enough). */
    for (int k = 0; k < nc; k++) {
        int b = bidx[k + 1];
        if (!b)
            continue;
        memset(ov, 0, ((size_t)t->nprev + 1) * sizeof(int));
        for (size_t c = 0; c < n; c++)
            if (t->cur_idx[c] == b && t->prev_idx[c])
                ov[t->prev_idx[c]]++;
        int best = 0;
        for (int p = 1; p <= t->nprev; p++)
            if (ov[p] > (best ? ov[best] : 0))
                best = p;
        int r;
        if (best && !taken[best]) {
            taken[best] = 1;
            r = t->prev_rec[best];
        } else {
            r = push_record(t, cycle, t->ncycles == 0, best != 0);
            if (r < 0)
                goto done;
        }
        brec[b] = r;
        record *R = &t->rec[r];
        R->last = cycle;
        double area = cs[k].cells * cell;
        if (area > R->max_area)
            R->max_area = area;
        phase_row row = {
            cycle, R->id, area,
            axis_mean(t, cs[k].cx, cs[k].sx, cs[k].si, cs[k].cells, t->nx * t->dx, t->dx),
            axis_mean(t, cs[k].cy, cs[k].sy, cs[k].sj, cs[k].cells, t->ny * t->dy, t->dy)};
        if (push_row(t, row))
            goto done;
    }
    memcpy(t->prev_idx, t->cur_idx, n * sizeof(int));
    t->nprev = nb;
    for (int b = 1; b <= nb; b++)
        t->prev_rec[b] = brec[b];
    t->kink_sum += phase_kink_length(s, t->nx, t->ny, t->dx, t->dy, t->periodic);
    if (t->ncycles == 0) {
        t->first_cycle = cycle;
        for (size_t c = 0; c < n; c++)
            t->valid += !isnan(s[c]);
    }
    t->last_cycle = cycle;
    t->ncycles++;
    rc = 0;
done:
    free(cs);
    free(bidx);
    free(brec);
    free(ov);
    free(taken);
    return rc;
}

const phase_row *phase_tracker_rows(const phase_tracker *t, size_t *n)
{
    *n = t->nrows;
    return t->rows;
}

int phase_tracker_background(const phase_tracker *t) { return t->background; }

void phase_tracker_census(const phase_tracker *t, phase_census *c)
{
    memset(c, 0, sizeof *c);
    c->cycles = t->ncycles;
    c->box_area = (double)t->valid * t->dx * t->dy;
    c->bubbles = (int)t->nrec;
    c->flips = t->flips;
    double life = 0, area = 0;
    for (size_t i = 0; i < t->nrec; i++) {
        const record *r = &t->rec[i];
        area += r->max_area;
        if (r->at_start)
            c->at_start++;
        else if (r->split)
            c->splits++;
        else
            c->nucleations++;
        /* Completed: seen born and seen gone (not alive in the last cycle). */
        if (!r->at_start && r->last < t->last_cycle) {
            c->completed++;
            life += (double)(r->last - r->first + 1);
        }
    }
    c->rate = t->ncycles > 1 && c->box_area > 0
                  ? c->nucleations / (double)(t->ncycles - 1) / c->box_area
                  : NAN;
    c->mean_life = c->completed ? life / c->completed : NAN;
    c->mean_max_area = t->nrec ? area / t->nrec : NAN;
    c->mean_kink_length = t->ncycles ? t->kink_sum / t->ncycles : NAN;
}

int phase_landing_period(const unsigned char *pushed, int64_t cycle0, int n, int pmax, int *residue)
{
    *residue = 0;
    for (int p = 1; p <= pmax; p++) {
        if (n < 2 * p)
            return 0;
        for (int r = 0; r < p; r++) {
            int in = 0, in_pushed = 0, out_pushed = 0;
            for (int k = 0; k < n; k++) {
                int64_t c = cycle0 + k;
                int on = (int)(((c % p) + p) % p) == r;
                in += on;
                in_pushed += on && pushed[k];
                out_pushed += !on && pushed[k];
            }
            if (in_pushed >= in - 1 && out_pushed <= 1) {
                *residue = r;
                return p;
            }
        }
    }
    return 0;
}

void phase_period3(const double *const h[6], int64_t cycle0, size_t n, double *frac, int *res)
{
    for (size_t i = 0; i < n; i++) {
        double v[6];
        int bad = 0;
        for (int j = 0; j < 6; j++) {
            v[j] = h[j][i];
            bad |= isnan(v[j]);
        }
        if (bad) {
            frac[i] = NAN;
            res[i] = -1;
            continue;
        }
        double tot = 0, p3 = 0;
        for (int k = 1; k < 6; k++) {
            double re = 0, im = 0;
            for (int j = 0; j < 6; j++) {
                re += v[j] * cos(2 * M_PI * k * j / 6.0);
                im -= v[j] * sin(2 * M_PI * k * j / 6.0);
            }
            double p = re * re + im * im;
            tot += p;
            if (k == 2 || k == 4)
                p3 += p;
        }
        /* Relative floor: a motionless cell (all samples equal within
         * rounding) has no period. */
        double scale = fabs(v[0]) + 1.0;
        frac[i] = tot > 1e-24 * scale * scale ? p3 / tot : 0.0;
        double best = HUGE_VAL;
        int br = 0;
        for (int r = 0; r < 3; r++) {
            /* samples j with (cycle0 + j) mod 3 == r: j = r' and r' + 3 */
            int j0 = (int)(((r - cycle0) % 3 + 3) % 3);
            double m = 0.5 * (v[j0] + v[j0 + 3]);
            if (m < best) {
                best = m;
                br = r;
            }
        }
        res[i] = br;
    }
}

void phase_period3_count(const double *frac, const int *res, int nx, int ny, double dx, double dy,
                         int periodic, phase_p3_count *out)
{
    memset(out, 0, sizeof *out);
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            size_t c = (size_t)j * nx + i;
            if (isnan(frac[c]))
                continue;
            out->layer++;
            if (!(frac[c] >= 0.5))
                continue;
            out->cls[res[c]]++;
            /* edges to the right and up, each counted once */
            int ir = i + 1 < nx ? i + 1 : (periodic ? 0 : -1);
            int ju = j + 1 < ny ? j + 1 : (periodic && ny > 1 ? 0 : -1);
            if (ir >= 0) {
                size_t d = (size_t)j * nx + ir;
                if (frac[d] >= 0.5 && res[d] != res[c])
                    out->kink += dy;
            }
            if (ju >= 0 && ju != j) {
                size_t d = (size_t)ju * nx + i;
                if (frac[d] >= 0.5 && res[d] != res[c])
                    out->kink += dx;
            }
        }
}

/* Least-squares line y = a + b x from the sums of n points; r^2 = 0 when y
 * does not vary (a constant fits exactly but explains nothing). */
static void fit_line(double n, double sx, double sxx, double sy, double syy, double sxy,
                     double *slope, double *r2)
{
    double vx = n * sxx - sx * sx, vy = n * syy - sy * sy, cxy = n * sxy - sx * sy;
    *slope = vx > 0 ? cxy / vx : NAN;
    *r2 = vx > 0 && vy > 0 ? cxy * cxy / (vx * vy) : 0.0;
}

int phase_shrink_fit(const phase_row *rows, size_t n, int min_rows, phase_shrink *out, size_t cap)
{
    if (min_rows < 3)
        min_rows = 3;
    int maxid = 0;
    for (size_t i = 0; i < n; i++)
        if (rows[i].id > maxid)
            maxid = rows[i].id;
    /* Per id: count, sums of c, c^2, A, A^2, cA, R, R^2, cR (c relative to
     * the bubble's first cycle, for conditioning). */
    enum { N, SC, SCC, SA, SAA, SCA, SR, SRR, SCR, NS };
    double *sum = calloc((size_t)(maxid + 1) * NS, sizeof *sum);
    phase_shrink *b = calloc((size_t)maxid + 1, sizeof *b);
    if (!sum || !b) {
        free(sum);
        free(b);
        return -1;
    }
    for (size_t i = 0; i < n; i++) {
        const phase_row *r = &rows[i];
        if (r->id < 1)
            continue;
        phase_shrink *q = &b[r->id];
        double *s = sum + (size_t)r->id * NS;
        if (!q->n) {
            q->id = r->id;
            q->first = r->cycle;
            q->a_first = r->area;
        }
        q->n++;
        q->last = r->cycle;
        q->a_last = r->area;
        double c = (double)(r->cycle - q->first), a = r->area, rad = sqrt(r->area / M_PI);
        s[N] += 1;
        s[SC] += c;
        s[SCC] += c * c;
        s[SA] += a;
        s[SAA] += a * a;
        s[SCA] += c * a;
        s[SR] += rad;
        s[SRR] += rad * rad;
        s[SCR] += c * rad;
    }
    size_t k = 0;
    for (int id = 1; id <= maxid && k < cap; id++) {
        phase_shrink *q = &b[id];
        if (q->n < min_rows)
            continue;
        const double *s = sum + (size_t)id * NS;
        fit_line(s[N], s[SC], s[SCC], s[SA], s[SAA], s[SCA], &q->area_slope, &q->area_r2);
        fit_line(s[N], s[SC], s[SCC], s[SR], s[SRR], s[SCR], &q->radius_slope, &q->radius_r2);
        out[k++] = *q;
    }
    free(sum);
    free(b);
    return (int)k;
}
