/* sim_sizes.c - the multi-size forms of sim_step's steps (see sim_sizes.h). */
#include "physics/sim_sizes.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "base/buffer.h"
#include "physics/kernel.h"
#include "physics/multires.h"
#include "physics/operators.h"
#include "physics/refine.h"

/* The sizes for the operators of radius re (m, at the coarsest spacing dx). */
static struct mr_sizes sizes_of(const struct domain *dom, const struct particles *p, double re)
{
	return (struct mr_sizes){p->l, re / dom->geo.dx, dom->geo.dx, NULL};
}

/* The same at the mixed rows only. */
static struct mr_sizes mixed_of(const struct domain *dom, const struct particles *p,
				const struct workspace *w, double re)
{
	return (struct mr_sizes){p->l, re / dom->geo.dx, dom->geo.dx, w->mixed};
}

/* The symmetric solve's tolerance before the consistent one (ppe_correct): 1, so that with
 * AMG-CG it assembles the matrix and builds the AMG but iterates only where the last step's
 * pressure leaves more than |b| (never in a developed flow: 0.2-0.3 |b| on the square
 * cylinder), and FGMRES starts from that pressure. On the square at D/dx 25 at the body
 * (150 steps from a developed wake at 52 D/U, one thread): a symmetric solve to 1e-2 first
 * took 19.9 V-cycles a step in all, FGMRES alone 17.1 (16-19 iterations, none short of its
 * tolerance), the forces as close to the solution to 1e-6 (largest Cd difference 0.014
 * against 0.024); earlier, 1e-5 took 22.7 and the case's 1e-8 26.9 (docs/method.md 10.7). */
#define CORRECT_START_TOL 1.0

static const struct op_sel fluid_over_active = {MPS_MASK(MPS_FLUID), MPS_MASK_ACTIVE, NULL};

void sizes_reach(const struct domain *dom, const struct particles *p, double *reach,
		 double *scale)
{
	const struct geometry *g = &dom->geo;
	const double kmax = dom->re_max / g->dx;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++) {
		const double l = p->l[i];
		const int k = refine_level(l, g->dx);
		double partner = l; /* the largest spacing i can meet within its reach */
		if (k > 0) {
			const double *z = g->zone[k - 1];
			const double x = p->x[i], y = p->y[i];
			const double inside = fmin(fmin(x - z[0], z[1] - x), fmin(y - z[2], z[3] - y));
			if (inside < 1.5 * kmax * l + 2.0 * l) /* the coarser level within reach */
				partner = 2.0 * l;
		}
		reach[i] = p->type[i] == MPS_GHOST ? 0.0 : kmax * 0.5 * (l + partner) + 0.5 * l;
		scale[i] = l / g->dx; /* sizes_prepare's radii are re_n, re_g times it */
	}
}

void sizes_prepare(const struct domain *dom, const struct particles *p,
		   const struct neighbours *nb, struct workspace *w)
{
	const double dx = dom->geo.dx, kmax = dom->re_max / dx;
	size_t far = SIZE_MAX; /* the first slot with a partner four times finer */
#pragma omp parallel for schedule(static) reduction(min : far)
	for (size_t i = 0; i < p->count; i++) {
		w->mixed[i] = 0;
		const double a = w->scale[i]; /* l_i / dx, sizes_reach's: the lists' inner split */
		w->re_at[i] = dom->re_l * a;
		w->re_n_at[i] = dom->re_n * a, w->re_g_at[i] = dom->re_g * a;
		w->vol_at[i] = a * a;
		if (p->type[i] == MPS_GHOST)
			continue;
		/* another size within the largest pair radius and half i's spacing (the list's
		 * reach, sizes_reach) */
		NEIGHBOURS_PAIRS(q, nb, p, i, nb->cutoff, p->l[q.j] != p->l[i])
		{
			const double r = kmax * 0.5 * (p->l[i] + p->l[q.j]) + 0.5 * p->l[i];
			if (q.r2 < r * r)
				w->mixed[i] = 1;
			/* the coarse side's list reaches the pair (the fine side's may not) */
			if (p->l[q.j] < 0.3 * p->l[i] && q.r2 < r * r && i < far)
				far = i;
		}
	}
	w->far_pair[0] = w->far_pair[1] = SIZE_MAX;
	if (far == SIZE_MAX)
		return;
	w->far_pair[0] = far;
	NEIGHBOURS_PAIRS(q, nb, p, far, nb->cutoff, p->l[q.j] < 0.3 * p->l[far])
	{
		const double r = kmax * 0.5 * (p->l[far] + p->l[q.j]) + 0.5 * p->l[far];
		if (q.r2 < r * r) {
			w->far_pair[1] = q.j;
			break;
		}
	}
}

