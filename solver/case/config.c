/* config.c - a case file (INI) resolved into struct config: the key table, strict parsing,
 * derived defaults, cross-key checks, and the resolved configuration written back.
 *
 * keys[] lists every key once; parsing, config_defaults, config_write, config_print_keys
 * and docs/case-keys.md all follow it. Defaults are stored as text and parsed like a case
 * file, so a default cannot disagree with its own range. Debian's libinih splits lines into
 * section, key and value; its handler gets no line number, so read_line() below counts
 * lines, and it rejects what inih would take silently: an overlong line (inih would read
 * its tail as a new line), an indented line (inih would append it to the previous key's
 * value) and an unknown section (inih never reports a section without keys).
 *
 * Each failure gives one message and MPS_ERR_INPUT:
 *     FILE:LINE: key 'section.name' = 'VALUE': WHAT (allowed: RANGE UNIT)
 *     --set:N: key 'section.name' = 'VALUE': WHAT (allowed: RANGE UNIT)
 *     FILE: geometry: ... (config_finish; also "mps:" and "time:"), with each key's line. */
#define _XOPEN_SOURCE 700 /* realpath() for [catalyst.NAME] script paths */
#include "case/config.h"

#include <assert.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <ini.h>

enum kind { K_REAL, K_INT, K_LONG, K_ULONG, K_BOOL, K_WORD, K_STRING };
static const char *const kind_names[] = { "real", "integer", "integer", "integer",
					  "bool", "word", "string" };

enum { B_LO = 1, B_LO_OPEN = 2, B_HI = 4, B_HI_OPEN = 8 }; /* struct key.bounds */

struct key {
	const char *section, *name;
	enum kind kind;
	size_t offset, size;          /* of the member in struct config */
	const char *unit;             /* "-" = dimensionless */
	const char *def;              /* default as case text; NULL = derived in config_finish */
	const char *def_note;         /* shown beside def, or the rule of a derived default */
	double lo, hi;                /* bounds of numbers, used as flagged in bounds */
	unsigned bounds;
	int whole;                    /* a real that must be a whole number */
	const char *const *words;     /* K_WORD: the choices, index = enum value, NULL-terminated */
	const char *note;             /* cross-key part of the allowed range (config_finish) */
	const char *meaning;
};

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

static const char *const xbc_words[] = { "inflow_outflow", "periodic", NULL };
static const char *const ybc_words[] = { "slip_wall", "noslip_wall", "periodic", NULL };
static const char *const initial_words[] = { "rest", "uniform", "taylor_green", NULL };
static const char *const noslip_words[] = { "mirror", "zero", NULL };
static const char *const outlet_words[] = { "frozen", "full", NULL };
static const char *const divergence_words[] = { "plain", "corrected", NULL };
static const char *const gradient_words[] = { "minimum", "corrected", "corrected_minimum", NULL };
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
_Static_assert(MPS_SURFACE_HALF_OUT == 1 && sizeof(enum mps_body_surface) == sizeof(int),
	       "body_surface words");
_Static_assert(MPS_CATALYST_STOP == 1 && sizeof(enum mps_catalyst_error) == sizeof(int),
	       "on_error words");

static const char *const sections[] = { "case", "geometry", "flow", "time", "mps", "solver",
					"limits", "output", "debug", "shedding", "means", "catalyst",
					NULL };

static const struct key keys[] = {
	KEY("case", "name", K_STRING, name, "-", NULL, "case name, used in output names",
	    .def_note = "the case file's base name without .ini"),

	KEY("geometry", "d", K_REAL, d, "m", "0.1", "reference length D: the side of the body",
	    GT(0)),
	KEY("geometry", "d_over_dx", K_REAL, d_over_dx, "-", "25",
	    "particles across D: spacing dx = D / d_over_dx", CC(2, 400), .whole = 1),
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
	    "Shepard interpolation radius of the probes / dx (Zhang-Wan kernel weights)",
	    CC(1, 4)),
	KEY("means", "every", K_INT, means_every, "steps", "5", "sample the means every N steps",
	    CC(1, 100000)),

	KEY("time", "t_end", K_REAL, t_end, "s", NULL, "simulated end time", GT(0),
	    .def_note = "50 D/U; must be set if U = 0"),
	KEY("time", "cfl", K_REAL, cfl, "-", "0.1", "Courant number: dt = cfl dx / U when dt = 0",
	    OC(0, 1)),
	KEY("time", "dt", K_REAL, dt, "s", "0",
	    "fixed time step; 0 = from cfl and the viscous limit", GE(0)),

	KEY("mps", "re_n_over_dx", K_REAL, re_n_over_dx, "-", "2.1",
	    "number density radius / dx", CC(1.5, 5), .note = "<= re_l_over_dx"),
	KEY("mps", "re_g_over_dx", K_REAL, re_g_over_dx, "-", "2.1",
	    "gradient and divergence radius / dx", CC(1.5, 5), .note = "<= re_l_over_dx"),
	KEY("mps", "re_l_over_dx", K_REAL, re_l_over_dx, "-", "3.1",
	    "Laplacian radius / dx (PPE and viscosity)", CC(1.5, 5)),
	KEY("mps", "gamma", K_REAL, gamma_mix, "-", "0.001",
	    "weight of the number density term in the mixed PPE source", CC(0, 1)),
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
	    "pressure gradient: minimum-pressure form (paper eq. 8), corrected (corrective matrix "
	    "on P_j - P_i, exact for linear fields), or the corrective matrix on the minimum form",
	    .words = gradient_words),
	KEY("mps", "shift_coefficient", K_REAL, shift_coefficient, "-", "0",
	    "particle shifting A: dr = -A dx U dt grad C over fluid and walls; 0 = off", CC(0, 20)),
	KEY("mps", "shift_max_over_dx", K_REAL, shift_max_over_dx, "-", "0.1",
	    "largest shift of a particle in one step / dx", OC(0, 0.5)),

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
	KEY("debug", "seed", K_ULONG, seed, "-", "1", "seed of the lattice perturbation (tests)",
	    GE(0)),
	KEY("debug", "perturb_over_dx", K_REAL, perturb_over_dx, "-", "0",
	    "random initial displacement / dx (tests)", CC(0, 0.3)),

	KEY("catalyst", "interval", K_REAL, catalyst_interval, "s", NULL,
	    "simulated time between calls of an in-situ pipeline that sets none (steps counted "
	    "from step 0, as snapshots)", GT(0), .def_note = "1 D/U; t_end / 10 if U = 0"),
	KEY("catalyst", "on_error", K_WORD, catalyst_on_error, "-", "continue",
	    "after a Python error in a pipeline: continue the run, or stop it (checkpoint and "
	    "summary written, exit 2)", .words = on_error_words),
};

