/* debug.c - fault injection (see debug.h). */
#include "physics/debug.h"

void debug_inject(const struct config *cfg, struct particles *p, long step)
{
	if (cfg->inject_blowup_step > 0 && step == cfg->inject_blowup_step)
		for (size_t i = 0; i < p->count; i++)
			if (p->type[i] == MPS_FLUID && !p->out[i]) {
				p->u[i] = 1e6 * cfg->u;
				break;
			}
}
