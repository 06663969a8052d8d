/* test_forces.c - the force on the body against known answers, to round-off.
 *
 * On the body's W1 ring the pressure part is a surface sum with dS = dx per face particle and
 * dx/2 per face of a corner: for a uniform pressure it is exactly zero, for a linear field
 * P = a + b x + c y it is exactly -(b, c) D^2 (the "buoyancy" of the square, -grad P times its
 * area): the trapezoidal sum along each face is exact for linear functions. With the fluid at
 * rest and no viscous reaction, the coefficients follow from C = F / (0.5 rho U^2 D). Both the
 * even (D/dx = 10) and odd (D/dx = 15) lattice alignments are checked.
 *
 * geometry.body_surface = half_out puts the faces dx/2 outside the W1 centres: a ring of side
 * D - dx with D/dx particles a face, each standing for dx (corners to both faces), so a uniform
 * pressure still gives zero and a linear one -(b, c) D (D - dx) (P sampled dx/2 inside the
 * face). Its layout is checked against the geometry it claims: the nearest fluid dx/2 outside
 * the faces, every body particle's no-slip mirror image its reflection through the faces (the
 * midpoint on the square of side D), and the mirror velocities of a uniform stream -U on every
 * body particle off the faces: on W1 and WD under half_out, on WD only (W1 = 0) under w1. */
#include <math.h>

#include "physics/boundary.h"
#include "physics/forces.h"
#include "physics/sim.h"
#include "test_support.h"
#include "unit.h"

static void check_resolution(const char *d_over_dx, int half_out)
{
	char set_d[64];
	snprintf(set_d, sizeof set_d, "geometry.d_over_dx=%s", d_over_dx);
	const char *sets[] = {set_d, "geometry.length=1.0", "geometry.height=0.6",
			      "geometry.centre_x=0.3", "geometry.centre_y=0.3", "geometry.body=square",
			      half_out ? "geometry.body_surface=half_out" : "geometry.body_surface=w1",
			      NULL};
	const char *mode = half_out ? "half_out" : "w1";
	struct config c;
	test_config(&c, sets);
	struct sim *s = NULL;
	struct report rep = report_to(stderr);
	CHECK(sim_create(&c, &s, &rep) == MPS_OK, "sim_create");
	if (!s)
		return;
	struct particles *p = s->p;
	size_t ring = 0;
	for (size_t i = 0; i < p->count; i++)
		ring += p->type[i] == MPS_WALL1 && p->wall[i] == MPS_WALL_BODY;
	long n = lround(c.d_over_dx);
	long want_ring = half_out ? 4 * (n - 1) : 4 * n;
	CHECK(ring == (size_t)want_ring, "D/dx %s %s: %zu W1 on the ring, want %ld", d_over_dx, mode,
	      ring, want_ring);
	const double D = c.d, dx = D / (double)n, face = 0.5 * D, gap = half_out ? 0.5 * dx : 0.0;

	/* the geometry: nearest fluid, mirror images, mirror velocities of a uniform stream */
	double near = INFINITY, worst_mid = 0.0, worst_u = 0.0;
	for (size_t i = 0; i < p->count; i++) {
		double cheb = fmax(fabs(p->x[i] - c.centre_x), fabs(p->y[i] - c.centre_y));
		if (p->type[i] == MPS_FLUID)
			near = fmin(near, cheb), p->u[i] = c.u, p->v[i] = 0.0;
	}
	boundary_wall_velocities(&s->dom, s->p, s->nb, s->work.wall_u, s->work.wall_v);
	for (size_t i = 0; i < p->count; i++) {
		if (p->wall[i] != MPS_WALL_BODY)
			continue;
		double mx = p->x[i] - p->depth[i] * p->nx[i], my = p->y[i] - p->depth[i] * p->ny[i];
		double mid = fmax(fabs(mx - c.centre_x), fabs(my - c.centre_y));
		worst_mid = fmax(worst_mid, fabs(mid - face));
		double want_u = p->depth[i] > 0.0 ? -c.u : 0.0;
		if (p->type[i] == MPS_WALL1)
			CHECK((p->depth[i] > 0.0) == half_out, "%s: W1 depth %g", mode, p->depth[i]);
		worst_u = fmax(worst_u, fabs(s->work.wall_u[i] - want_u) + fabs(s->work.wall_v[i]));
	}
	CHECK(fabs(near - (face + dx - gap)) < 1e-12 * D, "D/dx %s %s: nearest fluid %.15g from the "
	      "centre, want %.15g", d_over_dx, mode, near, face + dx - gap);
	CHECK(worst_mid < 1e-12 * D, "D/dx %s %s: a mirror midpoint %.3g off the faces", d_over_dx,
	      mode, worst_mid);
	CHECK(worst_u < 1e-12 * c.u, "D/dx %s %s: mirror velocity off by %.3g", d_over_dx, mode,
	      worst_u);
	for (size_t i = 0; i < p->count; i++)
		p->u[i] = p->v[i] = 0.0;

	const double a = 3.0, b = -2.0, cc = 5.0, q = 0.5 * c.rho * c.u * c.u * D;
	const double area = half_out ? D * (D - dx) : D * D;
	struct forces f;
	for (int linear = 0; linear < 2; linear++) {
		for (size_t i = 0; i < p->count; i++) {
			p->p[i] = a + (linear ? b * p->x[i] + cc * p->y[i] : 0.0);
			s->work.visc_body_x[i] = s->work.visc_body_y[i] = 0.0;
		}
		forces_compute(&s->dom, p, s->work.visc_body_x, s->work.visc_body_y, &f);
		double fx = linear ? -b * area : 0.0, fy = linear ? -cc * area : 0.0;
		double scale = fabs(a) * D + fabs(b) * D * D + fabs(cc) * D * D;
		CHECK(fabs(f.fx_p - fx) < 1e-13 * scale && fabs(f.fy_p - fy) < 1e-13 * scale,
		      "D/dx %s %s, %s pressure: F = (%.17g, %.17g), want (%.17g, %.17g)", d_over_dx,
		      mode, linear ? "linear" : "uniform", f.fx_p, f.fy_p, fx, fy);
		CHECK(f.fx_v == 0.0 && f.fy_v == 0.0, "no viscous part at rest");
		CHECK(fabs(f.cd - fx / q) < 1e-12 * scale / q && fabs(f.cl - fy / q) < 1e-12 * scale / q,
		      "coefficients: cd %.6g want %.6g, cl %.6g want %.6g", f.cd, fx / q, f.cl, fy / q);
	}
	sim_destroy(&s);
}

int main(void)
{
	for (int half_out = 0; half_out < 2; half_out++) {
		check_resolution("10", half_out);
		check_resolution("15", half_out);
	}
	return unit_report();
}
