/* amg.c - aggregation AMG preconditioner for the PPE (docs/method.md 3.3), C11 + OpenMP.
 *
 * Method (plain aggregation AMG, a W-cycle with over-correction):
 *
 *  1. Strength. j is a strong neighbour of i when -a_ij >= theta sqrt(m_i m_j), where
 *     m_i = max_{k != i} (-a_ik). Measuring against the row maxima (as in classical AMG,
 *     Stueben 2001, "A review of algebraic multigrid") rather than against the diagonal makes the test independent of
 *     the stencil width: with re = 2.1 or 3.1 l0 the nearest lattice neighbours carry 16 % or
 *     10 % of a_ii, so a diagonal-relative threshold would tie theta to re. theta = 0.45 keeps
 *     the 8 nearest neighbours of a perturbed lattice at re = 3.1, the 4 nearest and some
 *     diagonal ones at re = 2.1.
 *  2. Aggregation, the greedy three-pass algorithm of Vanek, Mandel & Brezina 1996 (Computing
 *     56, "Algebraic multigrid by smoothed aggregation ..."), without the smoothing of P: (1) each node whose strong neighbourhood is still free becomes a root
 *     and takes that neighbourhood; (2) every remaining node joins the pass-1 aggregate it is
 *     most strongly connected to; (3) what is left forms aggregates from its free strong
 *     neighbours, or joins its largest neighbour's aggregate. Rows with no off-diagonal entry
 *     (or a vanishing diagonal) stay out of every aggregate and are left to the smoother.
 *     Aggregates have about 9 nodes on the fine level and 6 further down.
 *  3. Prolongation P = piecewise constant (P_iI = 1 if i is in aggregate I), restriction P^T,
 *     Galerkin A_c = P^T A P: (A_c)_IJ is the sum of a_ij over i in I, j in J. One pass over
 *     A; A_c is again a weakly diagonally dominant M-matrix with at most nnz(A) entries, and
 *     the constant vector stays in the null space of an all-Neumann problem.
 *  4. Plain aggregation prolongs smooth errors with too little energy, so a V-cycle degrades
 *     with the number of levels (here 50-80 CG iterations). Two standard remedies, both
 *     linear and symmetric, fix that: the coarse correction is over-corrected by alpha = 1.8
 *     (Braess 1995, Computing 55) and the cycle is a W-cycle (two coarse iterations per level;
 *     Notay's AGMG, ETNA 37 (2010), uses its Krylov-accelerated form, the K-cycle, which would
 *     make the preconditioner nonlinear). Coarse levels shrink 6-9x and hold 4-10 % of the
 *     fine nnz, so visiting level l 2^l times adds only 10-25 % to the cost of a cycle.
 *  5. Smoother: one sweep of block Gauss-Seidel before (forward) and after (backward) the
 *     coarse correction. Blocks are fixed runs of GS_BLOCK rows, independent of the thread
 *     count: inside a block the sweep uses the newest values, across blocks the values from
 *     before the sweep (hybrid Gauss-Seidel with a fixed partition), so results are identical
 *     for any number of threads; the threads take the blocks in turn (blk mod threads), so
 *     that a level of a few blocks (35,000 fine rows on the zoned square cylinder: four
 *     whole blocks and a part) does not leave one thread with three and the other with one
 *     and a part. The pre-sweep starts from zero and skips the zero terms.
 *     The fine level's smoother and restriction read the matrix values rounded to float (a
 *     copy made in amg_setup; sums in double): a third fewer bytes per entry in the cycle's
 *     three fine passes, which bound its speed at D/dx >= 15. The cycle is then the exact one
 *     of the rounded matrix A~ (symmetric, as rounding is), with coarse levels built from A in
 *     double; |A~ - A| <= 6e-8 |A| entrywise leaves the argument below intact and the CG
 *     iteration counts unchanged (measured at D/dx = 15 and 25: 13.7 and 12.4 both ways).
 *     The PPE solve: 9 % faster at D/dx = 15 (developed wake), 16 % at 25 (from rest), best
 *     of two on a quiet machine (docs/benchmarks.md).
 *  6. Coarsest level (<= COARSE_ROWS rows): dense LDL^T. A pivot below 1e-10 of its
 *     diagonal is a null direction (the constant of an all-Neumann problem): its component is
 *     set to zero, which gives a symmetric positive semi-definite solve that is exact on the
 *     range. If coarsening stalls earlier, the coarsest level gets COARSE_SWEEPS symmetric
 *     sweeps instead.
 *
 * Why the result is a valid CG preconditioner: with symmetric smoothing the error operator of
 * a level is E = S^T (I - alpha P B_c P^T A) S, A-self-adjoint, and B_c is SPD by induction,
 * so x^T A E x <= |Sx|_A^2 < |x|_A^2: B = (I - E) A^{-1} is SPD for any alpha > 0. The W-cycle
 * composes B_c' = 2 B_c - B_c A_c B_c, which is SPD while eig(B_c A_c) < 2; the eigenvalues
 * of the level below are <= 1 (induction, exact at the coarsest), so those of B_c A_c are
 * <= 1 + (alpha - 1) |S|_A^2 <= alpha < 2.
 *
 * Measured (tests/test_amg.c: perturbed 2D lattices, Dirichlet in the last 4 columns, CG to a
 * relative residual of 1e-8 from zero, one thread, on a shared 2-core machine, so the times
 * are rough):
 *     N        re   AMG-PCG  Jacobi-PCG  IC(0)-PCG   setup     one apply   (1 SpMV)
 *     29,400   3.1    12        427        103       ~7 SpMV   ~3-4 SpMV   0.5-0.9 ms
 *     29,400   2.1    15        637        160      ~15 SpMV   ~6 SpMV     0.3 ms
 *     186,000  3.1    12       1079        253       ~7 SpMV   ~4-5 SpMV   3.7-6 ms
 *     186,000  2.1    16       1608        400      ~15 SpMV   ~6.5 SpMV   1.8-3 ms
 * The all-Neumann versions take 11-15 iterations. Setup: ~30 % row scan, ~25 % aggregation
 * (sequential), ~45 % Galerkin product (bound by the store-to-load chain of the sums).
 *
 * Memory: amg_create allocates everything: per level l, arrays for capacity_rows / 2^l rows
 * (a level that would not halve ends the hierarchy), about 110 bytes per fine row in all, and
 * one pool of capacity_nnz entries (12 bytes each) for all coarse matrices, and the float copy
 * of the fine values (4 bytes per entry). Coarse levels
 * take 4-14 % of the fine nnz here, but the pool must also hold the uncompacted rows of the
 * level being built, bounded by the nnz of its fine level. If the pool or MAX_LEVELS runs
 * out, the hierarchy ends there and its last level is smoothed instead of factored. */
