// The pushwork lab: two panes (policy + env each), stepped together on the same seed; keyboard
// driving; training in a module worker; evaluation histograms. No bundler: the wasm package is
// imported straight from ../pkg.
import init, { Env, Policy, evaluatePolicy } from '../pkg/pushwork.js';
import { drawScene, lineChart, barChart } from './draw.js';

const VARIANTS = ['pushing-running', 'none', 'pushing-fixed', 'robot-running', 'exact-running'];
const VARIANT_LABELS = {
  'pushing-running': 'cost-aware (pushing energy, running bounds)',
  'none': 'no physical cost',
  'pushing-fixed': 'pushing energy, fixed bounds',
  'robot-running': 'robot energy, running bounds',
  'exact-running': 'exact friction work, running bounds',
};
const KEYBOARD = 'keyboard';
const TRAINED = 'trained';
const KEYS = { ArrowUp: 0, ArrowLeft: 1, ArrowRight: 2, ArrowDown: 3 };

const $ = (id) => document.getElementById(id);
const state = {
  task: 'friction',
  policies: {},          // name -> Policy (shipped and trained), per task
  texts: {},             // name -> policy JSON text
  panes: [],
  playing: false,
  keyAction: 3,
  trainCurve: [],        // [{steps, successRate, energy}]
  worker: null,
  wasmModule: null,
};
// For the end-to-end tests.
window.pushworkLab = state;

function showError(e) {
  const box = $('error');
  box.textContent = String(e && e.message ? e.message : e);
  box.hidden = false;
}
function clearError() {
  $('error').hidden = true;
}

function policyKey(task, name) {
  return `${task}:${name}`;
}

async function loadShipped(task) {
  for (const v of VARIANTS) {
    const key = policyKey(task, v);
    if (state.policies[key]) continue;
    const res = await fetch(`policies/${task}-${v}.json`);
    if (!res.ok) throw new Error(`cannot load the shipped policy ${task}-${v}.json (${res.status})`);
    const text = await res.text();
    state.policies[key] = new Policy(text);
    state.texts[key] = text;
  }
}

function policyOptions(select, fallback) {
  const prev = select.value || fallback;
  select.innerHTML = '';
  const add = (value, label) => {
    const o = document.createElement('option');
    o.value = value;
    o.textContent = label;
    select.appendChild(o);
  };
  for (const v of VARIANTS) add(v, VARIANT_LABELS[v]);
  if (state.policies[policyKey(state.task, TRAINED)]) add(TRAINED, 'trained or imported here');
  add(KEYBOARD, 'you (keyboard)');
  select.value = [...select.options].some((o) => o.value === prev) ? prev : fallback;
}

function envOptions(pane) {
  const policy = state.policies[policyKey(state.task, pane.policyName)];
  // A policy carries the task it was trained on (a mass policy: its configuration).
  const opts = { cost: policy ? policy.cost() : 'pushing-running' };
  const config = policy ? policy.taskConfig() : null;
  if (config) {
    config.shaping = 0;
    opts.config = config;
  }
  const muB = parseFloat($('mu-below').value);
  const muA = parseFloat($('mu-above').value);
  if (!Number.isNaN(muB)) opts.muBelow = muB;
  if (!Number.isNaN(muA)) opts.muAbove = muA;
  const masses = $('masses').value.trim();
  if (masses) opts.masses = masses.split(',').map((s) => Number(s.trim()));
  opts.startNoise = 0.05;
  return opts;
}

function makePane(id, fallback) {
  const pane = {
    id,
    canvas: $(`canvas-${id}`),
    select: $(`policy-${id}`),
    status: $(`status-${id}`),
    readout: $(`readout-${id}`),
    env: null,
    policyName: fallback,
    costs: [],
    energy: 0,
    exact: 0,
    ret: 0,
    last: null,
    over: false,
  };
  policyOptions(pane.select, fallback);
  pane.select.addEventListener('change', () => {
    pane.policyName = pane.select.value;
    resetAll();
  });
  return pane;
}

