/* bench.c - `mpsflow bench`: time the step phase by phase, write nothing.
 *
 * The phases are the wall times sim_step records in struct sim_diag (docs/method.md Steps
 * 0-13, docs/architecture.md), averaged over the timed steps. The step itself is timed
 * here around sim_step, and what no phase covers (PPE roles and source, the failure checks
 * of Step 13) is the row "other", so the shares add up to 1. Output and in-situ rows are 0:
 * a bench writes nothing, and the Catalyst adaptor is not called (the row is reserved).
 *
 * Figures: s_per_step = wall / steps; s_per_d_u = s_per_step (D/U) / dt, the wall
 * seconds per unit of simulated time; particles = fluid particles when the timed steps begin
 * (the count `mpsflow check` reports for a case started from rest); particle_steps_per_s =
 * particles / s_per_step; ppe_fraction = (assembly + solve) / step; peak_rss_mb =
 * getrusage ru_maxrss (kB on Linux) in MB of 10^6 bytes, memory_per_particle_b = peak RSS
 * in bytes / particles; with zones particles_level0..L the fluid particles of each level
 * when the timed steps begin (d_over_dx_body the finest level's D/dx). */
#include "bench.h"

#include <omp.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

#include "base/clock.h"
#include "io/checkpoint.h"
#include "memory.h"
#include "analysis/means.h"
#include "physics/refine.h"
#include "physics/sim.h"
#include "base/version.h"

enum {
	PH_NEIGHBOURS, PH_PREDICT, PH_COLLISION, PH_DENSITY, PH_ASSEMBLE, PH_SOLVE, PH_CORRECT,
	PH_BOUNDARY, PH_OTHER, PH_OUTPUT, PH_INSITU, PH_COUNT
};

/* table label, JSON key */
static const char *const phase_names[PH_COUNT][2] = {
	{"neighbour search", "neighbours"},
	{"prediction, viscosity", "predict"},
	{"collision", "collision"},
	{"number density + divergence", "density"},
	{"PPE assembly", "assemble"},
	{"PPE solve", "solve"},
	{"correction (+shifting)", "correct"},
	{"boundaries + forces", "boundary"},
	{"other (PPE roles, source, checks)", "other"},
	{"output", "output"},
	{"in-situ (Catalyst, reserved)", "insitu"},
};

static const char *ppe_word(enum mps_ppe_solver m)
{
	switch (m) {
	case MPS_PPE_CG_JACOBI: return "cg_jacobi";
	case MPS_PPE_CG_IC0: return "cg_ic0";
	case MPS_PPE_CHOLMOD: return "cholmod";
	case MPS_PPE_CG_AMG: return "cg_amg";
	}
	return "unknown";
}

static size_t count_active(const struct particles *p)
{
	size_t n = 0;
	for (size_t i = 0; i < p->count; i++)
		n += p->type[i] != MPS_GHOST;
	return n;
}

/* One flat JSON object on one line. */
struct line {
	char buf[8192];
	size_t len;
	int n;
};

