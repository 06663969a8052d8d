#!/usr/bin/env bash
# runs.sh - the reference runs whose outputs must stay bit for bit the same while the code
# changes shape, and the sha256 of each output file.
#
# usage: tests/reference/runs.sh MPSFLOW SOURCE_DIR WORK_DIR > hashes
#   re200  coarse Re = 200 past the shedding kick: D/dx = 10, CFL 0.2, 1,000 steps = 20 D/U,
#          snapshots every 5 D/U, a checkpoint at 10 D/U and at the end, means from 10 D/U
#   re40   coarse Re = 40 past the inflow ramp (2 D/U): D/dx = 10, CFL 0.1, 500 steps = 5 D/U,
#          snapshots every 1 D/U, checkpoints at 2.5 and 5 D/U, means from 2.5 D/U
# Prints "sha256  RUN/FILE" for forces.csv, diagnostics.csv without its timing columns
# (t_*_s), checkpoint.bin, surface_pressure.csv and centreline.csv (lift_spectrum.csv needs a
# longer record), and for means.hdf and every snapshot the sha256 of their content
# (h5hash.py: HDF5 object headers carry modification times). One thread (results do not depend on it:
# cli_threads). tests/reference/hashes.sha256 holds this script's output at the reference
# commit (a098e40), its checkpoint and snapshot lines rewritten when the particles' spacing
# joined both files (checkpoint v2, the snapshots' `size` array; every other file's hash
# unchanged, and each snapshot without `size` hashes as at a098e40); ctest -R reference_runs
# compares. REFERENCE_HASH_ONLY=1 hashes the outputs
# already in WORK_DIR without running (MPSFLOW is then unused).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=$1 src=$2 work=$3
run() {
	local name=$1
	shift
	rm -rf "${work:?}/$name"
	OMP_NUM_THREADS=1 "$bin" run "$@" --out "$work/$name" --quiet >"$work/$name.log" 2>&1 || {
		echo "runs.sh: run $name failed (exit $?); log: $work/$name.log" >&2
		exit 1
	}
}
mkdir -p "$work"
if [ "${REFERENCE_HASH_ONLY:-0}" != 1 ]; then
run re200 "$src/cases/square-re200-d10.ini" --set time.cfl=0.2 --set time.t_end=1000 \
	--set output.snapshot_interval=250 --set output.checkpoint_interval=500
run re40 "$src/cases/square-re40-d10.ini" --set time.cfl=0.1 --set time.t_end=1250 \
	--set output.snapshot_interval=250 --set output.checkpoint_interval=625
fi
cd "$work"
for r in re200 re40; do
	awk -F, 'NR==1{for(i=1;i<=NF;i++) keep[i]=($i !~ /^t_.*_s$/)}
		 {o=""; for(i=1;i<=NF;i++) if(keep[i]) o=o $i ","; print o}' \
		"$r/diagnostics.csv" >"$r/diagnostics.untimed.csv"
	for f in forces.csv diagnostics.untimed.csv checkpoint.bin surface_pressure.csv \
		centreline.csv means.hdf; do
		[ -f "$r/$f" ] || { echo "runs.sh: $r/$f missing" >&2; exit 1; }
	done
	sha256sum "$r"/{forces.csv,diagnostics.untimed.csv,checkpoint.bin,surface_pressure.csv,centreline.csv}
	/usr/bin/python3 "$here/h5hash.py" "$r/means.hdf" "$r"/snapshots/*.hdf
done
