// The two panes, each made from the one <template id="pane-template"> of index.html: a policy
// select, the scene canvas (drawn by the engine's Renderer), the touch-driving pad, the energy
// meter against the policy's budget, the action probabilities, the status, the fan's summary and
// the readout. A pane owns its DOM, its renderer, its fan of faint paths and the policy it plays
// in each task; it reads the model (`stage.lab.panes[i]`) and never changes the scene itself.
// A physics-aware policy gets its energy-budget knob in the pane's `controls` slot (none, or a
// factor of the scene's least energy, shown in joules); the policy a pane plays per task is
// `choice[task]`.
import { accent, escape, fmt, WHERE } from './dom.js';
import { BUDGET_KNOB as KNOB, KEYBOARD, budgetPhrase } from '../lab.js';

const SYMBOLS = { forward: '\u2191', 'turn left': '\u21b6', 'turn right': '\u21b7', stop: '\u25a0' };
const ORIGINS = { shipped: 'Shipped', trained: 'Trained in this tab', imported: 'Imported' };

/** One pane's view. */
export class PaneView {
  constructor(stage, side, index, Renderer) {
    this.stage = stage;
    this.side = side;
    this.index = index;
    this.accent = accent(side);
    const el = (part) => document.getElementById(`${part}-${side}`);
    this.el = {
      root: el('pane'), select: el('policy'), canvas: el('canvas'), pad: el('pad'), meter: el('meter'),
      probs: el('probs'), status: el('status'), fan: el('fan'), readout: el('readout'), controls: el('controls'),
    };
    this.renderer = new Renderer(this.el.canvas);
    this.choice = {}; // task -> the policy id this pane played there
    this.buildPad();
    this.buildBudget();
  }

  /** The energy-budget knob of a physics-aware policy; `onBudget(rule)` is called on a change
   * (set by the page: it replays the episode at the new budget). */
  buildBudget() {
    const { side } = this;
    this.el.controls.innerHTML = `<label class="budget" id="budget-label-${side}"><span class="lbl">Energy budget</span> <input id="budget-${side}" type="range" min="0" max="${KNOB.length - 1}" step="1" value="0" aria-describedby="budget-value-${side}"> <output id="budget-value-${side}" for="budget-${side}"></output></label>`;
    this.el.budget = this.el.controls.querySelector('input');
    this.el.budgetValue = this.el.controls.querySelector('output');
    this.el.budgetLabel = this.el.controls.querySelector('label');
    this.onBudget = null;
    this.el.budget.addEventListener('input', this.stage.errors.guard('budget', () => {
      const rule = KNOB[Number(this.el.budget.value)];
      if (this.onBudget) this.onBudget(rule);
    }));
  }

  /** Shows the knob for a physics-aware policy, at the pane's budget, with its joules. */
  renderBudget(entry) {
    const show = Boolean(entry && entry.aware);
    // Hidden but kept in the layout, so that both panes' canvases start at the same height.
    this.el.budgetLabel.style.visibility = show ? '' : 'hidden';
    this.el.budget.disabled = !show;
    if (!show) return;
    const rule = this.pane.budget;
    const k = KNOB.indexOf(rule);
    if (k >= 0 && Number(this.el.budget.value) !== k) this.el.budget.value = String(k);
    const joules = this.pane.env.budget();
    const least = this.pane.env.leastEnergy();
    const text = joules === undefined || joules === null
      ? `none (least: ${fmt(least, 0)} J)`
      : `${rule.replace('x', '\u00d7')} least = ${joules.toFixed(0)} J`;
    this.el.budgetValue.textContent = text;
    this.el.budget.setAttribute('aria-valuetext', `${budgetPhrase(rule)}: ${text}`);
  }

  /** The model's pane. */
  get pane() {
    return this.stage.lab.panes[this.index];
  }

  get name() {
    return `${WHERE[this.side][0].toUpperCase()}${WHERE[this.side].slice(1)} pane`;
  }

  /** What the pane plays, as a short label. */
  label() {
    const p = this.pane;
    if (p.policyId === KEYBOARD) return 'you';
    const e = this.stage.lab.entryOf(p);
    return e ? e.label : '?';
  }

  buildPad() {
    const { actions } = this.stage.facts;
    // Left, forward, right, stop: the thumb's order.
    const order = ['turn left', 'forward', 'turn right', 'stop'].map((n) => actions.indexOf(n)).filter((k) => k >= 0);
    this.el.pad.innerHTML = order.map((k) => `<button data-action="${k}" aria-label="${actions[k]}">${SYMBOLS[actions[k]] || actions[k]}</button>`).join('');
  }

