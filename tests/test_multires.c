/* test_multires.c - particles of two sizes in one system (solver/physics/multires.c, the
 * per-particle PPE weights of ppe.c): the unit tests of docs/method.md 10.
 *
 * Fixture: a two-level lattice on [-24 h, 24 h]^2, h = 0.01 m: fine particles (spacing h) on
 * the cell centres of the zone [-8 h, 8 h]^2, coarse ones (2 h) on the centres of the 2 h
 * cells outside it (the zone's edges lie on coarse cell edges, so the two lattices tile the
 * square without gap or overlap: 256 fine + 512 coarse). Beside it the uniform fine lattice
 * of the same square (2304 particles, spacing h), the reference the issue names. Optionally
 * every coordinate moved by uniform +/- 0.1 of the particle's own spacing (fixed seed).
 * "Full" particles: those whose every partner within reach exists, at least the coarse
 * Laplacian's reach 6.2 h plus a coarse spacing from the outer edge (|x|, |y| < 15.8 h).
 * "Interface": full particles within the larger pair radius of the zone's edge.
 *
 * Oracles and tolerances:
 *  - the neighbour search with mixed radii (MR_PAIRS over lists of cut-off 6.7 h) yields for
 *    every particle exactly the pairs r_ij < re_ij of an O(N^2) search, on the perturbed
 *    lattice (count and the sum of partner slots);
 *  - number density against a direct O(N^2) sum of the formula of multires.h, 1e-12 relative;
 *    on the one-size lattice it equals kernel_lattice_constants' n0 (1e-12);
 *  - gradient of f = a + b x + c y and divergence of a linear u: exact at every full particle,
 *    interface included, perfect and perturbed lattices; the largest error relative to the
 *    exact value is at most twice the uniform fine lattice's (both at round-off: a floor of
 *    1e-12 stands for round-off, the differences f_j - f_i carry ~1e-16 of |f|);
 *  - Laplacian of q = x^2 + 3 y^2 + x y + linear (lap q = 8): likewise exact, with a floor
 *    of 1e-9 for round-off (a second derivative from differences of ~1e-2);
 *  - that the interface is a real test: the uniform MPS Laplacian (lattice n0 and lambda of
 *    the particle's own size, the pair radius, volume weights) is off there by more than 5 %
 *    at the coarse side, where the exact forms above are not;
 *  - the PPE with per-particle radius and volume (ppe.h): symmetric entry by entry (to the
 *    bit), CHOLMOD factorises it (positive definite) and CG agrees with it to 1e-8; on the
 *    perfect two-level lattice, P = x^2 + y^2 (its source from each row's local second
 *    moment) satisfies to 1e-9 of the source every row with only particles of its size
 *    within the largest reach (6.2 h) and its whole stencil inside the square;
 *    the rows at the size change are not consistent (measured, printed: up to 2.4 times
 *    their source), and the solution's error, 0.22 of P's range when written, is held
 *    below twice that as a regression bound; eight defect corrections with the consistent
 *    operator (the least-squares Laplacian times the row factor; docs/method.md 10.3)
 *    bring P within 1e-3 of its range and grad P within 2 % (measured 1.5e-4 and 0.97 %);
 *    BiCGSTAB on that operator preconditioned by the symmetric solve, three iterations
 *    (seven solves), within 1e-3 (measured 1.0e-4, where a fourth stays: K's own error);
 *  - split and merge: volume, momentum (sum V u, sum V v) and the volume-weighted centre
 *    conserved to 1e-14 relative; children on the corners of a square of side l/2; new
 *    permanent ids, unique; a pool without room is MPS_ERR_CAPACITY with nothing changed. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/report.h"
#include "physics/kernel.h"
#include "physics/multires.h"
#include "physics/neighbours.h"
#include "physics/operators.h"
#include "physics/particles.h"
#include "physics/ppe.h"
#include "unit.h"

#define H 0.01
#define HALF_SIDE 24 /* fine cells from the centre to the edge */
#define ZONE 8       /* fine cells from the centre to the zone's edge */
#define CAP 4096
#define MAX_PER 256
#define K_SHORT 2.1
#define K_LAP 3.1
#define ROUNDOFF 1e-12

static const struct op_sel all = {MPS_MASK(MPS_FLUID), MPS_MASK(MPS_FLUID), NULL};

