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
	size_t left;     /* the finest strays that left the fluid */
};

/* The level of a spacing l against the coarsest spacing dx (0 .. MPS_ZONES_MAX). */
static inline int refine_level(double l, double dx)
{
	int k = 0;
	while (k < MPS_ZONES_MAX && l < 0.75 * dx / (double)(1 << k))
		k++;
	return k;
}

/* One pass of splits, then merges, after the step's positions are final. centre_x,
 * centre_y: the lattice's origin (the body's centre); nb: its box for the periodic wrap and
 * its cell grid (of the step's start) for the search around strays; k_max: the largest
 * operator radius over the spacing (a pair's radius k_max (l_i + l_j)/2); touched (NULL or
 * a byte per slot): set to 1 at every slot a split or merge wrote (their number density is
 * the parent's or the first's until the next step computes it: the step's checks pass them
 * over).
 * Strays two levels finer than their surroundings: a particle of level k >= 2 that the
 * merges left outside zone k (by more than its spacing) would meet particles four times its
 * size where it nears zone k - 1's edge, which the operators do not take (the square's
 * wake blew up within 20 steps of one). Where its reach k_max (l_k + l_{k-2})/2 + 2 l_{k-2}
 * comes to that edge it leaves the fluid (a ghost, as a particle past the exit): 1/16 of a
 * coarsest particle's volume each, the one volume refinement does not conserve. (The
 * buffer it replaces, the coarse particles around the stray split into the middle level and
 * those of the middle level kept from merging, went with the stray to the outlet: at Re =
 * 200 it held 892 particles of the middle level from merging, and the run blew up at the
 * outlet band at 201.5 D/U; docs/method.md 10.7.)
 * MPS_ERR_CAPACITY without free slots; MPS_ERR_SYSTEM out of memory. */
enum mps_status refine_update(const struct geometry *g, double centre_x, double centre_y,
			      const struct neighbours *nb, double k_max, struct particles *p,
			      int64_t *next_id, uint8_t *touched,
			      struct refine_counts *counts) MPS_MUST_CHECK;

#endif
