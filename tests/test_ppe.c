/* test_ppe.c - the pressure Poisson system of a real step.
 *
 * Checked against independent references:
 *  - symmetry to round-off and the M-matrix sign pattern (positive diagonal, non-positive
 *    off-diagonals, non-negative row sums: docs/method.md 3.1);
 *  - connectivity: every unknown reaches a row with Dirichlet weight through the matrix
 *    graph (flood fill), so the system is non-singular;
 *  - Jacobi-CG and IC(0)-CG against CHOLMOD's direct solution to 1e-8 relative;
 *  - the static test of docs/method.md (Step 5): a perfect lattice at rest in the full
 *    channel, D/dx = 10 (even) and 15 (odd), gives P = 0 to round-off. With the side-wall
 *    W1 rows behind the piston as unknowns it would give P of order of the PND scale at
 *    the inlet corners; the tolerance is 1e-10 of that scale.
 * The other matrix forms (mps.ppe_laplacian, docs/method.md 6.7):
 *  - div_grad and higher_order: the same symmetry (entry by entry against the transpose),
 *    M-matrix and connectivity checks, CG against CHOLMOD; and on the perfect lattice at
 *    rest, minus the matrix applied to q = x^2 + 3 y^2 + x y gives the Laplacian 8 in every
 *    row whose stencil holds only unknowns (the lattice sums of kernel.h against calculus),
 *    1e-9 relative, as the standard form;
 *  - projection (projection.h): the -D G rows applied to a random pressure on a perturbed
 *    periodic box equal minus the step's divergence (op_divergence) of the step's gradient
 *    (op_gradient, linear form) of it, plain and corrected operators, 1e-12 relative (two
 *    codes, one formula), and the G^T G rows equal G^T (G P) with G from op_gradient and
 *    G^T written out here (a brute-force transpose of the gradient's pair sums), 1e-12;
 *    the symmetric part of -D G has a negative pivot in a dense LDL^T (indefinite: why the
 *    PPE does not use it); the G^T G system of real steps is symmetric entry by entry, keeps
 *    the constant in its null space (row sums 1e-12 of the diagonal, periodic box), CHOLMOD
 *    factors it (positive definite; the periodic box with its first unknown pinned) and CG
 *    agrees with it to 1e-8, in the periodic box and in the small channel with walls and
 *    outlet band. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "physics/operators.h"
#include "physics/ppe.h"
#include "physics/projection.h"
#include "physics/sim.h"
#include "test_support.h"
#include "unit.h"

/* Symmetry entry by entry: every off-diagonal (i, j) has an equal (j, i) within 1e-14 of the
 * largest diagonal. Returns the number of entries without one. */
static size_t asymmetric_entries(const struct ppe_csr *a)
{
	double maxdiag = 0.0;
	for (size_t i = 0; i < a->n; i++)
		for (uint32_t k = a->row_start[i]; k < a->row_start[i + 1]; k++)
			if (a->col[k] == i)
				maxdiag = fmax(maxdiag, a->val[k]);
	size_t asym = 0;
	for (size_t i = 0; i < a->n; i++)
		for (uint32_t k = a->row_start[i]; k < a->row_start[i + 1]; k++) {
			uint32_t j = a->col[k];
			if (j == i)
				continue;
			double t = NAN;
			for (uint32_t q = a->row_start[j]; q < a->row_start[j + 1]; q++)
				if (a->col[q] == i)
					t = a->val[q];
			asym += !(fabs(t - a->val[k]) <= 1e-14 * maxdiag);
		}
	return asym;
}

