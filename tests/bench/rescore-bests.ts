/**
 * A run's generation bests scored again in Rapier with some parameters
 * changed, beside their archived scores: is what evolution found a property
 * of the gait, or of a setting it was bred under (docs/RESULTS.md, "Are the
 * gaits artefacts of Rapier's 4 solver iterations?")?
 *
 *   node --import tsx tests/bench/rescore-bests.ts --db DB --run N --set sim.solverIterations=32 [--from G] [--to G] [--every N] [--json]
 *
 * Prints, per best: the archived score and head displacement, and the same
 * with the settings; then the medians of their ratios. With no --set it
 * scores each best as bred, which must give the archived score exactly.
 */
import { applySettings, evaluationParamsFor } from '../../shared/evolution.ts';
import { Simulation } from '../../shared/simulate.ts';
import { scoreStats } from '../../server/stats.ts';
import { openRunBests } from './run-bests.ts';

const { archive, engine, bests, params: bred, json, options } = await openRunBests({ set: { type: 'string', multiple: true } });
const sets = (options.set as string[] | undefined) ?? [];
const changed = applySettings(bred, sets);
const med = (xs: number[]) => scoreStats(xs, 0).median;
const rows = [];
for (const { creature: c } of bests) {
  const r = new Simulation(engine, c.genome, evaluationParamsFor(changed, c.generation)).run();
  const row = { generation: c.generation, id: c.id, archived: c.fitness, archivedDistance: c.gait.distance, fitness: r.fitness, distance: r.gait.distance, flags: r.flags };
  rows.push(row);
  if (!json)
    console.log(
      `gen ${String(c.generation).padStart(3)}  #${c.id}  archived ${c.fitness.toFixed(2).padStart(9)}, head ${c.gait.distance.toFixed(2)} m  |  now ${r.fitness.toFixed(2).padStart(9)}, head ${r.gait.distance.toFixed(2)} m${r.flags.length ? `  flagged: ${r.flags.join(', ')}` : ''}`,
    );
}
const summary = {
  settings: sets,
  creatures: rows.length,
  medianDistanceRatio: med(rows.map((r) => r.distance / r.archivedDistance)),
  medianScoreRatio: med(rows.map((r) => r.fitness / r.archived)),
  identical: rows.filter((r) => r.fitness === r.archived).length,
};
if (json) console.log(JSON.stringify({ summary, rows }));
else
  console.log(
    `${sets.join(' ') || 'as bred'}: ${summary.creatures} bests; median head displacement now over archived ${summary.medianDistanceRatio.toFixed(3)}, score ${summary.medianScoreRatio.toFixed(3)}; the archived score exactly: ${summary.identical}`,
  );
archive.close();
