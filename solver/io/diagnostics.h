/* diagnostics.h - the per-step series, diagnostics.csv and forces.csv (docs/outputs.md).
 * Appended every step (io/output.h checks each row), flushed at least at every checkpoint,
 * and cut back to the checkpoint's step on restart. */
#ifndef MPS_DIAGNOSTICS_H
#define MPS_DIAGNOSTICS_H

#include <stdio.h>
#include "base/report.h"
#include "physics/sim.h"

/* Open a per-step CSV series (first column: step) for appending. With keep_until_step >= 0
 * the existing file is first cut back to the header and the rows of steps <= keep_until_step
 * (atomically); otherwise it is created anew with the header. Serves diagnostics.csv and
 * forces.csv. */
enum mps_status series_open(const char *path, const char *header, long keep_until_step,
			    FILE **out, struct report *r) MPS_MUST_CHECK;
extern const char diagnostics_header[];
/* One row; a failed write shows in ferror(f) (errno says why). */
void diagnostics_row(FILE *f, const struct sim *s);
/* forces.csv: the header line (with its newline), and one row per step (Cd, Cl and their
 * parts, the total force per unit span); a failed write shows in ferror(f). */
extern const char forces_header[];
void forces_row(FILE *f, long step, double time_s, const struct forces *fo);

#endif