  /** Fills the policy select with the task's policies by origin, and "you drive". */
  fillPolicies(task) {
    const select = this.el.select;
    select.innerHTML = '';
    for (const [origin, title] of Object.entries(ORIGINS)) {
      const entries = this.stage.catalogue.forTask(task).filter((e) => e.origin === origin);
      if (!entries.length) continue;
      const g = document.createElement('optgroup');
      g.label = title;
      for (const e of entries) {
        const o = new Option(e.label, e.id);
        if (e.description) o.title = e.description;
        g.appendChild(o);
      }
      select.appendChild(g);
    }
    select.appendChild(new Option('you drive (keys or touch)', KEYBOARD));
    select.value = this.pane.policyId;
  }

  /** The policy this pane plays in `task`: the one it played there before, if still listed. */
  policyFor(task, fallback) {
    const id = this.choice[task] ?? fallback;
    return id === KEYBOARD || this.stage.catalogue.get(id)?.tasks.includes(task) ? id : fallback;
  }

  /** The faint box paths of the fan, and its one-line summary ('' clears both). */
  setFan(paths, text) {
    this.renderer.setGhosts(paths);
    this.el.fan.textContent = text;
  }

  /** Draws the pane at the shown step; `meterScale` (J) is shared by both panes' meters. */
  render(meterScale) {
    const lab = this.stage.lab;
    const pane = this.pane;
    const entry = lab.entryOf(pane);
    const shown = lab.shown(pane);
    const last = shown[shown.length - 1] || null;
    const cfg = pane.env.config();
    const canvas = this.el.canvas;
    this.renderer.draw(pane.env, {
      accent: this.accent,
      labels: true,
      title: canvas.clientWidth >= 300 ? `${this.side.toUpperCase()}: ${this.label()}` : undefined,
      // The whole room, to scale, in both panes; the legend is the page's, under the panes.
      legend: false,
    });
    const f = Array.from(pane.env.frame());
    canvas.dataset.robot = f.slice(0, 3).map((x) => x.toFixed(4)).join(',');
    const s = pane.env.episode().summary;
    const boxes = cfg.boxes.map((b, k) => `${b.mass} kg box at (${f[3 + 3 * k].toFixed(2)}, ${f[4 + 3 * k].toFixed(2)})`).join(', ');
    canvas.setAttribute('aria-label', `${this.name}, ${this.label()}: step ${s.steps}, robot at (${f[0].toFixed(2)}, ${f[1].toFixed(2)}), ${boxes}; ${s.pushingEnergy.toFixed(1)} J so far.`);
    this.renderBudget(entry);
    this.renderMeter(s, entry, meterScale);
    this.renderProbabilities(shown.length);
    this.renderStatus(s, cfg);
    this.renderReadout(s, last, entry, cfg);
    this.el.pad.hidden = pane.policyId !== KEYBOARD;
  }

  renderMeter(s, entry, scale) {
    const budget = paneBudget(this.pane, entry);
    const meter = this.el.meter;
    const fill = meter.querySelector('.fill');
    fill.style.width = `${Math.min(100, (100 * s.pushingEnergy) / scale)}%`;
    fill.classList.toggle('over', budget !== null && s.pushingEnergy > budget);
    const limit = meter.querySelector('.limit');
    limit.hidden = budget === null;
    if (budget !== null) limit.style.left = `${Math.min(100, (100 * budget) / scale)}%`;
    meter.setAttribute('aria-valuemax', String(scale));
    meter.setAttribute('aria-valuenow', s.pushingEnergy.toFixed(1));
    // A physics-aware policy's budget is this episode's limit (above it the episode ends); a
    // Lagrangian policy's is the average it was trained towards, not a limit.
    const text = budget === null ? `${s.pushingEnergy.toFixed(1)} J pushing energy`
      : entry.aware ? `${s.pushingEnergy.toFixed(1)} J of a ${budget.toFixed(0)} J budget`
        : `${s.pushingEnergy.toFixed(1)} J (trained towards ${budget.toFixed(0)} J on average)`;
    meter.querySelector('.meter-text').textContent = text;
  }

