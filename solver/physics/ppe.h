/* ppe.h - the pressure Poisson equation: assembly and solve (docs/method.md Steps 5-7).
 *
 * The paper's mixed-source PPE (eq. 4), multiplied by -1 to make it symmetric positive
 * definite. For each unknown i, with a_ij = coef W(r_ij; re_l), coef = 2d/(lambda_l n0_l):
 *     sum_{j unknown} a_ij (P_i - P_j) + sum_{j Dirichlet} a_ij (P_i - P_out) + eps_i P_i = b_i
 * Dummy (WD) and ghost neighbours add nothing (Neumann mirror inside row i). The source b_i
 * is given by the caller. Other pair weights (struct ppe_matrix, docs/method.md 6.7): W/r^2
 * (div_grad) or Khayyer-Gotoh's W'' - W'/r (higher_order), both positive, so the matrix
 * keeps the properties below; or the product of the step's divergence and gradient
 * (projection.h), symmetrised here. Without any Dirichlet neighbour and eps_rel = 0 the system is
 * singular (all-Neumann, e.g. a periodic box): the right-hand side is projected onto the
 * range (mean removed) and the solution is returned with zero mean.
 *
 * This is the only file that includes SuiteSparse headers. */
#ifndef MPS_PPE_H
#define MPS_PPE_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include "base/report.h"
#include "case/config.h"
#include "physics/kernel.h"
#include "physics/neighbours.h"
#include "physics/particles.h"
#include "base/status.h"

enum ppe_role { PPE_NONE = 0, PPE_UNKNOWN = 1, PPE_DIRICHLET = 2 };

struct ppe_stats {
	size_t unknowns, nnz;
	int iterations;
	int inner_iterations; /* ppe_correct: its preconditioner's V-cycles or CG iterations */
	double residual;   /* final ||b - A x|| / ||b|| (0 when b = 0) */
	int converged;
	int singular;      /* 1 when the all-Neumann projection was used */
	double assemble_s, solve_s; /* wall seconds */
};

/* The assembled system in CSR form (columns ascending, diagonal included). */
struct ppe_csr {
	size_t n, nnz;
	uint32_t *row_start; /* n + 1 */
	uint32_t *col;       /* nnz */
	double *val;         /* nnz */
	double *b;           /* n */
	uint32_t *particle;  /* n: particle slot of each unknown */
};

/* The matrix of a solve: the pair weight's form, radius and normalisation, and for the
 * projection form the step's operators (projection.h). */
struct ppe_matrix {
	enum mps_ppe_laplacian form;
	double re;         /* m: the pair radius (re_l; re_g for div_grad and projection) */
	double coef;       /* the normalisation: a_ij = coef w(r_ij) (standard: 2d/(lambda n0)) */
	int div_corrected, grad_corrected, frozen_band; /* projection: the step's operators */
	/* Particles of several sizes (multires.h; standard form only): NULL for one size. With
	 * them a_ij = coef vol_i vol_j W(r_ij; (re_i + re_j)/2), symmetric and positive, so the
	 * matrix keeps the properties above; `re` is then the loop's reach, the largest radius.
	 * vol_i = V_i / V_ref; the caller scales the source by the same row factor. */
	const double *re_at;  /* m, per slot */
	const double *vol_at; /* dimensionless, per slot */
};

/* The pair weight a_ij where sizes differ (re_at set), for a pair with r_ij^2 = r2 within its
 * radius (re_i + re_j)/2; 0 beyond it. The assembly's entry, and what a caller's defect
 * must subtract to match the assembled rows (sim_sizes.c). */
static inline double ppe_pair_weight(const struct ppe_matrix *m, size_t i, uint32_t j, double r2)
{
	const double re = 0.5 * (m->re_at[i] + m->re_at[j]);
	if (r2 >= re * re)
		return 0.0;
	return m->coef * m->vol_at[i] * m->vol_at[j] * kernel_w(sqrt(r2), re) *
	       (m->re_at[i] * m->re_at[j] / (re * re));
}

