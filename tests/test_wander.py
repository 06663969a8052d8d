#!/usr/bin/python3
"""bench/wander.py's block statistics against the exact ones of an AR(1) series.

x_i = phi x_{i-1} + e_i, e_i ~ N(0, 1): the mean of n consecutive samples has variance
    (1 / n^2) sigma^2 [n + 2 sum_{k=1}^{n-1} (n - k) phi^k],  sigma^2 = 1 / (1 - phi^2),
and consecutive block means have a covariance that falls as phi^n. On 2,000,000 samples
(seeded), for blocks of 200 and 1000 samples (10,000 and 2,000 blocks), s_B must match the
exact standard deviation within 5 % (the sampling error of s_B is 1/sqrt(2 N): 0.7 and 1.6 %),
and r_B must lie within 0.05 / 0.08 of the exact lag-one correlation (0.158 / 0.026; its
sampling error is about 1/sqrt(N): 0.01 / 0.022); the same series with its blocks of 200
shuffled out of order must give |r_B| < 0.05 (the lag is read in time order: the ordered
series' 0.158 is three tolerances away). Exit 0 when every check holds, 1 otherwise."""
import math

import numpy as np

from benchcheck import check, finish, load_bench

wd = load_bench("wander")

rng = np.random.default_rng(20261220)
phi, n_samples, dt = 0.98, 2_000_000, 0.01
e = rng.standard_normal(n_samples)
x = np.empty(n_samples)
x[0] = e[0] / math.sqrt(1 - phi * phi)
for i in range(1, n_samples):  # plain loop: 2e6 steps take about a second
    x[i] = phi * x[i - 1] + e[i]
t = np.arange(n_samples) * dt


def exact_sd(n):
    k = np.arange(1, n)
    var = (n + 2 * np.sum((n - k) * phi ** k)) / (1 - phi * phi) / n ** 2
    return math.sqrt(var)


def exact_r1(n):
    # covariance of adjacent block means: (1/n^2) sigma^2 sum_{i,j} phi^{|i - j|}, i in one block,
    # j in the next: sigma^2 phi (1 - phi^n)^2 / (n (1 - phi))^2
    cov = phi * (1 - phi ** n) ** 2 / (n * (1 - phi)) ** 2 / (1 - phi * phi)
    return cov / exact_sd(n) ** 2


for n in (200, 1000):
    block = n * dt
    nb, sd, r1 = wd.block_stats(t, x, 0.0, t[-1] + dt, block)
    want = exact_sd(n)
    check(f"s_B, blocks of {n}", nb == n_samples // n and abs(sd / want - 1) < 0.05,
          f"{nb} blocks, s_B {sd:.5f} vs exact {want:.5f} ({100 * (sd / want - 1):+.2f} %)")
    check(f"r_B, blocks of {n}", abs(r1 - exact_r1(n)) < (0.05 if n == 200 else 0.08), f"{r1:+.3f} vs exact {exact_r1(n):+.3f}")

# Shuffle whole blocks of 200 samples: the same block means, no order between them.
perm = rng.permutation(n_samples // 200)
xs = x.reshape(-1, 200)[perm].ravel()
_, _, r1 = wd.block_stats(t, xs, 0.0, t[-1] + dt, 200 * dt)
check("r_B of shuffled blocks", abs(r1) < 0.05, f"{r1:+.3f}")

finish()
