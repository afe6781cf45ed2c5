#!/usr/bin/env node
// Browser test of the amdtdc dashboard page in headless Debian Chromium (playwright-core, no
// downloaded browser): the live page, a viewer's refused command, an operator's Safe and Resume
// with their latencies, the lost-connection banner after the dashboard is killed, and
// screenshots at desktop (1280×800) and tablet (800×1280) size.
//
//   node tests/web/e2e_test.mjs --url http://127.0.0.1:PORT --viewer USER:PASS --operator USER:PASS \
//        --shots DIR --out result.json (--pid PID | --kill-cmd "COMMAND")
//
// Exits 0 when every check passed, 1 when one failed (each printed), 2 on bad usage.

import fs from 'node:fs';
import path from 'node:path';
import { execSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { parseArgs } from 'node:util';

const require = createRequire(new URL('../../web/package.json', import.meta.url));
const { chromium } = require('playwright-core');

const SAFE_WITHIN_MS = 1000;
const RESUME_WITHIN_MS = 5000;
const LOST_WITHIN_MS = 3000;

let opts;
try {
  opts = parseArgs({
    options: {
      url: { type: 'string' },
      viewer: { type: 'string' },
      operator: { type: 'string' },
      shots: { type: 'string' },
      out: { type: 'string' },
      pid: { type: 'string' },
      'kill-cmd': { type: 'string' },
      chromium: { type: 'string', default: '/usr/bin/chromium' },
    },
  }).values;
  for (const k of ['url', 'viewer', 'operator', 'shots', 'out']) if (!opts[k]) throw new Error(`--${k} is required`);
  if (!opts.pid && !opts['kill-cmd']) throw new Error('--pid or --kill-cmd is required');
  for (const k of ['viewer', 'operator']) if (!opts[k].includes(':')) throw new Error(`--${k} must be USER:PASS`);
} catch (err) {
  console.error(`e2e_test: ${err.message}`);
  console.error('usage: e2e_test.mjs --url http://HOST:PORT --viewer USER:PASS --operator USER:PASS ' +
    '--shots DIR --out result.json (--pid PID | --kill-cmd CMD)');
  process.exit(2);
}
const cred = (s) => ({ user: s.slice(0, s.indexOf(':')), password: s.slice(s.indexOf(':') + 1) });
fs.mkdirSync(opts.shots, { recursive: true });

const result = { url: opts.url, steps: {}, screenshots: [], console_errors: [], page_errors: [] };
const failures = [];
const fail = (step, msg) => {
  failures.push(`${step}: ${msg}`);
  (result.steps[step] ??= {}).error = msg;
};
const record = (step, data) => Object.assign((result.steps[step] ??= {}), data);

/** Runs one step; a thrown error (e.g. a timeout) fails that step only. */
async function step(name, fn) {
  const t0 = Date.now();
  try {
    await fn();
    record(name, { ok: !result.steps[name]?.error });
  } catch (err) {
    fail(name, err.message.split('\n')[0]);
    record(name, { ok: false });
  }
  record(name, { took_ms: Date.now() - t0 });
  console.log(`e2e_test: ${name}: ${result.steps[name].ok ? 'ok' : `FAILED (${result.steps[name].error})`}`);
}

const browser = await chromium.launch({
  executablePath: opts.chromium,
  headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
    '--disable-component-update', '--disable-sync'],
});
const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
const page = await context.newPage();
let killed = false;
// The browser logs every refused API call (a viewer's 403, say) as a failed resource: expected.
const EXPECTED_REFUSAL = /Failed to load resource: the server responded with a status of (401|403|409)\b/;
page.on('console', (m) => {
  if (m.type() === 'error' && !killed && !EXPECTED_REFUSAL.test(m.text())) result.console_errors.push(m.text());
});
page.on('pageerror', (e) => result.page_errors.push(e.message));

const modeName = () => page.locator('#mode-name').textContent();
const shot = async (p, name) => {
  const file = path.join(opts.shots, name);
  await p.screenshot({ path: file });
  result.screenshots.push(file);
};
/** ms from now until #mode-name reads `mode`, polled every frame in the page. */
const waitMode = (mode, timeout) =>
  page.waitForFunction((m) => document.getElementById('mode-name')?.textContent === m, mode, { polling: 'raf', timeout });
