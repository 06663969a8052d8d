/* operators.h - the MPS particle operators (paper section 1), in gather form.
 *
 * Each function writes only slot i of its outputs for the particles it covers, so loops
 * are thread-safe and deterministic. Sums run over the neighbour lists (non-ghost
 * particles) with r < re, through the one pair loop (NEIGHBOURS_PAIRS); each operator's
 * per-pair term is a small pure function beside its loop. The radius re and the
 * normalisations n0, lambda are taken per particle (struct op_scale: one value for all, or
 * one per particle), the value at the particle i the sum is evaluated at; d = 2 throughout.
 *   number density   n_i      = sum_j W(r_ij; re)                                (eq. 5)
 *   gradient         <grad f> = d/n0 sum_j (f_j - fhat_i) r_ij/|r_ij|^2 W      (eq. 6)
 *                    fhat_i = min(f_i, min_j f_j) for the minimum-pressure form, f_i otherwise
 *   divergence       <div u>  = d/n0 sum_j (r_ij . u_ij)/|r_ij|^2 W            (eq. 7)
 *                    for a pair with a wall particle only the component of u_ij along that
 *                    wall's normal (p->nx, p->ny) counts; piston against side wall: the side
 *                    wall's; a wall particle without a normal (body corners) counts all of it.
 *                    The tangential part r_t u_t is zero on a symmetric stencil and left only
 *                    by the phase of fluid sliding over the wall lattice (docs/validation.md).
 *                    Corrected form: C_i = M_i^-1, M_i = d/n0 sum_j r_ij r_ij^T/|r_ij|^2 W,
 *                    <div u> = d/n0 sum_j u_ij . C_i r_ij/|r_ij|^2 W (docs/method.md 6.2).
 *   Laplacian        <lap f>  = 2d/(lambda n0) sum_j W (f_j - f_i)             (eq. 8) */
#ifndef MPS_OPERATORS_H
#define MPS_OPERATORS_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include "physics/kernel.h"
#include "physics/neighbours.h"
#include "physics/particles.h"

/* Bit mask of particle types: (1 << MPS_FLUID) | ... */
#define MPS_MASK(t) (1u << (t))
#define MPS_MASK_ACTIVE (MPS_MASK(MPS_FLUID) | MPS_MASK(MPS_WALL1) | MPS_MASK(MPS_DUMMY))

/* Which particles an operator is evaluated at (i) and which it sums over (j). */
struct op_sel {
	unsigned at;    /* type mask of i */
	unsigned over;  /* type mask of j */
	const uint8_t *skip; /* NULL, or 1 at the i another form evaluates after (the mixed
			      * rows of several sizes, sim_sizes.h), left as they are */
};

/* The divergence's wall rule for a pair (i, j) (docs/method.md Step 4): 1 when only the
 * component of u_ij along the unit normal (*nx, *ny) counts, 0 when the whole of it does.
 * Whole between fluid particles; with a wall particle only its component along that wall's
 * normal, piston against side wall: the side wall's; a wall particle without a normal (body
 * corners) counts all of it; corrected: body-wall pairs count whole (the body's velocities,
 * the no-slip mirror and zero on the faces, extend the fluid's linearly). */
static inline int op_divergence_rule(const struct particles *p, size_t i, uint32_t j,
				     int corrected, double *nx, double *ny)
{
	if (p->type[i] == MPS_FLUID && p->type[j] == MPS_FLUID)
		return 0;
	size_t w = p->type[j] != MPS_FLUID ? j : i;
	if (p->type[i] != MPS_FLUID && p->type[j] != MPS_FLUID && p->wall[i] == MPS_WALL_SIDE)
		w = i;
	int whole = corrected && p->wall[w] == MPS_WALL_BODY;
	if (whole || (p->nx[w] == 0.0 && p->ny[w] == 0.0))
		return 0;
	*nx = p->nx[w], *ny = p->ny[w];
	return 1;
}

/* A per-particle quantity (a radius in m, n0, lambda in m^2): `value` for every particle
 * when `at` is NULL (the uniform fast path), else at[i]. */
struct op_scale {
	double value;
	const double *at;
};
#define OP_UNIFORM(v) ((struct op_scale){(v), NULL})
static inline double op_scale_at(struct op_scale s, size_t i) { return s.at ? s.at[i] : s.value; }

void op_number_density(const struct particles *p, const struct neighbours *nb,
		       struct op_scale re, struct op_sel s, double *n);
/* corrected != 0: the corrective-matrix form tr(M_i^-1 S_i) (exact for linear fields on
 * any stencil that M_i can invert), and body-wall pairs count whole. */
void op_divergence(const struct particles *p, const struct neighbours *nb, struct op_scale re,
		   struct op_scale n0, struct op_sel s, int corrected, const double *u,
		   const double *v, double *div);
