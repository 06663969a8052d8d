/* test_neighbours.c - cell grid and neighbour lists (solver/neighbours.c) against brute force.
 *
 * Fixture: 3000 random particles (fixed seed) in a 1 x 0.7 box whose corner is not the origin,
 * one in ten a ghost, cut-off 0.045 (so the cell counts 22 x 15 do not divide the box
 * evenly). Three boxes: (a) non-periodic, with a few particles just outside the box (escaped
 * particles exist there until they are converted; the grid clamps them to edge cells);
 * (b) periodic in x; (c) periodic in x and y, each with particles on the periodic faces.
 * Checked against an O(N^2) search written here with its own minimum image
 * (d - L round(d/L)), with the same strict test r^2 < cutoff^2:
 *  - every non-ghost particle's list equals the brute-force set (sorted, so duplicates and
 *    missing entries both show), ghosts have empty lists and appear in no list;
 *  - neighbours_query at random points and radii <= cut-off equals brute force, and with a
 *    too small `cap` still returns the full count and writes only cap entries;
 *  - max_per = largest brute-force count builds; one less is MPS_ERR_CAPACITY with *worst a
 *    particle whose brute-force count exceeds max_per;
 *  - after neighbours_split, each list is the unsplit one partitioned (the partners within
 *    the inner cut-off first, brute force deciding which), each part in the unsplit order,
 *    and neighbours_span walks the inner part exactly up to the inner radius; the same with
 *    each particle's cut-off and radius scaled by 1, 1/2 or 1/4 (neighbours_scale_inner);
 *  - lists are identical, in order, with 1 and with several OpenMP threads (the scaled
 *    split's);
 *  - a periodic box of exactly 3 cells per direction (the smallest allowed) is still right,
 *    and fewer than 3 is MPS_ERR_INPUT.
 * All comparisons are exact: both sides compute the same separations in the same way. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "physics/neighbours.h"
#include "physics/particles.h"
#include "test_support.h"
#include "unit.h"

#define N 3000
#define MAX_PER 128

static int cmp_u32(const void *a, const void *b)
{
	uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
	return (x > y) - (x < y);
}

static double min_image(double d, int periodic, double len)
{
	return periodic ? d - len * round(d / len) : d;
}

/* Brute force: non-ghost particles j with |r_j - (x, y)| < radius, j != skip, sorted. */
static size_t brute(const struct box *b, const struct particles *p, double x, double y,
		    double radius, size_t skip, uint32_t *out)
{
	size_t k = 0;
	for (size_t j = 0; j < p->count; j++) {
		if (j == skip || p->type[j] == MPS_GHOST)
			continue;
		double dx = min_image(p->x[j] - x, b->periodic_x, b->lx);
		double dy = min_image(p->y[j] - y, b->periodic_y, b->ly);
		if (dx * dx + dy * dy < radius * radius)
			out[k++] = (uint32_t)j;
	}
	return k;
}

static int same_set(uint32_t *a, size_t na, uint32_t *b, size_t nb)
{
	if (na != nb)
		return 0;
	qsort(a, na, sizeof *a, cmp_u32);
	qsort(b, nb, sizeof *b, cmp_u32);
	return memcmp(a, b, na * sizeof *a) == 0;
}

static void fill(struct particles *p, const struct box *b, size_t n, uint64_t seed)
{
	p->count = 0;
	for (size_t i = 0; i < n; i++) {
		double x = b->x0 + b->lx * test_uniform01(&seed);
		double y = b->y0 + b->ly * test_uniform01(&seed);
		enum mps_type t = test_uniform01(&seed) < 0.1 ? MPS_GHOST : MPS_FLUID;
		if (i % 500 == 1)
			x = b->x0; /* on the lower face */
		if (i % 500 == 2)
			y = nextafter(b->y0 + b->ly, b->y0); /* just below the upper face */
		if (!b->periodic_x && i % 300 == 3)
			x = b->x0 - 0.03 * test_uniform01(&seed); /* escaped to the left */
		if (!b->periodic_y && i % 300 == 4)
			y = b->y0 + b->ly + 0.03 * test_uniform01(&seed); /* escaped upwards */
		size_t idx;
		if (particles_add(p, x, y, t, MPS_WALL_NONE, &idx) != MPS_OK)
			abort();
	}
}

/* Returns the largest brute-force count, for the capacity check. */
static size_t check_lists(const struct neighbours *nb, const struct particles *p,
			  const char *name)
{
	static uint32_t got[MAX_PER], want[N];
	static unsigned char listed[N];
	size_t bad = 0, ghost_bad = 0, largest = 0;
	memset(listed, 0, sizeof listed);
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] == MPS_GHOST) {
			ghost_bad += nb->count[i] != 0;
			continue;
		}
		size_t nw = brute(&nb->box, p, p->x[i], p->y[i], nb->cutoff, i, want);
		size_t ng = nb->count[i];
		memcpy(got, neighbours_of(nb, i), ng * sizeof *got);
		for (size_t k = 0; k < ng; k++)
			listed[got[k]] = 1;
		bad += !same_set(got, ng, want, nw);
		if (nw > largest)
			largest = nw;
	}
	for (size_t i = 0; i < p->count; i++)
		ghost_bad += p->type[i] == MPS_GHOST && listed[i];
	printf("%s: %zu particles, %zu ghosts, up to %zu neighbours\n", name, p->count,
	       particles_count_type(p, MPS_GHOST), largest);
	CHECK(bad == 0, "%s: %zu lists differ from brute force", name, bad);
	CHECK(ghost_bad == 0, "%s: %zu ghosts with a list or in a list", name, ghost_bad);
	return largest;
}

