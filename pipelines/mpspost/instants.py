"""instants.py - which snapshots and particles a figure of a run shows: the block of closely
spaced snapshots a run writes for its pathlines and phases (a restart with a shorter
output.snapshot_interval, docs/figures.md), the instants of one shedding period at given
phases (phase 0 at an up-crossing of the low-passed lift, as the paper's Figs 16-17), the
snapshot nearest each instant, and the particle ids whose paths show the flow reversing behind
the body (the paper's Fig 18).

The up-crossing and the period come from `mpsflow summarize` (forces.force_statistics): its
averaging window ends at an up-crossing of the lift low-passed at 5 St, and St is the mean
frequency of those crossings (docs/statistics.md), so no second crossing detector exists."""
import numpy as np

from .runfolder import FLUID, PostError
from .tracks import pathlines

# two spacings of snapshots are the same to this fraction (the steps are integers)
SPACING_TOL = 0.01


# the largest spacing of snapshots a path or a phase is drawn from: a particle at U moves
# one body side in it
MAX_SPACING_D_U = 1.0


def dense_block(run, min_count=3, max_spacing_d_u=MAX_SPACING_D_U):
    """The latest block of consecutive snapshots at the series' smallest spacing, which must
    be at most max_spacing_d_u: [(time_s, path)]. The smallest spacing that at least
    min_count snapshots in a row keep: a run started from another run's state (--init-from,
    --restart) begins with a shorter gap, from its first step to the next multiple of the
    interval, which alone is no block. PostError when the run has fewer than min_count
    snapshots so spaced."""
    series = run.series()
    if len(series) < min_count:
        raise PostError(f"{run.path('particles.hdf.series')}: {len(series)} snapshots; a "
                        f"block of at least {min_count} closely spaced ones is needed")
    t = np.array([s[0] for s in series])
    gaps = np.diff(t)

    def longest_run(close):
        best = run_ = 0
        for c in close:
            run_ = run_ + 1 if c else 0
            best = max(best, run_)
        return best
    h = gaps.min()
    for g in np.unique(gaps):  # ascending: the first spacing that min_count snapshots keep
        if longest_run(gaps <= g * (1.0 + SPACING_TOL)) >= min_count - 1:
            h = g
            break
    if h > max_spacing_d_u * run.config.d_over_u * (1.0 + SPACING_TOL):
        raise PostError(f"{run.path('particles.hdf.series')}: snapshots at least "
                        f"{h / run.config.d_over_u:g} D/U apart; pathlines and phases want a "
                        f"block {max_spacing_d_u:g} D/U apart or closer")
    close = gaps <= h * (1.0 + SPACING_TOL)
    end = len(close) - 1
    while end >= 0 and not close[end]:
        end -= 1
    start = end
    while start - 1 >= 0 and close[start - 1]:
        start -= 1
    block = series[start:end + 2] if end >= 0 else []
    if len(block) < min_count:
        raise PostError(f"{run.path('particles.hdf.series')}: no block of {min_count} "
                        f"snapshots at the smallest spacing ({h:g} s)")
    return block


def shedding_phases(run, stats, fractions, span):
    """The instants t0 + f T (s) of one shedding period for each phase fraction f: T = 1/St
    (st_zero_crossing, D/U), t0 the last up-crossing of summarize's low-passed lift
    (avg_end_over_d_u) moved back by k whole mean periods, k the smallest that puts every
    instant within span (t_first, t_last) in s. A dict t0_s, period_s, periods_back (k: the
    phase error grows with k times the periods' scatter), instants [(f, t_s)]. PostError
    when the force statistics give no shedding period or no k fits."""
    c = run.config
    du = c.d_over_u
    st = stats.get("st_zero_crossing") if stats else None
    end = stats.get("avg_end_over_d_u") if stats else None
    if not st or end is None:
        why = stats.get("error") or stats.get("stats_note") or "steady" if stats else "none"
        raise PostError(f"{run.forces_path() or run.path('forces.csv')}: no shedding period "
                        f"in the force statistics ({why})")
    period = du / st
    t_end = end * du
    fmax = max(fractions)
    k = 0
    while t_end - k * period + fmax * period > span[1] + 1e-9 * period:
        k += 1
    t0 = t_end - k * period
    if t0 < span[0] - 1e-9 * period:
        raise PostError(f"{run.path('particles.hdf.series')}: no up-crossing of the lift with "
                        f"one period ({period / du:.4g} D/U) of snapshots after it within "
                        f"{span[0] / du:.6g} .. {span[1] / du:.6g} D/U")
    return {"t0_s": t0, "period_s": period, "periods_back": k,
            "instants": [(f, t0 + f * period) for f in fractions]}


