/* sim.c - a simulation's parts and the MPS time step (docs/method.md section 2, Steps 0-13).
 *
 * One step n -> n+1, the paper's semi-implicit scheme (Lan et al. 2022, section 1):
 *   u*  = u^n + dt (nu <lap u>^n + g)                  explicit viscosity, eq. (8)
 *   r*  = r^n + dt u*                                  prediction (piston moved here too)
 *   <lap P>^{n+1} = (1-gamma) rho/dt <div u*> - gamma rho/dt^2 (n* - n0)/n0     eq. (4)
 *   u^{n+1} = u* - dt/rho <grad P>^{n+1},  r^{n+1} = r* - dt^2/rho <grad P>^{n+1}   eq. (6)
 * with the collision safety net after the prediction, particle shifting after the
 * correction, and the open-boundary bookkeeping last. */
#include "physics/sim.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "base/clock.h"
#include "physics/boundary.h"
#include "physics/debug.h"
#include "physics/kernel.h"
#include "physics/lattice.h"
#include "physics/operators.h"
#include "physics/refine.h"
#include "physics/sim_sizes.h"
#ifdef _OPENMP
#include <omp.h>
#endif

/* Slots per neighbour list: twice the perfect-lattice count within the cut-off, which a
 * healthy run never approaches; more is clustering and a reported failure. */
static size_t list_slots(double cutoff_over_dx)
{
	size_t count = 0;
	int m = (int)ceil(cutoff_over_dx) + 1;
	for (int i = -m; i <= m; i++)
		for (int j = -m; j <= m; j++)
			count += (i || j) && sqrt((double)(i * i + j * j)) < cutoff_over_dx;
	return 2 * count + 8;
}

/* Skin added to re_max for neighbour lists built at r^n and used at r*. */
#define SKIN_OVER_DX 0.5

static uint64_t xorshift(uint64_t *st)
{
	uint64_t x = *st;
	x ^= x << 13, x ^= x >> 7, x ^= x << 17;
	return *st = x;
}

static double uniform_pm1(uint64_t *st)
{
	return 2.0 * ((double)(xorshift(st) >> 11) / 9007199254740992.0) - 1.0;
}

/* An operator's radius re at every particle: one value for a one-size case, re l_i / dx with
 * refined zones (the arrays sizes_prepare fills; NULL without zones). */
static inline struct op_scale radius_of(double re, const double *at)
{
	return at ? (struct op_scale){re, at} : OP_UNIFORM(re);
}

/* The case's initial velocity and pressure (uniform U, or the Taylor-Green vortex of the
 * box), and the optional random perturbation of fluid positions. */
static void initial_fields(const struct domain *dom, struct particles *p)
{
	const struct config *c = &dom->cfg;
	const struct box box = dom->box;
	const double dx = dom->geo.dx;
	uint64_t rng = 0x9E3779B97F4A7C15ull ^ (uint64_t)c->seed;
	const double two_pi = 6.283185307179586;
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] != MPS_FLUID)
			continue;
		if (c->initial == MPS_INIT_UNIFORM) {
			p->u[i] = c->u;
		} else if (c->initial == MPS_INIT_TAYLOR_GREEN) {
			double kx = two_pi / box.lx, ky = two_pi / box.ly;
			double xx = p->x[i] - box.x0, yy = p->y[i] - box.y0;
			p->u[i] = c->u * sin(kx * xx) * cos(ky * yy);
			p->v[i] = -c->u * cos(kx * xx) * sin(ky * yy);
			p->p[i] = 0.25 * c->rho * c->u * c->u * (cos(2 * kx * xx) + cos(2 * ky * yy));
		}
		if (c->perturb_over_dx > 0.0) {
			p->x[i] += c->perturb_over_dx * dx * uniform_pm1(&rng);
			p->y[i] += c->perturb_over_dx * dx * uniform_pm1(&rng);
		}
	}
}

static enum mps_status workspace_create(struct workspace *w, size_t cap, int sized)
{
	if (sized) {
		double **more[] = {&w->re_at,   &w->vol_at,  &w->row_factor,
				   &w->re_n_at, &w->re_g_at, &w->reach, &w->scale};
		for (size_t k = 0; k < sizeof more / sizeof more[0]; k++)
			if (!(*more[k] = calloc(cap, sizeof(double))))
				return MPS_ERR_SYSTEM;
		if (!(w->mixed = calloc(cap, 1)))
			return MPS_ERR_SYSTEM;
	}
	double **arrays[] = {&w->u_star,       &w->v_star,       &w->wall_u,      &w->wall_v,
			     &w->visc_body_x,  &w->visc_body_y,  &w->collision_du, &w->collision_dv,
			     &w->div,          &w->source,       &w->grad_px,     &w->grad_py,
			     &w->shift_dx,     &w->shift_dy,     &w->shift_du,    &w->shift_dv,
			     &w->ecs_density,  &w->ecs_rate};
	for (size_t k = 0; k < sizeof arrays / sizeof arrays[0]; k++)
		if (!(*arrays[k] = calloc(cap, sizeof(double))))
			return MPS_ERR_SYSTEM;
	if (!(w->role = calloc(cap, 1)) || !(w->perm = calloc(cap, sizeof(uint32_t))) ||
	    !(w->permute_buf = calloc(cap, 8)))
		return MPS_ERR_SYSTEM;
	return MPS_OK;
}

static void workspace_destroy(struct workspace *w)
{
	free(w->u_star), free(w->v_star), free(w->wall_u), free(w->wall_v);
	free(w->visc_body_x), free(w->visc_body_y), free(w->collision_du), free(w->collision_dv);
	free(w->div), free(w->source), free(w->grad_px), free(w->grad_py);
	free(w->shift_dx), free(w->shift_dy), free(w->shift_du), free(w->shift_dv);
	free(w->ecs_density), free(w->ecs_rate);
	free(w->role), free(w->perm), free(w->permute_buf);
	free(w->mixed), free(w->re_at), free(w->vol_at), free(w->row_factor);
	free(w->re_n_at), free(w->re_g_at), free(w->reach), free(w->scale), free(w->defect_mem);
	memset(w, 0, sizeof *w);
}

