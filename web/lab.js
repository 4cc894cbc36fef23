// The lab's model, without the DOM: the scene (task, seed, configuration, physics edits, a dragged
// start, a moved goal), the catalogue of policies (shipped, trained here, imported), and two panes
// stepped in lockstep. Every step's action is recorded, so that stepping back and scrubbing the
// timeline replay the episode exactly (the policies are greedy and the physics deterministic).
// What it knows of the engine (task names, actions, the stop action, the ranges of the physics
// edits, the start noise) it reads from the engine's `constants()`, so that nothing of Rust is
// copied here. It runs in the page and under Node alike (tests/lab.test.mjs).

export const KEYBOARD = 'keyboard';
/** The lab's own names of the tasks it shows, in the order it shows them (presentation only:
 * which tasks exist is the engine's `constants().tasks`). */
export const TASK_LABELS = {
  friction: 'Variable friction (the paper\u2019s scene)',
  'mass-near': 'Variable mass: heavy box ahead',
  mass: 'Variable mass (the paper\u2019s layouts)',
};
/** The largest seed the lab takes (its evaluations use seed + 1000, training seed + 1). */
export const MAX_SEED = 2 ** 31;

/** What the lab takes from the engine: `{ tasks, boxes, configurations, actions, stop, drives,
 * costVariants, startNoise, mu: { min, max }, mass: { min, max }, maxBoxes, maxPolicyBytes }`. */
export function engineFacts(wasm) {
  const c = wasm.constants();
  return {
    tasks: c.tasks.map((t) => t.name),
    boxes: Object.fromEntries(c.tasks.map((t) => [t.name, t.boxes])),
    configurations: Object.fromEntries(c.tasks.map((t) => [t.name, t.configurations])),
    actions: c.actions.map((a) => a.replace(/-/g, ' ')),
    stop: c.stopAction,
    drives: c.drives,
    costVariants: c.costVariants,
    startNoise: c.startNoise,
    mu: { ...c.editRanges.mu },
    mass: { ...c.editRanges.mass },
    maxBoxes: c.editRanges.boxes,
    maxPolicyBytes: c.maxPolicyBytes,
  };
}

/** The tasks in the order the lab shows them: those it has a name for first, then the rest. */
export function taskOrder(facts) {
  const named = Object.keys(TASK_LABELS).filter((t) => facts.tasks.includes(t));
  return named.concat(facts.tasks.filter((t) => !named.includes(t)));
}

/** A fresh scene of a task. */
export function defaultScene(task = 'friction') {
  return { task, seed: 0, configuration: 0, edits: {}, placement: null, goal: null };
}

/** The physics edits of a scene as `Env` options (only those set). */
export function editOptions(edits) {
  const o = {};
  for (const k of ['muBelow', 'muAbove', 'masses', 'drive']) if (edits[k] !== undefined && edits[k] !== null) o[k] = edits[k];
  return o;
}

/** Checks physics edits against the engine's ranges (`facts`) before anything is rebuilt;
 * returns a list of problems (empty if none). */
export function checkEdits(edits, boxes, facts) {
  const problems = [];
  const { mu, mass } = facts;
  for (const k of ['muBelow', 'muAbove']) {
    const v = edits[k];
    if (v === undefined || v === null) continue;
    const name = k === 'muBelow' ? 'mu below' : 'mu above';
    if (typeof v !== 'number' || !Number.isFinite(v)) problems.push(`${name} must be a number`);
    else if (v < mu.min || v > mu.max) problems.push(`${name} must be from ${mu.min} to ${mu.max}, not ${v}`);
  }
  if (edits.masses) {
    if (edits.masses.length !== boxes) problems.push(`give ${boxes} box mass${boxes > 1 ? 'es' : ''}, not ${edits.masses.length}`);
    for (const m of edits.masses) {
      if (typeof m !== 'number' || !Number.isFinite(m)) problems.push('every mass must be a number');
      else if (m < mass.min || m > mass.max) problems.push(`a box mass must be from ${mass.min} to ${mass.max} kg, not ${m}`);
    }
  }
  if (edits.drive !== undefined && edits.drive !== null && !facts.drives.includes(edits.drive)) problems.push(`drive must be ${facts.drives.join(' or ')}, not ${edits.drive}`);
  return problems;
}

