// Removes from the wasm module the code of rapier features the world never creates: soft bodies,
// multibody and impulse joints, and the shapes other than cuboids and balls (voxels, height
// fields, polylines, triangle meshes, capsules, convex polygons, half-spaces and the composite
// shapes' dispatch). After wasm-opt, the joints and shapes took 147 kB beyond what the soft bodies,
// multibodies and voxels took (421 kB), measured in docs/benchmarks.md.
//
//   node scripts/wasm-snip.mjs IN.wasm OUT.wasm     (IN: wasm-pack's output, with its name section)
//
// rapier2d 0.36 has no cargo feature that leaves them out, and `PhysicsPipeline::step` reaches
// them (it walks the soft-body set, the multibody and impulse-joint sets and parry's shape
// dispatch every step), so no linker or wasm-opt pass can tell that they never run.
// crate/src/sim/world.rs, where every call into rapier lives, creates cuboid and ball colliders
// and no joint, soft body or other shape, so the code that works on them never runs; the code that
// only walks their (empty) sets does.
//
// So: (1) the candidates are the functions whose names belong to those features; (2) a copy of the
// module is instrumented (a call at the entry of every function) and run through a workload of
// every task, drive, floor, layout, obstacles, eight boxes, training, evaluation and the shipped
// policies (`coverageWorkload` below), which also checks the golden digests; (3) every candidate
// that ran is kept, the others get the body `unreachable`, and the wasm-opt that follows
// (scripts/wasm-opt.sh) drops them with everything only they called. The tests of the optimised
// module (tests/*.test.mjs, the package build's digests) run on the result. Code that can run in
// a scene of cuboids and balls however rarely (continuous collision, shape casts, GJK) is never a
// candidate, whether or not the workload reached it.
import { readFileSync, readdirSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const binaryen = (await import(pathToFileURL(path.join(ROOT, 'tests/node_modules/binaryen/index.js')))).default;

/** A function of the features the world never creates: a rapier2d or parry2d item of soft bodies,
 * joints, or shapes other than cuboids and balls (its name, generic arguments included, says so). */
export const isFeature = (name) => /rapier2d|parry2d/.test(name) && /soft|Soft|multibody|Multibody|voxel|Voxel|[Jj]oint|HeightField|heightfield|Polyline|polyline|TriMesh|trimesh|Capsule|capsule|ConvexPolygon|convex_polygon|HalfSpace|halfspace|composite_shape|CompositeShape/.test(name);

const GOLDEN = { friction: 'f2665cf197d585b1', mass: '19a96dd3aa1690bd' };
const FEATURE_FLAGS = (F) => F.SIMD128 | F.BulkMemory | F.SignExt | F.NontrappingFPToInt | F.MutableGlobals | F.Multivalue | F.ReferenceTypes;

function read(bytes) {
  const m = binaryen.readBinary(bytes);
  m.setFeatures(FEATURE_FLAGS(binaryen.Features));
  return m;
}

/** Every defined function of a module: [binaryen function ref, info]. */
function definedFunctions(m) {
  const out = [];
  for (let i = 0; i < m.getNumFunctions(); i++) {
    const f = m.getFunctionByIndex(i);
    const info = binaryen.getFunctionInfo(f);
    if (info.module === '') out.push([f, info]);
  }
  return out;
}

/** The module with a call to the import `cov.hit(k)` at the entry of its k-th defined function. */
function instrument(bytes) {
  const m = read(bytes);
  m.addFunctionImport('__snip_hit', 'cov', 'hit', binaryen.createType([binaryen.i32]), binaryen.none);
  definedFunctions(m).forEach(([f, info], k) => {
    const hit = m.call('__snip_hit', [m.i32.const(k)], binaryen.none);
    binaryen.Function.setBody(f, m.block(null, [hit, info.body], info.results));
  });
  const out = m.emitBinary();
  m.dispose();
  return out;
}

/** Runs the workload on the instrumented module (with pkg/'s JS glue); returns the hit indices. */
async function coverage(instrumented, glue) {
  const hits = new Set();
  const Instance = WebAssembly.Instance;
  function Covered(module, imports) {
    return new Instance(module, { ...imports, cov: { hit: (k) => hits.add(k) } });
  }
  Covered.prototype = Instance.prototype;
  WebAssembly.Instance = Covered;
  try {
    const m = await import(`${pathToFileURL(glue)}?snip-coverage`);
    m.initSync({ module: instrumented });
    coverageWorkload(m);
  } finally {
    WebAssembly.Instance = Instance;
  }
  return hits;
}

/** What the world is put through while the module is instrumented. */
function coverageWorkload(m) {
  for (const [task, want] of Object.entries(GOLDEN)) {
    const got = m.rolloutDigest(task, 'pushing-running', 7, 3000);
    if (got !== want) throw new Error(`wasm-snip: the instrumented module gives digest ${got} for ${task}, not ${want}`);
  }
  for (const task of ['friction', 'mass', 'mass-near']) m.benchEnv(task, 2000, 3);
  let seed = 1;
  const drive = (env, steps) => {
    env.reset(seed++);
    for (let i = 0; i < steps; i++) {
      const s = env.step(i % env.actionCount());
      if (s.terminated || s.truncated) env.reset(seed++);
    }
    env.episode();
    env.frame();
  };
  for (const task of ['friction', 'mass', 'mass-near']) {
    for (const options of [{}, { drive: 'servo' }, { observation: 'robot', startNoise: 0.05 }, { muBelow: 0.05, muAbove: 1.2 }, { cost: 'exact-running' }]) {
      const env = new m.Env(task, options);
      drive(env, 400);
      env.free();
    }
  }
  // A crowded scene: eight boxes, furniture, boxes that start touching each other and a wall.
  const base = new m.Env('mass').config();
  const boxes = [];
  for (let k = 0; k < 8; k++) boxes.push({ mass: 5 + 10 * k, sizeX: 0.4, sizeY: 0.3 + 0.05 * k, start: { x: -2.5 + 0.7 * k, y: k % 2 ? 1.2 : -1.2, angle: 0.3 * k } });
  boxes[1].start = { x: -1.9, y: -1.2, angle: 0 };
  boxes[7].start = { x: 3.0, y: 1.2, angle: 0 };
  const config = { ...base, boxes, obstacles: [{ pose: { x: 0, y: 2.0, angle: 0.4 }, sizeX: 1.0, sizeY: 0.5 }, { pose: { x: 1.5, y: -2.2, angle: 0 }, sizeX: 0.8, sizeY: 0.8 }], layout: { kind: 'fixed' } };
  for (const d of ['fetch', 'servo']) {
    const env = new m.Env('mass', { config, drive: d });
    drive(env, 800);
    env.place({ robot: { x: -0.5, y: 0, angle: 0 }, boxes: boxes.map((b, k) => ({ x: b.start.x, y: -b.start.y, angle: -b.start.angle + 0.1 * k })) });
    for (let i = 0; i < 200 && !env.isOver(); i++) env.step(0);
    env.free();
  }
  for (const task of ['friction', 'mass']) {
    const trainer = new m.Trainer({ task, cost: 'pushing-running', steps: 1e6, ppo: { numEnvs: 4, numSteps: 128 } });
    trainer.run(2);
    const again = m.Trainer.resume(trainer.save());
    again.run(1);
    const policy = trainer.policy();
    m.evaluatePolicy(policy, { episodes: 3 });
  }
  const dir = path.join(ROOT, 'web/policies');
  for (const f of readdirSync(dir).filter((f) => f.endsWith('.json') && f !== 'index.json')) {
    let policy;
    try {
      policy = new m.Policy(readFileSync(path.join(dir, f), 'utf8'));
    } catch {
      continue; // a policy being regenerated
    }
    const env = m.Env.fromPolicy(policy);
    env.reset(1);
    for (let i = 0; i < 400; i++) {
      const s = env.step(policy.act(env.observation()));
      if (s.terminated || s.truncated) env.reset(i);
    }
  }
}

export async function snip(inPath, outPath, glue) {
  const bytes = readFileSync(inPath);
  const m = read(bytes);
  const fns = definedFunctions(m);
  const candidates = fns.filter(([, info]) => isFeature(info.name)).length;
  if (candidates === 0) throw new Error(`wasm-snip: no function of ${inPath} names a soft-body, joint or shape feature (no name section?)`);
  const hits = await coverage(instrument(bytes), glue);
  let snipped = 0, kept = 0;
  fns.forEach(([f, info], k) => {
    if (!isFeature(info.name)) return;
    if (hits.has(k)) {
      kept++;
    } else {
      binaryen.Function.setBody(f, m.unreachable());
      snipped++;
    }
  });
  // Keep the name section (scripts/wasm-parts.mjs reads it); the wasm-opt that follows drops it.
  binaryen.setDebugInfo(true);
  writeFileSync(outPath, m.emitBinary());
  binaryen.setDebugInfo(false);
  m.dispose();
  return { candidates, snipped, kept, ran: hits.size, functions: fns.length };
}

if (process.argv[1] && path.resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const [inPath, outPath] = process.argv.slice(2);
  if (!inPath || !outPath) {
    console.error('usage: node scripts/wasm-snip.mjs IN.wasm OUT.wasm');
    process.exit(2);
  }
  const glue = path.join(path.dirname(path.resolve(inPath)), 'pushwork.js');
  const r = await snip(inPath, outPath, glue);
  console.log(`wasm-snip: ${r.functions} functions, ${r.ran} ran in the workload; of the ${r.candidates} of soft bodies, joints and unused shapes ${r.snipped} removed, ${r.kept} kept (they ran)`);
}
