/**
 * `./bin/upright <command>`. Each command validates its input and exits
 * non-zero with a message saying what is wrong.
 */
import { existsSync, mkdirSync, readFileSync, renameSync, writeFileSync } from 'node:fs';
import { dirname, relative, resolve } from 'node:path';
import { availableParallelism } from 'node:os';
import { parseArgs } from 'node:util';
import { GenomeError, parseGenome, type Genome } from '../shared/genome.ts';
import { randomGenome } from '../shared/random-genome.ts';
import { Rng } from '../shared/rng.ts';
import { evaluate } from '../shared/simulate.ts';
import { DEFAULT_SIM_PARAMS, RAPIER_BUILDS, type RapierBuild } from '../shared/params.ts';
import { SEED_RANGE, boundsOf, formatInterval, numberSchema } from '../shared/run-params.ts';
import { type WorldName, oracleParams, parseWorldName, worldEvaluationParams, worldPriors } from '../shared/worlds.ts';
import { loadNodeEngine, loadNodeKernel } from './node-engine.ts';
import { Archive } from './archive.ts';
import { WorkerPool } from './pool.ts';
import type { Evaluator } from './evaluator.ts';
import { evolve } from './evolve.ts';
import { progressPrinter } from './progress.ts';
import { cmdPhenotype } from './phenotype.ts';
import { alifeCsv } from '../shared/genealogy.ts';
import type { GalleryRun } from '../shared/gallery.ts';
import { type EvolutionParams, PRESET_NAMES, PRESETS, type PresetName, applySettings, evaluationParamsFor, presetParams } from '../shared/evolution.ts';

export const DEFAULT_DB = 'data/upright.db';

class UsageError extends Error {}

const USAGE = `usage: upright <command> [options]

commands:
  random --seed S [--count K] [--world W]
                                        print a JSON array of K valid random genomes (born in world W)
  evaluate FILE|- [--generation G] [--build B] [--dt DT] [--world W]
                                        score a genome (or an array of genomes) from a JSON file or stdin
  phenotype FILE|- [--world W] [--generation G] [--index K]
                                        print a genome's developed body, brain and evaluation parameters
                                        as JSON, for another engine (the ODE oracle, docs/oracle.md)
  evolve --preset P [--world W] [--population N] [--generations G] [--elite E] [--seed S] [--workers W] [--db PATH] [--redis URL]
         [--set PATH=VALUE]...          breed a new run; progress on stderr, a JSON summary on stdout
                                        (--world authors: the paper's own world and printed f_min, docs/RESULTS.md)
                                        (--set overrides any parameter: --set fitness.variant=authors-code)
                                        (--redis: evaluate on the workers of that Redis queue instead of local threads)
  resume RUN_ID [--workers W] [--db PATH] [--redis URL]
                                        continue a halted run where it stopped
  worker --redis URL [--concurrency N] [--lock-ms MS] [--status]
                                        evaluate queued creatures for --redis coordinators (docs/scale-out.md);
                                        --status prints the queue's workers and job counts
  serve [--host H] [--port P] [--db PATH] [--workers W] [--no-build] [--no-gallery]
                                        serve the dashboard and API (default http://127.0.0.1:3000);
                                        builds the client first when it is missing or stale; imports
                                        public/gallery.json.gz into an empty archive on its first start
  gallery --from DB:RUN[:TITLE]... [--description TEXT]... [--top K] [--keep FILE] [--out FILE]
                                        write a gallery file (default public/gallery.json.gz; gzip when FILE ends in .gz): per run its
                                        parameters, statistics, the best creature of each generation and
                                        the K (default 5) best distinct scores of the last, with all
                                        their ancestors; --keep: the runs of that gallery file first, as they are
  gallery --import FILE [--db PATH]     add a gallery file's runs to an archive now
  stats --preset P --random N [--seed S] [--generation G] [--world W] [--engine rapier|ode] [--workers W] [--set PATH=VALUE]... [--json]
                                        score N random creatures (a run's first N generation-0 tries) by P's fitness at
                                        generation G: count, mean, sd, median, max, share ≥ 0.5 and ≥ 10, flagged
  runs [--db PATH] [--json]             list runs
  export RUN_ID [--db PATH] [--format jsonl|alife] [--positions]
                                        one JSON line per creature, or the ALife phylogeny CSV
  report RUN_ID [--db PATH] [--out DIR] [--generation K]
                                        figures (PNG) and summary.json for docs/RESULTS.md, from the archive
  trace CREATURE_ID [--db PATH] [--every SECONDS] [--json]
                                        simulate an archived creature again and print its gait class, its head's
                                        path and height against the threshold, its highest box and the boxes
                                        on the ground every SECONDS (default every step, 10 ms at most)
  help                                  this text

presets: ${PRESET_NAMES.map((p) => `${p} (${PRESETS[p].description})`).join('\n         ')}
default database: ${'data/upright.db'}`;

