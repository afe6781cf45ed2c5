#!/usr/bin/env bash
# Benchmarks. Builds Release, runs, prints a table with the machine it ran on and appends both
# to bench/RESULTS.md.
#   deploy/bench.sh        the core: plant + controller step, Fig. 5 sweep, wind generation
#   deploy/bench.sh loop   the distributed loop: bare Fast DDS ping-pong, then amdtdc realtime
#                          60 s and lockstep 20 s on the paper preset (LOOP_SECONDS overrides 60)
#   deploy/bench.sh mainjob  the main job (deploy/run.sh's launch) 5 times (MAINJOB_RUNS) beside
#                          the offline simulation of the same scenario and duration
#   deploy/bench.sh tall   step time and plant memory against n (dense, modal, 10 modes), the
#                          tower-76 preset's reduced model against the full one, and both the
#                          tower and the paper preset in realtime, interleaved ABBA (TALL_RUNS
#                          runs of each, default 4, of TALL_SECONDS, default 60)
#   deploy/bench.sh dashboard  one realtime run with the dashboard attached, in alternating phases
#                          with 20 WebSocket clients (2 never read) and with none
#                          (DASHBOARD_SECONDS, default 130; DASHBOARD_PHASE, default 8)
#   deploy/bench.sh site   the loop on one host against a site of three network namespaces
#                          (root), unsecured, ENCRYPT and SIGN (SITE_SECONDS, default 30; the
#                          four in turn, then in reverse order: SITE_ROUNDS, default 2)
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/setup.sh >/dev/null
what="${1:-core}"

machine() {
  echo "Machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores, $(free -g | awk '/Mem:/{print $2}') GiB," \
       "$(uname -sr), $(c++ --version | head -1), commit $(git rev-parse --short HEAD 2>/dev/null || echo none)."
}

core() {
  build/bin/amdtdc-bench
  out=$(mktemp -d)
  start=$(date +%s.%N)
  build/bin/amdtdc sweep --config deploy/scenarios/paper-5dof.yaml --ratios-log 0.51:8000:30 \
    --out "$out" >/dev/null 2>&1
  end=$(date +%s.%N)
  awk -v s="$start" -v e="$end" 'BEGIN { t = e - s; printf "| whole `amdtdc sweep --ratios-log 0.51:8000:30` command (wind, 31 runs, CSV, fig5.png) | %.2f s | < 3 s | %s |\n", t, (t < 3 ? "yes" : "NO") }'
  rm -rf "$out"
}

# A number from summary.json: json FILE KEY (first occurrence).
json() { grep -o "\"$2\": [-0-9.eE+]*" "$1" | head -1 | awk '{print $2}'; }

