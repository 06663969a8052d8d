/* wake.h - the time-mean wake and surface quantities of a body run, read back from the
 * means files so that `mpsflow summarize` recomputes them from a run's outputs:
 *   - recirculation length L/D: on the time-mean centreline (centreline.csv), the distance
 *     from the rear face to where u, downstream of its minimum, crosses from negative to
 *     non-negative, by linear interpolation between probes;
 *   - mean Cp by face (surface_pressure.csv, faces A front, B upper, C rear, D lower as in
 *     means.h): the mean over the face's particles, its corner particle left out (the
 *     pressure at a corner is singular), of Cp = (p_mean - p_ref)/(0.5 rho U^2) with p_ref
 *     the time-mean pressure upstream: the mean of the centreline probes 1 D to 2 D
 *     downstream of the probe grid's upstream edge (means.x_min, the inlet by default). The
 *     outlet pressure, to which surface_pressure.csv's cp_mean refers, is no reference for a
 *     confined body: it lies below the upstream pressure by the channel's pressure drop. */
#ifndef MPS_WAKE_H
#define MPS_WAKE_H

#include <stddef.h>

#include "base/report.h"
#include "base/status.h"

/* L from x_rear along samples (x[k], u[k]) in increasing x, behind x_rear; NaN samples are
 * skipped. The crossing is the first one to u >= 0 downstream of the minimum of u (the
 * bubble's core), so a thin layer of u >= 0 against the rear face (a secondary eddy, the
 * probes' reach into the wall) is not taken for the end of the bubble. 0 when u >= 0
 * everywhere behind x_rear, NaN when u stays negative to the last sample (the bubble reaches
 * past the line) or there is no sample. */
double wake_recirculation_length(const double *x, const double *u, size_t n, double x_rear);

struct wake_stats {
	double recirculation_over_d; /* NaN when unknown */
	double cp_face[4];           /* A, B, C, D; NaN without samples */
	double p_ref;                /* Pa, the upstream reference of cp_face */
};

/* Read DIR/centreline.csv and DIR/surface_pressure.csv; x_min_over_d = (means.x_min -
 * centre_x)/D, q = 0.5 rho U^2 (Pa). MPS_ERR_INPUT (reported to rep with file and line;
 * rep may be NULL) when a file is missing or malformed. */
enum mps_status wake_read(const char *dir, double x_min_over_d, double q, struct wake_stats *out,
			  struct report *rep) MPS_MUST_CHECK;

#endif
