# xrun.sh - `xrun COMMAND...`: COMMAND under a fresh Xvfb of its own, for the tests that
# render (Catalyst images, ParaView state files, the GUI). Sourced by catalyst_tests.sh and
# pv_state_tests.sh.
# -noreset: an X server resets when its last client disconnects, and drops the connections
# that arrive while it resets. ParaView opens and closes the display (its display test, GLX
# set-up) before the render window opens it again; under load that second connection landed
# in the reset and was hung up at once (strace: connect succeeds, the set-up request gets
# POLLHUP), and the process aborted: "bad X server connection", exit 134. Measured on this
# 2-core machine with a Catalyst run under two busy loops: 2 aborts in 15 starts without
# -noreset, none in 20 with it; three servers side by side: 9 in 30, none in 30.
# The server is started here rather than by xvfb-run: `Xvfb -displayfd` picks a free display
# itself and names it only once it accepts connections, and xrun stops it when COMMAND ends,
# whatever its exit (no server outlives a test). An abort is still retried up to three times.
# ctest runs these tests one at a time (RESOURCE_LOCK xvfb).
xrun() {
	local try log num xpid rc=1 i
	for try in 1 2 3; do
		log=$(mktemp)
		num=$(mktemp)
		Xvfb -displayfd 3 -noreset -screen 0 1280x1024x24 -nolisten tcp 3>"$num" 2>/dev/null &
		xpid=$!
		for i in $(seq 1 300); do # the number appears when the server is ready (30 s at most)
			[ -s "$num" ] && break
			kill -0 "$xpid" 2>/dev/null || break
			sleep 0.1
		done
		if ! [ -s "$num" ]; then
			echo "xrun: Xvfb did not start (try $try of 3)" >&2
			kill "$xpid" 2>/dev/null
			wait "$xpid" 2>/dev/null
			rm -f "$log" "$num"
			sleep 2
			continue
		fi
		DISPLAY=":$(head -n 1 "$num")" XAUTHORITY=/dev/null "$@" 2>"$log"
		rc=$?
		kill "$xpid" 2>/dev/null
		wait "$xpid" 2>/dev/null
		rm -f "$num"
		# an abort (SIGABRT: 134) with VTK's message, not a command that merely prints it
		if [ $rc -eq 134 ] && grep -q "bad X server connection. DISPLAY=" "$log"; then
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
