/* config.h - a case file (INI, Debian's libinih) resolved into struct config.
 *
 * One table (keys.c) lists every key once: section, name, type, unit, default, allowed
 * range and meaning. Parsing is strict: unknown or duplicate keys, malformed numbers,
 * out-of-range values and inconsistent geometry are reported once, through the reporting
 * context (base/report.h), as
 *     FILE:LINE: key 'section.name' = 'VALUE': MESSAGE (allowed: RANGE UNIT)
 * (cross-key checks of config_finish as "FILE: geometry: ...", naming the keys' lines)
 * and return MPS_ERR_INPUT (exit code 2). Overrides (--set section.key=value) are applied
 * after the file, reported as "--set:N" (N = the override's position on the command line).
 *
 * The files of case/: config.c (defaults, the parser, --set), finish.c (derived defaults,
 * cross-key checks, step counts), pipelines.c ([catalyst.NAME] sections), config_write.c
 * (the resolved configuration and the key table as text), keys.c (the table), values.c
 * (one value's parsing and text), real_text.c (reals as text).
 *
 * All quantities are SI (m, s, Pa, kg/m^3, m^2/s) unless the key name says "_over_dx"
 * (a multiple of the particle spacing) or the unit column says dimensionless. */
#ifndef MPS_CONFIG_H
#define MPS_CONFIG_H

#include <stdio.h>
#include "base/report.h"
#include "base/status.h"

enum mps_xbc { MPS_X_INFLOW_OUTFLOW = 0, MPS_X_PERIODIC = 1 };
enum mps_ybc { MPS_Y_SLIP = 0, MPS_Y_NOSLIP = 1, MPS_Y_PERIODIC = 2 };
enum mps_initial { MPS_INIT_REST = 0, MPS_INIT_UNIFORM = 1, MPS_INIT_TAYLOR_GREEN = 2 };
enum mps_ppe_solver {
	MPS_PPE_CG_JACOBI = 0,
	MPS_PPE_CG_IC0 = 1,
	MPS_PPE_CHOLMOD = 2,
	MPS_PPE_CG_AMG = 3,
};
enum mps_outlet_velocity { MPS_OUTLET_FROZEN = 0, MPS_OUTLET_FULL = 1 };
enum mps_divergence { MPS_DIV_PLAIN = 0, MPS_DIV_CORRECTED = 1 };
enum mps_gradient { MPS_GRAD_MINIMUM = 0, MPS_GRAD_CORRECTED = 1, MPS_GRAD_CORRECTED_MINIMUM = 2 };
/* The PPE's Laplacian (docs/method.md 6.7): the paper's eq. (8) at re_l; the Laplacian the
 * divergence gives of the pairwise gradient at re_g; Khayyer & Gotoh's higher-order one at
 * re_l; or the product of the step's own divergence and gradient, symmetrised. */
enum mps_ppe_laplacian {
	MPS_LAP_STANDARD = 0,
	MPS_LAP_DIV_GRAD = 1,
	MPS_LAP_HIGHER_ORDER = 2,
	MPS_LAP_PROJECTION = 3,
};
/* The velocity part of the PPE source: the divergence of Step 4, or Khayyer & Gotoh's
 * higher-order source (the number density's analytic time derivative). */
enum mps_ppe_source { MPS_SRC_DIVERGENCE = 0, MPS_SRC_HIGHER_ORDER = 1 };
enum mps_noslip { MPS_NOSLIP_MIRROR = 0, MPS_NOSLIP_ZERO = 1 };
enum mps_body { MPS_BODY_NONE = 0, MPS_BODY_SQUARE = 1 };
enum mps_body_surface { MPS_SURFACE_W1 = 0, MPS_SURFACE_HALF_OUT = 1 };
enum mps_catalyst_error { MPS_CATALYST_CONTINUE = 0, MPS_CATALYST_STOP = 1 };

#define MPS_CONFIG_NKEYS 88    /* keys in the table (keys.c checks it) */
#define MPS_CONFIG_MAX_PIPELINES 8 /* [catalyst.NAME] sections and --catalyst scripts */

