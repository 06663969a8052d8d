/* status.h - the one status enum every fallible mpsflow function returns.
 *
 * Library code never exits; main.c maps a status to a process exit code (documented in
 * README.md and docs/outputs.md). */
#ifndef MPS_STATUS_H
#define MPS_STATUS_H

enum mps_status {
	MPS_OK = 0,
	MPS_ERR_SYSTEM,      /* allocation, file or HDF5 error                     -> exit 1 */
	MPS_ERR_INPUT,       /* bad case file, bad option, incompatible restart    -> exit 2 */
	MPS_ERR_NUMERICAL,   /* NaN, blow-up, density collapse, PPE non-convergence -> exit 3 */
	MPS_ERR_INTERRUPTED, /* SIGINT/SIGTERM: checkpoint written                 -> exit 4 */
	MPS_ERR_CAPACITY,    /* particle pool or neighbour capacity exhausted     -> exit 5 */
};

#define MPS_MUST_CHECK __attribute__((warn_unused_result))

/* Exit code of the process for a status. */
static inline int mps_exit_code(enum mps_status s)
{
	switch (s) {
	case MPS_OK: return 0;
	case MPS_ERR_SYSTEM: return 1;
	case MPS_ERR_INPUT: return 2;
	case MPS_ERR_NUMERICAL: return 3;
	case MPS_ERR_INTERRUPTED: return 4;
	case MPS_ERR_CAPACITY: return 5;
	}
	return 1;
}

#endif
