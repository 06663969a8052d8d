/* stats.c - force-series statistics: reader, zero-phase low-pass, Strouhal number by zero
 * crossings and by a Welch spectrum, and the averaging rule (docs/statistics.md).
 *
 * Equations (design note sections 5.2-5.4; t in D/U, f in U/D):
 *  - Cd = Fx / (0.5 rho U^2 D), Cl = Fy / (0.5 rho U^2 D) (paper eq. 10), read, not computed.
 *  - Low-pass: analog Butterworth order 4, H(s) = prod_{k=1,2} 1 / (s^2 + s/Q_k + 1) with s in
 *    units of the cut-off, 1/Q_k = 2 cos((2k - 1) pi / 8); bilinear transform
 *    s = (2/dt)(1 - z^-1)/(1 + z^-1) prewarped, w_c = (2/dt) g, g = tan(pi f_c dt), so that
 *    |H(f)|^2 = 1/(1 + (tan(pi f dt)/g)^8) exactly. Each section is realised as the
 *    trapezoidal state-variable filter (same transfer function as the direct-form biquad
 *    b = g^2/a0 [1 2 1], a = [1, 2 (g^2 - 1)/a0, (1 - g/Q + g^2)/a0], a0 = 1 + g/Q + g^2):
 *    a1 = 1/(1 + g (g + 1/Q)), a2 = g a1, a3 = g a2. Run forward then backward: |H|^2, zero
 *    phase, |H(10 f_c)|^2 < 1e-8. Ends: odd reflection x[-j] = 2 a_0 - x[j] over
 *    4/(f_c dt) samples and steady-state initial conditions, about a_0 the value at t_0 of
 *    the least-squares parabola through the first 1/(f_c dt) samples (and likewise at the
 *    other end): the noise of the end sample itself, which an anchor at x[0] mirrors into the
 *    whole pad (SciPy's padtype='odd'), is averaged out (session 4: that anchor put 0.01-0.3
 *    of particle noise into the last 2 D/U of low-passed Re = 40 lift records), while smooth
 *    signals keep a continuous pad (a line's fit residual would be 0.13 A for a sine at
 *    f_c/5; the parabola's is 0.01 A). The
 *    first and last 4/f_c of a filtered record still carry the reflection's error (up to
 *    ~(f/f_c)^2 of the amplitude at f, decaying as exp(-0.38 2 pi f_c t)), so the rule uses
 *    filtered crossings only away from the ends.
 *  - Up-crossing between samples i, i+1 of x - m: t_c = t_i + (t_{i+1} - t_i) (m - x_i) /
 *    (x_{i+1} - x_i); over N full periods T = (t_c,N - t_c,0)/N, St = 1/T.
 *  - Welch: P(f_k) = 2 / (K fs sum w^2) sum_segments |sum_j w_j (x_j - xbar) e^{-2 pi i jk/nfft}|^2
 *    (one-sided density; DC and Nyquist not doubled), w the periodic Hann window,
 *    nfft = 8 nperseg. Peak: k the largest bin, delta = (l_{k-1} - l_{k+1}) /
 *    (2 (l_{k-1} - 2 l_k + l_{k+1})) with l = ln P, f = (k + delta)/(nfft dt).
 *  - Means: trapezoid rule over [a, b] with linearly interpolated end values.
 *
 * Sources: scipy.signal.butter / sosfiltfilt / sosfilt_zi and scipy.signal.welch (SciPy 1.10
 * documentation) fix the reference semantics (checked during development: with the pad
 * anchored at the end samples, the filter agreed with sosfiltfilt(butter(4, f_c,
 * output='sos'), padtype='odd', padlen=4/(f_c dt)) to 4e-13, the PSD with welch(...) to
 * 1e-15); Oppenheim & Schafer, Discrete-Time Signal Processing
 * (bilinear transform, prewarping); A. Simper, "Linear trapezoidal integrated SVF" (Cytomic
 * technical paper, 2013) and V. Zavalishin, The Art of VA Filter Design (the state-variable
 * form); J. O. Smith, Spectral Audio Signal Processing (quadratic interpolation of spectral
 * peaks on a log scale). No code was copied.
 *
 * Accuracy of the Welch peak for a pure sine: the parabola through ln P of the Hann main lobe
 * zero-padded x8 is biased by at most 2e-4 padded bins (6e-6 relative at 4 periods per
 * segment); the larger error is the leak of the negative-frequency image, 2P segment bins
 * away, through the Hann side lobes (falling as bin^-3): 3.8e-4 relative at P = 4 periods per
 * segment, 2.3e-5 at P = 8, scaling as P^-4. Hence 8 periods per segment when the record has
 * 16 or more. */
#include "analysis/stats.h"

#include <errno.h>
#include <fftw3.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

static const double pi = 3.14159265358979323846;

/* ---- forces.csv ---------------------------------------------------------------------- */

static const char csv_header[] =
	"step,time_s,cd,cl,cd_pressure,cd_viscous,cl_pressure,cl_viscous,fx_n_per_m,fy_n_per_m";
