// Benchmark (not a test): env steps per second natively, in wasm under Node and in headless
// Chromium, in one run, as ratios; PPO training steps per second in Chromium against native single
// thread; the frame cost of policy plus step. Usage: node tests/bench.mjs [--steps N]
// (needs target/release/pushwork and pkg/, which ./test.sh or ./run.sh build).
import { execFileSync, spawn } from 'node:child_process';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const arg = (name, dflt) => {
  const i = process.argv.indexOf(name);
  return i > 0 ? Number(process.argv[i + 1]) : dflt;
};
const STEPS = arg('--steps', 40000);

// Native, one thread.
const native = JSON.parse(
  execFileSync(path.join(ROOT, 'target/release/pushwork'), ['bench', '--json', '--steps', String(STEPS), '--soak-steps', '0'], {
    encoding: 'utf8',
  }),
);

// wasm under Node: the web build of pkg/, instantiated with initSync.
const wasm = await import(path.join(ROOT, 'pkg/pushwork.js'));
wasm.initSync({ module: readFileSync(path.join(ROOT, 'pkg/pushwork_bg.wasm')) });
const timeEnv = (bench, task, steps) => {
  bench(task, 2000, 1); // warm up past V8's baseline tier
  const t = performance.now();
  bench(task, steps, 2);
  return steps / ((performance.now() - t) / 1000);
};
const node = {};
for (const task of ['friction', 'mass']) node[task] = timeEnv(wasm.benchEnv, task, STEPS);

// Chromium.
const port = 8000 + Math.floor(Math.random() * 900) + 100;
const server = spawn('python3', ['-m', 'http.server', String(port), '--bind', '127.0.0.1', '--directory', ROOT], { stdio: 'ignore' });
await new Promise((r) => setTimeout(r, 700));
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
const page = await browser.newPage();
await page.goto(`http://127.0.0.1:${port}/web/`);
await page.waitForFunction(() => window.pushworkLab && window.pushworkLab.panes.length === 2, null, { timeout: 30000 });
const chrome = await page.evaluate(async (steps) => {
  const m = await import('../pkg/pushwork.js');
  const out = {};
  for (const task of ['friction', 'mass']) {
    m.benchEnv(task, 2000, 1);
    const t = performance.now();
    m.benchEnv(task, steps, 2);
    out[task] = steps / ((performance.now() - t) / 1000);
  }
  // Training in the tab (the page's worker runs the same code single-threaded).
  const trainer = new m.Trainer({ task: 'friction', cost: 'pushing-running', steps: 1e6, ppo: { num_envs: 16, num_steps: 256 } });
  trainer.run(1);
  const t = performance.now();
  const p = trainer.run(3);
  out.train = (3 * 16 * 256) / ((performance.now() - t) / 1000);
  out.trainSteps = p.steps;
  // Frame cost while playing: policy plus step.
  const lab = window.pushworkLab;
  const pane = lab.panes[0];
  const policy = lab.policies[`friction:pushing-running`];
  const env = new m.Env('friction', { cost: 'pushing-running' });
  env.reset(0);
  let n = 0;
  const t2 = performance.now();
  for (let i = 0; i < 2000; i++) {
    const s = env.step(policy.act(env.observation()));
    n++;
    if (s.terminated || s.truncated) env.reset(i);
  }
  out.frameUs = ((performance.now() - t2) * 1000) / n;
  out.pane = pane.id;
  return out;
}, STEPS);
// Optionally: how long the friction task takes to learn in the tab to 80% success (the page's own
// trainer settings: 8 envs, shaping 10, start noise 0.05).
let learn = null;
if (process.argv.includes('--learn')) {
  const cost = process.argv.includes('--learn-cost') ? process.argv[process.argv.indexOf('--learn-cost') + 1] : 'none';
  learn = await page.evaluate(async (cost) => {
    const m = await import('../pkg/pushwork.js');
    const trainer = new m.Trainer({ task: 'friction', cost, steps: 1e6, seed: 1 });
    const t = performance.now();
    const window = [];
    while (true) {
      const p = trainer.run(1);
      if (!Number.isNaN(p.successRate)) window.push(p.successRate);
      if (window.length > 5) window.shift();
      const mean = window.reduce((a, b) => a + b, 0) / Math.max(1, window.length);
      if ((window.length === 5 && mean >= 0.8) || p.done) {
        return { cost, seconds: (performance.now() - t) / 1000, steps: p.steps, success: mean };
      }
    }
  }, cost);
}
await browser.close();
server.kill();

const rows = ['friction', 'mass'].map((task) => {
  const nat = native.tasks[task].env_steps_per_second;
  return { task, native: nat, node: node[task], chromium: chrome[task], node_slowdown: nat / node[task], chromium_slowdown: nat / chrome[task] };
});
const nativeTrain = native.ppo.friction_training_steps_per_second;
const result = {
  env: rows,
  training: { native_one_thread: nativeTrain, chromium: chrome.train, ratio: chrome.train / nativeTrain },
  frame_us: chrome.frameUs,
  learn,
};
for (const r of rows) {
  console.log(`${r.task}: native ${r.native.toFixed(0)} steps/s, Node wasm ${r.node.toFixed(0)} (x${r.node_slowdown.toFixed(2)} slower), Chromium ${r.chromium.toFixed(0)} (x${r.chromium_slowdown.toFixed(2)} slower)`);
}
console.log(`training: native one thread ${nativeTrain.toFixed(0)} steps/s, Chromium ${chrome.train.toFixed(0)} steps/s (ratio ${result.training.ratio.toFixed(2)})`);
console.log(`frame cost (policy + step): ${chrome.frameUs.toFixed(1)} us`);
if (learn) console.log(`friction task (${learn.cost}) learnt in the tab to ${learn.success.toFixed(2)} success (mean of 5 updates) in ${learn.steps} steps, ${learn.seconds.toFixed(0)} s`);
console.log(JSON.stringify(result));
