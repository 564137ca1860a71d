#include "progress.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

struct progress {
    char label[32];
    int active;     /* drawing at all */
    double t0, last;
    int drawn;
};

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

progress *progress_create(const char *label, int quiet)
{
    progress *p = calloc(1, sizeof *p);
    if (!p)
        return NULL;
    snprintf(p->label, sizeof p->label, "%s", label ? label : "");
    p->active = !quiet && isatty(STDERR_FILENO);
    p->t0 = now_s();
    p->last = -1.0;
    return p;
}

void progress_update(progress *p, double fraction, const char *extra)
{
    if (!p || !p->active)
        return;
    double t = now_s();
    if (p->last >= 0.0 && t - p->last < 0.1 && fraction < 1.0)
        return;
    p->last = t;
    if (fraction < 0.0)
        fraction = 0.0;
    if (fraction > 1.0)
        fraction = 1.0;
    enum { W = 30 };
    char bar[W + 1];
    int full = (int)(fraction * W + 0.5);
    for (int i = 0; i < W; i++)
        bar[i] = i < full ? '#' : '.';
    bar[W] = '\0';
    double el = t - p->t0;
    char eta[32] = "";
    if (fraction > 1e-3 && fraction < 1.0) {
        double left = el * (1.0 - fraction) / fraction;
        snprintf(eta, sizeof eta, " %dm%02ds left", (int)(left / 60), (int)left % 60);
    }
    fprintf(stderr, "\r%s [%s] %5.1f%%%s %s\033[K", p->label, bar, 100.0 * fraction, eta,
            extra ? extra : "");
    fflush(stderr);
    p->drawn = 1;
}

void progress_destroy(progress *p)
{
    if (!p)
        return;
    if (p->active && p->drawn)
        fputc('\n', stderr);
    free(p);
}
