/* keys.c - the key table: every key of a case file once, with its section, type, unit,
 * default, allowed range and meaning. Parsing, config_defaults, config_write,
 * config_print_keys and docs/case-keys.md all follow it. Defaults are stored as text and
 * parsed like a case file, so a default cannot disagree with its own range. */
#include "case/config_internal.h"

#include <assert.h>
#include <string.h>

const char *const config_kind_names[] = { "real", "integer", "integer", "integer",
					  "bool", "word", "string" };

#define GT(a) .lo = (a), .bounds = B_LO | B_LO_OPEN
#define GE(a) .lo = (a), .bounds = B_LO
#define CC(a, b) .lo = (a), .hi = (b), .bounds = B_LO | B_HI
#define OC(a, b) .lo = (a), .hi = (b), .bounds = B_LO | B_LO_OPEN | B_HI
#define CO(a, b) .lo = (a), .hi = (b), .bounds = B_LO | B_HI | B_HI_OPEN
#define OO(a, b) .lo = (a), .hi = (b), .bounds = B_LO | B_LO_OPEN | B_HI | B_HI_OPEN
#define ANY .bounds = 0
#define KEY(sec, nm, kd, member, un, df, mean, ...)                                            \
	{ .section = (sec), .name = (nm), .kind = (kd), .offset = offsetof(struct config, member), \
	  .size = sizeof(((struct config *)0)->member), .unit = (un), .def = (df),             \
	  .meaning = (mean), __VA_ARGS__ }

/* One edge of a refined zone: resolution.zoneK_E_over_d, zone_over_d[K - 1][e]. */
#define ZONE_KEY(k, e, edge, what, df)                                                       \
	KEY("resolution", "zone" #k "_" edge "_over_d", K_REAL, zone_over_d[(k) - 1][e], "D", df, \
	    "zone " #k "'s " what " from the body's centre, over D (snapped outward to the "     \
	    "coarser level's lattice)", ANY)

static const char *const xbc_words[] = { "inflow_outflow", "periodic", NULL };
static const char *const ybc_words[] = { "slip_wall", "noslip_wall", "periodic", NULL };
static const char *const initial_words[] = { "rest", "uniform", "taylor_green", NULL };
static const char *const noslip_words[] = { "mirror", "zero", NULL };
static const char *const outlet_words[] = { "frozen", "full", NULL };
static const char *const divergence_words[] = { "plain", "corrected", NULL };
static const char *const gradient_words[] = { "minimum", "corrected", "corrected_minimum", NULL };
static const char *const laplacian_words[] = { "standard", "div_grad", "higher_order",
						  "projection", NULL };
static const char *const source_words[] = { "divergence", "higher_order", NULL };
static const char *const body_words[] = { "none", "square", NULL };
static const char *const surface_words[] = { "w1", "half_out", NULL };
static const char *const ppe_words[] = { "cg_jacobi", "cg_ic0", "cholmod", "cg_amg", NULL };
static const char *const on_error_words[] = { "continue", "stop", NULL };
_Static_assert(MPS_X_PERIODIC == 1 && MPS_Y_PERIODIC == 2 && MPS_INIT_TAYLOR_GREEN == 2 &&
		       MPS_NOSLIP_ZERO == 1 && MPS_OUTLET_FULL == 1 && MPS_PPE_CHOLMOD == 2,
	       "the word lists follow the enums");
_Static_assert(sizeof(enum mps_xbc) == sizeof(int) && sizeof(enum mps_ybc) == sizeof(int) &&
		       sizeof(enum mps_initial) == sizeof(int) &&
		       sizeof(enum mps_noslip) == sizeof(int) &&
		       sizeof(enum mps_outlet_velocity) == sizeof(int) &&
		       sizeof(enum mps_ppe_solver) == sizeof(int),
	       "word keys are stored through an int");
_Static_assert(MPS_BODY_SQUARE == 1 && sizeof(enum mps_body) == sizeof(int), "body words");
_Static_assert(MPS_GRAD_CORRECTED_MINIMUM == 2 && sizeof(enum mps_gradient) == sizeof(int),
	       "gradient words");
