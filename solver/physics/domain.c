/* domain.c - the radii, lattice constants, time step and snapped lattice of a case (see
 * domain.h). */
#include "physics/domain.h"

#include <math.h>

#include "physics/kernel.h"

enum mps_status domain_init(struct domain *dom, const struct config *cfg, struct report *rep)
{
	dom->cfg = *cfg;
	const double dx = config_dx(cfg);
	dom->re_n = cfg->re_n_over_dx * dx;
	dom->re_g = cfg->re_g_over_dx * dx;
	dom->re_l = cfg->re_l_over_dx * dx;
	dom->re_max = fmax(dom->re_l, fmax(dom->re_n, dom->re_g));
	double lam;
	kernel_lattice_constants(dom->re_n, dx, 0, &dom->n0_n, &lam);
	kernel_lattice_constants(dom->re_g, dx, 0, &dom->n0_g, &lam);
	kernel_lattice_constants(dom->re_l, dx, 0, &dom->n0_l, &dom->lambda_l);
	dom->coef_lap = 4.0 / (dom->lambda_l * dom->n0_l);
	/* the higher-order forms, normalised on the lattice like lambda (docs/method.md 6.7) */
	double hl_r2, hs_r, unused;
	kernel_lattice_moments(dom->re_l, dx, &hl_r2, &unused);
	kernel_lattice_moments(dom->re_g, dx, &unused, &hs_r);
	dom->coef_div_grad = 4.0 / dom->n0_g;
	dom->coef_hl = 4.0 / hl_r2;
	dom->coef_hs = 2.0 / hs_r;

	/* Time step: the advective CFL, and half the Gershgorin bound of forward-Euler
	 * viscosity. |<lap>| <= 2 (2d/(lambda n0)) sum_j W = 8 n_i/(lambda n0), so explicit
	 * viscosity is stable for dt <= lambda/(4 nu) while n_i <= n0; half of it leaves room
	 * for crowding: dt_visc = lambda_l/(8 nu) (0.33 dx^2/nu at re_l = 3.1 dx, against the
	 * lattice's exact 1.10 dx^2/nu). */
	/* with refined zones, the finest level's: the CFL limit scales with dx, the viscous one
	 * (lambda) with dx^2 */
	const double f = (double)(1 << cfg->resolution_levels);
	dom->dt_cfl = cfg->u > 0.0 ? cfg->cfl * dx / f / cfg->u : HUGE_VAL;
	dom->dt_visc = dom->lambda_l / (f * f) / (8.0 * cfg->nu);
	dom->dt = cfg->dt > 0.0 ? cfg->dt : fmin(dom->dt_cfl, dom->dt_visc);
	dom->steps = (struct stepping){ .dt0 = dom->dt, .dt1 = dom->dt, .switch_step = LONG_MAX };
	if (cfg->cfl_developed > 0.0) { /* config_finish: dt from the Courant number, U > 0 */
		dom->steps.dt1 = fmin(cfg->cfl_developed * dx / f / cfg->u, dom->dt_visc);
		dom->steps.switch_step = (long)ceil(cfg->cfl_developed_from / dom->dt - 1e-9);
	}

	dom->source_s_per_m = cfg->source_cfl > 0.0 ? cfg->source_cfl / cfg->u : 0.0;

	enum mps_status rc = lattice_snap(cfg, dom->re_max, &dom->geo, &dom->lattice, &dom->box, rep);
	if (rc != MPS_OK)
		lattice_free(&dom->geo);
	return rc;
}

void domain_free(struct domain *dom)
{
	lattice_free(&dom->geo);
}

double domain_inflow_velocity(const struct domain *dom, double t)
{
	const double tr = dom->cfg.ramp_time, U = dom->cfg.u;
	if (tr > 0.0 && t < tr)
		return U * 0.5 * (1.0 - cos(3.141592653589793 * t / tr));
	return U;
}

long stepping_steps_to(const struct stepping *st, double t)
{
	const double t_switch = (double)st->switch_step * st->dt0;
	if (st->switch_step == LONG_MAX || t <= t_switch)
		return (long)ceil(t / st->dt0 - 1e-9);
	return st->switch_step + (long)ceil((t - t_switch) / st->dt1 - 1e-9);
}

long stepping_nearest(const struct stepping *st, double t)
{
	const double t_switch = (double)st->switch_step * st->dt0;
	if (st->switch_step == LONG_MAX || t <= t_switch)
		return lround(t / st->dt0);
	return st->switch_step + lround((t - t_switch) / st->dt1);
}

struct every stepping_every(const struct stepping *st, double interval)
{
	return (struct every){ .n0 = config_every_steps(interval, st->dt0),
			       .n1 = config_every_steps(interval, st->dt1),
			       .from = st->switch_step };
}