static void add(struct particles *p, double x, double y, double size)
{
	size_t k;
	if (particles_add(p, x, y, MPS_FLUID, MPS_WALL_NONE, &k) != MPS_OK)
		abort();
	p->l[k] = size;
}

/* two_level = 0: the uniform fine lattice; amp: perturbation in units of each spacing */
static void make_lattice(struct particles *p, int two_level, double amp)
{
	const double *l = p->l;
	uint64_t seed = 12345;
	p->count = 0;
	if (!two_level) {
		for (int j = -HALF_SIDE; j < HALF_SIDE; j++)
			for (int i = -HALF_SIDE; i < HALF_SIDE; i++)
				add(p, (i + 0.5) * H, (j + 0.5) * H, H);
	} else {
		for (int j = -HALF_SIDE / 2; j < HALF_SIDE / 2; j++) {
			for (int i = -HALF_SIDE / 2; i < HALF_SIDE / 2; i++) {
				double x = (2 * i + 1) * H, y = (2 * j + 1) * H;
				if (fabs(x) < ZONE * H && fabs(y) < ZONE * H) { /* four fine ones */
					for (int c = 0; c < 4; c++)
						add(p, x + (c % 2 ? 0.5 : -0.5) * H,
						    y + (c / 2 ? 0.5 : -0.5) * H, H);
				} else {
					add(p, x, y, 2 * H);
				}
			}
		}
	}
	for (size_t k = 0; k < p->count; k++) {
		p->x[k] += amp * l[k] * uniform_pm1(&seed);
		p->y[k] += amp * l[k] * uniform_pm1(&seed);
	}
}

static struct neighbours *make_neighbours(const struct particles *p)
{
	struct box box = {0, 0, -0.3, -0.3, 0.6, 0.6};
	struct neighbours *nb = NULL;
	size_t worst = 0;
	if (neighbours_create(&box, K_LAP * 2 * H + 0.5 * H, CAP, MAX_PER, &nb) != MPS_OK ||
	    neighbours_build(nb, p, &worst) != MPS_OK)
		abort();
	return nb;
}

static int full(const struct particles *p, size_t k)
{
	return fabs(p->x[k]) < 15.8 * H && fabs(p->y[k]) < 15.8 * H;
}

/* within the coarse Laplacian's pair radius of the zone's edge, on either side */
static int at_interface(const struct particles *p, size_t k)
{
	double e = fmax(fabs(p->x[k]), fabs(p->y[k]));
	return full(p, k) && fabs(e - ZONE * H) < K_LAP * 1.5 * H;
}

static void check_search(void)
{
	struct particles *p = NULL;
	if (particles_create(CAP, &p) != MPS_OK)
		abort();
	const double *l = p->l;
	make_lattice(p, 1, 0.1);
	struct neighbours *nb = make_neighbours(p);
	const struct mr_sizes s = {l, K_LAP, 2 * H, NULL};
	size_t bad = 0, pairs = 0;
	for (size_t i = 0; i < p->count; i++) {
		size_t c = 0, sum = 0, cb = 0, sumb = 0;
		MR_PAIRS(q, nb, p, i, &s, 1)
			c++, sum += q.j;
		for (size_t j = 0; j < p->count; j++) {
			double dx = p->x[j] - p->x[i], dy = p->y[j] - p->y[i];
			double re = K_LAP * 0.5 * (l[i] + l[j]);
			if (j != i && dx * dx + dy * dy < re * re)
				cb++, sumb += j;
		}
		bad += c != cb || sum != sumb;
		pairs += cb;
	}
	CHECK(bad == 0 && pairs > 10000, "mixed-radius search: %zu particles differ from brute "
	      "force (%zu pairs)", bad, pairs);
	neighbours_destroy(&nb);
	particles_destroy(&p);
}

struct field_errors {
	double grad, div, lap;       /* largest relative error over the full particles */
	double lap_interface;        /* of those at the interface */
	double plain_lap_coarse_max; /* uniform MPS Laplacian at the interface's coarse side */
	double density;              /* against the direct sum */
	double n_uniform;            /* largest |n - n0| / n0 (one-size lattice only) */
	double n_interface;          /* largest |n - n0| / n0 at the interface */
};

static const double fa = 1.3, fb = 2.7, fc = -0.9, a1 = 0.7, a2 = -1.9, a3 = 2.3, a4 = 0.4;