/* The spacing (m) whose density the lists' slots are counted at: dx, or with zones dx/2. A
 * list reaches only its own particle's pair radii (sizes_reach), and zones nest one level
 * at a time, so the longest is a coarse particle's at a finer zone's edge: fewer than its
 * reach's disc at the finer density whatever the levels (test_layout: 89 of 328 slots with
 * two zones, 195 with three, a middle particle whose reach takes the coarsest level's pair
 * radius beside a finer zone). */
static double slots_dx(const struct geometry *g) { return g->levels > 0 ? 0.5 * g->dx : g->dx; }

/* The neighbour lists (cut-off re_max + skin, split at the short radii) and the PPE. */
static enum mps_status solver_parts_create(struct sim *s, struct report *rep)
{
	const struct domain *dom = &s->dom;
	const double dx = dom->geo.dx;
	const size_t cap = s->p->capacity;
	const double cutoff = dom->re_max + SKIN_OVER_DX * dx;
	const size_t slots = list_slots(cutoff / slots_dx(&dom->geo));
	/* with zones, cells of the finest level's reach (sizes_reach: (k + 1/2) l there, the
	 * cut-off over 2^levels), each list scanning the cells of its own reach: on the square
	 * at D/dx 25 / 12.5 / 6.25 the search over three cut-offs square took 3 times a uniform
	 * particle's (docs/benchmarks.md, "Variable resolution") */
	const double cell = cutoff / (double)(1 << dom->geo.levels);
	enum mps_status rc = neighbours_create_cells(&dom->box, cutoff, cell, cap, slots, &s->nb);
	if (rc == MPS_ERR_INPUT)
		return report_fail(rep, rc,
				   "%s: geometry: a periodic direction must span at least three "
				   "cells of %.6g m (the cut-off)", dom->cfg.name, cutoff);
	if (rc != MPS_OK)
		return report_fail(rep, rc, "%s: out of memory for the neighbour lists of %zu "
				   "particles", dom->cfg.name, cap);
	double inner = fmax(dom->re_n, dom->re_g); /* the short radii: density, gradient, divergence */
	if (inner < dom->re_max)
		neighbours_split(s->nb, inner + SKIN_OVER_DX * dx, inner);
	rc = ppe_create(cap, slots, dom->cfg.ppe_solver, dom->cfg.ppe_tol, dom->cfg.ppe_max_iter,
			dom->cfg.ppe_laplacian, &s->ppe);
	if (rc == MPS_OK)
		rc = workspace_create(&s->work, cap, dom->geo.levels > 0);
	if (rc == MPS_OK && s->work.reach) {
		neighbours_set_reach(s->nb, s->work.reach);
		neighbours_scale_inner(s->nb, s->work.scale);
	}
	if (rc != MPS_OK)
		return report_fail(rep, rc, "%s: out of memory for the solver's arrays of %zu "
				   "particles", dom->cfg.name, cap);
	return MPS_OK;
}

enum mps_status sim_create(const struct config *cfg, struct sim **out, struct report *rep)
{
	struct sim *s = calloc(1, sizeof *s);
	if (!s)
		return report_fail(rep, MPS_ERR_SYSTEM, "%s: out of memory", cfg->name);
	enum mps_status rc = domain_init(&s->dom, cfg, rep);
	const struct domain *dom = &s->dom;
	if (rc == MPS_OK)
		rc = lattice_populate(&dom->cfg, &dom->geo, &dom->lattice, &dom->box, &s->p, rep);
	if (rc == MPS_OK) {
		s->counters.next_id = (int64_t)s->p->count;
		s->counters.piston_front = dom->geo.piston_front0;
		s->counters.piston_s = 0.0;
		initial_fields(dom, s->p);
		rc = solver_parts_create(s, rep);
	}
	if (rc != MPS_OK) {
		sim_destroy(&s);
		return rc;
	}
	boundary_flag_band(dom, s->p);
	/* initial number density, for output and diagnostics */
	size_t worst = 0;
	if (s->work.reach)
		sizes_reach(dom, s->p, s->work.reach, s->work.scale);
	if (neighbours_build(s->nb, s->p, &worst) == MPS_OK) {
		const struct op_sel all = {MPS_MASK_ACTIVE, MPS_MASK_ACTIVE, NULL};
		if (dom->geo.levels > 0)
			sizes_prepare(dom, s->p, s->nb, &s->work);
		op_number_density(s->p, s->nb, radius_of(dom->re_n, s->work.re_n_at), all, s->p->n);
		if (dom->geo.levels > 0)
			sizes_mixed_density(dom, s->p, s->nb, &s->work, all);
	}
	*out = s;
	return MPS_OK;
}

void sim_destroy(struct sim **ps)
{
	if (!ps || !*ps)
		return;
	struct sim *s = *ps;
	particles_destroy(&s->p);
	neighbours_destroy(&s->nb);
	ppe_destroy(&s->ppe);
	domain_free(&s->dom);
	workspace_destroy(&s->work);
	free(s);
	*ps = NULL;
}

/* Bytes per particle slot of each array set (the arrays are allocated in particles.c,
 * neighbours.c, ppe.c, amg.c and workspace_create above; keep these in step with them). */
#define MEM_PARTICLES (10 * sizeof(double) + sizeof(int64_t) + 3)   /* x..depth, l, id, 3 bytes */
#define MEM_WORKSPACE (18 * sizeof(double) + 1 + sizeof(uint32_t) + 8) /* scratch, role, perm */
#define MEM_NEIGHBOURS (5 * sizeof(uint32_t) + 2 * sizeof(double))  /* per slot, lists apart */
#define MEM_PPE_VECTORS (3 * sizeof(uint32_t) + 7 * sizeof(double)) /* row_start, particle,
								     * row_of; b, x r z d q, 1/diag */
#define MEM_AMG_FINE_ROW (sizeof(double) * 2 + 3 * sizeof(uint32_t) + 2 * sizeof(uint32_t) + 2)
#define MEM_AMG_COARSE_ROW (sizeof(uint32_t) + MEM_AMG_FINE_ROW + 3 * sizeof(double))

