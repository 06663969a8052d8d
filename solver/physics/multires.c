/* multires.c - operators across particle sizes, splitting and merging (see multires.h). */
#include "physics/multires.h"

#include <math.h>
#include "physics/kernel.h"

#define FOR_SELECTED(p, sel)                                                                \
	_Pragma("omp parallel for schedule(static)") for (size_t i = 0; i < (p)->count; i++) \
		if (MPS_MASK((p)->type[i]) & (sel).at)

/* V_j / V_i = (l_j / l_i)^2 */
static inline double volume_ratio(const struct mr_sizes *s, size_t i, uint32_t j)
{
	double a = s->l[j] / s->l[i];
	return a * a;
}

/* The pair's weight at i, (V_j/V_i) W(r_ij; re_ij) (re_i/re_ij)^2: the kernel's integral
 * grows as re^2, and without the last factor a fine particle's coarse neighbours would
 * count (re_ij/re_i)^2 = 2.25 times their share (docs/method.md 10.2). */
static inline double pair_weight(const struct mr_sizes *s, size_t i, uint32_t j, double r2,
				 double rp)
{
	double a = s->k * s->l[i] / rp;
	return volume_ratio(s, i, j) * kernel_w(sqrt(r2), rp) * a * a;
}

/* The stencil's corrective matrix is used when det(M_i) / (trace/2)^2 exceeds this: 1 on a
 * full lattice, 0 for neighbours on one line (the operators.c test, det of c M > 1/4, on a
 * lattice's normalisation). */
#define MR_MIN_ISOTROPY 0.25

void mr_number_density(const struct particles *p, const struct neighbours *nb,
		       const struct mr_sizes *s, struct op_sel sel, double *n)
{
	FOR_SELECTED(p, sel)
	{
		double sum = 0.0;
		MR_PAIRS(q, nb, p, i, s, MPS_MASK(p->type[q.j]) & sel.over)
			sum += pair_weight(s, i, q.j, q.r2, q.rp);
		n[i] = sum;
	}
}

/* The first-order moments of i's stencil: M = sum w r r^T and the local sum of V_j/V_i W
 * (the plain forms' normalisation), w = (V_j/V_i) W(r; re_ij) / r^2. */
struct moments {
	double mxx, mxy, myy, n;
};

static inline int well_posed(const struct moments *m)
{
	double t = 0.5 * (m->mxx + m->myy), det = m->mxx * m->myy - m->mxy * m->mxy;
	return t > 0.0 && det > MR_MIN_ISOTROPY * t * t;
}

void mr_gradient(const struct particles *p, const struct neighbours *nb, const struct mr_sizes *s,
		 struct op_sel sel, const double *f, double *gx, double *gy)
{
	FOR_SELECTED(p, sel)
	{
		struct moments m = {0.0, 0.0, 0.0, 0.0};
		double sx = 0.0, sy = 0.0;
		MR_PAIRS(q, nb, p, i, s, MPS_MASK(p->type[q.j]) & sel.over)
		{
			if (q.r2 <= 0.0)
				continue;
			double vw = pair_weight(s, i, q.j, q.r2, q.rp);
			double w = vw / q.r2, df = w * (f[q.j] - f[i]);
			sx += df * q.dx, sy += df * q.dy;
			m.mxx += w * q.dx * q.dx, m.mxy += w * q.dx * q.dy, m.myy += w * q.dy * q.dy;
			m.n += vw;
		}
		if (well_posed(&m)) {
			double det = m.mxx * m.myy - m.mxy * m.mxy;
			gx[i] = (m.myy * sx - m.mxy * sy) / det;
			gy[i] = (m.mxx * sy - m.mxy * sx) / det;
		} else {
			double c = m.n > 0.0 ? 2.0 / m.n : 0.0;
			gx[i] = c * sx, gy[i] = c * sy;
		}
	}
}

void mr_divergence(const struct particles *p, const struct neighbours *nb,
		   const struct mr_sizes *s, struct op_sel sel, const double *u, const double *v,
		   double *div)
{
	FOR_SELECTED(p, sel)
	{
		struct moments m = {0.0, 0.0, 0.0, 0.0};
		double sxx = 0.0, sxy = 0.0, syx = 0.0, syy = 0.0;
		MR_PAIRS(q, nb, p, i, s, MPS_MASK(p->type[q.j]) & sel.over)
		{
			if (q.r2 <= 0.0)
				continue;
			double vw = pair_weight(s, i, q.j, q.r2, q.rp);
			double w = vw / q.r2, uij = u[q.j] - u[i], vij = v[q.j] - v[i];
			sxx += w * uij * q.dx, sxy += w * uij * q.dy;
			syx += w * vij * q.dx, syy += w * vij * q.dy;
			m.mxx += w * q.dx * q.dx, m.mxy += w * q.dx * q.dy, m.myy += w * q.dy * q.dy;
			m.n += vw;
		}
		if (well_posed(&m)) {
			double det = m.mxx * m.myy - m.mxy * m.mxy;
			div[i] = (m.myy * sxx - m.mxy * (sxy + syx) + m.mxx * syy) / det;
		} else {
			div[i] = m.n > 0.0 ? 2.0 / m.n * (sxx + syy) : 0.0;
		}
	}
}

