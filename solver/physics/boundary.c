/* boundary.c - walls, piston inflow, outflow and the outlet band (docs/method.md section 4;
 * see boundary.h). */
#include "physics/boundary.h"

#include <math.h>
#include <stdlib.h>

#include "physics/kernel.h"
#include "physics/operators.h"
#include "physics/ppe.h"

void boundary_wall_velocities(const struct domain *dom, const struct particles *p,
			      const struct neighbours *nb, double *wall_u, double *wall_v)
{
	const int mirror = dom->cfg.noslip == MPS_NOSLIP_MIRROR;
	const int noslip_side = dom->cfg.y_boundary == MPS_Y_NOSLIP;
	const double on_line = 1e-6 * dom->geo.dx;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++) {
		wall_u[i] = wall_v[i] = 0.0;
		int noslip = (p->wall[i] == MPS_WALL_SIDE && noslip_side) || p->wall[i] == MPS_WALL_BODY;
		if (p->type[i] == MPS_FLUID || p->type[i] == MPS_GHOST || !noslip || !mirror ||
		    p->depth[i] <= on_line)
			continue;
		/* the odd extension across the wall line: u_k = -u~(mirror image of k); on the
		 * line itself (depth 0: side-wall W1, body W1 under body_surface = w1; older
		 * checkpoints hold round-off there) u_k = 0 */
		double mx = p->x[i] - 2.0 * p->depth[i] * p->nx[i];
		double my = p->y[i] - 2.0 * p->depth[i] * p->ny[i];
		uint32_t buf[256];
		const double re = dom->re_g * (p->l[i] / dom->geo.dx); /* at the wall's own spacing */
		size_t m = neighbours_query(nb, p, mx, my, re, buf, 256);
		if (m > 256)
			m = 256;
		double sw = 0.0, su = 0.0, sv = 0.0;
		for (size_t k = 0; k < m; k++) {
			uint32_t j = buf[k];
			if (p->type[j] != MPS_FLUID)
				continue;
			double ddx, ddy;
			neighbours_separation(nb, p->x[j] - mx, p->y[j] - my, &ddx, &ddy);
			double w = kernel_w(sqrt(ddx * ddx + ddy * ddy), re);
			sw += w, su += w * p->u[j], sv += w * p->v[j];
		}
		if (sw > 0.0)
			wall_u[i] = -su / sw, wall_v[i] = -sv / sw;
	}
}

void boundary_roles(const struct domain *dom, const struct particles *p, double piston_front,
		    uint8_t *role)
{
	const int inflow = dom->cfg.x_boundary == MPS_X_INFLOW_OUTFLOW;
	const double tol = 1e-9 * dom->geo.dx;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++) {
		uint8_t r = PPE_NONE;
		if (p->type[i] == MPS_FLUID) {
			r = p->out[i] ? PPE_DIRICHLET : PPE_UNKNOWN;
		} else if (p->type[i] == MPS_WALL1) {
			r = PPE_UNKNOWN;
			if (inflow && p->wall[i] == MPS_WALL_SIDE) {
				if (p->x[i] > dom->geo.band_start)
					r = PPE_DIRICHLET;
				else if (p->x[i] < piston_front - tol)
					r = PPE_NONE;
			}
		}
		role[i] = r;
	}
}

/* The dummy pressure's pair weight (a Shepard average). */
static inline double shepard_term(double r2, double re) { return kernel_w(sqrt(r2), re); }

void boundary_dummy_pressure(const struct domain *dom, struct particles *p,
			     const struct neighbours *nb, const uint8_t *role)
{
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] == MPS_FLUID || p->type[i] == MPS_GHOST || role[i] != PPE_NONE)
			continue;
		const double re = dom->re_g * (p->l[i] / dom->geo.dx); /* at its own spacing */
		double sw = 0.0, sp = 0.0;
		NEIGHBOURS_PAIRS(q, nb, p, i, re, role[q.j] != PPE_NONE)
		{
			double w = shepard_term(q.r2, re);
			sw += w, sp += w * p->p[q.j];
		}
		p->p[i] = sw > 0.0 ? sp / sw : dom->cfg.p_out;
	}
}

void boundary_flag_band(const struct domain *dom, struct particles *p)
{
	for (size_t i = 0; i < p->count; i++)
		p->out[i] = p->type[i] == MPS_FLUID && p->x[i] > dom->geo.band_start;
}