#include "physics/amg.h"
#include "physics/csr.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#define MAX_LEVELS AMG_INFO_LEVELS
#define COARSE_ROWS 200   /* stop coarsening at or below this many rows */
#define DENSE_MAX 400     /* the coarsest level is factored directly up to this size */
#define COARSE_SWEEPS 20  /* otherwise it gets this many forward + backward sweeps */
#define GS_BLOCK 8192     /* rows per Gauss-Seidel block */
#define PAR_MIN 8192      /* rows below which a loop is not worth a parallel region */
#define NONE UINT32_MAX

static const double theta = 0.45; /* strength threshold, relative to the row maxima */
static const double alpha = 1.8;  /* over-correction of the coarse correction, < 2 */

struct level {
	size_t n, nnz, cap;             /* rows, entries, row capacity */
	const uint32_t *row_start, *col; /* the matrix (borrowed on level 0) */
	const double *val;
	const float *fval;              /* level 0: val rounded to float, what the cycle reads */
	uint32_t *own_row_start;        /* cap + 1: storage of a coarse level's row_start */
	double *inv_diag;               /* 1 / a_ii, 0 for a vanishing diagonal */
	uint32_t *seg;                  /* 3 cap: where each row's block segments start */
	uint32_t *agg;                  /* aggregate of each row (row of the next level), NONE */
	uint32_t *member_start, *member; /* rows of each aggregate, ascending (CSR) */
	const double *b;                /* right-hand side of the cycle on this level */
	double *x;                      /* its solution (level 0: the caller's z) */
	double *own_b, *save;           /* coarse levels: right-hand side, W-cycle storage */
	double *old;                    /* values before a sweep; scratch during setup */
};

