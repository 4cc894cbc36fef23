// The bytes of a wasm module per part: twiggy's items (`cargo install twiggy`) grouped by the crate
// that owns them, with the soft-body, multibody, voxel and serde code of each crate apart. Needs a
// module with its name section: wasm-pack's output before wasm-opt (with or without
// scripts/wasm-snip.mjs applied). Usage:
//   node scripts/wasm-parts.mjs MODULE.wasm
// A generic function counts for the crate of its outer path (`core::ptr::drop_in_place<rapier2d::..>`
// is rapier2d's, `<pushwork::X as serde::Deserialize>::deserialize` is pushwork's serde code).
import { execFileSync } from 'node:child_process';

const file = process.argv[2];
if (!file) {
  console.error('usage: node scripts/wasm-parts.mjs MODULE.wasm');
  process.exit(2);
}
const items = JSON.parse(execFileSync('twiggy', ['top', '-n', '1000000', '--format', 'json', file], { encoding: 'utf8', maxBuffer: 1 << 28 }));

const PATH = /^&?(?:mut )?(?:dyn )?([A-Za-z_][A-Za-z0-9_]*)(?:\[[0-9a-f]+\])?::/;
function crateOf(name) {
  let n = name;
  while (n.startsWith('core::ptr::drop_in_place<')) n = n.slice('core::ptr::drop_in_place<'.length);
  // `<X as Trait>::f`: the crate of X if X is a path, else the trait's.
  const impl = n.match(/^<(.*?) as (.*?)>::/);
  if (impl) {
    const own = impl[1].match(PATH);
    const trait = impl[2].match(PATH);
    return own && own[1] !== 'core' ? own[1] : trait ? trait[1] : null;
  }
  const m = n.replace(/^</, '').match(PATH);
  return m ? m[1] : null;
}
function topic(name) {
  if (/soft|Soft/.test(name)) return 'soft bodies';
  if (/multibody|Multibody/.test(name)) return 'multibodies';
  if (/voxel|Voxel/.test(name)) return 'voxels';
  if (/serde|Deserializ|Serializ|Visitor/.test(name)) return 'serde';
  return null;
}
const parts = new Map();
const add = (key, n) => parts.set(key, (parts.get(key) || 0) + n);
let total = 0;
for (const { name, shallow_size: n } of items) {
  total += n;
  if (/^"function names" subsection|^custom section|^"[a-z ]+" subsection/.test(name)) {
    add('custom sections (names, producers)', n);
    continue;
  }
  if (name.startsWith('data segment')) {
    add('data (.rodata and the like)', n);
    continue;
  }
  const c = crateOf(name);
  if (!c) {
    add('tables, types, imports, exports, unnamed', n);
    continue;
  }
  const t = topic(name);
  add(t ? `${c}: ${t}` : c, n);
}
const rows = [...parts].sort((a, b) => b[1] - a[1]);
console.log(`${file}: ${total} bytes in twiggy's items`);
for (const [k, n] of rows) {
  if (n >= 2000) console.log(`${String(n).padStart(9)}  ${k}`);
}
const small = rows.filter(([, n]) => n < 2000).reduce((a, [, n]) => a + n, 0);
console.log(`${String(small).padStart(9)}  (parts under 2,000 bytes)`);
