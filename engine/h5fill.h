/* h5fill: how an empty cell of a stored view field looks in sim.h5
 * (docs/FORMAT.md, "View fields"). In memory an empty cell is NaN; fields
 * written with [output] field_digits >= 0 go through HDF5's scale-offset
 * filter, which keeps the dataset's fill value exactly but cannot carry NaN,
 * so they store H5FILL_EMPTY there. The store writes it (engine/h5store) and
 * the reader maps it back (engine/h5read): one definition for both.
 */
#ifndef GS_H5FILL_H
#define GS_H5FILL_H

#include <math.h>
#include <stddef.h>

#define H5FILL_EMPTY (-1e30f)

/* Empty cells of a frame read back (H5FILL_EMPTY) become NaN again. */
static inline void h5fill_to_nan(float *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (v[i] == H5FILL_EMPTY)
            v[i] = NAN;
}

#endif
