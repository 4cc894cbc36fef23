// The scene: the task select and its note, the seed, the configuration (scenes with several),
// "Undo dragging", and the scene in the URL (written after every change, read from a shared
// link, with a message naming each parameter a link could not use).
import { KEYBOARD, MAX_SEED, TASK_LABELS, checkEdits, configurationCount, defaultScene, taskOrder } from '../lab.js';
import { fromHash, toHash } from '../url.js';

export class SceneControls {
  constructor(stage, policies, views, els) {
    this.stage = stage;
    this.policies = policies;
    this.views = views;
    this.el = els; // { task, note, seed, configLabel, configuration, clearDrag, copyLink, linkStatus }
    for (const t of taskOrder(stage.facts)) if (stage.index.tasks[t]) els.task.add(new Option(TASK_LABELS[t] || t, t));
    const guard = (source, fn) => stage.errors.guard(source, fn);
    els.task.addEventListener('change', guard('task', () => this.setTask(els.task.value)));
    const toggle = () => {
      els.note.classList.toggle('open');
      els.note.style.minHeight = '';
      this.noteCut();
    };
    els.note.addEventListener('click', toggle);
    els.noteMore.addEventListener('click', toggle);
    window.addEventListener('resize', () => this.showNote(true));
    els.seed.addEventListener('change', guard('seed', () => this.setSeed(els.seed.value)));
    els.configuration.addEventListener('change', guard('scene', () => {
      stage.lab.scene.configuration = Number(els.configuration.value);
      stage.rebuild();
    }));
    els.clearDrag.addEventListener('click', guard('scene', () => {
      stage.errors.clear('drag');
      stage.lab.scene.placement = null;
      stage.lab.scene.goal = null;
      stage.rebuild();
    }));
    els.copyLink.addEventListener('click', guard('link', async () => {
      this.writeUrl();
      try {
        await navigator.clipboard.writeText(location.href);
        els.linkStatus.textContent = 'Link copied.';
      } catch {
        els.linkStatus.textContent = `Link: ${location.href}`;
      }
    }));
    window.addEventListener('hashchange', guard('link', () => this.applyHash(location.hash)));
    stage.on('rebuilt', () => {
      this.writeUrl();
      this.sync();
      this.showNote();
    });
    stage.on('start', () => this.writeUrl());
  }

  writeUrl() {
    const lab = this.stage.lab;
    const budgets = lab.panes.map((p) => (lab.entryOf(p)?.aware ? p.budget : null));
    history.replaceState(null, '', `#${toHash(lab.scene, lab.panes.map((p) => p.policyId), budgets)}`);
  }

  /** The inputs show the scene. */
  sync() {
    const { lab } = this.stage;
    const cfg = lab.config();
    const el = this.el;
    const n = configurationCount(cfg);
    el.configLabel.hidden = n <= 1 && !lab.scene.placement;
    const sel = el.configuration;
    if (sel.options.length !== n) {
      sel.innerHTML = '';
      for (let i = 0; i < n; i++) sel.add(new Option(String(i), String(i)));
    }
    sel.value = String(Math.min(lab.scene.configuration, n - 1));
    sel.disabled = !!lab.scene.placement;
    el.clearDrag.hidden = !(lab.scene.placement || lab.scene.goal);
    el.seed.value = lab.scene.seed;
  }

  /** The task's note. Its numbers are measured on the task's default scene and pair: once the
   * scene is changed (physics edits, a dragged start, a moved goal) or a pane plays another
   * policy or budget than the default's, the note says so. It keeps the height of its longer
   * form either way, so that the panes below never jump. */
  showNote(force = false) {
    const { scene, panes } = this.stage.lab;
    const note = this.el.note;
    const spec = this.stage.index.tasks[scene.task];
    const text = spec.note || '';
    const otherPair = panes.some((p, i) => p.policyId !== spec.default[i] || p.budget !== ((spec.budgets && spec.budgets[i]) || 'none'));
    const changed = Object.keys(scene.edits).length > 0 || scene.placement || scene.goal || otherPair;
    const prefix = text ? 'About the default scene and policies (you changed them): ' : '';
    const shown = changed ? prefix + text : text;
    if (!force && note.textContent === shown && note.dataset.task === scene.task) return;
    note.style.minHeight = '';
    note.textContent = prefix + text;
    const h = note.offsetHeight;
    note.textContent = shown;
    note.style.minHeight = `${h}px`;
    note.dataset.task = scene.task;
    note.classList.remove('open');
    this.noteCut();
  }

