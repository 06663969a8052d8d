/* particles.h - structure-of-arrays particle storage with a fixed-capacity pool.
 *
 * Every particle has a permanent id (0 .. capacity-1, never reused for another particle
 * while it lives; a ghost recycled by the inflow keeps its slot and id). Array positions
 * change (particles_permute, the periodic cell-order reorder of sim_step, moves all arrays
 * together): whatever keeps a slot across steps must find it again by id (means.c does).
 * Ghosts (MPS_GHOST) take part in no sum. */
#ifndef MPS_PARTICLES_H
#define MPS_PARTICLES_H

#include <stddef.h>
#include <stdint.h>
#include "base/status.h"

enum mps_type {
	MPS_FLUID = 0,  /* F  */
	MPS_WALL1 = 1,  /* W1: first wall layer, on the geometric boundary, PPE unknown */
	MPS_DUMMY = 2,  /* WD: outer wall layers, pressure extrapolated */
	MPS_GHOST = 3,  /* G : parked, inactive */
};

/* What a wall particle belongs to (its boundary condition). */
enum mps_wall_kind {
	MPS_WALL_NONE = 0,   /* fluid and ghosts */
	MPS_WALL_SIDE = 1,   /* lower or upper side wall */
	MPS_WALL_PISTON = 2, /* moving inflow piston */
	MPS_WALL_BODY = 3,   /* immersed body (square cylinder, later issue) */
};

struct particles {
	size_t capacity; /* fixed at creation; running out is MPS_ERR_CAPACITY */
	size_t count;    /* slots in use, 0 .. count-1 (ghosts included) */
	double *x, *y;   /* position (m) */
	double *u, *v;   /* velocity (m/s) */
	double *p;       /* pressure (Pa) */
	double *n;       /* particle number density (dimensionless, kernel sum) */
	double *nx, *ny; /* wall outward normal of the boundary line, for W1/WD (unit) */
	double *depth;   /* distance behind the wall line for WD, 0 for W1 (m) */
	double *l;       /* m: the particle's spacing, its level's dx (volume l^2 per unit span;
			    docs/method.md 10); dx everywhere in a uniform case */
	int64_t *id;     /* permanent id */
	uint8_t *type;   /* enum mps_type */
	uint8_t *wall;   /* enum mps_wall_kind */
	uint8_t *out;    /* 1 if fluid in the outlet Dirichlet band */
};

enum mps_status particles_create(size_t capacity, struct particles **out) MPS_MUST_CHECK;
void particles_destroy(struct particles **p);

/* Append one particle; MPS_ERR_CAPACITY when full. *index receives its slot. */
enum mps_status particles_add(struct particles *p, double x, double y, enum mps_type type,
			      enum mps_wall_kind wall, size_t *index) MPS_MUST_CHECK;

/* Permute slots 0 .. count-1: new slot k takes old slot perm[k] (perm a permutation of
 * 0 .. count-1). buf: scratch of count * 8 bytes. */
void particles_permute(struct particles *p, const uint32_t *perm, void *buf);

/* Count particles of one type. */
size_t particles_count_type(const struct particles *p, enum mps_type type);

#endif
