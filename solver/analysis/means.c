/* means.c - running time means on a probe grid and on the body surface (see means.h).
 *
 * Probe interpolation: Shepard's normalised weighted average with the Zhang-Wan weight of the
 * paper's eq. (3) at radius re_p, over fluid particles only (walls carry mirrored or zero
 * velocities and extrapolated pressures, which are not flow values). Shepard reproduces a
 * constant field exactly and a linear one only where the neighbourhood is symmetric about
 * the probe (the first moment sum_j W (r_j - x) / sum_j W vanishes): elsewhere the error is
 * grad f times that moment, a fraction of dx between lattice symmetry points (0.017 dx at
 * (0.3, 0.2) dx off a node, tests/test_means.c) and up to O(re_p) beside a wall.
 *
 * The grid of s->nb was built at the start of the step, at r^n; positions have since moved by
 * dt |u| (CFL 0.1-0.3 dx). A probe scans the 3 x 3 cells around it (cells >= re_max +
 * 0.5 dx), so every particle now within re_p <= re_max was within re_p + 0.5 dx at the
 * build and is found. Particles that left as ghosts in the step are skipped by type; ghosts
 * refilled at the piston in the step are not seen until the next build (the piston band is
 * no place for a mean), nor are the children of a split in the step, or a merge's particle
 * moved to its block's centre where its slot's cell no longer covers it (probes within a
 * reach of a zone's edge: tests/test_post.py compares the snapshots' path beyond them).
 *
 * Each probe gathers into its own slot (no atomics) and the sums of a probe run in the fixed
 * cell-scan order of neighbours_query, so the result is the same for any thread count.
 *
 * File layout, DIR/means.hdf (VTK's VTKHDF 1.0 ImageData, as ParaView 5.11's vtkHDFReader
 * reads it: IO/HDF/vtkHDFReader.cxx, vtkHDFReaderImplementation.cxx of VTK 9.2):
 *   /VTKHDF attrs  Version int32[2] {1, 0}; Type = "ImageData", fixed-length ASCII of exactly
 *                  9 bytes, no NUL (the reader compares the whole stored string);
 *                  WholeExtent int64[6] {0, nx-1, 0, ny-1, 0, 1}; Origin f64[3]
 *                  {x0, y0, -h/2}; Spacing f64[3] {h, h, h}; Direction f64[9] identity;
 *                  t_start, t_end f64[1] (s), n_samples, samples_dropped int64[1]
 *     PointData/   u_mean, v_mean (m/s), p_mean (Pa) f64[2][ny][nx]; samples int64[2][ny][nx]
 *                  (C order, x fastest: VTK's point index i + nx (j + ny k))
 * Two identical z layers, at z = -h/2 and +h/2 (the particles lie at z = 0), because VTK 9.2
 * mishandles a flat extent: for WholeExtent[5] == WholeExtent[4] its Read(vtkImageData*)
 * copies 6 extent values into a 4-element vector, a heap overflow that aborts pvpython
 * ("malloc(): invalid size"); checked with Debian's ParaView 5.11.0 for [1][ny][nx] and
 * [ny][nx] datasets alike. For the same reason there is no FieldData group: 5.11 reads
 * FieldData of an ImageData file with the image extent ("Expecting ndims >= 3") and fails
 * the whole request, so the window goes into root attributes, which the reader ignores.
 * Dataset and group modification times are not stored, so equal means give equal files.
 *
 * The files are written through the run's output object (io/output.h: io_write_image in
 * io_hdf5.c, the one HDF5 file, and atomic text files), which checks every write. */
#include "analysis/means.h"

#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "io/output.h"
#include "physics/kernel.h"

#define MEANS_MAGIC UINT64_C(0x314e41454d53504d) /* "MPSMEAN1", little-endian */
#define NO_SLOT SIZE_MAX
#define NAN_D ((double)NAN)

/* The head of the checkpointed state; every member is 8 bytes, so there is no padding. */
struct state_header {
	uint64_t magic;
	uint64_t nx, ny, ns;          /* grid nodes and surface particles */
	double x0, y0, h, radius;     /* m: grid and interpolation radius, checked on load */
	double t_first, t_last;       /* s: first and last sample, NaN before the first */
	int64_t n_samples;            /* sampling steps */
	int64_t last_step;            /* step of the last sample, -1 before the first */
	int64_t dropped;              /* probe samples dropped for a full query buffer */
};