/* The keys of a [catalyst.NAME] section, for the printed tables (parsed by pipeline_assign). */
static const struct key pipeline_keys[] = {
	{ .section = "catalyst.NAME", .name = "script", .kind = K_STRING, .unit = "-",
	  .def_note = "required", .size = sizeof(((struct config_pipeline *)0)->script),
	  .meaning = "the pipeline's Catalyst Python script (pipelines/*.py); a relative path is "
		     "read from the case file's folder" },
	{ .section = "catalyst.NAME", .name = "interval", .kind = K_REAL, .unit = "s",
	  .def_note = "catalyst.interval", GT(0),
	  .meaning = "simulated time between this pipeline's calls (steps counted from step 0)" },
};
#define NPKEYS (sizeof pipeline_keys / sizeof pipeline_keys[0])
#define NKEYS (sizeof keys / sizeof keys[0])
_Static_assert(NKEYS == MPS_CONFIG_NKEYS, "MPS_CONFIG_NKEYS counts the table");
_Static_assert(NKEYS <= MPS_CONFIG_MAX_KEYS, "struct config's origin[] holds every key");

/* ---- text helpers ---- */

/* Append printf-style text to the string in buf (n bytes), truncating. */
__attribute__((format(printf, 3, 4))) static void cat(char *buf, size_t n, const char *fmt, ...)
{
	size_t len = strlen(buf);
	va_list ap;

	if (len + 1 >= n)
		return;
	va_start(ap, fmt);
	vsnprintf(buf + len, n - len, fmt, ap);
	va_end(ap);
}

static int name_char(int ch)
{
	return ch && strchr("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_.+-",
			    ch) != NULL;
}

/* The shortest %g text that reads back as exactly v (at most 17 digits), without an
 * exponent for magnitudes from 1 to 1e17 (1000, not 1e+03). */
static void format_real(double v, char *buf, size_t n)
{
	for (int prec = 1; prec <= 17; prec++) {
		snprintf(buf, n, "%.*g", prec, v);
		if (memcmp(&(double){ strtod(buf, NULL) }, &v, sizeof v) == 0)
			break;
	}
	if (strchr(buf, 'e') && fabs(v) >= 1 && fabs(v) < 1e17)
		snprintf(buf, n, "%.*g", (int)floor(log10(fabs(v))) + 1, v);
}

static void range_text(const struct key *k, char *buf, size_t n)
{
	const char *lo_b = k->bounds & B_LO_OPEN ? "(" : "[";
	const char *hi_b = k->bounds & B_HI_OPEN ? ")" : "]";

	buf[0] = '\0';
	switch (k->kind) {
	case K_BOOL:
		cat(buf, n, "true | false (or yes | no, on | off, 1 | 0)");
		break;
	case K_WORD:
		for (int i = 0; k->words[i]; i++)
			cat(buf, n, "%s%s", i ? " | " : "", k->words[i]);
		break;
	case K_STRING:
		if (k == &pipeline_keys[0])
			cat(buf, n, "a readable file, path up to %zu characters", k->size - 1);
		else
			cat(buf, n, "1 to %zu of A-Z a-z 0-9 _ . + -", k->size - 1);
		break;
	default:
		if (k->whole)
			cat(buf, n, "whole number ");
		if ((k->bounds & B_LO) && (k->bounds & B_HI))
			cat(buf, n, "%s%s%.15g, %.15g%s", k->whole ? "in " : "", lo_b, k->lo, k->hi,
			    hi_b);
		else if (k->bounds & B_LO)
			cat(buf, n, "%s %.15g", k->bounds & B_LO_OPEN ? ">" : ">=", k->lo);
		else if (k->bounds & B_HI)
			cat(buf, n, "%s %.15g", k->bounds & B_HI_OPEN ? "<" : "<=", k->hi);
		else
			cat(buf, n, "any");
	}
	if (k->note)
		cat(buf, n, ", %s", k->note);
}

/* The range followed by the unit, as in "(allowed: ...)". */
static void allowed_text(const struct key *k, char *buf, size_t n)
{
	range_text(k, buf, n);
	if (strcmp(k->unit, "-") != 0 && k->kind != K_WORD && k->kind != K_BOOL)
		cat(buf, n, " %s", k->unit);
}

static void default_text(const struct key *k, char *buf, size_t n)
{
	if (k->def && k->def_note)
		snprintf(buf, n, "%s (%s)", k->def, k->def_note);
	else
		snprintf(buf, n, "%s", k->def ? k->def : k->def_note);
}

static void list_sections(char *buf, size_t n)
{
	for (int i = 0; sections[i]; i++)
		cat(buf, n, "%s[%s]", i ? " " : "", sections[i]);
	cat(buf, n, " [catalyst.NAME]");
}

static int pipeline_section(const char *s, size_t len);

static int section_known(const char *s, size_t len)
{
	if (pipeline_section(s, len))
		return 1;
	for (int i = 0; sections[i]; i++)
		if (strlen(sections[i]) == len && strncmp(sections[i], s, len) == 0)
			return 1;
	return 0;
}

static int key_find(const char *section, const char *name)
{
	for (size_t i = 0; i < NKEYS; i++)
		if (strcmp(keys[i].section, section) == 0 && strcmp(keys[i].name, name) == 0)
			return (int)i;
	return -1;
}

static int key_at(size_t offset)
{
	for (size_t i = 0; i < NKEYS; i++)
		if (keys[i].offset == offset)
			return (int)i;
	assert(!"a member of struct config without a key");
	return 0;
}

/* ---- values ---- */

/* A decimal number, all of s: no hex, inf, nan or trailing text. */
static int parse_real(const char *s, double *v, const char **why)
{
	char *end;

	*why = "malformed number";
	if (s[strspn(s, "0123456789+-.eE")] != '\0')
		return -1;
	errno = 0;
	*v = strtod(s, &end);
	if (end == s || *end)
		return -1;
	if (errno == ERANGE) {
		*why = "number beyond the range of a double";
		return -1;
	}
	return 0;
}

