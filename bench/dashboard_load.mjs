#!/usr/bin/env node
// Load on amdtdc-dashboard for `deploy/bench.sh dashboard`, in phases within one run: N
// WebSocket clients of the Foxglove protocol connect and subscribe to every channel for
// --phase seconds, then all of them leave for --phase seconds, and so on until --seconds have
// passed. `--stalled K` of them stop reading once subscribed (their TCP window fills, and the
// server's per-client queue must drop for them, not block).
//
// Comparing phases of one run, rather than separate runs, takes this host's drift out of the
// comparison: separate runs of the same loop differ by more than 5 % in latency here.
//
// Each phase with clients records the simulated time (t_s) of the plant_output windows its
// reading clients received, so that the benchmark can select the same stretch of the run in
// plant.csv. With --pid, the CPU time that process used in each phase is recorded too.
//
//   node bench/dashboard_load.mjs --url ws://127.0.0.1:PORT --clients 20 --stalled 2 \
//        --seconds 80 --phase 10 --pid PID --out load.json
import fs from 'node:fs';
import { createRequire } from 'node:module';
import { parseArgs } from 'node:util';

const require = createRequire(new URL('../web/package.json', import.meta.url));
const WebSocket = require('ws');

const { values: o } = parseArgs({
  options: {
    url: { type: 'string' },
    clients: { type: 'string', default: '20' },
    stalled: { type: 'string', default: '2' },
    seconds: { type: 'string', default: '80' },
    phase: { type: 'string', default: '10' },
    pid: { type: 'string' },
    out: { type: 'string' },
  },
});
const usage = 'usage: dashboard_load.mjs --url ws://HOST:PORT --out FILE [--clients N] ' +
  '[--stalled K] [--seconds S] [--phase P] [--pid PID]';
const n = Number(o.clients), stalled = Number(o.stalled);
const seconds = Number(o.seconds), phaseS = Number(o.phase);
if (!o.url || !o.out || !(n > stalled && stalled >= 0) || !(phaseS > 0) || !(seconds >= 2 * phaseS)) {
  console.error(usage);
  console.error('(--clients must exceed --stalled, --phase be positive and --seconds at least two phases)');
  process.exit(2);
}

const ticksPerS = 100;  // USER_HZ of /proc/PID/stat
function cpuSeconds() {
  if (!o.pid) return null;
  try {
    // Fields after the command name (which may hold spaces): utime is the 12th, stime the 13th.
    const stat = fs.readFileSync(`/proc/${o.pid}/stat`, 'utf8');
    const f = stat.slice(stat.lastIndexOf(')') + 2).split(' ');
    return (Number(f[11]) + Number(f[12])) / ticksPerS;
  } catch {
    return null;
  }
}

// One client. Message-data frames: op 1, subscription id (u32 LE), timestamp (u64 LE), payload.
function client(i, phase) {
  const r = { index: i, stalled: i < stalled, frames: 0, bytes: 0, warnings: 0, errors: [],
              advertised: 0 };
  phase.clients.push(r);
  const ws = new WebSocket(o.url, ['foxglove.websocket.v1']);
  let plantSub = -1;
  ws.on('message', (data, isBinary) => {
    if (isBinary) {
      r.frames += 1;
      r.bytes += data.length;
      if (data.length > 13 && data[0] === 1 && data.readUInt32LE(1) === plantSub) {
        const t = JSON.parse(data.subarray(13).toString()).t_s?.last;
        if (Number.isFinite(t)) {
          phase.t_first_s = Math.min(phase.t_first_s ?? t, t);
          phase.t_last_s = Math.max(phase.t_last_s ?? t, t);
        }
      }
      return;
    }
    const m = JSON.parse(data.toString());
    if (m.op === 'advertise') {
      r.advertised = m.channels.length;
      const subs = m.channels.map((c, k) => ({ id: k + 1, channelId: c.id }));
      const plant = m.channels.findIndex((c) => c.topic === 'amdtdc/plant_output');
      if (plant >= 0) plantSub = plant + 1;
      ws.send(JSON.stringify({ op: 'subscribe', subscriptions: subs }));
      // A stalled client stops reading: its socket's buffers fill, then the server's queue.
      if (r.stalled) setTimeout(() => ws._socket.pause(), 200);
    } else if (m.op === 'status' && m.level === 1) {
      r.warnings += 1;
    }
  });
  ws.on('error', (e) => r.errors.push(String(e.message || e)));
  return ws;
}

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
const phases = [];
const t0 = Date.now();
while (Date.now() - t0 < seconds * 1000) {
  for (const clients of [n, 0]) {
    const phase = { clients_connected: clients, started_s: (Date.now() - t0) / 1000,
                    t_first_s: null, t_last_s: null, clients: [] };
    const cpu0 = cpuSeconds();
    const sockets = Array.from({ length: clients }, (_, i) => client(i, phase));
    await sleep(phaseS * 1000);
    for (const ws of sockets) ws.terminate();
    const cpu1 = cpuSeconds();
    phase.ended_s = (Date.now() - t0) / 1000;
    phase.cpu_s = cpu0 === null || cpu1 === null ? null : cpu1 - cpu0;
    const reading = phase.clients.filter((r) => !r.stalled);
    phase.reading_min_frames = reading.length ? Math.min(...reading.map((r) => r.frames)) : null;
    phase.reading_max_frames = reading.length ? Math.max(...reading.map((r) => r.frames)) : null;
    phase.errors = phase.clients.flatMap((r) => r.errors);
    phases.push(phase);
  }
}
fs.writeFileSync(o.out, JSON.stringify({ clients: n, stalled, phase_s: phaseS, phases }, null, 1));
const on = phases.filter((p) => p.clients_connected > 0);
console.log(`dashboard_load: ${on.length} phases of ${n} clients (${stalled} stalled) and ` +
  `${phases.length - on.length} without, ${phaseS} s each`);
process.exit(0);
