/* crossings.c - up-crossings and the period they give (see crossings.h; docs/statistics.md,
 * "Building blocks").
 *
 * Up-crossing between samples i, i+1 of x - m: t_c = t_i + (t_{i+1} - t_i) (m - x_i) /
 * (x_{i+1} - x_i); over N full periods T = (t_c,N - t_c,0)/N, St = 1/T when t is in D/U. */
#include "analysis/crossings.h"

#include <math.h>
#include <stdlib.h>

#include "analysis/window.h"

size_t stats_upcrossings(const double *t, const double *x, size_t n, double level,
			 double hysteresis, double *tc, size_t cap)
{
	size_t count = 0;
	int armed = 0;
	for (size_t i = 0; i + 1 < n; i++) {
		const double a = x[i] - level, b = x[i + 1] - level;
		if (a < -hysteresis)
			armed = 1;
		if (armed && a < 0.0 && b >= 0.0) {
			if (count < cap)
				tc[count] = t[i] + (t[i + 1] - t[i]) * (-a / (b - a));
			count++;
			armed = 0;
		}
	}
	return count;
}

enum mps_status stats_zero_crossings(const double *t, const double *x, size_t n, double hysteresis,
				     struct stats_crossings *out)
{
	const double none = (double)NAN;
	*out = (struct stats_crossings){0, none, none, none, none, none};
	if (n < 2)
		return MPS_ERR_INPUT;
	double *tc = malloc((n / 2 + 1) * sizeof *tc);
	if (!tc)
		return MPS_ERR_SYSTEM;
	const double level = window_mean(t, x, n, t[0], t[n - 1], 0.0, 1);
	const size_t count = stats_upcrossings(t, x, n, level, hysteresis, tc, n / 2 + 1);
	if (count >= 1)
		out->first = tc[0], out->last = tc[count - 1];
	if (count >= 2) {
		const size_t np = count - 1;
		out->n_periods = np;
		out->period_mean = (tc[np] - tc[0]) / (double)np;
		out->frequency = 1.0 / out->period_mean;
		if (np >= 2) {
			double s2 = 0.0;
			for (size_t j = 0; j < np; j++) {
				const double d = tc[j + 1] - tc[j] - out->period_mean;
				s2 += d * d;
			}
			out->period_std = sqrt(s2 / (double)(np - 1));
		}
	}
	free(tc);
	return MPS_OK;
}
