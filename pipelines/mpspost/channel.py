"""channel.py - the uniformity of the uniform channel (the paper's Figs 3-4; docs/validation.md,
scripts/validate.sh): time-mean u profiles of the particles themselves, with a box kernel.

For each station x/D (from the inlet) the fluid particles within dx/2 of x = station D are
binned by row (bins of height dx across the channel, fixed by the first snapshot's fluid
extent) in every snapshot of the window, and u is averaged per bin over all the particles the
window put there (each particle sample weighs the same). Reported: per station the largest
|<u>/U - 1| over the bins, their mean and the profile itself; over the window the fluid count
range and the mean number-density deviation (diagnostics.csv). Unlike the Shepard probes of
fields.py nothing is smoothed across rows, which is what a uniformity check wants."""
import csv
import os

import numpy as np

from .fields import Progress, time_tolerance
from .runfolder import FLUID, PostError

DEFAULT_STATIONS = (7.0, 9.0, 12.0, 17.0, 22.0)


def channel_profile(run, stations=DEFAULT_STATIONS, t0=None, t1=None, quiet=True):
    """The box-kernel profiles over t0 .. t1 (D/U; default the second half of the series):
    a dict run, d_over_dx, window_over_d_u, snapshots, stations (each x_over_d, bins,
    max_abs_dev, mean_u_over_u, and the arrays y_m and u_over_u of the filled bins), fluid_min,
    fluid_max, inflow_column, nd_dev_mean_max, nd_dev_mean_mean, volume_min_m2,
    volume_max_m2 (the fluid's volume per unit span over the snapshots, sum of size^2),
    inflow_column_volume_m2 (one inflow column's: height x dx), kernel, files."""
    c = run.config
    D, dx, U = c.d, c.dx, c.u
    du = D / U
    series = run.series()
    if not series:
        raise PostError(f"{run.path('particles.hdf.series')}: missing (the run wrote no "
                        "snapshots)")
    times = np.array([t for t, _ in series]) / du
    t1 = t1 if t1 is not None else times.max()
    t0 = t0 if t0 is not None else t1 / 2
    tol = time_tolerance(run, (t0 * du, t1 * du)) / du
    use = [(t, p) for (t, p), td in zip(series, times) if t0 - tol <= td <= t1 + tol]
    if len(use) < 2:
        raise PostError(f"{run.path('particles.hdf.series')}: fewer than two snapshots in "
                        f"[{t0:g}, {t1:g}] D/U")
    sums = {s: None for s in stations}
    counts = {s: None for s in stations}
    edges = None
    prog = Progress("snapshot", len(use), quiet)
    volumes = []  # the fluid's volume per unit span (m^2): sum of size^2
    for k, (_, path) in enumerate(use, 1):
        snap = run.snapshot(path)
        fl = snap.type == FLUID
        size = snap.size[fl] if snap.size is not None else np.full(int(fl.sum()), dx)
        volumes.append(float(np.sum(size.astype(float) ** 2)))
        x, y, u = snap.points[fl, 0], snap.points[fl, 1], snap.velocity[fl, 0]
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
        prog(k)
    rows = []
    centres = 0.5 * (edges[1:] + edges[:-1])
    for s in stations:
        ok = counts[s] > 0
        mean = sums[s][ok] / counts[s][ok] / U
        rows.append({"x_over_d": s, "bins": int(ok.sum()),
                     "max_abs_dev": float(np.max(np.abs(mean - 1))),
                     "mean_u_over_u": float(np.mean(mean)),
                     "y_m": centres[ok], "u_over_u": mean})
    nf, nd = [], []
    diag = run.path("diagnostics.csv")
    if not os.path.exists(diag):
        raise PostError(f"{diag}: missing (no such file)")
    with open(diag, encoding="utf-8") as f:
        r = csv.DictReader(f)
        if not r.fieldnames or not {"time_s", "n_fluid", "nd_dev_mean"} <= set(r.fieldnames):
            raise PostError(f"{diag}:1: no columns time_s, n_fluid, nd_dev_mean (not the "
                            "solver's diagnostics.csv)")
        for k, row in enumerate(r, 2):
            try:
                t = float(row["time_s"]) / du
                if t0 <= t <= t1:
                    nf.append(int(row["n_fluid"]))
                    nd.append(float(row["nd_dev_mean"]))
            except (TypeError, ValueError):
                raise PostError(f"{diag}:{k}: not a number in time_s, n_fluid or "
                                "nd_dev_mean") from None
    if not nf:
        raise PostError(f"{diag}: no row in [{t0:g}, {t1:g}] D/U")
    return {"run": run.folder, "d_over_dx": D / dx, "window_over_d_u": [t0, t1],
            "snapshots": len(use), "stations": rows,
            "fluid_min": min(nf), "fluid_max": max(nf),
            "inflow_column": int(round((edges[-1] - edges[0]) / dx)),
            "nd_dev_mean_max": max(nd), "nd_dev_mean_mean": float(np.mean(nd)),
            "volume_min_m2": min(volumes), "volume_max_m2": max(volumes),
            "inflow_column_volume_m2": (edges[-1] - edges[0]) * dx,
            "kernel": {"name": "box", "particles": "fluid", "half_width_m": 0.5 * dx,
                       "row_height_m": dx},
            "files": [p for _, p in use] + [diag]}
