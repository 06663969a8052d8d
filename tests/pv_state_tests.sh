#!/usr/bin/env bash
# pv_state_tests.sh - the ParaView state files (pipelines/state_*.py) and the render entry
# point (pipelines/render.py) on a short coarse run, in pvbatch and in the GUI under Xvfb.
# usage: pv_state_tests.sh NAME MPSFLOW SOURCE_DIR WORK_DIR
#   run     the run the others use: cases/square-re40-d10.ini to 3 D/U (300 steps), a
#           snapshot every 0.5 D/U, time means over 2-3 D/U (means.start = 500 s);
#           WORK_DIR/run
#   states  pvbatch loads each state as the GUI's Load State does and renders it; the
#           coloured arrays, legend, axes and image, then the data shown against the run's
#           files (tests/pv_check_states.py render, then compare)
#   gui     the GUI loads each state: `MPSFLOW_RUN=RUN paraview --dr --disable-xdisplay-test
#           --state=STATE --test-script=tests/pv_gui_exit.py --exit` under xvfb-run exits 0,
#           prints the
#           state's line (run, array, time) and no error (no "ERR|" line, no traceback);
#           without a run folder the same command shows the state's error (so the check
#           sees errors)
#   render  pipelines/render.py: a cropped vorticity image at a chosen time with its CSV;
#           bad input (no run folder, unknown state, a run without means.hdf, bad crop)
#           gives exit 2 and one message naming the file or option
set -u
name=$1 bin=$2 src=$3 work=$4
fails=0 passes=0
ok() { passes=$((passes + 1)); echo "PASS $*"; }
bad() { fails=$((fails + 1)); echo "FAIL $*"; }
expect() { if eval "$1"; then ok "$2"; else bad "$2"; fi; }
finish() { echo "$passes passed, $fails failed"; [ "$fails" -eq 0 ]; exit $?; }
. "$src/tests/xrun.sh"
# ParaView's X display test (an extra open and close of the display at start) is skipped
# (--disable-xdisplay-test), and xrun's server does not reset between connections
# (-noreset): either gap made pvbatch abort under load (docs/paraview.md)
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}
mkdir -p "$work"
run=$work/run
pl=$src/pipelines
needs_run() { [ -f "$run/means.hdf" ] || { bad "needs the run of pv_state_run in $run"; finish; }; }

case $name in
run)
	rm -rf "$run"
	"$bin" run "$src/cases/square-re40-d10.ini" --set time.cfl=0.1 --set time.t_end=750 \
		--set output.snapshot_interval=125 --set means.start=500 --out "$run" --quiet \
		2>"$work/run.log"
	expect "[ $? -eq 0 ]" "the coarse run (3 D/U) exits 0"
	expect "[ -f '$run/particles.hdf.series' ] && [ -f '$run/means.hdf' ]" \
		"snapshots and time means written"
	;;
states)
	needs_run
	out=$work/states
	rm -rf "$out"
	xrun /usr/bin/pvbatch --disable-xdisplay-test "$src/tests/pv_check_states.py" render "$src" "$run" "$out" \
		2>"$work/states.log"
	expect "[ $? -eq 0 ]" "pvbatch: every state loads and renders as checked"
	expect "! grep -q 'ERR|' '$work/states.log'" "pvbatch: no error logged"
	/usr/bin/python3 "$src/tests/pv_check_states.py" compare "$src" "$run" "$out"
	expect "[ $? -eq 0 ]" "the data shown agree with the run's files"
	;;
gui)
	needs_run
	out=$work/gui
	rm -rf "$out" && mkdir -p "$out"
	declare -A arrays=([particles]=speed_over_u [vorticity]=omega_d_over_u
		[streamlines]=speed_over_u [pressure]=cp_mean)
	for s in particles vorticity streamlines pressure; do
		MPSFLOW_RUN=$run xrun timeout 120 paraview --dr --disable-xdisplay-test --state="$pl/state_$s.py" \
			--test-script="$src/tests/pv_gui_exit.py" --exit >"$out/$s.out" 2>"$out/$s.log"
		rc=$?
		expect "[ $rc -eq 0 ] && grep -q '^state_$s: run $run (from MPSFLOW_RUN): ${arrays[$s]}' '$out/$s.out'" \
			"GUI: state_$s.py loaded (exit $rc; $(grep "^state_" "$out/$s.out"))"
		expect "! grep -q 'ERR|\|Traceback' '$out/$s.log'" "GUI: state_$s.py: no error logged"
	done
	env -u MPSFLOW_RUN bash -c ". '$src/tests/xrun.sh'; xrun timeout 120 paraview --dr \
		--disable-xdisplay-test --state='$pl/state_vorticity.py' --test-script='$src/tests/pv_gui_exit.py' --exit" \
		>"$out/none.out" 2>"$out/none.log"
	expect "grep -q 'ERR|' '$out/none.log' && grep -q 'no run folder: open a file of the run first' '$out/none.log'" \
		"GUI without a run folder: the state's error is logged (the check sees errors)"
	;;
