#!/usr/bin/env bash
# cli_tests.sh - integration tests that run the mpsflow binary end to end.
# usage: cli_tests.sh NAME MPSFLOW SOURCE_DIR [PVPYTHON]
#   channel    a coarse channel run: exit 0, outputs present, u = U to 0.5 % after the ramp,
#              fluid count within one inflow column, mean |n-n0|/n0 < 1 %
#   restart    40 steps in one go == 20 steps + restart + 20 steps, bit for bit (checkpoint
#              file and every non-timing diagnostics column; with the square body also
#              forces.csv, through the shedding kick)
#   cfl_schedule  time.cfl_developed (the CFL schedule, physics/domain.h struct stepping):
#              the small channel with the square, CFL 0.1 then 0.3 from step 20: forces.csv
#              times step by dt0 to step 20 and by 3 dt0 after; a snapshot after the switch
#              has its step's time in the series index; check prints the switch; 40 steps in
#              one go == 15 + restart + 25 (across the switch) == 30 + restart + 10, bit for
#              bit (checkpoint, forces.csv, diagnostics); the schedule with a fixed time.dt,
#              or with means.start before the switch: exit 2 naming the keys
#   remap      --init-from: a D/dx = 15 run from a D/dx = 10 checkpoint starts at its time with
#              its mean flow; with --restart, or from another domain, exit 2, nothing written
#   threads    40 steps of the shortened cylinder case (the kick at step 20) on one thread
#              and on three: forces.csv, the checkpoint and every non-timing diagnostics
#              column identical, bit for bit (gather loops, fixed-chunk reductions)
#   signal     SIGTERM writes a checkpoint and exits 4; the run resumes from it
#   bad_input  each class of bad input: exit 2, one message naming file, line and key,
#              nothing written
#   blowup     an injected velocity blow-up stops with exit 3 naming step and particle id;
#              earlier snapshots are kept
#   failures   each other failure check of Step 13 fires on a case built to trigger it,
#              exit 3, the message naming the criterion, the step and the particle, the
#              summary's exit_code 3: a non-finite pressure (debug.inject_nan_step), particles
#              in a wall (debug.inject_escape_step: one more than the limit, 0.1 % of the
#              fluid), the pressure solve not converging (solver.ppe_max_iter = 1 for
#              limits.ppe_fail_steps = 3 steps); and on a physical start the stability map
#              found failing (docs/stability.md): the paper's scheme (gamma 0.001, plain
#              divergence, no shifting) on the Re = 40 square at D/dx = 10, CFL 0.5, stops on a
#              velocity blow-up (step 36), and with limits.min_density_ratio = 0.8 on the
#              number-density collapse before it (step 20)
#   resolution refined zones in `check` (levels counted against areas computed here, the
#              snapping), each class of inconsistent zones exit 2 naming key and range, run
#              and bench refusing zones with a PPE remedy (exit 2, nothing written), the
#              Taylor-Green patch case running with splits
#   check      `check` prints the snapped extents and counts of the paper's D/dx = 25 channel
#              (docs/method.md section 1: W1 rows at y_c +/- 150.5 dx, piston at x_c - 175.5 dx,
#              625 x 300 fluid); `check --keys` lists every key; every case file shipped
#              in cases/ is valid input (check exits 0)
#   paraview   pvpython opens a run's particles.hdf.series (tests/pv_check_output.py)
#   shedding   the coarse Re = 200 square sheds (tests/check_wake.py shedding): a shortened
#              domain (16 D x 8 D, body at (5 D, 4 D), blockage 1/8), D/dx = 8, CFL 0.2,
#              60 D/U with the standard kick at 5 D/U
#   regression 40 steps of the shortened cylinder case (default PPE solver) against
#              tests/reference/regression-forces.csv (made before the step was made faster),
#              within 20 ppe_tol max|Cd| (tests/check_regression.py)
#   steady     its Re = 40 twin, the same domain, length and kick, settles (check_wake.py
#              steady); both check the summary that `mpsflow summarize` rewrites
#   no_catalyst  (a build without -DMPSFLOW_CATALYST) --catalyst and [catalyst.NAME]
#              sections: exit 2, a message saying the build has no Catalyst, nothing written
#   write_fail a failed write at each write site (MPSFLOW_FAIL_WRITE=FILE:N, io/output.h) of
#              a 40-step run with the square (snapshots and checkpoints every 10 steps):
#              exit 1 and a message naming the file and the reason; what was written before
#              is intact (rows and snapshots as the undisturbed run's, no temporary files,
#              the checkpoint of the expected step); the restart from that checkpoint ends
#              bit for bit as the undisturbed run (forces.csv, checkpoint, diagnostics,
#              snapshot index, means.hdf); config.ini, the first write: exit 1, the folder
#              left empty, a new run into it ends as the undisturbed one
#   lock       one run per output folder (io/lock.h): a second run into the folder of a
#              live run exits 2 naming the folder and the live run's pid, and writes nothing
#              (config.ini stays the first's); so does summarize; a run killed with SIGKILL
#              leaves its lock file, which a --restart into the folder takes over with a
#              note naming the killed pid, and the restart ends bit for bit as an unkilled
#              run; a run that ends leaves no lock file; a lock held by another program
#              (python's fcntl.lockf on an empty file) is named by its pid
#   memory     the memory guard (solver/memory.h) both sides, through MPSFLOW_MEMORY_LIMIT:
#              the Re = 200 square at D/dx = 25 under a limit 10 % below check's estimate:
#              check, run and bench exit 5 with one message giving the estimate, the limit
#              and the largest D/dx that fits, run writes nothing; that D/dx passes the
#              same limit and the next one does not; 10 % above it the run goes (exit 0);
#              a malformed limit is exit 2; D/dx = 400 (inside the key's range) is refused
#              under a 24G limit and, where MemAvailable is below its estimate, without one;
#              the estimate against the peak resident set (getrusage of the child) of 3
#              steps with a snapshot after each and the means sampled at each, at D/dx = 10
#              and 25, within 20 %: the whole, and the part above what the program held
#              when it made the estimate (check's "program")
#   memory_peaks (label long) the same comparison at D/dx = 10, 25 and 50 for each PPE
#              solver (cg_amg, cg_ic0, cg_jacobi, cholmod), the table printed
#   exits      no silent exit: every exit code of every command (check, run, summarize,
#              bench, and the command line itself) driven once, with the first line of
#              stderr, the failure's one-line message, matched (notes may follow it):
#              check 0 1 2 5, run 0 1 2 3 4 5, summarize 0 1 2, bench 0 1 2 3 5; summarize's
#              exit 0 on a synthetic forces.csv of known statistics (Cd 1.5, Cl = 0.5 sin(2 pi
#              St t U/D) with St = 0.16: Cl rms 0.3536 and St 0.16 in summary.json)
#   kill       (label long) killed at any moment: the square in the small channel, 40 steps
#              with a snapshot at every step and a checkpoint every 5, is killed with SIGKILL
#              after a seeded random delay (MPSFLOW_KILL_SEED, default 2024), 50 times; each
#              time it is restarted from its last checkpoint (from scratch before the first)
#              and killed again, starting anew when it finishes first. After each kill
#              tests/check_killed.py finds every file under a final name complete and the
#              unkilled run's as far as it goes (snapshots by content, the series, config,
#              means, the CSVs with at most one torn last row), and a copy of the folder,
#              restarted to the end, matches the unkilled run bit for bit (forces.csv,
#              checkpoint.bin, diagnostics.csv untimed, means.hdf, the snapshot index)
#   full_disk  the same run into a small tmpfs (mount -t tmpfs; SKIP where mounting is not
#              permitted), once where a snapshot and once where diagnostics.csv or
#              forces.csv meets the full disk: exit 1 naming that file and 'No space left on
#              device', the rows up to the last checkpoint intact, and that checkpoint,
#              copied off the full disk, restarts to the undisturbed run's end; the same
#              where the checkpoint meets it (checkpoint.bin.tmp named, the previous one
#              kept); and a disk full before the first write: exit 1 naming the lock file,
#              nothing left
set -u
name=$1 bin=$2 src=$3 pv=${4:-}
work=$(mktemp -d "${TMPDIR:-/tmp}/mpsflow-cli.XXXXXX")
trap 'rm -rf "$work"' EXIT
fails=0 passes=0
ok() { passes=$((passes + 1)); echo "PASS $*"; }
bad() { fails=$((fails + 1)); echo "FAIL $*"; }
expect() { if eval "$1"; then ok "$2"; else bad "$2"; fi; }
finish() { echo "$passes passed, $fails failed"; [ "$fails" -eq 0 ]; exit $?; }

# a 10D x 6D channel at D/dx = 10 (6,000 fluid particles): seconds per hundred steps
case_file=$src/cases/channel-d10.ini
small=(--set geometry.length=1.0 --set geometry.height=0.6 --set geometry.centre_x=0.3
       --set geometry.centre_y=0.3)
csv_col() { awk -F, -v c="$2" 'NR==1{for(i=1;i<=NF;i++) if($i==c) k=i; next} {v=$k} END{print v}' "$1"; }
# diagnostics.csv without its timing columns (t_*_s): what must be reproducible
untimed() { awk -F, 'NR==1{for(i=1;i<=NF;i++) keep[i]=($i !~ /^t_/)} {o=""; for(i=1;i<=NF;i++) if(keep[i]) o=o $i ","; print o}' "$1"; }
json_val() { sed -n "s/^  \"$2\": \"\{0,1\}\([^\",]*\)\"\{0,1\},\{0,1\}$/\1/p" "$1"; }

# the cylinder tests' shortened domain (stated in the header above)
short_body=(--set geometry.length=1.6 --set geometry.height=0.8 --set geometry.centre_x=0.5
	    --set geometry.centre_y=0.4 --set geometry.d_over_dx=8 --set time.cfl=0.2
	    --set output.snapshot_interval=0 --set output.checkpoint_interval=0 --quiet)

case $name in
regression)
	out=$work/regression
	"$bin" run "$src/cases/square-re200-d10.ini" "${short_body[@]}" --steps 40 \
		--out "$out" >/dev/null
	expect "[ $? -eq 0 ]" "40 steps exit 0"
	/usr/bin/python3 "$src/tests/check_regression.py" "$src/tests/reference/regression-forces.csv" \
		"$out" 1e-8
	expect "[ $? -eq 0 ]" "forces as the reference"
	# the cell-order reorder at every step (default: every 20) must not change them either: a
	# slot-indexed array the permutation forgot would show here at once
	"$bin" run "$src/cases/square-re200-d10.ini" "${short_body[@]}" --steps 40 \
		--set solver.reorder_interval=1 --out "$out-reorder" >/dev/null
	expect "[ $? -eq 0 ]" "40 steps, reordered every step, exit 0"
	/usr/bin/python3 "$src/tests/check_regression.py" "$src/tests/reference/regression-forces.csv" \
		"$out-reorder" 1e-8
	expect "[ $? -eq 0 ]" "forces as the reference, reordered every step"
	;;
