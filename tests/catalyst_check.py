#!/usr/bin/python3
"""catalyst_check.py - independent checks of a run's in-situ (Catalyst) extracts.

usage: catalyst_check.py vorticity RUN
       catalyst_check.py streamlines RUN
       catalyst_check.py images RUN CHANNEL_RUN
       catalyst_check.py insitu RUN
  Runs under Debian's /usr/bin/python3 (numpy, h5py, and the vtkmodules of
  python3-paraview for reading the XML extracts; no ParaView pipeline is used).
  Prints one PASS/FAIL line per check; exit 0 when all pass, 1 when any fails, 2 on bad
  usage.

vorticity: RUN is a square-cylinder run to about 1 D/U with pipelines/vorticity.py and a
  particle snapshot at the last extract's step.
  - every extract catalyst/vorticity/vorticity_STEP.pvti has the arrays omega and
    omega_d_over_u, finite, with omega_d_over_u = omega D/U (relative 1e-9);
  - sign structure, in the time mean of the extracts after step 0 (flow in +x): the mean
    omega D/U over a box above the body (x in [xc - D/2, xc + D/2], y in
    [yc + D/2 + dx, yc + 0.8 D]) is below -SIGN_MIN and over its mirror box below the body
    above +SIGN_MIN; the two differ in magnitude by less than SYMMETRY_TOL of their mean
    (the flow is symmetric until the shedding kick at 5 D/U);
  - magnitude: at probe points in the shear layers above and below the body, the
    extract's omega is compared with the vorticity computed here from the particle
    snapshot at the same step (h5py): a weighted least-squares fit of a linear velocity
    field to the particles within LSQ_RADIUS_DX dx of the probe (weight: Wendland C2,
    w = (1 - r/R)^4 (1 + 4 r/R)), omega = dv/dx - du/dy. The extract's value is the
    Gaussian-smoothed field differentiated on the grid, the fit a different kernel and no
    grid: they agree to MAG_TOL = 15 % of the fitted value where |omega| D/U > 1 (at
    D/dx = 10, 1 D/U, the largest difference measured was 7 %, at the leading corner's
    shear layer, -0.4 D), and at least 4 probes must see |omega| D/U > 1.
streamlines: catalyst/streamlines/*.pvtp after step 0 hold at least MIN_LINES polylines
  with finite points inside the grid's window; with a body, some line passes within D of
  the body's rear face on each side.
images: every PNG of RUN and CHANNEL_RUN has the size its script sets and at least 5 % of
  its pixels differ from the white background (more than 8 levels in some channel; the
  streamline image at step 0, from rest, has no lines); the last vorticity and particle images of RUN (the
  wake) differ from CHANNEL_RUN's (a uniform channel, same step) in at least 2 % of the
  pixels by more than 32 levels in some channel.
insitu: RUN was in-situ only (snapshot_interval = 0): no snapshots/ folder and no
  particles.hdf.series; summary.json, checkpoint.bin, diagnostics.csv exist; extracts
  exist; summary.json has catalyst_seconds, catalyst_calls, catalyst_fraction in (0, 1].
"""
import glob
import json
import os
import re
import sys

import numpy as np

SIGN_MIN = 0.3        # omega D/U, box means in the shear layers are several times larger
SYMMETRY_TOL = 0.25   # of the mean magnitude of the two box means
LSQ_RADIUS_DX = 3.0   # support of the Wendland weight of the independent fit
MAG_TOL = 0.15        # relative: twice the largest difference measured (0.07), see above
MIN_LINES = 20
PIXEL_LEVELS = 32     # of 255
IMAGE_SIZES = {"vorticity": (1000, 600), "streamlines": (1000, 600),
               "particles": (1250, 600)}  # as set at the top of each pipeline script

failures = 0


def check(ok, what):
    global failures
    print(("PASS " if ok else "FAIL ") + what)
    if not ok:
        failures += 1
    return ok


def step_of(path):
    return int(re.search(r"_(\d+)\.[a-z]+$", path).group(1))


