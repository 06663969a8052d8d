#!/usr/bin/python3
"""test_figures.py - pipelines/figures.py and pipelines/extract.py (docs/figures.md).

usage: test_figures.py MODE MPSFLOW SOURCE_DIR WORK_DIR
  short    the figure command with no RUN on the committed results and its short coarse
           runs (made into WORK_DIR/runs: --coarse short), then with those runs and a
           committed Re = 1000 result given as RUNs: every line figure and the report; each
           figure's data CSV against the post module's output or the committed file it came
           from, read here independently; each image for plotted content
  extract  pipelines/extract.py on the short Re = 200 run of `short` (its fixture): sizes,
           single precision, the crop, the phases, the tracks; the extract as a RUN of the
           figure command
  fields   the field figures (Figs 3, 11, 12, 15-17, 20) through pvbatch on the short runs
           of `short` (its fixture; label paraview): each panel's CSV against its snapshot
           read with h5py (particles' speeds and positions within 1e-6, the grid's velocity
           against the Gaussian kernel summed here, its vorticity against central
           differences, the streamlines' velocity), the phases, each panel for rendered
           content, a blank panel refused
  errors   missing, truncated and foreign inputs: exit 2 and one line naming the file; an
           output that cannot be written: exit 1
Prints PASS/FAIL lines; exit 1 on any FAIL."""
import csv
import gzip
import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np

MODE, MPSFLOW, SRC, WORK = sys.argv[1:5]
sys.path.insert(0, os.path.join(SRC, "pipelines"))
import mpspost  # noqa: E402
from mpspost import instants  # noqa: E402
from mpspost.spectrum import welch  # noqa: E402

FIGURES = os.path.join(SRC, "pipelines", "figures.py")
EXTRACT = os.path.join(SRC, "pipelines", "extract.py")
POST = os.path.join(SRC, "pipelines", "post.py")
RUNS = os.path.normpath(os.path.join(WORK, "..", "short", "runs")) \
    if MODE in ("extract", "fields") else \
    os.path.join(WORK, "runs")
# the field figures' renders (pvbatch) are checked by mode fields (label paraview) only
ENV = dict(os.environ, MPSFLOW=MPSFLOW, OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "1"),
           MPSFLOW_FIGURES_FIELDS="0")
LINE_FIGURES = ("4", "5", "6", "7", "8", "9", "10", "13", "14", "18", "19")
FIELD_FIGURES = ("3", "11", "12", "15", "16", "17", "20")
fails = 0


def check(ok, what):
    global fails
    print(("PASS " if ok else "FAIL ") + what, flush=True)
    fails += not ok


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, env=ENV, **kw)


