/* sim.c - simulation state and the MPS time step (design note section 2, Steps 0-13).
 *
 * One step n -> n+1, the paper's semi-implicit scheme (Lan et al. 2022, section 1):
 *   u*  = u^n + dt (nu <lap u>^n + g)                  explicit viscosity, eq. (8)
 *   r*  = r^n + dt u*                                  prediction (piston moved here too)
 *   <lap P>^{n+1} = (1-gamma) rho/dt <div u*> - gamma rho/dt^2 (n* - n0)/n0     eq. (4)
 *   u^{n+1} = u* - dt/rho <grad P>^{n+1},  r^{n+1} = r* - dt^2/rho <grad P>^{n+1}   eq. (6)
 * with the collision safety net after the prediction and the open-boundary bookkeeping
 * after the correction. */
#include "physics/sim.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "physics/boundary.h"
#include "physics/kernel.h"
#include "physics/operators.h"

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

static double now_s(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

double sim_inflow_velocity(const struct sim *s, double t)
{
	const double tr = s->cfg.ramp_time, U = s->cfg.u;
	if (tr > 0.0 && t < tr)
		return U * 0.5 * (1.0 - cos(3.141592653589793 * t / tr));
	return U;
}

/* Skin added to re_max for neighbour lists built at r^n and used at r*. */
#define SKIN_OVER_DX 0.5

enum mps_status sim_create(const struct config *cfg, struct sim **out, FILE *err)
{
	struct sim *s = calloc(1, sizeof *s);
	if (!s)
		return MPS_ERR_SYSTEM;
	s->cfg = *cfg;
	const double dx = config_dx(cfg);
	s->re_n = cfg->re_n_over_dx * dx;
	s->re_g = cfg->re_g_over_dx * dx;
	s->re_l = cfg->re_l_over_dx * dx;
	s->re_max = fmax(s->re_l, fmax(s->re_n, s->re_g));
	double lam;
	kernel_lattice_constants(s->re_n, dx, 0, &s->n0_n, &lam);
	kernel_lattice_constants(s->re_g, dx, 0, &s->n0_g, &lam);
	kernel_lattice_constants(s->re_l, dx, 0, &s->n0_l, &s->lambda_l);
	s->coef_lap = 4.0 / (s->lambda_l * s->n0_l);

	/* Time step: the advective CFL, and half the Gershgorin bound of forward-Euler
	 * viscosity. |<lap>| <= 2 (2d/(lambda n0)) sum_j W = 8 n_i/(lambda n0), so explicit
	 * viscosity is stable for dt <= lambda/(4 nu) while n_i <= n0; half of it leaves room
	 * for crowding: dt_visc = lambda_l/(8 nu) (0.33 dx^2/nu at re_l = 3.1 dx, against the
	 * lattice's exact 1.10 dx^2/nu). */
	s->dt_cfl = cfg->u > 0.0 ? cfg->cfl * dx / cfg->u : HUGE_VAL;
	s->dt_visc = s->lambda_l / (8.0 * cfg->nu);
	s->dt = cfg->dt > 0.0 ? cfg->dt : fmin(s->dt_cfl, s->dt_visc);

	enum mps_status rc = boundary_build(s, err);
	if (rc != MPS_OK) {
		sim_destroy(&s);
		return rc;
	}
	size_t cap = s->p->capacity;
	double cutoff = s->re_max + SKIN_OVER_DX * dx;
	size_t slots = list_slots(cutoff / dx);
	rc = neighbours_create(&s->nb_box, cutoff, cap, slots, &s->nb);
	double inner = fmax(s->re_n, s->re_g); /* the short radii: density, gradient, divergence */
	if (rc == MPS_OK && inner < s->re_max)
		neighbours_split(s->nb, inner + SKIN_OVER_DX * dx, inner);
	if (rc == MPS_ERR_INPUT)
		fprintf(err, "%s: geometry: a periodic direction must span at least three cells "
			     "of %.6g m (the cut-off)\n", cfg->name, cutoff);
	if (rc == MPS_OK)
		rc = ppe_create(cap, slots, cfg->ppe_solver, cfg->ppe_tol, cfg->ppe_max_iter, &s->ppe);
	double **scr[] = {&s->us, &s->vs, &s->uw, &s->vw, &s->div, &s->src, &s->gx, &s->gy,
			  &s->du, &s->dv, &s->fvx, &s->fvy};
	for (size_t k = 0; rc == MPS_OK && k < sizeof scr / sizeof scr[0]; k++)
		if (!(*scr[k] = calloc(cap, sizeof(double))))
			rc = MPS_ERR_SYSTEM;
	if (rc == MPS_OK && (!(s->role = calloc(cap, 1)) || !(s->perm = calloc(cap, sizeof(uint32_t))) ||
			     !(s->permute_buf = calloc(cap, 8))))
		rc = MPS_ERR_SYSTEM;
	if (rc != MPS_OK) {
		sim_destroy(&s);
		return rc;
	}
	boundary_flag_band(s);
	/* initial number density, for output and diagnostics */
	size_t worst = 0;
	if (neighbours_build(s->nb, s->p, &worst) == MPS_OK)
		op_number_density(s->p, s->nb, s->re_n,
				  (struct op_sel){MPS_MASK_ACTIVE, MPS_MASK_ACTIVE}, s->p->n);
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
	free(s->geo.row_y);
	free(s->us), free(s->vs), free(s->uw), free(s->vw), free(s->div), free(s->src);
	free(s->gx), free(s->gy), free(s->du), free(s->dv), free(s->role);
	free(s->fvx), free(s->fvy), free(s->perm), free(s->permute_buf);
	free(s);
	*ps = NULL;
}

size_t sim_memory_bytes(const struct sim *s)
{
	size_t cap = s->p->capacity, slots = s->nb->max_per;
	size_t per = 9 * sizeof(double) + sizeof(int64_t) + 3; /* particles */
	per += 12 * sizeof(double) + 1 + 4 + 8;                  /* scratch, permutation */
	per += 5 * sizeof(uint32_t) + 2 * sizeof(double) +       /* neighbours: grid, counts, */
	       slots * sizeof(uint32_t);                         /* cell-order positions, lists */
	per += (slots + 1) * (sizeof(uint32_t) + sizeof(double)) * (s->cfg.ppe_solver == MPS_PPE_CG_IC0 ? 2 : 1);
	per += 8 * sizeof(double) + 2 * sizeof(uint32_t);        /* PPE vectors */
	return cap * per;
}

/* Step 1: explicit viscosity (Koshizuka Laplacian, radius re_l) and body force, prediction.
 * u~_j: fluid u_j; no-slip walls their mirror velocity (uw); slip walls and the piston are
 * skipped (no shear). Frozen outlet band: u* = (U, 0), the band's column velocity, which by
 * continuity is the inflow velocity. */
/* The velocity neighbour j contributes to a viscous or velocity-gradient sum: its own for
 * fluid, the no-slip mirror (s->uw, s->vw) for body walls and no-slip side walls; 0 (skip)
 * for slip walls and the piston, which take no part in the velocity sums. */
static inline int neighbour_velocity(const struct sim *s, uint32_t j, int noslip_side, double *u,
				     double *v)
{
	const struct particles *p = s->p;
	if (p->type[j] == MPS_FLUID) {
		*u = p->u[j], *v = p->v[j];
		return 1;
	}
	if ((p->wall[j] == MPS_WALL_SIDE && noslip_side) || p->wall[j] == MPS_WALL_BODY) {
		*u = s->uw[j], *v = s->vw[j];
		return 1;
	}
	return 0;
}

static void predict(struct sim *s, double U)
{
	struct particles *p = s->p;
	const int corrected = s->cfg.divergence == MPS_DIV_CORRECTED;
	const int noslip_side = s->cfg.y_boundary == MPS_Y_NOSLIP;
	const int frozen = s->cfg.outlet_velocity == MPS_OUTLET_FROZEN;
	const double re2 = s->re_l * s->re_l, c = s->cfg.nu * s->coef_lap, dt = s->dt;
	const double gx = s->cfg.body_force_x;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] != MPS_FLUID) {
			if (p->type[i] != MPS_GHOST) {
				/* the corrected divergence sees the body's no-slip mirror */
				int piston = p->wall[i] == MPS_WALL_PISTON;
				int body = p->wall[i] == MPS_WALL_BODY && corrected;
				s->us[i] = piston ? U : body ? s->uw[i] : 0.0;
				s->vs[i] = body ? s->vw[i] : 0.0;
			}
			continue;
		}
		s->fvx[i] = s->fvy[i] = 0.0;
		if (frozen && p->out[i]) {
			s->us[i] = U, s->vs[i] = 0.0;
			continue;
		}
		const uint32_t *li = neighbours_of(s->nb, i);
		double su = 0.0, sv = 0.0, bu = 0.0, bv = 0.0;
		for (uint32_t k = 0, e = neighbours_span(s->nb, i, s->re_l); k < e; k++) {
			uint32_t j = li[k];
			double uj, vj;
			if (!neighbour_velocity(s, j, noslip_side, &uj, &vj))
				continue;
			double ddx, ddy;
			box_sep(&s->nb->box, p->x[j] - p->x[i], p->y[j] - p->y[i], &ddx, &ddy);
			double r2 = ddx * ddx + ddy * ddy;
			if (r2 >= re2)
				continue;
			double w = kernel_w(sqrt(r2), s->re_l);
			su += w * (uj - p->u[i]);
			sv += w * (vj - p->v[i]);
			if (p->wall[j] == MPS_WALL_BODY)
				bu += w * (uj - p->u[i]), bv += w * (vj - p->v[i]);
		}
		s->us[i] = p->u[i] + dt * (c * su + gx);
		s->vs[i] = p->v[i] + dt * (c * sv);
		s->fvx[i] = c * bu, s->fvy[i] = c * bv;
	}
	/* positions to r* (fluid and piston); p->u keeps u^n until the correction */
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] == MPS_FLUID) {
			p->x[i] += dt * s->us[i];
			p->y[i] += dt * s->vs[i];
		} else if (p->wall[i] == MPS_WALL_PISTON) {
			p->x[i] += dt * U;
		}
	}
	if (s->cfg.x_boundary == MPS_X_INFLOW_OUTFLOW) {
		s->piston_front += dt * U;
		s->piston_s += dt * U;
	}
}

