// The "Physics" panel: mu of each band, the boxes' masses and the robot's drive. Values are
// checked against the engine's ranges before anything is rebuilt; a refused edit leaves the
// scene as it was and says why.
import { checkEdits } from '../lab.js';

export class PhysicsPanel {
  constructor(stage, els) {
    this.stage = stage;
    this.el = els; // { muBelow, muAbove, muBelowLabel, muAboveLabel, masses, drive, apply, defaults }
    const { mu } = stage.facts;
    for (const input of [els.muBelow, els.muAbove]) {
      input.min = String(mu.min);
      input.max = String(mu.max);
    }
    els.drive.innerHTML = '';
    const names = { fetch: 'Fetch (torque and power limits)', servo: 'ideal servo (holds its speed)' };
    for (const d of stage.facts.drives) els.drive.add(new Option(names[d] || d, d));
    const guard = (fn) => stage.errors.guard('physics', fn);
    els.apply.addEventListener('click', guard(() => this.apply()));
    els.defaults.addEventListener('click', guard(() => {
      stage.lab.scene.edits = {};
      stage.errors.clear('physics');
      stage.rebuild();
    }));
    // A message about a value goes as soon as the values are good again.
    for (const input of [els.muBelow, els.muAbove, els.masses]) {
      input.addEventListener('input', () => {
        if (this.read().problems.length === 0) stage.errors.clear('physics');
      });
    }
    stage.on('rebuilt', () => this.sync());
  }

  /** The inputs show the scene's physics. */
  sync() {
    const lab = this.stage.lab;
    const cfg = lab.config();
    const e = lab.scene.edits;
    const el = this.el;
    el.muBelow.value = e.muBelow ?? cfg.floor.muBelow;
    el.muAbove.value = e.muAbove ?? cfg.floor.muAbove;
    el.masses.value = (e.masses ?? cfg.boxes.map((b) => b.mass)).join(', ');
    el.drive.value = e.drive ?? (cfg.robot && cfg.robot.drive) ?? 'fetch';
    const banded = cfg.floor.muBelow !== cfg.floor.muAbove || lab.scene.task === 'friction';
    el.muAboveLabel.hidden = !banded;
    el.muBelowLabel.firstChild.textContent = banded ? 'mu below y = 0 ' : 'mu ';
  }

  /** The edits the inputs ask for (only those that differ from the task's own), and problems. */
  read() {
    const cfg = this.stage.lab.config();
    const el = this.el;
    const edits = {};
    const problems = [];
    const num = (input, name) => {
      const s = input.value.trim();
      if (s === '') return undefined;
      const v = Number(s);
      if (!Number.isFinite(v)) problems.push(`${name}: "${s}" is not a number`);
      return v;
    };
    const muB = num(el.muBelow, 'mu below');
    const muA = el.muAboveLabel.hidden ? muB : num(el.muAbove, 'mu above');
    if (muB !== undefined && muB !== cfg.floor.muBelow) edits.muBelow = muB;
    if (muA !== undefined && muA !== cfg.floor.muAbove) edits.muAbove = muA;
    const ms = el.masses.value.trim();
    if (ms) {
      const masses = ms.split(/[,\s]+/).filter(Boolean).map(Number);
      if (masses.join() !== cfg.boxes.map((b) => b.mass).join()) edits.masses = masses;
    }
    const drive = el.drive.value;
    if (drive !== ((cfg.robot && cfg.robot.drive) || 'fetch')) edits.drive = drive;
    problems.push(...checkEdits(edits, cfg.boxes.length, this.stage.facts));
    return { edits, problems };
  }

  apply() {
    const { stage } = this;
    stage.errors.clear('physics');
    const { edits, problems } = this.read();
    if (problems.length) {
      stage.errors.show('physics', `Not applied: ${problems.join('; ')}. The scene is unchanged.`);
      return;
    }
    const lab = stage.lab;
    const before = lab.scene.edits;
    lab.scene.edits = { ...edits };
    try {
      stage.rebuild();
    } catch (e) {
      lab.scene.edits = before;
      stage.rebuild();
      stage.errors.show('physics', `Not applied: ${e.message || e}. The scene is unchanged.`);
    }
  }
}