/* One in-situ pipeline: a [catalyst.NAME] section, or a --catalyst SCRIPT option (NAME =
 * the script's base name without .py). Keys: script (required), interval. */
struct config_pipeline {
	char name[32];             /* NAME: letters, digits, _ and - */
	char script[1024];         /* the script's path as given (case file: relative to the
				    * case file's folder; --catalyst: to the working folder) */
	char script_path[1024];    /* resolved by config_finish (absolute) */
	double interval;           /* s, simulated time between calls (steps from step 0);
				    * 0 = catalyst.interval, resolved by config_finish */
	int line;                  /* the section header's line; 0 = --catalyst; < 0 --set:N */
	int origin_script, origin_interval; /* as origin[] of struct config */
};
#define MPS_ZONES_MAX 3 /* refined zones at most (resolution.levels): four particle sizes */
#define MPS_CONFIG_MAX_KEYS 96 /* capacity of struct config's origin[] (above the table size) */

struct config {
	/* [case] */
	char name[64];             /* case name, default: the file's base name without .ini */

	/* [geometry] */
	double d;                  /* m, reference length D (body side), default 0.1 */
	double d_over_dx;          /* D/dx (the coarsest level's), d_over_dx 2^levels whole, default 25 */
	double length;             /* m, domain length (inlet to outlet), default 2.5 (25 D) */
	double height;             /* m, domain height (wall to wall), default 1.2 (12 D) */
	double centre_x;           /* m, body centre / lattice reference x, default 0.7 (7 D) */
	double centre_y;           /* m, body centre / lattice reference y, default 0.6 (6 D) */
	enum mps_xbc x_boundary;   /* inflow_outflow | periodic, default inflow_outflow */
	enum mps_ybc y_boundary;   /* slip_wall | noslip_wall | periodic, default slip_wall */
	int wall_layers;           /* W1 + WD layers, default 3, range 2..6 */
	enum mps_body body;        /* none | square (side d, centred at centre_x, centre_y) */
	enum mps_body_surface body_surface; /* w1: the faces through the W1 centres (default);
				    * half_out: dx/2 outside them (W1 ring of side D - dx) */

	/* [flow] */
	double u;                  /* m/s, inflow / reference velocity U, default 0.0004 */
	double re;                 /* Reynolds number U D/nu; set it or u, not both */
	double nu;                 /* m^2/s, kinematic viscosity, default 1e-6 */
	double rho;                /* kg/m^3, density, default 1000 */
	double body_force_x;       /* m/s^2, uniform body force along x, default 0 */
	double ramp_time;          /* s, inflow ramp 0.5(1-cos(pi t/t_r)), default 2 D/U; 0 = none */
	enum mps_initial initial;  /* rest | uniform | taylor_green, default rest */
	enum mps_noslip noslip;    /* mirror | zero: dummy velocity on no-slip walls, default mirror */

	/* [time] */
	double t_end;              /* s, simulated end time, default 50 D/U */
	double cfl;                /* dimensionless, dt = cfl dx / U when dt is 0, default 0.1 */
	double dt;                 /* s, fixed time step; 0 = from cfl (and the viscous limit) */
	double cfl_developed;      /* the Courant number from cfl_developed_from on; 0 = cfl throughout */
	double cfl_developed_from; /* s, when the step changes to cfl_developed; default 10 D/U */

	/* [shedding] the trigger every body case gets */
	double kick_time;          /* s, one transverse kick behind the body; 0 = none; default 5 D/U */
	double kick_velocity_over_u; /* kick v / U in the 1D x 1D patch behind the body, default 0.05 */

	/* [means] in-run time means on a probe grid and on the body surface */
	double means_start;        /* s, accumulation starts, default t_end / 2 */
	double means_dx;           /* m, probe spacing, default D/10 */
	double means_x_min, means_x_max, means_y_min, means_y_max; /* m, default the domain */
	double means_radius_over_dx; /* Shepard interpolation radius / dx, default 2.1 */
	int means_every;           /* sample every N steps, default 5 */

