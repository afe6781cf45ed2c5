// amdtdc supervisory dashboard: wires the Foxglove WebSocket stream, the HTTP API and the page.

import { FoxgloveConnection } from './js/foxglove.js';
import { WindowRing } from './js/ring.js';
import { TracePlot } from './js/plots.js';
import { EventLog, renderAlarms, renderMode, renderServices, renderStats } from './js/panels.js';
import * as api from './js/api.js';

const TOPICS = {
  plant: 'amdtdc/plant_output',
  measurement: 'amdtdc/measurement',
  command: 'amdtdc/command',
  status: 'amdtdc/status',
  heartbeat: 'amdtdc/heartbeat',
  event: 'amdtdc/event',
};
const NO_DATA_AFTER_MS = 2000;
const REDRAW_EVERY_MS = 100; // at most ~10 redraws per second
const WINDOW_KEY = 'amdtdc.window_s';

const $ = (id) => document.getElementById(id);

// ---- State -----------------------------------------------------------------------------------

const state = {
  session: { user: null, role: null, view: true, view_policy: 'open' },
  link: { connected: false, attempt: 0, retryAt: null, everConnected: false, since: Date.now() },
  status: null,
  statusMs: 0,
  heartbeats: new Map(), // service → {hb, receivedMs}
  latest: { k: NaN, accel: NaN, force: NaN, actuatorMode: null, commandSource: null, quality: NaN },
  windowsReceived: 0,
  lastDataMs: 0,
  messages: Object.fromEntries(Object.values(TOPICS).map((t) => [t, 0])),
  serverStatus: null,
  dirty: true,
  actionPending: false,
  drawMs: 0, // duration of the last redraw of the plots
  maxDrawMs: 0,
};

const ring = new WindowRing(['accel', 'twin', 'force', 'stroke']);
const plots = [
  new TracePlot($('plot-accel'), ring, {
    title: 'Top-floor acceleration',
    yLabel: 'acceleration',
    unit: 'm/s²',
    traces: [
      { key: 'twin', label: 'uncontrolled twin', color: '#8b929c', width: 1.25 },
      { key: 'accel', label: 'controlled (AMD)', color: '#1d5fbf', width: 1.75 },
    ],
  }),
  new TracePlot($('plot-force'), ring, {
    title: 'AMD force (applied)',
    yLabel: 'force',
    unit: 'kN',
    traces: [{ key: 'force', label: 'applied force', color: '#c03020', scale: 1e-3 }],
  }),
  new TracePlot($('plot-stroke'), ring, {
    title: 'AMD stroke',
    yLabel: 'stroke',
    unit: 'mm',
    xLabel: true,
    traces: [{ key: 'stroke', label: 'AMD stroke', color: '#6d3fb0', scale: 1e3 }],
  }),
];
const events = new EventLog($('events'));

// For the browser tests: live counters, read-only.
window.amdtdcDashboard = {
  get windowsReceived() { return state.windowsReceived; },
  get lastDataMs() { return state.lastDataMs; },
  get channels() { return connection ? connection.advertisedTopics() : []; },
  get connected() { return state.link.connected; },
  get mode() { return state.status?.mode ?? null; },
  get messages() { return { ...state.messages }; },
  get session() { return { ...state.session }; },
  get drawMs() { return { last: state.drawMs, max: state.maxDrawMs }; },
};

// ---- Stream ----------------------------------------------------------------------------------

function onMessage(topic, msg) {
  state.messages[topic] = (state.messages[topic] ?? 0) + 1;
  switch (topic) {
    case TOPICS.plant: {
      const t = msg?.t_s?.last ?? msg?.t_s?.max;
      if (typeof t !== 'number' || !Number.isFinite(t)) return;
      if (t < ring.latestT() - 1e-9) ring.clear(); // the run restarted: start the plots afresh
      ring.push(t, {
        accel: msg.accel_mps2,
        twin: msg.twin_accel_mps2,
        force: msg.applied_force_n,
        stroke: msg.stroke_m,
      });
      state.windowsReceived += 1;
      state.lastDataMs = Date.now();
      state.latest.k = msg.k?.last;
      state.latest.accel = msg.accel_mps2?.last;
      state.latest.force = msg.applied_force_n?.last;
      state.latest.actuatorMode = msg.actuator_mode?.last;
      state.dirty = true;
      break;
    }
    case TOPICS.command:
      state.latest.commandSource = msg?.source?.last;
      break;
    case TOPICS.measurement:
      state.latest.quality = msg?.quality?.min ?? msg?.quality?.last;
      break;
    case TOPICS.status:
      state.status = msg;
      state.statusMs = Date.now();
      renderStatus();
      break;
    case TOPICS.heartbeat:
      if (msg && msg.service != null) {
        state.heartbeats.set(String(msg.service), { hb: msg, receivedMs: Date.now() });
      }
      break;
    case TOPICS.event:
      if (msg) events.add(msg);
      break;
    default:
      break;
  }
}