/* Decimal digits after an optional sign; a number with a fraction or exponent is
 * reported as "not an integer", anything else as malformed. */
static int integer_syntax(const char *s, const char **why)
{
	const char *t = s + (*s == '+' || *s == '-');
	double v;

	if (*t && t[strspn(t, "0123456789")] == '\0')
		return 0;
	*why = parse_real(s, &v, why) == 0 ? "not an integer" : "malformed number";
	return -1;
}

static int in_bounds(const struct key *k, double v, const char **why)
{
	*why = "out of range";
	if ((k->bounds & B_LO) && (v < k->lo || ((k->bounds & B_LO_OPEN) && !(v > k->lo))))
		return 0;
	return !(k->bounds & B_HI) || !(v > k->hi || ((k->bounds & B_HI_OPEN) && !(v < k->hi)));
}

/* Parse text s as the value of key k, check its range and store it in c. */
static int key_store(const struct key *k, const char *s, struct config *c, const char **why)
{
	static const char *const bool_words[] = { "false", "true", "no", "yes", "off", "on",
						  "0", "1", NULL };
	void *p = (char *)c + k->offset;
	double v;
	long long i;
	unsigned long long u;

	if (!*s) {
		*why = "empty value";
		return -1;
	}
	switch (k->kind) {
	case K_REAL:
		if (parse_real(s, &v, why) || !in_bounds(k, v, why))
			return -1;
		if (k->whole && fabs(v - round(v)) >= 1e-9) { /* as in config_finish */
			*why = "not a whole number";
			return -1;
		}
		*(double *)p = v;
		return 0;
	case K_INT:
	case K_LONG:
		if (integer_syntax(s, why))
			return -1;
		errno = 0;
		i = strtoll(s, NULL, 10);
		*why = "out of range";
		if (errno == ERANGE || (k->kind == K_INT && (i < INT_MIN || i > INT_MAX)) ||
		    i < LONG_MIN || i > LONG_MAX || !in_bounds(k, (double)i, why))
			return -1;
		if (k->kind == K_INT)
			*(int *)p = (int)i;
		else
			*(long *)p = (long)i;
		return 0;
	case K_ULONG:
		if (integer_syntax(s, why))
			return -1;
		errno = 0;
		u = strtoull(s, NULL, 10);
		*why = "out of range";
		if (*s == '-' || errno == ERANGE || u > ULONG_MAX || !in_bounds(k, (double)u, why))
			return -1;
		*(unsigned long *)p = (unsigned long)u;
		return 0;
	case K_BOOL:
		for (int w = 0; bool_words[w]; w++)
			if (strcmp(s, bool_words[w]) == 0) {
				*(int *)p = w % 2;
				return 0;
			}
		*why = "not a bool";
		return -1;
	case K_WORD:
		for (int w = 0; k->words[w]; w++)
			if (strcmp(s, k->words[w]) == 0) {
				*(int *)p = w;
				return 0;
			}
		*why = "unknown word";
		return -1;
	case K_STRING:
		*why = strlen(s) >= k->size ? "too long" : "bad character";
		for (size_t n = 0; s[n]; n++)
			if (n + 1 >= k->size || !name_char((unsigned char)s[n]))
				return -1;
		strcpy(p, s);
		return 0;
	}
	return -1;
}

static void key_format(const struct key *k, const struct config *c, char *buf, size_t n)
{
	const void *p = (const char *)c + k->offset;
	int w;

	switch (k->kind) {
	case K_REAL: format_real(*(const double *)p, buf, n); break;
	case K_INT: snprintf(buf, n, "%d", *(const int *)p); break;
	case K_LONG: snprintf(buf, n, "%ld", *(const long *)p); break;
	case K_ULONG: snprintf(buf, n, "%lu", *(const unsigned long *)p); break;
	case K_BOOL: snprintf(buf, n, "%s", *(const int *)p ? "true" : "false"); break;
	case K_STRING: snprintf(buf, n, "%s", (const char *)p); break;
	case K_WORD:
		w = *(const int *)p;
		for (int i = 0; k->words[i]; i++)
			if (i == w) {
				snprintf(buf, n, "%s", k->words[i]);
				return;
			}
		snprintf(buf, n, "(invalid %d)", w);
		break;
	}
}

/* Check a value already in c (set in memory, or derived) against its range. */
static int key_valid(const struct key *k, const struct config *c, const char **why)
{
	const void *p = (const char *)c + k->offset;
	char text[128];

	switch (k->kind) {
	case K_REAL: return in_bounds(k, *(const double *)p, why);
	case K_INT: return in_bounds(k, *(const int *)p, why);
	case K_LONG: return in_bounds(k, (double)*(const long *)p, why);
	case K_ULONG: return in_bounds(k, (double)*(const unsigned long *)p, why);
	case K_BOOL:
		*why = "not a bool";
		return *(const int *)p == 0 || *(const int *)p == 1;
	case K_WORD:
	case K_STRING:
		key_format(k, c, text, sizeof text);
		*why = "invalid";
		return text[0] != '\0' && text[0] != '(';
	}
	return 0;
}

static int is_pipeline_override(const char *section, const char *name);
static int pipeline_assign(struct config *c, const char *section, const char *name,
			   const char *value, int origin, char *out, size_t n);

/* Assign one key from line origin (> 0) of the case file or from --set (origin < 0);
 * on failure write the message, without its FILE:LINE prefix, to out. */
static int assign(struct config *c, const char *section, const char *name, const char *value,
		  int origin, char *out, size_t n)
{
	char list[512] = "";
	const char *why;
	int i;

	out[0] = '\0';
	if (pipeline_section(section, strlen(section)) || is_pipeline_override(section, name))
		return pipeline_assign(c, section, name, value, origin, out, n);
	if (!*section || !section_known(section, strlen(section))) {
		list_sections(list, sizeof list);
		if (*section)
			cat(out, n, "key '%s.%s' = '%s': unknown section '[%s]' (allowed: %s)",
			    section, name, value, section, list);
		else
			cat(out, n, "key '%s' = '%s': outside any section (allowed: %s)", name,
			    value, list);
		return -1;
	}
	i = key_find(section, name);
	if (i < 0) {
		for (size_t j = 0; j < NKEYS; j++)
			if (strcmp(keys[j].section, section) == 0)
				cat(list, sizeof list, "%s%s", list[0] ? ", " : "", keys[j].name);
		cat(out, n, "key '%s.%s' = '%s': unknown key (allowed in [%s]: %s)", section, name,
		    value, section, list);
		return -1;
	}
	if (origin > 0 && c->origin[i] > 0) {
		cat(out, n, "key '%s.%s' = '%s': duplicate key (first set at line %d)", section,
		    name, value, c->origin[i]);
		return -1;
	}
	if (origin < 0 && c->origin[i] < 0) {
		cat(out, n, "key '%s.%s' = '%s': duplicate key (already set by --set:%d)", section,
		    name, value, -c->origin[i] - 1);
		return -1;
	}
	if (key_store(&keys[i], value, c, &why)) {
		allowed_text(&keys[i], list, sizeof list);
		cat(out, n, "key '%s.%s' = '%s': %s (allowed: %s)", section, name, value, why,
		    list);
		return -1;
	}
	c->origin[i] = origin;
	return 0;
}

