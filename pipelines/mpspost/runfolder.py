"""runfolder.py - a run's output folder as the files it holds (docs/outputs.md), read and
checked: the resolved case (config.ini), the snapshot series (particles.hdf.series and the
VTKHDF files it names), the probe grid's time means (means.hdf), the body's time-mean
pressure (surface_pressure.csv) and the force record (forces.csv, or the forces.csv.gz of a
committed result).

Every defect of an input (missing, truncated, not the format the solver writes, a column or
array missing) raises PostError with one message that starts with the file's path; the
command line turns it into one line on stderr and exit code 2. Nothing here reads solver
internals: only what a run leaves in its folder."""
import configparser
import csv
import gzip
import io
import json
import math
import os

import h5py
import numpy as np


class PostError(Exception):
    """An input that cannot be used; str() is the one-line message, naming the file."""


# the solver's particle types (PointData/type, docs/outputs.md)
FLUID, WALL1, DUMMY = 0, 1, 2

CENTRELINE_HEADER = "x_m,x_over_d,u_mean_over_u,v_mean_over_u,p_mean_pa,samples"
SURFACE_HEADER = "id,x_m,y_m,face,arc_over_d,p_mean_pa,cp_mean,samples"
FORCES_HEADER = ("step,time_s,cd,cl,cd_pressure,cd_viscous,cl_pressure,cl_viscous,"
                 "fx_n_per_m,fy_n_per_m")


def _h5_open(path):
    """h5py.File(path) with the failure named: missing, truncated, or not HDF5 at all."""
    if not os.path.exists(path):
        raise PostError(f"{path}: missing (no such file)")
    try:
        return h5py.File(path, "r")
    except OSError as e:
        text = str(e)
        if "truncated" in text:
            raise PostError(f"{path}: truncated file ({_first_line(text)}): written only in "
                            "part (a run killed while copying, a partial transfer)") from None
        if "signature" in text or "not an hdf5" in text.lower():
            raise PostError(f"{path}: not an HDF5 file (the solver writes VTKHDF 1.0 in "
                            "HDF5)") from None
        raise PostError(f"{path}: cannot read: {_first_line(text)}") from None


def _first_line(text):
    return text.strip().splitlines()[0] if text.strip() else "no message"


def _vtkhdf_root(h, path, kind):
    """The /VTKHDF group of an h5py file, checked to be VTKHDF 1.0 of Type kind."""
    if "VTKHDF" not in h or not isinstance(h["VTKHDF"], h5py.Group):
        raise PostError(f"{path}: not a VTKHDF file (no /VTKHDF group)")
    g = h["VTKHDF"]
    t = g.attrs.get("Type")
    t = t.decode("ascii", "replace") if isinstance(t, bytes) else str(t)
    if t != kind:
        raise PostError(f"{path}: VTKHDF of Type '{t}', expected '{kind}' (an mpsflow "
                        f"{'snapshot' if kind == 'UnstructuredGrid' else 'means.hdf'})")
    v = g.attrs.get("Version")
    if v is None or len(v) != 2 or int(v[0]) != 1:
        raise PostError(f"{path}: VTKHDF Version {None if v is None else list(v)}, expected "
                        "[1, 0]")
    return g


def _dataset(g, name, path, shape=None, dtype_kind=None):
    """g[name][...] checked for existence, shape (None entries: any) and dtype kind."""
    if name not in g or not isinstance(g[name], h5py.Dataset):
        raise PostError(f"{path}: no dataset /VTKHDF/{name}")
    d = g[name]
    if shape is not None and (len(d.shape) != len(shape) or
                              any(s is not None and s != n for s, n in zip(shape, d.shape))):
        want = " x ".join("N" if s is None else str(s) for s in shape)
        raise PostError(f"{path}: /VTKHDF/{name} has shape {d.shape}, expected {want}")
    if dtype_kind is not None and d.dtype.kind not in dtype_kind:
        raise PostError(f"{path}: /VTKHDF/{name} has type {d.dtype}, expected "
                        f"{'real' if 'f' in dtype_kind else 'integer'} values")
    try:
        return d[...]
    except OSError as e:  # a dataset whose data lie past the end of a cut file
        raise PostError(f"{path}: /VTKHDF/{name}: cannot read ({_first_line(str(e))}): "
                        "truncated or damaged file") from None


