#!/usr/bin/env bash
# The main job: set up, build, and reproduce the paper (Figs. 5-7 and report.md) into out/paper.
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/setup.sh
build/bin/amdtdc reproduce-paper --out "${1:-out/paper}"