shedding|steady)
	if [ "$name" = shedding ]; then re=200 t_end=3000; else re=40 t_end=15000; fi
	out=$work/$name
	"$bin" run "$src/cases/square-re$re-d10.ini" "${short_body[@]}" --set time.t_end=$t_end \
		--out "$out"
	expect "[ $? -eq 0 ]" "Re = $re run of 60 D/U exits 0"
	"$bin" summarize "$out"
	expect "[ $? -eq 0 ]" "summarize exits 0"
	expect "[ -s '$out/centreline.csv' ] && [ -s '$out/surface_pressure.csv' ]" \
		"time-mean centreline and surface written"
	/usr/bin/python3 "$src/tests/check_wake.py" $name "$out"
	expect "[ $? -eq 0 ]" "check_wake.py $name"
	# the particles over the averaging window: the fluid's mean within the counts the run
	# had, the walls' share the layout's W1 and WD (check)
	walls=$("$bin" check "$out/config.ini" | sed -n 's/^;   fluid [0-9]*, wall W1 \([0-9]*\), dummy WD \([0-9]*\),.*/\1 \2/p' | awk '{print $1 + $2}')
	range=$(awk -F, 'NR > 1 {if (min == "" || $3 < min) min = $3; if ($3 > max) max = $3} END {print min, max}' "$out/diagnostics.csv")
	nf=$(json_val "$out/summary.json" n_fluid_mean) np=$(json_val "$out/summary.json" n_particles)
	expect "echo $range $nf $np $walls | awk '{exit !(\$3 >= \$1 && \$3 <= \$2 && (\$4 - \$3 - \$5)^2 < 1e-6)}'" \
		"n_fluid_mean $nf within the run's fluid counts ($range), n_particles $np = it + $walls walls"
	;;
channel)
	out=$work/channel
	"$bin" run "$case_file" "${small[@]}" --set flow.ramp_time=125 --set time.t_end=500 \
		--set output.snapshot_interval=125 --out "$out" --quiet
	expect "[ $? -eq 0 ]" "run exits 0"
	for f in config.ini diagnostics.csv particles.hdf.series checkpoint.bin summary.json \
		snapshots/s_00000000.hdf snapshots/s_00000200.hdf; do
		expect "[ -s '$out/$f' ]" "output $f written"
	done
	expect "[ \$(json_val '$out/summary.json' exit_reason) = completed ]" "summary: completed"
	expect "[ \$(json_val '$out/summary.json' steps) = 200 ]" "summary: 200 steps"
	u=$(csv_col "$out/diagnostics.csv" u_mean_m_s)
	expect "awk 'BEGIN{exit !(($u/0.0004 - 1)^2 < 0.005^2)}'" "mean u = U to 0.5 % (u/U = $(awk "BEGIN{print $u/0.0004}"))"
	nd=$(csv_col "$out/diagnostics.csv" nd_dev_mean)
	expect "awk 'BEGIN{exit !($nd < 0.01)}'" "mean |n-n0|/n0 = $nd < 1 %"
	range=$(awk -F, 'NR>1{if(min==""||$3<min)min=$3; if($3>max)max=$3} END{print max-min}' "$out/diagnostics.csv")
	expect "[ $range -le 59 ]" "fluid count range $range within one inflow column (59)"
	"$bin" check "$out/config.ini" >/dev/null
	expect "[ $? -eq 0 ]" "the written config.ini is a valid case file"
	;;
restart)
	common=("${small[@]}" --set flow.initial=uniform --set flow.ramp_time=0
		--set output.snapshot_interval=25 --set output.checkpoint_interval=1000 --quiet)
	"$bin" run "$case_file" "${common[@]}" --steps 40 --out "$work/a" &&
	"$bin" run "$case_file" "${common[@]}" --steps 20 --out "$work/b" &&
	cp -r "$work/b" "$work/c" &&
	"$bin" run "$case_file" "${common[@]}" --steps 20 --restart "$work/c/checkpoint.bin"
	expect "[ $? -eq 0 ]" "runs and restart exit 0"
	expect "cmp -s '$work/a/checkpoint.bin' '$work/c/checkpoint.bin'" \
		"checkpoint after 40 steps identical to 20 + restart + 20"
	expect "cmp -s <(untimed '$work/a/diagnostics.csv') <(untimed '$work/c/diagnostics.csv')" \
		"diagnostics identical (all non-timing columns, 40 rows)"
	expect "cmp -s '$work/a/particles.hdf.series' '$work/c/particles.hdf.series'" "snapshot series identical"
	expect "[ \$(json_val '$work/c/summary.json' steps) = 40 ]" "restarted summary counts 40 steps"
	# with the square: forces.csv, and the shedding kick at step 25, after the restart
	body=("${common[@]}" --set geometry.body=square --set shedding.kick_time=62.5)
	"$bin" run "$case_file" "${body[@]}" --steps 40 --out "$work/d" &&
	"$bin" run "$case_file" "${body[@]}" --steps 20 --out "$work/e" &&
	"$bin" run "$case_file" "${body[@]}" --steps 20 --restart "$work/e/checkpoint.bin"
	expect "[ $? -eq 0 ]" "body runs and restart exit 0"
	expect "cmp -s '$work/d/checkpoint.bin' '$work/e/checkpoint.bin'" \
		"body: checkpoint identical through the restart and the kick"
	expect "cmp -s '$work/d/forces.csv' '$work/e/forces.csv'" "body: forces.csv identical"
	# a version 1 checkpoint (the fuzz seed tests/fuzz/corpus/checkpoint/v1-step6.ckpt, which
	# make_seeds.sh keeps: step 6 of fuzz_checkpoint.c's case, written before the particles'
	# spacing joined the file) restarts exactly as the version 2 one this binary writes at the
	# same step (while the first six steps' physics stays as it was, as reference_runs asks; a
	# change there needs a new seed)
	sed -n '/^static const char case_text\[\] =/,/;$/p' "$src/tests/fuzz/fuzz_checkpoint.c" |
		sed -n 's/^[^"]*"\(.*\)"[;]*$/\1/p' | sed 's/\\n/\n/g' >"$work/ck.ini"
	ck=(--set output.snapshot_interval=50 --quiet)
	"$bin" run "$work/ck.ini" "${ck[@]}" --steps 6 --out "$work/v2" &&
	"$bin" run "$work/ck.ini" "${ck[@]}" --steps 8 --restart "$work/v2/checkpoint.bin"
	expect "[ $? -eq 0 ]" "version 2: 6 steps, restart to 8"
	cp -r "$work/v2" "$work/v1" && rm "$work/v1/checkpoint.bin"
	cp "$src/tests/fuzz/corpus/checkpoint/v1-step6.ckpt" "$work/v1/checkpoint.bin"
	"$bin" run "$work/ck.ini" "${ck[@]}" --steps 8 --restart "$work/v1/checkpoint.bin"
	expect "[ $? -eq 0 ] && cmp -s '$work/v1/checkpoint.bin' '$work/v2/checkpoint.bin'" \
		"a version 1 checkpoint restarts bit for bit as the version 2 one"
	expect "[ \"\$(head -c 15 '$work/v1/checkpoint.bin')\" = MPSFLOW-CKPT-v2 ]" "and is rewritten as version 2"
	# particles of two sizes (cases/taylor-green-patch.ini with ten times its step: 28 splits
	# and merges in 40 steps): those after step 20 repeat after a restart
	zone=(--set time.dt=0.5 --set time.t_end=20 --set output.snapshot_interval=5
	      --set output.checkpoint_interval=1000 --quiet)
	zc=$src/cases/taylor-green-patch.ini
	"$bin" run "$zc" "${zone[@]}" --steps 40 --out "$work/z1" &&
	"$bin" run "$zc" "${zone[@]}" --steps 20 --out "$work/z2" &&
	"$bin" run "$zc" "${zone[@]}" --steps 20 --restart "$work/z2/checkpoint.bin"
	expect "[ $? -eq 0 ]" "two sizes: runs and restart exit 0"
	expect "cmp -s '$work/z1/checkpoint.bin' '$work/z2/checkpoint.bin'" \
		"two sizes: checkpoint after 40 steps identical to 20 + restart + 20"
	expect "cmp -s <(untimed '$work/z1/diagnostics.csv') <(untimed '$work/z2/diagnostics.csv')" \
		"two sizes: diagnostics identical"
	;;
