// web/lab.js under Node, on the real engine (pkg/, built by scripts/package.sh): what the lab
// takes from the engine, its checks against what the engine accepts, the scene's config, the
// catalogue, and two panes stepped, replayed and dragged exactly. Run: (cd tests && node --test
// lab.test.mjs url.test.mjs).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import {
  BUDGET_FACTORS, Catalogue, KEYBOARD, Lab, TASK_LABELS, checkEdits, configurationCount, defaultScene, editOptions,
  engineFacts, fixedScene, sceneConfig, taskOrder,
} from '../web/lab.js';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const PKG = path.resolve(process.env.PUSHWORK_PKG || path.join(ROOT, 'pkg'));
const wasm = await import(path.join(PKG, 'pushwork.js'));
wasm.initSync({ module: readFileSync(path.join(PKG, 'pushwork_bg.wasm')) });
const facts = engineFacts(wasm);
const policy = (id) => readFileSync(path.join(ROOT, 'web', 'policies', `${id}.json`), 'utf8');

/** Whether the engine takes these edits for a task (it throws an Error naming the field if not). */
function engineTakes(task, edits) {
  try {
    new wasm.Env(task, edits).free();
    return true;
  } catch (e) {
    assert.ok(e instanceof Error && e.message.length > 0);
    return false;
  }
}

/** The lab's tasks each shipped policy is listed in (web/policies/index.json). */
const INDEX = JSON.parse(readFileSync(path.join(ROOT, 'web', 'policies', 'index.json'), 'utf8'));
const listedIn = (id) => Object.keys(INDEX.tasks).filter((t) => INDEX.tasks[t].policies.some((q) => q.id === id));

function newLab(ids = ['friction-budget-90', 'friction-none']) {
  const catalogue = new Catalogue(wasm, facts);
  for (const id of new Set(ids)) catalogue.add({ id, text: policy(id), label: id, origin: 'shipped', tasks: listedIn(id) });
  const lab = new Lab(wasm, catalogue);
  lab.panes.forEach((p, i) => {
    p.policyId = ids[i];
  });
  return lab;
}

const frame = (lab, i = 0) => Array.from(lab.panes[i].env.frame());

test('the facts are the engine constants: tasks, actions, the stop action, drives, the start noise', () => {
  const c = wasm.constants();
  assert.deepEqual(facts.tasks, c.tasks.map((t) => t.name));
  assert.equal(facts.actions.length, c.actions.length);
  assert.equal(facts.stop, c.stopAction);
  assert.equal(facts.actions[facts.stop], 'stop');
  assert.deepEqual(facts.drives, c.drives);
  assert.equal(facts.startNoise, c.startNoise);
  for (const t of facts.tasks) assert.equal(facts.boxes[t], new wasm.Env(t).config().boxes.length);
  // The lab shows every task the engine has, each once.
  assert.deepEqual([...taskOrder(facts)].sort(), [...facts.tasks].sort());
  for (const t of Object.keys(TASK_LABELS)) assert.ok(facts.tasks.includes(t), `the lab names a task the engine lacks: ${t}`);
});

test('the edit ranges the engine exports are what it accepts: each end taken, just beyond refused', () => {
  const { mu, mass } = facts;
  assert.ok(engineTakes('friction', { muBelow: mu.min }) && engineTakes('friction', { muBelow: mu.max }));
  assert.ok(!engineTakes('friction', { muBelow: mu.min - 1e-6 }) && !engineTakes('friction', { muBelow: mu.max + 1e-6 }));
  assert.ok(engineTakes('mass', { masses: [mass.min, mass.max] }));
  assert.ok(!engineTakes('mass', { masses: [mass.min - 1e-6, 10] }) && !engineTakes('mass', { masses: [10, mass.max + 1e-6] }));
});

test('checkEdits refuses exactly what the engine refuses (mu, masses, drives)', () => {
  const cases = [];
  for (const v of [-1, -0.01, 0, 0.2, 4.99, 5, 5.01, 7, 10, 10.01, 50, NaN, Infinity]) cases.push(['friction', { muBelow: v }], ['friction', { muAbove: v }]);
  for (const m of [-1, 0, 0.01, 0.05, 0.1, 0.5, 10, 999, 1000, 1000.5, NaN]) cases.push(['mass', { masses: [m, 10] }], ['mass-near', { masses: [50, m] }]);
  cases.push(['mass', { masses: [10] }], ['mass', { masses: [10, 10, 10] }], ['friction', { masses: [10, 10] }]);
  for (const d of facts.drives.concat(['warp', ''])) cases.push(['friction', { drive: d }]);
  const disagree = [];
  for (const [task, edits] of cases) {
    const boxes = new wasm.Env(task).config().boxes.length;
    const lab = checkEdits(edits, boxes, facts).length === 0;
    const engine = engineTakes(task, editOptions(edits));
    if (lab !== engine) disagree.push(`${task} ${JSON.stringify(edits)}: lab ${lab ? 'takes' : 'refuses'}, engine ${engine ? 'takes' : 'refuses'}`);
  }
  assert.deepEqual(disagree, []);
  // Each problem names its field.
  assert.match(checkEdits({ muBelow: 11 }, 1, facts).join(), /mu below.*0 to 10/);
  assert.match(checkEdits({ masses: [0.05, 10] }, 2, facts).join(), /mass.*0\.1 to 1000/);
});

