// The page's error banner. Each part reports under its own name (the seed, the physics edits, an
// import, an evaluation, ...), and clears its message when its next value is good, so that a
// banner never outlives its cause. A message may carry a technical detail, shown below it.
import { escape } from './dom.js';

export class Errors {
  constructor(box) {
    this.box = box;
    this.messages = new Map(); // source -> { text, detail }
    this.log = []; // every message shown, for the tests
  }

  show(source, error, detail = '') {
    const text = String((error && error.message) || error);
    this.log.push(text);
    this.messages.set(source, { text, detail: String(detail || '') });
    this.render();
    // A message above the fold of a long page (the physics panel is far below it) is brought
    // into view, so that a refused change never looks like one that did nothing.
    const r = this.box.getBoundingClientRect();
    if (r.bottom < 0 || r.top > window.innerHeight) this.box.scrollIntoView({ block: 'nearest' });
  }

  clear(source) {
    if (this.messages.delete(source)) this.render();
  }

  clearAll() {
    this.messages.clear();
    this.render();
  }

  render() {
    const box = this.box;
    box.innerHTML = [...this.messages.values()]
      .map(({ text, detail }) => `<p>${escape(text)}</p>${detail ? `<details><summary>Details</summary><pre>${escape(detail)}</pre></details>` : ''}`)
      .join('');
    box.hidden = this.messages.size === 0;
  }

  /** Wraps a handler: an exception (thrown or rejected) becomes a message under `source`,
   * never a dead page. */
  guard(source, fn) {
    return (...args) => {
      try {
        const r = fn(...args);
        if (r && typeof r.catch === 'function') r.catch((e) => this.show(source, e));
      } catch (e) {
        this.show(source, e);
      }
    };
  }
}
