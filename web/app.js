// The pushwork lab: the page around lab.js. Two panes over one scene, drawn by the engine's own
// Renderer; playback at the robot's clock, stepping back and a timeline; keyboard and touch
// driving; dragging the robot, the boxes and the goal; training and evaluation in workers; the
// scene in the URL. No bundler: the wasm package is imported straight from ../pkg.
import init, { Renderer } from '../pkg/pushwork.js';
import * as wasm from '../pkg/pushwork.js';
import { lineChart, barChart } from './charts.js';
import { ACTIONS, Catalogue, KEYBOARD, Lab, STOP, TASKS, TASK_LABELS, checkEdits, configurationCount, defaultScene } from './lab.js';
import { fromHash, toHash } from './url.js';

const $ = (id) => document.getElementById(id);
const SIDES = ['a', 'b'];
const ACCENT = { a: '#1f5fa8', b: '#b3401a' };
const KEYS = { ArrowUp: 0, ArrowLeft: 1, ArrowRight: 2, ArrowDown: 3 };
const SYMBOLS = ['\u2191', '\u21b6', '\u21b7', '\u25a0'];
const MAX_IMPORT_BYTES = 16 * 1024 * 1024;
const FAN_EPISODES = 20;

const ui = {
  lab: null,
  catalogue: null,
  index: null,          // web/policies/index.json
  loaded: new Set(),    // tasks whose shipped policies are in the catalogue
  renderers: {},
  playing: false,
  due: 0,               // steps owed to real-time playback
  lastTime: 0,
  held: null,           // the held driving key's action while playing
  trainWorker: null,
  trainJob: 0,
  trainCurve: [],
  trainTask: null,
  evalWorker: null,
  evalJob: 0,
  fanJob: 0,
  fanDone: 0,
  fan: {},
  module: null,
  choice: {},           // task -> [policy a, policy b]
  dragging: null,
  errors: [],
};
// For the end-to-end tests and the benchmark.
window.pushworkLab = ui;

// ---------------------------------------------------------------- errors
function showError(e) {
  const text = String((e && e.message) || e);
  ui.errors.push(text);
  const box = $('error');
  box.textContent = text;
  box.hidden = false;
}

function clearError() {
  $('error').hidden = true;
}

/** Runs a handler; an exception becomes a message on the page, never a dead page. */
function guard(fn) {
  return (...args) => {
    try {
      const r = fn(...args);
      if (r && typeof r.catch === 'function') r.catch(showError);
    } catch (e) {
      showError(e);
    }
  };
}

// ---------------------------------------------------------------- policies
async function loadTask(task) {
  if (ui.loaded.has(task)) return;
  const spec = ui.index.tasks[task];
  for (const p of spec.policies) {
    const res = await fetch(`policies/${p.file}`);
    if (!res.ok) throw new Error(`cannot load the shipped policy ${p.file} (HTTP ${res.status})`);
    ui.catalogue.add({ id: p.id, text: await res.text(), label: p.label, origin: 'shipped', description: p.description || '' });
  }
  ui.loaded.add(task);
}

function fillPolicySelect(side) {
  const select = $(`policy-${side}`);
  const lab = ui.lab;
  const pane = lab.panes[SIDES.indexOf(side)];
  select.innerHTML = '';
  const groups = { shipped: 'Shipped', trained: 'Trained in this tab', imported: 'Imported' };
  for (const [origin, title] of Object.entries(groups)) {
    const entries = ui.catalogue.forTask(lab.scene.task).filter((e) => e.origin === origin);
    if (!entries.length) continue;
    const g = document.createElement('optgroup');
    g.label = title;
    for (const e of entries) {
      const o = document.createElement('option');
      o.value = e.id;
      o.textContent = e.label;
      if (e.description) o.title = e.description;
      g.appendChild(o);
    }
    select.appendChild(g);
  }
  const o = document.createElement('option');
  o.value = KEYBOARD;
  o.textContent = 'you drive (keys or touch)';
  select.appendChild(o);
  select.value = pane.policyId;
}

function labelOf(pane) {
  if (pane.policyId === KEYBOARD) return 'you';
  const e = ui.lab.entryOf(pane);
  return e ? e.label : '?';
}

// ---------------------------------------------------------------- scene and panes
function syncPhysicsInputs() {
  const cfg = ui.lab.config();
  const e = ui.lab.scene.edits;
  $('mu-below').value = e.muBelow ?? cfg.floor.muBelow;
  $('mu-above').value = e.muAbove ?? cfg.floor.muAbove;
  $('masses').value = (e.masses ?? cfg.boxes.map((b) => b.mass)).join(', ');
  $('drive').value = e.drive ?? (cfg.robot && cfg.robot.drive) ?? 'fetch';
  const banded = cfg.floor.muBelow !== cfg.floor.muAbove || ui.lab.scene.task === 'friction';
  $('mu-above-label').hidden = !banded;
  $('mu-below-label').firstChild.textContent = banded ? 'mu below y = 0 ' : 'mu ';
  const n = configurationCount(cfg);
  $('config-label').hidden = n <= 1 && !ui.lab.scene.placement;
  const sel = $('configuration');
  if (sel.options.length !== n) {
    sel.innerHTML = '';
    for (let i = 0; i < n; i++) sel.add(new Option(String(i), String(i)));
  }
  sel.value = String(Math.min(ui.lab.scene.configuration, n - 1));
  sel.disabled = !!ui.lab.scene.placement;
  $('clear-drag').hidden = !(ui.lab.scene.placement || ui.lab.scene.goal);
  $('seed').value = ui.lab.scene.seed;
}

