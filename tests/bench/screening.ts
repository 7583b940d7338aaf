/**
 * Screening study (docs/PERFORMANCE.md, docs/RESULTS.md): generation-0 random
 * creatures evaluated in full, recording when an early stop "head below the
 * threshold for X seconds" would have cut each one short. Reports the score
 * distribution (for f_min calibration) and, per X and f_min, how many
 * creatures the early stop would wrongly reject and the time it saves.
 *
 *   node --import tsx tests/bench/screening.ts [--count 2000] [--from 0] [--seed 2025] [--variant paper|authors-code] [--must-end-upright] [--out FILE]
 */
import { parseArgs } from 'node:util';
import { writeFileSync } from 'node:fs';
import { loadNodeEngine } from '../../server/node-engine.ts';
import { DEFAULT_SIM_PARAMS, FITNESS_VARIANTS, type FitnessVariant, evaluationParams } from '../../shared/params.ts';
import { randomCandidate } from '../../shared/evolution.ts';
import { Simulation } from '../../shared/simulate.ts';

const { values } = parseArgs({ options: { count: { type: 'string' }, from: { type: 'string' }, seed: { type: 'string' }, variant: { type: 'string' }, 'must-end-upright': { type: 'boolean' }, out: { type: 'string' } } });
const count = Number(values.count ?? 2000);
const from = Number(values.from ?? 0);
const seed = Number(values.seed ?? 2025);
const STOPS = [0.5, 1, 2, 3];

const engine = await loadNodeEngine(DEFAULT_SIM_PARAMS.rapierBuild);
const variant = (values.variant ?? 'paper') as FitnessVariant;
if (!FITNESS_VARIANTS.includes(variant)) throw new Error(`--variant must be one of ${FITNESS_VARIANTS.join(', ')}`);
const params = evaluationParams({ fitness: { variant, ...(values['must-end-upright'] ? { mustEndUpright: true } : {}) } });
const rows: { t: number; fitness: number; flagged: boolean; steps: number; stopAt: (number | null)[]; stopFitness: (number | null)[] }[] = [];
for (let t = from; t < from + count; t++) {
  const sim = new Simulation(engine, randomCandidate(seed, t, engine.kernel), params);
  const acc = (sim as unknown as { fitness: { headBelowSteps: number; result(): { fitness: number } } }).fitness;
  const stopAt: (number | null)[] = STOPS.map(() => null);
  const stopFitness: (number | null)[] = STOPS.map(() => null);
  while (sim.step()) {
    STOPS.forEach((x, k) => {
      if (stopAt[k] === null && acc.headBelowSteps * params.sim.dt >= x) {
        stopAt[k] = sim.stepIndex;
        stopFitness[k] = acc.result().fitness; // the score so far, when the rule first fires
      }
    });
  }
  const r = sim.result();
  rows.push({ t, fitness: r.fitness, flagged: r.flags.length > 0, steps: r.steps, stopAt, stopFitness });
  sim.dispose();
}
if (values.out) writeFileSync(values.out, JSON.stringify({ seed, stops: STOPS, rows }));
else console.log(JSON.stringify({ seed, stops: STOPS, rows }));
