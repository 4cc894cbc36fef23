// The lab's state in the URL's hash, so that a teacher can send a link to the exact scene:
// task, seed, configuration, mu, masses, drive, a dragged start, a moved goal and the two
// policies. Parsing never throws: each bad parameter becomes a message naming it, and the rest is
// kept. What is valid (tasks, ranges, drives) is the engine's, from `engineFacts` (lab.js).
// Tested under Node by tests/url.test.mjs.

import { BUDGET_FACTORS, MAX_SEED } from './lab.js';

/** The budgets a link may give a pane's physics-aware policy: 'none' or a factor of the knob. */
const BUDGETS = ['none', ...BUDGET_FACTORS.map((f) => `${f}x`)];

const num = (s) => (s === null || s.trim() === '' ? NaN : Number(s));

function numbers(s, n, name, problems) {
  const parts = s.split(',').map(num);
  if (parts.length !== n || parts.some((v) => !Number.isFinite(v))) {
    problems.push(`${name}: expected ${n} comma-separated numbers, got "${s}"`);
    return null;
  }
  return parts;
}

/** Writes the scene, the panes' policies and their budgets (null: none given) as a hash string
 * (without '#'). */
export function toHash(scene, policies, budgets = [null, null]) {
  const p = new URLSearchParams();
  p.set('task', scene.task);
  if (scene.seed) p.set('seed', String(scene.seed));
  if (scene.configuration) p.set('config', String(scene.configuration));
  const e = scene.edits;
  if (e.muBelow !== undefined) p.set('muBelow', String(e.muBelow));
  if (e.muAbove !== undefined) p.set('muAbove', String(e.muAbove));
  if (e.masses) p.set('masses', e.masses.join(','));
  if (e.drive) p.set('drive', e.drive);
  if (scene.placement) {
    const r = scene.placement.robot;
    p.set('robot', [r.x, r.y, r.angle].map((v) => v.toFixed(3)).join(','));
    p.set('boxes', scene.placement.boxes.map((b) => [b.x, b.y, b.angle].map((v) => v.toFixed(3)).join(',')).join(';'));
  }
  if (scene.goal) {
    const g = scene.goal;
    p.set('goal', ('xMin' in g ? [g.xMin, g.yMin, g.xMax, g.yMax] : [g.x, g.y]).map((v) => v.toFixed(3)).join(','));
  }
  if (policies[0]) p.set('a', policies[0]);
  if (policies[1]) p.set('b', policies[1]);
  if (budgets[0]) p.set('budgetA', budgets[0]);
  if (budgets[1]) p.set('budgetB', budgets[1]);
  return p.toString();
}

/** Reads a hash against the engine's `facts`: `{ scene, policies: [a, b], budgets: [a, b],
 * problems }`, the scene holding only what was given and valid (a budget not given is null). */
export function fromHash(hash, facts) {
  const p = new URLSearchParams(hash.replace(/^#/, ''));
  const problems = [];
  const scene = { edits: {} };
  const task = p.get('task');
  if (task !== null) {
    if (facts.tasks.includes(task)) scene.task = task;
    else problems.push(`task: "${task}" is not one of ${facts.tasks.join(', ')}`);
  }
  const int = (name, max) => {
    const s = p.get(name);
    if (s === null) return undefined;
    const v = num(s);
    if (!Number.isInteger(v) || v < 0 || v > max) {
      problems.push(`${name}: expected a whole number from 0 to ${max}, got "${s}"`);
      return undefined;
    }
    return v;
  };
  const seed = int('seed', MAX_SEED);
  if (seed !== undefined) scene.seed = seed;
  const configurations = scene.task ? facts.configurations[scene.task] : Math.max(...Object.values(facts.configurations));
  const config = int('config', configurations - 1);
  if (config !== undefined) scene.configuration = config;
  for (const k of ['muBelow', 'muAbove']) {
    const s = p.get(k);
    if (s === null) continue;
    const v = num(s);
    if (!Number.isFinite(v) || v < facts.mu.min || v > facts.mu.max) problems.push(`${k}: expected a number from ${facts.mu.min} to ${facts.mu.max}, got "${s}"`);
    else scene.edits[k] = v;
  }
  const masses = p.get('masses');
  if (masses !== null) {
    const ms = masses.split(',').map(num);
    const { min, max } = facts.mass;
    const count = scene.task ? facts.boxes[scene.task] : null;
    const counted = count === null ? ms.length >= 1 && ms.length <= facts.maxBoxes : ms.length === count;
    if (!counted || ms.some((m) => !(m >= min && m <= max))) {
      problems.push(`masses: expected ${count === null ? `1 to ${facts.maxBoxes}` : count} masses from ${min} to ${max} kg, got "${masses}"`);
    } else scene.edits.masses = ms;
  }
  const drive = p.get('drive');
  if (drive !== null) {
    if (facts.drives.includes(drive)) scene.edits.drive = drive;
    else problems.push(`drive: expected ${facts.drives.join(' or ')}, got "${drive}"`);
  }
  const robot = p.get('robot');
  const boxes = p.get('boxes');
  if (robot !== null || boxes !== null) {
    const r = robot !== null ? numbers(robot, 3, 'robot', problems) : null;
    const bs = boxes !== null ? boxes.split(';').map((b, i) => numbers(b, 3, `boxes[${i}]`, problems)) : null;
    if (r && bs && bs.every(Boolean)) {
      scene.placement = {
        robot: { x: r[0], y: r[1], angle: r[2] },
        boxes: bs.map((b) => ({ x: b[0], y: b[1], angle: b[2] })),
      };
    } else if (!(r && bs)) {
      problems.push('robot and boxes: a dragged start needs both');
    }
  }
  const goal = p.get('goal');
  if (goal !== null) {
    const parts = goal.split(',');
    const g = numbers(goal, parts.length === 2 ? 2 : 4, 'goal', problems);
    if (g && g.length === 4) scene.goal = { xMin: g[0], yMin: g[1], xMax: g[2], yMax: g[3] };
    else if (g) scene.goal = { x: g[0], y: g[1] };
  }
  const budgets = ['budgetA', 'budgetB'].map((k) => {
    const s = p.get(k);
    if (s === null) return null;
    if (BUDGETS.includes(s)) return s;
    problems.push(`${k}: expected ${BUDGETS.join(', ')}, got "${s}"`);
    return null;
  });
  return { scene, policies: [p.get('a'), p.get('b')], budgets, problems };
}
