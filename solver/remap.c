/* remap.c - start a run from another run's state at a different resolution (see remap.h). */
#include "remap.h"

#include <math.h>
#include <stdlib.h>

#include "io/checkpoint.h"
#include "physics/kernel.h"

enum mps_status remap_fields(const struct particles *src, const struct neighbours *nb,
			     double radius, struct particles *dst, struct remap_counts *counts)
{
	struct remap_counts n = {0};
	const size_t cap = nb->max_per * 4;
	uint32_t *buf = malloc(cap * sizeof *buf);
	if (!buf)
		return MPS_ERR_SYSTEM;
	for (size_t i = 0; i < dst->count; i++) {
		if (dst->type[i] != MPS_FLUID)
			continue;
		const double x = dst->x[i], y = dst->y[i];
		size_t found = neighbours_query(nb, src, x, y, radius, buf, cap);
		found = found < cap ? found : cap;
		/* moment matrix of the normalised offsets (1, xi, eta), weights W(r; radius) */
		double m00 = 0, m01 = 0, m02 = 0, m11 = 0, m12 = 0, m22 = 0;
		for (size_t q = 0; q < found; q++) {
			const uint32_t j = buf[q];
			if (src->type[j] != MPS_FLUID)
				continue;
			double ox, oy;
			neighbours_separation(nb, src->x[j] - x, src->y[j] - y, &ox, &oy);
			const double w = kernel_w(sqrt(ox * ox + oy * oy), radius);
			const double xi = ox / radius, eta = oy / radius;
			m00 += w, m01 += w * xi, m02 += w * eta;
			m11 += w * xi * xi, m12 += w * xi * eta, m22 += w * eta * eta;
		}
		/* first row of the inverse, by cofactors (M is symmetric) */
		const double c0 = m11 * m22 - m12 * m12, c1 = m02 * m12 - m01 * m22,
			     c2 = m01 * m12 - m02 * m11;
		const double det = m00 * c0 + m01 * c1 + m02 * c2, tr = m00 + m11 + m22;
		const int linear = m00 > 0 && det > 1e-6 * tr * tr * tr;
		double su = 0, sv = 0, sp = 0, sw = 0;
		for (size_t q = 0; q < found && m00 > 0; q++) {
			const uint32_t j = buf[q];
			if (src->type[j] != MPS_FLUID)
				continue;
			double ox, oy;
			neighbours_separation(nb, src->x[j] - x, src->y[j] - y, &ox, &oy);
			double w = kernel_w(sqrt(ox * ox + oy * oy), radius);
			if (linear)
				w *= (c0 + c1 * ox / radius + c2 * oy / radius) / det;
			su += w * src->u[j], sv += w * src->v[j], sp += w * src->p[j], sw += w;
		}
		if (m00 > 0) {
			/* the linear weights sum to one exactly (up to round-off); Shepard's by division */
			const double norm = linear ? 1.0 : sw;
			dst->u[i] = su / norm, dst->v[i] = sv / norm, dst->p[i] = sp / norm;
			if (linear)
				n.linear++;
			else
				n.shepard++;
			continue;
		}
		/* nothing within radius: the nearest source fluid particle within the cut-off */
		found = neighbours_query(nb, src, x, y, nb->cutoff, buf, cap);
		found = found < cap ? found : cap;
		double best = INFINITY;
		size_t jb = SIZE_MAX;
		for (size_t q = 0; q < found; q++) {
			const uint32_t j = buf[q];
			double ox, oy;
			neighbours_separation(nb, src->x[j] - x, src->y[j] - y, &ox, &oy);
			if (src->type[j] == MPS_FLUID && ox * ox + oy * oy < best)
				best = ox * ox + oy * oy, jb = j;
		}
		if (jb != SIZE_MAX) {
			dst->u[i] = src->u[jb], dst->v[i] = src->v[jb], dst->p[i] = src->p[jb];
			n.nearest++;
		} else {
			dst->u[i] = dst->v[i] = dst->p[i] = 0.0;
			n.empty++;
		}
	}
	free(buf);
	if (counts)
		*counts = n;
	return MPS_OK;
}

enum mps_status remap_from_checkpoint(struct sim *s, const char *path, struct remap_counts *counts,
				      struct report *r)
{
	struct checkpoint_info ck;
	enum mps_status rc = checkpoint_peek(path, &ck, r);
	if (rc != MPS_OK)
		return rc;
	const double t = ck.time;
	/* the source: the same case at the checkpoint's resolution, time step, radii and wall
	 * layers (only its fluid particles are read from; the run keeps its own) */
	struct config c = s->dom.cfg;
	c.d_over_dx = ck.d_over_dx, c.dt = ck.dt;
	c.re_n_over_dx = ck.re_n_over_dx, c.re_g_over_dx = ck.re_g_over_dx;
	c.re_l_over_dx = ck.re_l_over_dx, c.wall_layers = ck.wall_layers;
	c.resolution_levels = 0; /* a uniform run's state, into this run's zones if it has them */
	struct sim *src = NULL;
	if ((rc = sim_create(&c, &src, r)) != MPS_OK)
		return report_fail(r, rc, "%s: cannot set up the case at the checkpoint's D/dx = %g, "
				   "dt = %g s", path, ck.d_over_dx, ck.dt);
	int64_t *snaps = NULL;
	size_t n_snap = 0;
	rc = checkpoint_read(path, src, &snaps, &n_snap, NULL, 0, r);
	free(snaps);
	if (rc != MPS_OK)
		report_fail(r, rc, "%s: --init-from takes a uniform run's checkpoint of the same "
			    "domain, body and boundaries; D/dx, dt, radii, wall layers and this "
			    "run's zones may differ", path);
	size_t worst = 0;
	if (rc == MPS_OK && (rc = neighbours_build(src->nb, src->p, &worst)) != MPS_OK) {
		if (rc == MPS_ERR_SYSTEM)
			report_fail(r, rc, "%s: no memory for the checkpoint's neighbour lists", path);
		else
			report_fail(r, rc, "%s: too many neighbours round particle %lld of the "
				    "checkpoint", path, (long long)src->p->id[worst]);
	}
	if (rc == MPS_OK) {
		if ((rc = remap_fields(src->p, src->nb, 2.1 * src->dom.geo.dx, s->p, counts)) != MPS_OK)
			report_fail(r, rc, "%s: no memory for the remap", path);
		s->counters.step = stepping_nearest(&s->dom.steps, t);
	}
	sim_destroy(&src);
	return rc;
}