void config_defaults(struct config *c)
{
	const char *why;

	memset(c, 0, sizeof *c);
	for (size_t i = 0; i < NKEYS; i++) {
		int ok = keys[i].def == NULL || key_store(&keys[i], keys[i].def, c, &why) == 0;

		assert(ok && "every default lies in its range");
		(void)ok;
	}
}

/* ---- reading a case file ---- */

struct parse {
	struct config *c;
	FILE *f;
	int line;        /* lines read: the line inih is working on */
	int err_line;    /* line of the first error the reader or handler found; 0 = none */
	char msg[2048];  /* that error, without the FILE:LINE prefix */
};

__attribute__((format(printf, 2, 3))) static void fail(struct parse *p, const char *fmt, ...)
{
	va_list ap;

	if (p->err_line)
		return;
	p->err_line = p->line;
	va_start(ap, fmt);
	vsnprintf(p->msg, sizeof p->msg, fmt, ap);
	va_end(ap);
}

static int pipeline_open(struct config *c, const char *name, size_t len, int line, char *out,
			 size_t n);

/* What inih would accept silently: indented lines (continuations), unknown sections
 * (reported even without keys) and text after a section header. */
static void check_line(struct parse *p, const char *s)
{
	const size_t lead = strspn(s, " \t\r\f\v");
	const char *t = s + lead, *end, *rest;
	char list[256] = "";

	if (!*t || *t == ';' || *t == '#')
		return;
	if (lead) {
		fail(p, "indented line '%s': inih would append it to the previous key's value "
			"(allowed: keys and sections at the start of the line)", t);
		return;
	}
	end = strchr(t, ']');
	if (*t != '[' || !end)
		return; /* a key, or a syntax error that inih reports */
	rest = end + 1 + strspn(end + 1, " \t\r\f\v");
	list_sections(list, sizeof list);
	if (!section_known(t + 1, (size_t)(end - t - 1)))
		fail(p, "unknown section '%.*s' (allowed: %s)", (int)(end - t + 1), t, list);
	else if (*rest && *rest != ';')
		fail(p, "text after the section header: '%s' (allowed: a ; comment)", rest);
	else if (pipeline_section(t + 1, (size_t)(end - t - 1)) &&
		 pipeline_open(p->c, t + 10, (size_t)(end - t - 10), p->line, p->msg, sizeof p->msg))
		p->err_line = p->line;
}

/* inih's fgets-like reader: one whole line per call, counted; an erroneous line is
 * handed over empty and ends the stream after it. */
static char *read_line(char *str, int num, void *stream)
{
	struct parse *p = stream;
	const int max = num - 3; /* inih: "3 more than the longest line" */
	int ch, len = 0, too_long = 0;

	if (p->err_line)
		return NULL;
	while ((ch = getc(p->f)) != EOF && ch != '\n') {
		if (len < max)
			str[len++] = (char)ch;
		else
			too_long = 1;
	}
	if (ch == EOF && len == 0)
		return NULL;
	str[len] = '\0';
	p->line++;
	if (p->line == 1 && strncmp(str, "\xEF\xBB\xBF", 3) == 0) { /* UTF-8 byte order mark */
		len -= 3;
		memmove(str, str + 3, (size_t)len + 1);
	}
	if (too_long)
		fail(p, "line longer than %d characters", max);
	else
		check_line(p, str);
	if (p->err_line)
		len = 0;
	str[len] = '\n';
	str[len + 1] = '\0';
	return str;
}

static int on_pair(void *user, const char *section, const char *name, const char *value)
{
	struct parse *p = user;

	if (p->err_line)
		return 1;
	if (assign(p->c, section, name, value, p->line, p->msg, sizeof p->msg) == 0)
		return 1;
	p->err_line = p->line;
	return 0;
}

/* Report inih's syntax error at line r, quoting that line. */
static void report_syntax(FILE *f, const char *path, int r, FILE *err)
{
	char text[256];
	int ch, line = 1, len = 0;

	rewind(f);
	while (line <= r && (ch = getc(f)) != EOF) {
		if (ch == '\n')
			line++;
		else if (line == r && len < (int)sizeof text - 1)
			text[len++] = (char)ch;
	}
	while (len > 0 && strchr(" \t\r", text[len - 1]))
		len--;
	text[len] = '\0';
	fprintf(err, "%s:%d: syntax error: '%s' (allowed: [section], key = value, ; comment)\n",
		path, r, text);
}

enum mps_status config_load(struct config *c, const char *path, FILE *err)
{
	struct parse p = { .c = c };
	enum mps_status st = MPS_OK;
	int r;

	p.f = fopen(path, "r");
	if (!p.f) {
		fprintf(err, "%s: cannot open: %s\n", path, strerror(errno));
		return MPS_ERR_INPUT;
	}
	snprintf(c->path, sizeof c->path, "%s", path);
	r = ini_parse_stream(read_line, &p, on_pair, &p);
	if (ferror(p.f)) {
		fprintf(err, "%s: cannot read: %s\n", path, strerror(errno));
		st = MPS_ERR_SYSTEM;
	} else if (r < 0) {
		fprintf(err, "%s: out of memory while parsing\n", path);
		st = MPS_ERR_SYSTEM;
	} else if (r > 0 && (!p.err_line || r < p.err_line)) {
		report_syntax(p.f, path, r, err);
		st = MPS_ERR_INPUT;
	} else if (p.err_line) {
		fprintf(err, "%s:%d: %s\n", path, p.err_line, p.msg);
		st = MPS_ERR_INPUT;
	}
	fclose(p.f);
	return st;
}

