// The lab's background work, in a module worker so that the page never freezes: training (a
// Trainer run one update at a time, with progress after each) and evaluation (greedy episodes of
// one or more policies). The page compiles the wasm module once and hands it over.
import { initSync, Trainer, Policy, evaluatePolicy } from '../pkg/pushwork.js';

let stop = false;
let ready = false;

function init(module) {
  if (!ready) {
    initSync({ module });
    ready = true;
  }
}

const message = (e) => String((e && e.message) || e);

function train(m) {
  let trainer;
  try {
    init(m.module);
    if (m.from) {
      const start = new Policy(m.from);
      try {
        trainer = Trainer.fineTune(start, m.recipe);
      } finally {
        start.free();
      }
    } else {
      trainer = new Trainer(m.recipe);
    }
  } catch (e) {
    self.postMessage({ type: 'error', job: m.job, message: message(e) });
    return;
  }
  stop = false;
  const started = performance.now();
  const tick = () => {
    try {
      const progress = trainer.run(1);
      const seconds = (performance.now() - started) / 1000;
      self.postMessage({ type: 'progress', job: m.job, progress, seconds });
      if (progress.done || stop) {
        const policy = trainer.policy();
        self.postMessage({ type: 'policy', job: m.job, json: policy.toJSON(), stopped: !progress.done, steps: progress.steps, seconds });
        policy.free();
        trainer.free();
        return;
      }
      setTimeout(tick, 0);
    } catch (e) {
      self.postMessage({ type: 'error', job: m.job, message: message(e) });
    }
  };
  setTimeout(tick, 0);
}

function evaluate(m) {
  try {
    init(m.module);
    const reports = m.policies.map(({ text, options }) => {
      const policy = new Policy(text);
      try {
        return evaluatePolicy(policy, options);
      } finally {
        policy.free();
      }
    });
    self.postMessage({ type: 'reports', job: m.job, reports });
  } catch (e) {
    self.postMessage({ type: 'error', job: m.job, message: message(e) });
  }
}

self.onmessage = (ev) => {
  const m = ev.data;
  if (m.type === 'stop') stop = true;
  else if (m.type === 'train') train(m);
  else if (m.type === 'evaluate') evaluate(m);
};