cfl_schedule)
	common=("${small[@]}" --set geometry.body=square --set output.snapshot_interval=25
		--set output.checkpoint_interval=1000)
	dt0=$("$bin" check "$case_file" "${common[@]}" | sed -n 's/.*chosen dt = \([^ ]*\) s.*/\1/p')
	early=("${common[@]}" --set time.cfl_developed=0.3
	       --set time.cfl_developed_from="$(awk -v d="$dt0" 'BEGIN{printf "%.17g", 20 * d}')")
	sched=("${early[@]}" --set means.start=50 --quiet)
	out=$("$bin" check "$case_file" "${early[@]}" --set means.start=50)
	expect "printf '%s' \"\$out\" | grep -q 'CFL schedule: from step 20, '" "check prints the switch at step 20"
	"$bin" run "$case_file" "${sched[@]}" --steps 40 --out "$work/a" &&
	"$bin" run "$case_file" "${sched[@]}" --steps 15 --out "$work/b" &&
	"$bin" run "$case_file" "${sched[@]}" --steps 25 --restart "$work/b/checkpoint.bin" &&
	"$bin" run "$case_file" "${sched[@]}" --steps 30 --out "$work/c" &&
	"$bin" run "$case_file" "${sched[@]}" --steps 10 --restart "$work/c/checkpoint.bin"
	expect "[ $? -eq 0 ]" "runs and restarts exit 0"
	# forces.csv: step, time_s; the step of each row
	steps_ok=$(awk -F, -v d="$dt0" 'NR > 1 { h = (NR == 2) ? $2 : $2 - t; t = $2;
		want = ($1 <= 20) ? d : 3 * d; if (h < want * (1 - 1e-9) || h > want * (1 + 1e-9)) bad++ }
		END { print (NR == 41 && !bad) ? "yes" : "no" }' "$work/a/forces.csv")
	expect "[ '$steps_ok' = yes ]" "forces.csv: dt0 to step 20, 3 dt0 after (40 rows)"
	expect "[ \$(json_val '$work/a/summary.json' cfl_developed_from_step) = 20 ]" "summary: the switch step"
	snap_t=$(/usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print([f['time'] for f in d['files'] if f['name'].endswith('00000023.hdf')][0])" "$work/a/particles.hdf.series")
	expect "awk -v t='$snap_t' -v d='$dt0' 'BEGIN{exit !(t > 0 && (t - 29 * d) < 1e-9 * t && (29 * d - t) < 1e-9 * t)}'" \
		"the snapshot of step 23 (20 dt0 + 3 x 3 dt0) has t = 29 dt0 in the series ($snap_t s)"
	for x in b c; do
		expect "cmp -s '$work/a/checkpoint.bin' '$work/$x/checkpoint.bin'" "checkpoint as one go ($x)"
		expect "cmp -s '$work/a/forces.csv' '$work/$x/forces.csv'" "forces.csv as one go ($x)"
		expect "cmp -s <(untimed '$work/a/diagnostics.csv') <(untimed '$work/$x/diagnostics.csv')" \
			"diagnostics as one go ($x)"
	done
	err=$("$bin" run "$case_file" "${sched[@]}" --set time.dt=1 --steps 1 --out "$work/bad1" 2>&1)
	expect "[ $? -eq 2 ] && [ ! -e '$work/bad1' ]" "schedule with a fixed dt: exit 2, nothing written"
	expect "printf '%s' \"\$err\" | grep -q 'time.cfl_developed = 0.3 (--set:.*) needs .*time.dt = 1 s'" \
		"its message names time.cfl_developed and time.dt"
	err=$("$bin" run "$case_file" "${early[@]}" --set means.start=10 --steps 1 --out "$work/bad2" 2>&1)
	expect "[ $? -eq 2 ] && [ ! -e '$work/bad2' ]" "means before the switch: exit 2, nothing written"
	expect "printf '%s' \"\$err\" | grep -q 'means.start = 10 s (--set:.*) comes before'" \
		"its message names means.start and the switch"
	;;
remap)
	# a run started from another resolution's checkpoint (--init-from, solver/remap.h): the
	# small channel at D/dx = 10 from rest for 60 steps of its ramp (checkpoint), one step
	# more from that checkpoint; then at D/dx = 15 from the same checkpoint
	common=(--set geometry.height=0.6 --set geometry.centre_x=0.3 --set geometry.centre_y=0.3
		--set output.snapshot_interval=0 --set output.checkpoint_interval=0 --quiet)
	"$bin" run "$case_file" --set geometry.length=1.0 "${common[@]}" --steps 60 --out "$work/coarse" &&
	cp -r "$work/coarse" "$work/coarse61" &&
	"$bin" run "$case_file" --set geometry.length=1.0 "${common[@]}" --steps 1 \
		--restart "$work/coarse61/checkpoint.bin"
	expect "[ $? -eq 0 ]" "coarse run exits 0"
	"$bin" run "$case_file" --set geometry.length=1.0 "${common[@]}" --set geometry.d_over_dx=15 \
		--steps 3 --init-from "$work/coarse/checkpoint.bin" --out "$work/fine" 2>"$work/fine.err"
	expect "[ $? -eq 0 ]" "fine run from the coarse checkpoint exits 0"
	row() { sed -n "$2p" "$1" | cut -d, -f"$3"; } # time_s is column 2, u_mean_m_s 11
	t60=$(row "$work/coarse61/diagnostics.csv" 61 2) u60=$(row "$work/coarse61/diagnostics.csv" 61 11)
	t61=$(row "$work/coarse61/diagnostics.csv" 62 2) u61=$(row "$work/coarse61/diagnostics.csv" 62 11)
	t1=$(row "$work/fine/diagnostics.csv" 2 2) u1=$(row "$work/fine/diagnostics.csv" 2 11)
	dt=$(json_val "$work/fine/summary.json" dt_s)
	# the first fine step is the step of dt nearest the checkpoint's time, plus one
	expect "awk 'BEGIN{d = $t1 - $dt - $t60; exit !(d <= $dt / 2 && -d <= $dt / 2)}'" \
		"fine run starts at the coarse time ($t60 s; first fine step at $t1 s, dt $dt s)"
	# its mean u is the coarse run's at that time (interpolated between its steps 60 and 61)
	# within 0.5 %; the fine case's own start would be 0 (rest), the ramp moves it 2 % a step
	expect "awk 'BEGIN{u = $u60 + ($u61 - $u60) * ($t1 - $t60) / ($t61 - $t60); print \"   coarse \" u \", fine \" $u1; exit !(u > 0 && ($u1 - u)^2 < (0.005 * u)^2)}'" \
		"mean u of the first fine step as the coarse run's at that time, within 0.5 %"
	expect "[ \"\$(json_val '$work/fine/summary.json' initialised_from)\" = '$work/coarse/checkpoint.bin' ]" \
		"summary names the checkpoint it started from"
	# other radii and wall layers than the checkpoint's (re_l 3.1, 3 layers): the source is
	# rebuilt with its own, so the flow comes over as before (within the same 0.5 %)
	"$bin" run "$case_file" --set geometry.length=1.0 "${common[@]}" --set mps.re_l_over_dx=2.1 \
		--set geometry.wall_layers=2 --steps 1 --init-from "$work/coarse/checkpoint.bin" \
		--out "$work/radii" 2>"$work/radii.err"
	expect "[ $? -eq 0 ]" "a run at re_l 2.1, 2 wall layers from the re_l 3.1 checkpoint exits 0"
	t1r=$(row "$work/radii/diagnostics.csv" 2 2) u1r=$(row "$work/radii/diagnostics.csv" 2 11)
	expect "awk 'BEGIN{u = $u60 + ($u61 - $u60) * ($t1r - $t60) / ($t61 - $t60); print \"   coarse \" u \", re_l 2.1 \" $u1r; exit !(u > 0 && ($u1r - u)^2 < (0.005 * u)^2)}'" \
		"mean u of its first step as the coarse run's at that time, within 0.5 %"
	# a run with a refined zone (D/dx 20 in [0.5, 3] x [-1.5, 1.5] D) from the uniform
	# checkpoint: its particles of both sizes take the coarse run's flow (within the same 0.5 %)
	"$bin" run "$case_file" --set geometry.length=1.0 "${common[@]}" --set resolution.levels=1 \
		--set resolution.zone1_x0_over_d=0.5 --set resolution.zone1_x1_over_d=3 \
		--set resolution.zone1_y0_over_d=-1.5 --set resolution.zone1_y1_over_d=1.5 --steps 2 \
		--init-from "$work/coarse/checkpoint.bin" --out "$work/zoned" 2>"$work/zoned.err"
	expect "[ $? -eq 0 ]" "a run with a refined zone from the uniform checkpoint exits 0"
	t1z=$(row "$work/zoned/diagnostics.csv" 2 2) u1z=$(row "$work/zoned/diagnostics.csv" 2 11)
	expect "awk 'BEGIN{u = $u60 + ($u61 - $u60) * ($t1z - $t60) / ($t61 - $t60); print \"   coarse \" u \", zoned \" $u1z; exit !(u > 0 && ($u1z - u)^2 < (0.005 * u)^2)}'" \
		"mean u of the zoned run's first step as the coarse run's at that time, within 0.5 %"
	"$bin" run "$case_file" --set geometry.length=1.0 "${common[@]}" --steps 1 \
		--init-from "$work/coarse/checkpoint.bin" --restart "$work/coarse/checkpoint.bin" \
		--out "$work/both" 2>/dev/null
	expect "[ $? -eq 2 ] && [ ! -e '$work/both' ]" "--restart with --init-from: exit 2, nothing written"
	"$bin" run "$case_file" --set geometry.length=1.1 "${common[@]}" --steps 1 \
		--init-from "$work/coarse/checkpoint.bin" --out "$work/other" 2>"$work/other.err"
	expect "[ $? -eq 2 ] && [ ! -e '$work/other' ] && grep -q 'coarse/checkpoint.bin' '$work/other.err'" \
		"a checkpoint of another domain: exit 2, the file named, nothing written"
	;;
threads)
	# the result must not depend on the thread count (docs/architecture.md): what lets a run
	# lost with its machine be regenerated exactly on another, whatever its cores
	for t in 1 3; do
		OMP_NUM_THREADS=$t OMP_WAIT_POLICY=passive "$bin" run "$src/cases/square-re200-d10.ini" \
			"${short_body[@]}" --set shedding.kick_time=25 --steps 40 --out "$work/t$t" >/dev/null
		expect "[ $? -eq 0 ]" "40 steps on $t thread(s) exit 0"
	done
	expect "cmp -s '$work/t1/forces.csv' '$work/t3/forces.csv'" "forces.csv identical on 1 and 3 threads"
	expect "cmp -s '$work/t1/checkpoint.bin' '$work/t3/checkpoint.bin'" \
		"checkpoint identical on 1 and 3 threads"
	expect "cmp -s <(untimed '$work/t1/diagnostics.csv') <(untimed '$work/t3/diagnostics.csv')" \
		"diagnostics identical on 1 and 3 threads (all non-timing columns)"
	# and the comparison can fail: the kick moved by one step changes the forces
	OMP_NUM_THREADS=1 "$bin" run "$src/cases/square-re200-d10.ini" "${short_body[@]}" \
		--set shedding.kick_time=26.25 --steps 40 --out "$work/t1k" >/dev/null
	expect "! cmp -s '$work/t1/forces.csv' '$work/t1k/forces.csv'" \
		"a kick one step later gives other forces (the comparison sees a change)"
	# particles of two sizes: the splits and merges, the consistent pressure's GMRES
	for t in 1 3; do
		OMP_NUM_THREADS=$t OMP_WAIT_POLICY=passive "$bin" run "$src/cases/taylor-green-patch.ini" \
			--set time.dt=0.5 --set time.t_end=20 --set output.snapshot_interval=0 \
			--out "$work/z$t" >/dev/null
		expect "[ $? -eq 0 ]" "two sizes: 40 steps on $t thread(s) exit 0"
	done
	expect "cmp -s '$work/z1/checkpoint.bin' '$work/z3/checkpoint.bin'" \
		"two sizes: checkpoint identical on 1 and 3 threads"
	;;
