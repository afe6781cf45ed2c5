#!/usr/bin/env bash
# The main job: set up, build, and run the distributed system (five Fast DDS services as
# separate processes) on the paper preset in realtime for 60 s; results and figures in out/launch.
#   deploy/run.sh [OUT_DIR] [extra amdtdc launch options, e.g. --duration 120 --mode lockstep]
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/setup.sh
out="${1:-out/launch}"
shift || true
build/bin/amdtdc launch --config deploy/scenarios/paper-5dof.yaml --mode realtime --duration 60 \
  --out "$out" "$@"
