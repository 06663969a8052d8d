/* test_operators.c - MPS number density, gradient, divergence, Laplacian (solver/operators.c).
 *
 * Fixture: a 41 x 41 square lattice of fluid particles, spacing l0 = 0.01, centred on the
 * origin, in a non-periodic box, neighbour lists with cut-off 4.0 l0 + 0.5 l0 skin (enough for
 * every radius tested). "Interior" = at least ceil(re/l0) + 1 layers from the lattice edge,
 * so every particle within re of it exists (also after the +/-0.1 l0 perturbation).
 *
 * Perfect lattice, checked against the lattice sums and exact calculus:
 *  - n_i = n0 of kernel_lattice_constants, 1e-12 relative (same terms, other summation order
 *    and positions rounded to ~1e-17 m);
 *  - plain and minimum-pressure gradient of f = a + b x + c y equal (b, c): the moment matrix
 *    d/n0 sum W r r^T / r^2 is the identity by the lattice's 90-degree symmetry, and the extra
 *    term of the minimum form, (f_i - fhat) d/n0 sum W r / r^2, vanishes by point symmetry.
 *    1e-10 relative: the differences f_j - f_i ~ 0.03 carry round-off ~1e-16 of |f| ~ 2;
 *  - divergence of u = (a1 x + a2 y, a3 x + a4 y) equals a1 + a4, 1e-10 relative (same);
 *  - Laplacian of q = x^2 + 3 y^2 + x y equals 8 for re = 2.1, 3.1, 4.0 l0 with that re's
 *    n0 and lambda: sum W r_x^2 = sum W r_y^2 = lambda n0 / 2 on the lattice, odd moments
 *    vanish. 1e-9 relative: the linear part of q_j - q_i (~0.02) cancels in the sum (~0.01).
 * Perturbed lattice (every coordinate moved by uniform +/- 0.1 l0, fixed seed): the errors
 * are bounded by observed values (see check_perturbed) and shown to be first order in the
 * perturbation amplitude.
 * Oracle: on a perturbed lattice, every operator at every particle equals a direct O(N^2)
 * evaluation of the formula of operators.h written here, 1e-12 relative.
 * Corrected divergence: exact (1e-10) for the linear field on perturbed lattices, interior
 * and one-sided edges, where the plain form is visibly off.
 * Higher-order divergence (Khayyer & Gotoh's HS source, docs/method.md 6.7), normalised
 * by the lattice moment of kernel.h: exact (1e-10) for the linear field on the perfect
 * lattice at re = 2.1 and 3.1 l0 (not 4.0, where lattice points sit on the cut-off and the
 * weight -W' jumps there from 0.85/re to 0); on the lattice perturbed by 0.1 l0 bounded by
 * twice the observed error. The error is not first order in the perturbation: neighbours
 * that cross the cut-off switch a finite weight on or off (observed 0.21 / 0.019 at 0.1 /
 * 0.05 l0 for re = 2.1, 0.14 / 0.11 for 3.1; the plain divergence's 0.14 at 0.1 l0).
 * Selection masks: excluding a row of MPS_DUMMY particles from `over` lowers n_i by exactly
 * the weights of that row (a direct sum written here), and `at` leaves other slots untouched. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "physics/kernel.h"
#include "physics/neighbours.h"
#include "physics/operators.h"
#include "physics/particles.h"
#include "unit.h"

#define SIDE 41
#define NP (SIDE * SIDE)
#define MAX_PER 128
/* twice the observed error of the higher-order divergence on the lattice perturbed by 0.1 l0 */
#define HS_BOUND_21 0.42
#define HS_BOUND_31 0.28

static const double l0 = 0.01;
static const double radii[] = {2.1, 3.1, 4.0}; /* re / l0 */

/* Lattice index (i, j) of slot k, and whether it is at least `margin` layers inside. */
static int inside(size_t k, int margin)
{
	int i = (int)(k % SIDE), j = (int)(k / SIDE);
	return i >= margin && j >= margin && i < SIDE - margin && j < SIDE - margin;
}

static int margin_of(double re)
{
	return (int)ceil(re) + 1;
}

/* Fill p with the lattice, each coordinate displaced by amp * l0 * xi, xi uniform in [-1, 1]
 * (amp = 0: the perfect lattice); the random numbers depend only on the seed, not on amp. */