void sizes_mixed_viscosity(const struct domain *dom, const struct particles *p,
			   const struct neighbours *nb, struct workspace *w)
{
	const struct config *cfg = &dom->cfg;
	const double dt = w->dt, gx = cfg->body_force_x;
	const struct mr_sizes sl = mixed_of(dom, p, w, dom->re_l);
	double *lap_u = w->grad_px, *lap_v = w->grad_py; /* free until Step 9 */
	mr_laplacian2(p, nb, &sl, fluid_over_active, p->u, p->v, lap_u, lap_v);
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] != MPS_FLUID || !w->mixed[i] || p->out[i])
			continue;
		w->u_star[i] = p->u[i] + dt * (cfg->nu * lap_u[i] + gx);
		w->v_star[i] = p->v[i] + dt * (cfg->nu * lap_v[i]);
	}
}

void sizes_mixed_density(const struct domain *dom, struct particles *p,
			 const struct neighbours *nb, const struct workspace *w, struct op_sel at)
{
	const struct mr_sizes sn = mixed_of(dom, p, w, dom->re_n);
	mr_number_density(p, nb, &sn, at, p->n);
}

void sizes_mixed_divergence(const struct domain *dom, const struct particles *p,
			    const struct neighbours *nb, const struct workspace *w, struct op_sel at,
			    const double *u, const double *v, double *div)
{
	const struct mr_sizes sg = mixed_of(dom, p, w, dom->re_g);
	mr_divergence(p, nb, &sg, at, u, v, div);
}

/* The PPE matrix of particles of several sizes (ppe.h: a radius and a volume per particle). */
static struct ppe_matrix sized_matrix(const struct domain *dom, const struct workspace *w)
{
	return (struct ppe_matrix){MPS_LAP_STANDARD, dom->re_l, dom->coef_lap, 0, 0, 0, w->re_at,
				   w->vol_at};
}

/* The defect of ppe.h at the mixed rows, D x = (A - K) x, A the symmetric matrix's row (its
 * diagonal with solver.eps_rel's factor, as assembled), K the consistent operator, -R_i
 * times the least-squares Laplacian; 0 at every other slot. Both are linear with the
 * positions fixed, so each mixed row's stencil is built once a step:
 *     (D x)_i = sum_j d_ij (x_j - x_i) + eps sum_j a_ij x_i,  d_ij = R_i c_ij - a_ij,
 * c_ij the least-squares weights (multires.h), row k's at start[k] .. start[k + 1]. */
struct defect_ctx {
	const struct particles *p;
	const size_t *rows;   /* the mixed unknown rows' slots */
	size_t m;             /* rows */
	const size_t *start;  /* m + 1: each row's first entry */
	const uint32_t *col;  /* the partners */
	const double *val;    /* d_ij */
	const double *diag;   /* m: eps sum_j a_ij */
};

static void defect(void *ctx, const double *x, double *out)
{
	const struct defect_ctx *c = ctx;
	memset(out, 0, c->p->count * sizeof *out);
#pragma omp parallel for schedule(static)
	for (size_t k = 0; k < c->m; k++) {
		const size_t i = c->rows[k];
		double d = c->diag[k] * x[i];
		for (size_t t = c->start[k]; t < c->start[k + 1]; t++)
			d += c->val[t] * (x[c->col[t]] - x[i]);
		out[i] = d;
	}
}