def close(a, b, rel=1e-9, abs_=1e-14):
    """Elementwise |a - b| <= rel |b| + abs, NaN where both are NaN (the CSVs keep 10
    significant digits, so rel 1e-9 bounds the rounding)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.shape != b.shape:
        return False
    both = np.isnan(a) & np.isnan(b)
    return bool(np.all(both | (np.abs(a - b) <= rel * np.abs(b) + abs_)))


def read_csv(path):
    """A '#'-commented CSV (or CSV.gz) as (header, rows of strings), read without the
    module."""
    with (gzip.open(path, "rt", encoding="utf-8") if path.endswith(".gz")
          else open(path, encoding="utf-8")) as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    return rows[0], rows[1:]


def columns(path, numeric=True):
    h, rows = read_csv(path)
    out = {}
    for k, name in enumerate(h):
        vals = [r[k] for r in rows]
        try:
            out[name] = np.array([float(v) for v in vals]) if numeric else np.array(vals)
        except ValueError:
            out[name] = np.array(vals)
    return out


def forces_file(folder):
    """step, t, cd, cl of forces.csv(.gz), read here with csv (a restart's overlap: last)."""
    p = os.path.join(folder, "forces.csv")
    opener = open
    if not os.path.exists(p):
        p += ".gz"
        opener = gzip.open
    with opener(p, "rt", encoding="utf-8") as f:
        text = f.read()
    lines = [ln for ln in text.split("\n") if ln and not ln.startswith("#")]
    if not text.endswith("\n"):
        lines = lines[:-1]
    rows = {}
    for ln in lines[1:]:
        v = ln.split(",")
        step = int(v[0])
        for s in [s for s in rows if s >= step]:
            del rows[s]
        rows[step] = (float(v[1]), float(v[2]), float(v[3]))
    a = np.array([rows[s] for s in sorted(rows)])
    return a[:, 0], a[:, 1], a[:, 2]


def plotted(png, boxes, threshold=0.002):
    """The smallest, over the axes, of the fraction of coloured pixels (channels differing by
    > 0.25: the data's colours, not the black, grey and white of frames, grids, text and
    the body) inside the axes, its frame and its legend left out."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image as mi
    img = mi.imread(png)[:, :, :3]
    fracs = []
    for e in boxes:
        x0, y0, x1, y1 = e["axes"]
        mask = np.zeros(img.shape[:2], bool)
        mask[y0 + 3:y1 - 3, x0 + 3:x1 - 3] = True
        if "legend" in e:
            a0, b0, a1, b1 = e["legend"]
            mask[max(b0 - 1, 0):b1 + 2, max(a0 - 1, 0):a1 + 2] = False
        px = img[mask]
        coloured = (px.max(axis=1) - px.min(axis=1)) > 0.25
        fracs.append(coloured.mean() if px.size else 0.0)
    return min(fracs) if fracs else 0.0


def manifest(out):
    with open(os.path.join(out, "figures.json"), encoding="utf-8") as f:
        return {e["number"]: e for e in json.load(f)["figures"]}


def run_of(fig):
    return path_of(fig["facts"]["run"])


# ---- the checks of each figure's data ---------------------------------------------------

def check_history(fig, out):
    folder = os.path.dirname(path_of(fig["facts"]["forces"]))
    cfg = mpspost.open_run(folder).config  # D/U only
    t_s, cd, cl = forces_file(folder)
    t = t_s / cfg.d_over_u
    w, t0 = fig["facts"]["bin_width_over_d_u"], fig["facts"]["t0_over_d_u"]
    idx = np.floor((t - t0) / w).astype(np.int64)
    got = columns(path_of(fig["csv"]))
    ks = np.unique(idx)
    want = {n: [] for n in ("t_first", "cd_min", "cd_max", "cd_mean", "cl_min", "cl_max",
                            "cl_mean")}
    for k in ks:  # the bins by a loop, against the command's reduceat
        m = idx == k
        want["t_first"].append(t[m][0])
        for q, x in (("cd", cd), ("cl", cl)):
            want[q + "_min"].append(x[m].min())
            want[q + "_max"].append(x[m].max())
            want[q + "_mean"].append(x[m].mean())
    ok = close(got["t_first_over_d_u"], want["t_first"]) and all(
        close(got[n], want[n], 1e-9, 1e-12) for n in want if n != "t_first")
    check(ok, f"Fig {fig['number']}: {len(ks)} bins of {w:.3g} D/U: min, max, mean of Cd and Cl "
              f"equal those of {os.path.relpath(folder, SRC)}'s force record (rel 1e-9)")


def check_psd(fig, out):
    got = columns(path_of(fig["csv"]))
    kind = fig["facts"]["spectrum"]
    folder = run_of(fig)
    if kind == "file":
        ref = columns(os.path.join(folder, "lift_spectrum.csv"))
        keep = ref["f_d_over_u"] <= 1.0
        ok = close(got["f_d_over_u"], ref["f_d_over_u"][keep]) and \
            close(got["psd_cl2_per_f"], ref["psd_cl2_per_f"][keep])
        check(ok, f"Fig {fig['number']}: the {keep.sum()} rows up to f D/U = 1 equal "
                  f"{os.path.relpath(folder, SRC)}/lift_spectrum.csv (summarize's)")
        return
    if kind == "summarize":  # summarize on a copy: the same rule as the run's own
        r = mpspost.open_run(folder)
        spec = mpspost.force_statistics(r, MPSFLOW)["spectrum"]
        f = np.array(spec["f_d_over_u"])
        keep = f <= 1.0
        ok = close(got["f_d_over_u"], f[keep]) and \
            close(got["psd_cl2_per_f"], np.array(spec["psd_cl2_per_f"])[keep])
        check(ok, f"Fig {fig['number']}: equals mpsflow summarize's spectrum of the run")
        return
    r = mpspost.open_run(folder)
    t_s, cd, cl = forces_file(folder)
    t = t_s / r.config.d_over_u
    w0, w1 = fig["facts"]["window_over_d_u"]
    x = cl[(t >= w0 - 1e-9) & (t <= w1 + 1e-9)]
    f, p = welch(x, float(np.median(np.diff(t))), max(4, x.size // 4))
    keep = f <= 1.0
    ok = close(got["f_d_over_u"], f[keep]) and close(got["psd_cl2_per_f"], p[keep])
    check(ok, f"Fig {fig['number']}: the Welch spectrum of Cl over {w0:.4g}-{w1:.4g} D/U of the "
              "force record (mpspost.spectrum.welch, itself checked against summarize below)")


def path_of(p):
    return p if os.path.isabs(p) else os.path.join(SRC, p)


def check_centreline(fig, out):
    got = columns(path_of(fig["csv"]), numeric=False)
    series = got["series"]
    re_ = got["re"].astype(float).astype(int)
    x = got["x_over_d"].astype(float)
    u = got["u_over_u"].astype(float)
    for re_s, facts in fig["facts"].items():
        folder = path_of(facts["run"])
        m = (series == "mpsflow") & (re_ == int(re_s))
        if facts["how"] == "centreline.csv":
            ref = columns(os.path.join(folder, "centreline.csv"))
            what = f"{facts['run']}/centreline.csv"
        else:
            d = os.path.join(out, f"post-{re_s}")
            run([sys.executable, POST, folder, "--no-forces", "--quiet", "--out", d])
            ref = columns(os.path.join(d, "centreline.csv"))
            what = f"pipelines/post.py's centreline.csv of {facts['run']}"
        k = (np.abs(ref["x_over_d"]) >= 0.5) & (ref["x_over_d"] >= -2) & \
            (ref["x_over_d"] <= 13)
        check(close(x[m], ref["x_over_d"][k]) and close(u[m], ref["u_mean_over_u"][k]),
              f"Fig 13: Re = {re_s}: {m.sum()} points equal {what}")
        ld = mpspost.recirculation_length(ref["x_over_d"], ref["u_mean_over_u"])
        s = os.path.join(folder, "summary.json")
        if facts["how"] == "centreline.csv" and os.path.exists(s):
            with open(s, encoding="utf-8") as f:
                sj = json.load(f)
            if sj.get("recirculation_length_over_d") is not None:
                check(abs(ld - sj["recirculation_length_over_d"]) < 1e-8 and
                      abs(facts["ld"] - ld) < 1e-9,
                      f"Fig 13: Re = {re_s}: L/D {facts['ld']:.6g} = summary.json's "
                      f"{sj['recirculation_length_over_d']:.10g}")
        mesh = os.path.join(SRC, "results", "openfoam", f"centreline-re{re_s}.csv")
        mm = (series == "mesh") & (re_ == int(re_s))
        if os.path.exists(mesh):
            ref = columns(mesh)
            k = (ref["x_over_d"] >= -2) & (ref["x_over_d"] <= 13)
            check(close(x[mm], ref["x_over_d"][k]) and close(u[mm], ref["u_over_u_n34"][k]),
                  f"Fig 13: Re = {re_s}: {mm.sum()} mesh points equal centreline-re{re_s}.csv "
                  "(N = 34)")


def check_profiles(fig, out, station_set):
    """Figs 4 and 14 against pipelines/post.py's profiles.csv of the same run."""
    folder = run_of(fig)
    d = os.path.join(out, f"post-fig{fig['number']}")
    r = run([sys.executable, POST, folder, "--no-forces", "--quiet", "--out", d])
    check(r.returncode == 0, f"Fig {fig['number']}: pipelines/post.py {folder} exit 0")
    ref = columns(os.path.join(d, "profiles.csv"))
    got = columns(path_of(fig["csv"]), numeric=False)
    cfg = mpspost.open_run(folder).config
    ser = got.get("series", np.array(["mpsflow"] * len(got["x_over_d"])))
    m = ser == "mpsflow"
    gx = got["x_over_d"].astype(float)[m]
    gy = got["y_over_d"].astype(float)[m]
    gu = got["u_over_u"].astype(float)[m]
    ru = ref["u_mean_over_u"].copy()
    inside = (np.abs(ref["x_over_d"] * cfg.d - cfg.centre_x) < 0.5 * cfg.d) & \
        (np.abs(ref["y_m"] - cfg.centre_y) < 0.5 * cfg.d) if cfg.body != "none" else \
        np.zeros(ru.size, bool)
    ru[inside] = np.nan
    check(close(gx, ref["x_over_d"]) and close(gy, ref["y_over_d"]) and close(gu, ru),
          f"Fig {fig['number']}: {m.sum()} points equal post.py's profiles.csv at x/D = "
          f"{', '.join(f'{s:g}' for s in np.unique(ref['x_over_d']))} (probes inside the body "
          "NaN)")
    if station_set == "re40":
        mm = ser == "mesh"
        paper = all(abs(a - b) < 1e-9 for a, b in zip(
            (cfg.length / cfg.d, cfg.height / cfg.d, cfg.centre_x / cfg.d, cfg.centre_y / cfg.d),
            (25, 12, 7, 6)))
        check(fig["facts"]["mesh_drawn"] == paper and (mm.sum() > 0) == paper,
              "Fig 14: the mesh's profiles " + ("drawn (the paper's channel)" if paper else
                                                "not drawn (another channel than the mesh's)"))
        if not paper:
            return
        mesh = os.path.join(SRC, "results", "openfoam", "profiles-re40.csv")
        ref = columns(mesh)
        k = np.isin(ref["x_over_d"], np.unique(gx))
        check(close(got["u_over_u"].astype(float)[mm], ref["u_over_u_n34"][k]) and
              close(got["y_over_d"].astype(float)[mm], ref["y_over_d"][k]),
              f"Fig 14: {mm.sum()} mesh points equal profiles-re40.csv (N = 34)")


def check_pathlines(fig, out):
    folder = run_of(fig)
    r = mpspost.open_run(folder)
    c = r.config
    got = columns(path_of(fig["csv"]))
    ids = fig["facts"]["ids"]
    if r.has("tracks.csv"):
        tr = mpspost.read_tracks(r.path("tracks.csv"))
        what = "the extract's tracks.csv"
    else:
        block = instants.dense_block(r)
        tr = mpspost.pathlines(r, ids, (block[0][0], block[-1][0]))
        what = f"mpspost.pathlines over {len(block)} snapshots"
    ok = True
    n = 0
    for k, i in enumerate(tr["ids"]):
        m = got["id"] == i
        fin = np.isfinite(tr["x"][k])
        n += fin.sum()
        ok = ok and close(got["x_over_d"][m], (tr["x"][k][fin] - c.centre_x) / c.d) and \
            close(got["y_over_d"][m], (tr["y"][k][fin] - c.centre_y) / c.d) and \
            close(got["t_over_d_u"][m], tr["t_s"][fin] / c.d_over_u)
    check(ok and sorted(set(got["id"].astype(int))) == sorted(int(i) for i in tr["ids"]),
          f"Fig 18: ids {ids}: {n} positions equal {what}")
    rev = instants.reversal(r, tr["x"], tr["y"]) / c.d
    # the reversal by a loop over each track's steps, against the array expression
    hand = []
    for k in range(len(tr["ids"])):
        s = 0.0
        for j in range(tr["t_s"].size - 1):
            x0, x1 = tr["x"][k][j], tr["x"][k][j + 1]
            y0 = tr["y"][k][j]
            if np.isfinite(x0) and np.isfinite(x1) and x0 > c.centre_x + c.d / 2 and \
                    x1 > c.centre_x + c.d / 2 and abs(y0 - c.centre_y) < c.d and x1 < x0:
                s += x0 - x1
        hand.append(s / c.d)
    check(close(rev, hand) and close(fig["facts"]["reversal_over_d"], hand),
          f"Fig 18: upstream travel behind the body {', '.join(f'{v:.3g}' for v in hand)} D, "
          "as summed by hand")


def check_cp(fig, out):
    folder = run_of(fig)
    r = mpspost.open_run(folder)
    c = r.config
    got = columns(path_of(fig["csv"]), numeric=False)
    m = got["series"] == "mpsflow"
    surf = columns(os.path.join(folder, "surface_pressure.csv"), numeric=False)
    p = surf["p_mean_pa"].astype(float)
    with open(os.path.join(folder, "summary.json"), encoding="utf-8") as f:
        sj = json.load(f)
    p_ref = fig["facts"]["p_ref_pa"]
    if sj.get("cp_reference_pa") is not None:
        check(abs(p_ref - sj["cp_reference_pa"]) <= 1e-9 * abs(sj["cp_reference_pa"]) + 1e-15,
              f"Fig 19: p_ref {p_ref:.10g} Pa = summary.json's cp_reference_pa (the solver's)")
    order = np.lexsort((surf["id"].astype(int), surf["arc_over_d"].astype(float)))
    cp = (p - p_ref) / (0.5 * c.rho * c.u * c.u)
    check(close(got["cp"][m].astype(float), cp[order]) and
          close(got["arc_over_d"][m].astype(float), surf["arc_over_d"].astype(float)[order]),
          f"Fig 19: {m.sum()} points: (p_mean - p_ref) / (0.5 rho U^2) of "
          f"{fig['facts']['run']}/surface_pressure.csv")
    for face in "ABCD":
        k = (surf["face"] == face) & (np.abs(surf["arc_over_d"].astype(float) % 1.0) > 1e-9)
        mean = float(np.mean(cp[k]))
        key = f"cp_mean_face_{face.lower()}"
        if sj.get(key) is not None:
            check(abs(mean - sj[key]) < 1e-8 and abs(fig["facts"]["faces"][face] - mean) < 1e-9,
                  f"Fig 19: face {face} mean {mean:.6g} = summary.json's {key}")


def check_images(figs):
    for n, e in sorted(figs.items(), key=lambda kv: int(kv[0])):
        if not e["drawn"]:
            continue
        f = plotted(path_of(e["png"]), e["axes_px"])
        check(f >= 0.002, f"Fig {n}: every axes holds plotted data (coloured pixels, legend "
                          f"left out: at least {100 * f:.2f} % of the axes, >= 0.2 %)")


def check_empty_frame_fails(out):
    """The image check on an axes-only frame (a legend with a coloured handle, no data): must
    fail, or the check would pass any frame."""
    sys.path.insert(0, os.path.join(SRC, "pipelines"))
    import figures
    p = figures.plt()
    fg, ax = p.subplots(figsize=(7, 4.2))
    ax.plot([], [], color="C0", label="nothing")
    ax.set_xlim(0, 1)
    ax.legend(loc="upper right")
    ax.set_title("empty")
    png, boxes = figures.save(fg, out, "empty_frame")
    f = plotted(png, boxes)
    check(f < 0.002, f"an axes-only frame is refused by the image check ({100 * f:.3f} %)")


def check_figures(out, mode_text):
    figs = manifest(out)
    drawn = [n for n in LINE_FIGURES if figs[n]["drawn"]]
    check(drawn == list(LINE_FIGURES), f"{mode_text}: every line figure drawn "
                                       f"({', '.join(drawn)}; not: " +
          ", ".join(f"{n} ({figs[n].get('reason')})" for n in LINE_FIGURES
                    if not figs[n]["drawn"]) + ")")
    check(all(not figs[n]["drawn"] and "MPSFLOW_FIGURES_FIELDS=0" in figs[n]["reason"] and
              figs[n]["needs"]["data"] for n in FIELD_FIGURES),
          f"{mode_text}: the field figures {', '.join(FIELD_FIGURES)} listed as not drawn "
          "(renders off here: test mode fields draws them), each with what it needs")
    for n in drawn:
        e = figs[n]
        ok = os.path.getsize(path_of(e["png"])) > 0 and os.path.getsize(path_of(e["csv"])) > 0 \
            and os.path.dirname(path_of(e["png"])) == os.path.dirname(path_of(e["csv"]))
        check(ok, f"Fig {n}: {os.path.basename(e['png'])} with its data "
                  f"{os.path.basename(e['csv'])} beside it")
    with open(os.path.join(out, "README.md"), encoding="utf-8") as f:
        rep = f.read()
    check(all(f"## Fig {n}:" in rep for n in LINE_FIGURES + FIELD_FIGURES) and
          all(f"]({os.path.basename(figs[n]['png'])})" in rep for n in drawn) and
          "## Table 1" in rep, f"{mode_text}: the report names every figure, links every image "
                               "and holds Table 1")
    for n in drawn:
        e = figs[n]
        if n in ("5", "7", "9"):
            check_history(e, out)
        elif n in ("6", "8", "10"):
            check_psd(e, out)
        elif n == "13":
            check_centreline(e, out)
        elif n == "4":
            check_profiles(e, out, "channel")
        elif n == "14":
            check_profiles(e, out, "re40")
        elif n == "18":
            check_pathlines(e, out)
        elif n == "19":
            check_cp(e, out)
    check_images(figs)
    return figs



# ---- the field figures (pvbatch; mode fields, label paraview) -------------------------------

FIELD_STATE = {"3": "particles", "11": "particles", "15": "particles", "12": "streamlines",
               "16": "streamlines", "17": "vorticity", "20": "vorticity"}
# a field panel: at least this fraction of its pixels coloured (channels differing by > 0.25);
# the state's colour legend alone covers about 1 % of a panel, a blank render none
FIELD_PIXELS = 0.05


def h5_snapshot(path):
    """points (N x 2), velocity (N x 2), id, type, time of a snapshot, read with h5py."""
    import h5py
    with h5py.File(path, "r") as h:
        g = h["VTKHDF"]
        return {"xy": np.asarray(g["Points"])[:, :2], "vel": np.asarray(g["PointData/velocity"])[:, :2],
                "id": np.asarray(g["PointData/id"]).astype(np.int64),
                "type": np.asarray(g["PointData/type"]).astype(np.int64),
                "time": float(np.asarray(g["FieldData/TimeValue"])[0])}


def gaussian(snap, x, y, dx):
    """The velocity at (x, y) (m) by flowviz.particle_grid's kernel, summed by hand: weights
    exp(-(s r / R)^2) within R = 3 dx, s = 4 (vtkGaussianKernel's form), every particle (walls
    included)."""
    r2 = (snap["xy"][:, 0] - x) ** 2 + (snap["xy"][:, 1] - y) ** 2
    R2 = (3.0 * dx) ** 2
    w = np.where(r2 <= R2, np.exp(-16.0 * r2 / R2), 0.0)
    return (w[:, None] * snap["vel"]).sum(axis=0) / w.sum()


def check_field(n, e, out):
    state = FIELD_STATE[n]
    folder = run_of(e)
    cfg = mpspost.open_run(folder).config
    d, u, dx, du = cfg.d, cfg.u, cfg.d / cfg.d_over_dx, cfg.d_over_u
    cx, cy = cfg.centre_x / d, cfg.centre_y / d
    got = columns(path_of(e["csv"]))
    panels = e["facts"]["panels"]
    check(len(e["sources"]) == len(panels) and sorted(set(got["panel"].astype(int))) ==
          list(range(1, len(panels) + 1)), f"Fig {n}: {len(panels)} panels in the CSV, each "
                                           "with its snapshot")
    f = plotted(path_of(e["png"]), e["axes_px"])
    check(f >= FIELD_PIXELS, f"Fig {n}: every panel holds the rendered field ({100 * f:.1f} % "
                             f"of its pixels coloured, >= {100 * FIELD_PIXELS:g} %)")
    for k, (p, snap_path) in enumerate(zip(panels, e["sources"])):
        s = h5_snapshot(path_of(snap_path))
        sel = got["panel"] == k + 1
        t = got["t_over_d_u"][sel]
        check(np.all(np.abs(t - s["time"] / du) < 1e-5 * max(1.0, s["time"] / du)) and
              f"t U/D = {s['time'] / du:.4g}" in p["title"],
              f"Fig {n} panel {k + 1}: shows {os.path.basename(snap_path)} at t U/D = "
              f"{s['time'] / du:.6g}, its title says so")
        if p["target_over_d_u"] is not None:
            series = mpspost.open_run(folder).series()
            ts = np.array([a for a, _ in series]) / du
            frac = {"0": 0.0, "T/5": 0.2, "2T/5": 0.4, "3T/5": 0.6, "4T/5": 0.8, "T/2": 0.5}
            target = e["facts"]["t0_over_d_u"] + frac[p["phase"]] * e["facts"]["period_over_d_u"]
            near = ts[np.argmin(np.abs(ts - target))]
            check(abs(near - s["time"] / du) < 1e-6 * near and
                  abs(target - p["target_over_d_u"]) < 1e-9 * target,
                  f"Fig {n} panel {k + 1}: phase {p['phase']}: the snapshot nearest t0 + f T = "
                  f"{target:.6g} D/U")
        x, y = got["x_over_d"][sel] * d, got["y_over_d"][sel] * d
        uu, vv = got["u_over_u"][sel] * u, got["v_over_u"][sel] * u
        if state == "particles":
            ids = got["id"][sel].astype(np.int64)
            order = np.argsort(s["id"])
            at = order[np.searchsorted(s["id"], ids, sorter=order)]
            ok = np.all(s["id"][at] == ids)
            sp = np.hypot(s["vel"][at, 0], s["vel"][at, 1]) / u
            ok &= close(got["speed_over_u"][sel], sp, 1e-6, 1e-9)
            ok &= close(x, s["xy"][at, 0], 1e-6, 1e-9 * d) and close(y, s["xy"][at, 1], 1e-6,
                                                                        1e-9 * d)
            crop = e["facts"]["crop"]
            if crop:
                inside = (s["xy"][:, 0] > crop[0] * d + 1e-6 * d) & \
                    (s["xy"][:, 0] < crop[1] * d - 1e-6 * d) & \
                    (s["xy"][:, 1] > crop[2] * d + 1e-6 * d) & (s["xy"][:, 1] < crop[3] * d - 1e-6 * d)
                ok &= bool(np.all(np.isin(s["id"][inside], ids)))
                ok &= bool(np.all((x >= crop[0] * d - 1e-6 * d) & (x <= crop[1] * d + 1e-6 * d)))
                what = "the particles inside the crop"
            else:
                ok &= ids.size == s["id"].size
                what = "every particle"
            check(bool(ok), f"Fig {n} panel {k + 1}: {ids.size} rows: {what} of the snapshot "
                            "(h5py), speed |u|/U and positions within 1e-6")
        elif state == "vorticity":
            xs, ys = np.unique(np.round(x / dx, 6)), np.unique(np.round(y / dx, 6))
            nx, ny = xs.size, ys.size
            ok = nx * ny == x.size
            order = np.lexsort((x, y))
            U = uu[order].reshape(ny, nx)
            V = vv[order].reshape(ny, nx)
            W = got["omega_d_over_u"][sel][order].reshape(ny, nx)
            h = (x.max() - x.min()) / (nx - 1)
            dvdx = (V[1:-1, 2:] - V[1:-1, :-2]) / (2 * h)
            dudy = (U[2:, 1:-1] - U[:-2, 1:-1]) / (2 * h)
            ok &= close(W[1:-1, 1:-1], (dvdx - dudy) * d / u, 0, 1e-3)
            rng = np.random.default_rng(int(n) * 10 + k)
            picks = rng.choice(x.size, 20, replace=False)
            worst = max(float(np.max(np.abs(gaussian(s, x[i], y[i], dx) - (uu[i], vv[i])))) / u
                        for i in picks)
            ok &= worst < 1e-4
            check(bool(ok), f"Fig {n} panel {k + 1}: a {nx} x {ny} grid; omega D/U = central "
                            f"differences of its velocity (1e-3); its velocity at 20 points = "
                            f"the Gaussian kernel over the snapshot's particles (largest "
                            f"difference {worst:.2g} U, < 1e-4 U)")
        else:
            sp = got["speed_over_u"][sel]
            far = np.flatnonzero((np.abs(x / d - cx) > 1.0) | (np.abs(y / d - cy) > 1.0))
            rng = np.random.default_rng(int(n) * 10 + k)
            picks = rng.choice(far, min(20, far.size), replace=False)
            worst = max(float(np.max(np.abs(gaussian(s, x[i], y[i], dx) - (uu[i], vv[i])))) / u
                        for i in picks)
            behind = (x / d > cx + 0.5) & (x / d < cx + 3.0)
            both = bool(np.any(behind & (y / d > cy + 0.1)) and np.any(behind & (y / d < cy - 0.1)))
            check(close(sp, np.hypot(uu, vv) / u, 1e-5, 1e-6) and worst < 0.05 and both,
                  f"Fig {n} panel {k + 1}: {x.size} streamline points: speed = |u|/U, u at 20 "
                  f"points beyond a body length from it = the Gaussian kernel over the "
                  f"snapshot within {worst:.2g} U (< 0.05: the tracer interpolates the grid "
                  "linearly), lines behind the body on both sides")
    if n == "12":
        back = (got["x_over_d"] > cx + 0.5) & (got["u_over_u"] < 0)
        check(bool(np.any(back & (got["y_over_d"] > cy)) and np.any(back & (got["y_over_d"] < cy))),
              "Fig 12: streamlines reverse (u < 0) behind the body above and below the centreline "
              "(the two eddies)")


def check_blank_panel_fails(out):
    """The field image check on a composed figure whose panel is a blank render: must fail."""
    sys.path.insert(0, os.path.join(SRC, "pipelines"))
    import figures
    import matplotlib.image as mi
    blank = os.path.join(out, "blank_panel.png")
    mi.imsave(blank, np.ones((figures.PANEL_SIZE[1], figures.PANEL_SIZE[0], 3)))

    class Ctx:
        pass
    ctx = Ctx()
    ctx.out = out

    class F:
        name = "blank_field"
    png, boxes = figures.compose(ctx, F, [{"png": blank, "title": "blank"}], "blank", 1)
    f = plotted(png, boxes)
    check(f < FIELD_PIXELS, f"a blank panel is refused by the field image check "
                            f"({100 * f:.2f} %)")


def fields():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK, exist_ok=True)
    out = os.path.join(WORK, "report")
    given = [os.path.join(RUNS, n) for n in ("channel-short", "square-re40-short",
                                             "square-re200-short")]
    given.append(os.path.join(SRC, "results", "square-re1000", "d25"))
    env = dict(ENV, MPSFLOW_FIGURES_FIELDS="1")
    r = subprocess.run([sys.executable, FIGURES] + given + ["--out", out], capture_output=True,
                       text=True, env=env)
    print(r.stdout + r.stderr[-3000:])
    check(r.returncode == 0, "figures.py RUN... (the short runs, fields on) exit 0")
    if r.returncode != 0:
        return
    figs = manifest(out)
    drawn = [n for n in FIELD_FIGURES if figs[n]["drawn"]]
    check(drawn == ["3", "11", "12", "15", "16", "17"] and
          "no particle snapshots" in figs["20"]["reason"],
          f"field figures drawn: {', '.join(drawn)}; Fig 20 not drawn: {figs['20'].get('reason')}")
    with open(os.path.join(out, "README.md"), encoding="utf-8") as f:
        rep = f.read()
    for n in drawn:
        e = figs[n]
        check(e["coarse"] is False and os.path.dirname(path_of(e["png"])) ==
              os.path.dirname(path_of(e["csv"])) and f"]({os.path.basename(e['png'])})" in rep,
              f"Fig {n}: image and CSV beside it, in the report")
        check_field(n, e, out)
    check(not any(name.endswith((".panel1.png", ".render.csv")) for name in os.listdir(out)),
          "no panel image or render CSV left in the output folder")
    check_blank_panel_fails(WORK)