/* Copy s[0, len) with surrounding white space removed into out (n bytes); 0 if it fits. */
static int trimmed(const char *s, size_t len, char *out, size_t n)
{
	while (len && strchr(" \t", s[0]))
		s++, len--;
	while (len && strchr(" \t", s[len - 1]))
		len--;
	if (len >= n)
		return -1;
	memcpy(out, s, len);
	out[len] = '\0';
	return 0;
}

enum mps_status config_set(struct config *c, const char *assignment, int index, FILE *err)
{
	const char *eq = strchr(assignment, '=');
	const char *dot = eq ? memchr(assignment, '.', (size_t)(eq - assignment)) : NULL;
	char section[64], name[64], value[256], msg[2048];

	if (!dot || trimmed(assignment, (size_t)(dot - assignment), section, sizeof section) ||
	    trimmed(dot + 1, (size_t)(eq - dot - 1), name, sizeof name) ||
	    trimmed(eq + 1, strlen(eq + 1), value, sizeof value) || !*section || !*name) {
		fprintf(err, "--set:%d: malformed override '%s' (allowed: section.key=value)\n",
			index, assignment);
		return MPS_ERR_INPUT;
	}
	if (assign(c, section, name, value, -index - 1, msg, sizeof msg)) {
		fprintf(err, "--set:%d: %s\n", index, msg);
		return MPS_ERR_INPUT;
	}
	return MPS_OK;
}

/* ---- derived defaults and cross-key checks ---- */

#define OFF(member) offsetof(struct config, member)

static int is_set(const struct config *c, size_t offset)
{
	return c->origin[key_at(offset)] != 0;
}

struct text { char s[48]; };

/* Where a key got its value: "line 5", "--set:2" or "default". */
static struct text where(const struct config *c, size_t offset)
{
	struct text t;
	const int o = c->origin[key_at(offset)];

	if (o > 0)
		snprintf(t.s, sizeof t.s, "line %d", o);
	else if (o < 0)
		snprintf(t.s, sizeof t.s, "--set:%d", -o - 1);
	else
		snprintf(t.s, sizeof t.s, "default");
	return t;
}

/* The case file's base name without .ini, other characters than a name's replaced. */
static void derive_name(struct config *c)
{
	const char *slash = strrchr(c->path, '/'), *base = slash ? slash + 1 : c->path;
	size_t n = strlen(base);

	if (n >= 4 && strcmp(base + n - 4, ".ini") == 0)
		n -= 4;
	if (n >= sizeof c->name)
		n = sizeof c->name - 1;
	for (size_t i = 0; i < n; i++)
		c->name[i] = name_char((unsigned char)base[i]) ? base[i] : '_';
	c->name[n] = '\0';
	if (n == 0)
		snprintf(c->name, sizeof c->name, "case");
}

static double real_at(const struct config *c, size_t offset)
{
	return *(const double *)(const void *)((const char *)c + offset);
}

/* The body centre along one axis: inside the domain and, unless the axis is periodic,
 * at least D/2 + re_l from both ends, else the body or its Laplacian stencil would
 * reach a wall, the inlet or the outlet. */
static int centre_ok(const struct config *c, const char *file, FILE *err, size_t centre_off,
		     size_t extent_off, int periodic, const char *lo_end, const char *hi_end)
{
	const char *key = keys[key_at(centre_off)].name, *ext = keys[key_at(extent_off)].name;
	const double centre = real_at(c, centre_off), extent = real_at(c, extent_off);
	const double dx = config_dx(c), margin = 0.5 * c->d + c->re_l_over_dx * dx;
	const double gap = fmin(centre, extent - centre);
	const char *end = centre < extent - centre ? lo_end : hi_end;

	if (!(centre < extent)) {
		fprintf(err, "%s: geometry: geometry.%s = %g m (%s) lies outside the domain "
			"(allowed: 0 < %s < geometry.%s = %g m (%s))\n", file, key, centre,
			where(c, centre_off).s, key, ext, extent, where(c, extent_off).s);
		return 0;
	}
	if (periodic || gap >= margin - 1e-9 * dx)
		return 1;
	fprintf(err, "%s: geometry: geometry.%s = %g m (%s) is %g m from the %s: the body would "
		"touch it (allowed: D/2 + re_l_over_dx dx = %g m or more from both ends, ", file,
		key, centre, where(c, centre_off).s, gap, end, margin);
	if (extent < 2 * margin)
		fprintf(err, "impossible as geometry.%s = %g m (%s) < %g m)\n", ext, extent,
			where(c, extent_off).s, 2 * margin);
	else
		fprintf(err, "%g <= %s <= %g m)\n", margin, key, extent - margin);
	return 0;
}

/* A periodic direction must hold the Laplacian stencil and its image without overlap. */
static int periodic_ok(const struct config *c, const char *file, FILE *err, size_t offset)
{
	const char *extent_key = keys[key_at(offset)].name;
	const double dx = config_dx(c), extent = real_at(c, offset);
	const int need = 2 * (int)ceil(c->re_l_over_dx) + 1;

	if (extent / dx >= need - 1e-9)
		return 1;
	fprintf(err, "%s: geometry: geometry.%s = %g m (%s) holds %g spacings dx = %g m, too few "
		"for a periodic direction (allowed: %s >= (2 ceil(re_l_over_dx) + 1) dx = %g m)\n",
		file, extent_key, extent, where(c, offset).s, extent / dx, dx, extent_key,
		need * dx);
	return 0;
}

static enum mps_status pipelines_finish(struct config *c, const char *file, FILE *err);

enum mps_status config_finish(struct config *c, FILE *err)
{
	const char *file = c->path[0] ? c->path : "(defaults)";
	char text[128], allowed[512];
	const char *why;