void sim_memory_estimate(const struct domain *dom, int threads, struct sim_memory *m)
{
	const struct geometry *g = &dom->geo;
	const double dx = g->dx;
	const double cap = (double)(g->n_fluid0 + g->n_wall1 + g->n_dummy + g->n_pool);
	const double active = cap - (double)g->n_pool;
	const double rows = (double)(g->n_fluid0 + g->n_wall1); /* PPE unknowns, at most */
	const double cutoff = dom->re_max + SKIN_OVER_DX * dx;
	const double slots = (double)list_slots(cutoff / slots_dx(g));
	/* entries per PPE row: the mean number of particles within re_l at the lattice's
	 * density, the row's own included (a disordered flow has pi (re_l/dx)^2 on average, a
	 * little more than the perfect lattice's count) */
	const double per_row = 3.141592653589793 * (dom->re_l / dx) * (dom->re_l / dx);
	const double nnz = rows * per_row;
	const double cells = floor(dom->box.lx / cutoff) * floor(dom->box.ly / cutoff);
	const double t = threads > 0 ? threads : 1;
	memset(m, 0, sizeof *m);
	m->capacity = (size_t)cap;
	m->particles = cap * (double)MEM_PARTICLES;
	/* the lists of the active slots: each writes the head of its fixed block of slots, so
	 * every page of the blocks is touched; the ghosts' blocks are never written. Then the
	 * packed lists (neighbours.h), a disc of the cut-off at each particle's own spacing,
	 * and their starts */
	m->neighbours = cap * (double)MEM_NEIGHBOURS + active * slots * sizeof(uint32_t) +
			cells * sizeof(uint32_t) +
			active * 3.141592653589793 * (cutoff / dx) * (cutoff / dx) * sizeof(uint32_t) +
			cap * sizeof(size_t);
	m->workspace = cap * (double)MEM_WORKSPACE;
	if (g->levels > 0) /* sim_sizes.h: mixed and seven arrays (re_at .. scale) */
		m->workspace += cap * (7.0 * sizeof(double) + 1.0);
	/* the matrix: allocated for slots + 1 entries a row, but only its filled head (the rows
	 * are packed) is ever touched */
	m->ppe = cap * (double)MEM_PPE_VECTORS + nnz * (sizeof(uint32_t) + sizeof(double)) +
		 t * (slots + 1) * (sizeof(uint32_t) + sizeof(double));
	if (g->levels > 0) { /* ppe_correct's 2 m + 3 vectors of the unknowns (m = ppe_max_iter)
			      * and the mixed rows' stencils: a band of 3 coarser spacings each side
			      * of every zone edge at the finer density, a list's slots each */
		m->ppe += rows * (2.0 * dom->cfg.ppe_corrections + 3.0) * sizeof(double);
		double band = 0.0;
		for (int k = 0; k < g->levels; k++) {
			const double lc = dx / (double)(1 << k), lf = 0.5 * lc;
			const double perimeter = 2.0 * ((g->zone[k][1] - g->zone[k][0]) +
							(g->zone[k][3] - g->zone[k][2]));
			band += perimeter * 6.0 * lc / (lf * lf);
		}
		m->ppe += band * slots * (sizeof(uint32_t) + sizeof(double));
	}
	if (dom->cfg.ppe_laplacian == MPS_LAP_PROJECTION) /* -D G / G^T G and its transpose */
		m->ppe += cap * (2.0 * (slots + 1) * (sizeof(uint32_t) + sizeof(double)) +
				 3 * sizeof(double) + 2 * sizeof(uint32_t));
	switch (dom->cfg.ppe_solver) {
	case MPS_PPE_CG_JACOBI:
		break;
	case MPS_PPE_CG_IC0: /* the lower triangle with the diagonal */
		m->preconditioner = cap * sizeof(uint32_t) +
				    rows * (0.5 * (per_row - 1.0) + 1.0) *
					    (sizeof(uint32_t) + sizeof(double));
		break;
	case MPS_PPE_CG_AMG:
		/* amg.c: the fine level's row arrays and float copy of the values; the pool of
		 * the coarse matrices, which holds the uncompacted rows of the first coarse level
		 * while it is built (as many entries as the fine matrix); the coarse levels' rows
		 * (aggregates of about 3 x 3 rows: tests/test_amg.c's 186,000 rows make 25,007
		 * coarse rows in all, 1/8 of the fine); a marker array of half the rows per thread;
		 * the coarsest level's dense factor (at most 400 x 400) */
		m->preconditioner = rows * (double)MEM_AMG_FINE_ROW + nnz * sizeof(float) +
				    nnz * (sizeof(uint32_t) + sizeof(double)) +
				    rows / 8.0 * (double)MEM_AMG_COARSE_ROW +
				    t * 0.5 * cap * sizeof(uint32_t) + 400.0 * 400.0 * sizeof(double);
		break;
	case MPS_PPE_CHOLMOD:
		/* CHOLMOD's supernodal factor after its nested-dissection ordering, with its
		 * workspace: about 175 n log2 n bytes for n rows, fitted to the peak resident
		 * memory of the Re = 200 square at D/dx = 10 and 25 (docs/reliability.md) */
		m->preconditioner = 175.0 * rows * log2(rows > 2.0 ? rows : 2.0);
		break;
	}
}

size_t sim_memory_bytes(const struct sim *s)
{
	struct sim_memory m;
#ifdef _OPENMP
	sim_memory_estimate(&s->dom, omp_get_max_threads(), &m);
#else
	sim_memory_estimate(&s->dom, 1, &m);
#endif
	return (size_t)(m.particles + m.neighbours + m.workspace + m.ppe + m.preconditioner);
}

/* Step 0: every reorder_interval steps the particles go to cell order (sums then walk
 * memory in order; a developed wake has mixed them), then the neighbour lists at r^n,
 * cut-off re_max + skin. The step number alone decides, so a restart repeats it. State
 * kept across steps by slot lives in struct particles, or finds its slots again by id
 * (means.c). */
