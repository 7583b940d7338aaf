/**
 * Pieces of the dashboard and the genealogy page in headless Chromium, fed
 * made-up data (tests/browser/parts-entry.ts): what they draw for cases an
 * evolution reaches only by chance. No WebGL, no server.
 */
import { fileURLToPath } from 'node:url';
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { GenerationStatsDto, RunDto } from '../shared/api.ts';
import type { PedigreeGraphDto } from '../shared/genealogy-api.ts';
import { presetParams } from '../shared/evolution.ts';
import { type StaticServer, bundleForBrowser, chromiumAvailable, collectPageErrors, launchChromium, serveStatic } from './helpers/browser.ts';

const ENTRY = fileURLToPath(new URL('./browser/parts-entry.ts', import.meta.url));
const SKIP = process.env.UPRIGHT_SKIP_BROWSER === '1' || !chromiumAvailable();

describe.skipIf(SKIP)('dashboard and genealogy parts', () => {
  let browser: Browser;
  let server: StaticServer;
  let page: Page;
  let errors: string[];

  beforeAll(async () => {
    const [bundle, b] = await Promise.all([bundleForBrowser(ENTRY), launchChromium()]);
    browser = b;
    server = await serveStatic({
      '/index.html': { type: 'text/html; charset=utf-8', body: '<!doctype html><meta charset="utf-8"><title>parts</title><div id="host" style="width: 900px"></div><script type="module" src="/app.js"></script>' },
      '/app.js': { type: 'text/javascript; charset=utf-8', body: bundle },
    });
    page = await browser.newPage();
    errors = collectPageErrors(page);
    await page.goto(`${server.url}/`);
    await page.waitForFunction(() => window.parts !== undefined, undefined, { timeout: 30_000 });
  }, 60_000);

  afterAll(async () => {
    await browser?.close();
    await server?.close();
  });

  const stats = (best: number[]): GenerationStatsDto[] =>
    best.map((b, g) => ({ generation: g, evaluated: 10, mean: b / 2, sd: 0.1, best: b, bestCreatureId: g + 1, beta: 1, screeningTries: null, screeningMean: null, screeningSd: null, complete: true }));

  it('the score chart has a word where the best score falls from one generation to the next, and only there', async () => {
    const drops = await page.evaluate((s) => {
      const el = document.createElementNS('http://www.w3.org/2000/svg', 'svg');
      window.parts!.renderChart(el, s, 4);
      return Array.from(el.querySelectorAll('[data-testid="chart-drop"]')).map((t) => ({
        generation: t.getAttribute('data-generation'),
        text: t.firstChild?.textContent,
        title: t.querySelector('title')?.textContent,
      }));
    }, stats([1, 1.5, 1.2, 1.3, 0.9]));
    expect(drops.map((d) => d.generation)).toEqual(['2', '4']);
    expect(drops[0].text).toBe('↓ re-scored');
    expect(drops[0].title).toMatch(/below generation 1's 1\.5: every generation scores its creatures afresh, elites too, under a longer evaluation and a larger damage weight μ/);
    expect(errors.filter((e) => !/Failed to load resource/.test(e))).toEqual([]); // the favicon
  });

  it('the runs list counts generations done of 0–G, as the run\'s progress line does', async () => {
    const run = (over: Partial<RunDto>): RunDto => ({
      id: 1, preset: 'quick', seed: 1, status: 'running', generation: 0, createdAt: '2026-01-01T00:00:00Z', updatedAt: '2026-01-01T00:00:00Z', note: null,
      params: presetParams('quick'), ...over,
    });
    const cells = await page.evaluate((runs) => {
      const el = document.createElement('div');
      window.parts!.renderRunsList(el, runs, null, () => {});
      return Array.from(el.querySelectorAll('[data-testid="run-generations"]')).map((td) => [td.textContent, td.getAttribute('title')]);
    }, [
      run({ id: 3, generation: 0, generationsDone: 0 }), // generation 0 under way: once "0 / 3"
      run({ id: 2, generation: 2, generationsDone: 2, status: 'paused' }),
      run({ id: 1, status: 'finished', generation: 10, generationsDone: 11, params: presetParams('quick', { generations: 10 }) }), // once "10 / 10"
    ]);
    expect(cells).toEqual([
      ['0 / 4', '0 of 4 generations done (0–3)'],
      ['2 / 4', '2 of 4 generations done (0–3)'],
      ['11 / 11', '11 of 11 generations done (0–10)'],
    ]);
  });

  it('a crossover of a creature with itself is drawn with the two-parent line, and its tooltip names the parent twice', async () => {
    const graph: PedigreeGraphDto = {
      creature: 4,
      runId: 1,
      depth: 1,
      nodes: [
        { id: 4, generation: 1, fitness: 2, operator: 'crossover', elite: false }, // parents 1 and 1
        { id: 5, generation: 1, fitness: 1, operator: 'mutate-a', elite: false }, // a copy of 2
        { id: 6, generation: 1, fitness: 1, operator: 'crossover', elite: false }, // parents 2 and 3
        { id: 1, generation: 0, fitness: 1, operator: 'random', elite: false },
        { id: 2, generation: 0, fitness: 1, operator: 'random', elite: false },
        { id: 3, generation: 0, fitness: 1, operator: 'random', elite: false },
      ],
      edges: [
        { child: 4, parent: 1, share: 1 },
        { child: 5, parent: 2, share: 1 },
        { child: 6, parent: 2, share: 0.5 },
        { child: 6, parent: 3, share: 0.5 },
      ],
    };
    const drawn = await page.evaluate(async (g) => {
      const host = document.getElementById('host')!;
      const tooltip = new window.parts!.Tooltip();
      window.parts!.renderPedigreeGraph(host, g, { contribution: new Map(g.nodes.map((n) => [n.id, 0.5])), measure: 'pedigree', href: (id) => `#${id}`, tooltip });
      const classes = Array.from(host.querySelectorAll('path.edge')).map((p) => (p as SVGPathElement & { __data__: { child: number; parent: number } }).__data__).map((e, i) => [`${e.child}←${e.parent}`, host.querySelectorAll('path.edge')[i].getAttribute('class')]);
      const node = host.querySelector('[data-creature-id="4"]')!;
      node.dispatchEvent(new PointerEvent('pointerenter', { clientX: 10, clientY: 10 }));
      await new Promise((r) => requestAnimationFrame(r));
      return { classes, tip: tooltip.el.textContent };
    }, graph);
    expect(Object.fromEntries(drawn.classes)).toEqual({ '4←1': 'edge pair selfed', '5←2': 'edge single', '6←2': 'edge pair', '6←3': 'edge pair' });
    expect(drawn.tip).toMatch(/crossover/);
    expect(drawn.tip).toMatch(/parents#1 twice \(with itself\)/);
    expect(errors.filter((e) => !/Failed to load resource/.test(e))).toEqual([]); // the favicon
  });
});
