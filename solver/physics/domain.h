/* domain.h - what a run's particles live in, built once from the case and read-only from
 * then on: the case parameters, the snapped geometry and lattice, the box the neighbour
 * grid covers, the kernel radii and their lattice constants (n0, lambda), and the time
 * step with the two limits it was chosen from and its schedule (the CFL schedule: one step
 * before time.cfl_developed_from, another after). */
#ifndef MPS_DOMAIN_H
#define MPS_DOMAIN_H

#include <limits.h>

#include "base/report.h"
#include "base/status.h"
#include "case/config.h"
#include "physics/lattice.h"
#include "physics/neighbours.h"

/* The time steps of a run: dt0 for steps 1 .. switch_step, dt1 from then on (switch_step =
 * LONG_MAX without a schedule). The time after k steps is a closed form, k dt0 before the
 * switch, so that a run without a schedule keeps its times bit for bit. */
struct stepping {
	double dt0, dt1; /* s */
	long switch_step;
};

/* The step of step number k (1-based: the step from k - 1 to k). */
static inline double stepping_dt(const struct stepping *st, long k)
{
	return k <= st->switch_step ? st->dt0 : st->dt1;
}

/* The time after k steps (s). */
static inline double stepping_time(const struct stepping *st, long k)
{
	if (k <= st->switch_step)
		return (double)k * st->dt0;
	return (double)st->switch_step * st->dt0 + (double)(k - st->switch_step) * st->dt1;
}

/* The fewest steps whose time reaches t: ceil of the steps' quotient, one at most 1e-9 above
 * a whole number counted as that number (a run's step count to time.t_end). */
long stepping_steps_to(const struct stepping *st, double t);
/* The step count whose time is nearest t. */
long stepping_nearest(const struct stepping *st, double t);

/* An interval of simulated time as steps: every n0 steps up to the switch, every n1 steps
 * (counted from the switch) after it; 0 = never. */
struct every {
	long n0, n1, from;
};
struct every stepping_every(const struct stepping *st, double interval);
static inline int every_due(const struct every *e, long k)
{
	if (k <= e->from)
		return e->n0 > 0 && k % e->n0 == 0;
	return e->n1 > 0 && (k - e->from) % e->n1 == 0;
}

struct domain {
	struct config cfg;               /* the resolved case */
	struct geometry geo;             /* snapped to the lattice */
	struct layout lattice;           /* index ranges of the initial layout */
	struct box box;                  /* the box the cell grid covers */
	double re_n, re_g, re_l, re_max; /* m: density, gradient/divergence, Laplacian radii */
	double n0_n, n0_g, n0_l, lambda_l; /* lattice constants (lambda in m^2) */
	double coef_lap;                 /* 2d/(lambda_l n0_l), 1/m^2 */
	double coef_div_grad;            /* 2d/n0_g (dimensionless): the div_grad PPE matrix */
	double coef_hl;                  /* 2d/sum r^2 (W''-W'/r) at re_l (dimensionless): HL */
	double coef_hs;                  /* d/sum r (-W') at re_g (dimensionless): HS */
	double dt;                       /* s, the first step (steps.dt0) */
	double dt_cfl, dt_visc;          /* s, the two limits dt was chosen from */
	struct stepping steps;           /* the step of every step (time.cfl_developed) */
	double source_s_per_m;           /* mps.source_cfl / U (s/m), 0 when off */
};

/* The step the PPE source of a particle of spacing l divides by (mps.source_cfl): the
 * larger of the step dt and its own CFL's step; dt itself when the key is 0. */
static inline double domain_source_step(const struct domain *dom, double dt, double l)
{
	const double t = dom->source_s_per_m * l;
	return t > dt ? t : dt;
}

/* Build the domain of a resolved configuration. On failure the message is in rep and
 * dom holds nothing to free. */
enum mps_status domain_init(struct domain *dom, const struct config *cfg,
			    struct report *rep) MPS_MUST_CHECK;
void domain_free(struct domain *dom);

/* The inflow velocity U(t) with the cosine ramp (m/s). */
double domain_inflow_velocity(const struct domain *dom, double t);

#endif
