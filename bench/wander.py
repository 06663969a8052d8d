#!/usr/bin/env python3
"""How far the mean drag of a force series wanders: block means at several block lengths.

usage: bench/wander.py --d-over-u S [--from T0] [--to T1] [--blocks 10,20,40]
                       [--windows A-B,C-D] LABEL=FORCES_CSV[.gz] ...

The record over [T0, T1] (default: all of it) is cut into whole blocks of B D/U, for each B of
--blocks. Per block length it prints the number of blocks, the standard deviation s_B of their
Cd means and their lag-one autocorrelation r_B. For a stationary series with a finite
correlation time tau, s_B^2 -> 2 tau sigma^2 / B once B >> tau, so s_B sqrt(B) levels off and
r_B falls to zero; while s_B sqrt(B) still grows with B (r_B > 0), the drag wanders on a scale
longer than B, and an error computed from such blocks is a lower bound.
--windows: each window's Cd mean, and its error s_B sqrt(B / L) for every B (L the window's
length): the error a mean over L D/U has when its B-blocks are independent, with s_B pooled
from the whole record rather than from the few blocks inside one window (sensitivity.py's
block error, which from n blocks is itself uncertain by about 1/sqrt(2 (n - 1)): 71 % at
two blocks, 27 % at eight).
Prints markdown tables. Independent of `mpsflow summarize`."""
import argparse
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sensitivity import load  # noqa: E402


def block_means(t, x, t0, t1, block):
    """Means of x over the whole blocks [t0 + k block, t0 + (k + 1) block) inside [t0, t1]."""
    n = int(math.floor((t1 - t0) / block + 1e-9))
    k = np.floor((t - t0) / block).astype(np.int64)
    inside = (t >= t0) & (k < n)
    sums = np.bincount(k[inside], weights=x[inside], minlength=n)
    counts = np.bincount(k[inside], minlength=n)
    return sums[counts > 0] / counts[counts > 0]


def block_stats(t, x, t0, t1, block):
    """(number of blocks, std of the block means (ddof 1), their lag-one autocorrelation)."""
    m = block_means(t, x, t0, t1, block)
    if len(m) < 3:
        return len(m), float("nan"), float("nan")
    d = m - m.mean()
    r1 = float(np.dot(d[:-1], d[1:]) / np.dot(d, d)) if np.dot(d, d) > 0 else float("nan")
    return len(m), float(np.std(m, ddof=1)), r1


def main():
    a = argparse.ArgumentParser()
    a.add_argument("--d-over-u", type=float, required=True, help="D/U in seconds")
    a.add_argument("--from", dest="t0", type=float, help="D/U (default: the record's start)")
    a.add_argument("--to", dest="t1", type=float, help="D/U (default: the record's end)")
    a.add_argument("--blocks", default="10,20,40", help="block lengths, D/U (default 10,20,40)")
    a.add_argument("--windows", default="", help="A-B,C-D: windows (D/U) to give errors for")
    a.add_argument("series", nargs="+")
    o = a.parse_args()
    blocks = [float(b) for b in o.blocks.split(",")]
    windows = [tuple(float(v) for v in w.split("-")) for w in o.windows.split(",") if w]
    for item in o.series:
        label, path = item.split("=", 1)
        s = load(path)
        t, cd = s["time_s"] / o.d_over_u, s["cd"]
        t0 = t[0] if o.t0 is None else o.t0
        t1 = t[-1] if o.t1 is None else o.t1
        print(f"{label}: {path}, Cd over {t0:g}-{t1:g} D/U, mean {cd[(t >= t0) & (t <= t1)].mean():.4f}")
        print()
        print("| B (D/U) | blocks | s_B | s_B sqrt(B) | r_B |")
        print("|---|---|---|---|---|")
        sb = {}
        for b in blocks:
            n, sd, r1 = block_stats(t, cd, t0, t1, b)
            sb[b] = sd
            print(f"| {b:g} | {n} | {sd:.4f} | {sd * math.sqrt(b):.3f} | {r1:+.2f} |")
        if windows:
            print()
            print("| window (D/U) | Cd | " + " | ".join(f"error, B = {b:g}" for b in blocks) + " |")
            print("|---|---|" + "---|" * len(blocks))
            for w0, w1 in windows:
                m = (t >= w0) & (t <= w1)
                errs = " | ".join(f"{sb[b] * math.sqrt(b / (w1 - w0)):.3f}" for b in blocks)
                print(f"| {w0:g}-{w1:g} | {cd[m].mean():.4f} | {errs} |")
        print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
