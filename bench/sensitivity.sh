#!/usr/bin/env bash
# sensitivity.sh - the PPE tolerance's and the time step's effect on Cd and St.
#
# usage: bench/sensitivity.sh tol [TOL...]   default: 1e-6 1e-5 1e-4
#        bench/sensitivity.sh dt  [CFL...]   default: 0.3 0.4 0.5
#        bench/sensitivity.sh lap [RE_L...]  default: 2.1
#   tol: the Re = 200, D/dx = 10 run continued from its checkpoint at 120 D/U
#        (runs/square-re200-d10/checkpoint.bin, made by `scripts/validate.sh square 200 10 120`
#        with time.t_end = 6000) to 200 D/U with solver.ppe_tol = TOL.
#   dt:  the same case from rest to 120 D/U at time.cfl = CFL (dt = CFL dx / U; the validation
#        runs use 0.2).
#   lap: the same case from rest to 120 D/U at mps.re_l_over_dx = RE_L (the Laplacian's radius,
#        of the viscous term and of the PPE matrix; the paper's 3.1 gives ~29 entries per PPE
#        row, 2.1 about 13).
#   Runs go to runs/sensitivity/ (outside git; resumable: a run with a checkpoint continues).
#   Then bench/sensitivity.py compares each with the CFL 0.2, tol 1e-8 validation run
#   (results/square-re200/d10/forces.csv.gz) over one fixed window (tol: 130-200 D/U; dt:
#   60-120 D/U) and prints the markdown table; docs/benchmarks.md records it.
# How long: 80 D/U at D/dx = 10 is 4,000 steps, 10-15 min per tolerance on one core; a CFL run
# 120 D/U / (CFL/10) steps, e.g. 3,000 at CFL 0.4.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:?usage: bench/sensitivity.sh tol|dt|lap [VALUES...]}
shift
MPSFLOW=${MPSFLOW:-build/solver/mpsflow}
case_file=cases/square-re200-d10.ini
base=results/square-re200/d10/forces.csv.gz
common=(--set output.snapshot_interval=0 --quiet)
series=("base=$base")

# from_rest LABEL NAME KEY=VALUE...: the case from rest to 120 D/U with the keys set, into
# runs/sensitivity/NAME (resumed from its checkpoint if there is one); a run that fails is
# reported and left out of the table (where it failed is in its diagnostics and summary).
from_rest() {
	local label=$1 out=runs/sensitivity/$2 sets=() restart=()
	shift 2
	for kv in "$@"; do sets+=(--set "$kv"); done
	[ -f "$out/checkpoint.bin" ] && restart=(--restart "$out/checkpoint.bin")
	if OMP_NUM_THREADS=1 "$MPSFLOW" run "$case_file" "${common[@]}" "${sets[@]}" \
		--set time.t_end=6000 "${restart[@]}" --out "$out"; then
		series+=("$label=$out/forces.csv")
	else
		echo "$label: exit $? (not in the table)" >&2
	fi
}
case $mode in
tol)
	ckpt=${CHECKPOINT:-runs/square-re200-d10/checkpoint.bin}
	for tol in "${@:-1e-6 1e-5 1e-4}"; do
		for t in $tol; do
			out=runs/sensitivity/tol-$t
			from=$ckpt
			[ -f "$out/checkpoint.bin" ] && from=$out/checkpoint.bin
			OMP_NUM_THREADS=1 "$MPSFLOW" run "$case_file" "${common[@]}" --set time.cfl=0.2 --set time.t_end=10000 \
				--set solver.ppe_tol="$t" --restart "$from" --out "$out" || exit $?
			series+=("tol $t=$out/forces.csv")
		done
	done
	/usr/bin/python3 bench/sensitivity.py --d-over-u 50 --from 130 --to 200 "${series[@]}"
	;;
dt)
	for c in ${*:-0.3 0.4 0.5}; do from_rest "CFL $c" "cfl-$c" time.cfl="$c"; done
	/usr/bin/python3 bench/sensitivity.py --d-over-u 50 --from 60 --to 120 "${series[@]}"
	;;
lap)
	for r in ${*:-2.1}; do from_rest "re_l $r dx" "rel-$r" time.cfl=0.2 mps.re_l_over_dx="$r"; done
	/usr/bin/python3 bench/sensitivity.py --d-over-u 50 --from 60 --to 120 "${series[@]}"
	;;
*) echo "usage: bench/sensitivity.sh tol|dt|lap [VALUES...]" >&2; exit 2 ;;
esac
