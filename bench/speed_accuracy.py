#!/usr/bin/python3
"""speed_accuracy.py - each run's error against the converged mesh reference over its wall time
per D/U (the speed-against-accuracy chart), the resolution study, and Table 1 side by side;
from the committed results only (nothing is re-run).

usage: bench/speed_accuracy.py [--results DIR] [--converged FILE] [--csv FILE] [--png FILE]
                               [--table1 FILE] [--re RE ...]
       defaults: results, RESULTS/openfoam/converged.json, docs/speed-accuracy.csv,
       docs/speed-accuracy.png, docs/table1.csv (bench/table1.py; "" leaves it out), and every
       Re that has runs under RESULTS/square-re<RE>/ or a key re<RE> in the converged file
exit 0; 2 on a missing or unreadable input (the file named)

The error axis. Error of a run = 100 (f - f_ref) / f_ref per cent, f the run's recorded value
and f_ref the converged mesh reference: results/openfoam/converged.json, key re<RE>, the value
of the finest graded mesh (`cd`, `st`, `cl_rms`, `recirculation_length_over_d`), with its grid
convergence index `<key>_gci` (a fraction; Roache's GCI, safety factor 1.25, bench/openfoam/
gci.py) shaded as the band +-100 GCI per cent around zero. A Re (or a quantity) that the file
does not hold falls back to the resolution study's own value (below): mpsflow's extrapolate or
finest value, else pimpleFoam's on the uniform meshes, and the CSV's `reference_source` says
which. A key re<RE> added to the converged file is picked up as it stands.

Recorded values (read at run time, so a summary recomputed under another averaging rule is
charted as it stands):
  mpsflow:  RESULTS/square-re<RE>/d<NN>/summary.json (scripts/validate.sh) and d<NN>-cfl<X>/
            (the same D/dx at another time step), and z<NN>/ (refined zones, D/dx = NN at the
            body: charted, "mesh" zones in the CSV, not points of the resolution study);
            other variants (d10-outlet30d, d25-from250, ...) are not points of the study:
            cd_mean, st_zero_crossing, cl_rms (raw) and
            cl_rms_filtered (Cl low-passed at 5 St, docs/statistics.md: the raw value carries
            the particle noise), recirculation_length_over_d; over the averaging rule's own
            window (avg_start_over_d_u - avg_end_over_d_u).
  OpenFOAM, graded meshes (the reference's own): RESULTS/openfoam/graded/re<RE>-g<N>/
            result.json (cd, st, cl_rms, recirculation_length_over_d) and case.json (pieces
            with wall time and processes); N cells along each body side.
  OpenFOAM, uniform meshes: RESULTS/openfoam/re<RE>-n<N>/run.json (bench/openfoam/run.sh:
            cd_mean, st and cl_rms over the second half of the run); N cells per D.
Cost (x axis, log): wall seconds per D/U as recorded, on the cores stated (CSV `cores`, point
labels): mpsflow summary wall_s over the D/U of its last piece (steps_this_run dt), on
`threads` OpenMP threads; pimpleFoam's s_per_d_u, of the last piece on a graded mesh (its `np`
processes; serial unless np > 1), the whole run on a uniform one (serial). simpleFoam (steady,
Re = 40) has no time per D/U: its points are ticks at the panel's right edge and the CSV gives
its total wall seconds. Runs were made at different times with different binaries and loads
(column `binary`), so read the cost axis to a factor of about 2 (docs/benchmarks.md).
No error bars: the statistical errors at hand (CSV `stat_error`: 10 D/U or 5 D/U block means,
the periods' scatter for St) are those of the common-window values below, not of the record's
own window, which is often several times longer (Re = 1000).

The resolution study (printed, and the CSV's own_* and fit_all_* columns) compares the
resolutions of one code over one window: for a steady case the runs have different lengths
and Cd still drifts by about 5e-4 per D/U at 30-80 D/U, more than the resolution changes it;
so there Cd is re-averaged from each force series over one common window, the last 20 D/U
that every run of that Re covers, with its statistical error (the standard error of its 5 D/U
block means). Differences between resolutions within twice their combined error are not
extrapolated: the finest value is the study's value, the error its own.
For a shedding case mpsflow's Cd and St are likewise taken over one window every run covers,
from 20 D/U after the latest start (a run started with --init-from begins at its source's time
and adjusts) to the earliest end: St from the up-crossings of Cl low-passed at f D/U = 0.5, Cd
over those whole periods (bench/sensitivity.py), the Cd error from 10 D/U block means, St's
from the scatter of the periods. pimpleFoam's uniform-mesh shedding values are its run.json's.
These window values are the CSV's `common_window_value`; the chart's `value` is the record's.

Extrapolation, per code and quantity, over the three finest spacings h1 < h2 < h3 at the
code's reference time step (CFL 0.2 for mpsflow, the smallest dt for a given D/dx being a
time-step variant), for f(h) = f0 + C h^p (generalised Richardson, unequal ratios):
    (f3 - f2) / (f2 - f1) = (h3^p - h2^p) / (h2^p - h1^p)
solved for the observed order p by bisection on [0.05, 8]; then C and f0. When the ratio
has no root there (oscillating or stalled differences) p and f0 are reported as not
available and the reason is printed; with two spacings nothing is extrapolated.
How far that extrapolation can be trusted, two ways (printed, and columns of the CSV):
  - its spread over the statistical errors: the three values drawn from normal distributions
    of their errors (Monte Carlo, 20,000 draws, fixed seed), the 16th-84th percentiles of f0
    and p over the draws that have an order, and the share that have none;
  - every spacing at once (four or more): f0 + C h^p fitted by weighted least squares
    (weights 1/error^2, p scanned on [0.05, 8] by 0.01), with its chi^2 and degrees of freedom:
    a three-point order that the coarser spacings contradict shows as a different f0 and p
    here, and a chi^2 far above the degrees of freedom says no single power fits them all.

CSV (one row per run and quantity): code, mesh (particles, uniform, graded), run (its folder
under RESULTS), re, resolution with resolution_kind (D/dx; cells per D; N cells per body side),
dt_over_d_u, time_step (reference or smaller), quantity, value, window_d_u (the record's
averaging window; none for L/D, from time means), reference, reference_gci (a fraction, as in
converged.json), reference_gci_percent, error_percent, reference_source, wall_s_per_d_u, wall_s
(mpsflow: the last piece's, as its summary; OpenFOAM: the run's pieces together), cores,
stat_error, common_window_value, common_window_d_u, own_* / fit_all_* (the study), binary,
source.
"""
import argparse
import csv
import glob
import json
import math
import os
import random
import re
import sys

