#!/usr/bin/python3
"""The resolution study's extrapolation (bench/speed_accuracy.py) against analytic data.

- richardson: f(h) = f0 + C h^p sampled at three unequal spacings gives back f0 and p;
  differences of opposite sign give no order.
- fit_all: four exact samples give back f0 and p (to the p scan's step of 0.01) with chi^2 ~ 0;
  one sample moved by ten errors gives a chi^2 far above its one degree of freedom.
- spread: for errors small enough that the extrapolation is linear in the data, the
  16th-84th percentile half-width of the Monte Carlo draws equals the delta-method standard
  deviation (finite-difference gradient of f0 in the three values) to 5 %.
Exit 0 when every check holds, 1 otherwise."""
import math

from benchcheck import check, finish, load_bench

sa = load_bench("speed_accuracy")

f0, c, p = 1.5, 0.8, 1.7
f = lambda h: f0 + c * h ** p
hs = [1 / 25, 1 / 20, 1 / 15]
g0, q, note = sa.richardson(hs, [f(h) for h in hs])
check("richardson recovers f0", g0 is not None and abs(g0 - f0) < 1e-9, f"{g0} vs {f0} ({note})")
check("richardson recovers p", q is not None and abs(q - p) < 1e-6, f"{q} vs {p}")
g0, q, note = sa.richardson(hs, [1.00, 1.01, 1.005])
check("oscillating differences give no order", g0 is None and "oscillating" in note, note)

rows = lambda fs, es: [{"resolution": r, "cd": v, "cd_err": e} for r, v, e in zip(res, fs, es)]
res = [10, 15, 20, 25]
g = lambda h: 2.0 + 3.0 * h ** 1.3
fit = sa.fit_all(rows([g(1 / r) for r in res], [1e-3] * 4), "cd")
check("fit_all recovers f0", abs(fit[0] - 2.0) < 2e-3, f"{fit[0]:.5f} vs 2")
check("fit_all recovers p", abs(fit[1] - 1.3) < 0.011, f"{fit[1]:.2f} vs 1.3")
check("fit_all chi^2 of exact data", fit[2] < 1e-2 and fit[3] == 1, f"{fit[2]:.3g} on {fit[3]}")
moved = [g(1 / r) for r in res]
moved[1] += 10e-3
fit = sa.fit_all(rows(moved, [1e-3] * 4), "cd")
check("fit_all chi^2 of an outlier", fit[2] > 10, f"{fit[2]:.3g} on {fit[3]}")

# spread against the delta method, the three finest of `res`, errors 2e-5
err = 2e-5
ref = rows([f(1 / r) for r in res], [err] * 4)
fine = ref[-3:][::-1]
base = sa.richardson([1 / r["resolution"] for r in fine], [r["cd"] for r in fine])[0]
var = 0.0
for k in range(3):
    vals = [r["cd"] for r in fine]
    vals[k] += 1e-7
    d = (sa.richardson([1 / r["resolution"] for r in fine], vals)[0] - base) / 1e-7
    var += (d * err) ** 2
lo, hi, _, _, none = sa.spread(ref, "cd")
half = 0.5 * (hi - lo)
check("spread brackets the extrapolation", lo < base < hi, f"{lo:.6f} < {base:.6f} < {hi:.6f}")
check("spread half-width = delta-method sigma", abs(half / math.sqrt(var) - 1) < 0.05,
      f"{half:.3g} vs {math.sqrt(var):.3g}")
check("spread: every draw has an order", none == 0.0, f"{none:.3f} without")

finish()
