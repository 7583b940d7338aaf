/**
 * The shared opening of the per-run bench scripts: openRun reads the options
 * and opens one archived run (contacts.ts); openRunBests adds every
 * generation's best creature with what it takes to replay it (census.ts,
 * feet.ts, stride.ts, rescore-bests.ts, …).
 */
import { parseArgs } from 'node:util';
import { Archive } from '../../server/archive.ts';
import { loadNodeEngineFor } from '../../server/node-engine.ts';
import { evaluationParamsFor, evolutionParamsSchema } from '../../shared/evolution.ts';

/** A bench's own options beside run-bests' (parseArgs's form): their values come back in `options`. */
export type ExtraOptions = Record<string, { type: 'boolean' | 'string'; multiple?: boolean }>;

/** Where a bench starts reading when the user gives no --from or --every. */
export interface RunDefaults {
  from?: number;
  every?: number;
}

/** Reads `--db PATH --run ID [--from G] [--to G] [--every N] [--json]` and the caller's own options from the command line and opens the run: the shared opening of every per-run bench, which then picks its own creatures. */
export function openRun(extra: ExtraOptions = {}, defaults: RunDefaults = {}) {
  const { values } = parseArgs({ options: { db: { type: 'string' }, run: { type: 'string' }, json: { type: 'boolean' }, from: { type: 'string' }, to: { type: 'string' }, every: { type: 'string' }, ...extra } });
  const archive = Archive.open(values.db ?? 'data/upright.db');
  const runId = Number(values.run ?? 1);
  const run = archive.getRun(runId);
  if (!run) throw new Error(`no run ${runId}`);
  const params = evolutionParamsSchema.parse(run.params);
  const from = values.from === undefined ? (defaults.from ?? 0) : Number(values.from);
  const to = Number(values.to ?? Infinity);
  const every = values.every === undefined ? (defaults.every ?? 1) : Number(values.every);
  if (!Number.isInteger(from) || !(Number.isInteger(to) || to === Infinity)) throw new Error(`--from and --to must be generations, got ${values.from} and ${values.to}`);
  if (to < from) throw new Error(`--to must be a generation ≥ --from, got ${values.to} and ${from}`);
  if (!Number.isInteger(every) || every < 1) throw new Error(`--every must be a whole number ≥ 1, got ${values.every}`);
  const options = Object.fromEntries(Object.keys(extra).map((k) => [k, (values as Record<string, unknown>)[k]]));
  return { archive, runId, params, from, to, every, json: values.json === true, options };
}

/** openRun, then every generation's best in --from/--to/--every (only those generations, every Nth from G, so two processes can share a long run's census), with the run's engine loaded to replay them. */
export async function openRunBests(extra: ExtraOptions = {}) {
  const { archive, runId, params, from, to, every, json, options } = openRun(extra);
  const engine = await loadNodeEngineFor(params.sim);
  const bests = archive
    .generationStats(runId)
    .filter((s) => s.bestCreatureId !== null && s.generation >= from && s.generation <= to && (s.generation - from) % every === 0)
    .map((s) => {
      const c = archive.getCreature(s.bestCreatureId!)!;
      return { creature: c, params: evaluationParamsFor(params, c.generation) };
    });
  return { archive, engine, bests, params, json, options };
}
