#!/usr/bin/env node
// Protocol test of amdtdc-dashboard: connects as a Foxglove WebSocket client (the
// @foxglove/ws-protocol reference client over the `ws` package), subscribes to every channel,
// checks each decimated window, and, once the stream has ended, checks the plant_output windows
// against the run's timeseries.csv: a window's last value is the sample at its t_s.last, and no
// peak is lost to decimation. Also checks the rate of windows in wall time.
//
//   node tests/web/protocol_test.mjs --url ws://127.0.0.1:PORT --timeseries RUN/timeseries.csv \
//        --out result.json [--max-seconds 600] [--idle-seconds 3] [--first-seconds 60]
//        [--csv-wait-seconds 30] [--rate-tolerance 1] [--burst-tolerance 1]
//
// The stream ends when the server closes it, when no plant_output window came for --idle-seconds
// (the run is over: heartbeats may go on), when none came in --first-seconds, or at
// --max-seconds. For the exact peak check the run needs
// sim.output_every = 1 (every sample in timeseries.csv); with every n-th sample it checks only
// that no kept sample exceeds the windows' peak, and compares last values where rows exist.
//
// Exits 0 when every check passed, 1 when one failed (each failure printed), 2 on bad usage.
// Everything measured is written to --out as JSON.

import fs from 'node:fs';
import { createRequire } from 'node:module';
import { parseArgs } from 'node:util';

const require = createRequire(new URL('../../web/package.json', import.meta.url));
const WebSocket = require('ws');
const { FoxgloveClient } = require('@foxglove/ws-protocol');

const TOPICS = [
  'amdtdc/plant_output',
  'amdtdc/measurement',
  'amdtdc/command',
  'amdtdc/status',
  'amdtdc/heartbeat',
  'amdtdc/event',
];
const WINDOW_TOPICS = new Set(['amdtdc/plant_output', 'amdtdc/measurement', 'amdtdc/command']);
const PLANT_FIELDS = ['t_s', 'k', 'accel_mps2', 'twin_accel_mps2', 'applied_force_n', 'stroke_m',
  'disp_m', 'vel_mps', 'actuator_mode'];
const MAX_WINDOWS_PER_S = 50;
const REL_TOL = 1e-9;

// ---- Arguments -------------------------------------------------------------------------------

let opts;
try {
  opts = parseArgs({
    options: {
      url: { type: 'string' },
      timeseries: { type: 'string' },
      out: { type: 'string' },
      'max-seconds': { type: 'string', default: '600' },
      'idle-seconds': { type: 'string', default: '3' },
      'first-seconds': { type: 'string', default: '60' },   // for the first plant_output window
      'csv-wait-seconds': { type: 'string', default: '30' },
      'rate-tolerance': { type: 'string', default: '1' },   // windows/s over 50, on average
      'burst-tolerance': { type: 'string', default: '1' },  // windows over 50 in any 1 s of timestamps
    },
  }).values;
  if (!opts.url || !opts.timeseries || !opts.out) throw new Error('--url, --timeseries and --out are required');
} catch (err) {
  console.error(`protocol_test: ${err.message}`);
  console.error('usage: protocol_test.mjs --url ws://HOST:PORT --timeseries timeseries.csv --out result.json ' +
    '[--max-seconds S] [--idle-seconds S] [--first-seconds S] [--csv-wait-seconds S]');
  process.exit(2);
}
const maxSeconds = Number(opts['max-seconds']);
const idleSeconds = Number(opts['idle-seconds']);
const firstSeconds = Number(opts['first-seconds']);

const failures = [];
const fail = (msg) => {
  if (failures.length < 200) failures.push(msg);
  else if (failures.length === 200) failures.push('… more failures not listed');
};
const result = { url: opts.url, timeseries: opts.timeseries };

// ---- Window checks ---------------------------------------------------------------------------

const isNum = (v) => typeof v === 'number' && Number.isFinite(v);

