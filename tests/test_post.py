#!/usr/bin/python3
"""test_post.py - the post-processing module (pipelines/mpspost, pipelines/post.py) against
known answers.

usage: test_post.py synthetic|errors|run MPSFLOW SOURCE_DIR WORK_DIR  (WORK_DIR is emptied)

  synthetic  run folders written here with h5py in the solver's exact layouts
             (solver/io/io_hdf5.c, solver/analysis/means.c), around a config.ini that
             `mpsflow run --steps 0` resolves (D = 0.1 m, D/dx = 10, probes every dx = D/10):
    - an analytic wake (below) in a means.hdf: the centreline and the recirculation length,
      u and v profiles at stations on and between grid columns, within the linear
      interpolation error of the probe grid, h^2/8 max|f''| (per direction interpolated);
    - the same field on particles in a VTKHDF series (a square lattice, offset dx/2 from the
      probes, so that every probe is a point of symmetry and odd moments vanish): Shepard with
      the Zhang-Wan weight at 2.1 dx gives f + m2/2 lap f (m2 = sum W x^2 / sum W, a lattice
      sum here), to within the fourth-order Taylor remainder <r^4>_W/24 M4 (M4 bounds the
      fourth directional derivatives); wall particles (types 1, 2) with values 100 times too
      large, a snapshot before the window with a wrong field and two in it whose fluctuating
      parts cancel, check the particle filter, the window and the time mean;
    - a known perimeter pressure p(s) = p_ref + q cp(s) on the body's W1 ring (in
      surface_pressure.csv and in the snapshots): its Cp curve to round-off, the faces and arc
      positions of the generator, and each face's mean over its particles without the corner;
    - the channel profile (box kernel) of u = U (1 + eps cos(2 pi y/H)) on particle rows: each
      row's mean is u there exactly, so max |<u>/U - 1| is eps max|cos| over the rows;
    - force statistics through `mpsflow summarize` of a sampled sine (Cd 1.5, Cl = 0.5
      sin(2 pi 0.16 t U/D)): St within 1e-3, Cl rms within 1e-3 of 0.5/sqrt 2, Cd to 1e-12,
      and the run folder left as it was;
    - pathlines of particles moving at U, found by id in shuffled snapshots, NaN where absent.
  errors     a missing run folder, config.ini, forces.csv, snapshot, means.hdf, surface; a truncated
             snapshot, means.hdf and series; foreign files (a text file as a snapshot, an
             ImageData as a snapshot, an UnstructuredGrid as means.hdf, other CSVs as
             surface_pressure.csv and forces.csv, an INI of something else as config.ini):
             each exit 2 and one stderr line that starts with the file's path; a station off
             the grid: exit 2; an output folder that cannot be made: exit 1, naming it.
  run        a short coarse run (Re = 40, D/dx = 8 in a 16 D x 8 D channel, from uniform flow
             to 20 D/U; means every 20 steps from 16 D/U and a snapshot at each of those
             steps): the snapshot path equals means.hdf to 1e-12 of the field's largest value
             at every probe out of reach of the inflow column (the solver's means do not see
             particles refilled at the piston within the step, means.c: probes closer than
             dx + re_p to the inlet differ), the same sample counts there and the same surface
             means; on either path L/D and the mean Cp of each face equal summary.json's to
             its printed precision (1e-9 relative): the same rules on the same numbers.
Prints PASS/FAIL lines; exit 1 on any failure."""
import json
import math
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np
from numpy.polynomial import hermite as H

mode, MPSFLOW, SRC, WORK = sys.argv[1:5]
shutil.rmtree(WORK, ignore_errors=True)  # a folder of this test's own (tests/CMakeLists.txt)
os.makedirs(WORK)
sys.path.insert(0, os.path.join(SRC, "pipelines"))
import mpspost  # noqa: E402

POST = os.path.join(SRC, "pipelines", "post.py")
fails = 0


def check(ok, what):
    global fails
    print(("PASS " if ok else "FAIL ") + what, flush=True)
    fails += not ok


# ---- the solver's file layouts --------------------------------------------------------

def vtkhdf_header(g, kind):
    g.attrs["Version"] = np.array([1, 0], dtype=np.int32)
    g.attrs["Type"] = np.bytes_(kind)


def write_snapshot(path, x, y, u, v, p, typ, ids, time, step):
    n = len(x)
    with h5py.File(path, "w") as h:
        g = h.create_group("VTKHDF")
        vtkhdf_header(g, "UnstructuredGrid")
        for k in ("NumberOfPoints", "NumberOfCells", "NumberOfConnectivityIds"):
            g[k] = np.array([n], dtype=np.int64)
        g["Offsets"] = np.arange(n + 1, dtype=np.int64)
        g["Connectivity"] = np.arange(n, dtype=np.int64)
        g["Types"] = np.ones(n, dtype=np.uint8)
        g["Points"] = np.stack([x, y, np.zeros(n)], axis=1)
        pd = g.create_group("PointData")
        pd["velocity"] = np.stack([u, v, np.zeros(n)], axis=1)
        pd["pressure"] = np.asarray(p, float)
        pd["number_density"] = np.full(n, 5.0)
        pd["id"] = np.asarray(ids, np.int64)
        pd["type"] = np.asarray(typ, np.uint8)
        pd["outlet_band"] = np.zeros(n, np.uint8)
        fd = g.create_group("FieldData")
        fd["TimeValue"] = np.array([time])
        fd["Step"] = np.array([step], dtype=np.int64)


