/* test_means.c - time means on the probe grid and the body surface (solver/means.c).
 *
 * (a) Shepard interpolation on a perfect lattice in a periodic box, against the field put on
 *     the particles by hand: a constant (and the uniform initial u = U, v = 0) is reproduced
 *     to 1e-12 relative at every probe; a linear pressure field to 1e-12 of its range at
 *     probes centred in a symmetric neighbourhood (on lattice nodes and at cell centres),
 *     because Shepard's error for a linear field is grad f . sum_j W (r_j - x) / sum_j W,
 *     the normalised first moment, which vanishes only under symmetry. At probes shifted
 *     (0.3, 0.2) dx off a node the first moment does not vanish and the error is checked to
 *     be present (> 1e-4 |grad f| dx; it is 0.017) and small (< 0.1 |grad f| dx): the
 *     tolerance is not met by construction. Sampling rules: every, start, once per step.
 * (b) The time-mean grid of a uniform channel (10 D x 6 D at D/dx = 10, uniform start, no
 *     ramp, 60 steps, a sample every 2) equals U within 0.5 % (the channel test's
 *     tolerance, cli_tests.sh channel) and |v|/U < 0.5 % at every probe with samples in
 *     x in [1 D, length - 1 D]; probes 2 dx beyond the side walls (no fluid within re_p)
 *     take no sample and are NaN.
 * (c) State save/load: a fresh means object loaded from the saved buffer writes byte-identical
 *     files and, sampling on, stays bit-identical; a wrong size or another grid is refused.
 * (d) means.hdf read back with the HDF5 C API (not through means.c): the VTKHDF ImageData
 *     layout ParaView 5.11 needs and every value against means_value_at, bit for bit.
 * (e) Body surface: 4 D/dx W1 particles, D/dx per face, arc positions k dx/D in order, the
 *     corner rule, pressures followed by id through a permutation of the particle arrays,
 *     and the CSV.
 *
 * usage: test_means [DIR]   (DIR: leave means.hdf and surface_pressure.csv of (b) there,
 *                            for tests/pv_check_means.py) */
#include <hdf5.h>
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "analysis/means.h"
#include "physics/neighbours.h"
#include "physics/sim.h"
#include "test_support.h"
#include "unit.h"


/* means_write into a folder, through the output object for whole files (io/output.h). */
static enum mps_status write_means(const struct means *m, const struct sim *s, const char *dir)
{
	struct output *o = NULL;
	enum mps_status st = output_folder(dir, &o, NULL);
	if (st == MPS_OK)
		st = means_write(m, s, o, NULL);
	output_destroy(&o);
	return st;
}

static bool same_bits(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

static char *join(const char *dir, const char *name)
{
	size_t a = strlen(dir), b = strlen(name);
	char *s = malloc(a + b + 2);
	if (!s)
		abort();
	memcpy(s, dir, a);
	s[a] = '/';
	memcpy(s + a + 1, name, b + 1);
	return s;
}

static char *slurp(const char *path, size_t *len)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return NULL;
	fseek(f, 0, SEEK_END);
	long n = ftell(f);
	fseek(f, 0, SEEK_SET);
	char *s = malloc((size_t)n + 1);
	if (s && fread(s, 1, (size_t)n, f) != (size_t)n) {
		free(s);
		s = NULL;
	}
	fclose(f);
	if (s) {
		s[n] = '\0';
		*len = (size_t)n;
	}
	return s;
}

static bool same_file(const char *a, const char *b)
{
	size_t la = 0, lb = 0;
	char *x = slurp(a, &la), *y = slurp(b, &lb);
	bool same = x && y && la == lb && memcmp(x, y, la) == 0;
	free(x), free(y);
	return same;
}

static struct sim *make_sim(const char *const *sets)
{
	struct config c;
	test_config(&c, sets);
	struct sim *s = NULL;
	struct report rep = report_to(stderr);
	if (sim_create(&c, &s, &rep) != MPS_OK) {
		fprintf(stderr, "sim_create failed\n");
		exit(1);
	}
	return s;
}

/* ---- (a) Shepard on a periodic lattice ------------------------------------------------------ */

/* Create means on a 21 x 21 grid of spacing dx starting (ox, oy) dx from (xc - 10 dx,
 * yc - 10 dx): well inside the period, so no neighbourhood wraps. */
static struct means *lattice_means(struct sim *s, double ox, double oy)
{
	const double dx = config_dx(&s->dom.cfg);
	s->dom.cfg.means_dx = dx;
	s->dom.cfg.means_x_min = s->dom.cfg.centre_x - 10 * dx + ox * dx;
	s->dom.cfg.means_x_max = s->dom.cfg.means_x_min + 20 * dx;
	s->dom.cfg.means_y_min = s->dom.cfg.centre_y - 10 * dx + oy * dx;
	s->dom.cfg.means_y_max = s->dom.cfg.means_y_min + 20 * dx;
	struct means *m = NULL;
	enum mps_status st = means_create(s, &m, NULL);
	CHECK(st == MPS_OK && m, "means_create on the lattice: status %d", (int)st);
	if (!m)
		exit(1);
	return m;
}

