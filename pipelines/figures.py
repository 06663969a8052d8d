#!/usr/bin/python3
"""figures.py - the paper's figures (Lan et al. 2022, Figs 3-20) and its Table 1 from mpsflow
runs, numbered as the paper numbers them, each with the data it plots as CSV beside its image,
and a report (README.md) saying how each compares with the paper's (docs/figures.md).

usage: pipelines/figures.py [RUN...] [--out DIR] [--runs DIR] [--coarse paper|short]
                            [--no-runs] [--coarse-run ROLE] [--pathline-ids ID,ID]
                            [--mpsflow BIN] [--list] [--quiet]

Given RUNs, each takes the figures of its Reynolds number (a run without a body: the channel);
given none, the committed results (results/square-re*/d25, results/extracts/) and, for what
they lack, coarse runs the command starts into --runs (default runs/), reused or resumed when
present, their figures labelled "coarse". Line plots with matplotlib (Agg); the field figures
(velocity fields, vorticity, streamlines) are the state files' views rendered by pvbatch
(pipelines/render.py under xvfb-run), one image per panel tiled by matplotlib; without pvbatch
and xvfb-run, or with MPSFLOW_FIGURES_FIELDS=0, they are listed as not drawn.
Exit codes: 0 done (figures whose inputs are absent are listed as not drawn); 2 an input
missing, truncated or foreign (one line naming the file), or a bad option; 1 an output that
cannot be written or a coarse run that failed; 4 interrupted (SIGINT: a coarse run resumes
from its checkpoint on the next call)."""
import argparse
import configparser
import csv
import gzip
import io
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(ROOT, "bench"))
import numpy as np  # noqa: E402

import mpspost  # noqa: E402
from mpspost import PostError  # noqa: E402
from mpspost import instants  # noqa: E402
from mpspost.spectrum import welch  # noqa: E402

COMMAND = "pipelines/figures.py"
RESULTS = os.path.join(ROOT, "results")
EXTRACTS = os.path.join(RESULTS, "extracts")
OPENFOAM = os.path.join(RESULTS, "openfoam")
REPORT = os.path.join(ROOT, "docs", "report")

ROLES = ("channel", "re40", "re200", "re1000")
RE_OF = {"re40": 40, "re200": 200, "re1000": 1000}
ROLE_TEXT = {"channel": "the channel (no body)", "re40": "Re = 40", "re200": "Re = 200",
             "re1000": "Re = 1000"}
# the lift spectra are drawn up to this f D/U (five times the largest St of the three)
F_MAX = 1.0
# a force history is drawn in at most this many time bins (min, max, mean of each): the bin
# mean is a moving average that passes the shedding (20 bins a period or more at 250 D/U and
# St 0.13) and averages the particle noise, the min-max band shows the noise
HISTORY_BINS = 600
# the paper's phases of one shedding period (Figs 16-17) and its two instants (Fig 15)
PHASES = (0.0, 0.2, 0.4, 0.6, 0.8)
FIG15_PHASES = (0.0, 0.5)


class Missing(Exception):
    """A figure's input is absent: the figure is listed as not drawn, with this reason."""


class FigureError(Exception):
    """A failure that stops the command: str() is the message, code the exit code."""

    def __init__(self, message, code):
        super().__init__(message)
        self.code = code


# ---- coarse runs ----------------------------------------------------------------------------
# Each is a case file, the keys that make it (compared with a folder's config.ini before it is
# reused), and its legs: (t_end in s, output.snapshot_interval in s). A later leg restarts
# from the previous one's checkpoint with a shorter snapshot interval: the closely spaced
# snapshots that the pathlines (Fig 18) and the shedding phases (Figs 15-17) need, over the
# last part of the run only (docs/figures.md gives the sizes).
SHORT_BODY = ["geometry.length=1.6", "geometry.height=0.8", "geometry.centre_x=0.5",
              "geometry.centre_y=0.4", "geometry.d_over_dx=8", "time.cfl=0.2"]
COARSE = {
    # the paper's 25D x 12D channel at D/dx = 10 (D/U = 250 s for the channel and Re = 40,
    # 50 s for Re = 200)
    "paper": {
        "channel": {"name": "channel-d10", "case": "channel-d10.ini",
                    "sets": ["time.cfl=0.2", "means.start=2500"],
                    "legs": [(5000, 2500)], "what": "20 D/U, means over 10-20 D/U"},
        "re40": {"name": "square-re40-d10", "case": "square-re40-d10.ini",
                 "sets": ["time.cfl=0.2", "means.start=10000"],
                 "legs": [(15000, 2500)], "what": "60 D/U, means over 40-60 D/U"},
        # the README's main command (scripts/main.sh): 180 D/U, the averaging rule's 20
        # periods of an irregular wake after the start; snapshots every 0.5 D/U over the last
        # 10 D/U
        "re200": {"name": "square-re200-d10", "case": "square-re200-d10.ini",
                  "sets": ["time.cfl=0.2", "means.start=1500"],
                  "legs": [(8500, 500), (9000, 25)],
                  "what": "180 D/U, means from 30 D/U, snapshots every 0.5 D/U over 170-180 "
                          "D/U"},
    },
    # tests: the 16D x 8D channel of tests/cli_tests.sh at D/dx = 8, a few D/U
    "short": {
        "channel": {"name": "channel-short", "case": "channel-d10.ini",
                    "sets": [s for s in SHORT_BODY if "centre" not in s] +
                    ["means.start=500", "flow.ramp_time=125"],
                    "legs": [(1000, 250)], "what": "4 D/U, means over 2-4 D/U"},
        "re40": {"name": "square-re40-short", "case": "square-re40-d10.ini",
                 "sets": SHORT_BODY + ["means.start=2000"],
                 "legs": [(3000, 1000)], "what": "12 D/U, means over 8-12 D/U"},
        "re200": {"name": "square-re200-short", "case": "square-re200-d10.ini",
                  "sets": SHORT_BODY + ["means.start=750"],
                  "legs": [(1250, 250), (2000, 25)],
                  "what": "40 D/U, snapshots every 0.5 D/U over 25-40 D/U"},
    },
}


def _ini(path):
    p = configparser.ConfigParser(inline_comment_prefixes=(";",), comment_prefixes=(";", "#"),
                                  strict=False, interpolation=None)
    with open(path, encoding="utf-8") as f:
        p.read_file(f)
    return p


def _same_value(a, b):
    try:
        x, y = float(a), float(b)
        return abs(x - y) <= 1e-9 * max(abs(x), abs(y), 1e-300)
    except ValueError:
        return a.strip() == b.strip()


class Coarse:
    """One coarse run of a preset: make, resume or reuse the folder, printing each command."""

    def __init__(self, role, spec, runs_dir, mpsflow, say, quiet):
        self.role, self.spec = role, spec
        self.folder = os.path.join(runs_dir, spec["name"])
        self.mpsflow, self.say, self.quiet = mpsflow, say, quiet

    def _check_foreign(self):
        """FigureError (exit 2) when the folder holds a run with other settings."""
        cfg = os.path.join(self.folder, "config.ini")
        if not os.path.exists(cfg):
            return
        try:
            p = _ini(cfg)
        except (configparser.Error, UnicodeDecodeError) as e:
            raise FigureError(f"{cfg}: not a resolved mpsflow case ({e})", 2) from None
        name = p.get("case", "name", fallback="")
        if name != self.spec["case"][:-4]:
            raise FigureError(f"{self.folder}: holds a run of case '{name}', not the figures' "
                              f"coarse {self.spec['case']}: move it away or give --runs DIR", 2)
        for kv in self.spec["sets"]:
            key, want = kv.split("=", 1)
            sec, k = key.split(".", 1)
            have = p.get(sec, k, fallback=None)
            if have is None or not _same_value(have, want):
                raise FigureError(f"{self.folder}: a run with other settings ({key} = {have} "
                                  f"in its config.ini, the figures' coarse run has {want}): "
                                  "move it away or give --runs DIR", 2)

    def _reached(self):
        """(time reached in s, completed) from the folder's summary.json; (None, False)."""
        path = os.path.join(self.folder, "summary.json")
        if not os.path.exists(path):
            return None, False
        try:
            with open(path, encoding="utf-8") as f:
                s = json.load(f)
            return float(s["t_end_s"]), s.get("exit_code") == 0
        except (ValueError, KeyError, TypeError):
            return None, False

    def ensure(self):
        """The run folder, complete: made now, resumed from its checkpoint, or reused."""
        self._check_foreign()
        legs = self.spec["legs"]
        reached, ok = self._reached()
        if reached is not None and ok and reached >= legs[-1][0] * (1 - 1e-9):
            self.say(f"figures: reusing the coarse run {rel(self.folder)} ({self.spec['what']})")
            return self.folder
        ckpt = os.path.join(self.folder, "checkpoint.bin")
        for t_end, snap in legs:
            if reached is not None and reached >= t_end * (1 - 1e-9) and ok:
                continue
            sets = self.spec["sets"] + [f"time.t_end={t_end:g}",
                                        f"output.snapshot_interval={snap:g}"]
            cmd = [self.mpsflow, "run", os.path.join(ROOT, "cases", self.spec["case"])]
            for s in sets:
                cmd += ["--set", s]
            if os.path.exists(ckpt):
                cmd += ["--restart", ckpt]
            else:
                cmd += ["--out", self.folder]
            if self.quiet:
                cmd.append("--quiet")
            self.say("figures: coarse run (" + self.spec["what"] + "): " +
                     " ".join(os.path.relpath(c, os.getcwd()) if os.path.isabs(c) else c
                              for c in cmd))
            r = subprocess.run(cmd, stdout=sys.stderr if not self.quiet else
                               subprocess.DEVNULL)
            if r.returncode != 0:
                raise FigureError(f"{self.folder}: the coarse run stopped with exit code "
                                  f"{r.returncode} ({' '.join(cmd)})", 2 if r.returncode == 2
                                  else 1)
            reached, ok = t_end, True
        return self.folder


# ---- the runs behind the figures ------------------------------------------------------------

class Source:
    """One folder a figure reads: a run given, a committed result or extract, or a coarse run
    made by the command (kind 'run', 'committed', 'extract', 'coarse')."""

    def __init__(self, folder, kind):
        self.run = mpspost.open_run(folder)
        self.folder, self.kind = folder, kind
        self._summary = self._stats = None

    @property
    def coarse(self):
        return self.kind == "coarse"

    @property
    def label(self):
        c = self.run.config
        s = f"mpsflow D/dx = {c.d_over_dx:g}"
        # the paper's channel is 25D x 12D with the body's centre 7D from the inlet
        shape = (c.length / c.d, c.height / c.d, c.centre_x / c.d)
        if any(abs(a - b) > 1e-9 for a, b in zip(shape, (25.0, 12.0, 7.0))):
            s += f", a {shape[0]:g}D x {shape[1]:g}D channel"
        return s

    @property
    def paper_domain(self):
        """Whether the run's channel is the paper's (and the mesh reference's): 25D x 12D, the
        body's centre 7D from the inlet and 6D from the wall."""
        c = self.run.config
        shape = (c.length / c.d, c.height / c.d, c.centre_x / c.d, c.centre_y / c.d)
        return all(abs(a - b) < 1e-9 for a, b in zip(shape, (25.0, 12.0, 7.0, 6.0)))

    def rel(self, path=None):
        p = path or self.folder
        r = os.path.relpath(p, ROOT)
        return r if not r.startswith("..") else p

    def has(self, need):
        r = self.run
        if need == "forces":
            return r.forces_path() is not None
        if need == "centreline":
            return r.has("centreline.csv") or r.has("means.hdf")
        if need == "surface":
            return r.has("surface_pressure.csv") and self.has("centreline")
        if need == "profiles":
            return r.has("means.hdf") or bool(r.series())
        if need == "snapshots":
            return bool(r.series())
        if need == "phases":  # snapshots of one shedding period (Figs 15-17)
            if not r.series():
                return False
            if r.has("extract.json"):
                with open(r.path("extract.json"), encoding="utf-8") as f:
                    return bool((json.load(f) or {}).get("phases"))
            try:
                instants.dense_block(r)
            except PostError:
                return False
            return self.summary().get("regime") == "shedding"
        if need == "pathlines":
            if r.has("tracks.csv"):
                return True
            try:
                instants.dense_block(r)
                return True
            except PostError:
                return False
        raise ValueError(need)

    def summary(self):
        """summary.json's force statistics, or summarize's (force_statistics) when the run's
        summary has none (an interrupted run); a dict with 'error' when there are none."""
        if self._stats is None:
            s = {}
            path = self.run.path("summary.json")
            if os.path.exists(path):
                try:
                    with open(path, encoding="utf-8") as f:
                        s = json.load(f)
                except ValueError as e:
                    raise PostError(f"{path}: not JSON ({e}): truncated?") from None
                if not isinstance(s, dict):
                    raise PostError(f"{path}: not a JSON object")
            if s.get("regime") is None:
                if self.run.forces_path() is None:
                    s = dict(s, error="no force record")
                else:
                    f = mpspost.force_statistics(self.run)
                    s = dict(s, **{k: v for k, v in f.items() if k != "spectrum"})
            self._stats = s
        return self._stats


