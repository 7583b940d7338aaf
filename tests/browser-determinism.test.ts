/**
 * Node and headless Chromium give bit-identical evaluations: the same random
 * genomes, evaluated with the same params by the same shared/ code, must
 * produce the same bits in every field of every EvaluationResult.
 *
 * Needs a Chromium executable ($CHROMIUM_PATH or /usr/bin/chromium). Without
 * one the suite FAILS, unless UPRIGHT_SKIP_BROWSER=1 skips it on purpose.
 */
import { fileURLToPath } from 'node:url';
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { readGallery } from '../server/gallery.ts';
import { loadNodeEngine, readKernelBytes, readOdeBytes } from '../server/node-engine.ts';
import { evaluationParamsFor, evolutionParamsSchema } from '../shared/evolution.ts';
import type { Genome } from '../shared/genome.ts';
import { DEFAULT_SIM_PARAMS, RAPIER_BUILDS, type RapierBuild, evaluationParams } from '../shared/params.ts';
import { randomGenome } from '../shared/random-genome.ts';
import { Rng } from '../shared/rng.ts';
import { type EvaluationResult, evaluate } from '../shared/simulate.ts';
import type { DeterminismApi, ParamsOverrides } from './browser/determinism-entry.ts';
import { type Canonical, canonicalize, diffCanonical, toExactJson } from './helpers/canonical.ts';
import { engineFor } from './helpers/engine.ts';
import { type StaticServer, bundleForBrowser, chromiumAvailable, chromiumPath, collectPageErrors, launchChromium, serveStatic } from './helpers/browser.ts';

const ENTRY = fileURLToPath(new URL('./browser/determinism-entry.ts', import.meta.url));
const GALLERY = fileURLToPath(new URL('../public/gallery.json.gz', import.meta.url));
const SEED = 777;
const GENOMES = 20;
const GENOMES_PER_BUILD = 3;
const SKIP = process.env.UPRIGHT_SKIP_BROWSER === '1';

if (SKIP) {
  console.warn(
    '[browser-determinism] SKIPPED: UPRIGHT_SKIP_BROWSER=1 is set, so Node vs Chromium bit-identity is NOT being checked.',
  );
}

function genomes(count: number, kernel: Parameters<typeof randomGenome>[1]): { genome: Genome; tries: number }[] {
  return Array.from({ length: count }, (_, i) => randomGenome(Rng.from(SEED, i), kernel));
}

/** Asserts equality genome by genome, naming the genome and the first differing fields. */
function expectBitIdentical(what: string, node: readonly unknown[], browser: Canonical) {
  const nodeC = node.map((r) => canonicalize(r));
  expect(Array.isArray(browser), `${what}: Chromium did not return an array`).toBe(true);
  const browserC = browser as Canonical[];
  expect(browserC.length, `${what}: Chromium returned ${browserC.length} results for ${nodeC.length} genomes`).toBe(nodeC.length);
  const report: string[] = [];
  for (let i = 0; i < nodeC.length; i++) {
    const diffs = diffCanonical(nodeC[i], browserC[i]);
    if (diffs.length === 0) continue;
    report.push(
      `genome ${i}: ${diffs.length} field(s) differ:\n` +
        diffs
          .slice(0, 8)
          .map((d) => `    ${d.path}: node ${d.expected} vs chromium ${d.actual}`)
          .join('\n') +
        (diffs.length > 8 ? `\n    ... and ${diffs.length - 8} more` : ''),
    );
  }
  const message = `${what}: Node and Chromium differ\n${report.join('\n')}`;
  expect(report, message).toEqual([]);
  for (let i = 0; i < nodeC.length; i++) expect(browserC[i], `${what}: genome ${i}`).toEqual(nodeC[i]);
}

