/* finish.c - a parsed case resolved: derived defaults (times from D/U, the probe grid from
 * the domain, ...), every value checked against its range once more (it may have been
 * changed in memory since it was parsed) and the cross-key checks; and the step counts
 * that follow from the resolved times.
 *
 * Each failure gives one message and MPS_ERR_INPUT, naming the case file (or
 * "(defaults)") and each key's origin:
 *     FILE: geometry: geometry.centre_x = 3 m (line 2) lies outside the domain (allowed: ...)
 * (also "flow:", "time:", "mps:" and "catalyst:"). */
#include "case/config_internal.h"

#include <math.h>
#include <string.h>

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
		c->name[i] = config_name_char((unsigned char)base[i]) ? base[i] : '_';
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
static int centre_ok(const struct config *c, const char *file, struct report *rep,
		     size_t centre_off, size_t extent_off, int periodic, const char *lo_end,
		     const char *hi_end)
{
	const char *key = config_keys[key_at(centre_off)].name;
	const char *ext = config_keys[key_at(extent_off)].name;
	const double centre = real_at(c, centre_off), extent = real_at(c, extent_off);
	const double dx = config_dx(c), margin = 0.5 * c->d + c->re_l_over_dx * dx;
	const double gap = fmin(centre, extent - centre);
	const char *end = centre < extent - centre ? lo_end : hi_end;
	char msg[1024] = "";

	if (!(centre < extent)) {
		report_fail(rep, MPS_ERR_INPUT, "%s: geometry: geometry.%s = %g m (%s) lies outside "
			    "the domain (allowed: 0 < %s < geometry.%s = %g m (%s))", file, key,
			    centre, where(c, centre_off).s, key, ext, extent,
			    where(c, extent_off).s);
		return 0;
	}
	if (periodic || gap >= margin - 1e-9 * dx)
		return 1;
	config_cat(msg, sizeof msg, "%s: geometry: geometry.%s = %g m (%s) is %g m from the %s: "
		   "the body would touch it (allowed: D/2 + re_l_over_dx dx = %g m or more from "
		   "both ends, ", file, key, centre, where(c, centre_off).s, gap, end, margin);
	if (extent < 2 * margin)
		config_cat(msg, sizeof msg, "impossible as geometry.%s = %g m (%s) < %g m)", ext,
			   extent, where(c, extent_off).s, 2 * margin);
	else
		config_cat(msg, sizeof msg, "%g <= %s <= %g m)", margin, key, extent - margin);
	report_fail(rep, MPS_ERR_INPUT, "%s", msg);
	return 0;
}

/* A periodic direction must hold the Laplacian stencil and its image without overlap. */
static int periodic_ok(const struct config *c, const char *file, struct report *rep,
		       size_t offset)
{
	const char *extent_key = config_keys[key_at(offset)].name;
	const double dx = config_dx(c), extent = real_at(c, offset);
	const int need = 2 * (int)ceil(c->re_l_over_dx) + 1;

	if (extent / dx >= need - 1e-9)
		return 1;
	report_fail(rep, MPS_ERR_INPUT, "%s: geometry: geometry.%s = %g m (%s) holds %g spacings "
		    "dx = %g m, too few for a periodic direction (allowed: %s >= (2 "
		    "ceil(re_l_over_dx) + 1) dx = %g m)", file, extent_key, extent,
		    where(c, offset).s, extent / dx, dx, extent_key, need * dx);
	return 0;
}

static const char *const zone_edge[4] = {"x0", "x1", "y0", "y1"};

/* Zone k's edge e (0-based) within [lo, hi] over D; else one message naming the key, its
 * origin, what bounds it and the allowed range. */