/* Step 2: collision. Pairs closer than alpha_c dx and approaching lose their approaching
 * normal velocity with restitution e (equal masses; a wall partner is infinitely heavy).
 * Jacobi (gather) form: every fluid particle sums its own changes, so the result does not
 * depend on the order or thread count. */
static size_t collide(struct sim *s)
{
	struct particles *p = s->p;
	const double dist = s->cfg.collision_over_dx * s->geo.dx, e = s->cfg.restitution;
	if (dist <= 0.0)
		return 0;
	size_t events = 0;
#pragma omp parallel for schedule(static) reduction(+ : events)
	for (size_t i = 0; i < p->count; i++) {
		s->du[i] = s->dv[i] = 0.0;
		if (p->type[i] != MPS_FLUID)
			continue;
		const uint32_t *li = neighbours_of(s->nb, i);
		for (uint32_t k = 0, end = neighbours_span(s->nb, i, dist); k < end; k++) {
			uint32_t j = li[k];
			double ddx, ddy;
			box_sep(&s->nb->box, p->x[j] - p->x[i], p->y[j] - p->y[i], &ddx, &ddy);
			double r2 = ddx * ddx + ddy * ddy;
			if (r2 >= dist * dist || r2 <= 0.0)
				continue;
			double r = sqrt(r2), nx = ddx / r, ny = ddy / r;
			double vn = (s->us[i] - s->us[j]) * nx + (s->vs[i] - s->vs[j]) * ny;
			if (vn <= 0.0)
				continue;
			int wall = p->type[j] != MPS_FLUID;
			double f = wall ? (1.0 + e) : 0.5 * (1.0 + e);
			s->du[i] -= f * vn * nx;
			s->dv[i] -= f * vn * ny;
			events += wall || i < j;
		}
	}
	if (events)
		for (size_t i = 0; i < p->count; i++) {
			if (p->type[i] != MPS_FLUID)
				continue;
			s->us[i] += s->du[i], s->vs[i] += s->dv[i];
			p->x[i] += s->dt * s->du[i], p->y[i] += s->dt * s->dv[i];
		}
	return events;
}

