/* lattice.h - the body-aligned lattice: the domain snapped to it, and the initial particle
 * layout on it (docs/method.md section 1; with refined zones, 10.6).
 *
 * Nodes at x_c + (i + o) dx, y_c + (j + o) dx with o = 1/2 for odd D/dx and 0 for even (or
 * the reverse with body_surface = half_out), so that the body's faces (or its W1 ring) lie
 * on lattice lines. Side-wall W1 rows and the initial piston front snap to the nearest
 * lattice line at or outside their nominal position; the outlet x_exit = length is only a
 * threshold. Periodic directions hold round(L/dx) lattice lines, the period then being that
 * many spacings.
 *
 * With refined zones (resolution.levels = L > 0) the lattices nest: every cell of level k
 * inside zone k+1 is four cells of level k+1, whose nodes are the corners of a square of
 * side dx_k/2 around its node, where mr_split puts a split particle's children. The finest
 * level is the body-aligned lattice above (at D/dx 2^L); each coarser level's nodes are the
 * centres of 2 x 2 blocks of the next finer one, o_{k-1} = (o_k + 1/2)/2, and the walls,
 * the piston and the domain's ends snap to the coarsest (dx, offset). The body lies in the
 * finest zone (config_finish checks it with its wall layers). */
#ifndef MPS_LATTICE_H
#define MPS_LATTICE_H

#include <stddef.h>
#include "base/report.h"
#include "base/status.h"
#include "case/config.h"
#include "physics/neighbours.h"
#include "physics/particles.h"

/* The snapped geometry on the body-aligned lattice (docs/method.md section 1). */
struct geometry {
	double dx;                 /* m, particle spacing l0 (the coarsest level's) */
	double offset;             /* lattice offset o (0 or 1/2; with zones o_0 below) */
	int levels;                /* refined zones (resolution.levels): level k has spacing
				      dx / 2^k, the finest is body-aligned */
	double level_offset[MPS_ZONES_MAX + 1]; /* level k's lattice offset o_k (level 0's:
						   `offset`) */
	double zone[MPS_ZONES_MAX][4]; /* m: zone k+1's x0, x1, y0, y1, snapped outward to
					  level k's cell edges (the union of the cells it
					  refines) */
	size_t n_level[MPS_ZONES_MAX + 1]; /* initial fluid particles of each level */
	double body_half;          /* m, half the side of the body's W1 ring: D/2 - body_gap */
	double body_gap;           /* m, how far the body's faces lie outside its W1 centres:
				      0 (geometry.body_surface = w1) or dx/2 (half_out) */
	double x_min, x_max;       /* m, fluid x extent: first fluid column / outlet x_exit
				      (periodic: the period's ends) */
	double y_wall_lo, y_wall_hi; /* m, W1 rows of the side walls (periodic: period ends) */
	double piston_front0;      /* m, initial piston front (inflow_outflow) */
	double band_start;         /* m, x_exit - L_D: the outlet Dirichlet band begins */
	size_t n_col;              /* fluid particles per inflow column */
	double *row_y;             /* n_col fluid row positions (m) */
	size_t n_fluid0, n_wall1, n_dummy, n_pool; /* initial counts */
};

/* Lattice index ranges of the initial layout. */
struct layout {
	long c0, c1;     /* fluid columns */
	long r0, r1;     /* fluid rows */
	long pf;         /* piston front column (inflow_outflow) */
	long w0, w1;     /* side-wall columns */
	int walls_y, inflow;
};

/* Snap the case to the lattice: geometry (row_y allocated; free with lattice_free), the
 * index ranges, the box the cell grid covers, and the initial particle counts (n_pool
 * included). margin_radius (m): how far the side walls reach past the fluid columns. */
enum mps_status lattice_snap(const struct config *c, double margin_radius, struct geometry *g,
			     struct layout *l, struct box *box, struct report *rep) MPS_MUST_CHECK;
void lattice_free(struct geometry *g);

/* Create the particle pool (the layout and the ghost pool, capacity exactly that) and lay
 * out fluid, walls and piston at rest; positions, types, wall normals and depths. */
enum mps_status lattice_populate(const struct config *c, const struct geometry *g,
				 const struct layout *l, const struct box *box,
				 struct particles **out, struct report *rep) MPS_MUST_CHECK;

#endif
