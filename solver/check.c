/* check.c - `mpsflow check CASE` (see check.h).
 *
 * Positions on the lattice (centre + (k + offset) dx) are printed snapped
 * (case/real_text.h): within a few ulps of the domain size of zero, or of a short decimal,
 * the computed sum carries round-off noise (a piston front at 0 computes as -1.1e-16 m)
 * that says nothing about the case. */
#include "check.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "case/real_text.h"
#include "memory.h"
#include "physics/sim.h"

/* The refined zones (resolution.levels > 0; docs/method.md 10) as check reports them:
 * each level's spacing and zone (the cells it refines: the case's box snapped outward to
 * the coarser level's cell edges) and its fluid particles as laid out, the time step of
 * the finest level and the particle-steps per D/U, beside the uniform case at the finest
 * D/dx. */
static void report_zones(const struct config *cfg, const struct sim *s, FILE *out)
{
	const int levels = cfg->resolution_levels;
	const struct geometry *g = &s->dom.geo;
	const double D = cfg->d, dx0 = g->dx, du = cfg->d / cfg->u;
	const double uniform0 = (double)((s->dom.lattice.c1 - s->dom.lattice.c0 + 1) *
					 (s->dom.lattice.r1 - s->dom.lattice.r0 + 1));
	double total = 0.0;
	fprintf(out, "\n; resolution: %d refined zone%s (docs/method.md 10)\n", levels,
		levels > 1 ? "s" : "");
	for (int k = 0; k <= levels; k++) {
		total += (double)g->n_level[k];
		fprintf(out, ";   level %d: D/dx = %g, dx = %.9g m, ", k, cfg->d_over_dx * (1 << k),
			dx0 / (1 << k));
		if (k == 0)
			fprintf(out, "the rest of the domain");
		else
			fprintf(out, "zone x/D [%g, %g], y/D [%g, %g] from the body's centre",
				(g->zone[k - 1][0] - cfg->centre_x) / D,
				(g->zone[k - 1][1] - cfg->centre_x) / D,
				(g->zone[k - 1][2] - cfg->centre_y) / D,
				(g->zone[k - 1][3] - cfg->centre_y) / D);
		fprintf(out, ": %zu fluid particles\n", g->n_level[k]);
	}
	const double f = 1 << levels;
	/* uniform at the finest: the laid-out region less the body, by area */
	const double body = cfg->body == MPS_BODY_SQUARE ? D * D : 0.0;
	const double uniform = (uniform0 * dx0 * dx0 - body) * f * f / (dx0 * dx0);
	const double dt = s->dom.dt; /* the finest level's (domain.c) */
	fprintf(out, ";   %.0f fluid particles in all, %.1f %% of the about %.0f of uniform D/dx = "
		     "%g (the memory estimate above counts the layout's particles)\n",
		total, 100.0 * total / uniform, uniform, cfg->d_over_dx * f);
	fprintf(out, ";   one global step from the finest level (the time section below): dt = "
		     "%.6g s = %.6g D/U; about "
		     "%.3g particle-steps per D/U (uniform at the finest: %.3g)\n", dt, dt / du,
		total * du / dt, uniform * du / dt);
}

