// The two charts of the episode on screen: the energy of each step, and the episode's energy so
// far against each pane's budget. One series per pane, told apart by colour, dash and marker.
import { lineChart } from '../charts.js';
import { paneBudget } from './panes.js';

export class EpisodePlots {
  constructor(stage, views, els) {
    this.stage = stage;
    this.views = views;
    this.el = els; // { step, energy }
  }

  series(fn) {
    return this.views.map((v, i) => ({
      label: `${v.side.toUpperCase()}: ${v.label()}`,
      color: v.accent,
      dash: i ? [6, 4] : [],
      marker: i ? 'square' : 'circle',
      points: fn(v.pane),
    }));
  }

  render() {
    const lab = this.stage.lab;
    lineChart(this.el.step, this.series((p) => lab.shown(p).map((r, k) => [k + 1, r.info.pushingEnergy])), {
      xLabel: 'step (0.1 s each)', yLabel: 'J per step', title: 'Energy per step',
    });
    const refs = this.views
      .map((v) => {
        const b = paneBudget(v.pane, lab.entryOf(v.pane));
        return b !== null ? { y: b, label: `${v.side.toUpperCase()} budget ${b.toFixed(0)} J`, color: v.accent } : null;
      })
      .filter(Boolean);
    lineChart(this.el.energy, this.series((p) => {
      let sum = 0;
      return [[0, 0]].concat(lab.shown(p).map((r, k) => [k + 1, (sum += r.info.pushingEnergy)]));
    }), { xLabel: 'step', yLabel: 'J so far', refs, title: 'Episode energy so far' });
  }
}
