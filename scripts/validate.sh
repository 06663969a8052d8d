#!/usr/bin/env bash
# Validation runs (long; not part of the default test suite). Each writes its run under
# runs/validation/ and its small, documented results under results/.
#
# usage: scripts/validate.sh channel [D_OVER_DX...]     default: 10 15
#   The paper's uniform channel (Figs 3-4) started from rest, run to 20 D/U with snapshots
#   every 0.5 D/U; time-mean u at x/D = 7, 9, 12, 17, 22 over 10-20 D/U must be within
#   0.5 % of U across the channel, the fluid count steady within one inflow column and the
#   mean number-density deviation below 1 % (scripts/channel_profile.py). Exit 1 otherwise.
set -euo pipefail
cd "$(dirname "$0")/.."
what=${1:-channel}
shift || true
bash scripts/setup.sh >/dev/null
bash scripts/build.sh >/dev/null
case $what in
channel)
	status=0
	for n in "${@:-10 15}"; do
		for d in $n; do
			run=runs/validation/channel-d$d
			res=results/channel/d$d
			mkdir -p "$res"
			# D/U = 250 s: t_end 20 D/U, snapshots every 0.5 D/U, checkpoints every 5 D/U
			cmd="build/solver/mpsflow run cases/channel-d$d.ini --set time.t_end=5000 --set output.snapshot_interval=125 --set output.checkpoint_interval=1250 --out $run --quiet"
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
*)
	echo "usage: scripts/validate.sh channel [D_OVER_DX...]" >&2
	exit 2
	;;
esac
