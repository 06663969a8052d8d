"""fields.py - the time-mean flow on a probe grid, from either of two sources:
  - means.hdf, the solver's in-run means (sampled every means.every steps from means.start);
  - a window of particle snapshots: each snapshot's fluid particles interpolated to the probes
    (probes.py: Shepard, Zhang-Wan weight, radius means.radius_over_dx dx unless chosen
    otherwise, dx the spacing of the probe's zone with zones, weights by volume then), the
    probe's samples averaged over the snapshots in the window.
Both give a MeanFields: the same grid convention (x fastest, NaN where a probe has no
sample, per-probe sample counts), so the wake quantities (wake.py) take either.

With the snapshots taken at the steps the means sampled (output.snapshot_interval = means.every
dt and a window starting at means.start), the two sources agree to round-off: the same
particles, kernel, radius and sampling rule (tests/test_post.py). With sparser snapshots they
differ by the time-sampling error of the mean."""
import math
import sys
import time

import numpy as np

from .probes import grid_nodes, probe_radius, shepard
from .runfolder import FLUID, PostError
from .surface import RingMean

# two times are the same instant within this fraction of the window's end (time_tolerance)
TIME_EPS = 1e-7


class MeanFields:
    """Time means on a probe grid: x (nx,), y (ny,) in m; u, v (m/s), p (Pa) and samples,
    each (ny, nx) with x fastest; window (t0, t1) in s (first and last sample), n_samples
    (sampling instants), source ('means.hdf' or 'snapshots'), kernel (a dict: name, weight,
    radius_m, radius_over_dx) and files (the input files read)."""

    def __init__(self, x, y, u, v, p, samples, window, n_samples, source, kernel, files):
        self.x, self.y = np.asarray(x, float), np.asarray(y, float)
        self.u, self.v, self.p = u, v, p
        self.samples = samples
        self.window = window
        self.n_samples = n_samples
        self.source = source
        self.kernel = kernel
        self.files = files
        self.ring = None  # snapshots: the body's W1 pressures of the same pass (wake.RingMean)

    @property
    def h(self):
        return float(self.x[1] - self.x[0]) if self.x.size > 1 else math.nan


def shepard_kernel(radius_over_dx, c):
    """The kernel's record; with zones radius_m is the finest level's (each zone's probes
    take their own spacing's, probes.probe_radius) and the weights are by volume."""
    k = {"name": "shepard", "weight": "zhang-wan (paper eq. 3)", "particles": "fluid",
         "radius_over_dx": radius_over_dx, "radius_m": radius_over_dx * c.dx / 2.0 ** c.levels}
    if c.levels > 0:
        k["weight"] += " times volume; radius per zone, the finest's given"
    return k


def from_means(run):
    """The MeanFields of the run's means.hdf (PostError when it has none)."""
    m = run.means()
    if m is None:
        raise PostError(f"{run.path('means.hdf')}: missing (no such file)")
    c = run.config
    return MeanFields(m.x, m.y, m.u, m.v, m.p, m.samples, (m.t_start, m.t_end), m.n_samples,
                      "means.hdf", shepard_kernel(c.means_radius_over_dx, c), [m.path])


def default_window(run):
    """The solver's own averaging window: means.hdf's when the run has one, else from
    means.start to the last snapshot (s)."""
    m = run.means()
    if m is not None and m.n_samples > 0:
        return m.t_start, m.t_end
    series = run.series()
    t1 = series[-1][0] if series else run.config.t_end
    return run.config.means_start, t1


def window_snapshots(run, window):
    """The (time_s, path) of the snapshots with t0 <= t <= t1 (to time_tolerance)."""
    series = run.series()
    if not series:
        raise PostError(f"{run.path('particles.hdf.series')}: missing (the run wrote no "
                        "snapshots: output.snapshot_interval = 0?)")
    t0, t1 = window
    tol = time_tolerance(run, window)
    use = [(t, p) for t, p in series if t0 - tol <= t <= t1 + tol]
    if not use:
        span = f"{series[0][0]:.6g} .. {series[-1][0]:.6g} s"
        raise PostError(f"{run.path('particles.hdf.series')}: no snapshot in the window "
                        f"{t0:.6g} .. {t1:.6g} s (the series spans {span})")
    return use


def time_tolerance(run, window):
    """Two times closer than this (s) are the same instant: TIME_EPS of the window's end or
    of D/U, far below a time step of any run of fewer than 1e6 steps."""
    scale = max(abs(window[0]), abs(window[1]))
    if run.config.u > 0:
        scale = max(scale, run.config.d_over_u)
    return TIME_EPS * max(scale, 1e-300)