class Snapshot:
    """One particle snapshot (docs/outputs.md): points (N x 2, m), velocity (N x 2, m/s),
    pressure (N, Pa), number_density (N), type (N, uint8: 0 fluid, 1 W1, 2 WD), id (N,
    int64), time (s), step; size (N, m: each particle's spacing) or None in a file written
    before the solver wrote it."""

    def __init__(self, path):
        self.path = path
        with _h5_open(path) as h:
            g = _vtkhdf_root(h, path, "UnstructuredGrid")
            pts = _dataset(g, "Points", path, (None, 3), "f")
            n = pts.shape[0]
            vel = _dataset(g, "PointData/velocity", path, (n, 3), "f")
            self.pressure = _dataset(g, "PointData/pressure", path, (n,), "f")
            self.number_density = _dataset(g, "PointData/number_density", path, (n,), "f")
            self.type = _dataset(g, "PointData/type", path, (n,), "iu")
            self.id = _dataset(g, "PointData/id", path, (n,), "iu")
            self.size = (_dataset(g, "PointData/size", path, (n,), "f")
                         if "PointData/size" in g else None)
            self.time = float(_dataset(g, "FieldData/TimeValue", path, (1,), "f")[0])
            self.step = int(_dataset(g, "FieldData/Step", path, (1,), "iu")[0])
        self.points = pts[:, :2]
        self.velocity = vel[:, :2]


class MeansFile:
    """means.hdf (docs/outputs.md): the probe grid x (nx,), y (ny,) in m and the time means
    u, v (m/s), p (Pa), samples as (ny, nx) arrays (x fastest, the first of the two identical
    z layers); the window t_start, t_end (s) and n_samples, samples_dropped."""

    def __init__(self, path):
        self.path = path
        with _h5_open(path) as h:
            g = _vtkhdf_root(h, path, "ImageData")
            for a in ("WholeExtent", "Origin", "Spacing", "t_start", "t_end", "n_samples"):
                if a not in g.attrs:
                    raise PostError(f"{path}: /VTKHDF has no attribute {a} (not a means.hdf "
                                    "written by mpsflow)")
            ext = [int(e) for e in g.attrs["WholeExtent"]]
            origin = [float(o) for o in g.attrs["Origin"]]
            spacing = [float(s) for s in g.attrs["Spacing"]]
            if len(ext) != 6 or ext[0] != 0 or ext[2] != 0 or len(origin) != 3 or \
                    len(spacing) != 3 or not spacing[0] > 0:
                raise PostError(f"{path}: /VTKHDF WholeExtent {ext}, Origin {origin}, "
                                f"Spacing {spacing}: not a probe grid")
            nx, ny, nz = ext[1] + 1, ext[3] + 1, ext[5] - ext[4] + 1
            fields = {}
            for name in ("u_mean", "v_mean", "p_mean", "samples"):
                d = _dataset(g, "PointData/" + name, path, (nz, ny, nx),
                             "iu" if name == "samples" else "f")
                fields[name] = d[0]
            self.t_start = float(g.attrs["t_start"][0])
            self.t_end = float(g.attrs["t_end"][0])
            self.n_samples = int(g.attrs["n_samples"][0])
            self.samples_dropped = int(g.attrs.get("samples_dropped", [0])[0])
        self.x0, self.y0, self.h = origin[0], origin[1], spacing[0]
        self.x = self.x0 + np.arange(nx) * self.h
        self.y = self.y0 + np.arange(ny) * self.h
        self.u, self.v, self.p = fields["u_mean"], fields["v_mean"], fields["p_mean"]
        self.samples = fields["samples"].astype(np.int64)


