/* amg.h - aggregation algebraic multigrid preconditioner for the PPE matrix (docs/method.md 3.3).
 *
 * For a symmetric M-matrix (positive diagonal, non-positive off-diagonals, weakly diagonally
 * dominant; may be singular with the constant null space) amg_apply is one W-cycle from zero,
 * a fixed symmetric positive definite operator M^{-1} ~ A^{-1}, valid as a CG preconditioner.
 * The method, its sources and its measured cost are described in amg.c.
 *
 * All memory is allocated by amg_create; amg_setup and amg_apply allocate nothing. Results do
 * not depend on the number of OpenMP threads (bit for bit). */
#ifndef MPS_AMG_H
#define MPS_AMG_H

#include <stddef.h>
#include <stdint.h>
#include "base/status.h"

struct amg; /* opaque */

/* Reserve a hierarchy for fine matrices of up to capacity_rows rows and capacity_nnz stored
 * entries. */
enum mps_status amg_create(size_t capacity_rows, size_t capacity_nnz, struct amg **out) MPS_MUST_CHECK;
void amg_destroy(struct amg **a);

/* Build the hierarchy for the CSR matrix row_start[n + 1], col[nnz] (ascending in each row,
 * diagonal included), val[nnz]. The arrays are borrowed: they must stay unchanged until the
 * next amg_setup. MPS_ERR_CAPACITY when n or nnz exceed the capacity, MPS_ERR_INPUT for
 * columns not strictly ascending in a row, MPS_ERR_NUMERICAL for a negative or non-finite
 * diagonal (a missing or zero diagonal makes the row inert: z_i gets no smoothing update). */
enum mps_status amg_setup(struct amg *a, size_t n, const uint32_t *row_start, const uint32_t *col,
			  const double *val) MPS_MUST_CHECK;

/* z = M^{-1} r (both of length n; they must not overlap). */
void amg_apply(struct amg *a, const double *r, double *z);

/* What the last amg_setup built (for logs and tests). */
#define AMG_INFO_LEVELS 16
struct amg_info {
	int levels;                                      /* including the fine level */
	size_t rows[AMG_INFO_LEVELS], nnz[AMG_INFO_LEVELS]; /* per level */
	double grid_complexity;     /* sum of rows / fine rows */
	double operator_complexity; /* sum of nnz / fine nnz */
	int coarse_direct;          /* 1: coarsest level solved by dense LDL^T, 0: by smoothing */
};
void amg_get_info(const struct amg *a, struct amg_info *info);

#endif
