/* summarize.h - statistics of a run's force series, merged into its summary.json.
 *
 * `mpsflow summarize DIR` (and the end of every run with a body) reads DIR/config.ini and
 * DIR/forces.csv (also a run done in pieces through restarts), applies the averaging rule of
 * docs/statistics.md, writes DIR/lift_spectrum.csv (the Welch PSD of Cl over the window) and
 * rewrites DIR/summary.json with the force statistics, keeping its other keys. */
#ifndef MPS_SUMMARIZE_H
#define MPS_SUMMARIZE_H

#include <stdio.h>

#include "base/report.h"
#include "base/status.h"

/* The result goes to out as one line per part (NULL: none); a failure, and a note on the
 * way (a cut last line of forces.csv, a missing means file), to rep (may be NULL). */
enum mps_status summarize_run(const char *dir, FILE *out, struct report *rep) MPS_MUST_CHECK;

#endif