class Config:
    """The resolved case of a run (config.ini, written by every run at its start). The
    quantities the post-processing needs, in SI: d (m, D), dx (m), u (m/s, U), rho, p_out
    (Pa), centre_x, centre_y (m), body ('none' or 'square'), body_half (m, half the side of
    the body's W1 ring: D/2, or D/2 - dx/2 with geometry.body_surface = half_out), the probe
    grid (means_x_min .. means_y_max, means_dx in m, means_radius_over_dx, means_start in s,
    means_every in steps), dt (s, 0: from the CFL), t_end (s), and the zones: levels
    (resolution.levels, 0 for a uniform case) and zones (one (x0, x1, y0, y1) in m per level
    above the coarsest, as the case gives them, before the solver's outward snap)."""

    def __init__(self, path):
        self.path = path
        if not os.path.exists(path):
            raise PostError(f"{path}: missing (no such file; every run writes its resolved "
                            "case there)")
        p = configparser.ConfigParser(inline_comment_prefixes=(";",),
                                      comment_prefixes=(";", "#"), strict=False,
                                      interpolation=None)
        try:
            with open(path, encoding="utf-8") as f:
                p.read_file(f)
        except (configparser.Error, UnicodeDecodeError) as e:
            raise PostError(f"{path}: not a resolved mpsflow case ({_first_line(str(e))})") \
                from None
        self._p = p
        self.d = self._real("geometry", "d")
        self.d_over_dx = self._real("geometry", "d_over_dx")
        self.dx = self.d / self.d_over_dx
        self.length = self._real("geometry", "length")
        self.height = self._real("geometry", "height")
        self.centre_x = self._real("geometry", "centre_x")
        self.centre_y = self._real("geometry", "centre_y")
        self.body = self._word("geometry", "body", "none")
        self.body_surface = self._word("geometry", "body_surface", "w1")
        self.x_boundary = self._word("geometry", "x_boundary", "inflow_outflow")
        self.u = self._real("flow", "u")
        self.rho = self._real("flow", "rho")
        self.p_out = self._real("mps", "p_out", 0.0)
        self.means_start = self._real("means", "start")
        self.means_dx = self._real("means", "grid_dx")
        self.means_x_min = self._real("means", "x_min")
        self.means_x_max = self._real("means", "x_max")
        self.means_y_min = self._real("means", "y_min")
        self.means_y_max = self._real("means", "y_max")
        self.means_radius_over_dx = self._real("means", "radius_over_dx")
        self.means_every = int(self._real("means", "every"))
        self.dt = self._real("time", "dt", 0.0)
        self.t_end = self._real("time", "t_end")
        self.name = self._p.get("case", "name", fallback="")
        self.levels = int(self._real("resolution", "levels", 0.0))
        self.zones = [tuple((self.centre_x if e < 2 else self.centre_y) +
                            self._real("resolution", f"zone{k + 1}_{a}_over_d") * self.d
                            for e, a in enumerate(("x0", "x1", "y0", "y1")))
                      for k in range(self.levels)]
        if not (self.d > 0 and self.d_over_dx > 0):
            raise PostError(f"{path}: geometry.d = {self.d:g}, d_over_dx = {self.d_over_dx:g} "
                            "(allowed: > 0)")
        self.body_half = 0.5 * self.d - (0.5 * self.dx if self.body_surface == "half_out"
                                         else 0.0)

    def _real(self, section, key, default=None):
        v = self._p.get(section, key, fallback=None)
        if v is None:
            if default is not None:
                return default
            raise PostError(f"{self.path}: no key {section}.{key} (not a resolved mpsflow case: "
                            "every run writes all keys)")
        try:
            return float(v)
        except ValueError:
            raise PostError(f"{self.path}: key {section}.{key} = '{v}' is not a number") \
                from None

    def _word(self, section, key, default):
        return self._p.get(section, key, fallback=default).strip()

    @property
    def d_over_u(self):
        """The time unit D/U in s (NaN without a flow)."""
        return self.d / self.u if self.u > 0 else math.nan

    @property
    def q(self):
        """The dynamic pressure 0.5 rho U^2 (Pa)."""
        return 0.5 * self.rho * self.u * self.u


