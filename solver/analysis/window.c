/* window.c - means of a sampled signal over a time window [a, b]: the trapezoid rule over
 * the samples, with the values at a and b interpolated linearly (docs/statistics.md,
 * "Building blocks"), and the sample searches they need. */
#include "analysis/window.h"

#include <math.h>

size_t window_index_at(const double *t, size_t n, double s)
{
	size_t lo = 0, hi = n - 2;
	while (lo < hi) {
		size_t mid = lo + (hi - lo + 1) / 2;
		if (t[mid] <= s)
			lo = mid;
		else
			hi = mid - 1;
	}
	return lo;
}

double window_mean(const double *t, const double *y, size_t n, double a, double b, double c,
		   int p)
{
	if (!(b > a) || n < 2)
		return (double)NAN;
	double sum = 0.0;
	for (size_t i = window_index_at(t, n, a), last = window_index_at(t, n, b); i <= last; i++) {
		const double lo = fmax(a, t[i]), hi = fmin(b, t[i + 1]);
		if (!(hi > lo))
			continue;
		const double slope = (y[i + 1] - y[i]) / (t[i + 1] - t[i]);
		double u = y[i] + slope * (lo - t[i]) - c, v = y[i] + slope * (hi - t[i]) - c;
		if (p == 2)
			u *= u, v *= v;
		sum += 0.5 * (hi - lo) * (u + v);
	}
	return sum / (b - a);
}

double window_rms(const double *t, const double *y, size_t n, double a, double b)
{
	return sqrt(window_mean(t, y, n, a, b, window_mean(t, y, n, a, b, 0.0, 1), 2));
}

size_t window_first_at_or_after(const double *t, size_t n, double s)
{
	size_t lo = 0, hi = n;
	while (lo < hi) {
		size_t mid = lo + (hi - lo) / 2;
		if (t[mid] < s)
			lo = mid + 1;
		else
			hi = mid;
	}
	return lo;
}