def write_series(folder, entries):
    with open(os.path.join(folder, "particles.hdf.series"), "w") as f:
        f.write('{"file-series-version": "1.0", "files": [\n')
        f.write(",\n".join(f'  {{"name": "{n}", "time": {t!r}}}' for n, t in entries))
        f.write("\n]}\n")


def write_means(path, x0, y0, h, u, v, p, samples, t0, t1, n):
    ny, nx = u.shape
    with h5py.File(path, "w") as f:
        g = f.create_group("VTKHDF")
        vtkhdf_header(g, "ImageData")
        g.attrs["WholeExtent"] = np.array([0, nx - 1, 0, ny - 1, 0, 1], dtype=np.int64)
        g.attrs["Origin"] = np.array([x0, y0, -h / 2])
        g.attrs["Spacing"] = np.array([h, h, h])
        g.attrs["Direction"] = np.eye(3).ravel()
        g.attrs["t_start"] = np.array([t0])
        g.attrs["t_end"] = np.array([t1])
        g.attrs["n_samples"] = np.array([n], dtype=np.int64)
        g.attrs["samples_dropped"] = np.array([0], dtype=np.int64)
        pd = g.create_group("PointData")
        for name, a in (("u_mean", u), ("v_mean", v), ("p_mean", p)):
            pd[name] = np.stack([a, a]).astype(float)
        pd["samples"] = np.stack([samples, samples]).astype(np.int64)


def resolved_config(folder, case, *sets):
    """A genuine config.ini: `mpsflow run CASE --steps 0`, every other output removed."""
    args = [MPSFLOW, "run", os.path.join(SRC, "cases", case), "--steps", "0", "--quiet",
            "--out", folder]
    for s in sets:
        args += ["--set", s]
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL)
    for name in os.listdir(folder):
        if name != "config.ini":
            p = os.path.join(folder, name)
            shutil.rmtree(p) if os.path.isdir(p) else os.remove(p)
    return mpspost.open_run(folder).config


def post(*args):
    p = subprocess.run(["/usr/bin/python3", POST] + list(args), capture_output=True, text=True,
                       env=dict(os.environ, MPSFLOW=MPSFLOW))
    return p.returncode, p.stdout, p.stderr


# ---- the analytic wake (D and U units: xi = (x - xc)/D, eta = (y - yc)/D) ---------------
# u/U = 1 - B G, G = exp(-((xi - XI0)/A)^2 - (eta/BW)^2): reversed flow in a bubble whose
# centreline crossings are XI0 -+ A sqrt(ln B); the upstream one lies behind the rear face, so
# a layer of u >= 0 against the face precedes the bubble (the crossing counted is downstream
# of the minimum). v/U = VA eta G; p/(rho U^2) = 0.3 - 0.4 G^2 (0.3 to 1e-12 where the
# reference pressure is taken, 1-2 D from the inlet).
B, XI0, A, BW, VA = 2.0, 1.5, 1.2, 0.8, 0.3
L_EXACT = XI0 + A * math.sqrt(math.log(B)) - 0.5


def gauss_d(z, w, k):
    """d^k/dz^k exp(-(z/w)^2) = (-1/w)^k H_k(z/w) exp(-(z/w)^2)."""
    c = np.zeros(k + 1)
    c[k] = 1.0
    return (-1.0 / w) ** k * H.hermval(z / w, c) * np.exp(-(z / w) ** 2)


def wake_G(xi, eta, kx=0, ky=0):
    return gauss_d(xi - XI0, A, kx) * gauss_d(eta, BW, ky)


def field(cfg, x, y):
    """u, v (m/s), p (Pa) of the analytic wake at points (x, y) in m."""
    xi, eta = (x - cfg.centre_x) / cfg.d, (y - cfg.centre_y) / cfg.d
    G = wake_G(xi, eta)
    return (cfg.u * (1.0 - B * G), cfg.u * VA * eta * G,
            cfg.rho * cfg.u ** 2 * (0.3 - 0.4 * G ** 2))


def derivs_u(xi, eta, kx, ky):
    """d^(kx+ky) (u/U) / dxi^kx deta^ky (per D)."""
    return -B * wake_G(xi, eta, kx, ky) + (1.0 if kx == ky == 0 else 0.0)


def derivs_v(xi, eta, kx, ky):
    """Derivatives of v/U = VA eta G: Leibniz in eta."""
    eta_part = eta * gauss_d(eta, BW, ky) + (ky * gauss_d(eta, BW, ky - 1) if ky else 0.0)
    return VA * gauss_d(xi - XI0, A, kx) * eta_part


# ---- the perimeter: the W1 ring as the lattice lays it, face by face --------------------