function taskNote() {
  const spec = ui.index.tasks[ui.lab.scene.task];
  $('task-note').textContent = spec.note || '';
  $('task-note').classList.remove('open');
}

function writeUrl() {
  const hash = toHash(ui.lab.scene, ui.lab.panes.map((p) => p.policyId));
  history.replaceState(null, '', `#${hash}`);
}

/** Rebuilds both panes from the scene; on failure the lab stays as it was and says why. */
function rebuild() {
  ui.lab.rebuild();
  ui.playing = false;
  ui.due = 0;
  // The fan of the old scene must not linger over the new one while the new one is sampled.
  ui.fanJob++;
  ui.fan = {};
  for (const side of SIDES) {
    ui.renderers[side].setGhosts([]);
    $(`fan-${side}`).textContent = '';
  }
  updatePlayButton();
  writeUrl();
  syncPhysicsInputs();
  render();
  clearTimeout(ui.fanTimer);
  ui.fanTimer = setTimeout(() => runFan().catch(showError), 150);
}

async function setTask(task, policies) {
  const lab = ui.lab;
  await loadTask(task);
  const spec = ui.index.tasks[task];
  const prev = lab.scene;
  // Remember this task's choice of policies, and restore the next task's.
  ui.choice[prev.task] = lab.panes.map((p) => p.policyId);
  const chosen = policies || ui.choice[task] || spec.default;
  lab.scene = { ...defaultScene(task), seed: prev.seed };
  lab.panes.forEach((p, i) => {
    const id = chosen[i];
    p.policyId = id === KEYBOARD || ui.catalogue.get(id)?.task === task ? id : spec.default[i];
  });
  $('task').value = task;
  for (const s of SIDES) fillPolicySelect(s);
  taskNote();
  rebuild();
}

// ---------------------------------------------------------------- drawing
function fmt(v, digits = 1) {
  return v === null || v === undefined || !Number.isFinite(v) ? '\u2013' : v.toFixed(digits);
}

function renderPane(pane, i) {
  const side = SIDES[i];
  const lab = ui.lab;
  const entry = lab.entryOf(pane);
  const shown = lab.shown(pane);
  const last = shown[shown.length - 1] || null;
  const cfg = pane.env.config();
  const canvas = $(`canvas-${side}`);
  ui.renderers[side].draw(pane.env, {
    accent: ACCENT[side],
    view: viewOf(cfg),
    legend: canvas.clientWidth >= 420,
    labels: true,
    title: canvas.clientWidth >= 300 ? `${side.toUpperCase()}: ${labelOf(pane)}` : undefined,
  });
  const f = Array.from(pane.env.frame());
  canvas.dataset.robot = f.slice(0, 3).map((x) => x.toFixed(4)).join(',');
  const ep = pane.env.episode();
  const s = ep.summary;
  const boxes = cfg.boxes.map((b, k) => `${b.mass} kg box at (${f[3 + 3 * k].toFixed(2)}, ${f[4 + 3 * k].toFixed(2)})`).join(', ');
  canvas.setAttribute(
    'aria-label',
    `${side === 'a' ? 'Left' : 'Right'} pane, ${labelOf(pane)}: step ${s.steps}, robot at (${f[0].toFixed(2)}, ${f[1].toFixed(2)}), ${boxes}; ${s.pushingEnergy.toFixed(1)} J so far.`,
  );
  // Energy meter against the budget line.
  const budget = entry && entry.budget ? entry.budget.joules : null;
  const scale = meterScale();
  const meter = $(`meter-${side}`);
  const fill = meter.querySelector('.fill');
  fill.style.width = `${Math.min(100, (100 * s.pushingEnergy) / scale)}%`;
  fill.classList.toggle('over', budget !== null && s.pushingEnergy > budget);
  const limit = meter.querySelector('.limit');
  limit.hidden = budget === null;
  if (budget !== null) limit.style.left = `${Math.min(100, (100 * budget) / scale)}%`;
  meter.setAttribute('aria-valuemax', String(scale));
  meter.setAttribute('aria-valuenow', s.pushingEnergy.toFixed(1));
  meter.querySelector('.meter-text').textContent = budget !== null
    ? `${s.pushingEnergy.toFixed(1)} J of a ${budget} J budget`
    : `${s.pushingEnergy.toFixed(1)} J pushing energy`;
  // The action of the last step and the policy's probabilities then.
  const probs = pane.probabilities[shown.length - 1];
  const action = pane.actions[shown.length - 1];
  const box = $(`probs-${side}`);
  box.innerHTML = '';
  ACTIONS.forEach((name, k) => {
    const d = document.createElement('div');
    const p = probs ? probs[k] : null;
    d.className = `p${action === k && shown.length ? ' chosen' : ''}`;
    d.innerHTML = `<div class="bar" style="height:${p === null ? 0 : Math.round(100 * p)}%"></div><span><b aria-hidden="true">${SYMBOLS[k]}</b><i> ${name}</i>${p === null ? '' : ` ${p.toFixed(2)}`}</span>`;
    d.title = p === null ? (pane.policyId === KEYBOARD ? 'your action' : 'no step yet') : `probability of ${name}: ${p.toFixed(3)}`;
    box.appendChild(d);
  });
  box.setAttribute('aria-label', shown.length
    ? `${side === 'a' ? 'Left' : 'Right'} pane took ${ACTIONS[action]}${probs ? ` with probability ${probs[action].toFixed(2)}` : ''}`
    : 'no step yet');
  // Status.
  const status = $(`status-${side}`);
  if (pane.over && lab.t >= pane.results.length) {
    status.textContent = s.success
      ? `Success in ${s.steps} steps, ${s.pushingEnergy.toFixed(1)} J${s.pushedOut !== null ? ` (the ${cfg.boxes[s.pushedOut].mass} kg box)` : ''}`
      : s.collidedOut ? `Ended: ${s.collisions} collisions` : `Time is up after ${s.steps} steps`;
    status.className = `status ${s.success ? 'ok' : 'bad'}`;
  } else {
    status.textContent = s.steps ? `Step ${s.steps}` : 'Ready';
    status.className = 'status';
  }
  // Readout with explanations.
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
  $(`readout-${side}`).innerHTML = rows
    .map(([name, def, v]) => `<tr><th><abbr title="${document.getElementById(def).textContent.trim().replace(/"/g, '&quot;')}">${name}</abbr></th><td>${v}</td></tr>`)
    .join('');
  $(`pad-${side}`).hidden = pane.policyId !== KEYBOARD;
}