function resetPane(pane) {
  if (pane.env) pane.env.free();
  pane.env = null;
  pane.policyName = pane.select.value;
  pane.env = new Env(state.task, envOptions(pane));
  const seed = Math.max(0, Math.floor(Number($('seed').value) || 0));
  const cfg = $('configuration').value;
  const count = configurationCount(pane.env.config());
  pane.env.reset(seed, count > 1 && cfg !== '' ? Number(cfg) : undefined);
  pane.costs = [];
  pane.energy = 0;
  pane.exact = 0;
  pane.ret = 0;
  pane.last = null;
  pane.over = false;
  pane.status.textContent = '';
  pane.status.className = 'status';
}

function configurationCount(config) {
  return config.layout.kind === 'turned' ? 2 * config.layout.headings.length : 1;
}

function resetAll() {
  clearError();
  try {
    for (const p of state.panes) resetPane(p);
    fillPhysics(false);
    draw();
  } catch (e) {
    showError(e);
  }
}

function fillPhysics(force) {
  const cfg = state.panes[0].env.config();
  if (force || $('mu-below').value === '') $('mu-below').value = cfg.floor.mu_below;
  if (force || $('mu-above').value === '') $('mu-above').value = cfg.floor.mu_above;
  if (force || $('masses').value === '') $('masses').value = cfg.boxes.map((b) => b.mass).join(', ');
  const sel = $('configuration');
  const n = configurationCount(cfg);
  $('config-label').hidden = n <= 1;
  if (sel.options.length !== n) {
    sel.innerHTML = '';
    for (let i = 0; i < n; i++) {
      const o = document.createElement('option');
      o.value = String(i);
      o.textContent = String(i);
      sel.appendChild(o);
    }
  }
}

function actionFor(pane) {
  if (pane.policyName === KEYBOARD) return state.keyAction;
  const policy = state.policies[policyKey(state.task, pane.policyName)];
  return policy.act(pane.env.observation());
}

function stepPane(pane) {
  if (pane.over) return;
  const s = pane.env.step(actionFor(pane));
  pane.last = s;
  pane.costs.push(s.info.pushing ? s.cost : 0);
  pane.energy += s.info.pushing_energy;
  pane.exact += s.info.exact_work;
  pane.ret += s.reward;
  if (s.terminated || s.truncated) {
    pane.over = true;
    const ep = pane.env.episode();
    const sum = ep.summary;
    pane.status.textContent = sum.success
      ? `success in ${sum.steps} steps, E = ${sum.pushing_energy.toFixed(1)} J`
      : (sum.collided_out ? 'ended: too many collisions' : 'time is up');
    pane.status.className = sum.success ? 'status ok' : 'status';
  }
}

function stepAll() {
  try {
    for (const p of state.panes) stepPane(p);
  } catch (e) {
    state.playing = false;
    $('play').textContent = 'Play';
    showError(e);
  }
}

function readout(pane) {
  const s = pane.last;
  const i = s ? s.info : null;
  const rows = [
    ['step', i ? i.step : 0, 'reward', s ? s.reward.toFixed(2) : '-'],
    ['E(t) J', i ? i.pushing_energy.toFixed(3) : '-', 'c(t)', s ? s.cost.toFixed(3) : '-'],
    ['exact work J', i ? i.exact_work.toFixed(3) : '-', 'robot J', i ? i.robot_energy.toFixed(2) : '-'],
    ['episode E J', pane.energy.toFixed(2), 'episode exact J', pane.exact.toFixed(2)],
    ['return', pane.ret.toFixed(2), 'collisions', i ? i.collisions : 0],
  ];
  pane.readout.innerHTML = rows.map((r) => `<tr>${r.map((c) => `<td>${c}</td>`).join('')}</tr>`).join('');
}

function draw() {
  for (const p of state.panes) {
    const ep = p.env.episode();
    drawScene(p.canvas, p.env.config(), p.env.frame(), ep);
    p.canvas.dataset.robot = Array.from(p.env.frame().slice(0, 3)).map((x) => x.toFixed(4)).join(',');
    readout(p);
  }
  lineChart($('chart-cost'), [
    { values: state.panes[0].costs, color: '#1f77b4' },
    { values: state.panes[1].costs, color: '#d62728' },
  ], { yMin: 0, yMax: 1 });
}