static void check_queries(const struct neighbours *nb, const struct particles *p,
			  const char *name, uint64_t seed)
{
	static uint32_t got[N], want[N];
	const struct box *b = &nb->box;
	size_t bad = 0, bad_cap = 0;
	for (int q = 0; q < 500; q++) {
		double x = b->x0 + b->lx * test_uniform01(&seed);
		double y = b->y0 + b->ly * test_uniform01(&seed);
		double radius = nb->cutoff * (q % 5 == 0 ? 1.0 : test_uniform01(&seed));
		size_t nw = brute(b, p, x, y, radius, SIZE_MAX, want);
		size_t ng = neighbours_query(nb, p, x, y, radius, got, N);
		bad += !same_set(got, ng, want, nw);
		if (nw > 2) {
			uint32_t sentinel = UINT32_MAX;
			got[2] = sentinel;
			size_t nc = neighbours_query(nb, p, x, y, radius, got, 2);
			bad_cap += nc != nw || got[2] != sentinel;
		}
	}
	CHECK(bad == 0, "%s: %zu of 500 queries differ from brute force", name, bad);
	CHECK(bad_cap == 0, "%s: %zu queries with cap = 2 wrong count or overran", name, bad_cap);
}

static void check_capacity(const struct box *b, const struct particles *p, double cutoff,
			   size_t largest, const char *name)
{
	static uint32_t want[N];
	struct neighbours *nb = NULL;
	size_t worst = SIZE_MAX;
	if (neighbours_create(b, cutoff, N, largest, &nb) != MPS_OK)
		abort();
	enum mps_status s = neighbours_build(nb, p, &worst);
	CHECK(s == MPS_OK, "%s: max_per = %zu (the largest count) gave status %d", name, largest,
	      (int)s);
	neighbours_destroy(&nb);
	if (neighbours_create(b, cutoff, N, largest - 1, &nb) != MPS_OK)
		abort();
	s = neighbours_build(nb, p, &worst);
	CHECK(s == MPS_ERR_CAPACITY, "%s: max_per = %zu gave status %d, expected capacity", name,
	      largest - 1, (int)s);
	int ok = worst < p->count && p->type[worst] != MPS_GHOST &&
		 brute(b, p, p->x[worst], p->y[worst], cutoff, worst, want) > largest - 1;
	CHECK(ok, "%s: *worst = %zu is not a particle with more than %zu neighbours", name, worst,
	      largest - 1);
	neighbours_destroy(&nb);
}

static void check_threads(const struct neighbours *nb, const struct particles *p,
			  const char *name)
{
#ifdef _OPENMP
	struct neighbours *one = NULL;
	size_t worst;
	int threads = omp_get_max_threads();
	omp_set_num_threads(1);
	if (neighbours_create(&nb->box, nb->cutoff, N, MAX_PER, &one) != MPS_OK)
		abort();
	if (nb->inner_cutoff < nb->cutoff)
		neighbours_split(one, nb->inner_cutoff, nb->inner_radius);
	neighbours_scale_inner(one, nb->inner_scale);
	if (neighbours_build(one, p, &worst) != MPS_OK)
		abort();
	omp_set_num_threads(threads);
	int same = memcmp(one->count, nb->count, p->count * sizeof *nb->count) == 0 &&
		   memcmp(one->inner, nb->inner, p->count * sizeof *nb->inner) == 0;
	for (size_t i = 0; same && i < p->count; i++)
		same = memcmp(neighbours_of(one, i), neighbours_of(nb, i),
			      nb->count[i] * sizeof(uint32_t)) == 0;
	CHECK(same, "%s: lists with 1 thread differ from %d threads", name, threads);
	neighbours_destroy(&one);
#else
	(void)nb, (void)p, (void)name;
#endif
}

/* After neighbours_split: the same sets; the first inner[i] entries are the unsplit list's
 * partners within the inner cut-off (brute force decides which) in the unsplit order, the
 * rest its other partners in the unsplit order. With scale (neighbours_scale_inner, as
 * particles of several sizes take it) the same with i's inner cut-off and radius times
 * scale[i]. */
