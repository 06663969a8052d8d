#!/usr/bin/python3
"""stability_map.py - where the method fails: Re x CFL x scheme, from rest and from a developed
state, and (labelled long) where it is accurate.

usage: bench/stability_map.py stability [--jobs N] [--re RE...]   (about an hour on 2 cores)
       bench/stability_map.py accuracy  [--jobs N] [--d-over-dx N...] [--re RE...] [--no-run]   (long)
       bench/stability_map.py noise     (about 15 minutes on 2 cores)
       bench/stability_map.py plot      (the stability CSV and PNG again from the cells' runs)
       bench/stability_map.py tables    (docs/stability.md's markdown tables from the CSVs)

stability: the square cylinder (cases/square-re200-d10.ini with flow.re = RE; for Re = 1000 and
3000 the same file, U = Re nu / D) at D/dx = 10, for Re in {40, 200, 1000, 3000} x CFL in
{0.1, 0.2, 0.3, 0.5} x the three SCHEMES below, each cell 10 D/U from rest and 10 D/U from a
developed state. The developed state of each Re is made once (today's square-case scheme at
CFL 0.1, from rest to T_DEV D/U, checkpoints every 5 D/U, resumable); every scheme
and CFL continues it with its own particles: a copy of its folder, run --restart with the
scheme's keys and the CFL schedule (time.cfl_developed = the cell's CFL from T_DEV D/U on).
Not --init-from: that remaps the flow onto a fresh lattice, a gentler start than the
developed particle arrangement (docs/stability.md: at Re = 200, CFL 0.3 and 0.5 survive 5
D/U after the remap and blow up within 1 D/U with the particles kept). A cell is `stable` when the run completes,
`failed` when the solver stops it (exit 3): the criterion that fired (velocity blow-up,
number-density collapse, non-finite value, particles entering walls, pressure solve not
converging), its time after the cell's start and the particle named. Re = 3000 is a
stability probe only (D/dx = 10 resolves no boundary layer there).
Writes results/stability/map-stability.csv and docs/stability-map.png.

accuracy: Re = 40 and 200 at D/dx = 10 and 15, CFL 0.1 and 0.2 (at D/dx = 10 also 0.3 and 0.5,
where the stability part found a scheme stable), the three schemes, each from
the stability part's developed D/dx = 10 state (t = T_DEV D/U; at D/dx = 10 continued with
its particles as above, at D/dx = 15 remapped with --init-from) for T_ACC D/U (per Re and
D/dx: long enough for the averaging rule, 20 periods where the wake is irregular), its
statistics by the averaging rule (summary.json); a cell is `accurate` when Cd and St (Re =
200) are within 5 % of the converged mesh reference (results/openfoam/converged.json) and,
at Re = 40, the raw Cl rms of the steady wake is below NOISE_BOUND; else `inaccurate`, with
the reason; the statistics are those of `mpsflow summarize` over the rows from T_DEV D/U
on (the folder's stats/, so that the developed state's own rows do not enter). Today's
square-case cells that the validation record already ran (RECORD_RUNS,
from rest, committed under results/) are read from their summaries instead of run again
(--rerun runs them too). Resumable in 10 D/U pieces (run --restart): the command can be
stopped and called again. Writes results/stability/map-accuracy.csv and
docs/accuracy-map.png.

noise: the force noise, raw Cl rms of the steady Re = 40 wake (the mesh code's is below
0.007, so what the particles give is noise), for each remedy and setting in NOISE_VARIANTS
on today's square case at D/dx = 10, CFL 0.1: each continues the stability part's developed
Re = 40 state (its particles, as the developed cells) for 10 D/U; raw Cl rms and mean Cd
over its last 5 D/U. Writes
results/stability/noise-re40.csv.

Runs go to runs/stability-map/ (outside git; MPSFLOW_MAP_DIR to move them), one OpenMP
thread each, N at a time (default 2), niced. Time per D/U (s_per_d_u) is the cell's CPU
seconds (user + system, os.wait4) over the simulated D/U it covered (to the failure for a
failed cell), one thread: on a shared machine the wall time measures the neighbours too
(wall_s_per_d_u beside it). A record cell (from an earlier run) has its wall time only.
"""
import argparse
import concurrent.futures as cf
import configparser
import csv
import glob
import json
import math
import os
import re
import shutil
import subprocess
import sys
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MPSFLOW = os.environ.get("MPSFLOW", os.path.join(ROOT, "build", "solver", "mpsflow"))
WORK = os.environ.get("MPSFLOW_MAP_DIR", os.path.join(ROOT, "runs", "stability-map"))
CASE = os.path.join(ROOT, "cases", "square-re200-d10.ini")
CONVERGED = os.path.join(ROOT, "results", "openfoam", "converged.json")

RES = (40, 200, 1000, 3000)
CFLS = (0.1, 0.2, 0.3, 0.5)
T_DEV = 50.0     # D/U of the developed state
T_CELL = 10.0    # D/U of a stability cell
# D/U of an accuracy cell after the developed state: Re = 40 settles within 30 D/U of a
# scheme change; Re = 200 at D/dx = 10 is irregular (20 periods of St 0.15 = 135 D/U)
T_ACC = {(40, 10): 50.0, (40, 15): 50.0, (200, 10): 150.0, (200, 15): 100.0}
# today's square-case cells the validation record ran: (Re, D/dx, CFL) -> results folder
RECORD_RUNS = {(40, 10, 0.2): "results/square-re40/d10", (40, 10, 0.1): "results/square-re40/d10-cfl0.1",
               (40, 15, 0.2): "results/square-re40/d15", (200, 10, 0.2): "results/square-re200/d10",
               (200, 10, 0.1): "results/square-re200/d10-cfl0.1",
               (200, 15, 0.2): "results/square-re200/d15"}
