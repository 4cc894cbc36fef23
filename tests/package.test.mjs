// The npm package as a user gets it: `npm pack` of pkg/ (built by scripts/package.sh), the
// tarball installed into a scratch folder, a shipped policy run from it under Node through the
// `pushwork/node` entry, the `exports` map resolved, and the TypeScript types checked with tsc
// (strict) against real objects the module returned: every returned object is written as a typed
// literal, so a key the types lack, or one they require that the module does not give, fails.
// Run: scripts/package.sh && (cd tests && node --test package.test.mjs)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync, existsSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { prerequisite } from './prerequisite.mjs';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const PKG = path.join(ROOT, 'pkg');
// PUSHWORK_TSC: another tsc (prerequisite.test.mjs points it at nothing to hide TypeScript).
const TSC = process.env.PUSHWORK_TSC || path.join(ROOT, 'tests', 'node_modules', 'typescript', 'bin', 'tsc');
const typescript = prerequisite(existsSync(TSC), `TypeScript's tsc (${TSC})`, 'run `npm ci` in tests/ (./test.sh does)');
let tmp;
let app;
let packed;

const run = (cmd, args, cwd) => execFileSync(cmd, args, { cwd, encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });

before(() => {
  const pj = JSON.parse(readFileSync(path.join(PKG, 'package.json'), 'utf8'));
  assert.ok(pj.exports, 'pkg/ is not the packaged build: run scripts/package.sh first');
  tmp = mkdtempSync(path.join(os.tmpdir(), 'pushwork-pack-'));
  packed = JSON.parse(run('npm', ['pack', '--json', '--pack-destination', tmp], PKG))[0];
  app = path.join(tmp, 'app');
  run('mkdir', ['-p', app]);
  writeFileSync(path.join(app, 'package.json'), JSON.stringify({ name: 'app', private: true, type: 'module' }));
  run('npm', ['install', '--no-audit', '--no-fund', '--offline', path.join(tmp, packed.filename)], app);
});

after(() => {
  if (tmp && !process.env.KEEP) rmSync(tmp, { recursive: true, force: true });
});

test('the tarball holds the module, the Node entry, types, README, LICENSE and the policies', () => {
  const files = packed.files.map((f) => f.path);
  for (const f of ['package.json', 'README.md', 'LICENSE', 'pushwork.js', 'pushwork_bg.wasm', 'pushwork.d.ts', 'node.js', 'node.d.ts', 'policies/index.json']) {
    assert.ok(files.includes(f), `${f} is in the tarball (${files.join(' ')})`);
  }
  const policies = files.filter((f) => f.startsWith('policies/') && f !== 'policies/index.json');
  assert.ok(policies.length >= 1, 'at least one shipped policy');
  const wasm = packed.files.find((f) => f.path === 'pushwork_bg.wasm').size;
  console.log(`tarball ${packed.filename}: ${packed.size} bytes packed, ${packed.unpackedSize} unpacked, wasm ${wasm} bytes, ${policies.length} policies`);
  const pj = JSON.parse(readFileSync(path.join(app, 'node_modules', 'pushwork', 'package.json'), 'utf8'));
  assert.equal(pj.type, 'module');
  assert.ok(pj.exports['.'] && pj.exports['./node'] && pj.exports['./policies/*']);
  assert.match(readFileSync(path.join(app, 'node_modules', 'pushwork', 'LICENSE'), 'utf8'), /MIT License[\s\S]*Apache License/);
});

test('a shipped policy plays from the installed package under Node (pushwork/node)', () => {
  writeFileSync(path.join(app, 'play.mjs'), `
import { Env, loadPolicy, policyIndex, constants, rolloutDigest } from 'pushwork/node';
import init from 'pushwork';                        // the web entry resolves too (no init needed here)
import pj from 'pushwork/package.json' with { type: 'json' };
import { existsSync } from 'node:fs';
const index = policyIndex();
const out = { version: pj.version, constants: constants().version, init: typeof init, episodes: [] };
for (const [task, t] of Object.entries(index.tasks)) {
  for (const p of t.policies) {
    if (!existsSync(new URL('./node_modules/pushwork/policies/' + p.file, import.meta.url))) continue;
    const policy = loadPolicy(p.id);
    const env = Env.fromPolicy(policy);
    env.reset(1);
    let s;
    do s = env.step(policy.act(env.observation())); while (!s.terminated && !s.truncated);
    const e = env.episode().summary;
    out.episodes.push({ task, id: p.id, policyTask: policy.task(), steps: e.steps, success: e.success, energy: e.pushingEnergy });
  }
}
out.digest = rolloutDigest('friction', 'pushing-running', 7, 3000);
try { loadPolicy('../../etc/passwd'); } catch (e) { out.refused = e.message; }
console.log(JSON.stringify(out));
`);
  const out = JSON.parse(run('node', ['play.mjs'], app));
  console.log(JSON.stringify(out.episodes));
  assert.equal(out.version, out.constants);
  assert.equal(out.init, 'function');
  assert.equal(out.digest, 'f2665cf197d585b1');
  assert.match(out.refused, /invalid policy id/);
  assert.ok(out.episodes.length >= 1, 'at least one policy played');
  for (const e of out.episodes) assert.ok(e.steps > 0 && e.policyTask.length > 0, JSON.stringify(e));
  assert.ok(out.episodes.some((e) => e.success), 'some shipped policy succeeds from seed 1');
});