def short():
    shutil.rmtree(WORK, ignore_errors=True)  # the coarse runs made afresh by this build
    os.makedirs(WORK, exist_ok=True)
    out = os.path.join(WORK, "report")
    r = run([sys.executable, FIGURES, "--coarse", "short", "--runs", RUNS, "--out", out])
    print(r.stdout + r.stderr[-3000:])
    check(r.returncode == 0, "figures.py (no RUN, --coarse short) exit 0")
    if r.returncode != 0:
        return
    figs = check_figures(out, "no RUN")
    check(figs["4"]["coarse"] and
          not any(figs[n]["coarse"] for n in ("5", "6", "7", "8", "9", "10", "13", "14", "18",
                                              "19")),
          "no RUN: Fig 4 from the coarse channel run (labelled coarse), Figs 14 and 18 from the "
          "committed D/dx = 25 extracts, the others from the committed results")
    with open(os.path.join(out, "README.md"), encoding="utf-8") as f:
        rep = f.read()
    check(f"{os.path.basename(figs['4']['png'])}) (coarse)" in rep and
          f"{os.path.basename(figs['14']['png'])}) (coarse)" not in rep,
          "no RUN: the report's list marks Fig 4 coarse, Fig 14 not")
    with open(os.path.join(out, "table1.csv"), encoding="utf-8") as f, \
            open(os.path.join(SRC, "docs", "table1.csv"), encoding="utf-8") as g:
        check(f.read() == g.read(), "Table 1: table1.csv equals docs/table1.csv (bench/table1.py)")
    # reused, not made again: the second call finds the runs complete
    r2 = run([sys.executable, FIGURES, "--coarse", "short", "--runs", RUNS, "--out", out,
              "--quiet"])
    check(r2.returncode == 0 and "coarse run (" not in r2.stderr,
          "a second call reuses the coarse runs (no mpsflow run)")
    # the short Re = 40 and 200 runs, which the extracts made unnecessary above
    for role in ("re40", "re200"):
        r = run([sys.executable, FIGURES, "--coarse", "short", "--runs", RUNS, "--coarse-run",
                 role, "--quiet"])
        check(r.returncode == 0, f"--coarse-run {role} --coarse short: exit 0")
    # the runs themselves as RUNs, with a committed Re = 1000 result
    out2 = os.path.join(WORK, "given")
    given = [os.path.join(RUNS, n) for n in ("channel-short", "square-re40-short",
                                             "square-re200-short")]
    given.append(os.path.join(SRC, "results", "square-re1000", "d25"))
    r = run([sys.executable, FIGURES] + given + ["--out", out2, "--quiet"])
    print(r.stdout + r.stderr[-3000:])
    check(r.returncode == 0, "figures.py RUN... exit 0")
    if r.returncode == 0:
        figs = check_figures(out2, "RUNs given")
        with open(os.path.join(out2, "README.md"), encoding="utf-8") as f:
            check("### The runs given" in f.read(), "RUNs given: the report tabulates them")
    # one run: its own figures, the others listed as not drawn
    out3 = os.path.join(WORK, "one")
    r = run([sys.executable, FIGURES, given[2], "--out", out3, "--quiet"])
    figs = manifest(out3) if r.returncode == 0 else {}
    check(r.returncode == 0 and all(figs[n]["drawn"] for n in ("7", "8", "13", "18")) and
          all(not figs[n]["drawn"] and "no run for" in figs[n]["reason"]
              for n in ("4", "5", "14", "19")),
          "one Re = 200 run: Figs 7, 8, 13, 18 drawn; 4, 5, 14, 19 not drawn: no run for that "
          "Re")
    # the module's Welch is summarize's: the committed Re = 200 spectrum reproduced
    res = os.path.join(SRC, "results", "square-re200", "d25")
    rr = mpspost.open_run(res)
    with open(os.path.join(res, "summary.json"), encoding="utf-8") as f:
        sj = json.load(f)
    t_s, cd, cl = forces_file(res)
    t = t_s / rr.config.d_over_u
    a, b, n = sj["avg_start_over_d_u"], sj["avg_end_over_d_u"], sj["n_periods"]
    dt = float(np.median(np.diff(t)))
    nper = math.ceil((8 if n >= 16 else 4) * (b - a) / n / dt)
    fr, p = welch(cl[(t >= a) & (t <= b)], dt, nper)
    ref = columns(os.path.join(res, "lift_spectrum.csv"))
    check(close(fr, ref["f_d_over_u"], 1e-8, 1e-12) and
          close(p, ref["psd_cl2_per_f"], 1e-8, 1e-9 * ref["psd_cl2_per_f"].max()),
          f"mpspost.spectrum.welch = summarize's spectrum of {os.path.relpath(res, SRC)} "
          f"({fr.size} bins, nperseg {nper}; rel 1e-8)")
    # Parseval and the peak of a sampled sine
    dtt = 0.01
    tt = np.arange(20000) * dtt
    fr, p = welch(0.7 * np.sin(2 * np.pi * 0.15 * tt) + 0.3, dtt, 2667)
    check(abs(p.sum() * (fr[1] - fr[0]) - 0.245) < 1e-5 and abs(fr[np.argmax(p)] - 0.15) <
          (fr[1] - fr[0]), "welch: a sine of amplitude 0.7 at f = 0.15: sum(psd) df = 0.245 "
                           "(1e-5), the peak within a bin of 0.15")
    check_empty_frame_fails(WORK)


