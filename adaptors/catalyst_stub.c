/* catalyst_stub.c - the in-situ interface of catalyst.h in a build without ParaView
 * Catalyst (-DMPSFLOW_CATALYST=OFF): no pipeline can run, so asking for one is an input
 * error, reported before the run writes anything; with none the run goes on as usual. */
#include "catalyst.h"

#include <stdlib.h>

enum mps_status catalyst_create(const struct catalyst_spec *specs, size_t n,
				const char *out_dir, size_t capacity,
				const struct catalyst_case *info, struct catalyst **out,
				struct report *r)
{
	(void)out_dir, (void)capacity, (void)info;
	*out = NULL;
	if (n == 0)
		return MPS_OK;
	return report_fail(r, MPS_ERR_INPUT,
			   "mpsflow: %s: this build has no Catalyst (allowed: no --catalyst and no "
			   "[catalyst.NAME] section; rebuild with -DMPSFLOW_CATALYST=ON for "
			   "in-situ pipelines)", specs[0].origin ? specs[0].origin : specs[0].name);
}

enum mps_status catalyst_execute(struct catalyst *c, long step, double time,
				 const struct particles *p, int *failed, struct report *r)
{
	(void)c, (void)step, (void)time, (void)p, (void)r;
	*failed = 0;
	return MPS_OK;
}

int catalyst_due(const struct catalyst *c, long step)
{
	(void)c, (void)step;
	return 0;
}

void catalyst_finalize(struct catalyst *c) { (void)c; }

struct catalyst_cost catalyst_cost(const struct catalyst *c)
{
	(void)c;
	return (struct catalyst_cost){0};
}

void catalyst_pipeline_cost(const struct catalyst *c, size_t k, double *seconds,
			    double *first_s, long *calls)
{
	(void)c, (void)k;
	*seconds = *first_s = 0.0;
	*calls = 0;
}

void catalyst_destroy(struct catalyst **c)
{
	if (c)
		*c = NULL;
}