	if (is_set(c, OFF(re))) {
		if (is_set(c, OFF(u))) {
			fprintf(err, "%s: flow: flow.re = %g (%s) and flow.u = %g m/s (%s) are both set "
				"(allowed: one of them; the other follows from D and nu)\n", file,
				c->re, where(c, OFF(re)).s, c->u, where(c, OFF(u)).s);
			return MPS_ERR_INPUT;
		}
		c->u = c->re * c->nu / c->d;
	}
	c->re = c->u * c->d / c->nu;
	const double D = c->d, U = c->u;
	if (!(U > 0) && !(c->dt > 0)) {
		fprintf(err, "%s: time: flow.u = %g m/s (%s) needs a fixed step, but "
			"time.dt = %g s (%s) (allowed: flow.u > 0, or time.dt > 0)\n", file, U,
			where(c, OFF(u)).s, c->dt, where(c, OFF(dt)).s);
		return MPS_ERR_INPUT;
	}
	if (!is_set(c, OFF(name)))
		derive_name(c);
	if (!is_set(c, OFF(t_end))) {
		if (!(U > 0)) {
			fprintf(err, "%s: time: time.t_end must be set as flow.u = 0 (%s) "
				"(allowed: t_end > 0 s; its default 50 D/U needs U > 0)\n", file,
				where(c, OFF(u)).s);
			return MPS_ERR_INPUT;
		}
		c->t_end = 50 * D / U;
	}
	if (!is_set(c, OFF(ramp_time)))
		c->ramp_time = U > 0 ? 2 * D / U : 0;
	if (!is_set(c, OFF(snapshot_interval)))
		c->snapshot_interval = U > 0 ? 10 * D / U : c->t_end / 5;
	if (!is_set(c, OFF(checkpoint_interval)))
		c->checkpoint_interval = U > 0 ? 20 * D / U : c->t_end / 2.5;
	if (!is_set(c, OFF(outlet_band_over_dx)))
		c->outlet_band_over_dx = c->re_l_over_dx + 1;
	if (!is_set(c, OFF(kick_time)))
		c->kick_time = c->body != MPS_BODY_NONE && U > 0 ? 5 * D / U : 0;
	if (!is_set(c, OFF(means_start)))
		c->means_start = c->t_end / 2;
	if (!is_set(c, OFF(means_dx)))
		c->means_dx = D / 10;
	if (!is_set(c, OFF(means_x_max)))
		c->means_x_max = c->length;
	if (!is_set(c, OFF(means_y_max)))
		c->means_y_max = c->height;
	if (!is_set(c, OFF(catalyst_interval)))
		c->catalyst_interval = U > 0 ? D / U : c->t_end / 10;

	/* Values may have been changed in memory since they were parsed; derived ones are new. */
	for (size_t i = 0; i < NKEYS; i++) {
		why = NULL;
		if (key_valid(&keys[i], c, &why))
			continue;
		key_format(&keys[i], c, text, sizeof text);
		allowed_text(&keys[i], allowed, sizeof allowed);
		fprintf(err, "%s: key '%s.%s' = %s (%s): %s (allowed: %s)\n", file, keys[i].section,
			keys[i].name, text, where(c, keys[i].offset).s, why, allowed);
		return MPS_ERR_INPUT;
	}

	if (fabs(c->d_over_dx - round(c->d_over_dx)) >= 1e-9) {
		fprintf(err, "%s: geometry: geometry.d_over_dx = %.17g (%s) must be a whole "
			"number, the body spans whole spacings "
			"(allowed: whole number in [2, 400])\n",
			file, c->d_over_dx, where(c, OFF(d_over_dx)).s);
		return MPS_ERR_INPUT;
	}
	for (int g = 0; g < 2; g++) {
		const double re = g ? c->re_g_over_dx : c->re_n_over_dx;
		const char *key = g ? "re_g_over_dx" : "re_n_over_dx";

		if (re > c->re_l_over_dx) {
			fprintf(err, "%s: mps: mps.%s = %g (%s) exceeds mps.re_l_over_dx = %g (%s) "
				"(allowed: %s <= re_l_over_dx)\n", file, key, re,
				where(c, g ? OFF(re_g_over_dx) : OFF(re_n_over_dx)).s,
				c->re_l_over_dx, where(c, OFF(re_l_over_dx)).s, key);
			return MPS_ERR_INPUT;
		}
	}
	if ((c->x_boundary == MPS_X_PERIODIC && !periodic_ok(c, file, err, OFF(length))) ||
	    (c->y_boundary == MPS_Y_PERIODIC && !periodic_ok(c, file, err, OFF(height))))
		return MPS_ERR_INPUT;
	if (!centre_ok(c, file, err, OFF(centre_x), OFF(length), c->x_boundary == MPS_X_PERIODIC,
		       "inlet at x = 0", "outlet at x = length") ||
	    !centre_ok(c, file, err, OFF(centre_y), OFF(height), c->y_boundary == MPS_Y_PERIODIC,
		       "wall at y = 0", "wall at y = height"))
		return MPS_ERR_INPUT;
	return pipelines_finish(c, file, err);
}

/* ---- the table and the resolved configuration as text ---- */

void config_print_keys_markdown(FILE *f)
{
	char def[256], range[256];

	fprintf(f, "| section | key | type | unit | default | allowed | meaning |\n"
		   "|---|---|---|---|---|---|---|\n");
	for (size_t i = 0; i < NKEYS + NPKEYS; i++) {
		const struct key *k = i < NKEYS ? &keys[i] : &pipeline_keys[i - NKEYS];

		default_text(k, def, sizeof def);
		range_text(k, range, sizeof range);
		fprintf(f, "| %s | `%s` | %s | %s | %s | ", k->section, k->name, kind_names[k->kind],
			k->unit, def);
		for (const char *c = range; *c; c++) /* a '|' would end the markdown cell */
			fputs(*c == '|' ? "\\|" : (char[2]){*c, 0}, f);
		fprintf(f, " | %s |\n", k->meaning);
	}
}

void config_print_keys(FILE *f)
{
	static const char *const head[5] = { "key", "type", "unit", "default", "allowed" };
	char col[5][256];
	int w[5];

	for (int j = 0; j < 5; j++)
		w[j] = (int)strlen(head[j]);
	for (int pass = 0; pass < 2; pass++) {
		if (pass)
			fprintf(f, "%-*s  %-*s  %-*s  %-*s  %-*s  meaning\n", w[0], head[0], w[1],
				head[1], w[2], head[2], w[3], head[3], w[4], head[4]);
		for (size_t i = 0; i < NKEYS + NPKEYS; i++) {
			const struct key *k = i < NKEYS ? &keys[i] : &pipeline_keys[i - NKEYS];

			snprintf(col[0], sizeof col[0], "%s.%s", k->section, k->name);
			snprintf(col[1], sizeof col[1], "%s", kind_names[k->kind]);
			snprintf(col[2], sizeof col[2], "%s", k->unit);
			default_text(k, col[3], sizeof col[3]);
			range_text(k, col[4], sizeof col[4]);
			for (int j = 0; j < 5 && !pass; j++)
				if ((int)strlen(col[j]) > w[j])
					w[j] = (int)strlen(col[j]);
			if (pass)
				fprintf(f, "%-*s  %-*s  %-*s  %-*s  %-*s  %s\n", w[0], col[0],
					w[1], col[1], w[2], col[2], w[3], col[3], w[4], col[4],
					k->meaning);
		}
	}
}

