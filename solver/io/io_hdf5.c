/* io_hdf5.c - particle snapshots as VTKHDF 1.0 UnstructuredGrid files of vertex cells.
 *
 * Format: VTK's "VTKHDF File Format" (VTK Documentation/Doxygen/VTKHDFFileFormat.md), as read
 * by ParaView 5.11's vtkHDFReader (IO/HDF/vtkHDFReaderImplementation.cxx):
 *   /VTKHDF                  attrs Version = int32[2] {1, 0}, Type = "UnstructuredGrid"
 *     NumberOfPoints[1], NumberOfCells[1], NumberOfConnectivityIds[1]       (int64, 1 piece)
 *     Points[N][3] (m, f64), Offsets[N+1], Connectivity[N] (int64), Types[N] (uint8, 1 = vertex)
 *     PointData/  velocity[N][3] (m/s), pressure[N] (Pa), number_density[N] (-),
 *                 type[N] (uint8, enum mps_type), id[N] (int64), outlet_band[N] (uint8, 0/1)
 *     FieldData/  TimeValue[1] (s, f64), Step[1] (int64)
 * The reader takes the Type attribute's length from H5Aget_storage_size and compares all of
 * it with the type name, so Type is a fixed-length ASCII string of exactly 16 bytes with no
 * terminating NUL (what h5py writes for np.bytes_). Checked with Debian's 5.11: a 17-byte
 * NUL-terminated Type gives "Unknown data set type", a variable-length one is not read.
 *
 * HDF5 itself allocates while writing, so this writer allocates one scratch buffer per call
 * as well (freed before it returns). HDF5's automatic error printing is switched off during
 * the call (and restored: ParaView shares the library in-process) and the innermost HDF5
 * message is reported instead, once, naming the file. */
#include <hdf5.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "io/io.h"

#define VTK_VERTEX 1 /* VTK cell type of a single point */
#define MSG_SIZE 256

struct writer {
	const char *path; /* final path, for messages */
	bool failed;      /* a message has been reported */
	struct report *r; /* where the message goes */
	hid_t gcpl, dcpl; /* group and dataset creation properties (images: no modification times) */
};

/* The innermost HDF5 error: where and what, up to the first ':' or line end (the file
 * driver's details follow there: time, descriptor, buffer), and the system's errno when the
 * driver names one ("errno = 28"). */
struct hdf5_error {
	char msg[MSG_SIZE];
	int sys_errno; /* 0: none named */
};

/* H5Ewalk callback: keep the innermost (first, walking upward) description. */
static herr_t innermost(unsigned n, const H5E_error2_t *err, void *data)
{
	struct hdf5_error *e = data;
	if (n == 0 && err->desc) {
		const int k = (int)strcspn(err->desc, ":\n");
		snprintf(e->msg, sizeof e->msg, "%s: %.*s", err->func_name, k, err->desc);
		const char *no = strstr(err->desc, "errno = ");
		if (no)
			e->sys_errno = atoi(no + strlen("errno = "));
	}
	return 0;
}

/* Report a failed HDF5 call; call it before any other HDF5 call clears the error stack. */
static bool fail(struct writer *w, const char *what)
{
	struct hdf5_error e = {"no HDF5 error message", 0};
	if (!w->failed) {
		H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost, &e);
		if (e.sys_errno > 0)
			report_fail(w->r, MPS_ERR_SYSTEM, "%s: cannot write %s: %s (HDF5: %s)",
				    w->path, what, strerror(e.sys_errno), e.msg);
		else
			report_fail(w->r, MPS_ERR_SYSTEM, "%s: cannot write %s: HDF5: %s", w->path,
				    what, e.msg);
	}
	H5Eclear2(H5E_DEFAULT);
	w->failed = true;
	return false;
}

