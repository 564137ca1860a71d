#include "calendar.h"

#include <math.h>
#include <stdlib.h>

/* Heap entries carry their time, so sifting reads one contiguous array. */
typedef struct entry {
    double t;
    int i;
} entry;

struct cal {
    size_t n;
    entry *heap;
    int *pos;    /* pos[i] = heap slot of grain i */
};

static inline int earlier(const entry *a, const entry *b)
{
    return a->t < b->t || (a->t == b->t && a->i < b->i);
}

cal *cal_create(size_t n)
{
    cal *c = calloc(1, sizeof *c);
    if (!c)
        return NULL;
    c->n = n;
    c->heap = malloc(n * sizeof *c->heap);
    c->pos = malloc(n * sizeof *c->pos);
    if (!c->heap || !c->pos) {
        cal_destroy(c);
        return NULL;
    }
    for (size_t i = 0; i < n; i++) {
        c->heap[i] = (entry){HUGE_VAL, (int)i};
        c->pos[i] = (int)i;
    }
    return c;
}

void cal_destroy(cal *c)
{
    if (!c)
        return;
    free(c->heap);
    free(c->pos);
    free(c);
}

static void sift_up(cal *c, size_t k)
{
    entry e = c->heap[k];
    while (k > 0) {
        size_t p = (k - 1) / 2;
        if (!earlier(&e, &c->heap[p]))
            break;
        c->heap[k] = c->heap[p];
        c->pos[c->heap[k].i] = (int)k;
        k = p;
    }
    c->heap[k] = e;
    c->pos[e.i] = (int)k;
}

static void sift_down(cal *c, size_t k)
{
    entry e = c->heap[k];
    for (;;) {
        size_t l = 2 * k + 1;
        if (l >= c->n)
            break;
        size_t m = l;
        if (l + 1 < c->n && earlier(&c->heap[l + 1], &c->heap[l]))
            m = l + 1;
        if (!earlier(&c->heap[m], &e))
            break;
        c->heap[k] = c->heap[m];
        c->pos[c->heap[k].i] = (int)k;
        k = m;
    }
    c->heap[k] = e;
    c->pos[e.i] = (int)k;
}

void cal_set(cal *c, int i, double t)
{
    size_t k = (size_t)c->pos[i];
    double old = c->heap[k].t;
    c->heap[k].t = t;
    if (t < old)
        sift_up(c, k);
    else
        sift_down(c, k);
}

void cal_rebuild(cal *c, const double *t)
{
    for (size_t i = 0; i < c->n; i++)
        c->heap[i] = (entry){t[i], (int)i};
    for (size_t k = c->n / 2; k-- > 0;)
        sift_down(c, k);
    for (size_t k = 0; k < c->n; k++)
        c->pos[c->heap[k].i] = (int)k;
}

double cal_time(const cal *c, int i) { return c->heap[c->pos[i]].t; }
int cal_top(const cal *c) { return c->heap[0].i; }
double cal_top_time(const cal *c) { return c->heap[0].t; }

int cal_check(const cal *c)
{
    for (size_t k = 0; k < c->n; k++) {
        if (c->pos[c->heap[k].i] != (int)k)
            return 1;
        if (k > 0 && earlier(&c->heap[k], &c->heap[(k - 1) / 2]))
            return 1;
    }
    return 0;
}