def run_case(run):
    """The case constants the check needs, from the run's resolved config.ini."""
    values, section = {}, ""
    with open(os.path.join(run, "config.ini")) as f:
        for line in f:
            line = line.split(";")[0].strip()
            if line.startswith("["):
                section = line.strip("[]")
            elif "=" in line:
                k, v = (t.strip() for t in line.split("=", 1))
                values[section + "." + k] = v
    d = float(values["geometry.d"])
    return {"d": d, "u": float(values["flow.u"]), "dx": d / float(values["geometry.d_over_dx"]),
            "xc": float(values["geometry.centre_x"]), "yc": float(values["geometry.centre_y"]),
            "body": values["geometry.body"] == "square"}


def read_image(path):
    from vtkmodules.vtkIOXML import vtkXMLPImageDataReader
    from vtkmodules.util.numpy_support import vtk_to_numpy
    r = vtkXMLPImageDataReader()
    r.SetFileName(path)
    r.Update()
    img = r.GetOutput()
    nx, ny, _ = img.GetDimensions()
    arrays = {}
    pd = img.GetPointData()
    for k in range(pd.GetNumberOfArrays()):
        a = vtk_to_numpy(pd.GetArray(k))
        arrays[pd.GetArrayName(k)] = a.reshape((ny, nx) + a.shape[1:])
    return np.array(img.GetOrigin()), np.array(img.GetSpacing()), (nx, ny), arrays


def at(origin, spacing, field, x, y):
    """Bilinear value of a grid field at (x, y)."""
    fx, fy = (x - origin[0]) / spacing[0], (y - origin[1]) / spacing[1]
    i, j = int(np.floor(fx)), int(np.floor(fy))
    a, b = fx - i, fy - j
    return ((1 - a) * (1 - b) * field[j, i] + a * (1 - b) * field[j, i + 1] +
            (1 - a) * b * field[j + 1, i] + a * b * field[j + 1, i + 1])


def lsq_vorticity(pts, vel, x, y, radius):
    """Vorticity at (x, y) from a Wendland-weighted least-squares linear fit."""
    dxy = pts - np.array([x, y])
    r = np.hypot(dxy[:, 0], dxy[:, 1])
    inside = r < radius
    q = r[inside] / radius
    w = (1 - q) ** 4 * (1 + 4 * q)
    a = np.column_stack([np.ones(inside.sum()), dxy[inside, 0], dxy[inside, 1]])
    aw = a * w[:, None]
    cu = np.linalg.solve(a.T @ aw, aw.T @ vel[inside, 0])
    cv = np.linalg.solve(a.T @ aw, aw.T @ vel[inside, 1])
    return cv[1] - cu[2], int(inside.sum())