/** The part of the floor worth drawing: the room, or for a goal circle the circle and a margin. */
function viewOf(cfg) {
  if (cfg.goal.kind !== 'leave-circle') return undefined;
  const c = cfg.goal.centre || [cfg.robotStart.x, cfg.robotStart.y];
  const r = cfg.goal.radius + 0.9;
  const room = cfg.room;
  return {
    xMin: Math.max(room.xMin, c[0] - r), xMax: Math.min(room.xMax, c[0] + r),
    yMin: Math.max(room.yMin, c[1] - r), yMax: Math.min(room.yMax, c[1] + r),
  };
}

function meterScale() {
  let m = 0;
  for (const p of ui.lab.panes) {
    const e = ui.lab.entryOf(p);
    m = Math.max(m, p.env.episode().summary.pushingEnergy, e && e.budget ? e.budget.joules * 1.25 : 0);
  }
  return Math.max(50, Math.ceil((m * 1.1) / 10) * 10);
}

function renderCharts() {
  const lab = ui.lab;
  const series = (fn) => lab.panes.map((p, i) => ({
    label: `${SIDES[i].toUpperCase()}: ${labelOf(p)}`,
    color: ACCENT[SIDES[i]],
    dash: i ? [6, 4] : [],
    marker: i ? 'square' : 'circle',
    points: fn(p),
  }));
  lineChart($('chart-step'), series((p) => lab.shown(p).map((r, k) => [k + 1, r.info.pushingEnergy])), {
    xLabel: 'step (0.1 s each)', yLabel: 'J per step', title: 'Energy per step',
  });
  const refs = lab.panes
    .map((p, i) => {
      const e = lab.entryOf(p);
      return e && e.budget ? { y: e.budget.joules, label: `${SIDES[i].toUpperCase()} budget ${e.budget.joules} J`, color: ACCENT[SIDES[i]] } : null;
    })
    .filter(Boolean);
  lineChart($('chart-energy'), series((p) => {
    let sum = 0;
    return [[0, 0]].concat(lab.shown(p).map((r, k) => [k + 1, (sum += r.info.pushingEnergy)]));
  }), { xLabel: 'step', yLabel: 'J so far', refs, title: 'Episode energy so far' });
}

function renderTrainChart() {
  const c = ui.trainCurve;
  const budget = c.budget;
  lineChart($('chart-train'), [
    { label: 'success rate (x100 %)', color: '#146c2e', marker: 'triangle', points: c.map((p) => [p.steps / 1000, p.successRate === null ? NaN : 100 * p.successRate]) },
    { label: 'energy of successes (J)', color: '#7a4b00', dash: [5, 3], marker: 'square', points: c.map((p) => [p.steps / 1000, p.successEnergy === null ? NaN : p.successEnergy]) },
  ], {
    xLabel: 'training steps (thousands)', yLabel: '% or J', yMin: 0,
    refs: budget ? [{ y: budget, label: `budget ${budget} J`, color: '#7a4b00' }] : [],
    title: 'Training',
  });
}

function renderTimeline() {
  const lab = ui.lab;
  const tl = $('timeline');
  tl.max = String(lab.recorded);
  tl.value = String(lab.t);
  $('timeline-value').textContent = `${lab.t} / ${lab.recorded}`;
  $('back').disabled = lab.t === 0;
}

function render() {
  ui.lab.panes.forEach(renderPane);
  renderCharts();
  renderTimeline();
}

// ---------------------------------------------------------------- playback
function updatePlayButton() {
  $('play').innerHTML = ui.playing ? '&#10074;&#10074; Pause' : '&#9654; Play';
  $('play').setAttribute('aria-pressed', String(ui.playing));
}

function stepOnce() {
  const lab = ui.lab;
  if (lab.over && lab.t >= lab.recorded) return false;
  if (lab.t < lab.recorded && !lab.panes.some((p) => p.policyId === KEYBOARD)) {
    lab.seek(lab.t + 1);
  } else {
    lab.step();
  }
  return true;
}

