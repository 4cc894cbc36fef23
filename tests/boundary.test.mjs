// The boundary cannot be broken from JS: random JS values of every type (seeded PRNG) thrown at
// every exported call of the wasm module under Node. Each call must either return or throw an
// Error with a message (never a wasm trap, never a hang), the objects it was called on must stay
// usable, and afterwards a fresh Env must step to the known digests.
// Run: (cd tests && node --test boundary.test.mjs); FUZZ_SEED and FUZZ_CALLS vary it;
// PUSHWORK_PKG points at another wasm-pack --target web output (default ../pkg).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, readFileSync, readdirSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { prng } from './prng.mjs';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const PKG = path.resolve(process.env.PUSHWORK_PKG || path.join(ROOT, 'pkg'));
const SEED = Number(process.env.FUZZ_SEED ?? 20261215);
const CALLS = Number(process.env.FUZZ_CALLS ?? 5000);
const GOLDEN = { friction: 'f2665cf197d585b1', mass: '19a96dd3aa1690bd' };

const m = await import(path.join(PKG, 'pushwork.js'));
m.initSync({ module: readFileSync(path.join(PKG, 'pushwork_bg.wasm')) });

// A failure is reproducible from FUZZ_SEED (tests/prng.mjs).
const rand = prng(SEED);
const int = (n) => Math.floor(rand() * n);
const pick = (xs) => xs[int(xs.length)];

// Shipped policies (whatever is there; they may be being regenerated) and a small trainer's.
const policyTexts = [];
const dir = path.join(ROOT, 'web', 'policies');
if (existsSync(dir)) {
  for (const f of readdirSync(dir).filter((f) => f.endsWith('.json') && f !== 'index.json')) {
    const text = readFileSync(path.join(dir, f), 'utf8');
    try {
      new m.Policy(text).free();
      policyTexts.push(text);
    } catch {
      // a file being rewritten right now
    }
  }
}
const smallRecipe = () => ({ task: pick(['friction', 'mass']), seed: int(5), steps: 256, ppo: { numEnvs: 2, numSteps: 64, minibatchSize: 64, updateEpochs: 1 } });
{
  const t = new m.Trainer(smallRecipe());
  t.run(1);
  policyTexts.push(t.policy().toJSON());
  t.free();
}
const savedTraining = (() => {
  const t = new m.Trainer(smallRecipe());
  const s = t.save();
  t.free();
  return s;
})();

/** The digest of a fixed action sequence on a fresh friction env. */
function envDigest() {
  const env = new m.Env('friction');
  env.reset(7);
  for (let i = 0; i < 300; i++) {
    const s = env.step([0, 0, 1, 0, 2, 3][i % 6]);
    if (s.terminated || s.truncated) env.reset(8);
  }
  const d = env.digest();
  env.free();
  return d;
}
const digestBefore = envDigest();

// ------------------------------------------------------------------ random values of every type
const NUMBERS = [0, 1, 2, 3, 4, 7, -1, -0, 0.5, 1.5, -2.5, NaN, Infinity, -Infinity, 2 ** 53 - 1, 2 ** 53, 2 ** 60, 1e6 + 1,
  1001, 65, 1e12, -1e12, Number.MAX_VALUE, Number.MIN_VALUE, Number.EPSILON, 1e-300, 2 ** 32, 2 ** 31 - 1, -(2 ** 31)];
const STRINGS = ['', 'friction', 'mass', 'mass-near', 'cartpole', 'none', 'pushing-running', 'exact-running', 'robot-running',
  'pushing-fixed', 'pushing', 'exact', 'robot', 'fetch', 'servo', 'world', 'robot', 'default', 'paper', 'rocket', '0', '3', 'NaN',
  '{}', '[]', '{"format":"pushwork-policy"}', '{"version":999}', 'x'.repeat(300), 'ü\u0000\ud800', '\u202e'.repeat(50), '#ff0000'];