# bench/sensitivity.py (fixed-window statistics) is imported where it is used: it needs numpy,
# and the extrapolation functions tested by tests/test_extrapolation.py do not
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

QUANTITIES = {"cd": "Cd", "st": "St", "cl_rms": "Cl rms", "cl_rms_lp": "Cl rms low-passed",
              "ld": "L/D"}
# the converged file's key of each quantity (mpsflow's low-passed Cl rms is compared with the
# mesh's Cl rms: the mesh code's lift carries no particle noise)
REFERENCE_KEYS = {"cd": "cd", "st": "st", "cl_rms": "cl_rms", "cl_rms_lp": "cl_rms",
                  "ld": "recirculation_length_over_d"}
# mpsflow's summary.json key of each quantity
SUMMARY_KEYS = {"cd": "cd_mean", "st": "st_zero_crossing", "cl_rms": "cl_rms",
                "cl_rms_lp": "cl_rms_filtered", "ld": "recirculation_length_over_d"}
STUDY = ("cd", "st", "ld")  # the quantities the resolution study takes over a common window


class InputError(Exception):
    """A missing or unreadable input; the message names the file (exit 2)."""


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        raise InputError(f"{path}: {e}") from None


def need(d, key, path):
    if d.get(key) is None:
        raise InputError(f"{path}: key '{key}' missing or null")
    return d[key]


def steady(re_):
    return re_ < 50  # below the square cylinder's onset of shedding (Re about 45-50)


def quantities(re_):
    return ["cd", "ld"] if steady(re_) else ["cd", "st", "cl_rms", "cl_rms_lp"]