int config_key_index(const char *section_dot_key)
{
	for (size_t i = 0; i < NKEYS; i++) {
		size_t ls = strlen(keys[i].section);
		if (strncmp(section_dot_key, keys[i].section, ls) == 0 && section_dot_key[ls] == '.' &&
		    strcmp(section_dot_key + ls + 1, keys[i].name) == 0)
			return (int)i;
	}
	return -1;
}

static void pipelines_write(const struct config *c, FILE *f);

void config_write(const struct config *c, FILE *f)
{
	const char *section = "";
	char value[128];

	fprintf(f, "; mpsflow: resolved configuration of case '%s'\n", c->name);
	fprintf(f, "; \"; default\" marks the keys that kept their default value\n");
	for (size_t i = 0; i < NKEYS; i++) {
		const struct key *k = &keys[i];

		if (strcmp(k->section, section) != 0)
			fprintf(f, "\n[%s]\n", section = k->section);
		key_format(k, c, value, sizeof value);
		if (k->offset == OFF(re)) { /* derived from u, which is written */
			fprintf(f, "; %s = %s (U D / nu)\n", k->name, value);
			continue;
		}
		fprintf(f, "%s = %s", k->name, value);
		if (c->origin[i] == 0 && k->def)
			fprintf(f, " ; default");
		else if (c->origin[i] == 0)
			fprintf(f, " ; default: %s", k->def_note);
		fputc('\n', f);
	}
	pipelines_write(c, f);
}

/* ---- [catalyst.NAME] sections: one in-situ pipeline each ----
 *
 * Keys may not repeat, so each pipeline has its own section; --catalyst SCRIPT adds one
 * named after the script, and --set catalyst.NAME.KEY=VALUE sets (or adds) one. The
 * header's line names the section in messages; config_finish resolves the script path
 * (a case file's relative to that file's folder) and checks that it can be read. */

#define PIPELINE_PREFIX "catalyst."
#define PIPELINE_PREFIX_LEN 9

static int pipeline_name_ok(const char *s, size_t len)
{
	if (len == 0 || len >= sizeof(((struct config_pipeline *)0)->name))
		return 0;
	for (size_t i = 0; i < len; i++)
		if (!strchr("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-", s[i]) ||
		    !s[i])
			return 0;
	return 1;
}

/* "catalyst.NAME" (s[0, len)) with a valid NAME. */
static int pipeline_section(const char *s, size_t len)
{
	return len > PIPELINE_PREFIX_LEN && strncmp(s, PIPELINE_PREFIX, PIPELINE_PREFIX_LEN) == 0 &&
	       pipeline_name_ok(s + PIPELINE_PREFIX_LEN, len - PIPELINE_PREFIX_LEN);
}

/* --set catalyst.NAME.KEY=VALUE reaches assign() as section "catalyst", key "NAME.KEY". */
static int is_pipeline_override(const char *section, const char *name)
{
	return strcmp(section, "catalyst") == 0 && strchr(name, '.') != NULL;
}

static struct config_pipeline *pipeline_find(struct config *c, const char *name, size_t len)
{
	for (int k = 0; k < c->n_pipelines; k++)
		if (strlen(c->pipelines[k].name) == len && strncmp(c->pipelines[k].name, name, len) == 0)
			return &c->pipelines[k];
	return NULL;
}

static struct config_pipeline *pipeline_new(struct config *c, const char *name, size_t len,
					    int line, char *out, size_t n)
{
	if (c->n_pipelines == MPS_CONFIG_MAX_PIPELINES) {
		cat(out, n, "pipeline '%.*s': too many pipelines (allowed: up to %d)", (int)len,
		    name, MPS_CONFIG_MAX_PIPELINES);
		return NULL;
	}
	struct config_pipeline *pl = &c->pipelines[c->n_pipelines++];
	memset(pl, 0, sizeof *pl);
	memcpy(pl->name, name, len);
	pl->name[len] = '\0';
	pl->line = line;
	return pl;
}

static int pipeline_open(struct config *c, const char *name, size_t len, int line, char *out,
			 size_t n)
{
	const struct config_pipeline *old = pipeline_find(c, name, len);

	if (old && old->line > 0) {
		cat(out, n, "duplicate section '[catalyst.%.*s]' (first at line %d)", (int)len, name,
		    old->line);
		return -1;
	}
	return pipeline_new(c, name, len, line, out, n) ? 0 : -1;
}