class Sources:
    """For each role, the folders that can feed its figures, in order: the RUNs given; or the
    committed result (D/dx = 25), its extract, then a coarse run made on demand."""

    def __init__(self, runs, coarse_preset, runs_dir, allow_runs, mpsflow, say, quiet,
                 given_kind="run"):
        self.say = say
        self.given = bool(runs)
        self.coarse_roles = set(COARSE[coarse_preset])
        self.cands = {r: [] for r in ROLES}
        self.cache = {}
        self.used_coarse = {}
        if runs:
            for folder in runs:
                src = Source(folder, given_kind)
                role = role_of(src)
                if self.cands[role]:
                    raise FigureError(f"{folder}: a second run for {ROLE_TEXT[role]} (the first: "
                                      f"{self.cands[role][0][1]}); give one run per Reynolds "
                                      "number", 2)
                self.cands[role].append((given_kind, folder, None))
                self.cache[folder] = src
            return
        for role in ROLES:
            if role != "channel":
                d = os.path.join(RESULTS, f"square-{role}", "d25")
                if os.path.isdir(d):
                    self.cands[role].append(("committed", d, None))
                e = os.path.join(EXTRACTS, f"square-{role}-d25")
            else:
                e = os.path.join(EXTRACTS, "channel-d25")
            if os.path.isdir(e):
                self.cands[role].append(("extract", e, None))
            spec = COARSE[coarse_preset].get(role)
            if spec and allow_runs:
                self.cands[role].append(("coarse", os.path.join(runs_dir, spec["name"]),
                                         Coarse(role, spec, runs_dir, mpsflow, say, quiet)))

    def provide(self, role, need):
        """The first Source of the role that has `need` (making a coarse run if it comes to
        that); Missing when none can."""
        tried = []
        for kind, folder, maker in self.cands[role]:
            if maker is not None:
                folder = maker.ensure()
                self.used_coarse[role] = maker
            if folder not in self.cache:
                self.cache[folder] = Source(folder, kind)
            src = self.cache[folder]
            if src.has(need):
                return src
            tried.append(src.rel())
        if self.given:
            if not self.cands[role]:
                raise Missing(f"no run for {ROLE_TEXT[role]} among the RUNs")
            raise Missing(f"{tried[0]} has no {NEED_TEXT[need]}")
        raise Missing(f"no {NEED_TEXT[need]} for {ROLE_TEXT[role]} in "
                      f"{', '.join(tried) or 'the committed results'}"
                      + ("" if tried and any(k == "coarse" for k, _, _ in self.cands[role])
                         else f" (the command makes no coarse {ROLE_TEXT[role]} run)"
                         if role not in self.coarse_roles else " (coarse runs off: --no-runs)"))


NEED_TEXT = {"forces": "force record (forces.csv)",
             "centreline": "centreline (centreline.csv or means.hdf)",
             "surface": "surface pressure (surface_pressure.csv with centreline.csv)",
             "profiles": "mean field (means.hdf or snapshots)",
             "pathlines": "pathlines (tracks.csv, or a block of closely spaced snapshots)",
             "snapshots": "particle snapshots (particles.hdf.series)",
             "phases": "snapshots over a shedding period (a block of closely spaced snapshots "
                       "of a shedding run, or an extract's phases)"}


def role_of(src):
    """The role of a run from its resolved case: no body, the channel; else its Reynolds
    number U D / nu, one of the paper's 40, 200, 1000 (FigureError otherwise)."""
    c = src.run.config
    if c.body == "none":
        return "channel"
    try:
        nu = float(_ini(c.path).get("flow", "nu"))
    except (configparser.Error, ValueError, TypeError):
        raise PostError(f"{c.path}: no number flow.nu (not a resolved mpsflow case)") from None
    re_ = c.u * c.d / nu if nu > 0 else math.nan
    for role, want in RE_OF.items():
        if abs(re_ - want) <= 1e-6 * want:
            return role
    raise FigureError(f"{c.path}: Re = U D / nu = {re_:.6g}: the paper's figures are at "
                      "Re = 40, 200 and 1000 and of the channel without a body", 2)


# ---- reading the references -----------------------------------------------------------------

def read_table(path, columns):
    """A CSV with a header line (and '#' comments) as {column: float array}, the columns
    asked for checked; PostError naming the file and line otherwise."""
    if not os.path.exists(path):
        raise PostError(f"{path}: missing (no such file)")
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except (OSError, UnicodeDecodeError) as e:
        raise PostError(f"{path}: cannot read ({e})") from None
    lines = [(k + 1, ln) for k, ln in enumerate(text.split("\n"))
             if ln.strip() and not ln.startswith("#")]
    if not lines:
        raise PostError(f"{path}: empty (no header line)")
    header = lines[0][1].strip().split(",")
    for c in columns:
        if c not in header:
            raise PostError(f"{path}:{lines[0][0]}: no column '{c}' (columns: "
                            f"{', '.join(header)})")
    if text and not text.endswith("\n"):
        raise PostError(f"{path}:{lines[-1][0]}: last line without a newline (truncated?)")
    rows = []
    for k, ln in lines[1:]:
        f = ln.strip().split(",")
        if len(f) != len(header):
            raise PostError(f"{path}:{k}: {len(f)} fields, the header has {len(header)} "
                            "(truncated?)")
        try:
            rows.append([float(v) if v not in ("", "nan") else math.nan for v in f])
        except ValueError:
            raise PostError(f"{path}:{k}: not a number in '{ln.strip()[:60]}'") from None
    a = np.array(rows, float).reshape(-1, len(header))
    return {c: a[:, header.index(c)] for c in header}


class Mesh:
    """The converged mesh reference (results/openfoam, bench/openfoam/README.md) where it
    exists: converged.json's values, the finest mesh's centreline and profiles."""

    def __init__(self, folder=OPENFOAM):
        self.folder = folder
        self.path = os.path.join(folder, "converged.json")
        self.data = None
        if os.path.exists(self.path):
            try:
                with open(self.path, encoding="utf-8") as f:
                    self.data = json.load(f)
            except ValueError as e:
                raise PostError(f"{self.path}: not JSON ({e}): truncated?") from None
            if not isinstance(self.data, dict):
                raise PostError(f"{self.path}: not a JSON object")

    def value(self, re_, key):
        b = (self.data or {}).get(f"re{re_}")
        v = b.get(key) if isinstance(b, dict) else None
        return float(v) if isinstance(v, (int, float)) else None

    @property
    def finest(self):
        meshes = (self.data or {}).get("meshes") or ["34"]
        return max(int(m) for m in meshes)

    def line(self, name, re_):
        """(path, table) of centreline-reRE.csv / profiles-reRE.csv, or (path, None)."""
        path = os.path.join(self.folder, f"{name}-re{re_}.csv")
        if not os.path.exists(path) or self.data is None:
            return path, None
        col = f"u_over_u_n{self.finest}"
        need = ["x_over_d", col] + (["y_over_d"] if name == "profiles" else [])
        t = read_table(path, need)
        t["u"] = t[col]
        return path, t


# ---- drawing --------------------------------------------------------------------------------

def plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as p
    p.rcParams.update({"font.size": 9, "axes.titlesize": 9, "legend.fontsize": 7.5,
                       "figure.dpi": 100, "savefig.dpi": 100})
    return p


def save(fig, out, name):
    """fig as out/name.png at a fixed size (no cropping, so the axes' pixel boxes in
    figures.json are those of the image); returns the path and, per visible axes, its box
    and its legend's, [x0, y0, x1, y1] in pixels from the image's top-left corner."""
    p = plt()
    path = os.path.join(out, name + ".png")
    fig.canvas.draw()
    h = fig.bbox.height
    boxes = []
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        b = ax.get_window_extent()
        e = {"axes": [round(b.x0), round(h - b.y1), round(b.x1), round(h - b.y0)]}
        leg = ax.get_legend()
        if leg is not None:
            lb = leg.get_window_extent()
            e["legend"] = [math.floor(lb.x0), math.floor(h - lb.y1), math.ceil(lb.x1),
                           math.ceil(h - lb.y0)]
        boxes.append(e)
    tmp = path + ".tmp.png"
    fig.savefig(tmp)
    p.close(fig)
    os.replace(tmp, path)
    return path, boxes


def fmt(v):
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, str):
        return v
    return "nan" if not math.isfinite(v) else f"{float(v):.10g}"


# A figure's CSV above this size is written gzipped (NAME.csv.gz, no time stamp in the
# header, so the same data give the same bytes): the D/dx = 25 field figures' data run to
# 7 MB as text, and the report is committed.
CSV_GZIP_BYTES = 5_000_000


def write_csv(out, name, comment, header, rows, digits=10):
    buf = io.StringIO()
    buf.write("# " + comment.replace("\n", " ") + "\n")
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for r in rows:
        w.writerow([fmt(v) if digits == 10 or not isinstance(v, float)
                    else ("nan" if not math.isfinite(v) else f"{v:.{digits}g}")
                    for v in r])
    data = buf.getvalue().encode("utf-8")
    path = os.path.join(out, name + ".csv")
    for stale in (path, path + ".gz"):
        if os.path.exists(stale):
            os.remove(stale)
    if len(data) > CSV_GZIP_BYTES:
        path += ".gz"
        data = gzip.compress(data, mtime=0)
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(data)
    os.replace(tmp, path)
    return path


def title(fig_no, text, srcs):
    coarse = any(s.coarse for s in srcs)
    return f"Fig {fig_no}: {text}" + (" (coarse)" if coarse else "")


def num(v, spec=".4g"):
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else \
        format(v, spec)


def pct(x, ref):
    if x is None or ref is None or not ref:
        return "-"
    return f"{100 * (x - ref) / ref:+.1f} %"


def body_square(ax, xc=0.0, yc=0.0, d=1.0):
    import matplotlib.patches as mp
    ax.add_patch(mp.Rectangle((xc - d / 2, yc - d / 2), d, d, fc="0.85", ec="k", lw=0.8,
                              zorder=3))


# ---- the line figures -----------------------------------------------------------------------
# Each takes the context (sources, mesh reference, output folder, options) and returns a
# dict: png, csv, boxes (axes in pixels), sources (files read), coarse, facts (the numbers
# the report quotes), text (the report's paragraph); Missing when an input is absent.

def analysed(ctx, src):
    """mpspost.analyse of a source (cached): the mean fields, centreline, profiles, surface."""
    key = ("analyse", src.folder)
    if key not in ctx.cache:
        ctx.say(f"figures: post-processing {src.rel()} (mpspost.analyse)")
        ctx.cache[key] = mpspost.analyse(src.run, forces=False, quiet=ctx.quiet)
    return ctx.cache[key]


