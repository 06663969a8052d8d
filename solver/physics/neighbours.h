/* neighbours.h - cell grid, per-particle neighbour lists and the pair loop over them.
 *
 * Step 0 of docs/method.md: a bucket grid with cells no smaller than the cut-off (or with
 * particles of several sizes about the finest reach, each particle scanning the cells its
 * own reach covers), then for
 * every active (non-ghost) particle the list of active particles within the cut-off
 * (re_max plus a skin, so that lists built at r^n serve the operators at r*). Lists are
 * built in fixed slots of max_per entries per particle (a particle with more neighbours is
 * MPS_ERR_CAPACITY, clustering, never silent truncation), then packed one after another
 * for the operators to read (docs/benchmarks.md: with zones 328 slots for a disc of about
 * 41). Each list is in cell-scan order,
 * so results are the same whatever the thread count. Periodic directions use the minimum
 * image.
 *
 * Two radii share one list: after neighbours_split(), every list holds first the partners
 * within the inner cut-off (inner[i] of them), then the rest, each part in cell-scan order.
 * The operators of the short radii (number density, gradient, divergence: re = 2.1 dx
 * against the Laplacian's 3.1 dx) then visit a third of the pairs; their sums see the same
 * non-zero terms in the same order as over the whole list, so they are unchanged to the
 * bit.
 *
 * Every pair sum of the solver walks the lists through one iterator, NEIGHBOURS_PAIRS
 * (below): it yields each partner j within a radius with its separation and r^2, so the
 * list layout, the split and the minimum image are known here only. */
#ifndef MPS_NEIGHBOURS_H
#define MPS_NEIGHBOURS_H

#include <stddef.h>
#include <stdint.h>
#include "physics/particles.h"
#include "base/status.h"

/* The box that positions live in: periodic lengths where periodic. */
struct box {
	int periodic_x, periodic_y;
	double x0, y0; /* lower-left corner of the cell grid (m) */
	double lx, ly; /* extent of the cell grid (m); the period where periodic */
};

/* Separation r_j - r_i under the minimum-image rule. */
static inline void box_sep(const struct box *b, double dx, double dy, double *ox, double *oy)
{
	if (b->periodic_x) {
		if (dx > 0.5 * b->lx)
			dx -= b->lx;
		else if (dx < -0.5 * b->lx)
			dx += b->lx;
	}
	if (b->periodic_y) {
		if (dy > 0.5 * b->ly)
			dy -= b->ly;
		else if (dy < -0.5 * b->ly)
			dy += b->ly;
	}
	*ox = dx, *oy = dy;
}

struct neighbours {
	struct box box;
	double cutoff;       /* m */
	double cell;         /* m, cell side: >= cutoff, or smaller (neighbours_create_cells) */
	int ncx, ncy;        /* cells per direction */
	size_t capacity;     /* particles */
	size_t max_per;      /* list slots per particle */
	uint32_t *cell_start; /* ncx*ncy + 1 */
	uint32_t *cell_items; /* capacity */
	uint32_t *cell_of;    /* capacity: cell of each particle, UINT32_MAX for ghosts */
	double *cell_x, *cell_y; /* capacity: positions in cell_items order (last build) */
	uint32_t *count;      /* capacity: neighbours of i */
	uint32_t *inner;      /* capacity: of those, within inner_cutoff (listed first) */
	double inner_cutoff;  /* m; = cutoff until neighbours_split */
	double inner_radius;  /* m: the largest operator radius the inner part serves */
	uint32_t *list;       /* capacity * max_per: the build's slots */
	uint32_t *packed;     /* the lists one after another, i's from start[i] */
	size_t packed_len;    /* bytes in packed */
	size_t *start;        /* capacity + 1 */
	const double *reach;  /* NULL: every list to the cut-off; else i's list to reach[i] (m,
				 <= cutoff): particles of several sizes (neighbours_set_reach) */
	const double *inner_scale; /* NULL: one inner cut-off and radius; else i's times
				      inner_scale[i] (neighbours_scale_inner) */
};

enum mps_status neighbours_create(const struct box *box, double cutoff, size_t capacity,
				  size_t max_per, struct neighbours **out) MPS_MUST_CHECK;
/* The same with cells of side `cell` (at most the cut-off; at least where the box is
 * shorter): particles of several sizes, whose short reaches (neighbours_set_reach) then
 * scan the cells their reach covers instead of three cut-offs square. MPS_ERR_INPUT where a
 * periodic direction spans fewer than three cut-offs. */
enum mps_status neighbours_create_cells(const struct box *box, double cutoff, double cell,
					size_t capacity, size_t max_per,
					struct neighbours **out) MPS_MUST_CHECK;
void neighbours_destroy(struct neighbours **nb);

/* Lists built from now on put partners within inner_cutoff first; an operator radius up to
 * inner_radius (= inner_cutoff minus the same skin as the whole list's) may use only them.
 * Requires inner_radius <= inner_cutoff <= cutoff. */
void neighbours_split(struct neighbours *nb, double inner_cutoff, double inner_radius);

