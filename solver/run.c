/* run.c - the run loop: outputs on a fixed step schedule (counted from step 0, so a
 * restarted run writes the same files at the same steps), checkpoints, SIGINT/SIGTERM,
 * progress and summary.json. */
#include "run.h"

#include <errno.h>
#include <math.h>
#include <omp.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "io/checkpoint.h"
#include "io/diagnostics.h"
#include "io/io.h"
#include "analysis/means.h"
#include "remap.h"
#include "physics/sim.h"
#include "analysis/summarize.h"
#include "io/summary.h"
#include "base/version.h"
#ifdef MPSFLOW_HAVE_CATALYST
#include "catalyst.h"
#endif

static volatile sig_atomic_t stop_signal;
static void on_signal(int sig) { stop_signal = sig; }

static double wall_now(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static enum mps_status mkdir_p(const char *path)
{
	char buf[4096];
	snprintf(buf, sizeof buf, "%s", path);
	for (char *c = buf + 1; *c; c++) {
		if (*c != '/')
			continue;
		*c = 0;
		if (mkdir(buf, 0777) != 0 && errno != EEXIST)
			goto fail;
		*c = '/';
	}
	if (mkdir(buf, 0777) != 0 && errno != EEXIST)
		goto fail;
	return MPS_OK;
fail:
	fprintf(stderr, "%s: cannot create folder: %s\n", buf, strerror(errno));
	return MPS_ERR_SYSTEM;
}

static long every(double interval, double dt)
{
	if (interval <= 0.0)
		return 0;
	long k = lround(interval / dt);
	return k < 1 ? 1 : k;
}

static long total_steps(const struct config *c, double dt)
{
	return (long)ceil(c->t_end / dt - 1e-9);
}

struct series {
	int64_t *steps;
	size_t n, cap;
};

static enum mps_status series_add(struct series *se, int64_t step)
{
	if (se->n == se->cap) {
		size_t cap = se->cap ? 2 * se->cap : 64;
		int64_t *b = realloc(se->steps, cap * sizeof *b);
		if (!b)
			return MPS_ERR_SYSTEM;
		se->steps = b, se->cap = cap;
	}
	se->steps[se->n++] = step;
	return MPS_OK;
}

static enum mps_status write_series(const char *dir, const struct series *se, double dt)
{
	char path[4096];
	snprintf(path, sizeof path, "%s/particles.hdf.series", dir);
	char (*names)[40] = malloc((se->n + 1) * sizeof *names);
	const char **ptr = malloc((se->n + 1) * sizeof *ptr);
	double *times = malloc((se->n + 1) * sizeof *times);
	enum mps_status rc = MPS_ERR_SYSTEM;
	if (names && ptr && times) {
		for (size_t k = 0; k < se->n; k++) {
			snprintf(names[k], sizeof names[k], "snapshots/s_%08lld.hdf",
				 (long long)se->steps[k]);
			ptr[k] = names[k];
			times[k] = (double)se->steps[k] * dt;
		}
		rc = io_write_series(path, ptr, times, se->n);
	}
	free(names), free(ptr), free(times);
	return rc;
}

static enum mps_status snapshot(const char *dir, const struct sim *s, struct series *se)
{
	char path[4096];
	snprintf(path, sizeof path, "%s/snapshots/s_%08ld.hdf", dir, s->counters.step);
	enum mps_status rc = io_write_snapshot(path, s->p, sim_time(s), s->counters.step);
	if (rc == MPS_OK)
		rc = series_add(se, s->counters.step);
	if (rc == MPS_OK)
		rc = write_series(dir, se, s->dom.dt);
	return rc;
}

/* A checkpoint with the time means in it, and the means files beside it. */
static enum mps_status save_state(const char *ckpt, const char *dir, const struct sim *s,
				  const struct series *se, const struct means *m, void *mstate)
{
	means_state_save(m, mstate);
	enum mps_status rc = checkpoint_write(ckpt, s, se->steps, se->n, mstate,
					      means_state_bytes(m));
	return rc == MPS_OK ? means_write(m, s, dir) : rc;
}

static const char *reason_of(enum mps_status rc)
{
	switch (rc) {
	case MPS_OK: return "completed";
	case MPS_ERR_SYSTEM: return "system error";
	case MPS_ERR_INPUT: return "invalid input";
	case MPS_ERR_NUMERICAL: return "numerical failure";
	case MPS_ERR_INTERRUPTED: return "interrupted";
	case MPS_ERR_CAPACITY: return "capacity exhausted";
	}
	return "unknown";
}

static void progress(const struct sim *s, long stop, double t_wall0, long step0, int tty,
		     int final)
{
	double el = wall_now() - t_wall0;
	double rate = el > 0.0 ? (double)(s->counters.step - step0) / el : 0.0;
	double eta = rate > 0.0 ? (double)(stop - s->counters.step) / rate : 0.0;
	double du = s->dom.cfg.d / s->dom.cfg.u;
	fprintf(stderr, "%st = %.4g s (%.3f D/U)  step %ld/%ld  %.1f steps/s  ETA %.0f s  "
			"PPE %d it  fluid %zu%s",
		tty ? "\r" : "", sim_time(s), sim_time(s) / du, s->counters.step, stop, rate, eta,
		s->diag.ppe_iterations, s->diag.n_fluid, tty && !final ? "   " : "\n");
	fflush(stderr);
}

static enum mps_status write_resolved_config(const char *dir, const struct config *cfg)
{
	char path[4096], *buf = NULL;
	size_t len = 0;
	FILE *m = open_memstream(&buf, &len);
	if (!m)
		return MPS_ERR_SYSTEM;
	config_write(cfg, m);
	fclose(m);
	snprintf(path, sizeof path, "%s/config.ini", dir);
	enum mps_status rc = io_write_text_atomic(path, buf, len);
	free(buf);
	return rc;
}

#ifdef MPSFLOW_HAVE_CATALYST
/* Start the case's pipelines (config.h struct config_pipeline), extracts in DIR/catalyst. */
static enum mps_status insitu_start(const char *dir, const struct sim *s, struct catalyst **cat,
				    FILE *err)
{
	const struct config *c = &s->dom.cfg;
	struct catalyst_spec specs[MPS_CONFIG_MAX_PIPELINES];
	char out[4096];

	for (int k = 0; k < c->n_pipelines; k++)
		specs[k] = (struct catalyst_spec){ .name = c->pipelines[k].name,
						   .script = c->pipelines[k].script_path,
						   .every = every(c->pipelines[k].interval, s->dom.dt) };
	const struct catalyst_case info = { .dx = s->dom.geo.dx, .d = c->d, .u_ref = c->u,
					    .centre_x = c->centre_x, .centre_y = c->centre_y,
					    .length = c->length, .height = c->height,
					    .body = c->body == MPS_BODY_SQUARE };
	snprintf(out, sizeof out, "%s/catalyst", dir);
	return catalyst_create(specs, (size_t)c->n_pipelines, out, s->p->capacity, &info, cat,
			       err);
}

/* The pipelines due at this step; a Python error stops the run if catalyst.on_error says. */
static enum mps_status insitu_step(struct catalyst *cat, struct sim *s, struct report *rep,
				   FILE *err)
{
	int failed = 0;
	enum mps_status rc = catalyst_execute(cat, s->counters.step, sim_time(s), s->p, &failed, err);
	if (rc == MPS_OK && failed && s->dom.cfg.catalyst_on_error == MPS_CATALYST_STOP) {
		rc = report_fail(rep, MPS_ERR_INPUT,
				 "a Catalyst pipeline failed at step %ld (catalyst.on_error = stop)",
				 s->counters.step);
		fprintf(err, "mpsflow: %s\n", rep->last);
	}
	return rc;
}

/* Cost of the in-situ pipelines, all of it, per call and per pipeline (docs/outputs.md),
 * added to DIR/summary.json; wall: s since Catalyst started. */
static void insitu_summary(const char *dir, const struct catalyst *cat, const struct config *c,
			   double wall)
{
	const struct catalyst_cost k = catalyst_cost(cat);
	char path[4096];
	struct summary summary, *j = &summary;
	snprintf(path, sizeof path, "%s/summary.json", dir);
	if (summary_load(j, path, NULL) != MPS_OK) {
		fprintf(stderr, "%s: could not read the summary back\n", path);
		return;
	}
	const double total = k.init_s + k.execute_s + k.finalize_s;
	summary_int(j, "catalyst_pipelines", c->n_pipelines);
	summary_num(j, "catalyst_seconds", total);
	summary_num(j, "catalyst_init_s", k.init_s);
	summary_num(j, "catalyst_execute_s", k.execute_s);
	summary_num(j, "catalyst_finalize_s", k.finalize_s);
	summary_int(j, "catalyst_calls", k.calls);
	summary_num(j, "catalyst_seconds_per_call", k.calls ? k.execute_s / (double)k.calls : 0.0);
	summary_num(j, "catalyst_fraction", wall > 0.0 ? total / wall : 0.0);
	summary_int(j, "catalyst_errors", k.errors);
	for (int p = 0; p < c->n_pipelines; p++) {
		const char *name = c->pipelines[p].name;
		char key[96];
		double sec, first;
		long calls;
		catalyst_pipeline_cost(cat, (size_t)p, &sec, &first, &calls);
		snprintf(key, sizeof key, "catalyst_%s_seconds", name);
		summary_num(j, key, sec);
		snprintf(key, sizeof key, "catalyst_%s_calls", name);
		summary_int(j, key, calls);
		snprintf(key, sizeof key, "catalyst_%s_seconds_per_call", name);
		summary_num(j, key, calls ? sec / (double)calls : 0.0);
		snprintf(key, sizeof key, "catalyst_%s_first_call_s", name);
		summary_num(j, key, first);
		snprintf(key, sizeof key, "catalyst_%s_later_seconds_per_call", name);
		summary_num(j, key, calls > 1 ? (sec - first) / (double)(calls - 1) : 0.0);
	}
	if (summary_write(j, path) != MPS_OK)
		fprintf(stderr, "%s: could not write the summary\n", path);
}
#endif

static void summarise(const char *dir, const struct sim *s, const struct run_options *o,
		      enum mps_status rc, const char *message, double wall, long steps_here,
		      double ppe_it_sum)
{
	const struct config *c = &s->dom.cfg;
	const double du = c->d / c->u;
	struct summary j;
	summary_init(&j);
	summary_str(&j, "case", c->name);
	summary_num(&j, "re", config_re(c));
	summary_num(&j, "d_over_dx", c->d_over_dx);
	summary_num(&j, "dt_s", s->dom.dt);
	summary_num(&j, "dt_over_d_u", s->dom.dt / du);
	summary_int(&j, "steps", s->counters.step);
	summary_num(&j, "t_end_s", sim_time(s));
	summary_num(&j, "t_end_over_d_u", sim_time(s) / du);
	summary_num(&j, "wall_s", wall);
	summary_int(&j, "threads", omp_get_max_threads());
	summary_str(&j, "commit", mpsflow_commit);
	summary_str(&j, "build_type", MPSFLOW_BUILD_TYPE);
	summary_str(&j, "command", o->command ? o->command : "");
	summary_int(&j, "exit_code", mps_exit_code(rc));
	summary_str(&j, "exit_reason", reason_of(rc));
	summary_str(&j, "message", rc == MPS_OK ? "" : message);
	summary_str(&j, "restarted_from", o->restart ? o->restart : "");
	summary_str(&j, "initialised_from", o->init_from ? o->init_from : "");
	summary_int(&j, "steps_this_run", steps_here);
	summary_num(&j, "steps_per_s", wall > 0.0 ? (double)steps_here / wall : 0.0);
	summary_int(&j, "particles_capacity", (long long)s->p->capacity);
	summary_int(&j, "fluid_final", (long long)s->diag.n_fluid);
	summary_int(&j, "inflow_column", (long long)s->dom.geo.n_col);
	summary_num(&j, "nd_dev_mean_final", s->diag.nd_dev_mean);
	summary_num(&j, "ppe_iterations_mean", steps_here ? ppe_it_sum / (double)steps_here : 0.0);
	summary_int(&j, "collisions_total", s->counters.collisions_total);
	summary_int(&j, "escapes_total", s->counters.escapes_total);
	char path[4096];
	snprintf(path, sizeof path, "%s/summary.json", dir);
	if (summary_write(&j, path) != MPS_OK)
		fprintf(stderr, "%s: could not write the summary\n", path);
}

enum mps_status run_case(const struct config *cfg, const struct run_options *o, FILE *err)
{
	struct sim *s = NULL;
	struct series se = {0};
	FILE *diag = NULL, *forces = NULL;
	struct means *means = NULL;
	void *mstate = NULL;
	size_t mbytes = 0;
#ifdef MPSFLOW_HAVE_CATALYST
	struct catalyst *cat = NULL;
#endif
	struct report create_rep = report_to(err), rep = report_to(NULL);
	enum mps_status rc = sim_create(cfg, &s, &create_rep);
	if (rc != MPS_OK)
		return rc;
	if ((rc = means_create(s, &means)) != MPS_OK)
		goto done;
	mbytes = means_state_bytes(means);
	if (!(mstate = malloc(mbytes ? mbytes : 1))) {
		rc = MPS_ERR_SYSTEM;
		goto done;
	}
	char dir[3000];
	if (o->out_dir) {
		snprintf(dir, sizeof dir, "%s", o->out_dir);
	} else if (o->restart) {
		snprintf(dir, sizeof dir, "%s", o->restart);
		char *slash = strrchr(dir, '/');
		if (slash)
			*slash = 0;
		else
			snprintf(dir, sizeof dir, ".");
	} else {
		snprintf(dir, sizeof dir, "runs/%s", cfg->name);
	}
	/* Everything that can be refused is checked before anything is written. */
	if (o->restart) {
		size_t n = 0;
		rc = checkpoint_read(o->restart, s, &se.steps, &n, mstate, mbytes, err);
		if (rc == MPS_OK)
			rc = means_state_load(means, mstate, mbytes);
		if (rc != MPS_OK)
			goto done;
		se.n = se.cap = n;
	} else if (o->init_from) {
		struct remap_counts rn;
		if ((rc = remap_from_checkpoint(s, o->init_from, &rn, err)) != MPS_OK)
			goto done;
		fprintf(err, "mpsflow: started from %s at t = %.6g s = %.4g D/U (step %ld): fluid "
			     "u, v, P from a linear fit at %zu particles, Shepard %zu, nearest %zu, "
			     "none %zu\n",
			o->init_from, sim_time(s), sim_time(s) * cfg->u / cfg->d, s->counters.step, rn.linear,
			rn.shepard, rn.nearest, rn.empty);
	}
	char path[4096];
	/* in-situ only (snapshot_interval = 0): no snapshots folder either */
	snprintf(path, sizeof path, "%s%s", dir,
		 every(cfg->snapshot_interval, s->dom.dt) ? "/snapshots" : "");
	if ((rc = mkdir_p(path)) != MPS_OK || (rc = write_resolved_config(dir, cfg)) != MPS_OK)
		goto done;
	snprintf(path, sizeof path, "%s/diagnostics.csv", dir);
	if ((rc = series_open(path, diagnostics_header, o->restart ? s->counters.step : -1, &diag)) != MPS_OK)
		goto done;
	snprintf(path, sizeof path, "%s/forces.csv", dir);
	if (cfg->body != MPS_BODY_NONE &&
	    (rc = series_open(path, forces_header, o->restart ? s->counters.step : -1, &forces)) != MPS_OK)
		goto done;
	const long snap_every = every(cfg->snapshot_interval, s->dom.dt);
	const long ckpt_every = every(cfg->checkpoint_interval, s->dom.dt);
	long stop = total_steps(cfg, s->dom.dt);
	if (o->max_steps >= 0 && s->counters.step + o->max_steps < stop)
		stop = s->counters.step + o->max_steps;
	if (!o->restart && snap_every && (rc = snapshot(dir, s, &se)) != MPS_OK)
		goto done;
	if (o->restart && (rc = write_series(dir, &se, s->dom.dt)) != MPS_OK)
		goto done;
	const double t_insitu0 = wall_now();
#ifdef MPSFLOW_HAVE_CATALYST
	if (cfg->n_pipelines && (rc = insitu_start(dir, s, &cat, err)) != MPS_OK)
		goto done;
#endif

	stop_signal = 0;
	struct sigaction sa = {0};
	sa.sa_handler = on_signal;
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	const int tty = isatty(STDERR_FILENO);
	const double t0 = wall_now();
	const long step0 = s->counters.step;
	double last_print = t0, ppe_sum = 0.0;
	char ckpt[4096];
	snprintf(ckpt, sizeof ckpt, "%s/checkpoint.bin", dir);
	int insitu_stop = 0; /* a pipeline failed with catalyst.on_error = stop */
#ifdef MPSFLOW_HAVE_CATALYST
	if (cat && !o->restart && (rc = insitu_step(cat, s, &rep, err)) != MPS_OK)
		insitu_stop = rc == MPS_ERR_INPUT;
#endif
	while (rc == MPS_OK && s->counters.step < stop) {
		rc = sim_step(s, &rep);
		if (rc != MPS_OK) {
			fprintf(err, "mpsflow: %s\n", rep.last);
			snprintf(path, sizeof path, "%s/fail_step_%08ld.hdf", dir, s->fail_step);
			if (io_write_snapshot(path, s->p, (double)s->fail_step * s->dom.dt, s->fail_step) ==
			    MPS_OK)
				fprintf(err, "mpsflow: state at failure written to %s; earlier "
					     "snapshots and checkpoints are kept\n", path);
			break;
		}
		ppe_sum += s->diag.ppe_iterations;
		means_sample(means, s);
		diagnostics_row(diag, s);
		if (forces)
			forces_row(forces, s->counters.step, sim_time(s), &s->force);
		if (snap_every && s->counters.step % snap_every == 0 && (rc = snapshot(dir, s, &se)) != MPS_OK)
			break;
#ifdef MPSFLOW_HAVE_CATALYST
		if (cat && (rc = insitu_step(cat, s, &rep, err)) != MPS_OK) {
			insitu_stop = rc == MPS_ERR_INPUT;
			break;
		}
#endif
		if (ckpt_every && s->counters.step % ckpt_every == 0) {
			fflush(diag);
			if (forces)
				fflush(forces);
			if ((rc = save_state(ckpt, dir, s, &se, means, mstate)) != MPS_OK)
				break;
		}
		double now = wall_now();
		if (!o->quiet && now - last_print >= (tty ? 0.5 : cfg->progress_interval)) {
			progress(s, stop, t0, step0, tty, 0);
			last_print = now;
		}
		if (stop_signal) {
			fflush(diag);
			if (forces)
				fflush(forces);
			if ((rc = save_state(ckpt, dir, s, &se, means, mstate)) == MPS_OK) {
				fprintf(err, "\nmpsflow: signal %d: checkpoint written to %s at step %ld\n",
					(int)stop_signal, ckpt, s->counters.step);
				rc = report_fail(&rep, MPS_ERR_INTERRUPTED,
						 "stopped by signal %d at step %ld", (int)stop_signal,
						 s->counters.step);
			}
			break;
		}
	}
	if (forces)
		fflush(forces);
	if (rc == MPS_OK) {
		fflush(diag);
		rc = save_state(ckpt, dir, s, &se, means, mstate);
	} else if (insitu_stop) { /* a stopped pipeline loses no solver output */
		fflush(diag);
		if (save_state(ckpt, dir, s, &se, means, mstate) == MPS_OK)
			fprintf(err, "mpsflow: checkpoint written to %s at step %ld\n", ckpt, s->counters.step);
	}
	if (!o->quiet)
		progress(s, stop, t0, step0, tty, 1);
	fflush(diag);
#ifdef MPSFLOW_HAVE_CATALYST
	if (cat)
		catalyst_finalize(cat);
#endif
	summarise(dir, s, o, rc, rep.last, wall_now() - t0, s->counters.step - step0, ppe_sum);
#ifdef MPSFLOW_HAVE_CATALYST
	if (cat)
		insitu_summary(dir, cat, cfg, wall_now() - t_insitu0);
#endif
	(void)t_insitu0;
	if (forces) {
		/* force statistics need a record of some length; a short one is left out */
		fclose(forces);
		forces = NULL;
		if (sim_time(s) >= 20.0 * cfg->d / cfg->u &&
		    summarize_run(dir, o->quiet ? NULL : stderr, err) != MPS_OK)
			fprintf(err, "mpsflow: the force statistics could not be computed (see above)\n");
	}
	signal(SIGINT, SIG_DFL);
	signal(SIGTERM, SIG_DFL);
done:
#ifdef MPSFLOW_HAVE_CATALYST
	catalyst_destroy(&cat);
#endif
	if (diag)
		fclose(diag);
	if (forces)
		fclose(forces);
	free(se.steps);
	free(mstate);
	means_destroy(&means);
	sim_destroy(&s);
	return rc;
}

enum mps_status run_check(const struct config *cfg, FILE *out, FILE *err)
{
	struct sim *s = NULL;
	struct report rep = report_to(err);
	enum mps_status rc = sim_create(cfg, &s, &rep);
	if (rc != MPS_OK)
		return rc;
	const struct geometry *g = &s->dom.geo;
	const double du = cfg->d / cfg->u, dx = g->dx;
	fprintf(out, "; resolved configuration\n");
	config_write(cfg, out);
	fprintf(out, "\n; lattice and snapped extents (m)\n");
	fprintf(out, ";   dx = %.9g m (D/dx = %g), lattice offset %.1f dx (body-aligned)\n", dx,
		cfg->d_over_dx, g->offset);
	if (cfg->x_boundary == MPS_X_INFLOW_OUTFLOW)
		fprintf(out, ";   piston front x = %.9g m (nominal 0), first fluid column x = %.9g, "
			     "outlet x_exit = %.9g, outlet band from x = %.9g\n",
			g->piston_front0, g->x_min, g->x_max, g->band_start);
	else
		fprintf(out, ";   periodic x: [%.9g, %.9g) m, %.0f columns\n", g->x_min, g->x_max,
			(g->x_max - g->x_min) / dx);
	if (cfg->y_boundary != MPS_Y_PERIODIC)
		fprintf(out, ";   wall W1 rows y = %.9g and %.9g m (nominal 0 and %.9g): channel "
			     "%.9g m = %.4f D, %zu fluid rows\n",
			g->y_wall_lo, g->y_wall_hi, cfg->height, g->y_wall_hi - g->y_wall_lo,
			(g->y_wall_hi - g->y_wall_lo) / cfg->d, g->n_col);
	else
		fprintf(out, ";   periodic y: [%.9g, %.9g) m, %zu rows\n", g->y_wall_lo, g->y_wall_hi,
			g->n_col);
	fprintf(out, "\n; particles\n;   fluid %zu, wall W1 %zu, dummy WD %zu, ghost pool %zu, "
		     "capacity %zu\n", g->n_fluid0, g->n_wall1, g->n_dummy, g->n_pool, s->p->capacity);
	fprintf(out, ";   n0 = %.6f (re_n), %.6f (re_g), %.6f (re_l); lambda_l = %.6f dx^2\n",
		s->dom.n0_n, s->dom.n0_g, s->dom.n0_l, s->dom.lambda_l / (dx * dx));
	fprintf(out, ";   memory estimate %.1f MB\n", (double)sim_memory_bytes(s) / 1e6);
	long steps = total_steps(cfg, s->dom.dt);
	fprintf(out, "\n; time\n;   dt from CFL %.6g s, viscous limit %.6g s, %s dt = %.9g s = "
		     "%.6g D/U\n",
		s->dom.dt_cfl, s->dom.dt_visc, cfg->dt > 0.0 ? "set" : "chosen", s->dom.dt, s->dom.dt / du);
	fprintf(out, ";   t_end = %.9g s = %.4g D/U: %ld steps; Re = %.6g\n", cfg->t_end,
		cfg->t_end / du, steps, config_re(cfg));
	long se = every(cfg->snapshot_interval, s->dom.dt), ce = every(cfg->checkpoint_interval, s->dom.dt);
	size_t active = s->p->capacity - g->n_pool;
	double snap_bytes = (double)active * 91.0 + 4096.0;
	long nsnap = se ? steps / se + 1 : 0;
	fprintf(out, "\n; outputs\n;   snapshots every %ld steps: %ld files, %.2f MB each, "
		     "%.1f MB per run\n",
		se, nsnap, snap_bytes / 1e6, snap_bytes * (double)nsnap / 1e6);
	fprintf(out, ";   checkpoints every %ld steps (and at the end), %.1f MB each\n", ce,
		(double)s->p->capacity * (9 * 8 + 8 + 3) / 1e6);
	fprintf(out, ";   diagnostics.csv: one row per step, about %.1f MB per run\n",
		(double)steps * 230.0 / 1e6);
	for (int k = 0; k < cfg->n_pipelines; k++) {
		const struct config_pipeline *pl = &cfg->pipelines[k];
		long pe = every(pl->interval, s->dom.dt);
		fprintf(out, ";   in-situ pipeline '%s' every %ld steps (%ld calls): %s\n", pl->name,
			pe, steps / pe + 1, pl->script_path);
	}
	sim_destroy(&s);
	return MPS_OK;
}
