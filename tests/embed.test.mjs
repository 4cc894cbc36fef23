// web/embed.html in headless Chromium: a shipped policy plays either task from the seed and
// configuration in the URL, drawn by the engine's Renderer, and the episode is the one the same
// policy plays under Node (same steps, success and digest). Needs pkg/ (./run.sh, ./test.sh or
// scripts/package.sh). Run: (cd tests && node --test embed.test.mjs)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { launchChromium, serve } from './browser.mjs';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const PORT = 8000 + Math.floor(Math.random() * 900) + 100;
const BASE = `http://127.0.0.1:${PORT}/web/embed.html`;
let server;
let browser;

const m = await import(path.join(ROOT, 'pkg', 'pushwork.js'));
m.initSync({ module: readFileSync(path.join(ROOT, 'pkg', 'pushwork_bg.wasm')) });

/** The episode a shipped policy plays under Node from `seed` (and `configuration`). */
function inNode(id, seed, configuration) {
  const policy = new m.Policy(readFileSync(path.join(ROOT, 'web', 'policies', `${id}.json`), 'utf8'));
  const env = m.Env.fromPolicy(policy);
  env.reset(seed, configuration);
  let s;
  do s = env.step(policy.act(env.observation())); while (!s.terminated && !s.truncated);
  const e = env.episode().summary;
  return { steps: String(e.steps), success: String(e.success), digest: env.digest() };
}

/** A shipped policy of a task that exists right now (the policies may be being regenerated). */
/** A shipped policy of the task that plays the task's own starts (not drawn scenes), so that a
 * configuration picks its start. */
function shipped(task) {
  const index = JSON.parse(readFileSync(path.join(ROOT, 'web', 'policies', 'index.json'), 'utf8'));
  const ids = (index.tasks[task]?.policies ?? []).map((p) => p.id);
  return ids.find((id) => {
    const file = path.join(ROOT, 'web', 'policies', `${id}.json`);
    return existsSync(file) && JSON.parse(readFileSync(file, 'utf8')).task_config.layout.kind !== 'drawn';
  });
}

before(async () => {
  server = await serve(ROOT, PORT);
  browser = await launchChromium();
});

after(async () => {
  if (browser) await browser.close();
  if (server) server.kill();
});

