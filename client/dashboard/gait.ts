/**
 * The "gait" column of the best-creature tables: each creature's gait class
 * (shared/gait.ts). It needs a replay, which the server computes on demand
 * (GET /api/creatures/:id/gait, cached there by creature id), so a cell asks
 * only when it scrolls into view, at most two requests are in flight, and
 * the answers are kept for the page's life: a table re-rendered after the
 * next generation fills its known cells at once. Until its answer arrives a
 * cell reads "…".
 */
import type { CreatureGaitDto } from '../../shared/api.ts';
import { ApiError, creatureGait } from './api.ts';
import { h } from './dom.ts';

const MAX_IN_FLIGHT = 2;
const RETRY_BUSY_MS = 2000;

const known = new Map<number, CreatureGaitDto>();
/** Queued or in flight. */
const asked = new Set<number>();
const queue: number[] = [];
let inFlight = 0;
let observer: IntersectionObserver | null = null;
const observed = new Set<HTMLElement>();

const pct = (x: number) => `${Math.round(100 * x)} %`;

/** The figures behind the class, for the cell's tooltip. */
export function gaitTitle(r: CreatureGaitDto): string {
  const g = r.gait;
  if (!g) return r.note ?? 'no gait class';
  const pair = g.pair.length ? `limbs ${g.pair.join(' + ')}` : 'no limb';
  const lines = [
    `${g.class}: head on top ${pct(g.headHighest)} of the time`,
    `on at most two limbs only ${pct(g.limbsOnly)} of the grounded steps, carried by ${pair} ${pct(g.carried)} (both down ${pct(g.pairBoth)}, one alone ${pct(g.pairSingle)})`,
    `torso or head on the ground ${pct(g.bodyDown)} of the grounded steps; airborne ${pct(g.airborne)}`,
    `torso turned over ${g.torsoFlips} times; head travelled ${(g.bodyLength > 0 ? g.distance / g.bodyLength : 0).toFixed(1)} body lengths (${g.distance.toFixed(2)} m)`,
  ];
  if (r.verified === false) lines.push('the replay differs from the archived score');
  return lines.join('\n');
}

function show(td: HTMLElement, r: CreatureGaitDto): void {
  td.textContent = r.gait ? r.gait.class : '—';
  td.dataset.gait = r.gait ? r.gait.class : 'none';
  td.title = gaitTitle(r);
}

const cellsOf = (id: number) => Array.from(document.querySelectorAll<HTMLElement>(`[data-testid="gait-cell"][data-creature="${id}"]`));

function pump(): void {
  while (inFlight < MAX_IN_FLIGHT && queue.length) {
    const id = queue.shift()!;
    inFlight++;
    creatureGait(id)
      .then((r) => {
        known.set(id, r);
        asked.delete(id);
        for (const td of cellsOf(id)) show(td, r);
      })
      .catch((e: unknown) => {
        if (e instanceof ApiError && e.status === 503) {
          // the server is busy with other classes: ask again shortly
          setTimeout(() => {
            queue.push(id);
            pump();
          }, RETRY_BUSY_MS);
          return;
        }
        asked.delete(id); // the next render of the cell asks again
        for (const td of cellsOf(id)) {
          td.textContent = '?';
          td.dataset.gait = 'error';
          td.title = `no gait class: ${e instanceof Error ? e.message : String(e)}`;
        }
      })
      .finally(() => {
        inFlight--;
        pump();
      });
  }
}

function ask(id: number): void {
  if (known.has(id) || asked.has(id)) return;
  asked.add(id);
  queue.push(id);
  pump();
}

function watch(td: HTMLElement): void {
  if (typeof IntersectionObserver === 'undefined') {
    ask(Number(td.dataset.creature));
    return;
  }
  observer ??= new IntersectionObserver(
    (entries) => {
      for (const e of entries) {
        if (!e.isIntersecting) continue;
        const td = e.target as HTMLElement;
        observer!.unobserve(td);
        observed.delete(td);
        const id = Number(td.dataset.creature);
        const got = known.get(id);
        if (got) show(td, got);
        else ask(id);
      }
    },
    { rootMargin: '200px' },
  );
  // cells of tables rendered over are never seen again
  if (observed.size > 500) {
    for (const old of observed) {
      if (!old.isConnected) {
        observer.unobserve(old);
        observed.delete(old);
      }
    }
  }
  observed.add(td);
  observer.observe(td);
}

/** A table cell that shows the creature's gait class once it is known, asking for it when the cell comes into view. */
export function gaitCell(creatureId: number): HTMLTableCellElement {
  const td = h('td', { class: 'gait', 'data-testid': 'gait-cell', 'data-creature': creatureId, 'data-gait': '', title: 'the gait class, from a replay on the server' }, '…');
  const got = known.get(creatureId);
  if (got) show(td, got);
  else watch(td);
  return td;
}

/** The column's header, with the classes' meaning in its tooltip (docs/RESULTS.md, "Gait classes"). */
export const GAIT_HEADER_TITLE =
  'gait class from a replay (shared/gait.ts), checked in this order: biped (head on top ≥ 80 %, ≥ 80 % of grounded steps on the same two limbs only, never turned over, moved ≥ a body length); ' +
  'tumbler (turned over ≥ 2 times); toppler (head down for the last quarter, or counted < 50 % and down at the end); hopper (airborne ≥ 30 %); ' +
  'crawler (moving, with torso or head down ≥ 50 % of grounded steps or head on top < 50 %); stander (moved < a body length); other';
