/* filter.c - the zero-phase low-pass of the force statistics (see filter.h;
 * docs/statistics.md, "Building blocks"). f in U/D, t in D/U when called by the rule.
 *
 * Analog Butterworth order 4, H(s) = prod_{k=1,2} 1 / (s^2 + s/Q_k + 1) with s in units of
 * the cut-off, 1/Q_k = 2 cos((2k - 1) pi / 8); bilinear transform
 * s = (2/dt)(1 - z^-1)/(1 + z^-1) prewarped, w_c = (2/dt) g, g = tan(pi f_c dt), so that
 * |H(f)|^2 = 1/(1 + (tan(pi f dt)/g)^8) exactly. Each section is realised as the
 * trapezoidal state-variable filter (same transfer function as the direct-form biquad
 * b = g^2/a0 [1 2 1], a = [1, 2 (g^2 - 1)/a0, (1 - g/Q + g^2)/a0], a0 = 1 + g/Q + g^2):
 * a1 = 1/(1 + g (g + 1/Q)), a2 = g a1, a3 = g a2. Run forward then backward: |H|^2, zero
 * phase, |H(10 f_c)|^2 < 1e-8. Ends: odd reflection x[-j] = 2 a_0 - x[j] over
 * 4/(f_c dt) samples and steady-state initial conditions, about a_0 the value at t_0 of
 * the least-squares parabola through the first 1/(f_c dt) samples (and likewise at the
 * other end): the noise of the end sample itself, which an anchor at x[0] mirrors into the
 * whole pad (SciPy's padtype='odd'), is averaged out (that anchor put 0.01-0.3 of
 * particle noise into the last 2 D/U of low-passed Re = 40 lift records), while smooth
 * signals keep a continuous pad (a line's fit residual would be 0.13 A for a sine at
 * f_c/5; the parabola's is 0.01 A). The first and last 4/f_c of a filtered record still
 * carry the reflection's error (up to ~(f/f_c)^2 of the amplitude at f, decaying as
 * exp(-0.38 2 pi f_c t)), so the rule uses filtered crossings only away from the ends.
 *
 * Sources: scipy.signal.butter / sosfiltfilt / sosfilt_zi (SciPy 1.10 documentation) fix
 * the reference semantics (checked during development: with the pad anchored at the end
 * samples, the filter agreed with sosfiltfilt(butter(4, f_c, output='sos'), padtype='odd',
 * padlen=4/(f_c dt)) to 4e-13); Oppenheim & Schafer, Discrete-Time Signal Processing
 * (bilinear transform, prewarping); A. Simper, "Linear trapezoidal integrated SVF" (Cytomic
 * technical paper, 2013) and V. Zavalishin, The Art of VA Filter Design (the state-variable
 * form). No code was copied. */
#include "analysis/filter.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

static const double pi = 3.14159265358979323846;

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
