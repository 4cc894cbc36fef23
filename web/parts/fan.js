// The fan: 20 greedy episodes of each pane's policy from jittered starts of the scene on screen,
// drawn faintly behind the live episode so that the difference between the panes shows at a
// glance, and summed up under each pane. Sampled again (in the evaluation worker) after every
// new start; a newer sample supersedes an older one still running.
import { KEYBOARD } from '../lab.js';

export const FAN_EPISODES = 20;

export class Fan {
  constructor(stage, evaluator, views) {
    this.stage = stage;
    this.evaluator = evaluator;
    this.views = views;
    this.job = 0; // the latest sample asked for
    this.done = 0; // the latest sample drawn
    this.summary = {}; // side -> { rough, heavy, success, energy }
    this.timer = null;
    stage.on('rebuilt', () => this.schedule());
  }

  /** Whether the fan on screen is the latest one asked for. */
  get settled() {
    return this.done > 0 && this.done === this.job;
  }

  /** Clears the fan of the old start at once and samples the new one shortly (a burst of
   * changes samples once). */
  schedule() {
    this.job++;
    this.summary = {};
    for (const v of this.views) v.setFan([], '');
    clearTimeout(this.timer);
    this.timer = setTimeout(() => this.run().catch((e) => this.stage.errors.show('fan', e)), 150);
  }

  async run() {
    const lab = this.stage.lab;
    for (const v of this.views) v.setFan([], v.pane.policyId === KEYBOARD ? '' : `Sampling ${FAN_EPISODES} episodes\u2026`);
    if (lab.panes.every((p) => p.policyId === KEYBOARD)) return;
    const mine = ++this.job;
    const r = await this.evaluator.evaluate(FAN_EPISODES, true, true);
    if (mine !== this.job) return;
    // A dragged start is exact; otherwise the seed's start is jittered by the start noise.
    const starts = lab.scene.placement ? 'from this start' : `from starts jittered by ${this.stage.facts.startNoise} m`;
    const within = (rep) => (rep.withinBudget === null ? '' : `, ${(100 * rep.withinBudget).toFixed(0)}% within budget`);
    this.summary = {};
    r.reports.forEach((rep, k) => {
      const view = this.views[r.panes[k].i];
      const ok = rep.runs.filter((e) => e.summary.success);
      const paths = rep.runs.map((e) => e.boxPaths[e.summary.pushedOut ?? 0]).filter(Boolean);
      const energy = rep.meanEnergy === null ? 'no successes' : `${rep.meanEnergy.toFixed(0)} J per success`;
      let text;
      if (r.cfg.goal.kind === 'region') {
        // The engine's measure (EvalReport.meanRoughPath: box 0's path by its footprint's share
        // on the rougher band, for any band line, over the successes); null on a floor of one mu
        // or without a success.
        const mean = rep.meanRoughPath;
        this.summary[view.side] = { rough: mean, heavy: null, success: rep.successRate, energy: rep.meanEnergy };
        const oneMu = r.cfg.floor.muBelow === r.cfg.floor.muAbove;
        const where = oneMu ? 'one mu everywhere' : mean === null ? 'no success to measure' : `box path on the rougher band ${mean.toFixed(2)} m per success`;
        text = `Grey: ${rep.episodes} episodes ${starts}. Success ${rep.successRate.toFixed(2)}, ${energy}${within(rep)}; ${where}.`;
      } else {
        const heavy = ok.filter((e) => e.summary.heavyChosen).length;
        this.summary[view.side] = { rough: null, heavy: ok.length ? heavy / ok.length : null, success: rep.successRate, energy: rep.meanEnergy };
        text = `Grey: ${rep.episodes} episodes ${starts}. Success ${rep.successRate.toFixed(2)}, ${energy}${within(rep)}; pushed the heavy box ${heavy} times, the light one ${ok.length - heavy}.`;
      }
      view.setFan(paths, text);
    });
    this.done = mine;
    this.stage.render();
  }
}