def mpsflow_rows(root, re_, pattern=r"d\d+(-cfl[0-9.]+)?", mesh="particles"):
    """Every mpsflow run of the study at this Re (dNN and its time-step twins dNN-cflX; another
    `pattern` for other variants, e.g. the zoned runs zNN, D/dx = NN at the body, with mesh
    "zones"): the record's values under "rec", the study's (replaced by the common-window
    values later) under the quantity's own key."""
    rows = []
    for path in sorted(glob.glob(os.path.join(root, f"square-re{re_}", "*", "summary.json"))):
        if not re.fullmatch(pattern, os.path.basename(os.path.dirname(path))):
            continue
        s = read_json(path)
        steps = s.get("steps_this_run") or 0
        dtu = s.get("dt_over_d_u") or 0
        span = steps * dtu
        rec = {q: s.get(k) for q, k in SUMMARY_KEYS.items()}
        window = ""
        if s.get("avg_start_over_d_u") is not None and s.get("avg_end_over_d_u") is not None:
            window = f"{s['avg_start_over_d_u']:.1f}-{s['avg_end_over_d_u']:.1f}"
        rows.append({
            "code": "mpsflow", "mesh": mesh, "re": re_,
            "resolution": int(round(s.get("d_over_dx_body") or need(s, "d_over_dx", path))),
            "resolution_kind": "D/dx" if mesh == "particles" else "D/dx at the body",
            "dt_over_d_u": dtu, "threads": s.get("threads", 1),
            "s_per_d_u": need(s, "wall_s", path) / span if span > 0 else float("nan"),
            "wall_s": s["wall_s"], "rec": rec, "rec_window": window,
            "cd": rec["cd"], "st": rec["st"], "ld": rec["ld"],
            "d_over_u": need(s, "t_end_s", path) / need(s, "t_end_over_d_u", path),
            "binary": s.get("commit", ""), "source": os.path.dirname(path)})
    return rows


def openfoam_rows(root, re_):
    """pimpleFoam on the uniform meshes (bench/openfoam/run.sh), N cells per D."""
    rows = []
    for path in sorted(glob.glob(os.path.join(root, "openfoam", f"re{re_}-n*", "run.json"))):
        s = read_json(path)
        shed = not steady(re_)
        rec = {"cd": need(s, "cd_mean", path), "st": s.get("st") if shed else None,
               "cl_rms": s.get("cl_rms") if shed else None, "cl_rms_lp": None, "ld": None}
        end = need(s, "end_time_d_u", path)
        rows.append({
            "code": "pimpleFoam", "mesh": "uniform", "re": re_,
            "resolution": int(need(s, "cells_per_d", path)), "resolution_kind": "cells per D",
            "dt_over_d_u": need(s, "dt_over_d_u", path), "threads": 1,
            "s_per_d_u": need(s, "s_per_d_u", path), "wall_s": s.get("wall_s"),
            "rec": rec, "rec_window": f"{end / 2:g}-{end:g}",
            "cd": rec["cd"], "st": rec["st"], "ld": None, "end_d_u": end,
            "binary": f"OpenFOAM {s.get('openfoam', '')}, {s.get('machine', '')}",
            "source": os.path.dirname(path)})
    return rows


def graded_rows(root, re_):
    """OpenFOAM on the graded meshes of the converged reference (bench/openfoam/graded-run.sh),
    N cells along each body side: result.json's values, case.json's pieces. The cost is the
    last piece's (the one the statistics come from), on its `np` processes; a steady solver's
    iterations have no D/U, so simpleFoam has no time per D/U (its wall_s is the sum)."""
    rows = []
    for path in sorted(glob.glob(os.path.join(root, "openfoam", "graded", f"re{re_}-g*",
                                              "result.json"))):
        s = read_json(path)
        case_path = os.path.join(os.path.dirname(path), "case.json")
        case = read_json(case_path)
        pieces = case.get("pieces") or []
        last = pieces[-1] if pieces else {}
        rec = {"cd": s.get("cd_mean", s.get("cd")), "st": s.get("st"), "cl_rms": s.get("cl_rms"),
               "cl_rms_lp": None, "ld": s.get("recirculation_length_over_d")}
        w = s.get("window_d_u")
        rows.append({
            "code": need(s, "solver", path), "mesh": "graded", "re": re_,
            "resolution": int(need(s, "cells_per_d", path)),
            "resolution_kind": "N cells per body side",
            "dt_over_d_u": None, "threads": int(last.get("np", 1)),
            "s_per_d_u": last.get("s_per_d_u"),
            "wall_s": sum(p.get("wall_s", 0) for p in pieces) if pieces else None,
            "rec": rec, "rec_window": f"{w[0]:g}-{w[1]:g}" if w else "steady",
            "cd": None, "st": None, "ld": None,
            "binary": f"OpenFOAM {case.get('openfoam', '')}", "source": os.path.dirname(path)})
    return rows


def load_converged(path):
    """The converged mesh reference (results/openfoam/converged.json), {} for path ""."""
    return read_json(path) if path else {}


