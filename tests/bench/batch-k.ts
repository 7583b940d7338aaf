/**
 * How many creatures per world: `node --import tsx tests/bench/batch-k.ts [--ks 1,2,4,8,12,15]
 * [--count 60] [--world metric|authors] [--seconds S] [--passes 3] [--build B] [--json]`.
 *
 * Evaluates the same seeded random creatures (the world's priors, seed 4242)
 * alone, each in its own world as evaluate() does ("solo"), and K per world
 * through WorldBatcher for each K, interleaved pass by pass so a drifting
 * machine does not favour one. Per creature-step it reports Rapier's
 * world.step() ("bare", timed by wrapping World.prototype.step) and the whole
 * evaluator step ("full"), as the min and median over passes, and checks
 * every batched result against the solo one, bit for bit. Times are CPU time
 * (`--clock cpu`, the default; Rapier's share of a pass as the wall clock saw
 * it), or wall time (`--clock wall`). `--lifetime L`: a world takes L × K
 * creatures in all before it is freed (default: WorldBatcher's, 8 × K).
 */
import { parseArgs } from 'node:util';
import { loadNodeEngine } from '../../server/node-engine.ts';
import { DEFAULT_SIM_PARAMS, type RapierBuild } from '../../shared/params.ts';
import { randomGenome } from '../../shared/random-genome.ts';
import { Rng } from '../../shared/rng.ts';
import { evaluate } from '../../shared/simulate.ts';
import { evaluateBatched } from '../../shared/world-batch.ts';
import { parseWorldName, worldEvaluationParams, worldPriors } from '../../shared/worlds.ts';
import { toExactJson } from '../helpers/canonical.ts';

const { values } = parseArgs({
  options: {
    ks: { type: 'string' },
    count: { type: 'string' },
    world: { type: 'string' },
    seconds: { type: 'string' },
    passes: { type: 'string' },
    build: { type: 'string' },
    clock: { type: 'string' },
    lifetime: { type: 'string' },
    json: { type: 'boolean' },
  },
});
const clock = values.clock ?? 'cpu';
/** A world takes lifetime × K creatures before it is freed (default: WorldBatcher's). */
const lifetime = values.lifetime ? Number(values.lifetime) : undefined;
const ks = (values.ks ?? '1,2,4,8,12,15').split(',').map(Number);
const count = Number(values.count ?? 60);
const passes = Number(values.passes ?? 3);
const worldName = parseWorldName(values.world);
const build = (values.build ?? DEFAULT_SIM_PARAMS.rapierBuild) as RapierBuild;
const engine = await loadNodeEngine(build);
const params = worldEvaluationParams(worldName, { sim: { rapierBuild: build }, fitness: values.seconds ? { baseSeconds: Number(values.seconds) } : {} });
const jobs = Array.from({ length: count }, (_, i) => ({ genome: randomGenome(Rng.from(4242, i), engine.kernel, worldPriors(worldName)).genome, params }));

let bareMs = 0;
const proto = engine.rapier.World.prototype as { step: (...a: unknown[]) => void };
const rawStep = proto.step;
proto.step = function (this: unknown, ...a: unknown[]) {
  const t = performance.now();
  rawStep.apply(this, a);
  bareMs += performance.now() - t;
};

const median = (xs: number[]) => {
  const s = [...xs].sort((x, y) => x - y);
  return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2;
};

const variants = ['solo', ...ks.map(String)];
const bare = new Map<string, number[]>(variants.map((v) => [v, []]));
const full = new Map<string, number[]>(variants.map((v) => [v, []]));
let expected: string[] = [];
const mismatches = new Map<string, number>();
for (let pass = 0; pass < passes + 1; pass++) {
  // pass 0 warms the JIT; the order of the variants turns each pass
  const order = variants.map((_, i) => variants[(i + pass) % variants.length]);
  for (const v of order) {
    bareMs = 0;
    const c0 = process.cpuUsage();
    const t0 = performance.now();
    let results;
    if (v === 'solo') results = jobs.map((j) => evaluate(engine, j.genome, j.params));
    else results = evaluateBatched(engine, jobs, { perWorld: Number(v), creaturesPerWorld: lifetime ? lifetime * Number(v) : undefined }).results;
    const wall = performance.now() - t0;
    const c = process.cpuUsage(c0);
    // CPU time (time spent waiting for a core does not count); Rapier's share as the wall clock saw it in this pass
    const ms = clock === 'cpu' ? (c.user + c.system) / 1000 : wall;
    if (clock === 'cpu') bareMs = (ms * bareMs) / wall;
    const steps = results.reduce((n, r) => n + r.steps, 0);
    const json = results.map((r) => toExactJson(r));
    if (v === 'solo') expected = json;
    else if (pass === 0) continue;
    if (pass > 0) {
      bare.get(v)!.push((bareMs * 1000) / steps);
      full.get(v)!.push((ms * 1000) / steps);
    }
    if (v !== 'solo' && expected.length) mismatches.set(v, json.filter((x, i) => x !== expected[i]).length);
  }
}
const rows = variants.map((v) => ({
  perWorld: v,
  bareMin: Math.min(...bare.get(v)!),
  bareMedian: median(bare.get(v)!),
  fullMin: Math.min(...full.get(v)!),
  fullMedian: median(full.get(v)!),
  differing: v === 'solo' ? 0 : mismatches.get(v) ?? NaN,
}));
const solo = rows[0];
if (values.json) console.log(JSON.stringify({ world: worldName, build, clock, count, dt: params.sim.dt, seconds: params.fitness.baseSeconds, rows }));
else {
  console.log(`${worldName} world, ${build}, ${count} creatures of ${params.fitness.baseSeconds} s at dt ${params.sim.dt}; ${clock} µs per creature-step, min / median of ${passes} passes`);
  console.log('K      bare            full            full/solo-bare  differing');
  for (const r of rows) {
    console.log(
      `${r.perWorld.padEnd(6)} ${r.bareMin.toFixed(1).padStart(6)} / ${r.bareMedian.toFixed(1).padStart(6)}  ${r.fullMin.toFixed(1).padStart(6)} / ${r.fullMedian.toFixed(1).padStart(6)}  ${(r.fullMedian / solo.bareMedian).toFixed(3).padStart(6)}          ${r.differing}`,
    );
  }
}
