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
 *    the inlet corners; the tolerance is 1e-10 of that scale. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "physics/ppe.h"
#include "physics/sim.h"
#include "test_support.h"
#include "unit.h"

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

int main(void)
{
	solver_agreement();
	static_lattice("10");
	static_lattice("15");
	return unit_report();
}