def ring(cfg):
    """(x, y, face, arc) of the ring's D/dx particles per face, the generator's own list."""
    n = int(round(cfg.d_over_dx))
    h = cfg.body_half
    xl, xr, yl, yu = cfg.centre_x - h, cfg.centre_x + h, cfg.centre_y - h, cfg.centre_y + h
    pts = []
    for k in range(n):
        s = k * cfg.dx
        pts.append((xl, yl + s, "A", 0 + k / n))
        pts.append((xl + s, yu, "B", 1 + k / n))
        pts.append((xr, yu - s, "C", 2 + k / n))
        pts.append((xr - s, yl, "D", 3 + k / n))
    pts.sort(key=lambda t: t[3])
    return pts


def cp_known(arc):
    return 0.8 * np.cos(2 * np.pi * np.asarray(arc) / 4.0) - 0.5 + 0.3 * np.sin(
        np.pi * np.asarray(arc))


# ---- synthetic ----------------------------------------------------------------------------

def synthetic():
    sets = ("geometry.length=1.6", "geometry.height=0.8", "geometry.centre_x=0.5",
            "geometry.centre_y=0.405", "time.t_end=1000")
    means_run = os.path.join(WORK, "means")
    cfg = resolved_config(means_run, "square-re40-d10.ini", *sets)
    h = cfg.means_dx
    xg = mpspost.grid_nodes(cfg.means_x_min, cfg.means_x_max, h, cfg.dx)
    yg = mpspost.grid_nodes(cfg.means_y_min, cfg.means_y_max, h, cfg.dx)
    X, Y = np.meshgrid(xg, yg)
    u, v, p = field(cfg, X, Y)
    q = cfg.q
    p_ref = 0.3 * cfg.rho * cfg.u ** 2
    write_means(os.path.join(means_run, "means.hdf"), xg[0], yg[0], h, u, v, p,
                np.full(u.shape, 7), 500.0, 1000.0, 7)
    rp = ring(cfg)
    with open(os.path.join(means_run, "surface_pressure.csv"), "w") as f:
        f.write("# synthetic\nid,x_m,y_m,face,arc_over_d,p_mean_pa,cp_mean,samples\n")
        for k, (x, y, face, arc) in enumerate(rp):
            pm = p_ref + q * cp_known(arc)
            f.write(f"{1000 + k},{x!r},{y!r},{face},{arc!r},{pm!r},{(pm - cfg.p_out) / q!r},7\n")
    # the sampled sine of tests/cli_tests.sh: 4000 rows 25 s apart, 64 periods
    with open(os.path.join(means_run, "forces.csv"), "w") as f:
        f.write("step,time_s,cd,cl,cd_pressure,cd_viscous,cl_pressure,cl_viscous,"
                "fx_n_per_m,fy_n_per_m\n")
        for i in range(1, 4001):
            t = i * 25.0
            cl = 0.5 * math.sin(2 * math.pi * 0.16 * t * cfg.u / cfg.d)
            f.write(f"{i},{t:.9g},1.5,{cl:.9g},1.4,0.1,{cl:.9g},0,0.012,{cl * 0.008:.9g}\n")
    before = sorted(os.listdir(means_run))

    res = mpspost.analyse(means_run, quiet=True, stations=[7.0, 7.05, 9.0], mpsflow=MPSFLOW)
    check(res["source"] == "means.hdf" and res["n_samples"] == 7 and
          res["window_s"] == [500.0, 1000.0],
          f"means path: source {res['source']}, {res['n_samples']} samples, window "
          f"{res['window_s']}")
    # recirculation length: the centreline is interpolated between rows 0.5 h either side
    # (centre_y = 0.405 m) and the crossing linear between probes h apart
    hd = h / cfg.d
    xi_c = L_EXACT + 0.5
    near = np.linspace(xi_c - hd, xi_c + hd, 201)
    ux = abs(derivs_u(xi_c, 0.0, 1, 0))
    uxx = np.max(np.abs(derivs_u(near, 0.0, 2, 0)))
    uyy = np.max(np.abs(derivs_u(near[:, None], np.linspace(-hd, hd, 21)[None, :], 0, 2)))
    tol_l = hd ** 2 / 8 * (uxx + uyy) / ux
    L = res["recirculation_length_over_d"]
    check(abs(L - L_EXACT) <= tol_l,
          f"means path: L/D {L:.6f}, exact {L_EXACT:.6f} (|diff| {abs(L - L_EXACT):.2e} <= "
          f"h^2/8 (|u_xx| + |u_yy|)/|u_x| = {tol_l:.2e})")
    cl = res["centreline"]
    xi = cl["x_over_d"]
    ok = np.isfinite(cl["u_over_u"])
    exact_u = derivs_u(xi, 0.0, 0, 0)
    tol_row = hd ** 2 / 8 * np.max(np.abs(derivs_u(xi[:, None], np.linspace(-hd, hd, 11), 0, 2)),
                                   axis=1)
    err = np.abs(cl["u_over_u"] - exact_u)
    check(ok.all() and np.all(err <= tol_row + 1e-14),
          f"means path: centreline u/U within h^2/8 |u_yy| at all {xi.size} probes (largest "
          f"error {err.max():.2e}, its bound {tol_row[np.argmax(err)]:.2e})")
    for pr in res["profiles"]:
        xs = (pr["x_m"] - cfg.centre_x) / cfg.d
        eta = (pr["y_m"] - cfg.centre_y) / cfg.d
        between = abs(pr["weights"][1]) > 1e-9
        for name, fn, got in (("u", derivs_u, pr["u_over_u"]), ("v", derivs_v, pr["v_over_u"])):
            exact = fn(xs, eta, 0, 0)
            bound = (hd ** 2 / 8 * np.max(np.abs(
                fn(np.linspace(xs - hd, xs + hd, 11)[:, None], eta[None, :], 2, 0)), axis=0)
                if between else np.zeros_like(eta)) + 1e-12
            e = np.abs(got - exact)
            check(np.all(e <= bound),
                  f"means path: {name} profile at x/D = {pr['x_over_d']:g} "
                  f"({'between columns' if between else 'on a column'}, {eta.size} rows): "
                  f"largest error {e.max():.2e} (bound {bound[np.argmax(e)]:.2e})")
    check(abs(res["cp_reference_pa"] - p_ref) <= 1e-9 * p_ref,
          f"means path: p_ref {res['cp_reference_pa']:.9g} Pa, upstream p {p_ref:.9g} Pa")
    s = res["surface"]
    ck = cp_known(s["arc_over_d"])
    check(np.max(np.abs(s["cp"] - ck)) < 1e-9,
          f"means path: Cp of the {len(ck)} ring particles is the perimeter's cp(s) "
          f"(largest error {np.max(np.abs(s['cp'] - ck)):.1e})")
    faces_ok = True
    for f, (m, n) in res["cp_mean_face"].items():
        arcs = [a for (_, _, face, a) in rp if face == f and a - math.floor(a) > 1e-9]
        want = float(np.mean(cp_known(arcs)))
        faces_ok &= abs(m - want) < 1e-9 and n == len(arcs) == 9
        print(f"      face {f}: mean Cp {m:.9f}, over its {n} particles without the corner "
              f"{want:.9f}")
    check(faces_ok, "means path: mean Cp by face = the mean of cp(s) over each face's 9 "
          "non-corner particles")
    fo = res["forces"]
    check("error" not in fo and abs(fo["st_zero_crossing"] - 0.16) < 1e-3 and
          abs(fo["cl_rms"] - 0.5 / math.sqrt(2)) < 1e-3 and abs(fo["cd_mean"] - 1.5) < 1e-12,
          f"force statistics via mpsflow summarize: St {fo.get('st_zero_crossing')}, Cl rms "
          f"{fo.get('cl_rms')}, Cd {fo.get('cd_mean')} (made: 0.16, 0.353553, 1.5; "
          f"{fo.get('error', '')})")
    check(sorted(os.listdir(means_run)) == before,
          "the run folder is not written (summarize ran on a copy)")
    rc, out, err = post(means_run, "--out", os.path.join(WORK, "means-post"), "--quiet",
                        "--stations", "7,7.05,9")
    files = sorted(os.listdir(os.path.join(WORK, "means-post"))) if rc == 0 else []
    pj = json.load(open(os.path.join(WORK, "means-post", "post.json"))) if rc == 0 else {}
    check(rc == 0 and files == ["centreline.csv", "lift_spectrum.csv", "post.json",
                                "profiles.csv", "surface_cp.csv"] and
          pj.get("recirculation_length_over_d") == L and pj.get("n_samples") == 7 and
          pj.get("kernel", {}).get("radius_over_dx") == 2.1 and
          os.path.join(means_run, "means.hdf") in pj.get("files", []),
          f"post.py: exit {rc}, files {files}; post.json names the window, samples, kernel, "
          f"sources {err.strip()}")
    prof = np.genfromtxt(os.path.join(WORK, "means-post", "profiles.csv"), delimiter=",",
                         names=True, skip_header=1) if rc == 0 else None
    check(prof is not None and prof.size == 3 * yg.size and
          np.allclose(prof["u_mean_over_u"][prof["x_over_d"] == 9.0],
                      res["profiles"][2]["u_over_u"], rtol=0, atol=1e-15),
          "profiles.csv holds the profiles analyse() returns")

    # the same wake on particles
    snap_run = os.path.join(WORK, "snapshots")
    cfg = resolved_config(snap_run, "square-re40-d10.ini", *sets)
    os.makedirs(os.path.join(snap_run, "snapshots"))
    dx = cfg.dx
    ii = np.arange(-3, int(round(cfg.length / dx)) + 3)
    jj = np.arange(-3, int(round(cfg.height / dx)) + 3)
    PX, PY = np.meshgrid((ii + 0.5) * dx, (jj + 0.5) * dx)
    px, py = PX.ravel(), PY.ravel()
    nf = px.size
    u0, v0, p0 = field(cfg, px, py)
    # a fluctuation that cancels between the two snapshots in the window
    du = 0.3 * cfg.u * np.sin(7 * px / cfg.d) * np.cos(5 * py / cfg.d)
    rx = np.array([t[0] for t in rp])
    ry = np.array([t[1] for t in rp])
    rpress = p_ref + q * cp_known([t[3] for t in rp])
    wd_x, wd_y = rx[::2] + np.sign(cfg.centre_x - rx[::2]) * dx, ry[::2]  # WD inside
    entries = []
    for k, (t, sign, wrong) in enumerate(((250.0, 0, True), (600.0, 1, False),
                                          (800.0, -1, False))):
        uu = u0 + sign * du + (50 * cfg.u if wrong else 0.0)
        x = np.concatenate([px, rx, wd_x])
        y = np.concatenate([py, ry, wd_y])
        wall = np.full(rx.size + wd_x.size, 100 * cfg.u)
        typ = np.concatenate([np.zeros(nf), np.ones(rx.size), np.full(wd_x.size, 2)])
        ids = np.concatenate([np.arange(nf), 1000 + np.arange(rx.size),
                              5000 + np.arange(wd_x.size)])
        pr = np.concatenate([p0, rpress + sign * 0.1 * q + (q if wrong else 0.0),
                             np.full(wd_x.size, 100 * q)])
        name = f"snapshots/s_{40 * k:08d}.hdf"
        write_snapshot(os.path.join(snap_run, name), x, y, np.concatenate([uu, wall]),
                       np.concatenate([v0, wall]), pr, typ, ids, t, 40 * k)
        entries.append((name, t))
    write_series(snap_run, entries)
    res = mpspost.analyse(snap_run, quiet=True, stations=[7.0, 7.05, 9.0], forces=False)
    check(res["source"] == "snapshots" and res["n_samples"] == 2 and
          res["window_s"] == [600.0, 800.0],
          f"snapshot path: source {res['source']}, {res['n_samples']} snapshots in the window "
          f"{res['window_s']} s (means.start 500 s; the one at 250 s left out)")
    re = cfg.means_radius_over_dx
    off = np.arange(-4, 4) + 0.5
    ox, oy = np.meshgrid(off, off)
    r = np.hypot(ox, oy)
    w = np.where(r < re, re / (0.85 * r + 0.15 * re) - 1.0, 0.0)
    m2 = float(np.sum(w * ox ** 2) / np.sum(w)) * (dx / cfg.d) ** 2  # in D^2
    r4 = float(np.sum(w * r ** 4) / np.sum(w)) * (dx / cfg.d) ** 4
    fl = res["fields"]
    XI, ETA = (fl.x[None, :] - cfg.centre_x) / cfg.d, (fl.y[:, None] - cfg.centre_y) / cfg.d
    for name, fn, got in (("u", derivs_u, fl.u / cfg.u), ("v", derivs_v, fl.v / cfg.u)):
        pred = fn(XI, ETA, 0, 0) + 0.5 * m2 * (fn(XI, ETA, 2, 0) + fn(XI, ETA, 0, 2))
        m4 = sum(math.comb(4, k) * np.max(np.abs(fn(XI, ETA, k, 4 - k))) for k in range(5))
        tol = r4 / 24 * m4 + 1e-12
        e = np.max(np.abs(got - pred))
        e0 = np.max(np.abs(got - fn(XI, ETA, 0, 0)))
        check(e <= tol, f"snapshot path: Shepard {name} = f + m2/2 lap f on all "
              f"{got.size} probes to {e:.2e} (4th-order bound {tol:.2e}; m2 = "
              f"{m2 * (cfg.d / dx) ** 2:.4f} dx^2; error without the m2 term {e0:.2e})")
    lap_max = np.max(np.abs(derivs_u(near[:, None], np.linspace(-hd, hd, 21)[None, :], 2, 0) +
                            derivs_u(near[:, None], np.linspace(-hd, hd, 21)[None, :], 0, 2)))
    tol_s = tol_l + 0.5 * m2 * lap_max / ux
    L = res["recirculation_length_over_d"]
    check(abs(L - L_EXACT) <= tol_s,
          f"snapshot path: L/D {L:.6f}, exact {L_EXACT:.6f} (|diff| {abs(L - L_EXACT):.2e} <= "
          f"interpolation + Shepard m2/2 |lap u|/|u_x| = {tol_s:.2e})")
    s = res["surface"]
    want = [(t[2], t[3]) for t in rp]
    got = list(zip(s["face"], s["arc_over_d"]))
    check(len(got) == len(want) and all(a == c and abs(b - d) < 1e-12
                                        for (a, b), (c, d) in zip(got, want)),
          f"snapshot path: the {len(got)} body W1 particles (types 1, on the ring) get the "
          "generator's faces and arc positions (the corner to the face that begins there)")
    check(abs(res["cp_reference_pa"] - p_ref) <= 1e-9 * p_ref and
          np.max(np.abs(s["cp"] - cp_known(s["arc_over_d"]))) < 1e-9,
          f"snapshot path: Cp of the ring = the perimeter's cp(s) (largest error "
          f"{np.max(np.abs(s['cp'] - cp_known(s['arc_over_d']))):.1e}; p_ref "
          f"{res['cp_reference_pa']:.9g} Pa)")

    # the channel's box-kernel profile
    ch = os.path.join(WORK, "channel")
    cfg = resolved_config(ch, "channel-d10.ini", "geometry.length=1.0", "geometry.height=0.6",
                          "geometry.centre_x=0.3", "geometry.centre_y=0.3")
    os.makedirs(os.path.join(ch, "snapshots"))
    dx, eps = cfg.dx, 0.004
    nrow = int(round(cfg.height / dx)) - 1
    yy = (np.arange(nrow) + 1.0) * dx
    xx = np.arange(1, int(round(cfg.length / dx))) * dx
    CX, CY = np.meshgrid(xx, yy)
    cx, cy = CX.ravel(), CY.ravel()
    uc = cfg.u * (1 + eps * np.cos(2 * np.pi * cy / cfg.height))
    entries = []
    du_s = cfg.d_over_u
    for k, t in enumerate((1.0, 1.5, 2.0)):
        name = f"snapshots/s_{k:08d}.hdf"
        write_snapshot(os.path.join(ch, name), cx, cy, uc, 0 * uc, 0 * uc, 0 * uc,
                       np.arange(cx.size), t * du_s, k)
        entries.append((name, t * du_s))
    write_series(ch, entries)
    with open(os.path.join(ch, "diagnostics.csv"), "w") as f:
        f.write("step,time_s,n_fluid,nd_dev_mean\n")
        for k, (t, nfl) in enumerate(((0.5, 10), (1.0, cx.size), (1.5, cx.size - 3),
                                      (2.0, cx.size + 2))):
            f.write(f"{k},{t * du_s!r},{nfl},{0.001 * (k + 1)}\n")
    r = mpspost.channel_profile(mpspost.open_run(ch), [3.0, 5.0], 1.0, 2.0)
    want = eps * np.max(np.abs(np.cos(2 * np.pi * yy / cfg.height)))
    check(r["snapshots"] == 3 and all(st["bins"] == nrow and
                                      abs(st["max_abs_dev"] - want) < 1e-12 and
                                      np.allclose(st["u_over_u"],
                                                  1 + eps * np.cos(2 * np.pi * yy / cfg.height),
                                                  rtol=0, atol=1e-12)
                                      for st in r["stations"]) and
          (r["fluid_min"], r["fluid_max"]) == (cx.size - 3, cx.size + 2) and
          abs(r["nd_dev_mean_max"] - 0.004) < 1e-15 and r["inflow_column"] == nrow,
          f"channel profile (box kernel): {r['snapshots']} snapshots, {nrow} rows, max "
          f"|<u>/U - 1| {[st['max_abs_dev'] for st in r['stations']]} = eps max|cos| "
          f"{want:.9g}; fluid {r['fluid_min']}..{r['fluid_max']}")
    p = subprocess.run(["/usr/bin/python3", os.path.join(SRC, "scripts", "channel_profile.py"),
                        ch, "--from", "1", "--to", "2", "--stations", "3,5", "--json",
                        os.path.join(WORK, "channel.json")], capture_output=True, text=True)
    j = json.load(open(os.path.join(WORK, "channel.json"))) if p.returncode == 0 else {}
    check(p.returncode == 0 and [s["max_abs_dev"] for s in j.get("stations", [])] ==
          [st["max_abs_dev"] for st in r["stations"]] and "y_m" not in j["stations"][0],
          f"scripts/channel_profile.py (the thin command): exit {p.returncode}, the module's "
          f"numbers in its JSON {p.stderr.strip()}")


    # pathlines: ten particles moving at U, shuffled in one snapshot and one of them absent
    tr = os.path.join(WORK, "tracks")
    os.makedirs(os.path.join(tr, "snapshots"))
    shutil.copy(os.path.join(ch, "config.ini"), tr)
    ids = np.arange(10)
    entries = []
    for k, t in enumerate((0.0, 100.0, 200.0)):
        keep = ids[::-1] if k == 1 else ids
        if k == 1:
            keep = keep[keep != 3]
        x = 0.1 + 0.01 * keep + cfg.u * t
        name = f"snapshots/s_{k:08d}.hdf"
        write_snapshot(os.path.join(tr, name), x, np.full(keep.size, 0.3), 0 * x, 0 * x, 0 * x,
                       0 * x, keep, t, k)
        entries.append((name, t))
    write_series(tr, entries)
    pl = mpspost.pathlines(mpspost.open_run(tr), [3, 7, 42])
    want = 0.1 + 0.01 * np.array([3, 7])[:, None] + cfg.u * np.array([0.0, 100.0, 200.0])
    want[0, 1] = np.nan
    check(np.allclose(pl["x"][:2], want, rtol=0, atol=1e-15, equal_nan=True) and
          np.all(np.isnan(pl["x"][2])) and list(pl["t_s"]) == [0.0, 100.0, 200.0],
          "pathlines: ids 3 and 7 found by id in shuffled snapshots, NaN where absent (id 3 "
          "in the second, id 42 in all)")


