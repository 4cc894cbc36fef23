// The policies the panes play: the shipped ones (fetched per task from policies/, listed by
// policies/index.json), those trained in this tab, and imported files; each pane's select, and
// export and import of policy files.
import { KEYBOARD } from '../lab.js';

export class Policies {
  constructor(stage, views, els) {
    this.stage = stage;
    this.views = views;
    this.el = els; // { exportButton, importInput, status }
    this.loaded = new Set(); // tasks whose shipped policies are in the catalogue
    for (const v of views) {
      v.el.select.addEventListener('change', stage.errors.guard('policy', () => {
        const select = v.el.select;
        this.play(v.index, select.value);
        if (select.value === KEYBOARD) {
          // Arrow keys now drive: take the focus off the select, which would eat them.
          select.blur();
          v.el.canvas.focus();
        }
      }));
    }
    els.exportButton.addEventListener('click', stage.errors.guard('export', () => this.exportLeft()));
    els.importInput.addEventListener('change', stage.errors.guard('import', async (ev) => {
      const f = ev.target.files[0];
      ev.target.value = '';
      if (f) await this.importFile(f);
    }));
  }

  /** Fetches a task's shipped policies into the catalogue (once). A policy listed under several
   * tasks (a physics-aware one plays every scene of its distribution) is fetched once and listed
   * in each. */
  async load(task) {
    if (this.loaded.has(task)) return;
    const tasks = this.stage.index.tasks;
    for (const p of tasks[task].policies) {
      if (this.stage.catalogue.get(p.id)) continue;
      const res = await fetch(`policies/${p.file}`);
      if (!res.ok) throw new Error(`cannot load the shipped policy ${p.file} (HTTP ${res.status})`);
      const listed = Object.keys(tasks).filter((t) => tasks[t].policies.some((q) => q.id === p.id));
      this.stage.catalogue.add({ id: p.id, text: await res.text(), label: p.label, origin: 'shipped', description: p.description || '', tasks: listed });
    }
    this.loaded.add(task);
  }

  /** Lists the scene's task's policies in both panes' selects. */
  refresh() {
    for (const v of this.views) v.fillPolicies(this.stage.lab.scene.task);
  }

  /** Plays policy `id` (or the keyboard) in pane `i`, from a new start. */
  play(i, id) {
    const pane = this.stage.lab.panes[i];
    const before = pane.policyId;
    pane.policyId = id;
    try {
      this.stage.rebuild();
    } catch (e) {
      // Refused (a physics-aware policy in a scene it was not trained on): the pane keeps its
      // policy, and its select says so.
      pane.policyId = before;
      this.refresh();
      throw e;
    }
    this.refresh();
    this.stage.errors.clear('policy');
  }

  exportLeft() {
    const entry = this.stage.lab.entryOf(this.stage.lab.panes[0]);
    if (!entry) {
      this.stage.errors.show('export', 'The left pane is driven by you: choose a policy there to export it.');
      return;
    }
    this.stage.errors.clear('export');
    const blob = new Blob([entry.text], { type: 'application/json' });
    const a = document.createElement('a');
    a.href = URL.createObjectURL(blob);
    a.download = `${entry.task}-${entry.id}.json`;
    document.body.appendChild(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 1000);
  }

  async importFile(file) {
    const { stage } = this;
    stage.errors.clear('import');
    const limit = stage.facts.maxPolicyBytes;
    if (file.size > limit) {
      stage.errors.show('import', `Cannot import ${file.name}: ${file.size} bytes, above the ${limit / 2 ** 20} MiB a policy may be.`);
      return;
    }
    let entry;
    const text = await file.text();
    try {
      entry = stage.catalogue.add({ id: stage.catalogue.nextId('imported'), text, label: `imported: ${file.name}`, origin: 'imported' });
    } catch (e) {
      const detail = String((e && e.message) || e);
      stage.errors.show('import', `Cannot import ${file.name}: ${importProblem(text, detail)}`, detail);
      return;
    }
    if (entry.task !== stage.lab.scene.task) {
      this.el.status.textContent = `Imported ${file.name}: a ${entry.task} policy, listed in that scene.`;
      return;
    }
    this.play(0, entry.id);
    this.el.status.textContent = `Imported ${file.name}: it plays on the left.`;
  }
}

/** What is wrong with a policy file the engine refused, in words; the engine's own message goes
 * below it as the detail. */
export function importProblem(text, detail) {
  let json;
  try {
    json = JSON.parse(text);
  } catch {
    return 'it is not JSON, so it is no policy file (a policy file is the JSON that "Export" or pushwork train writes).';
  }
  if (!json || typeof json !== 'object' || json.format !== 'pushwork-policy') {
    return 'it is JSON, but not a pushwork policy file.';
  }
  if (/trained for the task/.test(detail)) return detail;
  if (/version/.test(detail)) return 'it is a policy file of another version of pushwork; train it again with this one.';
  return 'it is a pushwork policy file, but a damaged or incomplete one.';
}