def check_vorticity(run):
    c = run_case(run)
    d, u, dx, xc, yc = c["d"], c["u"], c["dx"], c["xc"], c["yc"]
    files = sorted(glob.glob(os.path.join(run, "catalyst/vorticity/vorticity_*.pvti")),
                   key=step_of)
    if not check(len(files) >= 2, "%d vorticity extracts" % len(files)):
        return
    mean, n_mean = None, 0
    for path in files:
        origin, spacing, dims, a = read_image(path)
        ok = "omega" in a and "omega_d_over_u" in a
        if not check(ok, "%s: arrays omega, omega_d_over_u" % os.path.basename(path)):
            continue
        finite = np.isfinite(a["omega"]).all()
        scaled = np.allclose(a["omega_d_over_u"], a["omega"] * d / u, rtol=1e-9, atol=1e-12)
        check(finite and scaled, "%s: finite, omega_d_over_u = omega D/U" %
              os.path.basename(path))
        if step_of(path) > 0:
            mean = a["omega_d_over_u"] if mean is None else mean + a["omega_d_over_u"]
            n_mean += 1
    mean /= max(n_mean, 1)
    ys, xs = origin[1] + spacing[1] * np.arange(dims[1]), origin[0] + spacing[0] * np.arange(dims[0])
    gx, gy = np.meshgrid(xs, ys)
    in_x = (gx >= xc - d / 2) & (gx <= xc + d / 2)
    above = in_x & (gy >= yc + d / 2 + dx) & (gy <= yc + 0.8 * d)
    below = in_x & (gy <= yc - d / 2 - dx) & (gy >= yc - 0.8 * d)
    ma, mb = mean[above].mean(), mean[below].mean()
    check(ma < -SIGN_MIN, "time mean of %d extracts: omega D/U above the body %.3f < -%g" %
          (n_mean, ma, SIGN_MIN))
    check(mb > SIGN_MIN, "time mean: omega D/U below the body %.3f > %g" % (mb, SIGN_MIN))
    check(abs(abs(ma) - abs(mb)) < SYMMETRY_TOL * 0.5 * (abs(ma) + abs(mb)),
          "time mean: |above| and |below| agree to %g (%.3f vs %.3f)" % (SYMMETRY_TOL, -ma, mb))

    # magnitude at the last extract against the particle snapshot of the same step
    last = files[-1]
    step = step_of(last)
    snap = os.path.join(run, "snapshots/s_%08d.hdf" % step)
    if not check(os.path.exists(snap), "snapshot at the last extract's step %d" % step):
        return
    import h5py
    with h5py.File(snap, "r") as f:
        pts = np.array(f["VTKHDF/Points"])[:, :2]
        vel = np.array(f["VTKHDF/PointData/velocity"])[:, :2]
    origin, spacing, dims, a = read_image(last)
    omega = a["omega"]
    worst, seen = 0.0, 0
    for sx in (-0.4, -0.2, 0.0, 0.2, 0.4):
        for sy in (0.7, 0.8):
            for side in (1, -1):
                x, y = xc + sx * d, yc + side * sy * d
                w_lsq, n = lsq_vorticity(pts, vel, x, y, LSQ_RADIUS_DX * dx)
                w_vti = at(origin, spacing, omega, x, y)
                nd_lsq, nd_vti = w_lsq * d / u, w_vti * d / u
                print("     probe (%+.1f D, %+.1f D): omega D/U extract %+.3f, particle fit "
                      "%+.3f (%d particles)" % (sx, side * sy, nd_vti, nd_lsq, n))
                if abs(nd_lsq) > 1.0:
                    seen += 1
                    worst = max(worst, abs(nd_vti - nd_lsq) / abs(nd_lsq))
    check(seen >= 4, "%d probes with |omega| D/U > 1 from the particles" % seen)
    check(worst <= MAG_TOL, "extract vs particle fit: largest relative difference %.3f <= %g"
          % (worst, MAG_TOL))


def check_streamlines(run):
    from vtkmodules.vtkIOXML import vtkXMLPPolyDataReader
    from vtkmodules.util.numpy_support import vtk_to_numpy
    c = run_case(run)
    files = [f for f in glob.glob(os.path.join(run, "catalyst/streamlines/streamlines_*.pvtp"))
             if step_of(f) > 0]
    if not check(len(files) >= 1, "%d streamline extracts after step 0" % len(files)):
        return
    for path in sorted(files, key=step_of):
        r = vtkXMLPPolyDataReader()
        r.SetFileName(path)
        r.Update()
        poly = r.GetOutput()
        n = poly.GetNumberOfLines()
        pts = vtk_to_numpy(poly.GetPoints().GetData()) if poly.GetPoints() else np.zeros((0, 3))
        name = os.path.basename(path)
        check(n >= MIN_LINES and np.isfinite(pts).all(), "%s: %d polylines (>= %d), finite"
              % (name, n, MIN_LINES))
        if c["body"] and len(pts):
            d, xc, yc = c["d"], c["xc"], c["yc"]
            near = (pts[:, 0] > xc + d / 2) & (pts[:, 0] < xc + 1.5 * d)
            up = near & (pts[:, 1] > yc) & (pts[:, 1] < yc + d)
            down = near & (pts[:, 1] < yc) & (pts[:, 1] > yc - d)
            check(up.any() and down.any(), "%s: lines pass behind the body on both sides"
                  % name)


