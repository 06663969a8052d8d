#!/usr/bin/python3
"""speed_accuracy.py - the resolution study and the speed-against-accuracy chart (issue 6),
from the committed results only (nothing is re-run).

usage: bench/speed_accuracy.py [--results DIR] [--csv FILE] [--png FILE] [--re RE ...]
       defaults: results, docs/speed-accuracy.csv, docs/speed-accuracy.png, Re 40 and 200

Inputs
  mpsflow:  RESULTS/square-re<RE>/d<NN>/summary.json (scripts/validate.sh), one per run;
            rows with the same D/dx and another time step are a time-step pair.
  OpenFOAM: RESULTS/openfoam/re<RE>-n<N>/run.json (bench/openfoam/run.sh's JSON line).
Quantities: Cd (cd_mean), St (st_zero_crossing; OpenFOAM's st) for shedding runs, L/D
(recirculation_length_over_d) for steady ones.

Extrapolation, per code and quantity, over the three finest spacings h1 < h2 < h3 at the
code's reference time step (CFL 0.2 for mpsflow, the smallest dt for a given D/dx being a
time-step variant), for f(h) = f0 + C h^p (generalised Richardson, unequal ratios):
    (f3 - f2) / (f2 - f1) = (h3^p - h2^p) / (h2^p - h1^p)
solved for the observed order p by bisection on [0.05, 8]; then C and f0. When the ratio
has no root there (oscillating or stalled differences) p and f0 are reported as not
available and the reason is printed; with two spacings nothing is extrapolated.
Error of a run = (f - f0) / f0 against the extrapolated value of the SAME code; the chart
also prints the other code's f0, so the two converged answers can be compared.
Cost: wall seconds per D/U of the run as recorded (mpsflow summary wall_s over the D/U of
its last piece, on `threads` threads; OpenFOAM s_per_d_u, serial), on the machine the runs
were made on (docs/validation.md gives its load at the time).
"""
import argparse
import csv
import glob
import json
import math
import os
import sys

QUANTITIES = {"cd": "Cd", "st": "St", "ld": "L/D"}


def mpsflow_rows(root, re_):
    rows = []
    for path in sorted(glob.glob(os.path.join(root, f"square-re{re_}", "d*", "summary.json"))):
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
            "source": os.path.dirname(path)})
    return rows


def openfoam_rows(root, re_):
    rows = []
    for path in sorted(glob.glob(os.path.join(root, "openfoam", f"re{re_}-n*", "run.json"))):
        s = json.load(open(path))
        rows.append({
            "code": "pimpleFoam", "re": re_, "resolution": int(s["cells_per_d"]),
            "dt_over_d_u": s["dt_over_d_u"], "threads": 1, "s_per_d_u": s["s_per_d_u"],
            "cd": s.get("cd_mean"), "st": s.get("st") if re_ >= 100 else None, "ld": None,
            "source": os.path.dirname(path)})
    return rows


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
    ref = [r for r in reference_rows(rows) if r[q] is not None]
    if len(ref) < 3:
        return None, None, f"{len(ref)} resolution(s): nothing extrapolated"
    fine = ref[-3:][::-1]  # finest first
    return richardson([1.0 / r["resolution"] for r in fine], [r[q] for r in fine])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--results", default="results")
    ap.add_argument("--csv", default="docs/speed-accuracy.csv")
    ap.add_argument("--png", default="docs/speed-accuracy.png")
    ap.add_argument("--re", type=int, nargs="+", default=[40, 200])
    a = ap.parse_args()

    table, panels = [], []
    for re_ in a.re:
        codes = {"mpsflow": mpsflow_rows(a.results, re_),
                 "pimpleFoam": openfoam_rows(a.results, re_)}
        qs = ["cd", "ld"] if re_ < 50 else ["cd", "st"]
        for q in qs:
            f0s = {}
            for code, rows in codes.items():
                if not any(r[q] is not None for r in rows):
                    continue
                f0, p, note = study(rows, q)
                f0s[code] = f0
                ref = reference_rows(rows)
                ids = {id(r) for r in ref}
                line = ", ".join(f"{r['resolution']}: {r[q]:.4f}" for r in ref if r[q] is not None)
                print(f"Re {re_} {QUANTITIES[q]:4s} {code:10s} {line}; "
                      + (f"extrapolated {f0:.4f}, observed order {p:.2f}" if f0 is not None
                         else f"not extrapolated: {note}"))
                for r in rows:
                    if r[q] is None:
                        continue
                    err = (r[q] - f0) / f0 if f0 is not None else None
                    table.append({"re": re_, "quantity": QUANTITIES[q], "code": code,
                                  "resolution": r["resolution"],
                                  "dt_over_d_u": f"{r['dt_over_d_u']:.5g}",
                                  "threads": r["threads"], "s_per_d_u": f"{r['s_per_d_u']:.4g}",
                                  "value": f"{r[q]:.5g}",
                                  "extrapolated": "" if f0 is None else f"{f0:.5g}",
                                  "observed_order": "" if p is None else f"{p:.3g}",
                                  "rel_error": "" if err is None else f"{err:.4g}",
                                  "time_step": "reference" if id(r) in ids else "smaller",
                                  "source": r["source"]})
            panels.append((re_, q, f0s))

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
    for ax, (re_, q, f0s) in zip(axes[0], panels):
        rows = [r for r in table if r["re"] == re_ and r["quantity"] == QUANTITIES[q]
                and r["rel_error"] != ""]
        for code in ("mpsflow", "pimpleFoam"):
            mine = [r for r in rows if r["code"] == code]
            if not mine:
                continue
            x = [float(r["s_per_d_u"]) for r in mine]
            y = [max(abs(float(r["rel_error"])) * 100, 1e-3) for r in mine]
            ax.loglog(x, y, marker[code], label=f"{code} (extrapolated {f0s[code]:.4g})")
            for r, xi, yi in zip(mine, x, y):
                tag = "" if r["time_step"] == "reference" else f", dt {r['dt_over_d_u']}"
                ax.annotate(f"{r['resolution']}{tag}", (xi, yi), textcoords="offset points",
                            xytext=(4, 3), fontsize=7)
        missing = [c for c, v in f0s.items() if v is None]
        title = f"Re = {re_}: {QUANTITIES[q]}"
        if missing:
            title += "\n(not extrapolated: " + ", ".join(missing) + ")"
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("wall time per D/U (s)")
        ax.set_ylabel("|error| vs own extrapolation (%)")
        ax.grid(True, which="both", alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(a.png, dpi=120)
    print(f"wrote {a.png}")


if __name__ == "__main__":
    sys.exit(main())