/** The task config a scene describes: the named task's, with the dragged start and the moved goal.
 * An undragged start is jittered by `startNoise` (m and rad), so that the seed picks the start; a
 * dragged one is exact. */
export function sceneConfig(wasm, scene, baseConfigs, startNoise = 0) {
  if (!baseConfigs[scene.task]) {
    const env = new wasm.Env(scene.task);
    baseConfigs[scene.task] = env.config();
    env.free();
  }
  const cfg = structuredClone(baseConfigs[scene.task]);
  if (scene.placement) {
    if (cfg.goal.kind === 'leave-circle' && !cfg.goal.centre) cfg.goal.centre = [cfg.robotStart.x, cfg.robotStart.y];
    cfg.robotStart = { ...scene.placement.robot };
    scene.placement.boxes.forEach((p, i) => {
      cfg.boxes[i].start = { ...p };
    });
    cfg.layout = { kind: 'fixed' };
    cfg.startNoise = 0;
  } else {
    cfg.startNoise = startNoise;
  }
  if (scene.goal) {
    if (cfg.goal.kind === 'region') cfg.goal.region = { ...scene.goal };
    else cfg.goal.centre = [scene.goal.x, scene.goal.y];
  }
  return cfg;
}

/** The scene an env starts, as a config with fixed starts: the poses of its first frame (after
 * the start noise and the configuration's turn), its physics and its goal (a circle without a
 * centre is centred on the configured robot start, as the engine does). */
export function fixedScene(env, cfg) {
  const scene = structuredClone(env.config());
  const f = Array.from(env.frame());
  if (scene.goal.kind === 'leave-circle' && !scene.goal.centre) scene.goal.centre = [cfg.robotStart.x, cfg.robotStart.y];
  scene.robotStart = { x: f[0], y: f[1], angle: f[2] };
  scene.boxes.forEach((b, k) => {
    b.start = { x: f[3 + 3 * k], y: f[4 + 3 * k], angle: f[5 + 3 * k] };
  });
  scene.layout = { kind: 'fixed' };
  scene.startNoise = 0;
  return scene;
}

export function configurationCount(cfg) {
  if (cfg.layout.kind !== 'turned') return 1;
  return (cfg.layout.swap === false ? 1 : 2) * cfg.layout.headings.length;
}

/** The budgets a physics-aware policy's knob offers: none, or a factor of the scene's least
 * pushing energy (the range it was trained on, 1.1x to 3x). */
export const BUDGET_FACTORS = [1.1, 1.2, 1.25, 1.3, 1.5, 1.75, 2, 2.5, 3];

/** The knob's positions: 0 is no budget, then the factors, tightest last. */
export const BUDGET_KNOB = ['none', ...BUDGET_FACTORS.slice().reverse().map((f) => `${f}x`)];

/** A budget rule of the knob ('none' or e.g. '1.3x') as a short phrase. */
export function budgetPhrase(rule) {
  return rule === 'none' ? 'no budget' : `budget ${rule.replace('x', '\u00d7')} least energy`;
}

/** One policy of the catalogue. A physics-aware policy (`aware`: its observation is the scene's,
 * the floor, the masses and the goal, and its energy budget) plays any scene of its task's
 * distribution, at the budget a pane gives it; `tasks` are the lab's tasks it is listed in. */
export class Entry {
  constructor(wasm, { id, text, label, origin, description = '', tasks = null }) {
    this.policy = new wasm.Policy(text);
    this.id = id;
    this.text = text;
    this.origin = origin;
    this.task = this.policy.task();
    this.cost = this.policy.cost();
    this.budget = this.policy.budget();
    const cfg = this.policy.taskConfig();
    this.frame = (cfg && cfg.observation) || 'world';
    this.aware = this.frame.startsWith('scene');
    this.tasks = tasks || [this.task];
    this.label = label;
    this.description = description;
  }