def png(path):
    from vtkmodules.vtkIOImage import vtkPNGReader
    from vtkmodules.util.numpy_support import vtk_to_numpy
    r = vtkPNGReader()
    r.SetFileName(path)
    r.Update()
    img = r.GetOutput()
    w, h, _ = img.GetDimensions()
    a = vtk_to_numpy(img.GetPointData().GetScalars())
    return a.reshape(h, w, -1)[:, :, :3].astype(int)


def check_images(run, channel):
    for folder in (run, channel):
        for name, (w, h) in IMAGE_SIZES.items():
            files = sorted(glob.glob(os.path.join(folder, "catalyst/%s/%s_*.png" % (name, name))),
                           key=step_of)
            if folder == channel and not files:
                continue  # the channel runs only some of the pipelines
            if not check(len(files) >= 1, "%s: %d PNG images" % (name, len(files))):
                continue
            for path in files:
                a = png(path)
                size_ok = a.shape[:2] == (h, w)
                nonwhite = float((np.abs(a - 255).max(axis=2) > 8).mean())
                # streamlines start from rest: no lines at step 0
                ok = size_ok and (nonwhite >= 0.05 or step_of(path) == 0 and name == "streamlines")
                check(ok, "%s: %dx%d (want %dx%d), %.1f %% not background" %
                      (os.path.relpath(path, os.path.dirname(folder)), a.shape[1], a.shape[0],
                       w, h, 100 * nonwhite))
    for name in ("vorticity", "particles"):
        wake = sorted(glob.glob(os.path.join(run, "catalyst/%s/%s_*.png" % (name, name))),
                      key=step_of)
        if not wake:
            continue
        other = os.path.join(channel, "catalyst", name, os.path.basename(wake[-1]))
        if not check(os.path.exists(other), "channel image %s" % os.path.relpath(other, channel)):
            continue
        diff = np.abs(png(wake[-1]) - png(other)).max(axis=2)
        frac = float((diff > PIXEL_LEVELS).mean())
        check(frac >= 0.02, "%s: wake and uniform channel differ in %.1f %% of the pixels "
              "(>= 2 %%)" % (name, 100 * frac))


def check_insitu(run):
    check(not os.path.exists(os.path.join(run, "snapshots")), "no snapshots/ folder")
    check(not os.path.exists(os.path.join(run, "particles.hdf.series")),
          "no particles.hdf.series")
    for f in ("summary.json", "checkpoint.bin", "diagnostics.csv", "config.ini"):
        check(os.path.exists(os.path.join(run, f)), f + " written")
    extracts = glob.glob(os.path.join(run, "catalyst/*/*.p*")) + \
        glob.glob(os.path.join(run, "catalyst/*/*.png"))
    check(len(extracts) >= 2, "%d extracts under catalyst/" % len(extracts))
    with open(os.path.join(run, "summary.json")) as f:
        s = json.load(f)
    check(s.get("exit_code") == 0, "exit_code 0")
    check(s.get("catalyst_calls", 0) >= 2, "catalyst_calls %s >= 2" % s.get("catalyst_calls"))
    check(s.get("catalyst_seconds", 0) > 0, "catalyst_seconds %s > 0" % s.get("catalyst_seconds"))
    fr = s.get("catalyst_fraction", -1)
    check(0 < fr <= 1, "catalyst_fraction %s in (0, 1]" % fr)


def main(argv):
    if len(argv) == 3 and argv[1] == "vorticity":
        check_vorticity(argv[2])
    elif len(argv) == 3 and argv[1] == "streamlines":
        check_streamlines(argv[2])
    elif len(argv) == 4 and argv[1] == "images":
        check_images(argv[2], argv[3])
    elif len(argv) == 3 and argv[1] == "insitu":
        check_insitu(argv[2])
    else:
        print(__doc__, file=sys.stderr)
        return 2
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
