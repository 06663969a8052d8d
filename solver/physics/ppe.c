/* ppe.c - PPE assembly (CSR), preconditioned CG (Jacobi or IC(0)) and CHOLMOD.
 *
 * Reductions (dot products) are summed over fixed chunks of the index range in a fixed
 * order, so results do not depend on the thread count or scheduling. */
#include "physics/ppe.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <suitesparse/cholmod.h>

#include "base/buffer.h"
#include "base/clock.h"
#include "physics/amg.h"
#include "physics/csr.h"
#include "physics/kernel.h"
#include "physics/projection.h"
#ifdef _OPENMP
#include <omp.h>
#endif

#define CHUNK 4096

struct ppe {
	size_t capacity, max_per;
	enum mps_ppe_solver solver;
	double tol;
	int max_iter;
	struct ppe_csr a;
	uint32_t *row_of;  /* particle -> unknown (UINT32_MAX if none) */
	double *x, *r, *z, *d, *q, *inv_diag, *partial;
	/* IC(0) factor: lower triangle (diagonal last in each row) with A's pattern */
	uint32_t *l_start, *l_col;
	double *l_val;
	int singular;
	struct amg *amg;   /* aggregation AMG (cg_amg only) */
	uint32_t *row_col; /* per thread, max_per + 1: a row being assembled, before sorting */
	double *row_val;
	int nthreads;
	cholmod_common cm;
	int cm_started;
	/* CHOLMOD: the factor of the last solve, reused (numeric refactorisation only) while the
	 * lower-triangle pattern stays the same; the counts say how often that happened */
	cholmod_factor *factor;
	cholmod_sparse *pattern;
	long direct_solves, symbolic_reused;
	double analyze_s, factorize_s;
	/* the projection form: its rows (projection.h), the unsymmetric matrix -D G over the
	 * unknowns and its transpose, before they are averaged into a */
	struct projection *proj;
	uint32_t *pa_start, *pa_col, *pt_start, *pt_col;
	double *pa_val, *pt_val;
	/* ppe_correct's FGMRES vectors, kept between steps (base/buffer.h) */
	double *correct_mem;
	size_t correct_len; /* bytes */
};

enum mps_status ppe_create(size_t capacity, size_t max_per, enum mps_ppe_solver solver,
			   double tol, int max_iter, enum mps_ppe_laplacian form, struct ppe **out)
{
	struct ppe *s = calloc(1, sizeof *s);
	if (!s)
		return MPS_ERR_SYSTEM;
	size_t cap = capacity ? capacity : 1, nnz = cap * (max_per + 1);
	s->capacity = capacity, s->max_per = max_per, s->solver = solver;
	s->tol = tol, s->max_iter = max_iter;
	s->a.row_start = calloc(cap + 1, sizeof(uint32_t));
	s->a.col = calloc(nnz, sizeof(uint32_t));
	s->a.val = calloc(nnz, sizeof(double));
	s->a.b = calloc(cap, sizeof(double));
	s->a.particle = calloc(cap, sizeof(uint32_t));
	s->row_of = calloc(cap, sizeof(uint32_t));
	double **vecs[] = {&s->x, &s->r, &s->z, &s->d, &s->q, &s->inv_diag};
	int ok = s->a.row_start && s->a.col && s->a.val && s->a.b && s->a.particle && s->row_of;
	for (size_t k = 0; k < sizeof vecs / sizeof vecs[0]; k++)
		ok = ok && (*vecs[k] = calloc(cap, sizeof(double)));
	ok = ok && (s->partial = calloc(cap / CHUNK + 2, sizeof(double)));
#ifdef _OPENMP
	s->nthreads = omp_get_max_threads();
#else
	s->nthreads = 1;
#endif
	ok = ok && (s->row_col = calloc((size_t)s->nthreads * (max_per + 1), sizeof(uint32_t))) &&
	     (s->row_val = calloc((size_t)s->nthreads * (max_per + 1), sizeof(double)));
	if (ok && solver == MPS_PPE_CG_IC0) {
		s->l_start = calloc(cap + 1, sizeof(uint32_t));
		s->l_col = calloc(nnz, sizeof(uint32_t));
		s->l_val = calloc(nnz, sizeof(double));
		ok = s->l_start && s->l_col && s->l_val;
	}
	if (ok && solver == MPS_PPE_CG_AMG && amg_create(cap, nnz, &s->amg) != MPS_OK)
		ok = 0;
	if (ok && form == MPS_LAP_PROJECTION) {
		ok = projection_create(cap, 4 * (max_per + 1), (size_t)s->nthreads, &s->proj) ==
		     MPS_OK;
		ok = ok && (s->pa_start = calloc(cap + 1, sizeof(uint32_t))) &&
		     (s->pt_start = calloc(cap + 2, sizeof(uint32_t))) &&
		     (s->pa_col = calloc(nnz, sizeof(uint32_t))) &&
		     (s->pt_col = calloc(nnz, sizeof(uint32_t))) &&
		     (s->pa_val = calloc(nnz, sizeof(double))) &&
		     (s->pt_val = calloc(nnz, sizeof(double)));
	}
	if (!ok) {
		ppe_destroy(&s);
		return MPS_ERR_SYSTEM;
	}
	*out = s;
	return MPS_OK;
}