static void line_put(struct line *l, const char *key, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
static void line_put(struct line *l, const char *key, const char *fmt, ...)
{
	if (l->len >= sizeof l->buf)
		return;
	l->len += (size_t)snprintf(l->buf + l->len, sizeof l->buf - l->len, "%s\"%s\": ",
				   l->n++ ? ", " : "{", key);
	if (l->len >= sizeof l->buf)
		return;
	va_list ap;
	va_start(ap, fmt);
	l->len += (size_t)vsnprintf(l->buf + l->len, sizeof l->buf - l->len, fmt, ap);
	va_end(ap);
}

/* A JSON string without the characters that would need escaping (paths, case names). */
static void line_str(struct line *l, const char *key, const char *v)
{
	char clean[1024];
	size_t k = 0;
	for (; *v && k + 1 < sizeof clean; v++)
		clean[k++] = (*v == '"' || *v == '\\' || (unsigned char)*v < 0x20) ? '_' : *v;
	clean[k] = 0;
	line_put(l, key, "\"%s\"", clean);
}

/* Load a checkpoint of this case into s: the same reader `mpsflow run --restart` uses. The
 * time means ride in the checkpoint; they are read (so a checkpoint of another means grid
 * is refused as it would be by run) and then dropped: a bench samples none. */
static enum mps_status load_checkpoint(struct sim *s, const char *path, struct report *r)
{
	struct means *m = NULL;
	int64_t *snap = NULL;
	size_t n_snap = 0;
	void *mstate = NULL;
	enum mps_status rc = means_create(s, &m, r);
	if (rc != MPS_OK)
		return rc;
	size_t bytes = means_state_bytes(m);
	if (!(mstate = malloc(bytes ? bytes : 1)))
		rc = report_fail(r, MPS_ERR_SYSTEM, "mpsflow bench: out of memory");
	if (rc == MPS_OK)
		rc = checkpoint_read(path, s, &snap, &n_snap, mstate, bytes, r);
	if (rc == MPS_OK)
		rc = means_state_load(m, mstate, bytes, r);
	free(snap);
	free(mstate);
	means_destroy(&m);
	return rc;
}

/* The one place the bench advances the simulation: a failure with the command's name. */
static enum mps_status step_or_report(struct sim *s, struct report *r)
{
	struct report step = report_to(NULL);
	enum mps_status rc = sim_step(s, &step);
	return rc == MPS_OK ? rc : report_fail(r, rc, "mpsflow bench: %s", step.last);
}

enum mps_status bench_case(const struct config *cfg, const struct bench_options *o, FILE *out,
			   struct report *r)
{
	struct sim *s = NULL;
	enum mps_status rc = config_steppable(cfg, r);
	if (rc == MPS_OK)
		rc = memory_guard(cfg, NULL, NULL, r);
	if (rc == MPS_OK)
		rc = sim_create(cfg, &s, r);
	if (rc != MPS_OK)
		return rc;
	if (o->restart && (rc = load_checkpoint(s, o->restart, r)) != MPS_OK)
		goto done;
	const double du = cfg->d / cfg->u;
	const double t_start = sim_time(s);
	for (long k = 0; k < o->warmup && rc == MPS_OK; k++)
		rc = step_or_report(s, r);
	if (rc != MPS_OK)
		goto done;

	const size_t particles = particles_count_type(s->p, MPS_FLUID);
	const size_t active = count_active(s->p);
	size_t per_level[MPS_ZONES_MAX + 1] = {0}; /* fluid particles by level (refine_level) */
	const int levels = s->dom.geo.levels;
	for (size_t i = 0; i < s->p->count; i++)
		if (s->p->type[i] == MPS_FLUID)
			per_level[refine_level(s->p->l[i], s->dom.geo.dx)]++;
	double ph[PH_COUNT] = {0}, wall = 0.0, it_sum = 0.0, unknowns_sum = 0.0;
	int it_max = 0;
	struct ppe_direct_counts dc0, dc1;
	ppe_get_direct_counts(s->ppe, &dc0);
	for (long k = 0; k < o->steps; k++) {
		const double t0 = clock_seconds();
		if ((rc = step_or_report(s, r)) != MPS_OK)
			goto done;
		const double dt_wall = clock_seconds() - t0;
		const struct sim_diag *d = &s->diag;
		const double parts[PH_BOUNDARY + 1] = {d->t_neighbours, d->t_predict, d->t_collision,
						       d->t_density,    d->t_assemble, d->t_solve,
						       d->t_correct,    d->t_boundary};
		double covered = 0.0;
		for (int q = 0; q <= PH_BOUNDARY; q++)
			ph[q] += parts[q], covered += parts[q];
		ph[PH_OTHER] += dt_wall - covered;
		wall += dt_wall;
		it_sum += d->ppe_iterations;
		unknowns_sum += (double)d->n_unknowns;
		if (d->ppe_iterations > it_max)
			it_max = d->ppe_iterations;
	}

	ppe_get_direct_counts(s->ppe, &dc1);
	const double n = (double)o->steps;
	const double s_per_step = wall / n;
	const double dt = stepping_dt(&s->dom.steps, s->counters.step); /* the timed steps' */
	const double s_per_d_u = s_per_step * du / dt;
	struct rusage ru;
	getrusage(RUSAGE_SELF, &ru);
	const double rss_b = (double)ru.ru_maxrss * 1024.0;
	const double ppe_fraction = wall > 0.0 ? (ph[PH_ASSEMBLE] + ph[PH_SOLVE]) / wall : 0.0;
	const int threads = omp_get_max_threads();

	fprintf(out, "mpsflow bench: %s, D/dx = %g, Re = %g, PPE %s, %d thread%s\n", cfg->name,
		cfg->d_over_dx, config_re(cfg), ppe_word(cfg->ppe_solver), threads,
		threads == 1 ? "" : "s");
	if (o->restart)
		fprintf(out, "start: checkpoint %s at t = %.4g D/U (step %ld)\n", o->restart,
			t_start / du, stepping_nearest(&s->dom.steps, t_start));
	else
		fprintf(out, "start: from rest (t = 0), not a developed wake\n");
	fprintf(out, "steps: %ld warm-up (untimed) + %ld timed, t = %.4g .. %.4g D/U, dt = %.6g s "
		     "= %.6g D/U\n",
		o->warmup, o->steps, (t_start + (double)o->warmup * dt) / du, sim_time(s) / du, dt,
		dt / du);
	fprintf(out, "particles: %zu fluid, %zu active (fluid + walls), capacity %zu; PPE "
		     "unknowns %.0f (mean)\n\n",
		particles, active, s->p->capacity, unknowns_sum / n);
	if (levels > 0) {
		fprintf(out, "levels: D/dx = %g at the body, %g far; fluid particles", cfg->d_over_dx *
			(double)(1 << levels), cfg->d_over_dx);
		for (int k = 0; k <= levels; k++)
			fprintf(out, "%s level %d (D/dx %g) %zu", k ? "," : "", k,
				cfg->d_over_dx * (double)(1 << k), per_level[k]);
		fprintf(out, "\n\n");
	}
	fprintf(out, "%-36s %12s %8s\n", "phase", "s/step", "share");
	for (int q = 0; q < PH_COUNT; q++)
		fprintf(out, "%-36s %12.6f %7.2f%%\n", phase_names[q][0], ph[q] / n,
			wall > 0.0 ? 100.0 * ph[q] / wall : 0.0);
	fprintf(out, "%-36s %12.6f %7.2f%%\n\n", "step", s_per_step, 100.0);
	fprintf(out, "steps/s              %.4g\n", 1.0 / s_per_step);
	fprintf(out, "particle-steps/s     %.4g\n", (double)particles / s_per_step);
	fprintf(out, "s per D/U            %.4g\n", s_per_d_u);
	fprintf(out, "PPE share            %.2f%% (assembly + solve)\n", 100.0 * ppe_fraction);
	fprintf(out, "PPE iterations       mean %.2f, max %d\n", it_sum / n, it_max);
	if (dc1.solves > dc0.solves)
		fprintf(out, "CHOLMOD              symbolic analysis reused in %ld of %ld solves; "
			     "analysis %.4g s, factorisation %.4g s per step\n",
			dc1.symbolic_reused - dc0.symbolic_reused, dc1.solves - dc0.solves,
			(dc1.analyze_s - dc0.analyze_s) / n, (dc1.factorize_s - dc0.factorize_s) / n);
	fprintf(out, "peak RSS             %.1f MB, %.0f B per fluid particle (estimate of the "
		     "state %.1f MB)\n",
		rss_b / 1e6, particles ? rss_b / (double)particles : 0.0,
		(double)sim_memory_bytes(s) / 1e6);
	fprintf(out, "threads              %d (omp_get_max_threads)\n", threads);

	struct line l = {.len = 0};
	line_str(&l, "case", cfg->name);
	line_str(&l, "start", o->restart ? "checkpoint" : "rest");
	line_str(&l, "restart", o->restart ? o->restart : "");
	line_put(&l, "t_start_over_d_u", "%.10g", t_start / du);
	line_put(&l, "particles", "%zu", particles);
	line_put(&l, "particles_active", "%zu", active);
	line_put(&l, "ppe_unknowns_mean", "%.10g", unknowns_sum / n);
	line_put(&l, "steps", "%ld", o->steps);
	line_put(&l, "warmup_steps", "%ld", o->warmup);
	line_put(&l, "d_over_dx", "%.10g", cfg->d_over_dx);
	line_put(&l, "d_over_dx_body", "%.10g", cfg->d_over_dx * (double)(1 << levels));
	for (int k = 0; k <= MPS_ZONES_MAX; k++) {
		char key[32];
		snprintf(key, sizeof key, "particles_level%d", k);
		line_put(&l, key, "%zu", per_level[k]);
	}
	line_put(&l, "re", "%.10g", config_re(cfg));
	line_put(&l, "dt_s", "%.17g", dt);
	line_put(&l, "d_over_u_s", "%.17g", du);
	line_put(&l, "dt_over_d_u", "%.17g", dt / du);
	line_put(&l, "s_per_step", "%.17g", s_per_step);
	line_put(&l, "s_per_d_u", "%.17g", s_per_d_u);
	line_put(&l, "steps_per_s", "%.10g", 1.0 / s_per_step);
	line_put(&l, "particle_steps_per_s", "%.10g", (double)particles / s_per_step);
	line_put(&l, "ppe_fraction", "%.10g", ppe_fraction);
	line_put(&l, "ppe_iterations_mean", "%.10g", it_sum / n);
	line_put(&l, "ppe_iterations_max", "%d", it_max);
	line_put(&l, "cholmod_symbolic_reused", "%ld", dc1.symbolic_reused - dc0.symbolic_reused);
	line_put(&l, "cholmod_analyze_s", "%.6g", (dc1.analyze_s - dc0.analyze_s) / n);
	line_put(&l, "cholmod_factorize_s", "%.6g", (dc1.factorize_s - dc0.factorize_s) / n);
	line_put(&l, "peak_rss_mb", "%.10g", rss_b / 1e6);
	line_put(&l, "memory_per_particle_b", "%.10g", particles ? rss_b / (double)particles : 0.0);
	line_put(&l, "threads", "%d", threads);
	line_str(&l, "ppe_solver", ppe_word(cfg->ppe_solver));
	for (int q = 0; q < PH_COUNT; q++) {
		char key[64];
		snprintf(key, sizeof key, "t_%s_s", phase_names[q][1]);
		line_put(&l, key, "%.17g", ph[q] / n);
	}
	for (int q = 0; q < PH_COUNT; q++) {
		char key[64];
		snprintf(key, sizeof key, "share_%s", phase_names[q][1]);
		line_put(&l, key, "%.17g", wall > 0.0 ? ph[q] / wall : 0.0);
	}
	line_str(&l, "commit", mpsflow_commit);
	line_str(&l, "build_type", MPSFLOW_BUILD_TYPE);
	if (l.len >= sizeof l.buf) {
		rc = report_fail(r, MPS_ERR_SYSTEM, "mpsflow bench: JSON line too long");
		goto done;
	}
	fprintf(out, "%s}\n", l.buf);
	fflush(out);
done:
	sim_destroy(&s);
	return rc;
}
