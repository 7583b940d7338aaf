/** The list of runs: newest first, status and how far each has come; a click opens one. Gallery runs carry a badge and their title. */
import type { RunDto } from '../../shared/api.ts';
import { galleryNoteOf } from '../../shared/gallery.ts';
import { fill, h } from './dom.ts';
import { short } from './format.ts';

/**
 * Generations done of the run's generations 0…G, counted as the run's progress line counts them
 * ("3 of 4 generations done (0–3)" is 3 / 4 here).
 */
function generationsCell(r: RunDto, last: number): HTMLElement {
  const done = r.generationsDone ?? (r.status === 'finished' ? r.generation + 1 : Math.max(r.generation, 0));
  return h(
    'td',
    { class: 'num', 'data-testid': 'run-generations', title: `${done} of ${last + 1} generations done (0–${last})` },
    `${done} / ${last + 1}`,
  );
}

export function renderRunsList(el: HTMLElement, runs: readonly RunDto[], selected: number | null, open: (id: number) => void): void {
  if (runs.length === 0) {
    fill(el, h('p', { class: 'muted', 'data-testid': 'no-runs' }, 'No runs yet: start one below.'));
    return;
  }
  fill(
    el,
    h(
      'table',
      { class: 'table runs', 'data-testid': 'runs-list' },
      h('thead', {}, h('tr', {}, h('th', {}, 'run'), h('th', {}, 'preset'), h('th', {}, 'status'), h('th', { class: 'num' }, 'generations done'), h('th', {}, 'started'))),
      h(
        'tbody',
        {},
        ...runs.map((r) => {
          const p = r.params;
          const gallery = galleryNoteOf(r.note);
          const row = h(
            'tr',
            { 'data-testid': 'run-row', 'data-run-id': r.id, 'data-status': r.status, 'data-gallery': gallery !== null, class: r.id === selected ? 'selected' : '' },
            h(
              'td',
              {},
              h('a', { href: `?run=${r.id}`, 'data-testid': 'run-link', onclick: (e: Event) => { e.preventDefault(); open(r.id); } }, `#${r.id}`),
              gallery && ' ',
              gallery && h('span', { class: 'badge gallery', 'data-testid': 'gallery-badge', title: 'shipped with the app: an excerpt of a run (its featured creatures and their ancestors)' }, 'gallery'),
            ),
            h(
              'td',
              {},
              r.preset,
              h('span', { class: 'muted' }, ` · ${p.population}`),
              gallery && h('div', { class: 'run-title', 'data-testid': 'run-title', title: gallery.description }, gallery.title),
            ),
            h('td', {}, h('span', { class: `badge ${r.status}` }, r.status)),
            generationsCell(r, p.generations),
            h('td', { class: 'muted', title: r.createdAt }, short(r.createdAt)),
          );
          row.addEventListener('click', (e) => {
            if ((e.target as HTMLElement).closest('a')) return;
            open(r.id);
          });
          return row;
        }),
      ),
    ),
  );
}
