// The lab's model, without the DOM: the scene (task, seed, configuration, physics edits, a dragged
// start, a moved goal), the catalogue of policies (shipped, trained here, imported), and two panes
// stepped in lockstep. Every step's action is recorded, so that stepping back and scrubbing the
// timeline replay the episode exactly (the policies are greedy and the physics deterministic).
// It runs in the page and under Node (tests/lab.test.mjs) alike.

export const KEYBOARD = 'keyboard';
export const TASKS = ['friction', 'mass-near', 'mass'];
export const TASK_LABELS = {
  friction: 'Variable friction (the paper\u2019s scene)',
  'mass-near': 'Variable mass: heavy box ahead, light box behind',
  mass: 'Variable mass: the paper\u2019s eight layouts',
};
export const ACTIONS = ['forward', 'turn left', 'turn right', 'stop'];
export const STOP = 3;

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

/** Checks physics edits before anything is rebuilt; returns a list of problems (empty if none). */
export function checkEdits(edits, boxes) {
  const problems = [];
  for (const k of ['muBelow', 'muAbove']) {
    const v = edits[k];
    if (v === undefined || v === null) continue;
    if (typeof v !== 'number' || !Number.isFinite(v)) problems.push(`${k === 'muBelow' ? 'mu below' : 'mu above'} must be a number`);
    else if (v < 0 || v > 5) problems.push(`${k === 'muBelow' ? 'mu below' : 'mu above'} must be between 0 and 5, not ${v}`);
  }
  if (edits.masses) {
    if (edits.masses.length !== boxes) problems.push(`give ${boxes} box mass${boxes > 1 ? 'es' : ''}, not ${edits.masses.length}`);
    for (const m of edits.masses) {
      if (typeof m !== 'number' || !Number.isFinite(m)) problems.push('every mass must be a number');
      else if (m <= 0 || m > 1000) problems.push(`a box mass must be above 0 and at most 1000 kg, not ${m}`);
    }
  }
  if (edits.drive && !['fetch', 'servo'].includes(edits.drive)) problems.push(`drive must be fetch or servo, not ${edits.drive}`);
  return problems;
}

/** The task config a scene describes: the named task's, with the dragged start and the moved goal. */
export function sceneConfig(wasm, scene, baseConfigs) {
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
  }
  if (scene.goal) {
    if (cfg.goal.kind === 'region') cfg.goal.region = { ...scene.goal };
    else cfg.goal.centre = [scene.goal.x, scene.goal.y];
  }
  return cfg;
}

export function configurationCount(cfg) {
  if (cfg.layout.kind !== 'turned') return 1;
  return (cfg.layout.swap === false ? 1 : 2) * cfg.layout.headings.length;
}

/** One policy of the catalogue. */
export class Entry {
  constructor(wasm, { id, text, label, origin, description = '' }) {
    this.policy = new wasm.Policy(text);
    this.id = id;
    this.text = text;
    this.origin = origin;
    this.task = this.policy.task();
    this.cost = this.policy.cost();
    this.budget = this.policy.budget();
    const cfg = this.policy.taskConfig();
    this.frame = (cfg && cfg.observation) || 'world';
    this.label = label;
    this.description = description;
  }

  free() {
    this.policy.free();
  }
}

/** The policies by id, each for one task. */
export class Catalogue {
  constructor(wasm) {
    this.wasm = wasm;
    this.entries = new Map();
    this.counter = 0;
  }

