/* spectrum.h - the Welch power spectral density of a sampled signal and its
 * refined peak (docs/statistics.md, "Building blocks"). Only spectrum.c includes fftw3.h. */
#ifndef MPS_SPECTRUM_H
#define MPS_SPECTRUM_H

#include <stddef.h>

#include "base/status.h"

/* A one-sided power spectral density (Welch). */
struct stats_spectrum {
	size_t n;              /* bins, nfft/2 + 1 */
	double *frequency;     /* bin k: k / (nfft dt), units 1/t (f D/U when t is in D/U) */
	double *psd;           /* density: sum(psd) df = variance of x (Cl^2 per unit f D/U) */
	size_t nperseg;        /* samples per segment */
	size_t nfft;           /* transform length, 8 nperseg */
	size_t n_segments;     /* segments averaged */
	double peak_frequency; /* refined peak, units 1/t; NaN if none */
};

/* Welch PSD of x (uniform step dt): periodic Hann window, segments of 8 periods when the
 * record holds at least 16 periods of period_hint, else 4, else the whole record (period_hint
 * <= 0 or NaN: the whole record), 50 % overlap, mean removed per segment, zero-padded to
 * 8 nperseg, 'density' scaling, mean over segments (scipy.signal.welch semantics). The peak
 * is the largest bin at or above one cycle per segment and at or below f_max (f_max <= 0 or
 * NaN: no upper limit), refined by a parabola through the log-PSD of it and its two
 * neighbours. FFTW plan made and destroyed in the call. */
enum mps_status stats_welch(const double *x, size_t n, double dt, double period_hint, double f_max,
			    struct stats_spectrum *out) MPS_MUST_CHECK;
void stats_spectrum_free(struct stats_spectrum *s);

#endif
