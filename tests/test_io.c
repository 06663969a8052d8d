/* test_io.c - VTKHDF snapshots and the .hdf.series index, read back independently.
 *
 * Writes two snapshots of a small particle set (fluid, wall, dummy and ghost particles with
 * distinct known values) and one of ghosts only, reads every file back with the HDF5 C API
 * (not through io_hdf5.c) and checks the layout ParaView 5.11's VTKHDF reader needs, the
 * counts (ghosts left out), every value, and that no temporary file is left. Doubles are
 * compared bit for bit: f64 -> f64 storage is lossless, so the tolerance is zero.
 * Also checks the series text, atomic text replacement and the error paths.
 *
 * usage: test_io [--keep DIR]   (DIR: leave the files there, e.g. for pv_check_output.py) */
#include <errno.h>
#include <hdf5.h>
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "io/io.h"

static int passed, failed;

#define CHECK(cond, ...)                                                      \
	do {                                                                  \
		if (cond) {                                                   \
			passed++;                                             \
		} else {                                                      \
			failed++;                                             \
			fprintf(stderr, "%s:%d: FAIL: ", __FILE__, __LINE__); \
			fprintf(stderr, __VA_ARGS__);                         \
			fputc('\n', stderr);                                  \
		}                                                             \
	} while (0)

static bool same(double a, double b)
{
	return memcmp(&a, &b, sizeof a) == 0;
}

static bool exists(const char *path)
{
	struct stat st;
	return stat(path, &st) == 0;
}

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

/* Read dataset name (rank 1 of d0 elements, or rank 2 of d0 x 3) into buf, checking its
 * shape and that its file type is the expected one. */
