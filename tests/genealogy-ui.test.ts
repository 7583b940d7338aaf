/**
 * The genealogy page (client/genealogy.html) in headless Chromium, served by
 * the real server (server/app.ts) from a client built by server/build-client.ts,
 * on a small finished run: the charts draw what the API answers (one dot per
 * creature of the generation, one node per creature of the pedigree), follow
 * the controls, link to the viewer, and explain bad addresses.
 */
import { join } from 'node:path';
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createServer, type UprightServer } from '../server/app.ts';
import { Archive } from '../server/archive.ts';
import { builtClient } from './helpers/client-build.ts';
import { InlineEvaluator } from '../server/evaluator.ts';
import { evolve } from '../server/evolve.ts';
import { loadNodeKernel } from '../server/node-engine.ts';
import { presetParams } from '../shared/evolution.ts';
import { Pedigree, type PedigreeRow } from '../shared/genealogy.ts';
import { contributionsSchema, convergenceSchema, pedigreeGraphSchema } from '../shared/genealogy-api.ts';
import { crossings, layoutPedigree } from '../client/genealogy/layout.ts';
import { viewerPath } from '../client/common/links.ts';
import { parseTarget, parseView, viewSearch } from '../client/genealogy/route.ts';
import { percent, slots } from '../client/genealogy/format.ts';
import { chromiumAvailable, collectPageErrors, launchChromium } from './helpers/browser.ts';
import { tempDir } from './helpers/server.ts';

const GENERATIONS = 3;
const POPULATION = 6;
const tmp = tempDir('upright-genealogy-ui-');
let server: UprightServer;
let browser: Browser;
let base: string;
let runId: number;
let rows: PedigreeRow[];
/** The best creature of the last generation (the run's best is picked by ?run=). */
let best: number;
let runBest: number;

const api = async (path: string) => {
  const r = await fetch(base + path);
  if (!r.ok) throw new Error(`${path}: ${r.status} ${await r.text()}`);
  return r.json();
};
const ready = (page: Page) => page.waitForFunction(() => window.__genealogy?.state !== 'loading', null, { timeout: 30_000 });

async function open(path: string): Promise<{ page: Page; errors: string[] }> {
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  const errors = collectPageErrors(page);
  await page.goto(base + path);
  await ready(page);
  return { page, errors };
}

beforeAll(async () => {
  const db = join(tmp.dir, 'genealogy.db');
  const makeRun = async () => {
    const archive = Archive.open(db);
    try {
      const params = presetParams('quick', { population: POPULATION, elite: 1, generations: GENERATIONS });
      runId = archive.createRun({ preset: 'quick', seed: 11, params }).id;
      await evolve({ archive, evaluator: new InlineEvaluator(), kernel: await loadNodeKernel(), runId });
      rows = archive.pedigree(runId);
      const stats = archive.generationStats(runId);
      best = stats.find((s) => s.generation === GENERATIONS)!.bestCreatureId!;
      runBest = stats.reduce((a, b) => (b.best > a.best ? b : a)).bestCreatureId!;
    } finally {
      archive.close();
    }
  };
  const [clientDir] = await Promise.all([builtClient(), makeRun()]);
  server = await createServer({ db, port: 0, clientDir, evaluator: new InlineEvaluator(), resume: false });
  base = server.url;
  if (chromiumAvailable()) browser = await launchChromium();
}, 180_000);

afterAll(async () => {
  await browser?.close();
  await server?.close();
  tmp.remove();
});

