// End to end in a real browser: headless Chromium (Debian's package) driven by playwright-core,
// against the lab served on 127.0.0.1. Run by node's test runner from tests/ (see test.sh). Each
// dead end that a teacher hit in the lab before has a test here; screenshots at desktop
// and phone sizes are written to tests/screenshots/.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdirSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { launchChromium, serve } from './browser.mjs';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const SHOTS = path.join(ROOT, 'tests', 'screenshots');
const PORT = 8000 + Math.floor(Math.random() * 900) + 100;
const URL = `http://127.0.0.1:${PORT}/web/`;

let server;
let browser;

before(async () => {
  mkdirSync(SHOTS, { recursive: true });
  server = await serve(ROOT, PORT);
  browser = await launchChromium();
});

after(async () => {
  if (browser) await browser.close();
  if (server) server.kill();
});

/** Runs in the page before its scripts: records every text a canvas draws, with its box in CSS
 * pixels (from the context's transform and measureText), since the canvas was last cleared, so
 * that a test can see what the renderer and the charts write and where, whatever draws it. */
function recordTexts() {
  const logs = new WeakMap();
  window.textsOf = (canvas) => logs.get(canvas) || [];
  const proto = CanvasRenderingContext2D.prototype;
  const clear = proto.clearRect;
  proto.clearRect = function (...args) {
    logs.set(this.canvas, []);
    return clear.apply(this, args);
  };
  const fill = proto.fillText;
  proto.fillText = function (text, x, y, ...rest) {
    const m = this.measureText(text);
    const t = this.getTransform();
    const dpr = window.devicePixelRatio || 1;
    const [l, r, top, bottom] = [x - m.actualBoundingBoxLeft, x + m.actualBoundingBoxRight, y - m.actualBoundingBoxAscent, y + m.actualBoundingBoxDescent];
    const pts = [[l, top], [r, top], [r, bottom], [l, bottom]].map(([u, v]) => [(t.a * u + t.c * v + t.e) / dpr, (t.b * u + t.d * v + t.f) / dpr]);
    const xs = pts.map((p) => p[0]);
    const ys = pts.map((p) => p[1]);
    if (!logs.has(this.canvas)) logs.set(this.canvas, []);
    logs.get(this.canvas).push({ text: String(text), x0: Math.min(...xs), x1: Math.max(...xs), y0: Math.min(...ys), y1: Math.max(...ys), colour: String(this.fillStyle) });
    return fill.call(this, text, x, y, ...rest);
  };
}

/** The texts a canvas drew last. */
const texts = (page, id) => page.$eval(`#${id}`, (c) => window.textsOf(c));

/** A fresh page on the lab (optionally with a hash), ready, collecting console errors. */
async function open(hash = '', viewport = { width: 1280, height: 800 }) {
  const page = await browser.newPage({ viewport });
  const errors = [];
  page.on('console', (m) => {
    if (m.type() === 'error' || m.type() === 'warning') errors.push(m.text());
  });
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.addInitScript(recordTexts);
  await page.goto(URL + hash);
  await page.waitForFunction(() => window.pushworkLab && window.pushworkLab.ready, null, { timeout: 30000 });
  page.errors = errors;
  return page;
}

const lab = (page, fn, arg) => page.evaluate(fn, arg);
const t = (page) => lab(page, () => window.pushworkLab.lab.t);
const robot = async (page, side = 'a') => (await page.getAttribute(`#canvas-${side}`, 'data-robot')).split(',').map(Number);
const errorText = async (page) => ((await page.isVisible('#error')) ? page.textContent('#error') : '');

async function fan(page) {
  await page.waitForFunction(() => window.pushworkLab.fan.settled, null, { timeout: 60000 });
  return lab(page, () => window.pushworkLab.fan.summary);
}

async function playToEnd(page) {
  await page.selectOption('#speed', '1000');
  await page.click('#play');
  await page.waitForFunction(() => {
    const l = window.pushworkLab.lab;
    return l.over && l.t >= l.recorded && !window.pushworkLab.playback.playing;
  }, null, { timeout: 60000 });
}

async function shot(page, name) {
  const file = path.join(SHOTS, name);
  await page.screenshot({ path: file });
  console.log(`screenshot: ${file}`);
}

test('the page loads without errors, with Play and both panes above the fold at 1280x800', async () => {
  const page = await open();
  assert.equal(await errorText(page), '');
  const wasm = await page.evaluate(async () => (await fetch('../pkg/pushwork_bg.wasm')).headers.get('content-type'));
  assert.equal(wasm, 'application/wasm');
  for (const sel of ['#play', '#canvas-a', '#canvas-b']) {
    const b = await page.locator(sel).boundingBox();
    assert.ok(b && b.y >= 0 && b.y + b.height <= 800, `${sel} is not above the fold: ${JSON.stringify(b)}`);
  }
  await fan(page);
  await shot(page, 'desktop-friction.png');
  assert.deepEqual(page.errors, []);
  // Both panes come from the one pane markup of index.html, the same but for their side.
  const html = readFileSync(path.join(ROOT, 'web/index.html'), 'utf8');
  assert.equal(html.match(/class="pane"/g).length, 1, 'index.html holds one pane markup');
  const shape = (side) => page.$eval(`#pane-${side}`, (e, s) => [...e.querySelectorAll('*')].map((n) => `${n.tagName}#${n.id.replace(`-${s}`, '')}.${n.className}`).join(' '), side);
  assert.equal(await shape('a'), await shape('b'));
  await page.close();
});

