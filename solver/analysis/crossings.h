/* crossings.h - up-crossings of a sampled signal and the period and frequency they
 * give (docs/statistics.md, "Building blocks"). Pure: plain arrays in, results out. */
#ifndef MPS_CROSSINGS_H
#define MPS_CROSSINGS_H

#include <stddef.h>

#include "base/status.h"

/* Up-crossings of level by x(t): an up-crossing is the first i with x[i] < level <= x[i+1]
 * after x has been below level - hysteresis (hysteresis = 0: every up-crossing), its time
 * interpolated linearly between t[i] and t[i+1]. Writes at most cap times to tc; returns the
 * number found (which may exceed cap). */
size_t stats_upcrossings(const double *t, const double *x, size_t n, double level,
			 double hysteresis, double *tc, size_t cap);

struct stats_crossings {
	size_t n_periods;   /* full periods between the first and the last up-crossing */
	double first, last; /* times of the first and last up-crossing, units of t */
	double period_mean; /* (last - first) / n_periods, units of t */
	double period_std;  /* sample standard deviation (N - 1) of the periods; NaN if N < 2 */
	double frequency;   /* 1 / period_mean: St when t is in D/U; NaN if no full period */
};

/* Period of x(t) from the up-crossings of x minus its trapezoidal mean over [t[0], t[n-1]]. */
enum mps_status stats_zero_crossings(const double *t, const double *x, size_t n, double hysteresis,
				     struct stats_crossings *out) MPS_MUST_CHECK;

#endif
