#!/usr/bin/env bash
# The main job on the built-in default case: set up, build, run. Outputs in runs/<case>/.
# usage: scripts/main.sh [CASE] [mpsflow run options...]
# Default: the coarse Re = 200 square cylinder (D/dx = 10, the paper's 25D x 12D channel) for
# 50 D/U, a few shedding periods (shedding starts at 10-20 D/U, St about 0.15): 5000 steps,
# about 10-20 minutes on one core. Any other case runs as its case file says.
set -euo pipefail
cd "$(dirname "$0")/.."
# OpenMP threads that spin at barriers run several times slower when another job shares the
# cores (docs/benchmarks.md); waiting passively costs little when they do not.
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
bash scripts/setup.sh
bash scripts/build.sh
if [ $# -eq 0 ]; then
	exec build/solver/mpsflow run cases/square-re200-d10.ini --set time.t_end=2500
fi
case_file=$1
shift
exec build/solver/mpsflow run "$case_file" "$@"
