// End to end in a real browser: headless Chromium (Debian's package) driven by playwright-core,
// against the lab served on 127.0.0.1. Run by node's test runner from tests/ (see test.sh).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { mkdirSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const SHOTS = path.join(ROOT, 'tests', 'screenshots');
const PORT = 8000 + Math.floor(Math.random() * 900) + 100;
const URL = `http://127.0.0.1:${PORT}/web/`;

let server;
let browser;
let page;
const consoleErrors = [];

before(async () => {
  server = spawn('python3', ['-m', 'http.server', String(PORT), '--bind', '127.0.0.1', '--directory', ROOT], {
    stdio: 'ignore',
  });
  for (let i = 0; i < 100; i++) {
    try {
      const r = await fetch(URL);
      if (r.ok) break;
    } catch {
      await new Promise((r) => setTimeout(r, 100));
    }
  }
  browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--disable-quic', '--no-first-run'],
  });
  page = await browser.newPage({ viewport: { width: 1280, height: 1300 } });
  page.on('console', (msg) => {
    if (msg.type() === 'error' || msg.type() === 'warning') consoleErrors.push(msg.text());
  });
  page.on('pageerror', (err) => consoleErrors.push(String(err)));
  await page.goto(URL);
  await page.waitForFunction(() => window.pushworkLab && window.pushworkLab.panes.length === 2, null, { timeout: 30000 });
});

after(async () => {
  if (browser) await browser.close();
  if (server) server.kill();
});

test('the page loads without console errors and shows no error', async () => {
  assert.deepEqual(consoleErrors, []);
  assert.equal(await page.isVisible('#error'), false);
  const wasm = await page.evaluate(async () => (await fetch('../pkg/pushwork_bg.wasm')).headers.get('content-type'));
  assert.equal(wasm, 'application/wasm');
});

test('the shipped cost-aware policy pushes the box to the goal (friction task)', async () => {
  await page.selectOption('#policy-a', 'pushing-running');
  await page.check('#fast');
  await page.click('#play');
  await page.waitForFunction(() => document.getElementById('status-a').textContent.includes('success'), null, { timeout: 60000 });
  await page.uncheck('#fast');
  mkdirSync(SHOTS, { recursive: true });
  await page.screenshot({ path: path.join(SHOTS, 'friction.png'), fullPage: true });
  console.log(`screenshot: ${path.join(SHOTS, 'friction.png')}`);
});

test('keyboard driving moves the robot', async () => {
  await page.selectOption('#policy-a', 'keyboard');
  await page.click('#reset');
  const before = (await page.getAttribute('#canvas-a', 'data-robot')).split(',').map(Number);
  await page.focus('#canvas-a');
  for (let i = 0; i < 12; i++) await page.keyboard.press('ArrowUp');
  const afterFwd = (await page.getAttribute('#canvas-a', 'data-robot')).split(',').map(Number);
  assert.ok(afterFwd[0] > before[0] + 0.2, `robot x ${before[0]} -> ${afterFwd[0]}`);
  for (let i = 0; i < 6; i++) await page.keyboard.press('ArrowLeft');
  const afterTurn = (await page.getAttribute('#canvas-a', 'data-robot')).split(',').map(Number);
  assert.ok(afterTurn[2] > afterFwd[2] + 0.3, `heading ${afterFwd[2]} -> ${afterTurn[2]}`);
});

test('a short training in the worker updates the learning curve', async () => {
  await page.fill('#train-steps', '8192');
  await page.click('#train-start');
  await page.waitForFunction(() => Number(document.getElementById('chart-train').dataset.points || 0) >= 2, null, { timeout: 120000 });
  await page.waitForFunction(() => document.getElementById('train-status').textContent.startsWith('done'), null, { timeout: 120000 });
  const options = await page.$$eval('#policy-a option', (os) => os.map((o) => o.value));
  assert.ok(options.includes('trained'));
});

test('importing a malformed policy shows an error in the page', async () => {
  await page.setInputFiles('#import', { name: 'bad.json', mimeType: 'application/json', buffer: Buffer.from('{"format": "nope"') });
  await page.waitForSelector('#error', { state: 'visible' });
  const text = await page.textContent('#error');
  assert.match(text, /cannot import bad\.json/);
  // The page still works afterwards.
  await page.click('#reset');
  await page.click('#step');
});

test('the mass task runs and renders', async () => {
  await page.selectOption('#task', 'mass');
  await page.waitForFunction(() => window.pushworkLab.task === 'mass' && window.pushworkLab.panes[0].env.config().boxes.length === 2);
  await page.selectOption('#policy-a', 'pushing-running');
  await page.check('#fast');
  await page.click('#play');
  await page.waitForFunction(() => window.pushworkLab.panes.every((p) => p.over), null, { timeout: 60000 });
  await page.uncheck('#fast');
  await page.click('#evaluate');
  await page.waitForFunction(() => document.getElementById('eval-status').textContent.includes('success'), null, { timeout: 60000 });
  await page.screenshot({ path: path.join(SHOTS, 'mass.png'), fullPage: true });
  console.log(`screenshot: ${path.join(SHOTS, 'mass.png')}`);
  assert.deepEqual(consoleErrors, []);
});
