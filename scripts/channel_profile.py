#!/usr/bin/python3
"""Time-mean velocity profiles of the uniform channel (the paper's Figs 3-4) from a run.

usage: channel_profile.py RUN_DIR [--from T0_OVER_D_U] [--to T1_OVER_D_U]
                          [--stations 7,9,12,17,22] [--json OUT.json]

A thin command over the post-processing module (pipelines/mpspost/channel.py,
channel_profile: the box kernel, fluid particles within dx/2 of each station binned by rows
of height dx, averaged over the snapshots of the window; docs/postprocessing.md). Prints the
largest |<u>/U - 1| of each station, the fluid count range and the mean number-density
deviation (diagnostics.csv), the fluid volume's range over the snapshots (sum of size^2); --json writes them (without the profiles themselves, which the
module returns). Exit 2 with one message naming the file on a missing or unreadable input.
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "pipelines"))
from mpspost import PostError, channel_profile, open_run  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("run")
    ap.add_argument("--from", dest="t0", type=float, default=None)
    ap.add_argument("--to", dest="t1", type=float, default=None)
    ap.add_argument("--stations", default="7,9,12,17,22")
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    try:
        stations = [float(s) for s in a.stations.split(",")]
    except ValueError:
        ap.error(f"--stations {a.stations}: not a comma-separated list of x/D")
    try:
        r = channel_profile(open_run(a.run), stations, a.t0, a.t1)
    except PostError as e:
        print(f"channel_profile: {e}", file=sys.stderr)
        return 2
    t0, t1 = r["window_over_d_u"]
    out = {k: r[k] for k in ("run", "d_over_dx", "window_over_d_u", "snapshots")}
    out["stations"] = [{k: s[k] for k in ("x_over_d", "bins", "max_abs_dev", "mean_u_over_u")}
                       for s in r["stations"]]
    for k in ("fluid_min", "fluid_max", "inflow_column", "nd_dev_mean_max", "nd_dev_mean_mean",
              "volume_min_m2", "volume_max_m2", "inflow_column_volume_m2"):
        out[k] = r[k]
    print(f"window {t0:g}-{t1:g} D/U, {r['snapshots']} snapshots, D/dx = {r['d_over_dx']:g}")
    for s in out["stations"]:
        print(f"  x/D = {s['x_over_d']:5g}: max |<u>/U - 1| = {100*s['max_abs_dev']:.3f} % "
              f"over {s['bins']} rows (mean {s['mean_u_over_u']:.5f})")
    print(f"  fluid count {out['fluid_min']}..{out['fluid_max']} "
          f"(range {out['fluid_max']-out['fluid_min']}, inflow column {out['inflow_column']})")
    dv = out["volume_max_m2"] - out["volume_min_m2"]
    print(f"  fluid volume {out['volume_min_m2']:.6g}..{out['volume_max_m2']:.6g} m^2 per m "
          f"(range {dv / out['inflow_column_volume_m2']:.3f} inflow columns' volume, "
          f"{100 * dv / out['volume_max_m2']:.3f} %)")
    print(f"  mean |n-n0|/n0: max {100*out['nd_dev_mean_max']:.3f} %, "
          f"mean {100*out['nd_dev_mean_mean']:.3f} %")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
