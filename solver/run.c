/* run.c - the run loop: outputs on a fixed step schedule (counted from step 0, so a
 * restarted run writes the same files at the same steps), checkpoints, SIGINT/SIGTERM,
 * progress and summary.json.
 *
 * A run is three named parts over one struct run: run_start (the simulation, its means,
 * a restart or a remapped start, the in-situ pipelines and the output object: everything
 * that can be refused is checked before anything is written), run_loop (step, sample,
 * write, in situ, checkpoint, progress, signals) and run_finish (the last checkpoint, the
 * summary, the force statistics). Every write goes through the output object (io/output.h),
 * which checks it: a failed write stops the run with MPS_ERR_SYSTEM (exit 1), leaving the
 * last complete checkpoint and snapshot as they were. */
#include "run.h"

#include <math.h>
#include <omp.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "analysis/means.h"
#include "analysis/summarize.h"
#include "base/clock.h"
#include "base/version.h"
#include "catalyst.h"
#include "io/checkpoint.h"
#include "io/lock.h"
#include "io/output.h"
#include "io/summary.h"
#include "physics/sim.h"
#include "memory.h"
#include "remap.h"

static volatile sig_atomic_t stop_signal;
static void on_signal(int sig) { stop_signal = sig; }


/* The one place a simulation is created and advanced. A step's failure names the step and
 * the particle; it is reported once, with the program's name in front. */
static enum mps_status sim_start(const struct config *cfg, struct sim **s, struct report *r)
{
	return sim_create(cfg, s, r);
}

static enum mps_status sim_advance(struct sim *s, struct report *r)
{
	struct report step = report_to(NULL);
	enum mps_status rc = sim_step(s, &step);
	return rc == MPS_OK ? rc : report_fail(r, rc, "mpsflow: %s", step.last);
}

struct run {
	const struct config *cfg;
	const struct run_options *o;
	struct report *r;
	struct sim *s;
	struct means *means;
	void *mstate; /* the means' checkpoint state, means_state_bytes */
	size_t mbytes;
	struct output *out;
	struct lock *lock;         /* the output folder's, from before the first write on */
	struct catalyst *cat;
	char dir[3000];
	long stop, step0;
	struct every ckpt_every;
	double t0, t_insitu0, ppe_sum; /* wall s at the loop's and at Catalyst's start */
	int insitu_stop;               /* a pipeline failed with catalyst.on_error = stop */
	char message[1024];            /* why the run stopped, for summary.json */
};

