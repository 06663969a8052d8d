/* forces.h - force on the body per unit span, and its coefficients (docs/method.md section 5).
 *
 * Pressure part: surface integration over the body's W1 ring, F_p = - sum_k P_k n_k dS_k, with
 * n_k the outward face normal and dS_k = dx on a face, dx/2 for each of the two faces of a
 * corner particle (the ring is then exactly 4 D long). geometry.body_surface says where the
 * faces are: through the W1 centres (w1, the default), or dx/2 outside them (half_out: a ring
 * of side D - dx, whose D/dx particles along a face, corners included, stand for dx each, so
 * again 4 D in all; P is then sampled dx/2 inside the face and the sum does not correct
 * that: a linear field gives -grad P D (D - dx), not D^2). The choice moves Cd by O(dx/D)
 * (docs/validation.md).
 * Viscous part: the exact reaction of the viscous accelerations the body imposes on the
 * fluid in Step 1, F_v = - sum_{i in F} rho dx^2 nu 2d/(lambda n0) sum_{k in body}
 * W(r_ik; re_l) (u~_k - u_i), u~_k the no-slip (mirror) velocity of body particle k.
 * Coefficients: C = F / (0.5 rho U^2 D) with U the inflow velocity after the ramp and D the
 * side of the square (the paper's eq. 10). */
#ifndef MPS_FORCES_H
#define MPS_FORCES_H

#include "physics/domain.h"
#include "physics/particles.h"

struct forces {
	double fx_p, fy_p, fx_v, fy_v; /* N/m: pressure and viscous parts */
	double cd, cl, cd_p, cd_v, cl_p, cl_v;
};

/* From the state after a step: P at W1 from the last solve, and visc_x, visc_y (m/s^2) the
 * viscous accelerations the body imposed on each fluid particle in its Step 1. */
void forces_compute(const struct domain *dom, const struct particles *p, const double *visc_x,
		    const double *visc_y, struct forces *f);

#endif
