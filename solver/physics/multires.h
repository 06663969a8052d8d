/* multires.h - particles of several sizes in one system: the operators across a change of
 * size, and splitting and merging (docs/method.md section 10, the variable-resolution design).
 *
 * Every particle i has a spacing l_i (m; particles.h p->l): the lattice spacing of its level,
 * its volume per unit span V_i = l_i^2. An operator of radius ratio k (re = k l: 2.1 for the number density,
 * gradient and divergence, 3.1 for the Laplacian) takes for a pair the mean radius
 *     re_ij = k (l_i + l_j) / 2,
 * so that j lies within i's reach exactly when i lies within j's (the pair set is symmetric:
 * a symmetric PPE matrix and pairwise terms need it), and weighs neighbour j by its volume
 * relative to i's, V_j / V_i. On a one-size lattice both reduce to the uniform operators of
 * operators.h. Gather form as there: each function writes slot i of its outputs only, sums
 * in list order, the same result for any thread count.
 *   number density   n_i = sum_j (V_j/V_i) W(r_ij; re_ij)
 *   gradient         the corrective-matrix form over the weights w_j = V_j W(r_ij; re_ij)/r_ij^2:
 *                    <grad f>_i = M_i^-1 sum_j w_j (f_j - f_i) r_ij,  M_i = sum_j w_j r_ij r_ij^T,
 *                    exact for a linear f on any stencil M_i can invert, whatever the sizes
 *   divergence       tr(M_i^-1 S_i), S_i = sum_j w_j u_ij r_ij^T: exact for a linear u
 *   Laplacian        least squares over the Taylor terms to second order (weights
 *                    V_j W(r_ij; re_ij)): the five derivatives (f_x, f_y, f_xx, f_xy, f_yy)
 *                    that best fit f_j - f_i, and <lap f>_i = f_xx + f_yy, exact for a
 *                    quadratic f on any stencil of at least five neighbours in general
 *                    position. The symmetric weights a_ij of the PPE are ppe.h's (re_at,
 *                    vol_at in struct ppe_matrix); this is the explicit operator (viscosity).
 * Where a stencil is too one-sided for its matrix (near the edge of the particles), the
 * gradient and divergence fall back to the volume-weighted plain sums with the local
 * normalisation 2 / sum_j (V_j/V_i) W, and the Laplacian to 2d sum_j V_j W (f_j - f_i) /
 * sum_j V_j W r_ij^2 (exact for |x - x_i|^2).
 * Splitting and merging change sizes by a factor of 2 (docs/method.md 10): one particle of
 * spacing l into four of spacing l/2 on the corners of a square of side l/2 around it, and
 * four into one at their volume-weighted centre; volume and momentum are conserved to
 * round-off, every particle made gets a new permanent id. */
#ifndef MPS_MULTIRES_H
#define MPS_MULTIRES_H

#include <stddef.h>
#include <stdint.h>
#include <math.h>
#include "base/status.h"
#include "physics/kernel.h"
#include "physics/neighbours.h"
#include "physics/operators.h"
#include "physics/particles.h"

/* The sizes of the particles for one operator: spacing l[i] (m) per slot, the radius ratio
 * k = re / l, and the largest spacing present (m), which sets the pair loop's reach k l_max
 * (the neighbour lists must hold partners within it: cut-off >= k l_max plus the skin). */
struct mr_sizes {
	const double *l;      /* m, per slot */
	double k;             /* re / l */
	double l_max;         /* m */
	const uint8_t *where; /* NULL: every particle the op_sel selects; else only those with
				 where[i] != 0 (the time step's mixed rows, sim_sizes.h) */
};

/* The pair's radius re_ij = k (l_i + l_j) / 2 (m). */
static inline double mr_pair_radius(const struct mr_sizes *s, size_t i, uint32_t j)
{
	return s->k * 0.5 * (s->l[i] + s->l[j]);
}

/* V_j / V_i = (l_j / l_i)^2 */
static inline double mr_volume_ratio(const struct mr_sizes *s, size_t i, uint32_t j)
{
	double a = s->l[j] / s->l[i];
	return a * a;
}