class Progress:
    """Progress lines on stderr: at most one a second (and the last), or nothing."""

    def __init__(self, what, total, quiet=False, stream=None):
        self.what, self.total, self.quiet = what, total, quiet
        self.stream = stream or sys.stderr
        self.last = 0.0

    def __call__(self, k, note=""):
        if self.quiet:
            return
        now = time.monotonic()
        if k == self.total or k == 1 or now - self.last >= 1.0:
            self.last = now
            print(f"post: {self.what} {k}/{self.total}{note}", file=self.stream, flush=True)


def from_snapshots(run, window=None, grid_dx=None, radius_over_dx=None, extent=None,
                   quiet=False):
    """The MeanFields of the snapshots in window (s; default: default_window), probed on
    the run's means grid (config [means]) or on one of spacing grid_dx (m) over extent
    (x_min, x_max, y_min, y_max in m), with the Shepard radius radius_over_dx dx."""
    c = run.config
    window = window or default_window(run)
    h = grid_dx or c.means_dx
    rod = radius_over_dx or c.means_radius_over_dx
    if not h > 0 or not rod > 0:
        raise PostError(f"probe grid spacing {h:g} m and radius {rod:g} dx (allowed: > 0)")
    x_min, x_max, y_min, y_max = extent or (c.means_x_min, c.means_x_max, c.means_y_min,
                                            c.means_y_max)
    x = grid_nodes(x_min, x_max, h, c.dx)
    y = grid_nodes(y_min, y_max, h, c.dx)
    if x.size * y.size > 2e7:
        raise PostError(f"probe grid of {x.size} x {y.size} nodes is too large (allowed: at "
                        "most 2e7 nodes)")
    qx, qy = np.meshgrid(x, y)
    re = probe_radius(c, qx, qy, rod)  # one per probe: each zone's own spacing
    use = window_snapshots(run, window)
    su, sv, sp = (np.zeros(qx.shape) for _ in range(3))
    count = np.zeros(qx.shape, dtype=np.int64)
    files = []
    ring = RingMean(c) if c.body != "none" else None
    prog = Progress("snapshot", len(use), quiet)
    for k, (t, path) in enumerate(use, 1):
        s = run.snapshot(path)
        if ring is not None:
            ring.add(s)
        fl = s.type == FLUID
        vol = None
        if c.levels > 0:
            if s.size is None:
                raise PostError(f"{path}: no PointData/size, which a run with zones writes")
            vol = s.size[fl] ** 2
        (u, v, p), sw = shepard(s.points[fl, 0], s.points[fl, 1],
                                [s.velocity[fl, 0], s.velocity[fl, 1], s.pressure[fl]],
                                qx, qy, re, vol)
        ok = sw > 0
        su[ok] += u[ok]
        sv[ok] += v[ok]
        sp[ok] += p[ok]
        count += ok
        files.append(path)
        prog(k, f" (t = {t / c.d_over_u:.4g} D/U)" if c.u > 0 else f" (t = {t:.6g} s)")
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = [np.where(count > 0, a / np.maximum(count, 1), np.nan) for a in (su, sv, sp)]
    f = MeanFields(x, y, *mean, count, (use[0][0], use[-1][0]), len(use), "snapshots",
                   shepard_kernel(rod, c), files)
    f.ring = ring
    return f


def mean_fields(run, source="auto", window=None, grid_dx=None, radius_over_dx=None,
                quiet=False):
    """The MeanFields of the run: source 'means' (means.hdf), 'snapshots', or 'auto':
    means.hdf when the run has one and neither a window other than its own nor another
    grid or radius is asked for, the snapshots otherwise. Returns (fields, note), note a
    sentence saying why auto chose the snapshots, or ''."""
    m = run.means()
    if source == "means":
        if window is not None or grid_dx or radius_over_dx:
            raise PostError("--source means takes the solver's window, grid and radius: "
                            "--window, --grid-dx and --radius-over-dx need the snapshots")
        return from_means(run), ""
    if source == "auto" and m is not None and not grid_dx and not radius_over_dx:
        if window is None or _same_window(run, window, (m.t_start, m.t_end)):
            return from_means(run), ""
    if source == "auto" and m is None and not run.series():
        raise PostError(f"{run.path('means.hdf')}: missing, and no snapshots "
                        f"({run.path('particles.hdf.series')} missing): no field to average "
                        "(a committed result keeps only centreline.csv and "
                        "surface_pressure.csv: mpspost.centreline_csv, surface_from_means)")
    note = ""
    if source == "auto" and m is not None:
        note = ("the window, grid or radius asked for differs from means.hdf's, so the means "
                "are taken from the snapshots")
    return from_snapshots(run, window, grid_dx, radius_over_dx, quiet=quiet), note


def _same_window(run, a, b):
    tol = time_tolerance(run, b)
    return abs(a[0] - b[0]) <= tol and abs(a[1] - b[1]) <= tol