struct amg {
	size_t cap_rows, cap_nnz;
	int nlev, direct, nthreads;
	struct level lev[MAX_LEVELS];
	uint32_t *pool_col; /* cap_nnz: all coarse matrices */
	double *pool_val;
	float *val0;        /* cap_nnz: the fine matrix in single precision */
	double *dense, *pivot, *work; /* DENSE_MAX^2 LDL^T factor, DENSE_MAX, DENSE_MAX */
	uint32_t *marker;             /* nthreads x marker_cap, NONE between uses */
	size_t marker_cap;
};

enum mps_status amg_create(size_t capacity_rows, size_t capacity_nnz, struct amg **out)
{
	struct amg *a = calloc(1, sizeof *a);
	if (!a)
		return MPS_ERR_SYSTEM;
	a->cap_rows = capacity_rows, a->cap_nnz = capacity_nnz;
	int ok = 1;
	size_t cap = capacity_rows ? capacity_rows : 1;
	for (int l = 0; l < MAX_LEVELS && ok; l++, cap = cap > 1 ? cap / 2 : 1) {
		struct level *L = &a->lev[l];
		L->cap = cap;
		ok = (L->own_row_start = calloc(cap + 1, sizeof(uint32_t))) &&
		     (L->inv_diag = calloc(cap, sizeof(double))) &&
		     (L->seg = calloc(3 * cap, sizeof(uint32_t))) &&
		     (L->agg = calloc(cap, sizeof(uint32_t))) &&
		     (L->member_start = calloc(cap / 2 + 2, sizeof(uint32_t))) &&
		     (L->member = calloc(cap, sizeof(uint32_t))) &&
		     (L->old = calloc(cap, sizeof(double))) &&
		     (l == 0 || ((L->x = calloc(cap, sizeof(double))) &&
				 (L->own_b = calloc(cap, sizeof(double))) &&
				 (L->save = calloc(cap, sizeof(double)))));
	}
	size_t pool = capacity_nnz ? capacity_nnz : 1;
#ifdef _OPENMP
	a->nthreads = omp_get_max_threads();
#else
	a->nthreads = 1;
#endif
	a->marker_cap = a->lev[1].cap;
	ok = ok && (a->pool_col = malloc(pool * sizeof(uint32_t))) &&
	     (a->pool_val = malloc(pool * sizeof(double))) &&
	     (a->val0 = malloc(pool * sizeof(float))) &&
	     (a->dense = malloc((size_t)DENSE_MAX * DENSE_MAX * sizeof(double))) &&
	     (a->pivot = malloc(DENSE_MAX * sizeof(double))) &&
	     (a->work = malloc(DENSE_MAX * sizeof(double))) &&
	     (a->marker = malloc((size_t)a->nthreads * a->marker_cap * sizeof(uint32_t)));
	if (!ok) {
		amg_destroy(&a);
		return MPS_ERR_SYSTEM;
	}
	memset(a->marker, 0xff, (size_t)a->nthreads * a->marker_cap * sizeof(uint32_t));
	a->nlev = 1, a->direct = 1; /* an empty matrix until the first setup: apply does nothing */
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
		free(L->own_row_start), free(L->inv_diag), free(L->seg), free(L->agg), free(L->member_start);
		free(L->member), free(L->x), free(L->own_b), free(L->old), free(L->save);
	}
	free(a->pool_col), free(a->pool_val), free(a->val0), free(a->dense), free(a->pivot);
	free(a->work);
	free(a->marker);
	free(a);
	*pa = NULL;
}

/* One pass over a level: inv_diag; seg (the entries of row i with columns in [lo, i) start at
 * seg[3i], those in [i, hi) at seg[3i + 1], those >= hi at seg[3i + 2], where [lo, hi) is the
 * Gauss-Seidel block of i); and in L->old the square root of the row's largest off-diagonal
 * magnitude m_i (for the strength test of aggregate(); 0 for a row without coupling). A
 * diagonal below 1e-12 of the largest one counts as zero (a coarse row that summed a whole
 * isolated, singular cluster to rounding noise). Returns MPS_ERR_INPUT for columns not
 * ascending, MPS_ERR_NUMERICAL for a negative or non-finite diagonal. */
