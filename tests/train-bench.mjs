// Benchmark (not a test): trains in the lab's own worker, in headless Chromium, as a user would
// ("Train in this tab"), then evaluates both panes in the lab with greedy episodes. Prints the
// training time and what it reached.
//   node train-bench.mjs fine-tune [steps] [hash]   the default: fine-tune the left pane's
//       physics-aware policy to the scene of `hash` (default: the lab's friction scene) at the
//       panel's default budget; default: the panel's default steps
//   node train-bench.mjs [budget J] [steps]           a fresh policy under an energy budget
//       (PPO-Lagrangian), default 130 J, 600000 steps
// WORKERS=N trains on N workers (default: the lab's default, every core but one); EPISODES=N
// evaluates N greedy episodes per pane (default 100: 30 leave about +-0.07 on a success rate).
import { spawn } from 'node:child_process';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const fineTune = (process.argv[2] ?? 'fine-tune') === 'fine-tune';
const budget = fineTune ? null : Number(process.argv[2]);
const stepsArg = process.argv[3];
const hash = process.argv[4] ?? 'task=friction';
const PORT = 8900 + Math.floor(Math.random() * 90);
const server = spawn('python3', ['-m', 'http.server', String(PORT), '--bind', '127.0.0.1', '--directory', ROOT], { stdio: 'ignore' });
for (let i = 0; i < 100; i++) {
  try { if ((await fetch(`http://127.0.0.1:${PORT}/web/`)).ok) break; } catch { await new Promise((r) => setTimeout(r, 100)); }
}
const browser = await chromium.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium', args: ['--headless', '--no-sandbox', '--disable-gpu'] });
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  await page.goto(`http://127.0.0.1:${PORT}/web/#${fineTune ? hash : 'task=friction'}`);
  await page.waitForFunction(() => window.pushworkLab && window.pushworkLab.ready, null, { timeout: 30000 });
  if (fineTune) {
    await page.selectOption('#train-cost', 'fine-tune');
  } else {
    await page.selectOption('#train-cost', 'budget');
    await page.$eval('#train-budget', (el, v) => { el.value = String(v); el.dispatchEvent(new Event('input')); }, budget);
  }
  const before = fineTune ? await evaluate(page) : null;
  const steps = stepsArg ?? (fineTune ? await page.$eval('#train-steps', (e) => e.value) : '600000');
  if (!(await page.$(`#train-steps option[value="${steps}"]`))) {
    await page.$eval('#train-steps', (el, v) => el.add(new Option(`${v} steps`, v)), steps);
  }
  await page.selectOption('#train-steps', steps);
  if (process.env.WORKERS) await page.selectOption('#train-workers', process.env.WORKERS);
  const workers = await page.$eval('#train-workers', (e) => e.value);
  const t0 = Date.now();
  await page.click('#train-start');
  await page.waitForFunction(() => /^Done in/.test(document.getElementById('train-status').textContent), null, { timeout: 30 * 60 * 1000 });
  const seconds = (Date.now() - t0) / 1000;
  const status = await page.textContent('#train-status');
  const after = await evaluate(page);
  const what = fineTune ? `fine-tuning the physics-aware policy to #${hash}` : `budget ${budget} J`;
  console.log(`in-tab training: ${what}, ${steps} steps on ${workers} worker(s), ${seconds.toFixed(0)} s wall (${(Number(steps) / seconds).toFixed(0)} steps/s)`);
  console.log(status);
  if (before) console.log(`before: ${before}`);
  console.log(`after: ${after}`);
} finally {
  await browser.close();
  server.kill();
}

/** Both panes' policies, EPISODES greedy episodes in the lab's evaluation worker: its report line. */
async function evaluate(page) {
  await page.fill('#eval-episodes', process.env.EPISODES || '100');
  await page.$eval('#eval-status', (el) => { el.textContent = ''; });
  await page.click('#evaluate');
  await page.waitForFunction(() => /greedy episodes each/.test(document.getElementById('eval-status').textContent), null, { timeout: 300000 });
  return page.textContent('#eval-status');
}
