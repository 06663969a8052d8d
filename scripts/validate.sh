#!/usr/bin/env bash
# Validation runs (long; not part of the default test suite). Each writes its run under
# runs/validation/ and its small, documented results under results/.
#
# usage: scripts/validate.sh channel [D_OVER_DX...]     default: 10 15
#   The paper's uniform channel (Figs 3-4) started from rest, run to 20 D/U with snapshots
#   every 0.5 D/U; time-mean u at x/D = 7, 9, 12, 17, 22 over 10-20 D/U must be within
#   0.5 % of U across the channel, the fluid count steady within one inflow column and the
#   mean number-density deviation below 1 % (scripts/channel_profile.py). Exit 1 otherwise.
#
# usage: scripts/validate.sh square RE D_OVER_DX T_END_D_U
#   The paper's square cylinder (cases/square-re<RE>-d10.ini at D/dx = D_OVER_DX) at CFL 0.2,
#   without particle snapshots, to T_END_D_U (time means from half of it); resumes from its
#   checkpoint (FRESH=1 starts over). Then `mpsflow summarize`, and the small results into
#   results/square-re<RE>/d<NN>/: config.ini (the resolved case), summary.json,
#   forces.csv.gz (every step; scripts/resummarize.py recomputes the statistics from them),
#   lift_spectrum.csv (shedding runs), centreline.csv, surface_pressure.csv. Cost at
#   D/dx = 10: about 5-13 s per D/U on one core of the 2-core machine; D/dx = 15 about 2.5
#   times that, 25 about 10-20 times (docs/validation.md).
#   INIT_FROM=CHECKPOINT starts a new run from another resolution's developed state
#   (mpsflow run --init-from); MEANS_START=T (D/U) starts its time means at T instead.
#   Checkpoints every 5 D/U; a run stopped by SIGTERM to mpsflow (exit 4) writes one at once,
#   files its results so far as above and exits 4; the same command resumes it. A long run
#   that goes on while the tree is rebuilt should run a copy of the binary:
#   MPSFLOW=/tmp/mpsflow scripts/validate.sh ... (default build/solver/mpsflow).
#   A variant of the case: SET="key=value ..." adds those --set options and SUFFIX=-name
#   names its folders (runs/validation/square-re<RE>-d<NN><SUFFIX>, results/square-re<RE>/
#   d<NN><SUFFIX>): SUFFIX=-half_out SET=geometry.body_surface=half_out ... (needs SUFFIX).
#   Do not edit this script while a run of it goes on: bash reads it as it runs, and the
#   steps after the run would be read from shifted offsets.
set -euo pipefail
cd "$(dirname "$0")/.."
what=${1:-channel}
shift || true
bash scripts/setup.sh >/dev/null
bash scripts/build.sh >/dev/null
bin=${MPSFLOW:-build/solver/mpsflow}
case $what in
channel)
	status=0
	for n in "${@:-10 15}"; do
		for d in $n; do
			run=runs/validation/channel-d$d
			res=results/channel/d$d
			mkdir -p "$res"
			# D/U = 250 s: t_end 20 D/U, snapshots every 0.5 D/U, checkpoints every 5 D/U
			cmd="$bin run cases/channel-d$d.ini --set time.t_end=5000 --set output.snapshot_interval=125 --set output.checkpoint_interval=1250 --out $run --quiet"
			if [ -f "$run/checkpoint.bin" ] && [ "${FRESH:-0}" != 1 ]; then
				cmd="$cmd --restart $run/checkpoint.bin"   # resume an interrupted run
			fi
			echo "$cmd"
			$cmd
			cp "$run/summary.json" "$res/summary.json"
			/usr/bin/python3 scripts/channel_profile.py "$run" --from 10 --to 20 \
				--json "$res/profile.json" | tee "$res/profile.txt"
			/usr/bin/python3 - "$res/profile.json" <<'PY' || status=1
import json, sys
r = json.load(open(sys.argv[1]))
worst = max(s["max_abs_dev"] for s in r["stations"])
ok = worst < 0.005 and r["fluid_max"] - r["fluid_min"] <= r["inflow_column"] \
     and r["nd_dev_mean_max"] < 0.01
print(("PASS" if ok else "FAIL") + f" D/dx = {r['d_over_dx']:g}: worst |<u>/U - 1| = {100*worst:.3f} %, "
      f"fluid range {r['fluid_max'] - r['fluid_min']} (column {r['inflow_column']}), "
      f"mean |n-n0|/n0 <= {100*r['nd_dev_mean_max']:.3f} %")
sys.exit(0 if ok else 1)
PY
		done
	done
	exit $status
	;;
square)
	[ $# -eq 3 ] || { echo "usage: scripts/validate.sh square RE D_OVER_DX T_END_D_U" >&2; exit 2; }
	re=$1 d=$2 tend=$3 suffix=${SUFFIX:-}
	if [ -n "${SET:-}" ] && [ -z "$suffix" ]; then
		echo "scripts/validate.sh: SET=\"$SET\" needs SUFFIX=-name for its folders" >&2
		exit 2
	fi
	run=runs/validation/square-re$re-d$d$suffix
	res=results/square-re$re/d$d$suffix
	case_file=cases/square-re$re-d10.ini
	# t_end in s from D/U of the case (D and U from check's resolved case)
	du=$(build/solver/mpsflow check "$case_file" | awk '$1=="d"{d=$3} $1=="u"{u=$3} END{print d/u}')
	t_end=$(awk -v a="$tend" -v b="$du" 'BEGIN{printf "%.10g", a*b}')
	ckpt=$(awk -v b="$du" 'BEGIN{printf "%.10g", 5*b}')   # a checkpoint every 5 D/U
	cmd="$bin run $case_file --set geometry.d_over_dx=$d --set case.name=square-re$re-d$d$suffix --set time.cfl=0.2 --set time.t_end=$t_end --set output.snapshot_interval=0 --set output.checkpoint_interval=$ckpt --out $run --quiet"
	if [ -n "${MEANS_START:-}" ]; then
		cmd="$cmd --set means.start=$(awk -v a="$MEANS_START" -v b="$du" 'BEGIN{printf "%.10g", a*b}')"
	fi
	for kv in ${SET:-}; do
		cmd="$cmd --set $kv"
	done
	if [ -f "$run/checkpoint.bin" ] && [ "${FRESH:-0}" != 1 ]; then
		cmd="$cmd --restart $run/checkpoint.bin"
	elif [ -n "${INIT_FROM:-}" ]; then
		cmd="$cmd --init-from $INIT_FROM"
	fi
	echo "$cmd"
	rc=0
	$cmd || rc=$?
	# 4: stopped by SIGINT/SIGTERM on a checkpoint; the piece's results are filed all the same
	# (its summary is of the record so far), and the same command resumes it
	[ $rc -eq 0 ] || [ $rc -eq 4 ] || exit $rc
	$bin summarize "$run"
	mkdir -p "$res"
	for f in config.ini summary.json lift_spectrum.csv centreline.csv surface_pressure.csv; do
		[ -f "$run/$f" ] && cp "$run/$f" "$res/"   # no spectrum for a steady run
	done
	gzip -9 -n -c "$run/forces.csv" > "$res/forces.csv.gz"
	du -sh "$res"
	exit $rc
	;;
*)
	echo "usage: scripts/validate.sh channel [D_OVER_DX...] | square RE D_OVER_DX T_END_D_U" >&2
	exit 2
	;;
esac
