/**
 * The genealogy page (genealogy.html?creature=ID, or ?run=R for the run's
 * best creature): the ancestors of one creature and the convergence of its
 * run, as four charts. Every failure ends on a message in
 * data-testid="genealogy-error" (the whole page) or in the chart concerned,
 * never a blank chart.
 *
 * This file finds the creature, sets up the controls and the header, and
 * wires the panels (scatter-panel.ts, graph-panel.ts, convergence-panel.ts)
 * to them; window.__genealogy (page.ts) is a small hook for tests.
 */
import './genealogy.css';
import * as d3 from 'd3';
import type { CreatureSummaryDto, RunDto } from '../../shared/api.ts';
import type { ContributionsDto } from '../../shared/genealogy-api.ts';
import { PEDIGREE_DEPTH_DEFAULT, PEDIGREE_DEPTH_MAX } from '../../shared/genealogy-api.ts';
import { galleryNoteOf } from '../../shared/gallery.ts';
import { apiPath } from '../common/api.ts';
import { byTestId } from '../common/dom.ts';
import { viewerPath } from '../common/links.ts';
import { ApiError, bestOfRun, getContributions, getCreature, getGenerations, getRun } from './api.ts';
import { convergencePanel } from './convergence-panel.ts';
import { operatorLabel, score } from './format.ts';
import { graphPanel } from './graph-panel.ts';
import { type PageContext, fail, hook, loading, messageOf } from './page.ts';
import { type Measure, type Target, type View, genealogyHref, parseTarget, parseView } from './route.ts';
import { scatterPanel } from './scatter-panel.ts';
import { Tooltip } from './tooltip.ts';

const tooltip = new Tooltip();

/** Resolves the page's address to a creature, or explains why it cannot. */
async function resolveCreature(target: Target): Promise<CreatureSummaryDto> {
  if (target.kind === 'none') {
    throw new Error('Which creature? Open genealogy.html?creature=ID for a creature’s ancestry, or genealogy.html?run=RUN for the best creature of a run.');
  }
  if (target.kind === 'bad') throw new Error(`Not a genealogy address: ${target.message}.`);
  let id: number;
  if (target.kind === 'run') {
    let stats;
    try {
      stats = await getGenerations(target.runId);
    } catch (e) {
      if (e instanceof ApiError && e.status === 404) throw new Error(`No run with id ${target.runId} in the archive.`);
      throw e;
    }
    const best = bestOfRun(stats);
    if (!best) throw new Error(`Run ${target.runId} has no complete generation yet: there is no best creature to trace.`);
    id = best.id;
  } else id = target.creatureId;
  let c: CreatureSummaryDto;
  try {
    c = await getCreature(id);
  } catch (e) {
    if (e instanceof ApiError && e.status === 404) throw new Error(`No creature with id ${id} in the archive.`);
    throw e;
  }
  if (target.kind === 'creature' && target.runId !== null && c.runId !== target.runId) {
    throw new Error(`Creature ${c.id} belongs to run ${c.runId}, not to run ${target.runId}.`);
  }
  return c;
}

