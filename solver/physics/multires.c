/* multires.c - operators across particle sizes, splitting and merging (see multires.h). */
#include "physics/multires.h"

#include <math.h>
#include "physics/kernel.h"

#define FOR_SELECTED(p, sel, s)                                                             \
	_Pragma("omp parallel for schedule(static)") for (size_t i = 0; i < (p)->count; i++) \
		if ((MPS_MASK((p)->type[i]) & (sel).at) && (!(s)->where || (s)->where[i]))

/* The stencil's corrective matrix is used when det(M_i) / (trace/2)^2 exceeds this: 1 on a
 * full lattice, 0 for neighbours on one line (the operators.c test, det of c M > 1/4, on a
 * lattice's normalisation). */
#define MR_MIN_ISOTROPY 0.25

void mr_number_density(const struct particles *p, const struct neighbours *nb,
		       const struct mr_sizes *s, struct op_sel sel, double *n)
{
	FOR_SELECTED(p, sel, s)
	{
		double sum = 0.0;
		MR_PAIRS(q, nb, p, i, s, MPS_MASK(p->type[q.j]) & sel.over)
			sum += mr_pair_weight(s, i, q.j, q.r2, q.rp);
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

/* The gradient of f at i, and of g (if not NULL) from the same moments. */
static inline void gradient_at(const struct particles *p, const struct neighbours *nb,
			       const struct mr_sizes *s, unsigned over, const double *f,
			       const double *g, size_t i, double *fx, double *fy, double *gx,
			       double *gy)
{
	struct moments m = {0.0, 0.0, 0.0, 0.0};
	double sx = 0.0, sy = 0.0, tx = 0.0, ty = 0.0;
	MR_PAIRS(q, nb, p, i, s, MPS_MASK(p->type[q.j]) & over)
	{
		if (q.r2 <= 0.0)
			continue;
		double vw = mr_pair_weight(s, i, q.j, q.r2, q.rp);
		double w = vw / q.r2, df = w * (f[q.j] - f[i]);
		sx += df * q.dx, sy += df * q.dy;
		if (g) {
			double dg = w * (g[q.j] - g[i]);
			tx += dg * q.dx, ty += dg * q.dy;
		}
		m.mxx += w * q.dx * q.dx, m.mxy += w * q.dx * q.dy, m.myy += w * q.dy * q.dy;
		m.n += vw;
	}
	if (well_posed(&m)) {
		double det = m.mxx * m.myy - m.mxy * m.mxy;
		*fx = (m.myy * sx - m.mxy * sy) / det;
		*fy = (m.mxx * sy - m.mxy * sx) / det;
		if (g)
			*gx = (m.myy * tx - m.mxy * ty) / det, *gy = (m.mxx * ty - m.mxy * tx) / det;
	} else {
		double c = m.n > 0.0 ? 2.0 / m.n : 0.0;
		*fx = c * sx, *fy = c * sy;
		if (g)
			*gx = c * tx, *gy = c * ty;
	}
}

void mr_gradient(const struct particles *p, const struct neighbours *nb, const struct mr_sizes *s,
		 struct op_sel sel, const double *f, double *gx, double *gy)
{
	FOR_SELECTED(p, sel, s)
		gradient_at(p, nb, s, sel.over, f, NULL, i, &gx[i], &gy[i], NULL, NULL);
}

void mr_gradient2(const struct particles *p, const struct neighbours *nb,
		  const struct mr_sizes *s, struct op_sel sel, const double *f, const double *g,
		  double *fx, double *fy, double *gx, double *gy)
{
	FOR_SELECTED(p, sel, s)
		gradient_at(p, nb, s, sel.over, f, g, i, &fx[i], &fy[i], &gx[i], &gy[i]);
}

void mr_divergence(const struct particles *p, const struct neighbours *nb,
		   const struct mr_sizes *s, struct op_sel sel, const double *u, const double *v,
		   double *div)
{
	FOR_SELECTED(p, sel, s)
	{
		struct moments m = {0.0, 0.0, 0.0, 0.0};
		double sxx = 0.0, sxy = 0.0, syx = 0.0, syy = 0.0;
		MR_PAIRS(q, nb, p, i, s, MPS_MASK(p->type[q.j]) & sel.over)
		{
			if (q.r2 <= 0.0)
				continue;
			double vw = mr_pair_weight(s, i, q.j, q.r2, q.rp);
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

/* The least-squares Laplacian at i is linear in f: lap_i = sum_j c_ij (f_j - f_i). With the
 * Taylor basis e_j = (X, Y, X^2/2, XY, Y^2/2) in units of h = k l_i, the weights w_j and the
 * moment matrix A = sum_j w_j e_j e_j^T, the fit's f_xx + f_yy is g . sum_j w_j e_j (f_j -
 * f_i) / h^2 with A g = (0, 0, 1, 0, 1): c_ij = w_j (g . e_j) / h^2. Where A is singular
 * (too few or too one-sided partners) the plain form, c_ij = 4 w_j / sum_j w_j r_ij^2. */
struct ls_stencil {
	double g[5], h, r2w;
	int fitted; /* 0: the plain form */
};

static inline void ls_basis(const struct pair *q, double h, double e[5])
{
	const double X = q->dx / h, Y = q->dy / h;
	e[0] = X, e[1] = Y, e[2] = 0.5 * X * X, e[3] = X * Y, e[4] = 0.5 * Y * Y;
}

static struct ls_stencil ls_stencil_at(const struct particles *p, const struct neighbours *nb,
				       const struct mr_sizes *s, unsigned over, size_t i)
{
	struct ls_stencil st = {{0.0, 0.0, 1.0, 0.0, 1.0}, s->k * s->l[i], 0.0, 0};
	double a[5][5] = {{0.0}}, e[5], g[5];
	MR_PAIRS(q, nb, p, i, s, MPS_MASK(p->type[q.j]) & over)
	{
		double w = mr_pair_weight(s, i, q.j, q.r2, q.rp);
		ls_basis(&q, st.h, e);
		for (int r = 0; r < 5; r++)
			for (int c = r; c < 5; c++)
				a[r][c] += w * e[r] * e[c];
		st.r2w += w * q.r2;
	}
	for (int r = 0; r < 5; r++)
		for (int c = 0; c < r; c++)
			a[r][c] = a[c][r];
	st.fitted = solve5(a, st.g, g);
	if (st.fitted)
		for (int r = 0; r < 5; r++)
			st.g[r] = g[r];
	return st;
}

static inline double ls_coefficient(const struct mr_sizes *s, const struct ls_stencil *st,
				    size_t i, const struct pair *q)
{
	double w = mr_pair_weight(s, i, q->j, q->r2, q->rp), e[5];
	if (!st->fitted)
		return st->r2w > 0.0 ? 4.0 * w / st->r2w : 0.0;
	ls_basis(q, st->h, e);
	double ge = 0.0;
	for (int r = 0; r < 5; r++)
		ge += st->g[r] * e[r];
	return w * ge / (st->h * st->h);
}

/* The Laplacian of f at i, and of g (if not NULL) from the same stencil. */
static void laplacian_at(const struct particles *p, const struct neighbours *nb,
			 const struct mr_sizes *s, unsigned over, const double *f, const double *g,
			 size_t i, double *lf, double *lg)
{
	const struct ls_stencil st = ls_stencil_at(p, nb, s, over, i);
	double a = 0.0, b = 0.0;
	MR_PAIRS(q, nb, p, i, s, MPS_MASK(p->type[q.j]) & over)
	{
		const double c = ls_coefficient(s, &st, i, &q);
		a += c * (f[q.j] - f[i]);
		if (g)
			b += c * (g[q.j] - g[i]);
	}
	*lf = a;
	if (g)
		*lg = b;
}

size_t mr_laplacian_stencil(const struct particles *p, const struct neighbours *nb,
			    const struct mr_sizes *s, unsigned over, size_t i, uint32_t *j,
			    double *c, size_t cap)
{
	const struct ls_stencil st = ls_stencil_at(p, nb, s, over, i);
	size_t m = 0;
	MR_PAIRS(q, nb, p, i, s, MPS_MASK(p->type[q.j]) & over)
	{
		if (m < cap)
			j[m] = q.j, c[m] = ls_coefficient(s, &st, i, &q);
		m++;
	}
	return m;
}

void mr_laplacian(const struct particles *p, const struct neighbours *nb, const struct mr_sizes *s,
		  struct op_sel sel, const double *f, double *lap)
{
	FOR_SELECTED(p, sel, s)
		laplacian_at(p, nb, s, sel.over, f, NULL, i, &lap[i], NULL);
}

void mr_laplacian2(const struct particles *p, const struct neighbours *nb,
		   const struct mr_sizes *s, struct op_sel sel, const double *f, const double *g,
		   double *lap_f, double *lap_g)
{
	FOR_SELECTED(p, sel, s)
		laplacian_at(p, nb, s, sel.over, f, g, i, &lap_f[i], &lap_g[i]);
}

enum mps_status mr_split(struct particles *p, size_t i, const size_t *slots, int64_t *next_id,
			 size_t children[4])
{
	double *l = p->l;
	if (!slots && p->count + 3 > p->capacity)
		return MPS_ERR_CAPACITY;
	static const double corner[4][2] = {{-1.0, -1.0}, {1.0, -1.0}, {-1.0, 1.0}, {1.0, 1.0}};
	const double x = p->x[i], y = p->y[i], d = 0.25 * l[i], half = 0.5 * l[i];
	children[0] = i;
	for (int c = 1; c < 4; c++) {
		if (slots) {
			children[c] = slots[c - 1];
		} else {
			enum mps_status st = particles_add(p, x, y, (enum mps_type)p->type[i],
							   (enum mps_wall_kind)p->wall[i], &children[c]);
			if (st != MPS_OK) /* not reached: room checked above */
				return st;
		}
		size_t k = children[c];
		p->type[k] = p->type[i], p->wall[k] = p->wall[i];
		p->nx[k] = p->ny[k] = p->depth[k] = 0.0;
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
