#!/usr/bin/python3
"""check_regression.py - a short coarse run's forces against the committed reference
(tests/reference/regression-forces.csv, produced with the code of e91ea88's parent, before the
step was made faster; its first line names the commit and the command).

usage: check_regression.py REFERENCE RUN_DIR PPE_TOL

Tolerance, from the PPE tolerance: every Cd, Cl and their parts within 20 * ppe_tol * max|Cd|
of the reference. Measured over these 40 steps: IC(0)-CG, AMG-CG and CHOLMOD agree within
3.4e-8 (max|Cd| 6.2, ppe_tol 1e-8: 5e-9 of max|Cd|); the bound is 1.2e-6. Why only 40 steps:
the particle system amplifies round-off by about 10 per step around t = 1.7 D/U (step 65-71
here; docs/benchmarks.md), after which runs with different solvers differ by O(1) in Cd
step by step while their statistics agree: a longer bit-level comparison would test chaos,
not the optimisation."""
import sys

import numpy as np

ref_path, run, tol = sys.argv[1], sys.argv[2], float(sys.argv[3])
ref = np.genfromtxt(ref_path, delimiter=",", names=True, skip_header=1)  # line 1: provenance
new = np.genfromtxt(f"{run}/forces.csv", delimiter=",", names=True)
fails = 0
if len(new) != len(ref) or np.any(new["step"] != ref["step"]):
    print(f"FAIL rows: {len(new)} steps, reference {len(ref)}")
    sys.exit(1)
bound = 20.0 * tol * np.abs(ref["cd"]).max()
for k in ("cd", "cl", "cd_pressure", "cd_viscous", "cl_pressure", "cl_viscous"):
    d = np.abs(new[k] - ref[k]).max()
    ok = d <= bound
    fails += not ok
    print(("PASS " if ok else "FAIL ") + f"{k}: max |new - reference| {d:.3g} <= {bound:.3g}")
sys.exit(1 if fails else 0)