static enum mps_status find_neighbours(const struct domain *dom, struct particles *p,
				       struct neighbours *nb, long step, struct workspace *w,
				       struct report *rep)
{
	if (dom->cfg.reorder_interval > 0 && step % dom->cfg.reorder_interval == 0) {
		neighbours_cell_order(nb, p, w->perm);
		particles_permute(p, w->perm, w->permute_buf);
	}
	if (w->reach) /* particles of several sizes: each list to its own reach */
		sizes_reach(dom, p, w->reach, w->scale);
	size_t worst = 0;
	enum mps_status rc = neighbours_build(nb, p, &worst);
	if (rc == MPS_ERR_SYSTEM)
		return report_fail(rep, rc, "step %ld: out of memory for the packed neighbour lists",
				   step + 1);
	if (rc != MPS_OK)
		return report_fail(rep, rc,
				   "step %ld: particle id %lld has more than %zu neighbours within "
				   "%.4g m (particles clustering)",
				   step + 1, (long long)p->id[worst], nb->max_per, nb->cutoff);
	return MPS_OK;
}

/* The velocity a wall particle has for the divergence (Steps 2 and 4): the piston's U, the
 * body's no-slip mirror with the corrected divergence, else 0. */
static inline void wall_velocity(const struct particles *p, const struct workspace *w, size_t i,
				 double U, int corrected, double *u, double *v)
{
	int piston = p->wall[i] == MPS_WALL_PISTON;
	int body = p->wall[i] == MPS_WALL_BODY && corrected;
	*u = piston ? U : body ? w->wall_u[i] : 0.0;
	*v = body ? w->wall_v[i] : 0.0;
}

/* Step 1: explicit viscosity (Koshizuka Laplacian, radius re_l, through op_laplacian_sums
 * with the viscous rule: fluid u_j; no-slip walls their mirror velocity; slip walls and the
 * piston skipped, no shear) and body force, then the prediction. Frozen outlet band:
 * u* = (U, 0), the band's column velocity, which by continuity is the inflow velocity.
 * Non-fluid: u* is what the divergence sees (the piston U; with the corrected divergence
 * the body's no-slip mirror; else 0). */
static void predict(const struct domain *dom, struct particles *p, const struct neighbours *nb,
		    double U, struct workspace *w, struct counters *ctr)
{
	const struct config *cfg = &dom->cfg;
	const int corrected = cfg->divergence == MPS_DIV_CORRECTED;
	const int frozen = cfg->outlet_velocity == MPS_OUTLET_FROZEN;
	const double c = cfg->nu * dom->coef_lap, dt = w->dt, gx = cfg->body_force_x;
	const struct op_velocity field = {p->u, p->v, w->wall_u, w->wall_v, 0,
					  cfg->y_boundary == MPS_Y_NOSLIP};
	const int sized = dom->geo.levels > 0;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] != MPS_FLUID) {
			if (p->type[i] != MPS_GHOST)
				wall_velocity(p, w, i, U, corrected, &w->u_star[i], &w->v_star[i]);
			continue;
		}
		w->visc_body_x[i] = w->visc_body_y[i] = 0.0;
		if (frozen && p->out[i]) {
			w->u_star[i] = U, w->v_star[i] = 0.0;
			continue;
		}
		/* at the particle's own spacing (sizes_prepare's radius; lambda ~ l^2, the volume) */
		const double re = sized ? w->re_at[i] : dom->re_l, ci = sized ? c / w->vol_at[i] : c;
		const struct op_lap_sums lap = op_laplacian_sums(p, nb, i, re, &field);
		w->u_star[i] = p->u[i] + dt * (ci * lap.u + gx);
		w->v_star[i] = p->v[i] + dt * (ci * lap.v);
		w->visc_body_x[i] = ci * lap.body_u, w->visc_body_y[i] = ci * lap.body_v;
	}
	if (sized)
		sizes_mixed_viscosity(dom, p, nb, w);
	/* positions to r* (fluid and piston); p->u keeps u^n until the correction */
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] == MPS_FLUID) {
			p->x[i] += dt * w->u_star[i];
			p->y[i] += dt * w->v_star[i];
		} else if (p->wall[i] == MPS_WALL_PISTON) {
			p->x[i] += dt * U;
		}
	}
	if (cfg->x_boundary == MPS_X_INFLOW_OUTFLOW) {
		ctr->piston_front += dt * U;
		ctr->piston_s += dt * U;
	}
}

/* A collision pair's normal speed of approach vn (> 0: approaching) and unit normal,
 * from the separation (dx, dy), r2 and the relative velocity u_i - u_j. */
static inline double approach_speed(double dx, double dy, double r2, double du, double dv,
				    double *nx, double *ny)
{
	double r = sqrt(r2);
	*nx = dx / r, *ny = dy / r;
	return du * *nx + dv * *ny;
}

/* Step 2: collision. Pairs closer than alpha_c times their mean spacing (l_i + l_j)/2 (dx
 * in a one-size case) and approaching lose their approaching normal velocity with
 * restitution e, shared by volume: (1 + e) V_j/(V_i + V_j) of it at i (the uniform
 * (1 + e)/2; a wall partner is infinitely heavy, 1 + e). Jacobi (gather) form: every fluid
 * particle sums its own changes, so the result does not depend on the order or thread
 * count. Returns the number of collision events. */
static size_t collide(const struct domain *dom, struct particles *p, const struct neighbours *nb,
		      struct workspace *w)
{
	const double alpha = dom->cfg.collision_over_dx, e = dom->cfg.restitution;
	if (alpha <= 0.0)
		return 0;
	const double reach = alpha * dom->geo.dx; /* the largest pair's distance */
	double *du = w->collision_du, *dv = w->collision_dv;
	const double *us = w->u_star, *vs = w->v_star, *l = p->l;
	size_t events = 0;
#pragma omp parallel for schedule(static) reduction(+ : events)
	for (size_t i = 0; i < p->count; i++) {
		du[i] = dv[i] = 0.0;
		if (p->type[i] != MPS_FLUID)
			continue;
		NEIGHBOURS_PAIRS(q, nb, p, i, reach, 1)
		{
			const uint32_t j = q.j;
			const double dist = alpha * (0.5 * (l[i] + l[j]));
			if (q.r2 <= 0.0 || q.r2 >= dist * dist)
				continue;
			double nx, ny;
			double vn = approach_speed(q.dx, q.dy, q.r2, us[i] - us[j], vs[i] - vs[j], &nx,
						   &ny);
			if (vn <= 0.0)
				continue;
			int wall = p->type[j] != MPS_FLUID;
			const double vi = l[i] * l[i], vj = l[j] * l[j];
			double f = wall ? (1.0 + e) : vj / (vi + vj) * (1.0 + e);
			du[i] -= f * vn * nx;
			dv[i] -= f * vn * ny;
			events += wall || i < j;
		}
	}
	if (events)
		for (size_t i = 0; i < p->count; i++) {
			if (p->type[i] != MPS_FLUID)
				continue;
			w->u_star[i] += du[i], w->v_star[i] += dv[i];
			p->x[i] += w->dt * du[i], p->y[i] += w->dt * dv[i];
		}
	return events;
}

