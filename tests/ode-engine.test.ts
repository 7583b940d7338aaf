/**
 * ODE as the evolution engine (sim.engine 'ode': shared/ode.ts over
 * wasm/ode/engine.c and world.c, docs/oracle.md "ODE as the engine"):
 *
 * - it builds (wasm/ode/build.sh, on first use; minutes the first time);
 * - a creature scores, to the bit, what the WebAssembly oracle scores it
 *   (ode-oracle.c's own C fitness over the same world.c and ODE build): the
 *   TypeScript fitness, guards and kernel read ODE as the oracle does;
 * - its bits do not depend on what ran before it, nor on the batcher;
 * - a run evolves in ODE through the CLI, archives, and every archived
 *   creature replays its score exactly;
 * - headless Chromium replays ODE creatures bit for bit as Node scores them;
 * - without the module, an ODE creature is a clear error, not a Rapier score.
 *
 * Skipped, saying why, only when emscripten, cmake or curl are missing;
 * .ci/run installs them.
 */
import { spawnSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import { copyFileSync, cpSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import type { Browser } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createServer } from '../server/app.ts';
import { Archive } from '../server/archive.ts';
import { InlineEvaluator } from '../server/evaluator.ts';
import { BUILT_ODE_ENGINE, loadNodeEngine, loadNodeEngineFor, readKernelBytes, readOdeBytes } from '../server/node-engine.ts';
import { ODE_ORACLE_WASM, ensureOdeEngineBuilt, odeBuildUnavailable } from '../server/ode-build.ts';
import { phenotypeOf } from '../server/phenotype.ts';
import { formatTrace, traceCreature } from '../server/trace.ts';
import type { OracleOutput } from '../server/oracle.ts';
import type { Engine } from '../shared/engine.ts';
import { evaluationParamsFor, evolutionParamsSchema, presetParams } from '../shared/evolution.ts';
import type { Genome } from '../shared/genome.ts';
import { encodeLinkFragment } from '../shared/links.ts';
import type { EvaluationParams } from '../shared/params.ts';
import { randomGenome } from '../shared/random-genome.ts';
import { Rng } from '../shared/rng.ts';
import { type EvaluationResult, evaluate } from '../shared/simulate.ts';
import { evaluateBatched } from '../shared/world-batch.ts';
import { worldEvaluationParams, worldPriors } from '../shared/worlds.ts';
import { type Canonical, canonicalize, toExactJson } from './helpers/canonical.ts';
import { bundleForBrowser, chromiumAvailable, collectPageErrors, launchChromium, serveStatic } from './helpers/browser.ts';
import { builtClient } from './helpers/client-build.ts';
import { launchWebGLChromium, viewerState } from './helpers/viewer-browser.ts';
import { serveDirectory, startArchiveServer } from './helpers/viewer-server.ts';
import { call } from './helpers/server.ts';

const unavailable = odeBuildUnavailable();
if (unavailable) console.warn(`tests/ode-engine.test.ts skipped: ${unavailable}`);
/** As every browser test: Chromium must be there, unless UPRIGHT_SKIP_BROWSER=1 skips them on purpose. */
const SKIP_BROWSER = process.env.UPRIGHT_SKIP_BROWSER === '1';
const PINNED = fileURLToPath(new URL('../wasm/ode/ode-engine.sha256', import.meta.url));
const BIN = fileURLToPath(new URL('../bin/upright', import.meta.url));
const ENTRY = fileURLToPath(new URL('./browser/determinism-entry.ts', import.meta.url));
const tmp = mkdtempSync(join(tmpdir(), 'upright-ode-'));
afterAll(() => rmSync(tmp, { recursive: true, force: true }));

/** The authors' world in ODE, evaluations shortened to keep the suite quick. */
const odeParams = (seconds: number, fitness: Partial<EvaluationParams['fitness']> = {}, generation = 0): EvaluationParams =>
  worldEvaluationParams('authors-ode', { fitness: { baseSeconds: seconds, ...fitness }, generation });

function population(engine: Engine, seed: number, count: number): Genome[] {
  return Array.from({ length: count }, (_, i) => randomGenome(Rng.from(seed, i), engine.kernel, worldPriors('authors-ode')).genome);
}

function wasmOracle(genome: Genome, params: EvaluationParams, engine: Engine): OracleOutput {
  const r = spawnSync('node', ['--no-experimental-fetch', ODE_ORACLE_WASM, '-'], { input: JSON.stringify(phenotypeOf(genome, params, engine.kernel)), encoding: 'utf8' });
  if (r.status !== 0) throw new Error(`the WebAssembly oracle exited ${r.status}: ${r.stderr}`);
  return JSON.parse(r.stdout) as OracleOutput;
}

describe.skipIf(unavailable)('ODE as the evolution engine', () => {
  let engine: Engine;
  let genomes: Genome[];

  beforeAll(async () => {
    ensureOdeEngineBuilt();
    engine = await loadNodeEngineFor(odeParams(1).sim);
    genomes = population(engine, 31, 8);
  }, 45 * 60_000);

  it('scores every creature to the bit as the WebAssembly oracle does, in both fitness variants', () => {
    const compared: string[] = [];
    for (const [variant, count] of [['paper', 6], ['authors-code', 3]] as const) {
      const params = odeParams(2, { variant });
      for (const [i, g] of genomes.slice(0, count).entries()) {
        const r = evaluate(engine, g, params);
        const o = wasmOracle(g, params, engine);
        const want = variant === 'paper' ? o.paper : o.authorsCode;
        expect(r.flags, `${variant} creature ${i}: ${r.notes.join('; ')}`).toEqual(o.flags);
        expect(r.steps, `${variant} creature ${i}: steps`).toBe(o.steps);
        expect(toExactJson({ fitness: r.fitness, area: r.area, damage: r.damage, damageByLimb: r.damageByLimb }), `${variant} creature ${i}`).toBe(
          toExactJson({ fitness: want.fitness, area: want.area, damage: want.damage, damageByLimb: want.damageByLimb }),
        );
        compared.push(`${variant} ${i}: ${r.fitness}`);
      }
    }
    // real simulations: whole evaluations, and scores that differ from one another
    expect(new Set(compared.map((c) => c.split(': ')[1])).size).toBeGreaterThan(5);
  });

  it("counts ODE's warnings as the oracle does, in the trace; Rapier gives none", () => {
    const params = odeParams(2);
    const traces = genomes.slice(0, 4).map((g) => {
      const t = traceCreature(engine, g, params, 10);
      expect(t.summary.engineWarnings).toBe(wasmOracle(g, params, engine).odeMessages);
      return t;
    });
    const counts = traces.map((t) => t.summary.engineWarnings);
    // seed 31's creature 2 rests a box flat on four corner contacts: one "LCP internal error"
    expect(counts.some((n) => n > 0), `warnings ${counts}`).toBe(true);
    expect(formatTrace(traces[2])).toMatch(/the engine gave \d+ warnings/);
    const rapier = worldEvaluationParams('authors', { fitness: { baseSeconds: 2 }, generation: 0 });
    expect(traceCreature(engine, genomes[2], rapier, 10).summary.engineWarnings).toBe(0);
  });

  it('is the pinned build (wasm/ode/ode-engine.sha256): runs evolved in ODE elsewhere replay here', () => {
    const want = readFileSync(PINNED, 'utf8').split(/\s+/)[0];
    const got = createHash('sha256').update(readOdeBytes()).digest('hex');
    expect(got, `ode-engine.wasm is not the pinned build: another emscripten than Debian bookworm's 3.1.6 (emcc --version)? Its runs are its own`).toBe(want);
  });

  it('replaces an instance an ODE error poisoned, and the next creature scores the same bits', () => {
    const params = odeParams(1);
    const before = toExactJson(evaluate(engine, genomes[1], params));
    const ode = engine.ode as unknown as { instance: { broken: boolean } };
    const poisoned = ode.instance;
    poisoned.broken = true;
    expect(toExactJson(evaluate(engine, genomes[1], params))).toBe(before);
    expect(ode.instance).not.toBe(poisoned);
    expect(ode.instance.broken).toBe(false);
  });

  it('gives the same bits whatever ran before it, and batched as alone', () => {
    const params = odeParams(1);
    const first = genomes.map((g) => evaluate(engine, g, params));
    const again = [...genomes].reverse().map((g) => evaluate(engine, g, params)).reverse();
    expect(toExactJson(again)).toBe(toExactJson(first));
    const { results, info } = evaluateBatched(engine, genomes.map((genome) => ({ genome, params })), { perWorld: 3 });
    expect(toExactJson(results)).toBe(toExactJson(first));
    expect(Math.max(...info.map((x) => x.shared)), 'the batcher ran several ODE creatures at once').toBe(3);
    expect(first.filter((r) => r.steps === 1000).length, 'whole evaluations').toBeGreaterThanOrEqual(6);
  });

  /** A small run evolved in ODE through the CLI, once, for the tests that look at it. */
  let evolving:
    | Promise<{ db: string; runId: number; best: { id: number; fitness: number; genome: Genome; evaluation: EvaluationParams }; replayed: number[]; archived: number[]; engine?: string; world?: string }>
    | undefined;
  const evolvedRun = () =>
    (evolving ??= (async () => {
      const db = join(tmp, 'ode-run.db');
      const args = ['evolve', '--preset', 'paper-b', '--world', 'authors-ode', '--population', '6', '--generations', '1', '--elite', '1', '--seed', '3', '--workers', '2', '--db', db];
      const sets = ['fitness.baseSeconds=0.5', 'minScore=null'];
      const r = spawnSync(BIN, [...args, ...sets.flatMap((x) => ['--set', x])], { encoding: 'utf8', timeout: 10 * 60_000 });
      if (r.status !== 0) throw new Error(`evolve exited ${r.status}: ${r.stderr}`);
      const archive = Archive.open(db);
      try {
        const run = archive.listRuns()[0];
        const params = evolutionParamsSchema.parse(run.params);
        const creatures = archive.queryCreatures(run.id);
        const best = creatures.reduce((a, b) => (b.fitness > a.fitness ? b : a));
        return {
          db,
          runId: run.id,
          best: { id: best.id, fitness: best.fitness, genome: best.genome, evaluation: evaluationParamsFor(params, best.generation) },
          archived: creatures.map((c) => c.fitness),
          replayed: creatures.map((c) => evaluate(engine, c.genome, evaluationParamsFor(params, c.generation)).fitness),
          engine: params.sim.engine,
          world: params.world,
        };
      } finally {
        archive.close();
      }
    })());

  it('evolves a run in ODE through the CLI, and every archived creature replays its score exactly', async () => {
    const run = await evolvedRun();
    expect(run.engine).toBe('ode');
    expect(run.world).toBe('authors-ode');
    expect(run.archived.length).toBe(12);
    expect(run.replayed).toEqual(run.archived);
    expect(run.archived.some((f) => f !== 0), 'some creature scored').toBe(true);
  }, 15 * 60_000);

  it.skipIf(SKIP_BROWSER)('replays ODE creatures in headless Chromium bit for bit as Node scores them', async () => {
    expect(chromiumAvailable(), 'Chromium (apt-get install chromium; UPRIGHT_SKIP_BROWSER=1 skips on purpose)').toBe(true);
    const params = odeParams(1);
    const node: EvaluationResult[] = genomes.slice(0, 4).map((g) => evaluate(engine, g, params));
    const [bundle, browser] = await Promise.all([bundleForBrowser(ENTRY), launchChromium()]);
    const server = await serveStatic({
      '/index.html': { type: 'text/html; charset=utf-8', body: '<!doctype html><meta charset="utf-8"><script type="module" src="/app.js"></script>' },
      '/app.js': { type: 'text/javascript; charset=utf-8', body: bundle },
      '/kernel.wasm': { type: 'application/wasm', body: readKernelBytes() },
      '/ode-engine.wasm': { type: 'application/wasm', body: readOdeBytes() },
    });
    let b: Browser | undefined = browser;
    try {
      const page = await browser.newPage();
      const errors = collectPageErrors(page);
      await page.goto(`${server.url}/`);
      await page.waitForFunction(() => typeof window.determinism?.runJobs === 'function', undefined, { timeout: 30_000 });
      const jobs = toExactJson(genomes.slice(0, 4).map((genome) => ({ genome, params })));
      const json = await page
        .evaluate(([k, j, o]) => window.determinism!.runJobs(k, j, o), [`${server.url}/kernel.wasm`, jobs, `${server.url}/ode-engine.wasm`] as const)
        .catch((e: Error) => {
          throw new Error(`${e.message}\n${errors.join('\n')}`);
        });
      expect(JSON.parse(json) as Canonical).toEqual(node.map((r) => canonicalize(r)));
    } finally {
      await b?.close();
      b = undefined;
      await server.close();
    }
  }, 120_000);

  it.skipIf(SKIP_BROWSER)("the viewer replays the run's best ODE creature at /c/RUN/ID to `verified`", async () => {
    const { db, runId, best } = await evolvedRun();
    const [server, browser] = await Promise.all([startArchiveServer({ db, clientDir: await builtClient() }), launchWebGLChromium()]);
    try {
      const page = await browser.newPage();
      const errors = collectPageErrors(page);
      await page.goto(`${server.url}/c/${runId}/${best.id}`);
      expect(await viewerState(page), `${await page.evaluate(() => window.__viewer?.error)}\n${errors.join('\n')}`).toBe('ready');
      const finished = await page.evaluate(() => window.__viewer!.finish());
      expect(finished.status).toBe('verified');
      expect(await page.getByTestId('replay-score').textContent()).toBe(String(best.fitness));
    } finally {
      await browser.close();
      await server.close();
    }
  }, 180_000);

  it.skipIf(SKIP_BROWSER)("a self-contained link to an ODE creature replays to `verified` from a static copy of the client, with no API", async () => {
    const { best } = await evolvedRun();
    // what the client build leaves when ODE is built: the pages, and the engine beside them
    const copy = join(tmp, 'static-copy');
    cpSync(await builtClient(), copy, { recursive: true });
    copyFileSync(BUILT_ODE_ENGINE, join(copy, 'ode-engine.wasm'));
    const [statics, browser] = await Promise.all([serveDirectory(copy, '/shared/here/'), launchWebGLChromium()]);
    try {
      const page = await browser.newPage();
      const link = encodeLinkFragment({ genome: best.genome, evaluation: best.evaluation, title: 'ODE best', score: best.fitness });
      await page.goto(`${statics.url}/shared/here/viewer.html#${link}`);
      expect(await viewerState(page), String(await page.evaluate(() => window.__viewer?.error))).toBe('ready');
      expect((await page.evaluate(() => window.__viewer!.finish())).status).toBe('verified');
      expect(await page.getByTestId('replay-score').textContent()).toBe(String(best.fitness));
    } finally {
      await browser.close();
      await statics.close();
    }
  }, 180_000);

  it('stats scores random creatures in the world of its choice: ODE for authors-ode, Rapier when asked', () => {
    const stats = (...extra: string[]) => {
      const r = spawnSync(BIN, ['stats', '--preset', 'paper-b', '--random', '3', '--seed', '5', '--workers', '1', '--json', ...extra], { encoding: 'utf8' });
      expect(r.status, r.stderr).toBe(0);
      return JSON.parse(r.stdout) as { engine: string; mean: number; count: number };
    };
    const ode = stats('--world', 'authors-ode');
    expect(ode.engine).toBe('ode-wasm');
    // the same three genomes (the same priors) in Rapier's authors' world, and asked for ODE there
    expect(stats('--world', 'authors', '--engine', 'ode-wasm').mean).toBe(ode.mean);
    const rapier = stats('--world', 'authors-ode', '--engine', 'rapier');
    expect(rapier.engine).toBe('rapier');
    expect(rapier.mean).toBe(stats('--world', 'authors').mean);
    expect(rapier.mean).not.toBe(ode.mean);
  });

  it('refuses to start an ODE run where ODE is not built, saying how to build it, and leaves no run behind', () => {
    const db = join(tmp, 'refused.db');
    const r = spawnSync(BIN, ['evolve', '--preset', 'quick', '--world', 'authors-ode', '--db', db], {
      encoding: 'utf8',
      env: { ...process.env, UPRIGHT_ODE_ENGINE: join(tmp, 'no-such-engine.wasm') },
    });
    expect(r.status).toBe(2);
    expect(r.stderr).toMatch(/ODE's WebAssembly engine is not built .*npm run build:ode/);
    const archive = Archive.open(db);
    try {
      expect(archive.listRuns()).toEqual([]);
    } finally {
      archive.close();
    }
  });

  it('serves the engine to browsers, and refuses an ODE run over HTTP where ODE is not built, 409 naming engine', async () => {
    const server = await createServer({ db: join(tmp, 'api.db'), port: 0, evaluator: new InlineEvaluator(), clientDir: tmp, resume: false, gallery: null });
    try {
      const wasm = await fetch(`${server.url}/api/engines/ode.wasm`);
      expect(wasm.status).toBe(200);
      expect(wasm.headers.get('content-type')).toMatch(/application\/wasm/);
      expect(Buffer.from(await wasm.arrayBuffer()).equals(Buffer.from(readOdeBytes()))).toBe(true);
      process.env.UPRIGHT_ODE_ENGINE = join(tmp, 'no-such-engine.wasm');
      const refused = await call(server.url, 'POST', '/api/runs', { json: { preset: 'quick', world: 'authors-ode', population: 3, elite: 1, generations: 1 } });
      expect(refused.status).toBe(409);
      expect(refused.body.field).toBe('engine');
      expect(refused.body.error).toMatch(/npm run build:ode/);
      const missing = await call(server.url, 'GET', '/api/engines/ode.wasm');
      expect(missing.status).toBe(404);
      expect(missing.body.error).toMatch(/npm run build:ode/);
      expect((await call(server.url, 'GET', '/api/runs')).body).toEqual([]);
    } finally {
      delete process.env.UPRIGHT_ODE_ENGINE;
      await server.close();
    }
  });

  it('a server started where ODE is not built leaves an interrupted ODE run paused, saying why, instead of scoring it 0', async () => {
    const db = join(tmp, 'interrupted.db');
    const archive = Archive.open(db);
    const run = archive.createRun({ preset: 'quick', seed: 1, params: presetParams('quick', {}, 'authors-ode') });
    archive.setRunStatus(run.id, 'running');
    archive.close();
    process.env.UPRIGHT_ODE_ENGINE = join(tmp, 'no-such-engine.wasm');
    try {
      const server = await createServer({ db, port: 0, evaluator: new InlineEvaluator(), clientDir: tmp, gallery: null });
      try {
        const r = await call(server.url, 'GET', `/api/runs/${run.id}`);
        expect(r.body.status).toBe('paused');
        expect(r.body.note).toMatch(/npm run build:ode/);
        expect((await call(server.url, 'GET', `/api/runs/${run.id}/creatures`)).body).toEqual([]);
      } finally {
        await server.close();
      }
    } finally {
      delete process.env.UPRIGHT_ODE_ENGINE;
    }
  });

  it('without the ODE module an ODE creature is a clear error, never a Rapier score', async () => {
    const rapierOnly = await loadNodeEngine(engine.build);
    expect(rapierOnly.ode).toBeUndefined();
    const r = evaluate(rapierOnly, genomes[0], odeParams(1));
    expect(r.flags).toEqual(['evaluation-error']);
    expect(r.notes.join(' ')).toMatch(/npm run build:ode/);
    expect(r.fitness).toBe(0);
    expect(() => engine.ode!.world(odeParams(1).sim, [])).toThrow(/1 to 32 boxes/);
  });
});
