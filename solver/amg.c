/* amg.c - prototype */
#include "amg.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#define MAX_LEVELS 16
#define COARSE_ROWS 200
#define DENSE_MAX 400
#define GS_BLOCK 256
#define NONE UINT32_MAX

struct level {
	size_t n, nnz, cap;
	const uint32_t *row_start, *col;
	const double *val;
	uint32_t *own_row_start;
	double *inv_diag;
	uint32_t *agg, *member_start, *member;
	const double *b;
	double *x, *r, *old, *y, *own_b;
};

struct amg {
	size_t cap_rows, cap_nnz, pool_cap;
	int nlev, direct, nthreads;
	struct level lev[MAX_LEVELS];
	uint32_t *pool_col;
	double *pool_val;
	double *dense, *dinv, *dwork;
	uint32_t *marker;
	size_t marker_cap;
	double theta, alpha;
	int gamma, nu, coarse_sweeps;
};

static double env_d(const char *k, double d)
{
	const char *s = getenv(k);
	return s ? atof(s) : d;
}

enum mps_status amg_create(size_t capacity_rows, size_t capacity_nnz, struct amg **out)
{
	struct amg *a = calloc(1, sizeof *a);
	if (!a)
		return MPS_ERR_SYSTEM;
	a->cap_rows = capacity_rows, a->cap_nnz = capacity_nnz;
	a->theta = env_d("AMG_THETA", 0.08);
	a->alpha = env_d("AMG_ALPHA", 1.0);
	a->gamma = (int)env_d("AMG_GAMMA", 1);
	a->nu = (int)env_d("AMG_NU", 1);
	a->coarse_sweeps = 20;
	int ok = 1;
	size_t cap = capacity_rows ? capacity_rows : 1;
	for (int l = 0; l < MAX_LEVELS && ok; l++) {
		struct level *L = &a->lev[l];
		L->cap = cap;
		ok = ok && (L->own_row_start = calloc(cap + 1, sizeof(uint32_t)));
		ok = ok && (L->inv_diag = calloc(cap, sizeof(double)));
		ok = ok && (L->agg = calloc(cap, sizeof(uint32_t)));
		ok = ok && (L->member_start = calloc(cap / 2 + 2, sizeof(uint32_t)));
		ok = ok && (L->member = calloc(cap, sizeof(uint32_t)));
		ok = ok && (L->x = calloc(cap, sizeof(double)));
		ok = ok && (L->r = calloc(cap, sizeof(double)));
		ok = ok && (L->old = calloc(cap, sizeof(double)));
		ok = ok && (L->y = calloc(cap, sizeof(double)));
		ok = ok && (L->own_b = calloc(cap, sizeof(double)));
		cap = cap / 2 ? cap / 2 : 1;
	}
	a->pool_cap = capacity_nnz ? capacity_nnz : 1;
	ok = ok && (a->pool_col = malloc(a->pool_cap * sizeof(uint32_t)));
	ok = ok && (a->pool_val = malloc(a->pool_cap * sizeof(double)));
	ok = ok && (a->dense = malloc((size_t)DENSE_MAX * DENSE_MAX * sizeof(double)));
	ok = ok && (a->dinv = malloc(DENSE_MAX * sizeof(double)));
	ok = ok && (a->dwork = malloc(DENSE_MAX * sizeof(double)));
#ifdef _OPENMP
	a->nthreads = omp_get_max_threads();
#else
	a->nthreads = 1;
#endif
	a->marker_cap = a->lev[1].cap;
	ok = ok && (a->marker = malloc((size_t)a->nthreads * a->marker_cap * sizeof(uint32_t)));
	if (!ok) {
		amg_destroy(&a);
		return MPS_ERR_SYSTEM;
	}
	memset(a->marker, 0xff, (size_t)a->nthreads * a->marker_cap * sizeof(uint32_t));
	*out = a;
	return MPS_OK;
}

void amg_destroy(struct amg **pa)
{
	if (!pa || !*pa)
		return;
	struct amg *a = *pa;
	for (int l = 0; l < MAX_LEVELS; l++) {
		struct level *L = &a->lev[l];
		free(L->own_row_start), free(L->inv_diag), free(L->agg), free(L->member_start);
		free(L->member), free(L->x), free(L->r), free(L->old), free(L->y), free(L->own_b);
	}
	free(a->pool_col), free(a->pool_val), free(a->dense), free(a->dinv), free(a->dwork);
	free(a->marker);
	free(a);
	*pa = NULL;
}