/** Installs an in-page probe: time from the button's click event to the banner reading `mode`. */
const armProbe = (button, mode) =>
  page.evaluate(([b, m]) => {
    const el = document.getElementById('mode-name');
    const probe = { clickAt: null, seenAt: null };
    window.__probe = probe;
    document.getElementById(b).addEventListener('click', () => { probe.clickAt = performance.now(); }, { once: true, capture: true });
    const obs = new MutationObserver(() => {
      if (probe.clickAt !== null && el.textContent === m) { probe.seenAt = performance.now(); obs.disconnect(); }
    });
    obs.observe(el, { childList: true, characterData: true, subtree: true });
  }, [button, mode]);
const probeMs = () => page.evaluate(() => (window.__probe.seenAt !== null ? window.__probe.seenAt - window.__probe.clickAt : null));

async function login({ user, password }, role) {
  await page.fill('#login-user', user);
  await page.fill('#login-password', password);
  await page.click('#login-button');
  await page.locator('#session-box').waitFor({ state: 'visible', timeout: 5000 });
  const shown = (await page.locator('#session-role').textContent()).trim();
  if (shown !== role) throw new Error(`logged in as ${user}, the page shows role "${shown}", expected "${role}"`);
}

async function noHorizontalOverflow(p, label) {
  const { scroll, width } = await p.evaluate(() => ({ scroll: document.documentElement.scrollWidth, width: innerWidth }));
  record(label, { scroll_width: scroll, viewport_width: width });
  if (scroll > width + 1) fail(label, `page is ${scroll} px wide in a ${width} px viewport (horizontal scrolling)`);
}

// ---- Steps -----------------------------------------------------------------------------------

await step('load', async () => {
  const t0 = Date.now();
  const res = await page.goto(opts.url, { waitUntil: 'load', timeout: 15000 });
  if (!res || res.status() !== 200) throw new Error(`GET ${opts.url} answered ${res?.status()}`);
  await waitMode('ACTIVE', 15000);
  record('load', { active_after_ms: Date.now() - t0 });
});

await step('live', async () => {
  await page.waitForFunction(() => window.amdtdcDashboard?.windowsReceived > 0, null, { timeout: 10000 });
  const w0 = await page.evaluate(() => window.amdtdcDashboard.windowsReceived);
  await page.waitForTimeout(2000);
  const d = await page.evaluate(() => ({
    windows: window.amdtdcDashboard.windowsReceived,
    age_ms: Date.now() - window.amdtdcDashboard.lastDataMs,
    channels: window.amdtdcDashboard.channels,
    canvases: ['plot-accel', 'plot-force', 'plot-stroke'].map((id) => document.querySelectorAll(`#${id} .uplot canvas`).length),
    connBanner: !document.getElementById('conn-banner').hidden,
  }));
  const rate = (d.windows - w0) / 2;
  record('live', { windows_per_s: rate, channels: d.channels, last_data_age_ms: d.age_ms });
  if (!(d.windows > w0)) fail('live', `windowsReceived did not increase in 2 s (${w0} → ${d.windows})`);
  if (d.canvases.some((n) => n < 1)) fail('live', `a plot has no uPlot canvas (${d.canvases.join(', ')})`);
  if (d.age_ms > 1000) fail('live', `last data ${d.age_ms} ms ago`);
  if (d.connBanner) fail('live', `connection banner shown while live: ${await page.locator('#conn-banner').textContent()}`);
  await noHorizontalOverflow(page, 'live');
  await shot(page, 'dashboard-active.png');
});

await step('viewer_refused', async () => {
  await login(cred(opts.viewer), 'viewer');
  await page.click('#btn-safe');
  const res = page.locator('#action-result');
  await page.waitForFunction(() => /\b403\b/.test(document.getElementById('action-result').textContent), null, { timeout: 5000 });
  const text = (await res.textContent()).trim();
  if (!(await res.isVisible())) fail('viewer_refused', 'the refusal is not visible');
  await page.waitForTimeout(1000);
  const mode = await modeName();
  record('viewer_refused', { message: text, mode_after: mode });
  // The loop may pass through DEGRADED on its own (a stalled host); a refused Safe must not
  // have made it SAFE.
  if (mode === 'SAFE') fail('viewer_refused', `mode is SAFE after a viewer's Safe, which was to be refused`);
  await page.click('#logout-button');
  await page.locator('#login-form').waitFor({ state: 'visible', timeout: 5000 });
});

