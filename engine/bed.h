/* bed: a settled bed in a file of its own, for `gransim --save-bed` and
 * `gransim --bed` (docs/FORMAT.md, "Bed files"; docs/SWEEP.md, "Beds").
 *
 * With [run] common_bed = 2 the engine's whole state at the end of
 * settling (sim_settle) depends on the scene's bed keys alone: every key
 * but the drive's Gamma and protocol, the run's length, the invariant
 * checker's period, the hard-sphere keys and [output] (bed_key). bed_save
 * writes that state with engine/checkpoint's writer (one slot) and the bed
 * keys' values; bed_load reads it into a sim made by sim_create from a
 * scene with the same bed keys, which then runs its drive bit for bit as if
 * it had settled itself (sim_run starts the drive: sim_begin_drive).
 *
 * The file is written under PATH.<pid>-<k>.part and gets its name only when
 * whole (engine/outfile): a bed killed half-way is never taken for one.
 * Nothing in a bed file is trusted: the root attributes and the keys are
 * checked for type and size before they are read, each bed key's value
 * against the scene's, then the checkpoint's types, shapes, checksum and
 * values (checkpoint.c), and the state restored must pass sim_check (no
 * overlap, every grain in the box, above the plate and in its cell). Each
 * refusal is one line naming the file, exit code 2.
 */
#ifndef GS_BED_H
#define GS_BED_H

#include <stddef.h>
#include <stdint.h>

#include "scene.h"
#include "sim.h"

/* 1 when section.key determines the settled bed (see above). */
int bed_key(const char *section, const char *key);
/* The bed keys' values as "section.key=value" lines, in the key table's
 * order, into out (at most outlen bytes, NUL-terminated); their length. */
size_t bed_keys_text(const scene *sc, char *out, size_t outlen);
/* FNV-1a of bed_keys_text: the bed's scene_hash (checkpoint.h). */
uint64_t bed_hash(const scene *sc);

/* Can sc have a bed? 0, or 2 with a line naming the key: [run] common_bed
 * must be 2, and a hardsphere scene (no plate, no settling) has none. `what`
 * (e.g. "--save-bed") starts the line. */
int bed_allowed(const scene *sc, const char *what, char *err, size_t errlen);

/* Write s, settled (sim_settle) from scene sc, to PATH (refused if it
 * exists, unless force; engine/outfile.h). 0, 2 (refused) or 1, with err. */
int bed_save(const char *path, int force, const sim *s, const scene *sc, char *err, size_t errlen);
/* Read the bed PATH into s, just made by sim_create(sc). 0; 2 when PATH is
 * not a bed of this gransim for sc's bed keys, or fails a check (one line
 * naming PATH and, for a key, the bed's value and the scene's); 1 for a
 * failure of the system. */
int bed_load(const char *path, sim *s, const scene *sc, char *err, size_t errlen);

#endif