class Run:
    """A run's output folder. `config` (Config) is read at once; the other files on demand:
    series() the snapshot list [(time_s, path)], snapshot(path), means() (MeansFile or
    None), surface() (the rows of surface_pressure.csv), forces() (the force record),
    forces_path()."""

    def __init__(self, folder):
        if not os.path.isdir(folder):
            raise PostError(f"{folder}: missing (no such run folder)")
        self.folder = folder
        self.config = Config(self.path("config.ini"))
        self._series = None
        self._means = False

    def path(self, name):
        return os.path.join(self.folder, name)

    def has(self, name):
        return os.path.exists(self.path(name))

    def series(self):
        """[(time_s, path)] of particles.hdf.series in time order ([] without the file)."""
        if self._series is not None:
            return self._series
        path = self.path("particles.hdf.series")
        if not os.path.exists(path):
            self._series = []
            return self._series
        try:
            with open(path, encoding="utf-8") as f:
                doc = json.load(f)
        except (ValueError, UnicodeDecodeError) as e:
            raise PostError(f"{path}: not a ParaView file series (JSON: {_first_line(str(e))}; "
                            "truncated?)") from None
        files = doc.get("files") if isinstance(doc, dict) else None
        if not isinstance(files, list):
            raise PostError(f"{path}: not a ParaView file series (no \"files\" list)")
        out = []
        for k, e in enumerate(files):
            if not isinstance(e, dict) or not isinstance(e.get("name"), str) or \
                    not isinstance(e.get("time"), (int, float)):
                raise PostError(f"{path}: files[{k}] is not {{\"name\": ..., \"time\": ...}}")
            out.append((float(e["time"]), os.path.join(self.folder, e["name"])))
        out.sort(key=lambda t: t[0])
        self._series = out
        return out

    def snapshot(self, path):
        return Snapshot(path)

    def means(self):
        """The MeansFile, or None when the run has no means.hdf."""
        if self._means is False:
            self._means = MeansFile(self.path("means.hdf")) if self.has("means.hdf") else None
        return self._means

    def surface(self):
        """surface_pressure.csv as arrays: id, x, y (m), face (letters), arc_over_d,
        p_mean (Pa), samples; None when the run has none."""
        path = self.path("surface_pressure.csv")
        if not os.path.exists(path):
            return None
        rows = []
        for lineno, f in _csv_rows(path, SURFACE_HEADER):
            try:
                rows.append((int(f[0]), float(f[1]), float(f[2]), f[3], float(f[4]),
                             float(f[5]), int(f[7])))
            except ValueError:
                raise PostError(f"{path}:{lineno}: expected numbers in the columns of "
                                f"'{SURFACE_HEADER}'") from None
            if f[3] not in ("A", "B", "C", "D"):
                raise PostError(f"{path}:{lineno}: face '{f[3]}' (allowed: A, B, C, D)")
        cols = list(zip(*rows)) if rows else [[]] * 7
        return {"id": np.array(cols[0], dtype=np.int64), "x": np.array(cols[1], float),
                "y": np.array(cols[2], float), "face": np.array(cols[3], dtype="U1"),
                "arc_over_d": np.array(cols[4], float), "p_mean": np.array(cols[5], float),
                "samples": np.array(cols[6], dtype=np.int64)}

    def centreline_csv(self):
        """The solver's centreline.csv as arrays x_m, x_over_d, u_over_u, v_over_u, p_pa,
        samples; None when the run has none."""
        path = self.path("centreline.csv")
        if not os.path.exists(path):
            return None
        rows = []
        for lineno, f in _csv_rows(path, CENTRELINE_HEADER):
            try:
                rows.append([float(v) for v in f])
            except ValueError:
                raise PostError(f"{path}:{lineno}: expected numbers in the columns of "
                                f"'{CENTRELINE_HEADER}'") from None
        a = np.array(rows, float).reshape(-1, 6)
        return {"x_m": a[:, 0], "x_over_d": a[:, 1], "u_over_u": a[:, 2], "v_over_u": a[:, 3],
                "p_pa": a[:, 4], "samples": a[:, 5].astype(np.int64)}

    def forces(self):
        """The force record (forces.csv or forces.csv.gz) as arrays step, time_s, cd, cl,
        cd_pressure, cd_viscous, cl_pressure, cl_viscous (the columns of FORCES_HEADER but the
        forces per metre), and path. As `mpsflow summarize` reads it (docs/statistics.md): a cut
        last line is dropped, and a row whose step is not after the previous row's (a restart
        that appended over rows already written) replaces the rows from that step on. PostError
        when the run has none or a row is malformed."""
        path = self.forces_path()
        if path is None:
            raise PostError(f"{self.path('forces.csv')}: missing (no such file, nor "
                            "forces.csv.gz; a run with a body writes it)")
        steps, rows = [], []
        for lineno, f in _csv_rows(path, FORCES_HEADER):
            try:
                step, vals = int(f[0]), [float(v) for v in f[1:8]]
            except ValueError:
                raise PostError(f"{path}:{lineno}: expected numbers in the columns of "
                                f"'{FORCES_HEADER}'") from None
            if not all(math.isfinite(v) for v in vals):
                raise PostError(f"{path}:{lineno}: a value is not finite")
            if steps and step <= steps[-1]:  # the last continuation wins
                k = int(np.searchsorted(np.array(steps), step))
                del steps[k:], rows[k:]
            steps.append(step)
            rows.append(vals)
        if not rows:
            raise PostError(f"{path}: no rows after the header (a run killed before its first "
                            "step?)")
        a = np.array(rows, float)
        out = {"path": path, "step": np.array(steps, dtype=np.int64)}
        for k, name in enumerate(("time_s", "cd", "cl", "cd_pressure", "cd_viscous",
                                  "cl_pressure", "cl_viscous")):
            out[name] = a[:, k]
        return out

    def forces_path(self):
        """forces.csv, or forces.csv.gz (committed results), or None; its header checked."""
        for name in ("forces.csv", "forces.csv.gz"):
            path = self.path(name)
            if os.path.exists(path):
                for _ in _csv_rows(path, FORCES_HEADER, first_only=True):
                    break
                return path
        return None