/* Khayyer & Gotoh's higher-order source as a divergence (docs/method.md 6.7): minus the
 * analytic time derivative of the number density over n, normalised on the lattice,
 *     <div u>^HS_i = coef sum_j (-W'(r_ij)) (r_ij . u_ij) / |r_ij|,   coef = d / sum r (-W'),
 * exact for a linear field on the perfect lattice; the wall rule as op_divergence
 * (corrected: body pairs whole). */
void op_divergence_higher_order(const struct particles *p, const struct neighbours *nb,
				double re, double coef, struct op_sel s, int corrected,
				const double *u, const double *v, double *div);
/* minimum != 0: the minimum-pressure form, (f_j - fhat_i) with fhat_i the stencil's minimum;
 * corrected != 0: the corrective matrix M_i^-1 applied to the sum (docs/method.md 6.2), exact for
 * a linear f without the minimum (with it, M_i^-1 of the minimum form). */
void op_gradient(const struct particles *p, const struct neighbours *nb, struct op_scale re,
		 struct op_scale n0, struct op_sel s, const double *f, int minimum, int corrected,
		 double *gx, double *gy);

/* The Laplacian (eq. 8) of a velocity field, the one Laplacian of the solver: the scalar
 * op_laplacian below and the explicit viscosity of the time step both sum through
 * op_laplacian_sums. Which neighbours take part, and with which velocity:
 *   wall_u == NULL: every j of the type mask `over`, with its own (u_j, v_j);
 *   wall_u != NULL (the viscous rule, docs/method.md 4.3): fluid j with its own velocity,
 *     body walls and (noslip_side) no-slip side walls with their wall velocity (wall_u,
 *     wall_v: the no-slip mirror); slip walls and the piston take no part. */
struct op_velocity {
	const double *u, *v;           /* m/s at every particle */
	const double *wall_u, *wall_v; /* m/s: wall velocities for the viscous rule, or NULL */
	unsigned over;                 /* type mask of j when wall_u == NULL */
	int noslip_side;               /* side walls no-slip (take part) under the viscous rule */
};

/* Un-normalised sums at i: sum_j W(r_ij; re) (u_j - u_i) and likewise for v, and the part
 * of them from body-wall neighbours (the body's viscous reaction, forces.h). The caller
 * multiplies by 2d/(lambda n0) (times nu for viscosity, as one factor). */
struct op_lap_sums {
	double u, v;           /* m/s */
	double body_u, body_v; /* m/s */
};

/* The viscous rule (wall_u != NULL): the velocity neighbour j contributes to a sum of
 * velocity differences at i (the viscous Laplacian, the shifting's velocity gradient);
 * 0 = j takes no part. */
static inline int op_viscous_partner(const struct particles *p, const struct op_velocity *f,
				     uint32_t j, double *uj, double *vj)
{
	if (p->type[j] == MPS_FLUID) {
		*uj = f->u[j], *vj = f->v[j];
		return 1;
	}
	if ((p->wall[j] == MPS_WALL_SIDE && f->noslip_side) || p->wall[j] == MPS_WALL_BODY) {
		*uj = f->wall_u[j], *vj = f->wall_v[j];
		return 1;
	}
	return 0;
}

/* The velocity neighbour j contributes to a Laplacian sum at i: 0 = j takes no part. */
static inline int op_lap_partner(const struct particles *p, const struct op_velocity *f,
				 uint32_t j, double *uj, double *vj)
{
	if (!f->wall_u) {
		if (!(MPS_MASK(p->type[j]) & f->over))
			return 0;
		*uj = f->u[j], *vj = f->v[j];
		return 1;
	}
	return op_viscous_partner(p, f, j, uj, vj);
}

/* The Laplacian's per-pair weight W(r; re) (the difference f_j - f_i multiplies it). */
static inline double op_lap_term(double r2, double re) { return kernel_w(sqrt(r2), re); }

static inline struct op_lap_sums op_laplacian_sums(const struct particles *p,
						   const struct neighbours *nb, size_t i,
						   double re, const struct op_velocity *f)
{
	struct op_lap_sums s = {0.0, 0.0, 0.0, 0.0};
	const double ui = f->u[i], vi = f->v[i];
	double uj = 0.0, vj = 0.0;
	NEIGHBOURS_PAIRS(q, nb, p, i, re, op_lap_partner(p, f, q.j, &uj, &vj))
	{
		double w = op_lap_term(q.r2, re);
		s.u += w * (uj - ui);
		s.v += w * (vj - vi);
		if (p->wall[q.j] == MPS_WALL_BODY)
			s.body_u += w * (uj - ui), s.body_v += w * (vj - vi);
	}
	return s;
}

/* <lap f>_i = 2d/(lambda n0) sum_j W (f_j - f_i) of a scalar f over the selection. */
void op_laplacian(const struct particles *p, const struct neighbours *nb, struct op_scale re,
		  struct op_scale n0, struct op_scale lambda, struct op_sel s, const double *f,
		  double *lap);

#endif