function frame(now) {
  try {
    if (ui.playing) {
      const rate = Number($('speed').value);
      const dt = Math.min(0.25, (now - ui.lastTime) / 1000);
      ui.due += dt * rate;
      let n = Math.floor(ui.due);
      ui.due -= n;
      n = Math.min(n, 400);
      let moved = false;
      for (let k = 0; k < n; k++) {
        if (ui.held !== null) ui.lab.keyAction = ui.held;
        const ok = stepOnce();
        ui.lab.keyAction = STOP;
        if (!ok) break;
        moved = true;
      }
      if (ui.lab.over && ui.lab.t >= ui.lab.recorded) {
        ui.playing = false;
        updatePlayButton();
      }
      if (moved || !ui.playing) render();
    }
  } catch (e) {
    ui.playing = false;
    updatePlayButton();
    showError(e);
  }
  ui.lastTime = now;
  requestAnimationFrame(frame);
}

function togglePlay() {
  const lab = ui.lab;
  if (!ui.playing && lab.over && lab.t >= lab.recorded) lab.seek(0);
  ui.playing = !ui.playing;
  ui.due = 0;
  updatePlayButton();
  render();
}

// ---------------------------------------------------------------- physics edits
function readEdits() {
  const cfg = ui.lab.config();
  const edits = {};
  const problems = [];
  const num = (id, name) => {
    const s = $(id).value.trim();
    if (s === '') return undefined;
    const v = Number(s);
    if (!Number.isFinite(v)) problems.push(`${name}: "${s}" is not a number`);
    return v;
  };
  const muB = num('mu-below', 'mu below');
  const muA = $('mu-above-label').hidden ? muB : num('mu-above', 'mu above');
  if (muB !== undefined && muB !== cfg.floor.muBelow) edits.muBelow = muB;
  if (muA !== undefined && muA !== cfg.floor.muAbove) edits.muAbove = muA;
  const ms = $('masses').value.trim();
  if (ms) {
    const masses = ms.split(/[,\s]+/).filter(Boolean).map(Number);
    if (masses.join() !== cfg.boxes.map((b) => b.mass).join()) edits.masses = masses;
  }
  const drive = $('drive').value;
  if (drive !== ((cfg.robot && cfg.robot.drive) || 'fetch')) edits.drive = drive;
  problems.push(...checkEdits(edits, cfg.boxes.length));
  return { edits, problems };
}

function applyPhysics() {
  clearError();
  const { edits, problems } = readEdits();
  if (problems.length) {
    showError(`Not applied: ${problems.join('; ')}. The scene is unchanged.`);
    return;
  }
  const before = ui.lab.scene.edits;
  ui.lab.scene.edits = { ...before, ...edits };
  for (const k of ['muBelow', 'muAbove', 'masses', 'drive']) if (!(k in edits)) delete ui.lab.scene.edits[k];
  try {
    rebuild();
  } catch (e) {
    ui.lab.scene.edits = before;
    rebuild();
    showError(`Not applied: ${e.message || e}. The scene is unchanged.`);
  }
}

// ---------------------------------------------------------------- driving and dragging
function keyboardPane() {
  return ui.lab.panes.some((p) => p.policyId === KEYBOARD);
}

function drive(action) {
  if (ui.playing) {
    ui.held = action;
    return;
  }
  ui.lab.keyAction = action;
  stepOnce();
  ui.lab.keyAction = STOP;
  render();
}

function canvasPoint(canvas, ev) {
  const r = canvas.getBoundingClientRect();
  return [ev.clientX - r.left, ev.clientY - r.top];
}

function setupDragging(side) {
  const canvas = $(`canvas-${side}`);
  const pane = () => ui.lab.panes[SIDES.indexOf(side)];
  canvas.addEventListener('pointerdown', guard((ev) => {
    const [x, y] = canvasPoint(canvas, ev);
    if (ui.lab.t > 0) ui.lab.seek(0);
    const hit = ui.renderers[side].pick(pane().env, x, y);
    if (!hit) return;
    ui.playing = false;
    updatePlayButton();
    const [wx, wy] = ui.renderers[side].worldAt(x, y);
    ui.dragging = { side, hit, moved: false, offset: [hit.x - wx, hit.y - wy] };
    canvas.setPointerCapture(ev.pointerId);
    canvas.style.cursor = 'grabbing';
  }));
  canvas.addEventListener('pointermove', guard((ev) => {
    const d = ui.dragging;
    if (!d || d.side !== side) return;
    const [x, y] = canvasPoint(canvas, ev);
    const [wx, wy] = ui.renderers[side].worldAt(x, y);
    if (ui.lab.drag(d.hit.kind, d.hit.index, wx + d.offset[0], wy + d.offset[1])) {
      d.moved = true;
      render();
    }
  }));
  const end = guard(() => {
    if (!ui.dragging) return;
    const moved = ui.dragging.moved;
    ui.dragging = null;
    canvas.style.cursor = '';
    if (moved) {
      writeUrl();
      syncPhysicsInputs();
      render();
      runFan().catch(showError);
    }
  });
  canvas.addEventListener('pointerup', end);
  canvas.addEventListener('pointercancel', end);
  canvas.addEventListener('wheel', guard((ev) => {
    const [x, y] = canvasPoint(canvas, ev);
    const hit = ui.renderers[side].pick(pane().env, x, y);
    if (!hit || hit.kind !== 'robot') return;
    ev.preventDefault();
    ui.lab.turnRobot(ev.deltaY > 0 ? -0.15 : 0.15);
    writeUrl();
    render();
  }), { passive: false });
}

