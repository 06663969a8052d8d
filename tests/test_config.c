/* test_config.c - tests of the case files (solver/case/).
 *
 * A case file that sets every key to a non-default value is read and each member checked
 * against the literal it was written from; the defaults are checked against the paper's
 * set-up (D = 0.1 m, D/dx = 25, 25 D x 12 D, centre (7 D, 6 D), U = 0.0004 m/s) with the
 * derived ones computed here; config_write -> config_load must give every member back
 * bit for bit. Each error class must return MPS_ERR_INPUT with one message line that
 * names the file (or --set:N), the line and the key. Reals as text (real_text.h): known
 * shortest forms (those of Python's repr, an independent shortest-round-trip algorithm),
 * strtod reading every written real back bit for bit, denormals and negative zero, and
 * lattice positions snapped to the decimal they stand for. Exit status: 0 when all pass. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <float.h>
#include <math.h>
#include <stdint.h>

#include "case/config.h"
#include "case/real_text.h"
#include "physics/domain.h"
#include "unit.h"

static char dir[] = "/tmp/test_config.XXXXXX";

/* Exact equality: the values compared were parsed from the same text or round-tripped. */
static int same(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

/* Relative closeness, for derived defaults computed here in a different order. */
static int close_to(double a, double b) { return a - b <= 1e-12 * b && b - a <= 1e-12 * b; }

/* Write text to dir/name; path receives the file's path. */
static void write_case(const char *name, const char *text, char *path, size_t n)
{
	FILE *f;

	snprintf(path, n, "%s/%s", dir, name);
	f = fopen(path, "w");
	if (!f || fputs(text, f) < 0 || fclose(f) != 0) {
		perror(path);
		exit(1);
	}
}

/* Messages of calls expected to succeed: to stderr, where a failing test shows them. */
static struct report to_stderr;

/* A reporting context whose messages go to memory. */
struct capture { FILE *f; char *text; size_t len; struct report rep; };

static struct report *capture_open(struct capture *cap)
{
	cap->text = NULL;
	cap->f = open_memstream(&cap->text, &cap->len);
	if (!cap->f) {
		perror("open_memstream");
		exit(1);
	}
	cap->rep = report_to(cap->f);
	return &cap->rep;
}

/* The messages as text; the context must hold exactly one (a failure is reported once). */
static const char *capture_close(struct capture *cap)
{
	fclose(cap->f);
	CHECK(cap->rep.count == 1, "one message reported, got %u: %s", cap->rep.count, cap->text);
	return cap->text;
}

/* One message line holding each of the NULL-terminated strings. */
static void check_message(const char *label, const char *msg, ...)
{
	const char *nl = strchr(msg, '\n');
	const char *want;
	va_list ap;

	CHECK(nl && nl[1] == '\0', "%s: one message line, got '%s'", label, msg);
	va_start(ap, msg);
	while ((want = va_arg(ap, const char *)))
		CHECK(strstr(msg, want) != NULL, "%s: message lacks '%s': %s", label, want, msg);
	va_end(ap);
}

/* A case file whose line `line` config_load must reject, naming key. */
static void expect_load_error(const char *label, const char *text, int line, const char *key,
			      const char *also)
{
	char path[256], where[300];
	struct capture cap;
	struct config c;
	enum mps_status st;

	write_case("error.ini", text, path, sizeof path);
	config_defaults(&c);
	st = config_load(&c, path, capture_open(&cap));
	capture_close(&cap);
	CHECK(st == MPS_ERR_INPUT, "%s: status %d, want MPS_ERR_INPUT", label, (int)st);
	snprintf(where, sizeof where, "%s:%d: ", path, line);
	check_message(label, cap.text, where, key, also, (const char *)NULL);
	free(cap.text);
}

/* A case file that loads but config_finish must reject, naming key and its line. */
static void expect_finish_error(const char *label, const char *text, int line, const char *key,
				const char *also)
{
	char path[256], where[300], line_text[32];
	struct capture cap;
	struct config c;
	enum mps_status st;

	write_case("error.ini", text, path, sizeof path);
	config_defaults(&c);
	st = config_load(&c, path, &to_stderr);
	CHECK(st == MPS_OK, "%s: config_load status %d", label, (int)st);
	st = config_finish(&c, capture_open(&cap));
	capture_close(&cap);
	CHECK(st == MPS_ERR_INPUT, "%s: status %d, want MPS_ERR_INPUT", label, (int)st);
	snprintf(where, sizeof where, "%s: ", path);
	snprintf(line_text, sizeof line_text, "(line %d)", line);
	check_message(label, cap.text, where, line_text, key, also, (const char *)NULL);
	free(cap.text);
}

/* An override config_set must reject as --set:index. */
static void expect_set_error(const char *label, const char *assignment, int index,
			     const char *key, const char *also)
{
	char where[32];
	struct capture cap;
	struct config c;
	enum mps_status st;

	config_defaults(&c);
	st = config_set(&c, assignment, index, capture_open(&cap));
	capture_close(&cap);
	CHECK(st == MPS_ERR_INPUT, "%s: status %d, want MPS_ERR_INPUT", label, (int)st);
	snprintf(where, sizeof where, "--set:%d: ", index);
	check_message(label, cap.text, where, key, also, (const char *)NULL);
	free(cap.text);
}

/* Every member but the bookkeeping (path, origin). */
static void check_same(const char *label, const struct config *a, const struct config *b)
{
#define SAME_REAL(m) CHECK(same(a->m, b->m), "%s: " #m " %.17g != %.17g", label, a->m, b->m)
#define SAME_INT(m) CHECK(a->m == b->m, "%s: " #m " %ld != %ld", label, (long)a->m, (long)b->m)
	CHECK(strcmp(a->name, b->name) == 0, "%s: name '%s' != '%s'", label, a->name, b->name);
	SAME_REAL(d); SAME_REAL(d_over_dx); SAME_REAL(length); SAME_REAL(height);
	SAME_REAL(centre_x); SAME_REAL(centre_y); SAME_INT(x_boundary); SAME_INT(y_boundary);
	SAME_INT(wall_layers);
	SAME_REAL(u); SAME_REAL(nu); SAME_REAL(rho); SAME_REAL(body_force_x); SAME_REAL(ramp_time);
	SAME_INT(initial); SAME_INT(noslip); SAME_INT(body); SAME_REAL(re);
	SAME_REAL(kick_time); SAME_REAL(kick_velocity_over_u);
	SAME_REAL(means_start); SAME_REAL(means_dx); SAME_REAL(means_x_min);
	SAME_REAL(means_x_max); SAME_REAL(means_y_min); SAME_REAL(means_y_max);
	SAME_REAL(means_radius_over_dx); SAME_INT(means_every);
	SAME_REAL(t_end); SAME_REAL(cfl); SAME_REAL(dt);
	SAME_REAL(cfl_developed); SAME_REAL(cfl_developed_from);
	SAME_REAL(re_n_over_dx); SAME_REAL(re_g_over_dx); SAME_REAL(re_l_over_dx);
	SAME_REAL(gamma_mix); SAME_REAL(source_cfl); SAME_REAL(collision_over_dx); SAME_REAL(restitution);
	SAME_REAL(outlet_band_over_dx); SAME_REAL(p_out); SAME_INT(outlet_velocity);
	SAME_INT(wall_divergence); SAME_INT(divergence); SAME_REAL(shift_coefficient);
	SAME_REAL(shift_max_over_dx); SAME_INT(ppe_laplacian); SAME_INT(ppe_source);
	SAME_INT(ppe_ecs);
	SAME_INT(ppe_solver); SAME_REAL(ppe_tol); SAME_INT(ppe_max_iter); SAME_REAL(eps_rel);
	SAME_REAL(max_velocity_over_u); SAME_REAL(min_density_ratio); SAME_INT(ppe_fail_steps);
	SAME_REAL(pool_margin);
	SAME_REAL(snapshot_interval); SAME_REAL(checkpoint_interval); SAME_REAL(progress_interval);
	SAME_INT(inject_blowup_step);
	SAME_INT(inject_nan_step);
	SAME_INT(inject_escape_step);
	CHECK(a->seed == b->seed, "%s: seed %lu != %lu", label, a->seed, b->seed);
	SAME_REAL(perturb_over_dx);
	SAME_REAL(catalyst_interval); SAME_INT(catalyst_on_error); SAME_INT(n_pipelines);
	for (int k = 0; k < a->n_pipelines && k < b->n_pipelines; k++) {
		CHECK(strcmp(a->pipelines[k].name, b->pipelines[k].name) == 0 &&
			      strcmp(a->pipelines[k].script_path, b->pipelines[k].script_path) == 0,
		      "%s: pipeline %d '%s' %s != '%s' %s", label, k, a->pipelines[k].name,
		      a->pipelines[k].script_path, b->pipelines[k].name, b->pipelines[k].script_path);
		SAME_REAL(pipelines[k].interval);
	}
#undef SAME_REAL
#undef SAME_INT
}

/* config_write c, read it back into a fresh config, finish it and compare. */
static void round_trip(const char *label, const struct config *c)
{
	char path[256], text[16384];
	struct config back;
	FILE *f;
	size_t n;

	snprintf(path, sizeof path, "%s/written.ini", dir);
	f = fopen(path, "w");
	if (!f) {
		perror(path);
		exit(1);
	}
	config_write(c, f);
	fclose(f);
	config_defaults(&back);
	CHECK(config_load(&back, path, &to_stderr) == MPS_OK, "%s: written file reads back", label);
	CHECK(config_finish(&back, &to_stderr) == MPS_OK, "%s: written file finishes", label);
	check_same(label, c, &back);
	for (int i = 0; i < MPS_CONFIG_NKEYS; i++)
		if (i != config_key_index("flow.re")) /* written as a comment: derived from u */
			CHECK(back.origin[i] > 0, "%s: key %d read back from the file", label, i);
	f = fopen(path, "r");
	n = f ? fread(text, 1, sizeof text - 1, f) : 0;
	if (f)
		fclose(f);
	text[n] = '\0';
	CHECK(strstr(text, "\n[case]\n") && strstr(text, "\n[debug]\n") &&
		      strstr(text, "[geometry]") < strstr(text, "[flow]"),
	      "%s: sections in order", label);
}

static const char good_case[] =
	"; every key set, none to its default\n"
	"[case]\n"
	"name = channel-1\n"
	"\n"
	"[geometry]\n"
	"d = 0.05            ; inline comment\n"
	"d_over_dx = 20\n"
	"length = 1.0\n"
	"height = 0.6\n"
	"centre_x = 0.3\n"
	"centre_y = 0.30000000000000004\n"
	"x_boundary = periodic\n"
	"y_boundary = noslip_wall\n"
	"wall_layers = 4\n"
	"body = square\n"
	"body_surface = half_out\n"
	"[flow]\n"
	"u = 0.001\n"
	"nu = 1.5e-6\n"
	"rho = 998.2071\n"
	"body_force_x = -2.5e-4\n"
	"ramp_time = 0\n"
	"initial = taylor_green\n"
	"noslip = zero\n"
	"[shedding]\n"
	"kick_time = 7.5\n"
	"kick_velocity_over_u = 0.1\n"
	"[resolution]\n"
	"levels = 1\n"
	"zone1_x0_over_d = -3\n"
	"zone1_x1_over_d = 8\n"
	"zone1_y0_over_d = -4\n"
	"zone1_y1_over_d = 4\n"
	"zone2_x0_over_d = -1.2\n"
	"zone2_x1_over_d = 2.5\n"
	"zone2_y0_over_d = -1.1\n"
	"zone2_y1_over_d = 1.3\n"
	"zone3_x0_over_d = -0.8\n"
	"zone3_x1_over_d = 1.5\n"
	"zone3_y0_over_d = -0.7\n"
	"zone3_y1_over_d = 0.9\n"
	"transition_over_dx = 5\n"
	"ppe_max_iter = 7\n"
	"ppe_tol = 1e-7\n"
	"[means]\n"
	"start = 40\n"
	"grid_dx = 0.01\n"
	"x_min = 0.1\n"
	"x_max = 0.9\n"
	"y_min = 0.05\n"
	"y_max = 0.55\n"
	"radius_over_dx = 3\n"
	"every = 2\n"
	"[time]\n"
	"t_end = 100\n"
	"cfl = 0.25\n"
	"dt = 1e-3\n"
	"cfl_developed = 0\n"
	"cfl_developed_from = 40\n"
	"[mps]\n"
	"re_n_over_dx = 2.4\n"
	"re_g_over_dx = 2.6\n"
	"re_l_over_dx = 3.5\n"
	"gamma = 0.01\n"
	"source_cfl = 0.3\n"
	"collision_over_dx = 0\n"
	"restitution = 1\n"
	"outlet_band_over_dx = 5\n"
	"p_out = -12.5\n"
	"outlet_velocity = full\n"
	"wall_divergence = no\n"
	"divergence = corrected\n"
	"gradient = corrected_minimum\n"
	"shift_coefficient = 2.5\n"
	"shift_max_over_dx = 0.2\n"
	"ppe_laplacian = projection\n"
	"ppe_source = higher_order\n"
	"ppe_ecs = on\n"
	"[solver]\n"
	"ppe_solver = cholmod\n"
	"ppe_tol = 1e-10\n"
	"ppe_max_iter = 200\n"
	"reorder_interval = 7\n"
	"eps_rel = 1e-6\n"
	"[limits]\n"
	"max_velocity_over_u = 50\n"
	"min_density_ratio = 0.5\n"
	"ppe_fail_steps = 3\n"
	"pool_margin = 8.5\n"
	"[output]\n"
	"snapshot_interval = 0\n"
	"checkpoint_interval = 12.5\n"
	"progress_interval = 0.5\n"
	"[debug]\n"
	"inject_blowup_step = 1000\n"
	"inject_nan_step = 1001\n"
	"inject_escape_step = 1002\n"
	"seed = 4294967295\n"
	"perturb_over_dx = 0.2\n"
	"[catalyst]\n"
	"interval = 50\n"
	"on_error = stop\n"
	"[catalyst.vort-1]\n"
	"script = pipe.py\n"
	"interval = 25\n"
	"; a repeated section is allowed, a repeated key is not\n"
	"[geometry]\n";

static void test_good_case(void)
{
	char path[256], *text;
	size_t len;
	struct config c;
	FILE *f;

	write_case("pipe.py", "# a pipeline script\n", path, sizeof path);
	write_case("good.ini", good_case, path, sizeof path);
	config_defaults(&c);
	CHECK(config_load(&c, path, &to_stderr) == MPS_OK, "good case loads");
	CHECK(config_finish(&c, &to_stderr) == MPS_OK, "good case finishes");
	CHECK(strcmp(c.name, "channel-1") == 0, "name '%s'", c.name);
	CHECK(same(c.d, 0.05) && same(c.d_over_dx, 20) && same(c.length, 1.0) &&
		      same(c.height, 0.6) && same(c.centre_x, 0.3) &&
		      same(c.centre_y, 0.30000000000000004),
	      "geometry reals");
	CHECK(c.x_boundary == MPS_X_PERIODIC && c.y_boundary == MPS_Y_NOSLIP &&
		      c.wall_layers == 4,
	      "geometry words and layers");
	CHECK(same(c.u, 0.001) && same(c.nu, 1.5e-6) && same(c.rho, 998.2071) &&
		      same(c.body_force_x, -2.5e-4) && same(c.ramp_time, 0),
	      "flow reals");
	CHECK(c.initial == MPS_INIT_TAYLOR_GREEN && c.noslip == MPS_NOSLIP_ZERO, "flow words");
	CHECK(c.body == MPS_BODY_SQUARE && c.body_surface == MPS_SURFACE_HALF_OUT &&
		      close_to(c.re, 0.001 * 0.05 / 1.5e-6),
	      "body, body_surface, derived re");
	CHECK(same(c.kick_time, 7.5) && same(c.kick_velocity_over_u, 0.1), "shedding");
	CHECK(c.resolution_levels == 1 && same(c.zone_over_d[0][0], -3) &&
		      same(c.zone_over_d[0][3], 4) && same(c.zone_over_d[1][1], 2.5) &&
		      same(c.zone_over_d[1][2], -1.1) && same(c.zone_over_d[2][0], -0.8) &&
		      same(c.zone_over_d[2][3], 0.9) && same(c.transition_over_dx, 5) &&
		      c.ppe_corrections == 7 && same(c.ppe_correction_tol, 1e-7),
	      "resolution");
	CHECK(same(c.means_start, 40) && same(c.means_dx, 0.01) && same(c.means_x_min, 0.1) &&
		      same(c.means_x_max, 0.9) && same(c.means_y_min, 0.05) &&
		      same(c.means_y_max, 0.55) && same(c.means_radius_over_dx, 3) &&
		      c.means_every == 2,
	      "means");
	CHECK(same(c.t_end, 100) && same(c.cfl, 0.25) && same(c.dt, 1e-3) && same(c.cfl_developed, 0) &&
	      same(c.cfl_developed_from, 40), "time");
	CHECK(same(c.re_n_over_dx, 2.4) && same(c.re_g_over_dx, 2.6) &&
		      same(c.re_l_over_dx, 3.5) && same(c.gamma_mix, 0.01) && same(c.source_cfl, 0.3) &&
		      same(c.collision_over_dx, 0) && same(c.restitution, 1) &&
		      same(c.outlet_band_over_dx, 5) && same(c.p_out, -12.5),
	      "mps reals");
	CHECK(c.outlet_velocity == MPS_OUTLET_FULL && c.wall_divergence == 0, "mps word, bool");
	CHECK(c.divergence == MPS_DIV_CORRECTED && c.gradient == MPS_GRAD_CORRECTED_MINIMUM &&
		      same(c.shift_coefficient, 2.5) &&
		      same(c.shift_max_over_dx, 0.2),
	      "mps divergence and shifting");
	CHECK(c.ppe_laplacian == MPS_LAP_PROJECTION && c.ppe_source == MPS_SRC_HIGHER_ORDER &&
		      c.ppe_ecs == 1,
	      "mps PPE remedies");
	CHECK(c.ppe_solver == MPS_PPE_CHOLMOD && same(c.ppe_tol, 1e-10) && c.ppe_max_iter == 200 &&
		      c.reorder_interval == 7 && same(c.eps_rel, 1e-6),
	      "solver");
	CHECK(same(c.max_velocity_over_u, 50) && same(c.min_density_ratio, 0.5) &&
		      c.ppe_fail_steps == 3 && same(c.pool_margin, 8.5),
	      "limits");
	CHECK(same(c.snapshot_interval, 0) && same(c.checkpoint_interval, 12.5) &&
		      same(c.progress_interval, 0.5),
	      "output");
	CHECK(c.inject_blowup_step == 1000 && c.inject_nan_step == 1001 &&
	      c.inject_escape_step == 1002 && c.seed == 4294967295UL &&
		      same(c.perturb_over_dx, 0.2),
	      "debug");
	CHECK(same(c.catalyst_interval, 50) && c.catalyst_on_error == MPS_CATALYST_STOP &&
		      c.n_pipelines == 1 && strcmp(c.pipelines[0].name, "vort-1") == 0 &&
		      same(c.pipelines[0].interval, 25) && c.pipelines[0].script_path[0] == '/' &&
		      strstr(c.pipelines[0].script_path, "/pipe.py"),
	      "catalyst: the pipeline, its script resolved from the case file's folder: %s",
	      c.pipelines[0].script_path);
	CHECK(c.origin[0] == 3 && c.origin[1] == 6, "origins are the lines (%d, %d)", c.origin[0],
	      c.origin[1]);
	round_trip("round trip, every key set", &c);
	f = open_memstream(&text, &len);
	config_write(&c, f);
	fclose(f);
	CHECK(strstr(text, " ; default") == NULL, "no '; default' mark when every key is set");
	free(text);

	/* An override replaces a file value and is marked as such. */
	CHECK(config_set(&c, " time.dt = 2e-3 ", 1, &to_stderr) == MPS_OK, "--set after the file");
	CHECK(same(c.dt, 2e-3), "--set value %g", c.dt);
	CHECK(config_finish(&c, &to_stderr) == MPS_OK, "finish after --set");
	round_trip("round trip after --set", &c);
}

static void test_defaults(void)
{
	const double D = 0.1, U = 0.0004;
	char path[256], *text;
	size_t len;
	struct config c;
	FILE *f;

	config_defaults(&c);
	CHECK(config_finish(&c, &to_stderr) == MPS_OK, "defaults finish");
	CHECK(same(c.d, 0.1) && same(c.d_over_dx, 25) && same(c.length, 2.5) &&
		      same(c.height, 1.2) && same(c.centre_x, 0.7) && same(c.centre_y, 0.6),
	      "default geometry: the paper's 25 D x 12 D, centre (7 D, 6 D)");
	CHECK(c.x_boundary == MPS_X_INFLOW_OUTFLOW && c.y_boundary == MPS_Y_SLIP &&
		      c.wall_layers == 3,
	      "default boundaries");
	CHECK(same(c.u, 0.0004) && same(c.nu, 1e-6) && same(c.rho, 1000) &&
		      same(c.body_force_x, 0) && c.initial == MPS_INIT_REST &&
		      c.noslip == MPS_NOSLIP_MIRROR,
	      "default flow");
	CHECK(close_to(c.ramp_time, 2 * D / U) && close_to(c.t_end, 50 * D / U) &&
		      close_to(c.snapshot_interval, 10 * D / U) &&
		      close_to(c.checkpoint_interval, 20 * D / U),
	      "derived times: ramp %g, t_end %g, snapshots %g, checkpoints %g", c.ramp_time,
	      c.t_end, c.snapshot_interval, c.checkpoint_interval);
	CHECK(same(c.cfl, 0.1) && same(c.dt, 0) && same(c.cfl_developed, 0), "default time step");
	CHECK(same(c.re_n_over_dx, 2.1) && same(c.re_g_over_dx, 2.1) &&
		      same(c.re_l_over_dx, 3.1) && same(c.gamma_mix, 0.001) && same(c.source_cfl, 0) &&
		      same(c.collision_over_dx, 0.5) && same(c.restitution, 0.2) &&
		      close_to(c.outlet_band_over_dx, 4.1) && same(c.p_out, 0) &&
		      c.outlet_velocity == MPS_OUTLET_FROZEN && c.wall_divergence == 1 &&
		      c.divergence == MPS_DIV_PLAIN && same(c.shift_coefficient, 0) &&
		      same(c.shift_max_over_dx, 0.1) && c.ppe_laplacian == MPS_LAP_STANDARD &&
		      c.ppe_source == MPS_SRC_DIVERGENCE && c.ppe_ecs == 0,
	      "default mps");
	CHECK(c.ppe_solver == MPS_PPE_CG_AMG && same(c.ppe_tol, 1e-8) && c.ppe_max_iter == 5000 &&
		      same(c.eps_rel, 0),
	      "default solver");
	CHECK(same(c.max_velocity_over_u, 20) && same(c.min_density_ratio, 0.3) &&
		      c.ppe_fail_steps == 10 && same(c.pool_margin, 4),
	      "default limits");
	CHECK(same(c.progress_interval, 5) && c.inject_blowup_step == 0 && c.inject_nan_step == 0 &&
	      c.inject_escape_step == 0 && c.seed == 1 &&
		      same(c.perturb_over_dx, 0),
	      "default output and debug");
	for (int i = 0; i < MPS_CONFIG_NKEYS; i++)
		CHECK(c.origin[i] == 0, "key %d kept its default", i);

	f = open_memstream(&text, &len);
	config_write(&c, f);
	fclose(f);
	CHECK(strstr(text, "\nrho = 1000 ; default\n") != NULL, "'; default' marks: %s", text);
	CHECK(strstr(text, "\nramp_time = 500 ; default: 2 D/U") != NULL, "derived default marked");
	free(text);
	round_trip("round trip, defaults", &c);

	/* The derived name is the file's base name; derived times follow this file's D and U. */
	write_case("cyl-25.ini", "[geometry]\nd = 0.2\n[flow]\nu = 0.01\n", path, sizeof path);
	config_defaults(&c);
	CHECK(config_load(&c, path, &to_stderr) == MPS_OK && config_finish(&c, &to_stderr) == MPS_OK,
	      "small case loads");
	CHECK(strcmp(c.name, "cyl-25") == 0, "name from the file: '%s'", c.name);
	CHECK(close_to(c.ramp_time, 2 * 0.2 / 0.01) && close_to(c.t_end, 50 * 0.2 / 0.01),
	      "derived from the file's D and U: %g %g", c.ramp_time, c.t_end);

	/* U = 0 with a fixed step: the intervals follow t_end. */
	write_case("still.ini", "[flow]\nu = 0\n[time]\ndt = 0.01\nt_end = 10\n", path,
		   sizeof path);
	config_defaults(&c);
	CHECK(config_load(&c, path, &to_stderr) == MPS_OK && config_finish(&c, &to_stderr) == MPS_OK,
	      "U = 0 with dt and t_end loads");
	CHECK(same(c.ramp_time, 0) && close_to(c.snapshot_interval, 2) &&
		      close_to(c.checkpoint_interval, 4),
	      "U = 0 derived: %g %g %g", c.ramp_time, c.snapshot_interval, c.checkpoint_interval);
}

static void test_print_keys(void)
{
	char *text;
	size_t len;
	int lines = 0;
	FILE *f = open_memstream(&text, &len);

	config_print_keys(f);
	fclose(f);
	for (const char *s = text; (s = strchr(s, '\n')); s++)
		lines++;
	CHECK(lines == MPS_CONFIG_NKEYS + 3,
	      "config_print_keys: header + %d keys + 2 of [catalyst.NAME], got %d lines",
	      MPS_CONFIG_NKEYS, lines);
	CHECK(strstr(text, "\ncatalyst.NAME.script ") && strstr(text, "\ncatalyst.NAME.interval "),
	      "config_print_keys lists the [catalyst.NAME] keys");
	CHECK(strstr(text, "\ngeometry.d_over_dx ") && strstr(text, "\nmps.gamma ") &&
		      strstr(text, "\ndebug.perturb_over_dx "),
	      "config_print_keys names section.key");
	free(text);
}

static void test_errors(void)
{
	char path[256];
	struct capture cap;
	struct config c;
	enum mps_status st;

	expect_load_error("unknown key", "[geometry]\nd = 0.1\nfoo = 1\n", 3, "'geometry.foo'",
			  "unknown key");
	expect_load_error("unknown section", "[case]\nname = x\n\n[bogus]\nd = 1\n", 4, "[bogus]",
			  "unknown section");
	expect_load_error("key outside a section", "d = 0.1\n", 1, "'d'", "outside");
	expect_load_error("pipeline: unknown key", "[catalyst.v]\nscript = a.py\nevery = 2\n", 3,
			  "'catalyst.v.every'", "allowed in [catalyst.v]: script, interval");
	expect_load_error("pipeline: duplicate section",
			  "[catalyst.v]\nscript = a.py\n[flow]\nu = 1\n[catalyst.v]\n", 5,
			  "[catalyst.v]", "first at line 1");
	expect_load_error("pipeline: duplicate key", "[catalyst.v]\ninterval = 1\ninterval = 2\n",
			  3, "'catalyst.v.interval'", "first set at line 2");
	expect_load_error("pipeline: interval 0", "[catalyst.v]\ninterval = 0\n", 2,
			  "'catalyst.v.interval'", "out of range (allowed: > 0 s)");
	expect_load_error("pipeline: bad name", "[catalyst.a:b]\nscript = a.py\n", 1,
			  "[catalyst.a:b]", "[catalyst.NAME]");
	expect_load_error("catalyst: bad on_error", "[catalyst]\non_error = retry\n", 2,
			  "'catalyst.on_error'", "continue | stop");
	expect_finish_error("pipeline: no script", "[flow]\nu = 1\n\n[catalyst.v]\ninterval = 3\n",
			    4, "[catalyst.v]", "has no script");
	expect_finish_error("pipeline: unreadable script", "[catalyst.v]\nscript = nope.py\n", 2,
			    "'catalyst.v.script'", "No such file");
	expect_set_error("pipeline: --set interval", "catalyst.v.interval=-1", 3,
			 "'catalyst.v.interval'", "out of range");
	expect_set_error("pipeline: --set bad name", "catalyst.a/b.script=x.py", 1,
			 "'catalyst.a/b.script'", "bad pipeline name");
	{
		struct config cc;

		config_defaults(&cc);
		CHECK(config_add_pipeline(&cc, "dir/vorticity.py", 1, &to_stderr) == MPS_OK &&
			      cc.n_pipelines == 1 && strcmp(cc.pipelines[0].name, "vorticity") == 0,
		      "--catalyst: the pipeline is named after its script");
		CHECK(config_set(&cc, "catalyst.vorticity.interval=7", 1, &to_stderr) == MPS_OK &&
			      same(cc.pipelines[0].interval, 7),
		      "--set catalyst.NAME.interval sets a --catalyst pipeline's interval");
		CHECK(config_add_pipeline(&cc, "other/vorticity.py", 2, capture_open(&cap)) ==
			      MPS_ERR_INPUT,
		      "--catalyst: a second pipeline of the same name is refused");
		check_message("--catalyst twice", capture_close(&cap), "--catalyst:2: ",
			      "'vorticity' is already given", (const char *)NULL);
		free(cap.text);
	}
	expect_load_error("duplicate key in a repeated section",
			  "[geometry]\nd = 0.1\n[flow]\nu = 1\n[geometry]\nd = 0.2\n", 6,
			  "'geometry.d'", "first set at line 2");
	expect_load_error("malformed number", "[geometry]\nd = 0.1abc\n", 2, "'geometry.d'",
			  "malformed number");
	expect_load_error("nan", "[flow]\n\nnu = nan\n", 3, "'flow.nu'", "malformed number");
	expect_load_error("inf", "[flow]\nnu = inf\n", 2, "'flow.nu'", "malformed number");
	expect_load_error("hex", "[flow]\nrho = 0x10\n", 2, "'flow.rho'", "malformed number");
	expect_load_error("empty value", "[flow]\nrho =\n", 2, "'flow.rho'", "empty");
	expect_load_error("integer 2.5", "[geometry]\n; layers\nwall_layers = 2.5\n", 3,
			  "'geometry.wall_layers'", "not an integer");
	expect_load_error("integer junk", "[solver]\nppe_max_iter = 10x\n", 2,
			  "'solver.ppe_max_iter'", "malformed number");
	expect_load_error("bad word", "[geometry]\ny_boundary = sticky\n", 2,
			  "'geometry.y_boundary'", "slip_wall | noslip_wall | periodic");
	expect_load_error("bad bool", "[mps]\nwall_divergence = maybe\n", 2,
			  "'mps.wall_divergence'", "not a bool");
	expect_load_error("bad laplacian", "[mps]\n\nppe_laplacian = exact\n", 3,
			  "'mps.ppe_laplacian'",
			  "standard | div_grad | higher_order | projection");
	expect_load_error("bad source", "[mps]\nppe_source = hs\n", 2, "'mps.ppe_source'",
			  "divergence | higher_order");
	expect_load_error("bad ecs", "[mps]\nppe_ecs = 2\n", 2, "'mps.ppe_ecs'", "not a bool");
	expect_load_error("out of range", "[time]\ncfl = 1.5\n", 2, "'time.cfl'",
			  "out of range (allowed: (0, 1])");
	expect_load_error("integer out of range", "[geometry]\nwall_layers = 7\n", 2,
			  "'geometry.wall_layers'", "[2, 6]");
	expect_load_error("negative seed", "[debug]\nseed = -1\n", 2, "'debug.seed'",
			  "out of range");
	expect_finish_error("non-integer D/dx", "[geometry]\nd_over_dx = 25.5\n", 2,
			    "geometry.d_over_dx", "whole number");
	expect_finish_error("zones: non-integer D/dx at the body",
			    "[geometry]\nd_over_dx = 6.3\n[resolution]\nlevels = 2\n", 2,
			    "geometry.d_over_dx", "D/dx = 25.2");
	expect_load_error("syntax: no ]", "[geometry]\nd = 0.1\n[flow\n", 3, "[flow",
			  "syntax error");
	expect_load_error("syntax: no =", "[geometry]\nd 0.1\n", 2, "d 0.1", "syntax error");
	expect_load_error("indented line", "[geometry]\nd = 0.1\n  length = 3\n", 3, "length",
			  "indented");
	{
		char text[400];

		snprintf(text, sizeof text, "[case]\nname = %0250d\n", 0);
		expect_load_error("overlong line", text, 2, "longer than", NULL);
	}

	expect_finish_error("centre at the inlet", "[geometry]\nd = 0.1\ncentre_x = 0.05\n", 3,
			    "geometry.centre_x", "inlet");
	expect_finish_error("centre at a wall", "[geometry]\n\n\ncentre_y = 1.18\n", 4,
			    "geometry.centre_y", "wall at y = height");
	expect_finish_error("centre outside", "[geometry]\ncentre_x = 3\n", 2, "geometry.centre_x",
			    "outside the domain");
	expect_finish_error("periodic too short",
			    "[geometry]\nx_boundary = periodic\nlength = 0.02\ncentre_x = 0.01\n",
			    3, "geometry.length", "periodic");
	expect_finish_error("re_n > re_l", "[mps]\nre_n_over_dx = 3.5\n", 2, "mps.re_n_over_dx",
			    "re_l_over_dx");
	expect_finish_error("u = 0 without dt", "[flow]\nu = 0\n", 2, "flow.u", "time.dt");
	expect_finish_error("source_cfl without U",
			    "[flow]\nu = 0\n[time]\ndt = 0.1\nt_end = 1\n[mps]\nsource_cfl = 0.2\n", 7,
			    "mps.source_cfl", "U > 0");
	expect_finish_error("u = 0 without t_end", "[flow]\nu = 0\n[time]\ndt = 0.1\n", 2,
			    "time.t_end", "flow.u");

	/* D/dx changed in memory after parsing: config_finish still refuses it. */
	config_defaults(&c);
	c.d_over_dx = 25.5;
	st = config_finish(&c, capture_open(&cap));
	capture_close(&cap);
	CHECK(st == MPS_ERR_INPUT, "finish: non-integer D/dx, status %d", (int)st);
	check_message("finish: non-integer D/dx", cap.text, "(defaults): geometry: ",
		      "geometry.d_over_dx", "whole number",
		      (const char *)NULL);
	free(cap.text);

	expect_set_error("--set without =", "geometry.d", 2, "'geometry.d'", "malformed");
	expect_set_error("--set without .", "d=0.1", 1, "'d=0.1'", "malformed");
	expect_set_error("--set unknown key", "geometry.foo=1", 3, "'geometry.foo'",
			 "unknown key");
	expect_set_error("--set unknown section", "bogus.d=1", 1, "'bogus.d'",
			 "unknown section");
	expect_set_error("--set bad value", "time.cfl=0", 4, "'time.cfl'", "(0, 1]");

	config_defaults(&c);
	CHECK(config_set(&c, "time.dt=1", 1, &to_stderr) == MPS_OK, "--set time.dt");
	st = config_set(&c, "time.dt = 2", 2, capture_open(&cap));
	capture_close(&cap);
	CHECK(st == MPS_ERR_INPUT, "--set twice, status %d", (int)st);
	check_message("--set twice", cap.text, "--set:2: ", "'time.dt'", "--set:1",
		      (const char *)NULL);
	free(cap.text);

	snprintf(path, sizeof path, "%s/missing.ini", dir);
	config_defaults(&c);
	st = config_load(&c, path, capture_open(&cap));
	capture_close(&cap);
	CHECK(st == MPS_ERR_INPUT, "missing file, status %d", (int)st);
	check_message("missing file", cap.text, path, ": cannot open: ", "No such file",
		      (const char *)NULL);
	free(cap.text);
}

/* splitmix64: a fixed sequence of 64-bit patterns */
static uint64_t next_bits(uint64_t *state)
{
	uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
	return z ^ (z >> 31);
}

/* Significant digits of a %g text: the digits of its mantissa less leading zeros. */
static int significant_digits(const char *s)
{
	int n = 0, lead = 1;
	for (; *s && *s != 'e'; s++) {
		if (*s < '0' || *s > '9')
			continue;
		if (*s == '0' && lead)
			continue;
		lead = 0;
		n++;
	}
	return n ? n : 1;
}

static void test_real_text(void)
{
	/* the shortest round-trip texts of Python's repr (in %g spelling) */
	static const struct { double v; const char *text; } known[] = {
		{ 0.1, "0.1" },
		{ 1e-6, "1e-06" },
		{ 100.00000000000003, "100.00000000000003" },
		{ 1.0 / 3.0, "0.3333333333333333" },
		{ 0.30000000000000004, "0.30000000000000004" },
		{ 0.0019999999999999996, "0.0019999999999999996" },
		{ -2.5e-4, "-0.00025" },
		{ 0.0, "0" },
		{ -0.0, "-0" },
		{ 1000.0, "1000" },          /* not 1e+03 */
		{ 1.5e16, "15000000000000000" },
		{ 1e17, "1e+17" },
		{ 9007199254740993.0, "9007199254740992" }, /* 2^53 + 1 rounds to 2^53 */
		{ DBL_MAX, "1.7976931348623157e+308" },
		{ DBL_MIN, "2.2250738585072014e-308" },
		{ 2.2250738585072009e-308, "2.225073858507201e-308" }, /* largest denormal */
		{ 1e-320, "1e-320" },
		{ 4.9406564584124654e-324, "5e-324" }, /* smallest denormal */
	};
	char text[64];

	for (size_t i = 0; i < sizeof known / sizeof known[0]; i++) {
		const double v = known[i].v, back = (real_text_shortest(v, text, sizeof text),
						     strtod(text, NULL));
		CHECK(strcmp(text, known[i].text) == 0, "shortest form of %.17g: '%s', want '%s'", v,
		      text, known[i].text);
		CHECK(memcmp(&back, &v, sizeof v) == 0, "'%s' reads back as %.17g", text, v);
	}
	real_text_shortest(-0.0, text, sizeof text);
	CHECK(signbit(strtod(text, NULL)), "negative zero keeps its sign: '%s'", text);

	/* Any double: strtod reads the text back bit for bit, in at most 17 digits, and one
	 * digit less (the correctly rounded %g of it) does not read back. */
	uint64_t state = 19;
	int bad_trip = 0, bad_short = 0, bad_plain = 0;
	for (int i = 0; i < 40000; i++) {
		uint64_t bits = next_bits(&state);
		double v, back;
		if (i % 4 == 1) /* also magnitudes from 1 to 1e17, where no exponent is written */
			v = ldexp((double)(bits >> 11), -53) * pow(10.0, (double)(bits % 17)) + 1.0;
		else if (i % 4 == 2) /* and short decimals, as case files hold */
			v = (double)(bits % 100000) / pow(10.0, (double)(bits >> 60));
		else
			memcpy(&v, &bits, sizeof v);
		if (!isfinite(v))
			continue;
		real_text_shortest(v, text, sizeof text);
		back = strtod(text, NULL);
		const int digits = significant_digits(text);
		bad_trip += memcmp(&back, &v, sizeof v) != 0;
		if (!strchr(text, 'e') && fabs(v) >= 1 && fabs(v) < 1e17) {
			/* every digit of the integer part is written: the shortest %g has fewer */
		} else if (digits > 1) {
			char shorter[400];
			snprintf(shorter, sizeof shorter, "%.*g", digits - 1, v);
			back = strtod(shorter, NULL);
			bad_short += digits > 17 || memcmp(&back, &v, sizeof v) == 0;
		}
		bad_plain += fabs(v) >= 1 && fabs(v) < 1e17 && strchr(text, 'e') != NULL;
	}
	CHECK(bad_trip == 0, "%d of 40000 texts do not read back", bad_trip);
	CHECK(bad_short == 0, "%d of 40000 texts are not the shortest", bad_short);
	CHECK(bad_plain == 0, "%d texts of magnitude 1 to 1e17 carry an exponent", bad_plain);

	/* Snapping: lattice lines as boundary.c computes them, c + (k + o) dx, within 4 ulps
	 * of the domain size (2.5 m) of the decimal they stand for. */
	const double tol = 4.0 * DBL_EPSILON * 2.5;
	const double front = 0.7 + (-70.0 + 0.0) * (0.1 / 10); /* D/dx = 10 piston front */
	CHECK(front != 0.0 && fabs(front) < 1e-15, "the unsnapped front carries round-off: %g",
	      front);
	CHECK(real_text_snap(front, tol) == 0.0 && !signbit(real_text_snap(front, tol)),
	      "a front at 0 up to round-off snaps to +0: %g", real_text_snap(front, tol));
	CHECK(!signbit(real_text_snap(-0.0, tol)), "negative zero prints as 0");
	const double wall = 0.6 + (-151.0 + 0.5) * (0.1 / 25); /* D/dx = 25 W1 row below 0 */
	CHECK(real_text_snap(wall, tol) == -0.002, "W1 row %.17g snaps to -0.002", wall);
	const double column = 0.7 + (-69.0 + 0.0) * 0.01;
	CHECK(real_text_snap(column, tol) == 0.01, "first column %.17g snaps to 0.01", column);
	CHECK(real_text_snap(1.0 / 3.0, 0.0) == 1.0 / 3.0 && real_text_snap(0.1 + 0.2, 0.0) ==
		      0.1 + 0.2, "tolerance 0: no snapping");
	CHECK(real_text_snap(1e-12, tol) == 1e-12, "a real offset of 1e-12 m is kept");
	CHECK(isnan(real_text_snap((double)NAN, tol)) && isinf(real_text_snap((double)INFINITY,
									    tol)),
	      "non-finite values pass");
	int moved = 0;
	for (int i = 0; i < 10000; i++) {
		const double v = 5.0 * ((double)(next_bits(&state) >> 11) * 0x1.0p-53) - 2.5;
		moved += !(fabs(real_text_snap(v, tol) - v) <= tol);
	}
	CHECK(moved == 0, "%d of 10000 snapped values moved by more than the tolerance", moved);
}

/* The step counts of a run's schedule (one step, and the CFL schedule's two). */
static void test_steps(void)
{
	const struct stepping one = {.dt0 = 0.5, .dt1 = 0.5, .switch_step = LONG_MAX};
	const struct stepping unit = {.dt0 = 1.0, .dt1 = 1.0, .switch_step = LONG_MAX};
	const struct stepping two = {.dt0 = 1.0, .dt1 = 3.0, .switch_step = 10};
	CHECK(stepping_steps_to(&one, 10000) == 20000, "t_end / dt = 20000");
	CHECK(stepping_steps_to(&unit, 100.0000000001) == 100,
	      "1e-10 above a whole number: that number");
	CHECK(stepping_steps_to(&unit, 100.01) == 101, "a step begun is a step taken");
	CHECK(stepping_steps_to(&two, 10) == 10 && stepping_steps_to(&two, 10.5) == 11 &&
		      stepping_steps_to(&two, 16) == 12 && stepping_steps_to(&two, 16.01) == 13,
	      "two steps: 10 of 1 s to t = 10, then of 3 s");
	CHECK(stepping_time(&two, 10) == 10 && stepping_time(&two, 12) == 16 &&
		      stepping_dt(&two, 10) == 1 && stepping_dt(&two, 11) == 3 &&
		      stepping_nearest(&two, 16.9) == 12 && stepping_nearest(&two, 7.4) == 7,
	      "two steps: times, steps and the nearest step");
	const struct every e = stepping_every(&two, 6.0);
	CHECK(e.n0 == 6 && e.n1 == 2 && every_due(&e, 6) && !every_due(&e, 10) &&
		      every_due(&e, 12) && !every_due(&e, 13) && every_due(&e, 14),
	      "an interval of 6 s: every 6 steps, then every 2 counted from the switch");
	CHECK(config_every_steps(0.0, 0.5) == 0, "interval 0: no output");
	CHECK(config_every_steps(0.2, 0.5) == 1, "an interval below dt: every step");
	CHECK(config_every_steps(500.0, 0.5) == 1000 && config_every_steps(100.00000000000003,
									   0.5) == 200,
	      "the nearest whole number of steps");
}

int main(void)
{
	char path[300];

	to_stderr = report_to(stderr);
	if (!mkdtemp(dir)) {
		perror("mkdtemp");
		return 1;
	}
	test_good_case();
	test_defaults();
	test_print_keys();
	test_errors();
	test_real_text();
	test_steps();

	for (const char *const *f = (const char *const[]){ "good.ini", "written.ini", "error.ini",
							    "cyl-25.ini", "still.ini", "pipe.py", NULL };
	     *f; f++) {
		snprintf(path, sizeof path, "%s/%s", dir, *f);
		remove(path);
	}
	rmdir(dir);
	return unit_report();
}
