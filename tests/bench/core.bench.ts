/**
 * Creature-core benchmark: `npm run bench [-- --json] [-- --build B | --all-builds]`.
 *
 * On a fixed, seeded reference set of creatures (including a 9-limb one) it
 * times whole evaluations and, inside them, the time spent in Rapier's
 * world.step() alone, on the same worlds and states:
 *   bareStepMicros   world.step() per step
 *   fullStepMicros   whole Simulation.step() per step (state read, guards, fitness, kernel, motors, world.step)
 *   overheadRatio    full / bare
 *   simSecondsPerCoreSecond  simulated seconds per second of one core
 */
import { parseArgs } from 'node:util';
import { loadNodeEngine } from '../../server/node-engine.ts';
import { DEFAULT_SIM_PARAMS, RAPIER_BUILDS, evaluationParams, type RapierBuild } from '../../shared/params.ts';
import { randomGenome } from '../../shared/random-genome.ts';
import { develop } from '../../shared/develop.ts';
import { Rng } from '../../shared/rng.ts';
import { Simulation } from '../../shared/simulate.ts';
import type { Genome } from '../../shared/genome.ts';
import type { Engine } from '../../shared/engine.ts';
import { timeWorldStep } from './world-step-timer.ts';

const { values } = parseArgs({
  options: { json: { type: 'boolean' }, build: { type: 'string' }, 'all-builds': { type: 'boolean' }, reps: { type: 'string' } },
});
const reps = Number(values.reps ?? 2);

/** The first 5 viable genomes of seed 4242, plus the first of that seed with exactly 9 limbs. */
function referenceSet(engine: Engine): { genome: Genome; limbs: number }[] {
  const out: { genome: Genome; limbs: number }[] = [];
  let nine: Genome | null = null;
  for (let i = 0; out.length < 5 || !nine; i++) {
    const g = randomGenome(Rng.from(4242, i), engine.kernel).genome;
    const n = develop(g, engine.kernel).limbs.length;
    if (out.length < 5) out.push({ genome: g, limbs: n });
    else if (n === 9) nine = g;
  }
  out.push({ genome: nine, limbs: 9 });
  return out;
}

async function measure(build: RapierBuild) {
  const engine = await loadNodeEngine(build);
  const params = evaluationParams({ sim: { rapierBuild: build } });
  const set = referenceSet(engine);
  let bareMs = 0, fullMs = 0, steps = 0;
  for (let rep = 0; rep < reps + 1; rep++) {
    for (const { genome } of set) {
      const sim = new Simulation(engine, genome, params);
      const physics = timeWorldStep(sim); // Rapier's own step inside the same run
      const t0 = performance.now();
      while (sim.step());
      const total = performance.now() - t0;
      if (rep > 0) { // the first pass warms the JIT
        bareMs += physics.ms();
        fullMs += total;
        steps += sim.stepIndex;
      }
      sim.dispose();
    }
  }
  return {
    rapierBuild: build,
    dt: params.sim.dt,
    referenceLimbs: set.map((s) => s.limbs),
    steps,
    bareStepMicros: (bareMs * 1000) / steps,
    fullStepMicros: (fullMs * 1000) / steps,
    overheadRatio: fullMs / bareMs,
    simSecondsPerCoreSecond: (steps * params.sim.dt) / (fullMs / 1000),
  };
}

const builds: RapierBuild[] = values['all-builds'] ? [...RAPIER_BUILDS] : [(values.build as RapierBuild) ?? DEFAULT_SIM_PARAMS.rapierBuild];
const results = [];
for (const b of builds) results.push(await measure(b));
if (values.json) {
  console.log(JSON.stringify(results.length === 1 ? results[0] : results));
} else {
  for (const r of results) {
    console.log(
      `${r.rapierBuild.padEnd(22)} dt ${r.dt.toFixed(4)}  bare ${r.bareStepMicros.toFixed(1)} µs  full ${r.fullStepMicros.toFixed(1)} µs  overhead ×${r.overheadRatio.toFixed(3)}  ${r.simSecondsPerCoreSecond.toFixed(1)} sim-s/core-s  (limbs ${r.referenceLimbs.join(',')})`,
    );
  }
}