static bool read_set(hid_t file, const char *name, hid_t file_type, hid_t mem_type, int rank,
		     hsize_t d0, void *buf)
{
	hsize_t dims[2] = {0, 0};
	hid_t set = H5Dopen2(file, name, H5P_DEFAULT);
	hid_t space = set >= 0 ? H5Dget_space(set) : -1;
	hid_t type = set >= 0 ? H5Dget_type(set) : -1;
	bool ok = space >= 0 && type >= 0 && H5Sget_simple_extent_ndims(space) == rank &&
		  H5Sget_simple_extent_dims(space, dims, NULL) == rank && dims[0] == d0 &&
		  (rank == 1 || dims[1] == 3) && H5Tequal(type, file_type) > 0 &&
		  (d0 == 0 || H5Dread(set, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0);
	CHECK(ok, "%s: missing, wrong shape (%d: %llu x %llu, want %llu) or type, or unreadable",
	      name, rank, (unsigned long long)dims[0], (unsigned long long)dims[1],
	      (unsigned long long)d0);
	if (type >= 0)
		H5Tclose(type);
	if (space >= 0)
		H5Sclose(space);
	if (set >= 0)
		H5Dclose(set);
	return ok;
}

static void check_header(hid_t file)
{
	hid_t root = H5Gopen2(file, "/VTKHDF", H5P_DEFAULT);
	CHECK(root >= 0, "no group /VTKHDF");
	if (root < 0)
		return;
	int version[2] = {-1, -1};
	hsize_t n = 0;
	hid_t attr = H5Aopen(root, "Version", H5P_DEFAULT);
	hid_t space = attr >= 0 ? H5Aget_space(attr) : -1;
	CHECK(space >= 0 && H5Sget_simple_extent_ndims(space) == 1 &&
		      H5Sget_simple_extent_dims(space, &n, NULL) == 1 && n == 2 &&
		      H5Aread(attr, H5T_NATIVE_INT, version) >= 0 && version[0] == 1 &&
		      version[1] == 0,
	      "Version attribute is not int[2] {1, 0} (%d, %d)", version[0], version[1]);
	if (space >= 0)
		H5Sclose(space);
	if (attr >= 0)
		H5Aclose(attr);

	/* What vtkHDFReader 5.11 demands: an ASCII string whose whole storage is the name. */
	char name[33] = "";
	attr = H5Aopen(root, "Type", H5P_DEFAULT);
	hid_t type = attr >= 0 ? H5Aget_type(attr) : -1;
	bool ok = type >= 0 && H5Tget_class(type) == H5T_STRING && H5Tis_variable_str(type) == 0 &&
		  H5Tget_cset(type) == H5T_CSET_ASCII && H5Tget_size(type) == 16 &&
		  H5Aget_storage_size(attr) == 16 && H5Aread(attr, type, name) >= 0;
	CHECK(ok && memcmp(name, "UnstructuredGrid", 16) == 0,
	      "Type attribute is not a fixed 16-byte ASCII \"UnstructuredGrid\" ('%.16s')", name);
	if (type >= 0)
		H5Tclose(type);
	if (attr >= 0)
		H5Aclose(attr);
	H5Gclose(root);
}

/* Read path back and compare it with the non-ghost particles of p, in slot order. */
static void check_snapshot(const char *path, const struct particles *p, double time_s,
			   long step)
{
	char tmp[4096];
	snprintf(tmp, sizeof tmp, "%s.tmp", path);
	CHECK(!exists(tmp), "%s left behind", tmp);
	hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
	CHECK(file >= 0, "%s: cannot open", path);
	if (file < 0)
		return;
	check_header(file);

	size_t n = 0;
	for (size_t i = 0; i < p->count; i++)
		n += p->type[i] != MPS_GHOST;
	size_t m = n + 1;
	double *d = calloc(3 * m, sizeof *d), *e = calloc(3 * m, sizeof *e);
	int64_t *k = calloc(m, sizeof *k);
	uint8_t *b = calloc(m, 1);
	if (!d || !e || !k || !b)
		abort();
	const char *counts[] = {"/VTKHDF/NumberOfPoints", "/VTKHDF/NumberOfCells",
				"/VTKHDF/NumberOfConnectivityIds"};
	for (int c = 0; c < 3; c++)
		if (read_set(file, counts[c], H5T_STD_I64LE, H5T_NATIVE_INT64, 1, 1, k))
			CHECK(k[0] == (int64_t)n, "%s = %lld, want %zu", counts[c], (long long)k[0],
			      n);

	if (read_set(file, "/VTKHDF/Offsets", H5T_STD_I64LE, H5T_NATIVE_INT64, 1, n + 1, k)) {
		bool ok = true;
		for (size_t j = 0; j <= n; j++)
			ok = ok && k[j] == (int64_t)j;
		CHECK(ok, "Offsets are not 0 .. N");
	}
	if (read_set(file, "/VTKHDF/Connectivity", H5T_STD_I64LE, H5T_NATIVE_INT64, 1, n, k)) {
		bool ok = true;
		for (size_t j = 0; j < n; j++)
			ok = ok && k[j] == (int64_t)j;
		CHECK(ok, "Connectivity is not 0 .. N-1");
	}
	if (read_set(file, "/VTKHDF/Types", H5T_STD_U8LE, H5T_NATIVE_UINT8, 1, n, b)) {
		bool ok = true;
		for (size_t j = 0; j < n; j++)
			ok = ok && b[j] == 1;
		CHECK(ok, "Types are not all VTK_VERTEX (1)");
	}

	/* Expected arrays, gathered independently of the writer. */
	size_t j = 0;
	for (size_t i = 0; i < p->count; i++)
		if (p->type[i] != MPS_GHOST) {
			e[3 * j] = p->x[i], e[3 * j + 1] = p->y[i], e[3 * j + 2] = 0.0;
			j++;
		}
	if (read_set(file, "/VTKHDF/Points", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 2, n, d)) {
		bool ok = true;
		for (j = 0; j < 3 * n; j++)
			ok = ok && same(d[j], e[j]);
		CHECK(ok, "%s: Points differ", path);
	}
	j = 0;
	for (size_t i = 0; i < p->count; i++)
		if (p->type[i] != MPS_GHOST) {
			e[3 * j] = p->u[i], e[3 * j + 1] = p->v[i], e[3 * j + 2] = 0.0;
			j++;
		}
	if (read_set(file, "/VTKHDF/PointData/velocity", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 2, n,
		     d)) {
		bool ok = true;
		for (j = 0; j < 3 * n; j++)
			ok = ok && same(d[j], e[j]);
		CHECK(ok, "%s: velocity differs", path);
	}
	const double *scalars[] = {p->p, p->n};
	const char *scalar_names[] = {"/VTKHDF/PointData/pressure",
				      "/VTKHDF/PointData/number_density"};
	for (int c = 0; c < 2; c++)
		if (read_set(file, scalar_names[c], H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, n, d)) {
			bool ok = true;
			j = 0;
			for (size_t i = 0; i < p->count; i++)
				if (p->type[i] != MPS_GHOST)
					ok = ok && same(d[j++], scalars[c][i]);
			CHECK(ok, "%s: %s differs", path, scalar_names[c]);
		}
	if (read_set(file, "/VTKHDF/PointData/id", H5T_STD_I64LE, H5T_NATIVE_INT64, 1, n, k)) {
		bool ok = true;
		j = 0;
		for (size_t i = 0; i < p->count; i++)
			if (p->type[i] != MPS_GHOST)
				ok = ok && k[j++] == p->id[i];
		CHECK(ok, "%s: id differs", path);
	}
	const uint8_t *bytes[] = {p->type, p->out};
	const char *byte_names[] = {"/VTKHDF/PointData/type", "/VTKHDF/PointData/outlet_band"};
	for (int c = 0; c < 2; c++)
		if (read_set(file, byte_names[c], H5T_STD_U8LE, H5T_NATIVE_UINT8, 1, n, b)) {
			bool ok = true;
			j = 0;
			for (size_t i = 0; i < p->count; i++)
				if (p->type[i] != MPS_GHOST)
					ok = ok && b[j++] == bytes[c][i];
			CHECK(ok, "%s: %s differs", path, byte_names[c]);
		}
	if (read_set(file, "/VTKHDF/FieldData/TimeValue", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, 1,
		     d))
		CHECK(same(d[0], time_s), "TimeValue %.17g, want %.17g", d[0], time_s);
	if (read_set(file, "/VTKHDF/FieldData/Step", H5T_STD_I64LE, H5T_NATIVE_INT64, 1, 1, k))
		CHECK(k[0] == step, "Step %lld, want %ld", (long long)k[0], step);
	free(d), free(e), free(k), free(b);
	CHECK(H5Fclose(file) >= 0, "%s: close", path);
}

/* The whole of a small file as a string, or NULL. */
static char *slurp(const char *path)
{
	FILE *f = fopen(path, "rb");
	char *s = f ? calloc(1, 1 << 16) : NULL;
	if (s && fread(s, 1, (1 << 16) - 1, f) == 0 && ferror(f)) {
		free(s);
		s = NULL;
	}
	if (f)
		fclose(f);
	return s;
}

/* Seven slots: ghosts at 1 and 5 (interleaved, so a writer that ignores type shows), one
 * particle of each other kind, non-trivial ids and values with inexact binary fractions. */
static struct particles *make_set(void)
{
	static const uint8_t types[] = {MPS_FLUID, MPS_GHOST, MPS_WALL1, MPS_FLUID,
					MPS_DUMMY, MPS_GHOST, MPS_FLUID};
	struct particles *p = NULL;
	if (particles_create(8, &p) != MPS_OK)
		abort();
	for (size_t i = 0; i < sizeof types; i++) {
		size_t s;
		if (particles_add(p, 0.1 * (double)i, -0.3 + 0.7 * (double)i, types[i],
				  types[i] == MPS_FLUID ? MPS_WALL_NONE : MPS_WALL_SIDE,
				  &s) != MPS_OK)
			abort();
		p->u[s] = 1.0 / 3.0 + (double)i;
		p->v[s] = -2.0 / 7.0 * (double)i;
		p->p[s] = 101.325 * (double)i - 50.0;
		p->n[s] = 6.0 + 0.01 * (double)i;
		p->id[s] = 1000 + 17 * (int64_t)i;
		p->out[s] = i == 6;
	}
	return p;
}

int main(int argc, char **argv)
{
	char tmpl[] = "/tmp/test_io.XXXXXX";
	const char *dir = NULL;
	bool keep = argc == 3 && strcmp(argv[1], "--keep") == 0;
	if (keep) {
		dir = argv[2];
		if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
			perror(dir);
			return 2;
		}
	} else if (argc != 1) {
		fprintf(stderr, "usage: %s [--keep DIR]\n", argv[0]);
		return 2;
	} else if (!(dir = mkdtemp(tmpl))) {
		perror("mkdtemp");
		return 2;
	}
	char *s0 = join(dir, "particles_000000.hdf"), *s1 = join(dir, "particles_000001.hdf");
	char *s2 = join(dir, "empty.hdf"), *series = join(dir, "particles.hdf.series");
	char *text = join(dir, "note.txt");
	struct particles *p = make_set();

	CHECK(io_write_snapshot(s0, p, 0.25, 10, NULL) == MPS_OK, "write %s", s0);
	check_snapshot(s0, p, 0.25, 10);
	/* Second step: both ghosts come back (fluid, wall) and one fluid is parked: 6 points. */
	p->type[1] = MPS_FLUID, p->type[3] = MPS_GHOST, p->type[5] = MPS_WALL1;
	p->x[1] = 2.5, p->u[6] = -4.0;
	CHECK(io_write_snapshot(s1, p, 1.0 / 3.0, 20, NULL) == MPS_OK, "write %s", s1);
	check_snapshot(s1, p, 1.0 / 3.0, 20);
	/* Overwrite an existing file; then a set of ghosts only: an empty but valid grid. */
	CHECK(io_write_snapshot(s1, p, 1.0 / 3.0, 20, NULL) == MPS_OK, "rewrite %s", s1);
	check_snapshot(s1, p, 1.0 / 3.0, 20);
	struct particles *ghosts = make_set();
	memset(ghosts->type, MPS_GHOST, ghosts->count);
	CHECK(io_write_snapshot(s2, ghosts, 0.0, 0, NULL) == MPS_OK, "write %s", s2);
	check_snapshot(s2, ghosts, 0.0, 0);
	particles_destroy(&ghosts);

	const char *names[] = {"particles_000000.hdf", "particles_000001.hdf"};
	const double times[] = {0.25, 1.0 / 3.0};
	CHECK(io_write_series(series, names, times, 2, NULL) == MPS_OK, "write %s", series);
	char *got = slurp(series);
	const char *want = "{\"file-series-version\": \"1.0\", \"files\": [\n"
			   "  {\"name\": \"particles_000000.hdf\", \"time\": 0.25},\n"
			   "  {\"name\": \"particles_000001.hdf\", \"time\": 0.33333333333333331}\n"
			   "]}\n";
	CHECK(got && strcmp(got, want) == 0, "series text:\n%s\nwant:\n%s", got ? got : "", want);
	free(got);
	char stale[4096];
	snprintf(stale, sizeof stale, "%s.tmp", series);
	CHECK(!exists(stale), "%s left behind", stale);

	/* Escaping, the empty series, and a replaced text file. */
	const char *odd[] = {"a\"b\\c\n.hdf"};
	CHECK(io_write_series(text, odd, times, 1, NULL) == MPS_OK, "write odd series");
	got = slurp(text);
	CHECK(got && strstr(got, "\"a\\\"b\\\\c\\u000a.hdf\""), "escaping: %s", got ? got : "");
	free(got);
	CHECK(io_write_series(text, NULL, NULL, 0, NULL) == MPS_OK, "write empty series");
	got = slurp(text);
	CHECK(got && strcmp(got, "{\"file-series-version\": \"1.0\", \"files\": []}\n") == 0,
	      "empty series: %s", got ? got : "");
	free(got);
	CHECK(io_write_text_atomic(text, "abc", 3, NULL) == MPS_OK, "text replace");
	got = slurp(text);
	CHECK(got && strcmp(got, "abc") == 0, "text after replace: '%s'", got ? got : "");
	free(got);

	/* Errors: a missing folder and a non-finite time are reported, nothing is left. */
	struct report rep = report_to(NULL);
	char *bad = join(dir, "no/such/dir/x.hdf");
	CHECK(io_write_snapshot(bad, p, 0.0, 0, &rep) == MPS_ERR_SYSTEM,
	      "snapshot into missing folder");
	CHECK(strstr(rep.last, "no/such/dir/x.hdf") != NULL, "message names the file: %s", rep.last);
	CHECK(io_write_text_atomic(bad, "x", 1, &rep) == MPS_ERR_SYSTEM, "text into missing folder");
	CHECK(strstr(rep.last, "no/such/dir/x.hdf") && strstr(rep.last, "No such file"),
	      "message names the file and the reason: %s", rep.last);
	const double nan_time[] = {NAN};
	CHECK(io_write_series(text, names, nan_time, 1, &rep) != MPS_OK, "NaN time accepted");
	CHECK(rep.count == 3, "three failures reported (%u)", rep.count);
	got = slurp(text);
	CHECK(got && strcmp(got, "abc") == 0, "failed series replaced the old file");
	free(got);
	free(bad);
	H5E_auto2_t func;
	void *data;
	CHECK(H5Eget_auto2(H5E_DEFAULT, &func, &data) >= 0 && func, "HDF5 error printing not restored");

	particles_destroy(&p);
	if (!keep) {
		remove(s0), remove(s1), remove(s2), remove(series), remove(text);
		CHECK(rmdir(dir) == 0, "%s: not empty after the test", dir);
	}
	free(s0), free(s1), free(s2), free(series), free(text);
	printf("%d passed, %d failed\n", passed, failed);
	return failed ? 1 : 0;
}