  /** The action of the last step shown and the policy's probabilities then. */
  renderProbabilities(n) {
    const pane = this.pane;
    const { actions } = this.stage.facts;
    const probs = pane.probabilities[n - 1];
    const action = pane.actions[n - 1];
    const box = this.el.probs;
    box.innerHTML = '';
    actions.forEach((name, k) => {
      const d = document.createElement('div');
      const p = probs ? probs[k] : null;
      d.className = `p${action === k && n ? ' chosen' : ''}`;
      // The text on the cell's light ground, the probability as a bar along the bottom under it.
      d.innerHTML = `<span><b aria-hidden="true">${SYMBOLS[name] || ''}</b><i> ${name}</i>${p === null ? '' : ` ${p.toFixed(2)}`}</span><div class="bar" style="width:${p === null ? 0 : Math.round(100 * p)}%"></div>`;
      d.title = p === null ? (pane.policyId === KEYBOARD ? 'your action' : 'no step yet') : `probability of ${name}: ${p.toFixed(3)}`;
      box.appendChild(d);
    });
    box.setAttribute('aria-label', n
      ? `${this.name} took ${actions[action]}${probs ? ` with probability ${probs[action].toFixed(2)}` : ''}`
      : 'no step yet');
  }

  renderStatus(s, cfg) {
    const lab = this.stage.lab;
    const status = this.el.status;
    if (this.pane.over && lab.t >= this.pane.results.length) {
      status.textContent = s.success
        ? `Success in ${s.steps} steps, ${s.pushingEnergy.toFixed(1)} J${s.pushedOut !== null ? ` (the ${cfg.boxes[s.pushedOut].mass} kg box)` : ''}`
        : s.overBudget ? `Over its ${s.budget.toFixed(0)} J budget after ${s.steps} steps`
          : s.collidedOut ? `Ended: ${s.collisions} collisions` : `Time is up after ${s.steps} steps`;
      status.className = `status ${s.success ? 'ok' : 'bad'}`;
    } else {
      status.textContent = s.steps ? `Step ${s.steps}` : 'Ready';
      status.className = 'status';
    }
  }

  /** The readout, each term with its definition from the explainer. */
  renderReadout(s, last, entry, cfg) {
    const info = last ? last.info : null;
    const c = entry && entry.cost !== 'none' && last ? fmt(last.cost, 3) : '\u2013';
    const rows = [
      ['E(t) this step', 'def-e', info ? `${fmt(info.pushingEnergy, 2)} J` : '\u2013'],
      ['exact work, episode', 'def-exact', `${fmt(s.exactWork, 1)} J`],
      ['robot energy, episode', 'def-robot', `${fmt(s.robotEnergy, 1)} J`],
      ['c(t) (trained normaliser)', 'def-c', c],
      ['alpha(tau) so far', 'def-alpha', cfg.goal.kind === 'region' ? fmt(s.alpha, 2) : '\u2013'],
      ['return', 'def-return', fmt(s.episodeReturn, 1)],
    ];
    this.el.readout.innerHTML = rows
      .map(([name, def, v]) => `<tr><th><abbr title="${escape(document.getElementById(def).textContent.trim())}">${name}</abbr></th><td>${v}</td></tr>`)
      .join('');
  }
}

/** Makes the panes' markup from the template, one per side, into `container`. */
export function makePaneMarkup(template, container, sides) {
  for (const side of sides) {
    const where = WHERE[side];
    const html = template.innerHTML
      .replaceAll('{side}', side)
      .replaceAll('{SIDE}', side.toUpperCase())
      .replaceAll('{where}', where)
      .replaceAll('{Where}', where[0].toUpperCase() + where.slice(1));
    container.insertAdjacentHTML('beforeend', html);
  }
}

/** The energy budget a pane's episode is held to (J), or null: a physics-aware policy's is the
 * episode's own (the pane's knob); another policy's is the one it was trained to keep on average
 * (a target, not a limit of the episode). */
export function paneBudget(pane, entry) {
  if (!entry) return null;
  if (entry.aware) return pane.env.budget() ?? null;
  return entry.budget ? entry.budget.joules : null;
}

/** The energy meters' common full scale (J): the larger pane's energy or budget, with room. */
export function meterScale(lab) {
  let m = 0;
  for (const p of lab.panes) {
    const b = paneBudget(p, lab.entryOf(p));
    m = Math.max(m, p.env.episode().summary.pushingEnergy, b !== null ? b * 1.25 : 0);
  }
  return Math.max(50, Math.ceil((m * 1.1) / 10) * 10);
}

/** The legend of the scene under the panes, from the engine's renderer (its colours and words). */
export class Legend {
  constructor(box) {
    this.box = box;
    this.html = '';
  }

  render(view) {
    const entries = view.renderer.legend(view.pane.env);
    const html = entries
      .map((e) => `<span class="item"><span class="swatch ${e.kind}" style="--c:${escape(e.colour)}"></span>${escape(e.label)}</span>`)
      .join('');
    if (html !== this.html) {
      this.box.innerHTML = html;
      this.html = html;
    }
  }
}
