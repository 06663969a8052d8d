#!/usr/bin/env bash
# graded-run.sh - one resumable serial OpenFOAM run of mpsflow's square-cylinder case on the
# graded mesh (make-case.sh with MESH=graded): simpleFoam for a steady case, pimpleFoam else.
#
# usage: [SOLVER=simpleFoam|pimpleFoam] [MAX_CO=0.5] [NP=1] [MAP_FROM=CASE]
#        nice -n 19 bench/openfoam/graded-run.sh RE N END CASE
#   RE    Reynolds number; N cells per body side (even, graded.py); END the end time in D/U
#         (pimpleFoam) or the most SIMPLE iterations (simpleFoam; residualControl stops it)
#   CASE  the case folder (keep it outside git, e.g. /work/foam-runs/re200-g20). If it has no
#         mesh yet it is written (make-case.sh) and meshed (blockMesh, checkMesh); else the
#         run RESUMES from its latest time folder with the end time set to END (so a run
#         stopped by a kill, or one to be extended, is continued by the same command).
#   MAP_FROM  (pimpleFoam, new case only) start from the latest time of another case (a
#         coarser mesh's developed shedding) by mapFields -consistent instead of from rest;
#         the start time is that case's, so the kick and the ramp are long past.
#   NP    (pimpleFoam) run on NP processes: decomposePar (simple: two halves in x, equal cell counts; Debian's build has no scotch) and mpirun -np NP
#         --oversubscribe; for timing only (the pieces are not reconstructed).
# Each piece appends a line "piece START_S END_S WALL_S STEPS NP" to CASE/pieces.txt (times in
# s of simulated time, WALL_S the solver's wall time) and logs to CASE/log.SOLVER.K. Harvest
# with bench/openfoam/harvest.py.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
[ $# = 4 ] || { sed -n '5,20p' "$0" >&2; exit 2; }
re=$1 n=$2 end=$3 case=$4
solver=${SOLVER:-pimpleFoam}
np=${NP:-1}
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
export OMP_NUM_THREADS=1

if [ ! -d "$case/constant/polyMesh" ]; then
	MESH=graded SOLVER=$solver "$here/make-case.sh" "$re" "$n" "$case" "$end"
	blockMesh -case "$case" >"$case/log.blockMesh" 2>&1
	checkMesh -case "$case" >"$case/log.checkMesh" 2>&1
	grep -q '^Mesh OK' "$case/log.checkMesh" || { echo "graded-run.sh: checkMesh failed" >&2; exit 1; }
	if [ -n "${MAP_FROM:-}" ]; then
		src_t=$(foamListTimes -case "$MAP_FROM" -latestTime -noZero 2>/dev/null | tail -n 1)
		[ -n "$src_t" ] || { echo "graded-run.sh: no time folder in $MAP_FROM" >&2; exit 1; }
		mv "$case/0" "$case/$src_t"
		mapFields "$MAP_FROM" -case "$case" -consistent -sourceTime "$src_t" >"$case/log.mapFields" 2>&1
		# the time means start afresh in the new case (fieldAverage from AVG_START_D_U or now)
		rm -f "$case/$src_t/UMean" "$case/$src_t/pMean"
		echo "graded-run.sh: mapped $MAP_FROM at t = $src_t s" >&2
	fi
fi
u=$(sed -n 's/^u=\([^ ]*\) d=\([^ ]*\) .*/\1/p' "$case/.mpsflow-openfoam-case")
d=$(sed -n 's/^u=\([^ ]*\) d=\([^ ]*\) .*/\2/p' "$case/.mpsflow-openfoam-case")
if [ "$solver" = pimpleFoam ]; then
	t_end=$(awk "BEGIN { printf \"%.10g\", $end * $d / $u }")
else
	t_end=$end
fi
sed -i "s/^endTime .*;/endTime $t_end;/" "$case/system/controlDict"
start=$(foamListTimes -case "$case" -latestTime 2>/dev/null | tail -n 1)
start=${start:-0}
k=$(($(find "$case" -maxdepth 1 -name "log.$solver.*" | wc -l) + 1))
log=$case/log.$solver.$k
t0=$(date +%s.%N)
if [ "$np" -gt 1 ]; then
	cat >"$case/system/decomposeParDict" <<EOF
FoamFile { version 2.0; format ascii; class dictionary; object decomposeParDict; }
numberOfSubdomains $np;
method simple;
simpleCoeffs { n (2 1 1); delta 0.001; }
EOF
	decomposePar -case "$case" -force -latestTime >"$case/log.decomposePar" 2>&1
	root=()
	[ "$(id -u)" != 0 ] || root=(--allow-run-as-root) # Open MPI refuses root without it
	mpirun "${root[@]}" -np "$np" --oversubscribe "$solver" -case "$case" -parallel >"$log" 2>&1 || true
else
	"$solver" -case "$case" >"$log" 2>&1 || true
fi
t1=$(date +%s.%N)
steps=$(grep -c '^Time = ' "$log" || true)
last=$(sed -n 's/^Time = //p' "$log" | tail -n 1)
echo "piece $start ${last:-$start} $(awk "BEGIN { printf \"%.3f\", $t1 - $t0 }") $steps $np" >>"$case/pieces.txt"
tail -n 3 "$log" >&2
grep -q '^End' "$log" || { echo "graded-run.sh: $solver stopped before End (log $log); rerun to resume" >&2; exit 1; }
