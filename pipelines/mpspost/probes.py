"""probes.py - particle values at probe points, the way the solver's time means take them
(solver/analysis/means.c), so that a window of snapshots gives what means.hdf holds.

Kernel: Shepard's normalised weighted average over the fluid particles (type 0) within the
radius re_p of the probe, with the Zhang-Wan weight of the paper's eq. (3),
    W(r; re_p) = re_p / (0.85 r + 0.15 re_p) - 1  for r < re_p, 0 otherwise,
    f(x) = sum_j W(|r_j - x|) f_j / sum_j W(|r_j - x|);
re_p = means.radius_over_dx dx (2.1 dx by default, docs/case-keys.md). A probe with no fluid
within re_p takes no sample. With zones (resolution.levels > 0) dx is the spacing of the
finest level whose zone, as the case gives it, holds the probe (probe_radius), and each
particle weighs V_j W with V_j = l_j^2, its spacing squared (the snapshots' `size`).
Shepard reproduces a constant exactly and a linear field where
the neighbourhood is symmetric about the probe; the error is then second order,
|f(x) - f_shepard| <= max|Hessian| re_p^2 / 2 (a convex combination of points within re_p).

The neighbour search bins the particles into square cells of side re_p and scans the 3 x 3
cells around each probe (numpy throughout, one pass per cell offset). No periodic images:
a run with geometry.x_boundary = periodic is probed as if the domain ended at its edges."""
import numpy as np


def zhang_wan(r, re):
    """The Zhang-Wan weight W(r; re) (paper eq. 3), 0 at and beyond re."""
    r = np.asarray(r, float)
    return np.where(r < re, re / (0.85 * r + 0.15 * re) - 1.0, 0.0)


def grid_nodes(lo, hi, h, dx):
    """The probe coordinates lo + i h for lo + i h <= hi (to 1e-9 dx), as means.c builds them."""
    n = int(np.floor((hi - lo + 1e-9 * dx) / h)) + 1
    return lo + np.arange(n) * h


def probe_radius(config, qx, qy, radius_over_dx=None):
    """Each probe's Shepard radius (m), as solver/analysis/means.c takes it: radius_over_dx
    (default the case's means.radius_over_dx) times the spacing dx / 2^k of the finest level
    k whose zone (the case's box, edges included) holds the probe; dx's multiple for a
    uniform case."""
    rod = radius_over_dx or config.means_radius_over_dx
    qx, qy = np.asarray(qx, float), np.asarray(qy, float)
    level = np.zeros(np.broadcast(qx, qy).shape, dtype=np.int64)
    for k, (x0, x1, y0, y1) in enumerate(config.zones, 1):
        # a zone nests inside the one before it, so the last that holds the probe is finest
        level = np.where((qx >= x0) & (qx <= x1) & (qy >= y0) & (qy <= y1), k, level)
    return rod * config.dx / 2.0 ** level


def shepard(px, py, values, qx, qy, re, volume=None):
    """Shepard interpolation with the Zhang-Wan weight at radius re (m; one value, or one
    per probe in qx's shape) of the particles at (px, py) carrying the arrays in `values` (a
    list of (N,) arrays), at the probes (qx, qy) (arrays of one shape), each particle's
    weight times volume[j] where given (particles of several sizes). Returns (list of
    interpolated arrays, NaN where no particle is within re; the weight sum, 0 there)."""
    qshape = np.shape(qx)
    qx = np.ravel(np.asarray(qx, float))
    qy = np.ravel(np.asarray(qy, float))
    rq = np.ravel(np.broadcast_to(np.asarray(re, float), qshape))
    if rq.size and rq.min() < rq.max():  # several radii: each probe set at its own cells
        out = [np.full(qx.size, np.nan) for _ in values]
        sw = np.zeros(qx.size)
        for r in np.unique(rq):
            at = rq == r
            o, w = shepard(px, py, values, qx[at], qy[at], float(r), volume)
            for a, b in zip(out, o):
                a[at] = b
            sw[at] = w
        return [a.reshape(qshape) for a in out], sw.reshape(qshape)
    re = float(rq[0]) if rq.size else 0.0  # no probes: the radius is never used
    px = np.asarray(px, float)
    py = np.asarray(py, float)
    nq = qx.size
    sw = np.zeros(nq)
    sums = [np.zeros(nq) for _ in values]
    if px.size and nq:
        x0 = min(px.min(), qx.min()) - re
        y0 = min(py.min(), qy.min()) - re
        ncx = int((max(px.max(), qx.max()) - x0) // re) + 3
        ncy = int((max(py.max(), qy.max()) - y0) // re) + 3
        pc = ((py - y0) // re).astype(np.int64) * ncx + ((px - x0) // re).astype(np.int64)
        order = np.argsort(pc, kind="stable")
        start = np.searchsorted(pc[order], np.arange(ncx * ncy + 1))
        qcx = ((qx - x0) // re).astype(np.int64)
        qcy = ((qy - y0) // re).astype(np.int64)
        vals = [np.asarray(v, float) for v in values]
        for oy in (-1, 0, 1):
            for ox in (-1, 0, 1):
                c = (qcy + oy) * ncx + (qcx + ox)  # probes are >= 1 cell inside the bins
                s0, s1 = start[c], start[c + 1]
                cnt = s1 - s0
                total = int(cnt.sum())
                if total == 0:
                    continue
                qi = np.repeat(np.arange(nq), cnt)
                first = np.repeat(s0 - (np.cumsum(cnt) - cnt), cnt)
                pj = order[first + np.arange(total)]
                r = np.hypot(px[pj] - qx[qi], py[pj] - qy[qi])
                w = zhang_wan(r, re)
                if volume is not None:
                    w = w * volume[pj]
                sw += np.bincount(qi, w, nq)
                for s, v in zip(sums, vals):
                    s += np.bincount(qi, w * v[pj], nq)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = [np.where(sw > 0, s / np.where(sw > 0, sw, 1.0), np.nan).reshape(qshape)
               for s in sums]
    return out, sw.reshape(qshape)
