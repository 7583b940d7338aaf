/**
 * Every generation's best creature of one archived run, with what it takes to
 * replay it: the shared opening of the per-run bench scripts (census.ts, feet.ts).
 */
import { parseArgs } from 'node:util';
import { Archive } from '../../server/archive.ts';
import { loadNodeEngine } from '../../server/node-engine.ts';
import { evaluationParamsFor, evolutionParamsSchema } from '../../shared/evolution.ts';

/** Reads `--db PATH --run ID [--json]` from the command line and loads the run's engine. */
export async function openRunBests() {
  const { values } = parseArgs({ options: { db: { type: 'string' }, run: { type: 'string' }, json: { type: 'boolean' } } });
  const archive = Archive.open(values.db ?? 'data/upright.db');
  const runId = Number(values.run ?? 1);
  const run = archive.getRun(runId);
  if (!run) throw new Error(`no run ${runId}`);
  const params = evolutionParamsSchema.parse(run.params);
  const engine = await loadNodeEngine(params.sim.rapierBuild);
  const bests = archive
    .generationStats(runId)
    .filter((s) => s.bestCreatureId !== null)
    .map((s) => {
      const c = archive.getCreature(s.bestCreatureId!)!;
      return { creature: c, params: evaluationParamsFor(params, c.generation) };
    });
  return { archive, engine, bests, json: values.json === true };
}