test('the scene config: an undragged start is jittered by the engine start noise, a dragged one is exact', () => {
  const base = {};
  const cfg = sceneConfig(wasm, defaultScene('friction'), base, facts.startNoise);
  assert.equal(cfg.startNoise, facts.startNoise);
  const placement = { robot: { x: -2, y: -1, angle: 0.5 }, boxes: [{ x: -1, y: -1, angle: 0 }] };
  const dragged = sceneConfig(wasm, { ...defaultScene('friction'), placement }, base, facts.startNoise);
  assert.equal(dragged.startNoise, 0);
  assert.deepEqual(dragged.robotStart, placement.robot);
  assert.equal(dragged.layout.kind, 'fixed');
  const moved = sceneConfig(wasm, { ...defaultScene('mass'), goal: { x: 0.3, y: -0.2 } }, base, facts.startNoise);
  assert.deepEqual(moved.goal.centre, [0.3, -0.2]);
  assert.equal(configurationCount(sceneConfig(wasm, defaultScene('mass'), base)), facts.configurations.mass);
  assert.equal(configurationCount(sceneConfig(wasm, defaultScene('mass-near'), base)), facts.configurations['mass-near']);
});

test('the seed picks the live start: different seeds, different starts; the same seed, the same start', () => {
  for (const task of ['friction', 'mass-near', 'mass']) {
    const lab = newLab();
    lab.scene = defaultScene(task);
    lab.panes.forEach((p) => {
      p.policyId = KEYBOARD;
    });
    const starts = [];
    for (const seed of [0, 1, 2, 3, 123456]) {
      lab.scene.seed = seed;
      lab.rebuild();
      starts.push(frame(lab).map((x) => x.toFixed(5)).join());
      assert.deepEqual(frame(lab, 0), frame(lab, 1), 'both panes start alike');
    }
    assert.equal(new Set(starts).size, starts.length, `${task}: ${starts.join(' | ')}`);
    lab.scene.seed = 2;
    lab.rebuild();
    assert.equal(frame(lab).map((x) => x.toFixed(5)).join(), starts[2]);
  }
});

test('the catalogue: shipped policies by task, fresh ids that never overwrite, a foreign task refused', () => {
  const c = new Catalogue(wasm, facts);
  c.add({ id: 'friction-none', text: policy('friction-none'), label: 'no cost', origin: 'shipped' });
  c.add({ id: 'mass-none', text: policy('mass-none'), label: 'no cost', origin: 'shipped' });
  assert.deepEqual(c.forTask('friction').map((e) => e.id), ['friction-none']);
  assert.equal(c.get('mass-none').task, 'mass');
  assert.equal(c.get('nope'), null);
  const a = c.nextId('imported');
  const b = c.nextId('imported');
  assert.notEqual(a, b);
  c.add({ id: a, text: policy('friction-none'), label: 'x', origin: 'imported' });
  c.add({ id: b, text: policy('friction-none'), label: 'y', origin: 'imported' });
  assert.equal(c.forTask('friction').length, 3);
  const narrow = new Catalogue(wasm, { ...facts, tasks: ['friction'] });
  assert.throws(() => narrow.add({ id: 'm', text: policy('mass-none'), label: 'm', origin: 'shipped' }), /task "mass".*does not offer/);
  assert.throws(() => c.add({ id: 'bad', text: '{"format": "nope"', label: 'bad', origin: 'imported' }), Error);
  assert.equal(c.get('bad'), null);
});

