// "Train in this tab": fine-tuning the left pane's physics-aware policy to the scene on screen at
// an energy budget (the default), or a fresh policy with a reward (no cost, the paper's variants,
// or an energy budget with its slider) and a length; PPO runs in its own worker one update at a
// time, the learning curve draws as it goes, Stop keeps a partly trained policy under its own
// name, and a finished policy plays in the left pane (if the scene is still its task's).
import { lineChart } from '../charts.js';
import { BUDGET_KNOB, budgetPhrase, editOptions } from '../lab.js';

const FINE_TUNE = 'fine-tune';
/** The fine-tune's defaults: a budget that the no-cost robot overspends in the paper's friction
 * scene (it spends 1.45 times the least energy there) and that the fine-tune reaches with the
 * bands swapped too (1.25x it does not), and the steps and learning rate that bring the shipped
 * physics-aware policy within it in under 3 minutes on one worker (docs/lab.md). */
export const FINE_TUNE_BUDGET = '1.3x';
export const FINE_TUNE_STEPS = '700000';
const FINE_TUNE_LR = 6e-4;
const FRESH_STEPS = '600000';
const STALE = 'Before the last change of scene, policy or budget: ';
/** A knob's budget rule as its factor of the least energy ('1.3x': 1.3), or null for 'none'. */
const factorOf = (rule) => (rule && rule !== 'none' ? Number(rule.replace('x', '')) : null);
// Each reward's name as the select shows it (short enough for its box at desktop and phone
// widths), and what it means, as the option's tooltip.
const COSTS = [
  [FINE_TUNE, 'fine-tune the left policy', 'fine-tune the left pane\'s policy to the scene on screen, at the budget below'],
  ['budget', 'new: energy budget', 'a new policy, no cost, under an energy budget in joules (constrained PPO)'],
  ['none', 'new: no physical cost', 'a new policy, no physical cost (time only)'],
  ['pushing-running', 'new: paper, running', 'a new policy with the paper\'s reward: pushing energy, running bounds'],
  ['pushing-fixed', 'new: paper, fixed', 'a new policy with the paper\'s reward: pushing energy, fixed bounds'],
  ['exact-running', 'new: exact work', 'a new policy charged the exact friction work, running bounds'],
  ['robot-running', 'new: robot energy', 'a new policy charged the robot\'s energy, running bounds'],
];

/** The number of training workers by default: every core but one (the page's), at least one. */
export function defaultWorkers(cores) {
  return Math.max(1, cores - 1);
}

export class TrainingPanel {
  constructor(stage, policies, els) {
    this.stage = stage;
    this.policies = policies;
    this.el = els; // { cost, budget, budgetValue, budgetLabel, factor, factorLabel, steps, workers, start, stop, progress, status, chart, energyChart }
    this.worker = null;
    this.job = 0;
    this.curve = [];
    this.budget = null;
    const offered = new Set(stage.facts.costVariants);
    for (const [v, l, meaning] of COSTS) {
      if (v !== 'budget' && v !== FINE_TUNE && !offered.has(v)) continue;
      const o = new Option(l, v);
      o.title = meaning;
      els.cost.add(o);
    }
    for (const rule of BUDGET_KNOB) els.factor.add(new Option(rule === 'none' ? 'none' : `${rule.replace('x', '\u00d7')} least energy`, rule));
    els.factor.value = FINE_TUNE_BUDGET;
    // Workers: one per core but the page's own, by default (1 on a 2-core machine).
    const cores = Math.max(1, Math.min(16, navigator.hardwareConcurrency || 1));
    for (let k = 1; k <= Math.max(cores, 4); k++) els.workers.add(new Option(String(k), String(k)));
    els.workers.value = String(defaultWorkers(cores));
    const guard = (fn) => stage.errors.guard('training', fn);
    els.cost.addEventListener('change', () => this.budgetLabel());
    els.budget.addEventListener('input', () => this.budgetLabel());
    els.start.addEventListener('click', guard(() => this.start()));
    els.stop.addEventListener('click', () => this.worker && this.worker.postMessage({ type: 'stop' }));
    els.steps.addEventListener('change', () => {
      this.stepsChosen = true;
      if (!this.worker) this.renderChart();
    });
    els.cost.addEventListener('change', () => {
      this.chosen = true;
      this.defaultSteps();
    });
    // Fine-tuning is offered, and chosen unless the user chose otherwise, when the left pane
    // plays a physics-aware policy; otherwise the choice falls back to no cost.
    stage.on('rebuilt', () => {
      this.offerFineTune();
      // A finished training's words ("now plays on the left") describe the panes it left: once
      // the scene, a policy or a budget changes, they say so.
      const text = this.el.status.textContent;
      if (text.startsWith('Done')) this.el.status.textContent = STALE + text;
    });
    this.budgetLabel();
    this.renderChart();
  }

