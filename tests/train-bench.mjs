// Benchmark (not a test): trains a friction budget policy in the lab's own worker, in headless
// Chromium, as a user would (Train in this tab: reward "energy budget", the slider, 600k steps),
// then evaluates it in the lab with greedy episodes. Prints the training time and what it reached.
// Usage: (cd tests && node train-bench.mjs [budget J] [steps])   default 130 J, 600000 steps.
import { spawn } from 'node:child_process';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const budget = Number(process.argv[2] ?? 130);
const steps = String(process.argv[3] ?? 600000);
const PORT = 8900 + Math.floor(Math.random() * 90);
const server = spawn('python3', ['-m', 'http.server', String(PORT), '--bind', '127.0.0.1', '--directory', ROOT], { stdio: 'ignore' });
for (let i = 0; i < 100; i++) {
  try { if ((await fetch(`http://127.0.0.1:${PORT}/web/`)).ok) break; } catch { await new Promise((r) => setTimeout(r, 100)); }
}
const browser = await chromium.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium', args: ['--headless', '--no-sandbox', '--disable-gpu'] });
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  await page.goto(`http://127.0.0.1:${PORT}/web/#task=friction`);
  await page.waitForFunction(() => window.pushworkLab && window.pushworkLab.ready, null, { timeout: 30000 });
  await page.selectOption('#train-cost', 'budget');
  await page.$eval('#train-budget', (el, v) => { el.value = String(v); el.dispatchEvent(new Event('input')); }, budget);
  if (!(await page.$(`#train-steps option[value="${steps}"]`))) {
    await page.$eval('#train-steps', (el, v) => el.add(new Option(`${v} steps`, v)), steps);
  }
  await page.selectOption('#train-steps', steps);
  const t0 = Date.now();
  await page.click('#train-start');
  await page.waitForFunction(() => /^Done in/.test(document.getElementById('train-status').textContent), null, { timeout: 30 * 60 * 1000 });
  const seconds = (Date.now() - t0) / 1000;
  const status = await page.textContent('#train-status');
  await page.fill('#eval-episodes', '30');
  await page.click('#evaluate');
  await page.waitForFunction(() => /greedy episodes each/.test(document.getElementById('eval-status').textContent), null, { timeout: 120000 });
  console.log(`in-tab training: budget ${budget} J, ${steps} steps, ${seconds.toFixed(0)} s wall (${(Number(steps) / seconds).toFixed(0)} steps/s)`);
  console.log(status);
  console.log(await page.textContent('#eval-status'));
} finally {
  await browser.close();
  server.kill();
}