def draw_fig4(ctx, fig):
    src = ctx.sources.provide("channel", "profiles")
    res = analysed(ctx, src)
    c = src.run.config
    p = plt()
    f, ax = p.subplots(figsize=(7, 4.2))
    rows, devs = [], {}
    for k, pr in enumerate(res["profiles"]):
        ok = np.isfinite(pr["u_over_u"])
        ax.plot(pr["u_over_u"][ok], pr["y_over_d"][ok], color=f"C{k}", lw=1.2,
                label=f"x/D = {pr['x_over_d']:g}")
        devs[pr["x_over_d"]] = float(np.max(np.abs(pr["u_over_u"][ok] - 1.0))) if ok.any() \
            else math.nan
        rows += [(pr["x_over_d"], y, u) for y, u in zip(pr["y_over_d"], pr["u_over_u"])]
    ax.axvline(1.0, color="k", ls="--", lw=0.8, label="U (the inflow)")
    worst = max(devs.values()) if devs else math.nan
    half = max(1.5 * worst, 0.002) if math.isfinite(worst) else 0.01
    ax.set_xlim(1 - half, 1 + half)
    ax.set_ylim(0, c.height / c.d)
    ax.set_xlabel("time-mean u / U")
    ax.set_ylabel("y / D (from the lower wall)")
    ax.set_title(title(fig.number, "time-mean u across the channel without a body, "
                       f"{src.label}", [src]))
    ax.legend(loc="upper right", ncol=2)
    w = res["window_over_d_u"]
    comment = (f"{fig.title}; {src.label} ({src.rel()}); time means from {res['source']} over "
               f"{w[0]:.6g}-{w[1]:.6g} D/U, {res['n_samples']} samples (mpspost.analyse, "
               "pipelines/post.py); x_over_d from the inlet, y_over_d from the lower wall")
    csvp = write_csv(ctx.out, fig.name, comment, ["x_over_d", "y_over_d", "u_over_u"], rows)
    png, boxes = save(f, ctx.out, fig.name)
    devtext = ", ".join(f"{100 * v:.3f} % at x/D = {s:g}" for s, v in devs.items())
    text = (f"The paper's channel profiles at x/D = 7, 9, 12, 17, 22 are straight lines at "
            f"U = 0.0004 m/s, within 0.1 %. Here ({src.label}, means over {w[0]:.3g}-"
            f"{w[1]:.3g} D/U from {res['source']}) the largest |u/U - 1| across the channel is "
            f"{devtext}" + (f"; stations off this run's probe grid: "
                            f"{', '.join(f'{s:g}' for s in res['stations_left_out'])}"
                            if res["stations_left_out"] else "") +
            ". The profiles include the rows next to the slip walls.")
    return {"png": png, "csv": csvp, "boxes": boxes, "sources": res["files"],
            "coarse": src.coarse,
            "facts": {"max_abs_dev": devs, "window_over_d_u": w, "source": res["source"],
                      "run": src.rel()},
            "text": text}


def history_bins(t, x, width):
    """The record in bins of `width` from t[0]: (bin index, first and last time, min, max,
    mean) of the samples in each non-empty bin (bin k holds t[0] + k width <= t < t[0] +
    (k + 1) width, the index computed as floor((t - t[0]) / width))."""
    idx = np.floor((t - t[0]) / width).astype(np.int64)
    start = np.flatnonzero(np.r_[True, np.diff(idx) != 0])
    stop = np.r_[start[1:], t.size]
    mins = np.minimum.reduceat(x, start)
    maxs = np.maximum.reduceat(x, start)
    means = np.add.reduceat(x, start) / (stop - start)
    return idx[start], t[start], t[stop - 1], mins, maxs, means


def paper_value(re_, q):
    import table1
    v = table1.PAPER.get((re_, q))
    return v[0] if v else None


def draw_history(ctx, fig, role):
    re_ = RE_OF[role]
    src = ctx.sources.provide(role, "forces")
    f = src.run.forces()
    c = src.run.config
    du = c.d_over_u
    t = f["time_s"] / du
    s = src.summary()
    width = max(float(np.min(np.diff(t))) if t.size > 1 else 1.0,
                (t[-1] - t[0]) / HISTORY_BINS)
    cols = {}
    for q in ("cd", "cl"):
        k, t0, t1, lo, hi, mean = history_bins(t, f[q], width)
        cols[q] = (lo, hi, mean)
    tc = 0.5 * (t0 + t1)
    mesh_cd, mesh_cl = ctx.mesh.value(re_, "cd"), ctx.mesh.value(re_, "cl_rms")
    paper_cd = paper_value(re_, "cd")
    window = (s.get("avg_start_over_d_u"), s.get("avg_end_over_d_u"))
    p = plt()
    fg, axes = p.subplots(2, 1, figsize=(8, 5.6), sharex=True)
    # the limits leave out the first 2 D/U (the impulsive start's spikes)
    late = t0 >= t[0] + 2.0 if t[-1] - t[0] > 4.0 else np.ones(t0.size, bool)
    for ax, q, name in ((axes[0], "cd", "Cd"), (axes[1], "cl", "Cl")):
        lo, hi, mean = cols[q]
        ax.fill_between(tc, lo, hi, color="C0", alpha=0.2, lw=0, label=f"{src.label}: min-max "
                        f"in bins of {width:.3g} D/U")
        ax.plot(tc, mean, color="C0", lw=0.9, label="bin mean")
        if window[0] is not None:
            ax.axvspan(window[0], window[1], color="0.9", zorder=0,
                       label="averaging window" if q == "cd" else None)
        a, b = np.percentile(mean[late], 0.5), np.percentile(mean[late], 99.5)
        pad = 0.3 * (b - a) if b > a else 0.1
        ax.set_ylim(a - pad, b + 2.5 * pad)
        ax.set_ylabel(name)
    if s.get("cd_mean") is not None and window[0] is not None:
        axes[0].hlines(s["cd_mean"], window[0], window[1], color="C1", lw=1.5,
                       label=f"mean over the window {s['cd_mean']:.4g}")
    if mesh_cd is not None:
        axes[0].axhline(mesh_cd, color="k", ls="--", lw=0.9, label=f"mesh reference {mesh_cd:.4g}")
    if paper_cd is not None:
        axes[0].axhline(paper_cd, color="0.4", ls=":", lw=1.2, label=f"paper {paper_cd:.4g}")
    if mesh_cl is not None and s.get("regime") == "shedding":
        for sign in (1, -1):
            axes[1].axhline(sign * mesh_cl, color="k", ls="--", lw=0.9,
                            label=f"mesh reference Cl rms +-{mesh_cl:.3g}" if sign > 0 else None)
    axes[0].legend(loc="upper right", ncol=2)
    axes[1].legend(loc="upper right")
    axes[1].set_xlabel("t U / D")
    axes[0].set_title(title(fig.number, f"drag and lift at Re = {re_}, {src.label}", [src]))
    rows = [(a, b, *[cols[q][j][i] for q in ("cd", "cl") for j in range(3)])
            for i, (a, b) in enumerate(zip(t0, t1))]
    comment = (f"{fig.title}; {src.label}, {src.rel(f['path'])}; bins of width {width!r} D/U "
               f"from t = {t[0]!r} D/U (history_bins): first and last sample time, min, max, "
               f"mean of each; averaging window {window[0]}-{window[1]} D/U "
               f"(summary.json); lines: mean Cd {s.get('cd_mean')}, mesh Cd {mesh_cd}, paper "
               f"Cd {paper_cd}, mesh Cl rms {mesh_cl}")
    csvp = write_csv(ctx.out, fig.name, comment,
                     ["t_first_over_d_u", "t_last_over_d_u", "cd_min", "cd_max", "cd_mean",
                      "cl_min", "cl_max", "cl_mean"], rows)
    png, boxes = save(fg, ctx.out, fig.name)
    cd = s.get("cd_mean")
    sel = (t >= window[0]) & (t <= window[1]) if window[0] is not None else np.ones(t.size, bool)
    cl_mean = float(np.mean(f["cl"][sel]))
    start = (f"The record begins at {t[0]:.4g} D/U, where the run started from another run's "
             "developed flow (`--init-from`, docs/validation.md). " if t[0] > 1.0 else "")
    if role == "re40":
        text = (f"The paper's lift at Re = 40 shows no periodicity; its drag is 1.724 (Sen et al. "
                f"1.67) and its mean lift -0.0092. {start}Here ({src.label}) the drag over "
                f"{num(window[0], '.3g')}-{num(window[1], '.3g')} D/U is {num(cd)} "
                f"({pct(cd, paper_cd)} from the paper, {pct(cd, mesh_cd)} from the mesh "
                f"reference {num(mesh_cd)}), the mean lift {cl_mean:.3g}; the regime is "
                f"{s.get('regime') or '-'}. The band is the particle noise of the force "
                f"(raw Cl rms {num(s.get('cl_rms'), '.3g')}, low-passed "
                f"{num(s.get('cl_rms_filtered'), '.3g')}), which the paper's curves do not show.")
    else:
        text = (f"The paper's lift at Re = {re_} becomes periodic once the flow has developed; its "
                f"drag is {num(paper_cd)}. {start}Here ({src.label}) the lift oscillates from "
                f"{num(s.get('shedding_start_over_d_u'), '.3g')} D/U; over the averaging window "
                f"{num(window[0], '.4g')}-{num(window[1], '.4g')} D/U ({s.get('n_periods')} "
                f"periods) Cd = {num(cd)} ({pct(cd, paper_cd)} from the paper, "
                f"{pct(cd, mesh_cd)} from the mesh reference {num(mesh_cd)}), Cl rms "
                f"{num(s.get('cl_rms'), '.3g')} raw and {num(s.get('cl_rms_filtered'), '.3g')} "
                f"low-passed at 5 St (mesh {num(mesh_cl, '.3g')}). The band's width above the "
                f"shedding cycle is the particle noise of the force"
                + (f"; the averaging rule notes: {s['stats_note']}" if s.get("stats_note")
                   else "") + ".")
    return {"png": png, "csv": csvp, "boxes": boxes, "sources": [f["path"]],
            "coarse": src.coarse,
            "facts": {"bin_width_over_d_u": width, "t0_over_d_u": float(t[0]),
                      "forces": src.rel(f["path"]), "cd_mean": cd, "mesh_cd": mesh_cd,
                      "paper_cd": paper_cd, "window_over_d_u": list(window),
                      "cl_mean_window": cl_mean},
            "text": text}