static enum mps_status scan_rows(struct level *L)
{
	size_t n = L->n;
	const uint32_t *rs = L->row_start, *col = L->col;
	double dmax = 0.0;
	int unsorted = 0, bad = 0;
#pragma omp parallel for if (n > PAR_MIN) schedule(static) reduction(max : dmax) \
	reduction(| : unsorted, bad)
	for (size_t i = 0; i < n; i++) {
		uint32_t lo = (uint32_t)(i / GS_BLOCK * GS_BLOCK), hi = lo + GS_BLOCK, ii = (uint32_t)i;
		uint32_t k0 = rs[i], e = rs[i + 1], c_lo = 0, c_i = 0, c_hi = 0;
		/* branch-free counts instead of searches; two maxima shorten the dependency chain;
		 * the diagonal is > 0, so -a_ii is never the maximum */
		double d = 0.0, m = 0.0, m2 = 0.0;
		int64_t prev = -1;
		for (uint32_t k = k0; k < e; k++) {
			c_i += col[k] < ii;
			unsorted |= (int64_t)col[k] <= prev;
			prev = col[k];
		}
		c_hi = e - k0;
		if (k0 < e && col[k0] < lo) /* rows near the ends of the block */
			for (uint32_t k = k0; k < e; k++)
				c_lo += col[k] < lo;
		if (k0 < e && col[e - 1] >= hi)
			for (c_hi = 0; c_hi < e - k0 && col[k0 + c_hi] < hi;)
				c_hi++;
		uint32_t k = k0;
		for (; k + 1 < e; k += 2) {
			m = -L->val[k] > m ? -L->val[k] : m;
			m2 = -L->val[k + 1] > m2 ? -L->val[k + 1] : m2;
		}
		m = k < e && -L->val[k] > m ? -L->val[k] : m;
		m = m2 > m ? m2 : m;
		if (k0 + c_i < e && col[k0 + c_i] == ii)
			d = L->val[k0 + c_i];
		L->seg[3 * i] = k0 + c_lo, L->seg[3 * i + 1] = k0 + c_i, L->seg[3 * i + 2] = k0 + c_hi;
		bad |= !(d >= 0.0 && isfinite(d));
		L->inv_diag[i] = d;
		L->old[i] = m;
		dmax = d > dmax ? d : dmax;
	}
	double tiny = 1e-12 * dmax;
#pragma omp parallel for if (n > PAR_MIN) schedule(static)
	for (size_t i = 0; i < n; i++) {
		int live = L->inv_diag[i] > tiny;
		L->inv_diag[i] = live ? 1.0 / L->inv_diag[i] : 0.0;
		L->old[i] = live ? sqrt(L->old[i]) : 0.0;
	}
	return unsorted ? MPS_ERR_INPUT : bad ? MPS_ERR_NUMERICAL : MPS_OK;
}

/* Greedy aggregation of level f (step 2 of the header); sequential, so deterministic.
 * Returns the number of aggregates. Reads sqrt(m_i) from f->old (scan_rows), uses f->member
 * as scratch. */