test('two panes step together; Back and seeking replay the episode exactly', () => {
  const lab = newLab();
  lab.rebuild();
  const poses = [frame(lab, 1)];
  for (let k = 0; k < 15; k++) {
    lab.step();
    poses.push(frame(lab, 1));
  }
  assert.equal(lab.t, 15);
  assert.equal(lab.recorded, 15);
  assert.equal(lab.shown(lab.panes[0]).length, 15);
  lab.stepBack();
  assert.equal(lab.t, 14);
  assert.deepEqual(frame(lab, 1), poses[14]);
  lab.seek(4);
  assert.deepEqual(frame(lab, 1), poses[4]);
  assert.equal(lab.recorded, 15, 'seeking back keeps the history');
  lab.seek(15);
  assert.deepEqual(frame(lab, 1), poses[15]);
  lab.seek(99);
  assert.equal(lab.t, 15);
  // Each recorded step has the policy's probabilities, which sum to 1, and the greedy action.
  for (const [k, probs] of lab.panes[0].probabilities.entries()) {
    assert.ok(Math.abs(probs.reduce((a, b) => a + b, 0) - 1) < 1e-4);
    assert.equal(lab.panes[0].actions[k], probs.indexOf(Math.max(...probs)));
  }
});

test('a keyboard pane takes the key action, and stops without one', () => {
  const lab = newLab();
  lab.panes[0].policyId = KEYBOARD;
  lab.rebuild();
  const r0 = frame(lab);
  lab.step(facts.actions.indexOf('forward'));
  lab.step(facts.actions.indexOf('forward'));
  assert.equal(lab.panes[0].actions.join(), '0,0');
  assert.equal(lab.panes[0].probabilities[0], null);
  lab.step();
  assert.equal(lab.panes[0].actions[2], facts.stop);
  assert.ok(frame(lab)[0] > r0[0], 'forward moved the robot');
});

test('dragging: a body moves in both panes; an overlap or a box already at the goal is refused and changes nothing', () => {
  const lab = newLab();
  lab.rebuild();
  const f0 = frame(lab);
  assert.equal(lab.drag('box', 0, f0[3], f0[4] + 0.3), null);
  assert.ok(Math.abs(frame(lab)[4] - (f0[4] + 0.3)) < 1e-6);
  assert.deepEqual(frame(lab, 0), frame(lab, 1));
  const placed = structuredClone(lab.scene.placement);
  // Onto the robot.
  const onto = lab.drag('box', 0, f0[0], f0[1]);
  assert.match(onto, /./);
  assert.deepEqual(lab.scene.placement, placed);
  // Into the goal region: it would succeed at once.
  const cfg = lab.config();
  const g = cfg.goal.region;
  const into = lab.drag('box', 0, (g.xMin + g.xMax) / 2, (g.yMin + g.yMax) / 2);
  assert.match(into, /goal/);
  assert.deepEqual(lab.scene.placement, placed);
  // The goal moved over the box is refused too.
  const box = frame(lab).slice(3, 5);
  assert.match(lab.drag('goal', 0, box[0], box[1]), /goal/);
  assert.equal(lab.scene.goal, null);
});

test('the goal circle follows a drag, and never leaves a box outside it', () => {
  const lab = newLab(['mass-near-budget-60', 'mass-near-none']);
  lab.scene = defaultScene('mass-near');
  lab.rebuild();
  const c0 = lab.config().goal.centre || [lab.config().robotStart.x, lab.config().robotStart.y];
  assert.equal(lab.drag('goal', 0, c0[0] + 0.3, c0[1]), null);
  assert.deepEqual(lab.config().goal.centre, [c0[0] + 0.3, c0[1]]);
  assert.equal(lab.drag('goal', 0, c0[0] + 0.3, c0[1] + 0.3), null);
  assert.deepEqual(lab.config().goal.centre, [c0[0] + 0.3, c0[1] + 0.3]);
  // 1.3 m to the left: the box 0.9 m to the right of the start would be outside the circle.
  const why = lab.drag('goal', 0, c0[0] - 1.3, c0[1]);
  assert.match(why, /outside the circle/);
  assert.deepEqual(lab.config().goal.centre, [c0[0] + 0.3, c0[1] + 0.3]);
  assert.equal(lab.startProblem(lab.config()), null);
});

test('turning the robot turns it in both panes and keeps the dragged start', () => {
  const lab = newLab();
  lab.rebuild();
  const a0 = frame(lab)[2];
  assert.equal(lab.turnRobot(0.3), null);
  assert.ok(Math.abs(frame(lab)[2] - (a0 + 0.3)) < 1e-5);
  assert.deepEqual(frame(lab, 0), frame(lab, 1));
  assert.ok(lab.scene.placement);
});

test('a failed rebuild leaves the lab as it was', () => {
  const lab = newLab();
  lab.rebuild();
  for (let k = 0; k < 3; k++) lab.step();
  const env = lab.panes[0].env;
  lab.scene.edits = { muBelow: -1 };
  assert.throws(() => lab.rebuild(), /mu/);
  assert.equal(lab.panes[0].env, env);
  assert.equal(lab.t, 3);
});

