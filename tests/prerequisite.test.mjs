// A missing prerequisite fails under ./test.sh instead of skipping: package.test.mjs's TypeScript
// check runs with tsc hidden (PUSHWORK_TSC pointing at nothing), once alone (it skips, saying what
// to install) and once with PUSHWORK_NO_SKIP=1, as ./test.sh and CI run it (it fails, saying so).
// Needs pkg/ (scripts/package.sh), as package.test.mjs does.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const HERE = path.dirname(fileURLToPath(import.meta.url));

function runHidden(noSkip) {
  const env = { ...process.env, PUSHWORK_TSC: path.join(HERE, 'no-such-tsc') };
  delete env.PUSHWORK_NO_SKIP;
  delete env.NODE_TEST_CONTEXT; // a child run of node --test reports on its own
  if (noSkip) env.PUSHWORK_NO_SKIP = '1';
  const r = spawnSync(process.execPath, ['--test', '--test-name-pattern=TypeScript', 'package.test.mjs'], { cwd: HERE, env, encoding: 'utf8' });
  return { status: r.status, out: r.stdout + r.stderr };
}

test('hidden TypeScript: skipped when run alone, with what to install', () => {
  const { status, out } = runHidden(false);
  assert.equal(status, 0, out);
  // The other tests of the file skip too, by the name pattern.
  assert.match(out, /^ok \d+ - the TypeScript types .* # SKIP TypeScript's tsc .* is missing: run `npm ci` in tests\//m, out);
  assert.match(out, /# fail 0/, out);
});

test('hidden TypeScript: a failure under PUSHWORK_NO_SKIP=1, with what to install', () => {
  const { status, out } = runHidden(true);
  assert.notEqual(status, 0, out);
  assert.match(out, /# fail 1/, out);
  assert.match(out, /TypeScript's tsc .* is missing: run `npm ci` in tests\//, out);
});
