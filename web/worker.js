// Training in a module worker, so that the page never freezes. The page compiles the wasm module
// once and hands it over; initSync instantiates it here.
import { initSync, Trainer } from '../pkg/pushwork.js';

let stop = false;

self.onmessage = (ev) => {
  const m = ev.data;
  if (m.type === 'stop') {
    stop = true;
    return;
  }
  if (m.type !== 'start') return;
  let trainer;
  try {
    initSync({ module: m.module });
    trainer = new Trainer(m.options);
  } catch (e) {
    self.postMessage({ type: 'error', message: String(e.message || e) });
    return;
  }
  const started = performance.now();
  const tick = () => {
    try {
      const progress = trainer.run(1);
      const secs = (performance.now() - started) / 1000;
      self.postMessage({ type: 'progress', progress, stepsPerSecond: progress.steps / secs });
      if (progress.done || stop) {
        self.postMessage({ type: 'policy', json: trainer.policy().toJSON() });
        return;
      }
      setTimeout(tick, 0);
    } catch (e) {
      self.postMessage({ type: 'error', message: String(e.message || e) });
    }
  };
  setTimeout(tick, 0);
};