static void make_lattice(struct particles *p, double amp, uint64_t seed)
{
	p->count = 0;
	for (int j = 0; j < SIDE; j++) {
		for (int i = 0; i < SIDE; i++) {
			double x = (i - SIDE / 2) * l0 + amp * l0 * uniform_pm1(&seed);
			double y = (j - SIDE / 2) * l0 + amp * l0 * uniform_pm1(&seed);
			size_t idx;
			if (particles_add(p, x, y, MPS_FLUID, MPS_WALL_NONE, &idx) != MPS_OK)
				abort();
		}
	}
}

static struct neighbours *make_neighbours(const struct particles *p)
{
	struct box box = {0, 0, -0.3, -0.3, 0.6, 0.6};
	struct neighbours *nb = NULL;
	size_t worst = 0;
	if (neighbours_create(&box, 4.5 * l0, NP, MAX_PER, &nb) != MPS_OK ||
	    neighbours_build(nb, p, &worst) != MPS_OK)
		abort();
	return nb;
}

/* Fields: f linear, (u, v) linear, q quadratic with lap q = 8. */
static const double fa = 1.3, fb = 2.7, fc = -0.9;
static const double a1 = 0.7, a2 = -1.9, a3 = 2.3, a4 = 0.4;

static void fill_fields(const struct particles *p, double *f, double *u, double *v, double *q)
{
	for (size_t k = 0; k < p->count; k++) {
		double x = p->x[k], y = p->y[k];
		f[k] = fa + fb * x + fc * y;
		u[k] = a1 * x + a2 * y;
		v[k] = a3 * x + a4 * y;
		q[k] = x * x + 3.0 * y * y + x * y;
	}
}

/* Largest relative errors over the interior of one lattice, for one radius. */
struct errors {
	double n, grad, grad_min, div, lap;
	double lap_lin; /* |lap f| l0 / |grad f| for the linear f (exact value 0) */
};

static struct errors measure(const struct particles *p, const struct neighbours *nb, double re_l0)
{
	static double f[NP], u[NP], v[NP], q[NP], out[NP], gx[NP], gy[NP];
	const double re = re_l0 * l0;
	const struct op_sel all = {MPS_MASK_ACTIVE, MPS_MASK_ACTIVE, NULL};
	const double gnorm = hypot(fb, fc), div_exact = a1 + a4, lap_exact = 8.0;
	double n0, lambda;
	kernel_lattice_constants(re, l0, 0, &n0, &lambda);
	fill_fields(p, f, u, v, q);
	struct errors e = {0, 0, 0, 0, 0, 0};
	const int m = margin_of(re_l0);

	op_number_density(p, nb, OP_UNIFORM(re), all, out);
	for (size_t k = 0; k < p->count; k++)
		if (inside(k, m))
			e.n = fmax(e.n, fabs(out[k] - n0) / n0);
	op_gradient(p, nb, OP_UNIFORM(re), OP_UNIFORM(n0), all, f, 0, 0, gx, gy);
	for (size_t k = 0; k < p->count; k++)
		if (inside(k, m))
			e.grad = fmax(e.grad, hypot(gx[k] - fb, gy[k] - fc) / gnorm);
	op_gradient(p, nb, OP_UNIFORM(re), OP_UNIFORM(n0), all, f, 1, 0, gx, gy);
	for (size_t k = 0; k < p->count; k++)
		if (inside(k, m))
			e.grad_min = fmax(e.grad_min, hypot(gx[k] - fb, gy[k] - fc) / gnorm);
	op_divergence(p, nb, OP_UNIFORM(re), OP_UNIFORM(n0), all, 0, u, v, out);
	for (size_t k = 0; k < p->count; k++)
		if (inside(k, m))
			e.div = fmax(e.div, fabs(out[k] - div_exact) / fabs(div_exact));
	op_laplacian(p, nb, OP_UNIFORM(re), OP_UNIFORM(n0), OP_UNIFORM(lambda), all, q, out);
	for (size_t k = 0; k < p->count; k++)
		if (inside(k, m))
			e.lap = fmax(e.lap, fabs(out[k] - lap_exact) / lap_exact);
	op_laplacian(p, nb, OP_UNIFORM(re), OP_UNIFORM(n0), OP_UNIFORM(lambda), all, f, out);
	for (size_t k = 0; k < p->count; k++)
		if (inside(k, m))
			e.lap_lin = fmax(e.lap_lin, fabs(out[k]) * l0 / gnorm);
	return e;
}