/** Checks one decimated window; returns the number of problems found. */
function checkWindow(topic, w, where) {
  let bad = 0;
  const problem = (m) => { bad += 1; fail(`${topic} ${where}: ${m}`); };
  if (typeof w !== 'object' || w === null) { problem('payload is not a JSON object'); return bad; }
  if (!Number.isInteger(w.t_first_ns) || !Number.isInteger(w.t_last_ns)) problem(`t_first_ns/t_last_ns not integers (${w.t_first_ns}, ${w.t_last_ns})`);
  else if (w.t_first_ns > w.t_last_ns) problem(`t_first_ns ${w.t_first_ns} > t_last_ns ${w.t_last_ns}`);
  if (!Number.isInteger(w.count) || w.count < 1) problem(`count ${w.count} is not an integer >= 1`);
  for (const [name, f] of Object.entries(w)) {
    if (name === 't_first_ns' || name === 't_last_ns' || name === 'count') continue;
    if (typeof f !== 'object' || f === null) { problem(`field ${name} is not an object`); continue; }
    for (const key of ['min', 'max', 'last']) {
      if (!(key in f)) problem(`field ${name} has no ${key}`);
      else if (f[key] !== null && !isNum(f[key])) problem(`field ${name}.${key} = ${JSON.stringify(f[key])} is neither a number nor null`);
    }
    if (!Number.isInteger(f.nan_count) || f.nan_count < 0 || (Number.isInteger(w.count) && f.nan_count > w.count)) {
      problem(`field ${name}.nan_count = ${f.nan_count} not in [0, count]`);
    }
    if ((f.min === null) !== (f.max === null)) problem(`field ${name}: min ${f.min} and max ${f.max} not both null or both numbers`);
    if (isNum(f.min) && isNum(f.max) && f.min > f.max) problem(`field ${name}: min ${f.min} > max ${f.max}`);
    if (isNum(f.last)) {
      if (isNum(f.min) && f.last < f.min) problem(`field ${name}: last ${f.last} < min ${f.min}`);
      if (isNum(f.max) && f.last > f.max) problem(`field ${name}: last ${f.last} > max ${f.max}`);
      if (f.min === null) problem(`field ${name}: last ${f.last} finite but min/max null`);
    }
    if (Number.isInteger(w.count) && f.min === null && f.nan_count !== w.count) {
      problem(`field ${name}: min/max null but nan_count ${f.nan_count} != count ${w.count}`);
    }
  }
  if (topic === 'amdtdc/plant_output') {
    for (const name of PLANT_FIELDS) if (!(name in w)) problem(`field ${name} missing`);
  }
  return bad;
}

// ---- Stream ----------------------------------------------------------------------------------

const channels = new Map(); // id → channel
const subs = new Map(); // subscription id → channel
const counts = Object.fromEntries(TOPICS.map((t) => [t, 0]));
const badWindows = Object.fromEntries([...WINDOW_TOPICS].map((t) => [t, 0]));
const plant = []; // {recvMs, tsNs, t:{min,max,last}, a:{min,max,last}, count}
const decoder = new TextDecoder();
let serverInfo = null;
const statuses = [];
const startMs = Date.now();
let closeReason = null;