const KEYS = ['cost', 'config', 'muBelow', 'muAbove', 'masses', 'startNoise', 'drive', 'observation', 'episodes', 'seed', 'budget',
  'budgetEnergy', 'trajectories', 'env', 'task', 'steps', 'preset', 'configuration', 'shaping', 'ppo', 'numEnvs', 'numSteps',
  'minibatchSize', 'updateEpochs', 'learningRate', 'hidden', 'robot', 'boxes', 'x', 'y', 'angle', 'paths', 'labels', 'legend',
  'title', 'accent', 'view', 'xMin', 'xMax', 'yMin', 'yMax', 'variant', 'step', 'episode', 'fixed', 'min', 'max', 'count',
  'mu_below', '__proto__', 'constructor', 'joules', 'energy', ''];

let liveEnv = null; // set below: wasm objects as values too
let livePolicy = null;

function number() {
  return rand() < 0.5 ? int(9) : pick(NUMBERS);
}

function shared() {
  // Cheap in JS, enormous when walked: the same array many times over.
  const inner = new Array(1000 + int(100000)).fill(0.5);
  return new Array(1000 + int(100000)).fill(inner);
}

function object(depth) {
  const o = {};
  for (let i = int(5); i > 0; i--) {
    try {
      o[pick(KEYS)] = value(depth + 1); // `__proto__` may set a hostile prototype
    } catch {
      // a revoked Proxy became the prototype: keep what there is
    }
  }
  return o;
}

function value(depth = 0) {
  const leaf = depth > 3;
  switch (int(leaf ? 6 : 14)) {
    case 0: return pick([undefined, null, true, false]);
    case 1: case 2: return number();
    case 3: return rand() < 0.9 ? pick(STRINGS) : pick(policyTexts.concat([savedTraining, 'y'.repeat(1 << 17)]));
    case 4: return pick([0n, 1n, -1n, 2n ** 64n, Symbol('s'), Symbol.iterator]);
    case 5: return pick([() => 1, function named() { throw new Error('called'); }, class K {}, Math.max]);
    case 6: return Array.from({ length: int(14) }, () => value(depth + 1));
    case 7: {
      const n = pick([0, 4, 8, 12, 16, 1 << 20]);
      const T = pick([Float32Array, Float64Array, Int32Array, Uint8Array]);
      const t = new T(n);
      for (let i = 0; i < Math.min(n, 32); i++) t[i] = rand() < 0.05 ? NaN : rand() * 4 - 2;
      return t;
    }
    case 8: case 9: return object(depth);
    case 10: return mutated(depth);
    case 11: return pick([new Map([[1, 2]]), new Set([1]), new Date(0), /x/g, new Error('e'), Promise.resolve(1), new ArrayBuffer(8),
      new DataView(new ArrayBuffer(8)), Object.create(null), Object.create({ cost: 'none' }), new Array(100001), [1, , 3]]);
    case 12: return hostile();
    default: return pick([liveEnv, livePolicy, freed(), new Proxy([], {}), { length: 1e9 }, deep(40 + int(100)), cyclic()]);
  }
}

/** Values that fight back: throwing getters and Proxy traps, revoked Proxies, huge sharing. */
function hostile() {
  switch (int(6)) {
    case 0: return { get cost() { throw new Error('getter'); } };
    case 1: return new Proxy({}, { ownKeys() { throw new Error('ownKeys'); } });
    case 2: return new Proxy([1, 2], { get() { throw new Error('get'); } });
    case 3: { const r = Proxy.revocable({}, {}); r.revoke(); return r.proxy; }
    case 4: return new Proxy({}, { getPrototypeOf() { throw new Error('proto'); } });
    default: return rand() < 0.5 ? shared() : { ghosts: shared(), masses: shared() };
  }
}

function deep(n) {
  let o = { x: 1 };
  for (let i = 0; i < n; i++) o = { config: o, ppo: [o] };
  return o;
}

function cyclic() {
  const o = { cost: 'none' };
  o.config = o;
  return o;
}

function freed() {
  const e = new m.Env('friction');
  e.free();
  return e;
}