static struct field_errors measure(int two_level, double amp)
{
	struct field_errors e = {0};
	struct particles *p = NULL;
	double *buf = calloc(10 * CAP, sizeof *buf);
	if (particles_create(CAP, &p) != MPS_OK || !buf)
		abort();
	const double *l = p->l;
	make_lattice(p, two_level, amp);
	struct neighbours *nb = make_neighbours(p);
	double *f = buf, *u = f + CAP, *v = u + CAP, *qf = v + CAP, *gx = qf + CAP, *gy = gx + CAP;
	double *div = gy + CAP, *lap = div + CAP, *n = lap + CAP, *plain = n + CAP;
	for (size_t k = 0; k < p->count; k++) {
		double x = p->x[k], y = p->y[k];
		f[k] = fa + fb * x + fc * y;
		u[k] = a1 * x + a2 * y, v[k] = a3 * x + a4 * y;
		qf[k] = x * x + 3 * y * y + x * y + 0.5 * x - 0.2 * y + 1.0;
	}
	const struct mr_sizes ss = {l, K_SHORT, 2 * H, NULL}, sl = {l, K_LAP, 2 * H, NULL};
	mr_gradient(p, nb, &ss, all, f, gx, gy);
	mr_divergence(p, nb, &ss, all, u, v, div);
	mr_laplacian(p, nb, &sl, all, qf, lap);
	mr_number_density(p, nb, &ss, all, n);
	double n0, lambda;
	kernel_lattice_constants(K_LAP, 1.0, 0, &n0, &lambda);
	for (size_t i = 0; i < p->count; i++) { /* the uniform MPS Laplacian, for contrast */
		double s = 0.0;
		for (size_t j = 0; j < p->count; j++) {
			double dx = p->x[j] - p->x[i], dy = p->y[j] - p->y[i];
			double re = K_LAP * 0.5 * (l[i] + l[j]), r = sqrt(dx * dx + dy * dy);
			if (j != i && r < re)
				s += (l[j] * l[j]) / (l[i] * l[i]) * kernel_w(r, re) * (qf[j] - qf[i]);
		}
		plain[i] = 4.0 / (lambda * l[i] * l[i] * n0) * s;
	}
	double n0s, lambdas;
	kernel_lattice_constants(K_SHORT, 1.0, 0, &n0s, &lambdas);
	for (size_t i = 0; i < p->count; i++) {
		double direct = 0.0;
		for (size_t j = 0; j < p->count; j++) {
			double dx = p->x[j] - p->x[i], dy = p->y[j] - p->y[i];
			double re = K_SHORT * 0.5 * (l[i] + l[j]);
			if (j != i && dx * dx + dy * dy < re * re)
				direct += (l[j] / l[i]) * (l[j] / l[i]) *
					  kernel_w(sqrt(dx * dx + dy * dy), re) *
					  (K_SHORT * l[i] / re) * (K_SHORT * l[i] / re);
		}
		e.density = fmax(e.density, fabs(n[i] - direct) / direct);
		if (!full(p, i))
			continue;
		if (!two_level)
			e.n_uniform = fmax(e.n_uniform, fabs(n[i] - n0s) / n0s);
		e.grad = fmax(e.grad, hypot(gx[i] - fb, gy[i] - fc) / hypot(fb, fc));
		e.div = fmax(e.div, fabs(div[i] - (a1 + a4)) / fabs(a1 + a4));
		e.lap = fmax(e.lap, fabs(lap[i] - 8.0) / 8.0);
		if (at_interface(p, i)) {
			e.n_interface = fmax(e.n_interface, fabs(n[i] - n0s) / n0s);
			e.lap_interface = fmax(e.lap_interface, fabs(lap[i] - 8.0) / 8.0);
			if (l[i] > 1.5 * H)
				e.plain_lap_coarse_max =
					fmax(e.plain_lap_coarse_max, fabs(plain[i] - 8.0) / 8.0);
		}
	}
	neighbours_destroy(&nb);
	particles_destroy(&p);
	free(buf);
	return e;
}

