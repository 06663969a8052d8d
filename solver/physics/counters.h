/* counters.h - what a run counts from step to step, saved in every checkpoint: the steps
 * done, the piston's place, the event totals, the next particle id and the solver's
 * failure streak. */
#ifndef MPS_COUNTERS_H
#define MPS_COUNTERS_H

#include <stdint.h>

struct counters {
	long step;                     /* steps done; t = step dt */
	double piston_front, piston_s; /* m: front x and offset since the last refill */
	long escapes_total, collisions_total, refills_total;
	int64_t next_id;               /* id given to the next particle the inflow creates */
	int ppe_bad_streak;            /* consecutive non-converged solves */
};

#endif
