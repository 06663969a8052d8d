/* test_layout.c - the initial layout with refined zones (solver/physics/lattice.c,
 * docs/method.md 10.6): the nested lattices, the body at the finest level, and that a split
 * coarse particle's children land on the finer lattice.
 *
 * Cases: the Taylor-Green box (cases/taylor-green.ini at D/dx = 20) with one zone, and the
 * square at Re = 200 (cases/square-re200-d10.ini, D/dx = 10) with two levels and the default
 * zones (D/dx 10 / 20 / 40), and with three (cases/square-re200-z50.ini, D/dx 6.25 / 12.5 /
 * 25 / 50). Oracles and tolerances:
 *  - the cells (side l_i around each particle) of the fluid and the body tile the laid-out
 *    region: their areas sum to the fluid columns' and rows' extent on the coarsest lattice
 *    (1e-12 relative), and on the box no two cells overlap (an O(N^2) search, by more than
 *    1e-9 of a spacing);
 *  - every particle of level k lies on the level's lattice: (x - x_c)/l_k - o_k whole to
 *    1e-9, o_k from the finest level's body-aligned offset by o_{k-1} = (o_k + 1/2)/2, and
 *    in its zone exactly when its parent cell overlaps the zone (the case's box);
 *  - the body's W1 and dummies all at the finest spacing, each W1 on its ring:
 *    max(|x - x_c|, |y - y_c|) = D/2 (body_surface = w1) or D/2 - l/2 (half_out), to 1e-9
 *    of a spacing;
 *  - mr_split of every coarse particle bordering a zone puts its four children on the finer
 *    level's lattice (to 1e-9), none on an existing particle;
 *  - the per-level counts of struct geometry add up to the fluid count, and the uniform
 *    layout (levels = 0) keeps its count and spacing;
 *  - the neighbour lists, each to its particle's reach (sim_sizes.h sizes_reach), hold
 *    every pair within the largest operator's pair radius k_max (l_i + l_j)/2, against a
 *    search over all particles (every 7th particle's). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "physics/multires.h"
#include "physics/sim.h"
#include "test_support.h"
#include "unit.h"

/* The offsets o_0 .. o_L of the levels, from the finest (whole or half a spacing) up. */
static void level_offsets(const struct config *c, int levels, double *o)
{
	const long nd = lround(c->d_over_dx) << levels;
	const int half_out = c->body == MPS_BODY_SQUARE && c->body_surface == MPS_SURFACE_HALF_OUT;
	o[levels] = ((nd % 2) != half_out) ? 0.5 : 0.0;
	for (int k = levels; k > 0; k--)
		o[k - 1] = 0.5 * (o[k] + 0.5);
}

static int level_of(double l, double dx0)
{
	int k = 0;
	while (k < MPS_ZONES_MAX && fabs(l - dx0 / (1 << k)) > 1e-9 * dx0)
		k++;
	return k;
}

static double off_lattice(double v, double ctr, double h, double o)
{
	double q = (v - ctr) / h - o;
	return fabs(q - nearbyint(q));
}

