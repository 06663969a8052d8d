/* boundary.c - walls, piston inflow, outflow and the outlet band (design note section 4).
 *
 * Lattice (section 1): nodes at x_c + (i + o) dx, y_c + (j + o) dx with o = 1/2 for odd D/dx
 * and 0 for even, so that body faces lie on lattice lines. Side-wall W1 rows and the initial
 * piston front snap to the nearest lattice line at or outside their nominal position; the
 * outlet x_exit = length is only a threshold. Periodic directions hold round(L/dx) lattice
 * lines, the period then being that many spacings. */
#include "physics/boundary.h"

#include <math.h>
#include <stdlib.h>

#include "physics/kernel.h"
#include "physics/operators.h"

static double line(double c, double o, double dx, long i) { return c + ((double)i + o) * dx; }
static long at_or_below(double v, double c, double o, double dx)
{
	return (long)floor((v - c) / dx - o + 1e-9);
}
static long at_or_above(double v, double c, double o, double dx)
{
	return (long)ceil((v - c) / dx - o - 1e-9);
}

static uint64_t xorshift(uint64_t *st)
{
	uint64_t x = *st;
	x ^= x << 13, x ^= x >> 7, x ^= x << 17;
	return *st = x;
}

static double uniform_pm1(uint64_t *st)
{
	return 2.0 * ((double)(xorshift(st) >> 11) / 9007199254740992.0) - 1.0;
}

/* Lay out (or, with p == NULL, only count) every particle. */
struct layout {
	long c0, c1;     /* fluid columns */
	long r0, r1;     /* fluid rows */
	long pf;         /* piston front column (inflow_outflow) */
	long w0, w1;     /* side-wall columns */
	int walls_y, inflow;
};

static size_t lay_out(struct sim *s, const struct layout *l, struct particles *p, size_t *nf,
		      size_t *nw1, size_t *nwd)
{
	const struct config *c = &s->cfg;
	const double dx = s->geo.dx, o = s->geo.offset;
	const int layers = c->wall_layers;
	size_t k = 0;
	*nf = *nw1 = *nwd = 0;
#define ADD(X, Y, T, W, NX, NY, DEPTH)                                                     \
	do {                                                                               \
		if (p) {                                                                   \
			size_t ix_;                                                        \
			if (particles_add(p, (X), (Y), (T), (W), &ix_) != MPS_OK)          \
				return (size_t)-1;                                         \
			p->nx[ix_] = (NX), p->ny[ix_] = (NY), p->depth[ix_] = (DEPTH);     \
		}                                                                          \
		k++;                                                                       \
		if ((T) == MPS_FLUID)                                                      \
			(*nf)++;                                                           \
		else if ((T) == MPS_WALL1)                                                 \
			(*nw1)++;                                                          \
		else                                                                       \
			(*nwd)++;                                                          \
	} while (0)
	const double half = s->geo.body_half, gap = s->geo.body_gap, eps = 1e-6 * dx;
	const int body = c->body == MPS_BODY_SQUARE;
	for (long i = l->c0; i <= l->c1; i++)
		for (long j = l->r0; j <= l->r1; j++) {
			double x = line(c->centre_x, o, dx, i), y = line(c->centre_y, o, dx, j);
			double ax = half - fabs(x - c->centre_x), ay = half - fabs(y - c->centre_y);
			if (!body || ax < -eps || ay < -eps) {
				ADD(x, y, MPS_FLUID, MPS_WALL_NONE, 0.0, 0.0, 0.0);
				continue;
			}
			/* the square: W1 on the ring, WD inside. The normal points into the body
			 * from its nearest face (the side-wall convention: from fluid into wall),
			 * depth = distance behind that face, gap + distance behind the ring (ties:
			 * the x face). A W1 corner on the faces (w1) takes no normal (the normal is
			 * used by the divergence, Step 4); one dx/2 inside both faces (half_out)
			 * takes the diagonal, depth gap sqrt 2, so that its mirror image (the
			 * no-slip velocity) is its reflection through the body's corner. */
			enum mps_type t = (ax < eps || ay < eps) ? MPS_WALL1 : MPS_DUMMY;
			int xface = ax <= ay + eps;
			double sx = x > c->centre_x ? -1.0 : 1.0, sy = y > c->centre_y ? -1.0 : 1.0;
			double nx = xface ? sx : 0.0, ny = xface ? 0.0 : sy;
			double depth = gap + (t == MPS_WALL1 ? 0.0 : xface ? ax : ay);
			if (ax < eps && ay < eps) {
				nx = ny = 0.0;
				if (gap > 0.0) {
					nx = sx * sqrt(0.5), ny = sy * sqrt(0.5);
					depth = gap * sqrt(2.0);
				}
			}
			ADD(x, y, t, MPS_WALL_BODY, nx, ny, depth);
		}
	if (l->inflow)
		for (int q = 0; q < layers; q++)
			for (long j = l->r0; j <= l->r1; j++)
				ADD(line(c->centre_x, o, dx, l->pf - q), line(c->centre_y, o, dx, j),
				    q == 0 ? MPS_WALL1 : MPS_DUMMY, MPS_WALL_PISTON, -1.0, 0.0,
				    q * dx);
	if (l->walls_y) {
		double ylo = line(c->centre_y, o, dx, l->r0 - 1);
		double yhi = line(c->centre_y, o, dx, l->r1 + 1);
		for (long i = l->w0; i <= l->w1; i++)
			for (int q = 0; q < layers; q++) {
				enum mps_type t = q == 0 ? MPS_WALL1 : MPS_DUMMY;
				double x = line(c->centre_x, o, dx, i);
				ADD(x, ylo - q * dx, t, MPS_WALL_SIDE, 0.0, -1.0, q * dx);
				ADD(x, yhi + q * dx, t, MPS_WALL_SIDE, 0.0, 1.0, q * dx);
			}
	}
#undef ADD
	return k;
}