/** A valid object with one field (at any depth) replaced by a random value. */
function mutated(depth) {
  const base = structuredClone(pick(templates()));
  const paths = [];
  const walk = (o, p) => {
    if (o && typeof o === 'object') for (const k of Object.keys(o)) { paths.push([...p, k]); walk(o[k], [...p, k]); }
  };
  walk(base, []);
  if (paths.length === 0) return base;
  const p = pick(paths);
  let o = base;
  for (const k of p.slice(0, -1)) o = o[k];
  if (rand() < 0.2) delete o[p.at(-1)];
  else o[p.at(-1)] = value(depth + 2);
  return base;
}

let cachedTemplates = null;
function templates() {
  if (cachedTemplates) return cachedTemplates;
  const fe = new m.Env('friction');
  const me = new m.Env('mass');
  fe.reset(1);
  cachedTemplates = [
    { cost: 'none', muBelow: 0.3, muAbove: 0.7, masses: [12], startNoise: 0.02, drive: 'servo', observation: 'robot' },
    { config: me.config(), cost: 'exact-running' },
    { episodes: 2, seed: 3, startNoise: 0.05, budget: 40, budgetEnergy: 'exact', trajectories: true, env: { muBelow: 0.25 } },
    { ...smallRecipe(), cost: 'pushing-running', budget: { joules: 30, energy: 'pushing' } },
    { robot: { x: -1.5, y: -0.4, angle: 0.3 }, boxes: [{ x: -0.9, y: -0.4, angle: 0 }] },
    fe.normaliser(),
    { paths: true, labels: false, legend: true, title: 'fuzz', accent: '#c00', view: { xMin: -2, xMax: 2, yMin: -2, yMax: 2 } },
    [[[0, 0], [1, 1]], [[0.5, 0.5]]],
  ];
  fe.free();
  me.free();
  return cachedTemplates;
}

// ------------------------------------------------------------------ the calls
/** Every exported function, static and method, found from the module itself. */
function surface() {
  const fns = [];
  const classes = [];
  for (const [name, x] of Object.entries(m)) {
    if (typeof x !== 'function' || name === 'default' || name === 'initSync') continue;
    if (/^[A-Z]/.test(name)) classes.push([name, x]);
    else fns.push(name);
  }
  const statics = [];
  const methods = [];
  for (const [name, C] of classes) {
    for (const k of Object.getOwnPropertyNames(C)) {
      if (typeof C[k] === 'function' && !['length', 'name', 'prototype', '__wrap'].includes(k) && !k.startsWith('__')) statics.push([name, k]);
    }
    for (const k of Object.getOwnPropertyNames(C.prototype)) {
      if (k !== 'constructor' && k !== 'free' && !k.startsWith('__') && typeof C.prototype[k] === 'function') methods.push([name, k]);
    }
  }
  return { fns, classes, statics, methods };
}

/** Receivers for methods: small, valid objects of each class (Renderer needs a canvas: none in Node). */
function receivers() {
  const env = new m.Env(pick(['friction', 'mass']));
  env.reset(int(5));
  const policy = new m.Policy(pick(policyTexts));
  const trainer = new m.Trainer(smallRecipe());
  return { Env: env, Policy: policy, Trainer: trainer };
}

/** An argument for a call: mostly random, sometimes a sensible value so that calls get deeper. */
function arg(i) {
  if (rand() < 0.25) {
    return pick([int(4), 'friction', 'mass', 'none', liveEnv, livePolicy, undefined, pick(templates()),
      liveEnv && liveEnv.observation(), liveEnv && Array.from(liveEnv.observation()), i === 0 ? pick(policyTexts) : int(3)]);
  }
  return value();
}