static void test_lattice(void)
{
	static const char *const sets[] = {
		"geometry.x_boundary=periodic", "geometry.y_boundary=periodic",
		"flow.initial=uniform",         "geometry.d_over_dx=10",
		"geometry.length=0.6",          "geometry.height=0.6",
		"geometry.centre_x=0.3",        "geometry.centre_y=0.3",
		"means.start=0",                "means.every=1",
		NULL};
	struct sim *s = make_sim(sets);
	struct particles *p = s->p;
	const double dx = config_dx(&s->dom.cfg), U = s->dom.cfg.u, xc = s->dom.cfg.centre_x,
		     yc = s->dom.cfg.centre_y;

	/* constant pressure, uniform velocity (flow.initial = uniform) */
	const double p0 = 123.456;
	for (size_t i = 0; i < p->count; i++)
		p->p[i] = p0;
	struct means *m = lattice_means(s, 0.3, 0.2);
	means_sample(m, s);
	size_t nx, ny;
	means_grid_size(m, &nx, &ny, NULL, NULL, NULL);
	CHECK(nx == 21 && ny == 21, "grid %zu x %zu, want 21 x 21", nx, ny);
	double eu = 0, ev = 0, ep = 0;
	bool all = true;
	for (size_t j = 0; j < ny; j++)
		for (size_t i = 0; i < nx; i++) {
			all = all && means_samples_at(m, i, j) == 1;
			eu = fmax(eu, fabs(means_u_at(m, i, j) / U - 1));
			ev = fmax(ev, fabs(means_value_at(m, MEANS_V, i, j)) / U);
			ep = fmax(ep, fabs(means_value_at(m, MEANS_P, i, j) / p0 - 1));
		}
	CHECK(all, "every lattice probe has one sample");
	CHECK(eu < 1e-12 && ev < 1e-12 && ep < 1e-12,
	      "constant fields reproduced: |u/U-1| %.3g, |v|/U %.3g, |p/p0-1| %.3g (tol 1e-12)", eu,
	      ev, ep);
	means_destroy(&m);
	CHECK(m == NULL, "means_destroy sets NULL");
	means_destroy(&m); /* accepts NULL */

	/* linear pressure p = p0 + gx (x - xc) + gy (y - yc); range over the probes ~ 20 dx |g| */
	const double gx = 1.7e3, gy = -0.9e3; /* Pa/m */
	for (size_t i = 0; i < p->count; i++)
		p->p[i] = p0 + gx * (p->x[i] - xc) + gy * (p->y[i] - yc);
	const double scale = fabs(p0) + 20 * dx * (fabs(gx) + fabs(gy));
	const double offsets[3][2] = {{0.0, 0.0}, {0.5, 0.5}, {0.3, 0.2}};
	for (int q = 0; q < 3; q++) {
		m = lattice_means(s, offsets[q][0], offsets[q][1]);
		means_sample(m, s);
		double x0, y0, h, err = 0;
		means_grid_size(m, &nx, &ny, &x0, &y0, &h);
		for (size_t j = 0; j < ny; j++)
			for (size_t i = 0; i < nx; i++) {
				double x = x0 + (double)i * h, y = y0 + (double)j * h;
				double want = p0 + gx * (x - xc) + gy * (y - yc);
				err = fmax(err, fabs(means_value_at(m, MEANS_P, i, j) - want));
			}
		const double gdx = hypot(gx, gy) * dx;
		printf("lattice: linear p at probes (%.1f, %.1f) dx off the nodes: max error %.3g "
		       "|grad p| dx\n", offsets[q][0], offsets[q][1], err / gdx);
		if (q < 2)
			CHECK(err < 1e-12 * scale,
			      "linear p at %s probes: max error %.3g Pa (tol 1e-12 x %.3g Pa)",
			      q ? "cell-centre" : "node", err, scale);
		else
			CHECK(err > 1e-4 * gdx && err < 0.1 * gdx,
			      "linear p at asymmetric probes: error %.3g Pa, between 1e-4 and 0.1 "
			      "x |grad p| dx = %.3g Pa",
			      err, gdx);
		means_destroy(&m);
	}

	/* sampling rules: every N steps, from means.start, once per step */
	m = lattice_means(s, 0.0, 0.0);
	int64_t n = -1;
	s->dom.cfg.means_every = 2;
	s->counters.step = 3;
	means_sample(m, s);
	means_window(m, NULL, NULL, &n, NULL);
	CHECK(n == 0, "no sample at step 3 with every = 2 (%lld)", (long long)n);
	s->counters.step = 4;
	means_sample(m, s);
	means_sample(m, s);
	means_window(m, NULL, NULL, &n, NULL);
	CHECK(n == 1 && means_samples_at(m, 3, 3) == 1, "one sample at step 4, called twice (%lld)",
	      (long long)n);
	s->dom.cfg.means_start = 100 * s->dom.dt;
	s->counters.step = 98;
	means_sample(m, s);
	means_window(m, NULL, NULL, &n, NULL);
	CHECK(n == 1, "no sample before means.start (%lld)", (long long)n);
	s->counters.step = 100;
	means_sample(m, s);
	double t0, t1;
	means_window(m, &t0, &t1, &n, NULL);
	CHECK(n == 2 && same_bits(t0, 4 * s->dom.dt) && same_bits(t1, 100 * s->dom.dt),
	      "sample at t = means.start: %lld samples, window %.17g .. %.17g s", (long long)n, t0,
	      t1);
	means_destroy(&m);

	/* bad grids and radii are input errors */
	s->dom.cfg.means_x_max = s->dom.cfg.means_x_min - dx;
	CHECK(means_create(s, &m, NULL) == MPS_ERR_INPUT && !m, "x_max < x_min is MPS_ERR_INPUT");
	s->dom.cfg.means_x_max = s->dom.cfg.means_x_min + dx;
	s->dom.cfg.means_radius_over_dx = 3.5; /* re_max = 3.1 dx */
	CHECK(means_create(s, &m, NULL) == MPS_ERR_INPUT && !m, "radius beyond re_max is MPS_ERR_INPUT");
	sim_destroy(&s);
}

