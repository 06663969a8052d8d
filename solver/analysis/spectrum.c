/* spectrum.c - the Welch power spectral density and its refined peak (see spectrum.h;
 * docs/statistics.md, "Building blocks"). The only file that includes fftw3.h.
 *
 * P(f_k) = 2 / (K fs sum w^2) sum_segments |sum_j w_j (x_j - xbar) e^{-2 pi i jk/nfft}|^2
 * (one-sided density; DC and Nyquist not doubled), w the periodic Hann window,
 * nfft = 8 nperseg. Peak: k the largest bin, delta = (l_{k-1} - l_{k+1}) /
 * (2 (l_{k-1} - 2 l_k + l_{k+1})) with l = ln P, f = (k + delta)/(nfft dt).
 *
 * Accuracy of the peak for a pure sine: the parabola through ln P of the Hann main lobe
 * zero-padded x8 is biased by at most 2e-4 padded bins (6e-6 relative at 4 periods per
 * segment); the larger error is the leak of the negative-frequency image, 2P segment bins
 * away, through the Hann side lobes (falling as bin^-3): 3.8e-4 relative at P = 4 periods
 * per segment, 2.3e-5 at P = 8, scaling as P^-4. Hence 8 periods per segment when the
 * record has 16 or more.
 *
 * Sources: scipy.signal.welch (SciPy 1.10 documentation) fixes the reference semantics
 * (checked during development: the PSD agreed with welch(...) to 1e-15); J. O. Smith,
 * Spectral Audio Signal Processing (quadratic interpolation of spectral peaks on a log
 * scale). No code was copied. */
#include "analysis/spectrum.h"

#include <fftw3.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const double pi = 3.14159265358979323846;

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