  offerFineTune() {
    const lab = this.stage.lab;
    const entry = lab.entryOf(lab.panes[0]);
    const can = Boolean(entry && entry.aware);
    const option = [...this.el.cost.options].find((o) => o.value === FINE_TUNE);
    option.disabled = !can;
    if (!can && this.el.cost.value === FINE_TUNE) this.el.cost.value = 'none';
    else if (can && !this.chosen) this.el.cost.value = FINE_TUNE;
    this.defaultSteps();
    this.budgetLabel();
  }

  /** The length of training, unless the user chose one: the fine-tune's, or a fresh training's. */
  defaultSteps() {
    if (this.stepsChosen || this.worker) return;
    this.el.steps.value = this.el.cost.value === FINE_TUNE ? FINE_TUNE_STEPS : FRESH_STEPS;
    this.renderChart();
  }

  /** What to train: `{ recipe, from }`, `from` the policy file text a fine-tuning starts from. */
  plan() {
    const lab = this.stage.lab;
    if (this.el.cost.value !== FINE_TUNE) return { recipe: this.recipe(), from: null, rule: null };
    const pane = lab.panes[0];
    const entry = lab.entryOf(pane);
    if (!entry || !entry.aware) {
      throw new Error('Fine-tuning starts from a physics-aware policy: choose "physics-aware, energy knob" in the left pane, or another reward.');
    }
    // The scene on screen with its edits, as the engine builds it; its starts jittered by the
    // start noise in training, as the lab's are.
    const env = new this.stage.wasm.Env(lab.scene.task, { ...editOptions(lab.scene.edits), config: lab.config(), cost: 'none' });
    let scene;
    try {
      scene = env.config();
    } finally {
      env.free();
    }
    // Every episode at the chosen budget (none, or a factor of its start's least energy); the
    // rest (observation, shaping, PPO settings) is the policy's own (Trainer.fineTune) but for
    // the learning rate.
    const rule = this.el.factor.value;
    const recipe = {
      task: entry.task, cost: 'none', seed: lab.scene.seed + 1, steps: Number(this.el.steps.value), scene,
      startNoise: this.stage.facts.startNoise, from: entry.label,
      budgetRule: rule === 'none' ? { kind: 'none' } : { kind: 'factor', factor: factorOf(rule) },
      ppo: { learningRate: FINE_TUNE_LR },
    };
    return { recipe, from: entry.text, rule };
  }

  recipe() {
    const lab = this.stage.lab;
    const cost = this.el.cost.value;
    const useBudget = cost === 'budget';
    const recipe = {
      task: lab.scene.task,
      cost: useBudget ? 'none' : cost,
      seed: lab.scene.seed + 1,
      steps: Number(this.el.steps.value),
    };
    if (useBudget) recipe.budget = Number(this.el.budget.value);
    if (lab.scene.task !== 'friction') recipe.observation = 'robot';
    if (lab.scene.edits.drive) recipe.drive = lab.scene.edits.drive;
    return recipe;
  }

  /** Shows the budget the chosen training takes: joules for a fresh constrained training, a
   * factor of the least energy for a fine-tune, no budget control otherwise. */
  budgetLabel() {
    const cost = this.el.cost.value;
    this.el.cost.title = this.el.cost.selectedOptions[0]?.title || '';
    const useBudget = cost === 'budget';
    const fineTune = cost === FINE_TUNE;
    this.el.budget.disabled = !useBudget;
    this.el.budgetLabel.hidden = !useBudget;
    this.el.factorLabel.hidden = !fineTune;
    this.el.factor.disabled = !fineTune;
    this.el.budgetValue.textContent = useBudget ? `${this.el.budget.value} J` : 'none';
  }

