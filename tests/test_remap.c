/* test_remap.c - the remap of a run's flow onto another lattice (solver/remap.c).
 *
 * Source: a jittered lattice of spacing h = 0.01 (positions moved by up to 0.3 h, fixed
 * seed) in a 1 x 0.6 box, fluid except a band of wall particles along the lower edge (they
 * carry other values and must be ignored), with u, v, P linear in x and y. Destinations: a
 * lattice of spacing 0.4 h over the same box, fluid, one wall particle and one ghost (left
 * untouched). Checked against values computed here from the fields' formulas or by brute
 * force:
 *  - every destination fluid particle with source fluid within the radius takes the linear
 *    fit, which reproduces the linear fields to 1e-9 of their range (the Shepard mean would
 *    be off by O(h) of the gradient: 1e-3 here, so dropping the correction fails);
 *  - where every source particle within the radius lies on one line (a source of a single
 *    row), the fit falls back to the Shepard mean, equal to a brute-force weighted mean;
 *  - a destination with no source fluid within the radius but one within the cut-off takes
 *    the nearest one's values; with none, zeros and the count `empty`;
 *  - non-fluid destinations keep their values. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "physics/kernel.h"
#include "physics/neighbours.h"
#include "physics/particles.h"
#include "remap.h"
#include "test_support.h"
#include "unit.h"

static double fu(double x, double y) { return 0.3 + 2.0 * x - 1.5 * y; }
static double fv(double x, double y) { return -0.2 + 0.5 * x + 3.0 * y; }
static double fp(double x, double y) { return 100.0 - 40.0 * x + 25.0 * y; }

static void add(struct particles *p, double x, double y, enum mps_type t)
{
	size_t i;
	if (particles_add(p, x, y, t, t == MPS_FLUID ? MPS_WALL_NONE : MPS_WALL_SIDE, &i) != MPS_OK)
		abort();
	p->u[i] = fu(x, y), p->v[i] = fv(x, y), p->p[i] = fp(x, y);
	if (t != MPS_FLUID) /* values a wrong remap would pick up */
		p->u[i] = p->v[i] = p->p[i] = -7.0;
}

static struct neighbours *grid(const struct particles *src, double cutoff)
{
	const struct box b = {0, 0, -0.05, -0.05, 1.1, 0.7};
	struct neighbours *nb = NULL;
	size_t worst;
	if (neighbours_create(&b, cutoff, src->capacity, 128, &nb) != MPS_OK ||
	    neighbours_build(nb, src, &worst) != MPS_OK)
		abort();
	return nb;
}

static void check_linear(void)
{
	const double h = 0.01, radius = 2.1 * h;
	struct particles *src = NULL, *dst = NULL;
	if (particles_create(20000, &src) != MPS_OK || particles_create(40000, &dst) != MPS_OK)
		abort();
	uint64_t seed = 42;
	for (int j = 0; j <= 60; j++)
		for (int i = 0; i <= 100; i++)
			add(src, i * h + 0.3 * h * (2 * test_uniform01(&seed) - 1),
			    j * h + 0.3 * h * (2 * test_uniform01(&seed) - 1), j < 3 ? MPS_WALL1 : MPS_FLUID);
	struct neighbours *nb = grid(src, 3.3 * h);
	for (int j = 8; j < 150; j++)
		for (int i = 0; i <= 250; i++)
			add(dst, i * 0.4 * h, j * 0.4 * h, MPS_FLUID);
	add(dst, 0.5, 0.3, MPS_WALL1);
	add(dst, 0.5, 0.31, MPS_GHOST);
	const size_t wall = dst->count - 2, ghost = dst->count - 1;
	dst->u[wall] = dst->u[ghost] = 11.0;
	struct remap_counts n;
	remap_fields(src, nb, radius, dst, &n);
	double err = 0.0;
	for (size_t i = 0; i < wall; i++) {
		const double x = dst->x[i], y = dst->y[i];
		err = fmax(err, fabs(dst->u[i] - fu(x, y)) / 4.0);
		err = fmax(err, fabs(dst->v[i] - fv(x, y)) / 4.0);
		err = fmax(err, fabs(dst->p[i] - fp(x, y)) / 60.0);
	}
	printf("linear fields: %zu destinations, %zu linear, %zu Shepard, largest error %.2e of "
	       "the range\n", wall, n.linear, n.shepard, err);
	CHECK(n.linear == wall && n.shepard == 0 && n.nearest == 0 && n.empty == 0,
	      "every fluid destination takes the linear fit (%zu linear, %zu Shepard, %zu "
	      "nearest, %zu none of %zu)", n.linear, n.shepard, n.nearest, n.empty, wall);
	CHECK(err < 1e-9, "linear fields reproduced to %.2e of their range (want < 1e-9)", err);
	CHECK(dst->u[wall] == 11.0 && dst->u[ghost] == 11.0, "non-fluid destinations untouched");
	neighbours_destroy(&nb);
	particles_destroy(&src);
	particles_destroy(&dst);
}

static void check_fallbacks(void)
{
	const double h = 0.01, radius = 2.1 * h;
	struct particles *src = NULL, *dst = NULL;
	if (particles_create(200, &src) != MPS_OK || particles_create(10, &dst) != MPS_OK)
		abort();
	for (int i = 0; i <= 100; i++) /* one row: collinear */
		add(src, i * h, 0.3, MPS_FLUID);
	add(src, 0.9, 0.5, MPS_FLUID); /* alone */
	struct neighbours *nb = grid(src, 3.3 * h);
	add(dst, 0.4237, 0.3 + 0.5 * h, MPS_FLUID);        /* Shepard */
	add(dst, 0.9 + 2.5 * h, 0.5 + 0.5 * h, MPS_FLUID); /* nearest: 2.55 h away */
	add(dst, 0.1, 0.5, MPS_FLUID);                     /* none within the cut-off */
	struct remap_counts n;
	remap_fields(src, nb, radius, dst, &n);
	double sw = 0, su = 0, sp = 0;
	for (size_t j = 0; j < src->count; j++) {
		const double r = hypot(src->x[j] - dst->x[0], src->y[j] - dst->y[0]);
		if (r < radius) {
			const double w = kernel_w(r, radius);
			sw += w, su += w * src->u[j], sp += w * src->p[j];
		}
	}
	CHECK(n.shepard == 1 && n.nearest == 1 && n.empty == 1 && n.linear == 0,
	      "fallback counts: Shepard %zu, nearest %zu, none %zu, linear %zu (want 1 1 1 0)",
	      n.shepard, n.nearest, n.empty, n.linear);
	CHECK(fabs(dst->u[0] - su / sw) < 1e-12 && fabs(dst->p[0] - sp / sw) < 1e-10,
	      "collinear source: the Shepard mean (u %.15g, want %.15g)", dst->u[0], su / sw);
	CHECK(dst->u[1] == fu(0.9, 0.5) && dst->p[1] == fp(0.9, 0.5),
	      "nothing within the radius: the nearest source particle's values");
	CHECK(dst->u[2] == 0.0 && dst->v[2] == 0.0 && dst->p[2] == 0.0,
	      "nothing within the cut-off: zeros");
	neighbours_destroy(&nb);
	particles_destroy(&src);
	particles_destroy(&dst);
}

int main(void)
{
	check_linear();
	check_fallbacks();
	return unit_report();
}