void ppe_destroy(struct ppe **ps)
{
	if (!ps || !*ps)
		return;
	struct ppe *s = *ps;
	free(s->a.row_start), free(s->a.col), free(s->a.val), free(s->a.b), free(s->a.particle);
	free(s->row_of), free(s->x), free(s->r), free(s->z), free(s->d), free(s->q);
	free(s->inv_diag), free(s->partial), free(s->l_start), free(s->l_col), free(s->l_val);
	free(s->row_col), free(s->row_val);
	amg_destroy(&s->amg);
	projection_destroy(&s->proj);
	free(s->pa_start), free(s->pa_col), free(s->pa_val);
	free(s->pt_start), free(s->pt_col), free(s->pt_val);
	free(s->correct_mem);
	if (s->cm_started) {
		cholmod_free_factor(&s->factor, &s->cm);
		cholmod_free_sparse(&s->pattern, &s->cm);
		cholmod_finish(&s->cm);
	}
	free(s);
	*ps = NULL;
}

const struct ppe_csr *ppe_system(const struct ppe *ppe) { return &ppe->a; }

double ppe_tolerance(struct ppe *ppe, double tol)
{
	const double was = ppe->tol;
	ppe->tol = tol;
	return was;
}

void ppe_get_direct_counts(const struct ppe *ppe, struct ppe_direct_counts *out)
{
	out->solves = ppe->direct_solves, out->symbolic_reused = ppe->symbolic_reused;
	out->analyze_s = ppe->analyze_s, out->factorize_s = ppe->factorize_s;
}

/* ---- deterministic vector kernels ---- */

static double dot(struct ppe *s, const double *a, const double *b, size_t n)
{
	size_t nch = (n + CHUNK - 1) / CHUNK;
#pragma omp parallel for schedule(static)
	for (size_t c = 0; c < nch; c++) {
		size_t lo = c * CHUNK, hi = lo + CHUNK < n ? lo + CHUNK : n;
		double t = 0.0;
		for (size_t i = lo; i < hi; i++)
			t += a[i] * b[i];
		s->partial[c] = t;
	}
	double t = 0.0;
	for (size_t c = 0; c < nch; c++)
		t += s->partial[c];
	return t;
}

static double sum(struct ppe *s, const double *a, size_t n)
{
	size_t nch = (n + CHUNK - 1) / CHUNK;
#pragma omp parallel for schedule(static)
	for (size_t c = 0; c < nch; c++) {
		size_t lo = c * CHUNK, hi = lo + CHUNK < n ? lo + CHUNK : n;
		double t = 0.0;
		for (size_t i = lo; i < hi; i++)
			t += a[i];
		s->partial[c] = t;
	}
	double t = 0.0;
	for (size_t c = 0; c < nch; c++)
		t += s->partial[c];
	return t;
}

static void spmv(const struct ppe_csr *a, const double *x, double *y)
{
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < a->n; i++) {
		y[i] = csr_dot(a->val, a->col, x, a->row_start[i], a->row_start[i + 1]);
	}
}

/* ---- assembly ---- */

/* Insertion sort of (col, val) by col: fast on the nearly sorted runs of a row. */
static void sort_run(uint32_t *col, double *val, uint32_t n)
{
	for (uint32_t u = 1; u < n; u++) {
		uint32_t cu = col[u], w = u;
		double vu = val[u];
		for (; w > 0 && col[w - 1] > cu; w--)
			col[w] = col[w - 1], val[w] = val[w - 1];
		col[w] = cu, val[w] = vu;
	}
}

/* Merge the ascending runs [0, mid) and [mid, n) of (col, val) into (oc, ov). */
static void merge_runs(const uint32_t *col, const double *val, uint32_t mid, uint32_t n,
		       uint32_t *oc, double *ov)
{
	uint32_t a = 0, b = mid, o = 0;
	while (a < mid && b < n)
		if (col[b] < col[a])
			oc[o] = col[b], ov[o++] = val[b++];
		else
			oc[o] = col[a], ov[o++] = val[a++];
	for (; a < mid; a++)
		oc[o] = col[a], ov[o++] = val[a];
	for (; b < n; b++)
		oc[o] = col[b], ov[o++] = val[b];
}

/* Pairs closer than this fraction of the radius count as this close in the forms that
 * weigh 1/r^2 or 1/r (coincident particles would give an infinite coupling). */
#define R_MIN_OVER_RE 1e-3

/* The matrix entry a_ij = coef w(r_ij) of a pair, by form (docs/method.md Step 6, 6.7):
 * standard W(r; re_l); div_grad W(r; re_g) / r^2; higher_order W'' - W'/r at re_l. */
static inline double matrix_term(enum mps_ppe_laplacian form, double r2, double re, double coef)
{
	if (form == MPS_LAP_STANDARD)
		return coef * kernel_w(sqrt(r2), re);
	double r = fmax(sqrt(r2), R_MIN_OVER_RE * re);
	if (form == MPS_LAP_DIV_GRAD)
		return coef * kernel_w(r, re) / (r * r);
	return coef * kernel_hl_weight(r, re);
}

/* Whether a pair (i, j) within reach lies within its own radius: always for one size. */
static inline int pair_within(const struct ppe_matrix *m, size_t i, uint32_t j, double r2)
{
	if (!m->re_at)
		return 1;
	double re = 0.5 * (m->re_at[i] + m->re_at[j]);
	return r2 < re * re;
}

/* The entry of a pair (i, j) within reach where sizes differ (re_at set): 0 when the pair
 * lies beyond its own radius, else 1 with *aij. (One size: matrix_term.) */
