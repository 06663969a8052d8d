/* filter.h - the zero-phase low-pass of the force statistics (docs/statistics.md,
 * "Building blocks"). Pure: plain arrays in, results out. */
#ifndef MPS_FILTER_H
#define MPS_FILTER_H

#include <stddef.h>

#include "base/status.h"

/* Zero-phase low-pass: Butterworth order 4 (two second-order sections, bilinear transform
 * prewarped at the cut-off, in state-variable form), run forward then backward (|H|^2:
 * 8th-order roll-off, no phase shift), with odd reflection of min(n - 1, ceil(4/(f_cut dt)))
 * samples at each end and steady-state initial conditions, as SciPy's
 * sosfiltfilt(padtype='odd') but with a longer pad, and reflected about the end value of the
 * least-squares parabola through the last (first) ceil(1/(f_cut dt)) samples instead of about
 * the last (first) sample, so that the end sample's noise is not mirrored into the pad.
 * f_cut and dt in reciprocal units;
 * requires 0 < f_cut dt < 0.5 (else MPS_ERR_INPUT). x and y may be the same array. */
enum mps_status stats_lowpass(const double *x, size_t n, double dt, double f_cut,
			      double *y) MPS_MUST_CHECK;

#endif
