// The keyboard: Space play/pause (wherever the focus is, but in a text field or a select), "."
// step, "," back, R reset, and the arrow keys for a "you drive" pane (a press steps once; a key
// held while playing steers at the robot's clock).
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
    if (t instanceof HTMLSelectElement) return;
    if (ev.key === ' ') {
      // Also with a button focused: Space is Play/Pause on this page (Enter presses a button).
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
    // A button is pressed by Space on its keyup: not here, where Space was Play/Pause.
    if (ev.key === ' ' && ev.target instanceof HTMLButtonElement) ev.preventDefault();
    if (ev.key in ARROWS) playback.release(action(ev.key));
  });
}
