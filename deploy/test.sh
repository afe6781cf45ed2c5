#!/usr/bin/env bash
# Set up, build, and run the whole test suite (every label: unit, integration, timing).
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/setup.sh
ctest --test-dir build --output-on-failure -j"$(nproc)" "$@"