  /** The learning curve in two charts, one unit each: the success rate, and the energy of the
   * successes against the budget. */
  renderChart() {
    const c = this.curve;
    const budget = this.budget;
    const x = (p) => p.steps / 1000;
    const xMax = c.length ? c[c.length - 1].totalSteps / 1000 : Number(this.el.steps.value) / 1000;
    const empty = this.worker ? 'waiting for the first update\u2026' : 'press "Start training"';
    lineChart(this.el.chart, [
      { label: 'success rate', color: '#146c2e', marker: 'triangle', points: c.map((p) => [x(p), p.successRate === null ? NaN : 100 * p.successRate]) },
    ], { xLabel: 'training steps (thousands)', yLabel: 'success (%)', xMin: 0, xMax, yMin: 0, yMax: 100, title: 'Training: success rate', empty });
    // Room above the budget line, so that the curve under it and the line stay apart.
    const energies = c.map((p) => p.successEnergy).filter((e) => e !== null);
    const top = Math.max(budget || 0, ...energies);
    lineChart(this.el.energyChart, [
      { label: 'energy of successes', color: '#7a4b00', dash: [5, 3], marker: 'square', points: c.map((p) => [x(p), p.successEnergy === null ? NaN : p.successEnergy]) },
    ], {
      xLabel: 'training steps (thousands)', yLabel: 'J per success', xMin: 0, xMax, yMin: 0, yMax: top > 0 ? 1.25 * top : undefined,
      refs: budget ? [{ y: budget, label: `budget ${budget} J`, color: '#7a4b00' }] : [],
      title: 'Training: energy of successes', empty,
    });
  }

  start() {
    const { stage, el } = this;
    stage.errors.clear('training');
    if (this.worker) return;
    const { recipe, from, rule } = this.plan();
    const job = ++this.job;
    const workers = Number(el.workers.value);
    this.curve = [];
    // The chart's budget line: the joules of a fresh constrained training, or the fine-tune's
    // factor of the scene's least energy (each episode's own start moves it a little).
    const factor = factorOf(rule);
    const least = factor ? stage.lab.panes[0].env.leastEnergy() : null;
    this.budget = recipe.budget || (factor && least ? Math.round(factor * least) : null);
    const worker = new Worker(new URL('../worker.js', import.meta.url), { type: 'module' });
    this.worker = worker;
    this.renderChart();
    this.lock(true);
    el.stop.disabled = false;
    const on = workers > 1 ? ` on ${workers} workers` : '';
    el.status.textContent = from
      ? `Fine-tuning "${recipe.from}" to this scene, ${budgetPhrase(rule)}${on}\u2026`
      : `Training a ${recipe.task} policy (${recipe.budget ? `budget ${recipe.budget} J` : recipe.cost})${on}\u2026`;
    const finish = () => {
      worker.terminate();
      this.worker = null;
      if (!this.curve.length) this.renderChart();
      this.lock(false);
      el.stop.disabled = true;
    };
    worker.onerror = (ev) => {
      finish();
      stage.errors.show('training', `training stopped: ${ev.message || 'the worker failed'}`);
    };
    worker.onmessage = stage.errors.guard('training', (ev) => {
      const m = ev.data;
      if (m.job !== job) return;
      if (m.type === 'progress') {
        const p = m.progress;
        this.curve.push(p);
        el.progress.value = p.steps / p.totalSteps;
        const sr = p.successRate === null ? 'no episode finished yet' : `success ${p.successRate.toFixed(2)}`;
        const energy = p.successEnergy === null ? '' : `, ${p.successEnergy.toFixed(0)} J per success`;
        const lam = recipe.budget ? `, multiplier ${p.lagrangeMultiplier.toFixed(2)}` : '';
        const left = p.steps > 0 ? `, about ${((m.seconds * (p.totalSteps - p.steps)) / p.steps).toFixed(0)} s left` : '';
        const rate = m.seconds > 0 ? `, ${(p.steps / m.seconds).toFixed(0)} steps/s on ${m.workers} worker${m.workers > 1 ? 's' : ''}` : '';
        el.status.textContent = `${(p.steps / 1000).toFixed(0)}k of ${(p.totalSteps / 1000).toFixed(0)}k steps, ${m.seconds.toFixed(0)} s${left}${rate}: ${sr}${energy}${lam} (sampled actions)`;
        this.renderChart();
      } else if (m.type === 'policy') {
        finish();
        this.adopt(m, recipe, rule);
      } else if (m.type === 'error') {
        finish();
        stage.errors.show('training', `training failed: ${m.message}`);
      }
    });
    worker.postMessage({ type: 'train', job, module: stage.module, recipe, from, workers });
  }