static inline int pair_entry(const struct ppe_matrix *m, size_t i, uint32_t j, double r2,
			     double *aij)
{
	if (!pair_within(m, i, j, r2))
		return 0;
	*aij = ppe_pair_weight(m, i, j, r2);
	return 1;
}

/* The unknowns in particle order: row_of[] and a->particle[]; returns their number. */
static size_t number_unknowns(struct ppe *s, const struct particles *p, const uint8_t *role)
{
	struct ppe_csr *a = &s->a;
	size_t n = 0;
	for (size_t i = 0; i < p->count; i++) {
		if (role[i] == PPE_UNKNOWN) {
			s->row_of[i] = (uint32_t)n;
			a->particle[n++] = (uint32_t)i;
		} else {
			s->row_of[i] = UINT32_MAX;
		}
	}
	a->n = n;
	return n;
}

static void assemble(struct ppe *s, const struct particles *p, const struct neighbours *nb,
		     const struct ppe_matrix *mat, const uint8_t *role, const double *source,
		     double p_out, double eps_rel)
{
	struct ppe_csr *a = &s->a;
	const struct ppe_matrix mx = *mat;
	const enum mps_ppe_laplacian form = mx.form;
	const double re_l = mx.re, coef = mx.coef;
	const int sized = mx.re_at != NULL; /* particles of several sizes (multires.h) */
	size_t n = number_unknowns(s, p, role);
	a->row_start[0] = 0;
#pragma omp parallel for schedule(static)
	for (size_t r = 0; r < n; r++) {
		size_t i = a->particle[r];
		uint32_t c = 1;
		NEIGHBOURS_PAIRS(q, nb, p, i, re_l, role[q.j] == PPE_UNKNOWN)
			c += !sized || pair_within(&mx, i, q.j, q.r2);
		a->row_start[r + 1] = c;
	}
	for (size_t r = 0; r < n; r++)
		a->row_start[r + 1] += a->row_start[r];
	a->nnz = n ? a->row_start[n] : 0;
	int dirichlet = 0;
#pragma omp parallel reduction(| : dirichlet) num_threads(s->nthreads)
	{
#ifdef _OPENMP
		size_t t = (size_t)omp_get_thread_num();
#else
		size_t t = 0;
#endif
		uint32_t *rc = s->row_col + t * (s->max_per + 1);
		double *rv = s->row_val + t * (s->max_per + 1);
#pragma omp for schedule(static)
		for (size_t r = 0; r < n; r++) {
			size_t i = a->particle[r];
			/* row r in list order: the diagonal, then the inner part's unknowns (up to
			 * m_in), then the outer part's; each run is nearly ascending (the lists are
			 * in cell order, and so are the particles after a reorder) */
			const uint32_t k_in = nb->inner[i];
			uint32_t m = 1, m_in = 0; /* 0: no entry of the outer part yet */
			double diag = 0.0, rhs = source[i];
			NEIGHBOURS_PAIRS(q, nb, p, i, re_l, role[q.j] != PPE_NONE)
			{
				double aij;
				if (!sized)
					aij = matrix_term(form, q.r2, re_l, coef);
				else if (!pair_entry(&mx, i, q.j, q.r2, &aij))
					continue;
				if (q.k >= k_in && !m_in)
					m_in = m;
				diag += aij;
				if (role[q.j] == PPE_UNKNOWN) {
					rc[m] = s->row_of[q.j];
					rv[m++] = -aij;
				} else {
					rhs += aij * p_out;
					dirichlet = 1;
				}
			}
			if (!m_in) /* the walk did not reach an outer part */
				m_in = m;
			if (eps_rel > 0.0) {
				diag *= 1.0 + eps_rel;
				dirichlet = 1;
			}
			rc[0] = (uint32_t)r;
			rv[0] = diag;
			sort_run(rc, rv, m_in);
			sort_run(rc + m_in, rv + m_in, m - m_in);
			merge_runs(rc, rv, m_in, m, a->col + a->row_start[r], a->val + a->row_start[r]);
			a->b[r] = rhs;
		}
	}
	s->singular = n > 0 && !dirichlet;
}

/* Merge the ascending rows (ca, va)[0, na) and (cb, vb)[0, nb) into (co, vo) as
 * (a + b) / 2 per column; returns the merged length. co == NULL only counts. */
static uint32_t merge_average(const uint32_t *ca, const double *va, uint32_t na,
			      const uint32_t *cb, const double *vb, uint32_t nb, uint32_t *co,
			      double *vo)
{
	uint32_t x = 0, y = 0, o = 0;
	while (x < na || y < nb) {
		uint32_t c;
		double v = 0.0;
		if (y >= nb || (x < na && ca[x] < cb[y]))
			c = ca[x], v = va[x++];
		else if (x >= na || cb[y] < ca[x])
			c = cb[y], v = vb[y++];
		else
			c = ca[x], v = va[x++] + vb[y++];
		if (co)
			co[o] = c, vo[o] = 0.5 * v;
		o++;
	}
	return o;
}

/* The projection form (projection.h, docs/method.md 6.7): the rows of A = G^T G over the
 * unknowns, G the step's gradient (its linear part), with the Dirichlet partners' share in
 * the right-hand side; then (A + A^T) / 2, which changes A by round-off only (row i and row
 * m sum the same products G_ki . G_km in other orders) and makes it symmetric to the bit,
 * as CHOLMOD (one triangle) and the CG and AMG theory assume. x^T A x = |G x|^2 >= 0, and
 * G 1 = 0: the constant is in the null space where no Dirichlet partner is near, as in
 * the standard matrix. Fails with MPS_ERR_CAPACITY on a row or matrix beyond the room
 * reserved by ppe_create. */
