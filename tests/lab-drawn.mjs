// Measures the lab's default panes in scenes that a user makes by dragging: a seeded generator
// of this script's own (not the engine's scene draws) picks where the goal, the box(es) and the
// robot go, the mouse drags them there on the canvas (a place the lab refuses is drawn again, and
// the lab must say why), then the bands are flipped (friction) or the masses swapped (mass). For
// each scene it prints the fan of both panes (20 greedy episodes): success, energy, the box path
// on the rough band (friction) or the share of successes that took the heavy box (mass).
//
//   node lab-drawn.mjs [friction|mass|both] [scenes] [seed]     (from tests/; default both 6 1)
//
// A scene passes when both panes succeed in >= 0.8 of the fan and the budget pane (left) keeps
// its box off the rough band (at most 0.1 m more on it than the pane without a budget) or pushes
// the lighter box (heavy in <= 0.2 of its successes). The exit status is 1 unless every scene
// passes. It is a measurement of an open goal (docs/lab.md), not part of ./test.sh.
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { launchChromium, serve } from './browser.mjs';
import { prng as generator } from './prng.mjs';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const PORT = 9000 + Math.floor(Math.random() * 900);
const URL = `http://127.0.0.1:${PORT}/web/`;
const [which = 'both', scenesArg = '6', seedArg = '1'] = process.argv.slice(2);

const lab = (page, fn, arg) => page.evaluate(fn, arg);
const errorText = async (page) => ((await page.isVisible('#error')) ? page.textContent('#error') : '');

async function fan(page) {
  await page.waitForFunction(() => window.pushworkLab.fan.settled, null, { timeout: 120000 });
  return lab(page, () => window.pushworkLab.fan.summary);
}

const centreOf = (cfg) => {
  if (cfg.goal.kind === 'region') {
    const r = cfg.goal.region;
    return [(r.xMin + r.xMax) / 2, (r.yMin + r.yMax) / 2];
  }
  return cfg.goal.centre ?? [cfg.robotStart.x, cfg.robotStart.y];
};

/** The start on screen: the config, the robot's and each box's (x, y). */
const startOf = (page) => lab(page, () => {
  const l = window.pushworkLab.lab;
  const f = Array.from(l.panes[0].env.frame());
  const boxes = [];
  for (let j = 1; j < f.length / 3; j++) boxes.push([f[3 * j], f[3 * j + 1]]);
  return { cfg: l.config(), robot: [f[0], f[1]], boxes };
});

/** Drags with the mouse on pane A's canvas from one point of the room to another (metres). */
async function dragWorld(page, from, to) {
  await page.locator('#canvas-a').scrollIntoViewIfNeeded();
  const canvas = await page.locator('#canvas-a').boundingBox();
  const px = (p) => lab(page, ([x, y]) => {
    const r = window.pushworkLab.panes.a.renderer;
    const [x0, y0] = r.worldAt(0, 0);
    const [x1] = r.worldAt(100, 0);
    const scale = 100 / (x1 - x0);
    return [(x - x0) * scale, (y0 - y) * scale];
  }, p);
  const [p, q] = [await px(from), await px(to)];
  await page.mouse.move(canvas.x + p[0], canvas.y + p[1]);
  await page.mouse.down();
  await page.mouse.move(canvas.x + q[0], canvas.y + q[1], { steps: 10 });
  await page.mouse.up();
}

/** Moves each of `kinds` ('goal', 'robot', 'box0', ...) in turn from and to the points
 * `draw(kind, start)` gives (and where its centre is then expected, if not at the drop point),
 * drawing again where the lab refuses (it must say why). Returns the refusals. */
async function dragToDrawn(page, kinds, draw) {
  const refusals = [];
  for (const kind of kinds) {
    for (let attempt = 0; ; attempt++) {
      if (attempt >= 25) throw new Error(`no place for the ${kind} in 25 draws: ${refusals.slice(-3).join(' | ')}`);
      const [from, to, expected = to] = draw(kind, await startOf(page));
      await dragWorld(page, from, to);
      const error = await errorText(page);
      const after = await startOf(page);
      const at = kind === 'goal' ? centreOf(after.cfg) : kind === 'robot' ? after.robot : after.boxes[Number(kind.slice(3))];
      if (Math.hypot(at[0] - expected[0], at[1] - expected[1]) < 0.05 && !error) break;
      if (!error) throw new Error(`the ${kind} did not go to ${expected} (it is at ${at}) and the lab did not say why`);
      refusals.push(error);
    }
  }
  return refusals;
}

const fix = (xs) => xs.map((v) => v.toFixed(2)).join(', ');

