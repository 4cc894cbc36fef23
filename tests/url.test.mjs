// web/url.js under Node: the scene in the URL's hash round-trips, every bad parameter is named
// and the rest kept, random strings never throw, and what a link may carry is what the engine
// accepts (its ranges from `constants()`). Run: (cd tests && node --test url.test.mjs).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { defaultScene, engineFacts } from '../web/lab.js';
import { fromHash, toHash } from '../web/url.js';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const PKG = path.resolve(process.env.PUSHWORK_PKG || path.join(ROOT, 'pkg'));
const wasm = await import(path.join(PKG, 'pushwork.js'));
wasm.initSync({ module: readFileSync(path.join(PKG, 'pushwork_bg.wasm')) });
const facts = engineFacts(wasm);

test('a scene round-trips through the hash', () => {
  const scene = {
    ...defaultScene('mass'),
    seed: 17,
    configuration: 5,
    edits: { muBelow: 0.35, muAbove: 7.5, masses: [200, 10], drive: 'servo' },
    placement: { robot: { x: 0.1, y: -0.2, angle: 1.25 }, boxes: [{ x: 0.7, y: 0.7, angle: 0 }, { x: 0.7, y: -0.7, angle: -0.5 }] },
    goal: { x: 0.25, y: -0.125 },
  };
  const r = fromHash(`#${toHash(scene, ['mass-none', 'keyboard'])}`, facts);
  assert.deepEqual(r.problems, []);
  assert.deepEqual(r.policies, ['mass-none', 'keyboard']);
  assert.deepEqual(r.scene, { ...scene });
  const region = { ...defaultScene('friction'), goal: { xMin: 1, yMin: 0.5, xMax: 3, yMax: 2.5 } };
  assert.deepEqual(fromHash(toHash(region, [null, null]), facts).scene.goal, region.goal);
});

test('a default scene writes a short hash, and reading an empty hash gives nothing', () => {
  assert.equal(toHash(defaultScene('friction'), [null, null]), 'task=friction');
  assert.deepEqual(fromHash('', facts), { scene: { edits: {} }, policies: [null, null], budgets: [null, null], problems: [] });
});

test('each bad parameter is named, and the good ones are kept', () => {
  const r = fromHash('#task=nope&seed=-1&config=x&muBelow=abc&muAbove=0.5&masses=1,2,3,4,5,6,7,8,9&drive=warp&robot=1,2&boxes=1,2,3&goal=1', facts);
  const text = r.problems.join(' | ');
  for (const name of ['task', 'seed', 'config', 'muBelow', 'masses', 'drive', 'robot', 'goal']) assert.match(text, new RegExp(`${name}:`), text);
  assert.equal(r.scene.task, undefined);
  assert.equal(r.scene.edits.muAbove, 0.5);
  assert.equal(r.scene.placement, undefined);
});

test('a link takes the mu and the masses the engine takes, and refuses what it refuses', () => {
  const { mu, mass } = facts;
  const takes = (hash) => fromHash(hash, facts).problems.length === 0;
  for (const v of [mu.min, 0.2, 7, mu.max]) assert.ok(takes(`#task=friction&muBelow=${v}`), `muBelow=${v}`);
  for (const v of [mu.min - 0.01, mu.max + 0.01, 'NaN', 'Infinity', '']) assert.ok(!takes(`#task=friction&muBelow=${v}`), `muBelow=${v}`);
  for (const m of [mass.min, 10, mass.max]) assert.ok(takes(`#task=mass&masses=${m},10`), `masses=${m},10`);
  for (const m of [0, 0.05, mass.max + 1, -3]) assert.ok(!takes(`#task=mass&masses=${m},10`), `masses=${m},10`);
  // A task's links carry that task's count of masses and configurations.
  assert.ok(!takes('#task=mass&masses=10'));
  assert.ok(!takes('#task=friction&masses=10,10'));
  assert.ok(takes(`#task=mass&config=${facts.configurations.mass - 1}`));
  assert.ok(!takes(`#task=mass&config=${facts.configurations.mass}`));
  for (const d of facts.drives) assert.ok(takes(`#drive=${d}`));
});

test('random strings never throw, and each problem names a parameter', () => {
  let a = 12345;
  const rand = () => {
    a = (a * 1103515245 + 12345) % 2 ** 31;
    return a / 2 ** 31;
  };
  const alphabet = 'task=seed&config=muBelow=muAbove=masses=drive=robot=boxes=goal=a=b=,;.-0123456789eE%#nope fetch mass friction';
  for (let i = 0; i < 2000; i++) {
    const n = Math.floor(rand() * 80);
    let s = '';
    for (let k = 0; k < n; k++) s += alphabet[Math.floor(rand() * alphabet.length)];
    const r = fromHash(s, facts);
    for (const p of r.problems) assert.match(p, /^[a-zA-Z]+(\[\d+\])?( and boxes)?:/, `${s}: ${p}`);
    assert.ok(Array.isArray(r.policies) && r.policies.length === 2);
  }
});

test("the panes' budgets round-trip, and a budget the knob does not offer is named", () => {
  const scene = defaultScene('friction');
  const r = fromHash(`#${toHash(scene, ['mass-aware', 'mass-aware'], ['1.3x', 'none'])}`, facts);
  assert.deepEqual(r.problems, []);
  assert.deepEqual(r.budgets, ['1.3x', 'none']);
  assert.deepEqual(fromHash(`#${toHash(scene, ['a', 'b'])}`, facts).budgets, [null, null]);
  const bad = fromHash('#task=friction&budgetA=0.5x&budgetB=90J', facts);
  assert.deepEqual(bad.budgets, [null, null]);
  assert.equal(bad.problems.length, 2);
  assert.match(bad.problems[0], /budgetA.*0\.5x/);
});
