/* remap.h - start a run from another run's state at a different resolution.
 *
 * A developed wake takes 60-100 D/U to grow from rest, most of a run at D/dx = 25. Its
 * periodic state does not depend on how it was reached, so a fine run may start from a
 * coarse run's checkpoint: the fine lattice of the case (sim_create, as from rest), at the
 * step nearest the checkpoint's time, with u, v and P interpolated from the checkpoint's
 * fluid particles (the run's own layout: with refined zones, its particles of every
 * level; the checkpoint is a uniform run's). The first pressure solve projects what the interpolation
 * left divergent; the adjustment that follows is a transient like any other, which the
 * averaging rule discards (docs/statistics.md).
 *
 * Interpolation (remap_fields): at each destination fluid particle x, a linear moving least
 * squares fit of the source fluid particles within `radius` with the weight W(r; radius)
 * (paper eq. 3):
 *     minimise sum_j W_j (f_j - a - b.(r_j - x))^2,   f(x) = a,
 * exact for fields linear in x and y. Where the 3 x 3 moment matrix is near singular (fewer
 * than 3 non-collinear source particles, or its reciprocal condition below 1e-6) the fit
 * falls back to the Shepard mean sum W_j f_j / sum W_j; where no source fluid particle lies
 * within radius, to the nearest one within 2 radius, else f = 0 (counted). */
#ifndef MPS_REMAP_H
#define MPS_REMAP_H

#include <stddef.h>
#include <stdio.h>
#include "base/report.h"
#include "physics/neighbours.h"
#include "physics/particles.h"
#include "physics/sim.h"

struct remap_counts {
	size_t linear, shepard, nearest, empty; /* destination fluid particles by method */
};

/* u, v, p of dst's fluid particles from src's fluid particles; nb must have been built on
 * src (neighbours_build), radius <= its cut-off. Other dst particles are left as they are.
 * MPS_ERR_SYSTEM (nothing written) when the query buffer cannot be allocated. */
enum mps_status remap_fields(const struct particles *src, const struct neighbours *nb,
			     double radius, struct particles *dst, struct remap_counts *counts);

/* Replace s's state (fresh from sim_create) by the checkpoint's flow: s->step becomes the
 * step of s->dt nearest the checkpoint's time, fluid u, v, P are remapped (radius 2.1 source
 * spacings). The checkpoint must come from the same geometry at any D/dx and dt; its time
 * means are not carried over. Errors, reported through r, name the file (MPS_ERR_INPUT). */
enum mps_status remap_from_checkpoint(struct sim *s, const char *path, struct remap_counts *counts,
				      struct report *r) MPS_MUST_CHECK;

#endif