def nearest_snapshots(series, times):
    """For each time (s), the (time_s, path) of the series' snapshot nearest to it."""
    t = np.array([s[0] for s in series])
    return [series[int(np.argmin(np.abs(t - x)))] for x in times]


def reversal(run, x, y):
    """How far (m) each track (rows of x, y; NaN where absent) moves against the stream
    behind the body: the sum of the upstream steps taken with both ends behind its rear face
    (x > centre_x + D/2) and within a body height of the centreline."""
    c = run.config
    x0, x1 = x[:, :-1], x[:, 1:]
    behind = (x0 > c.centre_x + 0.5 * c.d) & (x1 > c.centre_x + 0.5 * c.d) & \
        (np.abs(y[:, :-1] - c.centre_y) < c.d)
    back = np.where(behind & np.isfinite(x0) & np.isfinite(x1), np.maximum(x0 - x1, 0.0), 0.0)
    return back.sum(axis=1)


def choose_pathline_ids(run, block, per_side=1):
    """The fluid particles upstream of the body in the block's first snapshot (x within 0.75
    D to 2.5 D in front of its centre, 0.1 D to 0.75 D to either side of the centreline)
    whose paths over the block move furthest upstream behind the body (reversal()): the
    per_side best above the centreline and the per_side best below (ties: the smaller id).
    A dict ids (above first), side ('above'/'below'), reversal_m, candidates, and the
    tracks of the chosen ids (tracks.pathlines's dict)."""
    c = run.config
    first = run.snapshot(block[0][1])
    px, py = first.points[:, 0], first.points[:, 1]
    off = py - c.centre_y
    pick = (first.type == FLUID) & (px > c.centre_x - 2.5 * c.d) & \
        (px < c.centre_x - 0.75 * c.d) & (np.abs(off) > 0.1 * c.d) & \
        (np.abs(off) < 0.75 * c.d)
    ids = np.sort(first.id[pick])
    if ids.size == 0:
        raise PostError(f"{block[0][1]}: no fluid particle upstream of the body to follow")
    window = (block[0][0], block[-1][0])
    tr = pathlines(run, ids, window)
    score = reversal(run, tr["x"], tr["y"])
    above = tr["y"][:, 0] > c.centre_y
    chosen, sides = [], []
    for side, mask in (("above", above), ("below", ~above)):
        k = np.nonzero(mask)[0]
        # the largest reversal first, then the smaller id (ids are sorted)
        order = k[np.lexsort((ids[k], -score[k]))][:per_side]
        chosen += list(order)
        sides += [side] * len(order)
    chosen = np.array(chosen, dtype=np.int64)
    sel = {"t_s": tr["t_s"], "ids": ids[chosen], "x": tr["x"][chosen], "y": tr["y"][chosen],
           "type": tr["type"][chosen], "files": tr["files"]}
    return {"ids": [int(i) for i in ids[chosen]], "side": sides,
            "reversal_m": [float(score[k]) for k in chosen], "candidates": int(ids.size),
            "tracks": sel}


def period_fraction_text(f):
    """'0', 'T/5', '2T/5', 'T/2' ... for a phase fraction (fifths and halves)."""
    for den in (5, 2):
        num = f * den
        if abs(num - round(num)) < 1e-9:
            n = int(round(num))
            return "0" if n == 0 else ("T" if n == den else
                                       f"{'' if n == 1 else n}T/{den}")
    return f"{f:g} T"


__all__ = ["dense_block", "shedding_phases", "nearest_snapshots", "reversal",
           "choose_pathline_ids", "period_fraction_text"]