struct means {
	size_t nx, ny;
	double x0, y0, h; /* m */
	double radius;    /* m, re_p at the finest level's spacing (every probe's, uniform) */
	/* The state block, one allocation in checkpoint order: header, then per node sum_u,
	 * sum_v, sum_p (double), count (int64), then per surface particle sum_ps (double),
	 * scount (int64) and sid (int64, the ids, checked on load). */
	void *state;
	size_t state_bytes;
	struct state_header *hdr;
	double *sum_u, *sum_v, *sum_p, *sum_ps;
	int64_t *count, *scount, *sid;
	/* surface particles, arc order */
	size_t ns;
	double *sx, *sy, *sarc; /* m, m, s/D */
	uint8_t *sface;         /* enum means_face */
	size_t *sslot;          /* current array slot, NO_SLOT when not found */
	size_t *by_id;          /* surface indices sorted by id, for re-finding slots */
	/* query buffers, one per thread */
	int nthreads;
	size_t qcap;
	uint32_t *qbuf;
};

/* ---- surface geometry ------------------------------------------------------------------ */

/* Face and arc position s/D of a point on the square's perimeter (corner rule in means.h). */
static void classify(double x, double y, double xc, double yc, double d, double eps,
		     uint8_t *face, double *arc_over_d)
{
	const double xl = xc - 0.5 * d, xr = xc + 0.5 * d, yl = yc - 0.5 * d, yu = yc + 0.5 * d;
	const bool on_a = fabs(x - xl) < eps, on_b = fabs(y - yu) < eps;
	const bool on_c = fabs(x - xr) < eps, on_d = fabs(y - yl) < eps;
	int f;
	if (on_a && !on_b)
		f = MEANS_FACE_A;
	else if (on_b && !on_c)
		f = MEANS_FACE_B;
	else if (on_c && !on_d)
		f = MEANS_FACE_C;
	else if (on_d && !on_a)
		f = MEANS_FACE_D;
	else { /* not on the perimeter (no W1 particle is): the nearest face */
		const double dist[4] = {fabs(x - xl), fabs(y - yu), fabs(x - xr), fabs(y - yl)};
		f = 0;
		for (int k = 1; k < 4; k++)
			if (dist[k] < dist[f])
				f = k;
	}
	double s; /* distance along the face from its start, m */
	switch (f) {
	case MEANS_FACE_A: s = y - yl; break;
	case MEANS_FACE_B: s = x - xl; break;
	case MEANS_FACE_C: s = yu - y; break;
	default: s = xr - x; break;
	}
	/* the face's own corner sits at s = 0 up to round-off; keep s/D inside [f, f + 1) */
	double a = s / d;
	if (a < 0.0)
		a = 0.0;
	if (a > 1.0 - 1e-12)
		a = 1.0 - 1e-12; /* only a point past the face's far corner, which no W1 is */
	*face = (uint8_t)f;
	*arc_over_d = (double)f + a;
}

/* Surface particles sorted into arc order (ties, which a lattice does not produce, by id). */
struct sort_key {
	double arc;
	int64_t id;
	size_t slot;
	uint8_t face;
};

static int by_arc(const void *a, const void *b)
{
	const struct sort_key *p = a, *q = b;
	if (p->arc < q->arc)
		return -1;
	if (p->arc > q->arc)
		return 1;
	return (p->id > q->id) - (p->id < q->id);
}

struct id_key {
	int64_t id;
	size_t k;
};

static int by_id_key(const void *a, const void *b)
{
	const struct id_key *p = a, *q = b;
	return (p->id > q->id) - (p->id < q->id);
}

/* Surface index of id, or ns when it is not a surface particle (binary search in by_id). */
static size_t find_id(const struct means *m, int64_t id)
{
	size_t lo = 0, hi = m->ns;
	while (lo < hi) {
		size_t mid = lo + (hi - lo) / 2;
		int64_t v = m->sid[m->by_id[mid]];
		if (v < id)
			lo = mid + 1;
		else if (v > id)
			hi = mid;
		else
			return m->by_id[mid];
	}
	return m->ns;
}

