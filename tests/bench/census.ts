/**
 * The gait census of a run: every generation's best creature replayed
 * (server/trace.ts) and classed by shared/gait.ts, as docs/RESULTS.md reports it.
 *
 *   node --import tsx tests/bench/census.ts --db data/authors-b.db --run 1 [--from G] [--to G] [--json]
 */
import { traceCreature } from '../../server/trace.ts';
import { openRunBests } from './run-bests.ts';

const { archive, engine, bests, json } = await openRunBests();
const rows = [];
for (const { creature: c, params } of bests) {
  const t = traceCreature(engine, c.genome, params, 1);
  const g = t.summary.gait;
  const exact = t.result.fitness === c.fitness;
  rows.push({ generation: c.generation, id: c.id, fitness: c.fitness, exact, engineWarnings: t.summary.engineWarnings, ...g });
  if (!json) {
    const pct = (x: number) => `${Math.round(100 * x)}%`;
    console.log(
      `gen ${String(c.generation).padStart(3)}  #${c.id}  f ${c.fitness.toFixed(2).padStart(8)}  ${g.class.padEnd(8)} head on top ${pct(g.headHighest)}, counted ${pct(g.headCounted)}, limbs only ${pct(g.limbsOnly)}, pair ${pct(g.carried)} (both ${pct(g.pairBoth)}, one ${pct(g.pairSingle)}), body down ${pct(g.bodyDown)}, airborne ${pct(g.airborne)}, flips ${g.torsoFlips}, ${g.distance.toFixed(2)} m / body ${g.bodyLength.toFixed(2)} m${t.summary.engineWarnings ? `, ${t.summary.engineWarnings} engine warnings` : ''}${exact ? '' : '  (replay differs!)'}`,
    );
  }
}
if (json) console.log(JSON.stringify(rows));
archive.close();