_Static_assert(MPS_LAP_PROJECTION == 3 && sizeof(enum mps_ppe_laplacian) == sizeof(int) &&
		       MPS_SRC_HIGHER_ORDER == 1 && sizeof(enum mps_ppe_source) == sizeof(int),
	       "ppe_laplacian and ppe_source words");
_Static_assert(MPS_SURFACE_HALF_OUT == 1 && sizeof(enum mps_body_surface) == sizeof(int),
	       "body_surface words");
_Static_assert(MPS_CATALYST_STOP == 1 && sizeof(enum mps_catalyst_error) == sizeof(int),
	       "on_error words");

static const char *const sections[] = { "case", "geometry", "flow", "time", "mps", "solver",
					"limits", "output", "debug", "shedding", "means", "resolution",
					"catalyst", NULL };

const struct key config_keys[] = {
	KEY("case", "name", K_STRING, name, "-", NULL, "case name, used in output names",
	    .def_note = "the case file's base name without .ini"),

	KEY("geometry", "d", K_REAL, d, "m", "0.1", "reference length D: the side of the body",
	    GT(0)),
	KEY("geometry", "d_over_dx", K_REAL, d_over_dx, "-", "25",
	    "particles across D: spacing dx = D / d_over_dx (with zones: the coarsest level's; "
	    "d_over_dx 2^levels, the body's, a whole number)", CC(2, 400)),
	KEY("geometry", "length", K_REAL, length, "m", "2.5",
	    "domain length, inlet to outlet (snapped to the lattice)", GT(0), .def_note = "25 D"),
	KEY("geometry", "height", K_REAL, height, "m", "1.2",
	    "domain height, wall to wall (snapped to the lattice)", GT(0), .def_note = "12 D"),
	KEY("geometry", "centre_x", K_REAL, centre_x, "m", "0.7",
	    "body centre x; the lattice is aligned to the body", GT(0), .def_note = "7 D",
	    .note = "D/2 + re_l from inlet and outlet"),
	KEY("geometry", "centre_y", K_REAL, centre_y, "m", "0.6",
	    "body centre y; the lattice is aligned to the body", GT(0), .def_note = "6 D",
	    .note = "D/2 + re_l from the walls"),
	KEY("geometry", "x_boundary", K_WORD, x_boundary, "-", "inflow_outflow",
	    "x ends: piston inflow and pressure outlet, or periodic", .words = xbc_words),
	KEY("geometry", "y_boundary", K_WORD, y_boundary, "-", "slip_wall",
	    "y ends: free-slip walls, no-slip walls, or periodic", .words = ybc_words),
	KEY("geometry", "wall_layers", K_INT, wall_layers, "layers", "3",
	    "wall particle layers (W1 + dummy WD)", CC(2, 6)),
	KEY("geometry", "body", K_WORD, body, "-", "none",
	    "immersed body: none, or a no-slip square of side d centred at (centre_x, centre_y)",
	    .words = body_words),
	KEY("geometry", "body_surface", K_WORD, body_surface, "-", "w1",
	    "where the body's no-slip faces lie: through the W1 centres (W1 ring of side D), or "
	    "half a spacing outside them (ring of side D - dx, first fluid dx/2 from the face)",
	    .words = surface_words),

	KEY("flow", "u", K_REAL, u, "m/s", "0.0004", "inflow and reference velocity U", GE(0),
	    .note = "0 needs time.dt > 0"),
	KEY("flow", "re", K_REAL, re, "-", NULL,
	    "Reynolds number U D / nu; when set, U = re nu / D (set re or u, not both)", GE(0),
	    .def_note = "U D / nu"),
	KEY("flow", "nu", K_REAL, nu, "m^2/s", "1e-6", "kinematic viscosity", GT(0)),
	KEY("flow", "rho", K_REAL, rho, "kg/m^3", "1000", "fluid density", GT(0)),
	KEY("flow", "body_force_x", K_REAL, body_force_x, "m/s^2", "0",
	    "uniform body force per mass along x", ANY),
	KEY("flow", "ramp_time", K_REAL, ramp_time, "s", NULL,
	    "inflow ramp t_r: U 0.5 (1 - cos(pi t / t_r)) until t_r; 0 = none", GE(0),
	    .def_note = "2 D/U; 0 if U = 0"),
	KEY("flow", "initial", K_WORD, initial, "-", "rest",
	    "initial fluid velocity: rest, uniform U, or the Taylor-Green vortex",
	    .words = initial_words),
	KEY("flow", "noslip", K_WORD, noslip, "-", "mirror",
	    "dummy velocity on no-slip walls: mirrored fluid velocity, or zero",
	    .words = noslip_words),

	KEY("shedding", "kick_time", K_REAL, kick_time, "s", NULL,
	    "time of the one transverse kick behind the body (shedding trigger); 0 = none", GE(0),
	    .def_note = "5 D/U with a body, else 0"),
	KEY("shedding", "kick_velocity_over_u", K_REAL, kick_velocity_over_u, "-", "0.05",
	    "kick: v = this x U added to the fluid in the D x D patch behind the body", CC(0, 1)),

	KEY("means", "start", K_REAL, means_start, "s", NULL,
	    "time-mean accumulation starts", GE(0), .def_note = "t_end / 2"),
	KEY("means", "grid_dx", K_REAL, means_dx, "m", NULL, "probe grid spacing", GT(0),
	    .def_note = "D / 10"),
	KEY("means", "x_min", K_REAL, means_x_min, "m", "0", "probe grid x extent, lower", ANY),
	KEY("means", "x_max", K_REAL, means_x_max, "m", NULL, "probe grid x extent, upper", ANY,
	    .def_note = "geometry.length"),
	KEY("means", "y_min", K_REAL, means_y_min, "m", "0", "probe grid y extent, lower", ANY),
	KEY("means", "y_max", K_REAL, means_y_max, "m", NULL, "probe grid y extent, upper", ANY,
	    .def_note = "geometry.height"),
	KEY("means", "radius_over_dx", K_REAL, means_radius_over_dx, "-", "2.1",
	    "Shepard interpolation radius of the probes / the spacing of the probe's level "
	    "(Zhang-Wan kernel weights; with zones also by volume)",
	    CC(1, 4)),
	KEY("means", "every", K_INT, means_every, "steps", "5", "sample the means every N steps",
	    CC(1, 100000)),

	KEY("time", "t_end", K_REAL, t_end, "s", NULL, "simulated end time", GT(0),
	    .def_note = "50 D/U; must be set if U = 0"),
	KEY("time", "cfl", K_REAL, cfl, "-", "0.1", "Courant number: dt = cfl dx / U when dt = 0",
	    OC(0, 1)),
	KEY("time", "dt", K_REAL, dt, "s", "0",
	    "fixed time step; 0 = from cfl and the viscous limit", GE(0)),
	KEY("time", "cfl_developed", K_REAL, cfl_developed, "-", "0",
	    "Courant number from time.cfl_developed_from on (the CFL schedule: docs/stability.md); "
	    "0 = time.cfl throughout", CC(0, 1), .note = "needs time.dt = 0 and U > 0"),
	KEY("time", "cfl_developed_from", K_REAL, cfl_developed_from, "s", NULL,
	    "when the step changes to time.cfl_developed (at the first step boundary at or after it)",
	    GE(0), .def_note = "10 D/U"),

	KEY("mps", "re_n_over_dx", K_REAL, re_n_over_dx, "-", "2.1",
	    "number density radius / dx", CC(1.5, 5), .note = "<= re_l_over_dx"),
	KEY("mps", "re_g_over_dx", K_REAL, re_g_over_dx, "-", "2.1",
	    "gradient and divergence radius / dx", CC(1.5, 5), .note = "<= re_l_over_dx"),
	KEY("mps", "re_l_over_dx", K_REAL, re_l_over_dx, "-", "3.1",
	    "Laplacian radius / dx (PPE and viscosity)", CC(1.5, 5)),
	KEY("mps", "gamma", K_REAL, gamma_mix, "-", "0.001",
	    "weight of the number density term in the mixed PPE source", CC(0, 1)),
	KEY("mps", "source_cfl", K_REAL, source_cfl, "-", "0",
	    "Courant number of the PPE source's step: a particle of spacing l takes max(dt, "
	    "source_cfl l / U) for dt in the source (the divergence over it, the number-density "
	    "term over its square), so that a refined zone's coarser levels see the step of "
	    "their own CFL (docs/method.md 10.7; mps.ppe_ecs keeps dt); 0 = dt everywhere", CC(0, 1),
	    .note = "needs U > 0"),
	KEY("mps", "collision_over_dx", K_REAL, collision_over_dx, "-", "0.5",
	    "collision distance / dx; 0 = no collision model", CO(0, 1)),
	KEY("mps", "restitution", K_REAL, restitution, "-", "0.2",
	    "restitution coefficient of the collision model", CC(0, 1)),
	KEY("mps", "outlet_band_over_dx", K_REAL, outlet_band_over_dx, "-", NULL,
	    "width / dx of the outlet band held at p_out", CC(1, 20),
	    .def_note = "re_l_over_dx + 1"),
	KEY("mps", "p_out", K_REAL, p_out, "Pa", "0", "outlet pressure", ANY),
	KEY("mps", "outlet_velocity", K_WORD, outlet_velocity, "-", "frozen",
	    "velocity in the outlet band: frozen, or the full update", .words = outlet_words),
	KEY("mps", "wall_divergence", K_BOOL, wall_divergence, "-", "true",
	    "keep the div u* source term in the PPE rows of W1 wall particles", ANY),
	KEY("mps", "divergence", K_WORD, divergence, "-", "plain",
	    "divergence operator: plain (paper eq. 7) or corrected (corrective matrix, exact for "
	    "linear fields)", .words = divergence_words),
	KEY("mps", "gradient", K_WORD, gradient, "-", "minimum",
	    "pressure gradient: minimum-pressure form (paper eq. 6), corrected (corrective matrix "
	    "on P_j - P_i, exact for linear fields), or the corrective matrix on the minimum form",
	    .words = gradient_words),
	KEY("mps", "shift_coefficient", K_REAL, shift_coefficient, "-", "0",
	    "particle shifting A: dr = -A dx U dt grad C over fluid and walls; 0 = off", CC(0, 20)),
	KEY("mps", "shift_max_over_dx", K_REAL, shift_max_over_dx, "-", "0.1",
	    "largest shift of a particle in one step / dx", OC(0, 0.5)),
	KEY("mps", "ppe_laplacian", K_WORD, ppe_laplacian, "-", "standard",
	    "PPE matrix: standard (paper eq. 8 at re_l), div_grad (the divergence of the pairwise "
	    "gradient, W/r^2 at re_g), higher_order (Khayyer-Gotoh HL at re_l), or projection "
	    "(G^T G of the step's gradient G at re_g: the exact projection where the divergence "
	    "is -G^T)", .words = laplacian_words),
	KEY("mps", "ppe_source", K_WORD, ppe_source, "-", "divergence",
	    "velocity part of the PPE source: divergence (Step 4) or higher_order (Khayyer-Gotoh "
	    "HS, the analytic time derivative of the number density at re_g)",
	    .words = source_words),
	KEY("mps", "ppe_ecs", K_BOOL, ppe_ecs, "-", "false",
	    "add Khayyer-Gotoh's error-compensating source (density error and rate at the step's "
	    "start, dynamic weights)", ANY),

	KEY("solver", "ppe_solver", K_WORD, ppe_solver, "-", "cg_amg",
	    "PPE solver: CG with Jacobi, IC(0) or aggregation-AMG preconditioner, or CHOLMOD (direct)",
	    .words = ppe_words),
	KEY("solver", "ppe_tol", K_REAL, ppe_tol, "-", "1e-8",
	    "relative residual ||b - Ax|| / ||b|| of the CG solvers", OC(0, 1e-2)),
	KEY("solver", "ppe_max_iter", K_INT, ppe_max_iter, "-", "5000",
	    "iteration limit of the CG solvers", CC(1, 1e6)),
	KEY("solver", "reorder_interval", K_INT, reorder_interval, "steps", "20",
	    "particles are stored in cell order every this many steps (counted from step 0); "
	    "0 = never", CC(0, 1e6)),
	KEY("solver", "eps_rel", K_REAL, eps_rel, "-", "0",
	    "relative shift added to the PPE matrix diagonal", CC(0, 1e-2)),

	KEY("limits", "max_velocity_over_u", K_REAL, max_velocity_over_u, "-", "20",
	    "the run stops when a speed exceeds this times U", GT(1)),
	KEY("limits", "min_density_ratio", K_REAL, min_density_ratio, "-", "0.3",
	    "the run stops when a fluid n/n0 falls below this", OO(0, 1)),
	KEY("limits", "ppe_fail_steps", K_INT, ppe_fail_steps, "steps", "10",
	    "the run stops after this many non-converged PPE solves in a row", GE(1)),
	KEY("limits", "pool_margin", K_REAL, pool_margin, "columns", "4",
	    "ghost particle pool capacity, in inflow columns", CC(1, 100)),

	KEY("output", "snapshot_interval", K_REAL, snapshot_interval, "s", NULL,
	    "simulated time between particle snapshots; 0 = none", GE(0),
	    .def_note = "10 D/U; t_end / 5 if U = 0"),
	KEY("output", "checkpoint_interval", K_REAL, checkpoint_interval, "s", NULL,
	    "simulated time between checkpoints; 0 = only at the end", GE(0),
	    .def_note = "20 D/U; t_end / 2.5 if U = 0"),
	KEY("output", "progress_interval", K_REAL, progress_interval, "s", "5",
	    "wall-clock time between progress lines in the log", GE(0)),

	KEY("debug", "inject_blowup_step", K_LONG, inject_blowup_step, "steps", "0",
	    "step at which one fluid velocity is set to 1e6 U (tests); 0 = never", GE(0)),
	KEY("debug", "inject_nan_step", K_LONG, inject_nan_step, "steps", "0",
	    "step at which one fluid pressure is set to NaN (tests); 0 = never", GE(0)),
	KEY("debug", "inject_escape_step", K_LONG, inject_escape_step, "steps", "0",
	    "step at which one more fluid particle than the escape limit is put inside the lower "
	    "side wall (tests); 0 = never", GE(0)),
	KEY("debug", "seed", K_ULONG, seed, "-", "1", "seed of the lattice perturbation (tests)",
	    GE(0)),
	KEY("debug", "perturb_over_dx", K_REAL, perturb_over_dx, "-", "0",
	    "random initial displacement / dx (tests)", CC(0, 0.3)),

	KEY("resolution", "levels", K_INT, resolution_levels, "levels", "0",
	    "refined zones nested around the body, each at twice the particles across D of the "
	    "one around it (docs/method.md 10); 0 = uniform. Particles split entering a zone "
	    "and merge leaving it (10.7)", CC(0, MPS_ZONES_MAX)),
	ZONE_KEY(1, 0, "x0", "upstream edge x", "-2"),
	ZONE_KEY(1, 1, "x1", "downstream edge x", "10"),
	ZONE_KEY(1, 2, "y0", "lower edge y", "-3"),
	ZONE_KEY(1, 3, "y1", "upper edge y", "3"),
	ZONE_KEY(2, 0, "x0", "upstream edge x", "-1"),
	ZONE_KEY(2, 1, "x1", "downstream edge x", "3"),
	ZONE_KEY(2, 2, "y0", "lower edge y", "-1.5"),
	ZONE_KEY(2, 3, "y1", "upper edge y", "1.5"),
	ZONE_KEY(3, 0, "x0", "upstream edge x", "-0.75"),
	ZONE_KEY(3, 1, "x1", "downstream edge x", "2"),
	ZONE_KEY(3, 2, "y0", "lower edge y", "-1"),
	ZONE_KEY(3, 3, "y1", "upper edge y", "1"),
	KEY("resolution", "transition_over_dx", K_REAL, transition_over_dx, "dx", "4",
	    "margin of a zone's edge to the next zone inside it, to the body and to the domain's "
	    "ends, in the coarser level's spacing", GE(0),
	    .note = "at least mps.re_l_over_dx"),
	KEY("resolution", "ppe_max_iter", K_INT, ppe_corrections, "iterations", "20",
	    "at most this many iterations a step of the consistent pressure where sizes meet "
	    "(flexible GMRES from the symmetric solve, each preconditioned by a solve with the "
	    "symmetric matrix; docs/method.md 10.7)", CC(1, 100)),
	KEY("resolution", "ppe_tol", K_REAL, ppe_correction_tol, "-", "1e-5",
	    "relative residual of the consistent pressure where sizes meet (the symmetric "
	    "solve's is solver.ppe_tol)", CC(1e-12, 1e-2)),
	KEY("catalyst", "interval", K_REAL, catalyst_interval, "s", NULL,
	    "simulated time between calls of an in-situ pipeline that sets none (steps counted "
	    "from step 0, as snapshots)", GT(0), .def_note = "1 D/U; t_end / 10 if U = 0"),
	KEY("catalyst", "on_error", K_WORD, catalyst_on_error, "-", "continue",
	    "after a pipeline error (Python error, extract not written): continue the run, or "
	    "stop it (checkpoint and summary written, exit 2)", .words = on_error_words),
};