describe.skipIf(!chromiumAvailable())('the genealogy page', () => {
  it('draws the scatter, the pedigree graph, the convergence and the lineages of a creature', async () => {
    const { page, errors } = await open(`/genealogy.html?creature=${best}`);
    expect(await page.evaluate(() => window.__genealogy)).toMatchObject({ state: 'ready', creatureId: best, runId, error: null });
    expect(await page.locator('[data-testid="genealogy-error"]').isHidden()).toBe(true);

    // scatter: one dot per creature of generation 0, filled for the ancestors
    const c = contributionsSchema.parse(await api(`/api/creatures/${best}/contributions?generation=0`));
    const scatter = page.locator('[data-testid="scatter"]');
    expect(await scatter.getAttribute('data-state')).toBe('ready');
    expect(await scatter.locator('svg circle').count()).toBe(POPULATION);
    const ancestors = scatter.locator('svg a[data-kind="ancestor"]');
    expect(await ancestors.count()).toBe(c.ancestors.length);
    expect(await scatter.locator('svg a[data-kind="other"]').count()).toBe(POPULATION - c.ancestors.length);
    const shown = (await ancestors.evaluateAll((els) => els.map((e) => Number(e.getAttribute('data-creature-id'))))).sort((a, b) => a - b);
    expect(shown).toEqual(c.ancestors.map((a) => a.id).sort((a, b) => a - b));

    // pedigree graph: every node and edge of the API's graph at the default depth (min(4, g))
    const graph = pedigreeGraphSchema.parse(await api(`/api/creatures/${best}/pedigree?depth=${Math.min(4, GENERATIONS)}`));
    const nodes = page.locator('[data-testid="pedigree-graph"] svg a.node');
    expect(await nodes.count()).toBe(graph.nodes.length);
    expect(await page.locator('[data-testid="pedigree-graph"] svg path.edge').count()).toBe(graph.edges.length);
    const drawn = await nodes.evaluateAll((els) => els.map((e) => [Number(e.getAttribute('data-creature-id')), Number(e.getAttribute('data-contribution'))]));
    const pedigree = new Pedigree(rows);
    for (const [id, share] of drawn) {
      const gen = rows.find((r) => r.id === id)!.generation;
      expect(share).toBe(pedigree.contributions(best, gen, 'pedigree').get(id));
    }

    // convergence: a contributors and an effective marker per generation ≥ 1; lineages: bars stacking to 100%
    const conv = convergenceSchema.parse(await api(`/api/runs/${runId}/convergence`));
    expect(await page.locator('[data-testid="convergence-chart"] svg circle.marker.contributors').count()).toBe(conv.points.length);
    expect(await page.locator('[data-testid="convergence-chart"] svg circle.marker.effective').count()).toBe(conv.points.length);
    const segments = await page.locator('[data-testid="lineage-chart"] svg rect.segment').count();
    expect(segments).toBe(conv.points.reduce((s, p) => s + p.mix.length, 0));
    expect(errors).toEqual([]);
    await page.close();
  });

  it('follows the ancestral generation and the measure, and keeps them in the address', async () => {
    const { page, errors } = await open(`/genealogy.html?creature=${best}`);
    await page.selectOption('[data-testid="k-select"]', String(GENERATIONS - 1));
    await page.waitForFunction(() => document.querySelector('[data-testid="scatter"]')?.getAttribute('data-state') === 'ready' && document.querySelector('h2 [data-bind="k"]')?.textContent === '2');
    const k2 = contributionsSchema.parse(await api(`/api/creatures/${best}/contributions?generation=${GENERATIONS - 1}`));
    await expect.poll(() => page.locator('[data-testid="scatter"] svg a[data-kind="ancestor"]').count()).toBe(k2.ancestors.length);
    expect(new URL(page.url()).searchParams.get('k')).toBe(String(GENERATIONS - 1));

    await page.check('input[name="measure"][value="genetic"]');
    await page.waitForFunction(() => Object.values(window.__genealogy.panels).every((s) => s === 'ready'));
    expect(new URL(page.url()).searchParams.get('measure')).toBe('genetic');
    const genetic = contributionsSchema.parse(await api(`/api/creatures/${best}/contributions?generation=${GENERATIONS - 1}&measure=genetic`));
    await expect.poll(() => page.locator('[data-testid="scatter"] svg a[data-kind="ancestor"]').count()).toBe(genetic.ancestors.length);
    const drawn = await page
      .locator(`[data-testid="pedigree-graph"] svg a.node[data-generation="${GENERATIONS - 1}"]`)
      .evaluateAll((els) => els.map((e) => [Number(e.getAttribute('data-creature-id')), Number(e.getAttribute('data-contribution'))] as const));
    // an ancestor that gave no genes has no genetic share (and is not in the API's map)
    expect(new Map(drawn.filter(([, share]) => share > 0))).toEqual(new Map(genetic.ancestors.map((a) => [a.id, a.contribution])));

    // a reload keeps the view
    await page.reload();
    await ready(page);
    expect(await page.inputValue('[data-testid="k-select"]')).toBe(String(GENERATIONS - 1));
    expect(await page.isChecked('input[name="measure"][value="genetic"]')).toBe(true);
    expect(errors).toEqual([]);
    await page.close();
  });

  it('shows a tooltip with score and operator on hover, and opens an ancestor in the viewer on click', async () => {
    const { page, errors } = await open(`/genealogy.html?creature=${best}`);
    const ancestor = rows.find((r) => r.id === best)!.parentA!;
    const node = page.locator(`[data-testid="pedigree-graph"] svg a.node[data-creature-id="${ancestor}"]`);
    await node.hover();
    const tip = page.locator('[data-testid="tooltip"]');
    await expect.poll(() => tip.isVisible()).toBe(true);
    const text = await tip.innerText();
    expect(text).toContain(`creature #${ancestor}`);
    expect(text).toMatch(/score\s+-?\d/);
    expect(text).toContain('made by');
    await Promise.all([page.waitForURL((u) => u.pathname === `/c/${runId}/${ancestor}`, { timeout: 15_000 }), node.click()]);
    expect(new URL(page.url()).pathname).toBe(`/c/${runId}/${ancestor}`);
    // the viewer page is what the server serves there
    await page.waitForSelector('[data-testid="viewer-canvas"]', { state: 'attached', timeout: 15_000 });
    expect(errors.filter((e) => e.includes('genealogy'))).toEqual([]);
    await page.close();
  });

  it('opens the best creature of a run with ?run=', async () => {
    const { page, errors } = await open(`/genealogy.html?run=${runId}`);
    expect(await page.evaluate(() => window.__genealogy)).toMatchObject({ state: 'ready', creatureId: runBest, runId });
    expect(await page.locator('[data-testid="pedigree-graph"] svg a.node.self').getAttribute('data-creature-id')).toBe(String(runBest));
    expect(errors).toEqual([]);
    await page.close();
  });

  it('explains unknown ids and malformed addresses in data-testid="genealogy-error"', async () => {
    const unknown = Math.max(...rows.map((r) => r.id)) + 1000;
    const cases: [string, RegExp][] = [
      [`/genealogy.html?creature=${unknown}`, new RegExp(`No creature with id ${unknown}`)],
      [`/genealogy.html?run=${runId + 50}`, new RegExp(`No run with id ${runId + 50}`)],
      [`/genealogy.html?creature=abc`, /creature must be a positive whole number/],
      [`/genealogy.html?creature=${best}&run=${runId + 1}`, new RegExp(`belongs to run ${runId}, not to run ${runId + 1}`)],
      [`/genealogy.html`, /Which creature\?/],
    ];
    const page = await browser.newPage();
    for (const [path, message] of cases) {
      await page.goto(base + path);
      await ready(page);
      const box = page.locator('[data-testid="genealogy-error"]');
      expect(await box.isVisible(), path).toBe(true);
      expect(await box.innerText(), path).toMatch(message);
      expect(await page.locator('[data-testid="charts"]').isHidden(), path).toBe(true);
    }
    await page.close();
  });

  it('says so, in the charts, for a generation-0 creature', async () => {
    const founder = rows.find((r) => r.generation === 0)!.id;
    const { page, errors } = await open(`/genealogy.html?creature=${founder}`);
    expect(await page.evaluate(() => window.__genealogy.state)).toBe('ready');
    expect(await page.locator('[data-testid="scatter"] [data-testid="panel-empty"]').innerText()).toMatch(/generation 0: it has no ancestors/);
    expect(await page.locator('[data-testid="pedigree-graph"] svg a.node').count()).toBe(1);
    expect(errors).toEqual([]);
    await page.close();
  });
});