static void check_operators(void)
{
	for (int perturbed = 0; perturbed < 2; perturbed++) {
		double amp = perturbed ? 0.1 : 0.0;
		struct field_errors uni = measure(0, amp), two = measure(1, amp);
		const char *name = perturbed ? "perturbed" : "perfect";
		printf("%s: gradient %.2e (uniform %.2e), divergence %.2e (%.2e), Laplacian %.2e "
		       "(%.2e; interface %.2e), uniform MPS Laplacian at the coarse side %.1f %%, number "
		       "density at the interface off n0 by up to %.1f %%\n",
		       name, two.grad, uni.grad, two.div, uni.div, two.lap, uni.lap,
		       two.lap_interface, 100 * two.plain_lap_coarse_max, 100 * two.n_interface);
		CHECK(uni.density < 1e-12 && two.density < 1e-12, "%s: number density against the "
		      "direct sum: %.2e, %.2e", name, uni.density, two.density);
		if (!perturbed)
			CHECK(uni.n_uniform < 1e-12, "one size: n = n0 (%.2e)", uni.n_uniform);
		CHECK(two.grad <= 2 * fmax(uni.grad, ROUNDOFF), "%s: gradient %.2e vs uniform %.2e",
		      name, two.grad, uni.grad);
		CHECK(two.div <= 2 * fmax(uni.div, ROUNDOFF), "%s: divergence %.2e vs uniform %.2e",
		      name, two.div, uni.div);
		CHECK(two.lap <= 2 * fmax(uni.lap, 1e3 * ROUNDOFF), "%s: Laplacian %.2e vs uniform %.2e",
		      name, two.lap, uni.lap);
		CHECK(two.plain_lap_coarse_max > 0.05, "%s: the interface tests something: the "
		      "uniform MPS Laplacian is off by %.1f %% there", name,
		      100 * two.plain_lap_coarse_max);
	}
}

/* The consistent operator K (the least-squares Laplacian times each row's factor, the sign
 * of the PPE's rows) and the symmetric matrix's solve, over vectors in particle slots (zero
 * but at the unknowns): the pieces of BiCGSTAB on K preconditioned by A below. */
struct krylov {
	const struct particles *p;
	const struct neighbours *nb;
	const struct mr_sizes *sl;
	const uint8_t *role;
	const double *fac; /* R_i */
	double *field, *lap;
	struct ppe *ppe;
	const struct ppe_matrix *m;
	struct report *rep;
	int solves;
};

static void k_apply(struct krylov *k, const double *v, double *out)
{
	for (size_t i = 0; i < k->p->count; i++)
		k->field[i] = k->role[i] == PPE_UNKNOWN ? v[i] : 0.0;
	mr_laplacian(k->p, k->nb, k->sl, all, k->field, k->lap);
	for (size_t i = 0; i < k->p->count; i++)
		out[i] = k->role[i] == PPE_UNKNOWN ? -k->fac[i] * k->lap[i] : 0.0;
}

static void m_apply(struct krylov *k, const double *v, double *out)
{
	struct ppe_stats st;
	for (size_t i = 0; i < k->p->count; i++)
		out[i] = 0.0;
	if (ppe_solve(k->ppe, k->p, k->nb, k->m, k->role, v, 0.0, 0.0, out, &st, k->rep) != MPS_OK)
		abort();
	for (size_t i = 0; i < k->p->count; i++)
		if (k->role[i] != PPE_UNKNOWN)
			out[i] = 0.0;
	k->solves++;
}

static double k_dot(const struct krylov *k, const double *a, const double *b)
{
	double s = 0.0;
	for (size_t i = 0; i < k->p->count; i++)
		if (k->role[i] == PPE_UNKNOWN)
			s += a[i] * b[i];
	return s;
}

/* The PPE of the two-level lattice: unknowns inside |x|, |y| < 20 h, Dirichlet (P exact)
 * outside; the source of P = x^2 + y^2 from each row's local second moment. */