await new Promise((resolve) => {
  const ws = new WebSocket(opts.url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  let done = false;
  const finish = (why) => {
    if (done) return;
    done = true;
    closeReason = why;
    clearInterval(timer);
    try { client.close(); } catch { /* already closed */ }
    resolve();
  };
  const timer = setInterval(() => {
    const now = Date.now();
    if (now - startMs > maxSeconds * 1000) finish(`--max-seconds ${maxSeconds} reached`);
    else if (plant.length > 0 && now - plant.at(-1).recvMs > idleSeconds * 1000) finish(`no plant_output window for ${idleSeconds} s`);
    else if (plant.length === 0 && now - startMs > firstSeconds * 1000) finish(`no plant_output window in ${firstSeconds} s`);
  }, 100);
  client.on('error', (err) => fail(`client error: ${err?.message ?? err}`));
  client.on('close', (ev) => finish(`connection closed by the server (code ${ev?.code ?? '?'})`));
  client.on('serverInfo', (info) => { serverInfo = info; });
  client.on('status', (s) => statuses.push({ level: s.level, message: s.message }));
  client.on('advertise', (list) => {
    for (const ch of list) {
      channels.set(ch.id, ch);
      const id = client.subscribe(ch.id);
      subs.set(id, ch);
    }
  });
  client.on('message', ({ subscriptionId, timestamp, data }) => {
    const ch = subs.get(subscriptionId);
    const now = Date.now();
    if (!ch) { fail(`message for unknown subscription ${subscriptionId}`); return; }
    counts[ch.topic] = (counts[ch.topic] ?? 0) + 1;
    let msg;
    try {
      msg = JSON.parse(decoder.decode(new Uint8Array(data.buffer, data.byteOffset, data.byteLength)));
    } catch (err) {
      fail(`${ch.topic} message ${counts[ch.topic]}: payload is not JSON (${err.message})`);
      return;
    }
    if (WINDOW_TOPICS.has(ch.topic)) {
      if (checkWindow(ch.topic, msg, `window ${counts[ch.topic]}`) > 0) badWindows[ch.topic] += 1;
    }
    if (ch.topic === 'amdtdc/plant_output' && msg && msg.t_s && msg.accel_mps2) {
      plant.push({ recvMs: now, tsNs: Number(timestamp), count: msg.count, t: msg.t_s, a: msg.accel_mps2 });
    }
  });
});

result.stop_reason = closeReason;
result.server_info = serverInfo ? { name: serverInfo.name, capabilities: serverInfo.capabilities } : null;
result.status_messages = statuses.slice(0, 20);
result.channels = [...channels.values()].map((c) => ({
  id: c.id, topic: c.topic, encoding: c.encoding, schemaName: c.schemaName, schemaEncoding: c.schemaEncoding,
  schema_bytes: typeof c.schema === 'string' ? c.schema.length : null,
}));
result.messages = counts;
result.bad_windows = badWindows;

// ---- Channels --------------------------------------------------------------------------------

if (!serverInfo) fail('no serverInfo received');
for (const topic of TOPICS) {
  const ch = [...channels.values()].find((c) => c.topic === topic);
  if (!ch) { fail(`channel ${topic} not advertised (advertised: ${[...channels.values()].map((c) => c.topic).join(', ') || 'none'})`); continue; }
  if (ch.encoding !== 'json') fail(`channel ${topic}: encoding ${JSON.stringify(ch.encoding)}, expected "json"`);
  if (typeof ch.schemaName !== 'string' || ch.schemaName === '') fail(`channel ${topic}: no schemaName`);
  if (typeof ch.schema !== 'string' || ch.schema === '') fail(`channel ${topic}: no schema`);
  else if (ch.schemaEncoding === 'jsonschema') {
    try { JSON.parse(ch.schema); } catch (err) { fail(`channel ${topic}: schema is not JSON (${err.message})`); }
  }
}
if (plant.length === 0) fail('no amdtdc/plant_output window received');

// ---- Rate (the server's clock: each window's timestamp) -------------------------------------
// The bound is the server's: at most 50 windows in any second of its clock. Arrival times at
// this client also carry the client's own scheduling (a busy host delivers in bursts), so the
// windows' timestamps (the wall-clock time of each window's last sample) are what is counted.

if (plant.length >= 2) {
  const ms = plant.map((p) => p.tsNs / 1e6);
  const spanS = (ms.at(-1) - ms[0]) / 1000;
  const avg = spanS > 0 ? (plant.length - 1) / spanS : Infinity;
  let burst = 0;
  for (let i = 0, j = 0; i < ms.length; i++) {
    while (ms[i] - ms[j] >= 1000) j++;
    burst = Math.max(burst, i - j + 1);
  }
  const recvSpanS = (plant.at(-1).recvMs - plant[0].recvMs) / 1000;
  result.rate = { windows: plant.length, span_s: spanS, windows_per_s: avg, max_windows_in_1s: burst,
                  received_span_s: recvSpanS };
  const avgLimit = MAX_WINDOWS_PER_S + Number(opts['rate-tolerance']);
  const burstLimit = MAX_WINDOWS_PER_S + Number(opts['burst-tolerance']);
  if (ms.some((t, i) => i > 0 && t < ms[i - 1])) fail('plant_output: window timestamps go backwards');
  if (spanS >= 1 && avg > avgLimit) fail(`plant_output: ${avg.toFixed(2)} windows/s on average over ${spanS.toFixed(1)} s (limit ${avgLimit})`);
  if (spanS >= 1 && burst > burstLimit) fail(`plant_output: ${burst} windows stamped within 1 s (limit ${burstLimit})`);
}

// ---- Against timeseries.csv ------------------------------------------------------------------

async function waitForFile(path, seconds) {
  const until = Date.now() + seconds * 1000;
  for (;;) {
    try {
      if (fs.statSync(path).size > 0) return true;
    } catch { /* not there yet */ }
    if (Date.now() > until) return false;
    await new Promise((r) => setTimeout(r, 250));
  }
}

function readCsv(path) {
  const text = fs.readFileSync(path, 'utf8');
  const lines = text.split(/\r?\n/);
  const header = lines[0].split(',').map((h) => h.trim());
  const tCol = header.indexOf('t_s');
  const aCol = ['top_accel_controlled_mps2', 'top_accel_mps2', 'accel_mps2']
    .map((n) => header.indexOf(n)).find((i) => i >= 0) ?? -1;
  if (tCol < 0 || aCol < 0) return { header, error: `no ${tCol < 0 ? 't_s' : 'controlled top-floor acceleration'} column` };
  const t = new Float64Array(lines.length);
  const a = new Float64Array(lines.length);
  let n = 0;
  for (let i = 1; i < lines.length; i++) {
    if (lines[i] === '') continue;
    const cells = lines[i].split(',');
    t[n] = Number(cells[tCol]);
    a[n] = Number(cells[aCol]);
    n++;
  }
  return { header, tName: header[tCol], aName: header[aCol], t: t.subarray(0, n), a: a.subarray(0, n) };
}

function lowerBound(arr, x) {
  let lo = 0;
  let hi = arr.length;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (arr[mid] < x) lo = mid + 1;
    else hi = mid;
  }
  return lo;
}