function frame() {
  if (state.playing) {
    const n = $('fast').checked ? 50 : Number($('speed').value);
    for (let k = 0; k < n; k++) stepAll();
    if (state.panes.every((p) => p.over)) {
      state.playing = false;
      $('play').textContent = 'Play';
    }
    if (!$('fast').checked || !state.playing) draw();
  }
  requestAnimationFrame(frame);
}

// Training in a worker (initSync on the module compiled here).
function startTraining() {
  clearError();
  if (state.worker) return;
  state.trainCurve = [];
  drawTrainCurve();
  const worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
  state.worker = worker;
  const steps = Math.max(2048, Math.floor(Number($('train-steps').value) || 2048));
  $('train-start').disabled = true;
  $('train-stop').disabled = false;
  $('train-status').textContent = 'starting...';
  worker.onmessage = (ev) => {
    const m = ev.data;
    if (m.type === 'progress') {
      state.trainCurve.push(m.progress);
      $('train-progress').value = m.progress.steps / m.progress.totalSteps;
      const sr = Number.isNaN(m.progress.successRate) ? '-' : m.progress.successRate.toFixed(2);
      $('train-status').textContent = `${m.progress.steps} steps, success ${sr}, ${m.stepsPerSecond.toFixed(0)} steps/s`;
      drawTrainCurve();
    } else if (m.type === 'policy') {
      try {
        adoptPolicy(m.json, true);
      } catch (e) {
        showError(e);
      }
    } else if (m.type === 'error') {
      showError(m.message);
    }
    if (m.type === 'policy' || m.type === 'error') {
      worker.terminate();
      state.worker = null;
      $('train-start').disabled = false;
      $('train-stop').disabled = true;
    }
  };
  const config = $('configuration').value;
  worker.postMessage({
    type: 'start',
    module: state.wasmModule,
    options: {
      task: state.task,
      cost: $('train-cost').value,
      seed: Math.max(0, Math.floor(Number($('seed').value) || 0)) + 1,
      steps,
      configuration: state.task === 'mass' ? Number(config || 0) : undefined,
    },
  });
}

function drawTrainCurve() {
  const c = state.trainCurve;
  const maxE = Math.max(1, ...c.map((p) => (Number.isNaN(p.successEnergy) ? 0 : p.successEnergy)));
  lineChart($('chart-train'), [
    { values: c.map((p) => p.successRate), color: '#2ca02c' },
    { values: c.map((p) => (Number.isNaN(p.successEnergy) ? NaN : p.successEnergy / maxE)), color: '#ff7f0e' },
  ], { yMin: 0, yMax: 1, label: `energy scale: 1 = ${maxE.toFixed(0)} J` });
}

function adoptPolicy(text, fromTraining) {
  const policy = new Policy(text);
  if (policy.task() !== state.task) {
    const t = policy.task();
    policy.free();
    throw new Error(`this policy was trained for the ${t} task; switch the task first`);
  }
  const key = policyKey(state.task, TRAINED);
  if (state.policies[key]) state.policies[key].free();
  state.policies[key] = policy;
  state.texts[key] = text;
  for (const p of state.panes) policyOptions(p.select, p.policyName);
  state.panes[0].select.value = TRAINED;
  $('train-status').textContent = fromTraining ? 'done: the trained policy plays on the left' : 'imported: it plays on the left';
  resetAll();
}

function exportPolicy() {
  const pane = state.panes[0];
  const key = policyKey(state.task, pane.policyName);
  const text = state.texts[key];
  if (!text) {
    showError('the left pane has no policy to export (choose a shipped or trained one)');
    return;
  }
  const blob = new Blob([text], { type: 'application/json' });
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = `${state.task}-${pane.policyName}.json`;
  a.click();
  URL.revokeObjectURL(a.href);
}

async function importPolicy(file) {
  clearError();
  try {
    if (file.size > 16 * 1024 * 1024) throw new Error('the file is larger than the 16 MiB a policy may be');
    adoptPolicy(await file.text(), false);
  } catch (e) {
    showError(`cannot import ${file.name}: ${e.message || e}`);
  }
}