enum mps_status boundary_build(struct sim *s, FILE *err)
{
	const struct config *c = &s->cfg;
	struct geometry *g = &s->geo;
	const double dx = config_dx(c);
	const long nd = lround(c->d_over_dx);
	/* the body's faces (w1) or its W1 ring (half_out, dx/2 inside them) on lattice lines */
	const int half_out = c->body == MPS_BODY_SQUARE && c->body_surface == MPS_SURFACE_HALF_OUT;
	const double o = ((nd % 2) != half_out) ? 0.5 : 0.0;
	const long margin = (long)ceil(s->re_max / dx);
	const int layers = c->wall_layers;
	struct box box = {0};
	struct layout l = {0};
	g->dx = dx, g->offset = o;
	g->body_gap = half_out ? 0.5 * dx : 0.0;
	g->body_half = 0.5 * c->d - g->body_gap;
	l.walls_y = c->y_boundary != MPS_Y_PERIODIC;
	l.inflow = c->x_boundary == MPS_X_INFLOW_OUTFLOW;
	if (l.inflow && !l.walls_y) {
		fprintf(err, "%s: geometry: x_boundary = inflow_outflow needs side walls "
			     "(y_boundary = slip_wall or noslip_wall)\n", c->name);
		return MPS_ERR_INPUT;
	}
	/* y: rows */
	if (l.walls_y) {
		long jl = at_or_below(0.0, c->centre_y, o, dx);
		long jh = at_or_above(c->height, c->centre_y, o, dx);
		l.r0 = jl + 1, l.r1 = jh - 1;
		g->y_wall_lo = line(c->centre_y, o, dx, jl);
		g->y_wall_hi = line(c->centre_y, o, dx, jh);
		box.y0 = line(c->centre_y, o, dx, jl - (layers - 1)) - dx;
		box.ly = line(c->centre_y, o, dx, jh + (layers - 1)) + dx - box.y0;
	} else {
		long j0 = at_or_above(0.0, c->centre_y, o, dx), m = lround(c->height / dx);
		l.r0 = j0, l.r1 = j0 + m - 1;
		box.periodic_y = 1;
		box.y0 = line(c->centre_y, o, dx, j0) - 0.5 * dx;
		box.ly = (double)m * dx;
		g->y_wall_lo = box.y0, g->y_wall_hi = box.y0 + box.ly;
	}
	/* x: columns */
	if (l.inflow) {
		l.pf = at_or_below(0.0, c->centre_x, o, dx);
		l.c0 = l.pf + 1;
		l.c1 = at_or_above(c->length, c->centre_x, o, dx);
		while (line(c->centre_x, o, dx, l.c1) >= c->length)
			l.c1--;
		l.w0 = l.pf - (layers - 1) - margin - 1;
		l.w1 = l.c1 + margin + 2;
		g->piston_front0 = line(c->centre_x, o, dx, l.pf);
		g->x_min = line(c->centre_x, o, dx, l.c0);
		g->x_max = c->length;
		box.x0 = line(c->centre_x, o, dx, l.w0) - dx;
		box.lx = line(c->centre_x, o, dx, l.w1) + dx - box.x0;
	} else {
		long i0 = at_or_above(0.0, c->centre_x, o, dx), m = lround(c->length / dx);
		l.c0 = i0, l.c1 = i0 + m - 1, l.w0 = l.c0, l.w1 = l.c1;
		box.periodic_x = 1;
		box.x0 = line(c->centre_x, o, dx, i0) - 0.5 * dx;
		box.lx = (double)m * dx;
		g->x_min = box.x0, g->x_max = box.x0 + box.lx;
	}
	g->band_start = l.inflow ? g->x_max - c->outlet_band_over_dx * dx : HUGE_VAL;
	g->n_col = (size_t)(l.r1 - l.r0 + 1);
	g->row_y = malloc(g->n_col * sizeof(double));
	if (!g->row_y)
		return MPS_ERR_SYSTEM;
	for (long j = l.r0; j <= l.r1; j++)
		g->row_y[j - l.r0] = line(c->centre_y, o, dx, j);