const struct key config_pipeline_keys[] = {
	{ .section = "catalyst.NAME", .name = "script", .kind = K_STRING, .unit = "-",
	  .def_note = "required", .size = sizeof(((struct config_pipeline *)0)->script),
	  .meaning = "the pipeline's Catalyst Python script (pipelines/*.py); a relative path is "
		     "read from the case file's folder" },
	{ .section = "catalyst.NAME", .name = "interval", .kind = K_REAL, .unit = "s",
	  .def_note = "catalyst.interval", GT(0),
	  .meaning = "simulated time between this pipeline's calls (steps counted from step 0)" },
};
_Static_assert(sizeof config_keys / sizeof config_keys[0] == NKEYS,
	       "MPS_CONFIG_NKEYS counts the table");
_Static_assert(NKEYS <= MPS_CONFIG_MAX_KEYS, "struct config's origin[] holds every key");
_Static_assert(sizeof config_pipeline_keys / sizeof config_pipeline_keys[0] == NPKEYS,
	       "NPKEYS counts the [catalyst.NAME] keys");

int key_find(const char *section, const char *name)
{
	for (size_t i = 0; i < NKEYS; i++)
		if (strcmp(config_keys[i].section, section) == 0 &&
		    strcmp(config_keys[i].name, name) == 0)
			return (int)i;
	return -1;
}

int key_at(size_t offset)
{
	for (size_t i = 0; i < NKEYS; i++)
		if (config_keys[i].offset == offset)
			return (int)i;
	assert(!"a member of struct config without a key");
	return 0;
}

int config_key_index(const char *section_dot_key)
{
	for (size_t i = 0; i < NKEYS; i++) {
		size_t ls = strlen(config_keys[i].section);
		if (strncmp(section_dot_key, config_keys[i].section, ls) == 0 &&
		    section_dot_key[ls] == '.' &&
		    strcmp(section_dot_key + ls + 1, config_keys[i].name) == 0)
			return (int)i;
	}
	return -1;
}

int key_section_known(const char *s, size_t len)
{
	if (pipeline_section(s, len))
		return 1;
	for (int i = 0; sections[i]; i++)
		if (strlen(sections[i]) == len && strncmp(sections[i], s, len) == 0)
			return 1;
	return 0;
}

void key_list_sections(char *buf, size_t n)
{
	for (int i = 0; sections[i]; i++)
		config_cat(buf, n, "%s[%s]", i ? " " : "", sections[i]);
	config_cat(buf, n, " [catalyst.NAME]");
}