/** Calls `f`, and checks that it returned or threw a proper Error. */
function check(label, f) {
  let result;
  try {
    result = f();
  } catch (e) {
    assert.ok(e instanceof Error, `${label}: threw a non-Error ${String(e)}`);
    assert.ok(!(e instanceof WebAssembly.RuntimeError), `${label}: trapped: ${e.message}`);
    assert.ok(typeof e.message === 'string' && e.message.length > 0, `${label}: an Error without a message`);
    assert.ok(!/unreachable|out of bounds|recursive use|null pointer passed|already borrowed/i.test(e.message) || /null pointer passed/.test(e.message) && label.includes('freed'),
      `${label}: ${e.message}`);
    return { threw: e };
  }
  return { result };
}

const describe = (args) => args.map((a) => {
  if (typeof a === 'string') return JSON.stringify(a.length > 40 ? a.slice(0, 40) + '...' : a);
  if (typeof a === 'bigint') return `${a}n`;
  if (typeof a === 'symbol' || typeof a === 'function') return typeof a;
  try {
    if (a && typeof a === 'object') return Array.isArray(a) ? `array(${a.length})` : a.constructor ? a.constructor.name : 'object';
    return String(a);
  } catch {
    return 'a hostile object';
  }
}).join(', ');

test('every exported call returns or throws an Error for random values of every type', { timeout: 20 * 60 * 1000 }, () => {
  const { fns, classes, statics, methods } = surface();
  const names = [...fns, ...classes.map(([n]) => `new ${n}`), ...statics.map(([c, k]) => `${c}.${k}`), ...methods.map(([c, k]) => `${c}#${k}`)];
  console.log(`fuzzing ${names.length} calls (seed ${SEED}, ${CALLS} calls): ${names.join(' ')}`);
  assert.ok(names.includes('Env.fromPolicy') && names.includes('Env#step') && names.includes('evaluatePolicy'));
  let r = receivers();
  liveEnv = r.Env;
  livePolicy = r.Policy;
  const counts = { returned: 0, threw: 0 };
  const started = performance.now();
  for (let i = 0; i < CALLS; i++) {
    const args = Array.from({ length: int(5) }, (_, j) => arg(j));
    const kind = int(4);
    let label;
    let out;
    if (kind === 0) {
      const name = pick(fns);
      label = `${name}(${describe(args)})`;
      out = check(label, () => m[name](...args));
    } else if (kind === 1) {
      const [name, C] = pick(classes);
      label = `new ${name}(${describe(args)})`;
      out = check(label, () => new C(...args));
      if (out.result && out.result.free) out.result.free();
    } else if (kind === 2 && statics.length) {
      const [c, k] = pick(statics);
      label = `${c}.${k}(${describe(args)})`;
      out = check(label, () => m[c][k](...args));
      if (out.result && out.result.free) out.result.free();
    } else {
      const [c, k] = pick(methods);
      const self = r[c];
      if (!self) continue; // no receiver in Node (Renderer)
      label = `${c}#${k}(${describe(args)})`;
      out = check(label, () => self[k](...args));
      if (out.result && typeof out.result === 'object' && out.result.free && out.result !== self) out.result.free();
    }
    counts[out.threw ? 'threw' : 'returned']++;
    // The objects called on stay usable (a throw must not leave them borrowed).
    let broken = null;
    try {
      r.Env.isOver();
      r.Env.observation();
      r.Policy.task();
      r.Trainer.steps();
    } catch (e) {
      broken = e;
    }
    assert.ok(!broken, `after ${label} (which ${out.threw ? `threw ${out.threw.message}` : 'returned'}): ${broken && broken.message}`);
    if (i % 200 === 199) {
      for (const x of Object.values(r)) x.free();
      r = receivers();
      liveEnv = r.Env;
      livePolicy = r.Policy;
    }
  }
  const seconds = (performance.now() - started) / 1000;
  console.log(`${counts.returned} returned, ${counts.threw} threw Errors, in ${seconds.toFixed(1)} s`);
  assert.ok(counts.threw > CALLS / 4 && counts.returned > CALLS / 20, 'the fuzz reaches both outcomes');
});