PIECE = 10.0     # D/U between an accuracy cell's checkpoints (resumable pieces)
TOLERANCE = 0.05
NOISE_BOUND = 0.484  # raw Cl rms: the Re = 200 lift of the mesh reference (converged.json)

# scheme: (label, --set options on top of the case file)
SCHEMES = {
    "paper": ("the paper's (gamma 0.001, plain divergence, no shifting)",
              ["mps.gamma=0.001", "mps.divergence=plain", "mps.shift_coefficient=0"]),
    "square": ("today's square case (gamma 0.05, corrected divergence, shifting A = 2)", []),
    "corrected": ("today's + corrected gradient (the consistent pair)",
                  ["mps.gradient=corrected"]),
}

CRITERIA = (("velocity blow-up", "blow-up"), ("number-density collapse", "density collapse"),
            ("non-finite", "non-finite"), ("entered walls", "wall penetration"),
            ("did not converge", "PPE not converging"))

# the force-noise variants: name -> --set options on today's square case ("cfl=C": the CFL
# the developed state is continued at)
NOISE_VARIANTS = {
    "today": [],
    "cfl 0.05": ["cfl=0.05"],
    "cfl 0.2": ["cfl=0.2"],
    "div_grad PPE matrix": ["mps.ppe_laplacian=div_grad"],
    "higher-order Laplacian (HL)": ["mps.ppe_laplacian=higher_order"],
    "projection PPE matrix": ["mps.ppe_laplacian=projection"],
    "higher-order source (HS)": ["mps.ppe_source=higher_order"],
    "ECS": ["mps.ppe_ecs=true"],
    "HL + HS + ECS": ["mps.ppe_laplacian=higher_order", "mps.ppe_source=higher_order",
                      "mps.ppe_ecs=true"],
    "gradient corrected_minimum": ["mps.gradient=corrected_minimum"],
    "gradient corrected": ["mps.gradient=corrected"],
    "plain divergence": ["mps.divergence=plain"],
    "shifting A = 0": ["mps.shift_coefficient=0"],
    "shifting A = 5": ["mps.shift_coefficient=5"],
    "gamma 0.01": ["mps.gamma=0.01"],
    "gamma 0.2": ["mps.gamma=0.2"],
    "PPE tolerance 1e-10": ["solver.ppe_tol=1e-10"],
}

_print_lock = threading.Lock()


def say(*a):
    with _print_lock:
        print(*a, flush=True)


def case_scales(re_):
    """(D, U) of the case at this Re, from `mpsflow check` (the case sets U = Re nu / D)."""
    out = subprocess.run([MPSFLOW, "check", CASE, "--set", f"flow.re={re_}"], check=True,
                         capture_output=True, text=True).stdout
    val = {}
    for line in out.splitlines():
        m = re.match(r"^(\w+) = ([^ ;]+)", line)
        if m and m.group(1) not in val:
            val[m.group(1)] = m.group(2)
    return float(val["d"]), float(val["u"])


def sets_of(opts):
    return [a for o in opts for a in ("--set", o)]


def run(cmd, log):
    """Run cmd niced with one thread, stdout+stderr into log: (exit code, CPU seconds)."""
    env = dict(os.environ, OMP_NUM_THREADS="1")
    with open(log, "w") as f:
        p = subprocess.Popen(["nice", "-n", "10"] + cmd, stdout=f, stderr=subprocess.STDOUT, env=env)
        _, status, ru = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)
    return p.returncode, ru.ru_utime + ru.ru_stime


def summary(folder):
    try:
        with open(os.path.join(folder, "summary.json")) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def diagnostics_tail(folder):
    """(first time, last time, max measured Courant number dt |u|max / dx, last mean |n-n0|/n0)"""
    t0 = t1 = math.nan
    cmax, nd = 0.0, math.nan
    try:
        with open(os.path.join(folder, "diagnostics.csv")) as f:
            for r in csv.DictReader(f):
                t = float(r["time_s"])
                t0 = t if math.isnan(t0) else t0
                t1 = t
                cmax = max(cmax, float(r["cfl"]))
                nd = float(r["nd_dev_mean"])
    except (OSError, ValueError, KeyError):
        pass
    return t0, t1, cmax, nd


def force_tail(folder, t_from):
    """Mean Cd and raw Cl rms over t >= t_from (s) of forces.csv."""
    cd, cl = [], []
    try:
        with open(os.path.join(folder, "forces.csv")) as f:
            for r in csv.DictReader(f):
                if float(r["time_s"]) >= t_from:
                    cd.append(float(r["cd"]))
                    cl.append(float(r["cl"]))
    except (OSError, ValueError, KeyError):
        pass
    if not cd:
        return math.nan, math.nan
    return sum(cd) / len(cd), math.sqrt(sum(c * c for c in cl) / len(cl))