enum mps_status check_case(const struct config *cfg, FILE *out, struct report *rep)
{
	struct sim *s = NULL;
	struct memory_estimate me;
	struct memory_limit ml;
	enum mps_status rc = memory_guard(cfg, &me, &ml, rep);
	if (rc == MPS_OK)
		rc = sim_create(cfg, &s, rep);
	if (rc != MPS_OK)
		return rc;
	const struct geometry *g = &s->dom.geo;
	const double du = cfg->d / cfg->u, dx = g->dx;
	/* a few ulps of the domain size */
	const double tol = 4.0 * DBL_EPSILON * fmax(cfg->length, cfg->height);
#define SNAP(v) real_text_snap((v), tol)
	fprintf(out, "; resolved configuration\n");
	config_write(cfg, out);
	fprintf(out, "\n; lattice and snapped extents (m)\n");
	fprintf(out, ";   dx = %.9g m (D/dx = %g), lattice offset %.1f dx (body-aligned)\n", dx,
		cfg->d_over_dx, g->offset);
	if (cfg->x_boundary == MPS_X_INFLOW_OUTFLOW)
		fprintf(out, ";   piston front x = %.9g m (nominal 0), first fluid column x = %.9g, "
			     "outlet x_exit = %.9g, outlet band from x = %.9g\n",
			SNAP(g->piston_front0), SNAP(g->x_min), SNAP(g->x_max), SNAP(g->band_start));
	else
		fprintf(out, ";   periodic x: [%.9g, %.9g) m, %.0f columns\n", SNAP(g->x_min),
			SNAP(g->x_max), (g->x_max - g->x_min) / dx);
	if (cfg->y_boundary != MPS_Y_PERIODIC)
		fprintf(out, ";   wall W1 rows y = %.9g and %.9g m (nominal 0 and %.9g): channel "
			     "%.9g m = %.4f D, %zu fluid rows\n",
			SNAP(g->y_wall_lo), SNAP(g->y_wall_hi), cfg->height,
			SNAP(g->y_wall_hi - g->y_wall_lo), (g->y_wall_hi - g->y_wall_lo) / cfg->d,
			g->n_col);
	else
		fprintf(out, ";   periodic y: [%.9g, %.9g) m, %zu rows\n", SNAP(g->y_wall_lo),
			SNAP(g->y_wall_hi), g->n_col);
#undef SNAP
	fprintf(out, "\n; particles\n;   fluid %zu, wall W1 %zu, dummy WD %zu, ghost pool %zu, "
		     "capacity %zu\n", g->n_fluid0, g->n_wall1, g->n_dummy, g->n_pool, s->p->capacity);
	fprintf(out, ";   n0 = %.6f (re_n), %.6f (re_g), %.6f (re_l); lambda_l = %.6f dx^2\n",
		s->dom.n0_n, s->dom.n0_g, s->dom.n0_l, s->dom.lambda_l / (dx * dx));
	fprintf(out, ";   memory estimate %.1f MB at the peak: program %.1f, libraries on first "
		     "use %.1f, particles %.1f, neighbour lists %.1f, step workspace %.1f, PPE %.1f, its "
		     "%s %.1f, time means %.1f, snapshot buffers %.1f MB%s\n",
		me.total / 1e6, me.process / 1e6, me.libraries / 1e6, me.sim.particles / 1e6,
		me.sim.neighbours / 1e6, me.sim.workspace / 1e6, me.sim.ppe / 1e6,
		cfg->ppe_solver == MPS_PPE_CHOLMOD ? "factor" : "preconditioner",
		me.sim.preconditioner / 1e6, me.means / 1e6, me.snapshot / 1e6,
		cfg->n_pipelines ? " (in-situ pipelines not included)" : "");
	if (isfinite(ml.bytes))
		fprintf(out, ";   memory available %.1f MB (%s)\n", ml.bytes / 1e6, ml.source);
	else
		fprintf(out, ";   memory available: %s\n", ml.source);
	if (cfg->resolution_levels > 0)
		report_zones(cfg, s, out);
	const struct stepping *st = &s->dom.steps;
	long steps = stepping_steps_to(st, cfg->t_end);
	fprintf(out, "\n; time\n;   dt from CFL %.6g s, viscous limit %.6g s, %s dt = %.9g s = "
		     "%.6g D/U\n",
		s->dom.dt_cfl, s->dom.dt_visc, cfg->dt > 0.0 ? "set" : "chosen", s->dom.dt, s->dom.dt / du);
	if (cfg->cfl_developed > 0)
		fprintf(out, ";   CFL schedule: from step %ld, t = %.9g s = %.4g D/U, dt = %.9g s = "
			     "%.6g D/U (time.cfl_developed = %g)\n", st->switch_step,
			stepping_time(st, st->switch_step), stepping_time(st, st->switch_step) / du,
			st->dt1, st->dt1 / du, cfg->cfl_developed);
	fprintf(out, ";   t_end = %.9g s = %.4g D/U: %ld steps; Re = %.6g\n", cfg->t_end,
		cfg->t_end / du, steps, config_re(cfg));
	/* outputs counted at the step of the run's main part */
	long se = config_every_steps(cfg->snapshot_interval, st->dt1);
	long ce = config_every_steps(cfg->checkpoint_interval, st->dt1);
	size_t active = s->p->capacity - g->n_pool;
	double snap_bytes = (double)active * 99.0 + 4096.0;
	long nsnap = se ? steps / se + 1 : 0;
	fprintf(out, "\n; outputs\n;   snapshots every %ld steps: %ld files, %.2f MB each, "
		     "%.1f MB per run\n",
		se, nsnap, snap_bytes / 1e6, snap_bytes * (double)nsnap / 1e6);
	fprintf(out, ";   checkpoints every %ld steps (and at the end), %.1f MB each\n", ce,
		(double)s->p->capacity * (10 * 8 + 8 + 3) / 1e6);
	fprintf(out, ";   diagnostics.csv: one row per step, about %.1f MB per run\n",
		(double)steps * 230.0 / 1e6);
	for (int k = 0; k < cfg->n_pipelines; k++) {
		const struct config_pipeline *pl = &cfg->pipelines[k];
		long pe = config_every_steps(pl->interval, st->dt1);
		fprintf(out, ";   in-situ pipeline '%s' every %ld steps (%ld calls): %s\n", pl->name,
			pe, steps / pe + 1, pl->script_path);
	}
	sim_destroy(&s);
	return MPS_OK;
}
