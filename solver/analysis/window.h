/* window.h - means of a sampled signal y(t) over a time window [a, b] (trapezoid rule,
 * values at a and b interpolated linearly), for the crossing detector and the averaging
 * rule. t increasing; units of t and y as given. */
#ifndef MPS_WINDOW_H
#define MPS_WINDOW_H

#include <stddef.h>

/* Largest i in [0, n - 2] with t[i] <= s (0 if s < t[0]); n >= 2. */
size_t window_index_at(const double *t, size_t n, double s);

/* First index with t[i] >= s (n if none). */
size_t window_first_at_or_after(const double *t, size_t n, double s);

/* Mean over [a, b] of (y - c)^p, p = 1 or 2; NaN when b <= a or n < 2. */
double window_mean(const double *t, const double *y, size_t n, double a, double b, double c,
		   int p);

/* Root mean square of y about its mean over [a, b]. */
double window_rms(const double *t, const double *y, size_t n, double a, double b);

#endif