static enum mps_status assemble_projection(struct ppe *s, const struct particles *p,
					   const struct neighbours *nb,
					   const struct ppe_matrix *mat, const uint8_t *role,
					   const double *source, double p_out, double eps_rel,
					   struct report *rep)
{
	struct ppe_csr *a = &s->a;
	struct projection *pj = s->proj;
	const size_t cap_nnz = s->capacity ? s->capacity * (s->max_per + 1) : s->max_per + 1;
	if (!pj)
		return report_fail(rep, MPS_ERR_INPUT, "the pressure solver was created without "
				   "the projection form's storage");
	pj->re = mat->re, pj->c = mat->coef;
	pj->div_corrected = mat->div_corrected, pj->grad_corrected = mat->grad_corrected;
	pj->frozen_band = mat->frozen_band;
	size_t n = number_unknowns(s, p, role);
	projection_prepare(pj, p, nb);
	int overflow = 0, dirichlet = 0;
	s->pa_start[0] = 0;
#pragma omp parallel for schedule(static) reduction(| : overflow) num_threads(s->nthreads)
	for (size_t r = 0; r < n; r++) {
#ifdef _OPENMP
		size_t t = (size_t)omp_get_thread_num();
#else
		size_t t = 0;
#endif
		double dsum;
		int touches;
		size_t k = projection_row(pj, p, nb, role, a->particle[r], t, PROJECTION_GTG, &dsum,
					  &touches);
		overflow |= k == SIZE_MAX;
		s->pa_start[r + 1] = k == SIZE_MAX ? 1 : (uint32_t)k;
	}
	for (size_t r = 0; r < n; r++)
		s->pa_start[r + 1] += s->pa_start[r];
	if (overflow || (n && s->pa_start[n] > cap_nnz))
		return report_fail(rep, MPS_ERR_CAPACITY,
				   "the projection matrix exceeds its room (%zu entries a row, %zu "
				   "in all): particles clustering", pj->row_cap, cap_nnz);
#pragma omp parallel for schedule(static) reduction(| : dirichlet) num_threads(s->nthreads)
	for (size_t r = 0; r < n; r++) {
#ifdef _OPENMP
		size_t t = (size_t)omp_get_thread_num();
#else
		size_t t = 0;
#endif
		size_t i = a->particle[r];
		double dsum;
		int touches;
		size_t k = projection_row(pj, p, nb, role, i, t, PROJECTION_GTG, &dsum, &touches);
		const uint32_t *pc = projection_cols(pj, t);
		const double *pv = projection_vals(pj, t);
		uint32_t *col = s->pa_col + s->pa_start[r];
		double *val = s->pa_val + s->pa_start[r];
		for (size_t e = 0; e < k; e++)
			col[e] = s->row_of[pc[e]], val[e] = pv[e];
		sort_run(col, val, (uint32_t)k);
		a->b[r] = source[i] - dsum * p_out;
		dirichlet |= touches > 0;
	}
	/* the transpose, rows in ascending column order by construction */
	memset(s->pt_start, 0, (n + 2) * sizeof(uint32_t));
	size_t nnz_a = n ? s->pa_start[n] : 0;
	for (size_t e = 0; e < nnz_a; e++)
		s->pt_start[s->pa_col[e] + 2]++;
	for (size_t r = 0; r < n; r++)
		s->pt_start[r + 2] += s->pt_start[r + 1];
	for (size_t r = 0; r < n; r++)
		for (uint32_t e = s->pa_start[r]; e < s->pa_start[r + 1]; e++) {
			uint32_t at = s->pt_start[s->pa_col[e] + 1]++;
			s->pt_col[at] = (uint32_t)r, s->pt_val[at] = s->pa_val[e];
		}
	/* the average with the transpose, counted, then written */
	a->row_start[0] = 0;
#pragma omp parallel for schedule(static)
	for (size_t r = 0; r < n; r++) {
		uint32_t a0 = s->pa_start[r], t0 = s->pt_start[r];
		a->row_start[r + 1] = merge_average(s->pa_col + a0, s->pa_val + a0,
						    s->pa_start[r + 1] - a0, s->pt_col + t0,
						    s->pt_val + t0, s->pt_start[r + 1] - t0, NULL, NULL);
	}
	for (size_t r = 0; r < n; r++)
		a->row_start[r + 1] += a->row_start[r];
	a->nnz = n ? a->row_start[n] : 0;
	if (a->nnz > cap_nnz)
		return report_fail(rep, MPS_ERR_CAPACITY,
				   "the projection matrix with its transpose exceeds its room (%zu "
				   "entries): particles clustering", cap_nnz);
#pragma omp parallel for schedule(static)
	for (size_t r = 0; r < n; r++) {
		uint32_t a0 = s->pa_start[r], t0 = s->pt_start[r], o = a->row_start[r];
		uint32_t m = merge_average(s->pa_col + a0, s->pa_val + a0, s->pa_start[r + 1] - a0,
					   s->pt_col + t0, s->pt_val + t0, s->pt_start[r + 1] - t0,
					   a->col + o, a->val + o);
		if (eps_rel > 0.0)
			for (uint32_t e = o; e < o + m; e++)
				if (a->col[e] == r)
					a->val[e] *= 1.0 + eps_rel;
	}
	if (eps_rel > 0.0)
		dirichlet = 1;
	s->singular = n > 0 && !dirichlet;
	return MPS_OK;
}