def developed_state(re_, scales):
    """Today's square case at CFL 0.1 from rest to T_DEV D/U: the checkpoint every
    from-developed cell starts from (resumable); None when that run fails."""
    d, u = scales[re_]
    du = d / u
    folder = os.path.join(WORK, f"developed-re{re_}")
    s = summary(folder)
    if s and s.get("exit_code") == 0 and s.get("t_end_over_d_u", 0) >= T_DEV - 1e-9:
        return folder
    if s and s.get("exit_code") == 3:
        return None
    os.makedirs(folder, exist_ok=True)
    cmd = [MPSFLOW, "run", CASE, "--set", f"flow.re={re_}", "--set", "time.cfl=0.1",
           "--set", f"time.t_end={T_DEV * du!r}",
           "--set", "output.snapshot_interval=0", "--set", f"output.checkpoint_interval={5 * du!r}",
           "--quiet", "--out", folder]
    if os.path.exists(os.path.join(folder, "checkpoint.bin")):
        cmd += ["--restart", os.path.join(folder, "checkpoint.bin")]
    say(f"developed state Re = {re_}: from rest to {T_DEV:g} D/U ...")
    t = time.time()
    rc, _ = run(cmd, os.path.join(folder, "log.txt"))
    say(f"developed state Re = {re_}: exit {rc} after {time.time() - t:.0f} s")
    return folder if rc == 0 else None


def continue_developed(dev, folder):
    """folder: a fresh copy of the developed state's folder, to continue it in."""
    if os.path.exists(folder):
        shutil.rmtree(folder)
    shutil.copytree(dev, folder, ignore=shutil.ignore_patterns("log*.txt", "cell.json"))


def continued_at(cfl, t_start, folder):
    """The options that continue the copy in folder at the cell's CFL from t_start (s): the
    developed state's own CFL 0.1 up to t_start (its checkpoint's step), the cell's after."""
    return ["--set", "time.cfl=0.1", "--set", f"time.cfl_developed={cfl}",
            "--set", f"time.cfl_developed_from={t_start!r}", "--set", f"means.start={t_start!r}",
            "--restart", os.path.join(folder, "checkpoint.bin")]


def classify(folder, rc, cpu, t_start, du):
    """The row of a finished stability or accuracy run; cpu: its CPU seconds."""
    s = summary(folder) or {}
    t0, t1, cmax, nd = diagnostics_tail(folder)
    msg = s.get("message", "") or ""
    crit = ""
    if rc == 3:
        crit = next((name for key, name in CRITERIA if key in msg), "other")
    reached = (t1 - t_start) / du if not math.isnan(t1) else 0.0
    wall = float(s.get("wall_s", math.nan))
    return {
        "status": "stable" if rc == 0 else ("failed" if rc == 3 else f"error (exit {rc})"),
        "criterion": crit,
        "reached_d_u": round(reached, 3),
        "message": msg.replace("\n", " ")[:200],
        "wall_s": round(wall, 1),
        "cpu_s": round(cpu, 1),
        "s_per_d_u": round(cpu / reached, 2) if reached > 0 else math.nan,
        "wall_s_per_d_u": round(wall / reached, 2) if reached > 0 else math.nan,
        "steps": int(s.get("steps_this_run", 0) or 0),
        "dt_over_d_u": s.get("dt_over_d_u", math.nan),
        "max_courant_measured": round(cmax, 4),
        "nd_dev_mean_final": nd,
    }


def stability_cell(re_, cfl, scheme, start, scales, dev):
    d, u = scales[re_]
    du = d / u
    folder = os.path.join(WORK, f"{start}-re{re_}-cfl{cfl}-{scheme}")
    done = os.path.join(folder, "cell.json")
    if os.path.exists(done):
        with open(done) as f:
            return json.load(f)
    row = {"re": re_, "cfl": cfl, "scheme": scheme, "start": start}
    if start == "developed" and dev is None:
        row.update(status="no developed state", criterion="", reached_d_u=0.0, message=(
            f"today's scheme at CFL 0.1 failed before {T_DEV:g} D/U from rest"))
        return row
    t_start = T_DEV * du if start == "developed" else 0.0
    cmd = [MPSFLOW, "run", CASE, "--set", f"flow.re={re_}",
           "--set", f"time.t_end={t_start + T_CELL * du!r}", "--set", "output.snapshot_interval=0",
           "--set", "output.checkpoint_interval=0", "--quiet"]
    cmd += sets_of(SCHEMES[scheme][1])
    if start == "developed":
        continue_developed(dev, folder)
        cmd += continued_at(cfl, t_start, folder)
    else:
        os.makedirs(folder, exist_ok=True)
        cmd += ["--set", f"time.cfl={cfl}", "--out", folder]
    rc, cpu = run(cmd, os.path.join(folder, "log.txt"))
    row.update(classify(folder, rc, cpu, t_start, du))
    if start == "developed" and row["status"] == "stable":
        row["cd_last5"], row["cl_rms_raw_last5"] = (
            round(v, 4) for v in force_tail(folder, t_start + (T_CELL - 5) * du))
    with open(done, "w") as f:
        json.dump(row, f)
    say(f"Re {re_:>4} CFL {cfl:<4} {scheme:<9} {start:<9} {row['status']:<7} "
        f"{row['criterion']:<18} {row['reached_d_u']:6.2f} D/U {row.get('s_per_d_u', 0):7.1f} s/(D/U)")
    return row


