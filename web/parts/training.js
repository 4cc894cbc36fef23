// "Train in this tab": a reward (no cost, the paper's variants, or an energy budget with its
// slider) and a length; PPO runs in its own worker one update at a time, the learning curve draws
// as it goes, Stop keeps a partly trained policy under its own name, and a finished policy plays
// in the left pane (if the scene is still its task's).
import { lineChart } from '../charts.js';

const COSTS = [
  ['budget', 'no cost, under an energy budget (constrained PPO)'],
  ['none', 'no physical cost (time only)'],
  ['pushing-running', 'paper: pushing energy, running bounds'],
  ['pushing-fixed', 'paper: pushing energy, fixed bounds'],
  ['exact-running', 'exact friction work, running bounds'],
  ['robot-running', 'robot energy, running bounds'],
];

export class TrainingPanel {
  constructor(stage, policies, els) {
    this.stage = stage;
    this.policies = policies;
    this.el = els; // { cost, budget, budgetValue, steps, start, stop, progress, status, chart, energyChart }
    this.worker = null;
    this.job = 0;
    this.curve = [];
    this.budget = null;
    const offered = new Set(stage.facts.costVariants);
    for (const [v, l] of COSTS) if (v === 'budget' || offered.has(v)) els.cost.add(new Option(l, v));
    const guard = (fn) => stage.errors.guard('training', fn);
    els.cost.addEventListener('change', () => this.budgetLabel());
    els.budget.addEventListener('input', () => this.budgetLabel());
    els.start.addEventListener('click', guard(() => this.start()));
    els.stop.addEventListener('click', () => this.worker && this.worker.postMessage({ type: 'stop' }));
    els.steps.addEventListener('change', () => this.worker || this.renderChart());
    this.budgetLabel();
    this.renderChart();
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
    const useBudget = this.el.cost.value === 'budget';
    this.el.budget.disabled = !useBudget;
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
    const recipe = this.recipe();
    const job = ++this.job;
    this.curve = [];
    this.budget = recipe.budget || null;
    const worker = new Worker(new URL('../worker.js', import.meta.url), { type: 'module' });
    this.worker = worker;
    this.renderChart();
    el.start.disabled = true;
    el.stop.disabled = false;
    el.status.textContent = `Training a ${recipe.task} policy (${recipe.budget ? `budget ${recipe.budget} J` : recipe.cost})\u2026`;
    const finish = () => {
      worker.terminate();
      this.worker = null;
      if (!this.curve.length) this.renderChart();
      el.start.disabled = false;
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
        el.status.textContent = `${(p.steps / 1000).toFixed(0)}k of ${(p.totalSteps / 1000).toFixed(0)}k steps, ${m.seconds.toFixed(0)} s: ${sr}${energy}${lam} (sampled actions)`;
        this.renderChart();
      } else if (m.type === 'policy') {
        finish();
        this.adopt(m, recipe);
      } else if (m.type === 'error') {
        finish();
        stage.errors.show('training', `training failed: ${m.message}`);
      }
    });
    worker.postMessage({ type: 'train', job, module: stage.module, recipe });
  }

  /** Adds the trained policy to the catalogue, and plays it on the left if it finished. */
  adopt(m, recipe) {
    const { catalogue, lab } = this.stage;
    const n = catalogue.counter + 1;
    const what = recipe.budget ? `budget ${recipe.budget} J` : recipe.cost === 'none' ? 'no cost' : recipe.cost;
    const label = m.stopped
      ? `trained #${n}: ${what}, stopped at ${(m.steps / 1000).toFixed(0)}k of ${(recipe.steps / 1000).toFixed(0)}k steps`
      : `trained #${n}: ${what}, ${(m.steps / 1000).toFixed(0)}k steps`;
    const entry = catalogue.add({ id: catalogue.nextId('trained'), text: m.json, label, origin: 'trained' });
    const status = this.el.status;
    if (entry.task !== lab.scene.task) {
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