async function play(query) {
  const page = await browser.newPage({ viewport: { width: 800, height: 640 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('console', (msg) => msg.type() === 'error' && errors.push(msg.text()));
  await page.goto(`${BASE}?${query}`);
  await page.waitForFunction(() => document.body.dataset.done || document.body.dataset.error, null, { timeout: 90000 });
  const data = await page.evaluate(() => ({ ...document.body.dataset, status: document.getElementById('status').textContent }));
  // The Renderer drew the scene: the canvas is sized at the devicePixelRatio and not blank.
  const drawn = await page.evaluate(() => {
    const c = document.getElementById('scene');
    const px = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    const colours = new Set();
    for (let i = 0; i < px.length; i += 4 * 97) colours.add((px[i] << 16) | (px[i + 1] << 8) | px[i + 2]);
    return { w: c.width, h: c.height, cssW: c.clientWidth, colours: colours.size };
  });
  await page.close();
  return { data, drawn, errors };
}

test('the embed page lists at most about 20 lines of JS', () => {
  const html = readFileSync(path.join(ROOT, 'web', 'embed.html'), 'utf8');
  const js = html.slice(html.indexOf('<script type="module">') + 22, html.indexOf('</script>'));
  const lines = js.split('\n').filter((l) => l.trim() && !l.trim().startsWith('//'));
  assert.ok(lines.length <= 24, `${lines.length} lines of JS`);
  assert.match(js, /Env\.fromPolicy\(policy\)/);
  assert.match(js, /new Renderer\(/);
});

test('a friction policy plays from a seed in the URL, as it does under Node', async () => {
  const id = shipped('friction');
  assert.ok(id, 'a shipped friction policy');
  const { data, drawn, errors } = await play(`policy=${id}&seed=4&speed=200`);
  assert.deepEqual(errors, []);
  assert.equal(data.error, undefined);
  const node = inNode(id, 4);
  assert.deepEqual({ steps: data.steps, success: data.success, digest: data.digest }, node);
  assert.ok(drawn.w >= drawn.cssW && drawn.colours > 4, JSON.stringify(drawn));
  console.log(`${id} seed 4: ${data.status}`);
});

test('a mass policy plays any configuration from the URL', async () => {
  const id = shipped('mass');
  assert.ok(id, 'a shipped mass policy');
  for (const [seed, configuration] of [[3, 5], [0, 2]]) {
    const { data, errors } = await play(`policy=${id}&seed=${seed}&configuration=${configuration}&speed=200`);
    assert.deepEqual(errors, []);
    assert.deepEqual({ steps: data.steps, success: data.success, digest: data.digest }, inNode(id, seed, configuration));
    console.log(`${id} seed ${seed} configuration ${configuration}: ${data.status}`);
  }
});

test('bad query parameters give a message, not a broken page', async () => {
  for (const q of ['policy=no-such-policy', `policy=${shipped('friction')}&seed=-1`, `policy=${shipped('friction')}&configuration=9`]) {
    const { data } = await play(q);
    assert.ok(data.error && data.status.startsWith('cannot play'), `${q}: ${data.status}`);
  }
});

test('the Renderer refuses random values with Errors and keeps drawing (the part of the boundary Node cannot reach)', async () => {
  const page = await browser.newPage({ viewport: { width: 640, height: 480 } });
  await page.goto(`${BASE}?speed=0.0001`);
  await page.waitForFunction(() => document.getElementById('status').textContent.startsWith('step'), null, { timeout: 30000 });
  const result = await page.evaluate(async () => {
    const m = await import('../pkg/pushwork.js');
    await m.default();
    let a = 12345;
    const rand = () => ((a = (Math.imul(a, 1103515245) + 12345) >>> 0) / 4294967296);
    const pick = (xs) => xs[Math.floor(rand() * xs.length)];
    const env = new m.Env('mass');
    env.reset(1);
    const canvas = document.createElement('canvas');
    canvas.style.cssText = 'width: 300px; height: 200px';
    document.body.append(canvas);
    const r = new m.Renderer(canvas);
    const off = new m.Renderer(new OffscreenCanvas(200, 150));
    const values = () => [undefined, null, 0, -1, NaN, Infinity, 1e308, 2 ** 53, 'x', '', 1n, Symbol('s'), () => 1, [], [[]], [[1, 2]],
      [[[0, 0], [1, NaN]]], [[[0, 0], [1, 1]]], new Array(1001).fill([[0, 0]]), [new Array(2001).fill([0, 0])], {}, { paths: 'yes' },
      { title: 'x'.repeat(300) }, { accent: 'red' }, { view: { xMin: 0, xMax: 0, yMin: 0, yMax: 1 } }, { view: { xMin: -1, xMax: 1, yMin: -1, yMax: 1 } },
      { unknown: 1 }, new Proxy({}, { ownKeys() { throw new Error('trap'); } }), env, r, canvas, document.body, new Float32Array(4)];
    const bad = [];
    let threw = 0;
    for (let i = 0; i < 600; i++) {
      const target = pick([r, off]);
      const method = pick(['draw', 'setGhosts', 'worldAt', 'pick', 'fit', 'new']);
      const args = Array.from({ length: Math.floor(rand() * 4) }, () => pick(values()));
      if (method === 'draw' && rand() < 0.5) args[0] = env;
      if (method === 'pick' && rand() < 0.5) args[0] = env;
      try {
        if (method === 'new') new m.Renderer(...args).free();
        else target[method](...args);
      } catch (e) {
        threw++;
        if (!(e instanceof Error) || e instanceof WebAssembly.RuntimeError || !e.message) bad.push(`${method}: ${String(e)}`);
      }
      try {
        r.draw(env);
        off.draw(env);
      } catch (e) {
        bad.push(`after ${method}: ${e.message}`);
        break;
      }
    }
    return { bad, threw, digest: m.rolloutDigest('friction', 'pushing-running', 7, 3000) };
  });
  await page.close();
  assert.deepEqual(result.bad, []);
  assert.ok(result.threw > 100, `${result.threw} calls threw`);
  assert.equal(result.digest, 'f2665cf197d585b1');
});
