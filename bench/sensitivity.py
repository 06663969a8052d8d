#!/usr/bin/env python3
"""Cd, Cl and St of force series over a fixed window, for the tolerance and time-step studies.

usage: bench/sensitivity.py --d-over-u S --from T0 --to T1 [--block B] LABEL=FORCES_CSV[.gz] ...

Independent of `mpsflow summarize` (its rule picks its own window per run; here every run gets
the same window, so they compare): Cl is low-passed at f D/U = 0.5 (the averaging rule's
screen filter, docs/statistics.md) by FFT; St = (number of up-crossings - 1) / (time between
the first and the last) * D/U, the crossings within EDGE = 2 D/U (the filter's reach, 1/0.5)
of the window's ends left out: the FFT's filter is circular, so it joins the window's end to
its start and put a false crossing there (a 3.96 D/U "period" where the others were
6.4-6.7, St 1.9 % high over 110-250 D/U at Re = 200); Cd, its pressure and viscous parts and
the raw Cl rms are averaged over those whole periods.
St's statistical error: St * s_T / (T sqrt(N)), s_T the standard deviation of the N periods
about their mean T (independent periods: the error of their sum grows as sqrt(N)); Cd's: the
standard error of its B D/U block means over the window (block_error; B = 10 unless --block).
The block error holds where the blocks are independent: a wake whose drag wanders on a longer
scale than B needs a larger B (the error then grows with B; compare B = 10, 20, 30).
Prints a markdown table, one row per series."""
import argparse, gzip, sys
import numpy as np


def load(path):
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt") as f:
        names = f.readline().strip().split(",")
        data = np.loadtxt(f, delimiter=",")
    return {n: data[:, k] for k, n in enumerate(names)}


def block_error(t, x, t0, t1, block):
    """Standard error of the mean of x over [t0, t1] from its block means (block in t's units;
    the window's length rounded to whole blocks, at least two)."""
    m = (t >= t0) & (t <= t1)
    nb = int(round((t1 - t0) / block))
    if nb < 2:
        return float("nan")
    means = [x[m & (t >= t0 + k * block) & (t < t0 + (k + 1) * block)].mean() for k in range(nb)]
    return float(np.std(means, ddof=1) / np.sqrt(nb))


EDGE = 2.0  # D/U: the low-pass filter's reach, 1 / (f D/U = 0.5)


def stats(s, du, t0, t1, block=10.0):
    t = s["time_s"] / du
    m = (t >= t0) & (t <= t1)
    t, cd, cl = t[m], s["cd"][m], s["cl"][m]
    cdp, cdv = s["cd_pressure"][m], s["cd_viscous"][m]
    if len(t) < 16:
        raise SystemExit(f"only {len(t)} samples in [{t0}, {t1}] D/U")
    cd_err = block_error(t, cd, t0, t1, block)
    dt = np.median(np.diff(t))
    f = np.fft.rfftfreq(len(cl), dt)
    low = np.fft.irfft(np.fft.rfft(cl - cl.mean()) * (f <= 0.5), len(cl)) + cl.mean()
    up = np.nonzero((low[:-1] < 0) & (low[1:] >= 0))[0]
    up = up[(t[up] >= t0 + EDGE) & (t[up + 1] <= t1 - EDGE)]  # the circular filter's ends
    if len(up) < 3:
        return dict(cd=cd.mean(), cd_err=cd_err, cdp=cdp.mean(), cdv=cdv.mean(),
                    st=float("nan"), st_err=float("nan"), periods=0,
                    clrms=np.std(cl), clf=np.std(low))
    tu = t[up] - low[up] * (t[up + 1] - t[up]) / (low[up + 1] - low[up])
    w = slice(up[0], up[-1] + 1)
    periods = np.diff(tu)
    st = (len(up) - 1) / (tu[-1] - tu[0])
    return dict(cd=cd[w].mean(), cd_err=cd_err, cdp=cdp[w].mean(), cdv=cdv[w].mean(),
                st=st, periods=len(up) - 1,
                st_err=st * np.std(periods, ddof=1) / periods.mean() / np.sqrt(len(periods)),
                clrms=np.sqrt(np.mean(cl[w] ** 2)), clf=np.sqrt(np.mean(low[w] ** 2)))


def main():
    a = argparse.ArgumentParser()
    a.add_argument("--d-over-u", type=float, required=True)
    a.add_argument("--from", dest="t0", type=float, required=True)
    a.add_argument("--to", dest="t1", type=float, required=True)
    a.add_argument("--block", type=float, default=10.0, help="Cd error's block, D/U (default 10)")
    a.add_argument("series", nargs="+")
    o = a.parse_args()
    print(f"| run | window (D/U) | periods | Cd (error) | Cd pressure / viscous | St (error) | Cl rms raw / low-passed |")
    print("|---|---|---|---|---|---|---|")
    for item in o.series:
        label, path = item.split("=", 1)
        r = stats(load(path), o.d_over_u, o.t0, o.t1, o.block)
        print(f"| {label} | {o.t0:g}-{o.t1:g} | {r['periods']} | {r['cd']:.4f} ({r['cd_err']:.1g}) | "
              f"{r['cdp']:.4f} / {r['cdv']:.4f} | "
              f"{r['st']:.4f} ({r['st_err']:.1g}) | "
              f"{r['clrms']:.3f} / {r['clf']:.3f} |")


if __name__ == "__main__":
    sys.exit(main())
