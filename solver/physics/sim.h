/* sim.h - the whole simulation state and one MPS time step.
 *
 * sim_step() follows the design note's Steps 0-13 in order: neighbour search, explicit
 * viscosity and prediction (piston moved here), collision, number density and divergence
 * at the predicted positions, PPE classification, assembly and solve, dummy pressures,
 * minimum-pressure gradient, correction, open-boundary bookkeeping, diagnostics. */
#ifndef MPS_SIM_H
#define MPS_SIM_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include "case/config.h"
#include "physics/neighbours.h"
#include "physics/particles.h"
#include "physics/forces.h"
#include "physics/ppe.h"
#include "base/status.h"

/* The snapped geometry on the body-aligned lattice (design note section 1). */
struct geometry {
	double dx;                 /* m, particle spacing l0 */
	double offset;             /* lattice offset o (0 or 1/2) */
	double body_half;          /* m, half the side of the body's W1 ring: D/2 - body_gap */
	double body_gap;           /* m, how far the body's faces lie outside its W1 centres:
				      0 (geometry.body_surface = w1) or dx/2 (half_out) */
	double x_min, x_max;       /* m, fluid x extent: first fluid column / outlet x_exit
				      (periodic: the period's ends) */
	double y_wall_lo, y_wall_hi; /* m, W1 rows of the side walls (periodic: period ends) */
	double piston_front0;      /* m, initial piston front (inflow_outflow) */
	double band_start;         /* m, x_exit - L_D: the outlet Dirichlet band begins */
	size_t n_col;              /* fluid particles per inflow column */
	double *row_y;             /* n_col fluid row positions (m) */
	size_t n_fluid0, n_wall1, n_dummy, n_pool; /* initial counts */
};

/* One step's diagnostics (written to diagnostics.csv). */
struct sim_diag {
	size_t n_fluid, n_ghost, n_unknowns;
	double nd_dev_mean, nd_dev_max; /* |n* - n0|/n0 over fluid outside the band */
	size_t low_density;             /* fluid with n* < 0.97 n0 (diagnostic only) */
	double div_max;                 /* max |div u^{n+1}| (1/s) */
	double cfl;                     /* dt max|u| / dx */
	double u_mean, p_mean;          /* mean u (m/s) and P (Pa) of fluid outside the band */
	int ppe_iterations;
	double ppe_residual;
	int ppe_converged;
	size_t collisions, escapes, refills;
	double t_neighbours, t_predict, t_collision, t_density, t_assemble, t_solve,
		t_correct, t_boundary; /* wall s */
};

struct sim {
	struct config cfg;
	struct geometry geo;
	struct particles *p;
	struct neighbours *nb;
	struct box nb_box;               /* the box the cell grid covers */
	struct ppe *ppe;
	double re_n, re_g, re_l, re_max; /* m */
	double n0_n, n0_g, n0_l, lambda_l; /* lattice constants (lambda in m^2) */
	double coef_lap;                 /* 2d/(lambda_l n0_l), 1/m^2 */
	double dt;                       /* s */
	double dt_cfl, dt_visc;          /* s, the two limits dt was chosen from */
	long step;                       /* steps done; t = step dt */
	double piston_front, piston_s;   /* m: front x and offset since the last refill */
	long escapes_total, collisions_total, refills_total;
	int64_t next_id;                 /* id given to the next particle the inflow creates */
	int ppe_bad_streak;              /* consecutive non-converged solves */
	struct sim_diag diag;
	char fail_message[512];          /* set when sim_step fails */
	long fail_step;                  /* the step that failed (1-based step number) */
	/* scratch, capacity each */
	double *us, *vs, *uw, *vw, *div, *src, *gx, *gy, *du, *dv;
	double *fvx, *fvy;               /* viscous acceleration of fluid from the body (m/s^2) */
	struct forces force;             /* on the body after the last step */
	uint32_t *perm;                  /* the cell-order permutation (reorder steps) */
	void *permute_buf;               /* 8 bytes per particle, for particles_permute */
	uint8_t *role;
	uint32_t *qbuf;
	size_t qcap;
};

/* Build the initial state from a resolved configuration. */
enum mps_status sim_create(const struct config *cfg, struct sim **out, FILE *err) MPS_MUST_CHECK;
void sim_destroy(struct sim **s);

/* The inflow velocity U(t) with the cosine ramp (m/s). */
double sim_inflow_velocity(const struct sim *s, double t);
static inline double sim_time(const struct sim *s) { return (double)s->step * s->dt; }

/* Advance one step. On MPS_ERR_NUMERICAL or MPS_ERR_CAPACITY, s->fail_message names the
 * step, the particle id and the quantity. */
enum mps_status sim_step(struct sim *s) MPS_MUST_CHECK;

/* Memory in bytes held by the state (estimate from capacities). */
size_t sim_memory_bytes(const struct sim *s);

#endif