static int zone_edge_ok(const struct config *c, const char *file, struct report *rep, int k,
			int e, double lo, double hi, const char *bound, const char *why)
{
	const double v = c->zone_over_d[k][e];
	if (v >= lo - 1e-12 && v <= hi + 1e-12)
		return 1;
	char allowed[64];
	if (lo == -HUGE_VAL)
		snprintf(allowed, sizeof allowed, "zone%d_%s_over_d <= %.6g", k + 1, zone_edge[e], hi);
	else
		snprintf(allowed, sizeof allowed, "zone%d_%s_over_d >= %.6g", k + 1, zone_edge[e], lo);
	char margin[192];
	if (why)
		snprintf(margin, sizeof margin, "%s", why);
	else
		snprintf(margin, sizeof margin, "resolution.transition_over_dx = %g coarser spacings, "
			 "%s, plus one where the edge snaps toward it", c->transition_over_dx,
			 where(c, OFF(transition_over_dx)).s);
	report_fail(rep, MPS_ERR_INPUT, "%s: resolution: resolution.zone%d_%s_over_d = %g (%s) "
		    "puts zone %d's edge within its margin to %s (%s) (allowed: %s)", file, k + 1,
		    zone_edge[e], v, where(c, OFF(zone_over_d[k][e])).s, k + 1, bound, margin,
		    allowed);
	return 0;
}

/* The refined zones (docs/method.md 10): a transition no narrower than the kernel, the
 * finest D/dx within geometry.d_over_dx's range, each box the right way round, zone 1
 * inside the fluid (upstream of the outlet band), zone k + 1 inside zone k, the body inside
 * the finest with its wall layers, each with the transition's margin in the coarser
 * spacing. */
