/**
 * The creature viewer in a Chromium with WebGL disabled (--disable-webgl
 * --disable-3d-apis), as in headless Firefox and on many locked-down
 * machines: it once showed only "needs WebGL", though replaying and checking
 * a creature is pure computation. Here it replays an archived creature and a
 * self-contained link, verifies both, shows the gait panel and its 2D plots,
 * and draws the creature flat.
 *
 * Needs a Chromium ($CHROMIUM_PATH or /usr/bin/chromium); UPRIGHT_SKIP_BROWSER=1 skips.
 */
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { type Browser, type Page, chromium } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { Archive } from '../server/archive.ts';
import { traceCreature } from '../server/trace.ts';
import { evaluationParamsFor, presetParams } from '../shared/evolution.ts';
import { encodeLinkFragment } from '../shared/links.ts';
import { randomGenome } from '../shared/random-genome.ts';
import { Rng } from '../shared/rng.ts';
import { type EvaluationResult, evaluate } from '../shared/simulate.ts';
import type { Genome } from '../shared/genome.ts';
import type { EvaluationParams } from '../shared/params.ts';
import { chromiumPath, collectPageErrors } from './helpers/browser.ts';
import { builtClient } from './helpers/client-build.ts';
import { engine as nodeEngine } from './helpers/engine.ts';
import { countPixels, viewerState } from './helpers/viewer-browser.ts';
import { type RunningServer, serveDirectory, startArchiveServer } from './helpers/viewer-server.ts';

const SKIP = process.env.UPRIGHT_SKIP_BROWSER === '1';

describe.skipIf(SKIP)('creature viewer without WebGL', () => {
  let tmp: string;
  let server: RunningServer;
  let statics: RunningServer;
  let browser: Browser;
  let creature: { id: number; runId: number; genome: Genome; params: EvaluationParams; result: EvaluationResult };

  beforeAll(async () => {
    tmp = mkdtempSync(join(tmpdir(), 'upright-no-webgl-'));
    const built = builtClient();
    const engine = await nodeEngine();
    const evolution = presetParams('quick');
    const archive = Archive.open(join(tmp, 'archive.db'));
    try {
      const runId = archive.createRun({ preset: 'quick', seed: 1, params: evolution }).id;
      const genome = randomGenome(Rng.from(5, 10), engine.kernel).genome;
      const params = evaluationParamsFor(evolution, 1);
      const result = evaluate(engine, genome, params);
      const id = archive.insertCreature({
        runId, generation: 1, index: 0, genome, fitness: result.fitness, area: result.area, damage: result.damage, steps: result.steps,
        simSeconds: result.simSeconds, limbs: result.limbs, gait: result.gait, flags: result.flags, notes: result.notes,
        parentA: null, parentB: null, operator: 'random', elite: false, geneShareA: null, tries: 1,
      });
      creature = { id, runId, genome, params, result };
    } finally {
      archive.close();
    }
    const clientDir = await built;
    server = await startArchiveServer({ db: join(tmp, 'archive.db'), clientDir });
    statics = await serveDirectory(clientDir, '/copy/');
    browser = await chromium.launch({
      executablePath: chromiumPath(),
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-webgl', '--disable-3d-apis'],
    });
  }, 180_000);

  afterAll(async () => {
    await browser?.close();
    await server?.close();
    await statics?.close();
    if (tmp) rmSync(tmp, { recursive: true, force: true });
  });

  /** Drawn pixels of a canvas: how many differ from its top-left (sky or white), and how many are head or limb coloured. */
  async function pixels(page: Page, testId: string) {
    const box = (await page.getByTestId(testId).boundingBox())!;
    return countPixels(page, await page.screenshot(), box);
  }

  async function check(page: Page, errors: string[]) {
    expect(await viewerState(page), String(await page.evaluate(() => window.__viewer?.error))).toBe('ready');
    // this browser really has no WebGL
    expect(await page.evaluate(() => document.createElement('canvas').getContext('webgl2') ?? document.createElement('canvas').getContext('webgl'))).toBeNull();
    expect(await page.evaluate(() => window.__viewer!.renderer)).toBe('2d');
    expect(await page.getByTestId('stage-note').textContent()).toMatch(/no WebGL: a flat picture instead.*the replay and its check are the same/);

    // it replays through the real frame loop, and verifies
    await page.evaluate(() => window.__viewer!.setSpeed('max'));
    await page.waitForFunction(() => window.__viewer!.status !== 'replaying', undefined, { timeout: 60_000, polling: 50 });
    expect(await page.getByTestId('replay-status').textContent()).toBe('verified');
    expect(await page.getByTestId('replay-score').textContent()).toBe(String(creature.result.fitness));
    expect(await page.evaluate(() => window.__viewer!.frames)).toBeGreaterThan(1);

    // the gait panel: its class, as the trace gives it, and its 2D plots drawn
    const gait = traceCreature(await nodeEngine(), creature.genome, creature.params, 1).summary.gait;
    await expect.poll(() => page.getByTestId('gait-class').getAttribute('data-gait')).toBe(gait.class);
    const plots = await pixels(page, 'gait-canvas');
    expect(plots.nonBackground / plots.total, 'the contact rows and the head-height trace').toBeGreaterThan(0.02);

    // and the creature, drawn flat: its boxes in their colours on the ground's metre grid (the ground fills the view)
    const stage = await pixels(page, 'viewer-canvas');
    expect(stage.nonBackground / stage.total, 'grid lines, shadows and boxes').toBeGreaterThan(0.03);
    expect(stage.creature, 'magenta head or green limbs').toBeGreaterThan(200);
    expect(errors).toEqual([]);
  }

  it('replays an archived creature to `verified`, with its gait panel and a flat picture', async () => {
    const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
    const errors = collectPageErrors(page).filter((e) => !/favicon|Failed to load resource/.test(e));
    try {
      await page.goto(`${server.url}/c/${creature.runId}/${creature.id}`);
      await check(page, errors);
    } finally {
      await page.close();
    }
  });

  it('replays a self-contained link from a static copy to `verified`', async () => {
    const page = await browser.newPage({ viewport: { width: 1000, height: 700 } });
    const errors = collectPageErrors(page).filter((e) => !/favicon|Failed to load resource/.test(e));
    try {
      await page.goto(`${statics.url}/copy/viewer.html#${encodeLinkFragment({ genome: creature.genome, evaluation: creature.params, score: creature.result.fitness })}`);
      await check(page, errors);
    } finally {
      await page.close();
    }
  });
});