function evaluateBoth() {
  clearError();
  const n = Math.max(1, Math.min(200, Math.floor(Number($('eval-episodes').value) || 16)));
  const reports = [];
  try {
    for (const p of state.panes) {
      if (p.policyName === KEYBOARD) continue;
      const policy = state.policies[policyKey(state.task, p.policyName)];
      reports.push({ name: p.policyName, report: evaluatePolicy(policy, n, 1000, 0.05) });
    }
  } catch (e) {
    showError(e);
    return;
  }
  const colors = ['#1f77b4', '#d62728'];
  if (state.task === 'friction') {
    $('hist-caption').textContent = 'Evaluation: alpha(tau), box path on the slippery band (Fig. 4)';
    const bins = 10;
    const series = reports.map((r, k) => {
      const counts = new Array(bins).fill(0);
      for (const a of r.report.alpha) counts[Math.min(bins - 1, Math.floor(a * bins))] += 1;
      return { counts, color: colors[k], label: r.name };
    });
    barChart($('chart-hist'), series, [...Array(bins).keys()].map((b) => (b / bins).toFixed(1)));
  } else {
    $('hist-caption').textContent = 'Evaluation: successes pushing the heavy box out, per configuration (Fig. 5)';
    const series = reports.map((r, k) => ({
      counts: r.report.configurations.map((c) => c.heavy),
      color: colors[k],
      label: r.name,
    }));
    const labels = (reports[0] ? reports[0].report.configurations : []).map((c) => String(c.configuration));
    barChart($('chart-hist'), series, labels.length ? labels : ['0']);
  }
  $('eval-status').textContent = reports
    .map((r) => `${r.name}: success ${r.report.success_rate.toFixed(2)}, E ${Number(r.report.mean_energy).toFixed(1)} J`)
    .join(' | ');
}

async function setTask(task) {
  state.task = task;
  $('mu-below').value = '';
  $('mu-above').value = '';
  $('masses').value = '';
  await loadShipped(task);
  for (const p of state.panes) policyOptions(p.select, p.policyName);
  resetAll();
}

async function main() {
  try {
    const wasmUrl = new URL('../pkg/pushwork_bg.wasm', import.meta.url);
    const bytes = await (await fetch(wasmUrl)).arrayBuffer();
    state.wasmModule = await WebAssembly.compile(bytes);
    await init({ module_or_path: state.wasmModule });
    for (const v of VARIANTS) {
      const o = document.createElement('option');
      o.value = v;
      o.textContent = VARIANT_LABELS[v];
      $('train-cost').appendChild(o);
    }
    await loadShipped('friction');
    state.panes = [makePane('a', 'pushing-running'), makePane('b', 'none')];
    resetAll();
  } catch (e) {
    showError(e);
    return;
  }
  $('task').addEventListener('change', () => setTask($('task').value).catch(showError));
  $('reset').addEventListener('click', resetAll);
  $('seed').addEventListener('change', resetAll);
  $('configuration').addEventListener('change', resetAll);
  $('apply').addEventListener('click', resetAll);
  $('play').addEventListener('click', () => {
    state.playing = !state.playing;
    $('play').textContent = state.playing ? 'Pause' : 'Play';
  });
  $('step').addEventListener('click', () => {
    stepAll();
    draw();
  });
  $('speed').addEventListener('input', () => {
    $('speed-value').textContent = $('speed').value;
  });
  $('train-start').addEventListener('click', startTraining);
  $('train-stop').addEventListener('click', () => state.worker && state.worker.postMessage({ type: 'stop' }));
  $('export').addEventListener('click', exportPolicy);
  $('import').addEventListener('change', (ev) => {
    const f = ev.target.files[0];
    if (f) importPolicy(f);
    ev.target.value = '';
  });
  $('evaluate').addEventListener('click', evaluateBoth);
  document.addEventListener('keydown', (ev) => {
    if (!(ev.key in KEYS) || state.panes[0].policyName !== KEYBOARD) return;
    if (ev.target instanceof HTMLInputElement || ev.target instanceof HTMLSelectElement) return;
    ev.preventDefault();
    state.keyAction = KEYS[ev.key];
    stepAll();
    state.keyAction = 3;
    draw();
  });
  requestAnimationFrame(frame);
}

main();