  /** Where the note is cut to a few lines (phone widths), a button says so and opens it. */
  noteCut() {
    const { note, noteMore } = this.el;
    const open = note.classList.contains('open');
    noteMore.hidden = !open && note.scrollHeight <= note.clientHeight + 1;
    noteMore.textContent = open ? 'Show less of the note' : 'Read the whole note';
    noteMore.setAttribute('aria-expanded', String(open));
  }

  setSeed(text) {
    const { stage } = this;
    const v = Number(text);
    if (!Number.isInteger(v) || v < 0 || v > MAX_SEED) {
      stage.errors.show('seed', `The seed must be a whole number from 0 to ${MAX_SEED}.`);
      this.el.seed.value = stage.lab.scene.seed;
      return;
    }
    stage.errors.clear('seed');
    stage.lab.scene.seed = v;
    stage.rebuild();
  }

  /** Switches the task: its default scene (keeping the seed), each pane's policy there (the one it
   * played there before, else the task's default) and budget (the link's, else the task's default
   * for that pane), and the note. */
  async setTask(task, policies, budgets = [null, null]) {
    const { lab, index } = this.stage;
    await this.policies.load(task);
    const spec = index.tasks[task];
    const prev = lab.scene;
    for (const v of this.views) v.choice[prev.task] = v.pane.policyId;
    lab.scene = { ...defaultScene(task), seed: prev.seed };
    this.stage.errors.clear('drag');
    this.views.forEach((v, i) => {
      const wanted = policies ? policies[i] : undefined;
      v.pane.policyId = wanted !== undefined && (wanted === KEYBOARD || this.stage.catalogue.get(wanted)?.tasks.includes(task))
        ? wanted
        : v.policyFor(task, spec.default[i]);
      v.pane.budget = budgets[i] || (spec.budgets && spec.budgets[i]) || 'none';
    });
    this.el.task.value = task;
    this.policies.refresh();
    this.stage.rebuild();
  }

  /** Applies a shared link; what it could not use is named in one message. A hash that names a
   * part of the page (the explainer's link, `#explainer`) is a place, not a scene: that part
   * opens and the lab keeps what is on screen (the scene, the policies and their budgets). */
  async applyHash(hash) {
    const { stage } = this;
    const place = partOfPage(hash);
    if (place) {
      if (place instanceof HTMLDetailsElement) place.open = true;
      if (this.applied) {
        this.writeUrl();
        place.scrollIntoView();
        return;
      }
      hash = '';
    }
    this.applied = true;
    const { scene, policies, budgets, problems } = fromHash(hash, stage.facts);
    const task = scene.task || stage.lab.scene.task;
    await this.setTask(task, policies.map((p, i) => p || stage.index.tasks[task].default[i]), budgets);
    const missing = policies.filter((p) => p && p !== KEYBOARD && !stage.catalogue.get(p));
    if (missing.length) problems.push(`policies ${missing.join(', ')}: not in this lab (trained or imported policies live only in the tab that made them); showing the defaults`);
    const lab = stage.lab;
    const before = structuredClone(lab.scene);
    Object.assign(lab.scene, { ...scene, task, edits: { ...scene.edits } });
    const editProblems = checkEdits(lab.scene.edits, lab.config().boxes.length, stage.facts);
    if (editProblems.length) {
      problems.push(...editProblems);
      lab.scene.edits = {};
    }
    try {
      stage.rebuild();
    } catch (e) {
      problems.push(`the scene in the link cannot be built (${e.message || e}); showing the task's own`);
      lab.scene = before;
      stage.rebuild();
    }
    if (problems.length) stage.errors.show('link', `Parts of the link were not used: ${problems.join('; ')}.`);
    else stage.errors.clear('link');
    if (place) place.scrollIntoView();
  }
}

/** The part of the page (a `<details>` or a `<section>` with that id) that `hash` names, or null. */
function partOfPage(hash) {
  if (!/^#[A-Za-z][\w-]*$/.test(hash)) return null;
  const el = document.getElementById(hash.slice(1));
  return el && el.matches('details, section') ? el : null;
}
