/** `upright resume`: continue a halted run. */
import { UsageError, command, idArgument, openEvaluator, redisOption, runWithPool, withArchive, workersOption } from './common.ts';

export default command({
  name: 'resume',
  args: 'RUN_ID',
  help: ['continue a halted run where it stopped'],
  options: {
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
      // Unlike the server (RunManager.resume), the command line also resumes a stopped run.
      if (run.status === 'finished') throw new UsageError(`run ${runId} is already finished`);
      await runWithPool(archive, runId, await openEvaluator(workers, redis));
    });
  },
});
