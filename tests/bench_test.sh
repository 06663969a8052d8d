#!/usr/bin/env bash
# bench_test.sh - `mpsflow bench` end to end on a tiny case (a 10D x 6D channel with the
# square at D/dx = 10, 5,720 fluid particles; a few seconds). Checks the structure of the
# report, never a timing value:
#   - exit 0, nothing written in the working folder;
#   - the phase table has every row; the last line is one JSON object (python3 json.loads)
#     with the keys docs/benchmarks.md reads;
#   - particles = the fluid count `mpsflow check` reports, steps = --steps, warm-up = --warmup;
#   - the phase shares sum to 1 within 1e-6 (they are fractions of the same measured wall);
#   - d_over_u_s = d/u of the resolved case (check's config, printed to 17 digits) to 1e-12,
#     dt_s = check's dt to 1e-8 (printed to 9 digits), s_per_d_u = s_per_step (D/U) / dt to
#     1e-9 relative;
#   - from a checkpoint of 4 steps: start = checkpoint, t_start = 4 dt;
#   - with zones (cases/taylor-green-patch.ini, from rest): the fluid particles by level are
#     those `mpsflow check` counts in the layout;
#   - bad options and a checkpoint of another case: exit 2.
# usage: bench_test.sh MPSFLOW SOURCE_DIR
set -u
bin=$1 src=$2
work=$(mktemp -d "${TMPDIR:-/tmp}/mpsflow-bench.XXXXXX")
trap 'rm -rf "$work"' EXIT
fails=0 passes=0
ok() { passes=$((passes + 1)); echo "PASS $*"; }
bad() { fails=$((fails + 1)); echo "FAIL $*"; }
expect() { if eval "$1"; then ok "$2"; else bad "$2"; fi; }

case_file=$src/cases/square-re200-d10.ini
small=(--set geometry.length=1.0 --set geometry.height=0.6 --set geometry.centre_x=0.3
       --set geometry.centre_y=0.3)
check=$("$bin" check "$case_file" "${small[@]}")
fluid=$(printf '%s\n' "$check" | sed -n 's/^;   fluid \([0-9]*\),.*/\1/p')
d=$(printf '%s\n' "$check" | sed -n 's/^d = \([^ ;]*\).*/\1/p')
u=$(printf '%s\n' "$check" | sed -n 's/^u = \([^ ;]*\).*/\1/p')
dt=$(printf '%s\n' "$check" | sed -n 's/.* dt = \([^ ]*\) s = .*D\/U$/\1/p')
solver=$(printf '%s\n' "$check" | sed -n 's/^ppe_solver = \([^ ;]*\).*/\1/p')
expect "[ -n '$fluid' ] && [ -n '$d' ] && [ -n '$u' ] && [ -n '$dt' ] && [ -n '$solver' ]" \
	"check reports fluid $fluid, d $d, u $u, dt $dt, solver $solver"

mkdir "$work/cwd"
out=$(cd "$work/cwd" && "$bin" bench "$case_file" "${small[@]}" --steps 3 --warmup 1)
rc=$?
expect "[ $rc -eq 0 ]" "bench exits 0 (got $rc)"
expect "[ -z \"\$(ls -A '$work/cwd')\" ]" "no files left in the working folder"
for row in "neighbour search" "prediction, viscosity" "collision" "number density + divergence" \
	"PPE assembly" "PPE solve" "correction (+shifting)" "boundaries + forces" "other (" \
	"output" "in-situ" "steps/s" "particle-steps/s" "PPE iterations" "peak RSS" "threads"; do
	expect "printf '%s\n' \"\$out\" | grep -qF -- '$row'" "report has '$row'"
