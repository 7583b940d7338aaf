/**
 * How much the paper's damage charges a fall, against the contacts' restitution:
 * `node --import tsx tests/bench/damage.ts [FIXTURE]` (default tests/fixtures/toppler.json,
 * the 2 m stilts that lean and topple). Replays the creature with its archived
 * parameters and with every collider given a restitution of 0.2 and 0.5, and
 * prints D, μ·D and the score: Rapier's contacts are inelastic by default, and
 * the paper's impact −m·V_t·V_(t−1) needs a velocity reversal to register.
 */
import { readFileSync } from 'node:fs';
import { loadNodeEngineFor } from '../../server/node-engine.ts';
import { parseGenome } from '../../shared/genome.ts';
import { evaluationParamsSchema, scheduleFor } from '../../shared/params.ts';
import { evaluate } from '../../shared/simulate.ts';

const file = process.argv[2] ?? new URL('../fixtures/toppler.json', import.meta.url).pathname;
const fx = JSON.parse(readFileSync(file, 'utf8'));
const genome = parseGenome(fx.genome);
const archived = evaluationParamsSchema.parse(fx.evaluation);
const engine = await loadNodeEngineFor(archived.sim);
const { mu } = scheduleFor(archived.fitness, archived.generation);
for (const restitution of [undefined, 0.2, 0.5]) {
  for (const variant of ['paper', 'authors-code'] as const) {
    const r = evaluate(engine, genome, { ...archived, sim: { ...archived.sim, restitution }, fitness: { ...archived.fitness, variant } });
    console.log(JSON.stringify({ restitution: restitution ?? 0, variant, damage: r.damage, muD: mu * r.damage, fitness: r.fitness, area: r.area, flags: r.flags }));
  }
}
