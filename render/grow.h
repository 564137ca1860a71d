/* grow: enlarge a scratch array that is reused from frame to frame.
 *
 * The side view's culling (occlude.c) and splatter (splat.c) keep their
 * buffers across frames and grow them only when a frame needs more, so a
 * movie allocates once, not per frame. */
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

#endif