static int zones_ok(const struct config *c, const char *file, struct report *rep)
{
	const int levels = c->resolution_levels;
	if (levels == 0)
		return 1;
	const double D = c->d, t = c->transition_over_dx, dx0 = D / c->d_over_dx;
	if (t < c->re_l_over_dx) {
		report_fail(rep, MPS_ERR_INPUT, "%s: resolution: resolution.transition_over_dx = %g "
			    "(%s) is narrower than the kernel, mps.re_l_over_dx = %g (%s) (allowed: "
			    "transition_over_dx >= re_l_over_dx)", file, t,
			    where(c, OFF(transition_over_dx)).s, c->re_l_over_dx,
			    where(c, OFF(re_l_over_dx)).s);
		return 0;
	}
	if (c->d_over_dx * (1 << levels) > 400) {
		report_fail(rep, MPS_ERR_INPUT, "%s: resolution: resolution.levels = %d (%s) with "
			    "geometry.d_over_dx = %g (%s) puts D/dx = %g at the body (allowed: "
			    "d_over_dx 2^levels <= 400)", file, levels,
			    where(c, OFF(resolution_levels)).s, c->d_over_dx,
			    where(c, OFF(d_over_dx)).s, c->d_over_dx * (1 << levels));
		return 0;
	}
	for (int k = 0; k < levels; k++) {
		for (int e = 0; e < 4; e += 2) {
			if (c->zone_over_d[k][e] < c->zone_over_d[k][e + 1])
				continue;
			report_fail(rep, MPS_ERR_INPUT, "%s: resolution: resolution.zone%d_%s_over_d = "
				    "%g (%s) is not below resolution.zone%d_%s_over_d = %g (%s) "
				    "(allowed: %s < %s)", file, k + 1, zone_edge[e],
				    c->zone_over_d[k][e], where(c, OFF(zone_over_d[k][e])).s, k + 1,
				    zone_edge[e + 1], c->zone_over_d[k][e + 1],
				    where(c, OFF(zone_over_d[k][e + 1])).s, zone_edge[e], zone_edge[e + 1]);
			return 0;
		}
	}
	/* zone 1 in the fluid: from the piston's start to the outlet band, wall to wall. The
	 * margins hold after the zones' edges snap outward to the coarser level's cell edges
	 * (lattice.c; up to one coarser spacing): the transition plus one spacing (docs/method.md
	 * 10.5; with less a snapped zone 2.5 spacings from a no-slip wall put the wall's rows
	 * among the mixed ones and the Poiseuille flow 7.6 % off) */
	const double m1 = (t + 1.0) * dx0 / D, cx = c->centre_x / D, cy = c->centre_y / D;
	const double band = c->x_boundary == MPS_X_INFLOW_OUTFLOW ? c->outlet_band_over_dx * dx0 / D : 0;
	char what[96];
	if (!zone_edge_ok(c, file, rep, 0, 0, -cx + m1, HUGE_VAL, "the inlet", NULL) ||
	    !zone_edge_ok(c, file, rep, 0, 1, -HUGE_VAL, c->length / D - band - cx - m1,
			  c->x_boundary == MPS_X_INFLOW_OUTFLOW ? "the outlet band" : "the domain's end",
			  NULL) ||
	    !zone_edge_ok(c, file, rep, 0, 2, -cy + m1, HUGE_VAL, "the lower wall", NULL) ||
	    !zone_edge_ok(c, file, rep, 0, 3, -HUGE_VAL, c->height / D - cy - m1, "the upper wall",
			  NULL))
		return 0;
	for (int j = 1; j < levels; j++) {
		/* Zone j + 1 inside zone j with the transition in level j's spacing. Where the
		 * flow can carry level j + 1's particles out of zone j + 1 (every edge but the
		 * upstream one of an inflow channel), zone j's edge also lies beyond those strays'
		 * reach (physics/refine.h): k_max (l_{j+1} + l_{j-1})/2 + 2 l_{j-1} from the edge a
		 * stray leaves the fluid, so that a block leaving zone j + 1 has four spacings of
		 * level j to merge first (candidates from half a spacing, strays by nearness from
		 * two, one to meet, one where zone j + 1 snaps outward). With zone 2's upper edge
		 * at 2 D and zone 1's at 2.5 D (0.5 D; this margin 0.95 D at D/dx 6.25 / 12.5 / 25)
		 * the Re = 200 wake blew up 50 steps after --init-from at zone 2's downstream
		 * corner (docs/stability.md). */
		const double lj = dx0 / (1 << j), m2 = (t + 1.0) * lj / D;
		const double k = fmax(c->re_l_over_dx, fmax(c->re_n_over_dx, c->re_g_over_dx));
		const double ms = (config_stray_reach(k, lj / 2, 2 * lj) + 4.0 * lj) / D;
		char why[192];
		snprintf(why, sizeof why, "the strays' reach k_max (l_%d + l_%d)/2 + 2 l_%d and "
			 "four spacings of level %d to merge, %.4g D with k_max = %g", j + 1, j - 1,
			 j - 1, j, ms, k);
		for (int e = 0; e < 4; e++) {
			const int upper = e % 2;
			const int out = e > 0 || c->x_boundary != MPS_X_INFLOW_OUTFLOW;
			const double m = out ? fmax(m2, ms) : m2;
			snprintf(what, sizeof what, "zone %d's %s edge", j, zone_edge[e]);
			if (!zone_edge_ok(c, file, rep, j, e,
					  upper ? -HUGE_VAL : c->zone_over_d[j - 1][e] + m,
					  upper ? c->zone_over_d[j - 1][e] - m : HUGE_VAL, what,
					  out && ms > m2 ? why : NULL))
				return 0;
		}
	}
	if (c->body == MPS_BODY_SQUARE) {
		/* the body and its wall layers at the finest level, the transition beyond them */
		const int f = levels - 1;
		const double dxf = dx0 / (1 << levels), mb = 0.5 + (c->wall_layers * dxf + t * 2 * dxf) / D;
		for (int e = 0; e < 4; e++) {
			const int upper = e % 2;
			if (!zone_edge_ok(c, file, rep, f, e, upper ? mb : -HUGE_VAL,
					  upper ? HUGE_VAL : -mb, "the body's wall layers", NULL))
				return 0;
		}
	}
	return 1;
}

enum mps_status config_finish(struct config *c, struct report *rep)
{
	const char *file = c->path[0] ? c->path : "(defaults)";
	char text[128], allowed[512];
	const char *why;