static void matrix_checks(const struct ppe_csr *a)
{
	size_t asym = 0, sign = 0, rowsum = 0, order = 0, nodiag = 0;
	double maxdiag = 0.0;
	/* columns strictly ascending with the diagonal among them (the rows are merged from the
	 * two parts of the split neighbour lists; IC(0), AMG and CHOLMOD rely on the order) */
	for (size_t i = 0; i < a->n; i++) {
		int diag = 0;
		for (uint32_t k = a->row_start[i]; k < a->row_start[i + 1]; k++) {
			order += k > a->row_start[i] && a->col[k] <= a->col[k - 1];
			diag += a->col[k] == i;
		}
		nodiag += diag != 1;
	}
	CHECK(order == 0, "%zu entries out of ascending column order", order);
	CHECK(nodiag == 0, "%zu rows without exactly one diagonal entry", nodiag);
	for (size_t i = 0; i < a->n; i++)
		for (uint32_t k = a->row_start[i]; k < a->row_start[i + 1]; k++)
			if (a->col[k] == i)
				maxdiag = fmax(maxdiag, a->val[k]);
	for (size_t i = 0; i < a->n; i++) {
		double s = 0.0;
		for (uint32_t k = a->row_start[i]; k < a->row_start[i + 1]; k++) {
			uint32_t j = a->col[k];
			s += a->val[k];
			if (j == i) {
				sign += a->val[k] <= 0.0;
				continue;
			}
			sign += a->val[k] > 0.0;
			/* find (j, i) */
			double t = NAN;
			for (uint32_t q = a->row_start[j]; q < a->row_start[j + 1]; q++)
				if (a->col[q] == i)
					t = a->val[q];
			asym += !(fabs(t - a->val[k]) <= 1e-14 * maxdiag);
		}
		rowsum += s < -1e-12 * maxdiag;
	}
	CHECK(asym == 0, "%zu off-diagonal entries without an equal transpose", asym);
	CHECK(sign == 0, "%zu entries break the M-matrix sign pattern", sign);
	CHECK(rowsum == 0, "%zu rows with negative row sum", rowsum);

	/* flood fill from rows with Dirichlet weight (positive row sum) */
	uint8_t *seen = calloc(a->n, 1);
	uint32_t *queue = malloc(a->n * sizeof *queue);
	size_t head = 0, tail = 0;
	for (size_t i = 0; i < a->n; i++) {
		double s = 0.0;
		for (uint32_t k = a->row_start[i]; k < a->row_start[i + 1]; k++)
			s += a->val[k];
		if (s > 1e-12 * maxdiag)
			seen[i] = 1, queue[tail++] = (uint32_t)i;
	}
	CHECK(tail > 0, "no row has a Dirichlet neighbour");
	while (head < tail) {
		uint32_t i = queue[head++];
		for (uint32_t k = a->row_start[i]; k < a->row_start[i + 1]; k++)
			if (!seen[a->col[k]])
				seen[a->col[k]] = 1, queue[tail++] = a->col[k];
	}
	CHECK(tail == a->n, "%zu of %zu unknowns do not reach the outlet band", a->n - tail, a->n);
	free(seen), free(queue);
}

static double rel_diff(const double *x, const double *y, size_t n)
{
	double d = 0.0, s = 0.0;
	for (size_t i = 0; i < n; i++)
		d += (x[i] - y[i]) * (x[i] - y[i]), s += y[i] * y[i];
	return sqrt(d / s);
}

static void solver_agreement(void)
{
	/* a small channel, perturbed lattice, a few real steps so the source is not trivial */
	const char *sets[] = {"geometry.d_over_dx=10", "geometry.length=0.6", "geometry.height=0.4",
			      "geometry.centre_x=0.2", "geometry.centre_y=0.2", "flow.ramp_time=0",
			      "flow.initial=uniform", "solver.ppe_solver=cg_ic0", "solver.ppe_tol=1e-12",
			      "debug.perturb_over_dx=0.1", NULL};
	struct config c;
	test_config(&c, sets);
	struct sim *s = NULL;
	struct report rep = report_to(stderr);
	CHECK(sim_create(&c, &s, &rep) == MPS_OK, "sim_create");
	if (!s)
		return;
	for (int k = 0; k < 3; k++)
		CHECK(sim_step(s, &rep) == MPS_OK, "step %d: %s", k, rep.last);
	const struct ppe_csr *a = ppe_system(s->ppe);
	size_t n = a->n;
	CHECK(n > 1000, "unknowns %zu", n);
	matrix_checks(a);
	double *ref = calloc(n, sizeof *ref), *x = calloc(n, sizeof *x);
	struct ppe_stats st;
	CHECK(ppe_resolve(s->ppe, MPS_PPE_CHOLMOD, ref, &st, &rep) == MPS_OK, "CHOLMOD solve");
	CHECK(st.residual < 1e-12, "CHOLMOD residual %.3g", st.residual);
	enum mps_ppe_solver methods[] = {MPS_PPE_CG_JACOBI, MPS_PPE_CG_IC0};
	for (int m = 0; m < 2; m++) {
		memset(x, 0, n * sizeof *x);
		CHECK(ppe_resolve(s->ppe, methods[m], x, &st, &rep) == MPS_OK, "CG solve");
		double d = rel_diff(x, ref, n);
		printf("method %d: %d iterations, residual %.2e, |x - x_cholmod|/|x_cholmod| = %.2e\n",
		       m, st.iterations, st.residual, d);
		CHECK(st.converged, "CG %d did not converge", m);
		CHECK(d < 1e-8, "CG %d differs from CHOLMOD by %.3g", m, d);
	}
	free(ref), free(x);
	sim_destroy(&s);
}