signal)
	out=$work/sig
	"$bin" run "$case_file" "${small[@]}" --out "$out" --quiet &
	pid=$!
	for _ in $(seq 300); do
		[ "$(wc -l <"$out/diagnostics.csv" 2>/dev/null || echo 0)" -gt 6 ] && break
		sleep 0.1
	done
	kill -TERM $pid
	wait $pid
	rc=$?
	expect "[ $rc -eq 4 ]" "SIGTERM: exit code 4 (got $rc)"
	expect "[ -s '$out/checkpoint.bin' ]" "checkpoint written"
	expect "[ \$(json_val '$out/summary.json' exit_reason) = interrupted ]" "summary: interrupted"
	steps=$(json_val "$out/summary.json" steps)
	rows=$(($(wc -l <"$out/diagnostics.csv") - 1))
	expect "[ '$rows' = '$steps' ]" "diagnostics flushed to the checkpoint's step ($rows rows, $steps steps)"
	"$bin" run "$case_file" "${small[@]}" --restart "$out/checkpoint.bin" --steps 3 --quiet
	expect "[ $? -eq 0 ]" "resumes from the checkpoint"
	expect "[ \$(json_val '$out/summary.json' steps) = $((steps + 3)) ]" "resumed run advanced 3 steps"
	;;
bad_input)
	# each: case-file body, expected stderr pattern
	try() {
		local label=$1 body=$2 pattern=$3
		shift 3
		printf '%s\n' "$body" >"$work/bad.ini"
		local err
		err=$("$bin" run "$work/bad.ini" --out "$work/out_$label" --quiet "$@" 2>&1 >/dev/null)
		local rc=$?
		expect "[ $rc -eq 2 ]" "$label: exit 2 (got $rc)"
		expect "printf '%s' \"\$err\" | grep -q -- \"$pattern\"" "$label: message '$err'"
		expect "[ \$(printf '%s\n' \"\$err\" | wc -l) -eq 1 ]" "$label: one message"
		expect "[ ! -e '$work/out_$label' ]" "$label: nothing written"
	}
	try unknown_key $'[geometry]\nd = 0.1\nwidth = 3' "bad.ini:3: key 'geometry.width'"
	try unknown_section $'[geometry]\nd = 0.1\n[mesh]\nx = 1' "bad.ini:3:"
	try duplicate_key $'[time]\ncfl = 0.1\n\ncfl = 0.2' "bad.ini:4: key 'time.cfl'"
	try malformed_number $'[flow]\nnu = 1e-6x' "bad.ini:2: key 'flow.nu'"
	try out_of_range $'[time]\ncfl = 5' "bad.ini:2: key 'time.cfl'.*allowed"
	try bad_word $'[geometry]\ny_boundary = sticky' "bad.ini:2: key 'geometry.y_boundary'"
	try d_over_dx_fraction $'[geometry]\nd_over_dx = 12.5' "geometry.d_over_dx = 12.5 .line 2. must be a whole number"
	try body_outside $'[geometry]\ncentre_x = 3.0' "geometry.*centre_x"
	try set_unknown $'[time]\ncfl = 0.1' "--set:1: key 'time.cflx'" --set time.cflx=0.2
	try set_malformed $'[time]\ncfl = 0.1' "--set:1" --set timecfl
	err=$("$bin" run "$work/missing.ini" --out "$work/out_missing" 2>&1)
	expect "[ $? -eq 2 ]" "missing case file: exit 2"
	expect "[ ! -e '$work/out_missing' ]" "missing case file: nothing written"
	head -c 1000 /dev/urandom >"$work/junk.bin"
	err=$("$bin" run "$case_file" "${small[@]}" --restart "$work/junk.bin" --out "$work/out_junk" 2>&1)
	expect "[ $? -eq 2 ]" "bad checkpoint: exit 2 ($err)"
	expect "[ ! -e '$work/out_junk' ]" "bad checkpoint: nothing written"
	"$bin" run "$case_file" "${small[@]}" --steps 2 --out "$work/other" --quiet
	err=$("$bin" run "$case_file" --restart "$work/other/checkpoint.bin" --out "$work/out_mismatch" 2>&1)
	expect "[ $? -eq 2 ]" "checkpoint of another geometry: exit 2"
	expect "printf '%s' \"\$err\" | grep -q 'does not match the case'" "checkpoint mismatch message"
	err=$("$bin" run "$case_file" --steps abc 2>&1)
	expect "[ $? -eq 2 ]" "bad option value: exit 2"
	;;
blowup)
	out=$work/blow
	err=$("$bin" run "$case_file" "${small[@]}" --set debug.inject_blowup_step=5 \
		--set output.snapshot_interval=1 --out "$out" --quiet 2>&1)
	rc=$?
	expect "[ $rc -eq 3 ]" "injected blow-up: exit 3 (got $rc)"
	expect "printf '%s' \"\$err\" | grep -q 'step 5: velocity blow-up at fluid particle id [0-9]'" \
		"message names step, particle id and quantity"
	expect "[ \$(json_val '$out/summary.json' exit_code) = 3 ]" "summary: exit_code 3"
	expect "[ -s '$out/snapshots/s_00000004.hdf' ]" "last good snapshot (step 4) kept"
	expect "[ ! -e '$out/snapshots/s_00000005.hdf' ]" "no snapshot of the failed step"
	expect "[ -s '$out/fail_step_00000005.hdf' ]" "state at failure written apart"
	expect "! ls '$out'/snapshots/*.tmp >/dev/null 2>&1" "no temporary files left"
	;;
failures)
	# one failing run: exit 3 and the message's pattern; the summary says exit 3
	fails_with() { # NAME PATTERN RUN-ARGS...
		local what=$1 pat=$2 out=$work/fail-$1
		shift 2
		err=$("$bin" run "$@" --set output.snapshot_interval=0 --out "$out" --quiet 2>&1)
		rc=$?
		expect "[ $rc -eq 3 ]" "$what: exit 3 (got $rc)"
		expect "printf '%s' \"\$err\" | grep -q '$pat'" "$what: the message names it ($pat)"
		expect "[ \$(json_val '$out/summary.json' exit_code) = 3 ]" "$what: summary exit_code 3"
	}
	fails_with nan 'step 4: non-finite pressure at fluid particle id [0-9]' \
		"$case_file" "${small[@]}" --set debug.inject_nan_step=4 --steps 10
	fails_with escape 'step 4: fluid particle id [0-9]* entered a wall .*; 11 particles have entered walls (limit 10)' \
		"$case_file" "${small[@]}" --set debug.inject_escape_step=4 --steps 10
	fails_with ppe 'step 3: pressure solve did not converge for 3 consecutive steps' \
		"$case_file" "${small[@]}" --set solver.ppe_max_iter=1 --set limits.ppe_fail_steps=3 --steps 10
	paper=("$src/cases/square-re40-d10.ini" --set mps.gamma=0.001 --set mps.divergence=plain
	       --set mps.shift_coefficient=0 --set time.cfl=0.5 --steps 60)
	fails_with blowup 'step [0-9]*: velocity blow-up at fluid particle id [0-9]' "${paper[@]}"
	fails_with collapse 'step [0-9]*: number-density collapse at fluid particle id [0-9]*: n\*/n0 = 0\.[0-7]' \
		"${paper[@]}" --set limits.min_density_ratio=0.8
	;;