test('calls on freed objects and with foreign objects throw Errors', () => {
  const env = new m.Env('friction');
  env.free();
  for (const f of [() => env.step(0), () => env.reset(0), () => m.Env.fromPolicy(env), () => m.evaluatePolicy({ __wbg_ptr: 0 })]) {
    assert.throws(f, (e) => e instanceof Error && !(e instanceof WebAssembly.RuntimeError) && e.message.length > 0);
  }
});

test('a sampled evaluation draws repeatably from the policy and records the actions it played', () => {
  const policy = new m.Policy(readFileSync(path.join(ROOT, 'web', 'policies', 'mass-aware.json'), 'utf8'));
  const opts = { episodes: 3, seed: 31, startNoise: 0, scenes: 'random', sceneSeed: 77, trajectories: true };
  const greedy = m.evaluatePolicy(policy, opts);
  const sampled = m.evaluatePolicy(policy, { ...opts, sampled: true });
  assert.deepEqual(m.evaluatePolicy(policy, { ...opts, sampled: true }), sampled, 'the same seed, the same draws');
  for (const r of [greedy, sampled]) for (const e of r.runs) assert.equal(e.actions.length, e.summary.steps);
  assert.notDeepEqual(sampled.runs.map((e) => e.actions), greedy.runs.map((e) => e.actions));
  // Replayed in an env of the same scene and seed, the recorded actions give the same episode.
  const e = sampled.runs[0];
  const env = new m.Env('mass', { config: e.scene, cost: 'none' });
  env.reset(opts.seed);
  for (const a of e.actions) env.step(a);
  assert.deepEqual(env.episode().summary, e.summary);
  assert.throws(() => m.evaluatePolicy(policy, { ...opts, sampled: 'yes' }), (err) => err instanceof Error && /sampled/.test(err.message));
  policy.free();
  env.free();
});

test('detourGain evaluates over the drawn friction scenes where a detour along the slippery band pays, and only there', () => {
  const policy = new m.Policy(readFileSync(path.join(ROOT, 'web', 'policies', 'friction-aware.json'), 'utf8'));
  const r = m.evaluatePolicy(policy, { episodes: 3, startNoise: 0, scenes: 'random', sceneSeed: 55, detourGain: 1.3 });
  for (const e of r.runs) {
    assert.ok(e.slipperyReachesGoal && e.straightEnergy >= 1.3 * e.summary.leastEnergy, JSON.stringify(e.summary));
  }
  const refused = (opts, re) => assert.throws(() => m.evaluatePolicy(policy, opts), (e) => e instanceof Error && re.test(e.message), JSON.stringify(opts));
  refused({ episodes: 1, detourGain: 1.3 }, /detourGain: needs scenes: "random"/);
  refused({ episodes: 1, scenes: 'random', detourGain: 0.5 }, /detourGain: 1 to 10/);
  refused({ episodes: 1, scenes: 'random', detourGain: 'far' }, /detourGain/);
  policy.free();
});

test('an option at fault is named by its path, at any depth, also inside a tagged option', () => {
  const says = (f, text) => assert.throws(f, (e) => e instanceof Error && e.message.startsWith(text), `${f}: ${text}`);
  const trainer = (budgetRule) => () => new m.Trainer({ task: 'friction', drawnScenes: true, observation: 'scene', budgetRule });
  says(trainer({ kind: 'joules', joules: 90, factor: 2 }), 'invalid trainer options: budgetRule: unknown field `factor` for kind `joules`');
  says(trainer({ kind: 'joules' }), 'invalid trainer options: budgetRule: missing field `joules`');
  says(trainer({ kind: 'drawn', noneShare: 0.2, factor: 1.5 }), 'invalid trainer options: budgetRule: `factor` of kind `drawn` must be a range');
  says(trainer({ kind: 'joules', joules: 'x' }), 'invalid trainer options: budgetRule.joules: invalid type');
  const config = new m.Env('friction').config();
  const scene = (edit) => () => { const c = structuredClone(config); edit(c); return new m.Env('friction', { config: c }); };
  says(scene((c) => { c.reward.sucess = 5; }), 'invalid env options: config.reward: unknown field `sucess`, expected one of');
  says(scene((c) => { c.goal.radius = 1; }), 'invalid env options: config.goal: unknown field `radius` for kind `region`, expected `region`');
  says(scene((c) => { c.reward = { kind: 'episode-cost', success: 100, push: -0.5 }; }), 'invalid env options: config.reward: unknown field `push` for kind `episode-cost`');
  says(scene((c) => { c.layout = { kind: 'turned' }; }), 'invalid env options: config.layout: missing field `headings`');
  says(scene((c) => { c.layout = { kind: 'sideways' }; }), 'invalid env options: config.layout.kind: unknown variant `sideways`');
  says(scene((c) => { delete c.room.xMax; }), 'invalid env options: config.room: missing field `xMax`');
});

