/**
 * Which creature the viewer shows, read from the page's address, and the
 * addresses it hands out. Pure functions of the URL so they are testable in
 * Node; the page passes `location` and `document.baseURI`.
 *
 * Addresses understood:
 *   [PREFIX]/c/RUN/CREATURE          the server serves viewer.html there
 *   viewer.html?run=RUN&creature=ID  the same, for a static viewer.html next to an API
 *   viewer.html#v=1&c=…              a self-contained link (shared/links.ts)
 */
import { encodeLinkFragment, type LinkPayload } from '../../shared/links.ts';
import { apiUrl } from '../common/api.ts';
import { viewerPath } from '../common/links.ts';

export type Route =
  | { readonly kind: 'archived'; readonly runId: number | null; readonly creatureId: number; readonly style: 'path' | 'query' }
  | { readonly kind: 'link'; readonly fragment: string }
  | { readonly kind: 'none' }
  | { readonly kind: 'bad'; readonly message: string };

/** The same test as the inline script in viewer.html that sets <base>: keep them in step. */
export const ARCHIVED_PATH = /^(.*\/)c\/([^/]+)\/([^/]+)\/?$/;

function id(s: string): number | null {
  if (!/^\d{1,15}$/.test(s)) return null;
  const n = Number(s);
  return Number.isSafeInteger(n) ? n : null;
}

export function parseRoute(loc: { readonly pathname: string; readonly search: string; readonly hash: string }): Route {
  // A fragment wins: a self-contained link stays self-contained wherever it is opened.
  const hash = loc.hash.replace(/^#/, '');
  if (hash) return { kind: 'link', fragment: hash };

  const m = /\.html?$/i.test(loc.pathname) ? null : ARCHIVED_PATH.exec(loc.pathname);
  if (m) {
    const runId = id(decodeURIComponent(m[2]));
    const creatureId = id(decodeURIComponent(m[3]));
    if (runId === null || creatureId === null) {
      return { kind: 'bad', message: `not a creature address: ${loc.pathname} (expected /c/RUN/CREATURE with whole numbers)` };
    }
    return { kind: 'archived', runId, creatureId, style: 'path' };
  }

  const q = new URLSearchParams(loc.search);
  const c = q.get('creature');
  const r = q.get('run');
  if (c !== null) {
    const creatureId = id(c);
    const runId = r === null ? null : id(r);
    if (creatureId === null || (r !== null && runId === null)) {
      return { kind: 'bad', message: `not a creature address: ${loc.search} (run and creature are whole numbers)` };
    }
    return { kind: 'archived', runId, creatureId, style: 'query' };
  }
  return { kind: 'none' };
}

/**
 * Links to another archived creature of the same run, relative to the
 * document base: under /c/… the base is the app root (see viewer.html), so
 * 'c/R/P' is /c/R/P; for the query style it stays next to viewer.html.
 */
export function creatureHref(runId: number, creatureId: number, style: 'path' | 'query'): string {
  return style === 'path' ? viewerPath(runId, creatureId) : `viewer.html?run=${runId}&creature=${creatureId}`;
}

/** Absolute archived link, e.g. http://host/c/1/2. */
export function archivedLink(baseURI: string, runId: number, creatureId: number, style: 'path' | 'query'): string {
  return new URL(creatureHref(runId, creatureId, style), baseURI).href;
}

/** Absolute self-contained link: viewer.html next to the built client, with the creature in the fragment. */
export function selfContainedLink(baseURI: string, payload: LinkPayload): string {
  return new URL(`viewer.html#${encodeLinkFragment(payload)}`, baseURI).href;
}

/** Where the creature API lives: relative to the base, so a server mounted under a prefix works too. */
export function creatureApiUrl(baseURI: string, creatureId: number): string {
  return apiUrl(`creatures/${creatureId}`, baseURI);
}
