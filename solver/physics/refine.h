/* refine.h - refinement and coarsening at the zone edges (docs/method.md 10.7): a particle
 * of level k carried into zone k+1 splits into four (mr_split), and four particles of level
 * k+1 carried out of it merge into one (mr_merge).
 *
 * Split: a fluid particle of level k < L whose position lies inside zone k+1 (the snapped
 * box of struct geometry). Its children lie on the corners of a square of side l_k/2
 * around it: on the finer lattice where the flow has kept the lattice (lattice.h).
 * Merge: the fluid particles of level k+1 farther than l_k/2 outside zone k+1 (so that a
 * fresh split's children, at most l_k/4 outside, never qualify) are binned by the fixed
 * cells of level k's initial lattice; a cell holding four or more merges the four nearest
 * its centre into one, at their volume-weighted centre, if they lie within l_k of it. A
 * half-open square of side 2 h holds exactly four nodes of an axis-aligned lattice of
 * spacing h whatever its offset, so a lattice carried out of the zone is merged block by
 * block, each block's centre a node of the coarser lattice carried with it. Strays (a
 * lattice strained or turned in the wake leaves cells of three): a candidate the cells left
 * farther than 2 l_k outside merges with the three nearest left within 1.5 l_k; one without
 * them stays, a particle of level k + 1 among level k's.
 * The three slots a split needs are ghosts, lowest slot first (a merge's leftovers, the
 * ghost pool); none left is MPS_ERR_CAPACITY. Serial, in slot and cell order: the same
 * result whatever the thread count, and a restart repeats it. */
#ifndef MPS_REFINE_H
#define MPS_REFINE_H

#include <stddef.h>
#include <stdint.h>
#include "base/status.h"
#include "physics/lattice.h"
#include "physics/neighbours.h"
#include "physics/particles.h"

struct refine_counts {
	size_t splits, merges;
};

/* The level of a spacing l against the coarsest spacing dx (0 .. 2). */
static inline int refine_level(double l, double dx)
{
	int k = 0;
	while (k < 2 && l < 0.75 * dx / (double)(1 << k))
		k++;
	return k;
}

/* One pass of splits, then merges, after the step's positions are final. centre_x,
 * centre_y: the lattice's origin (the body's centre); nb: its box for the periodic wrap
 * (the lists are not used); touched (NULL or a byte per slot): set to 1 at every slot a
 * split or merge wrote (their number density is the parent's or the first's until the
 * next step computes it: the step's checks pass them over). */
enum mps_status refine_update(const struct geometry *g, double centre_x, double centre_y,
			      const struct neighbours *nb, struct particles *p, int64_t *next_id,
			      uint8_t *touched, struct refine_counts *counts) MPS_MUST_CHECK;

/* A stray two levels finer than the level outside its zones: the first fluid particle (in
 * slot order) of level k >= 2 outside zone k - 1 (snapped box), whose neighbours there are of
 * level k - 2 (a size ratio of 4: the operators of docs/method.md 10 take ratio 2 only, and
 * the square's wake at Re = 200 blew up within 20 steps of one). SIZE_MAX if none. */
size_t refine_stray_beyond(const struct geometry *g, const struct particles *p);

#endif