/* Create dataset name[n] (or name[n][3] when three) in loc and write data into it. */
static bool put(struct writer *w, hid_t loc, const char *name, hid_t file_type, hid_t mem_type,
		hsize_t n, bool three, const void *data)
{
	const hsize_t dims[2] = {n, 3};
	hid_t space = H5Screate_simple(three ? 2 : 1, dims, NULL);
	if (space < 0)
		return fail(w, name);
	hid_t set = H5Dcreate2(loc, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
	bool ok = set >= 0 && H5Dwrite(set, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0;
	if (!ok)
		fail(w, name);
	if (set >= 0 && H5Dclose(set) < 0 && ok)
		ok = fail(w, name);
	if (H5Sclose(space) < 0 && ok)
		ok = fail(w, name);
	return ok;
}

static bool put_i64(struct writer *w, hid_t loc, const char *name, hsize_t n, const int64_t *v)
{
	return put(w, loc, name, H5T_STD_I64LE, H5T_NATIVE_INT64, n, false, v);
}

static bool put_f64(struct writer *w, hid_t loc, const char *name, hsize_t n, bool three,
		    const double *v)
{
	return put(w, loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, n, three, v);
}

static bool put_u8(struct writer *w, hid_t loc, const char *name, hsize_t n, const uint8_t *v)
{
	return put(w, loc, name, H5T_STD_U8LE, H5T_NATIVE_UINT8, n, false, v);
}

/* Create attribute name on loc (a scalar when n is 0, else n elements) and write data. */
static bool put_attr(struct writer *w, hid_t loc, const char *name, hid_t file_type,
		     hid_t mem_type, hsize_t n, const void *data)
{
	hid_t space = n ? H5Screate_simple(1, &n, NULL) : H5Screate(H5S_SCALAR);
	if (space < 0)
		return fail(w, name);
	hid_t attr = H5Acreate2(loc, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT);
	bool ok = attr >= 0 && H5Awrite(attr, mem_type, data) >= 0;
	if (!ok)
		fail(w, name);
	if (attr >= 0 && H5Aclose(attr) < 0 && ok)
		ok = fail(w, name);
	if (H5Sclose(space) < 0 && ok)
		ok = fail(w, name);
	return ok;
}

/* The root attributes: Version int32[2] and Type, the data set type as a fixed-length ASCII
 * string of exactly its length, unterminated (ParaView 5.11 compares the whole stored length). */
static bool put_header(struct writer *w, hid_t root, const char *name)
{
	static const int version[2] = {1, 0};
	if (!put_attr(w, root, "Version", H5T_STD_I32LE, H5T_NATIVE_INT, 2, version))
		return false;
	hid_t str = H5Tcopy(H5T_C_S1);
	bool ok = str >= 0 && H5Tset_size(str, strlen(name)) >= 0 &&
		  H5Tset_strpad(str, H5T_STR_NULLPAD) >= 0 && H5Tset_cset(str, H5T_CSET_ASCII) >= 0;
	if (!ok)
		fail(w, "string type for Type");
	ok = ok && put_attr(w, root, "Type", str, str, 0, name);
	if (str >= 0 && H5Tclose(str) < 0 && ok)
		ok = fail(w, "string type for Type");
	return ok;
}

/* Everything under /VTKHDF for the n particles at slots idx[0 .. n-1]; buf holds at least
 * max(3 n, n + 1) doubles or int64s (it is reused for each array in turn). */
static bool put_grid(struct writer *w, hid_t root, const struct particles *p,
		     const size_t *idx, size_t n, double time_s, long step, void *buf)
{
	double *d = buf;
	int64_t *k = buf;
	uint8_t *b = buf;
	const int64_t cells = (int64_t)n, step64 = step;
	size_t j;
	bool ok = put_header(w, root, "UnstructuredGrid") && put_i64(w, root, "NumberOfPoints", 1, &cells) &&
		  put_i64(w, root, "NumberOfCells", 1, &cells) &&
		  put_i64(w, root, "NumberOfConnectivityIds", 1, &cells);
	for (j = 0; j <= n; j++)
		k[j] = (int64_t)j;
	ok = ok && put_i64(w, root, "Offsets", n + 1, k) && put_i64(w, root, "Connectivity", n, k);
	memset(b, VTK_VERTEX, n);
	ok = ok && put_u8(w, root, "Types", n, b);
	for (j = 0; j < n; j++) {
		d[3 * j] = p->x[idx[j]];
		d[3 * j + 1] = p->y[idx[j]];
		d[3 * j + 2] = 0.0;
	}
	ok = ok && put_f64(w, root, "Points", n, true, d);

	hid_t pd = ok ? H5Gcreate2(root, "PointData", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT) : -1;
	if (ok && pd < 0)
		ok = fail(w, "group /VTKHDF/PointData");
	for (j = 0; j < n; j++) {
		d[3 * j] = p->u[idx[j]];
		d[3 * j + 1] = p->v[idx[j]];
		d[3 * j + 2] = 0.0;
	}
	ok = ok && put_f64(w, pd, "velocity", n, true, d);
	for (j = 0; j < n; j++)
		d[j] = p->p[idx[j]];
	ok = ok && put_f64(w, pd, "pressure", n, false, d);
	for (j = 0; j < n; j++)
		d[j] = p->n[idx[j]];
	ok = ok && put_f64(w, pd, "number_density", n, false, d);
	for (j = 0; j < n; j++)
		d[j] = p->l[idx[j]];
	ok = ok && put_f64(w, pd, "size", n, false, d);
	for (j = 0; j < n; j++)
		k[j] = p->id[idx[j]];
	ok = ok && put_i64(w, pd, "id", n, k);
	for (j = 0; j < n; j++)
		b[j] = p->type[idx[j]];
	ok = ok && put_u8(w, pd, "type", n, b);
	for (j = 0; j < n; j++)
		b[j] = p->out[idx[j]];
	ok = ok && put_u8(w, pd, "outlet_band", n, b);
	if (pd >= 0 && H5Gclose(pd) < 0 && ok)
		ok = fail(w, "group /VTKHDF/PointData");

	hid_t fd = ok ? H5Gcreate2(root, "FieldData", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT) : -1;
	if (ok && fd < 0)
		ok = fail(w, "group /VTKHDF/FieldData");
	ok = ok && put_f64(w, fd, "TimeValue", 1, false, &time_s) &&
	     put_i64(w, fd, "Step", 1, &step64);
	if (fd >= 0 && H5Gclose(fd) < 0 && ok)
		ok = fail(w, "group /VTKHDF/FieldData");
	return ok;
}

enum mps_status io_write_snapshot(const char *path, const struct particles *p, double time_s,
				  long step, struct report *r)
{
	struct writer w = {path, false, r, H5P_DEFAULT, H5P_DEFAULT};
	size_t len = strlen(path), n = 0;
	char *tmp = malloc(len + sizeof ".tmp");
	size_t *idx = malloc(sizeof *idx * (p->count + 1));
	void *buf = malloc(sizeof(double) * (3 * p->count + 1));
	if (!tmp || !idx || !buf) {
		free(tmp);
		free(idx);
		free(buf);
		return report_fail(r, MPS_ERR_SYSTEM, "%s: out of memory for a snapshot of %zu "
				   "particles", path, p->count);
	}
	memcpy(tmp, path, len);
	memcpy(tmp + len, ".tmp", sizeof ".tmp");
	for (size_t i = 0; i < p->count; i++)
		if (p->type[i] != MPS_GHOST)
			idx[n++] = i;

	H5E_auto2_t old_func;
	void *old_data;
	bool quiet = H5Eget_auto2(H5E_DEFAULT, &old_func, &old_data) >= 0 &&
		     H5Eset_auto2(H5E_DEFAULT, NULL, NULL) >= 0;
	bool ok = true;
	hid_t file = H5Fcreate(tmp, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), root = -1;
	if (file < 0)
		ok = fail(&w, "temporary file (H5Fcreate)");
	else if ((root = H5Gcreate2(file, "VTKHDF", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)) < 0)
		ok = fail(&w, "group /VTKHDF");
	ok = ok && put_grid(&w, root, p, idx, n, time_s, step, buf);
	if (root >= 0 && H5Gclose(root) < 0 && ok)
		ok = fail(&w, "group /VTKHDF");
	if (file >= 0 && H5Fclose(file) < 0 && ok)
		ok = fail(&w, "file (H5Fclose)");
	if (quiet)
		H5Eset_auto2(H5E_DEFAULT, old_func, old_data);
	free(idx);
	free(buf);

	enum mps_status s = MPS_ERR_SYSTEM;
	if (ok)
		s = io_commit_file(tmp, path, r);
	else
		unlink(tmp); /* also what a failed H5Fcreate left */
	free(tmp);
	return s;
}

/* ---- VTKHDF ImageData (the time-mean grid, means.c) ---- */

/* Dataset name[2][ny][nx] in loc: both z layers from the nx ny values of a. */
static bool put_layered(struct writer *w, hid_t loc, const struct io_image_array *a, size_t nx,
		       size_t ny, void *scratch)
{
	const size_t n = nx * ny;
	const hsize_t dims[3] = {2, ny, nx};
	const bool is_int = a->i64 != NULL;
	const size_t size = is_int ? sizeof(int64_t) : sizeof(double);
	memcpy(scratch, is_int ? (const void *)a->i64 : (const void *)a->f64, n * size);
	memcpy((char *)scratch + n * size, scratch, n * size);
	hid_t space = H5Screate_simple(3, dims, NULL);
	if (space < 0)
		return fail(w, a->name);
	hid_t set = H5Dcreate2(loc, a->name, is_int ? H5T_STD_I64LE : H5T_IEEE_F64LE, space,
			       H5P_DEFAULT, w->dcpl, H5P_DEFAULT);
	bool ok = set >= 0 && H5Dwrite(set, is_int ? H5T_NATIVE_INT64 : H5T_NATIVE_DOUBLE, H5S_ALL,
				       H5S_ALL, H5P_DEFAULT, scratch) >= 0;
	if (!ok)
		fail(w, a->name);
	if (set >= 0 && H5Dclose(set) < 0 && ok)
		ok = fail(w, a->name);
	if (H5Sclose(space) < 0 && ok)
		ok = fail(w, a->name);
	return ok;
}

static bool image_contents(struct writer *w, hid_t file, size_t nx, size_t ny, double x0,
			   double y0, double h, const struct io_image_array *arrays, size_t narrays,
			   const struct io_image_attr *attrs, size_t nattrs, void *scratch)
{
	static const double direction[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
	const int64_t extent[6] = {0, (int64_t)nx - 1, 0, (int64_t)ny - 1, 0, 1};
	const double origin[3] = {x0, y0, -0.5 * h}, spacing[3] = {h, h, h};
	hid_t root = H5Gcreate2(file, "VTKHDF", H5P_DEFAULT, w->gcpl, H5P_DEFAULT);
	if (root < 0)
		return fail(w, "group /VTKHDF");
	bool ok = put_header(w, root, "ImageData") &&
		  put_attr(w, root, "WholeExtent", H5T_STD_I64LE, H5T_NATIVE_INT64, 6, extent) &&
		  put_attr(w, root, "Origin", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 3, origin) &&
		  put_attr(w, root, "Spacing", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 3, spacing) &&
		  put_attr(w, root, "Direction", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 9, direction);
	for (size_t k = 0; ok && k < nattrs; k++)
		ok = attrs[k].is_int ? put_attr(w, root, attrs[k].name, H5T_STD_I64LE,
					       H5T_NATIVE_INT64, 1, &attrs[k].i64)
				     : put_attr(w, root, attrs[k].name, H5T_IEEE_F64LE,
					       H5T_NATIVE_DOUBLE, 1, &attrs[k].f64);
	hid_t pd = ok ? H5Gcreate2(root, "PointData", H5P_DEFAULT, w->gcpl, H5P_DEFAULT) : -1;
	if (ok && pd < 0)
		ok = fail(w, "group /VTKHDF/PointData");
	for (size_t k = 0; ok && k < narrays; k++)
		ok = put_layered(w, pd, &arrays[k], nx, ny, scratch);
	if (pd >= 0 && H5Gclose(pd) < 0 && ok)
		ok = fail(w, "group /VTKHDF/PointData");
	if (H5Gclose(root) < 0 && ok)
		ok = fail(w, "group /VTKHDF");
	return ok;
}

/* Write an nx x ny image (nodes x0 + i h, y0 + j h) as VTKHDF ImageData to path, atomically.
 * scratch holds 2 nx ny doubles. */
enum mps_status io_write_image(const char *path, size_t nx, size_t ny, double x0, double y0,
				   double h, const struct io_image_array *arrays, size_t narrays,
				   const struct io_image_attr *attrs, size_t nattrs, void *scratch,
				   struct report *r)
{
	struct writer w = {path, false, r, -1, -1}; /* creation properties set below */
	size_t len = strlen(path);
	char *tmp = malloc(len + sizeof ".tmp");
	if (!tmp)
		return report_fail(r, MPS_ERR_SYSTEM, "%s: out of memory", path);
	memcpy(tmp, path, len);
	memcpy(tmp + len, ".tmp", sizeof ".tmp");

	H5E_auto2_t old_func;
	void *old_data;
	bool quiet = H5Eget_auto2(H5E_DEFAULT, &old_func, &old_data) >= 0 &&
		     H5Eset_auto2(H5E_DEFAULT, NULL, NULL) >= 0;
	bool ok = true;
	w.gcpl = H5Pcreate(H5P_GROUP_CREATE);
	w.dcpl = H5Pcreate(H5P_DATASET_CREATE);
	if (w.gcpl < 0 || w.dcpl < 0 || H5Pset_obj_track_times(w.gcpl, 0) < 0 ||
	    H5Pset_obj_track_times(w.dcpl, 0) < 0)
		ok = fail(&w, "creation properties");
	hid_t file = ok ? H5Fcreate(tmp, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT) : -1;
	if (ok && file < 0)
		ok = fail(&w, "temporary file (H5Fcreate)");
	ok = ok && image_contents(&w, file, nx, ny, x0, y0, h, arrays, narrays, attrs, nattrs,
				  scratch);
	if (file >= 0 && H5Fclose(file) < 0 && ok)
		ok = fail(&w, "file (H5Fclose)");
	if (w.gcpl >= 0)
		H5Pclose(w.gcpl);
	if (w.dcpl >= 0)
		H5Pclose(w.dcpl);
	if (quiet)
		H5Eset_auto2(H5E_DEFAULT, old_func, old_data);

	enum mps_status st = MPS_ERR_SYSTEM;
	if (ok)
		st = io_commit_file(tmp, path, r);
	else
		unlink(tmp); /* also what a failed H5Fcreate left */
	free(tmp);
	return st;
}