function intOption(value: string | undefined, name: string, fallback: number | undefined, min: number, max: number): number {
  if (value === undefined) {
    if (fallback === undefined) throw new UsageError(`--${name} is required`);
    return fallback;
  }
  if (!/^-?\d+$/.test(value)) throw new UsageError(`--${name} must be an integer, got "${value}"`);
  const n = Number(value);
  if (!Number.isSafeInteger(n) || n < min || n > max) throw new UsageError(`--${name} must be between ${min} and ${max}, got ${value}`);
  return n;
}

async function cmdRandom(args: string[]): Promise<void> {
  const { values } = parseArgs({ args, options: { seed: { type: 'string' }, count: { type: 'string' }, world: { type: 'string' } }, strict: true });
  const seed = intOption(values.seed, 'seed', undefined, 0, Number.MAX_SAFE_INTEGER);
  const count = intOption(values.count, 'count', 1, 1, 10000);
  const priors = worldPriors(worldOption(values.world));
  const kernel = await loadNodeKernel();
  const genomes = Array.from({ length: count }, (_, i) => randomGenome(Rng.from(seed, i), kernel, priors).genome);
  process.stdout.write(JSON.stringify(genomes) + '\n');
}

function worldOption(value: string | undefined): WorldName {
  try {
    return parseWorldName(value);
  } catch (e) {
    throw new UsageError(`--world: ${(e as Error).message}`);
  }
}

/** A run's parameters from --preset, --world and --set (and overrides of the command's own). */
function runParamsOption(
  values: { preset?: string; world?: string; set?: string[] },
  overrides: Partial<EvolutionParams> = {},
): { preset: PresetName; world: WorldName; params: EvolutionParams } {
  const preset = values.preset as PresetName | undefined;
  if (!preset || !PRESET_NAMES.includes(preset)) throw new UsageError(`--preset must be one of ${PRESET_NAMES.join(', ')}`);
  const world = worldOption(values.world);
  try {
    return { preset, world, params: applySettings(presetParams(preset, overrides, world), values.set ?? []) };
  } catch (e) {
    const issues = (e as { issues?: { path: PropertyKey[]; message: string }[] }).issues;
    const what = issues ? issues.map((i) => `${i.path.map(String).join('.') || '(parameters)'}: ${i.message}`).join('; ') : (e as Error).message;
    throw new UsageError(`invalid parameters: ${what}`);
  }
}

function readInput(file: string): string {
  try {
    return file === '-' ? readFileSync(0, 'utf8') : readFileSync(file, 'utf8');
  } catch (e) {
    throw new UsageError(`cannot read ${file === '-' ? 'stdin' : file}: ${(e as Error).message}`);
  }
}

async function cmdEvaluate(args: string[]): Promise<void> {
  const { values, positionals } = parseArgs({
    args,
    options: { generation: { type: 'string' }, build: { type: 'string' }, dt: { type: 'string' }, world: { type: 'string' } },
    allowPositionals: true,
    strict: true,
  });
  if (positionals.length !== 1) throw new UsageError('evaluate takes one FILE (or - for stdin)');
  const world = worldOption(values.world);
  const generation = intOption(values.generation, 'generation', 0, 0, 100000);
  const build = (values.build ?? DEFAULT_SIM_PARAMS.rapierBuild) as RapierBuild;
  if (!RAPIER_BUILDS.includes(build)) throw new UsageError(`--build must be one of ${RAPIER_BUILDS.join(', ')}`);
  const sim: { rapierBuild: RapierBuild; dt?: number } = { rapierBuild: build };
  if (values.dt !== undefined) {
    const dt = Number(values.dt);
    const b = boundsOf('sim.dt');
    if (!numberSchema(b).safeParse(dt).success) throw new UsageError(`--dt must be a number in ${formatInterval(b)}, got "${values.dt}"`);
    sim.dt = dt;
  }
  const text = readInput(positionals[0]);
  let data: unknown;
  try {
    data = JSON.parse(text);
  } catch (e) {
    throw new UsageError(`input is not valid JSON: ${(e as Error).message}`);
  }
  const many = Array.isArray(data);
  const items = many ? (data as unknown[]) : [data];
  if (items.length === 0) throw new UsageError('input is an empty array: no genome to evaluate');
  const genomes: Genome[] = items.map((item, i) => {
    try {
      return parseGenome(item);
    } catch (e) {
      throw new UsageError(many ? `genome ${i}: ${(e as Error).message}` : (e as Error).message);
    }
  });
  const params = worldEvaluationParams(world, { sim, generation });
  const engine = await loadNodeEngine(build);
  const results = genomes.map((g) => evaluate(engine, g, params));
  const invalid = results.findIndex((r) => r.flags.includes('invalid-body'));
  process.stdout.write(JSON.stringify(many ? results : results[0]) + '\n');
  if (invalid >= 0) {
    throw new UsageError(`genome ${invalid} is not a valid body: ${results[invalid].notes.join('; ')}`);
  }
}