describe.skipIf(SKIP)('Node vs headless Chromium: bit-identical evaluations', () => {
  let server: StaticServer | undefined;
  let browser: Browser | undefined;
  let page: Page;
  let pageErrors: string[] = [];
  let population: { genome: Genome; tries: number }[];

  /** Calls a method of window.determinism in the page, with page errors attached to any failure. */
  async function inPage<K extends keyof DeterminismApi>(method: K, ...args: Parameters<DeterminismApi[K]>): Promise<ReturnType<DeterminismApi[K]>> {
    try {
      return (await page.evaluate(
        ([m, a]) => (window.determinism![m] as (...x: unknown[]) => unknown)(...a),
        [method, args] as const,
      )) as ReturnType<DeterminismApi[K]>;
    } catch (e) {
      throw new Error(`in Chromium, ${method} failed: ${(e as Error).message}\n${pageErrors.join('\n')}`);
    }
  }

  async function compare(build: RapierBuild, count: number, overrides: ParamsOverrides) {
    const params = evaluationParams(overrides);
    expect(params.sim.rapierBuild).toBe(build);
    const engine = await loadNodeEngine(build);
    const gs = population.slice(0, count).map((p) => p.genome);
    const node: EvaluationResult[] = gs.map((g) => evaluate(engine, g, params));
    const browserJson = await inPage('runEvaluations', `${server!.url}/kernel.wasm`, build, toExactJson(gs), overrides);
    expectBitIdentical(`build ${build}`, node, JSON.parse(browserJson) as Canonical);
    // the comparison must be about real simulations, not a row of early failures
    expect(node.filter((r) => r.steps === 0), 'some genomes were not simulated at all').toEqual([]);
    return node;
  }

  beforeAll(async () => {
    if (!chromiumAvailable()) {
      throw new Error(
        `Chromium not found or not executable at ${chromiumPath()}. Install it (e.g. apt-get install chromium) or set ` +
          'CHROMIUM_PATH; set UPRIGHT_SKIP_BROWSER=1 only to skip this check on purpose.',
      );
    }
    const [bundle, b, engine] = await Promise.all([bundleForBrowser(ENTRY), launchChromium(), loadNodeEngine(DEFAULT_SIM_PARAMS.rapierBuild)]);
    browser = b;
    population = genomes(GENOMES, engine.kernel);
    server = await serveStatic({
      '/index.html': {
        type: 'text/html; charset=utf-8',
        body: '<!doctype html><meta charset="utf-8"><title>determinism</title><script type="module" src="/app.js"></script>',
      },
      '/app.js': { type: 'text/javascript; charset=utf-8', body: bundle },
      '/kernel.wasm': { type: 'application/wasm', body: readKernelBytes() },
    });
    page = await browser.newPage();
    pageErrors = collectPageErrors(page);
    await page.goto(`${server.url}/`);
    await page.waitForFunction(() => typeof window.determinism?.runEvaluations === 'function', undefined, { timeout: 30_000 }).catch((e) => {
      throw new Error(`the test page did not load: ${(e as Error).message}\n${pageErrors.join('\n')}`);
    });
    console.info(`[browser-determinism] Node ${process.version} vs ${await inPage('userAgent')}`);
  });

  afterAll(async () => {
    await browser?.close();
    await server?.close();
  });

  it('generates the same random genomes in Chromium', async () => {
    const json = await inPage('generateGenomes', `${server!.url}/kernel.wasm`, [SEED], GENOMES);
    expectBitIdentical('randomGenome', population, JSON.parse(json) as Canonical);
  });

  it(`evaluates ${GENOMES} random genomes bit-identically with the default build (${DEFAULT_SIM_PARAMS.rapierBuild})`, async () => {
    const build = DEFAULT_SIM_PARAMS.rapierBuild;
    const results = await compare(build, GENOMES, { sim: { rapierBuild: build }, fitness: { baseSeconds: 3 } });
    // the comparison must cover whole trajectories: most run their full 300 steps, and any the guards
    // cut short ended with a flag (compared bit for bit too)
    expect(results.filter((r) => r.steps === 300).length).toBeGreaterThanOrEqual(GENOMES - 4);
    for (const r of results) if (r.steps !== 300) expect(r.flags.length).toBeGreaterThan(0);
  });

  // The creatures a user is first shown: evolved ones, in every world, step and fitness rule the gallery holds.
  it("replays the best creature of every shipped gallery run bit-identically, each with its run's parameters", async () => {
    const { gallery } = readGallery(GALLERY);
    const jobs = gallery.runs.map((run) => {
      const last = run.generations.at(-1)!.bestCreature!;
      const c = run.creatures.find((x) => x.generation === last.generation && x.index === last.index)!;
      return { title: run.title, fitness: c.fitness, genome: c.genome, params: evaluationParamsFor(evolutionParamsSchema.parse(run.params), c.generation) };
    });
    expect(new Set(jobs.map((j) => j.params.sim.dt)).size, 'the gallery holds more than one step').toBeGreaterThan(1);
    const node: EvaluationResult[] = [];
    for (const j of jobs) node.push(evaluate(await engineFor(j.params.sim), j.genome, j.params));
    node.forEach((r, i) => expect(r.fitness, `${jobs[i].title}: Node against its archived score`).toBe(jobs[i].fitness));
    // ODE's module, only when a gallery run evolved in ODE (engineFor built it above)
    const ode = jobs.some((j) => j.params.sim.engine === 'ode');
    if (ode) server!.add('/ode-engine.wasm', { type: 'application/wasm', body: readOdeBytes() });
    const browserJson = await inPage('runJobs', `${server!.url}/kernel.wasm`, toExactJson(jobs.map(({ genome, params }) => ({ genome, params }))), ode ? `${server!.url}/ode-engine.wasm` : undefined);
    expectBitIdentical('the shipped gallery', node, JSON.parse(browserJson) as Canonical);
    // 104 s on a quiet machine with paper-a in ODE's 57.5 s best among them: room for a loaded one
  }, 600_000);

  // The full default evaluation length here: fewer genomes, longer trajectories.
  it.each(RAPIER_BUILDS)(`evaluates ${GENOMES_PER_BUILD} genomes bit-identically with build %s`, async (build) => {
    await compare(build, GENOMES_PER_BUILD, { sim: { rapierBuild: build } });
  });
});
