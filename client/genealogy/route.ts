/**
 * What the genealogy page shows, read from its query string, and the
 * addresses it hands out. Pure functions of strings, so they are testable in
 * Node; the page passes `location.search`.
 *
 *   genealogy.html?creature=ID             that creature's ancestry
 *   genealogy.html?run=R                   the run's best creature
 *   … &k=K&measure=pedigree|genetic&depth=D  the view (kept in the address so a link reproduces it)
 */
import { MEASURES, PEDIGREE_DEPTH_MAX } from '../../shared/genealogy-api.ts';
import type { Measure } from '../../shared/genealogy.ts';

export type { Measure };

export interface View {
  /** Ancestral generation of the scatter; null = the default (generation 0). */
  k: number | null;
  measure: Measure;
  /** Generations back in the pedigree graph; null = the default. */
  depth: number | null;
}

export type Target =
  | { readonly kind: 'creature'; readonly creatureId: number; readonly runId: number | null }
  | { readonly kind: 'run'; readonly runId: number }
  | { readonly kind: 'none' }
  | { readonly kind: 'bad'; readonly message: string };

function wholeNumber(s: string, positive: boolean): number | null {
  if (!/^\d{1,15}$/.test(s.trim())) return null;
  const n = Number(s.trim());
  return positive && n === 0 ? null : n;
}

export function parseTarget(search: string): Target {
  const q = new URLSearchParams(search);
  const c = q.get('creature');
  const r = q.get('run');
  const runId = r === null || r === '' ? null : wholeNumber(r, true);
  if (r !== null && r !== '' && runId === null) return { kind: 'bad', message: `run must be a positive whole number, got "${r.slice(0, 40)}"` };
  if (c !== null && c !== '') {
    const creatureId = wholeNumber(c, true);
    if (creatureId === null) return { kind: 'bad', message: `creature must be a positive whole number, got "${c.slice(0, 40)}"` };
    return { kind: 'creature', creatureId, runId };
  }
  if (runId !== null) return { kind: 'run', runId };
  return { kind: 'none' };
}

/** The view in the address; anything malformed falls back to the default silently (it is only a preference). */
export function parseView(search: string): View {
  const q = new URLSearchParams(search);
  const k = q.get('k');
  const d = q.get('depth');
  const m = q.get('measure');
  const depth = d === null ? null : wholeNumber(d, false);
  return {
    k: k === null ? null : wholeNumber(k, false),
    measure: (MEASURES as readonly string[]).includes(m ?? '') ? (m as Measure) : 'pedigree',
    depth: depth === null ? null : Math.min(depth, PEDIGREE_DEPTH_MAX),
  };
}

/** The query string for a creature and view (defaults left out). */
export function viewSearch(creatureId: number, v: View): string {
  const q = new URLSearchParams({ creature: String(creatureId) });
  if (v.k !== null) q.set('k', String(v.k));
  if (v.measure !== 'pedigree') q.set('measure', v.measure);
  if (v.depth !== null) q.set('depth', String(v.depth));
  return `?${q}`;
}

/** This page for another creature (e.g. an ancestor), same view. */
export const genealogyHref = (creatureId: number, v: View) => `genealogy.html${viewSearch(creatureId, v)}`;