STAB_FIELDS = ["re", "cfl", "scheme", "start", "status", "criterion", "reached_d_u", "dt_over_d_u",
               "steps", "cpu_s", "s_per_d_u", "wall_s", "wall_s_per_d_u", "max_courant_measured",
               "nd_dev_mean_final",
               "cd_last5", "cl_rms_raw_last5", "fail_place", "fail_x_over_d", "fail_y_over_d",
               "fail_low_density_share", "void_n_over_n0", "void_x_over_d", "void_y_over_d",
               "voids_below_0_9", "voids_near_body", "voids_on_centreline", "message"]


def conv(key, value):
    """A CSV field back to the type the rows carry (the plot formats numbers)."""
    if not isinstance(value, str):
        return value
    try:
        return int(value) if key in ("re", "d_over_dx") else float(value)
    except ValueError:
        return value


def write_csv(path, rows, fields):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in fields})
    say(f"wrote {os.path.relpath(path, ROOT)}")


def stability(args):
    res = args.re or list(RES)
    scales = {r: case_scales(r) for r in res}
    with cf.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        devs = {r: pool.submit(developed_state, r, scales) for r in res}
        futs = [pool.submit(stability_cell, r, c, s, "rest", scales, None)
                for r in res for s in SCHEMES for c in CFLS]
        for r in res:  # each Re's developed cells once its state exists
            dev = devs[r].result()
            futs += [pool.submit(stability_cell, r, c, s, "developed", scales, dev)
                     for s in SCHEMES for c in CFLS]
        for f in futs:
            f.result()
    replot()


def reference():
    with open(CONVERGED) as f:
        c = json.load(f)
    return {40: {"cd": c["re40"]["cd"]}, 200: {"cd": c["re200"]["cd"], "st": c["re200"]["st"]}}


def judge(row, s, ref, re_):
    """Statistics of summary s into row, and the verdict against the reference."""
    row.update(cd=s.get("cd_mean"), st=s.get("st_zero_crossing"), cl_rms_raw=s.get("cl_rms"),
               cl_rms_filtered=s.get("cl_rms_filtered"), n_periods=s.get("n_periods"),
               window_d_u=f"{s.get('avg_start_over_d_u', 0):.1f}-{s.get('avg_end_over_d_u', 0):.1f}",
               stats_flags=s.get("stats_flags"), dt_over_d_u=s.get("dt_over_d_u"))
    why = []
    for q in ("cd", "st"):
        if q in ref[re_] and row.get(q) is not None:
            e = row[q] / ref[re_][q] - 1
            row[f"{q}_error"] = round(e, 4)
            if abs(e) > TOLERANCE:
                why.append(f"{q.capitalize()} {e:+.1%}")
    if re_ == 40 and (row.get("cl_rms_raw") or 0) > NOISE_BOUND:
        why.append(f"raw Cl rms {row['cl_rms_raw']:.3f} > {NOISE_BOUND}")
    row["accuracy"] = "inaccurate" if why else "accurate"
    row["why"] = "; ".join(why)


def window_stats(folder, t_start):
    """`mpsflow summarize` over the rows of forces.csv from t_start (s) on, in folder/stats."""
    stats = os.path.join(folder, "stats")
    os.makedirs(stats, exist_ok=True)
    for name in ("config.ini", "summary.json"):
        shutil.copy(os.path.join(folder, name), stats)
    with open(os.path.join(folder, "forces.csv")) as f, \
            open(os.path.join(stats, "forces.csv"), "w") as g:
        for k, line in enumerate(f):
            if k == 0 or float(line.split(",", 2)[1]) >= t_start * (1 - 1e-12):
                g.write(line)
    subprocess.run([MPSFLOW, "summarize", stats], capture_output=True)
    return summary(stats) or {}


def record_cell(re_, n, cfl, scheme, ref):
    """A cell from a committed run of the validation record."""
    folder = os.path.join(ROOT, RECORD_RUNS[(re_, n, cfl)])
    s = summary(folder)
    row = {"re": re_, "d_over_dx": n, "cfl": cfl, "scheme": scheme, "status": "stable",
           "source": os.path.relpath(folder, ROOT) + " (from rest)",
           "s_per_d_u": math.nan,  # its CPU time is not known; the wall time of one go:
           "wall_s_per_d_u": round(s["wall_s"] / s["t_end_over_d_u"], 2) if s.get("steps_this_run") ==
           s.get("steps") else math.nan, "threads": s.get("threads")}
    judge(row, s, ref, re_)
    return row


def cell_cpu(folder, add=0.0):
    """The CPU seconds a cell's pieces have used, kept in its folder (cpu_s.txt) so that a
    resumed or tabulated cell (--no-run) reports all of them; add: this piece's."""
    path = os.path.join(folder, "cpu_s.txt")
    total = 0.0
    if os.path.exists(path):
        with open(path) as f:
            total = float(f.read().strip() or 0.0)
    if add:
        total += add
        with open(path, "w") as f:
            f.write(f"{total!r}\n")
    return total if os.path.exists(path) else math.nan