function openArchive(path: string | undefined): Archive {
  try {
    return Archive.open(path ?? DEFAULT_DB);
  } catch (e) {
    throw new UsageError(`cannot open the archive ${path ?? DEFAULT_DB}: ${(e as Error).message}`);
  }
}

/** The evaluator of evolve and resume: the local pool, or the workers of a Redis queue (connected before any run is touched). */
async function openEvaluator(workers: number | undefined, redis?: string): Promise<Evaluator> {
  return redis
    ? await import('./queue.ts').then((q) => q.QueueEvaluator.create({ url: redis, onStatus: q.queueStatusPrinter() }).catch(unreachable))
    : await WorkerPool.create(workers === undefined ? {} : { workers });
}

async function runWithPool(archive: Archive, runId: number, pool: Evaluator): Promise<void> {
  let kernel;
  try {
    kernel = await loadNodeKernel();
  } catch (e) {
    await pool.close();
    archive.close();
    throw e;
  }
  const controller = new AbortController();
  const stop = () => {
    process.stderr.write('\nupright: pausing: finishing the creatures in flight (Ctrl-C again to quit at once)\n');
    if (controller.signal.aborted) process.exit(130);
    controller.abort();
  };
  process.on('SIGINT', stop);
  process.on('SIGTERM', stop);
  try {
    const s = await evolve({ archive, evaluator: pool, kernel, runId, onProgress: progressPrinter(), signal: controller.signal });
    process.stdout.write(JSON.stringify({ runId, status: s.status, generations: s.generations, best: s.best }) + '\n');
  } catch (e) {
    archive.setRunStatus(runId, 'failed', (e as Error).message);
    throw e;
  } finally {
    process.off('SIGINT', stop);
    process.off('SIGTERM', stop);
    await pool.close();
    archive.close();
  }
}

async function cmdEvolve(args: string[]): Promise<void> {
  const { values } = parseArgs({
    args,
    options: {
      preset: { type: 'string' },
      population: { type: 'string' },
      generations: { type: 'string' },
      elite: { type: 'string' },
      seed: { type: 'string' },
      workers: { type: 'string' },
      db: { type: 'string' },
      redis: { type: 'string' },
      set: { type: 'string', multiple: true },
      world: { type: 'string' },
    },
    strict: true,
  });
  const redis = redisOption(values.redis, values.workers);
  const overrides: Record<string, number> = {};
  for (const k of ['population', 'generations', 'elite'] as const) {
    const b = boundsOf(k);
    if (values[k] !== undefined) overrides[k] = intOption(values[k], k, undefined, b.min!, b.max!);
  }
  const seed = intOption(values.seed, 'seed', 1, SEED_RANGE.min, SEED_RANGE.max);
  const workers = values.workers === undefined ? undefined : intOption(values.workers, 'workers', undefined, 1, 256);
  const { preset, world, params } = runParamsOption(values, overrides);
  const archive = openArchive(values.db);
  // The evaluator first: a run is created only once something can evaluate it (an unreachable
  // Redis must not leave a run "running" that a later serve would evolve on its own pool).
  let pool: Evaluator;
  try {
    pool = await openEvaluator(workers, redis);
  } catch (e) {
    archive.close();
    throw e;
  }
  const run = archive.createRun({ preset, seed, params });
  process.stderr.write(`run ${run.id}: ${preset}${world === 'metric' ? '' : ` in the ${world} world`}, population ${params.population}, elite ${params.elite}, generations ${params.generations}, seed ${seed}\n`);
  await runWithPool(archive, run.id, pool);
}