render)
	needs_run
	out=$work/render
	rm -rf "$out" && mkdir -p "$out"
	xrun /usr/bin/pvbatch --disable-xdisplay-test "$pl/render.py" "$run" --state vorticity --time 400 \
		--crop 6 9 4.5 7.5 --size 600 400 --out "$out/v.png" --csv "$out/v.csv" \
		>"$out/v.out" 2>"$out/v.log"
	expect "[ $? -eq 0 ]" "render.py vorticity --time 400 --crop 6 9 4.5 7.5: exit 0"
	expect "grep -q 'state vorticity, omega_d_over_u, t = 375 s (1.5 D/U)' '$out/v.out'" \
		"the snapshot nearest to 400 s is shown: $(cat "$out/v.out")"
	/usr/bin/python3 - "$out" <<-'PY'
	import csv, sys
	import numpy as np
	from vtkmodules.vtkIOImage import vtkPNGReader
	from vtkmodules.util.numpy_support import vtk_to_numpy
	out = sys.argv[1]
	r = vtkPNGReader(); r.SetFileName(out + '/v.png'); r.Update()
	w, h, _ = r.GetOutput().GetDimensions()
	img = vtk_to_numpy(r.GetOutput().GetPointData().GetScalars()).reshape(h, w, -1)[:, :, :3].astype(int)
	content = (np.abs(img - 255).max(axis=2) > 8).mean()
	rows = list(csv.DictReader(open(out + '/v.csv')))
	x = np.array([float(r['position:0']) for r in rows]); y = np.array([float(r['position:1']) for r in rows])
	# the crop in x/D, y/D (D = 0.1 m): x in [0.6, 0.9] m, y in [0.45, 0.75] m, grid spacing dx
	ok = ((w, h) == (600, 400) and content > 0.3 and 'omega_d_over_u' in rows[0] and
	      abs(x.min() - 0.6) < 0.011 and abs(x.max() - 0.9) < 0.011 and
	      abs(y.min() - 0.45) < 0.011 and abs(y.max() - 0.75) < 0.011)
	print('%s image %dx%d, %.0f %% content; CSV of %d points over x [%g, %g], y [%g, %g] m with %s'
	      % ('PASS' if ok else 'FAIL', w, h, 100 * content, len(rows), x.min(), x.max(),
	         y.min(), y.max(), ', '.join(k for k in rows[0] if ':' not in k)))
	sys.exit(0 if ok else 1)
	PY
	expect "[ $? -eq 0 ]" "the image has the size asked and content; the CSV covers the crop"
	# bad input: exit 2, one message naming what is wrong
	r() { xrun /usr/bin/pvbatch --disable-xdisplay-test "$pl/render.py" "$@" >"$out/bad.out" 2>"$out/bad.log"; }
	r "$work/nowhere" --state vorticity --out "$out/x.png"
	expect "[ $? -eq 2 ] && grep -q \"$work/nowhere/config.ini: cannot read\" '$out/bad.log'" \
		"no run folder: exit 2, names config.ini"
	r "$run" --state vortex --out "$out/x.png"
	expect "[ $? -eq 2 ] && grep -q \"argument --state: invalid choice: 'vortex'\" '$out/bad.log'" \
		"unknown state: exit 2, names the choices"
	mkdir -p "$out/nomeans" && cp "$run/config.ini" "$out/nomeans/"
	r "$out/nomeans" --state pressure --out "$out/x.png"
	expect "[ $? -eq 2 ] && grep -q \"$out/nomeans/means.hdf: no such file\" '$out/bad.log'" \
		"a run without means.hdf: exit 2, names the file"
	r "$run" --state vorticity --crop 9 6 4 8 --out "$out/x.png"
	expect "[ $? -eq 2 ] && grep -q 'want X0 < X1 and Y0 < Y1' '$out/bad.log'" \
		"a crop with X0 > X1: exit 2"
	expect "[ ! -e '$out/x.png' ]" "no image written on bad input"
	;;
*)
	echo "pv_state_tests.sh: unknown test '$name'" >&2
	exit 2
	;;
esac
finish