/* ---- preconditioners ---- */

static void ic0_factor(struct ppe *s)
{
	const struct ppe_csr *a = &s->a;
	uint32_t m = 0;
	for (size_t i = 0; i < a->n; i++) {
		s->l_start[i] = m;
		for (uint32_t k = a->row_start[i]; k < a->row_start[i + 1] && a->col[k] <= i; k++) {
			s->l_col[m] = a->col[k];
			s->l_val[m++] = a->val[k];
		}
	}
	s->l_start[a->n] = m;
	for (size_t i = 0; i < a->n; i++) {
		uint32_t lo = s->l_start[i], hi = s->l_start[i + 1] - 1; /* hi: the diagonal */
		for (uint32_t k = lo; k < hi; k++) {
			uint32_t kc = s->l_col[k];
			double t = s->l_val[k];
			/* sparse dot of row i (cols < kc) and row kc (cols < kc) */
			uint32_t p1 = lo, p2 = s->l_start[kc], e2 = s->l_start[kc + 1] - 1;
			while (p1 < k && p2 < e2) {
				if (s->l_col[p1] == s->l_col[p2])
					t -= s->l_val[p1++] * s->l_val[p2++];
				else if (s->l_col[p1] < s->l_col[p2])
					p1++;
				else
					p2++;
			}
			s->l_val[k] = t / s->l_val[e2];
		}
		double dii = s->l_val[hi];
		for (uint32_t k = lo; k < hi; k++)
			dii -= s->l_val[k] * s->l_val[k];
		/* IC(0) exists for an M-matrix; guard the singular (all-Neumann) last pivot */
		s->l_val[hi] = dii > 1e-12 * s->l_val[hi] ? sqrt(dii) : sqrt(s->l_val[hi]);
	}
}

static void ic0_apply(const struct ppe *s, size_t n, const double *r, double *z)
{
	for (size_t i = 0; i < n; i++) {
		double t = r[i];
		uint32_t hi = s->l_start[i + 1] - 1;
		for (uint32_t k = s->l_start[i]; k < hi; k++)
			t -= s->l_val[k] * z[s->l_col[k]];
		z[i] = t / s->l_val[hi];
	}
	for (size_t i = n; i-- > 0;) {
		uint32_t hi = s->l_start[i + 1] - 1;
		z[i] /= s->l_val[hi];
		double zi = z[i];
		for (uint32_t k = s->l_start[i]; k < hi; k++)
			z[s->l_col[k]] -= s->l_val[k] * zi;
	}
}

static void precondition(struct ppe *s, enum mps_ppe_solver m, const double *r, double *z)
{
	size_t n = s->a.n;
	if (m == MPS_PPE_CG_IC0) {
		ic0_apply(s, n, r, z);
	} else if (m == MPS_PPE_CG_AMG) {
		amg_apply(s->amg, r, z);
	} else {
#pragma omp parallel for schedule(static)
		for (size_t i = 0; i < n; i++)
			z[i] = s->inv_diag[i] * r[i];
	}
}

/* ---- solvers ---- */

static void remove_mean(struct ppe *s, double *v, size_t n)
{
	double mean = sum(s, v, n) / (double)n;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < n; i++)
		v[i] -= mean;
}

/* CG on the assembled matrix with right-hand side b (a->b for a solve; another vector for
 * the preconditioner of ppe_correct, with fresh = 0: the preconditioner of the last fresh
 * call reused). */
static void cg(struct ppe *s, enum mps_ppe_solver m, const double *b, double *x, int fresh,
	       struct ppe_stats *st)
{
	const struct ppe_csr *a = &s->a;
	size_t n = a->n;
	double bnorm = sqrt(dot(s, b, b, n));
	st->iterations = 0;
	if (bnorm == 0.0) {
		memset(x, 0, n * sizeof *x);
		st->residual = 0.0, st->converged = 1;
		return;
	}
	if (!fresh) {
	} else if (m == MPS_PPE_CG_IC0) {
		ic0_factor(s);
	} else if (m == MPS_PPE_CG_AMG) {
		if (amg_setup(s->amg, n, a->row_start, a->col, a->val) != MPS_OK) {
			st->residual = HUGE_VAL, st->converged = 0;
			return;
		}
	} else {
		for (size_t i = 0; i < n; i++)
			for (uint32_t k = a->row_start[i]; k < a->row_start[i + 1]; k++)
				if (a->col[k] == i)
					s->inv_diag[i] = 1.0 / a->val[k];
	}
	spmv(a, x, s->q);
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < n; i++)
		s->r[i] = b[i] - s->q[i];
	double rnorm = sqrt(dot(s, s->r, s->r, n)), rz = 0.0;
	if (rnorm > s->tol * bnorm) { /* else no iteration needs z (ppe_correct's start) */
		precondition(s, m, s->r, s->z);
		memcpy(s->d, s->z, n * sizeof(double));
		rz = dot(s, s->r, s->z, n);
	}
	int it = 0;
	while (rnorm > s->tol * bnorm && it < s->max_iter) {
		spmv(a, s->d, s->q);
		double alpha = rz / dot(s, s->d, s->q, n);
#pragma omp parallel for schedule(static)
		for (size_t i = 0; i < n; i++) {
			x[i] += alpha * s->d[i];
			s->r[i] -= alpha * s->q[i];
		}
		precondition(s, m, s->r, s->z);
		double rz_new = dot(s, s->r, s->z, n);
		double beta = rz_new / rz;
		rz = rz_new;
#pragma omp parallel for schedule(static)
		for (size_t i = 0; i < n; i++)
			s->d[i] = s->z[i] + beta * s->d[i];
		rnorm = sqrt(dot(s, s->r, s->r, n));
		it++;
	}
	/* the true residual, not the recursive one */
	spmv(a, x, s->q);
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < n; i++)
		s->r[i] = b[i] - s->q[i];
	st->iterations = it;
	st->residual = sqrt(dot(s, s->r, s->r, n)) / bnorm;
	st->converged = st->residual <= 10.0 * s->tol;
}