/* The pair's weight at i, (V_j/V_i) W(r_ij; re_ij) (re_i/re_ij)^2, rp = re_ij: the kernel's
 * integral grows as re^2, and without the last factor a fine particle's coarse neighbours
 * would count (re_ij/re_i)^2 = 2.25 times their share (docs/method.md 10.2). */
static inline double mr_pair_weight(const struct mr_sizes *s, size_t i, uint32_t j, double r2,
				    double rp)
{
	double a = s->k * s->l[i] / rp;
	return mr_volume_ratio(s, i, j) * kernel_w(sqrt(r2), rp) * a * a;
}

/* MR_PAIRS(q, nb, p, i, sizes, keep) statement: NEIGHBOURS_PAIRS over the reach k l_max,
 * keeping the partners within their pair radius, r_ij < re_ij (q.rp is set to re_ij). */
#define MR_PAIRS(q, nb, p, i, sizes, keep)                                                   \
	NEIGHBOURS_PAIRS(q, nb, p, i, (sizes)->k * (sizes)->l_max, keep)                     \
	if (q.rp = mr_pair_radius((sizes), (i), q.j), q.r2 >= q.rp * q.rp) {                 \
	} else

void mr_number_density(const struct particles *p, const struct neighbours *nb,
		       const struct mr_sizes *s, struct op_sel sel, double *n);
void mr_gradient(const struct particles *p, const struct neighbours *nb, const struct mr_sizes *s,
		 struct op_sel sel, const double *f, double *gx, double *gy);
/* The same for two fields from one set of moments per particle (the velocity's
 * components): each equal to the bit to mr_gradient's. */
void mr_gradient2(const struct particles *p, const struct neighbours *nb,
		  const struct mr_sizes *s, struct op_sel sel, const double *f, const double *g,
		  double *fx, double *fy, double *gx, double *gy);
void mr_divergence(const struct particles *p, const struct neighbours *nb,
		   const struct mr_sizes *s, struct op_sel sel, const double *u, const double *v,
		   double *div);
void mr_laplacian(const struct particles *p, const struct neighbours *nb, const struct mr_sizes *s,
		  struct op_sel sel, const double *f, double *lap);
/* The same for two fields from one stencil per particle (the velocity's components): each
 * equal to the bit to mr_laplacian's. */
void mr_laplacian2(const struct particles *p, const struct neighbours *nb,
		   const struct mr_sizes *s, struct op_sel sel, const double *f, const double *g,
		   double *lap_f, double *lap_g);
/* The same as a stencil at particle i: lap_i = sum_k c[k] (f[j[k]] - f_i) over the partners
 * of type mask `over` (the pair loop's order), at most cap written; returns how many there
 * are (the caller's arrays hold them when that is at most cap). */
size_t mr_laplacian_stencil(const struct particles *p, const struct neighbours *nb,
			    const struct mr_sizes *s, unsigned over, size_t i, uint32_t *j,
			    double *c, size_t cap);

/* Split particle i (spacing p->l[i]) into four of spacing l / 2 at (x +/- l/4, y +/- l/4),
 * each with i's velocity and pressure: slot i becomes the first, the other three take the
 * slots slots[0..2] (ghosts the caller found) or, with slots NULL, are appended
 * (particles_add). Each of the four gets a new permanent id from *next_id (advanced by 4).
 * children[0..3] receive the four slots. MPS_ERR_CAPACITY, with nothing changed, when
 * slots is NULL and the pool has fewer than three free slots. */
enum mps_status mr_split(struct particles *p, size_t i, const size_t *slots, int64_t *next_id,
			 size_t children[4]) MPS_MUST_CHECK;

/* Merge the m particles of slots idx[0..m) (m >= 2, all fluid) into one at their
 * volume-weighted centre with the volume-weighted mean velocity and pressure and the
 * spacing sqrt(sum V): slot idx[0] holds it, with a new permanent id from *next_id; the
 * others become ghosts (MPS_GHOST, out of every sum). */
void mr_merge(struct particles *p, const size_t *idx, size_t m, int64_t *next_id);

#endif