	/* [mps] */
	double re_n_over_dx;       /* number density radius / dx, default 2.1 */
	double re_g_over_dx;       /* gradient and divergence radius / dx, default 2.1 */
	double re_l_over_dx;       /* Laplacian (PPE and viscosity) radius / dx, default 3.1 */
	double gamma_mix;          /* key 'gamma': mixed-source weight of the PND term, default 0.001 */
	double source_cfl;         /* the PPE source's step max(dt, source_cfl l_i / U); 0 = dt */
	double collision_over_dx;  /* collision distance / dx, default 0.5; 0 = off */
	double restitution;        /* collision restitution, default 0.2 */
	double outlet_band_over_dx;/* outlet Dirichlet band width / dx, default re_l/dx + 1 */
	double p_out;              /* Pa, outlet pressure, default 0 */
	enum mps_outlet_velocity outlet_velocity; /* frozen | full, default frozen */
	int wall_divergence;       /* bool: div u* term in W1 rows, default true */
	enum mps_divergence divergence; /* plain | corrected, default plain */
	enum mps_gradient gradient; /* minimum | corrected | corrected_minimum, default minimum */
	double shift_coefficient;  /* Fickian shifting A: D = A dx U dt; 0 = off */
	double shift_max_over_dx;  /* cap of one step's shift / dx, default 0.1 */
	enum mps_ppe_laplacian ppe_laplacian; /* standard | div_grad | higher_order | projection */
	enum mps_ppe_source ppe_source; /* divergence | higher_order, default divergence */
	int ppe_ecs;               /* bool: Khayyer-Gotoh error-compensating source, default false */

	/* [solver] */
	enum mps_ppe_solver ppe_solver; /* cg_jacobi | cg_ic0 | cholmod | cg_amg, default cg_amg */
	double ppe_tol;            /* relative residual ||b-Ax||/||b||, default 1e-8 */
	int ppe_max_iter;          /* default 5000 */
	int reorder_interval;      /* steps between cell-order reorders (0 = never), default 20 */
	double eps_rel;            /* relative diagonal shift, default 0 */

	/* [limits] failure criteria */
	double max_velocity_over_u;  /* |u| above this times U stops the run, default 20 */
	double min_density_ratio;    /* fluid n/n0 below this stops the run, default 0.3 */
	int ppe_fail_steps;          /* consecutive non-converged PPE solves that stop the run, default 10 */
	double pool_margin;          /* ghost pool size / inflow column, default 4 */

	/* [output] */
	double snapshot_interval;    /* s, particle snapshots; 0 = none, default 10 D/U */
	double checkpoint_interval;  /* s, checkpoints; 0 = only at the end, default 20 D/U */
	double progress_interval;    /* s of wall time between log progress lines, default 5 */

	/* [debug] */
	long inject_blowup_step;     /* step at which one fluid velocity is set to 1e6 U; 0 = never */
	long inject_nan_step;        /* step at which one fluid pressure is set to NaN; 0 = never */
	long inject_escape_step;     /* step at which fluid particles are put inside a wall; 0 = never */
	unsigned long seed;          /* seed of the lattice perturbation (tests), default 1 */
	double perturb_over_dx;      /* random initial displacement / dx (tests), default 0 */

	/* [resolution] refined zones around the body (docs/method.md 10): level k has D/dx =
	 * geometry.d_over_dx 2^k; zone k (k = 1 .. levels) is a box in x/D, y/D from the body's
	 * centre, each inside the one before. Reported by `mpsflow check`; the time step splits
	 * and merges particles at their edges. */
	int resolution_levels;       /* refined zones, 0 (uniform) .. MPS_ZONES_MAX, default 0 */
	double zone_over_d[MPS_ZONES_MAX][4]; /* zone k+1: x0, x1, y0, y1 over D from the body's
					       * centre */
	double transition_over_dx;   /* margin of a zone's edge to the next zone, the body and the
				      * domain's ends, in the coarser level's spacing; default 4 */
	int ppe_corrections;         /* resolution.ppe_max_iter: most outer iterations of the
				      * consistent pressure, default 20 */
	double ppe_correction_tol;   /* its relative residual, default 1e-5 */

