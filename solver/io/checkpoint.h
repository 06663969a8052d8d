/* checkpoint.h - binary checkpoints for bit-for-bit restart.
 *
 * A checkpoint holds everything sim_step reads that is not derived from the case: the
 * particle arrays (all slots, ghosts included), step, piston front and offset, id counter,
 * counters, the PPE failure streak, and the steps at which snapshots were written. A
 * fingerprint of the case (lattice, capacity, boundary kinds, radii, dt) is checked on
 * read; a mismatch is MPS_ERR_INPUT. The file ends with an FNV-1a checksum, so a truncated
 * or damaged file is refused (MPS_ERR_INPUT). Written atomically: a failed write
 * (MPS_ERR_SYSTEM, reported naming the file and the system's reason) leaves the previous
 * checkpoint as it was. */
#ifndef MPS_CHECKPOINT_H
#define MPS_CHECKPOINT_H

#include <stddef.h>
#include <stdint.h>
#include "base/report.h"
#include "physics/sim.h"

/* extra: an opaque block of extra_len bytes stored with the state (the time means). */
enum mps_status checkpoint_write(const char *path, const struct sim *s, const int64_t *snap_steps,
				 size_t n_snap, const void *extra, size_t extra_len,
				 struct report *r) MPS_MUST_CHECK;

/* Read into a sim created from the same case. *snap_steps is malloc'ed (caller frees). The
 * extra block must have exactly extra_len bytes (a mismatch is MPS_ERR_INPUT); extra = NULL
 * skips it, whatever its length (it still counts in the checksum). */
enum mps_status checkpoint_read(const char *path, struct sim *s, int64_t **snap_steps,
				size_t *n_snap, void *extra, size_t extra_len,
				struct report *r) MPS_MUST_CHECK;

/* What a checkpoint's header says of the case that wrote it (the checksum is checked by
 * checkpoint_read): enough to set up that case again beside another (solver/remap.c). */
struct checkpoint_info {
	double d_over_dx, dt, time;                   /* time in s */
	double re_n_over_dx, re_g_over_dx, re_l_over_dx;
	int wall_layers;
};
enum mps_status checkpoint_peek(const char *path, struct checkpoint_info *info,
				struct report *r) MPS_MUST_CHECK;

#endif