async function cmdResume(args: string[]): Promise<void> {
  const { values, positionals } = parseArgs({
    args,
    options: { db: { type: 'string' }, workers: { type: 'string' }, redis: { type: 'string' } },
    allowPositionals: true,
    strict: true,
  });
  const redis = redisOption(values.redis, values.workers);
  if (positionals.length !== 1) throw new UsageError('resume takes one RUN_ID');
  const runId = intOption(positionals[0], 'RUN_ID', undefined, 1, Number.MAX_SAFE_INTEGER);
  const workers = values.workers === undefined ? undefined : intOption(values.workers, 'workers', undefined, 1, 256);
  const archive = openArchive(values.db);
  const run = archive.getRun(runId);
  if (!run) {
    archive.close();
    throw new UsageError(`no run ${runId} in ${values.db ?? DEFAULT_DB}`);
  }
  if (run.status === 'finished') {
    archive.close();
    throw new UsageError(`run ${runId} is already finished`);
  }
  let pool: Evaluator;
  try {
    pool = await openEvaluator(workers, redis);
  } catch (e) {
    archive.close();
    throw e;
  }
  await runWithPool(archive, runId, pool);
}

async function cmdStats(args: string[]): Promise<void> {
  const { values } = parseArgs({
    args,
    options: {
      preset: { type: 'string' },
      random: { type: 'string' },
      seed: { type: 'string' },
      generation: { type: 'string' },
      world: { type: 'string' },
      engine: { type: 'string' },
      workers: { type: 'string' },
      set: { type: 'string', multiple: true },
      json: { type: 'boolean' },
    },
    strict: true,
  });
  const count = intOption(values.random, 'random', undefined, 1, 1_000_000);
  const seed = intOption(values.seed, 'seed', 1, SEED_RANGE.min, SEED_RANGE.max);
  const generation = intOption(values.generation, 'generation', 0, 0, 100000);
  const workers = values.workers === undefined ? undefined : intOption(values.workers, 'workers', undefined, 1, 256);
  const engine = values.engine ?? 'rapier';
  if (engine !== 'rapier' && engine !== 'ode') throw new UsageError(`--engine must be rapier or ode, got "${engine}"`);
  const { preset, world, params } = runParamsOption(values);
  const kernel = await loadNodeKernel();
  const { randomStats, randomCreatures, statsOf } = await import('./stats.ts');
  let stats;
  if (engine === 'ode') {
    const { oracleEvaluate, oracleUnavailable } = await import('./oracle.ts');
    const why = oracleUnavailable();
    if (why) throw new UsageError(`--engine ode: the ODE oracle cannot be built here: ${why}`);
    const genomes = randomCreatures(params, seed, count, kernel);
    // the oracle is the authors' world as they ran it: 1 ms steps, whatever dt Rapier uses
    const odeParams = oracleParams(evaluationParamsFor(params, generation));
    stats = statsOf(await oracleEvaluate(genomes, odeParams, { kernel, concurrency: workers }));
  } else {
    const pool = await WorkerPool.create(workers === undefined ? {} : { workers });
    try {
      ({ stats } = await randomStats(pool, params, { seed, count, generation, kernel }));
    } finally {
      await pool.close();
    }
  }
  const out = { preset, world, engine, seed, generation, ...stats };
  if (values.json) process.stdout.write(JSON.stringify(out) + '\n');
  else {
    const pct = (x: number) => `${(100 * x).toFixed(2)}%`;
    process.stdout.write(
      `${count} random creatures, ${preset} at generation ${generation}, ${world} world (${engine}): mean ${stats.mean.toPrecision(4)}, sd ${stats.sd.toPrecision(4)}, ` +
        `median ${stats.median.toPrecision(4)}, max ${stats.max.toPrecision(4)}, ≥ 0.5: ${pct(stats.shareAtLeast['0.5'])}, ≥ 10: ${pct(stats.shareAtLeast['10'])}, flagged ${stats.flagged}\n`,
    );
  }
}