static void check_ppe(void)
{
	struct particles *p = NULL;
	double *buf = calloc(6 * CAP, sizeof *buf);
	uint8_t *role = calloc(CAP, 1);
	if (particles_create(CAP, &p) != MPS_OK || !buf || !role)
		abort();
	const double *l = p->l;
	double *re = buf, *vol = re + CAP, *src = vol + CAP, *pr = src + CAP;
	double *exact = pr + CAP;
	make_lattice(p, 1, 0.0);
	struct neighbours *nb = make_neighbours(p);
	double n0, lambda;
	kernel_lattice_constants(K_LAP, H, 0, &n0, &lambda);
	const double coef = 4.0 / (lambda * n0);
	for (size_t i = 0; i < p->count; i++) {
		re[i] = K_LAP * l[i];
		vol[i] = (l[i] / H) * (l[i] / H);
		exact[i] = p->x[i] * p->x[i] + p->y[i] * p->y[i];
		int in = fabs(p->x[i]) < 20 * H && fabs(p->y[i]) < 20 * H;
		role[i] = in ? PPE_UNKNOWN : PPE_DIRICHLET;
		pr[i] = 0.0;
	}
	/* row i: sum_j a_ij (P_i - P_j) = -lap P_i R_i, R_i = coef vol_i sum_j vol_j W r^2 / 4 */
	const struct mr_sizes s = {l, K_LAP, 2 * H, NULL};
	for (size_t i = 0; i < p->count; i++) {
		double m2 = 0.0;
		MR_PAIRS(q, nb, p, i, &s, 1)
			m2 += vol[q.j] * kernel_w(sqrt(q.r2), q.rp) * re[i] * re[q.j] / (q.rp * q.rp) * q.r2;
		src[i] = -4.0 * coef * vol[i] * m2 / 4.0;
	}
	double *src0 = calloc(p->count, sizeof *src0);
	memcpy(src0, src, p->count * sizeof *src0);
	const struct mr_sizes sl = {l, K_LAP, 2 * H, NULL};
	struct ppe *ppe = NULL;
	struct report rep = report_to(stderr);
	if (ppe_create(CAP, MAX_PER, MPS_PPE_CHOLMOD, 1e-12, 2000, MPS_LAP_STANDARD, &ppe) != MPS_OK)
		abort();
	/* the Dirichlet value is one number (p_out): P = exact there through a shifted source */
	const struct ppe_matrix m = {MPS_LAP_STANDARD, K_LAP * 2 * H, coef, 0, 0, 0, re, vol};
	for (size_t i = 0; i < p->count; i++) {
		if (role[i] != PPE_UNKNOWN)
			continue;
		MR_PAIRS(q, nb, p, i, &s, role[q.j] == PPE_DIRICHLET)
			src[i] += coef * vol[i] * vol[q.j] * kernel_w(sqrt(q.r2), q.rp) *
				  (re[i] * re[q.j] / (q.rp * q.rp)) * exact[q.j];
	}
	struct ppe_stats st;
	CHECK(ppe_solve(ppe, p, nb, &m, role, src, 0.0, 0.0, pr, &st, &rep) == MPS_OK,
	      "two sizes: CHOLMOD solves the PPE (positive definite): %s", rep.last);
	const struct ppe_csr *a = ppe_system(ppe);
	size_t asym = 0, entries = 0;
	for (size_t r = 0; r < a->n; r++) {
		for (uint32_t k = a->row_start[r]; k < a->row_start[r + 1]; k++) {
			uint32_t c = a->col[k];
			int found = 0;
			for (uint32_t t = a->row_start[c]; t < a->row_start[c + 1]; t++)
				if (a->col[t] == r)
					found = 1, asym += a->val[t] != a->val[k];
			asym += !found;
			entries++;
		}
	}
	CHECK(asym == 0 && entries > 10 * a->n, "PPE symmetric to the bit: %zu of %zu entries "
	      "differ", asym, entries);
	double *x = calloc(a->n, sizeof *x);
	double diff = 0.0, scale = 0.0;
	CHECK(ppe_resolve(ppe, MPS_PPE_CG_JACOBI, x, &st, &rep) == MPS_OK, "CG solve: %s", rep.last);
	for (size_t r = 0; r < a->n; r++) {
		diff = fmax(diff, fabs(x[r] - pr[a->particle[r]]));
		scale = fmax(scale, fabs(pr[a->particle[r]]));
	}
	CHECK(diff <= 1e-8 * scale, "CG agrees with CHOLMOD: %.2e of %.2e", diff, scale);
	double err = 0.0, err_fine = 0.0, range = 2 * (20 * H) * (20 * H);
	for (size_t r = 0; r < a->n; r++) {
		size_t i = a->particle[r];
		double d = fabs(pr[i] - exact[i]) / range;
		err = fmax(err, d);
		if (fmax(fabs(p->x[i]), fabs(p->y[i])) < (ZONE - 5) * H)
			err_fine = fmax(err_fine, d);
	}
	/* what moves the particles is grad P: its error (the corrected gradient of the solution
	 * against 2 x), relative to the largest |grad P| over the unknowns, at full particles */
	double *gx = calloc(p->count, sizeof *gx), *gy = calloc(p->count, sizeof *gy);
	const struct mr_sizes sg = {l, K_SHORT, 2 * H, NULL};
	for (size_t i = 0; i < p->count; i++)
		if (role[i] != PPE_UNKNOWN)
			pr[i] = exact[i];
	mr_gradient(p, nb, &sg, all, pr, gx, gy);
	double gerr = 0.0, gmax = 2 * hypot(20 * H, 20 * H);
	for (size_t i = 0; i < p->count; i++)
		if (full(p, i))
			gerr = fmax(gerr, hypot(gx[i] - 2 * p->x[i], gy[i] - 2 * p->y[i]) / gmax);
	printf("PPE, two sizes: grad P of the solution off by up to %.1f %% of the largest "
	       "|grad P|\n", 100 * gerr);
	/* the rows whose partners are all of the row's size reproduce the quadratic exactly
	 * (symmetric one-size stencil: odd moments vanish); the others are the interface's */
	double row_err = 0.0, row_scale = 0.0, iface_err = 0.0;
	size_t one_size = 0;
	for (size_t r = 0; r < a->n; r++) {
		size_t i = a->particle[r];
		int same = 1;
		NEIGHBOURS_PAIRS(q, nb, p, i, K_LAP * 2 * H, 1) /* the whole reach: no hole either */
			same &= l[q.j] == l[i];
		double lhs = 0.0;
		for (uint32_t k = a->row_start[r]; k < a->row_start[r + 1]; k++)
			lhs += a->val[k] * exact[a->particle[a->col[k]]];
		if (same && full(p, i)) { /* a whole stencil of one size */
			one_size++;
			row_err = fmax(row_err, fabs(lhs - a->b[r]));
			row_scale = fmax(row_scale, fabs(a->b[r]));
		} else if (!same) {
			iface_err = fmax(iface_err, fabs(lhs - a->b[r]) / fabs(a->b[r]));
		}
	}
	CHECK(one_size > 50 && row_err <= 1e-9 * row_scale, "one-size rows reproduce P = x^2 + "
	      "y^2: %.2e of %.2e (%zu rows)", row_err, row_scale, one_size);
	printf("PPE, two sizes: rows at the size change off by up to %.0f %% of their source\n",
	       100 * iface_err);
	printf("PPE, two sizes: largest error %.2e of P's range (fine zone's interior %.2e)\n", err,
	       err_fine);
	/* a regression bound, not exactness: twice the error measured when written (0.216; the
	 * interface's inconsistency, docs/method.md 10.3) */
	CHECK(err < 0.45, "PPE solution within 45 %% of P's range: %.2e", err);
	/* defect correction: A x^{k+1} = b + (A - K) x^k, K the consistent operator (the
	 * least-squares Laplacian times the row factor), A the symmetric matrix */
	{
		double *lap = calloc(p->count, sizeof *lap), *s2 = calloc(p->count, sizeof *s2);
		double *fac = calloc(p->count, sizeof *fac);
		for (size_t i = 0; i < p->count; i++) /* the row factor R_i: src = -4 R_i */
			fac[i] = -src0[i] / 4.0;
		for (int it = 0; it < 8; it++) {
			mr_laplacian(p, nb, &sl, all, pr, lap);
			for (size_t i = 0; i < p->count; i++) {
				if (role[i] != PPE_UNKNOWN)
					continue;
				double ax = 0.0;
				MR_PAIRS(q, nb, p, i, &s, 1)
					ax += coef * vol[i] * vol[q.j] * kernel_w(sqrt(q.r2), q.rp) *
					      (re[i] * re[q.j] / (q.rp * q.rp)) * (pr[i] - pr[q.j]);
				s2[i] = src[i] + ax - (-fac[i] * lap[i]);
			}
			CHECK(ppe_solve(ppe, p, nb, &m, role, s2, 0.0, 0.0, pr, &st, &rep) == MPS_OK,
			      "defect correction %d", it);
			for (size_t i = 0; i < p->count; i++)
				if (role[i] != PPE_UNKNOWN)
					pr[i] = exact[i];
			double e2 = 0.0;
			for (size_t i = 0; i < p->count; i++)
				if (role[i] == PPE_UNKNOWN)
					e2 = fmax(e2, fabs(pr[i] - exact[i]) / range);
			mr_gradient(p, nb, &sg, all, pr, gx, gy);
			double g2 = 0.0;
			for (size_t i = 0; i < p->count; i++)
				if (full(p, i))
					g2 = fmax(g2, hypot(gx[i] - 2 * p->x[i], gy[i] - 2 * p->y[i]) / gmax);
			if (it == 0 || it == 3 || it == 7)
				printf("PPE, two sizes, defect correction %d: P off by %.2e of its range, "
				       "grad P by %.2e\n", it + 1, e2, g2);
			if (it == 7)
				CHECK(e2 < 1e-3 && g2 < 0.02, "8 corrections: P within 1e-3 of its "
				      "range (%.2e), grad P within 2 %% (%.2e)", e2, g2);
		}
		/* BiCGSTAB on K, right-preconditioned by the symmetric matrix's solve, from the
		 * symmetric solution: K x = src0 - K_D exact (the Dirichlet particles' share) */
		const size_t np = p->count;
		double *w = calloc(10 * np, sizeof *w);
		double *xk = w, *b = xk + np, *r = b + np, *rh = r + np, *pv = rh + np, *v = pv + np;
		double *y = v + np, *z = y + np, *t = z + np, *sv = t + np;
		struct krylov k = {p, nb, &sl, role, fac, calloc(np, sizeof(double)),
				   calloc(np, sizeof(double)), ppe, &m, &rep, 0};
		for (size_t i = 0; i < np; i++) /* K of the Dirichlet values alone */
			k.field[i] = role[i] == PPE_UNKNOWN ? 0.0 : exact[i];
		mr_laplacian(p, nb, &sl, all, k.field, k.lap);
		for (size_t i = 0; i < np; i++)
			b[i] = role[i] == PPE_UNKNOWN ? src0[i] + fac[i] * k.lap[i] : 0.0;
		m_apply(&k, src, xk); /* the symmetric solution */
		k_apply(&k, xk, r);
		for (size_t i = 0; i < np; i++)
			r[i] = b[i] - r[i], rh[i] = r[i], pv[i] = v[i] = 0.0;
		double rho = 1.0, alpha = 1.0, omega = 1.0, e_k = 1.0;
		for (int it = 1; it <= 3; it++) {
			double rho1 = k_dot(&k, rh, r), beta = rho1 / rho * alpha / omega;
			for (size_t i = 0; i < np; i++)
				pv[i] = r[i] + beta * (pv[i] - omega * v[i]);
			m_apply(&k, pv, y);
			k_apply(&k, y, v);
			alpha = rho1 / k_dot(&k, rh, v);
			for (size_t i = 0; i < np; i++)
				sv[i] = r[i] - alpha * v[i];
			m_apply(&k, sv, z);
			k_apply(&k, z, t);
			omega = k_dot(&k, t, sv) / k_dot(&k, t, t);
			for (size_t i = 0; i < np; i++) {
				xk[i] += alpha * y[i] + omega * z[i];
				r[i] = sv[i] - omega * t[i];
			}
			rho = rho1;
			e_k = 0.0;
			for (size_t i = 0; i < np; i++)
				if (role[i] == PPE_UNKNOWN)
					e_k = fmax(e_k, fabs(xk[i] - exact[i]) / range);
			printf("PPE, two sizes, BiCGSTAB on K, iteration %d (%d SPD solves): P off by "
			       "%.2e of its range\n", it, k.solves, e_k);
		}
		/* measured 1.0e-4: the floor of K's own error (a fourth iteration stays at 1.2e-4),
		 * which the defect correction approaches in eight solves */
		CHECK(e_k < 1e-3, "BiCGSTAB on K, 3 iterations (7 SPD solves): P within 1e-3 of its "
		      "range (%.2e)", e_k);
		free(w), free(k.field), free(k.lap);
		free(lap), free(s2), free(fac);
	}
	free(gx), free(gy), free(src0);
	free(x);
	ppe_destroy(&ppe);
	neighbours_destroy(&nb);
	particles_destroy(&p);
	free(buf), free(role);
}

