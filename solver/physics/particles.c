/* particles.c - fixed-capacity structure-of-arrays particle pool (see particles.h). */
#include "physics/particles.h"

#include <stdlib.h>
#include <string.h>

enum mps_status particles_create(size_t capacity, struct particles **out)
{
	struct particles *p = calloc(1, sizeof *p);
	if (!p)
		return MPS_ERR_SYSTEM;
	p->capacity = capacity;
	double **reals[] = {&p->x, &p->y, &p->u, &p->v, &p->p, &p->n, &p->nx, &p->ny, &p->depth,
			    &p->l};
	for (size_t k = 0; k < sizeof reals / sizeof reals[0]; k++)
		*reals[k] = calloc(capacity ? capacity : 1, sizeof(double));
	p->id = calloc(capacity ? capacity : 1, sizeof(int64_t));
	p->type = calloc(capacity ? capacity : 1, 1);
	p->wall = calloc(capacity ? capacity : 1, 1);
	p->out = calloc(capacity ? capacity : 1, 1);
	int ok = p->id && p->type && p->wall && p->out;
	for (size_t k = 0; k < sizeof reals / sizeof reals[0]; k++)
		ok = ok && *reals[k];
	if (!ok) {
		particles_destroy(&p);
		return MPS_ERR_SYSTEM;
	}
	*out = p;
	return MPS_OK;
}

void particles_destroy(struct particles **pp)
{
	if (!pp || !*pp)
		return;
	struct particles *p = *pp;
	free(p->x), free(p->y), free(p->u), free(p->v), free(p->p), free(p->n);
	free(p->nx), free(p->ny), free(p->depth), free(p->l);
	free(p->id), free(p->type), free(p->wall), free(p->out);
	free(p);
	*pp = NULL;
}

enum mps_status particles_add(struct particles *p, double x, double y, enum mps_type type,
			      enum mps_wall_kind wall, size_t *index)
{
	if (p->count >= p->capacity)
		return MPS_ERR_CAPACITY;
	size_t i = p->count++;
	p->x[i] = x, p->y[i] = y;
	p->u[i] = p->v[i] = p->p[i] = p->n[i] = 0.0;
	p->nx[i] = p->ny[i] = p->depth[i] = p->l[i] = 0.0;
	p->id[i] = (int64_t)i;
	p->type[i] = (uint8_t)type;
	p->wall[i] = (uint8_t)wall;
	p->out[i] = 0;
	if (index)
		*index = i;
	return MPS_OK;
}

#define PERMUTE(arr, T)                                         \
	do {                                                    \
		T *t_ = buf;                                    \
		for (size_t k = 0; k < n; k++)                  \
			t_[k] = (arr)[perm[k]];                 \
		memcpy((arr), t_, n * sizeof(T));               \
	} while (0)

void particles_permute(struct particles *p, const uint32_t *perm, void *buf)
{
	size_t n = p->count;
	double *reals[] = {p->x, p->y, p->u, p->v, p->p, p->n, p->nx, p->ny, p->depth, p->l};
	uint8_t *bytes[] = {p->type, p->wall, p->out};
	for (size_t a = 0; a < sizeof reals / sizeof reals[0]; a++)
		PERMUTE(reals[a], double);
	for (size_t a = 0; a < sizeof bytes / sizeof bytes[0]; a++)
		PERMUTE(bytes[a], uint8_t);
	PERMUTE(p->id, int64_t);
}
#undef PERMUTE

size_t particles_count_type(const struct particles *p, enum mps_type type)
{
	size_t c = 0;
	for (size_t i = 0; i < p->count; i++)
		c += p->type[i] == type;
	return c;
}
