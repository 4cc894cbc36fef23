// The README's JavaScript example, run as written under Node against pkg/ (built and packed by
// scripts/package.sh): the import of 'pushwork/node' is pointed at pkg/node.js, nothing else changes.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync, mkdtempSync, rmSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');

test('the README JavaScript example runs and plays a shipped policy to success', () => {
  const readme = readFileSync(path.join(ROOT, 'README.md'), 'utf8');
  const blocks = [...readme.matchAll(/```js\n([\s\S]*?)```/g)].map((m) => m[1]);
  assert.equal(blocks.length, 1, 'one JavaScript example in the README');
  assert.match(blocks[0], /from 'pushwork\/node'/);
  const entry = pathToFileURL(path.join(ROOT, 'pkg/node.js')).href;
  const code = blocks[0].replace("'pushwork/node'", JSON.stringify(entry));
  const dir = mkdtempSync(path.join(tmpdir(), 'pushwork-readme-'));
  try {
    const file = path.join(dir, 'example.mjs');
    writeFileSync(file, code);
    const out = execFileSync(process.execPath, [file], { encoding: 'utf8' });
    const m = out.match(/^success in (\d+) steps, ([\d.]+) J$/m);
    assert.ok(m, `unexpected output: ${out}`);
    // mass-near-budget-60 takes the light box: well under its 60 J budget.
    assert.ok(Number(m[2]) < 60, out);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});
