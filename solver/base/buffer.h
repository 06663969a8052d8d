/* buffer.h - a block kept between steps and grown a quarter beyond the need: one helper for
 * the per-step scratch (FGMRES's vectors, the mixed rows' stencils, the packed neighbour
 * lists). A block allocated and freed each step can come fresh from the kernel each step:
 * 9,900 page faults a step on the square's wake (docs/benchmarks.md). */
#ifndef MPS_BUFFER_H
#define MPS_BUFFER_H

#include <stddef.h>
#include <stdlib.h>

/* At least `need` bytes in *mem (*len its size in bytes): grown to need + need / 4, at most
 * `most` bytes unless need is more (most = 0: no bound). 0 when out of memory (*mem, *len
 * untouched). */
static inline int buffer_reserve(void **mem, size_t *len, size_t need, size_t most)
{
	if (need <= *len)
		return 1;
	size_t want = need + need / 4;
	if (most && want > most)
		want = most > need ? most : need;
	void *grown = realloc(*mem, want);
	if (!grown)
		return 0;
	*mem = grown, *len = want;
	return 1;
}

#endif