await step('operator_safe', async () => {
  await login(cred(opts.operator), 'operator');
  await armProbe('btn-safe', 'SAFE');
  const t0 = Date.now();
  await page.click('#btn-safe');
  await waitMode('SAFE', 5000);
  const outer = Date.now() - t0;
  const inPage = await probeMs();
  record('operator_safe', { click_to_banner_ms: inPage, outer_ms: outer,
    message: (await page.locator('#action-result').textContent()).trim() });
  if (inPage === null || inPage > SAFE_WITHIN_MS) fail('operator_safe', `banner SAFE ${inPage ?? outer} ms after the click (limit ${SAFE_WITHIN_MS})`);
  await shot(page, 'dashboard-safe.png');
});

await step('operator_resume', async () => {
  await armProbe('btn-resume', 'ACTIVE');
  const t0 = Date.now();
  await page.click('#btn-resume');
  await waitMode('ACTIVE', 10000);
  const outer = Date.now() - t0;
  const inPage = await probeMs();
  record('operator_resume', { click_to_banner_ms: inPage, outer_ms: outer,
    message: (await page.locator('#action-result').textContent()).trim() });
  if (inPage === null || inPage > RESUME_WITHIN_MS) fail('operator_resume', `banner ACTIVE ${inPage ?? outer} ms after the click (limit ${RESUME_WITHIN_MS})`);
});

await step('tablet', async () => {
  const tablet = await context.newPage();
  await tablet.setViewportSize({ width: 800, height: 1280 });
  await tablet.goto(opts.url, { waitUntil: 'load', timeout: 15000 });
  await tablet.waitForFunction(() => window.amdtdcDashboard?.windowsReceived > 20, null, { timeout: 10000 });
  await tablet.waitForTimeout(500);
  await noHorizontalOverflow(tablet, 'tablet');
  await shot(tablet, 'dashboard-tablet.png');
  await tablet.close();
});

await step('connection_lost', async () => {
  killed = true;
  const t0 = Date.now();
  if (opts.pid) process.kill(Number(opts.pid), 'SIGTERM');
  else execSync(opts['kill-cmd'], { stdio: 'inherit', shell: '/bin/sh' });
  await page.waitForFunction(() => {
    const b = document.getElementById('conn-banner');
    return !b.hidden && /connection lost/i.test(b.textContent);
  }, null, { polling: 'raf', timeout: 10000 });
  const ms = Date.now() - t0;
  record('connection_lost', { kill_to_banner_ms: ms, banner: (await page.locator('#conn-banner').textContent()).trim() });
  if (ms > LOST_WITHIN_MS) fail('connection_lost', `lost-connection banner ${ms} ms after the kill (limit ${LOST_WITHIN_MS})`);
  await shot(page, 'dashboard-lost.png');
});

await browser.close();

if (result.page_errors.length > 0) failures.push(`page errors: ${result.page_errors.join(' | ')}`);
if (result.console_errors.length > 0) failures.push(`console errors while live: ${result.console_errors.join(' | ')}`);
result.failures = failures;
result.passed = failures.length === 0;
fs.writeFileSync(opts.out, `${JSON.stringify(result, null, 2)}\n`);
const s = result.steps;
console.log(`e2e_test: Safe ${s.operator_safe?.click_to_banner_ms?.toFixed?.(0) ?? '-'} ms, Resume ${s.operator_resume?.click_to_banner_ms?.toFixed?.(0) ?? '-'} ms, ` +
  `lost banner ${s.connection_lost?.kill_to_banner_ms ?? '-'} ms; screenshots in ${opts.shots}`);
if (failures.length > 0) {
  for (const f of failures) console.error(`FAIL: ${f}`);
  console.error(`e2e_test: ${failures.length} failure(s); details in ${opts.out}`);
  process.exit(1);
}
console.log(`e2e_test: passed; details in ${opts.out}`);