static const char *const column_name[] = {"time_s",      "cd",         "cl",
					  "cd_pressure", "cd_viscous", "cl_pressure",
					  "cl_viscous",  "fx_n_per_m", "fy_n_per_m"};
enum { N_VALUES = 9 }; /* columns after step */

static void series_columns(struct force_series *s, double **c[N_VALUES])
{
	double **all[N_VALUES] = {&s->time_s,      &s->cd,         &s->cl,
				  &s->cd_pressure, &s->cd_viscous, &s->cl_pressure,
				  &s->cl_viscous,  &s->fx_n_per_m, &s->fy_n_per_m};
	memcpy(c, all, sizeof all);
}

void force_series_free(struct force_series *s)
{
	if (!s)
		return;
	double **c[N_VALUES];
	series_columns(s, c);
	for (int k = 0; k < N_VALUES; k++)
		free(*c[k]);
	free(s->step);
	memset(s, 0, sizeof *s);
}

static enum mps_status series_reserve(struct force_series *s, size_t *cap, size_t need)
{
	if (need <= *cap)
		return MPS_OK;
	size_t want = *cap ? 2 * *cap : 1024;
	long long *st = realloc(s->step, want * sizeof *st);
	if (!st)
		return MPS_ERR_SYSTEM;
	s->step = st;
	double **c[N_VALUES];
	series_columns(s, c);
	for (int k = 0; k < N_VALUES; k++) {
		double *p = realloc(*c[k], want * sizeof *p);
		if (!p)
			return MPS_ERR_SYSTEM;
		*c[k] = p;
	}
	*cap = want;
	return MPS_OK;
}

/* Parse "step,v1,...,v9"; on failure *why says what is wrong. */
static int parse_row(const char *line, long long *step, double v[N_VALUES], char *why, size_t len)
{
	char *end;
	errno = 0;
	*step = strtoll(line, &end, 10);
	if (end == line || errno) {
		snprintf(why, len, "column 'step': not an integer");
		return 0;
	}
	const char *p = end;
	for (int k = 0; k < N_VALUES; k++) {
		if (*p != ',') {
			snprintf(why, len, "expected 10 comma-separated columns, found %d", k + 1);
			return 0;
		}
		v[k] = strtod(++p, &end);
		if (end == p || !isfinite(v[k])) {
			snprintf(why, len, "column '%s': not a finite number", column_name[k]);
			return 0;
		}
		p = end;
	}
	if (*p) {
		snprintf(why, len, "trailing characters after column 'fy_n_per_m'");
		return 0;
	}
	return 1;
}

enum mps_status stats_read_forces(const char *path, struct force_series *out, FILE *err)
{
	memset(out, 0, sizeof *out);
	FILE *f = fopen(path, "r");
	if (!f) {
		if (err)
			fprintf(err, "%s: cannot open: %s\n", path, strerror(errno));
		return MPS_ERR_SYSTEM;
	}
	enum mps_status rc = MPS_OK;
	char *line = NULL, why[128];
	size_t line_cap = 0, cap = 0;
	long lineno = 0;
	ssize_t len;
	double **c[N_VALUES];
	while ((len = getline(&line, &line_cap, f)) >= 0) {
		lineno++;
		int complete = len > 0 && line[len - 1] == '\n';
		while (len > 0 && (line[len - 1] == '\n' || line[len - 1] == '\r'))
			line[--len] = '\0';
		if (lineno == 1) {
			if (strcmp(line, csv_header) != 0) {
				if (err)
					fprintf(err, "%s:1: header is not '%s'\n", path,
						csv_header);
				rc = MPS_ERR_INPUT;
				break;
			}
			continue;
		}
		if (!complete) { /* only the last line can lack its newline */
			if (err)
				fprintf(err, "%s:%ld: note: incomplete last line ignored\n", path,
					lineno);
			break;
		}
		long long step;
		double v[N_VALUES];
		if (!parse_row(line, &step, v, why, sizeof why)) {
			if (err)
				fprintf(err, "%s:%ld: %s\n", path, lineno, why);
			rc = MPS_ERR_INPUT;
			break;
		}
		if (out->n > 0 && step <= out->step[out->n - 1]) {
			size_t lo = 0, hi = out->n; /* first row with step >= this one */
			while (lo < hi) {
				size_t mid = lo + (hi - lo) / 2;
				if (out->step[mid] < step)
					lo = mid + 1;
				else
					hi = mid;
			}
			if (err)
				fprintf(err, "%s:%ld: note: step %lld repeats; %zu rows replaced\n",
					path, lineno, step, out->n - lo);
			out->n = lo;
		}
		if ((rc = series_reserve(out, &cap, out->n + 1)) != MPS_OK) {
			if (err)
				fprintf(err, "%s:%ld: out of memory\n", path, lineno);
			break;
		}
		series_columns(out, c);
		out->step[out->n] = step;
		for (int k = 0; k < N_VALUES; k++)
			(*c[k])[out->n] = v[k];
		out->n++;
	}
	if (rc == MPS_OK && lineno == 0) {
		if (err)
			fprintf(err, "%s:1: empty file, no header\n", path);
		rc = MPS_ERR_INPUT;
	}
	if (rc == MPS_OK && ferror(f)) {
		if (err)
			fprintf(err, "%s: read error\n", path);
		rc = MPS_ERR_SYSTEM;
	}
	free(line);
	fclose(f);
	if (rc != MPS_OK)
		force_series_free(out);
	return rc;
}