done
expect "printf '%s\n' \"\$out\" | grep -q 'from rest'" "report says it starts from rest"
json=$(printf '%s\n' "$out" | tail -n 1)
py_check() {
	/usr/bin/python3 -c '
import json, sys
j = json.loads(sys.argv[1])
fluid, d, u, dt, steps, warmup, start, solver = sys.argv[2:10]
need = ["particles", "steps", "dt_over_d_u", "s_per_step", "s_per_d_u", "ppe_fraction",
        "ppe_iterations_mean", "peak_rss_mb", "threads", "ppe_solver", "d_over_dx", "commit"]
missing = [k for k in need if k not in j]
assert not missing, "missing keys %s" % missing
assert j["particles"] == int(fluid), "particles %s != check fluid %s" % (j["particles"], fluid)
assert j["steps"] == int(steps) and j["warmup_steps"] == int(warmup), "steps"
assert j["start"] == start, "start %s" % j["start"]
shares = sum(v for k, v in j.items() if k.startswith("share_"))
assert sum(k.startswith("share_") for k in j) == 11, "11 phases"
assert abs(shares - 1) < 1e-6, "shares sum to %.12g" % shares
du = float(d) / float(u)
assert abs(j["d_over_u_s"] / du - 1) < 1e-12, "D/U %r != %r" % (j["d_over_u_s"], du)
assert abs(j["dt_s"] / float(dt) - 1) < 1e-8, "dt %r != check %s" % (j["dt_s"], dt)
assert abs(j["dt_over_d_u"] / (j["dt_s"] / du) - 1) < 1e-12, "dt_over_d_u"
want = j["s_per_step"] * du / j["dt_s"]
assert abs(j["s_per_d_u"] / want - 1) < 1e-9, "s_per_d_u %r != %r" % (j["s_per_d_u"], want)
assert j["share_output"] == 0 and j["share_insitu"] == 0, "output and in-situ are 0"
assert j["ppe_solver"] == solver and j["d_over_dx"] == 10, "solver %s (check: %s), D/dx" % (
    j["ppe_solver"], solver)
if start == "checkpoint":
    t0 = 4 * j["dt_s"] / du
    assert abs(j["t_start_over_d_u"] / t0 - 1) < 1e-9, "t_start %r" % j["t_start_over_d_u"]
else:
    assert j["t_start_over_d_u"] == 0, "t_start"
' "$@"
}
err=$(py_check "$json" "$fluid" "$d" "$u" "$dt" 3 1 rest "$solver" 2>&1)
expect "[ $? -eq 0 ]" "JSON line: keys, particles, steps, shares, s_per_d_u ($err)"

# from a checkpoint written by run after 4 steps
"$bin" run "$case_file" "${small[@]}" --steps 4 --out "$work/r" --quiet
out=$("$bin" bench "$case_file" "${small[@]}" --restart "$work/r/checkpoint.bin" --steps 2 \
	--warmup 0)
expect "[ $? -eq 0 ]" "bench from a checkpoint exits 0"
expect "printf '%s\n' \"\$out\" | grep -q '^start: checkpoint'" "report names the checkpoint"
err=$(py_check "$(printf '%s\n' "$out" | tail -n 1)" "$fluid" "$d" "$u" "$dt" 2 0 checkpoint "$solver" 2>&1)
expect "[ $? -eq 0 ]" "JSON line from the checkpoint ($err)"

# with zones: the particles by level from rest (no warm-up) are the layout's, as check counts
# them, and add up to the fluid count
patch=$src/cases/taylor-green-patch.ini
levels=$("$bin" check "$patch" | sed -n 's/^;   level \([01]\): .*: \([0-9]*\) fluid particles$/\1 \2/p')
out=$("$bin" bench "$patch" --steps 1 --warmup 0)
expect "[ $? -eq 0 ] && printf '%s\n' \"\$out\" | grep -q '^levels: D/dx = 40 at the body, 20 far'" \
	"bench on zones prints the levels"
err=$(/usr/bin/python3 -c '
import json, sys
j = json.loads(sys.argv[1])
want = dict(line.split() for line in sys.argv[2].splitlines())
got = {str(k): j["particles_level%d" % k] for k in range(2)}
assert got == {k: int(v) for k, v in want.items()}, "levels %s, check %s" % (got, want)
assert sum(got.values()) == j["particles"] and j["particles_level2"] == j["particles_level3"] == 0, "sum"
assert j["d_over_dx_body"] == 40 and j["d_over_dx"] == 20, "D/dx"
' "$(printf '%s\n' "$out" | tail -n 1)" "$levels" 2>&1)
expect "[ $? -eq 0 ] && [ -n '$levels' ]" "particles by level = check's layout ($err)"

for bad_args in "--steps 0" "--steps x" "--warmup -1" "--out $work/x" "--quiet" "--frobnicate"; do
	# shellcheck disable=SC2086
	"$bin" bench "$case_file" "${small[@]}" $bad_args >/dev/null 2>&1
	rc=$?
	expect "[ $rc -eq 2 ]" "bench $bad_args: exit 2 (got $rc)"
done
"$bin" bench >/dev/null 2>&1
expect "[ $? -eq 2 ]" "bench without a case: exit 2"
"$bin" bench "$case_file" --restart "$work/r/checkpoint.bin" >/dev/null 2>&1
expect "[ $? -eq 2 ]" "checkpoint of another geometry: exit 2"
expect "[ ! -e '$work/x' ]" "nothing written for refused options"

echo "$passes passed, $fails failed"
[ "$fails" -eq 0 ]