const median = (xs) => {
  if (xs.length === 0) return NaN;
  const s = [...xs].sort((p, q) => p - q);
  return s[s.length >> 1];
};
const relEq = (x, y) => Math.abs(x - y) <= REL_TOL * Math.max(Math.abs(x), Math.abs(y)) || Math.abs(x - y) <= 1e-300;

const csvInfo = {};
result.csv = csvInfo;
if (plant.length > 0) {
  if (!(await waitForFile(opts.timeseries, Number(opts['csv-wait-seconds'])))) {
    fail(`timeseries ${opts.timeseries} not found (or empty) after ${opts['csv-wait-seconds']} s`);
  } else {
    const csv = readCsv(opts.timeseries);
    csvInfo.header = csv.header;
    if (csv.error) {
      fail(`timeseries ${opts.timeseries}: ${csv.error}; header: ${csv.header.join(',')}`);
      console.error(`timeseries header: ${csv.header.join(',')}`);
    } else {
      const { t, a } = csv;
      csvInfo.columns = { t: csv.tName, accel: csv.aName };
      csvInfo.rows = t.length;
      csvInfo.t_range_s = t.length ? [t[0], t[t.length - 1]] : null;
      const csvDt = median(Array.from({ length: Math.min(1000, t.length - 1) }, (_, i) => t[i + 1] - t[i]));
      const sampleDt = median(plant.filter((w) => w.count > 1 && isNum(w.t.min) && isNum(w.t.max))
        .slice(0, 1000).map((w) => (w.t.max - w.t.min) / (w.count - 1)));
      csvInfo.csv_dt_s = csvDt;
      csvInfo.sample_dt_s = sampleDt;
      // The CSV has every sample (sim.output_every = 1) or every n-th one.
      const fullRate = Number.isFinite(sampleDt) ? Math.abs(csvDt - sampleDt) <= 1e-6 * sampleDt + 1e-12 : true;
      csvInfo.full_rate = fullRate;
      const matchTol = Math.min(csvDt, Number.isFinite(sampleDt) ? sampleDt : csvDt) * 1e-3;

      const rowAt = (x) => {
        const i = lowerBound(t, x - matchTol);
        return i < t.length && Math.abs(t[i] - x) <= matchTol ? i : -1;
      };

      let compared = 0;
      let unmatched = 0;
      let lastMismatch = 0;
      let minmaxCompared = 0;
      let minmaxMismatch = 0;
      let windowPeak = 0;
      let csvPeak = 0;
      let covered = 0;
      let peakWindow = null;
      for (const [n, w] of plant.entries()) {
        if (!isNum(w.t.last) || !isNum(w.t.min) || !isNum(w.t.max)) continue;
        // Last value at t_s.last.
        const r = rowAt(w.t.last);
        if (r < 0) {
          if (fullRate && w.t.last >= t[0] && w.t.last <= t[t.length - 1]) {
            unmatched++;
            if (unmatched <= 5) fail(`window ${n + 1}: no timeseries row at t_s.last = ${w.t.last}`);
          }
        } else if (isNum(w.a.last)) {
          compared++;
          if (!relEq(w.a.last, a[r])) {
            lastMismatch++;
            if (lastMismatch <= 10) fail(`window ${n + 1} (t_s.last ${w.t.last}): accel last ${w.a.last} != timeseries ${a[r]}`);
          }
        }
        // Samples the window covers.
        const i0 = lowerBound(t, w.t.min - matchTol);
        const i1 = lowerBound(t, w.t.max + matchTol);
        if (i1 <= i0) continue;
        let lo = Infinity;
        let hi = -Infinity;
        for (let i = i0; i < i1; i++) {
          if (!Number.isFinite(a[i])) continue;
          lo = Math.min(lo, a[i]);
          hi = Math.max(hi, a[i]);
          csvPeak = Math.max(csvPeak, Math.abs(a[i]));
        }
        covered += i1 - i0;
        const wPeak = Math.max(isNum(w.a.min) ? Math.abs(w.a.min) : 0, isNum(w.a.max) ? Math.abs(w.a.max) : 0);
        if (wPeak > windowPeak) { windowPeak = wPeak; peakWindow = { index: n + 1, t_s: [w.t.min, w.t.max] }; }
        if (fullRate && (i1 - i0) === w.count && lo <= hi) {
          minmaxCompared++;
          if (!relEq(lo, w.a.min) || !relEq(hi, w.a.max)) {
            minmaxMismatch++;
            if (minmaxMismatch <= 10) fail(`window ${n + 1} (t_s ${w.t.min}..${w.t.max}): accel min/max ${w.a.min}/${w.a.max} != timeseries ${lo}/${hi}`);
          }
        }
      }
      Object.assign(csvInfo, {
        last_compared: compared, last_mismatches: lastMismatch, last_unmatched: unmatched,
        minmax_compared: minmaxCompared, minmax_mismatches: minmaxMismatch,
        covered_rows: covered, window_peak_abs_accel: windowPeak, csv_peak_abs_accel: csvPeak, peak_window: peakWindow,
      });
      if (compared === 0) fail(`no window's t_s.last matched a timeseries row (timeseries t ${t[0]}..${t[t.length - 1]}, windows t ${plant[0].t.last}..${plant.at(-1).t.last})`);
      if (covered === 0) fail('the windows cover no timeseries row');
      else if (fullRate) {
        if (!relEq(windowPeak, csvPeak)) fail(`peak |accel| over the windows ${windowPeak} != timeseries peak ${csvPeak} over the samples they cover`);
      } else if (windowPeak < csvPeak * (1 - REL_TOL)) {
        fail(`peak |accel| over the windows ${windowPeak} < timeseries peak ${csvPeak} over the rows they cover (timeseries keeps every ${Math.round(csvDt / sampleDt)}th sample)`);
      }
      if (!fullRate) {
        console.warn(`protocol_test: timeseries keeps every ${Math.round(csvDt / sampleDt)}th sample; the peak is checked as window peak >= timeseries peak (equality needs sim.output_every = 1)`);
      }
    }
  }
}

// ---- Report ----------------------------------------------------------------------------------

result.failures = failures;
result.passed = failures.length === 0;
fs.writeFileSync(opts.out, `${JSON.stringify(result, null, 2)}\n`);
const r = result.rate ?? {};
console.log(`protocol_test: ${plant.length} plant_output windows (${(r.windows_per_s ?? 0).toFixed(1)}/s, ` +
  `max ${r.max_windows_in_1s ?? 0} in 1 s); last values compared ${csvInfo.last_compared ?? 0}, ` +
  `peak |a| windows ${csvInfo.window_peak_abs_accel ?? '-'} vs timeseries ${csvInfo.csv_peak_abs_accel ?? '-'}; stopped: ${closeReason}`);
if (failures.length > 0) {
  for (const f of failures) console.error(`FAIL: ${f}`);
  console.error(`protocol_test: ${failures.length} failure(s); details in ${opts.out}`);
  process.exit(1);
}
console.log(`protocol_test: passed; details in ${opts.out}`);