# ---- errors ---------------------------------------------------------------------------------

def errors():
    base = os.path.join(WORK, "base")
    sets = ("geometry.length=1.6", "geometry.height=0.8", "geometry.centre_x=0.5",
            "geometry.centre_y=0.4", "geometry.d_over_dx=8", "time.t_end=250",
            "means.start=0", "output.snapshot_interval=62.5")
    subprocess.run([MPSFLOW, "run", os.path.join(SRC, "cases", "square-re40-d10.ini"),
                    "--quiet", "--out", base] + [a for s in sets for a in ("--set", s)],
                   check=True, stdout=subprocess.DEVNULL)
    rc, out, err = post(base, "--out", os.path.join(WORK, "base-post"), "--no-forces")
    check(rc == 0 and "post: snapshot" not in err, f"a good run: exit {rc}")
    rc, out, err = post(base, "--source", "snapshots", "--out", os.path.join(WORK, "bp"),
                        "--no-forces")
    prog = [line for line in err.splitlines() if line.startswith("post: snapshot ")]
    n = len(mpspost.window_snapshots(mpspost.open_run(base), mpspost.default_window(
        mpspost.open_run(base))))
    check(rc == 0 and n > 1 and prog[:1] and prog[0].startswith(f"post: snapshot 1/{n} ") and
          prog[-1].startswith(f"post: snapshot {n}/{n} "),
          f"progress of the snapshot path on stderr, first and last of {n}: {prog[:1]}, "
          f"{prog[-1:]}")

    blocker = os.path.join(WORK, "a-file")
    open(blocker, "w").write("")
    rc, out, err = post(base, "--out", os.path.join(blocker, "post"), "--no-forces", "--quiet")
    lines = [line for line in err.splitlines() if line.strip()]
    check(rc == 1 and len(lines) == 1 and lines[0].startswith(os.path.join(blocker, "post")),
          f"an output folder that cannot be made: exit {rc}, {lines[:1]}")

    def case(what, setup, pattern_file, *args, named=True, forces=False):
        d = os.path.join(WORK, what.replace(" ", "_"))
        shutil.copytree(base, d)
        target = setup(d)
        rc, out, err = post(d, "--out", os.path.join(WORK, "out-" + what.replace(" ", "_")),
                            "--quiet", *args, *([] if forces else ["--no-forces"]))
        lines = [line for line in err.splitlines() if line.strip()]
        path = os.path.join(d, target) if target else d
        ok = rc == 2 and len(lines) == 1 and pattern_file in lines[0] and \
            (lines[0].startswith(path + ":") or not named)
        check(ok, f"{what}: exit {rc}, {len(lines)} line: {lines[0] if lines else ''}")

    def cut(path, frac=0.5):
        data = open(path, "rb").read()
        open(path, "wb").write(data[:int(len(data) * frac)])

    snap = "snapshots/s_00000020.hdf"

    def rm(name):
        return lambda d: (os.remove(os.path.join(d, name)), name)[1]

    def truncate(name, frac=0.5):
        return lambda d: (cut(os.path.join(d, name), frac), name)[1]

    def text_as(name):
        def f(d):
            open(os.path.join(d, name), "w").write("not a snapshot\n")
            return name
        return f

    def means_as_snapshot(d):
        shutil.copy(os.path.join(d, "means.hdf"), os.path.join(d, snap))
        return snap

    def snapshot_as_means(d):
        shutil.copy(os.path.join(d, snap), os.path.join(d, "means.hdf"))
        return "means.hdf"

    def foreign_csv(d):
        open(os.path.join(d, "surface_pressure.csv"), "w").write("a,b,c\n1,2,3\n")
        return "surface_pressure.csv"

    def foreign_ini(d):
        open(os.path.join(d, "config.ini"), "w").write("[server]\nport = 80\n")
        return "config.ini"

    def no_folder(d):
        shutil.rmtree(d)
        return None

    def foreign_forces(d):
        open(os.path.join(d, "forces.csv"), "w").write("time,drag\n0,1\n")
        return "forces.csv"

    case("missing run folder", no_folder, "missing")
    case("missing forces", rm("forces.csv"), "missing", forces=True)
    case("foreign forces", foreign_forces, "header is not", forces=True)
    case("missing config", rm("config.ini"), "missing")
    case("missing snapshot", rm(snap), "missing", "--source", "snapshots")
    case("missing means", rm("means.hdf"), "missing", "--source", "means")
    case("missing surface", rm("surface_pressure.csv"), "missing")
    case("truncated snapshot", truncate(snap), "truncated", "--source", "snapshots")
    case("truncated means", truncate("means.hdf"), "truncated")
    case("truncated series", truncate("particles.hdf.series"), "not a ParaView file series",
         "--source", "snapshots")
    case("truncated surface", truncate("surface_pressure.csv", 0.7), "expected 8",
         "--source", "means")
    case("foreign snapshot text", text_as(snap), "not an HDF5 file", "--source", "snapshots")
    case("foreign snapshot image", means_as_snapshot, "Type 'ImageData'", "--source",
         "snapshots")
    case("foreign means", snapshot_as_means, "Type 'UnstructuredGrid'")
    case("foreign surface", foreign_csv, "header is not")
    case("foreign config", foreign_ini, "no key geometry.d")
    case("station off the grid", lambda d: None, "station x/D = 30", "--stations", "30",
         named=False)


