/**
 * Creature-core benchmark: `npm run bench [-- --json] [-- --build B | --all-builds]
 * [-- --per-world K] [-- --reps N] [-- --count N] [-- --authors-count N] [-- --authors-seconds S] [-- --no-authors]`.
 *
 * On a fixed, seeded reference set (the first `count` viable random genomes of
 * seed 4242, 7.5 s each, the metric world at dt = 10 ms) it times every
 * creature alone in a world of its own, as evaluate() and the browser run it,
 * and K per world, as the Node evaluator runs it (shared/world-batch.ts), and
 * inside both the time spent in Rapier's world.step() (World.prototype.step
 * wrapped). Per creature-step:
 *   soloBareStepMicros     world.step() with one creature per world: the engine's own cost
 *   soloFullStepMicros     the whole Simulation.step() alone (state read, guards, fitness, kernel, motors, world.step)
 *   bareStepMicros         world.step() per creature with K per world
 *   fullStepMicros         the whole evaluator step per creature, K per world, as evolution runs it
 *   overheadRatio          fullStepMicros / bareStepMicros (what is ours, on top of Rapier's)
 *   speedupVsSoloBare      soloBareStepMicros / fullStepMicros (goal ≥ 1)
 *   simSecondsPerCoreSecond  simulated seconds per second of one core, K per world (goal ≥ 250)
 * and the same in the authors' world (`authors`: the first `authors-count`
 * genomes of seed 4242 under its priors, `authors-seconds` s each) at its own
 * dt (shared/worlds.ts) and, `authors1ms`, at the authors' code's 1 ms step. Each rep interleaves the alone and batched passes (the first rep
 * warms the JIT and is not counted); figures are medians over reps, `best`
 * the best (smallest time, largest rate).
 *
 * Times are CPU time (`--clock cpu`, the default: process.cpuUsage() over a
 * pass, so time spent waiting for a core on a shared machine does not count),
 * with Rapier's share of each pass as the wall clock measured it inside that
 * pass; `--clock wall` gives wall time throughout.
 */
import { parseArgs } from 'node:util';
import { loadNodeEngine } from '../../server/node-engine.ts';
import { DEFAULT_PER_WORLD } from '../../server/evaluator.ts';
import { DEFAULT_SIM_PARAMS, RAPIER_BUILDS, type EvaluationParams, type RapierBuild } from '../../shared/params.ts';
import { randomGenome } from '../../shared/random-genome.ts';
import { develop } from '../../shared/develop.ts';
import { Rng } from '../../shared/rng.ts';
import { type EvaluationResult, evaluate } from '../../shared/simulate.ts';
import { evaluateBatched } from '../../shared/world-batch.ts';
import { AUTHORS_DT, type WorldName, worldEvaluationParams, worldPriors } from '../../shared/worlds.ts';
import type { Engine } from '../../shared/engine.ts';
import type { Genome } from '../../shared/genome.ts';

const { values } = parseArgs({
  options: {
    json: { type: 'boolean' },
    build: { type: 'string' },
    'all-builds': { type: 'boolean' },
    reps: { type: 'string' },
    'per-world': { type: 'string' },
    count: { type: 'string' },
    'authors-count': { type: 'string' },
    'authors-seconds': { type: 'string' },
    'no-authors': { type: 'boolean' },
    clock: { type: 'string' },
  },
});
const clock = values.clock ?? 'cpu';
if (clock !== 'cpu' && clock !== 'wall') throw new Error('--clock is cpu or wall');
const reps = Number(values.reps ?? 3);
const perWorld = Number(values['per-world'] ?? DEFAULT_PER_WORLD);
const count = Number(values.count ?? 48);
const authorsCount = Number(values['authors-count'] ?? 24);
const authorsSeconds = Number(values['authors-seconds'] ?? 2);

const median = (xs: number[]) => {
  const s = [...xs].sort((x, y) => x - y);
  return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2;
};

/** Milliseconds in Rapier's world.step() so far, for every world of this engine's Rapier. */
function stepTimer(engine: Engine): () => number {
  const proto = engine.rapier.World.prototype as { step: (...a: unknown[]) => void; __timed?: { ms: number } };
  if (!proto.__timed) {
    const raw = proto.step;
    const timed = { ms: 0 };
    proto.__timed = timed;
    proto.step = function (this: unknown, ...a: unknown[]) {
      const t = performance.now();
      raw.apply(this, a);
      timed.ms += performance.now() - t;
    };
  }
  const timed = proto.__timed;
  return () => timed.ms;
}

interface Figures {
  soloBareStepMicros: number;
  soloFullStepMicros: number;
  bareStepMicros: number;
  fullStepMicros: number;
  overheadRatio: number;
  speedupVsSoloBare: number;
  simSecondsPerCoreSecond: number;
}