test('the TypeScript types match the objects the module returns (tsc --strict)', { skip: typescript.skip }, () => {
  typescript.check();
  // Real objects, written as typed literals.
  writeFileSync(path.join(app, 'samples.mjs'), `
import { Env, Policy, Trainer, evaluatePolicy, constants, loadPolicy, policyIndex } from 'pushwork/node';
const T = {};
const fe = new Env('friction'), me = new Env('mass', { cost: 'exact-running', masses: [12, 40] });
fe.reset(0); me.reset(2, 3);
T.StepResult = [fe.step(0), me.step(0)];
for (let i = 0; i < 30; i++) { fe.step(0); me.step(0); }
T.Episode = [fe.episode(), me.episode()];
T.TaskConfig = [fe.config(), me.config(), Env.fromPolicy(loadPolicy('friction-aware')).config()];
T.Normaliser = [fe.normaliser(), me.normaliser()];
T.Constants = [constants()];
const tr = new Trainer({ task: 'friction', steps: 256, budget: 50, ppo: { numEnvs: 2, numSteps: 64, minibatchSize: 64, updateEpochs: 1 } });
T.Progress = [tr.run(2)];
T.Recipe = [tr.recipe()];
const p = tr.policy();
T.Budget = [p.budget()];
T.EvalReport = [evaluatePolicy(p, { episodes: 2, trajectories: true }), evaluatePolicy(loadPolicy(policyIndex().tasks.mass?.policies[0]?.id ?? 'mass-none'), { episodes: 2 })];
T.PolicyNames = [p.names()];
T.PolicyIndex = [policyIndex()];
const lines = ["import type { StepResult, Episode, TaskConfig, Normaliser, Constants, Progress, Recipe, Budget, EvalReport, Policy, PolicyIndex } from 'pushwork/node';",
  "type PolicyNames = ReturnType<Policy['names']>;"];
for (const [type, xs] of Object.entries(T)) xs.forEach((x, i) => lines.push('export const ' + type + i + ': ' + type + ' = ' + JSON.stringify(x) + ';'));
console.log(lines.join('\\n'));
`);
  writeFileSync(path.join(app, 'samples.ts'), run('node', ['samples.mjs'], app));
  // The API as a TypeScript user writes it: optional arguments may be left out; results are typed.
  writeFileSync(path.join(app, 'use.ts'), `
import { Env, Policy, Trainer, evaluatePolicy, constants, loadPolicy, rolloutDigest } from 'pushwork/node';
import init, { Renderer, type RenderOptions, type StepInfo } from 'pushwork';
const env: Env = new Env('friction');
const obs: Float32Array = env.reset();
env.reset(3, undefined);
const policy: Policy = loadPolicy('friction-none');
const s = env.step(policy.act(obs));
const info: StepInfo = s.info;
const energy: number = info.pushingEnergy + env.episode().summary.pushingEnergy;
const fromPolicy: Env = Env.fromPolicy(policy);
const cfg = fromPolicy.config();
const kind: 'fixed' | 'turned' | 'random-turn' | 'drawn' = cfg.layout.kind;
const report = evaluatePolicy(policy);
const rate: number = report.successRate;
const t = new Trainer();
const progress = t.run(1);
const done: boolean = progress.done;
const c = constants();
const max: number = c.maxSeed;
const d: string = rolloutDigest('mass', 'none', 0, 10);
const opts: RenderOptions = { paths: false, title: 'x' };
const r: typeof Renderer = Renderer;
const i: typeof init = init;
export { energy, kind, rate, done, max, d, opts, r, i };
`);
  writeFileSync(path.join(app, 'tsconfig.json'), JSON.stringify({
    compilerOptions: { strict: true, noEmit: true, target: 'es2022', module: 'node16', moduleResolution: 'node16', lib: ['es2022', 'dom', 'esnext.disposable'], skipLibCheck: false, resolveJsonModule: true },
    files: ['samples.ts', 'use.ts'],
  }));
  let out = '';
  try {
    out = run('node', [TSC, '-p', 'tsconfig.json'], app);
  } catch (e) {
    out = (e.stdout || '') + (e.stderr || '');
    assert.fail(`tsc found type errors:\n${out.slice(0, 4000)}`);
  }
  const dts = readFileSync(path.join(app, 'node_modules', 'pushwork', 'pushwork.d.ts'), 'utf8');
  assert.ok(!/\bany\b/.test(dts.replace(/\/\*[\s\S]*?\*\//g, '').replace(/\/\/.*$/gm, '')), 'no `any` in pushwork.d.ts');
});
