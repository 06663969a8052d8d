/* clock.h - wall-clock time for phase timings and progress: one helper for every caller. */
#ifndef MPS_CLOCK_H
#define MPS_CLOCK_H

#include <time.h>

/* Seconds on the monotonic clock (an arbitrary origin: use differences). */
static inline double clock_seconds(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

#endif
