#include "calendar.h"

#include <math.h>
#include <stdlib.h>

struct cal {
    size_t n;
    double *t;   /* event time of grain i */
    int *heap;   /* heap[k] = grain */
    int *pos;    /* pos[i] = k */
};

static inline int earlier(const cal *c, int a, int b)
{
    return c->t[a] < c->t[b] || (c->t[a] == c->t[b] && a < b);
}

cal *cal_create(size_t n)
{
    cal *c = calloc(1, sizeof *c);
    if (!c)
        return NULL;
    c->n = n;
    c->t = malloc(n * sizeof *c->t);
    c->heap = malloc(n * sizeof *c->heap);
    c->pos = malloc(n * sizeof *c->pos);
    if (!c->t || !c->heap || !c->pos) {
        cal_destroy(c);
        return NULL;
    }
    for (size_t i = 0; i < n; i++) {
        c->t[i] = HUGE_VAL;
        c->heap[i] = (int)i;
        c->pos[i] = (int)i;
    }
    return c;
}

void cal_destroy(cal *c)
{
    if (!c)
        return;
    free(c->t);
    free(c->heap);
    free(c->pos);
    free(c);
}

static void sift_up(cal *c, size_t k)
{
    int i = c->heap[k];
    while (k > 0) {
        size_t p = (k - 1) / 2;
        int j = c->heap[p];
        if (!earlier(c, i, j))
            break;
        c->heap[k] = j;
        c->pos[j] = (int)k;
        k = p;
    }
    c->heap[k] = i;
    c->pos[i] = (int)k;
}

static void sift_down(cal *c, size_t k)
{
    int i = c->heap[k];
    for (;;) {
        size_t l = 2 * k + 1;
        if (l >= c->n)
            break;
        size_t m = l;
        if (l + 1 < c->n && earlier(c, c->heap[l + 1], c->heap[l]))
            m = l + 1;
        int j = c->heap[m];
        if (!earlier(c, j, i))
            break;
        c->heap[k] = j;
        c->pos[j] = (int)k;
        k = m;
    }
    c->heap[k] = i;
    c->pos[i] = (int)k;
}

void cal_set(cal *c, int i, double t)
{
    double old = c->t[i];
    c->t[i] = t;
    if (t < old)
        sift_up(c, (size_t)c->pos[i]);
    else
        sift_down(c, (size_t)c->pos[i]);
}

double cal_time(const cal *c, int i) { return c->t[i]; }
int cal_top(const cal *c) { return c->heap[0]; }
double cal_top_time(const cal *c) { return c->t[c->heap[0]]; }

int cal_check(const cal *c)
{
    for (size_t k = 0; k < c->n; k++) {
        if (c->pos[c->heap[k]] != (int)k)
            return 1;
        if (k > 0 && earlier(c, c->heap[k], c->heap[(k - 1) / 2]))
            return 1;
    }
    return 0;
}
