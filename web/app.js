// The pushwork lab's page: it loads the engine and the shipped policies, makes the parts and
// passes each what it shares (a Stage: the engine, the model, the error banner and two events).
// Each part owns one panel and its state, in web/parts/:
//   panes.js     the two panes (made from one template): canvas, meter, probabilities, readout
//   playback.js  Play, Step, Back, Reset, the timeline       keys.js    the keyboard
//   drag.js      dragging the robot, the boxes and the goal   plots.js   the episode's charts
//   scene.js     task, note, seed, configuration, the URL      physics.js the physics edits
//   policies.js  shipped, trained and imported policies       fan.js     the faint paths
//   evaluation.js  the evaluation worker and panel            training.js  training in the tab
//   errors.js    the error banner                             stage.js   what they share
// No bundler: the wasm package is imported straight from ../pkg.
import init, { Renderer } from '../pkg/pushwork.js';
import * as wasm from '../pkg/pushwork.js';
import { Catalogue, Lab, engineFacts } from './lab.js';
import { $, SIDES } from './parts/dom.js';
import { Dragging } from './parts/drag.js';
import { Errors } from './parts/errors.js';
import { EvaluationPanel, Evaluator } from './parts/evaluation.js';
import { Fan } from './parts/fan.js';
import { setupKeys } from './parts/keys.js';
import { Legend, PaneView, makePaneMarkup, meterScale } from './parts/panes.js';
import { PhysicsPanel } from './parts/physics.js';
import { Playback } from './parts/playback.js';
import { EpisodePlots } from './parts/plots.js';
import { Policies } from './parts/policies.js';
import { SceneControls } from './parts/scene.js';
import { Stage } from './parts/stage.js';
import { TrainingPanel } from './parts/training.js';

const errors = new Errors($('error'));
// For the end-to-end tests and the benchmark: the parts, once made.
const hook = { errors, ready: false };
window.pushworkLab = hook;

async function main() {
  makePaneMarkup($('pane-template'), $('panes'), SIDES);
  const bytes = await (await fetch(new URL('../pkg/pushwork_bg.wasm', import.meta.url))).arrayBuffer();
  const module = await WebAssembly.compile(bytes);
  await init({ module_or_path: module });
  const res = await fetch('policies/index.json');
  if (!res.ok) throw new Error(`cannot load policies/index.json (HTTP ${res.status})`);
  const index = await res.json();
  const facts = engineFacts(wasm);
  const catalogue = new Catalogue(wasm, facts);
  const lab = new Lab(wasm, catalogue, facts);
  const stage = new Stage({ wasm, module, facts, lab, catalogue, index, errors });

  const views = SIDES.map((side, i) => new PaneView(stage, side, i, Renderer));
  lab.panes.forEach((p, i) => {
    p.policyId = index.tasks.friction.default[i];
    p.budget = (index.tasks.friction.budgets || [])[i] || 'none';
  });
  const playback = new Playback(stage, {
    play: $('play'), back: $('back'), step: $('step'), reset: $('reset'),
    timeline: $('timeline'), timelineValue: $('timeline-value'), speed: $('speed'),
  });
  for (const v of views) {
    v.el.pad.addEventListener('click', errors.guard('drive', (ev) => {
      const b = ev.target.closest('button');
      if (b) playback.drive(Number(b.dataset.action));
    }));
  }
  // A pane's budget knob replays its episode at the new budget from the start, playing on if it
  // was playing: the same policy, another point of its time-energy frontier.
  for (const v of views) {
    v.onBudget = (rule) => {
      const before = v.pane.budget;
      v.pane.budget = rule;
      try {
        stage.rebuild();
      } catch (e) {
        v.pane.budget = before;
        throw e;
      }
      // Replayed from its start at the new budget, playing (a knob is for watching it change).
      if (!playback.playing) playback.toggle();
    };
  }
  const dragging = new Dragging(stage, playback, views);
  setupKeys(stage, playback, { step: $('step'), back: $('back'), reset: $('reset') });
  const plots = new EpisodePlots(stage, views, { step: $('chart-step'), energy: $('chart-energy') });
  const evaluator = new Evaluator(stage);
  const fan = new Fan(stage, evaluator, views);
  const evaluation = new EvaluationPanel(stage, evaluator, views, {
    episodes: $('eval-episodes'), button: $('evaluate'), status: $('eval-status'), caption: $('hist-caption'), chart: $('chart-hist'),
  });
  const policies = new Policies(stage, views, { exportButton: $('export'), importInput: $('import'), status: $('train-status') });
  const training = new TrainingPanel(stage, policies, {
    cost: $('train-cost'), budget: $('train-budget'), budgetValue: $('train-budget-value'), budgetLabel: $('train-budget-label'),
    factor: $('train-factor'), factorLabel: $('train-factor-label'), steps: $('train-steps'), workers: $('train-workers'),
    start: $('train-start'), stop: $('train-stop'), progress: $('train-progress'), status: $('train-status'),
    chart: $('chart-train'), energyChart: $('chart-train-energy'),
  });
  const physics = new PhysicsPanel(stage, {
    muBelow: $('mu-below'), muAbove: $('mu-above'), muBelowLabel: $('mu-below-label'), muAboveLabel: $('mu-above-label'),
    masses: $('masses'), drive: $('drive'), apply: $('apply'), defaults: $('physics-defaults'),
  });
  const scene = new SceneControls(stage, policies, views, {
    task: $('task'), note: $('task-note'), noteMore: $('note-more'), seed: $('seed'), configLabel: $('config-label'), configuration: $('configuration'),
    clearDrag: $('clear-drag'), copyLink: $('copy-link'), linkStatus: $('link-status'),
  });
  // A refused policy or budget outlives no change that builds a new scene (Task defaults,
  // another task); a refused drag is cleared by the next drag, Undo dragging or another task.
  stage.on('rebuilt', () => {
    for (const source of ['policy', 'budget', 'scene', 'task']) errors.clear(source);
  });
  const legend = new Legend($('legend'));
  stage.on('render', () => {
    const scale = meterScale(lab);
    for (const v of views) v.render(scale);
    legend.render(views[0]);
    plots.render();
  });
  window.addEventListener('resize', () => {
    for (const v of views) v.renderer.fit();
    stage.render();
  });
  Object.assign(hook, { stage, lab, views, panes: { a: views[0], b: views[1] }, playback, dragging, fan, evaluation, training, physics, scene, policies });
  await scene.applyHash(location.hash);
  hook.ready = true;
  playback.start();
}

main().catch((e) => errors.show('page', e));
