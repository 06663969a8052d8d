/* means.h - in-run time means of the flow on a probe grid and of the pressure on the body.
 *
 * Snapshots of every particle are not the way to time means at D/dx = 25
 * (tens of GB per run), so the run accumulates them as it goes:
 *   - on a regular probe grid (keys means.grid_dx, means.x_min .. y_max): u, v (m/s) and P
 *     (Pa), each the Shepard interpolation of the fluid particles within the radius
 *     re_p = means.radius_over_dx dx with the Zhang-Wan weight W(r; re_p) (paper eq. 3):
 *         f(x) = sum_j W(|r_j - x|) f_j / sum_j W(|r_j - x|)     (fluid j only);
 *     with zones (resolution.levels) dx is the spacing of the finest level whose zone, as
 *     the case gives it, holds the probe and each weight is V_j W (V_j = l_j^2), so a probe
 *     in a zone averages as a uniform run at that zone's spacing does;
 *     a probe with no fluid within re_p (inside the body, the walls, the piston) takes no
 *     sample that time, and each probe keeps its own count;
 *   - on the body surface: P of every first-layer body particle (MPS_WALL1, MPS_WALL_BODY),
 *     with its face and arc position.
 * Samples are taken after a completed step when step % means.every == 0 and
 * t >= means.start; sums are kept in double, so the mean is sum / count.
 *
 * Faces and arc position (the paper's Fig 19): with the body centre (xc, yc) =
 * (geometry.centre_x, geometry.centre_y) and side D = geometry.d,
 *     A = front (upstream) face x = xc - D/2,  B = upper face y = yc + D/2,
 *     C = rear face x = xc + D/2,              D = lower face y = yc - D/2.
 * The arc length s runs clockwise round the perimeter from the front-lower corner: up A,
 * along B downstream, down C, along D upstream, so s/D is in [0, 4) and face = floor(s/D).
 * Corner rule: each face is the half-open stretch [k D, (k+1) D) of s, so a corner belongs to
 * the face that begins there: front-lower -> A (s = 0), front-upper -> B (s = D), rear-upper
 * -> C (s = 2 D), rear-lower -> D (s = 3 D). Each face then holds exactly D/dx particles, one
 * of them a corner (corner pressures are singular: leave them out of a face mean by
 * excluding s/D integral if wanted).
 *
 * Output (means_write, at every checkpoint and at the end; docs/outputs.md):
 *   DIR/means.hdf: VTKHDF 1.0 ImageData that ParaView 5.11 opens (layout in means.c);
 *   DIR/surface_pressure.csv: one row per surface particle in arc order.
 * Probes (and surface particles) without samples are NaN.
 *
 * Memory: nx ny (3 sums + 1 count) words for the grid, 9 words per surface particle and one
 * query buffer per thread; all of it allocated by means_create, none by means_sample. */
#ifndef MPS_MEANS_H
#define MPS_MEANS_H

#include <stddef.h>
#include <stdint.h>
#include "physics/sim.h"
#include "base/report.h"
#include "base/status.h"
#include "io/output.h"

struct means;

/* The paper's faces (Fig 19); see the corner rule above. */
enum means_face { MEANS_FACE_A = 0, MEANS_FACE_B = 1, MEANS_FACE_C = 2, MEANS_FACE_D = 3 };

/* The fields of the probe grid. */
enum means_field { MEANS_U = 0, MEANS_V = 1, MEANS_P = 2 };

/* One surface particle and its running mean. */
struct means_surface_point {
	int64_t id;         /* permanent particle id */
	double x, y;        /* m, position (the body is fixed) */
	enum means_face face;
	double arc_over_d;  /* s/D in [0, 4) */
	double p_mean;      /* Pa, NaN without samples */
	int64_t samples;
};

/* Grid from the resolved config: nodes x = x_min + i grid_dx for x <= x_max (+1e-9 dx),
 * the same in y. Surface: every MPS_WALL1 particle of wall MPS_WALL_BODY (none without a
 * body), in arc order. MPS_ERR_INPUT (reported through r) for an empty grid or a radius
 * beyond the neighbour lists' reach (re_max, so that the 0.5 dx skin covers the motion
 * since the lists were built); MPS_ERR_SYSTEM when out of memory. */
enum mps_status means_create(const struct sim *s, struct means **out,
			     struct report *r) MPS_MUST_CHECK;
void means_destroy(struct means **m);

/* Call after each completed step (and after sim_create for step 0): samples when
 * step % means_every == 0 and t >= means_start (to 1e-9 dt), at most once per step number.
 * Uses s->nb as built at the start of the step. Deterministic for any thread count. */
void means_sample(struct means *m, const struct sim *s);

/* Write DIR/means.hdf, DIR/surface_pressure.csv and, with a body, DIR/centreline.csv
 * through the output object o (io/output.h), each atomically (temporary name, then rename).
 * Errors are reported through r, naming the file. */
enum mps_status means_write(const struct means *m, const struct sim *s, struct output *o,
			    struct report *r) MPS_MUST_CHECK;

/* The state a checkpoint must carry for a bit-for-bit restart: one contiguous buffer (a
 * header with the grid and surface sizes, the window and the last sampled step, then the
 * sums and counts). Loading checks that the buffer belongs to the same grid and surface:
 * a size or layout mismatch is MPS_ERR_INPUT (reported through r). */
size_t means_state_bytes(const struct means *m);
void means_state_save(const struct means *m, void *buf);
enum mps_status means_state_load(struct means *m, const void *buf, size_t bytes,
				 struct report *r) MPS_MUST_CHECK;

/* Bytes the means of case c will hold at their peak, from the configuration alone (the
 * probe grid's sums and counts, the checkpoint's copy of them, and means_write's arrays);
 * 0 for a grid means_create would refuse. The body surface's few hundred entries are left
 * out. */
double means_memory_estimate(const struct config *c);

/* Grid dimensions, the first node (m) and the spacing (m). */
void means_grid_size(const struct means *m, size_t *nx, size_t *ny, double *x0, double *y0,
		     double *h);
/* Mean u (m/s) at node (i, j), NaN without samples. */
double means_u_at(const struct means *m, size_t i, size_t j);
/* Mean of one field at node (i, j) (m/s or Pa), NaN without samples. */
double means_value_at(const struct means *m, enum means_field f, size_t i, size_t j);
/* Samples taken at node (i, j). */
int64_t means_samples_at(const struct means *m, size_t i, size_t j);

/* Surface particles (in arc order) and one of them. */
size_t means_surface_count(const struct means *m);
void means_surface_at(const struct means *m, size_t k, struct means_surface_point *out);

/* The averaging window: times of the first and last sample (s, NaN before the first) and
 * the number of sampling steps; probe samples dropped because more particles than the
 * query buffer holds were within the radius (0 unless particles cluster badly). */
void means_window(const struct means *m, double *t_start, double *t_end, int64_t *n_samples,
		  int64_t *dropped);

#endif
