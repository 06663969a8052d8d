#!/usr/bin/env bash
# catalyst_tests.sh - in-situ (Catalyst) tests: real ParaView pipelines run by the mpsflow
# binary, their extracts checked independently (tests/catalyst_check.py).
# usage: catalyst_tests.sh NAME MPSFLOW SOURCE_DIR WORK_DIR
#   wake     the coarse square cylinder (cases/square-re40-d10.ini) to 1 D/U with all three
#            pipelines (--catalyst, every 0.25 D/U) and a particle snapshot at the end:
#            vorticity sign structure and magnitude against a fit to the particles,
#            streamline extracts; leaves the run in WORK_DIR/wake for `channel`
#   channel  the uniform channel (cases/channel-d10.ini, the same domain without the body)
#            to 1 D/U, in situ only: snapshots off, pipelines from [catalyst.NAME] sections
#            of the case file; no particle snapshots, extracts, checkpoint and summary
#            with the Catalyst cost; every image of both runs has its size and >= 5 % of
#            non-background pixels, and the wake's images differ from the channel's
#   errors   a pipeline with a Python error: reported with the pipeline's and the script's
#            name, the run completes (exit 0, catalyst_errors counted); with
#            catalyst.on_error = stop the run stops with exit 2, checkpoint and summary
#            written; a script that cannot be read is exit 2 before anything is written
#   live     Catalyst Live: a pvpython client (paraview/live.py) listens, the run connects
#            (MPSFLOW_CATALYST_LIVE=1) and the client receives the particles
# Rendering needs an X server: the PNG extractors run under xvfb-run.
set -u
name=$1 bin=$2 src=$3 work=$4
fails=0 passes=0
ok() { passes=$((passes + 1)); echo "PASS $*"; }
bad() { fails=$((fails + 1)); echo "FAIL $*"; }
expect() { if eval "$1"; then ok "$2"; else bad "$2"; fi; }
finish() { echo "$passes passed, $fails failed"; [ "$fails" -eq 0 ]; exit $?; }
json_val() { sed -n "s/^  \"$2\": \"\{0,1\}\([^\",]*\)\"\{0,1\},\{0,1\}$/\1/p" "$1"; }
check() { /usr/bin/python3 "$src/tests/catalyst_check.py" "$@" || fails=$((fails + 1)); }
# Under load a fresh Xvfb sometimes refuses the first connection ("bad X server connection",
# the run aborts at its first render; measured on this machine with xvfb-run and with Xvfb
# started by hand, one start in three to five while other jobs ran): xrun retries such a
# start up to three times. ctest also runs these tests one at a time (RESOURCE_LOCK).
xrun() {
	local try log rc=1
	for try in 1 2 3; do
		log=$(mktemp)
		xvfb-run -a -s "-screen 0 1280x1024x24" "$@" 2>"$log"
		rc=$?
		if [ $rc -ne 0 ] && grep -q "bad X server connection" "$log"; then
			echo "xrun: the X server refused the connection (try $try of 3)" >&2
			rm -f "$log"
			sleep 2
			continue
		fi
		cat "$log" >&2
		rm -f "$log"
		return $rc
	done
	return $rc
}
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}
mkdir -p "$work"
pl=$src/pipelines
# D/U = 250 s in both cases: 1 D/U = 100 steps, extracts every 0.25 D/U
one_du=(--set time.t_end=250 --set catalyst.interval=62.5)

case $name in
wake)
	out=$work/wake
	rm -rf "$out"
	xrun "$bin" run "$src/cases/square-re40-d10.ini" "${one_du[@]}" \
		--set output.snapshot_interval=250 --catalyst "$pl/vorticity.py" \
		--catalyst "$pl/streamlines.py" --catalyst "$pl/particles.py" --out "$out" \
		--quiet 2>"$work/wake.log"
	expect "[ $? -eq 0 ]" "wake run exits 0"
	expect "[ \"$(json_val "$out/summary.json" catalyst_errors)\" = 0 ]" "no pipeline errors"
	expect "[ \"$(json_val "$out/summary.json" catalyst_vorticity_calls)\" = 5 ]" \
		"vorticity ran at steps 0, 25, 50, 75, 100"
	for k in vorticity streamlines particles; do
		echo "     $k: $(json_val "$out/summary.json" catalyst_${k}_seconds_per_call) s per call"
	done
	echo "     Catalyst fraction of the run: $(json_val "$out/summary.json" catalyst_fraction)"
	check vorticity "$out"
	check streamlines "$out"
	;;
