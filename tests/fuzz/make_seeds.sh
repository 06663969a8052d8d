#!/usr/bin/env bash
# make_seeds.sh - the fuzz targets' seeds from real outputs, into tests/fuzz/corpus/TARGET/.
# usage: tests/fuzz/make_seeds.sh MPSFLOW     (run from anywhere; rewrites the seeds)
#   checkpoint   checkpoints of fuzz_checkpoint.c's case (the square in a 10 D x 6 D channel
#                at D/dx = 2, means on a D-spaced grid from t = 0) at steps 0 and 6, with the
#                snapshot list of steps 0 and 4 (one every 4 steps)
#   forces       that run's forces.csv; the same with rows 5 and 6 appended again (as a
#                restart from step 4 would leave them; the reader keeps the later ones); and
#                the file with its last row cut short
#   centreline, surface   that run's centreline.csv and surface_pressure.csv
#   checkpoint/v1-step6.ckpt is kept by hand, not rewritten: step 6 as version 1 wrote it
#                (before the particles' spacing joined the checkpoint), for the reader's v1 path
# The case seeds are cases/*.ini themselves (the tests pass cases/ as a second corpus) and
# the hand-written files in corpus/case (overrides after a NUL byte, [catalyst.NAME]).
set -euo pipefail
bin=$(realpath "$1")
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sed -n '/^static const char case_text\[\] =/,/;$/p' "$here/fuzz_checkpoint.c" |
	sed -n 's/^[^"]*"\(.*\)"[;]*$/\1/p' | sed 's/\\n/\n/g' >"$work/ck.ini"
set_=(--set output.snapshot_interval=50 --quiet)
"$bin" run "$work/ck.ini" "${set_[@]}" --steps 0 --out "$work/s0"
"$bin" run "$work/ck.ini" "${set_[@]}" --steps 6 --out "$work/s6"
mkdir -p "$here/corpus/"{checkpoint,forces,centreline,surface}
cp "$work/s0/checkpoint.bin" "$here/corpus/checkpoint/step0.ckpt"
cp "$work/s6/checkpoint.bin" "$here/corpus/checkpoint/step6.ckpt"
cp "$work/s6/forces.csv" "$here/corpus/forces/run.csv"
{ cat "$work/s6/forces.csv"; sed -n '6,7p' "$work/s6/forces.csv"; } >"$here/corpus/forces/restarted.csv"
head -c -20 "$work/s6/forces.csv" >"$here/corpus/forces/cut.csv"
cp "$work/s6/centreline.csv" "$here/corpus/centreline/run.csv"
cp "$work/s6/surface_pressure.csv" "$here/corpus/surface/run.csv"
ls -l "$here"/corpus/*/

# The dictionaries: case.dict from the key table (sections, keys, "section.key=" for the
# overrides, and the words of the word-valued keys); checkpoint.dict, forces.dict and
# wake.dict are written by hand.
{
	echo '# case files: sections, keys and words of `mpsflow check --keys` (make_seeds.sh)'
	printf '"[%s]"\n' case geometry flow time shedding means mps solver limits output debug catalyst
	printf '"%s"\n' "=" ";" "\\x00" "\\x0a" "[catalyst." "script" "interval"
	"$bin" check --keys | awk 'NR > 1 {print $1}' | while read -r k; do
		printf '"%s"\n"%s="\n' "${k#*.}" "$k"
	done
	"$bin" check --keys | awk -F'  +' 'NR > 1 && $2 == "word" {print $5}' | tr '|' '\n' |
		sed 's/^ *//; s/ *$//' | grep -E '^[a-z_0-9]+$' | sort -u | sed 's/.*/"&"/'
} | awk '!seen[$0]++' >"$here/case.dict"
wc -l "$here"/*.dict