// ---------------------------------------------------------------- training
function trainRecipe() {
  const lab = ui.lab;
  const cost = $('train-cost').value;
  const budgetValue = Number($('train-budget').value);
  const useBudget = cost === 'budget';
  const recipe = {
    task: lab.scene.task,
    cost: useBudget ? 'none' : cost,
    seed: lab.scene.seed + 1,
    steps: Number($('train-steps').value),
  };
  if (useBudget) recipe.budget = budgetValue;
  if (lab.scene.task !== 'friction') recipe.observation = 'robot';
  if (lab.scene.edits.drive) recipe.drive = lab.scene.edits.drive;
  return recipe;
}

function budgetLabel() {
  const useBudget = $('train-cost').value === 'budget';
  $('train-budget').disabled = !useBudget;
  $('train-budget-value').textContent = useBudget ? `${$('train-budget').value} J` : 'none';
}

function startTraining() {
  clearError();
  if (ui.trainWorker) return;
  const recipe = trainRecipe();
  const job = ++ui.trainJob;
  ui.trainCurve = [];
  ui.trainCurve.budget = recipe.budget || null;
  ui.trainTask = recipe.task;
  renderTrainChart();
  const worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
  ui.trainWorker = worker;
  $('train-start').disabled = true;
  $('train-stop').disabled = false;
  $('train-status').textContent = `Training a ${recipe.task} policy (${recipe.budget ? `budget ${recipe.budget} J` : recipe.cost})\u2026`;
  const finish = () => {
    worker.terminate();
    ui.trainWorker = null;
    $('train-start').disabled = false;
    $('train-stop').disabled = true;
  };
  worker.onerror = (ev) => {
    finish();
    showError(`training stopped: ${ev.message || 'the worker failed'}`);
  };
  worker.onmessage = guard((ev) => {
    const m = ev.data;
    if (m.job !== job) return;
    if (m.type === 'progress') {
      const p = m.progress;
      ui.trainCurve.push(p);
      $('train-progress').value = p.steps / p.totalSteps;
      const sr = p.successRate === null ? 'no episode finished yet' : `success ${p.successRate.toFixed(2)}`;
      const energy = p.successEnergy === null ? '' : `, ${p.successEnergy.toFixed(0)} J per success`;
      const lam = recipe.budget ? `, multiplier ${p.lagrangeMultiplier.toFixed(2)}` : '';
      $('train-status').textContent = `${(p.steps / 1000).toFixed(0)}k of ${(p.totalSteps / 1000).toFixed(0)}k steps, ${m.seconds.toFixed(0)} s: ${sr}${energy}${lam} (sampled actions)`;
      renderTrainChart();
    } else if (m.type === 'policy') {
      finish();
      adoptTrained(m, recipe);
    } else if (m.type === 'error') {
      finish();
      showError(`training failed: ${m.message}`);
    }
  });
  worker.postMessage({ type: 'train', job, module: ui.module, recipe });
}

function adoptTrained(m, recipe) {
  const n = ui.catalogue.counter + 1;
  const what = recipe.budget ? `budget ${recipe.budget} J` : recipe.cost === 'none' ? 'no cost' : recipe.cost;
  const label = m.stopped
    ? `trained #${n}: ${what}, stopped at ${(m.steps / 1000).toFixed(0)}k of ${(recipe.steps / 1000).toFixed(0)}k steps`
    : `trained #${n}: ${what}, ${(m.steps / 1000).toFixed(0)}k steps`;
  const entry = ui.catalogue.add({ id: ui.catalogue.nextId('trained'), text: m.json, label, origin: 'trained' });
  if (entry.task !== ui.lab.scene.task) {
    $('train-status').textContent = `Done in ${m.seconds.toFixed(0)} s: "${label}" is in the policy lists of the ${entry.task} scene (you switched scenes while it trained).`;
    return;
  }
  for (const s of SIDES) fillPolicySelect(s);
  if (m.stopped) {
    $('train-status').textContent = `Stopped after ${m.seconds.toFixed(0)} s: the partly trained policy is in the policy lists as "${label}"; the panes are unchanged.`;
    return;
  }
  ui.lab.panes[0].policyId = entry.id;
  fillPolicySelect('a');
  rebuild();
  $('train-status').textContent = `Done in ${m.seconds.toFixed(0)} s: "${label}" now plays on the left. Evaluate to see how often it succeeds with greedy actions.`;
}