/* ---- zero-phase Butterworth low-pass ---------------------------------------------------- */

/* One second-order low-pass section as the trapezoidal (bilinear) integration of the analog
 * state-variable filter 1/(s^2 + s/Q + 1), s in units of the prewarped cut-off: the same
 * transfer function as the direct-form biquad, but its states are the two integrators, so a
 * cut-off far below Nyquist loses no digits to cancellation and a constant passes exactly
 * (states 0 and x). */
struct section {
	double a1, a2, a3;
};

static void butter4(double f_cut, double dt, struct section sec[2])
{
	const double g = tan(pi * f_cut * dt);
	for (int s = 0; s < 2; s++) {
		const double k = 2.0 * cos((2 * s + 1) * pi / 8.0); /* 1/Q of the pole pair */
		sec[s].a1 = 1.0 / (1.0 + g * (g + k));
		sec[s].a2 = g * sec[s].a1;
		sec[s].a3 = g * sec[s].a2;
	}
}

/* In place, started in the steady state of the constant x[0]. */
static void section_run(const struct section *q, double *x, size_t n)
{
	double ic1 = 0.0, ic2 = x[0];
	for (size_t i = 0; i < n; i++) {
		const double v3 = x[i] - ic2;
		const double v1 = q->a1 * ic1 + q->a2 * v3;
		const double v2 = ic2 + q->a2 * ic1 + q->a3 * v3;
		ic1 = 2.0 * v1 - ic1;
		ic2 = 2.0 * v2 - ic2;
		x[i] = v2;
	}
}

static void reverse(double *x, size_t n)
{
	for (size_t i = 0, j = n - 1; i < j; i++, j--) {
		double t = x[i];
		x[i] = x[j], x[j] = t;
	}
}

/* The value at x[0] of the least-squares parabola through x[0], x[step], ...,
 * x[(k-1) step] (step = -1 walks back from the last sample); x[0] itself when k < 3. In the
 * centred, scaled abscissa u = (j - c)/c, c = (k - 1)/2, the odd sums vanish: c1 = sum u x /
 * S2, and c0, c2 solve [S0 S2; S2 S4] [c0; c2] = [sum x; sum u^2 x]; the value at u = -1 is
 * c0 - c1 + c2. Sums of x - x[0], so that a constant gives x[0] exactly. */
static double parabola_end(const double *x, size_t k, int step)
{
	if (k < 3)
		return x[0];
	const double c = 0.5 * (double)(k - 1);
	double s0 = 0, s2 = 0, s4 = 0, sx = 0, sux = 0, suux = 0;
	for (size_t j = 0; j < k; j++) {
		const double u = ((double)j - c) / c, v = x[(ptrdiff_t)j * step] - x[0];
		s0 += 1, s2 += u * u, s4 += u * u * u * u;
		sx += v, sux += u * v, suux += u * u * v;
	}
	const double det = s0 * s4 - s2 * s2;
	const double c0 = (s4 * sx - s2 * suux) / det, c1 = sux / s2, c2 = (s0 * suux - s2 * sx) / det;
	return x[0] + (c0 - c1 + c2);
}

enum mps_status stats_lowpass(const double *x, size_t n, double dt, double f_cut, double *y)
{
	if (!(dt > 0.0) || !(f_cut > 0.0) || !(f_cut * dt < 0.5))
		return MPS_ERR_INPUT;
	if (n < 2) {
		if (n == 1)
			y[0] = x[0];
		return MPS_OK;
	}
	const double want = ceil(4.0 / (f_cut * dt));
	const size_t pad = want < (double)(n - 1) ? (size_t)want : n - 1, m = n + 2 * pad;
	double *w = malloc(m * sizeof *w);
	if (!w)
		return MPS_ERR_SYSTEM;
	const size_t k = (size_t)fmin((double)n, fmax(2.0, ceil(1.0 / (f_cut * dt))));
	const double a0 = parabola_end(x, k, 1), a1 = parabola_end(x + n - 1, k, -1);
	for (size_t j = 0; j < pad; j++) {
		w[j] = 2.0 * a0 - x[pad - j];
		w[pad + n + j] = 2.0 * a1 - x[n - 2 - j];
	}
	memcpy(w + pad, x, n * sizeof *w);
	struct section sec[2];
	butter4(f_cut, dt, sec);
	for (int pass = 0; pass < 2; pass++) {
		section_run(&sec[0], w, m);
		section_run(&sec[1], w, m);
		reverse(w, m);
	}
	memcpy(y, w + pad, n * sizeof *w);
	free(w);
	return MPS_OK;
}

