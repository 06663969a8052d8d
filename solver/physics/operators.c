/* operators.c - MPS number density, gradient, divergence and Laplacian (see operators.h):
 * each operator's loop over the particles it is evaluated at, the pair loop
 * (NEIGHBOURS_PAIRS) inside, and its per-pair term as a pure function beside it. */
#include "physics/operators.h"

#include "physics/kernel.h"

#define FOR_SELECTED(p, s)                                                                  \
	_Pragma("omp parallel for schedule(static)") for (size_t i = 0; i < (p)->count; i++) \
		if ((MPS_MASK((p)->type[i]) & (s).at) && !((s).skip && (s).skip[i]))

/* d/n0 with d = 2, at particle i: the uniform value computed once by the caller. */
static inline double two_over_n0(struct op_scale n0, size_t i, double uniform)
{
	return n0.at ? 2.0 / n0.at[i] : uniform;
}

/* Number density: the pair's weight (kernel_w is zero from r = re on). */
static inline double density_term(double r2, double re) { return kernel_w(sqrt(r2), re); }

void op_number_density(const struct particles *p, const struct neighbours *nb,
		       struct op_scale re_s, struct op_sel s, double *n)
{
	FOR_SELECTED(p, s)
	{
		const double re = op_scale_at(re_s, i);
		double sum = 0.0;
		NEIGHBOURS_PAIRS(q, nb, p, i, re, MPS_MASK(p->type[q.j]) & s.over)
			sum += density_term(q.r2, re);
		n[i] = sum;
	}
}

/* The divergence's relative velocity u_ij of a pair under the wall rule
 * (op_divergence_rule): whole, or its component along the wall's normal. */
static inline void divergence_relative(const struct particles *p, size_t i, uint32_t j,
				       int corrected, double *uij, double *vij)
{
	double nx, ny;
	if (op_divergence_rule(p, i, j, corrected, &nx, &ny)) {
		double un = *uij * nx + *vij * ny;
		*uij = un * nx, *vij = un * ny;
	}
}

/* The divergence's and gradient's pair weight W(r; re) / r^2. */
static inline double over_r2_term(double r, double r2, double re) { return kernel_w(r, re) / r2; }

void op_divergence(const struct particles *p, const struct neighbours *nb, struct op_scale re_s,
		   struct op_scale n0, struct op_sel s, int corrected, const double *u,
		   const double *v, double *div)
{
	const double c0 = 2.0 / n0.value;
	FOR_SELECTED(p, s)
	{
		const double re = op_scale_at(re_s, i), c = two_over_n0(n0, i, c0);
		/* S_ab = sum u_ij,a r_ij,b W / r^2, M_ab = sum r_ij,a r_ij,b W / r^2 */
		double sxx = 0.0, sxy = 0.0, syx = 0.0, syy = 0.0, mxx = 0.0, mxy = 0.0, myy = 0.0;
		NEIGHBOURS_PAIRS(q, nb, p, i, re, MPS_MASK(p->type[q.j]) & s.over)
		{
			const double dx = q.dx, dy = q.dy, r2 = q.r2, r = sqrt(r2);
			if (r >= re || r2 <= 0.0)
				continue;
			double uij = u[q.j] - u[i], vij = v[q.j] - v[i];
			divergence_relative(p, i, q.j, corrected, &uij, &vij);
			double w = over_r2_term(r, r2, re);
			sxx += w * uij * dx, sxy += w * uij * dy;
			syx += w * vij * dx, syy += w * vij * dy;
			mxx += w * dx * dx, mxy += w * dx * dy, myy += w * dy * dy;
		}
		double plain = c * (sxx + syy);
		/* corrected: tr(M^-1 S), exact for a linear field; the plain sum where the
		 * stencil is too one-sided to invert (det of c M below 1/4, 1 on a lattice) */
		double det = c * c * (mxx * myy - mxy * mxy);
		if (corrected && det > 0.25) {
			double ixx = c * myy / det, iyy = c * mxx / det, ixy = -c * mxy / det;
			div[i] = c * (ixx * sxx + ixy * (sxy + syx) + iyy * syy);
		} else {
			div[i] = plain;
		}
	}
}