static void check_lattice(struct particles *p)
{
	make_lattice(p, 0.0, 1);
	struct neighbours *nb = make_neighbours(p);
	for (size_t r = 0; r < sizeof radii / sizeof radii[0]; r++) {
		struct errors e = measure(p, nb, radii[r]);
		printf("lattice re = %.1f l0: rel. errors n %.1e, grad %.1e, grad_min %.1e, "
		       "div %.1e, lap %.1e, lap(linear) l0/|grad| %.1e\n",
		       radii[r], e.n, e.grad, e.grad_min, e.div, e.lap, e.lap_lin);
		CHECK(e.n <= 1e-12, "re=%.1f: number density off n0 by %.3g (relative)", radii[r], e.n);
		CHECK(e.grad <= 1e-10, "re=%.1f: gradient of a linear field off by %.3g", radii[r],
		      e.grad);
		CHECK(e.grad_min <= 1e-10, "re=%.1f: minimum gradient of a linear field off by %.3g",
		      radii[r], e.grad_min);
		CHECK(e.div <= 1e-10, "re=%.1f: divergence of a linear field off by %.3g", radii[r],
		      e.div);
		CHECK(e.lap <= 1e-9, "re=%.1f: Laplacian of a quadratic off by %.3g", radii[r], e.lap);
		/* The same cancellation as for the quadratic, scaled by l0/|grad f|: 1e-10. */
		CHECK(e.lap_lin <= 1e-10, "re=%.1f: Laplacian of a linear field %.3g |grad f|/l0",
		      radii[r], e.lap_lin);
	}
	neighbours_destroy(&nb);
}

/* Perturbed lattice, displacement amplitude eps = 0.1 l0 per coordinate, seed 12345.
 *
 * Why the errors are first order in eps: each operator is a weighted sum over r_ij of smooth
 * functions of r_ij, so moving the particles by O(eps) changes it by O(eps/l0) relative to
 * its terms; on the lattice the zeroth-order errors cancel by symmetry, and the random
 * displacements do not restore that symmetry, so nothing cancels the first-order term:
 *  - gradient and divergence: the moment matrix M = d/n0 sum W r r^T / r^2 becomes
 *    I + O(eps/l0), so the error of a linear field is (M - I) grad f, relative O(eps/l0);
 *  - minimum-pressure gradient: adds (f_i - fhat) d/n0 sum W r / r^2, with f_i - fhat
 *    ~ |grad f| re and sum W r / r^2 ~ n0 eps / l0^2, i.e. relative O(re eps / l0^2), larger
 *    (the form is meant to be repulsive, not accurate);
 *  - Laplacian: 2d/(lambda n0) sum W (f_j - f_i) of a linear f is 2d/(lambda n0) grad f .
 *    sum W r_ij ~ |grad f| eps / l0^2, not 0: at fixed eps/l0 it grows like 1/l0 (the MPS
 *    Laplacian is inconsistent under disorder). "lap(linear)" reports it as |lap f| l0/|grad f|
 *    (O(eps/l0)). For q the same term appears with |grad q| up to ~1.2 at the corners of the
 *    interior, against lap q = 8, plus the O(eps/l0) error of sum W r r^T.
 * The bounds below are OBSERVED ones, about twice the values measured with this seed
 * (measured max relative error over the interior, re = 2.1 / 3.1 / 4.0 l0):
 *    gradient               0.204 / 0.0949 / 0.0685   bound 0.40 / 0.19 / 0.14
 *    minimum gradient       0.864 / 0.649  / 0.540    bound 1.7  / 1.3  / 1.1
 *    divergence             0.132 / 0.0684 / 0.0424   bound 0.26 / 0.14 / 0.085
 *    Laplacian of q         3.24  / 0.779  / 0.349    bound 6.5  / 1.6  / 0.70
 *    lap(linear) l0/|grad|  0.277 / 0.0949 / 0.0429   bound 0.55 / 0.19 / 0.086
 * First order is checked, not only claimed: the same random draws at eps/2 must give errors
 * between 0.35 and 0.65 of those at eps (1/2 for a first-order error; measured 0.45-0.52). */
