/* check.h - `mpsflow check CASE`: what a run of the case would be, without running it. */
#ifndef MPS_CHECK_H
#define MPS_CHECK_H

#include <stdio.h>

#include "base/report.h"
#include "base/status.h"
#include "case/config.h"

/* Print to out the resolved configuration (as config.ini), the lattice and the snapped
 * extents, the particle counts, the memory estimate, the time step and step count, and
 * the planned outputs. The lattice is built as a run would build it; its failure is
 * reported to rep and returned. */
enum mps_status check_case(const struct config *cfg, FILE *out,
			   struct report *rep) MPS_MUST_CHECK;

#endif
