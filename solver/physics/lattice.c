/* lattice.c - the domain snapped to the body-aligned lattice and the initial layout (see
 * lattice.h). */
#include "physics/lattice.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static double line(double c, double o, double dx, long i) { return c + ((double)i + o) * dx; }
static long at_or_below(double v, double c, double o, double dx)
{
	return (long)floor((v - c) / dx - o + 1e-9);
}
static long at_or_above(double v, double c, double o, double dx)
{
	return (long)ceil((v - c) / dx - o - 1e-9);
}

/* The layout being made: the pool (NULL: only count), the counts, and a failure flag. */
struct emit {
	struct particles *p;
	size_t k, nf, nw1, nwd, n_level[MPS_ZONES_MAX + 1];
	int failed;
};

static void add(struct emit *e, double x, double y, enum mps_type t, enum mps_wall_kind w, double nx,
		double ny, double depth, double l, int level)
{
	if (e->p) {
		size_t ix;
		if (particles_add(e->p, x, y, t, w, &ix) != MPS_OK) {
			e->failed = 1;
			return;
		}
		e->p->nx[ix] = nx, e->p->ny[ix] = ny, e->p->depth[ix] = depth, e->p->l[ix] = l;
	}
	e->k++;
	if (t == MPS_FLUID)
		e->nf++, e->n_level[level]++;
	else if (t == MPS_WALL1)
		e->nw1++;
	else
		e->nwd++;
}

/* One node of spacing h: fluid, or the square body's W1 ring and dummies inside. The
 * normal points into the body from its nearest face (the side-wall convention: from fluid
 * into wall), depth = distance behind that face, gap + distance behind the ring (ties: the
 * x face). A W1 corner on the faces (w1) takes no normal (the normal is used by the
 * divergence, Step 4); one h/2 inside both faces (half_out) takes the diagonal, depth gap
 * sqrt 2, so that its mirror image (the no-slip velocity) is its reflection through the
 * body's corner. */
static void node(struct emit *e, const struct config *c, const struct geometry *g, double x,
		 double y, double h, int level)
{
	const double half = g->body_half, gap = g->body_gap, eps = 1e-6 * h;
	double ax = half - fabs(x - c->centre_x), ay = half - fabs(y - c->centre_y);
	if (c->body != MPS_BODY_SQUARE || ax < -eps || ay < -eps) {
		add(e, x, y, MPS_FLUID, MPS_WALL_NONE, 0.0, 0.0, 0.0, h, level);
		return;
	}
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
	add(e, x, y, t, MPS_WALL_BODY, nx, ny, depth, h, level);
}

/* The zones as the case gives them (m, absolute): zone k+1 is z[k] = x0, x1, y0, y1. */
struct zones {
	double z[MPS_ZONES_MAX][4];
};

/* The cell of side h around (x, y) overlaps zone z (x0, x1, y0, y1) with positive area. */
static int in_zone(const double z[4], double x, double y, double h)
{
	const double m = 0.5 * h - 1e-9 * h;
	return x + m > z[0] && x - m < z[1] && y + m > z[2] && y - m < z[3];
}

/* The node (x, y) of level k, or, where its cell lies in zone k+1, its four children. */
static void refine(struct emit *e, const struct config *c, const struct geometry *g, double x,
		   double y, double h, int k, const struct zones *zone)
{
	if (k < g->levels && in_zone(zone->z[k], x, y, h)) {
		const double q = 0.25 * h;
		for (int a = -1; a <= 1; a += 2)
			for (int b = -1; b <= 1; b += 2)
				refine(e, c, g, x + a * q, y + b * q, 0.5 * h, k + 1, zone);
		return;
	}
	node(e, c, g, x, y, h, k);
}

/* Lay out (or, with p == NULL, only count) every particle. zone: the zones as the case gives
 * them (m, absolute); the cells they overlap are refined. */
static size_t lay_out(const struct config *c, const struct geometry *g, const struct layout *l,
		      const struct zones *zone, struct particles *p, struct emit *e)
{
	const double dx = g->dx, o = g->offset;
	const int layers = c->wall_layers;
	memset(e, 0, sizeof *e);
	e->p = p;
	for (long i = l->c0; i <= l->c1; i++)
		for (long j = l->r0; j <= l->r1; j++)
			refine(e, c, g, line(c->centre_x, o, dx, i), line(c->centre_y, o, dx, j), dx, 0,
			       zone);
	if (l->inflow)
		for (int q = 0; q < layers; q++)
			for (long j = l->r0; j <= l->r1; j++)
				add(e, line(c->centre_x, o, dx, l->pf - q), line(c->centre_y, o, dx, j),
				    q == 0 ? MPS_WALL1 : MPS_DUMMY, MPS_WALL_PISTON, -1.0, 0.0, q * dx,
				    dx, 0);
	if (l->walls_y) {
		double ylo = line(c->centre_y, o, dx, l->r0 - 1);
		double yhi = line(c->centre_y, o, dx, l->r1 + 1);
		for (long i = l->w0; i <= l->w1; i++)
			for (int q = 0; q < layers; q++) {
				enum mps_type t = q == 0 ? MPS_WALL1 : MPS_DUMMY;
				double x = line(c->centre_x, o, dx, i);
				add(e, x, ylo - q * dx, t, MPS_WALL_SIDE, 0.0, -1.0, q * dx, dx, 0);
				add(e, x, yhi + q * dx, t, MPS_WALL_SIDE, 0.0, 1.0, q * dx, dx, 0);
			}
	}
	return e->failed ? (size_t)-1 : e->k;
}