static void check_perturbed(struct particles *p)
{
	static const double bound[3][5] = {{0.40, 1.7, 0.26, 6.5, 0.55},
					   {0.19, 1.3, 0.14, 1.6, 0.19},
					   {0.14, 1.1, 0.085, 0.70, 0.086}};
	const char *names[5] = {"gradient", "minimum gradient", "divergence", "Laplacian",
				"Laplacian of a linear field"};
	for (size_t r = 0; r < sizeof radii / sizeof radii[0]; r++) {
		make_lattice(p, 0.1, 12345);
		struct neighbours *nb = make_neighbours(p);
		struct errors e = measure(p, nb, radii[r]);
		neighbours_destroy(&nb);
		make_lattice(p, 0.05, 12345);
		nb = make_neighbours(p);
		struct errors h = measure(p, nb, radii[r]);
		neighbours_destroy(&nb);
		const double full[5] = {e.grad, e.grad_min, e.div, e.lap, e.lap_lin};
		const double half[5] = {h.grad, h.grad_min, h.div, h.lap, h.lap_lin};
		printf("perturbed 0.1 l0, re = %.1f l0: rel. errors grad %.3g, grad_min %.3g, "
		       "div %.3g, lap %.3g, lap(linear) %.3g; ratio at 0.05 l0 %.2f %.2f %.2f %.2f "
		       "%.2f\n",
		       radii[r], full[0], full[1], full[2], full[3], full[4], half[0] / full[0],
		       half[1] / full[1], half[2] / full[2], half[3] / full[3], half[4] / full[4]);
		for (int k = 0; k < 5; k++) {
			CHECK(full[k] <= bound[r][k], "re=%.1f: perturbed %s error %.3g > bound %.3g",
			      radii[r], names[k], full[k], bound[r][k]);
			double ratio = half[k] / full[k];
			CHECK(ratio >= 0.35 && ratio <= 0.65,
			      "re=%.1f: %s error ratio eps/2 : eps = %.3f, not first order", radii[r],
			      names[k], ratio);
		}
	}
}

/* Oracle on the perturbed lattice (every particle, edges included): the four formulas of
 * operators.h evaluated here by a direct double loop over all particles (no neighbour
 * lists). Tolerance 1e-12 of each operator's scale (n0; |grad f|; |a1 + a4|; 8): same terms,
 * other summation order. This is what pins the minimum-pressure form, which on the perfect
 * lattice equals the plain one whatever fhat is. */