test('a physics-aware policy is listed in every task of its distribution and plays the default scene of each', () => {
  const lab = newLab(['mass-aware', 'mass-aware']);
  const entry = lab.catalogue.get('mass-aware');
  assert.ok(entry.aware);
  assert.deepEqual([...entry.tasks].sort(), ['mass', 'mass-near']);
  assert.deepEqual(lab.catalogue.forTask('mass-near').map((e) => e.id), ['mass-aware']);
  for (const task of entry.tasks) {
    lab.scene = defaultScene(task);
    const n = configurationCount(lab.config());
    for (let k = 0; k < n; k++) {
      lab.scene.configuration = k;
      lab.rebuild(); // throws if the scene were outside the distribution
      assert.equal(lab.outsideProblem(lab.panes.map((p) => p.env), lab.config()), null);
    }
  }
});

test("a pane's budget is its episode's: none, or the factor times the scene's least energy", () => {
  const lab = newLab(['mass-aware', 'mass-aware']);
  lab.scene = defaultScene('mass-near');
  lab.panes[0].budget = '1.3x';
  lab.panes[1].budget = 'none';
  lab.rebuild();
  const [a, b] = lab.panes.map((p) => p.env);
  const least = a.leastEnergy();
  assert.ok(least > 10 && least < 500, `least energy ${least}`);
  assert.ok(Math.abs(a.budget() - 1.3 * least) < 1e-9 * least);
  assert.equal(b.budget(), undefined);
  assert.equal(b.leastEnergy(), least);
  // The budget is in the observation: the same start, different observations.
  assert.notDeepEqual(Array.from(a.observation()), Array.from(b.observation()));
  for (const factor of BUDGET_FACTORS) {
    lab.panes[1].budget = `${factor}x`;
    lab.rebuild();
    assert.ok(Math.abs(lab.panes[1].env.budget() - factor * lab.panes[1].env.leastEnergy()) < 1e-6);
  }
  lab.panes[1].budget = '0x';
  assert.throws(() => lab.rebuild(), /budget/);
});

test('a scene outside the physics-aware policy\'s distribution is refused, saying what is outside, and changes nothing', () => {
  const lab = newLab(['mass-aware', 'mass-near-none']);
  lab.scene = defaultScene('mass-near');
  lab.rebuild();
  const f0 = frame(lab);
  const cfg = lab.config();
  const light = cfg.boxes.findIndex((b) => b.mass === Math.min(...cfg.boxes.map((x) => x.mass)));
  const c = cfg.goal.centre || [cfg.robotStart.x, cfg.robotStart.y];
  // The light box 1.35 m from the circle's centre: inside the circle (1.5 m), but farther out than
  // any drawn scene puts a box (1.2 m).
  const why = lab.drag('box', light, c[0], c[1] + 1.35);
  assert.match(why, /outside those the physics-aware policy was trained on/);
  assert.match(why, /boxes\[\d\]/);
  assert.equal(lab.scene.placement, null);
  assert.deepEqual(frame(lab), f0);
  // A mass of 200 kg and mu 0.9 are valid edits, but beyond what the policy has seen.
  for (const [edits, field] of [[{ masses: [200, 10] }, /mass/], [{ muBelow: 0.9, muAbove: 0.9 }, /mu_/]]) {
    lab.scene.edits = edits;
    assert.throws(() => lab.rebuild(), field);
    assert.deepEqual(frame(lab), f0);
  }
  lab.scene.edits = {};
  // The same drag with policies that do not claim the distribution is played.
  const plain = newLab(['mass-near-budget-60', 'mass-near-none']);
  plain.scene = defaultScene('mass-near');
  plain.rebuild();
  assert.equal(plain.drag('box', light, c[0], c[1] + 1.35), null);
});

