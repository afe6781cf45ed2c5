// The non-plot parts of the page: mode banner, loop statistics, services table, alarms and the
// event log. Each takes the latest message(s) and writes the DOM; none keeps the page's state.

import { formatValue } from './plots.js';

const $ = (id) => document.getElementById(id);
const MODES = ['STANDBY', 'ACTIVE', 'DEGRADED', 'SAFE'];
export const ACTUATOR_MODES = ['STANDBY', 'ACTIVE', 'DEGRADED', 'SAFE'];

function setText(id, text) {
  const el = $(id);
  if (el && el.textContent !== text) el.textContent = text;
}

function fmtInt(v) {
  return Number.isFinite(v) ? Math.round(v).toLocaleString('en-US') : '—';
}

function fmtSeconds(s) {
  if (!Number.isFinite(s)) return '—';
  if (s < 60) return `${s.toFixed(1)} s`;
  const m = Math.floor(s / 60);
  const r = s - m * 60;
  if (m < 60) return `${m} min ${r.toFixed(0).padStart(2, '0')} s`;
  return `${Math.floor(m / 60)} h ${String(m % 60).padStart(2, '0')} min`;
}

/**
 * The mode banner. `status` the latest supervisor status (or null), `ageS` seconds since it came,
 * `live` whether the connection is up.
 */
export function renderMode(status, ageS, live) {
  const banner = $('mode-banner');
  const mode = status && MODES.includes(status.mode) ? status.mode : null;
  banner.dataset.mode = mode ?? 'UNKNOWN';
  banner.classList.toggle('stale', !status || ageS > 2);
  banner.classList.toggle('offline', !live);
  setText('mode-name', mode ?? (status ? String(status.mode) : 'NO STATUS'));
  if (!status) {
    setText('mode-reason', live ? 'waiting for the supervisor’s status…' : 'not connected');
    setText('mode-time', '');
    setText('mode-stale', '');
    return;
  }
  setText('mode-reason', status.mode_reason ? String(status.mode_reason) : 'no reason given');
  const inMode = Number(status.t_s) - Number(status.mode_since_s);
  setText(
    'mode-time',
    Number.isFinite(inMode) && status.mode_since_s != null
      ? `in ${mode ?? 'mode'} for ${fmtSeconds(Math.max(0, inMode))} (since t = ${Number(status.mode_since_s).toFixed(2)} s)`
      : '',
  );
  setText(
    'mode-stale',
    !live ? 'last known — not connected' : ageS > 2 ? `status not updated for ${Math.floor(ageS)} s` : '',
  );
}

/** Loop statistics from the supervisor's status and the latest windows. */
export function renderStats(status, latest) {
  const s = status ?? {};
  setText('stat-p50', fmtInt(s.latency_p50_us));
  setText('stat-p99', fmtInt(s.latency_p99_us));
  setText('stat-max', fmtInt(s.latency_max_us));
  setText('stat-late', fmtInt(s.late_commands));
  setText('stat-lost', fmtInt(s.lost_commands));
  setText('stat-missed', fmtInt(s.deadline_missed));
  for (const [id, v] of [['stat-late', s.late_commands], ['stat-lost', s.lost_commands], ['stat-missed', s.deadline_missed]]) {
    $(id).closest('.tile').classList.toggle('nonzero', Number(v) > 0);
  }
  setText('stat-k', fmtInt(s.k ?? latest.k));
  setText('stat-t', Number.isFinite(s.t_s) ? `${Number(s.t_s).toFixed(2)} s` : '—');
  setText('stat-accel', formatValue(s.top_accel_mps2 ?? latest.accel));
  setText('stat-force', formatValue(Number(s.force_n ?? latest.force) / 1000));
  const am = latest.actuatorMode;
  setText('stat-actuator', Number.isInteger(am) ? (ACTUATOR_MODES[am] ?? String(am)) : '—');
  const src = latest.commandSource;
  setText('stat-source', src === 0 ? 'primary' : src === 1 ? 'hot standby' : '—');
  $('stat-source').closest('.tile').classList.toggle('nonzero', src === 1);
  setText('stat-quality', Number.isFinite(latest.quality) ? formatValue(latest.quality) : '—');
}

/** Active alarms: the supervisor's list of codes. */
export function renderAlarms(alarms) {
  const box = $('alarms');
  const list = Array.isArray(alarms) ? alarms.map(String) : [];
  const key = list.join('\u0000');
  if (box.dataset.key === key && box.childElementCount > 0) return;
  box.dataset.key = key;
  box.replaceChildren();
  if (list.length === 0) {
    const none = document.createElement('span');
    none.className = 'alarm-none';
    none.textContent = 'No active alarms';
    box.append(none);
  } else {
    for (const code of list) {
      const chip = document.createElement('span');
      chip.className = 'alarm-chip';
      chip.textContent = code;
      box.append(chip);
    }
  }
  setText('alarm-count', String(list.length));
  $('alarms-panel').classList.toggle('has-alarms', list.length > 0);
}

/**
 * The services table: the supervisor's view of each service (state, alive, heartbeat age), with
 * host and pid from the service's own heartbeat. `statusMs` is when that status came;
 * `heartbeats` maps service → {hb, receivedMs}.
 */
