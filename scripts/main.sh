#!/usr/bin/env bash
# The main job on the built-in default case: set up, build, run. Outputs in runs/<case>/.
# usage: scripts/main.sh [CASE] [mpsflow run options...]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
case_file=${1:-cases/channel-d10.ini}
shift || true
exec build/solver/mpsflow run "$case_file" "$@"
