/* progress: a progress bar on stderr for long work (simulation, rendering).
 * Draws a bar when stderr is a terminal; prints nothing otherwise, so logs
 * of batch jobs stay clean. quiet = 1 silences it entirely. */
#ifndef GS_PROGRESS_H
#define GS_PROGRESS_H

typedef struct progress progress;

progress *progress_create(const char *label, int quiet);
/* fraction in [0,1]; extra: short text after the bar (may be NULL).
 * Redraws at most every 0.1 s. */
void progress_update(progress *p, double fraction, const char *extra);
/* Ends the line (on a terminal) and frees. */
void progress_destroy(progress *p);

#endif
