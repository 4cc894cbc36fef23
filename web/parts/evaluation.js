// Evaluation: greedy episodes of both panes' policies in a worker, honouring the scene's edits
// (`Evaluator`, shared with the fan), and the "Evaluate" panel: N episodes over every
// configuration, a one-line report per policy and a histogram (alpha(tau), or which box).
import { barChart } from '../charts.js';
import { configurationCount } from '../lab.js';

/** The evaluation worker, one for the page; each request is a job answered by its number. */
export class Evaluator {
  constructor(stage) {
    this.stage = stage;
    this.worker = null;
    this.job = 0;
    this.waiting = new Map(); // job -> { resolve, reject }
  }

  start() {
    this.worker = new Worker(new URL('../worker.js', import.meta.url), { type: 'module' });
    this.worker.onmessage = (ev) => {
      const w = this.waiting.get(ev.data.job);
      if (!w) return;
      this.waiting.delete(ev.data.job);
      if (ev.data.type === 'error') w.reject(new Error(`evaluation failed: ${ev.data.message}`));
      else w.resolve(ev.data.reports);
    };
  }

  /** Greedy episodes of each pane's policy: `{ panes: [{ i, entry }], reports, cfg, seconds }`.
   * `sceneOnly`: all in the scene's own configuration (the fan), otherwise cycling through every
   * configuration (the evaluation). */
  evaluate(episodes, trajectories, sceneOnly = false) {
    if (!this.worker) this.start();
    const lab = this.stage.lab;
    const cfg = lab.config();
    const panes = lab.panes.map((p, i) => ({ i, entry: lab.entryOf(p) })).filter((x) => x.entry);
    const job = ++this.job;
    const t0 = performance.now();
    const configuration = sceneOnly && configurationCount(cfg) > 1 ? lab.scene.configuration : undefined;
    const done = new Promise((resolve, reject) => this.waiting.set(job, { resolve, reject }));
    this.worker.postMessage({
      type: 'evaluate',
      job,
      module: this.stage.module,
      policies: panes.map(({ i, entry }) => ({
        text: entry.text,
        options: evalOptions(lab, i, { episodes, seed: 1000 + lab.scene.seed, trajectories, configuration, env: lab.envOptions(lab.panes[i], cfg) }),
      })),
    });
    return done.then((reports) => ({ panes, reports, cfg, seconds: (performance.now() - t0) / 1000 }));
  }
}

/** A pane's evaluation options: a physics-aware policy plays every episode to the pane's budget
 * (none, or the factor of each episode's least energy). */
function evalOptions(lab, i, o) {
  const pane = lab.panes[i];
  if (lab.entryOf(pane).aware) o.budgetRule = pane.budget;
  if (o.configuration === undefined) delete o.configuration;
  return o;
}

const STALE = 'Before the last change of scene, policy or budget: ';

/** The "Evaluate" panel. */
export class EvaluationPanel {
  constructor(stage, evaluator, views, els) {
    this.stage = stage;
    this.evaluator = evaluator;
    this.views = views;
    this.el = els; // { episodes, button, status, caption, chart }
    els.button.addEventListener('click', stage.errors.guard('evaluation', () => this.run()));
    els.episodes.addEventListener('input', () => {
      if (this.episodes() !== null) stage.errors.clear('episodes');
    });
    barChart(els.chart, [], [], { xLabel: 'press "Evaluate both policies"', yLabel: 'episodes', title: 'Evaluation' });
    // A report describes the scene, policies and budgets it ran on: once any changes, it says so.
    stage.on('rebuilt', () => {
      const text = els.status.textContent;
      if (text && !text.startsWith('Evaluating') && !text.startsWith(STALE)) els.status.textContent = STALE + text;
    });
  }

  /** The episodes asked for, or null if that is not a whole number from 1 to 200. */
  episodes() {
    const v = Number(this.el.episodes.value);
    return Number.isInteger(v) && v >= 1 && v <= 200 ? v : null;
  }

  async run() {
    const { errors, lab } = this.stage;
    errors.clear('evaluation');
    const episodes = this.episodes();
    if (episodes === null) {
      errors.show('episodes', 'Episodes must be a whole number from 1 to 200.');
      return;
    }
    errors.clear('episodes');
    if (lab.panes.every((p) => !lab.entryOf(p))) {
      errors.show('evaluation', 'Both panes are driven by you: choose a policy to evaluate.');
      return;
    }
    this.el.button.disabled = true;
    this.el.status.textContent = `Evaluating on ${episodes} episodes of this scene in the background\u2026`;
    try {
      const r = await this.evaluator.evaluate(episodes, true);
      this.show(r);
    } finally {
      this.el.button.disabled = false;
    }
  }

  show({ panes, reports, cfg, seconds }) {
    const { lab } = this.stage;
    const lines = reports.map((r, k) => {
      const { i, entry } = panes[k];
      const side = this.views[i].side.toUpperCase();
      const energy = r.meanEnergy === null ? 'no successes' : `${r.meanEnergy.toFixed(1)} J per success`;
      const within = r.withinBudget === null ? '' : `, ${(100 * r.withinBudget).toFixed(0)}% within ${entry.aware ? `the episode's budget (${lab.panes[i].budget.replace('x', '\u00d7')})` : `${r.budget} J`}`;
      const alpha = r.medianAlpha === null ? '' : `, median alpha ${r.medianAlpha.toFixed(2)}`;
      const heavy = r.heavyRate === null ? '' : `, heavy box in ${(100 * r.heavyRate).toFixed(0)}% of successes`;
      return `${side} (${entry.label}): success ${r.successRate.toFixed(2)}, ${energy}${within}${alpha}${heavy}, ${r.meanSteps.toFixed(0)} steps on average`;
    });
    this.el.status.textContent = `${lines.join('. ')}. (${reports[0].episodes} greedy episodes each, start noise ${this.stage.facts.startNoise}, ${seconds.toFixed(1)} s.)`;
    const series = reports.map((r, k) => {
      const v = this.views[panes[k].i];
      return { label: `${v.side.toUpperCase()}: ${panes[k].entry.label}`, color: v.accent, hatch: panes[k].i === 1, counts: [] };
    });
    if (cfg.goal.kind === 'region') {
      this.el.caption.textContent = 'Evaluation: alpha(tau), the share of the box path on the slippery band';
      const bins = 10;
      reports.forEach((r, k) => {
        const counts = new Array(bins).fill(0);
        for (const a of r.alpha) if (a !== null) counts[Math.min(bins - 1, Math.floor(a * bins))] += 1;
        series[k].counts = counts;
      });
      barChart(this.el.chart, series, [...Array(bins).keys()].map((b) => (b / bins).toFixed(1)), {
        xLabel: 'alpha(tau) (successful episodes)', yLabel: 'episodes', title: 'Evaluation',
      });
    } else {
      this.el.caption.textContent = 'Evaluation: which box each episode pushed out';
      reports.forEach((r, k) => {
        const ok = r.runs.filter((e) => e.summary.success);
        const heavy = ok.filter((e) => e.summary.heavyChosen).length;
        series[k].counts = [ok.length - heavy, heavy, r.episodes - ok.length];
      });
      const masses = cfg.boxes.map((b) => b.mass);
      barChart(this.el.chart, series, [`light (${Math.min(...masses)} kg)`, `heavy (${Math.max(...masses)} kg)`, 'failed'], {
        xLabel: 'box pushed out of the circle', yLabel: 'episodes', title: 'Evaluation',
      });
    }
  }
}