def lift_spectrum(src):
    """(f, psd, how, window, files, kind) of the run's lift: summarize's Welch spectrum over the averaging
    window (lift_spectrum.csv, or force_statistics when the run has none) for a shedding run;
    otherwise mpspost.spectrum.welch of Cl over the rule's window (a steady run: the last 20
    D/U) in segments of a quarter of it, or over the record's second half without one. kind:
    'file', 'summarize' or 'welch'."""
    r = src.run
    s = src.summary()
    du = r.config.d_over_u
    window = (s.get("avg_start_over_d_u"), s.get("avg_end_over_d_u"))
    if s.get("regime") == "shedding":
        path = r.path("lift_spectrum.csv")
        if os.path.exists(path):
            t = read_table(path, ["f_d_over_u", "psd_cl2_per_f"])
            return (t["f_d_over_u"], t["psd_cl2_per_f"], f"summarize's Welch spectrum over the "
                    f"averaging window ({src.rel(path)})", window, [path], "file")
        fs = mpspost.force_statistics(r)
        spec = fs.get("spectrum") or {}
        if spec.get("f_d_over_u"):
            return (np.array(spec["f_d_over_u"]), np.array(spec["psd_cl2_per_f"]),
                    "summarize's Welch spectrum over the averaging window (mpsflow summarize "
                    "on a copy of the run)", window, [fs["source"]], "summarize")
    f = r.forces()
    t = f["time_s"] / du
    if window[0] is None or window[1] is None:
        window = (0.5 * (t[0] + t[-1]), float(t[-1]))
    sel = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)
    x = f["cl"][sel]
    dt = float(np.median(np.diff(t)))
    nper = max(4, x.size // 4)
    fr, psd = welch(x, dt, nper)
    return (fr, psd, f"Welch spectrum of Cl over {window[0]:.6g}-{window[1]:.6g} D/U in "
            f"segments of {nper} samples (mpspost.spectrum.welch, summarize's conventions; "
            "summarize gives none for a steady run)", window, [f["path"]], "welch")


def draw_psd(ctx, fig, role):
    re_ = RE_OF[role]
    src = ctx.sources.provide(role, "forces")
    s = src.summary()
    fr, psd, how, window, files, kind = lift_spectrum(src)
    keep = fr <= F_MAX
    fr, psd = fr[keep], psd[keep]
    if fr.size < 2:
        raise Missing(f"{src.rel()}: the lift spectrum has no frequency below f D/U = {F_MAX:g}")
    st = s.get("st_zero_crossing")
    mesh_st, paper_st = ctx.mesh.value(re_, "st"), paper_value(re_, "st")
    p = plt()
    fg, ax = p.subplots(figsize=(7, 4.2))
    pos = psd > 0
    ax.semilogy(fr[pos], psd[pos], color="C0", lw=1.0, label=f"{src.label}")
    if st:
        ax.axvline(st, color="C1", lw=1.2, label=f"St (up-crossings) {st:.4g}")
    if mesh_st is not None:
        ax.axvline(mesh_st, color="k", ls="--", lw=0.9, label=f"mesh reference St {mesh_st:.4g}")
    if paper_st is not None:
        ax.axvline(paper_st, color="0.4", ls=":", lw=1.2, label=f"paper St {paper_st:.4g}")
    ax.set_xlim(0, F_MAX)
    ax.set_xlabel("f D / U")
    ax.set_ylabel("PSD of Cl (per unit f D/U)")
    ax.set_title(title(fig.number, f"power spectral density of the lift at Re = {re_}, "
                       f"{src.label}", [src]))
    ax.legend(loc="upper right")
    comment = (f"{fig.title}; {src.label}; {how}; rows with f D/U <= {F_MAX:g}; lines: St "
               f"{st}, mesh St {mesh_st}, paper St {paper_st}")
    csvp = write_csv(ctx.out, fig.name, comment, ["f_d_over_u", "psd_cl2_per_f"],
                     zip(fr, psd))
    png, boxes = save(fg, ctx.out, fig.name)
    k = int(np.argmax(psd[1:])) + 1
    peak = float(fr[k])
    if role == "re40":
        low = fr <= 0.5
        share = float(np.sum(psd[low]) / np.sum(psd)) if np.sum(psd) > 0 else math.nan
        text = (f"The paper's lift spectrum at Re = 40 has no shedding peak. Here ({src.label}, "
                f"{'the rule finds the flow ' + s['regime'] if s.get('regime') else 'no rule'}) "
                f"the largest density below f D/U = {F_MAX:g} lies at f D/U = {peak:.3g}, and "
                f"{100 * share:.0f} % of the variance below {F_MAX:g} lies below 0.5: particle "
                "noise spread over the frequencies, no peak that stands out as the shedding's "
                "does at Re = 200.")
    else:
        text = (f"The paper's spectrum at Re = {re_} peaks at St = {num(paper_st)}"
                + (" (Okajima 0.145)" if re_ == 200 else " (Wang 0.122, Okajima 0.120-0.130)") +
                f". Here ({src.label}) the peak lies at f D/U = {peak:.4g} (Welch "
                f"{num(s.get('st_welch'))}; up-crossings {num(st)}): {pct(st, paper_st)} from "
                f"the paper and {pct(st, mesh_st)} from the mesh reference {num(mesh_st)}.")
    return {"png": png, "csv": csvp, "boxes": boxes, "sources": files, "coarse": src.coarse,
            "facts": {"how": how, "spectrum": kind, "window_over_d_u": list(window),
                      "peak_f_d_over_u": peak,
                      "st": st, "mesh_st": mesh_st, "paper_st": paper_st,
                      "run": src.rel(), "regime": s.get("regime")},
            "text": text}


def centreline_of(ctx, src):
    """(line dict, how, file): the solver's centreline.csv, else the module's from the mean
    fields (mpspost.analyse)."""
    if src.run.has("centreline.csv"):
        return mpspost.centreline_csv(src.run), "centreline.csv", src.run.path("centreline.csv")
    res = analysed(ctx, src)
    return res["centreline"], f"mpspost.analyse from {res['source']}", res["files"][1]


X_RANGE_13 = (-2.0, 13.0)


def draw_fig13(ctx, fig):
    p = plt()
    fg, ax = p.subplots(figsize=(8, 4.5))
    rows, facts, used, files, missing = [], {}, [], [], []
    for k, role in enumerate(("re40", "re200", "re1000")):
        re_ = RE_OF[role]
        try:
            src = ctx.sources.provide(role, "centreline")
        except Missing as e:
            missing.append(str(e))
            continue
        used.append(src)
        line, how, path = centreline_of(ctx, src)
        x, u = line["x_over_d"], line["u_over_u"]
        keep = (np.abs(x) >= 0.5) & (x >= X_RANGE_13[0]) & (x <= X_RANGE_13[1])
        ld = mpspost.recirculation_length(x, u)
        ax.plot(x[keep], u[keep], color=f"C{k}", lw=1.3,
                label=f"Re = {re_}, {src.label} (L/D {ld:.3g})")
        rows += [("mpsflow", re_, a, b) for a, b in zip(x[keep], u[keep])]
        mpath, mesh = ctx.mesh.line("centreline", re_)
        mld = None
        if mesh is not None:
            mk = (mesh["x_over_d"] >= X_RANGE_13[0]) & (mesh["x_over_d"] <= X_RANGE_13[1])
            mld = mpspost.recirculation_length(mesh["x_over_d"], mesh["u"])
            ax.plot(mesh["x_over_d"][mk], mesh["u"][mk], color=f"C{k}", ls="--", lw=0.9,
                    label=f"Re = {re_}, mesh reference N = {ctx.mesh.finest} (L/D {mld:.3g})")
            rows += [("mesh", re_, a, b) for a, b in zip(mesh["x_over_d"][mk], mesh["u"][mk])]
            files.append(mpath)
        files.append(path)
        facts[re_] = {"ld": ld, "mesh_ld": mld, "paper_ld": paper_value(re_, "ld"),
                      "how": how, "run": src.rel()}
    if not used:
        p.close(fg)
        raise Missing("; ".join(missing))
    body_square(ax, 0.0, 0.0, 1.0)
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.set_xlim(*X_RANGE_13)
    ax.set_xlabel("x / D from the body's centre (rear face at 0.5)")
    ax.set_ylabel("time-mean u / U on y = 6 D (the centreline)")
    ax.set_title(title(fig.number, "time-mean u on the centreline", used))
    ax.legend(loc="lower right")
    comment = (f"{fig.title}; mpsflow: {'; '.join(f'Re {r}: ' + v['run'] + ' ' + v['how'] for r, v in facts.items())}; "
               f"mesh: results/openfoam/centreline-reRE.csv u_over_u_n{ctx.mesh.finest}; "
               f"x_over_d from the body's centre, rows inside the body left out, "
               f"{X_RANGE_13[0]:g} <= x_over_d <= {X_RANGE_13[1]:g}")
    csvp = write_csv(ctx.out, fig.name, comment, ["series", "re", "x_over_d", "u_over_u"], rows)
    png, boxes = save(fg, ctx.out, fig.name)
    parts = []
    for re_, v in facts.items():
        s = f"Re = {re_}: L/D {v['ld']:.3g}"
        if v["paper_ld"] is not None:
            s += f" (paper {v['paper_ld']:.3g}, Sen et al.'s fit 2.81)"
        if v["mesh_ld"] is not None:
            s += f", mesh reference {v['mesh_ld']:.3g}"
        parts.append(s)
    order = ""
    if 200 in facts and 1000 in facts:
        a, b = facts[200]["ld"], facts[1000]["ld"]
        order = (f" The paper finds the bubble at Re = 1000 shorter than at Re = 200; here it is "
                 f"{'shorter' if b < a else 'longer'} ({b:.3g} against {a:.3g}).")
    text = (f"The paper's centreline u (y/D = 6) is negative in the recirculation bubble "
            f"behind the body, L/D = 2.38 at Re = 40. Here, from the rear face: "
            f"{'; '.join(parts)}.{order}" + (f" Not drawn: {'; '.join(missing)}." if missing
                                              else ""))
    return {"png": png, "csv": csvp, "boxes": boxes, "sources": files,
            "coarse": any(s.coarse for s in used), "facts": {str(k): v for k, v in facts.items()},
            "text": text}


def draw_fig14(ctx, fig):
    src = ctx.sources.provide("re40", "profiles")
    res = analysed(ctx, src)
    c = src.run.config
    profs = res["profiles"]
    if not profs:
        raise Missing(f"{src.rel()}: no profile station on the probe grid")
    mpath, mesh = ctx.mesh.line("profiles", 40)
    # the mesh's profiles are of the paper's channel: across another one they do not compare
    mesh_note = ""
    if mesh is not None and not src.paper_domain:
        mesh, mesh_note = None, (" The mesh reference is of the paper's 25D x 12D channel and "
                                 "is not drawn across this run's.")
    p = plt()
    n = len(profs)
    ncol = min(n, 3)
    nrow = int(math.ceil(n / ncol))
    fg, axes = p.subplots(nrow, ncol, figsize=(8, 3.2 * nrow), sharey=True, squeeze=False)
    rows, facts = [], {}
    for k, pr in enumerate(profs):
        ax = axes[k // ncol][k % ncol]
        inside = mpspost.body_mask(src.run, np.full(pr["y_m"].shape, pr["x_m"]), pr["y_m"])
        u = np.where(inside, np.nan, pr["u_over_u"])
        ok = np.isfinite(u)
        ax.plot(u[ok], pr["y_over_d"][ok], color="C0", lw=1.2, label=src.label)
        rows += [("mpsflow", pr["x_over_d"], y, v) for y, v in zip(pr["y_over_d"], u)]
        f = {"u_min": float(np.nanmin(u)) if ok.any() else None}
        if mesh is not None:
            m = np.abs(mesh["x_over_d"] - pr["x_over_d"]) < 1e-9
            if m.any():
                ax.plot(mesh["u"][m], mesh["y_over_d"][m], color="k", ls="--", lw=0.9,
                        label=f"mesh reference N = {ctx.mesh.finest}")
                rows += [("mesh", pr["x_over_d"], y, v)
                         for y, v in zip(mesh["y_over_d"][m], mesh["u"][m])]
                f["mesh_u_min"] = float(np.nanmin(mesh["u"][m]))
        facts[f"{pr['x_over_d']:g}"] = f
        ax.set_title(f"x/D = {pr['x_over_d']:g}" + (" (through the body)" if inside.any()
                                                     else ""))
        ax.set_xlabel("time-mean u / U")
        if k % ncol == 0:
            ax.set_ylabel("y / D")
        ax.set_ylim(0, c.height / c.d)
    for k in range(n, nrow * ncol):
        axes[k // ncol][k % ncol].set_visible(False)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fg.legend(handles, labels, loc="lower center", ncol=2)
    fg.suptitle(title(fig.number, f"time-mean u across the channel at Re = 40, {src.label}",
                      [src]))
    fg.tight_layout(rect=(0, 0.06, 1, 0.96))
    w = res["window_over_d_u"]
    comment = (f"{fig.title}; mpsflow: {src.rel()}, time means from {res['source']} over "
               f"{w[0]:.6g}-{w[1]:.6g} D/U, {res['n_samples']} samples (mpspost.analyse, "
               "pipelines/post.py), probes inside the body NaN; mesh: "
               + (f"{os.path.relpath(mpath, ROOT)} u_over_u_n{ctx.mesh.finest}" if mesh
                  is not None else "none") + "; x_over_d: the "
               "station from the inlet, y_over_d from the lower wall")
    csvp = write_csv(ctx.out, fig.name, comment, ["series", "x_over_d", "y_over_d", "u_over_u"],
                     rows)
    png, boxes = save(fg, ctx.out, fig.name)
    mins = "; ".join(f"x/D = {s}: {num(v['u_min'], '.3f')}" +
                     (f" (mesh {v['mesh_u_min']:.3f})" if "mesh_u_min" in v else "")
                     for s, v in facts.items())
    text = (f"The paper's profiles at Re = 40 are U-shaped at the body and V-shaped behind it, "
            f"flattening downstream. Here ({src.label}, means over {w[0]:.3g}-{w[1]:.3g} D/U "
            f"from {res['source']}) the smallest time-mean u/U of each profile is {mins}."
            + mesh_note)
    return {"png": png, "csv": csvp, "boxes": boxes, "sources": res["files"],
            "coarse": src.coarse, "facts": {"stations": facts, "run": src.rel(),
                                            "mesh_drawn": mesh is not None,
                                            "window_over_d_u": w, "source": res["source"]},
            "text": text}


def pathline_tracks(ctx, src):
    """(tracks, how, facts) for Fig 18: the extract's tracks.csv, else the closely spaced
    snapshots' block with the ids of --pathline-ids or mpspost.instants.choose_pathline_ids."""
    r = src.run
    if r.has("tracks.csv"):
        tr = mpspost.read_tracks(r.path("tracks.csv"))
        if ctx.pathline_ids:
            keep = np.isin(tr["ids"], ctx.pathline_ids)
            missing = sorted(set(ctx.pathline_ids) - set(tr["ids"].tolist()))
            if missing:
                raise Missing(f"{src.rel(r.path('tracks.csv'))} has no track of id "
                              f"{', '.join(map(str, missing))}")
            tr = dict(tr, ids=tr["ids"][keep], x=tr["x"][keep], y=tr["y"][keep],
                      type=tr["type"][keep])
        return tr, f"the extract's tracks ({src.rel(r.path('tracks.csv'))})", {}
    block = instants.dense_block(r)
    if ctx.pathline_ids:
        tr = mpspost.pathlines(r, ctx.pathline_ids, (block[0][0], block[-1][0]), ctx.quiet)
        return tr, "the ids given (--pathline-ids)", {}
    ch = instants.choose_pathline_ids(r, block)
    return ch["tracks"], ("the particles upstream of the body at the block's start whose "
                          "paths move furthest upstream behind it, one on each side "
                          "(mpspost.instants.choose_pathline_ids)"), \
        {"candidates": ch["candidates"], "reversal_over_d":
         [v / r.config.d for v in ch["reversal_m"]], "side": ch["side"]}


def draw_fig18(ctx, fig):
    src = ctx.sources.provide("re200", "pathlines")
    c = src.run.config
    du = c.d_over_u
    tr, how, extra = pathline_tracks(ctx, src)
    rev = instants.reversal(src.run, tr["x"], tr["y"]) / c.d
    p = plt()
    fg, ax = p.subplots(figsize=(8, 4.8))
    rows = []
    for k, i in enumerate(tr["ids"]):
        ok = np.isfinite(tr["x"][k])
        x = (tr["x"][k][ok] - c.centre_x) / c.d
        y = (tr["y"][k][ok] - c.centre_y) / c.d
        t = tr["t_s"][ok] / du
        if x.size == 0:
            continue
        ax.plot(x, y, color=f"C{k}", lw=1.2, marker=".", ms=3,
                label=f"particle {int(i)} ({t[0]:.4g}-{t[-1]:.4g} D/U; upstream behind the "
                      f"body {rev[k]:.2g} D)")
        ax.plot(x[:1], y[:1], color=f"C{k}", marker="o", ms=6)
        ax.plot(x[-1:], y[-1:], color=f"C{k}", marker=">", ms=6)
        rows += [(int(i), a, b, d) for a, b, d in zip(t, x, y)]
    if not rows:
        p.close(fg)
        raise Missing(f"{src.rel()}: the particles chosen appear in no snapshot")
    body_square(ax)
    ax.set_aspect("equal")
    ax.set_xlabel("(x - x_c) / D")
    ax.set_ylabel("(y - y_c) / D")
    ax.set_title(title(fig.number, f"pathlines at Re = 200 (o start, > end), {src.label}",
                       [src]))
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16))
    fg.tight_layout()
    comment = (f"{fig.title}; {src.label} ({src.rel()}); ids: {how}; positions in each "
               "snapshot that holds the id (mpspost.pathlines), from the body's centre in D")
    csvp = write_csv(ctx.out, fig.name, comment, ["id", "t_over_d_u", "x_over_d", "y_over_d"],
                     rows)
    png, boxes = save(fg, ctx.out, fig.name)
    t = tr["t_s"] / du
    text = (f"The paper follows two particles at Re = 200: behind the body their paths turn "
            f"back against the stream (the recirculation). Here ({src.label}) particles "
            f"{', '.join(str(int(i)) for i in tr['ids'])} over {t[0]:.4g}-{t[-1]:.4g} D/U "
            f"({t.size} snapshots), chosen as {how}: behind the body they move "
            f"{', '.join(f'{v:.2g}' for v in rev)} D upstream in all.")
    return {"png": png, "csv": csvp, "boxes": boxes, "sources": tr["files"][:1] +
            tr["files"][-1:], "coarse": src.coarse,
            "facts": dict(extra, ids=[int(i) for i in tr["ids"]], how=how, run=src.rel(),
                          reversal_over_d=[float(v) for v in rev],
                          window_over_d_u=[float(t[0]), float(t[-1])]),
            "text": text}


def draw_fig19(ctx, fig):
    re_ = 1000
    src = ctx.sources.provide("re1000", "surface")
    r = src.run
    line, how, lpath = centreline_of(ctx, src)
    p_ref = mpspost.reference_pressure(r, line)
    surf = mpspost.surface_cp(r, mpspost.surface_from_means(r), p_ref)
    faces = mpspost.cp_by_face(surf)
    mesh = {f: ctx.mesh.value(re_, f"cp_mean_face_{f.lower()}") for f in "ABCD"}
    # the two codes' references differ (mpsflow: the upstream centreline pressure, the
    # mesh: the outlet's), so only differences between faces compare (docs/validation.md):
    # the mesh's face means are drawn shifted by the constant that gives them mpsflow's
    # four-face mean
    have_mesh = all(v is not None for v in mesh.values())
    shift = (np.mean([faces[f][0] for f in "ABCD"]) - np.mean([mesh[f] for f in "ABCD"])
             if have_mesh else None)
    p = plt()
    fg, ax = p.subplots(figsize=(8, 4.2))
    a = surf["arc_over_d"]
    ax.plot(a, surf["cp"], color="C0", lw=1.2, marker=".", ms=3,
            label=f"{src.label} (p_ref: the upstream centreline, {p_ref:.3g} Pa)")
    rows = [("mpsflow", fc, x, v) for fc, x, v in zip(surf["face"], a, surf["cp"])]
    if have_mesh:
        for k, f in enumerate("ABCD"):
            ax.hlines(mesh[f] + shift, k, k + 1, color="k", ls="--", lw=1.0,
                      label=f"mesh reference N = {ctx.mesh.finest}, face means {shift:+.3g} "
                            "(to mpsflow's four-face mean)" if k == 0 else None)
            rows += [("mesh_face_mean_shifted", f, k, mesh[f] + shift),
                     ("mesh_face_mean_shifted", f, k + 1, mesh[f] + shift)]
    for k, f in enumerate("ABCD"):
        ax.axvline(k, color="0.7", lw=0.6)
        ax.text(k + 0.5, 0.98, f, transform=ax.get_xaxis_transform(), ha="center", va="top")
    ax.axvline(4, color="0.7", lw=0.6)
    ax.set_xlim(0, 4)
    ax.set_xlabel("s / D clockwise from the front-lower corner (faces A front, B upper, C rear, "
                  "D lower)")
    ax.set_ylabel("time-mean Cp")
    ax.set_title(title(fig.number, f"mean pressure coefficient around the body at Re = {re_}, "
                       f"{src.label}", [src]))
    ax.legend(loc="lower right")
    comment = (f"{fig.title}; {src.label}: {src.rel(r.path('surface_pressure.csv'))} with "
               f"p_ref {p_ref!r} Pa from the centreline ({how}; mpspost.reference_pressure, "
               "surface_cp); mesh: results/openfoam/converged.json re1000.cp_mean_face_* "
               f"(outlet reference) plus {shift!r}, drawn over each face's arc")
    csvp = write_csv(ctx.out, fig.name, comment, ["series", "face", "arc_over_d", "cp"], rows)
    png, boxes = save(fg, ctx.out, fig.name)
    per = ", ".join(f"{f} {faces[f][0]:.3g}" for f in "ABCD")
    diff = ""
    if have_mesh:
        diff = (" Between faces, where the two codes compare: front minus rear (A - C) "
                f"{faces['A'][0] - faces['C'][0]:.3g} against the mesh's "
                f"{mesh['A'] - mesh['C']:.3g}, the sides minus the rear (B - C, D - C) "
                f"{faces['B'][0] - faces['C'][0]:.3g} and {faces['D'][0] - faces['C'][0]:.3g} "
                f"against {mesh['B'] - mesh['C']:.3g} and {mesh['D'] - mesh['C']:.3g}.")
    text = (f"The paper's mean Cp at Re = 1000 agrees with its reference on faces A-B and B-C "
            f"and lies a little above it on C-D. Here ({src.label}) the face means, corner "
            f"particles left out, are {per} (relative to the upstream centreline pressure; the "
            f"mesh's are relative to the outlet, so its curve is shifted by {num(shift, '.3g')})."
            + diff)
    return {"png": png, "csv": csvp, "boxes": boxes,
            "sources": [r.path("surface_pressure.csv"), lpath], "coarse": src.coarse,
            "facts": {"p_ref_pa": p_ref, "faces": {f: faces[f][0] for f in "ABCD"},
                      "mesh": mesh, "mesh_shift": shift, "run": src.rel()},
            "text": text}


# ---- the field figures ----------------------------------------------------------------------
# Velocity fields, streamlines and vorticity: each panel is one image of a state file's view
# rendered by pvbatch (pipelines/render.py, docs/paraview.md) with the data it shows as CSV;
# matplotlib tiles the panels, each titled with its phase and time. The figure's CSV holds the
# shown data of every panel (a `panel` column), reduced to the columns named below.

RENDER = os.path.join(HERE, "render.py")
# a panel's pixels (the state's own legend and axes are part of it)
PANEL_SIZE = (900, 520)
# render.py's exit when the X server drops its connection (docs/paraview.md; -noreset avoids it)
X_ABORT = 134
X_TRIES = 3
# significant digits of the field figures' CSVs (many rows; the line figures keep 10)
FIELD_DIGITS = 7
FIELD_COLUMNS = {
    "particles": ("id", "type", "x_over_d", "y_over_d", "u_over_u", "v_over_u",
                  "speed_over_u"),
    "vorticity": ("x_over_d", "y_over_d", "u_over_u", "v_over_u", "omega_d_over_u"),
    "streamlines": ("x_over_d", "y_over_d", "u_over_u", "v_over_u", "speed_over_u"),
}


def field_renderer():
    """(xvfb-run, pvbatch) paths; Missing when either is absent or the renders are off
    (MPSFLOW_FIGURES_FIELDS=0, which the default test suite sets: docs/figures.md)."""
    import shutil
    if os.environ.get("MPSFLOW_FIGURES_FIELDS", "1") == "0":
        raise Missing("field figures off (MPSFLOW_FIGURES_FIELDS=0)")
    xvfb, pvbatch = shutil.which("xvfb-run"), shutil.which("pvbatch")
    if not xvfb or not pvbatch:
        raise Missing("needs pvbatch and xvfb-run (Debian's paraview and xvfb: scripts/setup.sh)")
    return xvfb, pvbatch


def render_panel(ctx, src, state, png, time_s=None, crop=None):
    """One image of RUN through pipelines/render.py: the state's view of the snapshot nearest
    time_s (None: the last), cropped to crop (x/D, y/D of the run's frame), with its data as
    CSV (png + '.csv'). Retries an X connection dropped at start; FigureError (exit 1) if it fails.
    Returns (the shown snapshot's time in s or None, the CSV's columns as arrays)."""
    xvfb, pvbatch = field_renderer()
    data = png[:-4] + ".render.csv"
    cmd = [xvfb, "-a", "-s", "-noreset -screen 0 1280x1024x24", pvbatch, "--disable-xdisplay-test",
           RENDER, os.path.abspath(src.folder), "--state", state, "--out", png,
           "--size", str(PANEL_SIZE[0]), str(PANEL_SIZE[1]), "--csv", data]
    if time_s is not None:
        cmd += ["--time", repr(float(time_s))]
    if crop is not None:
        cmd += ["--crop"] + [repr(float(v)) for v in crop]
    env = dict(os.environ, OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "1"))
    for _ in range(X_TRIES):
        r = subprocess.run(cmd, capture_output=True, text=True, env=env)
        if not (r.returncode == X_ABORT and "bad X server connection" in r.stderr):
            break
    if r.returncode != 0 or not os.path.exists(png) or not os.path.exists(data):
        last = (r.stderr.strip().splitlines() or ["no message"])[-1]
        raise FigureError(f"{png}: pipelines/render.py stopped with exit code {r.returncode} "
                          f"({last}; {' '.join(cmd)})", 1)
    t = None
    for word in r.stdout.split(","):
        if word.strip().startswith("t = "):
            t = float(word.split("=")[1].split()[0])
    cols = read_render_csv(data)
    os.remove(data)
    return t, cols


