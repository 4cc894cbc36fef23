// pushwork's Node entry (`import ... from 'pushwork/node'`): the same API as the package's main
// module, with the WebAssembly loaded synchronously from the package's own file, so that it runs
// in Node with no bundler, no fetch and no `await init()`. Plus the shipped policies by name.
import { readFileSync } from 'node:fs';
import { initSync, Policy } from './pushwork.js';

initSync({ module: readFileSync(new URL('./pushwork_bg.wasm', import.meta.url)) });

export * from './pushwork.js';
export { default } from './pushwork.js';

/** The index of the shipped policies (`policies/index.json`): per task, its policies and defaults. */
export function policyIndex() {
  return JSON.parse(readFileSync(new URL('./policies/index.json', import.meta.url), 'utf8'));
}

/** A shipped policy by id (a file name in `policies/` without `.json`, e.g. "friction-none"). */
export function loadPolicy(id) {
  if (typeof id !== 'string' || !/^[a-z0-9-]{1,64}$/.test(id)) {
    throw new Error(`invalid policy id: ${String(id)} (ids are names like "friction-none")`);
  }
  return new Policy(readFileSync(new URL(`./policies/${id}.json`, import.meta.url), 'utf8'));
}
