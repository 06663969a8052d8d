/* debug.h - fault injection for the tests of the failure path: a case key makes a healthy
 * run fail in a known way at a known step (config debug.inject_blowup_step). */
#ifndef MPS_DEBUG_H
#define MPS_DEBUG_H

#include "case/config.h"
#include "physics/particles.h"

/* At step == cfg->inject_blowup_step (> 0), the first fluid particle outside the outlet
 * band gets u = 1e6 U, which the step's failure checks then report as a velocity blow-up. */
void debug_inject(const struct config *cfg, struct particles *p, long step);

#endif
