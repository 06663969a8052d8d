/* test_forces.c - the force on the body against known answers, to round-off.
 *
 * On the body's W1 ring the pressure part is a surface sum with dS = dx per face particle and
 * dx/2 per face of a corner: for a uniform pressure it is exactly zero, for a linear field
 * P = a + b x + c y it is exactly -(b, c) D^2 (the "buoyancy" of the square, -grad P times its
 * area): the trapezoidal sum along each face is exact for linear functions. With the fluid at
 * rest and no viscous reaction, the coefficients follow from C = F / (0.5 rho U^2 D). Both the
 * even (D/dx = 10) and odd (D/dx = 15) lattice alignments are checked. */
#include <math.h>

#include "forces.h"
#include "sim.h"
#include "test_support.h"
#include "unit.h"

static void check_resolution(const char *d_over_dx)
{
	char set_d[64];
	snprintf(set_d, sizeof set_d, "geometry.d_over_dx=%s", d_over_dx);
	const char *sets[] = {set_d, "geometry.length=1.0", "geometry.height=0.6",
			      "geometry.centre_x=0.3", "geometry.centre_y=0.3", "geometry.body=square",
			      NULL};
	struct config c;
	test_config(&c, sets);
	struct sim *s = NULL;
	CHECK(sim_create(&c, &s, stderr) == MPS_OK, "sim_create");
	if (!s)
		return;
	struct particles *p = s->p;
	size_t ring = 0;
	for (size_t i = 0; i < p->count; i++)
		ring += p->type[i] == MPS_WALL1 && p->wall[i] == MPS_WALL_BODY;
	long n = lround(c.d_over_dx);
	CHECK(ring == (size_t)(4 * n), "D/dx %s: %zu W1 on the ring, want %ld", d_over_dx, ring, 4 * n);

	const double a = 3.0, b = -2.0, cc = 5.0, D = c.d, q = 0.5 * c.rho * c.u * c.u * D;
	struct forces f;
	for (int linear = 0; linear < 2; linear++) {
		for (size_t i = 0; i < p->count; i++) {
			p->p[i] = a + (linear ? b * p->x[i] + cc * p->y[i] : 0.0);
			s->fvx[i] = s->fvy[i] = 0.0;
		}
		forces_compute(s, &f);
		double fx = linear ? -b * D * D : 0.0, fy = linear ? -cc * D * D : 0.0;
		double scale = fabs(a) * D + fabs(b) * D * D + fabs(cc) * D * D;
		CHECK(fabs(f.fx_p - fx) < 1e-13 * scale && fabs(f.fy_p - fy) < 1e-13 * scale,
		      "D/dx %s, %s pressure: F = (%.17g, %.17g), want (%.17g, %.17g)", d_over_dx,
		      linear ? "linear" : "uniform", f.fx_p, f.fy_p, fx, fy);
		CHECK(f.fx_v == 0.0 && f.fy_v == 0.0, "no viscous part at rest");
		CHECK(fabs(f.cd - fx / q) < 1e-12 * scale / q && fabs(f.cl - fy / q) < 1e-12 * scale / q,
		      "coefficients: cd %.6g want %.6g, cl %.6g want %.6g", f.cd, fx / q, f.cl, fy / q);
	}
	sim_destroy(&s);
}

int main(void)
{
	check_resolution("10");
	check_resolution("15");
	return unit_report();
}