static void static_lattice(const char *d_over_dx)
{
	char set_d[64];
	snprintf(set_d, sizeof set_d, "geometry.d_over_dx=%s", d_over_dx);
	const char *sets[] = {set_d, "flow.u=0", "time.dt=1", "time.t_end=10", NULL};
	struct config c;
	test_config(&c, sets);
	struct sim *s = NULL;
	struct report rep = report_to(stderr);
	CHECK(sim_create(&c, &s, &rep) == MPS_OK, "sim_create");
	if (!s)
		return;
	CHECK(sim_step(s, &rep) == MPS_OK, "static step: %s", rep.last);
	double dx = s->dom.geo.dx;
	double scale = c.gamma_mix * c.rho * dx * dx / (4.0 * s->dom.dt * s->dom.dt);
	double pmax = 0.0, umax = 0.0;
	for (size_t i = 0; i < s->p->count; i++) {
		if (s->p->type[i] == MPS_GHOST)
			continue;
		pmax = fmax(pmax, fabs(s->p->p[i]));
		umax = fmax(umax, hypot(s->p->u[i], s->p->v[i]));
	}
	printf("static lattice D/dx = %s: max |P| = %.3e Pa (PND scale %.3e Pa), max |u| = %.3e\n",
	       d_over_dx, pmax, scale, umax);
	CHECK(pmax <= 1e-10 * scale, "D/dx %s: max |P| = %.3g > 1e-10 x %.3g", d_over_dx, pmax, scale);
	CHECK(umax <= 1e-12 * dx / s->dom.dt, "D/dx %s: particles moved (max |u| %.3g)", d_over_dx, umax);
	sim_destroy(&s);
}

/* CHOLMOD factors the last system (positive definite) and CG with the case's solver agrees
 * with it to 1e-8 relative. */
static void solves_agree(struct sim *s, const char *label)
{
	const struct ppe_csr *a = ppe_system(s->ppe);
	size_t n = a->n;
	struct report rep = report_to(stderr);
	double *ref = calloc(n, sizeof *ref), *x = calloc(n, sizeof *x);
	struct ppe_stats st;
	CHECK(ppe_resolve(s->ppe, MPS_PPE_CHOLMOD, ref, &st, &rep) == MPS_OK,
	      "%s: CHOLMOD factors the matrix: %s", label, rep.last);
	CHECK(ppe_resolve(s->ppe, MPS_PPE_CG_JACOBI, x, &st, &rep) == MPS_OK, "%s: CG", label);
	double d = rel_diff(x, ref, n);
	printf("%s: %zu unknowns, %zu entries, Jacobi-CG %d iterations, |x - x_cholmod| / "
	       "|x_cholmod| = %.2e\n", label, n, a->nnz, st.iterations, d);
	CHECK(st.converged && d < 1e-8, "%s: CG differs from CHOLMOD by %.3g", label, d);
	free(ref), free(x);
}

/* The pairwise forms on the small perturbed channel (walls, outlet band): symmetric,
 * M-matrix, connected; CG against CHOLMOD. */
