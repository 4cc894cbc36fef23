// The keyboard: Space play/pause, "." step, "," back, R reset, and the arrow keys for a "you
// drive" pane (a press steps once; a key held while playing steers at the robot's clock).
import { KEYBOARD } from '../lab.js';

const ARROWS = { ArrowUp: 'forward', ArrowLeft: 'turn left', ArrowRight: 'turn right', ArrowDown: 'stop' };

export function setupKeys(stage, playback, els) {
  const { actions } = stage.facts;
  const action = (key) => actions.indexOf(ARROWS[key]);
  const driving = () => stage.lab.panes.some((p) => p.policyId === KEYBOARD);
  document.addEventListener('keydown', stage.errors.guard('keys', (ev) => {
    const t = ev.target;
    const typing = (t instanceof HTMLInputElement && t.type !== 'range' && t.type !== 'checkbox') || t instanceof HTMLTextAreaElement;
    if (typing || ev.ctrlKey || ev.metaKey || ev.altKey) return;
    if (ev.key in ARROWS && driving()) {
      if (t instanceof HTMLSelectElement) t.blur();
      ev.preventDefault();
      playback.drive(action(ev.key));
      return;
    }
    if (t instanceof HTMLSelectElement || (t instanceof HTMLButtonElement && ev.key === ' ')) return;
    if (ev.key === ' ') {
      ev.preventDefault();
      playback.toggle();
    } else if (ev.key === '.') {
      els.step.click();
    } else if (ev.key === ',') {
      els.back.click();
    } else if (ev.key === 'r' || ev.key === 'R') {
      els.reset.click();
    }
  }));
  document.addEventListener('keyup', (ev) => {
    if (ev.key in ARROWS) playback.release(action(ev.key));
  });
}
