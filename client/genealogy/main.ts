/**
 * The genealogy page (genealogy.html?creature=ID, or ?run=R for the run's
 * best creature): the ancestors of one creature and the convergence of its
 * run, as four charts. Every failure ends on a message in
 * data-testid="genealogy-error" (the whole page) or in the chart concerned,
 * never a blank chart.
 *
 * window.__genealogy is a small hook for tests.
 */
import './genealogy.css';
import * as d3 from 'd3';
import type { CreatureSummaryDto, RunDto } from '../../shared/api.ts';
import type { ContributionsDto, ConvergenceDto, PedigreeGraphDto } from '../../shared/genealogy-api.ts';
import { PEDIGREE_DEPTH_DEFAULT, PEDIGREE_DEPTH_MAX } from '../../shared/genealogy-api.ts';
import { galleryNoteOf } from '../../shared/gallery.ts';
import { ApiError, bestOfRun, getContributions, getConvergence, getCreature, getGeneration, getGenerations, getPedigree, getRun } from './api.ts';
import { type Measure, type Target, type View, genealogyHref, parseTarget, parseView, viewerHref } from './route.ts';
import { effective, operatorLabel, percent, score } from './format.ts';
import { Tooltip } from './tooltip.ts';
import { type ScatterPoint, renderScatter } from './scatter.ts';
import { type GraphHandle, MAX_GRAPH_NODES, renderPedigreeGraph, scoreColour } from './pedigree-graph.ts';
import { convergenceLegend, renderConvergence } from './convergence-chart.ts';
import { OTHER, lineageLegend, renderLineage } from './lineage-chart.ts';

type PanelName = 'scatter' | 'pedigree-graph' | 'convergence-chart' | 'lineage-chart';
type PanelState = 'loading' | 'ready' | 'error' | 'empty';

export interface GenealogyHook {
  state: 'loading' | 'ready' | 'error';
  error: string | null;
  creatureId: number | null;
  runId: number | null;
  panels: Record<PanelName, PanelState>;
}

declare global {
  interface Window {
    __genealogy: GenealogyHook;
  }
}

const hook: GenealogyHook = {
  state: 'loading',
  error: null,
  creatureId: null,
  runId: null,
  panels: { scatter: 'loading', 'pedigree-graph': 'loading', 'convergence-chart': 'loading', 'lineage-chart': 'loading' },
};
window.__genealogy = hook;

const $ = <T extends Element = HTMLElement>(sel: string) => {
  const el = document.querySelector<T>(sel);
  if (!el) throw new Error(`genealogy.html lacks ${sel}`);
  return el;
};
const byTestId = <T extends Element = HTMLElement>(id: string) => $<T>(`[data-testid="${id}"]`);
const bind = (name: string) => $(`[data-bind="${name}"]`);

const errorBox = byTestId('genealogy-error');
const loading = byTestId('genealogy-loading');
const tooltip = new Tooltip();

function fail(message: string): void {
  hook.state = 'error';
  hook.error = message;
  errorBox.textContent = message;
  errorBox.hidden = false;
  loading.hidden = true;
  byTestId('charts').hidden = true;
  byTestId('controls').hidden = true;
  document.body.dataset.state = 'error';
}

const messageOf = (e: unknown) => (e instanceof ApiError || e instanceof Error ? e.message : String(e));