  free() {
    this.policy.free();
  }
}

/** The policies by id, each for one of the engine's tasks. */
export class Catalogue {
  constructor(wasm, facts = engineFacts(wasm)) {
    this.wasm = wasm;
    this.facts = facts;
    this.entries = new Map();
    this.counter = 0;
  }

  add(opts) {
    const e = new Entry(this.wasm, opts);
    const tasks = this.facts.tasks;
    if (!e.tasks.every((t) => tasks.includes(t))) {
      e.free();
      throw new Error(`the policy was trained for the task "${e.task}", which this lab does not offer (${tasks.join(', ')})`);
    }
    const old = this.entries.get(e.id);
    if (old) old.free();
    this.entries.set(e.id, e);
    return e;
  }

  /** A new id for a trained or imported policy (never overwriting another). */
  nextId(prefix) {
    this.counter += 1;
    return `${prefix}-${this.counter}`;
  }

  forTask(task) {
    return [...this.entries.values()].filter((e) => e.tasks.includes(task));
  }

  get(id) {
    return this.entries.get(id) || null;
  }
}

/** One pane: a policy (or the keyboard) driving its own env over the shared scene; `budget` is
 * the energy budget a physics-aware policy plays to ('none' or a factor such as '1.3x'). */
export class Pane {
  constructor(id, policyId, budget = 'none') {
    this.id = id;
    this.policyId = policyId;
    this.budget = budget;
    this.env = null;
    this.actions = [];
    this.results = [];
    this.probabilities = [];
    this.energy = 0;
    this.over = false;
  }
}

/** The two panes over one scene, stepped together; `t` is the step both panes show. */
export class Lab {
  constructor(wasm, catalogue, facts = catalogue.facts) {
    this.wasm = wasm;
    this.facts = facts;
    this.catalogue = catalogue;
    this.baseConfigs = {};
    this.scene = defaultScene();
    this.panes = [new Pane('a', null), new Pane('b', null)];
    this.t = 0;
  }

  config() {
    return sceneConfig(this.wasm, this.scene, this.baseConfigs, this.facts.startNoise);
  }

  entryOf(pane) {
    return pane.policyId === KEYBOARD ? null : this.catalogue.get(pane.policyId);
  }

  /** A new env for a pane over the scene (its policy's cost, normaliser and observation frame). */
  makeEnv(pane, cfg = this.config()) {
    const edits = editOptions(this.scene.edits);
    const entry = this.entryOf(pane);
    if (!entry) return new this.wasm.Env(this.scene.task, { ...edits, config: cfg, cost: 'none' });
    return this.wasm.Env.fromPolicy(entry.policy, this.envOptions(pane, cfg));
  }

  /** The `Env` options of a pane's policy over the scene: the edits, the scene's config, the
   * policy's observation frame and, for a physics-aware policy, the pane's budget. */
  envOptions(pane, cfg = this.config()) {
    const entry = this.entryOf(pane);
    const o = { ...editOptions(this.scene.edits), config: cfg, observation: entry.frame };
    if (entry.aware) o.budget = pane.budget;
    return o;
  }

  resetEnv(env, cfg) {
    const turned = configurationCount(cfg) > 1;
    env.reset(this.scene.seed, turned ? this.scene.configuration : undefined);
  }

  /**
   * Rebuilds both panes from the scene and starts the episode. Builds everything first and
   * replaces nothing on failure (an engine error, or a start with a box already at the goal), so
   * a bad edit leaves the lab as it was.
   */
  rebuild() {
    const cfg = this.config();
    const envs = [];
    try {
      for (const p of this.panes) {
        const env = this.makeEnv(p, cfg);
        envs.push(env);
        this.resetEnv(env, cfg);
      }
      const problem = this.startProblem(cfg) || this.outsideProblem(envs, cfg);
      if (problem) throw new Error(problem);
    } catch (e) {
      for (const env of envs) env.free();
      throw e;
    }
    this.panes.forEach((p, i) => {
      if (p.env) p.env.free();
      p.env = envs[i];
      p.actions = [];
      p.results = [];
      p.probabilities = [];
      p.energy = 0;
      p.over = false;
    });
    this.t = 0;
  }

