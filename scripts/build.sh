#!/usr/bin/env bash
# Configure and build mpsflow into build/ (Release, with the Catalyst adaptor). Extra
# arguments go to cmake (e.g. -DMPSFLOW_CATALYST=OFF for a build without ParaView).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DMPSFLOW_CATALYST=ON "$@" >/dev/null
cmake --build build -j "$(nproc)"
