/* neighbours.c - cell grid (counting sort) and fixed-slot neighbour lists. */
#include "physics/neighbours.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/buffer.h"

enum mps_status neighbours_create(const struct box *box, double cutoff, size_t capacity,
				  size_t max_per, struct neighbours **out)
{
	return neighbours_create_cells(box, cutoff, cutoff, capacity, max_per, out);
}

enum mps_status neighbours_create_cells(const struct box *box, double cutoff, double cell,
					size_t capacity, size_t max_per, struct neighbours **out)
{
	/* Periodic directions span three cut-offs, so that each image is seen once. */
	if ((box->periodic_x && floor(box->lx / cutoff) < 3) ||
	    (box->periodic_y && floor(box->ly / cutoff) < 3))
		return MPS_ERR_INPUT;
	struct neighbours *nb = calloc(1, sizeof *nb);
	if (!nb)
		return MPS_ERR_SYSTEM;
	nb->box = *box;
	nb->cutoff = cutoff;
	cell = fmin(cell, cutoff);
	nb->ncx = (int)floor(box->lx / cell);
	nb->ncy = (int)floor(box->ly / cell);
	if (nb->ncx < 1)
		nb->ncx = 1;
	if (nb->ncy < 1)
		nb->ncy = 1;
	nb->cell = fmax(box->lx / nb->ncx, box->ly / nb->ncy);
	nb->capacity = capacity;
	nb->max_per = max_per;
	size_t ncell = (size_t)nb->ncx * (size_t)nb->ncy;
	nb->cell_start = calloc(ncell + 1, sizeof(uint32_t));
	nb->cell_items = calloc(capacity + 1, sizeof(uint32_t));
	nb->cell_of = calloc(capacity + 1, sizeof(uint32_t));
	nb->count = calloc(capacity + 1, sizeof(uint32_t));
	nb->inner = calloc(capacity + 1, sizeof(uint32_t));
	nb->cell_x = calloc(capacity + 1, sizeof(double));
	nb->cell_y = calloc(capacity + 1, sizeof(double));
	nb->list = calloc(capacity * max_per + 1, sizeof(uint32_t));
	nb->start = calloc(capacity + 1, sizeof(size_t));
	nb->inner_cutoff = cutoff, nb->inner_radius = 0.0;
	if (!nb->cell_start || !nb->cell_items || !nb->cell_of || !nb->count || !nb->inner ||
	    !nb->list || !nb->start || !nb->cell_x || !nb->cell_y) {
		neighbours_destroy(&nb);
		return MPS_ERR_SYSTEM;
	}
	*out = nb;
	return MPS_OK;
}

void neighbours_destroy(struct neighbours **pnb)
{
	if (!pnb || !*pnb)
		return;
	struct neighbours *nb = *pnb;
	free(nb->cell_start), free(nb->cell_items), free(nb->cell_of), free(nb->count), free(nb->inner);
	free(nb->cell_x), free(nb->cell_y);
	free(nb->list), free(nb->packed), free(nb->start), free(nb);
	*pnb = NULL;
}

static int cell_coord(double v, double v0, double cellw, int n, int periodic)
{
	int c = (int)floor((v - v0) / cellw);
	if (periodic) {
		c %= n;
		if (c < 0)
			c += n;
	} else if (c < 0) {
		c = 0;
	} else if (c >= n) {
		c = n - 1;
	}
	return c;
}

/* Cell widths: the grid covers lx, ly exactly in periodic directions. */
static double cell_w(const struct neighbours *nb, int axis)
{
	return axis == 0 ? nb->box.lx / nb->ncx : nb->box.ly / nb->ncy;
}

/* The cells a scan `rings` cells either side of cell c visits along an axis of n cells:
 * up to three runs [lo[k], hi[k]], in the order of the offsets -rings .. rings (a periodic
 * axis wraps, each cell once where 2 rings + 1 would exceed n); returns how many. */
static int axis_runs(int c, int rings, int n, int periodic, int lo[3], int hi[3])
{
	int a = c - rings, b = c + rings, k = 0;
	if (!periodic) {
		lo[0] = a < 0 ? 0 : a, hi[0] = b >= n ? n - 1 : b;
		return 1;
	}
	if (b - a + 1 >= n)
		a = c - (n - 1) / 2, b = a + n - 1;
	if (a < 0)
		lo[k] = a + n, hi[k++] = n - 1, a = 0;
	lo[k] = a, hi[k++] = b >= n ? n - 1 : b;
	if (b >= n)
		lo[k] = 0, hi[k++] = b - n;
	return k;
}