struct ppe;

/* form: the matrix form the solves will use (the projection form reserves its workspace:
 * rows of up to 4 (max_per + 1) entries). */
enum mps_status ppe_create(size_t capacity, size_t max_per, enum mps_ppe_solver solver,
			   double tol, int max_iter, enum mps_ppe_laplacian form,
			   struct ppe **out) MPS_MUST_CHECK;
void ppe_destroy(struct ppe **ppe);

/* Assemble from role[] (enum ppe_role per particle) and source[] (b_i per particle, Pa/m^2),
 * then solve, warm-started from pressure[] (Pa). On return pressure[] holds the solution at
 * unknowns and p_out at Dirichlet particles; other slots are untouched. A solve that misses
 * the tolerance returns MPS_OK with stats->converged = 0 (the caller decides). A failure
 * is reported in rep with its own cause: MPS_ERR_SYSTEM out of memory, MPS_ERR_NUMERICAL
 * matrix not positive definite (or another CHOLMOD failure, its status named),
 * MPS_ERR_CAPACITY a projection row or matrix beyond the reserved room (clustering). */
enum mps_status ppe_solve(struct ppe *ppe, const struct particles *p, const struct neighbours *nb,
			  const struct ppe_matrix *m, const uint8_t *role, const double *source,
			  double p_out, double eps_rel, double *pressure, struct ppe_stats *stats,
			  struct report *rep) MPS_MUST_CHECK;

/* CHOLMOD's bookkeeping since ppe_create: solves, how many reused the symbolic analysis of
 * the previous one (same pattern), and the wall seconds of analysis and numeric
 * factorisation. Zero for the CG solvers. */
struct ppe_direct_counts {
	long solves, symbolic_reused;
	double analyze_s, factorize_s;
};
void ppe_get_direct_counts(const struct ppe *ppe, struct ppe_direct_counts *out);

/* Set the relative residual of later CG solves (ppe_create's tol); returns the previous
 * one. */
double ppe_tolerance(struct ppe *ppe, double tol);

/* The system of the last ppe_solve (for tests and diagnostics). */
const struct ppe_csr *ppe_system(const struct ppe *ppe);

/* Solve the last assembled system again with another method, from x (in/out, length n,
 * in unknown order). For tests: CG against CHOLMOD. */
enum mps_status ppe_resolve(struct ppe *ppe, enum mps_ppe_solver method, double *x,
			    struct ppe_stats *stats, struct report *rep) MPS_MUST_CHECK;

/* Where the symmetric matrix A is not consistent (particles of several sizes meeting,
 * docs/method.md 10.3), the caller's consistent operator K' = A - D, D its defect (zero
 * but in a few rows): apply(ctx, x, d) writes d_i = (A x - K' x)_i at every slot from x
 * at every slot (xp, dp: the caller's scratch of the pool's size). */
struct ppe_defect {
	void (*apply)(void *ctx, const double *x, double *d);
	void *ctx;
	double *xp, *dp;
};

/* After ppe_solve: solve K' x = b (the assembled right-hand side; Dirichlet rows at p_out)
 * from the pressure in (ppe_solve's solution) by flexible GMRES, at most max_outer
 * iterations, each preconditioned with the symmetric matrix (its preconditioner reused):
 * one AMG V-cycle, or with another solver a loose CG solve, to tol of |b|. stats: the outer
 * iterations, the preconditioner's (V-cycles or CG iterations) summed, the consistent
 * system's residual; converged within 10 tol. */
enum mps_status ppe_correct(struct ppe *ppe, const struct particles *p, const uint8_t *role,
			    double p_out, const struct ppe_defect *defect, int max_outer, double tol,
			    double *pressure, struct ppe_stats *stats,
			    struct report *rep) MPS_MUST_CHECK;

#endif