	size_t nf, nw1, nwd;
	size_t n = lay_out(s, &l, NULL, &nf, &nw1, &nwd);
	g->n_fluid0 = nf, g->n_wall1 = nw1, g->n_dummy = nwd;
	g->n_pool = l.inflow ? (size_t)ceil(c->pool_margin * (double)g->n_col + 0.01 * (double)nf)
			     : 0;
	enum mps_status rc = particles_create(n + g->n_pool, &s->p);
	if (rc != MPS_OK)
		return rc;
	if (lay_out(s, &l, s->p, &nf, &nw1, &nwd) != n)
		return MPS_ERR_CAPACITY;
	struct particles *p = s->p;
	for (size_t k = 0; k < g->n_pool; k++) {
		size_t ix;
		if (particles_add(p, box.x0 - 10.0 * dx, box.y0 - 10.0 * dx, MPS_GHOST,
				  MPS_WALL_NONE, &ix) != MPS_OK)
			return MPS_ERR_CAPACITY;
	}
	s->next_id = (int64_t)p->count;
	s->piston_front = g->piston_front0;
	s->piston_s = 0.0;

	/* initial velocity and pressure */
	uint64_t rng = 0x9E3779B97F4A7C15ull ^ (uint64_t)c->seed;
	const double two_pi = 6.283185307179586;
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] != MPS_FLUID)
			continue;
		if (c->initial == MPS_INIT_UNIFORM) {
			p->u[i] = c->u;
		} else if (c->initial == MPS_INIT_TAYLOR_GREEN) {
			double kx = two_pi / box.lx, ky = two_pi / box.ly;
			double xx = p->x[i] - box.x0, yy = p->y[i] - box.y0;
			p->u[i] = c->u * sin(kx * xx) * cos(ky * yy);
			p->v[i] = -c->u * cos(kx * xx) * sin(ky * yy);
			p->p[i] = 0.25 * c->rho * c->u * c->u * (cos(2 * kx * xx) + cos(2 * ky * yy));
		}
		if (c->perturb_over_dx > 0.0) {
			p->x[i] += c->perturb_over_dx * dx * uniform_pm1(&rng);
			p->y[i] += c->perturb_over_dx * dx * uniform_pm1(&rng);
		}
	}
	s->nb_box = box;
	return MPS_OK;
}

