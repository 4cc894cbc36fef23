// The lab's background work, in a module worker so that the page never freezes: training (a
// Trainer run one update at a time, with progress after each) and evaluation (greedy episodes of
// one or more policies). The page compiles the wasm module once and hands it over.
//
// A training with `workers` > 1 spreads each update over that many workers: this one (the
// coordinator) and helpers it starts, each a replica of the training in its own module. Each
// rolls out its own envs and computes the gradients of its own chunks of every minibatch; the
// coordinator sums them in chunk order (crate/src/rl/ppo/spread.rs), so the policy is the same,
// byte for byte, whatever the number of workers.
import { initSync, Trainer, Policy, evaluatePolicy } from '../pkg/pushwork.js';

let stop = false;
let ready = false;
let replica = null;

function init(module) {
  if (!ready) {
    initSync({ module });
    ready = true;
  }
}

const message = (e) => String((e && e.message) || e);

/** The trainer a job describes: a fresh one, a fine-tuning of `from`, or a saved training. */
function makeTrainer(m) {
  init(m.module);
  if (m.saved) return Trainer.resume(m.saved);
  if (!m.from) return new Trainer(m.recipe);
  const start = new Policy(m.from);
  try {
    return Trainer.fineTune(start, m.recipe);
  } finally {
    start.free();
  }
}

/** `n` contiguous ranges covering 0..len, as even as can be (none empty). */
export function split(len, n) {
  const out = [];
  for (let k = 0; k < n; k++) {
    const r = [Math.floor((k * len) / n), Math.floor(((k + 1) * len) / n)];
    if (r[1] > r[0]) out.push(r);
  }
  return out;
}

function train(m) {
  let trainer;
  try {
    trainer = makeTrainer(m);
  } catch (e) {
    self.postMessage({ type: 'error', job: m.job, message: message(e) });
    return;
  }
  stop = false;
  const started = performance.now();
  const workers = Math.max(1, Math.min(m.workers || 1, trainer.envCount()));
  const finish = (progress) => {
    const seconds = (performance.now() - started) / 1000;
    const policy = trainer.policy();
    self.postMessage({ type: 'policy', job: m.job, json: policy.toJSON(), stopped: !progress.done, steps: progress.steps, seconds, workers });
    policy.free();
    trainer.free();
  };
  const report = (progress) => {
    const seconds = (performance.now() - started) / 1000;
    self.postMessage({ type: 'progress', job: m.job, progress, seconds, workers });
    return progress.done || stop;
  };
  const fail = (e) => self.postMessage({ type: 'error', job: m.job, message: message(e) });
  if (workers > 1) {
    spread(m, trainer, workers, report).then(finish, fail);
    return;
  }
  const tick = () => {
    try {
      const progress = trainer.run(1);
      if (report(progress)) {
        finish(progress);
        return;
      }
      setTimeout(tick, 0);
    } catch (e) {
      fail(e);
    }
  };
  setTimeout(tick, 0);
}

/** Helpers that answer requests in order: `ask(k, msg)` resolves with helper k's answer. */
function startHelpers(m, count) {
  const helpers = [];
  for (let k = 0; k < count; k++) {
    const w = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
    const waiting = [];
    w.onmessage = (ev) => {
      const p = waiting.shift();
      if (!p) return;
      if (ev.data.type === 'error') p.reject(new Error(`worker ${k + 2}: ${ev.data.message}`));
      else p.resolve(ev.data.bytes);
    };
    w.onerror = (ev) => {
      for (const p of waiting.splice(0)) p.reject(new Error(`worker ${k + 2} failed: ${ev.message || 'it stopped'}`));
    };
    helpers.push({ w, waiting });
  }
  const ask = (k, msg) => new Promise((resolve, reject) => {
    helpers[k].waiting.push({ resolve, reject });
    helpers[k].w.postMessage(msg);
  });
  const init = { type: 'replica', module: m.module, recipe: m.recipe, from: m.from, saved: m.saved };
  return { ask, ready: Promise.all(helpers.map((_, k) => ask(k, init))), close: () => helpers.forEach((h) => h.w.terminate()) };
}

/** The training, each update spread over the coordinator and `n - 1` helpers. */
async function spread(m, trainer, n, report) {
  const { ask, ready, close } = startHelpers(m, n - 1);
  try {
    await ready;
    const envs = split(trainer.envCount(), n);
    for (;;) {
      const order = trainer.beginRollout();
      const shards = envs.slice(1).map(([first, end], k) => ask(k, { type: 'rollout', order, first, end }));
      trainer.rollOut(envs[0][0], envs[0][1]);
      for (const bytes of await Promise.all(shards)) trainer.importRollouts(bytes);
      trainer.endRollout();
      const batch = trainer.batch();
      const set = envs.slice(1).map((_, k) => ask(k, { type: 'batch', batch }));
      trainer.beginLearning();
      await Promise.all(set);
      for (let job = trainer.nextMinibatch(); job; job = trainer.nextMinibatch()) {
        const chunks = split(trainer.chunkCount(), n);
        const theirs = chunks.slice(1).map(([first, end], k) => ask(k, { type: 'gradients', job, first, end }));
        const own = trainer.gradients(chunks[0][0], chunks[0][1]);
        trainer.applyGradients([own, ...(await Promise.all(theirs))]);
      }
      const progress = trainer.endUpdate();
      if (report(progress)) return progress;
      // Let a stop message in between updates.
      await new Promise((r) => setTimeout(r, 0));
    }
  } finally {
    close();
  }
}

/** A helper's side of a spread training: one answer per request, in order. */
function serve(m) {
  const answer = (bytes) => self.postMessage({ type: 'answer', bytes }, bytes ? [bytes.buffer] : []);
  try {
    if (m.type === 'replica') {
      if (replica) replica.free();
      replica = makeTrainer(m);
      answer(null);
    } else if (m.type === 'rollout') {
      replica.followRollout(m.order);
      replica.rollOut(m.first, m.end);
      answer(replica.rollouts(m.first, m.end));
    } else if (m.type === 'batch') {
      replica.setBatch(m.batch);
      answer(null);
    } else if (m.type === 'gradients') {
      replica.followMinibatch(m.job);
      answer(replica.gradients(m.first, m.end));
    }
  } catch (e) {
    self.postMessage({ type: 'error', message: message(e) });
  }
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
  else if (['replica', 'rollout', 'batch', 'gradients'].includes(m.type)) serve(m);
};