async function cmdRuns(args: string[]): Promise<void> {
  const { values } = parseArgs({ args, options: { db: { type: 'string' }, json: { type: 'boolean' } }, strict: true });
  const archive = openArchive(values.db);
  try {
    const runs = archive.listRuns();
    if (values.json) {
      process.stdout.write(JSON.stringify(runs.map((r) => ({ id: r.id, status: r.status, preset: r.preset, seed: r.seed, generation: r.generation, createdAt: r.createdAt }))) + '\n');
    } else {
      for (const r of runs) process.stdout.write(`${String(r.id).padStart(4)}  ${r.status.padEnd(9)} ${r.preset.padEnd(12)} seed ${r.seed}  generation ${r.generation}  ${r.createdAt}\n`);
    }
  } finally {
    archive.close();
  }
}

async function cmdExport(args: string[]): Promise<void> {
  const { values, positionals } = parseArgs({
    args,
    options: { db: { type: 'string' }, format: { type: 'string' }, positions: { type: 'boolean' } },
    allowPositionals: true,
    strict: true,
  });
  if (positionals.length !== 1) throw new UsageError('export takes one RUN_ID');
  const runId = intOption(positionals[0], 'RUN_ID', undefined, 1, Number.MAX_SAFE_INTEGER);
  const format = values.format ?? 'jsonl';
  if (format !== 'jsonl' && format !== 'alife') throw new UsageError('--format must be jsonl or alife');
  const archive = openArchive(values.db);
  try {
    if (!archive.getRun(runId)) throw new UsageError(`no run ${runId} in ${values.db ?? DEFAULT_DB}`);
    if (format === 'alife') {
      if (values.positions) throw new UsageError('--positions applies to --format jsonl only (the phylogeny CSV is made of ids)');
      // the ALife data standard's phylogeny CSV: id, ancestor_list, origin_time (+ fitness, operator)
      process.stdout.write(alifeCsv(archive.pedigree(runId)));
      return;
    }
    // Ids follow the order creatures finished in, which varies from run to run; a creature's place,
    // (generation, index), does not: parentsAt gives the parents by place, and --positions leaves the
    // ids out altogether, so that two runs of the same seed and parameters export the same text.
    const PLACE = 2 ** 21; // above any index (populations are at most 100,000)
    const at = new Map<number, number>(); // id → generation · PLACE + index, for the parents that follow
    const place = (id: number | null) => {
      const p = id === null ? undefined : at.get(id);
      return p === undefined ? null : [Math.floor(p / PLACE), p % PLACE];
    };
    for (const c of archive.iterateCreatures(runId)) {
      at.set(c.id, c.generation * PLACE + c.index);
      const line = {
        ...(values.positions ? {} : { id: c.id }),
        generation: c.generation,
        index: c.index,
        genome: c.genome,
        fitness: c.fitness,
        area: c.area,
        damage: c.damage,
        flags: c.flags,
        gait: c.gait,
        ...(values.positions ? {} : { parents: [c.parentA, c.parentB] }),
        parentsAt: [place(c.parentA), place(c.parentB)],
        operator: c.operator,
        elite: c.elite,
      };
      process.stdout.write(JSON.stringify(line) + '\n');
    }
  } finally {
    archive.close();
  }
}

async function cmdServe(args: string[]): Promise<void> {
  const { values } = parseArgs({
    args,
    options: {
      host: { type: 'string' },
      port: { type: 'string' },
      db: { type: 'string' },
      workers: { type: 'string' },
      'no-build': { type: 'boolean' },
      'no-gallery': { type: 'boolean' },
    },
    strict: true,
  });
  const port = intOption(values.port, 'port', 3000, 0, 65535);
  const workers = values.workers === undefined ? undefined : intOption(values.workers, 'workers', undefined, 1, 256);
  const { createServer, DEFAULT_CLIENT_DIR } = await import('./app.ts');
  const { DEFAULT_GALLERY } = await import('./gallery.ts');
  const { ensureClientBuilt } = await import('./build-client.ts');
  if (!values['no-build']) {
    try {
      await ensureClientBuilt(DEFAULT_CLIENT_DIR);
    } catch (e) {
      // the API and the runs matter more than the pages: serve them anyway
      process.stderr.write(`upright: the client build failed, serving the API only: ${(e as Error).message}\n`);
    }
  }
  let server;
  try {
    server = await createServer({
      db: values.db ?? DEFAULT_DB,
      host: values.host ?? '127.0.0.1',
      port,
      workers,
      gallery: values['no-gallery'] ? null : DEFAULT_GALLERY,
    });
  } catch (e) {
    throw new UsageError((e as Error).message);
  }
  process.stderr.write(`upright: serving ${server.url} (archive ${values.db ?? DEFAULT_DB})\n`);
  const shutdown = () => {
    process.stderr.write('upright: shutting down; running runs resume on the next start\n');
    server.close().then(() => process.exit(0));
  };
  process.on('SIGINT', shutdown);
  process.on('SIGTERM', shutdown);
}