/* inv_diag; returns 0 on a negative or non-finite diagonal. */
static int set_diag(struct level *L)
{
	size_t n = L->n;
	double dmax = 0.0;
	int bad = 0;
#pragma omp parallel for schedule(static) reduction(max : dmax) reduction(| : bad)
	for (size_t i = 0; i < n; i++) {
		double d = 0.0;
		for (uint32_t k = L->row_start[i]; k < L->row_start[i + 1]; k++)
			if (L->col[k] == i)
				d = L->val[k];
		if (!(d >= 0.0) || !isfinite(d))
			bad = 1;
		L->inv_diag[i] = d;
		dmax = d > dmax ? d : dmax;
	}
	double tiny = 1e-12 * dmax;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < n; i++)
		L->inv_diag[i] = L->inv_diag[i] > tiny ? 1.0 / L->inv_diag[i] : 0.0;
	return !bad;
}

/* Greedy aggregation (Vanek, Mandel & Brezina 1996, section 4.1). Returns the number of
 * aggregates. */
static size_t aggregate(const struct amg *a, struct level *f)
{
	size_t n = f->n;
	const uint32_t *rs = f->row_start, *col = f->col;
	const double *val = f->val;
	uint32_t *agg = f->agg, *target = f->member;
	double *s = f->r, theta = a->theta;
	for (size_t i = 0; i < n; i++) {
		agg[i] = NONE;
		double m = 0.0;
		for (uint32_t k = rs[i]; k < rs[i + 1]; k++)
			if (col[k] != i && -val[k] > m)
				m = -val[k];
		s[i] = f->inv_diag[i] > 0.0 ? sqrt(m) : 0.0;
	}
#define STRONG(i, k) (col[k] != (i) && s[col[k]] > 0.0 && -val[k] >= theta * s[i] * s[col[k]])
	size_t nc = 0;
	for (size_t i = 0; i < n; i++) {
		if (agg[i] != NONE || s[i] <= 0.0)
			continue;
		int free_nbhd = 1, cnt = 0;
		for (uint32_t k = rs[i]; k < rs[i + 1] && free_nbhd; k++)
			if (STRONG(i, k))
				cnt++, free_nbhd = agg[col[k]] == NONE;
		if (!free_nbhd || !cnt)
			continue;
		agg[i] = (uint32_t)nc;
		for (uint32_t k = rs[i]; k < rs[i + 1]; k++)
			if (STRONG(i, k))
				agg[col[k]] = (uint32_t)nc;
		nc++;
	}
	for (size_t i = 0; i < n; i++) {
		target[i] = NONE;
		if (agg[i] != NONE || s[i] <= 0.0)
			continue;
		double best = 0.0;
		for (uint32_t k = rs[i]; k < rs[i + 1]; k++)
			if (STRONG(i, k) && agg[col[k]] != NONE) {
				double st = -val[k] / (s[i] * s[col[k]]);
				if (st > best)
					best = st, target[i] = agg[col[k]];
			}
	}
	for (size_t i = 0; i < n; i++)
		if (target[i] != NONE)
			agg[i] = target[i];
	for (size_t i = 0; i < n; i++) {
		if (agg[i] != NONE || s[i] <= 0.0)
			continue;
		int cnt = 0;
		for (uint32_t k = rs[i]; k < rs[i + 1]; k++)
			if (STRONG(i, k) && agg[col[k]] == NONE)
				agg[col[k]] = (uint32_t)nc, cnt++;
		if (cnt) {
			agg[i] = (uint32_t)nc++;
			continue;
		}
		double best = 0.0;
		for (uint32_t k = rs[i]; k < rs[i + 1]; k++)
			if (col[k] != i && agg[col[k]] != NONE && -val[k] > best)
				best = -val[k], agg[i] = agg[col[k]];
	}
#undef STRONG
	return nc;
}

static void members(struct level *f, size_t nc)
{
	uint32_t *ms = f->member_start;
	memset(ms, 0, (nc + 1) * sizeof *ms);
	for (size_t i = 0; i < f->n; i++)
		if (f->agg[i] != NONE)
			ms[f->agg[i] + 1]++;
	for (size_t I = 0; I < nc; I++)
		ms[I + 1] += ms[I];
	/* ms[I] is used as a cursor and restored afterwards */
	for (size_t i = 0; i < f->n; i++)
		if (f->agg[i] != NONE)
			f->member[ms[f->agg[i]]++] = (uint32_t)i;
	for (size_t I = nc; I > 0; I--)
		ms[I] = ms[I - 1];
	ms[0] = 0;
}