def mesh_reference(converged, path, re_, q):
    """(value, gci fraction, source) of the converged file for this Re and quantity, or None."""
    block = converged.get(f"re{re_}")
    key = REFERENCE_KEYS[q]
    if not isinstance(block, dict) or block.get(key) is None:
        return None
    meshes = block.get("meshes_run") or []
    finest = f" (graded N = {max(meshes)})" if meshes else ""
    return block[key], block.get(key + "_gci"), f"{path} re{re_}.{key}{finest}"


def series(r):
    """(t in D/U, cd) of a run's force series: mpsflow forces.csv.gz (D/U from its summary) or
    OpenFOAM coefficient.dat.gz (D/U from the end time its run.json states)."""
    import gzip
    import numpy as np
    if r["code"] == "mpsflow":
        with gzip.open(os.path.join(r["source"], "forces.csv.gz"), "rt") as f:
            names = f.readline().strip().split(",")
            a = np.loadtxt(f, delimiter=",")
        return a[:, names.index("time_s")] / r["d_over_u"], a[:, names.index("cd")]
    a = np.loadtxt(gzip.open(os.path.join(r["source"], "coefficient.dat.gz"), "rt"), comments="#")
    return a[:, 0] / (a[-1, 0] / r["end_d_u"]), a[:, 1]


def window_mean(t, x, t0, t1, block=5.0):
    """Time mean over [t0, t1] and the standard error of its block means."""
    import numpy as np
    from sensitivity import block_error
    m = (t >= t0) & (t <= t1)
    return float(np.trapz(x[m], t[m]) / (t[m][-1] - t[m][0])), block_error(t, x, t0, t1, block)


def common_window_cd(rows):
    """Cd of every steady run over the last 20 D/U all of them cover (in place)."""
    data = [series(r) for r in rows]
    t1 = math.floor(min(t[-1] for t, _ in data) + 1e-6) if data else 0
    for r, (t, cd) in zip(rows, data):
        r["cd"], r["cd_err"] = window_mean(t, cd, t1 - 20, t1)
        r["window"] = f"{t1 - 20}-{t1}"


def common_window_shedding(rows, settle=20.0):
    """Cd and St of every shedding run over one window all of them cover (in place): from
    `settle` D/U after the latest start (a run started with --init-from begins at its source's
    time and adjusts) to the earliest end. St from the up-crossings of Cl low-passed at
    f D/U = 0.5 and Cd over those whole periods (bench/sensitivity.py's stats); cd_err from
    10 D/U block means, st_err from the periods' scatter."""
    if not rows:
        return
    from sensitivity import load, stats
    data = [load(os.path.join(r["source"], "forces.csv.gz")) for r in rows]
    starts = [s["time_s"][0] / r["d_over_u"] for r, s in zip(rows, data)]
    ends = [s["time_s"][-1] / r["d_over_u"] for r, s in zip(rows, data)]
    t0 = math.ceil(max(starts) + settle - 1e-6)
    t1 = math.floor(min(ends) + 1e-6)
    for r, s in zip(rows, data):
        st = stats(s, r["d_over_u"], t0, t1)
        r["cd"], r["st"] = float(st["cd"]), float(st["st"])
        r["st_err"] = float(st["st_err"]) if math.isfinite(st["st_err"]) else None
        r["cd_err"] = float(st["cd_err"])
        r["window"] = f"{t0}-{t1}"


def reference_rows(rows):
    """One row per resolution: the largest time step (the code's standard setting)."""
    best = {}
    for r in rows:
        k = r["resolution"]
        if k not in best or r["dt_over_d_u"] > best[k]["dt_over_d_u"]:
            best[k] = r
    return [best[k] for k in sorted(best)]


def richardson(hs, fs):
    """hs fine to coarse (h1 < h2 < h3), fs alike: (f0, p, note)."""
    (h1, h2, h3), (f1, f2, f3) = hs, fs
    e21, e32 = f2 - f1, f3 - f2
    if e21 == 0 or e32 == 0:
        return None, None, "a difference is zero"
    ratio = e32 / e21
    g = lambda p: (h3 ** p - h2 ** p) / (h2 ** p - h1 ** p) - ratio
    lo, hi = 0.05, 8.0
    if ratio < 0:
        return None, None, f"oscillating (differences {e21:+.4g}, {e32:+.4g} fine to coarse)"
    if g(lo) > 0 or g(hi) < 0:
        return None, None, (f"no order in [{lo}, {hi}] (differences {e21:+.4g}, {e32:+.4g}, "
                            f"ratio {ratio:.3g})")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if g(mid) < 0 else (lo, mid)
    p = 0.5 * (lo + hi)
    c = e21 / (h2 ** p - h1 ** p)
    return f1 - c * h1 ** p, p, ""