/* Solve the 5 x 5 system a x = b in place (Gaussian elimination, partial pivoting);
 * 0 when a pivot falls below tiny times the largest diagonal entry (too few or too
 * one-sided neighbours), x untouched then. */
static int solve5(double a[5][5], double b[5], double x[5])
{
	double big = 0.0;
	for (int r = 0; r < 5; r++)
		big = fmax(big, fabs(a[r][r]));
	const double tiny = 1e-10 * big;
	for (int c = 0; c < 5; c++) {
		int piv = c;
		for (int r = c + 1; r < 5; r++)
			if (fabs(a[r][c]) > fabs(a[piv][c]))
				piv = r;
		if (!(fabs(a[piv][c]) > tiny))
			return 0;
		if (piv != c) {
			for (int k = 0; k < 5; k++) {
				double t = a[c][k];
				a[c][k] = a[piv][k], a[piv][k] = t;
			}
			double t = b[c];
			b[c] = b[piv], b[piv] = t;
		}
		for (int r = c + 1; r < 5; r++) {
			double f = a[r][c] / a[c][c];
			for (int k = c; k < 5; k++)
				a[r][k] -= f * a[c][k];
			b[r] -= f * b[c];
		}
	}
	for (int r = 4; r >= 0; r--) {
		double t = b[r];
		for (int k = r + 1; k < 5; k++)
			t -= a[r][k] * x[k];
		x[r] = t / a[r][r];
	}
	return 1;
}

void mr_laplacian(const struct particles *p, const struct neighbours *nb, const struct mr_sizes *s,
		  struct op_sel sel, const double *f, double *lap)
{
	FOR_SELECTED(p, sel)
	{
		/* the Taylor basis in units of i's radius: (X, Y, X^2/2, XY, Y^2/2), X = dx / h */
		const double h = s->k * s->l[i];
		double a[5][5] = {{0.0}}, b[5] = {0.0}, x[5];
		double plain = 0.0, r2w = 0.0;
		MR_PAIRS(q, nb, p, i, s, MPS_MASK(p->type[q.j]) & sel.over)
		{
			double w = pair_weight(s, i, q.j, q.r2, q.rp);
			double X = q.dx / h, Y = q.dy / h, df = f[q.j] - f[i];
			const double e[5] = {X, Y, 0.5 * X * X, X * Y, 0.5 * Y * Y};
			for (int r = 0; r < 5; r++) {
				for (int c = r; c < 5; c++)
					a[r][c] += w * e[r] * e[c];
				b[r] += w * e[r] * df;
			}
			plain += w * df, r2w += w * q.r2;
		}
		for (int r = 0; r < 5; r++)
			for (int c = 0; c < r; c++)
				a[r][c] = a[c][r];
		if (solve5(a, b, x))
			lap[i] = (x[2] + x[4]) / (h * h);
		else
			lap[i] = r2w > 0.0 ? 4.0 * plain / r2w : 0.0;
	}
}

enum mps_status mr_split(struct particles *p, size_t i, int64_t *next_id, size_t children[4])
{
	double *l = p->l;
	if (p->count + 3 > p->capacity)
		return MPS_ERR_CAPACITY;
	static const double corner[4][2] = {{-1.0, -1.0}, {1.0, -1.0}, {-1.0, 1.0}, {1.0, 1.0}};
	const double x = p->x[i], y = p->y[i], d = 0.25 * l[i], half = 0.5 * l[i];
	children[0] = i;
	for (int c = 1; c < 4; c++) {
		enum mps_status st = particles_add(p, x, y, (enum mps_type)p->type[i],
						   (enum mps_wall_kind)p->wall[i], &children[c]);
		if (st != MPS_OK) /* not reached: room checked above */
			return st;
		size_t k = children[c];
		p->u[k] = p->u[i], p->v[k] = p->v[i], p->p[k] = p->p[i], p->n[k] = p->n[i];
		p->out[k] = p->out[i];
	}
	for (int c = 0; c < 4; c++) {
		size_t k = children[c];
		p->x[k] = x + corner[c][0] * d;
		p->y[k] = y + corner[c][1] * d;
		l[k] = half;
		p->id[k] = (*next_id)++;
	}
	return MPS_OK;
}

void mr_merge(struct particles *p, const size_t *idx, size_t m, int64_t *next_id)
{
	double *l = p->l;
	double vol = 0.0, x = 0.0, y = 0.0, u = 0.0, v = 0.0, pr = 0.0;
	const size_t o = idx[0];
	const double xo = p->x[o], yo = p->y[o];
	for (size_t c = 0; c < m; c++) { /* centre about the first, for round-off */
		size_t k = idx[c];
		double vk = l[k] * l[k];
		vol += vk;
		x += vk * (p->x[k] - xo), y += vk * (p->y[k] - yo);
		u += vk * p->u[k], v += vk * p->v[k], pr += vk * p->p[k];
	}
	p->x[o] = xo + x / vol, p->y[o] = yo + y / vol;
	p->u[o] = u / vol, p->v[o] = v / vol, p->p[o] = pr / vol;
	l[o] = sqrt(vol);
	p->id[o] = (*next_id)++;
	for (size_t c = 1; c < m; c++) {
		size_t k = idx[c];
		p->type[k] = MPS_GHOST;
		p->wall[k] = MPS_WALL_NONE;
		p->u[k] = p->v[k] = 0.0;
		l[k] = 0.0;
	}
}
