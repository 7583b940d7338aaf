/**
 * The gallery in headless Chromium against the real server and the built
 * client: a server started on a new archive with a gallery file lists its
 * runs with a badge and their titles, opens the first one like any finished
 * run (chart, best creatures, links), its featured creature replays to
 * `verified` in the viewer, and its genealogy page loads every panel.
 * Needs a Chromium ($CHROMIUM_PATH or /usr/bin/chromium); UPRIGHT_SKIP_BROWSER=1 skips.
 */
import { mkdirSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import type { Browser } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createServer, type UprightServer } from '../server/app.ts';
import { Archive } from '../server/archive.ts';
import { builtClient } from './helpers/client-build.ts';
import { InlineEvaluator } from '../server/evaluator.ts';
import { evolve } from '../server/evolve.ts';
import { buildGallery } from '../server/gallery.ts';
import { loadNodeKernel } from '../server/node-engine.ts';
import { presetParams } from '../shared/evolution.ts';
import { chromiumAvailable, collectPageErrors, drawnPictures } from './helpers/browser.ts';
import { call } from './helpers/server.ts';
import { launchWebGLChromium, viewerState } from './helpers/viewer-browser.ts';

const SKIP = process.env.UPRIGHT_SKIP_BROWSER === '1' || !chromiumAvailable();
mkdirSync(join(__dirname, 'tmp'), { recursive: true });
const tmp = { dir: mkdtempSync(join(__dirname, 'tmp', 'gallery-ui-')) };
let server: UprightServer;
let browser: Browser;

/** Page errors, less the event stream the page closes itself and the gait classes still loading when the page is left. */
const unexpected = (errors: string[]) => errors.filter((e) => !/\/api\/(runs\/\d+\/events|creatures\/\d+\/gait) net::ERR_ABORTED/.test(e));

describe.skipIf(SKIP)('the gallery in the dashboard', () => {
  beforeAll(async () => {
    const built = builtClient();
    const source = Archive.open(join(tmp.dir, 'source.db'));
    try {
      const a = source.createRun({ preset: 'quick', seed: 3, params: presetParams('quick', { population: 6, elite: 1, generations: 2 }) }).id;
      const b = source.createRun({ preset: 'quick', seed: 5, params: presetParams('quick', { population: 4, elite: 1, generations: 1 }) }).id;
      const kernel = await loadNodeKernel();
      for (const runId of [a, b]) await evolve({ archive: source, evaluator: new InlineEvaluator(), kernel, runId });
      const gallery = buildGallery(source, [{ runId: a, title: 'The tiny walker', description: 'Two generations of six.' }, { runId: b, title: 'The tinier one' }], { top: 3 });
      writeFileSync(join(tmp.dir, 'gallery.json'), JSON.stringify(gallery));
    } finally {
      source.close();
    }
    const clientDir = await built;
    server = await createServer({ db: join(tmp.dir, 'app.db'), port: 0, evaluator: new InlineEvaluator(), clientDir, gallery: join(tmp.dir, 'gallery.json'), log: () => {} });
    browser = await launchWebGLChromium();
  }, 240_000);

  afterAll(async () => {
    await browser?.close();
    await server?.close();
    rmSync(tmp.dir, { recursive: true, force: true });
  });

  it('lists the gallery runs, opens one like a finished run, replays its best creature to verified and traces its genealogy', async () => {
    const page = await browser.newPage({ viewport: { width: 1280, height: 1000 } });
    const errors = collectPageErrors(page);
    page.on('response', (r) => {
      if (r.status() >= 400) errors.push(`${r.status()} ${r.url()}`);
    });
    await page.goto(`${server.url}/`);

    const rows = page.locator('[data-testid="run-row"][data-gallery]');
    await expect.poll(() => rows.count()).toBe(2);
    expect(await page.getByTestId('gallery-badge').count()).toBe(2);
    expect(await page.getByTestId('run-title').allTextContents()).toEqual(['The tiny walker', 'The tinier one']);

    // the dashboard opens the newest run: the file's first
    const [first] = (await call(server.url, 'GET', '/api/runs')).body as { id: number }[];
    await page.locator(`[data-testid="run-view"][data-run-id="${first.id}"][data-status="finished"]`).waitFor();
    expect(await page.locator('[data-testid="run-view"] h2').textContent()).toBe(`Run #${first.id} · The tiny walker`);
    expect(await page.getByTestId('gallery-intro').textContent()).toMatch(/Two generations of six\..*not the whole run/);
    expect(await page.getByTestId('run-note').isHidden()).toBe(true);
    // an excerpt is too few creatures to breed on from: no "breed on" control (the server refuses it too)
    expect(await page.getByTestId('run-extend-form').isHidden()).toBe(true);
    await expect.poll(() => page.getByTestId('chart').getAttribute('data-points')).toBe('3');
    expect(await page.getByTestId('run-progress-text').textContent()).toMatch(/^3 of 3 generations done/);
    const links = page.locator('[data-testid="best-creatures"] [data-testid="best-creature-link"]');
    await expect.poll(() => links.count()).toBe(3);
    expect(await page.locator('[data-testid="top-creatures"] tbody tr').count()).toBeGreaterThanOrEqual(3);
    // the featured creatures at a glance: a picture of each, drawn here from its replay
    for (const p of await drawnPictures(page, 'best-creatures')) expect(p.coloured, `creature ${p.creature}`).toBeGreaterThan(30);

    const stats = (await call(server.url, 'GET', `/api/runs/${first.id}/generations`)).body as { generation: number; bestCreatureId: number }[];
    const best = stats.at(-1)!.bestCreatureId;
    const link = page.locator(`[data-testid="best-creature-link"][data-generation="2"]`);
    expect(await link.getAttribute('href')).toBe(`/c/${first.id}/${best}`);
    await link.click();
    await page.waitForURL(new RegExp(`/c/${first.id}/${best}$`));
    expect(await viewerState(page)).toBe('ready');
    expect(await page.evaluate(() => window.__viewer!.finish().status)).toBe('verified');

    await page.goto(`${server.url}/genealogy.html?creature=${best}`);
    await page.waitForFunction(() => window.__genealogy?.state !== 'loading' && Object.values(window.__genealogy.panels).every((s) => s !== 'loading'), null, { timeout: 30_000 });
    expect(await page.evaluate(() => window.__genealogy)).toMatchObject({ state: 'ready', creatureId: best, runId: first.id, error: null });
    expect(Object.values(await page.evaluate(() => window.__genealogy.panels))).toEqual(['ready', 'ready', 'ready', 'ready']);
    expect(await page.getByTestId('scatter-summary').textContent()).toMatch(/of the \d+ creatures of generation 0 kept in this gallery excerpt/);
    expect(unexpected(errors)).toEqual([]);
    await page.close();
  });
});