/* Find every surface particle's slot again (arrays were permuted): one pass over p. */
static void refind_slots(struct means *m, const struct particles *p)
{
	for (size_t k = 0; k < m->ns; k++)
		m->sslot[k] = NO_SLOT;
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] != MPS_WALL1 || p->wall[i] != MPS_WALL_BODY)
			continue;
		size_t k = find_id(m, p->id[i]);
		if (k < m->ns)
			m->sslot[k] = i;
	}
}

/* ---- creation ---------------------------------------------------------------------------- */

static size_t nodes(double lo, double hi, double h, double dx)
{
	return (size_t)floor((hi - lo + 1e-9 * dx) / h) + 1;
}

void means_destroy(struct means **pm)
{
	if (!pm || !*pm)
		return;
	struct means *m = *pm;
	free(m->state), free(m->sx), free(m->sy), free(m->sarc), free(m->sface);
	free(m->sslot), free(m->by_id), free(m->qbuf);
	free(m);
	*pm = NULL;
}

/* Point the array members into the state block. */
static void layout_state(struct means *m)
{
	const size_t n = m->nx * m->ny;
	char *b = m->state;
	m->hdr = (struct state_header *)(void *)b;
	b += sizeof(struct state_header);
	m->sum_u = (double *)(void *)b, b += n * sizeof(double);
	m->sum_v = (double *)(void *)b, b += n * sizeof(double);
	m->sum_p = (double *)(void *)b, b += n * sizeof(double);
	m->count = (int64_t *)(void *)b, b += n * sizeof(int64_t);
	m->sum_ps = (double *)(void *)b, b += m->ns * sizeof(double);
	m->scount = (int64_t *)(void *)b, b += m->ns * sizeof(int64_t);
	m->sid = (int64_t *)(void *)b;
}

double means_memory_estimate(const struct config *c)
{
	const double dx = config_dx(c), h = c->means_dx;
	if (!(h > 0.0) || !(c->means_x_max >= c->means_x_min) ||
	    !(c->means_y_max >= c->means_y_min))
		return 0.0;
	const double fx = (c->means_x_max - c->means_x_min) / h;
	const double fy = (c->means_y_max - c->means_y_min) / h;
	if (fx > 1e8 || fy > 1e8 || (fx + 1.0) * (fy + 1.0) > 1e9)
		return 0.0;
	const double n = (double)nodes(c->means_x_min, c->means_x_max, h, dx) *
			 (double)nodes(c->means_y_min, c->means_y_max, h, dx);
	/* the state (3 sums and a count a node), the run's copy for checkpoints, and
	 * means_write's u, v, p and two-layer scratch */
	return n * (2.0 * (3 * sizeof(double) + sizeof(int64_t)) + 5.0 * sizeof(double));
}

enum mps_status means_create(const struct sim *s, struct means **out, struct report *r)
{
	const struct config *c = &s->dom.cfg;
	const struct particles *p = s->p;
	const double dx = config_dx(c), h = c->means_dx;
	*out = NULL;
	if (!(h > 0.0) || !(c->means_x_max >= c->means_x_min) ||
	    !(c->means_y_max >= c->means_y_min)) {
		return report_fail(
			r, MPS_ERR_INPUT,
			"%s: means: empty probe grid: means.grid_dx = %.6g m, x %.6g .. %.6g m, "
			"y %.6g .. %.6g m (allowed: grid_dx > 0, x_max >= x_min, y_max >= y_min)",
			c->name, h, c->means_x_min, c->means_x_max, c->means_y_min, c->means_y_max);
	}
	/* the finest level's: a probe takes its own level's (probe_radius) */
	const double radius = c->means_radius_over_dx * dx / (double)(1 << c->resolution_levels);
	if (c->means_radius_over_dx * dx > s->dom.re_max * (1.0 + 1e-12)) {
		return report_fail(
			r, MPS_ERR_INPUT,
			"%s: means: means.radius_over_dx = %.6g exceeds the neighbour lists' reach "
			"%.6g (the largest of mps.re_n/re_g/re_l_over_dx) (allowed: <= %.6g)",
			c->name, c->means_radius_over_dx, s->dom.re_max / dx, s->dom.re_max / dx);
	}
	const double fx = (c->means_x_max - c->means_x_min) / h;
	const double fy = (c->means_y_max - c->means_y_min) / h;
	if (fx > 1e8 || fy > 1e8 || (fx + 1.0) * (fy + 1.0) > 1e9) {
		return report_fail(r, MPS_ERR_INPUT, "%s: means: probe grid of %.6g x %.6g nodes is "
				   "too large (allowed: at most 1e9 nodes)", c->name, fx + 1.0,
				   fy + 1.0);
	}

