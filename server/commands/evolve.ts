/** `upright evolve`: breed a new run. */
import { SEED_RANGE, boundsOf } from '../../shared/run-params.ts';
import { UsageError, command, intOption, openEvaluator, redisOption, runParamsOption, runWithPool, withArchive, workersOption } from './common.ts';
import { engineMissingFor } from '../node-engine.ts';

export default command({
  name: 'evolve',
  help: [
    'breed a new run; progress on stderr, a JSON summary on stdout',
    "(--world authors: the paper's own world and printed f_min, docs/RESULTS.md)",
    '(--set overrides any parameter: --set fitness.variant=authors-code)',
    '(--redis: evaluate on the workers of that Redis queue instead of local threads)',
  ],
  options: {
    preset: { type: 'string', value: 'P', required: true, help: 'the preset (listed below)' },
    world: { type: 'string', value: 'W', help: 'the world it evolves in (default metric)' },
    population: { type: 'string', value: 'N', help: "creatures per generation (default: the preset's)" },
    generations: { type: 'string', value: 'G', help: "generations bred after generation 0 (default: the preset's)" },
    elite: { type: 'string', value: 'E', help: "creatures copied unchanged into the next generation (default: the preset's)" },
    seed: { type: 'string', value: 'S', help: 'the seed (default 1): with the parameters, it determines every creature' },
    workers: { type: 'string', value: 'W', help: 'threads of the local pool (default: one per core)' },
    db: { type: 'string', value: 'PATH', help: 'the archive (default data/upright.db)' },
    redis: { type: 'string', value: 'URL', help: 'evaluate on the workers of this Redis queue (docs/scale-out.md)' },
    set: { type: 'string', multiple: true, value: 'PATH=VALUE', help: 'any run parameter by its path (docs/parameters.md)' },
  },
  async run(values) {
    const redis = redisOption(values.redis, values.workers);
    const overrides: Record<string, number> = {};
    for (const k of ['population', 'generations', 'elite'] as const) {
      const b = boundsOf(k);
      if (values[k] !== undefined) overrides[k] = intOption(values[k], k, undefined, b.min!, b.max!);
    }
    const seed = intOption(values.seed, 'seed', 1, SEED_RANGE.min, SEED_RANGE.max);
    const workers = workersOption(values.workers);
    const { preset, world, params } = runParamsOption(values, overrides);
    const missing = engineMissingFor(params.sim);
    if (missing) throw new UsageError(missing);
    await withArchive(values.db, async (archive) => {
      // The evaluator first: a run is created only once something can evaluate it (an unreachable
      // Redis must not leave a run "running" that a later serve would evolve on its own pool).
      const pool = await openEvaluator(workers, redis);
      const run = archive.createRun({ preset, seed, params });
      process.stderr.write(`run ${run.id}: ${preset}${world === 'metric' ? '' : ` in the ${world} world`}, population ${params.population}, elite ${params.elite}, generations ${params.generations}, seed ${seed}\n`);
      await runWithPool(archive, run.id, pool);
    });
  },
});