check)
	out=$("$bin" check "$src/cases/channel.ini")
	expect "[ $? -eq 0 ]" "check exits 0"
	expect "printf '%s' \"\$out\" | grep -q 'piston front x = -0.002 m'" "piston front snapped to x_c - 175.5 dx"
	expect "printf '%s' \"\$out\" | grep -q 'wall W1 rows y = -0.002 and 1.202 m'" "W1 rows at y_c -/+ 150.5 dx"
	expect "printf '%s' \"\$out\" | grep -q 'fluid 187500,'" "625 x 300 fluid particles"
	expect "printf '%s' \"\$out\" | grep -q '300 fluid rows'" "inflow column of 300"
	expect "printf '%s' \"\$out\" | grep -q 'chosen dt = 1 s = 0.004 D/U'" "dt from CFL 0.1"
	for c in "$src"/cases/*.ini; do
		"$bin" check "$c" >/dev/null 2>"$work/check.err"
		expect "[ $? -eq 0 ]" "$(basename "$c") is valid input (check exits 0)$(head -c 300 "$work/check.err")"
	done
	keys=$("$bin" check --keys | grep -c '^[a-z]*\.[a-z_]* ')
	expect "[ $keys -ge 56 ]" "check --keys lists $keys keys"
	expect "cmp -s <(\"$bin\" check --keys --markdown) <(sed -n '/^| section | key /,/^[^|]/p' '$src/docs/case-keys.md' | grep '^|')" \
		"docs/case-keys.md holds the table check --keys --markdown prints"
	;;
resolution)
	# refined zones (docs/method.md 10): check's levels against the zones' areas computed
	# here, the snapping, every class of inconsistent zones refused (exit 2, key and allowed
	# range named), and run and bench refusing the zones (exit 2, nothing written)
	c200=$src/cases/square-re200.ini
	n0=$("$bin" check "$c200" | sed -n 's/^;   fluid \([0-9]*\), .*/\1/p')
	out=$("$bin" check "$c200" --set resolution.levels=2)
	expect "[ $? -eq 0 ]" "check with two refined zones exits 0"
	lev() { printf '%s\n' "$out" | sed -n "s/^;   level $1: .* \([0-9]*\) fluid particles/\1/p"; }
	box() { printf '%s\n' "$out" | sed -n "s/^;   level $1: .*zone x\/D \[\(.*\), \(.*\)\], y\/D \[\(.*\), \(.*\)\] from.*/\1 \2 \3 \4/p"; }
	# cells of side 1/N D in a box x0 x1 y0 y1 (over D)
	cells() { echo "$2" | awk -v n="$1" '{ printf "%d", ($2 - $1) * n * ($4 - $3) * n + 0.5 }'; }
	# D/dx 25, 50, 100; the uniform region is its fluid and the body's 26 x 26 nodes (D/dx 25:
	# nodes half a spacing off the faces), the finest body 101 x 101 (nodes on the faces)
	a1=$(cells 25 "$(box 1)") b1=$(cells 50 "$(box 1)") b2=$(cells 50 "$(box 2)") c2=$(cells 100 "$(box 2)")
	expect "[ \"$(lev 0)\" = $((n0 + 26 * 26 - a1)) ]" "level 0: the uniform region less zone 1's $a1 cells ($(lev 0))"
	expect "[ \"$(lev 1)\" = $((b1 - b2)) ]" "level 1: zone 1 less zone 2 at D/dx = 50 ($(lev 1))"
	expect "[ \"$(lev 2)\" = $((c2 - 101 * 101)) ]" "level 2: zone 2 less the body at D/dx = 100 ($(lev 2))"
	expect "[ $((b2 * 4)) = $c2 ] && [ $((a1 * 4)) = $b1 ]" "each zone whole cells of the coarser level"
	expect "printf '%s' \"\$out\" | grep -q 'dt = 0.1 s = 0.002 D/U'" "the step of the finest level"
	# zone edges snap outward to the coarser level's cell edges, which (the coarse nodes the
	# centres of 2 x 2 blocks of the body-aligned fine ones) lie at (m - 1/4) dx from the
	# body's centre: -2 D -> -2.01, 9.98 -> 9.99, -2.96 -> -2.97, 3 -> 3.03
	out=$("$bin" check "$c200" --set resolution.levels=1 --set resolution.zone1_x1_over_d=9.98 \
		--set resolution.zone1_y0_over_d=-2.96)
	expect "printf '%s' \"\$out\" | grep -q 'zone x/D \[-2.01, 9.99\], y/D \[-2.97, 3.03\]'" \
		"zone edges snapped outward to the coarser level's cell edges"
	refused() { # [CASE=FILE] refused WHAT GREP --set...
		local what=$1 pat=$2
		shift 2
		"$bin" check "${CASE:-$c200}" "$@" >/dev/null 2>"$work/err"
		expect "[ $? -eq 2 ]" "$what: exit 2"
		expect "grep -q -- \"$pat\" '$work/err'" "$what: the message names the key and the allowed range"
	}
	refused "a transition narrower than the kernel" "transition_over_dx = 2 (--set:2).*allowed: transition_over_dx >= re_l_over_dx" \
		--set resolution.levels=1 --set resolution.transition_over_dx=2
	refused "zone 1 into the outlet band" "zone1_x1_over_d = 30 (--set:2).*outlet band .*(allowed: zone1_x1_over_d <= " \
		--set resolution.levels=1 --set resolution.zone1_x1_over_d=30
	refused "zone 1 into a wall" "zone1_y1_over_d = 6 (--set:2).*upper wall .*(allowed: zone1_y1_over_d <= " \
		--set resolution.levels=1 --set resolution.zone1_y1_over_d=6
	refused "zone 2 outside zone 1" "zone2_x1_over_d = 12 (--set:2).*zone 1's x1 edge .*(allowed: zone2_x1_over_d <= " \
		--set resolution.levels=2 --set resolution.zone2_x1_over_d=12
	refused "zone 2 within the finest strays' reach of zone 1's edge" \
		"zone2_y1_over_d = 2.9 (--set:2).*strays' reach.*(allowed: zone2_y1_over_d <= 2.7625)" \
		--set resolution.levels=2 --set resolution.zone2_y1_over_d=2.9
	"$bin" check "$c200" --set resolution.levels=2 --set resolution.zone2_x0_over_d=-1.9 \
		>/dev/null 2>"$work/err"
	expect "[ $? -eq 0 ]" "zone 2's upstream edge within the transition of zone 1's: accepted (the inflow enters there; no strays leave)"
	refused "the body outside the finest zone" "zone2_x0_over_d = -0.6 (--set:2).*body's wall layers .*(allowed: zone2_x0_over_d <= " \
		--set resolution.levels=2 --set resolution.zone2_x0_over_d=-0.6
	refused "a box the wrong way round" "zone1_y0_over_d = 4 (--set:2) is not below resolution.zone1_y1_over_d = 3" \
		--set resolution.levels=1 --set resolution.zone1_y0_over_d=4
	refused "a finest D/dx past 400" "puts D/dx = 600 at the body (allowed: d_over_dx 2^levels <= 400)" \
		--set resolution.levels=2 --set geometry.d_over_dx=150
	refused "four levels" "'resolution.levels' = '4': out of range (allowed: \\[0, 3\\] levels)" \
		--set resolution.levels=4
	# three zones (four sizes): zone 3 inside zone 2 by level 3's strays' reach
	CASE="$src/cases/square-re200-z50.ini" refused "zone 3 within the strays' reach of zone 2's edge" \
		"zone3_y1_over_d = 1.2 (--set:1).*zone 2's y1 edge (the strays' reach k_max (l_3 + l_1)/2.*(allowed: zone3_y1_over_d <= 1.025)" \
		--set resolution.zone3_y1_over_d=1.2
	CASE="$src/cases/square-re200-z50.ini" refused "the body outside zone 3" \
		"zone3_y1_over_d = 0.7 (--set:1).*body's wall layers .*(allowed: zone3_y1_over_d >= 0.72)" \
		--set resolution.zone3_y1_over_d=0.7
	printf '[resolution]\nlevels = 1\nzone1_x0_over_d = -9\n' >"$work/zones.ini"
	"$bin" check "$work/zones.ini" >/dev/null 2>"$work/err"
	expect "[ $? -eq 2 ] && grep -q 'zones.ini: resolution: resolution.zone1_x0_over_d = -9 (line 3)' '$work/err'" \
		"in a case file: exit 2, the file and the line named"
	# the time step takes zones but not the PPE remedies without a multi-size form
	rm -rf "$work/vr"
	"$bin" run "$c200" --set resolution.levels=1 --set mps.ppe_laplacian=div_grad --out "$work/vr" \
		--quiet 2>"$work/err"
	expect "[ $? -eq 2 ] && [ ! -e '$work/vr' ]" "run refuses zones with div_grad: exit 2, nothing written"
	expect "grep -q 'the case.s mps.ppe_laplacian (--set:2) is not (allowed with zones: mps.ppe_laplacian = standard)' '$work/err'" \
		"run says why, naming the key"
	"$bin" bench "$c200" --set resolution.levels=1 --set mps.ppe_ecs=1 --steps 2 >/dev/null 2>"$work/err"
	expect "[ $? -eq 2 ] && grep -q 'mps.ppe_ecs (--set:2) is not' '$work/err'" \
		"bench refuses zones with the error-compensating source: exit 2, the key named"
	# the periodic box takes them: particles split as they enter the patch
	laid=$("$bin" check "$src/cases/taylor-green-patch.ini" | sed -n 's/^;   fluid \([0-9]*\), .*/\1/p')
	"$bin" run "$src/cases/taylor-green-patch.ini" --out "$work/tgp" --quiet
	expect "[ $? -eq 0 ]" "cases/taylor-green-patch.ini runs: exit 0"
	expect "[ \$(json_val '$work/tgp/summary.json' fluid_final) -gt $laid ]" \
		"more fluid particles at its end than the $laid laid out (splits)"
	;;
paraview)
	out=$work/pv
	"$bin" run "$case_file" "${small[@]}" --steps 30 --set output.snapshot_interval=25 \
		--out "$out" --quiet
	expect "[ $? -eq 0 ]" "run exits 0"
	"$pv" "$src/tests/pv_check_output.py" "$out"
	expect "[ $? -eq 0 ]" "pvpython reads the output (pv_check_output.py)"
	;;
no_catalyst)
	"$bin" run "$case_file" --catalyst "$src/pipelines/vorticity.py" --out "$work/nc1" \
		2>"$work/nc1.log"
	expect "[ $? -eq 2 ]" "--catalyst: exit 2"
	expect "grep -q 'this build has no Catalyst' '$work/nc1.log'" "says the build has no Catalyst"
	expect "[ ! -e '$work/nc1' ]" "nothing written"
	{ cat "$case_file"; printf '\n[catalyst.v]\nscript = %s\n' "$src/pipelines/vorticity.py"; } \
		>"$work/v.ini"
	"$bin" run "$work/v.ini" --out "$work/nc2" 2>"$work/nc2.log"
	expect "[ $? -eq 2 ]" "[catalyst.v] section: exit 2"
	expect "grep -q 'v.ini:[0-9]*: \[catalyst.v\]: this build has no Catalyst' '$work/nc2.log'" \
		"names file, line and section"
	"$bin" check "$work/v.ini" >/dev/null
	expect "[ $? -eq 0 ]" "check still reads the section"
	;;
lock)
	common=("${small[@]}" --set flow.initial=uniform --set flow.ramp_time=0
		--set output.snapshot_interval=25 --set output.checkpoint_interval=25
		--set time.t_end=1e6 --quiet)
	a=$work/a
	"$bin" run "$case_file" "${common[@]}" --out "$a" 2>"$a.err" &
	pid=$!
	for _ in $(seq 600); do
		[ "$(cat "$a/diagnostics.csv" 2>/dev/null | wc -l)" -gt 25 ] && break
		sleep 0.1
	done
	expect "grep -q '^pid $pid host .* started ' '$a/mpsflow.lock'" \
		"the live run's lock file names it ($(cat "$a/mpsflow.lock"))"
	err=$("$bin" run "$case_file" "${common[@]}" --set time.cfl=0.05 --out "$a" 2>&1)
	rc=$?
	expect "[ $rc -eq 2 ]" "a second run into the busy folder: exit 2 (got $rc)"
	expect "printf '%s' \"\$err\" | grep -q \"^$a: output folder in use by another run (pid $pid host \"" \
		"its one message names the folder and the running process ($err)"
	expect "[ \$(printf '%s\n' \"\$err\" | wc -l) -eq 1 ]" "one line"
	err=$("$bin" summarize "$a" 2>&1)
	rc=$?
	expect "[ $rc -eq 2 ] && printf '%s' \"\$err\" | grep -q 'output folder in use'" \
		"summarize into the busy folder: exit 2, the same message (got $rc)"
	expect "kill -0 $pid" "the first run is still running"
	kill -KILL $pid
	wait $pid 2>/dev/null
	expect "[ -s '$a/mpsflow.lock' ] && [ -s '$a/checkpoint.bin' ]" \
		"SIGKILL leaves the lock file and a checkpoint"
	"$bin" run "$case_file" "${common[@]}" --restart "$a/checkpoint.bin" --steps 0 \
		--out "$work/peek" 2>/dev/null
	ckpt=$(json_val "$work/peek/summary.json" steps)
	expect "[ -n '$ckpt' ] && [ $ckpt -ge 10 ]" "the killed run's checkpoint is of step $ckpt"
	"$bin" run "$case_file" "${common[@]}" --restart "$a/checkpoint.bin" --steps 15 2>"$a.restart.err"
	rc=$?
	expect "[ $rc -eq 0 ]" "--restart into the killed run's folder: exit 0 (got $rc)"
	expect "grep -q 'mpsflow.lock: taking over the lock of a run that ended without releasing it (pid $pid host ' '$a.restart.err'" \
		"the stale lock is taken over, with a note naming the killed pid ($(head -c 200 "$a.restart.err"))"
	expect "[ ! -e '$a/mpsflow.lock' ]" "no lock file left after the run"
	ref=$work/ref
	"$bin" run "$case_file" "${common[@]}" --steps $((ckpt + 15)) --out "$ref"
	expect "[ $? -eq 0 ] && [ ! -e '$ref/mpsflow.lock' ]" "an unkilled run of $((ckpt + 15)) steps: exit 0, no lock file left"
	expect "cmp -s '$ref/config.ini' '$a/config.ini'" "config.ini is the first run's (the refused one wrote none)"
	expect "cmp -s '$ref/checkpoint.bin' '$a/checkpoint.bin'" \
		"killed, restarted: checkpoint bit for bit as the unkilled run's"
	expect "cmp -s <(untimed '$ref/diagnostics.csv') <(untimed '$a/diagnostics.csv')" \
		"killed, restarted: diagnostics (non-timing columns) as the unkilled run's"
	expect "cmp -s '$ref/particles.hdf.series' '$a/particles.hdf.series'" "and the snapshot index"
	# a lock held by another program, its file empty: named by the pid the kernel reports
	mkdir -p "$work/held"
	/usr/bin/python3 -c 'import fcntl, sys, time
