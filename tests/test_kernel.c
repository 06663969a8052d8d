/* test_kernel.c - the MPS weight function and its lattice constants (solver/kernel.h).
 *
 * Checked against:
 *  - the table of docs/method.md section 1 (n0, lambda/l0^2, 2d/lambda for the Zhang-Wan and the
 *    standard kernel at re = 2.1, 3.1, 4.0 l0), an independent lattice summation. The table
 *    has 4 decimals (2d/lambda: 3), so a correct value can differ from it by up to 5e-5
 *    (5e-4) by rounding alone; the tolerance 1e-4 (1e-3) allows that plus as much again;
 *  - a direct sum written here over a much larger lattice (|i|,|j| <= 12), which shows that
 *    the lattice of kernel_lattice_constants is large enough: 1e-13 relative (round-off of
 *    a sum of < 50 positive terms);
 *  - counts of lattice points inside the support: 12, 28, 44 (exact integers);
 *  - analytic values: W(0) = 1/0.15 - 1, W(re) = 0, W(re - h) = 0.85 h/re + O(h^2)
 *    (continuity and the slope at the cut-off), W > 0 and decreasing on [0, re);
 *  - scaling: W depends on r/re only, so n0 is the same and lambda/l0^2 is the same at
 *    l0 = 0.004 and l0 = 1 (1e-12 relative: round-off of positions l0*sqrt(i^2+j^2)). */
#include <math.h>
#include <stdio.h>

#include "physics/kernel.h"
#include "unit.h"

struct row {
	int standard;
	double re;     /* re / l0 */
	int count;     /* lattice points with 0 < r < re */
	double n0;     /* table */
	double lambda; /* table, lambda / l0^2 */
	double two_d_over_lambda; /* table, 2d/lambda * l0^2 */
};

static const struct row table[] = {
	{0, 2.1, 12, 4.9160, 1.4156, 2.826},   {0, 3.1, 28, 13.5132, 2.6065, 1.535},
	{0, 4.0, 44, 24.5360, 4.0660, 0.984},  {1, 2.1, 12, 6.5397, 1.3884, 2.881},
	{1, 3.1, 28, 18.9764, 2.4485, 1.634},  {1, 4.0, 44, 35.6092, 3.7071, 1.079},
};

static double w_of(int standard, double r, double re)
{
	return standard ? kernel_w_standard(r, re) : kernel_w(r, re);
}

/* Direct lattice sum over |i|,|j| <= 12 (enough for re <= 12 l0), in units of l0. */
static void direct_sums(int standard, double re, double *n0, double *lambda, int *count)
{
	double sw = 0.0, sr2w = 0.0;
	int c = 0;
	for (int i = -12; i <= 12; i++) {
		for (int j = -12; j <= 12; j++) {
			if (i == 0 && j == 0)
				continue;
			double r = sqrt((double)(i * i + j * j));
			double w = w_of(standard, r, re);
			if (w > 0.0)
				c++;
			sw += w;
			sr2w += r * r * w;
		}
	}
	*n0 = sw;
	*lambda = sr2w / sw;
	*count = c;
}