static void check_split_merge(void)
{
	enum { N = 40 };
	struct particles *p = NULL;
	if (particles_create(N * 4, &p) != MPS_OK)
		abort();
	const double *l = p->l;
	uint64_t seed = 99;
	for (int k = 0; k < N; k++) {
		add(p, uniform_pm1(&seed), uniform_pm1(&seed), 2 * H * (1 + 0.1 * uniform_pm1(&seed)));
		p->u[k] = uniform_pm1(&seed), p->v[k] = uniform_pm1(&seed);
		p->p[k] = 100 * uniform_pm1(&seed);
		p->id[k] = k;
	}
	double vol0 = 0, mu0 = 0, mv0 = 0, cx0 = 0, cy0 = 0, orig[N][5];
	for (int k = 0; k < N; k++) {
		orig[k][0] = p->x[k], orig[k][1] = p->y[k], orig[k][2] = p->u[k];
		orig[k][3] = p->v[k], orig[k][4] = l[k];
		double vk = l[k] * l[k];
		vol0 += vk, mu0 += vk * p->u[k], mv0 += vk * p->v[k];
		cx0 += vk * p->x[k], cy0 += vk * p->y[k];
	}
	int64_t next = N;
	size_t kids[N][4];
	int corners = 1;
	for (size_t k = 0; k < N; k++) {
		double x = p->x[k], y = p->y[k], lk = l[k];
		CHECK(mr_split(p, k, NULL, &next, kids[k]) == MPS_OK, "split %zu", k);
		for (int c = 0; c < 4; c++) {
			size_t s = kids[k][c];
			corners &= fabs(fabs(p->x[s] - x) - 0.25 * lk) < 1e-15 &&
				    fabs(fabs(p->y[s] - y) - 0.25 * lk) < 1e-15 && l[s] == 0.5 * lk;
		}
	}
	CHECK(corners, "children on the corners of a square of side l/2, spacing l/2");
	CHECK(p->count == 4 * N, "four particles from each: %zu", p->count);
	int unique = 1;
	for (size_t a = 0; a < p->count; a++)
		for (size_t b = a + 1; b < p->count; b++)
			unique &= p->id[a] != p->id[b];
	for (size_t a = 0; a < p->count; a++)
		unique &= p->id[a] >= N;
	CHECK(unique, "every child has a new id, all different");
	double vol = 0, mu = 0, mv = 0, cx = 0, cy = 0;
	for (size_t k = 0; k < p->count; k++) {
		double vk = l[k] * l[k];
		vol += vk, mu += vk * p->u[k], mv += vk * p->v[k], cx += vk * p->x[k],
			cy += vk * p->y[k];
	}
	CHECK(fabs(vol - vol0) <= 1e-14 * vol0 && fabs(mu - mu0) <= 1e-14 * vol0 &&
	      fabs(mv - mv0) <= 1e-14 * vol0 && fabs(cx - cx0) <= 1e-14 * vol0 &&
	      fabs(cy - cy0) <= 1e-14 * vol0,
	      "split conserves volume, momentum and centre: %.1e %.1e %.1e %.1e %.1e",
	      vol - vol0, mu - mu0, mv - mv0, cx - cx0, cy - cy0);
	size_t dummy[4];
	size_t before = p->count;
	double x0 = p->x[0];
	CHECK(mr_split(p, 0, NULL, &next, dummy) == MPS_ERR_CAPACITY && p->count == before &&
	      p->x[0] == x0, "a full pool: MPS_ERR_CAPACITY, nothing changed");
	for (size_t k = 0; k < N; k++)
		mr_merge(p, kids[k], 4, &next);
	vol = mu = mv = cx = cy = 0;
	size_t live = 0;
	double back = 0.0; /* each merged particle against its parent */
	for (size_t k = 0; k < p->count; k++) {
		if (p->type[k] == MPS_GHOST)
			continue;
		double vk = l[k] * l[k];
		live++;
		vol += vk, mu += vk * p->u[k], mv += vk * p->v[k], cx += vk * p->x[k],
			cy += vk * p->y[k];
	}
	for (size_t k = 0; k < N; k++) {
		const double now[5] = {p->x[k], p->y[k], p->u[k], p->v[k], l[k]};
		for (int c = 0; c < 5; c++)
			back = fmax(back, fabs(now[c] - orig[k][c]) / fmax(fabs(orig[k][c]), 1e-2));
	}
	CHECK(back < 1e-14, "split then merge gives back each parent: %.1e", back);
	CHECK(live == N, "merging the four leaves one: %zu", live);
	CHECK(fabs(vol - vol0) <= 1e-14 * vol0 && fabs(mu - mu0) <= 1e-14 * vol0 &&
	      fabs(mv - mv0) <= 1e-14 * vol0 && fabs(cx - cx0) <= 1e-14 * vol0 &&
	      fabs(cy - cy0) <= 1e-14 * vol0,
	      "merge conserves volume, momentum and centre: %.1e %.1e %.1e %.1e %.1e",
	      vol - vol0, mu - mu0, mv - mv0, cx - cx0, cy - cy0);
	particles_destroy(&p);
}

int main(void)
{
	check_search();
	check_operators();
	check_ppe();
	check_split_merge();
	return unit_report();
}