def extract():
    src = os.path.join(RUNS, "square-re200-short")
    out = os.path.join(WORK, "square-re200-short")
    shutil.rmtree(out, ignore_errors=True)
    r = run([sys.executable, EXTRACT, src, "--out", out])
    print(r.stdout + r.stderr[-2000:])
    check(r.returncode == 0, "extract.py on the short Re = 200 run exit 0")
    if r.returncode != 0:
        return
    with open(os.path.join(out, "extract.json"), encoding="utf-8") as f:
        rec = json.load(f)
    sizes = {n: os.path.getsize(os.path.join(out, n)) for n in rec["files"]}
    check(all(s < 5e6 for s in sizes.values()) and sizes == rec["files"],
          f"every file under 5 MB (largest {max(sizes.values()) / 1e6:.2f} MB), as recorded")
    import h5py
    with h5py.File(os.path.join(out, "means.hdf"), "r") as h:
        kinds = {n: d.dtype for n, d in h["VTKHDF/PointData"].items()}
    check(all(kinds[n] == np.float32 for n in ("u_mean", "v_mean", "p_mean")),
          "means.hdf in single precision")
    a, b = mpspost.open_run(src).means(), mpspost.open_run(out).means()
    check(close(b.u, a.u.astype(np.float32).astype(float), 0, 0) and
          close(b.p, a.p.astype(np.float32).astype(float), 0, 0) and
          (b.samples == a.samples).all() and b.t_start == a.t_start and
          b.n_samples == a.n_samples, "means.hdf: the run's means rounded to single precision, "
                                      "the same window and samples")
    run_s, ext = mpspost.open_run(src), mpspost.open_run(out)
    c = run_s.config
    box = rec["box_m"]
    ok = True
    for k in rec["snapshots"]:
        s0 = mpspost.Snapshot(os.path.join(src, k["source"]))
        s1 = mpspost.Snapshot(os.path.join(out, k["file"]))
        x, y = s0.points[:, 0], s0.points[:, 1]
        inb = (x >= box[0]) & (x <= box[1]) & (y >= box[2]) & (y <= box[3])
        ok = ok and s1.points.dtype == np.float32 and (s1.id == s0.id[inb]).all() and \
            close(s1.points, s0.points[inb].astype(np.float32).astype(float), 0, 0) and \
            close(s1.velocity, s0.velocity[inb].astype(np.float32).astype(float), 0, 0) and \
            s1.time == s0.time and (s1.type == s0.type[inb]).all()
    check(ok, f"{len(rec['snapshots'])} snapshots: exactly the particles inside the box "
              f"{', '.join(f'{v:g}' for v in rec['box_over_d_from_centre'])} D, their values "
              "rounded to single precision, the time kept")
    check([e[0] for e in ext.series()] == sorted(s1 for s1 in {
        k["time_over_d_u"] * c.d_over_u for k in rec["snapshots"]}),
        "particles.hdf.series lists the kept snapshots in time order")
    ph = rec.get("phases")
    check(ph is not None, "a shedding run: the snapshots at phases of one period")
    if ph:
        spacing = float(np.min(np.diff([t for t, _ in instants.dense_block(run_s)]))) / \
            c.d_over_u
        with open(os.path.join(src, "summary.json"), encoding="utf-8") as f:
            sj = json.load(f)
        period = 1.0 / sj["st_zero_crossing"]
        t0 = sj["avg_end_over_d_u"] - ph["periods_back"] * period
        ok = abs(ph["period_over_d_u"] - period) < 1e-9 and abs(ph["t0_over_d_u"] - t0) < 1e-9
        for k in rec["snapshots"]:
            want = t0 + k["phase"] * period
            ok = ok and abs(k["target_over_d_u"] - want) < 1e-9 and \
                abs(k["time_over_d_u"] - want) <= 0.5 * spacing + 1e-9
        check(ok, f"phases {', '.join(k['phase_text'] for k in rec['snapshots'])}: phase 0 at "
                  f"{t0:.4g} D/U (summarize's last up-crossing {sj['avg_end_over_d_u']:.4g} "
                  f"minus {ph['periods_back']} periods of {period:.4g}), each snapshot within "
                  f"half a spacing ({spacing / 2:g} D/U) of its instant")
    tr = mpspost.read_tracks(os.path.join(out, "tracks.csv"))
    block = instants.dense_block(run_s)
    ref = mpspost.pathlines(run_s, tr["ids"], (block[0][0], block[-1][0]))
    fin = np.isfinite(ref["x"])
    check(close(tr["x"][fin], ref["x"][fin], 0, 0) and close(tr["y"][fin], ref["y"][fin], 0, 0)
          and np.isnan(tr["x"][~fin]).all() if tr["x"].shape == ref["x"].shape else False,
          f"tracks.csv: ids {rec['pathline_ids']} as mpspost.pathlines gives them on the run")
    ch = instants.choose_pathline_ids(run_s, block)
    check(ch["ids"] == rec["pathline_ids"], "tracks.csv: the ids choose_pathline_ids picks")
    # the extract as a RUN: Figs 13 and 18 from it
    fo = os.path.join(WORK, "figures")
    r = run([sys.executable, FIGURES, out, "--out", fo, "--quiet"])
    figs = manifest(fo) if r.returncode == 0 else {}
    check(r.returncode == 0 and figs["18"]["drawn"] and figs["13"]["drawn"] and
          not figs["7"]["drawn"], "figures.py EXTRACT: Figs 13 and 18 drawn from it, Fig 7 not "
                                  "(no force record in an extract)")
    if figs.get("18", {}).get("drawn"):
        check_pathlines(figs["18"], fo)
    # a size limit that the snapshots exceed: exit 1, the file named, nothing left over it
    out2 = os.path.join(WORK, "small")
    r = run([sys.executable, EXTRACT, src, "--out", out2, "--max-mb", "0.01", "--no-means",
             "--quiet"])
    check(r.returncode == 1 and "over the 0.01 MB limit" in r.stderr and
          r.stderr.strip().startswith(out2) and not any(
              f.endswith(".tmp") for _, _, fs in os.walk(out2) for f in fs),
          f"--max-mb 0.01: exit 1, '{r.stderr.strip()[:90]}...'")