/* Step 6: the mixed source b_i of the SPD system (see ppe.h) at F and W1 rows. */
static void source(struct sim *s)
{
	const struct particles *p = s->p;
	const double rho = s->cfg.rho, dt = s->dt, gm = s->cfg.gamma_mix;
	const int wall_div = s->cfg.wall_divergence;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++) {
		if (s->role[i] != PPE_UNKNOWN) {
			s->src[i] = 0.0;
			continue;
		}
		double div = (p->type[i] == MPS_FLUID || wall_div) ? s->div[i] : 0.0;
		s->src[i] = -(1.0 - gm) * rho / dt * div +
			    gm * rho / (dt * dt) * (p->n[i] - s->n0_n) / s->n0_n;
	}
}

/* Step 10: correction of velocity and position. */
static void correct(struct sim *s)
{
	struct particles *p = s->p;
	const int frozen = s->cfg.outlet_velocity == MPS_OUTLET_FROZEN;
	const double k = s->dt / s->cfg.rho;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] != MPS_FLUID)
			continue;
		if (frozen && p->out[i]) {
			p->u[i] = s->us[i], p->v[i] = s->vs[i];
			continue;
		}
		p->u[i] = s->us[i] - k * s->gx[i];
		p->v[i] = s->vs[i] - k * s->gy[i];
		p->x[i] -= s->dt * k * s->gx[i];
		p->y[i] -= s->dt * k * s->gy[i];
	}
}