function wsUrl() {
  return (location.protocol === 'https:' ? 'wss://' : 'ws://') + location.host + '/';
}

const connection = new FoxgloveConnection(wsUrl(), Object.values(TOPICS), {
  onMessage,
  onState(s) {
    state.link.connected = s.connected;
    state.link.attempt = s.attempt;
    state.link.everConnected = s.everConnected;
    state.link.retryAt = s.retryInMs != null ? Date.now() + s.retryInMs : null;
    state.link.since = Date.now();
    if (s.connected) state.serverStatus = null;
    renderLink();
    renderStatus();
  },
  onStatus(st) {
    state.serverStatus = st.level > 0 ? { ...st, atMs: Date.now() } : state.serverStatus;
  },
  onServerInfo(info) {
    $('server-note').textContent = info?.name ? `server: ${info.name}` : '';
  },
  onConnectFailed() {
    // An upgrade refused (e.g. 401 when viewing needs a login) looks like a failed connection:
    // ask the session whether we may view at all.
    refreshSession(false).then(() => {
      if (!state.session.view) connection.stop();
    });
  },
});

// ---- Rendering -------------------------------------------------------------------------------

function renderStatus() {
  const live = state.link.connected;
  const ageS = state.status ? (Date.now() - state.statusMs) / 1000 : Infinity;
  renderMode(state.status, ageS, live);
  renderStats(state.status, state.latest);
  renderAlarms(state.status?.alarms);
}

function renderLink() {
  const banner = $('conn-banner');
  const link = $('link-state');
  const now = Date.now();
  let text = '';
  let kind = '';
  let linkState = 'live';
  let linkText = 'live';
  if (!state.session.view) {
    kind = 'info';
    text = 'Viewing needs a login on this dashboard: log in to see live data.';
    linkState = 'off';
    linkText = 'login needed';
  } else if (!state.link.connected) {
    const retry = state.link.retryAt ? Math.max(0, (state.link.retryAt - now) / 1000) : null;
    const when = retry != null ? ` (attempt ${state.link.attempt + 1}, next in ${retry.toFixed(1)} s)` : '';
    if (state.link.everConnected) {
      kind = 'lost';
      text = `Connection lost — reconnecting…${when}`;
    } else {
      kind = 'lost';
      text = `Not connected to the dashboard — connecting…${when}`;
    }
    linkState = 'off';
    linkText = 'offline';
  } else {
    const lastMs = Math.max(state.lastDataMs, state.link.since);
    const quiet = now - lastMs;
    if (quiet > NO_DATA_AFTER_MS) {
      kind = 'stale';
      text = `No data for ${Math.floor(quiet / 1000)} s — connected, but no plant output is arriving.`;
      linkState = 'stale';
      linkText = 'no data';
    } else if (state.serverStatus && now - state.serverStatus.atMs < 10000) {
      kind = state.serverStatus.level >= 2 ? 'lost' : 'stale';
      text = `Dashboard: ${state.serverStatus.message}`;
    }
  }
  banner.hidden = text === '';
  banner.dataset.kind = kind;
  if (banner.textContent !== text) banner.textContent = text;
  link.dataset.state = linkState;
  $('link-text').textContent = linkText;
}

function selectedWindowS() {
  return Number($('window-select').value) || 60;
}

let lastDraw = 0;
function frame(ts) {
  if (state.dirty && ts - lastDraw >= REDRAW_EVERY_MS) {
    lastDraw = ts;
    state.dirty = false;
    const w = selectedWindowS();
    const t0 = performance.now();
    for (const p of plots) p.redraw(w);
    state.drawMs = performance.now() - t0;
    state.maxDrawMs = Math.max(state.maxDrawMs, state.drawMs);
  }
  requestAnimationFrame(frame);
}

// Clocks the page keeps itself: banners, ages.
setInterval(() => {
  renderLink();
  renderStatus();
  renderServices(state.status?.services, state.statusMs, state.heartbeats, Date.now());
}, 250);

