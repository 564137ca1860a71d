/* checkpoint: the engine's exact state in sim.h5, so that `gransim --resume`
 * carries a cut-short run on bit for bit (docs/FORMAT.md, "/checkpoint").
 *
 * What is stored is everything the event loop reads, as it is in memory,
 * not a resynchronised copy: every slot's lazy grain state (its own time,
 * position, velocity, spin, event count, rider flag, TC clock, take-off
 * time), its calendar entry (time, type, partner, the partner's count it
 * was predicted against, cell face), the slot -> label map, the cell lists
 * in their order, the stall guard's windows and per-grain tallies, the
 * counters, the clock and the frame count. The calendar's heap itself is
 * not stored: its order is the total order (time, slot), so any heap built
 * from the same entries pops them in the same order (calendar.c).
 * The RNG is used only to place the grains (sim_create) and the drive is a
 * function of the scene and the time: neither has state to store.
 *
 * Two slots, /checkpoint/slot0 and slot1, of fixed size (contiguous,
 * allocated at creation, overwritten in place): frame k's state (frames =
 * k + 1) goes to slot (k + 1) % 2 before that frame's flush, and the root
 * attribute frames_complete is advanced only after it. The slot that
 * frames_complete names was therefore whole on disk before the count
 * moved to it, and is not written again until the count has moved on: a
 * kill at any moment leaves it intact. Each slot carries its frame count
 * and a 64-bit checksum of its arrays, checked on reading.
 */
#ifndef GS_CHECKPOINT_H
#define GS_CHECKPOINT_H

#include <stddef.h>
#include <stdint.h>

#include <hdf5.h>

#include "sim.h"

typedef struct ckpt ckpt;

/* Create /checkpoint and its two slots in `file` for sim s (n grains, the
 * sim's cell grid, the hash of its scene). NULL with err. */
ckpt *ckpt_create(hid_t file, const sim *s, char *err, size_t errlen);
/* Open the /checkpoint of `file` (a resumed run), checking its version,
 * sizes and scene hash against s. NULL with err; *rc 2 for a file that
 * does not fit (bad input), 1 for a failure. */
ckpt *ckpt_open(hid_t file, const char *path, const sim *s, int *rc, char *err, size_t errlen);
/* Write s (standing at the time of frame frames - 1) to slot frames % 2.
 * The caller flushes. 0, or 1 with err. */
int ckpt_write(ckpt *c, const sim *s, int64_t frames, char *err, size_t errlen);
/* Read slot frames % 2 into s (made by sim_create from the same scene):
 * every value validated; 0, or 2 with one line naming path and dataset. */
int ckpt_read(ckpt *c, const char *path, sim *s, int64_t frames, char *err, size_t errlen);
void ckpt_close(ckpt *c);

/* A bed (engine/bed.h): the state of a sim at the end of settling, as it
 * stands ([run] common_bed = 2: in its settling grid), in /checkpoint with
 * one slot, slot0 (frames = 0), and `hash` (bed_hash: the bed keys only)
 * as its scene_hash. ckpt_write and ckpt_read with frames = 0; the reading
 * also checks that the clock is the end of settling and no frame was
 * made. The file is written whole before it gets its name (outfile), so
 * one slot is enough. */
ckpt *ckpt_create_bed(hid_t file, const sim *s, uint64_t hash, char *err, size_t errlen);
ckpt *ckpt_open_bed(hid_t file, const char *path, const sim *s, uint64_t hash, int *rc, char *err,
                    size_t errlen);

/* FNV-1a of every scene key's value as text (scene_get_text): two scenes
 * with the same hash run the same physics. */
uint64_t ckpt_scene_hash(const scene *sc);

#endif
