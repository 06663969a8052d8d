/* bench.h - `mpsflow bench`: the step timed phase by phase.
 *
 * Builds the sim from the case, or continues from a checkpoint of the same case (a developed
 * wake: at rest the PPE converges in a few iterations and the numbers mean little), runs
 * `warmup` untimed steps and then `steps` timed ones, and prints the mean wall time per step
 * of each phase of sim_step with its share of the step, steps/s, particle-steps/s, PPE
 * iterations, peak memory and threads; the last line is one JSON object (keys in bench.c).
 * Nothing is written to disk: no snapshots, checkpoints, diagnostics or summary. */
#ifndef MPS_BENCH_H
#define MPS_BENCH_H

#include <stdio.h>
#include "case/config.h"
#include "base/report.h"
#include "base/status.h"

struct bench_options {
	const char *restart; /* checkpoint of the same case to start from, or NULL: from rest */
	long steps;          /* timed steps, >= 1 (command line default 50) */
	long warmup;         /* untimed steps before them, >= 0 (command line default 5) */
};

/* The report goes to out; failures (bad checkpoint, numerical failure) are reported
 * through r and returned as their status. */
enum mps_status bench_case(const struct config *cfg, const struct bench_options *o, FILE *out,
			   struct report *r) MPS_MUST_CHECK;

#endif