async function cmdReport(args: string[]): Promise<void> {
  const { values, positionals } = parseArgs({
    args,
    options: { db: { type: 'string' }, out: { type: 'string' }, generation: { type: 'string' }, 'no-png': { type: 'boolean' } },
    allowPositionals: true,
    strict: true,
  });
  if (positionals.length !== 1) throw new UsageError('report takes one RUN_ID');
  const runId = intOption(positionals[0], 'RUN_ID', undefined, 1, Number.MAX_SAFE_INTEGER);
  const generation = values.generation === undefined ? undefined : intOption(values.generation, 'generation', undefined, 0, 100000);
  const archive = openArchive(values.db);
  try {
    if (!archive.getRun(runId)) throw new UsageError(`no run ${runId} in ${values.db ?? DEFAULT_DB}`);
    const { writeReport } = await import('./report.ts');
    const out = values.out ?? `docs/figures/run-${runId}`;
    const s = await writeReport(archive, runId, out, { generation, png: !values['no-png'] });
    process.stdout.write(JSON.stringify({ out, generations: s.generations.length, screening: s.screening, contributors: s.contributionsToFittest.contributors }) + '\n');
  } finally {
    archive.close();
  }
}

async function cmdTrace(args: string[]): Promise<void> {
  const { values, positionals } = parseArgs({
    args,
    options: { db: { type: 'string' }, every: { type: 'string' }, json: { type: 'boolean' } },
    allowPositionals: true,
    strict: true,
  });
  if (positionals.length !== 1) throw new UsageError('trace takes one CREATURE_ID');
  const id = intOption(positionals[0], 'CREATURE_ID', undefined, 1, Number.MAX_SAFE_INTEGER);
  const every = values.every === undefined ? undefined : Number(values.every); // default: every step, 10 ms at most
  if (every !== undefined && (!Number.isFinite(every) || every <= 0 || every > 600)) throw new UsageError(`--every must be a number of seconds in (0, 600], got "${values.every}"`);
  const archive = openArchive(values.db);
  try {
    const c = archive.getCreature(id);
    if (!c) throw new UsageError(`no creature ${id} in ${values.db ?? DEFAULT_DB}`);
    const run = archive.getRun(c.runId)!;
    const params = evaluationParamsFor(run.params, c.generation);
    const { traceCreature, formatTrace } = await import('./trace.ts');
    const trace = traceCreature(await loadNodeEngine(params.sim.rapierBuild), c.genome, params, every);
    const replayed = trace.result.fitness === c.fitness ? 'replays its archived score exactly' : `MISMATCH: archived ${c.fitness}, replayed ${trace.result.fitness}`;
    if (values.json) {
      process.stdout.write(JSON.stringify({ id, runId: c.runId, generation: c.generation, fitness: c.fitness, replayed: trace.result.fitness, z0: trace.z0, sampleSteps: trace.sampleSteps, sampleSeconds: trace.sampleSeconds, summary: trace.summary, samples: trace.samples }) + '\n');
    } else {
      process.stdout.write(`creature ${id} (run ${c.runId}, generation ${c.generation}): fitness ${c.fitness}; ${replayed}\n${formatTrace(trace)}\n`);
    }
    if (trace.result.fitness !== c.fitness) process.exitCode = 1;
  } finally {
    archive.close();
  }
}

/** `--from DB:RUN[:TITLE]`: the archive path runs up to the first `:RUN` (digits) that ends the spec or precedes the title. */
function parseFromSpec(spec: string): { db: string; runId: number; title?: string } {
  const m = /^(.+?):(\d{1,15})(?::(.*))?$/s.exec(spec);
  if (!m) throw new UsageError(`--from must be DB:RUN or DB:RUN:TITLE (e.g. data/paper-b.db:1:Paper B), got "${spec}"`);
  const runId = Number(m[2]);
  if (runId < 1) throw new UsageError(`--from ${spec}: the run id must be a positive integer`);
  const title = m[3]?.trim();
  if (m[3] !== undefined && !title) throw new UsageError(`--from ${spec}: the title after the run id is empty`);
  return { db: m[1], runId, ...(title ? { title } : {}) };
}