static int pipeline_assign(struct config *c, const char *section, const char *name,
			   const char *value, int origin, char *out, size_t n)
{
	const char *pname = section + PIPELINE_PREFIX_LEN, *key = name;
	size_t plen = strlen(pname);
	char allowed[256] = "";
	const char *why;

	if (is_pipeline_override(section, name)) { /* --set catalyst.NAME.KEY */
		pname = name;
		key = strchr(name, '.') + 1;
		plen = (size_t)(key - 1 - name);
	}
	if (!pipeline_name_ok(pname, plen)) {
		cat(out, n, "key 'catalyst.%s' = '%s': bad pipeline name '%.*s' (allowed: 1 to %zu "
			    "of A-Z a-z 0-9 _ -)", name, value, (int)plen, pname,
		    sizeof(((struct config_pipeline *)0)->name) - 1);
		return -1;
	}
	struct config_pipeline *pl = pipeline_find(c, pname, plen);
	if (!pl && !(pl = pipeline_new(c, pname, plen, origin, out, n)))
		return -1;
	int *slot = !strcmp(key, "script") ? &pl->origin_script
		  : !strcmp(key, "interval") ? &pl->origin_interval : NULL;
	if (!slot) {
		cat(out, n, "key 'catalyst.%s.%s' = '%s': unknown key (allowed in [catalyst.%s]: "
			    "script, interval)", pl->name, key, value, pl->name);
		return -1;
	}
	if ((origin > 0 && *slot > 0) || (origin < 0 && *slot < 0)) {
		cat(out, n, "key 'catalyst.%s.%s' = '%s': duplicate key (first set at %s%d)",
		    pl->name, key, value, *slot > 0 ? "line " : "--set:", *slot > 0 ? *slot : -*slot - 1);
		return -1;
	}
	if (slot == &pl->origin_script) {
		int bad = !*value;
		for (const char *s = value; *s; s++)
			bad |= (unsigned char)*s < 0x20;
		if (bad || strlen(value) >= sizeof pl->script) {
			range_text(&pipeline_keys[0], allowed, sizeof allowed);
			cat(out, n, "key 'catalyst.%s.script' = '%s': %s (allowed: %s)", pl->name,
			    value, !*value ? "empty value" : bad ? "bad character" : "too long",
			    allowed);
			return -1;
		}
		snprintf(pl->script, sizeof pl->script, "%s", value);
		pl->script_path[0] = '\0';
	} else {
		double v = 0;
		if (parse_real(value, &v, &why) || !in_bounds(&pipeline_keys[1], v, &why)) {
			allowed_text(&pipeline_keys[1], allowed, sizeof allowed);
			cat(out, n, "key 'catalyst.%s.interval' = '%s': %s (allowed: %s)", pl->name,
			    value, why, allowed);
			return -1;
		}
		pl->interval = v;
	}
	*slot = origin;
	return 0;
}

enum mps_status config_add_pipeline(struct config *c, const char *script, int index, FILE *err)
{
	const char *slash = strrchr(script, '/'), *base = slash ? slash + 1 : script;
	size_t len = strlen(base);
	char msg[512] = "";

	if (len > 3 && strcmp(base + len - 3, ".py") == 0)
		len -= 3;
	if (!pipeline_name_ok(base, len) || strlen(script) >= sizeof c->pipelines[0].script) {
		fprintf(err, "--catalyst:%d: '%s': the script's name must be a pipeline name "
			"(allowed: NAME.py, NAME 1 to %zu of A-Z a-z 0-9 _ -, path up to %zu "
			"characters)\n", index, script, sizeof c->pipelines[0].name - 1,
			sizeof c->pipelines[0].script - 1);
		return MPS_ERR_INPUT;
	}
	const struct config_pipeline *old = pipeline_find(c, base, len);
	if (old) {
		fprintf(err, "--catalyst:%d: '%s': pipeline '%s' is already given (%s%d) "
			"(allowed: one pipeline per name)\n", index, script, old->name,
			old->line > 0 ? "line " : "--catalyst/--set:",
			old->line > 0 ? old->line : -old->line - 1);
		return MPS_ERR_INPUT;
	}
	struct config_pipeline *pl = pipeline_new(c, base, len, 0, msg, sizeof msg);
	if (!pl) {
		fprintf(err, "--catalyst:%d: %s\n", index, msg);
		return MPS_ERR_INPUT;
	}
	snprintf(pl->script, sizeof pl->script, "%s", script);
	pl->origin_script = -index - 1;
	return MPS_OK;
}

/* Where a pipeline key came from: "line 5", "--set:2" or "--catalyst 1" (in the style of
 * where() above). */
static void pipeline_origin(int origin, int line, char *buf, size_t n)
{
	if (origin > 0)
		snprintf(buf, n, "line %d", origin);
	else if (origin < 0 && line == 0)
		snprintf(buf, n, "--catalyst %d", -origin - 1);
	else
		snprintf(buf, n, "--set:%d", -origin - 1);
}

static enum mps_status pipelines_finish(struct config *c, const char *file, FILE *err)
{
	for (int k = 0; k < c->n_pipelines; k++) {
		struct config_pipeline *pl = &c->pipelines[k];
		char from[64], joined[2100];

		if (!pl->script[0]) {
			pipeline_origin(pl->line, 1, from, sizeof from);
			fprintf(err, "%s: catalyst: section [catalyst.%s] (%s) has no script (allowed: "
				"script = PATH of a Catalyst Python script, e.g. pipelines/%s.py)\n",
				file, pl->name, from, pl->name);
			return MPS_ERR_INPUT;
		}
		if (pl->origin_interval == 0)
			pl->interval = c->catalyst_interval;
		if (pl->script_path[0])
			continue; /* resolved before (config_finish may run twice) */
		const char *slash = strrchr(c->path, '/');
		if (pl->script[0] != '/' && pl->origin_script > 0 && slash)
			snprintf(joined, sizeof joined, "%.*s/%s", (int)(slash - c->path), c->path,
				 pl->script);
		else
			snprintf(joined, sizeof joined, "%s", pl->script);
		char *real = realpath(joined, NULL);
		FILE *f = real ? fopen(real, "r") : NULL;
		if (!f || strlen(real) >= sizeof pl->script_path) {
			const char *why = f ? "path too long" : strerror(errno);
			pipeline_origin(pl->origin_script, pl->line, from, sizeof from);
			if (pl->origin_script < 0 && pl->line == 0) /* --catalyst, as config_set */
				fprintf(err, "--catalyst:%d: key 'catalyst.%s.script' = '%s': cannot "
					"read %s: %s", -pl->origin_script - 1, pl->name, pl->script,
					joined, why);
			else
				fprintf(err, "%s: catalyst: key 'catalyst.%s.script' = '%s' (%s): cannot "
					"read %s: %s", file, pl->name, pl->script, from, joined, why);
			fprintf(err, " (allowed: a readable file, path up to %zu characters)\n",
				sizeof pl->script_path - 1);
			if (f)
				fclose(f);
			free(real);
			return MPS_ERR_INPUT;
		}
		fclose(f);
		snprintf(pl->script_path, sizeof pl->script_path, "%s", real);
		free(real);
	}
	return MPS_OK;
}

static void pipelines_write(const struct config *c, FILE *f)
{
	char value[64];

	for (int k = 0; k < c->n_pipelines; k++) {
		const struct config_pipeline *pl = &c->pipelines[k];

		format_real(pl->interval, value, sizeof value);
		fprintf(f, "\n[catalyst.%s]\nscript = %s\ninterval = %s%s\n", pl->name,
			pl->script_path[0] ? pl->script_path : pl->script, value,
			pl->origin_interval == 0 ? " ; default: catalyst.interval" : "");
	}
}
