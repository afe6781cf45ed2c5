#!/usr/bin/env bash
# Benchmarks of the core. Builds Release, runs build/bin/amdtdc-bench, prints the table with the
# machine it ran on and appends both to bench/RESULTS.md.
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/setup.sh >/dev/null
{
  echo
  echo "## $(date -u '+%Y-%m-%d %H:%M UTC') — \`deploy/bench.sh\`"
  echo
  echo "Machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores, $(free -g | awk '/Mem:/{print $2}') GiB," \
       "$(uname -sr), $(c++ --version | head -1), commit $(git rev-parse --short HEAD 2>/dev/null || echo none)."
  echo
  build/bin/amdtdc-bench
  out=$(mktemp -d)
  start=$(date +%s.%N)
  build/bin/amdtdc sweep --config deploy/scenarios/paper-5dof.yaml --ratios-log 0.51:8000:30 \
    --out "$out" >/dev/null 2>&1
  end=$(date +%s.%N)
  awk -v s="$start" -v e="$end" 'BEGIN { t = e - s; printf "| whole `amdtdc sweep --ratios-log 0.51:8000:30` command (wind, 31 runs, CSV, fig5.png) | %.2f s | < 3 s | %s |\n", t, (t < 3 ? "yes" : "NO") }'
  rm -rf "$out"
} | tee -a bench/RESULTS.md
