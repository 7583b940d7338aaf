/** `upright worker`: evaluate queued creatures for --redis coordinators. */
import { availableParallelism } from 'node:os';
import { UsageError, command, intOption, redisOption, unreachable } from './common.ts';

export default command({
  name: 'worker',
  help: ['evaluate queued creatures for --redis coordinators (docs/scale-out.md);', "--status prints the queue's workers and job counts"],
  options: {
    redis: { type: 'string', value: 'URL', required: true, help: 'the Redis of the queue' },
    concurrency: { type: 'string', value: 'N', help: 'creatures evaluated at once (default: one per core)' },
    'lock-ms': { type: 'string', value: 'MS', help: "how long a job's lock lasts without renewal before another worker takes it over" },
    status: { type: 'boolean', help: "print the queue's workers and job counts, and exit" },
  },
  async run(values) {
    const url = redisOption(values.redis, undefined);
    if (!url) throw new UsageError('--redis URL is required');
    if (values.status) {
      const { queueStatus } = await import('../queue.ts');
      process.stdout.write(JSON.stringify(await queueStatus(url).catch(unreachable)) + '\n');
      return;
    }
    const concurrency = intOption(values.concurrency, 'concurrency', availableParallelism(), 1, 256);
    const { runQueueWorker, DEFAULT_LOCK_MS } = await import('../queue-worker.ts');
    const lockMs = intOption(values['lock-ms'], 'lock-ms', DEFAULT_LOCK_MS, 500, 3_600_000);
    await runQueueWorker({ url, concurrency, lockMs });
  },
});