static void check_table(void)
{
	for (size_t k = 0; k < sizeof table / sizeof table[0]; k++) {
		const struct row *t = &table[k];
		const char *name = t->standard ? "standard" : "Zhang-Wan";
		double n0, lambda, dn0, dlambda;
		int count;
		kernel_lattice_constants(t->re, 1.0, t->standard, &n0, &lambda);
		direct_sums(t->standard, t->re, &dn0, &dlambda, &count);
		printf("%-9s re = %.1f l0: n0 = %.6f (table %.4f), lambda/l0^2 = %.6f (table %.4f), "
		       "neighbours %d\n",
		       name, t->re, n0, t->n0, lambda, t->lambda, count);
		CHECK(fabs(n0 - t->n0) <= 1e-4, "%s re=%.1f: n0 %.6f, table %.4f", name, t->re, n0,
		      t->n0);
		CHECK(fabs(lambda - t->lambda) <= 1e-4, "%s re=%.1f: lambda %.6f, table %.4f", name,
		      t->re, lambda, t->lambda);
		CHECK(fabs(4.0 / lambda - t->two_d_over_lambda) <= 1e-3,
		      "%s re=%.1f: 2d/lambda %.4f, table %.3f", name, t->re, 4.0 / lambda,
		      t->two_d_over_lambda);
		CHECK(count == t->count, "%s re=%.1f: %d lattice points in the support, expected %d",
		      name, t->re, count, t->count);
		CHECK(fabs(n0 - dn0) <= 1e-13 * dn0, "%s re=%.1f: n0 %.15g, large lattice %.15g", name,
		      t->re, n0, dn0);
		CHECK(fabs(lambda - dlambda) <= 1e-13 * dlambda,
		      "%s re=%.1f: lambda %.15g, large lattice %.15g", name, t->re, lambda, dlambda);

		/* Scale independence: re and l0 scale together. */
		const double l0 = 0.004;
		double sn0, slambda;
		kernel_lattice_constants(t->re * l0, l0, t->standard, &sn0, &slambda);
		CHECK(fabs(sn0 - n0) <= 1e-12 * n0, "%s re=%.1f: n0 at l0=%g is %.15g, at 1 %.15g",
		      name, t->re, l0, sn0, n0);
		CHECK(fabs(slambda / (l0 * l0) - lambda) <= 1e-12 * lambda,
		      "%s re=%.1f: lambda/l0^2 at l0=%g is %.15g, at 1 %.15g", name, t->re, l0,
		      slambda / (l0 * l0), lambda);
	}
}

static void check_shape(void)
{
	const double radii[] = {2.1, 3.1, 4.0, 2.1 * 0.004};
	for (size_t k = 0; k < sizeof radii / sizeof radii[0]; k++) {
		double re = radii[k];
		double w0 = kernel_w(0.0, re);
		CHECK(fabs(w0 - (1.0 / 0.15 - 1.0)) <= 1e-14 * w0, "re=%g: W(0) = %.17g", re, w0);
		CHECK(kernel_w(re, re) == 0.0 && kernel_w(1.5 * re, re) == 0.0,
		      "re=%g: W(re) = %g, W(1.5 re) = %g", re, kernel_w(re, re),
		      kernel_w(1.5 * re, re));
		CHECK(kernel_w_standard(re, re) == 0.0 && kernel_w_standard(2.0 * re, re) == 0.0,
		      "re=%g: standard W(re) = %g", re, kernel_w_standard(re, re));
		/* W(re - h) = re/(re - 0.85 h) - 1 = (0.85 h/re) / (1 - 0.85 h/re): relative
		 * deviation from the linear term 0.85 h/re is 8.5e-8 here, and the cancellation
		 * in "... - 1" costs eps/(0.85e-7) ~ 3e-9; 1e-6 covers both. */
		double h = 1e-7 * re;
		double wh = kernel_w(re - h, re);
		CHECK(fabs(wh / (0.85 * h / re) - 1.0) <= 1e-6,
		      "re=%g: W(re - h) = %.17g, expected 0.85 h/re = %.17g", re, wh, 0.85 * h / re);
		/* Positive and strictly decreasing on [0, re). */
		int ok = 1;
		double prev = w0;
		for (int s = 1; s < 1000; s++) {
			double w = kernel_w(re * s / 1000.0, re);
			ok = ok && w > 0.0 && w < prev;
			prev = w;
		}
		CHECK(ok, "re=%g: W not positive and decreasing on [0, re)", re);
		/* Independent of the scale: W(r; re) = W(r/re; 1). */
		double r = 0.37 * re;
		CHECK(fabs(kernel_w(r, re) - kernel_w(0.37, 1.0)) <= 1e-14 * kernel_w(0.37, 1.0),
		      "re=%g: W(0.37 re; re) = %.17g differs from W(0.37; 1)", re, kernel_w(r, re));
	}
}

int main(void)
{
	check_table();
	check_shape();
	return unit_report();
}