# ---- a short coarse run ------------------------------------------------------------------

def run():
    run_case("re40", ())
    # one zone at twice the resolution about the body: each probe's radius at its zone's
    # spacing, weights by volume, in both paths (means.c, probes.py); the step is halved, so
    # the means sample every 40 steps to meet the snapshots
    run_case("re40-zone", ("resolution.levels=1", "resolution.zone1_x0_over_d=-1.5",
                           "resolution.zone1_x1_over_d=4", "resolution.zone1_y0_over_d=-1.5",
                           "resolution.zone1_y1_over_d=1.5"), every=40)


def run_case(label, extra, every=20):
    d = os.path.join(WORK, label)
    sets = ("geometry.length=1.6", "geometry.height=0.8", "geometry.centre_x=0.5",
            "geometry.centre_y=0.4", "geometry.d_over_dx=8", "time.cfl=0.2", "time.t_end=5000",
            "flow.initial=uniform", "flow.ramp_time=0", "means.start=4000", f"means.every={every}",
            "output.snapshot_interval=125", "output.checkpoint_interval=0") + extra
    subprocess.run([MPSFLOW, "run", os.path.join(SRC, "cases", "square-re40-d10.ini"),
                    "--quiet", "--out", d] + [a for s in sets for a in ("--set", s)],
                   check=True, stdout=subprocess.DEVNULL, env=dict(os.environ,
                                                                   OMP_NUM_THREADS="1"))
    summary = json.load(open(os.path.join(d, "summary.json")))
    a = mpspost.analyse(d, source="means", quiet=True, forces=False)
    b = mpspost.analyse(d, source="snapshots", quiet=True, forces=False)
    check(a["n_samples"] == b["n_samples"] == 9 and a["window_s"] == b["window_s"],
          f"means.hdf: {a['n_samples']} samples over {a['window_s']} s; snapshots: "
          f"{b['n_samples']} over {b['window_s']} s")
    kernel = b["fields"].kernel
    fa, fb = a["fields"], b["fields"]
    cfg = mpspost.open_run(d).config
    reach = np.broadcast_to(fa.x > cfg.dx + cfg.means_radius_over_dx * cfg.dx,
                            (fa.y.size, fa.x.size))
    # particles split or merged in a step join the solver's cell grid at the next (means.c),
    # the snapshot holds them at once: probes within a coarse reach of a zone's edge differ
    qx, qy = np.meshgrid(fa.x, fa.y)
    near = (cfg.means_radius_over_dx + 1.0) * cfg.dx
    for x0, x1, y0, y1 in cfg.zones:
        inside = (qx > x0 - near) & (qx < x1 + near) & (qy > y0 - near) & (qy < y1 + near)
        deep = (qx > x0 + near) & (qx < x1 - near) & (qy > y0 + near) & (qy < y1 - near)
        reach = reach & ~(inside & ~deep)
    for name in ("u", "v", "p"):
        A, Bf = getattr(fa, name)[reach], getattr(fb, name)[reach]
        both_nan = np.isnan(A) & np.isnan(Bf)
        e = np.max(np.where(both_nan, 0.0, np.abs(A - Bf)))
        scale = np.nanmax(np.abs(A))
        check(e <= 1e-12 * scale and not np.any(np.isnan(A) ^ np.isnan(Bf)),
              f"{d}: snapshot path = means.hdf for {name} at the {A.size} probes beyond x = "
              f"{cfg.dx + cfg.means_radius_over_dx * cfg.dx:.4g} m (and clear of zone edges): "
              f"largest difference "
              f"{e:.2e} ({e / scale:.1e} of max |{name}|; kernel {kernel['name']} "
              f"{kernel['radius_over_dx']} dx)")
    check(np.array_equal(fa.samples[reach], fb.samples[reach]),
          "the same sample count at every such probe")
    sa, sb = a["surface"], b["surface"]
    check(np.array_equal(sa["id"], sb["id"]) and np.all(sa["face"] == sb["face"]) and
          np.max(np.abs(sa["arc_over_d"] - sb["arc_over_d"])) < 1e-12 and
          np.max(np.abs(sa["p_mean"] - sb["p_mean"])) <= 1e-12 * np.max(np.abs(sa["p_mean"])),
          f"surface: the same {sa['id'].size} W1 particles, faces, arcs and mean pressures")
    for res in (a, b):
        L, Ls = res["recirculation_length_over_d"], summary["recirculation_length_over_d"]
        ok = abs(L - Ls) <= 1e-9 * abs(Ls) and L > 0
        faces = []
        for f in "abcd":
            m, cs = res["cp_mean_face"][f.upper()][0], summary[f"cp_mean_face_{f}"]
            ok &= abs(m - cs) <= 1e-9 * abs(cs)
            faces.append(f"{f.upper()} {m:.10g}/{cs:.10g}")
        ok &= abs(res["cp_reference_pa"] - summary["cp_reference_pa"]) <= \
            1e-9 * abs(summary["cp_reference_pa"])
        check(ok, f"{res['source']}: L/D {L:.10g} (summary.json {Ls:.10g}); Cp by face "
              f"{', '.join(faces)}")


{"synthetic": synthetic, "errors": errors, "run": run}[mode]()
sys.exit(1 if fails else 0)