def accuracy_cell(re_, n, cfl, scheme, scales, dev, ref, no_run=False):
    d, u = scales[re_]
    du = d / u
    folder = os.path.join(WORK, f"accuracy-re{re_}-d{n}-cfl{cfl}-{scheme}")
    row = {"re": re_, "d_over_dx": n, "cfl": cfl, "scheme": scheme,
           "source": os.path.relpath(folder, ROOT) + f" (from the developed state at {T_DEV:g} D/U)"}
    if dev is None:
        row.update(status="no developed state")
        return row
    t_start, t_stop = T_DEV * du, (T_DEV + T_ACC[(re_, n)]) * du
    ckpt = os.path.join(folder, "checkpoint.bin")
    if no_run:  # the table of what the runs there are reached, nothing run
        s = summary(folder) or {}
        done = s.get("t_end_over_d_u", 0) * du >= t_stop * (1 - 1e-12)
        if s.get("exit_code") == 3 and s.get("t_end_over_d_u", 0) * du > t_start:
            row.update(classify(folder, 3, cell_cpu(folder), t_start, du), accuracy="failed")
        elif done and s.get("exit_code") == 0:
            row.update(classify(folder, 0, cell_cpu(folder), t_start, du))
            judge(row, window_stats(folder, t_start), ref, re_)
        else:
            reached = max(0.0, s.get("t_end_over_d_u", 0) - T_DEV) if s else 0.0
            row.update(status="not finished", accuracy="not finished",
                       why=f"{reached:.0f} of {T_ACC[(re_, n)]:g} D/U run")
        return row
    if n == 10 and not os.path.exists(os.path.join(folder, "started")):
        continue_developed(dev, folder)  # its own particles, the CFL from t_start
        open(os.path.join(folder, "started"), "w").close()
    os.makedirs(folder, exist_ok=True)
    wall, cpu, rc, ran = 0.0, cell_cpu(folder), 0, False  # a cell done before: its kept CPU
    while True:
        s = summary(folder)
        if s and s.get("exit_code") == 3 and s.get("t_end_over_d_u", 0) * du > t_start:
            rc = 3
            break
        if s and s.get("t_end_over_d_u", 0) * du >= t_stop * (1 - 1e-12) and s.get("exit_code") == 0:
            break
        cmd = [MPSFLOW, "run", CASE, "--set", f"flow.re={re_}",
               "--set", f"geometry.d_over_dx={n}", "--set", f"time.t_end={t_stop!r}",
               "--set", "output.snapshot_interval=0",
               "--set", f"output.checkpoint_interval={PIECE * du!r}", "--quiet"]
        cmd += sets_of(SCHEMES[scheme][1])
        if n == 10:
            cmd += continued_at(cfl, t_start, folder)
        else:
            cmd += ["--set", f"time.cfl={cfl}", "--set", f"means.start={t_start!r}", "--out", folder]
            cmd += ["--restart", ckpt] if os.path.exists(ckpt) else \
                   ["--init-from", os.path.join(dev, "checkpoint.bin")]
        rc, c = run(cmd, os.path.join(folder, f"log-{int(time.time())}.txt"))
        wall += float((summary(folder) or {}).get("wall_s", 0.0))
        cpu, ran = cell_cpu(folder, c), True
        if rc != 0:
            break
    row.update(classify(folder, rc, cpu, t_start, du))
    if ran:  # the wall time of this invocation's pieces; a cell done before keeps its row's
        row["wall_s"] = round(wall, 1)  # over every piece (summary.json has the last one's)
        if row["reached_d_u"] > 0:
            row["wall_s_per_d_u"] = round(wall / row["reached_d_u"], 2)
    if rc == 0:
        judge(row, window_stats(folder, t_start), ref, re_)
    else:
        row["accuracy"] = "failed"
    say(f"accuracy Re {re_} D/dx {n} CFL {cfl} {scheme}: {row.get('accuracy')} {row.get('why', '')}")
    return row


ACC_FIELDS = ["re", "d_over_dx", "cfl", "scheme", "status", "criterion", "reached_d_u", "accuracy",
              "why", "cd", "cd_error", "st", "st_error", "cl_rms_raw", "cl_rms_filtered",
              "window_d_u", "n_periods", "stats_flags", "dt_over_d_u", "cpu_s", "s_per_d_u",
              "wall_s_per_d_u", "threads", "source", "message"]


ACC_CFLS = {10: (0.5, 0.3, 0.2, 0.1), 15: (0.2, 0.1)}