static void to_ghost(const struct domain *dom, struct particles *p, const struct box *b, size_t i)
{
	p->type[i] = MPS_GHOST;
	p->out[i] = 0;
	p->u[i] = p->v[i] = p->p[i] = p->n[i] = 0.0;
	p->x[i] = b->x0 - 10.0 * dom->geo.dx;
	p->y[i] = b->y0 - 10.0 * dom->geo.dx;
}

long boundary_escape_limit(const struct domain *dom)
{
	return (long)fmax(10.0, 1e-3 * (double)dom->geo.n_fluid0);
}

enum mps_status boundary_update(const struct domain *dom, struct particles *p,
				const struct neighbours *nb, double U, struct counters *ctr,
				struct boundary_events *ev, struct report *rep)
{
	const struct geometry *g = &dom->geo;
	const struct box *b = &nb->box;
	const int inflow = dom->cfg.x_boundary == MPS_X_INFLOW_OUTFLOW;
	const int walls_y = !b->periodic_y;
	const int body = dom->cfg.body == MPS_BODY_SQUARE;
	const double half = g->body_half; /* entering the body: crossing its W1 ring */
	size_t escapes = 0;
	ev->last_escape[0] = 0;
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] != MPS_FLUID)
			continue;
		if (b->periodic_x)
			p->x[i] -= b->lx * floor((p->x[i] - b->x0) / b->lx);
		if (b->periodic_y)
			p->y[i] -= b->ly * floor((p->y[i] - b->y0) / b->ly);
		if (inflow && p->x[i] > g->x_max) {
			to_ghost(dom, p, b, i); /* outflow */
			continue;
		}
		int escaped = (inflow && p->x[i] < ctr->piston_front) ||
			      (walls_y && (p->y[i] < g->y_wall_lo || p->y[i] > g->y_wall_hi)) ||
			      (body && fabs(p->x[i] - dom->cfg.centre_x) < half &&
			       fabs(p->y[i] - dom->cfg.centre_y) < half);
		if (escaped) {
			snprintf(ev->last_escape, sizeof ev->last_escape,
				 "step %ld: fluid particle id %lld entered a wall or the body at (%.6g, %.6g) m",
				 ctr->step + 1, (long long)p->id[i], p->x[i], p->y[i]);
			to_ghost(dom, p, b, i);
			escapes++;
		}
	}
	ev->escapes = escapes;
	ctr->escapes_total += (long)escapes;

	size_t refills = 0, cursor = 0;
	while (inflow && ctr->piston_s >= g->dx * (1.0 - 1e-12)) {
		for (size_t i = 0; i < p->count; i++)
			if (p->wall[i] == MPS_WALL_PISTON)
				p->x[i] -= g->dx;
		ctr->piston_front -= g->dx;
		ctr->piston_s -= g->dx;
		double xnew = ctr->piston_front + g->dx;
		for (size_t k = 0; k < g->n_col; k++) {
			while (cursor < p->count && p->type[cursor] != MPS_GHOST)
				cursor++;
			if (cursor == p->count) {
				return report_fail(rep, MPS_ERR_CAPACITY,
						   "step %ld: the ghost pool is empty (capacity %zu "
						   "particles); raise limits.pool_margin",
						   ctr->step + 1, p->capacity);
			}
			size_t i = cursor;
			/* warm-start pressure: that of the nearest fluid particle */
			uint32_t buf[128];
			size_t m = neighbours_query(nb, p, xnew, g->row_y[k], dom->re_l, buf, 128);
			double best = HUGE_VAL, pb = dom->cfg.p_out;
			for (size_t q = 0; q < m && q < 128; q++) {
				uint32_t j = buf[q];
				if (p->type[j] != MPS_FLUID)
					continue;
				double ddx = p->x[j] - xnew, ddy = p->y[j] - g->row_y[k];
				if (ddx * ddx + ddy * ddy < best)
					best = ddx * ddx + ddy * ddy, pb = p->p[j];
			}
			p->type[i] = MPS_FLUID;
			p->x[i] = xnew, p->y[i] = g->row_y[k];
			p->u[i] = U, p->v[i] = 0.0, p->p[i] = pb, p->n[i] = dom->n0_n;
			p->l[i] = g->dx; /* a merge's leftover holds 0 */
			p->id[i] = ctr->next_id++;
		}
		refills++;
	}
	ev->refills = refills;
	ctr->refills_total += (long)refills;
	if (inflow)
		boundary_flag_band(dom, p);
	return MPS_OK;
}