/* Steps 3-4 (and the closing divergence of Step 13): number density and the divergence of
 * the velocity in w->u_star at the current positions. */
static const struct op_sel fluid_and_w1 = {MPS_MASK(MPS_FLUID) | MPS_MASK(MPS_WALL1),
					   MPS_MASK_ACTIVE, NULL};
static const struct op_sel fluid_only = {MPS_MASK(MPS_FLUID), MPS_MASK_ACTIVE, NULL};

/* The selection s less the mixed rows where sizes differ: their values come from the
 * operators across sizes (sim_sizes.h), evaluated after the uniform form over the same s. */
static struct op_sel but_mixed(const struct domain *dom, const struct workspace *w,
			       struct op_sel s)
{
	s.skip = dom->geo.levels > 0 ? w->mixed : NULL;
	return s;
}

static void divergence(const struct domain *dom, const struct particles *p,
		       const struct neighbours *nb, struct op_sel at, struct workspace *w)
{
	op_divergence(p, nb, radius_of(dom->re_g, w->re_g_at), OP_UNIFORM(dom->n0_g),
		      but_mixed(dom, w, at),
		      dom->cfg.divergence == MPS_DIV_CORRECTED, w->u_star, w->v_star, w->div);
	if (dom->geo.levels > 0)
		sizes_mixed_divergence(dom, p, nb, w, at, w->u_star, w->v_star, w->div);
}

/* The divergence of the velocity in w->u_star the source uses (Step 4; mps.ppe_source):
 * the step's divergence, or Khayyer & Gotoh's higher-order form (docs/method.md 6.7). */
static void source_divergence(const struct domain *dom, const struct particles *p,
			      const struct neighbours *nb, struct op_sel at, struct workspace *w,
			      double *div)
{
	if (dom->cfg.ppe_source == MPS_SRC_HIGHER_ORDER)
		op_divergence_higher_order(p, nb, dom->re_g, dom->coef_hs, but_mixed(dom, w, at),
					   dom->cfg.divergence == MPS_DIV_CORRECTED, w->u_star,
					   w->v_star, div);
	else
		op_divergence(p, nb, radius_of(dom->re_g, w->re_g_at), OP_UNIFORM(dom->n0_g),
			      but_mixed(dom, w, at),
			      dom->cfg.divergence == MPS_DIV_CORRECTED, w->u_star, w->v_star, div);
	if (dom->geo.levels > 0) /* config_steppable: zones take the divergence source */
		sizes_mixed_divergence(dom, p, nb, w, at, w->u_star, w->v_star, div);
}

/* The error-compensating source's inputs at the step's start (mps.ppe_ecs, docs/method.md
 * 6.7; Khayyer & Gotoh 2011 take them at time level n): the number density at r^n and the
 * source's divergence of u^n at r^n (walls with their Step 4 velocities at t^n). Uses
 * w->u_star as scratch before Step 1 writes it. */
static void ecs_inputs(const struct domain *dom, const struct particles *p,
		       const struct neighbours *nb, double U, struct workspace *w)
{
	const int corrected = dom->cfg.divergence == MPS_DIV_CORRECTED;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] == MPS_FLUID)
			w->u_star[i] = p->u[i], w->v_star[i] = p->v[i];
		else if (p->type[i] != MPS_GHOST)
			wall_velocity(p, w, i, U, corrected, &w->u_star[i], &w->v_star[i]);
	}
	op_number_density(p, nb, OP_UNIFORM(dom->re_n), fluid_and_w1, w->ecs_density);
	source_divergence(dom, p, nb, fluid_and_w1, w, w->ecs_rate);
}

/* Khayyer & Gotoh's error-compensating source at row i (docs/method.md 6.7), in the SPD
 * sign of b: with E = (n^n - n0)/n0 and R = the divergence of u^n at r^n,
 *     b_ECS = -|E| (rho/dt) R + |dt R| (rho/dt^2) E,
 * the rate part weighted by the density error and the density part by the rate, so that
 * both vanish on a lattice at rest or in uniform motion. */
static inline double ecs_term(double rho, double dt, double n0, double n, double rate)
{
	const double e = (n - n0) / n0;
	return -fabs(e) * rho / dt * rate + fabs(dt * rate) * rho / (dt * dt) * e;
}

/* Step 6: the mixed source b_i of the SPD system (see ppe.h) at F and W1 rows, with the
 * error-compensating part when mps.ppe_ecs is on. */
static void source(const struct domain *dom, const struct particles *p, const uint8_t *role,
		   const double *div_star, const struct workspace *w, double *b)
{
	const double rho = dom->cfg.rho, dt = w->dt, gm = dom->cfg.gamma_mix, n0 = dom->n0_n;
	const int wall_div = dom->cfg.wall_divergence, ecs = dom->cfg.ppe_ecs;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++) {
		if (role[i] != PPE_UNKNOWN) {
			b[i] = 0.0;
			continue;
		}
		int with_div = p->type[i] == MPS_FLUID || wall_div;
		double div = with_div ? div_star[i] : 0.0;
		const double ts = domain_source_step(dom, dt, p->l[i]); /* dt unless mps.source_cfl */
		b[i] = -(1.0 - gm) * rho / ts * div + gm * rho / (ts * ts) * (p->n[i] - n0) / n0;
		if (ecs && with_div)
			b[i] += ecs_term(rho, dt, n0, w->ecs_density[i], w->ecs_rate[i]);
	}
}

