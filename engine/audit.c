/* audit: how far the state is from the hard-sphere invariants, as numbers
 * (sim_audit in sim.h), for the soak benchmark (tests/bench/soak.c).
 *
 * sim_check() answers yes or no at its tolerance (1e-9 sigma); a long run
 * also wants the margin it kept: the deepest pair overlap and the farthest
 * excursion out of the domain seen. Both are measured at the current time
 * from each grain's lazy state (pos_at), over the same neighbour cells the
 * event loop scans, so a pair the loop could miss is a pair this sees.
 * Read-only: it changes nothing the run depends on. Here too the other
 * read-only looks at the state: sim_check, sim_state and sim_energy.
 */
#include <math.h>
#include <stdio.h>

#include "collide.h"
#include "sim_impl.h"

double sim_deepest_overlap(const sim *s, size_t i, const double r[3], int *partner)
{
    double worst = -HUGE_VAL;
    int who = -1;
    grid_nb nb[27];
    int nn = grid_neighbours(s->gr, s->gr->cell[i], nb);
    for (int k = 0; k < nn; k++)
        for (int j = s->gr->head[nb[k].cell]; j >= 0; j = s->gr->next[j]) {
            if (j <= (int)i)
                continue;
            double rj[3], vj[3];
            pos_at(s, &s->p[j], s->now, rj, vj);
            double dr[3] = {r[0] - rj[0], r[1] - rj[1], r[2] - rj[2]};
            min_image(s, dr);
            double d = sqrt(dr[0] * dr[0] + dr[1] * dr[1] + dr[2] * dr[2]);
            if (SIGMA - d > worst) {
                worst = SIGMA - d;
                who = j;
            }
        }
    if (partner)
        *partner = who;
    return worst;
}

/* How far grain i at r is out of the domain: below the plate, beyond the
 * side wall, outside the periodic box [0, L) (a hair of rounding allowed
 * at L itself by the caller's tolerance); negative inside. */
static double outside_of(const sim *s, const double r[3])
{
    double out = -HUGE_VAL;
    if (s->has_plate)
        out = fmax(out, drive_z(s->dr, s->now) + COL_RADIUS - r[2]);
    if (s->cylinder)
        out = fmax(out, hypot(r[0], r[1]) - s->Rc);
    for (int d = 0; d < 3; d++)
        if (s->L[d] > 0.0)
            out = fmax(out, fmax(-r[d], r[d] - s->L[d]));
    return out;
}

void sim_audit(const sim *s, double *overlap, double *outside)
{
    double ov = -HUGE_VAL, out = -HUGE_VAL;
    for (size_t i = 0; i < s->n; i++) {
        double r[3], v[3];
        pos_at(s, &s->p[i], s->now, r, v);
        ov = fmax(ov, sim_deepest_overlap(s, i, r, NULL));
        out = fmax(out, outside_of(s, r));
    }
    *overlap = ov;
    *outside = out;
}

int sim_check(sim *s, char *err, size_t errlen)
{
    const double tol = 1e-9;
    if (cal_check(s->cal)) {
        snprintf(err, errlen, "invariant: calendar heap order broken at t = %.17g", s->now);
        return 1;
    }
    for (size_t i = 0; i < s->n; i++) {
        double r[3], v[3];
        const grain *q = &s->p[i];
        pos_at(s, q, s->now, r, v);
        if (!(cal_time(s->cal, (int)i) >= s->now)) {
            snprintf(err, errlen, "invariant: grain %zu has an event in the past (%.17g < %.17g)",
                     i, cal_time(s->cal, (int)i), s->now);
            return 1;
        }
        for (int d = 0; d < 3; d++)
            if (!isfinite(r[d]) || !isfinite(v[d])) {
                snprintf(err, errlen, "invariant: grain %zu has a non-finite state", i);
                return 1;
            }
        if (s->has_plate && r[2] < drive_z(s->dr, s->now) + A_RAD - tol) {
            snprintf(err, errlen, "invariant: grain %zu is %.3g below the plate at t = %.17g", i,
                     drive_z(s->dr, s->now) + A_RAD - r[2], s->now);
            return 1;
        }
        if (s->cylinder && hypot(r[0], r[1]) > s->Rc + tol) {
            snprintf(err, errlen, "invariant: grain %zu is outside the side wall by %.3g", i,
                     hypot(r[0], r[1]) - s->Rc);
            return 1;
        }
        int c[3];
        grid_coords(s->gr, s->gr->cell[i], c);
        for (int d = 0; d < 3; d++) {
            double lo, hi;
            grid_bounds(s->gr, c[d], d, &lo, &hi);
            if (r[d] < lo - tol || r[d] > hi + tol) {
                snprintf(err, errlen,
                         "invariant: grain %zu at %g is outside its cell [%g, %g] "
                         "along axis %d",
                         i, r[d], lo, hi, d);
                return 1;
            }
        }
        int j;
        double ov = sim_deepest_overlap(s, i, r, &j);
        if (ov > tol) {
            snprintf(err, errlen, "invariant: grains %zu and %d overlap by %.3g sigma at t = %.17g",
                     i, j, ov, s->now);
            return 1;
        }
    }
    return 0;
}

void sim_state(const sim *s, double *pos, double *vel, double *angvel)
{
    for (size_t i = 0; i < s->n; i++) {
        double r[3], v[3];
        pos_at(s, &s->p[i], s->now, r, v);
        size_t o = 3 * (size_t)s->id[i];
        for (int d = 0; d < 3; d++) {
            if (pos)
                pos[o + d] = r[d];
            if (vel)
                vel[o + d] = v[d];
            if (angvel)
                angvel[o + d] = s->cold[i].w[d];
        }
    }
}

void sim_energy(const sim *s, double *kin, double *rot, double *pot)
{
    double k = 0, w = 0, u = 0;
    for (size_t i = 0; i < s->n; i++) {
        double r[3], v[3];
        pos_at(s, &s->p[i], s->now, r, v);
        k += 0.5 * COL_MASS * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        const double *om = s->cold[i].w;
        w += 0.5 * COL_INERTIA * (om[0] * om[0] + om[1] * om[1] + om[2] * om[2]);
        u += COL_MASS * s->g * r[2];
    }
    *kin = k;
    *rot = w;
    *pot = u;
}
