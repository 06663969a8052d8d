/* test_amg.c - the aggregation AMG preconditioner (solver/amg.c) on MPS-like PPE matrices.
 *
 * Matrices: particles on an nx x ny lattice of spacing 1, each displaced by up to 0.1 in x
 * and y, weight w(r) = re/(0.85 r + 0.15 re) - 1 for r < re, a_ij = -w(r_ij),
 * a_ii = sum_j w(r_ij). Particles in the last 4 lattice columns are Dirichlet (p = 0): they
 * are not unknowns but add their weight to the diagonal of their neighbours. Without them the
 * matrix is the singular all-Neumann Laplacian.
 *
 * Checks, against oracles independent of amg.c: AMG-preconditioned CG reaches a true relative
 * residual of 1e-8 and agrees with Jacobi-PCG solved to 1e-12, in under a quarter of Jacobi's
 * iterations (re = 3.1 and 2.1, Dirichlet and all-Neumann); amg_apply is symmetric and
 * positive definite; setup, apply and a whole solve give the same bits with 1 and 2 threads and
 * after a setup with another matrix; a one-level matrix is solved exactly (dense LDL^T); bad
 * input gives the documented statuses. Then timings for the record (N = 29,400 and 186,000).
 * IC(0)-PCG iterations are printed for comparison.
 *
 *   test_amg              the checks and timings
 *   test_amg nx ny re     timings for one lattice, with Jacobi- and IC(0)-PCG solve times */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "physics/amg.h"
#include "test_support.h"
#include "unit.h"

struct csr {
	size_t n, nnz;
	uint32_t *row_start, *col;
	double *val;
};