void boundary_wall_velocities(struct sim *s)
{
	const struct particles *p = s->p;
	const int mirror = s->cfg.noslip == MPS_NOSLIP_MIRROR;
	const int noslip_side = s->cfg.y_boundary == MPS_Y_NOSLIP;
	const double on_line = 1e-6 * s->geo.dx;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++) {
		s->uw[i] = s->vw[i] = 0.0;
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
		size_t m = neighbours_query(s->nb, p, mx, my, s->re_g, buf, 256);
		if (m > 256)
			m = 256;
		double sw = 0.0, su = 0.0, sv = 0.0;
		for (size_t k = 0; k < m; k++) {
			uint32_t j = buf[k];
			if (p->type[j] != MPS_FLUID)
				continue;
			double ddx, ddy;
			box_sep(&s->nb->box, p->x[j] - mx, p->y[j] - my, &ddx, &ddy);
			double w = kernel_w(sqrt(ddx * ddx + ddy * ddy), s->re_g);
			sw += w, su += w * p->u[j], sv += w * p->v[j];
		}
		if (sw > 0.0)
			s->uw[i] = -su / sw, s->vw[i] = -sv / sw;
	}
}

void boundary_roles(struct sim *s)
{
	const struct particles *p = s->p;
	const int inflow = s->cfg.x_boundary == MPS_X_INFLOW_OUTFLOW;
	const double tol = 1e-9 * s->geo.dx;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++) {
		uint8_t r = PPE_NONE;
		if (p->type[i] == MPS_FLUID) {
			r = p->out[i] ? PPE_DIRICHLET : PPE_UNKNOWN;
		} else if (p->type[i] == MPS_WALL1) {
			r = PPE_UNKNOWN;
			if (inflow && p->wall[i] == MPS_WALL_SIDE) {
				if (p->x[i] > s->geo.band_start)
					r = PPE_DIRICHLET;
				else if (p->x[i] < s->piston_front - tol)
					r = PPE_NONE;
			}
		}
		s->role[i] = r;
	}
}

void boundary_dummy_pressure(struct sim *s)
{
	struct particles *p = s->p;
	const double re2 = s->re_g * s->re_g;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] == MPS_FLUID || p->type[i] == MPS_GHOST || s->role[i] != PPE_NONE)
			continue;
		const uint32_t *li = neighbours_of(s->nb, i);
		double sw = 0.0, sp = 0.0;
		for (uint32_t k = 0, e = neighbours_span(s->nb, i, s->re_g); k < e; k++) {
			uint32_t j = li[k];
			if (s->role[j] == PPE_NONE)
				continue;
			double ddx, ddy;
			box_sep(&s->nb->box, p->x[j] - p->x[i], p->y[j] - p->y[i], &ddx, &ddy);
			double r2 = ddx * ddx + ddy * ddy;
			if (r2 >= re2)
				continue;
			double w = kernel_w(sqrt(r2), s->re_g);
			sw += w, sp += w * p->p[j];
		}
		p->p[i] = sw > 0.0 ? sp / sw : s->cfg.p_out;
	}
}

void boundary_flag_band(struct sim *s)
{
	struct particles *p = s->p;
	for (size_t i = 0; i < p->count; i++)
		p->out[i] = p->type[i] == MPS_FLUID && p->x[i] > s->geo.band_start;
}