f = open(sys.argv[1] + "/mpsflow.lock", "w"); fcntl.lockf(f, fcntl.LOCK_EX)
print("locked", flush=True); time.sleep(60)' "$work/held" >"$work/held.out" &
	hpid=$!
	for _ in $(seq 100); do grep -q locked "$work/held.out" && break; sleep 0.1; done
	err=$("$bin" run "$case_file" "${common[@]}" --steps 1 --out "$work/held" 2>&1)
	rc=$?
	expect "[ $rc -eq 2 ] && printf '%s' \"\$err\" | grep -q \"in use by another run (pid $hpid; \"" \
		"a lock held by another process: exit 2 naming its pid ($err)"
	expect "[ \$(ls '$work/held') = mpsflow.lock ]" "nothing written beside it"
	kill $hpid
	wait $hpid 2>/dev/null
	;;
memory|memory_peaks)
	sq=$src/cases/square-re200.ini
	est_of() { # ARGS...: check's estimate and the program's part of it, in bytes
		"$bin" check "$sq" "$@" | sed -n 's/^;   memory estimate \([0-9.]*\) MB at the peak: program \([0-9.]*\),.*/\1e6 \2e6/p'
	}
	peak_of() { # ARGS...: the peak resident set of `mpsflow ARGS` (bytes) and its exit code
		/usr/bin/python3 -c 'import resource, subprocess, sys
r = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024, r)' "$bin" "$@"
	}
	compare() { # D_OVER_DX SOLVER: estimate against the measured peak, within 20 %
		local n=$1 solver=$2 e p
		read -r e p < <(est_of --set geometry.d_over_dx=$n --set solver.ppe_solver=$solver)
		local m rc
		read -r m rc < <(peak_of run "$sq" --set geometry.d_over_dx=$n --set solver.ppe_solver=$solver \
			--steps 3 --set output.snapshot_interval=1e-9 --set means.start=0 \
			--set means.every=1 --quiet --out "$work/peak_${solver}_$n")
		rm -rf "$work/peak_${solver}_$n"
		awk -v n=$n -v s=$solver -v e=$e -v p=$p -v m=$m -v b=$p 'BEGIN{
			printf "   D/dx %3d %-9s estimate %8.1f MB, measured peak %8.1f MB (%+5.1f %%); above the start: %8.1f against %8.1f MB (%+5.1f %%)\n",
				n, s, e/1e6, m/1e6, 100*(e/m-1), (e-p)/1e6, (m-b)/1e6, 100*((e-p)/(m-b)-1)}'
		# the part above the start is judged only where it is at least the program's own size:
		# its baseline is check's starting memory, and a run's own start differs by tens of MB
		# with how much of the shared libraries is resident (measured: 34 against 57 MB above
		# it at D/dx = 10 in a loaded full run, the whole peak still within 9 %)
		expect "[ $rc -eq 0 ] && awk 'BEGIN{r = $e / $m; q = ($e - $p) / ($m - $p); exit !(r > 0.8 && r < 1.2 && ($m - $p < $p || (q > 0.8 && q < 1.2)))}'" \
			"D/dx = $n, $solver: estimate within 20 % of the measured peak (and above the start where that part is at least the program's size)"
	}
	if [ "$name" = memory_peaks ]; then
		for solver in cg_amg cg_ic0 cg_jacobi cholmod; do
			for n in 10 25 50; do compare $n $solver; done
		done
		finish
	fi
	read -r e _ < <(est_of)
	expect "[ -n '$e' ]" "check prints an estimate ($(awk "BEGIN{print $e/1e6}") MB)"
	low=$(awk "BEGIN{printf \"%.0f\", 0.9 * $e}") high=$(awk "BEGIN{printf \"%.0f\", 1.1 * $e}")
	for cmd in check run bench; do
		extra=()
		[ $cmd = run ] && extra=(--out "$work/low" --steps 1)
		[ $cmd = bench ] && extra=(--steps 1 --warmup 0)
		err=$(MPSFLOW_MEMORY_LIMIT=$low "$bin" $cmd "$sq" "${extra[@]}" 2>&1 >/dev/null)
		rc=$?
		expect "[ $rc -eq 5 ]" "$cmd under a limit 10 % below the estimate: exit 5 (got $rc)"
		expect "[ \$(printf '%s\n' \"\$err\" | wc -l) -eq 1 ] && printf '%s' \"\$err\" | grep -q 'square-re200: needs an estimated [0-9.]* MB of memory at D/dx = 25 (195303 particles), more than the [0-9.]* MB available (MPSFLOW_MEMORY_LIMIT=$low): the largest D/dx that fits is [0-9]*;'" \
			"$cmd: one message with the estimate, the limit and the largest D/dx that fits ($err)"
	done
	expect "[ ! -e '$work/low' ]" "run: nothing written"
	# the largest D/dx as check itself names it: each command's estimate counts the memory its
	# own process holds (bench and run hold less than check), so the largest D/dx that fits is
	# a property of the command that says it
	err=$(MPSFLOW_MEMORY_LIMIT=$low "$bin" check "$sq" 2>&1 >/dev/null)
	fit=$(printf '%s' "$err" | sed -n 's/.*the largest D\/dx that fits is \([0-9]*\);.*/\1/p')
	MPSFLOW_MEMORY_LIMIT=$low "$bin" check "$sq" --set geometry.d_over_dx=$fit >/dev/null 2>&1
	rc=$?
	MPSFLOW_MEMORY_LIMIT=$low "$bin" check "$sq" --set geometry.d_over_dx=$((fit + 1)) >/dev/null 2>&1
	expect "[ $rc -eq 0 ] && [ $? -eq 5 ]" "D/dx = $fit passes the same limit, $((fit + 1)) does not"
	MPSFLOW_MEMORY_LIMIT=$high "$bin" run "$sq" --steps 2 --set output.snapshot_interval=0 \
		--quiet --out "$work/high"
	expect "[ $? -eq 0 ]" "run under a limit 10 % above the estimate: exit 0"
	err=$(MPSFLOW_MEMORY_LIMIT=lots "$bin" check "$sq" 2>&1 >/dev/null)
	expect "[ $? -eq 2 ] && printf '%s' \"\$err\" | grep -q '^MPSFLOW_MEMORY_LIMIT=lots: expected bytes'" \
		"a malformed limit: exit 2, named ($err)"
	err=$(MPSFLOW_MEMORY_LIMIT=24G "$bin" check "$sq" --set geometry.d_over_dx=400 2>&1 >/dev/null)
	expect "[ $? -eq 5 ] && printf '%s' \"\$err\" | grep -q 'at D/dx = 400 (48557116 particles), more than the 25.77 GB available (MPSFLOW_MEMORY_LIMIT=24G): the largest D/dx that fits is'" \
		"D/dx = 400 under a 24G limit: exit 5 ($err)"
	avail=$(awk '/^MemAvailable:/ {print $2 * 1024}' /proc/meminfo)
	read -r e400 _ < <(est_of --set geometry.d_over_dx=400 2>/dev/null)
	if [ -z "$e400" ]; then
		err=$("$bin" check "$sq" --set geometry.d_over_dx=400 2>&1 >/dev/null)
		expect "[ $? -eq 5 ] && printf '%s' \"\$err\" | grep -q 'MemAvailable\|cgroup'" \
			"D/dx = 400 on this machine ($(awk "BEGIN{print $avail/1e9}") GB available): exit 5 ($err)"
	fi
	compare 10 cg_amg
	compare 25 cg_amg
	;;