async function main(): Promise<void> {
  const target = parseTarget(location.search);
  let creature: CreatureSummaryDto;
  try {
    creature = await resolveCreature(target);
  } catch (e) {
    fail(messageOf(e));
    return;
  }
  const g = creature.generation;
  const runId = creature.runId;
  hook.creatureId = creature.id;
  hook.runId = runId;
  const requested = parseView(location.search);
  const maxDepth = Math.min(g, PEDIGREE_DEPTH_MAX);
  const view: View = {
    k: requested.k !== null && requested.k < g ? requested.k : null,
    measure: requested.measure,
    depth: requested.depth !== null && requested.depth >= 1 && requested.depth <= maxDepth ? requested.depth : null,
  };
  const kOf = () => view.k ?? 0;
  const depthOf = () => view.depth ?? Math.min(PEDIGREE_DEPTH_DEFAULT, maxDepth);

  const run: RunDto | null = await getRun(runId).catch(() => null);
  renderHeader(creature, run, view);
  document.title = `Genealogy of creature ${creature.id} (run ${runId}) — upright`;

  // controls
  const controls = byTestId<HTMLFormElement>('controls');
  const kSelect = byTestId<HTMLSelectElement>('k-select');
  const depthSelect = byTestId<HTMLSelectElement>('depth-select');
  kSelect.replaceChildren(...d3.range(g).map((k) => new Option(`${k}${k === 0 ? ' (founders)' : ''} · ${g - k} back`, String(k), false, k === kOf())));
  kSelect.disabled = g === 0;
  depthSelect.replaceChildren(...d3.range(1, maxDepth + 1).map((d) => new Option(`${d} generation${d > 1 ? 's' : ''}`, String(d), false, d === depthOf())));
  depthSelect.disabled = g === 0;
  for (const r of Array.from(controls.querySelectorAll<HTMLInputElement>('input[name="measure"]'))) r.checked = r.value === view.measure;
  byTestId('controls-note').textContent = g === 0 ? 'a generation-0 creature has no ancestors' : '';
  controls.addEventListener('submit', (e) => e.preventDefault());
  controls.hidden = false;
  loading.hidden = true;
  byTestId('charts').hidden = false;

  const syncAddress = () => {
    const q = new URLSearchParams(target.kind === 'run' ? { run: String(runId) } : { creature: String(creature.id) });
    if (view.k !== null) q.set('k', String(view.k));
    if (view.measure !== 'pedigree') q.set('measure', view.measure);
    if (view.depth !== null) q.set('depth', String(view.depth));
    history.replaceState(null, '', `?${q}`);
    renderHeader(creature, run, view);
  };

  const contributionCache = new Map<string, Promise<ContributionsDto>>();
  const page: PageContext = {
    creature,
    g,
    runId,
    run,
    excerpt: run !== null && galleryNoteOf(run.note) !== null,
    view,
    kOf,
    depthOf,
    viewer: (id) => new URL(viewerPath(runId, id), document.baseURI).href,
    contributions: (k, m) => {
      const key = `${k}:${m}`;
      let p = contributionCache.get(key);
      if (!p) {
        p = getContributions(creature.id, k, m);
        p.catch(() => contributionCache.delete(key));
        contributionCache.set(key, p);
      }
      return p;
    },
    tooltip,
  };
  const scatter = scatterPanel(page);
  const graph = graphPanel(page);
  const convergence = convergencePanel(page);

  kSelect.addEventListener('change', () => {
    view.k = Number(kSelect.value) === 0 ? null : Number(kSelect.value);
    syncAddress();
    void scatter.load();
  });
  depthSelect.addEventListener('change', () => {
    const d = Number(depthSelect.value);
    view.depth = d === Math.min(PEDIGREE_DEPTH_DEFAULT, maxDepth) ? null : d;
    syncAddress();
    void graph.load();
  });
  for (const r of Array.from(controls.querySelectorAll<HTMLInputElement>('input[name="measure"]'))) {
    r.addEventListener('change', () => {
      if (!r.checked) return;
      view.measure = r.value as Measure;
      syncAddress();
      void scatter.load();
      void graph.load();
      void convergence.load();
    });
  }

  // redraw at the new width (the charts are drawn to their panel's size)
  let lastWidth = byTestId('charts').clientWidth;
  let timer: ReturnType<typeof setTimeout> | undefined;
  new ResizeObserver(() => {
    const w = byTestId('charts').clientWidth;
    if (Math.abs(w - lastWidth) < 8) return;
    lastWidth = w;
    clearTimeout(timer);
    timer = setTimeout(() => {
      scatter.draw();
      graph.draw();
      convergence.draw();
    }, 120);
  }).observe(byTestId('charts'));

  await Promise.all([scatter.load(), graph.load(), convergence.load()]);
}

function renderHeader(c: CreatureSummaryDto, run: RunDto | null, view: View): void {
  byTestId('genealogy-title').textContent = `genealogy of creature #${c.id}`;
  const info = byTestId('creature-info');
  info.replaceChildren();
  const item = (label: string, value: string | Node) => {
    const span = document.createElement('span');
    span.append(`${label} `);
    const b = document.createElement('b');
    b.append(value);
    span.appendChild(b);
    info.appendChild(span);
  };
  item('run', run ? `#${c.runId} (${run.preset}, seed ${run.seed}, ${run.status})` : `#${c.runId}`);
  item('generation', String(c.generation));
  item('score', score(c.fitness));
  const made = document.createElement('span');
  made.append(operatorLabel(c.operator) + (c.elite && c.operator !== 'elite' ? ' (elite)' : ''));
  const parents = [...new Set([c.parentA, c.parentB].filter((p): p is number => p !== null))];
  if (parents.length) {
    made.append(' of ');
    parents.forEach((p, i) => {
      if (i) made.append(' × ');
      const a = document.createElement('a');
      a.href = genealogyHref(p, { ...view, k: view.k !== null && view.k < c.generation - 1 ? view.k : null, depth: null });
      a.title = `the genealogy of #${p}`;
      a.dataset.testid = 'parent-link';
      a.textContent = `#${p}`;
      made.appendChild(a);
    });
  }
  item('made by', made);
  const links = byTestId('links');
  const viewer = document.createElement('a');
  viewer.href = viewerPath(c.runId, c.id);
  viewer.textContent = 'open in the viewer';
  viewer.dataset.testid = 'open-viewer';
  const dashboard = document.createElement('a');
  dashboard.href = `./?run=${c.runId}`;
  dashboard.textContent = 'run in the dashboard';
  const csv = document.createElement('a');
  csv.href = apiPath(`runs/${c.runId}/phylogeny`);
  csv.textContent = 'phylogeny CSV (ALife)';
  csv.title = 'every creature of the run and its parents, in the ALife data standard’s phylogeny format';
  links.replaceChildren(viewer, dashboard, csv);
}

main().catch((e) => fail(`The genealogy page failed: ${messageOf(e)}`));