/* The stencils of the mixed rows, in w->defect_mem (base/buffer.h): built in blocks of the
 * lists' slots, one a row (its length unknown before), then packed row after row (the
 * blocks, 328 slots for about 30 entries at D/dx 25 at the body, span 32 MB and spread each
 * row's entries over a page of its own: docs/benchmarks.md). */
static enum mps_status defect_build(const struct domain *dom, const struct particles *p,
				    const struct neighbours *nb, struct workspace *w,
				    struct defect_ctx *c)
{
	const struct mr_sizes sl = sizes_of(dom, p, dom->re_l);
	const struct ppe_matrix mat = sized_matrix(dom, w);
	const double eps = dom->cfg.eps_rel > 0.0 ? dom->cfg.eps_rel : 0.0;
	const size_t slots = nb->max_per;
	size_t m = 0;
	for (size_t i = 0; i < p->count; i++)
		m += w->role[i] == PPE_UNKNOWN && w->mixed[i];
	/* val, diag (doubles), rows, start (size_t), col (uint32_t): each part 8-byte aligned */
	const size_t n8 = m * slots + m + p->count + 1 + m + 1, n4 = m * slots + 2;
	const size_t bytes = n8 * 8 + n4 * 4;
	if (!buffer_reserve(&w->defect_mem, &w->defect_len, bytes, 0))
		return MPS_ERR_SYSTEM;
	double *val = w->defect_mem, *diag = val + m * slots;
	size_t *rows = (size_t *)(diag + m), *start = rows + p->count + 1;
	uint32_t *col = (uint32_t *)(start + m + 1);
	m = 0;
	for (size_t i = 0; i < p->count; i++)
		if (w->role[i] == PPE_UNKNOWN && w->mixed[i])
			rows[m++] = i;
#pragma omp parallel for schedule(static)
	for (size_t k = 0; k < m; k++) {
		const size_t i = rows[k];
		uint32_t *cj = col + k * slots;
		double *dv = val + k * slots, sa = 0.0;
		const size_t n = mr_laplacian_stencil(p, nb, &sl, MPS_MASK_ACTIVE, i, cj, dv, slots);
		start[k + 1] = n; /* n <= the list's length <= slots */
		uint32_t t = 0;
		MR_PAIRS(q, nb, p, i, &sl, MPS_MASK(p->type[q.j]) & MPS_MASK_ACTIVE)
		{
			double a = w->role[q.j] != PPE_NONE ? ppe_pair_weight(&mat, i, q.j, q.r2) : 0.0;
			dv[t] = w->row_factor[i] * dv[t] - a;
			sa += a, t++;
		}
		diag[k] = eps * sa;
	}
	/* packed in row order: row k moves to start[k] <= k slots, after the rows before it */
	start[0] = 0;
	for (size_t k = 0; k < m; k++) {
		const size_t n = start[k + 1];
		start[k + 1] = start[k] + n;
		memmove(val + start[k], val + k * slots, n * sizeof *val);
		memmove(col + start[k], col + k * slots, n * sizeof *col);
	}
	*c = (struct defect_ctx){p, rows, m, start, col, val, diag};
	return MPS_OK;
}

