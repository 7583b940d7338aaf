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
import { parseArgs } from 'node:util';
import { applySettings, evaluationParamsFor, evolutionParamsSchema } from '../../shared/evolution.ts';
import { Simulation } from '../../shared/simulate.ts';
import { openRunBests } from './run-bests.ts';

const sets = parseArgs({ options: { set: { type: 'string', multiple: true } }, strict: false }).values.set as string[] | undefined;
// run-bests reads the other options; --set is ours (parsed twice: run-bests would reject it otherwise)
const { archive, engine, bests, json } = await openRunBests([], ['set']);
const run = archive.getRun(bests[0]?.creature.runId ?? -1);
if (!run) throw new Error('the run has no scored generation');
const bred = evolutionParamsSchema.parse(run.params);
const changed = applySettings(bred, sets ?? []);
const med = (xs: number[]) => {
  const s = [...xs].sort((a, b) => a - b);
  const n = s.length;
  return n % 2 ? s[(n - 1) / 2] : (s[n / 2 - 1] + s[n / 2]) / 2;
};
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
  settings: sets ?? [],
  creatures: rows.length,
  medianDistanceRatio: med(rows.map((r) => r.distance / r.archivedDistance)),
  medianScoreRatio: med(rows.map((r) => r.fitness / r.archived)),
  identical: rows.filter((r) => r.fitness === r.archived).length,
};
if (json) console.log(JSON.stringify({ summary, rows }));
else
  console.log(
    `${sets?.join(' ') || 'as bred'}: ${summary.creatures} bests; median head displacement now over archived ${summary.medianDistanceRatio.toFixed(3)}, score ${summary.medianScoreRatio.toFixed(3)}; the archived score exactly: ${summary.identical}`,
  );
archive.close();
