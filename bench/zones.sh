#!/usr/bin/env bash
# zones.sh - variable resolution against uniform at the same finest spacing: `mpsflow bench`
# on the uniform Re = 200 square cylinder at D/dx = 25 and on cases/square-re200-zoned.ini
# (25 at the body, 12.5 and 6.25 farther out), alternating, on one machine and thread count;
# prints each bench's particles (by level), s per step and s per D/U, the phases, and the
# ratios zoned / uniform of the particles (fluid + walls) and of the s per D/U (the median
# of the rounds'), and appends the table to runs/bench-record.md (OUT_MD).
#
# usage: nice -n 10 bench/zones.sh UNIFORM_CHECKPOINT ZONED_CHECKPOINT
#   each a developed wake of its case (the same state for both is best: docs/benchmarks.md,
#   "Variable resolution", made by --init-from one D/dx = 10 state). A checkpoint of
#   another geometry is refused by mpsflow bench.
#   ROUNDS (default 3), STEPS, WARMUP (default 20 and 3), THREADS (default 2), ZONED (the
#   zoned case, default cases/square-re200-zoned.ini; cases/square-re200-z50.ini: D/dx = 50
#   at the body), UNIFORM (the uniform case file, run as it stands; default
#   cases/square-re200-d10.ini at D/dx = 25 and CFL 0.2; cases/square-re1000.ini: Re = 1000's)
#   ZONED_SETS (KEY=VALUE ... for the zoned case, e.g. resolution.ppe_tol=1e-4)
#   plus MPSFLOW, OUT_MD (bench/lib.sh)
# How long: a round is about (STEPS + WARMUP) x 0.6 s on two threads of the 2-core machine,
# most of it the uniform case's.
set -euo pipefail
# shellcheck source=lib.sh
. "$(dirname "$0")/lib.sh"
[ $# -eq 2 ] || { sed -n '9p' "$0" >&2; exit 2; }
uni_ckpt=$1 zon_ckpt=$2
ROUNDS=${ROUNDS:-3} STEPS=${STEPS:-20} WARMUP=${WARMUP:-3} THREADS=${THREADS:-2}
if [ -n "${UNIFORM:-}" ]; then
	uni=("$UNIFORM" --restart "$uni_ckpt")
else
	uni=("$root/cases/square-re200-d10.ini" --set geometry.d_over_dx=25 --set time.cfl=0.2
		--set time.t_end=10000 --restart "$uni_ckpt")
fi
zon=("${ZONED:-$root/cases/square-re200-zoned.ini}" --restart "$zon_ckpt")
read -r -a zoned_sets <<<"${ZONED_SETS:-}"
for kv in "${zoned_sets[@]}"; do zon+=(--set "$kv"); done
mach=$(machine) rev=$(checkout)
dir=$(mktemp -d "${TMPDIR:-/tmp}/mpsflow-zones.XXXXXX")
trap 'rm -rf "$dir"' EXIT

for r in $(seq "$ROUNDS"); do
	for c in uni zon; do
		echo "round $r: $c" >&2
		declare -n args=$c
		OMP_NUM_THREADS=$THREADS "$MPSFLOW" bench "${args[@]}" --steps "$STEPS" \
			--warmup "$WARMUP" | tail -n 1 >"$dir/$c-$r.json"
	done
done

table=$(/usr/bin/python3 - "$dir" "$ROUNDS" <<'PY'
import json, statistics, sys
d, rounds = sys.argv[1], int(sys.argv[2])
ph = ["neighbours", "predict", "collision", "density", "assemble", "solve", "correct",
      "boundary", "other"]
runs = {c: [json.load(open(f"{d}/{c}-{r}.json")) for r in range(1, rounds + 1)]
        for c in ("uni", "zon")}
print("| case | D/dx body / far | fluid (by level) | fluid + walls | s/step | s per D/U "
      "(rounds) | PPE it. | " + " | ".join(ph) + " |")
print("|" + "---|" * (8 + len(ph)))
med = {}
for c, name in (("uni", "uniform"), ("zon", "zoned")):
    js = runs[c]
    j = min(js, key=lambda x: abs(x["s_per_d_u"] - statistics.median(y["s_per_d_u"] for y in js)))
    med[c] = statistics.median(x["s_per_d_u"] for x in js)
    lv = [j[k] for k in sorted(j) if k.startswith("particles_level")]
    by = " + ".join(str(n) for n in lv if n) if j["d_over_dx_body"] != j["d_over_dx"] else ""
    print(f"| {name} | {j['d_over_dx_body']:g} / {j['d_over_dx']:g} | {j['particles']}"
          f"{' (' + by + ')' if by else ''} | {j['particles_active']} | {j['s_per_step']:.4g} | "
          f"{med[c]:.4g} ({', '.join('%.4g' % x['s_per_d_u'] for x in js)}) | "
          f"{j['ppe_iterations_mean']:.1f} | "
          + " | ".join("%.3g" % j[f"t_{p}_s"] for p in ph) + " |")
u, z = runs["uni"][0], runs["zon"][0]
print()
print(f"zoned / uniform: particles (fluid + walls) {z['particles_active'] / u['particles_active']:.3f}, "
      f"s per D/U {med['zon'] / med['uni']:.3f} (medians of {rounds} rounds); threads "
      f"{u['threads']}, binary {u['commit']}")
PY
)
{
	echo
	echo "## Variable resolution against uniform ($(date -u '+%Y-%m-%d %H:%M UTC'), checkout $rev)"
	echo "Machine: $mach. $STEPS timed steps after $WARMUP warm-up, $ROUNDS rounds alternating;"
	echo "uniform (${UNIFORM:-cases/square-re200-d10.ini at D/dx = 25}) from $uni_ckpt, zoned (${ZONED:-cases/square-re200-zoned.ini}${ZONED_SETS:+ with $ZONED_SETS}) from $zon_ckpt."
	echo "Phases in s per step."
	echo
	echo "$table"
} | tee -a "$OUT_MD"
