#!/usr/bin/env bash
# check_words.sh - tracked code, scripts and docs describe what the code is and does: they
# carry no work-order number, no name of a stretch of work and no citation of a note kept
# outside the repository (how the code came about is in git history). The two records
# (docs/validation.md, docs/benchmarks.md) and committed results are exempt.
# usage: check_words.sh SOURCE_DIR     exit 0 clean, 1 with the offending lines listed
set -euo pipefail
cd "$1"
# Patterns, extended regular expressions, case-insensitive. Each names a kind of history:
patterns=(
	'\bissue[- ]?#?[0-9]+'              # work-order numbers: "issue 4", "issue-4"
	"\bissue'?s [0-9]"                  # "issue 6's", "issues 3"
	'\bthe [a-z-]+ issue\b'             # "the full-resolution issue"
	'\bsessions? [0-9]+'                # "session 10"
	'\bwork[- ]order'                   #
	'\b(sprint|milestone)s?\b'          #
	'\bthe performance work\b'          # names of stretches of work
	'\bdesign note\b'                   # the method lives in docs/method.md
	'shared/design/mps-method'          # ... not in a note outside the repository
	'\bmps-method\.md\b'
)
exempt='^(docs/validation\.md|docs/benchmarks\.md|results/|tests/check_words\.sh)'
fail=0
files=$(git ls-files | grep -Ev "$exempt" | grep -Ev '\.(png|gz|hdf|bin|csv|dat)$')
for p in "${patterns[@]}"; do
	# shellcheck disable=SC2086
	hits=$(grep -n -i -E -I -- "$p" $files 2>/dev/null || true)
	if [ -n "$hits" ]; then
		printf 'FAIL history word /%s/:\n%s\n' "$p" "$hits"
		fail=1
	fi
done
[ "$fail" -eq 0 ] && echo "PASS no work-order numbers, stretch names or outside-note citations"
exit "$fail"