def accuracy(args):
    res = args.re or [40, 200]
    ns = args.d_over_dx or [10, 15]
    scales = {r: case_scales(r) for r in res}
    ref = reference()
    with cf.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        devs = {r: developed_state(r, scales) for r in res}
        futs = []
        for n in ns:  # the cheap cells first
            for r in res:
                for c in ACC_CFLS[n]:
                    for s in SCHEMES:
                        if s == "square" and (r, n, c) in RECORD_RUNS and not args.rerun:
                            futs.append(pool.submit(record_cell, r, n, c, s, ref))
                        else:
                            futs.append(pool.submit(accuracy_cell, r, n, c, s, scales, devs[r], ref,
                                                    args.no_run))
        rows = [f.result() for f in futs]
    # the cells not asked for this time keep their rows (--re, --d-over-dx); a recomputed
    # row without CPU seconds (a cell finished before they were kept) keeps the old figure
    path = os.path.join(ROOT, "results", "stability", "map-accuracy.csv")
    old = {}
    if os.path.exists(path):
        with open(path, newline="") as f:
            for r in csv.DictReader(f):
                old[(int(r["re"]), int(r["d_over_dx"]), float(r["cfl"]), r["scheme"])] = r
    for r in rows:
        o = old.pop((r["re"], r["d_over_dx"], r["cfl"], r["scheme"]), None)
        if o and not (r.get("cpu_s", math.nan) == r.get("cpu_s", math.nan)) and o.get("cpu_s") \
                and o["cpu_s"] != "nan":
            r["cpu_s"], r["s_per_d_u"] = float(o["cpu_s"]), float(o["s_per_d_u"])
        if o and "wall_s_per_d_u" not in r and o.get("wall_s_per_d_u") not in (None, "", "nan"):
            r["wall_s_per_d_u"] = float(o["wall_s_per_d_u"])
    order = {(r["re"], r["d_over_dx"], r["cfl"], r["scheme"]): r for r in rows}
    for k, o in old.items():
        order[k] = {f: o[f] for f in ACC_FIELDS if f in o}
    rows = [order[k] for k in sorted(order, key=lambda k: (k[1], k[0], -k[2],
                                                           list(SCHEMES).index(k[3])))]
    write_csv(path, rows, ACC_FIELDS)
    plot_accuracy([{k: conv(k, v) for k, v in r.items() if v != ""} for r in rows])


def noise_cell(name, opts, scales, dev):
    d, u = scales[40]
    du = d / u
    slug = re.sub(r"[^a-z0-9]+", "_", name.lower()).strip("_")
    folder = os.path.join(WORK, f"noise-re40-{slug}")
    row = {"variant": name, "settings": " ".join(opts) or "(the case file)"}
    if dev is None:
        row.update(status="no developed state")
        return row
    t_start = T_DEV * du
    cfl = next((float(o[4:]) for o in opts if o.startswith("cfl=")), 0.1)
    cmd = [MPSFLOW, "run", CASE, "--set", "flow.re=40",
           "--set", f"time.t_end={t_start + T_CELL * du!r}", "--set", "output.snapshot_interval=0",
           "--set", "output.checkpoint_interval=0", "--quiet"]
    continue_developed(dev, folder)
    cmd += sets_of([o for o in opts if not o.startswith("cfl=")]) + continued_at(cfl, t_start, folder)
    rc, cpu = run(cmd, os.path.join(folder, "log.txt"))
    row.update(classify(folder, rc, cpu, t_start, du))
    if rc == 0:
        row["cd_last5"], row["cl_rms_raw_last5"] = (
            round(v, 4) for v in force_tail(folder, t_start + (T_CELL - 5) * du))
    say(f"noise {name:<28} {row['status']:<7} Cd {row.get('cd_last5', '-')} "
        f"raw Cl rms {row.get('cl_rms_raw_last5', '-')}")
    return row


NOISE_FIELDS = ["variant", "settings", "status", "criterion", "reached_d_u", "cd_last5",
                "cl_rms_raw_last5", "nd_dev_mean_final", "cpu_s", "s_per_d_u", "message"]


def noise(args):
    scales = {40: case_scales(40)}
    dev = developed_state(40, scales)
    with cf.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futs = [pool.submit(noise_cell, n, o, scales, dev) for n, o in NOISE_VARIANTS.items()]
        rows = [f.result() for f in futs]
    write_csv(os.path.join(ROOT, "results", "stability", "noise-re40.csv"), rows, NOISE_FIELDS)


