// Direct manipulation on a pane's canvas: drag the robot, a box or the goal (mouse or finger) to
// set a new start for both panes, and turn the robot with the mouse wheel. What is picked is what
// is drawn; the start is set at step 0. A press on empty floor does nothing.

function canvasPoint(canvas, ev) {
  const r = canvas.getBoundingClientRect();
  return [ev.clientX - r.left, ev.clientY - r.top];
}

export class Dragging {
  constructor(stage, playback, views) {
    this.stage = stage;
    this.playback = playback;
    this.active = null; // { view, hit, moved, offset, refused }
    this.turnTimer = null;
    for (const v of views) this.attach(v);
  }

  attach(view) {
    const { stage } = this;
    const canvas = view.el.canvas;
    const guard = (fn) => stage.errors.guard('drag', fn);
    canvas.addEventListener('pointerdown', guard((ev) => {
      const [x, y] = canvasPoint(canvas, ev);
      const hit = view.renderer.pick(view.pane.env, x, y);
      if (!hit) return;
      this.playback.pause();
      const [wx, wy] = view.renderer.worldAt(x, y);
      this.active = { view, hit, moved: false, offset: [hit.x - wx, hit.y - wy], refused: null };
      canvas.setPointerCapture(ev.pointerId);
      canvas.style.cursor = 'grabbing';
    }));
    canvas.addEventListener('pointermove', guard((ev) => {
      const d = this.active;
      if (!d || d.view !== view) return;
      const [x, y] = canvasPoint(canvas, ev);
      const [wx, wy] = view.renderer.worldAt(x, y);
      d.refused = stage.lab.drag(d.hit.kind, d.hit.index, wx + d.offset[0], wy + d.offset[1]);
      if (!d.refused) {
        d.moved = true;
        stage.render();
      }
    }));
    const end = guard(() => {
      const d = this.active;
      if (!d) return;
      this.active = null;
      canvas.style.cursor = '';
      if (d.refused) stage.errors.show('drag', `Not moved there: ${d.refused}.`);
      else stage.errors.clear('drag');
      if (d.moved) stage.rebuilt();
    });
    canvas.addEventListener('pointerup', end);
    canvas.addEventListener('pointercancel', end);
    canvas.addEventListener('wheel', guard((ev) => {
      const [x, y] = canvasPoint(canvas, ev);
      const hit = view.renderer.pick(view.pane.env, x, y);
      if (!hit || hit.kind !== 'robot') return;
      ev.preventDefault();
      this.playback.pause();
      const refused = stage.lab.turnRobot(ev.deltaY > 0 ? -0.15 : 0.15);
      if (refused) stage.errors.show('drag', `Not turned: ${refused}.`);
      else stage.errors.clear('drag');
      stage.emit('start');
      stage.render();
      // One new start per gesture, not per wheel notch: the fan is sampled when the wheel rests.
      clearTimeout(this.turnTimer);
      this.turnTimer = setTimeout(guard(() => stage.rebuilt()), 250);
    }), { passive: false });
  }
}
