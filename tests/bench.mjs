// Benchmark (not a test): the module's raw size; env steps per second natively, in wasm under Node
// and in headless Chromium, in one run, as ratios; PPO training steps per second in Chromium
// against native single thread; the frame cost of policy plus step.
// Usage: node tests/bench.mjs [--steps N] [--rounds R] [--node-only] [--pkg DIR --native BIN]
// (needs target/release/pushwork and pkg/, which ./test.sh, ./run.sh or scripts/package.sh build;
// --pkg and --native measure another build, e.g. an older one copied aside, with --node-only).
// Native and Node alternate for R rounds (default 3) and each keeps its best round, so that a
// machine busy with other work slows both alike rather than one of them.
import { execFileSync, spawn } from 'node:child_process';
import { readFileSync, statSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const arg = (name, dflt) => {
  const i = process.argv.indexOf(name);
  return i > 0 ? Number(process.argv[i + 1]) : dflt;
};
const STEPS = arg('--steps', 40000);
const ROUNDS = arg('--rounds', 3);
const NODE_ONLY = process.argv.includes('--node-only');
const named = (name, dflt) => {
  const i = process.argv.indexOf(name);
  return i > 0 ? path.resolve(process.argv[i + 1]) : dflt;
};
const PKG = named('--pkg', path.join(ROOT, 'pkg'));
const NATIVE = named('--native', path.join(ROOT, 'target/release/pushwork'));
if (PKG !== path.join(ROOT, 'pkg') && !NODE_ONLY) {
  console.error('--pkg measures Node only (the Chromium page loads pkg/): add --node-only');
  process.exit(2);
}
const WASM = path.join(PKG, 'pushwork_bg.wasm');
const rawBytes = statSync(WASM).size;

// wasm under Node: the web build of pkg/, instantiated with initSync.
const wasm = await import(path.join(PKG, 'pushwork.js'));
wasm.initSync({ module: readFileSync(WASM) });
const nodeCpu = {};
const timeEnv = (bench, task, steps) => {
  bench(task, 2000, 1); // warm up past V8's baseline tier
  const t = performance.now();
  const c = process.cpuUsage();
  bench(task, steps, 2);
  const cpu = process.cpuUsage(c);
  // Steps per second of this process's own CPU time: steadier than the wall clock on a busy machine.
  nodeCpu[task] = Math.max(nodeCpu[task] || 0, steps / ((cpu.user + cpu.system) / 1e6));
  return steps / ((performance.now() - t) / 1000);
};

// Native (one thread) and Node, alternating; the best round of each.
let native = null;
const nativeBest = {};
const node = {};
for (let r = 0; r < ROUNDS; r++) {
  const args = ['bench', '--json', '--steps', String(STEPS), '--soak-steps', '0'];
  const n = JSON.parse(execFileSync(NATIVE, r === 0 ? args : [...args, '--skip-ppo'], { encoding: 'utf8' }));
  if (r === 0) native = n;
  for (const task of ['friction', 'mass']) {
    nativeBest[task] = Math.max(nativeBest[task] || 0, n.tasks[task].env_steps_per_second);
    node[task] = Math.max(node[task] || 0, timeEnv(wasm.benchEnv, task, STEPS));
  }
}
console.log(`module: ${WASM} is ${rawBytes} bytes raw (target at most 1,500,000)`);
for (const task of ['friction', 'mass']) {
  console.log(`${task}: native ${nativeBest[task].toFixed(0)} env steps/s, Node wasm ${node[task].toFixed(0)}: wasm x${(nativeBest[task] / node[task]).toFixed(2)} slower (target at most x1.30; best of ${ROUNDS} rounds of ${STEPS} steps)`);
  console.log(`${task}: Node wasm ${nodeCpu[task].toFixed(0)} env steps per CPU second (wall-clock figures above)`);
}
if (NODE_ONLY) {
  console.log(JSON.stringify({ raw_bytes: rawBytes, steps: STEPS, rounds: ROUNDS, env: ['friction', 'mass'].map((task) => ({ task, native: nativeBest[task], node: node[task], node_cpu: nodeCpu[task], node_slowdown: nativeBest[task] / node[task] })) }));
  process.exit(0);
}

// Chromium.
const port = 8000 + Math.floor(Math.random() * 900) + 100;
const server = spawn('python3', ['-m', 'http.server', String(port), '--bind', '127.0.0.1', '--directory', ROOT], { stdio: 'ignore' });
// The server goes with this process however it ends (a failed page must not leave it running).
process.on('exit', () => server.kill());
await new Promise((r) => setTimeout(r, 700));
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
const page = await browser.newPage();
// A page of the lab's folder (the embed page, slowed right down so that it does not compete).
await page.goto(`http://127.0.0.1:${port}/web/embed.html?speed=0.0001`);
await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('step'), null, { timeout: 30000 });
const chrome = await page.evaluate(async ([steps, rounds]) => {
  const m = await import('../pkg/pushwork.js');
  await m.default();
  const out = { friction: 0, mass: 0 };
  for (const task of ['friction', 'mass']) m.benchEnv(task, 4000, 1); // past V8's baseline tier
  // The best of as many rounds as Node and native had, alternating the tasks.
  for (let r = 0; r < rounds; r++) {
    for (const task of ['friction', 'mass']) {
      const t = performance.now();
      m.benchEnv(task, steps, 2);
      out[task] = Math.max(out[task], steps / ((performance.now() - t) / 1000));
    }
  }
  // Training in the tab (the page's worker runs the same code single-threaded).
  const trainer = new m.Trainer({ task: 'friction', cost: 'pushing-running', steps: 1e6, ppo: { numEnvs: 16, numSteps: 256 } });
  trainer.run(1);
  const t = performance.now();
  const p = trainer.run(3);
  out.train = (3 * 16 * 256) / ((performance.now() - t) / 1000);
  out.trainSteps = p.steps;
  // Frame cost while playing: policy plus step.
  const policy = new m.Policy(await (await fetch('policies/friction-none.json')).text());
  const env = m.Env.fromPolicy(policy);
  env.reset(0);
  let n = 0;
  const t2 = performance.now();
  for (let i = 0; i < 2000; i++) {
    const s = env.step(policy.act(env.observation()));
    n++;
    if (s.terminated || s.truncated) env.reset(i);
  }
  out.frameUs = ((performance.now() - t2) * 1000) / n;
  return out;
}, [STEPS, ROUNDS]);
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
      if (p.successRate !== null) window.push(p.successRate);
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
  const nat = nativeBest[task];
  return { task, native: nat, node: node[task], chromium: chrome[task], node_slowdown: nat / node[task], chromium_slowdown: nat / chrome[task] };
});
const nativeTrain = native.ppo.friction_training_steps_per_second;
const result = {
  raw_bytes: rawBytes,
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