def plot_stability(rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle
    colour = {"stable": "#7fc97f", "failed": "#f0027f", "no developed state": "#bbbbbb"}
    fig, axes = plt.subplots(1, 2, figsize=(15, 7), sharey=True)
    names = list(SCHEMES)
    for ax, start in zip(axes, ("rest", "developed")):
        for r in rows:
            if r["start"] != start:
                continue
            i, j = CFLS.index(r["cfl"]), RES.index(r["re"])
            k = names.index(r["scheme"])
            y0 = j + 1 - (k + 1) / 3
            ax.add_patch(Rectangle((i, y0), 1, 1 / 3, facecolor=colour.get(r["status"], "#fdc086"),
                                   edgecolor="white", lw=1.5))
            short = {"density collapse": "collapse", "PPE not converging": "PPE",
                     "wall penetration": "walls", "non-finite": "NaN"}
            if r["status"] == "failed":
                txt = f"{r['scheme']}: {short.get(r['criterion'], r['criterion'])} at " \
                      f"{r['reached_d_u']:.1f} D/U"
            elif r["status"] == "stable":
                txt = f"{r['scheme']}: {r['s_per_d_u']:.1f} s/(D/U)"
            else:
                txt = f"{r['scheme']}: {r['status']}"
            ax.text(i + 0.04, y0 + 1 / 6, txt, va="center", fontsize=7)
        ax.set_xlim(0, len(CFLS))
        ax.set_ylim(0, len(RES))
        ax.set_xticks([i + 0.5 for i in range(len(CFLS))], [f"{c:g}" for c in CFLS])
        ax.set_yticks([j + 0.5 for j in range(len(RES))], [str(r) for r in RES])
        ax.set_xlabel("CFL = U dt / dx")
        ax.set_title(f"10 D/U from {'rest' if start == 'rest' else f'the developed state at {T_DEV:g} D/U'}")
    axes[0].set_ylabel("Re")
    fig.suptitle("Square cylinder, D/dx = 10: green stable (CPU s per D/U, one thread), "
                 "red failed (criterion, D/U after the start)", fontsize=10)
    fig.tight_layout()
    out = os.path.join(ROOT, "docs", "stability-map.png")
    fig.savefig(out, dpi=110)
    say(f"wrote {os.path.relpath(out, ROOT)}")


def plot_accuracy(rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle
    colour = {"accurate": "#7fc97f", "inaccurate": "#fdc086", "failed": "#f0027f",
              "not finished": "#dddddd"}
    cols = [(n, c) for n in (10, 15) for c in sorted(ACC_CFLS[n])]
    names = list(SCHEMES)
    fig, ax = plt.subplots(figsize=(17, 4.5))
    for r in rows:
        if (r["d_over_dx"], r["cfl"]) not in cols:
            continue
        i, j = cols.index((r["d_over_dx"], r["cfl"])), (40, 200).index(r["re"])
        k = names.index(r["scheme"])
        y0 = j + 1 - (k + 1) / 3
        ax.add_patch(Rectangle((i, y0), 1, 1 / 3, edgecolor="white", lw=1.5,
                               facecolor=colour.get(r.get("accuracy"), "#bbbbbb")))
        if r.get("accuracy") in ("accurate", "inaccurate"):
            e = [f"Cd {r['cd_error']:+.1%}"] + ([f"St {r['st_error']:+.1%}"] if "st_error" in r else [])
            e.append(f"Cl' {r['cl_rms_raw']:.2f}")
            sp = r.get('s_per_d_u')
            txt = f"{r['scheme']}: " + ", ".join(e) + (f"; {sp:.0f} s/(D/U)" if sp == sp else "")
        elif r.get("accuracy") == "not finished":
            txt = f"{r['scheme']}: not finished ({r.get('why', '')})"
        else:
            txt = f"{r['scheme']}: failed, {r.get('criterion', '')} at {r.get('reached_d_u', 0):.1f} D/U"
        ax.text(i + 0.03, y0 + 1 / 6, txt, va="center", fontsize=6.5)
    ax.set_xlim(0, len(cols))
    ax.set_ylim(0, 2)
    ax.set_xticks([i + 0.5 for i in range(len(cols))], [f"D/dx {n}, CFL {c:g}" for n, c in cols])
    ax.set_yticks([0.5, 1.5], ["Re 40", "Re 200"])
    ax.set_title("Accuracy against the converged mesh reference: green within 5 % "
                 f"(Re 40: raw Cl rms < {NOISE_BOUND}), orange outside, red failed", fontsize=9)
    fig.tight_layout()
    out = os.path.join(ROOT, "docs", "accuracy-map.png")
    fig.savefig(out, dpi=110)
    say(f"wrote {os.path.relpath(out, ROOT)}")


def failure_place(folder, message):
    """Where the particle a failure names was, from the failed state the run wrote: x/D and
    y/D from the body's centre, the region, the share of fluid below 0.97 n0 then; and the
    deepest void (the fluid particle of least n/n0 outside the outlet band): its n/n0 and
    place, the count below 0.9 n0 and how many of those lie within 1.5 D of the centre
    (Chebyshev distance) and on the centreline row (|y - y_c| < dx/2)."""
    m = re.search(r"particle id (\d+)", message)
    files = sorted(glob.glob(os.path.join(folder, "fail_step_*.hdf")))
    if not m or not files:
        return {}
    import h5py
    import numpy as np
    cfg = configparser.ConfigParser(inline_comment_prefixes=(";",))
    cfg.read(os.path.join(folder, "config.ini"))
    g = cfg["geometry"]
    d, cx, cy = float(g["d"]), float(g["centre_x"]), float(g["centre_y"])
    length, height = float(g["length"]), float(g["height"])
    with h5py.File(files[-1], "r") as f:
        ids = f["VTKHDF/PointData/id"][:]
        pts = f["VTKHDF/Points"][:]
        typ = f["VTKHDF/PointData/type"][:]
        nd = f["VTKHDF/PointData/number_density"][:]
        band = f["VTKHDF/PointData/outlet_band"][:]
    k = np.nonzero(ids == int(m.group(1)))[0]
    if not len(k):
        return {}
    x, y = pts[k[0], 0], pts[k[0], 1]
    ex, ey = (x - cx) / d, (y - cy) / d
    fluid = typ == 0
    n0 = np.median(nd[fluid])
    low = float(np.mean(nd[fluid] < 0.97 * n0))
    if max(abs(ex), abs(ey)) < 0.8:
        place = "body corner" if min(abs(ex), abs(ey)) > 0.35 else "body face"
    elif x < 1.0 * d:
        place = "inflow"
    elif x > length - 2.0 * d:
        place = "outlet"
    elif min(y, height - y) < 0.5 * d:
        place = "side wall"
    elif ex > 0 and abs(ey) < 2:
        place = "wake"
    else:
        place = "field"
    inside = fluid & (band == 0)
    xs, ys = (pts[:, 0] - cx) / d, (pts[:, 1] - cy) / d
    i = np.nonzero(inside)[0][np.argmin(nd[inside])]
    voids = inside & (nd < 0.9 * n0)
    dx_d = 1.0 / float(g["d_over_dx"])
    return {"fail_x_over_d": round(float(ex), 3), "fail_y_over_d": round(float(ey), 3),
            "fail_place": place, "fail_low_density_share": round(low, 4),
            "void_n_over_n0": round(float(nd[i] / n0), 3), "void_x_over_d": round(float(xs[i]), 2),
            "void_y_over_d": round(float(ys[i]), 2), "voids_below_0_9": int(voids.sum()),
            "voids_near_body": int((voids & (np.maximum(abs(xs), abs(ys)) < 1.5)).sum()),
            "voids_on_centreline": int((voids & (abs(ys) < 0.5 * dx_d)).sum())}


def cell_rows():
    """Every stability cell's row, from its cell.json and its failed state."""
    rows = []
    for path in sorted(glob.glob(os.path.join(WORK, "*", "cell.json"))):
        with open(path) as f:
            r = json.load(f)
        if r.get("status") == "failed":
            r.update(failure_place(os.path.dirname(path), r.get("message", "")))
        rows.append(r)
    rows.sort(key=lambda r: (r["start"] != "rest", r["re"], r["scheme"], r["cfl"]))
    return rows


def replot():
    rows = cell_rows()
    write_csv(os.path.join(ROOT, "results", "stability", "map-stability.csv"), rows, STAB_FIELDS)
    plot_stability(rows)


def read_csv(name):
    path = os.path.join(ROOT, "results", "stability", name)
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return list(csv.DictReader(f))


def tables():
    """The markdown tables of docs/stability.md, from the committed CSVs."""
    rows = read_csv("map-stability.csv")
    for start in ("rest", "developed"):
        print(f"\n10 D/U from {start}: each cell the three schemes, paper / square / corrected; "
              "`ok` stable (CPU s per D/U), else the criterion and the D/U after the start\n")
        print("| Re | " + " | ".join(f"CFL {c:g}" for c in CFLS) + " |")
        print("|---|" + "---|" * len(CFLS))
        for re_ in RES:
            cells = []
            for c in CFLS:
                parts = []
                for sch in SCHEMES:
                    r = next((r for r in rows if int(r["re"]) == re_ and float(r["cfl"]) == c
                              and r["scheme"] == sch and r["start"] == start), None)
                    if r is None:
                        parts.append("-")
                    elif r["status"] == "stable":
                        parts.append(f"ok ({float(r['s_per_d_u']):.1f})")
                    elif r["status"] == "failed":
                        parts.append(f"{r['criterion']} {float(r['reached_d_u']):.1f}")
                    else:
                        parts.append(r["status"])
                cells.append(" / ".join(parts))
            print(f"| {re_} | " + " | ".join(cells) + " |")
    noise = read_csv("noise-re40.csv")
    if noise:
        print("\n| variant | settings | status | Cd (last 5 D/U) | raw Cl rms | CPU s per D/U |")
        print("|---|---|---|---|---|---|")
        for r in noise:
            print(f"| {r['variant']} | `{r['settings']}` | {r['status']} "
                  f"{r['criterion']} | {r['cd_last5']} | {r['cl_rms_raw_last5']} | {r['s_per_d_u']} |")
    acc = read_csv("map-accuracy.csv")
    if acc:
        print("\n| Re | D/dx | CFL | scheme | verdict | Cd | Cd error | St | St error | raw Cl rms | "
              "window D/U (periods) | CPU s per D/U | source |")
        print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for r in acc:
            verdict = r["accuracy"] or r["status"]
            if r["status"] == "failed":
                verdict = f"failed: {r['criterion']} at {float(r['reached_d_u']):.1f} D/U"
            elif r["why"]:
                verdict += f" ({r['why']})"
            pct = (lambda v: f"{float(v):+.1%}" if v else "")
            print(f"| {r['re']} | {r['d_over_dx']} | {r['cfl']} | {r['scheme']} | {verdict} | "
                  f"{r['cd']} | {pct(r['cd_error'])} | {r['st']} | {pct(r['st_error'])} | "
                  f"{r['cl_rms_raw']} | {r['window_d_u']} ({r['n_periods']}) | {r['s_per_d_u']} | "
                  f"{r['source']} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("part", choices=("stability", "accuracy", "noise", "plot", "tables"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--re", type=int, nargs="*")
    ap.add_argument("--d-over-dx", type=int, nargs="*")
    ap.add_argument("--rerun", action="store_true", help="accuracy: run the record's cells too")
    ap.add_argument("--no-run", action="store_true",
                    help="accuracy: tabulate the cells from the runs there are, run nothing")
    args = ap.parse_args()
    if not os.access(MPSFLOW, os.X_OK):
        sys.exit(f"stability_map.py: {MPSFLOW}: no binary (bash scripts/build.sh)")
    if args.part == "stability":
        stability(args)
    elif args.part == "accuracy":
        accuracy(args)
    elif args.part == "noise":
        noise(args)
    elif args.part == "tables":
        tables()
    else:
        replot()


if __name__ == "__main__":
    main()