/* The PPE matrix of the case (mps.ppe_laplacian; docs/method.md Step 6, 6.7). */
static struct ppe_matrix ppe_matrix_of(const struct domain *dom)
{
	const struct config *c = &dom->cfg;
	struct ppe_matrix m = {c->ppe_laplacian, dom->re_l, dom->coef_lap,
			       c->divergence == MPS_DIV_CORRECTED, c->gradient != MPS_GRAD_MINIMUM,
			       c->outlet_velocity == MPS_OUTLET_FROZEN, NULL, NULL};
	if (c->ppe_laplacian == MPS_LAP_DIV_GRAD)
		m.re = dom->re_g, m.coef = dom->coef_div_grad;
	else if (c->ppe_laplacian == MPS_LAP_HIGHER_ORDER)
		m.coef = dom->coef_hl;
	else if (c->ppe_laplacian == MPS_LAP_PROJECTION)
		m.re = dom->re_g, m.coef = 2.0 / dom->n0_g;
	return m;
}

/* Steps 5-7: roles, source, assembly and solve (warm start from P^n). A solver failure is
 * reported with its own cause (ppe_solve's message) after the step number. */
static enum mps_status solve_pressure(const struct domain *dom, struct particles *p,
				      const struct neighbours *nb, struct ppe *ppe, long step,
				      double piston_front, struct workspace *w, struct sim_diag *d,
				      struct report *rep)
{
	boundary_roles(dom, p, piston_front, w->role);
	struct ppe_stats st;
	struct report why = report_to(NULL);
	enum mps_status rc;
	if (dom->geo.levels > 0) {
		rc = sizes_pressure(dom, p, nb, ppe, w, &st, &why);
	} else {
		source(dom, p, w->role, w->div, w, w->source);
		const struct ppe_matrix m = ppe_matrix_of(dom);
		rc = ppe_solve(ppe, p, nb, &m, w->role, w->source, dom->cfg.p_out, dom->cfg.eps_rel,
			       p->p, &st, &why);
	}
	if (rc != MPS_OK)
		return report_fail(rep, rc, "step %ld: %s", step, why.last);
	d->n_unknowns = st.unknowns;
	d->ppe_iterations = st.iterations;
	d->ppe_residual = st.residual;
	d->ppe_converged = st.converged;
	d->t_assemble = st.assemble_s, d->t_solve = st.solve_s;
	return MPS_OK;
}

/* Steps 8-9: dummy pressures, then the pressure gradient at fluid particles (the
 * minimum-pressure form by default, solver.gradient). */
static void pressure_gradient(const struct domain *dom, struct particles *p,
			      const struct neighbours *nb, struct workspace *w)
{
	boundary_dummy_pressure(dom, p, nb, w->role);
	op_gradient(p, nb, radius_of(dom->re_g, w->re_g_at), OP_UNIFORM(dom->n0_g),
		    but_mixed(dom, w, fluid_only), p->p,
		    dom->cfg.gradient != MPS_GRAD_CORRECTED, dom->cfg.gradient != MPS_GRAD_MINIMUM,
		    w->grad_px, w->grad_py);
	if (dom->geo.levels > 0)
		sizes_mixed_gradient(dom, p, nb, w);
}

/* Step 10: correction of velocity and position. */
static void correct(const struct domain *dom, struct particles *p, const struct workspace *w)
{
	const int frozen = dom->cfg.outlet_velocity == MPS_OUTLET_FROZEN;
	const double dt = w->dt, k = dt / dom->cfg.rho;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] != MPS_FLUID)
			continue;
		if (frozen && p->out[i]) {
			p->u[i] = w->u_star[i], p->v[i] = w->v_star[i];
			continue;
		}
		p->u[i] = w->u_star[i] - k * w->grad_px[i];
		p->v[i] = w->v_star[i] - k * w->grad_py[i];
		p->x[i] -= dt * k * w->grad_px[i];
		p->y[i] -= dt * k * w->grad_py[i];
	}
}

/* Step 11: Fickian particle shifting (docs/method.md section 6.1, Lind et al. 2012). The
 * concentration gradient counts fluid and wall particles alike, so walls repel:
 *     grad C_i = d/n0_g sum_j (r_j - r_i) W(r_ij; re_g) / |r_ij|^2,
 *     dr_i     = -A dx U dt grad C_i,  |dr_i| <= shift_max dx,
 * and the velocity follows by a first-order Taylor step, u_i += (grad u)_i . dr_i, with the
 * plain gradient over fluid and no-slip wall neighbours (their mirror velocities: the
 * viscous rule of op_viscous_partner). Zero on a perfect lattice; it moves particles from
 * crowded into sparse places (voids at corners, a collapsing lattice row). Outlet-band
 * particles and fluid within re_g of the piston are not shifted (docs/method.md 6.1; shifting
 * beside the piston drove a sawtooth divergence at its W1 layer with the refill period
 * dx/U). Gather form: dr and grad u are computed from the positions before any particle
 * moves. */