static double now_s(void)
{
	struct timespec t;
	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double weight(double r, double re)
{
	return r < re ? re / (0.85 * r + 0.15 * re) - 1.0 : 0.0;
}

static void csr_free(struct csr *a)
{
	free(a->row_start), free(a->col), free(a->val);
	memset(a, 0, sizeof *a);
}

/* The lattice matrix described in the header; n_dir Dirichlet columns (0: all-Neumann).
 * Unknown (ix, iy) is row iy * (nx - n_dir) + ix, so columns come out ascending. */
static int build_lattice(int nx, int ny, double re, int n_dir, uint64_t seed, struct csr *a)
{
	int nxu = nx - n_dir, w = (int)re + 1;
	size_t np = (size_t)nx * (size_t)ny, n = (size_t)nxu * (size_t)ny;
	size_t max_nnz = n * (size_t)(2 * w + 1) * (size_t)(2 * w + 1);
	double *px = malloc(np * sizeof *px), *py = malloc(np * sizeof *py);
	a->n = n;
	a->row_start = malloc((n + 1) * sizeof *a->row_start);
	a->col = malloc(max_nnz * sizeof *a->col);
	a->val = malloc(max_nnz * sizeof *a->val);
	if (!px || !py || !a->row_start || !a->col || !a->val) {
		free(px), free(py), csr_free(a);
		return 0;
	}
	for (size_t p = 0; p < np; p++) {
		px[p] = (double)(p % (size_t)nx) + 0.1 * (2.0 * test_uniform01(&seed) - 1.0);
		py[p] = (double)(p / (size_t)nx) + 0.1 * (2.0 * test_uniform01(&seed) - 1.0);
	}
	size_t k = 0;
	for (int iy = 0; iy < ny; iy++)
		for (int ix = 0; ix < nxu; ix++) {
			size_t i = (size_t)iy * (size_t)nxu + (size_t)ix, p = (size_t)iy * (size_t)nx + (size_t)ix;
			a->row_start[i] = (uint32_t)k;
			size_t kdiag = 0;
			double diag = 0.0;
			for (int jy = iy - w; jy <= iy + w; jy++)
				for (int jx = ix - w; jx <= ix + w; jx++) {
					if (jy < 0 || jy >= ny || jx < 0 || jx >= nx)
						continue;
					if (jx == ix && jy == iy) {
						kdiag = k;
						a->col[k] = (uint32_t)i, a->val[k++] = 0.0;
						continue;
					}
					size_t q = (size_t)jy * (size_t)nx + (size_t)jx;
					double wij = weight(hypot(px[q] - px[p], py[q] - py[p]), re);
					if (wij <= 0.0)
						continue;
					diag += wij;
					if (jx < nxu)
						a->col[k] = (uint32_t)((size_t)jy * (size_t)nxu + (size_t)jx), a->val[k++] = -wij;
				}
			a->val[kdiag] = diag;
		}
	a->row_start[n] = (uint32_t)k;
	a->nnz = k;
	free(px), free(py);
	return 1;
}

static void spmv(const struct csr *a, const double *x, double *y)
{
	size_t n = a->n;
#pragma omp parallel for schedule(static)
	for (size_t i = 0; i < n; i++) {
		double t = 0.0;
		for (uint32_t k = a->row_start[i]; k < a->row_start[i + 1]; k++)
			t += a->val[k] * x[a->col[k]];
		y[i] = t;
	}
}

/* Dot product summed over fixed chunks in a fixed order: independent of the thread count. */
#define CHUNK 4096
static double dot(size_t n, const double *x, const double *y)
{
	size_t nch = (n + CHUNK - 1) / CHUNK;
	double part[4096], s = 0.0;
	if (nch > 4096)
		return (double)NAN;
#pragma omp parallel for schedule(static)
	for (size_t c = 0; c < nch; c++) {
		double t = 0.0;
		for (size_t i = c * CHUNK; i < n && i < (c + 1) * CHUNK; i++)
			t += x[i] * y[i];
		part[c] = t;
	}
	for (size_t c = 0; c < nch; c++)
		s += part[c];
	return s;
}

/* ---- preconditioners ---- */
typedef void (*precond_fn)(void *ctx, const double *r, double *z);

struct jacobi {
	size_t n;
	double *inv_diag;
};

static int jacobi_init(const struct csr *a, struct jacobi *j)
{
	j->n = a->n;
	if (!(j->inv_diag = malloc(a->n * sizeof *j->inv_diag)))
		return 0;
	for (size_t i = 0; i < a->n; i++)
		for (uint32_t k = a->row_start[i]; k < a->row_start[i + 1]; k++)
			if (a->col[k] == i)
				j->inv_diag[i] = 1.0 / a->val[k];
	return 1;
}

static void jacobi_apply(void *ctx, const double *r, double *z)
{
	const struct jacobi *j = ctx;
	for (size_t i = 0; i < j->n; i++)
		z[i] = r[i] * j->inv_diag[i];
}

static void amg_apply_cb(void *ctx, const double *r, double *z)
{
	amg_apply(ctx, r, z);
}

/* IC(0): L with the lower pattern of A (diagonal last in each row), for the record. */
struct ic0 {
	size_t n;
	uint32_t *rs, *col;
	double *val;
};

static int ic0_factor(const struct csr *a, struct ic0 *f)
{
	size_t n = a->n, k = 0;
	f->n = n;
	f->rs = malloc((n + 1) * sizeof *f->rs);
	f->col = malloc(a->nnz * sizeof *f->col);
	f->val = malloc(a->nnz * sizeof *f->val);
	if (!f->rs || !f->col || !f->val)
		return 0;
	for (size_t i = 0; i < n; i++) {
		f->rs[i] = (uint32_t)k;
		for (uint32_t q = a->row_start[i]; q < a->row_start[i + 1] && a->col[q] <= i; q++)
			f->col[k] = a->col[q], f->val[k++] = a->val[q];
	}
	f->rs[n] = (uint32_t)k;
	for (size_t i = 0; i < n; i++) {
		for (uint32_t q = f->rs[i]; q < f->rs[i + 1]; q++) {
			uint32_t j = f->col[q];
			double t = f->val[q];
			/* t -= sum over m < j of L_im L_jm: merge rows i and j */
			uint32_t u = f->rs[i], v = f->rs[j];
			while (u < q && v < f->rs[j + 1] - 1) {
				if (f->col[u] == f->col[v])
					t -= f->val[u++] * f->val[v++];
				else if (f->col[u] < f->col[v])
					u++;
				else
					v++;
			}
			f->val[q] = j == i ? sqrt(t) : t / f->val[f->rs[j + 1] - 1];
		}
	}
	return 1;
}

static void ic0_apply(void *ctx, const double *r, double *z)
{
	const struct ic0 *f = ctx;
	for (size_t i = 0; i < f->n; i++) {
		double t = r[i];
		uint32_t d = f->rs[i + 1] - 1;
		for (uint32_t q = f->rs[i]; q < d; q++)
			t -= f->val[q] * z[f->col[q]];
		z[i] = t / f->val[d];
	}
	for (size_t i = f->n; i-- > 0;) {
		uint32_t d = f->rs[i + 1] - 1;
		z[i] /= f->val[d];
		for (uint32_t q = f->rs[i]; q < d; q++)
			z[f->col[q]] -= f->val[q] * z[i];
	}
}

static void ic0_free(struct ic0 *f)
{
	free(f->rs), free(f->col), free(f->val);
	memset(f, 0, sizeof *f);
}

/* Preconditioned CG from x = 0 to ||b - A x|| <= tol ||b||; returns the iteration count
 * (max_it + 1 when it did not converge). work: 4 n doubles. */
static int pcg(const struct csr *a, const double *b, double *x, double tol, int max_it,
	       precond_fn prec, void *ctx, double *work)
{
	size_t n = a->n;
	double *r = work, *z = work + n, *p = work + 2 * n, *q = work + 3 * n;
	memset(x, 0, n * sizeof *x);
	memcpy(r, b, n * sizeof *r);
	double bnorm = sqrt(dot(n, b, b));
	if (bnorm == 0.0)
		return 0;
	prec(ctx, r, z);
	memcpy(p, z, n * sizeof *p);
	double rz = dot(n, r, z);
	for (int it = 1; it <= max_it; it++) {
		spmv(a, p, q);
		double alpha = rz / dot(n, p, q);
		for (size_t i = 0; i < n; i++)
			x[i] += alpha * p[i], r[i] -= alpha * q[i];
		if (sqrt(dot(n, r, r)) <= tol * bnorm)
			return it;
		prec(ctx, r, z);
		double rz_new = dot(n, r, z), beta = rz_new / rz;
		rz = rz_new;
		for (size_t i = 0; i < n; i++)
			p[i] = z[i] + beta * p[i];
	}
	return max_it + 1;
}

static double true_residual(const struct csr *a, const double *b, const double *x, double *tmp)
{
	spmv(a, x, tmp);
	for (size_t i = 0; i < a->n; i++)
		tmp[i] = b[i] - tmp[i];
	return sqrt(dot(a->n, tmp, tmp) / dot(a->n, b, b));
}

static void remove_mean(size_t n, double *x)
{
	double s = 0.0;
	for (size_t i = 0; i < n; i++)
		s += x[i];
	for (size_t i = 0; i < n; i++)
		x[i] -= s / (double)n;
}

/* A smooth source plus noise, the shape of a PPE right-hand side. */
static void make_rhs(size_t n, uint64_t seed, double *b)
{
	for (size_t i = 0; i < n; i++)
		b[i] = sin(0.01 * (double)i) + 0.5 * (2.0 * test_uniform01(&seed) - 1.0);
}

/* ---- the checks ---- */

struct problem {
	struct csr a;
	double *b, *x, *xr, *work; /* rhs, AMG-PCG solution, reference solution, 4 n */
	struct jacobi jac;
	struct amg *m;
};

static int problem_init(struct problem *p, int nx, int ny, double re, int n_dir, size_t cap_rows,
			size_t cap_nnz)
{
	memset(p, 0, sizeof *p);
	if (!build_lattice(nx, ny, re, n_dir, 12345u, &p->a))
		return 0;
	size_t n = p->a.n;
	p->b = malloc(n * sizeof *p->b), p->x = malloc(n * sizeof *p->x);
	p->xr = malloc(n * sizeof *p->xr), p->work = malloc(4 * n * sizeof *p->work);
	if (!p->b || !p->x || !p->xr || !p->work || !jacobi_init(&p->a, &p->jac))
		return 0;
	make_rhs(n, 777u, p->b);
	if (!n_dir) /* all-Neumann: the right-hand side must be in the range of A */
		remove_mean(n, p->b);
	return amg_create(cap_rows ? cap_rows : n, cap_nnz ? cap_nnz : p->a.nnz, &p->m) == MPS_OK;
}

static void problem_free(struct problem *p)
{
	amg_destroy(&p->m);
	free(p->b), free(p->x), free(p->xr), free(p->work), free(p->jac.inv_diag);
	csr_free(&p->a);
}

static double rel_diff(size_t n, const double *x, const double *ref)
{
	double num = 0.0, den = 0.0;
	for (size_t i = 0; i < n; i++)
		num += (x[i] - ref[i]) * (x[i] - ref[i]), den += ref[i] * ref[i];
	return sqrt(num / den);
}

/* (1), (2), (4): AMG-PCG against Jacobi-PCG. Tolerances: AMG-PCG must reach the requested
 * relative residual 1e-8 (recomputed from the matrix, not CG's recursive residual); the
 * reference is solved to 1e-12, and the two solutions must agree to 1e-6 (with condition
 * numbers near 1e5 a 1e-8 residual allows that much error, since the residual left by CG is
 * mostly oscillatory, observed differences are near 1e-9). Singular cases compare zero-mean
 * solutions. */
static void check_solve(int nx, int ny, double re, int n_dir)
{
	struct problem p;
	if (!problem_init(&p, nx, ny, re, n_dir, 0, 0)) {
		CHECK(0, "allocation");
		problem_free(&p);
		return;
	}
	size_t n = p.a.n;
	enum mps_status st = amg_setup(p.m, n, p.a.row_start, p.a.col, p.a.val);
	CHECK(st == MPS_OK, "amg_setup: status %d", (int)st);
	struct amg_info info;
	amg_get_info(p.m, &info);
	int it_amg = pcg(&p.a, p.b, p.x, 1e-8, 500, amg_apply_cb, p.m, p.work);
	if (!n_dir)
		remove_mean(n, p.x);
	double res = true_residual(&p.a, p.b, p.x, p.work);
	(void)pcg(&p.a, p.b, p.xr, 1e-12, 20000, jacobi_apply, &p.jac, p.work);
	if (!n_dir)
		remove_mean(n, p.xr);
	double diff = rel_diff(n, p.x, p.xr);
	int it_jac = pcg(&p.a, p.b, p.xr, 1e-8, 20000, jacobi_apply, &p.jac, p.work);
	int it_ic = -1;
	struct ic0 ic = {0};
	if (n_dir && ic0_factor(&p.a, &ic)) /* IC(0) for the record (not for a singular A) */
		it_ic = pcg(&p.a, p.b, p.xr, 1e-8, 20000, ic0_apply, &ic, p.work);
	ic0_free(&ic);
	printf("%dx%d re=%.1f %s: n=%zu nnz=%zu, %d levels (opc %.2f); CG iterations to 1e-8: "
	       "AMG %d (true residual %.1e), Jacobi %d, IC(0) %d; AMG vs Jacobi(1e-12) %.1e\n",
	       nx, ny, re, n_dir ? "Dirichlet" : "all-Neumann", n, p.a.nnz, info.levels,
	       info.operator_complexity, it_amg, res, it_jac, it_ic, diff);
	CHECK(it_amg <= 500 && res <= 1e-8, "AMG-PCG residual %.2e after %d it", res, it_amg);
	CHECK(diff <= 1e-6, "AMG and Jacobi solutions differ by %.2e", diff);
	CHECK(4 * it_amg < it_jac, "AMG %d it vs Jacobi %d it", it_amg, it_jac);
	problem_free(&p);
}

/* (3): x.(M^{-1} y) = y.(M^{-1} x) to 1e-10 relative (the V-cycle is symmetric by
 * construction; only rounding separates the two), and x.(M^{-1} x) > 0. */
static void check_symmetry(double re, int n_dir)
{
	struct problem p;
	if (!problem_init(&p, 200, 120, re, n_dir, 0, 0)) {
		CHECK(0, "allocation");
		problem_free(&p);
		return;
	}
	size_t n = p.a.n;
	double *x = p.work, *y = p.work + n, *mx = p.work + 2 * n, *my = p.work + 3 * n;
	CHECK(amg_setup(p.m, n, p.a.row_start, p.a.col, p.a.val) == MPS_OK, "amg_setup");
	uint64_t seed = 31u;
	double worst = 0.0, min_xmx = HUGE_VAL;
	for (int t = 0; t < 3; t++) {
		for (size_t i = 0; i < n; i++)
			x[i] = 2.0 * test_uniform01(&seed) - 1.0, y[i] = 2.0 * test_uniform01(&seed) - 1.0;
		amg_apply(p.m, x, mx);
		amg_apply(p.m, y, my);
		double xmy = dot(n, x, my), ymx = dot(n, y, mx);
		worst = fmax(worst, fabs(xmy - ymx) / fabs(xmy));
		min_xmx = fmin(min_xmx, dot(n, x, mx) / dot(n, x, x));
	}
	printf("symmetry re=%.1f %s: max |x.My - y.Mx| / |x.My| = %.1e, min x.Mx / x.x = %.2e\n", re,
	       n_dir ? "Dirichlet" : "all-Neumann", worst, min_xmx);
	CHECK(worst <= 1e-10, "amg_apply not symmetric: %.2e", worst);
	CHECK(min_xmx > 0.0, "amg_apply not positive definite: %.2e", min_xmx);
	problem_free(&p);
}

/* (5): the same bits with 1 and 2 threads, for setup, apply and a whole AMG-PCG solve; and
 * for an object that was set up before with another matrix (no state leaks between setups). */
static void check_threads(void)
{
#ifdef _OPENMP
	struct problem p, q;
	int ok = problem_init(&p, 200, 120, 3.1, 4, 0, 0);
	ok = problem_init(&q, 200, 120, 2.1, 4, p.a.n, p.a.nnz) && ok;
	if (!ok) {
		CHECK(0, "allocation");
		problem_free(&p), problem_free(&q);
		return;
	}
	size_t n = p.a.n;
	double *z1 = malloc(n * sizeof *z1), *z2 = malloc(n * sizeof *z2), *x1 = malloc(n * sizeof *x1);
	int saved = omp_get_max_threads(), it[2] = {0, 0};
	for (int t = 1; t <= 2 && z1 && z2 && x1; t++) {
		omp_set_num_threads(t);
		double *z = t == 1 ? z1 : z2, *x = t == 1 ? x1 : p.x;
		struct amg *m = t == 1 ? p.m : q.m; /* q.m has first been set up with q's matrix */
		CHECK(amg_setup(q.m, q.a.n, q.a.row_start, q.a.col, q.a.val) == MPS_OK, "setup q");
		CHECK(amg_setup(m, n, p.a.row_start, p.a.col, p.a.val) == MPS_OK, "setup p");
		amg_apply(m, p.b, z);
		it[t - 1] = pcg(&p.a, p.b, x, 1e-8, 500, amg_apply_cb, m, p.work);
	}
	omp_set_num_threads(saved);
	CHECK(z1 && z2 && x1 && !memcmp(z1, z2, n * sizeof *z1), "apply differs with 1 and 2 threads");
	CHECK(z1 && z2 && x1 && !memcmp(x1, p.x, n * sizeof *x1) && it[0] == it[1],
	      "PCG differs with 1 and 2 threads (%d vs %d it)", it[0], it[1]);
	free(z1), free(z2), free(x1);
	problem_free(&p), problem_free(&q);
#else
	CHECK(1, "built without OpenMP");
#endif
}

/* A matrix small enough for one level: the preconditioner is the dense LDL^T solve, exact
 * (Dirichlet) or exact on the range (all-Neumann), so CG needs one iteration. And the error
 * statuses. */
static void check_small_and_errors(void)
{
	for (int n_dir = 0; n_dir <= 4; n_dir += 4) {
		struct problem p;
		if (!problem_init(&p, 14, 10, 3.1, n_dir, 0, 0)) {
			CHECK(0, "allocation");
			problem_free(&p);
			continue;
		}
		CHECK(amg_setup(p.m, p.a.n, p.a.row_start, p.a.col, p.a.val) == MPS_OK, "setup");
		struct amg_info info;
		amg_get_info(p.m, &info);
		int it = pcg(&p.a, p.b, p.x, 1e-10, 50, amg_apply_cb, p.m, p.work);
		CHECK(info.levels == 1 && info.coarse_direct && it == 1,
		      "n=%zu: %d levels, %d CG iterations", p.a.n, info.levels, it);
		size_t n = p.a.n;
		CHECK(amg_setup(p.m, n + 1, p.a.row_start, p.a.col, p.a.val) == MPS_ERR_CAPACITY,
		      "no capacity error");
		uint32_t k1 = p.a.row_start[1], tmp = p.a.col[k1]; /* row 1: columns 0, 1, 2, ... */
		p.a.col[k1] = p.a.col[k1 + 1], p.a.col[k1 + 1] = tmp;
		CHECK(amg_setup(p.m, n, p.a.row_start, p.a.col, p.a.val) == MPS_ERR_INPUT,
		      "unsorted columns not reported");
		p.a.col[k1 + 1] = p.a.col[k1], p.a.col[k1] = tmp;
		p.a.val[p.a.row_start[1] + 1] = -1.0; /* row 1: diagonal is its second entry */
		CHECK(p.a.col[p.a.row_start[1] + 1] == 1 &&
			      amg_setup(p.m, n, p.a.row_start, p.a.col, p.a.val) == MPS_ERR_NUMERICAL,
		      "negative diagonal not reported");
		struct amg *fresh = NULL; /* apply before any setup, and n = 0: nothing to do */
		CHECK(amg_create(10, 100, &fresh) == MPS_OK, "amg_create");
		if (fresh)
			amg_apply(fresh, p.b, p.x);
		amg_destroy(&fresh);
		CHECK(fresh == NULL, "amg_destroy sets NULL");
		amg_destroy(&fresh);
		uint32_t empty_start = 0;
		CHECK(amg_setup(p.m, 0, &empty_start, p.a.col, p.a.val) == MPS_OK, "empty matrix");
		amg_apply(p.m, p.b, p.x);
		problem_free(&p);
	}
}

/* Timings for the record: best of 3 (the machine may be shared). */
static void time_case(int nx, int ny, double re, int compare)
{
	struct problem p;
	if (!problem_init(&p, nx, ny, re, 4, 0, 0)) {
		CHECK(0, "allocation");
		problem_free(&p);
		return;
	}
	size_t n = p.a.n;
	double t_setup = HUGE_VAL, t_apply = HUGE_VAL, t_spmv = HUGE_VAL, t_solve = HUGE_VAL;
	int it = 0;
	for (int rep = 0; rep < 3; rep++) {
		double t0 = now_s();
		enum mps_status st = amg_setup(p.m, n, p.a.row_start, p.a.col, p.a.val);
		double t1 = now_s();
		CHECK(st == MPS_OK, "amg_setup: status %d", (int)st);
		amg_apply(p.m, p.b, p.x);
		double t2 = now_s();
		spmv(&p.a, p.b, p.x);
		double t3 = now_s();
		it = pcg(&p.a, p.b, p.x, 1e-8, 500, amg_apply_cb, p.m, p.work);
		double t4 = now_s();
		t_setup = fmin(t_setup, t1 - t0), t_apply = fmin(t_apply, t2 - t1);
		t_spmv = fmin(t_spmv, t3 - t2), t_solve = fmin(t_solve, t4 - t3);
	}
	struct amg_info info;
	amg_get_info(p.m, &info);
#ifdef _OPENMP
	int threads = omp_get_max_threads();
#else
	int threads = 1;
#endif
	printf("timing %dx%d re=%.1f n=%zu nnz=%zu, %d thread(s): rows/nnz per level", nx, ny, re, n,
	       p.a.nnz, threads);
	for (int l = 0; l < info.levels && l < AMG_INFO_LEVELS; l++)
		printf(" %zu/%zu", info.rows[l], info.nnz[l]);
	printf(" (opc %.2f)\n  setup %.1f ms = %.1f SpMV, apply %.1f ms = %.1f SpMV, SpMV %.2f ms; "
	       "AMG-PCG to 1e-8: %d it, %.0f ms\n",
	       info.operator_complexity, 1e3 * t_setup, t_setup / t_spmv, 1e3 * t_apply,
	       t_apply / t_spmv, 1e3 * t_spmv, it, 1e3 * t_solve);
	if (compare) {
		double t0 = now_s();
		int it_jac = pcg(&p.a, p.b, p.x, 1e-8, 20000, jacobi_apply, &p.jac, p.work);
		double t1 = now_s();
		struct ic0 ic = {0};
		int it_ic = ic0_factor(&p.a, &ic) ? pcg(&p.a, p.b, p.x, 1e-8, 20000, ic0_apply, &ic, p.work) : -1;
		double t2 = now_s();
		ic0_free(&ic);
		printf("  Jacobi-PCG %d it, %.0f ms; IC(0)-PCG (serial) %d it, %.0f ms incl. factor\n",
		       it_jac, 1e3 * (t1 - t0), it_ic, 1e3 * (t2 - t1));
	}
	problem_free(&p);
}

/* test_amg            the checks, then timings at N = 29,400 and 186,000
 * test_amg nx ny re   timings for one lattice, with Jacobi- and IC(0)-PCG for comparison */
int main(int argc, char **argv)
{
	if (argc == 4) {
		time_case(atoi(argv[1]), atoi(argv[2]), atof(argv[3]), 1);
		return unit_report();
	}
	check_solve(200, 120, 3.1, 4);
	check_solve(200, 120, 2.1, 4);
	check_solve(200, 120, 3.1, 0);
	check_solve(200, 120, 2.1, 0);
	check_symmetry(3.1, 4);
	check_symmetry(2.1, 0);
	check_threads();
	check_small_and_errors();
	time_case(200, 150, 3.1, 0);
	time_case(500, 375, 3.1, 0);
	time_case(200, 150, 2.1, 0);
	time_case(500, 375, 2.1, 0);
	return unit_report();
}