  /** Why the scene's start cannot be played, or null: a box outside the circle of a mass task
   * (its task is to push one out; the engine does not check this yet), or, as the engine judges
   * it, a start from which one step of standing still ends the episode (a box already at the
   * goal would "succeed" at once). */
  startProblem(cfg) {
    const env = new this.wasm.Env(this.scene.task, { ...editOptions(this.scene.edits), config: cfg, cost: 'none' });
    try {
      this.resetEnv(env, cfg);
      if (cfg.goal.kind === 'leave-circle') {
        const f = Array.from(env.frame());
        const c = cfg.goal.centre || [cfg.robotStart.x, cfg.robotStart.y];
        const out = cfg.boxes.findIndex((_, i) => Math.hypot(f[3 + 3 * i] - c[0], f[4 + 3 * i] - c[1]) > cfg.goal.radius);
        if (out >= 0) return `the ${cfg.boxes[out].mass} kg box would start outside the circle`;
      }
      if (!env.step(this.facts.stop).terminated) return null;
      const s = env.episode().summary;
      if (!s.success) return 'the episode would end at once';
      const where = cfg.goal.kind === 'region' ? 'the box would start inside the goal' : `the ${cfg.boxes[s.pushedOut].mass} kg box would start outside the circle`;
      return `${where}, and the episode would end at once`;
    } finally {
      env.free();
    }
  }

  /** Why a physics-aware policy cannot be shown this start, or null: the scene (as its env
   * starts it) lies outside the scenes the policy was trained on, as the engine judges it. */
  outsideProblem(envs, cfg) {
    const i = this.panes.findIndex((p) => this.entryOf(p)?.aware);
    if (i < 0) return null;
    const entry = this.entryOf(this.panes[i]);
    try {
      this.wasm.checkScene(entry.task, fixedScene(envs[i], cfg));
      return null;
    } catch (e) {
      const why = String((e && e.message) || e);
      const where = this.panes.filter((p) => this.entryOf(p)?.aware).length > 1 ? 'both panes' : `the ${i ? 'right' : 'left'} pane`;
      const what = why.replace(/^invalid config: /, '');
      return `this scene is outside those the physics-aware policy was trained on (${what}); undo the change, or play a policy of the paper's scene in ${where}`;
    }
  }

  /** The action a pane takes now (`keyAction` for the keyboard), and the policy's
   * probabilities (null for the keyboard). */
  decide(pane, keyAction) {
    const entry = this.entryOf(pane);
    if (!entry) return { action: keyAction, probabilities: null };
    const obs = pane.env.observation();
    return { action: entry.policy.act(obs), probabilities: Array.from(entry.policy.probabilities(obs)) };
  }

  stepPane(pane, recorded, keyAction = this.facts.stop) {
    if (pane.over) return;
    const { action, probabilities } = recorded !== undefined ? { action: recorded.action, probabilities: recorded.probabilities } : this.decide(pane, keyAction);
    const r = pane.env.step(action);
    pane.actions.length = pane.results.length;
    pane.actions.push(action);
    pane.results.push(r);
    pane.probabilities.push(probabilities);
    pane.energy += r.info.pushingEnergy;
    pane.over = r.terminated || r.truncated;
  }

  /** One step of both panes (past the recorded history: new decisions; a keyboard pane's future
   * is forgotten once it steps anew). A keyboard pane takes `keyAction` (default: stop). */
  step(keyAction = this.facts.stop) {
    for (const p of this.panes) {
      // Stepping after a step back: drop what was recorded beyond t.
      if (p.results.length > this.t) this.truncate(p, this.t);
      this.stepPane(p, undefined, keyAction);
    }
    this.t += 1;
  }