static void galerkin(struct amg *a, const struct level *f, struct level *c, uint32_t *ccol,
		     double *cval)
{
	size_t nc = c->n;
	uint32_t *rs = c->own_row_start, *len = c->member;
	const uint32_t *ms = f->member_start, *mem = f->member;
	rs[0] = 0;
	for (size_t I = 0; I < nc; I++) {
		uint32_t b = 0;
		for (uint32_t m = ms[I]; m < ms[I + 1]; m++)
			b += f->row_start[mem[m] + 1] - f->row_start[mem[m]];
		rs[I + 1] = rs[I] + b;
	}
	int nt = a->nthreads;
#pragma omp parallel num_threads(nt)
	{
#ifdef _OPENMP
		uint32_t *marker = a->marker + (size_t)omp_get_thread_num() * a->marker_cap;
#else
		uint32_t *marker = a->marker;
#endif
#pragma omp for schedule(static)
		for (size_t I = 0; I < nc; I++) {
			uint32_t p0 = rs[I], cnt = 0;
			for (uint32_t m = ms[I]; m < ms[I + 1]; m++) {
				uint32_t i = mem[m];
				for (uint32_t k = f->row_start[i]; k < f->row_start[i + 1]; k++) {
					uint32_t J = f->agg[f->col[k]];
					if (J == NONE)
						continue;
					if (marker[J] == NONE) {
						marker[J] = cnt;
						ccol[p0 + cnt] = J;
						cval[p0 + cnt] = f->val[k];
						cnt++;
					} else {
						cval[p0 + marker[J]] += f->val[k];
					}
				}
			}
			for (uint32_t q = 0; q < cnt; q++)
				marker[ccol[p0 + q]] = NONE;
			len[I] = cnt;
		}
	}
	uint32_t pos = 0;
	for (size_t I = 0; I < nc; I++) {
		uint32_t from = rs[I];
		rs[I] = pos;
		memmove(ccol + pos, ccol + from, len[I] * sizeof *ccol);
		memmove(cval + pos, cval + from, len[I] * sizeof *cval);
		pos += len[I];
	}
	rs[nc] = pos;
	c->nnz = pos;
	c->row_start = rs, c->col = ccol, c->val = cval;
}

/* Dense LDL^T of the coarsest matrix; pivots below 1e-10 of the diagonal are null. */
static void dense_factor(struct amg *a, const struct level *L)
{
	size_t n = L->n;
	double *A = a->dense, *w = a->dwork;
	memset(A, 0, n * n * sizeof *A);
	for (size_t i = 0; i < n; i++)
		for (uint32_t k = L->row_start[i]; k < L->row_start[i + 1]; k++)
			A[i * n + L->col[k]] += L->val[k];
	for (size_t k = 0; k < n; k++) {
		double *Lk = A + k * n, d = Lk[k];
		for (size_t j = 0; j < k; j++)
			w[j] = Lk[j] * a->dinv[j];
		for (size_t j = 0; j < k; j++)
			d -= Lk[j] * w[j];
		int null = !(d > 1e-10 * Lk[k]);
		a->dinv[k] = null ? 0.0 : d;
		for (size_t i = k + 1; i < n; i++) {
			double *Li = A + i * n, t = Li[k];
			for (size_t j = 0; j < k; j++)
				t -= Li[j] * w[j];
			Li[k] = null ? 0.0 : t / d;
		}
	}
}

static void dense_solve(const struct amg *a, size_t n, const double *b, double *x)
{
	const double *A = a->dense;
	for (size_t i = 0; i < n; i++) {
		double t = b[i];
		for (size_t j = 0; j < i; j++)
			t -= A[i * n + j] * x[j];
		x[i] = t;
	}
	for (size_t i = 0; i < n; i++)
		x[i] = a->dinv[i] > 0.0 ? x[i] / a->dinv[i] : 0.0;
	for (size_t k = n; k-- > 0;)
		for (size_t j = 0; j < k; j++)
			x[j] -= A[k * n + j] * x[k];
}

enum mps_status amg_setup(struct amg *a, size_t n, const uint32_t *row_start, const uint32_t *col,
			  const double *val)
{
	if (n > a->cap_rows || row_start[n] > a->cap_nnz)
		return MPS_ERR_CAPACITY;
	struct level *f = &a->lev[0];
	f->n = n, f->nnz = row_start[n];
	f->row_start = row_start, f->col = col, f->val = val;
	size_t used = 0;
	int l = 0;
	for (;; l++) {
		f = &a->lev[l];
		if (!set_diag(f) && l == 0)
			return MPS_ERR_NUMERICAL;
		if (f->n <= COARSE_ROWS || l + 1 == MAX_LEVELS)
			break;
		struct level *c = &a->lev[l + 1];
		size_t nc = aggregate(a, f);
		if (nc == 0 || nc > f->n / 2 || nc > c->cap || used + f->nnz > a->pool_cap)
			break;
		c->n = nc;
		members(f, nc);
		galerkin(a, f, c, a->pool_col + used, a->pool_val + used);
		used += c->nnz;
	}
	a->nlev = l + 1;
	f = &a->lev[l];
	a->direct = f->n <= DENSE_MAX;
	if (a->direct)
		dense_factor(a, f);
	return MPS_OK;
}