def _open_text(path):
    if path.endswith(".gz"):
        return io.TextIOWrapper(gzip.open(path, "rb"), encoding="utf-8")
    return open(path, encoding="utf-8")


def _csv_rows(path, header, first_only=False):
    """Yield (line number, fields) of a '#'-commented CSV whose header is `header` (as the
    solver's readers take them: solver/analysis/wake.c). A row with another field count is a
    defect (the solver writes whole files atomically), except a cut last line of forces.csv,
    which a killed run leaves and the solver's reader skips with a note."""
    n = len(header.split(","))
    if first_only:  # the header alone, without reading a long record
        try:
            with _open_text(path) as f:
                for k, line in enumerate(f, 1):
                    line = line.rstrip("\r\n")
                    if not line or line.startswith("#"):
                        continue
                    if line != header:
                        raise PostError(f"{path}:{k}: header is not '{header}' (not the file "
                                        "the solver writes)")
                    yield k, None
                    return
        except (OSError, EOFError, UnicodeDecodeError) as e:
            raise PostError(f"{path}: cannot read ({_first_line(str(e))}): truncated or not "
                            "text") from None
        raise PostError(f"{path}: no header line '{header}' (empty or not the file the solver "
                        "writes)")
    try:
        with _open_text(path) as f:
            text = f.read()
    except (OSError, EOFError, UnicodeDecodeError) as e:
        raise PostError(f"{path}: cannot read ({_first_line(str(e))}): truncated or not "
                        "text") from None
    seen = False
    lines = text.split("\n")
    last = len(lines) - 1
    while last >= 0 and lines[last].strip() == "":
        last -= 1
    # the solver ends every line with a newline: a last line without one was cut short
    cut = bool(text) and not text.endswith("\n")
    for k, line in enumerate(lines[:last + 1]):
        line = line.rstrip("\r")
        if not line or line.startswith("#"):
            continue
        if not seen:
            if line != header:
                raise PostError(f"{path}:{k + 1}: header is not '{header}' (not the file the "
                                "solver writes)")
            seen = True
            continue
        f = next(csv.reader([line]))
        if k == last and cut and header == FORCES_HEADER:
            continue
        if len(f) != n or (k == last and cut):
            raise PostError(f"{path}:{k + 1}: expected {n} comma-separated fields and a "
                            f"newline, found {len(f)}{' without one' if cut else ''} "
                            "(truncated?)")
        yield k + 1, f
    if not seen:
        raise PostError(f"{path}: no header line '{header}' (empty or not the file the solver "
                        "writes)")