static size_t aggregate(struct level *f)
{
	size_t n = f->n, nc = 0;
	const uint32_t *rs = f->row_start, *col = f->col;
	const double *val = f->val;
	uint32_t *agg = f->agg, *target = f->member;
	double *s = f->old;
	for (size_t i = 0; i < n; i++)
		agg[i] = NONE;
#define STRONG(i, k) (col[k] != (i) && -val[k] >= theta * s[i] * s[col[k]] && s[col[k]] > 0.0)
	for (size_t i = 0; i < n; i++) { /* pass 1: roots with a free strong neighbourhood */
		if (s[i] <= 0.0 || agg[i] != NONE)
			continue;
		int nbrs = 0, free_nbhd = 1;
		for (uint32_t k = rs[i]; k < rs[i + 1] && free_nbhd; k++)
			if (STRONG(i, k))
				nbrs++, free_nbhd = agg[col[k]] == NONE;
		if (!nbrs || !free_nbhd)
			continue;
		agg[i] = (uint32_t)nc;
		for (uint32_t k = rs[i]; k < rs[i + 1]; k++)
			if (STRONG(i, k))
				agg[col[k]] = (uint32_t)nc;
		nc++;
	}
	for (size_t i = 0; i < n; i++) { /* pass 2: join the most strongly connected aggregate */
		target[i] = NONE;
		if (s[i] <= 0.0 || agg[i] != NONE)
			continue;
		double best = 0.0;
		for (uint32_t k = rs[i]; k < rs[i + 1]; k++)
			if (agg[col[k]] != NONE && STRONG(i, k) && -val[k] > best)
				best = -val[k], target[i] = agg[col[k]];
	}
	for (size_t i = 0; i < n; i++)
		if (target[i] != NONE)
			agg[i] = target[i];
	for (size_t i = 0; i < n; i++) { /* pass 3: the rest */
		if (s[i] <= 0.0 || agg[i] != NONE)
			continue;
		int nbrs = 0;
		for (uint32_t k = rs[i]; k < rs[i + 1]; k++)
			if (agg[col[k]] == NONE && STRONG(i, k))
				agg[col[k]] = (uint32_t)nc, nbrs++;
		if (nbrs) {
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

/* member_start/member: the rows of each of the nc aggregates, ascending (counting sort). */
static void list_members(struct level *f, size_t nc)
{
	uint32_t *ms = f->member_start;
	memset(ms, 0, (nc + 1) * sizeof *ms);
	for (size_t i = 0; i < f->n; i++)
		if (f->agg[i] != NONE)
			ms[f->agg[i] + 1]++;
	for (size_t I = 0; I < nc; I++)
		ms[I + 1] += ms[I];
	for (size_t i = 0; i < f->n; i++) /* ms[I] advances to ms[I + 1] ... */
		if (f->agg[i] != NONE)
			f->member[ms[f->agg[i]]++] = (uint32_t)i;
	for (size_t I = nc; I > 0; I--) /* ... and is shifted back */
		ms[I] = ms[I - 1];
	ms[0] = 0;
}

/* A_c = P^T A P into ccol/cval (room for nnz(A) entries). Coarse row I gathers the rows of its
 * members, accumulating a_ij at the slot of agg[j] (a per-thread marker array finds it), in a
 * fixed order; then each row is sorted by column and the rows are compacted. */
static void galerkin(struct amg *a, const struct level *f, struct level *c, uint32_t *ccol,
		     double *cval)
{
	size_t nc = c->n;
	uint32_t *rs = c->own_row_start, *len = c->member; /* c->member: scratch until c aggregates */
	const uint32_t *ms = f->member_start, *mem = f->member;
	rs[0] = 0;
	for (size_t I = 0; I < nc; I++) {
		uint32_t bound = 0;
		for (uint32_t m = ms[I]; m < ms[I + 1]; m++)
			bound += f->row_start[mem[m] + 1] - f->row_start[mem[m]];
		rs[I + 1] = rs[I] + bound;
	}
#ifdef _OPENMP
	int nt = omp_get_max_threads() < a->nthreads ? omp_get_max_threads() : a->nthreads;
#endif
#pragma omp parallel if (nc > PAR_MIN / 8) num_threads(nt)
	{
#ifdef _OPENMP
		uint32_t *marker = a->marker + (size_t)omp_get_thread_num() * a->marker_cap;
#else
		uint32_t *marker = a->marker;
#endif
#pragma omp for schedule(static)
		for (size_t I = 0; I < nc; I++) {
			uint32_t *rc = ccol + rs[I], cnt = 0;
			double *rv = cval + rs[I];
			for (uint32_t m = ms[I]; m < ms[I + 1]; m++) {
				uint32_t i = mem[m];
				for (uint32_t k = f->row_start[i]; k < f->row_start[i + 1]; k++) {
					uint32_t J = f->agg[f->col[k]];
					if (J == NONE)
						continue;
					if (marker[J] == NONE)
						marker[J] = cnt, rc[cnt] = J, rv[cnt++] = f->val[k];
					else
						rv[marker[J]] += f->val[k];
				}
			}
			for (uint32_t q = 0; q < cnt; q++)
				marker[rc[q]] = NONE;
			for (uint32_t q = 1; q < cnt; q++) { /* insertion sort: rows are short */
				uint32_t J = rc[q], p = q;
				double v = rv[q];
				for (; p > 0 && rc[p - 1] > J; p--)
					rc[p] = rc[p - 1], rv[p] = rv[p - 1];
				rc[p] = J, rv[p] = v;
			}
			len[I] = cnt;
		}
	}
	uint32_t pos = 0;
	for (size_t I = 0; I < nc; I++) { /* compaction: destinations never pass sources */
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

/* Dense LDL^T (unit lower L below the diagonal of a->dense, D in a->pivot) of the coarsest
 * level; a pivot d_k <= 1e-10 a_kk is a null direction: d_k = 0 and column k of L is 0. */
static void dense_factor(struct amg *a, const struct level *L)
{
	size_t n = L->n;
	double *A = a->dense, *w = a->work, *d = a->pivot;
	memset(A, 0, n * n * sizeof *A);
	for (size_t i = 0; i < n; i++)
		for (uint32_t k = L->row_start[i]; k < L->row_start[i + 1]; k++)
			A[i * n + L->col[k]] += L->val[k];
	for (size_t k = 0; k < n; k++) {
		double *Ak = A + k * n, dk = Ak[k];
		for (size_t j = 0; j < k; j++)
			w[j] = Ak[j] * d[j], dk -= Ak[j] * w[j];
		int null = !(dk > 1e-10 * Ak[k]);
		d[k] = null ? 0.0 : dk;
		for (size_t i = k + 1; i < n; i++) {
			double *Ai = A + i * n, t = Ai[k];
			for (size_t j = 0; j < k; j++)
				t -= Ai[j] * w[j];
			Ai[k] = null ? 0.0 : t / dk;
		}
	}
}

/* x = L^{-T} D^+ L^{-1} b */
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
		x[i] = a->pivot[i] > 0.0 ? x[i] / a->pivot[i] : 0.0;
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
	/* the cycle reads the fine matrix in single precision: a third less memory traffic in
	 * its three fine-level passes; the hierarchy is built from the double values */
	f->fval = a->val0;
	size_t nnz = row_start[n];
#pragma omp parallel for if (nnz > PAR_MIN) schedule(static)
	for (size_t k = 0; k < nnz; k++)
		a->val0[k] = (float)val[k];
	enum mps_status st = scan_rows(f);
	if (st != MPS_OK)
		return st;
	size_t used = 0; /* pool entries taken by the coarse levels built so far */
	int l = 0;
	for (; l + 1 < MAX_LEVELS && f->n > COARSE_ROWS; l++, f++) {
		struct level *c = f + 1;
		size_t nc = aggregate(f);
		if (nc == 0 || nc > f->n / 2 || used + f->nnz > a->cap_nnz)
			break;
		c->n = nc;
		list_members(f, nc);
		galerkin(a, f, c, a->pool_col + used, a->pool_val + used);
		used += c->nnz;
		(void)scan_rows(c); /* sums of a valid fine matrix: a negative diagonal is rounding */
	}
	a->nlev = l + 1;
	a->direct = f->n <= DENSE_MAX;
	if (a->direct)
		dense_factor(a, f);
	return MPS_OK;
}

/* One block Gauss-Seidel sweep on x (step 5 of the header). Inside the block of row i the
 * sweep reads x (for the rows not yet visited in this sweep x still equals old), outside it
 * the values from before the sweep. */
static void smooth(const struct level *L, const double *b, double *x, int backward)
{
	size_t n = L->n, nblk = (n + GS_BLOCK - 1) / GS_BLOCK;
	const uint32_t *rs = L->row_start, *col = L->col;
	const double *val = L->val;
	const float *fv = L->fval;
	double *old = L->old;
	memcpy(old, x, n * sizeof *x);
#pragma omp parallel for if (n > PAR_MIN) schedule(static, 1) /* whole blocks in turn */
	for (size_t blk = 0; blk < nblk; blk++) {
		size_t lo = blk * GS_BLOCK, hi = lo + GS_BLOCK < n ? lo + GS_BLOCK : n;
		for (size_t q = lo; q < hi; q++) {
			size_t i = backward ? hi - 1 - (q - lo) : q;
			const uint32_t *seg = L->seg + 3 * i;
			double t = fv ? b[i] - csr_dot_f(fv, col, old, rs[i], seg[0]) -
					       csr_dot_f(fv, col, x, seg[0], seg[2]) -
					       csr_dot_f(fv, col, old, seg[2], rs[i + 1])
				      : b[i] - csr_dot(val, col, old, rs[i], seg[0]) -
					       csr_dot(val, col, x, seg[0], seg[2]) -
					       csr_dot(val, col, old, seg[2], rs[i + 1]);
			x[i] += t * L->inv_diag[i];
		}
	}
}

/* The forward sweep from x = 0: only the rows of the block already visited contribute. */
static void smooth_from_zero(const struct level *L, const double *b, double *x)
{
	size_t n = L->n, nblk = (n + GS_BLOCK - 1) / GS_BLOCK;
	const uint32_t *col = L->col;
	const double *val = L->val;
#pragma omp parallel for if (n > PAR_MIN) schedule(static, 1) /* whole blocks in turn */
	for (size_t blk = 0; blk < nblk; blk++) {
		size_t lo = blk * GS_BLOCK, hi = lo + GS_BLOCK < n ? lo + GS_BLOCK : n;
		for (size_t i = lo; i < hi; i++) {
			uint32_t k0 = L->seg[3 * i], k1 = L->seg[3 * i + 1];
			double t = b[i] - (L->fval ? csr_dot_f(L->fval, col, x, k0, k1)
						   : csr_dot(val, col, x, k0, k1));
			x[i] = t * L->inv_diag[i];
		}
	}
}

/* c->own_b = P^T (b - A x): the residual of each aggregate's rows, summed in member order. */
static void restrict_residual(const struct level *L, const double *b, const double *x,
			      struct level *c)
{
	size_t nc = c->n;
#pragma omp parallel for if (L->n > PAR_MIN) schedule(static)
	for (size_t I = 0; I < nc; I++) {
		double sum = 0.0;
		for (uint32_t m = L->member_start[I]; m < L->member_start[I + 1]; m++) {
			uint32_t i = L->member[m];
			uint32_t k0 = L->row_start[i], k1 = L->row_start[i + 1];
			sum += b[i] - (L->fval ? csr_dot_f(L->fval, L->col, x, k0, k1)
					       : csr_dot(L->val, L->col, x, k0, k1));
		}
		c->own_b[I] = sum;
	}
	c->b = c->own_b;
}

/* c->own_b -= A_c c->x (in place: row I reads only its own entry of own_b). */
static void residual_in_place(struct level *c)
{
	size_t n = c->n;
#pragma omp parallel for if (n > PAR_MIN) schedule(static)
	for (size_t I = 0; I < n; I++) {
		c->own_b[I] -= csr_dot(c->val, c->col, c->x, c->row_start[I], c->row_start[I + 1]);
	}
}

/* L->x = B_l L->b, the cycle on level l from a zero initial guess. */
static void cycle(struct amg *a, int l)
{
	struct level *L = &a->lev[l], *c = L + 1;
	size_t n = L->n;
	if (l == a->nlev - 1) {
		if (a->direct) {
			dense_solve(a, n, L->b, L->x);
			return;
		}
		smooth_from_zero(L, L->b, L->x);
		for (int s = 1; s < COARSE_SWEEPS; s++)
			smooth(L, L->b, L->x, 0);
		for (int s = 0; s < COARSE_SWEEPS; s++)
			smooth(L, L->b, L->x, 1);
		return;
	}
	smooth_from_zero(L, L->b, L->x);
	restrict_residual(L, L->b, L->x, c);
	cycle(a, l + 1);
	if (l + 2 < a->nlev || !a->direct) { /* W-cycle: a second coarse iteration */
		memcpy(c->save, c->x, c->n * sizeof *c->x);
		residual_in_place(c);
		cycle(a, l + 1);
		for (size_t I = 0; I < c->n; I++)
			c->x[I] += c->save[I];
	}
#pragma omp parallel for if (n > PAR_MIN) schedule(static)
	for (size_t i = 0; i < n; i++)
		if (L->agg[i] != NONE)
			L->x[i] += alpha * c->x[L->agg[i]];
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
	double rows = 0.0, nnz = 0.0;
	for (int l = 0; l < a->nlev; l++) {
		info->rows[l] = a->lev[l].n, info->nnz[l] = a->lev[l].nnz;
		rows += (double)a->lev[l].n, nnz += (double)a->lev[l].nnz;
	}
	info->grid_complexity = a->lev[0].n ? rows / (double)a->lev[0].n : 1.0;
	info->operator_complexity = a->lev[0].nnz ? nnz / (double)a->lev[0].nnz : 1.0;
	info->coarse_direct = a->direct;
}
