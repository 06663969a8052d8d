#!/usr/bin/python3
"""resummarize.py - recompute the force statistics of committed results with today's
`mpsflow summarize`, without re-running: for each results/square-re*/d*/ (or the folders
named), a scratch run folder gets the result's config.ini, forces.csv (from forces.csv.gz),
summary.json, centreline.csv and surface_pressure.csv; summarize rewrites summary.json (and
lift_spectrum.csv), which are copied back.

A result without config.ini (the oldest committed ones) gets one first: the run's
own command from its summary.json, with this binary, no --restart and --steps 0 into a
scratch folder, writes the resolved case (the statistics need D/U and the means grid).

usage: scripts/resummarize.py [--bin build/solver/mpsflow] [RESULT_DIR ...]"""
import argparse
import glob
import gzip
import json
import os
import shlex
import shutil
import subprocess
import sys
import tempfile


def config_from_command(binary, command, scratch):
    argv = shlex.split(command)[1:]  # drop the binary it was run with
    out, k = [], 0
    while k < len(argv):
        if argv[k] in ("--restart", "--init-from", "--out", "--steps"):
            k += 2
            continue
        if argv[k] == "--quiet":
            k += 1
            continue
        out.append(argv[k])
        k += 1
    subprocess.run([binary] + out + ["--steps", "0", "--out", scratch, "--quiet"], check=True,
                   stdout=subprocess.DEVNULL)
    return os.path.join(scratch, "config.ini")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", default="build/solver/mpsflow")
    ap.add_argument("dirs", nargs="*")
    a = ap.parse_args()
    dirs = a.dirs or sorted(glob.glob("results/square-re*/d*"))
    for res in dirs:
        with tempfile.TemporaryDirectory() as tmp:
            cfg = os.path.join(res, "config.ini")
            if not os.path.exists(cfg):
                command = json.load(open(os.path.join(res, "summary.json")))["command"]
                shutil.copy(config_from_command(a.bin, command, os.path.join(tmp, "cfg")), cfg)
            run = os.path.join(tmp, "run")
            os.makedirs(run)
            for f in ("config.ini", "summary.json", "centreline.csv", "surface_pressure.csv"):
                if os.path.exists(os.path.join(res, f)):
                    shutil.copy(os.path.join(res, f), run)
            with gzip.open(os.path.join(res, "forces.csv.gz"), "rb") as src, \
                    open(os.path.join(run, "forces.csv"), "wb") as dst:
                shutil.copyfileobj(src, dst)
            before = json.load(open(os.path.join(run, "summary.json")))
            subprocess.run([a.bin, "summarize", run], check=True, stdout=subprocess.DEVNULL)
            after = json.load(open(os.path.join(run, "summary.json")))
            shutil.copy(os.path.join(run, "summary.json"), res)
            spectrum = os.path.join(run, "lift_spectrum.csv")
            if os.path.exists(spectrum):
                shutil.copy(spectrum, res)
            changed = [f"{k} {before.get(k)!r:.10} -> {v!r:.10}" for k, v in after.items()
                       if before.get(k) != v and isinstance(v, (int, float))]
            print(f"{res}: " + ("; ".join(changed) if changed else "unchanged"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