	struct means *m = calloc(1, sizeof *m);
	if (!m)
		return report_fail(r, MPS_ERR_SYSTEM, "%s: means: out of memory", c->name);
	m->nx = nodes(c->means_x_min, c->means_x_max, h, dx);
	m->ny = nodes(c->means_y_min, c->means_y_max, h, dx);
	m->x0 = c->means_x_min, m->y0 = c->means_y_min, m->h = h;
	m->radius = radius;

	size_t ns = 0;
	for (size_t i = 0; i < p->count; i++)
		ns += p->type[i] == MPS_WALL1 && p->wall[i] == MPS_WALL_BODY;
	m->ns = ns;
	const size_t n = m->nx * m->ny;
	m->state_bytes = sizeof(struct state_header) + n * (3 * sizeof(double) + sizeof(int64_t)) +
			 ns * (sizeof(double) + 2 * sizeof(int64_t));
#ifdef _OPENMP
	m->nthreads = omp_get_max_threads();
#else
	m->nthreads = 1;
#endif
	if (m->nthreads < 1)
		m->nthreads = 1;
	/* the lists' slots are for the larger cut-off, so twice that is ample at re_p */
	m->qcap = 2 * s->nb->max_per + 16;
	m->state = calloc(1, m->state_bytes);
	m->sx = calloc(ns + 1, sizeof(double));
	m->sy = calloc(ns + 1, sizeof(double));
	m->sarc = calloc(ns + 1, sizeof(double));
	m->sface = calloc(ns + 1, 1);
	m->sslot = calloc(ns + 1, sizeof(size_t));
	m->by_id = calloc(ns + 1, sizeof(size_t));
	m->qbuf = calloc((size_t)m->nthreads * m->qcap, sizeof(uint32_t));
	struct sort_key *keys = calloc(ns + 1, sizeof *keys);
	struct id_key *ids = calloc(ns + 1, sizeof *ids);
	if (!m->state || !m->sx || !m->sy || !m->sarc || !m->sface || !m->sslot || !m->by_id ||
	    !m->qbuf || !keys || !ids) {
		report_fail(r, MPS_ERR_SYSTEM, "%s: means: out of memory for %zu x %zu probes",
			    c->name, m->nx, m->ny);
		free(keys), free(ids);
		means_destroy(&m);
		return MPS_ERR_SYSTEM;
	}
	layout_state(m);
	m->hdr->magic = MEANS_MAGIC;
	m->hdr->nx = m->nx, m->hdr->ny = m->ny, m->hdr->ns = ns;
	m->hdr->x0 = m->x0, m->hdr->y0 = m->y0, m->hdr->h = h, m->hdr->radius = radius;
	m->hdr->t_first = m->hdr->t_last = NAN_D;
	m->hdr->n_samples = 0, m->hdr->last_step = -1, m->hdr->dropped = 0;

	const double eps = 1e-6 * dx;
	size_t k = 0;
	for (size_t i = 0; i < p->count; i++) {
		if (p->type[i] != MPS_WALL1 || p->wall[i] != MPS_WALL_BODY)
			continue;
		classify(p->x[i], p->y[i], c->centre_x, c->centre_y, 2.0 * s->dom.geo.body_half, eps,
			 &keys[k].face, &keys[k].arc);
		keys[k].id = p->id[i], keys[k].slot = i;
		k++;
	}
	qsort(keys, ns, sizeof *keys, by_arc);
	for (k = 0; k < ns; k++) {
		size_t i = keys[k].slot;
		m->sid[k] = keys[k].id, m->sslot[k] = i;
		m->sx[k] = p->x[i], m->sy[k] = p->y[i], m->sarc[k] = keys[k].arc;
		m->sface[k] = keys[k].face;
		ids[k].id = keys[k].id, ids[k].k = k;
	}
	qsort(ids, ns, sizeof *ids, by_id_key);
	for (k = 0; k < ns; k++)
		m->by_id[k] = ids[k].k;
	free(keys), free(ids);
	*out = m;
	return MPS_OK;
}