/* Cells to scan either side for a radius: the fewest whose width covers it (one where
 * cells are no smaller than the cut-off). */
static int rings_for(double radius, double width)
{
	int r = (int)ceil(radius / width);
	if (r < 1)
		r = 1;
	while ((double)r * width < radius)
		r++;
	return r;
}

/* cell_of[] for every slot (UINT32_MAX for ghosts) and cell_start[] as the start of each
 * cell's run in a stable counting sort; returns the number of active particles. */
static size_t bin(struct neighbours *nb, const struct particles *p)
{
	size_t ncell = (size_t)nb->ncx * (size_t)nb->ncy, active = 0;
	double wx = cell_w(nb, 0), wy = cell_w(nb, 1);
	assert(p->count <= nb->capacity);
	for (size_t c = 0; c <= ncell; c++)
		nb->cell_start[c] = 0;
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] == MPS_GHOST) {
			nb->cell_of[i] = UINT32_MAX;
			continue;
		}
		int cx = cell_coord(p->x[i], nb->box.x0, wx, nb->ncx, nb->box.periodic_x);
		int cy = cell_coord(p->y[i], nb->box.y0, wy, nb->ncy, nb->box.periodic_y);
		uint32_t c = (uint32_t)cy * (uint32_t)nb->ncx + (uint32_t)cx;
		nb->cell_of[i] = c;
		nb->cell_start[c + 1]++;
		active++;
	}
	for (size_t c = 0; c < ncell; c++)
		nb->cell_start[c + 1] += nb->cell_start[c];
	return active;
}

void neighbours_cell_order(struct neighbours *nb, const struct particles *p, uint32_t *perm)
{
	size_t ghost = bin(nb, p);
	for (size_t i = 0; i < p->count; i++) {
		uint32_t c = nb->cell_of[i];
		perm[c == UINT32_MAX ? ghost++ : nb->cell_start[c]++] = (uint32_t)i;
	}
}

void neighbours_split(struct neighbours *nb, double inner_cutoff, double inner_radius)
{
	assert(inner_radius <= inner_cutoff && inner_cutoff <= nb->cutoff);
	nb->inner_cutoff = inner_cutoff, nb->inner_radius = inner_radius;
}

enum mps_status neighbours_build(struct neighbours *nb, const struct particles *p, size_t *worst)
{
	size_t ncell = (size_t)nb->ncx * (size_t)nb->ncy;
	bin(nb, p);
	/* Stable counting sort: items of a cell in increasing slot order. */
	for (size_t i = 0; i < p->count; i++) {
		uint32_t c = nb->cell_of[i];
		if (c != UINT32_MAX)
			nb->cell_items[nb->cell_start[c]++] = (uint32_t)i;
	}
	for (size_t c = ncell; c > 0; c--)
		nb->cell_start[c] = nb->cell_start[c - 1];
	nb->cell_start[0] = 0;

	/* positions in cell order: the candidate scan below reads them contiguously */
	for (size_t q = 0; q < nb->cell_start[ncell]; q++) {
		uint32_t j = nb->cell_items[q];
		nb->cell_x[q] = p->x[j], nb->cell_y[q] = p->y[j];
	}