/* Lists built from now on hold i's partners within reach[i] (m, at most the cut-off; the
 * caller keeps the array alive and current), or all within the cut-off with reach NULL.
 * The inner part stays the partners within the inner cut-off as well. */
static inline void neighbours_set_reach(struct neighbours *nb, const double *reach)
{
	nb->reach = reach;
}

/* Lists built from now on split i's at inner_cutoff * scale[i], and an operator radius up
 * to inner_radius * scale[i] walks only that part at i (the caller keeps the array alive
 * and current; NULL: the one split of neighbours_split): particles of several sizes, whose
 * short radii scale with their spacing (scale = l_i over the coarsest spacing), so that a
 * fine particle's density, gradient and divergence visit a third of its list as on one
 * size, not the whole of it. */
static inline void neighbours_scale_inner(struct neighbours *nb, const double *scale)
{
	nb->inner_scale = scale;
}

/* Rebuild the grid and every list from the current positions. On MPS_ERR_CAPACITY,
 * *worst receives the slot of a particle with too many neighbours; MPS_ERR_SYSTEM: no
 * memory to pack the lists into. */
enum mps_status neighbours_build(struct neighbours *nb, const struct particles *p,
				 size_t *worst) MPS_MUST_CHECK;

/* The cell order of the particles at their current positions: perm[k] = the slot that goes
 * to slot k, cells in the grid's row-major order (y rows of x cells), slots ascending
 * inside a cell, ghosts last. Uses the grid's own arrays as scratch: the lists and grid are
 * invalid until the next neighbours_build. */
void neighbours_cell_order(struct neighbours *nb, const struct particles *p, uint32_t *perm);

/* Active particles within radius of (x, y) (radius <= cutoff), using the grid of the last
 * build; at most cap are written to out; returns how many there are. */
size_t neighbours_query(const struct neighbours *nb, const struct particles *p, double x,
			double y, double radius, uint32_t *out, size_t cap);

static inline const uint32_t *neighbours_of(const struct neighbours *nb, size_t i)
{
	return nb->packed + nb->start[i];
}

/* How many entries of i's list an operator of this radius must visit. */
static inline uint32_t neighbours_span(const struct neighbours *nb, size_t i, double radius)
{
	const double inner = nb->inner_scale ? nb->inner_radius * nb->inner_scale[i]
					     : nb->inner_radius;
	return radius <= inner ? nb->inner[i] : nb->count[i];
}

/* The separation (dx, dy) of two positions (second minus first, given as their coordinate
 * differences) under the box's minimum-image rule: for sums around a point
 * (neighbours_query) rather than along a particle's list. */
static inline void neighbours_separation(const struct neighbours *nb, double dx, double dy,
					 double *ox, double *oy)
{
	box_sep(&nb->box, dx, dy, ox, oy);
}

/* THE pair loop. One pair (i, j) of i's neighbour list: the walk's place (list, k, end)
 * and, for the pair it stands on, j, the separation r_j - r_i (minimum image) and r2. */
struct pair {
	const uint32_t *list;
	uint32_t k, end;   /* position in i's list, and how far the walk goes */
	double re2;        /* m^2: the radius squared */
	uint32_t j;        /* the neighbour */
	double dx, dy, r2; /* m, m, m^2 */
	double rp;         /* m: the pair's own radius, where sizes differ (MR_PAIRS, multires.h) */
};

static inline struct pair pairs_begin(const struct neighbours *nb, size_t i, double radius)
{
	struct pair q = {neighbours_of(nb, i), 0, neighbours_span(nb, i, radius), radius * radius,
			 0, 0.0, 0.0, 0.0, radius};
	return q;
}

/* Fill q's separation and r2; whether the pair lies within the radius (r2 < re^2). */
static inline int pairs_within(struct pair *q, const struct neighbours *nb,
			       const struct particles *p, size_t i)
{
	box_sep(&nb->box, p->x[q->j] - p->x[i], p->y[q->j] - p->y[i], &q->dx, &q->dy);
	q->r2 = q->dx * q->dx + q->dy * q->dy;
	return q->r2 < q->re2;
}

/* NEIGHBOURS_PAIRS(q, nb, p, i, radius, keep) statement: runs the statement for every
 * partner q.j of particle i with r2 < radius^2, in list order (so sums are the same for any
 * thread count), with q.dx, q.dy, q.r2 set. `keep` is a condition on q.j tested before the
 * separation is computed (a type mask, a PPE role); 1 keeps every partner. Only the part of
 * the list the radius needs is walked (neighbours_split). `continue` in the statement goes
 * to the next partner, `break` ends the walk. A term that also tests r against the radius
 * after a square root (r >= re) keeps its own test: with the radius test on r2 first, the
 * pairs it sees are exactly those it saw before (sqrt(fl(re * re)) == re in binary
 * floating point, so r2 >= re^2 implies r >= re). */
#define NEIGHBOURS_PAIRS(q, nb, p, i, radius, keep)                                              \
	for (struct pair q = pairs_begin((nb), (i), (radius)); q.k < q.end; q.k++)               \
		if (q.j = q.list[q.k], !(keep)) {                                                \
		} else if (!pairs_within(&q, (nb), (p), (i))) {                                  \
		} else

#endif
