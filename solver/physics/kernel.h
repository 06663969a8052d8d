/* kernel.h - the MPS weight function and its lattice constants.
 *
 * Zhang & Wan (2011) kernel, the paper's eq. (3):
 *     W(r; re) = re / (0.85 r + 0.15 re) - 1   for 0 <= r < re,   0 otherwise.
 * It is finite at r = 0 (W(0) = 1/0.15 - 1), unlike Koshizuka's re/r - 1.
 *
 * Reference constants, docs/method.md section 1, by summation over a perfect square lattice of
 * spacing l0 around a particle (the particle itself excluded):
 *     n0(re)     = sum_j W(|r_j|; re)                                  (paper eq. 5)
 *     lambda(re) = sum_j |r_j|^2 W(|r_j|; re) / sum_j W(|r_j|; re)     (paper eq. 9)
 * All functions are pure. */
#ifndef MPS_KERNEL_H
#define MPS_KERNEL_H

#include <math.h>

static inline double kernel_w(double r, double re)
{
	return r < re ? re / (0.85 * r + 0.15 * re) - 1.0 : 0.0;
}

/* The standard Koshizuka kernel re/r - 1, used only as a check of the lattice sums. */
static inline double kernel_w_standard(double r, double re)
{
	return r < re ? re / r - 1.0 : 0.0;
}

/* Lattice sums n0 and lambda for radius re (same unit as l0); lambda in l0's unit squared.
 * standard != 0 selects the Koshizuka kernel. The lattice spans |i|,|j| <= ceil(re/l0). */
static inline void kernel_lattice_constants(double re, double l0, int standard, double *n0,
					    double *lambda)
{
	int m = (int)ceil(re / l0) + 1;
	double sw = 0.0, sr2w = 0.0;
	for (int i = -m; i <= m; i++) {
		for (int j = -m; j <= m; j++) {
			if (i == 0 && j == 0)
				continue;
			double r = l0 * sqrt((double)(i * i + j * j));
			double w = standard ? kernel_w_standard(r, re) : kernel_w(r, re);
			sw += w;
			sr2w += r * r * w;
		}
	}
	*n0 = sw;
	*lambda = sw > 0.0 ? sr2w / sw : 0.0;
}

#endif