/* The higher-order source's pair weight -W'(r) / r (times r_ij . u_ij). */
static inline double higher_order_term(double r, double re) { return -kernel_dw(r, re) / r; }

void op_divergence_higher_order(const struct particles *p, const struct neighbours *nb,
				double re, double coef, struct op_sel s, int corrected,
				const double *u, const double *v, double *div)
{
	FOR_SELECTED(p, s)
	{
		double sum = 0.0;
		NEIGHBOURS_PAIRS(q, nb, p, i, re, MPS_MASK(p->type[q.j]) & s.over)
		{
			const double r = sqrt(q.r2);
			if (r >= re || q.r2 <= 0.0)
				continue;
			double uij = u[q.j] - u[i], vij = v[q.j] - v[i];
			divergence_relative(p, i, q.j, corrected, &uij, &vij);
			sum += higher_order_term(r, re) * (q.dx * uij + q.dy * vij);
		}
		div[i] = coef * sum;
	}
}

void op_gradient(const struct particles *p, const struct neighbours *nb, struct op_scale re_s,
		 struct op_scale n0, struct op_sel s, const double *f, int minimum, int corrected,
		 double *gx, double *gy)
{
	const double c0 = 2.0 / n0.value;
	FOR_SELECTED(p, s)
	{
		const double re = op_scale_at(re_s, i), c = two_over_n0(n0, i, c0);
		double fhat = f[i];
		if (minimum) {
			NEIGHBOURS_PAIRS(q, nb, p, i, re, MPS_MASK(p->type[q.j]) & s.over)
			{
				if (f[q.j] < fhat)
					fhat = f[q.j];
			}
		}
		double sx = 0.0, sy = 0.0, mxx = 0.0, mxy = 0.0, myy = 0.0;
		NEIGHBOURS_PAIRS(q, nb, p, i, re, MPS_MASK(p->type[q.j]) & s.over)
		{
			const double dx = q.dx, dy = q.dy, r2 = q.r2, r = sqrt(r2);
			if (r >= re || r2 <= 0.0)
				continue;
			double kw = kernel_w(r, re), w = (f[q.j] - fhat) / r2 * kw;
			sx += w * dx;
			sy += w * dy;
			if (corrected) {
				double wr = kw / r2;
				mxx += wr * dx * dx, mxy += wr * dx * dy, myy += wr * dy * dy;
			}
		}
		/* corrected: (c M)^-1 c S = M^-1 S, exact for a linear f when fhat = f_i; the
		 * plain sum where the stencil is too one-sided (det of c M below 1/4, as in
		 * op_divergence) */
		double det = c * c * (mxx * myy - mxy * mxy);
		if (corrected && det > 0.25) {
			double inv = c * c / det; /* 1 / det M */
			gx[i] = inv * (myy * sx - mxy * sy);
			gy[i] = inv * (mxx * sy - mxy * sx);
		} else {
			gx[i] = c * sx;
			gy[i] = c * sy;
		}
	}
}

void op_laplacian(const struct particles *p, const struct neighbours *nb, struct op_scale re_s,
		  struct op_scale n0, struct op_scale lambda, struct op_sel s, const double *f,
		  double *lap)
{
	const struct op_velocity field = {f, f, NULL, NULL, s.over, 0};
	const double c0 = 4.0 / (lambda.value * n0.value);
	FOR_SELECTED(p, s)
	{
		const double c = (lambda.at || n0.at)
					 ? 4.0 / (op_scale_at(lambda, i) * op_scale_at(n0, i))
					 : c0;
		lap[i] = c * op_laplacian_sums(p, nb, i, op_scale_at(re_s, i), &field).u;
	}
}
