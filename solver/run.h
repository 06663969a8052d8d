/* run.h - a run from start (or checkpoint) to end: the time loop with its outputs, signal
 * handling, progress and summary. */
#ifndef MPS_RUN_H
#define MPS_RUN_H

#include <stdio.h>
#include "case/config.h"
#include "base/report.h"
#include "base/status.h"

struct run_options {
	const char *out_dir;   /* default runs/<case name>, or the restart file's folder */
	const char *restart;   /* checkpoint to continue from, or NULL */
	const char *init_from; /* checkpoint of another resolution to start from (remap.h), or NULL */
	long max_steps;        /* stop after this many steps of this invocation; < 0: no limit */
	int quiet;             /* no progress lines */
	FILE *progress;        /* where progress lines go (main: stderr), or NULL */
	const char *command;   /* the command line, for summary.json */
	const char *fail_write; /* testing aid, "FILE[:N]": make that write fail (io/output.h;
				 * main takes it from MPSFLOW_FAIL_WRITE), or NULL */
};

/* Failures are reported through r (base/report.h) and returned: a failed write of an
 * output is MPS_ERR_SYSTEM; summary.json records the status and the failure's message. */
enum mps_status run_case(const struct config *cfg, const struct run_options *o,
			 struct report *r) MPS_MUST_CHECK;

#endif