// ---------------------------------------------------------------- import and export
function exportPolicy() {
  const pane = ui.lab.panes[0];
  const entry = ui.lab.entryOf(pane);
  if (!entry) {
    showError('The left pane is driven by you: choose a policy there to export it.');
    return;
  }
  const blob = new Blob([entry.text], { type: 'application/json' });
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = `${entry.task}-${entry.id}.json`;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

async function importPolicy(file) {
  clearError();
  if (file.size > MAX_IMPORT_BYTES) {
    showError(`Cannot import ${file.name}: ${file.size} bytes, above the 16 MiB a policy may be.`);
    return;
  }
  let entry;
  try {
    entry = ui.catalogue.add({ id: ui.catalogue.nextId('imported'), text: await file.text(), label: `imported: ${file.name}`, origin: 'imported' });
  } catch (e) {
    showError(`Cannot import ${file.name}: ${e.message || e}`);
    return;
  }
  if (entry.task !== ui.lab.scene.task) {
    $('train-status').textContent = `Imported ${file.name}: a ${entry.task} policy, listed in that scene.`;
    return;
  }
  ui.lab.panes[0].policyId = entry.id;
  for (const s of SIDES) fillPolicySelect(s);
  rebuild();
  $('train-status').textContent = `Imported ${file.name}: it plays on the left.`;
}

// ---------------------------------------------------------------- evaluation
/** Evaluates the panes' policies on the scene in the worker: `{ panes, reports, cfg, seconds }`. */
/** Greedy episodes of each pane's policy in the worker. `sceneOnly`: all in the scene's own
 * configuration (the fan), otherwise cycling through every configuration (the evaluation). */
function evaluatePanes(episodes, trajectories, sceneOnly = false) {
  const lab = ui.lab;
  const cfg = lab.config();
  const panes = lab.panes.map((p, i) => ({ p, i, entry: lab.entryOf(p) })).filter((x) => x.entry);
  if (!ui.evalWorker) {
    ui.evalWorker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
    ui.evalWaiting = new Map();
    ui.evalWorker.onmessage = (ev) => {
      const w = ui.evalWaiting.get(ev.data.job);
      if (!w) return;
      ui.evalWaiting.delete(ev.data.job);
      if (ev.data.type === 'error') w.reject(new Error(`evaluation failed: ${ev.data.message}`));
      else w.resolve(ev.data.reports);
    };
  }
  const job = ++ui.evalJob;
  const t0 = performance.now();
  const edits = { ...lab.scene.edits };
  const configuration = sceneOnly && configurationCount(cfg) > 1 ? lab.scene.configuration : undefined;
  const done = new Promise((resolve, reject) => ui.evalWaiting.set(job, { resolve, reject }));
  ui.evalWorker.postMessage({
    type: 'evaluate',
    job,
    module: ui.module,
    policies: panes.map(({ entry }) => ({
      text: entry.text,
      options: { episodes, seed: 1000 + lab.scene.seed, trajectories, configuration, env: { ...edits, config: cfg, observation: entry.frame } },
    })),
  });
  return done.then((reports) => ({ panes, reports, cfg, seconds: (performance.now() - t0) / 1000, job }));
}

async function evaluateBoth() {
  clearError();
  const episodes = Math.floor(Number($('eval-episodes').value));
  if (!(episodes >= 1 && episodes <= 200)) {
    showError('Episodes must be a whole number from 1 to 200.');
    return;
  }
  if (ui.lab.panes.every((p) => p.policyId === KEYBOARD)) {
    showError('Both panes are driven by you: choose a policy to evaluate.');
    return;
  }
  $('evaluate').disabled = true;
  $('eval-status').textContent = `Evaluating on ${episodes} episodes of this scene in the background\u2026`;
  try {
    const r = await evaluatePanes(episodes, true);
    showReports(r.panes, r.reports, r.cfg, r.seconds);
  } finally {
    $('evaluate').disabled = false;
  }
}

/** The length (m) of a path over the band of higher friction. */
function roughLength(path, floor) {
  const rough = floor.muAbove > floor.muBelow ? (y) => y >= (floor.splitY ?? 0) : (y) => y < (floor.splitY ?? 0);
  let sum = 0;
  for (let k = 1; k < path.length; k++) {
    const [x0, y0] = path[k - 1];
    const [x1, y1] = path[k];
    if (rough(0.5 * (y0 + y1))) sum += Math.hypot(x1 - x0, y1 - y0);
  }
  return sum;
}

/** The spread of each policy over a few episodes of the scene, drawn faintly behind the live
 * episode (so that the difference between the panes shows at a glance) and summed up below it. */
async function runFan() {
  const lab = ui.lab;
  const sides = lab.panes.map((p, i) => [p, SIDES[i]]);
  for (const [p, side] of sides) {
    ui.renderers[side].setGhosts([]);
    $(`fan-${side}`).textContent = p.policyId === KEYBOARD ? '' : 'Sampling 20 episodes\u2026';
  }
  if (lab.panes.every((p) => p.policyId === KEYBOARD)) return;
  const mine = ++ui.fanJob;
  const r = await evaluatePanes(FAN_EPISODES, true, true);
  if (mine !== ui.fanJob) return;
  const floor = r.cfg.floor;
  ui.fan = {};
  r.reports.forEach((rep, k) => {
    const side = SIDES[r.panes[k].i];
    const ok = rep.runs.filter((e) => e.summary.success);
    const paths = rep.runs.map((e) => e.boxPaths[e.summary.pushedOut ?? 0]).filter(Boolean);
    ui.renderers[side].setGhosts(paths);
    let text;
    const energy = rep.meanEnergy === null ? 'no successes' : `${rep.meanEnergy.toFixed(0)} J per success`;
    if (r.cfg.goal.kind === 'region') {
      const rough = rep.runs.map((e) => roughLength(e.boxPaths[0], floor));
      const mean = rough.reduce((a, b) => a + b, 0) / Math.max(1, rough.length);
      ui.fan[side] = { rough: mean, heavy: null, success: rep.successRate, energy: rep.meanEnergy };
      text = `Grey: ${rep.episodes} episodes from jittered starts. Success ${rep.successRate.toFixed(2)}, ${energy}; box path on the rough band ${mean.toFixed(2)} m on average.`;
    } else {
      const heavy = ok.filter((e) => e.summary.heavyChosen).length;
      ui.fan[side] = { rough: null, heavy: ok.length ? heavy / ok.length : null, success: rep.successRate, energy: rep.meanEnergy };
      text = `Grey: ${rep.episodes} episodes from jittered starts. Success ${rep.successRate.toFixed(2)}, ${energy}; pushed the heavy box ${heavy} times, the light one ${ok.length - heavy}.`;
    }
    $(`fan-${side}`).textContent = text;
  });
  ui.fanDone = mine;
  render();
}

function showReports(panes, reports, cfg, seconds) {
  const lines = reports.map((r, k) => {
    const { i, entry } = panes[k];
    const side = SIDES[i].toUpperCase();
    const energy = r.meanEnergy === null ? 'no successes' : `${r.meanEnergy.toFixed(1)} J per success`;
    const within = r.withinBudget === null ? '' : `, ${(100 * r.withinBudget).toFixed(0)}% within ${r.budget} J`;
    const alpha = r.medianAlpha === null ? '' : `, median alpha ${r.medianAlpha.toFixed(2)}`;
    const heavy = r.heavyRate === null ? '' : `, heavy box in ${(100 * r.heavyRate).toFixed(0)}% of successes`;
    return `${side} (${entry.label}): success ${r.successRate.toFixed(2)}, ${energy}${within}${alpha}${heavy}, ${r.meanSteps.toFixed(0)} steps on average`;
  });
  $('eval-status').textContent = `${lines.join('. ')}. (${reports[0].episodes} greedy episodes each, start noise 0.05, ${seconds.toFixed(1)} s.)`;
  const series = reports.map((r, k) => ({
    label: `${SIDES[panes[k].i].toUpperCase()}: ${panes[k].entry.label}`,
    color: ACCENT[SIDES[panes[k].i]],
    hatch: panes[k].i === 1,
    counts: [],
  }));
  if (cfg.goal.kind === 'region') {
    $('hist-caption').textContent = 'Evaluation: alpha(tau), the share of the box path on the slippery band';
    const bins = 10;
    reports.forEach((r, k) => {
      const counts = new Array(bins).fill(0);
      for (const a of r.alpha) if (a !== null) counts[Math.min(bins - 1, Math.floor(a * bins))] += 1;
      series[k].counts = counts;
    });
    barChart($('chart-hist'), series, [...Array(bins).keys()].map((b) => (b / bins).toFixed(1)), {
      xLabel: 'alpha(tau) (successful episodes)', yLabel: 'episodes', title: 'Evaluation',
    });
  } else {
    $('hist-caption').textContent = 'Evaluation: which box each episode pushed out';
    const heavyMass = Math.max(...cfg.boxes.map((b) => b.mass));
    reports.forEach((r, k) => {
      const ok = r.runs.filter((e) => e.summary.success);
      const heavy = ok.filter((e) => e.summary.heavyChosen).length;
      series[k].counts = [ok.length - heavy, heavy, r.episodes - ok.length];
    });
    const light = Math.min(...cfg.boxes.map((b) => b.mass));
    barChart($('chart-hist'), series, [`light (${light} kg)`, `heavy (${heavyMass} kg)`, 'failed'], {
      xLabel: 'box pushed out of the circle', yLabel: 'episodes', title: 'Evaluation',
    });
  }
}

// ---------------------------------------------------------------- start
function setupControls() {
  $('task').addEventListener('change', guard(() => setTask($('task').value)));
  SIDES.forEach((side, i) => {
    $(`policy-${side}`).addEventListener('change', guard(() => {
      const select = $(`policy-${side}`);
      ui.lab.panes[i].policyId = select.value;
      rebuild();
      if (select.value === KEYBOARD) {
        // Arrow keys now drive: take the focus off the select, which would eat them.
        select.blur();
        $(`canvas-${side}`).focus();
      }
    }));
    $(`pad-${side}`).addEventListener('click', guard((ev) => {
      const b = ev.target.closest('button');
      if (b) drive(Number(b.dataset.action));
    }));
    setupDragging(side);
  });
  $('play').addEventListener('click', guard(togglePlay));
  $('task-note').addEventListener('click', () => $('task-note').classList.toggle('open'));
  $('step').addEventListener('click', guard(() => {
    ui.playing = false;
    updatePlayButton();
    stepOnce();
    render();
  }));
  $('back').addEventListener('click', guard(() => {
    ui.playing = false;
    updatePlayButton();
    ui.lab.stepBack();
    render();
  }));
  $('reset').addEventListener('click', guard(() => {
    clearError();
    rebuild();
  }));
  $('timeline').addEventListener('input', guard(() => {
    ui.playing = false;
    updatePlayButton();
    ui.lab.seek(Number($('timeline').value));
    render();
  }));
  $('seed').addEventListener('change', guard(() => {
    const v = Number($('seed').value);
    if (!Number.isInteger(v) || v < 0 || v > 2 ** 31) {
      showError('The seed must be a whole number from 0 to 2147483648.');
      $('seed').value = ui.lab.scene.seed;
      return;
    }
    ui.lab.scene.seed = v;
    rebuild();
  }));
  $('configuration').addEventListener('change', guard(() => {
    ui.lab.scene.configuration = Number($('configuration').value);
    rebuild();
  }));
  $('clear-drag').addEventListener('click', guard(() => {
    ui.lab.scene.placement = null;
    ui.lab.scene.goal = null;
    rebuild();
  }));
  $('apply').addEventListener('click', guard(applyPhysics));
  $('physics-defaults').addEventListener('click', guard(() => {
    ui.lab.scene.edits = {};
    clearError();
    rebuild();
  }));
  $('copy-link').addEventListener('click', guard(async () => {
    writeUrl();
    try {
      await navigator.clipboard.writeText(location.href);
      $('link-status').textContent = 'Link copied.';
    } catch {
      $('link-status').textContent = `Link: ${location.href}`;
    }
  }));
  $('train-cost').addEventListener('change', budgetLabel);
  $('train-budget').addEventListener('input', budgetLabel);
  $('train-start').addEventListener('click', guard(startTraining));
  $('train-stop').addEventListener('click', () => ui.trainWorker && ui.trainWorker.postMessage({ type: 'stop' }));
  $('export').addEventListener('click', guard(exportPolicy));
  $('import').addEventListener('change', guard(async (ev) => {
    const f = ev.target.files[0];
    ev.target.value = '';
    if (f) await importPolicy(f);
  }));
  $('evaluate').addEventListener('click', guard(evaluateBoth));
  document.addEventListener('keydown', guard((ev) => {
    const t = ev.target;
    const typing = t instanceof HTMLInputElement && t.type !== 'range' && t.type !== 'checkbox' || t instanceof HTMLTextAreaElement;
    if (typing || ev.ctrlKey || ev.metaKey || ev.altKey) return;
    if (ev.key in KEYS && keyboardPane()) {
      if (t instanceof HTMLSelectElement) t.blur();
      ev.preventDefault();
      drive(KEYS[ev.key]);
      return;
    }
    if (t instanceof HTMLSelectElement || t instanceof HTMLButtonElement && ev.key === ' ') return;
    if (ev.key === ' ') {
      ev.preventDefault();
      togglePlay();
    } else if (ev.key === '.') {
      $('step').click();
    } else if (ev.key === ',') {
      $('back').click();
    } else if (ev.key === 'r' || ev.key === 'R') {
      $('reset').click();
    }
  }));
  document.addEventListener('keyup', (ev) => {
    if (ev.key in KEYS && KEYS[ev.key] === ui.held) ui.held = null;
  });
  window.addEventListener('resize', () => {
    for (const s of SIDES) ui.renderers[s].fit();
    render();
  });
  window.addEventListener('hashchange', guard(() => applyHash(location.hash)));
}

async function applyHash(hash) {
  const { scene, policies, problems } = fromHash(hash);
  const task = scene.task || ui.lab.scene.task;
  await setTask(task, policies.map((p, i) => p || ui.index.tasks[task].default[i]));
  const missing = policies.filter((p) => p && p !== KEYBOARD && !ui.catalogue.get(p));
  if (missing.length) problems.push(`policies ${missing.join(', ')}: not in this lab (trained or imported policies live only in the tab that made them); showing the defaults`);
  const lab = ui.lab;
  const before = structuredClone(lab.scene);
  Object.assign(lab.scene, { ...scene, task, edits: { ...scene.edits } });
  const editProblems = checkEdits(lab.scene.edits, lab.config().boxes.length);
  if (editProblems.length) {
    problems.push(...editProblems);
    lab.scene.edits = {};
  }
  try {
    rebuild();
  } catch (e) {
    problems.push(`the scene in the link cannot be built (${e.message || e}); showing the task's own`);
    lab.scene = before;
    rebuild();
  }
  if (problems.length) showError(`Parts of the link were not used: ${problems.join('; ')}.`);
}

async function main() {
  const bytes = await (await fetch(new URL('../pkg/pushwork_bg.wasm', import.meta.url))).arrayBuffer();
  ui.module = await WebAssembly.compile(bytes);
  await init({ module_or_path: ui.module });
  const res = await fetch('policies/index.json');
  if (!res.ok) throw new Error(`cannot load policies/index.json (HTTP ${res.status})`);
  ui.index = await res.json();
  ui.catalogue = new Catalogue(wasm);
  ui.lab = new Lab(wasm, ui.catalogue);
  for (const t of TASKS) $('task').add(new Option(TASK_LABELS[t], t));
  const costs = [
    ['budget', 'no cost, under an energy budget (constrained PPO)'],
    ['none', 'no physical cost (time only)'],
    ['pushing-running', 'paper: pushing energy, running bounds'],
    ['pushing-fixed', 'paper: pushing energy, fixed bounds'],
    ['exact-running', 'exact friction work, running bounds'],
    ['robot-running', 'robot energy, running bounds'],
  ];
  for (const [v, l] of costs) $('train-cost').add(new Option(l, v));
  budgetLabel();
  for (const s of SIDES) ui.renderers[s] = new Renderer($(`canvas-${s}`));
  ui.lab.panes.forEach((p, i) => {
    p.policyId = ui.index.tasks.friction.default[i];
  });
  setupControls();
  await applyHash(location.hash);
  renderTrainChart();
  barChart($('chart-hist'), [], [], { xLabel: 'press "Evaluate both policies"', yLabel: 'episodes', title: 'Evaluation' });
  ui.ready = true;
  requestAnimationFrame((t) => {
    ui.lastTime = t;
    frame(t);
  });
}

main().catch(showError);
