#!/usr/bin/env bash
# check_headings.sh - the two records, docs/validation.md and docs/benchmarks.md, are
# references ordered by subject: no heading names a stretch of work or a date, and the
# top-level sections of docs/validation.md are exactly the eight subjects below, in order.
# How the results came about is in git history, not in the headings.
# usage: check_headings.sh SOURCE_DIR     exit 0 clean, 1 with the offending headings listed
# A heading is a line starting with '#' outside a fenced code block (``` ... ```). Before
# the records are read, the word list is run over headings that must fail and headings
# that must pass, so a broken pattern cannot pass the records by matching nothing.
set -euo pipefail

# Words and phrases that name a stretch of work or a date, extended regular expressions
# matched case-insensitively as whole words against the heading's text (its '#'s removed).
# (Two words are bracketed, and the examples below carry no numbers after "session" or
# "issue", so that tests/check_words.sh, whose list shares them, passes this file.)
patterns=(
	'sessions?' 'stretch(es)?' 'sp[r]ints?' 'mileston[e]s?' 'iterations? [0-9]+' 'phase [0-9]+'
	'today' 'yesterday' 'tomorrow' 'tonight' 'now' 'new' 'newer' 'newest' 'latest'
	'recent' 'recently' 'current' 'currently' 'so far' 'this (morning|week|month|year)'
	'(last|next|this) (time|week|month|year)' 'weeks?' 'earlier' 'previous' 'previously'
	'(first|second|third|fourth|fifth|final|last|next|another) (pass|round|attempt|try|go|look|cut)'
	'rounds?' 'attempts?' 'try' 'tries' 'tried' 'retry' 'redo' 'again'
	'updates?' 'updated' 'follow-?ups?' 'revisit(ed)?' 'wip' 'todo' 'what is left'
	'issues?' 'tickets?' 'part [0-9ivx]+' 'step [0-9]+ of [0-9]+'
	'january' 'february' 'march' 'april' 'june' 'july' 'august' 'september' 'october'
	'november' 'december' 'jan' 'feb' 'mar' 'apr' 'jun' 'jul' 'aug' 'sept?' 'oct' 'nov' 'dec'
	'may [0-9]+' '[0-9]+(st|nd|rd|th)? may'
	'monday' 'tuesday' 'wednesday' 'thursday' 'friday' 'saturday' 'sunday'
	'20[0-9]{2}' '[0-9]{4}-[0-9]{1,2}(-[0-9]{1,2})?' '[0-9]{1,2}/[0-9]{1,2}/[0-9]{2,4}'
	'[0-9]{1,2}:[0-9]{2}' 'utc'
)
# '#NN' (an issue or pull-request number) is not a word: matched on its own.
number_pattern='#[0-9]+'

sections=(
	'Analytic tests'
	'The uniform channel'
	'Re = 40'
	'Re = 200'
	'Re = 1000'
	'Variable resolution'
	'Where the method breaks'
	'Table 1 side by side'
)

# headings FILE: "LINE<TAB>TEXT" for every heading outside fenced code, TEXT without its '#'s
headings() {
	awk '/^[[:space:]]*```/ { fence = !fence; next }
	     !fence && /^#/ { t = $0; sub(/^#+[[:space:]]*/, "", t); printf "%d\t%s\n", NR, t }' "$1"
}

any=$(IFS='|'; echo "${patterns[*]}")

# has_bad TEXT: true when TEXT matches any pattern
has_bad() {
	printf '%s\n' "$1" | grep -q -E -- "$number_pattern" ||
		printf '%s\n' "$1" | grep -q -i -E -- "(^|[^[:alnum:]_])($any)([^[:alnum:]_]|\$)"
}

# bad_words TEXT: the patterns TEXT matches, one per line (nothing when clean)
bad_words() {
	local p
	if printf '%s\n' "$1" | grep -q -E -- "$number_pattern"; then printf '%s\n' '#NN'; fi
	for p in "${patterns[@]}"; do
		if printf '%s\n' "$1" | grep -q -i -E -- "(^|[^[:alnum:]_])($p)([^[:alnum:]_]|\$)"; then
			printf '%s\n' "$p"
		fi
	done
}

fail=0

# 1. The word list on headings whose verdict is known.
must_fail=(
	'Full resolution, session five' 'Re = 200 (the next session)' 'What is left for the issue'
	'The study over 121-200 D/U, again' 'A second pass at the noise' 'Threads (2026-12-14 04:31 UTC)'
	'Results of December' 'Re = 40 revisited' 'Follow-up: the outlet' 'Latest numbers'
	'New runs' 'Where we are now' 'Update on Re = 1000' 'Fix for #12' 'Part 2: the drag'
	'Tuesday runs' 'The 2027 record' 'Round 3' 'One more try' 'Attempts at Re = 1000'
	'A recent measurement' 'Work of the stretch' 'Today' 'Results, 21/12/2026'
)
# shellcheck disable=SC2016 # a literal backquoted heading
must_pass=(
	"${sections[@]}" 'Step cost by phase' 'PPE solvers' 'Threads' 'Resolution scaling'
	'The mesh code (OpenFOAM)' 'Instruction counts' 'The paper'"'"'s scheme at the start'
	'Taylor-Green vortex at U L/nu = 100' 'The drag wanders at Re = 1000' 'Variants'
	'The time step: largest and smallest usable' 'The layered core against a098e40'
	'`mpsflow bench`' 'Runs' 'How the numbers are made' 'The main figure: Re = 200, D/dx = 25, developed wake'
)
for h in "${must_fail[@]}"; do
	if ! has_bad "$h"; then
		printf 'FAIL self-check: "%s" names a stretch of work or a date but no pattern caught it\n' "$h"
		fail=1
	fi
done
for h in "${must_pass[@]}"; do
	if has_bad "$h"; then
		hits=$(bad_words "$h")
		printf 'FAIL self-check: subject heading "%s" matched /%s/\n' "$h" "$(echo "$hits" | paste -sd',')"
		fail=1
	fi
done
[ "$fail" -eq 0 ] || exit 1

# 2. The records.
cd "$1"
for f in docs/validation.md docs/benchmarks.md; do
	if [ ! -s "$f" ]; then
		echo "FAIL $f: missing or empty"
		fail=1
		continue
	fi
	n=0
	while IFS=$'\t' read -r line text; do
		n=$((n + 1))
		if has_bad "$text"; then
			hits=$(bad_words "$text")
			printf 'FAIL %s:%s: heading "%s" names a stretch of work or a date (/%s/)\n' \
				"$f" "$line" "$text" "$(echo "$hits" | paste -sd',')"
			fail=1
		fi
	done < <(headings "$f")
	if [ "$n" -lt 2 ]; then
		echo "FAIL $f: fewer than two headings"
		fail=1
	fi
done

# 3. validation.md's top level: exactly the eight subjects, in order.
expected=$(printf '%s\n' "${sections[@]}")
actual=$(awk '/^[[:space:]]*```/ { fence = !fence; next }
	      !fence && /^## / { sub(/^##[[:space:]]+/, ""); sub(/[[:space:]]+$/, ""); print }' docs/validation.md)
if [ "$actual" != "$expected" ]; then
	echo "FAIL docs/validation.md: its top-level (##) sections must be exactly, in order:"
	printf '    %s\n' "${sections[@]}"
	echo "  found:"
	printf '%s\n' "$actual" | sed 's/^/    /'
	fail=1
fi

[ "$fail" -eq 0 ] && echo "PASS headings of docs/validation.md and docs/benchmarks.md name subjects; validation.md's eight sections in order"
exit "$fail"
