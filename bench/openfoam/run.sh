#!/usr/bin/env bash
# run.sh - one serial OpenFOAM pimpleFoam run of mpsflow's square-cylinder case, for the
# speed-against-accuracy chart: make-case.sh, blockMesh, checkMesh, pimpleFoam, then ONE JSON
# line on stdout (coeffs.py): code, re, cells_per_d, cells, dt_over_d_u (mean), end_time_d_u,
# wall_s (pimpleFoam alone), s_per_d_u, cd_mean, st (second half), coefficients_file, plus
# cl_rms, periods, steps, max_co, openfoam, machine.
#
# usage: [MAX_CO=0.5] nice -n 19 bench/openfoam/run.sh RE CELLS_PER_D END_TIME_D_U [OUTDIR]
#   OUTDIR default $MPSFLOW_BENCH_DIR/openfoam-reRE-nCELLS_PER_D-tEND_TIME_D_U
#          ($MPSFLOW_BENCH_DIR: bench/lib.sh, default ~/.cache/mpsflow-bench); replaced if
#          make-case.sh wrote it before. Logs: OUTDIR/log.{blockMesh,checkMesh,pimpleFoam}.
# RESULTS=DIR (environment, optional): also keep the JSON line as DIR/run.json and the force
#   coefficients as DIR/coefficient.dat.gz (results/openfoam/reRE-nN: bench/speed_accuracy.py).
# Needs Debian's openfoam package (bash scripts/setup.sh openfoam). Progress goes to stderr.
# How long: Re = 200, 5 cells per D (7661 cells): 10 D/U in 170 steps, 5 s of pimpleFoam;
# 100 D/U in 51 s (AMD EPYC, 2 cores, load 3). The cost grows about as CELLS_PER_D^3 (cells x
# steps at a fixed Courant number) times the pressure iterations.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
# shellcheck source=../lib.sh
. "$here/../lib.sh"

[ $# -ge 3 ] && [ $# -le 4 ] || { sed -n '8,14p' "$0" >&2; exit 2; }
re=$1 n=$2 t_end_d_u=$3
out=${4:-$BENCH_DIR/openfoam-re$re-n$n-t$t_end_d_u}
max_co=${MAX_CO:-0.5}
command -v pimpleFoam >/dev/null ||
	{ echo "run.sh: no pimpleFoam; install it with: bash scripts/setup.sh openfoam" >&2; exit 1; }
# Debian's build finds its etc/ (controlDict, caseDicts) through WM_PROJECT_DIR; its
# etc/bashrc does not source cleanly (it calls bin/ scripts the package lacks).
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
export OMP_NUM_THREADS=1

mach=$(machine) # before the run loads the machine
MAX_CO=$max_co "$here/make-case.sh" "$re" "$n" "$out" "$t_end_d_u"
out=$(cd "$out" && pwd)

step() { # step NAME: run NAME in the case, log to log.NAME, stop with its tail on failure
	echo "run.sh: $1" >&2
	if ! "$1" -case "$out" >"$out/log.$1" 2>&1; then
		tail -n 30 "$out/log.$1" >&2
		echo "run.sh: $1 failed (log: $out/log.$1)" >&2
		exit 1
	fi
}
step blockMesh
step checkMesh
grep -q '^Mesh OK' "$out/log.checkMesh" || { echo "run.sh: checkMesh did not say 'Mesh OK'" >&2; exit 1; }
cells=$(sed -n 's/^ *cells: *\([0-9]*\)$/\1/p' "$out/log.checkMesh" | head -n 1)

t0=$(date +%s.%N)
step pimpleFoam
t1=$(date +%s.%N)
wall=$(awk "BEGIN { printf \"%.3f\", $t1 - $t0 }")
grep -q '^End' "$out/log.pimpleFoam" || { echo "run.sh: pimpleFoam did not reach End" >&2; exit 1; }

coeffs=$out/postProcessing/forceCoeffs/0/coefficient.dat
[ -s "$coeffs" ] || { echo "run.sh: no $coeffs" >&2; exit 1; }
u=$(sed -n 's/^u=\([^ ]*\) d=\([^ ]*\) .*/\1/p' "$out/.mpsflow-openfoam-case")
d=$(sed -n 's/^u=\([^ ]*\) d=\([^ ]*\) .*/\2/p' "$out/.mpsflow-openfoam-case")
json=$(/usr/bin/python3 "$here/coeffs.py" "$coeffs" --re "$re" --cells-per-d "$n" --cells "$cells" \
	--end-time-d-u "$t_end_d_u" --wall-s "$wall" --u "$u" --d "$d" --max-co "$max_co" \
	--machine "$mach" --forces "$out/postProcessing/forces/0/force.dat")
echo "$json"
if [ -n "${RESULTS:-}" ]; then
	mkdir -p "$RESULTS"
	echo "$json" >"$RESULTS/run.json"
	gzip -9 -n -c "$coeffs" >"$RESULTS/coefficient.dat.gz"
	gzip -9 -n -c "$out/postProcessing/forces/0/force.dat" >"$RESULTS/force.dat.gz"
fi
