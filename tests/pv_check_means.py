#!/usr/bin/pvpython
"""pv_check_means.py - check that ParaView reads the time-mean grid (means.hdf) as written.

usage: pv_check_means.py DIR
  DIR holds means.hdf (as tests/test_means DIR leaves it, or a run's output folder).
  Runs under Debian's pvpython (package paraview); no display is needed. Reads the file first
  with h5py (an HDF5 reader independent of VTK), then opens it the way a user would
  (paraview.simple.OpenDataFile, which picks the VTKHDF reader), and checks:
    - h5py: the VTKHDF ImageData layout (Type, WholeExtent {0, nx-1, 0, ny-1, 0, 1}, Origin,
      Spacing, Direction; PointData u_mean, v_mean, p_mean, samples of shape [2][ny][nx]
      with both z layers equal; u_mean NaN exactly where samples == 0; the window
      attributes t_start <= t_end, n_samples > 0);
    - ParaView: the reader is VTKHDFReader and gives a vtkImageData of dimensions
      (nx, ny, 2) with the same origin and spacing; the four point arrays are there with
      2 nx ny tuples of one component; each array's values equal h5py's in C order (VTK's
      point index i + nx (j + ny k)), NaN for NaN; u_mean's range from ParaView (data array
      and reader proxy) equals h5py's nanmin/nanmax exactly; sample point coordinates are
      (x0 + i h, y0 + j h, z0 + k h).
  Prints one line per check; exit 0 when all pass, 1 when any fails, 2 on bad usage.
"""
import os
import sys

ARRAYS = ("u_mean", "v_mean", "p_mean", "samples")

failures = 0


def check(ok, what):
    global failures
    print(("PASS " if ok else "FAIL ") + what)
    if not ok:
        failures += 1
    return bool(ok)


def read_h5(path):
    # Read before ParaView is imported and in its own short-lived handle: Debian's h5py uses
    # the serial libhdf5, ParaView the OpenMPI one.
    import h5py
    import numpy as np
    with h5py.File(path, "r") as f:
        g = f["VTKHDF"]
        attrs = {k: g.attrs[k] for k in g.attrs}
        type_id = g.attrs.get_id("Type")
        type_size = type_id.get_type().get_size()
        arrays = {a: np.array(g["PointData"][a]) for a in ARRAYS if a in g["PointData"]}
        groups = list(g.keys())
    return attrs, type_size, arrays, groups


def main(argv):
    if len(argv) != 2:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    path = os.path.join(argv[1], "means.hdf")
    try:
        attrs, type_size, h5, groups = read_h5(path)
    except Exception as e:  # h5py missing or a broken file: say which
        check(False, "h5py read of %s: %s: %s" % (path, type(e).__name__, e))
        return 1

    import numpy as np

    kind = attrs.get("Type")
    check(kind == b"ImageData" and type_size == 9,
          "Type %r, %d bytes (fixed, no NUL)" % (kind, type_size))
    check(list(attrs.get("Version", [])) == [1, 0], "Version %s" % list(attrs.get("Version", [])))
    ext = [int(v) for v in attrs["WholeExtent"]]
    nx, ny = ext[1] + 1, ext[3] + 1
    check(ext[0] == 0 and ext[2] == 0 and ext[4] == 0 and ext[5] == 1,
          "WholeExtent %s: %d x %d nodes, two z layers" % (ext, nx, ny))
    origin = [float(v) for v in attrs["Origin"]]
    spacing = [float(v) for v in attrs["Spacing"]]
    check(len(origin) == 3 and len(spacing) == 3 and spacing[0] > 0 and spacing[0] == spacing[1],
          "Origin %s, Spacing %s" % (origin, spacing))
    check(np.array_equal(np.asarray(attrs["Direction"], float).reshape(3, 3), np.eye(3)),
          "Direction is the identity")
    check("FieldData" not in groups, "no FieldData group (ParaView 5.11 fails on it)")
    t0, t1, ns = float(attrs["t_start"][0]), float(attrs["t_end"][0]), int(attrs["n_samples"][0])
    check(ns > 0 and t0 <= t1, "window %.17g .. %.17g s, %d samples" % (t0, t1, ns))
    for a in ARRAYS:
        if check(a in h5 and h5[a].shape == (2, ny, nx),
                 "h5py %s shape %s" % (a, h5[a].shape if a in h5 else None)):
            check(np.array_equal(h5[a][0], h5[a][1], equal_nan=True), "h5py %s: layers equal" % a)
    if failures:
        return 1
    empty = h5["samples"] == 0
    check(np.array_equal(np.isnan(h5["u_mean"]), empty),
          "u_mean NaN exactly at the %d nodes without samples" % (int(empty.sum()) // 2))
    if not check(np.isfinite(h5["u_mean"]).any(), "some probes have samples"):
        return 1
    h5_range = (float(np.nanmin(h5["u_mean"])), float(np.nanmax(h5["u_mean"])))

    from paraview.simple import Delete, OpenDataFile
    from vtkmodules.util.numpy_support import vtk_to_numpy

    reader = OpenDataFile(path)
    if not check(reader is not None, "OpenDataFile(%s)" % path):
        return 1
    check(type(reader).__name__ == "VTKHDFReader", "reader is %s" % type(reader).__name__)
    reader.UpdatePipeline()
    data = reader.GetClientSideObject().GetOutputDataObject(0)
    check(data is not None and data.GetClassName() == "vtkImageData",
          "output is %s" % (data.GetClassName() if data is not None else None))
    dims = data.GetDimensions()
    check(tuple(dims) == (nx, ny, 2), "dimensions %s, want (%d, %d, 2)" % (dims, nx, ny))
    check(list(data.GetOrigin()) == origin and list(data.GetSpacing()) == spacing,
          "origin %s, spacing %s as in the file" % (data.GetOrigin(), data.GetSpacing()))
    pd = data.GetPointData()
    for a in ARRAYS:
        arr = pd.GetArray(a)
        if not check(arr is not None and arr.GetNumberOfTuples() == 2 * nx * ny and
                     arr.GetNumberOfComponents() == 1,
                     "point array %s: %s tuples x %s" %
                     (a, arr.GetNumberOfTuples() if arr else None,
                      arr.GetNumberOfComponents() if arr else None)):
            continue
        v = vtk_to_numpy(arr)
        check(np.array_equal(v, h5[a].ravel(), equal_nan=True),
              "%s: ParaView's values equal h5py's in C order (x fastest)" % a)
    u = pd.GetArray("u_mean")
    if u is not None:
        pv_range = tuple(u.GetRange())
        check(pv_range == h5_range,
              "u_mean range %r from ParaView, %r from h5py" % (pv_range, h5_range))
        proxy_range = tuple(reader.PointData["u_mean"].GetRange())
        check(proxy_range == h5_range, "u_mean range %r from the reader proxy" % (proxy_range,))
    for (i, j, k) in ((0, 0, 0), (nx - 1, 0, 0), (0, ny - 1, 1), (nx // 2, ny // 3, 1)):
        want = (origin[0] + i * spacing[0], origin[1] + j * spacing[1], origin[2] + k * spacing[2])
        got = data.GetPoint(i + nx * (j + ny * k))
        check(max(abs(g - w) for g, w in zip(got, want)) <= 1e-12 * max(1.0, max(map(abs, want))),
              "point (%d, %d, %d) at %s, want %s" % (i, j, k, got, want))

    # Close the file while HDF5 is still up (see pv_check_output.py).
    Delete(reader)
    del reader, data
    print("%s: %d check(s) failed" % (path, failures) if failures
          else "%s: all checks passed" % path)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
