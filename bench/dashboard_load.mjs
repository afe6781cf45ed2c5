#!/usr/bin/env node
// Load on amdtdc-dashboard for `deploy/bench.sh dashboard`: N WebSocket clients of the Foxglove
// protocol subscribe to every channel; `--stalled K` of them stop reading once subscribed (their
// TCP window fills, the server's per-client queue must drop for them, not block). Runs until
// --seconds have passed or the server closes, then writes what each client received as JSON.
//
//   node bench/dashboard_load.mjs --url ws://127.0.0.1:PORT --clients 20 --stalled 2 \
//        --seconds 60 --out load.json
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
    seconds: { type: 'string', default: '60' },
    out: { type: 'string' },
  },
});
if (!o.url || !o.out) {
  console.error('usage: dashboard_load.mjs --url ws://HOST:PORT --out FILE [--clients N] ' +
    '[--stalled K] [--seconds S]');
  process.exit(2);
}
const n = Number(o.clients), stalled = Number(o.stalled), seconds = Number(o.seconds);

const results = [];
function client(i) {
  const r = { index: i, stalled: i < stalled, frames: 0, bytes: 0, warnings: 0, errors: [],
              advertised: 0, closed: null };
  results.push(r);
  const ws = new WebSocket(o.url, ['foxglove.websocket.v1']);
  ws.on('message', (data, isBinary) => {
    if (isBinary) {
      r.frames += 1;
      r.bytes += data.length;
      return;
    }
    const m = JSON.parse(data.toString());
    if (m.op === 'advertise') {
      r.advertised = m.channels.length;
      ws.send(JSON.stringify({ op: 'subscribe',
        subscriptions: m.channels.map((c, k) => ({ id: k + 1, channelId: c.id })) }));
      // A stalled client stops reading: its socket's buffers fill, then the server's queue.
      if (r.stalled) setTimeout(() => ws._socket.pause(), 200);
    } else if (m.op === 'status' && m.level === 1) {
      r.warnings += 1;
    }
  });
  ws.on('error', (e) => r.errors.push(String(e.message || e)));
  ws.on('close', (code) => { r.closed = code; });
  return ws;
}

const sockets = Array.from({ length: n }, (_, i) => client(i));
setTimeout(() => {
  for (const ws of sockets) ws.terminate();
  const reading = results.filter((r) => !r.stalled);
  const summary = {
    clients: n,
    stalled,
    seconds,
    reading_min_frames: Math.min(...reading.map((r) => r.frames)),
    reading_max_frames: Math.max(...reading.map((r) => r.frames)),
    errors: results.flatMap((r) => r.errors),
    results,
  };
  fs.writeFileSync(o.out, JSON.stringify(summary, null, 1));
  console.log(`dashboard_load: ${n} clients (${stalled} stalled) for ${seconds} s; ` +
    `reading clients got ${summary.reading_min_frames}..${summary.reading_max_frames} frames`);
  process.exit(0);
}, seconds * 1000);
