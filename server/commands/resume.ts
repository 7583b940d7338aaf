/** `upright resume`: continue a halted run, or breed a run for more generations. */
import { ExtensionRefused } from '../archive.ts';
import { UsageError, command, idArgument, intOption, openEvaluator, redisOption, runWithPool, withArchive, workersOption } from './common.ts';
import { engineMissingFor } from '../node-engine.ts';

export default command({
  name: 'resume',
  args: 'RUN_ID',
  help: [
    'continue a halted run where it stopped',
    '(--generations G: breed it, finished or not, until generation G; it then holds what evolve --generations G would have bred)',
  ],
  options: {
    generations: { type: 'string', value: 'G', help: "generations bred after generation 0: more than the run's, or a halted run's own (default: the run's own)" },
    workers: { type: 'string', value: 'W', help: 'threads of the local pool (default: one per core)' },
    db: { type: 'string', value: 'PATH', help: 'the archive (default data/upright.db)' },
    redis: { type: 'string', value: 'URL', help: 'evaluate on the workers of this Redis queue (docs/scale-out.md)' },
  },
  async run(values, positionals) {
    const redis = redisOption(values.redis, values.workers);
    const runId = idArgument(positionals, 'resume', 'RUN_ID');
    const workers = workersOption(values.workers);
    await withArchive(values.db, async (archive, db) => {
      const run = archive.getRun(runId);
      if (!run) throw new UsageError(`no run ${runId} in ${db}`);
      const missing = engineMissingFor(run.params.sim);
      if (missing) throw new UsageError(missing);
      const g = values.generations === undefined ? undefined : intOption(values.generations, 'generations', undefined, 1, 100_000);
      // a halted run asked for the generations it already aims at is resumed as it is: the same command twice does the same
      if (g !== undefined && (g !== run.params.generations || run.status === 'finished')) {
        try {
          archive.extendRun(runId, g);
        } catch (e) {
          // the count's rules name the option; a gallery run's excerpt is the run's, not the option's
          if (e instanceof ExtensionRefused) throw new UsageError(e.reason === 'generations' ? `--${e.message}` : e.message);
          throw e;
        }
      } else if (run.status === 'finished') {
        throw new UsageError(`run ${runId} is already finished (--generations G breeds it further)`);
      }
      // Unlike the server (RunManager.resume), the command line also resumes a stopped run.
      await runWithPool(archive, runId, await openEvaluator(workers, redis));
    });
  },
});