static void check_case(const char *name, const char *path, const char *const *sets, int brute)
{
	struct config c;
	test_case_config(&c, path, sets);
	struct report rep = report_to(stderr);
	struct sim *s = NULL;
	if (sim_create(&c, &s, &rep) != MPS_OK) {
		CHECK(0, "%s: sim_create", name);
		return;
	}
	const struct geometry *g = &s->dom.geo;
	const struct layout *lay = &s->dom.lattice;
	struct particles *p = s->p;
	const int L = c.resolution_levels;
	const double dx0 = g->dx;
	double o[MPS_ZONES_MAX + 1];
	level_offsets(&c, L, o);
	CHECK(fabs(g->offset - o[0]) < 1e-15, "%s: the coarsest offset %g (expected %g)", name,
	      g->offset, o[0]);
	/* tiling: the areas, the lattices, the zones */
	double area = 0.0, worst_lattice = 0.0;
	size_t per_level[MPS_ZONES_MAX + 1] = {0}, wrong_zone = 0, body_coarse = 0, w1_off = 0, nf = 0;
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] == MPS_GHOST || p->wall[i] == MPS_WALL_SIDE ||
		    p->wall[i] == MPS_WALL_PISTON)
			continue;
		const double l = p->l[i];
		const int k = level_of(l, dx0);
		area += l * l;
		worst_lattice = fmax(worst_lattice, fmax(off_lattice(p->x[i], c.centre_x, l, o[k]),
							 off_lattice(p->y[i], c.centre_y, l, o[k])));
		/* level k exactly when the parent cells of levels 0 .. k-1 overlap their zones */
		int expect = 0;
		for (int z = 0; z < L; z++) {
			const double h = dx0 / (1 << z), hp = h; /* the cell of level z holding i */
			const double cx = c.centre_x + (nearbyint((p->x[i] - c.centre_x) / hp - o[z]) + o[z]) * hp;
			const double cy = c.centre_y + (nearbyint((p->y[i] - c.centre_y) / hp - o[z]) + o[z]) * hp;
			const double *zb = c.zone_over_d[z], m = 0.5 * h - 1e-9 * h;
			if (cx + m > c.centre_x + zb[0] * c.d && cx - m < c.centre_x + zb[1] * c.d &&
			    cy + m > c.centre_y + zb[2] * c.d && cy - m < c.centre_y + zb[3] * c.d)
				expect = z + 1;
			else
				break;
		}
		wrong_zone += expect != k;
		if (p->type[i] == MPS_FLUID) {
			per_level[k]++, nf++;
		} else {
			body_coarse += k != L;
			if (p->type[i] == MPS_WALL1)
				w1_off += fabs(fmax(fabs(p->x[i] - c.centre_x), fabs(p->y[i] - c.centre_y)) -
					       g->body_half) > 1e-9 * l;
		}
	}
	const double region = (double)(lay->c1 - lay->c0 + 1) * (double)(lay->r1 - lay->r0 + 1) *
			       dx0 * dx0;
	CHECK(fabs(area - region) <= 1e-12 * region, "%s: cells' area %.15g against the region's %.15g",
	      name, area, region);
	CHECK(worst_lattice < 1e-9, "%s: every particle on its level's lattice (worst %.2g)", name,
	      worst_lattice);
	CHECK(wrong_zone == 0, "%s: %zu particles at a level their zones do not give", name,
	      wrong_zone);
	CHECK(body_coarse == 0 && w1_off == 0, "%s: body at the finest level (%zu not), W1 on the "
	      "faces (%zu not)", name, body_coarse, w1_off);
	CHECK(nf == g->n_fluid0, "%s: %zu fluid particles (geometry: %zu)", name, nf, g->n_fluid0);
	printf("%s: fluid per level", name);
	for (int k = 0; k <= MPS_ZONES_MAX; k++) {
		CHECK(per_level[k] == g->n_level[k], "%s: level %d: %zu particles (geometry: %zu)",
		      name, k, per_level[k], g->n_level[k]);
		CHECK((per_level[k] > 0) == (k <= L), "%s: level %d: %zu particles with %d zones",
		      name, k, per_level[k], L);
		if (k <= L)
			printf(" %s%zu", k ? "/ " : "", per_level[k]);
	}
	printf(", %zu in all\n", nf);
	if (brute) { /* no two cells overlap */
		size_t overlaps = 0;
		for (size_t i = 0; i < p->count; i++)
			for (size_t j = i + 1; j < p->count; j++) {
				if (p->type[i] == MPS_GHOST || p->type[j] == MPS_GHOST)
					continue;
				double h = 0.5 * (p->l[i] + p->l[j]) - 1e-9 * fmin(p->l[i], p->l[j]);
				double ddx, ddy;
				box_sep(&s->dom.box, p->x[j] - p->x[i], p->y[j] - p->y[i], &ddx, &ddy);
				overlaps += fabs(ddx) < h && fabs(ddy) < h;
			}
		CHECK(overlaps == 0, "%s: %zu overlapping cells", name, overlaps);
	}
	/* the neighbour lists with each particle's reach (sizes_reach) hold every partner
	 * within the largest operator's pair radius k_max (l_i + l_j)/2: against a search over
	 * all particles, for every 7th particle */
	if (L > 0) {
		const struct neighbours *nb = s->nb;
		const double kmax = s->dom.re_max / dx0;
		size_t missing = 0, pairs = 0, longest = 0;
		for (size_t i = 0; i < p->count; i += 7) {
			if (p->type[i] == MPS_GHOST)
				continue;
			const uint32_t *li = neighbours_of(nb, i);
			longest = nb->count[i] > longest ? nb->count[i] : longest;
			for (size_t j = 0; j < p->count; j++) {
				if (j == i || p->type[j] == MPS_GHOST)
					continue;
				double ddx, ddy, r = kmax * 0.5 * (p->l[i] + p->l[j]);
				box_sep(&s->dom.box, p->x[j] - p->x[i], p->y[j] - p->y[i], &ddx, &ddy);
				if (ddx * ddx + ddy * ddy >= r * r)
					continue;
				int found = 0;
				for (uint32_t k = 0; k < nb->count[i] && !found; k++)
					found = li[k] == j;
				missing += !found, pairs++;
			}
		}
				CHECK(pairs > 0 && missing == 0, "%s: %zu of %zu pairs within k_max (l_i + l_j)/2 "
		      "missing from the lists", name, missing, pairs);
		printf("%s: lists hold all %zu pairs sampled; the longest list %zu of %zu slots\n",
		       name, pairs, longest, nb->max_per);
	}
	/* the children of every coarser particle bordering a finer one: on the finer lattice */
	if (L > 0) {
		const size_t n = p->count;
		size_t tested = 0, off = 0;
		struct particles *q = NULL;
		if (particles_create(4, &q) != MPS_OK)
			abort();
		for (size_t i = 0; i < n; i++) {
			if (p->type[i] != MPS_FLUID)
				continue;
			const int k = level_of(p->l[i], dx0);
			if (k == L)
				continue;
			int borders = 0; /* a finer particle within 1.5 spacings */
			for (size_t j = 0; j < n && !borders; j++)
				borders = p->type[j] == MPS_FLUID && p->l[j] < p->l[i] &&
					  fabs(p->x[j] - p->x[i]) < 1.5 * p->l[i] &&
					  fabs(p->y[j] - p->y[i]) < 1.5 * p->l[i];
			if (!borders)
				continue;
			size_t a, kids[4];
			q->count = 0;
			if (particles_add(q, p->x[i], p->y[i], MPS_FLUID, MPS_WALL_NONE, &a) != MPS_OK)
				abort();
			q->l[a] = p->l[i];
			int64_t next = 0;
			if (mr_split(q, a, NULL, &next, kids) != MPS_OK)
				abort();
			for (int m = 0; m < 4; m++)
				off += off_lattice(q->x[kids[m]], c.centre_x, q->l[kids[m]], o[k + 1]) > 1e-9 ||
				       off_lattice(q->y[kids[m]], c.centre_y, q->l[kids[m]], o[k + 1]) > 1e-9;
			tested++;
		}
		particles_destroy(&q);
		CHECK(tested > 0 && off == 0, "%s: children of %zu border particles on the finer "
		      "lattice (%zu off)", name, tested, off);
	}
	sim_destroy(&s);
}

int main(void)
{
	const char *tg[] = {"geometry.d_over_dx=20", "resolution.levels=1",
			    "resolution.transition_over_dx=3.1",
			    "resolution.zone1_x0_over_d=-0.2", "resolution.zone1_x1_over_d=0.23",
			    "resolution.zone1_y0_over_d=-0.29", "resolution.zone1_y1_over_d=0.1", NULL};
	check_case("taylor-green, one zone", "cases/taylor-green.ini", tg, 1);
	const char *sq2[] = {"resolution.levels=2", NULL};
	check_case("square Re 200, two levels", "cases/square-re200-d10.ini", sq2, 0);
	const char *sq3[] = {NULL};
	check_case("square Re 200, three levels", "cases/square-re200-z50.ini", sq3, 0);
	const char *sq1[] = {"resolution.levels=1", "geometry.body_surface=half_out", NULL};
	check_case("square Re 200, one level, half_out", "cases/square-re200-d10.ini", sq1, 0);
	const char *uni[] = {NULL};
	check_case("square Re 200, uniform", "cases/square-re200-d10.ini", uni, 0);
	return unit_report();
}
