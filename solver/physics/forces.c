/* forces.c - force on the body and Cd, Cl (see forces.h). */
#include "physics/forces.h"

#include <math.h>


void forces_compute(const struct domain *dom, const struct particles *p, const double *visc_x,
		    const double *visc_y, struct forces *f)
{
	const struct config *c = &dom->cfg;
	const double half = dom->geo.body_half, dx = dom->geo.dx, tol = 1e-6 * dx;
	const int sized = dom->geo.levels > 0;
	/* a W1 particle stands for its own spacing l of the face (dx in a one-size case); a
	 * corner's share of each face: l/2 with the faces through the W1 centres, l with them
	 * l/2 outside (each of a face's D/l W1 particles then stands for l of it) */
	double fxp = 0.0, fyp = 0.0, fxv = 0.0, fyv = 0.0;
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] == MPS_FLUID) {
			/* with zones each particle's own mass rho l_i^2 (m below then rho) */
			const double v = sized ? p->l[i] * p->l[i] : 1.0;
			fxv -= v * visc_x[i], fyv -= v * visc_y[i];
			continue;
		}
		if (p->type[i] != MPS_WALL1 || p->wall[i] != MPS_WALL_BODY)
			continue;
		const double l = p->l[i], ds_corner = dom->geo.body_gap > 0.0 ? l : 0.5 * l;
		double rx = p->x[i] - c->centre_x, ry = p->y[i] - c->centre_y;
		int onx = fabs(fabs(rx) - half) < tol, ony = fabs(fabs(ry) - half) < tol;
		double ds = (onx && ony) ? ds_corner : l;
		if (onx)
			fxp -= p->p[i] * (rx > 0 ? 1.0 : -1.0) * ds;
		if (ony)
			fyp -= p->p[i] * (ry > 0 ? 1.0 : -1.0) * ds;
	}
	const double m = sized ? c->rho : c->rho * dx * dx;
	fxv *= m, fyv *= m;
	const double q = 0.5 * c->rho * c->u * c->u * c->d;
	f->fx_p = fxp, f->fy_p = fyp, f->fx_v = fxv, f->fy_v = fyv;
	f->cd_p = fxp / q, f->cd_v = fxv / q, f->cl_p = fyp / q, f->cl_v = fyv / q;
	f->cd = f->cd_p + f->cd_v, f->cl = f->cl_p + f->cl_v;
}