async function cmdGallery(args: string[]): Promise<void> {
  const { values, positionals } = parseArgs({
    args,
    options: {
      from: { type: 'string', multiple: true },
      description: { type: 'string', multiple: true },
      top: { type: 'string' },
      out: { type: 'string' },
      import: { type: 'string' },
      db: { type: 'string' },
      keep: { type: 'string' },
    },
    allowPositionals: true,
    strict: true,
  });
  if (positionals.length) throw new UsageError(`gallery takes no positional arguments (got "${positionals[0]}"): name runs with --from DB:RUN`);
  const { DEFAULT_GALLERY, buildGalleryRun, encodeGalleryFile, galleryOf, importGalleryFile, readGallery } = await import('./gallery.ts');
  const { GalleryError } = await import('../shared/gallery.ts');
  const toUsage = (e: unknown) => (e instanceof GalleryError ? new UsageError(e.message) : e);

  if (values.import !== undefined) {
    if (values.from || values.description || values.top !== undefined || values.out !== undefined || values.keep !== undefined) {
      throw new UsageError('--import adds a gallery file to the archive --db: it takes no --from, --description, --top, --keep or --out');
    }
    if (!existsSync(values.import)) throw new UsageError(`no gallery file at ${values.import}`);
    const archive = openArchive(values.db);
    try {
      const r = importGalleryFile(archive, values.import);
      process.stdout.write(JSON.stringify({ db: values.db ?? DEFAULT_DB, runs: r.runs, titles: r.gallery.runs.map((x) => x.title) }) + '\n');
    } catch (e) {
      throw toUsage(e);
    } finally {
      archive.close();
    }
    return;
  }

  if (values.db !== undefined) throw new UsageError('--db is for --import; name the runs of a gallery with --from DB:RUN');
  const specs = (values.from ?? []).map(parseFromSpec);
  if (specs.length === 0) throw new UsageError('gallery needs at least one --from DB:RUN[:TITLE] (or --import FILE)');
  const descriptions = values.description ?? [];
  if (descriptions.length > 0 && descriptions.length !== specs.length) {
    throw new UsageError(`--description is given ${descriptions.length} times for ${specs.length} --from: give one per run, in the same order, or none`);
  }
  const seen = new Set<string>();
  for (const s of specs) {
    const key = `${resolve(s.db)}:${s.runId}`;
    if (seen.has(key)) throw new UsageError(`--from ${s.db}:${s.runId} is given twice`);
    seen.add(key);
    if (!existsSync(s.db)) throw new UsageError(`--from ${s.db}:${s.runId}: no archive at ${s.db}`);
  }
  const top = intOption(values.top, 'top', 5, 0, 1000);
  const out = values.out ?? DEFAULT_GALLERY;
  let kept: GalleryRun[] = [];
  if (values.keep !== undefined) {
    if (!existsSync(values.keep)) throw new UsageError(`--keep ${values.keep}: no gallery file there`);
    try {
      kept = readGallery(values.keep).gallery.runs;
    } catch (e) {
      throw e instanceof GalleryError ? new UsageError(`--keep ${values.keep}: ${e.message}`) : e;
    }
  }

  const runs = [];
  for (const [i, s] of specs.entries()) {
    const archive = openArchive(s.db);
    try {
      const run = archive.getRun(s.runId);
      if (!run) throw new UsageError(`--from ${s.db}:${s.runId}: no run ${s.runId} in ${s.db}`);
      const g = buildGalleryRun(archive, { runId: s.runId, title: s.title, description: descriptions[i] }, { top });
      const last = g.generations.at(-1)!.generation;
      if (run.status !== 'finished') {
        process.stderr.write(`upright: run ${s.runId} of ${s.db} is ${run.status}: the gallery holds its complete generations 0–${last}\n`);
      }
      runs.push({ run: g, db: s.db, last });
    } catch (e) {
      throw e instanceof GalleryError ? new UsageError(`--from ${s.db}:${s.runId}: ${e.message}`) : e;
    } finally {
      archive.close();
    }
  }
  let gallery;
  try {
    gallery = galleryOf([...kept, ...runs.map((r) => r.run)]);
  } catch (e) {
    throw toUsage(e);
  }
  const text = JSON.stringify(gallery) + '\n';
  mkdirSync(dirname(resolve(out)), { recursive: true });
  // a whole file or the old one: the server may read it at any moment
  const tmp = `${out}.${process.pid}.tmp`;
  const bytes = encodeGalleryFile(out, text);
  writeFileSync(tmp, bytes);
  renameSync(tmp, out);
  const summary = {
    out: relative(process.cwd(), resolve(out)) || out,
    bytes: bytes.length,
    jsonBytes: Buffer.byteLength(text),
    creatures: gallery.runs.reduce((n, r) => n + r.creatures.length, 0),
    kept: kept.map((r) => r.title),
    runs: runs.map(({ run, db, last }) => ({
      title: run.title,
      from: `${db}:${run.source.runId}`,
      generations: `0–${last}`,
      creatures: run.creatures.length,
      featured: run.creatures.filter((c) => c.featured !== null).length,
      of: run.source.creatures,
    })),
  };
  process.stdout.write(JSON.stringify(summary) + '\n');
}