def study(rows, q):
    """(f0, p, note): the extrapolated value and order; where there is none, the finest
    value with p None and the note saying why."""
    ref = [r for r in reference_rows(rows) if r[q] is not None]
    if not ref:
        return None, None, "no runs"
    f0, p, note = extrapolate(ref, q)
    if f0 is None:
        return ref[-1][q], None, f"not extrapolated ({note}): the finest value"
    return f0, p, note


def extrapolate(ref, q):
    if len(ref) < 3:
        return None, None, f"{len(ref)} resolution(s)"
    fine = ref[-3:][::-1]  # finest first
    err = [r.get(q + "_err") for r in fine]
    if all(e is not None for e in err):
        within = [abs(fine[k + 1][q] - fine[k][q]) <= 2 * math.hypot(err[k], err[k + 1])
                  for k in range(2)]
        if all(within):
            return None, None, (f"differences within twice their statistical error "
                                f"({2 * math.hypot(err[0], err[1]):.2g})")
    return richardson([1.0 / r["resolution"] for r in fine], [r[q] for r in fine])


def spread(ref, q, draws=20000, seed=1):
    """The three-finest extrapolation over the statistical errors: (f0 16th, 84th percentile,
    p 16th, 84th, share of draws without an order), or None without three spacings with errors."""
    fine = ref[-3:][::-1]
    err = [r.get(q + "_err") for r in fine]
    if len(fine) < 3 or any(not e for e in err):
        return None
    rng = random.Random(seed)
    hs = [1.0 / r["resolution"] for r in fine]
    f0s, ps = [], []
    for _ in range(draws):
        f0, p, _ = richardson(hs, [rng.gauss(r[q], e) for r, e in zip(fine, err)])
        if f0 is not None:
            f0s.append(f0)
            ps.append(p)
    if not f0s:
        return None, None, None, None, 1.0
    f0s.sort()
    ps.sort()
    pick = lambda a, x: a[min(len(a) - 1, int(x * len(a)))]
    return (pick(f0s, 0.16), pick(f0s, 0.84), pick(ps, 0.16), pick(ps, 0.84),
            1.0 - len(f0s) / draws)


def fit_all(ref, q):
    """f0 + C h^p over every spacing by weighted least squares (weights 1/error^2), p scanned
    on [0.05, 8] by 0.01: (f0, p, chi2, degrees of freedom), or None with fewer than four
    spacings or without errors."""
    pts = [(1.0 / r["resolution"], r[q], r.get(q + "_err")) for r in ref if r[q] is not None]
    if len(pts) < 4 or any(not e for _, _, e in pts):
        return None
    w = [1 / e ** 2 for _, _, e in pts]
    y = [f for _, f, _ in pts]
    sw = sum(w)
    ym = sum(a * b for a, b in zip(w, y)) / sw
    best = None
    for k in range(5, 801):
        p = k / 100
        x = [h ** p for h, _, _ in pts]
        xm = sum(a * b for a, b in zip(w, x)) / sw
        c = (sum(a * (b - xm) * (d - ym) for a, b, d in zip(w, x, y))
             / sum(a * (b - xm) ** 2 for a, b in zip(w, x)))
        f0 = ym - c * xm
        chi2 = sum(a * (d - f0 - c * b) ** 2 for a, b, d in zip(w, x, y))
        if best is None or chi2 < best[2]:
            best = (f0, p, chi2, len(pts) - 3)
    return best




def res_list(results, converged):
    """Every Re with mpsflow runs or a key in the converged file."""
    found = set()
    for d in glob.glob(os.path.join(results, "square-re*")):
        m = re.fullmatch(r"square-re(\d+)", os.path.basename(d))
        if m and os.path.isdir(d):
            found.add(int(m.group(1)))
    for k in converged:
        m = re.fullmatch(r"re(\d+)", k)
        if m:
            found.add(int(m.group(1)))
    return sorted(found)


