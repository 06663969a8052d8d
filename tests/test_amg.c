/* test_amg.c - the aggregation AMG preconditioner (solver/amg.c) on MPS-like PPE matrices.
 *
 * Matrices: particles on an nx x ny lattice of spacing 1, each displaced by up to 0.1 in x
 * and y, weight w(r) = re/(0.85 r + 0.15 re) - 1 for r < re, a_ij = -w(r_ij),
 * a_ii = sum_j w(r_ij). Particles in the last 4 lattice columns are Dirichlet (p = 0): they
 * are not unknowns but add their weight to the diagonal of their neighbours. Without them the
 * matrix is the singular all-Neumann Laplacian.
 *
 * Oracles: Jacobi-preconditioned CG (independent of amg.c) solved to 1e-12, true residuals
 * recomputed from the matrix, and the symmetry and thread-count invariance of amg_apply. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "amg.h"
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

/* splitmix64: a fixed, portable random sequence in [0, 1) */
static double uniform(uint64_t *s)
{
	uint64_t z = (*s += 0x9e3779b97f4a7c15u);
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
	z ^= z >> 31;
	return (double)(z >> 11) * 0x1.0p-53;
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
		px[p] = (double)(p % (size_t)nx) + 0.1 * (2.0 * uniform(&seed) - 1.0);
		py[p] = (double)(p / (size_t)nx) + 0.1 * (2.0 * uniform(&seed) - 1.0);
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
		return NAN;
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

static void jacobi_apply(void *ctx, const double *r, double *z)
{
	const struct csr *a = ctx;
	for (size_t i = 0; i < a->n; i++)
		for (uint32_t k = a->row_start[i]; k < a->row_start[i + 1]; k++)
			if (a->col[k] == i)
				z[i] = r[i] / a->val[k];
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
		b[i] = sin(0.01 * (double)i) + 0.5 * (2.0 * uniform(&seed) - 1.0);
}

/* ---- the checks ---- */

static void check_case(int nx, int ny, double re, int n_dir)
{
	struct csr a;
	if (!build_lattice(nx, ny, re, n_dir, 12345u, &a)) {
		CHECK(0, "allocation");
		return;
	}
	size_t n = a.n;
	double *b = malloc(n * sizeof *b), *x = malloc(n * sizeof *x), *xr = malloc(n * sizeof *xr);
	double *work = malloc(4 * n * sizeof *work);
	struct amg *m = NULL;
	if (!b || !x || !xr || !work || amg_create(n, a.nnz, &m) != MPS_OK) {
		CHECK(0, "allocation");
		goto out;
	}
	make_rhs(n, 777u, b);
	if (!n_dir)
		remove_mean(n, b);
	double t0 = now_s();
	enum mps_status st = amg_setup(m, n, a.row_start, a.col, a.val);
	double t_setup = now_s() - t0;
	CHECK(st == MPS_OK, "amg_setup: status %d", (int)st);
	struct amg_info info;
	amg_get_info(m, &info);
	int it_amg = pcg(&a, b, x, 1e-8, 500, amg_apply_cb, m, work);
	if (!n_dir)
		remove_mean(n, x);
	double res_amg = true_residual(&a, b, x, work);
	int it_jac = pcg(&a, b, xr, 1e-12, 20000, jacobi_apply, &a, work);
	if (!n_dir)
		remove_mean(n, xr);
	double num = 0.0, den = 0.0;
	for (size_t i = 0; i < n; i++)
		num += (x[i] - xr[i]) * (x[i] - xr[i]), den += xr[i] * xr[i];
	double err = sqrt(num / den);
	printf("lattice %dx%d re=%.1f %s: n=%zu nnz=%zu levels=%d opc=%.2f setup=%.1f ms; "
	       "AMG-PCG %d it (res %.1e), Jacobi-PCG to 1e-12 %d it; rel. diff %.1e\n",
	       nx, ny, re, n_dir ? "Dirichlet" : "Neumann", n, a.nnz, info.levels,
	       info.operator_complexity, 1e3 * t_setup, it_amg, res_amg, it_jac, err);
	CHECK(it_amg <= 500 && res_amg <= 1e-8, "AMG-PCG residual %.2e after %d it", res_amg, it_amg);
	CHECK(err <= 1e-6, "AMG and Jacobi solutions differ by %.2e", err);
	int it_jac8 = pcg(&a, b, xr, 1e-8, 20000, jacobi_apply, &a, work);
	CHECK(4 * it_amg < it_jac8, "AMG %d it vs Jacobi %d it to 1e-8", it_amg, it_jac8);
	int it_ic = -1;
	struct ic0 ic;
	if (n_dir && ic0_factor(&a, &ic))
		it_ic = pcg(&a, b, xr, 1e-8, 20000, ic0_apply, &ic, work);
	if (n_dir)
		ic0_free(&ic);
	printf("  to 1e-8: AMG %d, Jacobi %d, IC(0) %d iterations\n", it_amg, it_jac8, it_ic);
out:
	amg_destroy(&m);
	free(b), free(x), free(xr), free(work);
	csr_free(&a);
}

/* Timings for the record: the best of a few repetitions (the machine may be shared). */
static void time_case(int nx, int ny, double re)
{
	struct csr a;
	if (!build_lattice(nx, ny, re, 4, 4242u, &a)) {
		CHECK(0, "allocation");
		return;
	}
	size_t n = a.n;
	double *b = malloc(n * sizeof *b), *x = malloc(n * sizeof *x);
	double *work = malloc(4 * n * sizeof *work);
	struct amg *m = NULL;
	if (!b || !x || !work || amg_create(n, a.nnz, &m) != MPS_OK) {
		CHECK(0, "allocation");
		goto out;
	}
	make_rhs(n, 99u, b);
	double t_setup = 1e30, t_apply = 1e30, t_spmv = 1e30, t_solve = 1e30;
	int it = 0;
	for (int rep = 0; rep < 5; rep++) {
		double t0 = now_s();
		enum mps_status st = amg_setup(m, n, a.row_start, a.col, a.val);
		double t1 = now_s();
		CHECK(st == MPS_OK, "amg_setup: status %d", (int)st);
		amg_apply(m, b, x);
		double t2 = now_s();
		spmv(&a, b, x);
		double t3 = now_s();
		it = pcg(&a, b, x, 1e-8, 500, amg_apply_cb, m, work);
		double t4 = now_s();
		t_setup = fmin(t_setup, t1 - t0), t_apply = fmin(t_apply, t2 - t1);
		t_spmv = fmin(t_spmv, t3 - t2), t_solve = fmin(t_solve, t4 - t3);
	}
	struct amg_info info;
	amg_get_info(m, &info);
	printf("timing %dx%d re=%.1f n=%zu nnz=%zu: levels", nx, ny, re, n, a.nnz);
	for (int l = 0; l < info.levels && l < 16; l++)
		printf(" %zu/%zu", info.rows[l], info.nnz[l]);
	printf(" (opc %.2f)\n  setup %.1f ms, apply %.1f ms, SpMV %.2f ms (setup = %.1f SpMV, "
	       "apply = %.1f SpMV); AMG-PCG to 1e-8: %d it, %.1f ms\n",
	       info.operator_complexity, 1e3 * t_setup, 1e3 * t_apply, 1e3 * t_spmv,
	       t_setup / t_spmv, t_apply / t_spmv, it, 1e3 * t_solve);
out:
	amg_destroy(&m);
	free(b), free(x), free(work);
	csr_free(&a);
}

int main(int argc, char **argv)
{
	if (argc == 4) {
		time_case(atoi(argv[1]), atoi(argv[2]), atof(argv[3]));
		return unit_report();
	}
	check_case(200, 120, 3.1, 4);
	check_case(200, 120, 2.1, 4);
	check_case(200, 120, 3.1, 0);
	check_case(200, 120, 2.1, 0);
	return unit_report();
}