static void check_oracle(struct particles *p)
{
	static double f[NP], u[NP], v[NP], q[NP], n[NP], gx[NP], gy[NP], gmx[NP], gmy[NP];
	static double div[NP], lap[NP];
	const struct op_sel all = {MPS_MASK_ACTIVE, MPS_MASK_ACTIVE, NULL};
	const double re = 2.1 * l0;
	double n0, lambda;
	kernel_lattice_constants(re, l0, 0, &n0, &lambda);
	make_lattice(p, 0.1, 777);
	struct neighbours *nb = make_neighbours(p);
	fill_fields(p, f, u, v, q);
	op_number_density(p, nb, OP_UNIFORM(re), all, n);
	op_gradient(p, nb, OP_UNIFORM(re), OP_UNIFORM(n0), all, f, 0, 0, gx, gy);
	op_gradient(p, nb, OP_UNIFORM(re), OP_UNIFORM(n0), all, f, 1, 0, gmx, gmy);
	op_divergence(p, nb, OP_UNIFORM(re), OP_UNIFORM(n0), all, 0, u, v, div);
	op_laplacian(p, nb, OP_UNIFORM(re), OP_UNIFORM(n0), OP_UNIFORM(lambda), all, q, lap);
	double e[5] = {0, 0, 0, 0, 0};
	for (size_t i = 0; i < p->count; i++) {
		double fhat = f[i];
		for (size_t j = 0; j < p->count; j++)
			if (j != i && hypot(p->x[j] - p->x[i], p->y[j] - p->y[i]) < re)
				fhat = fmin(fhat, f[j]);
		double sn = 0, sgx = 0, sgy = 0, smx = 0, smy = 0, sd = 0, sl = 0;
		for (size_t j = 0; j < p->count; j++) {
			double dx = p->x[j] - p->x[i], dy = p->y[j] - p->y[i];
			double r = hypot(dx, dy);
			if (j == i || r >= re)
				continue;
			double w = kernel_w(r, re);
			sn += w;
			sgx += (f[j] - f[i]) * dx / (r * r) * w;
			sgy += (f[j] - f[i]) * dy / (r * r) * w;
			smx += (f[j] - fhat) * dx / (r * r) * w;
			smy += (f[j] - fhat) * dy / (r * r) * w;
			sd += (dx * (u[j] - u[i]) + dy * (v[j] - v[i])) / (r * r) * w;
			sl += w * (q[j] - q[i]);
		}
		e[0] = fmax(e[0], fabs(n[i] - sn) / n0);
		e[1] = fmax(e[1], hypot(gx[i] - 2.0 / n0 * sgx, gy[i] - 2.0 / n0 * sgy) /
					  hypot(fb, fc));
		e[2] = fmax(e[2], hypot(gmx[i] - 2.0 / n0 * smx, gmy[i] - 2.0 / n0 * smy) /
					  hypot(fb, fc));
		e[3] = fmax(e[3], fabs(div[i] - 2.0 / n0 * sd) / fabs(a1 + a4));
		e[4] = fmax(e[4], fabs(lap[i] - 4.0 / (lambda * n0) * sl) / 8.0);
	}
	printf("oracle, perturbed lattice, re = 2.1 l0: deviations n %.1e, grad %.1e, "
	       "grad_min %.1e, div %.1e, lap %.1e\n",
	       e[0], e[1], e[2], e[3], e[4]);
	const char *names[5] = {"number density", "gradient", "minimum gradient", "divergence",
				"Laplacian"};
	for (int k = 0; k < 5; k++)
		CHECK(e[k] <= 1e-12, "%s differs from the direct sum by %.3g", names[k], e[k]);
	neighbours_destroy(&nb);
}

/* Row j = SIDE/2 + 1 becomes MPS_DUMMY. For fluid i, n_i summed over fluid only must equal
 * n_i over all active particles minus sum over the dummy row of W(r_ij), the latter summed
 * here directly over all dummies (no neighbour list). Tolerance 1e-13 n0: the two sides
 * add the same < 50 terms of size <= 6 in different orders. */
static void check_masks(struct particles *p)
{
	static double n_all[NP], n_fluid[NP];
	const double re = 2.1 * l0;
	double n0, lambda;
	kernel_lattice_constants(re, l0, 0, &n0, &lambda);
	make_lattice(p, 0.0, 1);
	for (size_t k = 0; k < p->count; k++)
		if (k / SIDE == SIDE / 2 + 1)
			p->type[k] = MPS_DUMMY;
	struct neighbours *nb = make_neighbours(p);
	for (size_t k = 0; k < p->count; k++)
		n_all[k] = n_fluid[k] = -1.0;
	op_number_density(p, nb, OP_UNIFORM(re), (struct op_sel){MPS_MASK_ACTIVE, MPS_MASK_ACTIVE, NULL}, n_all);
	op_number_density(p, nb, OP_UNIFORM(re), (struct op_sel){MPS_MASK(MPS_FLUID), MPS_MASK(MPS_FLUID), NULL},
			  n_fluid);
	double worst = 0.0;
	int untouched = 1, changed = 0;
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] != MPS_FLUID) {
			untouched = untouched && n_fluid[i] == -1.0;
			continue;
		}
		double excluded = 0.0;
		for (size_t j = 0; j < p->count; j++)
			if (p->type[j] == MPS_DUMMY)
				excluded += kernel_w(hypot(p->x[j] - p->x[i], p->y[j] - p->y[i]), re);
		worst = fmax(worst, fabs(n_all[i] - n_fluid[i] - excluded));
		changed += excluded > 0.0;
	}
	printf("masks: %d fluid particles lose dummy weights, max deviation %.1e\n", changed,
	       worst);
	CHECK(worst <= 1e-13 * n0, "masked number density off the excluded weights by %.3g",
	      worst);
	CHECK(changed == 4 * SIDE, "%d fluid particles see the dummy row, expected %d", changed,
	      4 * SIDE);
	CHECK(untouched, "op_number_density wrote slots outside its `at` mask");
	neighbours_destroy(&nb);
}