loop() {
  local seconds="${LOOP_SECONDS:-60}" out domain=97
  out=$(mktemp -d)
  # (a) bare ping-pong between two processes, same QoS profiles, transport and scheduling.
  chrt -f 60 build/bin/amdtdc-transport-probe pong "$domain" >/dev/null 2>&1 &
  local pong=$!
  sleep 0.5
  local pp
  pp=$(chrt -f 60 build/bin/amdtdc-transport-probe ping "$domain" 20000 1000)
  kill "$pong"; wait "$pong" 2>/dev/null || true
  local rtt50 rtt999
  rtt50=$(echo "$pp" | sed -n 's/.*round trip us: p50 \([0-9.]*\).*/\1/p')
  rtt999=$(echo "$pp" | sed -n 's/.*round trip us: .* p99.9 \([0-9.]*\) max.*/\1/p')
  # (b) the amdtdc loop in realtime, (c) lockstep throughput.
  build/bin/amdtdc launch --config deploy/scenarios/paper-5dof.yaml --mode realtime \
    --duration "$seconds" --no-figures --domain $((domain + 1)) --out "$out/rt" >/dev/null 2>&1
  build/bin/amdtdc launch --config deploy/scenarios/paper-5dof.yaml --mode lockstep \
    --duration 20 --no-figures --domain $((domain + 2)) --out "$out/ls" >/dev/null 2>&1
  # (d) realtime against lockstep at b̂/b = 1, 20 s, three realtime runs.
  build/bin/amdtdc launch --config deploy/scenarios/paper-5dof.yaml --mode lockstep \
    --duration 20 --set controller.bhat_over_b=1 --no-figures --domain $((domain + 3)) \
    --out "$out/ls1" >/dev/null 2>&1
  local ls1 rt1 worst=0
  ls1=$(json "$out/ls1/summary.json" normalized_peak_accel)
  for i in 1 2 3; do
    build/bin/amdtdc launch --config deploy/scenarios/paper-5dof.yaml --mode realtime \
      --duration 20 --set controller.bhat_over_b=1 --no-figures --domain $((domain + 3)) \
      --out "$out/rt1_$i" >/dev/null 2>&1
    rt1=$(json "$out/rt1_$i/summary.json" normalized_peak_accel)
    worst=$(awk -v a="$rt1" -v b="$ls1" -v w="$worst" 'BEGIN { d = (a > b ? a - b : b - a) / b; print (d > w ? d : w) }')
  done
  local s="$out/rt/summary.json"
  local p50 p999 late samples steps rss allocs
  p50=$(json "$s" p50); p999=$(json "$s" p999); late=$(json "$s" late_commands)
  samples=$(json "$s" samples); steps=$(json "$out/ls/summary.json" steps_per_s)
  rss=$(grep -o '"peak_resident_mb": [0-9.]*' "$s" | awk '{print $2}' | sort -g | tail -1)
  allocs=$(grep -o '"loop_heap_allocations": [0-9]*' "$s" | awk '{s += $2} END {print s}')
  # (e) the machine alone: cyclictest, 2 SCHED_FIFO 60 threads waking every 1 ms for 20 s with
  # locked memory and nothing else running: wake-ups more than 500 µs late.
  local ct
  ct=$(cyclictest -m -p 60 -i 1000 -t 2 -D 20 -q -h 20000 2>/dev/null |
       awk '!/^#/ { for (c = 2; c <= 3; c++) if ($1 > 500) o += $c } /Max Latencies/ { m = $4 > $5 ? $4 : $5 } END { printf "%d %d", o, m }')
  echo "| benchmark | measured | target | met |"
  echo "|---|---|---|---|"
  awk -v o="${ct% *}" -v m="${ct#* }" 'BEGIN { printf "| (e) the machine alone (cyclictest, 2 FIFO threads, 1 ms, 20 s): wake-ups > 500 µs late | %d of 40000 (%.1e), max %d µs | — | — |\n", o, o / 40000, m }' 
  awk -v v="$rtt50" -v t="$rtt999" 'BEGIN { printf "| (a) bare Fast DDS ping-pong round trip, 2 processes, same QoS/transport, SCHED_FIFO | p50 %.0f µs, p99.9 %.0f µs | — | — |\n", v, t }'
  awk -v v="$p50" -v r="$rtt50" 'BEGIN { l = 1.3 * 1.5 * r; printf "| (b) loop latency p50, output k → command k (3 hops), realtime %s s | %.0f µs | ≤ 1.3 × 1.5 × %.0f = %.0f µs | %s |\n", "'"$seconds"'", v, r, l, (v <= l ? "yes" : "NO") }'
  awk -v v="$p999" 'BEGIN { printf "| loop latency p99.9 | %.0f µs | ≤ 1000 µs | %s |\n", v, (v <= 1000 ? "yes" : "NO") }'
  awk -v l="$late" -v n="$samples" 'BEGIN { printf "| late commands | %d of %d periods (%.1e) | < 1e-4 | %s |\n", l, n, l / n, (l / n < 1e-4 ? "yes" : "NO") }'
  awk -v v="$steps" 'BEGIN { printf "| lockstep throughput, 20 s of building time | %.0f steps/s | ≥ 3000 | %s |\n", v, (v >= 3000 ? "yes" : "NO") }'
  awk -v v="$rss" 'BEGIN { printf "| largest service peak resident memory (VmHWM) | %.1f MB | ≤ 60 MB each | %s |\n", v, (v <= 60 ? "yes" : "NO") }'
  awk -v w="$worst" -v l="$ls1" 'BEGIN { printf "| normalised peak accel at b̂/b = 1, realtime vs lockstep (%.4f), worst of 3 × 20 s | %.1f %% apart | within 20 %% | %s |\n", l, 100 * w, (w <= 0.2 ? "yes" : "NO") }'
  awk -v v="$allocs" 'BEGIN { printf "| heap allocations in the steady-state loops (plant, sensor, controller, counted) | %d | 0 | %s |\n", v, (v == 0 ? "yes" : "NO") }'
  echo
  echo "Per service (realtime run): $(grep -o '"name": "[a-z]*"\|"peak_resident_mb": [0-9.]*\|"loop_heap_allocations": [0-9]*' "$s" | tr '\n' ' ' | sed 's/"name": /\n  /g; s/"//g')"
  rm -rf "$out"
}