channel)
	out=$work/channel
	rm -rf "$out"
	[ -f "$work/wake/summary.json" ] || { bad "needs the wake test's run in $work/wake"; finish; }
	cp "$src/cases/channel-d10.ini" "$work/channel.ini"
	cat >>"$work/channel.ini" <<-EOF

	[catalyst.vorticity]
	script = $pl/vorticity.py

	[catalyst.particles]
	script = $pl/particles.py
	interval = 62.5
	EOF
	xrun "$bin" run "$work/channel.ini" "${one_du[@]}" --set output.snapshot_interval=0 \
		--out "$out" --quiet 2>"$work/channel.log"
	expect "[ $? -eq 0 ]" "channel run (in situ only) exits 0"
	expect "grep -q '^\[catalyst.particles\]' '$out/config.ini'" \
		"config.ini lists the pipelines"
	check insitu "$out"
	check images "$work/wake" "$out"
	;;
errors)
	out=$work/errors
	rm -rf "$out" && mkdir -p "$out"
	cat >"$out/broken.py" <<-'EOF'
	from paraview import catalyst
	from paraview.simple import *
	producer = TrivialProducer(registrationName='input')
	options = catalyst.Options()
	def catalyst_execute(info):
	    if info.timestep >= 2:
	        raise RuntimeError('broken on purpose at step %d' % info.timestep)
	EOF
	xrun "$bin" run "$src/cases/channel-d10.ini" --set time.t_end=12.5 \
		--set output.snapshot_interval=0 --set catalyst.interval=2.5 \
		--catalyst "$out/broken.py" --out "$out/continue" --quiet 2>"$out/continue.log"
	expect "[ $? -eq 0 ]" "a failing pipeline: the run completes (exit 0)"
	expect "grep -q \"pipeline 'broken' (script .*broken.py): Python error at step 2\" \
		'$out/continue.log'" "the error names the pipeline, its script and the step"
	expect "grep -q 'broken on purpose' '$out/continue.log'" "the Python traceback is shown"
	expect "[ \"$(json_val "$out/continue/summary.json" catalyst_errors)\" = 4 ]" \
		"summary.json: catalyst_errors = 4 (steps 2..5)"
	expect "[ -f '$out/continue/checkpoint.bin' ]" "checkpoint written"
	xrun "$bin" run "$src/cases/channel-d10.ini" --set time.t_end=12.5 \
		--set output.snapshot_interval=0 --set catalyst.interval=2.5 \
		--set catalyst.on_error=stop --catalyst "$out/broken.py" --out "$out/stop" \
		--quiet 2>"$out/stop.log"
	expect "[ $? -eq 2 ]" "catalyst.on_error = stop: exit 2"
	expect "[ \"$(json_val "$out/stop/summary.json" steps)\" = 2 ]" "stopped at step 2"
	expect "[ \"$(json_val "$out/stop/summary.json" exit_code)\" = 2 ]" "summary: exit_code 2"
	expect "[ -f '$out/stop/checkpoint.bin' ]" "checkpoint written when stopped"
	"$bin" run "$src/cases/channel-d10.ini" --catalyst "$out/missing.py" --out "$out/missing" \
		--quiet 2>"$out/missing.log"
	expect "[ $? -eq 2 ]" "an unreadable script: exit 2"
	expect "grep -q \"^--catalyst:1: key 'catalyst.missing.script'.*missing.py.*No such file\" \
		'$out/missing.log'" "the message names the option, key and file"
	expect "[ ! -e '$out/missing' ]" "nothing written"
	;;
live)
	out=$work/live
	rm -rf "$out" && mkdir -p "$out"
	port=$((23000 + $$ % 2000))
	timeout 120 /usr/bin/pvpython "$src/tests/catalyst_live_client.py" "$port" \
		"$out/client.json" >"$out/client.log" 2>&1 &
	client=$!
	for _ in $(seq 60); do # until the client listens (the run would retry each step anyway)
		grep -q "Listening for primary Catalyst connection" "$out/client.log" && break
		sleep 0.5
	done
	MPSFLOW_CATALYST_LIVE=1 MPSFLOW_CATALYST_LIVE_URL=127.0.0.1:$port \
		"$bin" run "$src/cases/channel-d10.ini" --set time.t_end=50 \
		--set output.snapshot_interval=0 --set catalyst.interval=2.5 \
		--catalyst "$src/tests/catalyst_live.py" --out "$out/run" --quiet 2>"$out/run.log"
	expect "[ $? -eq 0 ]" "the run with Catalyst Live exits 0"
	wait "$client"
	expect "[ $? -eq 0 ]" "the client exits 0"
	cat "$out/client.log" | tail -5
	expect "grep -q '\"points\": [1-9]' '$out/client.json'" \
		"the client received the particles ($(cat "$out/client.json" 2>/dev/null))"
	;;
*)
	echo "catalyst_tests.sh: unknown test '$name'" >&2
	exit 2
	;;
esac
finish