/* Step 11: Fickian particle shifting (design note section 6.1, Lind et al. 2012). The
 * concentration gradient counts fluid and wall particles alike, so walls repel:
 *     grad C_i = d/n0_g sum_j (r_j - r_i) W(r_ij; re_g) / |r_ij|^2,
 *     dr_i     = -A dx U dt grad C_i,  |dr_i| <= shift_max dx,
 * and the velocity follows by a first-order Taylor step, u_i += (grad u)_i . dr_i, with the
 * plain gradient over fluid and no-slip wall neighbours (their mirror velocities). Zero on a
 * perfect lattice; it moves particles from crowded into sparse places (voids at corners, a
 * collapsing lattice row). Outlet-band particles and fluid within re_g of the piston are not
 * shifted (design note 6.1; shifting beside the piston drove a sawtooth divergence at its
 * W1 layer with the refill period dx/U). Gather form: dr and grad u are computed from the
 * positions before any particle moves. */
static void shift(struct sim *s)
{
	struct particles *p = s->p;
	const double A = s->cfg.shift_coefficient;
	if (A <= 0.0)
		return;
	const double dx = s->geo.dx, re = s->re_g, re2 = re * re;
	const double D = A * dx * s->cfg.u * s->dt, cap = s->cfg.shift_max_over_dx * dx;
	const double c = 2.0 / s->n0_g;
	const int noslip_side = s->cfg.y_boundary == MPS_Y_NOSLIP;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++) {
		s->du[i] = s->dv[i] = s->gx[i] = s->gy[i] = 0.0;
		if (p->type[i] != MPS_FLUID || p->out[i])
			continue;
		const uint32_t *li = neighbours_of(s->nb, i);
		double cx = 0.0, cy = 0.0, uxx = 0.0, uxy = 0.0, vxx = 0.0, vxy = 0.0;
		int skip = 0;
		for (uint32_t k = 0, e = neighbours_span(s->nb, i, re); k < e; k++) {
			uint32_t j = li[k];
			double ddx, ddy;
			box_sep(&s->nb->box, p->x[j] - p->x[i], p->y[j] - p->y[i], &ddx, &ddy);
			double r2 = ddx * ddx + ddy * ddy;
			if (r2 >= re2 || r2 <= 0.0)
				continue;
			if (p->wall[j] == MPS_WALL_PISTON)
				skip = 1; /* the piston's refill keeps its own lattice */
			double w = kernel_w(sqrt(r2), re) / r2;
			cx += w * ddx, cy += w * ddy;
			double uj, vj;
			if (!neighbour_velocity(s, j, noslip_side, &uj, &vj))
				continue;
			uxx += w * (uj - p->u[i]) * ddx, uxy += w * (uj - p->u[i]) * ddy;
			vxx += w * (vj - p->v[i]) * ddx, vxy += w * (vj - p->v[i]) * ddy;
		}
		if (skip)
			continue;
		double sx = -D * c * cx, sy = -D * c * cy, m = sqrt(sx * sx + sy * sy);
		if (m > cap)
			sx *= cap / m, sy *= cap / m;
		s->du[i] = sx, s->dv[i] = sy;
		s->gx[i] = c * (uxx * sx + uxy * sy);
		s->gy[i] = c * (vxx * sx + vxy * sy);
	}
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] != MPS_FLUID || p->out[i])
			continue;
		p->x[i] += s->du[i], p->y[i] += s->dv[i];
		p->u[i] += s->gx[i], p->v[i] += s->gy[i];
	}
}

