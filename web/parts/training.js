// "Train in this tab": fine-tuning the left pane's physics-aware policy to the scene on screen
// (the default: it keeps its energy knob), or a fresh policy with a reward (no cost, the paper's
// variants, or an energy budget with its slider) and a length; PPO runs in its own worker one
// update at a time, the learning curve draws as it goes, Stop keeps a partly trained policy under
// its own name, and a finished policy plays in the left pane (if the scene is still its task's).
import { lineChart } from '../charts.js';
import { editOptions } from '../lab.js';

const FINE_TUNE = 'fine-tune';
const COSTS = [
  [FINE_TUNE, 'fine-tune the left physics-aware policy to this scene (when it plays one)'],
  ['budget', 'no cost, under an energy budget (constrained PPO)'],
  ['none', 'no physical cost (time only)'],
  ['pushing-running', 'paper: pushing energy, running bounds'],
  ['pushing-fixed', 'paper: pushing energy, fixed bounds'],
  ['exact-running', 'exact friction work, running bounds'],
  ['robot-running', 'robot energy, running bounds'],
];

/** The number of training workers by default: every core but one (the page's), at least one. */
export function defaultWorkers(cores) {
  return Math.max(1, cores - 1);
}

export class TrainingPanel {
  constructor(stage, policies, els) {
    this.stage = stage;
    this.policies = policies;
    this.el = els; // { cost, budget, budgetValue, steps, workers, start, stop, progress, status, chart, energyChart }
    this.worker = null;
    this.job = 0;
    this.curve = [];
    this.budget = null;
    const offered = new Set(stage.facts.costVariants);
    for (const [v, l] of COSTS) if (v === 'budget' || v === FINE_TUNE || offered.has(v)) els.cost.add(new Option(l, v));
    // Workers: one per core but the page's own, by default (1 on a 2-core machine).
    const cores = Math.max(1, Math.min(16, navigator.hardwareConcurrency || 1));
    for (let k = 1; k <= Math.max(cores, 4); k++) els.workers.add(new Option(String(k), String(k)));
    els.workers.value = String(defaultWorkers(cores));
    const guard = (fn) => stage.errors.guard('training', fn);
    els.cost.addEventListener('change', () => this.budgetLabel());
    els.budget.addEventListener('input', () => this.budgetLabel());
    els.start.addEventListener('click', guard(() => this.start()));
    els.stop.addEventListener('click', () => this.worker && this.worker.postMessage({ type: 'stop' }));
    els.steps.addEventListener('change', () => this.worker || this.renderChart());
    els.cost.addEventListener('change', () => {
      this.chosen = true;
    });
    // Fine-tuning is offered, and chosen unless the user chose otherwise, when the left pane
    // plays a physics-aware policy; otherwise the choice falls back to no cost.
    stage.on('rebuilt', () => this.offerFineTune());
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
    this.budgetLabel();
  }

  /** What to train: `{ recipe, from }`, `from` the policy file text a fine-tuning starts from. */
  plan() {
    const lab = this.stage.lab;
    if (this.el.cost.value !== FINE_TUNE) return { recipe: this.recipe(), from: null };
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
    const recipe = {
      task: entry.task, cost: 'none', seed: lab.scene.seed + 1, steps: Number(this.el.steps.value), scene,
      startNoise: this.stage.facts.startNoise, from: entry.label,
    };
    return { recipe, from: entry.text };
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

  budgetLabel() {
    const cost = this.el.cost.value;
    const useBudget = cost === 'budget';
    this.el.budget.disabled = !useBudget;
    this.el.budgetValue.textContent = useBudget ? `${this.el.budget.value} J` : cost === FINE_TUNE ? 'its knob' : 'none';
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
    lineChart(this.el.energyChart, [
      { label: 'energy of successes', color: '#7a4b00', dash: [5, 3], marker: 'square', points: c.map((p) => [x(p), p.successEnergy === null ? NaN : p.successEnergy]) },
    ], {
      xLabel: 'training steps (thousands)', yLabel: 'J per success', xMin: 0, xMax, yMin: 0,
      refs: budget ? [{ y: budget, label: `budget ${budget} J`, color: '#7a4b00' }] : [],
      title: 'Training: energy of successes', empty,
    });
  }

  start() {
    const { stage, el } = this;
    stage.errors.clear('training');
    if (this.worker) return;
    const { recipe, from } = this.plan();
    const job = ++this.job;
    const workers = Number(el.workers.value);
    this.curve = [];
    this.budget = recipe.budget || null;
    const worker = new Worker(new URL('../worker.js', import.meta.url), { type: 'module' });
    this.worker = worker;
    this.renderChart();
    el.start.disabled = true;
    el.workers.disabled = true;
    el.stop.disabled = false;
    const on = workers > 1 ? ` on ${workers} workers` : '';
    el.status.textContent = from
      ? `Fine-tuning "${recipe.from}" to this scene${on}\u2026`
      : `Training a ${recipe.task} policy (${recipe.budget ? `budget ${recipe.budget} J` : recipe.cost})${on}\u2026`;
    const finish = () => {
      worker.terminate();
      this.worker = null;
      if (!this.curve.length) this.renderChart();
      el.start.disabled = false;
      el.workers.disabled = false;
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
        this.adopt(m, recipe);
      } else if (m.type === 'error') {
        finish();
        stage.errors.show('training', `training failed: ${m.message}`);
      }
    });
    worker.postMessage({ type: 'train', job, module: stage.module, recipe, from, workers });
  }

  /** Adds the trained policy to the catalogue, and plays it on the left if it finished. */
  adopt(m, recipe) {
    const { catalogue, lab } = this.stage;
    const n = catalogue.counter + 1;
    const what = recipe.from ? `${recipe.from}, fine-tuned here` : recipe.budget ? `budget ${recipe.budget} J` : recipe.cost === 'none' ? 'no cost' : recipe.cost;
    const label = m.stopped
      ? `trained #${n}: ${what}, stopped at ${(m.steps / 1000).toFixed(0)}k of ${(recipe.steps / 1000).toFixed(0)}k steps`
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
    this.policies.play(0, entry.id);
    status.textContent = `Done in ${m.seconds.toFixed(0)} s: "${label}" now plays on the left. Evaluate to see how often it succeeds with greedy actions.`;
  }
}
