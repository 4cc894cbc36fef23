// What every part of the lab's page shares: element lookup, number formatting, the two sides.

export const $ = (id) => document.getElementById(id);

/** The two panes, left and right. */
export const SIDES = ['a', 'b'];
export const WHERE = { a: 'left', b: 'right' };

/** A pane's accent colour, from the stylesheet (`--a`, `--b`), the one place it is set. */
export function accent(side) {
  return getComputedStyle(document.documentElement).getPropertyValue(`--${side}`).trim();
}

/** A number for a readout, or an en dash when there is none. */
export function fmt(v, digits = 1) {
  return v === null || v === undefined || !Number.isFinite(v) ? '\u2013' : v.toFixed(digits);
}

/** Escapes text for an HTML attribute or element. */
export function escape(s) {
  return String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c]);
}