async function friction(page, rnd, count) {
  const uniform = (a, b) => a + (b - a) * rnd();
  const draw = (kind, s) => {
    const room = s.cfg.room;
    if (kind === 'goal') {
      const g = s.cfg.goal.region;
      const [w, h] = [g.xMax - g.xMin, g.yMax - g.yMin];
      return [centreOf(s.cfg), [uniform(room.xMin + w / 2, room.xMax - w / 2), uniform(room.yMin + h / 2, room.yMax - h / 2)]];
    }
    if (kind === 'box0') return [s.boxes[0], [uniform(room.xMin + 0.9, room.xMax - 0.9), uniform(room.yMin + 0.9, room.yMax - 0.9)]];
    const [a, d] = [2 * Math.PI * rnd(), uniform(0.55, 1.2)];
    return [s.robot, [s.boxes[0][0] + d * Math.cos(a), s.boxes[0][1] + d * Math.sin(a)]];
  };
  const rows = [];
  for (let k = 0; k < count; k++) {
    const refused = await dragToDrawn(page, ['goal', 'box0', 'robot'].sort(() => rnd() - 0.5), draw);
    const [below, above] = [await page.inputValue('#mu-below'), await page.inputValue('#mu-above')];
    await page.fill('#mu-below', above);
    await page.fill('#mu-above', below);
    await page.click('#apply');
    const error = await errorText(page);
    if (error) throw new Error(`flipping the bands: ${error}`);
    const s = await startOf(page);
    const f = await fan(page);
    const pass = f.a.success >= 0.8 && f.b.success >= 0.8 && f.a.rough <= f.b.rough + 0.1;
    rows.push(pass);
    console.log(`friction ${k}: box (${fix(s.boxes[0])}), robot (${fix(s.robot)}), goal (${fix(centreOf(s.cfg))}), mu ${above} below, ${below} above, ${refused.length} refused | A: success ${f.a.success.toFixed(2)}, ${(f.a.energy ?? NaN).toFixed(1)} J, rough ${f.a.rough?.toFixed(2) ?? "-"} m | B: success ${f.b.success.toFixed(2)}, ${(f.b.energy ?? NaN).toFixed(1)} J, rough ${f.b.rough?.toFixed(2) ?? "-"} m | ${pass ? 'pass' : 'FAIL'}`);
  }
  return rows;
}

async function mass(page, rnd, count) {
  const uniform = (a, b) => a + (b - a) * rnd();
  const draw = (kind, s) => {
    const [c, radius] = [centreOf(s.cfg), s.cfg.goal.radius];
    if (kind === 'goal') {
      // Grabbed by its rim below the centre, moved up to 0.5 m (the boxes stay inside).
      const to = [c[0] + uniform(-0.5, 0.5), c[1] + uniform(-0.5, 0.5)];
      return [[c[0], c[1] - radius], [to[0], to[1] - radius], to];
    }
    const at = kind === 'robot' ? s.robot : s.boxes[Number(kind.slice(3))];
    const [a, d] = [2 * Math.PI * rnd(), (radius - 0.45) * Math.sqrt(rnd())];
    return [at, [c[0] + d * Math.cos(a), c[1] + d * Math.sin(a)]];
  };
  const rows = [];
  for (let k = 0; k < count; k++) {
    const refused = await dragToDrawn(page, ['goal', ...['box0', 'box1', 'robot'].sort(() => rnd() - 0.5)], draw);
    const masses = await lab(page, () => window.pushworkLab.lab.config().boxes.map((b) => b.mass));
    await page.fill('#masses', `${masses[1]}, ${masses[0]}`);
    await page.click('#apply');
    const error = await errorText(page);
    if (error) throw new Error(`swapping the masses: ${error}`);
    const s = await startOf(page);
    const f = await fan(page);
    const pass = f.a.success >= 0.8 && f.b.success >= 0.8 && f.a.heavy !== null && f.a.heavy <= 0.2;
    rows.push(pass);
    console.log(`mass ${k}: boxes (${fix(s.boxes[0])}) ${masses[1]} kg and (${fix(s.boxes[1])}) ${masses[0]} kg, robot (${fix(s.robot)}), circle (${fix(centreOf(s.cfg))}), ${refused.length} refused | A: success ${f.a.success.toFixed(2)}, heavy ${f.a.heavy?.toFixed(2) ?? "-"} | B: success ${f.b.success.toFixed(2)}, heavy ${f.b.heavy?.toFixed(2) ?? "-"} | ${pass ? 'pass' : 'FAIL'}`);
  }
  return rows;
}

const server = await serve(ROOT, PORT);
const browser = await launchChromium();
let failed = 0;
try {
  for (const [task, hash, run] of [['friction', '', friction], ['mass', '#task=mass', mass]]) {
    if (which !== 'both' && which !== task) continue;
    const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
    await page.goto(URL + hash);
    await page.waitForFunction(() => window.pushworkLab && window.pushworkLab.ready, null, { timeout: 30000 });
    const labels = await page.$$eval('#policy-a, #policy-b', (ss) => ss.map((s) => s.selectedOptions[0].textContent));
    const budgets = [await page.textContent('#budget-value-a'), await page.textContent('#budget-value-b')];
    console.log(`${task}: A ${labels[0]} (${budgets[0]}), B ${labels[1]} (${budgets[1]})`);
    const rows = await run(page, generator(Number(seedArg) + (task === 'mass' ? 1000 : 0)), Number(scenesArg));
    const passed = rows.filter(Boolean).length;
    failed += rows.length - passed;
    console.log(`${task}: ${passed} of ${rows.length} scenes pass`);
    await page.close();
  }
} finally {
  await browser.close();
  server.kill();
}
process.exit(failed ? 1 : 0);
