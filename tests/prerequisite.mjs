// A prerequisite a test needs (TypeScript's tsc, say). Run alone, a test whose prerequisite is
// missing skips, saying what to install; under ./test.sh, which installs every prerequisite and
// sets PUSHWORK_NO_SKIP=1 (as CI runs it), it fails with the same words, so a broken install
// cannot pass as a skip.
export function prerequisite(present, what, install) {
  const message = `${what} is missing: ${install}`;
  const strict = process.env.PUSHWORK_NO_SKIP === '1';
  return {
    // The `skip` option of node:test's `test`.
    skip: !present && !strict && message,
    // Called first in the test: throws when the prerequisite is missing.
    check() {
      if (!present) throw new Error(`${message} (PUSHWORK_NO_SKIP=1: a missing prerequisite fails)`);
    },
  };
}
