#!/usr/bin/python3
"""speed_accuracy.py - the resolution study and the speed-against-accuracy chart,
from the committed results only (nothing is re-run).

usage: bench/speed_accuracy.py [--results DIR] [--csv FILE] [--png FILE] [--re RE ...]
       defaults: results, docs/speed-accuracy.csv, docs/speed-accuracy.png, Re 40 and 200

Inputs
  mpsflow:  RESULTS/square-re<RE>/d<NN>/summary.json (scripts/validate.sh), one per run,
            and d<NN>-cfl<X>/ (the same D/dx at another time step: a time-step pair);
            other variants (d10-outlet30d, ...) are left out.
  OpenFOAM: RESULTS/openfoam/re<RE>-n<N>/run.json (bench/openfoam/run.sh's JSON line).
Quantities: Cd (cd_mean), St (st_zero_crossing; OpenFOAM's st) for shedding runs, L/D
(recirculation_length_over_d) for steady ones. For a steady case the runs have different
lengths and Cd still drifts by about 5e-4 per D/U at 30-80 D/U, more than the resolution
changes it; so there Cd is re-averaged from each force series over one common window, the
last 20 D/U that every run of that Re covers, with its statistical error (the standard error
of its 5 D/U block means). Differences between resolutions within twice their combined
error are not extrapolated: the finest value is the reference, the error its own.
For a shedding case mpsflow's Cd and St are likewise taken over one window every run covers,
from 20 D/U after the latest start (a run started with --init-from begins at its source's time
and adjusts) to the earliest end: St from the up-crossings of Cl low-passed at f D/U = 0.5, Cd
over those whole periods (bench/sensitivity.py), the Cd error from 10 D/U block means, St's
from the scatter of the periods (bench/sensitivity.py); the
averaging rule's own windows (summary.json) differ from run to run. pimpleFoam's shedding
values are its run.json's (the second half of each run).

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
Error of a run = (f - f0) / f0 against one reference per quantity: mpsflow's f0 (the
resolution study), or pimpleFoam's where mpsflow has none; each code's own f0
is printed too, so the two converged answers can be compared.
Cost: wall seconds per D/U of the run as recorded (mpsflow summary wall_s over the D/U of
its last piece, on `threads` threads; OpenFOAM s_per_d_u, serial), on the machine the runs
were made on, with the binary (column `binary`: mpsflow's commit, OpenFOAM's version and the
machine's load) of the time: runs made at different times differ in code and load, so read the
cost axis to a factor of about 2 (docs/benchmarks.md).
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

QUANTITIES = {"cd": "Cd", "st": "St", "ld": "L/D"}


def mpsflow_rows(root, re_):
    rows = []
    for path in sorted(glob.glob(os.path.join(root, f"square-re{re_}", "d*", "summary.json"))):
        # the study's runs and their time-step twins (dNN, dNN-cflX); other variants of the
        # case (a longer outlet, ...) are not points of the resolution study
        if not re.fullmatch(r"d\d+(-cfl[0-9.]+)?", os.path.basename(os.path.dirname(path))):
            continue
        s = json.load(open(path))
        steps = s.get("steps_this_run") or 0
        dtu = s.get("dt_over_d_u") or 0
        span = steps * dtu
        rows.append({
            "code": "mpsflow", "re": re_, "resolution": int(s["d_over_dx"]),
            "dt_over_d_u": dtu, "threads": s.get("threads", 1),
            "s_per_d_u": s["wall_s"] / span if span > 0 else float("nan"),
            "cd": s.get("cd_mean"), "st": s.get("st_zero_crossing"),
            "ld": s.get("recirculation_length_over_d"),
            "d_over_u": s["t_end_s"] / s["t_end_over_d_u"],
            "binary": s.get("commit", ""), "source": os.path.dirname(path)})
    return rows


def openfoam_rows(root, re_):
    rows = []
    for path in sorted(glob.glob(os.path.join(root, "openfoam", f"re{re_}-n*", "run.json"))):
        s = json.load(open(path))
        rows.append({
            "code": "pimpleFoam", "re": re_, "resolution": int(s["cells_per_d"]),
            "dt_over_d_u": s["dt_over_d_u"], "threads": 1, "s_per_d_u": s["s_per_d_u"],
            "cd": s.get("cd_mean"), "st": s.get("st") if re_ >= 100 else None, "ld": None,
            "end_d_u": s["end_time_d_u"],
            "binary": f"OpenFOAM {s.get('openfoam', '')}, {s.get('machine', '')}",
            "source": os.path.dirname(path)})
    return rows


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


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--results", default="results")
    ap.add_argument("--csv", default="docs/speed-accuracy.csv")
    ap.add_argument("--png", default="docs/speed-accuracy.png")
    ap.add_argument("--re", type=int, nargs="+", default=[40, 200])
    a = ap.parse_args()

    table, panels, checks = [], [], {}
    for re_ in a.re:
        codes = {"mpsflow": mpsflow_rows(a.results, re_),
                 "pimpleFoam": openfoam_rows(a.results, re_)}
        steady = re_ < 50
        qs = ["cd", "ld"] if steady else ["cd", "st"]
        if steady:
            common_window_cd(codes["mpsflow"] + codes["pimpleFoam"])
        else:
            common_window_shedding(codes["mpsflow"])
        for q in qs:
            f0s, notes = {}, {}
            for code, rows in codes.items():
                if not any(r[q] is not None for r in rows):
                    continue
                f0, p, note = study(rows, q)
                f0s[code] = (f0, p)
                ref = reference_rows(rows)
                line = ", ".join(f"{r['resolution']}: {r[q]:.4f}" for r in ref if r[q] is not None)
                where = f" (over {ref[0]['window']} D/U)" if q in ("cd", "st") and "window" in ref[0] else ""
                if f0 is not None and p is not None:
                    verdict = f"extrapolated {f0:.4f}, observed order {p:.2f}"
                else:
                    verdict = f"reference {f0:.4f}, {note}"
                print(f"Re {re_} {QUANTITIES[q]:4s} {code:10s} {line}{where}; {verdict}")
                # how far the extrapolation can be trusted: only where there is one
                sp = spread(ref, q) if p is not None else None
                fa = fit_all(ref, q) if p is not None else None
                if sp is not None and sp[0] is None:
                    sp = None
                if fa is not None and not 0.05 < fa[1] < 8.0:
                    print(f"    every spacing, weighted least squares: no order inside "
                          f"(0.05, 8) (best at {fa[1]:.2f}, chi^2 {fa[2]:.2f} on {fa[3]} "
                          f"degree(s) of freedom)")
                    fa = None
                checks[code, q] = (sp, fa)
                if sp is not None:
                    print(f"    over the statistical errors: extrapolated {sp[0]:.4f}-{sp[1]:.4f}, "
                          f"order {sp[2]:.2f}-{sp[3]:.2f} (16th-84th percentile; "
                          f"{100 * sp[4]:.1f} % of draws without an order)")
                if fa is not None:
                    print(f"    every spacing, weighted least squares: {fa[0]:.4f}, "
                          f"order {fa[1]:.2f}, chi^2 {fa[2]:.2f} on {fa[3]} degree(s) of freedom")
            against = next((c for c in ("mpsflow", "pimpleFoam") if c in f0s), None)
            f_ref = f0s[against][0] if against else None
            how = "" if against is None else ("extrapolated" if f0s[against][1] else "finest")
            for code, rows in codes.items():
                ids = {id(r) for r in reference_rows(rows)}
                for r in rows:
                    if r[q] is None:
                        continue
                    err = (r[q] - f_ref) / f_ref if f_ref is not None else None
                    f0, p = f0s.get(code, (None, None))
                    sp, fa = checks.get((code, q), (None, None))
                    table.append({"re": re_, "quantity": QUANTITIES[q], "code": code,
                                  "resolution": r["resolution"],
                                  "dt_over_d_u": f"{r['dt_over_d_u']:.5g}",
                                  "time_step": "reference" if id(r) in ids else "smaller",
                                  "threads": r["threads"], "s_per_d_u": f"{r['s_per_d_u']:.4g}",
                                  "value": f"{r[q]:.5g}",
                                  "stat_error": f"{r[q + '_err']:.2g}" if r.get(q + "_err") else "",
                                  "window_d_u": r.get("window", "") if q == "cd" else "",
                                  "own_extrapolated": "" if p is None else f"{f0:.5g}",
                                  "own_observed_order": "" if p is None else f"{p:.3g}",
                                  "own_extrapolated_16": "" if sp is None else f"{sp[0]:.5g}",
                                  "own_extrapolated_84": "" if sp is None else f"{sp[1]:.5g}",
                                  "fit_all_extrapolated": "" if fa is None else f"{fa[0]:.5g}",
                                  "fit_all_order": "" if fa is None else f"{fa[1]:.3g}",
                                  "fit_all_chi2_dof": "" if fa is None else f"{fa[2]:.3g}/{fa[3]}",
                                  "reference": "" if f_ref is None else f"{f_ref:.5g}",
                                  "reference_from": f"{against} {how}" if against else "",
                                  "rel_error": "" if err is None else f"{err:.4g}",
                                  "binary": r["binary"], "source": r["source"]})
            panels.append((re_, q, f"{against}, {how}" if against else None, f_ref,
                           checks.get((against, q), (None, None))))

    os.makedirs(os.path.dirname(a.csv) or ".", exist_ok=True)
    with open(a.csv, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0].keys()) if table else ["re"])
        w.writeheader()
        w.writerows(table)
    print(f"wrote {a.csv} ({len(table)} rows)")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.8), squeeze=False)
    marker = {"mpsflow": "o", "pimpleFoam": "s"}
    for ax, (re_, q, against, f_ref, (sp, fa)) in zip(axes[0], panels):
        rows = [r for r in table if r["re"] == re_ and r["quantity"] == QUANTITIES[q]
                and r["rel_error"] != ""]
        for code in ("mpsflow", "pimpleFoam"):
            mine = [r for r in rows if r["code"] == code]
            if not mine:
                continue
            x = [float(r["s_per_d_u"]) for r in mine]
            y = [float(r["rel_error"]) * 100 for r in mine]
            e = [float(r["stat_error"]) / f_ref * 100 if r["stat_error"] else 0 for r in mine]
            ax.errorbar(x, y, yerr=e, fmt=marker[code], capsize=2, label=code)
            for r, xi, yi in zip(mine, x, y):
                tag = "" if r["time_step"] == "reference" else f", dt {r['dt_over_d_u']}"
                ax.annotate(f"{r['resolution']}{tag}", (xi, yi), textcoords="offset points",
                            xytext=(4, 3), fontsize=7)
        ax.set_xscale("log")
        ax.axhline(0, color="k", lw=0.5)
        if sp is not None:  # where the reference itself may lie: its statistical spread
            ax.axhspan(100 * (sp[0] / f_ref - 1), 100 * (sp[1] / f_ref - 1), color="0.5",
                       alpha=0.2, lw=0, label="reference, 16-84 % over the errors")
        if fa is not None:
            ax.axhline(100 * (fa[0] / f_ref - 1), color="0.3", ls="--", lw=0.8,
                       label=f"all spacings' fit (order {fa[1]:.2f})")
        ref_text = f"{f_ref:.4g} ({against})" if f_ref is not None else "none"
        ax.set_title(f"Re = {re_}: {QUANTITIES[q]}, reference {ref_text}", fontsize=9)
        ax.set_xlabel("wall s per D/U (1 core; 2 where the CSV says)", fontsize=8)
        ax.set_ylabel("error against the reference (%)")
        ax.grid(True, which="both", alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(a.png, dpi=120)
    print(f"wrote {a.png}")


if __name__ == "__main__":
    sys.exit(main())