/* ---- (b)-(d) uniform channel ---------------------------------------------------------------- */

static bool read_attr(hid_t loc, const char *name, hid_t mem_type, hsize_t want, void *buf)
{
	hsize_t n = 0;
	hid_t attr = H5Aopen(loc, name, H5P_DEFAULT);
	hid_t space = attr >= 0 ? H5Aget_space(attr) : -1;
	bool ok = space >= 0 && H5Sget_simple_extent_ndims(space) == 1 &&
		  H5Sget_simple_extent_dims(space, &n, NULL) == 1 && n == want &&
		  H5Aread(attr, mem_type, buf) >= 0;
	CHECK(ok, "attribute %s: missing, not rank 1 of %llu, or unreadable", name,
	      (unsigned long long)want);
	if (space >= 0)
		H5Sclose(space);
	if (attr >= 0)
		H5Aclose(attr);
	return ok;
}

/* Read PointData/name, checking it is [2][ny][nx] of file_type. */
static bool read_layers(hid_t file, const char *name, hid_t file_type, hid_t mem_type, size_t nx,
			size_t ny, void *buf)
{
	char path[128];
	snprintf(path, sizeof path, "/VTKHDF/PointData/%s", name);
	hsize_t dims[3] = {0, 0, 0};
	hid_t set = H5Dopen2(file, path, H5P_DEFAULT);
	hid_t space = set >= 0 ? H5Dget_space(set) : -1;
	hid_t type = set >= 0 ? H5Dget_type(set) : -1;
	bool ok = space >= 0 && type >= 0 && H5Sget_simple_extent_ndims(space) == 3 &&
		  H5Sget_simple_extent_dims(space, dims, NULL) == 3 && dims[0] == 2 &&
		  dims[1] == ny && dims[2] == nx && H5Tequal(type, file_type) > 0 &&
		  H5Dread(set, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0;
	CHECK(ok, "%s: missing, unreadable, wrong type or shape %llu x %llu x %llu (want "
		  "2 x %zu x %zu)", path, (unsigned long long)dims[0], (unsigned long long)dims[1],
	      (unsigned long long)dims[2], ny, nx);
	if (type >= 0)
		H5Tclose(type);
	if (space >= 0)
		H5Sclose(space);
	if (set >= 0)
		H5Dclose(set);
	return ok;
}

static void check_hdf(const char *path, const struct means *m)
{
	size_t nx, ny;
	double x0, y0, h;
	means_grid_size(m, &nx, &ny, &x0, &y0, &h);
	hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
	CHECK(file >= 0, "open %s", path);
	if (file < 0)
		return;
	hid_t root = H5Gopen2(file, "/VTKHDF", H5P_DEFAULT);
	CHECK(root >= 0, "group /VTKHDF");
	int version[2] = {0, 0};
	int64_t extent[6] = {0}, ns = -1, dropped = -1;
	double origin[3] = {0}, spacing[3] = {0}, direction[9] = {0}, t0 = 0, t1 = 0;
	read_attr(root, "Version", H5T_NATIVE_INT, 2, version);
	CHECK(version[0] == 1 && version[1] == 0, "Version %d.%d", version[0], version[1]);
	read_attr(root, "WholeExtent", H5T_NATIVE_INT64, 6, extent);
	CHECK(extent[0] == 0 && extent[1] == (int64_t)nx - 1 && extent[2] == 0 &&
		      extent[3] == (int64_t)ny - 1 && extent[4] == 0 && extent[5] == 1,
	      "WholeExtent %lld %lld %lld %lld %lld %lld", (long long)extent[0],
	      (long long)extent[1], (long long)extent[2], (long long)extent[3],
	      (long long)extent[4], (long long)extent[5]);
	read_attr(root, "Origin", H5T_NATIVE_DOUBLE, 3, origin);
	read_attr(root, "Spacing", H5T_NATIVE_DOUBLE, 3, spacing);
	read_attr(root, "Direction", H5T_NATIVE_DOUBLE, 9, direction);
	CHECK(same_bits(origin[0], x0) && same_bits(origin[1], y0) &&
		      same_bits(origin[2], -h / 2) && same_bits(spacing[0], h) &&
		      same_bits(spacing[1], h) && same_bits(spacing[2], h),
	      "Origin (%g, %g, %g), Spacing (%g, %g, %g)", origin[0], origin[1], origin[2],
	      spacing[0], spacing[1], spacing[2]);
	bool identity = true;
	for (int k = 0; k < 9; k++)
		identity = identity && same_bits(direction[k], k % 4 == 0 ? 1.0 : 0.0);
	CHECK(identity, "Direction is the identity");
	double w0, w1;
	int64_t wn, wd;
	means_window(m, &w0, &w1, &wn, &wd);
	read_attr(root, "t_start", H5T_NATIVE_DOUBLE, 1, &t0);
	read_attr(root, "t_end", H5T_NATIVE_DOUBLE, 1, &t1);
	read_attr(root, "n_samples", H5T_NATIVE_INT64, 1, &ns);
	read_attr(root, "samples_dropped", H5T_NATIVE_INT64, 1, &dropped);
	CHECK(same_bits(t0, w0) && same_bits(t1, w1) && ns == wn && dropped == wd,
	      "window attributes %.17g .. %.17g s, %lld samples, %lld dropped", t0, t1,
	      (long long)ns, (long long)dropped);

	/* Type: fixed-length ASCII whose whole storage is the 9 bytes of the name */
	char name[16] = "";
	hid_t attr = H5Aopen(root, "Type", H5P_DEFAULT);
	hid_t type = attr >= 0 ? H5Aget_type(attr) : -1;
	bool ok = type >= 0 && H5Tget_class(type) == H5T_STRING && H5Tis_variable_str(type) == 0 &&
		  H5Tget_cset(type) == H5T_CSET_ASCII && H5Tget_size(type) == 9 &&
		  H5Aget_storage_size(attr) == 9 && H5Aread(attr, type, name) >= 0;
	CHECK(ok && memcmp(name, "ImageData", 9) == 0,
	      "Type is a fixed 9-byte ASCII \"ImageData\" ('%.9s')", name);
	if (type >= 0)
		H5Tclose(type);
	if (attr >= 0)
		H5Aclose(attr);
	CHECK(H5Lexists(root, "FieldData", H5P_DEFAULT) == 0,
	      "no FieldData group (ParaView 5.11 fails on it for ImageData)");

	const size_t n = nx * ny;
	double *d = malloc(sizeof(double) * 2 * n);
	int64_t *c = malloc(sizeof(int64_t) * 2 * n);
	if (!d || !c)
		abort();
	static const char *const names[3] = {"u_mean", "v_mean", "p_mean"};
	for (int f = 0; f < 3; f++) {
		if (!read_layers(file, names[f], H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, nx, ny, d))
			continue;
		size_t bad = 0;
		for (size_t j = 0; j < ny; j++)
			for (size_t i = 0; i < nx; i++) {
				double want = means_value_at(m, (enum means_field)f, i, j);
				bad += !same_bits(d[j * nx + i], want) ||
				       !same_bits(d[n + j * nx + i], want);
			}
		CHECK(bad == 0, "%s: %zu of %zu values differ from means_value_at (x fastest, both "
				"layers)", names[f], bad, 2 * n);
	}
	if (read_layers(file, "samples", H5T_STD_I64LE, H5T_NATIVE_INT64, nx, ny, c)) {
		size_t bad = 0;
		for (size_t j = 0; j < ny; j++)
			for (size_t i = 0; i < nx; i++)
				bad += c[j * nx + i] != means_samples_at(m, i, j) ||
				       c[n + j * nx + i] != means_samples_at(m, i, j);
		CHECK(bad == 0, "samples: %zu values differ", bad);
	}
	free(d), free(c);
	H5Gclose(root);
	H5Fclose(file);
}

static void test_channel(const char *keep)
{
	static const char *const sets[] = {
		"geometry.d_over_dx=10", "geometry.length=1.0",   "geometry.height=0.6",
		"geometry.centre_x=0.3", "geometry.centre_y=0.3", "flow.initial=uniform",
		"flow.ramp_time=0",      "means.start=0",         "means.every=2",
		"means.y_min=-0.05",     "means.y_max=0.65",      NULL};
	struct sim *s = make_sim(sets);
	struct means *m = NULL;
	CHECK(means_create(s, &m, NULL) == MPS_OK, "means_create (channel)");
	if (!m)
		exit(1);
	CHECK(means_surface_count(m) == 0, "no body, no surface particles (%zu)",
	      means_surface_count(m));
	means_sample(m, s);
	const int steps = 60;
	struct report rep = report_to(stderr);
	for (int k = 0; k < steps; k++) {
		enum mps_status st = sim_step(s, &rep);
		if (st != MPS_OK) {
			CHECK(false, "sim_step %d: %s", k + 1, rep.last);
			break;
		}
		means_sample(m, s);
	}
	const double U = s->dom.cfg.u, D = s->dom.cfg.d, dx = config_dx(&s->dom.cfg);
	size_t nx, ny;
	double x0, y0, h;
	means_grid_size(m, &nx, &ny, &x0, &y0, &h);
	int64_t n_samples = 0;
	means_window(m, NULL, NULL, &n_samples, NULL);
	CHECK(n_samples == steps / 2 + 1, "%lld samples in %d steps, every 2 from step 0",
	      (long long)n_samples, steps);
	double eu = 0, ev = 0;
	size_t checked = 0, full = 0, outside = 0, outside_empty = 0;
	for (size_t j = 0; j < ny; j++)
		for (size_t i = 0; i < nx; i++) {
			const double x = x0 + (double)i * h, y = y0 + (double)j * h;
			const int64_t c = means_samples_at(m, i, j);
			if (y < s->dom.geo.y_wall_lo - 2 * dx || y > s->dom.geo.y_wall_hi + 2 * dx) {
				outside++;
				outside_empty += c == 0 && isnan(means_u_at(m, i, j));
				continue;
			}
			if (c == 0 || x < D - 1e-9 || x > s->dom.cfg.length - D + 1e-9)
				continue;
			checked++;
			full += c == n_samples;
			eu = fmax(eu, fabs(means_u_at(m, i, j) / U - 1));
			ev = fmax(ev, fabs(means_value_at(m, MEANS_V, i, j)) / U);
		}
	printf("channel: %zu x %zu probes, %zu checked (%zu with every sample), max |u/U - 1| = "
	       "%.3g, max |v|/U = %.3g\n", nx, ny, checked, full, eu, ev);
	CHECK(checked > 1000 && full == checked, "%zu probes checked, %zu sampled every time",
	      checked, full);
	CHECK(eu < 0.005, "time-mean u = U within 0.5 %% (max |u/U - 1| = %.3g)", eu);
	CHECK(ev < 0.005, "time-mean |v|/U < 0.5 %% (max %.3g)", ev);
	CHECK(outside > 0 && outside_empty == outside,
	      "%zu of %zu probes beyond the walls have no sample and NaN", outside_empty, outside);

	/* (c) state round trip */
	char tmpl[] = "/tmp/test_means.XXXXXX";
	char *dir = mkdtemp(tmpl);
	CHECK(dir != NULL, "mkdtemp");
	if (!dir)
		exit(1);
	char *da = join(dir, "a"), *db = join(dir, "b");
	mkdir(da, 0755), mkdir(db, 0755);
	size_t bytes = means_state_bytes(m);
	CHECK(bytes >= nx * ny * 32, "state holds the sums and counts (%zu bytes)", bytes);
	unsigned char *buf = malloc(bytes + 8), *buf2 = malloc(bytes + 8);
	if (!buf || !buf2)
		abort();
	means_state_save(m, buf);
	struct means *m2 = NULL;
	CHECK(means_create(s, &m2, NULL) == MPS_OK, "means_create (copy)");
	CHECK(means_state_load(m2, buf, bytes - 8, NULL) == MPS_ERR_INPUT,
	      "short state is MPS_ERR_INPUT");
	memcpy(buf2, buf, bytes);
	buf2[8] ^= 1; /* nx */
	CHECK(means_state_load(m2, buf2, bytes, NULL) == MPS_ERR_INPUT,
	      "a state for another grid is MPS_ERR_INPUT");
	CHECK(means_state_load(m2, buf, bytes, NULL) == MPS_OK, "state loads");
	CHECK(write_means(m, s, da) == MPS_OK && write_means(m2, s, db) == MPS_OK, "means_write");
	char *fa = join(da, "means.hdf"), *fb = join(db, "means.hdf");
	char *ca = join(da, "surface_pressure.csv"), *cb = join(db, "surface_pressure.csv");
	char *ta = join(da, "means.hdf.tmp");
	CHECK(same_file(fa, fb), "means.hdf identical after save/load");
	CHECK(same_file(ca, cb), "surface_pressure.csv identical after save/load");
	CHECK(access(ta, F_OK) != 0, "no temporary file left");
	for (int k = 0; k < 4; k++) {
		if (sim_step(s, &rep) != MPS_OK)
			break;
		means_sample(m, s);
		means_sample(m2, s);
	}
	means_state_save(m, buf);
	means_state_save(m2, buf2);
	CHECK(memcmp(buf, buf2, bytes) == 0,
	      "original and loaded copy stay bit-identical sampling on");

	/* (d) the file, read back independently */
	CHECK(write_means(m, s, da) == MPS_OK, "means_write after more samples");
	check_hdf(fa, m);
	size_t len = 0;
	char *csv = slurp(ca, &len);
	CHECK(csv && csv[0] == '#' && strstr(csv, "\nid,x_m,y_m,face,arc_over_d,p_mean_pa,cp_mean,"
						"samples\n") &&
		      csv[len - 1] == '\n' && strchr(strchr(csv, '\n') + 1, '\n') == csv + len - 1,
	      "surface CSV without a body: comment line and header only");
	free(csv);
	if (keep) {
		enum mps_status st = write_means(m, s, keep);
		CHECK(st == MPS_OK, "means_write to %s", keep);
		if (st == MPS_OK)
			printf("left means.hdf and surface_pressure.csv in %s\n", keep);
	}
	unlink(fa), unlink(fb), unlink(ca), unlink(cb);
	rmdir(da), rmdir(db), rmdir(dir);
	free(fa), free(fb), free(ca), free(cb), free(ta), free(da), free(db);
	free(buf), free(buf2);
	means_destroy(&m2);
	means_destroy(&m);
	sim_destroy(&s);
}

/* ---- (e) body surface ------------------------------------------------------------------------ */

static void swap_slots(struct particles *p, size_t a, size_t b)
{
#define SWAP(T, A)                 \
	do {                       \
		T t_ = (A)[a];     \
		(A)[a] = (A)[b];   \
		(A)[b] = t_;       \
	} while (0)
	SWAP(double, p->x);
	SWAP(double, p->y);
	SWAP(double, p->u);
	SWAP(double, p->v);
	SWAP(double, p->p);
	SWAP(double, p->n);
	SWAP(double, p->nx);
	SWAP(double, p->ny);
	SWAP(double, p->depth);
	SWAP(int64_t, p->id);
	SWAP(uint8_t, p->type);
	SWAP(uint8_t, p->wall);
	SWAP(uint8_t, p->out);
#undef SWAP
}

static void test_surface(void)
{
	static const char *const sets[] = {
		"geometry.body=square",  "geometry.d_over_dx=10", "geometry.length=1.0",
		"geometry.height=0.6",   "geometry.centre_x=0.3", "geometry.centre_y=0.3",
		"means.start=0",         "means.every=1",         "mps.p_out=5",
		NULL};
	struct sim *s = make_sim(sets);
	struct particles *p = s->p;
	const struct config *c = &s->dom.cfg;
	const double D = c->d, dx = config_dx(c), xc = c->centre_x, yc = c->centre_y;
	const size_t per = (size_t)lround(c->d_over_dx);
	struct means *m = NULL;
	CHECK(means_create(s, &m, NULL) == MPS_OK, "means_create (body)");
	if (!m)
		exit(1);
	const size_t ns = means_surface_count(m);
	CHECK(ns == 4 * per, "%zu surface particles, want 4 D/dx = %zu", ns, 4 * per);
	size_t on_face[4] = {0, 0, 0, 0}, bad_arc = 0, bad_pos = 0;
	for (size_t k = 0; k < ns; k++) {
		struct means_surface_point pt;
		means_surface_at(m, k, &pt);
		on_face[pt.face & 3]++;
		bad_arc += fabs(pt.arc_over_d - (double)k * dx / D) > 1e-9;
		bad_arc += (size_t)floor(pt.arc_over_d) != (size_t)pt.face;
		/* where the face and arc say the particle is */
		double s_in = (pt.arc_over_d - (double)pt.face) * D, x, y;
		switch (pt.face) {
		case MEANS_FACE_A: x = xc - D / 2, y = yc - D / 2 + s_in; break;
		case MEANS_FACE_B: x = xc - D / 2 + s_in, y = yc + D / 2; break;
		case MEANS_FACE_C: x = xc + D / 2, y = yc + D / 2 - s_in; break;
		default: x = xc + D / 2 - s_in, y = yc - D / 2; break;
		}
		bad_pos += hypot(pt.x - x, pt.y - y) > 1e-9 * D;
	}
	CHECK(on_face[0] == per && on_face[1] == per && on_face[2] == per && on_face[3] == per,
	      "D/dx per face: A %zu, B %zu, C %zu, D %zu", on_face[0], on_face[1], on_face[2],
	      on_face[3]);
	CHECK(bad_arc == 0, "arc positions k dx/D, face = floor(s/D) (%zu bad)", bad_arc);
	CHECK(bad_pos == 0, "positions agree with face and arc (%zu bad)", bad_pos);
	struct means_surface_point corner[4];
	for (size_t f = 0; f < 4; f++)
		means_surface_at(m, f * per, &corner[f]);
	CHECK(fabs(corner[0].x - (xc - D / 2)) < 1e-9 && fabs(corner[0].y - (yc - D / 2)) < 1e-9 &&
		      corner[0].face == MEANS_FACE_A,
	      "front-lower corner at s = 0 on A");
	CHECK(fabs(corner[1].x - (xc - D / 2)) < 1e-9 && fabs(corner[1].y - (yc + D / 2)) < 1e-9 &&
		      corner[1].face == MEANS_FACE_B,
	      "front-upper corner at s = D on B");
	CHECK(fabs(corner[2].x - (xc + D / 2)) < 1e-9 && fabs(corner[2].y - (yc + D / 2)) < 1e-9 &&
		      corner[2].face == MEANS_FACE_C,
	      "rear-upper corner at s = 2 D on C");
	CHECK(fabs(corner[3].x - (xc + D / 2)) < 1e-9 && fabs(corner[3].y - (yc - D / 2)) < 1e-9 &&
		      corner[3].face == MEANS_FACE_D,
	      "rear-lower corner at s = 3 D on D");

	/* pressures by id, through a permutation of the arrays between two samples */
	for (size_t i = 0; i < p->count; i++)
		p->p[i] = 1000.0 + (double)p->id[i];
	means_sample(m, s);
	size_t body[4] = {0}, nb = 0, fluid = SIZE_MAX;
	for (size_t i = 0; i < p->count && (nb < 4 || fluid == SIZE_MAX); i++) {
		if (p->type[i] == MPS_WALL1 && p->wall[i] == MPS_WALL_BODY && nb < 4)
			body[nb++] = i;
		else if (p->type[i] == MPS_FLUID && fluid == SIZE_MAX)
			fluid = i;
	}
	swap_slots(p, body[0], body[3]);
	swap_slots(p, body[1], fluid);
	size_t worst = 0;
	CHECK(neighbours_build(s->nb, p, &worst) == MPS_OK, "rebuild the lists after the swap");
	for (size_t i = 0; i < p->count; i++)
		p->p[i] = 3000.0 + (double)p->id[i];
	s->counters.step = 1;
	means_sample(m, s);
	size_t bad = 0;
	for (size_t k = 0; k < ns; k++) {
		struct means_surface_point pt;
		means_surface_at(m, k, &pt);
		bad += pt.samples != 2 || !same_bits(pt.p_mean, 2000.0 + (double)pt.id);
	}
	CHECK(bad == 0, "surface means follow the ids through the permutation (%zu bad)", bad);

	char tmpl[] = "/tmp/test_means.XXXXXX";
	char *dir = mkdtemp(tmpl);
	CHECK(dir && write_means(m, s, dir) == MPS_OK, "means_write (body)");
	char *cp = join(dir ? dir : "/tmp", "surface_pressure.csv");
	char *hp = join(dir ? dir : "/tmp", "means.hdf");
	size_t len = 0;
	char *csv = slurp(cp, &len);
	CHECK(csv != NULL, "read %s", cp);
	if (csv) {
		char *line = strchr(csv, '\n');
		CHECK(csv[0] == '#' && line &&
			      strstr(csv, "p_ref = output pressure mps.p_out = 5 Pa"),
		      "comment line states p_ref");
		line = line ? line + 1 : csv;
		static const char header[] =
			"id,x_m,y_m,face,arc_over_d,p_mean_pa,cp_mean,samples\n";
		CHECK(strncmp(line, header, sizeof header - 1) == 0, "CSV header");
		size_t rows = 0, bad_rows = 0;
		const double q = 0.5 * c->rho * c->u * c->u;
		for (char *r = strchr(line, '\n'); r && r[1]; r = strchr(r + 1, '\n')) {
			long long id, samples;
			double x, y, arc, pm, cpv;
			char face;
			int got = sscanf(r + 1, "%lld,%lf,%lf,%c,%lf,%lf,%lf,%lld", &id, &x, &y,
					 &face, &arc, &pm, &cpv, &samples);
			struct means_surface_point pt;
			means_surface_at(m, rows < ns ? rows : 0, &pt);
			bad_rows += got != 8 || id != pt.id || !same_bits(x, pt.x) ||
				    !same_bits(arc, pt.arc_over_d) || face != "ABCD"[pt.face & 3] ||
				    !same_bits(pm, pt.p_mean) || samples != 2 ||
				    fabs(cpv - (pm - 5.0) / q) > 1e-12 * fabs(cpv);
			rows++;
		}
		CHECK(rows == ns && bad_rows == 0, "CSV: %zu rows (want %zu), %zu differ", rows, ns,
		      bad_rows);
		free(csv);
	}
	unlink(cp), unlink(hp);
	if (dir)
		rmdir(dir);
	free(cp), free(hp);
	means_destroy(&m);
	sim_destroy(&s);
}

/* ---- (f) probes across sizes -------------------------------------------------------------- */

/* A periodic box at D/dx = 10 with one zone at 20 (|x|, |y| < 1.2 D about the centre), and
 * beside it the same box uniform at 20: f = (x - xc)^2 + (y - yc)^2 in the pressure. A probe
 * inside the zone (as the case gives it), farther than its radius from the edge, sees only
 * fine particles; on the fine lattice, which the zoned layout lays exactly as the uniform
 * run at 20 (docs/method.md 10.6), its Shepard value is the uniform run's to round-off, with
 * the fine radius. With the coarse radius there (the probes before this test) the
 * quadratic's smoothing error, which grows as re_p^2, was 3.3 times the fine run's and the
 * check fails. A probe at the zone's edge mixes the sizes; volume weights keep its error
 * within the uniform coarse lattice's. */
static void test_sizes(void)
{
	static const char *const common[] = {
		"geometry.x_boundary=periodic", "geometry.y_boundary=periodic",
		"flow.initial=uniform",         "geometry.length=0.6",
		"geometry.height=0.6",          "geometry.centre_x=0.3",
		"geometry.centre_y=0.3",        "means.start=0",
		"means.every=1",                NULL};
	const char *zoned[32], *fine[32], *coarse[32];
	size_t k = 0;
	for (; common[k]; k++)
		zoned[k] = fine[k] = coarse[k] = common[k];
	size_t kz = k, kf = k, kc = k;
	zoned[kz++] = "geometry.d_over_dx=10", zoned[kz++] = "resolution.levels=1";
	zoned[kz++] = "resolution.zone1_x0_over_d=-1.2", zoned[kz++] = "resolution.zone1_x1_over_d=1.2";
	zoned[kz++] = "resolution.zone1_y0_over_d=-1.2", zoned[kz++] = "resolution.zone1_y1_over_d=1.2";
	zoned[kz++] = "resolution.transition_over_dx=3.1";
	fine[kf++] = "geometry.d_over_dx=20", coarse[kc++] = "geometry.d_over_dx=10";
	zoned[kz] = fine[kf] = coarse[kc] = NULL;
	struct sim *sims[3] = {make_sim(zoned), make_sim(fine), make_sim(coarse)};
	const double xc = 0.3, yc = 0.3, dxf = 0.005, dxc = 0.01;
	for (int q = 0; q < 3; q++) {
		struct particles *p = sims[q]->p;
		for (size_t i = 0; i < p->count; i++)
			p->p[i] = (p->x[i] - xc) * (p->x[i] - xc) + (p->y[i] - yc) * (p->y[i] - yc);
	}
	/* probes every fine spacing over [-0.2, 0.2] m about the centre, 0.3 dxf off the fine
	 * nodes (no symmetry to hide behind) */
	struct means *m[3];
	for (int q = 0; q < 3; q++) {
		struct config *c = &sims[q]->dom.cfg;
		c->means_dx = dxf;
		c->means_x_min = xc - 0.2 + 0.3 * dxf, c->means_x_max = c->means_x_min + 0.4;
		c->means_y_min = yc - 0.2 + 0.2 * dxf, c->means_y_max = c->means_y_min + 0.4;
		CHECK(means_create(sims[q], &m[q], NULL) == MPS_OK, "means_create (sizes, %d)", q);
		if (!m[q])
			exit(1);
		means_sample(m[q], sims[q]);
	}
	/* the zone as the case gives it (the probes' rule, means.c probe_radius) */
	const struct config *cz = &sims[0]->dom.cfg;
	const double z[4] = {xc + cz->zone_over_d[0][0] * cz->d, xc + cz->zone_over_d[0][1] * cz->d,
			     yc + cz->zone_over_d[0][2] * cz->d, yc + cz->zone_over_d[0][3] * cz->d};
	const double re_f = 2.1 * dxf, re_c = 2.1 * dxc;
	size_t nx, ny;
	double x0, y0, h;
	means_grid_size(m[0], &nx, &ny, &x0, &y0, &h);
	double inner = 0.0, inner_err = 0.0, edge_err = 0.0, coarse_err = 0.0;
	size_t n_inner = 0, n_edge = 0;
	for (size_t j = 0; j < ny; j++)
		for (size_t i = 0; i < nx; i++) {
			const double x = x0 + (double)i * h, y = y0 + (double)j * h;
			const double exact = (x - xc) * (x - xc) + (y - yc) * (y - yc);
			const double got = means_value_at(m[0], MEANS_P, i, j);
			const double in = fmin(fmin(x - z[0], z[1] - x), fmin(y - z[2], z[3] - y));
			coarse_err = fmax(coarse_err, fabs(means_value_at(m[2], MEANS_P, i, j) - exact));
			if (in > re_f + 0.01 * dxf) {
				const double want = means_value_at(m[1], MEANS_P, i, j);
				inner = fmax(inner, fabs(got - want) / fmax(fabs(want), dxf * dxf));
				inner_err = fmax(inner_err, fabs(got - exact));
				n_inner++;
			} else if (fabs(in) < re_c) {
				edge_err = fmax(edge_err, fabs(got - exact));
				n_edge++;
			}
		}
	printf("sizes: %zu probes inside the zone: Shepard of a quadratic as uniform D/dx = 20 to "
	       "%.3g (error %.3g dxf^2); %zu at its edge: error %.3g dxf^2, uniform D/dx = 10 "
	       "%.3g dxf^2\n", n_inner, inner, inner_err / (dxf * dxf), n_edge,
	       edge_err / (dxf * dxf), coarse_err / (dxf * dxf));
	CHECK(n_inner > 1000 && inner < 1e-10,
	      "probes inside the zone as the uniform fine run: %.3g (tol 1e-10, %zu probes)", inner,
	      n_inner);
	CHECK(n_edge > 100 && edge_err <= coarse_err,
	      "probes at the zone's edge within the uniform coarse lattice's error: %.3g against "
	      "%.3g m^2 (%zu probes)", edge_err, coarse_err, n_edge);
	for (int q = 0; q < 3; q++) {
		means_destroy(&m[q]);
		sim_destroy(&sims[q]);
	}
}

int main(int argc, char **argv)
{
	if (argc > 2) {
		fprintf(stderr, "usage: test_means [DIR]\n");
		return 2;
	}
	test_lattice();
	test_channel(argc == 2 ? argv[1] : NULL);
	test_surface();
	test_sizes();
	return unit_report();
}
