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
#            written; the same for an extract that fails (tests/catalyst_extract_fail.py:
#            ParaView logs "Write failed!" and the call returns success; the adaptor counts
#            the VTK error); a script that cannot be read is exit 2 before anything is written
#   live     Catalyst Live with a headless pvpython client (tests/catalyst_live_client.py,
#            paraview/live.py): the client listens, the run connects (MPSFLOW_CATALYST_LIVE=1)
#            and the client receives the particles; then pipelines/vorticity.py watched by a
#            client that edits the pipeline (contour levels, as a GUI user would, which
#            makes it send the pipeline state back): every PNG is written (without the fix
#            in flowviz.keep_view, 3 of the 11 were) and is byte for byte the image of the
#            same run unwatched; then an extract failure with catalyst.on_error = stop while
#            watched: exit 2 at the failing step, counted, logged, the client sees the end
# Rendering needs an X server: the PNG extractors run under xrun (tests/xrun.sh).
set -u
name=$1 bin=$2 src=$3 work=$4
fails=0 passes=0
ok() { passes=$((passes + 1)); echo "PASS $*"; }
bad() { fails=$((fails + 1)); echo "FAIL $*"; }
expect() { if eval "$1"; then ok "$2"; else bad "$2"; fi; }
finish() { echo "$passes passed, $fails failed"; [ "$fails" -eq 0 ]; exit $?; }
json_val() { sed -n "s/^  \"$2\": \"\{0,1\}\([^\",]*\)\"\{0,1\},\{0,1\}$/\1/p" "$1"; }
check() { /usr/bin/python3 "$src/tests/catalyst_check.py" "$@" || fails=$((fails + 1)); }
# xrun: under an Xvfb of its own that does not reset, retrying a dropped X connection
. "$src/tests/xrun.sh"
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}
mkdir -p "$work"
pl=$src/pipelines
# D/U = 250 s in both cases: 1 D/U = 100 steps, extracts every 0.25 D/U
one_du=(--set time.t_end=250 --set catalyst.interval=62.5 --set time.cfl=0.1)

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
	# an extract that fails (ParaView logs it, the call itself succeeds): steps 2..5
	fail_py=$src/tests/catalyst_extract_fail.py
	xrun "$bin" run "$src/cases/channel-d10.ini" --set time.t_end=12.5 \
		--set output.snapshot_interval=0 --set catalyst.interval=2.5 \
		--catalyst "$fail_py" --out "$out/extract" --quiet 2>"$out/extract.log"
	expect "[ $? -eq 0 ]" "a failing extract: the run completes (exit 0)"
	expect "grep -q \"pipeline 'catalyst_extract_fail' (script .*catalyst_extract_fail.py): [0-9]* VTK errors* at step 2, .*No view provided\" \
		'$out/extract.log'" "the failed extract is logged with pipeline, script, step and VTK's message"
	expect "[ \"$(json_val "$out/extract/summary.json" catalyst_errors)\" = 4 ]" \
		"summary.json: catalyst_errors = 4 (steps 2..5)"
	expect "[ \"$(ls "$out/extract/catalyst/extract_fail" | grep -c png)\" = 2 ]" \
		"the extracts of steps 0 and 1 were written"
	xrun "$bin" run "$src/cases/channel-d10.ini" --set time.t_end=12.5 \
		--set output.snapshot_interval=0 --set catalyst.interval=2.5 \
		--set catalyst.on_error=stop --catalyst "$fail_py" --out "$out/extract_stop" \
		--quiet 2>"$out/extract_stop.log"
	expect "[ $? -eq 2 ]" "a failing extract with catalyst.on_error = stop: exit 2"
	expect "[ \"$(json_val "$out/extract_stop/summary.json" steps)\" = 2 ]" "stopped at step 2"
	expect "[ \"$(json_val "$out/extract_stop/summary.json" catalyst_errors)\" = 1 ]" \
		"summary.json: catalyst_errors = 1"
	expect "[ -f '$out/extract_stop/checkpoint.bin' ]" "checkpoint written when stopped"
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
	# live_run TAG "CLIENT ARGS" RUN ARGS...: a client listening on its own port, then a run
	# (under xrun) connecting to it; sets run_rc and client_rc
	live_run() {
		local tag=$1 cargs=$2 client _
		shift 2
		port=$((port + 1))
		timeout 150 /usr/bin/pvpython "$src/tests/catalyst_live_client.py" "$port" \
			"$out/$tag.json" $cargs >"$out/$tag.client.log" 2>&1 &
		client=$!
		for _ in $(seq 60); do # until the client listens (the run would retry each step anyway)
			grep -q "Listening for primary Catalyst connection" "$out/$tag.client.log" && break
			sleep 0.5
		done
		MPSFLOW_CATALYST_LIVE=1 MPSFLOW_CATALYST_LIVE_URL=127.0.0.1:$port \
			xrun "$bin" run "$src/cases/channel-d10.ini" --set output.snapshot_interval=0 \
			--out "$out/$tag" --quiet "$@" >"$out/$tag.out" 2>"$out/$tag.log"
		run_rc=$?
		wait "$client"
		client_rc=$?
		grep catalyst_live_client "$out/$tag.client.log"
	}
	live_run particles "" --set time.t_end=50 --set catalyst.interval=2.5 \
		--catalyst "$src/tests/catalyst_live.py"
	expect "[ $run_rc -eq 0 ]" "the run with Catalyst Live exits 0"
	expect "[ $client_rc -eq 0 ]" "the client exits 0"
	expect "grep -q '\"points\": [1-9]' '$out/particles.json'" \
		"the client received the particles ($(cat "$out/particles.json" 2>/dev/null))"

	# images while watched: 11 calls (steps 0, 2, ..., 20); the client changes the contour
	# levels after its first update, which sends the pipeline state back to the run
	vort=(--set time.t_end=50 --set catalyst.interval=5 --catalyst "$pl/vorticity.py")
	live_run watched "--watch --set contours.Isosurfaces=-4,-2,-1,1,2,4" "${vort[@]}"
	expect "[ $run_rc -eq 0 ] && [ $client_rc -eq 0 ]" \
		"watched run and client (until the run's end) exit 0"
	expect "grep -q '\"set\": \"contours' '$out/watched.json'" \
		"the client changed the pipeline ($(cat "$out/watched.json" 2>/dev/null))"
	expect "grep -q 'the PNG extractor lost its view' '$out/watched.out'" \
		"the run loaded the client's state (its PNG extractor lost its view, given back)"
	calls=$(json_val "$out/watched/summary.json" catalyst_vorticity_calls)
	pngs=$(ls "$out/watched/catalyst/vorticity" 2>/dev/null | grep -c '\.png$')
	expect "[ \"$calls\" = 11 ] && [ \"$pngs\" = 11 ]" \
		"all images written while watched: $pngs PNG of $calls calls (11)"
	expect "! grep -q 'No view provided' '$out/watched.log'" "no extract failed"
	expect "[ \"$(json_val "$out/watched/summary.json" catalyst_errors)\" = 0 ]" \
		"summary.json: catalyst_errors = 0"
	# the same run unwatched: the same images (the channel's vorticity stays below the
	# contour levels, so the client's change of them shows in none)
	xrun "$bin" run "$src/cases/channel-d10.ini" --set output.snapshot_interval=0 \
		--out "$out/unwatched" --quiet "${vort[@]}" 2>"$out/unwatched.log"
	same=0
	for f in "$out"/unwatched/catalyst/vorticity/*.png; do
		cmp -s "$f" "$out/watched/catalyst/vorticity/$(basename "$f")" && same=$((same + 1))
	done
	expect "[ $same = 11 ]" "$same of the 11 images identical watched and unwatched"

	# an extract failing while watched, catalyst.on_error = stop: the documented exit 2
	live_run failstop "--watch" --set time.t_end=12.5 --set catalyst.interval=2.5 \
		--set catalyst.on_error=stop --catalyst "$src/tests/catalyst_extract_fail.py"
	expect "[ $run_rc -eq 2 ]" "a failing extract while watched, on_error = stop: exit 2"
	expect "[ $client_rc -eq 0 ]" "the client saw the run end and exits 0"
	expect "grep -q \"pipeline 'catalyst_extract_fail' .*VTK error.* at step 2\" '$out/failstop.log'" \
		"the failed extract is logged"
	expect "[ \"$(json_val "$out/failstop/summary.json" catalyst_errors)\" = 1 ] && \
		[ \"$(json_val "$out/failstop/summary.json" exit_code)\" = 2 ] && \
		[ \"$(json_val "$out/failstop/summary.json" steps)\" = 2 ]" \
		"summary.json: catalyst_errors 1, exit_code 2, steps 2"
	;;
*)
	echo "catalyst_tests.sh: unknown test '$name'" >&2
	exit 2
	;;
esac
finish