# The main job against offline: per run, SAFE transitions and the normalised peak and RMS beside
# the offline simulation's (targets: zero SAFE, peak ≤ 1.5 ×, RMS ≤ 1.3 × offline; aim 1.1 ×).
mainjob() {
  local runs="${MAINJOB_RUNS:-5}" seconds=60 out
  out=$(mktemp -d)
  build/bin/amdtdc simulate --config deploy/scenarios/paper-5dof.yaml --set sim.duration_s=$seconds \
    --out "$out/offline" >/dev/null 2>&1
  for i in $(seq 1 "$runs"); do
    build/bin/amdtdc launch --config deploy/scenarios/paper-5dof.yaml --mode realtime \
      --duration $seconds --no-figures --domain 96 --out "$out/rt$i" >/dev/null 2>&1 || true
  done
  python3 - "$out" "$runs" <<'PY'
import json, sys
out, runs = sys.argv[1], int(sys.argv[2])
off = json.load(open(f"{out}/offline/summary.json"))
op, orms = off["normalized_peak_accel"], off["normalized_rms_accel"]
print("| run (60 s, paper preset) | SAFE transitions | DEGRADED transitions | late / lost | normalised peak (× offline) | normalised RMS (× offline) | met |")
print("|---|---|---|---|---|---|---|")
print(f"| offline `amdtdc simulate` | — | — | — | {op:.4f} | {orms:.4f} | — |")
total_safe, ok_all = 0, True
for i in range(1, runs + 1):
    try:
        s = json.load(open(f"{out}/rt{i}/summary.json"))
    except (OSError, ValueError):
        print(f"| realtime {i} | — | — | — | run failed | — | NO |"); ok_all = False; continue
    tr = s.get("supervisor", {}).get("transitions", [])
    safe = sum(1 for t in tr if t["to"] == "SAFE"); deg = sum(1 for t in tr if t["to"] == "DEGRADED")
    total_safe += safe
    p, r = s["normalized_peak_accel"], s["normalized_rms_accel"]
    loop = s.get("loop", {})
    ok = safe == 0 and p <= 1.5 * op and r <= 1.3 * orms
    ok_all &= ok
    print(f"| realtime {i} | {safe} | {deg} | {loop.get('late_commands', '?')} / {loop.get('lost_commands', '?')} | "
          f"{p:.4f} ({p / op:.2f} ×) | {r:.4f} ({r / orms:.2f} ×) | {'yes' if ok else 'NO'} |")
print(f"\nSAFE transitions in all {runs} runs: {total_safe}; every run within its targets: {'yes' if ok_all else 'NO'}")
PY
  rm -rf "$out"
}

