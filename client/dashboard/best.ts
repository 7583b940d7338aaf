/**
 * The best creatures of a run: the best of each generation (newest first)
 * and the run's top creatures, each with its gait class (./gait.ts: asked
 * of the server when the row comes into view) and links to the viewer
 * (/c/RUN/CREATURE), the genealogy page and the genome download.
 */
import type { CreatureSummaryDto, GenerationStatsDto } from '../../shared/api.ts';
import { apiPath } from '../common/api.ts';
import { genealogyHref, viewerHref } from '../common/links.ts';
import { fill, h } from './dom.ts';
import { GAIT_HEADER_TITLE, gaitCell } from './gait.ts';
import { pictureCell } from './picture.ts';
import { score } from './format.ts';

const PICTURE_HEADER_TITLE = 'drawn here from its replay: the last pose over the first (faint), the head\'s path in magenta; hover to play it';

const links = (runId: number, creatureId: number, generation: number, kind: 'best' | 'top') =>
  h(
    'span',
    { class: 'links' },
    h('a', { href: viewerHref(runId, creatureId), 'data-testid': `${kind}-creature-link`, 'data-generation': generation, 'data-creature': creatureId }, `#${creatureId}`),
    ' ',
    h('a', { href: genealogyHref(creatureId), 'data-testid': 'genealogy-link', 'data-creature': creatureId, title: 'its ancestors' }, 'genealogy'),
    ' ',
    h('a', { href: apiPath(`creatures/${creatureId}/genome`), 'data-testid': 'genome-link', download: '', title: 'download its genome (JSON)' }, 'genome'),
  );

export function renderBestByGeneration(el: HTMLElement, runId: number, stats: readonly GenerationStatsDto[]): void {
  const done = stats.filter((s) => s.complete && s.bestCreatureId !== null).sort((a, b) => b.generation - a.generation);
  if (done.length === 0) {
    fill(el, h('p', { class: 'muted' }, 'The best creature of each generation appears here when the generation is complete.'));
    return;
  }
  const screening = done.some((s) => s.screeningTries !== null);
  fill(
    el,
    h(
      'table',
      { class: 'table', 'data-testid': 'best-creatures' },
      h('thead', {}, h('tr', {}, h('th', { class: 'num' }, 'generation'), h('th', { class: 'num' }, 'best'), h('th', { class: 'num' }, 'mean ± sd'), screening && h('th', { class: 'num' }, 'screening'), h('th', { title: GAIT_HEADER_TITLE }, 'gait'), h('th', { title: PICTURE_HEADER_TITLE }, 'picture'), h('th', {}, 'best creature'))),
      h(
        'tbody',
        {},
        ...done.map((s) =>
          h(
            'tr',
            { 'data-testid': 'best-row', 'data-generation': s.generation },
            h('td', { class: 'num' }, s.generation),
            h('td', { class: 'num' }, score(s.best)),
            h('td', { class: 'num' }, `${score(s.mean)} ± ${score(s.sd)}`),
            screening && h('td', { class: 'num muted' }, s.screeningTries === null ? '' : `${s.screeningTries} tries, mean ${score(s.screeningMean)}`),
            gaitCell(s.bestCreatureId!),
            pictureCell(s.bestCreatureId!),
            h('td', {}, links(runId, s.bestCreatureId!, s.generation, 'best')),
          ),
        ),
      ),
    ),
  );
}

export function renderTop(el: HTMLElement, runId: number, top: readonly CreatureSummaryDto[]): void {
  if (top.length === 0) {
    fill(el, h('p', { class: 'muted' }, 'No creature yet.'));
    return;
  }
  fill(
    el,
    h(
      'table',
      { class: 'table', 'data-testid': 'top-creatures' },
      h(
        'thead',
        {},
        h(
          'tr',
          {},
          ...(['score', 'generation', 'limbs'] as const).map((t) => h('th', { class: 'num' }, t)),
          h('th', {}, 'operator'),
          h('th', { class: 'num', title: "share of the scored time the fitness counted: the head high and, where the run's fitness has them, its rules on footing, the head on top and a step's motion" }, 'counted'),
          h('th', { class: 'num' }, 'distance (m)'),
          h('th', { title: GAIT_HEADER_TITLE }, 'gait'),
          h('th', {}, 'flags'),
          h('th', { title: PICTURE_HEADER_TITLE }, 'picture'),
          h('th', {}, 'creature'),
        ),
      ),
      h(
        'tbody',
        {},
        ...top.map((c) =>
          h(
            'tr',
            {},
            h('td', { class: 'num' }, score(c.fitness)),
            h('td', { class: 'num' }, c.generation),
            h('td', { class: 'num' }, c.limbs),
            h('td', {}, c.operator),
            h('td', { class: 'num' }, `${Math.round(c.gait.headAboveFraction * 100)} %`),
            h('td', { class: 'num' }, score(c.gait.distance)),
            gaitCell(c.id),
            h('td', { class: 'muted' }, c.flags.join(', ')),
            pictureCell(c.id),
            h('td', {}, links(runId, c.id, c.generation, 'top')),
          ),
        ),
      ),
    ),
  );
}