function setPanel(name: PanelName, state: PanelState, message?: string): void {
  hook.panels[name] = state;
  const host = byTestId(name);
  host.dataset.state = state;
  if (state === 'loading' && !host.querySelector('svg')) {
    host.replaceChildren(Object.assign(document.createElement('div'), { className: 'panel-loading', textContent: 'loading…' }));
  }
  if (state === 'error' || (state === 'empty' && message)) {
    const div = document.createElement('div');
    div.className = state === 'error' ? 'panel-error' : 'panel-empty';
    div.dataset.testid = state === 'error' ? 'panel-error' : 'panel-empty';
    div.setAttribute('role', state === 'error' ? 'alert' : 'status');
    div.textContent = message ?? '';
    host.replaceChildren(div);
  }
  const states = Object.values(hook.panels);
  if (hook.state !== 'error' && states.every((s) => s !== 'loading')) {
    hook.state = 'ready';
    document.body.dataset.state = 'ready';
  }
}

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
  const viewer = (id: number) => new URL(viewerHref(runId, id), document.baseURI).href;

  const run: RunDto | null = await getRun(runId).catch(() => null);
  const excerpt = run !== null && galleryNoteOf(run.note) !== null;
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

  // --- the scatter: generation k, with its contributions -------------------------------------
  const generationCache = new Map<number, Promise<CreatureSummaryDto[]>>();
  const contributionCache = new Map<string, Promise<ContributionsDto>>();
  const contributions = (k: number, m: Measure) => {
    const key = `${k}:${m}`;
    let p = contributionCache.get(key);
    if (!p) {
      p = getContributions(creature.id, k, m);
      p.catch(() => contributionCache.delete(key));
      contributionCache.set(key, p);
    }
    return p;
  };
  const generationOf = (k: number) => {
    let p = generationCache.get(k);
    if (!p) {
      p = getGeneration(runId, k);
      p.catch(() => generationCache.delete(k));
      generationCache.set(k, p);
    }
    return p;
  };
  const showOthers = byTestId<HTMLInputElement>('show-others');
  const logX = byTestId<HTMLInputElement>('log-x');
  let scatterData: { points: ScatterPoint[]; k: number; measure: Measure } | null = null;
  let scatterSeq = 0;
  const drawScatter = () => {
    if (!scatterData) return;
    const host = byTestId('scatter');
    renderScatter(host, scatterData.points, {
      creatureId: creature.id,
      k: scatterData.k,
      creatureGeneration: g,
      measure: scatterData.measure,
      showOthers: showOthers.checked,
      logX: logX.checked,
      href: viewer,
      tooltip,
    });
  };
  const loadScatter = async () => {
    const seq = ++scatterSeq;
    bind('k').textContent = String(kOf());
    if (g === 0) {
      scatterData = null;
      byTestId('scatter-summary').textContent = '';
      setPanel('scatter', 'empty', `Creature #${creature.id} is in generation 0: it has no ancestors.`);
      return;
    }
    setPanel('scatter', 'loading');
    const k = kOf();
    const m = view.measure;
    try {
      const [c, members] = await Promise.all([contributions(k, m), generationOf(k)]);
      if (seq !== scatterSeq) return;
      const share = new Map(c.ancestors.map((a) => [a.id, a.contribution]));
      const points: ScatterPoint[] = members.map((x) => ({
        id: x.id,
        generation: x.generation,
        fitness: x.fitness,
        contribution: share.get(x.id) ?? 0,
        operator: x.operator,
        elite: x.elite,
      }));
      // an ancestor from an earlier generation standing in generation k's slots (a skipped generation)
      const here = new Set(members.map((x) => x.id));
      for (const a of c.ancestors) {
        if (!here.has(a.id)) points.push({ id: a.id, generation: null, fitness: a.fitness ?? NaN, contribution: a.contribution, operator: null, elite: false });
      }
      scatterData = { points, k, measure: m };
      drawScatter();
      const top = c.ancestors[0];
      const bestOfK = members.reduce<CreatureSummaryDto | null>((b, x) => (b === null || x.fitness > b.fitness ? x : b), null);
      // a gallery run holds only featured creatures and their ancestors: say so rather than imply a whole generation
      const kept = excerpt ? ' kept in this gallery excerpt' : '';
      const parts = [`${c.ancestors.length} of the ${members.length} creatures of generation ${k}${kept} ${c.ancestors.length === 1 ? 'is an ancestor' : 'are ancestors'} of #${creature.id}`];
      const sameAsTop = top && bestOfK && top.id === bestOfK.id;
      if (top) parts.push(`the largest, #${top.id}${sameAsTop ? ` (also the best of generation ${k})` : ''}, contributes ${percent(top.contribution)}`);
      if (bestOfK && !sameAsTop) parts.push(`the best of generation ${k}, #${bestOfK.id}, ${share.has(bestOfK.id) ? `contributes ${percent(share.get(bestOfK.id)!)}` : 'contributes nothing'}`);
      byTestId('scatter-summary').textContent = parts.join('; ') + '.';
      setPanel('scatter', 'ready');
    } catch (e) {
      if (seq !== scatterSeq) return;
      scatterData = null;
      byTestId('scatter-summary').textContent = '';
      setPanel('scatter', 'error', `Could not load the ancestors in generation ${k}: ${messageOf(e)}`);
    }
  };

  // --- the pedigree graph -------------------------------------------------------------------
  let graphData: { graph: PedigreeGraphDto; contribution: Map<number, number>; measure: Measure } | null = null;
  let graphHandle: GraphHandle | null = null;
  let graphSeq = 0;
  const drawGraph = () => {
    if (!graphData) return;
    const host = byTestId('pedigree-graph');
    graphHandle = renderPedigreeGraph(host, graphData.graph, { contribution: graphData.contribution, measure: graphData.measure, href: viewer, tooltip });
  };
  const loadGraph = async () => {
    const seq = ++graphSeq;
    setPanel('pedigree-graph', 'loading');
    const depth = g === 0 ? 0 : depthOf();
    const m = view.measure;
    try {
      const graph = await getPedigree(creature.id, depth);
      if (seq !== graphSeq) return;
      if (graph.nodes.length > MAX_GRAPH_NODES) {
        graphData = null;
        byTestId('pedigree-summary').textContent = '';
        setPanel('pedigree-graph', 'empty', `${graph.nodes.length.toLocaleString('en-US')} creatures are too many to draw: choose a smaller depth (at most ${MAX_GRAPH_NODES.toLocaleString('en-US')} creatures).`);
        return;
      }
      const levels = [...new Set(graph.nodes.map((n) => n.generation))].filter((j) => j < g);
      const maps = await mapLimit(levels, 4, (j) => contributions(j, m));
      if (seq !== graphSeq) return;
      const contribution = new Map<number, number>([[creature.id, 1]]);
      const levelOf = new Map(levels.map((j, i) => [j, new Map(maps[i].ancestors.map((a) => [a.id, a.contribution]))]));
      for (const n of graph.nodes) if (n.id !== creature.id) contribution.set(n.id, levelOf.get(n.generation)?.get(n.id) ?? 0);
      graphData = { graph, contribution, measure: m };
      drawGraph();
      const gens = d3.extent(graph.nodes, (n) => n.generation) as [number, number];
      const fit = d3.extent(graph.nodes, (n) => n.fitness) as [number, number];
      byTestId('pedigree-summary').textContent =
        g === 0
          ? `#${creature.id} is a generation-0 creature: it has no parents.`
          : `${graph.nodes.length} creatures and ${graph.edges.length} parent links from generation ${gens[0]} to ${gens[1]}; an ancestor reached along several lines of descent is drawn once.`;
      const colour = scoreColour(fit);
      bind('score-gradient').style.background = `linear-gradient(90deg, ${d3.range(0, 1.0001, 0.125).map((t) => colour(fit[0] + t * (fit[1] - fit[0]))).join(', ')})`;
      bind('score-range').textContent = `(${score(fit[0])} to ${score(fit[1])})`;
      setPanel('pedigree-graph', 'ready');
    } catch (e) {
      if (seq !== graphSeq) return;
      graphData = null;
      byTestId('pedigree-summary').textContent = '';
      setPanel('pedigree-graph', 'error', `Could not load the pedigree: ${messageOf(e)}`);
    }
  };
  byTestId('graph-fit').addEventListener('click', () => graphHandle?.fit());
  byTestId('graph-zoom-in').addEventListener('click', () => graphHandle?.zoomBy(1.5));
  byTestId('graph-zoom-out').addEventListener('click', () => graphHandle?.zoomBy(1 / 1.5));

  // --- convergence and lineages (one request, two charts) ------------------------------------
  let convergenceData: ConvergenceDto | null = null;
  let convergenceSeq = 0;
  const drawConvergence = () => {
    if (!convergenceData) return;
    const data = convergenceData;
    const highlightGeneration = data.points.some((p) => p.id === creature.id) ? g : null;
    renderConvergence(byTestId('convergence-chart'), data, { highlightGeneration, href: viewer, tooltip });
    const series = renderLineage(byTestId('lineage-chart'), data, { highlightGeneration, href: viewer, tooltip });
    const named = series.filter((s) => s.key !== OTHER).length;
    bind('lineage-legend').replaceChildren(lineageLegend(series, viewer, Math.max(0, data.lineages.length - named)));
  };
  const loadConvergence = async () => {
    const seq = ++convergenceSeq;
    setPanel('convergence-chart', 'loading');
    setPanel('lineage-chart', 'loading');
    try {
      const data = await getConvergence(runId, view.measure);
      if (seq !== convergenceSeq) return;
      convergenceData = data;
      bind('convergence-legend').replaceChildren(convergenceLegend());
      drawConvergence();
      const last = data.points.at(-1);
      const mine = data.points.find((p) => p.id === creature.id);
      const founders = run && typeof run.params === 'object' && run.params !== null ? (run.params as { population?: number }).population : undefined;
      const parts: string[] = [];
      if (last) parts.push(`the best of generation ${last.generation}, #${last.id}, descends from ${last.contributors}${founders ? ` of the ${founders}` : ''} generation-0 creatures, worth ${effective(last.effective)} equal founders`);
      if (mine && mine !== last) parts.push(`#${creature.id} (best of generation ${mine.generation}) from ${mine.contributors}, worth ${effective(mine.effective)}`);
      if (data.identical.length) parts.push(`${data.identical.length} group${data.identical.length > 1 ? 's' : ''} of generations whose bests share the identical mix`);
      byTestId('convergence-summary').textContent = parts.length ? capitalise(parts.join('; ')) + '.' : '';
      const top = data.lineages[0];
      const share = (id: number) => (last?.mix.find((x) => x.id === id)?.share ?? 0);
      byTestId('lineage-summary').textContent =
        last && top !== undefined
          ? `${data.lineages.length} generation-0 lineage${data.lineages.length === 1 ? ' appears' : 's appear'} in the bests; founder #${top} has the largest share overall (${percent(share(top))} of the best of generation ${last.generation}).`
          : '';
      setPanel('convergence-chart', data.points.length ? 'ready' : 'empty');
      setPanel('lineage-chart', data.points.length ? 'ready' : 'empty');
    } catch (e) {
      if (seq !== convergenceSeq) return;
      convergenceData = null;
      const message = `Could not load the convergence of run ${runId}: ${messageOf(e)}`;
      setPanel('convergence-chart', 'error', message);
      setPanel('lineage-chart', 'error', message);
    }
  };

  kSelect.addEventListener('change', () => {
    view.k = Number(kSelect.value) === 0 ? null : Number(kSelect.value);
    syncAddress();
    void loadScatter();
  });
  depthSelect.addEventListener('change', () => {
    const d = Number(depthSelect.value);
    view.depth = d === Math.min(PEDIGREE_DEPTH_DEFAULT, maxDepth) ? null : d;
    syncAddress();
    void loadGraph();
  });
  for (const r of Array.from(controls.querySelectorAll<HTMLInputElement>('input[name="measure"]'))) {
    r.addEventListener('change', () => {
      if (!r.checked) return;
      view.measure = r.value as Measure;
      syncAddress();
      void loadScatter();
      void loadGraph();
      void loadConvergence();
    });
  }
  showOthers.addEventListener('change', drawScatter);
  logX.addEventListener('change', () => {
    showOthers.disabled = logX.checked;
    drawScatter();
  });

  // redraw at the new width (the charts are drawn to their panel's size)
  let lastWidth = byTestId('charts').clientWidth;
  let timer: ReturnType<typeof setTimeout> | undefined;
  new ResizeObserver(() => {
    const w = byTestId('charts').clientWidth;
    if (Math.abs(w - lastWidth) < 8) return;
    lastWidth = w;
    clearTimeout(timer);
    timer = setTimeout(() => {
      drawScatter();
      drawGraph();
      drawConvergence();
    }, 120);
  }).observe(byTestId('charts'));

  await Promise.all([loadScatter(), loadGraph(), loadConvergence()]);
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
  viewer.href = viewerHref(c.runId, c.id);
  viewer.textContent = 'open in the viewer';
  viewer.dataset.testid = 'open-viewer';
  const dashboard = document.createElement('a');
  dashboard.href = `./?run=${c.runId}`;
  dashboard.textContent = 'run in the dashboard';
  const csv = document.createElement('a');
  csv.href = `api/runs/${c.runId}/phylogeny`;
  csv.textContent = 'phylogeny CSV (ALife)';
  csv.title = 'every creature of the run and its parents, in the ALife data standard’s phylogeny format';
  links.replaceChildren(viewer, dashboard, csv);
}

const capitalise = (s: string) => s.charAt(0).toUpperCase() + s.slice(1);

/** f over the items, at most `limit` at a time, results in order. */
async function mapLimit<T, R>(items: readonly T[], limit: number, f: (t: T) => Promise<R>): Promise<R[]> {
  const out = new Array<R>(items.length);
  let next = 0;
  await Promise.all(
    Array.from({ length: Math.min(limit, items.length) }, async () => {
      while (next < items.length) {
        const i = next++;
        out[i] = await f(items[i]);
      }
    }),
  );
  return out;
}

main().catch((e) => fail(`The genealogy page failed: ${messageOf(e)}`));