exits)
	# CMD EXIT PATTERN ARGS...: `mpsflow ARGS` exits EXIT, the first stderr line matching
	exits() {
		local cmd=$1 want=$2 pattern=$3
		shift 3
		local err rc
		err=$("$bin" "$@" 2>&1 >/dev/null)
		rc=$?
		local first=${err%%$'\n'*}
		expect "[ $rc -eq $want ] && printf '%s' \"\$first\" | grep -Eq -- \"$pattern\"" \
			"$cmd exit $want (got $rc): $first"
	}
	body=(--set geometry.body=square --set flow.initial=uniform --set flow.ramp_time=0)
	# a run with a body to summarize: config.ini and the means files of 3 steps, then a
	# synthetic forces.csv: Cd 1.5, Cl = 0.5 sin(2 pi 0.16 t U/D), 4000 rows 25 s apart
	# (400 D/U, 64 periods of 62.5 rows)
	"$bin" run "$case_file" "${small[@]}" "${body[@]}" --set means.start=0 --steps 3 \
		--quiet --out "$work/syn"
	awk 'BEGIN{print "step,time_s,cd,cl,cd_pressure,cd_viscous,cl_pressure,cl_viscous,fx_n_per_m,fy_n_per_m"
		for (i = 1; i <= 4000; i++) { t = i * 25; cl = 0.5 * sin(2 * 3.141592653589793 * 0.16 * t * 0.0004 / 0.1)
			printf "%d,%.9g,1.5,%.9g,1.4,0.1,%.9g,0,0.012,%.9g\n", i, t, cl, cl, cl * 0.008 }}' \
		>"$work/syn/forces.csv"
	out=$("$bin" summarize "$work/syn")
	expect "[ $? -eq 0 ] && printf '%s' \"\$out\" | grep -q 'shedding; '" \
		"summarize exit 0 ($(printf '%s' "$out" | tail -n 1 | cut -c1-200))"
	# a sampled sine: Cl rms 0.5/sqrt(2) and St within 1e-3 (the window's whole periods,
	# crossings interpolated between rows 1/62.5 of a period apart)
	st=$(json_val "$work/syn/summary.json" st_zero_crossing) cl=$(json_val "$work/syn/summary.json" cl_rms)
	cd=$(json_val "$work/syn/summary.json" cd_mean)
	expect "awk 'BEGIN{exit !(($st - 0.16)^2 < 1e-6 && ($cl - 0.5/sqrt(2))^2 < 1e-6 && ($cd - 1.5)^2 < 1e-12)}'" \
		"summary.json: St $st, Cl rms $cl, Cd $cd as made (0.16, 0.35355, 1.5)"
	cp -r "$work/syn" "$work/nofor" && rm "$work/nofor/forces.csv"
	exits summarize 1 "^$work/nofor/forces.csv: cannot open: No such file" summarize "$work/nofor"
	cp -r "$work/syn" "$work/ro" && rm "$work/ro/summary.json" && mkdir "$work/ro/summary.json"
	exits summarize 1 "^$work/ro/summary.json.tmp: cannot rename to $work/ro/summary.json: Is a directory" \
		summarize "$work/ro"
	cp -r "$work/syn" "$work/ro2" && rm -f "$work/ro2/lift_spectrum.csv" && mkdir "$work/ro2/lift_spectrum.csv"
	exits summarize 1 "^$work/ro2/lift_spectrum.csv.tmp: cannot rename to $work/ro2/lift_spectrum.csv: Is a directory" \
		summarize "$work/ro2"
	exits summarize 2 "^$work/none/config.ini: cannot open: No such file" summarize "$work/none"
	cp -r "$work/syn" "$work/badrow" && sed -i '100s/,1.5,/,1.5x,/' "$work/badrow/forces.csv"
	exits summarize 2 "^$work/badrow/forces.csv:100: expected 10 comma-separated columns, found 3" \
		summarize "$work/badrow"
	exits summarize 2 "^mpsflow: summarize needs one run folder" summarize
	# check
	out=$("$bin" check "$case_file" "${small[@]}")
	expect "[ $? -eq 0 ] && printf '%s' \"\$out\" | grep -q '^;   memory estimate '" "check exit 0, the report printed"
	exits check 1 "^$work: cannot read: Is a directory" check "$work"
	exits check 2 "^--set:1: key 'time.cfl' = '9': .*allowed" check "$case_file" --set time.cfl=9
	exits check 2 "^$work/missing.ini: cannot open: No such file" check "$work/missing.ini"
	MPSFLOW_MEMORY_LIMIT=1M exits check 5 "^mpsflow: channel-d10: needs an estimated .* more than the 1.0 MB available" \
		check "$case_file"
	# bench
	out=$("$bin" bench "$case_file" "${small[@]}" --steps 1 --warmup 0)
	expect "[ $? -eq 0 ] && printf '%s' \"\$out\" | tail -n 1 | grep -q '^{\"case\": \"channel-d10\"'" \
		"bench exit 0, its JSON line last"
	exits bench 1 "^$work: cannot read: Is a directory" bench "$work"
	exits bench 2 "^mpsflow: --steps needs a positive integer: 0" bench "$case_file" --steps 0
	exits bench 2 "^$work/nothing.bin: cannot open checkpoint: No such file" bench "$case_file" \
		--restart "$work/nothing.bin"
	exits bench 3 "^mpsflow bench: step 2: velocity blow-up at fluid particle id [0-9]+" bench \
		"$case_file" "${small[@]}" --set debug.inject_blowup_step=2 --steps 3 --warmup 0
	MPSFLOW_MEMORY_LIMIT=1M exits bench 5 "^mpsflow: channel-d10: needs an estimated " bench "$case_file"
	# run
	"$bin" run "$case_file" "${small[@]}" --steps 2 --quiet --out "$work/ok" 2>"$work/ok.err"
	expect "[ $? -eq 0 ] && [ ! -s '$work/ok.err' ] && [ \$(json_val '$work/ok/summary.json' exit_code) = 0 ]" \
		"run exit 0, nothing on stderr, summary.json says exit_code 0"
	: >"$work/file"
	exits run 1 "^$work/file/out: cannot create folder: Not a directory" run "$case_file" \
		"${small[@]}" --steps 1 --out "$work/file/out"
	MPSFLOW_FAIL_WRITE=forces.csv:2 exits run 1 "^$work/wf/forces.csv: cannot write: Input/output error" \
		run "$case_file" "${small[@]}" "${body[@]}" --steps 3 --quiet --out "$work/wf"
	exits run 2 "^mpsflow: --steps needs a non-negative integer: x" run "$case_file" --steps x
	exits run 2 "^mpsflow: unknown or incomplete option: --bogus" run "$case_file" --bogus
	exits run 2 "^$work/ok/config.ini:[0-9]+: |^--set:1: key 'geometry.length'" run "$work/ok/config.ini" \
		--set geometry.length=-1 --out "$work/neg"
	exits run 3 "^mpsflow: step 2: velocity blow-up at fluid particle id [0-9]+" run "$case_file" \
		"${small[@]}" --set debug.inject_blowup_step=2 --quiet --out "$work/blow"
	MPSFLOW_MEMORY_LIMIT=1M exits run 5 "^mpsflow: channel-d10: needs an estimated " run \
		"$case_file" --out "$work/big"
	expect "[ ! -e '$work/big' ] && [ ! -e '$work/neg' ] && [ ! -e '$work/file/out' ]" \
		"the refused runs wrote nothing"
	"$bin" run "$case_file" "${small[@]}" --quiet --out "$work/sig" 2>"$work/sig.err" &
	pid=$!
	for _ in $(seq 300); do
		[ "$(cat "$work/sig/diagnostics.csv" 2>/dev/null | wc -l)" -gt 3 ] && break
		sleep 0.1
	done
	kill -TERM $pid
	wait $pid
	rc=$?
	expect "[ $rc -eq 4 ] && grep -Eq '^mpsflow: signal 15: checkpoint written to $work/sig/checkpoint.bin at step [0-9]+$' '$work/sig.err'" \
		"run exit 4 (got $rc): $(head -n 1 "$work/sig.err")"
	# the command line
	exits mpsflow 2 "^mpsflow: missing command" 
	exits mpsflow 2 "^mpsflow: unknown command: frobnicate" frobnicate
	"$bin" --help | grep -q '^exit codes: 0 ok'
	expect "[ $? -eq 0 ]" "--help: exit 0, the exit codes listed"
	"$bin" --version | grep -q '^mpsflow [0-9a-f]'
	expect "[ $? -eq 0 ]" "--version: exit 0"
	;;
kill)
	kr=(run "$case_file" "${small[@]}" --set flow.initial=uniform --set flow.ramp_time=0
	    --set geometry.body=square --set shedding.kick_time=62.5 --set time.t_end=100
	    --set output.snapshot_interval=2.5 --set output.checkpoint_interval=12.5 --quiet)
	ref=$work/ref
	"$bin" "${kr[@]}" --out "$ref"
	expect "[ $? -eq 0 ]" "the unkilled run: exit 0"
	same_as_ref() { # DIR: the end of a run as the unkilled one's, bit for bit
		cmp -s "$ref/forces.csv" "$1/forces.csv" && cmp -s "$ref/checkpoint.bin" "$1/checkpoint.bin" &&
			cmp -s <(untimed "$ref/diagnostics.csv") <(untimed "$1/diagnostics.csv") &&
			cmp -s "$ref/means.hdf" "$1/means.hdf" &&
			cmp -s "$ref/particles.hdf.series" "$1/particles.hdf.series"
	}
	# DIR: the arguments that go on from DIR's checkpoint, or from the start without one
	# (the binary is started by the caller itself, so that $! is its pid)
	go_on() {
		if [ -s "$1/checkpoint.bin" ]; then
			go=("${kr[@]}" --restart "$1/checkpoint.bin")
		else
			go=("${kr[@]}" --out "$1")
		fi
	}
	RANDOM=${MPSFLOW_KILL_SEED:-2024}
	d=$work/k kills=0 finished=0 compared=0 bad_checks=0 bad_ends=0
	while [ $kills -lt 50 ]; do
		delay=$(awk -v r=$RANDOM 'BEGIN{printf "%.3f", 0.05 + 1.5 * r / 32768}')
		go_on "$d"
		"$bin" "${go[@]}" 2>>"$work/kill.err" &
		pid=$!
		sleep "$delay"
		kill -KILL $pid 2>/dev/null
		wait $pid
		rc=$?
		if [ $rc -ne 137 ]; then # it ended first
			same_as_ref "$d" || { bad_ends=$((bad_ends + 1)); echo "   finished run (exit $rc) differs"; }
			finished=$((finished + 1))
			rm -rf "$d"
			continue
		fi
		kills=$((kills + 1))
		echo "   kill $kills after $delay s:"
		/usr/bin/python3 "$src/tests/check_killed.py" "$d" "$ref" || bad_checks=$((bad_checks + 1))
		rm -rf "$work/c"
		[ -d "$d" ] && cp -r "$d" "$work/c"
		go_on "$work/c"
		if "$bin" "${go[@]}" 2>>"$work/kill.err" && same_as_ref "$work/c"; then
			compared=$((compared + 1))
		else
			bad_ends=$((bad_ends + 1))
			echo "   its restart does not end as the unkilled run"
		fi
	done
	expect "[ $bad_checks -eq 0 ]" "50 kills: every file under a final name complete and as the unkilled run's ($bad_checks kills with a problem)"
	expect "[ $bad_ends -eq 0 ] && [ $compared -eq 50 ]" \
		"each killed folder restarted to the end as the unkilled run, bit for bit ($compared of 50; $finished runs ended before their kill, also as it)"
	expect "[ ! -e '$d/mpsflow.lock' ] || ! kill -0 \$(sed -n 's/^pid \([0-9]*\) .*/\1/p' '$d/mpsflow.lock') 2>/dev/null" \
		"the last lock file names no live process"
	;;
