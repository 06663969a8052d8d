#!/usr/bin/pvpython
"""pv_check_output.py - check that ParaView reads a run's particle output as written.

usage: pv_check_output.py OUTDIR
  Runs under Debian's pvpython (package paraview) or /usr/bin/python3 with python3-paraview;
  no display is needed. Opens OUTDIR/particles.hdf.series the way a user would
  (paraview.simple.OpenDataFile, which picks the VTKHDF reader) and checks:
    - the reader's TimestepValues equal the times in the series JSON (relative 1e-12);
    - at the first and last time step: the point arrays velocity, pressure, number_density,
      type and id exist; the number of points equals NumberOfPoints read from that step's
      file with h5py (an HDF5 reader independent of VTK); ids are unique and the same set
      h5py reads; no ghost (type 3) is present; velocity, pressure and number_density are
      finite; the FieldData TimeValue equals the series time.
  Prints one line per check; exit 0 when all pass, 1 when any fails, 2 on bad usage.
"""
import json
import os
import sys

REL_TOL = 1e-12  # times are written with %.17g, so they round-trip exactly; margin only
ARRAYS = ("velocity", "pressure", "number_density", "type", "id")
GHOST = 3

failures = 0


def check(ok, what):
    global failures
    print(("PASS " if ok else "FAIL ") + what)
    if not ok:
        failures += 1
    return ok


def same_time(a, b):
    return abs(a - b) <= REL_TOL * max(abs(a), abs(b), 1e-300)


def h5_points_and_ids(path):
    # Read before ParaView is imported and in its own short-lived handle: Debian's h5py uses
    # the serial libhdf5, ParaView the OpenMPI one.
    import h5py
    with h5py.File(path, "r") as f:
        return int(f["VTKHDF/NumberOfPoints"][:].sum()), sorted(f["VTKHDF/PointData/id"][:])


def main(argv):
    if len(argv) != 2:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    series = os.path.join(argv[1], "particles.hdf.series")
    try:
        with open(series) as f:
            index = json.load(f)
        files = index["files"]
        names = [e["name"] for e in files]
        times = [float(e["time"]) for e in files]
    except (OSError, ValueError, KeyError, TypeError) as e:
        check(False, "read %s: %s" % (series, e))
        return 1
    check(index.get("file-series-version") == "1.0", "series version 1.0")
    if not check(len(files) > 0, "series lists %d files" % len(files)):
        return 1
    steps = sorted({0, len(files) - 1})
    try:
        expected = {k: h5_points_and_ids(os.path.join(argv[1], names[k])) for k in steps}
    except Exception as e:  # h5py missing or a broken file: say which
        check(False, "h5py read of NumberOfPoints, id: %s: %s" % (type(e).__name__, e))
        return 1

    import numpy as np
    from paraview.simple import Delete, OpenDataFile
    from vtkmodules.util.numpy_support import vtk_to_numpy

    reader = OpenDataFile(series)
    if not check(reader is not None, "OpenDataFile(%s)" % series):
        return 1
    kind = type(reader).__name__
    check(kind == "VTKHDFReader", "reader is %s" % kind)
    try:
        tv = [float(x) for x in reader.TimestepValues]
    except TypeError:  # a single time step comes back as a number
        tv = [float(reader.TimestepValues)]
    check(len(tv) == len(times) and all(same_time(a, b) for a, b in zip(tv, times)),
          "TimestepValues %s equal the series times %s" % (tv, times))

    for k in steps:
        t = times[k]
        reader.UpdatePipeline(t)
        data = reader.GetClientSideObject().GetOutputDataObject(0)
        tag = "t=%.17g (%s):" % (t, names[k])
        n = data.GetNumberOfPoints()
        n_h5, ids_h5 = expected[k]
        check(n == n_h5, "%s %d points, h5py NumberOfPoints %d" % (tag, n, n_h5))
        pd = data.GetPointData()
        present = {a: pd.GetArray(a) is not None for a in ARRAYS}
        if not check(all(present.values()), "%s point arrays %s present" % (tag, present)):
            continue
        ids = vtk_to_numpy(pd.GetArray("id"))
        check(len(np.unique(ids)) == len(ids) == n, "%s %d ids, all unique" % (tag, len(ids)))
        check(sorted(ids) == ids_h5, "%s ids equal those h5py reads" % tag)
        types = vtk_to_numpy(pd.GetArray("type"))
        check(not np.any(types == GHOST), "%s no ghost particles (type %d)" % (tag, GHOST))
        for a in ("velocity", "pressure", "number_density"):
            v = vtk_to_numpy(pd.GetArray(a))
            check(v.shape[0] == n and bool(np.all(np.isfinite(v))),
                  "%s %s: %d tuples, all finite" % (tag, a, v.shape[0]))
        tvalue = data.GetFieldData().GetArray("TimeValue")
        if check(tvalue is not None, "%s FieldData TimeValue present" % tag):
            check(same_time(tvalue.GetValue(0), t),
                  "%s FieldData TimeValue %.17g, series time %.17g" % (tag, tvalue.GetValue(0), t))

    # Close the files while HDF5 is still up: left to interpreter exit, vtkHDFReader closes
    # them after HDF5's atexit shutdown and pvpython prints HDF5-DIAG errors.
    Delete(reader)
    del reader, data
    print("%s: %d check(s) failed" % (argv[1], failures) if failures else "%s: all checks passed" % argv[1])
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
