#!/usr/bin/python3
"""coeffs.py - the JSON line of bench/openfoam/run.sh from an OpenFOAM forceCoeffs file.

usage: /usr/bin/python3 bench/openfoam/coeffs.py COEFFICIENT_DAT --re RE --cells-per-d N
           --cells C --end-time-d-u T --wall-s W --u U --d D [--max-co CO] [--machine TEXT]
           [--forces FORCE_DAT]
Reads postProcessing/forceCoeffs/0/coefficient.dat (v1912: '#'-comment header, the last
'# Time ...' line naming the tab-separated columns; one row per time step) and prints one
JSON line. Takes a fraction of a second.

The statistics follow mpsflow's rule (solver/stats.c, docs/statistics.md) where it is simple:
  - times in D/U; the window is the second half, [T/2, T] with T the last time written;
  - cd_mean: trapezoid-rule mean of Cd over the window (ends interpolated linearly);
  - st: up-crossings of Cl about its window mean, armed only after Cl went below the mean by
    0.2 rms (hysteresis), interpolated linearly; St = (number of periods) / (last - first
    crossing); null with fewer than two crossings (no shedding in the window);
  - dt_over_d_u: mean step, last time / number of rows (forceCoeffs writes every step);
  - cd_pressure_mean, cd_viscous_mean (with --forces: postProcessing/forces/0/force.dat, v1912
    rows 'TIME (total) (pressure) (viscous)'): the x force's two parts over the same window,
    / (0.5 rho U^2 Aref) with rho = rhoInf = 1 and Aref from the coefficient file's header.
numpy only (Debian's python3-numpy).
"""
import argparse
import json
import math
import sys

import numpy as np


def read_coefficients(path):
    names = None
    rows = []
    header = {}
    with open(path) as f:
        for line in f:
            if line.startswith('#'):
                words = line[1:].split()
                if words and words[0] == 'Time':
                    names = words
                elif len(words) == 3 and words[1] == ':':
                    header[words[0]] = words[2]
                continue
            if line.strip():
                rows.append([float(w) for w in line.split()])
    if names is None or not rows:
        raise SystemExit(f'coeffs.py: {path}: no "# Time ..." header or no rows')
    data = np.array(rows)
    cols = {name: data[:, k] for k, name in enumerate(names) if k < data.shape[1]}
    for need in ('Time', 'Cd', 'Cl'):
        if need not in cols:
            raise SystemExit(f'coeffs.py: {path}: no column {need} (columns: {" ".join(names)})')
    return cols['Time'], cols['Cd'], cols['Cl'], header


def read_rows(path):
    """The numbers of an OpenFOAM function-object .dat file, one list per row: comment and
    blank lines skipped, vector brackets dropped."""
    rows = []
    with open(path) as f:
        for line in f:
            if line.startswith('#') or not line.strip():
                continue
            rows.append([float(w) for w in line.replace('(', ' ').replace(')', ' ').split()])
    return rows


def read_forces(path):
    """Time and the x components of the pressure and viscous force from force.dat."""
    data = np.array(read_rows(path))
    if data.ndim != 2 or data.shape[1] < 10:
        raise SystemExit(f'coeffs.py: {path}: want rows TIME (3 total) (3 pressure) (3 viscous)')
    return data[:, 0], data[:, 4], data[:, 7]


def window_mean(t, y, a, b):
    """Trapezoid mean of y over [a, b], the ends interpolated linearly."""
    inside = (t > a) & (t < b)
    tt = np.concatenate(([a], t[inside], [b]))
    yy = np.concatenate(([np.interp(a, t, y)], y[inside], [np.interp(b, t, y)]))
    return float(np.sum(0.5 * (yy[1:] + yy[:-1]) * np.diff(tt)) / (b - a))


def upcrossings(t, x, level, hysteresis):
    out = []
    armed = False
    for i in range(len(t) - 1):
        a, b = x[i] - level, x[i + 1] - level
        if a < -hysteresis:
            armed = True
        if armed and a < 0.0 <= b:
            out.append(t[i] + (t[i + 1] - t[i]) * (-a / (b - a)))
            armed = False
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('file')
    ap.add_argument('--re', type=float, required=True)
    ap.add_argument('--cells-per-d', type=int, required=True)
    ap.add_argument('--cells', type=int, required=True)
    ap.add_argument('--end-time-d-u', type=float, required=True)
    ap.add_argument('--wall-s', type=float, required=True)
    ap.add_argument('--u', type=float, required=True, help='inflow velocity, m/s')
    ap.add_argument('--d', type=float, required=True, help='body side, m')
    ap.add_argument('--max-co', type=float)
    ap.add_argument('--machine')
    ap.add_argument('--forces', help='postProcessing/forces/0/force.dat of the same run')
    args = ap.parse_args()

    t, cd, cl, header = read_coefficients(args.file)
    t = t * args.u / args.d  # D/U
    t_last = float(t[-1])
    a, b = 0.5 * t_last, t_last
    cd_mean = window_mean(t, cd, a, b)
    cl_mean = window_mean(t, cl, a, b)
    w = (t >= a) & (t <= b)
    cl_rms = math.sqrt(max(window_mean(t, (cl - cl_mean) ** 2, a, b), 0.0))
    tc = upcrossings(t[w], cl[w], cl_mean, 0.2 * cl_rms)
    periods = len(tc) - 1
    st = periods / (tc[-1] - tc[0]) if periods >= 1 else None
    cd_p = cd_v = None
    if args.forces:
        tf, fp, fv = read_forces(args.forces)
        tf = tf * args.u / args.d
        q = 0.5 * float(header['magUInf']) ** 2 * float(header['Aref'])
        cd_p, cd_v = window_mean(tf, fp, a, b) / q, window_mean(tf, fv, a, b) / q

    def r(x, digits=6):
        return None if x is None or not math.isfinite(x) else float(f'{x:.{digits}g}')

    line = {
        'code': 'pimpleFoam',
        're': r(args.re),
        'cells_per_d': args.cells_per_d,
        'cells': args.cells,
        'dt_over_d_u': r(t_last / len(t)),
        'end_time_d_u': r(t_last),
        'wall_s': r(args.wall_s, 4),
        's_per_d_u': r(args.wall_s / t_last, 4),
        'cd_mean': r(cd_mean),
        'st': r(st),
        'cd_pressure_mean': r(cd_p),
        'cd_viscous_mean': r(cd_v),
        'coefficients_file': args.file,
        # beyond the chart's fields: what a reader needs to trust st and the timing
        'cl_rms': r(cl_rms),
        'periods': max(periods, 0),
        'steps': len(t),
        'max_co': r(args.max_co) if args.max_co is not None else None,
        'openfoam': 'v1912',
    }
    if args.machine:
        line['machine'] = args.machine
    if abs(t_last - args.end_time_d_u) > 1e-6 * args.end_time_d_u:
        print(f'coeffs.py: warning: the file ends at {t_last:.6g} D/U, the run was asked for '
              f'{args.end_time_d_u:.6g}', file=sys.stderr)
    print(json.dumps(line))


if __name__ == '__main__':
    main()