static void shift(const struct domain *dom, struct particles *p, const struct neighbours *nb,
		  struct workspace *w)
{
	const struct config *cfg = &dom->cfg;
	const double A = cfg->shift_coefficient;
	if (A <= 0.0)
		return;
	const int sized = dom->geo.levels > 0;
	const double dx = dom->geo.dx;
	const double c = 2.0 / dom->n0_g;
	const struct op_velocity field = {p->u, p->v, w->wall_u, w->wall_v, 0,
					  cfg->y_boundary == MPS_Y_NOSLIP};
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++) {
		w->shift_dx[i] = w->shift_dy[i] = w->shift_du[i] = w->shift_dv[i] = 0.0;
		if (p->type[i] != MPS_FLUID || p->out[i] || (sized && w->mixed[i]))
			continue;
		/* at the particle's own spacing: its radius, step and cap (sized: l_i, else dx) */
		const double l = sized ? p->l[i] : dx, re = sized ? w->re_g_at[i] : dom->re_g;
		const double D = A * l * cfg->u * w->dt, cap = cfg->shift_max_over_dx * l;
		double cx = 0.0, cy = 0.0, uxx = 0.0, uxy = 0.0, vxx = 0.0, vxy = 0.0;
		int skip = 0;
		NEIGHBOURS_PAIRS(q, nb, p, i, re, 1)
		{
			const double ddx = q.dx, ddy = q.dy, r2 = q.r2;
			if (r2 <= 0.0)
				continue;
			if (p->wall[q.j] == MPS_WALL_PISTON)
				skip = 1; /* the piston's refill keeps its own lattice */
			double wt = kernel_w(sqrt(r2), re) / r2;
			cx += wt * ddx, cy += wt * ddy;
			double uj, vj;
			if (!op_viscous_partner(p, &field, q.j, &uj, &vj))
				continue;
			uxx += wt * (uj - p->u[i]) * ddx, uxy += wt * (uj - p->u[i]) * ddy;
			vxx += wt * (vj - p->v[i]) * ddx, vxy += wt * (vj - p->v[i]) * ddy;
		}
		if (skip)
			continue;
		double sx = -D * c * cx, sy = -D * c * cy, m = sqrt(sx * sx + sy * sy);
		if (m > cap)
			sx *= cap / m, sy *= cap / m;
		w->shift_dx[i] = sx, w->shift_dy[i] = sy;
		w->shift_du[i] = c * (uxx * sx + uxy * sy);
		w->shift_dv[i] = c * (vxx * sx + vxy * sy);
	}
	if (sized) /* Step 9's arrays and the collisions' are free by now */
		sizes_mixed_shift(dom, p, nb, w, w->grad_px, w->grad_py, w->collision_du,
				  w->collision_dv);
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] != MPS_FLUID || p->out[i])
			continue;
		p->x[i] += w->shift_dx[i], p->y[i] += w->shift_dy[i];
		p->u[i] += w->shift_du[i], p->v[i] += w->shift_dv[i];
	}
}

/* The shedding trigger (docs/method.md 5.3): once, at the first step with t >= kick_time, a
 * transverse velocity kick_velocity_over_u U is added to the fluid in the D x D patch
 * just behind the body. Decided by the step number alone, so a restart repeats it exactly. */
static void kick(const struct domain *dom, struct particles *p, long step)
{
	const struct config *c = &dom->cfg;
	if (c->body == MPS_BODY_NONE || c->kick_time <= 0.0 || c->kick_velocity_over_u <= 0.0)
		return;
	long at = stepping_steps_to(&dom->steps, c->kick_time);
	if (step != at)
		return;
	const double half = 0.5 * c->d;
	for (size_t i = 0; i < p->count; i++)
		if (p->type[i] == MPS_FLUID && p->x[i] > c->centre_x + half &&
		    p->x[i] <= c->centre_x + 3 * half && fabs(p->y[i] - c->centre_y) <= half)
			p->v[i] += c->kick_velocity_over_u * c->u;
}

/* After Step 12: the force on the body, the shedding kick, an injected fault, and the
 * divergence of u^{n+1} at r^{n+1} for the diagnostics. step: the step just completed. */
static void after_step(const struct domain *dom, struct particles *p, const struct neighbours *nb,
		       struct workspace *w, long step, struct forces *force)
{
	if (dom->cfg.body != MPS_BODY_NONE)
		forces_compute(dom, p, w->visc_body_x, w->visc_body_y, force);
	kick(dom, p, step);
	debug_inject(dom, p, step);
	for (size_t i = 0; i < p->count; i++)
		if (p->type[i] == MPS_FLUID)
			w->u_star[i] = p->u[i], w->v_star[i] = p->v[i];
	divergence(dom, p, nb, fluid_only, w);
}

/* Step 13: diagnostics and the failure checks. step: the step being checked (1-based). */
static enum mps_status check_and_measure(const struct domain *dom, const struct particles *p,
					 const double *div, const uint8_t *mixed,
					 const struct boundary_events *ev,
					 struct counters *ctr, long step, struct sim_diag *d,
					 struct report *rep)
{
	const struct config *c = &dom->cfg;
	const double umax_allowed = c->max_velocity_over_u * c->u;
	size_t nf = 0, ng = 0, low = 0, ndc = 0;
	double sdev = 0.0, mdev = 0.0, umax = 0.0, cmax = 0.0, dmax = 0.0, su = 0.0, sp = 0.0;
	const int sized = dom->geo.levels > 0;
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] == MPS_GHOST) {
			ng++;
			continue;
		}
		if (p->type[i] != MPS_FLUID)
			continue;
		nf++;
		double uu = p->u[i], vv = p->v[i], pp = p->p[i];
		if (!isfinite(uu) || !isfinite(vv) || !isfinite(pp) || !isfinite(p->x[i]) ||
		    !isfinite(p->y[i]))
			return report_fail(rep, MPS_ERR_NUMERICAL,
					   "step %ld: non-finite %s at fluid particle id %lld", step,
					   !isfinite(pp) ? "pressure" : "velocity or position",
					   (long long)p->id[i]);
		double speed = sqrt(uu * uu + vv * vv);
		if (umax_allowed > 0.0 && speed > umax_allowed)
			return report_fail(rep, MPS_ERR_NUMERICAL,
					   "step %ld: velocity blow-up at fluid particle id %lld: |u| = "
					   "%.6g m/s > limits.max_velocity_over_u * U = %.6g m/s",
					   step, (long long)p->id[i], speed, umax_allowed);
		umax = fmax(umax, speed);
		cmax = fmax(cmax, speed / p->l[i]);
		if (p->out[i] || (sized && mixed[i])) /* no lattice reference where sizes meet */
			continue;
		double ratio = p->n[i] / dom->n0_n;
		if (ratio < c->min_density_ratio)
			return report_fail(rep, MPS_ERR_NUMERICAL,
					   "step %ld: number-density collapse at fluid particle id %lld: "
					   "n*/n0 = %.4g < limits.min_density_ratio = %.4g",
					   step, (long long)p->id[i], ratio, c->min_density_ratio);
		double dev = fabs(ratio - 1.0);
		sdev += dev, mdev = fmax(mdev, dev), ndc++;
		su += uu, sp += pp;
		low += ratio < 0.97;
		dmax = fmax(dmax, fabs(div[i]));
	}
	d->n_fluid = nf, d->n_ghost = ng, d->low_density = low;
	d->nd_dev_mean = ndc ? sdev / (double)ndc : 0.0;
	d->nd_dev_max = mdev;
	d->u_mean = ndc ? su / (double)ndc : 0.0;
	d->p_mean = ndc ? sp / (double)ndc : 0.0;
	d->div_max = dmax;
	d->cfl = stepping_dt(&dom->steps, step) * (sized ? cmax : umax / dom->geo.dx);
	long escape_limit = boundary_escape_limit(dom);
	if (ctr->escapes_total > escape_limit) /* naming the last particle that entered a wall */
		return report_fail(rep, MPS_ERR_NUMERICAL,
				   "%.399s; %ld particles have entered walls (limit %ld)",
				   ev->last_escape, ctr->escapes_total, escape_limit);
	if (!d->ppe_converged) {
		if (++ctr->ppe_bad_streak >= c->ppe_fail_steps)
			return report_fail(rep, MPS_ERR_NUMERICAL,
					   "step %ld: pressure solve did not converge for %d "
					   "consecutive steps (residual %.3g > solver.ppe_tol %.3g "
					   "after %d iterations)",
					   step, ctr->ppe_bad_streak, d->ppe_residual, c->ppe_tol,
					   d->ppe_iterations);
	} else {
		ctr->ppe_bad_streak = 0;
	}
	return MPS_OK;
}