def read_render_csv(path):
    """ParaView's CSV (quoted header, 'velocity:0' ...) as {name: float array}."""
    with open(path, encoding="utf-8") as f:
        rows = list(csv.reader(f))
    header = [h.strip('"') for h in rows[0]]
    a = np.array([[float(v) for v in r] for r in rows[1:] if r], float).reshape(-1, len(header))
    return {h: a[:, k] for k, h in enumerate(header)}


def shown_rows(cols, state, c):
    """The columns of FIELD_COLUMNS[state] of a render's CSV: positions in x/D, y/D of the
    run's frame, velocity over U."""
    n = cols["position:0"].size
    have = {"x_over_d": cols["position:0"] / c.d, "y_over_d": cols["position:1"] / c.d,
            "u_over_u": cols["velocity:0"] / c.u, "v_over_u": cols["velocity:1"] / c.u}
    for k in ("id", "type", "speed_over_u", "omega_d_over_u"):
        if k in cols:
            have[k] = cols[k].astype(np.int64) if k in ("id", "type") else cols[k]
    return [have[k] if k in have else np.full(n, np.nan) for k in FIELD_COLUMNS[state]]


def body_crop(c, x=(-2.0, 6.0), y=(-2.4, 2.4)):
    """The window around the body (D about its centre) as render.py's --crop (x/D, y/D)."""
    cx, cy = c.centre_x / c.d, c.centre_y / c.d
    return (cx + x[0], cx + x[1], cy + y[0], cy + y[1])


