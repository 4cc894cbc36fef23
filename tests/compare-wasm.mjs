// Benchmark (not a test): env steps per CPU second of two or more builds of the wasm module in one
// Node process, alternating rounds and keeping the best round of each, so that a busy machine slows
// every variant alike; each variant is checked against the golden digests first. The first module
// is the reference of the printed ratios. Usage:
//   node tests/compare-wasm.mjs [--steps N] [--rounds R] [--pkg DIR] A.wasm B.wasm ...
// The modules must share one wasm-bindgen glue (DIR/pushwork.js, default pkg/): builds of the same
// exports, e.g. pkg/ with and without a change, copied aside.
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const args = process.argv.slice(2);
const opt = (name, dflt) => {
  const i = args.indexOf(name);
  if (i < 0) return dflt;
  const v = Number(args[i + 1]);
  args.splice(i, 2);
  return v;
};
let PKG = path.join(ROOT, 'pkg');
const p = args.indexOf('--pkg');
if (p >= 0) PKG = path.resolve(args.splice(p, 2)[1]);
const STEPS = opt('--steps', 10000);
const ROUNDS = opt('--rounds', 5);
const files = args;
if (files.length < 2) {
  console.error('usage: node tests/compare-wasm.mjs [--steps N] [--rounds R] [--pkg DIR] A.wasm B.wasm ...');
  process.exit(2);
}
const GOLDEN = { friction: 'f2665cf197d585b1', mass: '19a96dd3aa1690bd' };
const TASKS = Object.keys(GOLDEN);

const glue = pathToFileURL(path.join(PKG, 'pushwork.js'));
const mods = [];
for (const [i, f] of files.entries()) {
  // One instance of the glue per module: the query makes each import a module of its own.
  const m = await import(`${glue}?variant=${i}`);
  m.initSync({ module: readFileSync(f) });
  for (const task of TASKS) {
    const d = m.rolloutDigest(task, 'pushing-running', 7, 3000);
    if (d !== GOLDEN[task]) throw new Error(`${f}: ${task} digest ${d}, not ${GOLDEN[task]}`);
    m.benchEnv(task, 4000, 1); // warm up past V8's baseline tier
  }
  mods.push(m);
}
const best = files.map(() => Object.fromEntries(TASKS.map((t) => [t, 0])));
for (let r = 0; r < ROUNDS; r++) {
  for (const task of TASKS) {
    for (const [i, m] of mods.entries()) {
      const c = process.cpuUsage();
      m.benchEnv(task, STEPS, 2);
      const u = process.cpuUsage(c);
      best[i][task] = Math.max(best[i][task], STEPS / ((u.user + u.system) / 1e6));
    }
  }
}
for (const [i, f] of files.entries()) {
  const cols = TASKS.map((t) => `${t} ${best[i][t].toFixed(0)} (x${(best[i][t] / best[0][t]).toFixed(3)})`);
  console.log(`${f}: ${cols.join(', ')} env steps per CPU second, best of ${ROUNDS} rounds of ${STEPS}`);
}