/** Times the set alone and K per world, interleaved over reps; checks the batched results equal the solo ones. */
function measureSet(engine: Engine, genomes: readonly Genome[], params: EvaluationParams): { figures: Figures; best: Figures; steps: number } {
  const bareMs = stepTimer(engine);
  const per: Record<keyof Figures, number[]> = {
    soloBareStepMicros: [],
    soloFullStepMicros: [],
    bareStepMicros: [],
    fullStepMicros: [],
    overheadRatio: [],
    speedupVsSoloBare: [],
    simSecondsPerCoreSecond: [],
  };
  let steps = 0;
  let expected: string | null = null;
  for (let rep = 0; rep < reps + 1; rep++) {
    const pass = (batched: boolean) => {
      const b0 = bareMs();
      const c0 = process.cpuUsage();
      const t0 = performance.now();
      const results: EvaluationResult[] = batched
        ? evaluateBatched(engine, genomes.map((genome) => ({ genome, params })), { perWorld }).results
        : genomes.map((g) => evaluate(engine, g, params));
      const wall = performance.now() - t0;
      const c = process.cpuUsage(c0);
      const bareWall = bareMs() - b0;
      const n = results.reduce((k, r) => k + r.steps, 0);
      const json = JSON.stringify(results);
      if (expected === null) expected = json;
      else if (json !== expected) throw new Error('batched results differ from the solo ones');
      if (clock === 'wall') return { bare: bareWall, full: wall, steps: n };
      // CPU time; Rapier's share of it as the wall clock saw it in this same pass
      const cpu = (c.user + c.system) / 1000;
      return { bare: (cpu * bareWall) / wall, full: cpu, steps: n };
    };
    const order = rep % 2 ? [true, false] : [false, true];
    const r = Object.fromEntries(order.map((b) => [b ? 'batched' : 'solo', pass(b)])) as Record<'solo' | 'batched', ReturnType<typeof pass>>;
    if (rep === 0) continue; // warm-up
    steps = r.solo.steps;
    const us = (ms: number) => (ms * 1000) / steps;
    per.soloBareStepMicros.push(us(r.solo.bare));
    per.soloFullStepMicros.push(us(r.solo.full));
    per.bareStepMicros.push(us(r.batched.bare));
    per.fullStepMicros.push(us(r.batched.full));
    per.overheadRatio.push(r.batched.full / r.batched.bare);
    per.speedupVsSoloBare.push(r.solo.bare / r.batched.full);
    per.simSecondsPerCoreSecond.push((steps * params.sim.dt) / (r.batched.full / 1000));
  }
  const pick = (f: (xs: number[]) => number, bigIsGood: (k: string) => boolean) =>
    Object.fromEntries(Object.entries(per).map(([k, xs]) => [k, bigIsGood(k) ? f(xs.map((x) => -x)) * -1 : f(xs)])) as unknown as Figures;
  const good = (k: string) => k === 'speedupVsSoloBare' || k === 'simSecondsPerCoreSecond';
  return { figures: pick(median, () => false), best: pick((xs) => Math.min(...xs), good), steps };
}

function referenceSet(engine: Engine, world: WorldName, n: number): { genomes: Genome[]; limbs: number[] } {
  const genomes = Array.from({ length: n }, (_, i) => randomGenome(Rng.from(4242, i), engine.kernel, worldPriors(world)).genome);
  return { genomes, limbs: genomes.map((g) => develop(g, engine.kernel).limbs.length) };
}

async function measure(build: RapierBuild) {
  const engine = await loadNodeEngine(build);
  const params = worldEvaluationParams('metric', { sim: { rapierBuild: build } });
  const set = referenceSet(engine, 'metric', count);
  const metric = measureSet(engine, set.genomes, params);
  const mean = (xs: number[]) => xs.reduce((a, b) => a + b, 0) / xs.length;
  let authors = null;
  let authors1ms = null;
  if (!values['no-authors']) {
    const aset = referenceSet(engine, 'authors', authorsCount);
    const inAuthors = (dt?: number) => {
      const ap = worldEvaluationParams('authors', { sim: { rapierBuild: build, ...(dt ? { dt } : {}) }, fitness: { baseSeconds: authorsSeconds } });
      const a = measureSet(engine, aset.genomes, ap);
      return { dt: ap.sim.dt, creatures: authorsCount, seconds: authorsSeconds, meanLimbs: mean(aset.limbs), steps: a.steps, ...a.figures, best: a.best };
    };
    authors = inAuthors();
    // the same again only if the world steps otherwise
    authors1ms = authors.dt === AUTHORS_DT ? authors : inAuthors(AUTHORS_DT);
  }
  return {
    rapierBuild: build,
    clock,
    perWorld,
    reps,
    dt: params.sim.dt,
    creatures: count,
    meanLimbs: mean(set.limbs),
    steps: metric.steps,
    ...metric.figures,
    best: metric.best,
    authors,
    authors1ms,
  };
}

const builds: RapierBuild[] = values['all-builds'] ? [...RAPIER_BUILDS] : [(values.build as RapierBuild) ?? DEFAULT_SIM_PARAMS.rapierBuild];
const results = [];
for (const b of builds) results.push(await measure(b));
if (values.json) {
  console.log(JSON.stringify(results.length === 1 ? results[0] : results));
} else {
  const line = (what: string, f: Figures) =>
    `  ${what.padEnd(8)} solo bare ${f.soloBareStepMicros.toFixed(1)} µs, solo full ${f.soloFullStepMicros.toFixed(1)} µs; K per world: bare ${f.bareStepMicros.toFixed(1)} µs, full ${f.fullStepMicros.toFixed(1)} µs, overhead ×${f.overheadRatio.toFixed(3)}; speedup vs solo bare ×${f.speedupVsSoloBare.toFixed(3)}; ${f.simSecondsPerCoreSecond.toFixed(1)} sim-s/core-s`;
  for (const r of results) {
    console.log(`${r.rapierBuild}, K = ${r.perWorld} per world, ${r.clock} time, medians of ${r.reps} reps, per creature-step:`);
    console.log(line(`metric`, r) + `  (${r.creatures} creatures, ${r.meanLimbs.toFixed(1)} limbs, dt ${r.dt})`);
    for (const a of new Set([r.authors, r.authors1ms])) if (a) console.log(line('authors', a) + `  (${a.creatures} creatures of ${a.seconds} s, ${a.meanLimbs.toFixed(1)} limbs, dt ${a.dt})`);
  }
}