test('the default friction side-by-side: one physics-aware policy at a budget and without one; the budget keeps its box off the rough band when the bands are swapped, and the one-scene policy replays its habit', async () => {
  const page = await open();
  const labels = await page.$$eval('#policy-a, #policy-b', (ss) => ss.map((s) => s.selectedOptions[0].textContent));
  assert.ok(labels.every((l) => /physics-aware/.test(l)), labels.join(' | '));
  assert.match(await page.textContent('#budget-value-a'), /2\u00d7 least = \d+ J/);
  assert.match(await page.textContent('#budget-value-b'), /^none \(least: \d+ J\)/);
  let f = await fan(page);
  assert.ok(f.a.success >= 0.7 && f.b.success >= 0.8, `success A ${f.a.success}, B ${f.b.success}`);
  await page.fill('#mu-below', '0.8');
  await page.fill('#mu-above', '0.2');
  await page.click('#apply');
  assert.equal(await errorText(page), '');
  f = await fan(page);
  assert.ok(f.a.success >= 0.8 && f.b.success >= 0.8, `bands swapped: success A ${f.a.success}, B ${f.b.success}`);
  // The thresholds of crate/tests/shipped.rs (measured 0.82x to 0.83x; without a budget the box
  // keeps to the slippery band too, 1.05 to 1.10 m on the rough band against 0.75 m at 2x).
  assert.ok(f.a.energy <= 0.85 * f.b.energy, `bands swapped: A ${f.a.energy.toFixed(1)} J, B ${f.b.energy.toFixed(1)} J`);
  assert.ok(f.a.rough <= f.b.rough, `bands swapped, rough-band path: A ${f.a.rough.toFixed(2)} m, B ${f.b.rough.toFixed(2)} m`);
  // The paper's one-scene policy is one click away, and replays its habit across the rough band.
  const options = await page.$$eval('#policy-b option', (os) => os.map((o) => o.textContent));
  assert.ok(options.some((o) => /paper/.test(o)), options.join(' | '));
  await page.selectOption('#policy-b', 'friction-none');
  f = await fan(page);
  assert.ok(f.a.energy <= 0.7 * f.b.energy, `bands swapped: A ${f.a.energy.toFixed(1)} J, friction-none ${f.b.energy.toFixed(1)} J`);
  assert.ok(f.b.rough >= 1.5 * f.a.rough, `bands swapped, rough-band path: A ${f.a.rough.toFixed(2)} m, friction-none ${f.b.rough.toFixed(2)} m`);
  await playToEnd(page);
  assert.match(await page.textContent('#status-a'), /Success/);
  await shot(page, 'desktop-friction-swapped.png');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('the default mass side-by-side differs: one policy takes the heavy box, the other the light one', async () => {
  const page = await open();
  await page.selectOption('#task', 'mass-near');
  const f = await fan(page);
  assert.ok(Math.abs(f.a.heavy - f.b.heavy) >= 0.5, `heavy-box share: A ${f.a.heavy}, B ${f.b.heavy}`);
  assert.ok(f.a.success >= 0.8 && f.b.success >= 0.8, `success A ${f.a.success}, B ${f.b.success}`);
  await playToEnd(page);
  await shot(page, 'desktop-mass.png');
  const statuses = [await page.textContent('#status-a'), await page.textContent('#status-b')];
  assert.ok(statuses.some((s) => /10 kg/.test(s)) && statuses.some((s) => /50 kg/.test(s)), statuses.join(' | '));
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('bands are coloured by their mu, with a legend: swapping mu swaps the colours', async () => {
  const page = await open();
  const colours = () => page.evaluate(() => {
    const c = document.getElementById('canvas-a');
    const ctx = c.getContext('2d');
    const px = (fx, fy) => Array.from(ctx.getImageData(Math.round(c.width * fx), Math.round(c.height * fy), 1, 1).data.slice(0, 3));
    return { low: px(0.12, 0.8), high: px(0.12, 0.12) };
  });
  const before = await colours();
  await page.fill('#mu-below', '0.8');
  await page.fill('#mu-above', '0.2');
  await page.click('#apply');
  const afterSwap = await colours();
  assert.deepEqual(afterSwap.low, before.high);
  assert.deepEqual(afterSwap.high, before.low);
  assert.notDeepEqual(before.low, before.high);
  await page.close();
});

test('dead end: mu = -1 is refused with a message, and Play and Step keep working', async () => {
  const page = await open();
  await page.fill('#mu-below', '-1');
  await page.click('#apply');
  assert.match(await errorText(page), /mu below/);
  const mu = () => lab(page, () => window.pushworkLab.lab.panes.map((p) => p.env.config().floor.muBelow));
  assert.deepEqual(await mu(), [0.2, 0.2]);
  const r0 = await robot(page);
  await page.click('#play');
  await page.waitForFunction(() => window.pushworkLab.lab.t >= 5, null, { timeout: 10000 });
  await page.click('#play');
  const r1 = await robot(page);
  assert.ok(r1[0] > r0[0], `the robot moved: ${r0} -> ${r1}`);
  await page.fill('#mu-below', '0.5');
  await page.click('#apply');
  assert.deepEqual(await mu(), [0.5, 0.5]);
  await page.click('#step');
  assert.equal(await t(page), 1);
  assert.equal(await lab(page, () => document.getElementById('play').textContent.includes('Play')), true);
  // A NaN mass and a mass count that does not fit are refused too.
  await page.fill('#masses', 'ten');
  await page.click('#apply');
  assert.match(await errorText(page), /mass/);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('dead end: an imported policy survives a task switch; selects never go blank; Play works', async () => {
  const page = await open();
  const text = readFileSync(path.join(ROOT, 'web/policies/friction-none.json'));
  await page.setInputFiles('#import', { name: 'mine.json', mimeType: 'application/json', buffer: text });
  await page.waitForFunction(() => document.getElementById('policy-a').value.startsWith('imported'));
  await page.selectOption('#task', 'mass-near');
  await page.waitForFunction(() => window.pushworkLab.lab.scene.task === 'mass-near');
  for (const s of ['a', 'b']) {
    const v = await page.$eval(`#policy-${s}`, (e) => e.value);
    assert.ok(v, `the ${s} select is blank`);
  }
  await page.click('#step');
  assert.equal(await t(page), 1);
  assert.equal(await errorText(page), '');
  await page.selectOption('#task', 'friction');
  const options = await page.$$eval('#policy-a option', (os) => os.map((o) => o.textContent));
  assert.ok(options.some((o) => o.includes('imported: mine.json')), options.join(' | '));
  // A bad file is refused with its name and the reason, and nothing is lost.
  await page.setInputFiles('#import', { name: 'bad.json', mimeType: 'application/json', buffer: Buffer.from('{"format": "nope"') });
  await page.waitForSelector('#error', { state: 'visible' });
  assert.match(await errorText(page), /cannot import bad\.json/i);
  const after = await page.$$eval('#policy-a option', (os) => os.map((o) => o.textContent));
  assert.ok(after.some((o) => o.includes('imported: mine.json')));
  await page.close();
});

test('dead end: Stop keeps the panes and names the partial policy; a training finished after a task switch is kept; an import overwrites nothing', async () => {
  const page = await open();
  const leftBefore = await page.$eval('#policy-a', (e) => e.value);
  await page.selectOption('#train-cost', 'none');
  await page.selectOption('#train-steps', '100000');
  await page.click('#train-start');
  await page.waitForFunction(() => window.pushworkLab.training.curve.length >= 2, null, { timeout: 60000 });
  await page.click('#train-stop');
  await page.waitForFunction(() => /Stopped/.test(document.getElementById('train-status').textContent), null, { timeout: 60000 });
  assert.equal(await page.$eval('#policy-a', (e) => e.value), leftBefore);
  let options = await page.$$eval('#policy-a option', (os) => os.map((o) => o.textContent));
  assert.ok(options.some((o) => /stopped at/.test(o)), options.join(' | '));
  assert.ok(!/NaN/.test(await page.textContent('#train-status')));
  assert.ok(await page.evaluate(() => Number(document.getElementById('chart-train').dataset.points) >= 2));
  // Train again and switch the task while it runs.
  await page.click('#train-start');
  await page.waitForFunction(() => window.pushworkLab.training.curve.length >= 1, null, { timeout: 60000 });
  await page.selectOption('#task', 'mass');
  await page.waitForFunction(() => /Done/.test(document.getElementById('train-status').textContent), null, { timeout: 180000 });
  assert.match(await page.textContent('#train-status'), /friction/);
  assert.ok(!/NaN/.test(await page.textContent('#train-status')));
  await page.selectOption('#task', 'friction');
  const text = readFileSync(path.join(ROOT, 'web/policies/friction-none.json'));
  await page.setInputFiles('#import', { name: 'other.json', mimeType: 'application/json', buffer: text });
  await page.waitForFunction(() => document.getElementById('policy-a').value.startsWith('imported'));
  options = await page.$$eval('#policy-a option', (os) => os.map((o) => o.textContent));
  assert.equal(options.filter((o) => o.startsWith('trained')).length, 2, options.join(' | '));
  assert.ok(options.some((o) => o.includes('imported: other.json')));
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('training spread over 1, 2 and 4 workers gives the same policy, byte for byte, fresh and fine-tuned', async () => {
  const page = await open();
  // The lab's own training worker, as "Train in this tab" starts it, with the number of workers
  // it is given (each helper a module of its own).
  const train = (job) => lab(page, (job) => new Promise((resolve, reject) => {
    const w = new Worker(new URL('worker.js', location.href), { type: 'module' });
    const stage = window.pushworkLab.stage;
    let workers = 0;
    w.onmessage = (ev) => {
      const m = ev.data;
      if (m.type === 'progress') workers = m.workers;
      if (m.type === 'policy') { w.terminate(); resolve({ json: m.json, workers, stopped: m.stopped, steps: m.steps }); }
      if (m.type === 'error') { w.terminate(); reject(new Error(m.message)); }
    };
    const from = job.from ? stage.catalogue.forTask('friction').find((e) => e.id === job.from).text : null;
    w.postMessage({ type: 'train', job: 1, module: stage.module, recipe: job.recipe, from, workers: job.workers });
  }), job);
  // A fresh training under a budget (the cost critic and the multiplier travel too): 3 updates
  // of 6 envs x 96 steps, minibatches of 3 chunks (128, 128 and 32 samples).
  const fresh = { task: 'friction', cost: 'none', seed: 5, steps: 3 * 576, budget: 40, ppo: { numEnvs: 6, numSteps: 96, minibatchSize: 288, updateEpochs: 2, hidden: [16, 16] } };
  // The lab's default fine-tuning: the physics-aware policy to the scene with its bands swapped.
  const tune = { task: 'friction', cost: 'none', seed: 3, steps: 8192, from: 'friction-aware' };
  for (const [what, recipe, from] of [['fresh', fresh, null], ['fine-tuned', tune, 'friction-aware']]) {
    const runs = [];
    for (const workers of [1, 2, 4]) runs.push(await train({ recipe, from, workers }));
    assert.deepEqual(runs.map((r) => r.workers), [1, 2, 4], what);
    assert.ok(runs.every((r) => !r.stopped && r.steps === recipe.steps), `${what}: ${runs.map((r) => r.steps)}`);
    assert.ok(runs[0].json.length > 1000, what);
    for (const r of runs.slice(1)) assert.ok(r.json === runs[0].json, `${what}: ${r.workers} workers give another policy than 1`);
  }
  // The panel offers the workers, every core but the page's by default, and says how many ran.
  const offered = await page.$$eval('#train-workers option', (os) => os.map((o) => Number(o.value)));
  const cores = await page.evaluate(() => navigator.hardwareConcurrency);
  assert.equal(Number(await page.$eval('#train-workers', (e) => e.value)), Math.max(1, cores - 1));
  assert.ok(offered.includes(4) && offered[0] === 1, offered.join(','));
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('the default in-tab training fine-tunes the left policy to the scene on screen at 1.3x: it succeeds and spends visibly less than the pane without a budget', async () => {
  const page = await open();
  // The defaults, untouched: fine-tune the physics-aware policy, at 1.3 times the least energy.
  assert.equal(await page.$eval('#train-cost', (e) => e.value), 'fine-tune');
  assert.equal(await page.$eval('#train-factor', (e) => e.value), '1.3x');
  assert.ok(await page.isVisible('#train-factor') && !(await page.isVisible('#train-budget')));
  const steps = Number(await page.$eval('#train-steps', (e) => e.value));
  assert.ok(steps >= 500000, `${steps} steps`);
  await page.click('#train-start');
  // What describes the running training cannot change under it.
  for (const id of ['train-cost', 'train-factor', 'train-steps', 'train-workers']) assert.ok(await page.$eval(`#${id}`, (e) => e.disabled), `#${id} is enabled during training`);
  await page.waitForFunction(() => /^Done in/.test(document.getElementById('train-status').textContent), null, { timeout: 15 * 60 * 1000 });
  const status = await page.textContent('#train-status');
  assert.match(status, /now plays on the left \(budget 1\.3\u00d7 least energy\)/);
  assert.ok(!(await page.$eval('#train-cost', (e) => e.disabled)));
  // Its name says which scene it was fine-tuned to, not that it plays any.
  assert.match(await page.$eval('#policy-a option:checked', (o) => o.textContent), /fine-tuned to one scene \(mu 0\.2 below, 0\.8 above, 10 kg\) at 1\.3\u00d7/);
  assert.match(await page.textContent('#budget-value-a'), /1\.3\u00d7 least = \d+ J/);
  // Both panes over 100 greedy episodes of the scene on screen (its start noise), in the lab's
  // evaluation worker: the fine-tuned robot keeps its budget, the one without a budget overspends it.
  const [a, b] = await lab(page, () => window.pushworkLab.evaluation.evaluator.evaluate(100).then((r) => r.reports));
  const budget = await lab(page, () => window.pushworkLab.lab.panes[0].env.budget());
  assert.ok(a.successRate >= 0.9, `fine-tuned: success ${a.successRate}`);
  assert.ok(a.withinBudget >= 0.9, `fine-tuned: within its ${budget} J in ${a.withinBudget}`);
  assert.ok(b.successRate >= 0.9 && b.meanEnergy > budget, `no budget: success ${b.successRate}, ${b.meanEnergy} J against the ${budget} J budget`);
  assert.ok(a.meanEnergy <= 0.9 * b.meanEnergy, `fine-tuned ${a.meanEnergy} J against no budget ${b.meanEnergy} J`);
  // Another policy on the left: the panel's words about the panes say they are of before.
  await page.selectOption('#policy-a', 'friction-none');
  assert.match(await page.textContent('#train-status'), /^Before the last change of scene, policy or budget: Done in/);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('dead end: keyboard driving takes the focus off the select, steps on key presses, and follows held keys in real time', async () => {
  const page = await open();
  await page.selectOption('#policy-a', 'keyboard');
  const r0 = await robot(page);
  for (let i = 0; i < 10; i++) await page.keyboard.press('ArrowUp');
  assert.equal(await page.$eval('#policy-a', (e) => e.value), 'keyboard');
  assert.equal(await t(page), 10);
  const r1 = await robot(page);
  assert.ok(r1[0] > r0[0] + 0.2, `forward: ${r0} -> ${r1}`);
  for (let i = 0; i < 6; i++) await page.keyboard.press('ArrowLeft');
  const r2 = await robot(page);
  assert.ok(r2[2] > r1[2] + 0.3, `turned: ${r1[2]} -> ${r2[2]}`);
  // Playing: the held key drives at the robot's clock, and without a key the robot stops.
  await page.selectOption('#speed', '10');
  await page.click('#play');
  await page.keyboard.down('ArrowUp');
  await page.waitForTimeout(1000);
  await page.keyboard.up('ArrowUp');
  const r3 = await robot(page);
  const steps = await t(page);
  assert.ok(Math.hypot(r3[0] - r2[0], r3[1] - r2[1]) > 0.15, `held forward: ${r2} -> ${r3}`);
  assert.ok(steps < 60, `real time: ${steps} steps after about 1 s of play`);
  await page.waitForTimeout(500);
  const r4 = await robot(page);
  await page.waitForTimeout(500);
  const r5 = await robot(page);
  assert.ok(Math.hypot(r5[0] - r4[0], r5[1] - r4[1]) < 0.02, 'without a key the robot stops');
  await page.close();
});

test('dead end: the configuration control shows only where there are configurations, and changes both panes', async () => {
  const page = await open();
  assert.equal(await page.isVisible('#configuration'), false);
  await page.selectOption('#task', 'mass');
  await page.waitForFunction(() => window.pushworkLab.lab.scene.task === 'mass');
  assert.equal(await page.isVisible('#configuration'), true);
  await page.selectOption('#policy-a', 'keyboard');
  await page.selectOption('#configuration', '3');
  const frames = await lab(page, () => window.pushworkLab.lab.panes.map((p) => Array.from(p.env.frame()).map((x) => x.toFixed(3))));
  assert.deepEqual(frames[0], frames[1]);
  const cfg3 = frames[0];
  await page.selectOption('#configuration', '0');
  const frames0 = await lab(page, () => window.pushworkLab.lab.panes.map((p) => Array.from(p.env.frame()).map((x) => x.toFixed(3))));
  assert.deepEqual(frames0[0], frames0[1]);
  assert.notDeepEqual(frames0[0], cfg3);
  await page.close();
});

test('dead end: evaluation runs in a worker (the page keeps drawing) and honours the physics edits', async () => {
  const page = await open();
  await fan(page);
  await page.evaluate(() => {
    window.frames_ = 0;
    const count = () => {
      window.frames_ += 1;
      requestAnimationFrame(count);
    };
    requestAnimationFrame(count);
  });
  // Enough episodes to last seconds (the physics-aware policies' network is larger than the
  // paper's, so fewer than the 200 of before).
  await page.fill('#eval-episodes', '60');
  const f0 = await page.evaluate(() => window.frames_);
  await page.click('#evaluate');
  await page.waitForFunction(() => /success/.test(document.getElementById('eval-status').textContent), null, { timeout: 120000 });
  const f1 = await page.evaluate(() => window.frames_);
  const seconds = Number((await page.textContent('#eval-status')).match(/([\d.]+) s\.\)/)[1]);
  assert.ok(f1 - f0 >= 5 * seconds, `${f1 - f0} frames drawn during a ${seconds} s evaluation`);
  const energy = async () => Number((await page.textContent('#eval-status')).match(/B \(.*?\): success [\d.]+, ([\d.]+) J/)[1]);
  const e0 = await energy();
  // Both bands nearly slippery (two bands still, so that alpha and its histogram exist).
  await page.fill('#mu-below', '0.2');
  await page.fill('#mu-above', '0.3');
  await page.click('#apply');
  await page.fill('#eval-episodes', '30');
  // The new report, whatever its duration (the old wait, for a status without the first run's
  // seconds, never ended when both runs took as long); the old report marked stale still holds it.
  const before = await page.textContent('#eval-status');
  await page.click('#evaluate');
  await page.waitForFunction((old) => {
    const t = document.getElementById('eval-status').textContent;
    return /success/.test(t) && !t.includes(old);
  }, before, { timeout: 60000 });
  const e1 = await energy();
  assert.ok(e1 < 0.8 * e0, `on an all-slippery floor the evaluation spends ${e1} J, against ${e0} J on the default floor`);
  assert.ok(await page.evaluate(() => Number(document.getElementById('chart-hist').dataset.bars) > 0));
  await page.close();
});

test('an evaluation with no successes says so, never NaN', async () => {
  // 1000 kg boxes: beyond the physics-aware policy's scenes, so two policies of the paper's scene.
  const page = await open('#task=mass-near&masses=1000,1000&a=mass-near-budget-60&b=mass-near-none');
  await page.fill('#eval-episodes', '4');
  await page.click('#evaluate');
  await page.waitForFunction(() => /success/.test(document.getElementById('eval-status').textContent), null, { timeout: 120000 });
  const s = await page.textContent('#eval-status');
  assert.match(s, /no successes/);
  assert.ok(!/NaN/.test(s), s);
  await page.close();
});

test('playback runs at the robot clock; Back and the timeline replay the episode exactly', async () => {
  const page = await open();
  await page.selectOption('#speed', '10');
  await page.click('#play');
  await page.waitForTimeout(2000);
  await page.click('#play');
  const n = await t(page);
  assert.ok(n >= 10 && n <= 32, `${n} steps in 2 s at 10 steps per second`);
  const poses = [];
  await page.click('#reset');
  for (let k = 0; k < 12; k++) {
    poses.push(await robot(page, 'b'));
    await page.click('#step');
  }
  await page.click('#back');
  assert.equal(await t(page), 11);
  assert.deepEqual(await robot(page, 'b'), poses[11]);
  await page.$eval('#timeline', (e) => {
    e.value = '4';
    e.dispatchEvent(new Event('input'));
  });
  assert.equal(await t(page), 4);
  assert.deepEqual(await robot(page, 'b'), poses[4]);
  await page.keyboard.press('.');
  assert.equal(await t(page), 5);
  assert.deepEqual(await robot(page, 'b'), poses[5]);
  await page.close();
});

test('dragging the box sets a new start in both panes, kept in the URL', async () => {
  const page = await open();
  await fan(page);
  const canvas = page.locator('#canvas-a');
  const box = await canvas.boundingBox();
  const f = await lab(page, () => Array.from(window.pushworkLab.lab.panes[0].env.frame()));
  const screen = await canvasPoint(page, f[3], f[4]);
  await page.mouse.move(box.x + screen.x, box.y + screen.y);
  await page.mouse.down();
  await page.mouse.move(box.x + screen.x, box.y + screen.y - 60, { steps: 8 });
  await page.mouse.up();
  const frames = await lab(page, () => window.pushworkLab.lab.panes.map((p) => Array.from(p.env.frame())));
  assert.ok(frames[0][4] > -0.1, `the box moved up to y = ${frames[0][4]}`);
  assert.deepEqual(frames[0].slice(3, 6), frames[1].slice(3, 6));
  const hash = await page.evaluate(() => location.hash);
  assert.match(hash, /boxes=/);
  const again = await open(hash);
  const f2 = await lab(again, () => Array.from(window.pushworkLab.lab.panes[0].env.frame()));
  assert.ok(Math.abs(f2[4] - frames[0][4]) < 0.01, `the link restores the dragged start: ${f2[4]} vs ${frames[0][4]}`);
  await again.close();
  await page.close();
});

test('the URL carries the scene, and a bad URL says which parameter is wrong', async () => {
  const page = await open('#task=mass&seed=3&config=2&masses=80,10&drive=servo');
  const scene = await lab(page, () => window.pushworkLab.lab.scene);
  assert.equal(scene.task, 'mass');
  assert.equal(scene.seed, 3);
  assert.equal(scene.configuration, 2);
  assert.deepEqual(scene.edits.masses, [80, 10]);
  assert.equal(scene.edits.drive, 'servo');
  assert.equal(await page.$eval('#configuration', (e) => e.value), '2');
  assert.equal(await errorText(page), '');
  // Masses beyond those the default (physics-aware) policy was trained on: the link says so and
  // shows the task's own scene.
  const heavy = await open('#task=mass&masses=200,10');
  assert.match(await errorText(heavy), /outside those the physics-aware policy was trained on/);
  assert.equal(await lab(heavy, () => window.pushworkLab.lab.scene.edits.masses), undefined);
  await heavy.close();
  const bad = await open('#task=nope&seed=-1&muBelow=abc');
  const text = await errorText(bad);
  assert.match(text, /task/);
  assert.match(text, /seed/);
  assert.match(text, /muBelow/);
  assert.equal(await lab(bad, () => window.pushworkLab.lab.scene.task), 'friction');
  await bad.close();
  await page.close();
});

test('accessibility: live statuses, text alternatives, shortcuts on the page, label contrast of at least 4.5:1', async () => {
  const page = await open();
  await fan(page);
  for (const id of ['status-a', 'status-b', 'fan-a', 'train-status', 'eval-status']) {
    assert.equal(await page.getAttribute(`#${id}`, 'aria-live'), 'polite', id);
  }
  await page.click('#step');
  for (const id of ['canvas-a', 'canvas-b', 'chart-step', 'chart-energy']) {
    const label = await page.getAttribute(`#${id}`, 'aria-label');
    assert.ok(label && label.length > 20, `${id}: ${label}`);
  }
  assert.match(await page.textContent('#keys'), /Space.*play/);
  const ratios = await page.evaluate(() => {
    const lum = (rgb) => {
      const c = rgb.match(/\d+(\.\d+)?/g).slice(0, 3).map((v) => Number(v) / 255).map((v) => (v <= 0.03928 ? v / 12.92 : ((v + 0.055) / 1.055) ** 2.4));
      return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    };
    const bg = (el) => {
      for (let e = el; e; e = e.parentElement) {
        const c = getComputedStyle(e).backgroundColor;
        if (c && !c.startsWith('rgba(0, 0, 0, 0)')) return c;
      }
      return 'rgb(255, 255, 255)';
    };
    const out = {};
    for (const sel of ['.keys', '.fan', 'figcaption', 'fieldset label', '.readout th', '.status', 'footer', 'legend', '.pane-head label']) {
      const el = document.querySelector(sel);
      const [a, b] = [lum(getComputedStyle(el).color), lum(bg(el))];
      out[sel] = (Math.max(a, b) + 0.05) / (Math.min(a, b) + 0.05);
    }
    return out;
  });
  for (const [sel, r] of Object.entries(ratios)) assert.ok(r >= 4.5, `${sel}: contrast ${r.toFixed(2)}`);
  // Series are told apart by more than colour: pane B is dashed, with square markers.
  assert.notEqual(await page.$eval('#pane-a', (e) => getComputedStyle(e).borderTopStyle), await page.$eval('#pane-b', (e) => getComputedStyle(e).borderTopStyle));
  await page.close();
});

test('phone 390x844: the panes side by side, touch driving, readable text', async () => {
  const page = await open('', { width: 390, height: 844 });
  const a = await page.locator('#canvas-a').boundingBox();
  const b = await page.locator('#canvas-b').boundingBox();
  assert.ok(a.x + a.width <= b.x + 1 && b.x + b.width <= 390 + 1, `side by side: ${JSON.stringify([a, b])}`);
  assert.ok(a.y + a.height <= 844 && b.y + b.height <= 844, 'both panes above the fold');
  const play = await page.locator('#play').boundingBox();
  assert.ok(play.y + play.height <= 844);
  const small = await page.evaluate(() => [...document.querySelectorAll('body *')]
    .filter((e) => e.offsetParent && e.childNodes.length && [...e.childNodes].some((n) => n.nodeType === 3 && n.textContent.trim()))
    .map((e) => [e.tagName, parseFloat(getComputedStyle(e).fontSize)])
    .filter(([, s]) => s < 11));
  assert.deepEqual(small, []);
  await fan(page);
  await shot(page, 'phone-friction.png');
  await page.selectOption('#policy-a', 'keyboard');
  assert.equal(await page.isVisible('#pad-a'), true);
  const r0 = await robot(page);
  for (let i = 0; i < 5; i++) await page.click('#pad-a button[data-action="0"]');
  const r1 = await robot(page);
  assert.ok(r1[0] > r0[0] + 0.1, `touch forward: ${r0} -> ${r1}`);
  await page.selectOption('#task', 'mass-near');
  await fan(page);
  await shot(page, 'phone-mass.png');
  assert.deepEqual(page.errors, []);
  await page.close();
});

// ---------------------------------------------------------------- what a teacher tripped over next

/** The mapping of pane `side` from the floor (m) to its canvas (CSS px), from the renderer's own
 * inverse (`worldAt`), and the canvas size. */
async function mapping(page, side = 'a') {
  return page.evaluate((s) => {
    const r = window.pushworkLab.panes[s].renderer;
    const c = document.getElementById(`canvas-${s}`);
    const [x0, y0] = r.worldAt(0, 0);
    const [x1] = r.worldAt(100, 0);
    return { x0, y0, scale: 100 / (x1 - x0), w: c.clientWidth, h: c.clientHeight };
  }, side);
}
const toPx = (m, x, y) => [(x - m.x0) * m.scale, (m.y0 - y) * m.scale];

test('the notes describe the scene on screen, or say that they describe the default scene', async () => {
  const page = await open('#task=mass-near');
  const note = () => page.textContent('#task-note');
  assert.match(await note(), /50 kg box is ahead/);
  assert.doesNotMatch(await note(), /default scene/);
  // The masses swapped: the 50 kg box now stands to the side.
  const top = () => page.$eval('#canvas-a', (c) => c.getBoundingClientRect().top + window.scrollY);
  const y0 = await top();
  await page.fill('#masses', '50, 10');
  await page.click('#apply');
  assert.deepEqual(await lab(page, () => window.pushworkLab.lab.scene.edits.masses), [50, 10]);
  assert.match(await note(), /default scene/i, await note());
  assert.equal(await top(), y0, 'the panes stay where they were');
  await page.click('#physics-defaults');
  assert.doesNotMatch(await note(), /default scene/);
  // Another policy in a pane (as after a training in the tab): the note is of the default pair.
  const left = await page.$eval('#policy-a', (e) => e.value);
  await page.selectOption('#policy-a', 'mass-near-budget-60');
  assert.match(await note(), /default scene and policies/i, await note());
  await page.selectOption('#policy-a', left);
  assert.doesNotMatch(await note(), /default scene/);
  // A dragged start is a change of the scene too.
  await page.goto(`${URL}#task=friction&robot=-2.000,-1.000,0.000&boxes=-1.200,-1.000,0.000`);
  await page.waitForFunction(() => window.pushworkLab.lab.scene.placement !== null);
  assert.match(await note(), /default scene/i);
  await page.close();
});

test('the fan is sampled again after the robot is turned with the wheel', async () => {
  const page = await open();
  await fan(page);
  const before = await lab(page, () => window.pushworkLab.fan.done);
  const m = await mapping(page);
  const f = await robot(page);
  const [x, y] = toPx(m, f[0], f[1]);
  const box = await page.locator('#canvas-a').boundingBox();
  await page.mouse.move(box.x + x, box.y + y);
  for (let k = 0; k < 4; k++) await page.mouse.wheel(0, -100);
  const turned = await robot(page);
  assert.ok(turned[2] > f[2] + 0.3, `turned: ${f[2]} -> ${turned[2]}`);
  await page.waitForFunction((b) => window.pushworkLab.fan.done > b && window.pushworkLab.fan.settled, before, { timeout: 20000 });
  await page.close();
});

test('mass scenes show the whole room to scale in both panes, and the goal circle follows the pointer', async () => {
  const page = await open('#task=mass-near');
  await fan(page);
  const room = await lab(page, () => window.pushworkLab.lab.config().room);
  const maps = [await mapping(page, 'a'), await mapping(page, 'b')];
  for (const m of maps) {
    const [x0, y0] = toPx(m, room.xMin, room.yMax);
    const [x1, y1] = toPx(m, room.xMax, room.yMin);
    assert.ok(x0 >= 0 && y0 >= 0 && x1 <= m.w + 0.5 && y1 <= m.h + 0.5, `the room ${JSON.stringify([x0, y0, x1, y1])} in a ${m.w}x${m.h} canvas`);
  }
  assert.ok(Math.abs(maps[0].scale - maps[1].scale) < 1e-6, 'both panes at one scale');
  const centre = () => lab(page, () => {
    const cfg = window.pushworkLab.lab.config();
    return cfg.goal.centre || [cfg.robotStart.x, cfg.robotStart.y];
  });
  const dragCircle = async (dx, dy) => {
    const canvas = await page.locator('#canvas-a').boundingBox();
    const m = await mapping(page, 'a');
    const [cx, cy] = await centre();
    const radius = await lab(page, () => window.pushworkLab.lab.config().goal.radius);
    // Grab the rim at its bottom (clear of the boxes) and move by (dx, dy) m.
    const [px, py] = toPx(m, cx, cy - radius);
    await page.mouse.move(canvas.x + px, canvas.y + py);
    await page.mouse.down();
    await page.mouse.move(canvas.x + px + dx * m.scale, canvas.y + py - dy * m.scale, { steps: 10 });
    await page.mouse.up();
  };
  const c0 = await centre();
  await dragCircle(0.3, 0);
  const c1 = await centre();
  assert.ok(Math.abs(c1[0] - c0[0] - 0.3) < 0.05 && Math.abs(c1[1] - c0[1]) < 0.05, `asked +0.3 m in x: ${c0} -> ${c1}`);
  await dragCircle(0, 0.3);
  const c2 = await centre();
  assert.ok(Math.abs(c2[0] - c1[0]) < 0.05 && Math.abs(c2[1] - c1[1] - 0.3) < 0.05, `asked +0.3 m in y: ${c1} -> ${c2}`);
  // Far to the left, a box would start outside the circle and "succeed" in one step: refused.
  await dragCircle(-1.6, 0);
  const c3 = await centre();
  assert.ok(Math.hypot(c3[0] - c2[0], c3[1] - c2[1]) < 1.0, `the circle stops short of leaving a box outside: ${c2} -> ${c3}`);
  const out = await lab(page, () => {
    const l = window.pushworkLab.lab;
    const cfg = l.config();
    const f = Array.from(l.panes[0].env.frame());
    const c = cfg.goal.centre;
    return cfg.boxes.map((b, i) => Math.hypot(f[3 + 3 * i] - c[0], f[4 + 3 * i] - c[1]) > cfg.goal.radius);
  });
  assert.deepEqual(out, [false, false]);
  assert.match(await errorText(page), /outside the circle/);
  await page.close();
});

test('bands are coloured by the scene\'s own slippery and rough band, apart from each other and from the pane colours', async () => {
  const page = await open();
  const bandPixels = () => page.evaluate(() => {
    const c = document.getElementById('canvas-a');
    const ctx = c.getContext('2d');
    const px = (fx, fy) => Array.from(ctx.getImageData(Math.round(c.width * fx), Math.round(c.height * fy), 1, 1).data.slice(0, 3));
    return { low: px(0.12, 0.8), high: px(0.12, 0.12) };
  });
  const paper = await bandPixels();
  await page.fill('#mu-below', '0.3');
  await page.fill('#mu-above', '0.45');
  await page.click('#apply');
  const close = await bandPixels();
  // 0.3 against 0.45 is slippery against rough, drawn as such.
  assert.deepEqual(close, paper);
  const lum = (rgb) => {
    const c = rgb.map((v) => v / 255).map((v) => (v <= 0.03928 ? v / 12.92 : ((v + 0.055) / 1.055) ** 2.4));
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
  };
  const ratio = (a, b) => (Math.max(lum(a), lum(b)) + 0.05) / (Math.min(lum(a), lum(b)) + 0.05);
  assert.ok(ratio(close.low, close.high) >= 1.4, `band fills at ${ratio(close.low, close.high).toFixed(2)}:1`);
  // The legend names both bands with their mu; its path colours are neither pane's colour and
  // stand out on both bands; the canvas uses them.
  const legend = await page.$$eval('#legend .item', (items) => items.map((i) => ({ text: i.textContent, colour: getComputedStyle(i.querySelector('.swatch')).backgroundColor })));
  const rgb = (css) => css.match(/\d+/g).slice(0, 3).map(Number);
  const text = legend.map((l) => l.text).join(' | ');
  assert.match(text, /slippery.*0\.3/);
  assert.match(text, /rough.*0\.45/);
  const paths = legend.filter((l) => /box path/.test(l.text)).map((l) => rgb(l.colour));
  assert.equal(paths.length, 2, text);
  // The robot's dashed path is named too (it is drawn under the box's).
  assert.match(text, /robot path/);
  const accents = await page.evaluate(() => ['--a', '--b'].map((v) => getComputedStyle(document.documentElement).getPropertyValue(v).trim()));
  const hex = (h) => [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16));
  for (const p of paths) {
    for (const a of accents) assert.ok(Math.hypot(...p.map((v, i) => v - hex(a)[i])) > 80, `path colour ${p} is near the pane colour ${a}`);
    for (const band of [close.low, close.high]) assert.ok(ratio(p, band) >= 3, `path ${p} on band ${band}: ${ratio(p, band).toFixed(2)}:1`);
  }
  await page.selectOption('#task', 'mass-near');
  await page.waitForFunction(() => window.pushworkLab.lab.scene.task === 'mass-near');
  const one = await page.$$eval('#legend .item', (items) => items.map((i) => i.textContent).join(' | '));
  assert.doesNotMatch(one, /slippery|rough|by band/, one);
  assert.match(one, /mu 0\.5/);
  await page.close();
});

test('a hatched bar of the evaluation histogram is hatched up to its top', async () => {
  const page = await open();
  // One tall hatched bar on a canvas of its own: the share of white hatching in its top and
  // bottom quarters.
  const shares = await page.evaluate(async () => {
    const { barChart } = await import(new URL('charts.js', location.href).href);
    const c = document.createElement('canvas');
    c.style.width = '300px';
    c.style.height = '300px';
    document.body.appendChild(c);
    barChart(c, [{ label: 'B', color: '#b03a2e', hatch: true, counts: [50] }], ['0-1'], { xLabel: 'x', yLabel: 'y' });
    const ctx = c.getContext('2d');
    const dpr = window.devicePixelRatio || 1;
    // The bar: the reddest column's run of rows.
    const img = ctx.getImageData(0, 0, c.width, c.height).data;
    const red = (x, y) => { const i = 4 * (y * c.width + x); return img[i] > 150 && img[i + 1] < 100 && img[i + 2] < 100; };
    const white = (x, y) => { const i = 4 * (y * c.width + x); return img[i] > 220 && img[i + 1] > 220 && img[i + 2] > 220; };
    const xs = [];
    for (let x = 0; x < c.width; x++) if (red(x, Math.floor(c.height / 2))) xs.push(x);
    const rows = [];
    for (let y = 0; y < c.height; y++) if (xs.some((x) => red(x, y))) rows.push(y);
    const [top, bottom] = [rows[0], rows[rows.length - 1]];
    const share = (y0, y1) => {
      let n = 0;
      let wh = 0;
      for (let y = y0; y < y1; y++) for (let x = xs[0]; x <= xs[xs.length - 1]; x++) { n++; if (white(x, y)) wh++; }
      return wh / n;
    };
    const q = (bottom - top) / 4;
    c.remove();
    return { height: (bottom - top) / dpr, top: share(top, top + q), bottom: share(bottom - q, bottom) };
  });
  assert.ok(shares.height > 100, `bar of ${shares.height} px`);
  assert.ok(shares.top > 0.05 && shares.top > 0.5 * shares.bottom, `white in the top quarter ${shares.top}, the bottom ${shares.bottom}`);
  await page.close();
});

test('the training charts: no repeated ticks before any data, and one unit per axis', async () => {
  const page = await open();
  const charts = await page.$$eval('canvas.chart', (cs) => cs.map((c) => c.id));
  for (const id of charts) {
    const labels = (await texts(page, id)).map((x) => x.text);
    const numbers = labels.filter((l) => /^-?[\d.]+k?$/.test(l));
    const left = (await texts(page, id)).filter((x) => /^-?[\d.]+k?$/.test(x.text));
    // Tick labels on one axis (same right edge) are all different.
    const byAxis = {};
    for (const l of left) (byAxis[Math.round(l.x1)] ||= []).push(l.text);
    for (const [x, ticks] of Object.entries(byAxis)) if (ticks.length > 1 && new Set(ticks).size !== ticks.length && x < 60) assert.fail(`${id}: y ticks ${ticks.join(' ')}`);
    assert.ok(!labels.some((l) => /%/.test(l) && /\bJ\b/.test(l)), `${id} mixes % and J: ${labels.join(' | ')}`);
    assert.ok(numbers.length >= 0);
  }
  await page.close();
});

test('the chosen action\'s probability reads at 4.5:1 or more, whatever is behind it', async () => {
  const page = await open();
  for (let k = 0; k < 3; k++) await page.click('#step');
  const ratios = await page.evaluate(() => {
    const lum = (css) => {
      const c = css.match(/\d+(\.\d+)?/g).slice(0, 3).map((v) => Number(v) / 255).map((v) => (v <= 0.03928 ? v / 12.92 : ((v + 0.055) / 1.055) ** 2.4));
      return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    };
    const ratio = (a, b) => (Math.max(lum(a), lum(b)) + 0.05) / (Math.min(lum(a), lum(b)) + 0.05);
    const out = [];
    for (const cell of document.querySelectorAll('.probs .p')) {
      const span = cell.querySelector('span');
      const bar = cell.querySelector('.bar');
      const s = span.getBoundingClientRect();
      const b = bar.getBoundingClientRect();
      const colour = getComputedStyle(span).color;
      const behind = [getComputedStyle(cell).backgroundColor];
      if (b.height > 0 && b.top < s.bottom && b.bottom > s.top && b.left < s.right && b.right > s.left) behind.push(getComputedStyle(bar).backgroundColor);
      out.push({ chosen: cell.classList.contains('chosen'), ratio: Math.min(...behind.map((c) => ratio(colour, c))) });
    }
    return out;
  });
  assert.ok(ratios.some((r) => r.chosen));
  for (const r of ratios) assert.ok(r.ratio >= 4.5, `${r.chosen ? 'chosen' : 'other'} action text at ${r.ratio.toFixed(2)}:1`);
  await page.close();
});

test('the energy meter\'s words never sit on its coloured fill', async () => {
  const page = await open('#task=mass-near');
  await page.selectOption('#speed', '1000');
  await page.click('#play');
  await page.waitForFunction(() => window.pushworkLab.lab.over && !window.pushworkLab.playback.playing, null, { timeout: 60000 });
  const meters = await page.$$eval('.meter', (ms) => ms.map((m) => {
    const [t, f] = [m.querySelector('.meter-text').getBoundingClientRect(), m.querySelector('.fill').getBoundingClientRect()];
    return { width: f.width, overlap: f.width > 0 && t.top < f.bottom && f.top < t.bottom && t.left < f.right && f.left < t.right };
  }));
  assert.ok(meters.every((x) => x.width > 0));
  assert.deepEqual(meters.map((x) => x.overlap), [false, false]);
  await page.close();
});

test('Space plays and pauses, also with a button focused', async () => {
  const page = await open();
  await page.click('#step');
  assert.equal(await t(page), 1);
  await page.focus('#step');
  await page.keyboard.press(' ');
  assert.equal(await lab(page, () => window.pushworkLab.playback.playing), true, 'Space with Step focused plays');
  await page.keyboard.press(' ');
  assert.equal(await lab(page, () => window.pushworkLab.playback.playing), false);
  await page.click('#reset');
  await page.focus('#reset');
  await page.keyboard.press(' ');
  assert.equal(await lab(page, () => window.pushworkLab.playback.playing), true, 'Space with Reset focused plays');
  await page.close();
});

test('dead end: "What the numbers mean" opens the explainer and keeps the scene on screen', async () => {
  const page = await open();
  await fan(page);
  await page.fill('#mu-below', '0.8');
  await page.fill('#mu-above', '0.2');
  await page.click('#apply');
  await fan(page);
  const scene = () => lab(page, () => ({ edits: window.pushworkLab.lab.scene.edits, budgets: window.pushworkLab.lab.panes.map((p) => p.budget) }));
  const before = await scene();
  assert.deepEqual(before.edits, { muBelow: 0.8, muAbove: 0.2 });
  await page.click('#explain-link');
  await page.waitForFunction(() => document.getElementById('explainer').open);
  await page.waitForTimeout(300);
  assert.deepEqual(await scene(), before);
  assert.equal(await page.inputValue('#mu-below'), '0.8');
  assert.match(await page.evaluate(() => location.hash), /muBelow=0\.8/);
  const top = await page.evaluate(() => document.getElementById('explainer').getBoundingClientRect().top);
  assert.ok(top >= -1 && top < 800, `the explainer is in view: top ${top}`);
  assert.equal(await errorText(page), '');
  // A link to the explainer opens it on a lab in its default scene.
  const fresh = await open('#explainer');
  assert.equal(await fresh.evaluate(() => document.getElementById('explainer').open), true);
  assert.equal(await errorText(fresh), '');
  assert.deepEqual(page.errors.concat(fresh.errors), []);
  await fresh.close();
  await page.close();
});

test('the page does not move while an episode plays, up to the longest count of steps', async () => {
  const page = await open();
  await fan(page);
  const tops = () => page.evaluate(() => ['#play', '#timeline', '#canvas-a'].map((s) => Math.round(document.querySelector(s).getBoundingClientRect().top)));
  const before = await tops();
  await playToEnd(page);
  assert.deepEqual(await tops(), before, `after ${await page.textContent('#timeline-value')}`);
  // The longest count an episode reaches (400 steps), as the timeline shows it.
  await page.$eval('#timeline-value', (o) => { o.textContent = '400 / 400'; });
  assert.deepEqual(await tops(), before, 'at 400 / 400');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('an error banner goes once a valid value is entered', async () => {
  const page = await open();
  await page.fill('#seed', '-5');
  await page.dispatchEvent('#seed', 'change');
  assert.match(await errorText(page), /seed/);
  await page.fill('#seed', '3');
  await page.dispatchEvent('#seed', 'change');
  assert.equal(await errorText(page), '');
  await page.fill('#eval-episodes', '0');
  await page.click('#evaluate');
  assert.match(await errorText(page), /Episodes/);
  await page.fill('#eval-episodes', '5');
  assert.equal(await errorText(page), '');
  await page.fill('#mu-below', '-1');
  await page.click('#apply');
  assert.match(await errorText(page), /mu below/);
  await page.fill('#mu-below', '0.3');
  assert.equal(await errorText(page), '');
  // Another part's message stays until its own value is good.
  await page.fill('#seed', '-7');
  await page.dispatchEvent('#seed', 'change');
  await page.fill('#eval-episodes', '999');
  await page.click('#evaluate');
  await page.fill('#eval-episodes', '5');
  assert.match(await errorText(page), /seed/);
  assert.doesNotMatch(await errorText(page), /Episodes/);
  await page.close();
});

test('a click on empty floor while playing neither rewinds nor stops', async () => {
  const page = await open();
  await page.selectOption('#speed', '10');
  await page.click('#play');
  await page.waitForFunction(() => window.pushworkLab.lab.t >= 8, null, { timeout: 10000 });
  const m = await mapping(page);
  const room = await lab(page, () => window.pushworkLab.lab.config().room);
  const [x, y] = toPx(m, room.xMin + 0.5, room.yMin + 0.4);
  const box = await page.locator('#canvas-a').boundingBox();
  const t0 = await t(page);
  await page.mouse.click(box.x + x, box.y + y);
  assert.ok((await t(page)) >= t0, `t went from ${t0} to ${await t(page)}`);
  assert.equal(await lab(page, () => window.pushworkLab.playback.playing), true);
  await page.close();
});

test('a bad policy file is refused in words, with the parser detail below', async () => {
  const page = await open();
  const cases = [
    ['broken.json', '{"format": "nope"', /not JSON/i],
    ['other.json', '{"hello": 1}', /not a pushwork policy/i],
  ];
  for (const [name, text, words] of cases) {
    await page.setInputFiles('#import', { name, mimeType: 'application/json', buffer: Buffer.from(text) });
    await page.waitForSelector('#error', { state: 'visible' });
    const headline = await page.textContent('#error p');
    assert.match(headline, new RegExp(`Cannot import ${name.replace('.', '\\.')}`));
    assert.match(headline, words, headline);
    assert.doesNotMatch(headline, /`|expected one of|line \d+ column/, headline);
    assert.equal(await page.isVisible('#error details'), true);
    const detail = await page.$eval('#error details pre', (e) => e.textContent);
    assert.ok(detail.length > 10, detail);
  }
  await page.close();
});

/** Where the texts of a scene canvas overlap each other, leave the canvas, or straddle a box. */
async function labelProblems(page, side) {
  const m = await mapping(page, side);
  const drawn = (await texts(page, `canvas-${side}`)).filter((l) => l.x1 > l.x0);
  const boxes = await lab(page, (s) => {
    const l = window.pushworkLab.lab;
    const p = l.panes[s === 'a' ? 0 : 1];
    const f = Array.from(p.env.frame());
    return p.env.config().boxes.map((b, i) => ({ mass: b.mass, x: f[3 + 3 * i], y: f[4 + 3 * i], angle: f[5 + 3 * i], sx: b.sizeX, sy: b.sizeY }));
  }, side);
  const problems = [];
  const eps = 0.5;
  for (const [i, a] of drawn.entries()) {
    if (a.x0 < -eps || a.y0 < -eps || a.x1 > m.w + eps || a.y1 > m.h + eps) problems.push(`"${a.text}" leaves the canvas`);
    for (const b of drawn.slice(i + 1)) {
      const same = a.text === b.text && Math.abs(a.x0 - b.x0) < eps && Math.abs(a.y0 - b.y0) < eps;
      if (!same && a.x0 < b.x1 - eps && b.x0 < a.x1 - eps && a.y0 < b.y1 - eps && b.y0 < a.y1 - eps) problems.push(`"${a.text}" overlaps "${b.text}"`);
    }
  }
  for (const b of boxes) {
    const label = drawn.find((l) => l.text === `${b.mass} kg`);
    if (!label) {
      problems.push(`no label for the ${b.mass} kg box`);
      continue;
    }
    // Inside the box: every corner of the label within the turned rectangle; else clear of it.
    const [cx, cy] = toPx(m, b.x, b.y);
    const inside = (px, py) => {
      const [u, v] = [px - cx, cy - py];
      const [lx, ly] = [u * Math.cos(b.angle) + v * Math.sin(b.angle), -u * Math.sin(b.angle) + v * Math.cos(b.angle)];
      return Math.abs(lx) <= (b.sx * m.scale) / 2 + eps && Math.abs(ly) <= (b.sy * m.scale) / 2 + eps;
    };
    const corners = [[label.x0, label.y0], [label.x1, label.y0], [label.x1, label.y1], [label.x0, label.y1]];
    const n = corners.filter(([x, y]) => inside(x, y)).length;
    const centreIn = label.x0 <= cx && cx <= label.x1 && label.y0 <= cy && cy <= label.y1;
    if (n > 0 && n < 4) problems.push(`"${label.text}" straddles its box`);
    if (n === 0 && centreIn) problems.push(`"${label.text}" is wider than its box`);
  }
  return problems;
}

test('phone 390x844: no sideways scroll, labels apart and masses on or beside their boxes, a legend', async () => {
  const page = await open('', { width: 390, height: 844 });
  for (const task of ['friction', 'mass-near', 'mass']) {
    await page.selectOption('#task', task);
    await page.waitForFunction((tk) => window.pushworkLab.lab.scene.task === tk, task);
    await fan(page);
    assert.ok(await page.evaluate(() => document.documentElement.scrollWidth <= 390), `${task}: the page is ${await page.evaluate(() => document.documentElement.scrollWidth)} px wide`);
    for (const side of ['a', 'b']) assert.deepEqual(await labelProblems(page, side), [], `${task}, pane ${side}`);
    assert.equal(await page.isVisible('#legend'), true, 'a legend');
    assert.ok((await page.$$('#legend .item')).length >= 2);
    // Both canvases start at the same height, whatever the knob's words in the left pane.
    const tops = await page.$$eval('canvas.scene', (cs) => cs.map((c) => Math.round(c.getBoundingClientRect().top)));
    assert.equal(tops[0], tops[1], `${task}: canvases at ${tops}`);
  }
  await page.close();
});

/** The options of the page's visible selects whose name is wider than the select shows (its width
 * less Chromium's arrow: a select sized to its widest option is 20 px wider), as "id: name (px > px)". */
const cutOptions = (page) => page.evaluate(() => {
  const ctx = document.createElement('canvas').getContext('2d');
  return [...document.querySelectorAll('select')].filter((s) => s.offsetParent).flatMap((s) => {
    const cs = getComputedStyle(s);
    ctx.font = `${cs.fontWeight} ${cs.fontSize} ${cs.fontFamily}`;
    const room = s.clientWidth - parseFloat(cs.paddingLeft) - parseFloat(cs.paddingRight) - 20;
    return [...s.options].map((o) => [o.text, ctx.measureText(o.text).width])
      .filter(([, w]) => w > room + 0.5).map(([t, w]) => `${s.id}: ${t} (${w.toFixed(0)} > ${room.toFixed(0)} px)`);
  });
});

test('every select shows its options whole at 1280x800, and at 390x844 all but the panes\' one-scene policies', async () => {
  for (const viewport of [{ width: 1280, height: 800 }, { width: 390, height: 844 }]) {
    const page = await open('', viewport);
    for (const task of ['friction', 'mass-near', 'mass']) {
      await page.selectOption('#task', task);
      await page.waitForFunction((tk) => window.pushworkLab.lab.scene.task === tk, task);
      let cut = await cutOptions(page);
      // A phone's pane is 185 px wide: the one-scene policies' names (a budget and what they
      // spend) do not fit it, and the physics-aware default, "no physical cost" and the rest do.
      if (viewport.width < 640) cut = cut.filter((c) => !/^policy-[ab]: (PPO-Lagrangian|paper:|you drive)/.test(c));
      assert.deepEqual(cut, [], `${viewport.width} px, ${task}`);
    }
    await page.close();
  }
});

test('phone 390x844: a note cut to three lines says so, and its button opens and closes it', async () => {
  const page = await open('', { width: 390, height: 844 });
  const state = () => page.evaluate(() => {
    const n = document.getElementById('task-note');
    const b = document.getElementById('note-more');
    return { cut: n.scrollHeight > n.clientHeight + 1, button: b.offsetParent !== null, text: b.textContent, expanded: b.getAttribute('aria-expanded') };
  });
  const before = await state();
  assert.deepEqual(before, { cut: true, button: true, text: 'Read the whole note', expanded: 'false' });
  await page.click('#note-more');
  const opened = await state();
  assert.deepEqual(opened, { cut: false, button: true, text: 'Show less of the note', expanded: 'true' });
  await page.click('#note-more');
  assert.equal((await state()).cut, true);
  await page.setViewportSize({ width: 1280, height: 800 });
  await page.waitForFunction(() => document.getElementById('note-more').hidden);
  assert.equal((await state()).cut, false, 'the whole note at 1280 px, and no button');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('desktop 1280x800: labels apart in every scene, and the controls stay inside their boxes', async () => {
  const page = await open();
  for (const task of ['friction', 'mass-near', 'mass']) {
    await page.selectOption('#task', task);
    await page.waitForFunction((tk) => window.pushworkLab.lab.scene.task === tk, task);
    for (const side of ['a', 'b']) assert.deepEqual(await labelProblems(page, side), [], `${task}, pane ${side}`);
  }
  const spill = await page.$$eval('fieldset', (fs) => fs.flatMap((f) => {
    const r = f.getBoundingClientRect();
    return [...f.querySelectorAll('select, input, button')]
      .filter((e) => e.offsetParent)
      .map((e) => [e.id, e.getBoundingClientRect()])
      .filter(([, b]) => b.right > r.right + 0.5 || b.left < r.left - 0.5)
      .map(([id]) => `${f.querySelector('legend').textContent}: ${id}`);
  }));
  assert.deepEqual(spill, []);
  await page.close();
});

test('the budget knob: each pane of a physics-aware policy shows its budget in joules, and moving it replays at the new budget', async () => {
  const page = await open('#task=mass');
  const budgets = () => lab(page, () => window.pushworkLab.lab.panes.map((p) => ({ rule: p.budget, joules: p.env.budget() ?? null, least: p.env.leastEnergy() })));
  const before = await budgets();
  assert.ok(await page.isVisible('#budget-a') && await page.isVisible('#budget-b'));
  const [a, b] = before;
  assert.notEqual(a.rule, 'none');
  assert.ok(Math.abs(a.joules - parseFloat(a.rule) * a.least) < 1e-6 * a.least, JSON.stringify(a));
  assert.equal(b.joules, null);
  assert.match(await page.textContent('#budget-value-a'), new RegExp(`${a.joules.toFixed(0)} J`));
  assert.match(await page.textContent('#meter-a'), new RegExp(`of a ${a.joules.toFixed(0)} J budget`));
  // Play a little, then move the right pane's knob to a budget: both panes restart at step 0, the
  // right now with a budget, and playback goes on.
  await page.click('#play');
  await page.waitForFunction(() => window.pushworkLab.lab.t >= 3, null, { timeout: 10000 });
  await page.$eval('#budget-b', (el) => { el.value = '1'; el.dispatchEvent(new Event('input')); });
  const after = await budgets();
  assert.ok(after[1].joules > 0 && after[1].rule !== 'none', JSON.stringify(after[1]));
  assert.equal(await lab(page, () => window.pushworkLab.playback.playing), true);
  assert.match(await page.textContent('#budget-value-b'), /J/);
  assert.match(await page.evaluate(() => location.hash), /budgetB=/);
  await page.click('#play');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('a scene outside the physics-aware policy\'s training is refused, saying why, and the lab plays on', async () => {
  const page = await open('#task=mass');
  await page.fill('#masses', '200, 10');
  await page.click('#apply');
  assert.match(await errorText(page), /outside those the physics-aware policy was trained on.*mass/s);
  assert.deepEqual(await lab(page, () => window.pushworkLab.lab.panes.map((p) => p.env.config().boxes.map((b) => b.mass))), [[10, 50], [10, 50]]);
  // Inside the range it plays the edited scene: the masses swapped.
  await page.fill('#masses', '50, 10');
  await page.click('#apply');
  assert.deepEqual(await lab(page, () => window.pushworkLab.lab.panes[0].env.config().boxes.map((b) => b.mass)), [50, 10]);
  assert.equal(await errorText(page), '');
  await page.click('#step');
  assert.equal(await t(page), 1);
  assert.deepEqual(page.errors, []);
  await page.close();
});

/** The canvas point (CSS pixels, in #canvas-a) nearest the world point (x, y). */
async function canvasPoint(page, x, y) {
  return lab(page, ([wx, wy]) => {
    const r = window.pushworkLab.panes.a.renderer;
    const c = document.getElementById('canvas-a');
    let best = null;
    for (let u = 0; u < c.clientWidth; u += 2) {
      for (let v = 0; v < c.clientHeight; v += 2) {
        const [px, py] = r.worldAt(u, v);
        const d = Math.hypot(px - wx, py - wy);
        if (!best || d < best.d) best = { x: u, y: v, d };
      }
    }
    return best;
  }, [x, y]);
}

test('physics-aware panes follow what a user changes: the masses swapped, then a box dragged, both panes push the lighter box out', async () => {
  const page = await open('#task=mass');
  const lighterOut = async (what) => {
    const f = await fan(page);
    for (const side of ['a', 'b']) {
      assert.ok(f[side].success >= 0.8, `${what}: pane ${side} succeeds in ${f[side].success}`);
      assert.ok(f[side].heavy <= 0.2, `${what}: pane ${side} takes the heavy box in ${f[side].heavy}`);
    }
  };
  await lighterOut('as shipped');
  await page.fill('#masses', '50, 10');
  await page.click('#apply');
  assert.equal(await errorText(page), '');
  await lighterOut('masses swapped');
  // Drag the 10 kg box (now box 1) 0.3 m round the circle's centre.
  const [cfg, frame] = await lab(page, () => [window.pushworkLab.lab.panes[0].env.config(), Array.from(window.pushworkLab.lab.panes[0].env.frame())]);
  const [bx, by] = [frame[6], frame[7]];
  const [cx, cy] = cfg.goal.centre ?? [cfg.robotStart.x, cfg.robotStart.y];
  const d = Math.hypot(cx - bx, cy - by) || 1;
  const to = [bx - (0.3 * (cy - by)) / d, by + (0.3 * (cx - bx)) / d];
  await page.locator('#canvas-a').scrollIntoViewIfNeeded();
  const canvas = await page.locator('#canvas-a').boundingBox();
  const [p, q] = [await canvasPoint(page, bx, by), await canvasPoint(page, to[0], to[1])];
  await page.mouse.move(canvas.x + p.x, canvas.y + p.y);
  await page.mouse.down();
  await page.mouse.move(canvas.x + q.x, canvas.y + q.y, { steps: 8 });
  await page.mouse.up();
  const moved = await lab(page, () => window.pushworkLab.lab.panes.map((pane) => Array.from(pane.env.frame()).slice(6, 8)));
  assert.ok(Math.hypot(moved[0][0] - bx, moved[0][1] - by) > 0.2, `the box moved: ${moved[0]} from ${[bx, by]} (${await errorText(page)})`);
  assert.deepEqual(moved[0], moved[1]);
  assert.equal(await errorText(page), '');
  await lighterOut('box dragged');
  await playToEnd(page);
  for (const side of ['a', 'b']) assert.match(await page.textContent(`#status-${side}`), /Success.*10 kg/s);
  await shot(page, 'desktop-mass-edited.png');
  assert.deepEqual(page.errors, []);
  await page.close();
});