/* ---- sampling ---------------------------------------------------------------------------- */

/* A probe's radius with zones: means.radius_over_dx times the spacing of the finest level
 * whose zone, as the case gives it (resolution.zone*_over_d, not the outward snap, so that
 * pipelines/mpspost/probes.py takes the same radius from config.ini), holds it. A probe in a
 * zone of spacing l then averages over re_p l as a uniform run at l does; with the coarsest
 * dx everywhere a probe in the finest of two zones averaged over four times the radius (the
 * centreline's least u, and the recirculation length with it, smoothed: docs/validation.md,
 * "Variable resolution"). */
static double probe_radius(const struct config *c, double finest, double x, double y)
{
	const double(*z)[4] = c->zone_over_d;
	const double u = (x - c->centre_x) / c->d, v = (y - c->centre_y) / c->d;
	int k = c->resolution_levels;
	while (k > 0 && !(u >= z[k - 1][0] && u <= z[k - 1][1] && v >= z[k - 1][2] &&
			  v <= z[k - 1][3]))
		k--;
	return finest * (double)(1 << (c->resolution_levels - k));
}

void means_sample(struct means *m, const struct sim *s)
{
	const struct config *c = &s->dom.cfg;
	const double t = sim_time(s);
	if (c->means_every < 1 || s->counters.step % c->means_every != 0 ||
	    t < c->means_start - 1e-9 * s->dom.dt || s->counters.step == m->hdr->last_step)
		return;
	const struct particles *p = s->p;
	const struct neighbours *nb = s->nb;
	const size_t nx = m->nx, n = m->nx * m->ny, cap = m->qcap;
	const double x0 = m->x0, y0 = m->y0, h = m->h, finest = m->radius;
	const int sized = c->resolution_levels > 0;
	double *sum_u = m->sum_u, *sum_v = m->sum_v, *sum_p = m->sum_p;
	int64_t *count = m->count;
	uint32_t *qbuf = m->qbuf;
	int64_t dropped = 0;
	const int nt = m->nthreads;
	(void)nt; /* used only by the pragma */
#pragma omp parallel num_threads(nt) reduction(+ : dropped)
	{
#ifdef _OPENMP
		uint32_t *buf = qbuf + (size_t)omp_get_thread_num() * cap;
#else
		uint32_t *buf = qbuf;
#endif
#pragma omp for schedule(static)
		for (size_t k = 0; k < n; k++) {
			const double x = x0 + (double)(k % nx) * h, y = y0 + (double)(k / nx) * h;
			const double re = sized ? probe_radius(c, finest, x, y) : finest;
			size_t found = neighbours_query(nb, p, x, y, re, buf, cap);
			if (found > cap) {
				dropped++;
				continue;
			}
			double sw = 0.0, su = 0.0, sv = 0.0, sp = 0.0;
			for (size_t q = 0; q < found; q++) {
				const uint32_t jj = buf[q];
				if (p->type[jj] != MPS_FLUID)
					continue;
				double ox, oy;
				neighbours_separation(nb, p->x[jj] - x, p->y[jj] - y, &ox, &oy);
				/* with zones each particle by its volume l^2 (Shepard's quadrature
				 * across a change of size); uniform: the kernel alone, as before */
				const double kw = kernel_w(sqrt(ox * ox + oy * oy), re);
				const double w = sized ? kw * p->l[jj] * p->l[jj] : kw;
				sw += w, su += w * p->u[jj], sv += w * p->v[jj], sp += w * p->p[jj];
			}
			if (sw > 0.0) {
				sum_u[k] += su / sw;
				sum_v[k] += sv / sw;
				sum_p[k] += sp / sw;
				count[k]++;
			}
		}
	}

	bool stale = false;
	for (size_t k = 0; k < m->ns && !stale; k++)
		stale = m->sslot[k] >= p->count || p->id[m->sslot[k]] != m->sid[k];
	if (stale)
		refind_slots(m, p);
	for (size_t k = 0; k < m->ns; k++) {
		if (m->sslot[k] == NO_SLOT)
			continue;
		m->sum_ps[k] += p->p[m->sslot[k]];
		m->scount[k]++;
	}

	struct state_header *hd = m->hdr;
	if (hd->n_samples == 0)
		hd->t_first = t;
	hd->t_last = t;
	hd->n_samples++;
	hd->last_step = s->counters.step;
	hd->dropped += dropped;
}