	const uint32_t max_per = (uint32_t)nb->max_per;
	const int px = nb->box.periodic_x, py = nb->box.periodic_y, ncx = nb->ncx, ncy = nb->ncy;
	const double lx = nb->box.lx, ly = nb->box.ly, wx = cell_w(nb, 0), wy = cell_w(nb, 1);
	const uint32_t *cs = nb->cell_start, *items = nb->cell_items;
	const double *sx = nb->cell_x, *sy = nb->cell_y;
	long overflow = -1;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++) {
		uint32_t c = nb->cell_of[i];
		uint32_t k = 0, in = 0; /* all partners, inner ones (written from the front) */
		const double rci = nb->reach ? nb->reach[i] : nb->cutoff, rci2 = rci * rci;
		const double ric = nb->inner_scale ? nb->inner_cutoff * nb->inner_scale[i]
						   : nb->inner_cutoff,
			     ri2 = ric * ric;
		if (c != UINT32_MAX) {
			int cx = (int)(c % (uint32_t)ncx), cy = (int)(c / (uint32_t)ncx);
			uint32_t *li = nb->list + i * nb->max_per;
			const double xi = p->x[i], yi = p->y[i];
			/* rows, and in each row the cells' runs of items (one run unless a
			 * periodic x wraps) */
			int ylo[3], yhi[3], xlo[3], xhi[3];
			const int ny = axis_runs(cy, rings_for(rci, wy), ncy, py, ylo, yhi);
			const int nx = axis_runs(cx, rings_for(rci, wx), ncx, px, xlo, xhi);
			for (int ry = 0; ry < ny; ry++)
			for (int yy = ylo[ry]; yy <= yhi[ry]; yy++) {
				for (int seg = 0; seg < nx; seg++) {
					int a = xlo[seg], b = xhi[seg];
					uint32_t row = (uint32_t)yy * (uint32_t)ncx;
					for (uint32_t q = cs[row + (uint32_t)a]; q < cs[row + (uint32_t)b + 1]; q++) {
						double dx = sx[q] - xi, dy = sy[q] - yi;
						if (px)
							dx -= dx > 0.5 * lx ? lx : dx < -0.5 * lx ? -lx : 0.0;
						if (py)
							dy -= dy > 0.5 * ly ? ly : dy < -0.5 * ly ? -ly : 0.0;
						double r2 = dx * dx + dy * dy;
						uint32_t j = items[q];
						if (r2 < rci2 && j != i) {
							/* outer partners from the back of the slots */
							if (k < max_per)
								li[r2 < ri2 ? in : max_per - 1 - (k - in)] = j;
							in += r2 < ri2;
							k++;
						}
					}
				}
			}
			if (k > max_per) {
#pragma omp critical(mps_nb_overflow)
				if (overflow < 0 || (long)i < overflow)
					overflow = (long)i;
				k = max_per, in = in < max_per ? in : max_per;
			} else {
				/* the outer partners (at the back, reversed): into scan order, then
				 * after the inner ones (the two ranges may overlap) */
				uint32_t *o = li + max_per - (k - in);
				for (uint32_t a = 0, b = k - in; b > a + 1; a++, b--) {
					uint32_t t = o[a];
					o[a] = o[b - 1], o[b - 1] = t;
				}
				memmove(li + in, o, (k - in) * sizeof *li);
			}
		}
		nb->count[i] = k, nb->inner[i] = in;
	}
	if (overflow >= 0) {
		if (worst)
			*worst = (size_t)overflow;
		return MPS_ERR_CAPACITY;
	}
	/* packed: kept between builds (base/buffer.h) */
	nb->start[0] = 0;
	for (size_t i = 0; i < p->count; i++)
		nb->start[i + 1] = nb->start[i] + nb->count[i];
	void *block = nb->packed;
	if (!buffer_reserve(&block, &nb->packed_len, (nb->start[p->count] + 1) * sizeof *nb->packed,
			    0))
		return MPS_ERR_SYSTEM;
	nb->packed = block;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++)
		memcpy(nb->packed + nb->start[i], nb->list + i * nb->max_per,
		       nb->count[i] * sizeof *nb->packed);
	return MPS_OK;
}

size_t neighbours_query(const struct neighbours *nb, const struct particles *p, double x,
			double y, double radius, uint32_t *out, size_t cap)
{
	double wx = cell_w(nb, 0), wy = cell_w(nb, 1);
	assert(radius <= nb->cutoff);
	int cx = cell_coord(x, nb->box.x0, wx, nb->ncx, nb->box.periodic_x);
	int cy = cell_coord(y, nb->box.y0, wy, nb->ncy, nb->box.periodic_y);
	size_t k = 0;
	double r2 = radius * radius;
	int ylo[3], yhi[3], xlo[3], xhi[3];
	const int ny = axis_runs(cy, rings_for(radius, wy), nb->ncy, nb->box.periodic_y, ylo, yhi);
	const int nx = axis_runs(cx, rings_for(radius, wx), nb->ncx, nb->box.periodic_x, xlo, xhi);
	for (int ry = 0; ry < ny; ry++)
	for (int yy = ylo[ry]; yy <= yhi[ry]; yy++) {
		for (int rx = 0; rx < nx; rx++)
		for (int xx = xlo[rx]; xx <= xhi[rx]; xx++) {
			uint32_t cc = (uint32_t)yy * (uint32_t)nb->ncx + (uint32_t)xx;
			for (uint32_t s = nb->cell_start[cc]; s < nb->cell_start[cc + 1]; s++) {
				uint32_t j = nb->cell_items[s];
				double dx, dy;
				box_sep(&nb->box, p->x[j] - x, p->y[j] - y, &dx, &dy);
				if (dx * dx + dy * dy < r2) {
					if (k < cap)
						out[k] = j;
					k++;
				}
			}
		}
	}
	return k;
}