def compose(ctx, fig, panels, suptitle, ncol):
    """The panel images tiled in one figure, each titled; (png, boxes) of save()."""
    import matplotlib.image as mi
    p = plt()
    n = len(panels)
    nrow = int(math.ceil(n / ncol))
    w = 9.0 if ncol == 1 else 5.6 * ncol
    h = w / ncol * PANEL_SIZE[1] / PANEL_SIZE[0] * nrow + 0.45 * nrow + 0.5
    fg, axes = p.subplots(nrow, ncol, figsize=(w, h), squeeze=False)
    for k in range(nrow * ncol):
        ax = axes[k // ncol][k % ncol]
        if k >= n:
            ax.set_visible(False)
            continue
        ax.imshow(mi.imread(panels[k]["png"]))
        ax.set_title(panels[k]["title"])
        ax.set_xticks([])
        ax.set_yticks([])
        for s in ax.spines.values():
            s.set_visible(False)
    fg.suptitle(suptitle)
    fg.tight_layout(rect=(0, 0, 1, 1 - 0.35 / h))
    return save(fg, ctx.out, fig.name)


def field_figure(ctx, fig, src, state, shots, what, ncol=1, crop=None, facts=None):
    """Render each (panel title, phase text or None, time in s or None, the phase's instant in
    s or None) of shots, tile them,
    write the figure's CSV; the result dict of a figure (its text set by the caller)."""
    c = src.run.config
    panels, rows, times = [], [], []
    for k, (label, phase, t_s, _) in enumerate(shots):
        png = os.path.join(ctx.out, f"{fig.name}.panel{k + 1}.png")
        ctx.say(f"figures: Fig {fig.number} panel {k + 1}/{len(shots)}: pvbatch "
                f"pipelines/render.py {src.rel()} --state {state}")
        try:
            t, cols = render_panel(ctx, src, state, png, t_s, crop)
            shown = shown_rows(cols, state, c)
            panels.append({"png": png, "title": f"{label}t U/D = {t / c.d_over_u:.4g}"
                           if t is not None else label})
        except Exception:
            for pn in panels:
                os.remove(pn["png"])
            raise
        times.append(t)
        tt = math.nan if t is None else t / c.d_over_u
        rows += [(k + 1, phase or "-", tt) + tuple(v) for v in zip(*shown)]
    png, boxes = compose(ctx, fig, panels, title(fig.number, f"{what}, {src.label}", [src]),
                         ncol)
    for pn in panels:
        os.remove(pn["png"])
    snaps = [os.path.basename(path) for path in snapshot_files(src, times)]
    comment = (f"{fig.title}; {src.label} ({src.rel()}); each panel pvbatch "
               f"pipelines/render.py --state {state}" + (f" --crop {' '.join(f'{v:.6g}' for v in crop)}"
                                                        if crop else "") +
               f" (docs/paraview.md), the data it shows; snapshots {', '.join(snaps)}; "
               "x_over_d, y_over_d in the run's frame (origin at the lower-left corner), "
               "velocity over U" + ("; grid values interpolated from the particles (Gaussian "
                                    "kernel R = 3 dx, s = 4, flowviz.particle_grid)"
                                    if state != "particles" else ""))
    csvp = write_csv(ctx.out, fig.name, comment,
                     ["panel", "phase", "t_over_d_u"] + list(FIELD_COLUMNS[state]),
                     [tuple(float(v) if isinstance(v, np.floating) else v for v in r)
                      for r in rows], digits=FIELD_DIGITS)
    info = {"run": src.rel(), "state": state, "crop": list(crop) if crop else None,
             "panels": [{"title": pn["title"], "phase": s[1],
                         "target_over_d_u": None if s[3] is None else s[3] / c.d_over_u,
                         "time_over_d_u": None if t is None else t / c.d_over_u,
                         "snapshot": sn}
                        for pn, s, t, sn in zip(panels, shots, times, snaps)]}
    return {"png": png, "csv": csvp, "boxes": boxes,
            "sources": snapshot_files(src, times), "coarse": src.coarse,
            "facts": dict(facts or {}, **info), "text": ""}


def snapshot_files(src, times):
    """The snapshot file of each time shown (s; None: the last)."""
    series = src.run.series()
    return [p for _, p in instants.nearest_snapshots(
        series, [series[-1][0] if t is None else t for t in times])]


def phase_shots(ctx, src, fractions):
    """(title, phase text, time in s, the instant in s) of the snapshots nearest the phases `fractions` of one
    shedding period (mpspost.instants.shedding_phases over the closely spaced block, or an
    extract's recorded phases), and the phases' dict."""
    key = ("phases", src.folder)
    if key not in ctx.cache:
        r = src.run
        if r.has("extract.json"):
            with open(r.path("extract.json"), encoding="utf-8") as f:
                ph = (json.load(f) or {}).get("phases")
            if not ph:
                raise Missing(f"{src.rel(r.path('extract.json'))} records no shedding phases")
            du = r.config.d_over_u
            ph = {"t0_s": ph["t0_over_d_u"] * du, "period_s": ph["period_over_d_u"] * du,
                  "periods_back": ph["periods_back"]}
        else:
            try:
                block = instants.dense_block(r)
                ph = instants.shedding_phases(r, src.summary(), sorted(set(PHASES +
                                                                           FIG15_PHASES)),
                                              (block[0][0], block[-1][0]))
            except PostError as e:
                raise Missing(str(e)) from None
        ctx.cache[key] = ph
    ph = ctx.cache[key]
    shots = []
    for f in fractions:
        target = ph["t0_s"] + f * ph["period_s"]
        (ts, _), = instants.nearest_snapshots(src.run.series(), [target])
        txt = instants.period_fraction_text(f)
        shots.append((f"phase {txt}: ", txt, ts, target))
    return shots, ph


def phase_facts(src, ph):
    du = src.run.config.d_over_u
    return {"t0_over_d_u": ph["t0_s"] / du, "period_over_d_u": ph["period_s"] / du,
            "periods_back": ph["periods_back"]}


def draw_fig3(ctx, fig):
    field_renderer()
    src = ctx.sources.provide("channel", "snapshots")
    res = field_figure(ctx, fig, src, "particles", [("the last snapshot, ", None, None, None)],
                       "particles coloured by |u|/U over the channel")
    sp = csv_column(res["csv"], "speed_over_u")
    fl = csv_column(res["csv"], "type") == 0
    res["facts"].update(speed_min=float(sp[fl].min()), speed_max=float(sp[fl].max()),
                        n_particles=int(sp.size))
    f = res["facts"]
    res["text"] = (f"The paper's uniform flow has |u| close to 0.0004 m/s (U) over the whole "
                   f"channel. Here ({src.label}, the last snapshot at t U/D = "
                   f"{f['panels'][0]['time_over_d_u']:.4g}) the fluid particles' |u|/U lies "
                   f"within {f['speed_min']:.4f}-{f['speed_max']:.4f} ({f['n_particles']} "
                   "particles shown, the wall particles with them); the colour is one shade "
                   "over the channel, as in the paper's.")
    return res


def csv_column(path, name):
    """A column of a figure's CSV (write_csv's, gzipped or not)."""
    with (gzip.open(path, "rt", encoding="utf-8") if path.endswith(".gz")
          else open(path, encoding="utf-8")) as f:
        rows = list(csv.reader(ln for ln in f if not ln.startswith("#")))
    k = rows[0].index(name)
    return np.array([float(r[k]) for r in rows[1:]])


def draw_fig11(ctx, fig):
    field_renderer()
    src = ctx.sources.provide("re40", "snapshots")
    c = src.run.config
    res = field_figure(ctx, fig, src, "particles", [("the last snapshot, ", None, None, None)],
                       "|u|/U of the particles at Re = 40",
                       crop=body_crop(c))
    x, y = csv_column(res["csv"], "x_over_d"), csv_column(res["csv"], "y_over_d")
    sp = csv_column(res["csv"], "speed_over_u")
    cx, cy = c.centre_x / c.d, c.centre_y / c.d
    side = (np.abs(x - cx) < 0.5) & (np.abs(np.abs(y - cy) - 0.9) < 0.3)
    wake = (x > cx + 0.6) & (x < cx + 1.5) & (np.abs(y - cy) < 0.3)
    front = (x < cx - 0.6) & (x > cx - 0.9) & (np.abs(y - cy) < 0.3)
    f = res["facts"]
    f.update(side_speed=float(np.mean(sp[side])), wake_speed=float(np.mean(sp[wake])),
             front_speed=float(np.mean(sp[front])))
    res["text"] = (f"The paper's field at Re = 40 is symmetric: slow before and behind the body, "
                   f"fast at its sides. Here ({src.label}, t U/D = "
                   f"{f['panels'][0]['time_over_d_u']:.4g}) the mean |u|/U of the particles is "
                   f"{f['side_speed']:.3g} beside the body (0.6-1.2 D from the centreline), "
                   f"{f['front_speed']:.3g} just in front of it and {f['wake_speed']:.3g} in the "
                   "first body length behind it: the paper's pattern.")
    return res


def draw_fig12(ctx, fig):
    field_renderer()
    src = ctx.sources.provide("re40", "snapshots")
    res = field_figure(ctx, fig, src, "streamlines", [("the last snapshot, ", None, None, None)],
                       "streamlines at Re = 40")
    c = src.run.config
    x, y = csv_column(res["csv"], "x_over_d"), csv_column(res["csv"], "y_over_d")
    u = csv_column(res["csv"], "u_over_u")
    cx, cy = c.centre_x / c.d, c.centre_y / c.d
    back = (x > cx + 0.5) & (u < 0)
    f = res["facts"]
    f.update(reversed_points=int(back.sum()),
             reversed_above=int((back & (y > cy)).sum()), reversed_below=int((back & (y < cy)).sum()),
             reversed_x_max=float((x[back] - cx).max()) if back.any() else None)
    res["text"] = (f"The paper's streamlines at Re = 40 close into two symmetric eddies behind "
                   f"the body. Here ({src.label}, the last snapshot, t U/D = "
                   f"{f['panels'][0]['time_over_d_u']:.4g}; the upstream seed line and one just "
                   f"behind the body) the streamline points with u < 0 behind the body number "
                   f"{f['reversed_above']} above and {f['reversed_below']} below the centreline, "
                   f"the furthest {num(f['reversed_x_max'], '.3g')} D behind the centre (the "
                   "recirculation, whose mean length Fig 13 gives; the counts follow where the "
                   "seeded lines spiral, not the eddies' sizes).")
    return res


def draw_fig15(ctx, fig):
    field_renderer()
    src = ctx.sources.provide("re200", "phases")
    c = src.run.config
    shots, ph = phase_shots(ctx, src, FIG15_PHASES)
    res = field_figure(ctx, fig, src, "particles", shots, "|u|/U at Re = 200 at two instants",
                       ncol=2, crop=body_crop(c), facts=phase_facts(src, ph))
    x, y = csv_column(res["csv"], "x_over_d"), csv_column(res["csv"], "y_over_d")
    v = csv_column(res["csv"], "v_over_u")
    panel = csv_column(res["csv"], "panel")
    cx, cy = c.centre_x / c.d, c.centre_y / c.d
    near = (x > cx + 1.0) & (x < cx + 3.0) & (np.abs(y - cy) < 0.5)
    vm = [float(np.mean(v[near & (panel == k)])) for k in (1, 2)]
    f = res["facts"]
    f["wake_v_mean"] = vm
    res["text"] = (f"The paper's two instants at Re = 200 show the wake no longer symmetric, "
                   f"swinging from side to side. Here ({src.label}; phase 0 at an up-crossing of "
                   f"Cl at t U/D = {f['t0_over_d_u']:.4g}, T = {f['period_over_d_u']:.4g} D/U) "
                   f"the mean v/U of the particles 1-3 D behind the centre within 0.5 D of the "
                   f"centreline is {vm[0]:+.3g} at phase 0 and {vm[1]:+.3g} at T/2: the wake "
                   "swings to opposite sides half a period apart.")
    return res


def draw_fig16(ctx, fig):
    field_renderer()
    src = ctx.sources.provide("re200", "phases")
    shots, ph = phase_shots(ctx, src, PHASES)
    res = field_figure(ctx, fig, src, "streamlines", shots,
                       "streamlines over one shedding period at Re = 200", ncol=2,
                       facts=phase_facts(src, ph))
    f = res["facts"]
    res["text"] = (f"The paper's streamlines over one period at Re = 200 show a vortex forming at "
                   f"one rear corner, shedding, and the other side doing the same half a period "
                   f"later; at T the picture is that of 0. Here ({src.label}) the five snapshots "
                   f"nearest 0, T/5, 2T/5, 3T/5, 4T/5 after the up-crossing at t U/D = "
                   f"{f['t0_over_d_u']:.4g} (T = {f['period_over_d_u']:.4g} D/U), at "
                   + ", ".join(f"{p['time_over_d_u']:.4g}" for p in f["panels"]) +
                   " D/U (each the snapshot nearest its instant; the streamlines of the grid "
                   "interpolated from the particles, seeded 1.5 D upstream and just behind the "
                   "body). Fig 17 shows the vortices of the same instants.")
    return res


def draw_fig17(ctx, fig):
    field_renderer()
    src = ctx.sources.provide("re200", "phases")
    c = src.run.config
    shots, ph = phase_shots(ctx, src, PHASES)
    res = field_figure(ctx, fig, src, "vorticity", shots,
                       "vorticity omega D/U over one shedding period at Re = 200", ncol=2,
                       facts=phase_facts(src, ph))
    x, y = csv_column(res["csv"], "x_over_d"), csv_column(res["csv"], "y_over_d")
    w = csv_column(res["csv"], "omega_d_over_u")
    panel = csv_column(res["csv"], "panel")
    cx, cy = c.centre_x / c.d, c.centre_y / c.d
    up = (x > cx - 0.5) & (x < cx + 0.5) & (y > cy + 0.5) & (y < cy + 1.0)
    lo = (x > cx - 0.5) & (x < cx + 0.5) & (y < cy - 0.5) & (y > cy - 1.0)
    f = res["facts"]
    f.update(omega_upper_side_mean=float(np.nanmean(w[up & (panel == 1)])),
             omega_lower_side_mean=float(np.nanmean(w[lo & (panel == 1)])),
             omega_max_abs=float(np.nanmax(np.abs(w))))
    res["text"] = (f"The paper's vorticity at Re = 200 is the Karman street with some numerical "
                   f"noise. Here ({src.label}, the five phases of Fig 16) the shear layers leave "
                   f"the sides with omega D/U {f['omega_upper_side_mean']:.3g} on the upper side "
                   f"and {f['omega_lower_side_mean']:+.3g} on the lower (means beside the body, "
                   f"phase 0: negative above, positive below as for flow in +x), rolling up into "
                   f"vortices of alternating sign behind it; the particle noise shows as ripples "
                   f"of the colour, the largest |omega| D/U {f['omega_max_abs']:.3g}.")
    return res


def draw_fig20(ctx, fig):
    field_renderer()
    src = ctx.sources.provide("re1000", "snapshots")
    res = field_figure(ctx, fig, src, "vorticity", [("the last snapshot, ", None, None, None)],
                       "vorticity omega D/U at Re = 1000")
    w = csv_column(res["csv"], "omega_d_over_u")
    f = res["facts"]
    f["omega_max_abs"] = float(np.nanmax(np.abs(w)))
    res["text"] = (f"The paper's vorticity at Re = 1000, against Wang's DNS, shows thinner shear "
                   f"layers than at Re = 200 and a less regular shedding. Here ({src.label}, t "
                   f"U/D = {f['panels'][0]['time_over_d_u']:.4g}) the largest |omega| D/U of the "
                   f"grid is {f['omega_max_abs']:.3g}.")
    return res


# ---- the registry ---------------------------------------------------------------------------

class Fig:
    """One of the paper's figures: number and caption as the paper has them, the file name
    (name.png, name.csv), and either a draw function (a line figure) or, for a field figure,
    what its renderer needs (the state files through pvbatch; not drawn until it exists)."""

    def __init__(self, number, name, caption, draw=None, needs=None, paper=""):
        self.number, self.name, self.caption = number, name, caption
        self.draw, self.needs, self.paper = draw, needs, paper

    @property
    def kind(self):
        return "field" if self.needs else "line"

    @property
    def title(self):
        return f"Fig {self.number}: {self.caption}"


FIGURES = [
    Fig("3", "fig03_channel_velocity", "Velocity nephogram of uniform flow",
        draw=draw_fig3,
        needs={"role": "channel", "data": "the channel run's last snapshot (particles, "
               "velocity)", "draw": "particles coloured by |u|/U over the whole channel"},
        paper="the whole channel's velocity close to 0.0004 m/s everywhere"),
    Fig("4", "fig04_channel_profiles", "The velocity in the x direction at different positions",
        draw=draw_fig4),
    Fig("5", "fig05_forces_re40", "Time history of the drag and lift at Re = 40",
        draw=lambda ctx, f: draw_history(ctx, f, "re40")),
    Fig("6", "fig06_lift_psd_re40", "Power spectral density of lift at Re = 40",
        draw=lambda ctx, f: draw_psd(ctx, f, "re40")),
    Fig("7", "fig07_forces_re200", "Time history of the drag and lift at Re = 200",
        draw=lambda ctx, f: draw_history(ctx, f, "re200")),
    Fig("8", "fig08_lift_psd_re200", "Power spectral density of lift at Re = 200",
        draw=lambda ctx, f: draw_psd(ctx, f, "re200")),
    Fig("9", "fig09_forces_re1000", "Time history of the drag and lift at Re = 1000",
        draw=lambda ctx, f: draw_history(ctx, f, "re1000")),
    Fig("10", "fig10_lift_psd_re1000", "Power spectral density of lift at Re = 1000",
        draw=lambda ctx, f: draw_psd(ctx, f, "re1000")),
    Fig("11", "fig11_flow_re40", "Flow field around the square at Re = 40",
        draw=draw_fig11,
        needs={"role": "re40", "data": "a snapshot of the developed steady flow (the last), "
               "cropped to the body's neighbourhood (an extract's snapshots/ or a run's)",
               "draw": "|u|/U around the body, symmetric: slow in front and behind, fast at "
               "the sides"},
        paper="a symmetric field: low speed before and behind the body, high at its sides"),
    Fig("12", "fig12_streamlines_re40", "Stream-line around the square at Re = 40",
        draw=draw_fig12,
        needs={"role": "re40", "data": "the time-mean field (means.hdf) or the last snapshot",
               "draw": "streamlines around the body showing the pair of symmetric eddies"},
        paper="the symmetric pair of recirculating eddies behind the body"),
    Fig("13", "fig13_centreline", "Time-mean velocity in x direction of y/D = 6",
        draw=draw_fig13),
    Fig("14", "fig14_profiles_re40", "Velocity in x direction at different positions at Re = 40",
        draw=draw_fig14),
    Fig("15", "fig15_flow_re200", "The flow field around the square at Re = 200",
        draw=draw_fig15,
        needs={"role": "re200", "data": "two snapshots in one shedding period, at phases "
               + ", ".join(instants.period_fraction_text(f) for f in FIG15_PHASES) +
               " (mpspost.instants.shedding_phases, nearest_snapshots)",
               "draw": "|u|/U around the body at the two instants: the wake swinging"},
        paper="two instants: the wake is no longer symmetric and swings"),
    Fig("16", "fig16_streamlines_re200", "Stream-line around the square in a period at Re = 200",
        draw=draw_fig16,
        needs={"role": "re200", "data": "five snapshots at phases "
               + ", ".join(instants.period_fraction_text(f) for f in PHASES) +
               " of one period, phase 0 at an up-crossing of Cl "
               "(mpspost.instants.shedding_phases, nearest_snapshots)",
               "draw": "streamlines around the body at each phase"},
        paper="one period of vortex formation and shedding at the corners, the streamlines at T "
              "as at 0"),
    Fig("17", "fig17_vorticity_re200", "Vorticity contours at Re = 200",
        draw=draw_fig17,
        needs={"role": "re200", "data": "the same five phase snapshots as Fig 16",
               "draw": "omega D/U from the particles interpolated to a grid, contours: the "
               "Karman street"},
        paper="the Karman vortex street, with some numerical noise"),
    Fig("18", "fig18_pathlines_re200", "Trajectory of two particles at Re = 200",
        draw=draw_fig18),
    Fig("19", "fig19_cp_re1000", "Mean-pressure coefficient over the cylinder at Re = 1000",
        draw=draw_fig19),
    Fig("20", "fig20_vorticity_re1000", "Vorticity contours around the square at Re = 1000",
        draw=draw_fig20,
        needs={"role": "re1000", "data": "a snapshot of the developed wake, cropped to the "
               "body's neighbourhood", "draw": "omega D/U around the body"},
        paper="vorticity around the body against Wang's DNS; shedding less regular than at "
              "Re = 200"),
]
NOT_DRAWN_FIELD = "not drawn: no draw function"


class Context:
    def __init__(self, sources, mesh, out, pathline_ids, say, quiet):
        self.sources, self.mesh, self.out = sources, mesh, out
        self.pathline_ids, self.say, self.quiet = pathline_ids, say, quiet
        self.cache = {}


def jsonable(o):
    """o with numpy values as Python ones and NaN or inf as null."""
    if isinstance(o, dict):
        return {str(k): jsonable(v) for k, v in o.items()}
    if isinstance(o, (list, tuple, np.ndarray)):
        return [jsonable(v) for v in (o.tolist() if isinstance(o, np.ndarray) else o)]
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (float, np.floating)):
        return float(o) if math.isfinite(o) else None
    return o