/* Step 13: diagnostics and the failure checks. */
static enum mps_status check_and_measure(struct sim *s)
{
	struct particles *p = s->p;
	struct sim_diag *d = &s->diag;
	const struct config *c = &s->cfg;
	const double umax_allowed = c->max_velocity_over_u * c->u;
	size_t nf = 0, ng = 0, low = 0, ndc = 0;
	double sdev = 0.0, mdev = 0.0, umax = 0.0, dmax = 0.0, su = 0.0, sp = 0.0;
	const long step = s->fail_step; /* the step being checked */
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
		    !isfinite(p->y[i])) {
			snprintf(s->fail_message, sizeof s->fail_message,
				 "step %ld: non-finite %s at fluid particle id %lld", step,
				 !isfinite(pp) ? "pressure" : "velocity or position",
				 (long long)p->id[i]);
			return MPS_ERR_NUMERICAL;
		}
		double speed = sqrt(uu * uu + vv * vv);
		if (umax_allowed > 0.0 && speed > umax_allowed) {
			snprintf(s->fail_message, sizeof s->fail_message,
				 "step %ld: velocity blow-up at fluid particle id %lld: |u| = %.6g m/s "
				 "> limits.max_velocity_over_u * U = %.6g m/s",
				 step, (long long)p->id[i], speed, umax_allowed);
			return MPS_ERR_NUMERICAL;
		}
		umax = fmax(umax, speed);
		if (p->out[i])
			continue;
		double ratio = p->n[i] / s->n0_n;
		if (ratio < c->min_density_ratio) {
			snprintf(s->fail_message, sizeof s->fail_message,
				 "step %ld: number-density collapse at fluid particle id %lld: "
				 "n*/n0 = %.4g < limits.min_density_ratio = %.4g",
				 step, (long long)p->id[i], ratio, c->min_density_ratio);
			return MPS_ERR_NUMERICAL;
		}
		double dev = fabs(ratio - 1.0);
		sdev += dev, mdev = fmax(mdev, dev), ndc++;
		su += uu, sp += pp;
		low += ratio < 0.97;
		dmax = fmax(dmax, fabs(s->div[i]));
	}
	d->n_fluid = nf, d->n_ghost = ng, d->low_density = low;
	d->nd_dev_mean = ndc ? sdev / (double)ndc : 0.0;
	d->nd_dev_max = mdev;
	d->u_mean = ndc ? su / (double)ndc : 0.0;
	d->p_mean = ndc ? sp / (double)ndc : 0.0;
	d->div_max = dmax;
	d->cfl = s->dt * umax / s->geo.dx;
	long escape_limit = (long)fmax(10.0, 1e-3 * (double)s->geo.n_fluid0);
	if (s->escapes_total > escape_limit) {
		/* fail_message already names the last particle that entered a wall */
		char last[400];
		memcpy(last, s->fail_message, sizeof last - 1);
		last[sizeof last - 1] = 0;
		snprintf(s->fail_message, sizeof s->fail_message,
			 "%.400s; %ld particles have entered walls (limit %ld)", last,
			 s->escapes_total, escape_limit);
		return MPS_ERR_NUMERICAL;
	}
	if (!d->ppe_converged) {
		if (++s->ppe_bad_streak >= c->ppe_fail_steps) {
			snprintf(s->fail_message, sizeof s->fail_message,
				 "step %ld: pressure solve did not converge for %d consecutive steps "
				 "(residual %.3g > solver.ppe_tol %.3g after %d iterations)",
				 step, s->ppe_bad_streak, d->ppe_residual, c->ppe_tol, d->ppe_iterations);
			return MPS_ERR_NUMERICAL;
		}
	} else {
		s->ppe_bad_streak = 0;
	}
	return MPS_OK;
}