def compute(results="results", converged_path=None, res=None, out=print):
    """The chart's rows: (table, panels). table: one dict per run and quantity, numbers as
    floats (None where there is none); panels: (re, quantity, reference, gci, source, whether
    the reference is the mesh's) per panel.
    converged_path None: RESULTS/openfoam/converged.json; "": no mesh reference anywhere."""
    if converged_path is None:
        converged_path = os.path.join(results, "openfoam", "converged.json")
    converged = load_converged(converged_path)
    table, panels = [], []
    for re_ in res or res_list(results, converged):
        codes = {"mpsflow": mpsflow_rows(results, re_),
                 "pimpleFoam": openfoam_rows(results, re_)}
        graded = graded_rows(results, re_)
        zoned = mpsflow_rows(results, re_, r"z\d+", "zones")  # charted, not in the study
        if steady(re_):
            common_window_cd(codes["mpsflow"] + codes["pimpleFoam"])
        else:
            common_window_shedding(codes["mpsflow"])
        for q in quantities(re_):
            f0s, checks = {}, {}
            if q in STUDY:
                for code, rows in codes.items():
                    if not any(r[q] is not None for r in rows):
                        continue
                    f0s[code], checks[code] = study_printout(re_, q, code, rows, out)
            ref = mesh_reference(converged, converged_path, re_, q)
            mesh = ref is not None
            if mesh:
                f_ref, gci, source = ref
            else:
                against = next((c for c in ("mpsflow", "pimpleFoam") if c in f0s), None)
                if against is None:
                    continue  # neither a mesh reference nor a study of its own
                gci = None
                if f0s[against][1] is not None:  # the study's extrapolate (common windows)
                    f_ref = f0s[against][0]
                    w = next((r.get("window") for r in codes[against] if r.get("window")), "")
                    source = f"{against} extrapolated" + (f" over {w} D/U" if w else "")
                else:  # the finest run's own record, as every other run's value
                    fin = [r for r in reference_rows(codes[against])
                           if r["rec"].get(q) is not None][-1]
                    f_ref = fin["rec"][q]
                    source = f"{against} finest ({os.path.relpath(fin['source'], results)})"
                source += (f"; no re{re_}.{REFERENCE_KEYS[q]} in {converged_path}"
                           if converged_path else "; no mesh reference")
                out(f"Re {re_} {QUANTITIES[q]}: no mesh reference, against {source}: "
                    f"{f_ref:.5g}")
            for code, rows in list(codes.items()) + [("graded", graded), ("zoned", zoned)]:
                ids = ({id(r) for r in reference_rows(rows)}
                       if code not in ("graded", "zoned") else set())
                for r in rows:
                    v = r["rec"].get(q)
                    if v is None:
                        continue
                    f0, p = f0s.get(code, (None, None))
                    sp, fa = checks.get(code, (None, None))
                    cw = q in ("cd", "st") and bool(r.get("window"))
                    # the record's averaging window; L/D is from time means (or a steady field)
                    window = r["rec_window"] if q != "ld" or r["rec_window"] == "steady" else ""
                    table.append({
                        "code": r["code"], "mesh": r["mesh"],
                        "run": os.path.relpath(r["source"], results), "re": re_,
                        "resolution": r["resolution"], "resolution_kind": r["resolution_kind"],
                        "dt_over_d_u": r["dt_over_d_u"],
                        "time_step": "" if code in ("graded", "zoned") else
                                     ("reference" if id(r) in ids else "smaller"),
                        "quantity": QUANTITIES[q], "value": v, "window_d_u": window,
                        "reference": f_ref, "reference_gci": gci,
                        "reference_gci_percent": None if gci is None else 100 * gci,
                        "error_percent": 100 * (v - f_ref) / f_ref,
                        "reference_source": source,
                        "wall_s_per_d_u": r["s_per_d_u"], "wall_s": r["wall_s"],
                        "cores": r["threads"],
                        "stat_error": r.get(q + "_err") if q in STUDY else None,
                        "common_window_value": r.get(q) if cw else None,
                        "common_window_d_u": r.get("window") if cw else "",
                        "own_extrapolated": None if p is None else f0,
                        "own_observed_order": p,
                        "own_extrapolated_16": None if sp is None else sp[0],
                        "own_extrapolated_84": None if sp is None else sp[1],
                        "fit_all_extrapolated": None if fa is None else fa[0],
                        "fit_all_order": None if fa is None else fa[1],
                        "fit_all_chi2_dof": "" if fa is None else f"{fa[2]:.3g}/{fa[3]}",
                        "binary": r["binary"], "source": r["source"]})
            if q != "cl_rms_lp":  # drawn in the Cl rms panel
                panels.append((re_, q, f_ref, gci, source, mesh))
    return table, panels