def rel(path):
    r = os.path.relpath(path, ROOT)
    return r if not r.startswith("..") else path


def table1_files(out):
    """Table 1 from the committed results (bench/table1.py, one implementation): its rows,
    DIR/table1.csv, and its markdown."""
    import speed_accuracy as sa
    import table1
    cwd = os.getcwd()
    os.chdir(ROOT)  # the table names its sources relative to the checkout, as docs/table1.csv
    try:
        table = table1.build("results")
    except sa.InputError as e:
        raise PostError(str(e)) from None
    finally:
        os.chdir(cwd)
    path = os.path.join(out, "table1.csv")
    table1.write_csv(table, path)
    return table, path, table1.markdown(table)


def runs_table(ctx, sources):
    """For the RUNs given: Cd, St, Cl rms, L/D beside the paper's and the mesh's, as rows."""
    rows = []
    keys = (("cd", "cd_mean", "cd"), ("st", "st_zero_crossing", "st"),
            ("cl_rms", "cl_rms", "cl_rms"), ("cl_rms_lp", "cl_rms_filtered", "cl_rms"),
            ("ld", "recirculation_length_over_d",
                                             "recirculation_length_over_d"))
    for role in ("re40", "re200", "re1000"):
        for kind, folder, _ in sources.cands[role]:
            src = sources.cache.get(folder)
            if src is None or not src.has("forces"):
                continue
            s = src.summary()
            for q, skey, mkey in keys:
                v = s.get(skey)
                if v is None:
                    continue
                paper, mesh = paper_value(RE_OF[role], q), ctx.mesh.value(RE_OF[role], mkey)
                rows.append([RE_OF[role], q, src.rel(), v, paper, mesh,
                             None if mesh in (None, 0) else 100 * (v - mesh) / mesh])
    return rows


