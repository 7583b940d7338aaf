/**
 * Where a simulation step's time goes: `node --import tsx tests/bench/step-parts.ts`.
 * On the reference set of `npm run bench` (the first 5 viable genomes of seed
 * 4242 plus its first 9-limb one), times each part of Simulation.step() by
 * wrapping it: Rapier's world.step, reading poses and velocities back, the
 * guards (and inside them the interpenetration and joint checks, run every
 * 0.1 s), the C kernel, the motor calls and the fitness. The wrappers add a
 * little time of their own to every part; read the shares, not the sum.
 */
import { loadNodeEngine } from '../../server/node-engine.ts';
import { evaluationParams } from '../../shared/params.ts';
import { randomGenome } from '../../shared/random-genome.ts';
import { develop } from '../../shared/develop.ts';
import { Rng } from '../../shared/rng.ts';
import { Simulation } from '../../shared/simulate.ts';
import type { Genome } from '../../shared/genome.ts';

const engine = await loadNodeEngine('simd-compat');
const set: Genome[] = [];
let nine: Genome | null = null;
for (let i = 0; set.length < 5 || !nine; i++) {
  const g = randomGenome(Rng.from(4242, i), engine.kernel).genome;
  if (set.length < 5) set.push(g);
  else if (develop(g, engine.kernel).limbs.length === 9) nine = g;
}
set.push(nine);
const params = evaluationParams({ sim: { rapierBuild: 'simd-compat' } });
const micros: Record<string, number> = {};
let steps = 0;
type Fn = (...a: unknown[]) => unknown;
function time(obj: Record<string, unknown>, name: string, label: string) {
  const raw = (obj[name] as Fn).bind(obj);
  obj[name] = (...a: unknown[]) => {
    const t = performance.now();
    const r = raw(...a);
    micros[label] = (micros[label] ?? 0) + (performance.now() - t) * 1000;
    return r;
  };
}
for (let rep = 0; rep < 3; rep++) {
  for (const g of set) {
    const sim = new Simulation(engine, g, params);
    const s = sim as unknown as Record<string, Record<string, unknown> & { step: Fn }> & Record<string, unknown>;
    if (rep > 0) { // the first pass warms the JIT
      time(s.world, 'step', 'rapier world.step');
      time(s, 'readState', 'read state back');
      time(s, 'guard', 'guards (all)');
      time(s, 'maxPenetration', '  interpenetration check');
      time(s, 'jointError', '  joint check');
      time(s.controller, 'step', 'C kernel');
      time(s.fitness, 'step', 'fitness');
      for (const j of s.joints as unknown as (Record<string, unknown> | null)[]) if (j) time(j, 'configureMotorVelocity', 'motor calls');
    }
    const t = performance.now();
    while (sim.step());
    if (rep > 0) {
      micros['whole step'] = (micros['whole step'] ?? 0) + (performance.now() - t) * 1000;
      steps += sim.stepIndex;
    }
    sim.dispose();
  }
}
const whole = micros['whole step'];
for (const [k, v] of Object.entries(micros)) console.log(`${k.padEnd(26)} ${(v / steps).toFixed(2).padStart(7)} µs/step  ${((100 * v) / whole).toFixed(1).padStart(5)}%`);
