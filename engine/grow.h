/* grow: enlarge a heap array in place, for every module's scratch and
 * appended arrays (header only; engine/ is the lowest layer, so render/ and
 * analysis/ take it from here).
 *
 * grow() makes an array hold at least n elements: the side view's culling
 * (render/occlude.c) and splatter (render/splat.c) keep their buffers across
 * frames and grow them only when a frame needs more, so a movie allocates
 * once, not per frame. grow_append() makes room for one more element of an
 * array that is appended to (analysis/stat_phase.c's bubble records and
 * rows), doubling its capacity when full, so n appends cost O(n).
 *
 * Both leave *p and *cap unchanged when memory runs out. */
#ifndef GS_GROW_H
#define GS_GROW_H

#include <stdlib.h>

/* Make *p hold at least n elements of `size` bytes (*cap counts elements).
 * Returns 0, or -1 with *p and *cap unchanged when memory runs out. */
static inline int grow(void **p, size_t *cap, size_t n, size_t size)
{
    if (n <= *cap)
        return 0;
    void *q = realloc(*p, n * size);
    if (!q)
        return -1;
    *p = q;
    *cap = n;
    return 0;
}

/* Room for element n of *p, which holds n (<= *cap): when full, the
 * capacity doubles (`first` elements the first time). Returns 0 or -1. */
static inline int grow_append(void **p, size_t *cap, size_t n, size_t first, size_t size)
{
    if (n < *cap)
        return 0;
    return grow(p, cap, *cap ? 2 * *cap : first, size);
}

#endif