write_fail|full_disk)
	# the square in the small channel, 40 steps of dt = 2.5 s: snapshots and checkpoints at
	# steps 0 (snapshot only), 10, 20, 30, 40; means sampled from step 20
	wf_of() { # SNAPSHOT_INTERVAL
		wf=(run "$case_file" "${small[@]}" --set flow.initial=uniform --set flow.ramp_time=0
		    --set geometry.body=square --set shedding.kick_time=62.5 --set time.t_end=100
		    --set output.snapshot_interval=$1 --set output.checkpoint_interval=25 --quiet)
	}
	wf_of 25
	ref=$work/ref
	"$bin" "${wf[@]}" --out "$ref"
	expect "[ $? -eq 0 ] && [ \$(json_val '$ref/summary.json' steps) = 40 ]" \
		"undisturbed run: 40 steps, exit 0"
	# what a failed run left: every row and snapshot as the undisturbed run's, no temporary
	# file, and (after its restart) the same end
	intact() { # DIR LABEL [rows]: with rows, only the first rows of the series are compared
		local d=$1 label=$2 rows=${3:-}
		local f=$d/forces.csv g=$d/diagnostics.csv
		expect "! find '$d' -name '*.tmp' | grep -q ." "$label: no temporary file left"
		[ -n "$rows" ] && { head -n $((rows + 1)) "$f" >"$d.f"; head -n $((rows + 1)) "$g" >"$d.g"; f=$d.f g=$d.g; }
		local nf ng
		nf=$(wc -l <"$f") ng=$(wc -l <"$g")
		[ -n "$rows" ] && expect "[ $nf -eq $((rows + 1)) ] && [ $ng -eq $((rows + 1)) ]" \
			"$label: every row up to the checkpoint's step $rows is there"
		expect "[ $nf -gt 1 ] && cmp -s '$f' <(head -n $nf '$ref/forces.csv')" \
			"$label: forces.csv rows as the undisturbed run's ($((nf - 1)) rows)"
		expect "cmp -s <(untimed '$g') <(untimed '$ref/diagnostics.csv' | head -n $ng)" \
			"$label: diagnostics.csv rows as the undisturbed run's ($((ng - 1)) rows)"
		# HDF5 stores each object's modification time (seconds) in the file: two runs of the
		# same binary differ in about 15 bytes of a snapshot; anything else is a difference
		[ -d "$ref/snapshots" ] || return 0
		local snaps=0 s
		for s in "$d"/snapshots/*.hdf; do
			if [ "$(stat -c %s "$s")" != "$(stat -c %s "$ref/snapshots/${s##*/}")" ] ||
				[ "$(cmp -l "$s" "$ref/snapshots/${s##*/}" | wc -l)" -gt 64 ]; then
				snaps=-1000
			fi
			snaps=$((snaps + 1))
		done
		expect "[ $snaps -gt 0 ]" \
			"$label: each snapshot written as the undisturbed run's but for HDF5's times ($snaps)"
	}
	same_end() { # DIR LABEL
		local d=$1 label=$2
		expect "cmp -s '$ref/forces.csv' '$d/forces.csv'" "$label: forces.csv bit for bit"
		expect "cmp -s '$ref/checkpoint.bin' '$d/checkpoint.bin'" "$label: checkpoint bit for bit"
		expect "cmp -s <(untimed '$ref/diagnostics.csv') <(untimed '$d/diagnostics.csv')" \
			"$label: diagnostics (non-timing columns) bit for bit"
		expect "cmp -s '$ref/means.hdf' '$d/means.hdf' && { [ ! -e '$ref/particles.hdf.series' ] || cmp -s '$ref/particles.hdf.series' '$d/particles.hdf.series'; }" \
			"$label: means.hdf and the snapshot index bit for bit"
	}
	restart() { # DIR LABEL CHECKPOINT_STEP
		"$bin" "${wf[@]}" --restart "$1/checkpoint.bin" 2>"$1.restart.err"
		expect "[ $? -eq 0 ] && [ \$(json_val '$1/summary.json' steps_this_run) = $((40 - $3)) ]" \
			"$2: restart from the checkpoint of step $3 exits 0 after $((40 - $3)) steps"
		same_end "$1" "$2 + restart"
	}
	if [ "$name" = write_fail ]; then
		# site (MPSFLOW_FAIL_WRITE), the file the message names, the last checkpoint's step
		while read -r spec file ckpt; do
			d=$work/fail_${spec%%[:/]*}
			MPSFLOW_FAIL_WRITE=$spec "$bin" "${wf[@]}" --out "$d" 2>"$d.err"
			rc=$?
			expect "[ $rc -eq 1 ]" "$spec: exit 1 (got $rc)"
			expect "grep -q '^$d/$file: cannot write: Input/output error' '$d.err'" \
				"$spec: the message names $file and the reason ($(head -c 160 "$d.err"))"
			[ "$file" = summary.json ] ||
				expect "[ \$(json_val '$d/summary.json' exit_code) = 1 ]" "$spec: summary: exit_code 1"
			intact "$d" "$spec"
			restart "$d" "$spec" "$ckpt"
		done <<-EOF
		diagnostics.csv:25 diagnostics.csv 20
		forces.csv:25 forces.csv 20
		snapshots:3 snapshots/s_00000020.hdf 10
		particles.hdf.series:3 particles.hdf.series 10
		checkpoint.bin:2 checkpoint.bin 10
		means.hdf:2 means.hdf 20
		surface_pressure.csv:2 surface_pressure.csv 20
		centreline.csv:2 centreline.csv 20
		summary.json summary.json 40
		EOF
		# config.ini, the first file a run writes: nothing to restart from, and a new run
		# into the folder goes through to the undisturbed end
		d=$work/fail_config
		MPSFLOW_FAIL_WRITE=config.ini "$bin" "${wf[@]}" --out "$d" 2>"$d.err"
		rc=$?
		expect "[ $rc -eq 1 ] && grep -q '^$d/config.ini: cannot write: Input/output error' '$d.err'" \
			"config.ini: exit 1 (got $rc), the message names it ($(head -c 160 "$d.err"))"
		expect "[ -z \"\$(ls -A '$d')\" ]" "config.ini: nothing left in the folder ($(ls -A "$d" | tr '\n' ' '))"
		"$bin" "${wf[@]}" --out "$d" 2>/dev/null
		expect "[ $? -eq 0 ]" "config.ini: a new run into the folder exits 0"
		same_end "$d" "config.ini + a new run"
		MPSFLOW_FAIL_WRITE=forces.csv:x "$bin" "${wf[@]}" --out "$work/badspec" 2>"$work/badspec.err"
		expect "[ $? -eq 2 ] && grep -q 'MPSFLOW_FAIL_WRITE=forces.csv:x' '$work/badspec.err'" \
			"a malformed MPSFLOW_FAIL_WRITE: exit 2, named"
	else
		disk=$work/disk
		mkdir -p "$disk"
		if ! mount -t tmpfs -o size=1m tmpfs "$disk" 2>"$work/mount.err"; then
			echo "SKIP full disk: cannot mount a tmpfs ($(cat "$work/mount.err"))"
			finish
		fi
		umount "$disk"
		trap 'umount "$disk" 2>/dev/null; rm -rf "$work"' EXIT
		# LABEL SIZE PATTERN: the run into a tmpfs of SIZE must stop naming a file that
		# matches PATTERN; its last checkpoint, copied off, restarts to the undisturbed end
		full() {
			local label=$1 size=$2 pattern=$3 d=$disk/run c=$work/copy_$1
			mount -t tmpfs -o size="$size" tmpfs "$disk"
			"$bin" "${wf[@]}" --out "$d" 2>"$work/$label.err"
			local rc=$?
			expect "[ $rc -eq 1 ]" "$label: exit 1 (got $rc)"
			expect "grep -Eq '^$d/$pattern: .*No space left on device' '$work/$label.err'" \
				"$label: the message names the file and the reason ($(head -c 200 "$work/$label.err"))"
			cp -r "$d" "$c"
			umount "$disk"
			# the rows up to the last checkpoint must all be there; one after it may be cut
			"$bin" "${wf[@]}" --restart "$c/checkpoint.bin" --steps 0 --out "$c.peek" 2>/dev/null
			local ckpt
			ckpt=$(json_val "$c.peek/summary.json" steps)
			expect "[ -n '$ckpt' ] && [ '$ckpt' -gt 0 ]" "$label: a checkpoint was kept (step $ckpt)"
			intact "$c" "$label" "$ckpt"
			restart "$c" "$label" "$ckpt"
		}
		# a snapshot meets the full disk: 2.6 MB hold the snapshots of steps 0 and 10, the
		# checkpoint and the means of step 10, not the snapshot of step 20
		full full_disk_snapshot 2600k 'snapshots/s_[0-9]*[.]hdf'
		# diagnostics.csv or forces.csv meets it: without snapshots, a disk of exactly the
		# pages the files take after the checkpoint of step 10 (measured by a 10-step run):
		# the next page a series needs (at the flush before the checkpoint of step 20) is
		# refused, a checkpoint needs more and is not reached
		wf_of 0
		ref=$work/ref_nosnap
		"$bin" "${wf[@]}" --out "$ref"
		expect "[ $? -eq 0 ]" "undisturbed run without snapshots: exit 0"
		"$bin" "${wf[@]}" --steps 10 --out "$work/ten"
		# (and one page for the lock file, there while the run lives)
		pages=$(find "$work/ten" -type f ! -name summary.json -printf '%s\n' |
			awk '{p += int(($1 + 4095) / 4096)} END {print p + 1}')
		full full_disk_series $((pages * 4))k '(diagnostics|forces)[.]csv'
		# the checkpoint meets it: 16 pages more than that hold the series' rows to step 20,
		# not a second checkpoint beside the first (checkpoint.bin.tmp, 150 pages)
		full full_disk_checkpoint $((pages * 4 + 64))k 'checkpoint[.]bin[.]tmp'
		# the very first write (the folder's lock file) on a disk already full: exit 1
		# naming it, nothing else written
		mount -t tmpfs -o size=4k tmpfs "$disk"
		head -c 4096 /dev/zero >"$disk/filler" 2>/dev/null
		"$bin" "${wf[@]}" --out "$disk/run" 2>"$work/first.err"
		rc=$?
		expect "[ $rc -eq 1 ] && grep -q '^$disk/run/mpsflow.lock: cannot write: No space left on device' '$work/first.err'" \
			"a full disk at the first write: exit 1 (got $rc) naming the lock file ($(head -c 160 "$work/first.err"))"
		expect "[ ! -e '$disk/run' ]" "and nothing left behind"
		umount "$disk"
	fi
	;;
*)
	echo "unknown test $name"
	exit 2
	;;
esac
finish