	if (is_set(c, OFF(re))) {
		if (is_set(c, OFF(u)))
			return report_fail(rep, MPS_ERR_INPUT, "%s: flow: flow.re = %g (%s) and flow.u "
					   "= %g m/s (%s) are both set (allowed: one of them; the "
					   "other follows from D and nu)", file, c->re,
					   where(c, OFF(re)).s, c->u, where(c, OFF(u)).s);
		c->u = c->re * c->nu / c->d;
	}
	c->re = c->u * c->d / c->nu;
	const double D = c->d, U = c->u;
	if (!(U > 0) && !(c->dt > 0))
		return report_fail(rep, MPS_ERR_INPUT, "%s: time: flow.u = %g m/s (%s) needs a fixed "
				   "step, but time.dt = %g s (%s) (allowed: flow.u > 0, or time.dt "
				   "> 0)", file, U, where(c, OFF(u)).s, c->dt, where(c, OFF(dt)).s);
	if (!is_set(c, OFF(name)))
		derive_name(c);
	if (!is_set(c, OFF(t_end))) {
		if (!(U > 0))
			return report_fail(rep, MPS_ERR_INPUT, "%s: time: time.t_end must be set as "
					   "flow.u = 0 (%s) (allowed: t_end > 0 s; its default 50 "
					   "D/U needs U > 0)", file, where(c, OFF(u)).s);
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
	if (!is_set(c, OFF(cfl_developed_from)))
		c->cfl_developed_from = U > 0 ? 10 * D / U : 0;
	if (!is_set(c, OFF(catalyst_interval)))
		c->catalyst_interval = U > 0 ? D / U : c->t_end / 10;

	/* Values may have been changed in memory since they were parsed; derived ones are new. */
	for (size_t i = 0; i < NKEYS; i++) {
		why = NULL;
		if (key_valid(&config_keys[i], c, &why))
			continue;
		key_format(&config_keys[i], c, text, sizeof text);
		key_allowed_text(&config_keys[i], allowed, sizeof allowed);
		return report_fail(rep, MPS_ERR_INPUT, "%s: key '%s.%s' = %s (%s): %s (allowed: %s)",
				   file, config_keys[i].section, config_keys[i].name, text,
				   where(c, config_keys[i].offset).s, why, allowed);
	}

	/* the body spans whole spacings of the finest level (with zones the coarsest may not) */
	const double nd_body = c->d_over_dx * (double)(1 << c->resolution_levels);
	if (fabs(nd_body - round(nd_body)) >= 1e-9 && c->resolution_levels == 0)
		return report_fail(rep, MPS_ERR_INPUT, "%s: geometry: geometry.d_over_dx = %.17g (%s) "
				   "must be a whole number, the body spans whole spacings (allowed: "
				   "whole number in [2, 400])", file, c->d_over_dx,
				   where(c, OFF(d_over_dx)).s);
	if (fabs(nd_body - round(nd_body)) >= 1e-9)
		return report_fail(rep, MPS_ERR_INPUT, "%s: geometry: geometry.d_over_dx = %.12g (%s) "
				   "with resolution.levels = %d (%s) puts D/dx = %.12g at the body, "
				   "which must be a whole number: the body spans whole spacings of the "
				   "finest level (allowed: d_over_dx 2^levels a whole number)", file,
				   c->d_over_dx, where(c, OFF(d_over_dx)).s, c->resolution_levels,
				   where(c, OFF(resolution_levels)).s, nd_body);
	for (int g = 0; g < 2; g++) {
		const double re = g ? c->re_g_over_dx : c->re_n_over_dx;
		const char *key = g ? "re_g_over_dx" : "re_n_over_dx";

		if (re > c->re_l_over_dx)
			return report_fail(rep, MPS_ERR_INPUT, "%s: mps: mps.%s = %g (%s) exceeds "
					   "mps.re_l_over_dx = %g (%s) (allowed: %s <= re_l_over_dx)",
					   file, key, re,
					   where(c, g ? OFF(re_g_over_dx) : OFF(re_n_over_dx)).s,
					   c->re_l_over_dx, where(c, OFF(re_l_over_dx)).s, key);
	}
	if (c->cfl_developed > 0 && (!(U > 0) || c->dt > 0))
		return report_fail(rep, MPS_ERR_INPUT, "%s: time: time.cfl_developed = %g (%s) needs "
				   "the step from the Courant number, but time.dt = %g s (%s) and flow.u "
				   "= %g m/s (allowed: time.cfl_developed = 0, or time.dt = 0 and U > 0)",
				   file, c->cfl_developed, where(c, OFF(cfl_developed)).s, c->dt,
				   where(c, OFF(dt)).s, U);
	if (c->source_cfl > 0 && !(U > 0))
		return report_fail(rep, MPS_ERR_INPUT, "%s: mps: mps.source_cfl = %g (%s) needs a "
				   "velocity scale, but flow.u = %g m/s (allowed: mps.source_cfl = 0, "
				   "or U > 0)", file, c->source_cfl, where(c, OFF(source_cfl)).s, U);
	if (c->cfl_developed > 0 && c->means_start < c->cfl_developed_from - 1e-9 * c->t_end)
		return report_fail(rep, MPS_ERR_INPUT, "%s: time: means.start = %g s (%s) comes before "
				   "the step changes at time.cfl_developed_from = %g s (%s): the time "
				   "means weight every sample alike, so they need one step (allowed: "
				   "means.start >= time.cfl_developed_from)", file, c->means_start,
				   where(c, OFF(means_start)).s, c->cfl_developed_from,
				   where(c, OFF(cfl_developed_from)).s);
	if ((c->x_boundary == MPS_X_PERIODIC && !periodic_ok(c, file, rep, OFF(length))) ||
	    (c->y_boundary == MPS_Y_PERIODIC && !periodic_ok(c, file, rep, OFF(height))))
		return MPS_ERR_INPUT;
	if (!centre_ok(c, file, rep, OFF(centre_x), OFF(length), c->x_boundary == MPS_X_PERIODIC,
		       "inlet at x = 0", "outlet at x = length") ||
	    !centre_ok(c, file, rep, OFF(centre_y), OFF(height), c->y_boundary == MPS_Y_PERIODIC,
		       "wall at y = 0", "wall at y = height"))
		return MPS_ERR_INPUT;
	if (!zones_ok(c, file, rep))
		return MPS_ERR_INPUT;
	return pipelines_finish(c, file, rep);
}


enum mps_status config_steppable(const struct config *c, struct report *rep)
{
	if (c->resolution_levels == 0)
		return MPS_OK;
	/* what the time step takes with zones (docs/method.md 10.7): the standard PPE matrix
	 * (the one with a radius and volume per particle) and the divergence source */
	const char *need = NULL;
	size_t key = 0;
	if (c->ppe_laplacian != MPS_LAP_STANDARD)
		need = "mps.ppe_laplacian = standard", key = OFF(ppe_laplacian);
	else if (c->ppe_source != MPS_SRC_DIVERGENCE || c->ppe_ecs)
		need = "mps.ppe_source = divergence and mps.ppe_ecs = 0",
		key = c->ppe_ecs ? OFF(ppe_ecs) : OFF(ppe_source);
	if (!need)
		return MPS_OK;
	return report_fail(rep, MPS_ERR_INPUT, "%s: resolution: resolution.levels = %d (%s): the "
			   "time step takes refined zones with the standard PPE and the divergence "
			   "source (docs/method.md 10.7); the case's %s.%s (%s) is not (allowed with "
			   "zones: %s)", c->path[0] ? c->path : "(defaults)", c->resolution_levels,
			   where(c, OFF(resolution_levels)).s, config_keys[key_at(key)].section,
			   config_keys[key_at(key)].name, where(c, key).s, need);
}

long config_every_steps(double interval, double dt)
{
	if (interval <= 0.0)
		return 0;
	long k = lround(interval / dt);
	return k < 1 ? 1 : k;
}