/* The shedding trigger (design note 5.3): once, at the first step with t >= kick_time, a
 * transverse velocity kick_velocity_over_u U is added to the fluid in the D x D patch
 * just behind the body. Decided by the step number alone, so a restart repeats it exactly. */
static void kick(struct sim *s)
{
	const struct config *c = &s->cfg;
	if (c->body == MPS_BODY_NONE || c->kick_time <= 0.0 || c->kick_velocity_over_u <= 0.0)
		return;
	long at = (long)ceil(c->kick_time / s->dt - 1e-9);
	if (s->step != at)
		return;
	struct particles *p = s->p;
	const double half = 0.5 * c->d;
	for (size_t i = 0; i < p->count; i++)
		if (p->type[i] == MPS_FLUID && p->x[i] > c->centre_x + half &&
		    p->x[i] <= c->centre_x + 3 * half && fabs(p->y[i] - c->centre_y) <= half)
			p->v[i] += c->kick_velocity_over_u * c->u;
}

enum mps_status sim_step(struct sim *s)
{
	struct particles *p = s->p;
	struct sim_diag *d = &s->diag;
	const double t_new = (double)(s->step + 1) * s->dt;
	const double U = sim_inflow_velocity(s, t_new);
	const struct op_sel fw = {MPS_MASK(MPS_FLUID) | MPS_MASK(MPS_WALL1), MPS_MASK_ACTIVE};
	const int corrected = s->cfg.divergence == MPS_DIV_CORRECTED;
	enum mps_status rc;
	double t0 = now_s(), t1;
	s->fail_message[0] = 0;
	s->fail_step = s->step + 1;

	/* Step 0: every reorder_interval steps the particles go to cell order (sums then walk
	 * memory in order; a developed wake has mixed them), then the neighbour lists at r^n,
	 * cut-off re_max + skin. The step number alone decides, so a restart repeats it. The
	 * scratch arrays of struct sim are rewritten within each step before they are read;
	 * state kept across steps by slot lives in struct particles, or finds its slots again
	 * by id (means.c). */
	if (s->cfg.reorder_interval > 0 && s->step % s->cfg.reorder_interval == 0) {
		neighbours_cell_order(s->nb, p, s->perm);
		particles_permute(p, s->perm, s->permute_buf);
	}
	size_t worst = 0;
	rc = neighbours_build(s->nb, p, &worst);
	if (rc != MPS_OK) {
		snprintf(s->fail_message, sizeof s->fail_message,
			 "step %ld: particle id %lld has more than %zu neighbours within %.4g m "
			 "(particles clustering)",
			 s->step + 1, (long long)p->id[worst], s->nb->max_per, s->nb->cutoff);
		return rc;
	}
	t1 = now_s(), d->t_neighbours = t1 - t0, t0 = t1;