/* The corrected divergence and gradient (corrective matrix, docs/method.md 6.2) are exact for a
 * linear field (the gradient without the minimum: with it, checked against a brute-force
 * M^-1 S of the minimum form, 1e-12). The corrected divergence is exact for a linear field
 * on any stencil it can invert: on the +/-0.1 l0 and +/-0.3 l0 perturbed lattices, at every
 * interior particle, and (at 0.1 l0) at edge particles whose stencil is one-sided (a half
 * neighbourhood: the moment matrix is still invertible there; at 0.3 l0 some of them fall
 * below the determinant 1/4 and take the plain form, by design). Tolerance 1e-10 of a1 + a4
 * (round-off of the differences, as above). The plain form misses it by far more (> 1e-3 at
 * 0.1 l0), so the check is not met by construction. */
static void check_corrected(struct particles *p)
{
	static double f[NP], u[NP], v[NP], q[NP], div[NP], plain[NP];
	static double gx[NP], gy[NP], gpx[NP], gpy[NP], gmx[NP], gmy[NP];
	const struct op_sel all = {MPS_MASK_ACTIVE, MPS_MASK_ACTIVE, NULL};
	const double re = 2.1 * l0, amps[2] = {0.1, 0.3};
	double n0, lambda;
	kernel_lattice_constants(re, l0, 0, &n0, &lambda);
	for (int a = 0; a < 2; a++) {
		make_lattice(p, amps[a], 4242);
		struct neighbours *nb = make_neighbours(p);
		fill_fields(p, f, u, v, q);
		op_divergence(p, nb, OP_UNIFORM(re), OP_UNIFORM(n0), all, 1, u, v, div);
		op_divergence(p, nb, OP_UNIFORM(re), OP_UNIFORM(n0), all, 0, u, v, plain);
		double e = 0.0, ep = 0.0, eedge = 0.0;
		for (size_t i = 0; i < p->count; i++) {
			int col = (int)(i % SIDE), row = (int)(i / SIDE);
			int inner = col >= margin_of(re) && col < SIDE - margin_of(re) &&
				    row >= margin_of(re) && row < SIDE - margin_of(re);
			double err = fabs(div[i] - (a1 + a4)) / fabs(a1 + a4);
			if (inner) {
				e = fmax(e, err);
				ep = fmax(ep, fabs(plain[i] - (a1 + a4)) / fabs(a1 + a4));
			} else if ((col == 0 || col == SIDE - 1) && row > 3 && row < SIDE - 4) {
				eedge = fmax(eedge, err); /* one-sided in x */
			}
		}
		printf("corrected divergence, perturbed +/-%.1f l0: interior %.1e (plain %.1e), "
		       "one-sided edge %.1e\n", amps[a], e, ep, eedge);
		CHECK(e < 1e-10, "corrected divergence, +/-%.1f l0: interior error %.3g", amps[a], e);
		if (a == 0) /* at 0.3 l0 some edge stencils fall below det 1/4: the plain fallback */
			CHECK(eedge < 1e-10, "corrected divergence, +/-%.1f l0: edge error %.3g",
			      amps[a], eedge);
		CHECK(ep > 1e-3, "plain divergence, +/-%.1f l0: error %.3g should be visible",
		      amps[a], ep);

		/* the corrected gradient: exact for the linear f at every interior particle; the
		 * corrective matrix on the minimum form against a brute-force M^-1 S */
		op_gradient(p, nb, OP_UNIFORM(re), OP_UNIFORM(n0), all, f, 0, 1, gx, gy);
		op_gradient(p, nb, OP_UNIFORM(re), OP_UNIFORM(n0), all, f, 0, 0, gpx, gpy);
		op_gradient(p, nb, OP_UNIFORM(re), OP_UNIFORM(n0), all, f, 1, 1, gmx, gmy);
		const double gnorm = hypot(fb, fc);
		double eg = 0.0, egp = 0.0, egm = 0.0;
		for (size_t i = 0; i < p->count; i++) {
			int col = (int)(i % SIDE), row = (int)(i / SIDE);
			if (!(col >= margin_of(re) && col < SIDE - margin_of(re) &&
			      row >= margin_of(re) && row < SIDE - margin_of(re)))
				continue;
			eg = fmax(eg, hypot(gx[i] - fb, gy[i] - fc) / gnorm);
			egp = fmax(egp, hypot(gpx[i] - fb, gpy[i] - fc) / gnorm);
			double fhat = f[i], sx = 0, sy = 0, mxx = 0, mxy = 0, myy = 0;
			for (size_t j = 0; j < p->count; j++)
				if (j != i && hypot(p->x[j] - p->x[i], p->y[j] - p->y[i]) < re)
					fhat = fmin(fhat, f[j]);
			for (size_t j = 0; j < p->count; j++) {
				double dx = p->x[j] - p->x[i], dy = p->y[j] - p->y[i];
				double r = hypot(dx, dy);
				if (j == i || r >= re)
					continue;
				double w = kernel_w(r, re) / (r * r);
				sx += w * (f[j] - fhat) * dx, sy += w * (f[j] - fhat) * dy;
				mxx += w * dx * dx, mxy += w * dx * dy, myy += w * dy * dy;
			}
			double det = mxx * myy - mxy * mxy;
			double wx = (myy * sx - mxy * sy) / det, wy = (mxx * sy - mxy * sx) / det;
			egm = fmax(egm, hypot(gmx[i] - wx, gmy[i] - wy) / hypot(wx, wy));
		}
		printf("corrected gradient, perturbed +/-%.1f l0: interior %.1e (plain %.1e); "
		       "corrected minimum form against brute force %.1e\n", amps[a], eg, egp, egm);
		CHECK(eg < 1e-10, "corrected gradient, +/-%.1f l0: interior error %.3g", amps[a], eg);
		CHECK(egp > 1e-3, "plain gradient, +/-%.1f l0: error %.3g should be visible", amps[a],
		      egp);
		CHECK(egm < 1e-12, "corrected minimum gradient, +/-%.1f l0: %.3g from brute force",
		      amps[a], egm);
		neighbours_destroy(&nb);
	}
}