test('the scene-no-mass observation: the same start whatever the boxes weigh, the frames before it after it', () => {
  const run = (masses) => {
    const env = new wasm.Env('mass', { observation: 'scene-no-mass', masses, startNoise: 0 });
    try {
      const names = env.observationNames();
      const first = Array.from(env.reset(3, 0));
      // Turn towards the box at y = +0.7 and push it: each step's frames are the last's, moved
      // back one, and the step energy is the step's.
      const frame = names.length / 4;
      let [obs, pushed] = [first, 0];
      for (let k = 0; k < 30; k++) {
        const s = env.step(k < 4 ? 1 : 0);
        const next = Array.from(env.observation());
        assert.deepEqual(next.slice(frame), obs.slice(0, 3 * frame), `step ${k + 1}`);
        assert.equal(next[names.indexOf('budget.step_energy')], Math.fround(s.info.pushingEnergy));
        if (s.info.pushingEnergy > 0) pushed++;
        obs = next;
        if (s.terminated || s.truncated) break;
      }
      assert.ok(pushed >= 10, `pushed in ${pushed} steps`);
      return { names, first };
    } finally {
      env.free();
    }
  };
  const light = run([10, 50]);
  const heavy = run([50, 10]);
  const frame = light.names.length / 4;
  assert.equal(light.names.length, 4 * (18 + 2 * 7));
  assert.equal(light.names[frame], 't-1.robot.x');
  assert.ok(light.names.every((n) => !n.includes('mass')), light.names.join(' '));
  assert.deepEqual(light.first, heavy.first);
  assert.deepEqual(light.first.slice(3 * frame), light.first.slice(0, frame));
  assert.throws(() => new wasm.Env('mass', { observation: 'scene-no-masses' }), /expected one of .*`scene-no-mass`/);
});

test('fixedScene is the start the env plays: rebuilt from it, the env starts where it did', () => {
  for (const task of ['friction', 'mass', 'mass-near']) {
    const env = new wasm.Env(task, { startNoise: 0.05 });
    env.reset(7, configurationCount(env.config()) > 1 ? 3 : undefined);
    const scene = fixedScene(env, env.config());
    const again = new wasm.Env(task, { config: scene });
    again.reset(0);
    const [u, v] = [Array.from(env.frame()), Array.from(again.frame())];
    u.forEach((x, k) => assert.ok(Math.abs(x - v[k]) < 1e-5, `${task}: frame[${k}] ${x} against ${v[k]}`));
    env.free();
    again.free();
  }
});

test('Trainer.fineTune keeps the policy\'s settings but takes a fresh training\'s learning rate, unless the recipe gives one', () => {
  const start = new wasm.Policy(policy('friction-aware'));
  const own = JSON.parse(policy('friction-aware')).training.config;
  const trained = (recipe) => {
    const trainer = wasm.Trainer.fineTune(start, { task: 'friction', cost: 'none', seed: 3, steps: 8192, ...recipe });
    try {
      trainer.run(1);
      const p = trainer.policy();
      try {
        return JSON.parse(p.toJSON());
      } finally {
        p.free();
      }
    } finally {
      trainer.free();
    }
  };
  const fresh = trained({});
  const c = fresh.training.config;
  assert.equal(own.learning_rate, 1e-4);
  assert.ok(Math.abs(c.learning_rate - 3e-4) < 1e-9, `learning rate ${c.learning_rate}`);
  assert.deepEqual([c.hidden, c.num_envs, c.minibatch_size, c.update_epochs], [own.hidden, own.num_envs, own.minibatch_size, own.update_epochs]);
  assert.deepEqual(fresh.observation, JSON.parse(policy('friction-aware')).observation);
  // The lab's fine-tune: every episode at 1.25x, its own learning rate.
  const lab = trained({ budgetRule: { kind: 'factor', factor: 1.25 }, ppo: { learningRate: 6e-4 } });
  assert.ok(Math.abs(lab.training.config.learning_rate - 6e-4) < 1e-9);
  assert.deepEqual(lab.task_config.budget, { kind: 'factor', factor: 1.25 });
  // Its progress counts to the steps it will end at: whole updates of 32 x 256 steps.
  const trainer = wasm.Trainer.fineTune(start, { task: 'friction', cost: 'none', seed: 3, steps: 9000 });
  const p = trainer.run(1);
  assert.deepEqual([p.steps, p.totalSteps, p.done], [8192, 16384, false]);
  trainer.free();
  start.free();
});

test('Trainer.fineTune refuses to widen a policy to a larger observation, saying where that is done', () => {
  // mass-aware observes the scene; `scene-descent` adds inputs it lacks (natively `pushwork train
  // --from` widens it; the module leaves that out for its size).
  const start = new wasm.Policy(policy('mass-aware'));
  assert.throws(
    () => wasm.Trainer.fineTune(start, { task: 'mass', cost: 'none', seed: 3, steps: 8192, observation: 'scene-descent' }),
    /`from` the policy observes a part of this training's observation; widening it is for `pushwork train --from`/,
  );
  // The module still works: the same policy fine-tunes in its own frame.
  const trainer = wasm.Trainer.fineTune(start, { task: 'mass', cost: 'none', seed: 3, steps: 8192 });
  assert.equal(trainer.run(1).steps, 8192);
  trainer.free();
  start.free();
});
