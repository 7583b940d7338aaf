/**
 * Rapier's step cost and the guards' flags against the solver's iteration
 * count:
 *   node --import tsx tests/bench/solver-iterations.ts [--count 8] [--world authors] [--iterations 4,2,1]
 * Evaluates the first random genomes of seed 4242 (of the world's priors) in
 * full at the world's parameters, then with the iteration count changed on
 * the same worlds, interleaved over three passes (the first warms the JIT),
 * and prints µs per world.step() and how many creatures were flagged.
 */
import { parseArgs } from 'node:util';
import { loadNodeEngine } from '../../server/node-engine.ts';
import { parseWorldName, worldEvaluationParams, worldPriors } from '../../shared/worlds.ts';
import { randomGenome } from '../../shared/random-genome.ts';
import { Rng } from '../../shared/rng.ts';
import { Simulation } from '../../shared/simulate.ts';
import { timeWorldStep } from './world-step-timer.ts';

const { values } = parseArgs({ options: { count: { type: 'string' }, world: { type: 'string' }, iterations: { type: 'string' } } });
const count = Number(values.count ?? 8);
const world = parseWorldName(values.world ?? 'metric');
const counts = (values.iterations ?? '4,2,1').split(',').map(Number);
const engine = await loadNodeEngine('simd-compat');
const genomes = Array.from({ length: count }, (_, i) => randomGenome(Rng.from(4242, i), engine.kernel, worldPriors(world)).genome);
const params = worldEvaluationParams(world, { sim: { rapierBuild: 'simd-compat' } });
const result: Record<number, { micros: number; steps: number; flagged: number }> = {};
for (let rep = 0; rep < 3; rep++) {
  for (const iterations of counts) {
    const r = (result[iterations] ??= { micros: 0, steps: 0, flagged: 0 });
    for (const g of genomes) {
      const sim = new Simulation(engine, g, params);
      const timed = timeWorldStep(sim);
      timed.world.integrationParameters.numSolverIterations = iterations;
      while (sim.step());
      if (rep > 0) { // the first pass warms the JIT
        r.micros += timed.ms() * 1000;
        r.steps += sim.stepIndex;
        if (rep === 1 && sim.flags.length) r.flagged++;
      }
      sim.dispose();
    }
  }
}
for (const [it, r] of Object.entries(result)) console.log(`${it} iterations: ${(r.micros / r.steps).toFixed(1)} µs per world.step, ${r.flagged} of ${count} flagged`);