/* The wall seconds since the last mark into *phase, and a new mark. */
static void phase_time(double *mark, double *phase)
{
	double t = clock_seconds();
	*phase = t - *mark, *mark = t;
}

enum mps_status sim_step(struct sim *s, struct report *rep)
{
	const struct domain *dom = &s->dom;
	struct particles *p = s->p;
	struct neighbours *nb = s->nb;
	struct workspace *w = &s->work;
	struct counters *ctr = &s->counters;
	struct sim_diag *d = &s->diag;
	const long step = ctr->step + 1; /* the step being made */
	const double U = domain_inflow_velocity(dom, stepping_time(&dom->steps, step));
	double mark = clock_seconds();
	enum mps_status rc;
	s->fail_step = step;
	w->dt = stepping_dt(&dom->steps, step);

	const int sized = dom->geo.levels > 0;
	if ((rc = find_neighbours(dom, p, nb, ctr->step, w, rep)) != MPS_OK) /* Step 0 */
		return rc;
	if (sized) {
		sizes_prepare(dom, p, nb, w);
		if (w->far_pair[0] != SIZE_MAX) {
			const size_t i = w->far_pair[0], j = w->far_pair[1];
			const double D = dom->cfg.d;
			return report_fail(rep, MPS_ERR_NUMERICAL,
					   "step %ld: refinement: fluid particle id %lld of D/dx %g at "
					   "(x, y) = (%.4g, %.4g) D from the body's centre meets id %lld "
					   "of D/dx %g, four times finer, which the operators do not "
					   "take (a stray that did not leave, docs/method.md 10.7)",
					   step, (long long)p->id[i], D / p->l[i],
					   (p->x[i] - dom->cfg.centre_x) / D,
					   (p->y[i] - dom->cfg.centre_y) / D, (long long)p->id[j],
					   D / p->l[j]);
		}
	}
	phase_time(&mark, &d->t_neighbours);
	boundary_wall_velocities(dom, p, nb, w->wall_u, w->wall_v); /* Step 1 */
	if (dom->cfg.ppe_ecs)
		ecs_inputs(dom, p, nb, domain_inflow_velocity(dom, stepping_time(&dom->steps, ctr->step)), w);
	predict(dom, p, nb, U, w, ctr);
	phase_time(&mark, &d->t_predict);
	d->collisions = collide(dom, p, nb, w); /* Step 2 */
	ctr->collisions_total += (long)d->collisions;
	phase_time(&mark, &d->t_collision);
	op_number_density(p, nb, radius_of(dom->re_n, w->re_n_at), but_mixed(dom, w, fluid_and_w1),
			  p->n); /* 3-4 */
	if (sized)
		sizes_mixed_density(dom, p, nb, w, fluid_and_w1);
	source_divergence(dom, p, nb, fluid_and_w1, w, w->div);
	phase_time(&mark, &d->t_density);
	rc = solve_pressure(dom, p, nb, s->ppe, step, ctr->piston_front, w, d, rep); /* 5-7 */
	if (rc != MPS_OK)
		return rc;
	mark = clock_seconds(); /* assembly and solve time themselves */
	pressure_gradient(dom, p, nb, w); /* Steps 8-9 */
	correct(dom, p, w);               /* Step 10 */
	shift(dom, p, nb, w);             /* Step 11 */
	phase_time(&mark, &d->t_correct);
	debug_inject_escapes(dom, p, step);
	if ((rc = boundary_update(dom, p, nb, U, ctr, &s->events, rep)) != MPS_OK) /* Step 12 */
		return rc;
	d->escapes = s->events.escapes, d->refills = s->events.refills;
	if (sized) { /* refinement and coarsening at the zone edges */
		struct refine_counts rf;
		rc = refine_update(&dom->geo, dom->cfg.centre_x, dom->cfg.centre_y, nb,
				   dom->re_max / dom->geo.dx, p, &ctr->next_id, w->mixed,
				   &rf); /* the checks pass over them */
		if (rc == MPS_ERR_CAPACITY)
			return report_fail(rep, rc, "step %ld: no free slot for a split particle's "
					   "children (capacity %zu particles)", step, p->capacity);
		if (rc != MPS_OK)
			return report_fail(rep, rc, "step %ld: out of memory for the refinement", step);
		d->splits = rf.splits, d->merges = rf.merges;
	}
	ctr->step = step;
	after_step(dom, p, nb, w, step, &s->force);
	phase_time(&mark, &d->t_boundary);
	return check_and_measure(dom, p, w->div, w->mixed, &s->events, ctr, step, d, rep); /* 13 */
}