/* A checkpoint with the time means in it, and the means files beside it. */
static enum mps_status save_state(struct run *u)
{
	means_state_save(u->means, u->mstate);
	enum mps_status rc = output_checkpoint(u->out, u->s, u->mstate, u->mbytes, u->r);
	return rc == MPS_OK ? means_write(u->means, u->s, u->out, u->r) : rc;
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

/* The progress line, on the stream main gives (none with --quiet). */
static void progress(const struct run *u, int final)
{
	FILE *f = u->o->progress;
	if (!f || u->o->quiet)
		return;
	const struct sim *s = u->s;
	const int tty = isatty(fileno(f));
	double el = clock_seconds() - u->t0;
	double rate = el > 0.0 ? (double)(s->counters.step - u->step0) / el : 0.0;
	double eta = rate > 0.0 ? (double)(u->stop - s->counters.step) / rate : 0.0;
	double du = s->dom.cfg.d / s->dom.cfg.u;
	fprintf(f, "%st = %.4g s (%.3f D/U)  step %ld/%ld  %.1f steps/s  ETA %.0f s  "
		   "PPE %d it  fluid %zu%s",
		tty ? "\r" : "", sim_time(s), sim_time(s) / du, s->counters.step, u->stop, rate, eta,
		s->diag.ppe_iterations, s->diag.n_fluid, tty && !final ? "   " : "\n");
	fflush(f);
}

/* Start the case's pipelines (config.h struct config_pipeline), extracts in DIR/catalyst;
 * none: nothing to start. */
static enum mps_status insitu_start(struct run *u)
{
	const struct config *c = u->cfg;
	const struct sim *s = u->s;
	struct catalyst_spec specs[MPS_CONFIG_MAX_PIPELINES];
	char origin[MPS_CONFIG_MAX_PIPELINES][1200], out[4096];
	if (c->n_pipelines == 0)
		return MPS_OK;
	for (int k = 0; k < c->n_pipelines; k++) {
		const struct config_pipeline *pl = &c->pipelines[k];
		if (pl->line > 0)
			snprintf(origin[k], sizeof origin[k], "%s:%d: [catalyst.%s]", c->path,
				 pl->line, pl->name);
		else
			snprintf(origin[k], sizeof origin[k], "--catalyst %s", pl->script);
		specs[k] = (struct catalyst_spec){ .name = pl->name, .script = pl->script_path,
						   /* by the developed step: the run's main part */
						   .every = config_every_steps(pl->interval, s->dom.steps.dt1),
						   .origin = origin[k] };
	}
	const struct catalyst_case info = { .dx = s->dom.geo.dx, .d = c->d, .u_ref = c->u,
					    .centre_x = c->centre_x, .centre_y = c->centre_y,
					    .length = c->length, .height = c->height,
					    .body = c->body == MPS_BODY_SQUARE };
	snprintf(out, sizeof out, "%s/catalyst", u->dir);
	return catalyst_create(specs, (size_t)c->n_pipelines, out, s->p->capacity, &info,
			       &u->cat, u->r);
}

/* The pipelines due at this step; a Python error stops the run if catalyst.on_error says. */
static enum mps_status insitu_step(struct run *u)
{
	int failed = 0;
	struct sim *s = u->s;
	if (!u->cat)
		return MPS_OK;
	enum mps_status rc = catalyst_execute(u->cat, s->counters.step, sim_time(s), s->p, &failed, u->r);
	if (rc == MPS_OK && failed && s->dom.cfg.catalyst_on_error == MPS_CATALYST_STOP) {
		u->insitu_stop = 1;
		rc = report_fail(u->r, MPS_ERR_INPUT, "mpsflow: a Catalyst pipeline failed at step "
				 "%ld (catalyst.on_error = stop)", s->counters.step);
	}
	return rc;
}

/* Cost of the in-situ pipelines, all of it, per call and per pipeline (docs/outputs.md),
 * as keys of summary.json; wall: s since Catalyst started. */
static void insitu_summary(struct summary *j, const struct catalyst *cat,
			   const struct config *c, double wall)
{
	const struct catalyst_cost k = catalyst_cost(cat);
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
}

/* summary.json: the run, its end and, with pipelines, their cost. */
static enum mps_status summarise(const struct run *u, enum mps_status rc, double wall)
{
	const struct sim *s = u->s;
	const struct config *c = &s->dom.cfg;
	const struct run_options *o = u->o;
	const double du = c->d / c->u;
	const long steps_here = s->counters.step - u->step0;
	struct summary j;
	summary_init(&j);
	summary_str(&j, "case", c->name);
	summary_num(&j, "re", config_re(c));
	summary_num(&j, "d_over_dx", c->d_over_dx);
	/* the finest level's (at the body) and the coarsest's (far away): refined zones */
	summary_num(&j, "d_over_dx_body", c->d_over_dx * (double)(1 << c->resolution_levels));
	summary_num(&j, "d_over_dx_far", c->d_over_dx);
	summary_num(&j, "dt_s", s->dom.dt);
	summary_num(&j, "dt_over_d_u", s->dom.dt / du);
	if (c->cfl_developed > 0) { /* the CFL schedule */
		summary_num(&j, "cfl_developed", c->cfl_developed);
		summary_num(&j, "dt_developed_over_d_u", s->dom.steps.dt1 / du);
		summary_num(&j, "cfl_developed_from_over_d_u",
			    stepping_time(&s->dom.steps, s->dom.steps.switch_step) / du);
		summary_int(&j, "cfl_developed_from_step", s->dom.steps.switch_step);
	}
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
	summary_str(&j, "message", rc == MPS_OK ? "" : u->message);
	summary_str(&j, "restarted_from", o->restart ? o->restart : "");
	summary_str(&j, "initialised_from", o->init_from ? o->init_from : "");
	summary_int(&j, "steps_this_run", steps_here);
	summary_num(&j, "steps_per_s", wall > 0.0 ? (double)steps_here / wall : 0.0);
	summary_int(&j, "particles_capacity", (long long)s->p->capacity);
	summary_int(&j, "fluid_final", (long long)s->diag.n_fluid);
	summary_int(&j, "inflow_column", (long long)s->dom.geo.n_col);
	summary_num(&j, "nd_dev_mean_final", s->diag.nd_dev_mean);
	summary_num(&j, "ppe_iterations_mean",
		    steps_here ? u->ppe_sum / (double)steps_here : 0.0);
	summary_int(&j, "collisions_total", s->counters.collisions_total);
	summary_int(&j, "escapes_total", s->counters.escapes_total);
	if (u->cat)
		insitu_summary(&j, u->cat, c, clock_seconds() - u->t_insitu0);
	return output_summary(u->out, &j, u->r);
}

/* The run's folder: --out, the restart file's folder, or runs/NAME. */
static void run_dir(const struct config *cfg, const struct run_options *o, char *dir,
		    size_t cap)
{
	if (o->out_dir) {
		snprintf(dir, cap, "%s", o->out_dir);
	} else if (o->restart) {
		snprintf(dir, cap, "%s", o->restart);
		char *slash = strrchr(dir, '/');
		if (slash)
			*slash = 0;
		else
			snprintf(dir, cap, ".");
	} else {
		snprintf(dir, cap, "runs/%s", cfg->name);
	}
}

/* The state to start from: a checkpoint of this case (--restart, with its snapshot list),
 * another resolution's (--init-from), or the case's own start. */
static enum mps_status start_state(struct run *u, int64_t **snaps, size_t *n_snap)
{
	const struct run_options *o = u->o;
	struct sim *s = u->s;
	enum mps_status rc = MPS_OK;
	if (o->restart) {
		rc = checkpoint_read(o->restart, s, snaps, n_snap, u->mstate, u->mbytes, u->r);
		if (rc == MPS_OK)
			rc = means_state_load(u->means, u->mstate, u->mbytes, u->r);
	} else if (o->init_from) {
		struct remap_counts rn;
		if ((rc = remap_from_checkpoint(s, o->init_from, &rn, u->r)) != MPS_OK)
			return rc;
		report_note(u->r, "mpsflow: started from %s at t = %.6g s = %.4g D/U (step %ld): "
			    "fluid u, v, P from a linear fit at %zu particles, Shepard %zu, "
			    "nearest %zu, none %zu",
			    o->init_from, sim_time(s), sim_time(s) * u->cfg->u / u->cfg->d, s->counters.step,
			    rn.linear, rn.shepard, rn.nearest, rn.empty);
	}
	return rc;
}

static enum mps_status run_start(struct run *u)
{
	const struct config *cfg = u->cfg;
	enum mps_status rc = config_steppable(cfg, u->r);
	if (rc == MPS_OK)
		rc = memory_guard(cfg, NULL, NULL, u->r);
	if (rc == MPS_OK)
		rc = sim_start(cfg, &u->s, u->r);
	if (rc == MPS_OK)
		rc = means_create(u->s, &u->means, u->r);
	if (rc != MPS_OK)
		return rc;
	u->mbytes = means_state_bytes(u->means);
	if (!(u->mstate = malloc(u->mbytes ? u->mbytes : 1)))
		return report_fail(u->r, MPS_ERR_SYSTEM, "mpsflow: out of memory for the means");
	run_dir(cfg, u->o, u->dir, sizeof u->dir);
	int64_t *snaps = NULL;
	size_t n_snap = 0;
	rc = start_state(u, &snaps, &n_snap);
	/* one run per folder: taken once the inputs are checked, before anything is written */
	if (rc == MPS_OK)
		rc = lock_acquire(u->dir, true, &u->lock, u->r);
	u->t_insitu0 = clock_seconds();
	if (rc == MPS_OK)
		rc = insitu_start(u);
	const struct output_setup setup = {
		.dir = u->dir, .cfg = cfg, .resume_step = u->o->restart ? u->s->counters.step : -1,
		.snapshot_every = stepping_every(&u->s->dom.steps, cfg->snapshot_interval),
		.forces = cfg->body != MPS_BODY_NONE, .fail_write = u->o->fail_write};
	if (rc == MPS_OK)
		rc = output_open(&setup, u->s, snaps, n_snap, &u->out, u->r);
	else
		free(snaps);
	u->ckpt_every = stepping_every(&u->s->dom.steps, cfg->checkpoint_interval);
	u->stop = stepping_steps_to(&u->s->dom.steps, cfg->t_end);
	if (u->o->max_steps >= 0 && u->s->counters.step + u->o->max_steps < u->stop)
		u->stop = u->s->counters.step + u->o->max_steps;
	return rc;
}

/* SIGINT/SIGTERM: a checkpoint, then MPS_ERR_INTERRUPTED. */
static enum mps_status interrupted(struct run *u)
{
	enum mps_status rc = save_state(u);
	if (rc != MPS_OK)
		return rc;
	if (u->o->progress && !u->o->quiet && isatty(fileno(u->o->progress)))
		fputc('\n', u->o->progress);
	report_note(u->r, "mpsflow: signal %d: checkpoint written to %s/checkpoint.bin at step %ld",
		    (int)stop_signal, u->dir, u->s->counters.step);
	snprintf(u->message, sizeof u->message, "stopped by signal %d at step %ld",
		 (int)stop_signal, u->s->counters.step);
	return MPS_ERR_INTERRUPTED;
}

/* Keep why the run stopped (the failure's message, without the program's name). */
static void keep_message(struct run *u)
{
	const char *m = u->r->last;
	if (!u->message[0])
		snprintf(u->message, sizeof u->message, "%s",
			 strncmp(m, "mpsflow: ", 9) ? m : m + 9);
}

static enum mps_status run_loop(struct run *u)
{
	struct sim *s = u->s;
	enum mps_status rc = MPS_OK;
	stop_signal = 0;
	struct sigaction sa = {0};
	sa.sa_handler = on_signal;
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	const double print_every = u->o->progress && isatty(fileno(u->o->progress))
					   ? 0.5 : u->cfg->progress_interval;
	u->t0 = clock_seconds();
	u->step0 = s->counters.step;
	double last_print = u->t0;
	if (!u->o->restart)
		rc = insitu_step(u);
	while (rc == MPS_OK && s->counters.step < u->stop) {
		if ((rc = sim_advance(s, u->r)) != MPS_OK) {
			keep_message(u);
			output_failure_state(u->out, s->p, s->fail_step,
						   stepping_time(&s->dom.steps, s->fail_step), u->r);
			break;
		}
		u->ppe_sum += s->diag.ppe_iterations;
		means_sample(u->means, s);
		if ((rc = output_step(u->out, s, u->r)) != MPS_OK || (rc = insitu_step(u)) != MPS_OK)
			break;
		if (every_due(&u->ckpt_every, s->counters.step) && (rc = save_state(u)) != MPS_OK)
			break;
		double now = clock_seconds();
		if (now - last_print >= print_every) {
			progress(u, 0);
			last_print = now;
		}
		if (stop_signal) {
			rc = interrupted(u);
			break;
		}
	}
	if (rc != MPS_OK)
		keep_message(u);
	signal(SIGINT, SIG_DFL);
	signal(SIGTERM, SIG_DFL);
	return rc;
}

/* The last checkpoint (also after a stopped pipeline: it loses no solver output), the
 * series closed, summary.json, and the force statistics of a record long enough for them. */
static enum mps_status run_finish(struct run *u, enum mps_status rc)
{
	if (rc == MPS_OK) {
		if ((rc = save_state(u)) != MPS_OK)
			keep_message(u);
	} else if (u->insitu_stop && save_state(u) == MPS_OK) {
		report_note(u->r, "mpsflow: checkpoint written to %s/checkpoint.bin at step %ld",
			    u->dir, u->s->counters.step);
	}
	progress(u, 1);
	catalyst_finalize(u->cat);
	const double wall = clock_seconds() - u->t0;
	enum mps_status closed = output_close(u->out, u->r);
	if (rc == MPS_OK && closed != MPS_OK)
		rc = closed, keep_message(u);
	enum mps_status written = summarise(u, rc, wall);
	if (rc == MPS_OK && written != MPS_OK)
		rc = written;
	const struct config *cfg = u->cfg;
	/* force statistics need a record of some length; a short one is left out, and so is
	 * one whose files could not be written */
	if (cfg->body != MPS_BODY_NONE && rc != MPS_ERR_SYSTEM &&
	    sim_time(u->s) >= 20.0 * cfg->d / cfg->u &&
	    summarize_run(u->dir, u->o->quiet ? NULL : u->o->progress, u->r) != MPS_OK)
		report_note(u->r, "mpsflow: the force statistics could not be computed (see above)");
	return rc;
}

enum mps_status run_case(const struct config *cfg, const struct run_options *o,
			 struct report *r)
{
	struct run u = {.cfg = cfg, .o = o, .r = r};
	enum mps_status rc = run_start(&u);
	if (rc == MPS_OK)
		rc = run_finish(&u, run_loop(&u));
	output_destroy(&u.out);
	catalyst_destroy(&u.cat);
	free(u.mstate);
	means_destroy(&u.means);
	sim_destroy(&u.s);
	lock_release(&u.lock);
	return rc;
}
