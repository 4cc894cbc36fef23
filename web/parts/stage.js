// What the parts of the page share, passed to each explicitly: the engine (`wasm`, the compiled
// `module` for workers, `facts` from its constants), the model (`lab`, `catalogue`), the shipped
// policies' `index`, the error banner, and three events:
//   'rebuilt'  a new start: the scene, a pane's policy or the start changed (the episode is at
//              step 0; playback stops, the fan is sampled again, the URL and the inputs follow);
//   'start'    the start was changed in place (the URL follows);
//   'render'   the shown step changed: draw it.
// A part that changes the scene calls `rebuild()`; one that moves in time calls `render()`.

export class Stage {
  constructor({ wasm, module, facts, lab, catalogue, index, errors }) {
    Object.assign(this, { wasm, module, facts, lab, catalogue, index, errors });
    this.listeners = { rebuilt: [], start: [], render: [] };
  }

  on(event, fn) {
    this.listeners[event].push(fn);
  }

  emit(event) {
    for (const fn of this.listeners[event]) fn();
  }

  /** Rebuilds both panes from the scene; on failure the lab stays as it was, and this throws. */
  rebuild() {
    this.lab.rebuild();
    this.emit('rebuilt');
    this.render();
  }

  /** After the start was changed in place (`lab.drag`, `lab.turnRobot` rebuild the lab themselves). */
  rebuilt() {
    this.emit('rebuilt');
    this.render();
  }

  render() {
    this.emit('render');
  }
}