/* ---- queries ----------------------------------------------------------------------------- */

void means_grid_size(const struct means *m, size_t *nx, size_t *ny, double *x0, double *y0,
		     double *h)
{
	if (nx)
		*nx = m->nx;
	if (ny)
		*ny = m->ny;
	if (x0)
		*x0 = m->x0;
	if (y0)
		*y0 = m->y0;
	if (h)
		*h = m->h;
}

double means_value_at(const struct means *m, enum means_field f, size_t i, size_t j)
{
	if (i >= m->nx || j >= m->ny)
		return NAN_D;
	const size_t k = j * m->nx + i;
	if (m->count[k] == 0)
		return NAN_D;
	const double *sum = f == MEANS_U ? m->sum_u : f == MEANS_V ? m->sum_v : m->sum_p;
	return sum[k] / (double)m->count[k];
}

double means_u_at(const struct means *m, size_t i, size_t j)
{
	return means_value_at(m, MEANS_U, i, j);
}

int64_t means_samples_at(const struct means *m, size_t i, size_t j)
{
	return i < m->nx && j < m->ny ? m->count[j * m->nx + i] : 0;
}

size_t means_surface_count(const struct means *m) { return m->ns; }

void means_surface_at(const struct means *m, size_t k, struct means_surface_point *out)
{
	out->id = m->sid[k];
	out->x = m->sx[k], out->y = m->sy[k];
	out->face = (enum means_face)m->sface[k];
	out->arc_over_d = m->sarc[k];
	out->samples = m->scount[k];
	out->p_mean = m->scount[k] ? m->sum_ps[k] / (double)m->scount[k] : NAN_D;
}

void means_window(const struct means *m, double *t_start, double *t_end, int64_t *n_samples,
		  int64_t *dropped)
{
	if (t_start)
		*t_start = m->hdr->t_first;
	if (t_end)
		*t_end = m->hdr->t_last;
	if (n_samples)
		*n_samples = m->hdr->n_samples;
	if (dropped)
		*dropped = m->hdr->dropped;
}

/* ---- checkpoint state -------------------------------------------------------------------- */

size_t means_state_bytes(const struct means *m) { return m->state_bytes; }

void means_state_save(const struct means *m, void *buf) { memcpy(buf, m->state, m->state_bytes); }

