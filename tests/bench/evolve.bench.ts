/**
 * Evolution throughput: `npm run bench:evolve [-- --json] [-- --count N] [-- --generation-size 1000] [-- --per-world K]`.
 * Evaluates the same seeded random creatures (generation-0 length, 7.5 s)
 * through the worker pool with 1 and with 2 workers, and one paper-b-sized
 * generation (1000 creatures) with 2 workers; every thread evaluates K
 * creatures per Rapier world (default: the pool's, DEFAULT_PER_WORLD; 1 is
 * one creature per world, as before batching). parallelEfficiency is wall
 * time: on a machine shared with other work it also measures whether a second
 * core was free; cpuParallelEfficiency is evaluations per CPU-second of this
 * process (its threads included) with 2 workers over that with 1.
 */
import { parseArgs } from 'node:util';
import { availableParallelism } from 'node:os';
import { WorkerPool } from '../../server/pool.ts';
import { type EvalJob, perWorldSetting } from '../../server/evaluator.ts';
import { loadNodeKernel } from '../../server/node-engine.ts';
import { presetParams, evaluationParamsFor, randomCandidate } from '../../shared/evolution.ts';

const { values } = parseArgs({
  options: { json: { type: 'boolean' }, count: { type: 'string' }, 'generation-size': { type: 'string' }, 'per-world': { type: 'string' } },
});
const count = Number(values.count ?? 120);
const perWorld = values['per-world'] ? Number(values['per-world']) : undefined;
const generationSize = Number(values['generation-size'] ?? 1000);
const kernel = await loadNodeKernel();
const params = presetParams('paper-b');
const jobs = (n: number, offset: number): EvalJob[] =>
  Array.from({ length: n }, (_, i) => ({ key: `bench:${offset + i}`, genome: randomCandidate(77, offset + i, kernel), params: evaluationParamsFor(params, 0) }));

async function rate(workers: number, list: EvalJob[]): Promise<{ seconds: number; perSecond: number; simSeconds: number; perCpuSecond: number }> {
  const pool = await WorkerPool.create({ workers, perWorld });
  try {
    await pool.map(jobs(pool.capacity, 1_000_000), () => {}); // warm up every worker
    let sim = 0;
    const c = process.cpuUsage(); // the worker threads' CPU time too
    const t = performance.now();
    await pool.map(list, (o) => {
      sim += o.result.simSeconds;
    });
    const seconds = (performance.now() - t) / 1000;
    const cpu = process.cpuUsage(c);
    return { seconds, perSecond: list.length / seconds, simSeconds: sim, perCpuSecond: list.length / ((cpu.user + cpu.system) / 1e6) };
  } finally {
    await pool.close();
  }
}

const set = jobs(count, 0);
const one = await rate(1, set);
const two = await rate(2, set);
const generation = await rate(Math.min(2, availableParallelism()), jobs(generationSize, 10_000));
const out = {
  perWorld: perWorld ?? perWorldSetting(),
  creatures: count,
  evaluationsPerSecond1: one.perSecond,
  evaluationsPerSecond2: two.perSecond,
  parallelEfficiency: two.perSecond / (2 * one.perSecond),
  // the same per CPU-second: what two threads at once cost each other, whether or not two cores were free
  evaluationsPerCpuSecond1: one.perCpuSecond,
  evaluationsPerCpuSecond2: two.perCpuSecond,
  cpuParallelEfficiency: two.perCpuSecond / one.perCpuSecond,
  simSecondsPerSecond2: two.simSeconds / two.seconds,
  paperBGenerationSeconds: generation.seconds,
  paperBGenerationSize: generationSize,
};
if (values.json) console.log(JSON.stringify(out));
else console.log(Object.entries(out).map(([k, v]) => `${k}: ${typeof v === 'number' ? Number(v.toPrecision(4)) : v}`).join('\n'));
