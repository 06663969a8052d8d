/* operators.h - the MPS particle operators (paper section 1), in gather form.
 *
 * Each function writes only slot i of its outputs for the particles it covers, so loops
 * are thread-safe and deterministic. Sums run over the neighbour lists (non-ghost
 * particles) with r < re; d = 2 throughout.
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
 *                    <div u> = d/n0 sum_j u_ij . C_i r_ij/|r_ij|^2 W (design note 6.2).
 *   Laplacian        <lap f>  = 2d/(lambda n0) sum_j W (f_j - f_i)             (eq. 8) */
#ifndef MPS_OPERATORS_H
#define MPS_OPERATORS_H

#include <stdint.h>
#include "physics/neighbours.h"
#include "physics/particles.h"

/* Bit mask of particle types: (1 << MPS_FLUID) | ... */
#define MPS_MASK(t) (1u << (t))
#define MPS_MASK_ACTIVE (MPS_MASK(MPS_FLUID) | MPS_MASK(MPS_WALL1) | MPS_MASK(MPS_DUMMY))

/* Which particles an operator is evaluated at (i) and which it sums over (j). */
struct op_sel {
	unsigned at;    /* type mask of i */
	unsigned over;  /* type mask of j */
};

void op_number_density(const struct particles *p, const struct neighbours *nb, double re,
		       struct op_sel s, double *n);
/* corrected != 0: the corrective-matrix form tr(M_i^-1 S_i) (exact for linear fields on
 * any stencil that M_i can invert), and body-wall pairs count whole. */
void op_divergence(const struct particles *p, const struct neighbours *nb, double re, double n0,
		   struct op_sel s, int corrected, const double *u, const double *v, double *div);
/* minimum != 0: the minimum-pressure form, (f_j - fhat_i) with fhat_i the stencil's minimum;
 * corrected != 0: the corrective matrix M_i^-1 applied to the sum (design note 6.2), exact for
 * a linear f without the minimum (with it, M_i^-1 of the minimum form). */
void op_gradient(const struct particles *p, const struct neighbours *nb, double re, double n0,
		 struct op_sel s, const double *f, int minimum, int corrected, double *gx,
		 double *gy);
void op_laplacian(const struct particles *p, const struct neighbours *nb, double re, double n0,
		  double lambda, struct op_sel s, const double *f, double *lap);

#endif