	/* Step 1: viscosity, prediction, piston */
	boundary_wall_velocities(s);
	predict(s, U);
	t1 = now_s(), d->t_predict = t1 - t0, t0 = t1;

	/* Step 2: collision */
	d->collisions = collide(s);
	s->collisions_total += (long)d->collisions;
	t1 = now_s(), d->t_collision = t1 - t0, t0 = t1;

	/* Steps 3-4: number density and divergence of u* at r* */
	op_number_density(p, s->nb, s->re_n, fw, p->n);
	op_divergence(p, s->nb, s->re_g, s->n0_g, fw, corrected, s->us, s->vs, s->div);
	t1 = now_s(), d->t_density = t1 - t0, t0 = t1;

	/* Steps 5-7: roles, source, assembly and solve (warm start from P^n) */
	boundary_roles(s);
	source(s);
	struct ppe_stats st;
	rc = ppe_solve(s->ppe, p, s->nb, s->re_l, s->coef_lap, s->role, s->src, s->cfg.p_out,
		       s->cfg.eps_rel, p->p, &st);
	if (rc != MPS_OK) {
		snprintf(s->fail_message, sizeof s->fail_message,
			 "step %ld: the direct pressure solve failed (matrix not positive definite)",
			 s->step + 1);
		return MPS_ERR_NUMERICAL;
	}
	d->n_unknowns = st.unknowns;
	d->ppe_iterations = st.iterations;
	d->ppe_residual = st.residual;
	d->ppe_converged = st.converged;
	d->t_assemble = st.assemble_s, d->t_solve = st.solve_s;
	t0 = now_s();

	/* Steps 8-10: dummy pressures, pressure gradient (minimum-pressure form by default),
	 * correction */
	boundary_dummy_pressure(s);
	op_gradient(p, s->nb, s->re_g, s->n0_g,
		    (struct op_sel){MPS_MASK(MPS_FLUID), MPS_MASK_ACTIVE}, p->p,
		    s->cfg.gradient != MPS_GRAD_CORRECTED, s->cfg.gradient != MPS_GRAD_MINIMUM,
		    s->gx, s->gy);
	correct(s);
	shift(s);
	t1 = now_s(), d->t_correct = t1 - t0, t0 = t1;

	/* Step 12: open boundaries */
	rc = boundary_update(s, U);
	if (rc != MPS_OK)
		return rc;
	s->step++;
	if (s->cfg.body != MPS_BODY_NONE)
		forces_compute(s, &s->force);
	kick(s);
	if (s->cfg.inject_blowup_step > 0 && s->step == s->cfg.inject_blowup_step)
		for (size_t i = 0; i < p->count; i++)
			if (p->type[i] == MPS_FLUID && !p->out[i]) {
				p->u[i] = 1e6 * s->cfg.u;
				break;
			}
	/* the divergence of u^{n+1} at r^{n+1}, for the diagnostics */
	for (size_t i = 0; i < p->count; i++)
		if (p->type[i] == MPS_FLUID)
			s->us[i] = p->u[i], s->vs[i] = p->v[i];
	op_divergence(p, s->nb, s->re_g, s->n0_g,
		      (struct op_sel){MPS_MASK(MPS_FLUID), MPS_MASK_ACTIVE}, corrected, s->us, s->vs,
		      s->div);
	t1 = now_s(), d->t_boundary = t1 - t0;

	/* Step 13 */
	return check_and_measure(s);
}
