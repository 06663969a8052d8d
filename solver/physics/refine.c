/* refine.c - refinement and coarsening at the zone edges (see refine.h). */
#include "physics/refine.h"

#include <math.h>
#include <stdlib.h>
#include "physics/multires.h"

static int inside(const double z[4], double x, double y, double margin)
{
	return x > z[0] - margin && x < z[1] + margin && y > z[2] - margin && y < z[3] + margin;
}

/* A merge candidate: its slot, its cell's key, its squared distance to the cell's centre. */
struct candidate {
	size_t slot;
	int64_t key;
	double d2;
};

static int by_cell(const void *a, const void *b)
{
	const struct candidate *p = a, *q = b;
	if (p->key != q->key)
		return p->key < q->key ? -1 : 1;
	if (p->d2 != q->d2)
		return p->d2 < q->d2 ? -1 : 1;
	return p->slot < q->slot ? -1 : p->slot > q->slot;
}

/* The cell index of coordinate v on a lattice of spacing h and offset o about ctr, wrapped
 * to n cells where n > 0 (a periodic direction). */
static int64_t cell_index(double v, double ctr, double h, double o, int64_t n)
{
	int64_t c = (int64_t)floor((v - ctr) / h - o + 0.5);
	if (n > 0) {
		c %= n;
		if (c < 0)
			c += n;
	}
	return c;
}

/* The finest strays (refine.h): each fluid particle of level k >= 2 outside zone k by more
 * than its spacing whose reach k_max (l_k + l_{k-2})/2 + 2 l_{k-2} comes to zone k - 1's
 * edge leaves the fluid (a ghost); returns how many. */
static size_t strays_leave(const struct geometry *g, double k_max, struct particles *p,
			   uint8_t *touched)
{
	size_t n = 0;
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] != MPS_FLUID)
			continue;
		const int k = refine_level(p->l[i], g->dx);
		if (k < 2 || inside(g->zone[k - 1], p->x[i], p->y[i], p->l[i]))
			continue;
		const double lc = g->dx / (double)(1 << (k - 2));
		const double reach = config_stray_reach(k_max, p->l[i], lc);
		if (inside(g->zone[k - 2], p->x[i], p->y[i], -reach)) /* level k - 2 out of reach */
			continue;
		p->type[i] = MPS_GHOST, p->wall[i] = MPS_WALL_NONE, p->out[i] = 0;
		p->u[i] = p->v[i] = p->p[i] = p->n[i] = 0.0;
		p->l[i] = 0.0;
		if (touched)
			touched[i] = 1;
		n++;
	}
	return n;
}

static enum mps_status split_all(const struct geometry *g, struct particles *p, int64_t *next_id,
				 uint8_t *touched, size_t *splits)
{
	const size_t n = p->count;
	size_t ghost = 0; /* the next ghost slot to look at */
	for (size_t i = 0; i < n; i++) {
		if (p->type[i] != MPS_FLUID)
			continue;
		const int k = refine_level(p->l[i], g->dx);
		if (k >= g->levels || !inside(g->zone[k], p->x[i], p->y[i], 0.0))
			continue;
		size_t slots[3];
		for (int c = 0; c < 3; c++) {
			while (ghost < p->count && p->type[ghost] != MPS_GHOST)
				ghost++;
			if (ghost == p->count)
				return MPS_ERR_CAPACITY;
			slots[c] = ghost++;
		}
		size_t kids[4];
		if (mr_split(p, i, slots, next_id, kids) != MPS_OK) /* slots given: cannot fail */
			return MPS_ERR_CAPACITY;
		for (int c = 0; c < 4 && touched; c++)
			touched[kids[c]] = 1;
		(*splits)++;
	}
	return MPS_OK;
}

/* Four particles of one level into one, where they lie (the minimum image about the
 * first, so a group across a period merges there; the result wrapped back). */
static void merge_four(const struct box *box, const struct neighbours *nb, struct particles *p,
		       size_t idx[4], int64_t *next_id, uint8_t *touched)
{
	for (int c = 1; c < 4; c++) {
		double ox, oy;
		neighbours_separation(nb, p->x[idx[c]] - p->x[idx[0]], p->y[idx[c]] - p->y[idx[0]],
				      &ox, &oy);
		p->x[idx[c]] = p->x[idx[0]] + ox, p->y[idx[c]] = p->y[idx[0]] + oy;
	}
	mr_merge(p, idx, 4, next_id);
	if (touched)
		touched[idx[0]] = 1;
	if (box->periodic_x)
		p->x[idx[0]] -= box->lx * floor((p->x[idx[0]] - box->x0) / box->lx);
	if (box->periodic_y)
		p->y[idx[0]] -= box->ly * floor((p->y[idx[0]] - box->y0) / box->ly);
}

/* The strays of level k + 1 the cells left (a lattice strained or turned out of the
 * axis-aligned blocks: a cell of three, or five less the four merged) and farther than 2 h
 * outside zone k + 1 (so that its cell, of side h, lies wholly beyond the candidates' h/2:
 * a block the cells can still merge is never taken apart): each, in the cells' order, merges with the three nearest others left
 * within 1.5 h (of equal distances the earlier in that order): a block strained across
 * the cells, never particles from afar (whose centre could fall on a coarser particle). cand[0 .. m) holds the
 * candidates, some merged by now; O(m^2) over those left, a few hundred at most. */