# ---- the report -----------------------------------------------------------------------------

def report(out, command, results, sources, table_md, runs_rows):
    """DIR/README.md: the sources, Table 1, and per figure its image (or why it is not drawn)
    and the paragraph comparing it with the paper's."""
    doc = os.path.relpath(os.path.join(ROOT, "docs", "figures.md"), out)
    doc = f"[docs/figures.md]({doc})" if not os.path.relpath(out, ROOT).startswith("..") \
        else "docs/figures.md"
    lines = ["# The paper's figures from mpsflow", "",
             f"Made by `{command}` ({doc}): the figures "
             "of Lan et al. (2022) numbered as the paper numbers them (line plots with "
             "matplotlib, the velocity fields, streamlines and vorticity rendered from the "
             "ParaView state files by pvbatch, docs/paraview.md), the data each shows in the "
             "CSV beside its image, and Table 1. The mesh reference (dashed, "
             "black) is the finest graded OpenFOAM mesh of the same problem "
             "(`results/openfoam/`, bench/openfoam/README.md); the paper's values are dotted.",
             "", "Sources:", ""]
    for role in ROLES:
        used = [s for s in sources.cache.values() if any(
            f == s.folder for _, f, _ in sources.cands[role])]
        if used:
            desc = "; ".join(f"`{s.rel()}` ({s.label}; {KIND_TEXT[s.kind]}" +
                             (f": {sources.used_coarse[role].spec['what']}"
                              if s.coarse and role in sources.used_coarse else "") + ")"
                             for s in used)
            lines.append(f"- {ROLE_TEXT[role]}: {desc}")
    coarse = [m for m in sources.used_coarse.values()]
    if coarse:
        lines += ["", "Figures marked *coarse* read a coarse run the command made because "
                  "neither the committed results nor their extracts (results/extracts/) hold "
                  "a field or snapshots for them; an extract of a D/dx = 25 run "
                  "(docs/figures.md) replaces it."]
    lines += ["", "| Fig | caption (the paper's) | drawn from |", "|---|---|---|"]
    for fig, res in results:
        if res.get("png"):
            what = f"[{os.path.basename(res['png'])}]({os.path.basename(res['png'])})" + \
                (" (coarse)" if res["coarse"] else "")
        else:
            what = res["reason"]
        lines.append(f"| {fig.number} | {fig.caption} | {what} |")
    lines += ["", "## Table 1", "", table_md.replace("Table 1 side by side (",
                                                     "From the committed results ("),
              "", "The same table as CSV: [table1.csv](table1.csv)."]
    if runs_rows:
        lines += ["", "### The runs given", "",
                  "| Re | quantity | run | value | paper | mesh reference | gap to the mesh |",
                  "|---|---|---|---|---|---|---|"]
        for r in runs_rows:
            lines.append(f"| {r[0]} | {QUANTITY_TEXT[r[1]]} | `{r[2]}` | {num(r[3])} | {num(r[4])} | "
                         f"{num(r[5])} | {'-' if r[6] is None else f'{r[6]:+.1f} %'} |")
    for fig, res in results:
        lines += ["", f"## Fig {fig.number}: {fig.caption}", ""]
        if res.get("png"):
            b = os.path.basename(res["png"])
            lines += [f"![Fig {fig.number}]({b})", "",
                      f"Data: [{os.path.basename(res['csv'])}]({os.path.basename(res['csv'])}).",
                      "", res["text"]]
        elif fig.kind == "field":
            n = fig.needs
            lines += [res["reason"][0].upper() + res["reason"][1:] + f". The paper shows "
                      f"{fig.paper}. The figure draws {n['draw']}, from {n['data']} of "
                      f"{ROLE_TEXT[n['role']]}, through pvbatch (pipelines/render.py)."]
        else:
            lines += [res["reason"][0].upper() + res["reason"][1:] + "."]
    path = os.path.join(out, "README.md")
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(tmp, path)
    return path


QUANTITY_TEXT = {"cd": "Cd", "st": "St", "cl_rms": "Cl rms", "cl_rms_lp": "Cl rms low-passed",
                 "ld": "L/D"}
KIND_TEXT = {"run": "given", "committed": "committed result", "extract": "committed extract",
             "coarse": "coarse run made by the command"}


# ---- the command ----------------------------------------------------------------------------

def ids_arg(text):
    try:
        v = [int(s) for s in text.split(",") if s.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a comma-separated list of particle "
                                         "ids") from None
    if not v:
        raise argparse.ArgumentTypeError("no particle id given")
    return v


def main(argv=None):
    ap = argparse.ArgumentParser(prog="figures.py", description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="*", metavar="RUN",
                    help="run folders (default: the committed results, and coarse runs for "
                         "what they lack)")
    ap.add_argument("--out", help="output folder (default: docs/report without RUN, "
                                  "RUN/figures with one)")
    ap.add_argument("--runs", dest="runs_dir", default=os.path.join(ROOT, "runs"),
                    help="where the coarse runs go (default: runs/ of this checkout)")
    ap.add_argument("--coarse", choices=sorted(COARSE), default="paper",
                    help="the coarse runs: paper (the paper's channel at D/dx = 10, default) or "
                         "short (16D x 8D at D/dx = 8, a few D/U: tests)")
    ap.add_argument("--no-runs", action="store_true",
                    help="start no coarse run: figures that need one are listed as not drawn")
    ap.add_argument("--coarse-run", choices=("channel", "re40", "re200"),
                    help="make (or resume, or reuse) this coarse run and draw its figures "
                         "(scripts/main.sh: re200)")
    ap.add_argument("--pathline-ids", type=ids_arg, metavar="ID,ID",
                    help="the particles of Fig 18 (default: chosen, docs/figures.md)")
    ap.add_argument("--mpsflow", help="the mpsflow binary (default $MPSFLOW, then "
                                      "build/solver/mpsflow of this checkout)")
    ap.add_argument("--list", action="store_true", help="list the figures and exit")
    ap.add_argument("--quiet", action="store_true", help="no progress on stderr")
    a = ap.parse_args(argv)
    if a.list:
        for fig in FIGURES:
            print(f"Fig {fig.number:>2}  {fig.kind:5}  {fig.name}: {fig.caption}"
                  + ("" if fig.draw else f" [{NOT_DRAWN_FIELD}]"))
        print("Table 1        table1: Drag coefficient and Strouhal number (bench/table1.py)")
        return 0
    say = (lambda m: None) if a.quiet else (lambda m: print(m, file=sys.stderr, flush=True))
    if a.coarse_run and a.runs:
        ap.error("--coarse-run draws the figures of its own run: give no RUN with it")
    if len(a.runs) > 1 and not a.out:
        ap.error("with several RUNs, name the output folder (--out DIR)")
    command = " ".join([COMMAND] + [rel(x) if os.path.exists(x) else x
                                    for x in (argv if argv is not None else sys.argv[1:])])
    try:
        binary = mpspost.forces.binary(a.mpsflow)
        os.environ["MPSFLOW"] = binary
        runs = list(a.runs)
        if a.coarse_run:
            spec = COARSE[a.coarse].get(a.coarse_run)
            runs = [Coarse(a.coarse_run, spec, a.runs_dir, binary, say, a.quiet).ensure()]
        out = a.out or (os.path.join(runs[0], "figures") if runs else REPORT)
        sources = Sources(runs, a.coarse, a.runs_dir, not a.no_runs, binary, say, a.quiet,
                          "coarse" if a.coarse_run else "run")
        mesh = Mesh()
        try:
            os.makedirs(out, exist_ok=True)
        except OSError as e:
            print(f"{out}: cannot make the output folder: {e.strerror}", file=sys.stderr)
            return 1
        ctx = Context(sources, mesh, out, a.pathline_ids, say, a.quiet)
        results = []
        for fig in FIGURES:
            if fig.draw is None:
                results.append((fig, {"reason": NOT_DRAWN_FIELD}))
                continue
            try:
                say(f"figures: Fig {fig.number} ({fig.name})")
                results.append((fig, fig.draw(ctx, fig)))
            except Missing as e:
                results.append((fig, {"reason": f"not drawn: {e}"}))
        table, tpath, tmd = table1_files(out)
        runs_rows = runs_table(ctx, sources) if sources.given else []
        rpath = report(out, command, results, sources, tmd, runs_rows)
        manifest = {"command": command, "out": rel(out), "report": rel(rpath),
                    "table1": rel(tpath), "figures": []}
        for fig, res in results:
            e = {"number": fig.number, "name": fig.name, "caption": fig.caption,
                 "kind": fig.kind, "drawn": bool(res.get("png"))}
            if res.get("png"):
                e.update(png=rel(res["png"]), csv=rel(res["csv"]), axes_px=res["boxes"],
                         coarse=res["coarse"], sources=[rel(s) for s in res["sources"]],
                         facts=res["facts"])
            else:
                e["reason"] = res["reason"]
                if fig.needs:
                    e["needs"] = fig.needs
            manifest["figures"].append(e)
        mpspost.write_json(os.path.join(out, "figures.json"), jsonable(manifest))
    except PostError as e:
        print(e, file=sys.stderr)
        return 2
    except FigureError as e:
        print(e, file=sys.stderr)
        return e.code
    except OSError as e:
        print(f"{e.filename or 'output'}: cannot write: {e.strerror or e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("figures.py: interrupted (a coarse run keeps its checkpoint: the same command "
              "resumes it)", file=sys.stderr)
        return 4
        if res.get("png"):
            print(f"Fig {fig.number:>2}: {rel(res['png'])}" + (" (coarse)" if res["coarse"]
                                                                else ""))
    groups = {}
    for fig, res in results:
        if not res.get("png"):
            groups.setdefault(res["reason"], []).append(fig.number)
    for reason, numbers in groups.items():
        print(f"Fig{'s' if len(numbers) > 1 else ''} {', '.join(numbers)}: {reason}")
    for r in runs_rows:
        print(f"Re = {r[0]}, {r[2]}: {QUANTITY_TEXT[r[1]]} {num(r[3])} (paper {num(r[4])}, "
              f"mesh reference {num(r[5])}" + ("" if r[6] is None else f", {r[6]:+.1f} %") + ")")
    print(f"Table 1: {rel(tpath)}")
    print(f"report: {rel(rpath)} (figures.json lists every figure, its data and sources)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