def errors():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK, exist_ok=True)
    res = os.path.join(SRC, "results", "square-re200", "d10")

    def case(what, args, name, code=2, pattern=None):
        r = run([sys.executable, FIGURES] + args + ["--quiet"])
        err = r.stderr.strip().splitlines()
        ok = r.returncode == code and len(err) == 1 and err[0].startswith(name) and \
            (pattern is None or pattern in err[0])
        check(ok, f"{what}: exit {r.returncode}, '{err[0] if err else ''}'")

    def copy(name):
        d = os.path.join(WORK, name)
        shutil.rmtree(d, ignore_errors=True)
        shutil.copytree(res, d)
        return d

    out = os.path.join(WORK, "out")
    case("a missing run folder", [os.path.join(WORK, "nothing"), "--out", out],
         os.path.join(WORK, "nothing"), pattern="missing")
    d = copy("cut")
    with gzip.open(os.path.join(d, "forces.csv.gz"), "rb") as f:
        data = f.read()
    with open(os.path.join(d, "forces.csv.gz"), "wb") as f:
        f.write(gzip.compress(data)[:len(data) // 20])
    case("a truncated forces.csv.gz", [d, "--out", out], os.path.join(d, "forces.csv.gz"))
    d = copy("foreign-forces")
    with gzip.open(os.path.join(d, "forces.csv.gz"), "wt") as f:
        f.write("time,drag\n1,2\n")
    case("a foreign forces.csv.gz", [d, "--out", out], os.path.join(d, "forces.csv.gz"),
         pattern="header")
    d = copy("cut-centreline")
    p = os.path.join(d, "centreline.csv")
    with open(p, encoding="utf-8") as f:
        text = f.read()
    with open(p, "w", encoding="utf-8") as f:
        f.write(text[:len(text) // 2])
    case("a truncated centreline.csv", [d, "--out", out], p)
    d = copy("foreign-config")
    with open(os.path.join(d, "config.ini"), "w", encoding="utf-8") as f:
        f.write("[server]\nport = 80\n")
    case("a foreign config.ini", [d, "--out", out], os.path.join(d, "config.ini"))
    d = copy("re100")
    p = os.path.join(d, "config.ini")
    with open(p, encoding="utf-8") as f:
        text = f.read()
    with open(p, "w", encoding="utf-8") as f:
        f.write(text.replace("nu = 1e-06", "nu = 2e-06"))
    case("a run at Re = 100", [d, "--out", out], p, pattern="Re = U D / nu = 100")
    case("two runs at Re = 200", [res, copy("again"), "--out", out],
         os.path.join(WORK, "again"), pattern="a second run")
    d = copy("cut-summary")
    p = os.path.join(d, "summary.json")
    with open(p, encoding="utf-8") as f:
        text = f.read()
    with open(p, "w", encoding="utf-8") as f:
        f.write(text[:len(text) // 2])
    case("a truncated summary.json", [d, "--out", out], p)
    # a coarse-run folder holding another run: refused, nothing started or overwritten
    runs = os.path.join(WORK, "runs")
    d = os.path.join(runs, "square-re200-short")
    os.makedirs(d, exist_ok=True)
    shutil.copy(os.path.join(res, "config.ini"), os.path.join(d, "config.ini"))
    before = open(os.path.join(d, "config.ini"), encoding="utf-8").read()
    case("a coarse run's folder holding another run", ["--coarse-run", "re200", "--coarse",
                                                       "short", "--runs", runs], d,
         pattern="move it away")
    check(open(os.path.join(d, "config.ini"), encoding="utf-8").read() == before and
          os.listdir(d) == ["config.ini"], "that folder left as it was")
    blocker = os.path.join(WORK, "blocker")
    with open(blocker, "w", encoding="utf-8") as f:
        f.write("a file, not a folder\n")
    case("an output folder that cannot be made", [res, "--out", os.path.join(blocker, "x")],
         os.path.join(blocker, "x"), code=1)
    r = run([sys.executable, EXTRACT, os.path.join(WORK, "nothing"), "--out", out, "--quiet"])
    check(r.returncode == 2 and r.stderr.strip().startswith(os.path.join(WORK, "nothing")),
          f"extract.py of a missing run: exit {r.returncode}, '{r.stderr.strip()}'")
    d = copy("cut-means")
    with open(os.path.join(d, "means.hdf"), "wb") as f:
        f.write(b"\x89HDF\r\n\x1a\n" + b"\0" * 100)
    r = run([sys.executable, EXTRACT, d, "--out", os.path.join(WORK, "ex"), "--quiet"])
    check(r.returncode == 2 and r.stderr.strip().startswith(os.path.join(d, "means.hdf")),
          f"extract.py of a run with a damaged means.hdf: exit {r.returncode}, "
          f"'{r.stderr.strip()[:100]}'")


{"short": short, "extract": extract, "errors": errors, "fields": fields}[MODE]()
print(f"{'FAIL' if fails else 'PASS'}: {fails} failures")
sys.exit(1 if fails else 0)
