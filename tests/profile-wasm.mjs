// Profiler run (not a test): V8's sampling CPU profiler (the one `node --cpu-prof` starts) on the
// wasm module's env steps, after a warm-up past V8's baseline tier, and its top entries by self
// time. Usage:
//   node tests/profile-wasm.mjs [--wasm FILE] [--task friction|mass] [--steps N] [--top K] [--out FILE.cpuprofile]
// The module needs its name section for readable entries: profile the wasm-pack output before
// wasm-opt (`wasm-pack build crate --target web --out-dir ../pkg --release --no-opt`, which
// scripts/package.sh then strips), or pass --wasm with such a copy.
import { readFileSync, writeFileSync } from 'node:fs';
import { Session } from 'node:inspector/promises';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const opt = (name, dflt) => {
  const i = process.argv.indexOf(name);
  return i > 0 ? process.argv[i + 1] : dflt;
};
const TASK = opt('--task', 'friction');
const STEPS = Number(opt('--steps', 20000));
const TOP = Number(opt('--top', 20));
const WASM = path.resolve(opt('--wasm', path.join(ROOT, 'pkg/pushwork_bg.wasm')));

const m = await import(path.join(ROOT, 'pkg/pushwork.js'));
m.initSync({ module: readFileSync(WASM) });
// Warm-up: V8 compiles wasm with its baseline tier first and tiers up hot functions.
m.benchEnv(TASK, 4000, 1);

const session = new Session();
session.connect();
await session.post('Profiler.enable');
await session.post('Profiler.setSamplingInterval', { interval: 100 });
await session.post('Profiler.start');
const t = performance.now();
m.benchEnv(TASK, STEPS, 2);
const secs = (performance.now() - t) / 1000;
const { profile } = await session.post('Profiler.stop');
session.disconnect();
if (opt('--out', null)) writeFileSync(opt('--out'), JSON.stringify(profile));

// Self time per function: samples whose top frame is that function.
const byId = new Map(profile.nodes.map((n) => [n.id, n]));
const hits = new Map();
for (const id of profile.samples) {
  const f = byId.get(id).callFrame;
  const name = f.functionName || `(${f.url || 'anonymous'})`;
  hits.set(name, (hits.get(name) || 0) + 1);
}
const total = profile.samples.length;
console.log(`${TASK}: ${STEPS} env steps in ${secs.toFixed(3)} s (${(STEPS / secs).toFixed(0)} env steps/s), ${total} samples`);
for (const [name, n] of [...hits].sort((a, b) => b[1] - a[1]).slice(0, TOP)) {
  console.log(`${((100 * n) / total).toFixed(1).padStart(5)}%  ${name.slice(0, 150)}`);
}