function redisOption(url: string | undefined, workers: string | undefined): string | undefined {
  if (url === undefined) return undefined;
  if (!/^rediss?:\/\//.test(url)) throw new UsageError(`--redis must be a redis:// or rediss:// URL, got "${url}"`);
  if (workers !== undefined) throw new UsageError('--workers sizes the local pool; with --redis, start workers with ./bin/upright worker');
  return url;
}

/** Redis could not be reached (or is too old for BullMQ): a message, not a stack trace. */
function unreachable(e: Error): never {
  throw new UsageError(e.message);
}

async function cmdWorker(args: string[]): Promise<void> {
  const { values } = parseArgs({
    args,
    options: { redis: { type: 'string' }, concurrency: { type: 'string' }, 'lock-ms': { type: 'string' }, status: { type: 'boolean' } },
    strict: true,
  });
  const url = redisOption(values.redis, undefined);
  if (!url) throw new UsageError('--redis URL is required');
  if (values.status) {
    const { queueStatus } = await import('./queue.ts');
    process.stdout.write(JSON.stringify(await queueStatus(url).catch(unreachable)) + '\n');
    return;
  }
  const concurrency = intOption(values.concurrency, 'concurrency', availableParallelism(), 1, 256);
  const { runQueueWorker, DEFAULT_LOCK_MS } = await import('./queue-worker.ts');
  const lockMs = intOption(values['lock-ms'], 'lock-ms', DEFAULT_LOCK_MS, 500, 3_600_000);
  await runQueueWorker({ url, concurrency, lockMs });
}

async function main(argv: string[]): Promise<void> {
  const [cmd, ...rest] = argv;
  switch (cmd) {
    case 'random':
      return cmdRandom(rest);
    case 'evaluate':
      return cmdEvaluate(rest);
    case 'phenotype':
      return cmdPhenotype(rest);
    case 'evolve':
      return cmdEvolve(rest);
    case 'resume':
      return cmdResume(rest);
    case 'stats':
      return cmdStats(rest);
    case 'runs':
      return cmdRuns(rest);
    case 'serve':
      return cmdServe(rest);
    case 'worker':
      return cmdWorker(rest);
    case 'report':
      return cmdReport(rest);
    case 'export':
      return cmdExport(rest);
    case 'gallery':
      return cmdGallery(rest);
    case 'trace':
      return cmdTrace(rest);
    case undefined:
    case 'help':
    case '--help':
    case '-h':
      process.stdout.write(USAGE + '\n');
      return;
    default:
      throw new UsageError(`unknown command "${cmd}"\n${USAGE}`);
  }
}

// A reader that stops early (`| head`) closes the pipe: stop quietly, as Unix tools do, instead of
// dying on an unhandled EPIPE. Output to stdout is finished, so the command exits 0 at once; a closed
// stderr only loses messages nobody reads (an evolution goes on, and its archive says how it went).
process.stdout.on('error', (e: NodeJS.ErrnoException) => {
  if (e.code === 'EPIPE') process.exit(0);
  throw e;
});
process.stderr.on('error', (e: NodeJS.ErrnoException) => {
  if (e.code !== 'EPIPE') throw e;
});

main(process.argv.slice(2)).catch((e: unknown) => {
  const known = e instanceof UsageError || e instanceof GenomeError || (e as { code?: string })?.code?.startsWith?.('ERR_PARSE_ARGS');
  process.stderr.write(`upright: ${known ? (e as Error).message : (e as Error)?.stack ?? String(e)}\n`);
  process.exit(known ? 2 : 1);
});
