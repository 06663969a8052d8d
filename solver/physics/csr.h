/* csr.h - the inner product of a CSR row segment with a vector, shared by the PPE's CG and
 * the AMG cycle (their hot loops).
 *
 * Two accumulators, even and odd entries, summed at the end: the sum's dependency chain is
 * half as long (the FP adds of one chain cannot overlap). Same instruction count (callgrind),
 * but the PPE solve took 12-16 % less wall time in three interleaved pairs from the developed
 * D/dx = 10 wake (docs/benchmarks.md). The order is fixed, so results are the same for any
 * thread count; they differ from a one-accumulator sum in the last bits. */
#ifndef MPS_CSR_H
#define MPS_CSR_H

#include <stdint.h>

static inline double csr_dot(const double *val, const uint32_t *col, const double *x, uint32_t k0,
			     uint32_t k1)
{
	double t0 = 0.0, t1 = 0.0;
	uint32_t k = k0;
	for (; k + 1 < k1; k += 2) {
		t0 += val[k] * x[col[k]];
		t1 += val[k + 1] * x[col[k + 1]];
	}
	if (k < k1)
		t0 += val[k] * x[col[k]];
	return t0 + t1;
}

/* The same with the values stored in single precision (the AMG cycle's fine level), summed
 * in double. */
static inline double csr_dot_f(const float *val, const uint32_t *col, const double *x,
			       uint32_t k0, uint32_t k1)
{
	double t0 = 0.0, t1 = 0.0;
	uint32_t k = k0;
	for (; k + 1 < k1; k += 2) {
		t0 += (double)val[k] * x[col[k]];
		t1 += (double)val[k + 1] * x[col[k + 1]];
	}
	if (k < k1)
		t0 += (double)val[k] * x[col[k]];
	return t0 + t1;
}

#endif