static void pairwise_forms(const char *form)
{
	char set_form[64];
	snprintf(set_form, sizeof set_form, "mps.ppe_laplacian=%s", form);
	const char *sets[] = {"geometry.d_over_dx=10", "geometry.length=0.6", "geometry.height=0.4",
			      "geometry.centre_x=0.2", "geometry.centre_y=0.2", "flow.ramp_time=0",
			      "flow.initial=uniform", "solver.ppe_tol=1e-12",
			      "debug.perturb_over_dx=0.1", set_form, NULL};
	struct config c;
	test_config(&c, sets);
	struct sim *s = NULL;
	struct report rep = report_to(stderr);
	CHECK(sim_create(&c, &s, &rep) == MPS_OK, "%s: sim_create", form);
	if (!s)
		return;
	for (int k = 0; k < 3; k++)
		CHECK(sim_step(s, &rep) == MPS_OK, "%s: step %d: %s", form, k, rep.last);
	matrix_checks(ppe_system(s->ppe));
	solves_agree(s, form);
	sim_destroy(&s);
}

/* The pairwise forms on the perfect lattice at rest: -A q = lap q = 8 for q = x^2 + 3 y^2 +
 * x y in every row whose stencil holds only unknowns. */
static void pairwise_laplacian_of_quadratic(const char *form)
{
	char set_form[64];
	snprintf(set_form, sizeof set_form, "mps.ppe_laplacian=%s", form);
	const char *sets[] = {"geometry.d_over_dx=10", "flow.u=0", "time.dt=1", "time.t_end=10",
			      set_form, NULL};
	struct config c;
	test_config(&c, sets);
	struct sim *s = NULL;
	struct report rep = report_to(stderr);
	CHECK(sim_create(&c, &s, &rep) == MPS_OK, "%s: sim_create", form);
	if (!s)
		return;
	CHECK(sim_step(s, &rep) == MPS_OK, "%s: static step: %s", form, rep.last);
	const struct ppe_csr *a = ppe_system(s->ppe);
	const double x0 = c.centre_x, y0 = c.centre_y;
	size_t rows = 0;
	double worst = 0.0;
	for (size_t r = 0; r < a->n; r++) {
		double sum = 0.0, diag = 0.0, off = 0.0;
		for (uint32_t k = a->row_start[r]; k < a->row_start[r + 1]; k++) {
			size_t i = a->particle[a->col[k]];
			double x = s->p->x[i] - x0, y = s->p->y[i] - y0;
			sum += a->val[k] * (x * x + 3.0 * y * y + x * y);
			if (a->col[k] == r)
				diag = a->val[k];
			else
				off -= a->val[k];
		}
		/* only rows whose whole stencil is unknown fluid: no Dirichlet or Neumann share */
		size_t i = a->particle[r], other = 0;
		NEIGHBOURS_PAIRS(q, s->nb, s->p, i, s->dom.re_max, 1)
			other += s->work.role[q.j] != PPE_UNKNOWN || s->p->type[q.j] != MPS_FLUID;
		if (other || s->p->type[i] != MPS_FLUID || !(diag > off * (1.0 - 1e-12)))
			continue;
		rows++;
		worst = fmax(worst, fabs(-sum - 8.0) / 8.0);
	}
	printf("%s: Laplacian of the quadratic on the perfect lattice, %zu full rows: worst "
	       "relative error %.2e\n", form, rows, worst);
	CHECK(rows > 1000 && worst < 1e-9, "%s: -A q = 8 off by %.3g (%zu rows)", form, worst, rows);
	sim_destroy(&s);
}

/* The projection's rows against the operators on a perturbed periodic box: -D G rows
 * applied to P equal -D(G(P)); G^T G rows satisfy y . (G^T G P) = (G y) . (G P); the
 * symmetric part of -D G is indefinite (a negative pivot of its dense LDL^T). */