static enum mps_status direct(struct ppe *s, double *x, struct ppe_stats *st, struct report *rep)
{
	const struct ppe_csr *a = &s->a;
	size_t n = a->n;
	st->iterations = 0;
	if (!s->cm_started) {
		cholmod_start(&s->cm);
		s->cm.print = 0;
		s->cm_started = 1;
	}
	size_t nnz = 0;
	for (size_t i = 0; i < n; i++)
		for (uint32_t k = a->row_start[i]; k < a->row_start[i + 1]; k++)
			nnz += a->col[k] <= i;
	/* CSR lower triangle = CSC upper triangle (stype +1). A singular system is pinned at
	 * unknown 0 (its row and column replaced by the identity). */
	cholmod_sparse *m = cholmod_allocate_sparse(n, n, nnz, 1, 1, 1, CHOLMOD_REAL, &s->cm);
	cholmod_dense *b = cholmod_zeros(n, 1, CHOLMOD_REAL, &s->cm);
	if (!m || !b) {
		cholmod_free_sparse(&m, &s->cm);
		cholmod_free_dense(&b, &s->cm);
		return report_fail(rep, MPS_ERR_SYSTEM,
				   "the direct pressure solve failed (out of memory for the matrix "
				   "of %zu unknowns)", n);
	}
	int *mp = m->p, *mi = m->i;
	double *mx = m->x, *bx = b->x;
	size_t e = 0;
	for (size_t i = 0; i < n; i++) {
		mp[i] = (int)e;
		for (uint32_t k = a->row_start[i]; k < a->row_start[i + 1]; k++) {
			uint32_t j = a->col[k];
			if (j > i || (s->singular && (i == 0 || j == 0) && i != j))
				continue;
			mi[e] = (int)j;
			mx[e++] = (s->singular && i == 0) ? 1.0 : a->val[k];
		}
		bx[i] = (s->singular && i == 0) ? 0.0 : a->b[i];
	}
	mp[n] = (int)e;
	/* the symbolic analysis (ordering, elimination tree) is kept while the pattern is */
	const cholmod_sparse *old = s->pattern;
	int same = old && old->nrow == n && ((int *)old->p)[n] == (int)e &&
		   memcmp(old->p, mp, (n + 1) * sizeof(int)) == 0 &&
		   memcmp(old->i, mi, e * sizeof(int)) == 0;
	double t0 = clock_seconds();
	if (!same) {
		cholmod_free_factor(&s->factor, &s->cm);
		cholmod_free_sparse(&s->pattern, &s->cm);
		s->factor = cholmod_analyze(m, &s->cm);
		s->pattern = cholmod_copy_sparse(m, &s->cm);
	}
	s->symbolic_reused += same;
	s->direct_solves++;
	double t1 = clock_seconds();
	int ok = s->factor && s->pattern && cholmod_factorize(m, s->factor, &s->cm) &&
		 s->cm.status == CHOLMOD_OK;
	s->analyze_s += t1 - t0, s->factorize_s += clock_seconds() - t1;
	const int status = s->cm.status; /* of the analysis or factorisation that failed */
	cholmod_dense *sol = ok ? cholmod_solve(CHOLMOD_A, s->factor, b, &s->cm) : NULL;
	if (sol)
		memcpy(x, sol->x, n * sizeof(double));
	const int solved = sol != NULL;
	cholmod_free_dense(&sol, &s->cm);
	cholmod_free_sparse(&m, &s->cm);
	cholmod_free_dense(&b, &s->cm);
	if (!ok) { /* a failed factor is not reused */
		cholmod_free_factor(&s->factor, &s->cm);
		cholmod_free_sparse(&s->pattern, &s->cm);
	}
	if (!ok && status == CHOLMOD_OUT_OF_MEMORY)
		return report_fail(rep, MPS_ERR_SYSTEM,
				   "the direct pressure solve failed (out of memory for the factor "
				   "of %zu unknowns)", n);
	if (!ok && status == CHOLMOD_NOT_POSDEF)
		return report_fail(rep, MPS_ERR_NUMERICAL,
				   "the direct pressure solve failed (matrix not positive definite)");
	if (!ok)
		return report_fail(rep, MPS_ERR_NUMERICAL,
				   "the direct pressure solve failed (CHOLMOD status %d)", status);
	if (!solved)
		return report_fail(rep, MPS_ERR_SYSTEM,
				   "the direct pressure solve failed (out of memory for the solution "
				   "of %zu unknowns)", n);
	spmv(a, x, s->q);
	double bnorm = sqrt(dot(s, a->b, a->b, n)), rr = 0.0;
	for (size_t i = 0; i < n; i++)
		rr += (a->b[i] - s->q[i]) * (a->b[i] - s->q[i]);
	st->residual = bnorm > 0.0 ? sqrt(rr) / bnorm : 0.0;
	st->converged = 1;
	return MPS_OK;
}