# Tall buildings: the step/memory table, the reduction's accuracy on the tower preset, and the
# realtime pace of the tower (10 modes) beside the paper preset in the same run.
tall() {
  local seconds="${TALL_SECONDS:-60}" out
  out=$(mktemp -d)
  build/bin/amdtdc-bench-tall
  build/bin/amdtdc simulate --config deploy/scenarios/tower-76.yaml --out "$out/r10" \
    --no-figures >/dev/null 2>&1
  build/bin/amdtdc simulate --config deploy/scenarios/tower-76.yaml --set building.modes=76 \
    --out "$out/full" --no-figures >/dev/null 2>&1
  # Interleaved in ABBA order, so that a noisy stretch of the host, and whatever the run before
  # leaves behind, falls on both presets alike.
  local runs="${TALL_RUNS:-4}" order
  for i in $(seq 1 "$runs"); do
    order="tower-76 paper-5dof"
    ((i % 2 == 0)) && order="paper-5dof tower-76"
    for p in $order; do
      build/bin/amdtdc launch --config "deploy/scenarios/$p.yaml" --mode realtime \
        --duration "$seconds" --no-figures --domain 95 --out "$out/rt-$p-$i" >/dev/null 2>&1 || true
    done
  done
  python3 - "$out" "$seconds" "$runs" <<'PY'
import json, sys
out, seconds, nruns = sys.argv[1], sys.argv[2], int(sys.argv[3])
r10 = json.load(open(f"{out}/r10/summary.json")); full = json.load(open(f"{out}/full/summary.json"))
print("\n| tower-76, 600 s offline: 10 modes + residual against all 76 | peak top accel | RMS top accel | within 1 % |")
print("|---|---|---|---|")
for run in ("uncontrolled", "controlled"):
    p = r10[run]["peak_top_accel_mps2"] / full[run]["peak_top_accel_mps2"] - 1
    r = r10[run]["rms_top_accel_mps2"] / full[run]["rms_top_accel_mps2"] - 1
    print(f"| {run} | {100 * p:+.4f} % | {100 * r:+.4f} % | {'yes' if abs(p) <= 0.01 and abs(r) <= 0.01 else 'NO'} |")
print(f"\n| realtime, {seconds} s, run | steps/s (plant clock) | plant overruns | plant CPU | plant peak RSS | start-up |")
print("|---|---|---|---|---|---|")
total = {"tower-76": [], "paper-5dof": []}
for i in range(1, nruns + 1):
    for p in ("tower-76", "paper-5dof"):
        try:
            s = json.load(open(f"{out}/rt-{p}-{i}/summary.json"))
        except (OSError, ValueError):
            print(f"| {p} {i} | run failed | — | — | — | — |"); continue
        loop = s["loop"]; plant = next(x for x in s["processes"] if x["name"] == "plant")
        total[p].append((loop["steps_per_s"], loop["plant_overruns"], plant["peak_resident_mb"],
                         s["startup_s"], plant["cpu_s"]))
        print(f"| {p} {i} | {loop['steps_per_s']:.1f} | {loop['plant_overruns']} | {plant['cpu_s']:.2f} s | "
              f"{plant['peak_resident_mb']:.1f} MB | {s['startup_s']:.2f} s |")
t, b = total["tower-76"], total["paper-5dof"]
if len(t) == nruns and len(b) == nruns:
    t_rate = min(x[0] for x in t); t_over = sum(x[1] for x in t); b_over = sum(x[1] for x in b)
    t_cpu = sum(x[4] for x in t); b_cpu = sum(x[4] for x in b)
    over_ok = t_over <= b_over or max(x[1] for x in t) <= max(x[1] for x in b)
    ok = (abs(t_rate - 1000) <= 10 and over_ok and t_cpu <= 1.05 * b_cpu and
          max(x[2] for x in t) < 60 and max(x[3] for x in t) < 5)
    print(f"\ntower-76 over {nruns} runs: slowest {t_rate:.1f} steps/s (paper preset {min(x[0] for x in b):.1f}); "
          f"{t_over} overruns, worst run {max(x[1] for x in t)} (paper preset {b_over}, worst {max(x[1] for x in b)}); "
          f"plant CPU {t_cpu / b_cpu:.3f} × the paper preset's; plant ≤ {max(x[2] for x in t):.1f} MB; "
          f"start-up ≤ {max(x[3] for x in t):.2f} s: {'met' if ok else 'NOT met'}")
else:
    print("\nsome realtime runs failed: NOT met")
print("Targets (tower-76, 10 modes): steps/s within 1 % of 1000 in every run; overruns no more than the paper "
      "preset's (in total, or in the worst run: a host stall, not the model, causes an overrun, and their count "
      "varies several-fold between runs); the plant's CPU within 5 % of the paper preset's; plant under 60 MB; "
      "start-up (services started → all matched) under 5 s.")
PY
  rm -rf "$out"
}