enum mps_status sizes_pressure(const struct domain *dom, struct particles *p,
			       const struct neighbours *nb, struct ppe *ppe, struct workspace *w,
			       struct ppe_stats *st, struct report *rep)
{
	const struct config *cfg = &dom->cfg;
	const double rho = cfg->rho, dt = w->dt, gm = cfg->gamma_mix, n0 = dom->n0_n;
	const struct mr_sizes sl = sizes_of(dom, p, dom->re_l);
	const struct ppe_matrix m = sized_matrix(dom, w);
	/* the source, times each row's factor R_i: vol_i^3 in one-size rows (the uniform row's
	 * scale at that spacing), the local second moment sum_j a_ij r^2 / 2d where sizes meet */
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++) {
		w->source[i] = 0.0;
		if (w->role[i] != PPE_UNKNOWN)
			continue;
		double r = w->vol_at[i] * w->vol_at[i] * w->vol_at[i];
		if (w->mixed[i]) {
			double m2 = 0.0;
			MR_PAIRS(q, nb, p, i, &sl, w->role[q.j] != PPE_NONE)
				m2 += ppe_pair_weight(&m, i, q.j, q.r2) * q.r2;
			r = m2 / 4.0;
		}
		w->row_factor[i] = r;
		int with_div = p->type[i] == MPS_FLUID || cfg->wall_divergence;
		double div = with_div ? w->div[i] : 0.0, g = w->mixed[i] ? 0.0 : gm;
		const double ts = domain_source_step(dom, dt, p->l[i]); /* its level's, mps.source_cfl */
		w->source[i] = r * (-(1.0 - g) * rho / ts * div + g * rho / (ts * ts) * (p->n[i] - n0) / n0);
	}
	/* the symmetric system only starts the consistent one (CORRECT_START_TOL) */
	struct report why = report_to(NULL);
	const double tol = ppe_tolerance(ppe, CORRECT_START_TOL);
	enum mps_status rc = ppe_solve(ppe, p, nb, &m, w->role, w->source, cfg->p_out, cfg->eps_rel,
				       p->p, st, &why);
	ppe_tolerance(ppe, tol);
	if (rc != MPS_OK)
		return report_fail(rep, rc, "%s", why.last);
	/* the consistent system from the symmetric solution (the grad arrays are free until
	 * Step 9: the defect's scratch) */
	struct defect_ctx ctx;
	if (defect_build(dom, p, nb, w, &ctx) != MPS_OK)
		return report_fail(rep, MPS_ERR_SYSTEM, "out of memory for the consistent "
				   "pressure's stencils");
	const struct ppe_defect df = {defect, &ctx, w->grad_px, w->grad_py};
	struct ppe_stats cs;
	rc = ppe_correct(ppe, p, w->role, cfg->p_out, &df, cfg->ppe_corrections,
			 cfg->ppe_correction_tol, p->p, &cs, &why);
	if (rc != MPS_OK)
		return report_fail(rep, rc, "%s", why.last);
	st->iterations += cs.inner_iterations, st->solve_s += cs.solve_s;
	st->residual = cs.residual, st->converged = st->converged && cs.converged;
	return MPS_OK;
}

void sizes_mixed_gradient(const struct domain *dom, const struct particles *p,
			  const struct neighbours *nb, struct workspace *w)
{
	const struct mr_sizes sg = mixed_of(dom, p, w, dom->re_g);
	mr_gradient(p, nb, &sg, fluid_over_active, p->p, w->grad_px, w->grad_py);
}

void sizes_mixed_shift(const struct domain *dom, struct particles *p,
		       const struct neighbours *nb, struct workspace *w, double *ux, double *uy,
		       double *vx, double *vy)
{
	const struct config *cfg = &dom->cfg;
	const double A = cfg->shift_coefficient, c = 2.0 / dom->n0_g;
	const struct mr_sizes sg = mixed_of(dom, p, w, dom->re_g);
	/* the velocity gradient, exact for linear fields across sizes */
	mr_gradient2(p, nb, &sg, fluid_over_active, p->u, p->v, ux, uy, vx, vy);
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] != MPS_FLUID || p->out[i] || !w->mixed[i])
			continue;
		double cx = 0.0, cy = 0.0;
		MR_PAIRS(q, nb, p, i, &sg, 1)
		{
			if (q.r2 <= 0.0)
				continue;
			double wt = mr_pair_weight(&sg, i, q.j, q.r2, q.rp) / q.r2;
			cx += wt * q.dx, cy += wt * q.dy;
		}
		const double D = A * p->l[i] * cfg->u * w->dt, cap = cfg->shift_max_over_dx * p->l[i];
		double sx = -D * c * cx, sy = -D * c * cy, mag = sqrt(sx * sx + sy * sy);
		if (mag > cap)
			sx *= cap / mag, sy *= cap / mag;
		w->shift_dx[i] = sx, w->shift_dy[i] = sy;
		w->shift_du[i] = ux[i] * sx + uy[i] * sy;
		w->shift_dv[i] = vx[i] * sx + vy[i] * sy;
	}
}