static bool same_bits(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

enum mps_status means_state_load(struct means *m, const void *buf, size_t bytes,
				 struct report *r)
{
	if (bytes != m->state_bytes)
		return report_fail(r, MPS_ERR_INPUT, "means: checkpoint state of %zu bytes, this "
				   "case's means need %zu (a different probe grid or body)", bytes,
				   m->state_bytes);
	struct state_header in;
	memcpy(&in, buf, sizeof in);
	const struct state_header *hd = m->hdr;
	if (in.magic != MEANS_MAGIC || in.nx != hd->nx || in.ny != hd->ny || in.ns != hd->ns ||
	    !same_bits(in.x0, hd->x0) || !same_bits(in.y0, hd->y0) || !same_bits(in.h, hd->h) ||
	    !same_bits(in.radius, hd->radius)) {
		return report_fail(r, MPS_ERR_INPUT, "means: checkpoint state is for another probe "
				   "grid (%llu x %llu nodes from (%.17g, %.17g) m, spacing %.17g m, "
				   "radius %.17g m, %llu surface particles; this case: %zu x %zu, "
				   "(%.17g, %.17g), %.17g, %.17g, %zu)",
				   (unsigned long long)in.nx, (unsigned long long)in.ny, in.x0, in.y0,
				   in.h, in.radius, (unsigned long long)in.ns, m->nx, m->ny, m->x0,
				   m->y0, m->h, m->radius, m->ns);
	}
	const char *ids = (const char *)buf + (m->state_bytes - m->ns * sizeof(int64_t));
	if (m->ns && memcmp(ids, m->sid, m->ns * sizeof(int64_t)) != 0)
		return report_fail(r, MPS_ERR_INPUT, "means: checkpoint state lists other body "
				   "particles");
	memcpy(m->state, buf, bytes);
	return MPS_OK;
}

/* ---- output -------------------------------------------------------------------------------- */

static const char face_letter[4] = {'A', 'B', 'C', 'D'};

static enum mps_status write_grid(const struct means *m, struct output *o, struct report *r)
{
	const size_t n = m->nx * m->ny;
	double *mu = malloc(sizeof(double) * (n + 1)), *mv = malloc(sizeof(double) * (n + 1));
	double *mp = malloc(sizeof(double) * (n + 1));
	double *scratch = malloc(sizeof(double) * (2 * n + 1));
	enum mps_status st;
	if (!mu || !mv || !mp || !scratch) {
		st = report_fail(r, MPS_ERR_SYSTEM, "%s/means.hdf: out of memory for %zu probes",
				 output_dir(o), n);
	} else {
		for (size_t k = 0; k < n; k++) {
			const double c = (double)m->count[k];
			mu[k] = m->count[k] ? m->sum_u[k] / c : NAN_D;
			mv[k] = m->count[k] ? m->sum_v[k] / c : NAN_D;
			mp[k] = m->count[k] ? m->sum_p[k] / c : NAN_D;
		}
		const struct io_image_array arrays[] = {
			{"u_mean", mu, NULL},
			{"v_mean", mv, NULL},
			{"p_mean", mp, NULL},
			{"samples", NULL, m->count},
		};
		const struct io_image_attr attrs[] = {
			{"t_start", m->hdr->t_first, 0, false},
			{"t_end", m->hdr->t_last, 0, false},
			{"n_samples", 0.0, m->hdr->n_samples, true},
			{"samples_dropped", 0.0, m->hdr->dropped, true},
		};
		st = output_write_image(o, "means.hdf", m->nx, m->ny, m->x0, m->y0, m->h, arrays,
					sizeof arrays / sizeof arrays[0], attrs,
					sizeof attrs / sizeof attrs[0], scratch, r);
	}
	free(mu), free(mv), free(mp), free(scratch);
	return st;
}

/* The CSV writer of both tables: a header and rows appended to one growing buffer
 * (csv_add, out of memory is sticky), then the file written atomically (csv_write). */
struct csv {
	char *text;
	size_t len, cap;
	bool oom;
};

static void csv_add(struct csv *t, const char *fmt, ...) MPS_PRINTF(2, 3);
static void csv_add(struct csv *t, const char *fmt, ...)
{
	for (int pass = 0; pass < 2 && !t->oom; pass++) {
		va_list ap;
		va_start(ap, fmt);
		int k = vsnprintf(t->text ? t->text + t->len : NULL, t->text ? t->cap - t->len : 0,
				  fmt, ap);
		va_end(ap);
		if (k < 0) {
			t->oom = true;
		} else if (t->text && (size_t)k < t->cap - t->len) {
			t->len += (size_t)k;
			return;
		} else {
			size_t cap = 2 * (t->len + (size_t)k + 4096);
			char *b = realloc(t->text, cap);
			if (!b) {
				t->oom = true;
			} else {
				t->text = b;
				t->cap = cap;
			}
		}
	}
}

static enum mps_status csv_write(struct csv *t, struct output *o, const char *name,
				 struct report *r)
{
	enum mps_status st = t->oom ? report_fail(r, MPS_ERR_SYSTEM, "%s/%s: out of memory",
						  output_dir(o), name)
				    : output_write_text(o, name, t->text, t->len, r);
	free(t->text);
	return st;
}

static enum mps_status write_surface(const struct means *m, const struct sim *s,
				     struct output *o, struct report *r)
{
	const struct config *c = &s->dom.cfg;
	const double q = 0.5 * c->rho * c->u * c->u; /* Pa, dynamic pressure */
	struct csv t = {NULL, 0, 0, false};
	csv_add(&t,
		"# time-mean pressure on the body's first wall layer; cp_mean = (p_mean_pa - "
		"p_ref)/(0.5 rho U^2) with p_ref = output pressure mps.p_out = %.12g Pa, "
		"rho = %.12g kg/m^3, U = %.12g m/s; window t = %.12g .. %.12g s, %lld samples; "
		"faces A front x = xc - h, B upper, C rear, D lower, with (xc, yc) = "
		"(%.12g, %.12g) m, D = %.12g m and h = %.12g m the half side of the W1 ring (D/2; "
		"D/2 - dx/2 with geometry.body_surface = half_out); arc_over_d = the face's index "
		"(A 0, B 1, C 2, D 3) + s/(2 h), s clockwise along it from its start, starting at the "
		"front-lower corner; a corner belongs to the face that begins there\n"
		"id,x_m,y_m,face,arc_over_d,p_mean_pa,cp_mean,samples\n",
		c->p_out, c->rho, c->u, m->hdr->t_first, m->hdr->t_last,
		(long long)m->hdr->n_samples, c->centre_x, c->centre_y, c->d, s->dom.geo.body_half);
	for (size_t i = 0; i < m->ns; i++) {
		struct means_surface_point pt;
		means_surface_at(m, i, &pt);
		const double cp = q > 0.0 ? (pt.p_mean - c->p_out) / q : NAN_D;
		csv_add(&t, "%lld,%.17g,%.17g,%c,%.17g,%.17g,%.17g,%lld\n", (long long)pt.id, pt.x,
			pt.y, face_letter[pt.face & 3], pt.arc_over_d, pt.p_mean, cp,
			(long long)pt.samples);
	}
	return csv_write(&t, o, "surface_pressure.csv", r);
}

/* The time-mean flow on the line y = centre_y (the paper's Fig 13 and the recirculation
 * length): linear interpolation between the two grid rows around it, per column. */
static enum mps_status write_centreline(const struct means *m, const struct sim *s,
					struct output *o, struct report *r)
{
	const struct config *c = &s->dom.cfg;
	const double fy = (c->centre_y - m->y0) / m->h;
	struct csv t = {NULL, 0, 0, false};
	if (m->ny < 2 || fy < 0.0 || fy > (double)(m->ny - 1)) {
		csv_add(&t, "# centre_y lies outside the probe grid\n");
		return csv_write(&t, o, "centreline.csv", r);
	}
	size_t j0 = (size_t)floor(fy);
	if (j0 >= m->ny - 1)
		j0 = m->ny - 2;
	const double a = fy - (double)j0;
	csv_add(&t,
		"# time-mean flow on y = centre_y = %.12g m (grid rows %zu and %zu, weights "
		"%.6g and %.6g); x_over_d = (x - centre_x)/D, rear face at 0.5; U = %.12g m/s; "
		"window t = %.12g .. %.12g s; NaN where a probe has no samples\n"
		"x_m,x_over_d,u_mean_over_u,v_mean_over_u,p_mean_pa,samples\n",
		c->centre_y, j0, j0 + 1, 1.0 - a, a, c->u, m->hdr->t_first, m->hdr->t_last);
	for (size_t i = 0; i < m->nx; i++) {
		double f[3];
		for (int q = 0; q < 3; q++)
			f[q] = (1.0 - a) * means_value_at(m, (enum means_field)q, i, j0) +
			       a * means_value_at(m, (enum means_field)q, i, j0 + 1);
		int64_t n0 = means_samples_at(m, i, j0), n1 = means_samples_at(m, i, j0 + 1);
		const double x = m->x0 + (double)i * m->h;
		csv_add(&t, "%.17g,%.17g,%.17g,%.17g,%.17g,%lld\n", x, (x - c->centre_x) / c->d,
			f[MEANS_U] / c->u, f[MEANS_V] / c->u, f[MEANS_P],
			(long long)(n0 < n1 ? n0 : n1));
	}
	return csv_write(&t, o, "centreline.csv", r);
}

enum mps_status means_write(const struct means *m, const struct sim *s, struct output *o,
			    struct report *r)
{
	enum mps_status st = write_grid(m, o, r);
	if (st == MPS_OK)
		st = write_surface(m, s, o, r);
	if (st == MPS_OK && s->dom.cfg.body != MPS_BODY_NONE)
		st = write_centreline(m, s, o, r);
	if (st == MPS_OK && m->hdr->dropped > 0)
		report_note(r, "%s: means: %lld probe samples dropped (more than %zu particles "
			    "within the radius: particles clustered)",
			    output_dir(o), (long long)m->hdr->dropped, m->qcap);
	return st;
}