// ---- Session and commands --------------------------------------------------------------------

function renderSession() {
  const s = state.session;
  const loggedIn = Boolean(s.user);
  $('login-form').hidden = loggedIn;
  $('session-box').hidden = !loggedIn;
  $('session-user').textContent = s.user ?? '';
  $('session-role').textContent = s.role ?? '';
  $('session-role').dataset.role = s.role ?? '';
  // Buttons need a login; a viewer may press them and sees the server refuse (the server alone
  // decides who may command).
  for (const b of document.querySelectorAll('.control-buttons button')) {
    b.disabled = !loggedIn || state.actionPending;
    b.classList.toggle('not-permitted', loggedIn && s.role !== 'operator');
    b.title = !loggedIn
      ? 'Log in as operator to command'
      : s.role !== 'operator'
        ? `Signed in as ${s.role ?? 'no role'}: the dashboard will refuse commands`
        : '';
  }
  const result = $('action-result');
  if (!result.dataset.kind) {
    result.textContent = !loggedIn
      ? 'Log in as operator to command.'
      : s.role === 'operator'
        ? 'Ready: commands go to the supervisor.'
        : `Signed in as ${s.role ?? 'no role'}: read-only.`;
  }
}

function showResult(kind, text) {
  const el = $('action-result');
  el.dataset.kind = kind;
  el.textContent = text;
}

async function refreshSession(startStream = true) {
  const r = await api.getSession();
  if (r.status === 200) {
    state.session = {
      user: r.body.user ?? null,
      role: r.body.role ?? null,
      view: r.body.view !== false,
      view_policy: r.body.view_policy ?? 'open',
    };
  }
  renderSession();
  if (startStream) {
    if (state.session.view) connection.start();
    else connection.stop();
  }
  renderLink();
}

$('login-form').addEventListener('submit', async (ev) => {
  ev.preventDefault();
  const err = $('login-error');
  err.hidden = true;
  const user = $('login-user').value.trim();
  const password = $('login-password').value;
  $('login-button').disabled = true;
  const r = await api.login(user, password);
  $('login-button').disabled = false;
  if (r.status === 200) {
    $('login-password').value = '';
    delete $('action-result').dataset.kind;
    await refreshSession();
  } else {
    err.hidden = false;
    err.textContent =
      r.status === 429
        ? `Too many attempts: ${r.body.error ?? 'try again later'}`
        : r.status === 0
          ? r.body.error
          : `Login refused (${r.status}): ${r.body.error ?? 'wrong user or password'}`;
  }
});

$('logout-button').addEventListener('click', async () => {
  await api.logout();
  delete $('action-result').dataset.kind;
  await refreshSession();
});

const ACTION_LABEL = { arm: 'Arm', safe: 'Safe', resume: 'Resume' };
for (const button of document.querySelectorAll('.control-buttons button')) {
  button.addEventListener('click', async () => {
    const action = button.dataset.action;
    state.actionPending = true;
    renderSession();
    showResult('pending', `${ACTION_LABEL[action]}: sent, waiting for the supervisor…`);
    const r = await api.control(action);
    state.actionPending = false;
    if (r.status === 200 && r.body.ok) {
      const detail = r.body.detail ? ` — ${r.body.detail}` : '';
      showResult('ok', `${ACTION_LABEL[action]} accepted: mode ${r.body.mode ?? '?'}${detail}`);
    } else {
      const why = {
        0: 'no answer',
        401: 'not logged in',
        403: 'refused: your role may not command',
        409: 'not possible in this mode',
        503: 'supervisor unavailable',
        504: 'supervisor did not answer in time',
      }[r.status] ?? 'failed';
      const msg = r.body.error ? `: ${r.body.error}` : '';
      showResult('error', `${ACTION_LABEL[action]} ${why} (${r.status || 'network'})${msg}`);
      if (r.status === 401) refreshSession(false);
    }
    renderSession();
  });
}

// ---- Window choice ---------------------------------------------------------------------------

const select = $('window-select');
const saved = localStorage.getItem(WINDOW_KEY);
if (saved && [...select.options].some((o) => o.value === saved)) select.value = saved;
select.addEventListener('change', () => {
  localStorage.setItem(WINDOW_KEY, select.value);
  state.dirty = true;
});

// ---- Start -----------------------------------------------------------------------------------

renderSession();
renderStatus();
renderLink();
requestAnimationFrame(frame);
refreshSession();