  add(opts) {
    const e = new Entry(this.wasm, opts);
    if (!TASKS.includes(e.task)) {
      e.free();
      throw new Error(`the policy was trained for the task "${e.task}", which this lab does not offer (${TASKS.join(', ')})`);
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
    return [...this.entries.values()].filter((e) => e.task === task);
  }

  get(id) {
    return this.entries.get(id) || null;
  }
}

/** One pane: a policy (or the keyboard) driving its own env over the shared scene. */
export class Pane {
  constructor(id, policyId) {
    this.id = id;
    this.policyId = policyId;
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
  constructor(wasm, catalogue) {
    this.wasm = wasm;
    this.catalogue = catalogue;
    this.baseConfigs = {};
    this.scene = defaultScene();
    this.panes = [new Pane('a', null), new Pane('b', null)];
    this.t = 0;
    this.keyAction = STOP;
  }

  config() {
    return sceneConfig(this.wasm, this.scene, this.baseConfigs);
  }

  entryOf(pane) {
    return pane.policyId === KEYBOARD ? null : this.catalogue.get(pane.policyId);
  }

  /** A new env for a pane over the scene (its policy's cost, normaliser and observation frame). */
  makeEnv(pane, cfg = this.config()) {
    const edits = editOptions(this.scene.edits);
    const entry = this.entryOf(pane);
    if (!entry) return new this.wasm.Env(this.scene.task, { ...edits, config: cfg, cost: 'none' });
    return this.wasm.Env.fromPolicy(entry.policy, { ...edits, config: cfg, observation: entry.frame });
  }

  resetEnv(env, cfg) {
    const turned = configurationCount(cfg) > 1;
    env.reset(this.scene.seed, turned ? this.scene.configuration : undefined);
  }

  /**
   * Rebuilds both panes from the scene and starts the episode. Builds everything first and
   * replaces nothing on failure, so a bad edit leaves the lab as it was.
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

  /** The action a pane takes now, and the policy's probabilities (null for the keyboard). */
  decide(pane) {
    const entry = this.entryOf(pane);
    if (!entry) return { action: this.keyAction, probabilities: null };
    const obs = pane.env.observation();
    return { action: entry.policy.act(obs), probabilities: Array.from(entry.policy.probabilities(obs)) };
  }

  stepPane(pane, recorded) {
    if (pane.over) return;
    const { action, probabilities } = recorded !== undefined ? { action: recorded.action, probabilities: recorded.probabilities } : this.decide(pane);
    const r = pane.env.step(action);
    pane.actions.length = pane.results.length;
    pane.actions.push(action);
    pane.results.push(r);
    pane.probabilities.push(probabilities);
    pane.energy += r.info.pushingEnergy;
    pane.over = r.terminated || r.truncated;
  }

  /** One step of both panes (past the recorded history: new decisions; a keyboard pane's future
   * is forgotten once it steps anew). */
  step() {
    for (const p of this.panes) {
      // Stepping after a step back: drop what was recorded beyond t.
      if (p.results.length > this.t) this.truncate(p, this.t);
      this.stepPane(p);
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

  /** Moves a body (robot, box i) or the goal to (x, y) at step 0; returns false (the lab
   * unchanged) if it would overlap something or leave the room. */
  drag(kind, index, x, y) {
    const before = { placement: this.scene.placement, goal: this.scene.goal };
    if (kind === 'goal') {
      const cfg = this.config();
      if (cfg.goal.kind === 'region') {
        const r = cfg.goal.region;
        const [w, h] = [r.xMax - r.xMin, r.yMax - r.yMin];
        const room = cfg.room;
        const cx = Math.max(room.xMin + w / 2, Math.min(room.xMax - w / 2, x));
        const cy = Math.max(room.yMin + h / 2, Math.min(room.yMax - h / 2, y));
        this.scene.goal = { xMin: cx - w / 2, xMax: cx + w / 2, yMin: cy - h / 2, yMax: cy + h / 2 };
      } else {
        this.scene.goal = { x, y };
      }
    } else {
      if (this.t > 0) this.seek(0);
      const f = Array.from(this.panes[0].env.frame());
      const pose = (j) => ({ x: f[3 * j], y: f[3 * j + 1], angle: f[3 * j + 2] });
      const placement = { robot: pose(0), boxes: [] };
      for (let j = 1; j < f.length / 3; j++) placement.boxes.push(pose(j));
      const target = kind === 'robot' ? placement.robot : placement.boxes[index];
      target.x = x;
      target.y = y;
      this.scene.placement = placement;
    }
    try {
      this.rebuild();
      return true;
    } catch {
      this.scene.placement = before.placement;
      this.scene.goal = before.goal;
      this.rebuild();
      return false;
    }
  }

  /** Turns the robot of a dragged start (radians). */
  turnRobot(delta) {
    if (this.t > 0) this.seek(0);
    const f = Array.from(this.panes[0].env.frame());
    const pose = (j) => ({ x: f[3 * j], y: f[3 * j + 1], angle: f[3 * j + 2] });
    const placement = { robot: pose(0), boxes: [] };
    for (let j = 1; j < f.length / 3; j++) placement.boxes.push(pose(j));
    placement.robot.angle += delta;
    const before = this.scene.placement;
    this.scene.placement = placement;
    try {
      this.rebuild();
    } catch (e) {
      this.scene.placement = before;
      this.rebuild();
      throw e;
    }
  }
}