	/* [catalyst] in-situ pipelines (adaptors/catalyst.h; needs -DMPSFLOW_CATALYST=ON) */
	double catalyst_interval;    /* s, default interval of every pipeline, default 1 D/U */
	enum mps_catalyst_error catalyst_on_error; /* continue | stop on a pipeline error */
	int n_pipelines;             /* [catalyst.NAME] sections and --catalyst scripts */
	struct config_pipeline pipelines[MPS_CONFIG_MAX_PIPELINES];

	/* Bookkeeping, not keys (filled by config_load and config_set). */
	char path[1024];             /* the case file, "" if none; names config_finish messages */
	int origin[MPS_CONFIG_MAX_KEYS]; /* per key, in the table's order: 0 = kept its default
				      * (derived ones resolved by config_finish, "; default" in
				      * config_write), > 0 = that line of the case file,
				      * < 0 = override --set:N with N = -origin - 1 */
};

/* Fill every key with its default (derived defaults resolved by config_finish). */
void config_defaults(struct config *c);

/* Parse a case file into c (which must hold defaults). A failure is reported to rep (one
 * message; rep may be NULL). */
enum mps_status config_load(struct config *c, const char *path,
			    struct report *rep) MPS_MUST_CHECK;

/* Apply one "section.key=value" override; index is its position among the overrides. */
enum mps_status config_set(struct config *c, const char *assignment, int index,
			   struct report *rep) MPS_MUST_CHECK;

/* Add the pipeline of a --catalyst SCRIPT option (index: its position among them). */
enum mps_status config_add_pipeline(struct config *c, const char *script, int index,
				    struct report *rep) MPS_MUST_CHECK;

/* Resolve derived defaults and check cross-key consistency (geometry, D/dx integer). */
enum mps_status config_finish(struct config *c, struct report *rep) MPS_MUST_CHECK;

/* Index of "section.key" in the table (and in origin[]), -1 if there is none. */
int config_key_index(const char *section_dot_key);

/* Print the key table (section.key, type, unit, default, allowed range, meaning). */
void config_print_keys(FILE *f);
/* The same table as markdown (docs/case-keys.md is generated from it). */
void config_print_keys_markdown(FILE *f);

/* Write the resolved configuration as an INI file, keys that kept their default marked
 * with "; default", reals in their shortest exact form (case/real_text.h): read back by
 * config_load and config_finish, it gives the same configuration. */
void config_write(const struct config *c, FILE *f);

/* MPS_OK when the time step can run the case; MPS_ERR_INPUT, reported, for what only
 * `mpsflow check` takes so far (refined zones, resolution.levels > 0). */
enum mps_status config_steppable(const struct config *c, struct report *rep) MPS_MUST_CHECK;

/* Steps between the outputs of an interval (s) at step dt: the nearest whole number, at
 * least 1; 0 when interval <= 0 (no such output). */
long config_every_steps(double interval, double dt);

/* Derived numbers used everywhere. */
static inline double config_dx(const struct config *c) { return c->d / c->d_over_dx; }
static inline double config_re(const struct config *c) { return c->u * c->d / c->nu; }
/* The reach of a stray of spacing l_fine among particles of spacing l_coarse (refine.h):
 * the largest pair radius k_max (l_fine + l_coarse)/2 and two coarse spacings. Where it
 * comes to the coarse level a stray leaves the fluid (refine.c); `mpsflow check` keeps zone
 * j + 1 that far and more inside zone j (finish.c). */
static inline double config_stray_reach(double k_max, double l_fine, double l_coarse)
{
	return k_max * 0.5 * (l_fine + l_coarse) + 2.0 * l_coarse;
}

#endif