static void projection_rows(int corrected)
{
	const char *sets[] = {"geometry.d=0.1", "geometry.d_over_dx=30", "geometry.length=0.1",
			      "geometry.height=0.1", "geometry.centre_x=0.05", "geometry.centre_y=0.05",
			      "geometry.x_boundary=periodic", "geometry.y_boundary=periodic",
			      "flow.u=0.001", "flow.nu=1e-6", "flow.initial=taylor_green",
			      "flow.ramp_time=0", "debug.perturb_over_dx=0.1", NULL};
	struct config c;
	test_config(&c, sets);
	struct sim *s = NULL;
	struct report rep = report_to(stderr);
	CHECK(sim_create(&c, &s, &rep) == MPS_OK, "projection rows: sim_create");
	if (!s)
		return;
	struct particles *p = s->p;
	size_t worst_i = 0, n = p->count;
	CHECK(neighbours_build(s->nb, p, &worst_i) == MPS_OK, "neighbour lists");
	uint8_t *role = calloc(n, 1);
	double *P = calloc(n, sizeof *P), *y = calloc(n, sizeof *y), *div = calloc(n, sizeof *div);
	double *gx = calloc(n, sizeof *gx), *gy = calloc(n, sizeof *gy);
	double *hx = calloc(n, sizeof *hx), *hy = calloc(n, sizeof *hy);
	uint64_t seed = 7;
	for (size_t i = 0; i < n; i++) {
		role[i] = p->type[i] == MPS_FLUID ? PPE_UNKNOWN : PPE_NONE;
		P[i] = test_uniform01(&seed) - 0.5, y[i] = test_uniform01(&seed) - 0.5;
	}
	const struct op_sel fluid = {MPS_MASK(MPS_FLUID), MPS_MASK_ACTIVE, NULL};
	struct op_scale re = OP_UNIFORM(s->dom.re_g), n0 = OP_UNIFORM(s->dom.n0_g);
	op_gradient(p, s->nb, re, n0, fluid, P, 0, corrected, gx, gy);
	op_gradient(p, s->nb, re, n0, fluid, y, 0, corrected, hx, hy);
	op_divergence(p, s->nb, re, n0, fluid, corrected, gx, gy, div);
	struct projection *pj = NULL;
	CHECK(projection_create(n, 4 * (s->nb->max_per + 1), 1, &pj) == MPS_OK, "projection");
	pj->re = s->dom.re_g, pj->c = 2.0 / s->dom.n0_g;
	pj->div_corrected = pj->grad_corrected = corrected, pj->frozen_band = 1;
	projection_prepare(pj, p, s->nb);
	double worst = 0.0, scale = 0.0, yAP = 0.0, GyGP = 0.0, mag = 0.0;
	double *dense = calloc(n * n, sizeof *dense);
	for (size_t i = 0; i < n; i++)
		scale = fmax(scale, fabs(div[i]));
	for (size_t i = 0; i < n; i++) {
		double dsum, ap = 0.0;
		int touches;
		size_t k = projection_row(pj, p, s->nb, role, i, 0, PROJECTION_DG, &dsum, &touches);
		const uint32_t *cols = projection_cols(pj, 0);
		const double *vals = projection_vals(pj, 0);
		CHECK(k != SIZE_MAX && touches == 0 && cols[0] == i, "row %zu: %zu entries", i, k);
		for (size_t e = 0; e < k && k != SIZE_MAX; e++) {
			ap += vals[e] * P[cols[e]];
			dense[i * n + cols[e]] += 0.5 * vals[e], dense[cols[e] * n + i] += 0.5 * vals[e];
		}
		worst = fmax(worst, fabs(ap + div[i]));
		k = projection_row(pj, p, s->nb, role, i, 0, PROJECTION_GTG, &dsum, &touches);
		ap = 0.0;
		for (size_t e = 0; e < k && k != SIZE_MAX; e++)
			ap += projection_vals(pj, 0)[e] * P[projection_cols(pj, 0)[e]];
		yAP += y[i] * ap, mag += fabs(y[i] * ap);
		GyGP += hx[i] * gx[i] + hy[i] * gy[i];
	}
	/* dense LDL^T of the symmetric part of -D G, no pivoting: a negative pivot means a
	 * leading block, hence the matrix, has a negative eigenvalue */
	double dmax = 0.0, dmin = HUGE_VAL;
	for (size_t i = 0; i < n; i++)
		dmax = fmax(dmax, dense[i * n + i]);
	for (size_t k = 0; k < n && dmin > -1e-6 * dmax; k++) {
		double d = dense[k * n + k];
		dmin = fmin(dmin, d);
		if (d <= 0.0)
			break;
		for (size_t i = k + 1; i < n; i++) {
			double l = dense[i * n + k] / d;
			if (l == 0.0)
				continue;
			for (size_t j = k + 1; j <= i; j++)
				dense[i * n + j] -= l * dense[j * n + k];
		}
		for (size_t i = k + 1; i < n; i++)
			for (size_t j = i + 1; j < n; j++)
				dense[i * n + j] = dense[j * n + i];
	}
	printf("projection rows (%s operators): |A P + D G P| <= %.2e of max |D G P| = %.3g; "
	       "y.(G^T G P) - (G y).(G P) = %.2e of %.3g; sym(-D G): smallest LDL^T pivot "
	       "%.3g of the largest diagonal\n",
	       corrected ? "corrected" : "plain", worst / scale, scale, (yAP - GyGP) / mag, mag,
	       dmin / dmax);
	CHECK(worst <= 1e-12 * scale, "-D G rows differ from -D G by %.3g", worst / scale);
	CHECK(fabs(yAP - GyGP) <= 1e-12 * mag, "G^T G rows: adjoint identity off by %.3g",
	      fabs(yAP - GyGP) / mag);
	CHECK(dmin < -1e-6 * dmax, "the symmetric part of -D G: no negative pivot (%.3g)",
	      dmin / dmax);
	projection_destroy(&pj);
	free(dense), free(role), free(P), free(y), free(div), free(gx), free(gy), free(hx), free(hy);
	sim_destroy(&s);
}

