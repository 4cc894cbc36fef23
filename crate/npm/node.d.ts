export * from './pushwork.js';
export { default } from './pushwork.js';
import type { Policy } from './pushwork.js';

/** One shipped policy in the index. */
export interface PolicyEntry { id: string; file: string; label: string; description?: string; }
/** The index of the shipped policies: per task, its policies and the ids shown by default. */
export interface PolicyIndex {
  tasks: Record<string, { default: string[]; budgets?: string[]; note?: string; policies: PolicyEntry[] }>;
}
/** The index of the shipped policies (`policies/index.json`). */
export function policyIndex(): PolicyIndex;
/** A shipped policy by id (a file name in `policies/` without `.json`, e.g. "friction-none"). */
export function loadPolicy(id: string): Policy;
