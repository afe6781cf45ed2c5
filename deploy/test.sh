#!/usr/bin/env bash
# Set up, build, and run the whole test suite: unit and integration tests, then the timing
# tests and the fault campaign's rows (tests/faults), each alone. These run on the wall clock
# of a shared machine, whose own wake-ups stall for milliseconds now and then
# (bench/RESULTS.md, cyclictest), so a failed one is run again, up to 3 times in all; every
# other test must pass at once.
#   deploy/test.sh [extra ctest options, e.g. -L unit]
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/setup.sh
if (($#)); then
  exec ctest --test-dir build --output-on-failure -j"$(nproc)" "$@"
fi
status=0
ctest --test-dir build --output-on-failure -j"$(nproc)" -LE 'timing|faults' || status=$?
ctest --test-dir build --output-on-failure -L timing --repeat until-pass:3 || status=$?
ctest --test-dir build --output-on-failure -L faults --repeat until-pass:3 || status=$?
exit "$status"