/* The zones as the case gives them, in metres (absolute). */
static struct zones raw_zones(const struct config *c)
{
	struct zones zone = {{{0.0}}};
	for (int k = 0; k < c->resolution_levels; k++)
		for (int e = 0; e < 4; e++)
			zone.z[k][e] = (e < 2 ? c->centre_x : c->centre_y) + c->zone_over_d[k][e] * c->d;
	return zone;
}

/* The snapped extents of the zones in g->zone: the union of the level-k cells that overlap
 * zone k+1, whose edges lie at ctr + (m + o_k - 1/2) h_k. */
static void snap_zones(const struct config *c, const struct zones *zone, struct geometry *g)
{
	for (int k = 0; k < g->levels; k++) {
		const double h = g->dx / (double)(1 << k), o = g->level_offset[k];
		for (int e = 0; e < 4; e++) {
			const double ctr = e < 2 ? c->centre_x : c->centre_y;
			const double v = (zone->z[k][e] - ctr) / h - o + 0.5;
			const double m = e % 2 ? ceil(v - 1e-9) : floor(v + 1e-9);
			g->zone[k][e] = ctr + (m + o - 0.5) * h;
		}
	}
}

enum mps_status lattice_snap(const struct config *c, double margin_radius, struct geometry *g,
			     struct layout *lp, struct box *boxp, struct report *rep)
{
	const double dx = config_dx(c);
	/* the body's faces (w1) or its W1 ring (half_out, dx/2 inside them) on lattice lines */
	const int half_out = c->body == MPS_BODY_SQUARE && c->body_surface == MPS_SURFACE_HALF_OUT;
	const int levels = c->resolution_levels;
	const long nd_f = lround(c->d_over_dx * (double)(1 << levels)); /* the finest level's
									   D/dx: body-aligned */
	/* the coarser levels' nodes: centres of 2 x 2 blocks, o_{k-1} = (o_k + 1/2)/2 */
	g->level_offset[levels] = ((nd_f % 2) != half_out) ? 0.5 : 0.0;
	for (int k = levels; k > 0; k--)
		g->level_offset[k - 1] = 0.5 * (g->level_offset[k] + 0.5);
	const double o = g->level_offset[0];
	const long margin = (long)ceil(margin_radius / dx);
	const int layers = c->wall_layers;
	struct box box = {0};
	struct layout l = {0};
	g->dx = dx, g->offset = o, g->levels = levels;
	g->body_gap = half_out ? 0.5 * dx / (double)(1 << levels) : 0.0;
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

	const struct zones zone = raw_zones(c);
	struct emit e;
	snap_zones(c, &zone, g);
	lay_out(c, g, &l, &zone, NULL, &e);
	g->n_fluid0 = e.nf, g->n_wall1 = e.nw1, g->n_dummy = e.nwd;
	memcpy(g->n_level, e.n_level, sizeof g->n_level);
	g->n_pool = l.inflow ? (size_t)ceil(c->pool_margin * (double)g->n_col + 0.01 * (double)e.nf)
			     : 0;
	if (levels > 0) /* the three slots of each split before the merges give them back */
		g->n_pool += (size_t)ceil(0.05 * (double)e.nf) + 64;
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
	const struct zones zone = raw_zones(c);
	struct emit e;
	size_t n = lay_out(c, g, l, &zone, NULL, &e);
	struct particles *p = NULL;
	enum mps_status rc = particles_create(n + g->n_pool, &p);
	if (rc != MPS_OK)
		return report_fail(rep, rc, "%s: out of memory for %zu particles", c->name,
				   n + g->n_pool);
	*out = p;
	if (lay_out(c, g, l, &zone, p, &e) != n)
		return report_fail(rep, MPS_ERR_CAPACITY, "%s: the particle layout overran its count",
				   c->name);
	for (size_t k = 0; k < g->n_pool; k++) {
		size_t ix;
		if (particles_add(p, box->x0 - 10.0 * dx, box->y0 - 10.0 * dx, MPS_GHOST,
				  MPS_WALL_NONE, &ix) != MPS_OK)
			return report_fail(rep, MPS_ERR_CAPACITY, "%s: the ghost pool overran its count",
					   c->name);
	}
	for (size_t k = n; k < p->capacity; k++) /* the pool at the coarsest level's spacing */
		p->l[k] = dx;
	return MPS_OK;
}
