/* diagnostics.h - the per-step diagnostics series, diagnostics.csv (docs/outputs.md).
 * Appended every step, flushed at least at every checkpoint, and cut back to the
 * checkpoint's step on restart. */
#ifndef MPS_DIAGNOSTICS_H
#define MPS_DIAGNOSTICS_H

#include <stdio.h>
#include "sim.h"

/* Open for appending. With keep_until_step >= 0 the existing file is first cut back to the
 * header and the rows of steps <= keep_until_step (atomically); otherwise it is created anew. */
enum mps_status diagnostics_open(const char *path, long keep_until_step, FILE **out) MPS_MUST_CHECK;
void diagnostics_row(FILE *f, const struct sim *s);

#endif
