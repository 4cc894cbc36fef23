// The static build of the lab (scripts/static-site.sh -> dist/), served alone: from the root of a
// host and from a project path (as GitHub Pages serves a repository's site, /<repo>/), the lab
// loads and plays and the embed page runs, with nothing fetched from outside dist/.
// Run: scripts/static-site.sh && (cd tests && node --test static.test.mjs)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdtempSync, rmSync, symlinkSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { launchChromium, serve } from './browser.mjs';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const DIST = path.join(ROOT, 'dist');
const PORT = 8000 + Math.floor(Math.random() * 900) + 100;
let servers = [];
let browser;
let tmp;

async function serveHere(dir, port) {
  servers.push(await serve(dir, port));
}

before(async () => {
  assert.ok(existsSync(path.join(DIST, 'web', 'index.html')) && existsSync(path.join(DIST, 'pkg', 'pushwork_bg.wasm')),
    'dist/ is missing: run scripts/static-site.sh');
  // dist/ alone at a host's root, and under a project path (a folder holding only a link to it).
  tmp = mkdtempSync(path.join(os.tmpdir(), 'pushwork-site-'));
  symlinkSync(DIST, path.join(tmp, 'pushwork'));
  await serveHere(DIST, PORT);
  await serveHere(tmp, PORT + 1);
  browser = await launchChromium();
});

after(async () => {
  if (browser) await browser.close();
  for (const s of servers) s.kill();
  if (tmp) rmSync(tmp, { recursive: true, force: true });
});

async function open(url) {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  const errors = [];
  const outside = [];
  const origin = new URL(url).origin;
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('console', (msg) => msg.type() === 'error' && errors.push(msg.text()));
  page.on('requestfailed', (r) => errors.push(`failed: ${r.url()}`));
  page.on('response', (r) => r.status() >= 400 && errors.push(`HTTP ${r.status()}: ${r.url()}`));
  page.on('request', (r) => !r.url().startsWith(origin) && !r.url().startsWith('data:') && !r.url().startsWith('blob:') && outside.push(r.url()));
  await page.goto(url);
  return { page, errors, outside };
}

for (const [where, base] of [['at the root of a host', () => `http://127.0.0.1:${PORT}/`], ['under a project path', () => `http://127.0.0.1:${PORT + 1}/pushwork/`]]) {
  test(`the lab loads and plays from dist/ ${where}`, async () => {
    const { page, errors, outside } = await open(base());
    await page.waitForURL(/\/web\/$/, { timeout: 10000 }); // index.html sends the root to the lab
    await page.waitForFunction(() => window.pushworkLab && window.pushworkLab.ready, null, { timeout: 60000 });
    const before = await page.getAttribute('#canvas-a', 'data-robot');
    await page.click('#play');
    await page.waitForFunction((b) => document.querySelector('#canvas-a').getAttribute('data-robot') !== b, before, { timeout: 30000 });
    assert.deepEqual(errors, []);
    assert.deepEqual(outside, []);
    await page.close();
  });

  test(`the embed page plays from dist/ ${where}`, async () => {
    const { page, errors, outside } = await open(`${base()}web/embed.html?seed=2&speed=200`);
    await page.waitForFunction(() => document.body.dataset.done || document.body.dataset.error, null, { timeout: 90000 });
    const data = await page.evaluate(() => ({ ...document.body.dataset }));
    assert.equal(data.error, undefined);
    assert.equal(data.done, 'true');
    assert.deepEqual(errors, []);
    assert.deepEqual(outside, []);
    await page.close();
  });
}