/* ---- zero crossings ------------------------------------------------------------------- */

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

/* Largest i in [0, n - 2] with t[i] <= s (0 if s < t[0]); t increasing, n >= 2. */
static size_t index_at(const double *t, size_t n, double s)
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

/* Mean over [a, b] of (y - c)^p, p = 1 or 2: trapezoid rule, ends interpolated linearly. */
static double window_mean(const double *t, const double *y, size_t n, double a, double b, double c,
			  int p)
{
	if (!(b > a) || n < 2)
		return (double)NAN;
	double sum = 0.0;
	for (size_t i = index_at(t, n, a), last = index_at(t, n, b); i <= last; i++) {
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

static double window_rms(const double *t, const double *y, size_t n, double a, double b)
{
	return sqrt(window_mean(t, y, n, a, b, window_mean(t, y, n, a, b, 0.0, 1), 2));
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

/* ---- Welch spectrum ------------------------------------------------------------------- */

void stats_spectrum_free(struct stats_spectrum *s)
{
	if (!s)
		return;
	free(s->frequency);
	free(s->psd);
	memset(s, 0, sizeof *s);
	s->peak_frequency = (double)NAN;
}

enum mps_status stats_welch(const double *x, size_t n, double dt, double period_hint, double f_max,
			    struct stats_spectrum *out)
{
	memset(out, 0, sizeof *out);
	out->peak_frequency = (double)NAN;
	if (n < 8 || !(dt > 0.0))
		return MPS_ERR_INPUT;
	size_t nper = n;
	if (period_hint > 0.0) {
		const double periods = (double)(n - 1) * dt / period_hint;
		const double len = ceil((periods >= 16.0 ? 8.0 : 4.0) * period_hint / dt);
		if (len < (double)n)
			nper = len < 8.0 ? 8 : (size_t)len;
	}
	const size_t nfft = 8 * nper, nbin = nfft / 2 + 1, hop = nper - nper / 2;
	if (nfft > INT_MAX)
		return MPS_ERR_INPUT;
	const size_t nseg = 1 + (n - nper) / hop;

	enum mps_status rc = MPS_ERR_SYSTEM;
	double *w = malloc(nper * sizeof *w);
	double *in = fftw_malloc(nfft * sizeof *in);
	fftw_complex *spec = fftw_malloc(nbin * sizeof *spec);
	out->frequency = malloc(nbin * sizeof *out->frequency);
	out->psd = calloc(nbin, sizeof *out->psd);
	fftw_plan plan = NULL;
	if (!w || !in || !spec || !out->frequency || !out->psd)
		goto done;
	plan = fftw_plan_dft_r2c_1d((int)nfft, in, spec, FFTW_ESTIMATE);
	if (!plan)
		goto done;

	double sw2 = 0.0;
	for (size_t j = 0; j < nper; j++) {
		w[j] = 0.5 - 0.5 * cos(2.0 * pi * (double)j / (double)nper); /* periodic Hann */
		sw2 += w[j] * w[j];
	}
	for (size_t s = 0; s < nseg; s++) {
		const double *xs = x + s * hop;
		double mean = 0.0;
		for (size_t j = 0; j < nper; j++)
			mean += xs[j];
		mean /= (double)nper;
		for (size_t j = 0; j < nper; j++)
			in[j] = (xs[j] - mean) * w[j];
		memset(in + nper, 0, (nfft - nper) * sizeof *in);
		fftw_execute(plan);
		for (size_t k = 0; k < nbin; k++)
			out->psd[k] += spec[k][0] * spec[k][0] + spec[k][1] * spec[k][1];
	}
	const double scale = dt / (sw2 * (double)nseg);
	for (size_t k = 0; k < nbin; k++) {
		out->psd[k] *= (k > 0 && k < nfft / 2 ? 2.0 : 1.0) * scale;
		out->frequency[k] = (double)k / ((double)nfft * dt);
	}

	/* Peak at or above one cycle per segment (constant detrending leaves nothing lower that
	 * a segment resolves). */
	size_t best = 8, top = nbin - 1;
	if (f_max > 0.0) /* NaN compares false */
		while (top > 9 && out->frequency[top - 1] > f_max)
			top--;
	for (size_t k = 8; k < top; k++)
		if (out->psd[k] > out->psd[best])
			best = k;
	double delta = 0.0;
	if (out->psd[best - 1] > 0.0 && out->psd[best] > 0.0 && out->psd[best + 1] > 0.0) {
		const double l0 = log(out->psd[best - 1]), l1 = log(out->psd[best]),
			     l2 = log(out->psd[best + 1]), den = l0 - 2.0 * l1 + l2;
		if (den < 0.0)
			delta = 0.5 * (l0 - l2) / den;
	}
	out->peak_frequency = ((double)best + delta) / ((double)nfft * dt);
	out->n = nbin, out->nperseg = nper, out->nfft = nfft, out->n_segments = nseg;
	rc = MPS_OK;
done:
	if (plan)
		fftw_destroy_plan(plan);
	fftw_free(in);
	fftw_free(spec);
	free(w);
	if (rc != MPS_OK)
		stats_spectrum_free(out);
	return rc;
}

/* ---- the averaging rule --------------------------------------------------------------- */

/* Constants of the rule (docs/statistics.md). Times in D/U, frequencies in U/D. */
static const double regime_window = 20.0;     /* regime test and steady window */
static const double last_window = 10.0;       /* cl_rms_last_10_d_u */
static const double regime_cl_rms_max = 0.1;  /* above: shedding (2x the noise floor) */
static const double screen_cut = 0.5;         /* low-pass for regime and onset, f D/U */
static const double onset_cl = 0.1;           /* |Cl - mean| at the shedding onset */
static const double cut_per_st = 5.0;         /* Cl filter cut-off / St */
static const double hysteresis_per_rms = 0.2; /* of the up-crossing detector */
static const double pp_tolerance = 0.02;      /* stationarity of the Cl peak-to-peak */
static const double irregular_cv = 0.05;      /* period std/mean above: irregular */
static const double steady_slope_max = 1e-4;  /* |dCd/dt|, per D/U */
static const double agree = 0.01;             /* halves and the two St estimates */
static const size_t periods_regular = 10, periods_irregular = 20;

static void note(struct force_stats *s, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void note(struct force_stats *s, const char *fmt, ...)
{
	size_t len = strlen(s->note);
	if (len > 0 && len + 2 < sizeof s->note)
		strcpy(s->note + len, "; "), len += 2;
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(s->note + len, sizeof s->note - len, fmt, ap);
	va_end(ap);
}

/* Least-squares slope of y(t) over the samples with a <= t <= b. */
static double ls_slope(const double *t, const double *y, size_t n, double a, double b)
{
	double st = 0.0, sy = 0.0, stt = 0.0, sty = 0.0;
	size_t m = 0;
	for (size_t i = 0; i < n; i++) {
		if (t[i] < a || t[i] > b)
			continue;
		st += t[i], sy += y[i], m++;
	}
	if (m < 2)
		return (double)NAN;
	const double tm = st / (double)m, ym = sy / (double)m;
	for (size_t i = 0; i < n; i++) {
		if (t[i] < a || t[i] > b)
			continue;
		stt += (t[i] - tm) * (t[i] - tm), sty += (t[i] - tm) * (y[i] - ym);
	}
	return sty / stt;
}

/* First index with t[i] >= s (n if none). */
static size_t first_at_or_after(const double *t, size_t n, double s)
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

/* Low-pass at f_cut, or copy (flagged) when f_cut is at or above Nyquist. Returns the length
 * at each end that the padding affects (0 when copied). */
static enum mps_status filter_or_copy(const double *x, size_t n, double dt, double f_cut, double *y,
				      struct force_stats *s, double *guard)
{
	if (f_cut * dt >= 0.5) {
		memcpy(y, x, n * sizeof *y);
		if (!(s->flags & MPS_STATS_UNFILTERED))
			note(s, "cut-off f D/U = %.3g at or above Nyquist: Cl not filtered", f_cut);
		s->flags |= MPS_STATS_UNFILTERED;
		*guard = 0.0;
		return MPS_OK;
	}
	*guard = 4.0 / f_cut;
	return stats_lowpass(x, n, dt, f_cut, y);
}

/* The window's means (cd, its parts, cl, rms) and its halves split at t_mid. */
static void window_stats(const struct force_series *fs, const double *t, const double *cl_f,
			 double a, double b, double t_mid, struct force_stats *s)
{
	const size_t n = fs->n;
	s->avg_start_over_d_u = a, s->avg_end_over_d_u = b;
	s->cd_mean = window_mean(t, fs->cd, n, a, b, 0.0, 1);
	s->cd_first_half = window_mean(t, fs->cd, n, a, t_mid, 0.0, 1);
	s->cd_second_half = window_mean(t, fs->cd, n, t_mid, b, 0.0, 1);
	s->cd_halves_rel_diff = fabs(s->cd_first_half - s->cd_second_half) / fabs(s->cd_mean);
	s->cd_pressure_mean = window_mean(t, fs->cd_pressure, n, a, b, 0.0, 1);
	s->cd_viscous_mean = window_mean(t, fs->cd_viscous, n, a, b, 0.0, 1);
	s->cl_mean = window_mean(t, fs->cl, n, a, b, 0.0, 1);
	s->cl_rms = window_rms(t, fs->cl, n, a, b);
	s->cl_rms_filtered = window_rms(t, cl_f, n, a, b);
	if (s->cd_halves_rel_diff > agree) {
		s->flags |= MPS_STATS_HALVES_DIFFER;
		note(s, "cd of the two halves differ by %.2f %% (> 1 %%)",
		     100.0 * s->cd_halves_rel_diff);
	}
}

static void stats_reset(struct force_stats *s)
{
	const double none = (double)NAN;
	memset(s, 0, sizeof *s);
	s->dt_over_d_u = s->t_start_over_d_u = s->t_end_over_d_u = none;
	s->regime_cl_rms = s->cd_slope_per_d_u = s->cl_rms_last_10_d_u = none;
	s->cl_rms_last_10_d_u_filtered = none;
	s->shedding_start_over_d_u = s->stationary_start_over_d_u = none;
	s->avg_start_over_d_u = s->avg_end_over_d_u = none;
	s->cd_mean = s->cd_first_half = s->cd_second_half = s->cd_halves_rel_diff = none;
	s->cd_pressure_mean = s->cd_viscous_mean = s->cl_mean = s->cl_rms = none;
	s->cl_rms_filtered = s->filter_cutoff = s->period_mean_over_d_u = none;
	s->period_std_over_d_u = s->st_zero_crossing = s->st_welch = s->st_rel_diff = none;
	s->spectrum.peak_frequency = none;
}

/* Up-crossings of x over the samples in [a, b], about its mean there, hysteresis 0.2 rms. */
static size_t crossings_in(const double *t, const double *x, size_t n, double a, double b,
			   double *tc, size_t cap)
{
	const size_t i0 = first_at_or_after(t, n, a),
		     i1 = first_at_or_after(t, n, b + 0.5 * (t[1] - t[0]));
	if (i1 < i0 + 2)
		return 0;
	const size_t m = i1 - i0;
	const double level = window_mean(t + i0, x + i0, m, t[i0], t[i1 - 1], 0.0, 1);
	const double rms = sqrt(window_mean(t + i0, x + i0, m, t[i0], t[i1 - 1], level, 2));
	return stats_upcrossings(t + i0, x + i0, m, level, hysteresis_per_rms * rms, tc, cap);
}

/* The shedding branch: onset, stationarity, an integer number of periods, St both ways.
 * t_window: start of the regime window; cl1: Cl low-passed at f D/U = 1 (guard g1 at the
 * ends); cl5 and tc: work arrays of n and n/2 + 1. */
static enum mps_status analyse_shedding(const struct force_series *fs, const double *t, double dt,
					double t_window, const double *cl1, double g1, double *cl5,
					double *tc, double hint, struct force_stats *s)
{
	const size_t n = fs->n, cap = n / 2 + 1;
	const double t_end = t[n - 1];

	/* onset: Cl_1 first departs from its last-window mean by more than 0.1, or by more than
	 * half the last window's largest departure if that is smaller */
	const double level = window_mean(t, cl1, n, t_window, t_end, 0.0, 1);
	double peak = 0.0;
	for (size_t i = first_at_or_after(t, n, t_window); i < n; i++)
		peak = fmax(peak, fabs(cl1[i] - level));
	const double threshold = fmin(onset_cl, 0.5 * peak);
	size_t on = 0;
	while (on < n - 1 && !(fabs(cl1[on] - level) > threshold))
		on++;
	const double t_on = t[on];
	s->shedding_start_over_d_u = t_on;
	if (threshold < onset_cl)
		note(s, "Cl amplitude %.3g < 0.2: onset taken at |Cl - mean| > %.3g", peak,
		     threshold);

	/* a first period, from Cl_1, sets the cut-off 5 St of the lift filter */
	size_t count = crossings_in(t, cl1, n, fmax(t_on, t[0] + g1), t_end - g1, tc, cap);
	double g5 = g1;
	const double *clf = cl1;
	if (count >= 2) {
		s->filter_cutoff = cut_per_st * (double)(count - 1) / (tc[count - 1] - tc[0]);
		enum mps_status rc = filter_or_copy(fs->cl, n, dt, s->filter_cutoff, cl5, s, &g5);
		if (rc != MPS_OK)
			return rc;
		clf = cl5;
		count = crossings_in(t, cl5, n, fmax(t_on, t[0] + g5), t_end - g5, tc, cap);
	}
	if (count < 2) {
		if (clf == cl1 && !(s->flags & MPS_STATS_UNFILTERED))
			s->filter_cutoff = screen_cut;
		s->flags |= MPS_STATS_INSUFFICIENT;
		s->n_required = periods_regular;
		note(s, "no full period of filtered Cl after the onset: window = onset to end");
		window_stats(fs, t, clf, t_on, t_end, 0.5 * (t_on + t_end), s);
		return MPS_OK;
	}
	const size_t m = count - 1; /* periods tc[j] .. tc[j+1], j < m */

	/* stationary: the earliest period from which every peak-to-peak of filtered Cl lies within
	 * 2 % of their mean */
	double *pp = malloc(m * sizeof *pp);
	if (!pp)
		return MPS_ERR_SYSTEM;
	for (size_t j = 0; j < m; j++) {
		double lo = (double)INFINITY, hi = -(double)INFINITY;
		for (size_t i = index_at(t, n, tc[j]) + 1; i <= index_at(t, n, tc[j + 1]); i++)
			lo = fmin(lo, clf[i]), hi = fmax(hi, clf[i]);
		pp[j] = hi - lo;
	}
	size_t k0 = m - 1;
	for (size_t k = 0; k < m; k++) {
		double mean = 0.0, dev = 0.0;
		for (size_t j = k; j < m; j++)
			mean += pp[j];
		mean /= (double)(m - k);
		for (size_t j = k; j < m; j++)
			dev = fmax(dev, fabs(pp[j] - mean));
		if (dev < pp_tolerance * mean) {
			k0 = k;
			break;
		}
	}
	free(pp);

	/* irregular: period std/mean > 5 % over the second half after the onset */
	const double t_half = t_on + 0.5 * (t_end - t_on);
	size_t k_half = 0;
	while (k_half < m && tc[k_half] < t_half)
		k_half++;
	int irregular = 0;
	if (m - k_half >= 2) {
		const double mean = (tc[m] - tc[k_half]) / (double)(m - k_half);
		double s2 = 0.0;
		for (size_t j = k_half; j < m; j++)
			s2 += (tc[j + 1] - tc[j] - mean) * (tc[j + 1] - tc[j] - mean);
		const double cv = sqrt(s2 / (double)(m - k_half - 1)) / mean;
		if (cv > irregular_cv) {
			irregular = 1;
			s->flags |= MPS_STATS_IRREGULAR;
			note(s, "irregular: period std/mean %.1f %% (> 5 %%) after t = %.4g D/U",
			     100.0 * cv, t_half);
		}
	}
	s->n_required = irregular ? periods_irregular : periods_regular;

	size_t k = k0;
	if (m - k0 < s->n_required && m - k_half > m - k0) {
		k = k_half;
		s->flags |= MPS_STATS_FALLBACK;
		note(s, "Cl peak-to-peak never within 2 %% for %zu periods: window from the "
			"second half after the onset",
		     s->n_required);
	}
	s->stationary_start_over_d_u = tc[k];
	if (hint > tc[k]) {
		while (k < m && tc[k] < hint)
			k++;
		s->flags |= MPS_STATS_HINT_USED;
		note(s, "window starts at the first up-crossing after t_stationary_hint = %.4g D/U",
		     hint);
	}
	s->n_periods = m - k;
	if (s->n_periods < s->n_required) {
		s->flags |= MPS_STATS_INSUFFICIENT;
		note(s, "insufficient periods: %zu full periods, %zu required", s->n_periods,
		     s->n_required);
	}
	if (s->n_periods == 0) {
		const double a = fmax(t_on, hint > 0.0 ? fmin(hint, t_end - dt) : t_on);
		window_stats(fs, t, clf, a, t_end, 0.5 * (a + t_end), s);
		return MPS_OK;
	}

	/* the window: up-crossings k .. m; halves by periods (by time when only one) */
	const double a = tc[k], b = tc[m];
	const double mid = s->n_periods >= 2 ? tc[k + s->n_periods / 2] : 0.5 * (a + b);
	window_stats(fs, t, clf, a, b, mid, s);
	s->period_mean_over_d_u = (b - a) / (double)s->n_periods;
	s->st_zero_crossing = 1.0 / s->period_mean_over_d_u;
	if (s->n_periods >= 2) {
		double s2 = 0.0;
		for (size_t j = k; j < m; j++)
			s2 += (tc[j + 1] - tc[j] - s->period_mean_over_d_u) *
			      (tc[j + 1] - tc[j] - s->period_mean_over_d_u);
		s->period_std_over_d_u = sqrt(s2 / (double)(s->n_periods - 1));
	}

	/* Welch on the raw lift over the same window; the peak below the lift filter's cut-off
	 * (5 St), where the particle noise (f D/U of 3-10 at coarse resolution) cannot win */
	const size_t ia = first_at_or_after(t, n, a), ib = first_at_or_after(t, n, b + 0.5 * dt);
	if (ib >= ia + 8) {
		enum mps_status rc = stats_welch(fs->cl + ia, ib - ia, dt, s->period_mean_over_d_u,
						 s->filter_cutoff, &s->spectrum);
		if (rc != MPS_OK)
			return rc;
		s->st_welch = s->spectrum.peak_frequency;
		s->st_rel_diff = fabs(s->st_welch - s->st_zero_crossing) / s->st_zero_crossing;
		if (s->st_rel_diff > agree) {
			s->flags |= MPS_STATS_ST_DIFFER;
			note(s, "st_welch and st_zero_crossing differ by %.2f %% (> 1 %%): "
				"period std/mean %.2f %%, Welch resolution 1/(nperseg dt) = "
				"%.1f %% of St, %zu segments",
			     100.0 * s->st_rel_diff,
			     100.0 * s->period_std_over_d_u / s->period_mean_over_d_u,
			     100.0 / ((double)s->spectrum.nperseg * dt * s->st_zero_crossing),
			     s->spectrum.n_segments);
		}
	}
	return MPS_OK;
}

enum mps_status stats_analyse(const struct force_series *fs, double d_over_u,
			      double t_stationary_hint, struct force_stats *s)
{
	stats_reset(s);
	const size_t n = fs->n;
	if (!(d_over_u > 0.0)) {
		note(s, "D/U = %g s: must be > 0", d_over_u);
		return MPS_ERR_INPUT;
	}
	if (n < 16) {
		note(s, "%zu rows: at least 16 needed", n);
		return MPS_ERR_INPUT;
	}
	const double hint = t_stationary_hint > 0.0 ? t_stationary_hint : (double)NAN;
	enum mps_status rc = MPS_ERR_SYSTEM;
	const size_t cap = n / 2 + 1;
	double *t = malloc(n * sizeof *t), *cl1 = malloc(n * sizeof *cl1);
	double *cl5 = malloc(n * sizeof *cl5), *tc = malloc(cap * sizeof *tc);
	if (!t || !cl1 || !cl5 || !tc)
		goto done;
	for (size_t i = 0; i < n; i++)
		t[i] = fs->time_s[i] / d_over_u;
	const double dt = (t[n - 1] - t[0]) / (double)(n - 1), t_end = t[n - 1];
	rc = MPS_ERR_INPUT;
	if (!(dt > 0.0)) {
		note(s, "time does not increase");
		goto done;
	}
	for (size_t i = 0; i < n; i++) {
		if (fabs(t[i] - (t[0] + (double)i * dt)) > 0.01 * dt) {
			note(s, "time step not uniform: row %zu at t = %.10g s", i + 1,
			     fs->time_s[i]);
			goto done;
		}
	}
	for (size_t i = 1; i < n; i++) /* the uniform grid, free of the file's rounding */
		t[i] = t[0] + (double)i * dt;
	s->n_samples = n, s->dt_over_d_u = dt;
	s->t_start_over_d_u = t[0], s->t_end_over_d_u = t_end;

	double t_window = t_end - regime_window;
	if (t_window < t[0]) {
		t_window = t[0];
		s->flags |= MPS_STATS_SHORT_RECORD;
		note(s, "record of %.4g D/U is shorter than the 20 D/U regime window",
		     t_end - t[0]);
	}
	double g1;
	if ((rc = filter_or_copy(fs->cl, n, dt, screen_cut, cl1, s, &g1)) != MPS_OK)
		goto done;
	s->regime_cl_rms = window_rms(t, cl1, n, t_window, t_end);
	s->regime_upcrossings = crossings_in(t, cl1, n, t_window, t_end, tc, cap);
	/* the slope of Cd screened like Cl_1 (cl5 is free until the shedding branch): the raw
	 * slope would carry the particle noise */
	double gd;
	if ((rc = filter_or_copy(fs->cd, n, dt, screen_cut, cl5, s, &gd)) != MPS_OK)
		goto done;
	s->cd_slope_per_d_u = ls_slope(t, cl5, n, t_window, t_end);
	s->steady_reached = fabs(s->cd_slope_per_d_u) < steady_slope_max;
	s->cl_rms_last_10_d_u = window_rms(t, fs->cl, n, fmax(t[0], t_end - last_window), t_end);
	s->cl_rms_last_10_d_u_filtered =
		window_rms(t, cl1, n, fmax(t[0], t_end - last_window), t_end);

	if (s->regime_cl_rms > regime_cl_rms_max && s->regime_upcrossings >= 2) {
		s->regime = MPS_REGIME_SHEDDING;
		rc = analyse_shedding(fs, t, dt, t_window, cl1, g1, cl5, tc, hint, s);
		goto done;
	}
	s->regime = MPS_REGIME_STEADY;
	if (s->regime_cl_rms > regime_cl_rms_max)
		note(s,
		     "Cl rms %.3g > 0.02 over the last 20 D/U but %zu up-crossings: not shedding",
		     s->regime_cl_rms, s->regime_upcrossings);
	if (!s->steady_reached) {
		s->flags |= MPS_STATS_NOT_STEADY;
		note(s, "not steady: dCd/dt = %.3g per D/U over the last 20 D/U (|.| >= 1e-4)",
		     s->cd_slope_per_d_u);
	}
	double a = t_window;
	if (hint >= t_end - dt) {
		note(s, "t_stationary_hint = %.4g D/U at or after the record's end: ignored", hint);
	} else if (hint > a) {
		a = hint;
		s->flags |= MPS_STATS_HINT_USED;
		note(s, "window starts at t_stationary_hint = %.4g D/U", hint);
	}
	s->filter_cutoff = (s->flags & MPS_STATS_UNFILTERED) ? (double)NAN : screen_cut;
	window_stats(fs, t, cl1, a, t_end, 0.5 * (a + t_end), s);
	rc = MPS_OK;
done:
	free(t);
	free(cl1);
	free(cl5);
	free(tc);
	return rc;
}

void force_stats_free(struct force_stats *s)
{
	if (s)
		stats_spectrum_free(&s->spectrum);
}

const char *stats_regime_name(enum mps_regime r)
{
	return r == MPS_REGIME_SHEDDING ? "shedding" : "steady";
}