static void to_ghost(struct sim *s, size_t i)
{
	struct particles *p = s->p;
	p->type[i] = MPS_GHOST;
	p->out[i] = 0;
	p->u[i] = p->v[i] = p->p[i] = p->n[i] = 0.0;
	p->x[i] = s->nb->box.x0 - 10.0 * s->geo.dx;
	p->y[i] = s->nb->box.y0 - 10.0 * s->geo.dx;
}

enum mps_status boundary_update(struct sim *s, double U)
{
	struct particles *p = s->p;
	const struct box *b = &s->nb->box;
	const int inflow = s->cfg.x_boundary == MPS_X_INFLOW_OUTFLOW;
	const int walls_y = !b->periodic_y;
	const int body = s->cfg.body == MPS_BODY_SQUARE;
	const double half = s->geo.body_half; /* entering the body: crossing its W1 ring */
	size_t escapes = 0;
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] != MPS_FLUID)
			continue;
		if (b->periodic_x)
			p->x[i] -= b->lx * floor((p->x[i] - b->x0) / b->lx);
		if (b->periodic_y)
			p->y[i] -= b->ly * floor((p->y[i] - b->y0) / b->ly);
		if (inflow && p->x[i] > s->geo.x_max) {
			to_ghost(s, i); /* outflow */
			continue;
		}
		int escaped = (inflow && p->x[i] < s->piston_front) ||
			      (walls_y && (p->y[i] < s->geo.y_wall_lo || p->y[i] > s->geo.y_wall_hi)) ||
			      (body && fabs(p->x[i] - s->cfg.centre_x) < half &&
			       fabs(p->y[i] - s->cfg.centre_y) < half);
		if (escaped) {
			snprintf(s->fail_message, sizeof s->fail_message,
				 "step %ld: fluid particle id %lld entered a wall or the body at (%.6g, %.6g) m",
				 s->step + 1, (long long)p->id[i], p->x[i], p->y[i]);
			to_ghost(s, i);
			escapes++;
		}
	}
	s->diag.escapes = escapes;
	s->escapes_total += (long)escapes;

	size_t refills = 0, cursor = 0;
	while (inflow && s->piston_s >= s->geo.dx * (1.0 - 1e-12)) {
		for (size_t i = 0; i < p->count; i++)
			if (p->wall[i] == MPS_WALL_PISTON)
				p->x[i] -= s->geo.dx;
		s->piston_front -= s->geo.dx;
		s->piston_s -= s->geo.dx;
		double xnew = s->piston_front + s->geo.dx;
		for (size_t k = 0; k < s->geo.n_col; k++) {
			while (cursor < p->count && p->type[cursor] != MPS_GHOST)
				cursor++;
			if (cursor == p->count) {
				snprintf(s->fail_message, sizeof s->fail_message,
					 "step %ld: the ghost pool is empty (capacity %zu particles); "
					 "raise limits.pool_margin", s->step + 1, p->capacity);
				return MPS_ERR_CAPACITY;
			}
			size_t i = cursor;
			/* warm-start pressure: that of the nearest fluid particle */
			uint32_t buf[128];
			size_t m = neighbours_query(s->nb, p, xnew, s->geo.row_y[k], s->re_l, buf, 128);
			double best = HUGE_VAL, pb = s->cfg.p_out;
			for (size_t q = 0; q < m && q < 128; q++) {
				uint32_t j = buf[q];
				if (p->type[j] != MPS_FLUID)
					continue;
				double ddx = p->x[j] - xnew, ddy = p->y[j] - s->geo.row_y[k];
				if (ddx * ddx + ddy * ddy < best)
					best = ddx * ddx + ddy * ddy, pb = p->p[j];
			}
			p->type[i] = MPS_FLUID;
			p->x[i] = xnew, p->y[i] = s->geo.row_y[k];
			p->u[i] = U, p->v[i] = 0.0, p->p[i] = pb, p->n[i] = s->n0_n;
			p->id[i] = s->next_id++;
		}
		refills++;
	}
	s->diag.refills = refills;
	s->refills_total += (long)refills;
	if (inflow)
		boundary_flag_band(s);
	return MPS_OK;
}