/* The projection (G^T G) matrix of a real step: symmetric, constants in its null space
 * where no Dirichlet partner is near, positive definite (CHOLMOD), CG agrees. */
static void projection_system(int periodic)
{
	const char *box[] = {"geometry.d=0.1", "geometry.d_over_dx=30", "geometry.length=0.1",
			     "geometry.height=0.1", "geometry.centre_x=0.05", "geometry.centre_y=0.05",
			     "geometry.x_boundary=periodic", "geometry.y_boundary=periodic",
			     "flow.u=0.001", "flow.nu=1e-6", "flow.initial=taylor_green",
			     "flow.ramp_time=0", "debug.perturb_over_dx=0.1", "mps.gradient=corrected",
			     "mps.divergence=corrected", "mps.ppe_laplacian=projection",
			     "solver.ppe_tol=1e-12", NULL};
	const char *channel[] = {"geometry.d_over_dx=10", "geometry.length=0.6",
				 "geometry.height=0.4", "geometry.centre_x=0.2",
				 "geometry.centre_y=0.2", "flow.ramp_time=0", "flow.initial=uniform",
				 "solver.ppe_tol=1e-12", "debug.perturb_over_dx=0.1",
				 "mps.ppe_laplacian=projection", NULL};
	const char *label = periodic ? "projection, periodic box" : "projection, channel";
	struct config c;
	test_config(&c, periodic ? box : channel);
	struct sim *s = NULL;
	struct report rep = report_to(stderr);
	CHECK(sim_create(&c, &s, &rep) == MPS_OK, "%s: sim_create", label);
	if (!s)
		return;
	for (int k = 0; k < 3; k++)
		CHECK(sim_step(s, &rep) == MPS_OK, "%s: step %d: %s", label, k, rep.last);
	const struct ppe_csr *a = ppe_system(s->ppe);
	CHECK(asymmetric_entries(a) == 0, "%s: entries without an equal transpose", label);
	double worst = 0.0;
	size_t badd = 0;
	for (size_t r = 0; r < a->n; r++) {
		double sum = 0.0, diag = 0.0;
		for (uint32_t k = a->row_start[r]; k < a->row_start[r + 1]; k++) {
			sum += a->val[k];
			if (a->col[k] == r)
				diag = a->val[k];
		}
		badd += !(diag > 0.0);
		if (periodic)
			worst = fmax(worst, fabs(sum) / diag);
	}
	CHECK(badd == 0, "%s: %zu rows without a positive diagonal", label, badd);
	CHECK(worst < 1e-12, "%s: row sums %.3g of the diagonal", label, worst);
	solves_agree(s, label);
	sim_destroy(&s);
}

int main(void)
{
	pairwise_forms("div_grad");
	pairwise_forms("higher_order");
	pairwise_laplacian_of_quadratic("standard");
	pairwise_laplacian_of_quadratic("div_grad");
	pairwise_laplacian_of_quadratic("higher_order");
	projection_rows(0);
	projection_rows(1);
	projection_system(1);
	projection_system(0);
	solver_agreement();
	static_lattice("10");
	static_lattice("15");
	return unit_report();
}
