/* stats.h - statistics of a force series: Cd and Cl means, Cl rms, the Strouhal number, the
 * averaging window, chosen by rule (docs/statistics.md; design note sections 5.2-5.4).
 *
 * Pure library: plain arrays in, results out; no solver state. Times inside are in D/U
 * (t U/D) and frequencies in U/D (f D/U, the Strouhal number when f is the shedding
 * frequency). Only stats.c includes fftw3.h. */
#ifndef MPS_STATS_H
#define MPS_STATS_H

#include <stddef.h>
#include <stdio.h>

#include "base/status.h"

/* One forces.csv, column by column (header
 * step,time_s,cd,cl,cd_pressure,cd_viscous,cl_pressure,cl_viscous,fx_n_per_m,fy_n_per_m). */
struct force_series {
	size_t n;            /* rows */
	long long *step;     /* step number */
	double *time_s;      /* s */
	double *cd, *cl;     /* Fx, Fy / (0.5 rho U^2 D) */
	double *cd_pressure; /* pressure part of cd */
	double *cd_viscous;  /* viscous part of cd */
	double *cl_pressure; /* pressure part of cl */
	double *cl_viscous;  /* viscous part of cl */
	double *fx_n_per_m;  /* N/m, force per unit span */
	double *fy_n_per_m;  /* N/m */
};

/* Read a forces.csv into out (arrays allocated, owned by out). A last line without a newline
 * is an interrupted write and is dropped (a note on err). A row whose step is not after the
 * previous row's (a restart that appended over rows already written) replaces the rows from
 * that step on (a note on err). A malformed line is an error reported as "path:line: ...".
 * err may be NULL. Returns MPS_ERR_SYSTEM (cannot open, no memory) or MPS_ERR_INPUT. */
enum mps_status stats_read_forces(const char *path, struct force_series *out,
				  FILE *err) MPS_MUST_CHECK;
/* Frees the arrays and zeroes *s; accepts a zeroed struct. */
void force_series_free(struct force_series *s);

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

enum mps_regime {
	MPS_REGIME_STEADY,   /* no shedding: window = last 20 D/U */
	MPS_REGIME_SHEDDING, /* periodic or irregular shedding: window = whole periods */
};

/* Flags of struct force_stats (bits). */
enum {
	MPS_STATS_SHORT_RECORD = 1 << 0,  /* record shorter than the 20 D/U regime window */
	MPS_STATS_NOT_STEADY = 1 << 1,    /* steady regime, but |dCd/dt| >= 1e-4 per D/U */
	MPS_STATS_FALLBACK = 1 << 2,      /* Cl amplitude never settled: second half after onset */
	MPS_STATS_INSUFFICIENT = 1 << 3,  /* fewer full periods than required (10, or 20) */
	MPS_STATS_IRREGULAR = 1 << 4,     /* period std/mean > 5 %: 20 periods required */
	MPS_STATS_HALVES_DIFFER = 1 << 5, /* the two halves' cd_mean differ by > 1 % */
	MPS_STATS_ST_DIFFER = 1 << 6,     /* st_welch and st_zero_crossing differ by > 1 % */
	MPS_STATS_UNFILTERED = 1 << 7,    /* filter cut-off at or above Nyquist: filtered = raw */
	MPS_STATS_HINT_USED = 1 << 8,     /* t_stationary_hint moved the window start later */
};

/* Everything stats_analyse finds. Times in D/U, frequencies in U/D; NaN where not applicable. */
struct force_stats {
	enum mps_regime regime;
	unsigned flags; /* MPS_STATS_* */
	char note[768]; /* why any flag is set; empty when none is */

	/* the record */
	size_t n_samples;
	double dt_over_d_u;                      /* sample spacing */
	double t_start_over_d_u, t_end_over_d_u; /* first and last sample */

	/* regime test, over the last 20 D/U (or the whole record if shorter) */
	double regime_cl_rms;      /* rms about the mean of Cl low-passed at f D/U = 1 */
	size_t regime_upcrossings; /* up-crossings of that signal (hysteresis 0.2 rms) */
	double cd_slope_per_d_u;   /* least-squares dCd/d(tU/D) of Cd low-passed at f D/U = 1 */
	int steady_reached;        /* |cd_slope_per_d_u| < 1e-4 */
	double cl_rms_last_10_d_u; /* raw Cl, about its mean, over the last 10 D/U */
	double cl_rms_last_10_d_u_filtered; /* Cl_1 (low-passed at f D/U = 1), the same */

	/* shedding onset and stationarity (shedding only) */
	double shedding_start_over_d_u;   /* first |Cl_1 - m| > min(0.1, max_last |Cl_1 - m| / 2),
					   * m the mean of Cl_1 over the last 20 D/U */
	double stationary_start_over_d_u; /* the rule's first up-crossing of the stationary part */

	/* the averaging window */
	double avg_start_over_d_u, avg_end_over_d_u;
	size_t n_periods;  /* full periods in the window (0 for steady) */
	size_t n_required; /* 10, or 20 when irregular (0 for steady) */

	double cd_mean, cd_first_half, cd_second_half; /* halves by periods (steady: by time) */
	double cd_halves_rel_diff;                     /* |first - second| / |cd_mean| */
	double cd_pressure_mean, cd_viscous_mean;
	double cl_mean;
	double cl_rms;                  /* raw Cl about its window mean */
	double cl_rms_filtered;         /* Cl low-passed at filter_cutoff, about its mean */
	double filter_cutoff;           /* f D/U of that low-pass: 5 St (steady: 1) */
	double period_mean_over_d_u;    /* from up-crossings of filtered Cl */
	double period_std_over_d_u;     /* sample std of the window's periods */
	double st_zero_crossing;        /* 1 / period_mean_over_d_u */
	double st_welch;                /* Welch peak of raw Cl over the window */
	double st_rel_diff;             /* |st_welch - st_zero_crossing| / st_zero_crossing */
	struct stats_spectrum spectrum; /* that Welch PSD (owned; empty for steady) */
};

/* Apply the averaging rule of docs/statistics.md to a force series with a uniform time step.
 * d_over_u: D/U in s (times are divided by it). t_stationary_hint: earliest start of the
 * averaging window in D/U (e.g. when in-run time means began), NaN or <= 0 for none.
 * Returns MPS_ERR_INPUT (reason in out->note) for d_over_u <= 0, fewer than 16 rows or a
 * non-uniform step, MPS_ERR_SYSTEM when out of memory. Free out with force_stats_free. */
enum mps_status stats_analyse(const struct force_series *series, double d_over_u,
			      double t_stationary_hint, struct force_stats *out) MPS_MUST_CHECK;
void force_stats_free(struct force_stats *s);

/* "steady" or "shedding". */
const char *stats_regime_name(enum mps_regime r);

#endif