# The dashboard under load: one realtime run of the paper preset with the dashboard attached,
# in alternating phases of 8 s with 20 WebSocket clients (2 of which never read) and with none.
# Phases of one run, not separate runs: separate runs of the same loop differ by more than the
# 5 % to be judged on this host. Targets: loop latency p50 and p99 with clients within 5 % of
# the phases without beside them (either way; the median over the phases), late commands within the spread of the phases without, the
# dashboard at most 25 % of one core, its memory bounded.
dashboard() {
  local seconds="${DASHBOARD_SECONDS:-130}" phase="${DASHBOARD_PHASE:-8}" out port launch pid
  out=$(mktemp -d)
  port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  build/bin/amdtdc launch --config deploy/scenarios/paper-5dof.yaml --mode realtime \
    --duration "$seconds" --no-figures --domain 94 --out "$out/run" \
    --dashboard "127.0.0.1:$port" >"$out/launch.log" 2>&1 &
  launch=$!
  until curl -s -o /dev/null "http://127.0.0.1:$port/healthz"; do
    kill -0 "$launch" 2>/dev/null || { echo "bench dashboard: the run failed:"; tail "$out/launch.log"; return 1; }
    sleep 0.2
  done
  pid=$(python3 - "127.0.0.1:$port" <<'PY'
import os, sys
for d in os.listdir("/proc"):
    try: argv = open(f"/proc/{d}/cmdline", "rb").read().split(b"\0")
    except OSError: continue
    if argv[0].endswith(b"amdtdc-dashboard") and sys.argv[1].encode() in argv: print(d)
PY
)
  node bench/dashboard_load.mjs --url "ws://127.0.0.1:$port" --clients 20 --stalled 2 \
    --seconds "$((seconds - 2 * phase))" --phase "$phase" ${pid:+--pid "$pid"} \
    --out "$out/load.json" >/dev/null
  wait "$launch" || true
  python3 - "$out" <<'PY'
import csv, json, math, sys
out = sys.argv[1]
try:
    s = json.load(open(f"{out}/run/summary.json")); load = json.load(open(f"{out}/load.json"))
except (OSError, ValueError) as e:
    print(f"the run failed ({e}): NOT met"); sys.exit(0)
guard = 1.0  # s dropped at each edge of a phase: clients connecting and leaving
rows = list(csv.DictReader(open(f"{out}/run/plant/plant.csv")))
t_end = float(rows[-1]["t_s"])
late = {int(r["k"]): float(r["latency_us"]) for r in csv.DictReader(open(f"{out}/run/plant/late.csv"))}
on = [p for p in load["phases"] if p["clients_connected"] > 0 and p["t_first_s"] is not None]
spans = []  # (clients, t_from, t_to, phase)
for i, p in enumerate(on):
    spans.append((20, p["t_first_s"] + guard, p["t_last_s"] - guard, p))
    nxt = on[i + 1]["t_first_s"] if i + 1 < len(on) else min(p["t_last_s"] + load["phase_s"], t_end)
    spans.append((0, p["t_last_s"] + guard, nxt - guard, None))
def pct(xs, q):
    xs = sorted(xs); return xs[min(len(xs) - 1, int(q * len(xs)))] if xs else math.nan
stats = []
for clients, a, b, p in spans:
    if b - a < 3: continue
    lat, n_late, n_lost = [], 0, 0
    for r in rows:
        t = float(r["t_s"])
        if t < a or t >= b: continue
        l = float(r["latency_us"]); k = int(r["k"])
        if l >= 0: lat.append(l)
        elif k in late: lat.append(late[k]); n_late += 1
        else: n_lost += 1
    cpu = p["cpu_s"] / (p["ended_s"] - p["started_s"]) if p and p.get("cpu_s") is not None else None
    stats.append(dict(clients=clients, a=a, b=b, lat=lat, late=n_late / (b - a), lost=n_lost / (b - a), cpu=cpu, p=p))
print("| phase (simulated time) | clients | samples | latency p50 | latency p99 | late commands /s | lost /s | dashboard CPU (of one core) | frames to each reading client |")
print("|---|---|---|---|---|---|---|---|---|")
for x in stats:
    frames = f"{x['p']['reading_min_frames']}–{x['p']['reading_max_frames']}" if x["p"] else "—"
    cpu = f"{100 * x['cpu']:.1f} %" if x["cpu"] is not None else "—"
    print(f"| {x['a']:.1f}–{x['b']:.1f} s | {x['clients']} | {len(x['lat'])} | {pct(x['lat'], .5):.0f} µs | "
          f"{pct(x['lat'], .99):.0f} µs | {x['late']:.2f} | {x['lost']:.2f} | {cpu} | {frames} |")
w = [x for x in stats if x["clients"]]; wo = [x for x in stats if not x["clients"]]
d = next((p for p in s["processes"] if p["name"] == "dashboard"), None)
# Each phase with clients against the phases without on either side of it; the median of those
# ratios, so that one noisy stretch of the host (it has them, 10 s long) does not decide alone.
pairs = []
for i, x in enumerate(stats):
    nb = [y for y in stats[max(0, i - 1):i + 2] if not y["clients"] and y["lat"]]
    if x["clients"] and x["lat"] and nb:
        ref50 = sum(pct(y["lat"], .5) for y in nb) / len(nb); ref99 = sum(pct(y["lat"], .99) for y in nb) / len(nb)
        pairs.append((pct(x["lat"], .5) / ref50 - 1, pct(x["lat"], .99) / ref99 - 1))
median = lambda xs: sorted(xs)[len(xs) // 2] if len(xs) % 2 else sum(sorted(xs)[len(xs) // 2 - 1:len(xs) // 2 + 1]) / 2
if len(pairs) >= 3 and len(wo) >= 2 and d:
    p50 = median([a for a, _ in pairs]); p99 = median([b for _, b in pairs])
    pool = lambda xs: [l for x in xs for l in x["lat"]]
    pooled50 = pct(pool(w), .5) / pct(pool(wo), .5) - 1; pooled99 = pct(pool(w), .99) / pct(pool(wo), .99) - 1
    late_w = sum(x["late"] for x in w) / len(w); late_wo = [x["late"] for x in wo]
    late_ok = late_w <= max(late_wo) + (max(late_wo) - min(late_wo))
    cpus = [x["cpu"] for x in w if x["cpu"] is not None]
    cpu = max(cpus) if cpus else math.nan
    rss = d["peak_resident_mb"]
    ok = abs(p50) <= 0.05 and abs(p99) <= 0.05 and late_ok and cpu <= 0.25
    print(f"\nwith 20 clients against the phases without beside them (median of {len(pairs)}): latency p50 "
          f"{100 * p50:+.1f} %, p99 {100 * p99:+.1f} % (pooled over all phases: {100 * pooled50:+.1f} %, "
          f"{100 * pooled99:+.1f} %); late commands {late_w:.2f}/s against {min(late_wo):.2f}–{max(late_wo):.2f}/s "
          f"without; dashboard ≤ {100 * cpu:.1f} % of one core, peak {rss:.1f} MB over the run: "
          f"{'met' if ok else 'NOT met'}")
else:
    print("\ntoo few phases (the run stopped early?): NOT met")
print("Targets: p50 and p99 with clients within 5 % of the phases without beside them (median over the phases); late commands no more than the "
      "phases without plus their spread; dashboard ≤ 25 % of one core.")
PY
  rm -rf "$out"
}


# The loop across hosts: one host, then tests/site/loop-hosts.yaml over three network
# namespaces unsecured, with its loop topics ENCRYPTed and SIGNed (DDS Security), in turn and
# then in reverse (a drift of the host falls on all alike). Root: network namespaces.
site() {
  local seconds="${SITE_SECONDS:-30}" rounds="${SITE_ROUNDS:-2}" out kinds i k
  if [[ $(id -u) != 0 ]]; then echo "site: needs root (network namespaces): skipped"; return 0; fi
  out=$(mktemp -d)
  sed 's/^domain: 37/domain: 40/' tests/site/loop-hosts.yaml > "$out/plain.yaml"
  for p in encrypt sign; do
    { sed "s/^domain: 37/domain: 40/" tests/site/loop-hosts.yaml; echo "security: {keystore: keys-$p}"; } > "$out/$p.yaml"
    build/bin/amdtdc keys init "$out/keys-$p" >/dev/null
    build/bin/amdtdc keys issue "$out/keys-$p" --site "$out/$p.yaml" --protection "$p" >/dev/null
  done
  python3 tests/site/netns.py up "$out/plain.yaml" >/dev/null
  kinds=(one-host plain encrypt sign)
  for i in $(seq 1 "$rounds"); do
    local order=("${kinds[@]}")
    ((i % 2 == 0)) && order=(sign encrypt plain one-host)
    for k in "${order[@]}"; do
      local dir="$out/$k-$i"
      mkdir -p "$dir"
      if [[ $k == one-host ]]; then
        build/bin/amdtdc launch --config deploy/scenarios/paper-5dof.yaml --mode realtime \
          --duration "$seconds" --no-figures --domain 93 --out "$dir/office" >/dev/null 2>&1 || true
        continue
      fi
      for h in roof control office; do
        ip netns exec "amdtdc-$h" build/bin/amdtdc launch --site "$out/$k.yaml" --host "$h" \
          --config deploy/scenarios/paper-5dof.yaml --mode realtime --duration "$seconds" \
          --no-figures --out "$dir/$h" >"$dir/$h.log" 2>&1 &
      done
      wait
    done
  done
  python3 tests/site/netns.py down "$out/plain.yaml"
  python3 - "$out" "$rounds" "$seconds" <<'PY'
import json, sys
out, rounds, seconds = sys.argv[1], int(sys.argv[2]), sys.argv[3]
names = {"one-host": "one host", "plain": "three namespaces, unsecured",
         "encrypt": "three namespaces, loop ENCRYPT", "sign": "three namespaces, loop SIGN"}
print(f"| loop ({seconds} s realtime, paper preset) | run | latency p50 | p99 | late commands | lost commands |")
print("|---|---|---|---|---|---|")
agg = {}
for k in names:
    for i in range(1, rounds + 1):
        try:
            l = json.load(open(f"{out}/{k}-{i}/office/summary.json"))["loop"]
        except (OSError, ValueError, KeyError):
            print(f"| {names[k]} | {i} | run failed | | | |"); continue
        agg.setdefault(k, []).append(l)
        print(f"| {names[k]} | {i} | {l['latency_us']['p50']:.0f} µs | {l['latency_us']['p99']:.0f} µs | "
              f"{l['late_commands']} | {l['lost_commands']} |")
if len(agg) == 4 and all(len(v) == rounds for v in agg.values()):
    mean = lambda k, f: sum(f(l) for l in agg[k]) / rounds
    p50 = {k: mean(k, lambda l: l["latency_us"]["p50"]) for k in names}
    late = {k: mean(k, lambda l: l["late_commands"]) for k in names}
    print(f"\nmean p50: one host {p50['one-host']:.0f} µs, three namespaces {p50['plain']:.0f} µs "
          f"({p50['plain'] / p50['one-host']:.2f} ×), ENCRYPT {p50['encrypt']:.0f} µs "
          f"({p50['encrypt'] / p50['plain']:.2f} × unsecured), SIGN {p50['sign']:.0f} µs "
          f"({p50['sign'] / p50['plain']:.2f} ×); late commands {late['one-host']:.0f} / {late['plain']:.0f} / "
          f"{late['encrypt']:.0f} / {late['sign']:.0f}")
    # The default (amdtdc keys issue) is sign: ENCRYPT would be chosen if it cost no more.
    verdict = ("support it" if p50["sign"] < p50["encrypt"] else
               "do not: ENCRYPT costs no more than SIGN here, and keeps the samples confidential")
    print(f"The default protection (amdtdc keys issue) is sign; these numbers {verdict}.")
else:
    print("\nsome runs failed: see the logs")
PY
  rm -rf "$out"
}
{
  echo
  echo "## $(date -u '+%Y-%m-%d %H:%M UTC') — \`deploy/bench.sh $what\`"
  echo
  machine
  echo
  case "$what" in
    core) core ;;
    loop) loop ;;
    mainjob) mainjob ;;
    tall) tall ;;
    dashboard) dashboard ;;
    site) site ;;
    *) echo "deploy/bench.sh: unknown benchmark '$what': expected core, loop, mainjob, tall, dashboard or site" >&2; exit 2 ;;
  esac
} | tee -a bench/RESULTS.md
