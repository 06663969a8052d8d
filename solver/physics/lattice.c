/* lattice.c - the domain snapped to the body-aligned lattice and the initial layout (see
 * lattice.h). */
#include "physics/lattice.h"

#include <math.h>
#include <stdlib.h>

static double line(double c, double o, double dx, long i) { return c + ((double)i + o) * dx; }
static long at_or_below(double v, double c, double o, double dx)
{
	return (long)floor((v - c) / dx - o + 1e-9);
}
static long at_or_above(double v, double c, double o, double dx)
{
	return (long)ceil((v - c) / dx - o - 1e-9);
}

/* Lay out (or, with p == NULL, only count) every particle. */

static size_t lay_out(const struct config *c, const struct geometry *g, const struct layout *l,
		      struct particles *p, size_t *nf, size_t *nw1, size_t *nwd)
{
	const double dx = g->dx, o = g->offset;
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
	const double half = g->body_half, gap = g->body_gap, eps = 1e-6 * dx;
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

enum mps_status lattice_snap(const struct config *c, double margin_radius, struct geometry *g,
			     struct layout *lp, struct box *boxp, struct report *rep)
{
	const double dx = config_dx(c);
	const long nd = lround(c->d_over_dx);
	/* the body's faces (w1) or its W1 ring (half_out, dx/2 inside them) on lattice lines */
	const int half_out = c->body == MPS_BODY_SQUARE && c->body_surface == MPS_SURFACE_HALF_OUT;
	const double o = ((nd % 2) != half_out) ? 0.5 : 0.0;
	const long margin = (long)ceil(margin_radius / dx);
	const int layers = c->wall_layers;
	struct box box = {0};
	struct layout l = {0};
	g->dx = dx, g->offset = o;
	g->body_gap = half_out ? 0.5 * dx : 0.0;
	g->body_half = 0.5 * c->d - g->body_gap;
	l.walls_y = c->y_boundary != MPS_Y_PERIODIC;
	l.inflow = c->x_boundary == MPS_X_INFLOW_OUTFLOW;
	if (l.inflow && !l.walls_y) {
		return report_fail(rep, MPS_ERR_INPUT,
				   "%s: geometry: x_boundary = inflow_outflow needs side walls "
				   "(y_boundary = slip_wall or noslip_wall)", c->name);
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
		return report_fail(rep, MPS_ERR_SYSTEM, "%s: out of memory for %zu lattice rows",
				   c->name, g->n_col);
	for (long j = l.r0; j <= l.r1; j++)
		g->row_y[j - l.r0] = line(c->centre_y, o, dx, j);

	size_t nf, nw1, nwd;
	lay_out(c, g, &l, NULL, &nf, &nw1, &nwd);
	g->n_fluid0 = nf, g->n_wall1 = nw1, g->n_dummy = nwd;
	g->n_pool = l.inflow ? (size_t)ceil(c->pool_margin * (double)g->n_col + 0.01 * (double)nf)
			     : 0;
	*lp = l, *boxp = box;
	return MPS_OK;
}

void lattice_free(struct geometry *g)
{
	free(g->row_y);
	g->row_y = NULL;
}

enum mps_status lattice_populate(const struct config *c, const struct geometry *g,
				 const struct layout *l, const struct box *box,
				 struct particles **out, struct report *rep)
{
	const double dx = g->dx;
	size_t nf, nw1, nwd;
	size_t n = lay_out(c, g, l, NULL, &nf, &nw1, &nwd);
	struct particles *p = NULL;
	enum mps_status rc = particles_create(n + g->n_pool, &p);
	if (rc != MPS_OK)
		return report_fail(rep, rc, "%s: out of memory for %zu particles", c->name,
				   n + g->n_pool);
	*out = p;
	if (lay_out(c, g, l, p, &nf, &nw1, &nwd) != n)
		return report_fail(rep, MPS_ERR_CAPACITY, "%s: the particle layout overran its count",
				   c->name);
	for (size_t k = 0; k < g->n_pool; k++) {
		size_t ix;
		if (particles_add(p, box->x0 - 10.0 * dx, box->y0 - 10.0 * dx, MPS_GHOST,
				  MPS_WALL_NONE, &ix) != MPS_OK)
			return report_fail(rep, MPS_ERR_CAPACITY, "%s: the ghost pool overran its count",
					   c->name);
	}
	for (size_t k = 0; k < p->capacity; k++) /* one level: every slot at the lattice's dx */
		p->l[k] = dx;
	return MPS_OK;
}