test('documented limits: sizes and counts are refused before work starts', () => {
  const t0 = performance.now();
  const refused = (f, re) => assert.throws(f, (e) => e instanceof Error && re.test(e.message), String(f));
  const c = m.constants();
  refused(() => m.rolloutDigest('friction', 'none', 0, c.maxStepsPerCall + 1), /steps/);
  refused(() => m.benchEnv('friction', 1e9, 0), /steps/);
  refused(() => m.rolloutDigest('friction', 'none', 2 ** 53, 1), /seed/);
  const p = new m.Policy(policyTexts.at(-1));
  refused(() => m.evaluatePolicy(p, { episodes: c.maxEvalEpisodes + 1 }), /episodes/);
  refused(() => m.evaluatePolicy(p, { seed: -1 }), /seed/);
  refused(() => m.evaluatePolicy(p, { seed: NaN }), /seed|finite/);
  refused(() => m.evaluatePolicy(p, { seed: 2 ** 53 }), /seed/);
  refused(() => m.evaluatePolicy(p, { startNoise: 1e9 }), /startNoise/);
  refused(() => new m.Trainer({ steps: 1e12 }), /steps/);
  refused(() => new m.Trainer({ ppo: { numEnvs: 1024, numSteps: 1024 } }), /numEnvs x numSteps/);
  refused(() => new m.Trainer({ ppo: { updateEpochs: 1000, hidden: [1024, 1024, 1024] } }), /multiply-adds/);
  refused(() => new m.Trainer({ seed: -1 }), /seed/);
  const t = new m.Trainer(smallRecipe());
  refused(() => t.run(c.maxUpdatesPerRun + 1), /updates/);
  refused(() => t.run(NaN), /updates/);
  const env = new m.Env('mass');
  for (const s of [NaN, -1, 1.5, 2 ** 53, Infinity, '1', 1n]) refused(() => env.reset(s), /seed/);
  refused(() => env.reset(0, 1e7), /configuration/);
  refused(() => new m.Env('friction', { masses: shared() }), /values|elements/);
  refused(() => new m.Env('friction', deep(100)), /nested/);
  refused(() => new m.Env('friction', cyclic()), /nested/);
  refused(() => new m.Policy('p'.repeat(c.maxPolicyBytes + 1)), /limit/);
  refused(() => m.Trainer.resume('p'.repeat(c.maxCheckpointBytes + 1)), /limit/);
  refused(() => new m.Env('x'.repeat(1 << 20)), /name/);
  refused(() => p.act(new Float32Array(1 << 24)), /observation/);
  assert.ok(performance.now() - t0 < 20000, 'refusals are quick');
});

test('the module still works afterwards: golden digests and a fresh Env', () => {
  assert.equal(m.rolloutDigest('friction', 'pushing-running', 7, 3000), GOLDEN.friction);
  assert.equal(m.rolloutDigest('mass', 'pushing-running', 7, 3000), GOLDEN.mass);
  assert.equal(envDigest(), digestBefore);
  const env = m.Env.fromPolicy(new m.Policy(policyTexts[0]));
  const policy = new m.Policy(policyTexts[0]);
  env.reset(3);
  let s;
  for (let i = 0; i < 50; i++) s = env.step(policy.act(env.observation()));
  assert.equal(typeof s.reward, 'number');
});