static double hs_error(struct particles *p, double amp, double re_l0)
{
	static double f[NP], u[NP], v[NP], q[NP], out[NP];
	make_lattice(p, amp, 3);
	struct neighbours *nb = make_neighbours(p);
	const double re = re_l0 * l0;
	double hl, hs;
	kernel_lattice_moments(re, l0, &hl, &hs);
	fill_fields(p, f, u, v, q);
	const struct op_sel all = {MPS_MASK_ACTIVE, MPS_MASK_ACTIVE, NULL};
	op_divergence_higher_order(p, nb, re, 2.0 / hs, all, 0, u, v, out);
	double e = 0.0;
	for (size_t k = 0; k < p->count; k++)
		if (inside(k, margin_of(re_l0)))
			e = fmax(e, fabs(out[k] - (a1 + a4)) / fabs(a1 + a4));
	neighbours_destroy(&nb);
	return e;
}

static void check_higher_order_divergence(struct particles *p)
{
	const double hs_radii[] = {2.1, 3.1}, bound[] = {HS_BOUND_21, HS_BOUND_31};
	for (size_t r = 0; r < 2; r++) {
		double e0 = hs_error(p, 0.0, hs_radii[r]), e1 = hs_error(p, 0.1, hs_radii[r]);
		double e2 = hs_error(p, 0.05, hs_radii[r]);
		printf("higher-order divergence re = %.1f l0: linear field, perfect lattice %.1e, "
		       "perturbed 0.1 / 0.05 l0 %.3f / %.3f\n", hs_radii[r], e0, e1, e2);
		CHECK(e0 <= 1e-10, "re=%.1f: HS divergence of a linear field off by %.3g", hs_radii[r],
		      e0);
		CHECK(e1 <= bound[r], "re=%.1f: HS error %.3g above %.3g", hs_radii[r], e1, bound[r]);
	}
}

int main(void)
{
	struct particles *p = NULL;
	if (particles_create(NP, &p) != MPS_OK)
		return 1;
	check_lattice(p);
	check_perturbed(p);
	check_oracle(p);
	check_corrected(p);
	check_higher_order_divergence(p);
	check_masks(p);
	particles_destroy(&p);
	return unit_report();
}