static void residual(const struct level *L, const double *b, const double *x, double *r)
{
	size_t n = L->n;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < n; i++) {
		double t = b[i];
		for (uint32_t k = L->row_start[i]; k < L->row_start[i + 1]; k++)
			t -= L->val[k] * x[L->col[k]];
		r[i] = t;
	}
}

static void smooth(const struct level *L, const double *b, double *x, int backward)
{
	size_t n = L->n, nblk = (n + GS_BLOCK - 1) / GS_BLOCK;
	double *old = L->old;
	memcpy(old, x, n * sizeof *x);
#pragma omp parallel for schedule(static)
	for (size_t blk = 0; blk < nblk; blk++) {
		size_t lo = blk * GS_BLOCK, hi = lo + GS_BLOCK < n ? lo + GS_BLOCK : n;
		for (size_t q = lo; q < hi; q++) {
			size_t i = backward ? hi - 1 - (q - lo) : q;
			double t = b[i];
			for (uint32_t k = L->row_start[i]; k < L->row_start[i + 1]; k++) {
				uint32_t j = L->col[k];
				t -= L->val[k] * (j >= lo && j < hi ? x[j] : old[j]);
			}
			x[i] += t * L->inv_diag[i];
		}
	}
}

static void cycle(struct amg *a, int l)
{
	struct level *L = &a->lev[l];
	size_t n = L->n;
	if (l == a->nlev - 1) {
		if (a->direct) {
			dense_solve(a, n, L->b, L->x);
			return;
		}
		memset(L->x, 0, n * sizeof *L->x);
		for (int s = 0; s < a->coarse_sweeps; s++)
			smooth(L, L->b, L->x, 0);
		for (int s = 0; s < a->coarse_sweeps; s++)
			smooth(L, L->b, L->x, 1);
		return;
	}
	memset(L->x, 0, n * sizeof *L->x);
	for (int s = 0; s < a->nu; s++)
		smooth(L, L->b, L->x, 0);
	residual(L, L->b, L->x, L->r);
	struct level *C = &a->lev[l + 1];
	size_t nc = C->n;
#pragma omp parallel for schedule(static)
	for (size_t I = 0; I < nc; I++) {
		double t = 0.0;
		for (uint32_t m = L->member_start[I]; m < L->member_start[I + 1]; m++)
			t += L->r[L->member[m]];
		C->own_b[I] = t;
	}
	C->b = C->own_b;
	cycle(a, l + 1);
	if (a->gamma == 2 && l + 1 < a->nlev - 1) {
		memcpy(C->y, C->x, nc * sizeof *C->y);
		residual(C, C->b, C->x, C->r);
		memcpy(C->own_b, C->r, nc * sizeof *C->r);
		cycle(a, l + 1);
		for (size_t I = 0; I < nc; I++)
			C->x[I] += C->y[I];
	}
	double alpha = a->alpha;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < n; i++)
		if (L->agg[i] != NONE)
			L->x[i] += alpha * C->x[L->agg[i]];
	for (int s = 0; s < a->nu; s++)
		smooth(L, L->b, L->x, 1);
}

void amg_apply(struct amg *a, const double *r, double *z)
{
	struct level *L = &a->lev[0];
	double *own_x = L->x;
	L->b = r, L->x = z;
	cycle(a, 0);
	L->x = own_x;
}

void amg_get_info(const struct amg *a, struct amg_info *info)
{
	memset(info, 0, sizeof *info);
	info->levels = a->nlev;
	double rows = 0, nnz = 0;
	for (int l = 0; l < a->nlev; l++) {
		if (l < 16)
			info->rows[l] = a->lev[l].n, info->nnz[l] = a->lev[l].nnz;
		rows += (double)a->lev[l].n, nnz += (double)a->lev[l].nnz;
	}
	info->grid_complexity = rows / (double)a->lev[0].n;
	info->operator_complexity = nnz / (double)a->lev[0].nnz;
	info->coarse_direct = a->direct;
}
