/* operators.c - MPS number density, gradient, divergence and Laplacian (see operators.h). */
#include "physics/operators.h"

#include "physics/kernel.h"

#define FOR_SELECTED(p, s)                                                                  \
	_Pragma("omp parallel for schedule(static)") for (size_t i = 0; i < (p)->count; i++) \
		if (MPS_MASK((p)->type[i]) & (s).at)

void op_number_density(const struct particles *p, const struct neighbours *nb, double re,
		       struct op_sel s, double *n)
{
	FOR_SELECTED(p, s)
	{
		const uint32_t *li = neighbours_of(nb, i);
		double sum = 0.0;
		for (uint32_t k = 0, e = neighbours_span(nb, i, re); k < e; k++) {
			uint32_t j = li[k];
			if (!(MPS_MASK(p->type[j]) & s.over))
				continue;
			double dx, dy;
			box_sep(&nb->box, p->x[j] - p->x[i], p->y[j] - p->y[i], &dx, &dy);
			sum += kernel_w(sqrt(dx * dx + dy * dy), re);
		}
		n[i] = sum;
	}
}

void op_divergence(const struct particles *p, const struct neighbours *nb, double re, double n0,
		   struct op_sel s, int corrected, const double *u, const double *v, double *div)
{
	const double c = 2.0 / n0;
	FOR_SELECTED(p, s)
	{
		const uint32_t *li = neighbours_of(nb, i);
		/* S_ab = sum u_ij,a r_ij,b W / r^2, M_ab = sum r_ij,a r_ij,b W / r^2 */
		double sxx = 0.0, sxy = 0.0, syx = 0.0, syy = 0.0, mxx = 0.0, mxy = 0.0, myy = 0.0;
		for (uint32_t k = 0, e = neighbours_span(nb, i, re); k < e; k++) {
			uint32_t j = li[k];
			if (!(MPS_MASK(p->type[j]) & s.over))
				continue;
			double dx, dy;
			box_sep(&nb->box, p->x[j] - p->x[i], p->y[j] - p->y[i], &dx, &dy);
			double r2 = dx * dx + dy * dy;
			double r = sqrt(r2);
			if (r >= re || r2 <= 0.0)
				continue;
			double uij = u[j] - u[i], vij = v[j] - v[i];
			if (p->type[i] != MPS_FLUID || p->type[j] != MPS_FLUID) {
				/* the wall particle of the pair; piston against side wall: the side */
				size_t w = p->type[j] != MPS_FLUID ? j : i;
				if (p->type[i] != MPS_FLUID && p->type[j] != MPS_FLUID &&
				    p->wall[i] == MPS_WALL_SIDE)
					w = i;
				/* corrected: the body's velocities (the no-slip mirror, zero on the
				 * faces) extend the fluid's linearly, so the pair counts whole */
				int whole = corrected && p->wall[w] == MPS_WALL_BODY;
				if (!whole && (p->nx[w] != 0.0 || p->ny[w] != 0.0)) {
					double un = uij * p->nx[w] + vij * p->ny[w];
					uij = un * p->nx[w], vij = un * p->ny[w];
				}
			}
			double w = kernel_w(r, re) / r2;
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

void op_gradient(const struct particles *p, const struct neighbours *nb, double re, double n0,
		 struct op_sel s, const double *f, int minimum, int corrected, double *gx,
		 double *gy)
{
	const double c = 2.0 / n0;
	FOR_SELECTED(p, s)
	{
		const uint32_t *li = neighbours_of(nb, i);
		double fhat = f[i];
		if (minimum) {
			for (uint32_t k = 0, e = neighbours_span(nb, i, re); k < e; k++) {
				uint32_t j = li[k];
				if (!(MPS_MASK(p->type[j]) & s.over))
					continue;
				double dx, dy;
				box_sep(&nb->box, p->x[j] - p->x[i], p->y[j] - p->y[i], &dx, &dy);
				if (dx * dx + dy * dy < re * re && f[j] < fhat)
					fhat = f[j];
			}
		}
		double sx = 0.0, sy = 0.0, mxx = 0.0, mxy = 0.0, myy = 0.0;
		for (uint32_t k = 0, e = neighbours_span(nb, i, re); k < e; k++) {
			uint32_t j = li[k];
			if (!(MPS_MASK(p->type[j]) & s.over))
				continue;
			double dx, dy;
			box_sep(&nb->box, p->x[j] - p->x[i], p->y[j] - p->y[i], &dx, &dy);
			double r2 = dx * dx + dy * dy;
			double r = sqrt(r2);
			if (r >= re || r2 <= 0.0)
				continue;
			double kw = kernel_w(r, re), w = (f[j] - fhat) / r2 * kw;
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

void op_laplacian(const struct particles *p, const struct neighbours *nb, double re, double n0,
		  double lambda, struct op_sel s, const double *f, double *lap)
{
	const double c = 4.0 / (lambda * n0);
	FOR_SELECTED(p, s)
	{
		const uint32_t *li = neighbours_of(nb, i);
		double sum = 0.0;
		for (uint32_t k = 0, e = neighbours_span(nb, i, re); k < e; k++) {
			uint32_t j = li[k];
			if (!(MPS_MASK(p->type[j]) & s.over))
				continue;
			double dx, dy;
			box_sep(&nb->box, p->x[j] - p->x[i], p->y[j] - p->y[i], &dx, &dy);
			sum += kernel_w(sqrt(dx * dx + dy * dy), re) * (f[j] - f[i]);
		}
		lap[i] = c * sum;
	}
}
