/* sim.h - a simulation: the owner of its parts, and one MPS time step.
 *
 * The parts, by owner: the domain (domain.h: built once, then read-only), the particle pool
 * (particles.h), the neighbour lists (neighbours.h) and the pressure solver (ppe.h), the
 * step's workspace (below: scratch arrays, each named for what it holds), the counters
 * (counters.h: what a checkpoint saves besides the particles) and what the last step
 * measured (diagnostics, force on the body). The functions of a step take only the parts
 * they read and write; sim_step() calls them in the order of docs/method.md, Steps 0-13:
 * neighbour search, explicit viscosity and prediction (piston moved here), collision,
 * number density and divergence at the predicted positions, PPE classification, assembly
 * and solve, dummy pressures, minimum-pressure gradient, correction, shifting,
 * open-boundary bookkeeping, diagnostics. */
#ifndef MPS_SIM_H
#define MPS_SIM_H

#include <stddef.h>
#include <stdint.h>
#include "base/report.h"
#include "base/status.h"
#include "case/config.h"
#include "physics/boundary.h"
#include "physics/counters.h"
#include "physics/domain.h"
#include "physics/forces.h"
#include "physics/neighbours.h"
#include "physics/particles.h"
#include "physics/ppe.h"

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
	size_t splits, merges;          /* refinement at the zone edges (refine.h) */
	double t_neighbours, t_predict, t_collision, t_density, t_assemble, t_solve,
		t_correct, t_boundary; /* wall s */
};

/* The step's scratch, capacity slots each. Every array is rewritten within a step before
 * it is read; state kept across steps by slot lives in struct particles. */
struct workspace {
	double *u_star, *v_star;     /* m/s: u* (Step 1; walls: the velocity the divergence
				        sees), after collisions (Step 2); at the step's end
				        u^{n+1} of the fluid, for the closing divergence */
	double *wall_u, *wall_v;     /* m/s: wall velocities the viscous sums see (no-slip mirror) */
	double *visc_body_x, *visc_body_y; /* m/s^2: viscous acceleration of fluid from the body */
	double *collision_du, *collision_dv; /* m/s: velocity change by collisions (Step 2) */
	double *div;                 /* 1/s: div u* at r* (Step 4), then div u^{n+1} (Step 13) */
	double *source;              /* Pa/m^2: the PPE's right-hand side b_i (Step 6) */
	double *grad_px, *grad_py;   /* Pa/m: the pressure gradient (Step 9) */
	double *shift_dx, *shift_dy; /* m: the shifting displacement (Step 11) */
	double *shift_du, *shift_dv; /* m/s: the velocity's Taylor step along it (Step 11) */
	double *ecs_density;         /* the number density at r^n (mps.ppe_ecs) */
	double *ecs_rate;            /* 1/s: the source's divergence of u^n at r^n (mps.ppe_ecs) */
	uint8_t *role;               /* enum ppe_role of each particle (Step 5) */
	uint32_t *perm;              /* the cell-order permutation (reorder steps) */
	void *permute_buf;           /* 8 bytes per particle, for particles_permute */
	double dt;                   /* s: the step being made (dom.steps) */
	/* particles of several sizes only (resolution.levels > 0, sim_sizes.h; else NULL) */
	uint8_t *mixed;              /* 1: a partner of another size within reach */
	double *re_at, *vol_at;      /* m, -: the PPE's radius (re_l l_i/dx) and volume per particle */
	double *re_n_at, *re_g_at;   /* m: the density's and gradient's radius per particle */
	double *reach;               /* m: each neighbour list's reach (sizes_reach) */
	double *scale;               /* l_i / dx: each list's inner split (sizes_reach) */
	double *row_factor;          /* the PPE row's scale R_i */
	void *defect_mem;            /* the mixed rows' stencils (sim_sizes.c), kept between steps */
	size_t defect_len;           /* bytes in defect_mem */
	size_t far_pair[2];          /* sizes_prepare: the first particle with a partner four
					times finer within their pair radius, and that partner
					(SIZE_MAX: none) */
};

struct sim {
	struct domain dom;
	struct particles *p;
	struct neighbours *nb;
	struct ppe *ppe;
	struct workspace work;
	struct counters counters;
	struct boundary_events events;   /* of the last Step 12 */
	struct sim_diag diag;
	struct forces force;             /* on the body after the last step */
	long fail_step;                  /* the step that failed (1-based step number) */
};

/* Build the initial state from a resolved configuration; a failure is reported in rep
 * (the case's name, the cause). */
enum mps_status sim_create(const struct config *cfg, struct sim **out,
			   struct report *rep) MPS_MUST_CHECK;
void sim_destroy(struct sim **s);

static inline double sim_time(const struct sim *s)
{
	return stepping_time(&s->dom.steps, s->counters.step);
}

/* Advance one step. A failure (MPS_ERR_NUMERICAL, MPS_ERR_CAPACITY, MPS_ERR_SYSTEM) is
 * reported in rep, naming the step, the particle id and the quantity; s->fail_step is the
 * step that failed. */
enum mps_status sim_step(struct sim *s, struct report *rep) MPS_MUST_CHECK;

/* The memory a simulation of this domain will hold, in bytes, as resident once its steps
 * have touched it (arrays allocated for more than is ever written count only what is
 * written), computed from the snapped counts before anything is allocated: the particle
 * pool, the neighbour lists with the cell grid, the step's workspace, the PPE's matrix
 * and vectors, and its preconditioner or factor (ppe_solver). threads: the OpenMP team
 * (per-thread scratch). docs/reliability.md compares it with measured peaks. */
struct sim_memory {
	size_t capacity;     /* particle slots */
	double particles, neighbours, workspace, ppe, preconditioner; /* bytes */
};
void sim_memory_estimate(const struct domain *dom, int threads, struct sim_memory *m);

/* The estimate above for a simulation that exists (the sum of its parts, bytes). */
size_t sim_memory_bytes(const struct sim *s);

#endif
