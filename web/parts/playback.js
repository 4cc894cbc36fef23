// Time: Play and Pause at the robot's clock (10 steps per second is real time) and faster,
// Step, Back, Reset and the timeline. Both panes move together: past the recorded history the
// lab steps anew, within it the recorded episode is replayed exactly. A held driving key steers a
// "you drive" pane while playing.
import { KEYBOARD } from '../lab.js';

export class Playback {
  constructor(stage, els) {
    this.stage = stage;
    this.el = els; // { play, back, step, reset, timeline, timelineValue, speed }
    this.playing = false;
    this.due = 0; // steps owed to real-time playback
    this.lastTime = 0;
    this.held = null; // the held driving key's action while playing
    const guard = (fn) => stage.errors.guard('playback', fn);
    els.play.addEventListener('click', guard(() => this.toggle()));
    els.step.addEventListener('click', guard(() => this.stepOnce()));
    els.back.addEventListener('click', guard(() => this.back()));
    els.reset.addEventListener('click', guard(() => {
      stage.errors.clearAll();
      stage.rebuild();
    }));
    els.timeline.addEventListener('input', guard(() => this.seek(Number(els.timeline.value))));
    stage.on('rebuilt', () => this.pause());
    stage.on('render', () => this.renderTimeline());
  }

  get finished() {
    const lab = this.stage.lab;
    return lab.over && lab.t >= lab.recorded;
  }

  /** One step forward: replayed within the recorded history (unless someone drives), new past
   * it; `keyAction` for a "you drive" pane. Returns false at the end of the episode. */
  advance(keyAction) {
    const lab = this.stage.lab;
    if (this.finished) return false;
    if (lab.t < lab.recorded && !lab.panes.some((p) => p.policyId === KEYBOARD)) lab.seek(lab.t + 1);
    else lab.step(keyAction);
    return true;
  }

  pause() {
    this.playing = false;
    this.due = 0;
    this.updateButton();
  }

  toggle() {
    if (!this.playing && this.finished) this.stage.lab.seek(0);
    this.playing = !this.playing;
    this.due = 0;
    this.updateButton();
    this.stage.render();
  }

  stepOnce() {
    this.pause();
    this.advance();
    this.stage.render();
  }

  back() {
    this.pause();
    this.stage.lab.stepBack();
    this.stage.render();
  }

  seek(k) {
    this.pause();
    this.stage.lab.seek(k);
    this.stage.render();
  }

  /** A driving action: held while playing, one step when paused. */
  drive(action) {
    if (this.playing) {
      this.held = action;
      return;
    }
    this.advance(action);
    this.stage.render();
  }

  release(action) {
    if (action === this.held) this.held = null;
  }

  updateButton() {
    this.el.play.innerHTML = this.playing ? '&#10074;&#10074; Pause' : '&#9654; Play';
    this.el.play.setAttribute('aria-pressed', String(this.playing));
  }

  renderTimeline() {
    const lab = this.stage.lab;
    const tl = this.el.timeline;
    tl.max = String(lab.recorded);
    tl.value = String(lab.t);
    this.el.timelineValue.textContent = `${lab.t} / ${lab.recorded}`;
    this.el.back.disabled = lab.t === 0;
  }

  /** The animation loop: steps owed to the clock since the last frame, at most 400 a frame. */
  start() {
    const frame = (now) => {
      try {
        if (this.playing) {
          const rate = Number(this.el.speed.value);
          this.due += Math.min(0.25, (now - this.lastTime) / 1000) * rate;
          const n = Math.min(Math.floor(this.due), 400);
          this.due -= Math.floor(this.due);
          let moved = false;
          for (let k = 0; k < n; k++) {
            if (!this.advance(this.held ?? undefined)) break;
            moved = true;
          }
          if (this.finished) this.pause();
          if (moved || !this.playing) this.stage.render();
        }
      } catch (e) {
        this.pause();
        this.stage.errors.show('playback', e);
      }
      this.lastTime = now;
      requestAnimationFrame(frame);
    };
    requestAnimationFrame((t) => {
      this.lastTime = t;
      frame(t);
    });
  }
}