  truncate(pane, k) {
    pane.actions.length = k;
    pane.results.length = k;
    pane.probabilities.length = k;
  }

  get recorded() {
    return Math.max(...this.panes.map((p) => p.results.length));
  }

  get over() {
    return this.panes.every((p) => p.over);
  }

  /** Shows step k (0 to the recorded length) by replaying the recorded actions from the start. */
  seek(k) {
    const target = Math.max(0, Math.min(k, this.recorded));
    const cfg = this.config();
    for (const p of this.panes) {
      const actions = p.actions.slice();
      const probs = p.probabilities.slice();
      const results = p.results.slice();
      const env = this.makeEnv(p, cfg);
      this.resetEnv(env, cfg);
      if (p.env) p.env.free();
      p.env = env;
      p.actions = [];
      p.results = [];
      p.probabilities = [];
      p.energy = 0;
      p.over = false;
      for (let i = 0; i < Math.min(target, actions.length); i++) this.stepPane(p, { action: actions[i], probabilities: probs[i] });
      // Keep the rest of the history, so that scrubbing forward again shows it.
      for (let i = p.results.length; i < actions.length; i++) {
        p.actions.push(actions[i]);
        p.results.push(results[i]);
        p.probabilities.push(probs[i]);
      }
      p.over = p.results.length > 0 && p.env.isOver();
    }
    this.t = target;
  }

  stepBack() {
    if (this.t > 0) this.seek(this.t - 1);
  }

  /** The recorded history of a pane up to the shown step. */
  shown(pane) {
    return pane.results.slice(0, this.t);
  }

  /** The start (step 0) as a dragged placement: the robot's and each box's pose. */
  startPlacement() {
    if (this.t > 0) this.seek(0);
    const f = Array.from(this.panes[0].env.frame());
    const pose = (j) => ({ x: f[3 * j], y: f[3 * j + 1], angle: f[3 * j + 2] });
    const placement = { robot: pose(0), boxes: [] };
    for (let j = 1; j < f.length / 3; j++) placement.boxes.push(pose(j));
    return placement;
  }

  /** Changes the scene's start or goal (`change` edits `this.scene`) and rebuilds; if the engine
   * refuses the scene, restores it and returns why (null when it was taken). */
  changeStart(change) {
    const before = { placement: this.scene.placement, goal: this.scene.goal };
    change(this.scene);
    try {
      this.rebuild();
      return null;
    } catch (e) {
      Object.assign(this.scene, before);
      this.rebuild();
      return String((e && e.message) || e);
    }
  }

  /** Moves a body (robot, box i) or the goal to (x, y) at step 0. Returns null, or why not (the
   * lab unchanged): it would overlap something, leave the room, or start a box at the goal. */
  drag(kind, index, x, y) {
    if (kind === 'goal') {
      const cfg = this.config();
      return this.changeStart((scene) => {
        if (cfg.goal.kind === 'region') {
          const r = cfg.goal.region;
          const [w, h] = [r.xMax - r.xMin, r.yMax - r.yMin];
          const room = cfg.room;
          const cx = Math.max(room.xMin + w / 2, Math.min(room.xMax - w / 2, x));
          const cy = Math.max(room.yMin + h / 2, Math.min(room.yMax - h / 2, y));
          scene.goal = { xMin: cx - w / 2, xMax: cx + w / 2, yMin: cy - h / 2, yMax: cy + h / 2 };
        } else {
          scene.goal = { x, y };
        }
      });
    }
    const placement = this.startPlacement();
    const target = kind === 'robot' ? placement.robot : placement.boxes[index];
    target.x = x;
    target.y = y;
    return this.changeStart((scene) => {
      scene.placement = placement;
    });
  }

  /** Turns the robot of the start (radians); returns null, or why not (the lab unchanged). */
  turnRobot(delta) {
    const placement = this.startPlacement();
    placement.robot.angle += delta;
    return this.changeStart((scene) => {
      scene.placement = placement;
    });
  }
}