static void merge_strays(const struct geometry *g, const struct neighbours *nb, int k,
			 struct particles *p, struct candidate *cand, size_t m, int64_t *next_id,
			 uint8_t *touched, size_t *merges)
{
	const double h = g->dx / (double)(1 << k), reach2 = 2.25 * h * h;
	size_t left = 0;
	for (size_t s = 0; s < m; s++) /* a merge leaves a coarser particle and ghosts */
		if (p->type[cand[s].slot] == MPS_FLUID && refine_level(p->l[cand[s].slot], g->dx) == k + 1)
			cand[left++] = cand[s];
	for (size_t s = 0; s < left; s++) {
		const size_t i = cand[s].slot;
		if (p->type[i] != MPS_FLUID || refine_level(p->l[i], g->dx) != k + 1 ||
		    inside(g->zone[k], p->x[i], p->y[i], 2.0 * h))
			continue;
		size_t idx[4] = {i, 0, 0, 0};
		double d2[4] = {0.0, HUGE_VAL, HUGE_VAL, HUGE_VAL};
		for (size_t t = 0; t < left; t++) {
			const size_t j = cand[t].slot;
			if (j == i || p->type[j] != MPS_FLUID || refine_level(p->l[j], g->dx) != k + 1)
				continue;
			double ox, oy;
			neighbours_separation(nb, p->x[j] - p->x[i], p->y[j] - p->y[i], &ox, &oy);
			const double r2 = ox * ox + oy * oy;
			if (r2 > reach2)
				continue;
			int c = 1; /* into the three nearest, in order; an earlier one wins a tie */
			while (c <= 3 && r2 >= d2[c])
				c++;
			if (c > 3)
				continue;
			for (int e = 3; e > c; e--)
				d2[e] = d2[e - 1], idx[e] = idx[e - 1];
			d2[c] = r2, idx[c] = j;
		}
		if (d2[3] <= reach2) {
			merge_four(&nb->box, nb, p, idx, next_id, touched);
			(*merges)++;
		}
	}
}

static enum mps_status merge_level(const struct geometry *g, double cx, double cy,
				   const struct neighbours *nb, int k, struct particles *p,
				   struct candidate *cand, int64_t *next_id, uint8_t *touched,
				   size_t *merges)
{
	const struct box *box = &nb->box;
	const double h = g->dx / (double)(1 << k), o = g->level_offset[k];
	const int64_t nx = box->periodic_x ? (int64_t)llround(box->lx / h) : 0;
	const int64_t ny = box->periodic_y ? (int64_t)llround(box->ly / h) : 0;
	const int64_t stride = (nx > 0 ? nx : (int64_t)llround(box->lx / h) + 4) + 8;
	size_t m = 0;
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] != MPS_FLUID || refine_level(p->l[i], g->dx) != k + 1 ||
		    inside(g->zone[k], p->x[i], p->y[i], 0.5 * h))
			continue;
		int64_t a = cell_index(p->x[i], cx, h, o, nx), b = cell_index(p->y[i], cy, h, o, ny);
		double ox, oy; /* the separation from the cell's centre (minimum image) */
		neighbours_separation(nb, p->x[i] - (cx + ((double)a + o) * h),
				      p->y[i] - (cy + ((double)b + o) * h), &ox, &oy);
		cand[m++] = (struct candidate){i, b * stride + a, ox * ox + oy * oy};
	}
	qsort(cand, m, sizeof *cand, by_cell);
	for (size_t s = 0; s < m;) {
		size_t e = s;
		while (e < m && cand[e].key == cand[s].key)
			e++;
		if (e - s >= 4) {
			size_t idx[4];
			int near = 1;
			for (int c = 0; c < 4; c++) {
				idx[c] = cand[s + (size_t)c].slot;
				near &= cand[s + (size_t)c].d2 <= h * h;
			}
			if (near) {
				merge_four(box, nb, p, idx, next_id, touched);
				(*merges)++;
			}
		}
		s = e;
	}
	merge_strays(g, nb, k, p, cand, m, next_id, touched, merges);
	return MPS_OK;
}

enum mps_status refine_update(const struct geometry *g, double centre_x, double centre_y,
			      const struct neighbours *nb, double k_max, struct particles *p,
			      int64_t *next_id, uint8_t *touched, struct refine_counts *counts)
{
	counts->splits = counts->merges = counts->left = 0;
	if (g->levels == 0)
		return MPS_OK;
	struct candidate *cand = malloc((p->capacity + 1) * sizeof *cand);
	if (!cand)
		return MPS_ERR_SYSTEM;
	counts->left = strays_leave(g, k_max, p, touched);
	enum mps_status rc = split_all(g, p, next_id, touched, &counts->splits);
	for (int k = g->levels - 1; k >= 0 && rc == MPS_OK; k--)
		rc = merge_level(g, centre_x, centre_y, nb, k, p, cand, next_id, touched,
				 &counts->merges);
	free(cand);
	return rc;
}