describe('the page’s pure parts', () => {
  it('reads the address', () => {
    expect(parseTarget('?creature=12')).toEqual({ kind: 'creature', creatureId: 12, runId: null });
    expect(parseTarget('?creature=12&run=3')).toEqual({ kind: 'creature', creatureId: 12, runId: 3 });
    expect(parseTarget('?run=3')).toEqual({ kind: 'run', runId: 3 });
    expect(parseTarget('')).toEqual({ kind: 'none' });
    for (const bad of ['?creature=0', '?creature=-1', '?creature=1.5', '?creature=x', '?run=abc', '?creature=1&run=0']) expect(parseTarget(bad).kind, bad).toBe('bad');
    expect(parseView('?k=2&measure=genetic&depth=7')).toEqual({ k: 2, measure: 'genetic', depth: 7 });
    expect(parseView('?k=x&measure=nope&depth=999')).toEqual({ k: null, measure: 'pedigree', depth: 50 });
    expect(viewSearch(5, { k: null, measure: 'pedigree', depth: null })).toBe('?creature=5');
    expect(viewSearch(5, { k: 1, measure: 'genetic', depth: 3 })).toBe('?creature=5&k=1&measure=genetic&depth=3');
    expect(viewerPath(2, 40)).toBe('c/2/40');
  });

  it('formats shares as percentages and slots', () => {
    expect(percent(0.375)).toBe('37.5%');
    expect(percent(1)).toBe('100%');
    expect(percent(1 / 256)).toBe('0.39%');
    expect(slots(0.375, 3)).toBe('3 of 8 ancestor slots');
    expect(slots(0.3, 3)).toBeNull();
  });

  it('lays a pedigree out in generation columns with few crossings, deterministically', () => {
    const pedigree = new Pedigree(rows);
    const g = pedigree.graph(best, GENERATIONS);
    const weight = (id: number) => pedigree.contributions(best, rows.find((r) => r.id === id)!.generation, 'pedigree').get(id) ?? 0;
    const a = layoutPedigree(g.nodes, g.edges, weight);
    expect(a.placed.size).toBe(g.nodes.length);
    expect(a.generations).toEqual([...new Set(g.nodes.map((n) => n.generation))].sort((x, y) => x - y));
    for (const n of g.nodes) expect(a.generations[a.placed.get(n.id)!.col]).toBe(n.generation);
    expect(layoutPedigree(g.nodes, g.edges, weight)).toEqual(a);
    // a crossing that a reordering removes: a1→b2, a2→b1
    const x = layoutPedigree(
      [
        { id: 1, generation: 0 },
        { id: 2, generation: 0 },
        { id: 3, generation: 1 },
        { id: 4, generation: 1 },
        { id: 5, generation: 2 },
      ],
      [
        { child: 5, parent: 3 },
        { child: 5, parent: 4 },
        { child: 3, parent: 2 },
        { child: 4, parent: 1 },
      ],
    );
    expect(crossings(x, [{ child: 3, parent: 2 }, { child: 4, parent: 1 }])).toBe(0);
  });
});