def study_printout(re_, q, code, rows, out):
    """The resolution study of one code and quantity, printed: ((f0, p), (spread, fit_all))."""
    f0, p, note = study(rows, q)
    ref = reference_rows(rows)
    line = ", ".join(f"{r['resolution']}: {r[q]:.4f}" for r in ref if r[q] is not None)
    where = f" (over {ref[0]['window']} D/U)" if q in ("cd", "st") and "window" in ref[0] else ""
    if f0 is not None and p is not None:
        verdict = f"extrapolated {f0:.4f}, observed order {p:.2f}"
    else:
        verdict = f"study value {f0:.4f}, {note}"
    out(f"Re {re_} {QUANTITIES[q]:4s} {code:10s} {line}{where}; {verdict}")
    # how far the extrapolation can be trusted: only where there is one
    sp = spread(ref, q) if p is not None else None
    fa = fit_all(ref, q) if p is not None else None
    if sp is not None and sp[0] is None:
        sp = None
    if fa is not None and not 0.05 < fa[1] < 8.0:
        out(f"    every spacing, weighted least squares: no order inside "
            f"(0.05, 8) (best at {fa[1]:.2f}, chi^2 {fa[2]:.2f} on {fa[3]} "
            f"degree(s) of freedom)")
        fa = None
    if sp is not None:
        out(f"    over the statistical errors: extrapolated {sp[0]:.4f}-{sp[1]:.4f}, "
            f"order {sp[2]:.2f}-{sp[3]:.2f} (16th-84th percentile; "
            f"{100 * sp[4]:.1f} % of draws without an order)")
    if fa is not None:
        out(f"    every spacing, weighted least squares: {fa[0]:.4f}, "
            f"order {fa[1]:.2f}, chi^2 {fa[2]:.2f} on {fa[3]} degree(s) of freedom")
    return (f0, p), (sp, fa)


def cell(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if math.isnan(v) else f"{v:.10g}"
    return v


def write_csv(table, path):
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0].keys()) if table else ["re"])
        w.writeheader()
        w.writerows({k: cell(v) for k, v in r.items()} for r in table)


STYLE = {("mpsflow", "particles"): dict(fmt="o", color="C0", label="mpsflow (D/dx)"),
         ("mpsflow", "zones"): dict(fmt="^", color="C3",
                                    label="mpsflow, refined zones (D/dx at the body)"),
         ("pimpleFoam", "uniform"): dict(fmt="s", color="C1",
                                         label="pimpleFoam, uniform mesh (cells per D)"),
         ("pimpleFoam", "graded"): dict(fmt="D", color="C2",
                                        label="pimpleFoam, graded mesh (N per side)")}
NOTE = ("error = 100 (value - reference) / reference, value as recorded (mpsflow summary.json, "
        "OpenFOAM result.json / run.json); reference: the finest graded OpenFOAM mesh "
        "(results/openfoam/converged.json), band +-GCI, where it has the quantity.\n"
        "Cost as recorded on a shared 2-core AMD EPYC, to a factor of about 2: mpsflow on its "
        "summary's threads, OpenFOAM serial; other core counts labelled. "
        "Made by /usr/bin/python3 bench/speed_accuracy.py (data: docs/speed-accuracy.csv).")