enum mps_status ppe_resolve(struct ppe *s, enum mps_ppe_solver method, double *x,
			    struct ppe_stats *st, struct report *rep)
{
	double t0 = clock_seconds();
	size_t n = s->a.n;
	st->unknowns = n, st->nnz = s->a.nnz, st->singular = s->singular;
	enum mps_status rc = MPS_OK;
	if (n == 0) {
		st->iterations = 0, st->residual = 0.0, st->converged = 1;
	} else {
		if (s->singular)
			remove_mean(s, s->a.b, n);
		if (method == MPS_PPE_CHOLMOD)
			rc = direct(s, x, st, rep);
		else if ((method == MPS_PPE_CG_IC0 && !s->l_start) ||
			 (method == MPS_PPE_CG_AMG && !s->amg))
			rc = report_fail(rep, MPS_ERR_INPUT,
					 "the pressure solver was created without the storage of "
					 "the method asked for (%d)", (int)method);
		else
			cg(s, method, s->a.b, x, 1, st);
		if (rc == MPS_OK && s->singular)
			remove_mean(s, x, n);
	}
	st->solve_s = clock_seconds() - t0;
	return rc;
}

enum mps_status ppe_solve(struct ppe *s, const struct particles *p, const struct neighbours *nb,
			  const struct ppe_matrix *m, const uint8_t *role, const double *source,
			  double p_out, double eps_rel, double *pressure, struct ppe_stats *st,
			  struct report *rep)
{
	double t0 = clock_seconds();
	if (m->re_at && (m->form != MPS_LAP_STANDARD || !m->vol_at))
		return report_fail(rep, MPS_ERR_INPUT, "particles of several sizes take the "
				   "standard PPE Laplacian with a volume per particle");
	if (m->form == MPS_LAP_PROJECTION) {
		enum mps_status rc =
			assemble_projection(s, p, nb, m, role, source, p_out, eps_rel, rep);
		if (rc != MPS_OK)
			return rc;
	} else {
		assemble(s, p, nb, m, role, source, p_out, eps_rel);
	}
	const struct ppe_csr *a = &s->a;
	for (size_t r = 0; r < a->n; r++)
		s->x[r] = pressure[a->particle[r]];
	st->assemble_s = clock_seconds() - t0;
	enum mps_status rc = ppe_resolve(s, s->solver, s->x, st, rep);
	if (rc != MPS_OK)
		return rc;
	for (size_t r = 0; r < a->n; r++)
		pressure[a->particle[r]] = s->x[r];
	for (size_t i = 0; i < p->count; i++)
		if (role[i] == PPE_DIRICHLET)
			pressure[i] = p_out;
	return MPS_OK;
}

/* The defect at the unknowns' rows: D(x) in row order from x in row order, through the
 * caller's function on particle slots (x at the unknowns, dirichlet elsewhere). */
static void defect_rows(struct ppe *s, const struct particles *p, const uint8_t *role,
			const struct ppe_defect *df, const double *x, double dirichlet, double *out)
{
	const struct ppe_csr *a = &s->a;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < p->count; i++)
		df->xp[i] = role[i] == PPE_UNKNOWN ? 0.0 : role[i] == PPE_DIRICHLET ? dirichlet : 0.0;
#pragma omp parallel for schedule(static)
	for (size_t r = 0; r < a->n; r++)
		df->xp[a->particle[r]] = x[r];
	df->apply(df->ctx, df->xp, df->dp);
#pragma omp parallel for schedule(static)
	for (size_t r = 0; r < a->n; r++)
		out[r] = df->dp[a->particle[r]];
}

/* The preconditioner of the outer iterations: one V-cycle of the solve's AMG when it has
 * one; otherwise a CG solve to CORRECT_INNER_TOL (Jacobi or IC(0) applied once leave
 * FGMRES short of its tolerance in 20 iterations: IC(0) at residual 2e-3 on the square
 * cylinder at D/dx 25 at the body). Measured on that cylinder (docs/method.md 10.7): the
 * V-cycle takes half the solve's time of CG to 0.1 (2-3 iterations each, the same 10
 * outer iterations a step as 1e-2 and 1e-5 on the Taylor-Green patch), Cd equal to 1e-5. */
#define CORRECT_INNER_TOL 0.1

