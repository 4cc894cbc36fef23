#!/usr/bin/env bash
# Builds pkg/ as a publishable npm package: the wasm-pack web build (release, without wasm-pack's
# own wasm-opt), rapier's code of soft bodies, joints and unused shapes removed (scripts/wasm-snip.mjs) and
# binaryen's wasm-opt from npm (both cached, scripts/wasm-opt.sh), a check that the optimised module
# loads and gives the golden digests, then the package around it: package.json
# with an `exports` map, the Node entry (pushwork/node), README, LICENSE and the shipped policies
# (whatever web/policies/ holds now).
# Usage: scripts/package.sh        (then: cd pkg && npm pack)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
source scripts/wasm-opt.sh
setup_rust
setup_wasm_tools
setup_node_packages

echo "== building pkg/ with wasm-pack (release, --no-opt)"
nice -n 10 wasm-pack build crate --target web --out-dir ../pkg --release --no-opt >/dev/null
optimise_wasm pkg/pushwork_bg.wasm
# wasm-bindgen types the raw exports of InitOutput with `any`; `unknown` says the same and lets a
# user's strict lint pass.
sed -i -E '/^ *(readonly [A-Za-z_0-9]+: \(|export const [A-Za-z_0-9]+: \()/ s/\bany\b/unknown/g' pkg/pushwork.d.ts pkg/pushwork_bg.wasm.d.ts

echo "== checking the optimised module (loads in Node, golden digests)"
node --input-type=module -e "
import { readFileSync } from 'node:fs';
const m = await import('$PWD/pkg/pushwork.js');
m.initSync({ module: readFileSync('$PWD/pkg/pushwork_bg.wasm') });
const d = [m.rolloutDigest('friction', 'pushing-running', 7, 3000), m.rolloutDigest('mass', 'pushing-running', 7, 3000)];
if (d[0] !== 'f2665cf197d585b1' || d[1] !== '19a96dd3aa1690bd') { console.error('digests changed: ' + d); process.exit(1); }
"

echo "== the package around it"
cp crate/npm/node.js crate/npm/node.d.ts pkg/
cp crate/npm/pkg-README.md pkg/README.md
{
    echo "pushwork is licensed under either of the Apache License, Version 2.0, or the MIT"
    echo "license, at your option (SPDX: MIT OR Apache-2.0). Both texts follow."
    echo
    echo "=============================================================================="
    echo "MIT License"
    echo
    echo "Copyright (c) the pushwork authors"
    echo
    cat <<'MIT'
Permission is hereby granted, free of charge, to any person obtaining a copy of this software and
associated documentation files (the "Software"), to deal in the Software without restriction,
including without limitation the rights to use, copy, modify, merge, publish, distribute,
sublicense, and/or sell copies of the Software, and to permit persons to whom the Software is
furnished to do so, subject to the following conditions:

The above copyright notice and this permission notice shall be included in all copies or
substantial portions of the Software.

THE SOFTWARE IS PROVIDED "AS IS", WITHOUT WARRANTY OF ANY KIND, EXPRESS OR IMPLIED, INCLUDING BUT
NOT LIMITED TO THE WARRANTIES OF MERCHANTABILITY, FITNESS FOR A PARTICULAR PURPOSE AND
NONINFRINGEMENT. IN NO EVENT SHALL THE AUTHORS OR COPYRIGHT HOLDERS BE LIABLE FOR ANY CLAIM, DAMAGES
OR OTHER LIABILITY, WHETHER IN AN ACTION OF CONTRACT, TORT OR OTHERWISE, ARISING FROM, OUT OF OR IN
CONNECTION WITH THE SOFTWARE OR THE USE OR OTHER DEALINGS IN THE SOFTWARE.
MIT
    echo
    echo "=============================================================================="
    if [ -f /usr/share/common-licenses/Apache-2.0 ]; then
        cat /usr/share/common-licenses/Apache-2.0
    else
        echo "Apache License, Version 2.0: https://www.apache.org/licenses/LICENSE-2.0"
    fi
} >pkg/LICENSE
rm -rf pkg/policies
mkdir -p pkg/policies
# The policies that parse now (they may be being regenerated); index.json lists what the lab shows.
shopt -s nullglob
for f in web/policies/*.json; do
    if node -e "JSON.parse(require('fs').readFileSync(process.argv[1], 'utf8'))" "$f" 2>/dev/null; then
        cp "$f" pkg/policies/
    else
        echo "   skipping $f (not valid JSON right now)"
    fi
done

node --input-type=module -e "
import { readFileSync, writeFileSync } from 'node:fs';
const p = JSON.parse(readFileSync('pkg/package.json', 'utf8'));
const out = {
  name: p.name,
  version: p.version,
  description: p.description,
  license: p.license,
  type: 'module',
  keywords: ['reinforcement-learning', 'physics', 'rapier', 'wasm', 'robotics', 'gymnasium', 'ppo'],
  main: './pushwork.js',
  module: './pushwork.js',
  types: './pushwork.d.ts',
  exports: {
    '.': { types: './pushwork.d.ts', default: './pushwork.js' },
    './node': { types: './node.d.ts', default: './node.js' },
    './pushwork_bg.wasm': './pushwork_bg.wasm',
    './policies/*': './policies/*',
    './package.json': './package.json',
  },
  files: ['pushwork.js', 'pushwork.d.ts', 'pushwork_bg.wasm', 'pushwork_bg.wasm.d.ts', 'node.js', 'node.d.ts', 'policies/', 'README.md', 'LICENSE'],
  sideEffects: ['./node.js'],
  engines: { node: '>=18' },
};
writeFileSync('pkg/package.json', JSON.stringify(out, null, 2) + '\n');
"
rm -f pkg/.gitignore
echo "pkg/: $(stat -c %s pkg/pushwork_bg.wasm) bytes of wasm, $(ls pkg/policies | wc -l) policy files"
