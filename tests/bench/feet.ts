/**
 * The start-feet of every generation's best creature, and how its grounded
 * steps fall on them: on foot A alone, on foot B alone, on both and nothing
 * else (fitness.footing 'start-feet', 'one-foot', 'alternate'; docs/RESULTS.md,
 * changes 14 and 15); and its spells on one foot alone (maximal runs of scored
 * steps with that foot alone on the ground), how many there are and how many
 * are on the other foot from the spell before: a walk's take turns (change 23).
 * Replays each creature and checks it gives its archived score.
 *
 *   node --import tsx tests/bench/feet.ts --db data/authors-b-c15.db --run 1 [--json]
 */
import { GaitAccumulator } from '../../shared/gait.ts';
import { Simulation } from '../../shared/simulate.ts';
import { openRunBests } from './run-bests.ts';

const { archive, engine, bests, json } = await openRunBests();
const rows = [];
for (const { creature: c, params } of bests) {
  const sim = new Simulation(engine, c.genome, params);
  let grounded = 0, onA = 0, onB = 0, onBoth = 0, feet: readonly [number, number] = [-1, -1];
  // spells: maximal runs of scored steps on one foot alone; a walk's spells take turns, foot to foot
  let spells = 0, turns = 0, prev: 'a' | 'b' | null = null, lastSpell: 'a' | 'b' | null = null;
  try {
    const gait = GaitAccumulator.for(sim);
    do {
      const g = gait.observe(sim);
      if (!g) continue;
      feet = sim.startFeet;
      const a = g.ground.includes(feet[0]), b = g.ground.includes(feet[1]);
      const others = g.ground.length - Number(a) - Number(b);
      const alone = others === 0 && a !== b ? (a ? 'a' : 'b') : null;
      if (alone !== null && alone !== prev) {
        spells++;
        if (lastSpell !== null && lastSpell !== alone) turns++;
        lastSpell = alone;
      }
      prev = alone;
      if (g.ground.length === 0) continue;
      grounded++;
      if (alone === 'a') onA++;
      else if (alone === 'b') onB++;
      else if (others === 0) onBoth++;
    } while (sim.step());
    const exact = sim.result().fitness === c.fitness;
    const share = (k: number) => (grounded > 0 ? k / grounded : 0);
    rows.push({ generation: c.generation, id: c.id, fitness: c.fitness, exact, feet, groundedSteps: grounded, footA: share(onA), footB: share(onB), both: share(onBoth), spells, turns });
  } finally {
    sim.dispose();
  }
}
if (json) console.log(JSON.stringify(rows));
else {
  const pct = (x: number) => `${Math.round(100 * x)}%`.padStart(4);
  for (const r of rows) {
    console.log(
      `gen ${String(r.generation).padStart(3)}  #${r.id}  f ${r.fitness.toFixed(2).padStart(8)}  feet ${r.feet[0]}+${r.feet[1]}: of the grounded steps ${pct(r.footA)} on ${r.feet[0]} alone, ${pct(r.footB)} on ${r.feet[1]} alone, ${pct(r.both)} on both; ${r.spells} spells on one foot alone, ${r.turns} on the other foot from the spell before${r.exact ? '' : '  (replay differs!)'}`,
    );
  }
}
archive.close();