enum mps_status ppe_correct(struct ppe *s, const struct particles *p, const uint8_t *role,
			    double p_out, const struct ppe_defect *df, int max_outer, double tol,
			    double *pressure, struct ppe_stats *st, struct report *rep)
{
	const struct ppe_csr *a = &s->a;
	const size_t n = a->n, m = (size_t)max_outer;
	st->iterations = 0;
	if (n == 0 || m == 0)
		return MPS_OK;
	double t0 = clock_seconds();
	/* V: m + 1 Arnoldi vectors, Z: m preconditioned ones, x, w; H (m + 1) x m, Givens c,
	 * s, g; y */
	const size_t len = (2 * m + 3) * n + (m + 1) * m + 3 * (m + 1) + m;
	/* a quarter more (at most the capacity's), so that a growing count reallocates seldom */
	const size_t most = (2 * m + 3) * s->capacity + (m + 1) * m + 3 * (m + 1) + m;
	void *block = s->correct_mem;
	if (!buffer_reserve(&block, &s->correct_len, len * sizeof(double), most * sizeof(double)))
		return report_fail(rep, MPS_ERR_SYSTEM, "out of memory for the pressure's "
				   "correction (%zu unknowns)", n);
	s->correct_mem = block;
	double *mem = s->correct_mem;
	double *V = mem, *Z = V + (m + 1) * n, *x = Z + m * n, *w = x + n;
	double *H = w + n, *cs = H + (m + 1) * m, *sn = cs + (m + 1), *g = sn + (m + 1);
	double *y = g + (m + 1);
#pragma omp parallel for schedule(static)
	for (size_t r = 0; r < n; r++)
		x[r] = pressure[a->particle[r]];
	/* r0 = b - A x + D(x) at the full field (Dirichlet rows at p_out) */
	defect_rows(s, p, role, df, x, p_out, w);
	spmv(a, x, V);
	double bnorm = sqrt(dot(s, a->b, a->b, n));
#pragma omp parallel for schedule(static)
	for (size_t r = 0; r < n; r++)
		V[r] = a->b[r] - V[r] + w[r];
	if (s->singular)
		remove_mean(s, V, n);
	double beta = sqrt(dot(s, V, V, n));
	const double target = tol * (bnorm > 0.0 ? bnorm : 1.0);
	size_t k = 0;
	int inner = 0;
	if (beta > target) {
#pragma omp parallel for schedule(static)
		for (size_t r = 0; r < n; r++)
			V[r] /= beta;
		memset(g, 0, (m + 1) * sizeof *g);
		g[0] = beta;
		for (k = 0; k < m; k++) {
			double *vk = V + k * n, *zk = Z + k * n, *vn = V + (k + 1) * n;
			struct ppe_stats cs_st;
			memset(zk, 0, n * sizeof *zk);
			/* z = A^-1 v by CG with the solve's preconditioner (CHOLMOD's: Jacobi) */
			const int direct_solver = s->solver == MPS_PPE_CHOLMOD;
			const double tol_solve = s->tol; /* a loose solve: FGMRES takes it */
			if (s->solver == MPS_PPE_CG_AMG) {
				precondition(s, s->solver, vk, zk);
				inner++;
			} else {
				s->tol = CORRECT_INNER_TOL;
				cg(s, direct_solver ? MPS_PPE_CG_JACOBI : s->solver, vk, zk,
				   direct_solver && k == 0, &cs_st);
				s->tol = tol_solve;
				inner += cs_st.iterations;
			}
			if (s->singular)
				remove_mean(s, zk, n);
			defect_rows(s, p, role, df, zk, 0.0, w); /* K' z = A z - D(z) */
			spmv(a, zk, vn);
#pragma omp parallel for schedule(static)
			for (size_t r = 0; r < n; r++)
				vn[r] -= w[r];
			if (s->singular) /* the Krylov space in the range of the singular A */
				remove_mean(s, vn, n);
			for (size_t j = 0; j <= k; j++) { /* modified Gram-Schmidt */
				double h = dot(s, vn, V + j * n, n);
				H[j * m + k] = h;
#pragma omp parallel for schedule(static)
				for (size_t r = 0; r < n; r++)
					vn[r] -= h * V[j * n + r];
			}
			double hn = sqrt(dot(s, vn, vn, n));
			H[(k + 1) * m + k] = hn;
			if (hn > 0.0) {
#pragma omp parallel for schedule(static)
				for (size_t r = 0; r < n; r++)
					vn[r] /= hn;
			}
			for (size_t j = 0; j < k; j++) { /* the earlier rotations on column k */
				double h0 = H[j * m + k], h1 = H[(j + 1) * m + k];
				H[j * m + k] = cs[j] * h0 + sn[j] * h1;
				H[(j + 1) * m + k] = -sn[j] * h0 + cs[j] * h1;
			}
			double h0 = H[k * m + k], h1 = H[(k + 1) * m + k], rr = hypot(h0, h1);
			cs[k] = rr > 0.0 ? h0 / rr : 1.0, sn[k] = rr > 0.0 ? h1 / rr : 0.0;
			H[k * m + k] = rr, H[(k + 1) * m + k] = 0.0;
			g[k + 1] = -sn[k] * g[k], g[k] = cs[k] * g[k];
			if (fabs(g[k + 1]) <= target || hn == 0.0) {
				k++;
				break;
			}
		}
		for (size_t j = k; j-- > 0;) { /* H y = g, upper triangular */
			double v = g[j];
			for (size_t c = j + 1; c < k; c++)
				v -= H[j * m + c] * y[c];
			y[j] = H[j * m + j] != 0.0 ? v / H[j * m + j] : 0.0;
		}
		/* x += Z y, each x[r] summed in j's order */
#pragma omp parallel for schedule(static)
		for (size_t r = 0; r < n; r++)
			for (size_t j = 0; j < k; j++)
				x[r] += y[j] * Z[j * n + r];
		if (s->singular)
			remove_mean(s, x, n);
	}
	/* the consistent system's true residual */
	defect_rows(s, p, role, df, x, p_out, w);
	spmv(a, x, V);
#pragma omp parallel for schedule(static)
	for (size_t r = 0; r < n; r++)
		V[r] = a->b[r] - V[r] + w[r];
	if (s->singular)
		remove_mean(s, V, n);
	st->residual = sqrt(dot(s, V, V, n)) / (bnorm > 0.0 ? bnorm : 1.0);
	st->converged = st->residual <= 10.0 * tol;
	st->iterations = (int)k, st->inner_iterations = inner;
#pragma omp parallel for schedule(static)
	for (size_t r = 0; r < n; r++)
		pressure[a->particle[r]] = x[r];
	st->solve_s = clock_seconds() - t0;
	return MPS_OK;
}