static void check_split(struct neighbours *nb, const struct particles *p, const double *scale,
			const char *name)
{
	static uint32_t whole[N * MAX_PER], got[MAX_PER], want[N];
	static uint32_t start[N + 1];
	size_t worst;
	neighbours_split(nb, nb->cutoff, 0.0); /* the unsplit lists first */
	neighbours_scale_inner(nb, NULL);
	CHECK(neighbours_build(nb, p, &worst) == MPS_OK, "%s: unsplit build failed", name);
	start[0] = 0;
	for (size_t i = 0; i < p->count; i++) {
		memcpy(whole + start[i], neighbours_of(nb, i), nb->count[i] * sizeof *whole);
		start[i + 1] = start[i] + nb->count[i];
	}
	const double inner0 = 0.55 * nb->cutoff, radius0 = 0.45 * nb->cutoff;
	neighbours_split(nb, inner0, radius0);
	neighbours_scale_inner(nb, scale);
	CHECK(neighbours_build(nb, p, &worst) == MPS_OK, "%s: split build failed", name);
	size_t bad_order = 0, bad_inner = 0, bad_span = 0, scaled = 0;
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] == MPS_GHOST)
			continue;
		const double si = scale ? scale[i] : 1.0, inner = inner0 * si, radius = radius0 * si;
		scaled += si != 1.0;
		const uint32_t *li = neighbours_of(nb, i);
		uint32_t in = 0, out = nb->inner[i], n = start[i + 1] - start[i];
		bad_order += nb->count[i] != n;
		for (uint32_t k = 0; k < n && nb->count[i] == n; k++) {
			uint32_t j = whole[start[i] + k];
			double dx = min_image(p->x[j] - p->x[i], nb->box.periodic_x, nb->box.lx);
			double dy = min_image(p->y[j] - p->y[i], nb->box.periodic_y, nb->box.ly);
			int is_in = dx * dx + dy * dy < inner * inner;
			bad_order += is_in ? (in >= nb->inner[i] || li[in++] != j)
					   : (out >= n || li[out++] != j);
		}
		size_t nw = brute(&nb->box, p, p->x[i], p->y[i], inner, i, want);
		memcpy(got, li, nb->inner[i] * sizeof *got);
		bad_inner += !same_set(got, nb->inner[i], want, nw);
		bad_span += neighbours_span(nb, i, radius) != nb->inner[i] ||
			    neighbours_span(nb, i, nextafter(radius, 1.0)) != nb->count[i];
	}
	CHECK(!scale || scaled > p->count / 2, "%s: the scaled split scaled %zu lists", name,
	      scaled);
	CHECK(bad_order == 0, "%s: %zu split lists are not the unsplit order partitioned%s", name,
	      bad_order, scale ? " (scaled)" : "");
	CHECK(bad_inner == 0, "%s: %zu inner parts differ from brute force%s", name, bad_inner,
	      scale ? " (scaled)" : "");
	CHECK(bad_span == 0, "%s: %zu spans wrong%s", name, bad_span, scale ? " (scaled)" : "");
}

static void run_case(struct particles *p, const struct box *b, double cutoff, size_t n,
		     const char *name, uint64_t seed)
{
	struct neighbours *nb = NULL;
	size_t worst = 0;
	fill(p, b, n, seed);
	CHECK(neighbours_create(b, cutoff, N, MAX_PER, &nb) == MPS_OK, "%s: create failed", name);
	if (!nb)
		return;
	CHECK(neighbours_build(nb, p, &worst) == MPS_OK, "%s: build failed at %zu", name, worst);
	size_t largest = check_lists(nb, p, name);
	check_queries(nb, p, name, seed + 1);
	check_threads(nb, p, name);
	check_split(nb, p, NULL, name);
	static double scale[N]; /* three sizes: 1, 1/2, 1/4 of the coarsest */
	for (size_t i = 0; i < p->count; i++)
		scale[i] = 1.0 / (double)(1u << (i % 3));
	check_split(nb, p, scale, name);
	check_threads(nb, p, name);
	neighbours_destroy(&nb);
	check_capacity(b, p, cutoff, largest, name);
}

int main(void)
{
	struct particles *p = NULL;
	if (particles_create(N, &p) != MPS_OK)
		return 1;
	const double cutoff = 0.045;
	struct box open = {0, 0, -0.4, 0.15, 1.0, 0.7};
	struct box px = {1, 0, -0.4, 0.15, 1.0, 0.7};
	struct box pxy = {1, 1, -0.4, 0.15, 1.0, 0.7};
	run_case(p, &open, cutoff, N, "non-periodic", 11);
	run_case(p, &px, cutoff, N, "periodic x", 22);
	run_case(p, &pxy, cutoff, N, "periodic x, y", 33);
	/* Smallest periodic grid: 3 x 3 cells of 0.15 (cut-off 0.14 -> floor(0.45/0.14) = 3),
	 * 200 particles (about 60 neighbours each). */
	struct box small = {1, 1, 0.0, 0.0, 0.45, 0.45};
	run_case(p, &small, 0.14, 200, "periodic 3 x 3 cells", 44);
	struct neighbours *nb = NULL;
	struct box tiny = {1, 0, 0.0, 0.0, 0.25, 1.0};
	CHECK(neighbours_create(&tiny, 0.1, N, MAX_PER, &nb) == MPS_ERR_INPUT && !nb,
	      "periodic box of 2 cells was accepted");
	particles_destroy(&p);
	return unit_report();
}