export function renderServices(statusServices, statusMs, heartbeats, nowMs) {
  const statusAgeS = Math.max(0, (nowMs - statusMs) / 1000);
  const rows = new Map();
  for (const s of Array.isArray(statusServices) ? statusServices : []) rows.set(String(s.service), { sup: s });
  for (const [name, h] of heartbeats) {
    const r = rows.get(name) ?? {};
    r.hb = h;
    rows.set(name, r);
  }
  const tbody = $('services').querySelector('tbody');
  const frag = document.createDocumentFragment();
  for (const [name, { sup, hb }] of [...rows].sort((a, b) => a[0].localeCompare(b[0]))) {
    const beat = hb?.hb;
    const localAge = hb ? (Number(beat.age_s) || 0) + (nowMs - hb.receivedMs) / 1000 : NaN;
    // The supervisor's age of the last heartbeat, grown by the time since that status came.
    const age = sup && Number.isFinite(sup.heartbeat_age_s) ? Number(sup.heartbeat_age_s) + statusAgeS : localAge;
    const state = String(sup?.state ?? beat?.state ?? '—');
    const alive = sup ? Boolean(sup.alive) : localAge < 1;
    const tr = document.createElement('tr');
    tr.dataset.service = name;
    tr.className = `state-${state}`;
    if (!alive || state === 'failed') tr.classList.add('bad');
    else if (age > 0.5) tr.classList.add('warn');
    const cells = [
      name,
      state,
      alive ? 'yes' : 'NO',
      Number.isFinite(age) ? age.toFixed(2) : '—',
      beat?.host ? String(beat.host) : '—',
      String(sup?.pid ?? beat?.pid ?? '—'),
    ];
    const rejected = Number(sup?.rejected ?? beat?.rejected) || 0;
    const missed = Number(sup?.deadline_missed ?? beat?.deadline_missed) || 0;
    const notes = [rejected > 0 ? `${rejected} rejected` : '', missed > 0 ? `${missed} missed` : ''].filter(Boolean);
    tr.title = `${name}: ${rejected} samples rejected, ${missed} deadlines missed` +
      (beat?.detail ? ` — ${beat.detail}` : '');
    cells.forEach((text, i) => {
      const td = document.createElement('td');
      td.textContent = text;
      if (i === 1) {
        td.className = 'cell-state';
        if (notes.length > 0) {
          const note = document.createElement('span');
          note.className = 'cell-note';
          note.textContent = notes.join(', ');
          td.append(note);
        }
      }
      if (i === 2) td.className = alive ? 'cell-alive' : 'cell-dead';
      if (i === 3 || i === 5) td.classList.add('num');
      tr.append(td);
    });
    frag.append(tr);
  }
  if (rows.size === 0) {
    const tr = document.createElement('tr');
    const td = document.createElement('td');
    td.colSpan = 6;
    td.className = 'empty';
    td.textContent = 'No service reported yet';
    tr.append(td);
    frag.append(tr);
  }
  tbody.replaceChildren(frag);
}

/** The event log: newest first, at most `limit` rows, repeated (source, seq) pairs dropped. */
export class EventLog {
  constructor(table, limit = 300) {
    this.tbody = table.querySelector('tbody');
    this.limit = limit;
    this.seen = new Set();
    this.order = [];
    this.count = 0;
  }

  add(ev) {
    const key = `${ev.source}\u0000${ev.seq}`;
    if (ev.seq != null && this.seen.has(key)) return;
    this.seen.add(key);
    this.order.push(key);
    if (this.order.length > 4 * this.limit) this.seen.delete(this.order.shift());
    this.count += 1;

    const kind = String(ev.kind ?? 'info');
    const tr = document.createElement('tr');
    tr.className = `event kind-${kind}`;
    let what = String(ev.code ?? '');
    if (kind === 'transition' && (ev.from_mode || ev.to_mode)) {
      what = `${ev.from_mode ?? '?'} → ${ev.to_mode ?? '?'}${ev.code ? ` (${ev.code})` : ''}`;
    }
    const hasValue = kind !== 'transition' && typeof ev.value === 'number' && Number.isFinite(ev.value);
    const extra = [hasValue ? `value ${formatValue(ev.value)}` : '', ev.detail ?? '']
      .filter(Boolean)
      .join(' · ');
    const cells = [Number.isFinite(ev.t_s) ? Number(ev.t_s).toFixed(3) : '—', String(ev.source ?? '—'), kind];
    cells.forEach((text, i) => {
      const td = document.createElement('td');
      td.textContent = text;
      td.className = i === 0 ? 'num' : i === 2 ? 'cell-kind' : '';
      tr.append(td);
    });
    const td = document.createElement('td');
    td.className = 'cell-event';
    const code = document.createElement('span');
    code.className = 'event-what';
    code.textContent = what;
    td.append(code);
    if (extra) {
      const detail = document.createElement('span');
      detail.className = 'event-detail';
      detail.textContent = extra;
      td.append(' ', detail);
    }
    tr.append(td);
    this.tbody.prepend(tr);
    while (this.tbody.rows.length > this.limit) this.tbody.deleteRow(-1);
    setText('event-count', `${this.count.toLocaleString('en-US')} received · ${this.tbody.rows.length} shown`);
  }
}
