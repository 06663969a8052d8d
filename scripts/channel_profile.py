#!/usr/bin/python3
"""Time-mean velocity profiles of the uniform channel (the paper's Figs 3-4) from a run.

usage: channel_profile.py RUN_DIR [--from T0_OVER_D_U] [--to T1_OVER_D_U]
                          [--stations 7,9,12,17,22] [--json OUT.json]

For each station x/D, the fluid particles within dx/2 of x = station * D are binned by row
(bins of height dx across the channel) in every snapshot whose time lies in the window, and
u is averaged per bin over the window. Reported: the largest |<u>/U - 1| over the bins of
each station, the fluid count range and mean number-density deviation over the window (from
diagnostics.csv). Reads the VTKHDF snapshots with h5py, independently of the solver.
"""
import argparse
import configparser
import csv
import json
import os
import sys

import h5py
import numpy as np


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("run")
    ap.add_argument("--from", dest="t0", type=float, default=None)
    ap.add_argument("--to", dest="t1", type=float, default=None)
    ap.add_argument("--stations", default="7,9,12,17,22")
    ap.add_argument("--json", default=None)
    a = ap.parse_args()

    cfg = configparser.ConfigParser(inline_comment_prefixes=(";",))
    cfg.read(os.path.join(a.run, "config.ini"))
    D = float(cfg["geometry"]["d"])
    dx = D / float(cfg["geometry"]["d_over_dx"])
    U = float(cfg["flow"]["u"])
    du = D / U
    with open(os.path.join(a.run, "particles.hdf.series")) as f:
        series = json.load(f)["files"]
    times = np.array([e["time"] for e in series]) / du
    t1 = a.t1 if a.t1 is not None else times.max()
    t0 = a.t0 if a.t0 is not None else t1 / 2
    use = [e for e, t in zip(series, times) if t0 - 1e-9 <= t <= t1 + 1e-9]
    if len(use) < 2:
        sys.exit(f"channel_profile: fewer than two snapshots in [{t0}, {t1}] D/U")
    stations = [float(s) for s in a.stations.split(",")]
    sums = {s: None for s in stations}
    counts = {s: None for s in stations}
    edges = None
    for e in use:
        with h5py.File(os.path.join(a.run, e["name"]), "r") as h:
            g = h["VTKHDF"]
            pts = g["Points"][:]
            u = g["PointData"]["velocity"][:, 0]
            typ = g["PointData"]["type"][:]
        fl = typ == 0
        x, y, u = pts[fl, 0], pts[fl, 1], u[fl]
        if edges is None:
            ylo, yhi = y.min() - 0.5 * dx, y.max() + 0.5 * dx
            nb = int(round((yhi - ylo) / dx))
            edges = np.linspace(ylo, yhi, nb + 1)
        for s in stations:
            m = np.abs(x - s * D) < 0.5 * dx
            su, _ = np.histogram(y[m], edges, weights=u[m])
            cu, _ = np.histogram(y[m], edges)
            sums[s] = su if sums[s] is None else sums[s] + su
            counts[s] = cu if counts[s] is None else counts[s] + cu
    rows = []
    for s in stations:
        ok = counts[s] > 0
        mean = sums[s][ok] / counts[s][ok] / U
        rows.append({"x_over_d": s, "bins": int(ok.sum()),
                     "max_abs_dev": float(np.max(np.abs(mean - 1))),
                     "mean_u_over_u": float(np.mean(mean))})
    nf, nd = [], []
    with open(os.path.join(a.run, "diagnostics.csv")) as f:
        for r in csv.DictReader(f):
            t = float(r["time_s"]) / du
            if t0 <= t <= t1:
                nf.append(int(r["n_fluid"]))
                nd.append(float(r["nd_dev_mean"]))
    out = {"run": a.run, "d_over_dx": D / dx, "window_over_d_u": [t0, t1],
           "snapshots": len(use), "stations": rows,
           "fluid_min": min(nf), "fluid_max": max(nf),
           "inflow_column": int(round((edges[-1] - edges[0]) / dx)),
           "nd_dev_mean_max": max(nd), "nd_dev_mean_mean": float(np.mean(nd))}
    print(f"window {t0:g}-{t1:g} D/U, {len(use)} snapshots, D/dx = {D/dx:g}")
    for r in rows:
        print(f"  x/D = {r['x_over_d']:5g}: max |<u>/U - 1| = {100*r['max_abs_dev']:.3f} % "
              f"over {r['bins']} rows (mean {r['mean_u_over_u']:.5f})")
    print(f"  fluid count {out['fluid_min']}..{out['fluid_max']} "
          f"(range {out['fluid_max']-out['fluid_min']}, inflow column {out['inflow_column']})")
    print(f"  mean |n-n0|/n0: max {100*out['nd_dev_mean_max']:.3f} %, "
          f"mean {100*out['nd_dev_mean_mean']:.3f} %")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()