  /** Locks what describes a running training (its reward, budget, steps and workers) while it
   * runs, so that the panel shows the training that runs. */
  lock(running) {
    const { el } = this;
    for (const c of [el.start, el.workers, el.cost, el.steps, el.factor]) c.disabled = running;
    if (running) el.budget.disabled = true;
    else this.budgetLabel();
  }

  /** Adds the trained policy to the catalogue, and plays it on the left if it finished (a
   * fine-tuned one at the budget it was fine-tuned to). */
  adopt(m, recipe, rule) {
    const { catalogue, lab } = this.stage;
    const n = catalogue.counter + 1;
    // `rule`: a fine-tune's budget ('none' or a factor), null for a fresh training.
    const at = rule === 'none' ? 'no budget' : rule && rule.replace('x', '\u00d7');
    const what = recipe.from ? `${recipe.from} fine-tuned to one scene (${sceneWords(recipe.scene)}) at ${at}` : recipe.budget ? `budget ${recipe.budget} J` : recipe.cost === 'none' ? 'no cost' : recipe.cost;
    const total = this.curve.length ? this.curve[this.curve.length - 1].totalSteps : recipe.steps;
    const label = m.stopped
      ? `trained #${n}: ${what}, stopped at ${(m.steps / 1000).toFixed(0)}k of ${(total / 1000).toFixed(0)}k steps`
      : `trained #${n}: ${what}, ${(m.steps / 1000).toFixed(0)}k steps`;
    // A fine-tuned physics-aware policy is listed where its origin is.
    const origin = recipe.from ? lab.catalogue.forTask(lab.scene.task).find((e) => e.label === recipe.from) : null;
    const entry = catalogue.add({ id: catalogue.nextId('trained'), text: m.json, label, origin: 'trained', tasks: origin ? origin.tasks : null });
    const status = this.el.status;
    if (!entry.tasks.includes(lab.scene.task)) {
      status.textContent = `Done in ${m.seconds.toFixed(0)} s: "${label}" is in the policy lists of the ${entry.task} scene (you switched scenes while it trained).`;
      return;
    }
    if (m.stopped) {
      this.policies.refresh();
      status.textContent = `Stopped after ${m.seconds.toFixed(0)} s: the partly trained policy is in the policy lists as "${label}"; the panes are unchanged.`;
      return;
    }
    if (rule) {
      // It plays at the budget it was fine-tuned to (the pane's knob shows it).
      const pane = lab.panes[0];
      const before = pane.budget;
      pane.budget = rule;
      try {
        this.policies.play(0, entry.id);
      } catch (e) {
        pane.budget = before;
        throw e;
      }
    } else {
      this.policies.play(0, entry.id);
    }
    const where = rule ? ` (${budgetPhrase(rule)})` : '';
    status.textContent = `Done in ${m.seconds.toFixed(0)} s: "${label}" now plays on the left${where}. Evaluate to see how often it succeeds with greedy actions.`;
  }
}

/** A scene's floor and masses in a few words, to tell fine-tuned policies apart: "mu 0.2 below,
 * 0.8 above, 10 kg" (a band line at y = 0) or "mu 0.5, 10 and 50 kg". */
export function sceneWords(cfg) {
  const f = cfg.floor;
  const mu = f.muBelow === f.muAbove ? `mu ${f.muBelow}` : `mu ${f.muBelow} below, ${f.muAbove} above`;
  const kg = cfg.boxes.map((b) => b.mass);
  return `${mu}, ${kg.length > 1 ? `${kg.slice(0, -1).join(', ')} and ${kg[kg.length - 1]}` : kg[0]} kg`;
}
