/**
 * The creature viewer in headless Chromium (software WebGL): archived
 * creatures replay to `verified` at /c/RUN/ID, a tampered score is caught, a
 * self-contained link replays from a plain static copy in any folder with no
 * API, bad links and unknown ids show their message, the canvas shows the
 * creature, and scrubbing then playing on ends on the uninterrupted score.
 *
 * The client is the one build the browser tests share (helpers/client-build.ts);
 * the archive is a temp file with creatures evaluated here in Node.
 * Needs a Chromium ($CHROMIUM_PATH or /usr/bin/chromium); UPRIGHT_SKIP_BROWSER=1 skips.
 */
import { mkdirSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { Archive } from '../server/archive.ts';
import { evaluationParamsFor, presetParams } from '../shared/evolution.ts';
import { type Genome, parseGenome } from '../shared/genome.ts';
import { decodeLinkFragment, encodeLinkFragment } from '../shared/links.ts';
import type { EvaluationParams } from '../shared/params.ts';
import { randomGenome } from '../shared/random-genome.ts';
import { Rng } from '../shared/rng.ts';
import { type EvaluationResult, evaluate } from '../shared/simulate.ts';
import { collectPageErrors } from './helpers/browser.ts';
import { traceCreature } from '../server/trace.ts';
import { engine as nodeEngine } from './helpers/engine.ts';
import { gene, genome as makeGenome } from './helpers/genomes.ts';
import { builtClient } from './helpers/client-build.ts';
import { countPixels, launchWebGLChromium, viewerState } from './helpers/viewer-browser.ts';
import { type RunningServer, archiveServerKind, serveDirectory, startArchiveServer } from './helpers/viewer-server.ts';

const SKIP = process.env.UPRIGHT_SKIP_BROWSER === '1';
const STATIC_PREFIX = '/some/static/copy/';

interface Evaluated {
  id: number;
  genome: Genome;
  params: EvaluationParams;
  result: EvaluationResult;
}

describe.skipIf(SKIP)('creature viewer in Chromium', () => {
  let tmp: string;
  let server: RunningServer;
  let statics: RunningServer;
  let browser: Browser;
  let runId: number;
  let parent: Evaluated;
  let child: Evaluated;
  let tamperedId: number;
  let tamperedFitness: number;

  beforeAll(async () => {
    tmp = mkdtempSync(join(tmpdir(), 'upright-viewer-'));
    const built = builtClient();

    const engine = await nodeEngine();
    const evolution = presetParams('quick');
    const archive = Archive.open(join(tmp, 'archive.db'));
    try {
      runId = archive.createRun({ preset: 'quick', seed: 1, params: evolution }).id;
      const add = (generation: number, index: number, genome: Genome, parentId: number | null, operator: string, scoreOf = (f: number) => f) => {
        const params = evaluationParamsFor(evolution, generation);
        const result = evaluate(engine, genome, params);
        const id = archive.insertCreature({
          runId,
          generation,
          index,
          genome,
          fitness: scoreOf(result.fitness),
          area: result.area,
          damage: result.damage,
          steps: result.steps,
          simSeconds: result.simSeconds,
          limbs: result.limbs,
          gait: result.gait,
          flags: result.flags,
          notes: result.notes,
          parentA: parentId,
          parentB: parentId,
          operator,
          elite: false,
          geneShareA: null,
          tries: 1,
        });
        return { id, genome, params, result };
      };
      parent = add(0, 0, randomGenome(Rng.from(5, 10), engine.kernel).genome, null, 'random');
      child = add(1, 0, randomGenome(Rng.from(5, 5), engine.kernel).genome, parent.id, 'mutate-a');
      // the parent's genome with a score one ulp off: the viewer must notice
      const nudged = new Float64Array([parent.result.fitness]);
      new BigInt64Array(nudged.buffer)[0] += 1n;
      tamperedFitness = nudged[0];
      tamperedId = add(0, 1, parent.genome, null, 'random', () => tamperedFitness).id;
    } finally {
      archive.close();
    }
    const clientDir = await built;
    server = await startArchiveServer({ db: join(tmp, 'archive.db'), clientDir });
    statics = await serveDirectory(clientDir, STATIC_PREFIX);
    browser = await launchWebGLChromium();
  });

  afterAll(async () => {
    await browser?.close();
    await server?.close();
    await statics?.close();
    if (tmp) rmSync(tmp, { recursive: true, force: true });
  });

  async function open(url: string): Promise<{ page: Page; errors: string[]; requests: string[]; failed: string[] }> {
    const page = await browser.newPage({ viewport: { width: 1280, height: 800 }, acceptDownloads: true });
    const errors = collectPageErrors(page).filter((e) => !e.startsWith('console.error: Failed to load resource'));
    const requests: string[] = [];
    const failed: string[] = [];
    page.on('request', (r) => requests.push(r.url()));
    page.on('requestfailed', (r) => failed.push(r.url()));
    page.on('response', (r) => {
      if (r.status() >= 400) failed.push(r.url());
    });
    await page.goto(url);
    return { page, errors, requests, failed };
  }

  /**
   * Failed requests that are expected: the favicon, and at /c/RUN/ID the
   * preload scanner's early guesses at ./assets/… (it reads ahead of the
   * inline script that sets <base>; see viewer.html).
   */
  const unexpected = (failed: string[]) => failed.filter((u) => !/\/favicon\.ico$/.test(u) && !/\/c\/\d+\/assets\/[^/]+$/.test(u));

  const text = (page: Page, id: string) => page.getByTestId(id).textContent();
  const untilEnded = (page: Page) =>
    page.waitForFunction(() => window.__viewer!.status !== 'replaying', undefined, { timeout: 60_000, polling: 50 });

  it(`an archived creature at /c/RUN/ID replays, at max speed, to \`verified\` (served by ${archiveServerKind()})`, async () => {
    const { page, errors, failed } = await open(`${server.url}/c/${runId}/${child.id}`);
    try {
      expect(await viewerState(page), `${await page.evaluate(() => window.__viewer?.error)}\n${errors.join('\n')}`).toBe('ready');
      expect(await text(page, 'creature-operator')).toBe('mutate-a');
      const href = await page.getByTestId('parent-link').first().evaluate((a) => (a as HTMLAnchorElement).href);
      expect(href).toBe(`${server.url}/c/${runId}/${parent.id}`);

      await page.evaluate(() => window.__viewer!.setSpeed('max'));
      await untilEnded(page);
      expect(await text(page, 'replay-status')).toBe('verified');
      expect(await text(page, 'replay-score')).toBe(String(child.result.fitness));
      expect(await page.evaluate(() => window.__viewer!.frames)).toBeGreaterThan(1);
      // the gait panel shows the class the trace gives, once the replay has passed every step
      const gait = traceCreature(await nodeEngine(), child.genome, child.params, 1).summary.gait;
      await expect.poll(() => page.getByTestId('gait-class').getAttribute('data-gait')).toBe(gait.class);
      expect(await text(page, 'gait-class')).toBe(gait.class);
      expect(await text(page, 'gait-class-figures')).toContain(`head on top${(100 * gait.headHighest).toFixed(1)} %`);

      // the canvas shows the scene and the creature
      await page.waitForTimeout(300); // let the follow camera settle a little
      mkdirSync('test-artifacts', { recursive: true });
      const shot = await page.screenshot({ path: 'test-artifacts/viewer.png' });
      const px = await countPixels(page, shot, (await page.getByTestId('viewer-canvas').boundingBox())!);
      expect(px.nonBackground / px.total, 'most of the canvas is ground, grid and creature').toBeGreaterThan(0.2);
      expect(px.creature, 'magenta head or green limbs are visible').toBeGreaterThan(200);

      // sharing: the archived link, a self-contained link carrying the archived score, the genome as a file
      await page.getByTestId('copy-archived-link').click();
      await expect.poll(() => page.getByTestId('share-url').inputValue()).toBe(`${server.url}/c/${runId}/${child.id}`);
      await page.getByTestId('copy-self-contained-link').click();
      await expect.poll(() => page.getByTestId('share-url').inputValue()).toMatch(/#v=1&c=/);
      const shared = new URL(await page.getByTestId('share-url').inputValue());
      expect(shared.origin + shared.pathname).toBe(`${server.url}/viewer.html`);
      expect(decodeLinkFragment(shared.hash)).toMatchObject({ genome: child.genome, evaluation: child.params, score: child.result.fitness });
      const [download] = await Promise.all([page.waitForEvent('download'), page.getByTestId('download-genome').click()]);
      expect(download.suggestedFilename()).toBe(`creature-${runId}-${child.id}.genome.json`);
      expect(parseGenome(JSON.parse(readFileSync(await download.path(), 'utf8')))).toEqual(child.genome);

      // the parent's link opens its page, which replays too
      await page.getByTestId('parent-link').first().click();
      await page.waitForURL(`${server.url}/c/${runId}/${parent.id}`);
      expect(await viewerState(page)).toBe('ready');
      expect(await page.evaluate(() => window.__viewer!.finish().status)).toBe('verified');
      expect(await text(page, 'replay-score')).toBe(String(parent.result.fitness));
      expect(errors).toEqual([]);
      expect(unexpected(failed)).toEqual([]);
    } finally {
      await page.close();
    }
  });

  it('verifies ahead of the picture: paused at the start, the replay still reaches `verified`', async () => {
    // The check once waited for the playback to reach the end (at 1× on a software renderer, 30 s for a
    // 12.5 s creature); now a second run steps ahead in the background.
    const { page } = await open(`${server.url}/c/${runId}/${child.id}`);
    try {
      expect(await viewerState(page)).toBe('ready');
      await page.evaluate(() => window.__viewer!.pause());
      const at = await page.evaluate(() => ({ step: window.__viewer!.step, finished: window.__viewer!.finished }));
      expect(at.finished).toBe(false);
      await untilEnded(page);
      expect(await text(page, 'replay-status')).toBe('verified');
      expect(await text(page, 'replay-score')).toBe(String(child.result.fitness));
      expect(await text(page, 'replay-note')).toBe('identical to the archive, bit for bit');
      // the picture stayed where it was paused
      expect(await page.evaluate(() => ({ step: window.__viewer!.step, finished: window.__viewer!.finished }))).toEqual(at);
    } finally {
      await page.close();
    }
  });

  it('scrubbing to a time and playing on gives the uninterrupted score', async () => {
    const { page } = await open(`${server.url}/viewer.html?run=${runId}&creature=${parent.id}`);
    try {
      expect(await viewerState(page)).toBe('ready');
      const whole = await page.evaluate(() => window.__viewer!.finish());
      expect(whole.status).toBe('verified');
      expect(whole.fitness).toBe(parent.result.fitness);
      const total = await page.evaluate(() => window.__viewer!.totalSteps);

      // backwards (re-simulates from the start), then forwards at max through the real frame loop
      await page.evaluate((s) => window.__viewer!.seek(s), Math.floor(total * 0.4));
      expect(await page.evaluate(() => window.__viewer!.step)).toBe(Math.floor(total * 0.4));
      expect(await page.evaluate(() => window.__viewer!.finished)).toBe(false);
      await page.evaluate(() => {
        window.__viewer!.setSpeed('max');
        window.__viewer!.play();
      });
      await page.waitForFunction(() => window.__viewer!.finished, undefined, { timeout: 60_000, polling: 50 });
      expect(await page.evaluate(() => window.__viewer!.result().fitness)).toBe(parent.result.fitness);

      // by keyboard: Home, → (1 s on), shift+→ (one step), then play on to the end
      await page.evaluate(() => window.__viewer!.pause());
      await page.keyboard.press('Home');
      await page.waitForFunction(() => window.__viewer!.step === 0);
      await page.keyboard.press('ArrowRight');
      await page.keyboard.press('Shift+ArrowRight');
      await page.waitForFunction((s) => window.__viewer!.step === s, Math.round(1 / parent.params.sim.dt) + 1);
      await page.keyboard.press('Space');
      expect(await page.evaluate(() => window.__viewer!.playing)).toBe(true);
      await page.waitForFunction(() => window.__viewer!.finished, undefined, { timeout: 60_000, polling: 50 });
      const last = await page.evaluate(() => window.__viewer!.result());
      expect([last.fitness, last.area, last.damage]).toEqual([parent.result.fitness, parent.result.area, parent.result.damage]);
      expect(await text(page, 'replay-status')).toBe('verified');

      // the other shortcuts: r restarts and plays (at half speed here, so that it is still playing when looked at)
      await page.evaluate(() => window.__viewer!.setSpeed(0.5));
      const runs = await page.evaluate(() => window.__viewer!.runs);
      await page.keyboard.press('r');
      expect(await page.evaluate(() => ({ runs: window.__viewer!.runs, playing: window.__viewer!.playing }))).toEqual({ runs: runs + 1, playing: true });
      await page.evaluate(() => window.__viewer!.pause());
      const speed = await page.evaluate(() => window.__viewer!.speed);
      await page.keyboard.press('-');
      expect(await page.evaluate(() => window.__viewer!.speed)).not.toBe(speed);
      await page.keyboard.press('+');
      expect(await page.evaluate(() => window.__viewer!.speed)).toBe(speed);
    } finally {
      await page.close();
    }
  });

  it('an archived score that differs from the replay by one ulp is a `mismatch`, with both values shown', async () => {
    const { page } = await open(`${server.url}/c/${runId}/${tamperedId}`);
    try {
      expect(await viewerState(page)).toBe('ready');
      await page.evaluate(() => window.__viewer!.finish());
      expect(await text(page, 'replay-status')).toBe('mismatch');
      expect(await text(page, 'expected-fitness')).toBe(String(tamperedFitness));
      expect(await text(page, 'replayed-fitness')).toBe(String(parent.result.fitness));
      expect(await text(page, 'replay-score')).toBe(String(parent.result.fitness));
    } finally {
      await page.close();
    }
  });

  it('a self-contained link replays from a static copy in a subfolder, with no API', async () => {
    const scored = encodeLinkFragment({ genome: child.genome, evaluation: child.params, title: 'walker', score: child.result.fitness });
    const { page, requests, failed, errors } = await open(`${statics.url}${STATIC_PREFIX}viewer.html#${scored}`);
    try {
      expect(await viewerState(page), String(await page.evaluate(() => window.__viewer?.error))).toBe('ready');
      expect(await text(page, 'creature-title')).toBe('walker');
      await page.evaluate(() => window.__viewer!.finish());
      expect(await text(page, 'replay-status')).toBe('verified');
      expect(await text(page, 'replay-score')).toBe(String(child.result.fitness));
      // full-precision numbers stay whole, each on one line, however narrow the page
      for (const width of [1280, 700, 420]) {
        await page.setViewportSize({ width, height: 800 });
        const lines = await page.locator('[data-testid="score-table"] code').evaluateAll((codes) => codes.map((c) => c.getClientRects().length));
        expect(lines, `${width} px`).toEqual(lines.map(() => 1));
      }
      await page.setViewportSize({ width: 1280, height: 800 });
      // ⟲ restart after the end plays it again from the start
      await page.getByTestId('restart').click();
      expect(await page.evaluate(() => ({ playing: window.__viewer!.playing, runs: window.__viewer!.runs }))).toEqual({ playing: true, runs: 2 });

      // Another link pasted into the same tab (only the fragment changes) shows that creature: here
      // one without a score, so there is nothing to verify, but the score is shown.
      await page.goto(`${statics.url}${STATIC_PREFIX}viewer.html#${encodeLinkFragment({ genome: child.genome, evaluation: child.params, title: 'walker, unscored' })}`);
      await page.waitForFunction(
        () => document.querySelector('[data-testid="creature-title"]')?.textContent === 'walker, unscored' && window.__viewer?.state === 'ready',
        undefined,
        { timeout: 60_000, polling: 50 },
      );
      await page.evaluate(() => window.__viewer!.finish());
      expect(await text(page, 'replay-status')).toBe('replayed');
      expect(await text(page, 'replay-score')).toBe(String(child.result.fitness));
      expect(requests.filter((u) => u.includes('/api/'))).toEqual([]);
      expect(unexpected(failed)).toEqual([]);
      expect(errors).toEqual([]);
      expect(requests.filter((u) => !u.startsWith(`${statics.url}${STATIC_PREFIX}`) && !/^(data|blob):|\/favicon\.ico$/.test(u))).toEqual([]);
    } finally {
      await page.close();
    }
  });

  it('bad links and unknown ids say what is wrong instead of drawing nothing', async () => {
    const invalidBody = makeGenome(gene('LIMB', -1), gene('HEAD', 0)); // the root must be a torso
    const cases: [string, RegExp][] = [
      [`${statics.url}${STATIC_PREFIX}viewer.html#v=1&c=!!!`, /^bad link: the link data is not valid base64url$/],
      [`${statics.url}${STATIC_PREFIX}viewer.html#v=7&c=AAAA`, /^bad link: the link has version 7/],
      [`${statics.url}${STATIC_PREFIX}viewer.html#v=1&c=${encodeLinkFragment({ genome: invalidBody, evaluation: child.params }).split('c=')[1]}`, /cannot be simulated: gene 0 must be a TORSO/],
      // replays too costly for a tab (they once ended on "Invalid typed array length" or a frozen tab)
      [`${statics.url}${STATIC_PREFIX}viewer.html#${encodeLinkFragment({ genome: child.genome, evaluation: { ...child.params, sim: { ...child.params.sim, dt: 1e-6 } } })}`, /^bad link: the link's creature cannot be replayed here: its time step dt 0\.000001 s is below 0\.0001 s/],
      [`${statics.url}${STATIC_PREFIX}viewer.html#${encodeLinkFragment({ genome: child.genome, evaluation: { ...child.params, generation: 100000, fitness: { ...child.params.fitness, perGenerationSeconds: 60 } } })}`, /^bad link: the link's creature cannot be replayed here: it asks for a replay of [\d,]+ steps .*at most 1,000,000 steps$/],
      [`${server.url}/c/${runId}/999`, /^no creature 999$/],
      [`${server.url}/c/abc/def`, /^not a creature address: \/c\/abc\/def/],
      [`${server.url}/viewer.html?run=${runId}&creature=999`, /^no creature 999$/],
      [`${server.url}/c/${runId + 1}/${parent.id}`, new RegExp(`^no creature ${parent.id} in run ${runId + 1}`)],
    ];
    const page = await browser.newPage({ viewport: { width: 1000, height: 700 } });
    try {
      for (const [url, message] of cases) {
        await page.goto('about:blank');
        await page.goto(url);
        expect(await viewerState(page), url).toBe('error');
        const error = page.getByTestId('viewer-error');
        expect(await error.isVisible(), url).toBe(true);
        expect(await error.textContent(), url).toMatch(message);
        expect(await page.getByTestId('viewer-canvas').isVisible(), url).toBe(false);
        expect(await page.getByTestId('share').isVisible(), url).toBe(false);
      }
    } finally {
      await page.close();
    }
  });
});
