#!/usr/bin/python3
"""results_table.py - the square-cylinder results under results/square-re*/d*/ as one
markdown table (docs/validation.md), from each run's summary.json.

usage: scripts/results_table.py [RESULTS_DIR]    (default: results)"""
import glob
import json
import os
import sys

root = sys.argv[1] if len(sys.argv) > 1 else "results"
paper = {40: ("1.724", "-", "2.38"), 200: ("1.496", "0.141", "-"), 1000: ("2.396", "0.124", "-")}


def num(v, fmt):
    return "-" if v is None else format(v, fmt)


rows = []
for path in sorted(glob.glob(os.path.join(root, "square-re*", "*", "summary.json"))):
    s = json.load(open(path))
    re_ = int(s.get("re") or 0)
    d = s.get("d_over_dx_body") or s.get("d_over_dx") or 0  # zoned runs: D/dx at the body
    rows.append((re_, int(round(d)), os.path.basename(os.path.dirname(path)), s))
rows.sort(key=lambda r: (r[0], r[1], r[2]))
print("| Re | D/dx | dt (D/U) | run (D/U) | regime | window (D/U) | periods | Cd | Cd halves "
      "| Cd pressure / viscous | Cl rms raw / filtered | St zero-crossing / Welch | L/D "
      "| Cp A / B / C / D | wall time (h) | paper Cd / St / L/D |")
print("|" + "---|" * 16)
for re_, d, name, s in rows:
    p = paper.get(re_, ("-", "-", "-"))
    # dNN -> NN; dNN-variant -> NN (variant); any other run (zNN, zNN-...) -> NN (its name)
    label = (str(d) if name == f"d{d}" else f"{d} ({name[len(str(d)) + 2:]})"
             if name.startswith(f"d{d}-") else f"{d} ({name})")
    print(f"| {re_} | {label} | {num(s.get('dt_over_d_u'), '.3g')} | {num(s.get('t_end_over_d_u'), '.4g')} "
          f"| {s.get('regime', '-')} | {num(s.get('avg_start_over_d_u'), '.4g')}-{num(s.get('avg_end_over_d_u'), '.4g')} "
          f"| {s.get('n_periods', '-')} | {num(s.get('cd_mean'), '.4f')} "
          f"| {num(s.get('cd_first_half'), '.4f')} / {num(s.get('cd_second_half'), '.4f')} "
          f"| {num(s.get('cd_pressure_mean'), '.4f')} / {num(s.get('cd_viscous_mean'), '.4f')} "
          f"| {num(s.get('cl_rms'), '.3f')} / {num(s.get('cl_rms_filtered'), '.3f')} "
          f"| {num(s.get('st_zero_crossing'), '.4f')} / {num(s.get('st_welch'), '.4f')} "
          f"| {num(s.get('recirculation_length_over_d'), '.3f')} "
          f"| {num(s.get('cp_mean_face_a'), '.3f')} / {num(s.get('cp_mean_face_b'), '.3f')} / "
          f"{num(s.get('cp_mean_face_c'), '.3f')} / {num(s.get('cp_mean_face_d'), '.3f')} "
          f"| {num((s.get('wall_s') or 0) / 3600, '.2f')} | {p[0]} / {p[1]} / {p[2]} |")
