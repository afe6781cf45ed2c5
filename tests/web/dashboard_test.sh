#!/usr/bin/env bash
# The dashboard against a real run (ctest runs it; see tests/CMakeLists.txt):
#   dashboard_test.sh protocol BIN_DIR OUT_DIR
#     a lockstep run with every sample in timeseries.csv, `amdtdc launch --dashboard`, and the
#     official Foxglove client (tests/web/protocol_test.mjs) checking what it receives against
#     the run's timeseries.csv;
#   dashboard_test.sh e2e BIN_DIR OUT_DIR
#     a realtime run and Debian's chromium driven by playwright-core (tests/web/e2e_test.mjs):
#     ACTIVE and moving plots, a viewer's safe refused, an operator's safe and resume, the lost
#     connection when the dashboard is killed. Screenshots in OUT_DIR/shots.
# Exits non-zero, saying why, if any check fails.
set -euo pipefail
mode="$1" bin="$2" out="$3"
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
[[ -d "$root/web/node_modules/@foxglove/ws-protocol" ]] ||
  { echo "dashboard_test: web/node_modules is missing: run deploy/setup.sh (npm ci in web/)" >&2; exit 1; }
rm -rf "$out"
mkdir -p "$out"
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
# A domain no other test uses now: the same lock files as UniqueDomain (tests/test_util.hpp),
# held (fd 9) until this script and its children have exited.
for ((i = 0, d = RANDOM % 200; i < 200; i++, d = (d + 1) % 200)); do
  domain=$((20 + d))
  exec 9>"/tmp/amdtdc-test-domain-$domain.lock"
  flock -n 9 && break
  exec 9>&-
done
launch_pid=""
cleanup() { [[ -n "$launch_pid" ]] && kill "$launch_pid" 2>/dev/null || true; }
trap cleanup EXIT

# Waits until the dashboard answers /healthz (with the supervisor in mode $1, if given).
wait_healthy() {
  python3 - "$port" "${1:-}" <<'PY'
import json, sys, time, urllib.request
port, want = sys.argv[1], sys.argv[2]
deadline = time.time() + 30
while time.time() < deadline:
    try:
        h = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/healthz", timeout=1))
        if not want or h.get("supervisor_mode") == want:
            sys.exit(0)
    except OSError:
        pass
    time.sleep(0.2)
sys.exit(f"dashboard_test: the dashboard on port {port} did not answer /healthz"
         f"{' with the supervisor in ' + want if want else ''} within 30 s")
PY
}

case "$mode" in
  protocol)
    # The dashboard on its own, as it serves any system on its domain, with the client connected
    # before the loop starts: it sees the run from its first sample.
    "$bin/amdtdc-dashboard" --domain "$domain" --listen "127.0.0.1:$port" \
      >"$out/dashboard.log" 2>&1 &
    dashboard_pid=$!
    wait_healthy ""
    node "$here/protocol_test.mjs" --url "ws://127.0.0.1:$port" \
      --timeseries "$out/run/timeseries.csv" --out "$out/protocol.json" &
    client_pid=$!
    "$bin/amdtdc" launch --config "$root/deploy/scenarios/paper-5dof.yaml" --mode lockstep \
      --duration 30 --set sim.output_every=1 --no-figures --domain "$domain" --out "$out/run" \
      >"$out/launch.log" 2>&1 ||
      { echo "dashboard_test: the launch failed:" >&2; tail -20 "$out/launch.log" >&2; exit 1; }
    status=0
    wait "$client_pid" || status=$?
    curl -s "http://127.0.0.1:$port/healthz" >"$out/healthz.json" || true
    kill "$dashboard_pid"
    # Decimation keeps every peak only of what arrived: every plant sample must have.
    python3 - "$out/healthz.json" <<'PY' || status=1
import json, sys
h = json.load(open(sys.argv[1]))
if h["plant_samples_missed"] != 0:
    sys.exit(f"dashboard_test: {h['plant_samples_missed']} plant samples never reached the dashboard")
PY
    wait "$dashboard_pid" || { echo "dashboard_test: amdtdc-dashboard did not exit 0 on SIGTERM" >&2; exit 1; }
    ((status == 0)) || exit "$status"
    ;;
  e2e)
    printf 'operator-pass-1\n' | "$bin/amdtdc" dashboard-user add olga --role operator --users "$out/users"
    printf 'viewer-pass-1\n' | "$bin/amdtdc" dashboard-user add victor --role viewer --users "$out/users"
    "$bin/amdtdc" launch --config "$root/deploy/scenarios/paper-5dof.yaml" --mode realtime \
      --duration 40 --no-figures --domain "$domain" --out "$out/run" \
      --dashboard "127.0.0.1:$port" --dashboard-users "$out/users" >"$out/launch.log" 2>&1 &
    launch_pid=$!
    wait_healthy ACTIVE
    dashboard_pid=$(pgrep -f "amdtdc-dashboard --domain $domain " | head -1)
    node "$here/e2e_test.mjs" --url "http://127.0.0.1:$port" --viewer victor:viewer-pass-1 \
      --operator olga:operator-pass-1 --shots "$out/shots" --out "$out/e2e.json" \
      --pid "$dashboard_pid"
    # The run goes on without its dashboard, and says so.
    wait "$launch_pid" || { echo "dashboard_test: the launch failed:" >&2; tail -20 "$out/launch.log" >&2; exit 1; }
    launch_pid=""
    grep -q "amdtdc-dashboard (pid $dashboard_pid) ended" "$out/launch.log" ||
      { echo "dashboard_test: the launcher did not report the dashboard's end" >&2; exit 1; }
    ;;
  *) echo "usage: dashboard_test.sh protocol|e2e BIN_DIR OUT_DIR" >&2; exit 2 ;;
esac
echo "dashboard_test $mode: passed ($out)"