def plot(table, panels, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.transforms as mtransforms
    res = sorted({p[0] for p in panels})
    ncol = max(sum(1 for p in panels if p[0] == r) for r in res)
    fig, axes = plt.subplots(len(res), ncol, figsize=(4.8 * ncol, 4.0 * len(res) + 0.6),
                             squeeze=False)
    used = []
    for re_, q, f_ref, gci, source, is_mesh in panels:
        ax = axes[res.index(re_)][sum(1 for p in used if p == re_)]
        used.append(re_)
        names = [QUANTITIES[q]] + (["Cl rms low-passed"] if q == "cl_rms" else [])
        rows = [r for r in table if r["re"] == re_ and r["quantity"] in names]
        cores = sorted({r["cores"] for r in rows})
        xs = [r["wall_s_per_d_u"] for r in rows if r["wall_s_per_d_u"] is not None]
        for (code, mesh), st in STYLE.items():
            for name in names:
                mine = [r for r in rows if r["code"] == code and r["mesh"] == mesh
                        and r["quantity"] == name and r["wall_s_per_d_u"] is not None]
                if not mine:
                    continue
                style = dict(marker=st["fmt"], color=st["color"], ls="none", label=st["label"])
                if code == "mpsflow" and name == "Cl rms":
                    style.update(mfc="none", label=st["label"] + ", raw Cl")
                elif name == "Cl rms low-passed":
                    style.update(label=st["label"] + ", Cl low-passed at 5 St")
                x = [r["wall_s_per_d_u"] for r in mine]
                y = [r["error_percent"] for r in mine]
                ax.plot(x, y, **style)
                for r, xi, yi in zip(mine, x, y):
                    tag = "" if r["time_step"] != "smaller" else f", dt {r['dt_over_d_u']:.3g}"
                    tag += "" if r["cores"] == 1 else f", {r['cores']} cores"
                    ax.annotate(f"{r['resolution']}{tag}", (xi, yi), textcoords="offset points",
                                xytext=(4, 3), fontsize=6.5)
        ax.set_xscale("log")
        if xs:  # room on the right for the steady solver's ticks and the labels
            ax.set_xlim(min(xs) / 1.6, max(xs) * 4)
        # a steady solver's points: no time per D/U, so ticks at the right edge, one label
        flat = sorted((r for r in rows if r["wall_s_per_d_u"] is None),
                      key=lambda r: r["resolution"])
        if flat:
            tr = mtransforms.blended_transform_factory(ax.transAxes, ax.transData)
            ax.plot([0.97] * len(flat), [r["error_percent"] for r in flat], "<", color="C2",
                    transform=tr, label=f"{flat[0]['code']}, graded mesh (steady: no time "
                                        f"per D/U; N per side)")
            text = (f"{flat[0]['code']} N " + ", ".join(str(r["resolution"]) for r in flat)
                    + ":\n" + ", ".join(f"{r['error_percent']:+.2f}" for r in flat) + " %")
            ax.annotate(text, (0.95, flat[0]["error_percent"]), xycoords=tr, ha="right",
                        va="top", textcoords="offset points", xytext=(0, -4), fontsize=6.5,
                        color="C2")
        ax.axhline(0, color="k", lw=0.5)
        if gci is not None:
            ax.axhspan(-100 * gci, 100 * gci, color="C2", alpha=0.15, lw=0,
                       label=f"mesh reference's GCI, +-{100 * gci:.2g} %")
        if is_mesh:
            what = f"the mesh reference {f_ref:.4g}"
        else:
            what = f"{f_ref:.4g}, {source.split(';')[0]}\n(no mesh reference)"
        title = f"Re = {re_}: {QUANTITIES[q]} against {what}"
        if len(cores) > 1:
            title += f"\ncores differ: {' and '.join(map(str, cores))} (labels)"
        ax.set_title(title, fontsize=8.5)
        ax.set_xlabel("wall s per D/U (1 core unless labelled)", fontsize=8)
        ax.set_ylabel("error against the reference (%)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, which="both", alpha=0.3)
        lo, hi = ax.get_ylim()  # headroom above the points for the legend
        ax.set_ylim(lo, hi + 0.5 * (hi - lo))
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=6, framealpha=0.8, loc="upper left")
    for k, re_ in enumerate(res):
        for j in range(used.count(re_), ncol):
            axes[k][j].axis("off")
    fig.text(0.01, 0.004, NOTE, fontsize=6.5)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    fig.savefig(path, dpi=120)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--results", default="results")
    ap.add_argument("--converged", default=None,
                    help="the mesh reference (default RESULTS/openfoam/converged.json; \"\": none)")
    ap.add_argument("--csv", default="docs/speed-accuracy.csv")
    ap.add_argument("--png", default="docs/speed-accuracy.png")
    ap.add_argument("--table1", default="docs/table1.csv",
                    help="Table 1 side by side (bench/table1.py); \"\" leaves it out")
    ap.add_argument("--re", type=int, nargs="+", default=None)
    a = ap.parse_args()
    import table1  # it imports this file as a module: its InputError is that module's
    try:
        table, panels = compute(a.results, a.converged, a.re)
        t1 = table1.build(a.results, a.converged) if a.table1 else None
    except (InputError, table1.sa.InputError) as e:
        print(f"speed_accuracy.py: {e}", file=sys.stderr)
        return 2
    write_csv(table, a.csv)
    print(f"wrote {a.csv} ({len(table)} rows)")
    plot(table, panels, a.png)
    print(f"wrote {a.png}")
    if a.table1:
        print(table1.markdown(t1))
        table1.write_csv(t1, a.table1)
        print(f"wrote {a.table1}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
